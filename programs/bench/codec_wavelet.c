/*
 * codec_wavelet.c - the wavelet baseline (Beaudoin, Poulin and van de Panne 2007 style):
 * per channel, along time, Euler unwrapping, a lifting wavelet transform, uniform dead-zone
 * quantisation with one step per channel kind, and context-modelled adaptive binary range
 * coding of the codes (the project's rc.h / intcode.h).
 *
 * Transform.  Three lifting wavelets, all with whole-sample symmetric extension at both ends
 * (x[-k] = x[k], x[m-1+k] = x[m-1-k]) and any length: a level splits a signal of length m
 * into ceil(m/2) approximation and floor(m/2) detail coefficients (Mallat layout
 * [a_L | d_L | ... | d_1], coarsest first); the next level works on the approximation while
 * it has at least 2 samples.
 *   WL_I44    (default) the (4,4) interpolating biorthogonal wavelet, the cubic one of the
 *             paper: predict with the cubic (-1, 9, 9, -1)/16, update with (-1, 9, 9, -1)/32
 *   WL_I42    the (4,2) one: the same predict, update (1, 1)/4
 *   WL_CDF97  CDF 9/7 (the four lifting steps of Daubechies and Sweldens)
 * Approximations are scaled by zeta and details by 1/zeta (sqrt(2) for the interpolating
 * ones, 1.1496 for 9/7), which makes each transform close to orthonormal.
 *
 * Quantisation.  Detail coefficients: q = sign(c) floor(|c| / step + r), r = 1/3 (a dead zone
 * of width 4/3 step), reconstructed at sign(q) (|q| + rho) step with rho = 10/64 (a little
 * below the middle of the bin: the coefficients are Laplacian); approximation coefficients
 * are rounded (r = 1/2, rho = 0).  The rotation step is the setting's param (degrees); the
 * position step is param * S * 0.1 * pi / 180, S the rest pose's bounding-box diagonal: the
 * displacement that a rotation error of param causes at a bone a tenth of the figure long,
 * the rule sisr's encoder uses for its position bound (SPEC.md 10), so it does not depend on
 * the file's length unit.  Per-level step scaling is supported (band at level j, 1 = finest,
 * the approximation counting as level L: step * 2^(beta (j - 1) / 2), beta stored) and off by
 * default (beta = 0: one step for every band of the near-orthonormal transform, which
 * equalises each coefficient's contribution to the squared error; beta = 1 would equalise
 * the peak error instead).
 *
 * Guarantee.  The error of every coefficient is at most (1 - r) step (details) or step / 2
 * (approximation), so the error of a decoded sample t is at most
 * (1 - r) step max_t sum_k |phi_k(t)|, phi_k the synthesis functions: a constant times the
 * step for a given length and wavelet (tests/programs/bench/test_bench_wavelet.c computes and checks it:
 * 3.09 step for the default at 480 frames, 2.66 for CDF 9/7).  In practice the max error is
 * about 1.1 to 1.4 step and the mean error about 0.05 step on 120 fps clips (0.17 at 30 fps).
 *
 * Entropy coding.  One range coder for the clip, models adapting over all its channels.  Per
 * channel: a flag "every detail code is zero" (context: the previous channel's flag), the
 * approximation codes as differences of consecutive codes (the first one alone), then the
 * detail bands from coarse to fine.  A detail code goes through sisr_x_enc_int2 with its zero flag
 * chosen by (level, the two previous codes of its band, its parent in the next coarser band,
 * the codes at the same place in the last channel that had any nonzero detail) and its
 * magnitude model by the bit length of an activity sum of the same neighbours, shared by all
 * levels (per-level magnitude models learn too slowly on clips of a few hundred frames).
 *
 * Bytes: version, wavelet kind | levels << 4, beta (eighths), rho (64ths), n and C as
 * varints, the two steps as float32 (the encoder quantises with exactly these), then the range
 * coder's output.  The channel kinds come from the clip's header (the skeleton).
 *
 * Choices, measured on the 16 CMU clips of ../shared/corpus (120 fps), ratios interpolated
 * at matched mean rotation error 0.045 deg unless said: range coding 11 % smaller than zstd
 * -19 of zigzag varints of the same codes; these contexts 2.5 % smaller than one model per
 * level (more or finer contexts, or sign contexts, were worse: they learn too slowly);
 * 6 levels 2 % smaller than 5 and 5 % smaller than 4 (7 and 8 gain another 1 to 2 %); the
 * dead zone 2 to 4 % smaller than plain rounding (1.5 % larger at matched max error); beta =
 * 0.25 / 0.5 cost 3 / 5 % at matched mean error and gain 2 / 5 % at matched max error 1 deg;
 * (4,4) 1.4 % smaller than CDF 9/7 at matched mean and RMS error (1 to 2 % on the 30 fps
 * Bandai-Namco clips), 3 to 8 % at matched max FK error, 1 to 5 % larger at matched max
 * rotation error; (4,2) no better than either.  The position step rule: twice the step would
 * gain 2 %, kept at sisr's rule for comparability.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "wavelet_baseline.h"
#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"

#define WL_VERSION 1

static size_t wl_put_varint(unsigned char *p, uint64_t v)
{
    size_t k = 0;
    while (v >= 0x80) {
        p[k++] = (unsigned char)(v | 0x80);
        v >>= 7;
    }
    p[k++] = (unsigned char)v;
    return k;
}

static int wl_get_varint(const unsigned char **p, const unsigned char *end, uint64_t *v)
{
    uint64_t r = 0;
    for (int s = 0; s < 64; s += 7) {
        if (*p >= end) return SISR_E_TRUNCATED;
        unsigned b = *(*p)++;
        r |= (uint64_t)(b & 0x7F) << s;
        if (!(b & 0x80)) {
            *v = r;
            return SISR_OK;
        }
    }
    return SISR_E_CORRUPT;
}

static void wl_put_f32(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    for (int k = 0; k < 4; k++) p[k] = (unsigned char)(u >> (8 * k));
}

static float wl_get_f32(const unsigned char *p)
{
    uint32_t u = 0;
    for (int k = 0; k < 4; k++) u |= (uint32_t)p[k] << (8 * k);
    float f;
    memcpy(&f, &u, 4);
    return f;
}

/* ------------------------------------------------------------------ context model */

