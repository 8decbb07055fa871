/*
 * test_bench_arikan.c - the Arikan 2006 baseline of the benchmark (programs/bench/codec_arikan.c):
 * the orthogonal Procrustes fit recovers a known rotation exactly (and agrees with Kabsch's
 * SVD solution on noisy points), Euler extraction inverts composition for every order of
 * three distinct axes (and for two and one axes, and at gimbal lock), the settings sweep,
 * a round trip of corpus/bvh/walk.bvh at the finest setting with a small forward-kinematics
 * error, constant position channels kept, sizes that fall as the target loosens, determinism,
 * and a truncated stream reported as corrupt.
 *
 * The clips come from `make corpus` (corpus/bvh/walk.bvh and the others); the tests that need them SKIP when
 * they are missing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "bench.h"
#include "check.h"
#include "sisr.h"

/* Exported by codec_arikan.c for this test. */
void arikan_procrustes(const double *model, const double *obs, int n, double *R, double *t);
void arikan_euler_from_matrix(const double *R, const int *axes, int naxes, double *deg);
void arikan_matrix_from_euler(const int *axes, int naxes, const double *deg, double *R);

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double urand(void) /* [0, 1) */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static double mat_dist(const double *a, const double *b)
{
    double m = 0;
    for (int i = 0; i < 9; i++)
        if (fabs(a[i] - b[i]) > m) m = fabs(a[i] - b[i]);
    return m;
}

/* A uniformly random rotation (from a random unit quaternion). */
static void random_rotation(double *R)
{
    double q[4], n = 0;
    for (int i = 0; i < 4; i++) {
        q[i] = urand() - 0.5;
        n += q[i] * q[i];
    }
    n = sqrt(n);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    double M[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    memcpy(R, M, sizeof M);
}

static void apply(const double *R, const double *t, const double *p, double *o)
{
    for (int d = 0; d < 3; d++) o[d] = R[3 * d] * p[0] + R[3 * d + 1] * p[1] + R[3 * d + 2] * p[2] + t[d];
}

/* Kabsch by SVD (LAPACK), for comparison: R = V diag(1, 1, det) U^T of H = sum m o^T. */
static int kabsch_svd(const double *m, const double *o, int n, double *R)
{
    double mc[3] = {0, 0, 0}, oc[3] = {0, 0, 0}, H[9] = {0}, s[3], U[9], VT[9], sup[2];
    for (int a = 0; a < n; a++)
        for (int d = 0; d < 3; d++) {
            mc[d] += m[3 * a + d] / n;
            oc[d] += o[3 * a + d] / n;
        }
    for (int a = 0; a < n; a++)
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++) H[3 * p + q] += (m[3 * a + p] - mc[p]) * (o[3 * a + q] - oc[q]);
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', 3, 3, H, 3, s, U, 3, VT, 3, sup) != 0) return -1;
    /* R = V D U^T */
    double V[9], UT[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            V[3 * i + j] = VT[3 * j + i];
            UT[3 * i + j] = U[3 * j + i];
        }
    double det = V[0] * (V[4] * V[8] - V[5] * V[7]) - V[1] * (V[3] * V[8] - V[5] * V[6]) +
                 V[2] * (V[3] * V[7] - V[4] * V[6]);
    double du = UT[0] * (UT[4] * UT[8] - UT[5] * UT[7]) - UT[1] * (UT[3] * UT[8] - UT[5] * UT[6]) +
                UT[2] * (UT[3] * UT[7] - UT[4] * UT[6]);
    double sgn = det * du < 0 ? -1 : 1;
    for (int i = 0; i < 3; i++) V[3 * i + 2] *= sgn;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = V[3 * i] * UT[j] + V[3 * i + 1] * UT[3 + j] + V[3 * i + 2] * UT[6 + j];
    return 0;
}

/* ------------------------------------------------------------------ Procrustes */

