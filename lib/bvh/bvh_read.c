/*
 * bvh_read.c - streaming BVH reader (see bvh.h for the contract).
 *
 * Design:
 *   - One fixed 64 KiB input buffer, refilled with fread.  Before a motion token is parsed the
 *     buffer is compacted so that at least BVH_MAX_TOKEN + 1 bytes (or the rest of the file)
 *     are contiguous: a token never straddles a refill, and a longer token is an error anyway.
 *     A sentinel blank after the data lets the hot loops run without end checks inside tokens.
 *   - Header (everything before the first motion value): parsed byte by byte (it is small), every
 *     consumed byte appended to h->prefix, so the prefix is byte exact by construction.  The
 *     hierarchy is parsed iteratively with an explicit stack (no recursion: a 1000-level file
 *     cannot overflow the C stack).  Names are "the rest of the line" (BVH.md 1.5).
 *   - Motion: a stream of whitespace-separated tokens; frame = C consecutive values, whatever
 *     the line breaks.  Whitespace runs are copied with memcpy into the block text (or, without
 *     text, into a small bounded buffer kept only to report the tail).
 *   - Numbers: own decimal scanner into a uint64 mantissa + decimal exponent; when the mantissa
 *     is <= 2^53 and |exp10| <= 22 both operands are exact doubles, so one IEEE multiplication or
 *     division gives the correctly rounded result, i.e. exactly what strtod returns.  Otherwise
 *     strtod on a NUL-terminated copy.  The scanner also defines the accepted syntax: strtod
 *     decimal syntax only (no hex floats, no nan/inf spellings, no locale comma).
 *   - Line/column: 1-based; CR, LF and CRLF are each one line break; columns count bytes, and a
 *     UTF-8 BOM does not count.  Errors are "name:line:col: message", kept in r->msg; the first
 *     error is sticky.
 */
#include "bvh.h"

#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"

#define RD_BUF (64u << 10)
/* Without block text, the whitespace after the last token is kept up to this size so that
 * sisri_bvh_reader_tail() can still return it; beyond, the tail is reported as unavailable (NULL). */
#define PEND_MAX (64u << 10)

/* Exact fast path needs plain double evaluation (no x87 extended precision). */
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#define BVH_FAST_PATH 0
#else
#define BVH_FAST_PATH 1
#endif

enum { ST_START, ST_MOTION, ST_DONE, ST_ERROR };
enum { NUM_OK = 0, NUM_BAD, NUM_NAN, NUM_INF, NUM_LONG };

/* Byte classes: 0 token byte, 1 blank (space, tab, VT, FF), 2 LF, 3 CR. */
static const unsigned char cls[256] = {
    ['\t'] = 1, ['\v'] = 1, ['\f'] = 1, [' '] = 1, ['\n'] = 2, ['\r'] = 3,
};

static const double pow10tab[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                    1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                    1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

struct bvh_reader {
    FILE *in;
    char *name;
    unsigned char *buf; /* RD_BUF + 1 bytes; buf[len] is a blank sentinel */
    size_t len, pos;
    int eof;
    uint64_t base;       /* file offset of buf[0] */
    uint64_t line;       /* current line (1-based) */
    uint64_t line_start; /* file offset of the first byte of the current line */
    int prev_cr;         /* last byte consumed was CR (so a LF now is not a new line) */
    int state;
    int err;
    int nch;

    /* header */
    bvh_header *h;
    size_t prefix_cap;
    size_t node_cap;
    char word[BVH_MAX_TOKEN + 1];
    size_t wlen;
    int wlong, weof;
    uint64_t wline, wcol, wabs, wls; /* position of the word; line start at that time */
    char namebuf[BVH_MAX_NAME + 1];
    int stack[BVH_MAX_DEPTH];
    unsigned char sflags[BVH_MAX_DEPTH];

    /* motion */
    uint64_t values_total;
    uint64_t last_line, last_abs, last_ls; /* end of the last token (incomplete-frame message) */
    char *pend;
    size_t pend_len, pend_cap;
    uint64_t pend_total;
    char *tail;
    size_t tail_len;
    int tail_lost;
    const double *max_abs, *bound; /* sisri_bvh_reader_set_limits: per channel, or NULL */

    char msg[1024];
};

/* ------------------------------------------------------------------ errors */

#if defined(__GNUC__) || defined(__clang__)
#define BVH_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define BVH_PRINTF(f, a)
#endif

static int fail_at(bvh_reader *r, int code, uint64_t line, uint64_t col, const char *fmt, ...)
    BVH_PRINTF(5, 6);

static int fail_at(bvh_reader *r, int code, uint64_t line, uint64_t col, const char *fmt, ...)
{
    if (r->err)
        return r->err; /* the first error wins */
    int n = snprintf(r->msg, sizeof r->msg, "%s:%llu:%llu: ", r->name, (unsigned long long)line,
                     (unsigned long long)col);
    if (n < 0)
        n = 0;
    if ((size_t)n < sizeof r->msg) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(r->msg + n, sizeof r->msg - (size_t)n, fmt, ap);
        va_end(ap);
    }
    r->err = code;
    r->state = ST_ERROR;
    return code;
}

static uint64_t cur_col(const bvh_reader *r)
{
    return r->base + r->pos - r->line_start + 1;
}

static int io_fail(bvh_reader *r, int e)
{
    if (r->err)
        return r->err;
    snprintf(r->msg, sizeof r->msg, "%s: read error: %s", r->name, strerror(e ? e : EIO));
    r->err = SISR_E_IO;
    r->state = ST_ERROR;
    return SISR_E_IO;
}

