/*
 * codec_lossless.c - the "what people do today" rows of ../shared/BASELINES.md: the whole BVH
 * text through a general-purpose compressor, one setting each.
 *
 *   xz    liblzma, preset 9 (xz -9: LZMA2, 64 MiB dictionary), CRC-64 check
 *   zstd  libzstd, level 19 (zstd -19), one frame with its content size
 *   gzip  zlib, level 9, deflate with a gzip header (deflateInit2, windowBits 31: gzip -9)
 *
 * Decode decompresses the text and parses it with the project's reader (parse.c), so the
 * values are those of the file, bit for bit.
 */
#include <lzma.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include <zstd.h>

#include "bench.h"
#include "parse.h"
#include "sisr.h"

/* ------------------------------------------------------------------ common */

static int one_setting(const char *label, double param, int points, bench_setting *out, int max)
{
    (void)points;
    if (max < 1) return 0;
    memset(&out[0], 0, sizeof out[0]);
    snprintf(out[0].label, sizeof out[0].label, "%s", label);
    out[0].param = param;
    return 1;
}

static int parse_text(const bench_clip *c, unsigned char *text, size_t len, double *v)
{
    int rc = bench_parse_bvh_values(c, text, len, v);
    free(text);
    return rc;
}

/* Output buffers of the streaming decoders grow by doubling, from a guess. */
static int grow(unsigned char **buf, size_t *cap)
{
    size_t nc = *cap < 4096 ? 4096 : *cap * 2;
    unsigned char *nb = realloc(*buf, nc);
    if (!nb) return -1;
    *buf = nb;
    *cap = nc;
    return 0;
}

/* ------------------------------------------------------------------ xz */

static int xz_settings(int points, bench_setting *out, int max)
{
    return one_setting("-9", 9, points, out, max);
}

static int xz_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                     size_t *out_len)
{
    (void)s;
    (void)ctx;
    size_t cap = lzma_stream_buffer_bound(c->text_len), pos = 0;
    unsigned char *buf = malloc(cap ? cap : 1);
    if (!buf) return SISR_E_NOMEM;
    lzma_ret r = lzma_easy_buffer_encode(9, LZMA_CHECK_CRC64, NULL, c->text, c->text_len, buf,
                                         &pos, cap);
    if (r != LZMA_OK) {
        free(buf);
        return r == LZMA_MEM_ERROR ? SISR_E_NOMEM : SISR_E_GENERIC;
    }
    *out = buf;
    *out_len = pos;
    return SISR_OK;
}

static int xz_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                     const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    lzma_stream z = LZMA_STREAM_INIT;
    if (lzma_stream_decoder(&z, UINT64_MAX, 0) != LZMA_OK) return SISR_E_NOMEM;
    size_t cap = len * 4;
    unsigned char *buf = NULL;
    if (grow(&buf, &cap)) { lzma_end(&z); return SISR_E_NOMEM; }
    z.next_in = in;
    z.avail_in = len;
    z.next_out = buf;
    z.avail_out = cap;
    int rc = SISR_OK;
    for (;;) {
        lzma_ret r = lzma_code(&z, LZMA_FINISH);
        if (r == LZMA_STREAM_END) break;
        if (r == LZMA_OK && z.avail_out == 0) {
            size_t done = cap;
            if (grow(&buf, &cap)) { rc = SISR_E_NOMEM; break; }
            z.next_out = buf + done;
            z.avail_out = cap - done;
            continue;
        }
        rc = r == LZMA_MEM_ERROR ? SISR_E_NOMEM
           : r == LZMA_BUF_ERROR ? SISR_E_TRUNCATED : SISR_E_CORRUPT;
        break;
    }
    size_t tlen = (size_t)z.total_out;
    lzma_end(&z);
    if (rc != SISR_OK) { free(buf); return rc; }
    return parse_text(c, buf, tlen, v);
}

/* ------------------------------------------------------------------ zstd */

static int zstd_settings(int points, bench_setting *out, int max)
{
    return one_setting("-19", 19, points, out, max);
}

static int zstd_encode(const bench_clip *c, const bench_setting *s, void *ctx,
                       unsigned char **out, size_t *out_len)
{
    (void)s;
    (void)ctx;
    size_t cap = ZSTD_compressBound(c->text_len);
    unsigned char *buf = malloc(cap);
    if (!buf) return SISR_E_NOMEM;
    size_t r = ZSTD_compress(buf, cap, c->text, c->text_len, 19);
    if (ZSTD_isError(r)) { free(buf); return SISR_E_GENERIC; }
    *out = buf;
    *out_len = r;
    return SISR_OK;
}

