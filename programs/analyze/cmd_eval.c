/*
 * cmd_eval.c - sisr-analyze eval: the experiments of paper section 5.4 on labelled clips.
 *
 * Clips are grouped by skeleton (features of different skeletons are not comparable).  In
 * each group every whole action segment of every clip is an item, described three ways:
 *   sisr        its activation magnitudes (decompose.h),
 *   sparse PCA  its scores on q sparse components of the length-normalised segments,
 *   PCA         its scores on q principal components of the same,
 * the components fitted on all items of the group (pca.h).  Then, for each representation
 * with the same code (evaluate.h):
 *   Bullseye  every clip with at least 6 whole segments is a sequence; 6 of its segments are
 *             drawn at random; leave-one-out queries, hits in the top 12.
 *   kNN       k = 3 over the labelled items (labels.h) of classes with at least 2 items; in
 *             each of --splits random splits half of each class's items (rounded up) train
 *             and the rest are tested (the paper's protocol: segments of one clip fall on
 *             both sides); with --by-clip half of each class's clips train instead;
 *             accuracy per split, confusion summed over splits.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cmd.h"
#include "confusion_svg.h"
#include "evaluate.h"
#include "labels.h"
#include "pca.h"
#include "sisr.h"

enum { REP_SISR, REP_SPCA, REP_PCA, NREP };
static const char *const rep_names[NREP] = {"sisr", "sparse PCA", "PCA"};
static const char *const rep_files[NREP] = {"sisr", "spca", "pca"};

#define BULLSEYE_SEGS 6
#define BULLSEYE_TOP 12
#define KNN_K 3

static void help(void)
{
    fputs("Usage: sisr-analyze eval --manifest MANIFEST.tsv [OPTION]... SOURCE...\n"
          "The paper's retrieval and classification experiments (section 5.4) on the clips of\n"
          "the SOURCEs, for sisr's activation magnitudes, sparse PCA and PCA of the\n"
          "length-normalised segments, with the same distance and classifier for all:\n"
          "  Bullseye: 6 random segments of every clip with at least 6, each in turn the query\n"
          "            (leave-one-out), hits = segments of its clip among the 12 nearest;\n"
          "  kNN:      k = 3, half of each class's segments train, the rest are classified.\n"
          "Labels come from the manifest's label column, mapped to the classes walk, run, jump,\n"
          "dance, box, kick (clips without one of these words are not classified).  Clips\n"
          "are evaluated per skeleton.\n\n"
          "  -m, --manifest FILE    the tab-separated manifest (columns path and label)\n"
          "      --components Q     PCA and sparse PCA components (default 16)\n"
          "      --card F           non-zero fraction of a sparse PCA loading (default 0.1)\n"
          "      --splits N         random Bullseye draws and kNN splits (default 10)\n"
          "      --seed N           seed of the random choices (default 1)\n"
          "      --by-clip          kNN splits deal out whole clips: no test segment has a\n"
          "                         segment of its own clip among the training ones\n"
          "      --svg DIR          write the confusion matrices as DIR/confusion-GROUP-REP.svg\n"
          AN_COMMON_HELP
          "  -h, --help             display this help and exit\n", stdout);
}

typedef struct {
    int clip, seg, cls;
} item;

typedef struct {
    long q;
    double card;
    long splits;
    unsigned long long seed;
    const char *svg_dir;
    int by_clip;       /* 1: kNN splits deal out whole clips, not segments */
} eval_opts;

/* A representation of the group's items: N x D. */
typedef struct {
    double *X;
    int D;
} rep;

static int write_confusion(const eval_opts *o, int group, int r, const char *const *names, int nc,
                           const long *conf, double acc)
{
    char path[4096], title[256];
    snprintf(path, sizeof path, "%s/confusion-%d-%s.svg", o->svg_dir, group, rep_files[r]);
    snprintf(title, sizeof title, "skeleton %d, %s: kNN (k = 3) accuracy %.1f %% over %ld splits", group,
             rep_names[r], 100.0 * acc, o->splits);
    an_out out;
    if (an_out_open(&out, path) != 0) return -1;
    if (confusion_svg_write(out.f, title, names, nc, conf) != 0) {
        an_error("%s: write error", path);
        an_out_abandon(&out);
        return -1;
    }
    return an_out_close(&out);
}

