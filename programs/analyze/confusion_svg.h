/*
 * confusion_svg.h - a confusion matrix as an SVG picture (paper Fig. 6): one cell per (true,
 * predicted) class pair, shaded by the fraction of the true class's items it holds, with the
 * count and the percentage written in it.  Same calls, same bytes (numbers in the C locale).
 */
#ifndef SISR_ANALYZE_CONFUSION_SVG_H
#define SISR_ANALYZE_CONFUSION_SVG_H

#include <stdio.h>

/* counts[t * n + p]: items of true class t predicted as p.  Returns 0 or -1 (write error). */
int confusion_svg_write(FILE *out, const char *title, const char *const *names, int n,
                        const long *counts);

#endif
