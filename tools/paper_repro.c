/*
 * paper_repro.c - reproduce Table 1 (fitting error) and Table 2 (compression ratio) of Li,
 * Fermuller, Aloimonos and Ji, "Learning Shift-Invariant Sparse Representation of Actions"
 * (../shared/paper, sections 3 to 5) with the sparse model ALONE (no residual coding), on
 * BVH clips given on the command line.  `make experiments` builds it; bench/paper.sh runs it.
 *
 *   make experiments
 *   build/tools/paper_repro [options] -t TRAIN.bvh... -w WALK.bvh... -r RUN.bvh... > results.md
 *
 *   -t FILES   training clips (the dictionary is learned on them, then they are refitted)
 *   -w FILES   novel walking clips (fitted with the learned dictionary only; optional)
 *   -r FILES   novel running clips (optional)
 *   --rho X    activations per L model samples per joint, the main setting (default 1: the
 *              paper's "a joint movement that has 100 data samples can be described by only
 *              four coefficients", i.e. one activation of K = 4 bases per action instance)
 *   --sweep LIST  other rho values to fit with the same dictionary (default 0.25,0.5,2,4;
 *              "" for none)
 *   --wbits B  bits of a quantised weight (default 8)
 *   --skip K   leading frames not modelled (default 1: the cgspeed CMU files start with a
 *              T-pose reference frame)
 *   --max-frames F  use at most F frames of each TRAINING clip (0 = all; subsampling for time)
 *   -i ITERS   alternations of the learning (default 12, the paper's 10-15)
 *   --seed S   dictionary initialisation seed (default: sisri_sparse_learn_defaults's)
 *
 * Pipeline per clip (paper sections 3 to 5):
 *   1. BVH read (lib/bvh/bvh.h); every joint with rotation channels is one group (its 1..3
 *      rotation channels share activation times: the coherent batch OMP of 3.3.1).  Each
 *      rotation channel is unwrapped (a jump of more than 180 deg between frames is taken as
 *      a wrap), and its mean is removed (the weights are non-negative and the bases short:
 *      an offset is not something the model can represent; the mean is stored per channel
 *      and counted in the sizes).  Position channels are not modelled (the paper models
 *      joint angles) and not counted in the float32 original.
 *   2. Speed normalisation (section 4): sisri_seg_analyze_bvh gives the average action-instance
 *      length; factor = L / avg_len, m = sisri_resample_len(n, factor), Catmull-Rom resampling
 *      (sisri_resample_cubic) of every channel to m samples.
 *   3. Dictionary (sections 3.2-3.3.2, parameters of 5.1): sparse_learn_omp with
 *      sisri_sparse_learn_defaults (N 15, L 100, K 4, mu1 = mu2 = 1/2, lambda 1000, 12 alternations,
 *      fixed seed) on the training clips.  The solver has one activation budget per group,
 *      so every training signal is cut into windows of about W = 4 L model samples (the last
 *      window takes the remainder) and the budget is rho * (mean window length) / L.
 *      Joints whose channels are constant (fingers, eyes: nothing left after the mean) are
 *      left out of the learning (they would only cost time).
 *   4. Activations (Eq. 9): sisri_sparse_omp_batch per joint with K = 4, mu1 = 1/2 (as in the
 *      learning), max_atoms = ceil(rho * m / L), target_rms = 0: the budget is the only
 *      stopping rule (besides "no atom helps"), so the error is measured at a fixed sparsity,
 *      the paper's.  Training clips are refitted whole (not in windows).
 *   5. Error: reconstruction at the model rate (sisri_sparse_reconstruct) + mean, resampled back to
 *      the clip's n frames (sisri_resample_cubic), against the ORIGINAL unwrapped channels: mean
 *      absolute error in degrees per rotation channel per frame.  Two populations: the
 *      "moving joints" (a joint with a channel whose standard deviation exceeds 1 deg: 17 of
 *      the 43 joints of a cgspeed Daz clip; the other 26, fingers, eyes, toes, are constant
 *      and fitted exactly by their mean) - the headline, since the paper's skeleton has no
 *      dead joints - and all rotation channels.  Also the per-joint error (L2 norm of the
 *      joint's channel errors, per frame), the RMS, and the error of the resampling round
 *      trip alone.
 *   6. Sizes (Table 2), against float32: n frames x rotation channels x 4 bytes, for all
 *      rotation channels of the file and for the channels of the moving joints only.
 *      (i) unquantised: every coefficient (one basis of one channel at one activation) as
 *          16-bit time + 8-bit basis id + float32 weight = 7 bytes;
 *      (ii) quantised: 16-bit time + 8-bit id + B-bit weight (B = 8: 4 bytes), the weight
 *          uniformly quantised per joint with step (max weight of the joint) / (2^B - 1),
 *          the joint's scale stored as a float32, coefficients that round to 0 dropped.
 *      Both: + per clip 4 bytes (m) + per rotation channel a float32 mean and a 16-bit
 *      coefficient count.  Dictionary: N L float32 = 6000 bytes, counted once per column.
 *      Also shown: a shared-time layout (one 16-bit time per joint activation, then per
 *      channel activation a 1-byte basis count and per basis 1 byte id + float32 weight).
 *      B that is not a multiple of 8 is counted as bit-packed (fractional bytes).
 *
 * Output: Markdown on stdout, progress on stderr.  Deterministic: fixed seed, the library's
 * solvers are deterministic (OpenBLAS is used for the Cholesky of the basis update).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bvh.h"
#include "resample.h"
#include "segment.h"
#include "sisr.h"
#include "sparse.h"
#include "sparse_learn.h"
#include "sparse_omp.h"

enum { SET_TRAIN = 0, SET_WALK = 1, SET_RUN = 2, NSETS = 3 };
static const char *SET_NAME[NSETS] = {"training", "novel walking", "novel running"};
static const double PAPER_ERR[NSETS] = {2.36, 3.18, 3.56};

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

static void *xcalloc(size_t n, size_t s)
{
    void *p = calloc(n ? n : 1, s);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

/* ------------------------------------------------------------------ clips */

