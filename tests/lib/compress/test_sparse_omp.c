/*
 * test_sparse_omp.c - coherent non-negative batch OMP (lib/compress/sparse_omp.h).
 *
 *   exact recovery    signals built by sisri_sparse_reconstruct from well-separated non-negative
 *                     activations of a random normalised dictionary come back with the same
 *                     times and bases and a residual RMS < 1e-6
 *   weights           never negative (nor zero: dropped bases are removed), indices in range
 *   residual          equals S - sisri_sparse_reconstruct(atoms)
 *   monotone          residual energy does not grow as max_atoms goes 1, 2, 4, ...
 *   batch             the m signals share their activation times (and the budget)
 *   K                 at most K bases per activation, and K is actually used
 *   determinism       two runs are bit-identical (memcmp)
 *   brute force       each step's pick (from FFT correlations updated locally) is the best
 *                     pick of a slow full recomputation, and the local refits leave the whole
 *                     support at the NNLS optimum (KKT conditions)
 *   parameters        invalid arguments are rejected
 *   L1 cost (mu1)     with mu1 > 0, J = |S - recon|^2 + mu1 |a|_1 is non-increasing as the
 *                     budget grows and below |S|^2 (so |a|_1 <= |S|^2 / mu1); the output
 *                     satisfies the lasso KKT conditions on its support (short chains); a
 *                     huge mu1 gives no atoms; a negative or non-finite mu1 is rejected; and
 *                     on a case where the plain greedy (mu1 = 0) runs to weights ~1e4 with
 *                     near-cancelling atoms, mu1 > 0 gives a lower J and smaller weights.
 *                     (mu1 = 0 is the plain greedy: every test above runs with it, unchanged.)
 *
 * `test_sparse_omp --bench` prints timings for n = 1000, 4000, 16000 (m = 3, N = 15,
 * L = 32 and 100) instead of testing.
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "sisr.h"
#include "sparse.h"
#include "sparse_omp.h"

/* ---------------------------------------------------------------- helpers */

static double rnd(uint64_t *s) /* xorshift64*, uniform in [0, 1) */
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static sparse_dict make_dict(int N, int L, uint64_t *s)
{
    sparse_dict d = {N, L, malloc(sizeof(double) * (size_t)N * (size_t)L)};
    for (int i = 0; i < N; i++) {
        double e = 0, *b = d.b + (size_t)i * (size_t)L;
        for (int u = 0; u < L; u++) {
            b[u] = rnd(s) - 0.5;
            e += b[u] * b[u];
        }
        for (int u = 0; u < L; u++) b[u] /= sqrt(e);
    }
    return d;
}

/* m signals sharing times; every signal has 1..maxnb distinct bases per time, weights in
 * [0.5, 1.5].  Times start at t0, spaced by L + gap0 + [0, gapr). */
static size_t make_sparse(const sparse_dict *d, size_t m, size_t n, long t0, int gap0, int gapr,
                          int maxnb, uint64_t *s, sparse_atom **truth, double *S)
{
    size_t cap = n / (size_t)(d->len + gap0 > 0 ? d->len + gap0 : 1) + 2, na = 0;
    for (size_t j = 0; j < m; j++) truth[j] = calloc(cap, sizeof **truth);
    for (long t = t0; t + d->len <= (long)n && na < cap; t += d->len + gap0 + (long)(rnd(s) * gapr)) {
        for (size_t j = 0; j < m; j++) {
            sparse_atom *a = &truth[j][na];
            a->t = (int32_t)t;
            a->nb = (uint8_t)(1 + (int)(rnd(s) * maxnb));
            for (int q = 0; q < a->nb; q++) {
                int b, dup;
                do {
                    b = (int)(rnd(s) * d->n);
                    dup = 0;
                    for (int r = 0; r < q; r++) dup |= a->basis[r] == b;
                } while (dup);
                a->basis[q] = (uint8_t)b;
                a->w[q] = 0.5 + rnd(s);
            }
        }
        na++;
    }
    for (size_t j = 0; j < m; j++) sisri_sparse_reconstruct(d, truth[j], na, S + j * n, n);
    return na;
}

/* Smooth random signals (random walks of random walks): dense, not from the dictionary. */
static void make_smooth(double *S, size_t m, size_t n, uint64_t *s)
{
    for (size_t j = 0; j < m; j++) {
        double v = 0, x = 0;
        for (size_t u = 0; u < n; u++) {
            v = 0.9 * v + (rnd(s) - 0.5);
            x = 0.98 * x + v;
            S[j * n + u] = x;
        }
    }
}