/* Bullseye for every representation, averaged over o->splits random draws of the 6 segments
 * of each clip; prints a line per representation. */
static void run_bullseye(const eval_opts *o, const int *members, int nm, const item *items, int N,
                         rep *reps)
{
    an_rng rng = {o->seed * 2 + 1};
    int *sel = malloc(((size_t)N + 1) * sizeof *sel), *grp = malloc(((size_t)N + 1) * sizeof *grp);
    int *idx = malloc(((size_t)N + 1) * sizeof *idx);
    double *Xs[NREP] = {NULL, NULL, NULL}, sum[NREP] = {0, 0, 0}, lo[NREP], hi[NREP];
    int ns = 0, nseq = 0;
    if (!sel || !grp || !idx) goto oom;
    for (int r = 0; r < NREP; r++) {
        lo[r] = 1;
        hi[r] = 0;
        if (!(Xs[r] = malloc((size_t)N * (size_t)reps[r].D * sizeof(double)))) goto oom;
    }
    for (long draw = 0; draw < o->splits; draw++) {
        ns = nseq = 0;
        for (int m = 0; m < nm; m++) {
            int cnt = 0;
            for (int i = 0; i < N; i++)
                if (items[i].clip == members[m]) idx[cnt++] = i;
            if (cnt < BULLSEYE_SEGS) continue;
            an_shuffle(&rng, idx, cnt);
            for (int k = 0; k < BULLSEYE_SEGS; k++) {
                sel[ns] = idx[k];
                grp[ns++] = nseq;
            }
            nseq++;
        }
        if (nseq < 2) break;
        for (int r = 0; r < NREP; r++) {
            int D = reps[r].D;
            for (int k = 0; k < ns; k++)
                memcpy(Xs[r] + (size_t)k * D, reps[r].X + (size_t)sel[k] * D, (size_t)D * sizeof(double));
            double rate = an_bullseye(Xs[r], ns, D, grp, BULLSEYE_TOP);
            sum[r] += rate;
            lo[r] = rate < lo[r] ? rate : lo[r];
            hi[r] = rate > hi[r] ? rate : hi[r];
        }
    }
    if (nseq < 2) {
        printf("Bullseye: needs 2 clips with at least %d whole segments, this group has %d\n", BULLSEYE_SEGS, nseq);
        goto done;
    }
    double chance = (double)(ns - 1 < BULLSEYE_TOP ? ns - 1 : BULLSEYE_TOP) / (double)(ns - 1);
    printf("Bullseye (%d segments of each of %d clips, top %d, leave-one-out, %ld random draws; chance %.1f %%):\n",
           BULLSEYE_SEGS, nseq, BULLSEYE_TOP, o->splits, 100.0 * chance);
    for (int r = 0; r < NREP; r++)
        printf("  %-11s %6.2f %% (min %.1f, max %.1f)\n", rep_names[r], 100.0 * sum[r] / (double)o->splits,
               100.0 * lo[r], 100.0 * hi[r]);
    goto done;
oom:
    an_error("out of memory");
done:
    free(sel);
    free(grp);
    free(idx);
    for (int r = 0; r < NREP; r++) free(Xs[r]);
}

