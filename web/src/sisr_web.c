/*
 * sisr_web.c - the WebAssembly face of the decoder (make web): what web/sisr.js calls.
 *
 * JS copies a .sisr file into wasm memory (sw_alloc) and opens it (sw_open: the bytes as a
 * FILE through fmemopen, then sisr_archive_open, so archives and one-clip files alike); the
 * rest are thin calls of include/sisr.h on that handle.  Strings going back to JS are
 * NUL-terminated UTF-8 in wasm memory: the clip names, the skeleton and the clip's header as
 * JSON (made here: they are small, and JSON is what JS reads natively).  Errors: every
 * function that can fail returns the sisr_error code (negative) and leaves the library's
 * message in sw_message.
 */
#define _POSIX_C_SOURCE 200809L /* fmemopen, open_memstream */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"

#define EXPORT(name) __attribute__((export_name(#name)))

typedef struct {
    FILE *f;
    sisr_dctx *d;
    sisr_archive *a;
    char message[512];
} sw_file;

typedef struct {
    char *p;
    size_t n, cap;
} sbuf;

/* WASI has no tmpfile(); the decoder spools to one only when it reads a pipe without an
 * index or an exact frame count, and here it always reads memory (seekable): the build
 * renames its calls to this, which fails as an out-of-files would (web/build.sh). */
FILE *sisr_web_no_tmpfile(void) { return NULL; }

EXPORT(sw_alloc) void *sw_alloc(size_t n) { return n > SIZE_MAX / 2 ? NULL : malloc(n ? n : 1); }

/* JS passes frame numbers as doubles (its numbers): a whole number in 0..2^53, or an error
 * (the cast of a negative, NaN or huge double to an integer is undefined). */
static int frame_number(double x, uint64_t *out)
{
    if (!(x >= 0 && x <= 9007199254740992.0) || x != (double)(uint64_t)x) return SISR_E_PARAM;
    *out = (uint64_t)x;
    return SISR_OK;
}
EXPORT(sw_free) void sw_free(void *p) { free(p); }
EXPORT(sw_version) const char *sw_version(void) { return sisr_version_string(); }
EXPORT(sw_error_name) const char *sw_error_name(int code) { return sisr_error_name(code); }

static void set_message(sw_file *h, const char *m)
{
    snprintf(h->message, sizeof h->message, "%s", m && *m ? m : "");
}

/* Opens bytes[0..n) (which must stay allocated while the handle is open).  Returns the handle
 * or NULL; *rc the error code, and sw_open_message the detail of a failed open. */
static char open_message[512];
EXPORT(sw_open_message) const char *sw_open_message(void) { return open_message; }

EXPORT(sw_open) sw_file *sw_open(const void *bytes, size_t n, int *rc)
{
    open_message[0] = 0;
    sw_file *h = calloc(1, sizeof *h);
    if (!h) {
        *rc = SISR_E_NOMEM;
        return NULL;
    }
    h->d = sisr_dctx_create();
    h->f = n ? fmemopen((void *)bytes, n, "rb") : NULL;
    if (!h->d || (n && !h->f)) {
        *rc = SISR_E_NOMEM;
    } else if (!n) {
        *rc = SISR_E_TRUNCATED;
        snprintf(open_message, sizeof open_message, "an empty file");
    } else {
        *rc = sisr_archive_open(h->d, h->f, &h->a);
        if (*rc) snprintf(open_message, sizeof open_message, "%s", sisr_dctx_message(h->d));
    }
    if (*rc) {
        if (h->f) fclose(h->f);
        sisr_dctx_free(h->d);
        free(h);
        return NULL;
    }
    return h;
}

EXPORT(sw_close) void sw_close(sw_file *h)
{
    if (!h) return;
    sisr_archive_close(h->a);
    fclose(h->f);
    sisr_dctx_free(h->d);
    free(h);
}

