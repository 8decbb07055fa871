/* cholesky.c - Cholesky factorisation and solve (see cholesky.h). */
#include "cholesky.h"

#include <math.h>

int sisri_chol_factor(double *a, size_t n)
{
    for (size_t j = 0; j < n; j++) {
        double *rj = a + j * n;
        /* row j of L left of the diagonal, then the diagonal: every inner product runs over
         * contiguous memory (row-major rows of L) */
        for (size_t i = 0; i < j; i++) {
            const double *ri = a + i * n;
            double s = rj[i];
            for (size_t k = 0; k < i; k++) s -= rj[k] * ri[k];
            rj[i] = s / ri[i];
        }
        double d = rj[j];
        for (size_t k = 0; k < j; k++) d -= rj[k] * rj[k];
        if (!(d > 0) || !isfinite(d)) return -1;
        rj[j] = sqrt(d);
    }
    return 0;
}

void sisri_chol_solve(const double *l, size_t n, double *b)
{
    for (size_t i = 0; i < n; i++) { /* L y = b */
        const double *ri = l + i * n;
        double s = b[i];
        for (size_t k = 0; k < i; k++) s -= ri[k] * b[k];
        b[i] = s / ri[i];
    }
    for (size_t i = n; i-- > 0;) { /* L^T x = y */
        double s = b[i];
        for (size_t k = i + 1; k < n; k++) s -= l[k * n + i] * b[k];
        b[i] = s / l[i * n + i];
    }
}
