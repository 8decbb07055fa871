/*
 * model_enc.h - fitting a block's sparse model (encoder only; model.h has the syntax and the
 * reconstruction).  sisri_model_fit proposes activations for every rotation unit of a block; the
 * block encoder (block_enc.c) then keeps, per channel, the model only where model plus
 * residual is estimated cheaper than the residual coder alone, and the clip encoder keeps the
 * whole model block only if it is really smaller than the predictive block.
 */
#ifndef SISR_MODEL_ENC_H
#define SISR_MODEL_ENC_H

#include "model.h"
#include "rc_enc.h"

enum { MODEL_SPEED_GLOBAL = 0, MODEL_SPEED_INSTANCE = 1 };

typedef struct model_params_s {
    int K;             /* bases per activation and channel, 1..MODEL_MAX_NB */
    double rho;        /* activation budget per unit: rho * M / L activation times */
    double target_rms; /* OMP stops at this RMS residual (degrees) */
    int wexp;          /* weights quantised to multiples of 2^-wexp */
    int speed;         /* MODEL_SPEED_GLOBAL: every segment at the same rate (inst_len
                          samples per average instance); INSTANCE: every interior segment
                          exactly round(inst_len) samples (the paper's normalisation) */
    double inst_len;   /* samples per action instance at the normalised rate */
    int smooth;        /* moving-average half-width at the cuts, frames */
    int form;          /* MODEL_FORM_FREE, _EQ1 or _BOTH (the encoder picks per channel) */
    int shared;        /* 1: a joint's channels share activation times (batch OMP, the
                          paper's coherence); 0: every channel its own times */
    int rate;          /* 1: keep an activation only if it saves more residual bits than it
                          costs (block_enc.c rate_select); 0: keep what OMP found */
} model_params;

enum { MODEL_FORM_FREE = 0, MODEL_FORM_EQ1 = 1, MODEL_FORM_BOTH = 2 };

/* The defaults: the paper's K = 1 variant that measured best (README "Sparse model",
 * bench/model-levers.md): K 1, rho 0.5, 32 samples per instance, one rate per block,
 * smoother 2, weight step 1/4, target 0.05 deg, form chosen per channel, atoms by rate. */
void sisri_model_params_default(model_params *p);

/* The segmentation of a block: cuts in frames (increasing, in (0, n)) and the average
 * instance length in frames (0: unknown, the whole block is one instance). */
typedef struct model_segments_s {
    const int *cuts;
    int ncuts;
    double avg_len;
} model_segments;

/* Proposes a model for the n frames cont (continuous branch values, row-major n x C) of a
 * block: every rotation unit fitted by coherent batch OMP on the normalised time line, the
 * weights quantised.  *m is overwritten (free with sisri_block_model_free).  Returns SISR_OK,
 * SISR_E_NOMEM or SISR_E_PARAM; a block too short for the model gets a model with no
 * activations. */
int sisri_model_fit(const model_params *p, const sparse_dict *dict, const clip_desc *clip,
              const double *cont, size_t n, const model_segments *seg, block_model *m);

/* The normalised time line of a block of n frames: segments from seg (NULL: one), samples
 * per segment by p->speed and p->inst_len, the smoother and weight step from p; no
 * activations (nchannels empty slots).  SISR_OK, SISR_E_PARAM or SISR_E_NOMEM. */
int sisri_model_line(const model_params *p, const model_segments *seg, size_t n, int nchannels,
               block_model *m);
/* One channel x[t * stride] (t < n) on m's line, its mean removed: out[0..M). */
void sisri_model_line_signal(const block_model *m, const double *x, size_t stride, double *out);

/* Estimated bits of channel c's activations (bases, weights) and of the times its unit
 * shares (model_time_bits of the channels' union: call with the unit's first channel). */
double sisri_model_channel_bits(const block_model *m, int c, const sparse_dict *dict);
double sisri_model_times_bits(const sparse_atom *a, size_t na);

/* Encoder side of the same syntax (model_enc.c; the weights must be multiples of 2^-wexp). */
void sisri_model_encode(rc_enc *e, block_models *md, const clip_desc *clip, const sparse_dict *dict,
                  const block_model *m);

#endif
