/*
 * test_one_clip.c - the public one-clip API (include/sisr.h; lib/archive/one_clip.c over
 * lib/decompress and lib/compress): compress/decompress within the bounds, sisr_get_info,
 * sisr_decompress_range, sisr_compress_motion / sisr_decompress_motion, error names,
 * NULL-safe frees, streams that cannot seek (fopencookie, as pipes), every byte flip and
 * truncation of small files rejected in-process.
 */
#define _GNU_SOURCE /* MAP_ANONYMOUS, fopencookie */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "sisr.h"
#include "unit.h"
#include "bvh.h"
#include "container.h"

/* ------------------------------------------------------------------ public API */

static const char SMALL_BVH[] =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0.00 0.00 0.00\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Chest\n"
    "\t{\n"
    "\t\tOFFSET 0.00 5.00 0.00\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tJOINT Neck\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0.00 4.00 0.00\n"
    "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\t\tEnd Site\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 0.00 2.00 0.00\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT Leg\n"
    "\t{\n"
    "\t\tOFFSET 2.00 0.00 0.00\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0.00 -8.00 0.00\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n";

#define API_FRAMES 40
#define API_CH 15

/* The small clip with API_FRAMES frames (values with angle wraps near +-180). */
static char *make_clip(size_t *len)
{
    size_t cap = sizeof SMALL_BVH + 64 + API_FRAMES * API_CH * 16;
    char *p = xmalloc(cap);
    size_t n = (size_t)snprintf(p, cap, "%sFrames: %d\nFrame Time: 0.0333333\n", SMALL_BVH, API_FRAMES);
    for (int fr = 0; fr < API_FRAMES; fr++) {
        double t = fr / 30.0;
        for (int c = 0; c < API_CH; c++) {
            double v;
            if (c < 3) v = (c == 1 ? 90 : 0) + 3 * sin(t + c);
            else if (c == 4) v = fmod(170 + 40 * t + 180, 360) - 180; /* wraps past 180 */
            else v = 60 * sin((0.7 + 0.1 * c) * t + c) + (c % 4) * 10;
            n += (size_t)snprintf(p + n, cap - n, "%s%.4f", c ? " " : "", v);
        }
        n += (size_t)snprintf(p + n, cap - n, "\n");
    }
    *len = n;
    return p;
}

typedef struct {
    int rc;
    bvh_header h;
    double *v;
    long frames;
} parsed;

static void parse_bvh(const unsigned char *p, size_t n, parsed *out)
{
    memset(out, 0, sizeof *out);
    FILE *f = stream_of(p, n);
    sisr_motion m;
    out->rc = sisr_motion_read(f, "t.bvh", &m, NULL, 0);
    out->h = m.skel;
    out->v = m.values;
    out->frames = (long)m.frames;
    fclose(f);
}

static void parsed_free(parsed *p)
{
    sisri_bvh_header_free(&p->h);
    free(p->v);
}

/* Compresses text with the given parameters; returns the .sisr bytes (NULL on error). */
static unsigned char *compress(const char *text, size_t len, int lossless, double maxe, double maxp,
                               int block, size_t *out_len, int *rc_out)
{
    sisr_cctx *c = sisr_cctx_create();
    if (!c) return NULL;
    int rc = SISR_OK;
    if (lossless) rc = sisr_cctx_set_param(c, SISR_P_LOSSLESS, 1);
    if (!rc && maxe > 0) rc = sisr_cctx_set_param(c, SISR_P_MAX_ERROR, maxe);
    if (!rc && maxp > 0) rc = sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, maxp);
    if (!rc && block) rc = sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, block);
    seq_wr w;
    FILE *in = stream_of(text, len), *out = seq_out ? seq_writer(&w) : tmpfile();
    if (!rc) rc = sisr_compress_stream(c, in, "small.bvh", out);
    if (rc) fprintf(stderr, "compress: %s: %s\n", sisr_error_name(rc), sisr_cctx_message(c));
    unsigned char *p = NULL;
    if (seq_out) {
        fclose(out);
        p = w.p;
        *out_len = w.n;
        if (rc) free(p), p = NULL;
    } else {
        p = rc ? NULL : slurp_stream(out, out_len);
        fclose(out);
    }
    fclose(in);
    sisr_cctx_free(c);
    *rc_out = rc;
    return p;
}

