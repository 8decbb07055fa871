/*
 * rc_cost.h - what coding a bit or an integer would cost on the range coder (rc.h,
 * intcode.h) in the models' present state, in bits, and the models' update as if it had been
 * coded: the encoder's rate estimate for rate-distortion decisions (transform_quantise.c),
 * on a copy of the models that the real coder later rebuilds from scratch.  A cost is asked
 * only where there is a choice; the update, for every code, is as cheap as the coder's own.
 */
#ifndef SISR_RC_COST_H
#define SISR_RC_COST_H

#include <math.h>
#include <stdint.h>

#include "intcode.h"

/* -log2 of a probability, by its top 12 bits (the rate estimate need not be finer; a
 * logarithm per bit made the whole encoder a fifth slower).  Filled by rc_cost_init. */
#define RC_COST_SHIFT (RC_PROB_BITS - 12)
typedef struct {
    float bits[(RC_PROB_ONE >> RC_COST_SHIFT) + 1];
} rc_cost;

static inline void rc_cost_init(rc_cost *t)
{
    for (unsigned i = 0; i <= RC_PROB_ONE >> RC_COST_SHIFT; i++) {
        double p = ((double)i + 0.5) / (double)(RC_PROB_ONE >> RC_COST_SHIFT);
        t->bits[i] = (float)-log2(p < 1 ? p : 1);
    }
}

/* The cost of bit under the model (probabilities stay at least 2^-11 away from 0 and 1 by
 * the counters' construction). */
static inline double rc_cost_bit(const rc_cost *t, const rc_prob *p, unsigned bit)
{
    uint32_t p0 = rc_p0(p);
    return t->bits[(bit ? RC_PROB_ONE - p0 : p0) >> RC_COST_SHIFT];
}

/* The integer r through intcode's layout (zero flag from `zero`, then sign, bit length tree,
 * second bit, raw bits): its cost (cost: the table) or, with cost NULL, the models moved as
 * the coder moves them (returns 0). */
static inline double ic_walk2(const rc_cost *cost, rc_prob *zero, ic_model *m, int64_t r)
{
    double bits = 0;
#define IC_WALK_BIT(p, b) (cost ? (void)(bits += rc_cost_bit(cost, (p), (b))) : rc_update((p), (b)))
    IC_WALK_BIT(zero, r != 0);
    if (r == 0) return bits;
    uint64_t mag = r < 0 ? (uint64_t)0 - (uint64_t)r : (uint64_t)r;
    int nb = ic_bitlen(mag);
    IC_WALK_BIT(&m->sign, r < 0);
    unsigned sym = (unsigned)(nb - 1), k = 1;
    for (int i = IC_TREE_BITS - 1; i >= 0; i--) {
        unsigned bit = (sym >> i) & 1;
        IC_WALK_BIT(&m->tree[k], bit);
        k = (k << 1) | bit;
    }
    if (nb >= 2) {
        IC_WALK_BIT(&m->second[nb], (unsigned)(mag >> (nb - 2)) & 1);
        bits += nb - 2;
    }
#undef IC_WALK_BIT
    return bits;
}

static inline double ic_cost2(const rc_cost *t, rc_prob *zero, ic_model *m, int64_t r)
{
    return ic_walk2(t, zero, m, r);
}
static inline void ic_update2(rc_prob *zero, ic_model *m, int64_t r) { (void)ic_walk2(NULL, zero, m, r); }

#endif