/* kNN for every representation; prints accuracies and confusion matrices. */
static int run_knn(const eval_opts *o, int group, const item *items, int N, rep *reps)
{
    /* the units a split deals out: segments, or with --by-clip whole clips.  unit[i] is the
     * first item of item i's unit (a clip's items are consecutive, eval_group adds them so) */
    int *unit = malloc(((size_t)N + 1) * sizeof *unit);
    if (!unit) {
        an_error("out of memory");
        return -1;
    }
    int count[AN_NCLASSES] = {0}, map[AN_NCLASSES], nc = 0;
    for (int i = 0; i < N; i++) {
        unit[i] = o->by_clip && i > 0 && items[i - 1].clip == items[i].clip ? unit[i - 1] : i;
        if (items[i].cls >= 0 && unit[i] == i) count[items[i].cls]++;
    }
    const char *names[AN_NCLASSES];
    for (int c = 0; c < AN_NCLASSES; c++) {
        map[c] = count[c] >= 2 ? nc : -1;
        if (count[c] >= 2) names[nc++] = an_class_names[c];
    }
    const char *unit_name = o->by_clip ? "clips" : "segments";
    if (nc < 2) {
        printf("kNN: needs 2 classes with at least 2 labelled %s, this group has %d\n", unit_name, nc);
        free(unit);
        return 0;
    }
    int *label = malloc((size_t)N * sizeof *label), *train = malloc((size_t)N * sizeof *train);
    int *test = malloc((size_t)N * sizeof *test), *pred = malloc((size_t)N * sizeof *pred);
    int *cls_items = malloc((size_t)N * sizeof *cls_items);
    unsigned char *is_train = malloc((size_t)N + 1);
    long *conf = calloc((size_t)NREP * nc * nc, sizeof *conf);
    double *acc = calloc((size_t)NREP * (size_t)o->splits, sizeof *acc);
    int ret = -1;
    if (!label || !train || !test || !pred || !cls_items || !is_train || !conf || !acc) {
        an_error("out of memory");
        goto done;
    }
    for (int i = 0; i < N; i++) label[i] = items[i].cls >= 0 ? map[items[i].cls] : -1;
    an_rng rng = {o->seed * 2 + 2};
    for (long sp = 0; sp < o->splits; sp++) {
        int ntrain = 0, ntest = 0;
        for (int c = 0; c < nc; c++) {
            /* cls_items: the class's units; the first half of them, shuffled, trains */
            int m = 0;
            for (int i = 0; i < N; i++)
                if (label[i] == c && unit[i] == i) cls_items[m++] = i;
            an_shuffle(&rng, cls_items, m);
            for (int k = 0; k < m; k++) is_train[cls_items[k]] = k < (m + 1) / 2;
            for (int i = 0; i < N; i++) {
                if (label[i] != c) continue;
                if (is_train[unit[i]]) train[ntrain++] = i;
                else test[ntest++] = i;
            }
        }
        for (int r = 0; r < NREP; r++) {
            if (an_knn(reps[r].X, reps[r].D, label, nc, train, ntrain, test, ntest, KNN_K, pred) != 0) {
                an_error("out of memory");
                goto done;
            }
            int right = 0;
            for (int t = 0; t < ntest; t++) {
                conf[((size_t)r * nc + label[test[t]]) * nc + pred[t]]++;
                right += pred[t] == label[test[t]];
            }
            acc[r * o->splits + sp] = ntest ? (double)right / ntest : 0.0;
        }
    }
    printf("kNN (k = %d; %d classes with >= 2 %s; %ld random splits, half of each class's %s train):\n", KNN_K,
           nc, unit_name, o->splits, unit_name);
    double mean_acc[NREP];
    for (int r = 0; r < NREP; r++) {
        double s = 0, lo = 1, hi = 0;
        for (long sp = 0; sp < o->splits; sp++) {
            double a = acc[r * o->splits + sp];
            s += a;
            lo = a < lo ? a : lo;
            hi = a > hi ? a : hi;
        }
        mean_acc[r] = s / (double)o->splits;
        printf("  %-11s %6.2f %% (min %.1f, max %.1f)\n", rep_names[r], 100.0 * mean_acc[r], 100.0 * lo, 100.0 * hi);
    }
    for (int r = 0; r < NREP; r++) {
        printf("confusion, %s (rows: true class, columns: predicted; counts over the splits):\n  %-8s", rep_names[r], "");
        for (int p = 0; p < nc; p++) printf(" %7s", names[p]);
        putchar('\n');
        for (int t = 0; t < nc; t++) {
            printf("  %-8s", names[t]);
            for (int p = 0; p < nc; p++) printf(" %7ld", conf[((size_t)r * nc + t) * nc + p]);
            putchar('\n');
        }
        if (o->svg_dir && write_confusion(o, group, r, names, nc, conf + (size_t)r * nc * nc, mean_acc[r]) != 0)
            goto done;
    }
    ret = 0;
done:
    free(label);
    free(train);
    free(test);
    free(pred);
    free(cls_items);
    free(is_train);
    free(unit);
    free(conf);
    free(acc);
    return ret;
}

