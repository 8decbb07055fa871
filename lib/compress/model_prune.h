/* model_prune.h - which proposed activations a block keeps (model_prune.c). */
#ifndef SISR_MODEL_PRUNE_H
#define SISR_MODEL_PRUNE_H

#include "block.h"
#include "model_enc.h"
#include "quantise.h"

/* The model's values y (channel-major C x n) of the channels that keep it; m is pruned in
 * place.  Unless `force` (--method sisr), a channel keeps its activations only where they
 * pay.  SISR_OK or SISR_E_NOMEM. */
int sisri_prune_model(const clip_desc *clip, const double *cont, size_t n, scratch *s,
                      block_model *m, const sparse_dict *dict, const model_params *mp,
                      int force, double *y);

#endif
