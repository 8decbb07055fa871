/* clip_write.h - the encoder's half of clip.h: the CLIP and CLIP_END payloads written. */
#ifndef SISR_CLIP_WRITE_H
#define SISR_CLIP_WRITE_H

#include "bytes.h"
#include "clip.h"

/* Payload of a CLIP section; the 8-byte frames field is at offset 0 so it can be patched.
 * The prefix is compressed with zstd (level 19). */
int sisri_clip_info_write(const clip_info *ci, sisr_buf *out);
int sisri_clip_end_write(const clip_end *ce, sisr_buf *out);

/* out_dec, bound and step of a lossy channel whose max error is e (SPEC.md section 10). */
void sisri_clip_channel_set_bound(clip_channel *ch, double e);
/* More decimals than the bound's rule gives (at most 9; fewer than now: unchanged), the step
 * widened to what the smaller rounding leaves of the bound. */
void sisri_clip_channel_set_decimals(clip_channel *ch, int d);

#endif
