/*
 * archive_write.c - the archive writer (sisr.h "Writing an archive", SPEC.md 14).
 *
 * A clip arrives as the image of a one-clip file.  Its group (CLIP ... CLIP_END) is stored
 * with two changes only: the CLIP's name becomes the clip's path, and the CLIP_END's block
 * offsets move with the group.  Offsets are absolute but coded as deltas (5.3), so only the
 * first one changes.  The block sections are copied byte for byte: nothing is re-encoded,
 * which is also how append works (the old groups keep their offsets because the file up to
 * them is copied unchanged).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "archive.h"
#include "clip_write.h"
#include "container.h"
#include "dict.h"
#include "sisr.h"
#include "vocab.h"

#include <zstd.h>

struct sisr_archive_writer_s {
    FILE *out;
    uint64_t pos;       /* bytes written so far = offset of the next section */
    int started;        /* the file header is written */
    int has_clips;      /* a clip (or a copied archive) is in: no more dictionaries */
    archive_index ix;
    /* the skeleton base (14.4): the last clip stored with its prefix alone; the next clips code
     * theirs against it when that halves it */
    uint64_t base_off;
    char *base_prefix;
    size_t base_len;
    char message[512];
};

static int wfail(sisr_archive_writer *w, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->message, sizeof w->message, fmt, ap);
    va_end(ap);
    return code;
}

/* A failed write of the archive, with the system's reason ("No space left on device"). */
static int write_failed(sisr_archive_writer *w)
{
    int e = errno;
    return e ? wfail(w, SISR_E_IO, "write error: %s", strerror(e)) : wfail(w, SISR_E_IO, "write error");
}

sisr_archive_writer *sisr_archive_writer_create(FILE *out)
{
    sisr_archive_writer *w = calloc(1, sizeof *w);
    if (w) w->out = out;
    return w;
}

void sisr_archive_writer_free(sisr_archive_writer *w)
{
    if (!w) return;
    sisri_archive_index_free(&w->ix);
    free(w->base_prefix);
    free(w);
}

const char *sisr_archive_writer_message(const sisr_archive_writer *w) { return w ? w->message : ""; }

static int start(sisr_archive_writer *w)
{
    if (w->started) return SISR_OK;
    errno = 0;
    if (sisri_write_file_header(w->out)) return write_failed(w);
    w->pos = SISR_FILE_HEADER_LEN;
    w->started = 1;
    return SISR_OK;
}

static int put_section(sisr_archive_writer *w, unsigned type, const void *p, size_t n)
{
    errno = 0;
    return sisri_write_section(w->out, type, 0, p, n, &w->pos) ? write_failed(w)
                                                               : SISR_OK;
}

int sisr_archive_writer_add_dictionary(sisr_archive_writer *w, const void *image, size_t len)
{
    if (w->has_clips) return wfail(w, SISR_E_PARAM, "a dictionary must come before the clips");
    sisr_dict d;
    int rc = sisri_dict_parse(image, len, &d);
    sisri_dict_free(&d);
    if (rc) return wfail(w, rc, "%s", sisri_dict_error(rc));
    rc = start(w);
    return rc ? rc : put_section(w, SISR_SEC_DICTIONARY, image, len);
}

/* Copies the sections of the old archive f from the end of its header to offset end,
 * checking each one's CRCs on the way (a damaged archive is refused, never extended), and
 * that they are the dictionaries then the groups (CLIP, blocks, CLIP_END) and end exactly at
 * `end`.  The file header was checked when f was opened. */
