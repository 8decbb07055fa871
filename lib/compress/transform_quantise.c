/* transform_quantise.c - quantisation and step search of a TRANSFORM block
 * (transform_quantise.h). */
#include "transform_quantise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rc_cost.h"
#include "sisr.h"
#include "wavelet_enc.h"

/* Encoder choices (a decoder reads L and rho from the block). */
#define WL_LEVELS 10          /* as many as the block allows, up to 10 (against 6: 0.2 to 24 %
                                 fewer bytes at the same mean, most at loose targets) */
#define WL_ROUND 0.5          /* a detail's magnitude a = floor(|c| / step + 1/2), or a - 1 where
                                 that costs less (WL_RDO_LAMBDA) */
#define WL_DEADZONE_ALONE 0.0 /* ... + 0 where its context is all zeros (measured: 0.2 to 5.6 %
                                 fewer bytes at the same mean error) */
#define WL_RDO_LAMBDA 0.08    /* a bit is worth this many squared steps: a detail takes a - 1
                                 when its squared error plus WL_RDO_LAMBDA times its bits in the
                                 coder's present state is smaller (greedy rate-distortion
                                 quantisation; against a fixed dead zone of 1/3 step: 0.2 to 0.8 %
                                 smaller files at the same mean, 0.2 to 0.6 % on other clips;
                                 0.16 was no better, 0.3 and an absolute-error cost worse) */
#define WL_RHO 10             /* details decode at (|q| + 10/64) step: below the bin's middle, the
                                 coefficients being Laplacian (16/64: 1 to 2.4 % more bytes) */
#define WL_MIX_MIN_FRAMES 32  /* shorter blocks never mix their joints */
#define WL_MIX_FLOOR 2.0      /* variances below (2 E)^2 do not count towards the gain */
#define WL_MIX_GAIN 1.2       /* a joint is mixed when its axes' coding gain exceeds this */
#define WL_QUAT_SCALE 64.0    /* the quaternion's largest component: axes to about 1 degree */
#define WL_COEF_GAIN 300.0    /* a coefficient over the largest value: at most 268 measured
                                 (15 levels, 65536 frames; 52.5 at 10 levels) */
#define WL_BISECTIONS 12      /* of the step factor, after bracketing: g known to 2^(1/4096) */

int sisri_wl_block_alloc(wl_block *b, size_t n, int C)
{
    size_t N = (n ? n : 1) * (size_t)(C ? C : 1);
    memset(b, 0, sizeof *b);
    b->q = malloc(N * sizeof *b->q);
    b->corr = malloc(N * sizeof *b->corr);
    b->has_corr = malloc((size_t)(C ? C : 1));
    size_t U = (size_t)(C ? C : 1);
    b->unit_ch = malloc(3 * U * sizeof *b->unit_ch);
    b->unit_size = malloc(U * sizeof *b->unit_size);
    b->mixed = calloc(U, 1);
    b->quat = malloc(4 * U * sizeof *b->quat);
    b->R = malloc(9 * U * sizeof *b->R);
    return b->q && b->corr && b->has_corr && b->unit_ch && b->unit_size && b->mixed && b->quat && b->R
               ? SISR_OK : SISR_E_NOMEM;
}

void sisri_wl_block_free(wl_block *b)
{
    free(b->q);
    free(b->corr);
    free(b->has_corr);
    free(b->unit_ch);
    free(b->unit_size);
    free(b->mixed);
    free(b->quat);
    free(b->R);
    memset(b, 0, sizeof *b);
}

typedef struct {
    const clip_desc *clip;
    const double *orig, *cont, *W; /* W: the forward transform of every channel, channel-major */
    const double *y;               /* the sparse model's values, channel-major, or NULL */
    const block_branch *br;
    size_t n;
    double *rec, *tmp;             /* rec: every channel's reconstruction, channel-major */
    rc_cost cost;                  /* the rate estimate of a code */
} search;

