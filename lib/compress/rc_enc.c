/* rc_enc.c - range encoder (encoder-only part of rc.h). */
#include "rc.h"
#include "rc_enc.h"

#include <stdlib.h>

void sisri_rc_enc_init(rc_enc *e)
{
    e->buf = NULL;
    e->len = e->cap = 0;
    e->low = 0;
    e->range = 0xFFFFFFFFu;
    e->cache = 0;
    e->cache_size = 1;
    e->oom = 0;
}

static void put_byte(rc_enc *e, unsigned b)
{
    if (e->len == e->cap) {
        size_t cap = e->cap ? e->cap * 2 : 4096;
        unsigned char *n = realloc(e->buf, cap);
        if (!n) { e->oom = 1; return; }
        e->buf = n;
        e->cap = cap;
    }
    e->buf[e->len++] = (unsigned char)b;
}

static void shift_low(rc_enc *e)
{
    if ((uint32_t)e->low < 0xFF000000u || (e->low >> 32) != 0) {
        unsigned carry = (unsigned)(e->low >> 32);
        unsigned temp = e->cache;
        do {
            put_byte(e, (temp + carry) & 0xFF);
            temp = 0xFF;
        } while (--e->cache_size != 0);
        e->cache = (unsigned char)(e->low >> 24);
    }
    e->cache_size++;
    e->low = (e->low & 0x00FFFFFFu) << 8;
}

void sisri_rc_enc_bit(rc_enc *e, rc_prob *prob, unsigned bit)
{
    uint32_t bound = (e->range >> RC_PROB_BITS) * rc_p0(prob);
    if (!bit) {
        e->range = bound;
    } else {
        e->low += bound;
        e->range -= bound;
    }
    rc_update(prob, bit);
    while (e->range < RC_TOP) {
        e->range <<= 8;
        shift_low(e);
    }
}

void sisri_rc_enc_direct(rc_enc *e, uint64_t v, int n)
{
    while (n-- > 0) {
        e->range >>= 1;
        if ((v >> n) & 1) e->low += e->range;
        while (e->range < RC_TOP) {
            e->range <<= 8;
            shift_low(e);
        }
    }
}

void sisri_rc_enc_tree(rc_enc *e, rc_prob *probs, int bits, unsigned sym)
{
    unsigned m = 1;
    for (int i = bits - 1; i >= 0; i--) {
        unsigned bit = (sym >> i) & 1;
        sisri_rc_enc_bit(e, probs + m, bit);
        m = (m << 1) | bit;
    }
}

void sisri_rc_enc_finish(rc_enc *e)
{
    for (int i = 0; i < 5; i++) shift_low(e);
}

void sisri_rc_enc_free(rc_enc *e)
{
    free(e->buf);
    e->buf = NULL;
}

