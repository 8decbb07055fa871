/*
 * test_rc.c - the range coder (lib/common/rc.h, lib/compress/rc_enc.h): long random sequences
 * of adaptive bits with extreme and changing probabilities (saturating runs of 100000, then
 * flips), direct bits of 1..62 bits and bit trees, decoded back exactly; truncated streams
 * set `over` and never read past the buffer (each copy ends at a PROT_NONE guard page).
 */
#define _GNU_SOURCE /* MAP_ANONYMOUS, fopencookie */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "sisr.h"
#include "unit.h"
#include "rc.h"
#include "rc_enc.h"

/* ------------------------------------------------------------------ range coder */

enum { OP_BIT, OP_DIRECT, OP_TREE };
#define RC_NPROBS 16
#define RC_NTREES 4
#define RC_TREE_MAX 8

typedef struct {
    uint8_t kind, arg; /* arg: direct bit count or tree depth */
    uint16_t ctx;      /* probability or tree index */
    uint64_t val;
} rc_op;

typedef struct {
    rc_op *op;
    size_t n, cap;
} rc_ops;

static void ops_add(rc_ops *s, int kind, int arg, int ctx, uint64_t val)
{
    if (s->n == s->cap) {
        s->cap = s->cap ? s->cap * 2 : 4096;
        s->op = realloc(s->op, s->cap * sizeof *s->op);
        if (!s->op) exit(2);
    }
    rc_op o = {(uint8_t)kind, (uint8_t)arg, (uint16_t)ctx, val};
    s->op[s->n++] = o;
}

typedef struct {
    rc_prob p[RC_NPROBS];
    rc_prob tree[RC_NTREES][1 << RC_TREE_MAX];
} rc_models;

static void models_init(rc_models *m)
{
    rc_probs_init(m->p, RC_NPROBS);
    for (int i = 0; i < RC_NTREES; i++) rc_probs_init(m->tree[i], 1 << RC_TREE_MAX);
}

static void rc_encode_ops(const rc_ops *s, rc_enc *e)
{
    rc_models m;
    models_init(&m);
    sisri_rc_enc_init(e);
    for (size_t i = 0; i < s->n; i++) {
        const rc_op *o = &s->op[i];
        if (o->kind == OP_BIT) sisri_rc_enc_bit(e, &m.p[o->ctx], (unsigned)o->val);
        else if (o->kind == OP_DIRECT) sisri_rc_enc_direct(e, o->val, o->arg);
        else sisri_rc_enc_tree(e, m.tree[o->ctx], o->arg, (unsigned)o->val);
    }
    sisri_rc_enc_finish(e);
}

/* Decodes all of s from p[0..n); returns the index of the first mismatch or s->n. */
static size_t rc_decode_ops(const rc_ops *s, const unsigned char *p, size_t n, rc_dec *d)
{
    rc_models m;
    models_init(&m);
    rc_dec_init(d, p, n);
    size_t bad = s->n;
    for (size_t i = 0; i < s->n; i++) {
        const rc_op *o = &s->op[i];
        uint64_t v;
        if (o->kind == OP_BIT) v = rc_dec_bit(d, &m.p[o->ctx]);
        else if (o->kind == OP_DIRECT) v = rc_dec_direct(d, o->arg);
        else v = rc_dec_tree(d, m.tree[o->ctx], o->arg);
        if (v != o->val && bad == s->n) bad = i;
    }
    return bad;
}


/* Random mixture: adaptive bits whose source probability of a 1 changes every `period` ops
 * among extreme and moderate values, direct bits of 1..62 bits, trees of 1..8 levels. */
