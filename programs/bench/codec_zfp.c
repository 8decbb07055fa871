/*
 * codec_zfp.c - LLNL zfp in fixed-accuracy mode (../shared/BASELINES.md): |decoded - value|
 * <= tolerance for every value, on the Euler-unwrapped channels (360-degree jumps removed,
 * so decoded angles may differ from the file's by a multiple of 360: the harness's rotation
 * error is wrap-aware).
 *
 * The setting is the rotation tolerance t in degrees, from 0.01 to 16 geometric (zfp's real
 * error is typically 4 to 8 times below its tolerance, so the sweep reaches further than
 * sisr's); position channels get t scaled by the skeleton like sisr's automatic position
 * bound, S * 0.1 * t * pi / 180 (S = the rest pose's bounding-box diagonal).  Rotation and
 * position channels are two separate zfp fields, each with its own tolerance, in one of two
 * layouts, whichever is smaller for the clip (the layout is stored):
 *   1D  every channel along time, the channels one after another (each padded to a multiple
 *       of 4 samples by repeating its last value, so that no zfp block mixes two channels);
 *   2D  frames x channels (zfp blocks of 4 frames x 4 neighbouring channels).
 * Measured on the 16 cmu_daz clips: at one tolerance 2D is 1.07 to 1.31 times larger on every
 * clip (its error is lower too); at matched mean rotation error 1D is 2 to 14 % smaller, and
 * at matched max error about equal, so the per-clip choice is 1D in practice.
 *
 * Bytes: 'Z' 1, layout (0 1D, 1 2D), varint frames, varint channels, f64 rotation and
 * position tolerances, a bit per channel (1 = rotation), then per field (rotation, position)
 * a varint length and zfp's stream (no zfp header: the decoder sets the same mode).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zfp.h>

#include "bench.h"
#include "sisr.h"

#define ZFP_T_LO 0.01
#define ZFP_T_HI 16.0
#define ZFP_MAGIC 'Z'
#define ZFP_VERSION_BYTE 1

static int zfp_settings(int points, bench_setting *out, int max)
{
    int k = points < max ? points : max;
    if (k <= 0) return 0;
    for (int i = 0; i < k; i++) {
        double t = k == 1 ? 0.1 : ZFP_T_LO * pow(ZFP_T_HI / ZFP_T_LO, (double)i / (k - 1));
        char num[32];
        snprintf(num, sizeof num, "%.3g", t);
        out[i].param = strtod(num, NULL);
        snprintf(out[i].label, sizeof out[i].label, "tol=%s", num);
    }
    return k;
}


static double pos_tolerance(const sisr_skeleton *h, double t)
{
    double S = bench_skeleton_size(h);
    double tp = (S > 0 ? S : 1.0) * 0.1 * t * (3.14159265358979323846 / 180.0);
    return tp < 1e-6 ? 1e-6 : tp;
}

/* 1 for the rotation channels of a frame, 0 for the position ones. */
static unsigned char *rotation_mask(const sisr_skeleton *h)
{
    unsigned char *rot = calloc((size_t)(h->nchannels > 0 ? h->nchannels : 1), 1);
    if (!rot) return NULL;
    for (int i = 0; i < h->nnodes; i++)
        for (int j = 0; j < h->nodes[i].nch; j++)
            rot[h->nodes[i].first_channel + j] = SISR_IS_ROT(h->nodes[i].ch[j]) ? 1 : 0;
    return rot;
}

/* Values of channel j (stride C) with 360-degree jumps removed, into out (stride 1). */
static void unwrap(const double *v, size_t n, size_t C, double *out)
{
    for (size_t i = 0; i < n; i++) {
        double x = v[i * C];
        out[i] = i == 0 ? x : x - 360.0 * round((x - out[i - 1]) / 360.0);
    }
}

/* The layout of one field: g channels of n frames. */
static size_t pad4(size_t n) { return (n + 3) / 4 * 4; }

static void field_dims(int layout, size_t n, size_t g, size_t *nx, size_t *ny)
{
    if (layout == 0) { *nx = pad4(n) * g; *ny = 0; }
    else { *nx = g; *ny = n; }
}

/* Fills the field array a (size from field_dims) from the unwrapped channels u[k] (n each). */
static void field_fill(int layout, size_t n, size_t g, double *const *u, double *a)
{
    size_t n4 = pad4(n);
    for (size_t k = 0; k < g; k++)
        for (size_t i = 0; i < (layout == 0 ? n4 : n); i++) {
            double x = u[k][i < n ? i : n - 1];
            if (layout == 0) a[k * n4 + i] = x;
            else a[i * g + k] = x;
        }
}

