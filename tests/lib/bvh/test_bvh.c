/*
 * test_bvh.c - unit tests of the streaming BVH reader and the fixed-point writer (lib/bvh/bvh.h).
 *
 * Every input is written to a tmpfile() and read back through bvh_reader with a small block
 * size (3 frames) so that blocks split; each accepted input must reproduce its bytes exactly as
 * prefix + block texts + tail.  Covers the pitfall matrix of ../shared/BVH.md 1.4, malformed
 * inputs (error code and "name:line:col: ..." message), the number fast path against strtod on
 * random tokens, sisri_bvh_format_fixed/sisri_bvh_format_frame, and, if SISR_CORPUS_DIR is set, every .bvh
 * under it.
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bvh.h"
#include "check.h"
#include "sisr.h"

/* ------------------------------------------------------------------ helpers */

typedef struct {
    char *p;
    size_t n, cap;
} sbuf;

static void sb_add(sbuf *b, const char *s, size_t n)
{
    if (b->n + n + 1 > b->cap) {
        size_t nc = b->cap ? b->cap * 2 : 1024;
        while (nc < b->n + n + 1)
            nc *= 2;
        b->p = realloc(b->p, nc);
        if (!b->p) {
            fprintf(stderr, "out of memory\n");
            exit(2);
        }
        b->cap = nc;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = 0;
}

static void sb_str(sbuf *b, const char *s)
{
    sb_add(b, s, strlen(s));
}

/* malloc'd copy of s with every `from` replaced by `to` */
static char *replace(const char *s, const char *from, const char *to)
{
    sbuf b = {0};
    size_t fl = strlen(from);
    const char *q;
    while ((q = strstr(s, from)) != NULL) {
        sb_add(&b, s, (size_t)(q - s));
        sb_str(&b, to);
        s = q + fl;
    }
    sb_str(&b, s);
    return b.p;
}

typedef struct {
    int rc; /* 0 or the first negative code */
    char msg[1100];
    bvh_header h;
    double *vals;
    size_t nvals;
    long frames;
    int same;      /* prefix + texts + tail == input (only with text) */
    int tokens_ok; /* each tok_off/tok_len points at a token (no whitespace inside, ws before) */
    size_t tail_len;
} result;

static void res_free(result *r)
{
    sisri_bvh_header_free(&r->h);
    free(r->vals);
    memset(r, 0, sizeof *r);
}

static int is_ws(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Parse len bytes through a tmpfile, `block` frames at a time. */
static void parse_bytes(const char *data, size_t len, size_t block, int with_text, result *res)
{
    memset(res, 0, sizeof *res);
    FILE *f = tmpfile();
    if (!f || fwrite(data, 1, len, f) != len) {
        fprintf(stderr, "tmpfile failed\n");
        exit(2);
    }
    rewind(f);
    bvh_reader *r = sisri_bvh_reader_create(f, "t.bvh");
    int rc = sisri_bvh_read_header(r, &res->h);
    sbuf all = {0};
    res->tokens_ok = 1;
    if (rc < 0) {
        res->rc = rc;
    } else {
        sb_add(&all, res->h.prefix, res->h.prefix_len);
        size_t C = (size_t)res->h.nchannels;
        double *v = malloc(sizeof(double) * (C * block + 1));
        bvh_block_text t = {0};
        size_t cap = 0;
        long n;
        while ((n = sisri_bvh_read_frames(r, v, block, with_text ? &t : NULL)) > 0) {
            size_t nv = (size_t)n * C;
            if (res->nvals + nv > cap) {
                cap = (res->nvals + nv) * 2;
                res->vals = realloc(res->vals, cap * sizeof(double));
            }
            memcpy(res->vals + res->nvals, v, nv * sizeof(double));
            res->nvals += nv;
            res->frames += n;
            if (with_text) {
                size_t prev_end = 0;
                for (size_t i = 0; i < nv; i++) {
                    size_t o = t.tok_off[i], l = t.tok_len[i];
                    if (o < prev_end || o + l > t.text_len || l == 0)
                        res->tokens_ok = 0;
                    else {
                        for (size_t j = prev_end; j < o; j++)
                            if (!is_ws(t.text[j]))
                                res->tokens_ok = 0;
                        for (size_t j = o; j < o + l; j++)
                            if (is_ws(t.text[j]))
                                res->tokens_ok = 0;
                    }
                    prev_end = o + l;
                }
                if (prev_end != t.text_len)
                    res->tokens_ok = 0;
                sb_add(&all, t.text, t.text_len);
            }
        }
        if (n < 0) {
            res->rc = (int)n;
        } else {
            size_t tl;
            const char *tail = sisri_bvh_reader_tail(r, &tl);
            res->tail_len = tl;
            if (tail)
                sb_add(&all, tail, tl);
            /* a second call after the end still says 0 */
            if (sisri_bvh_read_frames(r, v, block, NULL) != 0)
                res->rc = -100;
        }
        free(v);
        sisri_bvh_block_text_free(&t);
    }
    snprintf(res->msg, sizeof res->msg, "%s", sisri_bvh_reader_message(r));
    res->same = with_text && res->rc == 0 && all.n == len && memcmp(all.p ? all.p : "", data, len) == 0;
    free(all.p);
    sisri_bvh_reader_free(r);
    fclose(f);
}

static void parse_str(const char *s, result *res)
{
    parse_bytes(s, strlen(s), 3, 1, res);
}

/* 1-based line/col of byte offset off in an LF text */
static void linecol(const char *s, size_t off, int *line, int *col)
{
    int l = 1;
    size_t ls = 0;
    for (size_t i = 0; i < off; i++)
        if (s[i] == '\n') {
            l++;
            ls = i + 1;
        }
    *line = l;
    *col = (int)(off - ls) + 1;
}

/* ------------------------------------------------------------------ reference clip */

static const char REF_HIER[] = "HIERARCHY\n"
                               "ROOT Hips\n"
                               "{\n"
                               "\tOFFSET 0.0 0.0 0.0\n"
                               "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                               "\tJOINT Spine\n"
                               "\t{\n"
                               "\t\tOFFSET 0.0 10.0 0.0\n"
                               "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
                               "\t\tJOINT Head\n"
                               "\t\t{\n"
                               "\t\t\tOFFSET 0.0 10.0 -1.5\n"
                               "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
                               "\t\t\tEnd Site\n"
                               "\t\t\t{\n"
                               "\t\t\t\tOFFSET 0.0 5.0 0.0\n"
                               "\t\t\t}\n"
                               "\t\t}\n"
                               "\t}\n"
                               "}\n";

/* Motion lines: F frames of C values formatted with fmt ("%.4f"), `wrap` values per line
 * (0 = one frame per line).  The expected doubles go to *expect (malloc'd, strtod). */
static char *gen_motion(int C, int F, const char *fmt, int wrap, double **expect)
{
    sbuf b = {0};
    double *e = malloc(sizeof(double) * (size_t)(C * F + 1));
    int k = 0;
    for (int f = 0; f < F; f++) {
        for (int c = 0; c < C; c++) {
            char tok[64];
            double v = ((f * 7 + c * 3) % 41 - 20) * 0.1234567 + f * 0.5;
            /* fmt is "%.<p><c>" with c in f e E g: use literal formats (-Wformat-nonliteral) */
            int prec = atoi(fmt + 2);
            switch (fmt[strlen(fmt) - 1]) {
            case 'e': snprintf(tok, sizeof tok, "%.*e", prec, v); break;
            case 'E': snprintf(tok, sizeof tok, "%.*E", prec, v); break;
            case 'g': snprintf(tok, sizeof tok, "%.*g", prec, v); break;
            default: snprintf(tok, sizeof tok, "%.*f", prec, v); break;
            }
            e[k++] = strtod(tok, NULL);
            sb_str(&b, tok);
            int last_of_frame = c == C - 1;
            int brk = last_of_frame || (wrap && (c + 1) % wrap == 0);
            sb_str(&b, brk ? "\n" : " ");
        }
    }
    if (!b.p)
        sb_str(&b, "");
    *expect = e;
    return b.p;
}

static char *make_clip(const char *hier, const char *frames_line, const char *ft_line, const char *motion)
{
    sbuf b = {0};
    sb_str(&b, hier);
    sb_str(&b, "MOTION\n");
    sb_str(&b, frames_line);
    sb_str(&b, ft_line);
    sb_str(&b, motion);
    return b.p;
}

static int same_values(const result *r, const double *e, size_t n)
{
    if (r->nvals != n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (memcmp(&r->vals[i], &e[i], sizeof(double)) != 0)
            return 0;
    return 1;
}

/* The reference skeleton (names may be changed by the variant). */
static int ref_skeleton_ok(const bvh_header *h, const char *spine, const char *head, const char *endname)
{
    static const unsigned char ch0[6] = {BVH_XPOS, BVH_YPOS, BVH_ZPOS, BVH_ZROT, BVH_XROT, BVH_YROT};
    static const unsigned char ch1[3] = {BVH_ZROT, BVH_XROT, BVH_YROT};
    if (h->nnodes != 4 || h->njoints != 3 || h->nroots != 1 || h->nchannels != 12)
        return 0;
    const bvh_node *n = h->nodes;
    if (strcmp(n[0].name, "Hips") != 0 && strcmp(n[0].name, "hips") != 0 && strcmp(n[0].name, "HIPS") != 0)
        return 0;
    if (strcmp(n[1].name, spine) || strcmp(n[2].name, head) || strcmp(n[3].name, endname))
        return 0;
    if (n[0].parent != -1 || n[1].parent != 0 || n[2].parent != 1 || n[3].parent != 2)
        return 0;
    if (n[0].depth != 0 || n[3].depth != 3 || !n[3].is_end_site || n[2].is_end_site)
        return 0;
    if (n[0].nch != 6 || memcmp(n[0].ch, ch0, 6) || n[1].nch != 3 || memcmp(n[1].ch, ch1, 3) ||
        n[2].nch != 3 || memcmp(n[2].ch, ch1, 3) || n[3].nch != 0)
        return 0;
    if (n[0].first_channel != 0 || n[1].first_channel != 6 || n[2].first_channel != 9)
        return 0;
    if (n[1].offset[1] != 10.0 || n[2].offset[2] != -1.5 || n[3].offset[1] != 5.0 || n[0].offset[0] != 0.0)
        return 0;
    return 1;
}

/* Run one accepted variant of the reference clip. */
static void variant(const char *name, const char *text, const double *expect, size_t nexp, long frames,
                    const char *spine, const char *head, const char *endname)
{
    result r;
    parse_str(text, &r);
    if (!CHECKF(r.rc == 0, "%s: parses", name)) {
        printf("  message: %s\n", r.msg);
        res_free(&r);
        return;
    }
    CHECKF(ref_skeleton_ok(&r.h, spine, head, endname), "%s: skeleton", name);
    CHECKF(r.frames == frames, "%s: %ld frames (got %ld)", name, frames, r.frames);
    CHECKF(same_values(&r, expect, nexp), "%s: values", name);
    CHECKF(r.same && r.tokens_ok, "%s: prefix + texts + tail == file", name);
    res_free(&r);
}

static void test_variants(void)
{
    double *e;
    char *mot = gen_motion(12, 10, "%.4f", 0, &e);
    const size_t ne = 120;
    char *ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    char *s, *s2;

    variant("v00_reference", ref, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.h.frames_declared == 10 && r.h.frame_time == 0.033333 &&
                  strcmp(r.h.frame_time_text, "0.033333") == 0 && !r.h.eol_crlf && !r.h.has_bom,
              "v00: Frames, Frame Time, eol, bom");
        const char *m = strstr(ref, "MOTION");
        CHECK(r.h.skeleton_off == 0 && r.h.skeleton_len == (size_t)(m - ref), "v00: skeleton span");
        CHECK(r.h.prefix_len == (size_t)(strstr(ref, "0.033333\n") + 9 - ref), "v00: prefix ends at first value");
        CHECK(r.tail_len == 1, "v00: tail is the final newline");
        res_free(&r);
        /* other block sizes and the text-less mode */
        size_t blocks[] = {1, 2, 7, 10, 11, 1000};
        int ok = 1;
        for (size_t i = 0; i < sizeof blocks / sizeof *blocks; i++) {
            parse_bytes(ref, strlen(ref), blocks[i], 1, &r);
            ok &= r.rc == 0 && r.same && same_values(&r, e, ne) && r.frames == 10;
            res_free(&r);
            parse_bytes(ref, strlen(ref), blocks[i], 0, &r);
            ok &= r.rc == 0 && same_values(&r, e, ne) && r.frames == 10 && r.tail_len == 1;
            res_free(&r);
        }
        CHECK(ok, "v00: block sizes 1..1000, with and without text");
    }

    s = replace(ref, "\n", "\r\n");
    variant("v01_crlf", s, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(s, &r);
        CHECK(r.h.eol_crlf == 1, "v01_crlf: eol_crlf");
        CHECK(r.h.skeleton_len == (size_t)(strstr(s, "MOTION") - s), "v01_crlf: skeleton span");
        res_free(&r);
    }
    free(s);
    s = replace(ref, "\n", "\r");
    variant("v02_cr_only", s, e, ne, 10, "Spine", "Head", "");
    free(s);
    {
        /* mixed: every other line break is CRLF, some lone CR */
        sbuf b = {0};
        int k = 0;
        for (const char *p = ref; *p; p++) {
            if (*p == '\n') {
                k++;
                sb_str(&b, k % 3 == 0 ? "\r\n" : k % 3 == 1 ? "\n" : "\r");
            } else {
                sb_add(&b, p, 1);
            }
        }
        variant("v01b_mixed_eol", b.p, e, ne, 10, "Spine", "Head", "");
        free(b.p);
    }
    s = replace(ref, "\n", "\n\n \t\n\r\n");
    s2 = malloc(strlen(s) + 4);
    strcpy(s2, "\n\n");
    strcat(s2, s);
    variant("v03_blank_lines", s2, e, ne, 10, "Spine", "Head", "");
    free(s);
    free(s2);
    s = replace(ref, " ", "\t");
    variant("v09_tabs_everywhere", s, e, ne, 10, "Spine", "Head", "");
    free(s);
    s = replace(ref, "\n", " \t \n");
    variant("v05_trailing_ws", s, e, ne, 10, "Spine", "Head", "");
    free(s);
    s = replace(ref, "\t", "  ");
    variant("v06_space_indent", s, e, ne, 10, "Spine", "Head", "");
    free(s);
    {
        char *bom = malloc(strlen(ref) + 4);
        strcpy(bom, "\xEF\xBB\xBF");
        strcat(bom, ref);
        variant("v18_utf8_bom", bom, e, ne, 10, "Spine", "Head", "");
        result r;
        parse_str(bom, &r);
        CHECK(r.h.has_bom && r.h.skeleton_off == 3 && r.h.prefix_len > 3 && memcmp(r.h.prefix, "\xEF\xBB\xBF", 3) == 0 &&
                  r.h.skeleton_len == (size_t)(strstr(bom, "MOTION") - bom) - 3,
              "v18_utf8_bom: has_bom, skeleton_off, prefix keeps the BOM");
        res_free(&r);
        free(bom);
    }
    {
        /* lower-case everything before the motion data (keywords, channel names, joint names) */
        char *low = strdup(ref);
        char *m = strstr(low, "0.033333");
        for (char *p = low; p < m; p++)
            if (*p >= 'A' && *p <= 'Z')
                *p = (char)(*p + 32);
        variant("v11_lowercase_keywords", low, e, ne, 10, "spine", "head", "");
        for (char *p = low; p < m; p++)
            if (*p >= 'a' && *p <= 'z')
                *p = (char)(*p - 32);
        variant("v11b_uppercase_keywords", low, e, ne, 10, "SPINE", "HEAD", "") ;
        free(low);
    }
    {
        char *a = replace(ref, "\n\t\t\t{", " {");
        char *b = replace(a, "\n\t\t{", " {");
        char *c = replace(b, "\n\t{", "\t{");
        char *d = replace(c, "\n{", "{");
        variant("v10_brace_same_line", d, e, ne, 10, "Spine", "Head", "");
        free(a);
        free(b);
        free(c);
        free(d);
    }
    s = replace(ref, "JOINT Spine", "JOINT  Upper Spine (1): a.b-c  ");
    variant("v12_name_with_space_punct", s, e, ne, 10, "Upper Spine (1): a.b-c", "Head", "");
    free(s);
    s = replace(ref, "JOINT Head", "JOINT mixamorig:Head");
    variant("v12b_colon_name", s, e, ne, 10, "Spine", "mixamorig:Head", "");
    free(s);
    s = replace(ref, "End Site", "End Site HeadTop");
    variant("v23_endsite_named", s, e, ne, 10, "Spine", "Head", "HeadTop");
    free(s);
    s = replace(ref, "End Site", "END \t SITE");
    variant("v23b_END_SITE", s, e, ne, 10, "Spine", "Head", "");
    free(s);
    s = replace(ref, "End Site\n\t\t\t{", "EndSite Top {");
    variant("v23c_EndSite_brace", s, e, ne, 10, "Spine", "Head", "Top");
    free(s);
    s = replace(ref, "\n\t\t\t\t}", "}");
    s2 = replace(s, "\n\t\t\t}\n\t\t}\n\t}\n}", " } } } }");
    variant("v_braces_on_one_line", s2, e, ne, 10, "Spine", "Head", "");
    free(s);
    free(s2);
    free(ref);

    /* Frames: header */
    ref = make_clip(REF_HIER, "Frames: 8\n", "Frame Time: 0.033333\n", mot);
    variant("v14_frames_header_less", ref, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.h.frames_declared == 8, "v14: frames_declared == 8");
        res_free(&r);
    }
    free(ref);
    ref = make_clip(REF_HIER, "Frames: 12\n", "Frame Time: 0.033333\n", mot);
    variant("v15_frames_header_more", ref, e, ne, 10, "Spine", "Head", "");
    free(ref);
    ref = make_clip(REF_HIER, "Frames:10\n", "Frame Time:0.033333\n", mot);
    variant("v16_v17_no_space", ref, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.h.frames_declared == 10 && strcmp(r.h.frame_time_text, "0.033333") == 0, "v16_v17: values");
        res_free(&r);
    }
    free(ref);
    ref = make_clip(REF_HIER, "Frames:\t10 \n", "Frame Time:\t.0083333\t\r\n", mot);
    variant("v_tabs_after_colon_and_leading_dot", ref, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.h.frames_declared == 10 && strcmp(r.h.frame_time_text, ".0083333") == 0 &&
                  r.h.frame_time == strtod(".0083333", NULL) && r.h.eol_crlf == 1,
              "frame time .0083333 text/value, CRLF on the Frame Time line");
        res_free(&r);
    }
    free(ref);
    ref = make_clip(REF_HIER, "frames: x\n", "FRAME   TIME: 1e-2\n", mot);
    variant("v_frames_unparseable", ref, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.h.frames_declared == -1 && r.h.frame_time == 0.01, "unparseable Frames: gives -1");
        res_free(&r);
    }
    free(ref);

    /* no final newline */
    ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    ref[strlen(ref) - 1] = 0;
    variant("v07_no_final_newline", ref, e, ne, 10, "Spine", "Head", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.tail_len == 0, "v07: empty tail");
        res_free(&r);
    }
    free(ref);
    /* blank lines and lots of whitespace at the end */
    {
        char *a = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n\n\n   ", mot);
        sbuf b = {0};
        sb_str(&b, a);
        sb_str(&b, "\n\n \t \r\n\n");
        variant("v04_blank_lines_motion_edges", b.p, e, ne, 10, "Spine", "Head", "");
        free(a);
        free(b.p);
    }
    free(mot);
    free(e);

    /* wrapped frames: 5 values per line */
    mot = gen_motion(12, 10, "%.4f", 5, &e);
    ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    variant("v22_wrapped_frame_lines", ref, e, ne, 10, "Spine", "Head", "");
    free(ref);
    free(mot);
    free(e);
    /* all values on one line */
    mot = gen_motion(12, 10, "%.4f", 1000, &e);
    for (char *p = mot; *p; p++)
        if (*p == '\n')
            *p = ' ';
    ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    variant("v_all_frames_one_line", ref, e, ne, 10, "Spine", "Head", "");
    free(ref);
    free(mot);
    free(e);
    /* scientific notation */
    mot = gen_motion(12, 10, "%.6e", 0, &e);
    ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    variant("v08_sci_notation", ref, e, ne, 10, "Spine", "Head", "");
    free(ref);
    free(mot);
    free(e);
    mot = gen_motion(12, 10, "%.3E", 0, &e);
    ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    variant("v08b_sci_notation_E", ref, e, ne, 10, "Spine", "Head", "");
    free(ref);
    free(mot);
    free(e);
    mot = gen_motion(12, 10, "%.17g", 0, &e);
    ref = make_clip(REF_HIER, "Frames: 10\n", "Frame Time: 0.033333\n", mot);
    variant("v_17_digits", ref, e, ne, 10, "Spine", "Head", "");
    free(ref);
    free(mot);
    free(e);

    /* odd number syntaxes in one frame */
    {
        static const char *toks[12] = {"-0", "+1", "1.", ".5", "-.25", "0e0", "1E+2", "2.91706e-15",
                                       "6e-10", "-0.000000", "0000012.5000", "-4.0020632E-7"};
        sbuf b = {0};
        double ex[24];
        for (int f = 0; f < 2; f++)
            for (int i = 0; i < 12; i++) {
                sb_str(&b, toks[i]);
                sb_str(&b, i == 11 ? "\n" : " ");
                ex[f * 12 + i] = strtod(toks[i], NULL);
            }
        ref = make_clip(REF_HIER, "Frames: 2\n", "Frame Time: 0.033333\n", b.p);
        variant("v_number_syntaxes", ref, ex, 24, 2, "Spine", "Head", "");
        result r;
        parse_str(ref, &r);
        CHECK(r.rc == 0 && r.nvals == 24 && signbit(r.vals[0]) && r.vals[0] == 0 && signbit(r.vals[9]),
              "-0 is read as negative zero");
        res_free(&r);
        free(ref);
        free(b.p);
    }
    /* OFFSET in odd syntax */
    {
        char *h = replace(REF_HIER, "OFFSET 0.0 10.0 0.0", "OFFSET 0 1.0e+01 -0");
        mot = gen_motion(12, 3, "%.4f", 0, &e);
        ref = make_clip(h, "Frames: 3\n", "Frame Time: 0.033333\n", mot);
        variant("v31_offset_sci_int", ref, e, 36, 3, "Spine", "Head", "");
        free(h);
        free(ref);
        free(mot);
        free(e);
    }

    /* 0 frames */
    ref = make_clip(REF_HIER, "Frames: 0\n", "Frame Time: 0.033333\n", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.rc == 0 && r.frames == 0 && r.same && r.h.prefix_len == strlen(ref) && r.tail_len == 0 &&
                  r.h.frames_declared == 0,
              "v24_zero_frames: parses, prefix is the whole file");
        res_free(&r);
    }
    free(ref);
    ref = make_clip(REF_HIER, "Frames: 0\n", "Frame Time: 0.033333", "");
    {
        result r;
        parse_str(ref, &r);
        CHECK(r.rc == 0 && r.frames == 0 && r.same, "v24b_zero_frames_no_newline");
        res_free(&r);
    }
    free(ref);
}

