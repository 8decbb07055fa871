/*
 * explain.c - sisr-analyze explain -o DIR FILE.bvh... (and its alias sisrz --explain=DIR):
 * the sparse model made visible.
 *
 * For every input the clip is analysed exactly as the model coder sees it (lib/compress/compress.c
 * and lib/compress/block_enc.c): blocks of --block-frames frames (default 4096, the codec's), in
 * each block the action segmentation (segment.h), the rotation channels moved onto their
 * continuous branch (branch.h: 360-degree wraps and Euler triple flips undone) and the
 * activations sisri_model_fit proposes on the speed-normalised line with the codec's default
 * parameters (model_enc.h): the free form, every activation its own bases and weights.  The
 * block encoder may still code a channel in the paper's Eq. 1 form sisri_model_fit also proposes,
 * and --method auto drops the model of the channels where the predictive coder alone is
 * cheaper; that choice (block_enc.c) is not shown.  Written into DIR:
 *
 *   dictionary.csv          basis,sample,value               the N bases of L samples
 *   dictionary.svg          the bases as small multiples on one y scale (paper, Fig. 1 / 5a)
 *   NAME.segments.csv       segment,start_frame,end_frame,frames,samples
 *                           frames [start_frame, end_frame) of each action segment (block
 *                           boundaries are segment boundaries too) and the samples it
 *                           becomes on the normalised line
 *   NAME.activations.csv    joint,channel,time_line,time_frame,basis,weight
 *                           one row per basis of each activation: time_line is where the
 *                           basis's sample 0 lands on the normalised line (the blocks' lines
 *                           concatenated; may be negative: a basis can overhang the start),
 *                           time_frame the same instant in frames, mapped back through the
 *                           segment's frame and sample counts; basis the 0-based id
 *   NAME.svg                the most active joints (largest total weight, at most 6), per
 *                           joint its most active rotation channel over the frames: the
 *                           channel with its block mean removed, the model's reconstruction
 *                           (sisri_model_reconstruct, as the decoder forms it) and the segment cuts
 *                           as dashed lines (paper, Fig. 5b); each activation is a stem at
 *                           its basis start, as high as the bump it adds: weight times the
 *                           basis's value of largest magnitude (sign kept), in degrees like
 *                           the curves.  (The bare weights, about 3x that for unit-norm
 *                           bases, would squash the curves; they are in activations.csv.)
 *                           With more than 80 cuts only the block boundaries are drawn;
 *                           series longer than 4000 frames are drawn as min/max envelopes.
 *
 * The fit RMS (summary line and plot titles) is over every frame of the rotation channels:
 * sqrt(mean((x - block mean - model)^2)), next to the signal's own RMS (the fit of a model
 * with no activations).  A clip's activations are counted per joint (a triple's channels
 * share their times: one activation).
 *
 * NAME is the file's base name without ".bvh" ("stdin" for -).  Every file goes to a
 * temporary in DIR and is renamed over the final name once complete (fileio.h); nothing is
 * written for an input that cannot be read, and DIR itself is created (one level, as
 * mkdir) only when the first output is.  The output depends only on the input and the
 * dictionary.  One summary line per clip on stderr unless -q; -v adds one line per block.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "csvout.h"
#include "explain.h"
#include "fileio.h"
#include "msg.h"
#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"
#include "svgplot.h"

#define EXPLAIN_BLOCK 4096  /* frames per block when --block-frames is not given (the codec's) */
#define EXPLAIN_JOINTS 6    /* joints plotted in NAME.svg */
#define PLOT_MAX_POINTS 4000 /* longer series are drawn as per-column min/max envelopes */
#define PLOT_MAX_CUTS 80     /* more segment cuts are not drawn (only block boundaries) */

static const char *const CHANNEL_NAME[6] = {"Xposition", "Yposition", "Zposition",
                                            "Xrotation", "Yrotation", "Zrotation"};

/* ------------------------------------------------------------------ state of the run */

static struct {
    int init;            /* 1 after the first call */
    int failed;          /* the dictionary or DIR is unusable: every operand is skipped */
    const sisr_x_dict *dict;
    sisr_x_dict parsed;    /* the -D dictionary */
    int have_parsed;
    int dir_ready;       /* DIR exists (checked or made) */
    int dict_written;
    char **names;        /* NAMEs written so far (two inputs must not share outputs) */
    size_t nnames;
} S;

static void oom(const char *what) { msg_error("%s: %s", what, strerror(ENOMEM)); }

