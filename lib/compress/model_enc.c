/* model_enc.c - sisri_model_fit and the writer of the model syntax (model_enc.h, SPEC.md 6.8). */
#include "model_enc.h"
#include "intcode_enc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "resample.h"
#include "sisr.h"
#include "sparse_omp.h"

void sisri_model_params_default(model_params *p)
{
    p->K = 1;
    p->rho = 0.5;
    p->target_rms = 0.05;
    p->wexp = 2;
    p->speed = MODEL_SPEED_GLOBAL;
    p->inst_len = 32;
    p->smooth = 2;
    p->form = MODEL_FORM_BOTH;
    p->rate = 1;
    p->shared = 1;
}

/* ------------------------------------------------------------------ syntax */

/* The union of the activation times of the unit's channels, increasing; returns the count. */
static size_t unit_times(const block_model *m, const int *ch, int nch, int32_t *out)
{
    size_t k = 0;
    size_t pos[3] = {0, 0, 0};
    for (;;) {
        int64_t best = INT64_MAX;
        for (int j = 0; j < nch; j++)
            if (pos[j] < m->natoms[ch[j]] && m->atoms[ch[j]][pos[j]].t < best)
                best = m->atoms[ch[j]][pos[j]].t;
        if (best == INT64_MAX) return k;
        out[k++] = (int32_t)best;
        for (int j = 0; j < nch; j++)
            while (pos[j] < m->natoms[ch[j]] && m->atoms[ch[j]][pos[j]].t == best) pos[j]++;
    }
}

void sisri_model_encode(rc_enc *e, block_models *md, const clip_desc *clip, const sparse_dict *dict,
                  const block_model *m)
{
    int C = clip->nchannels, L = dict->len;
    sisri_ic_encode(e, &md->mseg, m->nseg - 1);
    for (int k = 0; k + 1 < m->nseg; k++) sisri_ic_encode(e, &md->mseg, (int64_t)m->seg_frames[k] - 1);
    for (int k = 0; k < m->nseg; k++) sisri_ic_encode(e, &md->mseg, (int64_t)m->seg_samples[k] - 1);
    sisri_ic_encode(e, &md->mseg, m->smooth);
    sisri_ic_encode(e, &md->mseg, m->wexp);
    double inv = ldexp(1.0, m->wexp);
    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    int32_t *times = malloc((m->M + (size_t)L) * sizeof *times);
    if (!unit_ch || !unit_size || !times) {
        e->oom = 1;
        goto done;
    }
    int nu = sisri_branch_units(clip, unit_ch, unit_size);
    for (int u = 0; u < nu; u++) {
        const int *ch = unit_ch + 3 * u;
        size_t T = unit_times(m, ch, unit_size[u], times);
        sisri_ic_encode(e, &md->mcount, (int64_t)T);
        if (T == 0) continue;
        sisri_ic_encode(e, &md->mtime, (int64_t)times[0] + (L - 1));
        for (size_t k = 1; k < T; k++) sisri_ic_encode(e, &md->mtime, (int64_t)times[k] - times[k - 1] - 1);
        for (int j = 0; j < unit_size[u]; j++) {
            int c = ch[j];
            sisri_rc_enc_bit(e, &md->muse[0], m->natoms[c] > 0);
            if (!m->natoms[c]) continue;
            sisri_rc_enc_bit(e, &md->mform[0], m->form[c]);
            size_t p = 0;
            if (m->form[c]) {
                int nb = m->tpl_nb[c];
                sisri_rc_enc_tree(e, md->mnb, 3, (unsigned)nb);
                for (int q = 0; q < nb; q++) {
                    sisri_rc_enc_tree(e, md->mid, 6, m->tpl_id[c][q]);
                    sisri_ic_encode(e, &md->mw, (int64_t)m->tpl_c[c][q] - 1);
                }
                /* strength: the first weight over its template weight, in steps */
                for (size_t k = 0; k < T; k++) {
                    const sparse_atom *a = p < m->natoms[c] && m->atoms[c][p].t == times[k] ? &m->atoms[c][p++] : NULL;
                    sisri_ic_encode(e, &md->mstr, a ? (int64_t)llround(a->w[0] * inv / m->tpl_c[c][0]) : 0);
                }
                continue;
            }
            for (size_t k = 0; k < T; k++) {
                const sparse_atom *a = p < m->natoms[c] && m->atoms[c][p].t == times[k] ? &m->atoms[c][p++] : NULL;
                sisri_rc_enc_tree(e, md->mnb, 3, a ? a->nb : 0);
                if (!a) continue;
                for (int q = 0; q < a->nb; q++) {
                    sisri_rc_enc_tree(e, md->mid, 6, a->basis[q]);
                    sisri_ic_encode(e, &md->mw, (int64_t)llround(a->w[q] * inv) - 1);
                }
            }
        }
    }
done:
    free(unit_ch);
    free(unit_size);
    free(times);
}

