/* model_enc.c - model_fit and the writer of the model syntax (model_enc.h, SPEC.md 6.8). */
#include "model_enc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "resample.h"
#include "sisr.h"
#include "sparse_omp.h"

void model_params_default(model_params *p)
{
    p->K = 1;
    p->rho = 0.5;
    p->target_rms = 0.05;
    p->wexp = 2;
    p->speed = MODEL_SPEED_GLOBAL;
    p->inst_len = 32;
    p->smooth = 2;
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

void model_encode(rc_enc *e, block_models *md, const clip_desc *clip, const sparse_dict *dict,
                  const block_model *m)
{
    int C = clip->nchannels, L = dict->len;
    ic_encode(e, &md->mseg, m->nseg - 1);
    for (int k = 0; k + 1 < m->nseg; k++) ic_encode(e, &md->mseg, (int64_t)m->seg_frames[k] - 1);
    for (int k = 0; k < m->nseg; k++) ic_encode(e, &md->mseg, (int64_t)m->seg_samples[k] - 1);
    ic_encode(e, &md->mseg, m->smooth);
    ic_encode(e, &md->mseg, m->wexp);
    double inv = ldexp(1.0, m->wexp);
    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    int32_t *times = malloc((m->M + (size_t)L) * sizeof *times);
    if (!unit_ch || !unit_size || !times) {
        e->oom = 1;
        goto done;
    }
    int nu = branch_units(clip, unit_ch, unit_size);
    for (int u = 0; u < nu; u++) {
        const int *ch = unit_ch + 3 * u;
        size_t T = unit_times(m, ch, unit_size[u], times);
        ic_encode(e, &md->mcount, (int64_t)T);
        if (T == 0) continue;
        ic_encode(e, &md->mtime, (int64_t)times[0] + (L - 1));
        for (size_t k = 1; k < T; k++) ic_encode(e, &md->mtime, (int64_t)times[k] - times[k - 1] - 1);
        for (int j = 0; j < unit_size[u]; j++) {
            int c = ch[j];
            rc_enc_bit(e, &md->muse[0], m->natoms[c] > 0);
            if (!m->natoms[c]) continue;
            size_t p = 0;
            for (size_t k = 0; k < T; k++) {
                const sparse_atom *a = p < m->natoms[c] && m->atoms[c][p].t == times[k] ? &m->atoms[c][p++] : NULL;
                rc_enc_tree(e, md->mnb, 3, a ? a->nb : 0);
                if (!a) continue;
                for (int q = 0; q < a->nb; q++) {
                    rc_enc_tree(e, md->mid, 6, a->basis[q]);
                    ic_encode(e, &md->mw, (int64_t)llround(a->w[q] * inv) - 1);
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

double model_times_bits(const sparse_atom *a, size_t na)
{
    double b = 4;
    for (size_t k = 0; k < na; k++) b += ic_bits(k ? (uint64_t)(a[k].t - a[k - 1].t - 1) : 64);
    return b;
}

double model_channel_bits(const block_model *m, int c, const sparse_dict *dict)
{
    double idb = log2((double)dict->n) * 0.8 + 0.5, b = 1;
    double inv = ldexp(1.0, m->wexp);
    for (size_t k = 0; k < m->natoms[c]; k++) {
        const sparse_atom *a = &m->atoms[c][k];
        b += 1.0;
        for (int q = 0; q < a->nb; q++) b += idb + ic_bits((uint64_t)llround(a->w[q] * inv) - 1);
    }
    return b;
}

/* ------------------------------------------------------------------ fitting */


int model_line(const model_params *p, const model_segments *seg, size_t n, int nchannels,
               block_model *m)
{
    if (p->K < 1 || p->K > MODEL_MAX_NB || !(p->inst_len >= 2) || n == 0) return SISR_E_PARAM;
    int nseg = seg && seg->ncuts > 0 && seg->ncuts < MODEL_MAX_SEGS ? seg->ncuts + 1 : 1;
    int rc = block_model_alloc(m, nchannels, nseg);
    if (rc) return rc;
    size_t prev = 0;
    for (int k = 0; k < nseg; k++) {
        size_t end = k + 1 < nseg ? (size_t)seg->cuts[k] : n;
        if (end <= prev || end > n) { block_model_free(m); return SISR_E_PARAM; }
        m->seg_frames[k] = (uint32_t)(end - prev);
        prev = end;
    }
    double avg = seg && seg->avg_len > 0 ? seg->avg_len : (double)n;
    double factor = p->inst_len / avg;
    m->M = 0;
    for (int k = 0; k < nseg; k++) {
        size_t nk = m->seg_frames[k];
        size_t mk = resample_len(nk, factor);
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

void model_line_signal(const block_model *m, const double *x, size_t stride, double *out)
{
    size_t n = 0;
    for (int k = 0; k < m->nseg; k++) n += m->seg_frames[k];
    double mean = 0;
    for (size_t t = 0; t < n; t++) mean += x[t * stride];
    mean /= (double)n;
    size_t off = 0, foff = 0;
    for (int k = 0; k < m->nseg; k++) {
        resample_cubic(x + foff * stride, m->seg_frames[k], stride, out + off, m->seg_samples[k], 1);
        off += m->seg_samples[k];
        foff += m->seg_frames[k];
    }
    for (size_t t = 0; t < m->M; t++) out[t] -= mean;
}

int model_fit(const model_params *p, const sparse_dict *dict, const clip_desc *clip,
              const double *cont, size_t n, const model_segments *seg, block_model *m)
{
    int C = clip->nchannels, L = dict->len;
    int rc = model_line(p, seg, n, C, m);
    if (rc) return rc;
    if (n < 16 || m->M < (size_t)L / 2) return SISR_OK; /* too short: no activations */

    double wstep = ldexp(1.0, -p->wexp);
    int *unit_ch = malloc(sizeof(int) * 3 * (size_t)(C ? C : 1));
    int *unit_size = malloc(sizeof(int) * (size_t)(C ? C : 1));
    double *S = malloc(3 * m->M * sizeof *S);
    rc = SISR_E_NOMEM;
    if (!unit_ch || !unit_size || !S) goto done;
    int nu = branch_units(clip, unit_ch, unit_size);
    sparse_omp_params op = {p->K, 0, p->target_rms, 0};
    op.max_atoms = (size_t)ceil(p->rho * (double)m->M / (double)L);
    if (op.max_atoms < 1) op.max_atoms = 1;
    for (int u = 0; u < nu; u++) {
        int ns = unit_size[u];
        const int *ch = unit_ch + 3 * u;
        /* the channels on the normalised line, their block means removed (the residual coder
         * carries the mean for free; the non-negative model need not) */
        for (int j = 0; j < ns; j++)
            model_line_signal(m, cont + ch[j], (size_t)C, S + (size_t)j * m->M);
        sparse_atom *atoms[3] = {NULL, NULL, NULL};
        size_t na[3] = {0, 0, 0};
        rc = sparse_omp_batch(dict, S, (size_t)ns, m->M, &op, atoms, na, NULL);
        if (rc) goto done;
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
        }
    }
    rc = SISR_OK;
done:
    free(unit_ch);
    free(unit_size);
    free(S);
    if (rc) block_model_free(m);
    return rc;
}
