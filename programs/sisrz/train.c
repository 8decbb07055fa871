/*
 * train.c - sisrz --train FILE... -o NAME.sisd: learn a dictionary for the sparse model
 * (sisr_train_dictionary) and write it with the same care as any output: a temporary, fsync,
 * then the final name, never over an existing file without -f.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "fileio.h"
#include "msg.h"

/* Progress lines of the training only with -v; warnings always (unless -q). */
void train_msg(void *opaque, int level, const char *text)
{
    const cli_options *opt = opaque;
    if (level >= 2) {
        if (opt->verbose) msg_info("%s", text);
    } else {
        msg_warning("%s", text);
    }
}

void train_run(const cli_options *opt, char **files, int nfiles)
{
    sisr_train_params tp;
    sisr_train_defaults(&tp);
    tp.threads = opt->threads;
    for (int i = 0; i < nfiles; i++) {
        struct stat st;
        if (strcmp(files[i], "-") == 0) {
            msg_error("--train reads files, not standard input");
            return;
        }
        if (stat(files[i], &st) != 0) {
            msg_error("%s: %s", files[i], strerror(errno));
            return;
        }
        if (!S_ISREG(st.st_mode)) {
            msg_error("%s: not a regular file", files[i]);
            return;
        }
    }
    const char *out_name = opt->to_stdout ? "-" : opt->output;
    char about[512];
    snprintf(about, sizeof about,
             "sisrz %s --train on %d file%s (N %d, L %d, K %d, %d iterations, seed %llu)",
             sisr_version_string(), nfiles, nfiles == 1 ? "" : "s", tp.n_basis, tp.len, tp.K,
             tp.iterations, (unsigned long long)tp.seed);
    unsigned char *img = NULL;
    size_t len = 0;
    char err[512];
    int rc = sisr_train_dictionary((const char *const *)files, (size_t)nfiles, &tp, about,
                                   train_msg, (void *)opt, &img, &len, err, sizeof err);
    if (rc != SISR_OK) {
        msg_error("--train: %s", err[0] ? err : sisr_error_name(rc));
        return;
    }
    sisrz_out out;
    if (strcmp(out_name, "-") == 0) {
        out_open_stdout(&out);
    } else {
        if (out_check(out_name, NULL, opt->force) != 0 || out_open_file(&out, out_name) != 0) {
            free(img);
            return;
        }
    }
    errno = 0;
    if (fwrite(img, 1, len, out.fp) != len || out_failed(&out)) {
        out_report_write_error(&out, errno);
        out_abort(&out);
        free(img);
        return;
    }
    free(img);
    if (out_close(&out, NULL, 0) != 0) return;
    if (out_commit(&out, opt->force) != 0) return;
    if (opt->verbose) msg_info("%s: dictionary of %d bases x %d samples, %zu bytes", out.name, tp.n_basis, tp.len, len);
}
