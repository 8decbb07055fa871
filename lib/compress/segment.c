/*
 * segment.c - action segmentation and speed normalisation (segment.h has the algorithm
 * and the parameters).  Encoder-only: the decoder never segments, it only resamples back to
 * the frame count it reads from the stream (resample.c).
 */
#include "fft.h"
#include "segment.h"

#include <fftw3.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define SEG_MAX_DIM 8
/* Below this many frames there is no room for the 5-point jerk stencil and a cut between
 * two instances: the clip is one segment. */
#define SEG_MIN_FRAMES 8

void sisri_seg_params_default(seg_params *p)
{
    /* Chosen on the synthetic clips of tests/lib/compress/test_segment.c and on corpus clips at 30,
     * 60 and 120 fps (walks, runs, jumping jacks), where they give one segment per step
     * (walk ~0.55 s, slow walk 0.70 s, brisk walk 0.40 s, run 0.38-0.45 s) and the result
     * changes little when epsilon, min_gap or active_frac move by +-20-50%.
     * smooth_hz: joint motion is below ~6 Hz and the jerk multiplies noise by f^3 (4 Hz
     * starts to merge running steps, 8 Hz splits slow walks).  env_hz: the envelope maxima
     * must follow events ~0.35 s apart (running steps); at 2.5-3 Hz they merge.
     * epsilon: the extrema of one breaking pose spread over tens of milliseconds across
     * joints.  min_support 0.5: a breaking pose is a whole-body event.  min_prominence 0.1:
     * 0.05 lets ripples through, 0.2 drops real steps. */
    p->smooth_hz = 6.0;
    p->smooth_order = 4;
    p->env_hz = 4.0;
    p->env_order = 2;
    p->epsilon = 0.1;
    p->min_support = 0.5;
    p->min_gap = 0.25;
    p->active_frac = 0.05;
    p->min_prominence = 0.1;
    p->target_len = 100.0;
    p->keep_env = 0;
}