static void test_skeletons(void)
{
    /* CHANNELS 0/1/2/3/6 in odd orders and odd case */
    const char *h1 = "HIERARCHY\n"
                     "ROOT R\n{\n OFFSET 1 2 3\n CHANNELS 6 Zrotation Xposition Yrotation zposition XROTATION Yposition\n"
                     " JOINT A\n {\n  OFFSET 0 1 0\n  CHANNELS 0\n"
                     "  JOINT B\n  {\n   OFFSET 0 1 0\n   CHANNELS 1 Yrotation\n"
                     "   JOINT C\n   {\n    OFFSET 0 1 0\n    CHANNELS 2 Xrotation Zrotation\n"
                     "    JOINT D\n    {\n     OFFSET 0 1 0\n     CHANNELS 3 Yposition Xrotation Zposition\n"
                     "     End Site\n     {\n      OFFSET 0 1 0\n     }\n    }\n   }\n  }\n }\n}\n";
    double *e;
    char *mot = gen_motion(12, 5, "%.3f", 0, &e);
    char *clip = make_clip(h1, "Frames: 5\n", "Frame Time: 0.01\n", mot);
    result r;
    parse_str(clip, &r);
    if (CHECK(r.rc == 0, "channels 0/1/2/3/6 odd orders: parses")) {
        const bvh_node *n = r.h.nodes;
        static const unsigned char c0[6] = {BVH_ZROT, BVH_XPOS, BVH_YROT, BVH_ZPOS, BVH_XROT, BVH_YPOS};
        static const unsigned char c4[3] = {BVH_YPOS, BVH_XROT, BVH_ZPOS};
        CHECK(r.h.nnodes == 6 && r.h.njoints == 5 && r.h.nchannels == 12 && n[0].nch == 6 &&
                  memcmp(n[0].ch, c0, 6) == 0 && n[1].nch == 0 && n[2].nch == 1 && n[2].ch[0] == BVH_YROT &&
                  n[3].nch == 2 && n[3].ch[0] == BVH_XROT && n[3].ch[1] == BVH_ZROT && n[4].nch == 3 &&
                  memcmp(n[4].ch, c4, 3) == 0 && n[1].first_channel == 6 && n[2].first_channel == 6 &&
                  n[3].first_channel == 7 && n[4].first_channel == 9 && n[0].offset[2] == 3.0,
              "channels 0/1/2/3/6: kinds, counts, first_channel, offsets");
        CHECK(same_values(&r, e, 60) && r.frames == 5 && r.same, "channels 0/1/2/3/6: values, bytes");
    } else {
        printf("  message: %s\n", r.msg);
    }
    res_free(&r);
    free(clip);
    free(mot);
    free(e);

    /* 6 channels on every joint */
    char *h6 = replace(REF_HIER, "CHANNELS 3 Zrotation Xrotation Yrotation",
                       "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation");
    mot = gen_motion(18, 7, "%.6f", 0, &e);
    clip = make_clip(h6, "Frames: 7\n", "Frame Time: 0.033333\n", mot);
    parse_str(clip, &r);
    CHECK(r.rc == 0 && r.h.nchannels == 18 && r.h.nodes[1].nch == 6 && r.h.nodes[2].first_channel == 12 &&
              r.h.nodes[2].ch[3] == BVH_ZROT && same_values(&r, e, 18 * 7) && r.same,
          "v19_6_channels_every_joint");
    res_free(&r);
    free(clip);
    free(mot);
    free(e);
    free(h6);

    /* two ROOTs */
    sbuf b = {0};
    sb_str(&b, REF_HIER);
    char *second = replace(REF_HIER + strlen("HIERARCHY\n"), "Hips", "Prop");
    sb_str(&b, second);
    free(second);
    mot = gen_motion(24, 4, "%.2f", 0, &e);
    clip = make_clip(b.p, "Frames: 4\n", "Frame Time: 0.033333\n", mot);
    parse_str(clip, &r);
    CHECK(r.rc == 0 && r.h.nroots == 2 && r.h.nnodes == 8 && r.h.nodes[4].parent == -1 &&
              strcmp(r.h.nodes[4].name, "Prop") == 0 && r.h.nodes[5].parent == 4 && r.h.nodes[4].first_channel == 12 &&
              r.h.nchannels == 24 && same_values(&r, e, 96) && r.same,
          "v25_two_roots");
    res_free(&r);
    free(clip);
    free(mot);
    free(e);
    free(b.p);

    /* ~1 MB frame line: 10000 joints with 6 channels under one root */
    memset(&b, 0, sizeof b);
    sb_str(&b, "HIERARCHY\nROOT root\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
    for (int i = 0; i < 10000; i++) {
        char line[160];
        snprintf(line, sizeof line,
                 "JOINT j%d\n{\nOFFSET %d 0 0\nCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n}\n", i, i);
        sb_str(&b, line);
    }
    sb_str(&b, "}\n");
    mot = gen_motion(60000, 3, "%.15f", 0, &e);
    clip = make_clip(b.p, "Frames: 3\n", "Frame Time: 0.033333\n", mot);
    parse_str(clip, &r);
    CHECK(strchr(mot, '\n') - mot > 1000000, "1 MB frame line: the line is over 1 MB");
    CHECK(r.rc == 0 && r.h.nnodes == 10001 && r.h.nchannels == 60000 && r.frames == 3 && same_values(&r, e, 180000) &&
              r.same && r.h.nodes[10000].offset[0] == 9999.0,
          "1 MB frame line, 10000 joints");
    res_free(&r);
    free(clip);
    free(mot);
    free(e);
    free(b.p);

    /* a 4 MB run of whitespace in the motion data, with and without block text */
    memset(&b, 0, sizeof b);
    mot = gen_motion(12, 2, "%.4f", 0, &e);
    sb_str(&b, REF_HIER);
    sb_str(&b, "MOTION\nFrames: 2\nFrame Time: 0.1\n");
    const char *nl = strchr(mot, '\n');
    sb_add(&b, mot, (size_t)(nl - mot));
    char *ws = malloc(4u << 20);
    for (size_t i = 0; i < (4u << 20); i++)
        ws[i] = " \t\n"[i % 7 == 0 ? 2 : i % 3 == 0];
    sb_add(&b, ws, 4u << 20);
    sb_str(&b, nl);
    sb_add(&b, ws, 4u << 20);
    parse_bytes(b.p, b.n, 1, 1, &r);
    CHECK(r.rc == 0 && r.frames == 2 && same_values(&r, e, 24) && r.same && r.tail_len == (4u << 20) + 1,
          "4 MB whitespace runs inside the data and at the end (text)");
    res_free(&r);
    parse_bytes(b.p, b.n, 1, 0, &r);
    CHECK(r.rc == 0 && r.frames == 2 && same_values(&r, e, 24), "4 MB whitespace runs (no text)");
    res_free(&r);
    {
        /* without text a long tail is reported as unavailable (NULL, true length) */
        FILE *f = tmpfile();
        fwrite(b.p, 1, b.n, f);
        rewind(f);
        bvh_reader *rd = sisri_bvh_reader_create(f, "t.bvh");
        bvh_header h;
        double v[24];
        long n = sisri_bvh_read_header(rd, &h), tot = 0;
        while (n >= 0 && (n = sisri_bvh_read_frames(rd, v, 2, NULL)) > 0)
            tot += n;
        size_t tl;
        const char *tail = sisri_bvh_reader_tail(rd, &tl);
        CHECK(n == 0 && tot == 2 && tail == NULL && tl == (4u << 20) + 1, "long tail without text: NULL, length");
        sisri_bvh_header_free(&h);
        sisri_bvh_reader_free(rd);
        fclose(f);
    }
    free(ws);
    free(b.p);
    free(mot);
    free(e);

    /* nesting just under the limit works (iterative parser) */
    memset(&b, 0, sizeof b);
    sb_str(&b, "HIERARCHY\n");
    int depth = BVH_MAX_DEPTH;
    for (int i = 0; i < depth; i++)
        sb_str(&b, i ? "JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n" : "ROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n");
    for (int i = 0; i < depth; i++)
        sb_str(&b, "}\n");
    sb_str(&b, "MOTION\nFrames: 1\nFrame Time: 1\n");
    for (int i = 0; i < depth; i++)
        sb_str(&b, "1 ");
    sb_str(&b, "\n");
    parse_str(b.p, &r);
    CHECK(r.rc == 0 && r.h.nnodes == depth && r.h.nodes[depth - 1].depth == depth - 1 && r.frames == 1 && r.same,
          "nesting of BVH_MAX_DEPTH levels is accepted");
    res_free(&r);
    free(b.p);

    /* no channels at all: 0 values per frame, no frames */
    parse_str("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n", &r);
    CHECK(r.rc == 0 && r.h.nchannels == 0 && r.frames == 0 && r.same, "skeleton without channels, no data");
    res_free(&r);
    /* OFFSET after CHANNELS, CHANNELS 0 in an End Site, no End Site */
    parse_str("HIERARCHY\nROOT a\n{\nCHANNELS 1 Xrotation\nOFFSET 0 0 0\nJOINT b\n{\nOFFSET 1 2 3\n"
              "CHANNELS 1 Yrotation\n}\nEnd Site\n{\nOFFSET 0 0 1\nCHANNELS 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2\n",
              &r);
    CHECK(r.rc == 0 && r.h.nnodes == 3 && r.h.nodes[2].parent == 0 && r.h.nodes[2].is_end_site && r.h.nodes[1].offset[2] == 3 &&
              r.frames == 1 && r.vals[1] == 2 && r.same,
          "OFFSET after CHANNELS, CHANNELS 0 in End Site, leaf without End Site");
    res_free(&r);
    /* MOTION on the line of the last brace: the skeleton keeps that brace */
    parse_str("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n} MOTION\nFrames: 1\nFrame Time: 0.1\n1\n", &r);
    CHECK(r.rc == 0 && r.h.skeleton_len == strlen("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n} "),
          "'} MOTION': skeleton ends at MOTION");
    res_free(&r);
    /* root without a name */
    parse_str("HIERARCHY\nROOT\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1\n", &r);
    CHECK(r.rc == 0 && strcmp(r.h.nodes[0].name, "") == 0, "ROOT without a name");
    res_free(&r);
}

/* ------------------------------------------------------------------ errors */

/* Expect error code `code`; if want is not NULL the message must be exactly want, else it must
 * start with "t.bvh:LINE:COL: " for some numbers and contain `part`. */
static void expect_err(const char *name, const char *text, size_t len, int code, const char *want)
{
    result r;
    parse_bytes(text, len, 3, 1, &r);
    int ok = r.rc == code;
    unsigned long l = 0, c = 0;
    int nread = 0;
    ok &= sscanf(r.msg, "t.bvh:%lu:%lu: %n", &l, &c, &nread) == 2 && nread > 0 && l > 0 && c > 0;
    if (want)
        ok &= strcmp(r.msg, want) == 0;
    if (!CHECKF(ok, "%s: error %d", name, code))
        printf("  got rc %d, message \"%s\"%s%s%s\n", r.rc, r.msg, want ? ", wanted \"" : "", want ? want : "", want ? "\"" : "");
    res_free(&r);
}

static void expect_err_s(const char *name, const char *text, int code, const char *want)
{
    expect_err(name, text, strlen(text), code, want);
}

static void test_errors(void)
{
    double *e;
    char *mot = gen_motion(12, 4, "%.4f", 0, &e);
    char *ref = make_clip(REF_HIER, "Frames: 4\n", "Frame Time: 0.033333\n", mot);
    char *s, msg[256];
    int line, col;

    expect_err_s("empty file", "", SISR_E_BVH_SYNTAX, "t.bvh:1:1: expected HIERARCHY, found end of file");
    s = replace(ref, "HIERARCHY\n", "\n\n");
    expect_err_s("missing HIERARCHY", s, SISR_E_BVH_SYNTAX, "t.bvh:3:1: expected HIERARCHY");
    free(s);
    {
        char bom[] = "\xEF\xBB\xBF  ROOT x";
        expect_err_s("BOM then no HIERARCHY: column after the BOM", bom, SISR_E_BVH_SYNTAX, "t.bvh:1:3: expected HIERARCHY");
    }
    s = replace(ref, "\t\tOFFSET 0.0 10.0 0.0\n", "");
    /* CHANNELS before OFFSET is accepted, so the error is at the child JOINT */
    expect_err_s("missing OFFSET", s, SISR_E_BVH_SYNTAX, "t.bvh:9:3: expected OFFSET");
    free(s);
    s = replace(ref, "\t\tOFFSET 0.0 10.0 0.0\n", "\t\tOFFSET 0.0 10.0\n");
    expect_err_s("OFFSET with 2 numbers", s, SISR_E_BVH_SYNTAX,
                 "t.bvh:9:3: expected 3 numbers after OFFSET, found 'CHANNELS'");
    free(s);
    s = replace(ref, "\t\tOFFSET 0.0 10.0 0.0\n", "\t\tOFFSET 0.0 nan 0\n");
    expect_err_s("OFFSET nan", s, SISR_E_BVH_VALUE, "t.bvh:8:14: NaN is not a valid value");
    free(s);
    s = replace(ref, "\t\tOFFSET 0.0 10.0 0.0\n", "\t\tOFFSET 0,0 10.0 0.0\n");
    expect_err_s("OFFSET comma", s, SISR_E_BVH_SYNTAX, "t.bvh:8:10: expected 3 numbers after OFFSET, found '0,0'");
    free(s);
    s = replace(ref, "\t\tCHANNELS 3 Zrotation Xrotation", "\t\tCHANNELS 3 Zrotation Xrot");
    expect_err_s("bad channel name", s, SISR_E_BVH_SYNTAX,
                 "t.bvh:9:24: expected a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                 "Zrotation), found 'Xrot'");
    free(s);
    s = replace(ref, "\t\tCHANNELS 3 Zrotation", "\t\tCHANNELS 7 Zrotation");
    expect_err_s("CHANNELS 7", s, SISR_E_BVH_SYNTAX, "t.bvh:9:12: expected a channel count from 0 to 6, found '7'");
    free(s);
    s = replace(ref, "\t\tJOINT Head", "\t\tBONE Head");
    expect_err_s("unknown keyword", s, SISR_E_BVH_SYNTAX, "t.bvh:10:3: expected JOINT, End Site or }");
    free(s);
    s = replace(ref, "\t\t\t\tOFFSET 0.0 5.0 0.0\n", "\t\t\t\tOFFSET 0.0 5.0 0.0\nCHANNELS 3 Xrotation Yrotation Zrotation\n");
    expect_err_s("channels in End Site", s, SISR_E_BVH_SYNTAX, NULL);
    free(s);
    s = replace(ref, "End Site", "End Sight");
    expect_err_s("End Sight", s, SISR_E_BVH_SYNTAX, "t.bvh:14:8: expected Site after End");
    free(s);
    s = replace(ref, "}\nMOTION", "}\n}\nMOTION");
    expect_err_s("unbalanced: extra }", s, SISR_E_BVH_SYNTAX, "t.bvh:21:1: expected ROOT or MOTION");
    free(s);
    s = replace(ref, "\t}\n}\nMOTION", "\t}\nMOTION");
    expect_err_s("unbalanced: missing }", s, SISR_E_BVH_SYNTAX, "t.bvh:20:1: expected JOINT, End Site or }");
    free(s);
    s = replace(ref, "\t\t\t{\n", "\t\t\t\n");
    expect_err_s("missing {", s, SISR_E_BVH_SYNTAX, "t.bvh:16:5: expected {");
    free(s);
    {
        char *cut = strdup(ref);
        *strstr(cut, "\t\tJOINT Head\n") = 0;
        expect_err_s("EOF inside hierarchy", cut, SISR_E_BVH_SYNTAX, "t.bvh:10:1: expected JOINT, End Site or }, found end of file");
        strcpy(cut, ref);
        *strstr(cut, "0.0 5.0") = 0;
        expect_err_s("EOF inside OFFSET", cut, SISR_E_BVH_SYNTAX,
                     "t.bvh:16:12: expected 3 numbers after OFFSET, found end of file");
        free(cut);
    }
    s = replace(ref, "Frames: 4\n", "");
    expect_err_s("missing Frames:", s, SISR_E_BVH_SYNTAX, "t.bvh:22:1: expected Frames:");
    free(s);
    s = replace(ref, "Frame Time: 0.033333\n", "Frame Time:\n");
    expect_err_s("Frame Time without number", s, SISR_E_BVH_SYNTAX, "t.bvh:23:12: expected a number after Frame Time:");
    free(s);
    s = replace(ref, "Frame Time: 0.033333\n", "Frame Time: 0,033333\n");
    expect_err_s("Frame Time comma", s, SISR_E_BVH_SYNTAX,
                 "t.bvh:23:13: expected a number after Frame Time:, found '0,033333'");
    free(s);
    s = replace(ref, "Frame Time: 0.033333\n", "Frame Time:inf\n");
    expect_err_s("Frame Time inf", s, SISR_E_BVH_VALUE, "t.bvh:23:12: infinite value");
    free(s);
    s = replace(ref, "Frame Time: 0.033333\n", "Frame Rate: 30\n");
    expect_err_s("Frame Rate", s, SISR_E_BVH_SYNTAX, "t.bvh:23:7: expected Frame Time:");
    free(s);

    /* bad motion tokens: replace the 5th value of frame 2 */
    static const struct {
        const char *tok;
        int code;
        const char *what; /* the message after "t.bvh:LINE:COL: " */
    } bad[] = {
        {"abc", SISR_E_BVH_VALUE, "expected a number, found 'abc'"},
        {"nan", SISR_E_BVH_VALUE, "NaN is not a valid value"},
        {"-NaN", SISR_E_BVH_VALUE, "NaN is not a valid value"},
        {"inf", SISR_E_BVH_VALUE, "infinite value"},
        {"-Infinity", SISR_E_BVH_VALUE, "infinite value"},
        {"1e999", SISR_E_BVH_VALUE, "infinite value"},
        {"-1.5e400", SISR_E_BVH_VALUE, "infinite value"},
        {"0,5", SISR_E_BVH_VALUE, "expected a number, found '0,5'"},
        {"0x1p3", SISR_E_BVH_VALUE, "expected a number, found '0x1p3'"},
        {"1e", SISR_E_BVH_VALUE, "expected a number, found '1e'"},
        {"1.2.3", SISR_E_BVH_VALUE, "expected a number, found '1.2.3'"},
        {"-", SISR_E_BVH_VALUE, "expected a number, found '-'"},
        {".", SISR_E_BVH_VALUE, "expected a number, found '.'"},
        {"0.0-7.5094748", SISR_E_BVH_VALUE, "expected a number, found '0.0-7.5094748'"},
        {"}", SISR_E_BVH_VALUE, "expected a number, found '}'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        const char *m2 = strchr(mot, '\n') + 1;
        const char *p = m2;
        for (int k = 0; k < 4; k++)
            p = strchr(p, ' ') + 1;
        const char *q = strchr(p, ' ');
        sbuf b = {0};
        const char *hdr_end = strstr(ref, "0.033333\n") + 9;
        sb_add(&b, ref, (size_t)(hdr_end - ref));
        sb_add(&b, mot, (size_t)(p - mot));
        size_t off = b.n;
        sb_str(&b, bad[i].tok);
        sb_str(&b, q);
        linecol(b.p, off, &line, &col);
        snprintf(msg, sizeof msg, "t.bvh:%d:%d: %s", line, col, bad[i].what);
        char nm[80];
        snprintf(nm, sizeof nm, "motion token '%s'", bad[i].tok);
        expect_err_s(nm, b.p, bad[i].code, msg);
        /* same position with CRLF and CR-only line ends */
        char *c1 = replace(b.p, "\n", "\r\n");
        snprintf(nm, sizeof nm, "motion token '%s' (CRLF)", bad[i].tok);
        expect_err_s(nm, c1, bad[i].code, msg);
        free(c1);
        c1 = replace(b.p, "\n", "\r");
        snprintf(nm, sizeof nm, "motion token '%s' (CR)", bad[i].tok);
        expect_err_s(nm, c1, bad[i].code, msg);
        free(c1);
        free(b.p);
    }
    /* truncated last frame */
    {
        char *t = strdup(ref);
        size_t n = strlen(t);
        /* drop the last 3 values and the newline */
        int spaces = 0;
        while (n > 0 && spaces < 3)
            if (t[--n] == ' ')
                spaces++;
        t[n] = 0;
        linecol(t, n, &line, &col);
        snprintf(msg, sizeof msg, "t.bvh:%d:%d: expected 12 values per frame, the last frame has 9", line, col);
        expect_err_s("truncated last frame", t, SISR_E_BVH_SYNTAX, msg);
        strcat(t, "\n\n");
        expect_err_s("truncated last frame + newlines", t, SISR_E_BVH_SYNTAX, msg);
        free(t);
    }
    /* garbage after the last frame */
    s = make_clip(REF_HIER, "Frames: 4\n", "Frame Time: 0.033333\n", mot);
    {
        sbuf b = {0};
        sb_str(&b, s);
        sb_str(&b, "\n# end\n");
        linecol(b.p, strlen(s) + 1, &line, &col);
        snprintf(msg, sizeof msg, "t.bvh:%d:%d: expected a number, found '#'", line, col);
        expect_err_s("text after the last frame", b.p, SISR_E_BVH_VALUE, msg);
        free(b.p);
    }
    free(s);
    /* values where the skeleton has no channels */
    expect_err_s("values without channels", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1\n",
                 SISR_E_BVH_SYNTAX, NULL);
    /* limits */
    {
        sbuf b = {0};
        sb_str(&b, "HIERARCHY\n");
        for (int i = 0; i < 2000; i++)
            sb_str(&b, i ? "JOINT j\n{\nOFFSET 0 1 0\n" : "ROOT r\n{\nOFFSET 0 0 0\n");
        snprintf(msg, sizeof msg, "t.bvh:%d:1: joints nested deeper than %d levels", 1 + BVH_MAX_DEPTH * 3 + 1, BVH_MAX_DEPTH);
        expect_err_s("2000-level nesting", b.p, SISR_E_LIMIT, msg);
        free(b.p);
    }
    {
        sbuf b = {0};
        sb_str(&b, "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n");
        for (int i = 0; i < BVH_MAX_JOINTS + 5; i++)
            sb_str(&b, "JOINT j\n{\nOFFSET 0 1 0\n}\n");
        expect_err_s("too many joints", b.p, SISR_E_LIMIT, NULL);
        free(b.p);
    }
    {
        sbuf b = {0};
        sb_str(&b, "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n");
        for (int i = 0; i < BVH_MAX_CHANNELS / 6 + 2; i++)
            sb_str(&b, "JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 6 Xrotation Xrotation Xrotation Xrotation Xrotation Xrotation\n}\n");
        expect_err_s("too many channels", b.p, SISR_E_LIMIT, NULL);
        free(b.p);
    }
    {
        sbuf b = {0};
        sb_str(&b, "HIERARCHY\nROOT ");
        for (int i = 0; i < BVH_MAX_NAME + 1; i++)
            sb_str(&b, "n");
        sb_str(&b, "\n{\n");
        expect_err_s("name too long", b.p, SISR_E_LIMIT, "t.bvh:2:6: joint name longer than 4096 bytes");
        free(b.p);
        /* a name of exactly the limit followed by lots of blanks and a brace is fine */
        memset(&b, 0, sizeof b);
        sb_str(&b, "HIERARCHY\nROOT ");
        for (int i = 0; i < BVH_MAX_NAME; i++)
            sb_str(&b, "n");
        for (int i = 0; i < 10000; i++)
            sb_str(&b, " ");
        sb_str(&b, "{  \nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n1\n");
        result r;
        parse_str(b.p, &r);
        CHECK(r.rc == 0 && strlen(r.h.nodes[0].name) == BVH_MAX_NAME && r.same, "name of exactly BVH_MAX_NAME bytes");
        res_free(&r);
        free(b.p);
    }
    {
        sbuf b = {0};
        char *hd = make_clip(REF_HIER, "Frames: 1\n", "Frame Time: 0.033333\n", "");
        sb_str(&b, hd);
        free(hd);
        size_t off = b.n;
        for (int i = 0; i < BVH_MAX_TOKEN + 10; i++)
            sb_str(&b, "1");
        sb_str(&b, "\n");
        linecol(b.p, off, &line, &col);
        snprintf(msg, sizeof msg, "t.bvh:%d:%d: token longer than %d bytes", line, col, BVH_MAX_TOKEN);
        expect_err_s("token too long", b.p, SISR_E_LIMIT, msg);
        free(b.p);
        /* a token of exactly BVH_MAX_TOKEN digits is a number (strtod path) */
        memset(&b, 0, sizeof b);
        hd = make_clip("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n", "Frames: 1\n", "Frame Time: 1\n", "");
        sb_str(&b, hd);
        free(hd);
        sb_str(&b, "0.");
        for (int i = 0; i < BVH_MAX_TOKEN - 2; i++)
            sb_str(&b, "3");
        result r;
        parse_str(b.p, &r);
        CHECK(r.rc == 0 && r.nvals == 1 && r.vals[0] == strtod(strstr(b.p, "0.333"), NULL) && r.same,
              "token of exactly BVH_MAX_TOKEN bytes");
        res_free(&r);
        free(b.p);
    }
    /* binary garbage must not crash */
    {
        unsigned char junk[3000];
        uint64_t x = 88172645463325252ULL;
        int ok = 1;
        for (int round = 0; round < 200; round++) {
            size_t n = 1 + round * 13 % 3000;
            for (size_t i = 0; i < n; i++) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                junk[i] = (unsigned char)x;
            }
            result r;
            parse_bytes((const char *)junk, n, 3, 1, &r);
            ok &= r.rc < 0;
            res_free(&r);
        }
        CHECK(ok, "random binary inputs are rejected without crashing");
        /* random mutations of a valid clip */
        size_t rl = strlen(ref);
        char *m = malloc(rl + 1);
        int acc = 0, rej = 0;
        ok = 1;
        for (int round = 0; round < 3000; round++) {
            memcpy(m, ref, rl + 1);
            int nm = 1 + round % 4;
            for (int k = 0; k < nm; k++) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                m[x % rl] = " \t\n\r{}0.-eEx,#"[(x >> 32) % 14];
            }
            size_t len = (round % 5 == 0) ? (size_t)((x >> 20) % rl) : rl;
            result r;
            parse_bytes(m, len, 2, 1, &r);
            if (r.rc == 0) {
                acc++;
                ok &= r.same;
            } else {
                rej++;
                unsigned long l, c;
                ok &= strncmp(r.msg, "t.bvh:", 6) == 0 && sscanf(r.msg, "t.bvh:%lu:%lu:", &l, &c) == 2;
            }
            res_free(&r);
        }
        CHECKF(ok, "3000 mutated clips: accepted ones round-trip, rejected ones have a position (%d/%d)", acc, rej);
        free(m);
    }
    free(ref);
    free(mot);
    free(e);
}

