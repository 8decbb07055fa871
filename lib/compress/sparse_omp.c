/*
 * sparse_omp.c - activations by coherent non-negative batch OMP (sparse_omp.h; paper
 * Eq. 9 and section 3.3.1).  Encoder only.
 *
 * Notation: N bases of L samples, m signals of n samples sharing activation times.  A
 * "shift" s = t + (L - 1) indexes the T = n + L - 1 admissible start times t in
 * [-(L-1), n-1] (a basis may overhang either end; samples outside [0, n) are dropped, as in
 * sisri_sparse_reconstruct).
 *
 * One step of the greedy:
 *   1. score(s) = sum_j max_i max(c_ji(s), 0)^2 / e_i(s): the residual energy that the best
 *      single non-negative atom at time t removes from each signal j, summed over the group
 *      (c = correlation of the residual with basis i at t, e = energy of the part of basis i
 *      inside the signal).  Times already in the support are excluded: an activation gets
 *      its bases when it is created.  The best time comes from a max-tree over shifts.
 *   2. For every signal: add its best basis at t, refit by NNLS, then add the next best
 *      positively correlated bases at t (up to K), each kept only if the residual drops.
 *   3. Residuals and correlations are updated only where they changed.
 *
 * Stopping: group RMS <= target_rms, or max_atoms live activations (group times: one
 * activation shared by the m signals counts once), or no atom removes more than REL_TOL of
 * the signal energy (with mu1 > 0: reduces |r|^2 + mu1 |a|_1 by more than that).  Output:
 * a signal gets an atom only at the group times where it has a basis with positive weight,
 * so each atoms[j] lists a subset of the group's times (all of them in the usual case);
 * bases that NNLS drives to zero are removed, so every output weight is > 0.
 *
 * Cost.  The correlations of the residual with every basis at every shift are computed once
 * by FFT (O(m N T log T)).  A refit changes the residual on the span of the refitted atoms
 * only, and a correlation at shift t sees samples t..t+L-1, so only shifts within L-1 of
 * that span are recomputed (directly: O(span * N * L) per step, independent of n).  The NNLS
 * refit is restricted to the chain of atoms of the signal that overlap the new one
 * (transitively): atoms more than L-1 apart have zero Gram entries, so the full-support NNLS
 * splits into independent problems over these chains and the other chains are already at
 * their optimum.  On dense clips such a chain can cover the whole clip, which would make a
 * step cost grow with n; the chain is therefore cut at REFIT_SIDE activations on each side of
 * the new one (the atoms beyond stay fixed and are part of the target).  That is still a
 * descent step (the residual never grows) and exactly the full refit whenever the chain is
 * shorter.  Together: about linear in n.
 *
 * The L1 cost (p->mu1 > 0; sparse_omp.h).  Everything above greedily reduces the squared
 * residual only, which is what Eq. 9 of the paper is without its mu1 |a|_1 term, and that
 * has two failure modes when the solver is used inside the alternation of Eq. 4: it may
 * accept an atom whose (small) fidelity gain is paid for by a large weight, and with a
 * residual target and no budget it can fit the last bits of the residual with near-
 * cancelling atoms (in learning: weights ~1e6 with K = 1), because nothing charges for
 * the weight.  With mu1 > 0 three things change, all of them from the same objective
 * J = |s - recon|^2 + mu1 sum w of the group:
 *   - the score of an atom is the J-reduction of the best single non-negative atom,
 *     max(c - mu1/2, 0)^2 / e (the minimiser of |r - w b|^2 + mu1 w over w >= 0 is
 *     w = (c - mu1/2) / e), instead of max(c, 0)^2 / e;
 *   - the refit minimises J over the chain's weights: a non-negative lasso, which is the
 *     same NNLS with h = A'y replaced by h - mu1/2 (|y - A w|^2 + mu1 1'w =
 *     |y|^2 - 2 (h - mu1/2)'w + w'G w), so its optimum never trades L1 for fidelity at a
 *     loss;
 *   - a tentative basis is kept only if J drops by more than the tolerance: its reduction
 *     of the squared residual must exceed mu1 times the increase of the chain's total
 *     weight that its refit causes.  This is the guard against the near-cancelling
 *     large-weight solutions: such a refit adds a huge |a|_1 for a small fidelity gain and
 *     is rejected (undone), whatever the conditioning of the local Gram matrix.  (A cap on
 *     the condition number of the Gram matrix was the alternative; it would need a
 *     threshold with no meaning in terms of Eq. 4, while this test is exactly "Eq. 4
 *     decreases".)
 * So with mu1 > 0 every accepted step decreases J: the solver is a descent method for the
 * activation subproblem of Eq. 4 (from a = 0; it does not see earlier activations, which is
 * why sisri_sparse_learn also compares with them).  With mu1 = 0 none of this is active and the
 * results are bit-identical to the solver without mu1 (the score subtracts 0.0, which is
 * exact; the other two changes are skipped).
 *
 * Determinism: no threads, no global state of ours; FFTW plans are made per call with
 * FFTW_ESTIMATE (no wisdom, no timing), so the same input gives the same bits.  BLAS/LAPACK
 * are only used for the small Gram systems (at most REFIT_COLS unknowns), far below the sizes
 * at which OpenBLAS starts threads.  FFTW's planner is not thread-safe: callers that run
 * several encoders in threads must serialise calls (or use fftw_make_planner_thread_safe).
 */