/* Decompresses p[0..n) (whole stream, or frames [first, first+count) when range); NULL out
 * when discard.  An error without a message comes back as 1. */
static int decompress(const unsigned char *p, size_t n, int range, uint64_t first, uint64_t count,
                      int discard, unsigned char **text, size_t *text_len)
{
    sisr_dctx *d = sisr_dctx_create();
    if (!d) return SISR_E_NOMEM;
    FILE *in = seq_in ? seq_reader(p, n) : stream_of(p, n);
    FILE *out = discard ? NULL : tmpfile();
    int rc = range ? sisr_decompress_range(d, in, first, count, out)
                   : sisr_decompress_stream(d, in, out);
    if (text) *text = out && rc == SISR_OK ? slurp_stream(out, text_len) : NULL;
    if (rc != SISR_OK && !sisr_dctx_message(d)[0]) rc = 1; /* an error without a message */
    fclose(in);
    if (out) fclose(out);
    sisr_dctx_free(d);
    return rc;
}

static int kind_of_channel(const bvh_header *h, int c) /* 1 rotation, 0 position, -1 unknown */
{
    for (int i = 0; i < h->nnodes; i++) {
        const bvh_node *nd = &h->nodes[i];
        if (c >= nd->first_channel && c < nd->first_channel + nd->nch)
            return BVH_IS_ROT(nd->ch[c - nd->first_channel]) ? 1 : 0;
    }
    return -1;
}

static int is_damage_code(int rc)
{
    return rc == SISR_E_CORRUPT || rc == SISR_E_TRUNCATED || rc == SISR_E_UNSUPPORTED ||
           rc == SISR_E_FORMAT;
}

/* Every byte flip and every truncation of p must be rejected with a damage code. */
static void damage_sweep(const char *name, const unsigned char *p, size_t n)
{
    unsigned char *q = xmalloc(n);
    size_t tried = 0, bad = 0;
    char first[200] = "";
    for (int discard = 0; discard < 2; discard++)
        for (size_t i = 0; i < n; i++) {
            memcpy(q, p, n);
            q[i] ^= 0x55;
            int rc = decompress(q, n, 0, 0, 0, discard, NULL, NULL);
            tried++;
            if (!is_damage_code(rc)) {
                if (!bad++) snprintf(first, sizeof first, "flip at %zu%s: %d (%s)", i,
                                     discard ? " (out = NULL)" : "", rc, sisr_error_name(rc));
            }
            rc = decompress(p, i, 0, 0, 0, discard, NULL, NULL);
            tried++;
            if (!is_damage_code(rc)) {
                if (!bad++) snprintf(first, sizeof first, "truncation to %zu%s: %d (%s)", i,
                                     discard ? " (out = NULL)" : "", rc, sisr_error_name(rc));
            }
        }
    CHECKF(bad == 0, "sisr_decompress_stream rejects every byte flip and truncation of %s "
           "(%zu bytes, %zu decodes, out = file and NULL; %zu accepted or wrong code%s%s)",
           name, n, tried, bad, bad ? ", first: " : "", first);
    /* sisr_get_info and sisr_decompress_range on the damaged copies: no crash, and an error
     * (when there is one) is a damage code */
    size_t odd = 0;
    for (size_t i = 0; i < n; i++) {
        memcpy(q, p, n);
        q[i] ^= 0x55;
        sisr_dctx *d = sisr_dctx_create();
        FILE *in = seq_in ? seq_reader(q, n) : stream_of(q, n);
        sisr_info info;
        int rc = sisr_get_info(d, in, &info);
        if (rc != SISR_OK && !is_damage_code(rc)) odd++;
        fclose(in);
        sisr_dctx_free(d);
        rc = decompress(q, n, 1, 1, 20, 0, NULL, NULL);
        /* (a range needs a seekable input: PARAM when reading sequentially) */
        if (rc != SISR_OK && !is_damage_code(rc) && !(seq_in && rc == SISR_E_PARAM)) odd++;
    }
    CHECKF(odd == 0, "sisr_get_info / sisr_decompress_range on every byte flip of %s: no crash, "
           "damage codes only (%zu other codes)", name, odd);
    free(q);
}

