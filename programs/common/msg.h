/*
 * msg.h - diagnostics of the sisrz command-line tool and its exit status.
 *
 * Exit status as gzip and xz: 0 success, 1 an error happened (complain), 2 only warnings
 * (grumble).  Errors are always printed; warnings are printed unless -q, but they set the
 * status 2 even when not printed (as xz does), so scripts can still tell.
 */
#ifndef SISRZ_MSG_H
#define SISRZ_MSG_H

#if defined(__GNUC__) || defined(__clang__)
#define SISRZ_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define SISRZ_PRINTF(f, a)
#endif

enum { EXIT_OK = 0, EXIT_ERROR = 1, EXIT_WARNING = 2 };

void msg_set_progname(const char *name); /* "sisrz" or "unsisrz": prefix of every message */
const char *msg_progname(void);
void msg_set_quiet(int quiet);
void msg_set_verbose(int verbose); /* show the library's informational messages */
int msg_quiet(void);

/* "prog: TEXT\n" on stderr; status becomes 1. */
void msg_error(const char *fmt, ...) SISRZ_PRINTF(1, 2);
/* "prog: TEXT\n" on stderr unless quiet; status becomes 2 unless it is already 1. */
void msg_warning(const char *fmt, ...) SISRZ_PRINTF(1, 2);
/* "prog: TEXT\n" on stderr (verbose reports); status unchanged. */
void msg_info(const char *fmt, ...) SISRZ_PRINTF(1, 2);

/* A library error: TEXT is the context's message, or the error's name when it is empty.  BVH
 * messages already start with "NAME:line:col:", so NAME is not repeated in front of them. */
void msg_lib_error(const char *name, int code, const char *ctx_message, int saved_errno);
/* What the program's own options can do about a library error (the library names its
 * parameters, not a program's flags): hint(code) is appended to msg_lib_error's message
 * ("...; raise it with --memlimit"), or nothing when it returns NULL. */
void msg_set_lib_hint(const char *(*hint)(int code));

/* The sisr_message_fn given to the library; opaque is the input's display name. */
void msg_lib_callback(void *opaque, int level, const char *text);

int msg_status(void);

#endif