#define WL_NB 4 /* classes of the two previous codes of the band */
#define WL_PB 3 /* classes of the parent */
#define WL_XB 3 /* classes of the previous channel's codes */
#define WL_MB 8 /* magnitude models */

typedef struct {
    sisr_x_prob allzero[2];
    sisr_x_intmodel first, approx;
    sisr_x_prob zero[WL_MAX_LEVELS + 1][WL_NB][WL_PB][WL_XB];
    sisr_x_intmodel mag[WL_MB];
} wl_model;

static void wl_model_init(wl_model *m)
{
    sisr_x_probs_init(m->allzero, 2);
    sisr_x_intmodels_init(&m->first, 1);
    sisr_x_intmodels_init(&m->approx, 1);
    sisr_x_probs_init(&m->zero[0][0][0][0], sizeof m->zero / sizeof(sisr_x_prob));
    sisr_x_intmodels_init(m->mag, WL_MB);
}

static inline uint64_t wl_abs(int64_t v)
{
    return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/* Models of detail code i of band b >= 1: q holds this channel's codes so far (Mallat
 * layout), qp the last channel with nonzero details (NULL if none yet). */
static void wl_contexts(wl_model *m, const int64_t *q, const int64_t *qp, const wl_layout *ly,
                        int b, size_t i, sisr_x_prob **zero, sisr_x_intmodel **mag)
{
    size_t off = ly->off[b], len = ly->len[b];
    uint64_t a1 = i >= 1 ? wl_abs(q[off + i - 1]) : 0;
    uint64_t a2 = i >= 2 ? wl_abs(q[off + i - 2]) : 0;
    int nb = a1 >= 2 ? 3 : a1 == 1 ? 2 : a2 ? 1 : 0;
    uint64_t pa = 0;
    if (b >= 2) {
        size_t plen = ly->len[b - 1], pi = i / 2 < plen ? i / 2 : plen - 1;
        pa = wl_abs(q[ly->off[b - 1] + pi]);
    }
    int pb = pa >= 2 ? 2 : (int)pa;
    uint64_t xa = 0;
    if (qp) {
        xa = wl_abs(qp[off + i]);
        if (i + 1 < len) xa += wl_abs(qp[off + i + 1]);
    }
    int xb = xa >= 2 ? 2 : (int)xa;
    *zero = &m->zero[b][nb][pb][xb];
    int k = sisr_x_bitlen(2 * a1 + a2 + pa + xa);
    *mag = &m->mag[k < WL_MB ? k : WL_MB - 1];
}

/* ------------------------------------------------------------------ codec */

/* `points` steps from 0.01 to 8 deg, geometric, then 16, 32, ..., 256 deg: on the 120 fps CMU
 * clips 8 deg gives only 0.27 deg mean error, and the extra points let the wavelet be compared
 * at mean errors of 1 to 2.4 deg (steps of about 50 to 150 deg there). */
static int wl_settings(int points, bench_setting *out, int max)
{
    const double lo = 0.01, hi = 8.0;
    int k = points < 1 ? 1 : points;
    if (k > max) k = max;
    for (int i = 0; i < k; i++) {
        double s = k == 1 ? 1.0 : lo * pow(hi / lo, (double)i / (k - 1));
        char buf[32];
        snprintf(buf, sizeof buf, "%.3g", s); /* the label shows the step used */
        snprintf(out[i].label, sizeof out[i].label, "step %s", buf);
        out[i].param = strtod(buf, NULL);
    }
    for (double s = 16; s <= 256 && k < max; s *= 2) {
        if (s <= out[k - 1].param) continue;
        snprintf(out[k].label, sizeof out[k].label, "step %g", s);
        out[k++].param = s;
    }
    return k;
}

#define WL_HEADER_MAX 32
#define WL_CODE_MAX INT64_C(1000000000000000000) /* |code| limit: differences < 2^63 */

static int wl_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                     size_t *out_len)
{
    (void)ctx;
    const wl_config cfg = wl_cfg;
    size_t n = c->n;
    int C = c->C;
    if (!(s->param > 0) || !isfinite(s->param) || C < 0 || cfg.kind < 0 || cfg.kind >= WL_KINDS ||
        cfg.levels < 0 || cfg.levels > WL_MAX_LEVELS || cfg.beta8 < -128 || cfg.beta8 > 127 ||
        cfg.rho64 < 0 || cfg.rho64 > 32)
        return SISR_E_PARAM;
    double S = bench_skeleton_size(&c->h);
    float rstep = (float)s->param;
    float pstep = (float)(cfg.pos_scale * s->param * (S > 0 ? S : 1.0) * 0.1 *
                          (3.14159265358979323846 / 180.0));
    if (!(rstep > 0) || !(pstep > 0) || !isfinite(rstep) || !isfinite(pstep)) return SISR_E_PARAM;

    unsigned char hdr[WL_HEADER_MAX];
    size_t hl = 0;
    hdr[hl++] = WL_VERSION;
    hdr[hl++] = (unsigned char)(cfg.kind | (cfg.levels << 4));
    hdr[hl++] = (unsigned char)(int8_t)cfg.beta8;
    hdr[hl++] = (unsigned char)cfg.rho64;
    hl += wl_put_varint(hdr + hl, n);
    hl += wl_put_varint(hdr + hl, (uint64_t)C);
    wl_put_f32(hdr + hl, rstep);
    wl_put_f32(hdr + hl + 4, pstep);
    hl += 8;

    wl_layout ly;
    wl_layout_init(&ly, n, cfg.levels);
    int rc = SISR_OK;
    size_t nn = n ? n : 1;
    unsigned char *isrot = wl_channel_is_rot(&c->h, C);
    double *x = malloc(nn * sizeof *x), *tmp = malloc(nn * sizeof *tmp);
    int64_t *q = malloc(nn * sizeof *q), *qp = malloc(nn * sizeof *qp);
    wl_model *m = malloc(sizeof *m);
    sisr_x_enc e;
    sisr_x_enc_init(&e);
    if (!isrot || !x || !tmp || !q || !qp || !m) rc = SISR_E_NOMEM;
    else wl_model_init(m);
    int prev_allzero = 0, have_prev = 0;
    for (int ch = 0; ch < C && !rc && n > 0; ch++) {
        for (size_t t = 0; t < n; t++) x[t] = c->v[t * (size_t)C + (size_t)ch];
        if (isrot[ch]) /* unwrap: no step of more than 180 degrees */
            for (size_t t = 1; t < n; t++) x[t] -= 360.0 * nearbyint((x[t] - x[t - 1]) / 360.0);
        wl_forward(x, n, ly.L, cfg.kind, tmp);
        double bs[WL_MAX_LEVELS + 1];
        wl_band_steps(isrot[ch] ? rstep : pstep, &ly, cfg.beta8, bs);
        int allzero = 1;
        for (int b = 0; b <= ly.L && !rc; b++) {
            double r = b == 0 ? 0.5 : cfg.round;
            for (size_t i = ly.off[b]; i < ly.off[b] + ly.len[b]; i++) {
                double a = floor(fabs(x[i]) / bs[b] + r);
                if (!(a < (double)WL_CODE_MAX)) { rc = SISR_E_PARAM; break; } /* step too small */
                q[i] = x[i] < 0 ? -(int64_t)a : (int64_t)a;
                if (b > 0 && q[i]) allzero = 0;
            }
        }
        if (rc) break;
        sisr_x_enc_bit(&e, &m->allzero[prev_allzero], (unsigned)allzero);
        sisr_x_enc_int(&e, &m->first, q[0]);
        for (size_t i = 1; i < ly.len[0]; i++) sisr_x_enc_int(&e, &m->approx, q[i] - q[i - 1]);
        if (!allzero) {
            for (int b = 1; b <= ly.L; b++)
                for (size_t i = 0; i < ly.len[b]; i++) {
                    sisr_x_prob *z;
                    sisr_x_intmodel *mm;
                    wl_contexts(m, q, have_prev ? qp : NULL, &ly, b, i, &z, &mm);
                    sisr_x_enc_int2(&e, z, mm, q[ly.off[b] + i]);
                }
            int64_t *sw = q;
            q = qp;
            qp = sw;
            have_prev = 1;
        }
        prev_allzero = allzero;
    }
    if (!rc) {
        sisr_x_enc_finish(&e);
        if (e.oom) rc = SISR_E_NOMEM;
    }
    if (!rc) {
        unsigned char *o = malloc(hl + e.len);
        if (!o) rc = SISR_E_NOMEM;
        else {
            memcpy(o, hdr, hl);
            if (e.len) memcpy(o + hl, e.buf, e.len);
            *out = o;
            *out_len = hl + e.len;
        }
    }
    sisr_x_enc_free(&e);
    free(isrot);
    free(x);
    free(tmp);
    free(q);
    free(qp);
    free(m);
    return rc;
}

