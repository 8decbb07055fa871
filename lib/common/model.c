/* model.c - decoding and reconstruction of a block's sparse model (model.h, SPEC.md 6.8). */
#include "model.h"

#include <stdlib.h>
#include <string.h>

#include "resample.h"
#include "sisr.h"

void sisri_block_model_free(block_model *m)
{
    if (m->atoms)
        for (int c = 0; c < m->nchannels; c++) free(m->atoms[c]);
    free(m->atoms);
    free(m->natoms);
    if (m->alt_atoms)
        for (int c = 0; c < m->nchannels; c++) free(m->alt_atoms[c]);
    free(m->alt_atoms);
    free(m->alt_natoms);
    free(m->seg_frames);
    free(m->seg_samples);
    free(m->form);
    free(m->tpl_nb);
    free(m->tpl_id);
    free(m->tpl_c);
    memset(m, 0, sizeof *m);
}

int sisri_block_model_alloc(block_model *m, int nchannels, int nseg)
{
    memset(m, 0, sizeof *m);
    m->nchannels = nchannels;
    m->nseg = nseg;
    m->atoms = calloc((size_t)(nchannels ? nchannels : 1), sizeof *m->atoms);
    m->natoms = calloc((size_t)(nchannels ? nchannels : 1), sizeof *m->natoms);
    m->seg_frames = calloc((size_t)(nseg ? nseg : 1), sizeof *m->seg_frames);
    m->seg_samples = calloc((size_t)(nseg ? nseg : 1), sizeof *m->seg_samples);
    size_t nc = (size_t)(nchannels ? nchannels : 1);
    m->form = calloc(nc, 1);
    m->tpl_nb = calloc(nc, 1);
    m->tpl_id = calloc(nc, sizeof *m->tpl_id);
    m->tpl_c = calloc(nc, sizeof *m->tpl_c);
    if (!m->atoms || !m->natoms || !m->seg_frames || !m->seg_samples || !m->form || !m->tpl_nb ||
        !m->tpl_id || !m->tpl_c) {
        sisri_block_model_free(m);
        return SISR_E_NOMEM;
    }
    return SISR_OK;
}

