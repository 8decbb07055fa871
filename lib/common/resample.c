/*
 * resample.c - Catmull-Rom resampling (resample.h has the exact formula).  Decoder side: the
 * decoder resamples the reconstruction back to the clip's frame rate with this very code.
 */
#include "resample.h"

#include <math.h>
#include <stdint.h>

/* x[j] for -1 <= j <= n, with the linear extrapolation of resample.h beyond the ends
 * (n >= 2 here). */
static double sample_at(const double *in, size_t n, size_t stride, long long j)
{
    if (j < 0) return 2.0 * in[0] - in[stride];
    if ((size_t)j >= n) return 2.0 * in[(n - 1) * stride] - in[(n - 2) * stride];
    return in[(size_t)j * stride];
}

int sisri_resample_cubic(const double *in, size_t n, size_t in_stride, double *out, size_t m,
                   size_t out_stride)
{
    if (n == 0 || m == 0 || in_stride == 0 || out_stride == 0) return -1;
    if (n == 1 || m == 1) {
        /* n == 1: nothing to interpolate; m == 1: t_0 = 0 (the mapping has no m - 1). */
        for (size_t i = 0; i < m; i++) out[i * out_stride] = in[0];
        return 0;
    }
    const uint64_t den = (uint64_t)(m - 1);
    const double dden = (double)den;
    for (size_t i = 0; i < m; i++) {
        /* integer split of t_i = i (n-1) / (m-1): k and the remainder are exact, so the
         * encoder and decoder agree on both whatever their floating point */
        uint64_t num = (uint64_t)i * (uint64_t)(n - 1);
        uint64_t k = num / den;
        uint64_t rem = num % den;
        if (rem == 0) {
            /* on a sample (always the case for the last one, k = n - 1): copy it */
            out[i * out_stride] = in[k * in_stride];
            continue;
        }
        double u = (double)rem / dden;
        long long kk = (long long)k;
        double p0 = sample_at(in, n, in_stride, kk - 1);
        double p1 = in[k * in_stride];
        double p2 = sample_at(in, n, in_stride, kk + 1);
        double p3 = sample_at(in, n, in_stride, kk + 2);
        double c1 = p2 - p0;
        double c2 = (((2.0 * p0) - (5.0 * p1)) + (4.0 * p2)) - p3;
        double c3 = ((3.0 * (p1 - p2)) + p3) - p0;
        out[i * out_stride] = p1 + (0.5 * u) * (c1 + u * (c2 + u * c3));
    }
    return 0;
}

size_t sisri_resample_len(size_t n, double factor)
{
    if (n == 0) return 0;
    if (!(factor > 0.0) || !isfinite(factor)) return n;
    double m = floor((double)n * factor + 0.5);
    const double cap = 1099511627776.0; /* 2^40 */
    if (m > cap) m = cap;
    size_t r = (size_t)m;
    if (n == 1) return r < 1 ? 1 : r;
    return r < 2 ? 2 : r;
}

int sisri_resample_bspline(const double *in, size_t n, size_t in_stride, double *out, size_t m,
                     size_t out_stride)
{
    if (n == 0 || m == 0 || in_stride == 0 || out_stride == 0) return -1;
    if (n == 1 || m == 1) {
        for (size_t i = 0; i < m; i++) out[i * out_stride] = in[0];
        return 0;
    }
    const uint64_t den = (uint64_t)(m - 1);
    const double dden = (double)den;
    for (size_t i = 0; i < m; i++) {
        uint64_t num = (uint64_t)i * (uint64_t)(n - 1);
        uint64_t k = num / den;
        uint64_t rem = num % den;
        double u = (double)rem / dden;
        long long kk = (long long)k;
        double p0 = sample_at(in, n, in_stride, kk - 1);
        double p1 = sample_at(in, n, in_stride, kk);
        double p2 = sample_at(in, n, in_stride, kk + 1);
        double p3 = sample_at(in, n, in_stride, kk + 2);
        double v = 1.0 - u, u2 = u * u, u3 = u2 * u;
        double b0 = (v * v) * v;
        double b1 = ((3.0 * u3) - (6.0 * u2)) + 4.0;
        double b2 = (((-3.0 * u3) + (3.0 * u2)) + (3.0 * u)) + 1.0;
        out[i * out_stride] = ((((b0 * p0) + (b1 * p1)) + (b2 * p2)) + (u3 * p3)) * (1.0 / 6.0);
    }
    return 0;
}
