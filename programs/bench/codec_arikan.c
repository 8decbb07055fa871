/*
 * codec_arikan.c - the Arikan 2006 baseline ("Compression of motion capture databases", ACM
 * TOG 25(3)) as ../shared/BASELINES.md describes it, behind the bench.h codec interface.
 *
 *   1. Virtual markers.  Forward kinematics (bench_fk) gives every joint's world frame; three
 *      markers are rigidly attached to each joint (every node but End Sites): one at the joint
 *      and two at s u1, s u2, where u1, u2 are orthonormal and orthogonal to the bone (the sum
 *      of the child offsets, or the longest one) and s = max(bone length, floor * skeleton
 *      size), the size being the diagonal of the rest pose's bounding box.  The markers of the
 *      joints that move carry the root translation.
 *   2. Clips.  The marker trajectories are cut into clips of k frames, hop = k - 1 =
 *      round(hop120 * fps / 120) (at least 2): neighbouring clips share their boundary frame.
 *      hop120 follows the error target: 15 (k = 16 at 120 Hz, the paper's; k = 5 at 30 Hz) at
 *      target 0.2, times cbrt(target / 0.2), within [5, 31] (arikan_hop120), because the
 *      Bezier fit sets the error floor: on the CMU clips k = 16 cannot go below 0.28 cm of FK
 *      error, k = 6 reaches 0.08 cm, and at 1 cm and above longer clips are as good or better
 *      (SISR_ARIKAN_K=16 pins k at 120 Hz).  Each marker coordinate of a clip is fitted with a
 *      cubic Bezier curve whose end control points are the samples at the two boundary frames
 *      (so neighbours share them) and whose inner two are the least-squares fit of the samples
 *      between.  A clip is one vector of D = 4 control points x 3 coordinates x 3 markers x
 *      joints, relative to the joints' centroid at the clip's first frame (quantised with step
 *      = target, delta-coded per clip: the root itself stays at the origin in the Bandai
 *      skeletons) and turned about the vertical by the heading that best aligns the pose with
 *      the dataset's first pose (4096 steps a turn, coded per clip; BVH's Y up is assumed).
 *   3. prepare(): the clip vectors of the whole dataset (one model per skeleton topology) are
 *      clustered by k-means (k-means++ seeding from a fixed seed, at most 30 Lloyd passes) and
 *      each cluster gets a PCA (Gram or covariance matrix by cblas_dsyrk, LAPACKE_dsyevd; BLAS
 *      on one thread, so the model is deterministic) that keeps the fewest components whose
 *      discarded energy meets the error target: the setting's param is the RMS error of the
 *      control-point coordinates over a cluster, in file units.  The cluster count is chosen
 *      per dataset and setting: 1, 2, 4, ... clusters (>= 16 vectors each) while the coded
 *      model plus the coded coefficients of all clips get smaller (SISR_ARIKAN_CLUSTERS pins
 *      it).  On these small datasets (16 CMU clips = 940 vectors, 18 Bandai clips = 566 at
 *      k = 16) one cluster always wins: 2 clusters cut the clips' bytes by 6-20 % (and the
 *      error a little) but the model grows by 25-70 %; left out of the count, 8 clusters would
 *      double the per-clip ratio.  Sloan-style reassignment passes after k-means changed
 *      nothing here (each cluster's PCA nearly spans its own members).
 *      The shared model (means and bases) is quantised and range coded and *shared_bytes is its
 *      real coded size: means with step 0.1 q (q below), each basis vector with its own step
 *      beta * target / sigma_i (sigma_i its RMS coefficient, so that each component's basis
 *      error adds about the same to a reconstruction), the step stored as a float32 per basis
 *      vector, K as 2 bytes per cluster; integers predicted from the previous control point of
 *      the same coordinate.  The encoder projects on the dequantised bases the decoder has.
 *   4. encode(): per clip vector, the cluster whose quantised reconstruction is closest, then
 *      the coefficients in its basis (sequential projection onto the dequantised basis),
 *      quantised with step q = qcoef * target; cluster ids (a "same as before" bit, then a bit
 *      tree), references and coefficients go through the project's adaptive range coder
 *      (lib/common/rc.h, lib/common/intcode.h) with contexts from each component's expected magnitude
 *      sigma_i / q and the previous coefficient.  The range coder beat zstd -19 of zigzag
 *      varints of the same integers by 5-15 % (CMU: 414 vs 487 KB at target 0.05, 160 vs 181 KB
 *      at 0.2, 47 vs 49 KB at 1; Bandai alike), so it is used.  Extras that are not motion
 *      coding: position channels constant over the clip (the Bandai skeletons carry their bone
 *      offsets in position channels on every joint) are sent once, as skeleton data (step
 *      1e-4); and one bit per joint and clip says which of the two Euler decompositions the
 *      file uses there (CMU clips leave |middle angle| <= 90 now and then).
 *   5. decode(): control points from the clustered PCA (the two reconstructions of a shared
 *      end point averaged), markers from the Bezier curves at every frame, then for every joint
 *      in file order the orthogonal Procrustes fit of its rest-pose marker triangle to the
 *      decoded markers (Horn's unit-quaternion solution: the exact least-squares rotation,
 *      equal to Kabsch's SVD with the reflection guard; the unit test checks it against
 *      LAPACK's dgesvd) gives its world rotation and position; local rotation = (the parent's
 *      world rotation as the decoded channels give it)^T * world, so approximations do not
 *      accumulate along chains; Euler angles in the joint's CHANNELS order (any order of three
 *      distinct axes; wrapped to (-180, 180]); two rotation channels: the decomposition
 *      completed by the missing axis, its last angle dropped; one: the best angle about that
 *      axis; other layouts (repeated axes, more than three): left at 0.  Position channels:
 *      the joint position in the parent's frame (the root's: its world position).
 *   6. Contacts (the paper's DCT coding of foot strikes) are left out.
 *
 * Other parameters, swept on the CMU (120 Hz) and Bandai-Namco (30 Hz) dev clips for the
 * best ratio (shared model amortised) at matched FK and Euler errors: qcoef = 6 (3..10 within
 * 5 %: coarse coefficients with many components beat fewer, finer ones), beta = 0.3 (0.2..0.5
 * within 5 %), floor = 0.2 (0.05 costs 40 % at matched Euler error, 0.4 loses FK), yaw
 * alignment on (+1 %).  Environment overrides: SISR_ARIKAN_K (k at 120 Hz), _CLUSTERS,
 * _QCOEF, _BETA, _FLOOR, _YAW.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <pthread.h>
#include <lapacke.h>

#include "bench.h"
#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"

#define AR_PI 3.14159265358979323846

/* ------------------------------------------------------------------ parameters */

typedef struct {
    double hop120;   /* clip hop (k - 1) in frames at 120 fps, scaled with the frame rate;
                        0: from the error target (arikan_hop120) */
    int clusters;    /* k-means clusters per skeleton; 0: chosen by prepare() (below) */
    double qcoef;    /* coefficient step / error target */
    double qmean;    /* cluster-mean step / coefficient step */
    double beta;     /* basis step = beta * target / sigma_i */
    double floor;    /* marker offset floor, fraction of the skeleton size */
    int yaw;         /* 1: clip vectors turned to a canonical heading about Y */
    int kmeans_iter; /* Lloyd iterations (at most) */
} arikan_config;

/* The defaults (see the sweep notes at the top). */
static const arikan_config arikan_cfg = {0, 0, 6.0, 0.1, 0.3, 0.2, 1, 30};

/* Helpers exported for the unit test (tests/programs/bench/test_bench_arikan.c declares them). */
void arikan_procrustes(const double *model, const double *obs, int n, double *R, double *t);
void arikan_euler_from_matrix(const double *R, const int *axes, int naxes, double *deg);
void arikan_matrix_from_euler(const int *axes, int naxes, const double *deg, double *R);

static double env_num(const char *name, double dflt)
{
    const char *s = getenv(name);
    if (!s || !*s) return dflt;
    char *end;
    double v = strtod(s, &end);
    return end != s ? v : dflt;
}

static void arikan_config_get(arikan_config *c)
{
    *c = arikan_cfg;
    c->hop120 = env_num("SISR_ARIKAN_K", c->hop120 + 1) - 1;
    if (c->hop120 < 0) c->hop120 = 0;
    c->clusters = (int)env_num("SISR_ARIKAN_CLUSTERS", c->clusters);
    c->qcoef = env_num("SISR_ARIKAN_QCOEF", c->qcoef);
    c->beta = env_num("SISR_ARIKAN_BETA", c->beta);
    c->floor = env_num("SISR_ARIKAN_FLOOR", c->floor);
    c->yaw = (int)env_num("SISR_ARIKAN_YAW", c->yaw);
    if (c->clusters < 0) c->clusters = 0;
    if (!(c->qcoef > 0)) c->qcoef = 1;
    if (!(c->beta > 0)) c->beta = 0.1;
}

