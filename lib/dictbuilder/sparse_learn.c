/*
 * sparse_learn.c - dictionary learning of the shift-invariant sparse model: the objective
 * of Eq. 4, the basis update of Eq. 10 by Split Bregman (Eq. 12 to 14), normalisation, and
 * the alternation with an activation solver (sparse_learn.h has the exact formulation).
 *
 * Linear algebra: the u-step matrix A^T A + lambda/2 I is the same for every Bregman
 * iteration of one basis update (the activations are fixed), so it is built directly from
 * the activations (A itself would be (total samples) x (N L)), Cholesky-factored once
 * (cholesky_enc.h, in place) and each iteration costs two triangular solves and 2 N FFTs of
 * length P.
 *
 * FFTW: plans are made with FFTW_ESTIMATE (no measuring, deterministic) for one length-P
 * real transform each way and executed on private buffers; no wisdom is kept or exported.
 * FFTW's planner is not thread-safe: do not call these functions from several threads at
 * once unless the program has called fftw_make_planner_thread_safe().
 */
#include "cholesky.h"
#include "fft.h"
#include "sparse_learn.h"
#include "jobs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <fftw3.h>

#include "sisr.h"

void sisri_sparse_learn_defaults(sparse_learn_params *p)
{
    memset(p, 0, sizeof *p);
    p->n_basis = 15;
    p->len = 100;
    p->K = 4;
    p->mu1 = 0.5;
    p->mu2 = 0.5;
    p->lambda = 1000.0;
    p->pad = 0;
    /* Measured on synthetic data: the iterates settle (relative change < 1e-7) in a few tens
     * of iterations when A^T A dominates lambda/2, more when it does not; 100 bounds the
     * cost (about 2 ms per iteration at N L = 1500). */
    p->bregman_iters = 100;
    p->bregman_tol = 1e-7;
    p->iterations = 12;
    p->seed = 0x5157525350415253u; /* any fixed value: results must be reproducible */
    p->max_atoms = 0;
    p->target_rms = 0.0;
    p->threads = 1;
}

static int pad_length(int len, int pad)
{
    if (pad > 0) return pad;
    int P = 1;
    while (P < len) P *= 2;
    return P;
}

/* ------------------------------------------------------------------ the DFT F */

typedef struct {
    int L, P, H; /* H = P/2 + 1 bins of the half spectrum */
    double scale; /* 1/sqrt(P): orthonormal */
    double *rin, *rout;
    fftw_complex *cin, *cout;
    fftw_plan fwd, bwd;
} dft;

static void dft_free(dft *f)
{
    sisri_fft_destroy(f->fwd);
    sisri_fft_destroy(f->bwd);
    fftw_free(f->rin);
    fftw_free(f->rout);
    fftw_free(f->cin);
    fftw_free(f->cout);
    memset(f, 0, sizeof *f);
}

static int dft_init(dft *f, int L, int pad)
{
    memset(f, 0, sizeof *f);
    f->L = L;
    f->P = pad_length(L, pad);
    if (f->P < L) return SISR_E_PARAM;
    f->H = f->P / 2 + 1;
    f->scale = 1.0 / sqrt((double)f->P);
    f->rin = fftw_alloc_real((size_t)f->P);
    f->rout = fftw_alloc_real((size_t)f->P);
    f->cin = fftw_alloc_complex((size_t)f->H);
    f->cout = fftw_alloc_complex((size_t)f->H);
    if (!f->rin || !f->rout || !f->cin || !f->cout) {
        dft_free(f);
        return SISR_E_NOMEM;
    }
    f->fwd = sisri_fft_plan_r2c(f->P, f->rin, f->cout);
    f->bwd = sisri_fft_plan_c2r(f->P, f->cin, f->rout);
    if (!f->fwd || !f->bwd) {
        dft_free(f);
        return SISR_E_NOMEM;
    }
    return SISR_OK;
}

/* z[0..H) = F x for x of L samples (zero-padded to P). */
static void dft_forward(dft *f, const double *x, fftw_complex *z)
{
    memcpy(f->rin, x, (size_t)f->L * sizeof *x);
    for (int t = f->L; t < f->P; t++) f->rin[t] = 0.0;
    fftw_execute(f->fwd);
    for (int k = 0; k < f->H; k++) {
        z[k][0] = f->cout[k][0] * f->scale;
        z[k][1] = f->cout[k][1] * f->scale;
    }
}

/* x[0..L) = F^H y for the Hermitian spectrum whose half is y[0..H): the adjoint of
 * dft_forward (the c2r transform is the unnormalised inverse of the full spectrum; the
 * samples L..P of the padding are dropped, which is what restricting F to L columns does). */
static void dft_adjoint(dft *f, const fftw_complex *y, double *x)
{
    memcpy(f->cin, y, (size_t)f->H * sizeof *y); /* c2r overwrites its input */
    fftw_execute(f->bwd);
    for (int t = 0; t < f->L; t++) x[t] = f->rout[t] * f->scale;
}

