/* block_dec.c - decoder of one block (see block.h).  Never trusts the payload: every count is
 * bounded before use and a coder that runs past its data marks the block corrupt. */
#include "block.h"
#include "block_dec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "branch.h"
#include "container.h"
#include "model.h"
#include "playback_dec.h"
#include "sisr.h"
#include "wavelet_dec.h"

/* Lossless values (SPEC.md 6.7): the mantissas m on their exponents x, in coding order; with
 * flag ZEROS a token with x + z <= 0 is coded as m / 10^z at x + z.  A mantissa out of range
 * sets d->over (corrupt). */
static void decode_values(rc_dec *d, block_models *md, int mode, size_t n, int cls, const int *x,
                          int z, const unsigned *style, int64_t *m, double *v, uint32_t *idx,
                          uint8_t *lvl)
{
    sisri_pred_order(mode, n, idx, lvl);
    int64_t f = sisri_token_pow10i(z);
    int bucket = 0;
    for (size_t k = 0; k < n; k++) {
        size_t t = idx[k];
        if (style[t] == TOKEN_VERBATIM) continue;
        int c = style[t] & TOK_SCI ? CLS_SCI : cls;
        int xc = z && x[t] + z <= 0 ? x[t] + z : x[t]; /* the coded exponent */
        double p = sisri_pred_value(mode, v, n, t, lvl[k]);
        int64_t pr = sisri_pred_round(sisri_token_scale(p, xc));
        int64_t r = ic_decode2(d, &md->res_zero[c][lvl[k]][bucket], &md->res[c][lvl[k]]);
        bucket = ic_bucket(r);
        if (__builtin_add_overflow(pr, r, &m[t])) { d->over = 1; m[t] = 0; }
        v[t] = sisri_token_value(m[t], xc);
        if (xc != x[t] && __builtin_mul_overflow(m[t], f, &m[t])) { d->over = 1; m[t] = 0; }
    }
}

/* Lossy: decoded value = prediction + r * step (SZ-style, see block_enc.c). */
static void decode_lossy(rc_dec *d, block_models *md, int mode, size_t n, double step, int cls,
                         double *v, uint32_t *idx, uint8_t *lvl)
{
    sisri_pred_order(mode, n, idx, lvl);
    int bucket = 0;
    for (size_t k = 0; k < n; k++) {
        size_t t = idx[k];
        double p = sisri_pred_value(mode, v, n, t, lvl[k]);
        int64_t r = ic_decode2(d, &md->res_zero[cls][lvl[k]][bucket], &md->res[cls][lvl[k]]);
        bucket = ic_bucket(r);
        v[t] = p + (double)r * step;
    }
}

/* The numbers of frames skip..skip+take of a decoded lossy block (fv channel-major), as the
 * text would spell them (sisri_text_float).  SISR_E_LIMIT if one is too large for that (the
 * caller then parses the text). */
static int lossy_floats(const clip_desc *clip, const double *fv, const block_branch *br, size_t n,
                        size_t skip, size_t take, float *out)
{
    int C = clip->nchannels;
    for (size_t t = skip; t < skip + take; t++)
        for (int c = 0; c < C; c++) {
            size_t i = t * (size_t)C + (size_t)c;
            double o = br->sigma[i] * fv[(size_t)c * n + t] + 180.0 * br->a[i];
            if (sisri_text_float(o, clip->ch[c].out_dec, out++)) return SISR_E_LIMIT;
        }
    return SISR_OK;
}

/* A decoded lossy block out: the floats of frames skip..skip+take (vals set) or its text, from
 * channel-major values fv (C x n). */
static int lossy_output(const clip_desc *clip, const double *fv, const block_branch *br,
                        size_t n, block_text *out, float *vals, size_t skip, size_t take)
{
    size_t C = (size_t)clip->nchannels, N = n * C;
    if (vals) return skip + take > n ? SISR_E_CORRUPT : lossy_floats(clip, fv, br, n, skip, take, vals);
    /* transpose channel-major values into frame-major for the renderer */
    double *fq = malloc((N ? N : 1) * sizeof *fq);
    if (!fq) return SISR_E_NOMEM;
    for (size_t c = 0; c < C; c++)
        for (size_t t = 0; t < n; t++) fq[t * C + c] = fv[c * n + t];
    int rc = sisri_block_render_lossy(clip, fq, br, n, out);
    free(fq);
    return rc;
}

