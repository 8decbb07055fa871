/*
 * test_segment.c - the speed normalisation (lib/compress/segment.h) and the resampler
 * (lib/common/resample.h): quaternions against rotation matrices, the Butterworth filter's gain,
 * the Hilbert envelope, segmentation of synthetic clips of repeated actions (and of a
 * time-stretched copy), resampling round trips, determinism.  With SISR_CORPUS_DIR set, a
 * real walk too.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "check.h"
#include "resample.h"
#include "segment.h"
#include "sisr.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ quaternions */

static void mat_axis(int axis, double deg, double m[3][3])
{
    double a = deg * M_PI / 180.0, c = cos(a), s = sin(a);
    memset(m, 0, 9 * sizeof(double));
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    m[axis][axis] = 1.0;
    m[i][i] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m[j][j] = c;
}

static void mat_mul(const double a[3][3], const double b[3][3], double out[3][3])
{
    double t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            t[i][j] = 0.0;
            for (int k = 0; k < 3; k++) t[i][j] += a[i][k] * b[k][j];
        }
    memcpy(out, t, sizeof t);
}

static void mat_of_quat(const double q[4], double m[3][3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    m[0][0] = 1 - 2 * (y * y + z * z);
    m[0][1] = 2 * (x * y - w * z);
    m[0][2] = 2 * (x * z + w * y);
    m[1][0] = 2 * (x * y + w * z);
    m[1][1] = 1 - 2 * (x * x + z * z);
    m[1][2] = 2 * (y * z - w * x);
    m[2][0] = 2 * (x * z - w * y);
    m[2][1] = 2 * (y * z + w * x);
    m[2][2] = 1 - 2 * (x * x + y * y);
}

/* Small deterministic generator (no global state: the caller owns it). */
static double rnd(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0; /* [0, 1) */
}

static void test_quaternions(void)
{
    static const int orders[][3] = {{2, 0, 1}, {2, 1, 0}, {0, 1, 2}, {1, 2, 0},
                                    {0, 2, 1}, {1, 0, 2}, {0, 1, 0}};
    static const char *names[] = {"ZXY", "ZYX", "XYZ", "YZX", "XZY", "YXZ", "XYX"};
    uint64_t s = 12345;
    for (int o = 0; o < 7; o++) {
        double worst = 0.0, worst_norm = 0.0;
        for (int trial = 0; trial < 200; trial++) {
            double deg[3];
            for (int i = 0; i < 3; i++) deg[i] = 720.0 * rnd(&s) - 360.0;
            for (int nrot = 1; nrot <= 3; nrot++) {
                double q[4], mq[3][3], m[3][3], e[3][3];
                sisri_seg_quat_from_euler(orders[o], deg, nrot, q);
                mat_axis(orders[o][0], deg[0], m);
                for (int i = 1; i < nrot; i++) {
                    mat_axis(orders[o][i], deg[i], e);
                    mat_mul(m, e, m); /* R = R1 R2 R3: channels in file order */
                }
                mat_of_quat(q, mq);
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        if (fabs(mq[i][j] - m[i][j]) > worst) worst = fabs(mq[i][j] - m[i][j]);
                double nq = fabs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0);
                if (nq > worst_norm) worst_norm = nq;
            }
        }
        CHECKF(worst < 1e-12 && worst_norm < 1e-12,
               "quaternion of %s Euler angles (1-3 channels) = the matrix product (err %.2g)",
               names[o], worst);
    }
    /* one known value: 90 degrees about Z is (cos 45, 0, 0, sin 45) */
    int z = 2;
    double ninety = 90.0, q[4];
    sisri_seg_quat_from_euler(&z, &ninety, 1, q);
    CHECK(fabs(q[0] - sqrt(0.5)) < 1e-15 && fabs(q[3] - sqrt(0.5)) < 1e-15 && q[1] == 0.0 &&
              q[2] == 0.0,
          "quaternion of Zrotation 90 = (0.7071, 0, 0, 0.7071)");
}

/* ------------------------------------------------------------------ synthetic BVH clips */

