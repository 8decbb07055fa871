/*
 * test_vocab.c - the skeleton vocabulary of flag VOCAB (vocab.h, SPEC.md 5.1 and Appendix B):
 *
 *   spec         the library's vocabulary is the one Appendix B words, built here from
 *                SPEC.md's own text (its list of names and the rules rewritten in this test),
 *                of the length and CRC-32 the appendix states
 *   files        every sample clip, lossy and lossless, is written with FLAGS2 and VOCAB, and
 *                its prefix frame, found in the CLIP payload, decompresses with this test's
 *                vocabulary (not the library's) to the file's own first bytes
 *   gain         with the vocabulary the prefix frame is smaller than zstd -19 alone
 */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include <zstd.h>

#include "check.h"
#include "sisr.h"
#include "vocab.h"

static char *slurp_path(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long sz = ftell(f);
    rewind(f);
    char *p = malloc((size_t)sz + 1);
    *n = fread(p, 1, (size_t)sz, f);
    p[*n] = 0;
    fclose(f);
    return p;
}

typedef struct {
    char *p;
    size_t n, cap;
} buf;

static void put(buf *b, const char *s, size_t n)
{
    if (b->n + n > b->cap) {
        b->cap = 2 * (b->n + n) + 64;
        b->p = realloc(b->p, b->cap);
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
}

static void line(buf *b, const char *unit, int times, const char *text)
{
    for (int k = 0; k < times; k++) put(b, unit, strlen(unit));
    put(b, text, strlen(text));
    put(b, "\n", 1);
}

/* Appendix B from SPEC.md: V into *v; the stated length and CRC.  0 if the text is not there. */
static int vocab_from_spec(buf *v, unsigned long *len, unsigned long *crc)
{
    size_t n;
    char *spec = slurp_path("SPEC.md", &n);
    if (!spec) return 0;
    char *app = strstr(spec, "## Appendix B. The skeleton vocabulary");
    char *st = app ? strstr(app, "bytes, CRC-32") : NULL;
    char *block = app ? strstr(app, "\n```\n") : NULL;
    char *end = block ? strstr(block + 5, "\n```") : NULL;
    if (!st || !end) {
        free(spec);
        return 0;
    }
    /* "is the byte string V, N bytes, CRC-32\n(2) `hex`" */
    char *vn = strstr(app, "byte string V, ");
    char *tick = strchr(st, '`');
    *len = vn ? strtoul(vn + 15, NULL, 10) : 0;
    *crc = tick ? strtoul(tick + 1, NULL, 16) : 0;
    static const char *const units[3] = {"    ", "  ", "\t"};
    static const char *const rot[4] = {"Zrotation Xrotation Yrotation", "Zrotation Yrotation Xrotation",
                                       "Xrotation Yrotation Zrotation", "Yrotation Xrotation Zrotation"};
    char l[160];
    for (int u = 0; u < 3; u++)
        for (int d = 8; d >= 0; d--) {
            line(v, units[u], d, "JOINT ");
            line(v, units[u], d, "{");
            line(v, units[u], d + 1, "OFFSET 0.000000 0.000000 0.000000");
            for (int k = 0; k < 4; k++) {
                snprintf(l, sizeof l, "CHANNELS 3 %s", rot[k]);
                line(v, units[u], d + 1, l);
            }
            line(v, units[u], d + 1, "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
            line(v, units[u], d + 1, "End Site");
            line(v, units[u], d + 1, "{");
            line(v, units[u], d + 2, "OFFSET 0.000000 0.000000 0.000000");
            line(v, units[u], d + 1, "}");
            line(v, units[u], d, "}");
        }
    line(v, "", 0, "HIERARCHY");
    line(v, "", 0, "ROOT Hips");
    line(v, "", 0, "{");
    line(v, "\t", 1, "OFFSET 0.000000 0.000000 0.000000");
    line(v, "\t", 1, "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
    for (char *p = block + 5; p < end;) {
        while (p < end && (*p == ' ' || *p == '\n')) p++;
        char *q = p;
        while (q < end && *q != ' ' && *q != '\n') q++;
        if (q > p) {
            put(v, "JOINT ", 6);
            put(v, p, (size_t)(q - p));
            put(v, "\n", 1);
        }
        p = q;
    }
    line(v, "", 0, "}");
    line(v, "", 0, "MOTION");
    line(v, "", 0, "Frames: 0");
    line(v, "", 0, "Frame Time: 0.0083333");
    free(spec);
    return 1;
}

/* The CLIP payload of a .sisr image: after the 16-byte file header and the section's 12. */
static int clip_payload(const unsigned char *img, size_t n, const unsigned char **p, size_t *len)
{
    if (n < 16 + 16 || img[16] != 0x01) return 0;
    uint32_t l = (uint32_t)img[20] | (uint32_t)img[21] << 8 | (uint32_t)img[22] << 16 | (uint32_t)img[23] << 24;
    if (16 + 12 + (size_t)l > n) return 0;
    *p = img + 28;
    *len = l;
    return 1;
}

static void test_file(const char *path, int lossless, const buf *v)
{
    sisr_cctx *c = sisr_cctx_create();
    FILE *in = fopen(path, "rb"), *out = tmpfile();
    if (lossless) sisr_cctx_set_param(c, SISR_P_LOSSLESS, 1);
    int rc = in && out ? sisr_compress_stream(c, in, path, out) : SISR_E_IO;
    if (in) fclose(in);
    sisr_cctx_free(c);
    if (!CHECKF(rc == SISR_OK, "%s%s: encode", path, lossless ? " lossless" : "")) {
        if (out) fclose(out);
        return;
    }
    fflush(out);
    long sz = ftell(out);
    rewind(out);
    unsigned char *img = malloc((size_t)sz);
    size_t n = fread(img, 1, (size_t)sz, out);
    fclose(out);
    const unsigned char *p;
    size_t len;
    int ok = clip_payload(img, n, &p, &len);
    CHECKF(ok && (p[8] & 0x80) && (p[9] & 0x02), "%s%s: CLIP flags FLAGS2, flags2 VOCAB (0x%02x 0x%02x)", path,
           lossless ? " lossless" : "", ok ? p[8] : 0, ok ? p[9] : 0);
    /* the prefix frame: the last field, one zstd frame running to the payload's end */
    size_t at = len;
    for (size_t i = len >= 4 ? len - 4 : 0; ok && i > 10; i--)
        if (p[i] == 0x28 && p[i + 1] == 0xB5 && p[i + 2] == 0x2F && p[i + 3] == 0xFD &&
            ZSTD_findFrameCompressedSize(p + i, len - i) == len - i) {
            at = i;
            break;
        }
    size_t fn;
    char *file = slurp_path(path, &fn);
    unsigned long long P = at < len ? ZSTD_getFrameContentSize(p + at, len - at) : 0;
    char *pre = malloc(P ? (size_t)P : 1);
    ZSTD_DCtx *dz = ZSTD_createDCtx();
    size_t got = at < len && P <= fn ? ZSTD_decompress_usingDict(dz, pre, (size_t)P, p + at, len - at, v->p, v->n) : 0;
    CHECKF(at < len && !ZSTD_isError(got) && got == P && P > 0 && memcmp(pre, file, (size_t)P) == 0,
           "%s%s: the prefix frame decompresses with Appendix B's vocabulary to the file's first %llu bytes",
           path, lossless ? " lossless" : "", P);
    size_t cap = ZSTD_compressBound((size_t)P);
    void *z = malloc(cap);
    size_t plain = ZSTD_compress(z, cap, file, (size_t)P, 19);
    CHECKF(!ZSTD_isError(plain) && len - at < plain, "%s%s: %zu bytes with the vocabulary, %zu with zstd -19 alone",
           path, lossless ? " lossless" : "", len - at, plain);
    free(z);
    ZSTD_freeDCtx(dz);
    free(pre);
    free(file);
    free(img);
}

int main(void)
{
    buf v = {0};
    unsigned long len = 0, crc = 0;
    if (!CHECK(vocab_from_spec(&v, &len, &crc), "SPEC.md has Appendix B with its names and figures"))
        return check_done();
    size_t ln;
    const unsigned char *lib = sisri_vocab(&ln);
    CHECKF(v.n == len && (crc32(0, (const unsigned char *)v.p, (uInt)v.n) & 0xffffffffUL) == crc,
           "Appendix B as worded: %zu bytes (stated %lu), CRC-32 as stated (%08lx)", v.n, len, crc);
    CHECKF(lib && ln == v.n && memcmp(lib, v.p, ln) == 0, "the library's vocabulary is Appendix B's (%zu bytes)", ln);
    size_t ln2;
    CHECK(sisri_vocab(&ln2) == lib && ln2 == ln, "built once: the same bytes on a second call");
    static const char *const clips[] = {"corpus/bvh/walk.bvh", "corpus/bvh/run.bvh", "corpus/bvh/jump.bvh",
                                        "corpus/bvh/walk30_allpos.bvh"};
    for (size_t k = 0; k < sizeof clips / sizeof *clips; k++) {
        test_file(clips[k], 0, &v);
        test_file(clips[k], 1, &v);
    }
    free(v.p);
    return check_done();
}
