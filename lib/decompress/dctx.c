/*
 * dctx.c - the decoder context and the steps every decoding path shares (see dctx.h).
 *
 * The decoder trusts nothing: every section is CRC-checked, every count bounded (memory
 * limit), and the decoded text is checked against the CRCs the encoder computed on the same
 * text, block by block and for the whole clip, so a damaged file is reported and never
 * silently decoded wrong.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "block_dec.h"
#include "dctx.h"
#include "jobs.h"
#include "token.h"
#include "model.h"

sisr_dctx *sisr_dctx_create(void)
{
    sisr_dctx *d = calloc(1, sizeof *d);
    if (d) {
        d->memlimit = SISR_DEFAULT_MEMLIMIT;
        d->threads = 1;
    }
    return d;
}

void sisri_dctx_forget_file_dicts(sisr_dctx *d)
{
    for (int i = 0; i < d->nfile_dicts; i++) sisri_dict_free(&d->file_dicts[i]);
    d->nfile_dicts = 0;
}

void sisr_dctx_free(sisr_dctx *d)
{
    if (!d) return;
    free(d->info_name);
    free(d->info_ftt);
    sisri_dict_free(&d->user_dict);
    sisri_dctx_forget_file_dicts(d);
    free(d);
}

int sisr_dctx_load_dictionary(sisr_dctx *d, const void *data, size_t len)
{
    sisri_dict_free(&d->user_dict);
    int rc = sisri_dict_parse(data, len, &d->user_dict);
    if (rc) {
        sisri_dict_free(&d->user_dict);
        snprintf(d->message, sizeof d->message, "%s", sisri_dict_error(rc));
    }
    return rc;
}

int sisr_dctx_set_threads(sisr_dctx *d, int threads)
{
    if (threads < 0 || threads > 256) {
        snprintf(d->message, sizeof d->message, "threads must be 0..256");
        return SISR_E_PARAM;
    }
    d->threads = threads == 0 ? sisr_cores() : threads;
    return SISR_OK;
}

int sisr_dctx_set_max_output(sisr_dctx *d, uint64_t bytes)
{
    d->max_output = bytes;
    return SISR_OK;
}

int sisri_dctx_check_output(sisr_dctx *d, uint64_t bytes, int at_least)
{
    if (!d->max_output || bytes <= d->max_output) return SISR_OK;
    return sisri_dctx_fail(d, SISR_E_LIMIT, "the decoded output would be %s%llu bytes, more than the "
                     "output limit (%llu bytes)", at_least ? "at least " : "",
                     (unsigned long long)bytes, (unsigned long long)d->max_output);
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

int sisri_dctx_fail(sisr_dctx *d, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->message, sizeof d->message, fmt, ap);
    va_end(ap);
    return code;
}

int sisri_dctx_fail_code(sisr_dctx *d, int code, const char *where)
{
    const char *in = where ? " in " : "", *w = where ? where : "";
    switch (code) {
    case SISR_E_FORMAT: return sisri_dctx_fail(d, code, "not in .sisr format");
    case SISR_E_TRUNCATED: return sisri_dctx_fail(d, code, "truncated file: unexpected end of input%s%s", in, w);
    case SISR_E_CORRUPT: return sisri_dctx_fail(d, code, "corrupt data%s%s (checksum or field mismatch)", in, w);
    case SISR_E_UNSUPPORTED: return sisri_dctx_fail(d, code, "unsupported version or feature%s%s: a newer sisr may read it", in, w);
    case SISR_E_MEMLIMIT: return sisri_dctx_fail(d, code, "decoding needs more memory than the limit (%llu MiB)", (unsigned long long)(d->memlimit >> 20));
    case SISR_E_NOMEM: return sisri_dctx_fail(d, code, "out of memory");
    case SISR_E_IO: return sisri_dctx_fail(d, code, "read or write error");
    default: return sisri_dctx_fail(d, code, "%s", sisr_error_name(code));
    }
}

static int write_out(FILE *out, const void *p, size_t n)
{
    if (!out || n == 0) return SISR_OK;
    return fwrite(p, 1, n, out) == n ? SISR_OK : SISR_E_IO;
}

int sisri_dctx_seekable(FILE *in)
{
    off_t p = ftello(in);
    return p >= 0 && fseeko(in, p, SEEK_SET) == 0;
}

/* The 12 header bytes of an END section, its header CRC included. */
static int is_end_header(const unsigned char *h)
{
    return h[0] == SISR_SEC_END && h[1] == 0 && h[2] == 0 && h[3] == 0 &&
           sisr_le32(h + 4) == SISR_END_PAYLOAD_LEN && sisr_le32(h + 8) == sisri_crc32(0, h, 8);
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

int sisri_dctx_read_end(sisr_dctx *d, FILE *in, uint64_t *last_off, uint64_t *nclips, uint64_t *size_out)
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
    sisr_buf buf = {0};
    int rc = sisri_read_section(in, &s, &buf, SISR_END_PAYLOAD_LEN, NULL);
    if (rc) {
        sisr_buf_free(&buf);
        return rc == SISR_E_TRUNCATED ? SISR_E_IO : rc; /* the header was intact: damage */
    }
    *last_off = sisr_le64(buf.data);
    *nclips = sisr_le64(buf.data + 8);
    sisr_buf_free(&buf);
    *size_out = (uint64_t)size;
    if (*nclips == 0 || *nclips > SISR_ARCHIVE_MAX_CLIPS || *last_off < SISR_FILE_HEADER_LEN ||
        *last_off >= (uint64_t)size - SISR_END_SECTION_LEN)
        return SISR_E_CORRUPT;
    return SISR_OK;
}

