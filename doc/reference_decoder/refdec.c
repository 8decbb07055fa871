/*
 * refdec.c - an independent reference decoder for the .sisr format, version 1 (as of sisr 0.7:
 * CLIP flags FK, 5.1 and 5.2, TRANSFORM, 5.1, 5.2, 6.10 and 6.11, and flags2 ZEROS, 5.1 and
 * 6.7, VOCAB, 5.1 and Appendix B, and PLAYBACK, 5.1, 5.2 and 6.12, included).
 *
 * Written from SPEC.md alone (in the manner of zstd's doc/educational_decoder): it shares no
 * code with the sisr library.  "(n.m)" in the comments names the SPEC.md section a piece of
 * code implements.  Clarity over speed: the decoder reads the file section by section, holds
 * one clip's decoded text in memory and writes it only once every check has passed.
 *
 * Build:  cc -std=c11 -O2 -ffp-contract=off refdec.c -o refdec -lzstd -lm
 * Usage:  refdec [-c] [-D DICT]... [--memlimit BYTES] FILE.sisr     plain file -> stdout
 *         refdec [-c] [-D DICT]... --clip PATH FILE.sisr               one clip of an archive
 *         refdec -l FILE.sisr                                          list the clip paths
 * Exit status 0 on success, 1 on any error (the message names the error class of 9).
 */
/* 6.5, 6.8, 6.10, 6.11: "All arithmetic is IEEE binary64 in the order written (no fused multiply-add)".
 * GCC does not contract in ISO C mode (-std=c11 implies -ffp-contract=off), clang obeys the
 * standard pragma; the build line passes -ffp-contract=off as well. */
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

typedef uint8_t u8;
typedef uint16_t u16;
typedef uint32_t u32;
typedef uint64_t u64;
typedef int64_t i64;

/* ======================================================================================
 * Errors (9).  Every failure ends the program: the decoded text is only written at the end,
 * so an error never leaves partial output behind.
 * ==================================================================================== */

static const char *g_file = "-";

#define E_NOTSISR "not a .sisr file"
#define E_CORRUPT "corrupt"
#define E_TRUNC "truncated"
#define E_UNSUP "unsupported"
#define E_MEM "memory limit"
#define E_DICT "dictionary mismatch" /* 5.2: a class SPEC.md 9 does not list */
#define E_USAGE "usage"

static void fail(const char *cls, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "refdec: %s: %s: ", g_file, cls);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(1);
}

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) fail(E_MEM, "out of memory (%zu bytes)", n);
    return p;
}
static void *xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (!p) fail(E_MEM, "out of memory (%zu x %zu bytes)", n, size);
    return p;
}

/* A growable byte buffer for decoded text. */
typedef struct {
    u8 *p;
    size_t n, cap;
} Buf;

static void buf_put(Buf *b, const void *s, size_t len)
{
    if (b->n + len > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + len) cap *= 2;
        u8 *q = realloc(b->p, cap);
        if (!q) fail(E_MEM, "out of memory (%zu bytes of text)", cap);
        b->p = q;
        b->cap = cap;
    }
    if (len) memcpy(b->p + b->n, s, len);
    b->n += len;
}
static void buf_putc(Buf *b, char c) { buf_put(b, &c, 1); }
static void buf_puts(Buf *b, const char *s) { buf_put(b, s, strlen(s)); }

/* ======================================================================================
 * CRC-32 (2): reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF.
 * ==================================================================================== */

static u32 crc_table[256];

static void crc_init(void)
{
    for (u32 i = 0; i < 256; i++) {
        u32 c = i;
        for (int k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[i] = c;
    }
}
/* Running form: crc_update(0, ...) starts a CRC; chain calls to extend it. */
static u32 crc_update(u32 crc, const void *data, size_t len)
{
    const u8 *p = data;
    crc = ~crc;
    while (len--) crc = crc_table[(crc ^ *p++) & 0xFF] ^ (crc >> 8);
    return ~crc;
}
static u32 crc32(const void *data, size_t len) { return crc_update(0, data, len); }

/* ======================================================================================
 * Little-endian fields and varints (2), read from a payload held in memory.  A payload has
 * passed its CRC, so running off its end is corruption, not truncation.
 * ==================================================================================== */

typedef struct {
    const u8 *p, *end;
    const char *what; /* for messages: which payload */
} Rd;

static u32 le32(const u8 *p) { return p[0] | (u32)p[1] << 8 | (u32)p[2] << 16 | (u32)p[3] << 24; }
static u64 le64(const u8 *p) { return le32(p) | (u64)le32(p + 4) << 32; }

static void rd_need(Rd *r, size_t n)
{
    if ((size_t)(r->end - r->p) < n) fail(E_CORRUPT, "%s payload too short", r->what);
}
static u8 rd_u8(Rd *r) { rd_need(r, 1); return *r->p++; }
static u32 rd_u32(Rd *r) { rd_need(r, 4); u32 v = le32(r->p); r->p += 4; return v; }
static u64 rd_u64(Rd *r) { rd_need(r, 8); u64 v = le64(r->p); r->p += 8; return v; }
static double rd_f64(Rd *r)
{
    u64 bits = rd_u64(r);
    double d;
    memcpy(&d, &bits, 8);
    return d;
}
/* varint (2): LEB128, at most 10 bytes, value below 2^64; anything else is corrupt. */
static u64 rd_varint(Rd *r)
{
    u64 v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
        unsigned c = rd_u8(r);
        if (shift == 63 && c > 1) fail(E_CORRUPT, "%s: varint of more than 64 bits", r->what);
        v |= (u64)(c & 0x7F) << shift;
        if (!(c & 0x80)) return v;
    }
    fail(E_CORRUPT, "%s: varint longer than 10 bytes", r->what);
    return 0;
}
/* bytes (2): a varint length, then that many bytes (returned by pointer). */
static const u8 *rd_bytes(Rd *r, size_t *len)
{
    u64 n = rd_varint(r);
    if (n > (u64)(r->end - r->p)) fail(E_CORRUPT, "%s: byte string past the payload", r->what);
    const u8 *s = r->p;
    r->p += n;
    *len = (size_t)n;
    return s;
}
static void rd_done(Rd *r)
{
    /* Assumed (SPEC.md is silent): a payload holds exactly its fields. */
    if (r->p != r->end) fail(E_CORRUPT, "%s payload: %zu unexpected bytes after its fields",
                             r->what, (size_t)(r->end - r->p));
}

/* ======================================================================================
 * The file: header (3) and the sequence of sections (4).
 *
 * The decoder first walks all sections front to back (checking every section header CRC
 * and payload CRC, skipping unknown optional sections without holding them), then checks
 * the layout, then reads the payloads it needs again by offset.
 * ==================================================================================== */

enum {
    T_CLIP = 0x01, T_BLOCK = 0x02, T_CLIP_END = 0x03, T_MODEL_BLOCK = 0x04,
    T_DICTIONARY = 0x05, T_ARCHIVE_INDEX = 0x06, T_END = 0x7F,
    T_SKIPPED = 0x100 /* our mark for an unknown optional section */
};

typedef struct {
    int type;
    u64 off; /* offset of the section header from the start of the file */
    u32 len; /* payload length L; the section takes 16 + L bytes */
} Section;

static FILE *g_in;
static Section *g_sec;
static size_t g_nsec;

static int known_type(int t)
{
    return t == T_CLIP || t == T_BLOCK || t == T_CLIP_END || t == T_MODEL_BLOCK ||
           t == T_DICTIONARY || t == T_ARCHIVE_INDEX || t == T_END;
}

/* Read exactly n bytes at offset off; returns the count read (short at end of file). */
static size_t read_at(u64 off, void *dst, size_t n)
{
    if (fseeko(g_in, (off_t)off, SEEK_SET) != 0) fail(E_TRUNC, "cannot seek to offset %llu",
                                                     (unsigned long long)off);
    size_t got = fread(dst, 1, n, g_in);
    if (got < n && ferror(g_in)) fail(E_TRUNC, "read error: %s", strerror(errno));
    return got;
}

/* 3: magic, header CRC, then version / flags / reserved, in this order. */
static void check_file_header(void)
{
    static const u8 magic[8] = {0x89, 'S', 'I', 'S', 'R', 0x0D, 0x0A, 0x1A};
    u8 h[16];
    size_t got = read_at(0, h, 16);
    if (got < 8 || memcmp(h, magic, 8) != 0) {
        /* a proper, non-empty prefix of the magic is a truncated file (as unsisrz has it),
         * anything else, the empty file included, is not ours */
        if (got > 0 && got < 8 && memcmp(h, magic, got) == 0) fail(E_TRUNC, "file ends in the header");
        fail(E_NOTSISR, "bad magic");
    }
    if (got < 16) fail(E_TRUNC, "file ends in the header");
    if (crc32(h, 12) != le32(h + 12)) fail(E_CORRUPT, "file header CRC mismatch");
    if (h[8] != 1) fail(E_UNSUP, "format version %u (this decoder reads version 1)", h[8]);
    if (h[9] || h[10] || h[11]) fail(E_UNSUP, "reserved bits set in the file header");
}

/* 4: walk every section up to END, checking both CRCs of each. */
static void scan_sections(void)
{
    size_t cap = 0;
    u64 pos = 16;
    static u8 chunk[1 << 16];
    for (;;) {
        u8 h[12];
        if (read_at(pos, h, 12) < 12) fail(E_TRUNC, "file ends before the END section");
        if (crc32(h, 8) != le32(h + 8))
            fail(E_CORRUPT, "section header CRC mismatch at offset %llu", (unsigned long long)pos);
        int type = h[0], flags = h[1];
        u32 len = le32(h + 4);
        if ((flags & 0xFE) || h[2] || h[3])
            fail(E_UNSUP, "reserved bits set in the section at offset %llu", (unsigned long long)pos);
        if (len > 0x80000000u)
            fail(E_CORRUPT, "section length %u above 2^31", len); /* class assumed: see README */
        if (!known_type(type) && !(flags & 1))
            fail(E_UNSUP, "unknown critical section type 0x%02x at offset %llu", type,
                 (unsigned long long)pos);
        /* the payload CRC, read through in chunks: nothing is held (4) */
        u32 crc = 0;
        u64 left = len, at = pos + 12;
        while (left) {
            size_t n = left < sizeof chunk ? (size_t)left : sizeof chunk;
            if (read_at(at, chunk, n) < n) fail(E_TRUNC, "file ends inside a section");
            crc = crc_update(crc, chunk, n);
            at += n;
            left -= n;
        }
        u8 c4[4];
        if (read_at(at, c4, 4) < 4) fail(E_TRUNC, "file ends inside a section");
        if (le32(c4) != crc)
            fail(E_CORRUPT, "payload CRC mismatch in the section at offset %llu", (unsigned long long)pos);
        if (g_nsec == cap) {
            cap = cap ? 2 * cap : 64;
            g_sec = realloc(g_sec, cap * sizeof *g_sec);
            if (!g_sec) fail(E_MEM, "out of memory");
        }
        g_sec[g_nsec++] = (Section){known_type(type) ? type : T_SKIPPED, pos, len};
        pos += 16 + (u64)len;
        if (type == T_END) break;
    }
    /* 4: "bytes after the END section are corruption" */
    u8 extra;
    if (read_at(pos, &extra, 1) != 0) fail(E_CORRUPT, "bytes after the END section");
}

/* Load a known section's payload again, to decode it; checked once more against its CRC in
 * case the file changed since the scan. */
static u8 *load_payload(const Section *s)
{
    u8 *p = xmalloc(s->len), c4[4];
    if (read_at(s->off + 12, p, s->len) < s->len || read_at(s->off + 12 + s->len, c4, 4) < 4)
        fail(E_TRUNC, "file ends inside a section");
    if (crc32(p, s->len) != le32(c4)) fail(E_CORRUPT, "payload CRC mismatch (the file changed?)");
    return p;
}

static const Section *section_at(u64 off)
{
    for (size_t i = 0; i < g_nsec; i++)
        if (g_sec[i].off == off) return &g_sec[i];
    return NULL;
}

/* ======================================================================================
 * Dictionaries (13, 5.5).
 * ==================================================================================== */

typedef struct {
    u32 id;
    int N, L;
    double *b; /* b[i * L + s]: basis i, sample s, the binary32 values made binary64 (13) */
} Dict;

static Dict g_dict[16 + 64]; /* the file's DICTIONARY sections, then the user's -D files */
static int g_ndict;

static size_t put_varint(u8 *p, u64 v)
{
    size_t n = 0;
    while (v >= 0x80) { p[n++] = (u8)(v | 0x80); v >>= 7; }
    p[n++] = (u8)v;
    return n;
}

/* Parse a dictionary image (13).  Errors are reported with class `bad` for "not a valid
 * image" (corrupt for a DICTIONARY section) and unsupported for another version. */
static Dict parse_dict(const u8 *img, size_t len, const char *what)
{
    static const u8 magic[8] = {0x89, 'S', 'I', 'S', 'D', 0x0D, 0x0A, 0x1A};
    Dict d = {0};
    if (len < 16 + 4 || memcmp(img, magic, 8) != 0) fail(E_CORRUPT, "%s: not a dictionary image", what);
    /* 13: "checks the CRC first ... (but a version other than 1 with a bad CRC as unsupported)" */
    if (crc32(img, len - 4) != le32(img + len - 4)) {
        if (img[8] != 1) fail(E_UNSUP, "%s: dictionary version %u", what, img[8]);
        fail(E_CORRUPT, "%s: dictionary CRC mismatch", what);
    }
    if (img[8] != 1) fail(E_UNSUP, "%s: dictionary version %u", what, img[8]);
    if (img[9] || img[10] || img[11]) fail(E_UNSUP, "%s: dictionary flags/reserved not zero", what);
    Rd r = {img + 12, img + len - 4, what};
    u32 id = rd_u32(&r);
    const u8 *id_start = r.p;
    u64 N = rd_varint(&r), L = rd_varint(&r);
    if (N < 1 || N > 64 || L < 2 || L > 1024) fail(E_CORRUPT, "%s: N = %llu, L = %llu out of range",
                                                   what, (unsigned long long)N, (unsigned long long)L);
    rd_need(&r, (size_t)(N * L * 4));
    d.N = (int)N;
    d.L = (int)L;
    d.b = xmalloc((size_t)(N * L) * sizeof(double));
    for (size_t i = 0; i < N * L; i++) {
        u32 bits = le32(r.p + 4 * i);
        float f;
        memcpy(&f, &bits, 4);
        if (!isfinite(f) || fabsf(f) > 1e6f) fail(E_CORRUPT, "%s: basis value out of range", what);
        d.b[i] = (double)f; /* exact */
    }
    r.p += N * L * 4;
    u32 want = crc32(id_start, (size_t)(r.p - id_start));
    if (want == 0) want = 1;
    size_t textlen;
    rd_bytes(&r, &textlen); /* free text */
    rd_done(&r);
    if (id != want) fail(E_CORRUPT, "%s: stored ID %08x is not the ID of the bases (%08x)", what, id, want);
    d.id = id;
    return d;
}

/* A dictionary given with -D: a .sisd file, or (an aid for testing, not in SPEC.md) the
 * dictionary.csv that `sisrz --explain=DIR` writes: "basis,sample,value" rows, basis-major,
 * values printed with 9 significant digits (enough to give the binary32 back exactly).  The
 * CSV has no ID: it is computed as 13 says, so the caller can compare it with the file's. */
static Dict load_dict_csv(FILE *f, const char *name)
{
    char line[256];
    size_t cap = 1024, n = 0;
    float *v = xmalloc(cap * sizeof *v);
    long maxb = -1, maxs = -1;
    if (!fgets(line, sizeof line, f)) fail(E_CORRUPT, "%s: empty", name);
    while (fgets(line, sizeof line, f)) {
        long bi, si;
        char *e;
        bi = strtol(line, &e, 10);
        if (*e != ',') fail(E_CORRUPT, "%s: bad row", name);
        si = strtol(e + 1, &e, 10);
        if (*e != ',') fail(E_CORRUPT, "%s: bad row", name);
        float val = strtof(e + 1, NULL);
        if (n == cap) v = realloc(v, (cap *= 2) * sizeof *v);
        if (!v) fail(E_MEM, "out of memory");
        if (bi > maxb) maxb = bi;
        if (si > maxs) maxs = si;
        v[n++] = val;
    }
    long N = maxb + 1, L = maxs + 1;
    if (N < 1 || N > 64 || L < 2 || L > 1024 || (size_t)(N * L) != n) fail(E_CORRUPT, "%s: not N x L rows", name);
    /* build the image of 13 and parse it like any other */
    size_t len = 12 + 4 + 20 + n * 4 + 1 + 4;
    u8 *img = xcalloc(1, len), *p = img;
    memcpy(p, "\x89SISD\r\n\x1a\x01\0\0\0", 12);
    p += 16;
    u8 *ids = p;
    p += put_varint(p, (u64)N);
    p += put_varint(p, (u64)L);
    for (size_t i = 0; i < n; i++) { memcpy(p, &v[i], 4); p += 4; } /* little-endian host assumed */
    u32 id = crc32(ids, (size_t)(p - ids));
    if (id == 0) id = 1;
    memcpy(img + 12, &id, 4);
    *p++ = 0; /* empty free text */
    u32 c = crc32(img, (size_t)(p - img));
    memcpy(p, &c, 4);
    p += 4;
    Dict d = parse_dict(img, (size_t)(p - img), name);
    free(img);
    free(v);
    return d;
}