static int zstd_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                       const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    unsigned long long size = ZSTD_getFrameContentSize(in, len);
    if (size == ZSTD_CONTENTSIZE_ERROR) return SISR_E_CORRUPT;
    if (size == ZSTD_CONTENTSIZE_UNKNOWN || size > SIZE_MAX - 1) return SISR_E_UNSUPPORTED;
    unsigned char *buf = malloc((size_t)size + 1);
    if (!buf) return SISR_E_NOMEM;
    size_t r = ZSTD_decompress(buf, (size_t)size + 1, in, len);
    if (ZSTD_isError(r) || r != size) { free(buf); return SISR_E_CORRUPT; }
    return parse_text(c, buf, r, v);
}

/* ------------------------------------------------------------------ gzip */

static int gzip_settings(int points, bench_setting *out, int max)
{
    return one_setting("-9", 9, points, out, max);
}

static int gzip_encode(const bench_clip *c, const bench_setting *s, void *ctx,
                       unsigned char **out, size_t *out_len)
{
    (void)s;
    (void)ctx;
    z_stream z;
    memset(&z, 0, sizeof z);
    if (deflateInit2(&z, 9, Z_DEFLATED, 31, 8, Z_DEFAULT_STRATEGY) != Z_OK) return SISR_E_NOMEM;
    /* deflateBound covers the gzip header and trailer (windowBits 31) */
    size_t cap = deflateBound(&z, (uLong)c->text_len);
    unsigned char *buf = malloc(cap);
    if (!buf) { deflateEnd(&z); return SISR_E_NOMEM; }
    z.next_in = c->text;
    z.next_out = buf;
    int rc = SISR_OK, r;
    /* in pieces: avail_in and avail_out are 32-bit */
    size_t in_left = c->text_len, out_left = cap;
    do {
        uInt in_chunk = in_left > (1u << 30) ? (1u << 30) : (uInt)in_left;
        uInt out_chunk = out_left > (1u << 30) ? (1u << 30) : (uInt)out_left;
        z.avail_in = in_chunk;
        z.avail_out = out_chunk;
        r = deflate(&z, in_left == in_chunk ? Z_FINISH : Z_NO_FLUSH);
        in_left -= in_chunk - z.avail_in;
        out_left -= out_chunk - z.avail_out;
        if (r == Z_STREAM_ERROR || (r == Z_BUF_ERROR && out_left == 0)) {
            rc = SISR_E_GENERIC;
            break;
        }
    } while (r != Z_STREAM_END);
    deflateEnd(&z);
    if (rc != SISR_OK) { free(buf); return rc; }
    *out = buf;
    *out_len = cap - out_left;
    return SISR_OK;
}

static int gzip_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                       const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    z_stream z;
    memset(&z, 0, sizeof z);
    if (inflateInit2(&z, 31) != Z_OK) return SISR_E_NOMEM;
    size_t cap = len * 4, done = 0, in_left = len;
    unsigned char *buf = NULL;
    int rc = grow(&buf, &cap) ? SISR_E_NOMEM : SISR_OK;
    z.next_in = (Bytef *)(uintptr_t)in;
    while (rc == SISR_OK) {
        if (done == cap && grow(&buf, &cap)) { rc = SISR_E_NOMEM; break; }
        uInt in_chunk = in_left > (1u << 30) ? (1u << 30) : (uInt)in_left;
        uInt out_chunk = cap - done > (1u << 30) ? (1u << 30) : (uInt)(cap - done);
        z.avail_in = in_chunk;
        z.next_out = buf + done;
        z.avail_out = out_chunk;
        int r = inflate(&z, Z_NO_FLUSH);
        in_left -= in_chunk - z.avail_in;
        done += out_chunk - z.avail_out;
        if (r == Z_STREAM_END) break;
        if (r == Z_OK) continue;
        if (r == Z_BUF_ERROR && (z.avail_out == 0 || in_left > 0)) continue; /* room, input */
        rc = r == Z_MEM_ERROR ? SISR_E_NOMEM : r == Z_BUF_ERROR ? SISR_E_TRUNCATED
                                                               : SISR_E_CORRUPT;
    }
    inflateEnd(&z);
    if (rc != SISR_OK) { free(buf); return rc; }
    return parse_text(c, buf, done, v);
}

/* ------------------------------------------------------------------ the codecs */

const bench_codec bench_codec_xz = {
    .name = "xz",
    .about = "xz -9 on the BVH text (liblzma preset 9, CRC-64), lossless",
    .lossless = 1,
    .settings = xz_settings,
    .encode = xz_encode,
    .decode = xz_decode,
};

const bench_codec bench_codec_zstd = {
    .name = "zstd",
    .about = "zstd -19 on the BVH text (libzstd level 19), lossless",
    .lossless = 1,
    .settings = zstd_settings,
    .encode = zstd_encode,
    .decode = zstd_decode,
};

const bench_codec bench_codec_gzip = {
    .name = "gzip",
    .about = "gzip -9 on the BVH text (zlib level 9, deflate with a gzip header), lossless",
    .lossless = 1,
    .settings = gzip_settings,
    .encode = gzip_encode,
    .decode = gzip_decode,
};