static void free_atoms(sparse_atom **a, size_t m)
{
    for (size_t j = 0; j < m; j++) {
        free(a[j]);
        a[j] = NULL;
    }
}

static double energy(const double *x, size_t k)
{
    double e = 0;
    for (size_t u = 0; u < k; u++) e += x[u] * x[u];
    return e;
}

/* correlation and inside-energy of basis i at t against x (length n), directly */
static void corr_energy(const sparse_dict *d, int i, long t, const double *x, size_t n,
                        double *c, double *e)
{
    *c = 0;
    *e = 0;
    const double *b = d->b + (size_t)i * (size_t)d->len;
    for (long u = 0; u < d->len; u++) {
        long k = t + u;
        if (k < 0 || k >= (long)n) continue;
        *c += x[k] * b[u];
        *e += b[u] * b[u];
    }
}

static int has_basis(const sparse_atom *a, int b)
{
    for (int q = 0; q < a->nb; q++)
        if (a->basis[q] == b) return 1;
    return 0;
}

static const sparse_atom *find_time(const sparse_atom *a, size_t na, long t)
{
    for (size_t k = 0; k < na; k++)
        if (a[k].t == t) return &a[k];
    return NULL;
}

#define MAXM 4

/* ---------------------------------------------------------------- tests */

static void test_exact(void)
{
    int ok_all = 1, times_all = 1, bases_all = 1, w_all = 1, shared_all = 1;
    double worst = 0;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        uint64_t s = 0x9E3779B97F4A7C15ULL * seed;
        sparse_dict d = make_dict(15, 32, &s);
        size_t m = 3, n = 900;
        double *S = malloc(sizeof(double) * m * n), *R = malloc(sizeof(double) * m * n);
        sparse_atom *truth[MAXM], *got[MAXM];
        size_t ng[MAXM];
        size_t na = make_sparse(&d, m, n, 7, 8, 30, 3, &s, truth, S);
        sparse_omp_params p = {4, 0, 1e-9, 0};
        int rc = sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R);
        ok_all &= rc == SISR_OK;
        double rms = rc == SISR_OK ? sqrt(energy(R, m * n) / (double)(m * n)) : 1;
        if (rms > worst) worst = rms;
        for (size_t j = 0; rc == SISR_OK && j < m; j++) {
            times_all &= ng[j] == na;
            shared_all &= ng[j] == ng[0];
            for (size_t k = 0; k < na && k < ng[j]; k++) {
                const sparse_atom *a = &got[j][k], *b = &truth[j][k];
                times_all &= a->t == b->t;
                shared_all &= a->t == got[0][k].t;
                bases_all &= a->nb == b->nb;
                for (int q = 0; q < b->nb; q++) {
                    bases_all &= has_basis(a, b->basis[q]);
                    for (int r = 0; r < a->nb; r++)
                        if (a->basis[r] == b->basis[q]) w_all &= fabs(a->w[r] - b->w[q]) < 1e-6;
                }
            }
        }
        if (rc == SISR_OK) free_atoms(got, m);
        free_atoms(truth, m);
        free(S);
        free(R);
        free(d.b);
    }
    CHECK(ok_all, "exact: sisri_sparse_omp_batch returns SISR_OK");
    CHECKF(worst < 1e-6, "exact: residual RMS %.3g < 1e-6", worst);
    CHECK(times_all, "exact: same activation times");
    CHECK(bases_all, "exact: same bases at every time");
    CHECK(w_all, "exact: weights within 1e-6");
    CHECK(shared_all, "exact: the three signals report the same times");
}

