/* blas_enc.h - see blas_enc.c: the BLAS pinned to one thread, for bit-exact encoder output. */
#ifndef SISR_BLAS_ENC_H
#define SISR_BLAS_ENC_H
void sisr_blas_single_thread(void);
#endif
