/*
 * clip.h - the CLIP and CLIP_END sections (SPEC.md 5.1, 5.3): what a decoder needs to know
 * about a clip before its blocks, and the index and checksums after them.  Reading; the
 * encoder's writers are in lib/compress/clip_write.h.
 */
#ifndef SISR_CLIP_H
#define SISR_CLIP_H

#include <stdint.h>

#include "block.h"
#include "bytes.h"

typedef struct {
    uint64_t frames;       /* final count if flags & SISR_CLIP_F_FRAMES_EXACT */
    unsigned flags;
    unsigned flags2;       /* if flags & SISR_CLIP_F_FLAGS2 */
    unsigned method;
    uint32_t block_frames;
    uint32_t dict_id;      /* dictionary of the sparse model, 0 = none (SPEC.md 5.1, 13) */
    char *name;
    char *frame_time_text;
    unsigned njoints, nend_sites;
    double max_error, max_pos_error; /* the user's bounds (lossy) */
    double mean_error;               /* flag TRANSFORM: the mean rotation error aimed at */
    double max_fk_error;   /* flag FK: the world-space bound, file units (0: none) */
    double cm_per_unit;    /* flag FK: centimetres per file unit the bound was meant in */
    int units_guessed;     /* flag FK: cm_per_unit is the encoder's guess (else the user's) */
    clip_desc desc;
    /* prefix of the original file (lossless output; holds the skeleton section) */
    char *prefix;
    size_t prefix_len, skeleton_off, skeleton_len;
    /* archives (SPEC.md 5.1, 14): flag PREFIX_REF, the prefix was compressed with the prefix of
     * the CLIP at this offset as its zstd dictionary (0: none) */
    uint64_t prefix_ref;
    size_t prefix_field;   /* where the prefix fields end in the payload (the writer splices) */
} clip_info;

void sisri_clip_info_free(clip_info *ci);
int sisri_clip_info_read(clip_info *ci, const unsigned char *p, size_t len, uint64_t memlimit);
/* The same for a CLIP whose prefix names another clip's (flag PREFIX_REF): without
 * ref_prefix it returns SISR_E_DICTIONARY with ci->prefix_ref set (everything else read), and
 * the caller calls again with that clip's decoded prefix. */
int sisri_clip_info_read_ref(clip_info *ci, const unsigned char *p, size_t len, uint64_t memlimit,
                       const char *ref_prefix, size_t ref_len);

typedef struct {
    uint64_t first_frame, nframes, offset;
    uint32_t text_crc;
} index_entry;

typedef struct {
    index_entry *blocks;
    size_t nblocks, cap;
    uint64_t frames, original_size, output_size;
    uint32_t header_crc, motion_crc;
    char *tail;
    size_t tail_len;
} clip_end;

void sisri_clip_end_free(clip_end *ce);
int sisri_clip_end_add(clip_end *ce, uint64_t first, uint64_t n, uint64_t offset, uint32_t crc);
int sisri_clip_end_read(clip_end *ce, const unsigned char *p, size_t len, uint64_t memlimit);
/* Whether two CLIP_ENDs say the same (the index read through END and the one met after the
 * blocks). */
int sisri_clip_end_same(const clip_end *a, const clip_end *b);
/* Whether a stored Frame Time: text is one decimal number (as any encoder stores it). */
int sisri_clip_frame_time_ok(const char *s);

/* The lossy header text: skeleton, MOTION, Frames: N, Frame Time: as the input spelt it. */
int sisri_clip_lossy_header(const clip_info *ci, uint64_t frames, block_text *out);

#endif
