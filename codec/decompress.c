/*
 * decompress.c - sisr_decompress_stream, sisr_decompress_range and sisr_get_info.
 *
 * The decoder trusts nothing: every section is CRC-checked, every count bounded (memory
 * limit), and the decoded text is checked against the CRCs the encoder computed on the same
 * text, block by block and for the whole clip, so a damaged file is reported and never
 * silently decoded wrong.  When the input can seek, the index at the end is read first:
 * truncation is detected before any output, and --frames jumps to the blocks it needs.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "clip.h"
#include "container.h"
#include "dict.h"
#include "model.h"
#include "sisr.h"

/* Bytes of decoder memory per value of a block (values, branch state, grids, text). */
#define BYTES_PER_VALUE 96

struct sisr_dctx_s {
    uint64_t memlimit;
    sisr_message_fn msg;
    sisr_progress_fn progress;
    void *opaque;
    char message[1024];
    char *info_name, *info_ftt;
    sisr_dict user_dict; /* -D: loaded by sisr_dctx_load_dictionary (id 0: none) */
};

sisr_dctx *sisr_dctx_create(void)
{
    sisr_dctx *d = calloc(1, sizeof *d);
    if (d) d->memlimit = (uint64_t)512 << 20;
    return d;
}

void sisr_dctx_free(sisr_dctx *d)
{
    if (!d) return;
    free(d->info_name);
    free(d->info_ftt);
    sisr_dict_free(&d->user_dict);
    free(d);
}

int sisr_dctx_load_dictionary(sisr_dctx *d, const void *data, size_t len)
{
    sisr_dict_free(&d->user_dict);
    int rc = sisr_dict_parse(data, len, &d->user_dict);
    if (rc) {
        sisr_dict_free(&d->user_dict);
        snprintf(d->message, sizeof d->message, "not a valid .sisd dictionary (%s)", sisr_error_name(rc));
    }
    return rc;
}

int sisr_dctx_set_memlimit(sisr_dctx *d, uint64_t bytes)
{
    if (bytes < (1u << 20)) {
        snprintf(d->message, sizeof d->message, "memory limit must be at least 1 MiB");
        return SISR_E_PARAM;
    }
    d->memlimit = bytes;
    return SISR_OK;
}

void sisr_dctx_set_callbacks(sisr_dctx *d, sisr_message_fn msg, sisr_progress_fn progress,
                             void *opaque)
{
    d->msg = msg;
    d->progress = progress;
    d->opaque = opaque;
}

const char *sisr_dctx_message(const sisr_dctx *d) { return d ? d->message : ""; }

static int fail(sisr_dctx *d, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->message, sizeof d->message, fmt, ap);
    va_end(ap);
    return code;
}

/* The standard wording of each error for a .sisr input. */
static int fail_code(sisr_dctx *d, int code, const char *where)
{
    switch (code) {
    case SISR_E_FORMAT: return fail(d, code, "not in .sisr format");
    case SISR_E_TRUNCATED: return fail(d, code, "truncated file: unexpected end of input%s%s", where ? " in " : "", where ? where : "");
    case SISR_E_CORRUPT: return fail(d, code, "corrupt data%s%s (checksum or field mismatch)", where ? " in " : "", where ? where : "");
    case SISR_E_UNSUPPORTED: return fail(d, code, "unsupported version or feature%s%s: a newer sisr may read it", where ? " in " : "", where ? where : "");
    case SISR_E_MEMLIMIT: return fail(d, code, "decoding needs more memory than the limit (%llu MiB); raise it with --memlimit", (unsigned long long)(d->memlimit >> 20));
    case SISR_E_NOMEM: return fail(d, code, "out of memory");
    case SISR_E_IO: return fail(d, code, "read or write error");
    default: return fail(d, code, "%s", sisr_error_name(code));
    }
}

static int write_out(FILE *out, const void *p, size_t n)
{
    if (!out || n == 0) return SISR_OK;
    return fwrite(p, 1, n, out) == n ? SISR_OK : SISR_E_IO;
}