/* One skeleton group: the clips members[0..nm) of set. */
static int eval_group(const eval_opts *o, const an_common *cm, int group, const an_clipset *set,
                      const an_manifest *man, const an_decomp *dcs, const int *members, int nm)
{
    int N = 0, nlab = 0;
    for (int m = 0; m < nm; m++) {
        int nw;
        an_whole_segments(&dcs[members[m]], &nw);
        N += nw;
        const char *lab = an_manifest_label(man, set->v[members[m]].member ? set->v[members[m]].member
                                                                           : set->v[members[m]].name);
        nlab += lab && an_action_class(lab) >= 0;
    }
    const an_decomp *d0 = &dcs[members[0]];
    int Ds = an_feature_len(d0), Dr = d0->nrot * d0->M;
    printf("\n== skeleton %d: %d joints with %d rotation channels; %d clips (first %s), %d with a class; "
           "%d whole segments\n", group, d0->njoints, d0->nrot, nm, set->v[members[0]].name, nlab, N);
    if (N < 2) {
        printf("too few segments to evaluate\n");
        return 0;
    }
    item *items = malloc((size_t)N * sizeof *items);
    rep reps[NREP];
    memset(reps, 0, sizeof reps);
    double *raw = malloc((size_t)N * (size_t)Dr * sizeof *raw);
    double *mean = malloc((size_t)Dr * sizeof *mean);
    int q = (int)o->q;
    if (q > N) q = N;
    if (q > Dr) q = Dr;
    double *V = malloc((size_t)q * (size_t)Dr * sizeof *V);
    reps[REP_SISR].D = Ds;
    reps[REP_SISR].X = malloc((size_t)N * (size_t)Ds * sizeof(double));
    reps[REP_SPCA].D = reps[REP_PCA].D = q;
    reps[REP_SPCA].X = malloc((size_t)N * (size_t)q * sizeof(double));
    reps[REP_PCA].X = malloc((size_t)N * (size_t)q * sizeof(double));
    int ret = -1;
    if (!items || !raw || !mean || !V || !reps[0].X || !reps[1].X || !reps[2].X) {
        an_error("out of memory");
        goto done;
    }
    int n = 0;
    for (int m = 0; m < nm; m++) {
        const an_decomp *dc = &dcs[members[m]];
        const an_clip *c = &set->v[members[m]];
        const char *lab = an_manifest_label(man, c->member ? c->member : c->name);
        int cls = lab ? an_action_class(lab) : -1;
        int nw, first = an_whole_segments(dc, &nw);
        for (int s = first; s < first + nw; s++, n++) {
            items[n] = (item){members[m], s, cls};
            memcpy(reps[REP_SISR].X + (size_t)n * Ds, dc->segs[s].w, (size_t)Ds * sizeof(double));
            memcpy(raw + (size_t)n * Dr, dc->segs[s].S, (size_t)Dr * sizeof(double));
        }
    }
    int card = (int)ceil(o->card * Dr);
    if (card < 1) card = 1;
    if (an_pca(raw, N, Dr, q, mean, V, NULL) != 0) {
        an_error("PCA failed (LAPACK dgesdd)");
        goto done;
    }
    an_project(raw, N, Dr, mean, V, q, reps[REP_PCA].X);
    if (an_spca(raw, N, Dr, q, card, mean, V, NULL) != 0) {
        an_error("sparse PCA failed");
        goto done;
    }
    an_project(raw, N, Dr, mean, V, q, reps[REP_SPCA].X);
    printf("sisr: %d values per segment (%d channels x %d; one activation per joint, K = %d); "
           "PCA and sparse PCA: %d components of the %d normalised samples, sparse loadings %d non-zero\n",
           Ds, d0->nrot, d0->fpc, cm->p.K, q, Dr, card);
    run_bullseye(o, members, nm, items, N, reps);
    ret = run_knn(o, group, items, N, reps);
done:
    free(items);
    free(raw);
    free(mean);
    free(V);
    for (int r = 0; r < NREP; r++) free(reps[r].X);
    return ret;
}

