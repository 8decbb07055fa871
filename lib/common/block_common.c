/* block_common.c - what block_enc.c and block_dec.c share: models, branch units, rendering. */
#include "block.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "container.h"
#include "sisr.h"

void sisri_block_models_init(block_models *m)
{
    rc_probs_init(&m->res_zero[0][0][0], CLS_N * PRED_CTX_LEVELS * IC_BUCKETS);
    sisri_ic_model_init(&m->res[0][0], CLS_N * PRED_CTX_LEVELS);
    sisri_ic_model_init(&m->konst, 1);
    sisri_ic_model_init(&m->brk, 1);
    sisri_ic_model_init(&m->xdelta, 1);
    sisri_ic_model_init(&m->vlen, 1);
    sisri_ic_model_init(&m->seplen, 1);
    rc_probs_init(m->mode, 1 << PRED_MODE_BITS);
    rc_probs_init(m->br_changed, 2);
    rc_probs_init(m->br_flip, 2);
    rc_probs_init(m->style_same, 2);
    rc_probs_init(m->style_tree, 1 << TOKEN_STYLE_BITS);
    rc_probs_init(m->zeros, 1 << TOKEN_ZEROS_BITS);
    rc_probs_init(m->vbyte, 256);
    rc_probs_init(m->sepbyte, 256);
    rc_probs_init(m->sep_same, 2);
    sisri_ic_model_init(&m->mseg, 1);
    sisri_ic_model_init(&m->mcount, 1);
    sisri_ic_model_init(&m->mtime, 1);
    sisri_ic_model_init(&m->mw, 1);
    sisri_ic_model_init(&m->mstr, 1);
    rc_probs_init(m->mform, 1);
    rc_probs_init(m->muse, 1);
    rc_probs_init(m->mnb, 8);
    rc_probs_init(m->mid, 64);
    rc_probs_init(m->w_det, 2);
    rc_probs_init(m->w_zero, WL_ZERO_CTX);
    rc_probs_init(m->w_corr, 1);
    rc_probs_init(m->w_czero, IC_BUCKETS);
    rc_probs_init(m->w_mix, 1);
    sisri_ic_model_init(&m->w_quat, 1);
    sisri_ic_model_init(m->w_mag, WL_MAG_CTX);
    sisri_ic_model_init(&m->w_a0, 1);
    sisri_ic_model_init(&m->w_ad, 1);
    sisri_ic_model_init(&m->w_cres, 1);
}

double sisri_block_scale_factor(int q)
{
    /* 2^(r/8), r = 0..7, rounded to binary64 (SPEC.md 5.2 gives the same hex constants) */
    static const double T[8] = {0x1p+0,
                                0x1.172b83c7d517bp+0, 0x1.306fe0a31b715p+0, 0x1.4bfdad5362a27p+0,
                                0x1.6a09e667f3bcdp+0, 0x1.8ace5422aa0dbp+0, 0x1.ae89f995ad3adp+0,
                                0x1.d5818dcfba487p+0};
    int a = q >= 0 ? q / 8 : -((-q + 7) / 8); /* floor(q / 8) */
    return ldexp(T[q - 8 * a], a);
}

int sisri_fk_class(clip_channel *ch, unsigned d, int k, int m)
{
    static const double P10[10] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    if (d > 9 || k > m || k < -SISR_FK_LADDER_MAX || m > SISR_FK_LADDER_MAX) return SISR_E_CORRUPT;
    double margin = 1.0 / P10[d], b = sisri_block_scale_factor(k), top = sisri_block_scale_factor(m);
    if (!(b > margin) || !(top < 5e8)) return SISR_E_CORRUPT; /* steps in (0, 1e9) */
    ch->out_dec = (unsigned char)d;
    ch->fk_k = (short)k;
    ch->fk_m = (short)m;
    ch->bound = b;
    ch->step = 2.0 * (b - margin);
    ch->max_step = 2.0 * (top - margin);
    return SISR_OK;
}

void sisri_block_scale_channels(const clip_desc *clip, int q, clip_channel *out)
{
    static const double P10[10] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    double f = sisri_block_scale_factor(q);
    for (int c = 0; c < clip->nchannels; c++) {
        out[c] = clip->ch[c];
        double s = clip->ch[c].step * f;
        out[c].step = s < clip->ch[c].max_step ? s : clip->ch[c].max_step;
        out[c].bound = 0.5 * out[c].step + 1.0 / P10[out[c].out_dec];
    }
}

void sisri_block_text_free(block_text *t)
{
    free(t->text);
    t->text = NULL;
    t->len = t->cap = 0;
}

int sisri_block_text_reserve(block_text *t, size_t extra)
{
    if (extra <= t->cap - t->len) return 0;
    size_t cap = t->cap ? t->cap : 4096;
    while (cap - t->len < extra) {
        if (cap > SIZE_MAX / 2) return -1;
        cap *= 2;
    }
    char *n = realloc(t->text, cap);
    if (!n) return -1;
    t->text = n;
    t->cap = cap;
    return 0;
}