static double field_get(int layout, size_t n, size_t g, const double *a, size_t k, size_t i)
{
    return layout == 0 ? a[k * pad4(n) + i] : a[i * g + k];
}

static zfp_field *make_field(double *a, size_t nx, size_t ny)
{
    return ny ? zfp_field_2d(a, zfp_type_double, nx, ny) : zfp_field_1d(a, zfp_type_double, nx);
}

/* Compresses a (nx, ny) with tolerance tol and appends varint length + bytes to b. */
static int zfp_put(sisr_buf *b, double *a, size_t nx, size_t ny, double tol)
{
    zfp_field *f = make_field(a, nx, ny);
    zfp_stream *z = zfp_stream_open(NULL);
    if (!f || !z) { zfp_field_free(f); zfp_stream_close(z); return SISR_E_NOMEM; }
    zfp_stream_set_accuracy(z, tol);
    size_t cap = zfp_stream_maximum_size(z, f);
    void *buf = malloc(cap ? cap : 1);
    bitstream *bs = buf ? stream_open(buf, cap) : NULL;
    int rc = bs ? SISR_OK : SISR_E_NOMEM;
    if (rc == SISR_OK) {
        zfp_stream_set_bit_stream(z, bs);
        zfp_stream_rewind(z);
        size_t len = zfp_compress(z, f);
        if (len == 0) rc = SISR_E_GENERIC;
        else sisr_buf_bytes(b, buf, len);
    }
    if (bs) stream_close(bs);
    free(buf);
    zfp_stream_close(z);
    zfp_field_free(f);
    return rc;
}

/* Decompresses len bytes at p into a (nx, ny) with tolerance tol.  zfp reads its stream
 * without bounds checks: the bytes are copied into a zero-padded buffer of the largest size
 * a stream of this field can have, so a damaged stream cannot make it read past the end. */
static int zfp_get(const unsigned char *p, size_t len, double *a, size_t nx, size_t ny,
                   double tol)
{
    zfp_field *f = make_field(a, nx, ny);
    zfp_stream *z = zfp_stream_open(NULL);
    int rc = f && z ? SISR_OK : SISR_E_NOMEM;
    size_t cap = 0;
    void *buf = NULL;
    bitstream *bs = NULL;
    if (rc == SISR_OK) {
        zfp_stream_set_accuracy(z, tol);
        cap = zfp_stream_maximum_size(z, f);
        if (len > cap) rc = SISR_E_CORRUPT;
    }
    if (rc == SISR_OK && (!(buf = calloc(cap, 1)) || !(bs = stream_open(buf, cap))))
        rc = SISR_E_NOMEM;
    if (rc == SISR_OK) {
        memcpy(buf, p, len);
        zfp_stream_set_bit_stream(z, bs);
        zfp_stream_rewind(z);
        size_t used = zfp_decompress(z, f);
        if (used == 0) rc = SISR_E_CORRUPT;
        else if (used > len) rc = SISR_E_TRUNCATED;
    }
    if (bs) stream_close(bs);
    free(buf);
    zfp_stream_close(z);
    zfp_field_free(f);
    return rc;
}

/* One whole encoding in a layout. */
static int encode_layout(const bench_clip *c, int layout, const unsigned char *rot,
                         double *const *u, double tr, double tp, sisr_buf *b)
{
    size_t n = c->n, C = (size_t)c->C, ng[2] = {0, 0};
    for (size_t j = 0; j < C; j++) ng[rot[j] ? 0 : 1]++;
    sisr_buf_u8(b, ZFP_MAGIC);
    sisr_buf_u8(b, ZFP_VERSION_BYTE);
    sisr_buf_u8(b, (unsigned)layout);
    sisr_buf_varint(b, n);
    sisr_buf_varint(b, C);
    sisr_buf_f64(b, tr);
    sisr_buf_f64(b, tp);
    for (size_t j = 0; j < C; j += 8) {
        unsigned m = 0;
        for (size_t k = 0; k < 8 && j + k < C; k++) m |= (unsigned)rot[j + k] << k;
        sisr_buf_u8(b, m);
    }
    int rc = SISR_OK;
    double **grp = malloc(sizeof *grp * (C ? C : 1));
    if (!grp) return SISR_E_NOMEM;
    for (int kind = 0; kind < 2 && rc == SISR_OK; kind++) {
        size_t g = 0, nx, ny;
        for (size_t j = 0; j < C; j++)
            if ((rot[j] ? 0 : 1) == kind) grp[g++] = u[j];
        if (g == 0 || n == 0) { sisr_buf_varint(b, 0); continue; }
        field_dims(layout, n, g, &nx, &ny);
        double *a = malloc(sizeof *a * nx * (ny ? ny : 1));
        if (!a) { rc = SISR_E_NOMEM; break; }
        field_fill(layout, n, g, grp, a);
        rc = zfp_put(b, a, nx, ny, kind == 0 ? tr : tp);
        free(a);
    }
    free(grp);
    if (rc == SISR_OK && b->oom) rc = SISR_E_NOMEM;
    return rc;
}

