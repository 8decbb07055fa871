/*
 * test_sparse_learn.c - the dictionary learning of lib/dictbuilder/sparse_learn.h (basis update by
 * Split Bregman, objective of Eq. 4, normalisation, alternation).  The basis update is tested
 * with fixed, known activations, independently of the OMP activation solver:
 *
 *   gram        A^T A and A^T s built from the activations equal the products of an
 *               explicitly built A (negative times, overhang at both ends, unsorted atoms,
 *               a basis twice in one atom, several groups)                           (f)
 *   ustep       the u-step solves (A^T A + lambda/2 I) u = A^T s + lambda/2 F^H (d - p):
 *               relative residual < 1e-8 with the explicit A; at the first iteration the
 *               right-hand side is known independently (d = F b, p = 0: F^H d = b)    (b)
 *   recover     noise-free signals from a known dictionary and known activations: the
 *               update from a perturbed dictionary recovers it when mu2 is tiny        (a)
 *   monotone    fidelity + mu2 |F b|_1 along the Bregman iterations does not increase
 *               (beyond 1e-9 relative), and Eq. 4 after the update <= before           (c)
 *   normalise   unit norms, reconstruction unchanged to 1e-9, zero bases handled       (d)
 *   determinism two runs of the basis update and of sisri_sparse_learn are bit-identical     (e)
 *   objective   Eq. 4 equals a direct sum (explicit A, naive DFT) for P = 2^k > L, P = L,
 *               odd P and the paper's P = signal length
 *   optimal     the basis update reaches the minimum of |s - Ab|^2 + mu2 |F b|_1 found by
 *               FISTA (P = L: closed-form prox), for two values of lambda
 *   learn       the alternation with a small matching-pursuit solver of this file:
 *               reports, interruption, returned activations consistent with the returned
 *               dictionary, determinism
 *   balance     the Eq. 4-optimal amplitude normalisation: reconstruction kept, Eq. 4 not
 *               raised, every scale a minimum, mu1 = 0 and zero bases
 *   omp         (g) 12 alternations with sisri_sparse_omp_batch (mu1 passed) on 6 signals x 600
 *               samples from a random dictionary (N 6, L 24, K 2, noise), with a tight
 *               activation budget and with none: Eq. 4 is non-increasing over every stage
 *               (relative slack 1e-12), the objective per iteration is printed from the
 *               report callback, and (no budget) the returned unit-norm dictionary
 *               reconstructs the signals with an RMS residual < 10 % of theirs
 *   timing      one basis update at N = 15, L = 100, 10 signals x 2000 samples (printed)
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "sisr.h"
#include "sparse.h"
#include "sparse_learn.h"

/* ------------------------------------------------------------------ helpers */

static uint64_t rnd(uint64_t *s) /* splitmix64 */
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}
static double rnd_unit(uint64_t *s) { return (double)(rnd(s) >> 11) * (1.0 / 9007199254740992.0); }
static int rnd_below(uint64_t *s, int n) { return (int)(rnd(s) % (uint64_t)n); }

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Smooth bases (a few low-frequency sinusoids under a Hann window), unit norm. */
static void make_dict(sparse_dict *d, int n, int len, uint64_t *s)
{
    d->n = n;
    d->len = len;
    d->b = xmalloc((size_t)n * (size_t)len * sizeof *d->b);
    for (int i = 0; i < n; i++) {
        double *b = d->b + (size_t)i * (size_t)len, nn = 0.0;
        double f1 = 0.5 + 3.0 * rnd_unit(s), f2 = 1.0 + 5.0 * rnd_unit(s);
        double p1 = 6.283 * rnd_unit(s), p2 = 6.283 * rnd_unit(s), a2 = rnd_unit(s);
        for (int t = 0; t < len; t++) {
            double x = (double)t / (double)len;
            double win = 0.5 - 0.5 * cos(6.283185307179586 * (t + 0.5) / len);
            b[t] = win * (sin(6.283 * f1 * x + p1) + a2 * sin(6.283 * f2 * x + p2));
            nn += b[t] * b[t];
        }
        for (int t = 0; t < len; t++) b[t] /= sqrt(nn);
    }
}

/* Activations of one signal: times every `gap` samples on average (jittered, from -(len-1)
 * to n-1), each with 1..K distinct bases and weights in [wlo, whi], sorted by time. */
static size_t make_atoms(sparse_atom **out, size_t n, int nbasis, int len, int K, int gap,
                         double wlo, double whi, uint64_t *s)
{
    size_t cap = (n + (size_t)len) / (size_t)(gap / 2 > 0 ? gap / 2 : 1) + 4, na = 0;
    sparse_atom *a = xmalloc(cap * sizeof *a);
    long t = -(long)len + 1 + rnd_below(s, gap);
    while (t < (long)n && na < cap) {
        sparse_atom *x = &a[na++];
        memset(x, 0, sizeof *x);
        x->t = (int32_t)t;
        x->nb = (uint8_t)(1 + rnd_below(s, K < nbasis ? K : nbasis)); /* distinct bases */
        for (int q = 0; q < x->nb; q++) {
            int bi, dup;
            do {
                bi = rnd_below(s, nbasis);
                dup = 0;
                for (int r = 0; r < q; r++) dup |= x->basis[r] == bi;
            } while (dup);
            x->basis[q] = (uint8_t)bi;
            x->w[q] = wlo + (whi - wlo) * rnd_unit(s);
        }
        t += gap / 2 + rnd_below(s, gap);
    }
    *out = a;
    return na;
}

/* A synthetic problem: ngroups groups of m signals of n samples, reconstructed from the
 * dictionary `truth` and random activations, plus uniform noise of amplitude `noise`. */
typedef struct {
    size_t ng, nsig;
    sparse_group g[4];
    double *s[4];
    sparse_atom **atoms;
    size_t *natoms;
} problem;

/* As make_problem; with `shared`, the signals of a group have their activations at the
 * times of the group's first signal (own bases and weights), as coherent batch OMP models. */