typedef struct {
    bvh_header h;
    bvh_node nodes[10];
    char names[10][8];
} fake_skel;

/* A skeleton with assorted rotation orders, a joint with one and one with two rotation
 * channels, a constant joint and an End Site. */
static void make_skeleton(fake_skel *k)
{
    memset(k, 0, sizeof *k);
    static const unsigned char chans[][7] = {
        /* nch, channels */
        {6, BVH_XPOS, BVH_YPOS, BVH_ZPOS, BVH_ZROT, BVH_YROT, BVH_XROT},
        {3, BVH_ZROT, BVH_XROT, BVH_YROT},
        {3, BVH_XROT, BVH_YROT, BVH_ZROT},
        {3, BVH_YROT, BVH_ZROT, BVH_XROT},
        {1, BVH_XROT},
        {2, BVH_ZROT, BVH_XROT},
        {3, BVH_ZROT, BVH_YROT, BVH_XROT},
        {3, BVH_ZROT, BVH_XROT, BVH_YROT}, /* constant: an inactive joint */
        {0},                               /* End Site */
    };
    int nn = 9, first = 0;
    for (int i = 0; i < nn; i++) {
        bvh_node *nd = &k->nodes[i];
        snprintf(k->names[i], sizeof k->names[i], "j%d", i);
        nd->name = k->names[i];
        nd->parent = i - 1;
        nd->depth = i;
        nd->is_end_site = i == nn - 1;
        nd->nch = chans[i][0];
        for (int c = 0; c < nd->nch; c++) nd->ch[c] = chans[i][1 + c];
        nd->first_channel = first;
        first += nd->nch;
    }
    k->h.nodes = k->nodes;
    k->h.nnodes = nn;
    k->h.njoints = nn - 1;
    k->h.nroots = 1;
    k->h.nchannels = first;
}

/* `inst` instances of an action `len` frames long.  Within an instance (phase u in [0, 1))
 * every rotation channel moves as A |sin(pi u)| (a velocity reversal at the boundary, for
 * all joints at once: the breaking pose) plus a smooth periodic part B sin(2 pi u + phi)
 * with per-channel phase (continuous across boundaries: no event there, but interior jerk
 * peaks that are not aligned across joints), plus a little noise.  One channel also wraps
 * by 360 degrees on odd instances, as real files do.  With `solo`, joints 1, 3 and 5 also
 * make a sharp movement of their own (a 25-degree tent) at phases 0.3, 0.5 and 0.7: jerk
 * events that only one joint has, which must not become cuts. */
static double *make_clip(const fake_skel *k, int inst, int len, uint64_t seed, int solo)
{
    size_t n = (size_t)inst * (size_t)len, nc = (size_t)k->h.nchannels;
    double *v = malloc(n * nc * sizeof *v);
    if (!v) return NULL;
    uint64_t s = seed;
    double amp[64], bamp[64], phi[64];
    for (size_t c = 0; c < nc; c++) {
        amp[c] = 15.0 + 25.0 * rnd(&s);
        bamp[c] = 4.0 + 4.0 * rnd(&s);
        phi[c] = 2.0 * M_PI * rnd(&s);
    }
    for (size_t t = 0; t < n; t++) {
        double u = (double)(t % (size_t)len) / (double)len;
        size_t which = t / (size_t)len;
        for (int j = 0; j < k->h.nnodes; j++) {
            const bvh_node *nd = &k->nodes[j];
            for (int c = 0; c < nd->nch; c++) {
                size_t ch = (size_t)(nd->first_channel + c);
                double val;
                if (!BVH_IS_ROT(nd->ch[c])) {
                    val = 10.0 * c + 2.0 * sin(2.0 * M_PI * u); /* unused by segmentation */
                } else if (j == 7) {
                    val = 5.0; /* constant joint */
                } else {
                    val = amp[ch] * fabs(sin(M_PI * u)) +
                          bamp[ch] * sin(2.0 * M_PI * u + phi[ch]) + 0.02 * (rnd(&s) - 0.5);
                    if (j == 2 && c == 0 && (which & 1)) val += 360.0;
                    if (solo && c == 0 && (j == 1 || j == 3 || j == 5)) {
                        double u0 = 0.3 + 0.2 * (j - 1) / 2, w = 0.1;
                        double d = fabs(u - u0);
                        if (d < w) val += 25.0 * (1.0 - d / w);
                    }
                }
                v[t * nc + ch] = val;
            }
        }
    }
    return v;
}