static int copy_checked(sisr_archive_writer *w, FILE *f, uint64_t end)
{
    unsigned char h[SISR_FILE_HEADER_LEN], buf[65536];
    if (fseeko(f, 0, SEEK_SET) != 0 || fread(h, 1, sizeof h, f) != sizeof h)
        return wfail(w, SISR_E_IO, "read error");
    errno = 0;
    if (fwrite(h, 1, sizeof h, w->out) != sizeof h) return write_failed(w);
    uint64_t at = SISR_FILE_HEADER_LEN;
    int in_group = 0, seen_clip = 0;
    while (at < end) {
        unsigned char sh[SISR_SECTION_HEADER_LEN];
        if (end - at < SISR_SECTION_OVERHEAD || fread(sh, 1, sizeof sh, f) != sizeof sh ||
            sisr_le32(sh + 8) != sisri_crc32(0, sh, 8) || sh[1] || sh[2] || sh[3])
            return wfail(w, SISR_E_CORRUPT, "the archive is damaged (section at offset %llu): not "
                         "appended to; sisrz -t tells more", (unsigned long long)at);
        unsigned type = sh[0];
        uint64_t len = sisr_le32(sh + 4);
        int order_ok = type == SISR_SEC_DICTIONARY ? !seen_clip
                     : type == SISR_SEC_CLIP ? !in_group
                     : type == SISR_SEC_BLOCK || type == SISR_SEC_MODEL_BLOCK || type == SISR_SEC_CLIP_END ? in_group
                     : 0;
        if (!order_ok || len > end - at - SISR_SECTION_OVERHEAD)
            return wfail(w, SISR_E_CORRUPT, "the archive is damaged (section at offset %llu): not "
                         "appended to; sisrz -t tells more", (unsigned long long)at);
        in_group = type == SISR_SEC_CLIP ? 1 : type == SISR_SEC_CLIP_END ? 0 : in_group;
        seen_clip |= type == SISR_SEC_CLIP;
        errno = 0;
        if (fwrite(sh, 1, sizeof sh, w->out) != sizeof sh) return write_failed(w);
        uint32_t crc = 0;
        for (uint64_t n = len; n > 0;) {
            size_t k = n < sizeof buf ? (size_t)n : sizeof buf;
            if (fread(buf, 1, k, f) != k) return wfail(w, SISR_E_IO, "read error");
            crc = sisri_crc32(crc, buf, k);
            errno = 0;
            if (fwrite(buf, 1, k, w->out) != k) return write_failed(w);
            n -= k;
        }
        unsigned char t[4];
        if (fread(t, 1, 4, f) != 4) return wfail(w, SISR_E_IO, "read error");
        if (sisr_le32(t) != crc)
            return wfail(w, SISR_E_CORRUPT, "the archive is damaged (section at offset %llu): not "
                         "appended to; sisrz -t tells more", (unsigned long long)at);
        errno = 0;
        if (fwrite(t, 1, 4, w->out) != 4) return write_failed(w);
        at += SISR_SECTION_OVERHEAD + len;
    }
    if (in_group)
        return wfail(w, SISR_E_CORRUPT, "the archive is damaged (its last clip has no end): not "
                     "appended to");
    w->pos = at;
    return SISR_OK;
}

int sisr_archive_writer_copy(sisr_archive_writer *w, sisr_dctx *dctx, FILE *old)
{
    if (w->started) return wfail(w, SISR_E_PARAM, "an archive to append to must come first");
    sisr_archive *a;
    int rc = sisr_archive_open(dctx, old, &a);
    if (rc) return wfail(w, rc, "%s", sisr_dctx_message(dctx));
    /* everything up to the end of the last group, byte for byte (its offsets stay true) */
    uint64_t end = sisri_archive_reader_groups_end(a);
    rc = copy_checked(w, old, end);
    const archive_index *ix = sisri_archive_reader_index(a);
    for (size_t i = 0; i < ix->n && rc == SISR_OK; i++)
        if (sisri_archive_index_add(&w->ix, &ix->e[i])) rc = wfail(w, SISR_E_NOMEM, "out of memory");
    sisr_archive_close(a);
    if (rc) return rc;
    w->started = 1;
    w->has_clips = 1;
    return SISR_OK;
}

/* One section of an in-memory image at *off: type, payload pointer and length, CRCs
 * checked; *off moves past it. */
static int mem_section(const unsigned char *p, size_t len, size_t *off, unsigned *type,
                       const unsigned char **payload, size_t *plen)
{
    if (len - *off < SISR_SECTION_OVERHEAD) return SISR_E_TRUNCATED;
    const unsigned char *h = p + *off;
    uint32_t l = sisr_le32(h + 4);
    if (sisr_le32(h + 8) != sisri_crc32(0, h, 8) || h[1] || h[2] || h[3]) return SISR_E_CORRUPT;
    if (l > len - *off - SISR_SECTION_OVERHEAD) return SISR_E_TRUNCATED;
    if (sisr_le32(h + 12 + l) != sisri_crc32(0, h + 12, l)) return SISR_E_CORRUPT;
    *type = h[0];
    *payload = h + 12;
    *plen = l;
    *off += SISR_SECTION_OVERHEAD + l;
    return SISR_OK;
}

/* The clip's prefix as a zstd frame coded against the base's prefix (a raw-content
 * dictionary, after the skeleton vocabulary when the clip has flag VOCAB: SPEC.md 5.1), into
 * *out; SISR_OK or SISR_E_NOMEM. */
