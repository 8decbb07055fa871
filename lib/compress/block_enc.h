/* block_enc.h - coding one block (block_enc.c; the steps are in block.h). */
#ifndef SISR_BLOCK_ENC_H
#define SISR_BLOCK_ENC_H

#include "block.h"
#include "bvh.h"

/* Encoder: codes n frames (values row-major n x C; for lossless also the block text) into
 * payload (appended), and appends to out the text the decoder will produce for the block.
 * mo: NULL for a BLOCK, else the model of a MODEL_BLOCK (lossy only). */
int sisri_block_encode(const clip_desc *clip, const double *values, const bvh_block_text *txt,
                 size_t n, uint64_t first_frame, block_model_opt *mo, sisr_buf *payload,
                 block_text *out);

#endif