int sisri_dctx_section_at(sisr_dctx *d, FILE *in, uint64_t off, sisr_section *s, sisr_buf *buf)
{
    if (fseeko(in, (off_t)off, SEEK_SET) != 0) return SISR_E_IO;
    int rc = sisri_read_section(in, s, buf, d->memlimit, NULL);
    return rc == SISR_E_TRUNCATED ? SISR_E_CORRUPT : rc;
}

int sisri_dctx_next_section(sisr_dctx *d, FILE *in, sisr_section *s, sisr_buf *buf, uint64_t *pos)
{
    for (;;) {
        int rc = sisri_read_section(in, s, buf, d->memlimit, pos);
        if (rc) return rc;
        if (sisri_section_known(s->type)) return SISR_OK;
        if (!(s->flags & SISR_SECTION_F_OPTIONAL)) return SISR_E_UNSUPPORTED;
    }
}

/* A DICTIONARY section: the .sisd image of 13, kept for the clips of this file. */
static int add_file_dict(sisr_dctx *d, const sisr_buf *buf)
{
    if (d->nfile_dicts >= DCTX_MAX_FILE_DICTS) return SISR_E_UNSUPPORTED;
    sisr_dict *fd = &d->file_dicts[d->nfile_dicts];
    int rc = sisri_dict_parse(buf->data, buf->len, fd);
    if (rc) {
        sisri_dict_free(fd);
        /* inside a CRC-checked section, a bad image is damage (a newer one: unsupported) */
        return rc == SISR_E_UNSUPPORTED || rc == SISR_E_NOMEM ? rc : SISR_E_CORRUPT;
    }
    d->nfile_dicts++;
    return SISR_OK;
}

int sisri_dctx_read_file_dicts(sisr_dctx *d, FILE *in, uint64_t *pos, sisr_buf *buf)
{
    sisri_dctx_forget_file_dicts(d);
    for (;;) {
        uint64_t at = *pos;
        sisr_section s;
        int rc = sisri_dctx_next_section(d, in, &s, buf, pos);
        if (rc) return rc;
        if (s.type == SISR_SEC_CLIP) {
            *pos = at;
            return fseeko(in, (off_t)at, SEEK_SET) == 0 ? SISR_OK : SISR_E_IO;
        }
        if (s.type != SISR_SEC_DICTIONARY) return SISR_E_CORRUPT;
        rc = add_file_dict(d, buf);
        if (rc) return rc;
    }
}

/* What a clip needs, checked before any output: its prefix and the largest block it can
 * have, block_frames or, when the CLIP's frame count is exact, the clip's frames (the nominal
 * 4096 of a 100-frame clip of 1,400 channels would refuse a file that decodes in a fifth of
 * the limit).  Each block is checked again with its own frame count (block_fits_memory). */