/* How many bins of the full P-bin spectrum bin k of the half spectrum stands for. */
static double bin_mult(const dft *f, int k)
{
    if (k == 0) return 1.0;
    if (f->P % 2 == 0 && k == f->P / 2) return 1.0;
    return 2.0;
}

/* |z|_1 over the full spectrum of one basis. */
static double spectrum_l1(const dft *f, const fftw_complex *z)
{
    double s = 0.0;
    for (int k = 0; k < f->H; k++) s += bin_mult(f, k) * hypot(z[k][0], z[k][1]);
    return s;
}

/* ------------------------------------------------------------------ signals, activations */

static int check_inputs(int n, int len, const sparse_group *g, size_t ng,
                        const sparse_atom *const *atoms, const size_t *natoms)
{
    if (n <= 0 || len <= 0 || (ng && !g)) return SISR_E_PARAM;
    size_t nsig = 0;
    for (size_t k = 0; k < ng; k++) {
        if (g[k].m && g[k].n && !g[k].s) return SISR_E_PARAM;
        if (g[k].n > (size_t)INT32_MAX) return SISR_E_LIMIT;
        nsig += g[k].m;
    }
    if (nsig && (!atoms || !natoms)) return SISR_E_PARAM;
    for (size_t j = 0; j < nsig; j++)
        if (natoms[j] && !atoms[j]) return SISR_E_PARAM;
    return SISR_OK;
}

/* One (time, basis, weight) of an activation: the unit of A's structure. */
typedef struct {
    long t;
    int basis;
    double w;
} entry;

static int entry_cmp(const void *a, const void *b)
{
    const entry *x = a, *y = b;
    if (x->t != y->t) return x->t < y->t ? -1 : 1;
    if (x->basis != y->basis) return x->basis < y->basis ? -1 : 1;
    /* ties by weight, then equal: the sums below add the same values in the same order
     * whichever of two identical entries comes first */
    if (x->w != y->w) return x->w < y->w ? -1 : 1;
    return 0;
}

/* The entries of one signal's activations that can touch [0, n), sorted by time (the Gram
 * construction needs time order to find the pairs closer than len; atoms from the solver are
 * sorted by time already, but the callers of this API need not be).  *buf grows as needed. */
static int signal_entries(const sparse_atom *atoms, size_t na, int nbasis, int len, size_t n,
                          entry **buf, size_t *cap, size_t *ne)
{
    size_t need = na * SPARSE_MAX_K;
    if (need > *cap) {
        entry *nb = realloc(*buf, need * sizeof *nb);
        if (!nb) return SISR_E_NOMEM;
        *buf = nb;
        *cap = need;
    }
    size_t k = 0;
    for (size_t a = 0; a < na; a++) {
        for (int q = 0; q < atoms[a].nb && q < SPARSE_MAX_K; q++) {
            if (atoms[a].basis[q] >= nbasis) continue; /* as sisri_sparse_reconstruct */
            long t = atoms[a].t;
            if (t + len <= 0 || t >= (long)n) continue;
            (*buf)[k].t = t;
            (*buf)[k].basis = atoms[a].basis[q];
            (*buf)[k].w = atoms[a].w[q];
            k++;
        }
    }
    qsort(*buf, k, sizeof **buf, entry_cmp);
    *ne = k;
    return SISR_OK;
}

int sisri_sparse_gram(int n, int len, const sparse_group *g, size_t ng,
                const sparse_atom *const *atoms, const size_t *natoms, double *G)
{
    int rc = check_inputs(n, len, g, ng, atoms, natoms);
    if (rc) return rc;
    size_t nl = (size_t)n * (size_t)len;
    memset(G, 0, nl * nl * sizeof *G);
    entry *e = NULL;
    size_t cap = 0, ne = 0, j = 0;
    for (size_t k = 0; k < ng; k++) {
        for (size_t m = 0; m < g[k].m; m++, j++) {
            rc = signal_entries(atoms[j], natoms[j], n, len, g[k].n, &e, &cap, &ne);
            if (rc) goto out;
            long sn = (long)g[k].n;
            /* G = sum_t a_t a_t^T with a_t = sum_e w_e unit(basis_e, t - t_e): every ordered
             * pair of entries overlapping in time adds w1 w2 along the diagonal of lag
             * t2 - t1 of the (basis1, basis2) block, over the samples both cover. */
            for (size_t x = 0; x < ne; x++) {
                const entry *e1 = &e[x];
                for (size_t y = x; y < ne && e[y].t - e1->t < len; y++) {
                    const entry *e2 = &e[y];
                    long lo = e2->t > 0 ? e2->t : 0; /* e2->t >= e1->t */
                    long hi = e1->t + len < sn ? e1->t + len : sn;
                    double ww = e1->w * e2->w;
                    size_t r1 = (size_t)e1->basis * (size_t)len;
                    size_t r2 = (size_t)e2->basis * (size_t)len;
                    for (long t = lo; t < hi; t++) {
                        size_t i1 = r1 + (size_t)(t - e1->t), i2 = r2 + (size_t)(t - e2->t);
                        G[i1 * nl + i2] += ww;
                        if (y != x) G[i2 * nl + i1] += ww;
                    }
                }
            }
        }
    }
out:
    free(e);
    return rc;
}