/* Units of branch tracking: a triple or a lone rotation channel, in channel order.  Fills
 * unit_ch[3 u + j] with the unit's channels (first, middle, last of a triple) and
 * unit_size[u] with 3 or 1; returns the number of units.  Arrays: 3 C and C entries. */
int sisri_branch_units(const clip_desc *clip, int *unit_ch, int *unit_size)
{
    /* one pass: a triple's middle and last channel come after its first, and belong to the
     * triple opened by the last first channel before them (SPEC.md 5.1, checked by the reader) */
    int n = 0, open = -1;
    for (int c = 0; c < clip->nchannels; c++) {
        int role = clip->ch[c].role;
        if ((role == SISR_ROLE_TRIPLE_2 || role == SISR_ROLE_TRIPLE_3) && open >= 0 &&
            clip->ch[c].triple == unit_ch[3 * open]) {
            unit_ch[3 * open + (role == SISR_ROLE_TRIPLE_2 ? 1 : 2)] = c;
            continue;
        }
        if (role != SISR_ROLE_ANGLE && role != SISR_ROLE_TRIPLE_1) continue;
        int *ch = unit_ch + 3 * n;
        ch[0] = c;
        ch[1] = ch[2] = c;
        unit_size[n] = role == SISR_ROLE_ANGLE ? 1 : 3;
        if (role == SISR_ROLE_TRIPLE_1) open = n;
        n++;
    }
    return n;
}

/* What both renderers need: a row of C integers, each channel's decimals, and room for n
 * frames of text.  SISR_OK, or SISR_E_NOMEM with nothing left allocated. */
static int render_setup(const clip_desc *clip, size_t n, block_text *out, int64_t **mm, unsigned char **dec)
{
    size_t C = (size_t)(clip->nchannels ? clip->nchannels : 1);
    *mm = malloc(C * sizeof **mm);
    *dec = malloc(C);
    if (!*mm || !*dec || sisri_block_text_reserve(out, n * sisri_bvh_frame_bound(clip->nchannels))) {
        free(*mm);
        free(*dec);
        return SISR_E_NOMEM;
    }
    for (int c = 0; c < clip->nchannels; c++) (*dec)[c] = clip->ch[c].out_dec;
    return SISR_OK;
}

int sisri_block_render_lossy(const clip_desc *clip, const double *vals, const block_branch *br,
                       size_t n, block_text *out)
{
    int C = clip->nchannels, rc = SISR_OK;
    int64_t *mm;
    unsigned char *dec;
    if (render_setup(clip, n, out, &mm, &dec)) return SISR_E_NOMEM;
    for (size_t t = 0; t < n && rc == SISR_OK; t++) {
        for (int c = 0; c < C; c++) {
            size_t i = t * (size_t)C + (size_t)c;
            double o = br->sigma[i] * vals[i] + 180.0 * br->a[i];
            double s = o * sisri_pow10_small(dec[c]);
            /* Only damaged data gets here with a value the text cannot hold (the encoder
             * checks every value against its bound first): corrupt, never an abort. */
            if (!(fabs(s) < BVH_MAX_FIXED)) {
                rc = SISR_E_CORRUPT;
                break;
            }
            mm[c] = sisri_round_half_away(s);
        }
        if (rc == SISR_OK) out->len += sisri_bvh_format_frame(out->text + out->len, mm, dec, C, clip->eol);
    }
    free(mm);
    free(dec);
    return rc;
}

int sisri_block_render_ints(const clip_desc *clip, const int64_t *m, const int32_t *m32,
                            size_t stride, size_t n, block_text *out)
{
    int C = clip->nchannels;
    int64_t *mm;
    unsigned char *dec;
    if (render_setup(clip, n, out, &mm, &dec)) return SISR_E_NOMEM;
    for (size_t t = 0; t < n; t++) {
        if (m)
            for (int c = 0; c < C; c++) mm[c] = m[(size_t)c * stride + t];
        else
            for (int c = 0; c < C; c++) mm[c] = m32[(size_t)c * stride + t];
        out->len += sisri_bvh_format_frame(out->text + out->len, mm, dec, C, clip->eol);
    }
    free(mm);
    free(dec);
    return SISR_OK;
}

void sisri_clip_desc_roles(clip_desc *d, const sisr_skeleton *h)
{
    for (int j = 0; j < h->nnodes; j++) {
        const sisr_joint *nd = &h->nodes[j];
        int rot[6], nrot = 0, axes = 0;
        for (int k = 0; k < nd->nch; k++) {
            int ch = nd->first_channel + k;
            d->ch[ch].kind = nd->ch[k];
            d->ch[ch].triple = ch;
            if (BVH_IS_ROT(nd->ch[k])) {
                rot[nrot++] = ch;
                axes |= 1 << BVH_AXIS(nd->ch[k]);
                d->ch[ch].role = SISR_ROLE_ANGLE;
            } else {
                d->ch[ch].role = SISR_ROLE_POSITION;
            }
        }
        if (nrot == 3 && axes == 7) /* three distinct axes: a Tait-Bryan triple */
            for (int k = 0; k < 3; k++) {
                d->ch[rot[k]].role = (unsigned char)(SISR_ROLE_TRIPLE_1 + k);
                d->ch[rot[k]].triple = rot[0];
            }
    }
}