static void ops_random(rc_ops *s, size_t count, size_t period)
{
    static const double P1[] = {0, 1, 0.0002, 0.9998, 0.01, 0.99, 0.3, 0.5, 0.7};
    double bias[RC_NPROBS];
    for (size_t i = 0; i < count; i++) {
        if (i % period == 0)
            for (int k = 0; k < RC_NPROBS; k++) bias[k] = P1[rnd_below(sizeof P1 / sizeof P1[0])];
        unsigned r = (unsigned)rnd_below(100);
        if (r < 70) {
            int k = (int)rnd_below(RC_NPROBS);
            ops_add(s, OP_BIT, 0, k, rnd_unit() < bias[k]);
        } else if (r < 85) {
            int nb = 1 + (int)rnd_below(62);
            ops_add(s, OP_DIRECT, nb, 0, rnd() & mask_bits(nb));
        } else {
            int bits = 1 + (int)rnd_below(RC_TREE_MAX);
            ops_add(s, OP_TREE, bits, (int)rnd_below(RC_NTREES), rnd() & mask_bits(bits));
        }
    }
}

static void ops_run(rc_ops *s, int ctx, unsigned bit, size_t n)
{
    for (size_t i = 0; i < n; i++) ops_add(s, OP_BIT, 0, ctx, bit);
}

/* Decoding truncations: lengths below what a full decode consumes must set `over`, and no
 * decode may read past its buffer (the guard page) or report a pointer past the end. */
static void rc_truncations(const char *name, const rc_ops *s, const rc_enc *e, size_t consumed,
                           const size_t *lens, size_t nlens)
{
    size_t tried = 0, bad_over = 0, bad_ptr = 0, bad_dec = 0, first_bad = (size_t)-1;
    for (size_t li = 0; li < nlens; li++) {
        size_t k = lens[li];
        if (k > e->len) continue;
        guarded g;
        if (!guarded_copy(&g, e->buf, k)) {
            SKIP(name, "mmap/mprotect failed");
            return;
        }
        rc_dec d;
        size_t mis = rc_decode_ops(s, g.data, k, &d);
        tried++;
        int bad = 0;
        if (d.p > d.end || d.p < g.data) bad_ptr++, bad = 1;
        if (k < consumed && !d.over) bad_over++, bad = 1;
        if (k >= consumed && (d.over || mis != s->n)) bad_dec++, bad = 1;
        if (bad && first_bad == (size_t)-1) first_bad = k;
        guarded_free(&g);
    }
    CHECKF(bad_over + bad_ptr + bad_dec == 0,
           "rc %s: %zu truncated copies (of %zu bytes, %zu consumed): over set below the consumed "
           "length, no read past the end (bad: over %zu, pointer %zu, decode %zu, first at %zu)",
           name, tried, e->len, consumed, bad_over, bad_ptr, bad_dec,
           first_bad == (size_t)-1 ? (size_t)0 : first_bad);
}

