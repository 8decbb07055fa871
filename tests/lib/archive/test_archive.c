/*
 * test_archive.c - archives through the public API (SPEC.md 14, sisr.h "archives"):
 *
 *   names          sisri_archive_name_ok: relative '/' paths only (no "..", ".", "//", "\", "/x")
 *   writer         refuses bad names, duplicates, images that are not one clip
 *   round trip     3 clips with small blocks: entries, each clip the bytes of the clip coded
 *                  alone, sisr_get_info / decompress on a one-clip archive
 *   ranges         frame ranges across block boundaries: text equal to the same lines of the
 *                  full decode, floats equal to those lines' numbers, only the blocks needed
 *                  read (sisr_archive_bytes_read)
 *   append         sisr_archive_writer_copy + add: the old bytes unchanged, the old clips
 *                  decode the same, the new one is there
 *   damage         every byte flip of a small archive is reported by open or by decoding
 *                  one of its clips (never a crash, never a silent wrong clip)
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "archive.h"
#include "check.h"
#include "sisr.h"

static unsigned char *slurp(FILE *f, size_t *n)
{
    fflush(f);
    fseeko(f, 0, SEEK_END);
    long sz = ftell(f);
    unsigned char *p = malloc(sz > 0 ? (size_t)sz : 1);
    rewind(f);
    *n = sz > 0 && fread(p, 1, (size_t)sz, f) == (size_t)sz ? (size_t)sz : 0;
    return p;
}

static FILE *mem_in(const void *p, size_t n)
{
    FILE *f = tmpfile();
    if (n) fwrite(p, 1, n, f);
    rewind(f);
    return f;
}

/* One-clip .sisr image of a BVH file (threads: SISR_P_THREADS). */
static unsigned char *encode_t(const char *path, int block, int lossless, int threads, size_t *n)
{
    sisr_cctx *c = sisr_cctx_create();
    FILE *in = fopen(path, "rb"), *out = tmpfile();
    int rc = in && out ? SISR_OK : SISR_E_IO;
    if (!rc) rc = sisr_cctx_set_param(c, SISR_P_THREADS, threads);
    if (!rc && block) rc = sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, block);
    if (!rc && lossless) rc = sisr_cctx_set_param(c, SISR_P_LOSSLESS, 1);
    if (!rc) rc = sisr_compress_stream(c, in, path, out);
    unsigned char *p = rc ? NULL : slurp(out, n);
    if (in) fclose(in);
    if (out) fclose(out);
    sisr_cctx_free(c);
    return p;
}

static unsigned char *encode(const char *path, int block, int lossless, size_t *n)
{
    return encode_t(path, block, lossless, 1, n);
}

/* The BVH text of a whole one-clip image (threads: sisr_dctx_set_threads). */
static char *decode_image_t(const unsigned char *img, size_t n, int threads, size_t *len)
{
    sisr_dctx *d = sisr_dctx_create();
    sisr_dctx_set_threads(d, threads);
    FILE *in = mem_in(img, n), *out = tmpfile();
    int rc = sisr_decompress_stream(d, in, out);
    char *t = rc ? NULL : (char *)slurp(out, len);
    fclose(in);
    fclose(out);
    sisr_dctx_free(d);
    return t;
}

/* The motion lines of a BVH text: pointers to each line after "Frame Time:". */
static size_t motion_lines(char *t, size_t len, char ***lines)
{
    char *p = strstr(t, "Frame Time:");
    size_t n = 0, cap = 1024;
    *lines = malloc(cap * sizeof **lines);
    p = p ? strchr(p, '\n') : NULL;
    while (p && (size_t)(p + 1 - t) < len) {
        p++;
        if (n == cap) *lines = realloc(*lines, (cap *= 2) * sizeof **lines);
        (*lines)[n++] = p;
        p = strchr(p, '\n');
    }
    return n;
}

static char *decode_image(const unsigned char *img, size_t n, size_t *len)
{
    return decode_image_t(img, n, 1, len);
}