typedef struct {
    const char *path;
    char name[64];
    int set;
    double fps;
    size_t n;      /* frames modelled (after --skip, --max-frames) */
    int ng;        /* groups (joints with rotation channels) */
    int *gfirst;   /* ng + 1: first signal of each group */
    size_t ns;     /* rotation channels = signals */
    double *u;     /* ns x n, unwrapped, original rate */
    double *mean;  /* ns */
    double avg_len, factor;
    size_t m;      /* model samples */
    double *S;     /* ns x m, mean removed, model rate */
    unsigned char *gconst; /* ng: 1 if every channel of the group is constant */
    char (*gname)[32];     /* ng: joint names (for the progress report) */
} clip;

/* "folder/stem" of a path (the folder keeps clips of the same name apart) */
static void clip_name(const char *path, char *buf, size_t cap)
{
    const char *b = strrchr(path, '/'), *d = path;
    if (b) { /* back to the start of the parent folder's name */
        d = b;
        while (d > path && d[-1] != '/') d--;
    }
    snprintf(buf, cap, "%s", d);
    char *slash = strrchr(buf, '/'), *dot = strrchr(buf, '.');
    if (dot && dot > (slash ? slash + 1 : buf)) *dot = 0;
}

static int load_clip(clip *c, const char *path, int set, size_t skip, size_t max_frames, int L)
{
    memset(c, 0, sizeof *c);
    c->path = path;
    c->set = set;
    clip_name(path, c->name, sizeof c->name);
    sisr_motion m;
    char err[1024];
    if (sisr_motion_read_path(path, &m, err, sizeof err) != SISR_OK) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    bvh_header h = m.skel;
    size_t nc = (size_t)h.nchannels, n = (size_t)m.frames;
    double *v = m.values;
    if (n <= skip + 8) {
        fprintf(stderr, "%s: only %zu frames\n", path, n);
        return -1;
    }
    size_t n1 = n - skip;
    if (max_frames && n1 > max_frames) n1 = max_frames;
    const double *v1 = v + skip * nc;
    c->n = n1;
    if (!(h.frame_time > 0)) {
        fprintf(stderr, "%s: frame time %g\n", path, h.frame_time);
        return -1;
    }
    c->fps = 1.0 / h.frame_time;

    /* groups: the rotation channels of each joint */
    c->gfirst = xmalloc(((size_t)h.nnodes + 1) * sizeof(int));
    c->gname = xcalloc((size_t)h.nnodes, sizeof *c->gname);
    int *chan = xmalloc(nc * sizeof(int));
    for (int j = 0; j < h.nnodes; j++) {
        const bvh_node *nd = &h.nodes[j];
        int nr = 0;
        for (int k = 0; k < nd->nch; k++)
            if (BVH_IS_ROT(nd->ch[k])) {
                if (!nr) c->gfirst[c->ng] = (int)c->ns;
                chan[c->ns++] = nd->first_channel + k;
                nr++;
            }
        if (nr) snprintf(c->gname[c->ng++], sizeof c->gname[0], "%s", nd->name);
    }
    c->gfirst[c->ng] = (int)c->ns;

    /* unwrap, mean */
    size_t ns = c->ns;
    c->u = xmalloc(ns * n1 * sizeof(double));
    c->mean = xmalloc(ns * sizeof(double));
    for (size_t s = 0; s < ns; s++) {
        double *u = c->u + s * n1, off = 0, sum = 0;
        for (size_t t = 0; t < n1; t++) {
            double x = v1[t * nc + (size_t)chan[s]] + off;
            if (t > 0) {
                while (x - u[t - 1] > 180) {
                    x -= 360;
                    off -= 360;
                }
                while (x - u[t - 1] < -180) {
                    x += 360;
                    off += 360;
                }
            }
            u[t] = x;
            sum += x;
        }
        c->mean[s] = sum / (double)n1;
    }

    /* speed normalisation (section 4) */
    seg_params sp;
    sisri_seg_params_default(&sp);
    sp.target_len = L;
    seg_result r;
    memset(&r, 0, sizeof r);
    int rc = sisri_seg_analyze_bvh(&h, v1, n1, &sp, &r);
    if (rc != SISR_OK) {
        fprintf(stderr, "%s: segmentation failed (%d)\n", path, rc);
        return -1;
    }
    c->avg_len = r.avg_len;
    c->factor = r.factor;
    sisri_seg_result_free(&r);
    c->m = sisri_resample_len(n1, c->factor);
    c->S = xmalloc(ns * c->m * sizeof(double));
    double *x = xmalloc(n1 * sizeof(double));
    for (size_t s = 0; s < ns; s++) {
        for (size_t t = 0; t < n1; t++) x[t] = c->u[s * n1 + t] - c->mean[s];
        sisri_resample_cubic(x, n1, 1, c->S + s * c->m, c->m, 1);
    }
    free(x);
    c->gconst = xcalloc((size_t)c->ng, 1);
    for (int g = 0; g < c->ng; g++) {
        double mx = 0;
        for (size_t s = (size_t)c->gfirst[g]; s < (size_t)c->gfirst[g + 1]; s++)
            for (size_t t = 0; t < c->m; t++)
                if (fabs(c->S[s * c->m + t]) > mx) mx = fabs(c->S[s * c->m + t]);
        c->gconst[g] = mx < 1e-6;
    }
    free(chan);
    free(v);
    sisri_bvh_header_free(&h);
    fprintf(stderr, "loaded %-8s %-13s %5zu frames @ %.0f fps, %d joints, %zu rot channels, "
            "avg instance %.1f frames, factor %.3f, %zu model samples\n", c->name,
            SET_NAME[set], n1, c->fps, c->ng, ns, c->avg_len, c->factor, c->m);
    return 0;
}