/* An activation overhanging each end of a single signal is recovered too. */
static void test_overhang(void)
{
    uint64_t s = 77;
    sparse_dict d = make_dict(8, 24, &s);
    size_t n = 200;
    sparse_atom truth[3] = {{.t = -10, .nb = 1, .basis = {3}, .w = {1.3}},
                            {.t = 80, .nb = 2, .basis = {1, 5}, .w = {0.9, 1.1}},
                            {.t = 190, .nb = 1, .basis = {6}, .w = {1.2}}};
    double S[200], R[200];
    sisri_sparse_reconstruct(&d, truth, 3, S, n);
    sparse_atom *got[1];
    size_t ng[1];
    sparse_omp_params p = {4, 0, 1e-9, 0};
    int rc = sisri_sparse_omp_batch(&d, S, 1, n, &p, got, ng, R);
    int same = rc == SISR_OK && ng[0] == 3;
    for (size_t k = 0; same && k < 3; k++) {
        same &= got[0][k].t == truth[k].t && got[0][k].nb == truth[k].nb;
        for (int q = 0; same && q < truth[k].nb; q++) same &= has_basis(&got[0][k], truth[k].basis[q]);
    }
    CHECK(same, "overhang: atoms overhanging both ends recovered (t = -10, 80, 190)");
    CHECK(rc == SISR_OK && sqrt(energy(R, n) / (double)n) < 1e-6, "overhang: residual RMS < 1e-6");
    if (rc == SISR_OK) free_atoms(got, 1);
    free(d.b);
}

/* Weights, indices, order, residual, K and batch sharing on dense smooth signals. */
static void test_properties(void)
{
    uint64_t s = 12345;
    sparse_dict d = make_dict(15, 32, &s);
    size_t m = 3, n = 1500;
    double *S = malloc(sizeof(double) * m * n), *R = malloc(sizeof(double) * m * n);
    double *rec = malloc(sizeof(double) * n);
    make_smooth(S, m, n, &s);
    int wpos = 1, idx = 1, sorted = 1, resid = 1, kok = 1, kused = 1, shared = 1, ok = 1;
    double rdiff = 0;
    for (int K = 1; K <= SPARSE_MAX_K; K++) {
        sparse_atom *got[MAXM];
        size_t ng[MAXM];
        sparse_omp_params p = {K, 60, 0, 0};
        int rc = sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R);
        if (rc != SISR_OK) {
            ok = 0;
            continue;
        }
        int maxnb = 0;
        /* the group's times: union over the signals */
        long *tim = malloc(sizeof(long) * (m * 60 + 1));
        size_t nt = 0;
        for (size_t j = 0; j < m; j++) {
            for (size_t k = 0; k < ng[j]; k++) {
                const sparse_atom *a = &got[j][k];
                if (a->nb > maxnb) maxnb = a->nb;
                kok &= a->nb >= 1 && a->nb <= K;
                idx &= a->t >= -(d.len - 1) && a->t < (long)n;
                if (k) sorted &= a->t > got[j][k - 1].t;
                for (int q = 0; q < a->nb; q++) {
                    wpos &= a->w[q] > 0 && isfinite(a->w[q]);
                    idx &= a->basis[q] < d.n;
                    for (int r = 0; r < q; r++) idx &= a->basis[r] != a->basis[q];
                }
                size_t u = 0;
                while (u < nt && tim[u] != a->t) u++;
                if (u == nt) tim[nt++] = a->t;
            }
            sisri_sparse_reconstruct(&d, got[j], ng[j], rec, n);
            for (size_t u = 0; u < n; u++) {
                double e = fabs(R[j * n + u] - (S[j * n + u] - rec[u]));
                if (e > rdiff) rdiff = e;
            }
        }
        /* independent per-signal pursuit would give up to m * 60 distinct times */
        shared &= nt <= 60 && nt >= 30;
        kused &= maxnb == K;
        free(tim);
        free_atoms(got, m);
    }
    resid = rdiff <= 1e-9;
    CHECK(ok, "dense: sisri_sparse_omp_batch returns SISR_OK for K = 1..4");
    CHECK(wpos, "dense: every weight is positive (never negative)");
    CHECK(idx, "dense: times and basis indices in range, no basis twice in an activation");
    CHECK(sorted, "dense: atoms sorted by time");
    CHECKF(resid, "dense: residual equals S - sisri_sparse_reconstruct(atoms) (max diff %.2g)", rdiff);
    CHECK(kok, "dense: at most K bases per activation (K = 1..4)");
    CHECK(kused, "dense: some activation uses all K bases (K = 1..4)");
    CHECK(shared, "batch: the group's distinct times stay within the budget of 60");
    free(S);
    free(R);
    free(rec);
    free(d.b);
}

