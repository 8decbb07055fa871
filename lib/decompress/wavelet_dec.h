/* wavelet_dec.h - decoding one transform channel (wavelet_dec.c, SPEC.md 6.10). */
#ifndef SISR_WAVELET_DEC_H
#define SISR_WAVELET_DEC_H

#include "block.h"

/* A transform channel's codes into q[0..n) and its samples into v[0..n): approximation,
 * details (when the channel's detail flag says so), inverse transform; its corrections into
 * corr[0..n) (returns 1), or none (returns 0): the caller adds them once the block's joints
 * are mixed (SPEC.md 6.10, 6.11).  xq: the codes of the block's last channel with details,
 * or NULL; *det: in, that flag of the previous transform channel (1 before the first), out,
 * this channel's.  tmp: n doubles.  A coder that runs out (or an approximation that
 * overflows) sets d->over. */
int sisri_wl_channel_decode(rc_dec *d, block_models *md, const wl_bands *lay, double step, int rho,
                            int *det, int64_t *q, const int64_t *xq, double *v, double *tmp,
                            int64_t *corr);

#endif
