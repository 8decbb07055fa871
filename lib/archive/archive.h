/*
 * archive.h - archives: many clips in one .sisr file (SPEC.md 5.5, 5.6, 14).
 *
 * An archive is the v1 container with optional DICTIONARY sections (embedded .sisd images)
 * before the first CLIP, any number of CLIP ... CLIP_END groups, then one ARCHIVE_INDEX
 * section, then END, whose offset names the ARCHIVE_INDEX.  A file whose END names a
 * CLIP_END is a plain one-clip file; the reader treats it as an archive of one clip.
 */
#ifndef SISR_ARCHIVE_H
#define SISR_ARCHIVE_H

#include <stddef.h>
#include <stdint.h>

#include "bytes.h"
#include "clip.h"
#include "sisr.h"
#include "sisr_experimental.h"


/* One entry of ARCHIVE_INDEX: where a clip's group is and what -l shows without opening it. */
typedef struct {
    uint64_t clip_off;      /* offset of its CLIP section from the start of the file */
    uint64_t clip_end_off;  /* offset of its CLIP_END section */
    uint64_t group_len;     /* bytes from CLIP to the end of CLIP_END */
    uint64_t frames, original_size, output_size;
    uint32_t channels;
    char *name;             /* relative path, NUL-terminated (validated: sisri_archive_name_ok) */
    char *frame_time_text;
} archive_entry;

typedef struct {
    archive_entry *e;
    size_t n, cap;
} archive_index;

void sisri_archive_index_free(archive_index *ix);
/* Appends a copy of *e (its strings duplicated); SISR_OK or SISR_E_NOMEM. */
int sisri_archive_index_add(archive_index *ix, const archive_entry *e);
/* Payload of ARCHIVE_INDEX (SPEC.md 5.6). */
int sisri_archive_index_write(const archive_index *ix, sisr_buf *out);
/* Parses and checks an ARCHIVE_INDEX payload found at index_off: groups in file order,
 * not overlapping, each ending before the next starts and the last before the index; names
 * valid and distinct.  SISR_OK, SISR_E_CORRUPT, SISR_E_NOMEM or SISR_E_MEMLIMIT. */
int sisri_archive_index_read(archive_index *ix, const unsigned char *p, size_t len, uint64_t index_off,
                       uint64_t memlimit);

/* Whether NAME may be a clip's path in an archive (SPEC.md 14): non-empty, relative, '/'
 * separated, no empty, "." or ".." component, no backslash, no control character. */
int sisri_archive_name_ok(const char *name, size_t len);

/* The entry whose name is NAME, or -1. */
long sisri_archive_index_find(const archive_index *ix, const char *name);
/* SISR_OK if every name is distinct, SISR_E_CORRUPT if not (SISR_E_NOMEM). */
int sisri_archive_index_names_distinct(const archive_index *ix);

/* What a player (player.c) takes from an archive when it opens: everything it needs to
 * decode the clip's blocks without the archive, so that players of one archive never share
 * state (sisr.h "playback").  Its own copies: the channels, the skeleton, the dictionary's
 * bases, and every block's payload (CRC checked) in data. */
typedef struct {
    uint64_t first, n;     /* frames of the block */
    size_t off, len;       /* its payload in data */
    int model;             /* a MODEL_BLOCK */
    uint32_t text_crc;     /* of its decoded text (CLIP_END) */
} player_block;

typedef struct {
    clip_desc desc;
    uint32_t block_frames;
    uint64_t frames;
    double frame_time;
    sisr_skeleton skel;
    sisr_x_bases bases;    /* the sparse model's dictionary (n = 0: none) */
    size_t nblocks;
    player_block *blk;
    uint64_t max_block;    /* frames of the largest block */
    unsigned char *data;
} player_clip;

void sisri_player_clip_free(player_clip *pc);
/* Clip i of the archive into *pc (zeroed first; free it also after an error).  Safe to call
 * from several threads on one archive: it holds the archive's lock.  A block longer than the
 * clip's block size is corrupt; what the player will hold (two decoded blocks of the largest
 * block's frames, the decoder's block memory, the copied blocks) must fit the dctx's memory
 * limit (SISR_E_MEMLIMIT). */
int sisri_archive_player_clip(const struct sisr_archive_s *a, size_t i, player_clip *pc);

/* For the writer's append (archive_write.c): the index of an open archive and the offset
 * where its last group ends (where new clips go). */
struct sisr_archive_s;
const archive_index *sisri_archive_reader_index(const struct sisr_archive_s *a);
uint64_t sisri_archive_reader_groups_end(const struct sisr_archive_s *a);

#endif
