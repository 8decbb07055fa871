/* container.c - file header and section framing of .sisr v1 (SPEC.md sections 3 and 4). */
#include "container.h"

#include <string.h>

#include "sisr.h"

static int write_all(FILE *out, const void *p, size_t n)
{
    return fwrite(p, 1, n, out) == n ? SISR_OK : SISR_E_IO;
}

/* Reads exactly n bytes: SISR_E_TRUNCATED on a short read at end of file. */
static int read_all(FILE *in, void *p, size_t n)
{
    size_t got = fread(p, 1, n, in);
    if (got == n) return SISR_OK;
    return ferror(in) ? SISR_E_IO : SISR_E_TRUNCATED;
}

int sisri_write_file_header(FILE *out)
{
    unsigned char h[SISR_FILE_HEADER_LEN];
    memcpy(h, SISR_MAGIC, SISR_MAGIC_LEN);
    h[8] = SISR_FORMAT_VERSION;
    h[9] = 0;
    h[10] = h[11] = 0;
    sisr_put_le32(h + 12, sisri_crc32(0, h, 12));
    return write_all(out, h, sizeof h);
}

int sisri_read_file_header(FILE *in)
{
    unsigned char h[SISR_FILE_HEADER_LEN];
    size_t got = fread(h, 1, sizeof h, in);
    if (ferror(in)) return SISR_E_IO;
    /* Not ours at all: the magic decides, even for a short file. */
    size_t m = got < SISR_MAGIC_LEN ? got : SISR_MAGIC_LEN;
    if (memcmp(h, SISR_MAGIC, m) != 0) return SISR_E_FORMAT;
    if (got < sizeof h) return got == 0 ? SISR_E_FORMAT : SISR_E_TRUNCATED;
    if (sisr_le32(h + 12) != sisri_crc32(0, h, 12)) return SISR_E_CORRUPT;
    if (h[8] != SISR_FORMAT_VERSION || h[9] != 0 || h[10] != 0 || h[11] != 0)
        return SISR_E_UNSUPPORTED;
    return SISR_OK;
}

int sisri_write_section(FILE *out, unsigned type, unsigned flags, const void *payload, size_t len,
                       uint64_t *pos)
{
    if (len > SISR_LIMIT_SECTION) return SISR_E_LIMIT;
    unsigned char h[SISR_SECTION_HEADER_LEN];
    h[0] = (unsigned char)type;
    h[1] = (unsigned char)flags;
    h[2] = h[3] = 0;
    sisr_put_le32(h + 4, (uint32_t)len);
    sisr_put_le32(h + 8, sisri_crc32(0, h, 8));
    unsigned char t[4];
    sisr_put_le32(t, sisri_crc32(0, payload, len));
    int rc = write_all(out, h, sizeof h);
    if (rc == SISR_OK && len) rc = write_all(out, payload, len);
    if (rc == SISR_OK) rc = write_all(out, t, 4);
    if (rc == SISR_OK && pos) *pos += SISR_SECTION_OVERHEAD + len;
    return rc;
}

int sisri_section_known(unsigned type)
{
    switch (type) {
    case SISR_SEC_CLIP: case SISR_SEC_BLOCK: case SISR_SEC_CLIP_END: case SISR_SEC_MODEL_BLOCK:
    case SISR_SEC_DICTIONARY: case SISR_SEC_ARCHIVE_INDEX: case SISR_SEC_END:
        return 1;
    default:
        return 0;
    }
}

/* The payload and CRC of an unknown optional section, read in pieces and checked. */
static int skip_payload(FILE *in, const sisr_section *s)
{
    unsigned char buf[16384], t[4];
    uint32_t crc = 0;
    for (uint64_t n = s->len; n > 0;) {
        size_t k = n < sizeof buf ? (size_t)n : sizeof buf;
        int rc = read_all(in, buf, k);
        if (rc) return rc;
        crc = sisri_crc32(crc, buf, k);
        n -= k;
    }
    int rc = read_all(in, t, 4);
    if (rc) return rc;
    return sisr_le32(t) == crc ? SISR_OK : SISR_E_CORRUPT;
}

int sisri_read_section(FILE *in, sisr_section *s, sisr_buf *payload, uint64_t max_len,
                      uint64_t *pos)
{
    unsigned char h[SISR_SECTION_HEADER_LEN];
    int rc = read_all(in, h, sizeof h);
    if (rc) return rc;
    if (sisr_le32(h + 8) != sisri_crc32(0, h, 8)) return SISR_E_CORRUPT;
    s->type = h[0];
    s->flags = h[1];
    s->len = sisr_le32(h + 4);
    if ((s->flags & SISR_SECTION_F_RESERVED) || h[2] || h[3]) return SISR_E_UNSUPPORTED;
    if (s->len > SISR_LIMIT_SECTION) return SISR_E_CORRUPT;
    payload->len = 0;
    if ((s->flags & SISR_SECTION_F_OPTIONAL) && !sisri_section_known(s->type)) {
        rc = skip_payload(in, s);
        if (rc == SISR_OK && pos) *pos += SISR_SECTION_OVERHEAD + (uint64_t)s->len;
        return rc;
    }
    if (s->len > max_len) return SISR_E_MEMLIMIT;
    if (sisr_buf_reserve(payload, (size_t)s->len + 4)) return SISR_E_NOMEM;
    rc = read_all(in, payload->data, (size_t)s->len + 4);
    if (rc) return rc;
    payload->len = s->len;
    if (sisr_le32(payload->data + s->len) != sisri_crc32(0, payload->data, s->len))
        return SISR_E_CORRUPT;
    if (pos) *pos += SISR_SECTION_OVERHEAD + (uint64_t)s->len;
    return SISR_OK;
}