static int nomem(bvh_reader *r)
{
    if (r->err)
        return r->err;
    snprintf(r->msg, sizeof r->msg, "%s: out of memory", r->name);
    r->err = SISR_E_NOMEM;
    r->state = ST_ERROR;
    return SISR_E_NOMEM;
}

/* Printable excerpt of a token for messages: at most 40 bytes, control bytes as '?'. */
static const char *excerpt(char *dst, size_t cap, const unsigned char *s, size_t n)
{
    size_t k = 0, lim = n < 40 ? n : 40;
    for (size_t i = 0; i < lim && k + 4 < cap; i++)
        dst[k++] = (s[i] < 0x20 || s[i] == 0x7f) ? '?' : (char)s[i];
    if (lim < n && k + 4 < cap) {
        memcpy(dst + k, "...", 3);
        k += 3;
    }
    dst[k] = 0;
    return dst;
}

/* ------------------------------------------------------------------ input buffer */

/* Move the unread bytes to the start and read more.  Returns 0 or SISR_E_IO. */
static int refill(bvh_reader *r)
{
    if (r->eof)
        return 0;
    if (r->pos > 0) {
        memmove(r->buf, r->buf + r->pos, r->len - r->pos);
        r->base += r->pos;
        r->len -= r->pos;
        r->pos = 0;
    }
    size_t want = RD_BUF - r->len;
    size_t n = want ? fread(r->buf + r->len, 1, want, r->in) : 0;
    if (n < want) {
        if (ferror(r->in))
            return io_fail(r, errno);
        r->eof = 1; /* stdio fread only returns short at end of file or on error */
    }
    r->len += n;
    r->buf[r->len] = ' ';
    return 0;
}

/* ------------------------------------------------------------------ numbers */

static int tok_is_nan_inf(const unsigned char *s, size_t n)
{
    size_t i = 0;
    if (i < n && (s[i] == '+' || s[i] == '-'))
        i++;
    if (n - i < 3)
        return NUM_BAD;
    char a = (char)(s[i] | 0x20), b = (char)(s[i + 1] | 0x20), c = (char)(s[i + 2] | 0x20);
    if (a == 'n' && b == 'a' && c == 'n')
        return NUM_NAN;
    if (a == 'i' && b == 'n' && c == 'f')
        return NUM_INF;
    return NUM_BAD;
}

/*
 * Scan a number at s.  The byte after the token must be a non-number byte (sentinel blank or
 * NUL), so no end pointer is needed.  Returns the end of what was scanned; *st tells whether
 * the scanned text is a finite number.  The caller checks that the end is the token's end.
 */
static inline const unsigned char *scan_number(const unsigned char *s, double *out, int *st)
{
    const unsigned char *start = s;
    int neg = 0, any = 0, slow = 0, nd = 0, dexp = 0;
    uint64_t m = 0;
    unsigned d;

    if (*s == '-') {
        neg = 1;
        s++;
    } else if (*s == '+') {
        s++;
    }
    while (*s == '0') {
        s++;
        any = 1;
    }
    while ((d = (unsigned)*s - '0') < 10) {
        if (nd < 19) {
            m = m * 10 + d;
            nd++;
        } else {
            slow = 1; /* more than 19 significant digits: strtod */
        }
        s++;
        any = 1;
    }
    if (*s == '.') {
        s++;
        if (nd == 0)
            while (*s == '0') {
                s++;
                dexp--;
                any = 1;
            }
        while ((d = (unsigned)*s - '0') < 10) {
            if (nd < 19) {
                m = m * 10 + d;
                nd++;
                dexp--;
            } else {
                slow = 1;
            }
            s++;
            any = 1;
        }
    }
    if (!any) {
        *st = NUM_BAD;
        return s;
    }
    if (*s == 'e' || *s == 'E') {
        const unsigned char *e = s + 1;
        int eneg = 0, ev = 0;
        if (*e == '-') {
            eneg = 1;
            e++;
        } else if (*e == '+') {
            e++;
        }
        if ((unsigned)*e - '0' >= 10) {
            *st = NUM_BAD; /* "1e", "1e+": strtod would stop before the 'e' */
            return s;
        }
        while ((d = (unsigned)*e - '0') < 10) {
            if (ev < 100000) /* saturate: tokens are at most 512 bytes, so no overflow below */
                ev = ev * 10 + (int)d;
            e++;
        }
        dexp += eneg ? -ev : ev;
        s = e;
    }
    *st = NUM_OK;
    if (m == 0 && !slow) {
        *out = neg ? -0.0 : 0.0;
        return s;
    }
#if BVH_FAST_PATH
    if (!slow && m <= (UINT64_C(1) << 53) && dexp >= -22 && dexp <= 22) {
        double v = (double)m; /* exact */
        v = dexp < 0 ? v / pow10tab[-dexp] : v * pow10tab[dexp];
        *out = neg ? -v : v;
        return s;
    }
#endif
    size_t n = (size_t)(s - start);
    if (n > BVH_MAX_TOKEN) {
        *st = NUM_LONG;
        return s;
    }
    char tmp[BVH_MAX_TOKEN + 1];
    memcpy(tmp, start, n);
    tmp[n] = 0;
    char *endp;
    double v = strtod(tmp, &endp);
    if (endp != tmp + n)
        *st = NUM_BAD; /* only with a locale whose decimal point is not '.' */
    else if (isinf(v))
        *st = NUM_INF; /* overflow (1e999); underflow to 0 or a subnormal is accepted */
    *out = v;
    return s;
}

