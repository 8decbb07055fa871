/*
 * segment.h - speed normalisation of the sparse model (paper in ../shared/paper, section 4):
 * break a clip into action instances at the poses where the jerk of all joints changes
 * together, measure the average instance length, and derive the resampling factor that makes
 * an instance about L samples long (resample.h does the resampling).  Encoder-only
 * (segment.c); the decoder only needs the sample count the encoder chose.
 *
 * The pipeline (sisri_seg_analyze_series; sisri_seg_analyze_bvh feeds it one quaternion per joint):
 *
 *   1. X_j(t): a vector series per joint, the unit quaternion of the joint's local rotation
 *      from its Euler channels in file order (R = R(ch1) R(ch2) R(ch3)), sign-continuous
 *      (q is flipped to -q when q . q_prev < 0, which also absorbs Euler wrap-around).
 *   2. Each component is low-passed (Butterworth, order smooth_order, cut-off smooth_hz,
 *      forward-backward: zero phase), then the jerk J_j(t) = |d^3 X_j / dt^3|_2 (Eq. 16) by
 *      the central difference (x[t+2] - 2 x[t+1] + 2 x[t-1] - x[t-2]) / 2, in units of the
 *      frame time (per frame^3); the two frames at each end copy their nearest neighbour.
 *   3. Env_j(t) = |hilbert(J_j)(t)| (Eq. 17), the magnitude of the analytic signal (FFTW),
 *      then a zero-phase Butterworth low-pass (order env_order, cut-off env_hz).
 *   4. Joints whose mean filtered envelope is below active_frac times the largest joint's
 *      mean are dropped (constant channels, fingers: their extrema are noise).  The local
 *      maxima of each remaining joint's envelope, with a prominence of at least
 *      min_prominence times the peak value, are its extrema.
 *   5. Alignment (the paper: "the optimal alignment of the envelope extrema of the different
 *      joints ... applied until the average pairwise distance is larger than a threshold
 *      epsilon"): all extrema, sorted by time, start as singleton clusters.  Agglomerative
 *      clustering repeatedly merges the two time-adjacent clusters whose union has the
 *      smallest average pairwise distance (APD, mean |t_a - t_b| over the pairs), provided
 *      that no joint appears twice in the union (a cluster aligns at most one extremum per
 *      joint); it stops when the smallest such APD exceeds epsilon.  A cluster is a cut
 *      candidate when its joints are at least min_support of the active joints; its time is
 *      the mean of its extrema times.
 *   6. Candidates are accepted by decreasing support (ties: the smaller APD, then the earlier
 *      time) when at least min_gap from every accepted cut and from both clip ends (the ends
 *      are boundaries already).  The cuts, rounded to frames, split [0, n) into segments.
 *   7. The average action-instance length is the mean length of the interior segments (those
 *      between two cuts: the first and last segment are usually partial instances).  With
 *      one cut it is the longer of the two segments, with none the clip length.  The
 *      resampling factor is L / average length.
 *
 * Times in the parameters are in seconds (Hz for cut-offs), so that one set of defaults
 * serves 30, 60 and 120 fps clips; every result is in frames.  Cut-offs are clamped to
 * 0.45 times the frame rate.  The functions keep no state between calls; they create FFTW
 * plans (FFTW_ESTIMATE), and FFTW's planner is not thread-safe: callers that segment in
 * several threads at once must serialise the calls (or call fftw_make_planner_thread_safe).
 */
#ifndef SISR_SEGMENT_H
#define SISR_SEGMENT_H

#include <stddef.h>

#include "bvh.h"

#ifndef SISR_EXPERIMENTAL
#define SISR_EXPERIMENTAL
#endif
#include "sisr_experimental.h"

typedef sisr_x_seg_params seg_params; /* sisr_experimental.h */

/* The documented defaults above. */
void sisri_seg_params_default(seg_params *p);

typedef sisr_x_seg_segment seg_segment; /* sisr_experimental.h */

