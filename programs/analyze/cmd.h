/*
 * cmd.h - the subcommands of sisr-analyze (one file each: cmd_*.c) and what they share
 * (cmd_common.c): the dictionary, loading and decomposing clips, messages.
 *
 * Every subcommand returns the exit status: 0 success, 1 error (a message on stderr, no
 * partial output file).
 */
#ifndef SISR_ANALYZE_CMD_H
#define SISR_ANALYZE_CMD_H

#include <stdio.h>

#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"
#include "clips.h"
#include "decompose.h"
#include "fileio.h"

int cmd_segments(int argc, char **argv);
int cmd_features(int argc, char **argv);
int cmd_retrieve(int argc, char **argv);
int cmd_eval(int argc, char **argv);
int cmd_coordination(int argc, char **argv);
int cmd_explain(int argc, char **argv);
int cmd_fk_error(int argc, char **argv);

/* "sisr-analyze: " + message + "\n" on stderr. */
void an_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* The usage error of a subcommand: message, then "Try 'sisr-analyze CMD --help'". */
int an_usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Options every subcommand that decomposes takes: -D, --samples, --bases, --per-basis. */
typedef struct {
    const char *dict_path;   /* NULL: the built-in dictionary */
    an_params p;
    sisr_x_dict own;           /* the loaded -D dictionary */
    const sisr_x_bases *dict;
} an_common;

void an_common_init(an_common *c);
/* Handles a common option (getopt's opt and optarg); returns 1 if it was one, 0 if not, -1
 * (message printed) for a bad value. */
int an_common_option(an_common *c, const char *cmd, int opt, const char *arg);
/* Loads the dictionary; returns 0 or -1 (message printed). */
int an_common_ready(an_common *c);
void an_common_free(an_common *c);
/* The getopt_long entries of the common options (to be appended to a subcommand's). */
#define AN_OPT_SAMPLES 1001
#define AN_OPT_BASES 1002
#define AN_OPT_PER_BASIS 1003
#define AN_COMMON_LONGOPTS {"dictionary", 1, 0, 'D'}, {"samples", 1, 0, AN_OPT_SAMPLES}, \
                           {"bases", 1, 0, AN_OPT_BASES}, {"per-basis", 0, 0, AN_OPT_PER_BASIS}
#define AN_COMMON_HELP \
    "  -D, --dictionary FILE  the .sisd dictionary (default: the built-in one)\n" \
    "      --samples M        samples per segment after length normalisation (default 32)\n" \
    "      --bases K          bases per activation, 1-4 (default 1)\n" \
    "      --per-basis        a feature per channel and basis (default: per channel, the\n" \
    "                         activation's magnitude)\n"

/* Loads every operand into set (clips.h), messages printed; 0 or -1. */
int an_load(an_clipset *set, char *const *operands, int n);
/* Decomposes clip c; message printed on failure; 0 or -1. */
int an_decompose_clip(const an_common *cm, const an_clip *c, an_decomp *dc);

/* Parses a whole decimal number in [lo, hi]; 0 or -1. */
int an_parse_int(const char *s, long lo, long hi, long *out);
int an_parse_double(const char *s, double lo, double hi, double *out);

/* An output file, through sisrz's safe file handling (programs/common/fileio.h): the data goes to a
 * temporary beside `path`, is flushed and fsync'ed, and is renamed over path only when
 * complete; on an error or a signal the temporary is removed, so a failed run leaves nothing
 * behind.  path "-" or NULL: stdout. */
typedef struct {
    sisrz_out out;
    FILE *f;
} an_out;
int an_out_open(an_out *o, const char *path);
/* Closes and installs the file (replacing an older one); 0 or -1 (message printed). */
int an_out_close(an_out *o);
void an_out_abandon(an_out *o);

#endif
