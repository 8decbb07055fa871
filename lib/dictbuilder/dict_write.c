/* dict_write.c - sisri_dict_serialise (dict_write.h): the .sisd image of SPEC.md 13. */
#include "dict_write.h"

#include <stdlib.h>
#include <string.h>

#include "sisr.h"

int sisri_dict_serialise(const sparse_dict *d, const char *about, sisr_buf *out, uint32_t *id_out)
{
    if (d->n < 1 || d->n > SISD_MAX_BASES || d->len < 2 || d->len > SISD_MAX_LEN) return SISR_E_PARAM;
    size_t nv = (size_t)d->n * (size_t)d->len;
    float *f = malloc(nv * sizeof *f);
    if (!f) return SISR_E_NOMEM;
    for (size_t i = 0; i < nv; i++) f[i] = (float)d->b[i];
    uint32_t id = sisri_dict_content_id(d->n, d->len, f);
    size_t start = out->len;
    sisr_buf_put(out, SISD_MAGIC, SISD_MAGIC_LEN);
    sisr_buf_u8(out, SISD_VERSION);
    sisr_buf_u8(out, 0);
    sisr_buf_u8(out, 0);
    sisr_buf_u8(out, 0);
    sisr_buf_le32(out, id);
    sisr_buf_varint(out, (uint64_t)d->n);
    sisr_buf_varint(out, (uint64_t)d->len);
    if (sisr_buf_reserve(out, nv * 4) == 0) {
        for (size_t i = 0; i < nv; i++) sisr_put_f32le(out->data + out->len + 4 * i, f[i]);
        out->len += nv * 4;
    }
    free(f);
    const char *a = about ? about : "";
    sisr_buf_bytes(out, a, strlen(a));
    if (out->oom) return SISR_E_NOMEM;
    sisr_buf_le32(out, sisri_crc32(0, out->data + start, out->len - start));
    if (out->oom) return SISR_E_NOMEM;
    if (id_out) *id_out = id;
    return SISR_OK;
}
