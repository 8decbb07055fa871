/* dict.c - reading (and writing) the dictionary image of dict.h; SPEC.md section 13. */
#include "dict.h"

#include <pthread.h>

#include <stdlib.h>
#include <string.h>

#include "sisr.h"

void sisri_dict_free(sisr_dict *d)
{
    free(d->d.b);
    free(d->about);
    memset(d, 0, sizeof *d);
}


/* ID = CRC-32 of: varint n, varint len, the n * len binary32 values (LE); 0 becomes 1. */
uint32_t sisri_dict_content_id(int n, int len, const float *b)
{
    unsigned char hdr[20], v[4];
    sisr_buf h = {0};
    sisr_buf_varint(&h, (uint64_t)n);
    sisr_buf_varint(&h, (uint64_t)len);
    size_t hl = h.len < sizeof hdr ? h.len : sizeof hdr;
    memcpy(hdr, h.data, hl);
    sisr_buf_free(&h);
    uint32_t crc = sisri_crc32(0, hdr, hl);
    for (size_t i = 0; i < (size_t)n * (size_t)len; i++) {
        sisr_put_f32le(v, b[i]);
        crc = sisri_crc32(crc, v, 4);
    }
    return crc ? crc : 1;
}


int sisri_dict_parse(const unsigned char *p, size_t len, sisr_dict *out)
{
    memset(out, 0, sizeof *out);
    if (len < SISD_MAGIC_LEN || memcmp(p, SISD_MAGIC, SISD_MAGIC_LEN) != 0)
        return len < SISD_MAGIC_LEN && memcmp(p, SISD_MAGIC, len) == 0 ? SISR_E_TRUNCATED
                                                                      : SISR_E_FORMAT;
    if (len < SISD_MAGIC_LEN + 8 + 4) return SISR_E_TRUNCATED;
    /* The whole image is covered by the trailing CRC: check it before trusting any field,
     * except the version, so that a newer dictionary reads "unsupported", not "corrupt". */
    uint32_t crc = sisr_le32(p + len - 4);
    int crc_ok = sisri_crc32(0, p, len - 4) == crc;
    sisr_rd r;
    sisr_rd_init(&r, p + SISD_MAGIC_LEN, len - SISD_MAGIC_LEN - 4);
    unsigned ver = sisr_rd_u8(&r);
    unsigned flags = sisr_rd_u8(&r);
    unsigned res = sisr_rd_u8(&r) | sisr_rd_u8(&r);
    if (!crc_ok) return ver != SISD_VERSION && ver != 0 && ver < 16 ? SISR_E_UNSUPPORTED : SISR_E_CORRUPT;
    if (ver != SISD_VERSION || flags != 0 || res != 0) return SISR_E_UNSUPPORTED;
    uint32_t id = sisr_rd_le32(&r);
    uint64_t n = sisr_rd_varint(&r), L = sisr_rd_varint(&r);
    if (r.err || n < 1 || n > SISD_MAX_BASES || L < 2 || L > SISD_MAX_LEN) return SISR_E_CORRUPT;
    size_t nv = (size_t)n * (size_t)L;
    if (sisr_rd_left(&r) < nv * 4) return SISR_E_CORRUPT;
    float *f = malloc(nv * sizeof *f);
    out->d.b = malloc(nv * sizeof *out->d.b);
    if (!f || !out->d.b) { free(f); return SISR_E_NOMEM; }
    for (size_t i = 0; i < nv; i++) {
        f[i] = sisr_f32le(r.p + 4 * i);
        out->d.b[i] = (double)f[i];
    }
    r.p += nv * 4;
    uint32_t cid = sisri_dict_content_id((int)n, (int)L, f);
    free(f);
    size_t al;
    const unsigned char *a = sisr_rd_bytes(&r, &al, 1 << 16);
    if (r.err || sisr_rd_left(&r) != 0 || cid != id) return SISR_E_CORRUPT;
    for (size_t i = 0; i < nv; i++)
        if (!(out->d.b[i] >= -1e6 && out->d.b[i] <= 1e6)) return SISR_E_CORRUPT; /* NaN too */
    out->about = malloc(al + 1);
    if (!out->about) return SISR_E_NOMEM;
    memcpy(out->about, a, al);
    out->about[al] = 0;
    out->d.n = (int)n;
    out->d.len = (int)L;
    out->id = id;
    return SISR_OK;
}

/* Parsed on first use.  Not thread-safe on the very first call: the library calls it from
 * context creation, before any worker threads exist. */
static sisr_dict builtin;
static int builtin_ok;
static pthread_once_t builtin_once = PTHREAD_ONCE_INIT;

static void parse_builtin(void)
{
    builtin_ok = sisri_dict_parse(sisri_builtin_sisd, sisri_builtin_sisd_len, &builtin) == SISR_OK;
}

/* Parsed once, by whichever thread asks first (contexts of several threads share it). */
const sisr_dict *sisri_dict_builtin(void)
{
    pthread_once(&builtin_once, parse_builtin);
    return builtin_ok ? &builtin : NULL;
}

const char *sisri_dict_error(int rc)
{
    switch (rc) {
    case SISR_E_FORMAT: return "not a .sisd dictionary (wrong magic)";
    case SISR_E_CORRUPT: return "corrupt .sisd dictionary (checksum or field mismatch, or cut short)";
    case SISR_E_TRUNCATED: return "truncated .sisd dictionary";
    case SISR_E_UNSUPPORTED: return ".sisd dictionary of an unsupported version";
    default: return sisr_error_name(rc);
    }
}