static int run_init(const explain_options *opt)
{
    S.init = 1;
    fileio_init();
    if (opt->dict_data) {
        int rc = sisr_x_dict_load(opt->dict_data, opt->dict_len, &S.parsed);
        if (rc != SISR_OK) {
            msg_error("%s: not a usable dictionary: %s", opt->dict_path ? opt->dict_path : "-D",
                      sisr_error_name(rc));
            sisr_x_dict_free(&S.parsed);
            return -1;
        }
        S.have_parsed = 1;
        S.dict = &S.parsed;
    } else {
        S.dict = sisr_x_dict_builtin();
        if (!S.dict) {
            oom("built-in dictionary");
            return -1;
        }
    }
    if (opt->verbose)
        msg_info("--explain: %s dictionary %08x, %d bases of %d samples%s%.200s",
                 S.have_parsed ? "the -D" : "the built-in", (unsigned)S.dict->id, S.dict->d.n,
                 S.dict->d.len, S.dict->about && S.dict->about[0] ? ": " : "",
                 S.dict->about ? S.dict->about : "");
    /* DIR: refuse now if it is something else than a directory (before reading any input) */
    struct stat st;
    if (stat(opt->dir, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) {
            msg_error("%s: not a directory", opt->dir);
            return -1;
        }
        S.dir_ready = 1;
    } else if (errno != ENOENT) {
        msg_error("%s: %s", opt->dir, strerror(errno));
        return -1;
    }
    return 0;
}

static int ensure_dir(const char *dir)
{
    if (S.dir_ready) return 0;
    if (mkdir(dir, 0777) != 0) {
        int err = errno;
        struct stat st;
        if (err != EEXIST || stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
            msg_error("%s: cannot create directory: %s", dir,
                      err == EEXIST ? "exists and is not a directory" : strerror(err));
            S.failed = 1;
            return -1;
        }
    }
    S.dir_ready = 1;
    return 0;
}

/* ------------------------------------------------------------------ writing one output */

typedef int (*writer_fn)(FILE *out, const void *ctx);

/* DIR/FILE through a temporary in DIR; 0, or -1 after an error message. */
static int write_output(const char *dir, const char *file, writer_fn fn, const void *ctx)
{
    size_t len = strlen(dir) + strlen(file) + 2;
    char *path = malloc(len);
    if (!path) {
        oom(file);
        return -1;
    }
    snprintf(path, len, "%s/%s", dir, file);
    sisrz_out out;
    int rc = -1;
    if (out_open_file(&out, path) == 0) {
        errno = 0;
        int r = fn(out.fp, ctx);
        if (fflush(out.fp) != 0) r = -1;
        if (r != 0 || out_failed(&out)) {
            out_report_write_error(&out, errno);
            out_abort(&out);
        } else if (out_close(&out, NULL, 0) == 0 && out_commit(&out, 1) == 0) {
            rc = 0;
        }
    }
    free(path);
    return rc;
}

/* ------------------------------------------------------------------ the dictionary */

static int write_dict_csv(FILE *out, const void *ctx)
{
    const sisr_x_bases *d = ctx;
    static const char *const cols[] = {"basis", "sample", "value"};
    int r = csv_header(out, cols, 3);
    for (int i = 0; i < d->n && r == 0; i++)
        for (int t = 0; t < d->len && r == 0; t++) {
            double row[3] = {i, t, d->b[(size_t)i * (size_t)d->len + (size_t)t]};
            r = csv_row(out, NULL, row, 3);
        }
    return r;
}

static int write_dict_svg(FILE *out, const void *ctx)
{
    const sisr_x_bases *d = ctx;
    double lo = 0, hi = 0;
    for (size_t k = 0; k < (size_t)d->n * (size_t)d->len; k++) {
        if (d->b[k] < lo) lo = d->b[k];
        if (d->b[k] > hi) hi = d->b[k];
    }
    double pad = 0.05 * (hi - lo);
    if (!(pad > 0)) pad = 1;
    svgplot **p = calloc((size_t)d->n, sizeof *p);
    int r = p ? 0 : -1;
    for (int i = 0; i < d->n && r == 0; i++) {
        char title[64];
        snprintf(title, sizeof title, "basis %d", i);
        p[i] = svgplot_new(title, "sample", "value", 0, 0);
        if (!p[i] ||
            svgplot_series(p[i], NULL, NULL, d->b + (size_t)i * (size_t)d->len, (size_t)d->len,
                           SVGPLOT_LINE) != 0 ||
            svgplot_range(p[i], 0, d->len > 1 ? d->len - 1 : 1, lo - pad, hi + pad) != 0)
            r = -1;
    }
    if (r == 0) r = svgplot_grid_write(p, d->n, d->n <= 15 ? 5 : 8, out, 230, 170);
    for (int i = 0; p && i < d->n; i++) svgplot_free(p[i]);
    free(p);
    return r;
}

