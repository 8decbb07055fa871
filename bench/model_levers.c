/*
 * bench/model_levers.c - the sparse model's levers, measured one by one (issue 3): for every
 * clip, level and encoder setting, the bytes of --method predictive, sisr (the model on
 * every rotation channel) and auto (the model per block and channel only where it pays),
 * through the public API.  Output: one CSV row per (clip, level, setting) on stdout.
 *
 *   model_levers [-m] [-l LEVELS] [-D dict.sisd] FILE.bvh...
 *
 * -b measures the base setting only.  -m adds a Markdown summary: per dataset (a path containing "bandai", else CMU), setting and
 * level, the median over the clips of sisr / predictive and of (sisr - its activation
 * bytes) / predictive, i.e. what the model would cost if its activations were free, and the
 * largest auto / predictive.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <time.h>

#include "sisr.h"

typedef struct {
    const char *name;
    int param;
    double value;
    int param2; /* a second setting (0: none), for combinations */
    double value2;
    int param3;
    double value3;
} lever;

/* "base" is the default setting; every other row changes one parameter from it. */
static const lever LEVERS[] = {
    {"base", 0, 0, 0, 0, 0, 0},
    {"K=4 coherent (paper)", SISR_P_MODEL_K, 4, 0, 0, 0, 0},
    {"rho=0.25", SISR_P_MODEL_RHO, 0.25, 0, 0, 0, 0},
    {"rho=1", SISR_P_MODEL_RHO, 1, 0, 0, 0, 0},
    {"rho=2", SISR_P_MODEL_RHO, 2, 0, 0, 0, 0},
    {"instance=16 samples", SISR_P_MODEL_INST_LEN, 16, 0, 0, 0, 0},
    {"instance=64 samples", SISR_P_MODEL_INST_LEN, 64, 0, 0, 0, 0},
    {"speed=per instance (paper)", SISR_P_MODEL_SPEED, 1, 0, 0, 0, 0},
    {"smoother off", SISR_P_MODEL_SMOOTH, 0, 0, 0, 0, 0},
    {"weights step 1", SISR_P_MODEL_WEXP, 0, 0, 0, 0, 0},
    {"weights step 1/16", SISR_P_MODEL_WEXP, 4, 0, 0, 0, 0},
    {"target 0.5 deg", SISR_P_MODEL_TARGET, 0.5, 0, 0, 0, 0},
    {"free weights only", SISR_P_MODEL_FORM, 0, 0, 0, 0, 0},
    {"times per channel (not shared)", SISR_P_MODEL_SHARED, 0, 0, 0, 0, 0},
    {"Eq. 1 form only (fixed combination)", SISR_P_MODEL_FORM, 1, 0, 0, 0, 0},
    {"atoms as OMP found them (no rate choice)", SISR_P_MODEL_RATE, 0, 0, 0, 0, 0},
    {"Eq. 1 K=4 by rate", SISR_P_MODEL_FORM, 1, SISR_P_MODEL_K, 4, SISR_P_MODEL_RATE, 1},
    {"paper: K=4 per-instance rho=1", SISR_P_MODEL_K, 4, SISR_P_MODEL_SPEED, 1, SISR_P_MODEL_RHO, 1},
    {"sparsest: instance=16 rho=0.25 step 1", SISR_P_MODEL_INST_LEN, 16, SISR_P_MODEL_RHO, 0.25, SISR_P_MODEL_WEXP, 0},
    {"instance=8 rho=0.25", SISR_P_MODEL_INST_LEN, 8, SISR_P_MODEL_RHO, 0.25, 0, 0},
};
#define NLEVERS (sizeof LEVERS / sizeof LEVERS[0])

static size_t nlevers = NLEVERS; /* -b: 1 */
static unsigned char *g_dict;
static size_t g_dict_len;

static sisr_cstats g_stats; /* of the last compression */

static long compress_size(const char *path, int level, int method, const lever *lv, double *secs)
{
    FILE *in = fopen(path, "rb");
    FILE *out = tmpfile();
    sisr_cctx *c = sisr_cctx_create();
    if (!in || !out || !c) { perror(path); exit(2); }
    sisr_cctx_set_param(c, SISR_P_LEVEL, level);
    sisr_cctx_set_param(c, SISR_P_METHOD, method);
    if (lv && lv->param) sisr_cctx_set_param(c, (sisr_param)lv->param, lv->value);
    if (lv && lv->param2) sisr_cctx_set_param(c, (sisr_param)lv->param2, lv->value2);
    if (lv && lv->param3) sisr_cctx_set_param(c, (sisr_param)lv->param3, lv->value3);
    if (g_dict && sisr_cctx_load_dictionary(c, g_dict, g_dict_len)) { fprintf(stderr, "bad dictionary\n"); exit(2); }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = sisr_compress_stream(c, in, path, out);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (rc) { fprintf(stderr, "%s: %s\n", path, sisr_cctx_message(c)); exit(2); }
    long size = ftell(out);
    sisr_cctx_stats(c, &g_stats);
    /* every file is decoded again: the bench never reports a size of a file that fails */
    rewind(out);
    sisr_dctx *d = sisr_dctx_create();
    if (g_dict) sisr_dctx_load_dictionary(d, g_dict, g_dict_len);
    if (sisr_decompress_stream(d, out, NULL)) { fprintf(stderr, "%s: decode failed: %s\n", path, sisr_dctx_message(d)); exit(2); }
    sisr_dctx_free(d);
    if (secs) *secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    sisr_cctx_free(c);
    fclose(in);
    fclose(out);
    return size;
}

