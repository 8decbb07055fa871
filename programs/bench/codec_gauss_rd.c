/*
 * codec_gauss_rd.c - "gauss-rd", the Gaussian R(D) reference row (issue 16): not a codec, but
 * the bits an ideal coder of a Gaussian source with the clip's own second-order statistics
 * would need at each mean rotation error, so that every table shows how far a codec is from
 * that limit.
 *
 * How the bits are computed, per clip:
 *   1. Rotation channels unwrapped (no step of more than 180 degrees).
 *   2. Two groups, the rotation and the position channels; in each, the principal components
 *      of its channels (eigenvectors of their second moments over the frames, LAPACKE_dsyevd):
 *      the decorrelation across channels.  The channels are not centred: their means go into
 *      the first component and the blocks' frequency-0 coefficients, coded like the rest
 *      (4 bytes per channel for the means would dominate the short, wide clips at 1 deg).
 *   3. Each component along time in blocks of GRD_BLOCK frames (the last one shorter), an
 *      orthonormal DCT-II per block: the decorrelation along time.  The variance of a
 *      coefficient is that of its octave band (frequency 0, 1, 2-3, 4-7, ..., 32-63) in its
 *      own block: the clip's second-order statistics measured locally, because motion is not
 *      stationary (one spectrum for the whole clip gave 0.7 to 0.9 times these ratios, below
 *      the wavelet's at mean 0.05 deg).
 *   4. Reverse water-filling (Cover and Thomas, Elements of Information Theory, 10.3.3) with
 *      one water level per group: theta for rotation (degrees squared) and theta * P^2 for
 *      position, P = S * 0.1 * pi / 180 (S the rest pose's bounding-box diagonal: the position
 *      scale of the wavelet and zfp rows).  Bits = sum over the coefficients of
 *      max(0, 1/2 log2(lambda / theta)).
 *   5. The setting is a mean rotation error E; theta = pi/2 E^2, the variance of a Gaussian
 *      error whose mean absolute value is E.
 * What it leaves out, all in its favour: the variances themselves (side information), and the
 * gap between a Gaussian model and the real, heavier-tailed coefficients.  What it assumes,
 * against it: only second-order statistics (a coder that exploits more, such as sisr's
 * branch tracking or a learned dictionary, can in principle go below it).
 *
 * The "bytes" are 'G', the bit count as a little-endian f64, then zero padding up to
 * ceil(bits / 8) in all (at least those 9).  The decoded values are one realisation of the
 * optimal forward test channel: for lambda > theta, y' = a y + sqrt(a theta) n with
 * a = 1 - theta / lambda and n standard normal from a fixed-seed generator (so y - y' has
 * variance theta), else y' = 0 (error variance lambda); then the inverse DCT and PCA.  Its
 * decode therefore reads the clip's own values (it is a test channel, not a decoder), and the
 * harness measures its errors like every codec's.  The report shows it in the mean-error
 * columns only, never in bold, and without speed.
 */
#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "sisr.h"

#define GRD_PI 3.14159265358979323846
#define GRD_BLOCK 64
#define GRD_BANDS 8 /* octave bands of a 64-frame block */
#define GRD_E_LO 0.01 /* settings: mean rotation error, degrees */
#define GRD_E_HI 64.0
#define GRD_HEADER 9

/* 2 * points - 1 settings (the reference is cheap; its realised mean error is below E where
 * components lie under the water level, so the sweep reaches far). */
static int grd_settings(int points, bench_setting *out, int max)
{
    int k = 2 * points - 1 < max ? 2 * points - 1 : max;
    if (k <= 0) return 0;
    for (int i = 0; i < k; i++) {
        double e = k == 1 ? 0.25 : GRD_E_LO * pow(GRD_E_HI / GRD_E_LO, (double)i / (k - 1));
        char num[32];
        snprintf(num, sizeof num, "%.3g", e);
        out[i].param = strtod(num, NULL);
        snprintf(out[i].label, sizeof out[i].label, "mean=%s", num);
    }
    return k;
}

/* A deterministic standard normal source (splitmix64, Box-Muller). */
typedef struct {
    uint64_t s;
    int have;
    double spare;
} grd_rng;

static double grd_uniform(grd_rng *r)
{
    uint64_t z = (r->s += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) * (1.0 / 9007199254740992.0); /* in (0, 1) */
}

static double grd_normal(grd_rng *r)
{
    if (r->have) {
        r->have = 0;
        return r->spare;
    }
    double u = grd_uniform(r), v = grd_uniform(r), m = sqrt(-2.0 * log(u));
    r->spare = m * sin(2 * GRD_PI * v);
    r->have = 1;
    return m * cos(2 * GRD_PI * v);
}