#include "cholesky.h"
#include "fft.h"
#include "sparse_omp.h"

#include <fftw3.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"

/* Activations kept in a refit on each side of the new one (see the header comment). */
#define REFIT_SIDE 4
#define REFIT_ACTS (2 * REFIT_SIDE + 1)
#define REFIT_COLS (REFIT_ACTS * SPARSE_MAX_K)

/* Energies below REL_TOL times the signal energy are rounding noise: an atom must remove more
 * than that to be taken (otherwise exactly recovered signals would collect noise atoms). */
#define REL_TOL 1e-20

typedef struct {
    const sparse_dict *d;
    const double *S;
    size_t m, n;
    int N, L, K;
    long T;           /* shifts */
    double *r;        /* m * n residual */
    double *C;        /* correlations, C[(j * T + s) * N + i] */
    double *norm2;    /* N: energy of each basis */
    double *pre;      /* N * (L + 1): pre[i][u] = sum_{v<u} b_i[v]^2 (summed directly) */
    double *suf;      /* N * (L + 1): suf[i][u] = sum_{v>=u} b_i[v]^2 */
    double *X;        /* N * N * L: X[(a*N + b)*L + lag] = sum_u b_a[u + lag] b_b[u] */
    double *score;    /* T */
    long *act_at;     /* T: activation id at that shift, or -1 */
    long *tree;       /* 2 * P max-tree of shifts (-1 = padding) */
    long P;
    /* activations (slots are never reused: ids stay valid) */
    size_t nact, cap, nlive;
    int32_t *at;      /* time, INT32_MIN when removed */
    uint8_t *anb;     /* cap * m */
    uint8_t *abas;    /* cap * m * SPARSE_MAX_K */
    double *aw;       /* cap * m * SPARSE_MAX_K */
    double E, tol;    /* current group residual energy; absolute energy tolerance */
    double mu1, hmu1; /* L1 cost of the weights, and mu1 / 2 (0 for the plain greedy) */
    /* refit scratch */
    double *y, *rsave;           /* span buffers */
    size_t spanmax;
    long clu[REFIT_ACTS];
    double G[REFIT_COLS * REFIT_COLS], Gp[REFIT_COLS * REFIT_COLS];
    double h[REFIT_COLS], w[REFIT_COLS], z[REFIT_COLS];
    int colt[REFIT_COLS], colb[REFIT_COLS];
    uint8_t savenb[REFIT_ACTS], savebas[REFIT_ACTS * SPARSE_MAX_K];
    double savew[REFIT_ACTS * SPARSE_MAX_K];
} omp_ctx;

/* ---------------------------------------------------------------- small helpers */

static const double *basis(const omp_ctx *c, int i) { return c->d->b + (size_t)i * (size_t)c->L; }

/* Samples u0..u1-1 of a basis starting at t lie inside [0, n). */
static void clip_range(const omp_ctx *c, long t, int *u0, int *u1)
{
    *u0 = t < 0 ? (int)-t : 0;
    long hi = (long)c->n - t;
    *u1 = hi < c->L ? (int)hi : c->L;
}

/* Energy of the part of basis i (started at t) inside the signal.  Interior shifts use the
 * full norm; overhanging ones the directly summed head or tail (no difference of sums, which
 * would lose the small fragments to cancellation). */
static double benergy(const omp_ctx *c, int i, long t)
{
    int u0, u1;
    clip_range(c, t, &u0, &u1);
    if (u0 == 0 && u1 == c->L) return c->norm2[i];
    const size_t L1 = (size_t)c->L + 1;
    if (u0 == 0) return c->pre[i * L1 + (size_t)u1];
    if (u1 == c->L) return c->suf[i * L1 + (size_t)u0];
    const double *b = basis(c, i);
    double e = 0;
    for (int u = u0; u < u1; u++) e += b[u] * b[u];
    return e;
}

/* Correlation of residual j with basis i started at t, over the samples inside [0, n). */
static double corr_direct(const omp_ctx *c, size_t j, int i, long t)
{
    int u0, u1;
    clip_range(c, t, &u0, &u1);
    const double *r = c->r + j * c->n + t, *b = basis(c, i);
    double s0 = 0, s1 = 0;
    int u = u0;
    for (; u + 1 < u1; u += 2) { /* two accumulators: shorter dependency chain */
        s0 += r[u] * b[u];
        s1 += r[u + 1] * b[u + 1];
    }
    if (u < u1) s0 += r[u] * b[u];
    return s0 + s1;
}

/* Reduction of |r_j|^2 + mu1 |a|_1 by adding basis i at t alone (best non-negative weight
 * (cc - mu1/2) / e) to signal j, given the correlation cc: (cc - mu1/2)^2 / e, which is the
 * residual energy removed, cc^2 / e, when mu1 = 0 (cc - 0.0 is exactly cc).  Bases whose
 * inside part is negligible are never useful. */
static double gain(const omp_ctx *c, int i, long t, double cc)
{
    double cm = cc - c->hmu1;
    if (!(cm > 0)) return 0;
    double e = benergy(c, i, t);
    if (!(e > REL_TOL * c->norm2[i])) return 0;
    return cm * cm / e;
}