static void load_dict_file(const char *name)
{
    FILE *f = fopen(name, "rb");
    if (!f) fail(E_USAGE, "cannot open dictionary %s: %s", name, strerror(errno));
    u8 head[8] = {0};
    size_t got = fread(head, 1, 8, f);
    rewind(f);
    if (got >= 5 && memcmp(head, "basis", 5) == 0) {
        g_dict[g_ndict++] = load_dict_csv(f, name);
    } else {
        Buf b = {0};
        u8 chunk[65536];
        size_t n;
        while ((n = fread(chunk, 1, sizeof chunk, f)) > 0) buf_put(&b, chunk, n);
        g_dict[g_ndict++] = parse_dict(b.p, b.n, name);
        free(b.p);
    }
    fclose(f);
}

static const Dict *find_dict(u32 id)
{
    for (int i = 0; i < g_ndict; i++) /* the file's own come first (5.5) */
        if (g_dict[i].id == id) return &g_dict[i];
    return NULL;
}

/* ======================================================================================
 * CLIP (5.1).
 * ==================================================================================== */

enum { F_LOSSLESS = 1, F_CRLF = 2, F_FRAMES_EXACT = 4, F_PREFIX_REF = 8, F_CR = 16, F_FK = 32,
       F_TRANSFORM = 64, F_FLAGS2 = 128 };
enum { F2_ZEROS = 1, F2_VOCAB = 2, F2_PLAYBACK = 4 }; /* flags2 (PLAYBACK: since sisr 0.7) */
enum { ROLE_POS = 0, ROLE_LONE = 1, ROLE_FIRST = 2, ROLE_MIDDLE = 3, ROLE_LAST = 4 };

typedef struct {
    int is_triple;
    int ch[3]; /* the channels of the unit, first/middle/last (6.4) */
} Unit;

typedef struct {
    u64 off; /* of the CLIP section */
    u64 frames;
    int flags, flags2, method;
    u32 block_frames;
    u32 dict_id;
    const u8 *name; size_t name_len;
    const u8 *ftime; size_t ftime_len;
    u64 joints, end_sites;
    double max_error, max_pos_error;
    double max_fk_error, cm_per_unit; int unit_given; /* only with FK (5.1): the units byte */
    u32 C;
    int K; /* at most 4 without FK, 255 with FK */
    int out_decimals[255];
    double bound[255], step[255];
    double largest[255]; /* with FK: the largest step of the class (5.1); without, the step */
    u8 *kind, *role, *cls; /* per channel */
    Unit *units; int nunits;
    u64 P, skel_off, skel_len, ref_off;
    const u8 *zprefix; size_t zprefix_len;
    u8 *payload; /* owns name, ftime, zprefix */
} Clip;

/* 5.1: the frame-time text: "0-9 + - . e E" only, parsing whole as a finite binary64. */
static void check_frame_time(const u8 *s, size_t len)
{
    /* the length bound is not in SPEC.md: unsisrz refuses more than 1024 bytes (README) */
    if (len == 0 || len > 1024) fail(E_CORRUPT, "frame-time text empty or longer than 1024 bytes");
    char buf[1025];
    for (size_t i = 0; i < len; i++) {
        if (!strchr("0123456789+-.eE", s[i]) || s[i] == 0) fail(E_CORRUPT, "frame-time text is not a number");
        buf[i] = (char)s[i];
    }
    buf[len] = 0;
    char *e;
    double v = strtod(buf, &e);
    if (e != buf + len || !isfinite(v)) fail(E_CORRUPT, "frame-time text is not a number");
}

/* 5.2: F(q) = 2^(q/8) as ldexp(T[q - 8 floor(q / 8)], floor(q / 8)), T[r] = 2^(r/8) rounded to
 * nearest, written as SPEC.md writes them.  F gives the FK classes' bounds (5.1) and the
 * blocks' step scales (5.2). */
static const double FK_T[8] = {0x1p+0, 0x1.172b83c7d517bp+0, 0x1.306fe0a31b715p+0, 0x1.4bfdad5362a27p+0,
                               0x1.6a09e667f3bcdp+0, 0x1.8ace5422aa0dbp+0, 0x1.ae89f995ad3adp+0,
                               0x1.d5818dcfba487p+0};
static double fk_F(int q)
{
    int e = q >= 0 ? q / 8 : -((7 - q) / 8); /* floor(q / 8): C's / truncates toward zero */
    return ldexp(FK_T[q - 8 * e], e);
}

/* 5.1: one channel record (kind, role, class), and the checks on roles and classes: roles
 * 1..4 on rotation kinds only, every triple 2, 3, 4 in order (role 0 or 1 channels may stand
 * between), every class index below K.  `open` is the unit of the triple being read, `expect`
 * the role it needs next. */
static void add_channel(Clip *c, u32 i, int kind, int role, int cls, int *open, int *expect)
{
    if (kind > 5) fail(E_CORRUPT, "channel %u: kind %d", i, kind);
    if (role > 4) fail(E_CORRUPT, "channel %u: role %d", i, role);
    if (cls >= c->K) fail(E_CORRUPT, "channel %u: class %d not below K = %d", i, cls, c->K);
    if (role >= 1 && kind < 3) fail(E_CORRUPT, "channel %u: angle role on a position kind", i);
    c->kind[i] = (u8)kind;
    c->role[i] = (u8)role;
    c->cls[i] = (u8)cls;
    if (role == ROLE_LONE) {
        c->units[c->nunits++] = (Unit){0, {(int)i, -1, -1}};
    } else if (role == ROLE_FIRST) {
        if (*open >= 0) fail(E_CORRUPT, "channel %u: a triple opened before the last one ended", i);
        *open = c->nunits++;
        c->units[*open] = (Unit){1, {(int)i, -1, -1}};
        *expect = ROLE_MIDDLE;
    } else if (role == ROLE_MIDDLE || role == ROLE_LAST) {
        if (*open < 0 || role != *expect) fail(E_CORRUPT, "channel %u: role %d out of order", i, role);
        c->units[*open].ch[role - ROLE_FIRST] = (int)i;
        if (role == ROLE_LAST) *open = -1;
        else *expect = ROLE_LAST;
    }
}

/* 5.1, with FK: the channel table, a zstd frame whose content size is present and equals L.
 * "one zstd frame": read, as for the prefix, as exactly one frame with nothing after it. */
static u8 *decompress_table(const u8 *z, size_t zlen, u64 L)
{
    unsigned long long cs = ZSTD_getFrameContentSize(z, zlen);
    if (cs == ZSTD_CONTENTSIZE_ERROR) fail(E_CORRUPT, "FK channel table is not a zstd frame");
    if (cs == ZSTD_CONTENTSIZE_UNKNOWN || cs != L) fail(E_CORRUPT, "FK channel table: frame content size is not L");
    size_t fs = ZSTD_findFrameCompressedSize(z, zlen);
    if (ZSTD_isError(fs) || fs != zlen) fail(E_CORRUPT, "FK channel table is not exactly one zstd frame");
    u8 *out = xmalloc((size_t)L);
    size_t n = ZSTD_decompress(out, (size_t)L, z, zlen);
    if (ZSTD_isError(n) || n != L) fail(E_CORRUPT, "FK channel table does not decompress (%s)",
                                        ZSTD_isError(n) ? ZSTD_getErrorName(n) : "wrong size");
    return out;
}

/* 5.1, with FK: K (1..255) classes of (u8 d, i16 k, i16 m), then C records of (u8 kind | role
 * << 3, u8 class), L = 1 + 5 K + 2 C.  A class's bound b = F(k), its step 2 (b - 10^-d) and its
 * largest step 2 (F(m) - 10^-d), binary64 in that order, 10^-d the quotient 1 / 10^d. */
static void parse_fk_table(Clip *c, const u8 *t, u64 L, int *open, int *expect)
{
    static const double p10[10] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    c->K = t[0]; /* L >= 1: checked by the caller */
    if (c->K < 1) fail(E_CORRUPT, "FK channel table: K = 0 (1..255)");
    if (L != 1 + 5 * (u64)c->K + 2 * (u64)c->C)
        fail(E_CORRUPT, "FK channel table: L = %llu, not 1 + 5 K + 2 C = %llu", (unsigned long long)L,
             (unsigned long long)(1 + 5 * (u64)c->K + 2 * (u64)c->C));
    const u8 *p = t + 1;
    for (int j = 0; j < c->K; j++, p += 5) {
        int d = p[0];
        int k = (int16_t)(u16)(p[1] | p[2] << 8), m = (int16_t)(u16)(p[3] | p[4] << 8);
        if (d > 9) fail(E_CORRUPT, "FK class %d: %d decimals", j, d);
        if (!(-320 <= k && k <= m && m <= 320)) fail(E_CORRUPT, "FK class %d: k = %d, m = %d (-320 <= k <= m <= 320)", j, k, m);
        double tenth = 1.0 / p10[d]; /* 10^-d */
        double b = fk_F(k), fm = fk_F(m);
        if (!(b > tenth)) fail(E_CORRUPT, "FK class %d: bound F(%d) = %g does not exceed 10^-%d", j, k, b, d);
        if (!(fm < 5e8)) fail(E_CORRUPT, "FK class %d: F(%d) = %g not below 5e8", j, m, fm);
        c->out_decimals[j] = d;
        c->bound[j] = b;
        c->step[j] = 2 * (b - tenth);
        c->largest[j] = 2 * (fm - tenth);
    }
    for (u32 i = 0; i < c->C; i++, p += 2) {
        if (p[0] & 0xC0) fail(E_CORRUPT, "FK channel %u: bits 6..7 of the record set", i);
        add_channel(c, i, p[0] & 7, (p[0] >> 3) & 7, p[1], open, expect);
    }
}

static void parse_clip(const Section *s, Clip *c)
{
    memset(c, 0, sizeof *c);
    c->off = s->off;
    c->payload = load_payload(s);
    Rd r = {c->payload, c->payload + s->len, "CLIP"};
    c->frames = rd_u64(&r);
    c->flags = rd_u8(&r);
    if ((c->flags & F_CRLF) && (c->flags & F_CR)) fail(E_CORRUPT, "CLIP flags CRLF and CR both set");
    if ((c->flags & F_FK) && (c->flags & F_LOSSLESS)) fail(E_CORRUPT, "CLIP flags FK and LOSSLESS both set");
    /* 5.1: TRANSFORM with LOSSLESS is corrupt (TRANSFORM with FK is allowed since sisr 0.5:
     * its blocks' steps are the scaled ones, 5.2) */
    if ((c->flags & F_TRANSFORM) && (c->flags & F_LOSSLESS))
        fail(E_CORRUPT, "CLIP flags TRANSFORM and LOSSLESS both set");
    if (c->flags & F_FLAGS2) { /* sisr 0.6: the second flags byte */
        c->flags2 = rd_u8(&r);
        if (c->flags2 == 0) fail(E_UNSUP, "CLIP flags2: FLAGS2 with no flag in it");
        if (c->flags2 & ~(F2_ZEROS | F2_VOCAB | F2_PLAYBACK))
            fail(E_UNSUP, "CLIP flags2: reserved bits set (0x%02x)", c->flags2);
        if ((c->flags2 & F2_ZEROS) && !(c->flags & F_LOSSLESS))
            fail(E_UNSUP, "CLIP flags2: ZEROS in a lossy clip");
        /* 5.1: PLAYBACK in a lossless clip or with TRANSFORM is unsupported */
        if ((c->flags2 & F2_PLAYBACK) && (c->flags & F_LOSSLESS))
            fail(E_UNSUP, "CLIP flags2: PLAYBACK in a lossless clip");
        if ((c->flags2 & F2_PLAYBACK) && (c->flags & F_TRANSFORM))
            fail(E_UNSUP, "CLIP flags2: PLAYBACK with flag TRANSFORM");
    }
    c->method = rd_u8(&r);
    if (c->method > 2) fail(E_UNSUP, "CLIP method %d", c->method);
    /* 5.1: PLAYBACK with a method other than 1 is unsupported.  The last rule of flags2 needs
     * the method, the field after it, so it is checked as soon as that byte is read (before
     * the dictionary ID rule of the method, which is corrupt). */
    if ((c->flags2 & F2_PLAYBACK) && c->method != 1)
        fail(E_UNSUP, "CLIP flags2: PLAYBACK with method %d (1 only)", c->method);
    u64 bf = rd_varint(&r);
    if (bf < 1 || bf > 65536) fail(E_CORRUPT, "block_frames %llu out of 1..65536", (unsigned long long)bf);
    c->block_frames = (u32)bf;
    c->dict_id = rd_u32(&r);
    if (!(c->flags & F_LOSSLESS) && c->method != 1 && c->dict_id == 0)
        fail(E_CORRUPT, "lossy clip of method %d names no dictionary", c->method);
    if (c->method == 1 && c->dict_id != 0) fail(E_CORRUPT, "predictive clip names a dictionary");
    c->name = rd_bytes(&r, &c->name_len);
    if (c->name_len > 4096) fail(E_CORRUPT, "name longer than 4096 bytes"); /* 8 */
    c->ftime = rd_bytes(&r, &c->ftime_len);
    check_frame_time(c->ftime, c->ftime_len);
    c->joints = rd_varint(&r);
    c->end_sites = rd_varint(&r);
    /* 8 says "joints + end sites: 16384"; unsisrz bounds each of the two by 16384 (README) */
    if (c->joints > 16384 || c->end_sites > 16384) fail(E_CORRUPT, "more than 16384 joints or end sites");
    c->max_error = rd_f64(&r);
    c->max_pos_error = rd_f64(&r);
    if (c->flags & F_TRANSFORM) { /* 5.1: the mean error aimed at (informative) */
        double me = rd_f64(&r);
        if (!(isfinite(me) && me > 0)) fail(E_CORRUPT, "mean_error %g is not finite and > 0", me);
    }
    if (c->flags & F_FK) { /* 5.1: the FK fields */
        c->max_fk_error = rd_f64(&r);
        c->cm_per_unit = rd_f64(&r);
        c->unit_given = rd_u8(&r);
        if (!(isfinite(c->max_fk_error) && c->max_fk_error > 0))
            fail(E_CORRUPT, "max_fk_error %g is not finite and > 0", c->max_fk_error);
        if (!(isfinite(c->cm_per_unit) && c->cm_per_unit > 0))
            fail(E_CORRUPT, "cm_per_unit %g is not finite and > 0", c->cm_per_unit);
        if (c->unit_given > 1) fail(E_CORRUPT, "FK units byte %d (0 or 1, others corrupt)", c->unit_given);
    }
    u64 C = rd_varint(&r);
    if (C > 65536) fail(E_CORRUPT, "%llu channels (at most 65536)", (unsigned long long)C);
    c->C = (u32)C;
    c->kind = xmalloc(C + 1);
    c->role = xmalloc(C + 1);
    c->cls = xmalloc(C + 1);
    c->units = xmalloc((C + 1) * sizeof(Unit));
    int open = -1, expect = 0; /* the unit of the triple being read, the role it expects next */
    if (c->flags & F_FK) {
        /* 5.1: varint L, then the channel table as a zstd frame (a bytes field).  L is bounded
         * by 1 + 5 * 255 + 2 C before anything is allocated for it. */
        u64 L = rd_varint(&r);
        size_t zlen;
        const u8 *z = rd_bytes(&r, &zlen);
        if (L < 1 || L > 1 + 5 * 255 + 2 * C)
            fail(E_CORRUPT, "FK channel table length %llu (1 + 5 K + 2 C, K 1..255)", (unsigned long long)L);
        u8 *table = decompress_table(z, zlen, L);
        parse_fk_table(c, table, L, &open, &expect);
        free(table);
    } else {
        c->K = rd_u8(&r);
        if (c->K > 4) fail(E_CORRUPT, "%d bound classes (at most 4)", c->K);
        for (int k = 0; k < c->K; k++) {
            c->out_decimals[k] = rd_u8(&r);
            c->bound[k] = rd_f64(&r);
            c->step[k] = rd_f64(&r);
            c->largest[k] = c->step[k];
            if (c->out_decimals[k] > 9) fail(E_CORRUPT, "class %d: %d decimals", k, c->out_decimals[k]);
            if (!(c->flags & F_LOSSLESS) && !(c->step[k] > 0 && c->step[k] < 1e9))
                fail(E_CORRUPT, "class %d: step %g out of (0, 1e9)", k, c->step[k]);
        }
        /* channel records: bits 0..2 kind, 3..5 role, 6..7 class */
        for (u32 i = 0; i < C; i++) {
            u8 rec = rd_u8(&r);
            add_channel(c, (u32)i, rec & 7, (rec >> 3) & 7, rec >> 6, &open, &expect);
        }
    }
    if (open >= 0) fail(E_CORRUPT, "a triple is left unfinished");
    c->P = rd_varint(&r);
    c->skel_off = rd_varint(&r);
    c->skel_len = rd_varint(&r);
    if (c->P > ((u64)64 << 20)) /* 8; the class is that of unsisrz */
        fail(E_CORRUPT, "prefix of %llu bytes (limit 64 MiB)", (unsigned long long)c->P);
    if (c->skel_off > c->P || c->skel_len > c->P - c->skel_off)
        fail(E_CORRUPT, "skeleton outside the prefix");
    if (c->flags & F_PREFIX_REF) c->ref_off = rd_varint(&r);
    c->zprefix = rd_bytes(&r, &c->zprefix_len);
    rd_done(&r);
}

