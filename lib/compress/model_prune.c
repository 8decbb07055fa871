/*
 * model_prune.c - the end of step 3 of the block pipeline (block.h): of the activations
 * model_fit proposes, keep only those that pay.  A channel keeps the model only if model +
 * residual is estimated cheaper than the residual alone (the estimates of quantise.h), in
 * whichever of its two forms is cheaper (free weights or the paper's Eq. 1), and with its
 * activations chosen by rate; a unit keeps its shared times only if its channels' savings
 * pay for them.
 */
#include "model_prune.h"

#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "sisr.h"

/* Choosing atoms by rate: an activation of channel c stays only if the residual bits it saves
 * exceed its own (backward elimination, weakest first, with the predictor of the full model
 * held fixed).  x: the channel, y and d: scratch. */
static int rate_select(const clip_channel *ch, const double *x, size_t n, scratch *s, int64_t *r,
                       block_model *m, const sparse_dict *dict, int c, double *y, double *d,
                       double *work)
{
    size_t na = m->natoms[c];
    sparse_atom *all = m->atoms[c], *trial = malloc((na ? na : 1) * sizeof *trial);
    size_t *order = malloc((na ? na : 1) * sizeof *order);
    unsigned char *alive = malloc(na ? na : 1);
    if (!trial || !order || !alive) { free(trial); free(order); free(alive); return SISR_E_NOMEM; }
    for (size_t k = 0; k < na; k++) { order[k] = k; alive[k] = 1; }
    /* weakest first (total weight; insertion sort: na is small) */
    for (size_t i = 1; i < na; i++)
        for (size_t j = i; j > 0; j--) {
            double wa = 0, wb = 0;
            for (int q = 0; q < all[order[j]].nb; q++) wa += all[order[j]].w[q];
            for (int q = 0; q < all[order[j - 1]].nb; q++) wb += all[order[j - 1]].w[q];
            if (wa >= wb) break;
            size_t t = order[j]; order[j] = order[j - 1]; order[j - 1] = t;
        }
    sisri_model_reconstruct(m, dict, c, n, y, work);
    for (size_t t = 0; t < n; t++) d[t] = x[t] - y[t];
    uint64_t full_bits;
    int mode = sisri_best_mode(ch, d, n, s, r, &full_bits);
    double base = sisri_lossy_mode_bits(ch, mode, d, n, s, r) + sisri_model_channel_bits(m, c, dict);
    for (size_t i = 0; i < na; i++) {
        alive[order[i]] = 0;
        size_t k = 0;
        for (size_t j = 0; j < na; j++)
            if (alive[j]) trial[k++] = all[j];
        m->atoms[c] = trial;
        m->natoms[c] = k;
        sisri_model_reconstruct(m, dict, c, n, y, work);
        for (size_t t = 0; t < n; t++) d[t] = x[t] - y[t];
        double cost = sisri_lossy_mode_bits(ch, mode, d, n, s, r) + (k ? sisri_model_channel_bits(m, c, dict) : 0);
        if (cost < base) base = cost;
        else alive[order[i]] = 1;
    }
    size_t k = 0;
    for (size_t j = 0; j < na; j++)
        if (alive[j]) all[k++] = all[j];
    m->atoms[c] = all;
    m->natoms[c] = k;
    free(trial);
    free(order);
    free(alive);
    return SISR_OK;
}

/* Exchanges channel c's free-form activations with its Eq. 1 alternative. */
static void swap_forms(block_model *m, int c)
{
    sparse_atom *a = m->atoms[c];
    size_t na = m->natoms[c];
    m->atoms[c] = m->alt_atoms[c];
    m->natoms[c] = m->alt_natoms[c];
    m->alt_atoms[c] = a;
    m->alt_natoms[c] = na;
    m->form[c] ^= 1;
}

/* The model's values y (channel-major C x n) of the channels that keep it.  Unless `force`,
 * a channel keeps its activations only if model + residual is estimated cheaper than the
 * residual alone, and a unit keeps its times only if its channels' savings pay for them. */