void sisri_seg_result_free(seg_result *r)
{
    if (!r) return;
    free(r->cuts);
    free(r->segs);
    free(r->clusters);
    free(r->env);
    free(r->active);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ quaternions */

static void quat_mul(const double a[4], const double b[4], double out[4])
{
    double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    out[0] = w;
    out[1] = x;
    out[2] = y;
    out[3] = z;
}

void sisri_seg_quat_from_euler(const int *axis, const double *deg, int nrot, double q[4])
{
    /* Hamilton product in channel order: the matrix of q1 q2 q3 is R1 R2 R3, the BVH
     * composition of the channels as listed. */
    double acc[4] = {1.0, 0.0, 0.0, 0.0};
    for (int i = 0; i < nrot; i++) {
        double half = deg[i] * (M_PI / 360.0);
        double r[4] = {cos(half), 0.0, 0.0, 0.0};
        r[1 + (axis[i] % 3)] = sin(half);
        double t[4];
        quat_mul(acc, r, t);
        memcpy(acc, t, sizeof acc);
    }
    memcpy(q, acc, sizeof acc);
}

int sisri_seg_joint_quats(const bvh_header *h, const double *frames, size_t n, int node, double *q)
{
    const bvh_node *nd = &h->nodes[node];
    int axis[6], idx[6], nrot = 0;
    for (int c = 0; c < nd->nch && c < 6; c++) {
        if (!BVH_IS_ROT(nd->ch[c])) continue;
        axis[nrot] = BVH_AXIS(nd->ch[c]);
        idx[nrot] = nd->first_channel + c;
        nrot++;
    }
    const size_t nc = (size_t)h->nchannels;
    for (size_t t = 0; t < n; t++) {
        double deg[6];
        for (int i = 0; i < nrot; i++) deg[i] = frames[t * nc + (size_t)idx[i]];
        double *qt = q + 4 * t;
        sisri_seg_quat_from_euler(axis, deg, nrot, qt);
        if (t > 0) {
            /* q and -q are the same rotation: keep the series continuous so that the jerk
             * sees the motion, not the double cover (or an Euler angle wrapping by 360) */
            const double *qp = qt - 4;
            double dot = qt[0] * qp[0] + qt[1] * qp[1] + qt[2] * qp[2] + qt[3] * qp[3];
            if (dot < 0.0)
                for (int c = 0; c < 4; c++) qt[c] = -qt[c];
        }
    }
    return nrot;
}

/* ------------------------------------------------------------------ Butterworth */

int sisri_seg_butter_design(seg_butter *f, int order, double fc, double fs)
{
    if ((order != 2 && order != 4) || !(fs > 0.0) || !(fc > 0.0) || !(fc < 0.5 * fs) ||
        !isfinite(fs))
        return SISR_E_PARAM;
    memset(f, 0, sizeof *f);
    f->nsec = order / 2;
    f->period = fs / fc;
    /* bilinear transform with the cut-off pre-warped, so that the digital gain at fc is
     * exactly the analogue prototype's 1/sqrt(2) */
    double k = tan(M_PI * fc / fs);
    for (int s = 0; s < f->nsec; s++) {
        /* the analogue Butterworth pole pairs: theta = pi (2s + 1) / (2 order), Q = 1 / (2
         * cos theta) (order 2: Q = 0.7071; order 4: 0.5412 and 1.3066) */
        double theta = M_PI * (2.0 * s + 1.0) / (2.0 * order);
        double qf = 1.0 / (2.0 * cos(theta));
        double norm = 1.0 / (1.0 + k / qf + k * k);
        f->b[s][0] = k * k * norm;
        f->b[s][1] = 2.0 * f->b[s][0];
        f->b[s][2] = f->b[s][0];
        f->a[s][0] = 1.0;
        f->a[s][1] = 2.0 * (k * k - 1.0) * norm;
        f->a[s][2] = (1.0 - k / qf + k * k) * norm;
    }
    return SISR_OK;
}

void sisri_seg_butter_filter(const seg_butter *f, double *x, size_t n)
{
    if (n == 0) return;
    for (int s = 0; s < f->nsec; s++) {
        const double *b = f->b[s], *a = f->a[s];
        /* transposed direct form II, started in the steady state of a constant input x[0]
         * (each section has unit DC gain, so every section sees x[0]): no start-up
         * transient from an implicit zero history */
        double u = x[0];
        double z2 = (b[2] - a[2]) * u;
        double z1 = (b[1] - a[1]) * u + z2;
        for (size_t t = 0; t < n; t++) {
            double in = x[t];
            double y = b[0] * in + z1;
            z1 = b[1] * in - a[1] * y + z2;
            z2 = b[2] * in - a[2] * y;
            x[t] = y;
        }
    }
}

static void reverse(double *x, size_t n)
{
    for (size_t i = 0, j = n; i + 1 < j; i++, j--) {
        double t = x[i];
        x[i] = x[j - 1];
        x[j - 1] = t;
    }
}

/* Reflection length: three periods of the cut-off, where the impulse response has died
 * down, but no more than the signal offers. */
static size_t filtfilt_pad(const seg_butter *f, size_t n)
{
    double p = ceil(3.0 * f->period);
    size_t pad = p > 1e9 ? (size_t)1000000000 : (size_t)p;
    if (pad > n - 1) pad = n - 1;
    return pad;
}

/* filtfilt with a caller-provided work area of n + 2 * filtfilt_pad(f, n) doubles. */
static void filtfilt_work(const seg_butter *f, double *x, size_t n, double *w)
{
    if (n == 0) return;
    size_t pad = filtfilt_pad(f, n);
    /* odd reflection about the end values keeps the signal and its slope continuous, so
     * the filter does not see a step at either end */
    for (size_t k = 1; k <= pad; k++) {
        w[pad - k] = 2.0 * x[0] - x[k];
        w[pad + n - 1 + k] = 2.0 * x[n - 1] - x[n - 1 - k];
    }
    memcpy(w + pad, x, n * sizeof *x);
    size_t len = n + 2 * pad;
    sisri_seg_butter_filter(f, w, len);
    reverse(w, len);
    sisri_seg_butter_filter(f, w, len);
    reverse(w, len);
    memcpy(x, w + pad, n * sizeof *x);
}

int sisri_seg_butter_filtfilt(const seg_butter *f, double *x, size_t n)
{
    if (n == 0) return SISR_OK;
    double *w = malloc((n + 2 * filtfilt_pad(f, n)) * sizeof *w);
    if (!w) return SISR_E_NOMEM;
    filtfilt_work(f, x, n, w);
    free(w);
    return SISR_OK;
}

/* ------------------------------------------------------------------ Hilbert envelope */

/* One FFTW plan pair for the even extension of length 2n, reused for every joint. */
typedef struct {
    size_t n, len, nbins;
    double *re;
    fftw_complex *spec;
    fftw_plan fwd, inv;
} hilbert_ctx;

static void hilbert_free(hilbert_ctx *c)
{
    sisri_fft_destroy(c->fwd);
    sisri_fft_destroy(c->inv);
    fftw_free(c->re);
    fftw_free(c->spec);
    memset(c, 0, sizeof *c);
}

static int hilbert_init(hilbert_ctx *c, size_t n)
{
    memset(c, 0, sizeof *c);
    if (n > (size_t)INT32_MAX / 2) return SISR_E_PARAM; /* FFTW's int sizes */
    c->n = n;
    c->len = 2 * n;
    c->nbins = c->len / 2 + 1;
    c->re = fftw_malloc(c->len * sizeof *c->re);
    c->spec = fftw_malloc(c->nbins * sizeof *c->spec);
    if (!c->re || !c->spec) {
        hilbert_free(c);
        return SISR_E_NOMEM;
    }
    /* FFTW_ESTIMATE: no measurement, so the plan (and the result) does not depend on
     * timing, and planning costs microseconds */
    c->fwd = sisri_fft_plan_r2c((int)c->len, c->re, c->spec);
    c->inv = sisri_fft_plan_c2r((int)c->len, c->spec, c->re);
    if (!c->fwd || !c->inv) {
        hilbert_free(c);
        return SISR_E_NOMEM;
    }
    return SISR_OK;
}

static void hilbert_run(hilbert_ctx *c, const double *x, double *env)
{
    size_t n = c->n, len = c->len;
    for (size_t t = 0; t < n; t++) {
        c->re[t] = x[t];
        c->re[len - 1 - t] = x[t];
    }
    fftw_execute(c->fwd);
    /* The analytic signal is x + i H(x): its spectrum is X doubled at positive and zeroed at
     * negative frequencies.  Its imaginary part H(x) has the spectrum -i sgn(f) X(f), which
     * is Hermitian, so a real inverse (c2r) of the half spectrum times -i (DC and Nyquist
     * zeroed) gives H(x) directly; x itself we have.  (Doubling and zeroing, then c2r,
     * would return only the real part, i.e. x.) */
    c->spec[0][0] = c->spec[0][1] = 0.0;
    for (size_t k = 1; k < c->nbins; k++) {
        double re = c->spec[k][0], im = c->spec[k][1];
        c->spec[k][0] = im;   /* (re + i im) * (-i) = im - i re */
        c->spec[k][1] = -re;
    }
    c->spec[c->nbins - 1][0] = c->spec[c->nbins - 1][1] = 0.0; /* Nyquist (len is even) */
    fftw_execute(c->inv); /* c2r destroys spec; we do not need it again */
    const double scale = 1.0 / (double)len; /* FFTW's transforms are unnormalised */
    for (size_t t = 0; t < n; t++) {
        double hx = c->re[t] * scale;
        double v = x[t];
        env[t] = sqrt(v * v + hx * hx);
    }
}

int sisri_seg_hilbert_envelope(const double *x, size_t n, double *env)
{
    if (n == 0) return SISR_OK;
    hilbert_ctx c;
    int rc = hilbert_init(&c, n);
    if (rc != SISR_OK) return rc;
    /* x may alias env: hilbert_run copies x into its buffer before writing env, and reads
     * x[t] only before writing env[t] */
    hilbert_run(&c, x, env);
    hilbert_free(&c);
    return SISR_OK;
}

/* ------------------------------------------------------------------ extrema */

typedef struct {
    double t;              /* frames, refined between samples */
    int joint;
} extremum;

static int extremum_cmp(const void *pa, const void *pb)
{
    const extremum *a = pa, *b = pb;
    if (a->t != b->t) return a->t < b->t ? -1 : 1;
    return (a->joint > b->joint) - (a->joint < b->joint);
}

/* Local maxima of e[0..n) with prominence >= minprom * height, appended to out. */
static size_t find_maxima(const double *e, size_t n, double minprom, int joint, extremum *out)
{
    size_t cnt = 0;
    for (size_t t = 1; t + 1 < n; t++) {
        if (!(e[t] > e[t - 1] && e[t] >= e[t + 1])) continue;
        /* prominence: the peak's height above the higher of the two lowest points between it
         * and the nearest higher sample on either side (or the clip end) */
        double lmin = e[t], rmin = e[t];
        for (size_t j = t; j-- > 0;) {
            if (e[j] > e[t]) break;
            if (e[j] < lmin) lmin = e[j];
        }
        for (size_t j = t + 1; j < n; j++) {
            if (e[j] > e[t]) break;
            if (e[j] < rmin) rmin = e[j];
        }
        double base = lmin > rmin ? lmin : rmin;
        if (e[t] - base < minprom * e[t] || !(e[t] > 0.0)) continue;
        /* parabolic refinement through the three samples: the cut is a mean of extrema
         * times, so sub-frame positions make it less biased by the frame grid */
        double den = e[t - 1] - 2.0 * e[t] + e[t + 1];
        double dt = den < 0.0 ? 0.5 * (e[t - 1] - e[t + 1]) / den : 0.0;
        if (dt > 0.5) dt = 0.5;
        if (dt < -0.5) dt = -0.5;
        out[cnt].t = (double)t + dt;
        out[cnt].joint = joint;
        cnt++;
    }
    return cnt;
}

/* ------------------------------------------------------------------ alignment */

/* A cluster is a run [lo, hi) of the time-sorted extrema, named by lo. */
typedef struct {
    int hi, prev, next;    /* prev/next: lo of the neighbouring live clusters, -1 at the ends */
    int alive;
    unsigned version;      /* bumped on every merge, to recognise stale heap entries */
    double sum;            /* sum of times */
    double spd;            /* sum of pairwise distances */
} cluster;

typedef struct {
    double cost;           /* APD of the union */
    int left, right;
    unsigned vl, vr;
} merge_cand;

/* Heap order: smaller cost first, then the earlier cluster (a total order on the live
 * candidates, so the merge sequence is deterministic). */
static int cand_less(const merge_cand *a, const merge_cand *b)
{
    if (a->cost != b->cost) return a->cost < b->cost;
    return a->left < b->left;
}

typedef struct {
    merge_cand *v;
    size_t n, cap;
} cand_heap;

static int heap_push(cand_heap *h, merge_cand c)
{
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 64;
        merge_cand *v = realloc(h->v, cap * sizeof *v);
        if (!v) return SISR_E_NOMEM;
        h->v = v;
        h->cap = cap;
    }
    size_t i = h->n++;
    h->v[i] = c;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!cand_less(&h->v[i], &h->v[p])) break;
        merge_cand t = h->v[i];
        h->v[i] = h->v[p];
        h->v[p] = t;
        i = p;
    }
    return SISR_OK;
}