static void test_rc(void)
{
    /* --- big: saturating runs, flips, a long random mixture */
    rc_ops s = {0};
    ops_run(&s, 0, 0, 100000);        /* p0 saturates high */
    ops_add(&s, OP_BIT, 0, 0, 1);     /* the least likely bit: range shrinks below 2^16 */
    ops_run(&s, 0, 0, 1000);
    ops_run(&s, 0, 1, 100000);        /* flip: p0 saturates low */
    ops_add(&s, OP_BIT, 0, 0, 0);
    ops_add(&s, OP_BIT, 0, 0, 0);
    ops_run(&s, 0, 1, 100000);
    for (int i = 0; i < 2000; i++) ops_add(&s, OP_BIT, 0, 0, (unsigned)(i & 1)); /* alternation */
    for (int k = 1; k < RC_NPROBS; k++) ops_run(&s, k, (unsigned)(k & 1), 100000 / RC_NPROBS);
    for (int nb = 1; nb <= 62; nb++) { /* every direct width, extreme values */
        ops_add(&s, OP_DIRECT, nb, 0, mask_bits(nb));
        ops_add(&s, OP_DIRECT, nb, 0, 0);
        ops_add(&s, OP_DIRECT, nb, 0, (uint64_t)1 << (nb - 1));
    }
    ops_random(&s, 300000, 5000);
    /* saturated runs interleaved with direct bits and trees */
    for (int rep = 0; rep < 20; rep++) {
        ops_run(&s, 3, (unsigned)(rep & 1), 5000);
        ops_add(&s, OP_BIT, 0, 3, (unsigned)!(rep & 1));
        ops_add(&s, OP_DIRECT, 62, 0, rnd() & mask_bits(62));
        ops_add(&s, OP_TREE, 8, 1, rnd() & 0xFF);
    }
    ops_random(&s, 100000, 97);

    rc_enc e;
    rc_encode_ops(&s, &e);
    if (!CHECK(!e.oom && e.len > 0, "rc big: encoder produced output")) return;
    rc_dec d;
    size_t mis = rc_decode_ops(&s, e.buf, e.len, &d);
    CHECKF(mis == s.n && !d.over, "rc big: %zu ops (runs of 100000, flips, direct 1..62 bits, trees) "
           "in %zu bytes decode exactly (first mismatch %zu, over %d)", s.n, e.len, mis, d.over);
    size_t consumed = (size_t)(d.p - e.buf);
    CHECKF(consumed <= e.len, "rc big: decoder consumed %zu of %zu bytes", consumed, e.len);
    size_t lens[] = {0, 1, 2, 4, 5, 6, 100, e.len / 3, e.len / 2, consumed > 0 ? consumed - 1 : 0,
                     e.len - 1, e.len};
    rc_truncations("big", &s, &e, consumed, lens, sizeof lens / sizeof lens[0]);
    sisri_rc_enc_free(&e);

    /* --- small, every truncation length */
    rc_ops t = {0};
    ops_run(&t, 0, 1, 3000);
    ops_add(&t, OP_BIT, 0, 0, 0);
    ops_random(&t, 3000, 300);
    ops_run(&t, 2, 0, 3000);
    ops_add(&t, OP_DIRECT, 62, 0, mask_bits(62));
    rc_encode_ops(&t, &e);
    mis = rc_decode_ops(&t, e.buf, e.len, &d);
    consumed = (size_t)(d.p - e.buf);
    CHECKF(mis == t.n && !d.over, "rc small: %zu ops in %zu bytes decode exactly", t.n, e.len);
    size_t *all = xmalloc((e.len + 1) * sizeof *all);
    for (size_t k = 0; k <= e.len; k++) all[k] = k;
    rc_truncations("small, every length", &t, &e, consumed, all, e.len + 1);
    free(all);
    sisri_rc_enc_free(&e);

    /* --- streams of one kind only */
    for (int kind = 0; kind < 3; kind++) {
        rc_ops u = {0};
        for (int i = 0; i < 50000; i++) {
            if (kind == 0) ops_add(&u, OP_BIT, 0, 0, i % 1000 == 999);
            else if (kind == 1) {
                int nb = 1 + i % 62;
                ops_add(&u, OP_DIRECT, nb, 0, rnd() & mask_bits(nb));
            } else ops_add(&u, OP_TREE, 8, i % RC_NTREES, (unsigned)(i % 3 ? 0 : rnd() & 0xFF));
        }
        rc_encode_ops(&u, &e);
        mis = rc_decode_ops(&u, e.buf, e.len, &d);
        CHECKF(mis == u.n && !d.over, "rc only %s: 50000 symbols decode exactly",
               kind == 0 ? "rare bits" : kind == 1 ? "direct bits" : "trees");
        sisri_rc_enc_free(&e);
        free(u.op);
    }

    /* an empty stream still flushes and decodes nothing */
    rc_ops z = {0};
    rc_encode_ops(&z, &e);
    mis = rc_decode_ops(&z, e.buf, e.len, &d);
    CHECKF(e.len >= 1 && e.len <= 5 && !d.over, "rc empty stream: %zu bytes, decodes", e.len);
    sisri_rc_enc_free(&e);
    sisri_rc_enc_free(&e); /* twice: the buffer pointer was cleared */
    free(s.op);
    free(t.op);
}

int main(void)
{
    test_rc();
    return check_done();
}
