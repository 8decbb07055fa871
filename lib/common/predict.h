/*
 * predict.h - the predictors of the error-bounded coder, on integer grids.
 *
 * A channel of a block is a sequence of integers M[t] on a grid: the value is
 * v[t] = M[t] * step (lossy: the quantiser step, 2e less the output rounding margin) or
 * v[t] = M[t] * 10^X[t] (lossless: the token's own decimal exponent).  Each sample is predicted
 * from already coded values, p, and the residual M[t] - round(p / grid[t]) is entropy coded.
 * Because the decoder rebuilds exactly the same v[], the error is the grid rounding alone:
 * |v - x| <= step / 2 for every sample, a guarantee rather than a statistic.
 *
 * Predictors:
 *   PRED_PREV    p = v[t-1]                       (constant runs, repeated noise values)
 *   PRED_ORDER2  p = 2 v[t-1] - v[t-2]            (the classic linear predictor)
 *   PRED_INTERP  SZ3-style multilevel interpolation: anchors every 2^L samples coded first
 *                (order 2 along the anchors), then the midpoints of each level by cubic
 *                interpolation (-1, 9, 9, -1)/16 from decoded neighbours, linear at the edges.
 *                At 120 fps the channels are heavily oversampled, which this exploits.
 */
#ifndef SISR_PREDICT_H
#define SISR_PREDICT_H

#include <stddef.h>
#include <stdint.h>

enum { PRED_CONST = 0, PRED_ORDER2 = 1, PRED_PREV = 2, PRED_INTERP2 = 3 /* .. 10 = L 2..9 */ };
#define PRED_MODES 11
#define PRED_MODE_BITS 4 /* the mode is a 4-level bit tree: values above PRED_MODES-1 are corrupt */
#define PRED_INTERP_LEVELS(mode) ((mode) - PRED_INTERP2 + 2)
#define PRED_LVL_TIME 9    /* context level of the time-order predictors */
#define PRED_LVL_ANCHOR 10 /* context level of the interpolation anchors */
#define PRED_CTX_LEVELS 11 /* context levels: 0..8 interpolation levels, time order, anchors */

/* Fills idx[0..n) with the coding order of `mode` and lvl[] with each sample's context level. */
void sisri_pred_order(int mode, size_t n, uint32_t *idx, uint8_t *lvl);

/* Prediction of sample t (coded at context level `lvl`) from v[], whose entries at already
 * coded positions are valid; pred_value is the same, inline for the playback decoder's loop. */
double sisri_pred_value(int mode, const double *v, size_t n, size_t t, int lvl);
static inline double pred_value(int mode, const double *v, size_t n, size_t t, int lvl)
{
    if (lvl == PRED_LVL_TIME) {
        if (t == 0) return 0.0;
        if (mode == PRED_PREV || t == 1) return v[t - 1];
        return 2.0 * v[t - 1] - v[t - 2];
    }
    if (lvl == PRED_LVL_ANCHOR) {
        size_t S = (size_t)1 << PRED_INTERP_LEVELS(mode);
        if (t == 0) return 0.0;
        if (t == S) return v[0];
        return 2.0 * v[t - S] - v[t - 2 * S];
    }
    size_t h = (size_t)1 << lvl;
    int has_r = t + h < n, has_l3 = t >= 3 * h, has_r3 = t + 3 * h < n;
    if (has_r && has_l3 && has_r3)
        return (-v[t - 3 * h] + 9.0 * v[t - h] + 9.0 * v[t + h] - v[t + 3 * h]) * (1.0 / 16.0);
    if (has_r) return 0.5 * (v[t - h] + v[t + h]);
    if (has_l3) return 1.5 * v[t - h] - 0.5 * v[t - 3 * h];
    return v[t - h];
}


/* Whether `mode` can code a channel of n samples: interpolation needs more than 2^L of them. */
static inline int pred_mode_fits(int mode, size_t n)
{
    return mode < PRED_INTERP2 || ((size_t)1 << PRED_INTERP_LEVELS(mode)) < n;
}

/* floor(scaled + 0.5) clamped to +-2^60 (NaN to -2^60): the prediction on the grid. */
int64_t sisri_pred_round(double scaled);

#endif
