/*
 * test_svgplot.c - the SVG plot writer (programs/common/svgplot.h) and the CSV helpers (programs/common/csvout.h):
 * tick values (1-2-5 steps, decades), well-formed XML (a small checker below, itself tested),
 * escaping, NaN/inf and log-axis skipping, one line per stem, legends, empty plots, bad
 * arguments and write errors, determinism, independence from LC_NUMERIC.
 */
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

#include "csvout.h"
#include "svgplot.h"

/* ------------------------------------------------------------------ helpers */

/* The whole of a stream, from its start, as a NUL-terminated string (NULL on failure). */
static char *slurp(FILE *f)
{
    long size;
    char *buf;
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0)
        return NULL;
    if ((buf = malloc((size_t)size + 1)) == NULL) return NULL;
    if (fread(buf, 1, (size_t)size, f) != (size_t)size) {
        free(buf);
        return NULL;
    }
    buf[size] = '\0';
    return buf;
}

static char *render(const svgplot *p, int w, int h)
{
    FILE *f = tmpfile();
    char *s = NULL;
    if (f == NULL) return NULL;
    if (svgplot_write(p, f, w, h) == 0) s = slurp(f);
    fclose(f);
    return s;
}

static char *render_grid(svgplot *const *plots, int n, int cols)
{
    FILE *f = tmpfile();
    char *s = NULL;
    if (f == NULL) return NULL;
    if (svgplot_grid_write(plots, n, cols, f, 200, 150) == 0) s = slurp(f);
    fclose(f);
    return s;
}

static size_t count(const char *s, const char *what)
{
    size_t n = 0;
    for (const char *c = s; (c = strstr(c, what)) != NULL; c += strlen(what)) n++;
    return n;
}

/* The k-th (from 0) <g class="series"> element of a document, copied (NULL if none). */
static char *series_group(const char *svg, int k)
{
    const char *start = svg;
    for (int i = 0; i <= k; i++) {
        if ((start = strstr(start, "<g class=\"series\"")) == NULL) return NULL;
        if (i < k) start++;
    }
    const char *end = strstr(start, "</g>");
    if (end == NULL) return NULL;
    char *g = malloc((size_t)(end - start) + 1);
    if (g == NULL) return NULL;
    memcpy(g, start, (size_t)(end - start));
    g[end - start] = '\0';
    return g;
}

/* ------------------------------------------------------------------ a small XML checker */

static int name_start(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':';
}