/* SISR_P_THREADS and sisr_dctx_set_threads: the same bytes for 1, 2, 3 threads, lossy (auto,
 * sisr) and lossless, with 16-frame blocks so that batches end unevenly. */
static void test_threads(void)
{
    int ok = 1;
    for (int mode = 0; mode < 2; mode++) {
        size_t n1, nt, l1, lt;
        unsigned char *a = encode_t("corpus/bvh/run.bvh", 16, mode, 1, &n1);
        char *t1 = a ? decode_image_t(a, n1, 1, &l1) : NULL;
        for (int t = 2; t <= 3 && a && t1; t++) {
            unsigned char *b = encode_t("corpus/bvh/run.bvh", 16, mode, t, &nt);
            ok &= b && nt == n1 && memcmp(a, b, n1) == 0;
            char *tt = decode_image_t(a, n1, t, &lt);
            ok &= tt && lt == l1 && memcmp(t1, tt, l1) == 0;
            free(b);
            free(tt);
        }
        ok &= a && t1;
        free(a);
        free(t1);
    }
    CHECK(ok, "threads: 2 and 3 threads code and decode the same bytes as 1 (lossy, lossless)");
}

static size_t line_len(const char *l) { const char *e = strchr(l, '\n'); return e ? (size_t)(e - l) : strlen(l); }

static void test_names(void)
{
    static const char *good[] = {"a.bvh", "a/b.bvh", "x/y/z/..bvh", "...", ".a", "a b/c d.bvh"};
    static const char *bad[] = {"", "/a.bvh", "../a.bvh", "a/../b", "a/./b", "./a", "a//b", "a/",
                                "a\\b", "..", ".", "a/\x01"};
    int ok = 1;
    for (size_t i = 0; i < sizeof good / sizeof *good; i++) ok &= sisri_archive_name_ok(good[i], strlen(good[i]));
    CHECK(ok, "names: relative '/' paths are accepted");
    ok = 1;
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
        if (sisri_archive_name_ok(bad[i], strlen(bad[i]))) {
            ok = 0;
            printf("    accepted: '%s'\n", bad[i]);
        }
    CHECK(ok, "names: absolute, '..', '.', empty components, backslash, control characters refused");
}

typedef struct {
    const char *path, *name;
    unsigned char *img;
    size_t len;
    char *text;
    size_t tlen;
} clip;

/* Writes an archive of clips[0..n) to a tmpfile; NULL on failure (reported). */
static FILE *make_archive(clip *clips, size_t n)
{
    FILE *f = tmpfile();
    sisr_archive_writer *w = sisr_archive_writer_create(f);
    int rc = SISR_OK;
    for (size_t i = 0; i < n && rc == SISR_OK; i++)
        rc = sisr_archive_writer_add(w, clips[i].img, clips[i].len, clips[i].name);
    if (rc == SISR_OK) rc = sisr_archive_writer_finish(w);
    if (rc) printf("    writer: %s\n", sisr_archive_writer_message(w));
    sisr_archive_writer_free(w);
    if (rc) {
        fclose(f);
        return NULL;
    }
    rewind(f);
    return f;
}

static void test_writer_refuses(clip *c)
{
    static const char *bad[] = {"../x.bvh", "/x.bvh", "a//b.bvh", "a\\b.bvh", "./a.bvh"};
    FILE *f = tmpfile();
    sisr_archive_writer *w = sisr_archive_writer_create(f);
    int ok = 1;
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
        ok &= sisr_archive_writer_add(w, c->img, c->len, bad[i]) == SISR_E_PARAM;
    CHECK(ok, "writer: refuses a path that escapes (PARAM)");
    CHECK(sisr_archive_writer_add(w, "not a sisr image at all, not at all, no", 40, "a.bvh") == SISR_E_PARAM,
          "writer: refuses an image that is not a .sisr file");
    CHECK(sisr_archive_writer_add(w, c->img, c->len, "same.bvh") == SISR_OK &&
              sisr_archive_writer_add(w, c->img, c->len, "same.bvh") == SISR_OK &&
              sisr_archive_writer_finish(w) == SISR_E_PARAM,
          "writer: two clips of the same path are refused at finish");
    sisr_archive_writer_free(w);
    fclose(f);
}

