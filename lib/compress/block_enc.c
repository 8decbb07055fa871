/*
 * block_enc.c - coding one block: the encoder's pipeline (block.h).
 *
 *   1. branch tracking       every rotation value on its continuous branch (branch_enc.c)
 *   2. segmentation          the block's action segments (segment.c, by the caller:
 *                            lib/compress/compress.c passes them in mo->seg)
 *   3. model fit             activations of the sparse model, kept where they pay
 *                            (model_enc.c, model_prune.c; MODEL_BLOCKs only)
 *   4. quantise              values to integers under the bound, predictor chosen (quantise.c)
 *   5. entropy code          branch state, model, channels and whitespace through one
 *                            adaptive range coder (this file, SPEC.md 6)
 *
 * sisri_block_encode below is that list; the rest of this file is step 5.
 */
#include "block_enc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "branch_enc.h"
#include "container.h"
#include "intcode_enc.h"
#include "model_enc.h"
#include "model_prune.h"
#include "playback_enc.h"
#include "quantise.h"
#include "rc_enc.h"
#include "sisr.h"
#include "token.h"
#include "transform_quantise.h"
#include "wavelet_enc.h"

static void code_values(rc_enc *e, block_models *md, scratch *s, int mode, size_t n,
                        int lossless, double step, int cls, const unsigned *style)
{
    sisri_pred_order(mode, n, s->idx, s->lvl);
    int bucket = 0;
    for (size_t k = 0; k < n; k++) {
        size_t t = s->idx[k];
        int c = cls;
        if (style) {
            if (style[t] == TOKEN_VERBATIM) continue;
            if (style[t] & TOK_SCI) c = CLS_SCI;
        }
        double p = sisri_pred_value(mode, s->v, n, t, s->lvl[k]);
        int64_t r = s->m[t] - sisri_predicted(s, lossless, step, p, t);
        sisri_ic_encode2(e, &md->res_zero[c][s->lvl[k]][bucket], &md->res[c][s->lvl[k]], r);
        bucket = ic_bucket(r);
    }
}

/* Step 5 for one quantised lossy channel: its mode, then the constant or the residuals in
 * coding order, each with the context of the previous residual's magnitude. */
static void code_lossy_channel(rc_enc *e, block_models *md, const clip_channel *ch, int mode,
                               int64_t konst, const int64_t *r, const uint8_t *lvl, size_t n)
{
    sisri_rc_enc_tree(e, md->mode, PRED_MODE_BITS, (unsigned)mode);
    if (mode == PRED_CONST) {
        sisri_ic_encode(e, &md->konst, konst);
        return;
    }
    int bucket = 0, cls = kind_class(ch);
    for (size_t k = 0; k < n; k++) {
        sisri_ic_encode2(e, &md->res_zero[cls][lvl[k]][bucket], &md->res[cls][lvl[k]], r[k]);
        bucket = ic_bucket(r[k]);
    }
}

/* Step 5 for the tokens of a lossless block: per channel its mode, styles, exponents (or
 * verbatim bytes) and values; then the whitespace before every token, in text order. */
