/* report.c - aggregation, matched-error interpolation, results.csv, report.md and the SVG
 * plots of sisr-bench (report.h). */
#define _POSIX_C_SOURCE 200809L
#include "report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "svgplot.h"

int bench_aggregate(const bench_record *r, size_t nr, const char *dataset, const char *codec,
                    int setting_index, bench_point *p)
{
    memset(p, 0, sizeof *p);
    double bytes = 0, f32 = 0, bvh = 0, values = 0, secs = 0, shared = 0, enc = 0, dec = 0;
    double rot_n = 0, rot_sum = 0, rot_sq = 0, fr = 0, geo_sum = 0, fk_sum = 0, pose = 0;
    double play[BENCH_PLAY_MODES] = {0};
    int n = 0, all_posed = 1, all_played = 1;
    for (size_t i = 0; i < nr; i++) {
        const bench_record *x = &r[i];
        if (strcmp(x->dataset, dataset) || strcmp(x->codec, codec) || x->setting_index != setting_index) continue;
        if (x->failed) return -1;
        if (n == 0) {
            snprintf(p->setting, sizeof p->setting, "%s", x->setting);
            p->lossless = x->lossless;
            shared = x->shared_bytes;
        }
        n++;
        bytes += x->bytes;
        f32 += x->f32_bytes;
        bvh += x->bvh_bytes;
        values += (double)x->frames * (double)x->channels;
        secs += x->seconds;
        enc += x->enc_s;
        dec += x->dec_s;
        double rn = (double)x->err.rot_values;
        rot_n += rn;
        rot_sum += x->err.rot_mean * rn;
        rot_sq += x->err.rot_rms * x->err.rot_rms * rn;
        fr += (double)x->frames;
        geo_sum += x->err.geo_mean * (double)x->frames;
        fk_sum += x->err.fk_mean * (double)x->frames;
        if (x->pose_ns > 0) pose += x->pose_ns * (double)x->frames;
        else all_posed = 0;
        for (int m = 0; m < BENCH_PLAY_MODES; m++) {
            if (x->play_ns[m] > 0) play[m] += x->play_ns[m] * (double)x->frames;
            else all_played = 0;
        }
        p->rot_max = fmax(p->rot_max, x->err.rot_max);
        p->geo_max = fmax(p->geo_max, x->err.geo_max);
        p->fk_max = fmax(p->fk_max, x->err.fk_max);
        p->pos_max = fmax(p->pos_max, x->err.pos_max);
        p->shell_max = fmax(p->shell_max, x->err.shell_max);
        p->shell_p99 = fmax(p->shell_p99, x->err.shell_p99); /* the worst clip's */
        p->peak_mb = fmax(p->peak_mb, x->peak_kb / 1024.0);
    }
    if (n == 0) return -1;
    double total = bytes + shared;
    p->nclips = n;
    p->setting_index = setting_index;
    p->ratio_f32 = f32 / total;
    p->ratio_bvh = bvh / total;
    p->bits_per_value = values > 0 ? 8.0 * total / values : 0;
    p->bytes_per_second = secs > 0 ? total / secs : 0;
    p->rot_mean = rot_n > 0 ? rot_sum / rot_n : 0;
    p->rot_rms = rot_n > 0 ? sqrt(rot_sq / rot_n) : 0;
    p->geo_mean = fr > 0 ? geo_sum / fr : 0;
    p->fk_mean = fr > 0 ? fk_sum / fr : 0;
    p->enc_mbs = enc > 0 ? bvh / enc / 1e6 : 0;
    p->dec_mbs = dec > 0 ? bvh / dec / 1e6 : 0;
    p->pose_ns = all_posed && fr > 0 ? pose / fr : 0;
    for (int m = 0; m < BENCH_PLAY_MODES; m++) p->play_ns[m] = all_played && fr > 0 ? play[m] / fr : 0;
    p->bytes = total;
    return 0;
}

double bench_point_error(const bench_point *p, int which)
{
    switch (which) {
    case 0: return p->rot_mean;
    case 1: return p->rot_max;
    case 2: return p->fk_max;
    default: return p->geo_mean;
    }
}

static int cmp_err(const void *a, const void *b)
{
    const double *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return x[1] > y[1] ? -1 : x[1] < y[1]; /* larger ratio first */
}

/* The lower envelope: points sorted by error, each with a ratio above every point of smaller
 * or equal error.  e[k], q[k]; returns the count. */
