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
    return pred_value(mode, v, n, t, lvl);
}

int64_t sisri_pred_round(double scaled)
{
    const double lim = 1152921504606846976.0; /* 2^60 */
    if (!(scaled > -lim)) return -(INT64_C(1) << 60); /* also NaN */
    if (scaled > lim) return INT64_C(1) << 60;
    return (int64_t)floor(scaled + 0.5);
}