/* ------------------------------------------------------------------ reading a clip */

static int read_clip(const char *path, FILE *f, sisr_skeleton *h, double **v, size_t *n)
{
    const char *name = f == stdin ? "(stdin)" : path;
    sisr_motion m;
    char err[1024];
    int rc = sisr_motion_read(f, name, &m, err, sizeof err);
    if (rc != SISR_OK) {
        msg_lib_error(name, rc, rc == SISR_E_NOMEM ? "" : err, errno);
        return -1;
    }
    *h = m.skel;
    *v = m.values;
    *n = (size_t)m.frames;
    return 0;
}

/* ------------------------------------------------------------------ the analysis */

typedef struct {
    size_t start, n;       /* frames of the block */
    long long line_off;    /* its first sample on the clip's normalised line */
    sisr_x_block_model m;
} xblock;

typedef struct {
    int ch;
    long long t;           /* on the clip's line */
    int q;                 /* slot in the atom */
    double frame;
    int basis;
    double w;
} xrow;

typedef struct {
    const sisr_skeleton *h;
    const sisr_x_bases *dict;
    size_t n;
    int C;
    double *cont;          /* n x C, continuous branch, frame-major */
    xblock *blk;
    int nblk;
    xrow *rows;
    size_t nrows;
    int *ch_node;          /* node of every channel */
    double *ch_weight;     /* per channel: total activation weight */
    size_t *ch_acts;       /* per channel: activations */
    double *ch_sse, *ch_sig; /* per channel: squared residual and squared signal */
    size_t unit_acts;      /* activation times summed over units (a triple's shared time once) */
    int nsegs;
    double fit_sse, sig_ss;
    size_t rot_samples;    /* rotation channels x frames */
} xclip;

static void xclip_free(xclip *x)
{
    free(x->cont);
    for (int b = 0; b < x->nblk; b++) sisr_x_block_model_free(&x->blk[b].m);
    free(x->blk);
    free(x->rows);
    free(x->ch_node);
    free(x->ch_weight);
    free(x->ch_acts);
    free(x->ch_sse);
    free(x->ch_sig);
}

/* Sample t of a block's line (possibly negative) in frames of the block. */
static double line_frame(const sisr_x_block_model *m, long long t)
{
    long long off = 0, foff = 0;
    for (int k = 0; k < m->nseg; k++) {
        long long mk = m->seg_samples[k], nk = m->seg_frames[k];
        if (t < off + mk || k == m->nseg - 1) {
            double rate = mk > 1 ? (double)(nk - 1) / (double)(mk - 1) : 0.0;
            return (double)foff + (double)(t - off) * rate;
        }
        off += mk;
        foff += nk;
    }
    return 0;
}

static int cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

static int cmp_row(const void *a, const void *b)
{
    const xrow *x = a, *y = b;
    if (x->ch != y->ch) return x->ch < y->ch ? -1 : 1;
    if (x->t != y->t) return x->t < y->t ? -1 : 1;
    return (x->q > y->q) - (x->q < y->q);
}

static int add_row(xclip *x, size_t *cap, const xrow *r)
{
    if (x->nrows == *cap) {
        size_t nc = *cap ? 2 * *cap : 256;
        xrow *nr = realloc(x->rows, nc * sizeof *nr);
        if (!nr) return -1;
        x->rows = nr;
        *cap = nc;
    }
    x->rows[x->nrows++] = *r;
    return 0;
}

/* The model of every block (sisr_x_block_model_fit: the segments, the continuous branch and
 * sisri_model_fit with the codec's defaults); fills everything in x but the plots. */
