/*
 * test_analyze.c - sisr-analyze's analysis (analyze/): segmentation of a synthetic clip made
 * of repeated known actions finds its cuts; the features of two copies of a clip at
 * different speeds are close (and far from another action's); PCA and sparse PCA agree with
 * a direct computation on small matrices (Jacobi eigenvalues, all supports enumerated); the
 * alignment score of perfectly aligned activations is 0, on given times and on a clip whose
 * joints move in step; Bullseye, kNN and the class labels on known cases.
 */
#define _POSIX_C_SOURCE 200809L /* fmemopen */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "clips.h"
#include "coordination.h"
#include "decompose.h"
#include "dict.h"
#include "evaluate.h"
#include "labels.h"
#include "pca.h"
#include "sisr.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ synthetic clips */

#define NJ 6 /* ROOT (6 channels) and 5 joints of 3 rotations */

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* The shape of action `kind` at phase u in [0, 1) for channel c: kind 0 is a movement that
 * reverses at every instance boundary for all joints at once (|sin(pi u)|: the breaking pose
 * the segmentation looks for), with a per-channel amplitude; kind 1 the same event with other
 * amplitudes and a second bump. */
static double action(int kind, int c, double u, const double *amp)
{
    double base = fabs(sin(M_PI * u));
    if (kind == 1) base = 0.6 * base + 0.4 * fabs(sin(2.0 * M_PI * u));
    return amp[c] * base;
}

/* A BVH text of `inst` instances of `len` frames at 60 fps; `phase_jitter` shifts every
 * joint's movement by its own amount of frames (0: all joints in step). */
static char *make_bvh(int kind, int inst, int len, uint64_t seed, double phase_jitter, size_t *size)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, size);
    if (!f) return NULL;
    fputs("HIERARCHY\nROOT hip\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n", f);
    for (int j = 1; j < NJ; j++)
        fprintf(f, " JOINT j%d\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n", j);
    fputs("  End Site\n  {\n   OFFSET 0 1 0\n  }\n", f);
    for (int j = 1; j < NJ; j++) fputs(" }\n", f);
    fprintf(f, "}\nMOTION\nFrames: %d\nFrame Time: 0.0166667\n", inst * len);
    double amp[3 * NJ], shift[NJ];
    uint64_t s = seed;
    for (int c = 0; c < 3 * NJ; c++) amp[c] = (kind ? 30.0 : 10.0) + 20.0 * urand(&s);
    for (int j = 0; j < NJ; j++) shift[j] = phase_jitter * (urand(&s) - 0.5);
    for (int t = 0; t < inst * len; t++) {
        fprintf(f, "0 90 0");
        for (int j = 0; j < NJ; j++)
            for (int k = 0; k < 3; k++) {
                double tt = t + shift[j];
                double u = fmod(tt / len, 1.0);
                if (u < 0) u += 1.0;
                fprintf(f, " %.4f", action(kind, 3 * j + k, u, amp));
            }
        fputc('\n', f);
    }
    fclose(f);
    return buf;
}

static int load_text(const char *text, size_t len, const char *name, an_clip *c)
{
    FILE *f = fmemopen((void *)text, len, "rb");
    char err[256];
    int rc = f ? an_clip_read(f, name, c, err, sizeof err) : -1;
    if (f) fclose(f);
    if (rc) printf("# %s: %s\n", name, err);
    return rc;
}

static int make_clip(int kind, int inst, int len, uint64_t seed, double jitter, an_clip *c)
{
    size_t n;
    char *t = make_bvh(kind, inst, len, seed, jitter, &n);
    int rc = t ? load_text(t, n, "synthetic.bvh", c) : -1;
    free(t);
    return rc;
}

static void test_segments(const sparse_dict *d)
{
    an_params p;
    an_params_default(&p);
    an_clip c;
    if (!CHECK(make_clip(0, 8, 45, 3, 0.0, &c) == 0, "synthetic clip of 8 instances of 45 frames parses")) return;
    an_decomp dc;
    int rc = an_decompose(&c, d, &p, &dc);
    CHECK(rc == SISR_OK, "decomposition of the synthetic clip");
    int found = 0, extra = 0;
    for (int k = 1; k < 8; k++)
        for (int i = 0; i < dc.seg.ncuts; i++)
            if (abs(dc.seg.cuts[i] - 45 * k) <= 3) {
                found++;
                break;
            }
    extra = dc.seg.ncuts - found;
    CHECKF(found == 7 && extra == 0, "segmentation finds the 7 instance boundaries within 3 frames, 50 ms (%d found, %d others)",
           found, extra);
    CHECKF(dc.nsegs == 8 && dc.njoints == NJ && dc.nrot == 3 * NJ, "8 segments, %d joints, %d rotation channels",
           dc.njoints, dc.nrot);
    int nw, first = an_whole_segments(&dc, &nw);
    CHECK(first == 1 && nw == 6, "the 6 interior segments are the whole ones");
    /* the residual bookkeeping: a perfect repeated action is mostly explained */
    double rms, rel;
    an_fit_error(&dc, &rms, &rel);
    CHECKF(rel < 0.5 && rms > 0, "one activation explains most of each segment (residual %.1f %%)", 100 * rel);
    an_decomp_free(&dc);
    an_clip_free(&c);
}

