/*
 * pose_time.c - decode time per pose (bench.h: bench_pose_timer, bench_pose_median_ns), the
 * "decode ns/pose" column of report.md.
 *
 * A pose is one frame of the clip: every channel's value.  Times are this thread's CPU time
 * (CLOCK_THREAD_CPUTIME_ID, so another process on the machine does not inflate them), the
 * median of BENCH_POSE_ROUNDS rounds after a warm-up call, each round repeating the call until
 * it lasts at least 5 ms.
 *
 *   ACL (codec_acl.cpp)  bench_acl_pose_ns: seek + decompress_tracks at every frame time into float
 *                        arrays (the context initialised once, outside the timing; no Euler
 *                        conversion), i.e. what a game engine pays per sampled pose.
 *   sisr, sisr-model, predictive
 *                        the playback path of the C API: the one-clip .sisr buffer opened once
 *                        as an archive (sisr_archive_open, outside the timing), then every
 *                        frame decoded to floats by sisr_archive_decode_frames (no BVH text;
 *                        the checksums of the sections read are verified), one thread,
 *                        divided by the frames: the amortised cost per pose of decoding a
 *                        clip (sisr decodes blocks of frames, not single poses; what
 *                        bench/archive.sh measures on a whole archive).  The harness's
 *                        "decode MB/s" instead writes and parses the BVH text.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench.h"
#include "sisr.h"

#define ROUND_MIN_S 0.005
#define MAX_CALLS 100000

static double thread_seconds(void)
{
    struct timespec t;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0;
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double bench_pose_median_ns(int (*round)(void *arg), void *arg, size_t poses)
{
    if (!round || poses == 0) return -1;
    double t0 = thread_seconds();
    if (round(arg) != SISR_OK) return -1;
    double one = thread_seconds() - t0;
    long calls = one > 0 ? (long)(ROUND_MIN_S / one) + 1 : MAX_CALLS;
    if (calls < 1) calls = 1;
    if (calls > MAX_CALLS) calls = MAX_CALLS;
    double ns[BENCH_POSE_ROUNDS];
    for (int r = 0; r < BENCH_POSE_ROUNDS; r++) {
        double a = thread_seconds();
        for (long k = 0; k < calls; k++)
            if (round(arg) != SISR_OK) return -1;
        ns[r] = (thread_seconds() - a) * 1e9 / ((double)calls * (double)poses);
    }
    qsort(ns, BENCH_POSE_ROUNDS, sizeof ns[0], cmp_dbl);
    return ns[BENCH_POSE_ROUNDS / 2];
}

/* ------------------------------------------------------------------ sisr */

typedef struct {
    sisr_archive *a;
    uint64_t frames;
    float *values;
} sisr_round_arg;

static int sisr_round(void *arg)
{
    sisr_round_arg *r = arg;
    return sisr_archive_decode_frames(r->a, 0, 0, r->frames, r->values);
}

static double sisr_pose_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                           const unsigned char *in, size_t len)
{
    (void)s;
    (void)ctx;
    if (!in || len == 0 || c->n == 0 || c->C <= 0) return -1;
    double ns = -1;
    sisr_dctx *d = sisr_dctx_create();
    FILE *f = fmemopen((void *)(uintptr_t)in, len, "rb");
    sisr_archive *a = NULL;
    float *values = malloc(c->n * (size_t)c->C * sizeof *values);
    sisr_clip_entry e;
    if (d && f && values && sisr_dctx_set_threads(d, 1) == SISR_OK &&
        sisr_archive_open(d, f, &a) == SISR_OK && sisr_archive_clips(a) == 1) {
        sisr_archive_entry(a, 0, &e);
        if (e.frames == (uint64_t)c->n && e.channels == (unsigned)c->C) {
            sisr_round_arg r = {a, e.frames, values};
            ns = bench_pose_median_ns(sisr_round, &r, c->n);
        }
    }
    sisr_archive_close(a);
    if (f) fclose(f);
    sisr_dctx_free(d);
    free(values);
    return ns;
}

/* ------------------------------------------------------------------ sisr playback */

void bench_play_times(size_t frames, double ft, double *t)
{
    uint64_t s = 12345;
    for (int k = 0; k < BENCH_PLAY_TIMES; k++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        double u = (double)(s >> 11) / 9007199254740992.0;
        t[k] = frames > 1 ? u * (double)(frames - 1) * ft : 0;
    }
}

