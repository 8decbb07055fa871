/*
 * test_bench_report.c - the benchmark's matched-error interpolation and aggregation
 * (programs/bench/report.c): the numbers of report.md's tables; and report.md as a user reads
 * it when a reference row (gauss-rd, bench_codec.reference) stands beside a codec: the
 * reference in the mean-error columns only, in parentheses, never in bold, not in the speed
 * table; the codec's row keeps its columns and the bold best.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "bench.h"
#include "report.h"

static bench_point pt(double err, double ratio)
{
    bench_point p;
    memset(&p, 0, sizeof p);
    p.rot_mean = err;
    p.ratio_f32 = ratio;
    return p;
}

/* The line of report.md that starts with start (the first), into line; 0 if none. */
static int report_line(const char *path, const char *start, char *line, size_t cap, int *count)
{
    FILE *f = fopen(path, "r");
    char buf[4096];
    int found = 0;
    *count = 0;
    if (!f) return 0;
    while (fgets(buf, sizeof buf, f))
        if (!strncmp(buf, start, strlen(start))) {
            if (!found) snprintf(line, cap, "%.*s", (int)strcspn(buf, "\n"), buf);
            found = 1;
            ++*count;
        }
    fclose(f);
    return found;
}

static int count_of(const char *s, const char *what)
{
    int n = 0;
    for (const char *p = strstr(s, what); p; p = strstr(p + 1, what)) n++;
    return n;
}

static void test_reference_row(void)
{
    const char *dir = getenv("SISR_TMP");
    if (!dir) dir = "/tmp";
    /* one clip, three settings each: the wavelet at mean 0.04 .. 3 deg, max 10x, FK 0.05 ..
     * 2; the reference at more ratio for every mean */
    enum { NS = 3 };
    bench_record rec[2 * NS];
    memset(rec, 0, sizeof rec);
    const double mean[NS] = {0.04, 0.3, 3.0}, bytes_w[NS] = {400, 100, 20}, bytes_g[NS] = {200, 50, 5};
    for (int c = 0; c < 2; c++)
        for (int s = 0; s < NS; s++) {
            bench_record *r = &rec[c * NS + s];
            strcpy(r->dataset, "d");
            strcpy(r->clip, "d/a.bvh");
            strcpy(r->codec, c ? "gauss-rd" : "wavelet");
            snprintf(r->setting, sizeof r->setting, "s%d", s);
            r->setting_index = s;
            r->frames = 100;
            r->channels = 10;
            r->seconds = 1;
            r->f32_bytes = 4000;
            r->bvh_bytes = 10000;
            r->bytes = c ? bytes_g[s] : bytes_w[s];
            r->enc_s = r->dec_s = 0.01;
            r->err.rot_values = 1000;
            r->err.rot_mean = mean[s];
            r->err.rot_max = 10 * mean[s];
            r->err.fk_max = 0.05 * (s + 1) * (s + 1);
        }
    const bench_codec *codecs[2] = {&bench_codec_wavelet, &bench_codec_gauss_rd};
    int rc = bench_write_report(dir, rec, 2 * NS, codecs, 2, "test");
    CHECK(rc == 0, "report: written with a reference row");
    char path[1024], g[4096] = "", w[4096] = "";
    snprintf(path, sizeof path, "%s/report.md", dir);
    int ng = 0, nw = 0;
    report_line(path, "| gauss-rd |", g, sizeof g, &ng);
    report_line(path, "| wavelet |", w, sizeof w, &nw);
    CHECKF(ng == 1 && nw == 2, "report: one gauss-rd row (not in the speed table), two wavelet rows (%d, %d)", ng, nw);
    CHECKF(count_of(g, "n/a") == 5, "report: the reference's max and FK columns are n/a: %s", g);
    CHECKF(!strncmp(g, "| gauss-rd | (", 14), "report: its mean columns in parentheses: %s", g);
    CHECKF(!strstr(g, "**"), "report: the reference is never bold: %s", g);
    CHECKF(count_of(w, "**") == 2 * (10 - count_of(w, " - |") - count_of(w, ">= ")),
           "report: the wavelet is still the best of every column it reaches: %s", w);
}

