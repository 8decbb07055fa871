/*
 * list.h - sisrz -l: one table line per .sisr file, a total line for several.
 */
#ifndef SISRZ_LIST_H
#define SISRZ_LIST_H

#include "cli.h"
#include "fileio.h"

void list_file(const cli_options *opt, sisrz_in *in);
/* After the last file: the total line (if more than one file was listed). */
void list_finish(const cli_options *opt);

#endif