/* ------------------------------------------------------------------ numbers vs strtod */

static uint64_t rng_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    *s = x;
    return x;
}

static void test_random_tokens(void)
{
    const int N = 200000;
    uint64_t seed = 0x9E3779B97F4A7C15ULL;
    sbuf b = {0};
    sb_str(&b, "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 200000\nFrame Time: 1\n");
    double *want = malloc(sizeof(double) * N);
    for (int i = 0; i < N; i++) {
        char tok[80];
        int n = 0;
        uint64_t r = rng_next(&seed);
        int sign = r % 4;
        if (sign == 1)
            tok[n++] = '-';
        else if (sign == 2 && (r >> 2) % 4 == 0)
            tok[n++] = '+';
        int nd = 1 + (int)((r >> 8) % 17);
        if ((r >> 13) % 16 == 0)
            nd = 18 + (int)((r >> 17) % 8); /* 18..25 digits: beyond 2^53 / 19 digits */
        int point = (int)((r >> 22) % (unsigned)(nd + 2)) - 1; /* -1: no point */
        int lead0 = (r >> 28) % 8 == 0 ? (int)((r >> 31) % 4) : 0;
        for (int k = 0; k < lead0; k++)
            tok[n++] = '0';
        for (int k = 0; k < nd; k++) {
            if (k == point)
                tok[n++] = '.';
            uint64_t d = rng_next(&seed) % 10;
            if ((r >> 34) % 8 == 0 && k > 0)
                d = 0; /* trailing zeros */
            tok[n++] = (char)('0' + d);
        }
        if (point == nd)
            tok[n++] = '.';
        int intdig = point < 0 ? nd : point;
        if ((r >> 38) % 3 == 0) {
            tok[n++] = (r >> 40) % 2 ? 'e' : 'E';
            int ev;
            uint64_t kind = (r >> 41) % 4;
            if (kind == 0)
                ev = (int)((r >> 43) % 45) - 22;
            else if (kind == 1)
                ev = (int)((r >> 43) % 61) - 30;
            else
                ev = (int)((r >> 43) % 640) - 340;
            if (ev + intdig + lead0 > 305)
                ev = 305 - intdig - lead0;
            if ((r >> 52) % 2 && ev >= 0)
                tok[n++] = '+';
            n += snprintf(tok + n, sizeof tok - (size_t)n, "%d", ev);
        }
        tok[n] = 0;
        want[i] = strtod(tok, NULL);
        sb_str(&b, tok);
        uint64_t w = (r >> 56) % 8;
        sb_str(&b, w == 0 ? "\t" : w == 1 ? "\r\n" : w == 2 ? "  " : w == 3 ? " \n" : "\n");
    }
    result res;
    parse_bytes(b.p, b.n, 1000, 1, &res);
    int bad = 0;
    if (res.rc == 0 && res.nvals == (size_t)N) {
        for (int i = 0; i < N; i++)
            if (memcmp(&res.vals[i], &want[i], sizeof(double)) != 0) {
                if (bad++ < 5)
                    printf("  value %d: got %.17g want %.17g\n", i, res.vals[i], want[i]);
            }
    } else {
        printf("  rc %d nvals %zu: %s\n", res.rc, res.nvals, res.msg);
        bad = 1;
    }
    CHECKF(bad == 0, "200000 random tokens: reader == strtod bit for bit (%d differ)", bad);
    CHECK(res.same, "200000 random tokens: text round trip");
    res_free(&res);
    free(want);
    free(b.p);

    /* hand-picked hard cases around the fast-path edges */
    static const char *hard[] = {"9007199254740992", "9007199254740993", "9007199254740993e-5", "1e22", "1e23",
                                 "1e-22", "1e-23", "123456789012345678e-3", "1234567890123456789", "12345678901234567890",
                                 "0.1", "0.3", "2.2250738585072011e-308", "2.2250738585072014e-308", "4.9e-324",
                                 "1e-400", "1.7976931348623157e308", "0.000000000000000000000000001", "-0.0e-999",
                                 "7.038531e-26", "89255.0e-22", "0.0000008", "1448997445238699",
                                 "1.7976931348623157e308 (long form, below)"};
    const int NH = (int)(sizeof hard / sizeof *hard);
    memset(&b, 0, sizeof b);
    sb_str(&b, "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 1\nFrame Time: 1\n");
    double hw[32];
    for (int i = 0; i < NH - 1; i++) {
        sb_str(&b, hard[i]);
        sb_str(&b, "\n");
        hw[i] = strtod(hard[i], NULL);
    }
    {
        /* DBL_MAX written out in full: 309 digits then ".0" */
        char big[320];
        memcpy(big, "17976931348623157", 17);
        memset(big + 17, '0', 292);
        memcpy(big + 309, ".0", 3);
        sb_str(&b, big);
        sb_str(&b, "\n");
        hw[NH - 1] = strtod(big, NULL);
    }
    parse_str(b.p, &res);
    CHECK(res.rc == 0 && same_values(&res, hw, (size_t)NH), "hard number cases == strtod");
    if (res.rc)
        printf("  %s\n", res.msg);
    res_free(&res);
    free(b.p);
}

