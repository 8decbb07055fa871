/*
 * test_container.c - the container framing (lib/common/container.h): header and section round
 * trip, every byte flip, version and reserved-flag rules, an unknown section spliced into a
 * real file.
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
#include "container.h"

/* ------------------------------------------------------------------ container */

static void test_container(void)
{
    FILE *f = tmpfile();
    if (!CHECK(f != NULL, "container: tmpfile")) return;
    const char payload[] = "payload bytes \x00\x01\xff of a section";
    uint64_t pos = SISR_FILE_HEADER_LEN;
    int w1 = sisri_write_file_header(f);
    int w2 = sisri_write_section(f, SISR_SEC_BLOCK, 0, payload, sizeof payload, &pos);
    int w3 = sisri_write_section(f, 0x55, SISR_SECTION_F_OPTIONAL, "", 0, &pos);
    CHECK(w1 == SISR_OK && w2 == SISR_OK && w3 == SISR_OK &&
              pos == SISR_FILE_HEADER_LEN + 2 * SISR_SECTION_OVERHEAD + sizeof payload,
          "container: write header and two sections; pos advances by 16 + payload");
    size_t n;
    unsigned char *img = slurp_stream(f, &n);
    fclose(f);
    CHECK(n == pos && !memcmp(img, SISR_MAGIC, SISR_MAGIC_LEN) && img[8] == SISR_FORMAT_VERSION,
          "container: magic and version at the start");

    FILE *g = stream_of(img, n);
    sisr_buf buf = {0};
    sisr_section s;
    uint64_t rpos = SISR_FILE_HEADER_LEN;
    int r1 = sisri_read_file_header(g);
    int r2 = sisri_read_section(g, &s, &buf, 1 << 20, &rpos);
    int ok2 = r2 == SISR_OK && s.type == SISR_SEC_BLOCK && s.flags == 0 && s.len == sizeof payload &&
              buf.len == sizeof payload && !memcmp(buf.data, payload, sizeof payload);
    int r3 = sisri_read_section(g, &s, &buf, 1 << 20, &rpos);
    int ok3 = r3 == SISR_OK && s.type == 0x55 && s.flags == SISR_SECTION_F_OPTIONAL && s.len == 0;
    int r4 = sisri_read_section(g, &s, &buf, 1 << 20, &rpos);
    CHECK(r1 == SISR_OK && ok2 && ok3 && rpos == n, "container: read back header and sections");
    CHECKF(r4 == SISR_E_TRUNCATED, "container: end of input at a section boundary is TRUNCATED (%d)", r4);
    fclose(g);

    /* every byte of the file header flipped */
    int hdr_ok = 1;
    char first[128] = "";
    for (int i = 0; i < SISR_FILE_HEADER_LEN; i++)
        for (int x = 0; x < 3; x++) {
            static const unsigned char X[3] = {0x55, 0x01, 0xFF};
            img[i] ^= X[x];
            g = stream_of(img, SISR_FILE_HEADER_LEN);
            int rc = sisri_read_file_header(g);
            int want = i < SISR_MAGIC_LEN ? SISR_E_FORMAT : SISR_E_CORRUPT;
            if (rc != want && hdr_ok) {
                hdr_ok = 0;
                snprintf(first, sizeof first, "byte %d ^ 0x%02x: %d (%s)", i, X[x], rc, sisr_error_name(rc));
            }
            fclose(g);
            img[i] ^= X[x];
        }
    CHECKF(hdr_ok, "file header: every byte flip gives FORMAT (magic) or CORRUPT (others)%s%s",
           hdr_ok ? "" : ", not: ", first);

    unsigned char h2[SISR_FILE_HEADER_LEN];
    memcpy(h2, img, sizeof h2);
    h2[8] = 2;
    sisr_put_le32(h2 + 12, sisri_crc32(0, h2, 12));
    g = stream_of(h2, sizeof h2);
    int rc = sisri_read_file_header(g);
    fclose(g);
    CHECKF(rc == SISR_E_UNSUPPORTED, "file header: version 2 with a valid CRC is UNSUPPORTED (%d)", rc);
    for (int i = 9; i < 12; i++) {
        memcpy(h2, img, sizeof h2);
        h2[i] = 1;
        sisr_put_le32(h2 + 12, sisri_crc32(0, h2, 12));
        g = stream_of(h2, sizeof h2);
        rc = sisri_read_file_header(g);
        fclose(g);
        CHECKF(rc == SISR_E_UNSUPPORTED, "file header: byte %d (flags/reserved) = 1 with a valid CRC is UNSUPPORTED (%d)", i, rc);
    }
    int short_ok = 1;
    for (size_t k = 0; k < SISR_FILE_HEADER_LEN; k++) {
        g = stream_of(img, k);
        rc = sisri_read_file_header(g);
        fclose(g);
        int want = k == 0 ? SISR_E_FORMAT : SISR_E_TRUNCATED;
        if (rc != want) short_ok = 0;
    }
    CHECK(short_ok, "file header cut short: empty is FORMAT, a magic prefix is TRUNCATED");
    g = stream_of("BVH\nHIERARCHY", 13);
    rc = sisri_read_file_header(g);
    fclose(g);
    CHECK(rc == SISR_E_FORMAT, "a short non-.sisr file is FORMAT");

    /* every byte of the first section flipped: CORRUPT (a length change, too: header CRC) */
    size_t sec0 = SISR_FILE_HEADER_LEN, sec_len = SISR_SECTION_OVERHEAD + sizeof payload;
    int sec_ok = 1;
    first[0] = 0;
    for (size_t i = sec0; i < sec0 + sec_len; i++) {
        img[i] ^= 0x55;
        g = stream_of(img, n);
        sisri_read_file_header(g);
        rc = sisri_read_section(g, &s, &buf, 1 << 20, NULL);
        if (rc != SISR_E_CORRUPT && sec_ok) {
            sec_ok = 0;
            snprintf(first, sizeof first, "byte %zu: %d (%s)", i - sec0, rc, sisr_error_name(rc));
        }
        fclose(g);
        img[i] ^= 0x55;
    }
    CHECKF(sec_ok, "section: every byte flip is CORRUPT%s%s", sec_ok ? "" : ", not: ", first);
    int trunc_ok = 1;
    for (size_t k = sec0; k < sec0 + sec_len; k++) {
        g = stream_of(img, k);
        sisri_read_file_header(g);
        rc = sisri_read_section(g, &s, &buf, 1 << 20, NULL);
        if (rc != SISR_E_TRUNCATED) trunc_ok = 0;
        fclose(g);
    }
    CHECK(trunc_ok, "section cut at any length is TRUNCATED");
    g = stream_of(img, n);
    sisri_read_file_header(g);
    rc = sisri_read_section(g, &s, &buf, sizeof payload - 1, NULL);
    fclose(g);
    CHECKF(rc == SISR_E_MEMLIMIT, "section above max_len is MEMLIMIT (%d)", rc);

    /* reserved bits with valid CRCs: UNSUPPORTED */
    int res_ok = 1;
    for (int bit = 1; bit < 8; bit++) {
        f = tmpfile();
        sisri_write_section(f, SISR_SEC_BLOCK, 1u << bit, "x", 1, NULL);
        rewind(f);
        rc = sisri_read_section(f, &s, &buf, 1 << 20, NULL);
        if (rc != SISR_E_UNSUPPORTED) res_ok = 0;
        fclose(f);
    }
    unsigned char sh[SISR_SECTION_OVERHEAD + 1];
    f = tmpfile();
    sisri_write_section(f, SISR_SEC_BLOCK, 0, "x", 1, NULL);
    unsigned char *si = slurp_stream(f, &n);
    fclose(f);
    memcpy(sh, si, sizeof sh);
    free(si);
    for (int i = 2; i < 4; i++) {
        unsigned char t[sizeof sh];
        memcpy(t, sh, sizeof t);
        t[i] = 1;
        sisr_put_le32(t + 8, sisri_crc32(0, t, 8));
        g = stream_of(t, sizeof t);
        rc = sisri_read_section(g, &s, &buf, 1 << 20, NULL);
        fclose(g);
        if (rc != SISR_E_UNSUPPORTED) res_ok = 0;
    }
    CHECK(res_ok, "section: a reserved flag bit or reserved byte with valid CRCs is UNSUPPORTED");
    {
        unsigned char t[sizeof sh];
        memcpy(t, sh, sizeof t);
        sisr_put_le32(t + 4, 0x80000001u); /* above SISR_LIMIT_SECTION */
        sisr_put_le32(t + 8, sisri_crc32(0, t, 8));
        g = stream_of(t, sizeof t);
        rc = sisri_read_section(g, &s, &buf, UINT64_MAX, NULL);
        fclose(g);
        CHECKF(rc == SISR_E_CORRUPT, "section length above 2^31 with a valid header CRC is CORRUPT (%d)", rc);
    }
    sisr_buf_free(&buf);
    free(img);
}

int main(void)
{
    test_container();
    return check_done();
}