EXPORT(sw_message) const char *sw_message(sw_file *h) { return h->message; }
EXPORT(sw_clips) size_t sw_clips(sw_file *h) { return sisr_archive_clips(h->a); }
EXPORT(sw_indexed) int sw_indexed(sw_file *h) { return sisr_archive_indexed(h->a); }

EXPORT(sw_find) long sw_find(sw_file *h, const char *name) { return sisr_archive_find(h->a, name); }

/* ---- JSON, for the listing, the clip's header and the skeleton */

static void put(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int k = vsnprintf(b->p ? b->p + b->n : NULL, b->p ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) return;
        if (b->p && b->n + (size_t)k < b->cap) {
            b->n += (size_t)k;
            return;
        }
        size_t cap = (b->cap ? b->cap * 2 : 4096) + (size_t)k;
        char *p = realloc(b->p, cap);
        if (!p) return;
        b->p = p;
        b->cap = cap;
    }
}

static void put_string(sbuf *b, const char *s)
{
    put(b, "\"");
    for (const unsigned char *c = (const unsigned char *)(s ? s : ""); *c; c++) {
        if (*c == '"' || *c == '\\') put(b, "\\%c", *c);
        else if (*c < 0x20) put(b, "\\u%04x", *c);
        else put(b, "%c", *c);
    }
    put(b, "\"");
}

/* The clips of the file: [{"name", "frames", "channels", "frameTime", "originalSize",
 * "compressedSize", "outputSize"}, ...]. */
EXPORT(sw_list_json) char *sw_list_json(sw_file *h)
{
    sbuf b = {0};
    put(&b, "[");
    for (size_t i = 0; i < sisr_archive_clips(h->a); i++) {
        sisr_clip_entry e;
        sisr_archive_entry(h->a, i, &e);
        put(&b, i ? ",{\"name\":" : "{\"name\":");
        put_string(&b, e.name);
        put(&b, ",\"frames\":%llu,\"channels\":%u,\"frameTime\":%.17g,\"originalSize\":%llu,"
                "\"compressedSize\":%llu,\"outputSize\":%llu}",
            (unsigned long long)e.frames, e.channels, e.frame_time,
            (unsigned long long)e.original_size, (unsigned long long)e.compressed_size,
            (unsigned long long)e.output_size);
    }
    put(&b, "]");
    return b.p;
}

/* Clip i's header as -lv shows it, or NULL (sw_message). */
EXPORT(sw_info_json) char *sw_info_json(sw_file *h, size_t i, int *rc)
{
    sisr_info in;
    *rc = sisr_archive_info(h->a, i, &in);
    if (*rc) {
        set_message(h, sisr_dctx_message(h->d));
        return NULL;
    }
    sbuf b = {0};
    put(&b, "{\"frames\":%llu,\"joints\":%u,\"endSites\":%u,\"channels\":%u,\"frameTime\":%.17g,",
        (unsigned long long)in.frames, in.joints, in.end_sites, in.channels, in.frame_time);
    put(&b, "\"originalSize\":%llu,\"compressedSize\":%llu,\"outputSize\":%llu,\"lossless\":%s,",
        (unsigned long long)in.original_size, (unsigned long long)in.compressed_size,
        (unsigned long long)in.output_size, in.lossless ? "true" : "false");
    put(&b, "\"maxError\":%.17g,\"maxPosError\":%.17g,\"maxFkError\":%.17g,\"cmPerUnit\":%.17g,"
            "\"meanError\":%.17g,\"blocks\":%u,\"playback\":%s,\"originalName\":",
        in.max_error, in.max_pos_error, in.max_fk_error, in.cm_per_unit, in.mean_error, in.blocks,
        in.playback ? "true" : "false");
    put_string(&b, in.original_name);
    put(&b, "}");
    return b.p;
}

/* Frames [first, first + count) of clip i, count x channels floats, into out. */
EXPORT(sw_decode_frames) int sw_decode_frames(sw_file *h, size_t i, double first, double count, float *out)
{
    uint64_t f, n;
    if (frame_number(first, &f) || frame_number(count, &n)) {
        set_message(h, "a frame number that is not a whole number from 0");
        return SISR_E_PARAM;
    }
    int rc = sisr_archive_decode_frames(h->a, i, f, n, out);
    if (rc) set_message(h, sisr_dctx_message(h->d));
    return rc;
}

