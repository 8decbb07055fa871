/*
 * archive_read.c - the archive reader of the public API (sisr.h "archives", SPEC.md 14).
 *
 * Open reads the header, END, the ARCHIVE_INDEX it names (or, for a plain file, the one
 * clip's CLIP and CLIP_END) and the DICTIONARY sections; then every clip, or every block of
 * a frame range, is one seek away.  Nothing in the index is trusted beyond what it can be
 * checked against: the groups must tile the file between the dictionaries and the index,
 * and a clip's CLIP section must carry the name its entry gives.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "archive.h"
#include "bvh.h"
#include "dctx.h"

struct sisr_archive_s {
    /* held by every call that reads the file or the loaded clip: players open from any
     * thread (sisri_archive_player_clip); the rest is one thread's at a time (sisr.h) */
    pthread_mutex_t lock;
    sisr_dctx *d;
    FILE *in;
    int indexed;          /* an ARCHIVE_INDEX exists (else a plain one-clip file) */
    uint64_t size, index_off, clips_start;
    archive_index ix;
    uint64_t bytes_read;
    /* the clip of the last range decode: its CLIP and CLIP_END, kept for the next one */
    long loaded;
    clip_info ci;
    clip_end ce;
    block_model_opt mo;
};

static uint64_t section_size(const sisr_buf *b) { return SISR_SECTION_OVERHEAD + (uint64_t)b->len; }

/* A plain file: its one entry from the CLIP at `at` and the CLIP_END at ce_off. */
static int plain_entry(sisr_archive *a, uint64_t at, uint64_t ce_off, sisr_buf *buf)
{
    sisr_dctx *d = a->d;
    sisr_section s;
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end ce;
    memset(&ce, 0, sizeof ce);
    int rc = sisri_dctx_section_at(d, a->in, ce_off, &s, buf);
    if (rc == SISR_OK && s.type != SISR_SEC_CLIP_END) rc = SISR_E_CORRUPT;
    uint64_t ce_len = section_size(buf);
    if (rc == SISR_OK) rc = sisri_clip_end_read(&ce, buf->data, buf->len, d->memlimit);
    if (rc == SISR_OK) rc = sisri_dctx_section_at(d, a->in, at, &s, buf);
    if (rc == SISR_OK && s.type != SISR_SEC_CLIP) rc = SISR_E_CORRUPT;
    if (rc == SISR_OK) rc = sisri_clip_info_read(&ci, buf->data, buf->len, d->memlimit);
    if (rc == SISR_E_DICTIONARY) rc = SISR_E_CORRUPT; /* a plain file has no other clip */
    if (rc == SISR_OK && (ce_off < at || ce_off + ce_len + SISR_END_SECTION_LEN > a->size))
        rc = SISR_E_CORRUPT;
    /* between CLIP_END and END only sections a reader may skip (SPEC.md 4, 11) */
    uint64_t p = ce_off + ce_len;
    if (rc == SISR_OK && p + SISR_END_SECTION_LEN < a->size && fseeko(a->in, (off_t)p, SEEK_SET) != 0)
        rc = SISR_E_IO;
    while (rc == SISR_OK && p + SISR_END_SECTION_LEN < a->size) {
        rc = sisri_read_section(a->in, &s, buf, 0, &p);
        if (rc == SISR_OK && sisri_section_known(s.type)) rc = SISR_E_CORRUPT;
        if (rc == SISR_OK && !(s.flags & SISR_SECTION_F_OPTIONAL)) rc = SISR_E_UNSUPPORTED;
        if (rc == SISR_E_TRUNCATED || rc == SISR_E_MEMLIMIT) rc = SISR_E_CORRUPT;
    }
    if (rc == SISR_OK && p + SISR_END_SECTION_LEN != a->size) rc = SISR_E_CORRUPT;
    if (rc == SISR_OK) {
        archive_entry e = {at, ce_off, ce_off + ce_len - at, ce.frames, ce.original_size,
                           ce.output_size, (uint32_t)ci.desc.nchannels, ci.name, ci.frame_time_text};
        rc = sisri_archive_index_add(&a->ix, &e);
        a->bytes_read += ce_len + section_size(buf);
    }
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&ce);
    return rc;
}

