/* branch_enc.h - choosing and coding the Euler branch of every sample (branch_enc.c): the
 * encoder's half of branch.h. */
#ifndef SISR_BRANCH_ENC_H
#define SISR_BRANCH_ENC_H

#include "branch.h"
#include "rc_enc.h"

/* Chooses the branch of every sample (values row-major n x C) and writes c. */
int sisri_branch_choose(const clip_desc *clip, const double *values, size_t n, block_branch *br,
                  double *cont);
void sisri_branch_encode(rc_enc *e, block_models *m, const clip_desc *clip, const block_branch *br,
                   size_t n);

#endif
