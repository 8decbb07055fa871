/* block_enc.c - encoder of one block (see block.h for the pipeline). */
#include "block.h"
#include "token_enc.h"
#include "rc_enc.h"
#include "intcode_enc.h"
#include "branch_enc.h"
#include "block_enc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "branch.h"
#include "container.h"
#include "model_enc.h"
#include "sisr.h"

/* Per-channel scratch, reused across the channels of a block. */
typedef struct {
    int64_t *m;     /* grid integers */
    double *v;      /* their values */
    int *x;         /* lossless: decimal exponents */
    unsigned *style;
    uint32_t *idx;
    uint8_t *lvl;
} scratch;

static void scratch_free(scratch *s)
{
    free(s->m); free(s->v); free(s->x); free(s->style); free(s->idx); free(s->lvl);
}

static int scratch_alloc(scratch *s, size_t n)
{
    size_t k = n ? n : 1;
    s->m = malloc(k * sizeof *s->m);
    s->v = malloc(k * sizeof *s->v);
    s->x = malloc(k * sizeof *s->x);
    s->style = malloc(k * sizeof *s->style);
    s->idx = malloc(k * sizeof *s->idx);
    s->lvl = malloc(k);
    return (s->m && s->v && s->x && s->style && s->idx && s->lvl) ? 0 : -1;
}

/* Estimated coded size of a channel: the empirical entropy of the residual tokens (zero,
 * or sign and bit length) per context level, plus the raw mantissa bits.  This tracks what
 * the adaptive coder will spend far better than a fixed bits-per-magnitude rule, so the
 * predictor choice follows the real cost. */
typedef struct {
    uint32_t cnt[PRED_CTX_LEVELS][128];
    uint64_t raw;
} cost_acc;

static void cost_add(cost_acc *a, int lvl, int64_t r)
{
    if (r == 0) {
        a->cnt[lvl][0]++;
        return;
    }
    uint64_t mag = r < 0 ? (uint64_t)0 - (uint64_t)r : (uint64_t)r;
    int nb = ic_bitlen(mag);
    a->cnt[lvl][2 * nb - 1 + (r < 0)]++;
    a->raw += (uint64_t)(nb - 1);
}

static uint64_t cost_bits(const cost_acc *a)
{
    double bits = (double)a->raw;
    for (int l = 0; l < PRED_CTX_LEVELS; l++) {
        uint64_t n = 0;
        for (int k = 0; k < 128; k++) n += a->cnt[l][k];
        for (int k = 0; k < 128; k++)
            if (a->cnt[l][k]) bits += a->cnt[l][k] * log2((double)n / a->cnt[l][k]);
    }
    return (uint64_t)bits;
}

/* Grid integer of the prediction p for sample t. */
static int64_t predicted(const scratch *s, int lossless, double step, double p, size_t t)
{
    return sisri_pred_round(lossless ? sisri_token_scale(p, s->x[t]) : p / step);
}

/* Estimated bits of a channel under `mode` (samples with skip[t] set are not coded). */
static uint64_t mode_cost(scratch *s, int mode, size_t n, int lossless, double step,
                          const unsigned *style)
{
    sisri_pred_order(mode, n, s->idx, s->lvl);
    cost_acc acc;
    memset(&acc, 0, sizeof acc);
    for (size_t k = 0; k < n; k++) {
        size_t t = s->idx[k];
        if (style && style[t] == TOKEN_VERBATIM) continue;
        double p = sisri_pred_value(mode, s->v, n, t, s->lvl[k]);
        cost_add(&acc, s->lvl[k], s->m[t] - predicted(s, lossless, step, p, t));
    }
    return cost_bits(&acc);
}

static int choose_mode(scratch *s, size_t n, int lossless, double step, const unsigned *style)
{
    int best = PRED_ORDER2;
    uint64_t best_bits = UINT64_MAX;
    for (int mode = PRED_ORDER2; mode < PRED_MODES; mode++) {
        if (!pred_mode_fits(mode, n)) break;
        uint64_t b = mode_cost(s, mode, n, lossless, step, style);
        if (b < best_bits) {
            best_bits = b;
            best = mode;
        }
    }
    return best;
}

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
        int64_t r = s->m[t] - predicted(s, lossless, step, p, t);
        sisri_ic_encode2(e, &md->res_zero[c][s->lvl[k]][bucket], &md->res[c][s->lvl[k]], r);
        bucket = ic_bucket(r);
    }
}

