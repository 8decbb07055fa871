/*
 * list.h - sisrz -l: one table line per .sisr file, a total line for several.
 */
#ifndef SISRZ_LIST_H
#define SISRZ_LIST_H

#include "cli.h"
#include "fileio.h"

void list_file(const cli_options *opt, sisrz_in *in);
/* Every clip of an archive (a line each, under its path), and a total line at the end. */
void list_archive(const cli_options *opt, const char *archive_name, sisr_dctx *dctx, sisr_archive *a);
/* After the last file: the total line (if more than one file was listed). */
void list_finish(const cli_options *opt);

#endif
