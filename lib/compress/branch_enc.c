/* branch_enc.c - choosing and coding the Euler branch (encoder side of branch.h). */
#include "branch.h"
#include "intcode_enc.h"
#include "branch_enc.h"

#include <math.h>
#include <stdlib.h>

#include "container.h"
#include "sisr.h"

#define FLIP_MARGIN_DEG 90.0

static int triple_pos(int role) { return role - SISR_ROLE_TRIPLE_1; } /* 0, 1, 2 */

int sisri_branch_choose(const clip_desc *clip, const double *values, size_t n, block_branch *br,
                  double *cont)
{
    int C = clip->nchannels;
    int *chs = malloc(sizeof(int) * (size_t)(3 * C + 3)), *us = malloc(sizeof(int) * (size_t)(C + 1));
    if (!chs || !us) { free(chs); free(us); return SISR_E_NOMEM; }
    int nu = sisri_branch_units(clip, chs, us);
    for (size_t i = 0; i < n * (size_t)C; i++) {
        br->a[i] = 0;
        br->sigma[i] = 1;
        cont[i] = values[i];
    }
    for (int u = 0; u < nu; u++) {
        const int *ch = chs + 3 * u;
        int prev_f = 0;
        for (size_t t = 1; t < n; t++) {
            int best_f = prev_f;
            double best_cost = INFINITY;
            long long best_k[3] = {0, 0, 0};
            for (int f = 0; f <= (us[u] == 3); f++) {
                double cost = 0;
                long long k[3];
                for (int j = 0; j < us[u]; j++) {
                    size_t i = t * (size_t)C + (size_t)ch[j];
                    /* The previous continuous value, not an extrapolation: at a jump of
                     * the motion (the T-pose frame of the cgspeed files, a spin at 30 fps)
                     * an extrapolated reference overshoots and picks the wrong branch. */
                    double ref = cont[i - (size_t)C];
                    int sg = (us[u] == 3 && f && triple_pos(clip->ch[ch[j]].role) == 1) ? -1 : 1;
                    double o = values[i];
                    double kk = floor((o - 180.0 * f - sg * ref) / 360.0 + 0.5);
                    if (!(fabs(kk) < 1e6)) kk = 0; /* absurd values: leave them alone */
                    k[j] = (long long)kk;
                    double c = sg * (o - 180.0 * f - 360.0 * kk);
                    cost += fabs(c - ref);
                }
                /* Switch triples only on a real jump of the file's data.  Near gimbal lock
                 * (middle angle close to +-90) both triples are close to the prediction and
                 * a bare comparison would switch back and forth on noise, each switch
                 * costing an event; the file's own switches move the outer angles by about
                 * 180 degrees, far above this margin. */
                if (f != prev_f) cost += FLIP_MARGIN_DEG;
                if (cost < best_cost) {
                    best_cost = cost;
                    best_f = f;
                    for (int j = 0; j < us[u]; j++) best_k[j] = k[j];
                }
            }
            prev_f = best_f;
            for (int j = 0; j < us[u]; j++) {
                size_t i = t * (size_t)C + (size_t)ch[j];
                int sg = (us[u] == 3 && best_f && triple_pos(clip->ch[ch[j]].role) == 1) ? -1 : 1;
                br->a[i] = (int32_t)(2 * best_k[j] + best_f);
                br->sigma[i] = (int8_t)sg;
                cont[i] = sg * (values[i] - 180.0 * br->a[i]);
            }
        }
    }
    free(chs);
    free(us);
    return SISR_OK;
}

/* f and k of a channel's state. */
static void split_state(int32_t a, int *f, int64_t *k)
{
    *f = (int)(a & 1); /* two's complement: a & 1 is a mod 2 also for negative a */
    *k = ((int64_t)a - *f) / 2;
}

void sisri_branch_encode(rc_enc *e, block_models *m, const clip_desc *clip, const block_branch *br,
                   size_t n)
{
    int C = clip->nchannels;
    int *chs = malloc(sizeof(int) * (size_t)(3 * C + 3)), *us = malloc(sizeof(int) * (size_t)(C + 1));
    if (!chs || !us) { e->oom = 1; free(chs); free(us); return; }
    int nu = sisri_branch_units(clip, chs, us);
    for (size_t t = 0; t < n; t++) {
        for (int u = 0; u < nu; u++) {
            int *ch = chs + 3 * u;
            size_t i0 = t * (size_t)C + (size_t)ch[0];
            int f;
            int64_t k;
            split_state(br->a[i0], &f, &k);
            if (t == 0) {
                if (us[u] == 3) sisri_rc_enc_bit(e, &m->br_flip[0], (unsigned)f);
                for (int j = 0; j < us[u]; j++) {
                    int fj;
                    split_state(br->a[(size_t)ch[j]], &fj, &k);
                    sisri_ic_encode(e, &m->brk, k);
                }
                continue;
            }
            int changed = 0;
            for (int j = 0; j < us[u]; j++) {
                size_t i = t * (size_t)C + (size_t)ch[j];
                if (br->a[i] != br->a[i - (size_t)C]) changed = 1;
            }
            sisri_rc_enc_bit(e, &m->br_changed[us[u] == 3], (unsigned)changed);
            if (!changed) continue;
            int pf;
            int64_t pk;
            split_state(br->a[i0 - (size_t)C], &pf, &pk);
            if (us[u] == 3) sisri_rc_enc_bit(e, &m->br_flip[1], (unsigned)(f ^ pf));
            for (int j = 0; j < us[u]; j++) {
                size_t i = t * (size_t)C + (size_t)ch[j];
                int fj;
                split_state(br->a[i], &fj, &k);
                split_state(br->a[i - (size_t)C], &pf, &pk);
                sisri_ic_encode(e, &m->brk, k - pk);
            }
        }
    }
    free(us);
    free(chs);
}
