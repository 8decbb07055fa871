/* block_dec.h - decoding one block (block_dec.c, SPEC.md 6). */
#ifndef SISR_BLOCK_DEC_H
#define SISR_BLOCK_DEC_H

#include "block.h"

/* Decoder: decodes a BLOCK payload (mo NULL) or a MODEL_BLOCK payload (mo->dict set);
 * first_frame and n are returned, the text appended to out.  max_frames bounds n (memory
 * limit). */
int sisri_block_decode(const clip_desc *clip, const unsigned char *payload, size_t len,
                 size_t max_frames, const block_model_opt *mo, uint64_t *first_frame,
                 size_t *n, block_text *out);

/* The same, but for a lossy block with vals set: no text; the numbers of frames
 * [skip, skip + take) of the block, as its text would spell them, go to vals (take x C floats).
 * SISR_E_LIMIT when a number is too large for that shortcut (then decode the text).  A
 * lossless block, or vals NULL, gives the text as sisri_block_decode. */
int sisri_block_decode_floats(const clip_desc *clip, const unsigned char *payload, size_t len,
                        size_t max_frames, const block_model_opt *mo, uint64_t *first_frame,
                        size_t *n, block_text *out, float *vals, size_t skip, size_t take);

#endif