int sisri_sparse_atb(int n, int len, const sparse_group *g, size_t ng,
               const sparse_atom *const *atoms, const size_t *natoms, double *c)
{
    int rc = check_inputs(n, len, g, ng, atoms, natoms);
    if (rc) return rc;
    size_t nl = (size_t)n * (size_t)len;
    memset(c, 0, nl * sizeof *c);
    entry *e = NULL;
    size_t cap = 0, ne = 0, j = 0;
    for (size_t k = 0; k < ng; k++) {
        for (size_t m = 0; m < g[k].m; m++, j++) {
            rc = signal_entries(atoms[j], natoms[j], n, len, g[k].n, &e, &cap, &ne);
            if (rc) goto out;
            const double *s = g[k].s + m * g[k].n;
            long sn = (long)g[k].n;
            for (size_t x = 0; x < ne; x++) {
                long lo = e[x].t > 0 ? 0 : -e[x].t;
                long hi = e[x].t + len < sn ? len : sn - e[x].t;
                double *cb = c + (size_t)e[x].basis * (size_t)len;
                for (long tau = lo; tau < hi; tau++) cb[tau] += e[x].w * s[e[x].t + tau];
            }
        }
    }
out:
    free(e);
    return rc;
}

static size_t total_signals(const sparse_group *g, size_t ng)
{
    size_t nsig = 0;
    for (size_t k = 0; k < ng; k++) nsig += g[k].m;
    return nsig;
}

static size_t longest_signal(const sparse_group *g, size_t ng)
{
    size_t n = 0;
    for (size_t k = 0; k < ng; k++)
        if (g[k].m && g[k].n > n) n = g[k].n;
    return n;
}

/* sum_j |s_j - recon_j|^2 and sum |w| (buf: longest signal). */
static void fidelity_terms(const sparse_dict *d, const sparse_group *g, size_t ng,
                           const sparse_atom *const *atoms, const size_t *natoms, double *buf,
                           double *fid, double *l1a)
{
    double f = 0.0, a1 = 0.0;
    size_t j = 0;
    for (size_t k = 0; k < ng; k++) {
        for (size_t m = 0; m < g[k].m; m++, j++) {
            const double *s = g[k].s + m * g[k].n;
            sisri_sparse_reconstruct(d, atoms[j], natoms[j], buf, g[k].n);
            for (size_t t = 0; t < g[k].n; t++) {
                double r = s[t] - buf[t];
                f += r * r;
            }
            for (size_t a = 0; a < natoms[j]; a++)
                for (int q = 0; q < atoms[j][a].nb && q < SPARSE_MAX_K; q++)
                    if (atoms[j][a].basis[q] < d->n) a1 += fabs(atoms[j][a].w[q]);
        }
    }
    *fid = f;
    *l1a = a1;
}

static double dict_spectrum_l1(dft *f, const double *b, int n, fftw_complex *z)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        dft_forward(f, b + (size_t)i * (size_t)f->L, z);
        s += spectrum_l1(f, z);
    }
    return s;
}

int sisri_sparse_objective(const sparse_dict *d, const sparse_group *g, size_t ng,
                     const sparse_atom *const *atoms, const size_t *natoms, double mu1,
                     double mu2, int pad, sparse_objective_terms *out)
{
    if (!d || !d->b || !out) return SISR_E_PARAM;
    int rc = check_inputs(d->n, d->len, g, ng, atoms, natoms);
    if (rc) return rc;
    dft f;
    rc = dft_init(&f, d->len, pad);
    if (rc) return rc;
    size_t nmax = longest_signal(g, ng);
    double *buf = malloc((nmax ? nmax : 1) * sizeof *buf);
    fftw_complex *z = fftw_alloc_complex((size_t)f.H);
    if (!buf || !z) {
        rc = SISR_E_NOMEM;
    } else {
        fidelity_terms(d, g, ng, atoms, natoms, buf, &out->fidelity, &out->l1_a);
        out->l1_fb = dict_spectrum_l1(&f, d->b, d->n, z);
        out->total = out->fidelity + mu1 * out->l1_a + mu2 * out->l1_fb;
    }
    free(buf);
    fftw_free(z);
    dft_free(&f);
    return rc;
}

/* ------------------------------------------------------------------ Split Bregman */

