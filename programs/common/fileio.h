/*
 * fileio.h - safe file handling of sisrz: the gzip file dance (../shared/STYLE.md habit 9).
 *
 *   input:  lstat first; symbolic links are not followed unless -f (O_NOFOLLOW closes the race);
 *           the file opened must be the file that was checked (same device and inode).
 *   output: never written in place.  The data goes to a temporary ".NAME.XXXXXX" in the
 *           destination's directory, which is flushed, stamped with the input's mode and times,
 *           fsync'ed and closed (every step checked: a full disk is an error), and only then
 *           installed under the final name: rename() with -f, otherwise link() + unlink(),
 *           which fails with EEXIST if the name appeared meanwhile, so an existing file is
 *           never replaced without -f.  On any error, and on SIGINT/SIGTERM/SIGHUP, the
 *           temporary is removed: no partial output is ever left under any name.
 *   source: removed (--rm) only by the caller, after out_commit() succeeded.
 */
#ifndef SISRZ_FILEIO_H
#define SISRZ_FILEIO_H

#include <stdio.h>
#include <sys/stat.h>

typedef struct {
    const char *name; /* for messages: the path, or "(stdin)" */
    const char *path; /* NULL for stdin */
    FILE *fp;
    struct stat st;   /* of the open file */
} sisrz_in;

typedef struct {
    const char *name; /* for messages: the final path, or "(stdout)" */
    char *final;      /* NULL when writing to stdout */
    char *tmp;        /* the temporary, while it exists */
    FILE *fp;
    int fd;
    int read_fd;      /* after out_close(..., keep_read=1): the temporary, open for reading */
    int direct;       /* the output is a device node, FIFO or socket that -f named: written
                         in place (no temporary, no rename, no metadata), as zstd does; it
                         can be neither verified nor removed, so --rm keeps the input */
} sisrz_out;

/* Install the signal handlers and remember the umask.  Call once at start. */
void fileio_init(void);

/* Open PATH, whose lstat() (or stat() if following a link) is *seen.  follow = 0 refuses to
 * open a symbolic link.  Returns 0, or -1 after printing an error. */
int in_open(sisrz_in *in, const char *path, const struct stat *seen, int follow);
void in_open_stdin(sisrz_in *in);
void in_close(sisrz_in *in);

/* Before doing any work: refuse (error printed, -1) if PATH exists and !force ("already
 * exists; not overwritten"), or if it is the input itself. */
int out_check(const char *path, const sisrz_in *in, int force);

/* Create the temporary for FINAL, or open FINAL itself when it is an existing special file
 * (out->direct; the caller's out_check has required -f for it).  Returns 0 or -1 (error
 * printed). */
int out_open_file(sisrz_out *out, const char *final);
void out_open_stdout(sisrz_out *out);

/* Nonzero if writing to OUT has failed so far (then the write error is reported by
 * out_report_write_error and the operation is abandoned). */
int out_failed(const sisrz_out *out);
void out_report_write_error(const sisrz_out *out, int saved_errno);

/* Flush; copy mode and times from META (NULL: 0666 & ~umask); fsync; close.  With
 * keep_read, out->read_fd is left open on the temporary for verification.  Returns 0, or -1
 * after printing an error and removing the temporary.  For stdout: flush and check only. */
int out_close(sisrz_out *out, const struct stat *meta, int keep_read);

/* Install the closed temporary under its final name (see above); -1 after printing an error
 * and removing the temporary.  No-op for stdout. */
int out_commit(sisrz_out *out, int force);

/* Abandon: close and remove the temporary (stdout: just flush).  Never fails. */
void out_abort(sisrz_out *out);

/* --rm: remove the input after success; refuses (warning) if it has other hard links, or if
 * the output went to a special file (out->direct; out may be NULL).  Returns 0, or -1 after
 * printing an error or warning. */
int remove_input(const sisrz_in *in, const sisrz_out *out);

/* --append: hold an exclusive advisory lock (flock) on the archive IN opened from PATH, from
 * reading it to installing its successor, so that concurrent appends take turns instead of
 * one losing the other's clips.  Another process may have replaced PATH while we waited: then
 * PATH is opened again (IN replaced) and locked anew.  0, or -1 after printing an error. */
int in_lock_current(sisrz_in *in, const char *path);

/* Whether PATH still names the file IN has open (the archive was not replaced behind the
 * lock by a writer that does not lock). */
int in_is_current(const sisrz_in *in, const char *path);

/* Nonzero if fd is a terminal. */
int is_tty(int fd);

#endif