static double score_at(const omp_ctx *c, long s)
{
    if (c->act_at[s] >= 0) return -1.0;
    long t = s - (c->L - 1);
    double sum = 0;
    for (size_t j = 0; j < c->m; j++) {
        const double *cs = c->C + ((size_t)j * (size_t)c->T + (size_t)s) * (size_t)c->N;
        double best = 0;
        for (int i = 0; i < c->N; i++) {
            double g = gain(c, i, t, cs[i]);
            if (g > best) best = g;
        }
        sum += best;
    }
    return sum;
}

/* ---------------------------------------------------------------- max-tree over shifts */

/* Better of two shifts: higher score, the earlier one on ties (deterministic). */
static long better(const omp_ctx *c, long a, long b)
{
    if (a < 0) return b;
    if (b < 0) return a;
    if (c->score[b] > c->score[a]) return b;
    return a;
}

static void tree_build(omp_ctx *c)
{
    for (long k = 0; k < c->P; k++) c->tree[c->P + k] = k < c->T ? k : -1;
    for (long k = c->P - 1; k >= 1; k--) c->tree[k] = better(c, c->tree[2 * k], c->tree[2 * k + 1]);
}

/* Re-score shifts lo..hi (inclusive) and repair the tree above them. */
static void rescore(omp_ctx *c, long lo, long hi)
{
    if (lo < 0) lo = 0;
    if (hi > c->T - 1) hi = c->T - 1;
    if (lo > hi) return;
    for (long s = lo; s <= hi; s++) c->score[s] = score_at(c, s);
    long a = (c->P + lo) / 2, b = (c->P + hi) / 2;
    while (a >= 1) {
        for (long k = a; k <= b; k++) c->tree[k] = better(c, c->tree[2 * k], c->tree[2 * k + 1]);
        a /= 2;
        b /= 2;
    }
}

/* ---------------------------------------------------------------- correlations */

/* Recompute the correlations of signal j at shifts lo..hi (inclusive) directly. */
static void corr_update(omp_ctx *c, size_t j, long lo, long hi)
{
    if (lo < 0) lo = 0;
    if (hi > c->T - 1) hi = c->T - 1;
    for (long s = lo; s <= hi; s++) {
        double *cs = c->C + ((size_t)j * (size_t)c->T + (size_t)s) * (size_t)c->N;
        for (int i = 0; i < c->N; i++) cs[i] = corr_direct(c, j, i, s - (c->L - 1));
    }
}

/* FFT size: the smallest 2^a 3^b 5^c 7^d >= x (sizes FFTW handles fastest). */
static long fft_size(long x)
{
    for (long p = x;; p++) {
        long q = p;
        while (q % 2 == 0) q /= 2;
        while (q % 3 == 0) q /= 3;
        while (q % 5 == 0) q /= 5;
        while (q % 7 == 0) q /= 7;
        if (q == 1) return p;
    }
}

/* All correlations by FFT: the linear convolution of the residual with the time-reversed
 * basis, of length n + L - 1 = T, lands exactly on the shifts (index s = t + L - 1).  The
 * overhanging shifts are then recomputed directly, so that the small fragment correlations
 * there carry no FFT rounding relative to the whole signal. */
static int corr_all(omp_ctx *c)
{
    long P = fft_size(c->T);
    long F = P / 2 + 1;
    int N = c->N, L = c->L;
    double *in = fftw_malloc(sizeof(double) * (size_t)P);
    fftw_complex *out = fftw_malloc(sizeof(fftw_complex) * (size_t)F);
    fftw_complex *rs = fftw_malloc(sizeof(fftw_complex) * (size_t)F);
    fftw_complex *bs = fftw_malloc(sizeof(fftw_complex) * (size_t)F * (size_t)N);
    fftw_plan fw = NULL, bw = NULL;
    int rc = SISR_E_NOMEM;
    if (!in || !out || !rs || !bs) goto done;
    fw = sisri_fft_plan_r2c((int)P, in, out);
    bw = sisri_fft_plan_c2r((int)P, out, in);
    if (!fw || !bw) goto done;
    for (int i = 0; i < N; i++) {
        const double *b = basis(c, i);
        memset(in, 0, sizeof(double) * (size_t)P);
        for (int u = 0; u < L; u++) in[u] = b[L - 1 - u];
        fftw_execute(fw);
        memcpy(bs + (size_t)i * (size_t)F, out, sizeof(fftw_complex) * (size_t)F);
    }
    for (size_t j = 0; j < c->m; j++) {
        memset(in, 0, sizeof(double) * (size_t)P);
        memcpy(in, c->r + j * c->n, sizeof(double) * c->n);
        fftw_execute(fw);
        memcpy(rs, out, sizeof(fftw_complex) * (size_t)F);
        for (int i = 0; i < N; i++) {
            const fftw_complex *bi = bs + (size_t)i * (size_t)F;
            for (long k = 0; k < F; k++) {
                double re = rs[k][0] * bi[k][0] - rs[k][1] * bi[k][1];
                double im = rs[k][0] * bi[k][1] + rs[k][1] * bi[k][0];
                out[k][0] = re;
                out[k][1] = im;
            }
            fftw_execute(bw); /* destroys out, which is rebuilt for every basis */
            double *cj = c->C + (size_t)j * (size_t)c->T * (size_t)N;
            for (long s = 0; s < c->T; s++) cj[(size_t)s * (size_t)N + (size_t)i] = in[s] / (double)P;
        }
        /* overhanging shifts: t < 0 and t > n - L */
        corr_update(c, j, 0, L - 2);
        long first_tail = (long)c->n - L + 1 + (L - 1);
        corr_update(c, j, first_tail < L - 1 ? L - 1 : first_tail, c->T - 1);
    }
    rc = SISR_OK;
done:
    sisri_fft_destroy(fw);
    sisri_fft_destroy(bw);
    fftw_free(in);
    fftw_free(out);
    fftw_free(rs);
    fftw_free(bs);
    return rc;
}

