/* fk_bound.c - world-space bounds (fk_bound.h). */
#include "fk_bound.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "block.h"
#include "sisr.h"

#define DEG (3.14159265358979323846 / 180.0)

void sisri_fk_levers_free(fk_levers *l)
{
    free(l->a);
    free(l->j);
    memset(l, 0, sizeof *l);
}

/* Node of every channel. */
static int *channel_nodes(const bvh_header *h)
{
    int *node = malloc((size_t)(h->nchannels ? h->nchannels : 1) * sizeof *node);
    if (!node) return NULL;
    for (int j = 0; j < h->nnodes; j++)
        for (int k = 0; k < h->nodes[j].nch; k++) node[h->nodes[j].first_channel + k] = j;
    return node;
}

/* World positions pos[3 * nnodes] and the world axis of every rotation channel axis[3 * C]
 * (the unit vector it turns about, after its parent's and its own earlier channels'
 * rotations) in one frame; rot: scratch of 9 * nnodes. */
static void positions_axes(const bvh_header *h, const double *v, double *pos, double *rot, double *axis)
{
    for (int j = 0; j < h->nnodes; j++) {
        const bvh_node *nd = &h->nodes[j];
        double off[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
        double r[9];
        if (nd->parent < 0) {
            static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
            memcpy(r, I, sizeof r);
        } else {
            memcpy(r, rot + 9 * nd->parent, sizeof r);
        }
        for (int k = 0; k < nd->nch; k++) {
            double x = v[nd->first_channel + k];
            int ax = BVH_AXIS(nd->ch[k]);
            if (!BVH_IS_ROT(nd->ch[k])) {
                off[ax] = x;
                continue;
            }
            double *a = axis + 3 * (nd->first_channel + k);
            for (int row = 0; row < 3; row++) a[row] = r[row * 3 + ax];
            sisri_rotate_about_axis(r, ax, x);
        }
        double *pj = pos + 3 * j;
        if (nd->parent < 0) {
            memcpy(pj, off, sizeof off);
        } else {
            const double *pp = pos + 3 * nd->parent, *rp = rot + 9 * nd->parent;
            for (int x = 0; x < 3; x++)
                pj[x] = pp[x] + rp[x * 3] * off[0] + rp[x * 3 + 1] * off[1] + rp[x * 3 + 2] * off[2];
        }
        memcpy(rot + 9 * j, r, sizeof r);
    }
}

/* The pose's levers: for a rotation channel of joint j and a point p below it, p's distance
 * from the channel's axis through j (what a turn of one degree moves p by, over DEG), the
 * largest over every 4th frame; 1 for a position channel of p or of an ancestor. */
static int pose_levers(const bvh_header *h, const double *values, size_t n, double *J)
{
    int P = h->nnodes, C = h->nchannels;
    double *pos = malloc(3 * (size_t)(P ? P : 1) * sizeof *pos), *rot = malloc(9 * (size_t)(P ? P : 1) * sizeof *rot);
    double *axis = malloc(3 * (size_t)(C ? C : 1) * sizeof *axis);
    /* a clip of no frames: the levers of the rest pose, every channel 0 (found by
     * fuzz_roundtrip: one static zero was read as all C channels) */
    double *rest = n ? NULL : calloc((size_t)(C ? C : 1), sizeof *rest);
    if (!pos || !rot || !axis || (!n && !rest)) {
        free(pos);
        free(rot);
        free(axis);
        free(rest);
        return SISR_E_NOMEM;
    }
    for (size_t t = 0; t < (n ? n : 1); t += 4) {
        positions_axes(h, n ? values + t * (size_t)C : rest, pos, rot, axis);
        for (int p = 0; p < P; p++) {
            const double *pp = pos + 3 * p;
            for (int j = p; j >= 0; j = h->nodes[j].parent) {
                const bvh_node *nd = &h->nodes[j];
                const double *o = pos + 3 * j;
                double d[3] = {pp[0] - o[0], pp[1] - o[1], pp[2] - o[2]};
                for (int k = 0; k < nd->nch; k++) {
                    int c = nd->first_channel + k;
                    double lever = 1.0;
                    if (BVH_IS_ROT(nd->ch[k])) {
                        const double *a = axis + 3 * c;
                        double x = a[1] * d[2] - a[2] * d[1], y = a[2] * d[0] - a[0] * d[2];
                        double z = a[0] * d[1] - a[1] * d[0];
                        lever = sqrt(x * x + y * y + z * z) * DEG;
                    }
                    double *e = J + (size_t)p * (size_t)C + (size_t)c;
                    if (lever > *e) *e = lever;
                }
            }
        }
    }
    free(pos);
    free(rot);
    free(axis);
    free(rest);
    return SISR_OK;
}

int sisri_fk_levers(const bvh_header *h, const double *values, size_t n, fk_levers *out)
{
    memset(out, 0, sizeof *out);
    int P = h->nnodes, C = h->nchannels;
    double *len = calloc((size_t)(P ? P : 1), sizeof *len); /* longest local translation */
    int *node = channel_nodes(h);
    out->a = calloc((size_t)(P ? P : 1) * (size_t)(C ? C : 1), sizeof *out->a);
    out->j = calloc((size_t)(P ? P : 1) * (size_t)(C ? C : 1), sizeof *out->j);
    if (!len || !node || !out->a || !out->j || pose_levers(h, values, n, out->j)) {
        free(len);
        free(node);
        sisri_fk_levers_free(out);
        return SISR_E_NOMEM;
    }
    out->npoints = P;
    out->nchannels = C;
    for (int j = 0; j < P; j++) {
        const bvh_node *nd = &h->nodes[j];
        int pos = 0;
        for (int k = 0; k < nd->nch; k++) pos |= !BVH_IS_ROT(nd->ch[k]);
        for (size_t t = 0; t < (pos ? n : 1); t++) {
            double o[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
            for (int k = 0; pos && k < nd->nch; k++)
                if (!BVH_IS_ROT(nd->ch[k]))
                    o[BVH_AXIS(nd->ch[k])] = values[t * (size_t)C + (size_t)(nd->first_channel + k)];
            double l = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
            if (l > len[j]) len[j] = l;
        }
    }
    /* for each point p, walk up: L accumulates the path from the current joint down to p */
    for (int p = 0; p < P; p++) {
        double L = 0;
        for (int j = p; j >= 0; j = h->nodes[j].parent) {
            const bvh_node *nd = &h->nodes[j];
            for (int k = 0; k < nd->nch; k++) {
                int c = nd->first_channel + k;
                out->a[(size_t)p * (size_t)C + (size_t)c] = BVH_IS_ROT(nd->ch[k]) ? L * DEG : 1.0;
            }
            L += len[j]; /* j's own translation moves with its parent's rotations */
        }
    }
    free(len);
    free(node);
    return SISR_OK;
}

#define RATE_BINS 160 /* 4 per octave, 2^-20 .. 2^20 */

int sisri_fk_rate(const bvh_header *h, const double *values, size_t n, fk_rate *out)
{
    int C = h->nchannels;
    out->nchannels = C;
    out->hist = calloc((size_t)(C ? C : 1) * RATE_BINS, sizeof *out->hist);
    if (!out->hist) return SISR_E_NOMEM;
    for (int c = 0; c < C; c++) {
        double *hc = out->hist + (size_t)c * RATE_BINS;
        for (size_t t = 2; t < n; t++) {
            double x0 = values[(t - 2) * (size_t)C + (size_t)c], x1 = values[(t - 1) * (size_t)C + (size_t)c];
            double x2 = values[t * (size_t)C + (size_t)c];
            double r = fabs(x2 - 2 * x1 + x0);
            if (!(r > 0x1p-20)) continue; /* costs nothing at any bound the text can carry */
            int k = (int)floor(4.0 * (log2(r) + 20.0));
            hc[k < RATE_BINS ? k : RATE_BINS - 1] += 1;
        }
    }
    return SISR_OK;
}

void sisri_fk_rate_free(fk_rate *r)
{
    free(r->hist);
    memset(r, 0, sizeof *r);
}

/* A channel's residual magnitudes: the histogram's non-empty bins (centre, count). */
typedef struct {
    int n;
    double r[RATE_BINS], w[RATE_BINS];
} rate_bins;

static void rate_bins_of(const double *hc, rate_bins *rb)
{
    rb->n = 0;
    for (int k = 0; k < RATE_BINS; k++)
        if (hc[k] > 0) {
            rb->r[rb->n] = exp2((k + 0.5) / 4.0 - 20.0);
            rb->w[rb->n++] = hc[k];
        }
}

/* -d bits / d ln b of a channel at bound b, bits = sum over its residuals r of log2(1 + x),
 * x = |r| / (2 b) (about the levels of the quantiser a residual spans): sum x / (1 + x),
 * over ln 2 (dropped: a common factor). */
static double rate_slope(const rate_bins *rb, double b)
{
    double s = 0, inv = 1.0 / (2 * b);
    for (int k = 0; k < rb->n; k++) {
        double x = rb->r[k] * inv;
        s += rb->w[k] * x / (1 + x);
    }
    return s;
}

double sisri_fk_ladder_below(double v, int *k)
{
    int i = (int)floor(8.0 * log2(v) + 1e-9);
    if (i > SISR_FK_LADDER_MAX) i = SISR_FK_LADDER_MAX;
    if (i < -SISR_FK_LADDER_MAX) i = -SISR_FK_LADDER_MAX;
    while (i > -SISR_FK_LADDER_MAX && sisri_block_scale_factor(i) > v) i--;
    *k = i;
    return sisri_block_scale_factor(i);
}

#define FK_MIN_BOUND 1e-6 /* the finest a channel gets: the text's 9 decimals carry it */
#define FK_ITERATIONS 200

/* rate_slope and its derivative in u = ln b: d/du of x / (1 + x) is -x / (1 + x)^2. */
static double rate_slope_du(const rate_bins *rb, double b, double *d)
{
    double s = 0, ds = 0, inv = 1.0 / (2 * b);
    for (int k = 0; k < rb->n; k++) {
        double x = rb->r[k] * inv, q = 1.0 / (1 + x);
        s += rb->w[k] * x * q;
        ds -= rb->w[k] * x * q * q;
    }
    *d = ds;
    return s;
}

/* The channel's bound for multiplier sum s: the root of g(u) = slope(e^u) - 2 s e^(2u) (it
 * falls with u = ln b), by Newton's method from the previous root u0 (it moves little between
 * iterations: 2 to 4 steps), kept inside the bracket that every step narrows (a step that
 * leaves it bisects instead).  Its precision does not matter for the bound, which the
 * caller's scaling into the rigorous set guarantees; only for the bits. */
static double channel_bound(const rate_bins *rb, double s, double cap, double u0)
{
    double lo = log(FK_MIN_BOUND), hi = log(cap);
    if (rate_slope(rb, cap) >= 2 * s * cap * cap) return cap;
    if (rb->n == 0) return FK_MIN_BOUND; /* a channel that does not move: free at any bound */
    double u = u0 < lo ? lo : u0 > hi ? hi : u0;
    for (int i = 0; i < 60 && hi - lo > 1e-7; i++) {
        double bb = exp(u), d, g = rate_slope_du(rb, bb, &d) - 2 * s * bb * bb;
        if (g > 0) lo = u;
        else hi = u;
        double next = u - g / (d - 4 * s * bb * bb); /* g' < 0 */
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        int done = fabs(next - u) < 1e-7;
        u = next;
        if (done) break;
    }
    return exp(u);
}

int sisri_fk_model_bounds(const fk_levers *l, const fk_rate *rt, double D, const double *cap, double *b)
{
    int P = l->npoints, C = l->nchannels;
    /* the levers squared, non-zero ones only (a channel moves only the points below it),
     * both by channel and by point, each list in ascending order: the sums come out as the
     * dense loops would make them */
    size_t nnz = 0;
    for (size_t i = 0; i < (size_t)P * (size_t)C; i++) nnz += l->j[i] != 0;
    size_t *cstart = malloc(((size_t)C + 1) * sizeof *cstart), *pstart = malloc(((size_t)P + 1) * sizeof *pstart);
    int *cidx = malloc((nnz ? nnz : 1) * sizeof *cidx), *pidx = malloc((nnz ? nnz : 1) * sizeof *pidx);
    double *cval = malloc((nnz ? nnz : 1) * sizeof *cval), *pval = malloc((nnz ? nnz : 1) * sizeof *pval);
    double *lam = malloc((size_t)(P ? P : 1) * sizeof *lam), *u = malloc((size_t)(C ? C : 1) * sizeof *u);
    rate_bins *rb = malloc((size_t)(C ? C : 1) * sizeof *rb);
    int rc = cstart && pstart && cidx && pidx && cval && pval && lam && u && rb ? SISR_OK : SISR_E_NOMEM;
    if (rc == SISR_OK) {
        size_t k = 0;
        for (int c = 0; c < C; c++) {
            cstart[c] = k;
            for (int p = 0; p < P; p++) {
                double x = l->j[(size_t)p * (size_t)C + (size_t)c];
                if (x != 0) cidx[k] = p, cval[k++] = x * x;
            }
        }
        cstart[C] = k;
        k = 0;
        for (int p = 0; p < P; p++) {
            pstart[p] = k;
            for (int c = 0; c < C; c++) {
                double x = l->j[(size_t)p * (size_t)C + (size_t)c];
                if (x != 0) pidx[k] = c, pval[k++] = x * x;
            }
        }
        pstart[P] = k;
        /* the model: minimise the bits subject to sum_c (J[p][c] b_c)^2 <= D^2 for every point */
        for (int c = 0; c < C; c++) {
            rate_bins_of(rt->hist + (size_t)c * RATE_BINS, &rb[c]);
            u[c] = log(cap[c]);
        }
        double D2 = D * D;
        for (int p = 0; p < P; p++) lam[p] = 1.0 / D2;
        for (int it = 0; it < FK_ITERATIONS; it++) {
            for (int c = 0; c < C; c++) {
                double s = 0;
                for (size_t i = cstart[c]; i < cstart[c + 1]; i++) s += lam[cidx[i]] * cval[i];
                b[c] = s > 0 ? channel_bound(&rb[c], s, cap[c], u[c]) : cap[c];
                u[c] = log(b[c]);
            }
            double step = 0.5 / (1.0 + it / 40.0);
            for (int p = 0; p < P; p++) {
                double s = 0;
                for (size_t i = pstart[p]; i < pstart[p + 1]; i++) s += pval[i] * b[pidx[i]] * b[pidx[i]];
                /* multiplicative, by the log of the constraint's ratio (bounded: the first
                 * iterations start far off, at the caps) */
                double g = s > 0 ? log(s / D2) : -5.0;
                g = g > 5.0 ? 5.0 : g < -5.0 ? -5.0 : g;
                lam[p] *= exp(step * g);
                if (lam[p] < 1e-300) lam[p] = 1e-300;
                if (lam[p] > 1e300) lam[p] = 1e300;
            }
        }
    }
    free(cstart);
    free(pstart);
    free(cidx);
    free(pidx);
    free(cval);
    free(pval);
    free(lam);
    free(u);
    free(rb);
    return rc;
}

int sisri_fk_allocate(const fk_levers *l, const fk_rate *rt, double D, const double *cap, double *b,
                      int *ladder)
{
    int P = l->npoints, C = l->nchannels;
    int rc = sisri_fk_model_bounds(l, rt, D, cap, b);
    if (rc) return rc;
    /* into the rigorous set (sum_c a[p][c] b_c <= D for every point: the bound by
     * construction at scale 0), all by one factor (the blocks' scales keep the shape), then
     * down onto the ladder */
    double worst = 0;
    for (int p = 0; p < P; p++) {
        double s = 0;
        for (int c = 0; c < C; c++) s += l->a[(size_t)p * (size_t)C + (size_t)c] * b[c];
        if (s / D > worst) worst = s / D;
    }
    double scale = worst > 0 ? 0.999 / worst : 1.0;
    for (int c = 0; c < C; c++) {
        double v = b[c] * scale;
        if (!(v > 0)) v = cap[c];
        if (v > cap[c]) v = cap[c];
        if (v < FK_MIN_BOUND) v = FK_MIN_BOUND;
        b[c] = sisri_fk_ladder_below(v, &ladder[c]);
    }
    return SISR_OK;
}

double sisri_fk_max_error(const bvh_header *h, const double *orig, const double *dec, size_t n,
                          size_t *worst_frame, int *worst_node)
{
    size_t P = (size_t)(h->nnodes ? h->nnodes : 1), C = (size_t)h->nchannels;
    double *pa = malloc(3 * P * sizeof *pa), *pb = malloc(3 * P * sizeof *pb);
    double *rot = malloc(9 * P * sizeof *rot);
    double worst = 0;
    if (worst_frame) *worst_frame = 0;
    if (worst_node) *worst_node = 0;
    if (!pa || !pb || !rot) worst = NAN;
    for (size_t t = 0; t < n && !isnan(worst); t++) {
        sisri_fk_positions(h, orig + t * C, pa, rot);
        sisri_fk_positions(h, dec + t * C, pb, rot);
        for (int j = 0; j < h->nnodes; j++) {
            double dx = pa[3 * j] - pb[3 * j], dy = pa[3 * j + 1] - pb[3 * j + 1];
            double dz = pa[3 * j + 2] - pb[3 * j + 2], d = sqrt(dx * dx + dy * dy + dz * dz);
            if (!(d <= worst)) {
                worst = d;
                if (worst_frame) *worst_frame = t;
                if (worst_node) *worst_node = j;
            }
        }
    }
    free(pa);
    free(pb);
    free(rot);
    return worst;
}
