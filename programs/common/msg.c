/*
 * msg.c - diagnostics and exit status (see msg.h).
 */
#include "msg.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "progress.h"
#include "sisr.h"

static const char *progname = "sisrz";
static int quiet;
static int status = EXIT_OK;
static int verbose_lib;

void msg_set_progname(const char *name) { progname = name; }
const char *msg_progname(void) { return progname; }
void msg_set_quiet(int q) { quiet = q; }
void msg_set_verbose(int v) { verbose_lib = v; }
int msg_quiet(void) { return quiet; }
int msg_status(void) { return status; }

static void vprint(const char *fmt, va_list ap) SISRZ_PRINTF(1, 0);
static void vprint(const char *fmt, va_list ap)
{
    progress_clear(); /* never leave a message glued to a half-drawn progress line */
    fflush(stdout);
    fprintf(stderr, "%s: ", progname);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void msg_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vprint(fmt, ap);
    va_end(ap);
    status = EXIT_ERROR;
}

void msg_warning(const char *fmt, ...)
{
    if (!quiet) {
        va_list ap;
        va_start(ap, fmt);
        vprint(fmt, ap);
        va_end(ap);
    }
    if (status == EXIT_OK)
        status = EXIT_WARNING;
}

void msg_info(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vprint(fmt, ap);
    va_end(ap);
}

static const char *(*lib_hint)(int code);

void msg_set_lib_hint(const char *(*hint)(int code)) { lib_hint = hint; }

void msg_lib_error(const char *name, int code, const char *ctx_message, int saved_errno)
{
    const char *text = (ctx_message && *ctx_message) ? ctx_message : sisr_error_name(code);
    const char *hint = lib_hint ? lib_hint(code) : NULL;
    size_t n = strlen(name);

    if (code == SISR_E_IO && !(ctx_message && *ctx_message) && saved_errno != 0) {
        msg_error("%s: %s: %s", name, text, strerror(saved_errno));
        return;
    }
    if (strncmp(text, name, n) == 0 && text[n] == ':')
        msg_error("%s%s%s", text, hint ? "; " : "", hint ? hint : "");
    else
        msg_error("%s: %s%s%s", name, text, hint ? "; " : "", hint ? hint : "");
}

void msg_lib_callback(void *opaque, int level, const char *text)
{
    const char *name = opaque ? (const char *)opaque : "(stdin)";

    if (level <= 1)
        msg_warning("%s: warning: %s", name, text);
    else if (verbose_lib)
        msg_info("%s: %s", name, text);
}
