/*
 * process.c - what sisrz does with each operand: classify it (file, stdin, directory,
 * symbolic link, special file), pick the output, run the library, install the result, and
 * remove the input only when everything succeeded.
 */
#define _GNU_SOURCE /* fopencookie for the lossless byte comparison (glibc); POSIX otherwise */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "archive_cli.h"
#include "cli.h"
#include "fileio.h"
#include "list.h"
#include "msg.h"
#include "progress.h"
#include "suffix.h"

#define BVH_SUFFIX ".bvh"

/* ------------------------------------------------------------------ helpers */

static int is_regular_file(const sisrz_in *in) { return in->path && S_ISREG(in->st.st_mode); }

static int64_t stream_pos(FILE *f)
{
    off_t p = ftello(f);
    return p < 0 ? -1 : (int64_t)p;
}

/* "clip.bvh: 1449558 -> 23456 bytes (61.80:1), clip.sisr"; the ratio is always
 * original : compressed. */
static void report_sizes(const char *in_name, int64_t in_bytes, int64_t out_bytes,
                         const char *out_name, int compressing)
{
    int64_t orig = compressing ? in_bytes : out_bytes;
    int64_t comp = compressing ? out_bytes : in_bytes;

    progress_clear();
    if (in_bytes >= 0 && out_bytes >= 0 && comp > 0)
        fprintf(stderr, "%s: %lld -> %lld bytes (%.2f:1), %s\n", in_name, (long long)in_bytes,
                (long long)out_bytes, (double)orig / (double)comp, out_name);
    else if (in_bytes >= 0 && out_bytes >= 0)
        fprintf(stderr, "%s: %lld -> %lld bytes, %s\n", in_name, (long long)in_bytes,
                (long long)out_bytes, out_name);
    else if (in_bytes >= 0)
        fprintf(stderr, "%s: %lld bytes -> %s\n", in_name, (long long)in_bytes, out_name);
    else
        fprintf(stderr, "%s: done, %s\n", in_name, out_name);
}

/* Where the output goes.  Returns 1 for stdout, 0 with *final set (malloc'ed), -1 if the
 * operand is skipped (warning printed). */
static int choose_output(const cli_options *opt, const sisrz_in *in, char **final)
{
    int compressing = opt->mode == MODE_COMPRESS;

    *final = NULL;
    if (compressing && in->path && !opt->force && !opt->output && has_suffix(in->path, opt->suffix)) {
        msg_warning("%s: already has %s suffix -- unchanged", in->path, opt->suffix);
        return -1;
    }
    if (opt->to_stdout || (opt->output && strcmp(opt->output, "-") == 0))
        return 1;
    if (opt->output)
        *final = strdup(opt->output);
    else if (!in->path)
        return 1;
    else if (compressing)
        *final = compressed_name(in->path, opt->suffix);
    else if (!has_suffix(in->path, opt->suffix)) {
        msg_warning("%s: unknown suffix -- ignored", in->path);
        return -1;
    } else
        *final = decompressed_name(in->path, opt->suffix);
    if (!*final) {
        msg_error("%s: %s", in->name, strerror(ENOMEM));
        return -1;
    }
    return 0;
}

