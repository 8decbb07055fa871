/*
 * sparse.h - the shift-invariant sparse model of Li, Fermüller, Aloimonos and Ji (paper in
 * ../shared/paper, sections 3 to 5): each channel s (a joint-angle time series, unwrapped,
 * at the normalised rate) is approximated as a sum of shifted, non-negatively weighted copies
 * of a few short basis functions b_i shared by all channels and clips:
 *
 *     s ~ sum_k sum_{q < K} w_kq * b_{i_kq}(t - t_k),   w_kq >= 0          (Eq. 1-3)
 *
 * An *activation* is one time t_k at which up to K bases fire together ("coherent"), each
 * with its own weight.  In batch mode the activation times are shared by a group of signals
 * (the channels of one joint), each signal with its own bases and weights at those times.
 *
 * This header is the contract between the encoder-only fitting and learning code (OMP in
 * lib/compress, Split Bregman in lib/dictbuilder) and the decoder's reconstruction.
 */
#ifndef SISR_SPARSE_H
#define SISR_SPARSE_H

#include <stddef.h>
#include <stdint.h>

#ifndef SISR_EXPERIMENTAL
#define SISR_EXPERIMENTAL
#endif
#include "sisr_experimental.h"

#define SPARSE_MAX_K SISR_X_MAX_K /* bases per activation (paper: 4) */

/* N basis functions of L samples each, row-major: b[i * len + t] (sisr_experimental.h). */
typedef sisr_x_bases sparse_dict;

/* One activation of one signal: start time t (the basis sample 0 lands on signal sample t;
 * t may be negative down to -(len - 1) so that a basis can overhang the start) and nb <= K
 * bases with non-negative weights. */
typedef sisr_x_atom sparse_atom;

/* Reconstruction (decoder side, sparse.c): out[0..n) = sum over atoms of w * b(t - t_k),
 * samples of a basis that fall outside [0, n) are dropped.  out is overwritten. */
void sisri_sparse_reconstruct(const sparse_dict *d, const sparse_atom *atoms, size_t natoms,
                        double *out, size_t n);

#endif