typedef struct {
    int N, L;
    size_t nl, H;
    dft f;
    double *G;   /* A^T A + lambda/2 I, then its Cholesky factor (lower, column-major) */
    double *c;   /* A^T s */
    double *rhs, *u, *uprev, *x, *sigbuf;
    fftw_complex *d, *p, *z; /* N * H each: half spectra, basis i at i * H */
    unsigned char *used;
} bregman;

static void bregman_free(bregman *w)
{
    dft_free(&w->f);
    free(w->G);
    free(w->c);
    free(w->rhs);
    free(w->u);
    free(w->uprev);
    free(w->x);
    free(w->sigbuf);
    fftw_free(w->d);
    fftw_free(w->p);
    fftw_free(w->z);
    free(w->used);
}

static int check_params(const sparse_dict *d, const sparse_learn_params *p)
{
    if (!d || !p || !d->b || d->n <= 0 || d->len <= 0) return SISR_E_PARAM;
    if (!(p->lambda > 0.0) || !(p->mu2 >= 0.0) || !(p->mu1 >= 0.0) || p->bregman_iters < 0)
        return SISR_E_PARAM;
    if (p->pad != 0 && p->pad < d->len) return SISR_E_PARAM;
    /* the Gram matrix must be addressable */
    if ((size_t)d->n > (size_t)46340 / (size_t)d->len) return SISR_E_LIMIT;
    return SISR_OK;
}

/* Everything that is fixed during one basis update: the factored matrix, A^T s, which bases
 * are used; and the warm start u = b, d = F b, p = 0. */
static int bregman_init(bregman *w, const sparse_dict *dict, const sparse_group *g, size_t ng,
                        const sparse_atom *const *atoms, const size_t *natoms,
                        const sparse_learn_params *p)
{
    memset(w, 0, sizeof *w);
    int rc = check_params(dict, p);
    if (rc) return rc;
    rc = check_inputs(dict->n, dict->len, g, ng, atoms, natoms);
    if (rc) return rc;
    w->N = dict->n;
    w->L = dict->len;
    w->nl = (size_t)w->N * (size_t)w->L;
    rc = dft_init(&w->f, w->L, p->pad);
    if (rc) return rc;
    w->H = (size_t)w->f.H;
    size_t nmax = longest_signal(g, ng);
    w->G = malloc(w->nl * w->nl * sizeof *w->G);
    w->c = malloc(w->nl * sizeof *w->c);
    w->rhs = malloc(w->nl * sizeof *w->rhs);
    w->u = malloc(w->nl * sizeof *w->u);
    w->uprev = malloc(w->nl * sizeof *w->uprev);
    w->x = malloc((size_t)w->L * sizeof *w->x);
    w->sigbuf = malloc((nmax ? nmax : 1) * sizeof *w->sigbuf);
    w->d = fftw_alloc_complex((size_t)w->N * w->H);
    w->p = fftw_alloc_complex((size_t)w->N * w->H);
    w->z = fftw_alloc_complex((size_t)w->N * w->H);
    w->used = calloc((size_t)w->N, 1);
    if (!w->G || !w->c || !w->rhs || !w->u || !w->uprev || !w->x || !w->sigbuf || !w->d ||
        !w->p || !w->z || !w->used) {
        bregman_free(w);
        return SISR_E_NOMEM;
    }
    rc = sisri_sparse_gram(w->N, w->L, g, ng, atoms, natoms, w->G);
    if (!rc) rc = sisri_sparse_atb(w->N, w->L, g, ng, atoms, natoms, w->c);
    if (rc) {
        bregman_free(w);
        return rc;
    }
    /* A basis is used iff its diagonal block of A^T A is not zero (a weight-0 activation does
     * not count: it does not constrain the basis either). */
    for (int i = 0; i < w->N; i++) {
        size_t r = (size_t)i * (size_t)w->L;
        for (int t = 0; t < w->L && !w->used[i]; t++)
            if (w->G[(r + (size_t)t) * w->nl + r + (size_t)t] != 0.0) w->used[i] = 1;
    }
    /* The u-step minimises |s - A u|^2 + lambda/2 |d - F u - p|^2: the gradient
     * 2 A^T (A u - s) + lambda (u - F^H (d - p)) vanishes (F^H F = I) at
     * (A^T A + lambda/2 I) u = A^T s + lambda/2 F^H (d - p). */
    double half = 0.5 * p->lambda;
    for (size_t i = 0; i < w->nl; i++) w->G[i * w->nl + i] += half;
    if (sisri_chol_factor(w->G, w->nl) != 0) {
        bregman_free(w);
        return SISR_E_GENERIC; /* cannot happen for lambda > 0 unless the data has NaNs */
    }
    memcpy(w->u, dict->b, w->nl * sizeof *w->u);
    for (int i = 0; i < w->N; i++) {
        fftw_complex *di = w->d + (size_t)i * w->H;
        dft_forward(&w->f, w->u + (size_t)i * (size_t)w->L, di);
        memcpy(w->z + (size_t)i * w->H, di, w->H * sizeof *di);
    }
    memset(w->p, 0, (size_t)w->N * w->H * sizeof *w->p);
    return SISR_OK;
}

