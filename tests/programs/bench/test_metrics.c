/*
 * test_metrics.c - the benchmark's error metrics (programs/bench/metrics.c, bench_metrics) and
 * forward kinematics (programs/bench/fk.c, bench_fk), against values computed by hand.
 *
 *   fk          a chain rotated 90 deg about Z moves its child from (0,10,0) to (-10,0,0); the
 *               order of the per-axis rotations of one CHANNELS line (R = Rz Rx for ZXY) and
 *               parent x child; position channels replace the OFFSET; bench_fk against an
 *               independent 4x4 homogeneous-matrix implementation on random frames of a
 *               realistic skeleton.
 *   fk error    1 deg on the root's Z moves a point at distance r by 2 r sin(0.5 deg): the FK
 *               mean / RMS / max, the Euler and geodesic errors of the same decode.
 *   geodesic    +3 deg on any one axis of a ZXY joint is 3 deg; errors on two axes give the
 *               composed angle (checked against a matrix computation); 1e-7 deg stays exact to
 *               1e-4 relative (acos of the trace would not).
 *   wrap        179 vs -179 is 2 deg, 0 vs 360 is 0, 720.5 vs 0 is 0.5.
 *   identical   all zeros, counts; n = 0.
 *   position    position-channel errors, and a translation moves every FK and shell point.
 *   shell       a root turned 1 deg: 2*3*sin(0.5 deg) on the axes perpendicular to Z, 0 on Z;
 *               a chain over 100 frames with 2 wrong ones: max and p99 by hand; random decodes
 *               against a sort of independently computed shell distances, small (selection)
 *               and large (histogram refinement, 1 and 4 levels deep, ties, ULP-close values).
 *   errors      NaN / inf in the decode or the original, a header whose channels do not fit.
 *   reader      a hand-made BVH (CRLF, 6-channel joints, several channel orders, end sites)
 *               read with lib/bvh/bvh.h, then the metrics of a perturbed decode.
 */
#define _POSIX_C_SOURCE 200809L /* fmemopen */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "bvh.h"
#include "check.h"
#include "sisr.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ helpers */

static int near(double a, double b, double tol)
{
    return fabs(a - b) <= tol;
}

/* Reads a BVH text through the project's reader: header and every frame (*v malloc'ed). */
static int load_bvh(const char *text, bvh_header *h, double **v, size_t *n)
{
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    if (!f) return SISR_E_IO;
    sisr_motion m;
    char err[256];
    int rc = sisr_motion_read(f, "test", &m, err, sizeof err);
    fclose(f);
    if (rc) fprintf(stderr, "%s\n", err);
    *h = m.skel;
    *v = m.values;
    *n = (size_t)m.frames;
    return rc;
}

static int node_index(const bvh_header *h, const char *name)
{
    for (int i = 0; i < h->nnodes; i++)
        if (!h->nodes[i].is_end_site && strcmp(h->nodes[i].name, name) == 0) return i;
    return -1;
}

/* deterministic uniform [0, 1) */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

/* row-major 3x3 rotation about axis (0 X, 1 Y, 2 Z), degrees (written independently of fk.c) */
static void rot3(int axis, double deg, double m[3][3])
{
    double a = deg * M_PI / 180.0, c = cos(a), s = sin(a);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    memset(m, 0, 9 * sizeof(double));
    m[axis][axis] = 1.0;
    m[i][i] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m[j][j] = c;
}

static void mul3(const double a[3][3], const double b[3][3], double r[3][3])
{
    double t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    memcpy(r, t, sizeof t);
}

/* local rotation of a node from the frame (product in channel order) */
static void local3(const bvh_node *nd, const double *f, double r[3][3])
{
    double m[3][3];
    rot3(0, 0, r);
    for (int k = 0; k < nd->nch; k++)
        if (BVH_IS_ROT(nd->ch[k])) {
            rot3(BVH_AXIS(nd->ch[k]), f[nd->first_channel + k], m);
            mul3(r, m, r);
        }
}

/* angle (deg) of a^T b by the axis-angle formula atan2(|skew|, trace - 1) */
static double angle3(const double a[3][3], const double b[3][3])
{
    double r[3][3] = {{0}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++) r[i][j] += a[k][i] * b[k][j];
    double x = r[2][1] - r[1][2], y = r[0][2] - r[2][0], z = r[1][0] - r[0][1];
    return atan2(sqrt(x * x + y * y + z * z), r[0][0] + r[1][1] + r[2][2] - 1.0) * 180.0 / M_PI;
}

