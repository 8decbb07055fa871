/*
 * wavelet_baseline.h - the lifting wavelet transforms of the wavelet baseline (wavelet_baseline.c), apart from
 * its coefficient coding (codec_wavelet.c) so that tests reach them.
 */
#ifndef SISR_BENCH_WAVELET_H
#define SISR_BENCH_WAVELET_H

#include <stddef.h>

#include "sisr.h"

enum { WL_CDF97 = 0, WL_I42 = 1, WL_I44 = 2, WL_KINDS = 3 };

#define WL_MAX_LEVELS 15

/* Encoder settings; the decoder reads what it needs from the bytes. */
typedef struct {
    int kind;         /* WL_CDF97, WL_I42, WL_I44 */
    int levels;       /* levels asked for (fewer when the clip is short), <= WL_MAX_LEVELS */
    int beta8;        /* per-level step exponent beta, in eighths */
    int rho64;        /* reconstruction offset rho of detail codes, in 64ths */
    double round;     /* quantiser rounding offset r of detail coefficients */
    double pos_scale; /* position step = pos_scale * param * S * 0.1 * pi / 180 */
} wl_config;

/* The encoder's settings (the decoder reads what it needs from the bytes). */
extern wl_config wl_cfg;

/* Bands of the Mallat layout: band 0 the approximation, band b = 1..L the details of level
 * L + 1 - b (band 1 the coarsest details, band L the finest). */
typedef struct {
    int L;
    size_t off[WL_MAX_LEVELS + 2], len[WL_MAX_LEVELS + 1];
} wl_layout;

/* Levels of a transform of n samples asked for `levels` (fewer for short signals). */
int wl_levels(size_t n, int levels);
/* Length of the approximation after l levels. */
size_t wl_approx_len(size_t n, int l);
/* In place, Mallat layout; tmp: n doubles.  wl_forward returns the levels done. */
int wl_forward(double *x, size_t n, int levels, int kind, double *tmp);
void wl_inverse(double *x, size_t n, int levels, int kind, double *tmp);
void wl_layout_init(wl_layout *ly, size_t n, int levels);
/* Step of each band for a channel step, beta in eighths. */
void wl_band_steps(double step, const wl_layout *ly, int beta8, double *bs);
/* 1 for each rotation channel of the skeleton, 0 for the others; NULL when out of memory. */
unsigned char *wl_channel_is_rot(const sisr_skeleton *h, int C);

#endif
