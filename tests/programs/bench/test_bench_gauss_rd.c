/*
 * test_bench_gauss_rd.c - the Gaussian R(D) reference row of the benchmark
 * (programs/bench/codec_gauss_rd.c).
 *
 *   settings    2 * points - 1 mean errors, increasing, labelled, capped by max.
 *   exactness   at E = 1e-7 the test channel gives back every value of corpus/bvh/walk.bvh and
 *               jump.bvh within 1e-4 (the PCA and the block DCT are inverted exactly), and of
 *               clips of 1, 2, 63, 64 and 65 frames (the short last block).
 *   AR(1)       a generated clip whose one moving channel is a Gaussian AR(1) process (a = 0.9,
 *               innovation 1 deg, 8192 frames): where the water level is below its whole
 *               spectrum, the Shannon rate is 1/2 log2(1 / theta) bits per sample
 *               (Kolmogorov's formula); the reference must be within 10 % of it, its realised
 *               mean error within 5 % of E; a clip that does not move costs its 9-byte header.
 *   monotone    on walk.bvh the bytes fall and the realised mean error rises with E, and the
 *               mean error never exceeds E by more than 5 %.
 *   determinism the same bytes and the same decoded values twice.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "check.h"

#define PI 3.14159265358979323846

static double wrap_diff(double a, double b)
{
    double d = fmod(fabs(a - b), 360.0);
    return d > 180 ? 360 - d : d;
}

typedef struct {
    size_t bytes;
    double bits, rot_mean, rot_max, pos_max;
    int rc;
} trip;

/* Rotation flags of the clip's channels. */
static int is_rot(const bench_clip *c, int ch)
{
    for (int i = 0; i < c->h.nnodes; i++)
        for (int j = 0; j < c->h.nodes[i].nch; j++)
            if (c->h.nodes[i].first_channel + j == ch) return SISR_IS_ROT(c->h.nodes[i].ch[j]);
    return 0;
}

static trip round_trip(const bench_clip *c, double E, double *dec_out)
{
    trip t = {0};
    bench_setting s = {"t", E};
    unsigned char *b = NULL;
    size_t len = 0;
    t.rc = bench_codec_gauss_rd.encode(c, &s, NULL, &b, &len);
    if (t.rc) return t;
    t.bytes = len;
    memcpy(&t.bits, b + 1, sizeof t.bits); /* little-endian f64 on this machine */
    double *d = calloc(c->n * (size_t)c->C + 1, sizeof *d);
    t.rc = d ? bench_codec_gauss_rd.decode(c, &s, NULL, b, len, d) : SISR_E_NOMEM;
    size_t nr = 0;
    for (size_t i = 0; t.rc == 0 && i < c->n; i++)
        for (int j = 0; j < c->C; j++) {
            double o = c->v[i * (size_t)c->C + (size_t)j], x = d[i * (size_t)c->C + (size_t)j];
            if (!isfinite(x)) t.rc = -100;
            if (is_rot(c, j)) {
                double e = wrap_diff(o, x);
                t.rot_mean += e;
                t.rot_max = fmax(t.rot_max, e);
                nr++;
            } else {
                t.pos_max = fmax(t.pos_max, fabs(o - x));
            }
        }
    if (nr) t.rot_mean /= (double)nr;
    if (dec_out && d) memcpy(dec_out, d, c->n * (size_t)c->C * sizeof *d);
    free(d);
    free(b);
    return t;
}

static int load(bench_clip *c, const char *path)
{
    char err[256];
    return bench_clip_load(c, path, path, err, sizeof err);
}

/* A BVH of one ROOT (3 positions, 3 rotations) and a child joint (3 rotations), n frames;
 * the child's Zrotation is an AR(1) process (seeded), every other channel 0. */
static int write_ar_clip(const char *path, size_t n, double a, double sigma)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f, "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition "
               "Zrotation Xrotation Yrotation\n\tJOINT Chest\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 "
               "Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 10 0\n\t\t}\n\t}\n}\n"
               "MOTION\nFrames: %zu\nFrame Time: 0.008333\n", n);
    uint64_t st = 12345;
    double x = 0;
    for (size_t i = 0; i < n; i++) {
        /* Box-Muller from splitmix64 */
        double u[2];
        for (int k = 0; k < 2; k++) {
            uint64_t z = (st += UINT64_C(0x9E3779B97F4A7C15));
            z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
            z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
            z ^= z >> 31;
            u[k] = ((double)(z >> 11) + 0.5) / 9007199254740992.0;
        }
        double w = sqrt(-2 * log(u[0])) * cos(2 * PI * u[1]);
        x = a * x + sigma * w;
        fprintf(f, "0 0 0 0 0 0 %.6f 0 0\n", x);
    }
    return fclose(f);
}

static void test_settings(void)
{
    bench_setting s[64];
    int k = bench_codec_gauss_rd.settings(8, s, 64);
    CHECKF(k == 15, "15 settings for 8 points (%d)", k);
    int inc = 1;
    for (int i = 1; i < k; i++) inc &= s[i].param > s[i - 1].param && s[i].label[0];
    CHECK(inc && s[0].param > 0, "settings increase from the most accurate, labelled");
    CHECK(bench_codec_gauss_rd.settings(8, s, 5) == 5, "capped by max");
    CHECK(bench_codec_gauss_rd.reference == 1 && !bench_codec_gauss_rd.lossless, "marked as a reference");
}

