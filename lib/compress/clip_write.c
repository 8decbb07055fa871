/* clip_write.c - writing the CLIP and CLIP_END payloads (clip_write.h, SPEC.md 5.1 and 5.3). */
#include "clip_write.h"
#include "container.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#include "sisr.h"
#include "vocab.h"

static int same_class(const clip_channel *a, const clip_channel *b)
{
    return a->out_dec == b->out_dec && a->bound == b->bound && a->step == b->step &&
           a->max_step == b->max_step && a->fk_k == b->fk_k && a->fk_m == b->fk_m;
}

/* Flag FK: L, then the table (K, the classes' decimals and ladder indices k and m as i16, the
 * channel records) as one zstd frame of content size L (SPEC.md 5.1). */
static int write_fk_table(sisr_buf *b, const clip_info *ci, const int *cls_of, int ncls,
                          const unsigned char *rec)
{
    size_t C = (size_t)ci->desc.nchannels, L = 1 + 5 * (size_t)ncls + 2 * C;
    unsigned char *t = malloc(L);
    size_t cap = ZSTD_compressBound(L);
    void *z = malloc(cap);
    if (!t || !z) {
        free(t);
        free(z);
        return SISR_E_NOMEM;
    }
    t[0] = (unsigned char)ncls;
    for (int k = 0; k < ncls; k++) {
        const clip_channel *ch = &ci->desc.ch[cls_of[k]];
        unsigned char *e = t + 1 + 5 * k;
        e[0] = ch->out_dec;
        e[1] = (unsigned char)(ch->fk_k & 0xFF);
        e[2] = (unsigned char)((ch->fk_k >> 8) & 0xFF);
        e[3] = (unsigned char)(ch->fk_m & 0xFF);
        e[4] = (unsigned char)((ch->fk_m >> 8) & 0xFF);
    }
    memcpy(t + 1 + 5 * ncls, rec, 2 * C);
    size_t zn = ZSTD_compress(z, cap, t, L, 19);
    int rc = ZSTD_isError(zn) ? SISR_E_NOMEM : SISR_OK;
    if (rc == SISR_OK) {
        sisr_buf_varint(b, L);
        sisr_buf_bytes(b, z, zn);
    }
    free(t);
    free(z);
    return rc;
}

/* The prefix as one zstd frame at level 19, with the raw-content dictionary (dict, n) or
 * without (n 0), into a malloc'd *out of *len bytes. */
static int compress_prefix(const clip_info *ci, const void *dict, size_t n, unsigned char **out, size_t *len)
{
    size_t cap = ZSTD_compressBound(ci->prefix_len);
    unsigned char *z = malloc(cap ? cap : 1);
    ZSTD_CCtx *cz = n ? ZSTD_createCCtx() : NULL;
    size_t zn = !z || (n && !cz) ? 0
                : n ? ZSTD_compress_usingDict(cz, z, cap, ci->prefix, ci->prefix_len, dict, n, 19)
                    : ZSTD_compress(z, cap, ci->prefix, ci->prefix_len, 19);
    ZSTD_freeCCtx(cz);
    if (!z || (n && !cz)) { free(z); return SISR_E_NOMEM; }
    if (ZSTD_isError(zn)) { free(z); return SISR_E_GENERIC; }
    *out = z;
    *len = zn;
    return SISR_OK;
}