int sisr_archive_open(sisr_dctx *d, FILE *in, sisr_archive **out)
{
    *out = NULL;
    d->message[0] = 0;
    const char *where = NULL;
    sisr_buf buf = {0};
    sisr_archive *a = calloc(1, sizeof *a);
    if (!a) return sisri_dctx_fail_code(d, SISR_E_NOMEM, NULL);
    if (pthread_mutex_init(&a->lock, NULL) != 0) {
        free(a);
        return sisri_dctx_fail_code(d, SISR_E_NOMEM, NULL);
    }
    a->d = d;
    a->in = in;
    a->loaded = -1;
    uint64_t off, nclips;
    int rc = fseeko(in, 0, SEEK_SET) == 0 ? sisri_read_file_header(in) : SISR_E_PARAM;
    if (rc == SISR_E_PARAM) {
        rc = sisri_dctx_fail(d, rc, "an archive needs a seekable input (a file, not a pipe)");
        goto done;
    }
    if (rc) goto done;
    where = "index";
    rc = sisri_dctx_read_end(d, in, &off, &nclips, &a->size);
    if (rc) goto done;
    a->bytes_read = SISR_FILE_HEADER_LEN + SISR_END_SECTION_LEN;
    /* the dictionaries, up to the first CLIP */
    where = "dictionary";
    if (fseeko(in, SISR_FILE_HEADER_LEN, SEEK_SET) != 0) { rc = SISR_E_IO; goto done; }
    a->clips_start = SISR_FILE_HEADER_LEN;
    rc = sisri_dctx_read_file_dicts(d, in, &a->clips_start, &buf);
    if (rc) goto done;
    a->bytes_read += a->clips_start - SISR_FILE_HEADER_LEN;
    where = "index";
    sisr_section s;
    rc = sisri_dctx_section_at(d, in, off, &s, &buf);
    if (rc) goto done;
    if (s.type == SISR_SEC_CLIP_END) {
        rc = nclips == 1 ? plain_entry(a, a->clips_start, off, &buf) : SISR_E_CORRUPT;
        goto done;
    }
    if (s.type != SISR_SEC_ARCHIVE_INDEX ||
        off + section_size(&buf) + SISR_END_SECTION_LEN != a->size) {
        rc = SISR_E_CORRUPT;
        goto done;
    }
    a->indexed = 1;
    a->index_off = off;
    a->bytes_read += section_size(&buf);
    rc = sisri_archive_index_read(&a->ix, buf.data, buf.len, off, d->memlimit);
    if (rc) goto done;
    /* the groups tile the file from the first CLIP to the index */
    uint64_t expect = a->clips_start;
    for (size_t i = 0; i < a->ix.n && rc == SISR_OK; i++) {
        if (a->ix.e[i].clip_off != expect) rc = SISR_E_CORRUPT;
        expect = a->ix.e[i].clip_off + a->ix.e[i].group_len;
    }
    if (rc == SISR_OK && (expect != off || a->ix.n != nclips)) rc = SISR_E_CORRUPT;
done:
    sisr_buf_free(&buf);
    if (rc) {
        if (!d->message[0]) sisri_dctx_fail_code(d, rc, where);
        sisr_archive_close(a);
        return rc;
    }
    *out = a;
    return SISR_OK;
}

static void unload(sisr_archive *a)
{
    sisri_clip_info_free(&a->ci);
    sisri_clip_end_free(&a->ce);
    memset(&a->ci, 0, sizeof a->ci);
    memset(&a->ce, 0, sizeof a->ce);
    a->loaded = -1;
}

void sisr_archive_close(sisr_archive *a)
{
    if (!a) return;
    unload(a);
    sisri_archive_index_free(&a->ix);
    pthread_mutex_destroy(&a->lock);
    free(a);
}