/* |s - A u|^2 + mu2 |F u|_1, with F u already in w->z. */
static double bregman_objective(bregman *w, const sparse_group *g, size_t ng,
                                const sparse_atom *const *atoms, const size_t *natoms,
                                double mu2)
{
    sparse_dict cur = {w->N, w->L, w->u};
    double fid, l1a, l1 = 0.0;
    fidelity_terms(&cur, g, ng, atoms, natoms, w->sigbuf, &fid, &l1a);
    for (int i = 0; i < w->N; i++) l1 += spectrum_l1(&w->f, w->z + (size_t)i * w->H);
    return fid + mu2 * l1;
}

/* One iteration: u-step, d-step, p update.  Returns nonzero when the stopping test holds. */
static int bregman_step(bregman *w, const sparse_learn_params *p)
{
    double half = 0.5 * p->lambda, thr = p->mu2 / p->lambda;
    for (int i = 0; i < w->N; i++) {
        size_t o = (size_t)i * w->H;
        for (size_t k = 0; k < w->H; k++) {
            /* d - p into z (z is recomputed below from the new u) */
            w->z[o + k][0] = w->d[o + k][0] - w->p[o + k][0];
            w->z[o + k][1] = w->d[o + k][1] - w->p[o + k][1];
        }
        dft_adjoint(&w->f, w->z + o, w->x);
        double *r = w->rhs + (size_t)i * (size_t)w->L;
        const double *ci = w->c + (size_t)i * (size_t)w->L;
        for (int t = 0; t < w->L; t++) r[t] = ci[t] + half * w->x[t];
    }
    memcpy(w->uprev, w->u, w->nl * sizeof *w->u);
    memcpy(w->u, w->rhs, w->nl * sizeof *w->u);
    /* cannot fail: the factor exists and the sizes are consistent */
    sisri_chol_solve(w->G, w->nl, w->u);
    double du = 0.0, un = 0.0, gap = 0.0, zn = 0.0;
    for (size_t i = 0; i < w->nl; i++) {
        double e = w->u[i] - w->uprev[i];
        du += e * e;
        un += w->u[i] * w->u[i];
    }
    for (int i = 0; i < w->N; i++) {
        size_t o = (size_t)i * w->H;
        dft_forward(&w->f, w->u + (size_t)i * (size_t)w->L, w->z + o);
        for (size_t k = 0; k < w->H; k++) {
            double m = bin_mult(&w->f, (int)k);
            double vr = w->z[o + k][0] + w->p[o + k][0];
            double vi = w->z[o + k][1] + w->p[o + k][1];
            double mag = hypot(vr, vi);
            /* complex shrinkage: the magnitude loses thr, the phase is kept */
            double s = mag > thr ? (mag - thr) / mag : 0.0;
            w->d[o + k][0] = s * vr;
            w->d[o + k][1] = s * vi;
            double er = w->z[o + k][0] - w->d[o + k][0];
            double ei = w->z[o + k][1] - w->d[o + k][1];
            w->p[o + k][0] += er;
            w->p[o + k][1] += ei;
            gap += m * (er * er + ei * ei);
            zn += m * (w->z[o + k][0] * w->z[o + k][0] + w->z[o + k][1] * w->z[o + k][1]);
        }
    }
    double tol2 = p->bregman_tol * p->bregman_tol;
    return du <= tol2 * un && gap <= tol2 * zn;
}

int sisri_sparse_basis_update(sparse_dict *d, const sparse_group *g, size_t ng,
                        const sparse_atom *const *atoms, const size_t *natoms,
                        const sparse_learn_params *p, double *trace, int *iters_done)
{
    bregman w;
    int rc = bregman_init(&w, d, g, ng, atoms, natoms, p);
    if (rc) return rc;
    if (trace) trace[0] = bregman_objective(&w, g, ng, atoms, natoms, p->mu2);
    int k = 0;
    while (k < p->bregman_iters) {
        int done = bregman_step(&w, p);
        k++;
        if (trace) trace[k] = bregman_objective(&w, g, ng, atoms, natoms, p->mu2);
        if (done) break;
    }
    /* Unused bases: their coefficients are decoupled from the rest (zero rows and columns
     * of A^T A), so restoring them afterwards changes nothing else. */
    for (int i = 0; i < w.N; i++) {
        if (w.used[i]) continue;
        size_t o = (size_t)i * (size_t)w.L;
        memcpy(w.u + o, d->b + o, (size_t)w.L * sizeof *w.u);
    }
    memcpy(d->b, w.u, w.nl * sizeof *w.u);
    if (iters_done) *iters_done = k;
    bregman_free(&w);
    return SISR_OK;
}