static int near_any(const int *cuts, int ncuts, int want, int tol)
{
    for (int i = 0; i < ncuts; i++)
        if (abs(cuts[i] - want) <= tol) return 1;
    return 0;
}

static void test_segmentation(void)
{
    fake_skel k;
    make_skeleton(&k);
    k.h.frame_time = 1.0 / 60.0;
    seg_params p;
    sisri_seg_params_default(&p);
    p.target_len = 32.0;

    /* sign continuity through the 360-degree wrap of joint 2 */
    double *v = make_clip(&k, 6, 40, 7, 0);
    if (!CHECK(v != NULL, "synthetic clip allocated")) return;
    double *q = malloc(240 * 4 * sizeof *q);
    if (!CHECK(q != NULL, "quaternion series allocated")) {
        free(v);
        return;
    }
    int nrot = sisri_seg_joint_quats(&k.h, v, 240, 2, q);
    double mindot = 1.0;
    for (int t = 1; t < 240; t++) {
        double d = 0.0;
        for (int c = 0; c < 4; c++) d += q[4 * t + c] * q[4 * (t - 1) + c];
        if (d < mindot) mindot = d;
    }
    CHECKF(nrot == 3 && mindot > 0.9,
           "quaternion series is sign-continuous across a 360-degree Euler wrap (min dot %.3f)",
           mindot);
    free(q);

    /* 6 instances of 40 frames: cuts at 40, 80, 120, 160, 200 */
    seg_result r;
    int rc = sisri_seg_analyze_bvh(&k.h, v, 240, &p, &r);
    if (CHECK(rc == SISR_OK, "sisri_seg_analyze_bvh on 6 x 40 frames")) {
        int found = 0;
        for (int b = 40; b < 240; b += 40) found += near_any(r.cuts, r.ncuts, b, 3);
        int extra = 0;
        for (int i = 0; i < r.ncuts; i++) {
            int c = r.cuts[i], d = (c + 20) % 40 - 20;
            if (abs(d) > 3) extra++;
        }
        CHECKF(found == 5 && extra == 0 && r.ncuts == 5,
               "6 x 40 frames: the 5 boundaries found within +-3 frames, nothing else "
               "(%d cuts, %d found, %d extra)", r.ncuts, found, extra);
        CHECKF(fabs(r.avg_len - 40.0) <= 2.0, "6 x 40 frames: average length %.2f ~ 40",
               r.avg_len);
        CHECKF(fabs(r.factor - 32.0 / r.avg_len) < 1e-12 && r.nsegs == r.ncuts + 1 &&
                   r.segs[0].start == 0 && r.segs[r.nsegs - 1].end == 240,
               "factor = L / average length (%.4f), segments cover the clip", r.factor);
        CHECKF(r.nseries == 8 && r.nactive == 7,
               "8 joints with rotations, the constant one inactive (%d, %d active)", r.nseries,
               r.nactive);
        int contiguous = 1;
        for (int i = 0; i < r.nsegs; i++) {
            if (r.segs[i].len != r.segs[i].end - r.segs[i].start || r.segs[i].len <= 0)
                contiguous = 0;
            if (i > 0 && r.segs[i].start != r.segs[i - 1].end) contiguous = 0;
        }
        CHECK(contiguous, "segments are contiguous and non-empty");

        /* determinism: the same input gives bit-identical results */
        seg_result r2;
        rc = sisri_seg_analyze_bvh(&k.h, v, 240, &p, &r2);
        CHECK(rc == SISR_OK && r2.ncuts == r.ncuts &&
                  memcmp(r2.cuts, r.cuts, (size_t)r.ncuts * sizeof *r.cuts) == 0 &&
                  memcmp(&r2.avg_len, &r.avg_len, sizeof r.avg_len) == 0 &&
                  r2.nclusters == r.nclusters &&
                  memcmp(r2.clusters, r.clusters, (size_t)r.nclusters * sizeof *r.clusters) == 0,
              "segmentation is deterministic");
        sisri_seg_result_free(&r2);
    }
    double avg40 = r.avg_len;
    sisri_seg_result_free(&r);
    free(v);

    /* the same action at two thirds of the speed: 6 instances of 60 frames */
    v = make_clip(&k, 6, 60, 7, 0);
    if (!CHECK(v != NULL, "stretched clip allocated")) return;
    rc = sisri_seg_analyze_bvh(&k.h, v, 360, &p, &r);
    if (CHECK(rc == SISR_OK, "sisri_seg_analyze_bvh on 6 x 60 frames")) {
        int found = 0;
        for (int b = 60; b < 360; b += 60) found += near_any(r.cuts, r.ncuts, b, 3);
        CHECKF(found == 5 && r.ncuts == 5, "6 x 60 frames: the 5 boundaries within +-3 frames "
               "(%d cuts, %d found)", r.ncuts, found);
        CHECKF(fabs(r.avg_len / avg40 - 1.5) < 0.1,
               "time-stretched copy: average length %.2f = %.3f x the original's", r.avg_len,
               r.avg_len / avg40);
    }
    sisri_seg_result_free(&r);
    free(v);

    /* single-joint events between the boundaries are not aligned: no cuts there; and with
     * a tiny epsilon nothing aligns at all */
    v = make_clip(&k, 6, 40, 7, 1);
    if (v && sisri_seg_analyze_bvh(&k.h, v, 240, &p, &r) == SISR_OK) {
        int found = 0;
        for (int b = 40; b < 240; b += 40) found += near_any(r.cuts, r.ncuts, b, 3);
        CHECKF(found == 5 && r.ncuts == 5 && r.nextrema > 7 * 5,
               "with single-joint events: only the 5 boundaries are cuts (%d cuts, %d found, "
               "%d extrema)", r.ncuts, found, r.nextrema);
        sisri_seg_result_free(&r);
        seg_params tiny = p;
        tiny.epsilon = 0.005;
        if (sisri_seg_analyze_bvh(&k.h, v, 240, &tiny, &r) == SISR_OK)
            CHECKF(r.ncuts == 0, "epsilon = 5 ms: the extrema do not align, no cuts (%d)",
                   r.ncuts);
        else
            CHECK(0, "epsilon = 5 ms: analysed");
    } else {
        CHECK(0, "clip with single-joint events: analysed");
    }
    sisri_seg_result_free(&r);
    free(v);

    /* the same instances at 30 fps (instances of 1.33 s): parameters are in seconds */
    k.h.frame_time = 1.0 / 30.0;
    v = make_clip(&k, 6, 40, 99, 0);
    if (v && sisri_seg_analyze_bvh(&k.h, v, 240, &p, &r) == SISR_OK) {
        int found = 0;
        for (int b = 40; b < 240; b += 40) found += near_any(r.cuts, r.ncuts, b, 3);
        CHECKF(found == 5 && r.ncuts == 5 && fabs(r.avg_len - 40.0) <= 2.0,
               "6 x 40 frames at 30 fps: %d cuts, %d found, average %.2f", r.ncuts, found,
               r.avg_len);
    } else {
        CHECK(0, "6 x 40 frames at 30 fps: analysed");
    }
    sisri_seg_result_free(&r);
    free(v);
}

