/*
 * test_token.c - lossless number tokens (lib/common/token.h, lib/compress/token_enc.h): real
 * spellings, rejections, 100000 printf-made tokens.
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
#include "token.h"
#include "token_enc.h"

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

int main(void)
{
    test_token();
    return check_done();
}
