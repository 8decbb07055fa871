/*
 * sparse_experiment.c - measurement tool (`make experiments` builds it): does the
 * shift-invariant sparse model (lib/common/sparse.h) plus the predictive coder on its
 * residual beat the predictive coder alone (lib/compress/block_enc.c) at a max-error bound,
 * on real clips?  (Its answer, no, is in bench/sparse-experiment-results.md.)
 *
 * Build and run (from the top of the repository):
 *
 *   make experiments
 *   build/tools/sparse_experiment -c CORPUS -s cmu|bandai [-r seg,30,none] [-L 32,100]
 *                              [-K 1,4] [-i ITER] [-D DICTDIR] [-T] > results.tsv
 *   -T tapers the learned bases to zero at both ends (raised cosine over L/8 samples) before
 *   the test activations (the learning is unchanged).
 *
 * Pipeline per clip:
 *   - rotation channels of every joint with three rotation channels (a "group", the joint's
 *     activations share times) are 360-unwrapped and their mean removed; the first frame of
 *     the cgspeed CMU files (a T-pose reference) is not modelled (-k, default 1 for cmu);
 *   - resampled to the model rate: seg = sisri_seg_analyze_bvh's factor L / avg instance length,
 *     30 = fixed 30 fps, none = the clip's own rate;
 *   - dictionary: N = 15 bases of L samples, learned by sparse_learn_omp on the training
 *     clips cut into windows of ~8 L samples (K bases per activation, learning budget 2
 *     activations per L samples per window and group, target 0.5 deg), then quantised to 16 bits (step 2^-14); the decoder uses that;
 *   - test activations by sisri_sparse_omp_batch (budget rho activations per L samples per group,
 *     or a target RMS without a budget), weights quantised uniformly with step
 *     wq * sqrt(L) (a basis has unit L2 norm: wq is about the per-sample amplitude step),
 *     bases whose weight rounds to 0 dropped; reconstruction from the DEQUANTISED weights and
 *     the quantised dictionary, resampled back to the clip's rate (sisri_resample_cubic);
 *   - residual = unwrapped original - reconstruction (the mean stays in the residual: the
 *     predictive coder codes a constant offset for nothing), coded by sisri_block_encode with the
 *     channels' bound e (role POSITION: no branch tracking for a residual; kind rotation);
 *   - model cost: an adaptive (KT-estimator) code of, per group, the activation count, the
 *     time deltas (bit-length bucket adaptive + raw bits), per channel and activation the
 *     number of bases (0..K), basis ids (adaptive over N), quantised weights (bucket + raw);
 *     this is what a range coder with adaptive models would spend, learning cost included.
 *     zstd -19 of a varint-packed stream of the same fields is printed as a cross-check.
 *     Plus 4 bytes per clip (the model-rate sample count).  Dictionary: zstd -19 of its
 *     16-bit coefficients (or 2 N L bytes if smaller), amortised over the test clips of the
 *     dictionary (reported separately);
 *   - predictive alone = sisri_block_encode of the original channels with the codec's clip
 *     description (compress_enc.c build_clip: TRIPLE roles, branch tracking);
 *   - best of both: per group (the three channels of a joint, which share activation
 *     times) the cheaper of original (TRIPLE roles) and residual + its atoms, judged on
 *     3-channel encodes, then measured by one encode of the whole mixed clip, plus the atoms
 *     of the chosen groups (re-coded) and one flag bit per group.
 *
 * Output: TSV lines on stdout (one per clip x setting x e), progress on stderr.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <zstd.h>

#include "block.h"
#include "block_enc.h"
#include "clip_write.h"
#include "bvh.h"
#include "container.h"
#include "resample.h"
#include "segment.h"
#include "sisr.h"
#include "sparse.h"
#include "sparse_learn.h"
#include "sparse_omp.h"

#define NB 15
static const double ERRS[3] = {0.1, 0.5, 2.0};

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
    char name[128];
    bvh_header h;
    double *v; /* n x C */
    size_t n;
    int C;
    int skip;
    int ng;       /* groups */
    int *gch;     /* 3 per group: channel indices */
    double *u;    /* unwrapped, ng*3 x n */
    double *mean; /* ng*3 */
    double avg_len; /* seg: average instance length, frames */
    double skel;
} clip;