/* The orthonormal DCT-II matrix of a block of L frames: w[f * L + t]. */
static double *grd_dct_matrix(int L)
{
    double *w = malloc((size_t)L * (size_t)L * sizeof *w);
    if (w)
        for (int f = 0; f < L; f++)
            for (int t = 0; t < L; t++)
                w[f * L + t] = (f == 0 ? sqrt(1.0 / L) : sqrt(2.0 / L)) * cos(GRD_PI * (t + 0.5) * f / L);
    return w;
}

/* y = W x (the DCT-II of x), or x = W^T y (its inverse) when inverse. */
static void grd_dct(const double *w, const double *in, double *out, int L, int inverse)
{
    for (int a = 0; a < L; a++) {
        double s = 0;
        for (int b = 0; b < L; b++) s += (inverse ? w[b * L + a] : w[a * L + b]) * in[b];
        out[a] = s;
    }
}

/* The octave band of frequency f: 0 for f = 0, then 1, 2-3, 4-7, ... */
static int grd_band(int f)
{
    int q = 0;
    while (f > 0) q++, f >>= 1;
    return q;
}

/* One group of m channels (their indices idx) at water level theta: adds its bits to *bits;
 * with out, writes the test channel's realisation of the group's channels there (n x C). */
static int grd_group(const bench_clip *c, const int *idx, int m, const unsigned char *rot,
                     double theta, uint64_t seed, double *bits, double *out)
{
    size_t n = c->n, C = (size_t)c->C;
    if (m == 0 || n == 0) return SISR_OK;
    double *x = malloc(n * (size_t)m * sizeof *x);
    double *cov = calloc((size_t)m * (size_t)m, sizeof *cov), *w = malloc((size_t)m * sizeof *w);
    double *z = malloc(n * sizeof *z), *y = malloc(n * sizeof *y), *zr = malloc(n * sizeof *zr);
    double *xr = out ? calloc(n * (size_t)m, sizeof *xr) : NULL;
    int tail = (int)(n % GRD_BLOCK);
    double *w64 = n >= GRD_BLOCK ? grd_dct_matrix(GRD_BLOCK) : NULL, *wt = tail ? grd_dct_matrix(tail) : NULL;
    int rc = x && cov && w && z && y && zr && (xr || !out) && (w64 || n < GRD_BLOCK) && (wt || !tail)
             ? SISR_OK : SISR_E_NOMEM;
    if (rc == SISR_OK) {
        /* 1. unwrapped, frames x m */
        for (int j = 0; j < m; j++) {
            for (size_t i = 0; i < n; i++) {
                double v = c->v[i * C + (size_t)idx[j]];
                if (rot[idx[j]] && i > 0) v -= 360.0 * round((v - x[(i - 1) * (size_t)m + (size_t)j]) / 360.0);
                x[i * (size_t)m + (size_t)j] = v;
            }
        }
        /* 2. the principal components: the second moments' eigenvectors (cov's columns, after
         * dsyevd) */
        for (size_t i = 0; i < n; i++)
            for (int a = 0; a < m; a++)
                for (int b = a; b < m; b++) cov[a * m + b] += x[i * (size_t)m + (size_t)a] * x[i * (size_t)m + (size_t)b];
        for (int a = 0; a < m; a++)
            for (int b = 0; b < a; b++) cov[a * m + b] = cov[b * m + a];
        if (LAPACKE_dsyevd(LAPACK_ROW_MAJOR, 'V', 'U', (lapack_int)m, cov, (lapack_int)m, w) != 0) rc = SISR_E_PARAM;
    }
    grd_rng rng = {seed, 0, 0};
    for (int k = 0; k < m && rc == SISR_OK; k++) {
        for (size_t i = 0; i < n; i++) {
            double s = 0;
            for (int j = 0; j < m; j++) s += x[i * (size_t)m + (size_t)j] * cov[j * m + k];
            z[i] = s;
        }
        /* 3. block DCTs; 4. in each block the variance of each octave band (frequency 0, 1,
         * 2-3, 4-7, ..., 32-63) from its own coefficients, the water-filling, and with out
         * the test channel */
        for (size_t b0 = 0; b0 < n; b0 += GRD_BLOCK) {
            int L = (int)(n - b0 < GRD_BLOCK ? n - b0 : GRD_BLOCK);
            grd_dct(L == GRD_BLOCK ? w64 : wt, z + b0, y + b0, L, 0);
            double lb[GRD_BANDS] = {0}, cb[GRD_BANDS] = {0};
            for (int f = 0; f < L; f++) {
                lb[grd_band(f)] += y[b0 + (size_t)f] * y[b0 + (size_t)f];
                cb[grd_band(f)] += 1;
            }
            for (int f = 0; f < L; f++) {
                double l = lb[grd_band(f)] / cb[grd_band(f)], *yy = &y[b0 + (size_t)f];
                if (l > theta) {
                    *bits += 0.5 * log2(l / theta);
                    double a = 1.0 - theta / l;
                    if (out) *yy = a * *yy + sqrt(a * theta) * grd_normal(&rng);
                } else if (out) {
                    *yy = 0;
                }
            }
            if (out) grd_dct(L == GRD_BLOCK ? w64 : wt, y + b0, zr + b0, L, 1);
        }
        if (out)
            for (size_t i = 0; i < n; i++)
                for (int j = 0; j < m; j++) xr[i * (size_t)m + (size_t)j] += zr[i] * cov[j * m + k];
    }
    if (rc == SISR_OK && out)
        for (size_t i = 0; i < n; i++)
            for (int j = 0; j < m; j++) out[i * C + (size_t)idx[j]] = xr[i * (size_t)m + (size_t)j];
    free(x);
    free(cov);
    free(w);
    free(z);
    free(y);
    free(zr);
    free(xr);
    free(w64);
    free(wt);
    return rc;
}