static void test_speed(const sparse_dict *d)
{
    an_params p;
    an_params_default(&p);
    an_clip slow, fast, other;
    int ok = make_clip(0, 8, 48, 5, 0.0, &slow) == 0;
    ok &= make_clip(0, 12, 32, 5, 0.0, &fast) == 0; /* the same clip 1.5 times faster */
    ok &= make_clip(1, 8, 48, 6, 0.0, &other) == 0;
    if (!CHECK(ok, "three synthetic clips")) return;
    an_decomp a, b, o;
    ok = an_decompose(&slow, d, &p, &a) == SISR_OK && an_decompose(&fast, d, &p, &b) == SISR_OK &&
         an_decompose(&other, d, &p, &o) == SISR_OK;
    if (CHECK(ok, "decompositions")) {
        int D = an_feature_len(&a);
        double *fa = malloc(3 * (size_t)D * sizeof *fa), *fb = fa + D, *fo = fb + D;
        an_clip_feature(&a, fa);
        an_clip_feature(&b, fb);
        an_clip_feature(&o, fo);
        double dab = sqrt(an_dist2(fa, fb, D)), dao = sqrt(an_dist2(fa, fo, D)), na = 0;
        for (int k = 0; k < D; k++) na += fa[k] * fa[k];
        na = sqrt(na);
        CHECKF(dab < 0.1 * na, "features of a clip at two speeds are close (distance %.3g, norm %.3g)", dab, na);
        CHECKF(dab < 0.25 * dao, "and much closer than another action (%.3g vs %.3g)", dab, dao);
        free(fa);
    }
    an_decomp_free(&a);
    an_decomp_free(&b);
    an_decomp_free(&o);
    an_clip_free(&slow);
    an_clip_free(&fast);
    an_clip_free(&other);
}

/* ------------------------------------------------------------------ PCA, sparse PCA */

/* Eigen-decomposition of a symmetric n x n matrix by cyclic Jacobi rotations (the direct
 * computation the tests compare with): eigenvalues in ev, eigenvectors in the columns of V. */
static void jacobi(double *A, int n, double *ev, double *V)
{
    for (int i = 0; i < n * n; i++) V[i] = (i / n == i % n);
    for (int sweep = 0; sweep < 100; sweep++) {
        double off = 0;
        for (int i = 0; i < n; i++)
            for (int j = i + 1; j < n; j++) off += A[i * n + j] * A[i * n + j];
        if (off < 1e-30) break;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) {
                if (fabs(A[p * n + q]) < 1e-300) continue;
                double th = (A[q * n + q] - A[p * n + p]) / (2 * A[p * n + q]);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < n; k++) {
                    double akp = A[k * n + p], akq = A[k * n + q];
                    A[k * n + p] = c * akp - s * akq;
                    A[k * n + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; k++) {
                    double apk = A[p * n + k], aqk = A[q * n + k];
                    A[p * n + k] = c * apk - s * aqk;
                    A[q * n + k] = s * apk + c * aqk;
                }
                for (int k = 0; k < n; k++) {
                    double vkp = V[k * n + p], vkq = V[k * n + q];
                    V[k * n + p] = c * vkp - s * vkq;
                    V[k * n + q] = s * vkp + c * vkq;
                }
            }
    }
    for (int i = 0; i < n; i++) ev[i] = A[i * n + i];
}

static void covariance(const double *X, int N, int D, double *C)
{
    double mean[16] = {0};
    for (int i = 0; i < N; i++)
        for (int j = 0; j < D; j++) mean[j] += X[i * D + j] / N;
    for (int a = 0; a < D; a++)
        for (int b = 0; b < D; b++) {
            double s = 0;
            for (int i = 0; i < N; i++) s += (X[i * D + a] - mean[a]) * (X[i * D + b] - mean[b]);
            C[a * D + b] = s / N;
        }
}