/* ---------------------------------------------------------------- activations */

static int act_new(omp_ctx *c, long t)
{
    if (c->nact == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 64;
        int32_t *at = realloc(c->at, cap * sizeof *at);
        if (!at) return -1;
        c->at = at;
        uint8_t *anb = realloc(c->anb, cap * c->m);
        if (!anb) return -1;
        c->anb = anb;
        uint8_t *abas = realloc(c->abas, cap * c->m * SPARSE_MAX_K);
        if (!abas) return -1;
        c->abas = abas;
        double *aw = realloc(c->aw, cap * c->m * SPARSE_MAX_K * sizeof *aw);
        if (!aw) return -1;
        c->aw = aw;
        c->cap = cap;
    }
    size_t id = c->nact++;
    c->at[id] = (int32_t)t;
    memset(c->anb + id * c->m, 0, c->m);
    memset(c->abas + id * c->m * SPARSE_MAX_K, 0, c->m * SPARSE_MAX_K);
    for (size_t k = 0; k < c->m * SPARSE_MAX_K; k++) c->aw[id * c->m * SPARSE_MAX_K + k] = 0;
    c->act_at[t + c->L - 1] = (long)id;
    c->nlive++;
    return (int)id;
}

static uint8_t *nb_of(omp_ctx *c, long id, size_t j) { return c->anb + (size_t)id * c->m + j; }
static uint8_t *bas_of(omp_ctx *c, long id, size_t j)
{
    return c->abas + ((size_t)id * c->m + j) * SPARSE_MAX_K;
}
static double *w_of(omp_ctx *c, long id, size_t j)
{
    return c->aw + ((size_t)id * c->m + j) * SPARSE_MAX_K;
}

/* Residual of signal j on [a0, a1) recomputed from S and every atom that reaches it (not
 * by differences: no drift however many refits touch a sample).  Returns its energy. */
static double resid_span(omp_ctx *c, size_t j, long a0, long a1)
{
    double *r = c->r + j * c->n;
    const double *S = c->S + j * c->n;
    for (long u = a0; u < a1; u++) r[u] = S[u];
    long slo = a0 - c->L + 1 + (c->L - 1), shi = a1 - 1 + (c->L - 1);
    if (slo < 0) slo = 0;
    if (shi > c->T - 1) shi = c->T - 1;
    for (long s = slo; s <= shi; s++) {
        long id = c->act_at[s];
        if (id < 0) continue;
        long t = s - (c->L - 1);
        int nb = *nb_of(c, id, j);
        for (int q = 0; q < nb; q++) {
            const double *b = basis(c, bas_of(c, id, j)[q]);
            double wq = w_of(c, id, j)[q];
            long u0 = t > a0 ? t : a0, u1 = t + c->L < a1 ? t + c->L : a1;
            for (long u = u0; u < u1; u++) r[u] -= wq * b[u - t];
        }
    }
    double e = 0;
    for (long u = a0; u < a1; u++) e += r[u] * r[u];
    return e;
}

static double span_energy(const omp_ctx *c, size_t j, long a0, long a1)
{
    const double *r = c->r + j * c->n;
    double e = 0;
    for (long u = a0; u < a1; u++) e += r[u] * r[u];
    return e;
}

/* ---------------------------------------------------------------- NNLS on a Gram system */

/* Solve G_PP z = h_P for the passive set (Cholesky).  A tiny ridge is added only if the
 * subsystem is numerically singular (e.g. two identical bases at one time). */
static int solve_passive(omp_ctx *c, int p, const int *idx, int np)
{
    for (int attempt = 0; attempt < 3; attempt++) {
        double dmax = 0;
        for (int a = 0; a < np; a++) {
            double g = c->G[idx[a] * p + idx[a]];
            if (g > dmax) dmax = g;
        }
        double ridge = attempt == 0 ? 0 : dmax * (attempt == 1 ? 1e-12 : 1e-8);
        for (int a = 0; a < np; a++) {
            for (int b = 0; b < np; b++) c->Gp[a * np + b] = c->G[idx[a] * p + idx[b]];
            c->Gp[a * np + a] += ridge;
            c->z[a] = c->h[idx[a]];
        }
        if (sisri_chol_factor(c->Gp, (size_t)np) == 0) {
            sisri_chol_solve(c->Gp, (size_t)np, c->z);
            return 0;
        }
    }
    return -1;
}

/* Lawson-Hanson active-set NNLS: min |y - A w|^2, w >= 0, given G = A'A (p x p), h = A'y, and
 * a feasible warm start w (the current weights; new columns at 0).  gtol: a column enters
 * the passive set only if its gradient exceeds it. */