static void test_segment_edges(void)
{
    seg_result r;
    seg_params p;
    sisri_seg_params_default(&p);
    double x[4 * 6] = {0};
    for (int i = 0; i < 6; i++) x[4 * i] = 1.0;
    CHECK(sisri_seg_analyze_series(x, 1, 4, 0, 0.01, &p, &r) == SISR_OK && r.nsegs == 0 &&
              r.factor == 1.0,
          "0 frames: no segments, factor 1");
    sisri_seg_result_free(&r);
    CHECK(sisri_seg_analyze_series(x, 1, 4, 6, 0.01, NULL, &r) == SISR_OK && r.nsegs == 1 &&
              r.ncuts == 0 && r.avg_len == 6.0 && fabs(r.factor - 100.0 / 6.0) < 1e-12,
          "a 6-frame clip is one segment, default L = 100");
    sisri_seg_result_free(&r);
    p.env_order = 3;
    CHECK(sisri_seg_analyze_series(x, 1, 4, 6, 0.01, &p, &r) == SISR_E_PARAM,
          "an envelope filter order of 3 is refused");
    sisri_seg_result_free(&r);
    sisri_seg_params_default(&p);
    CHECK(sisri_seg_analyze_series(x, 1, 4, 6, 0.0, &p, &r) == SISR_E_PARAM,
          "a frame time of 0 is refused");
    sisri_seg_result_free(&r);
    /* a motionless clip: no active joints, no cuts */
    double *still = calloc(500 * 4, sizeof *still);
    if (still) {
        for (int t = 0; t < 500; t++) still[4 * t] = 1.0;
        CHECK(sisri_seg_analyze_series(still, 1, 4, 500, 0.01, &p, &r) == SISR_OK && r.ncuts == 0 &&
                  r.avg_len == 500.0,
              "a motionless clip is one segment");
        sisri_seg_result_free(&r);
        free(still);
    }
}

