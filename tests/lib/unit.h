/*
 * unit.h - what several unit tests of tests/lib share: a deterministic random source, an
 * allocation that exits on failure, a buffer that ends at an inaccessible page (a read past
 * the end faults), and streams over memory, seekable and not (fopencookie: as pipes).
 * Include after defining _GNU_SOURCE.
 */
#ifndef SISR_TESTS_UNIT_H
#define SISR_TESTS_UNIT_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/types.h>
#include <unistd.h>


static uint64_t rng_state __attribute__((unused)) = 0x9E3779B97F4A7C15u;

static inline uint64_t rnd(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}
/* The low n bits set. */
static inline uint64_t mask_bits(int n) { return n >= 64 ? ~(uint64_t)0 : ((uint64_t)1 << n) - 1; }
static inline uint64_t rnd_below(uint64_t n) { return n ? rnd() % n : 0; }
static inline double rnd_unit(void) { return (double)(rnd() >> 11) * (1.0 / 9007199254740992.0); }

static inline void *xmalloc(size_t n)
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

static inline int guarded_copy(guarded *g, const unsigned char *p, size_t n)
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

static inline void guarded_free(guarded *g) { munmap(g->base, g->maplen); }

/* Whole contents of a stream (rewound first). */
static inline unsigned char *slurp_stream(FILE *f, size_t *n)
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

static inline FILE *stream_of(const void *p, size_t n)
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

static inline ssize_t seq_read(void *c, char *buf, size_t size)
{
    seq_rd *r = c;
    size_t k = r->n - r->pos < size ? r->n - r->pos : size;
    memcpy(buf, r->p + r->pos, k);
    r->pos += k;
    return (ssize_t)k;
}

static inline int seq_rd_close(void *c)
{
    free(c);
    return 0;
}

static inline FILE *seq_reader(const unsigned char *p, size_t n)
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

static inline ssize_t seq_write(void *c, const char *buf, size_t size)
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

static inline FILE *seq_writer(seq_wr *w)
{
    memset(w, 0, sizeof *w);
    cookie_io_functions_t io = {NULL, seq_write, NULL, NULL};
    FILE *f = fopencookie(w, "w", io);
    if (!f) exit(2);
    return f;
}

/* When set, compress() writes and decompress() reads through those streams. */
static int seq_out __attribute__((unused)), seq_in __attribute__((unused));


#endif