static void clip_free(clip *c)
{
    free(c->gfirst);
    free(c->u);
    free(c->mean);
    free(c->S);
    free(c->gconst);
    free(c->gname);
}

/* ------------------------------------------------------------------ learning */

typedef struct {
    double t0, samples;
    int iters_done;
    double last_rms;
} learn_ctx;

static int report_fn(void *ctx, const sparse_learn_report *r)
{
    learn_ctx *lc = ctx;
    lc->last_rms = sqrt(r->after_activations.fidelity / lc->samples);
    lc->iters_done = r->iter + 1;
    fprintf(stderr, "  alternation %2d: fit rms %.3f deg (model rate), after basis update %.3f, "
            "Eq. 4 %.6g, Bregman iterations %d, %.1f s\n", r->iter, lc->last_rms,
            sqrt(r->after_basis.fidelity / lc->samples), r->after_normalise.total,
            r->bregman_iters, now() - lc->t0);
    return 0;
}

typedef struct {
    sparse_dict d;
    double secs;         /* sparse_learn_omp wall clock */
    size_t groups, samples, frames;
    int clips;
    size_t budget;
    double fit_rms;      /* model rate, last alternation */
    int iters;
} learned;

static void learn(clip *cl, int nclips, const sparse_learn_params *base, double rho,
                  learned *out)
{
    memset(out, 0, sizeof *out);
    int L = base->len;
    size_t W = 4 * (size_t)L;
    size_t ngr = 0;
    for (int c = 0; c < nclips; c++) {
        if (cl[c].set != SET_TRAIN) continue;
        size_t nw = cl[c].m / W ? cl[c].m / W : 1;
        for (int g = 0; g < cl[c].ng; g++)
            if (!cl[c].gconst[g]) ngr += nw;
        out->clips++;
        out->frames += cl[c].n;
    }
    if (!ngr) {
        fprintf(stderr, "no moving joint in the training clips\n");
        exit(1);
    }
    sparse_group *grp = xmalloc(ngr * sizeof *grp);
    double **win = xmalloc(ngr * sizeof *win);
    size_t k = 0, totlen = 0;
    for (int c = 0; c < nclips; c++) {
        const clip *cp = &cl[c];
        if (cp->set != SET_TRAIN) continue;
        size_t m = cp->m, nw = m / W ? m / W : 1;
        for (int g = 0; g < cp->ng; g++) {
            if (cp->gconst[g]) continue;
            size_t s0 = (size_t)cp->gfirst[g], gm = (size_t)cp->gfirst[g + 1] - s0;
            for (size_t w = 0; w < nw; w++) {
                size_t a = w * W, b = w + 1 == nw ? m : a + W;
                win[k] = xmalloc(gm * (b - a) * sizeof(double));
                for (size_t j = 0; j < gm; j++)
                    memcpy(win[k] + j * (b - a), cp->S + (s0 + j) * m + a,
                           (b - a) * sizeof(double));
                grp[k].s = win[k];
                grp[k].m = gm;
                grp[k].n = b - a;
                totlen += b - a;
                out->samples += gm * (b - a);
                k++;
            }
        }
    }
    sparse_learn_params p = *base;
    p.max_atoms = (size_t)ceil(rho * (double)totlen / (double)ngr / (double)L);
    p.target_rms = 0;
    out->groups = ngr;
    out->budget = p.max_atoms;
    fprintf(stderr, "learning: %d clips, %zu frames, %zu joint windows, %zu samples, budget %zu "
            "activations per window\n", out->clips, out->frames, ngr, out->samples, p.max_atoms);
    learn_ctx lc = {now(), (double)out->samples, 0, 0};
    double t0 = now();
    int rc = sparse_learn_omp(grp, ngr, &p, report_fn, &lc, &out->d, NULL, NULL);
    out->secs = now() - t0;
    if (rc != SISR_OK) {
        fprintf(stderr, "sparse_learn_omp failed: %d\n", rc);
        exit(3);
    }
    out->fit_rms = lc.last_rms;
    out->iters = lc.iters_done;
    for (size_t i = 0; i < ngr; i++) free(win[i]);
    free(win);
    free(grp);
}

