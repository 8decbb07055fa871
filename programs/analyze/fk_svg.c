/*
 * fk_svg.c - the picture of sisr-analyze fk-error (fk_svg.h).
 *
 * 1000 x 486 pixels: the title and summary (two lines) at the top, the figure panel (with its legend
 * bar) on the left, the error-over-time plot on the right.  Plain SVG 1.1, no script, no
 * external reference; text in a generic sans-serif.
 */
#include "fk_svg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "svgplot.h" /* svgplot_ticks */

#define W 1000
#define H 486
/* the figure's box */
#define FIG_X 16.0
#define FIG_Y 94.0
#define FIG_W 330.0
#define FIG_H 350.0
/* the legend bar, right of the figure */
#define LEG_X 368.0
#define LEG_Y 112.0
#define LEG_W 12.0
#define LEG_H 300.0
/* the plot area of the right panel */
#define PL_X 520.0
#define PL_Y 94.0
#define PL_W 455.0
#define PL_H 330.0

#define COL_BEYOND "#67000d" /* a node beyond the bound */
#define COL_LINE "#1f77b4"
#define COL_BOUND "#d62728"

/* ------------------------------------------------------------------ numbers and text */

/* snprintf writes the locale's decimal point (perhaps ',' or several bytes): every byte that
 * cannot be part of a C-locale number is taken for it, and one run of them becomes one '.'. */
static fk_num c_locale(const char *raw)
{
    fk_num r;
    size_t o = 0;
    int in_exp = 0, exp_digits = 0, point = 0;
    for (const char *c = raw; *c && o + 1 < sizeof r.s; c++) {
        if (*c >= '0' && *c <= '9') {
            if (in_exp && !exp_digits && *c == '0' && c[1] >= '0' && c[1] <= '9') continue; /* e-05 */
            if (in_exp) exp_digits = 1;
            r.s[o++] = *c;
            point = 0;
        } else if (*c == 'e' || *c == 'E') {
            in_exp = 1;
            r.s[o++] = 'e';
        } else if (*c == '-') {
            r.s[o++] = '-';
        } else if (*c == '+') {
            continue; /* e+06 -> e6 */
        } else if (!point) {
            r.s[o++] = '.';
            point = 1;
        }
    }
    r.s[o] = '\0';
    if (strcmp(r.s, "-0") == 0) strcpy(r.s, "0");
    return r;
}

fk_num fk_fmt(double v, int prec)
{
    char raw[64];
    if (isnan(v)) return (fk_num){"nan"};
    if (isinf(v)) return v > 0 ? (fk_num){"inf"} : (fk_num){"-inf"};
    if (v == 0.0) v = 0.0; /* -0 */
    if (prec < 1) prec = 1;
    if (prec > 17) prec = 17;
    snprintf(raw, sizeof raw, "%.*g", prec, v);
    return c_locale(raw);
}

/* A coordinate: two decimals at most, trailing zeros dropped, clamped far outside the page. */
static fk_num px(double v)
{
    char raw[64];
    if (!isfinite(v)) v = 0.0;
    if (v > 1e6) v = 1e6;
    if (v < -1e6) v = -1e6;
    snprintf(raw, sizeof raw, "%.2f", v);
    fk_num r = c_locale(raw);
    if (strchr(r.s, '.')) {
        size_t n = strlen(r.s);
        while (n > 0 && r.s[n - 1] == '0') r.s[--n] = '\0';
        if (n > 0 && r.s[n - 1] == '.') r.s[--n] = '\0';
    }
    if (strcmp(r.s, "-0") == 0) strcpy(r.s, "0");
    return r;
}

/* Text as XML character data or attribute value (UTF-8 passes; control bytes become '?'). */
static void put_text(FILE *out, const char *s)
{
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        switch (c) {
        case '&': fputs("&amp;", out); break;
        case '<': fputs("&lt;", out); break;
        case '>': fputs("&gt;", out); break;
        case '"': fputs("&quot;", out); break;
        case '\'': fputs("&apos;", out); break;
        default: fputc(c < 0x20 || c == 0x7F ? '?' : c, out);
        }
    }
}