/* A block of a PLAYBACK clip after its fields of 5.2 (SPEC.md 6.12). */
static int decode_playback(const clip_desc *clip, const unsigned char *p, size_t len, size_t n,
                           block_text *out, float *vals, size_t skip, size_t take)
{
    if (vals) {
        if (skip + take > n) return SISR_E_CORRUPT;
        pb_out o = {vals, skip, take, NULL, NULL, 0};
        return sisri_pb_decode(clip, p, len, n, &o);
    }
    /* channel-major integers, 32 bits where they fit (half the memory to touch), else 64; a
     * stride off powers of two, so that the renderer's C streams do not share cache sets */
    size_t stride = n + 16, C = (size_t)clip->nchannels;
    int32_t *m32 = malloc((C ? C : 1) * stride * sizeof *m32);
    if (!m32) return SISR_E_NOMEM;
    pb_out o = {NULL, 0, 0, NULL, m32, stride};
    int rc = sisri_pb_decode(clip, p, len, n, &o);
    if (rc == SISR_OK) rc = sisri_block_render_ints(clip, NULL, m32, stride, n, out);
    free(m32);
    if (rc != SISR_E_LIMIT) return rc;
    int64_t *m = malloc((C ? C : 1) * stride * sizeof *m);
    if (!m) return SISR_E_NOMEM;
    pb_out o64 = {NULL, 0, 0, m, NULL, stride};
    rc = sisri_pb_decode(clip, p, len, n, &o64);
    if (rc == SISR_OK) rc = sisri_block_render_ints(clip, m, NULL, stride, n, out);
    free(m);
    return rc;
}

int sisri_block_decode(const clip_desc *clip, const unsigned char *payload, size_t len,
                 size_t max_frames, const block_model_opt *mo, uint64_t *first_frame,
                 size_t *n_out, block_text *out)
{
    return sisri_block_decode_floats(clip, payload, len, max_frames, mo, first_frame, n_out, out, NULL, 0, 0);
}

