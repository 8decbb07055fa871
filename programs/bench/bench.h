/*
 * bench.h - the benchmark harness's internal interfaces (sisr-bench, issue 4): a clip in
 * memory, a codec behind one interface, and the metrics every codec is measured with.
 *
 * Every codec turns a clip's motion into bytes and back into values in the file's channel
 * order (degrees for rotation channels, file units for position channels).  The harness
 * measures size and time, and computes every error from the original and decoded values with
 * the same metrics (metrics.c), so no codec reports its own error.
 */
#ifndef SISR_BENCH_H
#define SISR_BENCH_H

#include <stddef.h>
#include <stdint.h>

#include "sisr.h"
#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"

/* ------------------------------------------------------------------ clips */

typedef struct {
    char *path;             /* as given */
    char *name;             /* path relative to the dataset folder, e.g. "cmu_daz/02_01.bvh" */
    char *dataset;          /* the folder the clip is in, e.g. "cmu_daz" */
    char *label;            /* from MANIFEST.tsv if known ("walk"), else "" */
    sisr_skeleton h;           /* skeleton, channel layout, frame time */
    size_t n;               /* frames */
    int C;                  /* channels (values per frame) */
    double *v;              /* n x C values as in the file, row-major */
    unsigned char *text;    /* the whole BVH file */
    size_t text_len;
} bench_clip;

/* Reads a clip (SISR_OK or an error, message in err). */
int bench_clip_load(bench_clip *c, const char *path, const char *name, char *err, size_t errlen);
void bench_clip_free(bench_clip *c);
/* The rest pose's bounding-box diagonal, as sisr computes its automatic position bound
 * (clip.c); the baselines scale their position steps by it. */
double bench_skeleton_size(const sisr_skeleton *h);

/* ------------------------------------------------------------------ codecs */

/* One setting of a codec's sweep: a label for the tables and a number the codec reads. */
typedef struct {
    char label[64];         /* e.g. "step 0.5", "e=0.1", "-9" */
    double param;
} bench_setting;

typedef struct bench_codec bench_codec;

struct bench_codec {
    const char *name;       /* short id for --codecs and the CSV: "wavelet", "zfp", "arikan" */
    const char *about;      /* one line for the report: what it is, parameters chosen */
    int lossless;           /* 1: decoded values equal the input's (xz, zstd, gzip) */
    int reference;          /* 1: a limit computed by formula, not a codec (gauss-rd): the
                             * report shows it in the mean-error columns only, never as the
                             * best, and without speed */
    /* Settings of the sweep, from the most accurate to the smallest; at most max entries,
     * `points` the number the user asked for (--points; a codec may return fewer or more
     * up to max).  Returns the count. */
    int (*settings)(int points, bench_setting *out, int max);
    /* Optional (NULL if none): a model shared by the whole set of clips of one dataset
     * (Arikan's clustered PCA bases; a trained dictionary).  Called once per dataset and
     * setting, before any encode of that setting; *ctx is passed to encode/decode;
     * *shared_bytes is the size of what a decoder needs besides each clip's bytes, counted
     * in the ratio amortised over the dataset and reported separately.  free_shared frees
     * ctx. */
    int (*prepare)(const bench_clip *const *clips, int nclips, const bench_setting *s,
                   void **ctx, size_t *shared_bytes);
    void (*free_shared)(void *ctx);
    /* Encodes one clip; *out malloc'ed (the harness frees it).  SISR_OK or an error. */
    int (*encode)(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                  size_t *out_len);
    /* Decodes into v (n x C, allocated by the harness, in the file's channel order). */
    int (*decode)(const bench_clip *c, const bench_setting *s, void *ctx,
                  const unsigned char *in, size_t len, double *v);
};

/* The codecs (each in its own programs/bench/codec_*.c). */
extern const bench_codec bench_codec_sisr;        /* --method auto, presets -1..-9 */
extern const bench_codec bench_codec_sisr_model;  /* --method sisr */
extern const bench_codec bench_codec_predictive;  /* --method predictive */
extern const bench_codec bench_codec_sisr_rd;     /* --mean-error E deg (transform coding) */
extern const bench_codec bench_codec_sisr_fk;     /* --max-fk-error D cm */
extern const bench_codec bench_codec_sisr_fk_range; /* ... --no-playback */
extern const bench_codec bench_codec_resample;    /* resample to 15..60 fps, predictive, back */
extern const bench_codec bench_codec_wavelet;     /* Beaudoin et al. 2007 style */
extern const bench_codec bench_codec_zfp;         /* libzfp fixed accuracy */
extern const bench_codec bench_codec_arikan;      /* Arikan 2006 */
extern const bench_codec bench_codec_xz, bench_codec_zstd, bench_codec_gzip;
extern const bench_codec bench_codec_gauss_rd;    /* reference: Gaussian R(D) of the clip */
/* ACL 2.1 (codec_acl.cpp, C++): linked into sisr-bench only when ../shared/third_party holds
 * ACL and rtm (Makefile); sisr_bench.c refers to them weakly, so they are absent otherwise. */