static void test_monotone(void)
{
    uint64_t s = 999;
    sparse_dict d = make_dict(15, 32, &s);
    size_t m = 3, n = 1200;
    double *S = malloc(sizeof(double) * m * n), *R = malloc(sizeof(double) * m * n);
    make_smooth(S, m, n, &s);
    double prev = energy(S, m * n);
    int mono = 1, ok = 1, strict = 0;
    for (size_t a = 1; a <= 128; a *= 2) {
        sparse_atom *got[MAXM];
        size_t ng[MAXM];
        sparse_omp_params p = {4, a, 0, 0};
        if (sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R) != SISR_OK) {
            ok = 0;
            break;
        }
        double e = energy(R, m * n);
        mono &= e <= prev * (1 + 1e-12);
        strict += e < prev;
        prev = e;
        free_atoms(got, m);
    }
    CHECK(ok && mono, "monotone: residual energy non-increasing for max_atoms 1, 2, 4, ..., 128");
    CHECK(strict == 8, "monotone: and strictly decreasing on a dense signal");
    free(S);
    free(R);
    free(d.b);
}

/* Batch: a time strong in one signal only is still shared by all (if it helps them), and
 * all signals' times come from one set whose size is the budget. */
static void test_batch(void)
{
    uint64_t s = 4242;
    sparse_dict d = make_dict(10, 20, &s);
    size_t m = 3, n = 300;
    double *S = calloc(m * n, sizeof(double));
    /* signal j carries activations at times 30 + 90 j (only there), plus a common one at 150 */
    sparse_atom at[2];
    for (size_t j = 0; j < m; j++) {
        memset(at, 0, sizeof at);
        at[0].t = (int32_t)(30 + 90 * (long)j);
        at[0].nb = 1;
        at[0].basis[0] = (uint8_t)j;
        at[0].w[0] = 1.0 + 0.5 * (double)j;
        at[1].t = 150 + 7;
        at[1].nb = 1;
        at[1].basis[0] = 7;
        at[1].w[0] = 3.0;
        sisri_sparse_reconstruct(&d, at, 2, S + j * n, n);
    }
    sparse_atom *got[MAXM];
    size_t ng[MAXM];
    sparse_omp_params p = {4, 1, 0, 0};
    int rc = sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, NULL);
    int one = rc == SISR_OK;
    for (size_t j = 0; one && j < m; j++) one &= ng[j] == 1 && got[j][0].t == 157;
    CHECK(one, "batch: with a budget of 1 every signal gets the common time 157");
    if (rc == SISR_OK) free_atoms(got, m);
    free(S);
    free(d.b);
}

static void test_determinism(void)
{
    uint64_t s = 31337;
    sparse_dict d = make_dict(15, 100, &s);
    size_t m = 3, n = 2000;
    double *S = malloc(sizeof(double) * m * n);
    double *R1 = malloc(sizeof(double) * m * n), *R2 = malloc(sizeof(double) * m * n);
    make_smooth(S, m, n, &s);
    sparse_atom *g1[MAXM], *g2[MAXM];
    size_t n1[MAXM], n2[MAXM];
    sparse_omp_params p = {4, 80, 0, 0};
    int rc1 = sisri_sparse_omp_batch(&d, S, m, n, &p, g1, n1, R1);
    int rc2 = sisri_sparse_omp_batch(&d, S, m, n, &p, g2, n2, R2);
    int same = rc1 == SISR_OK && rc2 == SISR_OK && memcmp(n1, n2, sizeof(size_t) * m) == 0 &&
               memcmp(R1, R2, sizeof(double) * m * n) == 0;
    for (size_t j = 0; same && j < m; j++) same &= memcmp(g1[j], g2[j], n1[j] * sizeof **g1) == 0;
    CHECK(same, "determinism: two runs give identical atoms and residuals (memcmp)");
    if (rc1 == SISR_OK) free_atoms(g1, m);
    if (rc2 == SISR_OK) free_atoms(g2, m);
    free(S);
    free(R1);
    free(R2);
    free(d.b);
}

/* The run with budget k + 1 continues the run with budget k by one greedy step (when that
 * step removes no activation).  A slow reference recomputes every correlation of the budget-k
 * residual at every shift directly, and the new time must be its best (up to rounding), with
 * each signal's best basis there among the new activation's bases. */
