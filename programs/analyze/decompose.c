/*
 * decompose.c - segments and their one-activation decomposition (decompose.h).
 */
#include "decompose.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"

void an_params_default(an_params *p)
{
    p->M = 32;
    p->K = 1;
    p->per_basis = 0;
    p->atoms = 1;
    sisr_x_seg_defaults(&p->seg);
}

int an_feature_len(const an_decomp *dc)
{
    return dc->nrot * dc->fpc;
}

void an_decomp_free(an_decomp *dc)
{
    if (!dc) return;
    for (int s = 0; s < dc->nsegs; s++) {
        free(dc->segs[s].time);
        free(dc->segs[s].w);
        free(dc->segs[s].S);
    }
    free(dc->segs);
    free(dc->joints);
    sisr_x_segments_free(&dc->seg);
    memset(dc, 0, sizeof *dc);
}

static int node_has_rot(const sisr_joint *nd)
{
    for (int c = 0; c < nd->nch; c++)
        if (SISR_IS_ROT(nd->ch[c])) return 1;
    return 0;
}

char *an_skeleton_key(const sisr_skeleton *h)
{
    size_t len = 1;
    for (int j = 0; j < h->nnodes; j++)
        if (!h->nodes[j].is_end_site) len += strlen(h->nodes[j].name) + 8;
    char *k = malloc(len), *p = k;
    if (!k) return NULL;
    for (int j = 0; j < h->nnodes; j++) {
        const sisr_joint *nd = &h->nodes[j];
        if (nd->is_end_site || !node_has_rot(nd)) continue;
        size_t nl = strlen(nd->name);
        memcpy(p, nd->name, nl);
        p += nl;
        *p++ = ':';
        for (int c = 0; c < nd->nch; c++)
            if (SISR_IS_ROT(nd->ch[c])) *p++ = (char)('X' + (nd->ch[c] - SISR_XROT));
        *p++ = ';';
    }
    *p = 0;
    return k;
}

/* Channel r of the clip, unwrapped: each value moved by a multiple of 360 degrees to within
 * 180 of the previous one (Euler angles wrap at +-180 in most exporters). */
static void unwrap_channel(const double *frames, size_t n, int nc, int ch, double *out)
{
    double shift = 0.0;
    for (size_t t = 0; t < n; t++) {
        double v = frames[t * (size_t)nc + (size_t)ch];
        if (t > 0) {
            double d = v + shift - out[t - 1];
            shift -= 360.0 * floor(d / 360.0 + 0.5);
        }
        out[t] = v + shift;
    }
}

/* The RMS over the M samples of the segment of basis b placed at t (the part of it inside
 * the segment): the activation's magnitude is its weight times this.  A weight alone is
 * not comparable: OMP may place a basis mostly outside the segment (t < 0 or t + len > M)
 * and fit a trend with its visible tail, at a weight many times the signal's amplitude. */
static double visible_rms(const sisr_x_bases *d, int b, int t, int M)
{
    double e = 0.0;
    for (int i = t < 0 ? 0 : t; i < M && i - t < d->len; i++) {
        double v = d->b[(size_t)b * (size_t)d->len + (size_t)(i - t)];
        e += v * v;
    }
    return sqrt(e / (double)M);
}

/* Where basis b's energy is: sum_i i b_i^2 / sum_i b_i^2, in samples from its start. */
static double basis_centroid(const sisr_x_bases *d, int b)
{
    double m = 0.0, e = 0.0;
    for (int i = 0; i < d->len; i++) {
        double v = d->b[(size_t)b * (size_t)d->len + (size_t)i];
        m += (double)i * v * v;
        e += v * v;
    }
    return e > 0.0 ? m / e : 0.0;
}