static int check_clip_memory(sisr_dctx *d, const clip_info *ci)
{
    uint64_t n = ci->block_frames;
    if ((ci->flags & SISR_CLIP_F_FRAMES_EXACT) && ci->frames < n) n = ci->frames ? ci->frames : 1;
    uint64_t need = dctx_block_memory(n, ci->desc.nchannels) + ci->prefix_len;
    return need > d->memlimit ? SISR_E_MEMLIMIT : SISR_OK;
}

/* The frames of a block payload (its second varint) against the memory limit. */
static int block_fits_memory(const sisr_dctx *d, const clip_info *ci, const sisr_buf *payload)
{
    sisr_rd r;
    sisr_rd_init(&r, payload->data, payload->len);
    (void)sisr_rd_varint(&r);
    uint64_t n = sisr_rd_varint(&r);
    if (r.err || n == 0 || n > ci->block_frames) return SISR_E_CORRUPT;
    return dctx_block_memory(n, ci->desc.nchannels) + ci->prefix_len > d->memlimit ? SISR_E_MEMLIMIT
                                                                                     : SISR_OK;
}

/* The dictionary a clip names: the file's own, the user's (-D) or the built-in one, by ID. */
static int resolve_dict(sisr_dctx *d, const clip_info *ci, const sparse_dict **out)
{
    *out = NULL;
    if (ci->dict_id == 0) return SISR_OK;
    for (int i = 0; i < d->nfile_dicts; i++)
        if (d->file_dicts[i].id == ci->dict_id) {
            *out = &d->file_dicts[i].d;
            return SISR_OK;
        }
    if (d->user_dict.id == ci->dict_id) {
        *out = &d->user_dict.d;
        return SISR_OK;
    }
    const sisr_dict *b = sisri_dict_builtin();
    if (b && b->id == ci->dict_id) {
        *out = &b->d;
        return SISR_OK;
    }
    if (d->user_dict.id)
        return sisri_dctx_fail(d, SISR_E_DICTIONARY,
                         "dictionary mismatch: the file needs dictionary %08x, the one given is %08x",
                         (unsigned)ci->dict_id, (unsigned)d->user_dict.id);
    return sisri_dctx_fail(d, SISR_E_DICTIONARY,
                     "dictionary mismatch: the file needs dictionary %08x, which is not the built-in "
                     "one (%08x)", (unsigned)ci->dict_id,
                     b ? (unsigned)b->id : 0u);
}

/* A CLIP (payload in buf, at offset at) whose prefix is coded against the prefix of the
 * earlier CLIP at ci->prefix_ref (archives, SPEC.md 14.4): that one is read, then this one
 * again with its prefix; the stream is left where it was. */
static int read_with_ref(sisr_dctx *d, FILE *in, clip_info *ci, sisr_buf *buf, uint64_t at)
{
    uint64_t ref = ci->prefix_ref;
    off_t here = ftello(in);
    if (here < 0) return SISR_E_CORRUPT;
    if (ref >= at) return SISR_E_CORRUPT;
    sisr_buf rb = {0};
    clip_info rci;
    memset(&rci, 0, sizeof rci);
    sisr_section s;
    int rc = sisri_dctx_section_at(d, in, ref, &s, &rb);
    if (rc == SISR_OK && s.type != SISR_SEC_CLIP) rc = SISR_E_CORRUPT;
    if (rc == SISR_OK) rc = sisri_clip_info_read(&rci, rb.data, rb.len, d->memlimit);
    if (rc == SISR_E_DICTIONARY) rc = SISR_E_CORRUPT; /* a reference never names another */
    if (rc == SISR_OK) {
        sisri_clip_info_free(ci);
        rc = sisri_clip_info_read_ref(ci, buf->data, buf->len, d->memlimit, rci.prefix, rci.prefix_len);
        if (rc == SISR_E_DICTIONARY) rc = SISR_E_CORRUPT;
    }
    sisri_clip_info_free(&rci);
    sisr_buf_free(&rb);
    if (fseeko(in, here, SEEK_SET) != 0 && rc == SISR_OK) rc = SISR_E_IO;
    return rc;
}

