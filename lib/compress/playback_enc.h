/* playback_enc.h - coding a block's branch state and quantised channels in the playback
 * coding (flag PLAYBACK, SPEC.md 6.12). */
#ifndef SISR_PLAYBACK_ENC_H
#define SISR_PLAYBACK_ENC_H

#include "block.h"

/* Appends to out what follows the block's fields of 5.2: the branch events of br (n x C),
 * the channels' modes and constants, the tables and the rANS-coded residuals r with their
 * levels lvl (both channel-major, each channel's n residuals in its coding order). */
int sisri_pb_encode(const clip_desc *clip, const block_branch *br, const int *mode,
                    const int64_t *konst, const int64_t *r, const uint8_t *lvl, size_t n, sisr_buf *out);

#endif
