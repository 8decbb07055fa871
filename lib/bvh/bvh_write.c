/*
 * bvh_write.c - canonical fixed-point BVH number/frame writer (see bvh.h).
 *
 * Values arrive as integers m with d decimals (value = m / 10^d), so no floating point and no
 * printf happens here: the length comes from the digit count, then the digits are produced
 * from the integer two at a time with a 100-entry lookup table, right to left straight into
 * the output (no scratch buffer, no variable-length copies).
 *
 * Range: any int64 m (INT64_MIN included) and 0 <= d <= BVH_MAX_DECIMALS (18); a decimals
 * value outside that is clamped.  Nothing here may abort: the values come from decoded data,
 * which callers check against BVH_MAX_FIXED before rounding.
 * A zero is written without a sign ("0.000"), a non-zero value always has a nonzero digit, so
 * "-0" can never be produced.
 */
#include "bvh.h"

#include <string.h>

static const char digits2[201] = "00010203040506070809"
                                 "10111213141516171819"
                                 "20212223242526272829"
                                 "30313233343536373839"
                                 "40414243444546474849"
                                 "50515253545556575859"
                                 "60616263646566676869"
                                 "70717273747576777879"
                                 "80818283848586878889"
                                 "90919293949596979899";

/* Decimal digits of u (1 for 0): from its bit length, then one comparison. */
static inline unsigned decimal_digits(uint64_t u)
{
    static const uint64_t P10[20] = {1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull,
                                     10000000ull, 100000000ull, 1000000000ull, 10000000000ull,
                                     100000000000ull, 1000000000000ull, 10000000000000ull,
                                     100000000000000ull, 1000000000000000ull, 10000000000000000ull,
                                     100000000000000000ull, 1000000000000000000ull,
                                     10000000000000000000ull};
    unsigned bits = 64 - (unsigned)__builtin_clzll(u | 1);
    unsigned nd = (bits * 1233) >> 12; /* floor(bits * log10(2)): u >= 10^nd is one test */
    return nd + (nd < 20 && u >= P10[nd]) + (u == 0);
}

/* Two digits of r < 100 at p. */
static inline void put2(char *p, unsigned r)
{
    p[0] = digits2[2 * r];
    p[1] = digits2[2 * r + 1];
}

size_t sisri_bvh_format_fixed(char *dst, int64_t m, int decimals)
{
    if (decimals < 0) decimals = 0;
    if (decimals > BVH_MAX_DECIMALS) decimals = BVH_MAX_DECIMALS;
    unsigned d = (unsigned)decimals;
    char *o = dst;
    uint64_t u;
    if (m < 0) {
        *o++ = '-';
        u = (uint64_t)0 - (uint64_t)m; /* also right for INT64_MIN */
    } else {
        u = (uint64_t)m;
    }
    /* the digits are written right to left straight into dst: d decimals (zeros in front
     * where u has fewer), the point, at least one integer digit ("0.05") */
    unsigned nd = decimal_digits(u), width = nd > d ? nd : d + 1;
    char *end = o + width + (d ? 1 : 0), *p = end;
    unsigned k = d;
    for (; k >= 2; k -= 2) {
        p -= 2;
        put2(p, (unsigned)(u % 100));
        u /= 100;
    }
    if (k) {
        *--p = (char)('0' + u % 10);
        u /= 10;
    }
    if (d) *--p = '.';
    while (u >= 100) {
        p -= 2;
        put2(p, (unsigned)(u % 100));
        u /= 100;
    }
    if (u >= 10) {
        p -= 2;
        put2(p, (unsigned)u);
    } else {
        *--p = (char)('0' + u); /* (u = 0 when the value is below 1: "0.05") */
    }
    return (size_t)(end - dst);
}

size_t sisri_bvh_frame_bound(int nchannels)
{
    /* per value: sign + "0." + 18 decimals = 21 bytes at most (see sisri_bvh_format_fixed), plus one
     * separator; "\r\n" at the end */
    return (size_t)(nchannels > 0 ? nchannels : 0) * 22 + 2;
}

size_t sisri_bvh_format_frame(char *dst, const int64_t *m, const unsigned char *decimals, int nchannels,
                        int eol)
{
    char *o = dst;
    for (int i = 0; i < nchannels; i++) {
        if (i)
            *o++ = ' ';
        o += sisri_bvh_format_fixed(o, m[i], decimals[i]);
    }
    if (eol != BVH_EOL_LF)
        *o++ = '\r';
    if (eol != BVH_EOL_CR)
        *o++ = '\n';
    return (size_t)(o - dst);
}