/* Parse the NUL-terminated word buffer as a number.  Returns NUM_*. */
static int word_number(bvh_reader *r, double *out)
{
    if (r->wlong)
        return NUM_LONG;
    if (r->wlen == 0)
        return NUM_BAD;
    int st;
    const unsigned char *w = (const unsigned char *)r->word;
    const unsigned char *e = scan_number(w, out, &st);
    if (st == NUM_OK && e != w + r->wlen)
        st = NUM_BAD;
    if (st == NUM_BAD)
        st = tok_is_nan_inf(w, r->wlen);
    return st;
}

/* ------------------------------------------------------------------ header bytes */

static int hpeek(bvh_reader *r)
{
    if (r->pos == r->len) {
        if (r->eof || refill(r) < 0 || r->pos == r->len)
            return -1;
    }
    return r->buf[r->pos];
}

/* Consume buf[pos] (which hpeek has made available) into the prefix. */
static int hadv(bvh_reader *r)
{
    bvh_header *h = r->h;
    unsigned char c = r->buf[r->pos];
    if (h->prefix_len + 1 >= r->prefix_cap) {
        if (h->prefix_len >= BVH_MAX_HEADER)
            return fail_at(r, SISR_E_LIMIT, r->line, cur_col(r),
                           "the header (text before the first motion value) is longer than "
                           "%u bytes",
                           (unsigned)BVH_MAX_HEADER);
        size_t nc = r->prefix_cap ? r->prefix_cap * 2 : 4096;
        if (nc > (size_t)BVH_MAX_HEADER + 1)
            nc = (size_t)BVH_MAX_HEADER + 1;
        char *p = realloc(h->prefix, nc);
        if (!p)
            return nomem(r);
        h->prefix = p;
        r->prefix_cap = nc;
    }
    h->prefix[h->prefix_len++] = (char)c;
    uint64_t abs = r->base + r->pos;
    r->pos++;
    if (c == '\r') {
        r->line++;
        r->prev_cr = 1;
        r->line_start = abs + 1;
    } else if (c == '\n') {
        if (!r->prev_cr)
            r->line++;
        r->prev_cr = 0;
        r->line_start = abs + 1;
    } else {
        r->prev_cr = 0;
    }
    return 0;
}

/* Skip whitespace; with newlines == 0 only blanks (stays on the line). */
static int skip_ws(bvh_reader *r, int newlines)
{
    int c;
    while ((c = hpeek(r)) >= 0 && cls[c] != 0 && (newlines || cls[c] == 1))
        if (hadv(r) < 0)
            return r->err;
    return r->err;
}

/* Read one word: a run of non-whitespace bytes other than braces, or a single brace.
 * newlines == 0: the word must be on the current line (else an empty word).
 * Words longer than BVH_MAX_TOKEN are consumed whole, truncated, flagged wlong. */
static int read_word(bvh_reader *r, int newlines)
{
    if (skip_ws(r, newlines) < 0)
        return r->err;
    r->wlen = 0;
    r->wlong = 0;
    r->wline = r->line;
    r->wcol = cur_col(r);
    r->wabs = r->base + r->pos;
    r->wls = r->line_start;
    int c = hpeek(r);
    r->weof = c < 0;
    if (r->err)
        return r->err;
    if (c == '{' || c == '}') {
        r->word[r->wlen++] = (char)c;
        if (hadv(r) < 0)
            return r->err;
    } else {
        while (c >= 0 && cls[c] == 0 && c != '{' && c != '}') {
            if (r->wlen < BVH_MAX_TOKEN)
                r->word[r->wlen++] = (char)c;
            else
                r->wlong = 1;
            if (hadv(r) < 0)
                return r->err;
            c = hpeek(r);
        }
    }
    r->word[r->wlen] = 0;
    return r->err;
}

static int lower(int c)
{
    return (c >= 'A' && c <= 'Z') ? c + 32 : c;
}

/* Case-insensitive: does the word equal kw (lower case)? */
static int word_is(const bvh_reader *r, const char *kw)
{
    size_t n = strlen(kw);
    if (r->wlen != n || r->wlong)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)r->word[i]) != kw[i])
            return 0;
    return 1;
}

/* Case-insensitive prefix test; returns the length of kw if the word starts with it. */
static size_t word_starts(const bvh_reader *r, const char *kw)
{
    size_t n = strlen(kw);
    if (r->wlen < n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)r->word[i]) != kw[i])
            return 0;
    return n;
}

/* "expected X" at the current word, with the word or "end of file" shown. */
static int fail_word(bvh_reader *r, int code, const char *what)
{
    if (r->weof)
        return fail_at(r, code, r->wline, r->wcol, "expected %s, found end of file", what);
    return fail_at(r, code, r->wline, r->wcol, "expected %s", what);
}

static int fail_found(bvh_reader *r, int code, const char *what)
{
    char ex[64];
    if (r->weof)
        return fail_at(r, code, r->wline, r->wcol, "expected %s, found end of file", what);
    return fail_at(r, code, r->wline, r->wcol, "expected %s, found '%s'", what,
                   excerpt(ex, sizeof ex, (const unsigned char *)r->word, r->wlen));
}

/* Report a bad number in the word buffer (st from word_number). */
static int fail_number(bvh_reader *r, int st, const char *what)
{
    if (st == NUM_NAN)
        return fail_at(r, SISR_E_BVH_VALUE, r->wline, r->wcol, "NaN is not a valid value");
    if (st == NUM_INF)
        return fail_at(r, SISR_E_BVH_VALUE, r->wline, r->wcol, "infinite value");
    if (st == NUM_LONG)
        return fail_at(r, SISR_E_LIMIT, r->wline, r->wcol, "number longer than %d bytes",
                       BVH_MAX_TOKEN);
    return fail_found(r, SISR_E_BVH_SYNTAX, what);
}