static int nnls_gram(omp_ctx *c, int p, double *w, const double *gtol)
{
    int passive[REFIT_COLS], banned[REFIT_COLS], idx[REFIT_COLS];
    for (int k = 0; k < p; k++) {
        passive[k] = w[k] > 0;
        banned[k] = 0;
        if (!passive[k]) w[k] = 0;
    }
    int entered = -1;
    for (int outer = 0; outer < 3 * p + 10; outer++) {
        /* inner loop: w becomes the least-squares solution on the passive set, kept >= 0 by
         * stepping back to the boundary and dropping the columns that reach 0 */
        for (int inner = 0; inner < p + 1; inner++) {
            int np = 0;
            for (int k = 0; k < p; k++)
                if (passive[k]) idx[np++] = k;
            if (np == 0) break;
            if (solve_passive(c, p, idx, np) != 0) return -1;
            int allpos = 1;
            for (int a = 0; a < np; a++) allpos &= c->z[a] > 0;
            if (allpos) {
                for (int a = 0; a < np; a++) w[idx[a]] = c->z[a];
                break;
            }
            if (entered >= 0) {
                /* the column just entered came out non-positive: its gradient was rounding
                 * noise; ban it rather than cycle */
                for (int a = 0; a < np; a++)
                    if (idx[a] == entered && !(c->z[a] > 0)) {
                        passive[entered] = 0;
                        banned[entered] = 1;
                        w[entered] = 0;
                    }
                if (banned[entered]) {
                    entered = -1;
                    continue;
                }
            }
            double alpha = 2;
            int amin = -1;
            for (int a = 0; a < np; a++)
                if (!(c->z[a] > 0)) {
                    double wk = w[idx[a]];
                    double al = wk / (wk - c->z[a]);
                    if (al < alpha) {
                        alpha = al;
                        amin = idx[a];
                    }
                }
            for (int a = 0; a < np; a++) w[idx[a]] += alpha * (c->z[a] - w[idx[a]]);
            for (int a = 0; a < np; a++)
                if (idx[a] == amin || !(w[idx[a]] > 0)) {
                    w[idx[a]] = 0;
                    passive[idx[a]] = 0;
                }
            entered = -1;
        }
        entered = -1;
        /* the zero column with the largest gradient enters */
        double gbest = 0;
        int kbest = -1;
        for (int k = 0; k < p; k++) {
            if (passive[k] || banned[k]) continue;
            double g = c->h[k];
            for (int l = 0; l < p; l++) g -= c->G[k * p + l] * w[l];
            if (g > gtol[k] && g > gbest) {
                gbest = g;
                kbest = k;
            }
        }
        if (kbest < 0) return 0;
        passive[kbest] = 1;
        entered = kbest;
    }
    return 0;
}

/* ---------------------------------------------------------------- refit */

/* Overlap of basis a at ta and basis b at tb (ta <= tb) inside [0, n). */
static double gram_entry(const omp_ctx *c, int ba, long ta, int bb, long tb)
{
    long lag = tb - ta;
    if (lag >= c->L) return 0;
    if (ta >= 0 && tb + c->L <= (long)c->n)
        return c->X[((size_t)ba * (size_t)c->N + (size_t)bb) * (size_t)c->L + (size_t)lag];
    long lo = tb > 0 ? tb : 0, hi = ta + c->L < (long)c->n ? ta + c->L : (long)c->n;
    const double *pa = basis(c, ba), *pb = basis(c, bb);
    double s = 0;
    for (long u = lo; u < hi; u++) s += pa[u - ta] * pb[u - tb];
    return s;
}

/* NNLS refit of signal j on the chain of its atoms around activation id (which must already
 * hold the new basis, with weight 0); with mu1 > 0 the non-negative lasso (header comment).
 * On return *a0, *a1 is the sample span whose residual was recomputed, *dE the change of its
 * energy (<= 0 unless a solve failed, for mu1 = 0) and *dW the change of the chain's total
 * weight (so that dE + mu1 dW is the change of the group's J).  The previous state is saved
 * so that refit_undo() can restore it. */
