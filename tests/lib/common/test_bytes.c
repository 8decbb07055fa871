/*
 * test_bytes.c - little-endian fields, varints, zigzag, CRC-32 and the bounded reader
 * (lib/common/bytes.h).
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
#include "bytes.h"

/* ------------------------------------------------------------------ bytes */

static void test_bytes(void)
{
    const uint64_t vals[] = {0, 1, 127, 128, 255, 16383, 16384, (uint64_t)1 << 32,
                             (uint64_t)1 << 63, UINT64_MAX, UINT64_MAX - 1};
    const size_t lens[] = {1, 1, 1, 2, 2, 2, 3, 5, 10, 10, 10};
    sisr_buf b = {0};
    int lens_ok = 1;
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        size_t before = b.len;
        sisr_buf_varint(&b, vals[i]);
        if (b.len - before != lens[i]) lens_ok = 0;
    }
    sisr_rd r;
    sisr_rd_init(&r, b.data, b.len);
    int rt = 1;
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++)
        if (sisr_rd_varint(&r) != vals[i]) rt = 0;
    CHECK(rt && !r.err && sisr_rd_left(&r) == 0,
          "varint round trip 0, 1, 127, 128, ..., 2^63, UINT64_MAX");
    CHECK(lens_ok, "varint lengths (1 byte up to 127, 10 bytes for 2^63)");
    sisr_buf_free(&b);

    unsigned char eleven[11];
    memset(eleven, 0x80, 10);
    eleven[10] = 0x00;
    sisr_rd_init(&r, eleven, sizeof eleven);
    uint64_t got = sisr_rd_varint(&r);
    CHECK(r.err && got == 0, "varint of 11 bytes rejected (err set)");
    unsigned char over[10];
    memset(over, 0xFF, 9);
    over[9] = 0x02; /* bit 64 */
    sisr_rd_init(&r, over, sizeof over);
    sisr_rd_varint(&r);
    CHECK(r.err, "varint above 64 bits rejected");
    unsigned char cut[3] = {0x80, 0x80, 0x80};
    sisr_rd_init(&r, cut, sizeof cut);
    sisr_rd_varint(&r);
    CHECK(r.err, "varint cut off at the end of the buffer: err");

    const int64_t sv[] = {0, 1, -1, 63, -64, 64, -65, INT64_MAX, INT64_MIN, INT64_MIN + 1};
    sisr_buf_free(&b);
    for (size_t i = 0; i < sizeof sv / sizeof sv[0]; i++) sisr_buf_svarint(&b, sv[i]);
    sisr_rd_init(&r, b.data, b.len);
    rt = 1;
    for (size_t i = 0; i < sizeof sv / sizeof sv[0]; i++)
        if (sisr_rd_svarint(&r) != sv[i]) rt = 0;
    CHECK(rt && !r.err, "svarint (zigzag) round trip incl. INT64_MIN/MAX");
    CHECK(b.data[0] == 0 && b.data[1] == 2 && b.data[2] == 1, "svarint zigzag: 0 -> 0, 1 -> 2, -1 -> 1");
    sisr_buf_free(&b);

    CHECK(sisri_crc32(0, "123456789", 9) == 0xCBF43926u, "CRC-32 of \"123456789\" is 0xCBF43926");
    CHECK(sisri_crc32(0, "", 0) == 0, "CRC-32 of nothing is 0");
    unsigned char data[1000];
    for (size_t i = 0; i < sizeof data; i++) data[i] = (unsigned char)rnd();
    uint32_t whole = sisri_crc32(0, data, sizeof data);
    int inc = 1;
    for (size_t k = 0; k <= 9; k++) {
        uint32_t c = sisri_crc32(sisri_crc32(0, data, k * 37 + 1), data + k * 37 + 1, sizeof data - k * 37 - 1);
        if (c != whole) inc = 0;
    }
    uint32_t c = 0;
    for (size_t i = 0; i < sizeof data; i++) c = sisri_crc32(c, data + i, 1);
    CHECK(inc && c == whole, "CRC-32 chained over any split (unaligned too) equals the whole");

    sisr_buf_le32(&b, 0x11223344u);
    sisr_buf_le64(&b, 0x0102030405060708ull);
    sisr_buf_f64(&b, -1.25);
    sisr_buf_u8(&b, 0xAB);
    sisr_buf_bytes(&b, "hello", 5);
    CHECK(!b.oom && b.len == 4 + 8 + 8 + 1 + 6 && b.data[0] == 0x44 && b.data[3] == 0x11 &&
              b.data[4] == 0x08 && b.data[11] == 0x01,
          "LE fields are little-endian");
    sisr_rd_init(&r, b.data, b.len);
    size_t hl = 0;
    int fields = sisr_rd_le32(&r) == 0x11223344u && sisr_rd_le64(&r) == 0x0102030405060708ull &&
                 sisr_rd_f64(&r) == -1.25 && sisr_rd_u8(&r) == 0xAB;
    const unsigned char *hp = sisr_rd_bytes(&r, &hl, 100);
    CHECK(fields && hp && hl == 5 && !memcmp(hp, "hello", 5) && !r.err && sisr_rd_left(&r) == 0,
          "sisr_rd_* read the fields back");

    /* past the end */
    sisr_rd_init(&r, b.data, 3);
    uint32_t v32 = sisr_rd_le32(&r);
    CHECK(r.err && v32 == 0 && sisr_rd_left(&r) == 0, "sisr_rd_le32 with 3 bytes left: err, 0");
    sisr_rd_init(&r, b.data, 7);
    uint64_t v64 = sisr_rd_le64(&r);
    CHECK(r.err && v64 == 0 && sisr_rd_left(&r) == 0, "sisr_rd_le64 with 7 bytes left: err, 0");
    sisr_rd_init(&r, b.data, 0);
    CHECK(sisr_rd_u8(&r) == 0 && r.err, "sisr_rd_u8 on nothing: err");
    sisr_rd_init(&r, b.data, 0);
    sisr_rd_f64(&r);
    CHECK(r.err, "sisr_rd_f64 on nothing: err");
    unsigned char lb[4] = {10, 'a', 'b', 'c'};
    sisr_rd_init(&r, lb, sizeof lb);
    CHECK(sisr_rd_bytes(&r, &hl, 100) == NULL && r.err && hl == 0, "sisr_rd_bytes longer than the buffer: NULL, err");
    unsigned char lb2[4] = {3, 'a', 'b', 'c'};
    sisr_rd_init(&r, lb2, sizeof lb2);
    CHECK(sisr_rd_bytes(&r, &hl, 2) == NULL && r.err, "sisr_rd_bytes above max_len: NULL, err");
    /* err is sticky and further reads stay harmless */
    sisr_rd_init(&r, lb2, 1);
    sisr_rd_le32(&r);
    sisr_rd_u8(&r);
    sisr_rd_varint(&r);
    CHECK(r.err && r.p == r.end, "reads after an error stay at the end, err stays set");
    sisr_buf_free(&b);
    sisr_buf_free(&b); /* twice is harmless */
    CHECK(b.data == NULL && b.len == 0, "sisr_buf_free clears the buffer");
}

int main(void)
{
    test_bytes();
    return check_done();
}