static merge_cand heap_pop(cand_heap *h)
{
    merge_cand top = h->v[0];
    h->v[0] = h->v[--h->n];
    size_t i = 0;
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, m = i;
        if (l < h->n && cand_less(&h->v[l], &h->v[m])) m = l;
        if (r < h->n && cand_less(&h->v[r], &h->v[m])) m = r;
        if (m == i) break;
        merge_cand t = h->v[i];
        h->v[i] = h->v[m];
        h->v[m] = t;
        i = m;
    }
    return top;
}

typedef struct {
    const extremum *ex;
    cluster *cl;
    unsigned *mark;        /* per joint: the stamp of the last disjointness check */
    unsigned stamp;
    cand_heap heap;
} aligner;

/* Push the candidate merge of cluster a with its right neighbour, unless the two share a
 * joint (an alignment takes one extremum per joint) or there is no neighbour. */
static int push_merge(aligner *al, int a)
{
    cluster *ca = &al->cl[a];
    int b = ca->next;
    if (b < 0) return SISR_OK;
    cluster *cb = &al->cl[b];
    al->stamp++;
    for (int i = a; i < ca->hi; i++) al->mark[al->ex[i].joint] = al->stamp;
    for (int i = b; i < cb->hi; i++)
        if (al->mark[al->ex[i].joint] == al->stamp) return SISR_OK;
    double na = (double)(ca->hi - a), nb = (double)(cb->hi - b);
    /* every time of a is <= every time of b (runs of a sorted list), so the cross pairs
     * add sum_b (t_b - t_a) = na * sum(b) - nb * sum(a) */
    double spd = ca->spd + cb->spd + na * cb->sum - nb * ca->sum;
    double m = na + nb;
    merge_cand c = {spd / (0.5 * m * (m - 1.0)), a, b, ca->version, cb->version};
    return heap_push(&al->heap, c);
}