int sisri_dctx_read_clip(sisr_dctx *d, FILE *in, clip_info *ci, sisr_buf *buf, uint64_t *pos,
                   block_model_opt *mo, int need_dict)
{
    sisr_section s;
    int rc;
    for (;;) {
        rc = sisri_dctx_next_section(d, in, &s, buf, pos);
        if (rc) return rc;
        if (s.type != SISR_SEC_DICTIONARY) break;
        /* a pipe meets the file's dictionaries here, before its first (only) CLIP */
        rc = add_file_dict(d, buf);
        if (rc) return rc;
    }
    if (s.type != SISR_SEC_CLIP) return SISR_E_CORRUPT;
    rc = sisri_clip_info_read(ci, buf->data, buf->len, d->memlimit);
    if (rc == SISR_E_DICTIONARY && ci->prefix_ref)
        rc = read_with_ref(d, in, ci, buf, *pos - SISR_SECTION_OVERHEAD - buf->len);
    if (rc) return rc;
    rc = check_clip_memory(d, ci);
    if (rc) return rc;
    memset(mo, 0, sizeof *mo);
    return need_dict ? resolve_dict(d, ci, &mo->dict) : SISR_OK;
}

int sisri_dctx_block_opt(const sisr_section *s, const block_model_opt *mo, const block_model_opt **out)
{
    *out = NULL;
    if (s->type == SISR_SEC_BLOCK) return SISR_OK;
    if (s->type != SISR_SEC_MODEL_BLOCK || !mo->dict) return SISR_E_CORRUPT;
    *out = mo;
    return SISR_OK;
}

/* One block section of a batch (sisri_dctx_decode_group): decoded at once with the others. */
typedef struct {
    sisr_buf payload;
    uint64_t offset;   /* of the block's section in the file */
    const block_model_opt *bo;
    uint64_t first;
    size_t n;
    block_text text;
    int rc;
} dec_job;

typedef struct {
    const clip_info *ci;
    const block_model_opt *mo;
    dec_job *jobs;
} dec_batch;

static void decode_block_job(void *arg, int j)
{
    dec_batch *b = arg;
    dec_job *jb = &b->jobs[j];
    jb->text.len = 0;
    jb->rc = sisri_block_decode(&b->ci->desc, jb->payload.data, jb->payload.len, b->ci->block_frames,
                          jb->bo, &jb->first, &jb->n, &jb->text);
}