/* The 12 header bytes of an END section, its header CRC included. */
static int is_end_header(const unsigned char *h)
{
    return h[0] == SISR_SEC_END && h[1] == 0 && h[2] == 0 && h[3] == 0 &&
           sisr_le32(h + 4) == SISR_END_PAYLOAD_LEN && sisr_le32(h + 8) == sisr_crc32(0, h, 8);
}

/* Whether an END section header stands in the last 4 KiB before the final 32 bytes. */
static int end_header_before(sisr_dctx *d, FILE *in, off_t size)
{
    unsigned char win[4096 + SISR_END_SECTION_LEN];
    off_t start = size - (off_t)sizeof win;
    if (start < SISR_FILE_HEADER_LEN) start = SISR_FILE_HEADER_LEN;
    size_t len = (size_t)(size - start);
    if (fseeko(in, start, SEEK_SET) != 0 || fread(win, 1, len, in) != len) return 0;
    for (size_t i = len - SISR_END_SECTION_LEN; i-- > 0;)
        if (is_end_header(win + i)) {
            unsigned long long extra = (unsigned long long)(len - i - SISR_END_SECTION_LEN);
            snprintf(d->message, sizeof d->message,
                     "corrupt data: %llu byte%s after the end of the .sisr stream", extra,
                     extra == 1 ? "" : "s");
            return 1;
        }
    return 0;
}

/* Reads the END section and the CLIP_END it points to; leaves the stream position anywhere. */
static int read_index(sisr_dctx *d, FILE *in, clip_end *ce, sisr_buf *buf)
{
    if (fseeko(in, 0, SEEK_END) != 0) return SISR_E_IO;
    off_t size = ftello(in);
    if (size < (off_t)(SISR_FILE_HEADER_LEN + SISR_END_SECTION_LEN)) return SISR_E_TRUNCATED;
    if (fseeko(in, size - SISR_END_SECTION_LEN, SEEK_SET) != 0) return SISR_E_IO;
    unsigned char tail[SISR_END_SECTION_LEN];
    if (fread(tail, 1, sizeof tail, in) != sizeof tail) return SISR_E_IO;
    if (!is_end_header(tail)) {
        /* The file does not end with an END section: cut short, unless an END section
         * stands a little earlier (bytes were appended after it). */
        return end_header_before(d, in, size) ? SISR_E_CORRUPT : SISR_E_TRUNCATED;
    }
    if (fseeko(in, size - SISR_END_SECTION_LEN, SEEK_SET) != 0) return SISR_E_IO;
    sisr_section s;
    int rc = sisr_read_section(in, &s, buf, SISR_END_PAYLOAD_LEN, NULL);
    if (rc) return rc == SISR_E_TRUNCATED ? SISR_E_IO : rc; /* the header was intact: damage */
    uint64_t off = sisr_le64(buf->data), nclips = sisr_le64(buf->data + 8);
    if (nclips != 1 || off < SISR_FILE_HEADER_LEN || off >= (uint64_t)size) return SISR_E_CORRUPT;
    if (fseeko(in, (off_t)off, SEEK_SET) != 0) return SISR_E_IO;
    rc = sisr_read_section(in, &s, buf, d->memlimit, NULL);
    if (rc) return rc == SISR_E_TRUNCATED ? SISR_E_CORRUPT : rc;
    if (s.type != SISR_SEC_CLIP_END) return SISR_E_CORRUPT;
    return clip_end_read(ce, buf->data, buf->len, d->memlimit);
}

static int seekable(FILE *in)
{
    off_t p = ftello(in);
    return p >= 0 && fseeko(in, p, SEEK_SET) == 0;
}

