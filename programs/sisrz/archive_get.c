/*
 * archive_get.c - the clips of an archive: restore them all under a folder (-C DIR), one
 * with --clip (and a frame range with --frames), test them (-t), list them (-l).
 *
 * Restoring never writes outside the folder: a clip's path is checked again here (relative,
 * no "." or ".." component; the library refuses such an index anyway), and every folder on
 * the way must be a real folder, not a symbolic link, so a link planted in the destination
 * cannot lead a clip elsewhere.  Each clip is written like any output (temporary, then its
 * name; an existing file only with -f); a clip that fails leaves nothing and the others go
 * on.  With -T N the clips are decoded by N threads, written in order.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "archive_cli.h"
#include "list.h"
#include "msg.h"
#include "parallel.h"
#include "progress.h"

/* Clips larger than this are decoded straight to their file rather than in a worker's memory. */
#define MAX_IN_MEMORY ((uint64_t)64 << 20)

static sisr_dctx *new_dctx(const cli_options *opt)
{
    sisr_dctx *d = sisr_dctx_create();
    if (!d) return NULL;
    if (opt->have_memlimit) sisr_dctx_set_memlimit(d, opt->memlimit);
    sisr_dctx_set_max_output(d, opt->max_output);
    if (cli_apply_ddict(d, opt) != SISR_OK) {
        sisr_dctx_free(d);
        return NULL;
    }
    return d;
}

/* A clip path that stays inside the destination. */
static int safe_path(const char *name)
{
    if (!*name || name[0] == '/') return 0;
    for (const char *p = name; *p;) {
        const char *e = strchr(p, '/');
        size_t l = e ? (size_t)(e - p) : strlen(p);
        if (l == 0 || (l == 1 && p[0] == '.') || (l == 2 && p[0] == '.' && p[1] == '.')) return 0;
        if (memchr(p, '\\', l)) return 0;
        p += l + (e ? 1 : 0);
    }
    return 1;
}

/* DIR/NAME, with the folders of NAME created (each one checked: a real folder). */
static char *prepare_path(const char *dir, const char *name, const char *archive)
{
    if (!safe_path(name)) {
        msg_error("%s: %s: refusing a path that leaves the destination folder", archive, name);
        return NULL;
    }
    size_t dl = strlen(dir), nl = strlen(name);
    char *path = malloc(dl + 1 + nl + 1);
    if (!path) {
        msg_error("%s: %s", archive, strerror(ENOMEM));
        return NULL;
    }
    sprintf(path, "%s/%s", dir, name);
    for (char *p = path + dl + 1; (p = strchr(p, '/')) != NULL; p++) {
        *p = 0;
        struct stat st;
        if (lstat(path, &st) != 0) {
            if (errno != ENOENT || (mkdir(path, 0777) != 0 && errno != EEXIST)) {
                msg_error("%s: %s", path, strerror(errno));
                free(path);
                return NULL;
            }
        } else if (!S_ISDIR(st.st_mode)) {
            msg_error("%s: %s: not a folder (a symbolic link or a file is in the way) -- clip "
                      "not restored", archive, path);
            free(path);
            return NULL;
        }
        *p = '/';
    }
    return path;
}

/* Writes a decoded clip (in memory, or decoded now when data is NULL) to its file: its path
 * under the destination, or `as` (-o FILE with --clip). */
static void write_clip(const cli_options *opt, const char *archive, sisr_archive *a, sisr_dctx *d,
                       size_t i, const char *data, size_t len, const char *as)
{
    sisr_clip_entry e;
    sisr_archive_entry(a, i, &e);
    char *path = as ? strdup(as) : prepare_path(opt->dir ? opt->dir : ".", e.name, archive);
    if (!path) return;
    sisrz_out out;
    if (out_check(path, NULL, opt->force) != 0 || out_open_file(&out, path) != 0) {
        free(path);
        return;
    }
    int rc = SISR_OK;
    errno = 0;
    if (data) {
        if (fwrite(data, 1, len, out.fp) != len) rc = SISR_E_IO;
    } else {
        rc = opt->have_frames ? sisr_archive_decode_range(a, i, opt->frame_first, opt->frame_count, out.fp)
                              : sisr_archive_decode(a, i, out.fp);
    }
    int saved = errno;
    if (rc != SISR_OK || out_failed(&out)) {
        if (out_failed(&out) || (data && rc == SISR_E_IO)) out_report_write_error(&out, saved);
        else {
            char where[4200];
            snprintf(where, sizeof where, "%s: %s", archive, e.name);
            msg_lib_error(where, rc, sisr_dctx_message(d), saved);
        }
        out_abort(&out);
        free(path);
        return;
    }
    if (out_close(&out, NULL, 0) == 0 && out_commit(&out, opt->force) == 0 && opt->verbose) {
        progress_clear();
        fprintf(stderr, "%s: %s -> %s\n", archive, e.name, path);
    }
    free(path);
}