/* The rest of the line after a ROOT/JOINT/End Site keyword: trimmed, without an optional
 * trailing '{' (then *brace = 1).  The line break itself is not consumed. */
static int read_name(bvh_reader *r, char **out, int *brace)
{
    size_t n = 0;
    int over = 0, brace_beyond = 0, c;
    uint64_t line = r->line, col;
    if (skip_ws(r, 0) < 0)
        return r->err;
    col = cur_col(r);
    /* Bytes past BVH_MAX_NAME are not stored: if they are all blanks (plus one '{') the
     * trimmed name still fits, otherwise the name is too long. */
    while ((c = hpeek(r)) >= 0 && c != '\r' && c != '\n') {
        if (n < BVH_MAX_NAME)
            r->namebuf[n++] = (char)c;
        else if (cls[c] == 1)
            ;
        else if (c == '{' && !brace_beyond)
            brace_beyond = 1;
        else
            over = 1;
        if (hadv(r) < 0)
            return r->err;
    }
    if (r->err)
        return r->err;
    if (over)
        return fail_at(r, SISR_E_LIMIT, line, col, "joint name longer than %d bytes",
                       BVH_MAX_NAME);
    while (n > 0 && cls[(unsigned char)r->namebuf[n - 1]] == 1)
        n--;
    *brace = brace_beyond;
    if (!brace_beyond && n > 0 && r->namebuf[n - 1] == '{') {
        *brace = 1;
        n--;
        while (n > 0 && cls[(unsigned char)r->namebuf[n - 1]] == 1)
            n--;
    }
    char *s = malloc(n + 1);
    if (!s)
        return nomem(r);
    memcpy(s, r->namebuf, n);
    s[n] = 0;
    *out = s;
    return 0;
}

/* ------------------------------------------------------------------ hierarchy */

enum { F_OFFSET = 1, F_CHANNELS = 2, F_CHILD = 4, F_END = 8 };

static const char *const chan_names[6] = {"xposition", "yposition", "zposition",
                                          "xrotation", "yrotation", "zrotation"};

static int new_node(bvh_reader *r, int sp, int kind /* 0 root, 1 joint, 2 end site */)
{
    bvh_header *h = r->h;
    uint64_t line = r->wline, col = r->wcol;
    if (h->nnodes >= BVH_MAX_JOINTS)
        return fail_at(r, SISR_E_LIMIT, line, col, "more than %d joints and End Sites",
                       BVH_MAX_JOINTS);
    if (sp + 1 > BVH_MAX_DEPTH)
        return fail_at(r, SISR_E_LIMIT, line, col, "joints nested deeper than %d levels",
                       BVH_MAX_DEPTH);
    if (kind == 2 && word_is(r, "end")) {
        /* "End Site": any blanks between the words ("EndSite" is handled by the caller) */
        if (read_word(r, 0) < 0)
            return r->err;
        if (!word_is(r, "site"))
            return fail_word(r, SISR_E_BVH_SYNTAX, "Site after End");
    }
    int n = h->nnodes;
    if ((size_t)n >= r->node_cap) {
        size_t nc = r->node_cap ? r->node_cap * 2 : 64;
        bvh_node *p = realloc(h->nodes, nc * sizeof *p);
        if (!p)
            return nomem(r);
        h->nodes = p;
        r->node_cap = nc;
    }
    bvh_node *nd = &h->nodes[n];
    memset(nd, 0, sizeof *nd);
    nd->parent = sp ? r->stack[sp - 1] : -1;
    nd->depth = sp;
    nd->is_end_site = kind == 2;
    nd->first_channel = h->nchannels;
    h->nnodes++; /* counted now so that sisri_bvh_header_free frees the name on error */
    int brace = 0;
    if (read_name(r, &nd->name, &brace) < 0)
        return r->err;
    if (!brace) {
        if (read_word(r, 1) < 0)
            return r->err;
        if (!word_is(r, "{"))
            return fail_word(r, SISR_E_BVH_SYNTAX, "{");
    }
    if (kind == 0)
        h->nroots++;
    if (kind != 2)
        h->njoints++;
    r->stack[sp] = n;
    r->sflags[sp] = kind == 2 ? F_END : 0;
    return 0;
}

static int parse_offset(bvh_reader *r, bvh_node *nd)
{
    for (int i = 0; i < 3; i++) {
        if (read_word(r, 1) < 0)
            return r->err;
        int st = word_number(r, &nd->offset[i]);
        if (st != NUM_OK)
            return fail_number(r, st, "3 numbers after OFFSET");
    }
    return 0;
}

static int parse_channels(bvh_reader *r, bvh_node *nd, int end_site)
{
    bvh_header *h = r->h;
    if (read_word(r, 1) < 0)
        return r->err;
    int n = -1;
    if (r->wlen == 1 && r->word[0] >= '0' && r->word[0] <= '6')
        n = r->word[0] - '0';
    if (n < 0)
        return fail_found(r, SISR_E_BVH_SYNTAX, "a channel count from 0 to 6");
    if (end_site && n != 0)
        return fail_found(r, SISR_E_BVH_SYNTAX, "0 channels in an End Site");
    if ((long)h->nchannels + n > BVH_MAX_CHANNELS)
        return fail_at(r, SISR_E_LIMIT, r->wline, r->wcol, "more than %d channels per frame",
                       BVH_MAX_CHANNELS);
    for (int i = 0; i < n; i++) {
        if (read_word(r, 1) < 0)
            return r->err;
        int k = 0;
        while (k < 6 && !word_is(r, chan_names[k]))
            k++;
        if (k == 6)
            return fail_found(r, SISR_E_BVH_SYNTAX,
                              "a channel name (Xposition, Yposition, Zposition, Xrotation, "
                              "Yrotation or Zrotation)");
        nd->ch[i] = (unsigned char)k;
    }
    nd->nch = n;
    nd->first_channel = h->nchannels;
    h->nchannels += n;
    return 0;
}

