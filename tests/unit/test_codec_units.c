/*
 * test_codec_units.c - unit tests of the codec's building blocks and of the public API.
 *
 *   range coder (lib/common/rc.h)     long random sequences of adaptive bits with extreme and
 *                                changing probabilities (saturating runs of 100000, then
 *                                flips), direct bits of 1..62 bits and bit trees, decoded back
 *                                exactly; truncated streams set `over` and never read past the
 *                                buffer (each copy ends at a PROT_NONE guard page).
 *   intcode (lib/common/intcode.h)    every bit length 0..62 and both signs, the extremes.
 *   token (lib/common/token.h)        real spellings, rejections, 100000 printf-made tokens.
 *   predict (lib/common/predict.h)    coding orders are permutations and causal; exactness of the
 *                                predictors on lines and cubics.
 *   bytes (lib/common/bytes.h)       varints, zigzag, CRC-32, bounded reader.
 *   container (lib/common/container.h)  header and section round trip, every byte flip, version
 *                                and reserved-flag rules, an unknown section spliced into a
 *                                real file.
 *   public API (include/sisr.h)  compress/decompress within the bounds, sisr_get_info,
 *                                sisr_decompress_range, error names, NULL-safe frees, streams
 *                                that cannot seek (fopencookie, as pipes), every byte flip and
 *                                truncation of small files rejected in-process.
 */
#define _GNU_SOURCE /* MAP_ANONYMOUS, fopencookie (streams that cannot seek, like pipes) */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "bvh.h"
#include "token_enc.h"
#include "intcode_enc.h"
#include "rc_enc.h"
#include "bytes.h"
#include "check.h"
#include "container.h"
#include "intcode.h"
#include "predict.h"
#include "rc.h"
#include "sisr.h"
#include "token.h"

/* ------------------------------------------------------------------ helpers */

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static uint64_t rnd(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}
static uint64_t rnd_below(uint64_t n) { return n ? rnd() % n : 0; }
static double rnd_unit(void) { return (double)(rnd() >> 11) * (1.0 / 9007199254740992.0); }

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

/* A copy of p[0..n) that ends exactly where an inaccessible page begins: any read past the
 * end faults, under the normal build. */
typedef struct {
    unsigned char *base, *data;
    size_t maplen;
} guarded;

static int guarded_copy(guarded *g, const unsigned char *p, size_t n)
{
    size_t page = (size_t)sysconf(_SC_PAGESIZE);
    size_t body = (n + page - 1) / page * page;
    g->maplen = body + page;
    void *m = mmap(NULL, g->maplen, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) return 0;
    g->base = m;
    if (mprotect(g->base + body, page, PROT_NONE) != 0) {
        munmap(m, g->maplen);
        return 0;
    }
    g->data = g->base + body - n;
    if (n) memcpy(g->data, p, n);
    return 1;
}

static void guarded_free(guarded *g) { munmap(g->base, g->maplen); }

/* Whole contents of a stream (rewound first). */
static unsigned char *slurp_stream(FILE *f, size_t *n)
{
    size_t cap = 4096, len = 0;
    unsigned char *p = xmalloc(cap);
    rewind(f);
    for (;;) {
        if (len == cap) {
            cap *= 2;
            p = realloc(p, cap);
            if (!p) exit(2);
        }
        size_t got = fread(p + len, 1, cap - len, f);
        if (got == 0) break;
        len += got;
    }
    *n = len;
    return p;
}

static FILE *stream_of(const void *p, size_t n)
{
    FILE *f = tmpfile();
    if (!f) {
        perror("tmpfile");
        exit(2);
    }
    if (n && fwrite(p, 1, n, f) != n) exit(2);
    rewind(f);
    return f;
}

/* Streams that cannot seek (as pipes): a reader over a memory buffer and a writer into a
 * growable one, both without a seek function, so fseeko/ftello fail on them. */
typedef struct {
    const unsigned char *p;
    size_t n, pos;
} seq_rd;

static ssize_t seq_read(void *c, char *buf, size_t size)
{
    seq_rd *r = c;
    size_t k = r->n - r->pos < size ? r->n - r->pos : size;
    memcpy(buf, r->p + r->pos, k);
    r->pos += k;
    return (ssize_t)k;
}

static int seq_rd_close(void *c)
{
    free(c);
    return 0;
}

static FILE *seq_reader(const unsigned char *p, size_t n)
{
    seq_rd *r = xmalloc(sizeof *r);
    r->p = p;
    r->n = n;
    r->pos = 0;
    cookie_io_functions_t io = {seq_read, NULL, NULL, seq_rd_close};
    FILE *f = fopencookie(r, "r", io);
    if (!f) exit(2);
    return f;
}

typedef struct {
    unsigned char *p;
    size_t n, cap;
} seq_wr;

static ssize_t seq_write(void *c, const char *buf, size_t size)
{
    seq_wr *w = c;
    if (w->n + size > w->cap) {
        w->cap = (w->n + size) * 2 + 4096;
        w->p = realloc(w->p, w->cap);
        if (!w->p) exit(2);
    }
    memcpy(w->p + w->n, buf, size);
    w->n += size;
    return (ssize_t)size;
}

static FILE *seq_writer(seq_wr *w)
{
    memset(w, 0, sizeof *w);
    cookie_io_functions_t io = {NULL, seq_write, NULL, NULL};
    FILE *f = fopencookie(w, "w", io);
    if (!f) exit(2);
    return f;
}

/* When set, compress() writes and decompress() reads through those streams. */
static int seq_out, seq_in;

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

static uint64_t mask_bits(int n) { return n >= 64 ? ~(uint64_t)0 : ((uint64_t)1 << n) - 1; }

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

/* ------------------------------------------------------------------ intcode */

static void test_intcode(void)
{
    size_t n = 0, cap = 63 * 2 * 200 + 64;
    int64_t *v = xmalloc(cap * sizeof *v);
    for (int b = 0; b <= 62; b++)
        for (int sgn = 0; sgn < 2; sgn++)
            for (int k = 0; k < 200; k++) {
                uint64_t mag = b == 0 ? 0 : ((uint64_t)1 << (b - 1)) | (rnd() & mask_bits(b - 1));
                if (k == 0 && b > 0) mag = (uint64_t)1 << (b - 1);
                if (k == 1 && b > 0) mag = mask_bits(b);
                v[n++] = sgn ? -(int64_t)mag : (int64_t)mag;
            }
    const int64_t ext[] = {(int64_t)1 << 62, -((int64_t)1 << 62), ((int64_t)1 << 62) - 1,
                           -(((int64_t)1 << 62) - 1), INT64_MAX, -INT64_MAX, 0, 1, -1, 0};
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; i++) v[n++] = ext[i];
    /* shuffle half of them so that contexts see mixtures, keep the sorted half */
    for (size_t i = n / 2; i + 1 < n; i++) {
        size_t j = i + rnd_below(n - i);
        int64_t tmp = v[i];
        v[i] = v[j];
        v[j] = tmp;
    }

    ic_model m[IC_BUCKETS];
    sisri_ic_model_init(m, IC_BUCKETS);
    rc_enc e;
    sisri_rc_enc_init(&e);
    int64_t prev = 0;
    for (size_t i = 0; i < n; i++) {
        sisri_ic_encode(&e, &m[ic_bucket(prev)], v[i]);
        prev = v[i];
    }
    sisri_rc_enc_finish(&e);
    sisri_ic_model_init(m, IC_BUCKETS);
    rc_dec d;
    rc_dec_init(&d, e.buf, e.len);
    prev = 0;
    size_t bad = n;
    for (size_t i = 0; i < n; i++) {
        int64_t r = ic_decode(&d, &m[ic_bucket(prev)]);
        if (r != v[i] && bad == n) bad = i;
        prev = r;
    }
    CHECKF(bad == n && !d.over,
           "intcode: %zu integers of every bit length 0..62, both signs, +-2^62, +-INT64_MAX "
           "round-trip (first mismatch %zu: %lld)", n, bad, bad < n ? (long long)v[bad] : 0LL);
    sisri_rc_enc_free(&e);

    int okb = ic_bitlen(0) == 0 && ic_bitlen(1) == 1 && ic_bitlen(UINT64_MAX) == 64 &&
              ic_bitlen((uint64_t)1 << 62) == 63;
    CHECK(okb, "intcode: ic_bitlen of 0, 1, 2^62, UINT64_MAX");
    CHECK(ic_bucket(0) == 0 && ic_bucket(-1) == 1 && ic_bucket(3) == 2 && ic_bucket(-15) == 3 &&
              ic_bucket(255) == 4 && ic_bucket(256) == 5 && ic_bucket(INT64_MIN) == 5,
          "intcode: ic_bucket boundaries (also INT64_MIN)");

    /* a single value per stream, for every bit length: the smallest streams decode too */
    int all = 1;
    for (int b = 0; b <= 62 && all; b++) {
        int64_t x = b ? -(int64_t)mask_bits(b) : 0;
        sisri_ic_model_init(m, 1);
        sisri_rc_enc_init(&e);
        sisri_ic_encode(&e, &m[0], x);
        sisri_rc_enc_finish(&e);
        sisri_ic_model_init(m, 1);
        rc_dec_init(&d, e.buf, e.len);
        if (ic_decode(&d, &m[0]) != x || d.over) all = 0;
        sisri_rc_enc_free(&e);
    }
    CHECK(all, "intcode: one value per stream, every bit length");
    free(v);
}