/* SZ-style error-bounded quantisation along the coding order of `mode`: each residual is
 * round((x - p) / step) against the prediction p from already decoded values, so every
 * decoded value p + r * step lies within step / 2 of x.  Fills v (decoded) and r; returns the
 * estimated bits. */
static uint64_t lossy_run(scratch *s, int mode, const double *x, size_t n, double step,
                          int64_t *r)
{
    sisri_pred_order(mode, n, s->idx, s->lvl);
    cost_acc acc;
    memset(&acc, 0, sizeof acc);
    for (size_t k = 0; k < n; k++) {
        size_t t = s->idx[k];
        double p = sisri_pred_value(mode, s->v, n, t, s->lvl[k]);
        int64_t q = sisri_pred_round((x[t] - p) / step);
        s->v[t] = p + (double)q * step;
        r[k] = q;
        cost_add(&acc, s->lvl[k], q);
    }
    return cost_bits(&acc);
}

/* Whether x stays within half a step (CONST mode); its range in *lo, *hi. */
static int fits_const(const clip_channel *ch, const double *x, size_t n, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (size_t t = 0; t < n; t++) {
        if (x[t] < *lo) *lo = x[t];
        if (x[t] > *hi) *hi = x[t];
    }
    return *hi - *lo <= 0.5 * ch->step;
}

/* The predictor of fewest estimated bits for x, and those bits. */
static int best_mode(const clip_channel *ch, const double *x, size_t n, scratch *s, int64_t *r,
                     uint64_t *bits)
{
    uint64_t best = UINT64_MAX;
    int mode = PRED_ORDER2;
    for (int m = PRED_ORDER2; m < PRED_MODES; m++) {
        if (!pred_mode_fits(m, n)) break;
        uint64_t b = lossy_run(s, m, x, n, ch->step, r);
        if (b < best) { best = b; mode = m; }
    }
    *bits = best;
    return mode;
}

/* Codes one lossy channel x (continuous values): CONST when it fits in half a step, else the
 * predictor of fewest estimated bits.  Leaves the decoded values in s->v. */
static void code_lossy_channel(rc_enc *e, block_models *md, const clip_channel *ch,
                               const double *x, size_t n, scratch *s, int64_t *r)
{
    double lo, hi;
    if (fits_const(ch, x, n, &lo, &hi)) {
        /* constant within the bound: one value on a grid of step / 2 */
        int64_t k = (int64_t)llround((lo + hi) / ch->step);
        sisri_rc_enc_tree(e, md->mode, PRED_MODE_BITS, (unsigned)PRED_CONST);
        sisri_ic_encode(e, &md->konst, k);
        for (size_t t = 0; t < n; t++) s->v[t] = (double)k * (0.5 * ch->step);
        return;
    }
    uint64_t bits;
    int mode = best_mode(ch, x, n, s, r, &bits);
    lossy_run(s, mode, x, n, ch->step, r);
    sisri_rc_enc_tree(e, md->mode, PRED_MODE_BITS, (unsigned)mode);
    int bucket = 0, cls = kind_class(ch);
    for (size_t k = 0; k < n; k++) {
        sisri_ic_encode2(e, &md->res_zero[cls][s->lvl[k]][bucket], &md->res[cls][s->lvl[k]], r[k]);
        bucket = ic_bucket(r[k]);
    }
}

/* The estimated bits code_lossy_channel would spend on x (its choice, without coding). */
static double lossy_channel_bits(const clip_channel *ch, const double *x, size_t n, scratch *s,
                                 int64_t *r)
{
    double lo, hi;
    uint64_t bits;
    if (fits_const(ch, x, n, &lo, &hi)) return 12;
    best_mode(ch, x, n, s, r, &bits);
    return (double)bits + 4;
}

/* Bits of x under one predictor (CONST when it fits), for the rate-based atom selection. */
static double mode_bits(const clip_channel *ch, int mode, const double *x, size_t n, scratch *s,
                        int64_t *r)
{
    double lo, hi;
    if (fits_const(ch, x, n, &lo, &hi)) return 12;
    return (double)lossy_run(s, mode, x, n, ch->step, r) + 4;
}

/* Choosing atoms by rate: an activation of channel c stays only if the residual bits it saves
 * exceed its own (backward elimination, weakest first, with the predictor of the full model
 * held fixed).  x: the channel, y and d: scratch. */
