/*
 * cmd_retrieve.c - sisr-analyze retrieve: the clips (or segments) of a collection most
 * similar to a query clip, by the Euclidean distance between activation features
 * (decompose.h).  A clip is described by the mean feature of its whole segments; in segment
 * mode each candidate segment is compared with that same query feature.
 */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "evaluate.h"
#include "sisr.h"

static void help(void)
{
    fputs("Usage: sisr-analyze retrieve [OPTION]... QUERY.bvh --in SOURCE...\n"
          "Ranks the clips of the SOURCEs (BVH files, directories, .sisr archives) by the\n"
          "distance of their activation features to the query's (the mean over the whole\n"
          "action segments).  Only clips with the query's skeleton can be compared; the others\n"
          "are counted and left out.\n\n"
          "  -i, --in SOURCE        where to search (repeatable; required)\n"
          "  -n, --top N            how many results (default 10; 0: all)\n"
          "  -s, --segments         rank single segments instead of clips\n"
          AN_COMMON_HELP
          "  -h, --help             display this help and exit\n", stdout);
}

typedef struct {
    double d;
    int clip, seg;
} hit;

static int hit_cmp(const void *pa, const void *pb)
{
    const hit *a = pa, *b = pb;
    if (a->d != b->d) return a->d < b->d ? -1 : 1;
    if (a->clip != b->clip) return a->clip - b->clip;
    return a->seg - b->seg;
}

int cmd_retrieve(int argc, char **argv)
{
    static const struct option lo[] = {{"in", 1, 0, 'i'},   {"top", 1, 0, 'n'}, {"segments", 0, 0, 's'},
                                       {"help", 0, 0, 'h'}, AN_COMMON_LONGOPTS, {0, 0, 0, 0}};
    an_common cm;
    an_common_init(&cm);
    char **in = calloc((size_t)argc + 1, sizeof *in);
    int nin = 0, segments = 0;
    long top = 10;
    int opt;
    optind = 1;
    if (!in) {
        an_error("out of memory");
        return 1;
    }
    while ((opt = getopt_long(argc, argv, "i:n:sD:h", lo, NULL)) != -1) {
        int r = an_common_option(&cm, "retrieve", opt, optarg);
        if (r < 0) goto usage_fail;
        if (r) continue;
        switch (opt) {
        case 'i': in[nin++] = optarg; break;
        case 'n':
            if (an_parse_int(optarg, 0, 1000000000, &top)) {
                an_usage_error("retrieve", "--top: expected a whole number, not '%s'", optarg);
                goto usage_fail;
            }
            break;
        case 's': segments = 1; break;
        case 'h': help(); free(in); return 0;
        default: an_usage_error("retrieve", "bad option"); goto usage_fail;
        }
    }
    if (argc - optind != 1) {
        an_usage_error("retrieve", "expected one QUERY.bvh");
        goto usage_fail;
    }
    if (nin == 0) {
        an_usage_error("retrieve", "expected --in SOURCE (where to search)");
        goto usage_fail;
    }
    if (an_common_ready(&cm) != 0) goto usage_fail;

    an_clipset qs = {0}, set = {0};
    an_decomp qd = {0};
    an_decomp *cand = NULL;
    hit *hits = NULL;
    double *qf = NULL, *cf = NULL;
    char *qkey = NULL;
    int ret = 1;
    if (an_load(&qs, argv + optind, 1) != 0) goto done;
    if (qs.n != 1) {
        an_error("%s: expected one query clip, found %zu", argv[optind], qs.n);
        goto done;
    }
    if (an_load(&set, in, nin) != 0) goto done;
    if (an_decompose_clip(&cm, &qs.v[0], &qd) != 0) goto done;
    qkey = an_skeleton_key(&qs.v[0].h);
    int D = an_feature_len(&qd);
    qf = malloc((size_t)D * sizeof *qf);
    cf = malloc((size_t)D * sizeof *cf);
    cand = calloc(set.n + 1, sizeof *cand);
    if (!qkey || !qf || !cf || !cand) {
        an_error("out of memory");
        goto done;
    }
    an_clip_feature(&qd, qf);
    size_t nh = 0, cap = 0, other = 0;
    for (size_t i = 0; i < set.n; i++) {
        char *key = an_skeleton_key(&set.v[i].h);
        int same = key && strcmp(key, qkey) == 0;
        free(key);
        if (!same) {
            other++;
            continue;
        }
        if (an_decompose_clip(&cm, &set.v[i], &cand[i]) != 0) goto done;
        int nw, first = an_whole_segments(&cand[i], &nw);
        size_t need = nh + (size_t)(segments ? nw : 1);
        if (need > cap) {
            cap = 2 * need + 16;
            hit *nv = realloc(hits, cap * sizeof *nv);
            if (!nv) {
                an_error("out of memory");
                goto done;
            }
            hits = nv;
        }
        if (segments) {
            for (int s = first; s < first + nw; s++)
                hits[nh++] = (hit){sqrt(an_dist2(qf, cand[i].segs[s].w, D)), (int)i, s};
        } else {
            an_clip_feature(&cand[i], cf);
            hits[nh++] = (hit){sqrt(an_dist2(qf, cf, D)), (int)i, -1};
        }
    }
    if (nh == 0) {
        an_error("no clip of the sources has the skeleton of %s (%zu clips with other skeletons)",
                 qs.v[0].name, other);
        goto done;
    }
    qsort(hits, nh, sizeof *hits, hit_cmp);
    size_t show = top == 0 || (size_t)top > nh ? nh : (size_t)top;
    printf("# query %s: %d segments; %zu candidate %s with its skeleton", qs.v[0].name, qd.nsegs, nh,
           segments ? "segments" : "clips");
    if (other) printf(", %zu clips of other skeletons left out", other);
    printf("\n%4s %10s  %s\n", "rank", "distance", segments ? "clip [frames]" : "clip");
    for (size_t k = 0; k < show; k++) {
        printf("%4zu %10.4f  %s", k + 1, hits[k].d, set.v[hits[k].clip].name);
        if (segments) {
            const an_segment *g = &cand[hits[k].clip].segs[hits[k].seg];
            printf(" [%d, %d)", g->start, g->end);
        }
        putchar('\n');
    }
    ret = fflush(stdout) == 0 && !ferror(stdout) ? 0 : 1;
    if (ret) an_error("standard output: write error");
done:
    if (cand)
        for (size_t i = 0; i < set.n; i++) an_decomp_free(&cand[i]);
    free(cand);
    free(hits);
    free(qf);
    free(cf);
    free(qkey);
    an_decomp_free(&qd);
    an_clipset_free(&qs);
    an_clipset_free(&set);
    an_common_free(&cm);
    free(in);
    return ret;
usage_fail:
    an_common_free(&cm);
    free(in);
    return 1;
}
