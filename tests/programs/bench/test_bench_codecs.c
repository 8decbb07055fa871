/*
 * test_bench_codecs.c - the benchmark's codecs of programs/bench/codec_sisr.c, codec_resample.c,
 * codec_zfp.c and codec_lossless.c behind the bench_codec interface (programs/bench/bench.h).
 *
 *   settings    every codec's list is non-empty, within max, labelled, and ordered from the
 *               most accurate setting to the smallest (sisr and zfp: increasing bound;
 *               resample: e increasing, then R decreasing; lossless: one setting).
 *   round trip  corpus/bvh/walk.bvh and run.bvh (make corpus) at every setting: the decoded
 *               values checked here with code of this file only:
 *                 sisr, sisr-model, predictive  wrap-aware rotation error <= e on every value,
 *                     positions within sisr's automatic bound S * 0.1 * e * pi / 180 (S the
 *                     rest pose's bounding-box diagonal, computed here);
 *                 zfp  the same with the tolerance t;
 *                 xz, zstd, gzip  the very values of the file;
 *                 resample  finite, max rotation error <= 45 deg and mean <= e + 0.5 deg
 *                     (with segments and whole).
 *   determinism the same bytes from two encodes (first and last setting).
 *   resample    smaller than the predictive coder at one e; a clip whose Euler triples switch
 *               every 7 frames comes back in the file's own branches.
 *   damage      the first half of a stream, or a stream with its first byte changed, is an
 *               error, not a crash (for the codecs that own their framing).
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "bvh.h"
#include "check.h"
#include "sisr.h"

#define PI 3.14159265358979323846
#define MAX_SETTINGS 64

enum { K_BOUND, K_TOL, K_LOSSLESS, K_RESAMPLE };

typedef struct {
    const bench_codec *codec;
    int kind;
    int points; /* asked of settings() for the round trips */
} codec_case;

static const codec_case CASES[] = {
    {&bench_codec_sisr, K_BOUND, 4},
    {&bench_codec_sisr_model, K_BOUND, 3},
    {&bench_codec_predictive, K_BOUND, 6},
    {&bench_codec_zfp, K_TOL, 6},
    {&bench_codec_resample, K_RESAMPLE, 4},
    {&bench_codec_xz, K_LOSSLESS, 1},
    {&bench_codec_zstd, K_LOSSLESS, 1},
    {&bench_codec_gzip, K_LOSSLESS, 1},
};
#define NCASES ((int)(sizeof CASES / sizeof CASES[0]))

/* ------------------------------------------------------------------ reference helpers */

static double wrap_err(double a, double b)
{
    double d = fmod(fabs(a - b), 360.0);
    return d > 180.0 ? 360.0 - d : d;
}

