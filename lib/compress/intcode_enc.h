/* intcode_enc.h - the integer coder's encoding half (intcode_enc.c; intcode.h decodes). */
#ifndef SISR_INTCODE_ENC_H
#define SISR_INTCODE_ENC_H

#include "intcode.h"
#include "rc_enc.h"

void sisri_ic_encode2(rc_enc *e, rc_prob *zero, ic_model *m, int64_t r); /* |r| < 2^63 */
void sisri_ic_encode(rc_enc *e, ic_model *m, int64_t r);

#endif
