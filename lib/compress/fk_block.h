/*
 * fk_block.h - one block under a world-space bound (--max-fk-error, SPEC.md 5.2 and 10.1):
 * the coarsest step scale whose decoded text keeps every joint and End Site within D.
 *
 * The CLIP's classes (fk_bound.h) keep the bound at scale 0 by construction, but that
 * composition adds every error along a chain at its worst, and the real errors mostly do not
 * line up: the decoded world positions are usually several times closer.  So each block is
 * coded at scale 0, its decoded text is read back and its world positions computed, and the
 * scale q (steps times 2^(q/8)) is raised while the error stays within D, and lowered below 0
 * if a block breaks it (only a bone lengthened by position channels beyond the first block's
 * can).  The block written is one whose decoded text was checked: the guarantee is this
 * check, never an estimate.
 */
#ifndef SISR_FK_BLOCK_H
#define SISR_FK_BLOCK_H

#include "block.h"
#include "bvh.h"

/* Codes the block under desc (its channels scaled, desc->scale_q set) into payload and the
 * text the decoder writes into text (both cleared first): SISR_OK or an error. */
typedef int (*fk_encode_fn)(void *arg, const clip_desc *desc, sisr_buf *payload, block_text *text);

typedef struct {
    int q;            /* the scale written */
    double error;     /* its largest world-space error (file units) */
    int trials;       /* encodes tried */
} fk_block_result;

/* The block values[0..n) (n x h->nchannels) of a clip whose CLIP desc has flag FK, coded with
 * search (the scale search) and then, if final is not NULL, once more with final at the scale
 * found, that one kept if its text also keeps the bound and its payload is smaller.  payload
 * and text receive the block kept; *sec_final is set to 1 if it was final's.  SISR_OK,
 * SISR_E_PARAM (no scale keeps the bound), or an encoder's error. */
int sisri_fk_code_block(const bvh_header *h, const clip_desc *desc, double D, const double *values,
                        size_t n, fk_encode_fn search, fk_encode_fn final, void *arg,
                        sisr_buf *payload, block_text *text, int *used_final, fk_block_result *res);

/* The values of n frames of C channels read back from a block's decoded text: SISR_OK, or
 * SISR_E_GENERIC when the text does not hold n x C numbers. */
int sisri_fk_text_values(const block_text *t, size_t n, int C, double *v);

#endif