int sisri_sparse_basis_update_ustep(const sparse_dict *d, const sparse_group *g, size_t ng,
                              const sparse_atom *const *atoms, const size_t *natoms,
                              const sparse_learn_params *p, int iters, double *rhs, double *u)
{
    if (iters < 1 || !rhs || !u) return SISR_E_PARAM;
    bregman w;
    int rc = bregman_init(&w, d, g, ng, atoms, natoms, p);
    if (rc) return rc;
    for (int k = 0; k < iters; k++) (void)bregman_step(&w, p);
    memcpy(rhs, w.rhs, w.nl * sizeof *rhs);
    memcpy(u, w.u, w.nl * sizeof *u);
    bregman_free(&w);
    return SISR_OK;
}

/* ------------------------------------------------------------------ normalisation */

void sisri_sparse_normalise(sparse_dict *d, sparse_atom *const *atoms, const size_t *natoms,
                      size_t nsig)
{
    for (int i = 0; i < d->n; i++) {
        double *b = d->b + (size_t)i * (size_t)d->len;
        double nn = 0.0;
        for (int t = 0; t < d->len; t++) nn += b[t] * b[t];
        double r = sqrt(nn);
        /* the paper's "normalize the basis function in amplitude": without it the L1 terms
         * could be traded against each other by scaling b up and a down without limit */
        int zero = !(r > 0.0);
        double inv = zero ? 0.0 : 1.0 / r;
        for (int t = 0; t < d->len; t++) b[t] = zero ? 1.0 / sqrt((double)d->len) : b[t] * inv;
        for (size_t j = 0; j < nsig; j++)
            for (size_t a = 0; a < natoms[j]; a++) {
                sparse_atom *x = &atoms[j][a];
                for (int q = 0; q < x->nb && q < SPARSE_MAX_K; q++)
                    if (x->basis[q] == i) x->w[q] = zero ? 0.0 : x->w[q] * r;
            }
    }
}

/* The Eq. 4-optimal amplitude of every basis (sparse_learn.h). */
int sisri_sparse_balance(sparse_dict *d, sparse_atom *const *atoms, const size_t *natoms,
                   size_t nsig, double mu1, double mu2, int pad)
{
    if (!d || !d->b || d->n <= 0 || d->len <= 0 || (nsig && (!atoms || !natoms)) ||
        !(mu1 >= 0.0) || !(mu2 >= 0.0))
        return SISR_E_PARAM;
    for (size_t j = 0; j < nsig; j++)
        if (natoms[j] && !atoms[j]) return SISR_E_PARAM;
    dft f;
    int rc = dft_init(&f, d->len, pad);
    if (rc) return rc;
    double *W = calloc((size_t)d->n, sizeof *W);
    fftw_complex *z = fftw_alloc_complex((size_t)f.H);
    if (!W || !z) {
        free(W);
        fftw_free(z);
        dft_free(&f);
        return SISR_E_NOMEM;
    }
    for (size_t j = 0; j < nsig; j++)
        for (size_t a = 0; a < natoms[j]; a++)
            for (int q = 0; q < atoms[j][a].nb && q < SPARSE_MAX_K; q++)
                if (atoms[j][a].basis[q] < d->n) W[atoms[j][a].basis[q]] += fabs(atoms[j][a].w[q]);
    for (int i = 0; i < d->n; i++) {
        double *b = d->b + (size_t)i * (size_t)d->len;
        double nn = 0.0;
        for (int t = 0; t < d->len; t++) nn += b[t] * b[t];
        double nrm = sqrt(nn);
        double r = 1.0;
        int zero = !(nrm > 0.0);
        if (!zero) {
            dft_forward(&f, b, z);
            double phi = spectrum_l1(&f, z);
            double A = mu1 * W[i], B = mu2 * phi; /* the terms at scale r: A / r + B r */
            if (A > 0.0 && B > 0.0) {
                r = sqrt(A / B);
            } else {
                /* the scale is free or pushed to 0 / infinity by Eq. 4: unit norm, if
                 * that costs nothing */
                double ru = 1.0 / nrm;
                double cu = (A > 0.0 ? A / ru : 0.0) + B * ru, c1 = A + B;
                if (cu <= c1) r = ru;
            }
        }
        if (r != 1.0)
            for (int t = 0; t < d->len; t++) b[t] *= r;
        if (r == 1.0 && !zero) continue;
        for (size_t j = 0; j < nsig; j++)
            for (size_t a = 0; a < natoms[j]; a++) {
                sparse_atom *x = &atoms[j][a];
                for (int q = 0; q < x->nb && q < SPARSE_MAX_K; q++)
                    if (x->basis[q] == i) x->w[q] = zero ? 0.0 : x->w[q] / r;
            }
    }
    free(W);
    fftw_free(z);
    dft_free(&f);
    return SISR_OK;
}