/* ------------------------------------------------------------------ token */

static int token_roundtrip(const char *s, char *why, size_t whylen)
{
    int64_t m;
    int x;
    unsigned st;
    size_t len = strlen(s);
    if (!sisri_token_parse(s, len, &m, &x, &st)) {
        snprintf(why, whylen, "'%s' rejected", s);
        return 0;
    }
    char buf[TOKEN_MAX_LEN + 8];
    size_t n = sisri_token_render(buf, m, x, st);
    if (n != len || memcmp(buf, s, len) != 0) {
        snprintf(why, whylen, "'%s' renders as '%.*s'", s, (int)n, buf);
        return 0;
    }
    return 1;
}

static void test_token(void)
{
    static const char *good[] = {"-0.00125238", ".0083333", "1.11442e-15", "5.1072e-06",
                                 "-4.0020632E-7", "+3.", "1.", "-0", "-0.0", "0.0", "24.3892",
                                 "9.3722", "123456789012345678", "0", "-.5", "1e5", "1E+05",
                                 "2.5e-039", "1.e5"};
    char why[256];
    int ok = 1;
    char first[256] = "";
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++)
        if (!token_roundtrip(good[i], why, sizeof why) && ok) {
            ok = 0;
            snprintf(first, sizeof first, "%s", why);
        }
    CHECKF(ok, "token: real spellings parse and re-render byte-exactly%s%s", ok ? "" : ": ", first);

    /* specific decompositions */
    int64_t m;
    int x;
    unsigned st;
    CHECK(sisri_token_parse("-0.00125238", 11, &m, &x, &st) && m == -125238 && x == -8 && st == 0,
          "token: -0.00125238 = -125238e-8, plain style");
    CHECK(sisri_token_parse(".0083333", 8, &m, &x, &st) && m == 83333 && x == -7 && st == TOK_NO_LEAD0,
          "token: .0083333 has TOK_NO_LEAD0");
    CHECK(sisri_token_parse("+3.", 3, &m, &x, &st) && m == 3 && x == 0 && st == (TOK_PLUS | TOK_TRAIL_DOT),
          "token: +3. has TOK_PLUS | TOK_TRAIL_DOT");
    CHECK(sisri_token_parse("-0.0", 4, &m, &x, &st) && m == 0 && x == -1 && (st & TOK_NEG_ZERO),
          "token: -0.0 has TOK_NEG_ZERO");
    CHECK(sisri_token_parse("5.1072e-06", 10, &m, &x, &st) && m == 51072 && x == -10 &&
              (st & TOK_SCI) && ((st & TOK_EXP_DIGITS) >> 5) == 1,
          "token: 5.1072e-06 = 51072e-10, 2 exponent digits");

    static const char *bad[] = {"007", "0.0e+00", "1234567890123456789", "1,5", "", "-", "+",
                                ".", "1e", "1e+", "e5", "1.5.2", "1e5000", "1e41", "1 ", " 1",
                                "nan", "inf", "0x10", "--1", "1.5e-41", "00", "-00.5", "1.0e+00005"};
    int rej = 1;
    char which[64] = "";
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        m = 12345;
        if (sisri_token_parse(bad[i], strlen(bad[i]), &m, &x, &st) != 0 && rej) {
            rej = 0;
            snprintf(which, sizeof which, "'%s'", bad[i]);
        }
    }
    CHECKF(rej, "token: %zu malformed or unrepresentable spellings rejected%s%s",
           sizeof bad / sizeof bad[0], rej ? "" : ", not ", which);
    CHECK(sisri_token_parse("1.5e+300", 8, &m, &x, &st) == 0, "token: exponent beyond +-40 rejected");
    char big[TOKEN_MAX_LEN + 2];
    memset(big, '1', sizeof big);
    CHECK(sisri_token_parse(big, sizeof big, &m, &x, &st) == 0, "token: longer than TOKEN_MAX_LEN rejected");
    char out[TOKEN_MAX_LEN + 8];
    CHECK(sisri_token_render(out, 5, 0, TOKEN_VERBATIM) == 0 && sisri_token_render(out, 5, 41, 0) == 0 &&
              sisri_token_render(out, 5, 1, 0) == 0 && sisri_token_render(out, 0, -2, TOK_SCI) == 0 &&
              sisri_token_render(out, 5, 0, TOK_NEG_ZERO) == 0,
          "sisri_token_render refuses impossible combinations");

    /* 100000 random printf tokens */
    size_t n = 100000, fails = 0, vfails = 0;
    char firstbad[300] = "";
    for (size_t i = 0; i < n; i++) {
        char s[128];
        int sci = (int)(i & 1);
        int prec = (int)rnd_below(sci ? 13 : 10);
        double mag = pow(10.0, (double)((int)rnd_below(sci ? 50 : 10) - (sci ? 25 : 4)));
        double val = (rnd_unit() * 2 - 1) * mag;
        if (i % 97 == 0) val = (double)((int64_t)rnd_below(2000) - 1000); /* integers */
        if (sci && val == 0) val = 1;
        int len = sci ? snprintf(s, sizeof s, rnd() & 1 ? "%.*e" : "%.*E", prec, val)
                      : snprintf(s, sizeof s, "%.*f", prec, val);
        if (!sci && rnd_below(10) == 0 && s[0] != '-') { /* "+5.3" spellings too */
            memmove(s + 1, s, (size_t)len + 1);
            s[0] = '+';
            len++;
        }
        if (!token_roundtrip(s, why, sizeof why)) {
            if (!fails) snprintf(firstbad, sizeof firstbad, "%s", why);
            fails++;
            continue;
        }
        /* value: exact division/multiplication by a power of ten is strtod's correctly rounded
         * result while |m| < 2^53 and x >= -22 */
        sisri_token_parse(s, (size_t)len, &m, &x, &st);
        if ((m < 0 ? -m : m) < ((int64_t)1 << 53) && x >= -22 && x <= 22 &&
            sisri_token_value(m, x) != strtod(s, NULL) && !(m == 0 && sisri_token_value(m, x) == 0))
            vfails++;
    }
    CHECKF(fails == 0, "token: %zu random %%.*f / %%.*e tokens parse and re-render byte-exactly "
           "(%zu failed%s%s)", n, fails, fails ? ", first: " : "", firstbad);
    CHECKF(vfails == 0, "sisri_token_value equals strtod for |m| < 2^53, |x| <= 22 (%zu differ)", vfails);
    CHECK(sisri_token_pow10i(0) == 1 && sisri_token_pow10i(18) == 1000000000000000000LL &&
              sisri_token_pow10i(19) == 0 && sisri_token_pow10i(-1) == 0,
          "sisri_token_pow10i range 0..18");
}

