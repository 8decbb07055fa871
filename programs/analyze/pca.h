/*
 * pca.h - the two baselines of paper section 5.4: principal component analysis and sparse
 * PCA of the length-normalised segments (an N x D data matrix, one segment per row), the
 * segments then described by their scores on q components.
 *
 * PCA: the right singular vectors of the column-centred matrix (LAPACKE_dgesdd), i.e. the
 * eigenvectors of the covariance Sigma = Xc^T Xc / N, largest eigenvalue first.
 *
 * Sparse PCA: each component maximises v^T Sigma' v over unit vectors v with at most `card`
 * non-zero entries, Sigma' the covariance deflated by the components before it (projection
 * deflation: Sigma' = (I - Q Q^T) Sigma (I - Q Q^T), Q an orthonormal basis of the earlier
 * loadings).  The paper used d'Aspremont et al.'s semidefinite relaxation (its ref. [10]);
 * each iteration of that costs an eigendecomposition of a D x D matrix (D = channels x 32,
 * about 4000 here), so sisr uses the truncated power method (Yuan and Zhang, JMLR 2013) for
 * the same cardinality-constrained problem: v <- T_card(Sigma' v) / |.|, T_card keeping the
 * card entries of largest magnitude, started from the component's leading eigenvector
 * (power iterations on Sigma' from the PCA loading).  card = D gives PCA back.
 *
 * Loadings have a sign fixed for determinism: the entry of largest magnitude is positive.
 */
#ifndef SISR_ANALYZE_PCA_H
#define SISR_ANALYZE_PCA_H

/* X: N x D row-major.  On success mean[D] holds the column means, V[q * D] the q loadings
 * (row c: component c, unit norm) and var[q] (may be NULL) the variance each explains
 * (v^T Sigma' v).  q <= min(N, D).  Return 0, or -1 (bad sizes, out of memory, LAPACK
 * failure). */
int an_pca(const double *X, int N, int D, int q, double *mean, double *V, double *var);
int an_spca(const double *X, int N, int D, int q, int card, double *mean, double *V, double *var);

/* Scores: Z[i * q + c] = (X_i - mean) . V_c. */
void an_project(const double *X, int N, int D, const double *mean, const double *V, int q,
                double *Z);

#endif