/* Inserts a section (type, flags, payload) just before the END section (the last
 * SISR_END_SECTION_LEN bytes) of file p. */
static unsigned char *splice_section(const unsigned char *p, size_t n, unsigned type, unsigned flags,
                                     size_t *out_len)
{
    FILE *f = tmpfile();
    sisri_write_section(f, type, flags, "future data", 11, NULL);
    size_t sl;
    unsigned char *sec = slurp_stream(f, &sl);
    fclose(f);
    unsigned char *q = xmalloc(n + sl);
    size_t at = n - SISR_END_SECTION_LEN;
    memcpy(q, p, at);
    memcpy(q + at, sec, sl);
    memcpy(q + at + sl, p + at, SISR_END_SECTION_LEN);
    free(sec);
    *out_len = n + sl;
    return q;
}

static void test_api(void)
{
    CHECK(sisr_version_number() == SISR_VERSION_NUMBER && !strcmp(sisr_version_string(), SISR_VERSION_STRING),
          "version number and string");
    size_t len;
    char *text = make_clip(&len);
    parsed orig;
    parse_bvh((const unsigned char *)text, len, &orig);
    if (!CHECK(orig.rc == SISR_OK && orig.frames == API_FRAMES && orig.h.nchannels == API_CH,
               "api: the inline clip parses (40 frames, 15 channels)"))
        return;

    /* --- lossy */
    const double E = 0.05, P = 0.01;
    size_t zn;
    int rc;
    unsigned char *z = compress(text, len, 0, E, P, 16, &zn, &rc);
    if (!CHECKF(z != NULL, "api: sisr_compress_stream lossy (max error %g, %g) returns OK (%d)", E, P, rc))
        return;
    unsigned char *dec;
    size_t dn;
    rc = decompress(z, zn, 0, 0, 0, 0, &dec, &dn);
    if (!CHECKF(rc == SISR_OK, "api: sisr_decompress_stream lossy returns OK (%d)", rc)) return;
    parsed got;
    parse_bvh(dec, dn, &got);
    int shape = got.rc == SISR_OK && got.frames == API_FRAMES && got.h.nchannels == API_CH &&
                got.h.frames_declared == API_FRAMES && got.h.njoints == orig.h.njoints;
    CHECK(shape, "api: lossy output parses with the same frames, channels, joints and Frames: line");
    if (shape) {
        double worst_r = 0, worst_p = 0;
        int kinds_ok = 1;
        for (long fr = 0; fr < API_FRAMES; fr++)
            for (int c = 0; c < API_CH; c++) {
                double dv = fabs(got.v[fr * API_CH + c] - orig.v[fr * API_CH + c]);
                int k = kind_of_channel(&orig.h, c);
                if (k < 0) kinds_ok = 0;
                if (k == 1 && dv > worst_r) worst_r = dv;
                if (k == 0 && dv > worst_p) worst_p = dv;
            }
        CHECKF(kinds_ok && worst_r <= E && worst_p <= P,
               "api: lossy values within the bounds (rotation %g <= %g deg, position %g <= %g)",
               worst_r, E, worst_p, P);
        CHECK(got.h.skeleton_len == orig.h.skeleton_len &&
                  !memcmp(got.h.prefix + got.h.skeleton_off, orig.h.prefix + orig.h.skeleton_off, orig.h.skeleton_len),
              "api: lossy output keeps the skeleton text");
    }

    sisr_dctx *d = sisr_dctx_create();
    FILE *in = stream_of(z, zn);
    sisr_info info;
    rc = sisr_get_info(d, in, &info);
    fclose(in);
    CHECKF(rc == SISR_OK, "api: sisr_get_info lossy returns OK (%d)", rc);
    if (rc == SISR_OK) {
        CHECKF(info.frames == API_FRAMES && info.channels == API_CH && info.joints == 4 &&
                   info.end_sites == 2,
               "api: info frames %llu channels %u joints %u end sites %u (want 40, 15, 4, 2)",
               (unsigned long long)info.frames, info.channels, info.joints, info.end_sites);
        CHECKF(!info.lossless && info.max_error == E && info.max_pos_error == P,
               "api: info lossy, bounds %g deg %g units (want %g, %g)", info.max_error, info.max_pos_error, E, P);
        CHECKF(info.blocks == 3 && info.format_version == SISR_FORMAT_VERSION,
               "api: info 3 blocks of 16 frames, format version 1 (%u, %u)", info.blocks, info.format_version);
        CHECKF(info.original_size == len && info.compressed_size == zn,
               "api: info sizes %llu -> %llu (want %zu -> %zu)", (unsigned long long)info.original_size,
               (unsigned long long)info.compressed_size, len, zn);
        CHECKF(info.original_name && !strcmp(info.original_name, "small.bvh") && info.frame_time_text &&
                   !strcmp(info.frame_time_text, "0.0333333") && fabs(info.frame_time - 0.0333333) < 1e-12,
               "api: info name '%s', frame time '%s'", info.original_name ? info.original_name : "(null)",
               info.frame_time_text ? info.frame_time_text : "(null)");
    }
    sisr_dctx_free(d);

    /* --- range [2, 5): a complete BVH with 3 frames, the same values as a full decode */
    unsigned char *part;
    size_t pn;
    rc = decompress(z, zn, 1, 2, 3, 0, &part, &pn);
    CHECKF(rc == SISR_OK, "api: sisr_decompress_range [2, 5) returns OK (%d)", rc);
    if (rc == SISR_OK && shape) {
        parsed pr;
        parse_bvh(part, pn, &pr);
        int same = pr.rc == SISR_OK && pr.frames == 3 && pr.h.frames_declared == 3 &&
                   pr.h.nchannels == API_CH &&
                   !memcmp(pr.v, got.v + 2 * API_CH, 3 * API_CH * sizeof(double));
        CHECKF(same, "api: range [2, 5) is a BVH of 3 frames (Frames: %lld, %ld read) = frames 2..4 of a full decode",
               pr.h.frames_declared, pr.frames);
        parsed_free(&pr);
        free(part);
    }
    static const struct { uint64_t first, count, want; } R[] = {
        {14, 4, 4}, {15, 2, 2}, {0, 0, 40}, {38, 0, 2}, {39, 100, 1}, {16, 16, 16}, {0, 1, 1}};
    for (size_t i = 0; i < sizeof R / sizeof R[0]; i++) {
        rc = decompress(z, zn, 1, R[i].first, R[i].count, 0, &part, &pn);
        int ok = rc == SISR_OK;
        parsed pr = {0};
        if (ok) {
            parse_bvh(part, pn, &pr);
            ok = pr.rc == SISR_OK && pr.frames == (long)R[i].want && pr.h.frames_declared == (long long)R[i].want &&
                 (!shape || !memcmp(pr.v, got.v + R[i].first * API_CH, R[i].want * API_CH * sizeof(double)));
            parsed_free(&pr);
            free(part);
        }
        CHECKF(ok, "api: range first %llu count %llu gives %llu frames equal to a full decode (rc %d)",
               (unsigned long long)R[i].first, (unsigned long long)R[i].count,
               (unsigned long long)R[i].want, rc);
    }

    /* --- lossless */
    size_t ln;
    unsigned char *lz = compress(text, len, 1, 0, 0, 16, &ln, &rc);
    CHECKF(lz != NULL, "api: sisr_compress_stream lossless returns OK (%d)", rc);
    if (lz) {
        unsigned char *ldec;
        size_t ldn;
        rc = decompress(lz, ln, 0, 0, 0, 0, &ldec, &ldn);
        CHECK(rc == SISR_OK && ldn == len && !memcmp(ldec, text, len), "api: lossless round trip is byte-exact");
        if (rc == SISR_OK) free(ldec);
        d = sisr_dctx_create();
        in = stream_of(lz, ln);
        rc = sisr_get_info(d, in, &info);
        fclose(in);
        CHECKF(rc == SISR_OK && info.lossless == 1 && info.max_error == 0 && info.max_pos_error == 0 &&
                   info.frames == API_FRAMES && info.channels == API_CH,
               "api: info lossless: flag 1, bounds 0, 40 frames, 15 channels (rc %d)", rc);
        if (rc == SISR_OK)
            CHECKF(info.checksum == sisri_crc32(0, text, len),
                   "api: sisr_info.checksum %08x is the CRC-32 of the BVH text the decoder writes "
                   "(sisr.h; that is %08x, the CRC of the text after the header is %08x)",
                   info.checksum, sisri_crc32(0, text, len),
                   sisri_crc32(0, text + orig.h.prefix_len, len - orig.h.prefix_len));
        sisr_dctx_free(d);
        rc = decompress(lz, ln, 1, 2, 3, 0, &part, &pn);
        parsed pr = {0};
        int ok = rc == SISR_OK;
        if (ok) {
            parse_bvh(part, pn, &pr);
            ok = pr.rc == SISR_OK && pr.frames == 3 && pr.h.frames_declared == 3 &&
                 !memcmp(pr.v, orig.v + 2 * API_CH, 3 * API_CH * sizeof(double));
            parsed_free(&pr);
            free(part);
        }
        CHECKF(ok, "api: lossless range [2, 5): 3 frames with the original values (rc %d)", rc);

        /* an unknown section before END: critical -> UNSUPPORTED, optional -> skipped */
        size_t sn;
        unsigned char *sp = splice_section(lz, ln, 0x40, 0, &sn);
        rc = decompress(sp, sn, 0, 0, 0, 0, NULL, NULL);
        CHECKF(rc == SISR_E_UNSUPPORTED, "api: an unknown critical section (type 0x40) is UNSUPPORTED (%d: %s)",
               rc, sisr_error_name(rc));
        rc = decompress(sp, sn, 0, 0, 0, 1, NULL, NULL);
        CHECKF(rc == SISR_E_UNSUPPORTED, "api: ... also when only testing (out = NULL) (%d)", rc);
        free(sp);
        sp = splice_section(lz, ln, 0x40, SISR_SECTION_F_OPTIONAL, &sn);
        unsigned char *sdec = NULL;
        size_t sdn = 0;
        rc = decompress(sp, sn, 0, 0, 0, 0, &sdec, &sdn);
        CHECKF(rc == SISR_OK && sdn == len && !memcmp(sdec, text, len),
               "api: an unknown optional section is skipped, output unchanged (%d)", rc);
        if (rc == SISR_OK) free(sdec);
        free(sp);
        sp = splice_section(lz, ln, 0x40, 0x02, &sn);
        rc = decompress(sp, sn, 0, 0, 0, 0, NULL, NULL);
        CHECKF(rc == SISR_E_UNSUPPORTED, "api: a section with a reserved flag bit is UNSUPPORTED (%d)", rc);
        free(sp);
        /* trailing garbage after END */
        unsigned char *tg = xmalloc(ln + 1);
        memcpy(tg, lz, ln);
        tg[ln] = 0;
        rc = decompress(tg, ln + 1, 0, 0, 0, 0, NULL, NULL);
        CHECKF(rc == SISR_E_CORRUPT || rc == SISR_E_TRUNCATED, "api: a byte after END is rejected (%d)", rc);
        free(tg);
    }

    /* --- every byte flip and truncation, in-process */
    damage_sweep("the lossy file", z, zn);
    if (lz) damage_sweep("the lossless file", lz, ln);

    /* --- streams that cannot seek: output (no frame count patched) and input (no index) */
    seq_out = 1;
    size_t qn;
    unsigned char *qz = compress(text, len, 0, E, P, 16, &qn, &rc);
    seq_out = 0;
    CHECKF(qz != NULL, "api: lossy compression to a stream that cannot seek returns OK (%d)", rc);
    if (qz && z) {
        static const char *how[4] = {"seekable file from seekable input", "seekable file from sequential input",
                                     "sequential file from seekable input", "sequential file from sequential input"};
        for (int k = 0; k < 4; k++) {
            seq_in = k & 1;
            unsigned char *qd = NULL;
            size_t qdn = 0;
            rc = k < 2 ? decompress(z, zn, 0, 0, 0, 0, &qd, &qdn) : decompress(qz, qn, 0, 0, 0, 0, &qd, &qdn);
            seq_in = 0;
            CHECKF(rc == SISR_OK && qdn == dn && !memcmp(qd, dec, dn),
                   "api: decoding the %s gives the same text (rc %d)", how[k], rc);
            if (rc == SISR_OK) free(qd);
        }
        seq_in = 1;
        rc = decompress(qz, qn, 1, 2, 3, 0, NULL, NULL);
        CHECKF(rc == SISR_E_PARAM, "api: sisr_decompress_range on a stream that cannot seek is SISR_E_PARAM (%d)", rc);
        d = sisr_dctx_create();
        FILE *sq = seq_reader(qz, qn);
        rc = sisr_get_info(d, sq, &info);
        fclose(sq);
        CHECKF(rc == SISR_OK && info.frames == API_FRAMES && info.blocks == 3 && info.compressed_size == qn,
               "api: sisr_get_info on a stream that cannot seek reads it through (rc %d, %llu frames, %llu bytes)",
               rc, (unsigned long long)info.frames, (unsigned long long)info.compressed_size);
        sisr_dctx_free(d);
        damage_sweep("the sequential lossy file, read sequentially", qz, qn);
        if (lz) damage_sweep("the lossless file, read sequentially", lz, ln);
        seq_in = 0;
        damage_sweep("the sequential lossy file", qz, qn);
    }
    free(qz);

    /* --- parameters, error names, NULL safety */
    sisr_cctx *c = sisr_cctx_create();
    int bad_params = sisr_cctx_set_param(c, SISR_P_LEVEL, 0) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_LEVEL, 10) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_LEVEL, 2.5) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_MAX_ERROR, -1) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_MAX_ERROR, NAN) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, -1) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 15) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 65537) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, SISR_P_METHOD, 7) == SISR_E_PARAM &&
                     sisr_cctx_set_param(c, (sisr_param)99, 1) == SISR_E_PARAM;
    CHECK(bad_params && sisr_cctx_message(c)[0], "api: invalid parameter values are SISR_E_PARAM, with a message");
    CHECK(sisr_cctx_set_param(c, SISR_P_LEVEL, 9) == SISR_OK && sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 16) == SISR_OK &&
              sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, 0) == SISR_OK,
          "api: valid parameter values are accepted");
    sisr_cctx_free(c);
    int names = 1;
    const char *seen[14];
    for (int code = 0; code >= -13; code--) {
        const char *s = sisr_error_name(code);
        if (!s || !s[0]) names = 0;
        seen[-code] = s;
        for (int k = 0; k < -code && s; k++)
            if (seen[k] && !strcmp(seen[k], s)) names = 0;
    }
    CHECK(names, "sisr_error_name: every code 0..-13 has its own non-empty name");
    CHECK(sisr_error_name(-99) && sisr_error_name(-99)[0] && sisr_error_name(5) && sisr_error_name(5)[0],
          "sisr_error_name of an unknown code is non-empty");
    sisr_cctx_free(NULL);
    sisr_dctx_free(NULL);
    sisri_bvh_reader_free(NULL);
    bvh_header zh;
    memset(&zh, 0, sizeof zh);
    sisri_bvh_header_free(&zh);
    bvh_block_text zt;
    memset(&zt, 0, sizeof zt);
    sisri_bvh_block_text_free(&zt);
    CHECK(sisr_cctx_message(NULL) && sisr_dctx_message(NULL), "NULL-safe frees and messages (no crash)");

    /* a non-.sisr stream and an empty one */
    rc = decompress((const unsigned char *)text, len, 0, 0, 0, 0, NULL, NULL);
    CHECKF(rc == SISR_E_FORMAT, "api: a BVH file given to the decoder is SISR_E_FORMAT (%d)", rc);
    rc = decompress((const unsigned char *)"", 0, 0, 0, 0, 0, NULL, NULL);
    CHECKF(rc == SISR_E_FORMAT || rc == SISR_E_TRUNCATED, "api: an empty stream is rejected (%d)", rc);

    parsed_free(&orig);
    if (shape || got.v) parsed_free(&got);
    free(dec);
    free(z);
    free(lz);
    free(text);
}