static void make_problem_shared(problem *pb, const sparse_dict *truth, size_t ng, size_t m,
                                size_t n, int K, int gap, double wlo, double whi, double noise,
                                int shared, uint64_t *s)
{
    memset(pb, 0, sizeof *pb);
    pb->ng = ng;
    pb->nsig = ng * m;
    pb->atoms = xmalloc(pb->nsig * sizeof *pb->atoms);
    pb->natoms = xmalloc(pb->nsig * sizeof *pb->natoms);
    for (size_t k = 0; k < ng; k++) {
        pb->s[k] = xmalloc(m * n * sizeof(double));
        pb->g[k].s = pb->s[k];
        pb->g[k].m = m;
        pb->g[k].n = n;
        for (size_t j = 0; j < m; j++) {
            size_t sj = k * m + j;
            pb->natoms[sj] = make_atoms(&pb->atoms[sj], n, truth->n, truth->len, K, gap, wlo,
                                        whi, s);
            if (shared && j > 0) {
                size_t first = k * m, na = pb->natoms[first];
                if (pb->natoms[sj] < na) na = pb->natoms[sj];
                for (size_t a = 0; a < na; a++) pb->atoms[sj][a].t = pb->atoms[first][a].t;
                pb->natoms[sj] = na;
            }
            double *x = pb->s[k] + j * n;
            sisri_sparse_reconstruct(truth, pb->atoms[sj], pb->natoms[sj], x, n);
            for (size_t t = 0; t < n; t++) x[t] += noise * (2.0 * rnd_unit(s) - 1.0);
        }
    }
}

static void make_problem(problem *pb, const sparse_dict *truth, size_t ng, size_t m, size_t n,
                         int K, int gap, double wlo, double whi, double noise, uint64_t *s)
{
    make_problem_shared(pb, truth, ng, m, n, K, gap, wlo, whi, noise, 0, s);
}

static void free_problem(problem *pb)
{
    for (size_t j = 0; j < pb->nsig; j++) free(pb->atoms[j]);
    free(pb->atoms);
    free(pb->natoms);
    for (size_t k = 0; k < pb->ng; k++) free(pb->s[k]);
}

#define CATOMS(pb) ((const sparse_atom *const *)(pb)->atoms)

static void copy_dict(sparse_dict *dst, const sparse_dict *src)
{
    size_t nl = (size_t)src->n * (size_t)src->len;
    dst->n = src->n;
    dst->len = src->len;
    dst->b = xmalloc(nl * sizeof *dst->b);
    memcpy(dst->b, src->b, nl * sizeof *dst->b);
}

/* truth + amp * uniform noise (not renormalised) */
static void perturbed_dict(sparse_dict *dst, const sparse_dict *src, double amp, uint64_t *s)
{
    copy_dict(dst, src);
    size_t nl = (size_t)src->n * (size_t)src->len;
    for (size_t i = 0; i < nl; i++) dst->b[i] += amp * (2.0 * rnd_unit(s) - 1.0);
}

/* The explicit A (rows: the concatenated signals; columns i * len + tau), the model of
 * sisri_sparse_reconstruct written out independently: entry (row of sample t of signal j,
 * column of basis i at lag tau) gets every weight of basis i at an activation at t - tau. */
static double *explicit_A(const problem *pb, int nbasis, int len, size_t *rows_out)
{
    size_t rows = 0, nl = (size_t)nbasis * (size_t)len;
    for (size_t k = 0; k < pb->ng; k++) rows += pb->g[k].m * pb->g[k].n;
    double *A = calloc(rows * nl, sizeof *A);
    if (!A) exit(2);
    size_t row0 = 0, j = 0;
    for (size_t k = 0; k < pb->ng; k++) {
        for (size_t m = 0; m < pb->g[k].m; m++, j++, row0 += pb->g[k].n) {
            for (size_t a = 0; a < pb->natoms[j]; a++) {
                const sparse_atom *x = &pb->atoms[j][a];
                for (int q = 0; q < x->nb; q++) {
                    if (x->basis[q] >= nbasis) continue;
                    for (int tau = 0; tau < len; tau++) {
                        long t = (long)x->t + tau;
                        if (t < 0 || t >= (long)pb->g[k].n) continue;
                        A[(row0 + (size_t)t) * nl + (size_t)x->basis[q] * (size_t)len +
                          (size_t)tau] += x->w[q];
                    }
                }
            }
        }
    }
    *rows_out = rows;
    return A;
}

/* A^T A and A^T s from the explicit A. */
static void explicit_normal(const problem *pb, const double *A, size_t rows, size_t nl,
                            double *AtA, double *Ats)
{
    double *svec = xmalloc(rows * sizeof *svec);
    size_t r = 0;
    for (size_t k = 0; k < pb->ng; k++)
        for (size_t i = 0; i < pb->g[k].m * pb->g[k].n; i++) svec[r++] = pb->g[k].s[i];
    for (size_t a = 0; a < nl; a++) {
        double acc = 0.0;
        for (size_t t = 0; t < rows; t++) acc += A[t * nl + a] * svec[t];
        Ats[a] = acc;
        for (size_t b = 0; b < nl; b++) {
            double g = 0.0;
            for (size_t t = 0; t < rows; t++) g += A[t * nl + a] * A[t * nl + b];
            AtA[a * nl + b] = g;
        }
    }
    free(svec);
}

static double max_abs(const double *x, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(x[i]) > m) m = fabs(x[i]);
    return m;
}

static double max_abs_diff(const double *x, const double *y, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(x[i] - y[i]) > m) m = fabs(x[i] - y[i]);
    return m;
}

static double norm2(const double *x, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++) s += x[i] * x[i];
    return sqrt(s);
}

/* ------------------------------------------------------------------ naive F and Eq. 4 */

/* |F x|_1 over all P bins of the orthonormal DFT of x (len samples, zero-padded to P),
 * summed directly: independent of FFTW and of the half-spectrum bookkeeping. */
static double naive_l1(const double *x, int len, int P)
{
    double s = 0.0;
    for (int k = 0; k < P; k++) {
        double re = 0.0, im = 0.0;
        for (int t = 0; t < len; t++) {
            double ph = -6.283185307179586 * (double)k * (double)t / (double)P;
            re += x[t] * cos(ph);
            im += x[t] * sin(ph);
        }
        s += hypot(re, im) / sqrt((double)P);
    }
    return s;
}

/* |s - A u|^2 + mu2 sum_i |F u_i|_1 with the explicit A. */
static double naive_J(const problem *pb, const double *A, size_t rows, const double *u, int N,
                      int L, int P, double mu2)
{
    size_t nl = (size_t)N * (size_t)L, r = 0;
    double f = 0.0, l1 = 0.0;
    for (size_t k = 0; k < pb->ng; k++)
        for (size_t i = 0; i < pb->g[k].m * pb->g[k].n; i++, r++) {
            double au = 0.0;
            for (size_t c = 0; c < nl; c++) au += A[r * nl + c] * u[c];
            f += (pb->g[k].s[i] - au) * (pb->g[k].s[i] - au);
        }
    (void)rows;
    for (int i = 0; i < N; i++) l1 += naive_l1(u + (size_t)i * (size_t)L, L, P);
    return f + mu2 * l1;
}

