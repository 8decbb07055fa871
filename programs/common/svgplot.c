/*
 * svgplot.c - the SVG line-plot writer (see svgplot.h).
 *
 * One plot, top to bottom: title, legend rows, a strip for the vertical lines' labels, the plot
 * area (grid, data clipped to it, frame and ticks), x tick labels, x label; the y tick labels
 * and the rotated y label are left of the plot area.  Nothing but data is drawn inside it.
 * Without a font library there are no text metrics: widths are estimated from classes of
 * characters (text_w), and the margins are sized from those estimates.
 */
#include "svgplot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { FS_TITLE = 14, FS_LABEL = 12, FS_TICK = 11, FS_SMALL = 10 };
#define PAD 6.0        /* outer margin */
#define TICK_LEN 4.0
#define LEGEND_ROW 16.0
#define VLINE_ROW 13.0
#define MAX_VLINE_ROWS 3
#define MAX_TICKS SVGPLOT_MAX_TICKS
#define MAX_MINOR 256
#define PX_LIMIT 1e6 /* coordinates are clamped to this: the clip path hides them anyway */

/* Tableau 10: distinguishable on white, and familiar from matplotlib.  After ten series the
 * colours repeat with dashes. */
const char *const svgplot_palette[10] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
#define palette svgplot_palette

struct series {
    char *name;
    double *x, *y; /* x NULL: the index */
    size_t n;
    int style;
};

struct vline {
    double x;
    char *label;
};

struct svgplot {
    char *title, *xlabel, *ylabel;
    int log_x, log_y;
    double fixed[4]; /* xmin xmax ymin ymax from svgplot_range; NaN: automatic */
    struct series *s;
    size_t ns;
    struct vline *v;
    size_t nv;
};

struct axis {
    int log;
    double lo, hi; /* the range shown */
    double tick[MAX_TICKS];
    int nticks;
    double minor[MAX_MINOR]; /* unlabelled 2..9 x 10^k ticks of a log axis */
    int nminor;
    double px0, len; /* pixel of lo, and signed length in pixels (negative for y: upwards) */
};

struct layout {
    double w, h;
    double left, top, pw, ph; /* the plot area */
    int vline_rows;
    struct axis x, y;
};

/* ------------------------------------------------------------------ numbers and text */

/* A number as text, returned by value so that several fit in one printf call. */
struct num {
    char s[40];
};

/* snprintf writes the locale's decimal point (maybe ',' or a multibyte one), so any byte that
 * is not part of a C-locale number is taken for it and replaced by '.'.  label: "%.6g" with a
 * short exponent (1e6, 1e-5); otherwise "%.2f" without trailing zeros (coordinates). */
static struct num fmt(double v, int label)
{
    char raw[40];
    struct num r;
    size_t o = 0;
    int in_exp = 0, exp_digit = 0, dot = 0;
    if (v == 0.0 || !isfinite(v)) v = 0.0; /* no "-0"; callers never pass NaN or inf */
    if (label)
        snprintf(raw, sizeof raw, "%.6g", v);
    else
        snprintf(raw, sizeof raw, "%.2f", v);
    for (const char *c = raw; *c && o + 1 < sizeof r.s; c++) {
        if (*c >= '0' && *c <= '9') {
            if (in_exp && !exp_digit && *c == '0' && c[1] != '\0') continue; /* e-05 -> e-5 */
            exp_digit = in_exp;
            r.s[o++] = *c;
            dot = 0;
        } else if (*c == 'e') {
            in_exp = 1;
            r.s[o++] = 'e';
        } else if (*c == '-') {
            r.s[o++] = '-';
        } else if (*c == '+') {
            continue; /* e+06 -> e6 */
        } else if (!dot) {
            r.s[o++] = '.';
            dot = 1;
        }
    }
    r.s[o] = '\0';
    if (!label && strchr(r.s, '.')) { /* 12.50 -> 12.5, 3.00 -> 3 */
        while (o > 0 && r.s[o - 1] == '0') r.s[--o] = '\0';
        if (o > 0 && r.s[o - 1] == '.') r.s[--o] = '\0';
    }
    if (strcmp(r.s, "-0") == 0) strcpy(r.s, "0");
    return r;
}

static struct num px(double v)
{
    if (v > PX_LIMIT) v = PX_LIMIT;
    if (v < -PX_LIMIT) v = -PX_LIMIT;
    return fmt(v, 0);
}

/* Length in bytes of the well-formed UTF-8 sequence at s, or 0. */
static size_t utf8_len(const unsigned char *s)
{
    size_t n = s[0] >= 0xF0 && s[0] <= 0xF4 ? 4 : s[0] >= 0xE0 ? 3 : s[0] >= 0xC2 ? 2 : 0;
    if (s[0] >= 0xF5) return 0;
    for (size_t i = 1; i < n; i++)
        if ((s[i] & 0xC0) != 0x80) return 0;
    return n;
}