static int prefix_against_base(const sisr_archive_writer *w, const clip_info *ci, sisr_buf *out)
{
    size_t cap = ZSTD_compressBound(ci->prefix_len), vl = 0;
    void *z = malloc(cap ? cap : 1);
    ZSTD_CCtx *cz = ZSTD_createCCtx();
    sisr_buf dict = {0};
    if (ci->flags2 & SISR_CLIP_F2_VOCAB) {
        const unsigned char *v = sisri_vocab(&vl);
        if (v) sisr_buf_put(&dict, v, vl);
        else dict.oom = 1;
    }
    sisr_buf_put(&dict, w->base_prefix, w->base_len);
    int rc = SISR_E_NOMEM;
    if (z && cz && !dict.oom) {
        size_t zn = ZSTD_compress_usingDict(cz, z, cap, ci->prefix, ci->prefix_len, dict.data, dict.len, 19);
        if (!ZSTD_isError(zn)) {
            sisr_buf_varint(out, w->base_off);
            sisr_buf_bytes(out, z, zn);
            rc = out->oom ? SISR_E_NOMEM : SISR_OK;
        } else {
            rc = SISR_E_GENERIC;
        }
    }
    ZSTD_freeCCtx(cz);
    free(z);
    sisr_buf_free(&dict);
    return rc;
}

/* Offset of the name field in a CLIP payload (after frames, flags, flags2 if FLAGS2, method,
 * block_frames and the dictionary ID: SPEC.md 5.1). */
static int clip_name_field(const unsigned char *p, size_t len, size_t *name_at, size_t *after)
{
    sisr_rd r;
    sisr_rd_init(&r, p, len);
    sisr_rd_le64(&r);
    if (sisr_rd_u8(&r) & SISR_CLIP_F_FLAGS2) sisr_rd_u8(&r);
    sisr_rd_u8(&r);
    sisr_rd_varint(&r);
    sisr_rd_le32(&r);
    *name_at = (size_t)(r.p - p);
    size_t nl;
    if (!sisr_rd_bytes(&r, &nl, SISR_LIMIT_NAME) || r.err) return SISR_E_CORRUPT;
    *after = (size_t)(r.p - p);
    return SISR_OK;
}