static void test_objective(void)
{
    uint64_t s = 88;
    const int N = 3, L = 12;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 2, 2, 90, 3, 15, 0.5, 3.0, 0.4, &s);
    perturbed_dict(&d, &truth, 0.3, &s);
    size_t rows;
    double *A = explicit_A(&pb, N, L, &rows);
    double l1a = 0.0;
    for (size_t j = 0; j < pb.nsig; j++)
        for (size_t a = 0; a < pb.natoms[j]; a++)
            for (int q = 0; q < pb.atoms[j][a].nb; q++) l1a += pb.atoms[j][a].w[q];
    /* P = 16 (default: next power of two), 12 (no padding), 15 (odd) and 90 (the paper's
     * padding to the signal length) */
    int pads[] = {0, 12, 15, 90}, Ps[] = {16, 12, 15, 90};
    for (int q = 0; q < 4; q++) {
        sparse_objective_terms o;
        int rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, 0.7, 1.3, pads[q], &o);
        double want = naive_J(&pb, A, rows, d.b, N, L, Ps[q], 1.3) + 0.7 * l1a;
        CHECKF(rc == SISR_OK && fabs(o.total - want) < 1e-11 * want &&
                   fabs(o.l1_a - l1a) < 1e-12 * l1a &&
                   fabs(o.total - (o.fidelity + 0.7 * o.l1_a + 1.3 * o.l1_fb)) < 1e-12 * want,
               "objective: Eq. 4 with P = %d equals the direct sum (%.12g vs %.12g)", Ps[q],
               o.total, want);
    }
    sparse_objective_terms o;
    CHECK(sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, 0.5, 0.5, 11, &o) ==
              SISR_E_PARAM,
          "objective: a padding shorter than the basis is rejected");
    free(A);
    free(d.b);
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ optimality */

/* The orthonormal full DFT (P = L) and its inverse, naive, for the prox of |F .|_1. */
static void prox_l1F(const double *v, double *out, int L, double thr)
{
    double *re = xmalloc((size_t)L * sizeof *re), *im = xmalloc((size_t)L * sizeof *im);
    double sc = 1.0 / sqrt((double)L);
    for (int k = 0; k < L; k++) {
        re[k] = im[k] = 0.0;
        for (int t = 0; t < L; t++) {
            double ph = -6.283185307179586 * (double)k * (double)t / (double)L;
            re[k] += v[t] * cos(ph) * sc;
            im[k] += v[t] * sin(ph) * sc;
        }
        double m = hypot(re[k], im[k]), f = m > thr ? (m - thr) / m : 0.0;
        re[k] *= f;
        im[k] *= f;
    }
    for (int t = 0; t < L; t++) {
        double x = 0.0;
        for (int k = 0; k < L; k++) {
            double ph = 6.283185307179586 * (double)k * (double)t / (double)L;
            x += (re[k] * cos(ph) - im[k] * sin(ph)) * sc;
        }
        out[t] = x;
    }
    free(re);
    free(im);
}

/* The basis update must minimise exactly |s - A b|^2 + mu2 |F b|_1 (not a rescaled variant
 * of it): compared with FISTA on the same objective (P = L, where the prox is closed-form),
 * with the explicit A; and lambda must only change the speed, not the answer. */
static void test_optimal(void)
{
    uint64_t s = 99;
    const int N = 3, L = 16;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 1, 2, 150, 3, 18, 1.0, 4.0, 0.3, &s);
    size_t nl = (size_t)N * L, rows;
    double *A = explicit_A(&pb, N, L, &rows);
    double *G = xmalloc(nl * nl * sizeof *G), *c = xmalloc(nl * sizeof *c);
    explicit_normal(&pb, A, rows, nl, G, c);
    const double mu2 = 4.0;
    /* FISTA from the truth; step 1 / (2 |G|) with |G| by power iteration */
    double *x = xmalloc(nl * sizeof *x), *y = xmalloc(nl * sizeof *y), *v = xmalloc(nl * sizeof *v);
    double *xn = xmalloc(nl * sizeof *xn);
    for (size_t i = 0; i < nl; i++) v[i] = 1.0;
    double lmax = 0.0;
    for (int it = 0; it < 300; it++) {
        double nn = 0.0;
        for (size_t a = 0; a < nl; a++) {
            double acc = 0.0;
            for (size_t b = 0; b < nl; b++) acc += G[a * nl + b] * v[b];
            xn[a] = acc;
            nn += acc * acc;
        }
        lmax = sqrt(nn) / norm2(v, nl);
        for (size_t a = 0; a < nl; a++) v[a] = xn[a] / sqrt(nn);
    }
    double Lg = 2.0 * lmax * 1.01, tk = 1.0;
    memcpy(x, truth.b, nl * sizeof *x);
    memcpy(y, x, nl * sizeof *y);
    for (int it = 0; it < 6000; it++) {
        for (size_t a = 0; a < nl; a++) {
            double acc = 0.0;
            for (size_t b = 0; b < nl; b++) acc += G[a * nl + b] * y[b];
            v[a] = y[a] - 2.0 * (acc - c[a]) / Lg;
        }
        for (int i = 0; i < N; i++) prox_l1F(v + i * L, xn + i * L, L, mu2 / Lg);
        double tn = 0.5 * (1.0 + sqrt(1.0 + 4.0 * tk * tk));
        for (size_t a = 0; a < nl; a++) {
            y[a] = xn[a] + (tk - 1.0) / tn * (xn[a] - x[a]);
            x[a] = xn[a];
        }
        tk = tn;
    }
    double Jf = naive_J(&pb, A, rows, x, N, L, L, mu2);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = N;
    p.len = L;
    p.mu2 = mu2;
    p.pad = L;
    p.bregman_iters = 4000;
    p.bregman_tol = 1e-13;
    double lambdas[] = {1000.0, 100.0};
    for (int q = 0; q < 2; q++) {
        p.lambda = lambdas[q];
        copy_dict(&d, &truth);
        int its = 0;
        int rc = sisri_sparse_basis_update(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p, NULL, &its);
        double Jb = naive_J(&pb, A, rows, d.b, N, L, L, mu2);
        double e = max_abs_diff(d.b, x, nl) / max_abs(x, nl);
        CHECKF(rc == SISR_OK && fabs(Jb - Jf) <= 1e-8 * Jf && e < 1e-4,
               "optimal: lambda %g: Split Bregman reaches the FISTA minimum of |s - Ab|^2 + "
               "mu2 |Fb|_1 (%.10g vs %.10g, max rel diff %.2e, %d iterations)",
               p.lambda, Jb, Jf, e, its);
        free(d.b);
    }
    free(x);
    free(y);
    free(v);
    free(xn);
    free(A);
    free(G);
    free(c);
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (g) with OMP */

typedef struct {
    int n;
    sparse_learn_report r[16];
} report_keep;