/* Bytes that are not well-formed UTF-8 would make the document ill-formed: a copy with each
 * of them replaced by '?'. */
static char *clean_utf8(const char *s)
{
    size_t n = strlen(s ? s : "");
    char *d = malloc(n + 1);
    if (!d) return NULL;
    const unsigned char *p = (const unsigned char *)(s ? s : "");
    size_t o = 0;
    while (*p) {
        size_t len = p[0] < 0x80 ? 1 : p[0] >= 0xC2 && p[0] <= 0xDF ? 2 : p[0] >= 0xE0 && p[0] <= 0xEF ? 3
                                                      : p[0] >= 0xF0 && p[0] <= 0xF4 ? 4 : 0;
        for (size_t i = 1; i < len; i++)
            if ((p[i] & 0xC0) != 0x80) len = 0;
        if (len == 0) {
            d[o++] = '?';
            p++;
        } else {
            memcpy(d + o, p, len);
            o += len;
            p += len;
        }
    }
    d[o] = '\0';
    return d;
}

static void text(FILE *out, double x, double y, int size, const char *anchor, const char *extra,
                 const char *s)
{
    fprintf(out, "<text x=\"%s\" y=\"%s\" font-size=\"%d\"", px(x).s, px(y).s, size);
    if (anchor) fprintf(out, " text-anchor=\"%s\"", anchor);
    if (extra) fprintf(out, " %s", extra);
    fputc('>', out);
    put_text(out, s);
    fputs("</text>\n", out);
}

/* A label that reads over lines: the same text drawn first as a white outline (SVG 1.1 has
 * no paint-order).  bold: in bold; fill: its colour (NULL: black). */
static void label(FILE *out, double x, double y, int size, const char *anchor, int bold, const char *fill,
                  const char *s)
{
    char a[160];
    const char *b = bold ? "font-weight=\"bold\" " : "";
    snprintf(a, sizeof a, "%sfill=\"white\" stroke=\"white\" stroke-width=\"4\" stroke-linejoin=\"round\"", b);
    text(out, x, y, size, anchor, a, s);
    snprintf(a, sizeof a, "%sfill=\"%s\"", b, fill ? fill : "black");
    text(out, x, y, size, anchor, a, s);
}

/* ------------------------------------------------------------------ colour */

/* Blue at 0, teal, amber, red at 1 (interpolated in sRGB between the stops); beyond 1 dark
 * red. */
static const unsigned char ramp[4][3] = {{0x3b, 0x4c, 0xc0}, {0x1f, 0xa1, 0x87}, {0xe6, 0xab, 0x02},
                                         {0xd6, 0x27, 0x28}};

