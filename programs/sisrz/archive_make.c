/*
 * archive_make.c - sisrz -o NAME.sisr with several inputs or -r, and --append: one archive of
 * many clips (SPEC.md 14).
 *
 *   1. The operands are walked as for any compression (-r, symbolic links, special files)
 *      and each clip gets its path in the archive: the path as given, with leading "/" and
 *      "../" removed (as tar does, with a warning) and "." components dropped.
 *   2. With --train, a dictionary is learned from (a sample of) the clips and embedded.
 *   3. The clips are coded by -T threads, each into a one-clip image in memory, and stored
 *      in operand order by one writer: the archive is the same bytes for any -T.
 *   4. The archive goes to a temporary and gets its final name only when complete; any error
 *      in any clip abandons it (exit 1, nothing written).  Inputs are never removed.
 * --append copies the clips of the existing archive byte for byte and adds the new ones.
 */
#define _GNU_SOURCE /* open_memstream is POSIX 2008; O_NOFOLLOW */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "archive_cli.h"
#include "fileio.h"
#include "msg.h"
#include "parallel.h"
#include "progress.h"

/* Clips a --train on an archive learns from at most (evenly spaced, so deterministic); each
 * gives at most the library's max_samples normalised samples per joint. */
#define TRAIN_MAX_CLIPS 64

typedef struct {
    char *path, *name;
    struct stat st;
    int follow;
} member;

typedef struct {
    member *m;
    size_t n, cap;
    int failed;        /* a member could not be added: the archive is not written */
    int warned_strip;
} member_list;

/* Why PATH cannot be a clip path of SPEC.md 14.1 (which a decoder enforces so that no
 * archive can name a file outside its destination), or NULL when it can. */
static const char *unstorable(const char *name)
{
    if (strlen(name) > 4096) return "the path is longer than 4096 bytes";
    for (const unsigned char *p = (const unsigned char *)name; *p; p++) {
        if (*p == '\\') return "a clip path cannot hold a backslash (it is a separator elsewhere)";
        if (*p < 0x20 || *p == 0x7F) return "a clip path cannot hold control characters";
    }
    return NULL;
}

/* The path of a file in the archive, or NULL (error printed) when it cannot have one. */
static char *member_name(member_list *L, const char *path)
{
    size_t n = strlen(path);
    char *out = malloc(n + 1);
    if (!out) {
        msg_error("%s: %s", path, strerror(ENOMEM));
        return NULL;
    }
    size_t o = 0, i = 0;
    int stripped = path[0] == '/', normal = 0;
    while (i < n) {
        while (i < n && path[i] == '/') i++;
        size_t s = i;
        while (i < n && path[i] != '/') i++;
        size_t cl = i - s;
        if (cl == 0 || (cl == 1 && path[s] == '.')) continue;
        if (cl == 2 && path[s] == '.' && path[s + 1] == '.') {
            if (normal) {
                msg_error("%s: a path with '..' inside cannot be stored in an archive", path);
                free(out);
                return NULL;
            }
            stripped = 1; /* leading "../" */
            continue;
        }
        if (o) out[o++] = '/';
        memcpy(out + o, path + s, cl);
        o += cl;
        normal = 1;
    }
    out[o] = 0;
    if (o == 0) {
        msg_error("%s: no file name to store in the archive", path);
        free(out);
        return NULL;
    }
    if (stripped && !L->warned_strip) {
        msg_warning("removing leading '/' and '../' from clip paths");
        L->warned_strip = 1;
    }
    return out;
}

static void collect(void *ctx, const char *path, const struct stat *st, int follow)
{
    member_list *L = ctx;
    char *name = member_name(L, path);
    if (!name) {
        L->failed = 1;
        return;
    }
    const char *why = unstorable(name);
    if (why) { /* one odd name must not sink a whole tree: the others are stored (exit 2) */
        msg_warning("%s: %s -- skipped, not in the archive (rename it to store it)", path, why);
        free(name);
        return;
    }
    if (L->n == L->cap) {
        size_t cap = L->cap ? 2 * L->cap : 64;
        member *nm = realloc(L->m, cap * sizeof *nm);
        if (!nm) {
            msg_error("%s: %s", path, strerror(ENOMEM));
            free(name);
            L->failed = 1;
            return;
        }
        L->m = nm;
        L->cap = cap;
    }
    member *m = &L->m[L->n++];
    m->path = strdup(path);
    m->name = name;
    m->st = *st;
    m->follow = follow;
    if (!m->path) {
        msg_error("%s: %s", path, strerror(ENOMEM));
        L->failed = 1;
    }
}

/* ------------------------------------------------------------------ coding in workers */