/* -C DIR: made if missing (its parent must exist), like zstd --output-dir-flat.  0 or -1. */
static int make_dest(const cli_options *opt)
{
    if (opt->dir && mkdir(opt->dir, 0777) != 0 && errno != EEXIST) {
        msg_error("%s: %s", opt->dir, strerror(errno));
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ all clips, -T threads */

typedef struct {
    const cli_options *opt;
    const char *archive, *path; /* path: to reopen the archive in each worker */
    sisr_archive *a;            /* the calling thread's handle */
    sisr_dctx *d;
    int test;
    int failed;
} all_ctx;

typedef struct {
    char *data;
    size_t len;
    int rc, direct;
    char msg[1024];
} decoded_clip;

/* A worker: its own FILE, dctx and archive handle, opened for each clip (cheap: the index). */
static void *decode_clip(void *vctx, size_t i)
{
    all_ctx *c = vctx;
    decoded_clip *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    sisr_clip_entry e;
    sisr_archive_entry(c->a, i, &e);
    if (!c->test && e.output_size > MAX_IN_MEMORY) {
        r->direct = 1; /* written by the calling thread, straight to the file */
        return r;
    }
    FILE *f = fopen(c->path, "rb");
    cli_options one = *c->opt; /* a clip per thread: its blocks one by one */
    one.threads = 1;
    sisr_dctx *d = f ? new_dctx(&one) : NULL;
    sisr_archive *a = NULL;
    r->rc = !f ? SISR_E_IO : !d ? SISR_E_NOMEM : sisr_archive_open(d, f, &a);
    FILE *mem = NULL;
    if (r->rc == SISR_OK && !c->test) {
        mem = open_memstream(&r->data, &r->len);
        if (!mem) r->rc = SISR_E_NOMEM;
    }
    if (r->rc == SISR_OK) r->rc = sisr_archive_decode(a, i, mem);
    if (mem && fclose(mem) != 0 && r->rc == SISR_OK) r->rc = SISR_E_NOMEM;
    snprintf(r->msg, sizeof r->msg, "%s", d ? sisr_dctx_message(d) : "");
    sisr_archive_close(a);
    sisr_dctx_free(d);
    if (f) fclose(f);
    return r;
}

static int take_decoded(void *vctx, size_t i, void *res, int stopping)
{
    all_ctx *c = vctx;
    decoded_clip *r = res;
    (void)stopping;
    sisr_clip_entry e;
    sisr_archive_entry(c->a, i, &e);
    char where[4200];
    snprintf(where, sizeof where, "%s: %s", c->archive, e.name);
    if (!r) {
        msg_error("%s: %s", where, strerror(ENOMEM));
        c->failed = 1;
    } else if (r->direct) {
        int before = msg_status();
        write_clip(c->opt, c->archive, c->a, c->d, i, NULL, 0, NULL);
        if (msg_status() == EXIT_ERROR && before != EXIT_ERROR) c->failed = 1;
    } else if (r->rc != SISR_OK) {
        msg_lib_error(where, r->rc, r->msg, 0);
        c->failed = 1;
    } else if (c->test) {
        if (c->opt->verbose) fprintf(stderr, "%s: OK\n", where);
    } else {
        int before = msg_status();
        write_clip(c->opt, c->archive, c->a, c->d, i, r->data ? r->data : "", r->len, NULL);
        if (msg_status() == EXIT_ERROR && before != EXIT_ERROR) c->failed = 1;
    }
    if (r) free(r->data);
    free(r);
    progress_callback(NULL, i + 1, sisr_archive_clips(c->a));
    return 0; /* one bad clip does not stop the others */
}

static void all_clips(const cli_options *opt, sisrz_in *in, sisr_archive *a, sisr_dctx *d, int test)
{
    if (!test && make_dest(opt) != 0) return;
    all_ctx c = {opt, in->name, in->path, a, d, test, 0};
    int threads = opt->threads == 0 ? par_cores() : opt->threads;
    if (!in->path) threads = 1; /* stdin redirected from a file: one handle only */
    size_t n = sisr_archive_clips(a);
    progress_start(in->name, n);
    if (threads <= 1) {
        /* one thread: the calling thread's handle, no reopening */
        for (size_t i = 0; i < n; i++) {
            sisr_clip_entry e;
            sisr_archive_entry(a, i, &e);
            char where[4200];
            snprintf(where, sizeof where, "%s: %s", in->name, e.name);
            if (test) {
                int rc = sisr_archive_decode(a, i, NULL);
                if (rc != SISR_OK) {
                    msg_lib_error(where, rc, sisr_dctx_message(d), 0);
                    c.failed = 1;
                } else if (opt->verbose) {
                    progress_clear();
                    fprintf(stderr, "%s: OK\n", where);
                }
            } else {
                int before = msg_status();
                write_clip(opt, in->name, a, d, i, NULL, 0, NULL);
                if (msg_status() == EXIT_ERROR && before != EXIT_ERROR) c.failed = 1;
            }
            progress_callback(NULL, i + 1, n);
        }
    } else if (par_run(n, threads, 2 * (size_t)threads, decode_clip, take_decoded, &c) != 0) {
        msg_error("cannot start %d threads", threads);
        c.failed = 1;
    }
    progress_end();
    if (!c.failed && opt->verbose)
        fprintf(stderr, "%s: %zu clip%s %s\n", in->name, n, n == 1 ? "" : "s", test ? "OK" : "restored");
    if (!c.failed && !test && opt->rm && in->path) remove_input(in, NULL);
}

/* ------------------------------------------------------------------ one clip */

static void one_clip(const cli_options *opt, sisrz_in *in, sisr_archive *a, sisr_dctx *d)
{
    long i = sisr_archive_find(a, opt->clip);
    if (i < 0) {
        msg_error("%s: no clip named '%s' (unsisrz -l lists them)", in->name, opt->clip);
        return;
    }
    if (opt->mode == MODE_TEST) {
        int rc = sisr_archive_decode(a, (size_t)i, NULL);
        if (rc != SISR_OK) msg_lib_error(in->name, rc, sisr_dctx_message(d), 0);
        else if (opt->verbose) fprintf(stderr, "%s: %s: OK\n", in->name, opt->clip);
        return;
    }
    if (!opt->to_stdout && !(opt->output && strcmp(opt->output, "-") == 0)) {
        if (!opt->output && make_dest(opt) != 0) return;
        write_clip(opt, in->name, a, d, (size_t)i, NULL, 0, opt->output);
        return;
    }
    errno = 0;
    int rc = opt->have_frames
                 ? sisr_archive_decode_range(a, (size_t)i, opt->frame_first, opt->frame_count, stdout)
                 : sisr_archive_decode(a, (size_t)i, stdout);
    if (rc != SISR_OK) {
        if (ferror(stdout)) msg_error("(stdout): write error: %s", strerror(errno));
        else msg_lib_error(in->name, rc, sisr_dctx_message(d), errno);
    }
}

int archive_handle(const cli_options *opt, sisrz_in *in)
{
    struct stat st;
    if (fstat(fileno(in->fp), &st) != 0 || !S_ISREG(st.st_mode)) {
        if (opt->clip) {
            msg_error("%s: --clip needs a seekable input (a file, not a pipe)", in->name);
            return 1;
        }
        return 0; /* a pipe: the plain decoder (which names an archive if it meets one) */
    }
    sisr_dctx *d = new_dctx(opt);
    if (!d) {
        msg_error("%s: %s", in->name, sisr_error_name(SISR_E_NOMEM));
        return 1;
    }
    sisr_dctx_set_callbacks(d, msg_lib_callback, NULL, (void *)in->name); /* range warnings */
    sisr_archive *a = NULL;
    int rc = sisr_archive_open(d, in->fp, &a);
    if (rc != SISR_OK || (!sisr_archive_indexed(a) && !opt->clip)) {
        /* a plain file, or damage: the plain path reports it in its usual words */
        sisr_archive_close(a);
        sisr_dctx_free(d);
        if (fseeko(in->fp, 0, SEEK_SET) != 0) {
            msg_error("%s: %s", in->name, strerror(errno));
            return 1;
        }
        return 0;
    }
    if (opt->clip) one_clip(opt, in, a, d);
    else if (opt->mode == MODE_LIST) list_archive(opt, in->name, d, a);
    else if (opt->mode == MODE_TEST) all_clips(opt, in, a, d, 1);
    else if (opt->to_stdout || (opt->output && strcmp(opt->output, "-") == 0)) {
        if (sisr_archive_clips(a) == 1) {
            errno = 0;
            rc = opt->have_frames ? sisr_archive_decode_range(a, 0, opt->frame_first, opt->frame_count, stdout)
                                  : sisr_archive_decode(a, 0, stdout);
            if (rc != SISR_OK) msg_lib_error(in->name, rc, sisr_dctx_message(d), errno);
        } else {
            msg_error("%s: an archive of %zu clips: name one with --clip to write it to standard "
                      "output, or restore them all without -c", in->name, sisr_archive_clips(a));
        }
    } else if (opt->output) {
        msg_error("%s: an archive of %zu clips: -o names one file; use --clip PATH -o FILE, or "
                  "-C DIR to restore them all", in->name, sisr_archive_clips(a));
    } else {
        all_clips(opt, in, a, d, 0);
    }
    sisr_archive_close(a);
    sisr_dctx_free(d);
    return 1;
}