/* The rate-distortion cost of coding a detail u steps large (|c| / step) as magnitude k with
 * sign sg: its squared error in steps, plus WL_RDO_LAMBDA times its bits in the models now. */
static double rd_cost(const search *s, rc_prob *zero, ic_model *mag, double u, double k, int64_t sg,
                      double off_r)
{
    double r = k > 0 ? k + off_r : 0;
    return (u - r) * (u - r) + WL_RDO_LAMBDA * ic_cost2(&s->cost, zero, mag, sg * (int64_t)k);
}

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
    /* the detail models as the coder will have them, for the rate of each choice */
    rc_prob zero[WL_ZERO_CTX];
    ic_model mag[WL_MAG_CTX];
    rc_probs_init(zero, WL_ZERO_CTX);
    sisri_ic_model_init(mag, WL_MAG_CTX);
    double off_r = wb->rho / (double)WL_RHO_ONE; /* a detail's reconstruction above |q| */
    /* 1. every channel's codes and its inverse transform, into rec */
    for (int c = 0; c < C; c++) {
        const clip_channel *ch = &clip->ch[c];
        double step = g * ch->step;
        const double *Wc = s->W + (size_t)c * n;
        int64_t *q = wb->q + (size_t)c * n;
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
                double u = fabs(Wc[off + i]) / step;
                double a = floor(u + (z % 6 == 0 ? WL_DEADZONE_ALONE : WL_ROUND));
                int64_t sg = Wc[off + i] < 0 ? -1 : 1;
                if (a >= 1 && rd_cost(s, &zero[z], &mag[mc], u, a - 1, sg, off_r) <
                                  rd_cost(s, &zero[z], &mag[mc], u, a, sg, off_r))
                    a -= 1;
                q[off + i] = sg * (int64_t)a;
                /* the models move as the coder's will (also in a channel whose details all end
                 * up zero, which the coder skips: keeping the models then changed nothing but
                 * noise, -0.7 to +0.6 %) */
                ic_update2(&zero[z], &mag[mc], q[off + i]);
            }
        }
        if (sisri_wl_has_details(&wb->lay, q)) xq = q;
        double *rc_ = s->rec + (size_t)c * n;
        sisri_wl_dequantise(&wb->lay, q, step, wb->rho, rc_);
        sisri_wl_inverse(&wb->lay, rc_, s->tmp);
    }
    /* 2. the mixed joints back to their channels (SPEC.md 6.11) */
    for (int u = 0; u < wb->nunits; u++) {
        if (!wb->mixed[u]) continue;
        const int *uc = wb->unit_ch + 3 * u;
        sisri_wl_mix(wb->R + 9 * (size_t)u, s->rec + (size_t)uc[0] * n, s->rec + (size_t)uc[1] * n,
                     s->rec + (size_t)uc[2] * n, n);
    }
    /* 3. corrections where the text would leave the bound, and the error */
    for (int c = 0; c < C; c++) {
        const clip_channel *ch = &clip->ch[c];
        const double *w = s->rec + (size_t)c * n;
        int64_t *corr = wb->corr + (size_t)c * n;
        double scale = pow(10.0, ch->out_dec);
        int rot = BVH_IS_ROT(ch->kind), has = 0;
        const double *yc = s->y ? s->y + (size_t)c * n : NULL;
        for (size_t t = 0; t < n; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            /* the decoder's order: the transform, its correction, then the model (6.8) */
            double v = yc ? yc[t] + w[t] : w[t];
            double written = sisri_written_value(s->br->sigma[i], s->br->a[i], v, scale);
            corr[t] = 0;
            if (!(fabs(written - s->orig[i]) <= ch->bound)) {
                corr[t] = llround((s->cont[i] - v) / ch->step);
                double r = w[t] + (double)corr[t] * ch->step;
                v = yc ? yc[t] + r : r;
                written = sisri_written_value(s->br->sigma[i], s->br->a[i], v, scale);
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
                double r = w[t] + (double)corr[t] * ch->step;
                dec[i] = yc ? yc[t] + r : r;
            }
    }
    wb->mean_error = nrot ? sum / (double)nrot : 0;
    return SISR_OK;
}

