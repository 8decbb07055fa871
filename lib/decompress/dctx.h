/*
 * dctx.h - the decoder context and the steps shared by decompress.c (one-clip streams) and
 * archive_read.c (archives): reading the END section, the sections at an offset, the
 * dictionaries a file carries, and decoding one CLIP ... CLIP_END group.
 */
#ifndef SISR_DCTX_H
#define SISR_DCTX_H

#include <stdint.h>
#include <stdio.h>

#include "clip.h"
#include "container.h"
#include "dict.h"
#include "sisr.h"

/* DICTIONARY sections a file may carry (SPEC.md 8). */
#define DCTX_MAX_FILE_DICTS 16

struct sisr_dctx_s {
    uint64_t memlimit;
    sisr_message_fn msg;
    sisr_progress_fn progress;
    void *opaque;
    char message[1024];
    char *info_name, *info_ftt;
    sisr_dict user_dict; /* -D: loaded by sisr_dctx_load_dictionary (id 0: none) */
    sisr_dict file_dicts[DCTX_MAX_FILE_DICTS]; /* DICTIONARY sections of the current file */
    int nfile_dicts;
    int threads;         /* blocks decoded at once (sisr_dctx_set_threads) */
    uint64_t max_output; /* bytes of decoded text a decode may produce (0: no limit) */
};

/* Memory to decode a block of n frames of C channels (SPEC.md 8): checked against the limit
 * with the block's real frame count, read before the block is decoded. */
static inline uint64_t dctx_block_memory(uint64_t n, int C)
{
    return n * (uint64_t)(C + 1) * SISR_BYTES_PER_VALUE;
}
/* SISR_E_LIMIT (message set) when `bytes` of output exceed the context's output limit;
 * at_least: the count so far of a decode that is not finished. */
int sisri_dctx_check_output(sisr_dctx *d, uint64_t bytes, int at_least);

#if defined(__GNUC__) || defined(__clang__)
#define DCTX_PRINTF __attribute__((format(printf, 3, 4)))
#else
#define DCTX_PRINTF
#endif
int sisri_dctx_fail(sisr_dctx *d, int code, const char *fmt, ...) DCTX_PRINTF;
/* The standard wording of each error for a .sisr input ("corrupt data in block ..."). */
int sisri_dctx_fail_code(sisr_dctx *d, int code, const char *where);
void sisri_dctx_forget_file_dicts(sisr_dctx *d);

int sisri_dctx_seekable(FILE *in);
/* Reads the END section of a seekable file: the offset it names, the clip count, the file
 * size.  TRUNCATED when the file does not end with END, CORRUPT when bytes follow one. */
int sisri_dctx_read_end(sisr_dctx *d, FILE *in, uint64_t *last_off, uint64_t *nclips, uint64_t *size);
/* Reads the next section (advancing *pos), skipping unknown optional ones. */
int sisri_dctx_next_section(sisr_dctx *d, FILE *in, sisr_section *s, sisr_buf *buf, uint64_t *pos);
/* Reads the section at offset off (CORRUPT if it cannot be read: an index pointed there). */
int sisri_dctx_section_at(sisr_dctx *d, FILE *in, uint64_t off, sisr_section *s, sisr_buf *buf);
/* The numbers of frames skip..skip+take of a block's text (C values a frame) into v, each as
 * strtod reads it, rounded to float; SISR_E_CORRUPT if the text holds fewer. */
int sisri_dctx_text_floats(int C, const block_text *t, uint64_t skip, uint64_t take, float *v);
/* Reads the DICTIONARY sections from the current position (just after the file header) up
 * to the first CLIP, and leaves the stream at that CLIP (seekable input). *pos: its offset. */
int sisri_dctx_read_file_dicts(sisr_dctx *d, FILE *in, uint64_t *pos, sisr_buf *buf);

/* Decodes the group whose CLIP section starts at the current position *pos: writes the BVH
 * text to out (NULL: verify only), checks every CRC, and the blocks against idx (the group's
 * CLIP_END read through an index; NULL for a pipe).  On success *ce is the CLIP_END read,
 * *ce_pos its offset, *pos the offset after it, and ci the clip (caller frees both).  *where
 * names the part that failed. */
int sisri_dctx_decode_group(sisr_dctx *d, FILE *in, uint64_t *pos, const clip_end *idx, FILE *out,
                      clip_info *ci, clip_end *ce, uint64_t *ce_pos, const char **where);

/* Reads the CLIP at the current position (after any DICTIONARY sections when allowed) and
 * resolves its dictionary when need_dict. */
int sisri_dctx_read_clip(sisr_dctx *d, FILE *in, clip_info *ci, sisr_buf *buf, uint64_t *pos,
                   block_model_opt *mo, int need_dict);
/* Block section s of clip ci: its model options (NULL for a BLOCK) or CORRUPT. */
int sisri_dctx_block_opt(const sisr_section *s, const block_model_opt *mo, const block_model_opt **out);

/* Frames [first, first + count) of a clip through its index (seekable input): each block
 * needed is read, decoded and checked against its index CRC; emit receives the decoded text
 * of each with the frames to skip and to take.  *bytes_read adds the section bytes read.
 * With vals (playback floats), a lossy block's numbers go straight there without its text
 * (and without its text CRC: its section CRC is checked), and the numbers of the other
 * blocks are parsed from their checked text; emit is then unused. */
typedef int (*dctx_emit_fn)(void *opaque, const clip_info *ci, const block_text *t,
                            uint64_t skip, uint64_t take);
int sisri_dctx_decode_frames(sisr_dctx *d, FILE *in, const clip_info *ci, const block_model_opt *mo,
                       const clip_end *idx, uint64_t first, uint64_t count, dctx_emit_fn emit,
                       void *opaque, float *vals, uint64_t *bytes_read, const char **where);

/* A frame range as BVH text (the header with the range's frame count, then its frames):
 * what --frames writes, for a plain file and an archive's clip alike.  An empty range (first
 * at or past the end) is SISR_E_PARAM; a range running past the end is cut there, with a
 * warning through the message callback; the output limit is checked before any output.
 * *bytes_read as in sisri_dctx_decode_frames (may be NULL). */
int sisri_dctx_range_text(sisr_dctx *d, FILE *in, const clip_info *ci, const block_model_opt *mo,
                    const clip_end *idx, uint64_t first, uint64_t count, FILE *out,
                    uint64_t *bytes_read, const char **where);

/* Canonical frame lines (tokens separated by single spaces) of frames skip..skip+take of a
 * decoded block: the text --frames writes. */
int sisri_dctx_write_frames(FILE *out, const clip_info *ci, const block_text *t, uint64_t skip,
                      uint64_t take);

/* sisr_info of a clip from its CLIP (whose strings move to the context) and CLIP_END. */
int sisri_dctx_fill_info(sisr_dctx *d, clip_info *ci, const clip_end *ce, unsigned model_blocks,
                   uint64_t compressed_size, sisr_info *info);

#endif