static void test_procrustes(void)
{
    /* a marker triangle like the codec's: at the joint and along two orthogonal axes */
    double tri[9] = {0, 0, 0, 12, 0, 0, 0, 0, 12};
    double worst_R = 0, worst_t = 0;
    for (int trial = 0; trial < 200; trial++) {
        double R0[9], t0[3] = {200 * urand() - 100, 200 * urand() - 100, 200 * urand() - 100};
        random_rotation(R0);
        double obs[9], R[9], t[3];
        for (int a = 0; a < 3; a++) apply(R0, t0, tri + 3 * a, obs + 3 * a);
        arikan_procrustes(tri, obs, 3, R, t);
        if (mat_dist(R, R0) > worst_R) worst_R = mat_dist(R, R0);
        for (int d = 0; d < 3; d++)
            if (fabs(t[d] - t0[d]) > worst_t) worst_t = fabs(t[d] - t0[d]);
    }
    CHECKF(worst_R < 1e-12 && worst_t < 1e-11,
           "procrustes: a known rotation and translation recovered exactly (200 random; "
           "max |R - R0| %.1e, max |t - t0| %.1e)", worst_R, worst_t);

    /* half-turns (the quaternion's scalar part is 0) and the identity */
    double axes_half[4][9] = {{1, 0, 0, 0, -1, 0, 0, 0, -1}, {-1, 0, 0, 0, 1, 0, 0, 0, -1},
                              {-1, 0, 0, 0, -1, 0, 0, 0, 1}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    int ok = 1;
    for (int k = 0; k < 4; k++) {
        double obs[9], R[9], t[3], z[3] = {0, 0, 0};
        for (int a = 0; a < 3; a++) apply(axes_half[k], z, tri + 3 * a, obs + 3 * a);
        arikan_procrustes(tri, obs, 3, R, t);
        ok &= mat_dist(R, axes_half[k]) < 1e-12;
    }
    CHECK(ok, "procrustes: half-turns about x, y, z and the identity");

    /* noisy points: the same rotation as Kabsch's SVD solution, and a proper rotation */
    double worst = 0, worst_orth = 0;
    for (int trial = 0; trial < 100; trial++) {
        double R0[9], t0[3] = {urand(), urand(), urand()}, m[18], o[18], R[9], Rs[9], t[3];
        random_rotation(R0);
        for (int a = 0; a < 6; a++) {
            for (int d = 0; d < 3; d++) m[3 * a + d] = 20 * urand() - 10;
            apply(R0, t0, m + 3 * a, o + 3 * a);
            for (int d = 0; d < 3; d++) o[3 * a + d] += 2 * urand() - 1;
        }
        arikan_procrustes(m, o, 6, R, t);
        if (kabsch_svd(m, o, 6, Rs) != 0) { worst = 1; break; }
        if (mat_dist(R, Rs) > worst) worst = mat_dist(R, Rs);
        double RtR[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                RtR[3 * i + j] = R[i] * R[j] + R[3 + i] * R[3 + j] + R[6 + i] * R[6 + j];
        double Id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
        double e = mat_dist(RtR, Id) + fabs(det - 1);
        if (e > worst_orth) worst_orth = e;
    }
    CHECKF(worst < 1e-9, "procrustes: equals Kabsch (SVD) on noisy points (max diff %.1e)", worst);
    CHECKF(worst_orth < 1e-12, "procrustes: result orthonormal with det +1 (%.1e)", worst_orth);

    /* a reflected point set still gives a rotation (det +1), never a reflection */
    double o[9], R[9], t[3];
    for (int a = 0; a < 3; a++) {
        o[3 * a] = -tri[3 * a];
        o[3 * a + 1] = tri[3 * a + 1];
        o[3 * a + 2] = tri[3 * a + 2];
    }
    arikan_procrustes(tri, o, 3, R, t);
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                 R[2] * (R[3] * R[7] - R[4] * R[6]);
    CHECK(fabs(det - 1) < 1e-12, "procrustes: a mirrored triangle gives a proper rotation");
}

/* ------------------------------------------------------------------ Euler angles */

static void test_euler(void)
{
    static const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    static const char *names[6] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
    for (int o = 0; o < 6; o++) {
        double worst = 0;
        for (int trial = 0; trial < 500; trial++) {
            double a[3] = {360 * urand() - 180, 178 * urand() - 89, 360 * urand() - 180}, R[9], b[3];
            if (trial == 0) a[0] = a[1] = a[2] = 0;
            if (trial == 1) { a[0] = 179.999; a[1] = -89.5; a[2] = -179.999; }
            arikan_matrix_from_euler(orders[o], 3, a, R);
            arikan_euler_from_matrix(R, orders[o], 3, b);
            for (int k = 0; k < 3; k++) {
                double d = fabs(fmod(b[k] - a[k] + 540.0, 360.0) - 180.0);
                if (d > worst) worst = d;
            }
        }
        CHECKF(worst < 1e-8, "euler %s: extraction inverts composition (500 angle triples, max %.1e deg)",
               names[o], worst);
        /* gimbal lock: the middle angle at +-90 degrees; the angles differ, the rotation not */
        double worst_g = 0;
        for (int trial = 0; trial < 50; trial++) {
            double a[3] = {360 * urand() - 180, trial % 2 ? 90 : -90, 360 * urand() - 180}, R[9], b[3], R2[9];
            arikan_matrix_from_euler(orders[o], 3, a, R);
            arikan_euler_from_matrix(R, orders[o], 3, b);
            arikan_matrix_from_euler(orders[o], 3, b, R2);
            if (mat_dist(R, R2) > worst_g) worst_g = mat_dist(R, R2);
        }
        CHECKF(worst_g < 1e-7, "euler %s: at gimbal lock the angles recompose the rotation (%.1e)",
               names[o], worst_g);
    }
    /* two axes: the third angle is dropped, exact when it was 0 */
    int ok2 = 1;
    for (int o = 0; o < 6; o++)
        for (int trial = 0; trial < 50; trial++) {
            double a[2] = {300 * urand() - 150, 170 * urand() - 85}, R[9], b[2];
            arikan_matrix_from_euler(orders[o], 2, a, R);
            arikan_euler_from_matrix(R, orders[o], 2, b);
            for (int k = 0; k < 2; k++) ok2 &= fabs(fmod(b[k] - a[k] + 540.0, 360.0) - 180.0) < 1e-8;
        }
    CHECK(ok2, "euler: two rotation channels (every ordered pair) inverted");
    /* one axis: the angle about it, exact for a pure rotation */
    int ok1 = 1;
    for (int ax = 0; ax < 3; ax++)
        for (int trial = 0; trial < 50; trial++) {
            double a = 360 * urand() - 180, R[9], b;
            arikan_matrix_from_euler(&ax, 1, &a, R);
            arikan_euler_from_matrix(R, &ax, 1, &b);
            ok1 &= fabs(fmod(b - a + 540.0, 360.0) - 180.0) < 1e-9;
        }
    CHECK(ok1, "euler: one rotation channel (X, Y, Z) inverted");
}

/* ------------------------------------------------------------------ the codec on clips */

static const char *corpus_files[] = {"corpus/bvh/walk.bvh", "corpus/bvh/run.bvh",
                                     "corpus/bvh/jump.bvh", "corpus/bvh/walk30_allpos.bvh"};
#define NCORPUS 4

typedef struct {
    size_t bytes, shared;
    bench_errors e;
    int ok;
} trip;

/* prepare over clips, then encode + decode clip `which`. */
static trip round_trip(const bench_clip *const *clips, int n, int which, const bench_setting *s,
                       unsigned char **keep, size_t *keep_len)
{
    trip t;
    memset(&t, 0, sizeof t);
    const bench_codec *cd = &bench_codec_arikan;
    void *ctx = NULL;
    if (cd->prepare(clips, n, s, &ctx, &t.shared) != SISR_OK) return t;
    const bench_clip *c = clips[which];
    unsigned char *out = NULL;
    size_t len = 0;
    double *v = malloc((c->n ? c->n : 1) * (size_t)c->C * sizeof *v);
    if (v && cd->encode(c, s, ctx, &out, &len) == SISR_OK &&
        cd->decode(c, s, ctx, out, len, v) == SISR_OK &&
        bench_metrics(&c->h, c->n, c->v, v, &t.e) == SISR_OK) {
        t.ok = 1;
        t.bytes = len;
    }
    if (keep) {
        *keep = out;
        *keep_len = len;
    } else {
        free(out);
    }
    free(v);
    cd->free_shared(ctx);
    return t;
}

static void test_codec(void)
{
    const bench_codec *cd = &bench_codec_arikan;
    CHECK(strcmp(cd->name, "arikan") == 0 && !cd->lossless && cd->prepare && cd->free_shared &&
              cd->encode && cd->decode && cd->settings,
          "codec: name arikan, lossy, with a shared model");
    bench_setting set[16];
    int ns = cd->settings(8, set, 16);
    int inc = ns == 8;
    for (int i = 1; i < ns; i++) inc &= set[i].param > set[i - 1].param;
    CHECKF(inc, "settings: 8 error targets from fine (%g) to coarse (%g)", set[0].param,
           set[ns - 1].param);
    CHECK(cd->settings(3, set, 2) == 2, "settings: at most max");

    bench_clip clips[NCORPUS];
    const bench_clip *cp[NCORPUS];
    int n = 0;
    char err[256];
    for (int i = 0; i < NCORPUS; i++) {
        const char *nm = strrchr(corpus_files[i], '/');
        char name[128];
        snprintf(name, sizeof name, "bvh%s", nm);
        if (bench_clip_load(&clips[n], corpus_files[i], name, err, sizeof err) == SISR_OK) {
            cp[n] = &clips[n];
            n++;
        } else if (i == 0) {
            SKIP("arikan round trips", "corpus/bvh/walk.bvh missing (make corpus)");
            return;
        }
    }
    cd->settings(8, set, 16);

    /* the finest setting: walk.bvh with the corpus as the dataset */
    unsigned char *b1 = NULL, *b2 = NULL;
    size_t l1 = 0, l2 = 0;
    trip t = round_trip(cp, n, 0, &set[0], &b1, &l1);
    if (CHECK(t.ok, "walk.bvh: prepare, encode, decode at the finest setting")) {
        printf("     walk.bvh at %s: %zu bytes (+ %zu shared), ratio %.1f (%.1f per clip), FK mean "
               "%.4f max %.4f cm, Euler mean %.4f max %.3f deg\n",
               set[0].label, t.bytes, t.shared,
               (double)clips[0].n * clips[0].C * 4 / (double)(t.bytes + t.shared / (size_t)n),
               (double)clips[0].n * clips[0].C * 4 / (double)t.bytes, t.e.fk_mean, t.e.fk_max,
               t.e.rot_mean, t.e.rot_max);
        /* the bound: the Bezier fit alone (hop 5 at 120 Hz, markers exact otherwise) gives an FK
         * error of mean 0.06, max 0.8 cm on this clip */
        CHECKF(t.e.fk_mean < 0.1 && t.e.fk_max < 1.5,
               "walk.bvh: FK error mean %.4f < 0.1 cm, max %.4f < 1.5 cm", t.e.fk_mean, t.e.fk_max);
        CHECKF(t.e.rot_mean < 0.1 && t.e.geo_max < 2.0,
               "walk.bvh: Euler error mean %.4f < 0.1 deg, geodesic max %.3f < 2 deg", t.e.rot_mean,
               t.e.geo_max);
        CHECKF(t.e.pos_max < 0.5, "walk.bvh: root position max error %.4f < 0.5 cm", t.e.pos_max);
    }
    /* determinism: the same bytes again */
    trip t2 = round_trip(cp, n, 0, &set[0], &b2, &l2);
    CHECK(t2.ok && l1 == l2 && b1 && b2 && memcmp(b1, b2, l1) == 0 && t2.shared == t.shared,
          "walk.bvh: deterministic (same bytes, same shared size)");
    /* a truncated stream is reported */
    if (b1 && l1 > 8) {
        void *ctx = NULL;
        size_t sh = 0;
        double *v = malloc(clips[0].n * (size_t)clips[0].C * sizeof *v);
        int rc = cd->prepare(cp, n, &set[0], &ctx, &sh);
        int r2 = rc == SISR_OK && v ? cd->decode(&clips[0], &set[0], ctx, b1, l1 / 2, v) : -1;
        CHECKF(r2 == SISR_E_CORRUPT, "walk.bvh: a stream cut in half is SISR_E_CORRUPT (%d)", r2);
        free(v);
        if (ctx) cd->free_shared(ctx);
    }
    free(b1);
    free(b2);

    /* 6 channels on every joint (Bandai layout): constant position channels come back */
    for (int i = 0; i < n; i++) {
        if (!strstr(clips[i].name, "allpos")) continue;
        trip ta = round_trip(cp, n, i, &set[0], NULL, NULL);
        CHECKF(ta.ok && ta.e.pos_max < 0.5 && ta.e.fk_mean < 0.1,
               "walk30_allpos.bvh: position channels max error %.4f, FK mean %.4f cm",
               ta.e.pos_max, ta.e.fk_mean);
    }

    /* sizes fall as the target loosens: per clip, and with the shared model */
    size_t prev_b = (size_t)-1, prev_tot = (size_t)-1;
    int falls = 1, falls_tot = 1;
    double prev_fk = 0;
    int err_rises = 1;
    for (int i = 0; i < ns; i++) {
        trip ti = round_trip(cp, n, 0, &set[i], NULL, NULL);
        if (!ti.ok) { falls = 0; break; }
        printf("     %-10s %7zu bytes + %7zu shared, FK mean %.3f cm, Euler mean %.3f deg\n",
               set[i].label, ti.bytes, ti.shared, ti.e.fk_mean, ti.e.rot_mean);
        falls &= ti.bytes < prev_b;
        falls_tot &= ti.bytes + ti.shared < prev_tot;
        err_rises &= ti.e.fk_mean >= 0.9 * prev_fk;
        prev_b = ti.bytes;
        prev_tot = ti.bytes + ti.shared;
        prev_fk = ti.e.fk_mean;
    }
    CHECK(falls, "sizes: the clip's bytes fall at every looser setting");
    CHECK(falls_tot, "sizes: clip + shared model bytes fall at every looser setting");
    CHECK(err_rises, "sizes: the FK error does not fall as the target loosens");

    for (int i = 0; i < n; i++) bench_clip_free(&clips[i]);
}

/* A clip of 0 and of 1 frame, and a clip not in the prepared set. */
static void test_edges(void)
{
    bench_clip c;
    char err[256];
    if (bench_clip_load(&c, "corpus/bvh/walk.bvh", "bvh/walk.bvh", err, sizeof err) != SISR_OK) {
        SKIP("arikan edge cases", "corpus/bvh/walk.bvh missing (make corpus)");
        return;
    }
    const bench_codec *cd = &bench_codec_arikan;
    bench_setting s[8];
    cd->settings(8, s, 8);
    size_t n0 = c.n;
    int ok = 1;
    for (size_t frames = 0; frames <= 2 && ok; frames++) {
        c.n = frames;
        const bench_clip *cp[1] = {&c};
        void *ctx = NULL;
        size_t sh = 0;
        unsigned char *out = NULL;
        size_t len = 0;
        double *v = calloc((frames ? frames : 1) * (size_t)c.C, sizeof *v);
        bench_errors e;
        ok = cd->prepare(cp, 1, &s[3], &ctx, &sh) == SISR_OK && cd->encode(&c, &s[3], ctx, &out, &len) == SISR_OK &&
             cd->decode(&c, &s[3], ctx, out, len, v) == SISR_OK;
        if (ok && frames) ok = bench_metrics(&c.h, c.n, c.v, v, &e) == SISR_OK && e.fk_max < 1.0;
        free(out);
        free(v);
        if (ctx) cd->free_shared(ctx);
    }
    c.n = n0;
    CHECK(ok, "edges: clips of 0, 1 and 2 frames round-trip");
    /* a skeleton the model was not prepared for */
    bench_clip other;
    if (bench_clip_load(&other, "corpus/bvh/walk.bvh", "bvh/walk.bvh", err, sizeof err) == SISR_OK) {
        other.h.nodes[1].parent = 0;
        other.h.nodes[2].parent = 0; /* another topology */
        const bench_clip *cp[1] = {&c};
        void *ctx = NULL;
        size_t sh = 0;
        unsigned char *out = NULL;
        size_t len = 0;
        int rc = cd->prepare(cp, 1, &s[3], &ctx, &sh);
        int r2 = rc == SISR_OK ? cd->encode(&other, &s[3], ctx, &out, &len) : rc;
        CHECKF(r2 == SISR_E_PARAM, "edges: a clip whose skeleton was not prepared is refused (%d)", r2);
        free(out);
        if (ctx) cd->free_shared(ctx);
        bench_clip_free(&other);
    }
    bench_clip_free(&c);
}

int main(void)
{
    test_procrustes();
    test_euler();
    test_codec();
    test_edges();
    return check_done();
}
