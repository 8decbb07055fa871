/*
 * sparse_omp.h - activations by coherent non-negative batch OMP (paper Eq. 9, section 3.3.1).
 * Encoder-only (sparse_omp.c).
 *
 * Greedy: at each step pick the (time, basis) atom that most reduces the residual of the
 * group of signals, add up to K bases at that time (each signal its own), refit all weights
 * of the support with non-negativity (NNLS), update the residual locally (only the
 * neighbourhood of the new atom changes), and stop at the residual target or the atom budget.
 *
 * With mu1 > 0 every step is a descent step of the group's part of Eq. 4 / Eq. 9,
 *     J(a) = sum_j |s_j - sum_k a_k^j b_k|_2^2 + mu1 |a|_1
 * (fidelity squared, as in sparse_learn.h): the refit minimises J over the refitted weights
 * (non-negative lasso instead of NNLS) and an atom is kept only if J drops, i.e. if its
 * reduction of the squared residual exceeds mu1 times the weight it adds (see
 * sparse_omp_enc.c).  mu1 = 0 is the plain greedy of the residual (bit-identical to the
 * solver before mu1 existed).
 */
#ifndef SISR_SPARSE_OMP_H
#define SISR_SPARSE_OMP_H

#include "sparse.h"

typedef sisr_x_omp_params sparse_omp_params; /* K, max_atoms, target_rms, mu1 */

/* Signals S: m signals of n samples, row-major S[j * n + t] (the channels of one joint, or
 * m = 1).  They share activation times; each signal has its own bases and weights.
 * On success atoms[j] (malloc'ed, caller frees each) holds natoms[j] activations of signal
 * j, sorted by time, and residual (m * n, may be NULL) the remaining S - reconstruction.
 * Returns SISR_OK or a negative sisr_error. */
int sisri_sparse_omp_batch(const sparse_dict *d, const double *S, size_t m, size_t n,
                     const sparse_omp_params *p, sparse_atom **atoms, size_t *natoms,
                     double *residual);

#endif