/* ------------------------------------------------------------------ fitting */

/* Sums over a set of joints (all of them, or the moving ones) of a set of clips. */
typedef struct {
    double abs_err, abs_err_q;   /* sum over channels x frames of |error| (float, 8-bit w) */
    double qdiff;                /* sum of |8-bit reconstruction - float reconstruction| */
    double sq_err;               /* sum of squared errors */
    double joint_err;            /* sum over joints x frames of the joint's error norm */
    double resample_abs_err;     /* resampling round trip alone (no model) */
    double sig_abs;              /* sum of |u - mean| */
    size_t vals, jvals;          /* channels x frames, joints x frames */
    size_t acts;                 /* joint activations (distinct times of a group) */
    size_t coefs, coefs_q;       /* coefficients (one basis of one channel at one activation) */
    size_t chan_acts;            /* channel activations (signal, time) with >= 1 basis */
    size_t scales_q;             /* joints with a stored weight scale */
    size_t ns, joints, clips, frames;
    double seconds;              /* clip durations (counted once per clip) */
    double joint_seconds;        /* joints x duration */
    double secs;                 /* OMP wall clock */
    double worst;                /* largest mean abs error of a joint (per channel, frame) */
    int worst_g;                 /* its group index in the clip (fit_clip only) */
} fit_stats;

static void stats_add(fit_stats *a, const fit_stats *b)
{
    a->abs_err += b->abs_err;
    a->abs_err_q += b->abs_err_q;
    a->qdiff += b->qdiff;
    a->sq_err += b->sq_err;
    a->joint_err += b->joint_err;
    a->resample_abs_err += b->resample_abs_err;
    a->sig_abs += b->sig_abs;
    a->vals += b->vals;
    a->jvals += b->jvals;
    a->acts += b->acts;
    a->coefs += b->coefs;
    a->coefs_q += b->coefs_q;
    a->chan_acts += b->chan_acts;
    a->scales_q += b->scales_q;
    a->ns += b->ns;
    a->joints += b->joints;
    a->clips += b->clips;
    a->frames += b->frames;
    a->seconds += b->seconds;
    a->joint_seconds += b->joint_seconds;
    a->secs += b->secs;
}

static double per_val(double sum, size_t n) { return n ? sum / (double)n : 0; }

/* Bytes of the activations (no dictionary), per layout.  Per clip: 4 bytes (m); per
 * rotation channel: a float32 mean and a 16-bit coefficient count. */
static double bytes_f32(const fit_stats *s) /* (i) 16-bit time, 8-bit id, float32 weight */
{
    return 7.0 * (double)s->coefs + (double)s->ns * (4 + 2) + 4.0 * (double)s->clips;
}
static double bytes_q(const fit_stats *s, int wbits) /* (ii) 16-bit time, 8-bit id, B-bit w */
{
    return (3.0 + wbits / 8.0) * (double)s->coefs_q + 4.0 * (double)s->scales_q +
           (double)s->ns * (4 + 2) + 4.0 * (double)s->clips;
}
/* shared time: per joint activation a 16-bit time, per channel activation a 1-byte basis
 * count, per coefficient 1 byte id + float32 weight; per channel a float32 mean and a 16-bit
 * activation count */
static double bytes_shared(const fit_stats *s)
{
    return 2.0 * (double)s->acts + 1.0 * (double)s->chan_acts + 5.0 * (double)s->coefs +
           (double)s->ns * (4 + 2) + 4.0 * (double)s->clips;
}
static double bytes_orig(const fit_stats *s) { return 4.0 * (double)s->vals; }
static double ratio(double orig, double bytes) { return bytes > 0 ? orig / bytes : 0; }

/* Back to the clip's n frames (rec) from the model-rate rec_m (mean removed); returns the
 * sum of |error| against the original channel s, adds error^2 to *sq and to jerr[t]. */
static double channel_error(const clip *c, size_t s, const double *rec_m, double *rec,
                            double *jerr, double *sq)
{
    sisri_resample_cubic(rec_m, c->m, 1, rec, c->n, 1);
    const double *u = c->u + s * c->n;
    double a = 0;
    for (size_t t = 0; t < c->n; t++) {
        double e = u[t] - (rec[t] + c->mean[s]);
        a += fabs(e);
        if (sq) *sq += e * e;
        if (jerr) jerr[t] += e * e;
    }
    return a;
}

/* Fit one clip at budget rho; st[0] sums all joints, st[1] the moving joints only (a joint
 * with a channel whose standard deviation exceeds 1 deg). */