static void test_brute_force(void)
{
    uint64_t s = 2024;
    sparse_dict d = make_dict(6, 12, &s);
    size_t m = 2, n = 150;
    double *S = malloc(sizeof(double) * m * n), *R = malloc(sizeof(double) * m * n);
    make_smooth(S, m, n, &s);
    const long L = d.len, T = (long)n + L - 1;
    double *score = malloc(sizeof(double) * (size_t)T);
    int *bestb = malloc(sizeof(int) * (size_t)T * m);
    sparse_atom *prev[MAXM] = {NULL}, *cur[MAXM];
    size_t nprev[MAXM] = {0}, ncur[MAXM];
    memcpy(R, S, sizeof(double) * m * n);
    int compared = 0, overlaps = 0, pick_ok = 1, basis_ok = 1, ok = 1, kkt_ok = 1;
    double kkt_worst = 0;
    for (size_t k = 0; k < 14; k++) {
        /* brute-force scores from the budget-k residual R */
        for (long sh = 0; sh < T; sh++) {
            long t = sh - (L - 1);
            int taken = 0;
            for (size_t j = 0; j < m; j++) taken |= find_time(prev[j], nprev[j], t) != NULL;
            score[sh] = taken ? -1 : 0;
            for (size_t j = 0; j < m; j++) {
                double best = 0;
                bestb[sh * (long)m + (long)j] = -1;
                for (int i = 0; !taken && i < d.n; i++) {
                    double c, e;
                    corr_energy(&d, i, t, R + j * n, n, &c, &e);
                    if (c > 0 && e > 1e-20 && c * c / e > best) {
                        best = c * c / e;
                        bestb[sh * (long)m + (long)j] = i;
                    }
                }
                if (!taken) score[sh] += best;
            }
        }
        double smax = 0;
        for (long sh = 0; sh < T; sh++)
            if (score[sh] > smax) smax = score[sh];

        sparse_omp_params p = {3, k + 1, 0, 0};
        if (sisri_sparse_omp_batch(&d, S, m, n, &p, cur, ncur, R) != SISR_OK) {
            ok = 0;
            break;
        }
        /* times new in this run, and times of the previous run that disappeared */
        long newt = 0;
        int nnew = 0, gone = 0;
        for (size_t j = 0; j < m; j++) {
            for (size_t a = 0; a < ncur[j]; a++) {
                int old = 0;
                for (size_t jj = 0; jj < m; jj++) old |= find_time(prev[jj], nprev[jj], cur[j][a].t) != NULL;
                if (!old && (nnew == 0 || cur[j][a].t != newt)) {
                    if (nnew == 0) newt = cur[j][a].t;
                    nnew += cur[j][a].t != newt || nnew == 0;
                }
            }
            for (size_t a = 0; a < nprev[j]; a++) {
                int still = 0;
                for (size_t jj = 0; jj < m; jj++) still |= find_time(cur[jj], ncur[jj], prev[j][a].t) != NULL;
                gone += !still;
            }
        }
        if (nnew == 1 && gone == 0) {
            long sh = newt + L - 1;
            compared++;
            pick_ok &= score[sh] >= smax * (1 - 1e-9);
            for (size_t j = 0; j < m; j++) {
                int b = bestb[sh * (long)m + (long)j];
                const sparse_atom *a = find_time(cur[j], ncur[j], newt);
                if (b >= 0) basis_ok &= a != NULL && has_basis(a, b);
            }
        }
        /* KKT of the full-support NNLS: zero gradient on every atom.  With at most 8
         * activations the chains of overlapping atoms are shorter than the refit window
         * (4 activations each side), so the local refits must equal a global one; beyond,
         * the window cut makes them approximate. */
        if (k == 7)
            for (size_t j = 0; j < m; j++)
                for (size_t a = 1; a < ncur[j]; a++) overlaps += cur[j][a].t - cur[j][a - 1].t < L;
        for (size_t j = 0; j < m; j++)
            for (size_t a = 0; a < ncur[j]; a++)
                for (int q = 0; q < cur[j][a].nb; q++) {
                    double c, e;
                    corr_energy(&d, cur[j][a].basis[q], cur[j][a].t, R + j * n, n, &c, &e);
                    double g = fabs(c) / sqrt(energy(S + j * n, n));
                    if (k < 8 && g > kkt_worst) kkt_worst = g;
                }
        free_atoms(prev, m);
        memcpy(prev, cur, sizeof cur);
        memcpy(nprev, ncur, sizeof ncur);
    }
    kkt_ok = kkt_worst < 1e-9 && overlaps >= 3;
    CHECK(ok, "brute force: runs succeed");
    CHECKF(compared >= 8, "brute force: %d steps compared", compared);
    CHECK(pick_ok, "brute force: every step picks the best time of a full recomputation");
    CHECK(basis_ok, "brute force: each signal's best basis at that time is taken");
    CHECKF(kkt_ok, "brute force: local refits reach the full NNLS optimum (KKT, worst %.2g, %d overlaps)",
           kkt_worst, overlaps);
    free_atoms(prev, m);
    free(score);
    free(bestb);
    free(S);
    free(R);
    free(d.b);
}

