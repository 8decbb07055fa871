/*
 * cmd_segments.c - sisr-analyze segments: the action segments of a clip found by the
 * jerk-envelope segmentation (lib/compress/segment.h, paper section 4), as a table, and with --svg
 * a plot like the paper's Fig. 2: every active joint's jerk envelope (each scaled to its own
 * peak away from the clip's ends; the plot is cut at 1.2) with the cuts.
 */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"
#include "svgplot.h"

static void help(void)
{
    fputs("Usage: sisr-analyze segments [OPTION]... FILE.bvh\n"
          "The action segments of a clip: one per action instance (a step, a punch), cut where\n"
          "the jerk envelopes of the joints peak together.\n\n"
          "  -o, --output FILE   write the table to FILE instead of standard output\n"
          "      --svg FILE      also plot the envelopes and the cuts as SVG\n"
          "  -h, --help          display this help and exit\n", stdout);
}

/* The plot: x in seconds, one line per active joint (at most 1500 points each). */
static int write_svg(const char *path, const an_clip *c, const sisr_x_segments *r)
{
    if (!r->env) {
        an_error("%s: %zu frames: too short for envelopes, no plot written", c->name, c->n);
        return -1;
    }
    char title[512];
    snprintf(title, sizeof title, "%s: jerk envelopes of the %d active joints, %d cuts", c->name,
             r->nactive, r->ncuts);
    svgplot *p = svgplot_new(title, "time (s)", "envelope / its peak", 0, 0);
    size_t step = c->n > 1500 ? (c->n + 1499) / 1500 : 1, m = (c->n + step - 1) / step;
    double *x = malloc(m * sizeof *x), *y = malloc(m * sizeof *y);
    int rc = p && x && y ? 0 : -1;
    for (size_t i = 0; i < m; i++) x[i] = (double)(i * step) * c->h.frame_time;
    for (int s = 0; s < r->nseries && rc == 0; s++) {
        if (!r->active[s]) continue;
        const double *e = r->env + (size_t)s * c->n;
        /* scaled to the peak away from the clip's ends (where no cut can be, and where the
         * T-pose first frame of many files makes a jerk far above the motion's) */
        double peak = 0;
        size_t edge = (size_t)(0.25 / c->h.frame_time);
        if (2 * edge >= c->n) edge = 0;
        for (size_t t = edge; t < c->n - edge; t++)
            if (e[t] > peak) peak = e[t];
        for (size_t i = 0; i < m; i++) y[i] = peak > 0 ? e[i * step] / peak : 0;
        rc = svgplot_series(p, NULL, x, y, m, SVGPLOT_LINE);
    }
    if (rc == 0) rc = svgplot_range(p, 0.0, (double)(c->n - 1) * c->h.frame_time, 0.0, 1.2);
    for (int k = 0; k < r->ncuts && rc == 0; k++)
        rc = svgplot_vline(p, r->cuts[k] * c->h.frame_time, k == 0 ? "cut" : NULL);
    an_out o;
    if (rc != 0) an_error("out of memory");
    else if (an_out_open(&o, path) == 0) {
        if (svgplot_write(p, o.f, 1000, 420) != 0) {
            an_error("%s: write error", path);
            an_out_abandon(&o);
            rc = -1;
        } else {
            rc = an_out_close(&o);
        }
    } else {
        rc = -1;
    }
    svgplot_free(p);
    free(x);
    free(y);
    return rc;
}

int cmd_segments(int argc, char **argv)
{
    static const struct option lo[] = {{"output", 1, 0, 'o'}, {"svg", 1, 0, 's'}, {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
    const char *out_path = NULL, *svg_path = NULL;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:h", lo, NULL)) != -1) {
        switch (opt) {
        case 'o': out_path = optarg; break;
        case 's': svg_path = optarg; break;
        case 'h': help(); return 0;
        default: return an_usage_error("segments", "bad option");
        }
    }
    if (argc - optind != 1) return an_usage_error("segments", "expected one BVH file");
    an_clipset set = {0};
    if (an_load(&set, argv + optind, 1) != 0) {
        an_clipset_free(&set);
        return 1;
    }
    if (set.n != 1) {
        an_clipset_free(&set);
        return an_usage_error("segments", "expected one clip, '%s' holds %zu", argv[optind], set.n);
    }
    const an_clip *c = &set.v[0];
    sisr_x_seg_params sp;
    sisr_x_seg_defaults(&sp);
    sp.keep_env = 1;
    sisr_x_segments r;
    int rc = sisr_x_segment(&c->h, c->frames, c->n, &sp, &r);
    int ret = 1;
    an_out o;
    if (rc != SISR_OK) {
        an_error("%s: %s", c->name, sisr_error_name(rc));
    } else if (an_out_open(&o, out_path) == 0) {
        double ft = c->h.frame_time;
        fprintf(o.f, "# %s: %zu frames at %.4g fps, %d joints with rotations (%d active), %d cuts, "
                     "%d segments; average instance %.1f frames (%.3f s)\n",
                c->name, c->n, 1.0 / ft, r.nseries, r.nactive, r.ncuts, r.nsegs, r.avg_len,
                r.avg_len * ft);
        fprintf(o.f, "%7s %8s %8s %8s %10s %10s %s\n", "segment", "start", "end", "frames", "start_s",
                "duration_s", "kind");
        for (int s = 0; s < r.nsegs; s++) {
            const sisr_x_seg_segment *g = &r.segs[s];
            const char *kind = s == 0 || s == r.nsegs - 1 ? "partial" : "whole";
            fprintf(o.f, "%7d %8d %8d %8d %10.3f %10.3f %s\n", s + 1, g->start, g->end, g->len,
                    g->start * ft, g->len * ft, kind);
        }
        ret = an_out_close(&o) == 0 ? 0 : 1;
        if (ret == 0 && svg_path && write_svg(svg_path, c, &r) != 0) ret = 1;
    }
    sisr_x_segments_free(&r);
    an_clipset_free(&set);
    return ret;
}