static int refit(omp_ctx *c, size_t j, long id, long *a0, long *a1, double *dE, double *dW,
                 int *ncl)
{
    const long L = c->L;
    long t0 = c->at[id];
    /* the chain: nearest atom of signal j within L-1 on each side, repeatedly */
    long left[REFIT_SIDE], right[REFIT_SIDE];
    int nl = 0, nr = 0;
    for (long cur = t0; nl < REFIT_SIDE;) {
        long found = -1;
        for (long u = cur - 1; u > cur - L && u >= -(L - 1); u--) {
            long k = c->act_at[u + L - 1];
            if (k >= 0 && *nb_of(c, k, j) > 0) {
                found = k;
                break;
            }
        }
        if (found < 0) break;
        left[nl++] = found;
        cur = c->at[found];
    }
    for (long cur = t0; nr < REFIT_SIDE;) {
        long found = -1;
        for (long u = cur + 1; u < cur + L && u <= (long)c->n - 1; u++) {
            long k = c->act_at[u + L - 1];
            if (k >= 0 && *nb_of(c, k, j) > 0) {
                found = k;
                break;
            }
        }
        if (found < 0) break;
        right[nr++] = found;
        cur = c->at[found];
    }
    int na = 0;
    for (int k = nl - 1; k >= 0; k--) c->clu[na++] = left[k];
    c->clu[na++] = id;
    for (int k = 0; k < nr; k++) c->clu[na++] = right[k];
    *ncl = na;

    long tf = c->at[c->clu[0]], tl = c->at[c->clu[na - 1]];
    long s0 = tf > 0 ? tf : 0, s1 = tl + L < (long)c->n ? tl + L : (long)c->n;
    *a0 = s0;
    *a1 = s1;

    /* columns, and the saved state */
    int p = 0;
    for (int a = 0; a < na; a++) {
        long k = c->clu[a];
        int nb = *nb_of(c, k, j);
        c->savenb[a] = (uint8_t)nb;
        for (int q = 0; q < SPARSE_MAX_K; q++) {
            c->savebas[a * SPARSE_MAX_K + q] = bas_of(c, k, j)[q];
            c->savew[a * SPARSE_MAX_K + q] = w_of(c, k, j)[q];
        }
        for (int q = 0; q < nb; q++) {
            c->colt[p] = (int)c->at[k];
            c->colb[p] = bas_of(c, k, j)[q];
            c->w[p] = w_of(c, k, j)[q];
            p++;
        }
    }
    const double *r = c->r + j * c->n;
    double *y = c->y;
    size_t len = (size_t)(s1 - s0);
    memcpy(c->rsave, r + s0, len * sizeof *y);
    double eold = span_energy(c, j, s0, s1);

    /* target: the residual with the chain's own contribution added back */
    for (size_t u = 0; u < len; u++) y[u] = r[s0 + (long)u];
    for (int k = 0; k < p; k++) {
        const double *b = basis(c, c->colb[k]);
        long t = c->colt[k];
        long u0 = t > s0 ? t : s0, u1 = t + L < s1 ? t + L : s1;
        for (long u = u0; u < u1; u++) y[u - s0] += c->w[k] * b[u - t];
    }
    double yy = 0;
    for (size_t u = 0; u < len; u++) yy += y[u] * y[u];
    double gtol[REFIT_COLS];
    for (int k = 0; k < p; k++) {
        const double *b = basis(c, c->colb[k]);
        long t = c->colt[k];
        long u0 = t > s0 ? t : s0, u1 = t + L < s1 ? t + L : s1;
        double hk = 0;
        for (long u = u0; u < u1; u++) hk += y[u - s0] * b[u - t];
        c->h[k] = hk;
        for (int l = k; l < p; l++) {
            double g = c->colt[l] >= c->colt[k]
                           ? gram_entry(c, c->colb[k], c->colt[k], c->colb[l], c->colt[l])
                           : gram_entry(c, c->colb[l], c->colt[l], c->colb[k], c->colt[k]);
            c->G[k * p + l] = c->G[l * p + k] = g;
        }
    }
    for (int k = 0; k < p; k++) gtol[k] = 1e-12 * sqrt(c->G[k * p + k] * yy);
    double wold = 0;
    for (int k = 0; k < p; k++) wold += c->w[k];
    /* the lasso's linear term (only with mu1 > 0: mu1 = 0 leaves h untouched) */
    if (c->mu1 > 0)
        for (int k = 0; k < p; k++) c->h[k] -= c->hmu1;
    if (nnls_gram(c, p, c->w, gtol) != 0) return SISR_E_GENERIC;
    double wnew = 0;
    for (int k = 0; k < p; k++) wnew += c->w[k] > 0 ? c->w[k] : 0;
    *dW = wnew - wold;

    /* write back, dropping the bases NNLS set to zero */
    p = 0;
    for (int a = 0; a < na; a++) {
        long k = c->clu[a];
        int nb = *nb_of(c, k, j), keep = 0;
        uint8_t *bs = bas_of(c, k, j);
        double *ws = w_of(c, k, j);
        for (int q = 0; q < nb; q++, p++)
            if (c->w[p] > 0) {
                bs[keep] = bs[q];
                ws[keep] = c->w[p];
                keep++;
            }
        for (int q = keep; q < SPARSE_MAX_K; q++) {
            bs[q] = 0;
            ws[q] = 0;
        }
        *nb_of(c, k, j) = (uint8_t)keep;
    }
    double enew = resid_span(c, j, s0, s1);
    *dE = enew - eold;
    return SISR_OK;
}

/* Restore the state saved by the last refit() of signal j. */
static void refit_undo(omp_ctx *c, size_t j, long a0, long a1, int ncl)
{
    for (int a = 0; a < ncl; a++) {
        long k = c->clu[a];
        *nb_of(c, k, j) = c->savenb[a];
        for (int q = 0; q < SPARSE_MAX_K; q++) {
            bas_of(c, k, j)[q] = c->savebas[a * SPARSE_MAX_K + q];
            w_of(c, k, j)[q] = c->savew[a * SPARSE_MAX_K + q];
        }
    }
    memcpy(c->r + j * c->n + a0, c->rsave, (size_t)(a1 - a0) * sizeof(double));
}

/* ---------------------------------------------------------------- one greedy step */

/* Returns 1 if an activation was added, 0 if nothing reduces the residual, < 0 on error.
 * With mu1 > 0 also 1 if a refit lowered J without keeping the new activation: the lasso
 * refit can re-optimise the older atoms of the chain (which the window cut had left off
 * their optimum) and drop the new basis; that is progress, and stopping there would end
 * the pursuit early while atoms that pay for themselves remain.  Each such step lowers J by
 * more than the tolerance, and the step budget bounds them. */
