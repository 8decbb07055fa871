/* transform_quantise.c - quantisation and step search of a TRANSFORM block
 * (transform_quantise.h). */
#include "transform_quantise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"
#include "wavelet_enc.h"

/* Encoder choices (a decoder reads L and rho from the block). */
#define WL_LEVELS 10          /* as many as the block allows, up to 10 (against 6: 0.2 to 24 %
                                 fewer bytes at the same mean, most at loose targets) */
#define WL_DEADZONE (1.0 / 3) /* a detail codes |q| = floor(|c| / step + 1/3): bins of 4/3 step at 0 */
#define WL_DEADZONE_ALONE 0.0 /* ... + 0 where its context is all zeros (measured: 0.2 to 5.6 %
                                 fewer bytes at the same mean error) */
#define WL_RHO 10             /* details decode at (|q| + 10/64) step: below the bin's middle, the
                                 coefficients being Laplacian (16/64: 1 to 2.4 % more bytes) */
#define WL_BISECTIONS 12      /* of the step factor, after bracketing: g known to 2^(1/4096) */

int sisri_wl_block_alloc(wl_block *b, size_t n, int C)
{
    size_t N = (n ? n : 1) * (size_t)(C ? C : 1);
    memset(b, 0, sizeof *b);
    b->q = malloc(N * sizeof *b->q);
    b->corr = malloc(N * sizeof *b->corr);
    b->has_corr = malloc((size_t)(C ? C : 1));
    return b->q && b->corr && b->has_corr ? SISR_OK : SISR_E_NOMEM;
}

void sisri_wl_block_free(wl_block *b)
{
    free(b->q);
    free(b->corr);
    free(b->has_corr);
    memset(b, 0, sizeof *b);
}

typedef struct {
    const clip_desc *clip;
    const double *orig, *cont, *W; /* W: the forward transform of every channel, channel-major */
    const double *y;               /* the sparse model's values, channel-major, or NULL */
    const block_branch *br;
    size_t n;
    double *w, *tmp;
} search;

/* The block quantised with factor g into wb and dec; the mean rotation error in
 * wb->mean_error.  SISR_OK or SISR_E_GENERIC (a value outside its bound after correction). */
static int trial(const search *s, double g, wl_block *wb, double *dec)
{
    const clip_desc *clip = s->clip;
    int C = clip->nchannels;
    size_t n = s->n, na = wb->lay.m[wb->lay.J];
    double sum = 0;
    size_t nrot = 0;
    const int64_t *xq = NULL; /* the codes of the last channel with details (wavelet.h) */
    for (int c = 0; c < C; c++) {
        const clip_channel *ch = &clip->ch[c];
        double step = g * ch->step;
        const double *Wc = s->W + (size_t)c * n;
        int64_t *q = wb->q + (size_t)c * n, *corr = wb->corr + (size_t)c * n;
        for (size_t i = 0; i < na; i++) q[i] = llround(Wc[i] / step);
        /* details in coding order, so that each sees its context as the coder will: a
         * coefficient whose neighbours are all zero costs the most bits to code as non-zero,
         * and gets the wider dead zone */
        memset(q + na, 0, (n - na) * sizeof *q);
        for (int j = wb->lay.J; j >= 1; j--) {
            size_t off = wb->lay.m[j], len = wb->lay.m[j - 1] - off;
            for (size_t i = 0; i < len; i++) {
                int z, mc;
                sisri_wl_ctx(&wb->lay, q, xq, j, i, &z, &mc);
                double a = floor(fabs(Wc[off + i]) / step + (z % 6 == 0 ? WL_DEADZONE_ALONE : WL_DEADZONE));
                q[off + i] = Wc[off + i] < 0 ? -(int64_t)a : (int64_t)a;
            }
        }
        if (sisri_wl_has_details(&wb->lay, q)) xq = q;
        sisri_wl_dequantise(&wb->lay, q, step, wb->rho, s->w);
        sisri_wl_inverse(&wb->lay, s->w, s->tmp);
        double scale = pow(10.0, ch->out_dec);
        int rot = BVH_IS_ROT(ch->kind), has = 0;
        const double *yc = s->y ? s->y + (size_t)c * n : NULL;
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            /* the decoder's order: the transform, its correction, then the model (6.8) */
            double v = yc ? yc[t] + s->w[t] : s->w[t];
            double written = (double)llround((s->br->sigma[i] * v + 180.0 * s->br->a[i]) * scale) / scale;
            corr[t] = 0;
            if (!(fabs(written - s->orig[i]) <= ch->bound)) {
                corr[t] = llround((s->cont[i] - v) / ch->step);
                double r = s->w[t] + (double)corr[t] * ch->step;
                v = yc ? yc[t] + r : r;
                written = (double)llround((s->br->sigma[i] * v + 180.0 * s->br->a[i]) * scale) / scale;
                if (!(fabs(written - s->orig[i]) <= ch->bound)) return SISR_E_GENERIC;
                has = 1;
            }
            dec[i] = v;
            if (rot) sum += fabs(written - s->orig[i]);
        }
        nrot += rot ? n : 0;
        wb->has_corr[c] = (unsigned char)has;
        if (has) /* the decoder adds every correction, zeros too: v + 0.0 */
            for (size_t t = 0; t < n; t++) {
                size_t i = t * (size_t)C + (size_t)c;
                double r = s->w[t] + (double)corr[t] * ch->step;
                dec[i] = yc ? yc[t] + r : r;
            }
    }
    wb->mean_error = nrot ? sum / (double)nrot : 0;
    return SISR_OK;
}

