/*
 * report.h - what sisr-bench does with its measurements: one record per (clip, codec,
 * setting) run, aggregated per dataset into rate-distortion curves, interpolated at matched
 * errors for the tables of report.md, and drawn as SVG plots.
 */
#ifndef SISR_BENCH_REPORT_H
#define SISR_BENCH_REPORT_H

#include <stdio.h>

#include "bench.h"

typedef struct {
    char dataset[64], clip[160], codec[24], setting[64];
    double param;
    int setting_index;
    size_t frames, channels;
    double seconds;            /* of motion */
    double bvh_bytes, f32_bytes, bytes; /* bytes: the clip's own compressed bytes */
    double shared_bytes;       /* the dataset's shared model (same in every record of it) */
    double enc_s, dec_s;       /* seconds */
    double peak_kb;            /* peak RSS growth of the run (encode + decode), KiB */
    double pose_ns;            /* decode ns per pose (bench_pose_timer); 0: not measured */
    double play_ns[BENCH_PLAY_MODES]; /* playback ns per pose (bench_play_timer); 0: not measured */
    int lossless;
    bench_errors err;
    int failed;                /* 1: the codec returned an error (sizes/errors meaningless) */
} bench_record;

/* One point of a codec's rate-distortion curve on a dataset: every clip at one setting. */
typedef struct {
    double ratio_f32, ratio_bvh;  /* total float32 (BVH) bytes / (clip bytes + shared bytes) */
    double bits_per_value;        /* compressed bits per channel-sample */
    double bytes_per_second;      /* compressed bytes per second of motion */
    double rot_mean, rot_rms, rot_max, geo_mean, geo_max, fk_mean, fk_max, shell_max, shell_p99;
    double pos_max;
    double enc_mbs, dec_mbs;      /* MB of BVH text per second */
    double peak_mb;               /* largest peak of a run */
    double pose_ns;               /* decode ns per pose, frame-weighted over the clips; 0: none */
    double play_ns[BENCH_PLAY_MODES]; /* playback ns per pose, frame-weighted; 0: none */
    double bytes;                 /* the clips' compressed bytes (+ shared) */
    int setting_index;
    char setting[64];
    int lossless, nclips;
} bench_point;

/* The aggregate of the records of (dataset, codec, setting index).  Returns 0, or -1 if there
 * is no record or one of them failed. */
int bench_aggregate(const bench_record *r, size_t nr, const char *dataset, const char *codec,
                    int setting_index, bench_point *p);

/* The ratio (vs float32) a codec reaches at an error target, on the lower envelope of its
 * points: error(p) read from the point by `which` (0 mean rotation, 1 max rotation, 2 max
 * FK position, 3 mean geodesic), interpolated linearly in log(error) - log(ratio) between the
 * two envelope points around the target.  NaN when the target is outside the range the
 * points cover (no extrapolation); a lossless codec's ratio at any target. */
double bench_ratio_at(const bench_point *pts, int npts, int which, double target);
double bench_point_error(const bench_point *p, int which);

/* Writes results.csv, report.md and the plots (DIR/plot-DATASET-KIND.svg) for all records. */
int bench_write_csv(FILE *out, const bench_record *r, size_t nr);
int bench_write_report(const char *dir, const bench_record *r, size_t nr,
                       const bench_codec *const *codecs, int ncodecs, const char *command);

#endif
