/*
 * options.h - parsing sisrz's command line (options.c).  main() (sisrz.c) decides what to do
 * with the options; everything here only reads them.
 */
#ifndef SISRZ_OPTIONS_H
#define SISRZ_OPTIONS_H

#include "cli.h"
#include "msg.h"

#define DEFAULT_SUFFIX ".sisr"

typedef struct {
    int decompress, test, list;
} mode_flags;

/* Reads argv into o and m; the operands go to files (argc entries).  Returns their number.
 * A bad option or value exits with status 1 after a message. */
int parse_args(int argc, char **argv, cli_options *o, mode_flags *m, char **files);

/* -D FILE: reads and checks the dictionary once, before any file (exits on an error). */
void read_dictionary(cli_options *o);

/* --memlimit as the user spelt it, for messages. */
extern const char *memlimit_text;

/* "sisrz: MESSAGE", the usage line and a hint, exit 1: a mistake on the command line. */
_Noreturn void usage_error(const char *fmt, ...) SISRZ_PRINTF(1, 2);
/* "sisrz: MESSAGE", exit 1 before any file is touched. */
_Noreturn void die(const char *fmt, ...) SISRZ_PRINTF(1, 2);

#endif
