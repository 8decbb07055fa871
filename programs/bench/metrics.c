/*
 * metrics.c - bench_metrics (bench.h): the errors of a decoded clip against the original, the
 * same for every codec (../shared/BASELINES.md "Metrics").
 *
 *   rotation channels  wrap-aware |a - b| (min over k of |a - b + 360 k|), degrees
 *   geodesic           angle of R_o^T R_d for every node with rotation channels, where R is
 *                      the local rotation R1 R2 R3 in CHANNELS order (fk.c's convention),
 *                      computed from unit quaternions as 2 atan2(|v|, |w|) of q_o* q_d, which
 *                      keeps full precision for small angles (acos of a trace near 3 does not)
 *   position channels  |a - b|, file units
 *   forward kinematics distance between the world positions (bench_fk) of every node, end
 *                      sites included, file units (sisr-bench reports them in cm:
 *                      bench_errors_in_cm)
 *   shell (ACL)        for every node that is not an end site, the points pos + R_world (3,0,0),
 *                      (0,3,0), (0,0,3): their distance between original and decoded; max and
 *                      99th percentile
 *
 * The 99th percentile is the nearest-rank one: the k-th smallest of the N = frames x joints x 3
 * shell distances with k = ceil(0.99 N), i.e. the smallest value that at least 99 % of the
 * values do not exceed.  It is exact, found without holding all N values when N is large:
 *
 *   A non-negative double's IEEE bit pattern, read as a uint64, orders like the double.  If N
 *   is at most the candidate budget (max(65536, N / 16) values) the main pass keeps every key
 *   and a quickselect (three-way partition, median-of-3 pivot) picks the k-th.  Otherwise the
 *   main pass counts the keys in a histogram of their top 16 bits, which locates the bin of the
 *   k-th value and its rank inside the bin; a further pass over the clip (forward kinematics
 *   again, shell distances only) either collects that bin's keys, if they fit the budget, and
 *   selects among them, or refines the bin with a histogram of the next 16 bits (at most 4
 *   levels: after 64 bits the key is known).  A pass that finds all the keys of the bin equal
 *   stops there.  Memory: a 65536-entry histogram plus at most max(65536, N / 16) keys, i.e.
 *   N / 2 bytes instead of 8 N for 12 M points; typical clips need one extra pass.
 *
 * Inputs are checked: NaN or infinite values in o or d, or a header whose channels do not fit
 * its channel count (or whose parents do not come first), give SISR_E_PARAM with *e zeroed,
 * and so does a result that is not finite (values so large that the kinematics overflow).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "sisr.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)
#define RAD_PER_DEG (3.14159265358979323846 / 180.0)
#define SHELL_DIST 3.0

/* ------------------------------------------------------------------ helpers */

/* min over k of |a - b + 360 k| */
static double wrap_err(double a, double b)
{
    double x = fabs(fmod(a - b, 360.0)); /* in [0, 360) */
    return x > 180.0 ? 360.0 - x : x;
}

