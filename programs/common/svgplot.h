/*
 * svgplot.h - a small SVG line-plot writer for inspection output and benchmark plots.
 *
 *   svgplot *p = svgplot_new("basis 3", "frame", "angle (deg)", 0, 0);
 *   svgplot_series(p, "b3", NULL, y, 100, SVGPLOT_LINE);     x NULL: x = 0, 1, ..., n-1
 *   svgplot_vline(p, 412, "cut");
 *   svgplot_write(p, stdout, 640, 400);
 *   svgplot_free(p);
 *
 * Axes get 1-2-5 ticks (decades on log axes) and, unless fixed with svgplot_range, a range
 * around the data and the vertical lines, widened to a whole tick step (on a log axis, to the
 * next 1, 2 or 5 x 10^k).  Points with a NaN or infinite coordinate, or a non-positive one on
 * a log axis, are skipped and break the line.
 * There is a legend when more than one series has a name; it, the title and every label sit
 * outside the plot area, so nothing covers data.  Text is XML-escaped (labels are expected in
 * UTF-8; control characters and malformed UTF-8 bytes become '?').
 *
 * The output depends only on the calls made: the same calls give the same bytes, whatever the
 * locale (numbers are written with '.' even under a LC_NUMERIC that says ',').
 * Only libc and libm.
 */
#ifndef SISR_SVGPLOT_H
#define SISR_SVGPLOT_H

#include <stddef.h>
#include <stdio.h>

enum svgplot_style {
    SVGPLOT_LINE = 0,    /* a polyline */
    SVGPLOT_MARKERS = 1, /* a dot per point, no line */
    SVGPLOT_STEMS = 2    /* a vertical stem per point from y = 0 (the bottom on a log y axis) */
};

typedef struct svgplot svgplot;

/* Any text may be NULL or "" (left out).  Units belong in the labels: "error (deg)".
 * NULL only when out of memory. */
svgplot *svgplot_new(const char *title, const char *xlabel, const char *ylabel, int log_x,
                     int log_y);

/* Adds a series; x and y are copied.  x NULL means x[i] = i.  name NULL or "" keeps the series
 * out of the legend.  Series are drawn in order, each in the next colour of a fixed palette.
 * Returns 0, or -1 (bad argument, out of memory). */
int svgplot_series(svgplot *p, const char *name, const double *x, const double *y, size_t n,
                   int style);

/* A dashed vertical line across the plot area at x (e.g. a segment cut), with an optional label
 * above the plot area.  Returns 0, or -1. */
int svgplot_vline(svgplot *p, double x, const char *label);

/* Fixes the shown range of either axis; NaN leaves that end automatic.  Small multiples that
 * must be compared share a range this way.  Returns -1 if lo >= hi, or a log-axis end <= 0. */
int svgplot_range(svgplot *p, double xmin, double xmax, double ymin, double ymax);

/* One standalone SVG document of width x height pixels (each 32..100000).  Returns 0, or -1
 * on a bad argument or a write error (the stream is flushed to find out). */
int svgplot_write(const svgplot *p, FILE *out, int width, int height);

/* Small multiples: the plots in rows of cols cells of cell_w x cell_h, left to right, top to
 * bottom, in one SVG document.  A NULL entry leaves its cell empty.  Returns 0, or -1. */
int svgplot_grid_write(svgplot *const *plots, int nplots, int cols, FILE *out, int cell_w,
                       int cell_h);

void svgplot_free(svgplot *p);

/* The tick values the axes use: at most max_ticks (2..64) values in [lo, hi], written to
 * ticks[].  Linear: multiples of the smallest step 1, 2 or 5 x 10^k that gives no more than
 * max_ticks.  Log (lo > 0): powers of ten (every k-th when there are too many decades); when
 * fewer than three powers of ten are in range, the 1, 2, 5 x 10^k values if at least 2 and at
 * most max_ticks of them are, else (under two powers of ten) linear ticks.  Returns the count,
 * 0 for a bad range (not finite, lo >= hi, lo <= 0 on a log axis). */
int svgplot_ticks(double lo, double hi, int log_axis, int max_ticks, double *ticks);
#define SVGPLOT_MAX_TICKS 64 /* max_ticks is capped at this */

/* The colours of series 0..9 (Tableau 10); series 10 on repeat them dashed. */
extern const char *const svgplot_palette[10];

#endif /* SISR_SVGPLOT_H */
