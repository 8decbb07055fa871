/*
 * test_bench_report.c - the benchmark's matched-error interpolation and aggregation
 * (programs/bench/report.c): the numbers of report.md's tables.
 */
#include <math.h>
#include <string.h>

#include "check.h"
#include "report.h"

static bench_point pt(double err, double ratio)
{
    bench_point p;
    memset(&p, 0, sizeof p);
    p.rot_mean = err;
    p.ratio_f32 = ratio;
    return p;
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
    return check_done();
}