/* The clip hop k - 1 at 120 Hz for an error target: 15 (k = 16, the paper's) at target 0.2,
 * shorter for finer targets (the Bezier fit limits the error) and longer for coarser ones,
 * as the (hop, target) sweep's Pareto front has it; cfg.hop120 > 0 pins it. */
static double arikan_hop120(const arikan_config *c, double target)
{
    if (c->hop120 > 0) return c->hop120;
    double h = 15.0 * cbrt(target / 0.2);
    return h < 5 ? 5 : h > 31 ? 31 : h;
}

/* k - 1 for a clip of this frame time (at least 2 frames). */
static int hop_for(double hop120, double frame_time)
{
    double fps = frame_time > 0 ? 1.0 / frame_time : 120.0;
    long h = lround(hop120 * fps / 120.0);
    return h < 2 ? 2 : h > 4096 ? 4096 : (int)h;
}

/* ------------------------------------------------------------------ small linear algebra */

static void m3_mul(const double *a, const double *b, double *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* r = a^T b */
static void m3_tmul(const double *a, const double *b, double *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
}

static void axis_rot(int axis, double deg, double *m)
{
    double a = deg * (AR_PI / 180.0), c = cos(a), s = sin(a);
    memset(m, 0, 9 * sizeof *m);
    if (axis == 0) { m[0] = 1; m[4] = c; m[5] = -s; m[7] = s; m[8] = c; }
    else if (axis == 1) { m[4] = 1; m[0] = c; m[2] = s; m[6] = -s; m[8] = c; }
    else { m[8] = 1; m[0] = c; m[1] = -s; m[3] = s; m[4] = c; }
}

void arikan_matrix_from_euler(const int *axes, int naxes, const double *deg, double *R)
{
    static const double ID[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double r[9], t[9];
    memcpy(R, ID, sizeof ID);
    for (int k = 0; k < naxes; k++) {
        axis_rot(axes[k], deg[k], r);
        m3_mul(R, r, t);
        memcpy(R, t, sizeof t);
    }
}

/* Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix (cyclic Jacobi). */
static void sym4_top_eigvec(double A[4][4], double *v)
{
    double V[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    for (int sweep = 0; sweep < 30; sweep++) {
        double off = 0, diag = 0;
        for (int p = 0; p < 4; p++) {
            diag += A[p][p] * A[p][p];
            for (int q = p + 1; q < 4; q++) off += A[p][q] * A[p][q];
        }
        if (off <= 1e-30 * (diag + 1e-300)) break;
        for (int p = 0; p < 3; p++)
            for (int q = p + 1; q < 4; q++) {
                if (fabs(A[p][q]) < 1e-300) continue;
                double theta = (A[q][q] - A[p][p]) / (2 * A[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 4; k++) { /* A = A J */
                    double akp = A[k][p], akq = A[k][q];
                    A[k][p] = c * akp - s * akq;
                    A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 4; k++) { /* A = J^T A */
                    double apk = A[p][k], aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk;
                    A[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 4; k++) {
                    double vkp = V[k][p], vkq = V[k][q];
                    V[k][p] = c * vkp - s * vkq;
                    V[k][q] = s * vkp + c * vkq;
                }
            }
    }
    int best = 0;
    for (int p = 1; p < 4; p++)
        if (A[p][p] > A[best][best]) best = p;
    for (int k = 0; k < 4; k++) v[k] = V[k][best];
}

/* Orthogonal Procrustes: the rotation R (row-major) and translation t minimising
 * sum |R model_a + t - obs_a|^2 over n points (3 doubles each).  Horn's closed form: the
 * unit quaternion is the top eigenvector of a 4x4 matrix built from the cross-covariance;
 * always a proper rotation (no reflection), like Kabsch with the determinant guard. */
void arikan_procrustes(const double *model, const double *obs, int n, double *R, double *t)
{
    double mc[3] = {0, 0, 0}, oc[3] = {0, 0, 0};
    for (int a = 0; a < n; a++)
        for (int d = 0; d < 3; d++) {
            mc[d] += model[3 * a + d] / n;
            oc[d] += obs[3 * a + d] / n;
        }
    double S[3][3] = {{0}};
    for (int a = 0; a < n; a++)
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++)
                S[p][q] += (model[3 * a + p] - mc[p]) * (obs[3 * a + q] - oc[q]);
    double N[4][4] = {
        {S[0][0] + S[1][1] + S[2][2], S[1][2] - S[2][1], S[2][0] - S[0][2], S[0][1] - S[1][0]},
        {S[1][2] - S[2][1], S[0][0] - S[1][1] - S[2][2], S[0][1] + S[1][0], S[2][0] + S[0][2]},
        {S[2][0] - S[0][2], S[0][1] + S[1][0], -S[0][0] + S[1][1] - S[2][2], S[1][2] + S[2][1]},
        {S[0][1] - S[1][0], S[2][0] + S[0][2], S[1][2] + S[2][1], -S[0][0] - S[1][1] + S[2][2]}};
    double q[4];
    sym4_top_eigvec(N, q);
    double nq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(nq > 0)) { q[0] = 1; q[1] = q[2] = q[3] = 0; nq = 1; }
    double w = q[0] / nq, x = q[1] / nq, y = q[2] / nq, z = q[3] / nq;
    R[0] = 1 - 2 * (y * y + z * z); R[1] = 2 * (x * y - w * z); R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z); R[4] = 1 - 2 * (x * x + z * z); R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y); R[7] = 2 * (y * z + w * x); R[8] = 1 - 2 * (x * x + y * y);
    if (t)
        for (int d = 0; d < 3; d++)
            t[d] = oc[d] - (R[3 * d] * mc[0] + R[3 * d + 1] * mc[1] + R[3 * d + 2] * mc[2]);
}

/* Angles (degrees) with R = R_axes[0](a) R_axes[1](b) R_axes[2](c), 3 distinct axes, the
 * principal branch (|b| <= 90). */
static void euler3(const double *R, int i, int j, int k, double *out)
{
    double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
    double sb = s * R[3 * i + k];
    if (sb > 1) sb = 1;
    if (sb < -1) sb = -1;
    double cb = sqrt(R[3 * i + i] * R[3 * i + i] + R[3 * i + j] * R[3 * i + j]);
    double a, b, c;
    if (cb > 1e-12) {
        a = atan2(-s * R[3 * j + k], R[3 * k + k]);
        b = atan2(sb, cb);
        c = atan2(-s * R[3 * i + j], R[3 * i + i]);
    } else { /* gimbal lock: only a +- c is defined; c = 0 */
        a = atan2(s * R[3 * k + j], R[3 * j + j]);
        b = sb > 0 ? AR_PI / 2 : -AR_PI / 2;
        c = 0;
    }
    out[0] = a * (180 / AR_PI);
    out[1] = b * (180 / AR_PI);
    out[2] = c * (180 / AR_PI);
}

void arikan_euler_from_matrix(const double *R, const int *axes, int naxes, double *deg)
{
    if (naxes == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2]) {
        euler3(R, axes[0], axes[1], axes[2], deg);
    } else if (naxes == 2 && axes[0] != axes[1]) {
        double e[3];
        euler3(R, axes[0], axes[1], 3 - axes[0] - axes[1], e);
        deg[0] = e[0];
        deg[1] = e[1];
    } else if (naxes == 1) {
        int i = axes[0], j = (i + 1) % 3, k = (i + 2) % 3;
        deg[0] = atan2(R[3 * k + j] - R[3 * j + k], R[3 * j + j] + R[3 * k + k]) * (180 / AR_PI);
    } else {
        for (int a = 0; a < naxes; a++) deg[a] = 0;
    }
}

static double wrap180(double a)
{
    a = fmod(a, 360.0);
    if (a > 180) a -= 360;
    if (a <= -180) a += 360;
    return a;
}

/* The rotation channels of a node: their axes and columns; returns their count. */
static int rot_axes(const sisr_joint *nd, int *axes, int *cols)
{
    int na = 0;
    for (int k = 0; k < nd->nch; k++)
        if (SISR_IS_ROT(nd->ch[k])) {
            axes[na] = SISR_AXIS(nd->ch[k]);
            cols[na++] = nd->first_channel + k;
        }
    return na;
}

/* Three distinct axes (a Tait-Bryan decomposition with two branches). */
static int is_tb3(const int *axes, int na)
{
    return na == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
}

/* ------------------------------------------------------------------ skeleton and markers */

typedef struct {
    int J;          /* joints (non End Site nodes) */
    int *node;      /* joint -> node index */
    int *joint_of;  /* node -> joint index, -1 for End Sites */
    double *mk;     /* J x 3 markers x 3: local marker positions */
    uint32_t key;   /* topology: joint count and parents */
} skel;