/* Agglomerative clustering of ex[0..next) (sorted) until the cheapest admissible merge has
 * an average pairwise distance above eps.  cl[lo] describes the live clusters. */
static int align_extrema(aligner *al, int nex, double eps)
{
    cluster *cl = al->cl;
    for (int i = 0; i < nex; i++) {
        cl[i].hi = i + 1;
        cl[i].prev = i - 1;
        cl[i].next = i + 1 < nex ? i + 1 : -1;
        cl[i].alive = 1;
        cl[i].version = 0;
        cl[i].sum = al->ex[i].t;
        cl[i].spd = 0.0;
    }
    for (int i = 0; i < nex; i++) {
        int rc = push_merge(al, i);
        if (rc != SISR_OK) return rc;
    }
    while (al->heap.n > 0) {
        merge_cand c = heap_pop(&al->heap);
        cluster *a = &cl[c.left], *b = &cl[c.right];
        if (!a->alive || !b->alive || a->version != c.vl || b->version != c.vr ||
            a->next != c.right)
            continue; /* stale: one side has merged since */
        if (c.cost > eps) break; /* the paper's stopping rule */
        double na = (double)(a->hi - c.left), nb = (double)(b->hi - c.right);
        a->spd = a->spd + b->spd + na * b->sum - nb * a->sum;
        a->sum += b->sum;
        a->hi = b->hi;
        a->next = b->next;
        if (b->next >= 0) cl[b->next].prev = c.left;
        b->alive = 0;
        a->version++;
        int rc = push_merge(al, c.left);
        if (rc == SISR_OK && a->prev >= 0) rc = push_merge(al, a->prev);
        if (rc != SISR_OK) return rc;
    }
    return SISR_OK;
}

