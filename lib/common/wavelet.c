/* wavelet.c - the decoder's half of the transform coding (wavelet.h, SPEC.md 6.10). */
#include "wavelet.h"

#include <string.h>

#include "sisr.h"

void sisri_wl_layout(size_t n, int L, wl_bands *lay)
{
    lay->m[0] = n;
    int j = 0;
    while (j < L && j < WL_MAX_LEVELS && lay->m[j] >= 2) {
        lay->m[j + 1] = (lay->m[j] + 1) / 2;
        j++;
    }
    lay->J = j;
}

void sisri_wl_dequantise(const wl_bands *lay, const int64_t *q, double step, int rho, double *w)
{
    size_t na = lay->m[lay->J], n = lay->m[0];
    double r = (double)rho / WL_RHO_ONE;
    for (size_t i = 0; i < na; i++) w[i] = (double)q[i] * step;
    for (size_t i = na; i < n; i++) {
        if (q[i] == 0) { w[i] = 0; continue; }
        double mag = (double)(q[i] < 0 ? -q[i] : q[i]);
        double c = (mag + r) * step;
        w[i] = q[i] < 0 ? -c : c;
    }
}

/* Index i reflected into [0, m) by whole-sample symmetry (m >= 2). */
static size_t reflect(long i, long m)
{
    long p = 2 * (m - 1);
    i %= p;
    if (i < 0) i += p;
    if (i >= m) i = p - i;
    return (size_t)i;
}

void sisri_wl_lift(double *y, size_t m, int par, double w1, double w3)
{
    long M = (long)m;
    for (long i = par; i < M; i += 2) {
        double a;
        if (i >= 3 && i + 3 < M)
            a = w1 * (y[i - 1] + y[i + 1]) + w3 * (y[i - 3] + y[i + 3]);
        else
            a = w1 * (y[reflect(i - 1, M)] + y[reflect(i + 1, M)]) +
                w3 * (y[reflect(i - 3, M)] + y[reflect(i + 3, M)]);
        y[i] = y[i] + a;
    }
}

void sisri_wl_inverse(const wl_bands *lay, double *w, double *tmp)
{
    for (int j = lay->J; j >= 1; j--) {
        size_t m = lay->m[j - 1], h = lay->m[j];
        for (size_t k = 0; k < h; k++) tmp[2 * k] = w[k] * WL_INV_SQRT2;
        for (size_t k = 0; h + k < m; k++) tmp[2 * k + 1] = w[h + k] * WL_SQRT2;
        /* negated weights: y + (-a) is exactly y - a, the step undone */
        sisri_wl_lift(tmp, m, 0, -WL_UPDATE_W1, -WL_UPDATE_W3);
        sisri_wl_lift(tmp, m, 1, -WL_PREDICT_W1, -WL_PREDICT_W3);
        memcpy(w, tmp, m * sizeof *w);
    }
}

int sisri_wl_quat_matrix(const int64_t q[4], double R[9])
{
    for (int k = 0; k < 4; k++)
        if (q[k] > WL_QUAT_MAX || q[k] < -WL_QUAT_MAX) return SISR_E_CORRUPT;
    int64_t w = q[0], x = q[1], y = q[2], z = q[3];
    int64_t n = w * w + x * x + y * y + z * z; /* below 2^43: every product exact */
    if (n == 0) return SISR_E_CORRUPT;
    int64_t num[9] = {w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
                      2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
                      2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z};
    for (int k = 0; k < 9; k++) R[k] = (double)num[k] / (double)n;
    return SISR_OK;
}

void sisri_wl_mix(const double R[9], double *a, double *b, double *c, size_t n)
{
    for (size_t t = 0; t < n; t++) {
        double z0 = a[t], z1 = b[t], z2 = c[t];
        a[t] = (R[0] * z0 + R[1] * z1) + R[2] * z2;
        b[t] = (R[3] * z0 + R[4] * z1) + R[5] * z2;
        c[t] = (R[6] * z0 + R[7] * z1) + R[8] * z2;
    }
}
