/*
 * train.c - sisr_train_dictionary (sisr.h): learning a dictionary for the sparse model
 * from BVH files.  Encoder only.
 *
 * Every clip is read whole, its rotation channels unwrapped (360-degree jumps removed, as the
 * encoder's branch tracking does), speed-normalised exactly as the encoder does it for a
 * block (segment.h for the action instances, sisri_model_line for the normalised time line), and
 * each joint with rotation channels becomes one signal group (its channels share activation
 * times, sparse_learn.h).  Joints that hardly move (RMS below 0.5 degrees on the line) are
 * left out: they would only teach the dictionary noise.  With max_samples, a clip longer than
 * that on the normalised line contributes its central max_samples samples, which keeps the
 * training time bounded on long clips and archives.  Then sisri_sparse_learn alternates coherent
 * batch OMP and the Split Bregman basis update with the paper's mu1, mu2, lambda.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "dict_write.h"
#include "dict.h"
#include "model_enc.h"
#include "segment.h"
#include "sisr.h"
#include "sparse_learn.h"

void sisr_train_defaults(sisr_train_params *p)
{
    p->n_basis = 15;
    p->len = 32;
    p->K = 1;
    p->iterations = 12;
    p->inst_len = 32;
    p->rho = 0.5;
    p->max_samples = 2048;
    p->seed = 1;
    p->threads = 1;
}

typedef struct {
    sparse_group *g;
    double **sig;
    size_t ng, cap;
} groups;

static int groups_add(groups *G, double *s, size_t m, size_t n)
{
    if (G->ng == G->cap) {
        size_t cap = G->cap ? 2 * G->cap : 64;
        sparse_group *g = realloc(G->g, cap * sizeof *g);
        if (!g) return SISR_E_NOMEM;
        G->g = g;
        double **sg = realloc(G->sig, cap * sizeof *sg);
        if (!sg) return SISR_E_NOMEM;
        G->sig = sg;
        G->cap = cap;
    }
    G->g[G->ng].s = s;
    G->g[G->ng].m = m;
    G->g[G->ng].n = n;
    G->sig[G->ng++] = s;
    return SISR_OK;
}

/* Reads a whole clip: header and n x C values. */
static int read_clip(const char *path, bvh_header *h, double **v, size_t *n, char *err, size_t errlen)
{
    sisr_motion m;
    int rc = sisr_motion_read_path(path, &m, err, errlen);
    if (rc) return rc;
    *h = m.skel;
    *v = m.values;
    *n = (size_t)m.frames;
    return SISR_OK;
}

/* The groups of one clip on the normalised line. */
static int clip_groups(const char *path, const sisr_train_params *tp, groups *G,
                       size_t *samples, char *err, size_t errlen)
{
    bvh_header h;
    memset(&h, 0, sizeof h);
    double *v = NULL;
    size_t n = 0;
    int rc = read_clip(path, &h, &v, &n, err, errlen);
    if (rc) { sisri_bvh_header_free(&h); return rc; }
    size_t C = (size_t)h.nchannels;
    model_params mp;
    sisri_model_params_default(&mp);
    mp.inst_len = tp->inst_len;
    seg_params sp;
    sisri_seg_params_default(&sp);
    sp.target_len = tp->inst_len;
    seg_result sr;
    memset(&sr, 0, sizeof sr);
    model_segments seg = {NULL, 0, 0};
    block_model line;
    memset(&line, 0, sizeof line);
    double *u = malloc((n ? n : 1) * sizeof *u);
    rc = u ? SISR_OK : SISR_E_NOMEM;
    if (rc == SISR_OK && n >= 16 && sisri_seg_analyze_bvh(&h, v, n, &sp, &sr) == SISR_OK) {
        seg.cuts = sr.cuts;
        seg.ncuts = sr.ncuts;
        seg.avg_len = sr.avg_len;
    }
    if (rc == SISR_OK && n >= 16) rc = sisri_model_line(&mp, &seg, n, 0, &line);
    for (int j = 0; rc == SISR_OK && n >= 16 && j < h.nnodes; j++) {
        const bvh_node *nd = &h.nodes[j];
        int rot[3], nr = 0;
        for (int k = 0; k < nd->nch && nr < 3; k++)
            if (BVH_IS_ROT(nd->ch[k])) rot[nr++] = nd->first_channel + k;
        if (nr == 0) continue;
        size_t M = line.M, off = 0, keep = M;
        if (tp->max_samples && M > tp->max_samples) {
            keep = (size_t)tp->max_samples;
            off = (M - keep) / 2;
        }
        double *S = malloc((size_t)nr * M * sizeof *S);
        if (!S) { rc = SISR_E_NOMEM; break; }
        double energy = 0;
        for (int k = 0; k < nr; k++) {
            /* unwrap: 360-degree jumps between frames removed */
            double shift = 0;
            for (size_t t = 0; t < n; t++) {
                double x = v[t * C + (size_t)rot[k]] + shift;
                if (t > 0) {
                    while (x - u[t - 1] > 180) { x -= 360; shift -= 360; }
                    while (x - u[t - 1] < -180) { x += 360; shift += 360; }
                }
                u[t] = x;
            }
            sisri_model_line_signal(&line, u, 1, S + (size_t)k * M);
            if (off) memmove(S + (size_t)k * keep, S + (size_t)k * M + off, keep * sizeof *S);
            for (size_t t = 0; t < keep; t++) energy += S[(size_t)k * keep + t] * S[(size_t)k * keep + t];
        }
        if (energy / (double)(keep * (size_t)nr) < 0.25) { free(S); continue; }
        rc = groups_add(G, S, (size_t)nr, keep);
        if (rc) { free(S); break; }
        *samples += keep * (size_t)nr;
    }
    if (rc == SISR_E_NOMEM) snprintf(err, errlen, "out of memory");
    sisri_block_model_free(&line);
    sisri_seg_result_free(&sr);
    free(u);
    free(v);
    sisri_bvh_header_free(&h);
    return rc;
}