static int step(omp_ctx *c)
{
    const long L = c->L;
    long s = c->tree[1];
    if (s < 0 || !(c->score[s] > c->tol)) return 0;
    long t = s - (L - 1);
    int id = act_new(c, t);
    if (id < 0) return SISR_E_NOMEM;
    long lo = s, hi = s; /* shifts to re-score */
    int any = 0, progress = 0;
    for (size_t j = 0; j < c->m; j++) {
        long b0 = (long)c->n, b1 = 0; /* span changed for this signal */
        /* the first basis: the best gain at t from the (current) correlations */
        const double *cs = c->C + ((size_t)j * (size_t)c->T + (size_t)s) * (size_t)c->N;
        double gbest = c->tol;
        int ibest = -1;
        for (int i = 0; i < c->N; i++) {
            double g = gain(c, i, t, cs[i]);
            if (g > gbest) {
                gbest = g;
                ibest = i;
            }
        }
        for (int tries = 0; ibest >= 0 && tries < 2 * c->K; tries++) {
            uint8_t *nb = nb_of(c, id, j);
            int q0 = *nb; /* the tentative basis goes to slot q0 */
            bas_of(c, id, j)[q0] = (uint8_t)ibest;
            w_of(c, id, j)[q0] = 0;
            (*nb)++;
            long a0, a1;
            double dE, dW;
            int ncl;
            int rc = refit(c, j, id, &a0, &a1, &dE, &dW, &ncl);
            if (rc < 0) return rc;
            /* the change of J: the residual energy, plus with mu1 > 0 the L1 cost of the
             * weight the refit added (an atom must remove more energy than mu1 times the
             * weight it costs; this rejects near-cancelling large-weight refits) */
            double dJ = c->mu1 > 0 ? dE + c->mu1 * dW : dE;
            if (!(dJ < -c->tol)) {
                /* no real reduction: undo (which restores the state with the tentative
                 * basis at weight 0), drop the tentative basis and stop adding */
                refit_undo(c, j, a0, a1, ncl);
                *nb = (uint8_t)q0;
                bas_of(c, id, j)[q0] = 0;
                w_of(c, id, j)[q0] = 0;
                break;
            }
            c->E += dE;
            progress = 1;
            if (a0 < b0) b0 = a0;
            if (a1 > b1) b1 = a1;
            if (*nb_of(c, id, j) >= c->K) break;
            /* the next basis at t: the best positive correlation with the new residual */
            gbest = c->tol;
            ibest = -1;
            for (int i = 0; i < c->N; i++) {
                int have = 0;
                for (int q = 0; q < *nb_of(c, id, j); q++) have |= bas_of(c, id, j)[q] == i;
                if (have) continue;
                double g = gain(c, i, t, corr_direct(c, j, i, t));
                if (g > gbest) {
                    gbest = g;
                    ibest = i;
                }
            }
        }
        if (b1 > b0) {
            /* correlations at shifts t' with [t', t'+L) meeting [b0, b1) */
            long clo = b0 - L + 1 + (L - 1), chi = b1 - 1 + (L - 1);
            corr_update(c, j, clo, chi);
            if (clo < lo) lo = clo;
            if (chi > hi) hi = chi;
        }
        if (*nb_of(c, id, j) > 0) any = 1;
    }
    /* activations left without any basis (NNLS dropped them) leave the support */
    long rlo = lo < 0 ? 0 : lo, rhi = hi > c->T - 1 ? c->T - 1 : hi;
    for (long s2 = rlo; s2 <= rhi; s2++) {
        long k = c->act_at[s2];
        if (k < 0) continue;
        int live = 0;
        for (size_t j = 0; j < c->m; j++) live |= *nb_of(c, k, j) > 0;
        if (!live) {
            c->act_at[s2] = -1;
            c->at[k] = INT32_MIN;
            c->nlive--;
        }
    }
    rescore(c, lo, hi);
    if (c->mu1 > 0) return any || progress ? 1 : 0;
    return any ? 1 : 0;
}

/* ---------------------------------------------------------------- entry point */

static void ctx_free(omp_ctx *c)
{
    free(c->r);
    free(c->C);
    free(c->norm2);
    free(c->pre);
    free(c->suf);
    free(c->X);
    free(c->score);
    free(c->act_at);
    free(c->tree);
    free(c->at);
    free(c->anb);
    free(c->abas);
    free(c->aw);
    free(c->y);
    free(c->rsave);
    free(c);
}

