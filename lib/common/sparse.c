/* sparse.c - reconstruction from a dictionary and activations (decoder side of sparse.h). */
#include "sparse.h"

#include <string.h>

void sisri_sparse_reconstruct(const sparse_dict *d, const sparse_atom *atoms, size_t natoms,
                        double *out, size_t n)
{
    memset(out, 0, n * sizeof *out);
    for (size_t k = 0; k < natoms; k++) {
        const sparse_atom *a = &atoms[k];
        for (int q = 0; q < a->nb && q < SPARSE_MAX_K; q++) {
            if (a->basis[q] >= d->n) continue;
            const double *b = d->b + (size_t)a->basis[q] * (size_t)d->len;
            /* samples of the basis that land inside [0, n) */
            long t0 = a->t < 0 ? -(long)a->t : 0;
            long t1 = (long)d->len;
            if ((long)a->t + t1 > (long)n) t1 = (long)n - a->t;
            for (long t = t0; t < t1; t++) out[a->t + t] += a->w[q] * b[t];
        }
    }
}