/* Text as XML character data or attribute value. */
static void put_text(FILE *out, const char *text)
{
    const unsigned char *s = (const unsigned char *)text;
    while (*s) {
        size_t n = 1;
        switch (*s) {
        case '&': fputs("&amp;", out); break;
        case '<': fputs("&lt;", out); break;
        case '>': fputs("&gt;", out); break;
        case '"': fputs("&quot;", out); break;
        case '\'': fputs("&apos;", out); break;
        default:
            if (*s < 0x20 || *s == 0x7F) {
                fputc('?', out); /* XML 1.0 allows no control characters */
            } else if (*s < 0x80) {
                fputc(*s, out);
            } else if ((n = utf8_len(s)) > 0) {
                fwrite(s, 1, n, out);
            } else {
                fputc('?', out);
                n = 1;
            }
        }
        s += n;
    }
}

static int has_text(const char *s) { return s != NULL && s[0] != '\0'; }

/* Estimated width in pixels, from rough classes of DejaVu Sans advance widths (in em); a
 * character outside ASCII counts as an average one. */
static double text_w(const char *s, double font_size)
{
    double em = 0;
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        if ((c & 0xC0) == 0x80) continue; /* UTF-8 continuation byte */
        if (strchr(" ijlI.,:;'|!", c)) em += 0.31;
        else if (strchr("ftr()[]{}-/\\\"", c)) em += 0.40;
        else if (strchr("mwMW%", c)) em += 0.92;
        else if (c >= 'A' && c <= 'Z') em += 0.72;
        else em += 0.63; /* digits 0.64, most lower case letters 0.6 */
    }
    return em * font_size;
}

static char *dup_text(const char *s, int *fail)
{
    if (!has_text(s)) return NULL;
    char *d = malloc(strlen(s) + 1);
    if (d == NULL) *fail = 1;
    else strcpy(d, s);
    return d;
}

/* ------------------------------------------------------------------ ticks */

static double pow10i(int e) { return e < 0 ? 1.0 / pow(10.0, -e) : pow(10.0, e); }

/* floor and ceil of log10(v), corrected where log10 is off by an ulp at a power of ten. */
static int floor_log10(double v)
{
    int e = (int)floor(log10(v));
    if (pow10i(e) > v) e--;
    else if (pow10i(e + 1) <= v) e++;
    return e;
}

static int ceil_log10(double v)
{
    int e = (int)ceil(log10(v));
    if (pow10i(e - 1) >= v) e--;
    else if (pow10i(e) < v) e++;
    return e;
}

static const int mantissa[3] = {1, 2, 5};

/* Number of multiples of the step inside [lo, hi], or, loose, of the steps needed to cover it
 * from a multiple below lo to one above hi.  The 1e-9 absorbs rounding of the division. */
static double step_count(double lo, double hi, double step, int loose)
{
    if (loose) return ceil(hi / step - 1e-9) - floor(lo / step + 1e-9) + 1.0;
    return floor(hi / step + 1e-9) - ceil(lo / step - 1e-9) + 1.0;
}

/* The smallest step m x 10^e (m 1, 2, 5) with at most max_ticks ticks; as m and e. */
static void nice_step(double lo, double hi, int max_ticks, int loose, int *m, int *e)
{
    if (loose && max_ticks < 3) max_ticks = 3; /* covering a range across 0 takes 3 ticks */
    int e0 = (int)floor(log10((hi - lo) / (max_ticks + 1)));
    for (int k = 0; k < 3 * 40; k++) { /* bounded: at most a few rounds are ever needed */
        *m = mantissa[k % 3];
        *e = e0 + k / 3;
        if (step_count(lo, hi, *m * pow10i(*e), loose) <= max_ticks) return;
    }
}

/* k steps of m x 10^e, dividing by 10^-e for a negative e so that 3 x 0.2 is 0.6 exactly. */
static double step_value(double k, int m, int e)
{
    return e < 0 ? k * m / pow10i(-e) : k * m * pow10i(e);
}

static int linear_ticks(double lo, double hi, int max_ticks, double *ticks)
{
    int m, e, n = 0;
    nice_step(lo, hi, max_ticks, 0, &m, &e);
    double step = m * pow10i(e);
    for (double k = ceil(lo / step - 1e-9); k <= floor(hi / step + 1e-9) && n < max_ticks; k++)
        ticks[n++] = step_value(k, m, e);
    return n;
}