/* ------------------------------------------------------------------ cost estimates */

/* About what intcode spends on v >= 0 once its models have adapted: the zero flag, a few
 * bits of the length tree, and the raw bits below the leading one. */
static double ic_bits(uint64_t v)
{
    return v == 0 ? 1.0 : 2.5 + 1.0 * ic_bitlen(v);
}

double sisri_model_times_bits(const sparse_atom *a, size_t na)
{
    double b = 4;
    for (size_t k = 0; k < na; k++) b += ic_bits(k ? (uint64_t)(a[k].t - a[k - 1].t - 1) : 64);
    return b;
}

double sisri_model_channel_bits(const block_model *m, int c, const sparse_dict *dict)
{
    double idb = log2((double)dict->n) * 0.8 + 0.5, b = 2;
    double inv = ldexp(1.0, m->wexp);
    if (m->form[c]) {
        for (int q = 0; q < m->tpl_nb[c]; q++) b += idb + ic_bits(m->tpl_c[c][q] - 1);
        for (size_t k = 0; k < m->natoms[c]; k++)
            b += ic_bits((uint64_t)llround(m->atoms[c][k].w[0] * inv / m->tpl_c[c][0]));
        return b + 1;
    }
    for (size_t k = 0; k < m->natoms[c]; k++) {
        const sparse_atom *a = &m->atoms[c][k];
        b += 1.0;
        for (int q = 0; q < a->nb; q++) b += idb + ic_bits((uint64_t)llround(a->w[q] * inv) - 1);
    }
    return b;
}

/* ------------------------------------------------------------------ fitting */


int sisri_model_line(const model_params *p, const model_segments *seg, size_t n, int nchannels,
               block_model *m)
{
    if (p->K < 1 || p->K > MODEL_MAX_NB || !(p->inst_len >= 2) || n == 0) return SISR_E_PARAM;
    int nseg = seg && seg->ncuts > 0 && seg->ncuts < MODEL_MAX_SEGS ? seg->ncuts + 1 : 1;
    int rc = sisri_block_model_alloc(m, nchannels, nseg);
    if (rc) return rc;
    size_t prev = 0;
    for (int k = 0; k < nseg; k++) {
        size_t end = k + 1 < nseg ? (size_t)seg->cuts[k] : n;
        if (end <= prev || end > n) { sisri_block_model_free(m); return SISR_E_PARAM; }
        m->seg_frames[k] = (uint32_t)(end - prev);
        prev = end;
    }
    double avg = seg && seg->avg_len > 0 ? seg->avg_len : (double)n;
    double factor = p->inst_len / avg;
    m->M = 0;
    for (int k = 0; k < nseg; k++) {
        size_t nk = m->seg_frames[k];
        size_t mk = sisri_resample_len(nk, factor);
        if (p->speed == MODEL_SPEED_INSTANCE && k > 0 && k + 1 < nseg) mk = (size_t)llround(p->inst_len);
        if (mk < 1) mk = 1;
        if (mk > 2 * nk + 2) mk = 2 * nk + 2;
        m->seg_samples[k] = (uint32_t)mk;
        m->M += mk;
    }
    m->smooth = nseg > 1 ? p->smooth : 0;
    m->wexp = p->wexp;
    return SISR_OK;
}