typedef struct {
    double t;              /* mean time, frames */
    double apd;
    int support;           /* joints */
    int index;             /* in r->clusters, or -1 */
} cut_cand;

static int cut_cand_cmp(const void *pa, const void *pb)
{
    const cut_cand *a = pa, *b = pb;
    if (a->support != b->support) return a->support > b->support ? -1 : 1;
    if (a->apd != b->apd) return a->apd < b->apd ? -1 : 1;
    if (a->t != b->t) return a->t < b->t ? -1 : 1;
    return 0;
}

static int int_cmp(const void *pa, const void *pb)
{
    int a = *(const int *)pa, b = *(const int *)pb;
    return (a > b) - (a < b);
}

/* ------------------------------------------------------------------ driver */

static int params_ok(const seg_params *p)
{
    return (p->smooth_order == 2 || p->smooth_order == 4) &&
           (p->env_order == 2 || p->env_order == 4) && p->smooth_hz > 0.0 &&
           isfinite(p->smooth_hz) && p->env_hz > 0.0 && isfinite(p->env_hz) &&
           p->epsilon >= 0.0 && isfinite(p->epsilon) && p->min_support >= 0.0 &&
           p->min_support <= 1.0 && p->min_gap >= 0.0 && isfinite(p->min_gap) &&
           p->active_frac >= 0.0 && p->active_frac <= 1.0 && p->min_prominence >= 0.0 &&
           p->min_prominence <= 1.0 && p->target_len > 0.0 && isfinite(p->target_len);
}

