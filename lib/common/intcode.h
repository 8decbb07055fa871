/*
 * intcode.h - adaptive coding of signed integers (prediction residuals, lengths, deltas) on
 * the range coder.  An integer r becomes a token: 0 for r == 0, else 2*nb - 1 + (r < 0) where
 * nb is the bit length of |r| (1..63); the token goes through a 7-level bit tree, the bit
 * below the leading one of |r| through an adaptive bit chosen by nb, the rest as raw bits.
 * Small residuals therefore cost what their frequency says, large ones stay cheap to code.
 */
#ifndef SISR_INTCODE_H
#define SISR_INTCODE_H

#include <stdint.h>

#include "rc.h"

#define IC_TREE_BITS 6

typedef sisr_x_intmodel ic_model; /* zero, sign, tree[1 << IC_TREE_BITS], second[64] */

void sisri_ic_model_init(ic_model *m, int n);

static inline int ic_bitlen(uint64_t v)
{
    return v ? 64 - __builtin_clzll(v) : 0;
}

/* Context bucket of a previous residual's magnitude (0..5). */
static inline int ic_bucket(int64_t r)
{
    uint64_t a = r < 0 ? (uint64_t)0 - (uint64_t)r : (uint64_t)r;
    return a == 0 ? 0 : a == 1 ? 1 : a < 4 ? 2 : a < 16 ? 3 : a < 256 ? 4 : 5;
}
#define IC_BUCKETS 6

/* The zero flag may come from a finer context than the rest of the model: zero is the
 * decision worth conditioning, and the magnitude models learn faster when shared. */
static inline int64_t ic_decode2(rc_dec *d, rc_prob *zero, ic_model *m)
{
    if (!rc_dec_bit(d, zero)) return 0;
    int neg = (int)rc_dec_bit(d, &m->sign);
    int nb = (int)rc_dec_tree(d, m->tree, IC_TREE_BITS) + 1;
    if (nb > 63) { d->over = 1; return 0; } /* never written */
    uint64_t mag = 1;
    if (nb >= 2) {
        mag = (mag << 1) | rc_dec_bit(d, &m->second[nb]);
        if (nb >= 3) mag = (mag << (nb - 2)) | rc_dec_direct(d, nb - 2);
    }
    return neg ? -(int64_t)mag : (int64_t)mag;
}

static inline int64_t ic_decode(rc_dec *d, ic_model *m) { return ic_decode2(d, &m->zero, m); }

#endif
