/*
 * one_clip.c - sisr_decompress_stream, sisr_decompress_range and sisr_get_info: the one-clip
 * functions of the public API, for a plain file or an archive of one clip (so they sit
 * above the archive reader; the steps of decoding a clip are lib/decompress/dctx.c).
 *
 * When the input can seek, the END section is read first: truncation is detected before any
 * output, --frames jumps to the blocks it needs, and an archive (SPEC.md 14) is recognised;
 * an archive of one clip decodes like a plain file, one of several needs the archive API.
 * The steps themselves are in dctx.c.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "dctx.h"

/* What the END section of a seekable input names: a plain clip (*idx read from its
 * CLIP_END), or an archive (*archive set). */
static int read_index(sisr_dctx *d, FILE *in, clip_end *idx, int *archive, uint64_t *size,
                      uint64_t *idx_off)
{
    uint64_t off = 0, nclips;
    sisr_buf buf = {0};
    *archive = 0;
    int rc = sisri_dctx_read_end(d, in, &off, &nclips, size);
    if (rc == SISR_OK) {
        sisr_section s;
        rc = sisri_dctx_section_at(d, in, off, &s, &buf);
        if (rc == SISR_OK && s.type == SISR_SEC_ARCHIVE_INDEX) *archive = 1;
        else if (rc == SISR_OK && (s.type != SISR_SEC_CLIP_END || nclips != 1)) rc = SISR_E_CORRUPT;
        else if (rc == SISR_OK) rc = sisri_clip_end_read(idx, buf.data, buf.len, d->memlimit);
    }
    sisr_buf_free(&buf);
    *idx_off = off;
    return rc;
}

/* An archive given to the one-clip functions: fine with one clip, else say what to do. */
static int open_single(sisr_dctx *d, FILE *in, sisr_archive **a)
{
    int rc = sisr_archive_open(d, in, a);
    if (rc) return rc;
    if (sisr_archive_clips(*a) != 1) {
        rc = sisri_dctx_fail(d, SISR_E_PARAM, "an archive of %zu clips: choose one (sisr_archive_open), or extract "
                       "them all", sisr_archive_clips(*a));
        sisr_archive_close(*a);
        *a = NULL;
    }
    return rc;
}

int sisr_decompress_stream(sisr_dctx *d, FILE *in, FILE *out)
{
    d->message[0] = 0;
    sisri_dctx_forget_file_dicts(d);
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end idx, ce;
    memset(&idx, 0, sizeof idx);
    memset(&ce, 0, sizeof ce);
    sisr_buf buf = {0};
    const char *where = NULL;
    int have_index = 0, archive = 0;
    uint64_t size = 0, ce_pos = 0, idx_off = 0;
    int rc = sisri_read_file_header(in);
    if (rc) goto done;
    uint64_t pos = SISR_FILE_HEADER_LEN;
    if (sisri_dctx_seekable(in)) {
        where = "index";
        rc = read_index(d, in, &idx, &archive, &size, &idx_off);
        if (rc) goto done;
        if (archive) {
            sisr_archive *a;
            rc = open_single(d, in, &a);
            if (rc == SISR_OK) {
                rc = sisr_archive_decode(a, 0, out);
                sisr_archive_close(a);
            }
            return rc; /* the message is set */
        }
        have_index = 1;
        if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
    }
    rc = sisri_dctx_decode_group(d, in, &pos, have_index ? &idx : NULL, out, &ci, &ce, &ce_pos, &where);
    if (rc) goto done;
    where = "index";
    if (have_index && ce_pos != idx_off) { rc = SISR_E_CORRUPT; goto done; } /* END names it */
    where = "end of file";
    sisr_section s;
    rc = sisri_dctx_next_section(d, in, &s, &buf, &pos);
    if (rc) goto done;
    if (s.type == SISR_SEC_CLIP || s.type == SISR_SEC_ARCHIVE_INDEX) {
        rc = sisri_dctx_fail(d, SISR_E_PARAM, "an archive of several clips, read from a pipe: archives "
                       "need a seekable input (a file)");
        goto done;
    }
    if (s.type != SISR_SEC_END || s.len != SISR_END_PAYLOAD_LEN) { rc = SISR_E_CORRUPT; goto done; }
    if (fgetc(in) != EOF) {
        rc = sisri_dctx_fail(d, SISR_E_CORRUPT, "corrupt data: trailing bytes after the end of the .sisr stream");
        goto done;
    }
    if (out && fflush(out) != 0) rc = SISR_E_IO;
done:
    if (rc && !d->message[0]) sisri_dctx_fail_code(d, rc, where);
    sisr_buf_free(&buf);
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&idx);
    sisri_clip_end_free(&ce);
    return rc;
}