static int envelope(const bench_point *pts, int npts, int which, double *e, double *q)
{
    double *xy = malloc(2 * (size_t)(npts ? npts : 1) * sizeof *xy);
    if (!xy) return 0;
    int n = 0;
    for (int i = 0; i < npts; i++) {
        double err = bench_point_error(&pts[i], which);
        if (!isfinite(err) || !(pts[i].ratio_f32 > 0)) continue;
        xy[2 * n] = err;
        xy[2 * n + 1] = pts[i].ratio_f32;
        n++;
    }
    qsort(xy, (size_t)n, 2 * sizeof *xy, cmp_err);
    int m = 0;
    for (int i = 0; i < n; i++)
        if (m == 0 || xy[2 * i + 1] > q[m - 1]) {
            e[m] = xy[2 * i];
            q[m] = xy[2 * i + 1];
            m++;
        }
    free(xy);
    return m;
}

/* *bound = 1 when the target lies beyond the loosest point: the value returned is then what
 * the codec reached at a smaller error, a lower bound of its ratio at the target. */
static double ratio_at(const bench_point *pts, int npts, int which, double target, int *bound)
{
    *bound = 0;
    if (npts == 0) return NAN;
    if (pts[0].lossless) return pts[0].ratio_f32;
    double *e = malloc((size_t)npts * sizeof *e), *q = malloc((size_t)npts * sizeof *q);
    double r = NAN;
    if (!e || !q) goto done;
    int m = envelope(pts, npts, which, e, q);
    if (m == 0 || target < e[0]) goto done;
    if (target >= e[m - 1]) {
        r = q[m - 1];
        *bound = target > e[m - 1];
        goto done;
    }
    for (int k = 0; k + 1 < m; k++)
        if (target >= e[k] && target < e[k + 1]) {
            if (e[k] <= 0) { r = q[k]; break; }
            double t = (log(target) - log(e[k])) / (log(e[k + 1]) - log(e[k]));
            r = exp(log(q[k]) + t * (log(q[k + 1]) - log(q[k])));
            break;
        }
done:
    free(e);
    free(q);
    return r;
}

double bench_ratio_at(const bench_point *pts, int npts, int which, double target)
{
    int bound;
    double r = ratio_at(pts, npts, which, target, &bound);
    return bound ? NAN : r;
}

/* ------------------------------------------------------------------ CSV */

int bench_write_csv(FILE *out, const bench_record *r, size_t nr)
{
    fprintf(out, "dataset,clip,codec,setting,param,frames,channels,seconds_of_motion,bvh_bytes,"
                 "f32_bytes,bytes,shared_bytes,ratio_f32,ratio_bvh,enc_s,dec_s,peak_kib,"
                 "rot_mean,rot_rms,rot_max,geo_mean,geo_rms,geo_max,pos_mean,pos_max,"
                 "fk_mean,fk_rms,fk_max,shell_max,shell_p99,failed,pose_ns,play_seq_ns,play_random_ns,"
                 "play_qt_ns\n");
    for (size_t i = 0; i < nr; i++) {
        const bench_record *x = &r[i];
        const bench_errors *e = &x->err;
        fprintf(out, "%s,%s,%s,\"%s\",%.9g,%zu,%zu,%.6g,%.0f,%.0f,%.0f,%.0f,%.6g,%.6g,%.6g,%.6g,"
                     "%.0f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%.6g\n",
                x->dataset, x->clip, x->codec, x->setting, x->param, x->frames, x->channels,
                x->seconds, x->bvh_bytes, x->f32_bytes, x->bytes, x->shared_bytes,
                x->bytes > 0 ? x->f32_bytes / x->bytes : 0, x->bytes > 0 ? x->bvh_bytes / x->bytes : 0,
                x->enc_s, x->dec_s, x->peak_kb, e->rot_mean, e->rot_rms, e->rot_max, e->geo_mean,
                e->geo_rms, e->geo_max, e->pos_mean, e->pos_max, e->fk_mean, e->fk_rms, e->fk_max,
                e->shell_max, e->shell_p99, x->failed, x->pose_ns, x->play_ns[BENCH_PLAY_SEQ],
                x->play_ns[BENCH_PLAY_RANDOM], x->play_ns[BENCH_PLAY_QT]);
    }
    return ferror(out) ? -1 : 0;
}

/* ------------------------------------------------------------------ report */

typedef struct {
    const bench_codec *codec;
    bench_point *pts;
    int n;
} codec_curve;