static const char *body_expect(unsigned flags)
{
    if (!(flags & F_OFFSET))
        return "OFFSET";
    if (flags & F_END)
        return "}";
    if (!(flags & (F_CHANNELS | F_CHILD)))
        return "CHANNELS, JOINT, End Site or }";
    return "JOINT, End Site or }";
}

/* What a file that does not start with HIERARCHY looks like, when it is recognisably not BVH
 * text at all (a .sisr file renamed .bvh, UTF-16 text, a compressed file): NULL otherwise.
 * Only the first buffer is looked at, while it still holds the file's first bytes. */
static const char *not_bvh_text(const bvh_reader *r)
{
    static const struct { const char *magic; size_t len; const char *what; } kinds[] = {
        { "\x89SISR\r\n\x1a", 8, "a .sisr file (compressed motion), not BVH text: decompress it with unsisrz" },
        { "\x89SISD\r\n\x1a", 8, "a .sisd dictionary, not BVH text" },
        { "\xff\xfe", 2, "UTF-16 text; BVH is read as UTF-8 or ASCII: convert it first (iconv -f UTF-16 -t UTF-8)" },
        { "\xfe\xff", 2, "UTF-16 text; BVH is read as UTF-8 or ASCII: convert it first (iconv -f UTF-16 -t UTF-8)" },
        { "\x1f\x8b", 2, "gzip-compressed data: gunzip it first" },
        { "\xfd" "7zXZ", 6, "xz-compressed data: unxz it first" },
        { "\x28\xb5\x2f\xfd", 4, "zstd-compressed data: unzstd it first" },
    };
    if (r->base != 0) return NULL;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
        if (r->len >= kinds[i].len && memcmp(r->buf, kinds[i].magic, kinds[i].len) == 0)
            return kinds[i].what;
    size_t n = r->len < 512 ? r->len : 512;
    if (n >= 2 && memchr(r->buf, 0, n)) /* "H\0I\0" is UTF-16 without a BOM */
        return r->buf[1] == 0 || r->buf[0] == 0
                   ? "UTF-16 text (or binary data); BVH is read as UTF-8 or ASCII: convert it first (iconv -f UTF-16 -t UTF-8)"
                   : "binary data, not BVH text";
    return NULL;
}

static int parse_hierarchy(bvh_reader *r)
{
    bvh_header *h = r->h;
    int sp = 0;
    if (read_word(r, 1) < 0)
        return r->err;
    if (!word_is(r, "hierarchy")) {
        const char *what = not_bvh_text(r);
        if (what)
            return fail_at(r, SISR_E_BVH_SYNTAX, 1, 1, "expected HIERARCHY: this is %s", what);
        return fail_word(r, SISR_E_BVH_SYNTAX, "HIERARCHY");
    }
    for (;;) {
        if (read_word(r, 1) < 0)
            return r->err;
        if (sp == 0) {
            if (word_is(r, "root")) {
                if (new_node(r, 0, 0) < 0)
                    return r->err;
                sp = 1;
            } else if (h->nroots > 0 && word_is(r, "motion")) {
                return 0;
            } else {
                return fail_word(r, SISR_E_BVH_SYNTAX, h->nroots ? "ROOT or MOTION" : "ROOT");
            }
            continue;
        }
        unsigned fl = r->sflags[sp - 1];
        bvh_node *cur = &h->nodes[r->stack[sp - 1]];
        if (word_is(r, "offset") && !(fl & (F_OFFSET | F_CHILD))) {
            if (parse_offset(r, cur) < 0)
                return r->err;
            r->sflags[sp - 1] |= F_OFFSET;
        } else if (word_is(r, "channels") && !(fl & (F_CHANNELS | F_CHILD))) {
            if (parse_channels(r, cur, (fl & F_END) != 0) < 0)
                return r->err;
            r->sflags[sp - 1] |= F_CHANNELS;
        } else if (word_is(r, "}") && (fl & F_OFFSET)) {
            sp--;
        } else if (!(fl & F_END) && (fl & F_OFFSET) &&
                   (word_is(r, "joint") || word_is(r, "end") || word_is(r, "endsite"))) {
            int kind = word_is(r, "joint") ? 1 : 2;
            r->sflags[sp - 1] |= F_CHILD;
            if (new_node(r, sp, kind) < 0)
                return r->err;
            sp++;
        } else {
            return fail_word(r, SISR_E_BVH_SYNTAX, body_expect(fl));
        }
    }
}