int svgplot_ticks(double lo, double hi, int log_axis, int max_ticks, double *ticks)
{
    if (ticks == NULL || !isfinite(lo) || !isfinite(hi) || !(lo < hi) || !isfinite(hi - lo))
        return 0;
    if (max_ticks < 2) max_ticks = 2;
    if (max_ticks > MAX_TICKS) max_ticks = MAX_TICKS;
    if (!log_axis) return linear_ticks(lo, hi, max_ticks, ticks);
    if (!(lo > 0)) return 0;
    int e0 = ceil_log10(lo), e1 = floor_log10(hi), n = 0, decades = e1 - e0 + 1;
    if (decades < 3) { /* 1, 2, 5 x 10^e when they fit: 1..10 gets more than its two ends */
        for (int pass = 0; pass < 2; pass++) { /* count, then store if they fit */
            for (int e = e0 - 1; e <= e1; e++)
                for (int i = 0; i < 3; i++) {
                    double v = step_value(1, mantissa[i], e);
                    if (v < lo * (1 - 1e-12) || v > hi * (1 + 1e-12)) continue;
                    if (pass == 1) ticks[n] = v;
                    n++;
                }
            if (pass == 1) return n;
            if (n < 2 || n > max_ticks) break;
            n = 0;
        }
        if (decades < 2) return linear_ticks(lo, hi, max_ticks, ticks);
        n = 0;
    }
    /* decades, every k-th, on multiples of k */
    int k = (decades + max_ticks - 1) / max_ticks;
    int first = e0 >= 0 ? (e0 + k - 1) / k * k : -((-e0) / k * k);
    for (int e = first; e <= e1 && n < max_ticks; e += k) ticks[n++] = pow10i(e);
    return n;
}

/* ------------------------------------------------------------------ axes */

/* The nearest 1, 2 or 5 x 10^k below (or, up, above) v > 0: the end of a log axis. */
static double round_125(double v, int up)
{
    int e = floor_log10(v);
    for (int k = 0; k < 3; k++) {
        double r = step_value(1, mantissa[up ? k : 2 - k], e);
        if (up ? r >= v * (1 - 1e-12) : r <= v * (1 + 1e-12)) return r;
    }
    return pow10i(up ? e + 1 : e);
}

/* A range around one value: +-10 % (or +-1 around 0), x/2..x*2 on a log axis. */
static double widen(double v, int log_axis, int up)
{
    if (log_axis) return up ? v * 2 : v / 2;
    double d = v != 0 ? fabs(v) * 0.1 : 1.0;
    return up ? v + d : v - d;
}

/* Range and ticks of an axis from the data's extent [dlo, dhi] (NaN: no data) and the fixed
 * ends (NaN: automatic).  Automatic ends are moved out to a whole step, or on a log axis to
 * the next 1, 2 or 5 x 10^k. */
static void axis_setup(struct axis *a, double dlo, double dhi, double flo, double fhi,
                       int max_ticks)
{
    int auto_lo = isnan(flo), auto_hi = isnan(fhi);
    double lo = auto_lo ? dlo : flo, hi = auto_hi ? dhi : fhi;
    if (isnan(lo) && isnan(hi)) {
        lo = a->log ? 1 : 0;
        hi = a->log ? 10 : 1;
    } else if (isnan(lo)) {
        lo = hi;
    } else if (isnan(hi)) {
        hi = lo;
    }
    if (!(lo < hi)) { /* one value, or a fixed end beyond the data: open the automatic side */
        double c = auto_hi ? lo : hi;
        if (auto_lo) lo = widen(c, a->log, 0);
        if (auto_hi) hi = widen(c, a->log, 1);
    }
    if (isfinite(hi - lo)) {
        if (a->log) {
            /* 5 % out first, so that data on a 1-2-5 value is not drawn on the frame */
            double l = lo / 1.05 > 0 ? round_125(lo / 1.05, 0) : 0;
            double h = isfinite(hi * 1.05) ? round_125(hi * 1.05, 1) : INFINITY;
            if (auto_lo && l > 0) lo = l;
            if (auto_hi && isfinite(h)) hi = h;
        } else if (auto_lo || auto_hi) {
            int m, e;
            nice_step(lo, hi, max_ticks, 1, &m, &e);
            if (auto_lo) lo = step_value(floor(lo / (m * pow10i(e)) + 1e-9), m, e);
            if (auto_hi) hi = step_value(ceil(hi / (m * pow10i(e)) - 1e-9), m, e);
        }
    }
    a->lo = lo;
    a->hi = hi;
    a->nticks = svgplot_ticks(lo, hi, a->log, max_ticks, a->tick);
}

/* Pixel of a value (which must be > 0 on a log axis). */
static double axis_px(const struct axis *a, double v)
{
    double f = a->log ? (log10(v) - log10(a->lo)) / (log10(a->hi) - log10(a->lo))
                      : (v - a->lo) / (a->hi - a->lo);
    double p = a->px0 + f * a->len;
    return isfinite(p) ? p : a->px0; /* only for ranges beyond double, e.g. -1e308..1e308 */
}

/* The 2..9 x 10^e ticks of a log axis whose decades are all labelled and at least 30 px. */
static void axis_minor(struct axis *a)
{
    a->nminor = 0;
    if (!a->log || a->nticks < 2 || a->tick[1] / a->tick[0] > 10.5) return;
    if (fabs(a->len) / (log10(a->hi) - log10(a->lo)) < 30) return;
    for (int e = floor_log10(a->lo); e < ceil_log10(a->hi); e++)
        for (int m = 2; m <= 9; m++) {
            double v = step_value(1, m, e);
            if (v > a->lo && v < a->hi && a->nminor < MAX_MINOR) a->minor[a->nminor++] = v;
        }
}

