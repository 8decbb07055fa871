/*
 * playback.h - the playback block coding (flag PLAYBACK, SPEC.md 6.12): what encoder and
 * decoder share.
 *
 * A playback block holds the same residuals as a range-coded one (same predictors, coding
 * order and values), but decodes without an adaptive model: the branch state is a list of
 * the frames where a unit's state changes, and the residuals go through four interleaved
 * rANS states over per-block tables.  A table is not stored symbol by symbol (that cost 4 to
 * 5 % of the corpus's bytes): it is three bytes, the largest symbol, the share of zeros and
 * the decay of a geometric distribution, from which both sides build the same frequencies in
 * integer arithmetic.
 */
#ifndef SISR_PLAYBACK_H
#define SISR_PLAYBACK_H

#include <stddef.h>
#include <stdint.h>

#define PB_SCALE_BITS 12
#define PB_SCALE (1u << PB_SCALE_BITS) /* frequencies of a table sum to this */
#define PB_RANS_L (1u << 23)           /* lower end of a normalised state */
#define PB_STATES 4
#define PB_SYMBOLS 126                 /* symbols 0..125: zigzag values below 2^62 */
#define PB_CONTEXTS 70                 /* 2 kinds x 7 level groups x 5 previous-symbol groups */
#define PB_DIRECT 8                    /* symbols below this are their zigzag value */
#define PB_EXPLICIT 0x80               /* a table's smax byte: its frequencies follow */

/* Zigzag value of a residual, and back. */
static inline uint64_t pb_zigzag(int64_t r)
{
    return r >= 0 ? (uint64_t)r << 1 : (((uint64_t)0 - (uint64_t)r) << 1) - 1;
}
static inline int64_t pb_unzigzag(uint64_t u)
{
    return (u & 1) ? -(int64_t)(u >> 1) - 1 : (int64_t)(u >> 1);
}

/* Symbol of zigzag value u (< 2^62) and its count of extra bits (the low bits of u). */
static inline unsigned pb_symbol(uint64_t u, int *extra_bits)
{
    if (u < PB_DIRECT) {
        *extra_bits = 0;
        return (unsigned)u;
    }
    int b = 64 - __builtin_clzll(u);
    *extra_bits = b - 2;
    return (unsigned)(PB_DIRECT + 2 * (b - 4) + ((u >> (b - 2)) & 1));
}

/* The first zigzag value symbol s covers, and its count of extra bits. */
static inline uint64_t pb_symbol_lo(unsigned s, int *extra_bits)
{
    if (s < PB_DIRECT) {
        *extra_bits = 0;
        return s;
    }
    int b = 4 + (int)(s - PB_DIRECT) / 2;
    *extra_bits = b - 2;
    return (uint64_t)(2 + ((s - PB_DIRECT) & 1)) << (b - 2);
}

/* Context of a residual: kind class cls (0 rotation, 1 position), its coding level (0..10,
 * predict.h: the interpolation levels 0..3 each, 4..8 together, the time-order predictors,
 * the anchors) and the previous symbol of its channel (PB_FIRST for the first): 0, |r| = 1,
 * |r| 2..3 (symbols 3..6), |r| 4..16 (7..11), larger.  Fewer groups (24 contexts) cost 1 to 3 %
 * more bytes on the corpus, more (98) gained nothing. */
#define PB_FIRST 255u
static inline unsigned pb_context(int cls, int lvl, unsigned prev_sym)
{
    unsigned g = lvl <= 3 ? (unsigned)lvl : lvl == 10 ? 6 : lvl == 9 ? 5 : 4;
    unsigned h = prev_sym == 0 ? 0 : prev_sym <= 2 ? 1 : prev_sym <= 6 ? 2 : prev_sym <= 11 ? 3 : 4;
    return 35u * (unsigned)cls + 5u * g + h;
}

/* The frequencies f[0..smax) of a table with parameters z, d (smax >= 2), summing to
 * PB_SCALE: SISR_OK, or SISR_E_CORRUPT for parameters a file may not hold. */
int sisri_pb_table_freqs(unsigned smax, unsigned z, unsigned d, uint16_t *f);

#endif
