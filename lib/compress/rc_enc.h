/* rc_enc.h - the range encoder (rc_enc.c), the encoder's half of rc.h: writes what
 * rc_dec_bit / rc_dec_direct / rc_dec_tree read. */
#ifndef SISR_RC_ENC_H
#define SISR_RC_ENC_H

#include <stddef.h>
#include <stdint.h>

#include "rc.h"

typedef sisr_x_enc rc_enc; /* buf[0..len) after sisri_rc_enc_finish (sisr_experimental.h) */

void sisri_rc_enc_init(rc_enc *e);
void sisri_rc_enc_bit(rc_enc *e, rc_prob *prob, unsigned bit);
void sisri_rc_enc_direct(rc_enc *e, uint64_t v, int n);
void sisri_rc_enc_tree(rc_enc *e, rc_prob *probs, int bits, unsigned sym);
/* Flush; the coded bytes are e->buf[0..e->len).  The caller frees e->buf. */
void sisri_rc_enc_finish(rc_enc *e);
void sisri_rc_enc_free(rc_enc *e);

#endif