void sisri_model_line_signal(const block_model *m, const double *x, size_t stride, double *out)
{
    size_t n = 0;
    for (int k = 0; k < m->nseg; k++) n += m->seg_frames[k];
    double mean = 0;
    for (size_t t = 0; t < n; t++) mean += x[t * stride];
    mean /= (double)n;
    size_t off = 0, foff = 0;
    for (int k = 0; k < m->nseg; k++) {
        sisri_resample_cubic(x + foff * stride, m->seg_frames[k], stride, out + off, m->seg_samples[k], 1);
        off += m->seg_samples[k];
        foff += m->seg_frames[k];
    }
    for (size_t t = 0; t < m->M; t++) out[t] -= mean;
}

/* The paper's Eq. 1 form of channel c: its fixed combination is the bases of its strongest
 * free-form activation, weights relative to the largest (in eighths; K = 1: just the basis);
 * the strengths are then fitted by OMP with that one compound basis.  Fills
 * m->alt_atoms[c] (weights (s * tpl_c) * 2^-wexp, as the decoder forms them) and the
 * template (tpl_*), leaving m->form[c] = 0 until the block encoder chooses. */
static int fit_eq1(const model_params *p, const sparse_dict *dict, const double *s, size_t M,
                   const sparse_omp_params *op, int c, block_model *m)
{
    const sparse_atom *best = NULL;
    double bw = -1;
    for (size_t k = 0; k < m->natoms[c]; k++) {
        double w = 0;
        for (int q = 0; q < m->atoms[c][k].nb; q++) w += m->atoms[c][k].w[q];
        if (w > bw) { bw = w; best = &m->atoms[c][k]; }
    }
    if (!best) return SISR_OK;
    int nb = best->nb, L = dict->len;
    double wmax = 0;
    for (int q = 0; q < nb; q++) wmax = fmax(wmax, best->w[q]);
    m->tpl_nb[c] = (uint8_t)nb;
    for (int q = 0; q < nb; q++) {
        m->tpl_id[c][q] = best->basis[q];
        long cq = nb == 1 ? 1 : lround(8.0 * best->w[q] / wmax);
        m->tpl_c[c][q] = (uint32_t)(cq < 1 ? 1 : cq);
    }
    double *u = calloc((size_t)L, sizeof *u);
    if (!u) return SISR_E_NOMEM;
    for (int q = 0; q < nb; q++)
        for (int t = 0; t < L; t++) u[t] += (double)m->tpl_c[c][q] * dict->b[(size_t)m->tpl_id[c][q] * (size_t)L + (size_t)t];
    sparse_dict one = {1, L, u};
    sparse_omp_params o1 = *op;
    o1.K = 1;
    sparse_atom *a = NULL;
    size_t na = 0;
    int rc = sisri_sparse_omp_batch(&one, s, 1, M, &o1, &a, &na, NULL);
    free(u);
    if (rc) return rc;
    double wstep = ldexp(1.0, -p->wexp);
    size_t w = 0;
    for (size_t k = 0; k < na; k++) {
        double sq = (double)llround(a[k].w[0] / wstep);
        if (sq < 1) continue;
        sparse_atom x;
        memset(&x, 0, sizeof x);
        x.t = a[k].t;
        x.nb = (uint8_t)nb;
        for (int q = 0; q < nb; q++) {
            x.basis[q] = m->tpl_id[c][q];
            x.w[q] = (sq * (double)m->tpl_c[c][q]) * wstep;
        }
        a[w++] = x;
    }
    m->alt_atoms[c] = a;
    m->alt_natoms[c] = w;
    return SISR_OK;
}