static int analyse(const explain_options *opt, const char *name, const sisr_skeleton *h,
                   const double *v, size_t n, xclip *x)
{
    int C = h->nchannels;
    size_t bf = opt->block_frames > 0 ? (size_t)opt->block_frames : EXPLAIN_BLOCK;
    x->h = h;
    x->dict = &S.dict->d;
    x->n = n;
    x->C = C;
    x->nblk = n ? (int)((n + bf - 1) / bf) : 0;
    size_t Cs = (size_t)(C ? C : 1), N = n * (size_t)C;
    x->cont = malloc((N ? N : 1) * sizeof *x->cont);
    x->blk = calloc((size_t)(x->nblk ? x->nblk : 1), sizeof *x->blk);
    x->ch_node = malloc(Cs * sizeof *x->ch_node);
    x->ch_weight = calloc(Cs, sizeof *x->ch_weight);
    x->ch_acts = calloc(Cs, sizeof *x->ch_acts);
    x->ch_sse = calloc(Cs, sizeof *x->ch_sse);
    x->ch_sig = calloc(Cs, sizeof *x->ch_sig);
    size_t bmax = n < bf ? n : bf;
    if (bmax == 0) bmax = 1;
    double *y = malloc((bmax ? bmax : 1) * sizeof *y);
    int32_t *times = NULL;
    size_t rcap = 0;
    int rc = SISR_E_NOMEM;
    if (!x->cont || !x->blk || !x->ch_node || !x->ch_weight || !x->ch_acts || !x->ch_sse ||
        !x->ch_sig || !y)
        goto done;
    for (int j = 0; j < h->nnodes; j++)
        for (int k = 0; k < h->nodes[j].nch; k++) x->ch_node[h->nodes[j].first_channel + k] = j;
    long long line_off = 0;
    for (int b = 0; b < x->nblk; b++) {
        xblock *B = &x->blk[b];
        B->start = (size_t)b * bf;
        B->n = n - B->start < bf ? n - B->start : bf;
        B->line_off = line_off;
        const double *vb = v + B->start * (size_t)C;
        rc = sisr_x_block_model_fit(h, vb, B->n, x->dict, &B->m);
        if (rc != SISR_OK) goto done;
        const sisr_x_block_model *m = &B->m;
        double *cb = x->cont + B->start * (size_t)C;
        memcpy(cb, m->cont, B->n * (size_t)C * sizeof *cb);
        line_off += (long long)m->M;
        x->nsegs += m->nseg;
        free(times);
        times = malloc((3 * m->M + 3 * (size_t)x->dict->len + 1) * sizeof *times);
        rc = SISR_E_NOMEM;
        if (!times) goto done;
        size_t block_acts = 0;
        for (int u = 0; u < m->nunits; u++) {
            size_t nt = 0;
            for (int j = 0; j < m->unit_size[u]; j++) {
                int c = m->unit_ch[3 * u + j];
                /* the signal the model approximates: the channel less its block mean */
                double mean = 0, sse = 0, ss = 0;
                for (size_t t = 0; t < B->n; t++) mean += cb[t * (size_t)C + (size_t)c];
                mean /= (double)B->n;
                rc = sisr_x_block_model_values(m, x->dict, c, y);
                if (rc != SISR_OK) goto done;
                rc = SISR_E_NOMEM;
                for (size_t t = 0; t < B->n; t++) {
                    double sv = cb[t * (size_t)C + (size_t)c] - mean;
                    ss += sv * sv;
                    sse += (sv - y[t]) * (sv - y[t]);
                }
                x->ch_sse[c] += sse;
                x->ch_sig[c] += ss;
                x->fit_sse += sse;
                x->sig_ss += ss;
                x->rot_samples += B->n;
                x->ch_acts[c] += m->natoms[c];
                for (size_t k = 0; k < m->natoms[c]; k++) {
                    const sisr_x_atom *a = &m->atoms[c][k];
                    times[nt++] = a->t;
                    for (int q = 0; q < a->nb; q++) {
                        xrow r;
                        r.ch = c;
                        r.t = B->line_off + a->t;
                        r.q = q;
                        r.frame = (double)B->start + line_frame(m, a->t);
                        r.frame = round(r.frame * 1000.0) / 1000.0;
                        r.basis = a->basis[q];
                        r.w = a->w[q];
                        x->ch_weight[c] += a->w[q];
                        if (add_row(x, &rcap, &r) != 0) goto done;
                    }
                }
            }
            qsort(times, nt, sizeof *times, cmp_i32);
            for (size_t k = 0; k < nt; k++) block_acts += k == 0 || times[k] != times[k - 1];
        }
        x->unit_acts += block_acts;
        if (opt->verbose)
            msg_info("%s: block %d: frames %zu..%zu, %d segment%s, %zu samples on the line, "
                     "%zu activations",
                     name, b, B->start, B->start + B->n - 1, m->nseg, m->nseg == 1 ? "" : "s",
                     m->M, block_acts);
    }
    if (x->nrows > 1) qsort(x->rows, x->nrows, sizeof *x->rows, cmp_row);
    rc = SISR_OK;
done:
    free(y);
    free(times);
    return rc;
}

