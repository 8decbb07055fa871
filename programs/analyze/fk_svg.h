/*
 * fk_svg.h - the picture of sisr-analyze fk-error (cmd_fk_error.c): where the world-space
 * error of a decoded clip goes.
 *
 * One standalone SVG document, two panels under a title:
 *   left   the original's stick figure at the frame of the largest error, projected onto
 *          the x-y plane (BVH's Y is up; the z-y plane when the figure is flat in x), each
 *          bone (parent -> child) coloured by its child node's largest error over the clip
 *          on a ramp from blue (0) to red (the bound, or the clip's largest error without
 *          one; beyond the bound: dark red), a dot per node, the worst node ringed and
 *          labelled, and a legend bar with its numbers;
 *   right  the largest error over all nodes, per frame, as a polyline (long clips: the
 *          lowest and highest value of each pixel column), with a dashed line at the bound,
 *          the worst frame marked, ticked axes and their labels.
 * Every bone is one <line class="bone">, and nothing else has that class.
 *
 * The output depends only on the data: numbers are written with '.' whatever the locale.
 */
#ifndef SISR_ANALYZE_FK_SVG_H
#define SISR_ANALYZE_FK_SVG_H

#include <stddef.h>
#include <stdio.h>

typedef struct {
    const char *title;            /* the first line, e.g. "walk.bvh vs walk.sisr" */
    const char *summary;          /* the second line (the report's summary) */
    int nnodes;
    const int *parent;            /* nnodes; -1 for a ROOT */
    const char *const *names;     /* nnodes, as the report prints them ("Hips", "Head/End") */
    const double *pos;            /* 3 * nnodes: the original's world positions (x, y, z) at
                                     worst_frame */
    const double *node_max;       /* nnodes: each node's largest error over the clip */
    int worst_node;
    size_t worst_frame;
    const double *frame_max;      /* frames: the largest error over the nodes, per frame */
    size_t frames;
    double bound;                 /* file units; 0: none */
} fk_svg_data;

/* Writes the document to out; 0, or -1 on a write error (the stream is flushed to find
 * out) or when out of memory. */
int fk_svg_write(FILE *out, const fk_svg_data *d);

/* A number as text with '.' for the decimal point whatever the locale: printf's "%.*g" with
 * prec significant digits (1..17), a short exponent (1e-05 -> 1e-5), never "-0". */
typedef struct {
    char s[40];
} fk_num;
fk_num fk_fmt(double v, int prec);

#endif