int sisri_block_decode_floats(const clip_desc *clip, const unsigned char *payload, size_t len,
                        size_t max_frames, const block_model_opt *mo, uint64_t *first_frame,
                        size_t *n_out, block_text *out, float *vals, size_t skip, size_t take)
{
    sisr_rd rd;
    sisr_rd_init(&rd, payload, len);
    uint64_t first = sisr_rd_varint(&rd);
    uint64_t n64 = sisr_rd_varint(&rd);
    if (rd.err || n64 == 0 || n64 > max_frames || n64 > SISR_LIMIT_BLOCK_FRAMES)
        return SISR_E_CORRUPT;
    size_t n = (size_t)n64;
    int C = clip->nchannels;
    /* flag FK: the block's step scale, and its channels' steps under it (SPEC.md 5.2) */
    clip_desc scaled;
    clip_channel *sch = NULL;
    if (clip->block_scale) {
        int q = (int)sisr_rd_u8(&rd) - 128;
        if (rd.err) return SISR_E_CORRUPT;
        sch = malloc((size_t)(C ? C : 1) * sizeof *sch);
        if (!sch) return SISR_E_NOMEM;
        sisri_block_scale_channels(clip, q, sch);
        scaled = *clip;
        scaled.ch = sch;
        clip = &scaled;
    }
    /* flag TRANSFORM: the transform step factor, levels and reconstruction offset (5.2) */
    double tg = 0;
    int tlev = 0, trho = 0;
    if (clip->transform) {
        tg = sisr_rd_f64(&rd);
        tlev = sisr_rd_u8(&rd);
        trho = sisr_rd_u8(&rd);
        if (rd.err || !(tg >= 0x1p-64 && tg <= 0x1p64) || tlev > WL_MAX_LEVELS || trho >= WL_RHO_ONE) {
            free(sch); /* the FK channel copy, when the clip has both flags */
            return SISR_E_CORRUPT;
        }
    }
    if (clip->playback) {
        int prc = mo || clip->lossless || clip->transform
                      ? SISR_E_CORRUPT /* (the clip's flags allow none of them) */
                      : decode_playback(clip, rd.p, sisr_rd_left(&rd), n, out, vals, skip, take);
        free(sch);
        if (prc == SISR_OK) *first_frame = first, *n_out = n;
        return prc;
    }
    size_t N = n * (size_t)C;
    int rc = SISR_E_NOMEM;
    block_model model;
    memset(&model, 0, sizeof model);
    int has_model = 0;
    block_models *md = malloc(sizeof *md);
    block_branch br = {malloc((N ? N : 1) * sizeof(int32_t)), malloc(N ? N : 1)};
    /* the integer mantissas, exponents and token styles exist only in lossless blocks (the
     * lossy path does not touch them: not allocating them spares a playback decoder the page
     * faults of 16 bytes per value) */
    int64_t *q = clip->lossless ? malloc((N ? N : 1) * sizeof *q) : NULL;
    double *v = malloc((n ? n : 1) * sizeof *v);
    int *x = clip->lossless ? malloc((N ? N : 1) * sizeof *x) : NULL;
    unsigned *style = clip->lossless ? malloc((N ? N : 1) * sizeof *style) : NULL;
    uint32_t *idx = malloc((n ? n : 1) * sizeof *idx);
    uint8_t *lvl = malloc(n ? n : 1);
    double *fv = clip->lossless ? NULL : malloc((N ? N : 1) * sizeof *fv);
    /* transform channels: this channel's codes, the last ones with details, scratch; the
     * corrections (added after the joints' mixing) and the mixing of each triple unit */
    int T = clip->transform;
    int64_t *wq = T ? malloc(2 * n * sizeof *wq) : NULL;
    double *wtmp = T ? malloc(n * sizeof *wtmp) : NULL;
    int64_t *wcorr = T ? malloc((N ? N : 1) * sizeof *wcorr) : NULL;
    unsigned char *wkind = T ? calloc((size_t)(C ? C : 1), 1) : NULL; /* 1 WAVELET, 2 + corrected */
    int *unit_ch = T ? malloc(3 * (size_t)(C ? C : 1) * sizeof *unit_ch) : NULL;
    int *unit_size = T ? malloc((size_t)(C ? C : 1) * sizeof *unit_size) : NULL;
    double *mixR = T ? malloc(9 * (size_t)(C ? C : 1) * sizeof *mixR) : NULL;
    unsigned char *mixed = T ? calloc((size_t)(C ? C : 1), 1) : NULL;
    int nunits = 0;
    const int64_t *wxq = NULL;
    int wdet = 1;
    wl_bands wlay;
    sisri_wl_layout(n, tlev, &wlay);
    /* lossless: verbatim token bytes and separators, with offsets */
    block_text vb = {0}, sb = {0};
    size_t *voff = NULL, *soff = NULL;
    if (clip->lossless) {
        voff = malloc((N + 1) * sizeof *voff);
        soff = malloc((N + 1) * 2 * sizeof *soff);
    }
    if (!md || !br.a || !br.sigma || !v || !idx || !lvl || (!clip->lossless && !fv) ||
        (T && (!wq || !wtmp || !wcorr || !wkind || !unit_ch || !unit_size || !mixR || !mixed)) ||
        (clip->lossless && (!q || !x || !style || !voff || !soff)))
        goto done;
    sisri_block_models_init(md);
    rc_dec d;
    rc_dec_init(&d, rd.p, sisr_rd_left(&rd));
    sisri_branch_decode(&d, md, clip, &br, n);
    if (mo) {
        /* the model (lossy only) comes before the channels, its values are added after */
        rc = clip->lossless ? SISR_E_CORRUPT : sisri_model_decode(&d, md, clip, mo->dict, n, &model);
        if (rc) goto done;
        has_model = 1;
    }
    if (T) {
        /* the joints' mixing (6.11): per triple unit a flag, and a quaternion if mixed */
        rc = SISR_E_CORRUPT;
        nunits = sisri_branch_units(clip, unit_ch, unit_size);
        for (int u = 0; u < nunits && !d.over; u++) {
            if (unit_size[u] != 3 || !rc_dec_bit(&d, md->w_mix)) continue;
            int64_t qt[4];
            for (int k = 0; k < 4; k++) qt[k] = ic_decode(&d, &md->w_quat);
            if (sisri_wl_quat_matrix(qt, mixR + 9 * (size_t)u) != SISR_OK) goto done;
            mixed[u] = 1;
        }
    }
    rc = SISR_E_CORRUPT;
    for (int c = 0; c < C && !d.over; c++) {
        const clip_channel *ch = &clip->ch[c];
        int mode = (int)rc_dec_tree(&d, md->mode, PRED_MODE_BITS);
        if (mode >= PRED_MODES && !(mode == PRED_WAVELET && clip->transform)) goto done;
        if (!clip->lossless) {
            double *dv = fv + (size_t)c * n;
            if (mode == PRED_WAVELET) {
                /* alternate two code buffers: the last channel with details stays readable */
                int64_t *cq = wxq == wq ? wq + n : wq;
                wkind[c] = (unsigned char)(1 + sisri_wl_channel_decode(&d, md, &wlay, tg * ch->step, trho, &wdet, cq,
                                                                       wxq, dv, wtmp, wcorr + (size_t)c * n));
                if (wdet) wxq = cq;
            } else if (mode == PRED_CONST) {
                int64_t k = ic_decode(&d, &md->konst);
                for (size_t t = 0; t < n; t++) dv[t] = (double)k * (0.5 * ch->step);
            } else {
                if (!pred_mode_fits(mode, n)) goto done;
                decode_lossy(&d, md, mode, n, ch->step, kind_class(ch), dv, idx, lvl);
            }
            continue;
        }
        if (mode == PRED_CONST || !pred_mode_fits(mode, n)) goto done;
        int z = clip->zeros ? (int)rc_dec_tree(&d, md->zeros, TOKEN_ZEROS_BITS) : 0;
        if (z > TOKEN_ZEROS_MAX) goto done;
        int64_t *m = q + (size_t)c * n; /* channel-major scratch, transposed at render */
        int *xc = x + (size_t)c * n;
        unsigned *sc = style + (size_t)c * n;
        int xref = 0;
        for (size_t t = 0; t < n && !d.over; t++) {
            size_t i = (size_t)c * n + t;
            if (t == 0 || rc_dec_bit(&d, &md->style_same[0]))
                sc[t] = rc_dec_tree(&d, md->style_tree, TOKEN_STYLE_BITS);
            else
                sc[t] = sc[t - 1];
            voff[i] = vb.len;
            if (sc[t] == TOKEN_VERBATIM) {
                int64_t l = ic_decode(&d, &md->vlen);
                if (l <= 0 || l > TOKEN_VERBATIM_MAX || sisri_block_text_reserve(&vb, (size_t)l))
                    goto done;
                for (int64_t b = 0; b < l; b++) vb.text[vb.len++] = (char)rc_dec_tree(&d, md->vbyte, 8);
                size_t ti = t * (size_t)C + (size_t)c;
                v[t] = br.sigma[ti] * (sisri_token_verbatim_value(vb.text + voff[i], (size_t)l) -
                                       180.0 * br.a[ti]);
                xc[t] = 0;
                m[t] = 0;
            } else {
                int64_t dx = ic_decode(&d, &md->xdelta);
                if (dx > 2 * TOKEN_MAX_X || dx < -2 * TOKEN_MAX_X) goto done;
                xc[t] = xref + (int)dx;
                if (xc[t] > TOKEN_MAX_X || xc[t] < -TOKEN_MAX_X) goto done;
                xref = xc[t];
            }
        }
        /* a coder that ran out of data stopped the loop early: the exponents of the frames
         * after it were never decoded, so nothing may read them */
        if (d.over) goto done;
        voff[(size_t)c * n + n] = vb.len; /* end of the last verbatim token of the channel */
        decode_values(&d, md, mode, n, kind_class(ch), xc, z, sc, m, v, idx, lvl);
    }
    if (d.over) goto done;
    if (T) {
        /* mixed joints, then the corrections (6.10, 6.11) */
        for (int u = 0; u < nunits; u++) {
            if (!mixed[u]) continue;
            const int *uc = unit_ch + 3 * u;
            if (!wkind[uc[0]] || !wkind[uc[1]] || !wkind[uc[2]]) { rc = SISR_E_CORRUPT; goto done; }
            sisri_wl_mix(mixR + 9 * (size_t)u, fv + (size_t)uc[0] * n, fv + (size_t)uc[1] * n,
                         fv + (size_t)uc[2] * n, n);
        }
        for (int c = 0; c < C; c++) {
            if (wkind[c] != 2) continue;
            double *dv = fv + (size_t)c * n, cs = clip->ch[c].step;
            const int64_t *r = wcorr + (size_t)c * n;
            for (size_t t = 0; t < n; t++) dv[t] = dv[t] + (double)r[t] * cs;
        }
    }
    if (has_model) {
        double *work = malloc(sisri_model_work_size(&model, n) * sizeof *work);
        double *y = malloc((n ? n : 1) * sizeof *y);
        if (!work || !y) { free(work); free(y); rc = SISR_E_NOMEM; goto done; }
        for (int c = 0; c < C; c++) {
            if (!model.natoms[c]) continue;
            sisri_model_reconstruct(&model, mo->dict, c, n, y, work);
            double *dv = fv + (size_t)c * n;
            for (size_t t = 0; t < n; t++) dv[t] = y[t] + dv[t];
        }
        free(work);
        free(y);
    }
    if (!clip->lossless) {
        rc = lossy_output(clip, fv, &br, n, out, vals, skip, take);
        goto done;
    }
    /* Separators, text order. */
    for (size_t t = 0; t < n && !d.over; t++) {
        for (int c = 0; c < C; c++) {
            size_t i = t * (size_t)C + (size_t)c;
            size_t r = t > 0 ? i - (size_t)C : (c > 0 ? i - 1 : SIZE_MAX);
            if (r != SIZE_MAX && !rc_dec_bit(&d, &md->sep_same[c == 0])) {
                soff[2 * i] = soff[2 * r];
                soff[2 * i + 1] = soff[2 * r + 1];
                continue;
            }
            int64_t l = ic_decode(&d, &md->seplen);
            if (l < 0 || l > (int64_t)(64u << 20) || sisri_block_text_reserve(&sb, (size_t)l)) goto done;
            soff[2 * i] = sb.len;
            for (int64_t b = 0; b < l && !d.over; b++) sb.text[sb.len++] = (char)rc_dec_tree(&d, md->sepbyte, 8);
            soff[2 * i + 1] = sb.len;
        }
    }
    if (d.over) goto done;
    /* Render: separator then token, exactly as the file had them. */
    for (size_t t = 0; t < n; t++) {
        for (int c = 0; c < C; c++) {
            size_t i = t * (size_t)C + (size_t)c, ci = (size_t)c * n + t;
            size_t sl = soff[2 * i + 1] - soff[2 * i];
            if (sisri_block_text_reserve(out, sl + TOKEN_VERBATIM_MAX + 1)) { rc = SISR_E_NOMEM; goto done; }
            if (sl) memcpy(out->text + out->len, sb.text + soff[2 * i], sl);
            out->len += sl;
            if (style[ci] == TOKEN_VERBATIM) {
                size_t end = voff[ci + 1]; /* channel-major: the next token's start */
                if (end > voff[ci]) memcpy(out->text + out->len, vb.text + voff[ci], end - voff[ci]);
                out->len += end - voff[ci];
                continue;
            }
            /* Undo the branch: m_o = sigma * m_c + 180 a 10^-x, exactly. */
            int64_t mval = br.sigma[i] < 0 ? -q[ci] : q[ci];
            if (br.a[i] != 0) {
                int64_t p = sisri_token_pow10i(-x[ci]), off;
                if (p == 0 || __builtin_mul_overflow((int64_t)180 * br.a[i], p, &off) ||
                    __builtin_add_overflow(mval, off, &mval))
                    goto done;
            }
            size_t tl = sisri_token_render(out->text + out->len, mval, x[ci], style[ci]);
            if (tl == 0) goto done;
            out->len += tl;
        }
    }
    rc = SISR_OK;
done:
    free(md); free(br.a); free(br.sigma); free(q); free(v); free(x); free(style);
    free(idx); free(lvl); free(voff); free(soff); free(fv); free(sch); free(wq); free(wtmp); free(wcorr); free(wkind);
    free(unit_ch); free(unit_size); free(mixR); free(mixed);
    sisri_block_text_free(&vb);
    sisri_block_text_free(&sb);
    sisri_block_model_free(&model);
    if (rc == SISR_OK) *first_frame = first, *n_out = n;
    return rc;
}