static int keep_report(void *ctx, const sparse_learn_report *r)
{
    report_keep *k = ctx;
    if (k->n < 16) k->r[k->n++] = *r;
    return 0;
}

/* Relative rise of Eq. 4 from `from` to `to` (> 0: it went up). */
static double rise(double from, double to) { return (to - from) / from; }

/* The alternation with sisri_sparse_omp_batch (passing mu1) is a descent method of Eq. 4 by
 * construction (sparse_learn.h): every stage of every alternation is checked, with a
 * relative slack of 1e-12 for rounding, and the objective of each printed from the report
 * callback.  Returns the final Eq. 4 after the last balanced normalisation (0 on failure). */
static double check_alternation(const problem *pb, const sparse_learn_params *p,
                                const char *what, sparse_dict *d, sparse_atom **got,
                                size_t *ngot, double *final_unit)
{
    report_keep k = {0};
    double t0 = now();
    int rc = sparse_learn_omp(pb->g, pb->ng, p, keep_report, &k, d, got, ngot);
    double el = now() - t0;
    if (!CHECKF(rc == SISR_OK && k.n == p->iterations,
                "omp (%s): %d alternations with sisri_sparse_omp_batch (rc %d, %.3f s)", what,
                p->iterations, rc, el))
        return 0.0;
    double worst = -1.0, worst_stage[3] = {-1.0, -1.0, -1.0}, fidchg = 0.0;
    int at = -1, kept = 0, rejected = 0;
    for (int i = 0; i < k.n; i++) {
        const sparse_learn_report *r = &k.r[i];
        printf("    omp (%s) iter %2d: Eq.4 proposed %.10g, activations %.10g (fid %.6g "
               "|a|_1 %.6g, %zu groups kept), basis %.10g%s, normalise %.10g (|a|_1 %.6g "
               "|Fb|_1 %.6g)\n",
               what, i, r->proposed.total, r->after_activations.total,
               r->after_activations.fidelity, r->after_activations.l1_a, r->groups_kept,
               r->after_basis.total, r->basis_rejected ? " (rejected)" : "",
               r->after_normalise.total, r->after_normalise.l1_a, r->after_normalise.l1_fb);
        double u0 = i ? rise(k.r[i - 1].after_normalise.total, r->after_activations.total) : -1;
        double u1 = rise(r->after_activations.total, r->after_basis.total);
        double u2 = rise(r->after_basis.total, r->after_normalise.total);
        double stage[3] = {u0, u1, u2};
        for (int q = 0; q < 3; q++) {
            if (stage[q] > worst_stage[q]) worst_stage[q] = stage[q];
            if (stage[q] > worst) {
                worst = stage[q];
                at = i;
            }
        }
        double fc = fabs(r->after_normalise.fidelity - r->after_basis.fidelity) /
                    r->after_basis.fidelity;
        if (fc > fidchg) fidchg = fc;
        kept += r->groups_kept > 0;
        rejected += r->basis_rejected;
    }
    const sparse_learn_report *last = &k.r[k.n - 1];
    printf("    omp (%s): largest relative change by stage (> 0 = rise): activation step %.3g, "
           "basis update %.3g, normalisation %.3g; %d alternations kept the previous "
           "activations of some group, %d basis updates rejected; Eq.4 of the returned "
           "unit-norm dictionary %.10g; %.3f s\n",
           what, worst_stage[0], worst_stage[1], worst_stage[2], kept, rejected,
           last->final_unit.total, el);
    CHECKF(worst <= 1e-12,
           "omp (%s): Eq. 4 non-increasing over every stage of %d alternations (%.8g -> "
           "%.8g; largest relative change %.3g, alternation %d)",
           what, p->iterations, k.r[0].after_activations.total, last->after_normalise.total,
           worst, at);
    CHECKF(last->after_normalise.total < 0.5 * k.r[0].after_activations.total,
           "omp (%s): and it decreases substantially (%.6g -> %.6g)", what,
           k.r[0].after_activations.total, last->after_normalise.total);
    CHECKF(fidchg < 1e-9, "omp (%s): the normalisation leaves the fidelity unchanged (%.2e)",
           what, fidchg);
    CHECKF(last->last && !k.r[0].last, "omp (%s): only the last report carries the final terms",
           what);
    *final_unit = last->final_unit.total;
    return last->after_normalise.total;
}

static void test_omp_alternation(void)
{
    uint64_t s = 111;
    const int N = 6, L = 24;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    /* 2 groups x 3 signals x 600 samples, shared times within a group, K = 2, weights 2..8,
     * uniform noise of amplitude 0.05; about 21 activations per signal */
    make_problem_shared(&pb, &truth, 2, 3, 600, 2, 30, 2.0, 8.0, 0.05, 1, &s);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = N;
    p.len = L;
    p.K = 2;
    p.iterations = 12;
    sparse_atom *got[6];
    size_t ngot[6];
    double fu = 0.0;
    /* 1. under a tight budget (40 activations per group): the case where fresh greedy
     * activations are often worse than the previous ones (they are then kept) */
    p.max_atoms = 40;
    if (check_alternation(&pb, &p, "budget 40", &d, got, ngot, &fu) > 0.0) {
        for (size_t j = 0; j < pb.nsig; j++) free(got[j]);
        free(d.b);
    }
    /* 2. no budget and no target: the number of atoms is what Eq. 4 (mu1) pays for */
    p.max_atoms = 0;
    double last = check_alternation(&pb, &p, "mu1 only", &d, got, ngot, &fu);
    if (last > 0.0) {
        /* the returned (unit-norm) dictionary fits the training signals */
        sparse_objective_terms o;
        int rc = sisri_sparse_objective(&d, pb.g, pb.ng, (const sparse_atom *const *)got, ngot, p.mu1,
                                  p.mu2, p.pad, &o);
        double sig = 0.0, unorm = 0.0;
        size_t cnt = 0, na = 0;
        for (size_t g = 0; g < pb.ng; g++)
            for (size_t i = 0; i < pb.g[g].m * pb.g[g].n; i++, cnt++)
                sig += pb.g[g].s[i] * pb.g[g].s[i];
        for (size_t j = 0; j < pb.nsig; j++) na += ngot[j];
        double sig_rms = sqrt(sig / (double)cnt), res_rms = sqrt(o.fidelity / (double)cnt);
        for (int i = 0; i < N; i++) unorm = fmax(unorm, fabs(norm2(d.b + i * L, (size_t)L) - 1.0));
        CHECKF(rc == SISR_OK && fabs(o.total - fu) <= 1e-12 * o.total,
               "omp: returned activations match the returned dictionary (Eq. 4 %.8g)", o.total);
        CHECKF(unorm < 1e-12, "omp: returned bases have unit norm (%.2e)", unorm);
        CHECKF(res_rms < 0.1 * sig_rms,
               "omp: learned dictionary reconstructs the training signals: RMS residual %.4g, "
               "%.2f%% of the signals' RMS %.4g (noise RMS %.4g; %zu atoms for %zu signals)",
               res_rms, 100.0 * res_rms / sig_rms, sig_rms, 0.05 / sqrt(3.0), na, pb.nsig);
        for (size_t j = 0; j < pb.nsig; j++) free(got[j]);
        free(d.b);
    }
    free(truth.b);
    free_problem(&pb);
}