typedef struct {
    unsigned char *img;
    size_t len;
    int rc;
    int open_failed;   /* err is a whole message (the path and the system's reason) */
    char err[1024];
    char *notes;       /* the library's messages: "L text\n" lines, replayed in order */
    size_t notes_len;
    FILE *notes_fp;
} coded_clip;

typedef struct {
    const cli_options *opt;
    member_list *L;
    sisr_archive_writer *w;
    const char *out_name;
    uint64_t in_total, in_done;
    int failed;        /* a clip could not be stored: the archive is abandoned */
} make_ctx;

static void note(void *opaque, int level, const char *text)
{
    coded_clip *r = opaque;
    if (r->notes_fp) fprintf(r->notes_fp, "%d %s\n", level, text);
}

/* Opens the member checked by the walk: the same file (device and inode), no link followed
 * unless the walk allowed it. */
static FILE *open_member(const member *m, char *err, size_t errlen)
{
    int fd = open(m->path, O_RDONLY | (m->follow ? 0 : O_NOFOLLOW));
    struct stat st;
    if (fd < 0) {
        snprintf(err, errlen, "%s: %s", m->path, strerror(errno));
        return NULL;
    }
    if (fstat(fd, &st) != 0 || st.st_dev != m->st.st_dev || st.st_ino != m->st.st_ino) {
        snprintf(err, errlen, "%s: the file changed while being read", m->path);
        close(fd);
        return NULL;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: %s", m->path, strerror(errno));
        close(fd);
    }
    return f;
}

static void *code_clip(void *vctx, size_t i)
{
    make_ctx *c = vctx;
    const member *m = &c->L->m[i];
    coded_clip *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->rc = SISR_E_NOMEM;
    r->notes_fp = open_memstream(&r->notes, &r->notes_len);
    FILE *in = open_member(m, r->err, sizeof r->err);
    if (!in) {
        r->rc = SISR_E_IO;
        r->open_failed = 1;
        if (r->notes_fp) fclose(r->notes_fp);
        r->notes_fp = NULL;
        return r;
    }
    /* A temporary file, not a memory stream: the encoder seeks back to patch the frame count
     * into CLIP, which glibc's memory streams do not take (their size follows the position). */
    sisr_cctx *cctx = sisr_cctx_create();
    FILE *tmp = tmpfile();
    const char *which = NULL;
    if (cctx && tmp) {
        r->rc = cli_apply_cparams(cctx, c->opt, &which);
        if (r->rc == SISR_OK) {
            sisr_cctx_set_callbacks(cctx, note, NULL, r);
            r->rc = sisr_compress_stream(cctx, in, m->path, tmp);
        }
        snprintf(r->err, sizeof r->err, "%s", sisr_cctx_message(cctx));
    } else if (!tmp) {
        r->rc = SISR_E_IO;
        snprintf(r->err, sizeof r->err, "cannot create a temporary file: %s", strerror(errno));
    }
    if (r->rc == SISR_OK) {
        off_t size = ftello(tmp);
        r->img = size > 0 ? malloc((size_t)size) : NULL;
        r->len = (size_t)size;
        if (!r->img) r->rc = SISR_E_NOMEM;
        else if (fseeko(tmp, 0, SEEK_SET) != 0 || fread(r->img, 1, r->len, tmp) != r->len) {
            r->rc = SISR_E_IO;
            snprintf(r->err, sizeof r->err, "temporary file: read error");
        }
    }
    if (tmp) fclose(tmp);
    if (r->rc != SISR_OK) {
        free(r->img);
        r->img = NULL;
    }
    if (r->notes_fp) fclose(r->notes_fp);
    r->notes_fp = NULL;
    sisr_cctx_free(cctx);
    fclose(in);
    return r;
}

static void free_coded(coded_clip *r)
{
    if (!r) return;
    if (r->notes_fp) fclose(r->notes_fp);
    free(r->notes);
    free(r->img);
    free(r);
}