/* ------------------------------------------------------------------ writer */

static void test_format(void)
{
    static const struct {
        int64_t m;
        int d;
        const char *s;
    } cases[] = {
        {0, 3, "0.000"},       {0, 0, "0"},           {-12340, 3, "-12.340"}, {5, 3, "0.005"},
        {-5, 3, "-0.005"},     {123, 0, "123"},       {-1, 0, "-1"},          {1000, 3, "1.000"},
        {-999, 3, "-0.999"},   {99, 1, "9.9"},        {10, 1, "1.0"},         {1, 6, "0.000001"},
        {123456789, 4, "12345.6789"},                 {999999999999999999LL, 0, "999999999999999999"},
        {-999999999999999999LL, 18, "-0.999999999999999999"},                 {0, 18, "0.000000000000000000"},
        {-100, 2, "-1.00"},    {7, 1, "0.7"},
    };
    int ok = 1;
    char buf[64];
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        memset(buf, 'x', sizeof buf);
        size_t n = sisri_bvh_format_fixed(buf, cases[i].m, cases[i].d);
        if (n != strlen(cases[i].s) || memcmp(buf, cases[i].s, n) != 0 || n > (size_t)(22 + cases[i].d)) {
            printf("  format %lld/%d: got '%.*s' want '%s'\n", (long long)cases[i].m, cases[i].d, (int)n, buf, cases[i].s);
            ok = 0;
        }
    }
    CHECK(ok, "sisri_bvh_format_fixed cases (zero without sign, negatives, leading zeros)");

    /* random values against a printf reference */
    uint64_t seed = 12345;
    ok = 1;
    for (int i = 0; i < 200000 && ok; i++) {
        uint64_t r = rng_next(&seed);
        int d = (int)(r % 10);
        int64_t m = (int64_t)(rng_next(&seed) % 1000000000000000000ULL);
        if (r & 0x100)
            m = -m;
        if ((r >> 9) % 4 == 0)
            m %= 100000;
        char ref[64];
        uint64_t u = (uint64_t)(m < 0 ? -m : m), p = 1;
        for (int k = 0; k < d; k++)
            p *= 10;
        if (d)
            snprintf(ref, sizeof ref, "%s%llu.%0*llu", m < 0 ? "-" : "", (unsigned long long)(u / p), d,
                     (unsigned long long)(u % p));
        else
            snprintf(ref, sizeof ref, "%s%llu", m < 0 ? "-" : "", (unsigned long long)u);
        size_t n = sisri_bvh_format_fixed(buf, m, d);
        if (n != strlen(ref) || memcmp(buf, ref, n)) {
            printf("  format %lld/%d: got '%.*s' want '%s'\n", (long long)m, d, (int)n, buf, ref);
            ok = 0;
        }
    }
    CHECK(ok, "sisri_bvh_format_fixed == printf reference on 200000 random values");

    int64_t m[5] = {0, -12340, 5, 999999999999999999LL, -1};
    unsigned char d[5] = {3, 3, 0, 18, 6};
    char line[256];
    size_t bound = sisri_bvh_frame_bound(5);
    size_t n = sisri_bvh_format_frame(line, m, d, 5, 0);
    CHECK(n == strlen("0.000 -12.340 5 0.999999999999999999 -0.000001\n") &&
              memcmp(line, "0.000 -12.340 5 0.999999999999999999 -0.000001\n", n) == 0 && n <= bound,
          "sisri_bvh_format_frame LF");
    n = sisri_bvh_format_frame(line, m, d, 2, 1);
    CHECK(n == 15 && memcmp(line, "0.000 -12.340\r\n", 15) == 0, "sisri_bvh_format_frame CRLF");
    int64_t worst[3] = {-999999999999999999LL, -1, -999999999999999999LL};
    unsigned char wd[3] = {0, 18, 18};
    n = sisri_bvh_format_frame(line, worst, wd, 3, 1);
    CHECK(n <= sisri_bvh_frame_bound(3), "sisri_bvh_frame_bound holds for the widest values");

    /* the formatted text parses back to the same value as printf would give */
    {
        sbuf b = {0};
        sb_str(&b, "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 100\nFrame Time: 1\n");
        double want[300];
        for (int i = 0; i < 100; i++) {
            int64_t mm[3];
            unsigned char dd[3] = {2, 4, 6};
            for (int k = 0; k < 3; k++)
                mm[k] = (int64_t)(rng_next(&seed) % 2000001) - 1000000;
            char fl[128];
            size_t fn = sisri_bvh_format_frame(fl, mm, dd, 3, i % 2);
            sb_add(&b, fl, fn);
            for (int k = 0; k < 3; k++)
                want[i * 3 + k] = (double)mm[k] / (k == 0 ? 1e2 : k == 1 ? 1e4 : 1e6);
        }
        result r;
        parse_str(b.p, &r);
        CHECK(r.rc == 0 && same_values(&r, want, 300) && r.same, "formatted frames read back exactly");
        res_free(&r);
        free(b.p);
    }
}

