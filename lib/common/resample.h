/*
 * resample.h - cubic (Catmull-Rom) resampling of one channel from n samples to m samples,
 * used by the speed normalisation of the sparse model (paper section 4; segment.h): the
 * encoder resamples a clip so that an action instance spans about L samples, the decoder
 * resamples the reconstruction back to the clip's frame count.  Both directions are the same
 * function, and it is part of the decoder (lib/common): encoder and decoder must compute
 * bit-identical results, so everything below is specified exactly.
 *
 * Time mapping.  Output sample i (0 <= i < m) is taken at input position
 *     t_i = i * (n - 1) / (m - 1)
 * so the first and last samples coincide (out[0] = in[0], out[m-1] = in[n-1]).  t_i is split
 * into k = floor(t_i) and u = t_i - k in integer arithmetic (no rounding of t_i):
 *     num = i * (n - 1)            (uint64_t)
 *     k   = num / (m - 1)          (integer division)
 *     u   = (double)(num % (m - 1)) / (double)(m - 1)   (one correctly rounded IEEE division)
 *
 * Interpolation.  With p0..p3 = x[k-1], x[k], x[k+1], x[k+2], the Catmull-Rom cubic (the
 * cardinal spline with tension 0.5) is evaluated in exactly this order of operations:
 *     c1 = p2 - p0
 *     c2 = 2*p0 - 5*p1 + 4*p2 - p3        ((((2*p0) - (5*p1)) + (4*p2)) - p3)
 *     c3 = 3*(p1 - p2) + p3 - p0          (((3*(p1 - p2)) + p3) - p0)
 *     out = p1 + 0.5 * u * (c1 + u * (c2 + u * c3))   (((0.5*u) * (...)))
 * It interpolates (u = 0 gives p1 exactly), is C1, and reproduces quadratics.  Samples beyond
 * the ends are linear extrapolations: x[-1] = 2*x[0] - x[1], x[n] = 2*x[n-1] - x[n-2]
 * (with n == 2 this is plain linear interpolation).  At u == 0 the output is x[k] exactly
 * and no neighbour is read, so k == n - 1 (the last sample) needs no x[n+1].
 * The library is built with -ffp-contract=off (config.mk), so no fused multiply-add changes
 * the result from one compiler or machine to another.
 *
 * Degenerate sizes: n == 1 gives a constant output; m == 1 gives out[0] = in[0].
 *
 * Resampling is not a low-pass filter: going down to fewer samples aliases whatever lies
 * above the new Nyquist rate.  The speed normalisation goes down to ~L samples per action
 * instance (tens of samples), well above the content of joint-angle curves.
 */
#ifndef SISR_RESAMPLE_H
#define SISR_RESAMPLE_H

#include <stddef.h>

/* out[j * out_stride] for j < m from in[j * in_stride] for j < n (strides in doubles, >= 1,
 * so that one channel of frame-major data can be read or written in place).  in and out must
 * not overlap.  Returns 0, or -1 if n or m is 0 or a stride is 0 (nothing written). */
int sisri_resample_cubic(const double *in, size_t n, size_t in_stride, double *out, size_t m,
                   size_t out_stride);

/* The uniform cubic B-spline with the n samples as control points, at the same positions
 * t_i as sisri_resample_cubic: C2 (no jumps of curvature at the samples), approximating rather
 * than interpolating (it smooths); the model's reconstruction uses it (model.c):
 *     out = (((b0 p0 + b1 p1) + b2 p2) + u^3 p3) * (1/6),  b0 = (1-u)^3,
 *     b1 = (3u^3 - 6u^2) + 4,  b2 = ((-3u^3 + 3u^2) + 3u) + 1,
 * p0..p3 = x[k-1..k+2] with the same end extrapolation, evaluated in that order. */
int sisri_resample_bspline(const double *in, size_t n, size_t in_stride, double *out, size_t m,
                     size_t out_stride);

/* The number of samples a clip of n frames becomes at a resampling factor (segment.h):
 *     m = floor(n * factor + 0.5), at least 2 (at least 1 when n == 1), 0 when n == 0;
 * a factor that is not a positive finite number gives n (no resampling), and m is capped
 * at 2^40 so that the size arithmetic of a caller cannot overflow.
 * Store m in the stream, not the factor: the decoder then needs no floating point to know
 * how many samples it will reconstruct, and sisri_resample_cubic(..., m, ..., n) restores n. */
size_t sisri_resample_len(size_t n, double factor);

#endif