int sisri_model_decode(rc_dec *d, block_models *md, const clip_desc *clip, const sparse_dict *dict,
                 size_t n, block_model *m)
{
    int C = clip->nchannels, L = dict->len;
    int64_t nseg = ic_decode(d, &md->mseg) + 1;
    if (d->over || nseg < 1 || nseg > MODEL_MAX_SEGS || (uint64_t)nseg > n) return SISR_E_CORRUPT;
    if (sisri_block_model_alloc(m, C, (int)nseg)) return SISR_E_NOMEM;
    uint64_t used = 0;
    for (int k = 0; k < nseg - 1; k++) {
        int64_t nk = ic_decode(d, &md->mseg) + 1;
        if (nk < 1 || (uint64_t)nk >= n - used) return SISR_E_CORRUPT; /* leave >= 1 frame */
        m->seg_frames[k] = (uint32_t)nk;
        used += (uint64_t)nk;
    }
    m->seg_frames[nseg - 1] = (uint32_t)(n - used);
    m->M = 0;
    for (int k = 0; k < nseg; k++) {
        int64_t mk = ic_decode(d, &md->mseg) + 1;
        if (mk < 1 || (uint64_t)mk > 2 * (uint64_t)m->seg_frames[k] + 2) return SISR_E_CORRUPT;
        m->seg_samples[k] = (uint32_t)mk;
        m->M += (size_t)mk;
    }
    int64_t h = ic_decode(d, &md->mseg), wexp = ic_decode(d, &md->mseg);
    if (d->over || h < 0 || h > MODEL_MAX_SMOOTH || wexp < MODEL_WEXP_MIN || wexp > MODEL_WEXP_MAX)
        return SISR_E_CORRUPT;
    m->smooth = (int)h;
    m->wexp = (int)wexp;
    double wstep = 1.0;
    for (int64_t i = 0; i < (wexp < 0 ? -wexp : wexp); i++) wstep = wexp < 0 ? wstep * 2 : wstep / 2;

    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    int32_t *times = NULL;
    int rc = SISR_E_NOMEM;
    if (!unit_ch || !unit_size) goto done;
    int nu = sisri_branch_units(clip, unit_ch, unit_size);
    size_t tmax = m->M + (size_t)L - 1; /* distinct times in [-(L-1), M-1] */
    times = malloc(tmax * sizeof *times);
    if (!times) goto done;
    rc = SISR_E_CORRUPT;
    for (int u = 0; u < nu && !d->over; u++) {
        int64_t T = ic_decode(d, &md->mcount);
        if (T < 0 || (uint64_t)T > tmax) goto done;
        if (T == 0) continue;
        int64_t t0 = ic_decode(d, &md->mtime);
        if (t0 < 0 || (uint64_t)t0 >= tmax) goto done;
        times[0] = (int32_t)(t0 - (L - 1));
        for (int64_t k = 1; k < T; k++) {
            int64_t dt = ic_decode(d, &md->mtime);
            if (dt < 0 || (uint64_t)dt >= tmax || times[k - 1] + 1 + dt > (int64_t)m->M - 1) goto done;
            times[k] = (int32_t)(times[k - 1] + 1 + dt);
        }
        for (int j = 0; j < unit_size[u]; j++) {
            int c = unit_ch[3 * u + j];
            if (!rc_dec_bit(d, &md->muse[0])) continue;
            sparse_atom *a = malloc((size_t)T * sizeof *a);
            if (!a) { rc = SISR_E_NOMEM; goto done; }
            m->atoms[c] = a;
            size_t na = 0;
            m->form[c] = (uint8_t)rc_dec_bit(d, &md->mform[0]);
            if (m->form[c]) {
                /* Eq. 1: the channel's fixed combination, then a strength per time */
                unsigned nb = rc_dec_tree(d, md->mnb, 3);
                if (nb < 1 || nb > MODEL_MAX_NB) goto done;
                m->tpl_nb[c] = (uint8_t)nb;
                for (unsigned q = 0; q < nb; q++) {
                    unsigned id = rc_dec_tree(d, md->mid, 6);
                    int64_t cq = ic_decode(d, &md->mw) + 1;
                    if ((int)id >= dict->n || cq < 1 || cq > MODEL_TPL_C_MAX) goto done;
                    m->tpl_id[c][q] = (uint8_t)id;
                    m->tpl_c[c][q] = (uint32_t)cq;
                }
                for (int64_t k = 0; k < T && !d->over; k++) {
                    int64_t sq = ic_decode(d, &md->mstr);
                    if (sq < 0 || sq > (INT64_C(1) << 40)) goto done;
                    if (sq == 0) continue;
                    sparse_atom *at = &a[na++];
                    memset(at, 0, sizeof *at);
                    at->t = times[k];
                    at->nb = (uint8_t)nb;
                    for (unsigned q = 0; q < nb; q++) {
                        at->basis[q] = m->tpl_id[c][q];
                        at->w[q] = ((double)sq * (double)m->tpl_c[c][q]) * wstep;
                    }
                }
                m->natoms[c] = na;
                continue;
            }
            for (int64_t k = 0; k < T && !d->over; k++) {
                unsigned nb = rc_dec_tree(d, md->mnb, 3);
                if (nb > MODEL_MAX_NB) goto done;
                if (nb == 0) continue;
                sparse_atom *at = &a[na++];
                memset(at, 0, sizeof *at);
                at->t = times[k];
                at->nb = (uint8_t)nb;
                for (unsigned q = 0; q < nb; q++) {
                    unsigned id = rc_dec_tree(d, md->mid, 6);
                    int64_t w = ic_decode(d, &md->mw) + 1;
                    if ((int)id >= dict->n || w < 1 || w > (INT64_C(1) << 40)) goto done;
                    at->basis[q] = (uint8_t)id;
                    at->w[q] = (double)w * wstep;
                }
            }
            m->natoms[c] = na;
        }
    }
    rc = d->over ? SISR_E_CORRUPT : SISR_OK;
done:
    free(unit_ch);
    free(unit_size);
    free(times);
    return rc;
}

size_t sisri_model_work_size(const block_model *m, size_t n)
{
    return m->M + n + 1;
}

void sisri_model_reconstruct(const block_model *m, const sparse_dict *dict, int c, size_t n,
                       double *y, double *work)
{
    if (m->natoms[c] == 0) {
        memset(y, 0, n * sizeof *y);
        return;
    }
    double *line = work, *y0 = work + m->M;
    sisri_sparse_reconstruct(dict, m->atoms[c], m->natoms[c], line, m->M);
    size_t off = 0, foff = 0;
    for (int k = 0; k < m->nseg; k++) {
        sisri_resample_bspline(line + off, m->seg_samples[k], 1, y + foff, m->seg_frames[k], 1);
        off += m->seg_samples[k];
        foff += m->seg_frames[k];
    }
    int h = m->smooth;
    if (h == 0 || m->nseg < 2) return;
    memcpy(y0, y, n * sizeof *y);
    size_t cut = 0;
    for (int k = 0; k + 1 < m->nseg; k++) {
        cut += m->seg_frames[k];
        size_t lo = cut > (size_t)h ? cut - (size_t)h : 0;
        size_t hi = cut + (size_t)h < n ? cut + (size_t)h : n;
        for (size_t t = lo; t < hi; t++) {
            size_t a = t > (size_t)h ? t - (size_t)h : 0;
            size_t b = t + (size_t)h < n - 1 ? t + (size_t)h : n - 1;
            double s = 0;
            for (size_t i = a; i <= b; i++) s += y0[i];
            y[t] = s / (double)(b - a + 1);
        }
    }
}