size_t sisr_archive_clips(const sisr_archive *a) { return a->ix.n; }
int sisr_archive_indexed(const sisr_archive *a) { return a->indexed; }
uint64_t sisr_archive_bytes_read(const sisr_archive *a)
{
    sisr_archive *m = (sisr_archive *)a; /* the lock only: players' opens add to the count */
    pthread_mutex_lock(&m->lock);
    uint64_t n = a->bytes_read;
    pthread_mutex_unlock(&m->lock);
    return n;
}

uint64_t sisr_archive_overhead(const sisr_archive *a)
{
    uint64_t in_clips = 0;
    for (size_t i = 0; i < a->ix.n; i++) in_clips += a->ix.e[i].group_len;
    return a->size - in_clips;
}

void sisr_archive_entry(const sisr_archive *a, size_t i, sisr_clip_entry *e)
{
    const archive_entry *x = &a->ix.e[i];
    e->name = x->name;
    e->frames = x->frames;
    e->channels = x->channels;
    e->frame_time_text = x->frame_time_text;
    e->frame_time = strtod(x->frame_time_text, NULL);
    e->original_size = x->original_size;
    e->compressed_size = x->group_len;
    e->output_size = x->output_size;
}

long sisr_archive_find(const sisr_archive *a, const char *name)
{
    return sisri_archive_index_find(&a->ix, name);
}

/* The clip must be what its entry says: a plain file's name is free (it came from there). */
static int matches_entry(const sisr_archive *a, const archive_entry *e, const clip_info *ci,
                         const clip_end *ce)
{
    if (a->indexed && strcmp(ci->name, e->name) != 0) return 0;
    return ce->frames == e->frames && (uint32_t)ci->desc.nchannels == e->channels &&
           ce->output_size == e->output_size && ce->original_size == e->original_size;
}

/* CLIP and CLIP_END of clip i, for range decodes and info. */
static int load(sisr_archive *a, size_t i, const char **where)
{
    if (a->loaded == (long)i) return SISR_OK;
    unload(a);
    const archive_entry *e = &a->ix.e[i];
    sisr_buf buf = {0};
    sisr_section s;
    *where = "index";
    int rc = sisri_dctx_section_at(a->d, a->in, e->clip_end_off, &s, &buf);
    if (rc == SISR_OK && (s.type != SISR_SEC_CLIP_END ||
                          e->clip_end_off + section_size(&buf) != e->clip_off + e->group_len))
        rc = SISR_E_CORRUPT;
    if (rc == SISR_OK) {
        a->bytes_read += section_size(&buf);
        rc = sisri_clip_end_read(&a->ce, buf.data, buf.len, a->d->memlimit);
    }
    *where = "clip header";
    uint64_t pos = e->clip_off;
    if (rc == SISR_OK && fseeko(a->in, (off_t)pos, SEEK_SET) != 0) rc = SISR_E_IO;
    if (rc == SISR_OK) rc = sisri_dctx_read_clip(a->d, a->in, &a->ci, &buf, &pos, &a->mo, 1);
    if (rc == SISR_OK) a->bytes_read += pos - e->clip_off;
    if (rc == SISR_OK && !matches_entry(a, e, &a->ci, &a->ce)) rc = SISR_E_CORRUPT;
    /* FRAMES_EXACT's count is what the memory check of the CLIP trusted (SPEC.md 5.1, 8) */
    if (rc == SISR_OK && (a->ci.flags & SISR_CLIP_F_FRAMES_EXACT) && a->ci.frames != a->ce.frames)
        rc = SISR_E_CORRUPT;
    /* every block inside the group */
    for (size_t b = 0; rc == SISR_OK && b < a->ce.nblocks; b++)
        if (a->ce.blocks[b].offset < pos || a->ce.blocks[b].offset >= e->clip_end_off) rc = SISR_E_CORRUPT;
    sisr_buf_free(&buf);
    if (rc) unload(a);
    else a->loaded = (long)i;
    return rc;
}

static int bad_clip(sisr_archive *a, size_t i)
{
    a->d->message[0] = 0;
    if (i < a->ix.n) return 0;
    sisri_dctx_fail(a->d, SISR_E_PARAM, "no clip %zu: the archive has %zu", i, a->ix.n);
    return 1;
}