/* Reads the next section, skipping unknown optional ones. */
static int next_section(sisr_dctx *d, FILE *in, sisr_section *s, sisr_buf *buf, uint64_t *pos)
{
    for (;;) {
        int rc = sisr_read_section(in, s, buf, d->memlimit, pos);
        if (rc) return rc;
        if (s->type == SISR_SEC_CLIP || s->type == SISR_SEC_BLOCK ||
            s->type == SISR_SEC_MODEL_BLOCK || s->type == SISR_SEC_CLIP_END || s->type == SISR_SEC_END)
            return SISR_OK;
        if (!(s->flags & SISR_SECTION_F_OPTIONAL)) return SISR_E_UNSUPPORTED;
    }
}

static int check_clip_memory(sisr_dctx *d, const clip_info *ci)
{
    uint64_t need = (uint64_t)ci->block_frames * (uint64_t)(ci->desc.nchannels + 1) * BYTES_PER_VALUE +
                    ci->prefix_len;
    return need > d->memlimit ? SISR_E_MEMLIMIT : SISR_OK;
}

/* The dictionary a clip names: the user's (-D) or the built-in one, by ID. */
static int resolve_dict(sisr_dctx *d, const clip_info *ci, const sparse_dict **out)
{
    *out = NULL;
    if (ci->dict_id == 0) return SISR_OK;
    if (d->user_dict.id == ci->dict_id) {
        *out = &d->user_dict.d;
        return SISR_OK;
    }
    const sisr_dict *b = sisr_dict_builtin();
    if (b && b->id == ci->dict_id) {
        *out = &b->d;
        return SISR_OK;
    }
    if (d->user_dict.id)
        return fail(d, SISR_E_DICTIONARY,
                    "dictionary mismatch: the file needs dictionary %08x, -D gives %08x",
                    (unsigned)ci->dict_id, (unsigned)d->user_dict.id);
    return fail(d, SISR_E_DICTIONARY,
                "dictionary mismatch: the file needs dictionary %08x, which is not the built-in "
                "one (%08x); give it with -D FILE.sisd", (unsigned)ci->dict_id,
                b ? (unsigned)b->id : 0u);
}

static int read_clip(sisr_dctx *d, FILE *in, clip_info *ci, sisr_buf *buf, uint64_t *pos,
                     block_model_opt *mo, int mo_needed)
{
    sisr_section s;
    int rc = next_section(d, in, &s, buf, pos);
    if (rc) return rc;
    if (s.type != SISR_SEC_CLIP) return SISR_E_CORRUPT;
    rc = clip_info_read(ci, buf->data, buf->len, d->memlimit);
    if (rc) return rc;
    rc = check_clip_memory(d, ci);
    if (rc) return rc;
    memset(mo, 0, sizeof *mo);
    return mo_needed ? resolve_dict(d, ci, &mo->dict) : SISR_OK;
}

/* The model options of a block section, or an error if the section cannot be one. */
static int block_opt(const sisr_section *s, const block_model_opt *mo, const block_model_opt **out)
{
    *out = NULL;
    if (s->type == SISR_SEC_BLOCK) return SISR_OK;
    if (s->type != SISR_SEC_MODEL_BLOCK || !mo->dict) return SISR_E_CORRUPT;
    *out = mo;
    return SISR_OK;
}