/* Independent FK with 4x4 homogeneous matrices: World(child) = World(parent) T(offset) R. */
static void fk4(const bvh_header *h, const double *f, double *pos)
{
    double (*W)[4][4] = malloc((size_t)h->nnodes * sizeof *W);
    for (int i = 0; i < h->nnodes; i++) {
        const bvh_node *nd = &h->nodes[i];
        double L[4][4] = {{0}}, R[3][3], t[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
        for (int k = 0; k < nd->nch; k++)
            if (!BVH_IS_ROT(nd->ch[k])) t[BVH_AXIS(nd->ch[k])] = f[nd->first_channel + k];
        local3(nd, f, R);
        for (int a = 0; a < 3; a++) {
            for (int b = 0; b < 3; b++) L[a][b] = R[a][b];
            L[a][3] = t[a];
        }
        L[3][3] = 1;
        if (nd->parent < 0) {
            memcpy(W[i], L, sizeof L);
        } else {
            for (int a = 0; a < 4; a++)
                for (int b = 0; b < 4; b++) {
                    double s = 0;
                    for (int k = 0; k < 4; k++) s += W[nd->parent][a][k] * L[k][b];
                    W[i][a][b] = s;
                }
        }
        for (int a = 0; a < 3; a++) pos[3 * i + a] = W[i][a][3];
    }
    free(W);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Shell distances computed here (points = pos + 3 R e_a, then subtracted), sorted. */
static double *shell_sorted(const bvh_header *h, size_t n, const double *o, const double *d,
                            size_t *N)
{
    size_t nn = (size_t)h->nnodes, C = (size_t)h->nchannels, m = 0;
    double *po = malloc(nn * 3 * sizeof *po), *pd = malloc(nn * 3 * sizeof *pd);
    double *ro = malloc(nn * 9 * sizeof *ro), *rd = malloc(nn * 9 * sizeof *rd);
    double *all = malloc(n * (size_t)h->njoints * 3 * sizeof *all);
    for (size_t f = 0; f < n; f++) {
        bench_fk(h, o + f * C, po, ro);
        bench_fk(h, d + f * C, pd, rd);
        for (size_t i = 0; i < nn; i++) {
            if (h->nodes[i].is_end_site) continue;
            for (int a = 0; a < 3; a++) {
                double ss = 0;
                for (int r = 0; r < 3; r++) {
                    double p1 = po[3 * i + r] + 3.0 * ro[9 * i + 3 * r + a];
                    double p2 = pd[3 * i + r] + 3.0 * rd[9 * i + 3 * r + a];
                    ss += (p1 - p2) * (p1 - p2);
                }
                all[m++] = sqrt(ss);
            }
        }
    }
    qsort(all, m, sizeof *all, cmp_double);
    free(po);
    free(pd);
    free(ro);
    free(rd);
    *N = m;
    return all;
}

/* The nearest-rank 99th percentile of sorted values. */
static double p99_of(const double *s, size_t N)
{
    size_t k = (size_t)ceil(0.99 * (double)N); /* exact enough for the sizes used here */
    return s[k - 1];
}

/* ------------------------------------------------------------------ skeletons */

/* root (6 channels, ZXY) at the origin, a child at (0,10,0) (ZXY), its end site at (0,5,0) */
static const char *CHAIN =
    "HIERARCHY\n"
    "ROOT root\n{\n\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT child\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 1\nFrame Time: 0.0333333\n"
    "0 0 0 0 0 0 0 0 0\n";

/* one joint with 3 rotation channels ZXY and an end site */
static const char *SINGLE =
    "HIERARCHY\nROOT j\n{\n  OFFSET 1 2 3\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  End Site\n  {\n    OFFSET 0 4 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n";

/* a realistic header: CRLF, tabs, a 6-channel root in ZYX order, a LAFAN-style 6-channel
 * joint with a non-zero offset, YXZ and XYZ joints, named and unnamed end sites */
static const char *REAL =
    "HIERARCHY\r\n"
    "ROOT Hips\r\n{\r\n\tOFFSET 0.5 90.25 -1\r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\r\n"
    "\tJOINT Spine\r\n\t{\r\n\t\tOFFSET 0 12.5 0.75\r\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
    "\t\tJOINT Neck\r\n\t\t{\r\n\t\t\tOFFSET 0 20 0\r\n"
    "\t\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\r\n"
    "\t\t\tJOINT Head\r\n\t\t\t{\r\n\t\t\t\tOFFSET 0 8 1\r\n"
    "\t\t\t\tCHANNELS 3 Yrotation Xrotation Zrotation\r\n"
    "\t\t\t\tEnd Site HeadTop\r\n\t\t\t\t{\r\n\t\t\t\t\tOFFSET 0 10 0\r\n\t\t\t\t}\r\n"
    "\t\t\t}\r\n\t\t}\r\n"
    "\t\tJOINT LeftArm\r\n\t\t{\r\n\t\t\tOFFSET 15 18 0\r\n"
    "\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\r\n"
    "\t\t\tEnd Site\r\n\t\t\t{\r\n\t\t\t\tOFFSET 25 0 0\r\n\t\t\t}\r\n\t\t}\r\n"
    "\t}\r\n"
    "\tJOINT LeftLeg\r\n\t{\r\n\t\tOFFSET 9 -3 0\r\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
    "\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 -40 2\r\n\t\t}\r\n\t}\r\n"
    "}\r\n"
    "MOTION\r\nFrames: 3\r\nFrame Time: 0.0083333\r\n"
    "1.5 91 -2 10 -20 30  5 15 -25  0.1 20.2 -0.3 170 -45 60  8 12 -7  40 -30 20  -12 3 4\r\n"
    "1.6 91.1 -2.1 11 -21 31  6 16 -26  0.1 20.1 -0.2 175 -46 61  9 13 -8  41 -31 21  -13 4 5\r\n"
    "1.7 91.2 -2.2 12 -22 32  7 17 -27  0.2 20.0 -0.1 -179 -47 62  10 14 -9  42 -32 22  -14 5 6\r\n";

/* ------------------------------------------------------------------ tests */

static void test_fk(void)
{
    bvh_header h;
    double *v;
    size_t n;
    if (!CHECK(load_bvh(CHAIN, &h, &v, &n) == SISR_OK && n == 1 && h.nnodes == 3,
               "fk: chain read"))
        return;
    double pos[9], rot[27], f[9] = {0};

    f[3] = 90; /* root Zrotation */
    bench_fk(&h, f, pos, rot);
    CHECK(near(pos[3], -10, 1e-12) && near(pos[4], 0, 1e-12) && near(pos[5], 0, 1e-12),
          "fk: root Z 90 moves the child from (0,10,0) to (-10,0,0)");
    CHECK(near(pos[6], -15, 1e-12) && near(pos[7], 0, 1e-12) && near(pos[8], 0, 1e-12),
          "fk: ... and its end site to (-15,0,0)");
    CHECK(near(rot[0], 0, 1e-15) && near(rot[1], -1, 1e-15) && near(rot[3], 1, 1e-15) &&
              near(rot[4], 0, 1e-15) && near(rot[8], 1, 1e-15),
          "fk: root world rotation is Rz(90) (row-major)");

    /* within one CHANNELS line: Zrotation Xrotation -> R = Rz Rx; Rz90 Rx90 (0,10,0) = (0,0,10)
     * (the other order would give (-10,0,0)) */
    f[3] = 90;
    f[4] = 90;
    bench_fk(&h, f, pos, rot);
    CHECK(near(pos[3], 0, 1e-12) && near(pos[4], 0, 1e-12) && near(pos[5], 10, 1e-12),
          "fk: ZXY channel order, Z 90 X 90 puts the child at (0,0,10)");

    /* parent x child: root Z 90, child X 90: end = (-10,0,0) + Rz90 Rx90 (0,5,0) = (-10,0,5) */
    memset(f, 0, sizeof f);
    f[3] = 90;
    f[7] = 90;
    bench_fk(&h, f, pos, rot);
    CHECK(near(pos[6], -10, 1e-12) && near(pos[7], 0, 1e-12) && near(pos[8], 5, 1e-12),
          "fk: world = parent world x local: end site at (-10,0,5)");

    /* position channels replace the offset */
    memset(f, 0, sizeof f);
    f[0] = 1;
    f[1] = 2;
    f[2] = 3;
    f[3] = 90;
    bench_fk(&h, f, pos, rot);
    CHECK(near(pos[0], 1, 0) && near(pos[1], 2, 0) && near(pos[2], 3, 0) &&
              near(pos[3], -9, 1e-12) && near(pos[4], 2, 1e-12) && near(pos[5], 3, 1e-12),
          "fk: root position channels (1,2,3), child at (-9,2,3)");
    sisri_bvh_header_free(&h);
    free(v);

    /* a realistic skeleton: bench_fk against 4x4 homogeneous matrices, random frames */
    if (!CHECK(load_bvh(REAL, &h, &v, &n) == SISR_OK, "fk: realistic header read")) return;
    double *p1 = malloc((size_t)h.nnodes * 3 * sizeof *p1), *p2 = malloc((size_t)h.nnodes * 3 * sizeof *p2);
    double *r1 = malloc((size_t)h.nnodes * 9 * sizeof *r1), *fr = malloc((size_t)h.nchannels * sizeof *fr);
    double worst = 0;
    for (int t = 0; t < 200; t++) {
        for (int c = 0; c < h.nchannels; c++) fr[c] = 720 * urand() - 360;
        bench_fk(&h, fr, p1, r1);
        fk4(&h, fr, p2);
        for (int i = 0; i < 3 * h.nnodes; i++)
            if (fabs(p1[i] - p2[i]) > worst) worst = fabs(p1[i] - p2[i]);
    }
    CHECKF(worst < 1e-11, "fk: bench_fk equals a 4x4-matrix FK on 200 random frames (worst %.3g)",
           worst);
    free(p1);
    free(p2);
    free(r1);
    free(fr);
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_fk_error(void)
{
    bvh_header h;
    double *v;
    size_t n;
    if (!CHECK(load_bvh(CHAIN, &h, &v, &n) == SISR_OK, "fk error: chain read")) return;
    double o[9] = {0, 0, 0, 90, 0, 0, 0, 0, 0}, d[9];
    memcpy(d, o, sizeof d);
    d[3] = 91;
    bench_errors e;
    double s = sin(0.5 * M_PI / 180.0);
    int rc = bench_metrics(&h, 1, o, d, &e);
    CHECK(rc == SISR_OK, "fk error: bench_metrics ok");
    /* root 0, child at 10: 20 s, end site at 15: 30 s */
    CHECKF(near(e.fk_max, 30 * s, 1e-12), "fk error: max = 2*15*sin(0.5 deg) (%.15g)", e.fk_max);
    CHECKF(near(e.fk_mean, 50 * s / 3, 1e-12), "fk error: mean = (0 + 20 s + 30 s) / 3 (%.15g)",
           e.fk_mean);
    CHECKF(near(e.fk_rms, sqrt(1300 * s * s / 3), 1e-12), "fk error: rms (%.15g)", e.fk_rms);
    CHECK(e.rot_values == 6 && e.pos_values == 3 && e.joints == 2, "fk error: counts");
    CHECK(near(e.rot_max, 1, 1e-12) && near(e.rot_mean, 1.0 / 6, 1e-12) &&
              near(e.rot_rms, sqrt(1.0 / 6), 1e-12),
          "fk error: Euler error 1 of 6 rotation values");
    CHECK(near(e.geo_max, 1, 1e-12) && near(e.geo_mean, 0.5, 1e-12) &&
              near(e.geo_rms, sqrt(0.5), 1e-12),
          "fk error: geodesic 1 deg at the root, 0 at the child");
    CHECK(e.pos_mean == 0 && e.pos_max == 0, "fk error: position channels exact");
    /* shell (chord = 2 sin(0.5 deg) x distance from the Z axis): root 6s, 6s, 0; child's
     * points (3,10,0), (0,13,0), (0,10,3) before the turn: 2 s sqrt(109), 26 s, 20 s */
    CHECKF(near(e.shell_max, 26 * s, 1e-12) && near(e.shell_p99, 26 * s, 1e-12),
           "fk error: shell max = p99 = 2*13*sin(0.5 deg) with 6 points (%.15g %.15g)",
           e.shell_max, e.shell_p99);
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_geodesic(void)
{
    bvh_header h;
    double *v;
    size_t n;
    if (!CHECK(load_bvh(SINGLE, &h, &v, &n) == SISR_OK && h.nchannels == 3, "geodesic: read"))
        return;
    const double o[3] = {30, 20, 10}; /* Z X Y */
    bench_errors e;
    for (int a = 0; a < 3; a++) {
        double d[3] = {o[0], o[1], o[2]};
        d[a] += 3;
        int rc = bench_metrics(&h, 1, o, d, &e);
        CHECKF(rc == SISR_OK && near(e.geo_max, 3, 1e-12) && near(e.geo_mean, 3, 1e-12),
               "geodesic: +3 deg on channel %d of ZXY is 3 deg (%.15g)", a, e.geo_max);
        CHECK(near(e.rot_max, 3, 1e-12) && near(e.rot_mean, 1, 1e-12), "geodesic: Euler error");
    }
    /* two axes: the composed angle, against the matrix computation here */
    const double pairs[][3] = {{2, 0, 3}, {5, 4, 0}, {0, -7, 6}, {40, 0, -35}};
    for (size_t t = 0; t < sizeof pairs / sizeof pairs[0]; t++) {
        double d[3] = {o[0] + pairs[t][0], o[1] + pairs[t][1], o[2] + pairs[t][2]};
        double Ro[3][3], Rd[3][3];
        local3(&h.nodes[0], o, Ro);
        local3(&h.nodes[0], d, Rd);
        double want = angle3(Ro, Rd);
        int rc = bench_metrics(&h, 1, o, d, &e);
        CHECKF(rc == SISR_OK && near(e.geo_max, want, 1e-9),
               "geodesic: errors (%g, %g, %g) compose to %.12g deg (got %.12g)", pairs[t][0],
               pairs[t][1], pairs[t][2], want, e.geo_max);
    }
    /* the composed angle is not the sum or the norm of the errors: (2, 0, 3) with X = 20 */
    {
        double d[3] = {o[0] + 2, o[1], o[2] + 3};
        bench_metrics(&h, 1, o, d, &e);
        CHECKF(!near(e.geo_max, 5, 1e-3) && !near(e.geo_max, sqrt(13), 1e-3),
               "geodesic: (2,0,3) is neither 5 nor sqrt(13) (%.9g)", e.geo_max);
    }
    /* small angles keep their precision */
    for (int a = 0; a < 3; a++) {
        double d[3] = {o[0], o[1], o[2]};
        d[a] += 1e-7;
        double got = (bench_metrics(&h, 1, o, d, &e), e.geo_max);
        /* the step actually stored: d[a] - o[a] rounded */
        double step = d[a] - o[a];
        CHECKF(fabs(got - step) < 1e-4 * step, "geodesic: +1e-7 deg on channel %d gives %.9g",
               a, got);
    }
    /* a wrapped decode is the same rotation */
    {
        double d[3] = {o[0] + 360, o[1] - 720, o[2] + 360};
        bench_metrics(&h, 1, o, d, &e);
        CHECKF(e.geo_max < 1e-12 && e.rot_max < 1e-12, "geodesic: +-360 is 0 (%.3g)", e.geo_max);
    }
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_wrap(void)
{
    bvh_header h;
    double *v;
    size_t n;
    if (!CHECK(load_bvh(SINGLE, &h, &v, &n) == SISR_OK, "wrap: read")) return;
    bench_errors e;
    double o[3] = {179, 0, 720.5}, d[3] = {-179, 360, 0};
    int rc = bench_metrics(&h, 1, o, d, &e);
    CHECK(rc == SISR_OK, "wrap: ok");
    CHECKF(near(e.rot_max, 2, 1e-12), "wrap: 179 vs -179 is 2 deg (max %.15g)", e.rot_max);
    CHECKF(near(e.rot_mean, 2.5 / 3, 1e-12), "wrap: mean (2 + 0 + 0.5) / 3 (%.15g)", e.rot_mean);
    CHECKF(near(e.rot_rms, sqrt(4.25 / 3), 1e-12), "wrap: rms (%.15g)", e.rot_rms);
    double one[3] = {0, 0, 0}, two[3] = {360, -360, 1080};
    bench_metrics(&h, 1, one, two, &e);
    CHECK(e.rot_max < 1e-12, "wrap: 0 vs 360, -360, 1080 is 0");
    double a1[3] = {-180, 90, 10}, a2[3] = {180, -270, 10};
    bench_metrics(&h, 1, a1, a2, &e);
    CHECK(e.rot_max < 1e-12, "wrap: -180 vs 180 and 90 vs -270 are 0");
    double b1[3] = {0, 0, 0}, b2[3] = {180, -180, 181};
    bench_metrics(&h, 1, b1, b2, &e);
    CHECK(near(e.rot_max, 180, 1e-12) && near(e.rot_mean, 539.0 / 3, 1e-12),
          "wrap: 180 apart is 180, 181 apart is 179");
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_identical(void)
{
    bvh_header h;
    double *v;
    size_t n;
    if (!CHECK(load_bvh(REAL, &h, &v, &n) == SISR_OK && n == 3, "identical: read")) return;
    bench_errors e;
    memset(&e, 0xff, sizeof e);
    int rc = bench_metrics(&h, n, v, v, &e);
    CHECK(rc == SISR_OK, "identical: ok");
    CHECK(e.rot_mean == 0 && e.rot_rms == 0 && e.rot_max == 0 && e.geo_mean == 0 &&
              e.geo_rms == 0 && e.geo_max == 0 && e.pos_mean == 0 && e.pos_max == 0 &&
              e.fk_mean == 0 && e.fk_rms == 0 && e.fk_max == 0 && e.shell_max == 0 &&
              e.shell_p99 == 0,
          "identical: every error is 0");
    /* 6 joints: Hips 6 ch, Spine 3, Neck 6, Head 3, LeftArm 3, LeftLeg 3 = 24 */
    CHECKF(e.rot_values == 3 * 18 && e.pos_values == 3 * 6 && e.joints == 6,
           "identical: counts rot %zu pos %zu joints %zu", e.rot_values, e.pos_values, e.joints);
    rc = bench_metrics(&h, 0, v, v, &e);
    CHECK(rc == SISR_OK && e.rot_values == 0 && e.pos_values == 0 && e.joints == 6 &&
              e.fk_max == 0 && e.shell_p99 == 0,
          "identical: 0 frames");
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_position(void)
{
    bvh_header h;
    double *v;
    size_t n;
    if (!CHECK(load_bvh(CHAIN, &h, &v, &n) == SISR_OK, "position: read")) return;
    double o[18] = {1, 2, 3, 10, 20, 30, 5, 6, 7, 1, 2, 3, 10, 20, 30, 5, 6, 7}, d[18];
    memcpy(d, o, sizeof d);
    d[0] += 0.5;
    d[1] -= 0.25;
    d[11] += 2; /* frame 1: Z by 2 */
    bench_errors e;
    int rc = bench_metrics(&h, 2, o, d, &e);
    CHECK(rc == SISR_OK, "position: ok");
    CHECKF(near(e.pos_mean, 2.75 / 6, 1e-12) && near(e.pos_max, 2, 1e-12),
           "position: channel errors mean (0.5 + 0.25 + 2) / 6, max 2 (%.15g %.15g)",
           e.pos_mean, e.pos_max);
    double t0 = sqrt(0.25 + 0.0625);
    /* a translation moves every node and every shell point by itself */
    CHECKF(near(e.fk_max, 2, 1e-12) && near(e.fk_mean, (3 * t0 + 3 * 2) / 6, 1e-12) &&
               near(e.fk_rms, sqrt((3 * t0 * t0 + 3 * 4) / 6), 1e-12),
           "position: FK mean %.15g max %.15g", e.fk_mean, e.fk_max);
    CHECK(near(e.shell_max, 2, 1e-12) && near(e.shell_p99, 2, 1e-12) && e.rot_max == 0 &&
              e.geo_max == 0,
          "position: shell max = p99 = 2, rotations exact");
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_shell(void)
{
    bvh_header h;
    double *v;
    size_t n;
    bench_errors e;
    double s = sin(0.5 * M_PI / 180.0);
    if (!CHECK(load_bvh(SINGLE, &h, &v, &n) == SISR_OK, "shell: read")) return;
    {
        double o[3] = {0, 0, 0}, d[3] = {1, 0, 0}; /* Z by 1 deg */
        int rc = bench_metrics(&h, 1, o, d, &e);
        /* points 3 along x and y move by 2*3*sin(0.5 deg), along z not at all: 3 values */
        CHECKF(rc == SISR_OK && near(e.shell_max, 6 * s, 1e-13) && near(e.shell_p99, 6 * s, 1e-13),
               "shell: root Z 1 deg moves its x, y points by 2*3*sin(0.5 deg) (%.15g %.15g)",
               e.shell_max, e.shell_p99);
        /* the end site at 4 from the joint moves by 2*4*sin(0.5 deg); the joint itself not */
        CHECK(near(e.fk_max, 8 * s, 1e-13) && near(e.fk_mean, 4 * s, 1e-13), "shell: FK too");
        /* rotating about X instead: y and z points move */
        double d2[3] = {0, 1, 0};
        bench_metrics(&h, 1, o, d2, &e);
        CHECK(near(e.shell_max, 6 * s, 1e-13), "shell: root X 1 deg, same distance");
    }
    sisri_bvh_header_free(&h);
    free(v);

    /* the chain over 100 frames, 2 of them with 1 deg on the root's Z: 600 points, sorted
     * 590 zeros, 4 x 6 s, 2 x 20 s, 2 x 2 s sqrt(109), 2 x 26 s; rank ceil(594) -> 6 s */
    if (!CHECK(load_bvh(CHAIN, &h, &v, &n) == SISR_OK, "shell: chain read")) return;
    {
        size_t nf = 100;
        double *o = calloc(nf * 9, sizeof *o), *d = calloc(nf * 9, sizeof *d);
        for (size_t f = 0; f < nf; f++) o[9 * f + 3] = d[9 * f + 3] = 90;
        d[9 * 17 + 3] = 91;
        d[9 * 60 + 3] = 89;
        int rc = bench_metrics(&h, nf, o, d, &e);
        CHECKF(rc == SISR_OK && near(e.shell_max, 26 * s, 1e-12),
               "shell: chain max = 2*13*sin(0.5 deg) (%.15g)", e.shell_max);
        CHECKF(near(e.shell_p99, 6 * s, 1e-12), "shell: chain p99 = 2*3*sin(0.5 deg) (%.15g)",
               e.shell_p99);
        /* one more wrong frame: 585 zeros, 6 x 6 s, 3 x 20 s (ranks 592..594), ...: 20 s */
        d[9 * 99 + 3] = 91;
        bench_metrics(&h, nf, o, d, &e);
        CHECKF(near(e.shell_p99, 20 * s, 1e-12),
               "shell: 3 wrong frames, p99 = 2*10*sin(0.5 deg) (%.15g)", e.shell_p99);
        free(o);
        free(d);
    }
    sisri_bvh_header_free(&h);
    free(v);
}

/* p99 against a full sort, on clips large enough to need the histogram refinement */
static void test_percentile(void)
{
    bvh_header h;
    double *v;
    size_t n;
    bench_errors e;
    if (!CHECK(load_bvh(CHAIN, &h, &v, &n) == SISR_OK, "p99: read")) return;
    const size_t sizes[] = {7, 1000, 10000, 20000, 50001}; /* N = 6 x: 42 .. 300006 */
    for (size_t t = 0; t < sizeof sizes / sizeof sizes[0]; t++) {
        size_t nf = sizes[t];
        double *o = malloc(nf * 9 * sizeof *o), *d = malloc(nf * 9 * sizeof *d);
        for (size_t i = 0; i < nf * 9; i++) {
            o[i] = 360 * urand() - 180;
            d[i] = o[i] + (urand() - 0.5) * (i % 9 < 3 ? 0.2 : 2.0);
        }
        int rc = bench_metrics(&h, nf, o, d, &e);
        size_t N;
        double *srt = shell_sorted(&h, nf, o, d, &N);
        double want = p99_of(srt, N);
        size_t k = (size_t)ceil(0.99 * (double)N);
        /* the neighbours are far enough apart that a wrong rank would show */
        double gap = fmin(k < N ? srt[k] - want : INFINITY, k > 1 ? want - srt[k - 2] : INFINITY);
        CHECKF(rc == SISR_OK && near(e.shell_p99, want, 1e-12 * want) && gap > 1e-9 * want &&
                   near(e.shell_max, srt[N - 1], 1e-12 * srt[N - 1]),
               "p99: random decode, %zu points: %.15g (sorted %.15g, max %.15g)", N,
               e.shell_p99, want, e.shell_max);
        free(srt);
        free(o);
        free(d);
    }

    /* one bin of the first histogram holding every value (root translations of 1 .. 1.06,
     * all with the same top 16 bits): a second level */
    {
        size_t nf = 30000, N;
        double *o = calloc(nf * 9, sizeof *o), *d = calloc(nf * 9, sizeof *d);
        for (size_t f = 0; f < nf; f++) d[9 * f + 1] = 1 + 0.06 * urand();
        int rc = bench_metrics(&h, nf, o, d, &e);
        double *srt = shell_sorted(&h, nf, o, d, &N);
        double want = p99_of(srt, N);
        CHECKF(rc == SISR_OK && near(e.shell_p99, want, 1e-12) && near(e.shell_max, srt[N - 1], 1e-12),
               "p99: every value in one top bin (%zu points): %.17g (sorted %.17g)", N,
               e.shell_p99, want);
        free(srt);
        free(o);
        free(d);
    }

    /* values 1 and the next double: every level of the refinement, down to the last bits */
    {
        size_t nf = 30000;
        double *o = calloc(nf * 9, sizeof *o), *d = calloc(nf * 9, sizeof *d);
        double up = nextafter(1.0, 2.0);
        for (size_t f = 0; f < nf; f++) d[9 * f] = f % 50 == 0 ? up : 1.0; /* 2 % */
        int rc = bench_metrics(&h, nf, o, d, &e);
        CHECKF(rc == SISR_OK && e.shell_p99 == up && e.shell_max == up,
               "p99: 2 %% at 1 + ulp: p99 is 1 + ulp exactly (%.17g)", e.shell_p99);
        for (size_t f = 0; f < nf; f++) d[9 * f] = f % 200 == 0 ? up : 1.0; /* 0.5 % */
        rc = bench_metrics(&h, nf, o, d, &e);
        CHECKF(rc == SISR_OK && e.shell_p99 == 1.0 && e.shell_max == up,
               "p99: 0.5 %% at 1 + ulp: p99 is 1 exactly (%.17g)", e.shell_p99);
        /* all equal and large: the shortcut */
        for (size_t f = 0; f < nf; f++) d[9 * f] = 0;
        rc = bench_metrics(&h, nf, o, d, &e);
        CHECK(rc == SISR_OK && e.shell_p99 == 0 && e.shell_max == 0, "p99: identical, 180000 points");
        free(o);
        free(d);
    }
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_errors(void)
{
    bvh_header h;
    double *v;
    size_t n;
    bench_errors e;
    if (!CHECK(load_bvh(CHAIN, &h, &v, &n) == SISR_OK, "errors: read")) return;
    double o[18] = {0}, d[18] = {0};
    const double bad[] = {NAN, INFINITY, -INFINITY};
    for (int b = 0; b < 3; b++) {
        for (int c = 0; c < 18; c += 7) {
            memset(d, 0, sizeof d);
            d[c] = bad[b];
            memset(&e, 0x55, sizeof e);
            int rc = bench_metrics(&h, 2, o, d, &e);
            CHECKF(rc == SISR_E_PARAM && e.rot_max == 0 && e.fk_max == 0 && e.rot_values == 0,
                   "errors: decoded %g at value %d: SISR_E_PARAM, errors zeroed", bad[b], c);
        }
    }
    memset(d, 0, sizeof d);
    o[4] = NAN;
    CHECK(bench_metrics(&h, 2, o, d, &e) == SISR_E_PARAM, "errors: NaN in the original");
    o[4] = 0;
    /* huge but finite positions: the result overflows */
    d[0] = 1e308;
    o[0] = -1e308;
    CHECK(bench_metrics(&h, 2, o, d, &e) == SISR_E_PARAM, "errors: overflowing kinematics");
    d[0] = o[0] = 0;
    CHECK(bench_metrics(&h, 2, o, d, &e) == SISR_OK, "errors: the same data is fine");
    CHECK(bench_metrics(&h, 2, NULL, d, &e) == SISR_E_PARAM &&
              bench_metrics(NULL, 2, o, d, &e) == SISR_E_PARAM &&
              bench_metrics(&h, 2, o, d, NULL) == SISR_E_PARAM,
          "errors: NULL arguments");
    h.nchannels = 8; /* the child's channels no longer fit */
    CHECK(bench_metrics(&h, 2, o, d, &e) == SISR_E_PARAM, "errors: inconsistent header");
    h.nchannels = 9;
    sisri_bvh_header_free(&h);
    free(v);
}

static void test_reader(void)
{
    bvh_header h;
    double *v;
    size_t n;
    bench_errors e;
    int rc = load_bvh(REAL, &h, &v, &n);
    if (!CHECK(rc == SISR_OK && n == 3 && h.nchannels == 24 && h.nnodes == 9 && h.njoints == 6,
               "reader: realistic BVH read (9 nodes, 6 joints, 24 channels, 3 frames)"))
        return;
    int head = node_index(&h, "Head"), neck = node_index(&h, "Neck");
    if (!CHECK(head > 0 && neck > 0 && h.nodes[head].ch[0] == BVH_YROT, "reader: names, YXZ"))
        return;
    double *d = malloc(n * 24 * sizeof *d);
    memcpy(d, v, n * 24 * sizeof *d);
    /* frame 1: Head's Yrotation 9 -> 9.5, Neck's Zrotation 175 -> -184 (1 deg, across the
     * wrap); frame 2: Neck's Yposition +0.3 */
    int hc = h.nodes[head].first_channel, nc = h.nodes[neck].first_channel;
    d[24 + hc] += 0.5;
    d[24 + nc + 3] = v[24 + nc + 3] - 360 + 1;
    d[48 + nc + 1] += 0.3;
    rc = bench_metrics(&h, n, v, d, &e);
    CHECK(rc == SISR_OK, "reader: metrics ok");
    CHECKF(e.rot_values == 54 && e.pos_values == 18 && e.joints == 6,
           "reader: counts %zu %zu %zu", e.rot_values, e.pos_values, e.joints);
    CHECKF(near(e.rot_max, 1, 1e-9) && near(e.rot_mean, 1.5 / 54, 1e-9),
           "reader: Euler max 1 (wrap-aware), mean 1.5 / 54 (%.12g %.12g)", e.rot_max, e.rot_mean);
    CHECKF(near(e.pos_max, 0.3, 1e-9) && near(e.pos_mean, 0.3 / 18, 1e-9),
           "reader: position max 0.3 mean 0.3 / 18 (%.12g)", e.pos_max);
    /* geodesic: Head 0.5 (its first channel), Neck 1 (first channel) */
    CHECKF(near(e.geo_max, 1, 1e-9) && near(e.geo_mean, 1.5 / 18, 1e-9),
           "reader: geodesic max 1, mean 1.5 / 18 (%.12g %.12g)", e.geo_max, e.geo_mean);
    /* FK: against the independent implementation */
    double *p1 = malloc(9 * 3 * sizeof *p1), *p2 = malloc(9 * 3 * sizeof *p2), mx = 0, sum = 0;
    for (size_t f = 0; f < n; f++) {
        fk4(&h, v + 24 * f, p1);
        fk4(&h, d + 24 * f, p2);
        for (int i = 0; i < 9; i++) {
            double dist = sqrt((p1[3 * i] - p2[3 * i]) * (p1[3 * i] - p2[3 * i]) +
                               (p1[3 * i + 1] - p2[3 * i + 1]) * (p1[3 * i + 1] - p2[3 * i + 1]) +
                               (p1[3 * i + 2] - p2[3 * i + 2]) * (p1[3 * i + 2] - p2[3 * i + 2]));
            sum += dist;
            if (dist > mx) mx = dist;
        }
    }
    CHECKF(near(e.fk_max, mx, 1e-9) && near(e.fk_mean, sum / (9 * 3), 1e-9) && mx > 0.1,
           "reader: FK max %.12g mean %.12g as the 4x4 FK", e.fk_max, e.fk_mean);
    size_t N;
    double *srt = shell_sorted(&h, n, v, d, &N);
    CHECKF(N == 54 && near(e.shell_max, srt[N - 1], 1e-9) && near(e.shell_p99, srt[N - 1], 1e-9),
           "reader: shell over 54 points, p99 = max (%.12g)", e.shell_p99);
    free(srt);
    free(p1);
    free(p2);
    free(d);
    sisri_bvh_header_free(&h);
    free(v);
}

int main(void)
{
    test_fk();
    test_fk_error();
    test_geodesic();
    test_wrap();
    test_identical();
    test_position();
    test_shell();
    test_percentile();
    test_errors();
    test_reader();
    return check_done();
}
