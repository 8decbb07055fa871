/*
 * fileio.c - safe file handling (see fileio.h for the rules).
 *
 * The signal handler and the code that creates or installs the temporary share one static
 * buffer holding the temporary's name.  The buffer is only modified with the signals blocked,
 * and the handler only reads it when tmp_active says it is complete, so the handler never sees
 * a half-written name and never removes a file that is not ours.
 */
#define _GNU_SOURCE /* renameat2 / RENAME_NOREPLACE where glibc has them; POSIX otherwise */
#include "fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "msg.h"
#include "progress.h"

#ifndef NAME_MAX
#define NAME_MAX 255
#endif
#ifndef O_NOFOLLOW
#define O_NOFOLLOW 0
#endif

#define TMP_PATH_MAX 4096

static char tmp_path[TMP_PATH_MAX];
static volatile sig_atomic_t tmp_active;
static mode_t saved_umask;
static const int handled_signals[] = { SIGINT, SIGTERM, SIGHUP };
#define N_SIGNALS (sizeof handled_signals / sizeof handled_signals[0])

static void on_signal(int sig)
{
    if (tmp_active)
        unlink(tmp_path);
    progress_signal_cleanup();
    _exit(128 + sig);
}

/* A crash (a bug: no input may cause one) still removes the temporary, then dies of the same
 * signal as it would have (SA_RESETHAND restored the default action), core dump and all. */
#if !defined(__SANITIZE_ADDRESS__)
static const int crash_signals[] = { SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL };

static void on_crash(int sig)
{
    if (tmp_active)
        unlink(tmp_path);
    raise(sig);
}
#endif

