/* wavelet_baseline.c - the lifting wavelet transforms of the wavelet baseline (wavelet_baseline.h). */
#include "wavelet_baseline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

wl_config wl_cfg = {WL_I44, 6, 0, 10, 1.0 / 3, 1.0};

/* ------------------------------------------------------------------ transform */

/* Index i reflected into [0, n) by whole-sample symmetry (n >= 2). */
static size_t wl_reflect(long i, long n)
{
    long p = 2 * (n - 1);
    i %= p;
    if (i < 0) i += p;
    if (i >= n) i = p - i;
    return (size_t)i;
}

/* x[m] += w1 (x[m-1] + x[m+1]) + w3 (x[m-3] + x[m+3]) for every m of parity `par` (n >= 2);
 * the neighbours have the other parity, which reflection keeps, so each step is undone
 * exactly by the same step with the weights negated. */
static void wl_step(double *x, size_t n, int par, double w1, double w3)
{
    long N = (long)n;
    for (long m = par; m < N; m += 2) {
        double a;
        if (m >= 3 && m + 3 < N) {
            a = w1 * (x[m - 1] + x[m + 1]);
            if (w3 != 0) a += w3 * (x[m - 3] + x[m + 3]);
        } else {
            a = w1 * (x[wl_reflect(m - 1, N)] + x[wl_reflect(m + 1, N)]);
            if (w3 != 0) a += w3 * (x[wl_reflect(m - 3, N)] + x[wl_reflect(m + 3, N)]);
        }
        x[m] += a;
    }
}

static void wl_scale(double *x, size_t n, double even, double odd)
{
    for (size_t m = 0; m < n; m++) x[m] *= (m & 1) ? odd : even;
}

#define WL_SQRT2 1.41421356237309504880
#define WL_A97 (-1.586134342059924)
#define WL_B97 (-0.052980118572961)
#define WL_C97 0.882911075530934
#define WL_D97 0.443506852043971
#define WL_Z97 1.149604398860241

/* One level in place on interleaved samples (n >= 2): the evens become the approximation,
 * the odds the details. */
static void wl_lift_fwd(double *x, size_t n, int kind)
{
    if (kind == WL_CDF97) {
        wl_step(x, n, 1, WL_A97, 0);
        wl_step(x, n, 0, WL_B97, 0);
        wl_step(x, n, 1, WL_C97, 0);
        wl_step(x, n, 0, WL_D97, 0);
        wl_scale(x, n, WL_Z97, 1 / WL_Z97);
    } else {
        wl_step(x, n, 1, -9.0 / 16, 1.0 / 16);
        if (kind == WL_I42) wl_step(x, n, 0, 1.0 / 4, 0);
        else wl_step(x, n, 0, 9.0 / 32, -1.0 / 32);
        wl_scale(x, n, WL_SQRT2, 1 / WL_SQRT2);
    }
}

static void wl_lift_inv(double *x, size_t n, int kind)
{
    if (kind == WL_CDF97) {
        wl_scale(x, n, 1 / WL_Z97, WL_Z97);
        wl_step(x, n, 0, -WL_D97, 0);
        wl_step(x, n, 1, -WL_C97, 0);
        wl_step(x, n, 0, -WL_B97, 0);
        wl_step(x, n, 1, -WL_A97, 0);
    } else {
        wl_scale(x, n, 1 / WL_SQRT2, WL_SQRT2);
        if (kind == WL_I42) wl_step(x, n, 0, -1.0 / 4, 0);
        else wl_step(x, n, 0, -9.0 / 32, 1.0 / 32);
        wl_step(x, n, 1, 9.0 / 16, -1.0 / 16);
    }
}

/* Levels actually applied to n samples when `levels` are asked for. */
int wl_levels(size_t n, int levels)
{
    int l = 0;
    while (l < levels && n >= 2) {
        n = (n + 1) / 2;
        l++;
    }
    return l;
}

/* Length of the approximation after l levels. */
size_t wl_approx_len(size_t n, int l)
{
    while (l-- > 0) n = (n + 1) / 2;
    return n;
}

/* Forward transform of x[0..n) in place into the Mallat layout; tmp holds n doubles.
 * Returns the levels applied. */
int wl_forward(double *x, size_t n, int levels, int kind, double *tmp)
{
    int L = wl_levels(n, levels);
    size_t m = n;
    for (int l = 0; l < L; l++) {
        wl_lift_fwd(x, m, kind);
        size_t h = (m + 1) / 2;
        for (size_t i = 0; i < m; i++) tmp[(i & 1) ? h + i / 2 : i / 2] = x[i];
        memcpy(x, tmp, m * sizeof *x);
        m = h;
    }
    return L;
}

void wl_inverse(double *x, size_t n, int levels, int kind, double *tmp)
{
    int L = wl_levels(n, levels);
    for (int l = L - 1; l >= 0; l--) {
        size_t m = wl_approx_len(n, l), h = (m + 1) / 2;
        for (size_t i = 0; i < m; i++) tmp[i] = x[(i & 1) ? h + i / 2 : i / 2];
        memcpy(x, tmp, m * sizeof *x);
        wl_lift_inv(x, m, kind);
    }
}



void wl_layout_init(wl_layout *ly, size_t n, int levels)
{
    ly->L = wl_levels(n, levels);
    ly->off[0] = 0;
    ly->len[0] = wl_approx_len(n, ly->L);
    for (int b = 1; b <= ly->L; b++) {
        ly->off[b] = wl_approx_len(n, ly->L - b + 1);
        ly->len[b] = wl_approx_len(n, ly->L - b) - ly->off[b];
    }
    ly->off[ly->L + 1] = n;
}

/* Step of each band for a channel step, beta in eighths. */
void wl_band_steps(double step, const wl_layout *ly, int beta8, double *bs)
{
    double beta = beta8 / 8.0;
    int L = ly->L;
    bs[0] = step * pow(2.0, beta * (L > 0 ? L - 1 : 0) / 2);
    for (int b = 1; b <= L; b++) bs[b] = step * pow(2.0, beta * (L - b) / 2);
}

/* ------------------------------------------------------------------ helpers */

/* Bounding-box diagonal of the rest pose (as sisr's encoder computes it). */

/* 1 for each rotation channel of the header, 0 for the others; NULL when out of memory. */
unsigned char *wl_channel_is_rot(const sisr_skeleton *h, int C)
{
    unsigned char *rot = calloc((size_t)(C > 0 ? C : 1), 1);
    if (!rot) return NULL;
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        for (int k = 0; k < nd->nch; k++) {
            int ch = nd->first_channel + k;
            if (ch >= 0 && ch < C) rot[ch] = SISR_IS_ROT(nd->ch[k]) ? 1 : 0;
        }
    }
    return rot;
}
