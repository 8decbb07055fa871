/*
 * codec_resample.c - "the strongest simple baseline" of ../shared/BASELINES.md: resample the
 * clip to a lower frame rate R, code it with sisr's own error-bounded predictive coder at a
 * max error e, decode, and resample back to the original frame count.
 *
 * Encoder, per clip and setting (R, e):
 *   1. Continuous channels.  Rotation channels are unwrapped (360-degree jumps removed) and,
 *      for every joint with three rotation channels, the Euler branch is tracked: per frame
 *      the triple (a, b, c) or its equivalent (a + 180, 180 - b, c + 180), whichever is
 *      closer to the previous frame's, so that a switch between the two triples in the data
 *      is not a 180-degree step.  The branch of every sample (o = s x + 180 a, a an integer,
 *      s = -1 on a joint's middle angle when a is odd) is stored exactly, run-length coded,
 *      so decoded angles come back in the file's own branch.
 *   2. Segments.  Frame i starts a new segment when a continuous channel jumps from frame
 *      i - 1 faster than RS_CUT_ROT deg/s (rotations) or RS_CUT_POS skeleton sizes/s
 *      (positions): the rest-pose first frames of every cmu_daz clip, Euler angles spinning
 *      through gimbal lock (a and c turning by 100 degrees in one frame while b passes 90),
 *      cuts in a take, and fast motion.  Each segment of at least RS_MIN_SEG frames is
 *      resampled on its own; shorter ones keep every frame.  Every (R, e) is offered twice,
 *      with segments and "whole" (the clip in one piece), because neither wins on both
 *      metrics; on the 16 cmu_daz clips: whole, interpolating across the jumps, has max
 *      errors of 46 (60 fps) to 122 deg (15 fps) at any e, the segments 4 to 15 deg; at
 *      matched mean error the segments cost nothing up to a mean of 0.1 deg, and 7 to 12 %
 *      more bytes from 0.2 to 0.8 deg (the frames kept whole around fast motion).
 *   3. Resampling of a segment of L frames to m = sisr_x_resample_len(L, R * frame_time) samples,
 *      the first and last at the segment's first and last frames (lib/common/resample.h).  The
 *      m samples are not the curve's values at the new instants but the least-squares fit:
 *      the samples whose Catmull-Rom interpolation back to the L frames (sisr_x_resample_cubic,
 *      exactly what the decoder does) is closest to the original (a banded normal system).
 *      On cmu_daz that is about 1 % smaller than point sampling at the same mean error and
 *      halves the max error.
 *   4. The M samples of all segments are written as BVH text (the file's skeleton section,
 *      Frames: M, Frame Time scaled, values with 6 decimals) and coded by
 *      sisr_compress_stream --method predictive --max-error e, the position bound automatic
 *      (scaled by the skeleton).  The .sisr header (the skeleton, about 1.2 KB for a CMU
 *      clip) is counted, as in sisr's own files.
 * Decoder: sisr_decompress_stream, the text parsed into M frames, each segment resampled
 * back by sisr_x_resample_cubic, and the branches put back.
 *
 * No error bound: at rate R the error is whatever the curve holds above R/2 Hz, plus up to
 * about 1.25 e of interpolated quantisation error.  A setting whose R is not below the clip's
 * own rate codes the clip at its own rate (then this is the predictive coder on the
 * continuous channels).
 *
 * Settings: ne = max(5, ceil(points / 2)) values of e (at most max / 10), geometric from 0.02
 * to 4 degrees, times R in {60, 45, 30, 20, 15} fps, times {segments, whole}: 10 ne settings,
 * 50 at the default points 8 (this codec runs at about 100 MB/s of BVH text: the 50 cost
 * what 8 of sisr's do).  Denser than `points` on purpose: the harness interpolates each
 * codec's lower envelope at matched error, and on cmu_daz the envelope of 3 values of e
 * (30 settings) was up to 27 % above that of 5 at mean errors of 0.02 to 0.05 deg; 5 are
 * within 7 % of 8.  Ordered by e ascending, then R descending, segments before whole (the
 * most accurate first).  param = 10000 whole + 100 R + e (e < 100), label "R=30 e=0.1" or
 * "R=30 e=0.1 whole".
 *
 * Bytes: 'R' 1, varint R (0 = not resampled), varint n, varint M, varint C, the side
 * information (u8 0 raw / 1 zstd -19, varint raw length, varint stored length, bytes), then
 * the .sisr file.  Side information: varint segment count, per segment varint frames L and
 * varint L - m; per channel a kind (0 not rotation, 1 rotation, 2 middle angle of a 3-angle
 * joint) and for rotation channels a varint run count and per run a zigzag varint change of
 * a and a varint length.
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#include "bench.h"
#include "parse.h"
#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"

#define RS_MAGIC 'R'
#define RS_VERSION_BYTE 1
#define RS_E_LO 0.02
#define RS_E_HI 4.0
#define RS_DECIMALS 6 /* of the intermediate BVH text: 1e-6 deg, far below any e */

