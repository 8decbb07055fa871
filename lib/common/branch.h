/*
 * branch.h - Euler branch tracking (see block.h, step 1).  For every channel and frame the
 * original value o and the continuous value c satisfy o = sigma * c + 180 * a exactly, with
 * sigma = +-1 and a an integer: a lone angle only wraps (sigma = 1, a even); the three angles
 * of a joint also switch together between the two equivalent triples
 * (a, b, c) ~ (a + 180, 180 - b, c + 180), which sets the flip bit f = a mod 2 on all three
 * and sigma = -1 on the middle one.  Per unit the state is (f, k1..k3) with a = 2k + f.
 */
#ifndef SISR_BRANCH_H
#define SISR_BRANCH_H

#include "block.h"
#include "rc.h"

/* Decoder: fills br (all channels; non-rotation channels get sigma 1, a 0). */
void sisri_branch_decode(rc_dec *d, block_models *m, const clip_desc *clip, block_branch *br,
                   size_t n);

#endif