/* A signal shorter than the bases: every atom overhangs both ends. */
static void test_short(void)
{
    uint64_t s = 8;
    sparse_dict d = make_dict(5, 32, &s);
    size_t m = 2, n = 10;
    double S[20], R[20], rec[10];
    for (int k = 0; k < 20; k++) S[k] = rnd(&s) - 0.3;
    sparse_atom *got[2];
    size_t ng[2];
    sparse_omp_params p = {2, 3, 0, 0};
    int rc = sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R);
    int ok = rc == SISR_OK && ng[0] + ng[1] > 0 && energy(R, 20) < energy(S, 20);
    for (size_t j = 0; ok && j < m; j++) {
        sisri_sparse_reconstruct(&d, got[j], ng[j], rec, n);
        for (size_t u = 0; u < n; u++) ok &= fabs(R[j * n + u] - (S[j * n + u] - rec[u])) <= 1e-12;
        for (size_t k = 0; k < ng[j]; k++) ok &= got[j][k].t > -32 && got[j][k].t < 10 && got[j][k].w[0] > 0;
    }
    CHECK(ok, "short: n = 10 < L = 32 works (overhang at both ends), residual consistent");
    if (rc == SISR_OK) free_atoms(got, m);
    free(d.b);
}

static void test_params(void)
{
    uint64_t s = 5;
    sparse_dict d = make_dict(4, 8, &s);
    double S[50] = {1.0};
    sparse_atom *got[1];
    size_t ng[1];
    sparse_omp_params p = {0, 0, 0, 0};
    CHECK(sisri_sparse_omp_batch(&d, S, 1, 50, &p, got, ng, NULL) == SISR_E_PARAM, "params: K = 0 rejected");
    p.K = SPARSE_MAX_K + 1;
    CHECK(sisri_sparse_omp_batch(&d, S, 1, 50, &p, got, ng, NULL) == SISR_E_PARAM, "params: K > SPARSE_MAX_K rejected");
    p.K = 2;
    p.target_rms = NAN;
    CHECK(sisri_sparse_omp_batch(&d, S, 1, 50, &p, got, ng, NULL) == SISR_E_PARAM, "params: NaN target rejected");
    p.target_rms = 0;
    CHECK(sisri_sparse_omp_batch(NULL, S, 1, 50, &p, got, ng, NULL) == SISR_E_PARAM, "params: NULL dictionary rejected");
    S[3] = INFINITY;
    CHECK(sisri_sparse_omp_batch(&d, S, 1, 50, &p, got, ng, NULL) == SISR_E_PARAM, "params: non-finite signal rejected");
    S[3] = 0;
    double Z[50] = {0};
    int rc = sisri_sparse_omp_batch(&d, Z, 1, 50, &p, got, ng, NULL);
    CHECK(rc == SISR_OK && ng[0] == 0, "params: a zero signal gives no atoms");
    if (rc == SISR_OK) free(got[0]);
    free(d.b);
}

/* J = |S - recon|^2 + mu1 sum w, from the residual R; *l1 and *wmax of the atoms. */
static double l1_objective(sparse_atom **got, const size_t *ng, size_t m, const double *R,
                           size_t n, double mu1, double *l1, double *wmax)
{
    double a1 = 0, wm = 0;
    for (size_t j = 0; j < m; j++)
        for (size_t k = 0; k < ng[j]; k++)
            for (int q = 0; q < got[j][k].nb; q++) {
                a1 += got[j][k].w[q];
                if (got[j][k].w[q] > wm) wm = got[j][k].w[q];
            }
    if (l1) *l1 = a1;
    if (wmax) *wmax = wm;
    return energy(R, m * n) + mu1 * a1;
}

