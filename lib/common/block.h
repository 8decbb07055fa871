/*
 * block.h - coding of one block of frames: the unit of random access.
 *
 * Pipeline of a block (encoder; the decoder runs it backwards):
 *   1. Euler branch tracking (branch.c): each rotation channel is moved onto a continuous
 *      branch: 360-degree wraps removed, and for a joint with three distinct rotation axes
 *      the switches between the two equivalent triples (a, b, c) ~ (a+180, 180-b, c+180)
 *      undone.  Where the file wraps or flips is coded exactly, so the decoder restores the
 *      very triple and range the file had.
 *   2. Lossy: error-bounded (SZ-style) quantisation of prediction residuals with bin 2e'
 *      (e' = e less the output rounding margin).  Lossless: each token's exact decimal
 *      mantissa and exponent, residuals against the prediction rounded to its grid.
 *   3. Per channel the cheapest of: constant, previous value, order-2, multilevel
 *      interpolation with 2^2..2^6 anchors (predict.h); residuals range coded (intcode.h).
 *   4. Lossless only: the spelling of every token and the whitespace between them.
 * All of a block's streams share one range coder whose models start fresh in every block.
 */
#ifndef SISR_BLOCK_H
#define SISR_BLOCK_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "bvh.h"
#include "bytes.h"
#include "intcode.h"
#include "predict.h"
#include "token.h"
#include "wavelet.h"

typedef struct {
    unsigned char kind;    /* BVH_XPOS..BVH_ZROT */
    unsigned char role;    /* SISR_ROLE_* */
    unsigned char out_dec; /* lossy: decimals written */
    double bound;          /* lossy: guaranteed max absolute error */
    double step;           /* lossy: quantiser step */
    double max_step;       /* flag FK: the largest step a block's scale may give (SPEC.md 5.1) */
    short fk_k, fk_m;      /* flag FK: bound 2^(fk_k / 8), largest bound 2^(fk_m / 8) */
    int triple;            /* TRIPLE roles: index of the triple's first channel */
} clip_channel;

typedef struct {
    int lossless;
    int eol;               /* BVH_EOL_*: the line ending of lossy motion lines */
    int nchannels;
    clip_channel *ch;
    int block_scale;       /* flag FK: every block payload carries a step scale (SPEC.md 5.2) */
    int transform;         /* flag TRANSFORM: blocks carry a transform step (SPEC.md 5.2, 6.10) */
    int zeros;             /* flag ZEROS: lossless channels carry trailing zeros (SPEC.md 6.7) */
    int playback;          /* flag PLAYBACK: blocks in the playback coding (SPEC.md 6.12) */
    double mean_target;    /* encoder, TRANSFORM: the mean rotation error aimed at, degrees */
    int scale_q;           /* encoder: the scale its block is written with (-128..127) */
} clip_desc;

/* Flag FK (SPEC.md 5.2): the step factor F(q) = 2^(q/8) of a block's scale q, exactly as the
 * format defines it (a binary64 constant times a power of two), and the block's channels:
 * step min(step F(q), max_step), bound step / 2 + 10^-decimals (what the rounding of the
 * quantiser and of the text leave).  out: nchannels entries. */
#define SISR_BLOCK_SCALE_MIN (-128)
#define SISR_BLOCK_SCALE_MAX 127
double sisri_block_scale_factor(int q);
/* Flag FK: a class (SPEC.md 5.1) from its decimals d and ladder indices k <= m: bound
 * F(k), step 2 (F(k) - 10^-d), max_step 2 (F(m) - 10^-d).  SISR_OK, or SISR_E_CORRUPT for
 * values a file may not hold. */
#define SISR_FK_LADDER_MAX 320
int sisri_fk_class(clip_channel *ch, unsigned d, int k, int m);
void sisri_block_scale_channels(const clip_desc *clip, int q, clip_channel *out);

/* The value a lossy sample's text holds (SPEC.md 6.6, 7.2): the continuous value v back on
 * its branch (sigma, a), rounded to the decimals of scale = 10^d, as strtod reads it back. */
static inline double sisri_written_value(int sigma, int32_t a, double v, double scale)
{
    return (double)llround((sigma * v + 180.0 * a) * scale) / scale;
}

/* 10^d for d = 0..9 (the decimals of a lossy channel), exact. */
static inline double sisri_pow10_small(unsigned d)
{
    static const double P10[10] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    return P10[d];
}

/* llround(y) (half away from zero) for |y| < 9.2e18, without the library call: below 2^52, y
 * minus its integer part is exact; above, y is an integer. */
static inline int64_t sisri_round_half_away(double y)
{
    int64_t m = (int64_t)y;
    double frac = y - (double)m;
    return m + (frac >= 0.5) - (frac <= -0.5);
}

/* A lossy value o with d decimals as a float, the way the text spells it: round(o 10^d) / 10^d,
 * one correctly rounded division while the integer is exact in binary64 (what strtod of the
 * text gives), then rounded to float.  -1 (nothing written) when the integer is too large for
 * that, else 0. */
