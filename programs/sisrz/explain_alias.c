/*
 * explain_alias.c - sisrz --explain=DIR FILE...: kept for the users who learnt it, it is
 * `sisr-analyze explain -o DIR FILE...` (analysis belongs to the analysis tool).  The
 * sisr-analyze beside this program is run if there is one (a build tree, an install), else
 * the one on PATH.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "msg.h"

void explain_alias(const cli_options *opt, const char *argv0, char **files, int nfiles)
{
    char **args = calloc((size_t)nfiles + 12, sizeof *args);
    char bf[32], beside[4096];
    if (!args) {
        msg_error("%s", strerror(ENOMEM));
        return;
    }
    int n = 0;
    args[n++] = "sisr-analyze";
    args[n++] = "explain";
    args[n++] = "-o";
    args[n++] = (char *)opt->explain_dir;
    if (opt->dict_path) {
        args[n++] = "-D";
        args[n++] = (char *)opt->dict_path;
    }
    if (opt->block_frames > 0) {
        snprintf(bf, sizeof bf, "--block-frames=%d", opt->block_frames);
        args[n++] = bf;
    }
    if (opt->verbose) args[n++] = "-v";
    if (opt->quiet) args[n++] = "-q";
    args[n++] = "--";
    for (int i = 0; i < nfiles; i++) args[n++] = files[i];
    args[n] = NULL;
    fflush(NULL);
    const char *slash = strrchr(argv0, '/');
    if (slash && (size_t)(slash - argv0) + 14 < sizeof beside) {
        snprintf(beside, sizeof beside, "%.*s/sisr-analyze", (int)(slash - argv0), argv0);
        if (access(beside, X_OK) == 0) execv(beside, args);
    }
    execvp("sisr-analyze", args);
    msg_error("--explain runs sisr-analyze explain, which could not be started: %s", strerror(errno));
    free(args);
}
