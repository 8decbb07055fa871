/*
 * experimental.c - the decoding half of sisr_experimental.h: dictionaries, reconstruction,
 * resampling and the range decoder with its integer models, each a thin door onto the
 * library's own functions (the structures are the library's: sparse.h, rc.h, intcode.h
 * name them).
 */
#include <string.h>

#include "dict.h"
#include "intcode.h"
#include "rc.h"
#include "resample.h"
#include "sparse.h"

const sisr_x_dict *sisr_x_dict_builtin(void) { return sisri_dict_builtin(); }
int sisr_x_dict_load(const void *image, size_t len, sisr_x_dict *out)
{
    return sisri_dict_parse(image, len, out);
}
void sisr_x_dict_free(sisr_x_dict *d) { sisri_dict_free(d); }
const char *sisr_x_dict_error(int rc) { return sisri_dict_error(rc); }

void sisr_x_reconstruct(const sisr_x_bases *d, const sisr_x_atom *atoms, size_t natoms,
                        double *out, size_t n)
{
    sisri_sparse_reconstruct(d, atoms, natoms, out, n);
}

int sisr_x_resample_cubic(const double *in, size_t n, size_t in_stride, double *out, size_t m,
                          size_t out_stride)
{
    return sisri_resample_cubic(in, n, in_stride, out, m, out_stride);
}
size_t sisr_x_resample_len(size_t n, double factor) { return sisri_resample_len(n, factor); }

void sisr_x_probs_init(sisr_x_prob *p, size_t n) { rc_probs_init(p, n); }
void sisr_x_intmodels_init(sisr_x_intmodel *m, int n) { sisri_ic_model_init(m, n); }
int sisr_x_bucket(int64_t v) { return ic_bucket(v); }
int sisr_x_bitlen(uint64_t v) { return ic_bitlen(v); }

void sisr_x_dec_init(sisr_x_dec *d, const unsigned char *p, size_t n) { rc_dec_init(d, p, n); }
unsigned sisr_x_dec_bit(sisr_x_dec *d, sisr_x_prob *p) { return rc_dec_bit(d, p); }
unsigned sisr_x_dec_tree(sisr_x_dec *d, sisr_x_prob *probs, int bits)
{
    return rc_dec_tree(d, probs, bits);
}
int64_t sisr_x_dec_int(sisr_x_dec *d, sisr_x_intmodel *m) { return ic_decode(d, m); }
int64_t sisr_x_dec_int2(sisr_x_dec *d, sisr_x_prob *zero, sisr_x_intmodel *m)
{
    return ic_decode2(d, zero, m);
}