/* Stores a coded clip in the archive (calling thread, clip order). */
static int take_clip(void *vctx, size_t i, void *res, int stopping)
{
    make_ctx *c = vctx;
    coded_clip *r = res;
    const member *m = &c->L->m[i];
    if (stopping) {
        free_coded(r);
        return 1;
    }
    if (!r) {
        msg_error("%s: %s", m->path, strerror(ENOMEM));
        return 1;
    }
    for (char *line = r->notes; line && *line;) { /* the clip's warnings, in order */
        char *nl = strchr(line, '\n');
        if (nl) *nl = 0;
        msg_lib_callback((void *)m->path, line[0] - '0', line + 2);
        line = nl ? nl + 1 : line + strlen(line);
    }
    int stop = 0, wrc;
    if (r->rc != SISR_OK) {
        if (r->open_failed) msg_error("%s", r->err);
        else msg_lib_error(m->path, r->rc, r->err, 0); /* BVH messages carry file:line:col */
        stop = 1;
    } else if ((wrc = sisr_archive_writer_add(c->w, r->img, r->len, m->name)) != SISR_OK) {
        /* a write error is the archive's (a full disk), not the clip's */
        msg_error("%s: %s", wrc == SISR_E_IO ? c->out_name : m->path, sisr_archive_writer_message(c->w));
        stop = 1;
    } else {
        c->in_done += (uint64_t)m->st.st_size;
        progress_callback(NULL, c->in_done, c->in_total);
        if (c->opt->verbose) {
            progress_clear();
            fprintf(stderr, "%s: %lld -> %zu bytes (%.2f:1), %s in %s\n", m->path,
                    (long long)m->st.st_size, r->len, r->len ? (double)m->st.st_size / (double)r->len : 0.0,
                    m->name, c->out_name);
        }
    }
    free_coded(r);
    if (stop) c->failed = 1;
    return stop;
}

/* ------------------------------------------------------------------ --train on the archive */

static int train_archive(const cli_options *opt, const member_list *L, unsigned char **img,
                         size_t *len)
{
    size_t n = L->n < TRAIN_MAX_CLIPS ? L->n : TRAIN_MAX_CLIPS;
    const char **files = malloc(n * sizeof *files);
    if (!files) {
        msg_error("--train: %s", strerror(ENOMEM));
        return -1;
    }
    for (size_t k = 0; k < n; k++) files[k] = L->m[k * L->n / n].path; /* evenly spaced */
    sisr_train_params tp;
    sisr_train_defaults(&tp);
    tp.threads = opt->threads;
    char about[512], err[512];
    snprintf(about, sizeof about,
             "sisrz %s --train on %zu of the %zu clips of an archive (N %d, L %d, K %d, %d "
             "iterations, at most %llu samples per clip, seed %llu)", sisr_version_string(), n, L->n,
             tp.n_basis, tp.len, tp.K, tp.iterations, (unsigned long long)tp.max_samples,
             (unsigned long long)tp.seed);
    err[0] = 0;
    int rc = sisr_train_dictionary(files, n, &tp, about, train_msg, (void *)opt, img, len, err, sizeof err);
    free(files);
    if (rc != SISR_OK) {
        msg_error("--train: %s", err[0] ? err : sisr_error_name(rc));
        return -1;
    }
    if (opt->verbose)
        msg_info("--train: dictionary of %d bases x %d samples from %zu clips, embedded", tp.n_basis,
                 tp.len, n);
    return 0;
}

/* ------------------------------------------------------------------ the archive */