/* ------------------------------------------------------------------ filters */

/* The steady-state amplitude of a filtered sinusoid of frequency f (cycles per sample). */
static double sine_gain(const seg_butter *f, double freq, int zero_phase)
{
    size_t n = 4000;
    double *x = malloc(n * sizeof *x);
    if (!x) return -1.0;
    for (size_t t = 0; t < n; t++) x[t] = sin(2.0 * M_PI * freq * (double)t);
    if (zero_phase) {
        if (sisri_seg_butter_filtfilt(f, x, n) != SISR_OK) {
            free(x);
            return -1.0;
        }
    } else {
        sisri_seg_butter_filter(f, x, n);
    }
    double peak = 0.0;
    for (size_t t = 1500; t < 2500; t++)
        if (fabs(x[t]) > peak) peak = fabs(x[t]);
    free(x);
    return peak;
}

static void test_butterworth(void)
{
    for (int order = 2; order <= 4; order += 2) {
        seg_butter f;
        int rc = sisri_seg_butter_design(&f, order, 5.0, 100.0);
        if (!CHECKF(rc == SISR_OK, "Butterworth order %d designed", order)) continue;
        double g1 = sine_gain(&f, 0.05, 0), g2 = sine_gain(&f, 0.05, 1);
        CHECKF(fabs(20.0 * log10(g1) + 3.0103) < 0.05,
               "order %d: one pass is -3 dB at the cut-off (%.3f dB)", order, 20.0 * log10(g1));
        CHECKF(fabs(20.0 * log10(g2) + 6.0206) < 0.1,
               "order %d: forward-backward is -6 dB at the cut-off (%.3f dB)", order,
               20.0 * log10(g2));
        double gp = sine_gain(&f, 0.01, 1), gs = sine_gain(&f, 0.2, 0);
        CHECKF(gp > 0.99 && gs < (order == 2 ? 0.08 : 0.006),
               "order %d: passband (f/5: %.4f) and stopband (4 f: %.5f)", order, gp, gs);
        double dc[300];
        for (int t = 0; t < 300; t++) dc[t] = 3.7;
        sisri_seg_butter_filter(&f, dc, 300);
        double e1 = 0.0;
        for (int t = 0; t < 300; t++) e1 = fmax(e1, fabs(dc[t] - 3.7));
        sisri_seg_butter_filtfilt(&f, dc, 300);
        double e2 = 0.0;
        for (int t = 0; t < 300; t++) e2 = fmax(e2, fabs(dc[t] - 3.7));
        CHECKF(e1 < 1e-12 && e2 < 1e-12, "order %d: DC passes unchanged (%.2g, %.2g)", order,
               e1, e2);
    }
    seg_butter f;
    CHECK(sisri_seg_butter_design(&f, 4, 60.0, 100.0) == SISR_E_PARAM &&
              sisri_seg_butter_design(&f, 1, 5.0, 100.0) == SISR_E_PARAM,
          "Butterworth: a cut-off above Nyquist or an odd order is refused");
}