int sisri_prune_model(const clip_desc *clip, const double *cont, size_t n, scratch *s,
                       block_model *m, const sparse_dict *dict, const model_params *mp, int force,
                       double *y)
{
    int C = clip->nchannels;
    double *x = malloc((n ? n : 1) * sizeof *x), *d = malloc((n ? n : 1) * sizeof *d);
    double *work = malloc(sisri_model_work_size(m, n) * sizeof *work);
    int64_t *r = malloc((n ? n : 1) * sizeof *r);
    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    int rc = SISR_E_NOMEM;
    if (!x || !d || !work || !r || !unit_ch || !unit_size) goto done;
    int nu = sisri_branch_units(clip, unit_ch, unit_size);
    for (int u = 0; u < nu; u++) {
        double saving = 0, tbits = 0;
        int kept = 0;
        for (int j = 0; j < unit_size[u]; j++) {
            int c = unit_ch[3 * u + j];
            double *yc = y + (size_t)c * n;
            if (!m->natoms[c]) { memset(yc, 0, n * sizeof *yc); continue; }
            if (tbits == 0) tbits = sisri_model_times_bits(m->atoms[c], m->natoms[c]);
            sisri_model_reconstruct(m, dict, c, n, yc, work);
            for (size_t t = 0; t < n; t++) {
                x[t] = cont[t * (size_t)C + (size_t)c];
                d[t] = x[t] - yc[t];
            }
            double pbits = sisri_lossy_channel_bits(&clip->ch[c], x, n, s, r);
            double sv = pbits - sisri_lossy_channel_bits(&clip->ch[c], d, n, s, r) -
                        sisri_model_channel_bits(m, c, dict);
            if (m->alt_atoms && m->alt_natoms[c]) {
                /* the Eq. 1 form instead, if it is estimated cheaper */
                swap_forms(m, c);
                sisri_model_reconstruct(m, dict, c, n, d, work);
                for (size_t t = 0; t < n; t++) d[t] = x[t] - d[t];
                double sv1 = pbits - sisri_lossy_channel_bits(&clip->ch[c], d, n, s, r) -
                             sisri_model_channel_bits(m, c, dict);
                if (sv1 > sv) {
                    sv = sv1;
                    sisri_model_reconstruct(m, dict, c, n, yc, work);
                } else {
                    swap_forms(m, c);
                }
            }
            if (mp->rate && m->natoms[c]) {
                rc = rate_select(&clip->ch[c], x, n, s, r, m, dict, c, yc, d, work);
                if (rc) goto done;
                sisri_model_reconstruct(m, dict, c, n, yc, work);
                for (size_t t = 0; t < n; t++) d[t] = x[t] - yc[t];
                sv = pbits - sisri_lossy_channel_bits(&clip->ch[c], d, n, s, r) -
                     (m->natoms[c] ? sisri_model_channel_bits(m, c, dict) : 0);
                rc = SISR_E_NOMEM;
            }
            if ((force || sv > 0) && m->natoms[c]) {
                saving += sv;
                kept++;
            } else {
                m->natoms[c] = 0;
                memset(yc, 0, n * sizeof *yc);
            }
        }
        if (!force && kept && saving <= tbits)
            for (int j = 0; j < unit_size[u]; j++) {
                int c = unit_ch[3 * u + j];
                m->natoms[c] = 0;
                memset(y + (size_t)c * n, 0, n * sizeof *y);
            }
    }
    /* channels outside rotation units never carry the model */
    for (int c = 0; c < C; c++)
        if (!BVH_IS_ROT(clip->ch[c].kind)) {
            m->natoms[c] = 0;
            memset(y + (size_t)c * n, 0, n * sizeof *y);
        }
    rc = SISR_OK;
done:
    free(x); free(d); free(work); free(r); free(unit_ch); free(unit_size);
    return rc;
}

