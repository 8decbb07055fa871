/*
 * fft.h - FFTW plans made and destroyed under one lock.  FFTW's planner is not
 * thread-safe (only fftw_execute is), and sisrz -T codes clips in several threads, each
 * with its own plans.  Plans are FFTW_ESTIMATE: the same on every run (determinism).
 */
#ifndef SISR_FFT_H
#define SISR_FFT_H

#include <fftw3.h>

fftw_plan sisri_fft_plan_r2c(int n, double *in, fftw_complex *out);
fftw_plan sisri_fft_plan_c2r(int n, fftw_complex *in, double *out);
void sisri_fft_destroy(fftw_plan p); /* NULL is fine */

#endif