static void clip_free(Clip *c)
{
    free(c->payload);
    free(c->kind);
    free(c->role);
    free(c->cls);
    free(c->units);
}

/* Appendix B: the skeleton vocabulary V, built as the appendix words it. */
static const char *const VOCAB_NAMES =
    "Hips Spine Spine1 Spine2 Spine3 Chest UpperChest Neck Neck1 Head HeadTop_End HeadEnd\n"
    "LeftShoulder LeftArm LeftForeArm LeftHand LeftUpLeg LeftLeg LeftFoot LeftToeBase LeftToe_End\n"
    "RightShoulder RightArm RightForeArm RightHand RightUpLeg RightLeg RightFoot RightToeBase\n"
    "RightToe_End LeftHandThumb1 LeftHandThumb2 LeftHandThumb3 LeftHandIndex1 LeftHandIndex2\n"
    "LeftHandIndex3 LeftHandMiddle1 LeftHandMiddle2 LeftHandMiddle3 LeftHandRing1 LeftHandRing2\n"
    "LeftHandRing3 LeftHandPinky1 LeftHandPinky2 LeftHandPinky3 RightHandThumb1 RightHandThumb2\n"
    "RightHandThumb3 RightHandIndex1 RightHandIndex2 RightHandIndex3 RightHandMiddle1\n"
    "RightHandMiddle2 RightHandMiddle3 RightHandRing1 RightHandRing2 RightHandRing3\n"
    "RightHandPinky1 RightHandPinky2 RightHandPinky3 LHipJoint RHipJoint LowerBack LeftFingerBase\n"
    "RightFingerBase LThumb RThumb hip abdomen chest neck head leftEye rightEye lCollar lShldr\n"
    "lForeArm lHand rCollar rShldr rForeArm rHand lButtock lThigh lShin lFoot rButtock rThigh\n"
    "rShin rFoot lThumb1 lThumb2 lThumb3 lIndex1 lIndex2 lIndex3 lMid1 lMid2 lMid3 lRing1 lRing2\n"
    "lRing3 lPinky1 lPinky2 lPinky3 rThumb1 rThumb2 rThumb3 rIndex1 rIndex2 rIndex3 rMid1 rMid2\n"
    "rMid3 rRing1 rRing2 rRing3 rPinky1 rPinky2 rPinky3 pelvis spine_01 spine_02 spine_03 neck_01\n"
    "head clavicle_l upperarm_l lowerarm_l hand_l thigh_l calf_l foot_l ball_l clavicle_r\n"
    "upperarm_r lowerarm_r hand_r thigh_r calf_r foot_r ball_r Root joint_Root Pelvis Waist\n"
    "UpperLeg_L LowerLeg_L Foot_L Toes_L Shoulder_L UpperArm_L LowerArm_L Hand_L UpperLeg_R\n"
    "LowerLeg_R Foot_R Toes_R Shoulder_R UpperArm_R LowerArm_R Hand_R SpineBase SpineMid\n"
    "SpineShoulder ShoulderLeft ElbowLeft WristLeft HandLeft HipLeft KneeLeft AnkleLeft FootLeft\n"
    "ShoulderRight ElbowRight WristRight HandRight HipRight KneeRight AnkleRight FootRight\n"
    "LeftHip LeftKnee LeftAnkle LeftToe LeftCollar LeftElbow LeftWrist RightHip RightKnee\n"
    "RightAnkle RightToe RightCollar RightElbow RightWrist Bip01 Bip01_Pelvis Bip01_Spine\n"
    "Bip01_Spine1 Bip01_Neck Bip01_Head Bip01_L_Thigh Bip01_L_Calf Bip01_L_Foot Bip01_L_Toe0\n"
    "Bip01_L_Clavicle Bip01_L_UpperArm Bip01_L_Forearm Bip01_L_Hand Bip01_R_Thigh Bip01_R_Calf\n"
    "Bip01_R_Foot Bip01_R_Toe0 Bip01_R_Clavicle Bip01_R_UpperArm Bip01_R_Forearm Bip01_R_Hand\n"
    "CC_Base_BoneRoot CC_Base_Hip CC_Base_Pelvis CC_Base_Waist CC_Base_Spine01 CC_Base_Spine02\n"
    "CC_Base_NeckTwist01 CC_Base_NeckTwist02 CC_Base_Head CC_Base_L_Thigh CC_Base_L_Calf\n"
    "CC_Base_L_Foot CC_Base_L_ToeBase CC_Base_L_Clavicle CC_Base_L_Upperarm CC_Base_L_Forearm\n"
    "CC_Base_L_Hand CC_Base_R_Thigh CC_Base_R_Calf CC_Base_R_Foot CC_Base_R_ToeBase\n"
    "CC_Base_R_Clavicle CC_Base_R_Upperarm CC_Base_R_Forearm CC_Base_R_Hand mixamorig:Hips\n"
    "mixamorig:Spine mixamorig:LeftUpLeg mixamorig:RightUpLeg\n";

static void vocab_line(Buf *b, const char *unit, int times, const char *text)
{
    for (int k = 0; k < times; k++) buf_puts(b, unit);
    buf_puts(b, text);
    buf_putc(b, '\n');
}