static void skel_free(skel *s)
{
    free(s->node);
    free(s->joint_of);
    free(s->mk);
    memset(s, 0, sizeof *s);
}

static int skel_build(const sisr_skeleton *h, double floor_frac, skel *s)
{
    memset(s, 0, sizeof *s);
    int nn = h->nnodes;
    s->joint_of = malloc((size_t)(nn ? nn : 1) * sizeof *s->joint_of);
    s->node = malloc((size_t)(nn ? nn : 1) * sizeof *s->node);
    double *rest = malloc((size_t)(nn ? nn : 1) * 3 * sizeof *rest);
    if (!s->joint_of || !s->node || !rest) { free(rest); skel_free(s); return SISR_E_NOMEM; }
    uint32_t key = 2166136261u;
    for (int i = 0; i < nn; i++) {
        const sisr_joint *nd = &h->nodes[i];
        s->joint_of[i] = -1;
        if (!nd->is_end_site) {
            s->joint_of[i] = s->J;
            s->node[s->J++] = i;
            key = (key ^ (uint32_t)(nd->parent + 2)) * 16777619u;
        }
        for (int d = 0; d < 3; d++)
            rest[3 * i + d] = (nd->parent >= 0 ? rest[3 * nd->parent + d] : 0) + nd->offset[d];
    }
    s->key = (key ^ (uint32_t)s->J) * 16777619u;
    /* skeleton size: diagonal of the rest pose's bounding box */
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int i = 0; i < nn; i++)
        for (int d = 0; d < 3; d++) {
            if (i == 0 || rest[3 * i + d] < lo[d]) lo[d] = rest[3 * i + d];
            if (i == 0 || rest[3 * i + d] > hi[d]) hi[d] = rest[3 * i + d];
        }
    double size = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       (hi[2] - lo[2]) * (hi[2] - lo[2]));
    if (!(size > 0)) size = 1;
    free(rest);
    s->mk = calloc((size_t)(s->J ? s->J : 1) * 9, sizeof *s->mk);
    /* per node: the sum of its children's offsets, the longest one and its length */
    double *csum = calloc((size_t)(nn ? nn : 1) * 7, sizeof *csum);
    if (!s->mk || !csum) { free(csum); skel_free(s); return SISR_E_NOMEM; }
    for (int c = 0; c < nn; c++) {
        int p = h->nodes[c].parent;
        if (p < 0) continue;
        const double *o = h->nodes[c].offset;
        double l = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]), *cs = csum + 7 * p;
        for (int d = 0; d < 3; d++) cs[d] += o[d];
        if (l > cs[6]) {
            cs[6] = l;
            memcpy(cs + 3, o, 3 * sizeof *o);
        }
    }
    for (int j = 0; j < s->J; j++) {
        int i = s->node[j];
        const double *sum = csum + 7 * i, *longest = csum + 7 * i + 3;
        double L = csum[7 * i + 6];
        double ls = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
        double dir[3] = {0, 1, 0};
        if (ls > 0.2 * L && ls > 0) for (int d = 0; d < 3; d++) dir[d] = sum[d] / ls;
        else if (L > 0) for (int d = 0; d < 3; d++) dir[d] = longest[d] / L;
        /* u1: the world axis least aligned with the bone, made orthogonal to it */
        int ax = 0;
        for (int d = 1; d < 3; d++)
            if (fabs(dir[d]) < fabs(dir[ax])) ax = d;
        double u1[3] = {0, 0, 0}, u2[3];
        u1[ax] = 1;
        double dot = dir[ax];
        for (int d = 0; d < 3; d++) u1[d] -= dot * dir[d];
        double n1 = sqrt(u1[0] * u1[0] + u1[1] * u1[1] + u1[2] * u1[2]);
        for (int d = 0; d < 3; d++) u1[d] /= n1;
        u2[0] = dir[1] * u1[2] - dir[2] * u1[1];
        u2[1] = dir[2] * u1[0] - dir[0] * u1[2];
        u2[2] = dir[0] * u1[1] - dir[1] * u1[0];
        double sc = L > floor_frac * size ? L : floor_frac * size;
        if (!(sc > 0)) sc = 1;
        double *m = s->mk + 9 * j; /* marker 0 at the joint (zeros) */
        for (int d = 0; d < 3; d++) {
            m[3 + d] = sc * u1[d];
            m[6 + d] = sc * u2[d];
        }
    }
    free(csum);
    return SISR_OK;
}

/* World marker positions of every frame: n x (J * 9). */
static double *markers_of(const bench_clip *c, const skel *s)
{
    const sisr_skeleton *h = &c->h;
    size_t W = (size_t)s->J * 9;
    double *out = malloc((c->n ? c->n : 1) * W * sizeof *out);
    double *pos = malloc((size_t)(h->nnodes ? h->nnodes : 1) * 3 * sizeof *pos);
    double *rot = malloc((size_t)(h->nnodes ? h->nnodes : 1) * 9 * sizeof *rot);
    if (!out || !pos || !rot) { free(out); free(pos); free(rot); return NULL; }
    for (size_t f = 0; f < c->n; f++) {
        bench_fk(h, c->v + f * (size_t)c->C, pos, rot);
        double *o = out + f * W;
        for (int j = 0; j < s->J; j++) {
            const double *p = pos + 3 * s->node[j], *r = rot + 9 * s->node[j];
            for (int a = 0; a < 3; a++) {
                const double *m = s->mk + 9 * j + 3 * a;
                for (int d = 0; d < 3; d++)
                    o[9 * j + 3 * a + d] = p[d] + r[3 * d] * m[0] + r[3 * d + 1] * m[1] + r[3 * d + 2] * m[2];
            }
        }
    }
    free(pos);
    free(rot);
    return out;
}

/* ------------------------------------------------------------------ clips and Bezier fits */

/* Number of Bezier clips of n frames with hop h; clip j covers [j h, min((j+1) h, n-1)]. */
static size_t nclips_of(size_t n, int h)
{
    if (n == 0) return 0;
    if (n == 1) return 1;
    return (n - 1 + (size_t)h - 1) / (size_t)h;
}

static void bern(double t, double *b)
{
    double u = 1 - t;
    b[0] = u * u * u;
    b[1] = 3 * t * u * u;
    b[2] = 3 * t * t * u;
    b[3] = t * t * t;
}

/* Control points of one coordinate over samples x[0..L] (stride st): P0 = x[0], P3 = x[L],
 * P1, P2 by least squares (slightly regularised towards the straight line, which decides them
 * when L < 3). */
typedef struct {
    int L;
    double inv[4];   /* inverse of the 2x2 normal matrix */
    double *b;       /* (L+1) x 4 Bernstein weights */
} bez_fit;

static int bez_fit_init(bez_fit *bf, int L)
{
    bf->L = L;
    bf->b = malloc((size_t)(L + 1) * 4 * sizeof *bf->b);
    if (!bf->b) return SISR_E_NOMEM;
    double a11 = 0, a12 = 0, a22 = 0, lam = 1e-6;
    for (int i = 0; i <= L; i++) {
        bern(L ? (double)i / L : 0, bf->b + 4 * i);
        a11 += bf->b[4 * i + 1] * bf->b[4 * i + 1];
        a12 += bf->b[4 * i + 1] * bf->b[4 * i + 2];
        a22 += bf->b[4 * i + 2] * bf->b[4 * i + 2];
    }
    a11 += lam;
    a22 += lam;
    double det = a11 * a22 - a12 * a12;
    bf->inv[0] = a22 / det;
    bf->inv[1] = -a12 / det;
    bf->inv[2] = -a12 / det;
    bf->inv[3] = a11 / det;
    return SISR_OK;
}

static void bez_fit_do(const bez_fit *bf, const double *x, size_t st, double *P)
{
    int L = bf->L;
    double p0 = x[0], p3 = x[(size_t)L * st];
    if (L == 0) { P[0] = P[1] = P[2] = P[3] = p0; return; }
    double lam = 1e-6, r1 = lam * (2 * p0 + p3) / 3, r2 = lam * (p0 + 2 * p3) / 3;
    for (int i = 1; i < L; i++) {
        const double *b = bf->b + 4 * i;
        double res = x[(size_t)i * st] - b[0] * p0 - b[3] * p3;
        r1 += b[1] * res;
        r2 += b[2] * res;
    }
    P[0] = p0;
    P[1] = bf->inv[0] * r1 + bf->inv[1] * r2;
    P[2] = bf->inv[2] * r1 + bf->inv[3] * r2;
    P[3] = p3;
}

/* ------------------------------------------------------------------ the model */

typedef struct {
    uint32_t key;
    int J, D;
    int nclus;
    int *K;          /* components per cluster */
    double *mean;    /* nclus x D, dequantised */
    double **basis;  /* per cluster: K x D, dequantised */
    double **bnorm2; /* per cluster: |basis_i|^2 */
    double **sigma;  /* per cluster: RMS coefficient of each component (from its step) */
    double *refpose; /* J*3 markers x (x, z), centred: the heading reference (encoder only) */
} agroup;