static void test_pca(void)
{
    enum { N = 9, D = 4 };
    double X[N * D];
    uint64_t s = 11;
    for (int i = 0; i < N; i++) {
        double z1 = urand(&s) - 0.5, z2 = urand(&s) - 0.5;
        X[i * D + 0] = 3 * z1 + 0.1 * (urand(&s) - 0.5);
        X[i * D + 1] = -2 * z1 + z2;
        X[i * D + 2] = z2 + 0.3 * (urand(&s) - 0.5);
        X[i * D + 3] = 0.5 * (urand(&s) - 0.5);
    }
    double C[D * D], ev[D], E[D * D], mean[D], V[D * D], var[D];
    covariance(X, N, D, C);
    jacobi(C, D, ev, E);
    /* order the direct eigenpairs by decreasing eigenvalue */
    int ord[D] = {0, 1, 2, 3};
    for (int i = 0; i < D; i++)
        for (int j = i + 1; j < D; j++)
            if (ev[ord[j]] > ev[ord[i]]) {
                int t = ord[i];
                ord[i] = ord[j];
                ord[j] = t;
            }
    int rc = an_pca(X, N, D, 3, mean, V, var);
    CHECK(rc == 0, "an_pca on a 9 x 4 matrix");
    double worst_v = 0, worst_l = 0;
    for (int c = 0; c < 3; c++) {
        double dot = 0;
        for (int j = 0; j < D; j++) dot += V[c * D + j] * E[j * D + ord[c]];
        worst_v = fmax(worst_v, 1 - fabs(dot));
        worst_l = fmax(worst_l, fabs(var[c] - ev[ord[c]]) / ev[ord[0]]);
    }
    CHECKF(worst_v < 1e-10 && worst_l < 1e-12,
           "PCA loadings and variances equal the Jacobi eigenpairs of the covariance (1 - |cos| %.1e, var %.1e)",
           worst_v, worst_l);
    double Z[N * 3];
    an_project(X, N, D, mean, V, 3, Z);
    double zvar = 0;
    for (int i = 0; i < N; i++) zvar += Z[i * 3] * Z[i * 3] / N;
    CHECKF(fabs(zvar - ev[ord[0]]) < 1e-12 * ev[ord[0]], "the first scores' variance is the top eigenvalue");

    /* sparse PCA with card = D is PCA */
    double Vs[D * D], vars[D];
    rc = an_spca(X, N, D, 2, D, mean, Vs, vars);
    double dot = 0;
    for (int j = 0; j < D; j++) dot += Vs[j] * V[j];
    CHECKF(rc == 0 && fabs(dot) > 1 - 1e-9 && fabs(vars[0] - var[0]) < 1e-9 * var[0],
           "sparse PCA without a cardinality limit gives the first principal component");
}

/* The largest eigenvalue of the card x card principal submatrix of C on `sup` (Jacobi). */
static double sub_lambda(const double *C, int D, const int *sup, int card, double *vec)
{
    double A[36], ev[6], E[36];
    for (int a = 0; a < card; a++)
        for (int b = 0; b < card; b++) A[a * card + b] = C[sup[a] * D + sup[b]];
    jacobi(A, card, ev, E);
    int best = 0;
    for (int i = 1; i < card; i++)
        if (ev[i] > ev[best]) best = i;
    for (int a = 0; a < card; a++) vec[a] = E[a * card + best];
    return ev[best];
}