static void colour(double t, char out[8])
{
    if (t > 1.0) {
        strcpy(out, COL_BEYOND);
        return;
    }
    if (!(t > 0.0)) t = 0.0;
    double s = t * 3.0;
    int k = (int)s;
    if (k > 2) k = 2;
    double f = s - k;
    int rgb[3];
    for (int i = 0; i < 3; i++) rgb[i] = (int)lround(ramp[k][i] + f * (ramp[k + 1][i] - ramp[k][i]));
    snprintf(out, 8, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
}

/* ------------------------------------------------------------------ axes */

/* Ticks of [0, target] and the end they make: the smallest tick step multiple >= target. */
static int ticks_to(double target, double *ticks, double *hi)
{
    if (!(target > 0)) target = 1.0;
    int n = svgplot_ticks(0.0, target, 0, 6, ticks);
    if (n < 2) {
        ticks[0] = 0.0;
        ticks[1] = target;
        *hi = target;
        return 2;
    }
    double step = ticks[1] - ticks[0];
    if (ticks[n - 1] < target * (1 - 1e-12) && n < SVGPLOT_MAX_TICKS) {
        ticks[n] = ticks[n - 1] + step;
        n++;
    }
    *hi = ticks[n - 1] > target ? ticks[n - 1] : target;
    return n;
}

/* ------------------------------------------------------------------ the panels */

/* The stick figure and its legend. */
static int figure(FILE *out, const fk_svg_data *d, double scale)
{
    int n = d->nnodes;
    /* the plane: x-y unless the figure is flat in x (its x extent under 1 % of its largest) */
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) lo[a] = hi[a] = n > 0 ? d->pos[a] : 0.0;
    for (int k = 0; k < n; k++)
        for (int a = 0; a < 3; a++) {
            double v = d->pos[3 * k + a];
            if (v < lo[a]) lo[a] = v;
            if (v > hi[a]) hi[a] = v;
        }
    double ext[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    double biggest = fmax(ext[0], fmax(ext[1], ext[2]));
    int ua = ext[0] < 0.01 * biggest && ext[2] > ext[0] ? 2 : 0; /* horizontal axis: x or z */
    double du = ext[ua], dv = ext[1];
    double s = 1.0;
    if (du > 0 || dv > 0) {
        double sx = du > 0 ? (FIG_W - 40) / du : INFINITY, sy = dv > 0 ? (FIG_H - 64) / dv : INFINITY;
        s = fmin(sx, sy);
    }
    double uc = 0.5 * (lo[ua] + hi[ua]), vc = 0.5 * (lo[1] + hi[1]);
    double cx = FIG_X + FIG_W / 2, cy = FIG_Y + FIG_H / 2;
    double *X = malloc((size_t)(n ? n : 1) * sizeof *X), *Y = malloc((size_t)(n ? n : 1) * sizeof *Y);
    int *order = malloc((size_t)(n ? n : 1) * sizeof *order);
    if (!X || !Y || !order) {
        free(X);
        free(Y);
        free(order);
        return -1;
    }
    for (int k = 0; k < n; k++) {
        X[k] = cx + (d->pos[3 * k + ua] - uc) * s;
        Y[k] = cy - (d->pos[3 * k + 1] - vc) * s;
    }
    char buf[200];
    snprintf(buf, sizeof buf, "the figure at frame %zu (%s-y plane)", d->worst_frame, ua == 2 ? "z" : "x");
    text(out, FIG_X, FIG_Y - 10, 12, NULL, NULL, buf);
    fprintf(out, "<rect x=\"%s\" y=\"%s\" width=\"%s\" height=\"%s\" fill=\"#fafafa\" stroke=\"#ddd\"/>\n",
            px(FIG_X).s, px(FIG_Y).s, px(FIG_W).s, px(FIG_H).s);

    /* bones, the smaller errors first so that the worst are on top (ties: file order) */
    for (int k = 0; k < n; k++) order[k] = k;
    for (int i = 1; i < n; i++) { /* insertion sort: stable, and skeletons are small */
        int v = order[i], j = i;
        while (j > 0 && d->node_max[order[j - 1]] > d->node_max[v]) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = v;
    }
    fputs("<g stroke-width=\"3\" stroke-linecap=\"round\">\n", out);
    for (int i = 0; i < n; i++) {
        int k = order[i], p = d->parent[k];
        if (p < 0) continue;
        char c[8];
        colour(d->node_max[k] / scale, c);
        fprintf(out, "<line class=\"bone\" x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\" stroke=\"%s\"><title>",
                px(X[p]).s, px(Y[p]).s, px(X[k]).s, px(Y[k]).s, c);
        put_text(out, d->names[k]);
        fprintf(out, ": %s</title></line>\n", fk_fmt(d->node_max[k], 4).s);
    }
    fputs("</g>\n<g stroke=\"#333\" stroke-width=\"0.8\">\n", out);
    for (int k = 0; k < n; k++) {
        char c[8];
        colour(d->node_max[k] / scale, c);
        fprintf(out, "<circle cx=\"%s\" cy=\"%s\" r=\"2.6\" fill=\"%s\"/>\n", px(X[k]).s, px(Y[k]).s, c);
    }
    fputs("</g>\n", out);
    if (d->worst_node >= 0 && d->worst_node < n) {
        int w = d->worst_node;
        fprintf(out, "<circle cx=\"%s\" cy=\"%s\" r=\"7\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.5\"/>\n",
                px(X[w]).s, px(Y[w]).s);
        snprintf(buf, sizeof buf, "%s", d->names[w]);
        double tw = 7.3 * (double)strlen(buf); /* about, in bold 12 px */
        double top = cy - 0.5 * dv * s, bottom = cy + 0.5 * dv * s, lx, ly;
        const char *anchor;
        if (Y[w] >= bottom - 0.25 * dv * s || Y[w] <= top + 0.25 * dv * s) {
            /* a foot or a head: below or above it, centred (kept in the box) */
            anchor = "middle";
            lx = fmin(fmax(X[w], FIG_X + 4 + tw / 2), FIG_X + FIG_W - 4 - tw / 2);
            ly = Y[w] >= cy ? Y[w] + 22 : Y[w] - 12;
        } else { /* away from the middle of the figure, if it fits in the box there */
            int right = X[w] >= cx ? X[w] + 10 + tw <= FIG_X + FIG_W : !(X[w] - 10 - tw >= FIG_X);
            anchor = right ? "start" : "end";
            lx = X[w] + (right ? 10 : -10);
            ly = Y[w] + 4;
        }
        label(out, lx, ly, 12, anchor, 1, NULL, buf);
    }

    /* the legend bar: the ramp from 0 (bottom) to scale (top) */
    fputs("<defs><linearGradient id=\"ramp\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">", out);
    for (int k = 0; k < 4; k++)
        fprintf(out, "<stop offset=\"%s\" stop-color=\"#%02x%02x%02x\"/>", px(k / 3.0).s, ramp[k][0],
                ramp[k][1], ramp[k][2]);
    fputs("</linearGradient></defs>\n", out);
    text(out, LEG_X - 4, LEG_Y - 22, 11, NULL, NULL, "largest error");
    text(out, LEG_X - 4, LEG_Y - 9, 11, NULL, NULL, d->bound > 0 ? "(units; top: bound)" : "(units; top: clip max)");
    fprintf(out, "<rect x=\"%s\" y=\"%s\" width=\"%s\" height=\"%s\" fill=\"url(#ramp)\" stroke=\"#666\"/>\n",
            px(LEG_X).s, px(LEG_Y).s, px(LEG_W).s, px(LEG_H).s);
    double t[SVGPLOT_MAX_TICKS];
    int nt = svgplot_ticks(0.0, scale, 0, 6, t);
    for (int i = 0; i < nt; i++) {
        double y = LEG_Y + LEG_H - t[i] / scale * LEG_H;
        fprintf(out, "<line x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\" stroke=\"#666\"/>\n", px(LEG_X + LEG_W).s,
                px(y).s, px(LEG_X + LEG_W + 3).s, px(y).s);
        if (LEG_Y + LEG_H - y < LEG_H - 12 || t[i] == scale) /* not over the top label */
            text(out, LEG_X + LEG_W + 5, y + 4, 10, NULL, NULL, fk_fmt(t[i], 4).s);
    }
    if (nt == 0 || t[nt - 1] < scale) text(out, LEG_X + LEG_W + 5, LEG_Y + 4, 10, NULL, NULL, fk_fmt(scale, 4).s);
    int beyond = 0;
    for (int k = 0; k < n; k++) beyond |= d->bound > 0 && d->node_max[k] > d->bound;
    if (beyond) {
        fprintf(out, "<rect x=\"%s\" y=\"%s\" width=\"%s\" height=\"12\" fill=\"%s\" stroke=\"#666\"/>\n",
                px(LEG_X).s, px(LEG_Y + LEG_H + 10).s, px(LEG_W).s, COL_BEYOND);
        text(out, LEG_X + LEG_W + 5, LEG_Y + LEG_H + 20, 10, NULL, NULL, "> bound");
    }
    free(X);
    free(Y);
    free(order);
    return 0;
}

/* The largest error per frame. */
static void timeline(FILE *out, const fk_svg_data *d)
{
    size_t n = d->frames;
    double ymax = 0;
    for (size_t f = 0; f < n; f++)
        if (d->frame_max[f] > ymax) ymax = d->frame_max[f];
    double yt[SVGPLOT_MAX_TICKS + 1], xt[SVGPLOT_MAX_TICKS + 1], yhi, xhi;
    int nyt = ticks_to(fmax(ymax, d->bound) * 1.05, yt, &yhi);
    double xlast = n > 1 ? (double)(n - 1) : 1.0;
    /* whole frames: no more ticks than frames, so that the step is at least 1 */
    int nxt = svgplot_ticks(0.0, xlast, 0, xlast + 1 < 8 ? (int)xlast + 1 : 8, xt);
    xhi = xlast;
#define XP(v) (PL_X + (v) / xhi * PL_W)
#define YP(v) (PL_Y + PL_H - (v) / yhi * PL_H)
    text(out, PL_X, PL_Y - 10, 12, NULL, NULL, "the largest error over all nodes, per frame");
    /* grid, frame, ticks */
    fputs("<g stroke=\"#e5e5e5\">\n", out);
    for (int i = 0; i < nyt; i++)
        fprintf(out, "<line x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\"/>\n", px(PL_X).s, px(YP(yt[i])).s,
                px(PL_X + PL_W).s, px(YP(yt[i])).s);
    fputs("</g>\n", out);
    fprintf(out, "<rect x=\"%s\" y=\"%s\" width=\"%s\" height=\"%s\" fill=\"none\" stroke=\"#333\"/>\n",
            px(PL_X).s, px(PL_Y).s, px(PL_W).s, px(PL_H).s);
    fputs("<g stroke=\"#333\">\n", out);
    for (int i = 0; i < nyt; i++)
        fprintf(out, "<line x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\"/>\n", px(PL_X - 4).s, px(YP(yt[i])).s,
                px(PL_X).s, px(YP(yt[i])).s);
    for (int i = 0; i < nxt; i++)
        fprintf(out, "<line x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\"/>\n", px(XP(xt[i])).s, px(PL_Y + PL_H).s,
                px(XP(xt[i])).s, px(PL_Y + PL_H + 4).s);
    fputs("</g>\n", out);
    for (int i = 0; i < nyt; i++) text(out, PL_X - 7, YP(yt[i]) + 4, 11, "end", NULL, fk_fmt(yt[i], 4).s);
    for (int i = 0; i < nxt; i++) text(out, XP(xt[i]), PL_Y + PL_H + 17, 11, "middle", NULL, fk_fmt(xt[i], 6).s);
    text(out, PL_X + PL_W / 2, PL_Y + PL_H + 36, 12, "middle", NULL, "frame");
    {
        double x = PL_X - 52, y = PL_Y + PL_H / 2;
        char tr[128];
        snprintf(tr, sizeof tr, "transform=\"rotate(-90 %s %s)\"", px(x).s, px(y).s);
        text(out, x, y, 12, "middle", tr, "max world-space error (file units)");
    }
    /* the data: every frame, or per pixel column its lowest and highest value in frame order */
    fprintf(out, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.2\" stroke-linejoin=\"round\" points=\"",
            COL_LINE);
    size_t cols = (size_t)PL_W;
    if (n <= 2 * cols) {
        for (size_t f = 0; f < n; f++)
            fprintf(out, "%s%s,%s", f ? " " : "", px(XP((double)f)).s, px(YP(d->frame_max[f])).s);
    } else {
        int first = 1;
        for (size_t c = 0; c < cols; c++) {
            size_t a = c * n / cols, b = (c + 1) * n / cols, imin = a, imax = a;
            for (size_t f = a; f < b; f++) {
                if (d->frame_max[f] < d->frame_max[imin]) imin = f;
                if (d->frame_max[f] > d->frame_max[imax]) imax = f;
            }
            size_t p[2] = {imin < imax ? imin : imax, imin < imax ? imax : imin};
            for (int k = 0; k < (p[0] == p[1] ? 1 : 2); k++) {
                fprintf(out, "%s%s,%s", first ? "" : " ", px(XP((double)p[k])).s, px(YP(d->frame_max[p[k]])).s);
                first = 0;
            }
        }
    }
    fputs("\"/>\n", out);
    char buf[160];
    if (d->bound > 0) {
        fprintf(out, "<line x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\" stroke=\"%s\" stroke-width=\"1.2\" "
                     "stroke-dasharray=\"6 4\"/>\n",
                px(PL_X).s, px(YP(d->bound)).s, px(PL_X + PL_W).s, px(YP(d->bound)).s, COL_BOUND);
        snprintf(buf, sizeof buf, "bound %s", fk_fmt(d->bound, 4).s);
        label(out, PL_X + PL_W - 4, YP(d->bound) - 4, 11, "end", 0, COL_BOUND, buf);
    }
    if (n > 0 && d->worst_frame < n) {
        double x = XP((double)d->worst_frame), y = YP(d->frame_max[d->worst_frame]);
        fprintf(out, "<circle cx=\"%s\" cy=\"%s\" r=\"4\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.5\"/>\n",
                px(x).s, px(y).s);
        snprintf(buf, sizeof buf, "frame %zu: %s", d->worst_frame, fk_fmt(d->frame_max[d->worst_frame], 4).s);
        int right = x > PL_X + PL_W / 2;
        /* above the mark, unless that leaves the plot or puts the text on the bound's line */
        double ty = y - 8, yb = d->bound > 0 ? YP(d->bound) : -1e9;
        if (ty < PL_Y + 12 || (yb > ty - 12 && yb < ty + 3)) ty = y + 17;
        label(out, x + (right ? -8 : 8), ty, 11, right ? "end" : "start", 0, NULL, buf);
    }
#undef XP
#undef YP
}

int fk_svg_write(FILE *out, const fk_svg_data *d)
{
    char *title = clean_utf8(d->title), *summary = clean_utf8(d->summary);
    const char **names = malloc((size_t)(d->nnodes ? d->nnodes : 1) * sizeof *names);
    char **own = calloc((size_t)(d->nnodes ? d->nnodes : 1), sizeof *own);
    int rc = title && summary && names && own ? 0 : -1;
    for (int k = 0; k < d->nnodes && rc == 0; k++)
        if (!(own[k] = clean_utf8(d->names[k]))) rc = -1;
        else names[k] = own[k];
    double top = 0;
    for (int k = 0; k < d->nnodes; k++)
        if (d->node_max[k] > top) top = d->node_max[k];
    double scale = d->bound > 0 ? d->bound : top > 0 ? top : 1.0;
    if (rc == 0) {
        fk_svg_data c = *d;
        c.names = names;
        fprintf(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
                     "font-family=\"sans-serif\">\n", W, H, W, H);
        fprintf(out, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H);
        text(out, 16, 24, 15, NULL, "font-weight=\"bold\"", title);
        /* the summary on one line, or broken after the "; " nearest the middle if too long */
        size_t len = strlen(summary), cut = 0;
        if (len > 140)
            for (size_t i = 0; i + 1 < len; i++)
                if (summary[i] == ';' && summary[i + 1] == ' ' &&
                    (cut == 0 || labs((long)i - (long)len / 2) < labs((long)cut - (long)len / 2)))
                    cut = i;
        if (cut) {
            summary[cut + 1] = '\0';
            text(out, 16, 43, 12, NULL, NULL, summary);
            text(out, 16, 59, 12, NULL, NULL, summary + cut + 2);
        } else {
            text(out, 16, 43, 12, NULL, NULL, summary);
        }
        rc = figure(out, &c, scale);
        if (rc == 0) timeline(out, &c);
        fputs("</svg>\n", out);
    }
    for (int k = 0; own && k < d->nnodes; k++) free(own[k]);
    free(own);
    free(names);
    free(title);
    free(summary);
    if (rc != 0) return -1;
    return fflush(out) == 0 && !ferror(out) ? 0 : -1;
}
