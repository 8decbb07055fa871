/*
 * blas_enc.c - one place that pins the BLAS to one thread.  The encoder's results (activation
 * weights, learned dictionaries) go into files and must be the same bytes on every machine:
 * a multi-threaded BLAS may split a Cholesky factorisation or a triangular solve differently
 * with a different number of cores, and so round differently.  Called before the first
 * LAPACK call of a compression or a training.
 */
#include "blas_enc.h"

#include <cblas.h>
#include <pthread.h>

static pthread_once_t once = PTHREAD_ONCE_INIT;

static void pin(void) { openblas_set_num_threads(1); }

/* Once per process, whichever thread of the caller's comes first. */
void sisr_blas_single_thread(void) { pthread_once(&once, pin); }