static int rate_select(const clip_channel *ch, const double *x, size_t n, scratch *s, int64_t *r,
                       block_model *m, const sparse_dict *dict, int c, double *y, double *d,
                       double *work)
{
    size_t na = m->natoms[c];
    sparse_atom *all = m->atoms[c], *trial = malloc((na ? na : 1) * sizeof *trial);
    size_t *order = malloc((na ? na : 1) * sizeof *order);
    unsigned char *alive = malloc(na ? na : 1);
    if (!trial || !order || !alive) { free(trial); free(order); free(alive); return SISR_E_NOMEM; }
    for (size_t k = 0; k < na; k++) { order[k] = k; alive[k] = 1; }
    /* weakest first (total weight; insertion sort: na is small) */
    for (size_t i = 1; i < na; i++)
        for (size_t j = i; j > 0; j--) {
            double wa = 0, wb = 0;
            for (int q = 0; q < all[order[j]].nb; q++) wa += all[order[j]].w[q];
            for (int q = 0; q < all[order[j - 1]].nb; q++) wb += all[order[j - 1]].w[q];
            if (wa >= wb) break;
            size_t t = order[j]; order[j] = order[j - 1]; order[j - 1] = t;
        }
    sisri_model_reconstruct(m, dict, c, n, y, work);
    for (size_t t = 0; t < n; t++) d[t] = x[t] - y[t];
    uint64_t full_bits;
    int mode = best_mode(ch, d, n, s, r, &full_bits);
    double base = mode_bits(ch, mode, d, n, s, r) + sisri_model_channel_bits(m, c, dict);
    for (size_t i = 0; i < na; i++) {
        alive[order[i]] = 0;
        size_t k = 0;
        for (size_t j = 0; j < na; j++)
            if (alive[j]) trial[k++] = all[j];
        m->atoms[c] = trial;
        m->natoms[c] = k;
        sisri_model_reconstruct(m, dict, c, n, y, work);
        for (size_t t = 0; t < n; t++) d[t] = x[t] - y[t];
        double cost = mode_bits(ch, mode, d, n, s, r) + (k ? sisri_model_channel_bits(m, c, dict) : 0);
        if (cost < base) base = cost;
        else alive[order[i]] = 1;
    }
    size_t k = 0;
    for (size_t j = 0; j < na; j++)
        if (alive[j]) all[k++] = all[j];
    m->atoms[c] = all;
    m->natoms[c] = k;
    free(trial);
    free(order);
    free(alive);
    return SISR_OK;
}

/* Exchanges channel c's free-form activations with its Eq. 1 alternative. */
static void swap_forms(block_model *m, int c)
{
    sparse_atom *a = m->atoms[c];
    size_t na = m->natoms[c];
    m->atoms[c] = m->alt_atoms[c];
    m->natoms[c] = m->alt_natoms[c];
    m->alt_atoms[c] = a;
    m->alt_natoms[c] = na;
    m->form[c] ^= 1;
}

/* The model's values y (channel-major C x n) of the channels that keep it.  Unless `force`,
 * a channel keeps its activations only if model + residual is estimated cheaper than the
 * residual alone, and a unit keeps its times only if its channels' savings pay for them. */
