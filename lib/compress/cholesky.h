/*
 * cholesky.h - the encoder's dense symmetric positive-definite solves (sparse coding's
 * passive-set refits, Split Bregman's u-step), in plain C.
 *
 * Why not LAPACK: these systems are small (a few to a few hundred unknowns), the encoder's
 * bytes must not depend on how a threaded BLAS splits the work, and OpenBLAS's allocator
 * maps a 128 MiB buffer on its first call and retries forever when it cannot (issue 13: a
 * hang under `ulimit -v`).  A textbook Cholesky is deterministic, fast enough here and never
 * allocates.
 */
#ifndef SISR_CHOLESKY_H
#define SISR_CHOLESKY_H

#include <stddef.h>

/* Factor the symmetric n x n matrix a (row-major; only the lower triangle is read) into
 * L L^T in place: afterwards a[i * n + k], k <= i, holds L.  Returns 0, or -1 if the matrix
 * is not numerically positive definite (or holds NaN). */
int sisri_chol_factor(double *a, size_t n);

/* Solve L L^T x = b in place (b becomes x), L from sisri_chol_factor. */
void sisri_chol_solve(const double *l, size_t n, double *b);

#endif
