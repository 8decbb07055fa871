/*
 * evaluate.c - Bullseye retrieval and kNN classification (evaluate.h).
 */
#include "evaluate.h"

#include <stdlib.h>

double an_dist2(const double *a, const double *b, int D)
{
    double s = 0.0;
    for (int j = 0; j < D; j++) {
        double d = a[j] - b[j];
        s += d * d;
    }
    return s;
}

typedef struct {
    double d;
    int i;
} ranked;

static int ranked_cmp(const void *pa, const void *pb)
{
    const ranked *a = pa, *b = pb;
    if (a->d != b->d) return a->d < b->d ? -1 : 1;
    return a->i - b->i;
}

double an_bullseye(const double *X, int N, int D, const int *group, int top)
{
    if (N < 2) return -1.0;
    int G = 0;
    for (int i = 0; i < N; i++)
        if (group[i] == group[0]) G++;
    if (G < 2) return -1.0;
    for (int i = 0; i < N; i++) {
        int g = 0;
        for (int j = 0; j < N; j++) g += group[j] == group[i];
        if (g != G) return -1.0;
    }
    ranked *r = malloc((size_t)N * sizeof *r);
    if (!r) return -1.0;
    long hits = 0;
    for (int q = 0; q < N; q++) {
        int m = 0;
        for (int i = 0; i < N; i++)
            if (i != q) r[m++] = (ranked){an_dist2(X + (size_t)q * D, X + (size_t)i * D, D), i};
        qsort(r, (size_t)m, sizeof *r, ranked_cmp);
        for (int k = 0; k < top && k < m; k++) hits += group[r[k].i] == group[q];
    }
    free(r);
    return (double)hits / ((double)N * (double)(G - 1));
}

int an_knn(const double *X, int D, const int *label, int nlabels, const int *train, int ntrain,
           const int *test, int ntest, int k, int *pred)
{
    if (ntrain < 1 || k < 1 || nlabels < 1) return -1;
    ranked *r = malloc((size_t)ntrain * sizeof *r);
    int *votes = calloc((size_t)nlabels, sizeof *votes);
    if (!r || !votes) {
        free(r);
        free(votes);
        return -1;
    }
    if (k > ntrain) k = ntrain;
    for (int t = 0; t < ntest; t++) {
        const double *x = X + (size_t)test[t] * D;
        for (int i = 0; i < ntrain; i++) r[i] = (ranked){an_dist2(x, X + (size_t)train[i] * D, D), train[i]};
        qsort(r, (size_t)ntrain, sizeof *r, ranked_cmp);
        for (int l = 0; l < nlabels; l++) votes[l] = 0;
        int most = 0;
        for (int i = 0; i < k; i++)
            if (++votes[label[r[i].i]] > most) most = votes[label[r[i].i]];
        /* the nearest neighbour whose label has the most votes */
        for (int i = 0; i < k; i++)
            if (votes[label[r[i].i]] == most) {
                pred[t] = label[r[i].i];
                break;
            }
    }
    free(r);
    free(votes);
    return 0;
}

uint64_t an_rng_next(an_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

uint32_t an_rng_below(an_rng *r, uint32_t n)
{
    return n ? (uint32_t)(an_rng_next(r) % n) : 0;
}

void an_shuffle(an_rng *r, int *v, int n)
{
    for (int i = n - 1; i > 0; i--) {
        int j = (int)an_rng_below(r, (uint32_t)i + 1);
        int t = v[i];
        v[i] = v[j];
        v[j] = t;
    }
}