typedef struct {
    arikan_config cfg;
    double target, q, qref, qmean;
    double hop120;   /* the clip hop at 120 Hz for this setting */
    int ngroups;
    agroup *g;
} amodel;

#define YAW_STEPS 4096
#define CONST_STEP 1e-4

static void group_free(agroup *g)
{
    if (g->basis)
        for (int c = 0; c < g->nclus; c++) {
            free(g->basis[c]);
            free(g->bnorm2[c]);
            free(g->sigma[c]);
        }
    free(g->basis);
    free(g->bnorm2);
    free(g->sigma);
    free(g->K);
    free(g->mean);
    free(g->refpose);
}

static void arikan_free(void *ctx)
{
    amodel *m = ctx;
    if (!m) return;
    for (int i = 0; i < m->ngroups; i++) group_free(&m->g[i]);
    free(m->g);
    free(m);
}

/* Heading (radians) of a pose (J*9 marker coordinates) relative to the reference: the
 * rotation about Y that best maps the reference's horizontal layout onto the pose's. */
static double heading_of(const double *pose, const double *ref, int M)
{
    double cx = 0, cz = 0;
    for (int a = 0; a < M; a++) { cx += pose[3 * a]; cz += pose[3 * a + 2]; }
    cx /= M;
    cz /= M;
    double sd = 0, sc = 0;
    for (int a = 0; a < M; a++) {
        double px = pose[3 * a] - cx, pz = pose[3 * a + 2] - cz;
        double qx = ref[2 * a], qz = ref[2 * a + 1];
        sc += qx * px + qz * pz;
        sd += qz * px - qx * pz;
    }
    return atan2(sd, sc);
}

/* Per-clip side data of the vectors: quantised reference position and heading. */
typedef struct {
    int64_t ref[3];
    int64_t yaw; /* 0..YAW_STEPS-1 */
} clipref;

/* The clip vectors of one motion: nc x D, with their references. */
static int clip_vectors(const amodel *m, const agroup *g, const bench_clip *c, const double *mk,
                        double **vec_out, clipref **ref_out, size_t *nc_out)
{
    int h = hop_for(m->hop120, c->h.frame_time);
    size_t nc = nclips_of(c->n, h), W = (size_t)g->J * 9;
    int M = g->J * 3, D = g->D;
    double *vec = malloc((nc ? nc : 1) * (size_t)D * sizeof *vec);
    clipref *cr = malloc((nc ? nc : 1) * sizeof *cr);
    bez_fit full = {0, {0}, NULL}, last = {0, {0}, NULL};
    int rc = vec && cr ? bez_fit_init(&full, h) : SISR_E_NOMEM;
    for (size_t j = 0; rc == SISR_OK && j < nc; j++) {
        size_t b0 = j * (size_t)h, b1 = b0 + (size_t)h;
        if (b1 > c->n - 1) b1 = c->n - 1;
        int L = (int)(b1 - b0);
        const bez_fit *bf = &full;
        if (L != h) {
            if (last.b == NULL || last.L != L) {
                free(last.b);
                last.b = NULL;
                if ((rc = bez_fit_init(&last, L))) break;
            }
            bf = &last;
        }
        const double *x0 = mk + b0 * W;
        /* reference: the centroid of the joints and the heading at the clip's first frame
         * (the centroid, not the root: in some skeletons the root stays at the origin and a
         * child carries the translation) */
        for (int d = 0; d < 3; d++) {
            double cen = 0;
            for (int jj = 0; jj < g->J; jj++) cen += x0[9 * jj + d];
            cr[j].ref[d] = llround(cen / g->J / m->qref);
        }
        double th = 0;
        cr[j].yaw = 0;
        if (m->cfg.yaw) {
            long long k = llround(heading_of(x0, g->refpose, M) * (YAW_STEPS / (2 * AR_PI)));
            cr[j].yaw = ((k % YAW_STEPS) + YAW_STEPS) % YAW_STEPS;
            th = cr[j].yaw * (2 * AR_PI / YAW_STEPS);
        }
        double ct = cos(th), st = sin(th), *v = vec + j * (size_t)D;
        for (int a = 0; a < M; a++) {
            double P[3][4];
            for (int d = 0; d < 3; d++) {
                bez_fit_do(bf, x0 + 3 * a + d, W, P[d]);
                for (int k = 0; k < 4; k++) P[d][k] -= cr[j].ref[d] * m->qref;
            }
            for (int k = 0; k < 4; k++) {
                double px = P[0][k], pz = P[2][k];
                v[(3 * a + 0) * 4 + k] = ct * px - st * pz;
                v[(3 * a + 1) * 4 + k] = P[1][k];
                v[(3 * a + 2) * 4 + k] = st * px + ct * pz;
            }
        }
    }
    free(full.b);
    free(last.b);
    if (rc) { free(vec); free(cr); return rc; }
    *vec_out = vec;
    *ref_out = cr;
    *nc_out = nc;
    return SISR_OK;
}

/* xorshift64* with a fixed seed: deterministic k-means++ seeding. */
static uint64_t rng_next(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return *s * 2685821657736338717ull;
}

static double sqdist(const double *a, const double *b, int D)
{
    double s = 0;
    for (int i = 0; i < D; i++) {
        double d = a[i] - b[i];
        s += d * d;
    }
    return s;
}

/* k-means of N vectors (N x D) into nk clusters: assignment asg, centroids cen (nk x D). */
static int kmeans(const double *X, size_t N, int D, int nk, int iters, int *asg, double *cen)
{
    double *dmin = malloc(N * sizeof *dmin);
    size_t *cnt = malloc((size_t)nk * sizeof *cnt);
    if (!dmin || !cnt) { free(dmin); free(cnt); return SISR_E_NOMEM; }
    uint64_t seed = 0x9E3779B97F4A7C15ull;
    /* k-means++ seeding */
    size_t first = (size_t)(rng_next(&seed) % N);
    memcpy(cen, X + first * D, (size_t)D * sizeof *cen);
    for (size_t i = 0; i < N; i++) dmin[i] = sqdist(X + i * D, cen, D);
    for (int k = 1; k < nk; k++) {
        double tot = 0;
        for (size_t i = 0; i < N; i++) tot += dmin[i];
        size_t pick = 0;
        if (tot > 0) {
            double r = (double)(rng_next(&seed) >> 11) / 9007199254740992.0 * tot, acc = 0;
            for (pick = 0; pick < N - 1; pick++) {
                acc += dmin[pick];
                if (acc > r) break;
            }
        }
        memcpy(cen + (size_t)k * D, X + pick * D, (size_t)D * sizeof *cen);
        for (size_t i = 0; i < N; i++) {
            double d = sqdist(X + i * D, cen + (size_t)k * D, D);
            if (d < dmin[i]) dmin[i] = d;
        }
    }
    for (size_t i = 0; i < N; i++) asg[i] = -1;
    for (int it = 0; it < iters; it++) {
        int changed = 0;
        for (size_t i = 0; i < N; i++) {
            int best = 0;
            double bd = INFINITY;
            for (int k = 0; k < nk; k++) {
                double d = sqdist(X + i * D, cen + (size_t)k * D, D);
                if (d < bd) { bd = d; best = k; }
            }
            dmin[i] = bd;
            if (asg[i] != best) { asg[i] = best; changed = 1; }
        }
        if (!changed) break;
        memset(cen, 0, (size_t)nk * D * sizeof *cen);
        memset(cnt, 0, (size_t)nk * sizeof *cnt);
        for (size_t i = 0; i < N; i++) {
            cnt[asg[i]]++;
            double *cc = cen + (size_t)asg[i] * D;
            for (int d = 0; d < D; d++) cc[d] += X[i * D + d];
        }
        for (int k = 0; k < nk; k++) {
            if (cnt[k] == 0) { /* empty: the point farthest from its centroid */
                size_t far = 0;
                for (size_t i = 1; i < N; i++)
                    if (dmin[i] > dmin[far]) far = i;
                memcpy(cen + (size_t)k * D, X + far * D, (size_t)D * sizeof *cen);
                dmin[far] = 0;
                asg[far] = -1;
                continue;
            }
            for (int d = 0; d < D; d++) cen[(size_t)k * D + d] /= (double)cnt[k];
        }
    }
    /* final assignment to the final centroids */
    for (size_t i = 0; i < N; i++) {
        int best = 0;
        double bd = INFINITY;
        for (int k = 0; k < nk; k++) {
            double d = sqdist(X + i * D, cen + (size_t)k * D, D);
            if (d < bd) { bd = d; best = k; }
        }
        asg[i] = best;
    }
    free(dmin);
    free(cnt);
    return SISR_OK;
}

