/*
 * quantise.h - step 4 of the block pipeline (block.h): every value of a block onto the
 * integers the entropy coder codes, with the predictor of fewest estimated bits.
 *
 *   lossy:    SZ-style error-bounded quantisation along each predictor's coding order: a
 *             residual is round((x - p) / step) against the prediction p from already
 *             decoded values, so each decoded value p + r step lies within step / 2 of x
 *             (CONST when the whole channel fits within half a step); the bound is then
 *             checked on exactly the text the decoder will write;
 *   lossless: every token as (mantissa, exponent, style) on the continuous branch, or
 *             verbatim (token_enc.h), then the predictor.
 *
 * The estimates (cost_*) are the empirical entropy of the residual tokens per context
 * level, which tracks what the adaptive coder spends; the model pruning (model_prune.c)
 * uses the same estimates to decide where the sparse model pays.
 */
#ifndef SISR_QUANTISE_H
#define SISR_QUANTISE_H

#include <stddef.h>
#include <stdint.h>

#include "block.h"
#include "bvh.h"
#include "predict.h"

/* Per-channel scratch, reused across the channels of a block. */
typedef struct {
    int64_t *m;     /* grid integers */
    double *v;      /* their values */
    int *x;         /* lossless: decimal exponents */
    unsigned *style;
    uint32_t *idx;
    uint8_t *lvl;
} scratch;


void sisri_scratch_free(scratch *s);
int sisri_scratch_alloc(scratch *s, size_t n); /* 0 or -1 (out of memory) */

/* Estimated bits of a channel under `mode`: s->m holds its integers and s->v their values
 * (style: lossless styles, verbatim tokens skipped; NULL for lossy). */
int sisri_choose_mode(scratch *s, size_t n, int lossless, double step, const unsigned *style);
/* Grid integer of the prediction p for sample t. */
int64_t sisri_predicted(const scratch *s, int lossless, double step, double p, size_t t);

/* One lossy channel x (continuous values, n) quantised: its mode (PRED_CONST: *konst, the
 * value on a grid of step / 2) and its residuals r[] in coding order; the decoded values in
 * s->v.  s->lvl holds the coding levels for the entropy coder. */
int sisri_quantise_lossy_channel(const clip_channel *ch, const double *x, size_t n, scratch *s,
                                 int64_t *r, int64_t *konst);
/* The estimated bits the quantisation of x would cost (its own choice of predictor), and
 * under one given predictor: what the model pruning compares. */
double sisri_lossy_channel_bits(const clip_channel *ch, const double *x, size_t n, scratch *s,
                                int64_t *r);
double sisri_lossy_mode_bits(const clip_channel *ch, int mode, const double *x, size_t n,
                             scratch *s, int64_t *r);
/* The predictor of fewest estimated bits for x, and those bits. */
int sisri_best_mode(const clip_channel *ch, const double *x, size_t n, scratch *s, int64_t *r,
                    uint64_t *bits);

/* The lossy channels of a block quantised: for channel c (channel-major arrays) its mode,
 * konst and the residuals r[c n ..]; dec (frame-major n x C) the decoded continuous values
 * (model y added back when y is given).  SISR_E_LIMIT for a value out of the coder's range,
 * SISR_E_GENERIC if the bound check on the decoder's text fails (a bug). */
typedef struct {
    int *mode;
    int64_t *konst;
    int64_t *r;
    uint8_t *lvl;        /* coding levels, channel-major like r */
} quantised;
int sisri_quantise_lossy(const clip_desc *clip, const double *orig, const double *cont,
                         const block_branch *br, size_t n, const double *y, scratch *s,
                         quantised *q, double *dec);

/* The tokens of a lossless block: channel-major (m, x, style, value) of every value, the
 * predictor of each channel in mode[].  m and x are the coded ones: with flag ZEROS
 * m_c / 10^z at x + z where x + z <= 0, z in zeros[] (SPEC.md 6.7); xw the exponents as
 * written.  SISR_E_LIMIT for a verbatim token too long. */
typedef struct {
    int64_t *m;
    int *x, *xw;
    unsigned *style;
    double *v;
    int *mode;
    int *zeros;
} tokens;
int sisri_tokenise(const clip_desc *clip, const bvh_block_text *txt, const block_branch *br,
                   size_t n, scratch *s, tokens *tk);

#endif
