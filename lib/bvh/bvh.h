/*
 * bvh.h - streaming BVH reader and canonical BVH writer (internal to libsisr).
 *
 * The reader accepts the union of what real files contain (../shared/BVH.md 1.5): LF, CRLF,
 * mixed and CR-only line endings, a UTF-8 BOM, tabs, blank lines, any keyword case, `{` on the
 * ROOT/JOINT line, names with spaces and punctuation, `End Site NAME`, 0..6 channels in any
 * order, several ROOTs, any number syntax strtod accepts except NaN/inf, frames wrapped over
 * lines, 0 frames, arbitrarily long lines.  The motion section is streamed: the reader never
 * holds more than one block of frames, whatever the clip length.
 *
 * Motion data is a stream of values: frame k is values [k*C, (k+1)*C) whatever the line
 * breaks (C = channels per frame).  `Frames:` is a hint only: the data is trusted and a
 * disagreement is reported as a warning through bvh_header.frames_declared.
 */
#ifndef SISR_BVH_H
#define SISR_BVH_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "sisr.h"

/* Channel kinds, in the order of their spelling Xposition..Zrotation. */
enum { BVH_XPOS = 0, BVH_YPOS = 1, BVH_ZPOS = 2, BVH_XROT = 3, BVH_YROT = 4, BVH_ZROT = 5 };
#define BVH_IS_ROT(kind) ((kind) >= BVH_XROT)
#define BVH_AXIS(kind) ((kind) % 3) /* 0 = X, 1 = Y, 2 = Z */

/* Hard limits: inputs beyond them are rejected with SISR_E_LIMIT before allocating. */
#define BVH_MAX_JOINTS 16384     /* ROOT + JOINT + End Site nodes */
#define BVH_MAX_DEPTH 1024       /* nesting of `{` */
#define BVH_MAX_CHANNELS 65536   /* values per frame */
#define BVH_MAX_NAME 4096        /* bytes in a joint name */
#define BVH_MAX_TOKEN 512        /* bytes in one number token */
#define BVH_MAX_HEADER (64u << 20) /* bytes before the first motion value */

/* The skeleton and the header of a BVH file are the public sisr_joint and sisr_skeleton of
 * sisr.h (programs read whole clips through sisr_motion_read); inside the library they keep
 * the reader's names. */
typedef sisr_joint bvh_node;
typedef sisr_skeleton bvh_header;

/* Line endings of the canonical motion lines: those of the input's Frame Time: line. */
enum { BVH_EOL_LF = 0, BVH_EOL_CRLF = 1, BVH_EOL_CR = 2 };
static inline const char *bvh_eol_text(int eol)
{
    return eol == BVH_EOL_CRLF ? "\r\n" : eol == BVH_EOL_CR ? "\r" : "\n";
}

void sisri_bvh_header_free(bvh_header *h); /* frees the members; accepts a zeroed struct */

/* Bounding-box diagonal of the rest pose: the skeleton's size in file units (0 if none), the
 * scale of the default position bound (SPEC.md 10) (units.c). */
double sisri_skeleton_size(const bvh_header *h);
/* The guess of the file's length unit from the rest pose, centimetres per file unit (SPEC.md
 * 10.1; sisr_skeleton_cm_per_unit) (units.c). */
double sisri_skeleton_cm_per_unit(const bvh_header *h);
/* r = r * R_ax(degrees): a row-major rotation turned about its own axis ax (0 x, 1 y, 2 z)
 * after the turns already in it, as a BVH channel line composes them (kinematics.c). */
void sisri_rotate_about_axis(double r[9], int ax, double degrees);
/* World positions pos[3 * nnodes] of one frame (values: h->nchannels); rot: scratch of
 * 9 * nnodes doubles, the nodes' world rotations on return (kinematics.c). */
void sisri_fk_positions(const bvh_header *h, const double *values, double *pos, double *rot);

/* Text of one block of frames, for the lossless coder.  The motion section after the prefix is
 *   sep_0 tok_0 sep_1 tok_1 ... sep_{N-1} tok_{N-1} tail
 * where each tok is one number token exactly as written and each sep is the whitespace
 * (spaces, tabs, CR, LF, blank lines) before it.  A block's text is the concatenation of
 * sep_i tok_i for its values; tok_off[i] and tok_len[i] locate token i of the block in text,
 * and sep_i is text[end of token i-1 (or 0) .. tok_off[i]). */
