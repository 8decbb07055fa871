/*
 * cli.h - the options of sisrz/unsisrz, shared by the files of the command-line tool.
 */
#ifndef SISRZ_CLI_H
#define SISRZ_CLI_H

#include <stdint.h>
#include <sys/stat.h>

#include "sisr.h"

typedef enum { MODE_COMPRESS, MODE_DECOMPRESS, MODE_TEST, MODE_LIST, MODE_TRAIN } cli_mode;

typedef struct {
    cli_mode mode;
    int to_stdout;   /* -c */
    int force;       /* -f */
    int rm;          /* --rm */
    int verbose;     /* -v (count) */
    int quiet;       /* -q */
    int recursive;   /* -r */
    const char *suffix; /* -S, default ".sisr" */
    const char *output; /* -o, NULL if not given */

    /* compression parameters, applied in this order; "have" = given on the command line */
    int level;                 /* 0 = library default */
    int have_max_error;
    double max_error;
    int have_mean_error;       /* --mean-error DEG (the transform coding) */
    double mean_error;
    int have_max_pos_error;
    double max_pos_error;
    int have_max_fk_error;     /* --max-fk-error D[UNIT] */
    double max_fk_error;       /* in file units, or in centimetres if max_fk_in_cm */
    int max_fk_in_cm;
    double units_cm;           /* --units: centimetres per file unit, 0 = guessed */
    int lossless;
    int playback;              /* 1 --playback, -1 --no-playback, 0 the library's default */
    int block_frames;          /* 0 = library default */
    int method;                /* -1 = library default */
    int train;                 /* --train: learn a .sisd dictionary from the operands */
    const char *explain_dir;   /* --explain DIR: write the model of each input as CSV/SVG */

    /* -D FILE: the .sisd dictionary, read once at start, for both directions */
    const char *dict_path;
    unsigned char *dict_data;
    size_t dict_len;

    /* archives (archive_cli.h) */
    int threads;               /* -T N: 0 = all cores; default 1 */
    int append;                /* --append: add the inputs to the archive -o names */
    const char *clip;          /* --clip NAME: one clip of an archive */
    const char *dir;           /* -C DIR: where an archive's clips are restored */

    /* decompression */
    int have_memlimit;
    uint64_t memlimit;
    uint64_t max_output;       /* --max-output: bytes one decode may write (0: no limit) */
    int have_frames;
    uint64_t frame_first, frame_count; /* count 0 = to the end */
} cli_options;

/* Set the compression parameters of OPT on CCTX.  Returns SISR_OK, or the library error with
 * *which set to the option's name. */
int cli_apply_cparams(sisr_cctx *cctx, const cli_options *opt, const char **which);

/* Give the -D dictionary to a context (no-op without -D); SISR_OK or the library error, the
 * message printed. */
int cli_apply_cdict(sisr_cctx *cctx, const cli_options *opt);
int cli_apply_ddict(sisr_dctx *dctx, const cli_options *opt);

/* --train: learn from the operands, write opt->output (train.c).  Exit status as usual. */
void train_run(const cli_options *opt, char **files, int nfiles);

/* The training's messages (sisr_message_fn, opaque = the options): progress with -v. */
void train_msg(void *opaque, int level, const char *text);

/* --explain: runs `sisr-analyze explain` (the analysis tool's) on the files; returns only if
 * it cannot be started (explain_alias.c). */
void explain_alias(const cli_options *opt, const char *argv0, char **files, int nfiles);

/* Walk an operand as process_operand would (-r, links, special files) but hand each file to
 * fn instead of processing it: the archive maker's list of members. */
typedef void (*collect_fn)(void *ctx, const char *path, const struct stat *st, int follow);
void process_collect(const cli_options *opt, const char *path, collect_fn fn, void *ctx);

/* Process one command-line operand ("-" = stdin) or, from -r, a file found in a tree. */
void process_operand(const cli_options *opt, const char *path);

#endif