/* The rest pose's bounding-box diagonal: offsets summed down the tree. */
static double rest_diagonal(const bvh_header *h)
{
    double *p = calloc((size_t)(h->nnodes > 0 ? h->nnodes : 1) * 3, sizeof *p);
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    if (!p) return 0;
    for (int i = 0; i < h->nnodes; i++)
        for (int k = 0; k < 3; k++) {
            int par = h->nodes[i].parent;
            p[3 * i + k] = h->nodes[i].offset[k] + (par >= 0 ? p[3 * par + k] : 0.0);
            if (p[3 * i + k] < lo[k]) lo[k] = p[3 * i + k];
            if (p[3 * i + k] > hi[k]) hi[k] = p[3 * i + k];
        }
    free(p);
    if (h->nnodes <= 0) return 0;
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

static void rotation_flags(const bvh_header *h, unsigned char *rot)
{
    memset(rot, 0, (size_t)h->nchannels);
    for (int i = 0; i < h->nnodes; i++)
        for (int j = 0; j < h->nodes[i].nch; j++)
            rot[h->nodes[i].first_channel + j] = BVH_IS_ROT(h->nodes[i].ch[j]) ? 1 : 0;
}

typedef struct {
    double rot_max, rot_mean, pos_max;
    int finite, identical;
} errs;

static errs compare(const bench_clip *c, const double *d)
{
    errs e = {0, 0, 0, 1, 1};
    unsigned char *rot = malloc((size_t)(c->C > 0 ? c->C : 1));
    if (!rot) { e.finite = 0; return e; }
    rotation_flags(&c->h, rot);
    size_t nrot = 0, N = c->n * (size_t)c->C;
    for (size_t i = 0; i < N; i++) {
        double o = c->v[i], x = d[i];
        if (!isfinite(x)) { e.finite = 0; continue; }
        if (memcmp(&o, &x, sizeof o) != 0) e.identical = 0;
        if (rot[i % (size_t)c->C]) {
            double w = wrap_err(o, x);
            e.rot_mean += w;
            nrot++;
            if (w > e.rot_max) e.rot_max = w;
        } else if (fabs(o - x) > e.pos_max) {
            e.pos_max = fabs(o - x);
        }
    }
    if (nrot) e.rot_mean /= (double)nrot;
    free(rot);
    return e;
}

/* ------------------------------------------------------------------ settings */

static void test_settings(void)
{
    for (int k = 0; k < NCASES; k++) {
        const bench_codec *cd = CASES[k].codec;
        int ok_names = cd->name && cd->name[0] && cd->about && cd->about[0] && cd->settings &&
                       cd->encode && cd->decode &&
                       cd->lossless == (CASES[k].kind == K_LOSSLESS);
        CHECKF(ok_names, "%s: name, about, functions, lossless flag", cd->name);
        static const int POINTS[] = {1, 2, 4, 8, 16, 64};
        for (size_t q = 0; q < sizeof POINTS / sizeof POINTS[0]; q++) {
            bench_setting s[MAX_SETTINGS];
            memset(s, 0, sizeof s);
            int n = cd->settings(POINTS[q], s, MAX_SETTINGS);
            int ok = n >= 1 && n <= MAX_SETTINGS;
            for (int i = 0; ok && i < n; i++) {
                ok = s[i].label[0] != 0 && memchr(s[i].label, 0, sizeof s[i].label) &&
                     isfinite(s[i].param) && s[i].param > 0;
                if (!ok || i == 0) continue;
                switch (CASES[k].kind) {
                case K_BOUND:
                case K_TOL: ok = s[i].param > s[i - 1].param; break;
                case K_RESAMPLE: { /* param = 10000 whole + 100 R + e */
                    double w0 = s[i - 1].param >= 10000, w1 = s[i].param >= 10000;
                    double p0 = s[i - 1].param - 10000 * w0, p1 = s[i].param - 10000 * w1;
                    double r0 = floor(p0 / 100), r1 = floor(p1 / 100);
                    double e0 = p0 - 100 * r0, e1 = p1 - 100 * r1;
                    ok = e1 > e0 + 1e-9 ||
                         (fabs(e1 - e0) <= 1e-9 && (r1 < r0 || (r1 == r0 && w1 > w0)));
                    ok = ok && (strstr(s[i].label, "whole") != NULL) == (w1 != 0);
                    break;
                }
                default: ok = 0;
                }
            }
            if (CASES[k].kind == K_LOSSLESS) ok = ok && n == 1;
            if (CASES[k].kind == K_BOUND || CASES[k].kind == K_TOL)
                ok = ok && n == POINTS[q] && (n == 1 || (s[0].param < 0.02 && s[n - 1].param >= 4));
            CHECKF(ok, "%s: settings(%d) gives %d, labelled and ordered", cd->name, POINTS[q], n);
        }
        bench_setting few[2];
        int n2 = cd->settings(64, few, 2);
        CHECKF(n2 >= 1 && n2 <= 2, "%s: settings() respects max (%d of 2)", cd->name, n2);
    }
}

/* ------------------------------------------------------------------ round trips */

static void test_clip(const char *path)
{
    bench_clip c;
    char err[256];
    if (bench_clip_load(&c, path, path, err, sizeof err) != SISR_OK) {
        SKIP(path, "cannot load (run make corpus)");
        return;
    }
    double S = rest_diagonal(&c.h);
    double *d = malloc(sizeof *d * c.n * (size_t)c.C);
    if (!CHECK(d != NULL, "alloc")) { bench_clip_free(&c); return; }
    for (int k = 0; k < NCASES; k++) {
        const bench_codec *cd = CASES[k].codec;
        bench_setting s[MAX_SETTINGS];
        int ns = cd->settings(CASES[k].points, s, MAX_SETTINGS);
        int all_ok = 1, det_ok = 1, dmg_ok = 1;
        char why[256] = "";
        for (int i = 0; i < ns; i++) {
            unsigned char *b = NULL, *b2 = NULL;
            size_t len = 0, len2 = 0;
            int rc = cd->encode(&c, &s[i], NULL, &b, &len);
            if (rc != SISR_OK || !b || len == 0) {
                all_ok = 0;
                snprintf(why, sizeof why, "%.63s: encode %d", s[i].label, rc);
                free(b);
                continue;
            }
            if (i == 0 || i == ns - 1) {
                rc = cd->encode(&c, &s[i], NULL, &b2, &len2);
                if (rc != SISR_OK || len2 != len || memcmp(b, b2, len) != 0) det_ok = 0;
                free(b2);
            }
            for (size_t j = 0; j < c.n * (size_t)c.C; j++) d[j] = NAN;
            rc = cd->decode(&c, &s[i], NULL, b, len, d);
            if (rc != SISR_OK) {
                all_ok = 0;
                snprintf(why, sizeof why, "%.63s: decode %d", s[i].label, rc);
                free(b);
                continue;
            }
            errs e = compare(&c, d);
            double t = s[i].param, tp = (S > 0 ? S : 1) * 0.1 * t * PI / 180;
            if (tp < 1e-6) tp = 1e-6;
            int ok = e.finite;
            switch (CASES[k].kind) {
            case K_BOUND:
            case K_TOL:
                ok = ok && e.rot_max <= t * (1 + 1e-9) && e.pos_max <= tp * (1 + 1e-9);
                break;
            case K_LOSSLESS: ok = ok && e.identical; break;
            case K_RESAMPLE: {
                double re = t - 100 * floor(t / 100); /* param = 10000 whole + 100 R + e */
                ok = ok && e.rot_max <= 45 && e.rot_mean <= re + 0.5;
                break;
            }
            }
            if (!ok) {
                all_ok = 0;
                snprintf(why, sizeof why,
                         "%.63s: rot max %.6g mean %.6g, pos max %.6g (bound %.6g)", s[i].label,
                         e.rot_max, e.rot_mean, e.pos_max, tp);
            }
            if (i == ns - 1) {
                /* half a stream, and a first byte changed: errors, not crashes */
                if (cd->decode(&c, &s[i], NULL, b, len / 2, d) == SISR_OK) dmg_ok = 0;
                b[0] ^= 0x5A;
                if (cd->decode(&c, &s[i], NULL, b, len, d) == SISR_OK) dmg_ok = 0;
            }
            free(b);
        }
        CHECKF(all_ok, "%s %s: %d settings round-trip within the codec's bound%s%s", path,
               cd->name, ns, why[0] ? ": " : "", why);
        CHECKF(det_ok, "%s %s: encode is deterministic", path, cd->name);
        CHECKF(dmg_ok, "%s %s: a truncated or damaged stream is an error", path, cd->name);
    }
    free(d);
    bench_clip_free(&c);
}

/* A clip whose rotations wrap and switch Euler triples: resample's branch tracking must give
 * the file's own angles back (its per-channel error stays that of a smooth curve). */
static void test_resample_branches(void)
{
    const char *path = "corpus/bvh/walk.bvh";
    bench_clip c;
    char err[256];
    if (bench_clip_load(&c, path, path, err, sizeof err) != SISR_OK) {
        SKIP("resample branches", "cannot load corpus/bvh/walk.bvh (run make corpus)");
        return;
    }
    /* resampling pays: at 15 fps and e = 0.5 smaller than the predictive coder at e = 0.5 */
    {
        bench_setting rs = {"R=15 e=0.5", 1500.5}, ps = {"e=0.5", 0.5};
        unsigned char *b1 = NULL, *b2 = NULL;
        size_t l1 = 0, l2 = 0;
        int r1 = bench_codec_resample.encode(&c, &rs, NULL, &b1, &l1);
        int r2 = bench_codec_predictive.encode(&c, &ps, NULL, &b2, &l2);
        CHECKF(r1 == SISR_OK && r2 == SISR_OK && l1 < l2, "resample: 15 fps is smaller than the "
               "predictive coder at one e (%zu vs %zu bytes)", l1, l2);
        free(b1);
        free(b2);
    }
    /* every 3-angle joint: frames in alternating runs of 7 switched to the equivalent triple
     * (a + 180, 180 - b, c + 180), then wrapped into (-180, 180] */
    size_t C = (size_t)c.C;
    for (int i = 0; i < c.h.nnodes; i++) {
        const bvh_node *nd = &c.h.nodes[i];
        int ch[3], nr = 0;
        for (int j = 0; j < nd->nch; j++)
            if (BVH_IS_ROT(nd->ch[j]) && nr < 3) ch[nr++] = nd->first_channel + j;
        if (nr != 3) continue;
        for (size_t f = 0; f < c.n; f++) {
            if ((f / 7) % 2 == 0) continue;
            double *x = c.v + f * C;
            x[ch[0]] += 180;
            x[ch[1]] = 180 - x[ch[1]];
            x[ch[2]] += 180;
            for (int t = 0; t < 3; t++) x[ch[t]] -= 360 * ceil((x[ch[t]] - 180) / 360);
        }
    }
    bench_setting s = {"R=30 e=0.1", 3000.1};
    unsigned char *b = NULL;
    size_t len = 0;
    double *d = malloc(sizeof *d * c.n * C);
    int rc = d ? bench_codec_resample.encode(&c, &s, NULL, &b, &len) : SISR_E_NOMEM;
    if (rc == SISR_OK) rc = bench_codec_resample.decode(&c, &s, NULL, b, len, d);
    errs e = rc == SISR_OK ? compare(&c, d) : (errs){0, 0, 0, 0, 0};
    CHECKF(rc == SISR_OK && e.finite && e.rot_max < 5, "resample: switched Euler triples come "
           "back in the file's branch (rc %d, max %.3g deg, mean %.3g)", rc, e.rot_max,
           e.rot_mean);
    free(b);
    free(d);
    bench_clip_free(&c);
}

int main(void)
{
    test_settings();
    test_clip("corpus/bvh/walk.bvh");
    test_clip("corpus/bvh/run.bvh");
    test_resample_branches();
    return check_done();
}