static void fit_clip(const clip *c, const sparse_dict *d, double rho, double mu1, int K,
                     int wbits, fit_stats st[2])
{
    memset(st, 0, 2 * sizeof *st);
    size_t n = c->n, m = c->m;
    int L = d->len;
    sparse_omp_params op = {.K = K, .max_atoms = (size_t)ceil(rho * (double)m / (double)L),
                            .target_rms = 0.0, .mu1 = mu1};
    double *rec_m = xmalloc(m * sizeof(double)), *rec = xmalloc(n * sizeof(double));
    double *rec_f = xmalloc(n * sizeof(double)), *jerr = xmalloc(n * sizeof(double));
    double qmax = (double)((1u << wbits) - 1);
    for (int g = 0; g < c->ng; g++) {
        size_t s0 = (size_t)c->gfirst[g], gm = (size_t)c->gfirst[g + 1] - s0;
        sparse_atom **ap = xcalloc(gm, sizeof *ap);
        size_t *np = xcalloc(gm, sizeof *np);
        fit_stats gs;
        memset(&gs, 0, sizeof gs);
        double t0 = now();
        int rc = sisri_sparse_omp_batch(d, c->S + s0 * m, gm, m, &op, ap, np, NULL);
        gs.secs = now() - t0;
        if (rc != SISR_OK) {
            fprintf(stderr, "sisri_sparse_omp_batch failed: %d\n", rc);
            exit(3);
        }
        /* joint activations: distinct times over the channels (each list is sorted) */
        size_t *ia = xcalloc(gm, sizeof *ia);
        for (;;) {
            int32_t best = INT32_MAX;
            for (size_t j = 0; j < gm; j++)
                if (ia[j] < np[j] && ap[j][ia[j]].t < best) best = ap[j][ia[j]].t;
            if (best == INT32_MAX) break;
            gs.acts++;
            for (size_t j = 0; j < gm; j++)
                while (ia[j] < np[j] && ap[j][ia[j]].t == best) ia[j]++;
        }
        free(ia);
        /* the joint's weight scale for the quantisation */
        double wmax = 0;
        for (size_t j = 0; j < gm; j++)
            for (size_t a = 0; a < np[j]; a++) {
                gs.chan_acts++;
                gs.coefs += ap[j][a].nb;
                for (int q = 0; q < ap[j][a].nb; q++)
                    if (ap[j][a].w[q] > wmax) wmax = ap[j][a].w[q];
            }
        double step = wmax > 0 ? wmax / qmax : 1;
        int moving = 0;
        memset(jerr, 0, n * sizeof(double));
        sparse_atom *qa = NULL;
        for (size_t j = 0; j < gm; j++) {
            size_t s = s0 + j;
            double var = 0;
            for (size_t t = 0; t < n; t++) {
                double x = c->u[s * n + t] - c->mean[s];
                var += x * x;
                gs.sig_abs += fabs(x);
            }
            if (var / (double)n > 1.0) moving = 1;
            /* float weights */
            sisri_sparse_reconstruct(d, ap[j], np[j], rec_m, m);
            gs.abs_err += channel_error(c, s, rec_m, rec_f, jerr, &gs.sq_err);
            /* resampling round trip of the model-rate signal itself */
            gs.resample_abs_err += channel_error(c, s, c->S + s * m, rec, NULL, NULL);
            /* quantised weights */
            free(qa);
            qa = xmalloc((np[j] ? np[j] : 1) * sizeof *qa);
            size_t nq = 0;
            for (size_t a = 0; a < np[j]; a++) {
                sparse_atom r = ap[j][a];
                r.nb = 0;
                for (int q = 0; q < ap[j][a].nb; q++) {
                    double qq = floor(ap[j][a].w[q] / step + 0.5);
                    if (qq > qmax) qq = qmax;
                    if (qq >= 1) {
                        r.basis[r.nb] = ap[j][a].basis[q];
                        r.w[r.nb] = qq * step;
                        r.nb++;
                    }
                }
                if (r.nb) {
                    gs.coefs_q += r.nb;
                    qa[nq++] = r;
                }
            }
            if (nq) gs.scales_q = 1;
            sisri_sparse_reconstruct(d, qa, nq, rec_m, m);
            gs.abs_err_q += channel_error(c, s, rec_m, rec, NULL, NULL);
            for (size_t t = 0; t < n; t++) gs.qdiff += fabs(rec[t] - rec_f[t]);
            gs.vals += n;
        }
        free(qa);
        for (size_t t = 0; t < n; t++) gs.joint_err += sqrt(jerr[t]);
        gs.jvals = n;
        gs.ns = gm;
        gs.joints = 1;
        gs.joint_seconds = (double)n / c->fps;
        double ge = per_val(gs.abs_err, gs.vals);
        if (ge > st[0].worst) {
            st[0].worst = ge;
            st[0].worst_g = g;
        }
        stats_add(&st[0], &gs);
        if (moving) stats_add(&st[1], &gs);
        for (size_t j = 0; j < gm; j++) free(ap[j]);
        free(ap);
        free(np);
    }
    for (int k = 0; k < 2; k++) {
        st[k].clips = 1;
        st[k].frames = n;
        st[k].seconds = (double)n / c->fps;
    }
    free(rec_m);
    free(rec);
    free(rec_f);
    free(jerr);
}

/* ------------------------------------------------------------------ main */

static void usage(void)
{
    fprintf(stderr, "usage: paper_repro [--rho X] [--sweep X,Y,...] [--wbits B] [--skip K] "
            "[--max-frames F] [-i ITERS] [--seed S] -t TRAIN.bvh... [-w WALK.bvh...] "
            "[-r RUN.bvh...]\n");
    exit(1);
}

static int parse_doubles(const char *s, double *out, int max)
{
    int n = 0;
    while (*s && n < max) {
        char *e;
        double v = strtod(s, &e);
        if (e == s) break;
        out[n++] = v;
        s = *e == ',' ? e + 1 : e;
    }
    return n;
}

