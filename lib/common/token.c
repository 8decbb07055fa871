/* token.c - rendering of lossless number tokens (decoder side of token.h). */
#include "token.h"

#include <stdlib.h>
#include <string.h>

static const double P10[TOKEN_MAX_X + 1] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11, 1e12, 1e13,
    1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26, 1e27,
    1e28, 1e29, 1e30, 1e31, 1e32, 1e33, 1e34, 1e35, 1e36, 1e37, 1e38, 1e39, 1e40};

double sisri_token_value(int64_t m, int x)
{
    if (x < -TOKEN_MAX_X || x > TOKEN_MAX_X) return 0; /* never decoded: the caller rejects such x */
    /* Division by an exact power of ten is correctly rounded for |m| < 2^53 and x >= -22;
     * beyond that the result is still deterministic, which is all prediction needs. */
    if (x < 0) return (double)m / P10[-x];
    return (double)m * P10[x];
}

double sisri_token_scale(double p, int x)
{
    if (x < -TOKEN_MAX_X || x > TOKEN_MAX_X) return 0;
    return x < 0 ? p * P10[-x] : p / P10[x];
}

int64_t sisri_token_pow10i(int k)
{
    int64_t p = 1;
    if (k < 0 || k > 18) return 0;
    while (k--) p *= 10;
    return p;
}

/* Decimal digits of v (v < 10^19) into buf, most significant first; returns the count. */
static int digits_of(uint64_t v, char *buf)
{
    char t[20];
    int n = 0;
    do {
        t[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    for (int i = 0; i < n; i++) buf[i] = t[n - 1 - i];
    return n;
}

size_t sisri_token_render(char *dst, int64_t m, int x, unsigned style)
{
    if (style == TOKEN_VERBATIM || x < -TOKEN_MAX_X || x > TOKEN_MAX_X) return 0;
    char *p = dst;
    uint64_t a = m < 0 ? (uint64_t)0 - (uint64_t)m : (uint64_t)m;
    if (m < 0) *p++ = '-';
    else if (style & TOK_NEG_ZERO) {
        if (m != 0) return 0;
        *p++ = '-';
    } else if (style & TOK_PLUS) *p++ = '+';
    char dig[20];
    int nd = digits_of(a, dig);
    if (style & TOK_SCI) {
        if (a == 0) return 0; /* "0.0e+00" has no unique mantissa: verbatim */
        int e = x + nd - 1;
        *p++ = dig[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, dig + 1, (size_t)nd - 1);
            p += nd - 1;
        } else if (style & TOK_TRAIL_DOT) *p++ = '.';
        *p++ = (style & TOK_UPPER_E) ? 'E' : 'e';
        if (e < 0) *p++ = '-';
        else if (style & TOK_EXP_PLUS) *p++ = '+';
        char ed[20];
        int ne = digits_of((uint64_t)(e < 0 ? -e : e), ed);
        int want = 1 + (int)((style & TOK_EXP_DIGITS) >> 5);
        for (int i = ne; i < want; i++) *p++ = '0';
        memcpy(p, ed, (size_t)ne);
        p += ne;
        return (size_t)(p - dst);
    }
    if (x > 0) return 0; /* fixed notation never has a positive exponent */
    int d = -x;
    if (d == 0) {
        memcpy(p, dig, (size_t)nd);
        p += nd;
        if (style & TOK_TRAIL_DOT) *p++ = '.';
        return (size_t)(p - dst);
    }
    if (style & TOK_TRAIL_DOT) return 0;
    if (nd > d) { /* integer part non-zero */
        if (style & TOK_NO_LEAD0) return 0;
        memcpy(p, dig, (size_t)(nd - d));
        p += nd - d;
        *p++ = '.';
        memcpy(p, dig + nd - d, (size_t)d);
        p += d;
    } else {
        if (!(style & TOK_NO_LEAD0)) *p++ = '0';
        *p++ = '.';
        for (int i = nd; i < d; i++) *p++ = '0';
        memcpy(p, dig, (size_t)nd);
        p += nd;
    }
    return (size_t)(p - dst);
}

double sisri_token_verbatim_value(const char *text, size_t len)
{
    char buf[TOKEN_VERBATIM_MAX + 1];
    if (len > TOKEN_VERBATIM_MAX) len = TOKEN_VERBATIM_MAX;
    memcpy(buf, text, len);
    buf[len] = 0;
    return strtod(buf, NULL);
}
