/*
 * svgplot_demo.c - development tool (`make experiments` builds it): draws the kinds of plot
 * the inspection and benchmark output use, with synthetic data, to look at
 * programs/common/svgplot.c.
 *
 *   make experiments
 *   build/tools/svgplot_demo [DIR]   (DIR defaults to svgdemo, created if missing)
 *   cd svgdemo && for f in *.svg; do rsvg-convert "$f" -o "${f%.svg}.png"; done
 *
 * bases.svg        15 basis functions (Gaussian-windowed sinusoids, 100 samples) in a 5x3 grid
 *                  sharing one y range, as the paper's Fig. 5 (a)
 * activations.svg  two joints' activations as stems, with two segment cuts, as Fig. 1
 * loglog.svg       ratio against max error on log axes, 3 series (one with a NaN and a 0)
 * edge.svg         an empty plot, a title that needs escaping, a constant series
 */
#define _POSIX_C_SOURCE 200809L /* mkdir */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "svgplot.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static int save(const char *dir, const char *name, svgplot *const *plots, int n, int cols,
                int w, int h)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        perror(path);
        return -1;
    }
    int rc = n == 1 && cols == 1 ? svgplot_write(plots[0], f, w, h)
                                 : svgplot_grid_write(plots, n, cols, f, w, h);
    if (fclose(f) != 0) rc = -1;
    if (rc != 0) fprintf(stderr, "svgplot_demo: writing %s failed\n", path);
    else printf("%s\n", path);
    return rc;
}

static int bases(const char *dir)
{
    svgplot *p[15] = {0};
    double b[100];
    int rc = 0;
    for (int k = 0; k < 15; k++) {
        char title[32];
        double f = 0.5 + 0.25 * k, sigma = 12 + 2 * (k % 5), norm = 0;
        for (int t = 0; t < 100; t++) {
            double g = exp(-0.5 * pow((t - 50) / sigma, 2));
            b[t] = g * sin(2 * M_PI * f * (t - 50) / 100 + 0.4 * k);
            norm += b[t] * b[t];
        }
        for (int t = 0; t < 100; t++) b[t] /= sqrt(norm);
        snprintf(title, sizeof title, "basis %d", k + 1);
        p[k] = svgplot_new(title, "frame", NULL, 0, 0);
        if (p[k] == NULL || svgplot_series(p[k], NULL, NULL, b, 100, SVGPLOT_LINE) != 0 ||
            svgplot_range(p[k], 0, 99, -0.4, 0.4) != 0)
            rc = -1;
    }
    if (rc == 0) rc = save(dir, "bases.svg", p, 15, 5, 220, 150);
    for (int k = 0; k < 15; k++) svgplot_free(p[k]);
    return rc;
}

static int activations(const char *dir)
{
    const double t1[] = {35, 118, 201, 290, 377, 455, 540};
    const double w1[] = {0.8, 1.1, 0.95, 0.4, 1.3, 1.0, 0.7};
    const double t2[] = {60, 143, 228, 310, 402, 480, 566};
    const double w2[] = {0.5, 0.6, 0.55, 0.9, 0.35, 0.6, 0.5};
    svgplot *p = svgplot_new("Activations of two joints", "frame", "weight", 0, 0);
    int rc = p == NULL || svgplot_series(p, "left hip", t1, w1, 7, SVGPLOT_STEMS) != 0 ||
             svgplot_series(p, "left knee", t2, w2, 7, SVGPLOT_STEMS) != 0 ||
             svgplot_vline(p, 250, "cut 1 (walk | run)") != 0 ||
             svgplot_vline(p, 262, "cut 2") != 0 || svgplot_range(p, 0, 600, NAN, NAN) != 0;
    if (!rc) rc = save(dir, "activations.svg", &p, 1, 1, 720, 300);
    svgplot_free(p);
    return rc ? -1 : 0;
}

static int loglog(const char *dir)
{
    const double err[] = {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2};
    double sisr[9], order2[9], xz[9];
    for (int i = 0; i < 9; i++) {
        sisr[i] = 6 * pow(err[i] / 0.005, 0.55);
        order2[i] = 4.5 * pow(err[i] / 0.005, 0.5);
        xz[i] = 4.1 + 0.01 * i;
    }
    order2[4] = NAN; /* a gap in the line */
    sisr[0] = 0;     /* not positive: skipped on a log axis */
    svgplot *p = svgplot_new("Compression ratio against max error", "max error (deg)",
                             "ratio (BVH / compressed)", 1, 1);
    int rc = p == NULL || svgplot_series(p, "sisr", err, sisr, 9, SVGPLOT_LINE) != 0 ||
             svgplot_series(p, "order-2 predictor", err, order2, 9, SVGPLOT_LINE) != 0 ||
             svgplot_series(p, "xz -9 (lossless)", err, xz, 9, SVGPLOT_MARKERS) != 0;
    if (!rc) rc = save(dir, "loglog.svg", &p, 1, 1, 560, 400);
    svgplot_free(p);
    return rc ? -1 : 0;
}

static int edge(const char *dir)
{
    const double c[] = {5, 5, 5, 5};
    svgplot *p[3] = {svgplot_new("empty", "x (s)", "y (m)", 0, 0),
                     svgplot_new("<tag> & \"quotes\" 'x' \xc3\xa9", "a < b", NULL, 0, 0),
                     svgplot_new("constant 5, log y", NULL, NULL, 0, 1)};
    int rc = p[0] == NULL || p[1] == NULL || p[2] == NULL ||
             svgplot_series(p[1], "a&b", NULL, c, 4, SVGPLOT_MARKERS) != 0 ||
             svgplot_series(p[1], "<c>", NULL, c, 2, SVGPLOT_LINE) != 0 ||
             svgplot_series(p[2], NULL, NULL, c, 4, SVGPLOT_LINE) != 0;
    if (!rc) rc = save(dir, "edge.svg", p, 3, 3, 260, 180);
    for (int i = 0; i < 3; i++) svgplot_free(p[i]);
    return rc ? -1 : 0;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "svgdemo";
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        perror(dir);
        return 1;
    }
    int rc = bases(dir) | activations(dir) | loglog(dir) | edge(dir);
    return rc ? 1 : 0;
}