static const int RS_RATES[] = {60, 45, 30, 20, 15};
#define RS_NRATES ((int)(sizeof RS_RATES / sizeof RS_RATES[0]))

/* ------------------------------------------------------------------ settings */

/* param = 10000 whole + 100 R + e (whole = 1: no segments; e < 100). */
#define RS_WHOLE 10000.0

static int rs_settings(int points, bench_setting *out, int max)
{
    int ne = (points + 1) / 2, per_e = 2 * RS_NRATES;
    if (ne < 5) ne = 5;
    if (ne > max / per_e) ne = max / per_e > 2 ? max / per_e : 2;
    int k = 0;
    for (int i = 0; i < ne; i++) {
        double e = RS_E_LO * pow(RS_E_HI / RS_E_LO, (double)i / (ne - 1));
        char num[32];
        snprintf(num, sizeof num, "%.3g", e);
        e = strtod(num, NULL);
        for (int r = 0; r < RS_NRATES; r++)
            for (int whole = 0; whole < 2 && k < max; whole++, k++) {
                out[k].param = RS_WHOLE * whole + 100.0 * RS_RATES[r] + e;
                snprintf(out[k].label, sizeof out[k].label, "R=%d e=%s%s", RS_RATES[r], num,
                         whole ? " whole" : "");
            }
    }
    return k;
}

static void rs_param(const bench_setting *s, int *R, double *e, int *whole)
{
    double p = s->param;
    *whole = p >= RS_WHOLE;
    if (*whole) p -= RS_WHOLE;
    *R = (int)floor(p / 100.0);
    *e = round((p - 100.0 * *R) * 1e9) / 1e9; /* the labels' 3 digits, exactly */
}

/* ------------------------------------------------------------------ branches */

enum { K_NONE = 0, K_ROT = 1, K_MID = 2 };

/* Kind of every channel, and unit3[j] = the joint's first rotation channel for the three
 * rotation channels of a 3-angle joint (-1 elsewhere). */
static int channel_kinds(const sisr_skeleton *h, unsigned char *kind, int *unit3)
{
    for (int j = 0; j < h->nchannels; j++) { kind[j] = K_NONE; unit3[j] = -1; }
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        int rc[6], nr = 0, axes = 0;
        for (int j = 0; j < nd->nch; j++)
            if (SISR_IS_ROT(nd->ch[j])) {
                rc[nr++] = nd->first_channel + j;
                axes |= 1 << SISR_AXIS(nd->ch[j]);
                kind[nd->first_channel + j] = K_ROT;
            }
        /* (a, b, c) ~ (a + 180, 180 - b, c + 180) needs three distinct axes */
        if (nr == 3 && axes == 7) {
            kind[rc[1]] = K_MID;
            for (int t = 0; t < 3; t++) unit3[rc[t]] = rc[0];
        }
    }
    return SISR_OK;
}

/* x - 360 w nearest to ref; returns w. */
static double nearest_wrap(double x, double ref, double *w)
{
    *w = round((x - ref) / 360.0);
    return x - 360.0 * *w;
}