static int prune_model(const clip_desc *clip, const double *cont, size_t n, scratch *s,
                       block_model *m, const sparse_dict *dict, const model_params *mp, int force,
                       double *y)
{
    int C = clip->nchannels;
    double *x = malloc((n ? n : 1) * sizeof *x), *d = malloc((n ? n : 1) * sizeof *d);
    double *work = malloc(sisri_model_work_size(m, n) * sizeof *work);
    int64_t *r = malloc((n ? n : 1) * sizeof *r);
    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    int rc = SISR_E_NOMEM;
    if (!x || !d || !work || !r || !unit_ch || !unit_size) goto done;
    int nu = sisri_branch_units(clip, unit_ch, unit_size);
    for (int u = 0; u < nu; u++) {
        double saving = 0, tbits = 0;
        int kept = 0;
        for (int j = 0; j < unit_size[u]; j++) {
            int c = unit_ch[3 * u + j];
            double *yc = y + (size_t)c * n;
            if (!m->natoms[c]) { memset(yc, 0, n * sizeof *yc); continue; }
            if (tbits == 0) tbits = sisri_model_times_bits(m->atoms[c], m->natoms[c]);
            sisri_model_reconstruct(m, dict, c, n, yc, work);
            for (size_t t = 0; t < n; t++) {
                x[t] = cont[t * (size_t)C + (size_t)c];
                d[t] = x[t] - yc[t];
            }
            double pbits = lossy_channel_bits(&clip->ch[c], x, n, s, r);
            double sv = pbits - lossy_channel_bits(&clip->ch[c], d, n, s, r) -
                        sisri_model_channel_bits(m, c, dict);
            if (m->alt_atoms && m->alt_natoms[c]) {
                /* the Eq. 1 form instead, if it is estimated cheaper */
                swap_forms(m, c);
                sisri_model_reconstruct(m, dict, c, n, d, work);
                for (size_t t = 0; t < n; t++) d[t] = x[t] - d[t];
                double sv1 = pbits - lossy_channel_bits(&clip->ch[c], d, n, s, r) -
                             sisri_model_channel_bits(m, c, dict);
                if (sv1 > sv) {
                    sv = sv1;
                    sisri_model_reconstruct(m, dict, c, n, yc, work);
                } else {
                    swap_forms(m, c);
                }
            }
            if (mp->rate && m->natoms[c]) {
                rc = rate_select(&clip->ch[c], x, n, s, r, m, dict, c, yc, d, work);
                if (rc) goto done;
                sisri_model_reconstruct(m, dict, c, n, yc, work);
                for (size_t t = 0; t < n; t++) d[t] = x[t] - yc[t];
                sv = pbits - lossy_channel_bits(&clip->ch[c], d, n, s, r) -
                     (m->natoms[c] ? sisri_model_channel_bits(m, c, dict) : 0);
                rc = SISR_E_NOMEM;
            }
            if ((force || sv > 0) && m->natoms[c]) {
                saving += sv;
                kept++;
            } else {
                m->natoms[c] = 0;
                memset(yc, 0, n * sizeof *yc);
            }
        }
        if (!force && kept && saving <= tbits)
            for (int j = 0; j < unit_size[u]; j++) {
                int c = unit_ch[3 * u + j];
                m->natoms[c] = 0;
                memset(y + (size_t)c * n, 0, n * sizeof *y);
            }
    }
    /* channels outside rotation units never carry the model */
    for (int c = 0; c < C; c++)
        if (!BVH_IS_ROT(clip->ch[c].kind)) {
            m->natoms[c] = 0;
            memset(y + (size_t)c * n, 0, n * sizeof *y);
        }
    rc = SISR_OK;
done:
    free(x); free(d); free(work); free(r); free(unit_ch); free(unit_size);
    return rc;
}

static int encode_lossy(rc_enc *e, block_models *md, const clip_desc *clip, const double *orig,
                        const double *cont, const block_branch *br, size_t n, scratch *s,
                        const double *y, double *dec)
{
    int C = clip->nchannels;
    double *x = malloc((n ? n : 1) * sizeof *x);
    int64_t *r = malloc((n ? n : 1) * sizeof *r);
    if (!x || !r) { free(x); free(r); return SISR_E_NOMEM; }
    int rc = SISR_OK;
    for (int c = 0; c < C && rc == SISR_OK; c++) {
        const clip_channel *ch = &clip->ch[c];
        const double *yc = y ? y + (size_t)c * n : NULL;
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            if (!(fabs(orig[i]) < 1e9) || !(fabs(cont[i]) < 1e9)) { rc = SISR_E_LIMIT; break; }
            x[t] = yc ? cont[i] - yc[t] : cont[i];
        }
        if (rc) break;
        code_lossy_channel(e, md, ch, x, n, s, r);
        /* Self-check of the guarantee, on exactly what the decoder will write. */
        double scale = pow(10.0, ch->out_dec);
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            dec[i] = yc ? yc[t] + s->v[t] : s->v[t];
            double o = br->sigma[i] * dec[i] + 180.0 * br->a[i];
            double written = (double)llround(o * scale) / scale;
            if (!(fabs(written - orig[i]) <= ch->bound)) { rc = SISR_E_GENERIC; break; }
        }
    }
    free(x);
    free(r);
    return rc;
}