static void test_l1(void)
{
    /* budgets: J non-increasing, below |S|^2; KKT of the lasso on short chains */
    uint64_t s = 2024;
    sparse_dict d = make_dict(6, 12, &s);
    size_t m = 2, n = 150;
    double *S = malloc(sizeof(double) * m * n), *R = malloc(sizeof(double) * m * n);
    make_smooth(S, m, n, &s);
    const double mu1 = 2.0, E0 = energy(S, m * n);
    double prev = E0, kkt_worst = 0;
    int ok = 1, mono = 1, bound = 1, pos = 1, strict = 0;
    for (size_t k = 1; k <= 64; k *= 2) {
        sparse_atom *got[MAXM];
        size_t ng[MAXM];
        sparse_omp_params p = {.K = 3, .max_atoms = k, .mu1 = mu1};
        if (sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R) != SISR_OK) {
            ok = 0;
            break;
        }
        double l1, J = l1_objective(got, ng, m, R, n, mu1, &l1, NULL);
        mono &= J <= prev * (1 + 1e-12);
        strict += J < prev;
        bound &= J <= E0 && l1 <= E0 / mu1;
        prev = J;
        for (size_t j = 0; j < m; j++)
            for (size_t a = 0; a < ng[j]; a++)
                for (int q = 0; q < got[j][a].nb; q++) {
                    pos &= got[j][a].w[q] > 0;
                    if (k > 8) continue;
                    /* d/dw (|r|^2 + mu1 w) = -2 c + mu1 = 0 for a weight > 0 */
                    double c, e;
                    corr_energy(&d, got[j][a].basis[q], got[j][a].t, R + j * n, n, &c, &e);
                    double g = fabs(2 * c - mu1) / sqrt(energy(S + j * n, n));
                    if (g > kkt_worst) kkt_worst = g;
                }
        free_atoms(got, m);
    }
    CHECK(ok, "L1: runs with mu1 = 2 succeed");
    CHECKF(mono && strict >= 5, "L1: |S - recon|^2 + mu1 |a|_1 non-increasing for max_atoms 1, "
           "2, 4, ..., 64 (%d strict decreases, last %.6g of %.6g)", strict, prev, E0);
    CHECK(bound, "L1: J <= |S|^2, hence |a|_1 <= |S|^2 / mu1");
    CHECK(pos, "L1: every weight positive");
    CHECKF(kkt_worst < 1e-9, "L1: the refits reach the lasso optimum on the support "
           "(KKT 2c = mu1, worst %.2g)", kkt_worst);
    /* a huge mu1: no atom pays for its weight */
    {
        sparse_atom *got[MAXM];
        size_t ng[MAXM];
        sparse_omp_params p = {.K = 2, .mu1 = 1e9};
        int rc = sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R);
        CHECK(rc == SISR_OK && ng[0] == 0 && ng[1] == 0 && energy(R, m * n) == E0,
              "L1: mu1 = 1e9 gives no atoms");
        if (rc == SISR_OK) free_atoms(got, m);
        sparse_atom *g2[1];
        size_t n2[1];
        p.mu1 = -1;
        CHECK(sisri_sparse_omp_batch(&d, S, 1, n, &p, g2, n2, NULL) == SISR_E_PARAM,
              "L1: negative mu1 rejected");
        p.mu1 = INFINITY;
        CHECK(sisri_sparse_omp_batch(&d, S, 1, n, &p, g2, n2, NULL) == SISR_E_PARAM,
              "L1: infinite mu1 rejected");
    }
    free(S);
    free(R);
    free(d.b);

    /* Smooth Hann-windowed bases, K = 1, a tiny residual target and no budget: the plain
     * greedy fits the last of the residual with near-cancelling atoms of huge weight. */
    s = 12345u * 4;
    const int N = 6, L = 24;
    sparse_dict h = {N, L, malloc(sizeof(double) * N * L)};
    for (int i = 0; i < N; i++) {
        double e = 0, f = 0.5 + 3 * rnd(&s), ph = 6.28 * rnd(&s);
        for (int u = 0; u < L; u++) {
            double w = 0.5 - 0.5 * cos(6.283 * (u + 0.5) / L);
            h.b[i * L + u] = w * sin(6.283 * f * u / L + ph);
            e += h.b[i * L + u] * h.b[i * L + u];
        }
        for (int u = 0; u < L; u++) h.b[i * L + u] /= sqrt(e);
    }
    n = 400;
    S = malloc(sizeof(double) * n);
    R = malloc(sizeof(double) * n);
    make_smooth(S, 1, n, &s);
    double Es = energy(S, n);
    sparse_atom *g0[1], *g1[1];
    size_t n0[1], n1[1];
    sparse_omp_params p0 = {.K = 1, .target_rms = 1e-3 * sqrt(Es / (double)n)};
    sparse_omp_params p1 = p0;
    p1.mu1 = 0.5;
    int rc0 = sisri_sparse_omp_batch(&h, S, 1, n, &p0, g0, n0, R);
    double l1a, w0, J0 = rc0 == SISR_OK ? l1_objective(g0, n0, 1, R, n, 0.5, &l1a, &w0) : 0;
    int rc1 = sisri_sparse_omp_batch(&h, S, 1, n, &p1, g1, n1, R);
    double l1b, w1, J1 = rc1 == SISR_OK ? l1_objective(g1, n1, 1, R, n, 0.5, &l1b, &w1) : 0;
    printf("    L1: smooth case, signal RMS %.3g: mu1 = 0: %zu atoms, |a|_1 %.4g, max weight %.3g,"
           " J(0.5) %.6g; mu1 = 0.5: %zu atoms, |a|_1 %.4g, max weight %.3g, J(0.5) %.6g\n",
           sqrt(Es / (double)n), n0[0], l1a, w0, J0, n1[0], l1b, w1, J1);
    CHECKF(rc0 == SISR_OK && rc1 == SISR_OK && J1 < J0 && w1 < 0.1 * w0,
           "L1: with mu1 = 0.5 J is lower (%.6g < %.6g) and the largest weight far smaller "
           "(%.3g vs %.3g) than with the plain greedy", J1, J0, w1, w0);
    if (rc0 == SISR_OK) free_atoms(g0, 1);
    if (rc1 == SISR_OK) free_atoms(g1, 1);
    free(S);
    free(R);
    free(h.b);
}

