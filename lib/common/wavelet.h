/*
 * wavelet.h - the transform coding of a channel (flag TRANSFORM, SPEC.md 6.10): what the
 * decoder needs, shared with the encoder so both compute the very same values.
 *
 * A channel of n samples is a (4,4) interpolating lifting wavelet of J levels (whole-sample
 * symmetric extension, any length), coefficients in Mallat layout [a_J | d_J | ... | d_1].
 * Its integer codes become coefficients by the block's step and reconstruction offset
 * (sisri_wl_dequantise), then samples by the inverse transform (sisri_wl_inverse).  The
 * context of each detail code (sisri_wl_ctx) is the same function on both sides.
 */
#ifndef SISR_WAVELET_H
#define SISR_WAVELET_H

#include <stddef.h>
#include <stdint.h>

#define PRED_WAVELET 11      /* the channel mode of a transform channel (after predict.h's) */
#define WL_MAX_LEVELS 15     /* a block's L (u8) above this is corrupt */
#define WL_RHO_ONE 64        /* the reconstruction offset is rho / 64, rho < 64 */
#define WL_ZERO_CTX 24       /* zero-flag contexts: 4 level classes x 6 activity classes */
#define WL_MAG_CTX 6         /* magnitude models: bit length of the activity, 0..5 */

/* The band layout of n samples under at most L levels: J levels applied (a level needs a
 * signal of at least 2 samples), m[j] the length of the approximation after level j (m[0] =
 * n).  Detail band j (1..J) holds m[j-1] - m[j] codes at offset m[j]. */
typedef struct {
    int J;
    size_t m[WL_MAX_LEVELS + 1];
} wl_bands;

void sisri_wl_layout(size_t n, int L, wl_bands *lay);

/* Codes q[0..n) of one channel to coefficients w[0..n): approximation q step, detail
 * sign(q) (|q| + rho / 64) step (SPEC.md 6.10, binary64 in this order). */
void sisri_wl_dequantise(const wl_bands *lay, const int64_t *q, double step, int rho, double *w);

/* In place: coefficients w[0..n) to samples; tmp: n doubles. */
void sisri_wl_inverse(const wl_bands *lay, double *w, double *tmp);
/* One lifting step on the m samples y of parity par: y[i] += w1 (y[i-1] + y[i+1]) +
 * w3 (y[i-3] + y[i+3]), neighbours reflected (m >= 2).  The inverse passes -w1, -w3. */
void sisri_wl_lift(double *y, size_t m, int par, double w1, double w3);
/* The weights of the (4,4) wavelet's predict and update steps, and its band scales. */
#define WL_PREDICT_W1 (-0.5625)
#define WL_PREDICT_W3 0.0625
#define WL_UPDATE_W1 0.28125
#define WL_UPDATE_W3 (-0.03125)
#define WL_INV_SQRT2 0x1.6a09e667f3bcdp-1
#define WL_SQRT2 0x1.6a09e667f3bcdp+0

/* A joint's mixing (SPEC.md 6.11): the rotation of its three channels from an integer
 * quaternion q = (w, x, y, z), each |component| <= WL_QUAT_MAX, not all 0: every entry an
 * exact integer numerator divided once by w^2 + x^2 + y^2 + z^2.  R row-major: channel i of
 * the triple is sum_j R[3 i + j] z_j.  SISR_OK or SISR_E_CORRUPT. */
#define WL_QUAT_MAX (1 << 20)
int sisri_wl_quat_matrix(const int64_t q[4], double R[9]);
/* In place, t = 0..n-1: (a, b, c)[t] = R (a, b, c)[t], each row ((R0 a + R1 b) + R2 c). */
void sisri_wl_mix(const double R[9], double *a, double *b, double *c, size_t n);

/* Context of the detail code at index i of band j (codes q of this channel, xq the codes of
 * the last channel of the block that had details, or NULL): the activity of its neighbours,
 * the zero-flag context and the magnitude model (SPEC.md 6.10). */
static inline int wl_cap(int64_t v)
{
    uint64_t a = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    return a > 64 ? 64 : (int)a;
}

static inline void sisri_wl_ctx(const wl_bands *lay, const int64_t *q, const int64_t *xq, int j,
                                size_t i, int *zctx, int *mctx)
{
    size_t off = lay->m[j], len = lay->m[j - 1] - lay->m[j];
    int p1 = i >= 1 ? wl_cap(q[off + i - 1]) : 0;
    int p2 = i >= 2 ? wl_cap(q[off + i - 2]) : 0;
    int par = 0;
    if (j < lay->J) {
        size_t poff = lay->m[j + 1], plen = lay->m[j] - lay->m[j + 1];
        if (i / 2 < plen) par = wl_cap(q[poff + i / 2]);
    }
    int xc = xq ? wl_cap(xq[off + i]) : 0;
    (void)len;
    int act = 2 * p1 + p2 + par + xc;
    int ac = act == 0 ? 0 : act == 1 ? 1 : act <= 3 ? 2 : act <= 6 ? 3 : act <= 12 ? 4 : 5;
    int lc = j - 1 < 3 ? j - 1 : 3;
    *zctx = lc * 6 + ac;
    int b = 0;
    while (act && b < WL_MAG_CTX - 1) { act >>= 1; b++; }
    *mctx = b;
}

#endif