static void test_ranges(sisr_archive *a, size_t i, clip *c, const char *label)
{
    char **lines;
    size_t nl = motion_lines(c->text, c->tlen, &lines);
    sisr_clip_entry e;
    sisr_archive_entry(a, i, &e);
    uint64_t starts[] = {0, 1, 63, 64, 65, 127, 200, e.frames > 101 ? e.frames - 101 : 0, e.frames - 1};
    int text_ok = 1, float_ok = 1, count_ok = nl == e.frames;
    for (size_t k = 0; k < sizeof starts / sizeof *starts; k++) {
        uint64_t first = starts[k] < e.frames ? starts[k] : e.frames - 1;
        uint64_t count = e.frames - first < 100 ? e.frames - first : 100;
        FILE *o = tmpfile();
        if (sisr_archive_decode_range(a, i, first, count, o) != SISR_OK) { text_ok = 0; fclose(o); continue; }
        size_t rl;
        char *rt = (char *)slurp(o, &rl);
        fclose(o);
        char **rlines;
        size_t rn = motion_lines(rt, rl, &rlines);
        if (rn != count) text_ok = 0;
        for (size_t j = 0; j < rn && text_ok; j++)
            if (line_len(rlines[j]) != line_len(lines[first + j]) ||
                memcmp(rlines[j], lines[first + j], line_len(rlines[j])) != 0)
                text_ok = 0;
        free(rlines);
        free(rt);
        float *v = malloc(count * e.channels * sizeof *v);
        if (sisr_archive_decode_frames(a, i, first, count, v) != SISR_OK) float_ok = 0;
        for (size_t j = 0; j < count && float_ok; j++) {
            char *p = lines[first + j];
            for (unsigned ch = 0; ch < e.channels; ch++) {
                char *end;
                float want = (float)strtod(p, &end);
                if (end == p || memcmp(&want, &v[j * e.channels + ch], sizeof want) != 0) {
                    printf("    frame %llu channel %u: %.9g vs %.9g\n", (unsigned long long)(first + j), ch,
                           (double)want, (double)v[j * e.channels + ch]);
                    float_ok = 0;
                    break;
                }
                p = end;
            }
        }
        free(v);
    }
    CHECKF(count_ok, "%s: the full decode has the entry's %llu frames", label, (unsigned long long)e.frames);
    CHECKF(text_ok, "%s: 100-frame ranges (across block boundaries) equal the full decode's lines", label);
    CHECKF(float_ok, "%s: decode_frames gives the numbers of those lines, bit for bit as float", label);
    float dummy[1];
    CHECKF(sisr_archive_decode_frames(a, i, e.frames, 1, dummy) == SISR_E_PARAM,
           "%s: decode_frames past the end is PARAM", label);
    free(lines);
}