static int load_clip(clip *c, const char *path, const char *name, int skip)
{
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    sisr_motion mo;
    char err[1024];
    if (sisr_motion_read_path(path, &mo, err, sizeof err) != SISR_OK) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    c->h = mo.skel;
    size_t nc = (size_t)c->h.nchannels, n = (size_t)mo.frames;
    double *v = mo.values;
    c->v = v;
    c->n = n;
    c->C = (int)nc;
    c->skip = skip;
    /* groups */
    c->gch = xmalloc(sizeof(int) * 3 * (size_t)c->h.nnodes);
    for (int j = 0; j < c->h.nnodes; j++) {
        const bvh_node *nd = &c->h.nodes[j];
        int rot[6], nr = 0;
        for (int k = 0; k < nd->nch; k++)
            if (BVH_IS_ROT(nd->ch[k])) rot[nr++] = nd->first_channel + k;
        if (nr == 3) {
            for (int k = 0; k < 3; k++) c->gch[3 * c->ng + k] = rot[k];
            c->ng++;
        }
    }
    size_t ns = (size_t)c->ng * 3;
    c->u = xmalloc(ns * n * sizeof(double));
    c->mean = xmalloc(ns * sizeof(double));
    for (size_t s = 0; s < ns; s++) {
        int ch = c->gch[s];
        double *u = c->u + s * n, off = 0;
        for (size_t t = 0; t < n; t++) {
            double x = v[t * nc + (size_t)ch] + off;
            if (t > 0) {
                while (x - u[t - 1] > 180) { x -= 360; off -= 360; }
                while (x - u[t - 1] < -180) { x += 360; off += 360; }
            }
            u[t] = x;
        }
        double m = 0;
        for (size_t t = (size_t)skip; t < n; t++) m += u[t];
        c->mean[s] = n > (size_t)skip ? m / (double)(n - (size_t)skip) : 0;
    }
    /* speed normalisation: average instance length (factor = L / avg_len) */
    seg_result r;
    memset(&r, 0, sizeof r);
    if (sisri_seg_analyze_bvh(&c->h, v + (size_t)skip * nc, n - (size_t)skip, NULL, &r) == SISR_OK)
        c->avg_len = r.avg_len;
    sisri_seg_result_free(&r);
    /* skeleton size (compress_enc.c skeleton_size) */
    double *pos = xmalloc(sizeof(double) * 3 * (size_t)c->h.nnodes);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < c->h.nnodes; i++) {
        const bvh_node *nd = &c->h.nodes[i];
        for (int k = 0; k < 3; k++) {
            pos[3 * i + k] = nd->offset[k] + (nd->parent >= 0 ? pos[3 * nd->parent + k] : 0);
            if (pos[3 * i + k] < lo[k]) lo[k] = pos[3 * i + k];
            if (pos[3 * i + k] > hi[k]) hi[k] = pos[3 * i + k];
        }
    }
    free(pos);
    c->skel = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
    fprintf(stderr, "loaded %s: %zu frames @ %.0f fps, %d channels, %d groups, avg instance "
            "%.1f frames\n", name, n, 1.0 / c->h.frame_time, c->C, c->ng, c->avg_len);
    return 0;
}

/* Resampling modes */
enum { RS_SEG = 0, RS_30 = 1, RS_NONE = 2 };
static const char *RS_NAME[3] = {"seg", "30fps", "none"};

static double clip_factor(const clip *c, int mode, int L)
{
    if (mode == RS_SEG) return c->avg_len > 0 ? (double)L / c->avg_len : 1.0;
    if (mode == RS_30) return 30.0 * c->h.frame_time;
    return 1.0;
}

/* The model signals of a clip at the model rate: ng groups of 3 x m, mean removed. */
static double *model_signals(const clip *c, double factor, size_t *m_out)
{
    size_t n = c->n - (size_t)c->skip;
    size_t m = sisri_resample_len(n, factor);
    size_t ns = (size_t)c->ng * 3;
    double *x = xmalloc(ns * n * sizeof(double));
    double *S = xmalloc(ns * m * sizeof(double));
    for (size_t s = 0; s < ns; s++) {
        for (size_t t = 0; t < n; t++) x[s * n + t] = c->u[s * c->n + (size_t)c->skip + t] - c->mean[s];
        if (m == n) memcpy(S + s * m, x + s * n, n * sizeof(double));
        else sisri_resample_cubic(x + s * n, n, 1, S + s * m, m, 1);
    }
    free(x);
    *m_out = m;
    return S;
}

/* ------------------------------------------------------------------ predictive coder */


/* The codec's clip description (compress_enc.c build_clip) for bound e.  resid[ch] != 0
 * marks a channel that carries a model residual: role POSITION (no branch tracking). */
static void build_desc(const clip *c, double e, const unsigned char *resid, clip_desc *d)
{
    d->lossless = 0;
    d->eol = 0;
    d->nchannels = c->C;
    d->ch = xcalloc((size_t)c->C, sizeof(clip_channel));
    double ep = (c->skel > 0 ? c->skel : 1.0) * 0.1 * e * (3.14159265358979323846 / 180.0);
    if (ep < 1e-6) ep = 1e-6;
    for (int j = 0; j < c->h.nnodes; j++) {
        const bvh_node *nd = &c->h.nodes[j];
        int rot[6], nrot = 0, axes = 0;
        for (int k = 0; k < nd->nch; k++) {
            int ch = nd->first_channel + k;
            d->ch[ch].kind = nd->ch[k];
            d->ch[ch].triple = ch;
            if (BVH_IS_ROT(nd->ch[k])) {
                rot[nrot++] = ch;
                axes |= 1 << BVH_AXIS(nd->ch[k]);
                d->ch[ch].role = SISR_ROLE_ANGLE;
            } else d->ch[ch].role = SISR_ROLE_POSITION;
            sisri_clip_channel_set_bound(&d->ch[ch], BVH_IS_ROT(nd->ch[k]) ? e : ep);
        }
        if (nrot == 3 && axes == 7)
            for (int k = 0; k < 3; k++) {
                d->ch[rot[k]].role = (unsigned char)(SISR_ROLE_TRIPLE_1 + k);
                d->ch[rot[k]].triple = rot[0];
            }
    }
    if (resid)
        for (int ch = 0; ch < c->C; ch++)
            if (resid[ch]) {
                d->ch[ch].role = SISR_ROLE_POSITION;
                d->ch[ch].triple = ch;
            }
}