/* sisr_motion: a clip read whole, written back, compressed from memory and decoded into
 * memory.  The lossless round trip gives the 9-decimal values exactly; the lossy one keeps
 * every value within the bound the encoder chose (checked on every value). */
static void test_motion(void)
{
    sisr_motion m, back, dec;
    char err[256];
    int rc = sisr_motion_read_path("corpus/bvh/walk.bvh", &m, err, sizeof err);
    if (rc != SISR_OK) {
        SKIP("sisr_motion", "corpus/bvh/walk.bvh not found (make corpus)");
        return;
    }
    CHECK(m.frames == 480 && m.skel.nchannels == 75 && m.skel.nnodes > 20 && m.values,
          "sisr_motion_read: 480 frames of 75 channels and the hierarchy");
    /* written with 9 decimals and read back: the same numbers to 5e-10 */
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    rc = sisr_motion_write(&m, f, 9);
    fclose(f);
    f = fmemopen(text, len, "rb");
    int ok = rc == SISR_OK && f && sisr_motion_read(f, "back", &back, err, sizeof err) == SISR_OK;
    if (f) fclose(f);
    size_t N = (size_t)m.frames * (size_t)m.skel.nchannels, bad = 0;
    for (size_t i = 0; ok && i < N; i++) bad += !(fabs(back.values[i] - m.values[i]) <= 5e-10);
    CHECKF(ok && back.frames == m.frames && bad == 0,
           "sisr_motion_write then sisr_motion_read: %zu of %zu values off", bad, N);
    if (ok) sisr_motion_free(&back);
    /* lossless from memory: the text's numbers exactly */
    sisr_cctx *c = sisr_cctx_create();
    sisr_dctx *d = sisr_dctx_create();
    FILE *o = tmpfile();
    rc = sisr_cctx_set_param(c, SISR_P_LOSSLESS, 1);
    if (rc == SISR_OK) rc = sisr_compress_motion(c, &m, o);
    rewind(o);
    ok = rc == SISR_OK && sisr_decompress_motion(d, o, &dec) == SISR_OK;
    f = fmemopen(text, len, "rb");
    int ok2 = ok && f && sisr_motion_read(f, "text", &back, err, sizeof err) == SISR_OK;
    if (f) fclose(f);
    bad = 0;
    for (size_t i = 0; ok2 && i < N; i++) bad += dec.values[i] != back.values[i];
    CHECKF(ok2 && dec.frames == m.frames && bad == 0,
           "sisr_compress_motion lossless, sisr_decompress_motion: %zu of %zu values differ", bad, N);
    if (ok) sisr_motion_free(&dec);
    if (ok2) sisr_motion_free(&back);
    fclose(o);
    /* lossy at 0.5 deg: every rotation within 0.5, every position within the file's bound */
    sisr_cctx_free(c);
    c = sisr_cctx_create();
    o = tmpfile();
    rc = sisr_cctx_set_param(c, SISR_P_MAX_ERROR, 0.5);
    if (rc == SISR_OK) rc = sisr_cctx_set_param(c, SISR_P_MAX_POS_ERROR, 0.25);
    if (rc == SISR_OK) rc = sisr_compress_motion(c, &m, o);
    rewind(o);
    ok = rc == SISR_OK && sisr_decompress_motion(d, o, &dec) == SISR_OK;
    bad = 0;
    for (size_t t = 0; ok && t < m.frames; t++)
        for (int j = 0; j < m.skel.nnodes; j++)
            for (int k = 0; k < m.skel.nodes[j].nch; k++) {
                size_t i = t * (size_t)m.skel.nchannels + (size_t)(m.skel.nodes[j].first_channel + k);
                double e = fabs(dec.values[i] - m.values[i]);
                if (SISR_IS_ROT(m.skel.nodes[j].ch[k])) e = fmin(e, fabs(360 - e));
                bad += !(e <= (SISR_IS_ROT(m.skel.nodes[j].ch[k]) ? 0.5 : 0.25) + 1e-9);
            }
    CHECKF(ok && dec.frames == m.frames && bad == 0,
           "sisr_compress_motion at 0.5 deg / 0.25 units: %zu of %zu values outside the bound", bad, N);
    if (ok) sisr_motion_free(&dec);
    fclose(o);
    sisr_cctx_free(c);
    sisr_dctx_free(d);
    free(text);
    sisr_motion_free(&m);
}

int main(void)
{
    test_api();
    test_motion();
    return check_done();
}
