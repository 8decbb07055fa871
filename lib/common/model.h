/*
 * model.h - the sparse model of one block as the decoder sees it (SPEC.md section 6.8), and
 * its reconstruction.  The encoder's fitting lives in model_enc.c (model_enc.h).
 *
 * A block of n frames is split into segments (the action instances found by the jerk
 * envelope segmentation, segment.h); segment k of n_k frames is represented by m_k samples at
 * the normalised rate (speed normalisation, paper section 4), and the segments' samples are
 * concatenated into one normalised time line of M = sum m_k samples.  On that line every
 * modelled rotation unit (a joint's triple or a lone angle) has activation times shared by
 * its channels (the batch/coherent activations of the paper), and each channel at each time
 * up to MODEL_MAX_NB bases with non-negative quantised weights q * 2^-wexp.
 *
 * Reconstruction of a channel (sisri_model_reconstruct): the sparse convolution on the normalised
 * line (sisri_sparse_reconstruct), each segment resampled back to its n_k frames by the C2 cubic
 * B-spline (sisri_resample_bspline: the Catmull-Rom curve has jumps of curvature at every sample,
 * which the residual coder pays for; measured 8 % smaller files), then
 * a centred moving average of 2h + 1 frames over the h frames on each side of every cut
 * between segments ("an averaging filter is used to handle the possible discontinuities
 * between actions", paper section 3).  The result is added to the channel's residual, which
 * the predictive coder codes (block.h), so the error bound is the residual coder's.
 */
#ifndef SISR_MODEL_H
#define SISR_MODEL_H

#include <stddef.h>
#include <stdint.h>

#include "block.h"
#include "rc.h"
#include "sparse.h"

#define MODEL_MAX_NB 4        /* bases per channel per activation time (SPARSE_MAX_K) */
#define MODEL_MAX_SEGS 4096   /* segments per block */
#define MODEL_MAX_SMOOTH 64   /* half-width of the smoother, frames */
#define MODEL_WEXP_MIN (-16)
#define MODEL_WEXP_MAX 40
#define MODEL_TPL_C_MAX 65536 /* template weights */

typedef struct block_model_s {
    int nseg;
    uint32_t *seg_frames;  /* n_k, sum = n */
    uint32_t *seg_samples; /* m_k >= 1 */
    size_t M;              /* sum of m_k */
    int smooth;            /* h */
    int wexp;              /* weight step 2^-wexp */
    /* per channel of the clip: its activations on the normalised line (weights already
     * dequantised), natoms[c] == 0 when the channel does not use the model */
    sparse_atom **atoms;
    size_t *natoms;
    int nchannels;
    /* per channel: 0 free form (every activation its own bases and weights), 1 the paper's
     * Eq. 1 form: one fixed combination tpl of tpl_nb bases with integer weights tpl_c, so
     * an activation is only a time and a strength s (weights s * tpl_c * 2^-wexp) */
    uint8_t *form;
    uint8_t *tpl_nb;
    uint8_t (*tpl_id)[MODEL_MAX_NB];
    uint32_t (*tpl_c)[MODEL_MAX_NB];
    /* encoder only: the Eq. 1 alternative of each channel (sisri_model_fit), NULL when none */
    sparse_atom **alt_atoms;
    size_t *alt_natoms;
} block_model;

void sisri_block_model_free(block_model *m);
/* Allocates the per-channel arrays and the segment arrays; SISR_OK or SISR_E_NOMEM. */
int sisri_block_model_alloc(block_model *m, int nchannels, int nseg);

/* Decodes the model part of a MODEL_BLOCK (after the branch state).  dict gives N and L; n
 * the frames of the block.  SISR_OK, SISR_E_CORRUPT or SISR_E_NOMEM. */
int sisri_model_decode(rc_dec *d, block_models *md, const clip_desc *clip, const sparse_dict *dict,
                 size_t n, block_model *m);


/* The model's value of channel c at every frame into y[0..n) (zero if the channel does not
 * use it).  work: at least sisri_model_work_size(m, n, dict) doubles.  Deterministic: the encoder
 * computes its residual with this very function. */
size_t sisri_model_work_size(const block_model *m, size_t n);
void sisri_model_reconstruct(const block_model *m, const sparse_dict *dict, int c, size_t n,
                       double *y, double *work);

#endif