/* r = a b (Hamilton, w first); r may not alias a or b */
static void quat_mul(const double *a, const double *b, double *r)
{
    r[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    r[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    r[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    r[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* The local rotation of node nd in frame f as a unit quaternion: q1 q2 q3 over the rotation
 * channels in file order, the same rotation as fk.c's R1 R2 R3.  Returns the number of
 * rotation channels. */
static int local_quat(const sisr_joint *nd, const double *f, double *q)
{
    int nrot = 0;
    q[0] = 1.0;
    q[1] = q[2] = q[3] = 0.0;
    for (int k = 0; k < nd->nch; k++) {
        int kind = nd->ch[k];
        if (!SISR_IS_ROT(kind)) continue;
        double half = 0.5 * f[nd->first_channel + k] * RAD_PER_DEG, a[4] = {cos(half), 0, 0, 0}, t[4];
        a[1 + SISR_AXIS(kind)] = sin(half);
        quat_mul(q, a, t);
        memcpy(q, t, sizeof t);
        nrot++;
    }
    return nrot;
}

/* The angle in degrees of the rotation between unit quaternions a and b (of a* b). */
static double quat_angle(const double *a, const double *b)
{
    double w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    double x = a[0] * b[1] - b[0] * a[1] - (a[2] * b[3] - a[3] * b[2]);
    double y = a[0] * b[2] - b[0] * a[2] - (a[3] * b[1] - a[1] * b[3]);
    double z = a[0] * b[3] - b[0] * a[3] - (a[1] * b[2] - a[2] * b[1]);
    return 2.0 * atan2(sqrt(x * x + y * y + z * z), fabs(w)) * DEG_PER_RAD;
}

/* The key of a distance: its bits, ordered like the (non-negative) value. */
static uint64_t dist_key(double v)
{
    uint64_t k;
    if (!(v > 0.0)) v = 0.0; /* -0 (and a NaN, rejected later anyway) */
    memcpy(&k, &v, sizeof k);
    return k;
}

static double key_dist(uint64_t k)
{
    double v;
    memcpy(&v, &k, sizeof v);
    return v;
}

static void swap_u64(uint64_t *a, uint64_t *b)
{
    uint64_t t = *a;
    *a = *b;
    *b = t;
}

/* The k-th smallest (0-based) of a[0..n), n > k; reorders a. */
static uint64_t select_kth(uint64_t *a, size_t n, size_t k)
{
    size_t lo = 0, hi = n; /* the answer is in a[lo..hi) */
    while (hi - lo > 1) {
        uint64_t p0 = a[lo], p1 = a[lo + (hi - lo) / 2], p2 = a[hi - 1], x;
        if (p0 > p1) swap_u64(&p0, &p1);
        if (p1 > p2) swap_u64(&p1, &p2);
        x = p0 > p1 ? p0 : p1; /* median of the three */
        /* a[lo..lt) < x, a[lt..i) == x, a[gt..hi) > x */
        size_t lt = lo, i = lo, gt = hi;
        while (i < gt) {
            if (a[i] < x)
                swap_u64(&a[lt++], &a[i++]);
            else if (a[i] > x)
                swap_u64(&a[i], &a[--gt]);
            else
                i++;
        }
        if (k < lt)
            hi = lt;
        else if (k >= gt)
            lo = gt;
        else
            return x;
    }
    return a[lo];
}

/* ------------------------------------------------------------------ per frame */

typedef struct {
    const sisr_skeleton *h;
    double *pos_o, *rot_o, *pos_d, *rot_d; /* bench_fk output, 3 and 9 per node */
    double *shell;                         /* 3 per joint (non end site) */
} frame_ws;

/* Forward kinematics of one frame of both clips, then the shell distances. */
static void frame_fk_shell(frame_ws *w, const double *of, const double *df)
{
    const sisr_skeleton *h = w->h;
    bench_fk(h, of, w->pos_o, w->rot_o);
    bench_fk(h, df, w->pos_d, w->rot_d);
    size_t s = 0;
    for (int i = 0; i < h->nnodes; i++) {
        if (h->nodes[i].is_end_site) continue;
        const double *po = w->pos_o + 3 * i, *pd = w->pos_d + 3 * i;
        const double *ro = w->rot_o + 9 * i, *rd = w->rot_d + 9 * i;
        for (int a = 0; a < 3; a++) { /* the point 3 units along local axis a: column a */
            double ss = 0.0;
            for (int r = 0; r < 3; r++) {
                double dv = (po[r] - pd[r]) + SHELL_DIST * (ro[3 * r + a] - rd[3 * r + a]);
                ss += dv * dv;
            }
            w->shell[s++] = sqrt(ss);
        }
    }
}

/* ------------------------------------------------------------------ percentile */

#define HIST_BITS 16
#define HIST_BINS ((size_t)1 << HIST_BITS)

/* One pass of the percentile search over the keys of the current bin (the keys whose top
 * 64 - shift bits equal prefix; every key when shift == 64). */
typedef struct {
    int shift;
    uint64_t prefix;
    int collect;           /* 1: store the bin's keys in cand; 0: histogram the next bits */
    uint64_t *cand;
    size_t ncand, cap;
    size_t *hist;          /* HIST_BINS */
    uint64_t kmin, kmax;   /* of the bin's keys seen */
    size_t seen;
} pct_pass;

static void pct_begin(pct_pass *p, int collect)
{
    p->collect = collect;
    p->ncand = 0;
    p->seen = 0;
    p->kmin = UINT64_MAX;
    p->kmax = 0;
    if (!collect) memset(p->hist, 0, HIST_BINS * sizeof *p->hist);
}

static void pct_add(pct_pass *p, const double *v, size_t m)
{
    for (size_t i = 0; i < m; i++) {
        uint64_t k = dist_key(v[i]);
        if (p->shift < 64 && (k >> p->shift) != p->prefix) continue;
        if (k < p->kmin) p->kmin = k;
        if (k > p->kmax) p->kmax = k;
        p->seen++;
        if (p->collect) {
            if (p->ncand < p->cap) p->cand[p->ncand++] = k;
        } else {
            p->hist[(k >> (p->shift - HIST_BITS)) & (HIST_BINS - 1)]++;
        }
    }
}

/* A pass over the whole clip that feeds only the shell distances. */
static void pct_rescan(pct_pass *p, frame_ws *w, size_t n, const double *o, const double *d,
                       size_t C, size_t per_frame)
{
    for (size_t f = 0; f < n; f++) {
        frame_fk_shell(w, o + f * C, d + f * C);
        pct_add(p, w->shell, per_frame);
    }
}

/* ------------------------------------------------------------------ bench_metrics */

static int check_header(const sisr_skeleton *h)
{
    if (h->nnodes < 0 || h->nchannels < 0 || (h->nnodes > 0 && !h->nodes)) return 0;
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        if (nd->parent < -1 || nd->parent >= i) return 0;
        if (nd->nch < 0 || nd->nch > 6) return 0;
        if (nd->nch > 0 && (nd->first_channel < 0 || nd->first_channel > h->nchannels - nd->nch))
            return 0;
        for (int k = 0; k < nd->nch; k++)
            if (nd->ch[k] > SISR_ZROT) return 0;
    }
    return 1;
}

int bench_metrics(const sisr_skeleton *h, size_t n, const double *o, const double *d,
                  bench_errors *e)
{
    if (!e) return SISR_E_PARAM;
    memset(e, 0, sizeof *e);
    if (!h || !check_header(h) || (n > 0 && h->nchannels > 0 && (!o || !d))) return SISR_E_PARAM;

    const size_t C = (size_t)h->nchannels, nn = (size_t)h->nnodes;
    if (n > 0 && C > 0 && n > SIZE_MAX / C) return SISR_E_PARAM;
    for (size_t i = 0; i < n * C; i++)
        if (!isfinite(o[i]) || !isfinite(d[i])) return SISR_E_PARAM;

    size_t njoints = 0, nrot_ch = 0, npos_ch = 0, ngeo = 0;
    for (size_t i = 0; i < nn; i++) {
        const sisr_joint *nd = &h->nodes[i];
        int r = 0;
        if (!nd->is_end_site) njoints++;
        for (int k = 0; k < nd->nch; k++) {
            if (SISR_IS_ROT(nd->ch[k])) r++;
            else npos_ch++;
        }
        nrot_ch += (size_t)r;
        if (r) ngeo++;
    }
    const size_t per_frame = 3 * njoints;
    if (n > 0 && per_frame > 0 && n > SIZE_MAX / 16 / per_frame) return SISR_E_PARAM;
    const size_t N = n * per_frame; /* shell points */

    frame_ws w = {h, NULL, NULL, NULL, NULL, NULL};
    double *ws = malloc((24 * nn + per_frame + 1) * sizeof *ws);
    pct_pass p = {64, 0, 0, NULL, 0, 0, NULL, 0, 0, 0};
    p.cap = N / 16 > HIST_BINS ? N / 16 : HIST_BINS;
    if (p.cap > N) p.cap = N;
    int rc = SISR_E_NOMEM;
    if (!ws) goto done;
    w.pos_o = ws;
    w.rot_o = ws + 3 * nn;
    w.pos_d = ws + 12 * nn;
    w.rot_d = ws + 15 * nn;
    w.shell = ws + 24 * nn;
    if (N > 0) {
        p.hist = malloc(HIST_BINS * sizeof *p.hist);
        p.cand = malloc(p.cap * sizeof *p.cand);
        if (!p.hist || !p.cand) goto done;
    }

    /* the main pass: everything, and the first step of the percentile */
    double rot_s = 0, rot_ss = 0, rot_mx = 0, geo_s = 0, geo_ss = 0, geo_mx = 0;
    double pos_s = 0, pos_mx = 0, fk_s = 0, fk_ss = 0, fk_mx = 0, sh_mx = 0;
    pct_begin(&p, N <= p.cap);
    for (size_t f = 0; f < n; f++) {
        const double *of = o + f * C, *df = d + f * C;
        for (size_t i = 0; i < nn; i++) {
            const sisr_joint *nd = &h->nodes[i];
            for (int k = 0; k < nd->nch; k++) {
                size_t c = (size_t)nd->first_channel + (size_t)k;
                if (SISR_IS_ROT(nd->ch[k])) {
                    double x = wrap_err(of[c], df[c]);
                    rot_s += x;
                    rot_ss += x * x;
                    if (x > rot_mx) rot_mx = x;
                } else {
                    double x = fabs(of[c] - df[c]);
                    pos_s += x;
                    if (x > pos_mx) pos_mx = x;
                }
            }
            double qo[4], qd[4];
            if (local_quat(nd, of, qo)) {
                local_quat(nd, df, qd);
                double x = quat_angle(qo, qd);
                geo_s += x;
                geo_ss += x * x;
                if (x > geo_mx) geo_mx = x;
            }
        }
        frame_fk_shell(&w, of, df);
        for (size_t i = 0; i < nn; i++) {
            double dx = w.pos_o[3 * i] - w.pos_d[3 * i], dy = w.pos_o[3 * i + 1] - w.pos_d[3 * i + 1],
                   dz = w.pos_o[3 * i + 2] - w.pos_d[3 * i + 2];
            double ss = dx * dx + dy * dy + dz * dz, x = sqrt(ss);
            fk_s += x;
            fk_ss += ss;
            if (x > fk_mx) fk_mx = x;
        }
        for (size_t i = 0; i < per_frame; i++)
            if (w.shell[i] > sh_mx) sh_mx = w.shell[i];
        pct_add(&p, w.shell, per_frame);
    }

    e->rot_values = n * nrot_ch;
    e->pos_values = n * npos_ch;
    e->joints = njoints;
    if (e->rot_values) {
        e->rot_mean = rot_s / (double)e->rot_values;
        e->rot_rms = sqrt(rot_ss / (double)e->rot_values);
        e->rot_max = rot_mx;
    }
    if (n > 0 && ngeo > 0) {
        e->geo_mean = geo_s / (double)(n * ngeo);
        e->geo_rms = sqrt(geo_ss / (double)(n * ngeo));
        e->geo_max = geo_mx;
    }
    if (e->pos_values) {
        e->pos_mean = pos_s / (double)e->pos_values;
        e->pos_max = pos_mx;
    }
    if (n > 0 && nn > 0) {
        e->fk_mean = fk_s / (double)(n * nn);
        e->fk_rms = sqrt(fk_ss / (double)(n * nn));
        e->fk_max = fk_mx;
    }
    e->shell_max = sh_mx;
    rc = SISR_E_PARAM;
    {
        const double all[] = {e->rot_mean, e->rot_rms, e->rot_max, e->geo_mean, e->geo_rms,
                              e->geo_max, e->pos_mean, e->pos_max, e->fk_mean, e->fk_rms,
                              e->fk_max, e->shell_max};
        for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
            if (!isfinite(all[i])) goto done;
    }

    /* the 99th percentile, nearest rank: 0-based rank r = ceil(0.99 N) - 1 */
    if (N > 0) {
        size_t r = (N / 100) * 99 + ((N % 100) * 99 + 99) / 100 - 1;
        for (;;) {
            if (p.collect) {
                e->shell_p99 = key_dist(select_kth(p.cand, p.ncand, r));
                break;
            }
            if (p.kmin == p.kmax) { /* every key of the bin is the same */
                e->shell_p99 = key_dist(p.kmin);
                break;
            }
            size_t b = 0, below = 0;
            while (below + p.hist[b] <= r) below += p.hist[b++];
            r -= below;
            size_t count = p.hist[b];
            p.prefix = (p.shift < 64 ? p.prefix << HIST_BITS : 0) | b;
            p.shift -= HIST_BITS;
            if (p.shift == 0) { /* the key is known */
                e->shell_p99 = key_dist(p.prefix);
                break;
            }
            pct_begin(&p, count <= p.cap);
            pct_rescan(&p, &w, n, o, d, C, per_frame);
            if (p.seen != count) { rc = SISR_E_GENERIC; goto done; } /* not deterministic */
        }
    }
    rc = SISR_OK;

done:
    if (rc != SISR_OK) memset(e, 0, sizeof *e);
    free(p.hist);
    free(p.cand);
    free(ws);
    return rc;
}

void bench_errors_in_cm(const sisr_skeleton *h, bench_errors *e)
{
    double cm = sisr_skeleton_cm_per_unit(h);
    e->fk_mean *= cm;
    e->fk_rms *= cm;
    e->fk_max *= cm;
    e->shell_max *= cm;
    e->shell_p99 *= cm;
}