/* Lossless: every token as (m, x, style) on the continuous branch, or verbatim. */
static int encode_lossless(rc_enc *e, block_models *md, const clip_desc *clip,
                           const bvh_block_text *txt, const block_branch *br, size_t n,
                           scratch *s)
{
    int C = clip->nchannels;
    for (int c = 0; c < C; c++) {
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            const char *tok = txt->text + txt->tok_off[i];
            size_t len = txt->tok_len[i];
            int64_t m;
            int x;
            unsigned st;
            int ok = sisri_token_parse(tok, len, &m, &x, &st);
            int32_t a = br->a[i];
            if (ok && a != 0) {
                /* m_c = sigma * (m - 180 a 10^-x), exactly, or verbatim. */
                int64_t p = sisri_token_pow10i(-x), off;
                if (x > 0 || p == 0 || __builtin_mul_overflow((int64_t)180 * a, p, &off) ||
                    __builtin_sub_overflow(m, off, &m))
                    ok = 0;
            }
            if (ok && br->sigma[i] < 0) m = -m;
            if (ok && (m > INT64_C(1000000000000000000) || m < -INT64_C(1000000000000000000)))
                ok = 0;
            if (ok) {
                s->m[t] = m;
                s->x[t] = x;
                s->style[t] = st;
                s->v[t] = sisri_token_value(m, x);
            } else {
                if (len > TOKEN_VERBATIM_MAX) return SISR_E_LIMIT;
                s->m[t] = 0;
                s->x[t] = 0;
                s->style[t] = TOKEN_VERBATIM;
                s->v[t] = br->sigma[i] * (sisri_token_verbatim_value(tok, len) - 180.0 * a);
            }
        }
        int mode = choose_mode(s, n, 1, 1.0, s->style);
        sisri_rc_enc_tree(e, md->mode, PRED_MODE_BITS, (unsigned)mode);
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
                sisri_ic_encode(e, &md->xdelta, s->x[t] - xref);
                xref = s->x[t];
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

int sisri_block_encode(const clip_desc *clip, const double *values, const bvh_block_text *txt,
                 size_t n, uint64_t first_frame, block_model_opt *mo, sisr_buf *payload,
                 block_text *out)
{
    int C = clip->nchannels;
    size_t N = n * (size_t)C;
    double *cont = malloc((N ? N : 1) * sizeof *cont);
    double *dec = malloc((N ? N : 1) * sizeof *dec); /* decoded continuous values */
    block_branch br = {malloc((N ? N : 1) * sizeof(int32_t)), malloc(N ? N : 1)};
    block_models *md = malloc(sizeof *md);
    double *y = NULL; /* the model's values, channel-major */
    block_model model;
    memset(&model, 0, sizeof model);
    scratch s = {0};
    rc_enc e;
    sisri_rc_enc_init(&e);
    int rc = SISR_E_NOMEM;
    if (!cont || !dec || !br.a || !br.sigma || !md || scratch_alloc(&s, n)) goto done;
    rc = sisri_branch_choose(clip, values, n, &br, cont);
    if (rc) goto done;
    sisri_block_models_init(md);
    sisr_buf_varint(payload, first_frame);
    sisr_buf_varint(payload, n);
    sisri_branch_encode(&e, md, clip, &br, n);
    if (clip->lossless) {
        rc = encode_lossless(&e, md, clip, txt, &br, n, &s);
        if (rc == SISR_OK && sisri_block_text_reserve(out, txt->text_len) == 0) {
            memcpy(out->text + out->len, txt->text, txt->text_len);
            out->len += txt->text_len;
        } else if (rc == SISR_OK) rc = SISR_E_NOMEM;
    } else {
        if (mo) {
            y = malloc((N ? N : 1) * sizeof *y);
            if (!y) { rc = SISR_E_NOMEM; goto done; }
            rc = sisri_model_fit(mo->params, mo->dict, clip, cont, n, mo->seg, &model);
            if (rc == SISR_OK) rc = prune_model(clip, cont, n, &s, &model, mo->dict, mo->params, mo->force, y);
            if (rc) goto done;
            size_t before = e.len;
            sisri_model_encode(&e, md, clip, mo->dict, &model);
            mo->model_bytes = e.len - before; /* to a few bytes: the coder's pending carry */
            mo->kept_channels = 0;
            for (int c = 0; c < C; c++) mo->kept_channels += model.natoms[c] > 0;
        }
        rc = encode_lossy(&e, md, clip, values, cont, &br, n, &s, y, dec);
        if (rc == SISR_OK) rc = sisri_block_render_lossy(clip, dec, &br, n, out);
    }
    if (rc) goto done;
    sisri_rc_enc_finish(&e);
    if (e.oom) { rc = SISR_E_NOMEM; goto done; }
    sisr_buf_put(payload, e.buf, e.len);
    rc = payload->oom ? SISR_E_NOMEM : SISR_OK;
done:
    sisri_rc_enc_free(&e);
    scratch_free(&s);
    free(md);
    free(y);
    sisri_block_model_free(&model);
    free(cont);
    free(dec);
    free(br.a);
    free(br.sigma);
    return rc;
}