/* MOTION, Frames:, Frame Time:, and the whitespace up to the first value. */
static int parse_motion_header(bvh_reader *r)
{
    bvh_header *h = r->h;
    size_t k;

    if (read_word(r, 1) < 0)
        return r->err;
    if (!(k = word_starts(r, "frames:")))
        return fail_word(r, SISR_E_BVH_SYNTAX, "Frames:");
    if (r->wlen == k) { /* "Frames: 10": the number is the next word on the line */
        if (read_word(r, 0) < 0)
            return r->err;
    } else { /* "Frames:10" */
        memmove(r->word, r->word + k, r->wlen - k + 1);
        r->wlen -= k;
    }
    h->frames_declared = -1;
    snprintf(h->frames_text, sizeof h->frames_text, "%.32s%s", r->word, r->wlen > 32 || r->wlong ? "..." : "");
    if (r->wlen > 0 && r->wlen <= 18 && !r->wlong) {
        long long v = 0;
        size_t i = 0;
        while (i < r->wlen && r->word[i] >= '0' && r->word[i] <= '9')
            v = v * 10 + (r->word[i++] - '0');
        if (i == r->wlen)
            h->frames_declared = v;
    }

    if (read_word(r, 1) < 0)
        return r->err;
    if (word_is(r, "frame")) {
        if (read_word(r, 0) < 0)
            return r->err;
        if (!(k = word_starts(r, "time:")))
            return fail_word(r, SISR_E_BVH_SYNTAX, "Frame Time:");
    } else if (!(k = word_starts(r, "frametime:"))) {
        return fail_word(r, SISR_E_BVH_SYNTAX, "Frame Time:");
    }
    if (r->wlen == k) {
        if (read_word(r, 0) < 0)
            return r->err;
    } else {
        /* "Frame Time:0.033": the number is the rest of the word; its column moves by k */
        memmove(r->word, r->word + k, r->wlen - k + 1);
        r->wlen -= k;
        r->wcol += k;
    }
    if (r->wlen == 0 && !r->wlong)
        return fail_at(r, SISR_E_BVH_SYNTAX, r->line, cur_col(r),
                       "expected a number after Frame Time:");
    int st = word_number(r, &h->frame_time);
    if (st != NUM_OK)
        return fail_number(r, st, "a number after Frame Time:");
    h->frame_time_text = malloc(r->wlen + 1);
    if (!h->frame_time_text)
        return nomem(r);
    memcpy(h->frame_time_text, r->word, r->wlen + 1);

    /* end of the Frame Time line: CRLF? */
    if (skip_ws(r, 0) < 0)
        return r->err;
    h->eol = BVH_EOL_LF;
    if (hpeek(r) == '\r') {
        if (hadv(r) < 0)
            return r->err;
        h->eol_crlf = hpeek(r) == '\n';
        h->eol = h->eol_crlf ? BVH_EOL_CRLF : BVH_EOL_CR;
    }
    return skip_ws(r, 1);
}

static int parse_header(bvh_reader *r)
{
    bvh_header *h = r->h;
    if (refill(r) < 0)
        return r->err;
    if (r->len >= 3 && r->buf[0] == 0xEF && r->buf[1] == 0xBB && r->buf[2] == 0xBF) {
        for (int i = 0; i < 3; i++)
            if (hadv(r) < 0)
                return r->err;
        h->has_bom = 1;
        r->line_start = 3; /* the BOM does not count as a column */
        h->skeleton_off = 3;
    }
    if (parse_hierarchy(r) < 0)
        return r->err;
    /* the skeleton ends where the MOTION line starts (or at MOTION if the line holds other
     * text before it, e.g. "} MOTION", so that no hierarchy byte is lost) */
    size_t end = (size_t)r->wls;
    for (size_t i = (size_t)r->wls; i < (size_t)r->wabs; i++)
        if (cls[(unsigned char)h->prefix[i]] != 1) {
            end = (size_t)r->wabs;
            break;
        }
    if (end < h->skeleton_off)
        end = h->skeleton_off;
    h->skeleton_len = end - h->skeleton_off;
    if (parse_motion_header(r) < 0)
        return r->err;
    h->prefix[h->prefix_len] = 0; /* room kept by hadv; handy for debugging */
    return 0;
}

/* ------------------------------------------------------------------ public */

bvh_reader *sisri_bvh_reader_create(FILE *in, const char *name)
{
    bvh_reader *r = calloc(1, sizeof *r);
    if (!r)
        return NULL;
    if (!name)
        name = "-";
    size_t n = strlen(name);
    r->name = malloc(n + 1);
    r->buf = malloc(RD_BUF + 1);
    if (!r->name || !r->buf) {
        sisri_bvh_reader_free(r);
        return NULL;
    }
    memcpy(r->name, name, n + 1);
    r->in = in;
    r->line = 1;
    r->buf[0] = ' ';
    return r;
}

void sisri_bvh_reader_free(bvh_reader *r)
{
    if (!r)
        return;
    free(r->name);
    free(r->buf);
    free(r->pend);
    free(r->tail);
    free(r);
}

int sisri_bvh_read_header(bvh_reader *r, bvh_header *h)
{
    memset(h, 0, sizeof *h);
    h->frames_declared = -1;
    if (r->state != ST_START)
        return r->err ? r->err : SISR_E_PARAM;
    r->h = h;
    int rc = parse_header(r);
    if (rc == 0 && r->err)
        rc = r->err;
    if (rc < 0) {
        /* on error the header is released and zeroed (sisri_bvh_header_free on it is harmless) */
        sisri_bvh_header_free(h);
        h->frames_declared = -1;
        r->h = NULL;
        return rc;
    }
    r->h = NULL;
    r->nch = h->nchannels;
    /* the prefix ends at the first value, or at the end of the file when there is none */
    r->state = (r->pos == r->len && r->eof) ? ST_DONE : ST_MOTION;
    if (r->state == ST_DONE) {
        r->tail = NULL;
        r->tail_len = 0;
    }
    return SISR_OK;
}

/* Append n bytes to the block text.  Offsets are uint32: refuse blocks over 4 GiB. */
static int text_grow(bvh_reader *r, bvh_block_text *t, const void *src, size_t n);

static inline int text_append(bvh_reader *r, bvh_block_text *t, const void *src, size_t n)
{
    if (t->text_len + n <= t->text_cap && t->text_len + n <= UINT32_MAX) { /* fast path */
        memcpy(t->text + t->text_len, src, n);
        t->text_len += n;
        return 0;
    }
    return text_grow(r, t, src, n);
}