/* ------------------------------------------------------------------ the clip's outputs */

static int write_segments(FILE *out, const void *ctx)
{
    const xclip *x = ctx;
    static const char *const cols[] = {"segment", "start_frame", "end_frame", "frames", "samples"};
    int r = csv_header(out, cols, 5);
    int s = 0;
    for (int b = 0; b < x->nblk && r == 0; b++) {
        const sisr_x_block_model *m = &x->blk[b].m;
        size_t f = x->blk[b].start;
        for (int k = 0; k < m->nseg && r == 0; k++, s++) {
            double row[5] = {s, (double)f, (double)(f + m->seg_frames[k]), m->seg_frames[k],
                             m->seg_samples[k]};
            r = csv_row(out, NULL, row, 5);
            f += m->seg_frames[k];
        }
    }
    return r;
}

static int write_activations(FILE *out, const void *ctx)
{
    const xclip *x = ctx;
    static const char *const cols[] = {"joint", "channel", "time_line", "time_frame", "basis",
                                       "weight"};
    int r = csv_header(out, cols, 6);
    for (size_t i = 0; i < x->nrows && r == 0; i++) {
        const xrow *w = &x->rows[i];
        double row[4] = {(double)w->t, w->frame, w->basis, w->w};
        r = csv_string(out, x->h->nodes[x->ch_node[w->ch]].name);
        if (r == 0 && fputc(',', out) == EOF) r = -1;
        if (r == 0) r = csv_string(out, CHANNEL_NAME[x->h->nodes[x->ch_node[w->ch]]
                                                         .ch[w->ch - x->h->nodes[x->ch_node[w->ch]]
                                                                         .first_channel]]);
        if (r == 0 && fputc(',', out) == EOF) r = -1;
        if (r == 0) r = csv_row(out, NULL, row, 4);
    }
    return r;
}

/* The channels to plot: the joints with the largest total weight (ties: the larger signal,
 * then file order), up to EXPLAIN_JOINTS; in each its most active rotation channel.  Joints
 * without activations only when no joint has any.  Returns the count. */
static int pick_channels(const xclip *x, int *out)
{
    const sisr_skeleton *h = x->h;
    int nrot_nodes = 0, active = 0;
    int *node = malloc((size_t)(h->nnodes ? h->nnodes : 1) * sizeof *node);
    double *w = malloc((size_t)(h->nnodes ? h->nnodes : 1) * sizeof *w);
    double *e = malloc((size_t)(h->nnodes ? h->nnodes : 1) * sizeof *e);
    int *best = malloc((size_t)(h->nnodes ? h->nnodes : 1) * sizeof *best);
    int count = 0;
    if (!node || !w || !e || !best) goto done;
    for (int j = 0; j < h->nnodes; j++) {
        const sisr_joint *nd = &h->nodes[j];
        double wj = 0, ej = 0;
        int bc = -1;
        for (int k = 0; k < nd->nch; k++) {
            if (!SISR_IS_ROT(nd->ch[k])) continue;
            int c = nd->first_channel + k;
            wj += x->ch_weight[c];
            ej += x->ch_sig[c];
            if (bc < 0 || x->ch_weight[c] > x->ch_weight[bc] ||
                (x->ch_weight[c] == x->ch_weight[bc] && x->ch_sig[c] > x->ch_sig[bc]))
                bc = c;
        }
        if (bc < 0) continue;
        node[nrot_nodes] = j;
        w[nrot_nodes] = wj;
        e[nrot_nodes] = ej;
        best[nrot_nodes++] = bc;
        active += wj > 0;
    }
    /* selection sort of the first few: stable, deterministic */
    for (int i = 0; i < nrot_nodes && count < EXPLAIN_JOINTS; i++) {
        int b = -1;
        for (int k = 0; k < nrot_nodes; k++) {
            if (node[k] < 0) continue;
            if (active && !(w[k] > 0)) continue;
            if (b < 0 || w[k] > w[b] || (w[k] == w[b] && e[k] > e[b])) b = k;
        }
        if (b < 0) break;
        out[count++] = best[b];
        node[b] = -1;
    }
done:
    free(node);
    free(w);
    free(e);
    free(best);
    return count;
}

/* Series of n points (x = i) with more than PLOT_MAX_POINTS points are reduced to the first
 * and last point of each of PLOT_MAX_POINTS / 2 columns' min and max, in order: the envelope a
 * plot of that width shows anyway. */
