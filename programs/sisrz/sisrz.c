/*
 * sisrz.c - command-line front end of libsisr: options, argv[0] dispatch, exit status.
 *
 * One program, two names: run as "unsisrz" (any name starting so) it decompresses, as
 * "sisrz" it compresses.  Options follow gzip/zstd (../shared/BVH.md section 3) so that
 * users' habits carry over: -c -d -z -f -k -t -l -v -q -r -S -1..-9 --fast --best --rm --,
 * plus zstd's -o.  Unlike gzip, and like zstd, the input is kept unless --rm: the codec is
 * lossy by default, and a lossy copy must never silently replace the only original.
 *
 * Exit status: 0 ok, 1 error, 2 warnings only (msg.h).  Files are processed one at a time;
 * an error on one file does not stop the others.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "archive_cli.h"
#include "cli.h"
#include "fileio.h"
#include "list.h"
#include "msg.h"
#include "options.h"
#include "progress.h"
#include "suffix.h"

static int named_unsisrz(const char *argv0)
{
    const char *base = strrchr(argv0, '/');

    base = base ? base + 1 : argv0;
    return strncmp(base, "unsisrz", 7) == 0;
}

/* sisrz's options for what the library reports in its own terms (msg_set_lib_hint). */
static const char *lib_hint(int code)
{
    switch (code) {
    case SISR_E_MEMLIMIT: return "raise it with --memlimit";
    case SISR_E_DICTIONARY: return "give it with -D FILE.sisd";
    default: return NULL;
    }
}