int sisri_model_fit(const model_params *p, const sparse_dict *dict, const clip_desc *clip,
              const double *cont, size_t n, const model_segments *seg, block_model *m)
{
    int C = clip->nchannels, L = dict->len;
    int rc = sisri_model_line(p, seg, n, C, m);
    if (rc) return rc;
    m->alt_atoms = calloc((size_t)(C ? C : 1), sizeof *m->alt_atoms);
    m->alt_natoms = calloc((size_t)(C ? C : 1), sizeof *m->alt_natoms);
    if (!m->alt_atoms || !m->alt_natoms) { sisri_block_model_free(m); return SISR_E_NOMEM; }
    if (n < 16 || m->M < (size_t)L / 2) return SISR_OK; /* too short: no activations */

    double wstep = ldexp(1.0, -p->wexp);
    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    double *S = malloc(3 * m->M * sizeof *S);
    rc = SISR_E_NOMEM;
    if (!unit_ch || !unit_size || !S) goto done;
    int nu = sisri_branch_units(clip, unit_ch, unit_size);
    sparse_omp_params op = {p->K, 0, p->target_rms, 0};
    op.max_atoms = (size_t)ceil(p->rho * (double)m->M / (double)L);
    if (op.max_atoms < 1) op.max_atoms = 1;
    for (int u = 0; u < nu; u++) {
        int ns = unit_size[u];
        const int *ch = unit_ch + 3 * u;
        /* the channels on the normalised line, their block means removed (the residual coder
         * carries the mean for free; the non-negative model need not) */
        for (int j = 0; j < ns; j++)
            sisri_model_line_signal(m, cont + ch[j], (size_t)C, S + (size_t)j * m->M);
        sparse_atom *atoms[3] = {NULL, NULL, NULL};
        size_t na[3] = {0, 0, 0};
        if (p->shared) {
            rc = sisri_sparse_omp_batch(dict, S, (size_t)ns, m->M, &op, atoms, na, NULL);
        } else {
            rc = SISR_OK;
            for (int j = 0; j < ns && rc == SISR_OK; j++)
                rc = sisri_sparse_omp_batch(dict, S + (size_t)j * m->M, 1, m->M, &op, &atoms[j], &na[j], NULL);
        }
        if (rc) {
            for (int j = 0; j < ns; j++) free(atoms[j]);
            goto done;
        }
        for (int j = 0; j < ns; j++) {
            /* quantise; an atom whose weights all round to zero disappears */
            size_t w = 0;
            for (size_t k = 0; k < na[j]; k++) {
                sparse_atom a = atoms[j][k];
                int nb = 0;
                for (int q = 0; q < a.nb; q++) {
                    double qw = (double)llround(a.w[q] / wstep);
                    if (qw < 1) continue;
                    a.basis[nb] = a.basis[q];
                    a.w[nb++] = qw * wstep;
                }
                a.nb = (uint8_t)nb;
                if (nb && (w == 0 || atoms[j][w - 1].t != a.t)) atoms[j][w++] = a;
            }
            m->atoms[ch[j]] = atoms[j];
            m->natoms[ch[j]] = w;
            if (p->form != MODEL_FORM_FREE && w > 0) {
                rc = fit_eq1(p, dict, S + (size_t)j * m->M, m->M, &op, ch[j], m);
                if (rc) goto done;
            }
        }
    }
    if (p->form == MODEL_FORM_EQ1) /* the Eq. 1 form only: it replaces the free one */
        for (int c = 0; c < C; c++) {
            free(m->atoms[c]);
            m->atoms[c] = m->alt_atoms[c];
            m->natoms[c] = m->alt_natoms[c];
            m->alt_atoms[c] = NULL;
            m->alt_natoms[c] = 0;
            m->form[c] = m->natoms[c] > 0;
        }
    rc = SISR_OK;
done:
    free(unit_ch);
    free(unit_size);
    free(S);
    if (rc) sisri_block_model_free(m);
    return rc;
}