int sisr_decompress_stream(sisr_dctx *d, FILE *in, FILE *out)
{
    d->message[0] = 0;
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end idx, ce;
    memset(&idx, 0, sizeof idx);
    memset(&ce, 0, sizeof ce);
    sisr_buf buf = {0};
    block_text text = {0};
    FILE *spool = NULL;
    const char *where = NULL;
    int have_index = 0;
    int rc = sisr_read_file_header(in);
    if (rc) goto done;
    uint64_t pos = SISR_FILE_HEADER_LEN;
    if (seekable(in)) {
        where = "index";
        rc = read_index(d, in, &idx, &buf);
        if (rc) goto done;
        have_index = 1;
        if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
    }
    where = "clip header";
    block_model_opt mo;
    rc = read_clip(d, in, &ci, &buf, &pos, &mo, 1);
    if (rc) goto done;

    /* The header text needs the frame count (lossy): from the index, from an exact CLIP
     * field, or, failing both (a pipe from a pipe), after the motion: spool it meanwhile. */
    FILE *mout = out;
    uint32_t header_crc = 0;
    if (ci.desc.lossless) {
        header_crc = sisr_crc32(0, ci.prefix, ci.prefix_len);
        rc = write_out(out, ci.prefix, ci.prefix_len);
    } else if (have_index || (ci.flags & SISR_CLIP_F_FRAMES_EXACT)) {
        rc = clip_lossy_header(&ci, have_index ? idx.frames : ci.frames, &text);
        if (rc == SISR_OK) {
            header_crc = sisr_crc32(0, text.text, text.len);
            rc = write_out(out, text.text, text.len);
        }
    } else if (out) {
        spool = tmpfile();
        if (!spool) { rc = SISR_E_IO; goto done; }
        mout = spool;
    }
    if (rc) goto done;
    uint64_t frames = 0, out_size = 0;
    uint32_t motion_crc = 0;
    size_t nblock = 0;
    for (;;) {
        sisr_section s;
        where = "block";
        rc = next_section(d, in, &s, &buf, &pos);
        if (rc) goto done;
        if (s.type == SISR_SEC_BLOCK || s.type == SISR_SEC_MODEL_BLOCK) {
            uint64_t first;
            size_t n;
            const block_model_opt *bo;
            text.len = 0;
            rc = block_opt(&s, &mo, &bo);
            if (rc) goto done;
            rc = block_decode(&ci.desc, buf.data, buf.len, ci.block_frames, bo, &first, &n, &text);
            if (rc) goto done;
            if (first != frames) { rc = SISR_E_CORRUPT; goto done; }
            uint32_t tcrc = sisr_crc32(0, text.text, text.len);
            if (have_index && (nblock >= idx.nblocks || idx.blocks[nblock].text_crc != tcrc ||
                               idx.blocks[nblock].nframes != n)) {
                rc = SISR_E_CORRUPT;
                goto done;
            }
            motion_crc = sisr_crc32_combine(motion_crc, tcrc, text.len); /* one pass over the text */
            out_size += text.len;
            rc = write_out(mout, text.text, text.len);
            if (rc) goto done;
            frames += n;
            nblock++;
            if (d->progress && d->progress(d->opaque, pos, 0)) {
                rc = fail(d, SISR_E_INTERRUPTED, "interrupted");
                goto done;
            }
            continue;
        }
        if (s.type != SISR_SEC_CLIP_END) { rc = SISR_E_CORRUPT; goto done; }
        where = "index";
        rc = clip_end_read(&ce, buf.data, buf.len, d->memlimit);
        if (rc) goto done;
        break;
    }
    /* Everything the encoder computed must match what was decoded. */
    if (ce.frames != frames || ce.nblocks != nblock) { rc = SISR_E_CORRUPT; goto done; }
    if (ci.desc.lossless) {
        motion_crc = sisr_crc32(motion_crc, ce.tail, ce.tail_len);
        out_size += ce.tail_len + ci.prefix_len;
        rc = write_out(mout, ce.tail, ce.tail_len);
        if (rc) goto done;
    } else if (spool || !out || !(have_index || (ci.flags & SISR_CLIP_F_FRAMES_EXACT))) {
        text.len = 0;
        rc = clip_lossy_header(&ci, frames, &text);
        if (rc) goto done;
        header_crc = sisr_crc32(0, text.text, text.len);
        rc = write_out(out, text.text, text.len);
        if (rc) goto done;
        if (spool) {
            char tmp[65536];
            size_t got;
            rewind(spool);
            while ((got = fread(tmp, 1, sizeof tmp, spool)) > 0)
                if ((rc = write_out(out, tmp, got))) goto done;
            if (ferror(spool)) { rc = SISR_E_IO; goto done; }
        }
    }
    if (ce.motion_crc != motion_crc || ce.header_crc != header_crc) {
        where = "motion data";
        rc = SISR_E_CORRUPT;
        goto done;
    }
    where = "end of file";
    sisr_section s;
    rc = next_section(d, in, &s, &buf, &pos);
    if (rc) goto done;
    if (s.type != SISR_SEC_END || s.len != SISR_END_PAYLOAD_LEN) { rc = SISR_E_CORRUPT; goto done; }
    if (fgetc(in) != EOF) {
        rc = fail(d, SISR_E_CORRUPT, "corrupt data: trailing bytes after the end of the .sisr stream");
        goto done;
    }
    if (out && fflush(out) != 0) rc = SISR_E_IO;
done:
    if (rc && !d->message[0]) fail_code(d, rc, where);
    if (spool) fclose(spool);
    sisr_buf_free(&buf);
    block_text_free(&text);
    clip_info_free(&ci);
    clip_end_free(&idx);
    clip_end_free(&ce);
    return rc;
}