static size_t decimate(const double *y, size_t n, double *ox, double *oy)
{
    if (n <= PLOT_MAX_POINTS) {
        for (size_t i = 0; i < n; i++) {
            ox[i] = (double)i;
            oy[i] = y[i];
        }
        return n;
    }
    size_t cols = PLOT_MAX_POINTS / 2, k = 0;
    for (size_t c = 0; c < cols; c++) {
        size_t a = c * n / cols, b = (c + 1) * n / cols;
        size_t imin = a, imax = a;
        for (size_t i = a; i < b; i++) {
            if (y[i] < y[imin]) imin = i;
            if (y[i] > y[imax]) imax = i;
        }
        size_t first = imin < imax ? imin : imax, second = imin < imax ? imax : imin;
        ox[k] = (double)first;
        oy[k++] = y[first];
        if (second != first) {
            ox[k] = (double)second;
            oy[k++] = y[second];
        }
    }
    return k;
}

typedef struct {
    const xclip *x;
    const char *name;
    int nplot;
    const int *ch;
} svg_ctx;

/* The value of basis i of largest magnitude (its sign kept): a weight w adds a bump of about
 * w times this to the curve. */
static double basis_peak(const sisr_x_bases *d, int i)
{
    double p = 0;
    if (i < 0 || i >= d->n) return 0;
    for (int t = 0; t < d->len; t++) {
        double v = d->b[(size_t)i * (size_t)d->len + (size_t)t];
        if (fabs(v) > fabs(p)) p = v;
    }
    return p;
}

static svgplot *channel_plot(const xclip *x, const char *name, int c, double *sig, double *mod,
                             double *px, double *py, double *sx, double *sy)
{
    const sisr_skeleton *h = x->h;
    const sisr_joint *nd = &h->nodes[x->ch_node[c]];
    size_t n = x->n;
    int C = x->C;
    /* the channel less its block means, and the model, frame by frame */
    for (int b = 0; b < x->nblk; b++) {
        const xblock *B = &x->blk[b];
        double mean = 0;
        for (size_t t = 0; t < B->n; t++) mean += x->cont[(B->start + t) * (size_t)C + (size_t)c];
        mean /= (double)B->n;
        for (size_t t = 0; t < B->n; t++)
            sig[B->start + t] = x->cont[(B->start + t) * (size_t)C + (size_t)c] - mean;
    }
    /* activations of c: one stem per time (its K bases fire together), as high as the peak
     * it adds to the curve: the sum of weight x the basis's value of largest magnitude */
    size_t ns = 0;
    for (size_t i = 0; i < x->nrows; i++) {
        const xrow *r = &x->rows[i];
        if (r->ch != c) continue;
        double hgt = r->w * basis_peak(x->dict, r->basis);
        if (ns > 0 && x->rows[i - 1].ch == c && x->rows[i - 1].t == r->t) {
            sy[ns - 1] += hgt;
            continue;
        }
        sx[ns] = r->frame;
        sy[ns++] = hgt;
    }
    double xlo = 0, xhi = n > 1 ? (double)(n - 1) : 1;
    for (size_t i = 0; i < ns; i++) {
        if (sx[i] < xlo) xlo = floor(sx[i]);
        if (sx[i] > xhi) xhi = ceil(sx[i]);
    }
    char title[256];
    double rms = n ? sqrt(x->ch_sse[c] / (double)n) : 0;
    snprintf(title, sizeof title, "%.100s %s: %zu activation%s, fit RMS %.2f deg", nd->name,
             CHANNEL_NAME[nd->ch[c - nd->first_channel]], x->ch_acts[c],
             x->ch_acts[c] == 1 ? "" : "s", rms);
    /* the cuts as dashed lines, unless there are so many that they hide the curves (long
     * clips): then the block boundaries only */
    int ncuts = x->nsegs - x->nblk, draw_cuts = ncuts <= PLOT_MAX_CUTS;
    char xlabel[256];
    if (ncuts <= 0)
        snprintf(xlabel, sizeof xlabel, "frame (one segment: no cuts)");
    else if (draw_cuts)
        snprintf(xlabel, sizeof xlabel, "frame (dashed lines: segment cuts)");
    else
        snprintf(xlabel, sizeof xlabel,
                 "frame (dashed lines: block boundaries; the %d segment cuts are in "
                 "%.100s.segments.csv)", ncuts, name);
    svgplot *p = svgplot_new(title, xlabel, "angle (deg)", 0, 0);
    if (!p) return NULL;
    int r = 0;
    size_t k = decimate(sig, n, px, py);
    r |= svgplot_series(p, "original (mean removed)", px, py, k, SVGPLOT_LINE);
    /* the model, block by block (zero where a block has no activations for c) */
    for (int b = 0; b < x->nblk; b++) {
        const xblock *B = &x->blk[b];
        if (sisr_x_block_model_values(&B->m, x->dict, c, mod + B->start) != SISR_OK) {
            r = -1;
            break;
        }
    }
    k = decimate(mod, n, px, py);
    r |= svgplot_series(p, "model", px, py, k, SVGPLOT_LINE);
    r |= svgplot_series(p, "activation at the basis start: weight x basis peak (deg)", sx, sy, ns, SVGPLOT_STEMS);
    for (int b = 0; b < x->nblk; b++) {
        const xblock *B = &x->blk[b];
        size_t f = B->start;
        for (int s = 0; s < B->m.nseg; s++) {
            if (f > 0 && (draw_cuts || s == 0)) {
                char lab[32];
                if (s == 0) snprintf(lab, sizeof lab, "block %d", b);
                r |= svgplot_vline(p, (double)f, s == 0 ? lab : NULL);
            }
            f += B->m.seg_frames[s];
        }
    }
    r |= svgplot_range(p, xlo, xhi, NAN, NAN);
    if (r) {
        svgplot_free(p);
        return NULL;
    }
    return p;
}