int main(int argc, char **argv)
{
    cli_options o;
    mode_flags m = { 0, 0, 0 };
    char **operands, **files;
    char *stdin_operand[1] = { "-" };
    int nfiles, i, uses_stdin = 0;

    memset(&o, 0, sizeof o);
    msg_set_lib_hint(lib_hint);
    o.suffix = DEFAULT_SUFFIX;
    o.method = -1;
    o.threads = 1;
    if (argc > 0 && argv[0] && named_unsisrz(argv[0])) {
        msg_set_progname("unsisrz");
        m.decompress = 1;
    }

    operands = files = malloc(sizeof *files * (size_t)(argc > 0 ? argc : 1));
    if (!files) {
        msg_error("%s", strerror(ENOMEM));
        return EXIT_ERROR;
    }
    nfiles = parse_args(argc, argv, &o, &m, files);
    o.mode = m.list ? MODE_LIST : m.test ? MODE_TEST : m.decompress ? MODE_DECOMPRESS : MODE_COMPRESS;
    /* -o NAME with several inputs, -r or --append: one archive of them all */
    /* (--train -o NAME.sisd writes the dictionary alone; --train -o NAME.sisr an archive) */
    int archive = o.mode == MODE_COMPRESS && o.output && !o.explain_dir &&
                  (o.train ? has_suffix(o.output, o.suffix)
                           : (nfiles > 1 || o.recursive || o.append));
    if (o.train && !archive) {
        if (o.mode != MODE_COMPRESS) die("--train cannot be combined with -d, -t or -l");
        o.mode = MODE_TRAIN;
    }
    if (o.append && !archive) die("--append needs -o ARCHIVE.sisr and files to add");
    /* once, before any file (the library would refuse it per file) */
    if (o.mode == MODE_COMPRESS && o.have_mean_error && o.lossless)
        die("--mean-error cannot be combined with --lossless (a mean-error target is lossy)");
    if (o.clip && o.mode != MODE_DECOMPRESS && o.mode != MODE_TEST)
        die("--clip is for decompressing or testing one clip of an archive");
    if (o.dir && o.mode != MODE_DECOMPRESS) die("-C can only be used when decompressing an archive");
    if (o.dict_path) read_dictionary(&o);
    if (o.train && !archive) {
        if (nfiles == 0) usage_error("--train needs BVH files to learn from");
        if (!o.output && !o.to_stdout) die("--train needs -o NAME.sisd (or -c)");
        msg_set_quiet(o.quiet);
        msg_set_verbose(o.verbose > 0);
        fileio_init();
        train_run(&o, files, nfiles);
        free(operands);
        free(o.dict_data);
        return msg_status();
    }
    if (o.explain_dir) {
        if (o.mode != MODE_COMPRESS) die("--explain cannot be combined with -d, -t or -l");
        if (nfiles == 0) usage_error("--explain needs BVH files");
        explain_alias(&o, argv[0], files, nfiles);
        free(operands);
        free(o.dict_data);
        return EXIT_ERROR;
    }

    if (archive) {
        if (o.to_stdout) die("-o and -c cannot be used together");
        if (o.rm) die("--rm cannot be used when making an archive (the inputs are kept)");
        if (nfiles == 0) usage_error("an archive needs input files");
        if (!o.force && strcmp(o.output, "-") == 0 && is_tty(STDOUT_FILENO))
            die("compressed data not written to a terminal. Use -f to force compression.");
        if (o.mode == MODE_COMPRESS) { /* bad parameter values before any file is read */
            sisr_cctx *cctx = sisr_cctx_create();
            const char *which = NULL;
            int rc = cctx ? cli_apply_cparams(cctx, &o, &which) : SISR_E_NOMEM;
            if (rc != SISR_OK)
                die("invalid value for %s: %s", which ? which : "a parameter",
                    cctx && *sisr_cctx_message(cctx) ? sisr_cctx_message(cctx) : sisr_error_name(rc));
            sisr_cctx_free(cctx);
        }
        msg_set_quiet(o.quiet);
        msg_set_verbose(o.verbose > 0);
        progress_enable(!o.quiet && is_tty(STDERR_FILENO));
        fileio_init();
        archive_make(&o, files, nfiles);
        free(operands);
        free(o.dict_data);
        return msg_status();
    }
    if (o.output && o.mode == MODE_DECOMPRESS && o.dir)
        die("-o and -C cannot be used together");
    if (o.output && (nfiles > 1 || o.recursive))
        die("-o can only be used with one input file");
    if (o.output && o.to_stdout)
        die("-o and -c cannot be used together");
    if (o.have_frames && o.mode != MODE_DECOMPRESS)
        die("--frames can only be used when decompressing");
    if (o.have_frames && o.rm)
        die("--rm cannot be used with --frames (the output holds only part of the input)");
    if (o.mode == MODE_COMPRESS) { /* reject bad parameter values before touching any file */
        sisr_cctx *cctx = sisr_cctx_create();
        const char *which = NULL;
        int rc;
        if (!cctx) {
            msg_error("%s", sisr_error_name(SISR_E_NOMEM));
            free(operands);
            free(o.dict_data);
            return EXIT_ERROR;
        }
        rc = cli_apply_cparams(cctx, &o, &which);
        if (rc != SISR_OK) {
            const char *text = *sisr_cctx_message(cctx) ? sisr_cctx_message(cctx) : sisr_error_name(rc);
            msg_error("invalid value for %s: %s", which ? which : "a parameter", text);
            sisr_cctx_free(cctx);
            free(operands);
            free(o.dict_data);
            return EXIT_ERROR;
        }
        sisr_cctx_free(cctx);
    }
    if (o.have_memlimit) { /* the library may have a floor: ask it before any file */
        sisr_dctx *dctx = sisr_dctx_create();
        int rc = dctx ? sisr_dctx_set_memlimit(dctx, o.memlimit) : SISR_E_NOMEM;
        if (rc != SISR_OK) {
            const char *text = dctx && *sisr_dctx_message(dctx) ? sisr_dctx_message(dctx) : sisr_error_name(rc);
            msg_error("invalid value for --memlimit: '%s': %s", memlimit_text, text);
            sisr_dctx_free(dctx);
            free(operands);
            free(o.dict_data);
            return EXIT_ERROR;
        }
        sisr_dctx_free(dctx);
    }
    if (nfiles == 0) {
        files = stdin_operand;
        nfiles = 1;
    }
    for (i = 0; i < nfiles; i++)
        if (strcmp(files[i], "-") == 0)
            uses_stdin = 1;
    if (o.mode == MODE_COMPRESS && !o.force && is_tty(STDOUT_FILENO) &&
        (o.to_stdout || (o.output && strcmp(o.output, "-") == 0) || (uses_stdin && !o.output)))
        die("compressed data not written to a terminal. Use -f to force compression.");

    msg_set_quiet(o.quiet);
    msg_set_verbose(o.verbose > 0);
    progress_enable(!o.quiet && is_tty(STDERR_FILENO));
    fileio_init();

    for (i = 0; i < nfiles; i++)
        process_operand(&o, files[i]);
    if (o.mode == MODE_LIST)
        list_finish(&o);
    if (fflush(stdout) != 0 || ferror(stdout))
        msg_error("(stdout): write error: %s", strerror(errno));
    free(operands);
    free(o.dict_data);
    return msg_status();
}
