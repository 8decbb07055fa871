/* quantise.c - step 4 of the block pipeline (quantise.h). */
#include "quantise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "intcode.h"
#include "sisr.h"
#include "token.h"
#include "token_enc.h"

void sisri_scratch_free(scratch *s)
{
    free(s->m); free(s->v); free(s->x); free(s->style); free(s->idx); free(s->lvl);
}

int sisri_scratch_alloc(scratch *s, size_t n)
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
int64_t sisri_predicted(const scratch *s, int lossless, double step, double p, size_t t)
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
        cost_add(&acc, s->lvl[k], s->m[t] - sisri_predicted(s, lossless, step, p, t));
    }
    return cost_bits(&acc);
}

int sisri_choose_mode(scratch *s, size_t n, int lossless, double step, const unsigned *style)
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
int sisri_best_mode(const clip_channel *ch, const double *x, size_t n, scratch *s, int64_t *r,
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

int sisri_quantise_lossy_channel(const clip_channel *ch, const double *x, size_t n, scratch *s,
                                 int64_t *r, int64_t *konst)
{
    double lo, hi;
    if (fits_const(ch, x, n, &lo, &hi)) {
        /* constant within the bound: one value on a grid of step / 2 */
        *konst = (int64_t)llround((lo + hi) / ch->step);
        for (size_t t = 0; t < n; t++) s->v[t] = (double)*konst * (0.5 * ch->step);
        return PRED_CONST;
    }
    uint64_t bits;
    int mode = sisri_best_mode(ch, x, n, s, r, &bits);
    lossy_run(s, mode, x, n, ch->step, r);
    return mode;
}

/* sisri_lossy_channel_bits (quantise.h). */
double sisri_lossy_channel_bits(const clip_channel *ch, const double *x, size_t n, scratch *s,
                                 int64_t *r)
{
    double lo, hi;
    uint64_t bits;
    if (fits_const(ch, x, n, &lo, &hi)) return 12;
    sisri_best_mode(ch, x, n, s, r, &bits);
    return (double)bits + 4;
}

/* Bits of x under one predictor (CONST when it fits), for the rate-based atom selection. */
double sisri_lossy_mode_bits(const clip_channel *ch, int mode, const double *x, size_t n, scratch *s,
                        int64_t *r)
{
    double lo, hi;
    if (fits_const(ch, x, n, &lo, &hi)) return 12;
    return (double)lossy_run(s, mode, x, n, ch->step, r) + 4;
}


int sisri_quantise_lossy(const clip_desc *clip, const double *orig, const double *cont,
                         const block_branch *br, size_t n, const double *y, scratch *s,
                         quantised *q, double *dec)
{
    int C = clip->nchannels;
    double *x = malloc((n ? n : 1) * sizeof *x);
    if (!x) return SISR_E_NOMEM;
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
        int64_t *rc_r = q->r + (size_t)c * n;
        q->mode[c] = sisri_quantise_lossy_channel(ch, x, n, s, rc_r, &q->konst[c]);
        memcpy(q->lvl + (size_t)c * n, s->lvl, n);
        /* Self-check of the guarantee, on exactly what the decoder will write. */
        double scale = pow(10.0, ch->out_dec);
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            dec[i] = yc ? yc[t] + s->v[t] : s->v[t];
            double written = sisri_written_value(br->sigma[i], br->a[i], dec[i], scale);
            if (!(fabs(written - orig[i]) <= ch->bound)) { rc = SISR_E_GENERIC; break; }
        }
    }
    free(x);
    return rc;
}

/* Flag ZEROS: the count z of trailing zeros the channel's tokens in the block are coded
 * without (SPEC.md 6.7): every token with x + z <= 0 (fixed notation: z decimals or more)
 * must have a mantissa that 10^z divides, and among the z that allow it the one that takes
 * the most digits away (z times the nonzero mantissas it applies to) wins; 0 if none does. */
static int channel_zeros(const scratch *s, size_t n)
{
    int best = 0;
    size_t best_digits = 0;
    for (int z = 1; z <= TOKEN_ZEROS_MAX; z++) {
        int64_t f = sisri_token_pow10i(z);
        size_t count = 0;
        int ok = 1;
        for (size_t t = 0; t < n && ok; t++) {
            if (s->style[t] == TOKEN_VERBATIM || s->x[t] + z > 0 || s->m[t] == 0) continue;
            ok = s->m[t] % f == 0;
            count++;
        }
        if (ok && (size_t)z * count > best_digits) {
            best = z;
            best_digits = (size_t)z * count;
        }
    }
    return best;
}

/* Lossless: every token as (m, x, style) on the continuous branch, or verbatim. */
int sisri_tokenise(const clip_desc *clip, const bvh_block_text *txt, const block_branch *br,
                   size_t n, scratch *s, tokens *tk)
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
        size_t o = (size_t)c * n;
        memcpy(tk->xw + o, s->x, n * sizeof *s->x); /* the exponents as written */
        int z = clip->zeros ? channel_zeros(s, n) : 0;
        if (z) {
            int64_t f = sisri_token_pow10i(z);
            for (size_t t = 0; t < n; t++) {
                if (s->style[t] == TOKEN_VERBATIM || s->x[t] + z > 0) continue;
                s->m[t] /= f;
                s->x[t] += z;
                s->v[t] = sisri_token_value(s->m[t], s->x[t]);
            }
        }
        tk->zeros[c] = z;
        tk->mode[c] = sisri_choose_mode(s, n, 1, 1.0, s->style);
        memcpy(tk->m + o, s->m, n * sizeof *s->m);
        memcpy(tk->x + o, s->x, n * sizeof *s->x);
        memcpy(tk->style + o, s->style, n * sizeof *s->style);
        memcpy(tk->v + o, s->v, n * sizeof *s->v);
    }
    return SISR_OK;
}