static const struct {
    int which;
    double target;
    const char *head;
} COLUMNS[] = {
    {0, 0.05, "mean 0.05"}, {0, 0.1, "mean 0.1"}, {0, 0.25, "mean 0.25"}, {0, 1.0, "mean 1"},
    {0, 2.36, "mean 2.36"}, {1, 0.1, "max 0.1"}, {1, 0.5, "max 0.5"}, {1, 2.0, "max 2"},
    {2, 0.1, "FK max 0.1"}, {2, 1.0, "FK max 1"},
};
#define NCOL (sizeof COLUMNS / sizeof COLUMNS[0])

static const char *KIND_NAME[3] = {"mean-rotation", "max-rotation", "max-fk"};
static const char *KIND_LABEL[3] = {"mean rotation error (deg)", "max rotation error (deg)",
                                    "max FK position error (cm)"};

static int write_plot(const char *dir, const char *dataset, int which, const codec_curve *cc, int nc)
{
    char title[160], path[1024];
    snprintf(title, sizeof title, "%s: ratio vs float32 against %s", dataset, KIND_LABEL[which]);
    svgplot *p = svgplot_new(title, KIND_LABEL[which], "compression ratio vs float32", 1, 1);
    if (!p) return -1;
    for (int c = 0; c < nc; c++) {
        if (cc[c].n == 0 || cc[c].pts[0].lossless || (cc[c].codec->reference && which != 0)) continue;
        double *x = malloc((size_t)cc[c].n * sizeof *x), *y = malloc((size_t)cc[c].n * sizeof *y);
        if (!x || !y) { free(x); free(y); svgplot_free(p); return -1; }
        int m = envelope(cc[c].pts, cc[c].n, which, x, y);
        svgplot_series(p, cc[c].codec->name, x, y, (size_t)m, SVGPLOT_LINE);
        free(x);
        free(y);
    }
    snprintf(path, sizeof path, "%s/plot-%s-%s.svg", dir, dataset, KIND_NAME[which]);
    FILE *f = fopen(path, "w");
    int rc = f ? svgplot_write(p, f, 900, 600) : -1;
    if (f && fclose(f) != 0) rc = -1;
    svgplot_free(p);
    return rc;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int bench_write_report(const char *dir, const bench_record *r, size_t nr,
                       const bench_codec *const *codecs, int ncodecs, const char *command)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/report.md", dir);
    FILE *out = fopen(path, "w");
    if (!out) return -1;
    /* datasets in order of appearance */
    const char *ds[64];
    int nds = 0;
    for (size_t i = 0; i < nr && nds < 64; i++) {
        int k = 0;
        while (k < nds && strcmp(ds[k], r[i].dataset)) k++;
        if (k == nds) ds[nds++] = r[i].dataset;
    }
    time_t now = time(NULL);
    char date[32];
    strftime(date, sizeof date, "%Y-%m-%d", gmtime(&now));
    fprintf(out, "# sisr-bench report\n\nMeasured %s with `%s` on %ld cores.\n\n", date, command,
            sysconf(_SC_NPROCESSORS_ONLN));
    fprintf(out, "Ratios are against raw float32 (4 bytes per channel and frame), totals over the "
                 "clips of a dataset, every byte a decoder needs counted (a model shared by the "
                 "dataset once).  Each cell is the codec's ratio at that error, interpolated in "
                 "log-log on the lower envelope of its measured settings; - when the codec never "
                 "got that accurate, >= X when its loosest setting stayed below the target (X is "
                 "then a lower bound); the best of each column in bold.  Errors are computed by "
                 "the harness (programs/bench/metrics.c) from the decoded values, the same way for "
                 "every codec: mean / max = wrap-aware Euler angle error in degrees; FK = world "
                 "position of every joint and end site, in centimetres: file units times the unit sisr "
                 "guesses from the skeleton (SPEC.md 10.1, sisr_skeleton_cm_per_unit: 1 for the CMU "
                 "Daz/iClone and Bandai-Namco rigs, 2.54 / 0.45 = 5.644 for the CMU MotionBuilder "
                 "rigs), the unit sisr-fk's bounds are given in.\n\n");
    fprintf(out, "Codecs:\n\n");
    for (int c = 0; c < ncodecs; c++) fprintf(out, "- **%s**: %s\n", codecs[c]->name, codecs[c]->about);
    fprintf(out, "\n");
    int rc = 0;
    for (int d = 0; d < nds; d++) {
        codec_curve *cc = calloc((size_t)ncodecs, sizeof *cc);
        if (!cc) { rc = -1; break; }
        size_t nclips = 0;
        double frames = 0, bvh = 0;
        for (size_t i = 0; i < nr; i++)
            if (!strcmp(r[i].dataset, ds[d]) && !strcmp(r[i].codec, r[0].codec) && r[i].setting_index == 0) {
                nclips++;
                frames += (double)r[i].frames;
                bvh += r[i].bvh_bytes;
            }
        for (int c = 0; c < ncodecs; c++) {
            cc[c].codec = codecs[c];
            cc[c].pts = calloc(256, sizeof *cc[c].pts);
            if (!cc[c].pts) { rc = -1; break; }
            for (int s = 0; s < 256; s++)
                if (bench_aggregate(r, nr, ds[d], codecs[c]->name, s, &cc[c].pts[cc[c].n]) == 0) cc[c].n++;
        }
        double f32 = 0;
        for (size_t i = 0; i < nr; i++)
            if (!strcmp(r[i].dataset, ds[d]) && !strcmp(r[i].codec, r[0].codec) && r[i].setting_index == 0)
                f32 += r[i].f32_bytes;
        fprintf(out, "## %s (%zu clips, %.0f frames, %.1f MB of BVH)\n\n", ds[d], nclips, frames, bvh / 1e6);
        fprintf(out, "Ratio vs float32 at matched error (rotation in degrees, FK in cm); the ratio vs "
                     "the BVH text is %.3f times these:\n\n| codec |", f32 > 0 ? bvh / f32 : 0);
        for (size_t k = 0; k < NCOL; k++) fprintf(out, " %s |", COLUMNS[k].head);
        fprintf(out, "\n|---|");
        for (size_t k = 0; k < NCOL; k++) fprintf(out, "---|");
        fprintf(out, "\n");
        double best[NCOL];
        for (size_t k = 0; k < NCOL; k++) {
            best[k] = 0;
            for (int c = 0; c < ncodecs; c++) {
                int bound;
                if (codecs[c]->reference) continue;
                double v = ratio_at(cc[c].pts, cc[c].n, COLUMNS[k].which, COLUMNS[k].target, &bound);
                if (isfinite(v) && !bound && v > best[k]) best[k] = v;
            }
        }
        for (int c = 0; c < ncodecs; c++) {
            if (cc[c].n == 0) continue;
            fprintf(out, "| %s |", codecs[c]->name);
            for (size_t k = 0; k < NCOL; k++) {
                int bound;
                if (codecs[c]->reference && COLUMNS[k].which != 0) { /* its errors are Gaussian: no max */
                    fprintf(out, " n/a |");
                    continue;
                }
                double v = ratio_at(cc[c].pts, cc[c].n, COLUMNS[k].which, COLUMNS[k].target, &bound);
                if (!isfinite(v)) fprintf(out, " - |");
                else if (codecs[c]->reference) fprintf(out, bound ? " (>= %.1f) |" : " (%.1f) |", v);
                else if (bound) fprintf(out, " >= %.1f |", v);
                else if (v == best[k]) fprintf(out, " **%.1f** |", v);
                else fprintf(out, " %.1f |", v);
            }
            fprintf(out, "\n");
        }
        fprintf(out, "\nSpeed and memory (medians over the codec's settings; MB of BVH text per "
                     "second, whole dataset; peak = largest resident-memory growth of one "
                     "encode + decode; decode ns/pose = the decoder's own time for one frame, "
                     "thread CPU time, median of %d rounds (programs/bench/pose_time.c): ACL "
                     "samples every frame (seek + decompress_tracks, no Euler conversion), sisr "
                     "decodes the whole clip to values with sisr_decompress_motion on one thread "
                     "and divides by the frames; - when the codec has no pose timer):\n\n"
                     "| codec | settings | encode MB/s | decode MB/s | decode ns/pose | peak MB | "
                     "bits per value (finest .. coarsest) | bytes per second of motion (finest .. coarsest) |\n"
                     "|---|---|---|---|---|---|---|---|\n", BENCH_POSE_ROUNDS);
        for (int c = 0; c < ncodecs; c++) {
            if (cc[c].n == 0 || codecs[c]->reference) continue;
            double *e = malloc((size_t)cc[c].n * sizeof *e), *dd = malloc((size_t)cc[c].n * sizeof *dd);
            double *pn = malloc((size_t)cc[c].n * sizeof *pn);
            double peak = 0;
            int npn = 0;
            if (!e || !dd || !pn) { free(e); free(dd); free(pn); rc = -1; break; }
            for (int s = 0; s < cc[c].n; s++) {
                e[s] = cc[c].pts[s].enc_mbs;
                dd[s] = cc[c].pts[s].dec_mbs;
                if (cc[c].pts[s].pose_ns > 0) pn[npn++] = cc[c].pts[s].pose_ns;
                peak = fmax(peak, cc[c].pts[s].peak_mb);
            }
            qsort(e, (size_t)cc[c].n, sizeof *e, cmp_dbl);
            qsort(dd, (size_t)cc[c].n, sizeof *dd, cmp_dbl);
            qsort(pn, (size_t)npn, sizeof *pn, cmp_dbl);
            char pose[32] = "-";
            if (npn == cc[c].n) snprintf(pose, sizeof pose, "%.0f", pn[npn / 2]);
            free(pn);
            fprintf(out, "| %s | %d | %.2f | %.2f | %s | %.1f | %.3f .. %.3f | %.0f .. %.0f |\n", codecs[c]->name,
                    cc[c].n, e[cc[c].n / 2], dd[cc[c].n / 2], pose, peak, cc[c].pts[0].bits_per_value,
                    cc[c].pts[cc[c].n - 1].bits_per_value, cc[c].pts[0].bytes_per_second,
                    cc[c].pts[cc[c].n - 1].bytes_per_second);
            free(e);
            free(dd);
        }
        int played = 0;
        for (int c = 0; c < ncodecs; c++)
            for (int s = 0; s < cc[c].n; s++) played |= cc[c].pts[s].play_ns[0] > 0;
        if (played) {
            fprintf(out, "\nPlayback (`--playback`; ns per pose, thread CPU time, median of %d rounds, "
                         "frame-weighted over the clips, programs/bench/pose_time.c): *sequential* every "
                         "frame at the file's rate from the first in the codec's own layout (sisr: the "
                         "file's channels; ACL: its local transforms), each pass decoding from the "
                         "compressed bytes; *random* one pose at a random time between frames, cold "
                         "(sisr decodes the block holding it; ACL seeks and interpolates), %d times; "
                         "*local QT* sequential in local quaternions and translations (sisr "
                         "SISR_LAYOUT_LOCAL_QT; for ACL its sequential figure):\n\n"
                         "| codec | setting | bytes | FK max cm | sequential | random | local QT |\n"
                         "|---|---|---|---|---|---|---|\n", BENCH_POSE_ROUNDS, BENCH_PLAY_TIMES);
            for (int c = 0; c < ncodecs; c++)
                for (int s = 0; s < cc[c].n; s++) {
                    const bench_point *pt = &cc[c].pts[s];
                    if (!(pt->play_ns[0] > 0)) continue;
                    fprintf(out, "| %s | %s | %.0f | %.3g | %.0f | %.0f | %.0f |\n", codecs[c]->name, pt->setting,
                            pt->bytes, pt->fk_max, pt->play_ns[BENCH_PLAY_SEQ], pt->play_ns[BENCH_PLAY_RANDOM],
                            pt->play_ns[BENCH_PLAY_QT]);
                }
        }
        fprintf(out, "\nPlots: ");
        for (int w = 0; w < 3; w++) {
            if (write_plot(dir, ds[d], w, cc, ncodecs)) rc = -1;
            fprintf(out, "%s[%s](plot-%s-%s.svg)", w ? ", " : "", KIND_NAME[w], ds[d], KIND_NAME[w]);
        }
        fprintf(out, ".\n\n");
        for (int c = 0; c < ncodecs; c++) free(cc[c].pts);
        free(cc);
    }
    fprintf(out, "## For reference: published numbers (../shared/BASELINES.md)\n\n"
                 "| method | data | ratio | error |\n|---|---|---|---|\n"
                 "| Li et al. 2010 (the paper sisr implements) | CMU | 19:1 (weights not quantised), 37:1 (quantised) | mean fitting error 2.36 deg (training), 3.18 / 3.56 deg (novel walk / run) |\n"
                 "| Arikan 2006 | 6 h 34 min of mocap, 120 Hz | 30.4:1 | \"little visible degradation\" |\n"
                 "| Beaudoin et al. 2007 (wavelets) | 62 channels, 120 Hz | up to 35:1 | high pose fidelity |\n"
                 "| ACL 2.1 | CMU, 2534 clips, 24 fps | 21.77:1 vs 10 float32 per bone | max 0.0495 cm (3 cm shell) |\n");
    if (fclose(out) != 0) rc = -1;
    return rc;
}