/* ------------------------------------------------------------------ alternation */

/* xorshift64* (Vigna): small, fast, good enough for an initial guess; the state lives in
 * the caller so that every call with the same seed gives the same dictionary. */
static uint64_t xorshift64s(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return x * 0x2545F4914F6CDD1Du;
}

static void free_atoms(sparse_atom **atoms, size_t *natoms, size_t nsig)
{
    for (size_t j = 0; j < nsig; j++) {
        free(atoms[j]);
        atoms[j] = NULL;
        natoms[j] = 0;
    }
}

/* Eq. 4's terms of one group that depend on its activations: fidelity + mu1 |a|_1 (buf: the
 * group's signal length). */
static double group_cost(const sparse_dict *d, const sparse_group *g,
                         const sparse_atom *const *atoms, const size_t *natoms, double mu1,
                         double *buf)
{
    double fid, l1a;
    fidelity_terms(d, g, 1, atoms, natoms, buf, &fid, &l1a);
    return fid + mu1 * l1a;
}

/* The activation step over the groups, shared by threads: thread t takes the groups
 * k = t, t + nt, ...; each group's activations go to its own slots, so the result is the
 * same for any thread count. */
#define SOLVE_MAX_THREADS 64
typedef struct {
    sparse_activation_fn solve;
    const sparse_dict *d;
    const sparse_group *g;
    size_t ng;
    const sparse_omp_params *op;
    sparse_atom **cand;
    size_t *ncand;
    int rc[SOLVE_MAX_THREADS];
    int nt;
} solve_all;

static void solve_share(void *arg, int t)
{
    solve_all *sa = arg;
    size_t off = 0;
    sa->rc[t] = SISR_OK;
    for (size_t k = 0; k < sa->ng; off += sa->g[k].m, k++) {
        if (!sa->g[k].m || (int)(k % (size_t)sa->nt) != t) continue;
        int rc = sa->solve(sa->d, sa->g[k].s, sa->g[k].m, sa->g[k].n, sa->op, sa->cand + off,
                           sa->ncand + off, NULL);
        if (rc) {
            sa->rc[t] = rc;
            return;
        }
    }
}