/* ------------------------------------------------------------------ summary (-m) */

typedef struct {
    int bandai, level;
    size_t lever;
    double sisr, resid, autor;
    uint64_t auto_blocks;
} result;

static result *g_res;
static size_t g_nres, g_capres;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
    return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Markdown: per dataset, setting and level the median size ratios to predictive. */
static void summary(const int *levels, int nl)
{
    double *v = malloc((g_nres + 1) * sizeof *v), *w = malloc((g_nres + 1) * sizeof *w);
    printf("\n| dataset | setting |");
    for (int l = 0; l < nl; l++) printf(" -%d sisr | -%d residual only | -%d auto (max) |", levels[l], levels[l], levels[l]);
    printf("\n|---|---|");
    for (int l = 0; l < nl; l++) printf("---|---|---|");
    printf("\n");
    for (int ds = 0; ds < 2; ds++)
        for (size_t k = 0; k < nlevers; k++) {
            printf("| %s | %s |", ds ? "bandai" : "cmu", LEVERS[k].name);
            for (int l = 0; l < nl; l++) {
                size_t n = 0;
                double amax = 0;
                uint64_t blocks = 0;
                for (size_t i = 0; i < g_nres; i++) {
                    const result *r = &g_res[i];
                    if (r->bandai != ds || r->level != levels[l] || r->lever != k) continue;
                    v[n] = r->sisr;
                    w[n++] = r->resid;
                    if (r->autor > amax) amax = r->autor;
                    blocks += r->auto_blocks;
                }
                double ms = median(v, n), mr = median(w, n);
                printf(" %.3f | %.3f | %.4f%s |", ms, mr, amax, blocks ? " (model used)" : "");
            }
            printf("\n");
        }
    free(v);
    free(w);
}

int main(int argc, char **argv)
{
    int want_summary = 0;
    int levels[9] = {3, 6, 9}, nl = 3, i = 1;
    for (; i < argc && argv[i][0] == '-'; i++) {
        if (!strcmp(argv[i], "-l") && i + 1 < argc) {
            nl = 0;
            for (char *p = argv[++i]; *p && nl < 9; p++)
                if (*p >= '1' && *p <= '9') levels[nl++] = *p - '0';
        } else if (!strcmp(argv[i], "-m")) {
            want_summary = 1;
        } else if (!strcmp(argv[i], "-b")) {
            nlevers = 1; /* the base setting only */
        } else if (!strcmp(argv[i], "-D") && i + 1 < argc) {
            FILE *f = fopen(argv[++i], "rb");
            if (!f) { perror(argv[i]); return 2; }
            g_dict = malloc(1 << 20);
            g_dict_len = fread(g_dict, 1, 1 << 20, f);
            fclose(f);
        } else {
            fprintf(stderr, "usage: model_levers [-m] [-b] [-l LEVELS] [-D dict.sisd] FILE.bvh...\n");
            return 2;
        }
    }
    /* sisr_model: bytes of activations in the sisr file (sisr - sisr_model = its residual);
     * auto_model_blocks: blocks auto coded with the model */
    printf("clip,level,setting,predictive,sisr,auto,sisr_model,auto_model_blocks,sec_predictive,sec_auto\n");
    for (; i < argc; i++)
        for (int l = 0; l < nl; l++) {
            double tp, ta;
            long p = compress_size(argv[i], levels[l], SISR_METHOD_PREDICTIVE, NULL, &tp);
            for (size_t k = 0; k < nlevers; k++) {
                long s = compress_size(argv[i], levels[l], SISR_METHOD_SISR, &LEVERS[k], NULL);
                uint64_t sm = g_stats.model_bytes;
                long a = compress_size(argv[i], levels[l], SISR_METHOD_AUTO, &LEVERS[k], &ta);
                printf("%s,%d,%s,%ld,%ld,%ld,%llu,%llu,%.4f,%.4f\n", argv[i], levels[l], LEVERS[k].name, p, s, a,
                       (unsigned long long)sm, (unsigned long long)g_stats.model_blocks, tp, ta);
                fflush(stdout);
                if (g_nres == g_capres) {
                    g_capres = g_capres ? 2 * g_capres : 256;
                    g_res = realloc(g_res, g_capres * sizeof *g_res);
                    if (!g_res) return 2;
                }
                result r = {strstr(argv[i], "bandai") != NULL, levels[l], k, (double)s / (double)p,
                            (double)(s - (long)sm) / (double)p, (double)a / (double)p, g_stats.model_blocks};
                g_res[g_nres++] = r;
            }
        }
    if (want_summary) summary(levels, nl);
    return 0;
}