/* The eigenvectors of a symmetric 3x3 matrix A (destroyed) by Jacobi rotations: V's columns,
 * eigenvalues on A's diagonal. */
static void jacobi3(double A[9], double V[9])
{
    for (int i = 0; i < 9; i++) V[i] = i % 4 == 0;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
        if (off <= 1e-30 * (A[0] * A[0] + A[4] * A[4] + A[8] * A[8]) || off == 0) return;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                double apq = A[3 * p + q];
                if (apq == 0) continue;
                double th = (A[3 * q + q] - A[3 * p + p]) / (2 * apq);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), sn = t * c;
                for (int k = 0; k < 3; k++) {
                    double akp = A[3 * k + p], akq = A[3 * k + q];
                    A[3 * k + p] = c * akp - sn * akq;
                    A[3 * k + q] = sn * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = A[3 * p + k], aqk = A[3 * q + k];
                    A[3 * p + k] = c * apk - sn * aqk;
                    A[3 * q + k] = sn * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = V[3 * k + p], vkq = V[3 * k + q];
                    V[3 * k + p] = c * vkp - sn * vkq;
                    V[3 * k + q] = sn * vkp + c * vkq;
                }
            }
    }
}

/* A proper rotation M (row-major) as an integer quaternion, its largest component
 * +-WL_QUAT_SCALE. */
static void rotation_quat(const double M[9], int64_t q[4])
{
    double w, x, y, z, tr = M[0] + M[4] + M[8];
    if (tr > 0) {
        double S = sqrt(tr + 1) * 2;
        w = 0.25 * S; x = (M[7] - M[5]) / S; y = (M[2] - M[6]) / S; z = (M[3] - M[1]) / S;
    } else if (M[0] > M[4] && M[0] > M[8]) {
        double S = sqrt(1 + M[0] - M[4] - M[8]) * 2;
        w = (M[7] - M[5]) / S; x = 0.25 * S; y = (M[1] + M[3]) / S; z = (M[2] + M[6]) / S;
    } else if (M[4] > M[8]) {
        double S = sqrt(1 + M[4] - M[0] - M[8]) * 2;
        w = (M[2] - M[6]) / S; x = (M[1] + M[3]) / S; y = 0.25 * S; z = (M[5] + M[7]) / S;
    } else {
        double S = sqrt(1 + M[8] - M[0] - M[4]) * 2;
        w = (M[3] - M[1]) / S; x = (M[2] + M[6]) / S; y = (M[5] + M[7]) / S; z = 0.25 * S;
    }
    double m = fmax(fmax(fabs(w), fabs(x)), fmax(fabs(y), fabs(z)));
    double f = WL_QUAT_SCALE / m;
    q[0] = llround(w * f); q[1] = llround(x * f); q[2] = llround(y * f); q[3] = llround(z * f);
}

/* Per triple unit: the principal axes of its three channels' motion in this block (centred
 * covariance); the joint is mixed (its channels coded as components along those axes,
 * SPEC.md 6.11) when that packs the energy enough to pay for the quaternion.  The signals of
 * mixed joints in W are replaced by their components z = R^T x, R the decoder's matrix. */
