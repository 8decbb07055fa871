/*
 * sisr_bench.c - sisr-bench [--codecs LIST] [--points N] [--playback] [--out DIR] FILES|DIRS
 *
 * --playback adds the players' timing (bench.h bench_play_timer: sequential, random-time and
 * local-quaternion ns per pose) of the codecs that have one, and its table in report.md.
 *
 * Sweeps every codec over its settings on every clip, each run (encode, decode, metrics) in a
 * child process so that its peak memory is its own and a crash of one baseline costs one
 * record, not the benchmark.  Writes DIR/results.csv (one row per clip, codec and setting),
 * DIR/report.md (matched-error tables per dataset, speed, published numbers) and
 * DIR/plot-*.svg.  A progress line goes to stderr.
 */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench.h"
#include "report.h"
#include "sisr.h"

/* ACL (codec_acl.cpp) is linked only when ../shared/third_party was found (Makefile): a weak
 * reference, NULL otherwise, and then skipped. */
extern const bench_codec bench_codec_acl __attribute__((weak));
extern const bench_codec bench_codec_acl_nopre __attribute__((weak));

static const bench_codec *const ALL[] = {
    &bench_codec_sisr, &bench_codec_sisr_rd, &bench_codec_sisr_fk, &bench_codec_sisr_fk_range, &bench_codec_sisr_model, &bench_codec_predictive,
    &bench_codec_resample,
    &bench_codec_wavelet, &bench_codec_zfp, &bench_codec_arikan, &bench_codec_acl,
    &bench_codec_acl_nopre, &bench_codec_xz, &bench_codec_zstd, &bench_codec_gzip,
    &bench_codec_gauss_rd,
};
#define NALL (sizeof ALL / sizeof ALL[0])
#define MAX_SETTINGS 256

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ------------------------------------------------------------------ files */

typedef struct {
    char **path, **name;
    size_t n, cap;
} file_list;

static void add_file(file_list *l, const char *path, const char *name)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 64;
        l->path = realloc(l->path, l->cap * sizeof *l->path);
        l->name = realloc(l->name, l->cap * sizeof *l->name);
        if (!l->path || !l->name) { perror("sisr-bench"); exit(2); }
    }
    l->path[l->n] = strdup(path);
    l->name[l->n] = strdup(name);
    l->n++;
}

static int has_bvh_suffix(const char *s)
{
    size_t n = strlen(s);
    return n > 4 && (!strcmp(s + n - 4, ".bvh") || !strcmp(s + n - 4, ".BVH"));
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every *.bvh below dir, in name order; name = path relative to dir's parent (so the
 * dataset, the clip's folder, is part of it). */
static void walk(file_list *l, const char *dir, const char *rel)
{
    DIR *d = opendir(dir);
    if (!d) { fprintf(stderr, "sisr-bench: %s: %s\n", dir, strerror(errno)); exit(2); }
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        if (n == cap) { cap = cap ? 2 * cap : 32; names = realloc(names, cap * sizeof *names); }
        names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, n, sizeof *names, cmp_str);
    for (size_t i = 0; i < n; i++) {
        char p[4096], r[4096];
        snprintf(p, sizeof p, "%s/%s", dir, names[i]);
        snprintf(r, sizeof r, "%s%s%s", rel, *rel ? "/" : "", names[i]);
        struct stat st;
        if (stat(p, &st) == 0 && S_ISDIR(st.st_mode)) walk(l, p, r);
        else if (has_bvh_suffix(names[i])) add_file(l, p, r);
        free(names[i]);
    }
    free(names);
}

/* ------------------------------------------------------------------ one run */

typedef struct {
    int rc;
    size_t bytes;
    double enc_s, dec_s;
    double pose_ns; /* bench_pose_timer's, 0 if none */
    double play_ns[BENCH_PLAY_MODES]; /* bench_play_timer's (--playback), 0 if none */
    bench_errors err;
    char msg[200];
} run_result;

static long rss_kb(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, res = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &res) != 2) res = 0;
        fclose(f);
    }
    return res * (sysconf(_SC_PAGESIZE) / 1024);
}

