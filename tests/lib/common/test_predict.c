/*
 * test_predict.c - predictors and coding orders (lib/common/predict.h): the orders are
 * permutations and causal; the predictors are exact on lines and cubics.
 */
#define _GNU_SOURCE /* MAP_ANONYMOUS, fopencookie */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "sisr.h"
#include "unit.h"
#include "predict.h"

/* ------------------------------------------------------------------ predict */

/* The context levels of the time-order predictors and of the anchors (named in predict.h
 * since the interpolation gained levels; 6 and 7 before). */
#ifndef PRED_LVL_TIME
#define PRED_LVL_TIME 6
#endif
#ifndef PRED_LVL_ANCHOR
#define PRED_LVL_ANCHOR 7
#endif

static void test_predict(void)
{
    uint32_t idx[300];
    uint8_t lvl[300];
    unsigned char seen[300];
    int perm_ok = 1, causal_ok = 1, lvl_ok = 1;
    char first[160] = "";
    double v[300];
    for (int mode = 0; mode < PRED_MODES; mode++)
        for (size_t n = 1; n <= 300; n++) {
            for (size_t i = 0; i < n; i++) idx[i] = UINT32_MAX;
            sisri_pred_order(mode, n, idx, lvl);
            memset(seen, 0, sizeof seen);
            for (size_t i = 0; i < n; i++) v[i] = NAN;
            for (size_t k = 0; k < n; k++) {
                uint32_t t = idx[k];
                if (t >= n || seen[t]) {
                    if (perm_ok) snprintf(first, sizeof first, "mode %d n %zu: entry %zu = %u", mode, n, k, t);
                    perm_ok = 0;
                    break;
                }
                seen[t] = 1;
                if (lvl[k] >= PRED_CTX_LEVELS) lvl_ok = 0;
                /* only coded samples may be used: the others are NaN */
                double p = sisri_pred_value(mode, v, n, t, lvl[k]);
                if (isnan(p) && causal_ok) {
                    causal_ok = 0;
                    if (perm_ok) snprintf(first, sizeof first, "mode %d n %zu: sample %u uses an uncoded one", mode, n, t);
                }
                v[t] = 3.0 + 2.0 * (double)t;
            }
        }
    CHECKF(perm_ok, "sisri_pred_order visits every index exactly once, every mode, n = 1..300%s%s",
           perm_ok ? "" : ": ", first);
    CHECKF(causal_ok, "sisri_pred_value reads only already coded samples, every mode, n = 1..300%s%s",
           causal_ok ? "" : ": ", first);
    CHECK(lvl_ok, "sisri_pred_order context levels are < PRED_CTX_LEVELS");

    /* exactness: on a line everywhere a linear or better rule applies; on a cubic where the
     * 4-point cubic rule applies */
    int line_ok = 1, cubic_ok = 1, prev_ok = 1;
    size_t cubic_cases = 0;
    first[0] = 0;
    for (int mode = 0; mode < PRED_MODES; mode++)
        for (size_t n = 1; n <= 300; n++) {
            double line[300], cub[300];
            for (size_t t = 0; t < n; t++) {
                double tt = (double)t;
                line[t] = 3.0 + 2.0 * tt;
                cub[t] = tt * tt * tt - 2.0 * tt * tt + tt + 5.0;
            }
            sisri_pred_order(mode, n, idx, lvl);
            for (size_t k = 0; k < n; k++) {
                size_t t = idx[k];
                int L = lvl[k];
                double pl = sisri_pred_value(mode, line, n, t, L);
                double pc = sisri_pred_value(mode, cub, n, t, L);
                int expect_line;
                if (mode == PRED_CONST) continue; /* not a time predictor */
                if (L == PRED_LVL_TIME) {
                    if (mode == PRED_PREV) {
                        if (t > 0 && pl != line[t - 1]) prev_ok = 0;
                        continue;
                    }
                    expect_line = t >= 2;
                } else if (L == PRED_LVL_ANCHOR) {
                    size_t S = (size_t)1 << PRED_INTERP_LEVELS(mode);
                    expect_line = t >= 2 * S;
                } else {
                    size_t h = (size_t)1 << L;
                    int has_r = t + h < n, has_l3 = t >= 3 * h, has_r3 = t + 3 * h < n;
                    expect_line = has_r || has_l3;
                    if (has_r && has_l3 && has_r3) {
                        cubic_cases++;
                        if (pc != cub[t] && cubic_ok) {
                            cubic_ok = 0;
                            snprintf(first, sizeof first, "mode %d n %zu t %zu: %g, want %g", mode, n, t, pc, cub[t]);
                        }
                    }
                }
                if (expect_line && pl != line[t] && line_ok) {
                    line_ok = 0;
                    snprintf(first, sizeof first, "mode %d n %zu t %zu level %d: %g, want %g", mode, n, t, L, pl, line[t]);
                }
            }
        }
    CHECKF(line_ok, "sisri_pred_value exact on a straight line (ORDER2 from t=2, anchors from 2S, "
           "interpolation where a right or 3h-left neighbour exists)%s%s", line_ok ? "" : ": ", first);
    CHECKF(cubic_ok && cubic_cases > 0, "sisri_pred_value cubic rule exact on a cubic (%zu cases)%s%s",
           cubic_cases, cubic_ok ? "" : ": ", first);
    CHECK(prev_ok, "PRED_PREV predicts the previous value");

    CHECK(sisri_pred_round(2.5) == 3 && sisri_pred_round(-2.5) == -2 && sisri_pred_round(2.49) == 2 &&
              sisri_pred_round(-0.51) == -1 && sisri_pred_round(0) == 0,
          "sisri_pred_round rounds half up");
    CHECK(sisri_pred_round(1e300) == ((int64_t)1 << 60) && sisri_pred_round(-1e300) == -((int64_t)1 << 60) &&
              sisri_pred_round(NAN) == -((int64_t)1 << 60) && sisri_pred_round(INFINITY) == ((int64_t)1 << 60),
          "sisri_pred_round clamps to +-2^60 (NaN to -2^60)");
}

int main(void)
{
    test_predict();
    return check_done();
}