/* Payload bytes of one sisri_block_encode of n frames x C channels. */
static size_t encode_bytes(const clip_desc *d, const double *vals, size_t n)
{
    sisr_buf pl;
    memset(&pl, 0, sizeof pl);
    block_text out;
    memset(&out, 0, sizeof out);
    int rc = sisri_block_encode(d, vals, NULL, n, 0, NULL, &pl, &out);
    if (rc) {
        fprintf(stderr, "sisri_block_encode failed: %d\n", rc);
        exit(3);
    }
    size_t len = pl.len;
    sisr_buf_free(&pl);
    sisri_block_text_free(&out);
    return len;
}

/* Bytes of a 3-channel sub-clip (one group), with the roles given. */
static size_t encode_group_bytes(const clip_desc *full, const int *chs, const double *cols,
                                 size_t n, int resid)
{
    clip_channel ch[3];
    for (int k = 0; k < 3; k++) {
        ch[k] = full->ch[chs[k]];
        if (resid) {
            ch[k].role = SISR_ROLE_POSITION;
            ch[k].triple = k;
        } else ch[k].triple = 0;
    }
    clip_desc d = {.lossless = 0, .eol = 0, .nchannels = 3, .ch = ch};
    double *v = xmalloc(3 * n * sizeof(double));
    for (size_t t = 0; t < n; t++)
        for (int k = 0; k < 3; k++) v[t * 3 + (size_t)k] = cols[(size_t)k * n + t];
    size_t b = encode_bytes(&d, v, n);
    free(v);
    return b;
}

/* ------------------------------------------------------------------ model cost */

typedef struct {
    double cnt[64];
    double tot;
    int A;
} amodel;

static void am_init(amodel *m, int A)
{
    memset(m, 0, sizeof *m);
    m->A = A;
}

static double am_code(amodel *m, int s)
{
    double p = (m->cnt[s] + 0.5) / (m->tot + 0.5 * m->A);
    m->cnt[s] += 1;
    m->tot += 1;
    return -log2(p);
}

static int bitlen(uint64_t v)
{
    int b = 0;
    while (v) {
        b++;
        v >>= 1;
    }
    return b;
}

/* Elias-gamma-like: adaptive bit length (0..40), then the bits below the leading one raw. */
static double code_uint(amodel *bucket, uint64_t v)
{
    int nb = bitlen(v);
    return am_code(bucket, nb) + (nb > 1 ? nb - 1 : 0);
}

typedef struct {
    amodel nact, dt, nb[1], basis[SPARSE_MAX_K], w[SPARSE_MAX_K];
    double bits_t, bits_nb, bits_id, bits_w, bits_n;
} cost_models;

static void cost_init(cost_models *cm, int K)
{
    memset(cm, 0, sizeof *cm);
    am_init(&cm->nact, 41);
    am_init(&cm->dt, 41);
    am_init(&cm->nb[0], K + 1);
    for (int q = 0; q < SPARSE_MAX_K; q++) {
        am_init(&cm->basis[q], NB);
        am_init(&cm->w[q], 41);
    }
}

/* Quantised activations of one group: times (union), per channel per time nb, ids, q. */
typedef struct {
    size_t nt;
    int32_t *t;
    uint8_t *nb;      /* nt * 3 */
    uint8_t *id;      /* nt * 3 * K */
    uint32_t *q;      /* nt * 3 * K */
} qgroup;

static void qgroup_free(qgroup *g)
{
    free(g->t);
    free(g->nb);
    free(g->id);
    free(g->q);
    memset(g, 0, sizeof *g);
}

/* Code one group, adding its bits to cm, and the packed bytes to buf (may be NULL). */
static double code_group(cost_models *cm, const qgroup *g, int L, int K, sisr_buf *buf)
{
    double b0 = cm->bits_t + cm->bits_nb + cm->bits_id + cm->bits_w + cm->bits_n;
    cm->bits_n += code_uint(&cm->nact, g->nt);
    if (buf) sisr_buf_varint(buf, g->nt);
    int32_t prev = -(L - 1) - 1;
    for (size_t a = 0; a < g->nt; a++) {
        uint64_t dt = (uint64_t)(g->t[a] - prev - 1);
        prev = g->t[a];
        cm->bits_t += code_uint(&cm->dt, dt);
        if (buf) sisr_buf_varint(buf, dt);
        for (int j = 0; j < 3; j++) {
            int nb = g->nb[a * 3 + (size_t)j];
            cm->bits_nb += am_code(&cm->nb[0], nb);
            if (buf) sisr_buf_u8(buf, (unsigned)nb);
            for (int q = 0; q < nb; q++) {
                size_t k = (a * 3 + (size_t)j) * (size_t)K + (size_t)q;
                cm->bits_id += am_code(&cm->basis[q], g->id[k]);
                cm->bits_w += code_uint(&cm->w[q], g->q[k] - 1);
                if (buf) {
                    sisr_buf_u8(buf, g->id[k]);
                    sisr_buf_varint(buf, g->q[k] - 1);
                }
            }
        }
    }
    return cm->bits_t + cm->bits_nb + cm->bits_id + cm->bits_w + cm->bits_n - b0;
}

static size_t zstd_bytes(const void *p, size_t n)
{
    size_t cap = ZSTD_compressBound(n);
    void *o = xmalloc(cap);
    size_t r = ZSTD_compress(o, cap, p, n, 19);
    free(o);
    return ZSTD_isError(r) ? n : r;
}

/* Quantise the activations of one group (atoms[3]) with weight step dw; qg receives the
 * stream, atoms are rewritten in place with the dequantised weights (zero ones dropped). */