/* sisri_sparse_balance: reconstruction kept, Eq. 4 not raised, each basis at the minimising scale
 * (a small change of any one scale does not lower Eq. 4), the degenerate cases. */
static void test_balance(void)
{
    uint64_t s = 56;
    const int N = 5, L = 30;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 1, 4, 500, 3, 25, 0.5, 3.0, 0.2, &s);
    perturbed_dict(&d, &truth, 0.3, &s);
    for (int i = 0; i < N; i++) /* very different scales */
        for (int t = 0; t < L; t++) d.b[i * L + t] *= pow(10.0, i - 2);
    const double mu1 = 0.7, mu2 = 1.3;
    size_t n = pb.g[0].n;
    double *before = xmalloc(pb.nsig * n * sizeof *before);
    double *after = xmalloc(pb.nsig * n * sizeof *after);
    for (size_t j = 0; j < pb.nsig; j++)
        sisri_sparse_reconstruct(&d, pb.atoms[j], pb.natoms[j], before + j * n, n);
    sparse_objective_terms o0, o1, o2;
    int rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, mu1, mu2, 0, &o0);
    if (!rc) rc = sisri_sparse_balance(&d, pb.atoms, pb.natoms, pb.nsig, mu1, mu2, 0);
    if (!rc) rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, mu1, mu2, 0, &o1);
    for (size_t j = 0; j < pb.nsig; j++)
        sisri_sparse_reconstruct(&d, pb.atoms[j], pb.natoms[j], after + j * n, n);
    double e = max_abs_diff(before, after, pb.nsig * n) / max_abs(before, pb.nsig * n);
    CHECKF(rc == SISR_OK && e < 1e-12, "balance: reconstruction unchanged (rel %.2e)", e);
    CHECKF(o1.total <= o0.total && fabs(mu1 * o1.l1_a - mu2 * o1.l1_fb) < 1e-12 * o1.total,
           "balance: Eq. 4 %.8g -> %.8g, mu1 |a|_1 = mu2 |Fb|_1 at the balanced scales", o0.total,
           o1.total);
    int minimal = 1;
    for (int i = 0; i < N; i++)
        for (int sg = -1; sg <= 1; sg += 2) {
            double f = 1.0 + sg * 1e-3;
            sparse_dict d2;
            copy_dict(&d2, &d);
            for (int t = 0; t < L; t++) d2.b[i * L + t] *= f;
            for (size_t j = 0; j < pb.nsig; j++)
                for (size_t a = 0; a < pb.natoms[j]; a++)
                    for (int q = 0; q < pb.atoms[j][a].nb; q++)
                        if (pb.atoms[j][a].basis[q] == i) pb.atoms[j][a].w[q] /= f;
            rc = sisri_sparse_objective(&d2, pb.g, pb.ng, CATOMS(&pb), pb.natoms, mu1, mu2, 0, &o2);
            minimal &= rc == SISR_OK && o2.total >= o1.total * (1 - 1e-12);
            for (size_t j = 0; j < pb.nsig; j++)
                for (size_t a = 0; a < pb.natoms[j]; a++)
                    for (int q = 0; q < pb.atoms[j][a].nb; q++)
                        if (pb.atoms[j][a].basis[q] == i) pb.atoms[j][a].w[q] *= f;
            free(d2.b);
        }
    CHECK(minimal, "balance: rescaling any basis by 1 +- 1e-3 does not lower Eq. 4");
    /* degenerate: mu1 = 0 (the scale would go to 0): unit norm only where it is not dearer;
     * a zero basis stays zero and loses its weights */
    for (int t = 0; t < L; t++) d.b[2 * L + t] = 0.0;
    for (int t = 0; t < L; t++) d.b[4 * L + t] *= 50.0; /* norm > 1 */
    double n0 = norm2(d.b + 0 * L, (size_t)L), n4;
    rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, 0.0, mu2, 0, &o0);
    if (!rc) rc = sisri_sparse_balance(&d, pb.atoms, pb.natoms, pb.nsig, 0.0, mu2, 0);
    if (!rc) rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, 0.0, mu2, 0, &o1);
    n4 = norm2(d.b + 4 * L, (size_t)L);
    int zero_ok = norm2(d.b + 2 * L, (size_t)L) == 0.0, wz = 1;
    for (size_t j = 0; j < pb.nsig; j++)
        for (size_t a = 0; a < pb.natoms[j]; a++)
            for (int q = 0; q < pb.atoms[j][a].nb; q++)
                if (pb.atoms[j][a].basis[q] == 2) wz &= pb.atoms[j][a].w[q] == 0.0;
    CHECKF(rc == SISR_OK && o1.total <= o0.total && fabs(n4 - 1.0) < 1e-12 &&
               (n0 >= 1.0 || fabs(norm2(d.b, (size_t)L) - n0) < 1e-15 * n0) && zero_ok && wz,
           "balance: mu1 = 0: norms > 1 become 1, smaller ones stay (%.3g), a zero basis stays "
           "zero with weights 0, Eq. 4 %.6g -> %.6g", n0, o0.total, o1.total);
    CHECK(sisri_sparse_balance(&d, pb.atoms, pb.natoms, pb.nsig, -1.0, mu2, 0) == SISR_E_PARAM,
          "balance: negative mu1 rejected");
    free(before);
    free(after);
    free(d.b);
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (f) gram */