typedef struct {
    char *text;
    size_t text_len, text_cap;
    uint32_t *tok_off;     /* nframes * nchannels entries */
    uint16_t *tok_len;
    size_t tok_cap;
} bvh_block_text;

void sisri_bvh_block_text_free(bvh_block_text *t);

typedef struct bvh_reader bvh_reader;

/* `name` is used in messages ("name:line:col: expected ...") and may be "-" or "(stdin)".
 * Returns NULL only when out of memory. */
bvh_reader *sisri_bvh_reader_create(FILE *in, const char *name);
void sisri_bvh_reader_free(bvh_reader *r);

/* Parse everything up to the first motion value.  Returns SISR_OK or a negative sisr_error
 * (SISR_E_BVH_SYNTAX, SISR_E_LIMIT, SISR_E_IO, SISR_E_NOMEM); the message is then available
 * from sisri_bvh_reader_message(); *h is then left zeroed (sisri_bvh_header_free on it is harmless). */
int sisri_bvh_read_header(bvh_reader *r, bvh_header *h);

/* Read up to max_frames frames into values (row-major, max_frames * nchannels doubles).
 * If text is not NULL, the block's text is stored there too (buffers grown as needed).
 * Returns the number of frames read (0 at the end of the data) or a negative sisr_error:
 * SISR_E_BVH_VALUE for NaN/inf or a token that is not a number ("file:line:col: expected a
 * number"), SISR_E_BVH_SYNTAX for an incomplete last frame ("expected N values per frame, the
 * last frame has M"). */
long sisri_bvh_read_frames(bvh_reader *r, double *values, size_t max_frames, bvh_block_text *text);

/* After sisri_bvh_read_frames returned 0: the bytes after the last token (the tail), verbatim.
 * (Without block text the reader keeps at most 64 KiB of trailing whitespace: if the data was
 * read with text == NULL and the tail is longer, this returns NULL with *len = its length.) */
const char *sisri_bvh_reader_tail(const bvh_reader *r, size_t *len);

/* Refuse (SISR_E_LIMIT, "name:line:col: ... too large ...") any motion value whose magnitude
 * is not below max_abs[c] for its channel c; bound[c] is named in the message.  Both arrays
 * (nchannels entries, or NULL for none) are the caller's and must outlive the reading. */
void sisri_bvh_reader_set_limits(bvh_reader *r, const double *max_abs, const double *bound);

/* Bytes consumed so far (for progress). */
uint64_t sisri_bvh_reader_position(const bvh_reader *r);

/* Detail of the last error: "name:line:col: expected ...". */
const char *sisri_bvh_reader_message(const bvh_reader *r);

/* ------------------------------------------------------------------ writer */

/* Canonical motion line writer.  Values are given as integers m with a per-channel number of
 * decimals d (value = m / 10^d), so no floating-point formatting happens on the hot path:
 * the caller rounds once.  Writes the C values of one frame, separated by one space, ended
 * by the line ending eol (BVH_EOL_*).  dst must have room for sisri_bvh_frame_bound(C) bytes.
 * Returns bytes written. */
size_t sisri_bvh_format_frame(char *dst, const int64_t *m, const unsigned char *decimals, int nchannels,
                        int eol);
size_t sisri_bvh_frame_bound(int nchannels);

/* Writes `m / 10^d` in fixed point ("-12.3400", "0.5000", "-0.000" never: a zero is "0.000").
 * Returns bytes written (at most 21).  Any int64 m; d is clamped to 0..BVH_MAX_DECIMALS.
 * Never aborts: decoded values reach it. */
#define BVH_MAX_DECIMALS 18
/* Largest |value * 10^d| a caller may round to int64 and write (below 2^63). */
#define BVH_MAX_FIXED 9.0e18
size_t sisri_bvh_format_fixed(char *dst, int64_t m, int decimals);

#endif /* SISR_BVH_H */