/* Segments, average length and factor from the sorted cuts already in r. */
static int finish_result(seg_result *r, size_t n, double target_len)
{
    r->nsegs = r->ncuts + 1;
    r->segs = malloc((size_t)r->nsegs * sizeof *r->segs);
    if (!r->segs) return SISR_E_NOMEM;
    for (int i = 0; i < r->nsegs; i++) {
        int s = i == 0 ? 0 : r->cuts[i - 1];
        int e = i == r->ncuts ? (int)n : r->cuts[i];
        r->segs[i].start = s;
        r->segs[i].end = e;
        r->segs[i].len = e - s;
    }
    if (r->ncuts >= 2) {
        /* interior segments only: the first and last are cut off by the clip's ends */
        double sum = 0.0;
        for (int i = 1; i < r->nsegs - 1; i++) sum += r->segs[i].len;
        r->avg_len = sum / (double)(r->nsegs - 2);
    } else if (r->ncuts == 1) {
        /* a partial instance is shorter than a whole one */
        int a = r->segs[0].len, b = r->segs[1].len;
        r->avg_len = a > b ? a : b;
    } else {
        r->avg_len = (double)n;
    }
    r->factor = target_len / r->avg_len;
    return SISR_OK;
}

int sisri_seg_analyze_series(const double *x, int nseries, int dim, size_t n, double frame_time,
                       const seg_params *p, seg_result *r)
{
    seg_params defp;
    if (!r) return SISR_E_PARAM;
    memset(r, 0, sizeof *r);
    if (!p) {
        sisri_seg_params_default(&defp);
        p = &defp;
    }
    if (nseries < 0 || dim < 1 || dim > SEG_MAX_DIM || !(frame_time > 0.0) ||
        !isfinite(frame_time) || !params_ok(p) || (n > 0 && nseries > 0 && !x) ||
        n > (size_t)INT32_MAX / 4)
        return SISR_E_PARAM;
    /* extrema are counted in ints: at most one per two frames per series */
    if ((uint64_t)nseries * (uint64_t)(n / 2 + 1) > (uint64_t)INT32_MAX) return SISR_E_LIMIT;
    r->nseries = nseries;
    if (n == 0) {
        r->factor = 1.0;
        return SISR_OK;
    }
    if (n < SEG_MIN_FRAMES || nseries == 0) return finish_result(r, n, p->target_len);

    const double fs = 1.0 / frame_time;
    seg_butter fsm, fenv;
    /* cut-offs above 0.45 fs are clamped: the bilinear transform needs fc < fs / 2, and a
     * 30 fps clip has little above 13 Hz anyway */
    double fc_sm = p->smooth_hz < 0.45 * fs ? p->smooth_hz : 0.45 * fs;
    double fc_env = p->env_hz < 0.45 * fs ? p->env_hz : 0.45 * fs;
    if (sisri_seg_butter_design(&fsm, p->smooth_order, fc_sm, fs) != SISR_OK ||
        sisri_seg_butter_design(&fenv, p->env_order, fc_env, fs) != SISR_OK)
        return SISR_E_PARAM;

    int rc = SISR_E_NOMEM;
    size_t pad = filtfilt_pad(&fsm, n), pad2 = filtfilt_pad(&fenv, n);
    if (pad2 > pad) pad = pad2;
    const size_t ns = (size_t)nseries;
    double *work = malloc((n + 2 * pad) * sizeof *work);
    double *sm = malloc((size_t)dim * n * sizeof *sm);
    double *env = malloc(ns * n * sizeof *env);
    double *mean = malloc(ns * sizeof *mean);
    extremum *ex = NULL;
    cluster *cl = NULL;
    cut_cand *cand = NULL;
    aligner al;
    memset(&al, 0, sizeof al);
    hilbert_ctx hc;
    memset(&hc, 0, sizeof hc);
    if (!work || !sm || !env || !mean) goto done;
    if ((rc = hilbert_init(&hc, n)) != SISR_OK) goto done;

    /* steps 2 and 3 per series: smooth, jerk, envelope, smooth the envelope */
    double maxmean = 0.0;
    for (size_t s = 0; s < ns; s++) {
        for (int c = 0; c < dim; c++) {
            double *col = sm + (size_t)c * n;
            for (size_t t = 0; t < n; t++) col[t] = x[(s * n + t) * (size_t)dim + (size_t)c];
            filtfilt_work(&fsm, col, n, work);
        }
        double *J = env + s * n;
        for (size_t t = 2; t + 2 < n; t++) {
            double acc = 0.0;
            for (int c = 0; c < dim; c++) {
                const double *col = sm + (size_t)c * n;
                double d3 = 0.5 * ((col[t + 2] - 2.0 * col[t + 1]) + (2.0 * col[t - 1] - col[t - 2]));
                acc += d3 * d3;
            }
            J[t] = sqrt(acc);
        }
        J[0] = J[1] = J[2];
        J[n - 1] = J[n - 2] = J[n - 3];
        hilbert_run(&hc, J, J);
        filtfilt_work(&fenv, J, n, work);
        double sum = 0.0;
        for (size_t t = 0; t < n; t++) sum += J[t];
        mean[s] = sum / (double)n;
        if (mean[s] > maxmean) maxmean = mean[s];
    }

    /* step 4: active series and their extrema (at most one per two frames each) */
    ex = malloc((ns * (n / 2 + 1)) * sizeof *ex);
    if (!ex) goto done;
    int nex = 0;
    if (p->keep_env) {
        r->active = calloc(ns, 1);
        if (!r->active) goto done;
    }
    for (size_t s = 0; s < ns; s++) {
        if (!(maxmean > 0.0) || mean[s] < p->active_frac * maxmean) continue;
        r->nactive++;
        if (r->active) r->active[s] = 1;
        nex += (int)find_maxima(env + s * n, n, p->min_prominence, (int)s, ex + nex);
    }
    r->nextrema = nex;
    qsort(ex, (size_t)nex, sizeof *ex, extremum_cmp);

    /* step 5: alignment */
    cl = malloc(((size_t)nex + 1) * sizeof *cl);
    al.mark = calloc(ns, sizeof *al.mark);
    if (!cl || !al.mark) goto done;
    al.ex = ex;
    al.cl = cl;
    if ((rc = align_extrema(&al, nex, p->epsilon / frame_time)) != SISR_OK) goto done;
    rc = SISR_E_NOMEM;

    /* step 6: supported clusters become cuts, strongest first, min_gap apart */
    int need = (int)ceil(p->min_support * r->nactive - 1e-9);
    if (need < 1) need = 1;
    cand = malloc(((size_t)nex + 1) * sizeof *cand);
    r->cuts = malloc(((size_t)nex + 1) * sizeof *r->cuts);
    r->clusters = malloc(((size_t)nex + 1) * sizeof *r->clusters);
    if (!cand || !r->cuts || !r->clusters) goto done;
    int ncand = 0;
    for (int i = 0; i < nex; i = cl[i].hi) {
        int m = cl[i].hi - i;
        double t = cl[i].sum / m;
        double apd = m > 1 ? cl[i].spd / (0.5 * m * (m - 1.0)) : 0.0;
        int idx = -1;
        if (m >= 2) {
            idx = r->nclusters++;
            r->clusters[idx] = (seg_cluster){t, apd, m, 0};
        }
        if (m < need) continue;
        cand[ncand] = (cut_cand){t, apd, m, idx};
        ncand++;
    }
    qsort(cand, (size_t)ncand, sizeof *cand, cut_cand_cmp);
    double gap = p->min_gap / frame_time;
    if (gap < 1.0) gap = 1.0; /* two cuts in one frame would make an empty segment */
    double tmax = (double)(n - 1) - gap;
    double *acc_t = malloc(((size_t)ncand + 1) * sizeof *acc_t);
    if (!acc_t) goto done;
    int nacc = 0;
    for (int i = 0; i < ncand; i++) {
        double t = cand[i].t;
        if (t < gap || t > tmax) continue;
        int ok = 1;
        for (int j = 0; j < nacc && ok; j++)
            if (fabs(acc_t[j] - t) < gap) ok = 0;
        if (!ok) continue;
        acc_t[nacc++] = t;
        if (cand[i].index >= 0) r->clusters[cand[i].index].accepted = 1;
    }
    for (int j = 0; j < nacc; j++) r->cuts[j] = (int)floor(acc_t[j] + 0.5);
    free(acc_t);
    r->ncuts = nacc;
    qsort(r->cuts, (size_t)nacc, sizeof *r->cuts, int_cmp);
    rc = finish_result(r, n, p->target_len);
    if (rc == SISR_OK && p->keep_env) {
        r->env = env; /* handed over */
        env = NULL;
    }

done:
    free(work);
    free(sm);
    free(env);
    free(mean);
    free(ex);
    free(cl);
    free(cand);
    free(al.mark);
    free(al.heap.v);
    hilbert_free(&hc);
    return rc;
}