static void quantise_group(sparse_atom **atoms, size_t *natoms, int K, double dw, qgroup *qg)
{
    /* union of times */
    size_t tot = natoms[0] + natoms[1] + natoms[2];
    int32_t *ts = xmalloc((tot ? tot : 1) * sizeof(int32_t));
    size_t nt = 0, ia[3] = {0, 0, 0};
    memset(qg, 0, sizeof *qg);
    /* quantise first */
    for (int j = 0; j < 3; j++) {
        size_t o = 0;
        for (size_t a = 0; a < natoms[j]; a++) {
            sparse_atom at = atoms[j][a];
            sparse_atom r = at;
            r.nb = 0;
            for (int q = 0; q < at.nb; q++) {
                double qq = floor(at.w[q] / dw + 0.5);
                if (qq >= 1) {
                    r.basis[r.nb] = at.basis[q];
                    r.w[r.nb] = qq * dw;
                    r.nb++;
                }
            }
            if (r.nb) atoms[j][o++] = r;
        }
        natoms[j] = o;
    }
    /* merge times */
    for (;;) {
        int32_t best = INT32_MAX;
        for (int j = 0; j < 3; j++)
            if (ia[j] < natoms[j] && atoms[j][ia[j]].t < best) best = atoms[j][ia[j]].t;
        if (best == INT32_MAX) break;
        ts[nt++] = best;
        for (int j = 0; j < 3; j++)
            while (ia[j] < natoms[j] && atoms[j][ia[j]].t == best) ia[j]++;
    }
    qg->nt = nt;
    qg->t = ts;
    qg->nb = xcalloc(nt * 3, 1);
    qg->id = xcalloc(nt * 3 * (size_t)K, 1);
    qg->q = xcalloc(nt * 3 * (size_t)K, sizeof(uint32_t));
    for (int j = 0; j < 3; j++) {
        size_t a = 0;
        for (size_t i = 0; i < nt && a < natoms[j]; i++) {
            if (atoms[j][a].t != ts[i]) continue;
            const sparse_atom *at = &atoms[j][a++];
            qg->nb[i * 3 + (size_t)j] = at->nb;
            for (int q = 0; q < at->nb; q++) {
                size_t k = (i * 3 + (size_t)j) * (size_t)K + (size_t)q;
                qg->id[k] = at->basis[q];
                qg->q[k] = (uint32_t)floor(at->w[q] / dw + 0.5);
            }
        }
    }
}

/* ------------------------------------------------------------------ dictionary */

typedef struct {
    sparse_dict d; /* quantised */
    size_t bytes;  /* coded size */
    double train_rms; /* fit of the training set at the model rate, last alternation */
    double secs;
} dict_info;

static int report_fn(void *ctx, const sparse_learn_report *r)
{
    double *a = ctx; /* a[0] = total samples, a[1] = t0, a[2] <- rms */
    a[2] = sqrt(r->after_activations.fidelity / a[0]);
    fprintf(stderr, "    iter %d: fit rms %.3f deg, after basis %.3f, objective %.4g, "
            "bregman %d, %.0f s\n", r->iter, a[2], sqrt(r->after_basis.fidelity / a[0]),
            r->after_normalise.total, r->bregman_iters, now() - a[1]);
    return 0;
}

static int g_taper = 0; /* -T: taper the bases' ends to zero before quantising (test side) */

static void dict_quantise(dict_info *di)
{
    if (g_taper) {
        /* raised-cosine ramps over the first and last L/8 samples, then unit norm again:
         * every atom then starts and ends at (about) zero, no step at its edges */
        int L = di->d.len, r = L / 8 > 1 ? L / 8 : 1;
        for (int i = 0; i < di->d.n; i++) {
            double *b = di->d.b + (size_t)i * (size_t)L, e = 0;
            for (int t = 0; t < r; t++) {
                double w = 0.5 - 0.5 * cos(3.14159265358979323846 * (t + 0.5) / r);
                b[t] *= w;
                b[L - 1 - t] *= w;
            }
            for (int t = 0; t < L; t++) e += b[t] * b[t];
            if (e > 0)
                for (int t = 0; t < L; t++) b[t] /= sqrt(e);
        }
    }
    size_t nl = (size_t)di->d.n * (size_t)di->d.len;
    int16_t *qi = xmalloc(nl * sizeof(int16_t));
    for (size_t i = 0; i < nl; i++) {
        double q = floor(di->d.b[i] * 16384.0 + 0.5);
        if (q > 32767) q = 32767;
        if (q < -32768) q = -32768;
        qi[i] = (int16_t)q;
        di->d.b[i] = q / 16384.0;
    }
    /* delta along each basis, then zstd */
    int16_t *dl = xmalloc(nl * sizeof(int16_t));
    for (size_t i = 0; i < nl; i++)
        dl[i] = (int16_t)((i % (size_t)di->d.len) ? qi[i] - qi[i - 1] : qi[i]);
    size_t z = zstd_bytes(dl, nl * sizeof(int16_t));
    di->bytes = z < 2 * nl ? z : 2 * nl;
    free(qi);
    free(dl);
}