static void test_gram(void)
{
    uint64_t s = 11;
    sparse_dict truth;
    make_dict(&truth, 3, 8, &s);
    problem pb;
    /* two groups: 2 signals of 40 samples, then (below) one made shorter */
    make_problem(&pb, &truth, 2, 2, 40, 4, 6, 0.5, 2.0, 0.1, &s);
    pb.g[1].n = 25; /* the second group: 2 signals of 25 samples (a prefix of the buffer) */
    /* hand-made awkward atoms in signal 0: overhang at both ends, basis 1 twice in one atom,
     * an out-of-range basis (ignored, as by sisri_sparse_reconstruct), unsorted times */
    sparse_atom *a0 = realloc(pb.atoms[0], (pb.natoms[0] + 3) * sizeof *a0);
    if (!a0) exit(2);
    pb.atoms[0] = a0;
    sparse_atom extra[3] = {
        {.t = 37, .nb = 2, .basis = {2, 0}, .w = {1.5, 0.25}},
        {.t = -7, .nb = 3, .basis = {1, 1, 9}, .w = {0.75, 2.0, 5.0}},
        {.t = 3, .nb = 1, .basis = {0}, .w = {1.25}},
    };
    memcpy(a0 + pb.natoms[0], extra, sizeof extra);
    pb.natoms[0] += 3;
    /* atoms of the second group that reach past its shorter length */
    for (size_t j = 2; j < 4; j++)
        for (size_t a = 0; a < pb.natoms[j]; a++)
            if (pb.atoms[j][a].t > 24) pb.atoms[j][a].t = 24;

    size_t nl = 24, rows;
    double *A = explicit_A(&pb, 3, 8, &rows);
    double *AtA = xmalloc(nl * nl * sizeof *AtA), *Ats = xmalloc(nl * sizeof *Ats);
    double *G = xmalloc(nl * nl * sizeof *G), *c = xmalloc(nl * sizeof *c);
    explicit_normal(&pb, A, rows, nl, AtA, Ats);
    int rc = sisri_sparse_gram(3, 8, pb.g, pb.ng, CATOMS(&pb), pb.natoms, G);
    CHECK(rc == SISR_OK, "gram: sisri_sparse_gram returns SISR_OK");
    double e = max_abs_diff(G, AtA, nl * nl) / max_abs(AtA, nl * nl);
    CHECKF(e < 1e-13, "gram: A^T A from the activations equals the explicit A^T A (rel %.2e)", e);
    rc = sisri_sparse_atb(3, 8, pb.g, pb.ng, CATOMS(&pb), pb.natoms, c);
    e = max_abs_diff(c, Ats, nl) / max_abs(Ats, nl);
    CHECKF(rc == SISR_OK && e < 1e-13, "gram: A^T s equals the explicit A^T s (rel %.2e)", e);
    /* A u equals sisri_sparse_reconstruct with u as the dictionary: the explicit A is the model */
    {
        double *r = xmalloc(40 * sizeof *r), worst = 0.0;
        size_t row0 = 0, j = 0;
        for (size_t k = 0; k < pb.ng; k++)
            for (size_t m = 0; m < pb.g[k].m; m++, j++, row0 += pb.g[k].n) {
                sisri_sparse_reconstruct(&truth, pb.atoms[j], pb.natoms[j], r, pb.g[k].n);
                for (size_t t = 0; t < pb.g[k].n; t++) {
                    double au = 0.0;
                    for (size_t i = 0; i < nl; i++) au += A[(row0 + t) * nl + i] * truth.b[i];
                    if (fabs(au - r[t]) > worst) worst = fabs(au - r[t]);
                }
            }
        CHECKF(worst < 1e-12, "gram: the explicit A reproduces sisri_sparse_reconstruct (%.2e)", worst);
        free(r);
    }
    free(A);
    free(AtA);
    free(Ats);
    free(G);
    free(c);
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (b) u-step */

static void test_ustep(void)
{
    uint64_t s = 22;
    const int N = 4, L = 16;
    sparse_dict truth, start;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 1, 3, 200, 3, 20, 1.0, 4.0, 0.3, &s);
    perturbed_dict(&start, &truth, 0.2, &s);
    size_t nl = (size_t)N * L, rows;
    double *A = explicit_A(&pb, N, L, &rows);
    double *M = xmalloc(nl * nl * sizeof *M), *Ats = xmalloc(nl * sizeof *Ats);
    explicit_normal(&pb, A, rows, nl, M, Ats);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = N;
    p.len = L;
    p.mu2 = 2.0; /* large enough for the shrinkage to zero some bins: d != F u */
    for (size_t i = 0; i < nl; i++) M[i * nl + i] += 0.5 * p.lambda;
    double *rhs = xmalloc(nl * sizeof *rhs), *u = xmalloc(nl * sizeof *u);
    double *res = xmalloc(nl * sizeof *res), *want = xmalloc(nl * sizeof *want);
    int iters[] = {1, 2, 7, 30};
    for (size_t q = 0; q < sizeof iters / sizeof iters[0]; q++) {
        int rc = sisri_sparse_basis_update_ustep(&start, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p,
                                           iters[q], rhs, u);
        if (!CHECKF(rc == SISR_OK, "ustep: iteration %d runs", iters[q])) continue;
        for (size_t a = 0; a < nl; a++) {
            double acc = 0.0;
            for (size_t b = 0; b < nl; b++) acc += M[a * nl + b] * u[b];
            res[a] = acc - rhs[a];
        }
        double rel = norm2(res, nl) / norm2(rhs, nl);
        CHECKF(rel < 1e-8, "ustep: iteration %d solves (A^T A + lambda/2 I) u = rhs (rel %.2e)",
               iters[q], rel);
        if (iters[q] == 1) {
            /* d_0 = F b, p_0 = 0, F^H F = I: rhs = A^T s + lambda/2 b */
            for (size_t a = 0; a < nl; a++) want[a] = Ats[a] + 0.5 * p.lambda * start.b[a];
            double e = max_abs_diff(rhs, want, nl) / max_abs(want, nl);
            CHECKF(e < 1e-12, "ustep: first right-hand side is A^T s + lambda/2 b (rel %.2e)", e);
        }
    }
    free(rhs);
    free(u);
    free(res);
    free(want);
    free(A);
    free(M);
    free(Ats);
    free(truth.b);
    free(start.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (a) recovery */

static void test_recover(void)
{
    uint64_t s = 33;
    const int N = 6, L = 40;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 2, 3, 600, 4, 30, 2.0, 10.0, 0.0, &s);
    perturbed_dict(&d, &truth, 0.3, &s);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = N;
    p.len = L;
    p.mu2 = 1e-9;
    p.bregman_iters = 200;
    p.bregman_tol = 1e-12;
    int its = 0;
    int rc = sisri_sparse_basis_update(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p, NULL, &its);
    CHECK(rc == SISR_OK, "recover: basis update returns SISR_OK");
    /* the weights are the true ones, so the scale is fixed too: compare directly */
    double e = max_abs_diff(d.b, truth.b, (size_t)N * L);
    CHECKF(e < 1e-6, "recover: noise-free, mu2 = 1e-9: dictionary recovered (max err %.2e, "
           "%d iterations)", e, its);
    /* and after normalisation still the truth (unit norm already) */
    sisri_sparse_normalise(&d, pb.atoms, pb.natoms, pb.nsig);
    e = max_abs_diff(d.b, truth.b, (size_t)N * L);
    CHECKF(e < 1e-6, "recover: normalised dictionary equals the truth (max err %.2e)", e);
    /* the test can fail: with mu2 large the shrinkage must bias the result away */
    sparse_dict d2;
    perturbed_dict(&d2, &truth, 0.3, &s);
    p.mu2 = 200.0;
    rc = sisri_sparse_basis_update(&d2, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p, NULL, NULL);
    e = max_abs_diff(d2.b, truth.b, (size_t)N * L);
    CHECKF(rc == SISR_OK && e > 1e-3, "recover: with mu2 = 200 the result is biased (%.2e)", e);
    free(d2.b);
    free(d.b);
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (c) monotonicity */

static void test_monotone(void)
{
    uint64_t s = 44;
    const int N = 8, L = 50;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 2, 3, 800, 4, 40, 2.0, 10.0, 0.5, &s);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = N;
    p.len = L;
    double mu2s[] = {0.5, 20.0};
    for (size_t q = 0; q < 2; q++) {
        p.mu2 = mu2s[q];
        perturbed_dict(&d, &truth, 0.3, &s);
        sparse_objective_terms before, after;
        int rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, p.mu1, p.mu2, p.pad,
                                  &before);
        double *trace = xmalloc((size_t)(p.bregman_iters + 1) * sizeof *trace);
        int its = 0;
        if (!rc) rc = sisri_sparse_basis_update(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p, trace,
                                          &its);
        if (!rc) rc = sisri_sparse_objective(&d, pb.g, pb.ng, CATOMS(&pb), pb.natoms, p.mu1, p.mu2,
                                       p.pad, &after);
        if (!CHECKF(rc == SISR_OK, "monotone: mu2 %g runs", p.mu2)) {
            free(trace);
            free(d.b);
            continue;
        }
        double worst = 0.0;
        int at = -1;
        for (int k = 0; k < its; k++) {
            double up = (trace[k + 1] - trace[k]) / trace[0];
            if (up > worst) {
                worst = up;
                at = k + 1;
            }
        }
        CHECKF(worst <= 1e-9,
               "monotone: mu2 %g: fidelity + mu2 |Fb|_1 non-increasing over %d Bregman "
               "iterations (%.6g -> %.6g; worst rise %.2e at %d)",
               p.mu2, its, trace[0], trace[its], worst, at);
        /* the trace's start and end are Eq. 4 without the constant mu1 |a|_1 */
        double e0 = fabs(trace[0] + p.mu1 * before.l1_a - before.total) / before.total;
        double e1 = fabs(trace[its] + p.mu1 * after.l1_a - after.total) / after.total;
        CHECKF(e0 < 1e-12 && e1 < 1e-12, "monotone: mu2 %g: trace agrees with sisri_sparse_objective",
               p.mu2);
        CHECKF(after.total <= before.total,
               "monotone: mu2 %g: Eq. 4 before %.6g >= after the basis update %.6g "
               "(fidelity %.6g -> %.6g, |Fb|_1 %.6g -> %.6g)",
               p.mu2, before.total, after.total, before.fidelity, after.fidelity, before.l1_fb,
               after.l1_fb);
        free(trace);
        free(d.b);
    }
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (d) normalisation */

static void test_normalise(void)
{
    uint64_t s = 55;
    const int N = 5, L = 30;
    sparse_dict truth, d;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 1, 4, 500, 4, 25, 0.5, 3.0, 0.0, &s);
    perturbed_dict(&d, &truth, 0.5, &s);
    for (int i = 0; i < N; i++) /* very different scales */
        for (int t = 0; t < L; t++) d.b[i * L + t] *= pow(10.0, i - 2);
    for (int t = 0; t < L; t++) d.b[3 * L + t] = 0.0; /* a zero basis */
    size_t n = pb.g[0].n;
    double *before = xmalloc(pb.nsig * n * sizeof *before);
    double *after = xmalloc(pb.nsig * n * sizeof *after);
    for (size_t j = 0; j < pb.nsig; j++)
        sisri_sparse_reconstruct(&d, pb.atoms[j], pb.natoms[j], before + j * n, n);
    sisri_sparse_normalise(&d, pb.atoms, pb.natoms, pb.nsig);
    for (size_t j = 0; j < pb.nsig; j++)
        sisri_sparse_reconstruct(&d, pb.atoms[j], pb.natoms[j], after + j * n, n);
    double e = max_abs_diff(before, after, pb.nsig * n) / max_abs(before, pb.nsig * n);
    CHECKF(e < 1e-9, "normalise: reconstruction unchanged (rel %.2e)", e);
    double worst = 0.0;
    for (int i = 0; i < N; i++) worst = fmax(worst, fabs(norm2(d.b + i * L, (size_t)L) - 1.0));
    CHECKF(worst < 1e-12, "normalise: every basis has unit norm (%.2e), the zero one too", worst);
    int neg = 0;
    for (size_t j = 0; j < pb.nsig; j++)
        for (size_t a = 0; a < pb.natoms[j]; a++)
            for (int q = 0; q < pb.atoms[j][a].nb; q++) neg |= pb.atoms[j][a].w[q] < 0.0;
    CHECK(!neg, "normalise: weights stay non-negative");
    free(before);
    free(after);
    free(d.b);
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ the alternation */

/* A small activation solver for testing the alternation without OMP: per signal, greedy
 * non-negative matching pursuit, one basis per activation, max_atoms per signal (default
 * n / len * 2).  The group's signals do not share times here: the basis update does not
 * care.  Deterministic. */
static int toy_solver(const sparse_dict *d, const double *S, size_t m, size_t n,
                      const sparse_omp_params *p, sparse_atom **atoms, size_t *natoms,
                      double *residual)
{
    size_t budget = p->max_atoms ? p->max_atoms : 2 * n / (size_t)d->len + 1;
    double *r = malloc(n * sizeof *r);
    if (!r) return SISR_E_NOMEM;
    for (size_t j = 0; j < m; j++) {
        atoms[j] = calloc(budget, sizeof **atoms);
        natoms[j] = 0;
        if (!atoms[j]) {
            free(r);
            return SISR_E_NOMEM;
        }
        memcpy(r, S + j * n, n * sizeof *r);
        for (size_t k = 0; k < budget; k++) {
            double best = 0.0, bw = 0.0;
            long bt = 0;
            int bi = -1;
            for (int i = 0; i < d->n; i++) {
                const double *b = d->b + (size_t)i * (size_t)d->len;
                for (long t = -(long)d->len + 1; t < (long)n; t++) {
                    double c = 0.0, e = 0.0;
                    for (long tau = 0; tau < d->len; tau++) {
                        long x = t + tau;
                        if (x < 0 || x >= (long)n) continue;
                        c += r[x] * b[tau];
                        e += b[tau] * b[tau];
                    }
                    if (c > 0.0 && e > 0.0 && c * c / e > best) {
                        best = c * c / e;
                        bw = c / e;
                        bt = t;
                        bi = i;
                    }
                }
            }
            if (bi < 0) break;
            sparse_atom *a = &atoms[j][natoms[j]++];
            a->t = (int32_t)bt;
            a->nb = 1;
            a->basis[0] = (uint8_t)bi;
            a->w[0] = bw;
            const double *b = d->b + (size_t)bi * (size_t)d->len;
            for (long tau = 0; tau < d->len; tau++) {
                long x = bt + tau;
                if (x >= 0 && x < (long)n) r[x] -= bw * b[tau];
            }
        }
        if (residual) memcpy(residual + j * n, r, n * sizeof *r);
    }
    free(r);
    return SISR_OK;
}

typedef struct {
    int calls, stop_at;
    double first, last, final; /* final: Eq. 4 of the returned (unit-norm) dictionary */
} report_log;

static int log_report(void *ctx, const sparse_learn_report *r)
{
    report_log *lg = ctx;
    if (lg->calls == 0) lg->first = r->after_activations.total;
    lg->last = r->after_normalise.total;
    if (r->last) lg->final = r->final_unit.total;
    printf("    iter %d: Eq.4 after activations %.6g, basis %.6g, normalise %.6g "
           "(fidelity %.6g, %d Bregman iterations)\n",
           r->iter, r->after_activations.total, r->after_basis.total, r->after_normalise.total,
           r->after_normalise.fidelity, r->bregman_iters);
    lg->calls++;
    return lg->stop_at > 0 && lg->calls >= lg->stop_at;
}

static void test_learn(void)
{
    uint64_t s = 66;
    const int N = 4, L = 24;
    sparse_dict truth;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 2, 2, 300, 1, 30, 2.0, 8.0, 0.05, &s);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = N;
    p.len = L;
    p.K = 1;
    p.iterations = 6;
    p.max_atoms = 20;
    sparse_dict d1, d2;
    sparse_atom *a1[4], *a2[4];
    size_t n1[4], n2[4];
    report_log lg = {0, 0, 0.0, 0.0, 0.0};
    int rc = sisri_sparse_learn(pb.g, pb.ng, &p, toy_solver, log_report, &lg, &d1, a1, n1);
    CHECKF(rc == SISR_OK && lg.calls == p.iterations && d1.n == N && d1.len == L,
           "learn: %d alternations reported (rc %d)", lg.calls, rc);
    if (rc) return;
    CHECKF(lg.last < lg.first, "learn: Eq. 4 decreased over the alternations (%.6g -> %.6g)",
           lg.first, lg.last);
    /* the returned activations belong to the returned dictionary (after the final unit-norm
     * normalisation, whose Eq. 4 the last report carries in final_unit) */
    sparse_objective_terms o;
    rc = sisri_sparse_objective(&d1, pb.g, pb.ng, (const sparse_atom *const *)a1, n1, p.mu1, p.mu2,
                          p.pad, &o);
    CHECKF(rc == SISR_OK && fabs(o.total - lg.final) <= 1e-12 * lg.final,
           "learn: returned dictionary and activations give the last reported objective");
    double unorm = 0.0;
    for (int i = 0; i < N; i++) unorm = fmax(unorm, fabs(norm2(d1.b + i * L, (size_t)L) - 1.0));
    CHECKF(unorm < 1e-12, "learn: the returned dictionary has unit-norm bases (%.2e)", unorm);
    rc = sisri_sparse_learn(pb.g, pb.ng, &p, toy_solver, NULL, NULL, &d2, a2, n2);
    int same = rc == SISR_OK && !memcmp(d1.b, d2.b, (size_t)N * L * sizeof *d1.b);
    for (size_t j = 0; j < pb.nsig && same; j++)
        same = n1[j] == n2[j] && !memcmp(a1[j], a2[j], n1[j] * sizeof *a1[j]);
    CHECK(same, "determinism: two runs of sisri_sparse_learn are bit-identical");
    for (size_t j = 0; j < pb.nsig; j++) {
        free(a1[j]);
        if (rc == SISR_OK) free(a2[j]);
    }
    free(d1.b);
    if (rc == SISR_OK) free(d2.b);
    report_log stop = {0, 2, 0.0, 0.0, 0.0};
    rc = sisri_sparse_learn(pb.g, pb.ng, &p, toy_solver, log_report, &stop, &d2, NULL, NULL);
    CHECK(rc == SISR_E_INTERRUPTED && stop.calls == 2 && d2.b == NULL,
          "learn: a nonzero report stops with SISR_E_INTERRUPTED");
    free(truth.b);
    free_problem(&pb);
}