/* PCA of the n rows of X (n x D, centred in place on mean): the fewest components whose
 * discarded energy is at most n D target^2.  Returns K; basis (K x D, unit rows) and
 * lam (K eigenvalues, energy over the n rows) malloc'ed. */
static int pca(double *X, size_t n, int D, double target, double **basis, double **lam, int *Kout)
{
    *basis = NULL;
    *lam = NULL;
    *Kout = 0;
    if (n < 2) return SISR_OK;
    int gram = n <= (size_t)D;
    size_t m = gram ? n : (size_t)D;
    double *G = malloc(m * m * sizeof *G), *w = malloc(m * sizeof *w);
    if (!G || !w) { free(G); free(w); return SISR_E_NOMEM; }
    if (gram)
        cblas_dsyrk(CblasRowMajor, CblasUpper, CblasNoTrans, (int)n, D, 1.0, X, D, 0.0, G, (int)m);
    else
        cblas_dsyrk(CblasRowMajor, CblasUpper, CblasTrans, D, (int)n, 1.0, X, D, 0.0, G, (int)m);
    if (LAPACKE_dsyevd(LAPACK_ROW_MAJOR, 'V', 'U', (lapack_int)m, G, (lapack_int)m, w) != 0) {
        free(G);
        free(w);
        return SISR_E_GENERIC;
    }
    double total = 0;
    for (size_t i = 0; i < m; i++) total += w[i] > 0 ? w[i] : 0;
    double budget = (double)n * D * target * target, rest = total;
    int K = 0;
    double wmax = w[m - 1] > 0 ? w[m - 1] : 0;
    while ((size_t)K < m && rest > budget) {
        double l = w[m - 1 - K];
        if (!(l > 1e-12 * wmax)) break;
        rest -= l;
        K++;
    }
    double *B = malloc((size_t)(K ? K : 1) * D * sizeof *B), *L = malloc((size_t)(K ? K : 1) * sizeof *L);
    if (!B || !L) { free(G); free(w); free(B); free(L); return SISR_E_NOMEM; }
    for (int k = 0; k < K; k++) {
        size_t col = m - 1 - (size_t)k;
        double *b = B + (size_t)k * D;
        L[k] = w[col];
        if (gram) {
            cblas_dgemv(CblasRowMajor, CblasTrans, (int)n, D, 1.0 / sqrt(w[col]), X, D, G + col,
                        (int)m, 0.0, b, 1);
        } else {
            for (int d = 0; d < D; d++) b[d] = G[(size_t)d * m + col];
        }
        double nb = 0;
        int big = 0;
        for (int d = 0; d < D; d++) {
            nb += b[d] * b[d];
            if (fabs(b[d]) > fabs(b[big])) big = d;
        }
        double sc = (b[big] < 0 ? -1.0 : 1.0) / sqrt(nb);
        for (int d = 0; d < D; d++) b[d] *= sc;
    }
    free(G);
    free(w);
    *basis = B;
    *lam = L;
    *Kout = K;
    return SISR_OK;
}

static int ctx_of_sigma(double sigma, double q)
{
    double r = sigma / q;
    int b = r > 0 ? (int)floor(log2(r)) + 3 : 0;
    return b < 0 ? 0 : b > 15 ? 15 : b;
}
#define NCTX 16

/* Codes the model of one group (quantising means and bases in place); adds to e. */
static void group_code(const amodel *m, agroup *g, sisr_x_enc *e, double **lam_per_cluster,
                       const size_t *count)
{
    sisr_x_intmodel im[4];
    sisr_x_intmodels_init(im, 4);
    int D = g->D;
    for (int c = 0; c < g->nclus; c++) {
        double *mu = g->mean + (size_t)c * D;
        for (int i = 0; i < D; i += 4) {
            int64_t prev = 0;
            for (int k = 0; k < 4; k++) {
                int64_t v = llround(mu[i + k] / m->qmean);
                sisr_x_enc_int(e, &im[k ? 1 : 0], v - prev);
                prev = v;
                mu[i + k] = (double)v * m->qmean;
            }
        }
        for (int k = 0; k < g->K[c]; k++) {
            double sig = sqrt(lam_per_cluster[c][k] / (double)count[c]);
            /* the step, stored as a float32 */
            float stepf = (float)(m->cfg.beta * m->target / (sig > 1e-12 ? sig : 1e-12));
            double step = stepf;
            g->sigma[c][k] = m->cfg.beta * m->target / step;
            double *b = g->basis[c] + (size_t)k * D, n2 = 0;
            for (int i = 0; i < D; i += 4) {
                int64_t prev = 0;
                for (int j = 0; j < 4; j++) {
                    int64_t v = llround(b[i + j] / step);
                    sisr_x_enc_int(e, &im[j ? 3 : 2], v - prev);
                    prev = v;
                    b[i + j] = (double)v * step;
                    n2 += b[i + j] * b[i + j];
                }
            }
            g->bnorm2[c][k] = n2 > 0 ? n2 : 1;
        }
    }
}

static agroup *group_find(const amodel *m, uint32_t key, int J)
{
    for (int i = 0; i < m->ngroups; i++)
        if (m->g[i].key == key && m->g[i].J == J) return &m->g[i];
    return NULL;
}

/* ------------------------------------------------------------------ clip coding */

typedef struct {
    sisr_x_intmodel coef[NCTX];
    sisr_x_prob coef_zero[NCTX][SISR_X_BUCKETS];
    sisr_x_intmodel ref[3], yaw, cval;
    sisr_x_prob same, tree[1 << 8], cflag;
} clip_models;

static void clip_models_init(clip_models *cm)
{
    sisr_x_intmodels_init(cm->coef, NCTX);
    sisr_x_probs_init(&cm->coef_zero[0][0], NCTX * SISR_X_BUCKETS);
    sisr_x_intmodels_init(cm->ref, 3);
    sisr_x_intmodels_init(&cm->yaw, 1);
    sisr_x_intmodels_init(&cm->cval, 1);
    sisr_x_probs_init(&cm->same, 1);
    sisr_x_probs_init(cm->tree, 1 << 8);
    sisr_x_probs_init(&cm->cflag, 1);
}

static int tree_bits(int n)
{
    int b = 0;
    while ((1 << b) < n) b++;
    return b;
}

static int64_t yaw_delta(int64_t a, int64_t b)
{
    int64_t d = ((a - b) % YAW_STEPS + YAW_STEPS) % YAW_STEPS;
    return d >= YAW_STEPS / 2 ? d - YAW_STEPS : d;
}

/* World control points of a clip from its coefficients (qv, K of them) and reference. */
static void clip_reconstruct(const amodel *m, const agroup *g, int clus, const int64_t *qv,
                             const clipref *cr, double *x)
{
    int D = g->D, M = g->J * 3;
    memcpy(x, g->mean + (size_t)clus * D, (size_t)D * sizeof *x);
    for (int i = 0; i < g->K[clus]; i++)
        if (qv[i]) cblas_daxpy(D, (double)qv[i] * m->q, g->basis[clus] + (size_t)i * D, 1, x, 1);
    double th = cr->yaw * (2 * AR_PI / YAW_STEPS), ct = cos(th), st = sin(th);
    for (int a = 0; a < M; a++)
        for (int k = 0; k < 4; k++) {
            double px = x[(3 * a) * 4 + k], pz = x[(3 * a + 2) * 4 + k];
            x[(3 * a) * 4 + k] = ct * px + st * pz + (double)cr->ref[0] * m->qref;
            x[(3 * a + 1) * 4 + k] += (double)cr->ref[1] * m->qref;
            x[(3 * a + 2) * 4 + k] = -st * px + ct * pz + (double)cr->ref[2] * m->qref;
        }
}

/* Quantised coefficients qv of v in cluster k (sequential projection onto the quantised,
 * slightly non-orthogonal basis: each coefficient sees what the previous ones left); returns
 * the squared error of the reconstruction.  r: D doubles of scratch. */
static double project(const amodel *m, const agroup *g, int k, const double *v, double *r,
                      int64_t *qv)
{
    int D = g->D;
    const double *mu = g->mean + (size_t)k * D;
    for (int d = 0; d < D; d++) r[d] = v[d] - mu[d];
    for (int i = 0; i < g->K[k]; i++) {
        const double *b = g->basis[k] + (size_t)i * D;
        double p = cblas_ddot(D, r, 1, b, 1) / g->bnorm2[k][i];
        qv[i] = llround(p / m->q);
        if (qv[i]) cblas_daxpy(D, -(double)qv[i] * m->q, b, 1, r, 1);
    }
    return cblas_ddot(D, r, 1, r, 1);
}

/* Codes one clip vector: the cluster whose quantised reconstruction is closest (Sloan's
 * clustered-PCA rule), then its quantised coefficients.  r: D doubles, qv: 2 x max K. */