int main(void)
{
    /* two points: at 0.1 deg ratio 20, at 1 deg ratio 80: log-log line, at 0.316 deg 40 */
    bench_point a[4] = {pt(0.1, 20), pt(1.0, 80), pt(0.5, 30), pt(0.6, 25)}; /* the 4th is dominated */
    double r = bench_ratio_at(a, 2, 0, sqrt(0.1));
    CHECKF(fabs(r - 40) < 1e-9, "interpolation in log-log between two points (%.12g)", r);
    CHECK(fabs(bench_ratio_at(a, 2, 0, 0.1) - 20) < 1e-12, "at a measured point: its ratio");
    CHECK(isnan(bench_ratio_at(a, 2, 0, 0.05)), "more accurate than any setting: no value");
    CHECK(isnan(bench_ratio_at(a, 2, 0, 2.0)), "looser than every setting: no interpolated value");
    /* the envelope is the measured Pareto front: a point between two others is what the codec
     * does there (not the line through its neighbours); a dominated one is ignored */
    CHECK(fabs(bench_ratio_at(a, 3, 0, 0.5) - 30) < 1e-12, "a measured point between two others is used");
    double r4 = bench_ratio_at(a, 4, 0, 0.6);
    double want = exp(log(30) + (log(0.6) - log(0.5)) / (log(1.0) - log(0.5)) * (log(80) - log(30)));
    CHECKF(fabs(r4 - want) < 1e-9, "a dominated point is ignored (%.6g vs %.6g)", r4, want);
    /* but a point above the line raises it */
    bench_point b[3] = {pt(0.1, 20), pt(1.0, 80), pt(0.5, 70)};
    CHECK(fabs(bench_ratio_at(b, 3, 0, 0.5) - 70) < 1e-12, "envelope follows the better point");
    /* lossless: the same ratio at every target */
    bench_point l = pt(0, 5);
    l.lossless = 1;
    CHECK(bench_ratio_at(&l, 1, 0, 0.05) == 5 && bench_ratio_at(&l, 1, 2, 1.0) == 5, "lossless: every target");

    /* aggregation: totals over clips, the shared model once, errors weighted by values */
    bench_record rec[2];
    memset(rec, 0, sizeof rec);
    for (int i = 0; i < 2; i++) {
        strcpy(rec[i].dataset, "d");
        strcpy(rec[i].codec, "c");
        rec[i].frames = 100;
        rec[i].channels = 10;
        rec[i].f32_bytes = 4000;
        rec[i].bvh_bytes = 10000;
        rec[i].shared_bytes = 200;
        rec[i].seconds = 1;
        rec[i].err.rot_values = (size_t)(i ? 3000 : 1000);
        rec[i].err.rot_mean = i ? 2.0 : 1.0;
        rec[i].err.rot_max = i ? 3.0 : 5.0;
    }
    rec[0].bytes = 100;
    rec[1].bytes = 300;
    bench_point p;
    int rc = bench_aggregate(rec, 2, "d", "c", 0, &p);
    CHECKF(rc == 0 && fabs(p.ratio_f32 - 8000.0 / 600.0) < 1e-12, "aggregate: ratio = total f32 / (bytes + shared once) (%.6g)", p.ratio_f32);
    CHECKF(fabs(p.rot_mean - 1.75) < 1e-12 && p.rot_max == 5.0, "aggregate: mean weighted by values (%.6g), max of maxima", p.rot_mean);
    CHECKF(fabs(p.bits_per_value - 8.0 * 600 / 2000) < 1e-12, "aggregate: bits per channel-sample (%.6g)", p.bits_per_value);
    rec[1].failed = 1;
    CHECK(bench_aggregate(rec, 2, "d", "c", 0, &p) == -1, "aggregate: a failed run fails the point");
    test_reference_row();
    return check_done();
}