/* ------------------------------------------------------------------ corpus */

static int check_corpus_file(const char *path, int *nfiles)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    sbuf b = {0};
    char chunk[65536];
    size_t n;
    while ((n = fread(chunk, 1, sizeof chunk, f)) > 0)
        sb_add(&b, chunk, n);
    fclose(f);
    if (!b.p)
        sb_str(&b, "");
    result r;
    parse_bytes(b.p, b.n, 7, 1, &r);
    int ok = r.rc == 0 && r.same && r.tokens_ok;
    if (!ok)
        printf("  %s: rc %d %s same %d\n", path, r.rc, r.msg, r.same);
    if (ok) {
        /* one frame per line? then frames == number of non-blank data lines */
        size_t C = (size_t)r.h.nchannels, lines = 0, toks = 0;
        int per_line = 1;
        const char *p = b.p + r.h.prefix_len, *end = b.p + b.n;
        /* the first data line started before the prefix end only by its leading blanks */
        while (p < end) {
            const char *q = p;
            while (q < end && *q != '\n' && *q != '\r')
                q++;
            toks = 0;
            int in = 0;
            for (const char *c = p; c < q; c++) {
                int w = *c == ' ' || *c == '\t';
                if (!w && !in)
                    toks++;
                in = !w;
            }
            if (toks) {
                lines++;
                if (toks != C)
                    per_line = 0;
            }
            p = q + 1;
        }
        if (per_line && (long)lines != r.frames) {
            printf("  %s: %ld frames but %zu data lines\n", path, r.frames, lines);
            ok = 0;
        }
        if (r.h.frames_declared != r.frames)
            printf("  note: %s declares %lld frames, has %ld\n", path, r.h.frames_declared, r.frames);
    }
    CHECKF(ok, "corpus %s (%ld frames, %d channels)", path, r.frames, r.h.nchannels);
    res_free(&r);
    free(b.p);
    (*nfiles)++;
    return ok;
}