int sisri_transform_quantise(const clip_desc *clip, const double *orig, const double *cont,
                             const block_branch *br, size_t n, const double *y, wl_block *wb,
                             double *dec)
{
    int C = clip->nchannels;
    wb->L = WL_LEVELS;
    wb->rho = WL_RHO;
    sisri_wl_layout(n, wb->L, &wb->lay);
    search s = {clip, orig, cont, NULL, y, br, n, malloc((n ? n : 1) * sizeof(double)),
                malloc((n ? n : 1) * sizeof(double))};
    double *W = malloc((n ? n : 1) * (size_t)(C ? C : 1) * sizeof *W);
    int rc = s.w && s.tmp && W ? SISR_OK : SISR_E_NOMEM;
    /* the coarsest step factor that keeps the codes within int64 (values below 1e9, a
     * coefficient at most 2^(J/2) times larger), and the rotation step the factor scales */
    double min_step = INFINITY, rot_step = 0;
    for (int c = 0; rc == SISR_OK && c < C; c++) {
        const clip_channel *ch = &clip->ch[c];
        if (ch->step < min_step) min_step = ch->step;
        if (BVH_IS_ROT(ch->kind) && rot_step == 0) rot_step = ch->step;
        double *Wc = W + (size_t)c * n;
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            if (!(fabs(orig[i]) < 1e9) || !(fabs(cont[i]) < 1e9)) { rc = SISR_E_LIMIT; break; }
            Wc[t] = y ? cont[i] - y[(size_t)c * n + t] : cont[i];
        }
        sisri_wl_forward(&wb->lay, Wc, s.tmp);
    }
    s.W = W;
    double gmin = C ? fmax(1e-6, 1e-8 / min_step) : 1, gmax = 4;
    double E = clip->mean_target;
    if (rc == SISR_OK && rot_step > 0 && E > 0) {
        /* bracket: lo keeps the mean at or below E, hi does not */
        double g = fmin(gmax, fmax(gmin, 8 * E / rot_step)), lo = 0, hi = 0;
        rc = trial(&s, g, wb, dec);
        if (rc == SISR_OK && wb->mean_error <= E) {
            lo = g;
            while (rc == SISR_OK && !hi && g < gmax) {
                g = fmin(gmax, 2 * g);
                rc = trial(&s, g, wb, dec);
                if (wb->mean_error <= E) lo = g; else hi = g;
            }
        } else if (rc == SISR_OK) {
            hi = g;
            while (rc == SISR_OK && !lo && g > gmin) {
                g = fmax(gmin, 0.5 * g);
                rc = trial(&s, g, wb, dec);
                if (wb->mean_error <= E) lo = g; else hi = g;
            }
            if (!lo) lo = gmin;
        }
        for (int k = 0; rc == SISR_OK && hi && k < WL_BISECTIONS; k++) {
            double mid = sqrt(lo * hi);
            rc = trial(&s, mid, wb, dec);
            if (wb->mean_error <= E) lo = mid; else hi = mid;
        }
        wb->g = lo;
    } else {
        /* no rotation channel (or no target): steps a tenth of the class steps */
        wb->g = 0.1;
    }
    if (rc == SISR_OK) rc = trial(&s, wb->g, wb, dec);
    free(s.w);
    free(s.tmp);
    free(W);
    return rc;
}

double sisri_block_mean_rot_error(const clip_desc *clip, const double *orig, const double *dec,
                                  const block_branch *br, size_t n)
{
    int C = clip->nchannels;
    double sum = 0;
    size_t nrot = 0;
    for (int c = 0; c < C; c++) {
        const clip_channel *ch = &clip->ch[c];
        if (!BVH_IS_ROT(ch->kind)) continue;
        double scale = pow(10.0, ch->out_dec);
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            double written = (double)llround((br->sigma[i] * dec[i] + 180.0 * br->a[i]) * scale) / scale;
            sum += fabs(written - orig[i]);
        }
        nrot += n;
    }
    return nrot ? sum / (double)nrot : 0;
}
