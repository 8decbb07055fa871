/* token_enc.c - parsing of lossless number tokens (encoder side of token.h). */
#include "token.h"
#include "token_enc.h"

#include <string.h>

int sisri_token_parse(const char *s, size_t len, int64_t *m, int *x, unsigned *style)
{
    if (len == 0 || len > TOKEN_MAX_LEN) return 0;
    size_t i = 0;
    unsigned st = 0;
    int neg = 0;
    if (s[i] == '-') { neg = 1; i++; }
    else if (s[i] == '+') { st |= TOK_PLUS; i++; }
    uint64_t mant = 0;
    int nd = 0, frac = 0, seen_point = 0, ndig_int = 0, ndig_frac = 0;
    for (; i < len; i++) {
        char c = s[i];
        if (c >= '0' && c <= '9') {
            if (nd >= 18) return 0;
            mant = mant * 10 + (unsigned)(c - '0');
            if (mant) nd++; /* leading zeros do not count toward the 18-digit limit */
            if (seen_point) { frac++; ndig_frac++; }
            else ndig_int++;
        } else if (c == '.' && !seen_point) {
            seen_point = 1;
        } else break;
    }
    if (ndig_int == 0 && ndig_frac == 0) return 0;
    if (seen_point && ndig_int == 0) st |= TOK_NO_LEAD0;
    if (seen_point && ndig_frac == 0) st |= TOK_TRAIL_DOT;
    int ex = -frac;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        st |= TOK_SCI;
        if (s[i] == 'E') st |= TOK_UPPER_E;
        i++;
        int eneg = 0;
        if (i < len && (s[i] == '-' || s[i] == '+')) {
            if (s[i] == '-') eneg = 1;
            else st |= TOK_EXP_PLUS;
            i++;
        }
        int e = 0, ne = 0;
        for (; i < len && s[i] >= '0' && s[i] <= '9'; i++, ne++) {
            if (e > 1000) return 0;
            e = e * 10 + (s[i] - '0');
        }
        if (ne == 0 || ne > 4) return 0;
        st |= (unsigned)(ne - 1) << 5;
        ex += eneg ? -e : e;
    }
    if (i != len) return 0;
    if (ex < -TOKEN_MAX_X || ex > TOKEN_MAX_X) return 0;
    int64_t v = (int64_t)mant;
    if (neg) {
        if (v == 0) st |= TOK_NEG_ZERO;
        v = -v;
    }
    /* The spelling must come back byte for byte (leading zeros, "0.0e0" and the like are
     * not representable and go verbatim). */
    char buf[TOKEN_MAX_LEN + 8];
    size_t n = sisri_token_render(buf, v, ex, st);
    if (n != len || memcmp(buf, s, len) != 0) return 0;
    *m = v;
    *x = ex;
    *style = st;
    return 1;
}

int sisri_tokens_padded(const char *text, const uint32_t *tok_off, const uint16_t *tok_len,
                        size_t n, int C)
{
    double saved = 0;
    for (int c = 0; c < C; c++) {
        int padded = 1, varies = 0;
        int64_t first = 0;
        size_t count = 0;
        for (size_t t = 0; t < n && padded; t++) {
            size_t i = t * (size_t)C + (size_t)c;
            int64_t m;
            int x;
            unsigned st;
            if (!sisri_token_parse(text + tok_off[i], tok_len[i], &m, &x, &st) || m == 0) continue;
            if (count++ == 0) first = m;
            varies |= m != first;
            padded = m % 10 == 0;
        }
        if (padded && varies) saved += 3.3 * (double)count;
    }
    return saved > (double)C;
}