int cmd_eval(int argc, char **argv)
{
    enum { O_COMP = 2001, O_CARD, O_SPLITS, O_SEED, O_SVG, O_BYCLIP };
    static const struct option lo[] = {{"manifest", 1, 0, 'm'}, {"components", 1, 0, O_COMP},
                                       {"card", 1, 0, O_CARD},  {"splits", 1, 0, O_SPLITS},
                                       {"seed", 1, 0, O_SEED},  {"svg", 1, 0, O_SVG},
                                       {"by-clip", 0, 0, O_BYCLIP},
                                       {"help", 0, 0, 'h'},     AN_COMMON_LONGOPTS,
                                       {0, 0, 0, 0}};
    an_common cm;
    an_common_init(&cm);
    eval_opts o = {16, 0.1, 10, 1, NULL, 0};
    const char *manifest = NULL;
    long v;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "m:D:h", lo, NULL)) != -1) {
        int r = an_common_option(&cm, "eval", opt, optarg);
        if (r < 0) return 1;
        if (r) continue;
        switch (opt) {
        case 'm': manifest = optarg; break;
        case O_COMP:
            if (an_parse_int(optarg, 1, 4096, &o.q))
                return an_usage_error("eval", "--components: expected 1 to 4096, not '%s'", optarg);
            break;
        case O_CARD:
            if (an_parse_double(optarg, 1e-6, 1.0, &o.card))
                return an_usage_error("eval", "--card: expected a fraction in (0, 1], not '%s'", optarg);
            break;
        case O_SPLITS:
            if (an_parse_int(optarg, 1, 10000, &o.splits))
                return an_usage_error("eval", "--splits: expected 1 to 10000, not '%s'", optarg);
            break;
        case O_SEED:
            if (an_parse_int(optarg, 0, 2147483647L, &v))
                return an_usage_error("eval", "--seed: expected a whole number, not '%s'", optarg);
            o.seed = (unsigned long long)v;
            break;
        case O_SVG: o.svg_dir = optarg; break;
        case O_BYCLIP: o.by_clip = 1; break;
        case 'h': help(); return 0;
        default: return an_usage_error("eval", "bad option");
        }
    }
    if (!manifest) return an_usage_error("eval", "expected --manifest MANIFEST.tsv (the labels)");
    if (optind >= argc) return an_usage_error("eval", "expected at least one SOURCE");
    if (o.svg_dir) {
        struct stat st;
        if (stat(o.svg_dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
            an_error("%s: %s", o.svg_dir, stat(o.svg_dir, &st) != 0 ? strerror(errno) : "not a directory");
            return 1;
        }
    }
    if (an_common_ready(&cm) != 0) return 1;
    an_manifest man;
    char err[1024];
    if (an_manifest_read(manifest, &man, err, sizeof err) != 0) {
        an_error("%s", err);
        an_common_free(&cm);
        return 1;
    }
    an_clipset set = {0};
    an_decomp *dcs = NULL;
    char **keys = NULL;
    int *members = NULL, *grouped = NULL;
    int ret = 1;
    if (an_load(&set, argv + optind, argc - optind) != 0) goto done;
    dcs = calloc(set.n + 1, sizeof *dcs);
    keys = calloc(set.n + 1, sizeof *keys);
    members = malloc((set.n + 1) * sizeof *members);
    grouped = calloc(set.n + 1, sizeof *grouped);
    if (!dcs || !keys || !members || !grouped) {
        an_error("out of memory");
        goto done;
    }
    for (size_t i = 0; i < set.n; i++) {
        if (an_decompose_clip(&cm, &set.v[i], &dcs[i]) != 0) goto done;
        if (!(keys[i] = an_skeleton_key(&set.v[i].h))) {
            an_error("out of memory");
            goto done;
        }
    }
    printf("# sisr-analyze eval: %zu clips, labels from %s; classes: walk run jump dance box kick; seed %llu\n",
           set.n, manifest, o.seed);
    int group = 0;
    for (size_t i = 0; i < set.n; i++) {
        if (grouped[i]) continue;
        int nm = 0;
        for (size_t j = i; j < set.n; j++)
            if (!grouped[j] && strcmp(keys[j], keys[i]) == 0) {
                grouped[j] = 1;
                members[nm++] = (int)j;
            }
        if (eval_group(&o, &cm, ++group, &set, &man, dcs, members, nm) != 0) goto done;
    }
    ret = fflush(stdout) == 0 && !ferror(stdout) ? 0 : 1;
    if (ret) an_error("standard output: write error");
done:
    for (size_t i = 0; dcs && i < set.n; i++) an_decomp_free(&dcs[i]);
    for (size_t i = 0; keys && i < set.n; i++) free(keys[i]);
    free(dcs);
    free(keys);
    free(members);
    free(grouped);
    an_clipset_free(&set);
    an_manifest_free(&man);
    an_common_free(&cm);
    return ret;
}