static void code_vector(const amodel *m, const agroup *g, const double *v, clip_models *cm,
                        sisr_x_enc *e, int *prev_clus, double *r, int64_t *qv, int maxK)
{
    int tb = tree_bits(g->nclus), best = 0;
    int64_t *cur = qv, *keep = qv + maxK;
    double berr = INFINITY;
    for (int k = 0; k < g->nclus; k++) {
        double err = g->nclus > 1 ? project(m, g, k, v, r, cur) : (project(m, g, k, v, r, cur), 0.0);
        if (err < berr) {
            berr = err;
            best = k;
            int64_t *t = keep;
            keep = cur;
            cur = t;
        }
    }
    if (tb) {
        sisr_x_enc_bit(e, &cm->same, (unsigned)(best == *prev_clus));
        if (best != *prev_clus) sisr_x_enc_tree(e, cm->tree, tb, (unsigned)best);
    }
    *prev_clus = best;
    int64_t pq = 0;
    for (int i = 0; i < g->K[best]; i++) {
        int cx = ctx_of_sigma(g->sigma[best][i], m->q);
        sisr_x_enc_int2(e, &cm->coef_zero[cx][sisr_x_bucket(pq)], &cm->coef[cx], keep[i]);
        pq = keep[i];
    }
}

static int max_k(const agroup *g)
{
    int K = 1;
    for (int k = 0; k < g->nclus; k++)
        if (g->K[k] > K) K = g->K[k];
    return K;
}

/* Reads what code_vector wrote: returns the cluster (or -1), the coefficients in qv. */
static int decode_vector(const agroup *g, const amodel *m, sisr_x_dec *d, clip_models *cm,
                         int *prev_clus, int64_t *qv)
{
    int tb = tree_bits(g->nclus), clus = 0;
    if (tb) {
        if (sisr_x_dec_bit(d, &cm->same) && *prev_clus >= 0) clus = *prev_clus;
        else clus = (int)sisr_x_dec_tree(d, cm->tree, tb);
    }
    if (clus >= g->nclus) return -1;
    *prev_clus = clus;
    int64_t pq = 0;
    for (int i = 0; i < g->K[clus]; i++) {
        int cx = ctx_of_sigma(g->sigma[clus][i], m->q);
        qv[i] = pq = sisr_x_dec_int2(d, &cm->coef_zero[cx][sisr_x_bucket(pq)], &cm->coef[cx]);
    }
    return clus;
}

static void group_clusters_free(agroup *g)
{
    if (g->basis)
        for (int c = 0; c < g->nclus; c++) {
            free(g->basis[c]);
            free(g->bnorm2[c]);
            free(g->sigma[c]);
        }
    free(g->basis);
    free(g->bnorm2);
    free(g->sigma);
    free(g->K);
    free(g->mean);
    g->basis = g->bnorm2 = g->sigma = NULL;
    g->K = NULL;
    g->mean = NULL;
    g->nclus = 0;
}

/* Clustered PCA of the N vectors X (N x D) with nk clusters: k-means, then a PCA per cluster
 * to the error target; the model is quantised and coded, its size in *model_bytes. */
static int group_fit(const amodel *m, agroup *g, const double *X, size_t N, int nk,
                     size_t *model_bytes)
{
    int D = g->D, rc = SISR_OK;
    g->nclus = nk;
    g->K = calloc((size_t)nk, sizeof *g->K);
    g->mean = calloc((size_t)nk * D, sizeof *g->mean);
    g->basis = calloc((size_t)nk, sizeof *g->basis);
    g->bnorm2 = calloc((size_t)nk, sizeof *g->bnorm2);
    g->sigma = calloc((size_t)nk, sizeof *g->sigma);
    int *asg = calloc(N ? N : 1, sizeof *asg);
    double **lam = calloc((size_t)nk, sizeof *lam);
    size_t *count = calloc((size_t)nk, sizeof *count);
    double *Xc = malloc((N ? N : 1) * (size_t)D * sizeof *Xc);
    if (!g->K || !g->mean || !g->basis || !g->bnorm2 || !g->sigma || !asg || !lam || !count || !Xc)
        rc = SISR_E_NOMEM;
    if (rc == SISR_OK && N > 0 && nk > 1) rc = kmeans(X, N, D, nk, m->cfg.kmeans_iter, asg, g->mean);
    for (int c = 0; rc == SISR_OK && c < nk; c++) {
        size_t nc = 0;
        double *mu = g->mean + (size_t)c * D;
        memset(mu, 0, (size_t)D * sizeof *mu);
        for (size_t i = 0; i < N; i++)
            if (asg[i] == c) {
                memcpy(Xc + nc * D, X + i * D, (size_t)D * sizeof *Xc);
                for (int d = 0; d < D; d++) mu[d] += X[i * D + d];
                nc++;
            }
        count[c] = nc;
        if (nc) for (int d = 0; d < D; d++) mu[d] /= (double)nc;
        for (size_t i = 0; i < nc; i++)
            for (int d = 0; d < D; d++) Xc[i * D + d] -= mu[d];
        if ((rc = pca(Xc, nc, D, m->target, &g->basis[c], &lam[c], &g->K[c]))) break;
        g->bnorm2[c] = malloc((size_t)(g->K[c] ? g->K[c] : 1) * sizeof **g->bnorm2);
        g->sigma[c] = malloc((size_t)(g->K[c] ? g->K[c] : 1) * sizeof **g->sigma);
        if (!g->bnorm2[c] || !g->sigma[c]) rc = SISR_E_NOMEM;
    }
    if (rc == SISR_OK) {
        sisr_x_enc e;
        sisr_x_enc_init(&e);
        group_code(m, g, &e, lam, count);
        sisr_x_enc_finish(&e);
        if (e.oom) rc = SISR_E_NOMEM;
        /* + per cluster its K (2 bytes), per component its basis step (float32) */
        *model_bytes = e.len + 2 * (size_t)nk;
        for (int c = 0; c < nk; c++) *model_bytes += 4 * (size_t)g->K[c];
        sisr_x_enc_free(&e);
    }
    if (lam) for (int c = 0; c < nk; c++) free(lam[c]);
    free(lam);
    free(count);
    free(asg);
    free(Xc);
    if (rc) group_clusters_free(g);
    return rc;
}

/* Bytes of the coefficient streams of all N vectors under a model (for choosing it). */
static int coef_bytes(const amodel *m, const agroup *g, const double *X, size_t N, size_t *bytes)
{
    clip_models *cm = malloc(sizeof *cm);
    double *r = malloc((size_t)g->D * sizeof *r);
    int maxK = max_k(g);
    int64_t *qv = malloc(2 * (size_t)maxK * sizeof *qv);
    if (!cm || !r || !qv) { free(cm); free(r); free(qv); return SISR_E_NOMEM; }
    clip_models_init(cm);
    sisr_x_enc e;
    sisr_x_enc_init(&e);
    int prev = -1;
    for (size_t i = 0; i < N; i++) code_vector(m, g, X + i * (size_t)g->D, cm, &e, &prev, r, qv, maxK);
    sisr_x_enc_finish(&e);
    *bytes = e.len;
    int rc = e.oom ? SISR_E_NOMEM : SISR_OK;
    sisr_x_enc_free(&e);
    free(cm);
    free(r);
    free(qv);
    return rc;
}

/* The cluster count: cfg.clusters if set, else the one of 1, 2, 4, ... (at least
 * AUTO_MIN_PER_CLUSTER clip vectors per cluster on average, at most AUTO_MAX_CLUSTERS) that
 * minimises model bytes + coefficient bytes over the dataset, doubling while that improves. */
#define AUTO_MIN_PER_CLUSTER 16
#define AUTO_MAX_CLUSTERS 256
static int group_choose(const amodel *m, agroup *g, const double *X, size_t N, size_t *model_bytes)
{
    if (m->cfg.clusters > 0) {
        int nk = N == 0 ? 1 : (size_t)m->cfg.clusters < N ? m->cfg.clusters : (int)N;
        if (nk > AUTO_MAX_CLUSTERS) nk = AUTO_MAX_CLUSTERS;
        return group_fit(m, g, X, N, nk, model_bytes);
    }
    agroup best = *g;
    size_t best_total = SIZE_MAX, best_mb = 0;
    int have = 0, rc = SISR_OK;
    for (int nk = 1; nk <= AUTO_MAX_CLUSTERS; nk *= 2) {
        if (nk > 1 && (size_t)nk * AUTO_MIN_PER_CLUSTER > N) break;
        agroup cand = *g;
        size_t mb = 0, cb = 0;
        if ((rc = group_fit(m, &cand, X, N, nk, &mb))) break;
        if ((rc = coef_bytes(m, &cand, X, N, &cb))) { group_clusters_free(&cand); break; }
        if (mb + cb < best_total) {
            if (have) group_clusters_free(&best);
            best = cand;
            best_total = mb + cb;
            best_mb = mb;
            have = 1;
        } else {
            group_clusters_free(&cand);
            break;
        }
    }
    if (rc) {
        if (have) group_clusters_free(&best);
        return rc;
    }
    *g = best;
    *model_bytes = best_mb;
    return SISR_OK;
}

