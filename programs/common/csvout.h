/*
 * csvout.h - writing CSV (RFC 4180 quoting, "\n" line ends) for inspection and benchmark data.
 *
 *   const char *cols[] = {"clip", "ratio", "max error (deg)"};
 *   csv_header(out, cols, 3);
 *   csv_row(out, "walk.bvh", (double[]){12.5, 0.1}, 2);     ->  walk.bvh,12.5,0.1
 *
 * Numbers are written with "%.9g" and a '.' whatever the locale; NaN as "nan", infinities as
 * "inf" and "-inf" (what numpy, pandas and gnuplot read).  A field is quoted when it holds a
 * comma, a double quote, a CR or a LF, or starts or ends with a space; quotes are doubled.
 * Every function returns 0, or -1 if the stream has an error.
 */
#ifndef SISR_CSVOUT_H
#define SISR_CSVOUT_H

#include <stddef.h>
#include <stdio.h>

/* One field each, without separator or line end. */
int csv_string(FILE *out, const char *s); /* NULL: an empty field */
int csv_double(FILE *out, double v);

/* A line of n names. */
int csv_header(FILE *out, const char *const *names, size_t n);

/* A line: label first unless it is NULL, then n numbers. */
int csv_row(FILE *out, const char *label, const double *v, size_t n);

#endif /* SISR_CSVOUT_H */