static int locked_info(sisr_archive *a, size_t i, sisr_info *info)
{
    memset(info, 0, sizeof *info);
    if (bad_clip(a, i)) return SISR_E_PARAM;
    const char *where = NULL;
    int rc = load(a, i, &where);
    unsigned model_blocks = 0;
    for (size_t b = 0; rc == SISR_OK && b < a->ce.nblocks; b++) {
        if (fseeko(a->in, (off_t)a->ce.blocks[b].offset, SEEK_SET) != 0) rc = SISR_E_IO;
        else if (fgetc(a->in) == SISR_SEC_MODEL_BLOCK) model_blocks++;
    }
    if (rc == SISR_OK) {
        /* sisri_dctx_fill_info takes the strings: give it a copy of the CLIP */
        clip_info copy = a->ci;
        copy.name = strdup(a->ci.name);
        copy.frame_time_text = strdup(a->ci.frame_time_text);
        copy.prefix = NULL;
        if (!copy.name || !copy.frame_time_text) rc = SISR_E_NOMEM;
        else {
            /* the lossy header needs the prefix: borrow it */
            copy.prefix = a->ci.prefix;
            copy.desc.ch = a->ci.desc.ch;
            rc = sisri_dctx_fill_info(a->d, &copy, &a->ce, model_blocks, a->ix.e[i].group_len, info);
        }
        free(copy.name); /* NULL once moved to the context */
        free(copy.frame_time_text);
    }
    if (rc && !a->d->message[0]) sisri_dctx_fail_code(a->d, rc, where);
    return rc;
}

static int locked_decode(sisr_archive *a, size_t i, FILE *out)
{
    if (bad_clip(a, i)) return SISR_E_PARAM;
    const archive_entry *e = &a->ix.e[i];
    const char *where = "index";
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end idx, ce;
    memset(&idx, 0, sizeof idx);
    memset(&ce, 0, sizeof ce);
    sisr_buf buf = {0};
    sisr_section s;
    uint64_t ce_pos = 0, pos = e->clip_off;
    int rc = sisri_dctx_check_output(a->d, e->output_size, 0);
    if (rc) return rc; /* the message is set */
    rc = sisri_dctx_section_at(a->d, a->in, e->clip_end_off, &s, &buf);
    if (rc == SISR_OK && s.type != SISR_SEC_CLIP_END) rc = SISR_E_CORRUPT;
    if (rc == SISR_OK) rc = sisri_clip_end_read(&idx, buf.data, buf.len, a->d->memlimit);
    if (rc == SISR_OK && fseeko(a->in, (off_t)pos, SEEK_SET) != 0) rc = SISR_E_IO;
    if (rc == SISR_OK) rc = sisri_dctx_decode_group(a->d, a->in, &pos, &idx, out, &ci, &ce, &ce_pos, &where);
    if (rc == SISR_OK) {
        a->bytes_read += pos - e->clip_off + section_size(&buf);
        where = "index";
        if (ce_pos != e->clip_end_off || pos != e->clip_off + e->group_len || !matches_entry(a, e, &ci, &ce))
            rc = SISR_E_CORRUPT;
    }
    if (rc == SISR_OK && out && fflush(out) != 0) rc = SISR_E_IO;
    if (rc && !a->d->message[0]) sisri_dctx_fail_code(a->d, rc, where);
    sisr_buf_free(&buf);
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&idx);
    sisri_clip_end_free(&ce);
    return rc;
}

/* first and count (0 = to the end) of a range within the clip's frames. */
static void clamp_range(uint64_t frames, uint64_t *first, uint64_t *count)
{
    if (*first > frames) *first = frames;
    if (*count == 0 || *count > frames - *first) *count = frames - *first;
}

static int locked_decode_range(sisr_archive *a, size_t i, uint64_t first, uint64_t count, FILE *out)
{
    if (bad_clip(a, i)) return SISR_E_PARAM;
    const char *where = NULL;
    int rc = load(a, i, &where);
    if (rc == SISR_OK)
        rc = sisri_dctx_range_text(a->d, a->in, &a->ci, &a->mo, &a->ce, first, count, out, &a->bytes_read, &where);
    if (rc && !a->d->message[0]) sisri_dctx_fail_code(a->d, rc, where);
    return rc;
}