static int text_grow(bvh_reader *r, bvh_block_text *t, const void *src, size_t n)
{
    if (t->text_len + n > UINT32_MAX)
        return fail_at(r, SISR_E_LIMIT, r->line, cur_col(r),
                       "the text of one block of frames exceeds 4 GiB (use smaller blocks)");
    if (t->text_len + n > t->text_cap) {
        size_t nc = t->text_cap ? t->text_cap : 65536;
        while (nc < t->text_len + n)
            nc *= 2;
        if (nc > (size_t)UINT32_MAX)
            nc = (size_t)UINT32_MAX;
        char *p = realloc(t->text, nc);
        if (!p)
            return nomem(r);
        t->text = p;
        t->text_cap = nc;
    }
    memcpy(t->text + t->text_len, src, n);
    t->text_len += n;
    return 0;
}

static int pend_append(bvh_reader *r, const void *src, size_t n)
{
    r->pend_total += n;
    if (r->pend_total > PEND_MAX)
        return 0; /* too long to keep: the tail will be reported as unavailable */
    if (r->pend_len + n > r->pend_cap) {
        size_t nc = r->pend_cap ? r->pend_cap : 256;
        while (nc < r->pend_len + n)
            nc *= 2;
        char *p = realloc(r->pend, nc);
        if (!p)
            return nomem(r);
        r->pend = p;
        r->pend_cap = nc;
    }
    memcpy(r->pend + r->pend_len, src, n);
    r->pend_len += n;
    return 0;
}

static int grow_tok(bvh_reader *r, bvh_block_text *t, size_t need, size_t max)
{
    size_t nc = t->tok_cap ? t->tok_cap * 2 : 4096;
    if (nc < need)
        nc = need;
    if (nc > max)
        nc = max;
    uint32_t *o = realloc(t->tok_off, nc * sizeof *o);
    if (!o)
        return nomem(r);
    t->tok_off = o;
    uint16_t *l = realloc(t->tok_len, nc * sizeof *l);
    if (!l)
        return nomem(r);
    t->tok_len = l;
    t->tok_cap = nc;
    return 0;
}

/* End of data reached after k values of this block; sep_start is where the trailing
 * whitespace begins in the block text. */
static long finish(bvh_reader *r, bvh_block_text *t, size_t k, size_t sep_start)
{
    size_t C = (size_t)r->nch;
    free(r->tail);
    r->tail = NULL;
    r->tail_len = 0;
    r->tail_lost = 0;
    if (t) {
        size_t n = t->text_len - sep_start;
        r->tail = malloc(n + 1);
        if (!r->tail)
            return nomem(r);
        if (n)
            memcpy(r->tail, t->text + sep_start, n);
        r->tail_len = n;
        t->text_len = sep_start;
    } else if (r->pend_total > PEND_MAX) {
        r->tail_lost = 1;
        r->tail_len = (size_t)r->pend_total;
    } else {
        r->tail = malloc(r->pend_len + 1);
        if (!r->tail)
            return nomem(r);
        if (r->pend_len) /* pend is NULL when nothing followed the last value */
            memcpy(r->tail, r->pend, r->pend_len);
        r->tail_len = r->pend_len;
    }
    r->values_total += k;
    if (C && k % C)
        return fail_at(r, SISR_E_BVH_SYNTAX, r->last_line, r->last_abs - r->last_ls + 1,
                       "expected %zu values per frame, the last frame has %zu", C, k % C);
    r->state = ST_DONE;
    return C ? (long)(k / C) : 0;
}

static int is_pad(unsigned char c) { return c == 0 || c == 0x1A; }

/* At a NUL or Ctrl-Z byte where a value would start: the padding some tools and old file
 * systems leave after the last line (sectors filled with NUL, DOS's end-of-file ^Z).  If
 * only padding and whitespace follow up to the end of the file, they are the tail (kept
 * byte for byte by lossless coding); anything else is an error at the first padding byte. */
static long padding_to_end(bvh_reader *r, bvh_block_text *t, size_t k, size_t sep_start)
{
    uint64_t line = r->line, col = cur_col(r);
    for (;;) {
        size_t s = r->pos;
        while (r->pos < r->len && (is_pad(r->buf[r->pos]) || cls[r->buf[r->pos]] != 0))
            r->pos++;
        size_t n = r->pos - s;
        if (n && (t ? text_append(r, t, r->buf + s, n) : pend_append(r, r->buf + s, n)) < 0)
            return r->err;
        if (r->pos < r->len)
            return fail_at(r, SISR_E_BVH_VALUE, line, col,
                           "expected a number, found a %s byte (only padding may follow the last "
                           "frame)", r->buf[s] == 0 ? "NUL" : "Ctrl-Z");
        if (r->eof)
            return finish(r, t, k, sep_start);
        if (refill(r) < 0)
            return r->err;
        if (r->pos == r->len && r->eof)
            return finish(r, t, k, sep_start);
    }
}