extern const bench_codec bench_codec_acl;        /* pre-processed, then compressed */
extern const bench_codec bench_codec_acl_nopre;  /* compressed without pre-processing */

/* ------------------------------------------------------------------ decode time per pose */

/* A pose timer: the decoder's own time to produce one full pose (one frame, every channel)
 * from the bytes encode made, in nanoseconds (thread CPU time, the median of
 * bench_pose_median_ns's rounds); negative on error. */
typedef double (*bench_pose_fn)(const bench_clip *c, const bench_setting *s, void *ctx,
                                const unsigned char *in, size_t len);
/* The pose timer of a codec (pose_time.c), NULL if it has none: sisr's for sisr, sisr-model
 * and predictive (sisr_decompress_motion of the whole clip, one thread, divided by the
 * frames); bench_acl_pose_ns for ACL (every frame sampled). */
bench_pose_fn bench_pose_timer(const bench_codec *cd);
double bench_acl_pose_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len); /* codec_acl.cpp */
/* Times round(arg), one decode of `poses` poses (SISR_OK or an error): a warm-up call, then
 * BENCH_POSE_ROUNDS rounds of as many calls as last at least 5 ms of this thread's CPU time
 * (CLOCK_THREAD_CPUTIME_ID); the median round's ns per pose, or -1 if a call failed. */
#define BENCH_POSE_ROUNDS 7
double bench_pose_median_ns(int (*round)(void *arg), void *arg, size_t poses);

/* Playback timers (sisr-bench --playback): ns per pose of a player of the bytes encode made,
 * thread CPU time, median of bench_pose_median_ns's rounds, in three ways:
 *   BENCH_PLAY_SEQ     every frame at the file's rate from the first, in the codec's native
 *                      layout (sisr: the file's channels; ACL: its local transforms), each
 *                      pass decoding from the compressed bytes (sisr_x_player_forget);
 *   BENCH_PLAY_RANDOM  one pose at a random time between frames, cold (sisr: the block holding
 *                      it decoded, the blocks kept dropped first; ACL: seek + decompress,
 *                      interpolating), BENCH_PLAY_TIMES times of a fixed sequence;
 *   BENCH_PLAY_QT      SEQ in the local quaternion + translation layout (sisr
 *                      SISR_LAYOUT_LOCAL_QT; ACL's native output, the same as its SEQ).
 * Negative on error. */
enum { BENCH_PLAY_SEQ = 0, BENCH_PLAY_RANDOM = 1, BENCH_PLAY_QT = 2, BENCH_PLAY_MODES = 3 };
#define BENCH_PLAY_TIMES 16
typedef double (*bench_play_fn)(const bench_clip *c, const bench_setting *s, void *ctx,
                                const unsigned char *in, size_t len, int mode);
/* The playback timer of a codec (pose_time.c): sisr's codecs and ACL's, else NULL. */
bench_play_fn bench_play_timer(const bench_codec *cd);
double bench_acl_play_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len, int mode); /* codec_acl.cpp */
/* The random times of BENCH_PLAY_RANDOM for a clip of `frames` frames of frame time ft. */
void bench_play_times(size_t frames, double ft, double *t);

/* ------------------------------------------------------------------ metrics */

typedef struct {
    /* rotation channels: wrap-aware |a - b| in degrees (min over k of |a - b + 360 k|) */
    double rot_mean, rot_rms, rot_max;
    /* joint rotation: geodesic angle between the original and decoded local rotations of
     * every joint with rotation channels, degrees */
    double geo_mean, geo_rms, geo_max;
    /* position channels, file units */
    double pos_mean, pos_max;
    /* forward kinematics: world positions of every joint and end site, file units (the
     * report: centimetres, bench_errors_in_cm) */
    double fk_mean, fk_rms, fk_max;
    /* ACL's shell metric: points 3 file units along each joint's local x, y, z axes in
     * world space; max and 99th percentile of their displacement (file units, as FK) */
    double shell_max, shell_p99;
    size_t rot_values, pos_values, joints;
} bench_errors;

/* The world-space errors of e (FK, shell) from file units into centimetres: times the unit
 * sisr guesses from the skeleton (sisr_skeleton_cm_per_unit, SPEC.md 10.1: 1 for the CMU
 * Daz/iClone and Bandai-Namco rigs, 2.54 / 0.45 for the CMU MotionBuilder rigs), the unit
 * sisr-fk's bounds are given in (metrics.c). */
void bench_errors_in_cm(const sisr_skeleton *h, bench_errors *e);

/* Errors of decoded values d against the original o (both n x C, file channel order). */
int bench_metrics(const sisr_skeleton *h, size_t n, const double *o, const double *d,
                  bench_errors *e);

/* Forward kinematics of one frame (fk.c): world positions pos (3 per node, every node
 * including end sites) and world rotation matrices rot (9 per node, row-major; required).  Local
 * rotation = product of the per-axis rotations in the order of the CHANNELS line (R = R1 R2
 * R3, angles in degrees); child position = parent position + parent rotation x offset;
 * position channels replace the offset's components. */
void bench_fk(const sisr_skeleton *h, const double *frame, double *pos, double *rot);

#endif