static int name_char(char c) { return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.'; }

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/* Length of a name at s (0: none). */
static size_t name_len(const char *s)
{
    size_t n = 0;
    if (!name_start(s[0])) return 0;
    while (name_char(s[n])) n++;
    return n;
}

/* Length of a well-formed reference at s ("&amp;", "&#38;", "&#x26;"), 0 if bad. */
static size_t ref_len(const char *s)
{
    static const char *const named[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
    for (int i = 0; i < 5; i++)
        if (strncmp(s, named[i], strlen(named[i])) == 0) return strlen(named[i]);
    if (s[1] != '#') return 0;
    int hex = s[2] == 'x';
    size_t n = hex ? 3 : 2, digits = 0;
    while ((s[n] >= '0' && s[n] <= '9') ||
           (hex && ((s[n] >= 'a' && s[n] <= 'f') || (s[n] >= 'A' && s[n] <= 'F')))) {
        n++;
        digits++;
    }
    return digits > 0 && s[n] == ';' ? n + 1 : 0;
}

/* NULL if s is a well-formed XML document of the kind svgplot writes (declaration, comments,
 * elements with quoted attributes, text, predefined and numeric references, one root), else
 * what is wrong.  No DTDs, CDATA or processing instructions after the prolog. */
static const char *xml_check(const char *s)
{
    const char *open_name[512];
    size_t open_len[512];
    int depth = 0, roots = 0;
    if (strncmp(s, "<?xml", 5) == 0) {
        if ((s = strstr(s, "?>")) == NULL) return "unterminated declaration";
        s += 2;
    }
    while (*s) {
        if ((unsigned char)*s < 0x20 && !is_space(*s)) return "control character";
        if (strncmp(s, "<!--", 4) == 0) {
            const char *e = strstr(s + 4, "-->");
            if (e == NULL) return "unterminated comment";
            s = e + 3;
        } else if (s[0] == '<' && s[1] == '/') {
            size_t n = name_len(s + 2);
            if (depth == 0) return "end tag without start tag";
            if (n != open_len[depth - 1] || strncmp(s + 2, open_name[depth - 1], n) != 0)
                return "end tag does not match";
            s += 2 + n;
            while (is_space(*s)) s++;
            if (*s++ != '>') return "bad end tag";
            depth--;
        } else if (*s == '<') {
            const char *attr[64];
            size_t attr_len[64], nattr = 0, n = name_len(s + 1);
            if (n == 0) return "bad tag name";
            if (depth == 0 && roots++ > 0) return "more than one root element";
            const char *name = s + 1;
            s += 1 + n;
            for (;;) {
                int spaced = is_space(*s);
                while (is_space(*s)) s++;
                if (s[0] == '/' && s[1] == '>') {
                    s += 2;
                    break;
                }
                if (*s == '>') {
                    if (depth == 512) return "too deep";
                    open_name[depth] = name;
                    open_len[depth++] = n;
                    s++;
                    break;
                }
                size_t an = name_len(s);
                if (an == 0 || !spaced) return "bad attribute";
                for (size_t i = 0; i < nattr; i++)
                    if (attr_len[i] == an && strncmp(attr[i], s, an) == 0)
                        return "duplicate attribute";
                if (nattr < 64) {
                    attr[nattr] = s;
                    attr_len[nattr++] = an;
                }
                s += an;
                if (*s++ != '=') return "attribute without =";
                char q = *s++;
                if (q != '"' && q != '\'') return "unquoted attribute";
                while (*s != q) {
                    if (*s == '\0' || *s == '<') return "bad attribute value";
                    if (*s == '&') {
                        size_t r = ref_len(s);
                        if (r == 0) return "bad reference in attribute";
                        s += r;
                    } else {
                        s++;
                    }
                }
                s++;
            }
        } else if (*s == '&') {
            size_t r = ref_len(s);
            if (r == 0) return "bad reference";
            if (depth == 0) return "reference outside the root";
            s += r;
        } else {
            if (depth == 0 && !is_space(*s)) return "text outside the root";
            s++;
        }
    }
    if (depth != 0) return "unclosed element";
    return roots == 1 ? NULL : "no root element";
}

static int xml_ok(const char *svg, const char *what)
{
    const char *why = svg ? xml_check(svg) : "no output";
    return CHECKF(why == NULL, "%s: well-formed XML%s%s", what, why ? ": " : "", why ? why : "");
}

static void test_xml_checker(void)
{
    CHECK(xml_check("<?xml version=\"1.0\"?>\n<a b='1' c=\"&amp;&#38;&#x26;\">t &lt; <d/></a>\n") ==
              NULL,
          "xml checker accepts a good document");
    CHECK(xml_check("<a><b></a></b>") != NULL, "xml checker rejects crossed tags");
    CHECK(xml_check("<a><b>") != NULL, "xml checker rejects unclosed tags");
    CHECK(xml_check("<a x=\"<\"/>") != NULL, "xml checker rejects < in an attribute");
    CHECK(xml_check("<a>&foo;</a>") != NULL, "xml checker rejects an unknown entity");
    CHECK(xml_check("<a>& b</a>") != NULL, "xml checker rejects a bare &");
    CHECK(xml_check("<a/><b/>") != NULL, "xml checker rejects two roots");
    CHECK(xml_check("<a x=\"1\" x=\"2\"/>") != NULL, "xml checker rejects duplicate attributes");
    CHECK(xml_check("<a x=1/>") != NULL, "xml checker rejects unquoted attributes");
    CHECK(xml_check("<a>\x01</a>") != NULL, "xml checker rejects control characters");
}

/* ------------------------------------------------------------------ ticks */

static int ticks_are(double lo, double hi, int log_axis, int max, const double *want, int n)
{
    double t[SVGPLOT_MAX_TICKS];
    int got = svgplot_ticks(lo, hi, log_axis, max, t);
    if (got != n) return 0;
    for (int i = 0; i < n; i++)
        if (fabs(t[i] - want[i]) > 1e-12 * fmax(1, fabs(want[i]))) return 0;
    return 1;
}

/* Whether v is 1, 2 or 5 x 10^k (to rounding). */
static int is_125(double v)
{
    double m = v / pow(10, floor(log10(v)));
    return fabs(m - 1) < 1e-9 || fabs(m - 2) < 1e-9 || fabs(m - 5) < 1e-9 || fabs(m - 10) < 1e-9;
}

static void test_ticks(void)
{
    CHECK(ticks_are(0, 1, 0, 6, (const double[]){0, 0.2, 0.4, 0.6, 0.8, 1}, 6),
          "ticks 0..1: 0, 0.2, ..., 1");
    CHECK(ticks_are(0, 100, 0, 6, (const double[]){0, 20, 40, 60, 80, 100}, 6),
          "ticks 0..100: 0, 20, ..., 100");
    CHECK(ticks_are(-1, 1, 0, 5, (const double[]){-1, -0.5, 0, 0.5, 1}, 5),
          "ticks -1..1: steps of 0.5 through 0");
    CHECK(ticks_are(0.013, 0.087, 0, 8, (const double[]){0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08},
                    7),
          "ticks 0.013..0.087: 0.02..0.08 inside the range");
    CHECK(ticks_are(0.01, 100, 1, 6, (const double[]){0.01, 0.1, 1, 10, 100}, 5),
          "log ticks 0.01..100: decades");
    CHECK(ticks_are(1, 1e12, 1, 6, (const double[]){1, 1e3, 1e6, 1e9, 1e12}, 5),
          "log ticks 1..1e12: every third decade");
    CHECK(ticks_are(1, 10, 1, 6, (const double[]){1, 2, 5, 10}, 4), "log ticks 1..10: 1, 2, 5, 10");
    CHECK(ticks_are(2, 8, 1, 6, (const double[]){2, 5}, 2), "log ticks 2..8: 2, 5");
    double t[SVGPLOT_MAX_TICKS];
    CHECK(svgplot_ticks(0, 10, 1, 6, t) == 0 && svgplot_ticks(-1, 10, 1, 6, t) == 0,
          "log ticks: none for a non-positive range");
    CHECK(svgplot_ticks(1, 1, 0, 6, t) == 0 && svgplot_ticks(2, 1, 0, 6, t) == 0 &&
              svgplot_ticks(NAN, 1, 0, 6, t) == 0 && svgplot_ticks(0, INFINITY, 0, 6, t) == 0,
          "ticks: none for an empty, reversed or non-finite range");

    /* properties over many ranges: at most max, at least 2 (max >= 5), inside the range,
     * equally spaced by a 1-2-5 step, multiples of it */
    unsigned long long r = 12345;
    int bad = 0, cases = 0;
    for (int i = 0; i < 4000; i++) {
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        double u1 = (double)(r >> 11) / 9007199254740992.0;
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        double u2 = (double)(r >> 11) / 9007199254740992.0;
        double scale = pow(10, (int)(u1 * 12) - 6);
        double lo = (u2 - 0.5) * 10 * scale, hi = lo + (0.01 + u1 * 9.99) * scale;
        int max = 5 + i % 8, n = svgplot_ticks(lo, hi, 0, max, t);
        cases++;
        if (n < 2 || n > max) {
            bad++;
            continue;
        }
        double step = t[1] - t[0];
        for (int k = 0; k < n; k++) {
            double tol = 1e-9 * step;
            if (t[k] < lo - tol || t[k] > hi + tol) bad++;
            if (k > 0 && fabs(t[k] - t[k - 1] - step) > tol) bad++;
            if (fabs(t[k] / step - round(t[k] / step)) > 1e-6) bad++;
        }
        if (!is_125(step)) bad++;
    }
    CHECKF(bad == 0, "ticks: %d random ranges give 2..max equally spaced 1-2-5 multiples (%d bad)",
           cases, bad);
}

/* ------------------------------------------------------------------ documents */

static void test_escaping(void)
{
    const double y[] = {1, 2, 3};
    svgplot *p = svgplot_new("a<b & \"c\" 'd' > \x01 caf\xc3\xa9 \xff", "x & y (deg)", NULL, 0, 0);
    if (!CHECK(p != NULL, "escaping: plot created")) return;
    svgplot_series(p, "<s1>", NULL, y, 3, SVGPLOT_LINE);
    svgplot_series(p, "s&2", NULL, y, 3, SVGPLOT_MARKERS);
    svgplot_vline(p, 1, "cut \"1\"");
    char *svg = render(p, 400, 300);
    if (xml_ok(svg, "escaping")) {
        CHECK(strstr(svg, "a&lt;b &amp; &quot;c&quot; &apos;d&apos; &gt; ? caf\xc3\xa9 ?") != NULL,
              "escaping: title escaped, control character and bad UTF-8 as ?, UTF-8 kept");
        CHECK(strstr(svg, "x &amp; y (deg)") != NULL, "escaping: axis label");
        CHECK(strstr(svg, "&lt;s1&gt;") != NULL && strstr(svg, "s&amp;2") != NULL &&
                  strstr(svg, "<s1>") == NULL,
              "escaping: legend names");
        CHECK(strstr(svg, "cut &quot;1&quot;") != NULL, "escaping: vertical line label");
    }
    free(svg);
    svgplot_free(p);
}

static void test_tick_labels(void)
{
    const double x[] = {0, 0.5, 1}, y[] = {0.01, 1, 100}, big[] = {1, 1e4, 1e8};
    svgplot *p = svgplot_new("lin", NULL, NULL, 0, 0), *q = svgplot_new("log", NULL, NULL, 1, 1);
    if (!CHECK(p && q, "tick labels: plots created")) return;
    svgplot_series(p, NULL, x, x, 3, SVGPLOT_LINE);
    svgplot_series(q, NULL, y, y, 3, SVGPLOT_LINE);
    char *a = render(p, 600, 400), *b = render(q, 600, 400);
    if (xml_ok(a, "tick labels, linear") && xml_ok(b, "tick labels, log")) {
        CHECK(strstr(a, ">0<") && strstr(a, ">0.2<") && strstr(a, ">0.4<") && strstr(a, ">0.8<") &&
                  strstr(a, ">1<") && !strstr(a, ">1.2<"),
              "tick labels: data 0..1 labelled 0, 0.2, ..., 1");
        CHECK(strstr(b, ">0.01<") && strstr(b, ">0.1<") && strstr(b, ">1<") && strstr(b, ">10<") &&
                  strstr(b, ">100<") && !strstr(b, ">0.02<") && !strstr(b, ">1000<"),
              "tick labels: log data 0.01..100 labelled by decades");
    }
    free(a);
    free(b);
    svgplot_free(q);
    q = svgplot_new(NULL, NULL, NULL, 1, 0);
    svgplot_series(q, NULL, big, x, 3, SVGPLOT_LINE);
    b = render(q, 600, 400);
    CHECK(b && strstr(b, ">1e6<") && strstr(b, ">100<") && !strstr(b, "e+"),
          "tick labels: 1e6 written short, 100 plain");
    free(b);
    svgplot_free(q);
    svgplot_free(p);
}

static void test_skipping(void)
{
    const double y[] = {1, 2, NAN, 4, 5, INFINITY, 7};
    const double xs[] = {0, 1, 2, 3, NAN, 5, 6};
    const double ylog[] = {-1, 0, 1, 10, 100};
    svgplot *p = svgplot_new("gaps", NULL, NULL, 0, 0);
    svgplot *q = svgplot_new("log", NULL, NULL, 0, 1);
    if (!CHECK(p && q, "skipping: plots created")) return;
    svgplot_series(p, NULL, NULL, y, 7, SVGPLOT_LINE);
    svgplot_series(p, NULL, xs, xs, 7, SVGPLOT_LINE);
    svgplot_series(q, NULL, NULL, ylog, 5, SVGPLOT_LINE);
    char *a = render(p, 400, 300), *b = render(q, 400, 300);
    char *g0 = a ? series_group(a, 0) : NULL, *g1 = a ? series_group(a, 1) : NULL;
    char *g2 = b ? series_group(b, 0) : NULL;
    if (xml_ok(a, "skipping") && xml_ok(b, "skipping, log") && CHECK(g0 && g1 && g2, "groups")) {
        CHECK(!strstr(a, "nan") && !strstr(a, "inf") && !strstr(b, "nan") && !strstr(b, "inf"),
              "skipping: no nan or inf written");
        /* 1 2 | 4 5 | 7: three subpaths, the last a lone point drawn as a dot */
        CHECKF(count(g0, "M") == 3 && count(g0, "L") == 2 && count(g0, "h0") == 1,
               "skipping: NaN and inf in y break the line in 3 parts (M %zu, L %zu, h0 %zu)",
               count(g0, "M"), count(g0, "L"), count(g0, "h0"));
        CHECK(count(g1, "M") == 2 && count(g1, "L") == 4, "skipping: NaN in x breaks the line");
        CHECK(count(g2, "M") == 1 && count(g2, "L") == 2,
              "skipping: values <= 0 left out on a log axis");
    }
    free(g0);
    free(g1);
    free(g2);
    free(a);
    free(b);
    svgplot_free(p);
    svgplot_free(q);

    /* huge values: no overflow into the output */
    const double huge[] = {1e300, -1e300, 1, 1.7976931348623157e308, -1.7976931348623157e308};
    p = svgplot_new("huge", NULL, NULL, 0, 0);
    svgplot_series(p, "a", NULL, huge, 5, SVGPLOT_LINE);
    svgplot_series(p, "b", huge, huge, 5, SVGPLOT_STEMS);
    svgplot_vline(p, NAN, "nan line");
    svgplot_vline(p, 1e308, "far");
    a = render(p, 400, 300);
    if (xml_ok(a, "huge values")) CHECK(!strstr(a, "nan\"") && !strstr(a, "inf"), "huge values: finite output");
    free(a);
    svgplot_free(p);
}

static void test_stems(void)
{
    const double t[] = {10, 40, 75, 120, 160, 190, 230}, w[] = {0.5, 1, 0.25, 2, NAN, 0.75, 1.5};
    svgplot *p = svgplot_new("activations", "frame", "weight", 0, 0);
    if (!CHECK(p != NULL, "stems: plot created")) return;
    svgplot_series(p, "hip", t, w, 4, SVGPLOT_STEMS);
    svgplot_series(p, "knee", t, w, 7, SVGPLOT_STEMS);
    svgplot_vline(p, 100, "cut 1");
    svgplot_vline(p, 200, "cut 2");
    char *svg = render(p, 600, 300);
    char *g0 = svg ? series_group(svg, 0) : NULL, *g1 = svg ? series_group(svg, 1) : NULL;
    if (xml_ok(svg, "stems") && CHECK(g0 && g1, "stems: series groups")) {
        CHECKF(count(g0, "<line") == 4, "stems: one line per point (%zu for 4)", count(g0, "<line"));
        CHECKF(count(g1, "<line") == 6, "stems: a NaN point has none (%zu for 6)",
               count(g1, "<line"));
        /* every stem starts at the same y: the y = 0 line, since the range includes 0 */
        const char *c = strstr(g0, "y1=\"");
        char base[32] = "";
        if (c) sscanf(c + 4, "%31[^\"]", base);
        char needle[48];
        snprintf(needle, sizeof needle, "y1=\"%s\"", base);
        CHECK(base[0] && count(g0, needle) == 4 && count(g1, needle) == 6,
              "stems: all from one baseline");
        CHECK(strstr(svg, "cut 1") && strstr(svg, "cut 2") && count(svg, "stroke-dasharray") >= 2,
              "stems: two dashed cut lines with labels");
    }
    free(g0);
    free(g1);
    free(svg);
    svgplot_free(p);
}

static void test_legend(void)
{
    const double y[] = {1, 2};
    svgplot *p = svgplot_new(NULL, NULL, NULL, 0, 0), *q = svgplot_new(NULL, NULL, NULL, 0, 0);
    if (!CHECK(p && q, "legend: plots created")) return;
    svgplot_series(p, "alpha", NULL, y, 2, SVGPLOT_LINE);
    svgplot_series(p, NULL, NULL, y, 2, SVGPLOT_LINE);
    svgplot_series(p, "", NULL, y, 2, SVGPLOT_LINE);
    svgplot_series(q, "alpha", NULL, y, 2, SVGPLOT_LINE);
    svgplot_series(q, "beta", NULL, y, 2, SVGPLOT_MARKERS);
    char *a = render(p, 400, 300), *b = render(q, 400, 300);
    CHECK(a && !strstr(a, "alpha"), "legend: none with one named series");
    CHECK(b && strstr(b, ">alpha<") && strstr(b, ">beta<"), "legend: both names with two");
    CHECK(a && b && strstr(b, svgplot_palette[1]) && !strstr(a, svgplot_palette[3]), "legend: palette in order");
    free(a);
    free(b);
    svgplot_free(p);
    svgplot_free(q);
}

static void test_empty_and_errors(void)
{
    svgplot *p = svgplot_new(NULL, NULL, NULL, 0, 0), *q = svgplot_new("", "", "", 1, 1);
    if (!CHECK(p && q, "empty: plots created")) return;
    char *a = render(p, 300, 200), *b = render(q, 32, 32);
    if (xml_ok(a, "empty plot")) CHECK(strstr(a, "no data") != NULL, "empty plot: says no data");
    xml_ok(b, "empty log-log plot, 32x32");
    free(a);
    free(b);
    svgplot *cells[4] = {p, NULL, q, NULL};
    a = render_grid(cells, 4, 3);
    if (xml_ok(a, "grid with empty cells"))
        CHECK(strstr(a, "width=\"600\" height=\"300\"") && count(a, "clipPath id=") == 2 &&
                  strstr(a, "svgplot-clip0") && strstr(a, "svgplot-clip2"),
              "grid: 3 columns x 2 rows, one clip per plot, distinct ids");
    free(a);
    a = render_grid(cells, 0, 3);
    xml_ok(a, "grid of no plots");
    free(a);

    const double y[] = {1};
    CHECK(svgplot_series(p, "x", NULL, y, 1, 3) == -1 && svgplot_series(p, "x", NULL, NULL, 1, 0) == -1 &&
              svgplot_series(NULL, "x", NULL, y, 1, 0) == -1,
          "errors: bad style, no y, no plot");
    CHECK(svgplot_series(p, "x", NULL, NULL, 0, 0) == 0, "errors: an empty series is fine");
    CHECK(svgplot_range(p, 1, 1, NAN, NAN) == -1 && svgplot_range(p, NAN, NAN, 2, 1) == -1 &&
              svgplot_range(q, 0, 10, NAN, NAN) == -1 && svgplot_range(p, INFINITY, NAN, NAN, NAN) == -1,
          "errors: empty, reversed, non-positive log or infinite range");
    CHECK(svgplot_range(q, 1, 10, NAN, 100) == 0, "range: partly fixed");
    FILE *f = tmpfile();
    CHECK(f && svgplot_write(p, f, 10, 200) == -1 && svgplot_write(NULL, f, 300, 200) == -1 &&
              svgplot_write(p, NULL, 300, 200) == -1 && svgplot_grid_write(cells, 4, 0, f, 200, 100) == -1,
          "errors: too small, no plot, no stream, no columns");
    if (f) fclose(f);
    f = fopen("/dev/full", "w");
    if (f) {
        CHECK(svgplot_write(p, f, 300, 200) == -1, "errors: a write error is reported");
        fclose(f);
    } else {
        SKIP("errors: a write error is reported", "no /dev/full");
    }
    svgplot_free(p);
    svgplot_free(q);
    svgplot_free(NULL);
}

/* A plot with everything in it, for the determinism and locale tests. */
static svgplot *full_plot(void)
{
    double x[50], y[50], z[50];
    for (int i = 0; i < 50; i++) {
        x[i] = 0.01 * (i + 1);
        y[i] = sin(i * 0.3) * 1.234567;
        z[i] = i % 7 == 0 ? NAN : cos(i * 0.2) + 2.5;
    }
    svgplot *p = svgplot_new("all, with 1.5 \xc3\xa9", "t (s)", "angle (deg)", 0, 0);
    if (p == NULL) return NULL;
    svgplot_series(p, "sin", x, y, 50, SVGPLOT_LINE);
    svgplot_series(p, "cos", x, z, 50, SVGPLOT_MARKERS);
    svgplot_series(p, "stems", x, y, 10, SVGPLOT_STEMS);
    svgplot_vline(p, 0.255, "cut 0.255");
    return p;
}

static void test_determinism(void)
{
    svgplot *p = full_plot(), *q = full_plot();
    if (!CHECK(p && q, "determinism: plots created")) return;
    char *a = render(p, 640, 400), *b = render(p, 640, 400), *c = render(q, 640, 400);
    xml_ok(a, "full plot");
    CHECK(a && b && c && strcmp(a, b) == 0 && strcmp(a, c) == 0,
          "determinism: the same plot twice, and an identically built one, give the same bytes");
    svgplot *cells[2] = {p, q};
    char *g1 = render_grid(cells, 2, 2), *g2 = render_grid(cells, 2, 2);
    CHECK(g1 && g2 && strcmp(g1, g2) == 0, "determinism: grids");
    xml_ok(g1, "grid");

    /* the same bytes under a LC_NUMERIC with a decimal comma, where one is installed */
    static const char *const locales[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8",
                                          "de_DE", "fr_FR", "nl_NL.UTF-8", "ru_RU.UTF-8"};
    const char *found = NULL;
    for (size_t i = 0; i < sizeof locales / sizeof *locales && !found; i++)
        if (setlocale(LC_NUMERIC, locales[i]) != NULL) {
            if (strcmp(localeconv()->decimal_point, ".") != 0) found = locales[i];
            else setlocale(LC_NUMERIC, "C");
        }
    if (found) {
        char *d = render(p, 640, 400);
        FILE *f = tmpfile();
        char *csv = NULL;
        if (f && csv_row(f, NULL, (const double[]){0.5, 1.25e-7}, 2) == 0) csv = slurp(f);
        if (f) fclose(f);
        setlocale(LC_NUMERIC, "C");
        CHECKF(a && d && strcmp(a, d) == 0, "locale: %s gives the same SVG bytes", found);
        CHECKF(csv && strcmp(csv, "0.5,1.25e-07\n") == 0, "locale: %s gives the same CSV", found);
        free(csv);
        free(d);
    } else {
        SKIP("locale: same bytes under a decimal comma", "no such locale installed");
    }
    free(a);
    free(b);
    free(c);
    free(g1);
    free(g2);
    svgplot_free(p);
    svgplot_free(q);
}

/* ------------------------------------------------------------------ CSV */

static void test_csv(void)
{
    FILE *f = tmpfile();
    if (!CHECK(f != NULL, "csv: temporary file")) return;
    const char *names[] = {"clip", "b,c", "d\"e", " f", "g"};
    int rc = csv_header(f, names, 5);
    rc |= csv_row(f, "walk, fast", (const double[]){0.1, 1.0 / 3, NAN, INFINITY}, 4);
    rc |= csv_row(f, NULL, (const double[]){-INFINITY, -0.0, 1e-20, 123456789012.0}, 4);
    rc |= csv_row(f, "only", NULL, 0);
    char *s = slurp(f);
    fclose(f);
    CHECK(rc == 0, "csv: writes succeed");
    int same = s && strcmp(s, "clip,\"b,c\",\"d\"\"e\",\" f\",g\n"
                              "\"walk, fast\",0.1,0.333333333,nan,inf\n"
                              "-inf,0,1e-20,1.23456789e+11\n"
                              "only\n") == 0;
    if (!CHECK(same, "csv: quoting, %.9g, nan and inf")) printf("got:\n%s", s ? s : "nothing\n");
    free(s);
    f = fopen("/dev/full", "w");
    if (f) {
        setvbuf(f, NULL, _IONBF, 0); /* unbuffered, so that the error shows at once */
        CHECK(csv_row(f, "x", (const double[]){1}, 1) == -1, "csv: a write error is reported");
        fclose(f);
    }
}

int main(void)
{
    test_xml_checker();
    test_ticks();
    test_escaping();
    test_tick_labels();
    test_skipping();
    test_stems();
    test_legend();
    test_empty_and_errors();
    test_determinism();
    test_csv();
    return check_done();
}