int sisri_seg_analyze_bvh(const bvh_header *h, const double *frames, size_t n, const seg_params *p,
                    seg_result *r)
{
    if (!r) return SISR_E_PARAM;
    memset(r, 0, sizeof *r);
    if (!h || (n > 0 && !frames) || n > (size_t)INT32_MAX / 4) return SISR_E_PARAM;
    int ns = 0;
    for (int j = 0; j < h->nnodes; j++) {
        const bvh_node *nd = &h->nodes[j];
        for (int c = 0; c < nd->nch; c++)
            if (BVH_IS_ROT(nd->ch[c])) {
                ns++;
                break;
            }
    }
    double *q = malloc(((size_t)ns * n + 1) * 4 * sizeof *q);
    if (!q) return SISR_E_NOMEM;
    int s = 0;
    for (int j = 0; j < h->nnodes && s < ns; j++) {
        const bvh_node *nd = &h->nodes[j];
        int has = 0;
        for (int c = 0; c < nd->nch; c++) has |= BVH_IS_ROT(nd->ch[c]);
        if (!has) continue;
        sisri_seg_joint_quats(h, frames, n, j, q + (size_t)s * n * 4);
        s++;
    }
    int rc = sisri_seg_analyze_series(q, ns, 4, n, h->frame_time, p, r);
    free(q);
    return rc;
}
