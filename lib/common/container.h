/*
 * container.h - the .sisr v1 container: file header, typed sections with CRCs, and the
 * constants of SPEC.md mirrored as code (field widths, section types, flags, limits).
 * Keep this file and SPEC.md in step.
 */
#ifndef SISR_CONTAINER_H
#define SISR_CONTAINER_H

#include <stdint.h>
#include <stdio.h>

#include "bytes.h"

/* File header: magic (8) version (1) flags (1) reserved (2) crc32 of bytes 0..11 (4). */
#define SISR_MAGIC "\x89SISR\r\n\x1a"
#define SISR_MAGIC_LEN 8
#define SISR_FILE_HEADER_LEN 16

/* Section header: type (1) flags (1) reserved (2) payload length (4) crc32 of bytes 0..7 (4);
 * then the payload, then the crc32 of the payload (4). */
#define SISR_SECTION_HEADER_LEN 12
#define SISR_SECTION_OVERHEAD 16
#define SISR_SECTION_F_OPTIONAL 0x01 /* unknown optional sections are skipped */
#define SISR_SECTION_F_RESERVED 0xFE /* must be zero */

enum {
    SISR_SEC_CLIP = 0x01,     /* starts a clip: name, skeleton, channel table, bounds */
    SISR_SEC_BLOCK = 0x02,    /* an independently decodable block of frames */
    SISR_SEC_CLIP_END = 0x03, /* block index, frame count, checksums of the decoded text */
    SISR_SEC_MODEL_BLOCK = 0x04, /* a block coded with the sparse model (SPEC.md 6.8) */
    SISR_SEC_DICTIONARY = 0x05,  /* a .sisd image the clips of the file may name (archives) */
    SISR_SEC_ARCHIVE_INDEX = 0x06, /* archives: where each clip is, and what -l shows */
    SISR_SEC_END = 0x7F       /* last section of the file: where the last index is */
};

/* END payload: offset of the CLIP_END (one clip) or ARCHIVE_INDEX section (8), number of
 * clips (8). */
#define SISR_END_PAYLOAD_LEN 16
#define SISR_END_SECTION_LEN (SISR_SECTION_OVERHEAD + SISR_END_PAYLOAD_LEN)

/* CLIP flags */
#define SISR_CLIP_F_LOSSLESS 0x01
#define SISR_CLIP_F_CRLF 0x02         /* motion lines end in CRLF (lossy output) */
#define SISR_CLIP_F_FRAMES_EXACT 0x04 /* the frames field is the final count */
#define SISR_CLIP_F_PREFIX_REF 0x08   /* archives: the prefix is coded against another clip's */
#define SISR_CLIP_F_CR 0x10           /* lossy motion lines end in CR alone (CR-only files) */
#define SISR_CLIP_F_FK 0x20           /* a world-space bound: its fields, up to 255 classes with
                                         a largest step, 2-byte channel records, and a step
                                         scale in every block (SPEC.md 5.1, 5.2) */
#define SISR_CLIP_F_TRANSFORM 0x40    /* transform coding: channels of mode WAVELET, a transform
                                         step in every block (SPEC.md 5.2, 6.10); lossy (since
                                         sisr 0.5 also with FK) */
#define SISR_CLIP_F_FLAGS2 0x80       /* the flags2 byte follows (sisr 0.6) */
/* flags2 */
#define SISR_CLIP_F2_ZEROS 0x01       /* lossless only: a count of trailing decimal zeros per
                                         channel and block (SPEC.md 6.7) */
#define SISR_CLIP_F2_VOCAB 0x02       /* the prefix is compressed with the skeleton vocabulary
                                         (SPEC.md 5.1, Appendix B; vocab.h) */
#define SISR_CLIP_F2_PLAYBACK 0x04    /* lossy, method predictive, no TRANSFORM: every block in
                                         the playback coding (SPEC.md 6.12; playback.h) */
#define SISR_CLIP_F2_KNOWN 0x07
#define SISR_MAX_CLASSES 255

/* Channel roles in the channel table (how the branch of an Euler angle is tracked). */
enum {
    SISR_ROLE_POSITION = 0, /* no wrap */
    SISR_ROLE_ANGLE = 1,    /* rotation channel on its own: 360-degree wraps only */
    SISR_ROLE_TRIPLE_1 = 2, /* first, middle and last angle of a joint's three distinct axes: */
    SISR_ROLE_TRIPLE_2 = 3, /* the pair (a, b, c) ~ (a+180, 180-b, c+180) is tracked too */
    SISR_ROLE_TRIPLE_3 = 4
};

/* Recommended decoder limits (SPEC.md section 8); the decoder enforces them. */
#define SISR_LIMIT_CHANNELS 65536
#define SISR_LIMIT_NODES 16384
#define SISR_LIMIT_BLOCK_FRAMES 65536
#define SISR_LIMIT_NAME 4096
#define SISR_LIMIT_SECTION (1u << 31)
#define SISR_ARCHIVE_MAX_CLIPS 100000000u /* clips per archive (END's count) */
/* The decoder's default memory limit and its estimate per block (SPEC.md 8): bytes per value
 * (frames x (channels + 1)) for values, branch state, grids and text.  The encoder keeps
 * every block within the default, so that a file it writes always decodes with defaults. */
#define SISR_DEFAULT_MEMLIMIT ((uint64_t)512 << 20)
#define SISR_BYTES_PER_VALUE 96

int sisri_write_file_header(FILE *out);
/* SISR_OK, SISR_E_FORMAT (not .sisr), SISR_E_TRUNCATED, SISR_E_CORRUPT (header CRC),
 * SISR_E_UNSUPPORTED (version or reserved bits). */
int sisri_read_file_header(FILE *in);

/* Writes one section; adds the bytes written to *pos. */
int sisri_write_section(FILE *out, unsigned type, unsigned flags, const void *payload, size_t len,
                       uint64_t *pos);

typedef struct {
    unsigned type, flags;
    uint32_t len;
} sisr_section;

/* Reads the next section into payload (grown; its len is set).  max_len bounds the payload
 * (memory limit).  Returns SISR_OK, SISR_E_TRUNCATED (end of input, also at a section
 * boundary: a file must end with END), SISR_E_CORRUPT, SISR_E_UNSUPPORTED, SISR_E_MEMLIMIT,
 * SISR_E_NOMEM, SISR_E_IO.  *pos is advanced.  A section of a type this version does not
 * know that has the optional flag is read through without being kept (its CRC checked, so
 * its size is not bounded by max_len: SPEC.md 4 says such a section is skipped): *s tells
 * its type and payload->len is 0. */
int sisri_read_section(FILE *in, sisr_section *s, sisr_buf *payload, uint64_t max_len,
                      uint64_t *pos);

/* Whether this version of the format knows the section type. */
int sisri_section_known(unsigned type);

#endif