static void choose_mixing(const clip_desc *clip, double *W, size_t n, wl_block *wb)
{
    wb->nunits = sisri_branch_units(clip, wb->unit_ch, wb->unit_size);
    for (int u = 0; u < wb->nunits; u++) {
        wb->mixed[u] = 0;
        if (wb->unit_size[u] != 3 || n < WL_MIX_MIN_FRAMES) continue;
        const int *uc = wb->unit_ch + 3 * u;
        double *x[3] = {W + (size_t)uc[0] * n, W + (size_t)uc[1] * n, W + (size_t)uc[2] * n};
        double mu[3] = {0, 0, 0}, A[9] = {0}, V[9];
        for (int i = 0; i < 3; i++) {
            for (size_t t = 0; t < n; t++) mu[i] += x[i][t];
            mu[i] /= (double)n;
        }
        for (int i = 0; i < 3; i++)
            for (int j = i; j < 3; j++) {
                double acc = 0;
                for (size_t t = 0; t < n; t++) acc += (x[i][t] - mu[i]) * (x[j][t] - mu[j]);
                A[3 * i + j] = A[3 * j + i] = acc / (double)n;
            }
        /* variances below theta, what the target lets go, do not count: mixing a still
         * channel with a moving one only makes it move */
        double th = clip->mean_target * WL_MIX_FLOOR, th2 = th * th;
        double var = fmax(A[0], th2) * fmax(A[4], th2) * fmax(A[8], th2);
        jacobi3(A, V);
        double lam = fmax(A[0], th2) * fmax(A[4], th2) * fmax(A[8], th2);
        /* the coding gain of the axes (geometric mean of the variances over that of the
         * eigenvalues); also nothing to gain when a channel is still */
        if (!(var > 0) || !(lam > 0) || var < WL_MIX_GAIN * WL_MIX_GAIN * WL_MIX_GAIN * lam) continue;
        double det = V[0] * (V[4] * V[8] - V[5] * V[7]) - V[1] * (V[3] * V[8] - V[5] * V[6]) +
                     V[2] * (V[3] * V[7] - V[4] * V[6]);
        if (det < 0)
            for (int i = 0; i < 3; i++) V[3 * i + 2] = -V[3 * i + 2];
        int64_t *q = wb->quat + 4 * (size_t)u;
        rotation_quat(V, q);
        double *R = wb->R + 9 * (size_t)u;
        if (sisri_wl_quat_matrix(q, R) != SISR_OK) continue;
        for (size_t t = 0; t < n; t++) { /* z = R^T x */
            double a = x[0][t], b = x[1][t], c = x[2][t];
            x[0][t] = R[0] * a + R[3] * b + R[6] * c;
            x[1][t] = R[1] * a + R[4] * b + R[7] * c;
            x[2][t] = R[2] * a + R[5] * b + R[8] * c;
        }
        wb->mixed[u] = 1;
    }
}

int sisri_transform_quantise(const clip_desc *clip, const double *orig, const double *cont,
                             const block_branch *br, size_t n, const double *y, wl_block *wb,
                             double *dec)
{
    int C = clip->nchannels;
    wb->L = WL_LEVELS;
    wb->rho = WL_RHO;
    sisri_wl_layout(n, wb->L, &wb->lay);
    search s = {clip, orig, cont, NULL, y, br, n,
                malloc((n ? n : 1) * (size_t)(C ? C : 1) * sizeof(double)), malloc((n ? n : 1) * sizeof(double)), {{0}}};
    double *W = malloc((n ? n : 1) * (size_t)(C ? C : 1) * sizeof *W);
    int rc = s.rec && s.tmp && W ? SISR_OK : SISR_E_NOMEM;
    rc_cost_init(&s.cost);
    /* the finest step factor that keeps the codes below 2^61, so that the coder's differences
     * of approximation codes stay within int64 (values below 1e9; a coefficient at most
     * WL_COEF_GAIN times larger), and the rotation step the factor scales */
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
    }
    if (rc == SISR_OK) choose_mixing(clip, W, n, wb);
    for (int c = 0; rc == SISR_OK && c < C; c++) sisri_wl_forward(&wb->lay, W + (size_t)c * n, s.tmp);
    s.W = W;
    double gmin = C ? fmax(1e-6, 1e9 * WL_COEF_GAIN / 0x1p61 / min_step) : 1, gmax = 4;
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
    free(s.rec);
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
            sum += fabs(sisri_written_value(br->sigma[i], br->a[i], dec[i], scale) - orig[i]);
        }
        nrot += n;
    }
    return nrot ? sum / (double)nrot : 0;
}