/* ---- players: the skeleton, and the engine layouts */

EXPORT(sw_player_open) sisr_player *sw_player_open(sw_file *h, size_t i, int *rc)
{
    sisr_player *p = NULL;
    *rc = sisr_player_open(&p, h->a, i);
    if (*rc) set_message(h, sisr_dctx_message(h->d));
    return p;
}

EXPORT(sw_player_free) void sw_player_free(sisr_player *p) { sisr_player_free(p); }
EXPORT(sw_player_message) const char *sw_player_message(sisr_player *p) { return sisr_player_message(p); }
EXPORT(sw_player_layout_size) size_t sw_player_layout_size(sisr_player *p, int layout)
{
    return sisr_player_layout_size(p, layout);
}
EXPORT(sw_player_frames_into) int sw_player_frames_into(sisr_player *p, double first, double count,
                                                       int layout, float *out)
{
    uint64_t f, n;
    if (frame_number(first, &f) || frame_number(count, &n)) return SISR_E_PARAM;
    return sisr_player_frames_into(p, f, n, layout, out);
}
EXPORT(sw_player_sample) int sw_player_sample(sisr_player *p, double t, int layout, float *out)
{
    return sisr_player_sample(p, t, layout, out);
}

/* {"frameTime", "channels", "nodes": [{"name", "parent", "endSite", "offset": [x, y, z],
 * "channels": ["Xposition", ...], "firstChannel"}, ...]} */
EXPORT(sw_skeleton_json) char *sw_skeleton_json(sisr_player *p)
{
    static const char *const CH[6] = {"Xposition", "Yposition", "Zposition",
                                      "Xrotation", "Yrotation", "Zrotation"};
    const sisr_skeleton *s = sisr_player_skeleton(p);
    sbuf b = {0};
    put(&b, "{\"frameTime\":%.17g,\"channels\":%d,\"nodes\":[", s->frame_time, s->nchannels);
    for (int i = 0; i < s->nnodes; i++) {
        const sisr_joint *n = &s->nodes[i];
        put(&b, i ? ",{\"name\":" : "{\"name\":");
        put_string(&b, n->name);
        put(&b, ",\"parent\":%d,\"endSite\":%s,\"offset\":[%.17g,%.17g,%.17g],\"firstChannel\":%d,"
                "\"channels\":[",
            n->parent, n->is_end_site ? "true" : "false", n->offset[0], n->offset[1], n->offset[2],
            n->first_channel);
        for (int c = 0; c < n->nch; c++) put(&b, c ? ",\"%s\"" : "\"%s\"", CH[n->ch[c]]);
        put(&b, "]}");
    }
    put(&b, "]}");
    return b.p;
}

/* Clip i (or frames [first, first + count) of it, count 0: to the end) as the BVH text
 * unsisrz writes; *len its length.  NULL on error. */
EXPORT(sw_decode_text) char *sw_decode_text(sw_file *h, size_t i, double first, double count,
                                            size_t *len, int *rc)
{
    char *p = NULL;
    size_t n = 0;
    uint64_t f, c;
    if (frame_number(first, &f) || frame_number(count, &c)) {
        set_message(h, "a frame number that is not a whole number from 0");
        *rc = SISR_E_PARAM;
        return NULL;
    }
    FILE *m = open_memstream(&p, &n);
    if (!m) {
        *rc = SISR_E_NOMEM;
        return NULL;
    }
    if (f == 0 && c == 0) *rc = sisr_archive_decode(h->a, i, m);
    else *rc = sisr_archive_decode_range(h->a, i, f, c, m);
    if (fclose(m) != 0 && *rc == 0) *rc = SISR_E_NOMEM;
    if (*rc) {
        set_message(h, sisr_dctx_message(h->d));
        free(p);
        return NULL;
    }
    *len = n;
    return p;
}
