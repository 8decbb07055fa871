/*
 * archive_cli.h - archives in the command-line tool (SPEC.md 14).
 *
 *   archive_make.c  sisrz -o NAME.sisr FILES|-r DIR [--train] [--append] [-T N]
 *   archive_get.c   unsisrz NAME.sisr [-C DIR] [--clip NAME [--frames A:B]] [-c], -t, -l
 */
#ifndef SISRZ_ARCHIVE_CLI_H
#define SISRZ_ARCHIVE_CLI_H

#include "cli.h"
#include "fileio.h"

/* Make (or extend, --append) the archive opt->output from the operands. */
void archive_make(const cli_options *opt, char **operands, int noperands);

/* unsisrz, -t or -l on an input: if it is an archive (or --clip is given), do the whole job
 * and return 1; return 0 for a plain one-clip file (the caller handles it, from the start). */
int archive_handle(const cli_options *opt, sisrz_in *in);

#endif
