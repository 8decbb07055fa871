/*
 * rc.h - adaptive binary range coder (the LZMA construction: 32-bit range, 11-bit
 * probabilities, carry propagation through a cache byte) and the integer symbol models built
 * on it.  Every coded stream of a block goes through one coder; models are reset per block so
 * that blocks decode independently.
 *
 * Probabilities are 15-bit and each is the mean of two counters adapting at different rates
 * (shift 4: learns within a few dozen symbols, as short blocks need; shift 7: settles close to
 * the true frequency, so a symbol seen 999 times in 1000 costs about 0.002 bit, not 0.01).
 *
 * The decoder never reads past its buffer: past the end it feeds zero bytes and sets `over`,
 * which the caller turns into SISR_E_CORRUPT.
 */
#ifndef SISR_RC_H
#define SISR_RC_H

#include <stddef.h>
#include <stdint.h>

#ifndef SISR_EXPERIMENTAL
#define SISR_EXPERIMENTAL
#endif
#include "sisr_experimental.h"

#define RC_PROB_BITS 15
#define RC_PROB_ONE (1u << RC_PROB_BITS)
#define RC_FAST 4
#define RC_SLOW 7
#define RC_TOP (1u << 24)

/* Probability that the next bit is 0, as two counters. */
typedef sisr_x_prob rc_prob; /* uint16_t fast, slow (sisr_experimental.h) */

static inline void rc_probs_init(rc_prob *p, size_t n)
{
    for (size_t i = 0; i < n; i++) p[i].fast = p[i].slow = RC_PROB_ONE / 2;
}

static inline uint32_t rc_p0(const rc_prob *p) { return ((uint32_t)p->fast + p->slow) >> 1; }

static inline void rc_update(rc_prob *p, unsigned bit)
{
    if (bit) {
        p->fast = (uint16_t)(p->fast - (p->fast >> RC_FAST));
        p->slow = (uint16_t)(p->slow - (p->slow >> RC_SLOW));
    } else {
        p->fast = (uint16_t)(p->fast + ((RC_PROB_ONE - p->fast) >> RC_FAST));
        p->slow = (uint16_t)(p->slow + ((RC_PROB_ONE - p->slow) >> RC_SLOW));
    }
}

typedef sisr_x_dec rc_dec; /* p, end, range, code, over: read past the end (corrupt) */

static inline unsigned rc_dec_byte(rc_dec *d)
{
    if (d->p < d->end) return *d->p++;
    d->over = 1;
    return 0;
}

static inline void rc_dec_init(rc_dec *d, const unsigned char *p, size_t n)
{
    d->p = p;
    d->end = p + n;
    d->over = 0;
    d->range = 0xFFFFFFFFu;
    d->code = 0;
    for (int i = 0; i < 5; i++) d->code = (d->code << 8) | rc_dec_byte(d);
}

static inline unsigned rc_dec_bit(rc_dec *d, rc_prob *prob)
{
    uint32_t bound = (d->range >> RC_PROB_BITS) * rc_p0(prob);
    unsigned bit;
    if (d->code < bound) {
        d->range = bound;
        bit = 0;
    } else {
        d->code -= bound;
        d->range -= bound;
        bit = 1;
    }
    rc_update(prob, bit);
    /* 15-bit probabilities can shrink the range below 2^16: normalise in a loop. */
    while (d->range < RC_TOP) {
        d->range <<= 8;
        d->code = (d->code << 8) | rc_dec_byte(d);
    }
    return bit;
}

/* n raw bits, most significant first, each with probability 1/2. */
static inline uint64_t rc_dec_direct(rc_dec *d, int n)
{
    uint64_t v = 0;
    while (n-- > 0) {
        d->range >>= 1;
        unsigned bit = d->code >= d->range;
        if (bit) d->code -= d->range;
        v = (v << 1) | bit;
        if (d->range < RC_TOP) {
            d->range <<= 8;
            d->code = (d->code << 8) | rc_dec_byte(d);
        }
    }
    return v;
}

/* Bit tree of `bits` levels: a symbol in [0, 2^bits) with one adaptive probability per node.
 * probs has 2^bits entries (index 0 unused). */
static inline unsigned rc_dec_tree(rc_dec *d, rc_prob *probs, int bits)
{
    unsigned m = 1;
    for (int i = 0; i < bits; i++) m = (m << 1) | rc_dec_bit(d, probs + m);
    return m - (1u << bits);
}

#endif