/* Decomposes joint j of one segment: sg->S holds the normalised signals. */
static int fit_joint(const sisr_x_bases *d, const an_params *p, const an_decomp *dc, int j,
                     an_segment *sg, double *resid)
{
    const an_joint *jt = &dc->joints[j];
    const int M = dc->M, nb = dc->fpc;
    const double *S = sg->S + (size_t)jt->first_rot * (size_t)M;
    sisr_x_omp_params op = {p->K, (size_t)p->atoms, 0.0, 0.0};
    sisr_x_atom *atoms[3] = {NULL, NULL, NULL};
    size_t na[3] = {0, 0, 0};
    int rc = sisr_x_sparse_code(d, S, (size_t)jt->nch, (size_t)M, &op, atoms, na, resid);
    if (rc != SISR_OK) return rc;
    /* the strongest activation: the time with the largest sum of weights over the channels */
    double best_w = 0.0;
    int best_t = 0, have = 0;
    for (int k = 0; k < jt->nch; k++)
        for (size_t a = 0; a < na[k]; a++) {
            double sum = 0.0;
            for (int k2 = 0; k2 < jt->nch; k2++)
                for (size_t a2 = 0; a2 < na[k2]; a2++)
                    if (atoms[k2][a2].t == atoms[k][a].t)
                        for (int q = 0; q < atoms[k2][a2].nb; q++) sum += atoms[k2][a2].w[q];
            if (sum > best_w) {
                best_w = sum;
                best_t = atoms[k][a].t;
                have = 1;
            }
        }
    /* the activation's time: where its bases put their energy (the weighted centroid of
     * b^2 over the channels' bases at best_t), not where they start: bases differ in where
     * their movement is, and a joint may pick another basis from one segment to the next */
    double tc = 0.0, wsum = 0.0;
    for (int k = 0; k < jt->nch; k++)
        for (size_t a = 0; a < na[k]; a++)
            if (atoms[k][a].t == best_t)
                for (int q = 0; q < atoms[k][a].nb; q++) {
                    tc += atoms[k][a].w[q] * ((double)best_t + basis_centroid(d, atoms[k][a].basis[q]));
                    wsum += atoms[k][a].w[q];
                }
    int len = sg->end - sg->start;
    sg->time[j] = have && wsum > 0.0 ? (double)sg->start + tc / wsum * (M > 1 ? (double)(len - 1) / (double)(M - 1) : 0.0)
                                     : NAN;
    for (int k = 0; k < jt->nch; k++) {
        double *w = sg->w + (size_t)(jt->first_rot + k) * (size_t)nb;
        for (size_t a = 0; a < na[k]; a++) {
            if (p->atoms > 1 && atoms[k][a].t != best_t) continue; /* the strongest only */
            for (int q = 0; q < atoms[k][a].nb; q++)
                w[dc->fpc > 1 ? atoms[k][a].basis[q] : 0] +=
                    atoms[k][a].w[q] * visible_rms(d, atoms[k][a].basis[q], atoms[k][a].t, M);
        }
        free(atoms[k]);
    }
    if (jt->active) {
        for (size_t i = 0; i < (size_t)jt->nch * (size_t)M; i++) {
            sg->res2 += resid[i] * resid[i];
            sg->sig2 += S[i] * S[i];
        }
        sg->nres += (size_t)jt->nch * (size_t)M;
    }
    return SISR_OK;
}