/* Continuous values cv and branches a (n x C) of the values v, for the channel kinds. */
static void branch_track(const double *v, size_t n, int C, const unsigned char *kind,
                         const int *unit3, double *cv, int32_t *a)
{
    size_t Cs = (size_t)C;
    for (int j = 0; j < C; j++) {
        if (kind[j] == K_NONE) {
            for (size_t i = 0; i < n; i++) { cv[i * Cs + j] = v[i * Cs + j]; a[i * Cs + j] = 0; }
            continue;
        }
        if (unit3[j] >= 0) continue; /* below, per joint */
        for (size_t i = 0; i < n; i++) {
            double x = v[i * Cs + j], w = 0;
            cv[i * Cs + j] = i ? nearest_wrap(x, cv[(i - 1) * Cs + j], &w) : x;
            a[i * Cs + j] = (int32_t)(2 * w);
        }
    }
    for (int j0 = 0; j0 < C; j0++) {
        if (unit3[j0] != j0) continue;
        int ch[3], t = 0;
        for (int j = j0; j < C && t < 3; j++)
            if (unit3[j] == j0) ch[t++] = j;
        int flip = 0;
        for (size_t i = 0; i < n; i++) {
            const double *x = v + i * Cs;
            if (i == 0) {
                for (t = 0; t < 3; t++) { cv[ch[t]] = x[ch[t]]; a[ch[t]] = 0; }
                continue;
            }
            const double *p = cv + (i - 1) * Cs;
            double y[2][3], w[2][3], d[2] = {0, 0};
            for (int f = 0; f < 2; f++)
                for (t = 0; t < 3; t++) {
                    double o = x[ch[t]];
                    double z = f == 0 ? o : t == 1 ? 180.0 - o : o + 180.0;
                    y[f][t] = nearest_wrap(z, p[ch[t]], &w[f][t]);
                    d[f] += (y[f][t] - p[ch[t]]) * (y[f][t] - p[ch[t]]);
                }
            if (d[1 - flip] < d[flip]) flip = 1 - flip;
            for (t = 0; t < 3; t++) {
                cv[i * Cs + ch[t]] = y[flip][t];
                double ww = w[flip][t];
                double br = flip == 0 ? 2 * ww : t == 1 ? 1 - 2 * ww : 2 * ww - 1;
                a[i * Cs + ch[t]] = (int32_t)br;
            }
        }
    }
}

/* o = s x + 180 a (s = -1 for a middle angle with a odd). */
static double branch_apply(double x, int kind, int32_t a)
{
    return (kind == K_MID && (a & 1) ? -x : x) + 180.0 * a;
}

static void side_write(sisr_buf *b, size_t n, int C, const unsigned char *kind, const int32_t *a)
{
    for (int j = 0; j < C; j++) {
        sisr_buf_u8(b, kind[j]);
        if (kind[j] == K_NONE) continue;
        size_t runs = 0;
        for (size_t i = 0; i < n; i++)
            if (i == 0 || a[i * (size_t)C + j] != a[(i - 1) * (size_t)C + j]) runs++;
        sisr_buf_varint(b, runs);
        int32_t prev = 0;
        for (size_t i = 0; i < n;) {
            int32_t cur = a[i * (size_t)C + j];
            size_t len = 1;
            while (i + len < n && a[(i + len) * (size_t)C + j] == cur) len++;
            sisr_buf_svarint(b, (int64_t)cur - prev);
            sisr_buf_varint(b, len);
            prev = cur;
            i += len;
        }
    }
}

static int side_read(sisr_rd *r, size_t n, int C, unsigned char *kind, int32_t *a)
{
    for (int j = 0; j < C; j++) {
        kind[j] = (unsigned char)sisr_rd_u8(r);
        if (kind[j] > K_MID) return SISR_E_CORRUPT;
        if (kind[j] == K_NONE) {
            for (size_t i = 0; i < n; i++) a[i * (size_t)C + j] = 0;
            continue;
        }
        uint64_t runs = sisr_rd_varint(r);
        int64_t cur = 0;
        size_t i = 0;
        for (uint64_t k = 0; k < runs && !r->err; k++) {
            cur += sisr_rd_svarint(r);
            uint64_t len = sisr_rd_varint(r);
            if (len == 0 || len > n - i || cur < INT32_MIN || cur > INT32_MAX)
                return SISR_E_CORRUPT;
            for (uint64_t t = 0; t < len; t++, i++) a[i * (size_t)C + j] = (int32_t)cur;
        }
        if (r->err) return SISR_E_TRUNCATED;
        if (i != n) return SISR_E_CORRUPT;
    }
    return r->err ? SISR_E_TRUNCATED : SISR_OK;
}

