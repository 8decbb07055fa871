/* branch.c - decoding the Euler branch (decoder side of branch.h). */
#include "branch.h"

#include <stdlib.h>

#include "container.h"

void sisri_branch_decode(rc_dec *d, block_models *m, const clip_desc *clip, block_branch *br,
                   size_t n)
{
    int C = clip->nchannels;
    for (size_t i = 0; i < n * (size_t)C; i++) {
        br->a[i] = 0;
        br->sigma[i] = 1;
    }
    int *chs = malloc(sizeof(int) * (size_t)(3 * C + 3)), *us = malloc(sizeof(int) * (size_t)(C + 1));
    if (!chs || !us) { d->over = 1; free(chs); free(us); return; }
    int nu = sisri_branch_units(clip, chs, us);
    for (size_t t = 0; t < n && !d->over; t++) {
        for (int u = 0; u < nu; u++) {
            int *ch = chs + 3 * u;
            int f = 0;
            int64_t k[3] = {0, 0, 0};
            if (t == 0) {
                if (us[u] == 3) f = (int)rc_dec_bit(d, &m->br_flip[0]);
                for (int j = 0; j < us[u]; j++) k[j] = ic_decode(d, &m->brk);
            } else {
                int changed = (int)rc_dec_bit(d, &m->br_changed[us[u] == 3]);
                if (!changed) { /* the common case: the previous frame's state */
                    for (int j = 0; j < us[u]; j++) {
                        size_t i = t * (size_t)C + (size_t)ch[j];
                        br->a[i] = br->a[i - (size_t)C];
                        br->sigma[i] = br->sigma[i - (size_t)C];
                    }
                    continue;
                }
                size_t p0 = (t - 1) * (size_t)C + (size_t)ch[0];
                f = (int)(br->a[p0] & 1);
                for (int j = 0; j < us[u]; j++) {
                    int32_t pa = br->a[(t - 1) * (size_t)C + (size_t)ch[j]];
                    k[j] = ((int64_t)pa - (pa & 1)) / 2;
                }
                if (us[u] == 3) f ^= (int)rc_dec_bit(d, &m->br_flip[1]);
                for (int j = 0; j < us[u]; j++) k[j] += ic_decode(d, &m->brk);
            }
            for (int j = 0; j < us[u]; j++) {
                size_t i = t * (size_t)C + (size_t)ch[j];
                if (k[j] > (1 << 28) || k[j] < -(1 << 28)) { d->over = 1; k[j] = 0; }
                br->a[i] = (int32_t)(2 * k[j] + f);
                br->sigma[i] = (us[u] == 3 && f && j == 1) ? -1 : 1;
            }
        }
    }
    free(us);
    free(chs);
}
