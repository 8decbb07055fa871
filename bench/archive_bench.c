/*
 * archive_bench.c - playback access through the C API (issue 6), for bench/archive.sh:
 *
 *   archive_bench ARCHIVE [RANGES [LEN]]
 *
 * 1. Full decode of every clip into a float buffer (sisr_archive_decode_frames), and through
 *    the verified text path (sisr_archive_decode to nothing): nanoseconds per pose, median of
 *    3 passes.
 * 2. RANGES random frame ranges of LEN frames (default 200 of 100; fixed seed): with the
 *    archive open (index read once), and cold (open + range, a new FILE each time): latency
 *    median and 95th percentile, bytes read per range.
 * Prints markdown table rows; the caller adds the headers and the machine notes.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sisr.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static uint64_t rng = 0x2545F4914F6CDD1Du;
static uint64_t next_rand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

static void die(const char *what, sisr_dctx *d)
{
    fprintf(stderr, "archive_bench: %s: %s\n", what, d ? sisr_dctx_message(d) : "");
    exit(1);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: archive_bench ARCHIVE [RANGES [LEN]]\n");
        return 2;
    }
    int nranges = argc > 2 ? atoi(argv[2]) : 200;
    uint64_t len = argc > 3 ? (uint64_t)atoll(argv[3]) : 100;
    sisr_dctx *d = sisr_dctx_create();
    FILE *f = fopen(argv[1], "rb");
    if (!f) die(argv[1], NULL);
    sisr_archive *a;
    if (sisr_archive_open(d, f, &a) != SISR_OK) die("open", d);
    size_t n = sisr_archive_clips(a);
    uint64_t frames = 0, maxf = 0, values = 0;
    unsigned maxc = 0;
    for (size_t i = 0; i < n; i++) {
        sisr_clip_entry e;
        sisr_archive_entry(a, i, &e);
        frames += e.frames;
        values += e.frames * e.channels;
        if (e.frames > maxf) maxf = e.frames;
        if (e.channels > maxc) maxc = e.channels;
    }
    float *buf = malloc((size_t)maxf * maxc * sizeof *buf);
    if (!buf) die("out of memory", NULL);
    double tf[3], tt[3];
    for (int pass = 0; pass < 3; pass++) {
        double t0 = now();
        for (size_t i = 0; i < n; i++) {
            sisr_clip_entry e;
            sisr_archive_entry(a, i, &e);
            if (sisr_archive_decode_frames(a, i, 0, e.frames, buf) != SISR_OK) die("decode_frames", d);
        }
        tf[pass] = now() - t0;
        t0 = now();
        for (size_t i = 0; i < n; i++)
            if (sisr_archive_decode(a, i, NULL) != SISR_OK) die("decode", d);
        tt[pass] = now() - t0;
    }
    qsort(tf, 3, sizeof *tf, cmp_d);
    qsort(tt, 3, sizeof *tt, cmp_d);
    printf("| full decode to floats (sisr_archive_decode_frames) | %llu clips, %llu frames | %.0f ns/pose | %.1f ns/value | %.2f s |\n",
           (unsigned long long)n, (unsigned long long)frames, 1e9 * tf[1] / (double)frames,
           1e9 * tf[1] / (double)values, tf[1]);
    printf("| full decode, text verified (sisr_archive_decode, no output) | %llu clips, %llu frames | %.0f ns/pose | %.1f ns/value | %.2f s |\n",
           (unsigned long long)n, (unsigned long long)frames, 1e9 * tt[1] / (double)frames,
           1e9 * tt[1] / (double)values, tt[1]);

    /* random ranges: warm (archive open) and cold (open each time) */
    double *lw = malloc((size_t)nranges * sizeof *lw), *lc = malloc((size_t)nranges * sizeof *lc);
    uint64_t bytes_w = 0, bytes_c = 0;
    for (int r = 0; r < nranges; r++) {
        size_t i = (size_t)(next_rand() % n);
        sisr_clip_entry e;
        sisr_archive_entry(a, i, &e);
        uint64_t l = e.frames < len ? e.frames : len;
        uint64_t first = (next_rand() % (e.frames - l + 1));
        uint64_t b0 = sisr_archive_bytes_read(a);
        /* another clip first, so that the clip's header is not already loaded */
        double t0 = now();
        if (sisr_archive_decode_frames(a, i, first, l, buf) != SISR_OK) die("range", d);
        lw[r] = now() - t0;
        bytes_w += sisr_archive_bytes_read(a) - b0;
        t0 = now();
        FILE *g = fopen(argv[1], "rb");
        sisr_archive *b;
        if (!g || sisr_archive_open(d, g, &b) != SISR_OK) die("open", d);
        if (sisr_archive_decode_frames(b, i, first, l, buf) != SISR_OK) die("range", d);
        lc[r] = now() - t0;
        bytes_c += sisr_archive_bytes_read(b);
        sisr_archive_close(b);
        fclose(g);
        /* switch clips so the next warm range loads its clip's header */
        sisr_archive_decode_frames(a, (i + 1) % n, 0, 0, buf);
    }
    qsort(lw, (size_t)nranges, sizeof *lw, cmp_d);
    qsort(lc, (size_t)nranges, sizeof *lc, cmp_d);
    printf("| %llu-frame range, archive open | %d random ranges | median %.2f ms | p95 %.2f ms | %.1f KiB read per range |\n",
           (unsigned long long)len, nranges, 1e3 * lw[nranges / 2], 1e3 * lw[nranges * 95 / 100],
           (double)bytes_w / nranges / 1024.0);
    printf("| %llu-frame range, cold (open + range) | %d random ranges | median %.2f ms | p95 %.2f ms | %.1f KiB read per range |\n",
           (unsigned long long)len, nranges, 1e3 * lc[nranges / 2], 1e3 * lc[nranges * 95 / 100],
           (double)bytes_c / nranges / 1024.0);
    free(lw);
    free(lc);
    free(buf);
    sisr_archive_close(a);
    fclose(f);
    sisr_dctx_free(d);
    return 0;
}