/* ------------------------------------------------------------------ least-squares samples */

/* Row i of the n x m matrix of sisr_x_resample_cubic(m -> n): weights w[0..3] on the samples
 * first..first+3 (the end extrapolation folded in); m >= 4, n >= 2. */
static size_t cr_row(size_t i, size_t n, size_t m, double w[4])
{
    uint64_t num = (uint64_t)i * (m - 1);
    size_t k = (size_t)(num / (n - 1));
    double u = (double)(num % (n - 1)) / (double)(n - 1);
    size_t first = k >= 1 ? k - 1 : 0;
    if (first > m - 4) first = m - 4;
    w[0] = w[1] = w[2] = w[3] = 0;
    if (u == 0) {
        w[k - first] = 1;
        return first;
    }
    double u2 = u * u, u3 = u2 * u;
    double v[4] = {0.5 * (-u + 2 * u2 - u3), 1 - 2.5 * u2 + 1.5 * u3, 0.5 * (u + 4 * u2 - 3 * u3),
                   0.5 * (u3 - u2)};
    for (int t = 0; t < 4; t++) {
        long idx = (long)k - 1 + t;
        if (idx < 0) { /* x[-1] = 2 x[0] - x[1] */
            w[0 - first] += 2 * v[t];
            w[1 - first] -= v[t];
        } else if ((size_t)idx >= m) { /* x[m] = 2 x[m-1] - x[m-2] */
            w[m - 1 - first] += 2 * v[t];
            w[m - 2 - first] -= v[t];
        } else {
            w[(size_t)idx - first] += v[t];
        }
    }
    return first;
}

/* p (m x C) minimising sum over frames of |interpolated p - cv|^2, per channel. */
static int ls_samples(const double *cv, size_t n, int C, double *p, size_t m)
{
    size_t Cs = (size_t)C;
    double *G = calloc(m * 4, sizeof *G); /* G[j*4 + d] = (A^T A)[j][j-d] */
    if (!G) return SISR_E_NOMEM;
    memset(p, 0, sizeof *p * m * Cs);
    for (size_t i = 0; i < n; i++) {
        double w[4];
        size_t f = cr_row(i, n, m, w);
        for (int s = 0; s < 4; s++) {
            for (int t = 0; t <= s; t++) G[(f + s) * 4 + (s - t)] += w[s] * w[t];
            if (w[s] != 0)
                for (size_t j = 0; j < Cs; j++) p[(f + s) * Cs + j] += w[s] * cv[i * Cs + j];
        }
    }
    /* banded Cholesky, a tiny ridge for safety */
    double tr = 0;
    for (size_t j = 0; j < m; j++) tr += G[j * 4];
    double ridge = 1e-12 * tr / (double)m;
    for (size_t j = 0; j < m; j++) {
        G[j * 4] += ridge;
        for (size_t i = j >= 3 ? j - 3 : 0; i <= j; i++) {
            double sum = G[j * 4 + (j - i)];
            for (size_t k = j >= 3 ? j - 3 : 0; k < i; k++)
                sum -= G[j * 4 + (j - k)] * G[i * 4 + (i - k)];
            if (i == j) {
                if (!(sum > 0)) { free(G); return SISR_E_GENERIC; }
                G[j * 4] = sqrt(sum);
            } else {
                G[j * 4 + (j - i)] = sum / G[i * 4];
            }
        }
    }
    for (size_t c = 0; c < Cs; c++) {
        for (size_t j = 0; j < m; j++) { /* L y = b */
            double sum = p[j * Cs + c];
            for (size_t k = j >= 3 ? j - 3 : 0; k < j; k++)
                sum -= G[j * 4 + (j - k)] * p[k * Cs + c];
            p[j * Cs + c] = sum / G[j * 4];
        }
        for (size_t j = m; j-- > 0;) { /* L^T x = y */
            double sum = p[j * Cs + c];
            for (size_t k = j + 1; k < m && k <= j + 3; k++)
                sum -= G[k * 4 + (k - j)] * p[k * Cs + c];
            p[j * Cs + c] = sum / G[j * 4];
        }
    }
    free(G);
    return SISR_OK;
}