void archive_make(const cli_options *opt, char **operands, int noperands)
{
    member_list L = {0};
    make_ctx c = {0};
    sisrz_out out;
    sisrz_in old;
    int have_old = 0, out_open = 0;
    unsigned char *dict_img = NULL;
    size_t dict_len = 0;
    cli_options o2 = *opt;
    sisr_dctx *dctx = NULL;
    struct stat ost;

    int status_before = msg_status();
    for (int i = 0; i < noperands; i++) {
        if (strcmp(operands[i], "-") == 0) {
            msg_error("an archive stores files: standard input has no name (give files)");
            L.failed = 1;
            continue;
        }
        process_collect(opt, operands[i], collect, &L);
    }
    /* an operand refused by the walk (a link, an unreadable folder) is an error: no archive
     * with a clip missing (warnings, such as a folder without -r, are not) */
    if (msg_status() == EXIT_ERROR && status_before != EXIT_ERROR) L.failed = 1;
    if (L.failed) goto fail;
    if (L.n == 0) {
        msg_error("%s: no BVH files to store", opt->output);
        goto fail;
    }
    int to_stdout = strcmp(opt->output, "-") == 0;
    struct stat os;
    if (!to_stdout && stat(opt->output, &os) == 0)
        for (size_t i = 0; i < L.n; i++)
            if (L.m[i].st.st_dev == os.st_dev && L.m[i].st.st_ino == os.st_ino) {
                msg_error("%s: the output is one of the inputs (%s)", opt->output, L.m[i].path);
                goto fail;
            }
    /* --append: the existing archive is read, then replaced by the longer one */
    if (opt->append && !to_stdout && lstat(opt->output, &ost) == 0) {
        if (in_open(&old, opt->output, &ost, 0) != 0) goto fail;
        have_old = 1;
        /* held until the new archive is installed (in_close at the end): a concurrent
         * --append waits, then extends ours instead of replacing it */
        if (in_lock_current(&old, opt->output) != 0) goto fail;
        dctx = sisr_dctx_create();
        sisr_archive *a = NULL;
        int rc = dctx ? sisr_archive_open(dctx, old.fp, &a) : SISR_E_NOMEM;
        if (rc != SISR_OK) {
            msg_lib_error(opt->output, rc, dctx ? sisr_dctx_message(dctx) : "", 0);
            goto fail;
        }
        for (size_t i = 0; i < L.n; i++)
            if (sisr_archive_find(a, L.m[i].name) >= 0) {
                msg_error("%s: %s is already in the archive", opt->output, L.m[i].name);
                L.failed = 1;
            }
        sisr_archive_close(a);
        if (L.failed) goto fail;
    }
    for (size_t i = 0; i < L.n; i++) /* the same name twice among the new ones */
        for (size_t j = i + 1; j < L.n && L.n <= 20000; j++)
            if (strcmp(L.m[i].name, L.m[j].name) == 0) {
                msg_error("%s and %s would have the same path in the archive", L.m[i].path, L.m[j].path);
                goto fail;
            }
    if (opt->train) {
        if (have_old) {
            msg_error("--train cannot be used with --append (the archive's dictionary is fixed)");
            goto fail;
        }
        if (train_archive(opt, &L, &dict_img, &dict_len) != 0) goto fail;
        o2.dict_data = dict_img;
        o2.dict_len = dict_len;
    }
    if (to_stdout) {
        out_open_stdout(&out);
    } else {
        if ((!have_old && out_check(opt->output, NULL, opt->force) != 0) ||
            out_open_file(&out, opt->output) != 0)
            goto fail;
    }
    out_open = 1;
    c.opt = &o2;
    c.L = &L;
    c.out_name = out.name;
    c.w = sisr_archive_writer_create(out.fp);
    if (!c.w) {
        msg_error("%s: %s", opt->output, strerror(ENOMEM));
        goto fail;
    }
    if (have_old && sisr_archive_writer_copy(c.w, dctx, old.fp) != SISR_OK) {
        msg_error("%s: %s", opt->output, sisr_archive_writer_message(c.w));
        goto fail;
    }
    if (dict_img && sisr_archive_writer_add_dictionary(c.w, dict_img, dict_len) != SISR_OK) {
        msg_error("%s: %s", opt->output, sisr_archive_writer_message(c.w));
        goto fail;
    }
    for (size_t i = 0; i < L.n; i++) c.in_total += (uint64_t)L.m[i].st.st_size;
    int threads = opt->threads == 0 ? par_cores() : opt->threads;
    /* several clips: one clip per thread, each coding its blocks one by one; a single clip
     * gets the threads for its blocks */
    if (L.n > 1) o2.threads = 1;
    progress_start(out.name, c.in_total);
    if (par_run(L.n, threads, 2 * (size_t)threads, code_clip, take_clip, &c) != 0) {
        progress_end();
        msg_error("cannot start %d threads", threads);
        goto fail;
    }
    progress_end();
    if (c.failed) goto fail;
    if (sisr_archive_writer_finish(c.w) != SISR_OK) {
        msg_error("%s: %s", out.name, sisr_archive_writer_message(c.w));
        goto fail;
    }
    errno = 0;
    if (out_failed(&out)) {
        out_report_write_error(&out, errno);
        goto fail;
    }
    if (out_close(&out, have_old ? &old.st : NULL, 0) != 0) {
        out_open = 0;
        goto fail;
    }
    out_open = 0;
    if (have_old && !in_is_current(&old, opt->output)) {
        /* replaced meanwhile by a program that does not take the lock: installing ours would
         * drop whatever it wrote */
        msg_error("%s: replaced by another program while clips were being added", opt->output);
        out_abort(&out);
        goto fail;
    }
    if (out_commit(&out, opt->force || have_old) != 0) goto fail_quiet;
    if (opt->verbose)
        msg_info("%s: %zu clip%s %s", out.name, L.n, L.n == 1 ? "" : "s", have_old ? "appended" : "stored");
    goto done;
fail:
    if (out_open) out_abort(&out);
    msg_error("%s: archive not written", opt->output);
fail_quiet:
done:
    sisr_archive_writer_free(c.w);
    sisr_dctx_free(dctx);
    if (have_old) in_close(&old);
    free(dict_img);
    for (size_t i = 0; i < L.n; i++) {
        free(L.m[i].path);
        free(L.m[i].name);
    }
    free(L.m);
}
