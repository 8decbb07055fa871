/* fft.c - see fft.h. */
#include "fft.h"

#include <pthread.h>

static pthread_mutex_t planner = PTHREAD_MUTEX_INITIALIZER;

fftw_plan sisri_fft_plan_r2c(int n, double *in, fftw_complex *out)
{
    pthread_mutex_lock(&planner);
    fftw_plan p = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
    pthread_mutex_unlock(&planner);
    return p;
}

fftw_plan sisri_fft_plan_c2r(int n, fftw_complex *in, double *out)
{
    pthread_mutex_lock(&planner);
    fftw_plan p = fftw_plan_dft_c2r_1d(n, in, out, FFTW_ESTIMATE);
    pthread_mutex_unlock(&planner);
    return p;
}

void sisri_fft_destroy(fftw_plan p)
{
    if (!p) return;
    pthread_mutex_lock(&planner);
    fftw_destroy_plan(p);
    pthread_mutex_unlock(&planner);
}