/* ------------------------------------------------------------------ BVH text of m frames */

static int write_bvh(const sisr_skeleton *h, const double *p, size_t m, double frame_time,
                     unsigned char **out, size_t *out_len)
{
    char ft[32];
    snprintf(ft, sizeof ft, "%.9g", frame_time);
    sisr_motion mo = {*h, m, (double *)(uintptr_t)p}; /* a view: written, never freed */
    mo.skel.frame_time_text = ft;
    char *t = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&t, &len);
    if (!f) return SISR_E_NOMEM;
    int rc = sisr_motion_write(&mo, f, RS_DECIMALS);
    if (fclose(f) != 0 && rc == SISR_OK) rc = SISR_E_NOMEM;
    if (rc != SISR_OK) {
        free(t);
        return rc == SISR_E_PARAM ? SISR_E_LIMIT : rc;
    }
    *out = (unsigned char *)t;
    *out_len = len;
    return SISR_OK;
}

/* ------------------------------------------------------------------ segments */


/* Frame i starts a new segment when some channel jumps from frame i - 1 by more than a
 * rotation speed of RS_CUT_ROT deg/s or a position speed of RS_CUT_POS skeleton sizes per
 * second, measured over max(frame time, 1/120 s): 10 deg and 5 % of the skeleton per frame
 * at 120 fps.  RS_CUT_ROT measured on cmu_daz: 800 and 1500 deg/s gave the same mean-error
 * curve, max errors at 15 fps of 11 and 20 deg. */
#define RS_CUT_ROT 1000.0
#define RS_CUT_POS 6.0
#define RS_MIN_SEG 8

static size_t find_cuts(const double *cv, size_t n, int C, const unsigned char *kind,
                        double ft, double S, size_t *len)
{
    size_t Cs = (size_t)C, nseg = 0, start = 0;
    double dt = ft > 1.0 / 120 ? ft : 1.0 / 120;
    double trot = RS_CUT_ROT * dt, tpos = (S > 0 ? S : INFINITY) * RS_CUT_POS * dt;
    for (size_t i = 1; i <= n; i++) {
        int cut = i == n;
        for (size_t j = 0; j < Cs && !cut; j++) {
            double d = fabs(cv[i * Cs + j] - cv[(i - 1) * Cs + j]);
            cut = d > (kind[j] != K_NONE ? trot : tpos);
        }
        if (cut) {
            len[nseg++] = i - start;
            start = i;
        }
    }
    return nseg;
}

/* ------------------------------------------------------------------ encode, decode */

