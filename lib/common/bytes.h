/*
 * bytes.h - little-endian fields, LEB128 varints and a growable byte buffer.
 *
 * Untrusted input is only ever read through sisr_rd_* (bounds-checked, no pointer casts):
 * a read past the end sets rd->err and returns 0, so parsers check once at the end of a
 * structure instead of after every field.
 */
#ifndef SISR_BYTES_H
#define SISR_BYTES_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* sisr_buf and sisr_rd, with their functions, are part of the study surface (the benchmark's
 * baselines write their streams with them): declared in sisr_experimental.h. */
#ifndef SISR_EXPERIMENTAL
#define SISR_EXPERIMENTAL
#endif
#include "sisr_experimental.h"

static inline uint32_t sisr_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t sisr_le64(const unsigned char *p)
{
    return (uint64_t)sisr_le32(p) | (uint64_t)sisr_le32(p + 4) << 32;
}
static inline float sisr_f32le(const unsigned char *p)
{
    uint32_t u = sisr_le32(p);
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static inline void sisr_put_le32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v; p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16); p[3] = (unsigned char)(v >> 24);
}
static inline void sisr_put_f32le(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    sisr_put_le32(p, u);
}
static inline void sisr_put_le64(unsigned char *p, uint64_t v)
{
    sisr_put_le32(p, (uint32_t)v);
    sisr_put_le32(p + 4, (uint32_t)(v >> 32));
}

/* CRC-32 (ISO-HDLC, as gzip/zlib/PNG): start with crc = 0. */
uint32_t sisri_crc32(uint32_t crc, const void *data, size_t n);
/* CRC-32 of A followed by B, from crc(A), crc(B) and the length of B. */
uint32_t sisri_crc32_combine(uint32_t crc_a, uint32_t crc_b, uint64_t len_b);

#endif
