/*
 * experimental.c - the encoding half of sisr_experimental.h: sparse coding, segmentation, the
 * model of a block as the model coder fits it, and the range encoder, each a door onto the
 * library's own functions.
 */
#include <stdlib.h>
#include <string.h>

#include "block.h"
#include "branch_enc.h"
#include "intcode_enc.h"
#include "model_enc.h"
#include "rc_enc.h"
#include "segment.h"
#include "sparse_omp.h"

int sisr_x_sparse_code(const sisr_x_bases *d, const double *S, size_t m, size_t n,
                       const sisr_x_omp_params *p, sisr_x_atom **atoms, size_t *natoms,
                       double *residual)
{
    return sisri_sparse_omp_batch(d, S, m, n, p, atoms, natoms, residual);
}

void sisr_x_seg_defaults(sisr_x_seg_params *p) { sisri_seg_params_default(p); }
int sisr_x_segment(const sisr_skeleton *s, const double *values, size_t n,
                   const sisr_x_seg_params *p, sisr_x_segments *r)
{
    return sisri_seg_analyze_bvh(s, values, n, p, r);
}
void sisr_x_segments_free(sisr_x_segments *r) { sisri_seg_result_free(r); }

/* ---------------------------------------------------------------- the model of a block */

/* What sisr_x_block_model keeps behind priv. */
typedef struct {
    block_model m;
    clip_desc desc;
    int *unit_ch, *unit_size;
} study;

void sisr_x_block_model_free(sisr_x_block_model *x)
{
    study *st = x->priv;
    if (st) {
        sisri_block_model_free(&st->m);
        free(st->desc.ch);
        free(st->unit_ch);
        free(st->unit_size);
        free(st);
    }
    free(x->cont);
    memset(x, 0, sizeof *x);
}

/* As lib/compress/compress.c does for a block under --method sisr: the action segments, the
 * continuous branch, then sisri_model_fit with the encoder's default parameters. */
int sisr_x_block_model_fit(const sisr_skeleton *s, const double *values, size_t n,
                           const sisr_x_bases *d, sisr_x_block_model *x)
{
    memset(x, 0, sizeof *x);
    int C = s->nchannels;
    size_t Cs = (size_t)(C ? C : 1), N = n * (size_t)C;
    study *st = calloc(1, sizeof *st);
    x->priv = st;
    x->cont = malloc((N ? N : 1) * sizeof *x->cont);
    block_branch br = {malloc((N ? N : 1) * sizeof(int32_t)), malloc(N ? N : 1)};
    int rc = SISR_E_NOMEM;
    if (!st || !x->cont || !br.a || !br.sigma) goto done;
    st->desc.nchannels = C;
    st->desc.ch = calloc(Cs, sizeof *st->desc.ch);
    st->unit_ch = malloc(3 * Cs * sizeof *st->unit_ch);
    st->unit_size = malloc(Cs * sizeof *st->unit_size);
    if (!st->desc.ch || !st->unit_ch || !st->unit_size) goto done;
    sisri_clip_desc_roles(&st->desc, s);
    model_params mp;
    seg_params sp;
    sisri_model_params_default(&mp);
    sisri_seg_params_default(&sp);
    sp.target_len = mp.inst_len;
    seg_result sr;
    memset(&sr, 0, sizeof sr);
    model_segments seg = {NULL, 0, 0};
    if (sisri_seg_analyze_bvh(s, values, n, &sp, &sr) == SISR_OK) {
        seg.cuts = sr.cuts;
        seg.ncuts = sr.ncuts;
        seg.avg_len = sr.avg_len;
    }
    rc = sisri_branch_choose(&st->desc, values, n, &br, x->cont);
    if (rc == SISR_OK) rc = sisri_model_fit(&mp, d, &st->desc, x->cont, n, &seg, &st->m);
    sisri_seg_result_free(&sr);
    if (rc) goto done;
    x->n = n;
    x->nchannels = C;
    x->M = st->m.M;
    x->nseg = st->m.nseg;
    x->seg_frames = st->m.seg_frames;
    x->seg_samples = st->m.seg_samples;
    x->natoms = st->m.natoms;
    x->atoms = st->m.atoms;
    x->nunits = sisri_branch_units(&st->desc, st->unit_ch, st->unit_size);
    x->unit_ch = st->unit_ch;
    x->unit_size = st->unit_size;
done:
    free(br.a);
    free(br.sigma);
    if (rc) sisr_x_block_model_free(x);
    return rc;
}

int sisr_x_block_model_values(const sisr_x_block_model *x, const sisr_x_bases *d, int c, double *y)
{
    const study *st = x->priv;
    if (!st || c < 0 || c >= x->nchannels) return SISR_E_PARAM;
    double *work = malloc((sisri_model_work_size(&st->m, x->n) + 1) * sizeof *work);
    if (!work) return SISR_E_NOMEM;
    sisri_model_reconstruct(&st->m, d, c, x->n, y, work);
    free(work);
    return SISR_OK;
}

/* ---------------------------------------------------------------- the range encoder */

void sisr_x_enc_init(sisr_x_enc *e) { sisri_rc_enc_init(e); }
void sisr_x_enc_bit(sisr_x_enc *e, sisr_x_prob *p, unsigned bit) { sisri_rc_enc_bit(e, p, bit); }
void sisr_x_enc_tree(sisr_x_enc *e, sisr_x_prob *probs, int bits, unsigned sym)
{
    sisri_rc_enc_tree(e, probs, bits, sym);
}
void sisr_x_enc_int(sisr_x_enc *e, sisr_x_intmodel *m, int64_t v) { sisri_ic_encode(e, m, v); }
void sisr_x_enc_int2(sisr_x_enc *e, sisr_x_prob *zero, sisr_x_intmodel *m, int64_t v)
{
    sisri_ic_encode2(e, zero, m, v);
}
void sisr_x_enc_finish(sisr_x_enc *e) { sisri_rc_enc_finish(e); }
void sisr_x_enc_free(sisr_x_enc *e) { sisri_rc_enc_free(e); }