void fileio_init(void)
{
    size_t i;

    saved_umask = umask(0);
    umask(saved_umask);
    for (i = 0; i < N_SIGNALS; i++) {
        struct sigaction sa, old;
        /* keep a signal ignored if it was ignored when we started (nohup) */
        if (sigaction(handled_signals[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        for (size_t j = 0; j < N_SIGNALS; j++)
            sigaddset(&sa.sa_mask, handled_signals[j]);
        sigaction(handled_signals[i], &sa, NULL);
    }
#if !defined(__SANITIZE_ADDRESS__) /* AddressSanitizer reports crashes itself */
    for (i = 0; i < sizeof crash_signals / sizeof crash_signals[0]; i++) {
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_crash;
        sa.sa_flags = SA_RESETHAND | SA_NODEFER;
        sigemptyset(&sa.sa_mask);
        sigaction(crash_signals[i], &sa, NULL);
    }
#endif
}

static void block_signals(sigset_t *old)
{
    sigset_t set;
    size_t i;

    sigemptyset(&set);
    for (i = 0; i < N_SIGNALS; i++)
        sigaddset(&set, handled_signals[i]);
    sigprocmask(SIG_BLOCK, &set, old);
}

static void restore_signals(const sigset_t *old) { sigprocmask(SIG_SETMASK, old, NULL); }

int is_tty(int fd) { return isatty(fd); }

/* ------------------------------------------------------------------ input */

int in_open(sisrz_in *in, const char *path, const struct stat *seen, int follow)
{
    int fd, flags = O_RDONLY | O_NOCTTY;

    memset(in, 0, sizeof *in);
    in->name = path;
    in->path = path;
    if (!follow)
        flags |= O_NOFOLLOW;
    fd = open(path, flags);
    if (fd < 0) {
        if (errno == ELOOP && !follow)
            msg_error("%s: is a symbolic link -- ignored", path);
        else
            msg_error("%s: %s", path, strerror(errno));
        return -1;
    }
    if (fstat(fd, &in->st) != 0) {
        msg_error("%s: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    if (seen && (in->st.st_dev != seen->st_dev || in->st.st_ino != seen->st_ino)) {
        msg_error("%s: file changed while being opened -- ignored", path);
        close(fd);
        return -1;
    }
    in->fp = fdopen(fd, "rb");
    if (!in->fp) {
        msg_error("%s: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    return 0;
}

void in_open_stdin(sisrz_in *in)
{
    memset(in, 0, sizeof *in);
    in->name = "(stdin)";
    in->path = NULL;
    in->fp = stdin;
    if (fstat(STDIN_FILENO, &in->st) != 0)
        memset(&in->st, 0, sizeof in->st);
}

void in_close(sisrz_in *in)
{
    if (in->fp && in->fp != stdin)
        fclose(in->fp);
    in->fp = NULL;
}

/* ------------------------------------------------------------------ output */

int out_check(const char *path, const sisrz_in *in, int force)
{
    struct stat st;

    if (lstat(path, &st) != 0) {
        if (errno == ENOENT)
            return 0;
        msg_error("%s: %s", path, strerror(errno));
        return -1;
    }
    if (in && in->path && st.st_dev == in->st.st_dev && st.st_ino == in->st.st_ino) {
        msg_error("%s: input and output are the same file", path);
        return -1;
    }
    if (!force) {
        msg_error("%s: already exists; not overwritten", path);
        return -1;
    }
    if (S_ISDIR(st.st_mode)) {
        msg_error("%s: is a directory; not overwritten", path);
        return -1;
    }
    return 0;
}

/* Build ".BASE.XXXXXX" in FINAL's directory into buf. */
static int make_template(char *buf, size_t size, const char *final)
{
    const char *slash = strrchr(final, '/');
    size_t dirlen = slash ? (size_t)(slash - final + 1) : 0;
    const char *base = final + dirlen;
    size_t baselen = strlen(base);
    int n;

    if (baselen + 9 > NAME_MAX) /* "." + base + ".XXXXXX" would be too long a name */
        n = snprintf(buf, size, "%.*s.sisrz.XXXXXX", (int)dirlen, final);
    else
        n = snprintf(buf, size, "%.*s.%s.XXXXXX", (int)dirlen, final, base);
    if (n < 0 || (size_t)n >= size) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

/* An existing device node, FIFO or socket: written in place.  A temporary renamed over it
 * would replace /dev/null itself (as root) with a regular file. */
static int is_special(const struct stat *st)
{
    return S_ISCHR(st->st_mode) || S_ISBLK(st->st_mode) || S_ISFIFO(st->st_mode) ||
           S_ISSOCK(st->st_mode);
}

static int open_direct(sisrz_out *out, const char *final)
{
    int fd = open(final, O_WRONLY | O_NOCTTY);
    if (fd < 0) {
        msg_error("%s: %s", final, strerror(errno));
        free(out->final);
        out->final = NULL;
        return -1;
    }
    out->direct = 1;
    out->fd = fd;
    out->fp = fdopen(fd, "wb");
    if (!out->fp) {
        msg_error("%s: %s", final, strerror(errno));
        close(fd);
        out->fd = -1;
        free(out->final);
        out->final = NULL;
        return -1;
    }
    return 0;
}

int out_open_file(sisrz_out *out, const char *final)
{
    sigset_t old;
    struct stat st;
    int fd, err;

    memset(out, 0, sizeof *out);
    out->fd = -1;
    out->read_fd = -1;
    out->name = final;
    out->final = strdup(final);
    if (!out->final) {
        msg_error("%s: %s", final, strerror(ENOMEM));
        return -1;
    }
    if (lstat(final, &st) == 0 && is_special(&st))
        return open_direct(out, final);

    block_signals(&old);
    if (tmp_active) { /* one output at a time: a previous one was not cleaned up (a bug) */
        restore_signals(&old);
        msg_error("%s: internal error: temporary file still in use", final);
        return -1;
    }
    if (make_template(tmp_path, sizeof tmp_path, final) != 0) {
        err = errno;
        restore_signals(&old);
        msg_error("%s: %s", final, strerror(err));
        free(out->final);
        out->final = NULL;
        return -1;
    }
    fd = mkstemp(tmp_path);
    if (fd >= 0)
        tmp_active = 1;
    err = errno;
    restore_signals(&old);
    if (fd < 0) {
        msg_error("%s: cannot create temporary file: %s", final, strerror(err));
        free(out->final);
        out->final = NULL;
        return -1;
    }
    out->tmp = strdup(tmp_path);
    out->fd = fd;
    out->fp = out->tmp ? fdopen(fd, "wb") : NULL;
    if (!out->fp) {
        msg_error("%s: %s", final, strerror(errno));
        out_abort(out);
        return -1;
    }
    return 0;
}

void out_open_stdout(sisrz_out *out)
{
    memset(out, 0, sizeof *out);
    out->name = "(stdout)";
    out->fp = stdout;
    out->fd = STDOUT_FILENO;
    out->read_fd = -1;
}

int out_failed(const sisrz_out *out) { return out->fp && ferror(out->fp); }

void out_report_write_error(const sisrz_out *out, int saved_errno)
{
    if (saved_errno)
        msg_error("%s: write error: %s", out->name, strerror(saved_errno));
    else
        msg_error("%s: write error", out->name);
}

/* Remove the temporary (signals blocked so that the handler never races with us). */
static void drop_tmp(sisrz_out *out)
{
    sigset_t old;

    block_signals(&old);
    if (tmp_active) {
        unlink(tmp_path);
        tmp_active = 0;
    }
    restore_signals(&old);
    free(out->tmp);
    out->tmp = NULL;
}

static void free_out(sisrz_out *out)
{
    free(out->final);
    out->final = NULL;
    free(out->tmp);
    out->tmp = NULL;
    if (out->read_fd >= 0)
        close(out->read_fd);
    out->read_fd = -1;
}

static void copy_meta(int fd, const struct stat *meta)
{
    if (meta) {
        mode_t mode = meta->st_mode & 07777;
        struct timespec times[2];
        /* owner first: fchmod after fchown, which may clear the set-id bits */
        if (fchown(fd, meta->st_uid, meta->st_gid) != 0)
            mode &= ~(mode_t)(S_ISUID | S_ISGID);
        (void)fchmod(fd, mode);
        times[0] = meta->st_atim;
        times[1] = meta->st_mtim;
        (void)futimens(fd, times);
    } else {
        (void)fchmod(fd, 0666 & ~saved_umask);
    }
}

int out_close(sisrz_out *out, const struct stat *meta, int keep_read)
{
    int err;

    if (!out->final) { /* stdout */
        if (fflush(stdout) != 0 || ferror(stdout)) {
            out_report_write_error(out, errno);
            return -1;
        }
        return 0;
    }
    if (fflush(out->fp) != 0 || ferror(out->fp)) {
        err = errno;
        out_report_write_error(out, err);
        out_abort(out);
        return -1;
    }
    if (out->direct) { /* a device or FIFO: no mode, times or fsync of ours to give it */
        err = fclose(out->fp) != 0 ? errno : 0;
        out->fp = NULL;
        out->fd = -1;
        if (err) {
            out_report_write_error(out, err);
            out_abort(out);
            return -1;
        }
        return 0;
    }
    copy_meta(out->fd, meta);
    if (fsync(out->fd) != 0 && errno != EINVAL && errno != EROFS) {
        err = errno;
        out_report_write_error(out, err);
        out_abort(out);
        return -1;
    }
    if (keep_read) {
        out->read_fd = dup(out->fd);
        if (out->read_fd < 0) {
            err = errno;
            msg_error("%s: %s", out->name, strerror(err));
            out_abort(out);
            return -1;
        }
    }
    err = fclose(out->fp) != 0 ? errno : 0;
    out->fp = NULL;
    out->fd = -1;
    if (err) { /* "Close the destination first.  If it fails, we must not remove the source" */
        out_report_write_error(out, err);
        out_abort(out);
        return -1;
    }
    return 0;
}

static void sync_dir(const char *final)
{
    const char *slash = strrchr(final, '/');
    char *dir;
    int fd;

    if (!slash)
        dir = strdup(".");
    else if (slash == final)
        dir = strdup("/");
    else
        dir = strndup(final, (size_t)(slash - final));
    if (!dir)
        return;
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        (void)fsync(fd); /* best effort: some file systems refuse it on directories */
        close(fd);
    }
    free(dir);
}

/* Install tmp_path as FINAL without ever replacing an existing FINAL.  0 or errno. */
static int install_noreplace(const char *final)
{
    int fd;

    if (link(tmp_path, final) == 0) {
        unlink(tmp_path);
        return 0;
    }
    if (errno == EEXIST)
        return EEXIST;
    /* No hard links on this file system (FAT, some FUSE and network file systems). */
#if defined(RENAME_NOREPLACE)
    if (renameat2(AT_FDCWD, tmp_path, AT_FDCWD, final, RENAME_NOREPLACE) == 0)
        return 0;
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
        return errno;
#endif
    /* Last resort: claim the name exclusively, then rename over our own placeholder. */
    fd = open(final, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0600);
    if (fd < 0)
        return errno;
    close(fd);
    if (rename(tmp_path, final) != 0) {
        int err = errno;
        unlink(final);
        return err;
    }
    return 0;
}

int out_commit(sisrz_out *out, int force)
{
    sigset_t old;
    int err = 0;

    if (!out->final)
        return 0;
    if (out->direct) { /* written in place: nothing to install */
        free_out(out);
        return 0;
    }
    block_signals(&old);
    if (force) {
        if (rename(tmp_path, out->final) != 0)
            err = errno;
    } else {
        err = install_noreplace(out->final);
    }
    if (err == 0)
        tmp_active = 0;
    restore_signals(&old);

    if (err) {
        if (err == EEXIST)
            msg_error("%s: already exists; not overwritten", out->final);
        else
            msg_error("%s: %s", out->final, strerror(err));
        out_abort(out);
        return -1;
    }
    sync_dir(out->final);
    free_out(out);
    return 0;
}

void out_abort(sisrz_out *out)
{
    if (!out->final) {
        if (out->fp)
            fflush(out->fp);
        return;
    }
    if (out->fp)
        fclose(out->fp);
    else if (out->fd >= 0)
        close(out->fd);
    out->fp = NULL;
    out->fd = -1;
    if (!out->direct) /* what went into a device or FIFO cannot be taken back */
        drop_tmp(out);
    free_out(out);
}

int remove_input(const sisrz_in *in, const sisrz_out *out)
{
    struct stat st;

    if (!in->path)
        return 0;
    if (out && out->direct) {
        msg_warning("%s: the output %s is not a regular file -- input not removed", in->path,
                    out->name);
        return -1;
    }
    /* the link count now, not when we opened it */
    if (lstat(in->path, &st) != 0)
        st = in->st;
    if (!S_ISLNK(st.st_mode) && st.st_nlink > 1) {
        msg_warning("%s: has %lu other link%s -- not removed", in->path,
                    (unsigned long)(st.st_nlink - 1), st.st_nlink > 2 ? "s" : "");
        return -1;
    }
    if (unlink(in->path) != 0) {
        msg_error("%s: %s", in->path, strerror(errno));
        return -1;
    }
    return 0;
}

int in_is_current(const sisrz_in *in, const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0 && st.st_dev == in->st.st_dev && st.st_ino == in->st.st_ino;
}

int in_lock_current(sisrz_in *in, const char *path)
{
    for (int waited = 0;;) {
        int fd = fileno(in->fp);
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            if (errno != EWOULDBLOCK && errno != EINTR) {
                msg_error("%s: cannot lock: %s", path, strerror(errno));
                return -1;
            }
            if (!waited && !msg_quiet()) {
                msg_info("%s: waiting for another sisrz to finish with it", path);
            }
            waited = 1;
            if (flock(fd, LOCK_EX) != 0 && errno != EINTR) {
                msg_error("%s: cannot lock: %s", path, strerror(errno));
                return -1;
            }
            continue; /* locked (or interrupted): check again */
        }
        if (in_is_current(in, path))
            return 0;
        /* the holder installed a new archive under PATH: that one is ours to extend */
        struct stat st;
        if (lstat(path, &st) != 0) {
            msg_error("%s: %s", path, strerror(errno));
            return -1;
        }
        in_close(in);
        if (in_open(in, path, &st, 0) != 0)
            return -1;
    }
}