/* Create the output (temporary file or stdout).  0 or -1 (reported). */
static int open_output(const cli_options *opt, const sisrz_in *in, sisrz_out *out, char **final)
{
    int r = choose_output(opt, in, final);

    if (r < 0)
        return -1;
    if (r == 1) {
        out_open_stdout(out);
        return 0;
    }
    if (out_check(*final, in, opt->force) != 0 || out_open_file(out, *final) != 0) {
        free(*final);
        *final = NULL;
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ verification (--rm) */

#if defined(__GLIBC__)
/* A write-only stream that compares what is written with the original file. */
typedef struct {
    FILE *orig;
    int differs;
} cmp_cookie;

static ssize_t cmp_write(void *c, const char *buf, size_t size)
{
    cmp_cookie *ck = c;
    char tmp[8192];
    size_t done = 0;

    while (done < size) {
        size_t want = size - done < sizeof tmp ? size - done : sizeof tmp;
        if (fread(tmp, 1, want, ck->orig) != want || memcmp(tmp, buf + done, want) != 0) {
            ck->differs = 1;
            return 0; /* a write error: the decoder stops */
        }
        done += want;
    }
    return (ssize_t)size;
}
#endif

/* Decode the new file again (read_fd) and check its checksums; in lossless mode, also check
 * that it reproduces the input byte for byte.  0 or -1 (reported). */
static int verify_output(const cli_options *opt, const sisrz_out *out, sisrz_in *in)
{
    FILE *f = NULL, *cmp = NULL;
    sisr_dctx *dctx = NULL;
    int fd, rc, ret = -1;
#if defined(__GLIBC__)
    cmp_cookie ck = { in->fp, 0 };
    cookie_io_functions_t io = { NULL, cmp_write, NULL, NULL };
#endif

    fd = dup(out->read_fd);
    if (fd < 0 || lseek(fd, 0, SEEK_SET) != 0 || !(f = fdopen(fd, "rb"))) {
        msg_error("%s: cannot reopen for verification: %s", out->name, strerror(errno));
        if (fd >= 0)
            close(fd);
        return -1;
    }
    dctx = sisr_dctx_create();
    if (!dctx) {
        msg_error("%s: %s", out->name, sisr_error_name(SISR_E_NOMEM));
        goto done;
    }
    if (cli_apply_ddict(dctx, opt) != SISR_OK)
        goto done;
#if defined(__GLIBC__)
    if (opt->lossless && fseeko(in->fp, 0, SEEK_SET) == 0)
        cmp = fopencookie(&ck, "w", io);
#else
    (void)opt;
    (void)in;
#endif
    progress_start(out->name, 0);
    rc = sisr_decompress_stream(dctx, f, cmp);
    if (cmp && rc == SISR_OK && fflush(cmp) != 0)
        rc = SISR_E_IO;
    progress_end();
#if defined(__GLIBC__)
    if (cmp && (ck.differs || (rc == SISR_OK && fgetc(in->fp) != EOF))) {
        msg_error("%s: verification failed: the decoded file differs from %s -- %s kept",
                  out->name, in->name, in->name);
        goto done;
    }
#endif
    if (rc != SISR_OK) {
        msg_error("%s: verification failed: %s -- %s kept", out->name,
                  *sisr_dctx_message(dctx) ? sisr_dctx_message(dctx) : sisr_error_name(rc), in->name);
        goto done;
    }
    ret = 0;
done:
    if (cmp)
        fclose(cmp);
    sisr_dctx_free(dctx);
    fclose(f);
    return ret;
}

/* ------------------------------------------------------------------ operations */

/* After the library call of compress_one or decompress_one: on failure report it (a write
 * error of the output first: it is the cause) and discard the output, returning -1; else
 * measure the input and output sizes for -v. */
static int finish_run(sisrz_out *out, const sisrz_in *in, int rc, const char *libmsg,
                      int saved_errno, int64_t start, int has_final, int64_t *in_bytes,
                      int64_t *out_bytes)
{
    if (rc != SISR_OK || out_failed(out)) {
        if (out_failed(out))
            out_report_write_error(out, saved_errno);
        else
            msg_lib_error(in->name, rc, libmsg, saved_errno);
        out_abort(out);
        return -1;
    }
    *in_bytes = is_regular_file(in) ? (int64_t)in->st.st_size : (int64_t)progress_done();
    if (fflush(out->fp) == 0 && (*out_bytes = stream_pos(out->fp)) >= 0 && start >= 0)
        *out_bytes -= start;
    else if (!has_final)
        *out_bytes = -1;
    return 0;
}

static void compress_one(const cli_options *opt, sisrz_in *in)
{
    sisrz_out out;
    char *final = NULL;
    sisr_cctx *cctx = NULL;
    const char *which = NULL;
    int rc, saved_errno, verify;
    int64_t in_bytes, out_bytes = -1, start = -1;

    if (open_output(opt, in, &out, &final) != 0)
        return;
    cctx = sisr_cctx_create();
    if (!cctx) {
        msg_error("%s: %s", in->name, sisr_error_name(SISR_E_NOMEM));
        out_abort(&out);
        goto done;
    }
    rc = cli_apply_cparams(cctx, opt, &which);
    if (rc == SISR_OK && is_regular_file(in))
        rc = sisr_cctx_set_param(cctx, SISR_P_INPUT_SIZE, (double)in->st.st_size);
    if (rc != SISR_OK) {
        msg_error("%s: %s: %s", in->name, which ? which : "input size", sisr_error_name(rc));
        out_abort(&out);
        goto done;
    }
    sisr_cctx_set_callbacks(cctx, msg_lib_callback, progress_callback, (void *)in->name);
    if (!final)
        start = stream_pos(out.fp);
    progress_start(in->name, is_regular_file(in) ? (uint64_t)in->st.st_size : 0);
    errno = 0;
    rc = sisr_compress_stream(cctx, in->fp, in->name, out.fp);
    saved_errno = errno;
    progress_end();
    if (finish_run(&out, in, rc, sisr_cctx_message(cctx), saved_errno, start, final != NULL,
                   &in_bytes, &out_bytes) != 0)
        goto done;

    verify = opt->rm && final && in->path && !out.direct;
    if (out_close(&out, is_regular_file(in) ? &in->st : NULL, verify) != 0)
        goto done;
    if (verify && verify_output(opt, &out, in) != 0) {
        out_abort(&out);
        goto done;
    }
    if (out_commit(&out, opt->force) != 0)
        goto done;
    if (opt->verbose)
        report_sizes(in->name, in_bytes, out_bytes, final ? final : "(stdout)", 1);
    if (verify || (opt->rm && out.direct))
        remove_input(in, &out);
done:
    sisr_cctx_free(cctx);
    free(final);
}

static sisr_dctx *make_dctx(const cli_options *opt, const sisrz_in *in)
{
    sisr_dctx *dctx = sisr_dctx_create();
    int rc;

    if (!dctx) {
        msg_error("%s: %s", in->name, sisr_error_name(SISR_E_NOMEM));
        return NULL;
    }
    if (opt->have_memlimit && (rc = sisr_dctx_set_memlimit(dctx, opt->memlimit)) != SISR_OK) {
        msg_error("--memlimit: %s", sisr_error_name(rc));
        sisr_dctx_free(dctx);
        return NULL;
    }
    sisr_dctx_set_max_output(dctx, opt->max_output);
    if (cli_apply_ddict(dctx, opt) != SISR_OK) {
        sisr_dctx_free(dctx);
        return NULL;
    }
    sisr_dctx_set_callbacks(dctx, msg_lib_callback, progress_callback, (void *)in->name);
    return dctx;
}

static void decompress_one(const cli_options *opt, sisrz_in *in)
{
    sisrz_out out;
    char *final = NULL;
    sisr_dctx *dctx = NULL;
    int rc, saved_errno;
    int64_t in_bytes, out_bytes = -1, start = -1;

    if (open_output(opt, in, &out, &final) != 0)
        return;
    dctx = make_dctx(opt, in);
    if (!dctx) {
        out_abort(&out);
        goto done;
    }
    if (!final)
        start = stream_pos(out.fp);
    progress_start(in->name, is_regular_file(in) ? (uint64_t)in->st.st_size : 0);
    errno = 0;
    if (opt->have_frames)
        rc = sisr_decompress_range(dctx, in->fp, opt->frame_first, opt->frame_count, out.fp);
    else
        rc = sisr_decompress_stream(dctx, in->fp, out.fp);
    saved_errno = errno;
    progress_end();
    if (finish_run(&out, in, rc, sisr_dctx_message(dctx), saved_errno, start, final != NULL,
                   &in_bytes, &out_bytes) != 0)
        goto done;
    if (out_close(&out, is_regular_file(in) ? &in->st : NULL, 0) != 0)
        goto done;
    if (out_commit(&out, opt->force) != 0)
        goto done;
    if (opt->verbose)
        report_sizes(in->name, in_bytes, out_bytes, final ? final : "(stdout)", 0);
    if (opt->rm && final && in->path)
        remove_input(in, &out);
done:
    sisr_dctx_free(dctx);
    free(final);
}

static void test_one(const cli_options *opt, sisrz_in *in)
{
    sisr_dctx *dctx = make_dctx(opt, in);
    int rc;

    if (!dctx)
        return;
    progress_start(in->name, is_regular_file(in) ? (uint64_t)in->st.st_size : 0);
    errno = 0;
    rc = sisr_decompress_stream(dctx, in->fp, NULL);
    progress_end();
    if (rc != SISR_OK)
        msg_lib_error(in->name, rc, sisr_dctx_message(dctx), errno);
    else if (opt->verbose)
        fprintf(stderr, "%s: OK\n", in->name);
    sisr_dctx_free(dctx);
}

static void dispatch(const cli_options *opt, sisrz_in *in)
{
    if (opt->mode != MODE_COMPRESS && opt->mode != MODE_TRAIN && archive_handle(opt, in))
        return; /* an archive (or --clip): archive_get.c did it all */
    switch (opt->mode) {
    case MODE_COMPRESS: compress_one(opt, in); break;
    case MODE_DECOMPRESS: decompress_one(opt, in); break;
    case MODE_TEST: test_one(opt, in); break;
    case MODE_LIST: list_file(opt, in); break;
    case MODE_TRAIN: break; /* train.c takes the operands itself */
    }
}

/* ------------------------------------------------------------------ operands */

static void process_path(const cli_options *opt, const char *path, int from_walk);

/* process_collect: while set, files are handed to the collector instead of processed. */
static collect_fn collector;
static void *collector_ctx;

/* -r: every *.bvh (compression) or *SUFFIX (otherwise) below DIR, in name order.  Symbolic
 * links met in the tree are never followed into directories (no loops). */
static void walk_dir(const cli_options *opt, const char *dir)
{
    struct dirent **list = NULL;
    int n, i;
    size_t dlen = strlen(dir);
    int sep = dlen > 0 && dir[dlen - 1] != '/';

    n = scandir(dir, &list, NULL, alphasort);
    if (n < 0) {
        msg_error("%s: %s", dir, strerror(errno));
        return;
    }
    for (i = 0; i < n; i++) {
        const char *name = list[i]->d_name;
        char *child;
        struct stat st;

        if (strcmp(name, ".") == 0 || strcmp(name, "..") == 0) {
            free(list[i]);
            continue;
        }
        child = malloc(dlen + 1 + strlen(name) + 1);
        if (!child) {
            msg_error("%s: %s", dir, strerror(ENOMEM));
            free(list[i]);
            continue;
        }
        sprintf(child, "%s%s%s", dir, sep ? "/" : "", name);
        if (lstat(child, &st) == 0 && S_ISDIR(st.st_mode))
            walk_dir(opt, child);
        else if (has_suffix(name, opt->mode == MODE_COMPRESS ? BVH_SUFFIX : opt->suffix))
            process_path(opt, child, 1);
        free(child);
        free(list[i]);
    }
    free(list);
}

static void process_path(const cli_options *opt, const char *path, int from_walk)
{
    struct stat st;
    sisrz_in in;
    int follow = 0;

    if (lstat(path, &st) != 0) {
        msg_error("%s: %s", path, strerror(errno));
        return;
    }
    if (S_ISLNK(st.st_mode)) {
        if (!opt->force) {
            msg_error("%s: is a symbolic link -- ignored", path);
            return;
        }
        if (stat(path, &st) != 0) {
            msg_error("%s: %s", path, strerror(errno));
            return;
        }
        follow = 1;
    }
    if (S_ISDIR(st.st_mode)) {
        if (opt->recursive && !(follow && from_walk))
            walk_dir(opt, path);
        else
            msg_warning("%s: is a directory -- ignored", path);
        return;
    }
    if (!S_ISREG(st.st_mode) && !opt->force && !opt->to_stdout && opt->mode != MODE_TEST &&
        opt->mode != MODE_LIST) {
        msg_warning("%s: is not a regular file -- ignored", path);
        return;
    }
    if (collector) {
        if (!S_ISREG(st.st_mode)) {
            msg_error("%s: is not a regular file -- an archive stores regular files", path);
            return;
        }
        collector(collector_ctx, path, &st, follow);
        return;
    }
    if (in_open(&in, path, &st, follow) != 0)
        return;
    dispatch(opt, &in);
    in_close(&in);
}

void process_collect(const cli_options *opt, const char *path, collect_fn fn, void *ctx)
{
    collector = fn;
    collector_ctx = ctx;
    process_path(opt, path, 0);
    collector = NULL;
    collector_ctx = NULL;
}

void process_operand(const cli_options *opt, const char *path)
{
    sisrz_in in;

    if (strcmp(path, "-") != 0) {
        process_path(opt, path, 0);
        return;
    }
    if (opt->mode != MODE_COMPRESS && is_tty(STDIN_FILENO) && !opt->force) {
        msg_error("compressed data not read from a terminal. Use -f to force decompression.");
        return;
    }
    in_open_stdin(&in);
    dispatch(opt, &in);
    in_close(&in);
}
