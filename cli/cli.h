/*
 * cli.h - the options of sisrz/unsisrz, shared by the files of the command-line tool.
 */
#ifndef SISRZ_CLI_H
#define SISRZ_CLI_H

#include <stdint.h>

#include "sisr.h"

typedef enum { MODE_COMPRESS, MODE_DECOMPRESS, MODE_TEST, MODE_LIST } cli_mode;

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
    int have_max_pos_error;
    double max_pos_error;
    int lossless;
    int block_frames;          /* 0 = library default */
    int method;                /* -1 = library default */

    /* decompression */
    int have_memlimit;
    uint64_t memlimit;
    int have_frames;
    uint64_t frame_first, frame_count; /* count 0 = to the end */
} cli_options;

/* Set the compression parameters of OPT on CCTX.  Returns SISR_OK, or the library error with
 * *which set to the option's name. */
int cli_apply_cparams(sisr_cctx *cctx, const cli_options *opt, const char **which);

/* Process one command-line operand ("-" = stdin) or, from -r, a file found in a tree. */
void process_operand(const cli_options *opt, const char *path);

#endif
