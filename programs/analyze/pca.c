/*
 * pca.c - PCA by LAPACK's SVD and sparse PCA by the truncated power method (pca.h).
 */
#include "pca.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static double *centred(const double *X, int N, int D, double *mean)
{
    double *A = malloc((size_t)N * (size_t)D * sizeof *A);
    if (!A) return NULL;
    for (int j = 0; j < D; j++) mean[j] = 0.0;
    for (int i = 0; i < N; i++)
        for (int j = 0; j < D; j++) mean[j] += X[(size_t)i * D + j];
    for (int j = 0; j < D; j++) mean[j] /= (double)N;
    for (int i = 0; i < N; i++)
        for (int j = 0; j < D; j++) A[(size_t)i * D + j] = X[(size_t)i * D + j] - mean[j];
    return A;
}

static void fix_sign(double *v, int D)
{
    int arg = 0;
    for (int j = 1; j < D; j++)
        if (fabs(v[j]) > fabs(v[arg])) arg = j;
    if (v[arg] < 0)
        for (int j = 0; j < D; j++) v[j] = -v[j];
}

static int check_sizes(int N, int D, int q)
{
    return N >= 1 && D >= 1 && q >= 1 && q <= (N < D ? N : D);
}

/* Leading q right singular vectors of the centred A (N x D), into V (q x D); A destroyed. */
static int svd_loadings(double *A, int N, int D, int q, double *V, double *var)
{
    int k = N < D ? N : D;
    double *s = malloc((size_t)k * sizeof *s);
    double *Vt = malloc((size_t)k * (size_t)D * sizeof *Vt);
    int ret = -1;
    if (s && Vt) {
        /* U is not wanted: jobz 'O' overwrites A with it (N >= D) or returns Vt in A (N < D);
         * 'S' keeps it simple at the cost of an N x k array */
        double *U = malloc((size_t)N * (size_t)k * sizeof *U);
        if (U && LAPACKE_dgesdd(LAPACK_ROW_MAJOR, 'S', N, D, A, D, s, U, k, Vt, D) == 0) {
            for (int c = 0; c < q; c++) {
                memcpy(V + (size_t)c * D, Vt + (size_t)c * D, (size_t)D * sizeof *V);
                fix_sign(V + (size_t)c * D, D);
                if (var) var[c] = s[c] * s[c] / (double)N;
            }
            ret = 0;
        }
        free(U);
    }
    free(s);
    free(Vt);
    return ret;
}

int an_pca(const double *X, int N, int D, int q, double *mean, double *V, double *var)
{
    if (!check_sizes(N, D, q)) return -1;
    double *A = centred(X, N, D, mean);
    if (!A) return -1;
    int rc = svd_loadings(A, N, D, q, V, var);
    free(A);
    return rc;
}

/* out = (I - Q Q^T) x, Q: nq orthonormal rows of D. */
static void deflate(const double *Q, int nq, int D, const double *x, double *out)
{
    if (out != x) memcpy(out, x, (size_t)D * sizeof *out);
    for (int c = 0; c < nq; c++) {
        const double *qc = Q + (size_t)c * D;
        double dot = 0.0;
        for (int j = 0; j < D; j++) dot += qc[j] * out[j];
        for (int j = 0; j < D; j++) out[j] -= dot * qc[j];
    }
}

/* out = Sigma' v = P A^T A P v / N (A centred, N x D), tmp: N doubles, pv: D doubles. */
static void sigma_apply(const double *A, int N, int D, const double *Q, int nq, const double *v,
                        double *out, double *tmp, double *pv)
{
    deflate(Q, nq, D, v, pv);
    cblas_dgemv(CblasRowMajor, CblasNoTrans, N, D, 1.0, A, D, pv, 1, 0.0, tmp, 1);
    cblas_dgemv(CblasRowMajor, CblasTrans, N, D, 1.0, A, D, tmp, 1, 0.0, out, 1);
    for (int j = 0; j < D; j++) out[j] /= (double)N;
    deflate(Q, nq, D, out, out);
}

static double normalise(double *v, int D)
{
    double s = 0.0;
    for (int j = 0; j < D; j++) s += v[j] * v[j];
    s = sqrt(s);
    if (s > 0)
        for (int j = 0; j < D; j++) v[j] /= s;
    return s;
}

typedef struct {
    double mag;
    int j;
} mag_idx;