/* The payload with these flags and this prefix frame. */
static int write_fields(const clip_info *ci, unsigned flags, unsigned flags2, const unsigned char *zpre,
                        size_t npre, sisr_buf *b)
{
    sisr_buf_le64(b, ci->frames);
    sisr_buf_u8(b, flags);
    if (flags & SISR_CLIP_F_FLAGS2) sisr_buf_u8(b, flags2);
    sisr_buf_u8(b, ci->method);
    sisr_buf_varint(b, ci->block_frames);
    sisr_buf_le32(b, ci->dict_id);
    sisr_buf_bytes(b, ci->name, strlen(ci->name));
    sisr_buf_bytes(b, ci->frame_time_text, strlen(ci->frame_time_text));
    sisr_buf_varint(b, ci->njoints);
    sisr_buf_varint(b, ci->nend_sites);
    sisr_buf_f64(b, ci->max_error);
    sisr_buf_f64(b, ci->max_pos_error);
    if (ci->flags & SISR_CLIP_F_TRANSFORM) sisr_buf_f64(b, ci->mean_error);
    if (ci->flags & SISR_CLIP_F_FK) {
        sisr_buf_f64(b, ci->max_fk_error);
        sisr_buf_f64(b, ci->cm_per_unit);
        sisr_buf_u8(b, ci->units_guessed ? 0 : 1);
    }
    /* Channel table: the distinct (decimals, bound, step) of the channels as a table of
     * classes, then per channel kind | role << 3 | class << 6 in one byte (at most 4 classes);
     * with flag FK (the per-channel bounds of --max-fk-error) up to 255 classes of ladder
     * indices and 2-byte records, all in one zstd frame. */
    int C = ci->desc.nchannels, ncls = 0, fk = !!(ci->flags & SISR_CLIP_F_FK);
    int cls_of[SISR_MAX_CLASSES];
    unsigned char *rec = malloc(2 * (size_t)(C ? C : 1));
    if (!rec) return SISR_E_NOMEM;
    for (int c = 0; c < C; c++) {
        const clip_channel *ch = &ci->desc.ch[c];
        int k = 0;
        while (k < ncls && !same_class(&ci->desc.ch[cls_of[k]], ch)) k++;
        if (k == ncls) {
            if (ncls == (fk ? SISR_MAX_CLASSES : 4)) { free(rec); return SISR_E_GENERIC; }
            cls_of[ncls++] = c;
        }
        if (fk) {
            rec[2 * c] = (unsigned char)(ch->kind | ch->role << 3);
            rec[2 * c + 1] = (unsigned char)k;
        } else {
            rec[c] = (unsigned char)(ch->kind | ch->role << 3 | k << 6);
        }
    }
    sisr_buf_varint(b, (uint64_t)C);
    int rc = fk ? write_fk_table(b, ci, cls_of, ncls, rec) : SISR_OK;
    if (!fk) {
        sisr_buf_u8(b, (unsigned)ncls);
        for (int k = 0; k < ncls; k++) {
            const clip_channel *ch = &ci->desc.ch[cls_of[k]];
            sisr_buf_u8(b, ch->out_dec);
            sisr_buf_f64(b, ch->bound);
            sisr_buf_f64(b, ch->step);
        }
        sisr_buf_put(b, rec, (size_t)C);
    }
    free(rec);
    if (rc) return rc;
    sisr_buf_varint(b, ci->prefix_len);
    sisr_buf_varint(b, ci->skeleton_off);
    sisr_buf_varint(b, ci->skeleton_len);
    sisr_buf_bytes(b, zpre, npre);
    return b->oom ? SISR_E_NOMEM : SISR_OK;
}


int sisri_clip_info_write(const clip_info *ci, sisr_buf *b)
{
    /* the prefix with the skeleton vocabulary (flag VOCAB) where that is smaller, counting the
     * flags2 byte it may add */
    unsigned char *zp = NULL, *zv = NULL;
    size_t np = 0, nv = 0, vl;
    const unsigned char *v = sisri_vocab(&vl);
    int rc = compress_prefix(ci, NULL, 0, &zp, &np);
    if (rc == SISR_OK && !v) rc = SISR_E_NOMEM;
    if (rc == SISR_OK) rc = compress_prefix(ci, v, vl, &zv, &nv);
    if (rc == SISR_OK) {
        unsigned flags = ci->flags, flags2 = ci->flags2;
        if (nv + !(flags & SISR_CLIP_F_FLAGS2) < np) {
            flags |= SISR_CLIP_F_FLAGS2;
            flags2 |= SISR_CLIP_F2_VOCAB;
        }
        int vocab = !!(flags2 & SISR_CLIP_F2_VOCAB);
        rc = write_fields(ci, flags, flags2, vocab ? zv : zp, vocab ? nv : np, b);
    }
    free(zp);
    free(zv);
    return rc;
}

int sisri_clip_end_write(const clip_end *ce, sisr_buf *b)
{
    sisr_buf_varint(b, ce->nblocks);
    uint64_t prev_off = 0;
    for (size_t i = 0; i < ce->nblocks; i++) {
        sisr_buf_varint(b, ce->blocks[i].nframes);
        sisr_buf_varint(b, ce->blocks[i].offset - prev_off);
        sisr_buf_le32(b, ce->blocks[i].text_crc);
        prev_off = ce->blocks[i].offset;
    }
    sisr_buf_varint(b, ce->frames);
    sisr_buf_varint(b, ce->original_size);
    sisr_buf_varint(b, ce->output_size);
    sisr_buf_le32(b, ce->header_crc);
    sisr_buf_le32(b, ce->motion_crc);
    sisr_buf_bytes(b, ce->tail, ce->tail_len);
    return b->oom ? SISR_E_NOMEM : SISR_OK;
}

/* Output decimals and quantiser step for a bound: the text rounding (half a unit of the last
 * decimal) plus the grid rounding (step / 2) stay within the bound with a margin. */
void sisri_clip_channel_set_bound(clip_channel *ch, double e)
{
    int d = (int)ceil(-log10(e)) + 2;
    if (d < 1) d = 1;
    if (d > 9) d = 9;
    double margin = pow(10.0, -d);
    ch->out_dec = (unsigned char)d;
    ch->bound = e;
    ch->step = 2.0 * (e - margin);
    ch->max_step = ch->step;
}

void sisri_clip_channel_set_decimals(clip_channel *ch, int d)
{
    if (d <= ch->out_dec) return;
    if (d > 9) d = 9;
    ch->out_dec = (unsigned char)d;
    ch->step = 2.0 * (ch->bound - pow(10.0, -d));
    ch->max_step = ch->step;
}