static void test_spca(void)
{
    enum { N = 12, D = 6, CARD = 2 };
    double X[N * D];
    int agree = 0, trials = 0;
    for (uint64_t seed = 1; seed <= 20; seed++) {
        uint64_t s = seed * 7919;
        for (int i = 0; i < N; i++) {
            double z = urand(&s) - 0.5, z2 = urand(&s) - 0.5;
            for (int j = 0; j < D; j++) X[i * D + j] = 0.4 * (urand(&s) - 0.5);
            /* a strong pair of correlated variables and a weaker spread-out factor */
            X[i * D + 1] += 2.0 * z;
            X[i * D + 4] -= 1.5 * z;
            for (int j = 0; j < D; j++) X[i * D + j] += 0.6 * z2;
        }
        double C[D * D], mean[D], V[2 * D], var[2];
        covariance(X, N, D, C);
        /* direct: every support of CARD variables, the best principal submatrix */
        double best = -1, vec[6], bestvec[D];
        int sup[2] = {0, 1};
        for (int a = 0; a < D; a++)
            for (int b = a + 1; b < D; b++) {
                int su[2] = {a, b};
                double l = sub_lambda(C, D, su, CARD, vec);
                if (l > best) {
                    best = l;
                    sup[0] = a;
                    sup[1] = b;
                    memset(bestvec, 0, sizeof bestvec);
                    bestvec[a] = vec[0];
                    bestvec[b] = vec[1];
                }
            }
        trials++;
        if (an_spca(X, N, D, 2, CARD, mean, V, var) != 0) continue;
        int nz = 0;
        double dot = 0;
        for (int j = 0; j < D; j++) {
            nz += V[j] != 0;
            dot += V[j] * bestvec[j];
        }
        if (nz == CARD && V[sup[0]] != 0 && V[sup[1]] != 0 && fabs(var[0] - best) < 1e-9 * best &&
            fabs(dot) > 1 - 1e-9)
            agree++;
    }
    CHECKF(agree == trials,
           "sparse PCA (card 2) finds the best 2-variable component of all supports in %d of %d matrices", agree, trials);
}

/* ------------------------------------------------------------------ alignment */

static void test_alignment(const sparse_dict *d)
{
    double t[3 * 5];
    for (int s = 0; s < 5; s++) {
        t[0 * 5 + s] = 10.0 * s + 1.0;
        t[1 * 5 + s] = 10.0 * s + 1.0;
        t[2 * 5 + s] = 10.0 * s + 4.0; /* a constant lag is still aligned */
    }
    CHECK(an_alignment_score(t, 3, 5, NULL, NULL, NULL) == 0.0, "perfectly aligned activation times score 0");
    t[2 * 5 + 3] += 2.0;
    int a = -1, b = -1;
    double sc = an_alignment_score(t, 3, 5, NULL, &a, &b);
    /* differences to joint 0: 3 3 3 5 3, mean 3.4, deviations -.4 -.4 -.4 1.6 -.4 */
    double want = sqrt((4 * 0.16 + 2.56) / 5);
    CHECKF(fabs(sc - want) < 1e-12 && b == 2, "one late activation: the score is the zero-mean std %.4f (got %.4f)",
           want, sc);
    t[0] = NAN;
    CHECK(an_alignment_score(t, 3, 5, NULL, NULL, NULL) > 0, "a missing activation is skipped");
    CHECK(an_pair_alignment(t, t + 5, 1) == -1.0, "one common segment is not enough for a score");

    /* a clip whose joints all move in step (no jitter): the decomposition puts every joint's
     * activation at the same place in every segment */
    an_params p;
    an_params_default(&p);
    an_clip c, cj;
    if (!CHECK(make_clip(0, 8, 45, 9, 0.0, &c) == 0 && make_clip(0, 8, 45, 9, 12.0, &cj) == 0, "clips in and out of step"))
        return;
    an_decomp dc, dj;
    if (CHECK(an_decompose(&c, d, &p, &dc) == SISR_OK && an_decompose(&cj, d, &p, &dj) == SISR_OK, "decompositions")) {
        int nw, first = an_whole_segments(&dc, &nw);
        double *tm = malloc((size_t)dc.njoints * nw * sizeof *tm);
        for (int j = 0; j < dc.njoints; j++)
            for (int s = 0; s < nw; s++) tm[j * nw + s] = dc.segs[first + s].time[j];
        double s0 = an_alignment_score(tm, dc.njoints, nw, NULL, NULL, NULL);
        free(tm);
        CHECKF(s0 >= 0 && s0 < 1e-9, "joints moving in step: alignment score %.3g", s0);
        int nwj, fj = an_whole_segments(&dj, &nwj);
        tm = malloc((size_t)dj.njoints * nwj * sizeof *tm);
        for (int j = 0; j < dj.njoints; j++)
            for (int s = 0; s < nwj; s++) tm[j * nwj + s] = dj.segs[fj + s].time[j];
        double s1 = an_alignment_score(tm, dj.njoints, nwj, NULL, NULL, NULL);
        free(tm);
        CHECKF(s1 > 1.0, "joints out of step (each shifted by up to 6 frames): alignment score %.2f frames", s1);
    }
    an_decomp_free(&dc);
    an_decomp_free(&dj);
    an_clip_free(&c);
    an_clip_free(&cj);
}

/* ------------------------------------------------------------------ experiments, labels */