static int mag_cmp(const void *a, const void *b)
{
    const mag_idx *x = a, *y = b;
    if (x->mag != y->mag) return x->mag < y->mag ? 1 : -1;
    return x->j - y->j; /* ties: the lower index, for determinism */
}

/* Keeps the card entries of largest magnitude. */
static void truncate_card(double *v, int D, int card, mag_idx *work)
{
    if (card >= D) return;
    for (int j = 0; j < D; j++) work[j] = (mag_idx){fabs(v[j]), j};
    qsort(work, (size_t)D, sizeof *work, mag_cmp);
    for (int r = card; r < D; r++) v[work[r].j] = 0.0;
}

int an_spca(const double *X, int N, int D, int q, int card, double *mean, double *V, double *var)
{
    if (!check_sizes(N, D, q) || card < 1) return -1;
    if (card > D) card = D;
    double *A = centred(X, N, D, mean);
    double *A2 = A ? malloc((size_t)N * (size_t)D * sizeof *A2) : NULL;
    double *P = malloc((size_t)q * (size_t)D * sizeof *P);    /* PCA loadings: the starts */
    double *Q = malloc((size_t)q * (size_t)D * sizeof *Q);    /* orthonormal basis so far */
    double *v = malloc((size_t)D * sizeof *v), *w = malloc((size_t)D * sizeof *w);
    double *pv = malloc((size_t)D * sizeof *pv), *tmp = malloc((size_t)N * sizeof *tmp);
    mag_idx *work = malloc((size_t)D * sizeof *work);
    int ret = -1;
    if (!A || !A2 || !P || !Q || !v || !w || !pv || !tmp || !work) goto done;
    memcpy(A2, A, (size_t)N * (size_t)D * sizeof *A2);
    if (svd_loadings(A2, N, D, q, P, NULL) != 0) goto done;
    for (int c = 0; c < q; c++) {
        /* start: the leading eigenvector of the deflated covariance, by power iterations
         * from the c-th PCA loading (which it equals when nothing was deflated yet) */
        deflate(Q, c, D, P + (size_t)c * D, v);
        if (normalise(v, D) == 0.0) {
            for (int j = 0; j < D; j++) v[j] = 0.0;
            v[c % D] = 1.0;
        }
        for (int it = 0; it < 100; it++) {
            sigma_apply(A, N, D, Q, c, v, w, tmp, pv);
            if (normalise(w, D) == 0.0) break;
            double diff = 0.0;
            for (int j = 0; j < D; j++) diff += fabs(w[j] - v[j]);
            memcpy(v, w, (size_t)D * sizeof *v);
            if (diff < 1e-12) break;
        }
        truncate_card(v, D, card, work);
        normalise(v, D);
        for (int it = 0; it < 500; it++) {
            sigma_apply(A, N, D, Q, c, v, w, tmp, pv);
            truncate_card(w, D, card, work);
            if (normalise(w, D) == 0.0) break;
            double diff = 0.0;
            for (int j = 0; j < D; j++) diff += fabs(w[j] - v[j]);
            memcpy(v, w, (size_t)D * sizeof *v);
            if (diff < 1e-13) break;
        }
        fix_sign(v, D);
        memcpy(V + (size_t)c * D, v, (size_t)D * sizeof *V);
        if (var) {
            sigma_apply(A, N, D, Q, c, v, w, tmp, pv);
            double s = 0.0;
            for (int j = 0; j < D; j++) s += v[j] * w[j];
            var[c] = s;
        }
        /* extend the orthonormal basis by the new loading */
        deflate(Q, c, D, v, Q + (size_t)c * D);
        if (normalise(Q + (size_t)c * D, D) == 0.0)
            for (int j = 0; j < D; j++) Q[(size_t)c * D + j] = 0.0;
    }
    ret = 0;
done:
    free(A);
    free(A2);
    free(P);
    free(Q);
    free(v);
    free(w);
    free(pv);
    free(tmp);
    free(work);
    return ret;
}

void an_project(const double *X, int N, int D, const double *mean, const double *V, int q,
                double *Z)
{
    for (int i = 0; i < N; i++)
        for (int c = 0; c < q; c++) {
            double s = 0.0;
            for (int j = 0; j < D; j++) s += (X[(size_t)i * D + j] - mean[j]) * V[(size_t)c * D + j];
            Z[(size_t)i * q + c] = s;
        }
}
