/*
 * evaluate.h - the two experiments of paper section 5.4 on any representation (N items, one
 * D-vector each, Euclidean distance), so that sisr's activation magnitudes, PCA and sparse PCA
 * are measured by exactly the same code.
 *
 * Bullseye (Ling and Jacobs, the paper's ref. [17]): the items come in groups of G (G
 * segments of one sequence).  Every item in turn is the query (leave-one-out: it is not
 * among the candidates); the other N - 1 items are ranked by distance and the hits are the
 * items of the query's group among the first `top`.  The rate is the hits summed over all
 * queries divided by the hits possible, N (G - 1).  With G = 6 and top = 12 this is the
 * paper's test.  Ties in distance rank by item index.
 *
 * kNN: each test item gets the label most frequent among its k nearest training items; a
 * tie between labels goes to the label of the nearest item among the tied ones.
 */
#ifndef SISR_ANALYZE_EVALUATE_H
#define SISR_ANALYZE_EVALUATE_H

#include <stdint.h>

double an_dist2(const double *a, const double *b, int D);

/* group[i] is item i's group; every group must have the same size.  Returns the rate in
 * [0, 1], or -1 (groups of unequal size or of one item, out of memory). */
double an_bullseye(const double *X, int N, int D, const int *group, int top);

/* Predicts label[] of the ntest items test[] from the ntrain items train[] (indices into X):
 * pred[t] for test[t].  nlabels bounds the labels (0..nlabels-1).  Returns 0 or -1. */
int an_knn(const double *X, int D, const int *label, int nlabels, const int *train, int ntrain,
           const int *test, int ntest, int k, int *pred);

/* A small deterministic generator (splitmix64) for the random choices of the experiments:
 * the same seed gives the same segments and splits everywhere. */
typedef struct {
    uint64_t s;
} an_rng;
uint64_t an_rng_next(an_rng *r);
/* Uniform in [0, n). */
uint32_t an_rng_below(an_rng *r, uint32_t n);
/* Shuffles v[0..n) (Fisher-Yates). */
void an_shuffle(an_rng *r, int *v, int n);

#endif