static void test_experiments(void)
{
    /* three tight groups of 6 far apart: every query finds its 5 partners first */
    enum { N = 18, D = 2 };
    double X[N * D];
    int group[N], label[N];
    uint64_t s = 3;
    for (int i = 0; i < N; i++) {
        group[i] = label[i] = i / 6;
        X[i * D] = 100.0 * (i / 6) + urand(&s);
        X[i * D + 1] = urand(&s);
    }
    CHECK(fabs(an_bullseye(X, N, D, group, 12) - 1.0) < 1e-15, "Bullseye of separated groups is 100 %");
    CHECK(fabs(an_bullseye(X, N, D, group, 2) - 0.4) < 1e-15, "with a top of 2, 2 of the 5 partners: 40 %");
    int bad[N];
    memcpy(bad, group, sizeof bad);
    bad[0] = 7;
    CHECK(an_bullseye(X, N, D, bad, 12) < 0, "groups of unequal size are refused");
    int train[9], test[9], pred[9];
    for (int i = 0; i < 9; i++) {
        train[i] = 2 * i;
        test[i] = 2 * i + 1;
    }
    int right = an_knn(X, D, label, 3, train, 9, test, 9, 3, pred) == 0;
    for (int i = 0; i < 9; i++) right &= pred[i] == label[test[i]];
    CHECK(right, "kNN (k = 3) classifies separated groups without error");
    /* a 1-vs-1-vs-1 vote goes to the nearest */
    double Y[4 * 1] = {0.0, 1.0, 2.0, 3.0};
    int lab[4] = {0, 1, 2, 0}, tr[3] = {1, 2, 3}, te[1] = {0}, pr[1];
    an_knn(Y, 1, lab, 3, tr, 3, te, 1, 3, pr);
    CHECK(pr[0] == 1, "a tie between labels goes to the nearest neighbour's");
    an_rng r1 = {42}, r2 = {42};
    int v1[10], v2[10];
    for (int i = 0; i < 10; i++) v1[i] = v2[i] = i;
    an_shuffle(&r1, v1, 10);
    an_shuffle(&r2, v2, 10);
    CHECK(memcmp(v1, v2, sizeof v1) == 0, "the same seed draws the same order");

    CHECK(an_action_class("walk") == 0 && an_action_class("slow walk") == 0 &&
              an_action_class("run/jog") == 1 && an_action_class("dash (style normal)") == 1 &&
              an_action_class("playground - forward jumps, turn around") == 2 &&
              an_action_class("dance - expressive arms, pirouette") == 3 && an_action_class("boxing") == 4 &&
              an_action_class("punch/strike") == 4 && an_action_class("soccer - kick ball") == 5 &&
              an_action_class("bow (style normal)") == -1,
          "corpus labels map to the classes walk run jump dance box kick (or none)");
    char path[4096];
    snprintf(path, sizeof path, "%s/m.tsv", getenv("SISR_TMP") ? getenv("SISR_TMP") : "/tmp");
    FILE *f = fopen(path, "w");
    if (f) {
        fputs("archive\tpath\tlabel\nx\tcmu/02_01.bvh\twalk\nx\tb/kick.bvh\tsoccer - kick ball\n", f);
        fclose(f);
    }
    an_manifest m;
    char err[256];
    int ok = an_manifest_read(path, &m, err, sizeof err) == 0;
    CHECK(ok && m.n == 2, "a manifest is read");
    if (ok) {
        const char *l1 = an_manifest_label(&m, "/tmp/x/cmu/02_01.bvh"), *l2 = an_manifest_label(&m, "a.sisr:b/kick.bvh");
        CHECK(l1 && strcmp(l1, "walk") == 0 && l2 && strcmp(l2, "soccer - kick ball") == 0 &&
                  !an_manifest_label(&m, "/tmp/xcmu/02_01.bvh"),
              "labels are found by path suffix at a '/' or ':'");
        an_manifest_free(&m);
    }
    f = fopen(path, "w");
    if (f) {
        fputs("archive\tfile\tname\n", f);
        fclose(f);
    }
    CHECK(an_manifest_read(path, &m, err, sizeof err) != 0 && strstr(err, ":1: expected"),
          "a manifest without path and label columns is refused with file:line");
}

int main(void)
{
    const sisr_dict *bd = sisri_dict_builtin();
    if (!CHECK(bd != NULL, "built-in dictionary")) return check_done();
    test_segments(&bd->d);
    test_speed(&bd->d);
    test_pca();
    test_spca();
    test_alignment(&bd->d);
    test_experiments();
    return check_done();
}
