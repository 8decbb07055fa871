/* playback_dec.h - decoding the coded part of a playback block (flag PLAYBACK, SPEC.md 6.12). */
#ifndef SISR_PLAYBACK_DEC_H
#define SISR_PLAYBACK_DEC_H

#include "block.h"

/* What a playback block decodes to: floats (vals set: frames skip..skip+take, n x C, as the
 * text spells them, sisri_text_float) or the text's integers round(value 10^d) of every frame
 * (text or text32: channel c's frame t at [c * stride + t]), each channel straight from its decoded
 * values: the block never passes through memory as doubles or branch states. */
typedef struct {
    float *vals;
    size_t skip, take;
    int64_t *text;
    int32_t *text32; /* instead of text: SISR_E_LIMIT if an integer needs more than 31 bits */
    size_t stride;
} pb_out;

/* The payload after a block's fields of 5.2 (p, len), of a block of n frames, decoded into
 * out.  SISR_OK, SISR_E_CORRUPT, SISR_E_NOMEM, or SISR_E_LIMIT (a value too large for the
 * floats or for text32, the block itself sound). */
int sisri_pb_decode(const clip_desc *clip, const unsigned char *p, size_t len, size_t n,
                    const pb_out *out);

#endif