/* A cluster of aligned extrema (step 5), kept for inspection and tuning. */
typedef sisr_x_seg_cluster seg_cluster; /* sisr_experimental.h */

typedef sisr_x_segments seg_result; /* sisr_experimental.h */

void sisri_seg_result_free(seg_result *r); /* frees the members; accepts a zeroed struct */

/* The generic entry point: nseries vector series of dimension dim (1..8) over n frames,
 * x[(s * n + t) * dim + c] for series s, frame t, component c, sampled every frame_time
 * seconds.  p may be NULL (defaults).  A clip of fewer than 8 frames (no room for the jerk
 * stencil and a cut) is one segment.  *r is overwritten (free it with sisri_seg_result_free, also
 * after an error).  Returns SISR_OK, SISR_E_PARAM (bad sizes or parameters), SISR_E_LIMIT
 * (nseries * n / 2 above 2^31: the extrema would not fit an int) or SISR_E_NOMEM. */
int sisri_seg_analyze_series(const double *x, int nseries, int dim, size_t n, double frame_time,
                       const seg_params *p, seg_result *r);

/* A BVH clip: frames is n * h->nchannels values, frame-major (as sisri_bvh_read_frames gives
 * them), angles in degrees.  One quaternion series per joint that has rotation channels
 * (position channels are not used: the paper segments on rotations).  Frame time from h. */
int sisri_seg_analyze_bvh(const bvh_header *h, const double *frames, size_t n, const seg_params *p,
                    seg_result *r);

/* ------------------------------------------------------------------ building blocks
 * (exposed for the tests and for tools/segment_dump.c) */

/* Unit quaternion q = (w, x, y, z) of R = R(axis[0], deg[0]) R(axis[1], deg[1]) ...
 * for nrot rotations (0..6; nrot == 0 gives the identity); axis 0 = X, 1 = Y, 2 = Z. */
void sisri_seg_quat_from_euler(const int *axis, const double *deg, int nrot, double q[4]);

/* The quaternion series of node `node` over n frames into q[4 * t ...], sign-continuous.
 * Returns the number of rotation channels the node has (0: q is the identity). */
int sisri_seg_joint_quats(const bvh_header *h, const double *frames, size_t n, int node, double *q);

/* A Butterworth low-pass as cascaded biquads (bilinear transform, pre-warped cut-off). */
typedef struct {
    int nsec;              /* order / 2 */
    double b[2][3], a[2][3]; /* a[.][0] = 1 */
    double period;         /* fs / fc: the cut-off's period in samples (sets filtfilt's
                              reflection length) */
} seg_butter;

/* order 2 or 4; cut-off fc and sampling rate fs in the same unit, 0 < fc < fs / 2.
 * Returns SISR_OK or SISR_E_PARAM. */
int sisri_seg_butter_design(seg_butter *f, int order, double fc, double fs);
/* One causal pass in place over x[0..n) (state starting from rest at x[0], i.e. as if x[0]
 * had been the input forever): gain |H(f)|, -3.01 dB at fc. */
void sisri_seg_butter_filter(const seg_butter *f, double *x, size_t n);
/* Zero phase: forward then backward over x extended at both ends by an odd reflection
 * (2 x[0] - x[k], as MATLAB's filtfilt) of ceil(3 * period) samples (clamped to n - 1).  The
 * gain is |H(f)|^2: 1 at DC, -6.02 dB at fc (-3.01 dB per pass).  Returns SISR_OK or
 * SISR_E_NOMEM. */
int sisri_seg_butter_filtfilt(const seg_butter *f, double *x, size_t n);

/* env[t] = |x[t] + i H(x)[t]|, H the Hilbert transform, computed on the even extension
 * x[0..n) x[n-1..0] (so that the circular FFT sees no jump at the wrap).  Returns SISR_OK or
 * SISR_E_NOMEM.  x and env may be the same array. */
int sisri_seg_hilbert_envelope(const double *x, size_t n, double *env);

#endif