typedef struct {
    sisr_message_fn msg;
    void *opaque;
} report_ctx;

static int report(void *ctx, const sparse_learn_report *r)
{
    report_ctx *rc = ctx;
    if (rc->msg) {
        char line[160];
        snprintf(line, sizeof line, "train: iteration %d: Eq. 4 objective %.6g (fidelity %.6g)",
                 r->iter + 1, r->after_normalise.total, r->after_normalise.fidelity);
        rc->msg(rc->opaque, 2, line);
    }
    return 0;
}

int sisr_train_dictionary(const char *const *files, size_t nfiles, const sisr_train_params *tp,
                          const char *about, sisr_message_fn msg, void *opaque,
                          unsigned char **out, size_t *out_len, char *err, size_t errlen)
{
    char dummy[8];
    if (!err) { err = dummy; errlen = sizeof dummy; }
    err[0] = 0;
    *out = NULL;
    *out_len = 0;
    if (tp->n_basis < 1 || tp->n_basis > SISD_MAX_BASES || tp->len < 4 || tp->len > SISD_MAX_LEN ||
        tp->K < 1 || tp->K > SPARSE_MAX_K || tp->iterations < 1 || !(tp->inst_len >= 2) ||
        !(tp->rho > 0)) {
        snprintf(err, errlen, "invalid training parameters");
        return SISR_E_PARAM;
    }
    groups G = {0};
    size_t samples = 0, budget = 0;
    int rc = SISR_OK;
    for (size_t i = 0; i < nfiles && rc == SISR_OK; i++) rc = clip_groups(files[i], tp, &G, &samples, err, errlen);
    if (rc == SISR_OK && G.ng == 0) {
        snprintf(err, errlen, "no moving rotation channels to learn from");
        rc = SISR_E_PARAM;
    }
    sparse_dict d = {0, 0, NULL};
    if (rc == SISR_OK) {
        for (size_t g = 0; g < G.ng; g++) budget += G.g[g].n;
        sparse_learn_params lp;
        sisri_sparse_learn_defaults(&lp);
        lp.n_basis = tp->n_basis;
        lp.len = tp->len;
        lp.K = tp->K;
        lp.iterations = tp->iterations;
        lp.seed = tp->seed;
        lp.target_rms = 0.05;
        lp.threads = tp->threads == 0 ? sisr_cores() : tp->threads;
        /* the activation budget of a group, as the encoder's (sisri_model_fit): rho per L samples */
        lp.max_atoms = (size_t)ceil(tp->rho * (double)(budget / G.ng) / (double)tp->len) + 1;
        if (msg) {
            char line[200];
            snprintf(line, sizeof line, "train: %zu files, %zu joint groups, %zu samples at the normalised rate; N %d, L %d, K %d, %d iterations",
                     nfiles, G.ng, samples, tp->n_basis, tp->len, tp->K, tp->iterations);
            msg(opaque, 2, line);
        }
        report_ctx ctx = {msg, opaque};
        rc = sparse_learn_omp(G.g, G.ng, &lp, report, &ctx, &d, NULL, NULL);
        if (rc) snprintf(err, errlen, "learning failed (%s)", sisr_error_name(rc));
    }
    if (rc == SISR_OK) {
        sisr_buf b = {0};
        rc = sisri_dict_serialise(&d, about, &b, NULL);
        if (rc == SISR_OK) {
            *out = b.data;
            *out_len = b.len;
        } else {
            sisr_buf_free(&b);
            snprintf(err, errlen, "out of memory");
        }
    }
    free(d.b);
    for (size_t g = 0; g < G.ng; g++) free(G.sig[g]);
    free(G.g);
    free(G.sig);
    return rc;
}