/* ------------------------------------------------------------------ predict */

/* The context levels of the time-order predictors and of the anchors (named in predict.h
 * since the interpolation gained levels; 6 and 7 before). */
#ifndef PRED_LVL_TIME
#define PRED_LVL_TIME 6
#endif
#ifndef PRED_LVL_ANCHOR
#define PRED_LVL_ANCHOR 7
#endif

static void test_predict(void)
{
    uint32_t idx[300];
    uint8_t lvl[300];
    unsigned char seen[300];
    int perm_ok = 1, causal_ok = 1, lvl_ok = 1;
    char first[160] = "";
    double v[300];
    for (int mode = 0; mode < PRED_MODES; mode++)
        for (size_t n = 1; n <= 300; n++) {
            for (size_t i = 0; i < n; i++) idx[i] = UINT32_MAX;
            sisri_pred_order(mode, n, idx, lvl);
            memset(seen, 0, sizeof seen);
            for (size_t i = 0; i < n; i++) v[i] = NAN;
            for (size_t k = 0; k < n; k++) {
                uint32_t t = idx[k];
                if (t >= n || seen[t]) {
                    if (perm_ok) snprintf(first, sizeof first, "mode %d n %zu: entry %zu = %u", mode, n, k, t);
                    perm_ok = 0;
                    break;
                }
                seen[t] = 1;
                if (lvl[k] >= PRED_CTX_LEVELS) lvl_ok = 0;
                /* only coded samples may be used: the others are NaN */
                double p = sisri_pred_value(mode, v, n, t, lvl[k]);
                if (isnan(p) && causal_ok) {
                    causal_ok = 0;
                    if (perm_ok) snprintf(first, sizeof first, "mode %d n %zu: sample %u uses an uncoded one", mode, n, t);
                }
                v[t] = 3.0 + 2.0 * (double)t;
            }
        }
    CHECKF(perm_ok, "sisri_pred_order visits every index exactly once, every mode, n = 1..300%s%s",
           perm_ok ? "" : ": ", first);
    CHECKF(causal_ok, "sisri_pred_value reads only already coded samples, every mode, n = 1..300%s%s",
           causal_ok ? "" : ": ", first);
    CHECK(lvl_ok, "sisri_pred_order context levels are < PRED_CTX_LEVELS");

    /* exactness: on a line everywhere a linear or better rule applies; on a cubic where the
     * 4-point cubic rule applies */
    int line_ok = 1, cubic_ok = 1, prev_ok = 1;
    size_t cubic_cases = 0;
    first[0] = 0;
    for (int mode = 0; mode < PRED_MODES; mode++)
        for (size_t n = 1; n <= 300; n++) {
            double line[300], cub[300];
            for (size_t t = 0; t < n; t++) {
                double tt = (double)t;
                line[t] = 3.0 + 2.0 * tt;
                cub[t] = tt * tt * tt - 2.0 * tt * tt + tt + 5.0;
            }
            sisri_pred_order(mode, n, idx, lvl);
            for (size_t k = 0; k < n; k++) {
                size_t t = idx[k];
                int L = lvl[k];
                double pl = sisri_pred_value(mode, line, n, t, L);
                double pc = sisri_pred_value(mode, cub, n, t, L);
                int expect_line;
                if (mode == PRED_CONST) continue; /* not a time predictor */
                if (L == PRED_LVL_TIME) {
                    if (mode == PRED_PREV) {
                        if (t > 0 && pl != line[t - 1]) prev_ok = 0;
                        continue;
                    }
                    expect_line = t >= 2;
                } else if (L == PRED_LVL_ANCHOR) {
                    size_t S = (size_t)1 << PRED_INTERP_LEVELS(mode);
                    expect_line = t >= 2 * S;
                } else {
                    size_t h = (size_t)1 << L;
                    int has_r = t + h < n, has_l3 = t >= 3 * h, has_r3 = t + 3 * h < n;
                    expect_line = has_r || has_l3;
                    if (has_r && has_l3 && has_r3) {
                        cubic_cases++;
                        if (pc != cub[t] && cubic_ok) {
                            cubic_ok = 0;
                            snprintf(first, sizeof first, "mode %d n %zu t %zu: %g, want %g", mode, n, t, pc, cub[t]);
                        }
                    }
                }
                if (expect_line && pl != line[t] && line_ok) {
                    line_ok = 0;
                    snprintf(first, sizeof first, "mode %d n %zu t %zu level %d: %g, want %g", mode, n, t, L, pl, line[t]);
                }
            }
        }
    CHECKF(line_ok, "sisri_pred_value exact on a straight line (ORDER2 from t=2, anchors from 2S, "
           "interpolation where a right or 3h-left neighbour exists)%s%s", line_ok ? "" : ": ", first);
    CHECKF(cubic_ok && cubic_cases > 0, "sisri_pred_value cubic rule exact on a cubic (%zu cases)%s%s",
           cubic_cases, cubic_ok ? "" : ": ", first);
    CHECK(prev_ok, "PRED_PREV predicts the previous value");

    CHECK(sisri_pred_round(2.5) == 3 && sisri_pred_round(-2.5) == -2 && sisri_pred_round(2.49) == 2 &&
              sisri_pred_round(-0.51) == -1 && sisri_pred_round(0) == 0,
          "sisri_pred_round rounds half up");
    CHECK(sisri_pred_round(1e300) == ((int64_t)1 << 60) && sisri_pred_round(-1e300) == -((int64_t)1 << 60) &&
              sisri_pred_round(NAN) == -((int64_t)1 << 60) && sisri_pred_round(INFINITY) == ((int64_t)1 << 60),
          "sisri_pred_round clamps to +-2^60 (NaN to -2^60)");
}

/* ------------------------------------------------------------------ bytes */