static int code_lossless(rc_enc *e, block_models *md, const clip_desc *clip,
                         const bvh_block_text *txt, size_t n, scratch *s, const tokens *tk)
{
    int C = clip->nchannels;
    for (int c = 0; c < C; c++) {
        int mode = tk->mode[c];
        size_t o = (size_t)c * n;
        memcpy(s->m, tk->m + o, n * sizeof *s->m);
        memcpy(s->x, tk->x + o, n * sizeof *s->x);
        memcpy(s->style, tk->style + o, n * sizeof *s->style);
        memcpy(s->v, tk->v + o, n * sizeof *s->v);
        sisri_rc_enc_tree(e, md->mode, PRED_MODE_BITS, (unsigned)mode);
        if (clip->zeros) sisri_rc_enc_tree(e, md->zeros, TOKEN_ZEROS_BITS, (unsigned)tk->zeros[c]);
        int xref = 0;
        for (size_t t = 0; t < n; t++) {
            if (t > 0) {
                int same = s->style[t] == s->style[t - 1];
                sisri_rc_enc_bit(e, &md->style_same[0], (unsigned)!same);
                if (!same) sisri_rc_enc_tree(e, md->style_tree, TOKEN_STYLE_BITS, s->style[t]);
            } else {
                sisri_rc_enc_tree(e, md->style_tree, TOKEN_STYLE_BITS, s->style[t]);
            }
            if (s->style[t] == TOKEN_VERBATIM) {
                size_t i = t * (size_t)C + (size_t)c;
                const unsigned char *tok = (const unsigned char *)txt->text + txt->tok_off[i];
                sisri_ic_encode(e, &md->vlen, txt->tok_len[i]);
                for (size_t b = 0; b < txt->tok_len[i]; b++) sisri_rc_enc_tree(e, md->vbyte, 8, tok[b]);
            } else {
                int xw = tk->xw[o + t]; /* the token's own exponent */
                sisri_ic_encode(e, &md->xdelta, xw - xref);
                xref = xw;
            }
        }
        code_values(e, md, s, mode, n, 1, 1.0, kind_class(&clip->ch[c]), s->style);
    }
    /* Whitespace before every token, in text order, mostly "same as the one above". */
    size_t prev_end = 0;
    for (size_t t = 0; t < n; t++) {
        for (int c = 0; c < C; c++) {
            size_t i = t * (size_t)C + (size_t)c;
            size_t start = prev_end, len = txt->tok_off[i] - prev_end;
            prev_end = txt->tok_off[i] + txt->tok_len[i];
            size_t r = t > 0 ? i - (size_t)C : (c > 0 ? i - 1 : SIZE_MAX);
            if (r != SIZE_MAX) {
                size_t rend = txt->tok_off[r];
                size_t rstart = r == 0 ? 0 : txt->tok_off[r - 1] + txt->tok_len[r - 1];
                int same = rend - rstart == len &&
                           memcmp(txt->text + rstart, txt->text + start, len) == 0;
                sisri_rc_enc_bit(e, &md->sep_same[c == 0], (unsigned)!same);
                if (same) continue;
            }
            sisri_ic_encode(e, &md->seplen, (int64_t)len);
            for (size_t b = 0; b < len; b++)
                sisri_rc_enc_tree(e, md->sepbyte, 8, (unsigned char)txt->text[start + b]);
        }
    }
    return SISR_OK;
}


/* The buffers of one block's pipeline. */
typedef struct {
    double *cont;      /* step 1: n x C continuous values, frame-major */
    block_branch br;
    double *y;         /* step 3: the model's values, channel-major (NULL: no model) */
    block_model model;
    quantised q;       /* step 4, lossy */
    tokens tk;         /* step 4, lossless */
    double *dec;       /* the decoded continuous values (lossy), frame-major */
    wl_block wl;       /* step 4, TRANSFORM clips */
    int wavelet;       /* TRANSFORM clips: the channels are coded WAVELET (else predictive) */
    scratch s;
} block_work;

static void work_free(block_work *w)
{
    free(w->cont);
    free(w->br.a);
    free(w->br.sigma);
    free(w->y);
    sisri_block_model_free(&w->model);
    free(w->q.mode); free(w->q.konst); free(w->q.r); free(w->q.lvl);
    free(w->tk.m); free(w->tk.x); free(w->tk.xw); free(w->tk.style); free(w->tk.v); free(w->tk.mode); free(w->tk.zeros);
    free(w->dec);
    sisri_wl_block_free(&w->wl);
    sisri_scratch_free(&w->s);
}

static int work_alloc(block_work *w, const clip_desc *clip, size_t n, int model)
{
    size_t C = (size_t)(clip->nchannels ? clip->nchannels : 1), N = (n ? n : 1) * C;
    memset(w, 0, sizeof *w);
    w->cont = malloc(N * sizeof *w->cont);
    w->br.a = malloc(N * sizeof *w->br.a);
    w->br.sigma = malloc(N);
    int ok = w->cont && w->br.a && w->br.sigma && sisri_scratch_alloc(&w->s, n) == 0;
    if (model) ok = ok && (w->y = malloc(N * sizeof *w->y));
    if (clip->lossless) {
        w->tk.m = malloc(N * sizeof *w->tk.m);
        w->tk.x = malloc(N * sizeof *w->tk.x);
        w->tk.xw = malloc(N * sizeof *w->tk.xw);
        w->tk.style = malloc(N * sizeof *w->tk.style);
        w->tk.v = malloc(N * sizeof *w->tk.v);
        w->tk.mode = malloc(C * sizeof *w->tk.mode);
        w->tk.zeros = malloc(C * sizeof *w->tk.zeros);
        ok = ok && w->tk.m && w->tk.x && w->tk.xw && w->tk.style && w->tk.v && w->tk.mode && w->tk.zeros;
    } else {
        w->q.mode = malloc(C * sizeof *w->q.mode);
        w->q.konst = malloc(C * sizeof *w->q.konst);
        w->q.r = malloc(N * sizeof *w->q.r);
        w->q.lvl = malloc(N);
        w->dec = malloc(N * sizeof *w->dec);
        ok = ok && w->q.mode && w->q.konst && w->q.r && w->q.lvl && w->dec;
        if (clip->transform) ok = ok && sisri_wl_block_alloc(&w->wl, n, clip->nchannels) == SISR_OK;
    }
    return ok ? SISR_OK : SISR_E_NOMEM;
}