static int wl_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                     const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    const unsigned char *p = in, *end = in + len;
    if (len < 4) return SISR_E_TRUNCATED;
    if (p[0] != WL_VERSION) return SISR_E_UNSUPPORTED;
    int kind = p[1] & 15, levels = p[1] >> 4, beta8 = (int8_t)p[2], rho64 = p[3];
    p += 4;
    if (kind >= WL_KINDS) return SISR_E_UNSUPPORTED;
    uint64_t n64, C64;
    int rc = wl_get_varint(&p, end, &n64);
    if (!rc) rc = wl_get_varint(&p, end, &C64);
    if (rc) return rc;
    if (n64 != c->n || C64 != (uint64_t)c->C) return SISR_E_CORRUPT;
    if (end - p < 8) return SISR_E_TRUNCATED;
    double rstep = wl_get_f32(p), pstep = wl_get_f32(p + 4);
    p += 8;
    if (!(rstep > 0) || !(pstep > 0) || !isfinite(rstep) || !isfinite(pstep))
        return SISR_E_CORRUPT;
    size_t n = c->n;
    int C = c->C;
    if (n == 0 || C <= 0) return SISR_OK;
    wl_layout ly;
    wl_layout_init(&ly, n, levels);
    double rho = rho64 / 64.0;

    unsigned char *isrot = wl_channel_is_rot(&c->h, C);
    double *x = malloc(n * sizeof *x), *tmp = malloc(n * sizeof *tmp);
    int64_t *q = malloc(n * sizeof *q), *qp = malloc(n * sizeof *qp);
    wl_model *m = malloc(sizeof *m);
    if (!isrot || !x || !tmp || !q || !qp || !m) rc = SISR_E_NOMEM;
    else wl_model_init(m);
    sisr_x_dec d;
    sisr_x_dec_init(&d, p, (size_t)(end - p));
    int prev_allzero = 0, have_prev = 0;
    for (int ch = 0; ch < C && !rc; ch++) {
        int allzero = (int)sisr_x_dec_bit(&d, &m->allzero[prev_allzero]);
        q[0] = sisr_x_dec_int(&d, &m->first);
        for (size_t i = 1; i < ly.len[0]; i++) {
            int64_t r = sisr_x_dec_int(&d, &m->approx);
            if (wl_abs(r) > 2 * (uint64_t)WL_CODE_MAX || wl_abs(q[i - 1]) > (uint64_t)WL_CODE_MAX) {
                d.over = 1;
                break;
            }
            q[i] = q[i - 1] + r;
        }
        for (size_t i = ly.len[0]; i < n; i++) q[i] = 0;
        if (!allzero && !d.over)
            for (int b = 1; b <= ly.L; b++)
                for (size_t i = 0; i < ly.len[b]; i++) {
                    sisr_x_prob *z;
                    sisr_x_intmodel *mm;
                    wl_contexts(m, q, have_prev ? qp : NULL, &ly, b, i, &z, &mm);
                    q[ly.off[b] + i] = sisr_x_dec_int2(&d, z, mm);
                }
        if (d.over) { rc = SISR_E_CORRUPT; break; }
        double bs[WL_MAX_LEVELS + 1];
        wl_band_steps(isrot[ch] ? rstep : pstep, &ly, beta8, bs);
        for (int b = 0; b <= ly.L; b++) {
            double r = b == 0 ? 0 : rho;
            for (size_t i = ly.off[b]; i < ly.off[b] + ly.len[b]; i++)
                x[i] = q[i] == 0 ? 0
                       : q[i] > 0 ? ((double)q[i] + r) * bs[b]
                                  : ((double)q[i] - r) * bs[b];
        }
        wl_inverse(x, n, ly.L, kind, tmp);
        for (size_t t = 0; t < n; t++) v[t * (size_t)C + (size_t)ch] = x[t];
        if (!allzero) {
            int64_t *sw = q;
            q = qp;
            qp = sw;
            have_prev = 1;
        }
        prev_allzero = allzero;
    }
    free(isrot);
    free(x);
    free(tmp);
    free(q);
    free(qp);
    free(m);
    return rc;
}

const bench_codec bench_codec_wavelet = {
    .name = "wavelet",
    .about = "Beaudoin et al. 2007 style: per channel, Euler unwrapping, (4,4) cubic "
             "interpolating lifting wavelet (symmetric ends), 6 levels, dead-zone quantiser "
             "(rotation step = param deg, position step = param * S * 0.1 * pi/180), "
             "context-modelled range coding",
    .lossless = 0,
    .settings = wl_settings,
    .prepare = NULL,
    .free_shared = NULL,
    .encode = wl_encode,
    .decode = wl_decode,
};