/* One BLAS thread: a threaded BLAS may split a factorisation differently with another
 * number of cores and so round differently; the benchmark's figures must not depend on it. */
static pthread_once_t blas_once = PTHREAD_ONCE_INIT;
static void blas_single_thread(void) { openblas_set_num_threads(1); }

static int arikan_prepare(const bench_clip *const *clips, int nclips, const bench_setting *s,
                          void **ctx, size_t *shared_bytes)
{
    pthread_once(&blas_once, blas_single_thread);
    amodel *m = calloc(1, sizeof *m);
    if (!m) return SISR_E_NOMEM;
    arikan_config_get(&m->cfg);
    m->target = s->param > 0 ? s->param : 0.1;
    m->hop120 = arikan_hop120(&m->cfg, m->target);
    m->q = m->cfg.qcoef * m->target;
    m->qmean = m->cfg.qmean * m->q;
    m->qref = m->target;
    int rc = SISR_OK;
    size_t model_bytes = 0;
    int *done = calloc((size_t)(nclips ? nclips : 1), sizeof *done);
    m->g = calloc((size_t)(nclips ? nclips : 1), sizeof *m->g);
    if (!done || !m->g) rc = SISR_E_NOMEM;
    for (int c0 = 0; rc == SISR_OK && c0 < nclips; c0++) {
        if (done[c0]) continue;
        skel s0;
        if ((rc = skel_build(&clips[c0]->h, m->cfg.floor, &s0))) break;
        agroup *g = &m->g[m->ngroups++];
        g->key = s0.key;
        g->J = s0.J;
        g->D = s0.J * 36;
        int D = g->D, M = s0.J * 3;
        skel_free(&s0);
        /* the heading reference: the first frame of the group's first clip */
        g->refpose = calloc((size_t)M * 2, sizeof *g->refpose);
        if (!g->refpose) { rc = SISR_E_NOMEM; break; }
        /* all vectors of the group */
        double *X = NULL;
        size_t N = 0, cap = 0;
        for (int ci = c0; rc == SISR_OK && ci < nclips; ci++) {
            if (done[ci]) continue;
            skel sk;
            if ((rc = skel_build(&clips[ci]->h, m->cfg.floor, &sk))) break;
            int same = sk.key == g->key && sk.J == g->J;
            double *mk = same ? markers_of(clips[ci], &sk) : NULL;
            skel_free(&sk);
            if (!same) continue;
            if (!mk) { rc = SISR_E_NOMEM; break; }
            done[ci] = 1;
            if (ci == c0 && clips[ci]->n > 0) {
                double cx = 0, cz = 0;
                for (int a = 0; a < M; a++) { cx += mk[3 * a] / M; cz += mk[3 * a + 2] / M; }
                for (int a = 0; a < M; a++) {
                    g->refpose[2 * a] = mk[3 * a] - cx;
                    g->refpose[2 * a + 1] = mk[3 * a + 2] - cz;
                }
            }
            double *v;
            clipref *cr;
            size_t nc;
            rc = clip_vectors(m, g, clips[ci], mk, &v, &cr, &nc);
            free(mk);
            if (rc) break;
            if (N + nc > cap) {
                size_t ncap = (N + nc) * 2;
                double *nx = realloc(X, ncap * (size_t)D * sizeof *X);
                if (!nx) { free(v); free(cr); rc = SISR_E_NOMEM; break; }
                X = nx;
                cap = ncap;
            }
            if (nc) memcpy(X + N * D, v, nc * (size_t)D * sizeof *X);
            N += nc;
            free(v);
            free(cr);
        }
        if (rc) { free(X); break; }
        size_t mb = 0;
        if (rc == SISR_OK) rc = group_choose(m, g, X, N, &mb);
        model_bytes += mb + 8; /* + key, J, cluster count */
        free(X);
    }
    *shared_bytes = model_bytes + 16; /* + the setting: target, steps, hop, flags */
    free(done);
    if (rc) { arikan_free(m); return rc; }
    *ctx = m;
    return SISR_OK;
}

static int arikan_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                         size_t *out_len)
{
    (void)s;
    amodel *m = ctx;
    *out = NULL;
    *out_len = 0;
    if (!m) return SISR_E_PARAM;
    skel sk;
    int rc = skel_build(&c->h, m->cfg.floor, &sk);
    if (rc) return rc;
    agroup *g = group_find(m, sk.key, sk.J);
    if (!g || g->nclus > 256) { skel_free(&sk); return SISR_E_PARAM; }
    double *mk = markers_of(c, &sk);
    if (!mk) { skel_free(&sk); return SISR_E_NOMEM; }
    double *vec = NULL;
    clipref *cr = NULL;
    size_t nc = 0;
    rc = clip_vectors(m, g, c, mk, &vec, &cr, &nc);
    free(mk);
    if (rc) { skel_free(&sk); return rc; }
    int hop = hop_for(m->hop120, c->h.frame_time), D = g->D;
    clip_models *cm = malloc(sizeof *cm);
    double *r = malloc((size_t)D * sizeof *r);
    sisr_x_prob *bprob = malloc((size_t)(g->J ? g->J : 1) * sizeof *bprob);
    int maxK = max_k(g);
    int64_t *qv = malloc(2 * (size_t)maxK * sizeof *qv);
    if (!cm || !r || !bprob || !qv) {
        free(cm); free(r); free(bprob); free(qv); free(vec); free(cr); skel_free(&sk);
        return SISR_E_NOMEM;
    }
    clip_models_init(cm);
    sisr_x_probs_init(bprob, (size_t)g->J);
    sisr_x_enc e;
    sisr_x_enc_init(&e);
    /* position channels constant over the clip: sent as skeleton data */
    const sisr_skeleton *h = &c->h;
    for (int i = 0; c->n && i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        for (int k = 0; k < nd->nch; k++) {
            if (SISR_IS_ROT(nd->ch[k])) continue;
            int col = nd->first_channel + k, cons = 1;
            double v0 = c->v[col];
            for (size_t f = 1; f < c->n && cons; f++) cons = c->v[f * (size_t)c->C + col] == v0;
            sisr_x_enc_bit(&e, &cm->cflag, (unsigned)cons);
            if (cons) sisr_x_enc_int(&e, &cm->cval, llround((v0 - nd->offset[SISR_AXIS(nd->ch[k])]) / CONST_STEP));
        }
    }
    int prev_clus = -1;
    clipref prev = {{0, 0, 0}, 0};
    for (size_t j = 0; j < nc; j++) {
        for (int d = 0; d < 3; d++) sisr_x_enc_int(&e, &cm->ref[d], cr[j].ref[d] - prev.ref[d]);
        if (m->cfg.yaw) sisr_x_enc_int(&e, &cm->yaw, yaw_delta(cr[j].yaw, prev.yaw));
        prev = cr[j];
        code_vector(m, g, vec + j * (size_t)D, cm, &e, &prev_clus, r, qv, maxK);
        /* Euler branch per joint: the file's (majority over the clip's frames) */
        size_t f0 = j ? j * (size_t)hop + 1 : 0, f1 = (j + 1) * (size_t)hop;
        if (f1 > c->n - 1) f1 = c->n - 1;
        for (int jj = 0; jj < g->J; jj++) {
            const sisr_joint *nd = &h->nodes[sk.node[jj]];
            int axes[6], cols[6], na = rot_axes(nd, axes, cols);
            if (!is_tb3(axes, na)) continue;
            size_t alt = 0;
            for (size_t f = f0; f <= f1; f++) alt += fabs(wrap180(c->v[f * (size_t)c->C + cols[1]])) > 90;
            sisr_x_enc_bit(&e, &bprob[jj], 2 * alt > f1 - f0 + 1);
        }
    }
    sisr_x_enc_finish(&e);
    skel_free(&sk);
    free(qv);
    free(bprob);
    free(cm);
    free(r);
    free(vec);
    free(cr);
    if (e.oom) { sisr_x_enc_free(&e); return SISR_E_NOMEM; }
    *out = e.buf;
    *out_len = e.len;
    return SISR_OK;
}

/* ------------------------------------------------------------------ decoding */

/* Channel values of n frames from decoded markers (n x J*9): Procrustes per joint, local
 * rotations relative to the parent as the decoded channels give it, Euler angles, positions. */