static void learn_dict(clip *train, int ntrain, int mode, int L, int K, int iters,
                       const char *cache, dict_info *di)
{
    memset(di, 0, sizeof *di);
    FILE *f = cache ? fopen(cache, "rb") : NULL;
    if (f) {
        di->d.n = NB;
        di->d.len = L;
        di->d.b = xmalloc((size_t)NB * (size_t)L * sizeof(double));
        size_t got = fread(di->d.b, sizeof(double), (size_t)NB * (size_t)L, f);
        got += fread(&di->train_rms, sizeof(double), 1, f);
        got += fread(&di->secs, sizeof(double), 1, f);
        fclose(f);
        if (got == (size_t)NB * (size_t)L + 2) {
            fprintf(stderr, "  dictionary from %s\n", cache);
            dict_quantise(di);
            return;
        }
        free(di->d.b);
    }
    /* sisri_sparse_learn has one activation budget for all groups: cut every training signal into
     * windows of about W = 8 L model samples (the last window takes the remainder), so that a
     * budget of 2 activations per L samples means the same for short and long clips. */
    size_t W = (size_t)8 * (size_t)L;
    double **sig = xmalloc((size_t)ntrain * sizeof *sig);
    size_t *mm = xmalloc((size_t)ntrain * sizeof *mm);
    size_t ngr = 0, tot_samples = 0;
    for (int c = 0; c < ntrain; c++) {
        sig[c] = model_signals(&train[c], clip_factor(&train[c], mode, L), &mm[c]);
        size_t nw = mm[c] / W ? mm[c] / W : 1;
        ngr += nw * (size_t)train[c].ng;
        tot_samples += mm[c] * 3 * (size_t)train[c].ng;
    }
    sparse_group *g = xmalloc(ngr * sizeof *g);
    double **win = xmalloc(ngr * sizeof *win);
    size_t k = 0;
    for (int c = 0; c < ntrain; c++) {
        size_t m = mm[c], nw = m / W ? m / W : 1;
        for (int q = 0; q < train[c].ng; q++)
            for (size_t w = 0; w < nw; w++) {
                size_t a = w * W, b = w + 1 == nw ? m : a + W;
                win[k] = xmalloc(3 * (b - a) * sizeof(double));
                for (int j = 0; j < 3; j++)
                    memcpy(win[k] + (size_t)j * (b - a), sig[c] + ((size_t)q * 3 + (size_t)j) * m + a,
                           (b - a) * sizeof(double));
                g[k].s = win[k];
                g[k].m = 3;
                g[k].n = b - a;
                k++;
            }
    }
    size_t totm = 0;
    for (size_t i = 0; i < ngr; i++) totm += g[i].n;
    int ntrain_w = (int)ngr; /* for the budget below: mean window length */
    sparse_learn_params p;
    sisri_sparse_learn_defaults(&p);
    p.n_basis = NB;
    p.len = L;
    p.K = K;
    p.iterations = iters;
    /* budget of the alternation: 2 activations per L samples of a group (the average over
     * the training clips; per group the limit is the same for every clip) */
    p.max_atoms = (size_t)ceil(2.0 * (double)totm / (double)ntrain_w / (double)L);
    p.target_rms = 0.5;
    double ctx[3] = {(double)tot_samples, now(), 0};
    fprintf(stderr, "  learning %s L=%d K=%d: %zu groups, %zu samples, budget %zu/group\n",
            RS_NAME[mode], L, K, ngr, tot_samples, p.max_atoms);
    int rc = sparse_learn_omp(g, ngr, &p, report_fn, ctx, &di->d, NULL, NULL);
    if (rc) {
        fprintf(stderr, "sisri_sparse_learn failed: %d\n", rc);
        exit(3);
    }
    di->train_rms = ctx[2];
    di->secs = now() - ctx[1];
    for (int c = 0; c < ntrain; c++) free(sig[c]);
    for (size_t i = 0; i < ngr; i++) free(win[i]);
    free(win);
    free(sig);
    free(mm);
    free(g);
    if (cache && (f = fopen(cache, "wb"))) {
        fwrite(di->d.b, sizeof(double), (size_t)NB * (size_t)L, f);
        fwrite(&di->train_rms, sizeof(double), 1, f);
        fwrite(&di->secs, sizeof(double), 1, f);
        fclose(f);
    }
    dict_quantise(di);
}

/* ------------------------------------------------------------------ test */

typedef struct {
    double rho;    /* activations per L samples per group (0 = no budget) */
    double target; /* group RMS target, deg */
} omp_setting;

static const omp_setting OMPS[] = {{0.5, 0.05}, {1, 0.05}, {2, 0.05}, {4, 0.05},
                                   {0, 1.0},    {0, 2.0}};
#define NOMPS (sizeof OMPS / sizeof OMPS[0])
static const double WQS[] = {0.25, 1.0};
#define NWQS (sizeof WQS / sizeof WQS[0])