static double max_label_w(const struct axis *a)
{
    double w = 0;
    for (int i = 0; i < a->nticks; i++) {
        double t = text_w(fmt(a->tick[i], 1).s, FS_TICK);
        if (t > w) w = t;
    }
    return w;
}

/* Whether neighbouring x tick labels stay 8 px apart. */
static int x_labels_fit(const struct axis *a)
{
    for (int i = 1; i < a->nticks; i++) {
        double gap = fabs(axis_px(a, a->tick[i]) - axis_px(a, a->tick[i - 1]));
        double need = (text_w(fmt(a->tick[i], 1).s, FS_TICK) +
                       text_w(fmt(a->tick[i - 1], 1).s, FS_TICK)) / 2 + 8;
        if (gap < need) return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------ layout */

static double point_x(const struct series *s, size_t i) { return s->x ? s->x[i] : (double)i; }

static int usable(const svgplot *p, double x, double y)
{
    return isfinite(x) && isfinite(y) && (!p->log_x || x > 0) && (!p->log_y || y > 0);
}

static void extend(double *lo, double *hi, double v)
{
    if (isnan(*lo) || v < *lo) *lo = v;
    if (isnan(*hi) || v > *hi) *hi = v;
}

static size_t named_count(const svgplot *p)
{
    size_t n = 0;
    for (size_t i = 0; i < p->ns; i++) n += p->s[i].name != NULL;
    return n;
}

static double legend_item_w(const struct series *s) { return 22 + text_w(s->name, FS_SMALL + 1); }

static void legend_swatch(FILE *out, const struct series *s, int idx, double x, double cy);

/* Lays the legend out in centred rows across the width w, from y0; draws it if out is set.
 * Returns the number of rows (0: no legend, fewer than two named series). */
static int legend(const svgplot *p, FILE *out, double w, double y0)
{
    int rows = 0;
    size_t i = 0;
    if (named_count(p) < 2) return 0;
    for (;;) {
        while (i < p->ns && p->s[i].name == NULL) i++;
        if (i == p->ns) break;
        double rw = 0;
        size_t j = i;
        for (; j < p->ns; j++) { /* as many as fit, and at least one */
            if (p->s[j].name == NULL) continue;
            double iw = legend_item_w(&p->s[j]) + (rw > 0 ? 14 : 0);
            if (rw > 0 && rw + iw > w - 2 * PAD) break;
            rw += iw;
        }
        if (out) {
            double x = (w - rw) / 2, cy = y0 + rows * LEGEND_ROW + LEGEND_ROW / 2;
            for (size_t k = i; k < j; k++) {
                if (p->s[k].name == NULL) continue;
                legend_swatch(out, &p->s[k], (int)k, x, cy);
                fprintf(out, "<text x=\"%s\" y=\"%s\" font-size=\"%d\">", px(x + 22).s,
                        px(cy + 0.35 * (FS_SMALL + 1)).s, FS_SMALL + 1);
                put_text(out, p->s[k].name);
                fputs("</text>\n", out);
                x += legend_item_w(&p->s[k]) + 14;
            }
        }
        rows++;
        i = j;
    }
    return rows;
}

/* Places the labels of the vertical lines in rows above the plot area, left to right, each in
 * the first row where it does not touch its left neighbour; draws them if out is set (rows
 * beyond the strip's vline_rows share its last row).  Returns the rows needed. */
static int vline_labels(const svgplot *p, const struct layout *L, FILE *out)
{
    double row_end[MAX_VLINE_ROWS];
    int rows = 0;
    size_t *order = NULL, n = 0;
    for (int r = 0; r < MAX_VLINE_ROWS; r++) row_end[r] = -1e300;
    if (p->nv == 0 || (order = malloc(p->nv * sizeof *order)) == NULL) return 0;
    for (size_t i = 0; i < p->nv; i++) { /* labelled lines that are shown, sorted by x */
        const struct vline *v = &p->v[i];
        if (v->label == NULL || !(v->x >= L->x.lo && v->x <= L->x.hi)) continue;
        size_t k = n++;
        for (; k > 0 && p->v[order[k - 1]].x > v->x; k--) order[k] = order[k - 1];
        order[k] = i;
    }
    for (size_t k = 0; k < n; k++) {
        const struct vline *v = &p->v[order[k]];
        double tw = text_w(v->label, FS_SMALL), cx = axis_px(&L->x, v->x);
        double x0 = cx - tw / 2;
        if (x0 < PAD) x0 = PAD; /* kept inside the picture */
        if (x0 + tw > L->w - PAD) x0 = L->w - PAD - tw;
        int r = 0;
        while (r < MAX_VLINE_ROWS - 1 && x0 < row_end[r] + 6) r++;
        row_end[r] = x0 + tw;
        if (r + 1 > rows) rows = r + 1;
        if (out && L->vline_rows > 0) {
            int shown = r < L->vline_rows ? r : L->vline_rows - 1;
            double y = L->top - 3 - (L->vline_rows - 1 - shown) * VLINE_ROW - 0.25 * FS_SMALL;
            fprintf(out, "<text x=\"%s\" y=\"%s\" font-size=\"%d\" fill=\"#555\">", px(x0).s,
                    px(y).s, FS_SMALL);
            put_text(out, v->label);
            fputs("</text>\n", out);
        }
    }
    free(order);
    return rows;
}

static void layout(const svgplot *p, int width, int height, int vline_rows, struct layout *L)
{
    double xlo = NAN, xhi = NAN, ylo = NAN, yhi = NAN;
    memset(L, 0, sizeof *L);
    L->w = width;
    L->h = height;
    L->vline_rows = vline_rows;
    L->x.log = p->log_x;
    L->y.log = p->log_y;
    for (size_t k = 0; k < p->ns; k++) {
        const struct series *s = &p->s[k];
        for (size_t i = 0; i < s->n; i++)
            if (usable(p, point_x(s, i), s->y[i])) {
                extend(&xlo, &xhi, point_x(s, i));
                extend(&ylo, &yhi, s->y[i]);
                if (s->style == SVGPLOT_STEMS && !p->log_y) extend(&ylo, &yhi, 0.0);
            }
    }
    for (size_t i = 0; i < p->nv; i++)
        if (isfinite(p->v[i].x) && (!p->log_x || p->v[i].x > 0)) extend(&xlo, &xhi, p->v[i].x);

    double top = PAD + (has_text(p->title) ? FS_TITLE + 6 : 0);
    top += legend(p, NULL, L->w, 0) * LEGEND_ROW + vline_rows * VLINE_ROW;
    L->top = top + 4;
    double bottom = PAD + TICK_LEN + 4 + FS_TICK + (has_text(p->xlabel) ? FS_LABEL + 6 : 0);
    L->ph = fmax(10, L->h - L->top - bottom);

    /* y first: its labels' width sets the left margin, and so the x axis' length.  Ticks
     * about 30 px apart, at least 3 (a range across 0 takes 3 whole steps: -s, 0, s); a fixed
     * range may then get a single tick (-0.4..0.4: only 0, step 0.5), so down to 16 px apart
     * is tried before accepting fewer than 3. */
    int max_y = (int)(L->ph / 30) + 1, dense_y = (int)(L->ph / 16) + 1;
    max_y = max_y < 3 ? 3 : max_y > 11 ? 11 : max_y;
    axis_setup(&L->y, ylo, yhi, p->fixed[2], p->fixed[3], max_y);
    for (int m = max_y + 1; L->y.nticks < 3 && m <= dense_y && m <= 11; m++)
        axis_setup(&L->y, ylo, yhi, p->fixed[2], p->fixed[3], m);
    L->y.px0 = L->top + L->ph;
    L->y.len = -L->ph;
    L->left = PAD + (has_text(p->ylabel) ? FS_LABEL + 8 : 0) + max_label_w(&L->y) + TICK_LEN + 4;

    /* x: as many ticks as leave the labels apart; then room on the right for the last label */
    double right = PAD + 4;
    for (int pass = 0; pass < 2; pass++) {
        L->pw = fmax(10, L->w - L->left - right);
        L->x.px0 = L->left;
        L->x.len = L->pw;
        int max_x = (int)(L->pw / 35) + 1;
        max_x = max_x < 3 ? 3 : max_x > 11 ? 11 : max_x;
        axis_setup(&L->x, xlo, xhi, p->fixed[0], p->fixed[1], max_x);
        while (max_x > 3 && !x_labels_fit(&L->x)) {
            struct axis before = L->x; /* a narrow fixed range can drop to a single tick */
            axis_setup(&L->x, xlo, xhi, p->fixed[0], p->fixed[1], --max_x);
            if (L->x.nticks < 2) {
                L->x = before;
                break;
            }
        }
        if (L->x.nticks == 0) break;
        double last = L->x.tick[L->x.nticks - 1];
        double over = axis_px(&L->x, last) + text_w(fmt(last, 1).s, FS_TICK) / 2 - (L->w - 2);
        if (over <= 0) break;
        right += over;
    }
    axis_minor(&L->x);
    axis_minor(&L->y);
}

/* ------------------------------------------------------------------ drawing */

static void legend_swatch(FILE *out, const struct series *s, int idx, double x, double cy)
{
    const char *c = palette[idx % 10];
    if (s->style == SVGPLOT_LINE)
        fprintf(out, "<path d=\"M%s %sh18\" stroke=\"%s\" stroke-width=\"2\"%s/>\n", px(x).s,
                px(cy).s, c, idx >= 10 ? " stroke-dasharray=\"6 3\"" : "");
    else if (s->style == SVGPLOT_MARKERS)
        fprintf(out, "<circle cx=\"%s\" cy=\"%s\" r=\"3\" fill=\"%s\"/>\n", px(x + 9).s, px(cy).s,
                c);
    else
        fprintf(out, "<path d=\"M%s %sv-10\" stroke=\"%s\" stroke-width=\"1.5\"/>\n"
                     "<circle cx=\"%s\" cy=\"%s\" r=\"2\" fill=\"%s\"/>\n",
                px(x + 9).s, px(cy + 5).s, c, px(x + 9).s, px(cy - 5).s, c);
}

/* The y pixel a stem starts from: 0, or the nearest end of the range when 0 is not in it. */
static double stem_base(const struct layout *L)
{
    if (L->y.log || L->y.lo > 0) return L->y.px0;
    if (L->y.hi < 0) return L->y.px0 + L->y.len;
    return axis_px(&L->y, 0.0);
}

static void draw_series(const svgplot *p, const struct layout *L, FILE *out, size_t k, int id)
{
    const struct series *s = &p->s[k];
    const char *c = palette[k % 10];
    fprintf(out, "<g class=\"series\" clip-path=\"url(#svgplot-clip%d)\">\n", id);
    if (s->style == SVGPLOT_LINE) {
        /* one path; an unusable point ends a subpath, a lone point is drawn as a dot */
        size_t run = 0;
        fprintf(out, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" "
                     "stroke-linejoin=\"round\" stroke-linecap=\"round\"%s d=\"",
                c, k >= 10 ? " stroke-dasharray=\"6 3\"" : "");
        for (size_t i = 0; i <= s->n; i++) {
            if (i < s->n && usable(p, point_x(s, i), s->y[i])) {
                fprintf(out, "%s%s %s", run == 0 ? "M" : "L", px(axis_px(&L->x, point_x(s, i))).s,
                        px(axis_px(&L->y, s->y[i])).s);
                run++;
                continue;
            }
            if (run == 1) fputs("h0", out);
            run = 0;
        }
        fputs("\"/>\n", out);
    } else {
        double base = stem_base(L);
        for (size_t i = 0; i < s->n; i++) {
            if (!usable(p, point_x(s, i), s->y[i])) continue;
            struct num x = px(axis_px(&L->x, point_x(s, i))), y = px(axis_px(&L->y, s->y[i]));
            if (s->style == SVGPLOT_STEMS)
                fprintf(out, "<line x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\" stroke=\"%s\" "
                             "stroke-width=\"1.5\"/>\n",
                        x.s, px(base).s, x.s, y.s, c);
            fprintf(out, "<circle cx=\"%s\" cy=\"%s\" r=\"%s\" fill=\"%s\"/>\n", x.s, y.s,
                    s->style == SVGPLOT_STEMS ? "2" : "2.5", c);
        }
    }
    fputs("</g>\n", out);
}

static void draw_grid_and_lines(const svgplot *p, const struct layout *L, FILE *out)
{
    double x0 = L->left, x1 = L->left + L->pw, y0 = L->top, y1 = L->top + L->ph;
    fputs("<path fill=\"none\" stroke=\"#e8e8e8\" stroke-width=\"1\" d=\"", out);
    for (int i = 0; i < L->x.nticks; i++)
        fprintf(out, "M%s %sV%s", px(axis_px(&L->x, L->x.tick[i])).s, px(y0).s, px(y1).s);
    for (int i = 0; i < L->y.nticks; i++)
        fprintf(out, "M%s %sH%s", px(x0).s, px(axis_px(&L->y, L->y.tick[i])).s, px(x1).s);
    fputs("\"/>\n", out);
    if (!L->y.log && L->y.lo < 0 && L->y.hi > 0) /* the zero line helps read signed signals */
        fprintf(out, "<path d=\"M%s %sH%s\" stroke=\"#b0b0b0\" stroke-width=\"1\"/>\n", px(x0).s,
                px(axis_px(&L->y, 0)).s, px(x1).s);
    for (size_t i = 0; i < p->nv; i++) {
        double x = p->v[i].x;
        if (!isfinite(x) || x < L->x.lo || x > L->x.hi) continue;
        fprintf(out, "<path d=\"M%s %sV%s\" stroke=\"#555\" stroke-width=\"1\" "
                     "stroke-dasharray=\"4 3\"/>\n",
                px(axis_px(&L->x, x)).s, px(y0).s, px(y1).s);
    }
}

static void draw_axes(const svgplot *p, const struct layout *L, FILE *out)
{
    double y1 = L->top + L->ph;
    fprintf(out, "<rect x=\"%s\" y=\"%s\" width=\"%s\" height=\"%s\" fill=\"none\" "
                 "stroke=\"#444\" stroke-width=\"1\"/>\n",
            px(L->left).s, px(L->top).s, px(L->pw).s, px(L->ph).s);
    fputs("<path fill=\"none\" stroke=\"#444\" stroke-width=\"1\" d=\"", out);
    for (int i = 0; i < L->x.nticks; i++)
        fprintf(out, "M%s %sv%s", px(axis_px(&L->x, L->x.tick[i])).s, px(y1).s, px(TICK_LEN).s);
    for (int i = 0; i < L->x.nminor; i++)
        fprintf(out, "M%s %sv2.5", px(axis_px(&L->x, L->x.minor[i])).s, px(y1).s);
    for (int i = 0; i < L->y.nticks; i++)
        fprintf(out, "M%s %sh-%s", px(L->left).s, px(axis_px(&L->y, L->y.tick[i])).s,
                px(TICK_LEN).s);
    for (int i = 0; i < L->y.nminor; i++)
        fprintf(out, "M%s %sh-2.5", px(L->left).s, px(axis_px(&L->y, L->y.minor[i])).s);
    fputs("\"/>\n", out);
    fprintf(out, "<g font-size=\"%d\" fill=\"#222\">\n", FS_TICK);
    for (int i = 0; i < L->x.nticks; i++)
        fprintf(out, "<text x=\"%s\" y=\"%s\" text-anchor=\"middle\">%s</text>\n",
                px(axis_px(&L->x, L->x.tick[i])).s, px(y1 + TICK_LEN + 2 + 0.8 * FS_TICK).s,
                fmt(L->x.tick[i], 1).s);
    for (int i = 0; i < L->y.nticks; i++)
        fprintf(out, "<text x=\"%s\" y=\"%s\" text-anchor=\"end\">%s</text>\n",
                px(L->left - TICK_LEN - 3).s, px(axis_px(&L->y, L->y.tick[i]) + 0.35 * FS_TICK).s,
                fmt(L->y.tick[i], 1).s);
    fputs("</g>\n", out);
    if (has_text(p->xlabel)) {
        fprintf(out, "<text x=\"%s\" y=\"%s\" text-anchor=\"middle\" font-size=\"%d\">",
                px(L->left + L->pw / 2).s, px(L->h - PAD - 2).s, FS_LABEL);
        put_text(out, p->xlabel);
        fputs("</text>\n", out);
    }
    if (has_text(p->ylabel)) {
        fprintf(out, "<text transform=\"translate(%s %s) rotate(-90)\" text-anchor=\"middle\" "
                     "font-size=\"%d\">",
                px(PAD + FS_LABEL - 2).s, px(L->top + L->ph / 2).s, FS_LABEL);
        put_text(out, p->ylabel);
        fputs("</text>\n", out);
    }
}

/* One plot in the box (0, 0, width, height) of the current user space; id names its clip. */
static void plot_body(const svgplot *p, FILE *out, int width, int height, int id)
{
    struct layout L;
    int has_data = 0;
    layout(p, width, height, 0, &L);
    int rows = vline_labels(p, &L, NULL);
    if (rows > 0) layout(p, width, height, rows, &L); /* the strip moves the plot down */

    /* the clip is 1.5 px wider than the frame: a line along the frame keeps its full width,
     * while data beyond a fixed range hardly shows past the frame */
    fprintf(out, "<defs><clipPath id=\"svgplot-clip%d\"><rect x=\"%s\" y=\"%s\" width=\"%s\" "
                 "height=\"%s\"/></clipPath></defs>\n",
            id, px(L.left - 1.5).s, px(L.top - 1.5).s, px(L.pw + 3).s, px(L.ph + 3).s);
    draw_grid_and_lines(p, &L, out);
    for (size_t k = 0; k < p->ns; k++) {
        draw_series(p, &L, out, k, id);
        for (size_t i = 0; i < p->s[k].n && !has_data; i++)
            has_data = usable(p, point_x(&p->s[k], i), p->s[k].y[i]);
    }
    if (!has_data)
        fprintf(out, "<text x=\"%s\" y=\"%s\" text-anchor=\"middle\" fill=\"#999\" "
                     "stroke=\"#fff\" stroke-width=\"4\" paint-order=\"stroke\">no data</text>\n",
                px(L.left + L.pw / 2).s, px(L.top + L.ph / 2).s);
    draw_axes(p, &L, out);
    if (has_text(p->title)) {
        fprintf(out, "<text x=\"%s\" y=\"%s\" text-anchor=\"middle\" font-size=\"%d\" "
                     "font-weight=\"bold\">",
                px(L.w / 2).s, px(PAD + FS_TITLE - 2).s, FS_TITLE);
        put_text(out, p->title);
        fputs("</text>\n", out);
    }
    legend(p, out, L.w, PAD + (has_text(p->title) ? FS_TITLE + 6 : 0));
    vline_labels(p, &L, out);
}

/* ------------------------------------------------------------------ documents */

static void svg_open(FILE *out, long w, long h)
{
    fprintf(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%ld\" "
                 "height=\"%ld\" viewBox=\"0 0 %ld %ld\" "
                 "font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\" font-size=\"%d\">\n"
                 "<rect width=\"%ld\" height=\"%ld\" fill=\"#ffffff\"/>\n",
            w, h, w, h, FS_TICK, w, h);
}

static int svg_close(FILE *out)
{
    fputs("</svg>\n", out);
    return fflush(out) != 0 || ferror(out) ? -1 : 0;
}

static int size_ok(int w, int h) { return w >= 32 && h >= 32 && w <= 100000 && h <= 100000; }

int svgplot_write(const svgplot *p, FILE *out, int width, int height)
{
    if (p == NULL || out == NULL || !size_ok(width, height)) return -1;
    svg_open(out, width, height);
    plot_body(p, out, width, height, 0);
    return svg_close(out);
}

int svgplot_grid_write(svgplot *const *plots, int nplots, int cols, FILE *out, int cell_w,
                       int cell_h)
{
    if ((plots == NULL && nplots > 0) || nplots < 0 || cols < 1 || out == NULL ||
        !size_ok(cell_w, cell_h))
        return -1;
    int c = nplots == 0 ? 1 : nplots < cols ? nplots : cols;
    long rows = nplots == 0 ? 1 : (nplots + c - 1) / c;
    if ((long)c * cell_w > 10000000L || rows * cell_h > 10000000L) return -1;
    svg_open(out, (long)c * cell_w, rows * cell_h);
    for (int i = 0; i < nplots; i++) {
        if (plots[i] == NULL) continue;
        fprintf(out, "<g transform=\"translate(%ld %ld)\">\n", (long)(i % c) * cell_w,
                (long)(i / c) * cell_h);
        plot_body(plots[i], out, cell_w, cell_h, i);
        fputs("</g>\n", out);
    }
    return svg_close(out);
}

/* ------------------------------------------------------------------ building a plot */

svgplot *svgplot_new(const char *title, const char *xlabel, const char *ylabel, int log_x,
                     int log_y)
{
    int fail = 0;
    svgplot *p = calloc(1, sizeof *p);
    if (p == NULL) return NULL;
    p->title = dup_text(title, &fail);
    p->xlabel = dup_text(xlabel, &fail);
    p->ylabel = dup_text(ylabel, &fail);
    p->log_x = log_x != 0;
    p->log_y = log_y != 0;
    for (int i = 0; i < 4; i++) p->fixed[i] = NAN;
    if (fail) {
        svgplot_free(p);
        return NULL;
    }
    return p;
}

int svgplot_series(svgplot *p, const char *name, const double *x, const double *y, size_t n,
                   int style)
{
    int fail = 0;
    if (p == NULL || (n > 0 && y == NULL) || style < SVGPLOT_LINE || style > SVGPLOT_STEMS ||
        n > ((size_t)-1) / sizeof(double))
        return -1;
    struct series *grown = realloc(p->s, (p->ns + 1) * sizeof *grown);
    if (grown == NULL) return -1;
    p->s = grown;
    struct series s = {dup_text(name, &fail), NULL, malloc(n ? n * sizeof(double) : 1), n, style};
    if (x != NULL && (s.x = malloc(n ? n * sizeof(double) : 1)) == NULL) fail = 1;
    if (fail || s.y == NULL) {
        free(s.name);
        free(s.x);
        free(s.y);
        return -1;
    }
    if (n > 0) {
        memcpy(s.y, y, n * sizeof(double));
        if (x != NULL) memcpy(s.x, x, n * sizeof(double));
    }
    p->s[p->ns++] = s;
    return 0;
}

int svgplot_vline(svgplot *p, double x, const char *label)
{
    int fail = 0;
    if (p == NULL) return -1;
    struct vline *grown = realloc(p->v, (p->nv + 1) * sizeof *grown);
    if (grown == NULL) return -1;
    p->v = grown;
    struct vline v = {x, dup_text(label, &fail)};
    if (fail) return -1;
    p->v[p->nv++] = v;
    return 0;
}

int svgplot_range(svgplot *p, double xmin, double xmax, double ymin, double ymax)
{
    const double r[4] = {xmin, xmax, ymin, ymax};
    if (p == NULL) return -1;
    for (int i = 0; i < 4; i++) {
        int log_axis = i < 2 ? p->log_x : p->log_y;
        if (isinf(r[i]) || (!isnan(r[i]) && log_axis && !(r[i] > 0))) return -1;
    }
    if (!(isnan(xmin) || isnan(xmax) || xmin < xmax)) return -1;
    if (!(isnan(ymin) || isnan(ymax) || ymin < ymax)) return -1;
    memcpy(p->fixed, r, sizeof r);
    return 0;
}

void svgplot_free(svgplot *p)
{
    if (p == NULL) return;
    for (size_t i = 0; i < p->ns; i++) {
        free(p->s[i].name);
        free(p->s[i].x);
        free(p->s[i].y);
    }
    for (size_t i = 0; i < p->nv; i++) free(p->v[i].label);
    free(p->s);
    free(p->v);
    free(p->title);
    free(p->xlabel);
    free(p->ylabel);
    free(p);
}