static void test_exact(const char *path)
{
    bench_clip c;
    if (load(&c, path)) {
        SKIP(path, "cannot load (run make corpus)");
        return;
    }
    trip t = round_trip(&c, 1e-7, NULL);
    CHECKF(t.rc == 0 && t.rot_max < 1e-4 && t.pos_max < 1e-4, "%s: E 1e-7 gives the values back (rot %.3g, pos %.3g)",
           path, t.rot_max, t.pos_max);
    bench_clip_free(&c);
}

static void test_short(const char *dir)
{
    static const size_t N[] = {1, 2, 63, 64, 65};
    for (size_t k = 0; k < sizeof N / sizeof N[0]; k++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/short%zu.bvh", dir, N[k]);
        bench_clip c;
        if (write_ar_clip(path, N[k], 0.9, 1.0) || load(&c, path)) {
            CHECKF(0, "%zu frames: clip written and read", N[k]);
            continue;
        }
        trip t = round_trip(&c, 1e-7, NULL);
        trip u = round_trip(&c, 1.0, NULL);
        CHECKF(t.rc == 0 && t.rot_max < 1e-4 && t.pos_max < 1e-4 && u.rc == 0 && u.bytes <= t.bytes,
               "%zu frames: exact at 1e-7 (%.3g), fewer bytes at 1 deg (%zu <= %zu)", N[k], t.rot_max, u.bytes, t.bytes);
        bench_clip_free(&c);
    }
}

static void test_ar(const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/ar.bvh", dir);
    bench_clip c;
    const size_t n = 8192;
    if (write_ar_clip(path, n, 0.9, 1.0) || load(&c, path)) {
        CHECK(0, "AR(1) clip written and read");
        return;
    }
    /* the spectrum's minimum is 1 / (1 + a)^2 = 0.277: water levels below it */
    const double Es[] = {0.05, 0.1, 0.2};
    for (int k = 0; k < 3; k++) {
        double E = Es[k], theta = PI / 2 * E * E, want = 0.5 * log2(1.0 / theta) * (double)n;
        trip t = round_trip(&c, E, NULL);
        /* the mean error over the moving channel alone (the 5 others are exact: 0 error) */
        double mean_moving = t.rot_mean * 6.0;
        CHECKF(t.rc == 0 && fabs(t.bits / want - 1) < 0.10,
               "AR(1) at E %.2g: %.0f bits, Shannon rate %.0f (ratio %.3f)", E, t.bits, want, t.bits / want);
        CHECKF(fabs(mean_moving / E - 1) < 0.05, "AR(1) at E %.2g: realised mean error %.4f", E, mean_moving);
    }
    bench_clip_free(&c);
    /* channels that do not move cost nothing: a clip of zeros is the 9-byte header only */
    snprintf(path, sizeof path, "%s/zeros.bvh", dir);
    if (write_ar_clip(path, 300, 0, 0) || load(&c, path)) {
        CHECK(0, "zero clip written and read");
        return;
    }
    trip z = round_trip(&c, 0.01, NULL);
    CHECKF(z.rc == 0 && z.bits == 0 && z.bytes == 9 && z.rot_max == 0, "a clip that does not move: %zu bytes", z.bytes);
    bench_clip_free(&c);
}

static void test_monotone(const char *path)
{
    bench_clip c;
    if (load(&c, path)) {
        SKIP("monotone", "cannot load corpus/bvh/walk.bvh (run make corpus)");
        return;
    }
    bench_setting s[64];
    int k = bench_codec_gauss_rd.settings(6, s, 64);
    size_t prev_bytes = SIZE_MAX;
    double prev_err = -1;
    int mono = 1, within = 1;
    for (int i = 0; i < k; i++) {
        trip t = round_trip(&c, s[i].param, NULL);
        if (t.rc || t.bytes > prev_bytes || t.rot_mean < prev_err) mono = 0;
        if (t.rot_mean > 1.05 * s[i].param) within = 0;
        prev_bytes = t.bytes;
        prev_err = t.rot_mean;
    }
    CHECK(mono, "walk.bvh: bytes fall and the mean error rises with E");
    CHECK(within, "walk.bvh: the realised mean error is at most 1.05 E");
    double *d1 = malloc(c.n * (size_t)c.C * sizeof *d1), *d2 = malloc(c.n * (size_t)c.C * sizeof *d2);
    trip a = round_trip(&c, 0.3, d1), b = round_trip(&c, 0.3, d2);
    CHECK(d1 && d2 && a.rc == 0 && b.rc == 0 && a.bytes == b.bytes && a.bits == b.bits &&
              !memcmp(d1, d2, c.n * (size_t)c.C * sizeof *d1),
          "deterministic: the same bytes and values twice");
    free(d1);
    free(d2);
    bench_clip_free(&c);
}

int main(void)
{
    const char *dir = getenv("SISR_TMP");
    if (!dir) dir = "/tmp";
    test_settings();
    test_exact("corpus/bvh/walk.bvh");
    test_exact("corpus/bvh/jump.bvh");
    test_short(dir);
    test_ar(dir);
    test_monotone("corpus/bvh/walk.bvh");
    return check_done();
}