/* The bits at mean rotation error E (and, with out, the realisation). */
static int grd_run(const bench_clip *c, double E, double *bits, double *out)
{
    int C = c->C;
    int *ri = malloc((size_t)(C > 0 ? C : 1) * sizeof *ri), *pi = malloc((size_t)(C > 0 ? C : 1) * sizeof *pi);
    unsigned char *rot = calloc((size_t)(C > 0 ? C : 1), 1);
    if (!ri || !pi || !rot) {
        free(ri);
        free(pi);
        free(rot);
        return SISR_E_NOMEM;
    }
    for (int i = 0; i < c->h.nnodes; i++)
        for (int j = 0; j < c->h.nodes[i].nch; j++)
            rot[c->h.nodes[i].first_channel + j] = SISR_IS_ROT(c->h.nodes[i].ch[j]) ? 1 : 0;
    int nr = 0, np = 0;
    for (int j = 0; j < C; j++) {
        if (rot[j]) ri[nr++] = j;
        else pi[np++] = j;
    }
    double S = bench_skeleton_size(&c->h), P = (S > 0 ? S : 1.0) * 0.1 * GRD_PI / 180.0;
    double theta = 0.5 * GRD_PI * E * E;
    uint64_t seed;
    memcpy(&seed, &E, sizeof seed);
    *bits = 0;
    int rc = grd_group(c, ri, nr, rot, theta, seed, bits, out);
    if (rc == SISR_OK) rc = grd_group(c, pi, np, rot, theta * P * P, seed ^ UINT64_C(0x5DEECE66D), bits, out);
    free(ri);
    free(pi);
    free(rot);
    return rc;
}

static int grd_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                      size_t *out_len)
{
    (void)ctx;
    if (!(s->param > 0) || !isfinite(s->param)) return SISR_E_PARAM;
    double bits;
    int rc = grd_run(c, s->param, &bits, NULL);
    if (rc) return rc;
    size_t len = (size_t)ceil(bits / 8.0);
    if (len < GRD_HEADER) len = GRD_HEADER;
    unsigned char *b = calloc(len, 1);
    if (!b) return SISR_E_NOMEM;
    b[0] = 'G';
    uint64_t u;
    memcpy(&u, &bits, sizeof u);
    for (int i = 0; i < 8; i++) b[1 + i] = (unsigned char)(u >> (8 * i));
    *out = b;
    *out_len = len;
    return SISR_OK;
}

static int grd_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                      const unsigned char *in, size_t len, double *v)
{
    (void)ctx;
    if (len < GRD_HEADER || in[0] != 'G' || !(s->param > 0)) return SISR_E_CORRUPT;
    double bits;
    return grd_run(c, s->param, &bits, v);
}

const bench_codec bench_codec_gauss_rd = {
    .name = "gauss-rd",
    .about = "reference, not a codec: the bits of an ideal coder of a Gaussian source with the "
             "clip's second-order statistics (PCA across the rotation and the position channels, "
             "block DCT of 64 frames along time, each block's octave-band variances, reverse "
             "water-filling at theta = pi/2 E^2 for mean rotation error E, positions at theta P^2 "
             "with P = S * 0.1 * pi/180; the variances not counted); its decoded values "
             "are a realisation of the optimal test channel (programs/bench/codec_gauss_rd.c); "
             "mean-error columns only",
    .lossless = 0,
    .reference = 1,
    .settings = grd_settings,
    .prepare = NULL,
    .free_shared = NULL,
    .encode = grd_encode,
    .decode = grd_decode,
};
