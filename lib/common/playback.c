/* playback.c - the tables of the playback coding (playback.h, SPEC.md 6.12).  Shared by
 * encoder and decoder: any change here changes the bitstream. */
#include "playback.h"

#include "sisr.h"

/* D^y in 1/2^32ths for a decay D in 1/65536ths, truncating at every step. */
static uint64_t decay_pow(uint64_t D, uint64_t y)
{
    uint64_t p = UINT64_C(1) << 32, q = D << 16;
    while (y > 0 && p) {
        if (y & 1) p = (p * q) >> 32;
        q = (q * q) >> 32;
        y >>= 1;
    }
    return p;
}

int sisri_pb_table_freqs(unsigned smax, unsigned z, unsigned d, uint16_t *f)
{
    if (smax < 2 || smax > PB_SYMBOLS || z < 1 || 16u * z + smax - 1 > PB_SCALE || d > 255)
        return SISR_E_CORRUPT;
    uint64_t D = 65536 - (65536u * 16u) / (16u + d * d);
    uint64_t w[PB_SYMBOLS], W = 0;
    int e;
    uint64_t lo_pow = decay_pow(D, pb_symbol_lo(1, &e) - 1); /* P(lo_1 - 1) = P(0) */
    for (unsigned s = 1; s < smax; s++) {
        uint64_t lo = pb_symbol_lo(s, &e);
        uint64_t hi_pow = decay_pow(D, lo + (UINT64_C(1) << e) - 1);
        w[s] = lo_pow - hi_pow;
        W += w[s];
        lo_pow = hi_pow; /* symbol s + 1 starts where s ends */
    }
    f[0] = (uint16_t)(16u * z);
    uint64_t R = PB_SCALE - 16u * z - (smax - 1), sum = f[0];
    for (unsigned s = 1; s < smax; s++) {
        f[s] = (uint16_t)(1 + R * w[s] / W);
        sum += f[s];
    }
    f[1] = (uint16_t)(f[1] + PB_SCALE - sum);
    return SISR_OK;
}