#define MAXRHO 9

int main(int argc, char **argv)
{
    double rho = 1.0, sweep[MAXRHO - 1] = {0.25, 0.5, 2, 4};
    int nsweep = 4, wbits = 8, iters = -1;
    size_t skip = 1, max_frames = 0;
    uint64_t seed = 0;
    int have_seed = 0, cur = -1;
    const char **paths = xmalloc((size_t)argc * sizeof *paths);
    int *sets = xmalloc((size_t)argc * sizeof *sets);
    int nclips = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int has_v = i + 1 < argc;
        if (!strcmp(a, "-t")) cur = SET_TRAIN;
        else if (!strcmp(a, "-w")) cur = SET_WALK;
        else if (!strcmp(a, "-r")) cur = SET_RUN;
        else if (!strcmp(a, "--rho") && has_v) rho = atof(argv[++i]);
        else if (!strcmp(a, "--sweep") && has_v)
            nsweep = parse_doubles(argv[++i], sweep, MAXRHO - 1);
        else if (!strcmp(a, "--wbits") && has_v) wbits = atoi(argv[++i]);
        else if (!strcmp(a, "--skip") && has_v) skip = (size_t)atol(argv[++i]);
        else if (!strcmp(a, "--max-frames") && has_v) max_frames = (size_t)atol(argv[++i]);
        else if (!strcmp(a, "-i") && has_v) iters = atoi(argv[++i]);
        else if (!strcmp(a, "--seed") && has_v) {
            seed = strtoull(argv[++i], NULL, 0);
            have_seed = 1;
        } else if (a[0] == '-' && a[1]) usage();
        else {
            if (cur < 0) usage();
            paths[nclips] = a;
            sets[nclips++] = cur;
        }
    }
    if (wbits < 2 || wbits > 16 || !(rho > 0)) usage();
    int count[NSETS] = {0};
    for (int i = 0; i < nclips; i++) count[sets[i]]++;
    if (!count[SET_TRAIN]) usage();

    sparse_learn_params lp;
    sisri_sparse_learn_defaults(&lp);
    if (iters > 0) lp.iterations = iters;
    if (have_seed) lp.seed = seed;

    double t_start = now();
    clip *cl = xcalloc((size_t)nclips, sizeof *cl);
    for (int i = 0; i < nclips; i++)
        if (load_clip(&cl[i], paths[i], sets[i], skip, sets[i] == SET_TRAIN ? max_frames : 0,
                      lp.len))
            return 1;
    double t_load = now() - t_start;

    learned lr;
    learn(cl, nclips, &lp, rho, &lr);

    /* fits: the main rho first, then the sweep; [rho][set][all joints, moving joints] */
    int nrho = 1 + nsweep;
    double rhos[MAXRHO];
    rhos[0] = rho;
    for (int i = 0; i < nsweep; i++) rhos[1 + i] = sweep[i];
    fit_stats (*per)[2] = xcalloc((size_t)nclips, sizeof *per); /* per clip, main rho */
    static fit_stats tot[MAXRHO][NSETS + 1][2];                /* [NSETS]: all clips */
    double t_fit = now(), omp_secs = 0;
    for (int r = 0; r < nrho; r++)
        for (int i = 0; i < nclips; i++) {
            fit_stats st[2];
            fit_clip(&cl[i], &lr.d, rhos[r], lp.mu1, lp.K, wbits, st);
            for (int k = 0; k < 2; k++) {
                stats_add(&tot[r][cl[i].set][k], &st[k]);
                stats_add(&tot[r][NSETS][k], &st[k]);
                if (r == 0) per[i][k] = st[k];
            }
            omp_secs += st[0].secs;
            fprintf(stderr, "fit rho %g %-14s: %.2f deg (moving joints), worst joint %s %.2f "
                    "deg, %.2f s\n", rhos[r], cl[i].name, per_val(st[1].abs_err, st[1].vals),
                    cl[i].gname[st[0].worst_g], st[0].worst, st[0].secs);
        }
    t_fit = now() - t_fit;
    double t_total = now() - t_start;
    double dict_bytes = 4.0 * lr.d.n * lr.d.len;

    /* ---------------------------------------------------------------- report */
    printf("### Settings\n\n");
    printf("Dictionary: N = %d bases of L = %d samples, K = %d, mu1 = %g, mu2 = %g, lambda = %g, "
           "%d alternations (sisri_sparse_learn_defaults), seed 0x%016llx.  Activations: "
           "sisri_sparse_omp_batch per joint (its rotation channels share activation times), K = %d, "
           "mu1 = %g, max_atoms = ceil(rho * m / L) joint activations (m = model samples of "
           "the clip), target_rms = 0.  Main setting rho = %g; weights quantised to %d bits.  "
           "Frames skipped at the start of every clip: %zu.%s\n\n",
           lp.n_basis, lp.len, lp.K, lp.mu1, lp.mu2, lp.lambda, lp.iterations,
           (unsigned long long)lp.seed, lp.K, lp.mu1, rho, wbits, skip,
           max_frames ? "  Training clips cut to --max-frames frames." : "");

    printf("| set | clips | frames | joints (moving) |\n|---|---|---|---|\n");
    for (int s = 0; s < NSETS; s++) {
        if (!count[s]) continue;
        printf("| %s |", SET_NAME[s]);
        int first = 1;
        for (int i = 0; i < nclips; i++)
            if (cl[i].set == s) {
                printf("%s %s", first ? "" : ",", cl[i].name);
                first = 0;
            }
        const fit_stats *a = tot[0][s];
        printf(" | %zu | %zu (%zu) |\n", a[0].frames, a[0].joints, a[1].joints);
    }
    printf("\n");

    char lab1[128];