/* ------------------------------------------------------------------ (e) and timing */

static void test_determinism_and_timing(void)
{
    uint64_t s = 77;
    const int N = 15, L = 100;
    sparse_dict truth, d1, d2;
    make_dict(&truth, N, L, &s);
    problem pb;
    make_problem(&pb, &truth, 2, 5, 2000, 4, 60, 5.0, 50.0, 1.0, &s);
    perturbed_dict(&d1, &truth, 0.05, &s);
    copy_dict(&d2, &d1);
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    int its1 = 0, its2 = 0;
    double t0 = now();
    int rc1 = sisri_sparse_basis_update(&d1, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p, NULL, &its1);
    double t1 = now();
    int rc2 = sisri_sparse_basis_update(&d2, pb.g, pb.ng, CATOMS(&pb), pb.natoms, &p, NULL, &its2);
    CHECK(rc1 == SISR_OK && rc2 == SISR_OK && its1 == its2 &&
              !memcmp(d1.b, d2.b, (size_t)N * L * sizeof *d1.b),
          "determinism: two runs of the basis update are bit-identical");
    size_t na = 0;
    for (size_t j = 0; j < pb.nsig; j++) na += pb.natoms[j];
    printf("    timing: basis update N %d L %d, 10 signals x 2000 samples, %zu activations: "
           "%.3f s (%d Bregman iterations)\n", N, L, na, t1 - t0, its1);
    CHECKF(t1 - t0 < 5.0, "timing: one paper-sized basis update in %.3f s", t1 - t0);
    free(d1.b);
    free(d2.b);
    free(truth.b);
    free_problem(&pb);
}

int main(void)
{
    test_gram();
    test_objective();
    test_ustep();
    test_optimal();
    test_recover();
    test_monotone();
    test_normalise();
    test_learn();
    test_balance();
    test_omp_alternation();
    test_determinism_and_timing();
    return check_done();
}