static void test_bytes(void)
{
    const uint64_t vals[] = {0, 1, 127, 128, 255, 16383, 16384, (uint64_t)1 << 32,
                             (uint64_t)1 << 63, UINT64_MAX, UINT64_MAX - 1};
    const size_t lens[] = {1, 1, 1, 2, 2, 2, 3, 5, 10, 10, 10};
    sisr_buf b = {0};
    int lens_ok = 1;
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        size_t before = b.len;
        sisr_buf_varint(&b, vals[i]);
        if (b.len - before != lens[i]) lens_ok = 0;
    }
    sisr_rd r;
    sisr_rd_init(&r, b.data, b.len);
    int rt = 1;
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++)
        if (sisr_rd_varint(&r) != vals[i]) rt = 0;
    CHECK(rt && !r.err && sisr_rd_left(&r) == 0,
          "varint round trip 0, 1, 127, 128, ..., 2^63, UINT64_MAX");
    CHECK(lens_ok, "varint lengths (1 byte up to 127, 10 bytes for 2^63)");
    sisr_buf_free(&b);

    unsigned char eleven[11];
    memset(eleven, 0x80, 10);
    eleven[10] = 0x00;
    sisr_rd_init(&r, eleven, sizeof eleven);
    uint64_t got = sisr_rd_varint(&r);
    CHECK(r.err && got == 0, "varint of 11 bytes rejected (err set)");
    unsigned char over[10];
    memset(over, 0xFF, 9);
    over[9] = 0x02; /* bit 64 */
    sisr_rd_init(&r, over, sizeof over);
    sisr_rd_varint(&r);
    CHECK(r.err, "varint above 64 bits rejected");
    unsigned char cut[3] = {0x80, 0x80, 0x80};
    sisr_rd_init(&r, cut, sizeof cut);
    sisr_rd_varint(&r);
    CHECK(r.err, "varint cut off at the end of the buffer: err");

    const int64_t sv[] = {0, 1, -1, 63, -64, 64, -65, INT64_MAX, INT64_MIN, INT64_MIN + 1};
    sisr_buf_free(&b);
    for (size_t i = 0; i < sizeof sv / sizeof sv[0]; i++) sisr_buf_svarint(&b, sv[i]);
    sisr_rd_init(&r, b.data, b.len);
    rt = 1;
    for (size_t i = 0; i < sizeof sv / sizeof sv[0]; i++)
        if (sisr_rd_svarint(&r) != sv[i]) rt = 0;
    CHECK(rt && !r.err, "svarint (zigzag) round trip incl. INT64_MIN/MAX");
    CHECK(b.data[0] == 0 && b.data[1] == 2 && b.data[2] == 1, "svarint zigzag: 0 -> 0, 1 -> 2, -1 -> 1");
    sisr_buf_free(&b);

    CHECK(sisri_crc32(0, "123456789", 9) == 0xCBF43926u, "CRC-32 of \"123456789\" is 0xCBF43926");
    CHECK(sisri_crc32(0, "", 0) == 0, "CRC-32 of nothing is 0");
    unsigned char data[1000];
    for (size_t i = 0; i < sizeof data; i++) data[i] = (unsigned char)rnd();
    uint32_t whole = sisri_crc32(0, data, sizeof data);
    int inc = 1;
    for (size_t k = 0; k <= 9; k++) {
        uint32_t c = sisri_crc32(sisri_crc32(0, data, k * 37 + 1), data + k * 37 + 1, sizeof data - k * 37 - 1);
        if (c != whole) inc = 0;
    }
    uint32_t c = 0;
    for (size_t i = 0; i < sizeof data; i++) c = sisri_crc32(c, data + i, 1);
    CHECK(inc && c == whole, "CRC-32 chained over any split (unaligned too) equals the whole");

    sisr_buf_le32(&b, 0x11223344u);
    sisr_buf_le64(&b, 0x0102030405060708ull);
    sisr_buf_f64(&b, -1.25);
    sisr_buf_u8(&b, 0xAB);
    sisr_buf_bytes(&b, "hello", 5);
    CHECK(!b.oom && b.len == 4 + 8 + 8 + 1 + 6 && b.data[0] == 0x44 && b.data[3] == 0x11 &&
              b.data[4] == 0x08 && b.data[11] == 0x01,
          "LE fields are little-endian");
    sisr_rd_init(&r, b.data, b.len);
    size_t hl = 0;
    int fields = sisr_rd_le32(&r) == 0x11223344u && sisr_rd_le64(&r) == 0x0102030405060708ull &&
                 sisr_rd_f64(&r) == -1.25 && sisr_rd_u8(&r) == 0xAB;
    const unsigned char *hp = sisr_rd_bytes(&r, &hl, 100);
    CHECK(fields && hp && hl == 5 && !memcmp(hp, "hello", 5) && !r.err && sisr_rd_left(&r) == 0,
          "sisr_rd_* read the fields back");

    /* past the end */
    sisr_rd_init(&r, b.data, 3);
    uint32_t v32 = sisr_rd_le32(&r);
    CHECK(r.err && v32 == 0 && sisr_rd_left(&r) == 0, "sisr_rd_le32 with 3 bytes left: err, 0");
    sisr_rd_init(&r, b.data, 7);
    uint64_t v64 = sisr_rd_le64(&r);
    CHECK(r.err && v64 == 0 && sisr_rd_left(&r) == 0, "sisr_rd_le64 with 7 bytes left: err, 0");
    sisr_rd_init(&r, b.data, 0);
    CHECK(sisr_rd_u8(&r) == 0 && r.err, "sisr_rd_u8 on nothing: err");
    sisr_rd_init(&r, b.data, 0);
    sisr_rd_f64(&r);
    CHECK(r.err, "sisr_rd_f64 on nothing: err");
    unsigned char lb[4] = {10, 'a', 'b', 'c'};
    sisr_rd_init(&r, lb, sizeof lb);
    CHECK(sisr_rd_bytes(&r, &hl, 100) == NULL && r.err && hl == 0, "sisr_rd_bytes longer than the buffer: NULL, err");
    unsigned char lb2[4] = {3, 'a', 'b', 'c'};
    sisr_rd_init(&r, lb2, sizeof lb2);
    CHECK(sisr_rd_bytes(&r, &hl, 2) == NULL && r.err, "sisr_rd_bytes above max_len: NULL, err");
    /* err is sticky and further reads stay harmless */
    sisr_rd_init(&r, lb2, 1);
    sisr_rd_le32(&r);
    sisr_rd_u8(&r);
    sisr_rd_varint(&r);
    CHECK(r.err && r.p == r.end, "reads after an error stay at the end, err stays set");
    sisr_buf_free(&b);
    sisr_buf_free(&b); /* twice is harmless */
    CHECK(b.data == NULL && b.len == 0, "sisr_buf_free clears the buffer");
}

/* ------------------------------------------------------------------ container */