static int rs_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                     size_t *out_len)
{
    (void)ctx;
    int R, whole;
    double e;
    rs_param(s, &R, &e, &whole);
    if (R <= 0 || !(e > 0)) return SISR_E_PARAM;
    size_t n = c->n, Cs = (size_t)c->C, M = 0, nseg = 0, one = Cs ? Cs : 1;
    double ft = c->h.frame_time, factor = R * ft;
    int resampling = n >= RS_MIN_SEG && ft > 0 && factor < 0.99;
    unsigned char *kind = malloc(one);
    int *unit3 = malloc(sizeof *unit3 * one);
    double *cv = malloc(sizeof *cv * (n ? n : 1) * one);
    double *p = malloc(sizeof *p * (n ? n : 1) * one);
    int32_t *a = malloc(sizeof *a * (n ? n : 1) * one);
    size_t *cut = malloc(sizeof *cut * (n ? n : 1));       /* frames per segment */
    size_t *seg = malloc(sizeof *seg * 2 * (n ? n : 1));   /* frames, samples per segment */
    unsigned char *text = NULL, *sz = NULL, *zs = NULL;
    size_t text_len = 0, sz_len = 0;
    sisr_buf side = {0}, b = {0};
    int rc = kind && unit3 && cv && p && a && cut && seg ? SISR_OK : SISR_E_NOMEM;
    if (rc == SISR_OK) {
        channel_kinds(&c->h, kind, unit3);
        branch_track(c->v, n, c->C, kind, unit3, cv, a);
        nseg = !n ? 0 : whole ? (cut[0] = n, 1)
                             : find_cuts(cv, n, c->C, kind, ft, bench_skeleton_size(&c->h), cut);
        for (size_t k = 0, f = 0; k < nseg && rc == SISR_OK; k++) {
            size_t L = cut[k], m = L;
            if (resampling && L >= RS_MIN_SEG) {
                m = sisr_x_resample_len(L, factor);
                if (m < 4 || m >= L) m = L;
            }
            seg[2 * k] = L;
            seg[2 * k + 1] = m;
            if (m == L) memcpy(p + M * Cs, cv + f * Cs, sizeof *p * L * Cs);
            else rc = ls_samples(cv + f * Cs, L, c->C, p + M * Cs, m);
            f += L;
            M += m;
        }
    }
    if (rc == SISR_OK) {
        double ft_m = M > 1 && n > 1 ? ft * (double)(n - 1) / (double)(M - 1) : ft;
        rc = write_bvh(&c->h, p, M, ft_m, &text, &text_len);
    }
    if (rc == SISR_OK)
        rc = bench_sisr_compress(text, text_len, SISR_METHOD_PREDICTIVE, e, &sz, &sz_len);
    if (rc == SISR_OK) {
        sisr_buf_varint(&side, nseg);
        for (size_t k = 0; k < nseg; k++) {
            sisr_buf_varint(&side, seg[2 * k]);
            sisr_buf_varint(&side, seg[2 * k] - seg[2 * k + 1]);
        }
        side_write(&side, n, c->C, kind, a);
        size_t zcap = ZSTD_compressBound(side.len), zlen = 0;
        zs = malloc(zcap);
        if (zs) {
            zlen = ZSTD_compress(zs, zcap, side.data, side.len, 19);
            if (ZSTD_isError(zlen)) zlen = 0;
        }
        sisr_buf_u8(&b, RS_MAGIC);
        sisr_buf_u8(&b, RS_VERSION_BYTE);
        sisr_buf_varint(&b, resampling ? (uint64_t)R : 0);
        sisr_buf_varint(&b, n);
        sisr_buf_varint(&b, M);
        sisr_buf_varint(&b, Cs);
        int z = zlen > 0 && zlen < side.len;
        sisr_buf_u8(&b, (unsigned)z);
        sisr_buf_varint(&b, side.len);
        sisr_buf_bytes(&b, z ? zs : side.data, z ? zlen : side.len);
        sisr_buf_put(&b, sz, sz_len);
        if (side.oom || b.oom) rc = SISR_E_NOMEM;
    }
    free(kind);
    free(unit3);
    free(cv);
    free(p);
    free(a);
    free(cut);
    free(seg);
    free(text);
    free(sz);
    free(zs);
    sisr_buf_free(&side);
    if (rc != SISR_OK) { sisr_buf_free(&b); return rc; }
    *out = b.data;
    *out_len = b.len;
    return SISR_OK;
}