static int zfp_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                      size_t *out_len)
{
    (void)ctx;
    size_t n = c->n, C = (size_t)c->C;
    if (!(s->param > 0)) return SISR_E_PARAM;
    double tr = s->param, tp = pos_tolerance(&c->h, s->param);
    unsigned char *rot = rotation_mask(&c->h);
    double *uv = malloc(sizeof *uv * (n ? n : 1) * (C ? C : 1));
    double **u = malloc(sizeof *u * (C ? C : 1));
    if (!rot || !uv || !u) { free(rot); free(uv); free(u); return SISR_E_NOMEM; }
    for (size_t j = 0; j < C; j++) {
        u[j] = uv + j * n;
        if (rot[j] && n) unwrap(c->v + j, n, C, u[j]);
        else for (size_t i = 0; i < n; i++) u[j][i] = c->v[i * C + j];
    }
    sisr_buf best = {0};
    int rc = SISR_OK;
    for (int layout = 0; layout < 2 && rc == SISR_OK; layout++) {
        sisr_buf b = {0};
        rc = encode_layout(c, layout, rot, u, tr, tp, &b);
        if (rc == SISR_OK && (!best.data || b.len < best.len)) {
            sisr_buf_free(&best);
            best = b;
        } else {
            sisr_buf_free(&b);
        }
    }
    free(rot);
    free(uv);
    free(u);
    if (rc != SISR_OK) { sisr_buf_free(&best); return rc; }
    *out = best.data;
    *out_len = best.len;
    return SISR_OK;
}

static int zfp_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                      const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    sisr_rd r;
    sisr_rd_init(&r, in, len);
    if (sisr_rd_u8(&r) != ZFP_MAGIC || sisr_rd_u8(&r) != ZFP_VERSION_BYTE) return SISR_E_FORMAT;
    unsigned layout = sisr_rd_u8(&r);
    uint64_t n = sisr_rd_varint(&r), C = sisr_rd_varint(&r);
    double tol[2];
    tol[0] = sisr_rd_f64(&r);
    tol[1] = sisr_rd_f64(&r);
    if (r.err) return SISR_E_TRUNCATED;
    if (layout > 1 || n != c->n || C != (uint64_t)c->C || !(tol[0] > 0) || !(tol[1] > 0))
        return SISR_E_CORRUPT;
    if (sisr_rd_left(&r) < (C + 7) / 8) return SISR_E_TRUNCATED;
    const unsigned char *mask = r.p;
    r.p += (C + 7) / 8;
    int rc = SISR_OK;
    size_t *idx = malloc(sizeof *idx * (C ? C : 1));
    if (!idx) return SISR_E_NOMEM;
    for (int kind = 0; kind < 2 && rc == SISR_OK; kind++) {
        size_t g = 0, nx, ny, flen;
        for (size_t j = 0; j < C; j++)
            if ((((mask[j / 8] >> (j % 8)) & 1) ? 0 : 1) == kind) idx[g++] = j;
        const unsigned char *p = sisr_rd_bytes(&r, &flen, len);
        if (!p) { rc = r.err ? SISR_E_TRUNCATED : SISR_E_CORRUPT; break; }
        if (g == 0 || n == 0) {
            if (flen != 0) rc = SISR_E_CORRUPT;
            continue;
        }
        if (flen == 0) { rc = SISR_E_CORRUPT; break; }
        field_dims((int)layout, n, g, &nx, &ny);
        double *a = malloc(sizeof *a * nx * (ny ? ny : 1));
        if (!a) { rc = SISR_E_NOMEM; break; }
        rc = zfp_get(p, flen, a, nx, ny, tol[kind]);
        if (rc == SISR_OK)
            for (size_t k = 0; k < g; k++)
                for (size_t i = 0; i < n; i++)
                    v[i * C + idx[k]] = field_get((int)layout, n, g, a, k, i);
        free(a);
    }
    free(idx);
    if (rc == SISR_OK && sisr_rd_left(&r) != 0) rc = SISR_E_CORRUPT;
    return rc;
}

const bench_codec bench_codec_zfp = {
    .name = "zfp",
    .about = "libzfp fixed accuracy on the unwrapped channels, tolerance 0.01..16 deg "
             "(positions S * 0.1 * t * pi / 180), rotation and position fields apart, 1D per "
             "channel or 2D frames x channels, the smaller per clip",
    .lossless = 0,
    .settings = zfp_settings,
    .encode = zfp_encode,
    .decode = zfp_decode,
};
