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

typedef struct {
    unsigned char *data;
    size_t len, cap;
    int oom; /* set when a growth failed; later writes are dropped */
} sisr_buf;

void sisr_buf_free(sisr_buf *b);
int sisr_buf_reserve(sisr_buf *b, size_t extra); /* 0 ok, -1 out of memory */
void sisr_buf_put(sisr_buf *b, const void *p, size_t n);
void sisr_buf_u8(sisr_buf *b, unsigned v);
void sisr_buf_le32(sisr_buf *b, uint32_t v);
void sisr_buf_le64(sisr_buf *b, uint64_t v);
void sisr_buf_f64(sisr_buf *b, double v);
void sisr_buf_varint(sisr_buf *b, uint64_t v);
void sisr_buf_svarint(sisr_buf *b, int64_t v); /* zigzag */
void sisr_buf_bytes(sisr_buf *b, const void *p, size_t n); /* varint length + bytes */

typedef struct {
    const unsigned char *p, *end;
    int err; /* 1 after any read past the end or a malformed varint */
} sisr_rd;

static inline void sisr_rd_init(sisr_rd *r, const void *p, size_t n)
{
    r->p = (const unsigned char *)p;
    r->end = r->p + n;
    r->err = 0;
}
static inline size_t sisr_rd_left(const sisr_rd *r) { return (size_t)(r->end - r->p); }
unsigned sisr_rd_u8(sisr_rd *r);
uint32_t sisr_rd_le32(sisr_rd *r);
uint64_t sisr_rd_le64(sisr_rd *r);
double sisr_rd_f64(sisr_rd *r);
uint64_t sisr_rd_varint(sisr_rd *r);
int64_t sisr_rd_svarint(sisr_rd *r);
/* varint length + bytes; returns a pointer into the buffer (not NUL-terminated), or NULL. */
const unsigned char *sisr_rd_bytes(sisr_rd *r, size_t *len, size_t max_len);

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
uint32_t sisr_crc32(uint32_t crc, const void *data, size_t n);
/* CRC-32 of A followed by B, from crc(A), crc(B) and the length of B. */
uint32_t sisr_crc32_combine(uint32_t crc_a, uint32_t crc_b, uint64_t len_b);

#endif