static void test_container(void)
{
    FILE *f = tmpfile();
    if (!CHECK(f != NULL, "container: tmpfile")) return;
    const char payload[] = "payload bytes \x00\x01\xff of a section";
    uint64_t pos = SISR_FILE_HEADER_LEN;
    int w1 = sisri_write_file_header(f);
    int w2 = sisri_write_section(f, SISR_SEC_BLOCK, 0, payload, sizeof payload, &pos);
    int w3 = sisri_write_section(f, 0x55, SISR_SECTION_F_OPTIONAL, "", 0, &pos);
    CHECK(w1 == SISR_OK && w2 == SISR_OK && w3 == SISR_OK &&
              pos == SISR_FILE_HEADER_LEN + 2 * SISR_SECTION_OVERHEAD + sizeof payload,
          "container: write header and two sections; pos advances by 16 + payload");
    size_t n;
    unsigned char *img = slurp_stream(f, &n);
    fclose(f);
    CHECK(n == pos && !memcmp(img, SISR_MAGIC, SISR_MAGIC_LEN) && img[8] == SISR_FORMAT_VERSION,
          "container: magic and version at the start");

    FILE *g = stream_of(img, n);
    sisr_buf buf = {0};
    sisr_section s;
    uint64_t rpos = SISR_FILE_HEADER_LEN;
    int r1 = sisri_read_file_header(g);
    int r2 = sisri_read_section(g, &s, &buf, 1 << 20, &rpos);
    int ok2 = r2 == SISR_OK && s.type == SISR_SEC_BLOCK && s.flags == 0 && s.len == sizeof payload &&
              buf.len == sizeof payload && !memcmp(buf.data, payload, sizeof payload);
    int r3 = sisri_read_section(g, &s, &buf, 1 << 20, &rpos);
    int ok3 = r3 == SISR_OK && s.type == 0x55 && s.flags == SISR_SECTION_F_OPTIONAL && s.len == 0;
    int r4 = sisri_read_section(g, &s, &buf, 1 << 20, &rpos);
    CHECK(r1 == SISR_OK && ok2 && ok3 && rpos == n, "container: read back header and sections");
    CHECKF(r4 == SISR_E_TRUNCATED, "container: end of input at a section boundary is TRUNCATED (%d)", r4);
    fclose(g);

    /* every byte of the file header flipped */
    int hdr_ok = 1;
    char first[128] = "";
    for (int i = 0; i < SISR_FILE_HEADER_LEN; i++)
        for (int x = 0; x < 3; x++) {
            static const unsigned char X[3] = {0x55, 0x01, 0xFF};
            img[i] ^= X[x];
            g = stream_of(img, SISR_FILE_HEADER_LEN);
            int rc = sisri_read_file_header(g);
            int want = i < SISR_MAGIC_LEN ? SISR_E_FORMAT : SISR_E_CORRUPT;
            if (rc != want && hdr_ok) {
                hdr_ok = 0;
                snprintf(first, sizeof first, "byte %d ^ 0x%02x: %d (%s)", i, X[x], rc, sisr_error_name(rc));
            }
            fclose(g);
            img[i] ^= X[x];
        }
    CHECKF(hdr_ok, "file header: every byte flip gives FORMAT (magic) or CORRUPT (others)%s%s",
           hdr_ok ? "" : ", not: ", first);

    unsigned char h2[SISR_FILE_HEADER_LEN];
    memcpy(h2, img, sizeof h2);
    h2[8] = 2;
    sisr_put_le32(h2 + 12, sisri_crc32(0, h2, 12));
    g = stream_of(h2, sizeof h2);
    int rc = sisri_read_file_header(g);
    fclose(g);
    CHECKF(rc == SISR_E_UNSUPPORTED, "file header: version 2 with a valid CRC is UNSUPPORTED (%d)", rc);
    for (int i = 9; i < 12; i++) {
        memcpy(h2, img, sizeof h2);
        h2[i] = 1;
        sisr_put_le32(h2 + 12, sisri_crc32(0, h2, 12));
        g = stream_of(h2, sizeof h2);
        rc = sisri_read_file_header(g);
        fclose(g);
        CHECKF(rc == SISR_E_UNSUPPORTED, "file header: byte %d (flags/reserved) = 1 with a valid CRC is UNSUPPORTED (%d)", i, rc);
    }
    int short_ok = 1;
    for (size_t k = 0; k < SISR_FILE_HEADER_LEN; k++) {
        g = stream_of(img, k);
        rc = sisri_read_file_header(g);
        fclose(g);
        int want = k == 0 ? SISR_E_FORMAT : SISR_E_TRUNCATED;
        if (rc != want) short_ok = 0;
    }
    CHECK(short_ok, "file header cut short: empty is FORMAT, a magic prefix is TRUNCATED");
    g = stream_of("BVH\nHIERARCHY", 13);
    rc = sisri_read_file_header(g);
    fclose(g);
    CHECK(rc == SISR_E_FORMAT, "a short non-.sisr file is FORMAT");

    /* every byte of the first section flipped: CORRUPT (a length change, too: header CRC) */
    size_t sec0 = SISR_FILE_HEADER_LEN, sec_len = SISR_SECTION_OVERHEAD + sizeof payload;
    int sec_ok = 1;
    first[0] = 0;
    for (size_t i = sec0; i < sec0 + sec_len; i++) {
        img[i] ^= 0x55;
        g = stream_of(img, n);
        sisri_read_file_header(g);
        rc = sisri_read_section(g, &s, &buf, 1 << 20, NULL);
        if (rc != SISR_E_CORRUPT && sec_ok) {
            sec_ok = 0;
            snprintf(first, sizeof first, "byte %zu: %d (%s)", i - sec0, rc, sisr_error_name(rc));
        }
        fclose(g);
        img[i] ^= 0x55;
    }
    CHECKF(sec_ok, "section: every byte flip is CORRUPT%s%s", sec_ok ? "" : ", not: ", first);
    int trunc_ok = 1;
    for (size_t k = sec0; k < sec0 + sec_len; k++) {
        g = stream_of(img, k);
        sisri_read_file_header(g);
        rc = sisri_read_section(g, &s, &buf, 1 << 20, NULL);
        if (rc != SISR_E_TRUNCATED) trunc_ok = 0;
        fclose(g);
    }
    CHECK(trunc_ok, "section cut at any length is TRUNCATED");
    g = stream_of(img, n);
    sisri_read_file_header(g);
    rc = sisri_read_section(g, &s, &buf, sizeof payload - 1, NULL);
    fclose(g);
    CHECKF(rc == SISR_E_MEMLIMIT, "section above max_len is MEMLIMIT (%d)", rc);

    /* reserved bits with valid CRCs: UNSUPPORTED */
    int res_ok = 1;
    for (int bit = 1; bit < 8; bit++) {
        f = tmpfile();
        sisri_write_section(f, SISR_SEC_BLOCK, 1u << bit, "x", 1, NULL);
        rewind(f);
        rc = sisri_read_section(f, &s, &buf, 1 << 20, NULL);
        if (rc != SISR_E_UNSUPPORTED) res_ok = 0;
        fclose(f);
    }
    unsigned char sh[SISR_SECTION_OVERHEAD + 1];
    f = tmpfile();
    sisri_write_section(f, SISR_SEC_BLOCK, 0, "x", 1, NULL);
    unsigned char *si = slurp_stream(f, &n);
    fclose(f);
    memcpy(sh, si, sizeof sh);
    free(si);
    for (int i = 2; i < 4; i++) {
        unsigned char t[sizeof sh];
        memcpy(t, sh, sizeof t);
        t[i] = 1;
        sisr_put_le32(t + 8, sisri_crc32(0, t, 8));
        g = stream_of(t, sizeof t);
        rc = sisri_read_section(g, &s, &buf, 1 << 20, NULL);
        fclose(g);
        if (rc != SISR_E_UNSUPPORTED) res_ok = 0;
    }
    CHECK(res_ok, "section: a reserved flag bit or reserved byte with valid CRCs is UNSUPPORTED");
    {
        unsigned char t[sizeof sh];
        memcpy(t, sh, sizeof t);
        sisr_put_le32(t + 4, 0x80000001u); /* above SISR_LIMIT_SECTION */
        sisr_put_le32(t + 8, sisri_crc32(0, t, 8));
        g = stream_of(t, sizeof t);
        rc = sisri_read_section(g, &s, &buf, UINT64_MAX, NULL);
        fclose(g);
        CHECKF(rc == SISR_E_CORRUPT, "section length above 2^31 with a valid header CRC is CORRUPT (%d)", rc);
    }
    sisr_buf_free(&buf);
    free(img);
}

/* ------------------------------------------------------------------ public API */

static const char SMALL_BVH[] =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0.00 0.00 0.00\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Chest\n"
    "\t{\n"
    "\t\tOFFSET 0.00 5.00 0.00\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tJOINT Neck\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0.00 4.00 0.00\n"
    "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\t\tEnd Site\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 0.00 2.00 0.00\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT Leg\n"
    "\t{\n"
    "\t\tOFFSET 2.00 0.00 0.00\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0.00 -8.00 0.00\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n";

#define API_FRAMES 40
#define API_CH 15

