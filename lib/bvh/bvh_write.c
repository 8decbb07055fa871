/*
 * bvh_write.c - canonical fixed-point BVH number/frame writer (see bvh.h).
 *
 * Values arrive as integers m with d decimals (value = m / 10^d), so no floating point and no
 * printf happens here: digits are produced from the integer two at a time with a 100-entry
 * lookup table, right to left into a small scratch buffer, then copied.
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

/* Writes the decimal digits of u ending at end (at most 20); returns the start. */
static inline char *utoa_rev(char *end, uint64_t u)
{
    char *p = end;
    while (u >= 100) {
        unsigned k = (unsigned)(u % 100) * 2;
        u /= 100;
        p -= 2;
        p[0] = digits2[k];
        p[1] = digits2[k + 1];
    }
    if (u >= 10) {
        unsigned k = (unsigned)u * 2;
        p -= 2;
        p[0] = digits2[k];
        p[1] = digits2[k + 1];
    } else {
        *--p = (char)('0' + u);
    }
    return p;
}

size_t sisri_bvh_format_fixed(char *dst, int64_t m, int decimals)
{
    if (decimals < 0) decimals = 0;
    if (decimals > BVH_MAX_DECIMALS) decimals = BVH_MAX_DECIMALS;
    char tmp[24];
    char *o = dst;
    uint64_t u;
    if (m < 0) {
        *o++ = '-';
        u = (uint64_t)0 - (uint64_t)m; /* also right for INT64_MIN */
    } else {
        u = (uint64_t)m;
    }
    char *end = tmp + sizeof tmp;
    char *s = utoa_rev(end, u);
    size_t nd = (size_t)(end - s), d = (size_t)decimals;
    if (d == 0) {
        memcpy(o, s, nd);
        return (size_t)(o + nd - dst);
    }
    if (nd <= d) {
        /* 0.00ddd */
        *o++ = '0';
        *o++ = '.';
        memset(o, '0', d - nd);
        o += d - nd;
        memcpy(o, s, nd);
        o += nd;
    } else {
        size_t ni = nd - d;
        memcpy(o, s, ni);
        o += ni;
        *o++ = '.';
        memcpy(o, s + ni, d);
        o += d;
    }
    return (size_t)(o - dst);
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