static inline int sisri_text_float(double o, unsigned d, float *out)
{
    static const double INV10[10] = {1, 1 / 1e1, 1 / 1e2, 1 / 1e3, 1 / 1e4,
                                     1 / 1e5, 1 / 1e6, 1 / 1e7, 1 / 1e8, 1 / 1e9};
    double p10 = sisri_pow10_small(d), y = o * p10;
    if (!(y < 9007199254740992.0 && y > -9007199254740992.0)) return -1;
    double m = (double)sisri_round_half_away(y);
    /* m * (1 / 10^d) is within two units in the last place of the quotient, so it rounds to
     * the same float unless it lies within a few units of a float's rounding boundary (bits
     * 0..28 of the mantissa near 2^28): only then is the division done */
    double q = m * INV10[d];
    uint64_t bits;
    memcpy(&bits, &q, sizeof bits);
    if ((bits & ((UINT64_C(1) << 29) - 1)) - ((UINT64_C(1) << 28) - 8) <= 16) q = m / p10;
    *out = (float)q;
    return 0;
}

/* Residual context classes. */
enum { CLS_ROT = 0, CLS_POS = 1, CLS_SCI = 2, CLS_N = 3 };

static inline int kind_class(const clip_channel *ch)
{
    return BVH_IS_ROT(ch->kind) ? CLS_ROT : CLS_POS;
}

typedef struct {
    rc_prob res_zero[CLS_N][PRED_CTX_LEVELS][IC_BUCKETS]; /* residual == 0? */
    ic_model res[CLS_N][PRED_CTX_LEVELS];                  /* sign and magnitude */
    ic_model konst, brk, xdelta, vlen, seplen;
    rc_prob mode[1 << PRED_MODE_BITS];
    rc_prob br_changed[2], br_flip[2];
    rc_prob style_same[2], style_tree[1 << TOKEN_STYLE_BITS];
    rc_prob zeros[1 << TOKEN_ZEROS_BITS];
    rc_prob vbyte[256], sepbyte[256];
    rc_prob sep_same[2];
    /* sparse model (model.h) */
    ic_model mseg, mcount, mtime, mw, mstr;
    rc_prob muse[1], mform[1], mnb[8], mid[64];
    /* transform channels (wavelet.h, SPEC.md 6.10) */
    rc_prob w_det[2], w_zero[WL_ZERO_CTX], w_corr[1], w_czero[IC_BUCKETS], w_mix[1];
    ic_model w_mag[WL_MAG_CTX], w_a0, w_ad, w_cres, w_quat;
} block_models;

void sisri_block_models_init(block_models *m);

/* Branch state of every channel of every frame: o = sigma * c + 180 * a. */
typedef struct {
    int32_t *a;
    int8_t *sigma;
} block_branch;

/* Output of a decoded block: its BVH text. */
typedef struct {
    char *text;
    size_t len, cap;
} block_text;

void sisri_block_text_free(block_text *t);

struct sisr_x_bases;
struct model_params_s;
struct model_segments_s;

/* A block coded with the sparse model (a MODEL_BLOCK section, SPEC.md 6.8). */
typedef struct {
    const struct sisr_x_bases *dict;
    /* encoder only (model_enc.h) */
    const struct model_params_s *params;
    const struct model_segments_s *seg; /* the block's action segments */
    int force;                   /* keep every proposed activation (--method sisr) */
    size_t kept_channels;        /* out: channels that kept the model */
    size_t model_bytes;          /* out: bytes of the model syntax (activations) */
} block_model_opt;

/* Shared helpers (block_common.c). */
int sisri_block_text_reserve(block_text *t, size_t extra);
/* Appends the canonical text of n decoded frames (v: frame-major continuous values, br
 * their branches); SISR_OK, SISR_E_NOMEM, or SISR_E_CORRUPT for a value the text cannot
 * hold. */
int sisri_block_render_lossy(const clip_desc *clip, const double *v, const block_branch *br,
                       size_t n, block_text *out);
/* The same from each channel's integers round(o 10^d) (channel c's frame t at
 * [c * stride + t] of m, or of m32 when m is NULL); SISR_OK or SISR_E_NOMEM. */
int sisri_block_render_ints(const clip_desc *clip, const int64_t *m, const int32_t *m32,
                            size_t stride, size_t n, block_text *out);
int sisri_branch_units(const clip_desc *clip, int *unit_ch, int *unit_size);
/* The kind, role and triple of every channel of d (d->ch: h->nchannels entries, zeroed by the
 * caller) from the skeleton: a joint's three rotation channels of distinct axes are a
 * Tait-Bryan triple (roles first, middle, last), any other rotation a lone angle. */
void sisri_clip_desc_roles(clip_desc *d, const sisr_skeleton *h);

#endif