/* The small clip with API_FRAMES frames (values with angle wraps near +-180). */
static char *make_clip(size_t *len)
{
    size_t cap = sizeof SMALL_BVH + 64 + API_FRAMES * API_CH * 16;
    char *p = xmalloc(cap);
    size_t n = (size_t)snprintf(p, cap, "%sFrames: %d\nFrame Time: 0.0333333\n", SMALL_BVH, API_FRAMES);
    for (int fr = 0; fr < API_FRAMES; fr++) {
        double t = fr / 30.0;
        for (int c = 0; c < API_CH; c++) {
            double v;
            if (c < 3) v = (c == 1 ? 90 : 0) + 3 * sin(t + c);
            else if (c == 4) v = fmod(170 + 40 * t + 180, 360) - 180; /* wraps past 180 */
            else v = 60 * sin((0.7 + 0.1 * c) * t + c) + (c % 4) * 10;
            n += (size_t)snprintf(p + n, cap - n, "%s%.4f", c ? " " : "", v);
        }
        n += (size_t)snprintf(p + n, cap - n, "\n");
    }
    *len = n;
    return p;
}

typedef struct {
    int rc;
    bvh_header h;
    double *v;
    long frames;
} parsed;

static void parse_bvh(const unsigned char *p, size_t n, parsed *out)
{
    memset(out, 0, sizeof *out);
    FILE *f = stream_of(p, n);
    sisr_motion m;
    out->rc = sisr_motion_read(f, "t.bvh", &m, NULL, 0);
    out->h = m.skel;
    out->v = m.values;
    out->frames = (long)m.frames;
    fclose(f);
}

static void parsed_free(parsed *p)
{
    sisri_bvh_header_free(&p->h);
    free(p->v);
}

/* Compresses text with the given parameters; returns the .sisr bytes (NULL on error). */
static unsigned char *compress(const char *text, size_t len, int lossless, double maxe, double maxp,
                               int block, size_t *out_len, int *rc_out)
{
    sisr_cctx *c = sisr_cctx_create();
    if (!c) return NULL;
    int rc = SISR_OK;
    if (lossless) rc = sisr_cctx_set_param(c, SISR_P_LOSSLESS, 1);
    if (!rc && maxe > 0) rc = sisr_cctx_set_param(c, SISR_P_MAX_ERROR, maxe);
    if (!rc && maxp > 0) rc = sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, maxp);
    if (!rc && block) rc = sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, block);
    seq_wr w;
    FILE *in = stream_of(text, len), *out = seq_out ? seq_writer(&w) : tmpfile();
    if (!rc) rc = sisr_compress_stream(c, in, "small.bvh", out);
    if (rc) fprintf(stderr, "compress: %s: %s\n", sisr_error_name(rc), sisr_cctx_message(c));
    unsigned char *p = NULL;
    if (seq_out) {
        fclose(out);
        p = w.p;
        *out_len = w.n;
        if (rc) free(p), p = NULL;
    } else {
        p = rc ? NULL : slurp_stream(out, out_len);
        fclose(out);
    }
    fclose(in);
    sisr_cctx_free(c);
    *rc_out = rc;
    return p;
}

/* Decompresses p[0..n) (whole stream, or frames [first, first+count) when range); NULL out
 * when discard.  An error without a message comes back as 1. */
static int decompress(const unsigned char *p, size_t n, int range, uint64_t first, uint64_t count,
                      int discard, unsigned char **text, size_t *text_len)
{
    sisr_dctx *d = sisr_dctx_create();
    if (!d) return SISR_E_NOMEM;
    FILE *in = seq_in ? seq_reader(p, n) : stream_of(p, n);
    FILE *out = discard ? NULL : tmpfile();
    int rc = range ? sisr_decompress_range(d, in, first, count, out)
                   : sisr_decompress_stream(d, in, out);
    if (text) *text = out && rc == SISR_OK ? slurp_stream(out, text_len) : NULL;
    if (rc != SISR_OK && !sisr_dctx_message(d)[0]) rc = 1; /* an error without a message */
    fclose(in);
    if (out) fclose(out);
    sisr_dctx_free(d);
    return rc;
}

static int kind_of_channel(const bvh_header *h, int c) /* 1 rotation, 0 position, -1 unknown */
{
    for (int i = 0; i < h->nnodes; i++) {
        const bvh_node *nd = &h->nodes[i];
        if (c >= nd->first_channel && c < nd->first_channel + nd->nch)
            return BVH_IS_ROT(nd->ch[c - nd->first_channel]) ? 1 : 0;
    }
    return -1;
}

static int is_damage_code(int rc)
{
    return rc == SISR_E_CORRUPT || rc == SISR_E_TRUNCATED || rc == SISR_E_UNSUPPORTED ||
           rc == SISR_E_FORMAT;
}

/* Every byte flip and every truncation of p must be rejected with a damage code. */
static void damage_sweep(const char *name, const unsigned char *p, size_t n)
{
    unsigned char *q = xmalloc(n);
    size_t tried = 0, bad = 0;
    char first[200] = "";
    for (int discard = 0; discard < 2; discard++)
        for (size_t i = 0; i < n; i++) {
            memcpy(q, p, n);
            q[i] ^= 0x55;
            int rc = decompress(q, n, 0, 0, 0, discard, NULL, NULL);
            tried++;
            if (!is_damage_code(rc)) {
                if (!bad++) snprintf(first, sizeof first, "flip at %zu%s: %d (%s)", i,
                                     discard ? " (out = NULL)" : "", rc, sisr_error_name(rc));
            }
            rc = decompress(p, i, 0, 0, 0, discard, NULL, NULL);
            tried++;
            if (!is_damage_code(rc)) {
                if (!bad++) snprintf(first, sizeof first, "truncation to %zu%s: %d (%s)", i,
                                     discard ? " (out = NULL)" : "", rc, sisr_error_name(rc));
            }
        }
    CHECKF(bad == 0, "sisr_decompress_stream rejects every byte flip and truncation of %s "
           "(%zu bytes, %zu decodes, out = file and NULL; %zu accepted or wrong code%s%s)",
           name, n, tried, bad, bad ? ", first: " : "", first);
    /* sisr_get_info and sisr_decompress_range on the damaged copies: no crash, and an error
     * (when there is one) is a damage code */
    size_t odd = 0;
    for (size_t i = 0; i < n; i++) {
        memcpy(q, p, n);
        q[i] ^= 0x55;
        sisr_dctx *d = sisr_dctx_create();
        FILE *in = seq_in ? seq_reader(q, n) : stream_of(q, n);
        sisr_info info;
        int rc = sisr_get_info(d, in, &info);
        if (rc != SISR_OK && !is_damage_code(rc)) odd++;
        fclose(in);
        sisr_dctx_free(d);
        rc = decompress(q, n, 1, 1, 20, 0, NULL, NULL);
        /* (a range needs a seekable input: PARAM when reading sequentially) */
        if (rc != SISR_OK && !is_damage_code(rc) && !(seq_in && rc == SISR_E_PARAM)) odd++;
    }
    CHECKF(odd == 0, "sisr_get_info / sisr_decompress_range on every byte flip of %s: no crash, "
           "damage codes only (%zu other codes)", name, odd);
    free(q);
}

/* Inserts a section (type, flags, payload) just before the END section (the last
 * SISR_END_SECTION_LEN bytes) of file p. */
static unsigned char *splice_section(const unsigned char *p, size_t n, unsigned type, unsigned flags,
                                     size_t *out_len)
{
    FILE *f = tmpfile();
    sisri_write_section(f, type, flags, "future data", 11, NULL);
    size_t sl;
    unsigned char *sec = slurp_stream(f, &sl);
    fclose(f);
    unsigned char *q = xmalloc(n + sl);
    size_t at = n - SISR_END_SECTION_LEN;
    memcpy(q, p, at);
    memcpy(q + at, sec, sl);
    memcpy(q + at + sl, p + at, SISR_END_SECTION_LEN);
    free(sec);
    *out_len = n + sl;
    return q;
}