/* Step 5: the payload (first frame, n, with flag FK the step scale, then the range-coded data
 * of SPEC.md 6).  A scaled block is given its scaled channels (sisri_block_scale_channels). */
static int entropy_code(const clip_desc *clip, const bvh_block_text *txt, size_t n,
                        uint64_t first_frame, block_model_opt *mo, block_work *w, sisr_buf *payload)
{
    rc_enc e;
    sisri_rc_enc_init(&e);
    block_models *md = malloc(sizeof *md);
    int rc = md ? SISR_OK : SISR_E_NOMEM;
    if (rc == SISR_OK) {
        sisri_block_models_init(md);
        sisr_buf_varint(payload, first_frame);
        sisr_buf_varint(payload, n);
        if (clip->block_scale) sisr_buf_u8(payload, (unsigned)(clip->scale_q + 128));
        if (clip->transform) {
            sisr_buf_f64(payload, w->wl.g);
            sisr_buf_u8(payload, (unsigned)w->wl.L);
            sisr_buf_u8(payload, (unsigned)w->wl.rho);
        }
        if (clip->playback) {
            /* (no model, lossy, no TRANSFORM: the clip's flags allow nothing else) */
            rc = mo || clip->lossless || clip->transform
                     ? SISR_E_GENERIC
                     : sisri_pb_encode(clip, &w->br, w->q.mode, w->q.konst, w->q.r, w->q.lvl, n, payload);
            free(md);
            sisri_rc_enc_free(&e);
            return rc;
        }
        sisri_branch_encode(&e, md, clip, &w->br, n);
        if (mo && !clip->lossless) {
            size_t before = e.len;
            sisri_model_encode(&e, md, clip, mo->dict, &w->model);
            mo->model_bytes = e.len - before; /* to a few bytes: the coder's pending carry */
        }
        if (clip->transform)
            /* the joints' mixing (SPEC.md 6.11); none when the block is coded predictively */
            for (int u = 0; u < w->wl.nunits; u++) {
                if (w->wl.unit_size[u] != 3) continue;
                int mixed = w->wavelet && w->wl.mixed[u];
                sisri_rc_enc_bit(&e, md->w_mix, (unsigned)mixed);
                for (int k = 0; mixed && k < 4; k++) sisri_ic_encode(&e, &md->w_quat, w->wl.quat[4 * u + k]);
            }
        if (clip->transform && w->wavelet) {
            const int64_t *xq = NULL;
            int det = 1;
            for (int c = 0; c < clip->nchannels; c++) {
                const int64_t *q = w->wl.q + (size_t)c * n;
                sisri_rc_enc_tree(&e, md->mode, PRED_MODE_BITS, PRED_WAVELET);
                sisri_wl_channel_encode(&e, md, &w->wl.lay, &det, q, xq,
                                        w->wl.has_corr[c] ? w->wl.corr + (size_t)c * n : NULL);
                if (det) xq = q;
            }
        } else if (clip->lossless) {
            rc = code_lossless(&e, md, clip, txt, n, &w->s, &w->tk);
        } else {
            for (int c = 0; c < clip->nchannels; c++)
                code_lossy_channel(&e, md, &clip->ch[c], w->q.mode[c], w->q.konst[c],
                                   w->q.r + (size_t)c * n, w->q.lvl + (size_t)c * n, n);
        }
    }
    if (rc == SISR_OK) {
        sisri_rc_enc_finish(&e);
        if (e.oom) rc = SISR_E_NOMEM;
    }
    if (rc == SISR_OK) {
        sisr_buf_put(payload, e.buf, e.len);
        rc = payload->oom ? SISR_E_NOMEM : SISR_OK;
    }
    sisri_rc_enc_free(&e);
    free(md);
    return rc;
}