static int playback; /* --playback */

static void child_run(const bench_codec *cd, const bench_clip *c, const bench_setting *s,
                      void *ctx, int fd, long *base_kb)
{
    run_result r;
    memset(&r, 0, sizeof r);
    *base_kb = rss_kb();
    unsigned char *buf = NULL;
    size_t len = 0;
    double t0 = now();
    r.rc = cd->encode(c, s, ctx, &buf, &len);
    double t1 = now();
    double *v = malloc((c->n ? c->n : 1) * (size_t)(c->C ? c->C : 1) * sizeof *v);
    if (r.rc == SISR_OK && !v) r.rc = SISR_E_NOMEM;
    if (r.rc == SISR_OK) r.rc = cd->decode(c, s, ctx, buf, len, v);
    double t2 = now();
    if (r.rc == SISR_OK) r.rc = bench_metrics(&c->h, c->n, c->v, v, &r.err);
    if (r.rc == SISR_OK) bench_errors_in_cm(&c->h, &r.err);
    bench_pose_fn pose = bench_pose_timer(cd);
    if (r.rc == SISR_OK && pose) {
        r.pose_ns = pose(c, s, ctx, buf, len);
        if (!(r.pose_ns > 0)) r.pose_ns = 0;
    }
    bench_play_fn play = playback ? bench_play_timer(cd) : NULL;
    for (int m = 0; r.rc == SISR_OK && play && m < BENCH_PLAY_MODES; m++) {
        r.play_ns[m] = play(c, s, ctx, buf, len, m);
        if (!(r.play_ns[m] > 0)) r.play_ns[m] = 0;
    }
    if (r.rc) snprintf(r.msg, sizeof r.msg, "%s", sisr_error_name(r.rc));
    r.bytes = len;
    r.enc_s = t1 - t0;
    r.dec_s = t2 - t1;
    /* the base RSS travels first so the parent can subtract it */
    if (write(fd, base_kb, sizeof *base_kb) != (ssize_t)sizeof *base_kb ||
        write(fd, &r, sizeof r) != (ssize_t)sizeof r)
        _exit(3);
    _exit(0);
}

static int run_one(const bench_codec *cd, const bench_clip *c, const bench_setting *s, void *ctx,
                   run_result *r, double *peak_kb)
{
    int p[2];
    if (pipe(p) != 0) return -1;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        close(p[0]);
        long base;
        child_run(cd, c, s, ctx, p[1], &base);
    }
    close(p[1]);
    long base = 0;
    ssize_t g1 = read(p[0], &base, sizeof base);
    ssize_t g2 = g1 == (ssize_t)sizeof base ? read(p[0], r, sizeof *r) : 0;
    close(p[0]);
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) < 0) return -1;
    if (g2 != (ssize_t)sizeof *r || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        memset(r, 0, sizeof *r);
        r->rc = SISR_E_GENERIC;
        snprintf(r->msg, sizeof r->msg, "run crashed (status %d)", status);
    }
    *peak_kb = (double)(ru.ru_maxrss - base > 0 ? ru.ru_maxrss - base : 0);
    return 0;
}

/* ------------------------------------------------------------------ main */

static void usage(void)
{
    fprintf(stderr, "usage: sisr-bench [--codecs LIST] [--points N] [--playback] [--out DIR] FILES|DIRS...\n"
                    "codecs:");
    for (size_t i = 0; i < NALL; i++)
        if (ALL[i]) fprintf(stderr, " %s", ALL[i]->name);
    fprintf(stderr, "\n");
    exit(2);
}

