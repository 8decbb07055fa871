/*
 * segment_dump.c - development tool (`make experiments` builds it): run the speed
 * normalisation of lib/compress/segment.h on BVH files and print the cuts, segments, average
 * length and factor.
 *
 *   make experiments
 *   build/tools/segment_dump [-q] [-v] [-e EPS_S] [-s SUPPORT] [-g GAP_S] [-c ENV_HZ] [-C ENV_ORDER]
 *                     [-m SMOOTH_HZ] [-a ACTIVE] [-p PROM] [-L LEN] [-k K] file.bvh...
 * -q prints one summary line per file (no cut list), -v the clusters too; -k K skips the first K frames (the
 * cgspeed files start with a T-pose reference frame).
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bvh.h"
#include "segment.h"
#include "sisr.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int dump(const char *path, const seg_params *p, int quiet, int verbose, size_t skip)
{
    sisr_motion m;
    char err[1024];
    if (sisr_motion_read_path(path, &m, err, sizeof err) != SISR_OK) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    bvh_header h = m.skel;
    size_t nc = (size_t)h.nchannels, n = (size_t)m.frames;
    double *v = m.values;
    int ret = 1;
    if (v) {
        seg_result r;
        double t0 = now();
        if (skip > n) skip = n;
        n -= skip;
        int rc = sisri_seg_analyze_bvh(&h, v + skip * nc, n, p, &r);
        double dt = now() - t0;
        if (rc == SISR_OK) {
            printf("%s: %zu frames @ %.1f fps, %d series (%d active), %d extrema: %d cuts, "
                   "%d segments, avg %.1f frames (%.3f s), factor %.4f, %.1f ms\n",
                   path, n, 1.0 / h.frame_time, r.nseries, r.nactive, r.nextrema, r.ncuts,
                   r.nsegs, r.avg_len, r.avg_len * h.frame_time, r.factor, dt * 1e3);
            if (!quiet) {
                printf("  cuts:");
                for (int i = 0; i < r.ncuts; i++) printf(" %d", r.cuts[i]);
                printf("\n  lengths:");
                for (int i = 0; i < r.nsegs; i++) printf(" %d", r.segs[i].len);
                printf("\n");
            }
            if (verbose) {
                printf("  clusters (t support apd, * = cut):\n");
                for (int i = 0; i < r.nclusters; i++)
                    printf("    %8.1f %3d %5.1f%s\n", r.clusters[i].t, r.clusters[i].support,
                           r.clusters[i].apd, r.clusters[i].accepted ? " *" : "");
            }
            ret = 0;
        } else {
            fprintf(stderr, "%s: segmentation failed (%d)\n", path, rc);
        }
        sisri_seg_result_free(&r);
    }
    sisr_motion_free(&m);
    return ret;
}

int main(int argc, char **argv)
{
    seg_params p;
    sisri_seg_params_default(&p);
    int quiet = 0, verbose = 0, bad = 0, i = 1;
    size_t skip = 0;
    for (; i < argc && argv[i][0] == '-'; i++) {
        if (!strcmp(argv[i], "-v")) {
            verbose = 1;
            continue;
        }
        if (!strcmp(argv[i], "-q")) {
            quiet = 1;
            continue;
        }
        if (i + 1 >= argc) break;
        double val = atof(argv[i + 1]);
        switch (argv[i][1]) {
        case 'e': p.epsilon = val; break;
        case 's': p.min_support = val; break;
        case 'g': p.min_gap = val; break;
        case 'c': p.env_hz = val; break;
        case 'C': p.env_order = (int)val; break;
        case 'm': p.smooth_hz = val; break;
        case 'a': p.active_frac = val; break;
        case 'p': p.min_prominence = val; break;
        case 'L': p.target_len = val; break;
        case 'k': skip = (size_t)val; break;
        default: fprintf(stderr, "unknown option %s\n", argv[i]); return 2;
        }
        i++;
    }
    for (; i < argc; i++) bad |= dump(argv[i], &p, quiet, verbose, skip);
    return bad;
}