/* A TRANSFORM block whose hard bound is within about twice the mean target, or under a
 * world-space bound: the predictive
 * coder under that bound (its errors spread evenly over +-bound, a mean of about half of it)
 * may meet the target in fewer bytes than the transform with its corrections.  Kept, in place
 * of what payload holds from start on, when it does. */
static int try_predictive(const clip_desc *clip, const double *values, const bvh_block_text *txt,
                          size_t n, uint64_t first_frame, block_model_opt *mo, block_work *w,
                          size_t start, sisr_buf *payload)
{
    double E = clip->mean_target, bound = 0;
    for (int c = 0; c < clip->nchannels; c++)
        if (BVH_IS_ROT(clip->ch[c].kind) && clip->ch[c].bound > bound) bound = clip->ch[c].bound;
    /* under a world-space bound (flag FK) the channels' bounds are the allocation's, often far
     * below E: the predictive coder is always tried */
    if (!(bound > 0 && (bound <= 2.1 * E || clip->block_scale))) return SISR_OK;
    size_t N = (n ? n : 1) * (size_t)(clip->nchannels ? clip->nchannels : 1);
    double *dec = malloc(N * sizeof *dec);
    sisr_buf alt = {0};
    if (!dec) return SISR_E_NOMEM;
    int rc = sisri_quantise_lossy(clip, values, w->cont, &w->br, n, w->y, &w->s, &w->q, dec);
    if (rc == SISR_OK && sisri_block_mean_rot_error(clip, values, dec, &w->br, n) <= 1.05 * E) {
        w->wavelet = 0;
        size_t model_bytes = mo ? mo->model_bytes : 0;
        rc = entropy_code(clip, txt, n, first_frame, mo, w, &alt);
        if (mo) mo->model_bytes = model_bytes; /* the same model: the same bytes */
        if (rc == SISR_OK && alt.len < payload->len - start) {
            payload->len = start;
            sisr_buf_put(payload, alt.data, alt.len);
            rc = payload->oom ? SISR_E_NOMEM : SISR_OK;
            memcpy(w->dec, dec, N * sizeof *dec);
        }
    }
    sisr_buf_free(&alt);
    free(dec);
    return rc;
}

int sisri_block_encode(const clip_desc *clip, const double *values, const bvh_block_text *txt,
                       size_t n, uint64_t first_frame, block_model_opt *mo, sisr_buf *payload,
                       block_text *out)
{
    block_work w;
    int model = mo && !clip->lossless;
    int rc = work_alloc(&w, clip, n, model);
    /* 1. branch tracking */
    if (rc == SISR_OK) rc = sisri_branch_choose(clip, values, n, &w.br, w.cont);
    /* 2. segmentation: mo->seg, made by the caller for the block; 3. model fit */
    if (rc == SISR_OK && model) {
        rc = sisri_model_fit(mo->params, mo->dict, clip, w.cont, n, mo->seg, &w.model);
        if (rc == SISR_OK)
            rc = sisri_prune_model(clip, w.cont, n, &w.s, &w.model, mo->dict, mo->params, mo->force, w.y);
        mo->kept_channels = 0;
        for (int c = 0; rc == SISR_OK && c < clip->nchannels; c++) mo->kept_channels += w.model.natoms[c] > 0;
    }
    /* 4. quantise */
    if (rc == SISR_OK)
        rc = clip->lossless    ? sisri_tokenise(clip, txt, &w.br, n, &w.s, &w.tk)
             : clip->transform ? sisri_transform_quantise(clip, values, w.cont, &w.br, n, w.y, &w.wl, w.dec)
                               : sisri_quantise_lossy(clip, values, w.cont, &w.br, n, w.y, &w.s, &w.q, w.dec);
    /* 5. entropy code */
    w.wavelet = clip->transform;
    size_t start = payload->len;
    if (rc == SISR_OK) rc = entropy_code(clip, txt, n, first_frame, mo, &w, payload);
    if (rc == SISR_OK && clip->transform) rc = try_predictive(clip, values, txt, n, first_frame, mo, &w, start, payload);
    /* and the text the decoder will write, for the checksums */
    if (rc == SISR_OK && clip->lossless) {
        if (sisri_block_text_reserve(out, txt->text_len) != 0) rc = SISR_E_NOMEM;
        else {
            memcpy(out->text + out->len, txt->text, txt->text_len);
            out->len += txt->text_len;
        }
    } else if (rc == SISR_OK) {
        rc = sisri_block_render_lossy(clip, w.dec, &w.br, n, out);
    }
    work_free(&w);
    return rc;
}