/* Canonical frame lines of a decoded lossless block: tokens separated by single spaces. */
static int write_frames(FILE *out, const clip_info *ci, const block_text *t, uint64_t skip,
                        uint64_t count)
{
    const char *eol = ci->desc.crlf ? "\r\n" : "\n";
    int C = ci->desc.nchannels;
    size_t i = 0;
    for (uint64_t f = 0; f < skip + count; f++) {
        for (int c = 0; c < C; c++) {
            while (i < t->len && (t->text[i] == ' ' || t->text[i] == '\t' || t->text[i] == '\r' || t->text[i] == '\n')) i++;
            size_t s = i;
            while (i < t->len && !(t->text[i] == ' ' || t->text[i] == '\t' || t->text[i] == '\r' || t->text[i] == '\n')) i++;
            if (f < skip) continue;
            if (c && write_out(out, " ", 1)) return SISR_E_IO;
            if (write_out(out, t->text + s, i - s)) return SISR_E_IO;
        }
        if (f >= skip && write_out(out, eol, strlen(eol))) return SISR_E_IO;
    }
    return SISR_OK;
}

int sisr_decompress_range(sisr_dctx *d, FILE *in, uint64_t first, uint64_t count, FILE *out)
{
    d->message[0] = 0;
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end idx;
    memset(&idx, 0, sizeof idx);
    sisr_buf buf = {0};
    block_text text = {0};
    const char *where = NULL;
    uint64_t pos = SISR_FILE_HEADER_LEN;
    int rc = sisr_read_file_header(in);
    if (rc) goto done;
    if (!seekable(in)) {
        rc = fail(d, SISR_E_PARAM, "a frame range needs a seekable input (a file, not a pipe)");
        goto done;
    }
    where = "index";
    rc = read_index(d, in, &idx, &buf);
    if (rc) goto done;
    if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
    where = "clip header";
    block_model_opt mo;
    rc = read_clip(d, in, &ci, &buf, &pos, &mo, 1);
    if (rc) goto done;
    if (first > idx.frames) first = idx.frames;
    if (count == 0 || count > idx.frames - first) count = idx.frames - first;
    rc = clip_lossy_header(&ci, count, &text);
    if (rc == SISR_OK) rc = write_out(out, text.text, text.len);
    if (rc) goto done;
    uint64_t end = first + count;
    for (size_t b = 0; b < idx.nblocks && rc == SISR_OK; b++) {
        const index_entry *e = &idx.blocks[b];
        if (e->first_frame + e->nframes <= first || e->first_frame >= end) continue;
        where = "block";
        sisr_section s;
        if (fseeko(in, (off_t)e->offset, SEEK_SET) != 0) { rc = SISR_E_IO; break; }
        rc = sisr_read_section(in, &s, &buf, d->memlimit, NULL);
        if (rc) break;
        const block_model_opt *bo;
        rc = block_opt(&s, &mo, &bo);
        if (rc) break;
        uint64_t bf;
        size_t n;
        text.len = 0;
        rc = block_decode(&ci.desc, buf.data, buf.len, ci.block_frames, bo, &bf, &n, &text);
        if (rc) break;
        if (bf != e->first_frame || n != e->nframes || sisr_crc32(0, text.text, text.len) != e->text_crc) {
            rc = SISR_E_CORRUPT;
            break;
        }
        uint64_t skip = first > bf ? first - bf : 0;
        uint64_t take = (end < bf + n ? end : bf + n) - (bf + skip);
        rc = write_frames(out, &ci, &text, skip, take);
    }
    if (rc == SISR_OK && fflush(out) != 0) rc = SISR_E_IO;
done:
    if (rc && !d->message[0]) fail_code(d, rc, where);
    sisr_buf_free(&buf);
    block_text_free(&text);
    clip_info_free(&ci);
    clip_end_free(&idx);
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
    int rc = sisr_read_file_header(in);
    if (rc) goto done;
    if (seekable(in)) {
        where = "index";
        rc = read_index(d, in, &ce, &buf);
        if (rc) goto done;
        if (fseeko(in, 0, SEEK_END) != 0) { rc = SISR_E_IO; goto done; }
        pos = (uint64_t)ftello(in);
        if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
        where = "clip header";
        uint64_t p2 = 0;
        block_model_opt mo;
        rc = read_clip(d, in, &ci, &buf, &p2, &mo, 0);
        if (rc) goto done;
        /* the type byte of each block section, through the index */
        for (size_t b = 0; b < ce.nblocks; b++) {
            if (fseeko(in, (off_t)ce.blocks[b].offset, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
            if (fgetc(in) == SISR_SEC_MODEL_BLOCK) model_blocks++;
        }
    } else {
        where = "clip header";
        block_model_opt mo;
        rc = read_clip(d, in, &ci, &buf, &pos, &mo, 0);
        if (rc) goto done;
        for (;;) {
            sisr_section s;
            where = "block";
            rc = next_section(d, in, &s, &buf, &pos);
            if (rc) goto done;
            if (s.type == SISR_SEC_BLOCK) continue;
            if (s.type == SISR_SEC_MODEL_BLOCK) { model_blocks++; continue; }
            if (s.type == SISR_SEC_CLIP_END) {
                rc = clip_end_read(&ce, buf.data, buf.len, d->memlimit);
                if (rc) goto done;
                continue;
            }
            if (s.type == SISR_SEC_END) break;
            rc = SISR_E_CORRUPT;
            goto done;
        }
    }
    /* The CRC of the whole decoded file, from those of its header and motion text. */
    uint64_t header_len = ci.prefix_len;
    if (!ci.desc.lossless) {
        block_text ht = {0};
        rc = clip_lossy_header(&ci, ce.frames, &ht);
        header_len = ht.len;
        block_text_free(&ht);
        if (rc) goto done;
    }
    if (ce.output_size < header_len) { rc = SISR_E_CORRUPT; goto done; }
    info->checksum = sisr_crc32_combine(ce.header_crc, ce.motion_crc, ce.output_size - header_len);
    info->output_size = ce.output_size;
    free(d->info_name);
    free(d->info_ftt);
    d->info_name = ci.name;
    d->info_ftt = ci.frame_time_text;
    ci.name = ci.frame_time_text = NULL;
    info->format_version = SISR_FORMAT_VERSION;
    info->original_name = d->info_name;
    info->frames = ce.frames;
    info->joints = ci.njoints;
    info->end_sites = ci.nend_sites;
    info->channels = (unsigned)ci.desc.nchannels;
    info->frame_time_text = d->info_ftt;
    info->frame_time = strtod(d->info_ftt, NULL);
    info->original_size = ce.original_size;
    info->compressed_size = pos;
    info->lossless = ci.desc.lossless;
    info->max_error = ci.max_error;
    info->max_pos_error = ci.max_pos_error;
    info->blocks = (unsigned)ce.nblocks;
    info->dict_id = ci.dict_id;
    info->method = ci.method;
    info->model_blocks = model_blocks;
done:
    if (rc && !d->message[0]) fail_code(d, rc, where);
    sisr_buf_free(&buf);
    clip_info_free(&ci);
    clip_end_free(&ce);
    return rc;
}