static void build_vocab(Buf *v)
{
    static const char *const units[3] = {"    ", "  ", "\t"};
    for (int u = 0; u < 3; u++)
        for (int d = 8; d >= 0; d--) { /* 1. I = U x d, J = U x (d + 1) */
            vocab_line(v, units[u], d, "JOINT ");
            vocab_line(v, units[u], d, "{");
            vocab_line(v, units[u], d + 1, "OFFSET 0.000000 0.000000 0.000000");
            vocab_line(v, units[u], d + 1, "CHANNELS 3 Zrotation Xrotation Yrotation");
            vocab_line(v, units[u], d + 1, "CHANNELS 3 Zrotation Yrotation Xrotation");
            vocab_line(v, units[u], d + 1, "CHANNELS 3 Xrotation Yrotation Zrotation");
            vocab_line(v, units[u], d + 1, "CHANNELS 3 Yrotation Xrotation Zrotation");
            vocab_line(v, units[u], d + 1, "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
            vocab_line(v, units[u], d + 1, "End Site");
            vocab_line(v, units[u], d + 1, "{");
            vocab_line(v, units[u], d + 2, "OFFSET 0.000000 0.000000 0.000000");
            vocab_line(v, units[u], d + 1, "}");
            vocab_line(v, units[u], d, "}");
        }
    vocab_line(v, "", 0, "HIERARCHY"); /* 2. */
    vocab_line(v, "", 0, "ROOT Hips");
    vocab_line(v, "", 0, "{");
    vocab_line(v, "\t", 1, "OFFSET 0.000000 0.000000 0.000000");
    vocab_line(v, "\t", 1, "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
    for (const char *p = VOCAB_NAMES; *p;) { /* 3. */
        size_t n = strcspn(p, " \n");
        buf_puts(v, "JOINT ");
        buf_put(v, p, n);
        buf_putc(v, '\n');
        p += n;
        while (*p == ' ' || *p == '\n') p++;
    }
    vocab_line(v, "", 0, "}"); /* 4. */
    vocab_line(v, "", 0, "MOTION");
    vocab_line(v, "", 0, "Frames: 0");
    vocab_line(v, "", 0, "Frame Time: 0.0083333");
}

/* 5.1, 14.4: the prefix, one zstd frame of content size P, possibly against another CLIP's
 * (ref, ref_len), with the vocabulary in front of that under VOCAB. */
static u8 *decompress_prefix(const Clip *c, const u8 *ref, size_t ref_len)
{
    Buf d = {0};
    if (c->flags2 & F2_VOCAB) build_vocab(&d);
    if (ref) buf_put(&d, ref, ref_len);
    const u8 *dict = d.n ? (const u8 *)d.p : NULL;
    size_t dict_len = d.n;
    unsigned long long cs = ZSTD_getFrameContentSize(c->zprefix, c->zprefix_len);
    if (cs == ZSTD_CONTENTSIZE_ERROR) fail(E_CORRUPT, "prefix is not a zstd frame");
    if (cs == ZSTD_CONTENTSIZE_UNKNOWN || cs != c->P) fail(E_CORRUPT, "prefix frame content size is not P");
    size_t fs = ZSTD_findFrameCompressedSize(c->zprefix, c->zprefix_len);
    if (ZSTD_isError(fs) || fs != c->zprefix_len) fail(E_CORRUPT, "prefix is not exactly one zstd frame");
    u8 *out = xmalloc((size_t)c->P);
    ZSTD_DCtx *z = ZSTD_createDCtx();
    if (!z) fail(E_MEM, "out of memory");
    /* "the referenced prefix as raw content" (14.4): refPrefix always reads it as raw content */
    if (dict && ZSTD_isError(ZSTD_DCtx_refPrefix(z, dict, dict_len))) fail(E_CORRUPT, "zstd dictionary");
    size_t n = ZSTD_decompressDCtx(z, out, (size_t)c->P, c->zprefix, c->zprefix_len);
    ZSTD_freeDCtx(z);
    free(d.p);
    if (ZSTD_isError(n) || n != c->P) fail(E_CORRUPT, "prefix does not decompress (%s)",
                                           ZSTD_isError(n) ? ZSTD_getErrorName(n) : "wrong size");
    return out;
}

/* 8: the memory a block of n frames needs, checked before allocating. */
static u64 g_memlimit = (u64)512 << 20;
static void check_memory(const Clip *c, u64 n, const char *when)
{
    u64 need = 96 * ((u64)c->C + 1) * n + c->P;
    if (need > g_memlimit)
        fail(E_MEM, "%s needs about %llu bytes (limit %llu)", when, (unsigned long long)need,
             (unsigned long long)g_memlimit);
}

/* ======================================================================================
 * The range coder (6.1).
 * ==================================================================================== */

typedef struct {
    const u8 *p, *end;
    u32 range, code;
} RC;

typedef struct {
    u16 fast, slow;
} Prob;

static u8 rc_next_byte(RC *rc)
{
    /* 6.1: "Reading past the data yields zero bytes and marks the block corrupt".  The block
     * being corrupt either way, we stop at once. */
    if (rc->p >= rc->end) fail(E_CORRUPT, "block: the range coder reads past its data");
    return *rc->p++;
}

static void rc_init(RC *rc, const u8 *p, const u8 *end)
{
    rc->p = p;
    rc->end = end;
    rc->range = 0xFFFFFFFFu;
    rc->code = 0;
    for (int i = 0; i < 5; i++) rc->code = (rc->code << 8) | rc_next_byte(rc);
}

static void prob_init(Prob *p, size_t n)
{
    for (size_t i = 0; i < n; i++) p[i].fast = p[i].slow = 16384;
}

static int decode_bit(RC *rc, Prob *prob)
{
    u32 p0 = ((u32)prob->fast + prob->slow) >> 1;
    u32 bound = (rc->range >> 15) * p0;
    int bit;
    if (rc->code < bound) {
        rc->range = bound;
        bit = 0;
        prob->fast += (32768 - prob->fast) >> 4;
        prob->slow += (32768 - prob->slow) >> 7;
    } else {
        rc->code -= bound;
        rc->range -= bound;
        bit = 1;
        prob->fast -= prob->fast >> 4;
        prob->slow -= prob->slow >> 7;
    }
    while (rc->range < (1u << 24)) {
        rc->range <<= 8;
        rc->code = (rc->code << 8) | rc_next_byte(rc);
    }
    return bit;
}

static u64 decode_direct(RC *rc, int nbits)
{
    u64 v = 0;
    while (nbits--) {
        rc->range >>= 1;
        int bit = rc->code >= rc->range;
        if (bit) rc->code -= rc->range;
        v = (v << 1) | (u64)bit;
        if (rc->range < (1u << 24)) {
            rc->range <<= 8;
            rc->code = (rc->code << 8) | rc_next_byte(rc);
        }
    }
    return v;
}

static int decode_tree(RC *rc, Prob *probs, int nbits)
{
    int m = 1;
    for (int i = 0; i < nbits; i++) m = (m << 1) | decode_bit(rc, &probs[m]);
    return m - (1 << nbits);
}

/* ======================================================================================
 * Integer models (6.2) and the models of a block (6.3).
 * ==================================================================================== */

typedef struct {
    Prob zero, sign, tree[64], second[64];
} IntModel;

/* Decode a signed integer; `zero` is the model's own flag or, for residuals, res_zero. */
static i64 decode_int_with(RC *rc, IntModel *m, Prob *zero)
{
    if (decode_bit(rc, zero) == 0) return 0;
    int neg = decode_bit(rc, &m->sign);
    int nb = decode_tree(rc, m->tree, 6) + 1;
    if (nb == 64) fail(E_CORRUPT, "block: integer of 64 bits");
    u64 mag = 1;
    if (nb >= 2) mag = (mag << 1) | (u64)decode_bit(rc, &m->second[nb]);
    if (nb >= 3) mag = (mag << (nb - 2)) | decode_direct(rc, nb - 2);
    return neg ? -(i64)mag : (i64)mag;
}
static i64 decode_int(RC *rc, IntModel *m) { return decode_int_with(rc, m, &m->zero); }

/* Decode an integer that MUST lie in [lo, hi] (6.8 and elsewhere); else corrupt. */
static i64 decode_in(RC *rc, IntModel *m, i64 lo, i64 hi, const char *what)
{
    i64 v = decode_int(rc, m);
    if (v < lo || v > hi) fail(E_CORRUPT, "block: %s = %lld out of %lld..%lld", what, (long long)v,
                               (long long)lo, (long long)hi);
    return v;
}

static void intmodel_init(IntModel *m)
{
    prob_init(&m->zero, 1);
    prob_init(&m->sign, 1);
    prob_init(m->tree, 64);
    prob_init(m->second, 64);
}

enum { CLS_ROT = 0, CLS_POS = 1, CLS_SCI = 2 }; /* residual classes (6.3) */

typedef struct {
    Prob res_zero[3][11][6];
    IntModel res[3][11];
    IntModel konst, brk, xdelta, vlen, seplen;
    Prob mode[16], style_tree[512], vbyte[256], sepbyte[256], zeros[32];
    Prob br_changed[2], br_flip[2], style_same[2], sep_same[2];
    IntModel mseg, mcount, mtime, mw, mstr;
    Prob muse, mform, mnb[8], mid[64];
    /* transform channels (6.10) and mixed joints (6.11) */
    Prob w_det[2], w_zero[24], w_corr, w_czero[6], w_mix;
    IntModel w_mag[6], w_a0, w_ad, w_cres, w_quat;
} Models;

static void models_init(Models *M)
{
    prob_init(&M->res_zero[0][0][0], 3 * 11 * 6);
    for (int c = 0; c < 3; c++)
        for (int l = 0; l < 11; l++) intmodel_init(&M->res[c][l]);
    IntModel *im[] = {&M->konst, &M->brk, &M->xdelta, &M->vlen, &M->seplen,
                      &M->mseg, &M->mcount, &M->mtime, &M->mw, &M->mstr,
                      &M->w_mag[0], &M->w_mag[1], &M->w_mag[2], &M->w_mag[3], &M->w_mag[4],
                      &M->w_mag[5], &M->w_a0, &M->w_ad, &M->w_cres, &M->w_quat};
    for (size_t i = 0; i < sizeof im / sizeof *im; i++) intmodel_init(im[i]);
    prob_init(M->mode, 16);
    prob_init(M->style_tree, 512);
    prob_init(M->zeros, 32);
    prob_init(M->vbyte, 256);
    prob_init(M->sepbyte, 256);
    prob_init(M->br_changed, 2);
    prob_init(M->br_flip, 2);
    prob_init(M->style_same, 2);
    prob_init(M->sep_same, 2);
    prob_init(&M->muse, 1);
    prob_init(&M->mform, 1);
    prob_init(M->mnb, 8);
    prob_init(M->mid, 64);
    prob_init(M->w_det, 2);
    prob_init(M->w_zero, 24);
    prob_init(&M->w_corr, 1);
    prob_init(M->w_czero, 6);
    prob_init(&M->w_mix, 1);
}

/* 6.2: the bucket of an integer */
static int bucket_of(i64 r)
{
    u64 a = r < 0 ? (u64)0 - (u64)r : (u64)r;
    if (a == 0) return 0;
    if (a == 1) return 1;
    if (a < 4) return 2;
    if (a < 16) return 3;
    if (a < 256) return 4;
    return 5;
}

/* A residual of class c at level l after bucket b (6.5). */
static i64 decode_residual(RC *rc, Models *M, int c, int l, int *bucket)
{
    i64 r = decode_int_with(rc, &M->res[c][l], &M->res_zero[c][l][*bucket]);
    *bucket = bucket_of(r);
    return r;
}

/* ======================================================================================
 * Branch state (6.4): per sample, sigma (+1/-1) and a, with o = sigma * c + 180 * a.
 * ==================================================================================== */

static i64 add_checked(i64 a, i64 b)
{
    if ((b > 0 && a > INT64_MAX - b) || (b < 0 && a < INT64_MIN - b))
        fail(E_CORRUPT, "block: integer overflow");
    return a + b;
}

/* sigma[t*C + ch], a[t*C + ch] for the n frames of a block. */
static void decode_branch_state(RC *rc, Models *M, const Clip *c, u32 n, signed char *sigma, i64 *a)
{
    u32 C = c->C;
    for (u64 i = 0; i < (u64)n * C; i++) { sigma[i] = 1; a[i] = 0; }
    int *f = xcalloc((size_t)c->nunits, sizeof *f);
    i64 *k = xcalloc((size_t)c->nunits * 3, sizeof *k);
    for (u32 t = 0; t < n; t++) {
        for (int u = 0; u < c->nunits; u++) {
            const Unit *un = &c->units[u];
            int nch = un->is_triple ? 3 : 1;
            if (t == 0) {
                if (un->is_triple) f[u] = decode_bit(rc, &M->br_flip[0]);
                for (int j = 0; j < nch; j++) k[3 * u + j] = decode_int(rc, &M->brk);
            } else if (decode_bit(rc, &M->br_changed[un->is_triple])) {
                if (un->is_triple) f[u] ^= decode_bit(rc, &M->br_flip[1]);
                for (int j = 0; j < nch; j++) k[3 * u + j] = add_checked(k[3 * u + j], decode_int(rc, &M->brk));
            }
            for (int j = 0; j < nch; j++) {
                i64 kk = k[3 * u + j];
                if (kk > (1 << 28) || kk < -(1 << 28)) fail(E_CORRUPT, "block: branch k beyond 2^28 in magnitude (6.4)");
                size_t at = (size_t)t * C + (size_t)un->ch[j];
                a[at] = 2 * kk + f[u];
                sigma[at] = (j == 1 && f[u]) ? -1 : 1; /* the middle channel of a flipped triple */
            }
        }
    }
    free(f);
    free(k);
}

/* ======================================================================================
 * Predictors and coding order (6.5).
 * ==================================================================================== */

enum { MODE_CONST = 0, MODE_ORDER2 = 1, MODE_PREV = 2, MODE_WAVELET = 11 };

/* The samples of a channel in coding order, with their levels. */
static void coding_order(int mode, u32 n, u32 *ord, int *lev)
{
    u32 i = 0;
    if (mode == MODE_ORDER2 || mode == MODE_PREV) {
        for (u32 t = 0; t < n; t++) { ord[i] = t; lev[i++] = 9; }
        return;
    }
    int L = mode - 1;
    u32 S = 1u << L;
    for (u32 t = 0; t < n; t += S) { ord[i] = t; lev[i++] = 10; } /* anchors */
    for (int l = L - 1; l >= 0; l--) {
        u32 h = 1u << l;
        for (u32 t = h; t < n; t += 2 * h) { ord[i] = t; lev[i++] = l; }
    }
}

/* The prediction p of sample t (coded at level lev) from the samples decoded before it. */
static double predict(int mode, u32 t, int lev, const double *v, u32 n)
{
    if (mode == MODE_ORDER2) return t == 0 ? 0 : t == 1 ? v[0] : 2 * v[t - 1] - v[t - 2];
    if (mode == MODE_PREV) return t == 0 ? 0 : v[t - 1];
    if (lev == 10) {
        u32 S = 1u << (mode - 1);
        return t == 0 ? 0 : t == S ? v[0] : 2 * v[t - S] - v[t - 2 * S];
    }
    u32 h = 1u << lev;
    if (t + h < n && t >= 3 * h && t + 3 * h < n)
        return (-v[t - 3 * h] + 9 * v[t - h] + 9 * v[t + h] - v[t + 3 * h]) * (1.0 / 16);
    if (t + h < n) return 0.5 * (v[t - h] + v[t + h]);
    if (t >= 3 * h) return 1.5 * v[t - h] - 0.5 * v[t - 3 * h];
    return v[t - h];
}

/* 6.5: values above 10 are corrupt, except 11 (WAVELET) in a clip with flag TRANSFORM. */
static int decode_mode(RC *rc, Models *M, u32 n, int lossless, int transform)
{
    int mode = decode_tree(rc, M->mode, 4);
    if (mode == MODE_WAVELET && transform) return mode;
    if (mode > 10) fail(E_CORRUPT, "block: channel mode %d%s", mode, mode == MODE_WAVELET ?
                        " (WAVELET) in a clip without flag TRANSFORM" : "");
    if (mode == MODE_CONST && lossless) fail(E_CORRUPT, "block: CONST mode in a lossless channel");
    if (mode >= 3 && !((1u << (mode - 1)) < n)) fail(E_CORRUPT, "block: INTERP %d levels for %u frames",
                                                     mode - 1, n);
    return mode;
}

/* ======================================================================================
 * The sparse model (6.8) and its B-spline resampling (6.9).
 * ==================================================================================== */

/* 6.9: n samples p[0..n) to m values out[0..m). */
static void bspline_resample(const double *p, u64 n, double *out, u64 m)
{
    if (n == 1 || m == 1) {
        for (u64 i = 0; i < m; i++) out[i] = p[0];
        return;
    }
    for (u64 i = 0; i < m; i++) {
        u64 num = i * (n - 1);
        u64 k = num / (m - 1);
        double u = (double)(num % (m - 1)) / (double)(m - 1);
        double x[4];
        for (int j = 0; j < 4; j++) {
            i64 idx = (i64)k - 1 + j;
            if (idx < 0) x[j] = 2 * p[0] - p[1];
            else if ((u64)idx >= n) x[j] = 2 * p[n - 1] - p[n - 2];
            else x[j] = p[idx];
        }
        double v = 1 - u, u2 = u * u, u3 = u2 * u;
        double b0 = (v * v) * v;
        double b1 = ((3 * u3) - (6 * u2)) + 4;
        double b2 = (((-3 * u3) + (3 * u2)) + (3 * u)) + 1;
        out[i] = ((((b0 * x[0]) + (b1 * x[1])) + (b2 * x[2])) + (u3 * x[3])) * (1.0 / 6);
    }
}

typedef struct {
    i64 t;           /* activation time on the normalised line */
    int nb;          /* bases */
    int id[4];
    double w[4];
} Activation;

/* Decode the model of a MODEL_BLOCK and reconstruct y for every channel that uses it.
 * y[ch] is NULL for channels without the model. */
static void decode_sparse_model(RC *rc, Models *M, const Clip *c, const Dict *D, u32 n, double **y)
{
    const i64 N = D->N, L = D->L;
    i64 S = decode_in(rc, &M->mseg, 0, (i64)(n < 4096 ? n : 4096) - 1, "segments - 1") + 1;
    i64 *nk = xmalloc((size_t)S * sizeof *nk), *mk = xmalloc((size_t)S * sizeof *mk);
    i64 left = n;
    for (i64 k = 0; k < S - 1; k++) {
        /* all but the last MUST leave at least one frame */
        nk[k] = decode_in(rc, &M->mseg, 0, left - (S - k) , "segment frames - 1") + 1;
        left -= nk[k];
    }
    nk[S - 1] = left;
    i64 Mtot = 0;
    for (i64 k = 0; k < S; k++) {
        mk[k] = decode_in(rc, &M->mseg, 0, 2 * nk[k] + 1, "segment samples - 1") + 1;
        Mtot += mk[k];
    }
    i64 h = decode_in(rc, &M->mseg, 0, 64, "smoother half-width");
    i64 wexp = decode_in(rc, &M->mseg, -16, 40, "weight exponent");
    double wscale = ldexp(1.0, (int)-wexp); /* 2^-wexp */

    double *line = xmalloc((size_t)Mtot * sizeof *line);
    Activation *act = NULL;
    i64 *times = NULL;
    for (int u = 0; u < c->nunits; u++) {
        const Unit *un = &c->units[u];
        i64 T = decode_in(rc, &M->mcount, 0, Mtot + L - 1, "activation count");
        if (T == 0) continue;
        times = realloc(times, (size_t)T * sizeof *times);
        act = realloc(act, (size_t)T * sizeof *act);
        if (!times || !act) fail(E_MEM, "out of memory");
        times[0] = decode_in(rc, &M->mtime, 0, Mtot - 1 + (L - 1), "first activation time") - (L - 1);
        for (i64 j = 1; j < T; j++) {
            if (times[j - 1] + 1 > Mtot - 1) fail(E_CORRUPT, "block: activation times past the line");
            times[j] = times[j - 1] + 1 + decode_in(rc, &M->mtime, 0, Mtot - 1 - (times[j - 1] + 1),
                                                    "activation time step");
        }
        for (int j3 = 0; j3 < (un->is_triple ? 3 : 1); j3++) {
            int ch = un->ch[j3];
            if (!decode_bit(rc, &M->muse)) continue;
            int form = decode_bit(rc, &M->mform);
            if (form == 0) { /* free form */
                for (i64 j = 0; j < T; j++) {
                    act[j].t = times[j];
                    act[j].nb = decode_tree(rc, M->mnb, 3);
                    if (act[j].nb > 4) fail(E_CORRUPT, "block: %d bases at one activation", act[j].nb);
                    for (int i = 0; i < act[j].nb; i++) {
                        act[j].id[i] = decode_tree(rc, M->mid, 6);
                        if (act[j].id[i] >= N) fail(E_CORRUPT, "block: basis %d of %lld", act[j].id[i], (long long)N);
                        i64 q = decode_in(rc, &M->mw, 0, ((i64)1 << 40) - 1, "weight - 1") + 1;
                        act[j].w[i] = (double)q * wscale;
                    }
                }
            } else { /* Eq. 1 form: one fixed combination, a strength per activation */
                int nb = decode_tree(rc, M->mnb, 3);
                if (nb < 1 || nb > 4) fail(E_CORRUPT, "block: %d bases in a combination", nb);
                int id[4];
                i64 ci[4];
                for (int i = 0; i < nb; i++) {
                    id[i] = decode_tree(rc, M->mid, 6);
                    if (id[i] >= N) fail(E_CORRUPT, "block: basis %d of %lld", id[i], (long long)N);
                    ci[i] = decode_in(rc, &M->mw, 0, 65535, "coefficient - 1") + 1;
                }
                for (i64 j = 0; j < T; j++) {
                    i64 s = decode_in(rc, &M->mstr, 0, (i64)1 << 40, "strength");
                    act[j].t = times[j];
                    act[j].nb = s > 0 ? nb : 0;
                    for (int i = 0; i < act[j].nb; i++) {
                        act[j].id[i] = id[i];
                        act[j].w[i] = ((double)s * (double)ci[i]) * wscale;
                    }
                }
            }
            /* 1. sparse convolution on the normalised line */
            for (i64 i = 0; i < Mtot; i++) line[i] = 0;
            for (i64 j = 0; j < T; j++)
                for (int i = 0; i < act[j].nb; i++) {
                    const double *b = D->b + (size_t)act[j].id[i] * (size_t)L;
                    for (i64 s = 0; s < L; s++) {
                        i64 at = act[j].t + s;
                        if (at >= 0 && at < Mtot) line[at] += act[j].w[i] * b[s];
                    }
                }
            /* 2. resampling of each segment back to frames */
            double *yy = xmalloc((size_t)n * sizeof *yy);
            i64 off = 0, foff = 0;
            for (i64 k = 0; k < S; k++) {
                bspline_resample(line + off, (u64)mk[k], yy + foff, (u64)nk[k]);
                off += mk[k];
                foff += nk[k];
            }
            /* 3. smoothing at the cuts */
            if (h > 0 && S > 1) {
                double *y0 = xmalloc((size_t)n * sizeof *y0);
                memcpy(y0, yy, (size_t)n * sizeof *y0);
                i64 cut = 0;
                for (i64 k = 1; k < S; k++) {
                    cut += nk[k - 1];
                    for (i64 t = cut - h; t < cut + h; t++) {
                        if (t < 0 || t >= (i64)n) continue;
                        i64 lo = t - h < 0 ? 0 : t - h, hi = t + h > (i64)n - 1 ? (i64)n - 1 : t + h;
                        double sum = 0;
                        for (i64 i = lo; i <= hi; i++) sum += y0[i];
                        yy[t] = sum / (double)(hi - lo + 1);
                    }
                }
                free(y0);
            }
            y[ch] = yy;
            if (getenv("REFDEC_DEBUG"))
                fprintf(stderr, "refdec: model: S %lld M %lld h %lld wexp %lld, channel %d form %d, %lld activations\n",
                        (long long)S, (long long)Mtot, (long long)h, (long long)wexp, ch, form, (long long)T);
        }
    }
    free(line);
    free(act);
    free(times);
    free(nk);
    free(mk);
}

/* ======================================================================================
 * Transform channels (6.10, flag TRANSFORM): mode WAVELET; mixed joints (6.11).
 * ==================================================================================== */

/* The block's transform (5.2: g, L, rho), its mixed joints (6.11), and what 6.10 carries from
 * one WAVELET channel of the block to the next: the det of the previous one, the codes of the
 * last one whose det was 1. */
typedef struct {
    double g;
    int L, rho;
    int J;       /* the levels applied */
    u32 mj[17];  /* m_0 = n, ..., m_J: the approximation is q[0..m_J), band j q[m_j .. m_{j-1}) */
    int prev_det;
    int have_prev; /* whether qprev holds the codes of a channel whose det was 1 */
    i64 *q, *qprev, *r;
    double *w, *y;
    /* 6.11: per unit, whether it is mixed and its matrix R (row-major, R[u][3 i + j] = R_ij);
     * per channel, whether it belongs to a mixed triple */
    u8 *mixed, *ch_mixed;
    double (*R)[9];
    int nwav, ndet, ncorr, nmix, nmixcorr; /* for REFDEC_DEBUG: WAVELET channels, with det = 1,
                                            * with corr = 1; mixed joints, their corrected channels */
} Transform;

static void transform_start(Transform *tf, u32 n, const Clip *c)
{
    /* Bands: m_0 = n; while j < L and m_j >= 2: m_{j+1} = ceil(m_j / 2), j = j + 1 */
    int j = 0;
    tf->mj[0] = n;
    while (j < tf->L && tf->mj[j] >= 2) {
        tf->mj[j + 1] = (tf->mj[j] + 1) / 2;
        j++;
    }
    tf->J = j;
    tf->prev_det = 1; /* "1 for the first" */
    tf->have_prev = 0;
    tf->nwav = tf->ndet = tf->ncorr = tf->nmix = tf->nmixcorr = 0;
    tf->mixed = xcalloc((size_t)c->nunits + 1, 1);
    tf->ch_mixed = xcalloc((size_t)c->C + 1, 1);
    tf->R = xcalloc((size_t)c->nunits + 1, sizeof *tf->R);
    tf->q = xmalloc((size_t)n * sizeof *tf->q);
    tf->qprev = xmalloc((size_t)n * sizeof *tf->qprev);
    tf->r = xmalloc((size_t)n * sizeof *tf->r);
    tf->w = xmalloc((size_t)n * sizeof *tf->w);
    tf->y = xmalloc((size_t)n * sizeof *tf->y);
}

static void transform_end(Transform *tf)
{
    free(tf->q);
    free(tf->qprev);
    free(tf->r);
    free(tf->w);
    free(tf->y);
    free(tf->mixed);
    free(tf->ch_mixed);
    free(tf->R);
}

/* 6.11: after the branch state and the model, before the channels: for each triple unit in
 * unit order (6.4) the mix bit and, if set, the quaternion (w, x, y, z), each of magnitude at
 * most 2^20, not all 0.  R is the quaternion's rotation, each entry its exact integer numerator
 * (|.| <= 2^42: exact in int64 and in binary64) divided once by n = w^2 + x^2 + y^2 + z^2. */
static void decode_mixed_joints(RC *rc, Models *M, const Clip *c, Transform *tf)
{
    const i64 lim = (i64)1 << 20;
    for (int u = 0; u < c->nunits; u++) {
        const Unit *un = &c->units[u];
        if (!un->is_triple) continue;
        if (!decode_bit(rc, &M->w_mix)) continue;
        i64 w = decode_in(rc, &M->w_quat, -lim, lim, "quaternion w");
        i64 x = decode_in(rc, &M->w_quat, -lim, lim, "quaternion x");
        i64 y = decode_in(rc, &M->w_quat, -lim, lim, "quaternion y");
        i64 z = decode_in(rc, &M->w_quat, -lim, lim, "quaternion z");
        if (w == 0 && x == 0 && y == 0 && z == 0) fail(E_CORRUPT, "block: mixed joint with quaternion 0");
        i64 num[9] = {
            w * w + x * x - y * y - z * z, 2 * (x * y - w * z),           2 * (x * z + w * y),
            2 * (x * y + w * z),           w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
            2 * (x * z - w * y),           2 * (y * z + w * x),           w * w - x * x - y * y + z * z};
        double nn = (double)(w * w + x * x + y * y + z * z);
        for (int i = 0; i < 9; i++) tf->R[u][i] = (double)num[i] / nn;
        tf->mixed[u] = 1;
        for (int j = 0; j < 3; j++) tf->ch_mixed[un->ch[j]] = 1;
        tf->nmix++;
        if (getenv("REFDEC_DEBUG"))
            fprintf(stderr, "refdec: mixed joint: channels %d %d %d, quaternion (%lld, %lld, %lld, %lld)\n",
                    un->ch[0], un->ch[1], un->ch[2], (long long)w, (long long)x, (long long)y, (long long)z);
    }
}

/* 6.11: mix back the three component channels of every mixed triple, for every t (the values
 * val[ch * n + t] of the block, before any correction): first, middle, last = the rows of R
 * times (z0, z1, z2), each sum in the order SPEC.md writes it. */
static void mix_back(const Clip *c, const Transform *tf, u32 n, double *val)
{
    for (int u = 0; u < c->nunits; u++) {
        if (!tf->mixed[u]) continue;
        const double *R = tf->R[u];
        double *v0 = val + (size_t)c->units[u].ch[0] * n, *v1 = val + (size_t)c->units[u].ch[1] * n,
               *v2 = val + (size_t)c->units[u].ch[2] * n;
        for (u32 t = 0; t < n; t++) {
            double z0 = v0[t], z1 = v1[t], z2 = v2[t];
            v0[t] = (R[0] * z0 + R[1] * z1) + R[2] * z2;
            v1[t] = (R[3] * z0 + R[4] * z1) + R[5] * z2;
            v2[t] = (R[6] * z0 + R[7] * z1) + R[8] * z2;
        }
    }
}

/* c(x): |x| capped at 64 */
static int cap64(i64 x)
{
    return x >= 64 || x <= -64 ? 64 : (int)(x < 0 ? -x : x);
}

/* 6.10, R: an index reflected into [0, m), P = 2 (m - 1), k = i mod P in [0, P) (m >= 2). */
static u32 reflect(i64 i, u32 m)
{
    i64 P = 2 * ((i64)m - 1);
    i64 k = i % P;
    if (k < 0) k += P;
    return (u32)(k < (i64)m ? k : P - k);
}

/* One channel of mode WAVELET: its codes, coefficients and the inverse (4,4) lifting, giving
 * v[0..n).  `step` is the channel's class step (5.1); delta = g * step.  Returns corr; its n
 * correction integers are left in tf->r, for the caller to add once every channel of the
 * block is decoded and the mixed joints are mixed back (6.10, 6.11). */
static int decode_wavelet_channel(RC *rc, Models *M, Transform *tf, u32 n, double step, double *v)
{
    const u32 *mj = tf->mj;
    const int J = tf->J;
    i64 *q = tf->q;
    /* Codes 1: det, in the context of the previous WAVELET channel's */
    int det = decode_bit(rc, &M->w_det[tf->prev_det]);
    tf->prev_det = det;
    tf->nwav++;
    tf->ndet += det;
    /* Codes 2: the approximation, q[0] and then differences */
    q[0] = decode_int(rc, &M->w_a0);
    for (u32 i = 1; i < mj[J]; i++) q[i] = add_checked(q[i - 1], decode_int(rc, &M->w_ad));
    for (u32 i = mj[J]; i < n; i++) q[i] = 0;
    /* Codes 3: the detail bands, j = J down to 1, each in index order */
    if (det) {
        for (int j = J; j >= 1; j--) {
            u32 base = mj[j], len = mj[j - 1] - mj[j];
            for (u32 i = 0; i < len; i++) {
                int p1 = i >= 1 ? cap64(q[base + i - 1]) : 0;
                int p2 = i >= 2 ? cap64(q[base + i - 2]) : 0;
                int par = 0; /* index floor(i/2) of band j+1, q[m_{j+1} .. m_j) */
                if (j < J && i / 2 < mj[j] - mj[j + 1]) par = cap64(q[mj[j + 1] + i / 2]);
                int x = tf->have_prev ? cap64(tf->qprev[base + i]) : 0;
                int act = 2 * p1 + p2 + par + x;
                int a = act == 0 ? 0 : act == 1 ? 1 : act <= 3 ? 2 : act <= 6 ? 3 : act <= 12 ? 4 : 5;
                int z = 6 * (j - 1 < 3 ? j - 1 : 3) + a;
                int b = 0; /* the bit length of act, at most 5 */
                while (b < 5 && (act >> b) != 0) b++;
                q[base + i] = decode_int_with(rc, &M->w_mag[b], &M->w_zero[z]);
            }
        }
        memcpy(tf->qprev, q, (size_t)n * sizeof *q);
        tf->have_prev = 1;
    }
    /* Codes 4: the correction, n integers after the bucket of the previous one */
    int corr = decode_bit(rc, &M->w_corr);
    tf->ncorr += corr;
    if (corr) {
        int k = 0;
        for (u32 t = 0; t < n; t++) {
            tf->r[t] = decode_int_with(rc, &M->w_cres, &M->w_czero[k]);
            k = bucket_of(tf->r[t]);
        }
    }
    /* Coefficients: approximation q * delta; details 0, or (|q| + rho / 64) * delta with q's sign */
    double delta = tf->g * step;
    double off = (double)tf->rho / 64; /* exact */
    double *w = tf->w, *y = tf->y;
    for (u32 i = 0; i < mj[J]; i++) w[i] = (double)q[i] * delta;
    for (u32 i = mj[J]; i < n; i++) {
        if (q[i] == 0) w[i] = 0;
        else if (q[i] > 0) w[i] = ((double)q[i] + off) * delta;
        else w[i] = -(((double)-q[i] + off) * delta);
    }
    /* Inverse transform: for j = J down to 1, on m = m_{j-1} values with h = m_j */
    for (int j = J; j >= 1; j--) {
        u32 m = mj[j - 1], h = mj[j];
        for (u32 k = 0; k < h; k++) y[2 * k] = w[k] * 0x1.6a09e667f3bcdp-1;
        for (u32 k = 0; k < m - h; k++) y[2 * k + 1] = w[h + k] * 0x1.6a09e667f3bcdp+0;
        for (i64 i = 0; i < (i64)m; i += 2)
            y[i] = y[i] + ((-0.28125) * (y[reflect(i - 1, m)] + y[reflect(i + 1, m)]) +
                           0.03125 * (y[reflect(i - 3, m)] + y[reflect(i + 3, m)]));
        for (i64 i = 1; i < (i64)m; i += 2)
            y[i] = y[i] + (0.5625 * (y[reflect(i - 1, m)] + y[reflect(i + 1, m)]) +
                           (-0.0625) * (y[reflect(i - 3, m)] + y[reflect(i + 3, m)]));
        memcpy(w, y, (size_t)m * sizeof *w);
    }
    for (u32 t = 0; t < n; t++) v[t] = w[t];
    return corr;
}

/* ======================================================================================
 * Lossy channels (6.6) and their text (7.2).
 * ==================================================================================== */

static const double P10[10] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};

/* 7.2: round(o * 10^d), half away from zero, in fixed point with d decimals, never -0. */
static void put_fixed(Buf *b, double o, int d)
{
    double w = round(o * P10[d]);
    /* SPEC.md does not say which values the text cannot hold; we require the integer to fit
     * in 63 bits (see README, conformance file bad/lossy-value-out-of-range.sisr). */
    if (!(fabs(w) < 9223372036854775808.0)) fail(E_CORRUPT, "block: decoded value %g cannot be written", o);
    i64 q = (i64)w;
    char digits[32];
    u64 mag = q < 0 ? (u64)0 - (u64)q : (u64)q;
    int len = snprintf(digits, sizeof digits, "%0*llu", d + 1, (unsigned long long)mag);
    if (q < 0) buf_putc(b, '-');
    buf_put(b, digits, (size_t)(len - d));
    if (d > 0) {
        buf_putc(b, '.');
        buf_put(b, digits + len - d, (size_t)d);
    }
}

/* The text of a lossy block (7.2) from its values val[ch * n + t] (6.6, 6.12) and branch
 * state (6.4): 6.8: y + v (y NULL without the model); 6.4: o = sigma * c + 180 a; 7.2: each
 * value with its class's out_decimals, one line per frame. */
static void write_lossy_text(const Clip *c, u32 n, const double *val, const signed char *sigma,
                             const i64 *a, double **y, Buf *text, const char *eol)
{
    u32 C = c->C;
    for (u32 t = 0; t < n; t++) {
        for (u32 ch = 0; ch < C; ch++) {
            size_t at = (size_t)t * C + ch;
            double v = val[(size_t)ch * n + t];
            double cv = y && y[ch] ? y[ch][t] + v : v;
            double o = sigma[at] * cv + 180.0 * (double)a[at];
            if (ch) buf_putc(text, ' ');
            put_fixed(text, o, c->out_decimals[c->cls[ch]]);
        }
        buf_puts(text, eol);
    }
}

/* `bstep[class]`: the step of each class in this block (the class step, or with FK the scaled
 * one of 5.2); used wherever 6.6 says "step".  `tf`: the block's transform in a TRANSFORM clip
 * (channels of mode WAVELET, 6.10), else NULL. */
static void decode_lossy_channels(RC *rc, Models *M, const Clip *c, u32 n, const double *bstep,
                                  Transform *tf, const signed char *sigma, const i64 *a, double **y,
                                  Buf *text, const char *eol)
{
    u32 C = c->C;
    double *val = xmalloc((size_t)n * C * sizeof *val + 1); /* v of every channel: val[ch*n + t] */
    i64 **corr = xcalloc((size_t)C + 1, sizeof *corr);     /* 6.10: r[t] of a channel with corr = 1 */
    u32 *ord = xmalloc((size_t)n * sizeof *ord);
    int *lev = xmalloc((size_t)n * sizeof *lev);
    for (u32 ch = 0; ch < C; ch++) {
        double step = bstep[c->cls[ch]];
        double *v = val + (size_t)ch * n;
        int kc = c->kind[ch] >= 3 ? CLS_ROT : CLS_POS; /* the kind class */
        int mode = decode_mode(rc, M, n, 0, tf != NULL);
        if (tf && tf->ch_mixed[ch] && mode != MODE_WAVELET)
            fail(E_CORRUPT, "block: channel %u of a mixed joint has mode %d, not WAVELET (6.11)", ch, mode);
        if (mode == MODE_WAVELET) {
            if (decode_wavelet_channel(rc, M, tf, n, step, v)) {
                corr[ch] = xmalloc((size_t)n * sizeof **corr);
                memcpy(corr[ch], tf->r, (size_t)n * sizeof **corr);
                tf->nmixcorr += tf->ch_mixed[ch];
            }
        } else if (mode == MODE_CONST) {
            i64 k = decode_int(rc, &M->konst);
            for (u32 t = 0; t < n; t++) v[t] = (double)k * (0.5 * step);
        } else {
            coding_order(mode, n, ord, lev);
            int bucket = 0;
            for (u32 i = 0; i < n; i++) {
                u32 t = ord[i];
                double p = predict(mode, t, lev[i], v, n);
                i64 r = decode_residual(rc, M, kc, lev[i], &bucket);
                v[t] = p + (double)r * step;
            }
        }
    }
    /* 6.11: every channel decoded, the mixed joints are mixed back (before any correction) */
    if (tf) mix_back(c, tf, n, val);
    /* 6.10 Correction: v[t] + r[t] * step, with the class step itself, for r[t] = 0 too */
    for (u32 ch = 0; ch < C; ch++) {
        if (!corr[ch]) continue;
        double step = bstep[c->cls[ch]], *v = val + (size_t)ch * n;
        for (u32 t = 0; t < n; t++) v[t] = v[t] + (double)corr[ch][t] * step;
    }
    /* 6.8: y + v (after the correction); 6.4: o = sigma * c + 180 a; 7.2: the text */
    write_lossy_text(c, n, val, sigma, a, y, text, eol);
    for (u32 ch = 0; ch < C; ch++) free(corr[ch]);
    free(corr);
    free(val);
    free(ord);
    free(lev);
}

/* ======================================================================================
 * Lossless channels (6.7): tokens (m, x, style), verbatim tokens, whitespace.
 * ==================================================================================== */

enum {
    ST_SCI = 0x001, ST_CAPE = 0x002, ST_NOLEAD = 0x004, ST_PLUS = 0x008, ST_EPLUS = 0x010,
    ST_EDIG = 0x060, ST_POINT = 0x080, ST_NEGZERO = 0x100, ST_VERBATIM = 0x1FF
};

typedef struct {
    u16 style;
    int x;
    i64 m;
    const u8 *verb; /* verbatim bytes (in the block's byte pool) */
    u32 verb_len;
} Token;

/* 6.7: powers of ten as the nearest binary64 of the decimal constant, 10^0 .. 10^40 */
static double pow10_exact(int e)
{
    char s[8];
    snprintf(s, sizeof s, "1e%d", e);
    return strtod(s, NULL); /* correctly rounded */
}
static double g_p10[41];

static i64 round_clamped(double y)
{
    /* 6.7: round(y) = floor(y + 0.5) clamped to +-2^60 */
    double r = floor(y + 0.5);
    const double lim = 1152921504606846976.0; /* 2^60 */
    if (isnan(r)) fail(E_CORRUPT, "block: prediction is not a number"); /* not in SPEC.md */
    if (r > lim) r = lim;
    if (r < -lim) r = -lim;
    return (i64)r;
}

static i64 mul_checked(i64 a, i64 b)
{
    if (a == 0 || b == 0) return 0;
    if ((a > 0 ? a : -a) > INT64_MAX / (b > 0 ? b : -b) || a == INT64_MIN || b == INT64_MIN)
        fail(E_CORRUPT, "block: mantissa overflow");
    return a * b;
}

/* 6.7: the spelling of a non-verbatim token. */
static void render_token(Buf *b, const Token *tk)
{
    int st = tk->style;
    i64 m = tk->m;
    char dg[24];
    u64 mag = m < 0 ? (u64)0 - (u64)m : (u64)m;
    int nd = snprintf(dg, sizeof dg, "%llu", (unsigned long long)mag);
    if (nd > 18) fail(E_CORRUPT, "block: mantissa of more than 18 digits");
    if (m < 0 || (st & ST_NEGZERO)) buf_putc(b, '-');
    if (st & ST_PLUS) buf_putc(b, '+');
    if (!(st & ST_SCI)) { /* fixed notation */
        if (tk->x > 0) fail(E_CORRUPT, "block: fixed-notation token with exponent %d", tk->x);
        int f = -tk->x; /* digits after the point */
        if (f == 0) {
            buf_put(b, dg, (size_t)nd);
            if (st & ST_POINT) buf_putc(b, '.');
            return;
        }
        if (nd > f) { /* digits before the point */
            if (st & ST_NOLEAD) fail(E_CORRUPT, "block: 'no leading zero' token with a digit before the point");
            buf_put(b, dg, (size_t)(nd - f));
            buf_putc(b, '.');
            buf_put(b, dg + nd - f, (size_t)f);
        } else {
            if (!(st & ST_NOLEAD)) buf_putc(b, '0');
            buf_putc(b, '.');
            for (int i = nd; i < f; i++) buf_putc(b, '0');
            buf_put(b, dg, (size_t)nd);
        }
        return;
    }
    /* scientific notation */
    if (m == 0) fail(E_CORRUPT, "block: zero mantissa in scientific notation");
    buf_putc(b, dg[0]);
    if (nd > 1) {
        buf_putc(b, '.');
        buf_put(b, dg + 1, (size_t)(nd - 1));
    } else if (st & ST_POINT) {
        buf_putc(b, '.');
    }
    buf_putc(b, (st & ST_CAPE) ? 'E' : 'e');
    long e = (long)tk->x + nd - 1;
    if (e < 0) buf_putc(b, '-');
    else if (st & ST_EPLUS) buf_putc(b, '+');
    char ed[16];
    int mind = 1 + ((st >> 5) & 3);
    snprintf(ed, sizeof ed, "%0*ld", mind, e < 0 ? -e : e);
    buf_puts(b, ed);
}

typedef struct {
    const u8 *p;
    u32 len;
} Sep;

static void decode_lossless_channels(RC *rc, Models *M, const Clip *c, u32 n, const signed char *sigma,
                                     const i64 *a, Buf *text)
{
    u32 C = c->C;
    Token *tok = xcalloc((size_t)n * C + 1, sizeof *tok); /* tok[t*C + ch] */
    Sep *sep = xcalloc((size_t)n * C + 1, sizeof *sep);
    Buf pool = {0}; /* verbatim and whitespace bytes; pointers fixed up after decoding */
    size_t *verb_off = xcalloc((size_t)n * C + 1, sizeof *verb_off);
    double *v = xmalloc((size_t)n * sizeof *v + 1);
    u32 *ord = xmalloc((size_t)n * sizeof *ord + 1);
    int *lev = xmalloc((size_t)n * sizeof *lev + 1);
    char vb[520];

    for (u32 ch = 0; ch < C; ch++) {
        int kc = c->kind[ch] >= 3 ? CLS_ROT : CLS_POS;
        int mode = decode_mode(rc, M, n, 1, 0);
        /* flag ZEROS: the channel's trailing zeros, its tokens coded as m_c / 10^z at x + z */
        int z = (c->flags2 & F2_ZEROS) ? decode_tree(rc, M->zeros, 5) : 0;
        if (z > 18) fail(E_CORRUPT, "block: %d trailing zeros", z);
        /* styles, verbatim bytes and exponents, t = 0..n-1 */
        int style = 0, x_prev = 0;
        for (u32 t = 0; t < n; t++) {
            Token *tk = &tok[(size_t)t * C + ch];
            if (t == 0 || decode_bit(rc, &M->style_same[0])) style = decode_tree(rc, M->style_tree, 9);
            tk->style = (u16)style;
            if (style == ST_VERBATIM) {
                i64 len = decode_in(rc, &M->vlen, 1, 512, "verbatim length");
                verb_off[(size_t)t * C + ch] = pool.n;
                for (i64 i = 0; i < len; i++) buf_putc(&pool, (char)decode_tree(rc, M->vbyte, 8));
                tk->verb_len = (u32)len;
            } else {
                i64 x = add_checked(x_prev, decode_int(rc, &M->xdelta));
                if (x < -40 || x > 40) fail(E_CORRUPT, "block: token exponent %lld", (long long)x);
                tk->x = (int)x;
                x_prev = (int)x;
            }
        }
        /* the values of verbatim tokens, for prediction */
        for (u32 t = 0; t < n; t++) {
            size_t at = (size_t)t * C + ch;
            if (tok[at].style != ST_VERBATIM) continue;
            memcpy(vb, pool.p + verb_off[at], tok[at].verb_len);
            vb[tok[at].verb_len] = 0;
            v[t] = sigma[at] * (strtod(vb, NULL) - 180.0 * (double)a[at]);
        }
        /* the values in coding order, skipping verbatim tokens */
        coding_order(mode, n, ord, lev);
        int bucket = 0;
        for (u32 i = 0; i < n; i++) {
            u32 t = ord[i];
            size_t at = (size_t)t * C + ch;
            Token *tk = &tok[at];
            if (tk->style == ST_VERBATIM) continue;
            double p = predict(mode, t, lev[i], v, n);
            int x = tk->x, xc = z && x + z <= 0 ? x + z : x; /* the coded exponent (6.7) */
            double scaled = xc < 0 ? p * g_p10[-xc] : p / g_p10[xc]; /* p * 10^-x' */
            i64 r = decode_residual(rc, M, (tk->style & ST_SCI) ? CLS_SCI : kc, lev[i], &bucket);
            i64 mc = add_checked(round_clamped(scaled), r);
            v[t] = xc < 0 ? (double)mc / g_p10[-xc] : (double)mc * g_p10[xc]; /* m'_c * 10^x' */
            if (xc != x) /* m_c = m'_c * 10^z */
                for (int j = 0; j < z; j++) mc = mul_checked(mc, 10);
            /* the token's mantissa: m = sigma * m_c + 180 * a * 10^-x, exactly */
            i64 turn; /* 180 * a * 10^-x */
            if (a[at] == 0) turn = 0;
            else if (x <= 0) {
                turn = mul_checked(180, a[at]);
                for (int j = 0; j < -x; j++) turn = mul_checked(turn, 10);
            } else {
                i64 num = mul_checked(180, a[at]), den = 1;
                for (int j = 0; j < x; j++) den = mul_checked(den, 10);
                if (num % den) fail(E_CORRUPT, "block: a turn that is not a whole mantissa");
                turn = num / den;
            }
            tk->m = add_checked(sigma[at] < 0 ? -mc : mc, turn);
        }
    }
    /* the whitespace before each token, frame by frame and channel by channel */
    size_t *sep_off = xcalloc((size_t)n * C + 1, sizeof *sep_off);
    for (u32 t = 0; t < n; t++)
        for (u32 ch = 0; ch < C; ch++) {
            size_t at = (size_t)t * C + ch;
            long ref = t > 0 ? (long)(at - C) : ch > 0 ? (long)(at - 1) : -1;
            if (ref >= 0 && decode_bit(rc, &M->sep_same[ch == 0]) == 0) {
                sep_off[at] = sep_off[ref];
                sep[at].len = sep[ref].len;
                continue;
            }
            i64 len = decode_in(rc, &M->seplen, 0, INT32_MAX, "whitespace length");
            if ((u64)pool.n + (u64)len > g_memlimit) fail(E_MEM, "block: whitespace of %lld bytes", (long long)len);
            sep_off[at] = pool.n;
            for (i64 i = 0; i < len; i++) buf_putc(&pool, (char)decode_tree(rc, M->sepbyte, 8));
            sep[at].len = (u32)len;
        }
    if (getenv("REFDEC_DEBUG")) {
        size_t nverb = 0, npos = 0, nsci = 0;
        for (size_t at = 0; at < (size_t)n * C; at++) {
            nverb += tok[at].style == ST_VERBATIM;
            npos += tok[at].style != ST_VERBATIM && tok[at].x > 0;
            nsci += tok[at].style != ST_VERBATIM && (tok[at].style & ST_SCI);
        }
        fprintf(stderr, "refdec: lossless block: %zu verbatim tokens, %zu scientific, %zu with x > 0\n",
                nverb, nsci, npos);
    }
    /* the text: whitespace and token of every value, in frame and channel order (7.1) */
    for (size_t at = 0; at < (size_t)n * C; at++) {
        buf_put(text, pool.p + sep_off[at], sep[at].len);
        if (tok[at].style == ST_VERBATIM) buf_put(text, pool.p + verb_off[at], tok[at].verb_len);
        else render_token(text, &tok[at]);
    }
    free(pool.p);
    free(tok);
    free(sep);
    free(sep_off);
    free(verb_off);
    free(v);
    free(ord);
    free(lev);
}

/* ======================================================================================
 * Playback blocks (6.12, flags2 PLAYBACK): the branch state as events, channel modes of 4
 * bits, CONST constants as svarints, 70 tables (parametric or explicit) and four interleaved
 * rANS states over them, and a separate stream of extra bits.  No range coder is involved.
 * ==================================================================================== */

/* svarint (2): the varint of the zigzag (v << 1) ^ (v >> 63), read back without overflow. */
static i64 rd_svarint(Rd *r)
{
    u64 u = rd_varint(r);
    return (u & 1) ? -(i64)(u >> 1) - 1 : (i64)(u >> 1);
}

/* 6.12 Branch state: E events (varint dt, varint unit, u8 what, an svarint dk for each of
 * what's bits 1..3 that is set), applied to units that start at f = 0, every k = 0; a unit's
 * state at frame t is the one after every event with t_e <= t.  Fills sigma[t*C + ch] and
 * a[t*C + ch] as decode_branch_state does (6.4: a = 2k + f, sigma = -1 for the middle channel
 * of a flipped triple).  Returns E, and in *nflips the events with bit 0 (for REFDEC_DEBUG). */
static u64 decode_branch_events(Rd *r, const Clip *c, u32 n, signed char *sigma, i64 *a, u64 *nflips)
{
    u32 C = c->C;
    const i64 klim = (i64)1 << 28;
    u64 E = rd_varint(r);
    if (E > (u64)n * (u64)c->nunits)
        fail(E_CORRUPT, "playback block: %llu branch events, more than n = %u times %d units",
             (unsigned long long)E, n, c->nunits);
    /* the events, checked as they are read, then replayed frame by frame */
    u32 *te = xmalloc((size_t)E * sizeof *te + 1);
    u32 *eu = xmalloc((size_t)E * sizeof *eu + 1);
    u8 *ew = xmalloc((size_t)E + 1);
    i64 *edk = xmalloc(((size_t)E * 3 + 1) * sizeof *edk); /* dk of event e for channel j: edk[3e + j] */
    u64 t_prev = 0;
    for (u64 e = 0; e < E; e++) {
        u64 dt = rd_varint(r), unit = rd_varint(r);
        int what = rd_u8(r);
        /* t_e = t_(e-1) + dt (t_0 = dt); t_e >= n is corrupt (written so as not to overflow) */
        if (dt >= (u64)n - t_prev) fail(E_CORRUPT, "playback block: branch event %llu at frame >= n = %u",
                                        (unsigned long long)e, n);
        u64 t = t_prev + dt;
        if (unit >= (u64)c->nunits) fail(E_CORRUPT, "playback block: branch event %llu names unit %llu of %d",
                                         (unsigned long long)e, (unsigned long long)unit, c->nunits);
        /* strictly increasing (t_e, unit): with dt = 0 the unit must grow */
        if (e > 0 && dt == 0 && unit <= eu[e - 1])
            fail(E_CORRUPT, "playback block: branch events %llu and %llu not in increasing order of (frame, unit)",
                 (unsigned long long)e - 1, (unsigned long long)e);
        const Unit *un = &c->units[unit];
        int size = un->is_triple ? 3 : 1;
        if (what == 0) fail(E_CORRUPT, "playback block: branch event %llu with what = 0", (unsigned long long)e);
        if (what & 0xF0) fail(E_CORRUPT, "playback block: branch event %llu: bits 4..7 of what set (0x%02x)",
                              (unsigned long long)e, what);
        if ((what & 1) && !un->is_triple)
            fail(E_CORRUPT, "playback block: branch event %llu flips a lone angle", (unsigned long long)e);
        for (int j = size; j < 3; j++)
            if (what & (2 << j)) fail(E_CORRUPT, "playback block: branch event %llu: bit %d of what for a unit of %d",
                                      (unsigned long long)e, 1 + j, size);
        for (int j = 0; j < 3; j++) edk[3 * e + j] = (what & (2 << j)) ? rd_svarint(r) : 0;
        te[e] = (u32)t;
        eu[e] = (u32)unit;
        ew[e] = (u8)what;
        t_prev = t;
    }
    int *f = xcalloc((size_t)c->nunits + 1, sizeof *f);
    i64 *k = xcalloc((size_t)c->nunits * 3 + 1, sizeof *k);
    u64 e = 0;
    *nflips = 0;
    for (u32 t = 0; t < n; t++) {
        for (; e < E && te[e] == t; e++) { /* the events of frame t, in unit order */
            int u = (int)eu[e];
            if (ew[e] & 1) {
                f[u] ^= 1;
                ++*nflips;
            }
            for (int j = 0; j < 3; j++) {
                if (!(ew[e] & (2 << j))) continue;
                i64 kk = add_checked(k[3 * u + j], edk[3 * e + j]);
                if (kk > klim || kk < -klim)
                    fail(E_CORRUPT, "playback block: branch k = %lld beyond 2^28 in magnitude", (long long)kk);
                k[3 * u + j] = kk;
            }
        }
        for (u32 ch = 0; ch < C; ch++) { /* position channels and role 0: sigma = 1, a = 0 */
            sigma[(size_t)t * C + ch] = 1;
            a[(size_t)t * C + ch] = 0;
        }
        for (int u = 0; u < c->nunits; u++) {
            const Unit *un = &c->units[u];
            for (int j = 0; j < (un->is_triple ? 3 : 1); j++) {
                size_t at = (size_t)t * C + (size_t)un->ch[j];
                a[at] = 2 * k[3 * u + j] + f[u];
                sigma[at] = (j == 1 && f[u]) ? -1 : 1;
            }
        }
    }
    free(f);
    free(k);
    free(te);
    free(eu);
    free(ew);
    free(edk);
    return E;
}

/* 6.12 Modes: channel ch's 4 bits (low half of byte ch / 2 for an even ch, high half for an
 * odd one), checked as 6.5: 0..10 with INTERP's 2^L < n; 11..15 corrupt. */
static int playback_mode(const u8 *modes, u32 ch, u32 n)
{
    int mode = (ch % 2 == 0) ? modes[ch / 2] & 0x0F : modes[ch / 2] >> 4;
    if (mode > 10) fail(E_CORRUPT, "playback block: channel %u mode %d", ch, mode);
    if (mode >= 3 && !((1u << (mode - 1)) < n))
        fail(E_CORRUPT, "playback block: channel %u: INTERP %d levels for %u frames", ch, mode - 1, n);
    return mode;
}

/* 6.12 Contexts and symbols: symbol s covers the zigzag values u of [lo_s, hi_s); s >= 8
 * carries e = b - 2 extra bits, b = 4 + (s - 8) / 2. */
static void pb_symbol_range(int s, u64 *lo, u64 *hi, int *e)
{
    if (s < 8) {
        *lo = (u64)s;
        *hi = (u64)s + 1;
        *e = 0;
        return;
    }
    int b = 4 + (s - 8) / 2;
    *lo = (u64)(2 + ((s - 8) & 1)) << (b - 2);
    *hi = *lo + ((u64)1 << (b - 2));
    *e = b - 2;
}

/* The context x = 35 c + 5 g + h of a residual at level lev after symbol prev (-1: the
 * channel's first sample): g the level for levels 0..3, 4 for 4..8, 5 for 9 (ORDER2, PREV),
 * 6 for 10 (anchors); h 0 for s' = 0, 1 for 1..2, 2 for 3..6, 3 for 7..11, else (and first) 4. */
enum { PB_CONTEXTS = 70 };
static int pb_context(int kc, int lev, int prev)
{
    int g = lev <= 3 ? lev : lev <= 8 ? 4 : lev == 9 ? 5 : 6;
    int h = prev < 0 ? 4 : prev == 0 ? 0 : prev <= 2 ? 1 : prev <= 6 ? 2 : prev <= 11 ? 3 : 4;
    return 35 * kc + 5 * g + h;
}

/* 6.12 Tables: S symbols (0: no residual may use the context), their frequencies f_s (summing
 * to 4096; in an explicit table some may be 0) and cum_s. */
typedef struct {
    int S;
    int is_explicit; /* for REFDEC_DEBUG */
    u32 f[126], cum[127];
} PbTable;

/* P(y) = D^y in 1/2^32ths, by squaring, in unsigned 64-bit integers, as 6.12 writes it. */
static u64 pb_power(u64 D, u64 y)
{
    u64 p = (u64)1 << 32, q = D * 65536;
    while (y > 0) {
        if (y & 1) p = (p * q) >> 32;
        q = (q * q) >> 32;
        y >>= 1;
    }
    return p;
}

/* Read context x's table, by its byte smax: 0, no symbols; 1, f_0 = 4096; 2..126, u8 z and
 * u8 d, the parametric table built in integer arithmetic exactly in the order of 6.12;
 * 130..254, an explicit table of S = smax - 128 symbols, the varints f_0 .. f_(S-2) (each may
 * be 0, their sum at most 4095) and f_(S-1) = 4096 minus their sum; 127..129, 255: corrupt. */
static void read_pb_table(Rd *r, PbTable *T, int x)
{
    memset(T, 0, sizeof *T);
    int smax_byte = rd_u8(r);
    if ((smax_byte >= 127 && smax_byte <= 129) || smax_byte == 255)
        fail(E_CORRUPT, "playback block: table %d: smax %d (0..126 or 130..254)", x, smax_byte);
    if (smax_byte == 1) {
        T->S = 1;
        T->f[0] = 4096;
    } else if (smax_byte >= 130) { /* explicit */
        T->S = smax_byte - 128;
        T->is_explicit = 1;
        u64 sum = 0;
        for (int s = 0; s < T->S - 1; s++) {
            u64 fs = rd_varint(r);
            if (fs > 4095 - sum) fail(E_CORRUPT, "playback block: explicit table %d: frequencies above 4095 in sum", x);
            T->f[s] = (u32)fs;
            sum += fs;
        }
        T->f[T->S - 1] = (u32)(4096 - sum);
    } else if (smax_byte >= 2) { /* parametric */
        T->S = smax_byte;
        u64 smax = (u64)T->S, z = rd_u8(r), d = rd_u8(r);
        if (!(1 <= z && 16 * z + smax - 1 <= 4096))
            fail(E_CORRUPT, "playback block: table %d: z = %llu for smax %llu (1 <= z, 16 z + smax - 1 <= 4096)",
                 x, (unsigned long long)z, (unsigned long long)smax);
        u64 f0 = 16 * z;
        u64 D = 65536 - (65536 * 16) / (16 + d * d);
        u64 w[126], W = 0;
        for (int s = 1; s < T->S; s++) {
            u64 lo, hi;
            int e;
            pb_symbol_range(s, &lo, &hi, &e);
            w[s] = pb_power(D, lo - 1) - pb_power(D, hi - 1);
            W += w[s];
        }
        /* W > 0: w_1 >= 65536 (6.12) */
        u64 sum = f0;
        T->f[0] = (u32)f0;
        for (int s = 1; s < T->S; s++) {
            u64 fs = 1 + (4096 - f0 - (smax - 1)) * w[s] / W;
            T->f[s] = (u32)fs;
            sum += fs;
        }
        T->f[1] = (u32)(T->f[1] + 4096 - sum); /* f_1 + 4096 - (f_0 + ... + f_(smax-1)) */
    }
    T->cum[0] = 0;
    for (int s = 0; s < T->S; s++) T->cum[s + 1] = T->cum[s] + T->f[s];
}

/* 6.12 rANS: four u32 states and the shared byte stream of the data after them. */
typedef struct {
    u32 x[4];
    const u8 *p, *end; /* the next byte of the rANS data, its end */
} Rans;

static void rans_init(Rans *ra, const u8 *data, size_t R)
{
    for (int j = 0; j < 4; j++) {
        ra->x[j] = le32(data + 4 * j);
        if (ra->x[j] < (1u << 23)) fail(E_CORRUPT, "playback block: rANS state %d = %u below 2^23", j, ra->x[j]);
    }
    ra->p = data + 16;
    ra->end = data + R;
}

/* One symbol with state j and table T (T->S >= 1: checked by the caller).  The symbols of
 * frequency 0 of an explicit table own no slot and are never found. */
static int rans_decode(Rans *ra, int j, const PbTable *T)
{
    u32 x = ra->x[j];
    u32 slot = x % 4096;
    int s = 0;
    while (!(T->cum[s] <= slot && slot < T->cum[s] + T->f[s])) s++; /* the slots are all taken */
    x = T->f[s] * (x >> 12) + slot - T->cum[s];
    while (x < (1u << 23)) {
        if (ra->p >= ra->end) fail(E_CORRUPT, "playback block: the rANS coders read past their data");
        x = (x << 8) | *ra->p++;
    }
    ra->x[j] = x;
    return s;
}

/* 6.12: the extra bits, read from the first byte on, each byte from its least significant
 * bit, a value's bits least significant first. */
typedef struct {
    const u8 *p;
    size_t len;
    u64 pos; /* bits read */
} BitRd;

static u64 read_extra(BitRd *br, int e)
{
    u64 v = 0;
    for (int i = 0; i < e; i++) {
        if (br->pos / 8 >= br->len) fail(E_CORRUPT, "playback block: the extra bits run past the payload");
        u64 bit = (br->p[br->pos / 8] >> (br->pos % 8)) & 1;
        v |= bit << i;
        br->pos++;
    }
    return v;
}

/* 6.12: the payload of a PLAYBACK block after the fields of 5.2 (`r` stands after them), to
 * the block's text.  The values go the way of 6.6 and 7.2 (write_lossy_text). */
static void decode_playback_block(Rd *r, const Clip *c, u32 n, const double *bstep, Buf *text,
                                  const char *eol)
{
    u32 C = c->C;
    signed char *sigma = xmalloc((size_t)n * C + 1);
    i64 *a = xmalloc(((size_t)n * C + 1) * sizeof *a);
    u64 nflips, E = decode_branch_events(r, c, n, sigma, a, &nflips);
    /* the modes, ceil(C / 2) bytes; with C odd the last byte's high half MUST be 0 */
    size_t nmb = ((size_t)C + 1) / 2;
    rd_need(r, nmb);
    const u8 *modes = r->p;
    r->p += nmb;
    if ((C & 1) && (modes[nmb - 1] >> 4)) fail(E_CORRUPT, "block: the unused half of the last mode byte is not 0");
    int *mode = xmalloc(((size_t)C + 1) * sizeof *mode);
    for (u32 ch = 0; ch < C; ch++) mode[ch] = playback_mode(modes, ch, n);
    /* the CONST channels' k, in channel order; every sample's value k * (0.5 * step) (6.6) */
    double *val = xmalloc((size_t)n * C * sizeof *val + 1); /* val[ch*n + t] */
    for (u32 ch = 0; ch < C; ch++) {
        if (mode[ch] != MODE_CONST) continue;
        i64 k = rd_svarint(r);
        double step = bstep[c->cls[ch]];
        for (u32 t = 0; t < n; t++) val[(size_t)ch * n + t] = (double)k * (0.5 * step);
    }
    /* the 70 tables */
    PbTable *T = xmalloc(PB_CONTEXTS * sizeof *T);
    for (int x = 0; x < PB_CONTEXTS; x++) read_pb_table(r, &T[x], x);
    /* R and the rANS data, then the extra bits to the end of the payload */
    u64 R = rd_varint(r);
    if (R < 16) fail(E_CORRUPT, "playback block: %llu bytes of rANS data (at least 16)", (unsigned long long)R);
    if (R > (u64)(r->end - r->p)) fail(E_CORRUPT, "playback block: rANS data past the payload");
    Rans ra;
    rans_init(&ra, r->p, (size_t)R);
    BitRd br = {r->p + R, (size_t)(r->end - r->p - R), 0};
    /* the residuals of the non-CONST channels in channel order, each channel's samples in the
     * coding order of its mode (6.5); residual i with state i mod 4 */
    u32 *ord = xmalloc((size_t)n * sizeof *ord);
    int *lev = xmalloc((size_t)n * sizeof *lev);
    u64 i = 0;
    for (u32 ch = 0; ch < C; ch++) {
        if (mode[ch] == MODE_CONST) continue;
        double step = bstep[c->cls[ch]];
        double *v = val + (size_t)ch * n;
        int kc = c->kind[ch] >= 3 ? CLS_ROT : CLS_POS; /* c = 0 rotation, 1 position */
        int prev = -1;                                 /* no previous symbol: h = 2 */
        coding_order(mode[ch], n, ord, lev);
        for (u32 o = 0; o < n; o++, i++) {
            u32 t = ord[o];
            int x = pb_context(kc, lev[o], prev);
            if (T[x].S == 0) fail(E_CORRUPT, "playback block: a residual in context %d, whose smax is 0", x);
            int s = rans_decode(&ra, (int)(i % 4), &T[x]);
            u64 lo, hi;
            int e;
            pb_symbol_range(s, &lo, &hi, &e);
            u64 u = lo + read_extra(&br, e);
            i64 res = (u % 2 == 0) ? (i64)(u / 2) : -(i64)((u + 1) / 2);
            double p = predict(mode[ch], t, lev[o], v, n);
            v[t] = p + (double)res * step;
            prev = s;
        }
    }
    /* after the last residual: every state 2^23, the rANS data used up, the extra bits ending
     * in the payload's last byte with its unused high bits zero */
    for (int j = 0; j < 4; j++)
        if (ra.x[j] != (1u << 23)) fail(E_CORRUPT, "playback block: rANS state %d ends at %u, not 2^23", j, ra.x[j]);
    if (ra.p != ra.end) fail(E_CORRUPT, "playback block: %zu bytes of rANS data left unread", (size_t)(ra.end - ra.p));
    /* with no extra bits at all this asks for no byte after the rANS data (our reading) */
    if ((br.pos + 7) / 8 != br.len)
        fail(E_CORRUPT, "playback block: the extra bits take %llu bytes, the payload has %zu after the rANS data",
             (unsigned long long)((br.pos + 7) / 8), br.len);
    if (br.pos % 8 && (br.p[br.len - 1] >> (br.pos % 8)) != 0)
        fail(E_CORRUPT, "playback block: unused high bits of the last byte not zero");
    if (getenv("REFDEC_DEBUG")) {
        int nused = 0, nexpl = 0;
        for (int x = 0; x < PB_CONTEXTS; x++) {
            nused += T[x].S > 0;
            nexpl += T[x].is_explicit;
        }
        fprintf(stderr, "refdec: playback block: %llu branch events (%llu flips), %llu residuals, %d tables "
                "(%d explicit), %llu rANS bytes, %llu extra bits\n", (unsigned long long)E,
                (unsigned long long)nflips, (unsigned long long)i, nused, nexpl, (unsigned long long)R,
                (unsigned long long)br.pos);
    }
    write_lossy_text(c, n, val, sigma, a, NULL, text, eol);
    free(T);
    free(ord);
    free(lev);
    free(mode);
    free(val);
    free(sigma);
    free(a);
}

/* ======================================================================================
 * BLOCK and MODEL_BLOCK (5.2): one block's text.
 * ==================================================================================== */

static u32 decode_block(const Clip *c, const Dict *D, const Section *s, u64 first_expected, Buf *text,
                        const char *eol)
{
    u8 *pl = load_payload(s);
    Rd r = {pl, pl + s->len, s->type == T_MODEL_BLOCK ? "MODEL_BLOCK" : "BLOCK"};
    u64 first = rd_varint(&r), n = rd_varint(&r);
    if (first != first_expected) fail(E_CORRUPT, "block starts at frame %llu, not %llu",
                                      (unsigned long long)first, (unsigned long long)first_expected);
    if (n < 1 || n > c->block_frames) fail(E_CORRUPT, "block of %llu frames (block_frames %u)",
                                           (unsigned long long)n, c->block_frames);
    check_memory(c, n, "a block");
    if (s->type == T_MODEL_BLOCK && (c->flags2 & F2_PLAYBACK)) fail(E_CORRUPT, "MODEL_BLOCK in a PLAYBACK clip");
    if (s->type == T_MODEL_BLOCK && (c->dict_id == 0 || (c->flags & F_LOSSLESS)))
        fail(E_CORRUPT, "MODEL_BLOCK in a clip without a dictionary or lossless");
    /* 5.2: with FK, the step scale byte s, q = s - 128 (every value valid); every channel uses
     * min(step F(q), largest step) of its class, step F(q) one binary64 multiplication */
    double bstep[255];
    int q = 0, capped = 0;
    if (c->flags & F_FK) q = (int)rd_u8(&r) - 128;
    for (int k = 0; k < c->K; k++) {
        if (c->flags & F_FK) {
            double scaled = c->step[k] * fk_F(q);
            bstep[k] = scaled < c->largest[k] ? scaled : c->largest[k];
            capped += scaled > c->largest[k];
        } else {
            bstep[k] = c->step[k];
        }
    }
    /* 5.2: with TRANSFORM, f64 g (2^-64 <= g <= 2^64, NaN failing it too), u8 L (0..15) and
     * u8 rho (0..63) */
    Transform tfs, *tf = NULL;
    if (c->flags & F_TRANSFORM) {
        tf = &tfs;
        tf->g = rd_f64(&r);
        tf->L = rd_u8(&r);
        tf->rho = rd_u8(&r);
        if (!(tf->g >= 0x1p-64 && tf->g <= 0x1p+64)) fail(E_CORRUPT, "block: transform step factor %g "
                                                         "outside 2^-64 .. 2^64", tf->g);
        if (tf->L > 15) fail(E_CORRUPT, "block: %d transform levels (0..15)", tf->L);
        if (tf->rho > 63) fail(E_CORRUPT, "block: reconstruction offset %d/64 (0..63)", tf->rho);
        transform_start(tf, (u32)n, c);
    }
    /* 5.2, 6.12: with PLAYBACK (no TRANSFORM, no MODEL_BLOCK: 5.1) the rest is the playback
     * coding, not range-coded data */
    if (c->flags2 & F2_PLAYBACK) {
        decode_playback_block(&r, c, (u32)n, bstep, text, eol);
        if (getenv("REFDEC_DEBUG"))
            fprintf(stderr, "refdec: block at %llu: %llu frames, step scale q %d (%d of %d classes at their largest "
                    "step), playback\n", (unsigned long long)s->off, (unsigned long long)n, q, capped, c->K);
        free(pl);
        return (u32)n;
    }

    RC rc;
    rc_init(&rc, r.p, r.end);
    Models *M = xmalloc(sizeof *M);
    models_init(M);
    signed char *sigma = xmalloc((size_t)n * c->C + 1);
    i64 *a = xmalloc(((size_t)n * c->C + 1) * sizeof *a);
    decode_branch_state(&rc, M, c, (u32)n, sigma, a);
    double **y = NULL;
    if (s->type == T_MODEL_BLOCK) {
        y = xcalloc((size_t)c->C + 1, sizeof *y);
        decode_sparse_model(&rc, M, c, D, (u32)n, y);
    }
    if (tf) decode_mixed_joints(&rc, M, c, tf); /* 6.11: after the model, before the channels */
    if (c->flags & F_LOSSLESS) decode_lossless_channels(&rc, M, c, (u32)n, sigma, a, text);
    else decode_lossy_channels(&rc, M, c, (u32)n, bstep, tf, sigma, a, y, text, eol);
    if (y) {
        for (u32 ch = 0; ch < c->C; ch++) free(y[ch]);
        free(y);
    }
    if (getenv("REFDEC_DEBUG"))
        fprintf(stderr, "refdec: block at %llu: %llu frames, step scale q %d (%d of %d classes at their largest "
                "step), %zu coded bytes left unread\n", (unsigned long long)s->off, (unsigned long long)n, q,
                capped, c->K, (size_t)(rc.end - rc.p));
    if (tf) {
        if (getenv("REFDEC_DEBUG"))
            fprintf(stderr, "refdec: transform: g %a, L %d (%d applied), rho %d/64; %d WAVELET channels, "
                    "%d with details, %d corrected; %d mixed joints (%d of their channels corrected)\n", tf->g, tf->L,
                    tf->J, tf->rho, tf->nwav, tf->ndet, tf->ncorr, tf->nmix, tf->nmixcorr);
        transform_end(tf);
    }
    free(M);
    free(sigma);
    free(a);
    free(pl);
    return (u32)n;
}

/* ======================================================================================
 * A clip: CLIP, its blocks, CLIP_END (5.1 - 5.3), and its decoded text (7).
 * ==================================================================================== */

typedef struct {
    size_t clip, end; /* indices into g_sec of its CLIP and CLIP_END */
} Group;

typedef struct {
    u64 B;
    u64 *bframes, *boff;
    u32 *bcrc;
    u64 total, orig_size, out_size;
    u32 head_crc, motion_crc;
    const u8 *tail;
    size_t tail_len;
    u8 *payload;
} ClipEnd;

static void clip_end_free(ClipEnd *e)
{
    free(e->payload);
    free(e->bframes);
    free(e->boff);
    free(e->bcrc);
}

static void parse_clip_end(const Section *s, ClipEnd *e)
{
    memset(e, 0, sizeof *e);
    e->payload = load_payload(s);
    Rd r = {e->payload, e->payload + s->len, "CLIP_END"};
    e->B = rd_varint(&r);
    if (e->B > s->len) fail(E_CORRUPT, "CLIP_END: %llu blocks", (unsigned long long)e->B);
    e->bframes = xmalloc((size_t)e->B * sizeof(u64) + 1);
    e->boff = xmalloc((size_t)e->B * sizeof(u64) + 1);
    e->bcrc = xmalloc((size_t)e->B * sizeof(u32) + 1);
    u64 off = 0, sum = 0;
    for (u64 i = 0; i < e->B; i++) {
        e->bframes[i] = rd_varint(&r);
        u64 d = rd_varint(&r);
        if (d == 0) fail(E_CORRUPT, "CLIP_END: block offset delta 0");
        if (d > UINT64_MAX - off) fail(E_CORRUPT, "CLIP_END: block offset overflows");
        off += d;
        e->boff[i] = off;
        e->bcrc[i] = rd_u32(&r);
        if (e->bframes[i] > UINT64_MAX - sum) fail(E_CORRUPT, "CLIP_END: frame count overflows");
        sum += e->bframes[i];
    }
    e->total = rd_varint(&r);
    if (e->total != sum) fail(E_CORRUPT, "CLIP_END: total frames is not the sum of the blocks'");
    e->orig_size = rd_varint(&r);
    e->out_size = rd_varint(&r);
    e->head_crc = rd_u32(&r);
    e->motion_crc = rd_u32(&r);
    e->tail = rd_bytes(&r, &e->tail_len);
    rd_done(&r);
}

/* Decode one group into `out` (the whole decoded text of the clip). */
static void decode_clip(const Group *g, int in_archive, Buf *out)
{
    Clip c;
    ClipEnd e;
    parse_clip(&g_sec[g->clip], &c);
    parse_clip_end(&g_sec[g->end], &e);

    /* 8: memory from the CLIP header, before any output */
    u64 n0 = c.block_frames;
    if ((c.flags & F_FRAMES_EXACT) && c.frames < n0) n0 = c.frames;
    check_memory(&c, n0, "the clip");

    /* 5.2: the dictionary the CLIP names, before any block */
    const Dict *D = NULL;
    if (c.dict_id != 0) {
        D = find_dict(c.dict_id);
        if (!D) fail(E_DICT, "the clip needs dictionary %08x, which was not given (-D FILE.sisd)", c.dict_id);
    }

    /* 5.1, 14.4: the prefix */
    u8 *prefix;
    if (c.flags & F_PREFIX_REF) {
        if (!in_archive) fail(E_CORRUPT, "PREFIX_REF in a plain file");
        const Section *rs = section_at(c.ref_off);
        if (!rs || rs->type != T_CLIP || rs->off >= c.off) fail(E_CORRUPT, "PREFIX_REF names no earlier CLIP");
        Clip rc;
        parse_clip(rs, &rc);
        if (rc.flags & F_PREFIX_REF) fail(E_CORRUPT, "PREFIX_REF to a CLIP with PREFIX_REF");
        u8 *base = decompress_prefix(&rc, NULL, 0);
        prefix = decompress_prefix(&c, base, (size_t)rc.P);
        free(base);
        clip_free(&rc);
    } else {
        prefix = decompress_prefix(&c, NULL, 0);
    }

    /* 5.3: the block index against the sections actually there */
    u64 nblocks = 0;
    for (size_t i = g->clip + 1; i < g->end; i++)
        if (g_sec[i].type == T_BLOCK || g_sec[i].type == T_MODEL_BLOCK) nblocks++;
    if (nblocks != e.B) fail(E_CORRUPT, "CLIP_END lists %llu blocks, the clip has %llu",
                             (unsigned long long)e.B, (unsigned long long)nblocks);

    /* 7: the header text */
    const char *eol = (c.flags & F_CRLF) ? "\r\n" : (c.flags & F_CR) ? "\r" : "\n";
    Buf head = {0};
    if (c.flags & F_LOSSLESS) {
        buf_put(&head, prefix, (size_t)c.P); /* 7.1: the prefix */
    } else {
        char num[32];
        buf_put(&head, prefix + c.skel_off, (size_t)c.skel_len); /* 7.2 */
        buf_puts(&head, "MOTION");
        buf_puts(&head, eol);
        snprintf(num, sizeof num, "%llu", (unsigned long long)e.total);
        buf_puts(&head, "Frames: ");
        buf_puts(&head, num);
        buf_puts(&head, eol);
        buf_puts(&head, "Frame Time: ");
        buf_put(&head, c.ftime, c.ftime_len);
        buf_puts(&head, eol);
    }
    if (crc32(head.p, head.n) != e.head_crc) fail(E_CORRUPT, "CRC of the decoded header text");
    free(prefix);

    /* the blocks, each checked against its index entry */
    buf_put(out, head.p, head.n);
    free(head.p);
    u32 motion_crc = 0;
    u64 frame = 0, bi = 0;
    for (size_t i = g->clip + 1; i < g->end; i++) {
        const Section *s = &g_sec[i];
        if (s->type != T_BLOCK && s->type != T_MODEL_BLOCK) continue;
        if (s->off != e.boff[bi]) fail(E_CORRUPT, "block %llu is not at the offset its index entry gives",
                                       (unsigned long long)bi);
        size_t start = out->n;
        u32 n = decode_block(&c, D, s, frame, out, eol);
        if (n != e.bframes[bi]) fail(E_CORRUPT, "block %llu holds %u frames, its index entry says %llu",
                                     (unsigned long long)bi, n, (unsigned long long)e.bframes[bi]);
        if (crc32(out->p + start, out->n - start) != e.bcrc[bi])
            fail(E_CORRUPT, "CRC of the decoded text of block %llu", (unsigned long long)bi);
        motion_crc = crc_update(motion_crc, out->p + start, out->n - start);
        frame += n;
        bi++;
    }
    if (!(c.flags & F_LOSSLESS) && e.tail_len) fail(E_CORRUPT, "a tail in a lossy clip");
    buf_put(out, e.tail, e.tail_len);
    motion_crc = crc_update(motion_crc, e.tail, e.tail_len);
    if (motion_crc != e.motion_crc) fail(E_CORRUPT, "CRC of the decoded motion text");
    if ((c.flags & F_FRAMES_EXACT) && c.frames != frame)
        fail(E_CORRUPT, "CLIP says %llu frames (FRAMES_EXACT), the blocks hold %llu",
             (unsigned long long)c.frames, (unsigned long long)frame);
    if (e.out_size != out->n) fail(E_CORRUPT, "decoded size %zu, CLIP_END says %llu", out->n,
                                   (unsigned long long)e.out_size);
    if ((c.flags & F_LOSSLESS) && e.orig_size != out->n)
        fail(E_CORRUPT, "lossless clip: original size is not the decoded size");
    clip_free(&c);
    clip_end_free(&e);
}

/* ======================================================================================
 * Layout (4), END (5.4), ARCHIVE_INDEX (5.6) and paths (14.1).
 * ==================================================================================== */

static Group *g_groups;
static size_t g_ngroups;
static int g_archive;
static size_t g_index; /* section index of ARCHIVE_INDEX */

/* 14.1: 1 to 4096 bytes, components separated by '/', none empty, "." or "..", no backslash,
 * no byte below 0x20 nor 0x7F.  Whether the bytes are well-formed UTF-8 is not checked:
 * unsisrz does not check it either (README, gaps). */
static int valid_path(const u8 *p, size_t len)
{
    if (len < 1 || len > 4096) return 0;
    size_t start = 0; /* of the current component */
    for (size_t i = 0; i <= len; i++) {
        if (i < len && (p[i] < 0x20 || p[i] == 0x7F || p[i] == '\\')) return 0;
        if (i < len && p[i] != '/') continue;
        size_t cl = i - start; /* the component p[start .. i) */
        if (cl == 0) return 0;
        if (cl == 1 && p[start] == '.') return 0;
        if (cl == 2 && p[start] == '.' && p[start + 1] == '.') return 0;
        start = i + 1;
    }
    return 1;
}

/* Check the order of sections (4) and find the groups, END and the archive index.
 *   plain file:  [DICTIONARY...] CLIP {BLOCK|MODEL_BLOCK} CLIP_END END
 *   archive:     [DICTIONARY...] group... ARCHIVE_INDEX END,  group = CLIP {blocks} CLIP_END
 * Unknown optional sections (T_SKIPPED) may stand, as unsisrz accepts them (SPEC.md 4 only
 * names "between CLIP_END and END"): in a plain file anywhere before END; in an archive only
 * inside a group (the groups of 5.6 follow one another with nothing between them). */
static void check_layout(void)
{
    size_t i = 0, ndict = 0, cap = 0;
    for (;; i++) { /* DICTIONARY sections (5.5), at most 16 (8) */
        while (i < g_nsec && g_sec[i].type == T_SKIPPED) i++;
        if (i >= g_nsec || g_sec[i].type != T_DICTIONARY) break;
        if (++ndict > 16) fail(E_UNSUP, "more than 16 DICTIONARY sections"); /* class as unsisrz */
        u8 *pl = load_payload(&g_sec[i]);
        g_dict[g_ndict++] = parse_dict(pl, g_sec[i].len, "DICTIONARY section");
        free(pl);
    }
    size_t skipped_before = 0; /* unknown optional sections before the first CLIP */
    for (size_t j = 0; j < i; j++) skipped_before += g_sec[j].type == T_SKIPPED;
    while (i < g_nsec && g_sec[i].type == T_CLIP) {
        Group g = {i, 0};
        i++;
        while (i < g_nsec && (g_sec[i].type == T_BLOCK || g_sec[i].type == T_MODEL_BLOCK ||
                              g_sec[i].type == T_SKIPPED)) i++;
        if (i >= g_nsec || g_sec[i].type != T_CLIP_END) fail(E_CORRUPT, "a clip without its CLIP_END");
        g.end = i++;
        if (g_ngroups == cap) {
            cap = cap ? 2 * cap : 8;
            g_groups = realloc(g_groups, cap * sizeof *g_groups);
            if (!g_groups) fail(E_MEM, "out of memory");
        }
        g_groups[g_ngroups++] = g;
    }
    if (g_ngroups == 0) fail(E_CORRUPT, "no CLIP section");
    g_archive = i < g_nsec && g_sec[i].type == T_ARCHIVE_INDEX;
    if (g_archive) g_index = i++;
    else while (i < g_nsec && g_sec[i].type == T_SKIPPED) i++; /* 4: between CLIP_END and END */
    if (i != g_nsec - 1 || g_sec[i].type != T_END) fail(E_CORRUPT, "sections out of order (%s at offset %llu)",
        i < g_nsec ? "unexpected section" : "no END", (unsigned long long)(i < g_nsec ? g_sec[i].off : 0));
    if (!g_archive && g_ngroups != 1) fail(E_CORRUPT, "several clips without an ARCHIVE_INDEX");
    if (g_archive && skipped_before) fail(E_CORRUPT, "a section between the DICTIONARY sections and the first clip");

    /* 5.4: END */
    const Section *es = &g_sec[g_nsec - 1];
    if (es->len != 16) fail(E_CORRUPT, "END payload of %u bytes", es->len);
    u8 *pl = load_payload(es);
    u64 off = le64(pl), count = le64(pl + 8);
    free(pl);
    const Section *target = section_at(off);
    if (!target) fail(E_CORRUPT, "END points at no section");
    if (g_archive) {
        if (target != &g_sec[g_index]) fail(E_CORRUPT, "END does not name the ARCHIVE_INDEX");
        if (count != g_ngroups) fail(E_CORRUPT, "END counts %llu clips, the file holds %zu",
                                     (unsigned long long)count, g_ngroups);
    } else {
        if (target != &g_sec[g_groups[0].end]) fail(E_CORRUPT, "END does not name the CLIP_END");
        if (count != 1) fail(E_CORRUPT, "END counts %llu clips in a plain file", (unsigned long long)count);
    }
}

typedef struct {
    u64 clip_off, end_rel, end_size, frames, channels, orig_size, out_size;
    const u8 *path; size_t path_len;
    const u8 *ftime; size_t ftime_len;
} Entry;

static Entry *g_entries;
static u8 *g_index_payload;

/* 5.6: read the index and check it against the groups, their CLIPs and CLIP_ENDs. */
static void check_archive_index(void)
{
    const Section *s = &g_sec[g_index];
    g_index_payload = load_payload(s);
    Rd r = {g_index_payload, g_index_payload + s->len, "ARCHIVE_INDEX"};
    u64 n = rd_varint(&r);
    if (n != g_ngroups) fail(E_CORRUPT, "ARCHIVE_INDEX lists %llu clips, END %zu", (unsigned long long)n, g_ngroups);
    if (n > 100000000) fail(E_CORRUPT, "more than 10^8 clips");
    g_entries = xcalloc((size_t)n, sizeof *g_entries);
    for (u64 i = 0; i < n; i++) {
        Entry *en = &g_entries[i];
        en->clip_off = rd_varint(&r);
        en->end_rel = rd_varint(&r);
        en->end_size = rd_varint(&r);
        en->frames = rd_varint(&r);
        en->channels = rd_varint(&r);
        en->orig_size = rd_varint(&r);
        en->out_size = rd_varint(&r);
        en->path = rd_bytes(&r, &en->path_len);
        en->ftime = rd_bytes(&r, &en->ftime_len);
        if (!valid_path(en->path, en->path_len)) fail(E_CORRUPT, "clip %llu: path outside the rules of 14.1",
                                                      (unsigned long long)i);
        for (u64 j = 0; j < i; j++)
            if (g_entries[j].path_len == en->path_len && !memcmp(g_entries[j].path, en->path, en->path_len))
                fail(E_CORRUPT, "two clips with the same path");
    }
    rd_done(&r);
    /* the groups follow one another: the first right after the DICTIONARY sections, each next
     * where the previous one's CLIP_END ends, the last one ending where ARCHIVE_INDEX starts */
    u64 expect = g_groups[0].clip == 0 ? 16 : g_sec[g_groups[0].clip - 1].off + 16 + g_sec[g_groups[0].clip - 1].len;
    for (u64 i = 0; i < n; i++) {
        const Entry *en = &g_entries[i];
        const Group *g = &g_groups[i];
        const Section *cs = &g_sec[g->clip], *es = &g_sec[g->end];
        if (en->clip_off != expect || cs->off != expect) fail(E_CORRUPT, "clip %llu does not start where it should",
                                                              (unsigned long long)i);
        if (en->end_rel > UINT64_MAX - en->clip_off || en->clip_off + en->end_rel != es->off ||
            en->end_size != 16 + (u64)es->len)
            fail(E_CORRUPT, "clip %llu: its CLIP_END is not where the index says", (unsigned long long)i);
        expect = es->off + 16 + es->len;
    }
    if (expect != s->off) fail(E_CORRUPT, "the last clip does not end where ARCHIVE_INDEX starts");
}

/* 5.6: "when it reads a clip, that its sections are where and what the entry says".  Like
 * unsisrz, this is checked for the clip read (for -l: every clip), not for the others, and the
 * entry's frame-time text is not compared with the CLIP's (SPEC.md: "as in its CLIP"). */
static void check_entry(size_t i)
{
    const Entry *en = &g_entries[i];
    Clip c;
    ClipEnd e;
    parse_clip(&g_sec[g_groups[i].clip], &c);
    parse_clip_end(&g_sec[g_groups[i].end], &e);
    if (en->frames != e.total || en->channels != c.C || en->orig_size != e.orig_size ||
        en->out_size != e.out_size)
        fail(E_CORRUPT, "clip %zu: the index entry does not match its CLIP / CLIP_END", i);
    if (en->path_len != c.name_len || memcmp(en->path, c.name, c.name_len))
        fail(E_CORRUPT, "clip %zu: the index path is not the CLIP's name", i);
    clip_free(&c);
    clip_end_free(&e);
}

/* ======================================================================================
 * main
 * ==================================================================================== */

static void usage(void)
{
    fprintf(stderr,
            "usage: refdec [-c] [-D DICT.sisd|dictionary.csv]... [--memlimit BYTES] FILE.sisr\n"
            "       refdec [-c] [-D DICT]... --clip PATH FILE.sisr\n"
            "       refdec -l FILE.sisr\n");
    exit(1);
}

int main(int argc, char **argv)
{
    const char *file = NULL, *clip = NULL;
    const char *dicts[64];
    int ndicts = 0, list = 0;
    crc_init();
    for (int e = 0; e <= 40; e++) g_p10[e] = pow10_exact(e);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-c")) continue; /* always standard output */
        else if (!strcmp(a, "-l")) list = 1;
        else if (!strcmp(a, "-D") && i + 1 < argc && ndicts < 64) dicts[ndicts++] = argv[++i];
        else if (!strcmp(a, "--clip") && i + 1 < argc) clip = argv[++i];
        else if (!strcmp(a, "--memlimit") && i + 1 < argc) g_memlimit = strtoull(argv[++i], NULL, 10);
        else if (a[0] == '-' && a[1]) usage();
        else if (!file) file = a;
        else usage();
    }
    if (!file) usage();
    g_file = file;
    g_in = fopen(file, "rb");
    if (!g_in) fail(E_USAGE, "cannot open: %s", strerror(errno));

    check_file_header();  /* 3 */
    scan_sections();      /* 4 */
    check_layout();       /* 4, 5.4, DICTIONARY sections (5.5) */
    for (int i = 0; i < ndicts; i++) load_dict_file(dicts[i]); /* after the file's own (5.5) */
    if (g_archive) check_archive_index(); /* 5.6 */

    if (list) {
        for (size_t i = 0; i < g_ngroups; i++) {
            if (g_archive) {
                check_entry(i);
                fwrite(g_entries[i].path, 1, g_entries[i].path_len, stdout);
            } else {
                Clip c;
                parse_clip(&g_sec[g_groups[i].clip], &c);
                fwrite(c.name, 1, c.name_len, stdout);
                clip_free(&c);
            }
            fputc('\n', stdout);
        }
        return fflush(stdout) == 0 ? 0 : 1;
    }

    size_t which = 0;
    if (g_archive) {
        if (!clip) fail(E_USAGE, "an archive: name a clip with --clip PATH (see -l)");
        which = g_ngroups;
        for (size_t i = 0; i < g_ngroups; i++)
            if (g_entries[i].path_len == strlen(clip) && !memcmp(g_entries[i].path, clip, strlen(clip))) which = i;
        if (which == g_ngroups) fail(E_USAGE, "no clip %s in the archive", clip);
        check_entry(which);
    } else if (clip) {
        fail(E_USAGE, "--clip: not an archive");
    }
    Buf out = {0};
    decode_clip(&g_groups[which], g_archive, &out);
    if (fwrite(out.p, 1, out.n, stdout) != out.n || fflush(stdout) != 0) {
        fprintf(stderr, "refdec: write error\n");
        return 1;
    }
    free(out.p);
    return 0;
}