int an_decompose(const an_clip *c, const sisr_x_bases *d, const an_params *p, an_decomp *dc)
{
    memset(dc, 0, sizeof *dc);
    const sisr_skeleton *h = &c->h;
    if (p->M < 2 || p->K < 1 || p->K > SISR_X_MAX_K || p->atoms < 1 || !d || d->n < p->K)
        return SISR_E_PARAM;
    dc->M = p->M;
    dc->nbases = d->n;
    dc->fpc = p->per_basis ? d->n : 1;
    dc->frame_time = h->frame_time;
    dc->joints = calloc((size_t)h->nnodes + 1, sizeof *dc->joints);
    if (!dc->joints) return SISR_E_NOMEM;
    for (int j = 0; j < h->nnodes; j++) {
        const sisr_joint *nd = &h->nodes[j];
        if (!node_has_rot(nd)) continue;
        an_joint *jt = &dc->joints[dc->njoints++];
        jt->node = j;
        jt->first_rot = dc->nrot;
        jt->active = 1;
        for (int k = 0; k < nd->nch; k++)
            if (SISR_IS_ROT(nd->ch[k]) && jt->nch < 3) jt->ch[jt->nch++] = nd->first_channel + k;
        dc->nrot += jt->nch;
    }
    if (dc->nrot == 0) return SISR_E_PARAM;

    sisr_x_seg_params sp = p->seg;
    sp.keep_env = 1;
    int rc = sisr_x_segment(h, c->frames, c->n, &sp, &dc->seg);
    if (rc != SISR_OK) return rc;
    if (dc->seg.active)
        for (int j = 0; j < dc->njoints; j++) dc->joints[j].active = dc->seg.active[j];

    const size_t n = c->n, M = (size_t)p->M, nrot = (size_t)dc->nrot;
    double *U = malloc((nrot * n + 1) * sizeof *U);
    double *resid = malloc(3 * M * sizeof *resid);
    dc->segs = calloc((size_t)dc->seg.nsegs + 1, sizeof *dc->segs);
    rc = SISR_E_NOMEM;
    if (!U || !resid || !dc->segs) goto done;
    for (int j = 0; j < dc->njoints; j++)
        for (int k = 0; k < dc->joints[j].nch; k++)
            unwrap_channel(c->frames, n, h->nchannels, dc->joints[j].ch[k],
                           U + (size_t)(dc->joints[j].first_rot + k) * n);

    for (int s = 0; s < dc->seg.nsegs; s++) {
        an_segment *sg = &dc->segs[s];
        dc->nsegs++;
        sg->start = dc->seg.segs[s].start;
        sg->end = dc->seg.segs[s].end;
        sg->time = malloc((size_t)dc->njoints * sizeof *sg->time);
        sg->w = calloc(nrot * (size_t)dc->fpc, sizeof *sg->w);
        sg->S = malloc(nrot * M * sizeof *sg->S);
        if (!sg->time || !sg->w || !sg->S) goto done;
        size_t len = (size_t)(sg->end - sg->start);
        for (size_t r = 0; r < nrot; r++) {
            double *out = sg->S + r * M;
            sisr_x_resample_cubic(U + r * n + (size_t)sg->start, len, 1, out, M, 1);
            double mean = 0.0;
            for (size_t i = 0; i < M; i++) mean += out[i];
            mean /= (double)M;
            for (size_t i = 0; i < M; i++) out[i] -= mean;
        }
        for (int j = 0; j < dc->njoints; j++)
            if ((rc = fit_joint(d, p, dc, j, sg, resid)) != SISR_OK) goto done;
    }
    rc = SISR_OK;
done:
    free(U);
    free(resid);
    return rc;
}

int an_whole_segments(const an_decomp *dc, int *count)
{
    if (dc->nsegs >= 3) {
        *count = dc->nsegs - 2;
        return 1;
    }
    *count = dc->nsegs;
    return 0;
}

void an_fit_error(const an_decomp *dc, double *rms_deg, double *rel)
{
    double r2 = 0.0, s2 = 0.0;
    size_t nr = 0;
    for (int s = 0; s < dc->nsegs; s++) {
        r2 += dc->segs[s].res2;
        s2 += dc->segs[s].sig2;
        nr += dc->segs[s].nres;
    }
    *rms_deg = nr ? sqrt(r2 / (double)nr) : 0.0;
    *rel = s2 > 0.0 ? r2 / s2 : 0.0;
}

void an_clip_feature(const an_decomp *dc, double *out)
{
    int D = an_feature_len(dc), n, first = an_whole_segments(dc, &n);
    for (int k = 0; k < D; k++) out[k] = 0.0;
    for (int s = first; s < first + n; s++)
        for (int k = 0; k < D; k++) out[k] += dc->segs[s].w[k];
    if (n > 0)
        for (int k = 0; k < D; k++) out[k] /= n;
}