/* ---------------------------------------------------------------- benchmark */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bench(void)
{
    const int Ls[2] = {32, 100};
    const size_t ns[3] = {1000, 4000, 16000};
    const size_t m = 3;
    printf("bench: m = 3, N = 15, K = 4; activations every L/2..L samples (overlapping), noise 0.01,\n"
           "       target_rms 0.02; times are the best of 3 runs\n");
    printf("%5s %7s %8s %8s %10s %10s %12s\n", "L", "n", "atoms", "rms", "truth", "seconds", "us/sample");
    for (int li = 0; li < 2; li++) {
        uint64_t s = 100 + (uint64_t)li;
        sparse_dict d = make_dict(15, Ls[li], &s);
        for (int ni = 0; ni < 3; ni++) {
            size_t n = ns[ni];
            double *S = malloc(sizeof(double) * m * n), *R = malloc(sizeof(double) * m * n);
            sparse_atom *truth[MAXM], *got[MAXM];
            size_t ng[MAXM];
            size_t na = make_sparse(&d, m, n, 0, -Ls[li] / 2, Ls[li] / 2, 3, &s, truth, S);
            for (size_t k = 0; k < m * n; k++) S[k] += 0.01 * (rnd(&s) - 0.5) * 3.4641;
            sparse_omp_params p = {4, 0, 0.02, 0};
            double best = 1e30;
            for (int rep = 0; rep < 3; rep++) {
                double t0 = now();
                int rc = sisri_sparse_omp_batch(&d, S, m, n, &p, got, ng, R);
                double el = now() - t0;
                if (rc != SISR_OK) {
                    printf("bench: error %d\n", rc);
                    return 1;
                }
                if (el < best) best = el;
                if (rep < 2) free_atoms(got, m);
            }
            printf("%5d %7zu %8zu %8.4f %10zu %10.4f %12.2f\n", Ls[li], n, ng[0],
                   sqrt(energy(R, m * n) / (double)(m * n)), na, best, 1e6 * best / (double)n);
            free_atoms(got, m);
            free_atoms(truth, m);
            free(S);
            free(R);
        }
        free(d.b);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--bench") == 0) return bench();
    test_exact();
    test_overhang();
    test_properties();
    test_monotone();
    test_batch();
    test_determinism();
    test_brute_force();
    test_short();
    test_params();
    test_l1();
    return check_done();
}