static void test_clip(const clip *c, const dict_info *di, int mode, int K, int ntest,
                      const size_t *pred_bytes, const char *set)
{
    int L = di->d.len;
    size_t m;
    double factor = clip_factor(c, mode, L);
    double *S = model_signals(c, factor, &m);
    size_t n = c->n, n1 = n - (size_t)c->skip;
    size_t ns = (size_t)c->ng * 3;
    double *rec_m = xmalloc(m * sizeof(double));
    double *rec = xmalloc(n1 * sizeof(double));
    double *res = xmalloc(ns * n * sizeof(double)); /* residual per modelled channel */
    double *vals = xmalloc(n * (size_t)c->C * sizeof(double));
    unsigned char *resid = xcalloc((size_t)c->C, 1);
    sparse_atom **atoms = xcalloc(ns, sizeof *atoms);
    size_t *natoms = xcalloc(ns, sizeof *natoms);
    sparse_atom **qatoms = xcalloc(ns, sizeof *qatoms);
    size_t *nq = xcalloc(ns, sizeof *nq);
    qgroup *qg = xcalloc((size_t)c->ng, sizeof *qg);
    double *gbits = xmalloc((size_t)c->ng * sizeof(double));
    for (size_t oi = 0; oi < NOMPS; oi++) {
        double t0 = now();
        sparse_omp_params op = {.K = K, .max_atoms = 0, .target_rms = OMPS[oi].target};
        if (OMPS[oi].rho > 0) op.max_atoms = (size_t)ceil(OMPS[oi].rho * (double)m / (double)L);
        for (int g = 0; g < c->ng; g++) {
            int rc = sisri_sparse_omp_batch(&di->d, S + (size_t)g * 3 * m, 3, m, &op,
                                      atoms + (size_t)g * 3, natoms + (size_t)g * 3, NULL);
            if (rc) {
                fprintf(stderr, "sisri_sparse_omp_batch failed: %d\n", rc);
                exit(3);
            }
        }
        double t_omp = now() - t0;
        for (size_t wi = 0; wi < NWQS; wi++) {
            double dw = WQS[wi] * sqrt((double)L);
            /* quantise, reconstruct, residual */
            double se = 0, se_m = 0, jn = 0, w_unq = 0;
            size_t nact_total = 0, nbases = 0;
            for (size_t s = 0; s < ns; s++) {
                free(qatoms[s]);
                qatoms[s] = xmalloc((natoms[s] ? natoms[s] : 1) * sizeof(sparse_atom));
                memcpy(qatoms[s], atoms[s], natoms[s] * sizeof(sparse_atom));
                nq[s] = natoms[s];
            }
            for (int g = 0; g < c->ng; g++) {
                qgroup_free(&qg[g]);
                quantise_group(qatoms + (size_t)g * 3, nq + (size_t)g * 3, K, dw, &qg[g]);
                nact_total += qg[g].nt;
            }
            double *jerr = xcalloc(n1, sizeof(double));
            for (int g = 0; g < c->ng; g++) {
                memset(jerr, 0, n1 * sizeof(double));
                for (int k = 0; k < 3; k++) {
                    size_t s = (size_t)g * 3 + (size_t)k;
                    for (size_t a = 0; a < nq[s]; a++) nbases += qatoms[s][a].nb;
                    (void)w_unq;
                    sisri_sparse_reconstruct(&di->d, qatoms[s], nq[s], rec_m, m);
                    for (size_t t = 0; t < m; t++) {
                        double dd = S[s * m + t] - rec_m[t];
                        se_m += dd * dd;
                    }
                    if (m == n1) memcpy(rec, rec_m, m * sizeof(double));
                    else sisri_resample_cubic(rec_m, m, 1, rec, n1, 1);
                    const double *u = c->u + s * n;
                    for (size_t t = 0; t < n; t++) {
                        double r = t < (size_t)c->skip ? u[t] : u[t] - rec[t - (size_t)c->skip];
                        res[s * n + t] = r;
                        if (t >= (size_t)c->skip) {
                            double dd = r - c->mean[s];
                            se += dd * dd;
                            jerr[t - (size_t)c->skip] += dd * dd;
                        }
                    }
                }
                for (size_t t = 0; t < n1; t++) jn += sqrt(jerr[t]);
            }
            free(jerr);
            double fit_rms = sqrt(se / (double)(ns * n1));
            double fit_rms_m = sqrt(se_m / (double)(ns * m));
            double fit_joint = jn / (double)((size_t)c->ng * n1);
            /* original signal rms (mean removed), for reference */
            double so = 0;
            for (size_t s = 0; s < ns; s++)
                for (size_t t = (size_t)c->skip; t < n; t++) {
                    double dd = c->u[s * n + t] - c->mean[s];
                    so += dd * dd;
                }
            double sig_rms = sqrt(so / (double)(ns * n1));
            /* fit over the moving channels only (signal std above 1 deg) */
            double sem = 0;
            size_t nmov = 0;
            for (size_t s = 0; s < ns; s++) {
                double a = 0, b = 0;
                for (size_t t = (size_t)c->skip; t < n; t++) {
                    double dd = c->u[s * n + t] - c->mean[s];
                    a += dd * dd;
                    double r = res[s * n + t] - c->mean[s];
                    b += r * r;
                }
                if (a / (double)n1 > 1.0) {
                    sem += b;
                    nmov++;
                }
            }
            double fit_mov = nmov ? sqrt(sem / (double)(nmov * n1)) : 0;
            /* model cost, all groups */
            cost_models cm;
            cost_init(&cm, K);
            sisr_buf pk;
            memset(&pk, 0, sizeof pk);
            for (int g = 0; g < c->ng; g++) gbits[g] = code_group(&cm, &qg[g], L, K, &pk);
            double bits_all = cm.bits_t + cm.bits_nb + cm.bits_id + cm.bits_w + cm.bits_n;
            size_t atom_bytes = (size_t)ceil(bits_all / 8.0) + 4;
            size_t atom_zstd = zstd_bytes(pk.data, pk.len) + 4;
            sisr_buf_free(&pk);
            for (int ei = 0; ei < 3; ei++) {
                double e = ERRS[ei];
                /* model + residual, all groups */
                memcpy(vals, c->v, n * (size_t)c->C * sizeof(double));
                memset(resid, 0, (size_t)c->C);
                for (size_t s = 0; s < ns; s++) {
                    int ch = c->gch[s];
                    resid[ch] = 1;
                    for (size_t t = 0; t < n; t++) vals[t * (size_t)c->C + (size_t)ch] = res[s * n + t];
                }
                clip_desc d;
                build_desc(c, e, resid, &d);
                size_t res_bytes = encode_bytes(&d, vals, n);
                free(d.ch);
                /* best of both, per group */
                clip_desc d0;
                build_desc(c, e, NULL, &d0);
                unsigned char *use = xcalloc((size_t)c->ng, 1);
                double *col = xmalloc(3 * n * sizeof(double));
                int nuse = 0;
                for (int g = 0; g < c->ng; g++) {
                    const int *chs = c->gch + 3 * g;
                    for (int k = 0; k < 3; k++)
                        for (size_t t = 0; t < n; t++)
                            col[(size_t)k * n + t] = c->v[t * (size_t)c->C + (size_t)chs[k]];
                    size_t bo = encode_group_bytes(&d0, chs, col, n, 0);
                    size_t br = encode_group_bytes(&d0, chs, res + (size_t)g * 3 * n, n, 1);
                    if ((double)br + gbits[g] / 8.0 < (double)bo) {
                        use[g] = 1;
                        nuse++;
                    }
                }
                free(col);
                memcpy(vals, c->v, n * (size_t)c->C * sizeof(double));
                memset(resid, 0, (size_t)c->C);
                cost_models cb;
                cost_init(&cb, K);
                for (int g = 0; g < c->ng; g++) {
                    if (!use[g]) continue;
                    code_group(&cb, &qg[g], L, K, NULL);
                    for (int k = 0; k < 3; k++) {
                        size_t s = (size_t)g * 3 + (size_t)k;
                        int ch = c->gch[s];
                        resid[ch] = 1;
                        for (size_t t = 0; t < n; t++) vals[t * (size_t)c->C + (size_t)ch] = res[s * n + t];
                    }
                }
                build_desc(c, e, resid, &d);
                size_t bob_res = encode_bytes(&d, vals, n);
                free(d.ch);
                free(d0.ch);
                double bb = cb.bits_t + cb.bits_nb + cb.bits_id + cb.bits_w + cb.bits_n;
                size_t bob_atoms = nuse ? (size_t)ceil((bb + c->ng) / 8.0) + 4
                                        : (size_t)ceil(c->ng / 8.0);
                free(use);
                size_t pb = pred_bytes[ei];
                size_t dict_am = (di->bytes + (size_t)ntest - 1) / (size_t)ntest;
                size_t mr = atom_bytes + res_bytes;
                size_t bob = bob_atoms + bob_res;
                printf("%s\t%s\t%s\t%d\t%d\t%.2f\t%.2f\t%.2f\t%.1f\t%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t"
                       "%zu\t%zu\t%d\t%zu\t%zu\t%.4f\t%.4f\t%.4f\t%.4f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t"
                       "%.0f\t%.0f\t%.0f\t%.0f\t%.2f\t%.3f\t%zu\n",
                       set, c->name, RS_NAME[mode], L, K, OMPS[oi].rho, OMPS[oi].target,
                       WQS[wi], e, m, pb, atom_bytes, atom_zstd, res_bytes, mr, bob_atoms,
                       bob_res, nuse, di->bytes, dict_am, (double)mr / (double)pb,
                       (double)(mr + dict_am) / (double)pb, (double)bob / (double)pb,
                       (double)(bob + (nuse ? dict_am : 0)) / (double)pb, fit_rms, fit_rms_m,
                       fit_joint, sig_rms, factor, (double)nact_total, (double)nbases,
                       cm.bits_t / (nact_total ? (double)nact_total : 1),
                       cm.bits_w / (nbases ? (double)nbases : 1), t_omp, fit_mov, nmov);
                fflush(stdout);
            }
        }
        for (size_t s = 0; s < ns; s++) {
            free(atoms[s]);
            atoms[s] = NULL;
        }
    }
    for (size_t s = 0; s < ns; s++) free(qatoms[s]);
    for (int g = 0; g < c->ng; g++) qgroup_free(&qg[g]);
    free(qg);
    free(gbits);
    free(qatoms);
    free(nq);
    free(atoms);
    free(natoms);
    free(S);
    free(rec_m);
    free(rec);
    free(res);
    free(vals);
    free(resid);
}