static int write_clip_svg(FILE *out, const void *vctx)
{
    const svg_ctx *ctx = vctx;
    const xclip *x = ctx->x;
    size_t n = x->n;
    svgplot *plots[EXPLAIN_JOINTS] = {NULL};
    int r = 0, np = ctx->nplot;
    if (np == 0) {
        char title[256];
        snprintf(title, sizeof title, "%.200s: %s", ctx->name,
                 n == 0 ? "no frames" : "no rotation channels");
        plots[0] = svgplot_new(title, "frame", "angle (deg)", 0, 0);
        if (!plots[0]) return -1;
        r = svgplot_write(plots[0], out, 960, 300);
        svgplot_free(plots[0]);
        return r;
    }
    size_t nn = n ? n : 1;
    double *sig = malloc(nn * sizeof *sig), *mod = malloc(nn * sizeof *mod);
    double *px = malloc(nn * sizeof *px), *py = malloc(nn * sizeof *py);
    size_t smax = x->nrows ? x->nrows : 1;
    double *sx = malloc(smax * sizeof *sx), *sy = malloc(smax * sizeof *sy);
    if (!sig || !mod || !px || !py || !sx || !sy) r = -1;
    for (int i = 0; i < np && r == 0; i++) {
        plots[i] = channel_plot(x, ctx->name, ctx->ch[i], sig, mod, px, py, sx, sy);
        if (!plots[i]) r = -1;
    }
    if (r == 0) r = svgplot_grid_write(plots, np, 1, out, 1000, 300);
    for (int i = 0; i < np; i++) svgplot_free(plots[i]);
    free(sig);
    free(mod);
    free(px);
    free(py);
    free(sx);
    free(sy);
    return r;
}

/* ------------------------------------------------------------------ one operand */

/* The output name of PATH: its base name without ".bvh". */
static char *clip_name(const char *path)
{
    if (strcmp(path, "-") == 0) return strdup("stdin");
    size_t len = strlen(path);
    while (len > 1 && path[len - 1] == '/') len--;
    const char *base = path;
    for (size_t i = 0; i < len; i++)
        if (path[i] == '/' && i + 1 < len) base = path + i + 1;
    size_t bl = len - (size_t)(base - path);
    if (bl > 4 && strncasecmp(base + bl - 4, ".bvh", 4) == 0) bl -= 4;
    char *s = malloc(bl + 1);
    if (!s) return NULL;
    memcpy(s, base, bl);
    s[bl] = 0;
    return s;
}

static int name_taken(const char *name)
{
    if (strcmp(name, "dictionary") == 0) return 1;
    for (size_t i = 0; i < S.nnames; i++)
        if (strcmp(S.names[i], name) == 0) return 1;
    return 0;
}

