/* wavelet_dec.c - decoding one transform channel (wavelet_dec.h, SPEC.md 6.10). */
#include "wavelet_dec.h"

#include <string.h>

int sisri_wl_channel_decode(rc_dec *d, block_models *md, const wl_bands *lay, double step, int rho,
                            int *det, int64_t *q, const int64_t *xq, double *v, double *tmp,
                            int64_t *corr)
{
    size_t n = lay->m[0], na = lay->m[lay->J];
    int has = (int)rc_dec_bit(d, &md->w_det[*det]);
    *det = has;
    q[0] = ic_decode(d, &md->w_a0);
    for (size_t i = 1; i < na; i++)
        if (__builtin_add_overflow(q[i - 1], ic_decode(d, &md->w_ad), &q[i])) { d->over = 1; q[i] = 0; }
    memset(q + na, 0, (n - na) * sizeof *q);
    if (has)
        for (int j = lay->J; j >= 1 && !d->over; j--) {
            size_t off = lay->m[j], len = lay->m[j - 1] - off;
            for (size_t i = 0; i < len; i++) {
                int z, mc;
                sisri_wl_ctx(lay, q, xq, j, i, &z, &mc);
                q[off + i] = ic_decode2(d, &md->w_zero[z], &md->w_mag[mc]);
            }
        }
    sisri_wl_dequantise(lay, q, step, rho, v);
    sisri_wl_inverse(lay, v, tmp);
    if (!rc_dec_bit(d, md->w_corr)) return 0;
    int bucket = 0;
    for (size_t t = 0; t < n; t++) {
        corr[t] = ic_decode2(d, &md->w_czero[bucket], &md->w_cres);
        bucket = ic_bucket(corr[t]);
    }
    return 1;
}