int sisri_dctx_decode_group(sisr_dctx *d, FILE *in, uint64_t *pos, const clip_end *idx, FILE *out,
                      clip_info *ci, clip_end *ce, uint64_t *ce_pos, const char **where)
{
    sisr_buf buf = {0};
    block_text text = {0};
    FILE *spool = NULL;
    uint64_t *offsets = NULL; /* of the blocks met, for the CLIP_END read after them (pipes) */
    *where = "clip header";
    block_model_opt mo;
    int rc = sisri_dctx_read_clip(d, in, ci, &buf, pos, &mo, 1);
    if (rc) goto done;

    /* The header text needs the frame count (lossy): from the index, from an exact CLIP
     * field, or, failing both (a pipe from a pipe), after the motion: spool it meanwhile. */
    FILE *mout = out;
    uint32_t header_crc = 0;
    if (ci->desc.lossless) {
        header_crc = sisri_crc32(0, ci->prefix, ci->prefix_len);
        rc = write_out(out, ci->prefix, ci->prefix_len);
    } else if (idx || (ci->flags & SISR_CLIP_F_FRAMES_EXACT)) {
        rc = sisri_clip_lossy_header(ci, idx ? idx->frames : ci->frames, &text);
        if (rc == SISR_OK) {
            header_crc = sisri_crc32(0, text.text, text.len);
            rc = write_out(out, text.text, text.len);
        }
    } else if (out) {
        spool = tmpfile();
        if (!spool) { rc = SISR_E_IO; goto done; }
        mout = spool;
    }
    if (rc) goto done;
    /* a decompression bomb is refused before any block when the index says what it makes */
    if (idx && (rc = sisri_dctx_check_output(d, idx->output_size, 0))) goto done;
    uint64_t frames = 0, out_size = 0;
    uint32_t motion_crc = 0;
    size_t nblock = 0, offcap = 0;
    /* blocks in flight: the threads asked for, as many as the memory limit allows */
    uint64_t per_block = dctx_block_memory(ci->block_frames, ci->desc.nchannels);
    int nt = d->threads > 1 ? d->threads : 1;
    if (per_block && (uint64_t)nt > d->memlimit / per_block) nt = (int)(d->memlimit / per_block);
    if (nt < 1) nt = 1;
    dec_batch bt = {ci, &mo, calloc((size_t)nt, sizeof(dec_job))};
    if (!bt.jobs) { rc = SISR_E_NOMEM; goto done; }
    for (int at_end = 0; !at_end;) {
        /* read up to nt block sections, decode them at once, check and write them in order */
        int nb = 0;
        sisr_section s;
        while (nb < nt) {
            *where = "block";
            rc = sisri_dctx_next_section(d, in, &s, &bt.jobs[nb].payload, pos);
            if (rc) goto done_batch;
            if (s.type != SISR_SEC_BLOCK && s.type != SISR_SEC_MODEL_BLOCK) {
                at_end = 1;
                break;
            }
            rc = sisri_dctx_block_opt(&s, &mo, &bt.jobs[nb].bo);
            if (rc == SISR_OK) rc = block_fits_memory(d, ci, &bt.jobs[nb].payload);
            if (rc) goto done_batch;
            bt.jobs[nb].offset = *pos - SISR_SECTION_OVERHEAD - bt.jobs[nb].payload.len;
            nb++;
        }
        sisri_jobs_run(nb, decode_block_job, &bt);
        for (int j = 0; j < nb; j++) {
            dec_job *jb = &bt.jobs[j];
            rc = jb->rc;
            if (rc) goto done_batch;
            if (jb->first != frames) { rc = SISR_E_CORRUPT; goto done_batch; }
            uint32_t tcrc = sisri_crc32(0, jb->text.text, jb->text.len);
            /* the index must be right for a random-access reader too: where each block is,
             * not only what it holds */
            if (idx && (nblock >= idx->nblocks || idx->blocks[nblock].text_crc != tcrc ||
                        idx->blocks[nblock].nframes != jb->n || idx->blocks[nblock].offset != jb->offset)) {
                rc = SISR_E_CORRUPT;
                goto done_batch;
            }
            if (nblock == offcap) {
                size_t nc = offcap ? 2 * offcap : 64;
                uint64_t *no = realloc(offsets, nc * sizeof *no);
                if (!no) { rc = SISR_E_NOMEM; goto done_batch; }
                offsets = no;
                offcap = nc;
            }
            offsets[nblock] = jb->offset;
            motion_crc = sisri_crc32_combine(motion_crc, tcrc, jb->text.len); /* one pass over the text */
            out_size += jb->text.len;
            if ((rc = sisri_dctx_check_output(d, out_size, 1))) goto done_batch; /* from a pipe */
            rc = write_out(mout, jb->text.text, jb->text.len);
            if (rc) goto done_batch;
            frames += jb->n;
            nblock++;
        }
        if (nb && d->progress && d->progress(d->opaque, *pos, 0)) {
            rc = sisri_dctx_fail(d, SISR_E_INTERRUPTED, "interrupted");
            goto done_batch;
        }
        if (at_end) {
            /* the section after the blocks: the clip's CLIP_END */
            if (s.type != SISR_SEC_CLIP_END) { rc = SISR_E_CORRUPT; goto done_batch; }
            *where = "index";
            *ce_pos = *pos - SISR_SECTION_OVERHEAD - bt.jobs[nb].payload.len;
            rc = sisri_clip_end_read(ce, bt.jobs[nb].payload.data, bt.jobs[nb].payload.len, d->memlimit);
        }
    }
done_batch:
    for (int j = 0; j < nt; j++) {
        sisr_buf_free(&bt.jobs[j].payload);
        sisri_block_text_free(&bt.jobs[j].text);
    }
    free(bt.jobs);
    if (rc) goto done;
    /* Everything the encoder computed must match what was decoded, and the index a player
     * would trust must agree with this CLIP_END field for field. */
    if (ce->frames != frames || ce->nblocks != nblock) { rc = SISR_E_CORRUPT; goto done; }
    for (size_t b = 0; b < nblock; b++)
        if (ce->blocks[b].offset != offsets[b]) { rc = SISR_E_CORRUPT; goto done; }
    if ((ci->flags & SISR_CLIP_F_FRAMES_EXACT) && ci->frames != frames) { rc = SISR_E_CORRUPT; goto done; }
    if (idx && !sisri_clip_end_same(idx, ce)) { rc = SISR_E_CORRUPT; goto done; }
    if (ci->desc.lossless) {
        motion_crc = sisri_crc32(motion_crc, ce->tail, ce->tail_len);
        out_size += ce->tail_len + ci->prefix_len;
        rc = write_out(mout, ce->tail, ce->tail_len);
        if (rc) goto done;
    } else if (spool || !out || !(idx || (ci->flags & SISR_CLIP_F_FRAMES_EXACT))) {
        text.len = 0;
        rc = sisri_clip_lossy_header(ci, frames, &text);
        if (rc) goto done;
        header_crc = sisri_crc32(0, text.text, text.len);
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
    if (ce->motion_crc != motion_crc || ce->header_crc != header_crc) {
        *where = "motion data";
        rc = SISR_E_CORRUPT;
        goto done;
    }
    /* the sizes -l shows and an output limit relies on */
    *where = "index";
    uint64_t header_len = ci->desc.lossless ? 0 : text.len; /* lossless: in out_size already */
    if (ce->output_size != out_size + header_len ||
        (ci->desc.lossless && ce->original_size != ce->output_size)) {
        rc = SISR_E_CORRUPT;
        goto done;
    }
done:
    free(offsets);
    if (spool) fclose(spool);
    sisr_buf_free(&buf);
    sisri_block_text_free(&text);
    return rc;
}

int sisri_dctx_write_frames(FILE *out, const clip_info *ci, const block_text *t, uint64_t skip,
                      uint64_t count)
{
    const char *eol = bvh_eol_text(ci->desc.eol);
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

#if defined(__GNUC__) || defined(__clang__)
static void warn(sisr_dctx *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
#endif
static void warn(sisr_dctx *d, const char *fmt, ...)
{
    if (!d->msg) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    d->msg(d->opaque, 1, buf);
}

static int emit_text(void *opaque, const clip_info *ci, const block_text *t, uint64_t skip,
                     uint64_t take)
{
    return sisri_dctx_write_frames((FILE *)opaque, ci, t, skip, take);
}

int sisri_dctx_range_text(sisr_dctx *d, FILE *in, const clip_info *ci, const block_model_opt *mo,
                    const clip_end *idx, uint64_t first, uint64_t count, FILE *out,
                    uint64_t *bytes_read, const char **where)
{
    uint64_t frames = idx->frames;
    /* count 0: to the end.  A range outside the clip is the caller's mistake, not data: a
     * file with "Frames: 0" breaks the importers (Blender's, three.js's). */
    uint64_t last = count == 0 || count > UINT64_MAX - first ? UINT64_MAX : first + count;
    if (first >= frames) {
        char asked[64];
        if (count) snprintf(asked, sizeof asked, "%llu..%llu", (unsigned long long)first,
                            (unsigned long long)(last - 1));
        else snprintf(asked, sizeof asked, "%llu to the end", (unsigned long long)first);
        if (frames == 0) return sisri_dctx_fail(d, SISR_E_PARAM, "frames %s: the clip has no frames", asked);
        return sisri_dctx_fail(d, SISR_E_PARAM, "frames %s: the clip has %llu frame%s (0..%llu)", asked,
                         (unsigned long long)frames, frames == 1 ? "" : "s",
                         (unsigned long long)(frames - 1));
    }
    if (count && last > frames)
        warn(d, "frames %llu..%llu asked, the clip ends at frame %llu: wrote frames %llu..%llu",
             (unsigned long long)first, (unsigned long long)(last - 1),
             (unsigned long long)(frames - 1), (unsigned long long)first,
             (unsigned long long)(frames - 1));
    if (last > frames) last = frames;
    count = last - first;
    block_text text = {0};
    int rc = sisri_clip_lossy_header(ci, count, &text);
    if (rc == SISR_OK && d->max_output) {
        /* the clip's average line length, from its index: the exact size is known only after
         * decoding, so the running count below is the hard stop */
        uint64_t full_header = text.len, motion = idx->output_size > full_header ? idx->output_size - full_header : 0;
        double est = (double)text.len + (double)motion * ((double)count / (double)frames);
        if (est > (double)d->max_output) rc = sisri_dctx_check_output(d, (uint64_t)est, 0);
    }
    if (rc == SISR_OK && fwrite(text.text, 1, text.len, out) != text.len) rc = SISR_E_IO;
    uint64_t start = (uint64_t)(ftello(out) >= 0 ? ftello(out) : 0);
    if (rc == SISR_OK)
        rc = sisri_dctx_decode_frames(d, in, ci, mo, idx, first, count, emit_text, out, NULL, bytes_read, where);
    if (rc == SISR_OK && d->max_output && ftello(out) >= 0 &&
        (uint64_t)ftello(out) - start + text.len > d->max_output)
        rc = sisri_dctx_check_output(d, (uint64_t)ftello(out) - start + text.len, 1);
    if (rc == SISR_OK && fflush(out) != 0) rc = SISR_E_IO;
    sisri_block_text_free(&text);
    return rc;
}

/* 10^k for the decimals of a value token (exact as binary64 up to 10^22). */
static const double POW10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                                 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* The value of a token as strtod gives it, rounded to float.  Plain decimals of at most 15
 * digits are an exact integer over an exact power of ten: one correctly rounded division,
 * which is what strtod returns; anything else goes to strtod itself. */
static float token_float(const char *s, size_t n)
{
    size_t i = 0;
    int neg = 0;
    if (i < n && (s[i] == '-' || s[i] == '+')) neg = s[i++] == '-';
    uint64_t m = 0;
    int digits = 0, dec = -1;
    for (; i < n; i++) {
        if (s[i] >= '0' && s[i] <= '9') {
            m = m * 10 + (uint64_t)(s[i] - '0');
            if (++digits > 15) break;
            if (dec >= 0) dec++;
        } else if (s[i] == '.' && dec < 0) {
            dec = 0;
        } else {
            break;
        }
    }
    if (i == n && digits > 0) {
        double v = (double)m / POW10[dec > 0 ? dec : 0];
        return (float)(neg ? -v : v);
    }
    char tmp[TOKEN_VERBATIM_MAX + 2];
    size_t l = n < sizeof tmp - 1 ? n : sizeof tmp - 1;
    memcpy(tmp, s, l);
    tmp[l] = 0;
    return (float)strtod(tmp, NULL);
}

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

int sisri_dctx_text_floats(int C, const block_text *t, uint64_t skip, uint64_t take, float *v)
{
    size_t i = 0;
    for (uint64_t f = 0; f < skip + take; f++)
        for (int c = 0; c < C; c++) {
            while (i < t->len && is_space(t->text[i])) i++;
            size_t s = i;
            while (i < t->len && !is_space(t->text[i])) i++;
            if (i == s) return SISR_E_CORRUPT;
            if (f >= skip) *v++ = token_float(t->text + s, i - s);
        }
    return SISR_OK;
}

int sisri_dctx_decode_frames(sisr_dctx *d, FILE *in, const clip_info *ci, const block_model_opt *mo,
                       const clip_end *idx, uint64_t first, uint64_t count, dctx_emit_fn emit,
                       void *opaque, float *vals, uint64_t *bytes_read, const char **where)
{
    sisr_buf buf = {0};
    block_text text = {0};
    int rc = SISR_OK;
    uint64_t end = first + count;
    /* the blocks are in frame order: binary search for the first one needed */
    size_t lo = 0, hi = idx->nblocks;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (idx->blocks[mid].first_frame + idx->blocks[mid].nframes <= first) lo = mid + 1;
        else hi = mid;
    }
    for (size_t b = lo; b < idx->nblocks && rc == SISR_OK; b++) {
        const index_entry *e = &idx->blocks[b];
        if (e->first_frame >= end) break;
        *where = "block";
        sisr_section s;
        rc = sisri_dctx_section_at(d, in, e->offset, &s, &buf);
        /* each block by its own frame count (SPEC.md 8): the CLIP's check trusted its frame
         * count, which a damaged file may contradict */
        if (rc == SISR_OK) rc = block_fits_memory(d, ci, &buf);
        if (rc) break;
        if (bytes_read) *bytes_read += SISR_SECTION_OVERHEAD + (uint64_t)buf.len;
        const block_model_opt *bo;
        rc = sisri_dctx_block_opt(&s, mo, &bo);
        if (rc) break;
        uint64_t bf;
        size_t n;
        uint64_t skip = first > e->first_frame ? first - e->first_frame : 0;
        uint64_t take = (end < e->first_frame + e->nframes ? end : e->first_frame + e->nframes) -
                        (e->first_frame + skip);
        if (vals && !ci->desc.lossless) {
            /* playback: the numbers without the text (the section CRC covers the bytes) */
            rc = sisri_block_decode_floats(&ci->desc, buf.data, buf.len, ci->block_frames, bo, &bf, &n,
                                     NULL, vals, (size_t)skip, (size_t)take);
            if (rc == SISR_OK && (bf != e->first_frame || n != e->nframes)) rc = SISR_E_CORRUPT;
            if (rc == SISR_OK) {
                vals += take * (uint64_t)ci->desc.nchannels;
                continue;
            }
            if (rc != SISR_E_LIMIT) break;
        }
        text.len = 0;
        rc = sisri_block_decode(&ci->desc, buf.data, buf.len, ci->block_frames, bo, &bf, &n, &text);
        if (rc) break;
        if (bf != e->first_frame || n != e->nframes || sisri_crc32(0, text.text, text.len) != e->text_crc) {
            rc = SISR_E_CORRUPT;
            break;
        }
        if (vals) {
            rc = sisri_dctx_text_floats(ci->desc.nchannels, &text, skip, take, vals);
            vals += take * (uint64_t)ci->desc.nchannels;
        } else {
            rc = emit(opaque, ci, &text, skip, take);
        }
    }
    sisr_buf_free(&buf);
    sisri_block_text_free(&text);
    return rc;
}

int sisri_dctx_fill_info(sisr_dctx *d, clip_info *ci, const clip_end *ce, unsigned model_blocks,
                   uint64_t compressed_size, sisr_info *info)
{
    int rc;
    /* The CRC of the whole decoded file, from those of its header and motion text. */
    uint64_t header_len = ci->prefix_len;
    if (!ci->desc.lossless) {
        block_text ht = {0};
        rc = sisri_clip_lossy_header(ci, ce->frames, &ht);
        header_len = ht.len;
        sisri_block_text_free(&ht);
        if (rc) return rc;
    }
    if (ce->output_size < header_len) return SISR_E_CORRUPT;
    info->checksum = sisri_crc32_combine(ce->header_crc, ce->motion_crc, ce->output_size - header_len);
    info->output_size = ce->output_size;
    free(d->info_name);
    free(d->info_ftt);
    d->info_name = ci->name;
    d->info_ftt = ci->frame_time_text;
    ci->name = ci->frame_time_text = NULL;
    info->format_version = SISR_FORMAT_VERSION;
    info->original_name = d->info_name;
    info->frames = ce->frames;
    info->joints = ci->njoints;
    info->end_sites = ci->nend_sites;
    info->channels = (unsigned)ci->desc.nchannels;
    info->frame_time_text = d->info_ftt;
    info->frame_time = strtod(d->info_ftt, NULL);
    info->original_size = ce->original_size;
    info->compressed_size = compressed_size;
    info->lossless = ci->desc.lossless;
    info->max_error = ci->max_error;
    info->max_pos_error = ci->max_pos_error;
    info->max_fk_error = ci->max_fk_error;
    info->mean_error = ci->mean_error;
    info->cm_per_unit = ci->cm_per_unit;
    info->units_guessed = ci->units_guessed;
    info->lossless_zeros = ci->desc.zeros;
    info->playback = ci->desc.playback;
    info->blocks = (unsigned)ce->nblocks;
    info->dict_id = ci->dict_id;
    info->method = ci->method;
    info->model_blocks = model_blocks;
    return SISR_OK;
}