int main(void)
{
    test_names();
    test_threads();
    clip c[3] = {{"corpus/bvh/walk.bvh", "a/walk.bvh", 0, 0, 0, 0},
                 {"corpus/bvh/run.bvh", "run.bvh", 0, 0, 0, 0},
                 {"corpus/bvh/jump.bvh", "b/c/jump.bvh", 0, 0, 0, 0}};
    for (int i = 0; i < 3; i++) {
        c[i].img = encode(c[i].path, 64, 0, &c[i].len);
        c[i].text = c[i].img ? decode_image(c[i].img, c[i].len, &c[i].tlen) : NULL;
        if (!CHECKF(c[i].text != NULL, "encode and decode %s alone", c[i].path)) return check_done();
    }
    test_writer_refuses(&c[0]);

    FILE *f = make_archive(c, 3);
    if (!CHECK(f != NULL, "writer: an archive of 3 clips")) return check_done();
    size_t alen;
    unsigned char *aimg = slurp(f, &alen);
    sisr_dctx *d = sisr_dctx_create();
    sisr_archive *a = NULL;
    int rc = sisr_archive_open(d, f, &a);
    if (!CHECKF(rc == SISR_OK, "open: %s", sisr_dctx_message(d))) return check_done();
    CHECK(sisr_archive_clips(a) == 3 && sisr_archive_indexed(a), "open: 3 clips, indexed");
    int names_ok = 1, bytes_ok = 1;
    for (size_t i = 0; i < 3; i++) {
        sisr_clip_entry e;
        sisr_archive_entry(a, i, &e);
        names_ok &= strcmp(e.name, c[i].name) == 0 && sisr_archive_find(a, c[i].name) == (long)i &&
                    e.output_size == c[i].tlen;
        FILE *o = tmpfile();
        size_t l;
        bytes_ok &= sisr_archive_decode(a, i, o) == SISR_OK;
        char *t = (char *)slurp(o, &l);
        bytes_ok &= l == c[i].tlen && memcmp(t, c[i].text, l) == 0;
        free(t);
        fclose(o);
    }
    CHECK(names_ok, "entries: names in order, found by name, output sizes");
    CHECK(sisr_archive_find(a, "nope.bvh") == -1, "find: an unknown name is -1");
    CHECK(bytes_ok, "decode: every clip is the bytes of the clip decoded alone");
    sisr_info info;
    CHECK(sisr_archive_info(a, 2, &info) == SISR_OK && info.frames > 0 && strcmp(info.original_name, "b/c/jump.bvh") == 0 &&
              info.blocks > 1, "info: the clip's header, named by its path");
    for (size_t i = 0; i < 3; i++) test_ranges(a, i, &c[i], c[i].name);

    /* only the blocks needed are read: one 50-frame range inside a 64-frame block */
    sisr_archive_close(a);
    a = NULL;
    rewind(f);
    sisr_archive_open(d, f, &a);
    uint64_t at_open = sisr_archive_bytes_read(a);
    float v[50 * 200];
    sisr_clip_entry e0;
    sisr_archive_entry(a, 0, &e0);
    rc = e0.channels <= 200 ? sisr_archive_decode_frames(a, 0, 70, 50, v) : SISR_E_PARAM;
    uint64_t got = sisr_archive_bytes_read(a) - at_open;
    CHECKF(rc == SISR_OK && got < e0.compressed_size / 2, "range: %llu of the clip's %llu bytes read for 50 frames",
           (unsigned long long)got, (unsigned long long)e0.compressed_size);
    sisr_archive_close(a);

    /* a one-clip archive reads like a plain file; a plain file opens as an archive */
    FILE *f1 = make_archive(c, 1);
    size_t l1;
    FILE *o1 = tmpfile();
    rc = f1 ? sisr_decompress_stream(d, f1, o1) : SISR_E_IO;
    char *t1 = (char *)slurp(o1, &l1);
    CHECK(rc == SISR_OK && l1 == c[0].tlen && memcmp(t1, c[0].text, l1) == 0,
          "a one-clip archive decodes with sisr_decompress_stream");
    free(t1);
    fclose(o1);
    if (f1) rewind(f1);
    CHECK(f1 && sisr_get_info(d, f1, &info) == SISR_OK && strcmp(info.original_name, "a/walk.bvh") == 0,
          "sisr_get_info on a one-clip archive");
    if (f1) fclose(f1);
    FILE *p = mem_in(c[1].img, c[1].len);
    rc = sisr_archive_open(d, p, &a);
    CHECK(rc == SISR_OK && sisr_archive_clips(a) == 1 && !sisr_archive_indexed(a),
          "a plain file opens as an archive of one clip");
    sisr_archive_close(a);
    fclose(p);
    rewind(f);
    o1 = tmpfile();
    CHECK(sisr_decompress_stream(d, f, o1) == SISR_E_PARAM && strstr(sisr_dctx_message(d), "sisr_archive_open"),
          "sisr_decompress_stream on an archive of 3 clips: PARAM, says what to do");
    fclose(o1);

    /* append: copy + add */
    rewind(f);
    FILE *f2 = tmpfile();
    sisr_archive_writer *w = sisr_archive_writer_create(f2);
    rc = sisr_archive_writer_copy(w, d, f);
    if (rc == SISR_OK) rc = sisr_archive_writer_add(w, c[0].img, c[0].len, "again/walk.bvh");
    if (rc == SISR_OK) rc = sisr_archive_writer_finish(w);
    sisr_archive_writer_free(w);
    size_t blen;
    unsigned char *bimg = slurp(f2, &blen);
    uint64_t old_index = 0;
    for (int k = 0; k < 8; k++) old_index |= (uint64_t)aimg[alen - 20 + (size_t)k] << (8 * k);
    CHECK(rc == SISR_OK && blen > alen && memcmp(aimg, bimg, (size_t)old_index) == 0,
          "append: the file up to the old index is unchanged");
    rewind(f2);
    rc = sisr_archive_open(d, f2, &a);
    int app_ok = rc == SISR_OK && sisr_archive_clips(a) == 4;
    for (size_t i = 0; i < 4 && app_ok; i++) {
        FILE *o = tmpfile();
        size_t l;
        app_ok &= sisr_archive_decode(a, i, o) == SISR_OK;
        char *t = (char *)slurp(o, &l);
        const clip *ref = &c[i < 3 ? i : 0];
        app_ok &= l == ref->tlen && memcmp(t, ref->text, l) == 0;
        free(t);
        fclose(o);
    }
    CHECK(app_ok, "append: 4 clips, the old ones and the new one decode as before");
    sisr_archive_close(a);
    fclose(f2);
    free(bimg);

    /* damage: a small archive (lossless, 2 clips of the test's tiny part), every byte */
    static const char tiny[] =
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition "
        "Zrotation Xrotation Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 5 0\n\t}\n}\nMOTION\nFrames: 2\n"
        "Frame Time: 0.0333333\n0 90 0 0 0 0\n0.1 90.1 0 1 0.5 0\n";
    char tiny_path[4096];
    snprintf(tiny_path, sizeof tiny_path, "%s/tiny.bvh", getenv("SISR_TMP") ? getenv("SISR_TMP") : "/tmp");
    FILE *tf = fopen(tiny_path, "wb");
    if (!CHECK(tf != NULL, "damage: write the tiny clip")) return check_done();
    fputs(tiny, tf);
    fclose(tf);
    clip t2[2] = {{tiny_path, "x/one.bvh", NULL, 0, NULL, 0}, {tiny_path, "two.bvh", NULL, 0, NULL, 0}};
    for (int i = 0; i < 2; i++) t2[i].img = encode(tiny_path, 0, i == 1, &t2[i].len);
    remove(tiny_path);
    FILE *tfa = make_archive(t2, 2);
    size_t tl = 0;
    unsigned char *timg = tfa ? slurp(tfa, &tl) : NULL;
    size_t missed = 0;
    for (size_t pos = 0; timg && pos < tl; pos++) {
        timg[pos] ^= 0x55;
        FILE *m = mem_in(timg, tl);
        sisr_archive *x = NULL;
        int r = sisr_archive_open(d, m, &x);
        for (size_t i = 0; r == SISR_OK && i < sisr_archive_clips(x); i++) r = sisr_archive_decode(x, i, NULL);
        if (r == SISR_OK) missed++;
        sisr_archive_close(x);
        fclose(m);
        timg[pos] ^= 0x55;
    }
    CHECKF(timg && missed == 0, "damage: all %zu byte flips of a 2-clip archive reported (%zu missed)", tl, missed);
    free(timg);
    if (tfa) fclose(tfa);
    for (int i = 0; i < 2; i++) free(t2[i].img);

    sisr_dctx_free(d);
    fclose(f);
    free(aimg);
    for (int i = 0; i < 3; i++) {
        free(c[i].img);
        free(c[i].text);
    }
    return check_done();
}