static int locked_decode_frames(sisr_archive *a, size_t i, uint64_t first, uint64_t count,
                                float *values)
{
    if (bad_clip(a, i)) return SISR_E_PARAM;
    const char *where = NULL;
    int rc = load(a, i, &where);
    if (rc == SISR_OK && (first > a->ce.frames || count > a->ce.frames - first))
        return sisri_dctx_fail(a->d, SISR_E_PARAM, "frames %llu..%llu: the clip has %llu",
                         (unsigned long long)first, (unsigned long long)(first + count),
                         (unsigned long long)a->ce.frames);
    if (rc == SISR_OK) {
        clamp_range(a->ce.frames, &first, &count);
        rc = sisri_dctx_decode_frames(a->d, a->in, &a->ci, &a->mo, &a->ce, first, count, NULL, NULL,
                                values, &a->bytes_read, &where);
    }
    if (rc && !a->d->message[0]) sisri_dctx_fail_code(a->d, rc, where);
    return rc;
}

const archive_index *sisri_archive_reader_index(const sisr_archive *a) { return &a->ix; }

uint64_t sisri_archive_reader_groups_end(const sisr_archive *a)
{
    const archive_entry *last = &a->ix.e[a->ix.n - 1];
    return last->clip_off + last->group_len;
}

/* ------------------------------------------------------------------ the lock */

int sisr_archive_info(sisr_archive *a, size_t i, sisr_info *info)
{
    pthread_mutex_lock(&a->lock);
    int rc = locked_info(a, i, info);
    pthread_mutex_unlock(&a->lock);
    return rc;
}

int sisr_archive_decode(sisr_archive *a, size_t i, FILE *out)
{
    pthread_mutex_lock(&a->lock);
    int rc = locked_decode(a, i, out);
    pthread_mutex_unlock(&a->lock);
    return rc;
}

int sisr_archive_decode_range(sisr_archive *a, size_t i, uint64_t first, uint64_t count, FILE *out)
{
    pthread_mutex_lock(&a->lock);
    int rc = locked_decode_range(a, i, first, count, out);
    pthread_mutex_unlock(&a->lock);
    return rc;
}

int sisr_archive_decode_frames(sisr_archive *a, size_t i, uint64_t first, uint64_t count, float *values)
{
    pthread_mutex_lock(&a->lock);
    int rc = locked_decode_frames(a, i, first, count, values);
    pthread_mutex_unlock(&a->lock);
    return rc;
}

/* ------------------------------------------------------------------ players */

void sisri_player_clip_free(player_clip *pc)
{
    free(pc->desc.ch);
    sisri_bvh_header_free(&pc->skel);
    free(pc->bases.b);
    free(pc->blk);
    free(pc->data);
    memset(pc, 0, sizeof *pc);
}

/* The skeleton of the loaded clip, from its prefix. */
static int parse_skeleton(const sisr_archive *a, sisr_skeleton *skel)
{
    FILE *f = fmemopen(a->ci.prefix, a->ci.prefix_len ? a->ci.prefix_len : 1, "rb");
    if (!f) return SISR_E_NOMEM;
    bvh_reader *r = sisri_bvh_reader_create(f, a->ci.name);
    int rc = r ? sisri_bvh_read_header(r, skel) : SISR_E_NOMEM;
    /* the encoder stores only skeletons its reader parsed: any other is damage */
    if (rc != SISR_OK && rc != SISR_E_NOMEM) rc = SISR_E_CORRUPT;
    if (rc == SISR_OK && skel->nchannels != a->ci.desc.nchannels) rc = SISR_E_CORRUPT;
    sisri_bvh_reader_free(r);
    fclose(f);
    return rc;
}