#define ROW3(label, fmt, k, expr)                                                        \
    do {                                                                                 \
        printf("| %s |", label);                                                         \
        for (int s_ = 0; s_ < NSETS; s_++) {                                             \
            const fit_stats *x = &tot[0][s_][k];                                         \
            if (x->clips) printf(" " fmt " |", (expr));                                  \
            else printf(" - |");                                                         \
        }                                                                                \
        printf("\n");                                                                    \
    } while (0)
    printf("### Table 1: mean fitting error, degrees, rho = %g\n\n", rho);
    printf("| | training | novel walking | novel running |\n|---|---|---|---|\n");
    printf("| **paper** (own data / Bonn walking / Bonn running) | **%.2f** | **%.2f** | "
           "**%.2f** |\n", PAPER_ERR[0], PAPER_ERR[1], PAPER_ERR[2]);
    ROW3("**ours: mean abs error per channel per frame, moving joints**", "**%.2f**", 1,
         per_val(x->abs_err, x->vals));
    ROW3("ours: per moving joint per frame (L2 norm of its 3 channel errors)", "%.2f", 1,
         per_val(x->joint_err, x->jvals));
    ROW3("ours: mean abs error per channel per frame, all rotation channels", "%.2f", 0,
         per_val(x->abs_err, x->vals));
    ROW3("ours: RMS error per channel, moving joints", "%.2f", 1,
         sqrt(per_val(x->sq_err, x->vals)));
    snprintf(lab1, sizeof lab1, "ours: mean abs error with %d-bit weights, moving joints",
             wbits);
    ROW3(lab1, "%.2f", 1,
         per_val(x->abs_err_q, x->vals));
    ROW3("signal: mean abs deviation from the channel mean, moving joints", "%.2f", 1,
         per_val(x->sig_abs, x->vals));
    ROW3("resampling round trip alone (no model), moving joints", "%.4f", 1,
         per_val(x->resample_abs_err, x->vals));
    ROW3("joint activations per second per moving joint", "%.2f", 1,
         x->acts / x->joint_seconds);
    ROW3("joint activations per second, whole skeleton", "%.1f", 0, x->acts / x->seconds);
    ROW3("coefficients (basis x channel) per second, whole skeleton", "%.0f", 0,
         x->coefs / x->seconds);
    printf("\n");

    printf("### Table 2: compression ratio of the activations vs float32, rho = %g\n\n", rho);
    printf("Original = frames x rotation channels x 4 bytes.  \"all channels\": every rotation "
           "channel of the file (129 in a cgspeed Daz clip; constant ones cost only their mean); "
           "\"moving joints\": only the joints that move, as in a skeleton without fingers and "
           "eyes.\n\n");
    printf("| | paper (CMU) | training | novel walking | novel running | all clips |\n"
           "|---|---|---|---|---|---|\n");
    {
        char qlab[96];
        snprintf(qlab, sizeof qlab, "(ii) quantised: 16-bit time + 8-bit id + %d-bit weight, "
                 "all channels", wbits);
        const char *lab[10] = {
            "(i) float32 weights: 16-bit time + 8-bit id + f32 weight, all channels",
            "(i) + dictionary (6000 B, once per column), all channels",
            qlab,
            "(ii) + dictionary, all channels",
            "(i) float32 weights, moving joints",
            "(i) + dictionary, moving joints",
            "(ii) quantised, moving joints",
            "(ii) + dictionary, moving joints",
            "shared-time layout, f32 weights, all channels",
            "shared-time layout, f32 weights, moving joints"};
        static const char *paper[10] = {"**19:1**", "", "**37:1**", "", "19:1", "", "37:1", "",
                                        "", ""};
        for (int row = 0; row < 10; row++) {
            printf("| %s | %s |", lab[row], paper[row]);
            int k = row >= 4 && row < 8 ? 1 : row == 9;
            for (int s = 0; s <= NSETS; s++) {
                const fit_stats *x = &tot[0][s][k];
                if (!x->clips) {
                    printf(" - |");
                    continue;
                }
                double b = row >= 8 ? bytes_shared(x)
                                    : (row % 4) < 2 ? bytes_f32(x) : bytes_q(x, wbits);
                if (row < 8 && (row & 1)) b += dict_bytes;
                printf(" %.1f:1 |", ratio(bytes_orig(x), b));
            }
            printf("\n");
        }
        printf("| %d-bit weights: mean abs change of the reconstruction (deg), moving joints | |",
               wbits);
        for (int s = 0; s <= NSETS; s++) {
            const fit_stats *x = &tot[0][s][1];
            if (x->clips) printf(" %.4f |", per_val(x->qdiff, x->vals));
            else printf(" - |");
        }
        printf("\n| %d-bit weights: change of the mean abs fitting error (deg), moving joints | |",
               wbits);
        for (int s = 0; s <= NSETS; s++) {
            const fit_stats *x = &tot[0][s][1];
            if (x->clips) printf(" %+.4f |", per_val(x->abs_err_q - x->abs_err, x->vals));
            else printf(" - |");
        }
        printf("\n| bytes, all channels: float32 original / (i) / (ii) | |");
        for (int s = 0; s <= NSETS; s++) {
            const fit_stats *x = &tot[0][s][0];
            if (x->clips)
                printf(" %.0f / %.0f / %.0f |", bytes_orig(x), bytes_f32(x), bytes_q(x, wbits));
            else printf(" - |");
        }
        printf("\n\n");
    }

    printf("### Sparsity sweep (same dictionary, learned at rho = %g)\n\n", rho);
    printf("Errors (float weights, moving joints): mean abs per channel per frame (\"err\"), "
           "and per joint per frame (\"joint\": L2 norm of its channel errors).  Ratios: all "
           "clips.\n\n");
    printf("| rho | train err | walk err | run err | train joint | walk joint | run joint | "
           "%d-bit: err change, all clips | activations/s per moving joint | (i) all ch | "
           "(ii) all ch | (ii) all ch + dict | (i) moving | (ii) moving |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n", wbits);
    double rs[MAXRHO];
    int ord[MAXRHO];
    for (int r = 0; r < nrho; r++) rs[r] = rhos[r], ord[r] = r;
    for (int a = 1; a < nrho; a++) /* by increasing rho */
        for (int b = a; b > 0 && rs[ord[b]] < rs[ord[b - 1]]; b--) {
            int t = ord[b];
            ord[b] = ord[b - 1];
            ord[b - 1] = t;
        }
    for (int oi = 0; oi < nrho; oi++) {
        int r = ord[oi];
        printf("| %g%s |", rhos[r], r == 0 ? " (main)" : "");
        for (int s = 0; s < NSETS; s++) {
            const fit_stats *x = &tot[r][s][1];
            if (x->clips) printf(" %.2f |", per_val(x->abs_err, x->vals));
            else printf(" - |");
        }
        for (int s = 0; s < NSETS; s++) {
            const fit_stats *x = &tot[r][s][1];
            if (x->clips) printf(" %.2f |", per_val(x->joint_err, x->jvals));
            else printf(" - |");
        }
        const fit_stats *a0 = &tot[r][NSETS][0], *a1 = &tot[r][NSETS][1];
        printf(" %+.4f | %.2f | %.1f:1 | %.1f:1 | %.1f:1 | %.1f:1 | %.1f:1 |\n",
               per_val(a1->abs_err_q - a1->abs_err, a1->vals), a1->acts / a1->joint_seconds,
               ratio(bytes_orig(a0), bytes_f32(a0)),
               ratio(bytes_orig(a0), bytes_q(a0, wbits)),
               ratio(bytes_orig(a0), bytes_q(a0, wbits) + dict_bytes),
               ratio(bytes_orig(a1), bytes_f32(a1)), ratio(bytes_orig(a1), bytes_q(a1, wbits)));
    }
    printf("\n");

    printf("### Per clip (rho = %g)\n\n", rho);
    printf("| clip | set | frames | fps | avg instance (frames) | factor | model samples | moving "
           "joints | err moving | err all ch | err %d-bit moving | act/s per moving joint | "
           "(i) all ch | (ii) all ch |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n", wbits);
    for (int i = 0; i < nclips; i++) {
        const clip *c = &cl[i];
        const fit_stats *x0 = &per[i][0], *x1 = &per[i][1];
        printf("| %s | %s | %zu | %.0f | %.1f | %.3f | %zu | %zu | %.2f | %.2f | %.2f | %.2f | "
               "%.1f:1 | %.1f:1 |\n", c->name, SET_NAME[c->set], c->n, c->fps, c->avg_len,
               c->factor, c->m, x1->joints, per_val(x1->abs_err, x1->vals),
               per_val(x0->abs_err, x0->vals), per_val(x1->abs_err_q, x1->vals),
               x1->acts / x1->joint_seconds, ratio(bytes_orig(x0), bytes_f32(x0)),
               ratio(bytes_orig(x0), bytes_q(x0, wbits)));
    }
    printf("\n");

    printf("### Training time\n\n");
    printf("Dictionary learning (sparse_learn_omp, %d alternations): **%.1f s** wall clock on "
           "%d clips, %zu frames = %zu model samples (%zu joint windows of about %d samples, "
           "constant joints left out; budget %zu activations per window).  Fit RMS at the "
           "model rate after the last alternation: %.2f deg.  Loading and segmentation of all "
           "%d clips: %.1f s; fits (%d setting(s) x %d clips): %.1f s (OMP %.1f s); whole run: "
           "%.1f s.\n",
           lr.iters, lr.secs, lr.clips, lr.frames, lr.samples, lr.groups, 4 * lp.len, lr.budget,
           lr.fit_rms, nclips, t_load, nrho, nclips, t_fit, omp_secs, t_total);
    free(lr.d.b);
    for (int i = 0; i < nclips; i++) clip_free(&cl[i]);
    free(cl);
    free(per);
    free(paths);
    free(sets);
    return 0;
}
