/* predict.c - see predict.h.  Shared by encoder and decoder: any change here changes the
 * bitstream. */
#include "predict.h"

#include <math.h>

void sisri_pred_order(int mode, size_t n, uint32_t *idx, uint8_t *lvl)
{
    size_t k = 0;
    if (mode < PRED_INTERP2) {
        for (size_t t = 0; t < n; t++) {
            idx[k] = (uint32_t)t;
            lvl[k++] = PRED_LVL_TIME;
        }
        return;
    }
    int L = PRED_INTERP_LEVELS(mode);
    size_t S = (size_t)1 << L;
    for (size_t t = 0; t < n; t += S) {
        idx[k] = (uint32_t)t;
        lvl[k++] = PRED_LVL_ANCHOR;
    }
    for (int l = L - 1; l >= 0; l--) {
        size_t h = (size_t)1 << l;
        for (size_t t = h; t < n; t += 2 * h) {
            idx[k] = (uint32_t)t;
            lvl[k++] = (uint8_t)l;
        }
    }
}

double sisri_pred_value(int mode, const double *v, size_t n, size_t t, int lvl)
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

int64_t sisri_pred_round(double scaled)
{
    const double lim = 1152921504606846976.0; /* 2^60 */
    if (!(scaled > -lim)) return -(INT64_C(1) << 60); /* also NaN */
    if (scaled > lim) return INT64_C(1) << 60;
    return (int64_t)floor(scaled + 0.5);
}