static void walk(const char *dir, int *nfiles)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *de;
    /* sorted order is not needed: each file is its own check */
    while ((de = readdir(d)) != NULL) {
        if (de->d_name[0] == '.')
            continue;
        size_t need = strlen(dir) + strlen(de->d_name) + 2;
        char *p = malloc(need);
        snprintf(p, need, "%s/%s", dir, de->d_name);
        struct stat st;
        if (stat(p, &st) == 0) {
            size_t l = strlen(de->d_name);
            if (S_ISDIR(st.st_mode))
                walk(p, nfiles);
            else if (l > 4 && strcmp(de->d_name + l - 4, ".bvh") == 0)
                check_corpus_file(p, nfiles);
        }
        free(p);
    }
    closedir(d);
}

static void test_corpus(void)
{
    const char *dir = getenv("SISR_CORPUS_DIR");
    if (!dir || !*dir) {
        SKIP("corpus", "SISR_CORPUS_DIR not set");
        return;
    }
    int n = 0;
    walk(dir, &n);
    if (n == 0)
        SKIP("corpus", "no .bvh file under SISR_CORPUS_DIR");
}

int main(void)
{
    test_variants();
    test_skeletons();
    test_errors();
    test_random_tokens();
    test_format();
    test_corpus();
    return check_done();
}
