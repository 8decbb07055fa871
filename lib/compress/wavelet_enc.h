/* wavelet_enc.h - the encoder's half of the transform coding (wavelet_enc.c, SPEC.md 6.10):
 * the forward transform and the entropy coding of one transform channel. */
#ifndef SISR_WAVELET_ENC_H
#define SISR_WAVELET_ENC_H

#include "block.h"
#include "rc_enc.h"

/* In place: samples x[0..n) to coefficients in the layout lay; tmp: n doubles.  The inverse
 * (wavelet.h) undoes it to rounding. */
void sisri_wl_forward(const wl_bands *lay, double *x, double *tmp);

/* Codes one transform channel exactly as sisri_wl_channel_decode reads it: codes q[0..n),
 * xq and *det as there; corr: the n corrections, or NULL when there are none. */
void sisri_wl_channel_encode(rc_enc *e, block_models *md, const wl_bands *lay, int *det,
                             const int64_t *q, const int64_t *xq, const int64_t *corr);

/* Does q have a non-zero detail code? */
int sisri_wl_has_details(const wl_bands *lay, const int64_t *q);

#endif