typedef struct {
    sisr_player *p;
    int mode;
    uint64_t frames;
    double ft, times[BENCH_PLAY_TIMES];
    float *out;
} play_arg;

static int play_round(void *arg)
{
    play_arg *r = arg;
    int rc = SISR_OK;
    if (r->mode == BENCH_PLAY_RANDOM) {
        for (int k = 0; k < BENCH_PLAY_TIMES && !rc; k++) {
            sisr_x_player_forget(r->p);
            rc = sisr_player_sample(r->p, r->times[k], SISR_LAYOUT_CHANNELS, r->out);
        }
        return rc;
    }
    int layout = r->mode == BENCH_PLAY_QT ? SISR_LAYOUT_LOCAL_QT : SISR_LAYOUT_CHANNELS;
    sisr_x_player_forget(r->p);
    for (uint64_t f = 0; f < r->frames && !rc; f++) rc = sisr_player_sample(r->p, (double)f * r->ft, layout, r->out);
    return rc;
}

static double sisr_play_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                           const unsigned char *in, size_t len, int mode)
{
    (void)s;
    (void)ctx;
    if (!in || len == 0 || c->n == 0 || c->C <= 0) return -1;
    double ns = -1;
    sisr_dctx *d = sisr_dctx_create();
    FILE *f = fmemopen((void *)(uintptr_t)in, len, "rb");
    sisr_archive *a = NULL;
    play_arg r;
    memset(&r, 0, sizeof r);
    if (d && f && sisr_archive_open(d, f, &a) == SISR_OK && sisr_player_open(&r.p, a, 0) == SISR_OK &&
        sisr_player_frames(r.p) == (uint64_t)c->n) {
        size_t n = sisr_player_layout_size(r.p, SISR_LAYOUT_CHANNELS);
        size_t q = sisr_player_layout_size(r.p, SISR_LAYOUT_LOCAL_QT);
        r.out = malloc((n > q ? n : q) * sizeof *r.out + 1);
        r.mode = mode;
        r.frames = c->n;
        r.ft = sisr_player_frame_time(r.p);
        bench_play_times(c->n, r.ft, r.times);
        if (r.out)
            ns = bench_pose_median_ns(play_round, &r, mode == BENCH_PLAY_RANDOM ? BENCH_PLAY_TIMES : c->n);
    }
    sisr_player_free(r.p);
    free(r.out);
    sisr_archive_close(a);
    if (f) fclose(f);
    sisr_dctx_free(d);
    return ns;
}

/* codec_acl.cpp is linked only when ACL was found (Makefile): weak references, NULL otherwise */
extern const bench_codec bench_codec_acl __attribute__((weak));
extern const bench_codec bench_codec_acl_nopre __attribute__((weak));
double bench_acl_pose_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len) __attribute__((weak));

double bench_acl_play_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len, int mode) __attribute__((weak));

bench_play_fn bench_play_timer(const bench_codec *cd)
{
    if (!cd) return NULL;
    if (cd == &bench_codec_sisr || cd == &bench_codec_sisr_model || cd == &bench_codec_predictive ||
        cd == &bench_codec_sisr_fk || cd == &bench_codec_sisr_fk_range || cd == &bench_codec_sisr_rd)
        return sisr_play_ns;
    if (bench_acl_play_ns && ((&bench_codec_acl && cd == &bench_codec_acl) ||
                              (&bench_codec_acl_nopre && cd == &bench_codec_acl_nopre)))
        return bench_acl_play_ns;
    return NULL;
}

bench_pose_fn bench_pose_timer(const bench_codec *cd)
{
    if (!cd) return NULL;
    if (cd == &bench_codec_sisr || cd == &bench_codec_sisr_model || cd == &bench_codec_predictive ||
        cd == &bench_codec_sisr_fk || cd == &bench_codec_sisr_fk_range)
        return sisr_pose_ns;
    if (bench_acl_pose_ns && ((&bench_codec_acl && cd == &bench_codec_acl) ||
                              (&bench_codec_acl_nopre && cd == &bench_codec_acl_nopre)))
        return bench_acl_pose_ns;
    return NULL;
}