int sisr_decompress_range(sisr_dctx *d, FILE *in, uint64_t first, uint64_t count, FILE *out)
{
    d->message[0] = 0;
    sisri_dctx_forget_file_dicts(d);
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end idx;
    memset(&idx, 0, sizeof idx);
    sisr_buf buf = {0};
    block_text text = {0};
    const char *where = NULL;
    uint64_t pos = SISR_FILE_HEADER_LEN, size = 0, idx_off = 0;
    int archive = 0;
    int rc = sisri_read_file_header(in);
    if (rc) goto done;
    if (!sisri_dctx_seekable(in)) {
        rc = sisri_dctx_fail(d, SISR_E_PARAM, "a frame range needs a seekable input (a file, not a pipe)");
        goto done;
    }
    where = "index";
    rc = read_index(d, in, &idx, &archive, &size, &idx_off);
    if (rc) goto done;
    if (archive) {
        sisr_archive *a;
        rc = open_single(d, in, &a);
        if (rc == SISR_OK) {
            rc = sisr_archive_decode_range(a, 0, first, count, out);
            sisr_archive_close(a);
        }
        return rc;
    }
    if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
    where = "clip header";
    block_model_opt mo;
    rc = sisri_dctx_read_clip(d, in, &ci, &buf, &pos, &mo, 1);
    if (rc) goto done;
    rc = sisri_dctx_range_text(d, in, &ci, &mo, &idx, first, count, out, NULL, &where);
    if (rc == SISR_OK && fflush(out) != 0) rc = SISR_E_IO;
done:
    if (rc && !d->message[0]) sisri_dctx_fail_code(d, rc, where);
    sisr_buf_free(&buf);
    sisri_block_text_free(&text);
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&idx);
    return rc;
}


/* sisr_get_info of an archive of one clip: that clip's entry and CLIP. */
static int archive_info(sisr_dctx *d, FILE *in, sisr_info *info)
{
    sisr_archive *a;
    int rc = open_single(d, in, &a);
    if (rc) return rc;
    rc = sisr_archive_info(a, 0, info);
    sisr_archive_close(a);
    return rc;
}

int sisr_get_info(sisr_dctx *d, FILE *in, sisr_info *info)
{
    d->message[0] = 0;
    memset(info, 0, sizeof *info);
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end ce;
    memset(&ce, 0, sizeof ce);
    sisr_buf buf = {0};
    const char *where = NULL;
    uint64_t pos = SISR_FILE_HEADER_LEN;
    unsigned model_blocks = 0;
    int archive = 0;
    uint64_t size = 0;
    sisri_dctx_forget_file_dicts(d);
    int rc = sisri_read_file_header(in);
    if (rc) goto done;
    if (sisri_dctx_seekable(in)) {
        where = "index";
        uint64_t ce_off;
        rc = read_index(d, in, &ce, &archive, &size, &ce_off);
        if (rc) goto done;
        if (archive) {
            rc = archive_info(d, in, info);
            goto done;
        }
        if (fseeko(in, 0, SEEK_END) != 0) { rc = SISR_E_IO; goto done; }
        pos = (uint64_t)ftello(in);
        if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
        where = "clip header";
        uint64_t p2 = 0;
        block_model_opt mo;
        rc = sisri_dctx_read_clip(d, in, &ci, &buf, &p2, &mo, 0);
        if (rc) goto done;
        /* the type byte of each block section, through the index */
        for (size_t b = 0; b < ce.nblocks; b++) {
            if (fseeko(in, (off_t)ce.blocks[b].offset, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
            if (fgetc(in) == SISR_SEC_MODEL_BLOCK) model_blocks++;
        }
    } else {
        where = "clip header";
        block_model_opt mo;
        rc = sisri_dctx_read_clip(d, in, &ci, &buf, &pos, &mo, 0);
        if (rc) goto done;
        for (;;) {
            sisr_section s;
            where = "block";
            rc = sisri_dctx_next_section(d, in, &s, &buf, &pos);
            if (rc) goto done;
            if (s.type == SISR_SEC_BLOCK) continue;
            if (s.type == SISR_SEC_MODEL_BLOCK) { model_blocks++; continue; }
            if (s.type == SISR_SEC_CLIP_END) {
                rc = sisri_clip_end_read(&ce, buf.data, buf.len, d->memlimit);
                if (rc) goto done;
                continue;
            }
            if (s.type == SISR_SEC_END) break;
            if (s.type == SISR_SEC_CLIP || s.type == SISR_SEC_ARCHIVE_INDEX) {
                rc = sisri_dctx_fail(d, SISR_E_PARAM, "an archive of several clips, read from a pipe: "
                               "archives need a seekable input (a file)");
                goto done;
            }
            rc = SISR_E_CORRUPT;
            goto done;
        }
    }
    rc = sisri_dctx_fill_info(d, &ci, &ce, model_blocks, pos, info);
done:
    if (rc && !d->message[0]) sisri_dctx_fail_code(d, rc, where);
    sisr_buf_free(&buf);
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&ce);
    return rc;
}