void explain_one(const explain_options *opt, const char *path)
{
    if (!S.init && run_init(opt) != 0) S.failed = 1;
    if (S.failed) return;
    const char *dir = opt->dir;
    char *name = clip_name(path);
    if (!name) {
        oom(path);
        return;
    }
    if (name[0] == 0 || strcmp(name, ".") == 0 || strcmp(name, "..") == 0) {
        msg_error("%s: no usable output name", path);
        free(name);
        return;
    }
    if (name_taken(name)) {
        msg_error("%s: the outputs %s/%s.* are already taken by %s; rename the input", path, dir,
                  name, strcmp(name, "dictionary") == 0 ? "the dictionary" : "an earlier input");
        free(name);
        return;
    }

    FILE *f = stdin;
    if (strcmp(path, "-") != 0) {
        struct stat st;
        if (stat(path, &st) != 0) {
            msg_error("%s: %s", path, strerror(errno));
            free(name);
            return;
        }
        if (!S_ISREG(st.st_mode)) {
            msg_error("%s: not a regular file", path);
            free(name);
            return;
        }
        f = fopen(path, "rb");
        if (!f) {
            msg_error("%s: %s", path, strerror(errno));
            free(name);
            return;
        }
    }
    sisr_skeleton h;
    memset(&h, 0, sizeof h);
    double *v = NULL;
    size_t n = 0;
    int ok = read_clip(path, f, &h, &v, &n) == 0;
    if (f != stdin) fclose(f);
    xclip x;
    memset(&x, 0, sizeof x);
    if (ok) {
        int rc = analyse(opt, name, &h, v, n, &x);
        if (rc != SISR_OK) {
            msg_lib_error(path, rc, "", 0);
            ok = 0;
        }
    }
    free(v);
    int pick[EXPLAIN_JOINTS];
    int np = ok ? pick_channels(&x, pick) : 0;

    /* the outputs: the dictionary with the first clip, then the clip's three files */
    size_t fl = strlen(name) + 32;
    char *file = malloc(fl);
    if (ok && !file) {
        oom(path);
        ok = 0;
    }
    if (ok && ensure_dir(dir) != 0) ok = 0;
    if (ok && !S.dict_written) {
        if (write_output(dir, "dictionary.csv", write_dict_csv, &S.dict->d) != 0 ||
            write_output(dir, "dictionary.svg", write_dict_svg, &S.dict->d) != 0)
            ok = 0;
        else
            S.dict_written = 1;
    }
    if (ok) {
        snprintf(file, fl, "%s.segments.csv", name);
        ok = write_output(dir, file, write_segments, &x) == 0;
    }
    if (ok) {
        snprintf(file, fl, "%s.activations.csv", name);
        ok = write_output(dir, file, write_activations, &x) == 0;
    }
    if (ok) {
        svg_ctx sc = {&x, name, np, pick};
        snprintf(file, fl, "%s.svg", name);
        ok = write_output(dir, file, write_clip_svg, &sc) == 0;
    }
    if (ok) { /* remember the name (if this fails, only the duplicate check is lost) */
        char **nn = realloc(S.names, (S.nnames + 1) * sizeof *nn);
        if (nn) {
            S.names = nn;
            S.names[S.nnames] = strdup(name);
            if (S.names[S.nnames]) S.nnames++;
        }
    }
    if (ok && !opt->quiet) {
        int joints = 0, nrot = 0;
        for (int j = 0; j < h.nnodes; j++) {
            size_t a = 0;
            int r = 0;
            for (int k = 0; k < h.nodes[j].nch; k++) {
                if (!SISR_IS_ROT(h.nodes[j].ch[k])) continue;
                a += x.ch_acts[h.nodes[j].first_channel + k];
                r = 1;
            }
            joints += a > 0;
            nrot += r;
        }
        char fit[96], blocks[96] = "";
        if (x.rot_samples)
            snprintf(fit, sizeof fit, "model fit RMS %.2f deg (signal %.2f deg)",
                     sqrt(x.fit_sse / (double)x.rot_samples), sqrt(x.sig_ss / (double)x.rot_samples));
        else
            snprintf(fit, sizeof fit, "no rotation channels to model");
        const char *short_note = n < 16 && x.rot_samples ? " (too short for the model)" : "";
        if (x.nblk > 1)
            snprintf(blocks, sizeof blocks, " in %d blocks of %zu", x.nblk,
                     opt->block_frames > 0 ? (size_t)opt->block_frames : (size_t)EXPLAIN_BLOCK);
        msg_info("%s: %zu frames%s, %d segment%s, %zu activation%s%s on %d of %d joints, %s -> "
                 "%s/%s.svg",
                 name, n, blocks, x.nsegs, x.nsegs == 1 ? "" : "s", x.unit_acts,
                 x.unit_acts == 1 ? "" : "s", short_note, joints, nrot, fit, dir, name);
    }
    free(file);
    free(name);
    xclip_free(&x);
    sisr_motion clip = {h, 0, NULL};
    sisr_motion_free(&clip);
}