int main(int argc, char **argv)
{
    const char *codecs_arg = NULL, *out_dir = "bench-results";
    int points = 8;
    file_list files = {0};
    char command[2048] = "sisr-bench";
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--codecs") && i + 1 < argc) codecs_arg = argv[++i];
        else if (!strcmp(a, "--points") && i + 1 < argc) points = atoi(argv[++i]);
        else if (!strcmp(a, "--out") && i + 1 < argc) out_dir = argv[++i];
        else if (!strcmp(a, "--playback")) playback = 1;
        else if (!strcmp(a, "-h") || !strcmp(a, "--help")) usage();
        else if (a[0] == '-') usage();
        else {
            struct stat st;
            if (stat(a, &st) != 0) { fprintf(stderr, "sisr-bench: %s: %s\n", a, strerror(errno)); return 2; }
            if (S_ISDIR(st.st_mode)) {
                /* names keep the folder given, so a clip's dataset is its own folder
                 * whether the argument is the dataset or a folder of datasets */
                char base[1024];
                snprintf(base, sizeof base, "%s", a);
                size_t bl = strlen(base);
                while (bl > 1 && base[bl - 1] == '/') base[--bl] = 0;
                const char *b = strrchr(base, '/');
                walk(&files, a, b ? b + 1 : base);
            }
            else {
                /* a file: its dataset is its folder */
                char rel[4096];
                const char *sl = strrchr(a, '/');
                if (sl) {
                    const char *prev = sl;
                    while (prev > a && prev[-1] != '/') prev--;
                    snprintf(rel, sizeof rel, "%s", prev);
                } else {
                    snprintf(rel, sizeof rel, "./%s", a);
                }
                add_file(&files, a, rel);
            }
        }
    }
    for (int i = 1; i < argc; i++) { /* the command line, for the report */
        size_t l = strlen(command);
        if (l + strlen(argv[i]) + 2 < sizeof command) snprintf(command + l, sizeof command - l, " %s", argv[i]);
    }
    if (points < 2 || points > 64) { fprintf(stderr, "sisr-bench: --points must be 2..64\n"); return 2; }
    if (files.n == 0) usage();
    const bench_codec *sel[NALL];
    int nsel = 0;
    for (size_t i = 0; i < NALL; i++) {
        if (!ALL[i]) continue;
        if (codecs_arg) {
            char list[512];
            snprintf(list, sizeof list, ",%s,", codecs_arg);
            char key[64];
            snprintf(key, sizeof key, ",%s,", ALL[i]->name);
            if (!strstr(list, key)) continue;
        }
        sel[nsel++] = ALL[i];
    }
    if (nsel == 0) { fprintf(stderr, "sisr-bench: no codec selected\n"); usage(); }
    if (mkdir(out_dir, 0777) != 0 && errno != EEXIST) { fprintf(stderr, "sisr-bench: %s: %s\n", out_dir, strerror(errno)); return 2; }

    /* load every clip */
    bench_clip *clips = calloc(files.n, sizeof *clips);
    if (!clips) return 2;
    for (size_t i = 0; i < files.n; i++) {
        char err[512];
        if (bench_clip_load(&clips[i], files.path[i], files.name[i], err, sizeof err)) {
            fprintf(stderr, "sisr-bench: %s\n", err);
            return 1;
        }
    }
    /* datasets */
    const char *ds[64];
    int nds = 0;
    for (size_t i = 0; i < files.n && nds < 64; i++) {
        int k = 0;
        while (k < nds && strcmp(ds[k], clips[i].dataset)) k++;
        if (k == nds) ds[nds++] = clips[i].dataset;
    }
    /* the runs */
    size_t total = 0;
    bench_setting *sets = malloc(MAX_SETTINGS * sizeof *sets);
    int *nset = calloc((size_t)nsel, sizeof *nset);
    bench_setting (*all_sets)[MAX_SETTINGS] = calloc((size_t)nsel, sizeof *all_sets);
    if (!sets || !nset || !all_sets) return 2;
    for (int c = 0; c < nsel; c++) {
        nset[c] = sel[c]->settings(points, all_sets[c], MAX_SETTINGS);
        total += (size_t)nset[c] * files.n;
    }
    bench_record *rec = calloc(total ? total : 1, sizeof *rec);
    if (!rec) return 2;
    size_t nrec = 0, done = 0;
    int tty = isatty(2);
    double start = now();
    for (int d = 0; d < nds; d++) {
        const bench_clip **dc = malloc(files.n * sizeof *dc);
        int ndc = 0;
        for (size_t i = 0; i < files.n; i++)
            if (!strcmp(clips[i].dataset, ds[d])) dc[ndc++] = &clips[i];
        for (int c = 0; c < nsel; c++)
            for (int s = 0; s < nset[c]; s++) {
                const bench_setting *st = &all_sets[c][s];
                void *ctx = NULL;
                size_t shared = 0;
                int prc = sel[c]->prepare ? sel[c]->prepare(dc, ndc, st, &ctx, &shared) : SISR_OK;
                for (int k = 0; k < ndc; k++) {
                    const bench_clip *cl = dc[k];
                    bench_record *x = &rec[nrec++];
                    snprintf(x->dataset, sizeof x->dataset, "%s", cl->dataset);
                    snprintf(x->clip, sizeof x->clip, "%s", cl->name);
                    snprintf(x->codec, sizeof x->codec, "%s", sel[c]->name);
                    snprintf(x->setting, sizeof x->setting, "%s", st->label);
                    x->param = st->param;
                    x->setting_index = s;
                    x->frames = cl->n;
                    x->channels = (size_t)cl->C;
                    x->seconds = (double)cl->n * cl->h.frame_time;
                    x->bvh_bytes = (double)cl->text_len;
                    x->f32_bytes = 4.0 * (double)cl->n * (double)cl->C;
                    x->shared_bytes = (double)shared;
                    x->lossless = sel[c]->lossless;
                    run_result r;
                    double peak = 0;
                    if (prc != SISR_OK) {
                        x->failed = 1;
                        fprintf(stderr, "\nsisr-bench: %s %s on %s: prepare failed: %s\n", sel[c]->name, st->label, ds[d], sisr_error_name(prc));
                    } else if (run_one(sel[c], cl, st, ctx, &r, &peak) != 0 || r.rc != SISR_OK) {
                        x->failed = 1;
                        fprintf(stderr, "\nsisr-bench: %s %s on %s: %s\n", sel[c]->name, st->label, cl->name, r.msg);
                    } else {
                        x->bytes = (double)r.bytes;
                        x->enc_s = r.enc_s;
                        x->dec_s = r.dec_s;
                        x->pose_ns = r.pose_ns;
                        memcpy(x->play_ns, r.play_ns, sizeof x->play_ns);
                        x->peak_kb = peak;
                        x->err = r.err;
                    }
                    done++;
                    if (tty || done == total || done % 50 == 0) {
                        double el = now() - start;
                        int w = 30, f = (int)(w * (double)done / (double)total);
                        fprintf(stderr, "%s[%.*s%*s] %zu/%zu runs, %s %s, %.0f s elapsed, ~%.0f s left%s",
                                tty ? "\r" : "", f, "##############################", w - f, "", done, total,
                                sel[c]->name, ds[d], el, done ? el * (double)(total - done) / (double)done : 0,
                                tty ? "   " : "\n");
                    }
                }
                if (ctx && sel[c]->free_shared) sel[c]->free_shared(ctx);
            }
        free(dc);
    }
    if (tty) fprintf(stderr, "\n");
    char path[1024];
    snprintf(path, sizeof path, "%s/results.csv", out_dir);
    FILE *csv = fopen(path, "w");
    int rc = !csv || bench_write_csv(csv, rec, nrec) != 0;
    if (csv && fclose(csv) != 0) rc = 1;
    if (bench_write_report(out_dir, rec, nrec, sel, nsel, command) != 0) rc = 1;
    if (rc) fprintf(stderr, "sisr-bench: writing %s failed\n", out_dir);
    else fprintf(stderr, "sisr-bench: %zu runs in %.0f s; wrote %s/results.csv, report.md, plot-*.svg\n", nrec, now() - start, out_dir);
    for (size_t i = 0; i < files.n; i++) {
        bench_clip_free(&clips[i]);
        free(files.path[i]);
        free(files.name[i]);
    }
    free(files.path);
    free(files.name);
    free(clips);
    free(rec);
    free(sets);
    free(nset);
    free(all_sets);
    return rc;
}