int sisr_archive_writer_add(sisr_archive_writer *w, const void *data, size_t len, const char *name)
{
    const unsigned char *img = data;
    size_t nlen = strlen(name);
    if (!sisri_archive_name_ok(name, nlen))
        return wfail(w, SISR_E_PARAM, "'%s': not a valid clip path (relative, '/' separated, "
                     "no '.' or '..' component)", name);
    if (len < SISR_FILE_HEADER_LEN + 3 * SISR_SECTION_OVERHEAD + SISR_END_PAYLOAD_LEN ||
        memcmp(img, SISR_MAGIC, SISR_MAGIC_LEN) != 0)
        return wfail(w, SISR_E_PARAM, "not a .sisr image");
    /* END: one clip, whose CLIP_END it names */
    size_t end_at = len - SISR_END_SECTION_LEN, off = end_at;
    unsigned type;
    const unsigned char *pl;
    size_t plen;
    int rc = mem_section(img, len, &off, &type, &pl, &plen);
    if (rc || type != SISR_SEC_END || plen != SISR_END_PAYLOAD_LEN || sisr_le64(pl + 8) != 1)
        return wfail(w, SISR_E_PARAM, "not a one-clip .sisr image");
    size_t ce_at = (size_t)sisr_le64(pl);
    /* CLIP first, right after the header */
    off = SISR_FILE_HEADER_LEN;
    const unsigned char *clip;
    size_t clip_len;
    rc = mem_section(img, len, &off, &type, &clip, &clip_len);
    if (rc || type != SISR_SEC_CLIP || ce_at < off || ce_at >= end_at)
        return wfail(w, SISR_E_PARAM, "not a one-clip .sisr image");
    size_t blocks_at = off;
    size_t ce_off = ce_at;
    const unsigned char *cep;
    size_t cel;
    rc = mem_section(img, len, &ce_off, &type, &cep, &cel);
    if (rc || type != SISR_SEC_CLIP_END || ce_off != end_at)
        return wfail(w, SISR_E_PARAM, "not a one-clip .sisr image");
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end ce;
    memset(&ce, 0, sizeof ce);
    sisr_buf np = {0}, nce = {0};
    size_t name_at, after;
    rc = sisri_clip_info_read(&ci, clip, clip_len, UINT64_MAX);
    if (rc == SISR_E_DICTIONARY) rc = SISR_E_CORRUPT; /* an archive's clip, not a file's */
    if (rc == SISR_OK) rc = sisri_clip_end_read(&ce, cep, cel, UINT64_MAX);
    if (rc == SISR_OK) rc = clip_name_field(clip, clip_len, &name_at, &after);
    if (rc) {
        rc = wfail(w, SISR_E_PARAM, "not a valid .sisr image (%s)", sisr_error_name(rc));
        goto done;
    }
    if ((rc = start(w))) goto done;
    /* the CLIP with the clip's path as its name, and its prefix coded against the base's
     * when that halves it (else it becomes the base) */
    uint64_t clip_off = w->pos;
    sisr_buf_put(&np, clip, name_at);
    sisr_buf_bytes(&np, name, nlen);
    sisr_buf_put(&np, clip + after, ci.prefix_field - after);
    size_t alone = clip_len - ci.prefix_field;
    sisr_buf ref = {0};
    if (w->base_prefix && (rc = prefix_against_base(w, &ci, &ref)) != SISR_OK) {
        sisr_buf_free(&ref);
        rc = wfail(w, rc, "out of memory");
        goto done;
    }
    if (w->base_prefix && ref.len < alone / 2) {
        np.data[8] |= SISR_CLIP_F_PREFIX_REF; /* the flags byte (5.1) */
        sisr_buf_put(&np, ref.data, ref.len);
    } else {
        sisr_buf_put(&np, clip + ci.prefix_field, alone);
        free(w->base_prefix);
        w->base_prefix = ci.prefix;
        w->base_len = ci.prefix_len;
        w->base_off = clip_off;
        ci.prefix = NULL;
    }
    sisr_buf_free(&ref);
    if (np.oom) { rc = wfail(w, SISR_E_NOMEM, "out of memory"); goto done; }
    /* where the blocks land minus where they were */
    int64_t shift = (int64_t)(clip_off + SISR_SECTION_OVERHEAD + np.len) - (int64_t)blocks_at;
    for (size_t b = 0; b < ce.nblocks; b++) ce.blocks[b].offset = (uint64_t)((int64_t)ce.blocks[b].offset + shift);
    if (sisri_clip_end_write(&ce, &nce)) { rc = wfail(w, SISR_E_NOMEM, "out of memory"); goto done; }
    w->has_clips = 1;
    if ((rc = put_section(w, SISR_SEC_CLIP, np.data, np.len))) goto done;
    errno = 0;
    if (fwrite(img + blocks_at, 1, ce_at - blocks_at, w->out) != ce_at - blocks_at) {
        rc = write_failed(w);
        goto done;
    }
    w->pos += ce_at - blocks_at;
    uint64_t clip_end_off = w->pos;
    if ((rc = put_section(w, SISR_SEC_CLIP_END, nce.data, nce.len))) goto done;
    archive_entry e = {clip_off, clip_end_off, w->pos - clip_off, ce.frames, ce.original_size,
                       ce.output_size, (uint32_t)ci.desc.nchannels, (char *)name, ci.frame_time_text};
    if (sisri_archive_index_add(&w->ix, &e)) rc = wfail(w, SISR_E_NOMEM, "out of memory");
done:
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&ce);
    sisr_buf_free(&np);
    sisr_buf_free(&nce);
    return rc;
}

int sisr_archive_writer_finish(sisr_archive_writer *w)
{
    if (w->ix.n == 0) return wfail(w, SISR_E_PARAM, "an archive needs at least one clip");
    int rc = sisri_archive_index_names_distinct(&w->ix);
    if (rc == SISR_E_CORRUPT) return wfail(w, SISR_E_PARAM, "two clips have the same path");
    if (rc) return wfail(w, rc, "out of memory");
    sisr_buf b = {0};
    if (sisri_archive_index_write(&w->ix, &b)) {
        sisr_buf_free(&b);
        return wfail(w, SISR_E_NOMEM, "out of memory");
    }
    uint64_t index_off = w->pos;
    rc = put_section(w, SISR_SEC_ARCHIVE_INDEX, b.data, b.len);
    sisr_buf_free(&b);
    if (rc) return rc;
    unsigned char endp[SISR_END_PAYLOAD_LEN];
    sisr_put_le64(endp, index_off);
    sisr_put_le64(endp + 8, w->ix.n);
    if ((rc = put_section(w, SISR_SEC_END, endp, sizeof endp))) return rc;
    errno = 0;
    return fflush(w->out) == 0 ? SISR_OK : write_failed(w);
}
