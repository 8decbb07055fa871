/*
 * transform_quantise.h - step 4 of the block pipeline for a TRANSFORM clip (SPEC.md 6.10):
 * every channel of the block through the wavelet, its coefficients quantised with the
 * block's step (g times the channel's class step: a dead zone for details), the decoder's
 * reconstruction simulated exactly, and a correction wherever a value's text would leave
 * its class bound (the hard bound).  g is searched so that the block's mean absolute
 * rotation error, on exactly the text the decoder writes, is the clip's target or just
 * below it (the bytes fall as g grows).
 */
#ifndef SISR_TRANSFORM_QUANTISE_H
#define SISR_TRANSFORM_QUANTISE_H

#include <stddef.h>
#include <stdint.h>

#include "block.h"

typedef struct {
    double g;                /* the block's transform step factor */
    int L, rho;              /* levels asked for, reconstruction offset (64ths) */
    wl_bands lay;
    int64_t *q;              /* codes, channel-major n x C */
    int64_t *corr;           /* corrections, channel-major */
    unsigned char *has_corr; /* per channel: any correction */
    int nunits;              /* branch units (block.h) and, per unit, its joint mixing (6.11) */
    int *unit_ch, *unit_size;
    unsigned char *mixed;
    int64_t *quat;           /* 4 per unit */
    double *R;               /* 9 per unit: the decoder's matrix */
    double mean_error;       /* out: the block's mean absolute rotation error (text) */
} wl_block;

int sisri_wl_block_alloc(wl_block *b, size_t n, int C);
void sisri_wl_block_free(wl_block *b);

/* orig: the file's values, cont: on the continuous branch (both frame-major n x C); y: the
 * sparse model's values (channel-major, MODEL_BLOCK) or NULL: the transform then codes
 * cont - y and the decoder adds y last (SPEC.md 6.8, 6.10); dec: the decoded continuous
 * values (frame-major).  SISR_E_LIMIT for a value out of the coder's range, SISR_E_GENERIC
 * if the bound check fails (a bug), SISR_E_NOMEM. */
int sisri_transform_quantise(const clip_desc *clip, const double *orig, const double *cont,
                             const block_branch *br, size_t n, const double *y, wl_block *wb,
                             double *dec);

/* The mean absolute error of the block's rotation values on the decoded text (dec: the
 * decoded continuous values, frame-major); 0 without rotation channels. */
double sisri_block_mean_rot_error(const clip_desc *clip, const double *orig, const double *dec,
                                  const block_branch *br, size_t n);

#endif
