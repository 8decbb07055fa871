/* wavelet_enc.c - forward transform and coding of one transform channel (wavelet_enc.h). */
#include "wavelet_enc.h"

#include <string.h>

#include "intcode_enc.h"

void sisri_wl_forward(const wl_bands *lay, double *x, double *tmp)
{
    for (int j = 1; j <= lay->J; j++) {
        size_t m = lay->m[j - 1], h = lay->m[j];
        memcpy(tmp, x, m * sizeof *tmp);
        sisri_wl_lift(tmp, m, 1, WL_PREDICT_W1, WL_PREDICT_W3);
        sisri_wl_lift(tmp, m, 0, WL_UPDATE_W1, WL_UPDATE_W3);
        for (size_t k = 0; k < h; k++) x[k] = tmp[2 * k] * WL_SQRT2;
        for (size_t k = 0; h + k < m; k++) x[h + k] = tmp[2 * k + 1] * WL_INV_SQRT2;
    }
}

int sisri_wl_has_details(const wl_bands *lay, const int64_t *q)
{
    for (size_t i = lay->m[lay->J]; i < lay->m[0]; i++)
        if (q[i]) return 1;
    return 0;
}

void sisri_wl_channel_encode(rc_enc *e, block_models *md, const wl_bands *lay, int *det,
                             const int64_t *q, const int64_t *xq, const int64_t *corr)
{
    size_t n = lay->m[0], na = lay->m[lay->J];
    int has = sisri_wl_has_details(lay, q);
    sisri_rc_enc_bit(e, &md->w_det[*det], (unsigned)has);
    *det = has;
    sisri_ic_encode(e, &md->w_a0, q[0]);
    for (size_t i = 1; i < na; i++) sisri_ic_encode(e, &md->w_ad, q[i] - q[i - 1]);
    if (has)
        for (int j = lay->J; j >= 1; j--) {
            size_t off = lay->m[j], len = lay->m[j - 1] - off;
            for (size_t i = 0; i < len; i++) {
                int z, mc;
                sisri_wl_ctx(lay, q, xq, j, i, &z, &mc);
                sisri_ic_encode2(e, &md->w_zero[z], &md->w_mag[mc], q[off + i]);
            }
        }
    sisri_rc_enc_bit(e, md->w_corr, corr != NULL);
    if (corr) {
        int bucket = 0;
        for (size_t t = 0; t < n; t++) {
            sisri_ic_encode2(e, &md->w_czero[bucket], &md->w_cres, corr[t]);
            bucket = ic_bucket(corr[t]);
        }
    }
}