int sisri_sparse_learn(const sparse_group *g, size_t ng, const sparse_learn_params *p,
                 sparse_activation_fn solve, sparse_learn_report_fn report, void *ctx,
                 sparse_dict *dict_out, sparse_atom **atoms_out, size_t *natoms_out)
{
    if (!p || !solve || !dict_out || (ng && !g) || p->iterations < 0) return SISR_E_PARAM;
    if (p->n_basis <= 0 || p->len <= 0 || p->K < 1 || p->K > SPARSE_MAX_K) return SISR_E_PARAM;
    if (p->n_basis > 255) return SISR_E_LIMIT; /* sparse_atom's basis index is a uint8_t */
    dict_out->n = 0;
    dict_out->len = 0;
    dict_out->b = NULL;
    size_t nsig = total_signals(g, ng), nmax = longest_signal(g, ng);
    size_t nl = (size_t)p->n_basis * (size_t)p->len;
    sparse_dict d = {p->n_basis, p->len, malloc(nl * sizeof(double))};
    double *bsave = malloc(nl * sizeof(double));
    double *buf = malloc((nmax ? nmax : 1) * sizeof(double));
    /* atoms: the current activations; cand: the solver's proposal */
    sparse_atom **atoms = calloc(nsig ? nsig : 1, sizeof *atoms);
    sparse_atom **cand = calloc(nsig ? nsig : 1, sizeof *cand);
    size_t *natoms = calloc(nsig ? nsig : 1, sizeof *natoms);
    size_t *ncand = calloc(nsig ? nsig : 1, sizeof *ncand);
    int rc = SISR_OK;
    if (!d.b || !bsave || !buf || !atoms || !cand || !natoms || !ncand) {
        rc = SISR_E_NOMEM;
        goto out;
    }
    rc = check_params(&d, p);
    if (rc) goto out;

    /* Random initialisation (section 5.1): uniform in [-1, 1), then unit norm.  Uniform and
     * not Gaussian: no libm call, so the start is bit-identical on every platform. */
    uint64_t st = p->seed ? p->seed : 0x9E3779B97F4A7C15u; /* xorshift needs a nonzero state */
    for (size_t i = 0; i < nl; i++)
        d.b[i] = (double)(xorshift64s(&st) >> 11) * (2.0 / 9007199254740992.0) - 1.0;
    sisri_sparse_normalise(&d, atoms, natoms, nsig);

    /* the solver charges mu1 per unit of weight, as Eq. 4 does */
    sparse_omp_params op = {.K = p->K, .max_atoms = p->max_atoms, .target_rms = p->target_rms,
                            .mu1 = p->mu1};
    const sparse_atom *const *catoms = (const sparse_atom *const *)atoms;
    const sparse_atom *const *ccand = (const sparse_atom *const *)cand;
    for (int it = 0; it < p->iterations; it++) {
        sparse_learn_report r;
        memset(&r, 0, sizeof r);
        r.iter = it;
        /* 1. activations: the proposal, then per group the better of it and the previous
         * activations (which are consistent with the current, rescaled bases).  Keeping the
         * better makes this step a descent step whatever the solver does; the groups'
         * activation terms of Eq. 4 are separate, so choosing per group is at least as good
         * as choosing globally.  Iteration 0 has nothing to compare with. */
        int nt = p->threads < 1 ? 1 : p->threads > SOLVE_MAX_THREADS ? SOLVE_MAX_THREADS : p->threads;
        solve_all sa = {.solve = solve, .d = &d, .g = g, .ng = ng, .op = &op, .cand = cand,
                        .ncand = ncand, .nt = nt};
        sisri_jobs_run(nt, solve_share, &sa);
        for (int t = 0; t < nt; t++)
            if (sa.rc[t] && !rc) rc = sa.rc[t];
        if (rc) goto out;
        size_t off = 0;
        rc = sisri_sparse_objective(&d, g, ng, ccand, ncand, p->mu1, p->mu2, p->pad, &r.proposed);
        if (rc) goto out;
        off = 0;
        for (size_t k = 0; k < ng; off += g[k].m, k++) {
            if (!g[k].m) continue;
            int keep_prev = 0;
            if (it > 0) {
                double cn = group_cost(&d, &g[k], ccand + off, ncand + off, p->mu1, buf);
                double cp = group_cost(&d, &g[k], catoms + off, natoms + off, p->mu1, buf);
                keep_prev = cp < cn;
            }
            sparse_atom **lose = keep_prev ? cand : atoms;
            size_t *nlose = keep_prev ? ncand : natoms;
            free_atoms(lose + off, nlose + off, g[k].m);
            if (!keep_prev)
                for (size_t j = off; j < off + g[k].m; j++) {
                    atoms[j] = cand[j];
                    natoms[j] = ncand[j];
                    cand[j] = NULL;
                    ncand[j] = 0;
                }
            r.groups_kept += (size_t)keep_prev;
        }
        rc = sisri_sparse_objective(&d, g, ng, catoms, natoms, p->mu1, p->mu2, p->pad,
                              &r.after_activations);
        if (rc) goto out;
        /* 2. basis update, kept only if it does not raise Eq. 4 */
        memcpy(bsave, d.b, nl * sizeof *bsave);
        rc = sisri_sparse_basis_update(&d, g, ng, catoms, natoms, p, NULL, &r.bregman_iters);
        if (rc) goto out;
        rc = sisri_sparse_objective(&d, g, ng, catoms, natoms, p->mu1, p->mu2, p->pad, &r.after_basis);
        if (rc) goto out;
        if (r.after_basis.total > r.after_activations.total) {
            memcpy(d.b, bsave, nl * sizeof *bsave);
            r.after_basis = r.after_activations;
            r.basis_rejected = 1;
        }
        /* 3. amplitude normalisation that minimises Eq. 4 over the bases' scales */
        rc = sisri_sparse_balance(&d, atoms, natoms, nsig, p->mu1, p->mu2, p->pad);
        if (rc) goto out;
        rc = sisri_sparse_objective(&d, g, ng, catoms, natoms, p->mu1, p->mu2, p->pad,
                              &r.after_normalise);
        if (rc) goto out;
        if (it == p->iterations - 1) {
            /* the returned scale convention: unit norm, after the descent */
            sisri_sparse_normalise(&d, atoms, natoms, nsig);
            rc = sisri_sparse_objective(&d, g, ng, catoms, natoms, p->mu1, p->mu2, p->pad,
                                  &r.final_unit);
            if (rc) goto out;
            r.last = 1;
        }
        if (report && report(ctx, &r)) {
            rc = SISR_E_INTERRUPTED;
            goto out;
        }
    }
    if (p->iterations == 0) sisri_sparse_normalise(&d, atoms, natoms, nsig); /* already unit norm */

    *dict_out = d;
    d.b = NULL;
    if (atoms_out && natoms_out) {
        for (size_t j = 0; j < nsig; j++) {
            atoms_out[j] = atoms[j];
            natoms_out[j] = natoms[j];
            atoms[j] = NULL;
            natoms[j] = 0;
        }
    }
out:
    if (atoms && natoms) free_atoms(atoms, natoms, nsig);
    if (cand && ncand) free_atoms(cand, ncand, nsig);
    free(atoms);
    free(natoms);
    free(cand);
    free(ncand);
    free(d.b);
    free(bsave);
    free(buf);
    return rc;
}