static int rs_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                     const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    sisr_rd r;
    sisr_rd_init(&r, in, len);
    if (sisr_rd_u8(&r) != RS_MAGIC || sisr_rd_u8(&r) != RS_VERSION_BYTE) return SISR_E_FORMAT;
    uint64_t R = sisr_rd_varint(&r), n = sisr_rd_varint(&r), M = sisr_rd_varint(&r);
    uint64_t C = sisr_rd_varint(&r);
    unsigned z = sisr_rd_u8(&r);
    uint64_t raw_len = sisr_rd_varint(&r);
    size_t stored_len;
    const unsigned char *stored = sisr_rd_bytes(&r, &stored_len, len);
    if (r.err || !stored) return SISR_E_TRUNCATED;
    (void)R;
    if (n != c->n || C != (uint64_t)c->C || z > 1 || M > n || (n > 0 && M == 0) ||
        raw_len > (uint64_t)64 * (C + 1) * (n + 1))
        return SISR_E_CORRUPT;
    size_t Cs = (size_t)C, one = Cs ? Cs : 1;
    unsigned char *raw = NULL, *text = NULL;
    size_t text_len = 0;
    unsigned char *kind = malloc(one);
    int32_t *a = malloc(sizeof *a * (n ? n : 1) * one);
    double *p = malloc(sizeof *p * (M ? M : 1) * one);
    size_t *seg = malloc(sizeof *seg * 2 * (n ? n : 1));
    int rc = kind && a && p && seg ? SISR_OK : SISR_E_NOMEM;
    const unsigned char *side = stored;
    if (rc == SISR_OK && z) {
        raw = malloc(raw_len ? raw_len : 1);
        if (!raw) rc = SISR_E_NOMEM;
        else if (ZSTD_decompress(raw, raw_len, stored, stored_len) != raw_len) rc = SISR_E_CORRUPT;
        side = raw;
    } else if (rc == SISR_OK && stored_len != raw_len) {
        rc = SISR_E_CORRUPT;
    }
    size_t nseg = 0;
    if (rc == SISR_OK) {
        sisr_rd sr;
        sisr_rd_init(&sr, side, raw_len);
        uint64_t ns = sisr_rd_varint(&sr), fsum = 0, msum = 0;
        if (ns > n) rc = SISR_E_CORRUPT;
        for (uint64_t k = 0; k < ns && rc == SISR_OK; k++) {
            uint64_t L = sisr_rd_varint(&sr), d = sisr_rd_varint(&sr);
            if (sr.err) { rc = SISR_E_TRUNCATED; break; }
            if (L == 0 || d >= L || L > n - fsum || (d > 0 && L - d < 4)) rc = SISR_E_CORRUPT;
            seg[2 * k] = (size_t)L;
            seg[2 * k + 1] = (size_t)(L - d);
            fsum += L;
            msum += L - d;
        }
        nseg = (size_t)ns;
        if (rc == SISR_OK && (fsum != n || msum != M)) rc = SISR_E_CORRUPT;
        if (rc == SISR_OK) rc = side_read(&sr, n, c->C, kind, a);
        if (rc == SISR_OK && sisr_rd_left(&sr) != 0) rc = SISR_E_CORRUPT;
    }
    if (rc == SISR_OK) rc = bench_sisr_decompress(r.p, sisr_rd_left(&r), &text, &text_len);
    if (rc == SISR_OK) rc = bench_parse_bvh_frames(text, text_len, c->C, M, p);
    for (size_t k = 0, f = 0, q = 0; k < nseg && rc == SISR_OK; k++) {
        size_t L = seg[2 * k], m = seg[2 * k + 1];
        if (m == L) memcpy(v + f * Cs, p + q * Cs, sizeof *v * L * Cs);
        else
            for (size_t j = 0; j < Cs && rc == SISR_OK; j++)
                if (sisr_x_resample_cubic(p + q * Cs + j, m, Cs, v + f * Cs + j, L, Cs) != 0)
                    rc = SISR_E_CORRUPT;
        f += L;
        q += m;
    }
    if (rc == SISR_OK)
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < Cs; j++)
                if (kind[j] != K_NONE)
                    v[i * Cs + j] = branch_apply(v[i * Cs + j], kind[j], a[i * Cs + j]);
    free(kind);
    free(a);
    free(p);
    free(seg);
    free(raw);
    free(text);
    return rc;
}

const bench_codec bench_codec_resample = {
    .name = "resample",
    .about = "resample to R = 60..15 fps (least-squares Catmull-Rom samples, Euler branches "
             "tracked and stored, segments cut at jumps or whole), sisr --method predictive "
             "at e = 0.02..4 deg, Catmull-Rom back (lib/common/resample.h)",
    .lossless = 0,
    .settings = rs_settings,
    .encode = rs_encode,
    .decode = rs_decode,
};