static void test_hilbert(void)
{
    size_t n = 1200;
    double *x = malloc(n * sizeof *x), *env = malloc(n * sizeof *env);
    if (!CHECK(x && env, "hilbert buffers")) {
        free(x);
        free(env);
        return;
    }
    for (size_t t = 0; t < n; t++) {
        double a = 1.0 + 0.5 * cos(2.0 * M_PI * (double)t / 400.0);
        x[t] = a * cos(2.0 * M_PI * (double)t / 12.0 + 0.3);
    }
    int rc = sisri_seg_hilbert_envelope(x, n, env);
    double worst = 0.0;
    for (size_t t = 150; t < n - 150; t++) {
        double a = 1.0 + 0.5 * cos(2.0 * M_PI * (double)t / 400.0);
        if (fabs(env[t] - a) > worst) worst = fabs(env[t] - a);
    }
    CHECKF(rc == SISR_OK && worst < 0.02,
           "Hilbert envelope of a(t) cos(w t) recovers a(t) in the middle (max err %.4f)", worst);
    /* in place gives the same */
    rc = sisri_seg_hilbert_envelope(x, n, x);
    CHECK(rc == SISR_OK && memcmp(x, env, n * sizeof *x) == 0, "Hilbert envelope in place");
    free(x);
    free(env);
}

/* ------------------------------------------------------------------ resampling */

static double smooth_signal(double t)
{
    return 30.0 * sin(2.0 * M_PI * t / 120.0) + 8.0 * cos(2.0 * M_PI * t / 70.0 + 1.0) + 0.01 * t;
}

