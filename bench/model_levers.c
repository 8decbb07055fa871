/*
 * bench/model_levers.c - the sparse model's levers, measured one by one (issue 3): for every
 * clip, level and encoder setting, the bytes of --method predictive, sisr (the model on
 * every rotation channel) and auto (the model per block and channel only where it pays),
 * through the public API.  Output: one CSV row per (clip, level, setting) on stdout.
 *
 *   model_levers [-l LEVELS] [-D dict.sisd] FILE.bvh...
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sisr.h"

typedef struct {
    const char *name;
    int param;
    double value;
} lever;

/* "base" is the default setting; every other row changes one parameter from it. */
static const lever LEVERS[] = {
    {"base", 0, 0},
    {"K=4 coherent (paper)", SISR_P_MODEL_K, 4},
    {"rho=0.25", SISR_P_MODEL_RHO, 0.25},
    {"rho=1", SISR_P_MODEL_RHO, 1},
    {"rho=2", SISR_P_MODEL_RHO, 2},
    {"instance=16 samples", SISR_P_MODEL_INST_LEN, 16},
    {"instance=64 samples", SISR_P_MODEL_INST_LEN, 64},
    {"speed=per instance (paper)", SISR_P_MODEL_SPEED, 1},
    {"smoother off", SISR_P_MODEL_SMOOTH, 0},
    {"weights step 1", SISR_P_MODEL_WEXP, 0},
    {"weights step 1/16", SISR_P_MODEL_WEXP, 4},
    {"target 0.5 deg", SISR_P_MODEL_TARGET, 0.5},
};
#define NLEVERS (sizeof LEVERS / sizeof LEVERS[0])

static unsigned char *g_dict;
static size_t g_dict_len;

static long compress_size(const char *path, int level, int method, const lever *lv, double *secs)
{
    FILE *in = fopen(path, "rb");
    FILE *out = tmpfile();
    sisr_cctx *c = sisr_cctx_create();
    if (!in || !out || !c) { perror(path); exit(2); }
    sisr_cctx_set_param(c, SISR_P_LEVEL, level);
    sisr_cctx_set_param(c, SISR_P_METHOD, method);
    if (lv && lv->param) sisr_cctx_set_param(c, (sisr_param)lv->param, lv->value);
    if (g_dict && sisr_cctx_load_dictionary(c, g_dict, g_dict_len)) { fprintf(stderr, "bad dictionary\n"); exit(2); }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = sisr_compress_stream(c, in, path, out);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (rc) { fprintf(stderr, "%s: %s\n", path, sisr_cctx_message(c)); exit(2); }
    long size = ftell(out);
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

int main(int argc, char **argv)
{
    int levels[9] = {3, 6, 9}, nl = 3, i = 1;
    for (; i < argc && argv[i][0] == '-'; i++) {
        if (!strcmp(argv[i], "-l") && i + 1 < argc) {
            nl = 0;
            for (char *p = argv[++i]; *p && nl < 9; p++)
                if (*p >= '1' && *p <= '9') levels[nl++] = *p - '0';
        } else if (!strcmp(argv[i], "-D") && i + 1 < argc) {
            FILE *f = fopen(argv[++i], "rb");
            if (!f) { perror(argv[i]); return 2; }
            g_dict = malloc(1 << 20);
            g_dict_len = fread(g_dict, 1, 1 << 20, f);
            fclose(f);
        } else {
            fprintf(stderr, "usage: model_levers [-l LEVELS] [-D dict.sisd] FILE.bvh...\n");
            return 2;
        }
    }
    printf("clip,level,setting,predictive,sisr,auto,sec_predictive,sec_auto\n");
    for (; i < argc; i++)
        for (int l = 0; l < nl; l++) {
            double tp, ta;
            long p = compress_size(argv[i], levels[l], SISR_METHOD_PREDICTIVE, NULL, &tp);
            for (size_t k = 0; k < NLEVERS; k++) {
                long s = compress_size(argv[i], levels[l], SISR_METHOD_SISR, &LEVERS[k], NULL);
                long a = compress_size(argv[i], levels[l], SISR_METHOD_AUTO, &LEVERS[k], &ta);
                printf("%s,%d,%s,%ld,%ld,%ld,%.4f,%.4f\n", argv[i], levels[l], LEVERS[k].name, p, s, a, tp, ta);
                fflush(stdout);
            }
        }
    return 0;
}