static int channels_from_markers(const sisr_skeleton *h, const skel *sk, const double *mk,
                                 const unsigned char *isconst, const double *cval,
                                 const unsigned char *branch, int hop, double *v, size_t n)
{
    size_t C = (size_t)h->nchannels, W = (size_t)sk->J * 9;
    double *wr = malloc((size_t)h->nnodes * 9 * sizeof *wr), *wp = malloc((size_t)h->nnodes * 3 * sizeof *wp);
    if (!wr || !wp) { free(wr); free(wp); return SISR_E_NOMEM; }
    static const double ID[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (size_t f = 0; f < n; f++) {
        const double *o = mk + f * W;
        double *row = v + f * C;
        for (int i = 0; i < h->nnodes; i++) {
            const sisr_joint *nd = &h->nodes[i];
            int jj = sk->joint_of[i];
            if (jj < 0) continue;
            double Rw[9], t[3], loc[9], Rl[9];
            arikan_procrustes(sk->mk + 9 * jj, o + 9 * jj, 3, Rw, t);
            const double *Wp = nd->parent >= 0 ? wr + 9 * nd->parent : ID;
            double pp[3] = {0, 0, 0};
            if (nd->parent >= 0) memcpy(pp, wp + 3 * nd->parent, sizeof pp);
            m3_tmul(Wp, Rw, loc);
            /* rotation channels */
            int axes[6], cols[6], na = rot_axes(nd, axes, cols);
            double ang[6] = {0, 0, 0, 0, 0, 0};
            if (na) {
                arikan_euler_from_matrix(loc, axes, na, ang);
                /* the other branch of the decomposition where the encoder says the file uses it */
                size_t clip = f ? (f - 1) / (size_t)hop : 0;
                if (is_tb3(axes, na) && branch && branch[clip * (size_t)sk->J + (size_t)jj]) {
                    ang[0] += 180;
                    ang[1] = 180 - ang[1];
                    ang[2] += 180;
                }
                for (int k = 0; k < na; k++) row[cols[k]] = ang[k] = wrap180(ang[k]);
            }
            arikan_matrix_from_euler(axes, na, ang, Rl);
            /* position channels: the joint position in the parent's frame */
            double d3[3] = {t[0] - pp[0], t[1] - pp[1], t[2] - pp[2]}, lp[3], off[3];
            for (int a = 0; a < 3; a++) lp[a] = Wp[a] * d3[0] + Wp[3 + a] * d3[1] + Wp[6 + a] * d3[2];
            memcpy(off, nd->offset, sizeof off);
            for (int k = 0; k < nd->nch; k++) {
                if (SISR_IS_ROT(nd->ch[k])) continue;
                int col = nd->first_channel + k, ax = SISR_AXIS(nd->ch[k]);
                row[col] = isconst[col] ? cval[col] : lp[ax];
                off[ax] = row[col];
            }
            for (int a = 0; a < 3; a++)
                wp[3 * i + a] = pp[a] + Wp[3 * a] * off[0] + Wp[3 * a + 1] * off[1] + Wp[3 * a + 2] * off[2];
            m3_mul(Wp, Rl, wr + 9 * i);
        }
    }
    free(wr);
    free(wp);
    return SISR_OK;
}

static int arikan_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len, double *v)
{
    (void)s;
    amodel *m = ctx;
    if (!m) return SISR_E_PARAM;
    const sisr_skeleton *h = &c->h;
    size_t n = c->n, C = (size_t)c->C;
    if (n == 0) return SISR_OK;
    skel sk;
    int rc = skel_build(h, m->cfg.floor, &sk);
    if (rc) return rc;
    agroup *g = group_find(m, sk.key, sk.J);
    if (!g) { skel_free(&sk); return SISR_E_PARAM; }
    int D = g->D, hop = hop_for(m->hop120, h->frame_time);
    size_t nc = nclips_of(n, hop), W = (size_t)g->J * 9;
    double *cp = malloc(nc * (size_t)D * sizeof *cp);       /* control points, world */
    double *mk = malloc(n * W * sizeof *mk);                /* decoded markers */
    unsigned char *isconst = calloc(C ? C : 1, 1);
    double *cval = calloc(C ? C : 1, sizeof *cval);
    clip_models *cm = malloc(sizeof *cm);
    unsigned char *branch = calloc(nc * (size_t)g->J + 1, 1);
    sisr_x_prob *bprob = malloc((size_t)(g->J ? g->J : 1) * sizeof *bprob);
    int64_t *cqv = malloc((size_t)max_k(g) * sizeof *cqv);
    if (!cp || !mk || !isconst || !cval || !cm || !branch || !bprob || !cqv) { rc = SISR_E_NOMEM; goto done; }
    clip_models_init(cm);
    sisr_x_probs_init(bprob, (size_t)g->J);
    sisr_x_dec d;
    sisr_x_dec_init(&d, in, len);
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        for (int k = 0; k < nd->nch; k++) {
            if (SISR_IS_ROT(nd->ch[k])) continue;
            int col = nd->first_channel + k;
            isconst[col] = (unsigned char)sisr_x_dec_bit(&d, &cm->cflag);
            if (isconst[col])
                cval[col] = nd->offset[SISR_AXIS(nd->ch[k])] + (double)sisr_x_dec_int(&d, &cm->cval) * CONST_STEP;
        }
    }
    int prev_clus = -1;
    clipref prev = {{0, 0, 0}, 0};
    for (size_t j = 0; j < nc; j++) {
        clipref cr;
        for (int k = 0; k < 3; k++) cr.ref[k] = prev.ref[k] + sisr_x_dec_int(&d, &cm->ref[k]);
        cr.yaw = 0;
        if (m->cfg.yaw) cr.yaw = ((prev.yaw + sisr_x_dec_int(&d, &cm->yaw)) % YAW_STEPS + YAW_STEPS) % YAW_STEPS;
        prev = cr;
        int clus = decode_vector(g, m, &d, cm, &prev_clus, cqv);
        if (clus < 0) { rc = SISR_E_CORRUPT; goto done; }
        clip_reconstruct(m, g, clus, cqv, &cr, cp + j * (size_t)D);
        for (int jj = 0; jj < g->J; jj++) {
            int axes[6], cols[6], na = rot_axes(&h->nodes[sk.node[jj]], axes, cols);
            if (is_tb3(axes, na)) branch[j * (size_t)g->J + (size_t)jj] = (unsigned char)sisr_x_dec_bit(&d, &bprob[jj]);
        }
    }
    if (d.over) { rc = SISR_E_CORRUPT; goto done; }
    /* shared end points: the mean of the two clips' reconstructions */
    for (size_t j = 1; j < nc; j++) {
        double *x0 = cp + (j - 1) * (size_t)D, *x1 = cp + j * (size_t)D;
        for (int i = 0; i < D; i += 4) {
            double av = 0.5 * (x0[i + 3] + x1[i]);
            x0[i + 3] = x1[i] = av;
        }
    }
    /* markers: the Bezier curves at every frame */
    for (size_t j = 0; j < nc; j++) {
        size_t b0 = j * (size_t)hop, b1 = b0 + (size_t)hop;
        if (b1 > n - 1) b1 = n - 1;
        int L = (int)(b1 - b0);
        const double *x = cp + j * (size_t)D;
        for (int f = (j == 0 ? 0 : 1); f <= L; f++) {
            double b[4];
            bern(L ? (double)f / L : 0, b);
            double *o = mk + (b0 + (size_t)f) * W;
            for (int i = 0; i < D / 4; i++)
                o[i] = b[0] * x[4 * i] + b[1] * x[4 * i + 1] + b[2] * x[4 * i + 2] + b[3] * x[4 * i + 3];
        }
    }
    rc = channels_from_markers(h, &sk, mk, isconst, cval, branch, hop, v, n);
done:
    skel_free(&sk);
    free(cqv);
    free(branch);
    free(bprob);
    free(cp);
    free(mk);
    free(isconst);
    free(cval);
    free(cm);
    return rc;
}

/* ------------------------------------------------------------------ settings */

/* Error targets (RMS of the control-point coordinates, file units), fine to coarse: a
 * geometric sweep over [0.01, 2]. */
static int arikan_settings(int points, bench_setting *out, int max)
{
    if (points < 1) points = 1;
    if (points > max) points = max;
    double lo = 0.01, hi = 2.0;
    for (int i = 0; i < points; i++) {
        double t = points > 1 ? lo * pow(hi / lo, (double)i / (points - 1)) : 0.25;
        out[i].param = t;
        snprintf(out[i].label, sizeof out[i].label, "e=%.3g", t);
    }
    return points;
}

const bench_codec bench_codec_arikan = {
    .name = "arikan",
    .about = "Arikan 2006: 3 markers/joint, cubic Bezier clips (k=16 at 120 Hz at e=0.2, shorter finer), "
             "k-means + PCA per cluster to the target e (cluster count by size), range coded; Procrustes "
             "decode; no contact coding",
    .lossless = 0,
    .settings = arikan_settings,
    .prepare = arikan_prepare,
    .free_shared = arikan_free,
    .encode = arikan_encode,
    .decode = arikan_decode,
};