int sisri_sparse_omp_batch(const sparse_dict *d, const double *S, size_t m, size_t n,
                     const sparse_omp_params *p, sparse_atom **atoms, size_t *natoms,
                     double *residual)
{
    if (!atoms || !natoms) return SISR_E_PARAM;
    for (size_t j = 0; j < m; j++) {
        atoms[j] = NULL;
        natoms[j] = 0;
    }
    if (!d || !S || !p || !d->b || m == 0 || n == 0 || d->n < 1 || d->len < 1) return SISR_E_PARAM;
    if (p->K < 1 || p->K > SPARSE_MAX_K || !(p->target_rms >= 0)) return SISR_E_PARAM;
    if (!(p->mu1 >= 0) || !isfinite(p->mu1)) return SISR_E_PARAM;
    if (d->n > 256) return SISR_E_LIMIT; /* sparse_atom stores a basis index in a byte */
    if (n > (size_t)(INT32_MAX / 2) || (size_t)d->len > (size_t)(INT32_MAX / 2) ||
        m > SIZE_MAX / 8 / n)
        return SISR_E_LIMIT;
    for (size_t k = 0; k < (size_t)d->n * (size_t)d->len; k++)
        if (!isfinite(d->b[k])) return SISR_E_PARAM;
    for (size_t k = 0; k < m * n; k++)
        if (!isfinite(S[k])) return SISR_E_PARAM;

    omp_ctx *c = calloc(1, sizeof *c);
    if (!c) return SISR_E_NOMEM;
    c->d = d;
    c->S = S;
    c->m = m;
    c->n = n;
    c->N = d->n;
    c->L = d->len;
    c->K = p->K;
    c->mu1 = p->mu1;
    c->hmu1 = 0.5 * p->mu1;
    c->T = (long)n + c->L - 1;
    const size_t N = (size_t)c->N, L = (size_t)c->L, T = (size_t)c->T;
    for (c->P = 1; c->P < c->T; c->P *= 2) {}
    c->spanmax = (size_t)REFIT_ACTS * L + 1;
    c->r = malloc(m * n * sizeof *c->r);
    c->C = malloc(m * T * N * sizeof *c->C);
    c->norm2 = malloc(N * sizeof *c->norm2);
    c->pre = malloc(N * (L + 1) * sizeof *c->pre);
    c->suf = malloc(N * (L + 1) * sizeof *c->suf);
    c->X = malloc(N * N * L * sizeof *c->X);
    c->score = malloc(T * sizeof *c->score);
    c->act_at = malloc(T * sizeof *c->act_at);
    c->tree = malloc(2 * (size_t)c->P * sizeof *c->tree);
    c->y = malloc(c->spanmax * sizeof *c->y);
    c->rsave = malloc(c->spanmax * sizeof *c->rsave);
    int rc = SISR_E_NOMEM;
    if (!c->r || !c->C || !c->norm2 || !c->pre || !c->suf || !c->X || !c->score ||
        !c->act_at || !c->tree || !c->y || !c->rsave)
        goto fail;

    for (size_t i = 0; i < N; i++) {
        const double *b = basis(c, (int)i);
        double *pr = c->pre + i * (L + 1), *sf = c->suf + i * (L + 1);
        for (size_t u = 0; u <= L; u++) {
            double e = 0;
            for (size_t v = 0; v < u; v++) e += b[v] * b[v];
            pr[u] = e;
            e = 0;
            for (size_t v = u; v < L; v++) e += b[v] * b[v];
            sf[u] = e;
        }
        c->norm2[i] = pr[L];
    }
    for (size_t a = 0; a < N; a++)
        for (size_t b = 0; b < N; b++)
            for (size_t lag = 0; lag < L; lag++) {
                const double *pa = basis(c, (int)a), *pb = basis(c, (int)b);
                double s = 0;
                /* same summation as gram_entry's direct branch, in absolute samples */
                for (size_t u = lag; u < L; u++) s += pa[u] * pb[u - lag];
                c->X[(a * N + b) * L + lag] = s;
            }

    memcpy(c->r, S, m * n * sizeof *c->r);
    double E0 = 0;
    for (size_t k = 0; k < m * n; k++) E0 += S[k] * S[k];
    c->E = E0;
    c->tol = REL_TOL * E0;
    for (size_t s = 0; s < T; s++) c->act_at[s] = -1;

    if (E0 > 0) {
        rc = corr_all(c);
        if (rc < 0) goto fail;
        for (size_t s = 0; s < T; s++) c->score[s] = score_at(c, (long)s);
        tree_build(c);
        const double target_e = p->target_rms * p->target_rms * (double)m * (double)n;
        size_t max_steps = 4 * (p->max_atoms ? p->max_atoms : T) + 16;
        for (size_t it = 0; it < max_steps; it++) {
            if (c->E <= target_e) break;
            if (p->max_atoms && c->nlive >= p->max_atoms) break;
            rc = step(c);
            if (rc < 0) goto fail;
            if (rc == 0) break;
        }
    }

    /* output: the live activations in time order, per signal those with bases */
    size_t nl = c->nlive;
    for (size_t j = 0; j < m; j++) {
        atoms[j] = calloc(nl ? nl : 1, sizeof **atoms); /* calloc: padding bytes are zero */
        if (!atoms[j]) {
            rc = SISR_E_NOMEM;
            goto fail;
        }
    }
    for (size_t s = 0; s < T; s++) {
        long k = c->act_at[s];
        if (k < 0) continue;
        for (size_t j = 0; j < m; j++) {
            int nb = *nb_of(c, k, j);
            if (nb == 0) continue;
            sparse_atom *a = &atoms[j][natoms[j]++];
            a->t = c->at[k];
            a->nb = (uint8_t)nb;
            for (int q = 0; q < nb; q++) {
                a->basis[q] = bas_of(c, k, j)[q];
                a->w[q] = w_of(c, k, j)[q];
            }
        }
    }
    if (residual) {
        /* exactly S - sisri_sparse_reconstruct(atoms), as the decoder will see it */
        for (size_t j = 0; j < m; j++) {
            double *rj = residual + j * n;
            sisri_sparse_reconstruct(d, atoms[j], natoms[j], rj, n);
            for (size_t u = 0; u < n; u++) rj[u] = S[j * n + u] - rj[u];
        }
    }
    ctx_free(c);
    return SISR_OK;

fail:
    for (size_t j = 0; j < m; j++) {
        free(atoms[j]);
        atoms[j] = NULL;
        natoms[j] = 0;
    }
    ctx_free(c);
    return rc;
}