/* ------------------------------------------------------------------ main */

static int parse_list(const char *s, int *out, int max)
{
    int n = 0;
    while (*s && n < max) {
        out[n++] = atoi(s);
        const char *c = strchr(s, ',');
        if (!c) break;
        s = c + 1;
    }
    return n;
}

int main(int argc, char **argv)
{
    const char *corpus = "corpus", *set = "cmu", *dictdir = "dicts";
    int modes[3] = {RS_SEG, RS_30, RS_NONE}, nmodes = 3;
    int Ls[4] = {32, 100}, nL = 2, Ks[4] = {1, 4}, nK = 2, iters = 8, skip = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : "";
        if (!strcmp(a, "-c")) corpus = v, i++;
        else if (!strcmp(a, "-s")) set = v, i++;
        else if (!strcmp(a, "-D")) dictdir = v, i++;
        else if (!strcmp(a, "-i")) iters = atoi(v), i++;
        else if (!strcmp(a, "-k")) skip = atoi(v), i++;
        else if (!strcmp(a, "-T")) g_taper = 1;
        else if (!strcmp(a, "-L")) nL = parse_list(v, Ls, 4), i++;
        else if (!strcmp(a, "-K")) nK = parse_list(v, Ks, 4), i++;
        else if (!strcmp(a, "-r")) {
            nmodes = 0;
            if (strstr(v, "seg")) modes[nmodes++] = RS_SEG;
            if (strstr(v, "30")) modes[nmodes++] = RS_30;
            if (strstr(v, "none")) modes[nmodes++] = RS_NONE;
            i++;
        } else {
            fprintf(stderr, "usage: see the header comment of tools/sparse_experiment.c\n");
            return 1;
        }
    }
    static const char *cmu_train[] = {"02_01", "02_02", "05_01", "07_01", "10_04", "13_30"};
    static const char *cmu_test[] = {"02_03", "07_12", "05_02", "13_18"};
    static const char *ban_train[] = {"walk_happy_001", "walk_tired_001", "kick_normal_001",
                                      "punch_normal_001"};
    static const char *ban_test[] = {"walk_normal_001", "run_happy_001",
                                     "dance-short_normal_001"};
    int cmu = !strcmp(set, "cmu");
    const char **trn = cmu ? cmu_train : ban_train, **tst = cmu ? cmu_test : ban_test;
    int ntrain = cmu ? 6 : 4, ntest = cmu ? 4 : 3;
    if (skip < 0) skip = cmu ? 1 : 0;
    clip *train = xcalloc((size_t)ntrain, sizeof *train), *test = xcalloc((size_t)ntest, sizeof *test);
    char path[1024];
    for (int i = 0; i < ntrain + ntest; i++) {
        const char *nm = i < ntrain ? trn[i] : tst[i - ntrain];
        if (cmu) snprintf(path, sizeof path, "%s/cmu_daz/%s.bvh", corpus, nm);
        else snprintf(path, sizeof path, "%s/bandai1/dataset-1_%s.bvh", corpus, nm);
        if (load_clip(i < ntrain ? &train[i] : &test[i - ntrain], path, nm, skip)) return 1;
    }
    mkdir(dictdir, 0755);
    /* predictive coder alone */
    size_t (*pred)[3] = xcalloc((size_t)ntest, sizeof *pred);
    for (int t = 0; t < ntest; t++)
        for (int ei = 0; ei < 3; ei++) {
            clip_desc d;
            build_desc(&test[t], ERRS[ei], NULL, &d);
            pred[t][ei] = encode_bytes(&d, test[t].v, test[t].n);
            free(d.ch);
            /* control: the unwrapped rotation channels of the groups, coded as a residual
             * with no atoms (role POSITION): what the residual path costs at zero model */
            unsigned char *rs = xcalloc((size_t)test[t].C, 1);
            double *cv = xmalloc(test[t].n * (size_t)test[t].C * sizeof(double));
            memcpy(cv, test[t].v, test[t].n * (size_t)test[t].C * sizeof(double));
            for (size_t s = 0; s < (size_t)test[t].ng * 3; s++) {
                int ch = test[t].gch[s];
                rs[ch] = 1;
                for (size_t f = 0; f < test[t].n; f++)
                    cv[f * (size_t)test[t].C + (size_t)ch] = test[t].u[s * test[t].n + f];
            }
            build_desc(&test[t], ERRS[ei], rs, &d);
            size_t ctl = encode_bytes(&d, cv, test[t].n);
            free(d.ch);
            free(cv);
            free(rs);
            fprintf(stderr, "predictive alone %s e=%.1f: %zu bytes (unwrapped, no branch "
                    "tracking: %zu)\n", test[t].name, ERRS[ei], pred[t][ei], ctl);
        }
    printf("set\tclip\tresample\tL\tK\trho\ttarget\twq\te\tm\tpred\tatoms\tatoms_zstd\tresid\t"
           "model_resid\tbob_atoms\tbob_resid\tbob_groups\tdict\tdict_amort\tratio_mr\t"
           "ratio_mr_dict\tratio_bob\tratio_bob_dict\tfit_rms\tfit_rms_model_rate\t"
           "fit_joint\tsig_rms\tfactor\tnact\tnbases\tbits_per_time\tbits_per_weight\tomp_s\tfit_rms_moving\tn_moving\n");
    for (int mi = 0; mi < nmodes; mi++) {
        int mode = modes[mi];
        if (!cmu && mode == RS_NONE) continue; /* Bandai is 30 fps: none == 30fps */
        for (int li = 0; li < nL; li++)
            for (int ki = 0; ki < nK; ki++) {
                char cache[1200];
                snprintf(cache, sizeof cache, "%s/%s_%s_L%d_K%d_i%d.bin", dictdir, set,
                         RS_NAME[mode], Ls[li], Ks[ki], iters);
                dict_info di;
                learn_dict(train, ntrain, mode, Ls[li], Ks[ki], iters, cache, &di);
                fprintf(stderr, "  dict %s L=%d K=%d: train fit rms %.3f deg (model rate), "
                        "%zu bytes, learned in %.0f s\n", RS_NAME[mode], Ls[li], Ks[ki],
                        di.train_rms, di.bytes, di.secs);
                for (int t = 0; t < ntest; t++) {
                    double t0 = now();
                    test_clip(&test[t], &di, mode, Ks[ki], ntest, pred[t], set);
                    fprintf(stderr, "  tested %s (%.1f s)\n", test[t].name, now() - t0);
                }
                free(di.d.b);
            }
    }
    return 0;
}