long sisri_bvh_read_frames(bvh_reader *r, double *values, size_t max_frames, bvh_block_text *t)
{
    if (r->state == ST_ERROR)
        return r->err;
    if (r->state == ST_DONE)
        return 0;
    if (r->state != ST_MOTION)
        return SISR_E_PARAM;
    if (t)
        t->text_len = 0;
    if (max_frames == 0)
        return 0;
    size_t C = (size_t)r->nch;
    size_t nmax;
    if (C == 0) {
        nmax = 1; /* any value is an error; only whitespace up to the end is expected */
    } else {
        size_t lim = (size_t)LONG_MAX < SIZE_MAX / sizeof(double) ? (size_t)LONG_MAX
                                                                  : SIZE_MAX / sizeof(double);
        if (max_frames > lim / C)
            max_frames = lim / C;
        nmax = max_frames * C;
    }
    unsigned char *buf = r->buf;
    size_t k = 0;

    while (k < nmax) {
        /* ---- separator: whitespace, tracking lines */
        size_t sep_start = t ? t->text_len : 0;
        if (!t) {
            r->pend_len = 0;
            r->pend_total = 0;
        }
        for (;;) {
            const unsigned char *p = buf + r->pos, *q = p, *end = buf + r->len;
            uint64_t line = r->line, ls = r->line_start, base = r->base;
            int prev_cr = r->prev_cr;
            while (q < end) {
                unsigned c = cls[*q];
                if (c == 0)
                    break;
                if (c != 1) {
                    if (c == 3) {
                        line++;
                        prev_cr = 1;
                    } else {
                        line += !prev_cr;
                        prev_cr = 0;
                    }
                    ls = base + (uint64_t)(q - buf) + 1;
                } else {
                    prev_cr = 0;
                }
                q++;
            }
            r->line = line;
            r->line_start = ls;
            r->prev_cr = prev_cr;
            size_t n = (size_t)(q - p);
            if (n) {
                if ((t ? text_append(r, t, p, n) : pend_append(r, p, n)) < 0)
                    return r->err;
            }
            r->pos = (size_t)(q - buf);
            if (q < end)
                break; /* a token starts here */
            if (r->eof)
                return finish(r, t, k, sep_start);
            if (refill(r) < 0)
                return r->err;
            if (r->pos == r->len && r->eof)
                return finish(r, t, k, sep_start);
        }

        /* ---- token: make it contiguous (see the design note) */
        if (!r->eof && r->len - r->pos <= BVH_MAX_TOKEN && refill(r) < 0)
            return r->err;
        const unsigned char *p = buf + r->pos;
        if (is_pad(*p))
            return padding_to_end(r, t, k, sep_start);
        double v = 0;
        int st;
        const unsigned char *q = scan_number(p, &v, &st);
        if (C == 0 || st != NUM_OK || cls[*q] == 0 || (size_t)(q - p) > BVH_MAX_TOKEN) {
            const unsigned char *e = q, *end = buf + r->len;
            while (e < end && cls[*e] == 0)
                e++;
            size_t n = (size_t)(e - p);
            uint64_t col = cur_col(r);
            char ex[64];
            excerpt(ex, sizeof ex, p, n);
            if (n > BVH_MAX_TOKEN)
                return fail_at(r, SISR_E_LIMIT, r->line, col, "token longer than %d bytes",
                               BVH_MAX_TOKEN);
            if (C == 0)
                return fail_at(r, SISR_E_BVH_SYNTAX, r->line, col,
                               "expected no motion values (the skeleton has no channels), "
                               "found '%s'",
                               ex);
            if (st == NUM_OK || st == NUM_BAD)
                st = tok_is_nan_inf(p, n);
            if (st == NUM_NAN)
                return fail_at(r, SISR_E_BVH_VALUE, r->line, col, "NaN is not a valid value");
            if (st == NUM_INF)
                return fail_at(r, SISR_E_BVH_VALUE, r->line, col, "infinite value");
            return fail_at(r, SISR_E_BVH_VALUE, r->line, col, "expected a number, found '%s'",
                           ex);
        }
        size_t n = (size_t)(q - p);
        if (r->max_abs && !(fabs(v) < r->max_abs[k % C])) {
            char ex[64];
            excerpt(ex, sizeof ex, p, n);
            return fail_at(r, SISR_E_LIMIT, r->line, cur_col(r),
                           "%s is too large for lossy coding at this channel's precision (its "
                           "bound %g, or the mean-error target, sets the decimals written): the "
                           "values must stay below %g (a binary64 number holds about 15 "
                           "digits); use a coarser bound or target, or lossless coding",
                           ex, r->bound[k % C], r->max_abs[k % C]);
        }
        values[k] = v;
        if (t) {
            if (k >= t->tok_cap && grow_tok(r, t, k + 1, nmax) < 0)
                return r->err;
            t->tok_off[k] = (uint32_t)t->text_len;
            t->tok_len[k] = (uint16_t)n;
            if (text_append(r, t, p, n) < 0)
                return r->err;
        }
        r->pos += n;
        r->prev_cr = 0;
        r->last_line = r->line;
        r->last_abs = r->base + r->pos;
        r->last_ls = r->line_start;
        k++;
    }
    r->values_total += k;
    return (long)(k / C);
}

const char *sisri_bvh_reader_tail(const bvh_reader *r, size_t *len)
{
    if (len)
        *len = r->tail_len;
    if (r->tail_lost)
        return NULL;
    return r->tail ? r->tail : "";
}

void sisri_bvh_reader_set_limits(bvh_reader *r, const double *max_abs, const double *bound)
{
    r->max_abs = max_abs;
    r->bound = bound;
}

uint64_t sisri_bvh_reader_position(const bvh_reader *r)
{
    return r->base + r->pos;
}

const char *sisri_bvh_reader_message(const bvh_reader *r)
{
    return r->msg;
}

void sisri_bvh_header_free(bvh_header *h)
{
    if (!h)
        return;
    if (h->nodes)
        for (int i = 0; i < h->nnodes; i++)
            free(h->nodes[i].name);
    free(h->nodes);
    free(h->prefix);
    free(h->frame_time_text);
    memset(h, 0, sizeof *h);
}

void sisri_bvh_block_text_free(bvh_block_text *t)
{
    if (!t)
        return;
    free(t->text);
    free(t->tok_off);
    free(t->tok_len);
    memset(t, 0, sizeof *t);
}