static void test_resample(void)
{
    enum { N = 240 };
    double in[N], mid[1000], back[N], back2[N];
    for (int t = 0; t < N; t++) in[t] = smooth_signal(t);

    for (int pass = 0; pass < 2; pass++) {
        size_t m = pass == 0 ? 100 : 500;
        sisri_resample_cubic(in, N, 1, mid, m, 1);
        sisri_resample_cubic(mid, m, 1, back, N, 1);
        double worst = 0.0;
        for (int t = 0; t < N; t++) worst = fmax(worst, fabs(back[t] - in[t]));
        CHECKF(worst < (pass == 0 ? 0.05 : 0.005),
               "resample round trip %d -> %zu -> %d of a smooth signal (amplitude 38): max "
               "err %.5f", N, m, N, worst);
        /* the mapping t_i = i (n-1)/(m-1) samples the function where it says */
        double wmid = 0.0;
        for (size_t i = 0; i < m; i++) {
            double t = (double)i * (N - 1) / (double)(m - 1);
            wmid = fmax(wmid, fabs(mid[i] - smooth_signal(t)));
        }
        CHECKF(wmid < 0.01, "resampled to %zu: values at t = i (n-1)/(m-1) (max err %.5f)", m,
               wmid);
    }

    /* identity size copies exactly; ends are kept exactly; lines are exact */
    sisri_resample_cubic(in, N, 1, back, N, 1);
    CHECK(memcmp(back, in, sizeof in) == 0, "resample n -> n is an exact copy");
    sisri_resample_cubic(in, N, 1, mid, 37, 1);
    CHECK(mid[0] == in[0] && mid[36] == in[N - 1], "resample keeps both end samples exactly");
    double line[50], lout[173];
    for (int t = 0; t < 50; t++) line[t] = 2.5 * t - 7.0;
    sisri_resample_cubic(line, 50, 1, lout, 173, 1);
    double wl = 0.0;
    for (int i = 0; i < 173; i++) wl = fmax(wl, fabs(lout[i] - (2.5 * (i * 49.0 / 172.0) - 7.0)));
    CHECKF(wl < 1e-12, "resample reproduces a straight line, ends included (err %.2g)", wl);

    /* strides: one channel of frame-major data */
    double fm[3 * N], fout[3 * 64];
    for (int t = 0; t < N; t++) {
        fm[3 * t] = -1.0;
        fm[3 * t + 1] = in[t];
        fm[3 * t + 2] = -2.0;
    }
    for (int i = 0; i < 3 * 64; i++) fout[i] = 9.0;
    sisri_resample_cubic(fm + 1, N, 3, fout + 2, 64, 3);
    sisri_resample_cubic(in, N, 1, mid, 64, 1);
    int same = 1;
    for (int i = 0; i < 64; i++) {
        if (memcmp(&fout[3 * i + 2], &mid[i], sizeof(double)) != 0) same = 0;
        if (fout[3 * i] != 9.0 || fout[3 * i + 1] != 9.0) same = 0;
    }
    CHECK(same, "resample with strides reads and writes only its channel");

    /* determinism: twice the same bits */
    sisri_resample_cubic(in, N, 1, mid, 77, 1);
    sisri_resample_cubic(mid, 77, 1, back, N, 1);
    sisri_resample_cubic(in, N, 1, mid, 77, 1);
    sisri_resample_cubic(mid, 77, 1, back2, N, 1);
    CHECK(memcmp(back, back2, sizeof back) == 0, "resample is deterministic");

    /* degenerate sizes and lengths */
    double one = 4.25, o3[3];
    CHECK(sisri_resample_cubic(&one, 1, 1, o3, 3, 1) == 0 && o3[0] == 4.25 && o3[2] == 4.25,
          "resample of one sample is constant");
    CHECK(sisri_resample_cubic(in, N, 1, o3, 1, 1) == 0 && o3[0] == in[0] &&
              sisri_resample_cubic(in, 0, 1, o3, 1, 1) == -1,
          "resample to one sample / from none");
    CHECK(sisri_resample_len(240, 32.0 / 40.0) == 192 && sisri_resample_len(240, 0.001) == 2 &&
              sisri_resample_len(0, 2.0) == 0 && sisri_resample_len(1, 0.1) == 1 &&
              sisri_resample_len(100, NAN) == 100 && sisri_resample_len(7, 0.5) == 4,
          "sisri_resample_len rounds n * factor half up, at least 2");
}

/* ------------------------------------------------------------------ a real clip */

static void test_corpus(void)
{
    const char *dir = getenv("SISR_CORPUS_DIR");
    if (!dir) {
        SKIP("segmentation of cmu_daz/02_01", "SISR_CORPUS_DIR not set");
        return;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/cmu_daz/02_01.bvh", dir);
    sisr_motion m;
    if (sisr_motion_read_path(path, &m, NULL, 0) != SISR_OK) {
        SKIP("segmentation of cmu_daz/02_01", "file not in the corpus");
        return;
    }
    bvh_header h = m.skel;
    double *v = m.values;
    long n = m.frames > 400 ? 400 : (long)m.frames;
    seg_result r;
    memset(&r, 0, sizeof r);
    int rc = n > 0 ? sisri_seg_analyze_bvh(&h, v, (size_t)n, NULL, &r) : SISR_E_GENERIC;
    /* a walking step of subject 02 is ~0.55 s = 66 frames at 120 fps */
    CHECKF(rc == SISR_OK && n == 344 && r.ncuts >= 3 && r.avg_len > 50 && r.avg_len < 85,
           "cmu_daz/02_01 (walk, %ld frames): %d cuts, average length %.1f frames (a step)", n,
           r.ncuts, r.avg_len);
    sisri_seg_result_free(&r);
    sisr_motion_free(&m);
}

int main(void)
{
    test_quaternions();
    test_butterworth();
    test_hilbert();
    test_resample();
    test_segmentation();
    test_segment_edges();
    test_corpus();
    return check_done();
}