static void test_api(void)
{
    CHECK(sisr_version_number() == SISR_VERSION_NUMBER && !strcmp(sisr_version_string(), SISR_VERSION_STRING),
          "version number and string");
    size_t len;
    char *text = make_clip(&len);
    parsed orig;
    parse_bvh((const unsigned char *)text, len, &orig);
    if (!CHECK(orig.rc == SISR_OK && orig.frames == API_FRAMES && orig.h.nchannels == API_CH,
               "api: the inline clip parses (40 frames, 15 channels)"))
        return;

    /* --- lossy */
    const double E = 0.05, P = 0.01;
    size_t zn;
    int rc;
    unsigned char *z = compress(text, len, 0, E, P, 16, &zn, &rc);
    if (!CHECKF(z != NULL, "api: sisr_compress_stream lossy (max error %g, %g) returns OK (%d)", E, P, rc))
        return;
    unsigned char *dec;
    size_t dn;
    rc = decompress(z, zn, 0, 0, 0, 0, &dec, &dn);
    if (!CHECKF(rc == SISR_OK, "api: sisr_decompress_stream lossy returns OK (%d)", rc)) return;
    parsed got;
    parse_bvh(dec, dn, &got);
    int shape = got.rc == SISR_OK && got.frames == API_FRAMES && got.h.nchannels == API_CH &&
                got.h.frames_declared == API_FRAMES && got.h.njoints == orig.h.njoints;
    CHECK(shape, "api: lossy output parses with the same frames, channels, joints and Frames: line");
    if (shape) {
        double worst_r = 0, worst_p = 0;
        int kinds_ok = 1;
        for (long fr = 0; fr < API_FRAMES; fr++)
            for (int c = 0; c < API_CH; c++) {
                double dv = fabs(got.v[fr * API_CH + c] - orig.v[fr * API_CH + c]);
                int k = kind_of_channel(&orig.h, c);
                if (k < 0) kinds_ok = 0;
                if (k == 1 && dv > worst_r) worst_r = dv;
                if (k == 0 && dv > worst_p) worst_p = dv;
            }
        CHECKF(kinds_ok && worst_r <= E && worst_p <= P,
               "api: lossy values within the bounds (rotation %g <= %g deg, position %g <= %g)",
               worst_r, E, worst_p, P);
        CHECK(got.h.skeleton_len == orig.h.skeleton_len &&
                  !memcmp(got.h.prefix + got.h.skeleton_off, orig.h.prefix + orig.h.skeleton_off, orig.h.skeleton_len),
              "api: lossy output keeps the skeleton text");
    }

    sisr_dctx *d = sisr_dctx_create();
    FILE *in = stream_of(z, zn);
    sisr_info info;
    rc = sisr_get_info(d, in, &info);
    fclose(in);
    CHECKF(rc == SISR_OK, "api: sisr_get_info lossy returns OK (%d)", rc);
    if (rc == SISR_OK) {
        CHECKF(info.frames == API_FRAMES && info.channels == API_CH && info.joints == 4 &&
                   info.end_sites == 2,
               "api: info frames %llu channels %u joints %u end sites %u (want 40, 15, 4, 2)",
               (unsigned long long)info.frames, info.channels, info.joints, info.end_sites);
        CHECKF(!info.lossless && info.max_error == E && info.max_pos_error == P,
               "api: info lossy, bounds %g deg %g units (want %g, %g)", info.max_error, info.max_pos_error, E, P);
        CHECKF(info.blocks == 3 && info.format_version == SISR_FORMAT_VERSION,
               "api: info 3 blocks of 16 frames, format version 1 (%u, %u)", info.blocks, info.format_version);
        CHECKF(info.original_size == len && info.compressed_size == zn,
               "api: info sizes %llu -> %llu (want %zu -> %zu)", (unsigned long long)info.original_size,
               (unsigned long long)info.compressed_size, len, zn);
        CHECKF(info.original_name && !strcmp(info.original_name, "small.bvh") && info.frame_time_text &&
                   !strcmp(info.frame_time_text, "0.0333333") && fabs(info.frame_time - 0.0333333) < 1e-12,
               "api: info name '%s', frame time '%s'", info.original_name ? info.original_name : "(null)",
               info.frame_time_text ? info.frame_time_text : "(null)");
    }
    sisr_dctx_free(d);

    /* --- range [2, 5): a complete BVH with 3 frames, the same values as a full decode */
    unsigned char *part;
    size_t pn;
    rc = decompress(z, zn, 1, 2, 3, 0, &part, &pn);
    CHECKF(rc == SISR_OK, "api: sisr_decompress_range [2, 5) returns OK (%d)", rc);
    if (rc == SISR_OK && shape) {
        parsed pr;
        parse_bvh(part, pn, &pr);
        int same = pr.rc == SISR_OK && pr.frames == 3 && pr.h.frames_declared == 3 &&
                   pr.h.nchannels == API_CH &&
                   !memcmp(pr.v, got.v + 2 * API_CH, 3 * API_CH * sizeof(double));
        CHECKF(same, "api: range [2, 5) is a BVH of 3 frames (Frames: %lld, %ld read) = frames 2..4 of a full decode",
               pr.h.frames_declared, pr.frames);
        parsed_free(&pr);
        free(part);
    }
    static const struct { uint64_t first, count, want; } R[] = {
        {14, 4, 4}, {15, 2, 2}, {0, 0, 40}, {38, 0, 2}, {39, 100, 1}, {16, 16, 16}, {0, 1, 1}};
    for (size_t i = 0; i < sizeof R / sizeof R[0]; i++) {
        rc = decompress(z, zn, 1, R[i].first, R[i].count, 0, &part, &pn);
        int ok = rc == SISR_OK;
        parsed pr = {0};
        if (ok) {
            parse_bvh(part, pn, &pr);
            ok = pr.rc == SISR_OK && pr.frames == (long)R[i].want && pr.h.frames_declared == (long long)R[i].want &&
                 (!shape || !memcmp(pr.v, got.v + R[i].first * API_CH, R[i].want * API_CH * sizeof(double)));
            parsed_free(&pr);
            free(part);
        }
        CHECKF(ok, "api: range first %llu count %llu gives %llu frames equal to a full decode (rc %d)",
               (unsigned long long)R[i].first, (unsigned long long)R[i].count,
               (unsigned long long)R[i].want, rc);
    }

    /* --- lossless */
    size_t ln;
    unsigned char *lz = compress(text, len, 1, 0, 0, 16, &ln, &rc);
    CHECKF(lz != NULL, "api: sisr_compress_stream lossless returns OK (%d)", rc);
    if (lz) {
        unsigned char *ldec;
        size_t ldn;
        rc = decompress(lz, ln, 0, 0, 0, 0, &ldec, &ldn);
        CHECK(rc == SISR_OK && ldn == len && !memcmp(ldec, text, len), "api: lossless round trip is byte-exact");
        if (rc == SISR_OK) free(ldec);
        d = sisr_dctx_create();
        in = stream_of(lz, ln);
        rc = sisr_get_info(d, in, &info);
        fclose(in);
        CHECKF(rc == SISR_OK && info.lossless == 1 && info.max_error == 0 && info.max_pos_error == 0 &&
                   info.frames == API_FRAMES && info.channels == API_CH,
               "api: info lossless: flag 1, bounds 0, 40 frames, 15 channels (rc %d)", rc);
        if (rc == SISR_OK)
            CHECKF(info.checksum == sisri_crc32(0, text, len),
                   "api: sisr_info.checksum %08x is the CRC-32 of the BVH text the decoder writes "
                   "(sisr.h; that is %08x, the CRC of the text after the header is %08x)",
                   info.checksum, sisri_crc32(0, text, len),
                   sisri_crc32(0, text + orig.h.prefix_len, len - orig.h.prefix_len));
        sisr_dctx_free(d);
        rc = decompress(lz, ln, 1, 2, 3, 0, &part, &pn);
        parsed pr = {0};
        int ok = rc == SISR_OK;
        if (ok) {
            parse_bvh(part, pn, &pr);
            ok = pr.rc == SISR_OK && pr.frames == 3 && pr.h.frames_declared == 3 &&
                 !memcmp(pr.v, orig.v + 2 * API_CH, 3 * API_CH * sizeof(double));
            parsed_free(&pr);
            free(part);
        }
        CHECKF(ok, "api: lossless range [2, 5): 3 frames with the original values (rc %d)", rc);

        /* an unknown section before END: critical -> UNSUPPORTED, optional -> skipped */
        size_t sn;
        unsigned char *sp = splice_section(lz, ln, 0x40, 0, &sn);
        rc = decompress(sp, sn, 0, 0, 0, 0, NULL, NULL);
        CHECKF(rc == SISR_E_UNSUPPORTED, "api: an unknown critical section (type 0x40) is UNSUPPORTED (%d: %s)",
               rc, sisr_error_name(rc));
        rc = decompress(sp, sn, 0, 0, 0, 1, NULL, NULL);
        CHECKF(rc == SISR_E_UNSUPPORTED, "api: ... also when only testing (out = NULL) (%d)", rc);
        free(sp);
        sp = splice_section(lz, ln, 0x40, SISR_SECTION_F_OPTIONAL, &sn);
        unsigned char *sdec = NULL;
        size_t sdn = 0;
        rc = decompress(sp, sn, 0, 0, 0, 0, &sdec, &sdn);
        CHECKF(rc == SISR_OK && sdn == len && !memcmp(sdec, text, len),
               "api: an unknown optional section is skipped, output unchanged (%d)", rc);
        if (rc == SISR_OK) free(sdec);
        free(sp);
        sp = splice_section(lz, ln, 0x40, 0x02, &sn);
        rc = decompress(sp, sn, 0, 0, 0, 0, NULL, NULL);
        CHECKF(rc == SISR_E_UNSUPPORTED, "api: a section with a reserved flag bit is UNSUPPORTED (%d)", rc);
        free(sp);
        /* trailing garbage after END */
        unsigned char *tg = xmalloc(ln + 1);
        memcpy(tg, lz, ln);
        tg[ln] = 0;
        rc = decompress(tg, ln + 1, 0, 0, 0, 0, NULL, NULL);
        CHECKF(rc == SISR_E_CORRUPT || rc == SISR_E_TRUNCATED, "api: a byte after END is rejected (%d)", rc);
        free(tg);
    }

    /* --- every byte flip and truncation, in-process */
    damage_sweep("the lossy file", z, zn);
    if (lz) damage_sweep("the lossless file", lz, ln);

    /* --- streams that cannot seek: output (no frame count patched) and input (no index) */
    seq_out = 1;
    size_t qn;
    unsigned char *qz = compress(text, len, 0, E, P, 16, &qn, &rc);
    seq_out = 0;
    CHECKF(qz != NULL, "api: lossy compression to a stream that cannot seek returns OK (%d)", rc);
    if (qz && z) {
        static const char *how[4] = {"seekable file from seekable input", "seekable file from sequential input",
                                     "sequential file from seekable input", "sequential file from sequential input"};
        for (int k = 0; k < 4; k++) {
            seq_in = k & 1;
            unsigned char *qd = NULL;
            size_t qdn = 0;
            rc = k < 2 ? decompress(z, zn, 0, 0, 0, 0, &qd, &qdn) : decompress(qz, qn, 0, 0, 0, 0, &qd, &qdn);
            seq_in = 0;
            CHECKF(rc == SISR_OK && qdn == dn && !memcmp(qd, dec, dn),
                   "api: decoding the %s gives the same text (rc %d)", how[k], rc);
            if (rc == SISR_OK) free(qd);
        }
        seq_in = 1;
        rc = decompress(qz, qn, 1, 2, 3, 0, NULL, NULL);
        CHECKF(rc == SISR_E_PARAM, "api: sisr_decompress_range on a stream that cannot seek is SISR_E_PARAM (%d)", rc);
        d = sisr_dctx_create();
        FILE *sq = seq_reader(qz, qn);
        rc = sisr_get_info(d, sq, &info);
        fclose(sq);
        CHECKF(rc == SISR_OK && info.frames == API_FRAMES && info.blocks == 3 && info.compressed_size == qn,
               "api: sisr_get_info on a stream that cannot seek reads it through (rc %d, %llu frames, %llu bytes)",
               rc, (unsigned long long)info.frames, (unsigned long long)info.compressed_size);
        sisr_dctx_free(d);
        damage_sweep("the sequential lossy file, read sequentially", qz, qn);
        if (lz) damage_sweep("the lossless file, read sequentially", lz, ln);
        seq_in = 0;
        damage_sweep("the sequential lossy file", qz, qn);
    }
    free(qz);

    /* --- parameters, error names, NULL safety */
    sisr_cctx *c = sisr_cctx_create();
    int bad_params = sisr_cctx_set_param(c, SISR_P_LEVEL, 0) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_LEVEL, 10) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_LEVEL, 2.5) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_MAX_ERROR, -1) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_MAX_ERROR, NAN) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, -1) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 15) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 65537) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_METHOD, 7) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, (sisr_param)99, 1) == SISR_E_PARAM;
    CHECK(bad_params && sisr_cctx_message(c)[0], "api: invalid parameter values are SISR_E_PARAM, with a message");
    CHECK(sisr_cctx_set_param(c, SISR_P_LEVEL, 9) == SISR_OK && sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 16) == SISR_OK &&
              sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, 0) == SISR_OK,
          "api: valid parameter values are accepted");
    sisr_cctx_free(c);
    int names = 1;
    const char *seen[14];
    for (int code = 0; code >= -13; code--) {
        const char *s = sisr_error_name(code);
        if (!s || !s[0]) names = 0;
        seen[-code] = s;
        for (int k = 0; k < -code && s; k++)
            if (seen[k] && !strcmp(seen[k], s)) names = 0;
    }
    CHECK(names, "sisr_error_name: every code 0..-13 has its own non-empty name");
    CHECK(sisr_error_name(-99) && sisr_error_name(-99)[0] && sisr_error_name(5) && sisr_error_name(5)[0],
          "sisr_error_name of an unknown code is non-empty");
    sisr_cctx_free(NULL);
    sisr_dctx_free(NULL);
    sisri_bvh_reader_free(NULL);
    bvh_header zh;
    memset(&zh, 0, sizeof zh);
    sisri_bvh_header_free(&zh);
    bvh_block_text zt;
    memset(&zt, 0, sizeof zt);
    sisri_bvh_block_text_free(&zt);
    CHECK(sisr_cctx_message(NULL) && sisr_dctx_message(NULL), "NULL-safe frees and messages (no crash)");

    /* a non-.sisr stream and an empty one */
    rc = decompress((const unsigned char *)text, len, 0, 0, 0, 0, NULL, NULL);
    CHECKF(rc == SISR_E_FORMAT, "api: a BVH file given to the decoder is SISR_E_FORMAT (%d)", rc);
    rc = decompress((const unsigned char *)"", 0, 0, 0, 0, 0, NULL, NULL);
    CHECKF(rc == SISR_E_FORMAT || rc == SISR_E_TRUNCATED, "api: an empty stream is rejected (%d)", rc);

    parsed_free(&orig);
    if (shape || got.v) parsed_free(&got);
    free(dec);
    free(z);
    free(lz);
    free(text);
}

int main(void)
{
    test_rc();
    test_intcode();
    test_token();
    test_predict();
    test_bytes();
    test_container();
    test_api();
    return check_done();
}