static int player_clip_locked(sisr_archive *a, size_t i, player_clip *pc)
{
    if (bad_clip(a, i)) return SISR_E_PARAM;
    const char *where = NULL;
    int rc = load(a, i, &where);
    if (rc) goto done;
    where = "clip header";
    int C = a->ci.desc.nchannels;
    pc->desc = a->ci.desc;
    pc->desc.ch = malloc((C ? (size_t)C : 1) * sizeof *pc->desc.ch);
    if (!pc->desc.ch) { rc = SISR_E_NOMEM; goto done; }
    memcpy(pc->desc.ch, a->ci.desc.ch, (size_t)C * sizeof *pc->desc.ch);
    pc->block_frames = a->ci.block_frames;
    pc->frames = a->ce.frames;
    pc->frame_time = strtod(a->ci.frame_time_text, NULL);
    rc = parse_skeleton(a, &pc->skel);
    if (rc) goto done;
    if (a->mo.dict) {
        size_t nb = (size_t)a->mo.dict->n * (size_t)a->mo.dict->len;
        pc->bases = *a->mo.dict;
        pc->bases.b = malloc((nb ? nb : 1) * sizeof *pc->bases.b);
        if (!pc->bases.b) { rc = SISR_E_NOMEM; goto done; }
        memcpy(pc->bases.b, a->mo.dict->b, nb * sizeof *pc->bases.b);
    }
    /* every block's payload, each section's CRC checked as it is read */
    where = "block";
    pc->nblocks = a->ce.nblocks;
    pc->blk = calloc(pc->nblocks ? pc->nblocks : 1, sizeof *pc->blk);
    if (!pc->blk) { rc = SISR_E_NOMEM; goto done; }
    sisr_buf buf = {0}, all = {0};
    for (size_t b = 0; b < pc->nblocks && rc == SISR_OK; b++) {
        const index_entry *e = &a->ce.blocks[b];
        sisr_section s;
        rc = sisri_dctx_section_at(a->d, a->in, e->offset, &s, &buf);
        if (rc == SISR_OK && s.type != SISR_SEC_BLOCK && !(s.type == SISR_SEC_MODEL_BLOCK && a->mo.dict))
            rc = SISR_E_CORRUPT;
        if (rc) break;
        a->bytes_read += section_size(&buf);
        player_block *pb = &pc->blk[b];
        if (e->nframes > pc->block_frames) {
            rc = SISR_E_CORRUPT; /* the index promises a block longer than any the clip holds */
            break;
        }
        pb->first = e->first_frame;
        pb->n = e->nframes;
        pb->off = all.len;
        pb->len = buf.len;
        pb->model = s.type == SISR_SEC_MODEL_BLOCK;
        pb->text_crc = e->text_crc;
        sisr_buf_put(&all, buf.data, buf.len);
        if (all.oom) rc = SISR_E_NOMEM;
    }
    sisr_buf_free(&buf);
    pc->data = all.data;
    /* what the player will hold, against the memory limit (SPEC.md 8) */
    if (rc == SISR_OK) {
        for (size_t b = 0; b < pc->nblocks; b++)
            if (pc->blk[b].n > pc->max_block) pc->max_block = pc->blk[b].n;
        uint64_t slots = 2 * 4 * pc->max_block * (uint64_t)(C ? C : 1);
        uint64_t need = slots + dctx_block_memory(pc->max_block, C) + all.len + a->ci.prefix_len;
        if (need > a->d->memlimit) {
            rc = sisri_dctx_fail(a->d, SISR_E_MEMLIMIT, "a player of clip %zu needs %llu bytes, over the memory "
                                 "limit of %llu", i, (unsigned long long)need,
                                 (unsigned long long)a->d->memlimit);
        }
    }
done:
    if (rc && !a->d->message[0]) sisri_dctx_fail_code(a->d, rc, where);
    return rc;
}

int sisri_archive_player_clip(const sisr_archive *ca, size_t i, player_clip *pc)
{
    memset(pc, 0, sizeof *pc);
    /* the lock makes the archive's reads one at a time: logically const */
    sisr_archive *a = (sisr_archive *)ca;
    pthread_mutex_lock(&a->lock);
    int rc = player_clip_locked(a, i, pc);
    pthread_mutex_unlock(&a->lock);
    return rc;
}
