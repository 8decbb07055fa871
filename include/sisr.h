/*
 * sisr.h - public API of libsisr, the motion-capture (BVH) codec.
 *
 * Conventions (one error convention for the whole library):
 *   - Every function that can fail returns an int: SISR_OK (0) on success, a negative
 *     sisr_error value on failure.  sisr_error_name() gives a short English name.
 *   - Contexts are opaque, created by *_create() and released by *_free(), which accepts NULL.
 *   - The library keeps no global mutable state; everything lives in a context.  The detail of
 *     the last error ("clip.bvh:12:5: expected OFFSET") is kept in the context and read with
 *     sisr_cctx_message() / sisr_dctx_message().
 *   - Input and output are stdio streams.  Compression reads the BVH text once, front to back,
 *     and writes the .sisr container front to back (no seeking), so pipes work and memory stays
 *     bounded by one block of frames.
 */
#ifndef SISR_H
#define SISR_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What libsisr.so exports: the functions of this header and sisr_experimental.h.  The library
 * is built with -fvisibility=hidden, so everything else (the sisri_ internals) stays inside. */
#if defined(__GNUC__) && __GNUC__ >= 4
#define SISR_API __attribute__((visibility("default")))
#else
#define SISR_API
#endif

#define SISR_VERSION_MAJOR 0
#define SISR_VERSION_MINOR 7
#define SISR_VERSION_PATCH 0
#define SISR_VERSION_NUMBER (SISR_VERSION_MAJOR * 10000 + SISR_VERSION_MINOR * 100 + SISR_VERSION_PATCH)
#define SISR_VERSION_STRING "0.7.0"
/* Version of the .sisr container bitstream (SPEC.md), bumped independently of the library. */
#define SISR_FORMAT_VERSION 1

SISR_API unsigned sisr_version_number(void);
/* Cores online (at least 1): what a thread count of 0 means. */
SISR_API int sisr_cores(void);
SISR_API const char *sisr_version_string(void);

/* Error codes.  Values are pinned: they never change meaning. */
typedef enum {
    SISR_OK = 0,
    SISR_E_GENERIC = -1,      /* internal error (a bug): please report */
    SISR_E_IO = -2,           /* read or write failed (errno tells more) */
    SISR_E_NOMEM = -3,        /* out of memory */
    SISR_E_PARAM = -4,        /* invalid parameter value */
    SISR_E_BVH_SYNTAX = -5,   /* the BVH text is malformed: message has file:line:col */
    SISR_E_BVH_VALUE = -6,    /* NaN, inf or an unparseable number in the motion data */
    SISR_E_FORMAT = -7,       /* not a .sisr file (wrong magic) */
    SISR_E_UNSUPPORTED = -8,  /* a .sisr file of a newer version, or a critical feature we lack */
    SISR_E_CORRUPT = -9,      /* checksum mismatch or inconsistent fields: the data is damaged */
    SISR_E_TRUNCATED = -10,   /* the .sisr file ends early */
    SISR_E_MEMLIMIT = -11,    /* decoding would need more memory than the limit allows */
    SISR_E_LIMIT = -12,       /* input exceeds a hard limit (channels, joints, token length...) */
    SISR_E_INTERRUPTED = -13, /* the progress callback asked to stop */
    SISR_E_DICTIONARY = -14   /* the file needs a dictionary that was not given (or another) */
} sisr_error;

SISR_API const char *sisr_error_name(int code);

/* Messages the library wants shown to the user (warnings such as "Frames: says 8 but the file
 * has 10 frames").  level: 1 = warning, 2 = informational.  Called synchronously. */
typedef void (*sisr_message_fn)(void *opaque, int level, const char *text);
/* Progress: bytes of input consumed so far and the input size if known (0 if not).  Return
 * nonzero to abort the operation with SISR_E_INTERRUPTED. */
typedef int (*sisr_progress_fn)(void *opaque, uint64_t done, uint64_t total);

/* ------------------------------------------------------------------ whole clips in memory */

/* A clip as numbers: what programs that analyse, edit or benchmark motion work on (ACL's
 * track arrays, zfp's fields).  sisr_motion_read fills it from BVH text, sisr_motion_write
 * writes it back, sisr_compress_motion / sisr_decompress_motion go to and from .sisr. */

/* Channel kinds, in the order of their spelling Xposition..Zrotation. */
enum { SISR_XPOS = 0, SISR_YPOS = 1, SISR_ZPOS = 2, SISR_XROT = 3, SISR_YROT = 4, SISR_ZROT = 5 };
#define SISR_IS_ROT(kind) ((kind) >= SISR_XROT)
#define SISR_AXIS(kind) ((kind) % 3) /* 0 = X, 1 = Y, 2 = Z */

/* One node of the hierarchy: a ROOT, a JOINT or an End Site, in depth-first file order. */
typedef struct sisr_joint {
    char *name;            /* as written after ROOT/JOINT (inner spaces kept, outer trimmed);
                              for an End Site the text after "End Site" (often "") */
    int parent;            /* index of the parent node, -1 for a ROOT */
    int depth;             /* 0 for a ROOT */
    int is_end_site;
    double offset[3];
    int nch;               /* channels, 0..6 (End Site: 0) */
    unsigned char ch[6];   /* SISR_XPOS..SISR_ZROT in file order */
    int first_channel;     /* index in a frame of this node's first value */
} sisr_joint;

/* Everything of a BVH file but its motion values. */
typedef struct sisr_skeleton {
    sisr_joint *nodes;     /* nnodes, depth-first file order */
    int nnodes;
    int njoints;           /* nodes that are not End Sites */
    int nroots;
    int nchannels;         /* values per frame */
    /* the bytes before the first motion value, verbatim (BOM, HIERARCHY, MOTION, Frames:,
     * Frame Time: lines), and in it the skeleton section: from after a BOM up to, not
     * including, the line of the MOTION keyword */
    char *prefix;
    size_t prefix_len;
    size_t skeleton_off;
    size_t skeleton_len;
    char *frame_time_text; /* the token after "Frame Time:", verbatim */
    double frame_time;     /* seconds */
    long long frames_declared; /* the number after "Frames:" (-1 if it is not a count) */
    char frames_text[40];  /* that word as written (cut at 32 bytes), for messages */
    int has_bom;
    int eol_crlf;          /* the Frame Time: line ends in CRLF */
    int eol;               /* its line ending: 0 LF, 1 CRLF, 2 CR */
} sisr_skeleton;

typedef struct {
    sisr_skeleton skel;
    uint64_t frames;
    double *values;        /* frames x skel.nchannels, frame-major, in the file's units and
                              channel order (angles in degrees, as written) */
} sisr_motion;

/* Reads a whole BVH file from `in` (named `name` in messages).  SISR_OK, or an error with
 * its detail ("name:line:col: expected ...") in err (errlen bytes, may be NULL). */
SISR_API int sisr_motion_read(FILE *in, const char *name, sisr_motion *m, char *err, size_t errlen);
/* The same from a path. */
SISR_API int sisr_motion_read_path(const char *path, sisr_motion *m, char *err, size_t errlen);
/* Writes m as BVH text: its skeleton section verbatim, then MOTION, Frames:, Frame Time: and
 * the values with `decimals` digits after the point (0..9; the line ending of m). */
SISR_API int sisr_motion_write(const sisr_motion *m, FILE *out, int decimals);
SISR_API void sisr_motion_free(sisr_motion *m); /* frees the members; accepts a zeroed struct */

/* The file's length unit as sisr guesses it (SPEC.md 10.1): centimetres per file unit, from
 * the size of the rest pose against a person's (1 for CMU Daz and Bandai-Namco rigs, 2.54 /
 * 0.45 for the CMU MotionBuilder rigs, 100 for metres, ...).  BVH has no unit; this is what
 * --max-fk-error 1cm and sisr-bench's centimetres use unless the user says (--units). */
SISR_API double sisr_skeleton_cm_per_unit(const sisr_skeleton *skel);

/* The world position of every node (joints and End Sites, in skel's order) in one frame
 * (skel->nchannels values): pos[3 * nnodes] (x, y, z), by the forward kinematics of SPEC.md
 * 10.1 (what --max-fk-error bounds).  scratch: 9 * nnodes doubles, the nodes' world rotation
 * matrices (row-major) on return. */
SISR_API void sisr_skeleton_positions(const sisr_skeleton *skel, const double *frame, double *pos,
                             double *scratch);

/* ------------------------------------------------------------------ compression */

typedef struct sisr_cctx_s sisr_cctx;

typedef enum {
    SISR_P_LEVEL = 1,          /* 1..9 preset: sets max error bounds (SPEC.md "Presets"); default 5 */
    SISR_P_MAX_ERROR = 2,      /* max absolute error of rotation channels, degrees (> 0) */
    SISR_P_MAX_POS_ERROR = 3,  /* max absolute error of position channels, file units (> 0);
                                  0 = derive from the skeleton size (default) */
    SISR_P_LOSSLESS = 4,       /* 1 = byte-exact reproduction of the input file */
    SISR_P_BLOCK_FRAMES = 5,   /* frames per independently decodable block (16..65536) */
    SISR_P_METHOD = 6,         /* sisr_method */
    SISR_P_INPUT_SIZE = 7,     /* input size in bytes if known, for progress only */
    /* The sparse model's encoder settings (for study; the defaults are measured, README
     * "Sparse model").  They change only the encoder's choices, never the format. */
    SISR_P_MODEL_K = 8,        /* bases per activation and channel, 1..4 (default 1) */
    SISR_P_MODEL_RHO = 9,      /* activation budget per dictionary length L (default 0.5) */
    SISR_P_MODEL_INST_LEN = 10,/* samples per action instance after speed normalisation (32) */
    SISR_P_MODEL_SPEED = 11,   /* 0: one rate per block; 1: every instance exactly INST_LEN */
    SISR_P_MODEL_SMOOTH = 12,  /* moving-average half-width at segment cuts, frames (2) */
    SISR_P_MODEL_WEXP = 13,    /* weights quantised to multiples of 2^-WEXP (2) */
    SISR_P_MODEL_TARGET = 14,  /* activation search stops at this RMS fit error, deg (0.05) */
    SISR_P_MODEL_FORM = 15,    /* 0 free weights, 1 the paper's Eq. 1 form, 2 per channel (2) */
    SISR_P_MODEL_RATE = 16,    /* 1: activations chosen by rate (bits saved vs cost) (1) */
    SISR_P_MODEL_SHARED = 17,  /* 1: a joint's channels share activation times (1) */
    SISR_P_THREADS = 18,       /* blocks coded at once, each in its own thread, 1..256; 0 = one
                                  per core (default 1).  The output does not depend on it; memory
                                  grows with it (one block of frames per thread) */
    /* A world-space bound (SPEC.md 10.1): every joint and End Site of every decoded frame
     * within this distance of its position in the original, by forward kinematics of the
     * file's own hierarchy.  The encoder gives each channel its own bound from the lever arms
     * of the skeleton; SISR_P_MAX_ERROR and SISR_P_MAX_POS_ERROR, when also given, cap them
     * (both hold).  0: none (default). */
    SISR_P_MAX_FK_ERROR = 19,    /* in file units */
    SISR_P_MAX_FK_ERROR_CM = 20, /* in centimetres, through SISR_P_UNITS */
    SISR_P_UNITS = 21,           /* centimetres per file unit; 0 = guessed from the skeleton
                                    (sisr_info.cm_per_unit shows the guess) */
    /* A mean-error target (SPEC.md 6.10, 10.2): the transform coding, its step chosen per
     * block so that the mean absolute error over all rotation values, on the decoded text, is
     * this many degrees or just below (within 5 % on real clips; a handful of values, or data
     * already quantised, may land lower).  Every value also stays within a hard bound:
     * SISR_P_MAX_ERROR / SISR_P_MAX_POS_ERROR when given, else 40 times the target, at most
     * 90 degrees (positions by the rule of SPEC.md 10); the presets do not apply.  With
     * SISR_P_MAX_FK_ERROR (or _CM) every point also within that world-space bound (since sisr
     * 0.5), the mean then at most 5 % above the target, below it where the world-space bound
     * is the tighter; the hard bounds are then that bound's per channel (capped by
     * SISR_P_MAX_ERROR / SISR_P_MAX_POS_ERROR, else at 10 degrees and the bound itself), not
     * 40 times the target.  Lossy only.  0: none (default); else 1e-4..10. */
    SISR_P_MEAN_ERROR = 22,
    /* 1 (the default since sisr 0.7): the playback coding (SPEC.md 6.12): the same bounds,
     * predictors and residuals as the range coder, the blocks coded for fast decoding (no
     * adaptive model: static rANS tables), within 0.4 to 1.5 % of its bytes on the corpus;
     * the method auto is then the predictive coder alone.  It applies to lossy clips without a
     * mean-error target and not under SISR_METHOD_SISR: with SISR_P_LOSSLESS,
     * SISR_P_MEAN_ERROR or SISR_METHOD_SISR it is not used.  0: the range-coded blocks of
     * sisr 0.6 (auto then tries the sparse model in every block). */
    SISR_P_PLAYBACK = 23
} sisr_param;

typedef enum {
    SISR_METHOD_AUTO = 0,       /* per channel and block, the smallest of the coders below */
    SISR_METHOD_PREDICTIVE = 1, /* error-bounded predictive coder only */
    SISR_METHOD_SISR = 2        /* sparse model + residual on every rotation channel (study) */
} sisr_method;

SISR_API sisr_cctx *sisr_cctx_create(void);
SISR_API void sisr_cctx_free(sisr_cctx *cctx);
SISR_API int sisr_cctx_set_param(sisr_cctx *cctx, sisr_param param, double value);
SISR_API void sisr_cctx_set_callbacks(sisr_cctx *cctx, sisr_message_fn msg, sisr_progress_fn progress,
                             void *opaque);
/* Detail of the last error (never NULL; "" when none). */
SISR_API const char *sisr_cctx_message(const sisr_cctx *cctx);
/* Use the dictionary in the .sisd image data[0..len) for the sparse model instead of the
 * built-in one (the decoder then needs the same dictionary: sisr_dctx_load_dictionary).
 * SISR_OK, or FORMAT / CORRUPT / UNSUPPORTED / TRUNCATED / NOMEM. */
SISR_API int sisr_cctx_load_dictionary(sisr_cctx *cctx, const void *data, size_t len);

/* What the last sisr_compress_stream did (for study: how much the sparse model was used). */
typedef struct {
    uint64_t blocks, model_blocks; /* blocks, of which coded with the sparse model */
    uint64_t model_channels;       /* channel-blocks that kept the model */
    uint64_t model_bytes;          /* bytes of activations in the model blocks */
    /* a world-space bound (SISR_P_MAX_FK_ERROR): the bound and the largest distance of a
     * decoded joint or End Site from the original (file units; both 0 without one), the
     * blocks' step scales (steps times 2^(q/4), SPEC.md 5.2) and the encodes tried */
    double fk_bound, fk_error;
    int fk_scale_min, fk_scale_max;
    uint64_t fk_trials;
} sisr_cstats;
SISR_API void sisr_cctx_stats(const sisr_cctx *cctx, sisr_cstats *stats);

/* Compress the BVH text read from `in` (named `in_name` in messages and stored as the original
 * file name; may be NULL) into a .sisr container written to `out`.  Returns SISR_OK or an
 * error; on error, what was written to `out` must be discarded by the caller. */
SISR_API int sisr_compress_stream(sisr_cctx *cctx, FILE *in, const char *in_name, FILE *out);

/* A clip in memory compressed as sisr_compress_stream would the same values written as BVH
 * text with 9 decimals (lossless: byte for byte that text). */
SISR_API int sisr_compress_motion(sisr_cctx *cctx, const sisr_motion *m, FILE *out);

/* ------------------------------------------------------------------ decompression */

typedef struct sisr_dctx_s sisr_dctx;

SISR_API sisr_dctx *sisr_dctx_create(void);
SISR_API void sisr_dctx_free(sisr_dctx *dctx);
/* Blocks decoded at once, each in its own thread (1..256, 0 = one per core; default 1).  The
 * output does not depend on it.  The memory limit applies per block in flight. */
SISR_API int sisr_dctx_set_threads(sisr_dctx *dctx, int threads);
/* Upper bound on the memory the decoder may allocate for one file (bytes); default 512 MiB. */
SISR_API int sisr_dctx_set_memlimit(sisr_dctx *dctx, uint64_t bytes);
/* Upper bound on the bytes of BVH text one decode may write (0, the default: none).  The
 * size is known from a file's index (sisr_info.output_size), so a decompression bomb (a small
 * file that decodes to gigabytes) is refused with SISR_E_LIMIT before any block is decoded;
 * from a pipe, or for a frame range, the decode stops as soon as the limit is passed (what
 * was written must then be discarded, as on any error). */
SISR_API int sisr_dctx_set_max_output(sisr_dctx *dctx, uint64_t bytes);
SISR_API void sisr_dctx_set_callbacks(sisr_dctx *dctx, sisr_message_fn msg, sisr_progress_fn progress,
                             void *opaque);
SISR_API const char *sisr_dctx_message(const sisr_dctx *dctx);
/* The dictionary of files made with sisr_cctx_load_dictionary (-D); the built-in one is
 * always known.  A file whose dictionary is neither gives SISR_E_DICTIONARY. */
SISR_API int sisr_dctx_load_dictionary(sisr_dctx *dctx, const void *data, size_t len);

/* Decode the .sisr container read from `in` and write the BVH text to `out` (out may be NULL:
 * decode and verify only, which is what -t does).  Every checksum is verified; a mismatch is
 * SISR_E_CORRUPT.  On error, what was written to `out` must be discarded by the caller. */
SISR_API int sisr_decompress_stream(sisr_dctx *dctx, FILE *in, FILE *out);

/* Decode only frames [first, first + count) (count 0 = to the end), seeking through the block
 * index (`in` must be seekable).  The output is a complete BVH file holding those frames.
 * first at or past the clip's end is SISR_E_PARAM (nothing written); a range that runs past
 * the end is cut there, with a warning through the message callback. */
SISR_API int sisr_decompress_range(sisr_dctx *dctx, FILE *in, uint64_t first, uint64_t count, FILE *out);

/* A one-clip .sisr file (or an archive of one clip) decoded into values: the numbers the BVH
 * text of sisr_decompress_stream holds, as binary64 (*m zeroed first; sisr_motion_free). */
SISR_API int sisr_decompress_motion(sisr_dctx *dctx, FILE *in, sisr_motion *m);

/* What -l shows of a one-clip file.  Strings point into the context and live until the next call on it. */
typedef struct {
    unsigned format_version;
    const char *original_name;   /* "" when compressed from stdin */
    uint64_t frames;
    unsigned joints;             /* joints with a name (ROOT and JOINT), End Sites excluded */
    unsigned end_sites;
    unsigned channels;           /* values per frame */
    const char *frame_time_text; /* verbatim, as in the input */
    double frame_time;           /* seconds */
    uint64_t original_size;      /* bytes of the input BVH file */
    uint64_t compressed_size;    /* bytes of the .sisr file */
    int lossless;
    double max_error;            /* rotation bound, degrees (0 when lossless) */
    double max_pos_error;        /* position bound, file units (0 when lossless) */
    unsigned blocks;
    uint32_t checksum;           /* CRC-32 of the whole BVH file the decoder writes */
    uint64_t output_size;        /* bytes of that file */
    uint32_t dict_id;            /* dictionary of the sparse model, 0 = none */
    unsigned method;             /* sisr_method the file was made with */
    unsigned model_blocks;       /* blocks coded with the sparse model */
    double max_fk_error;         /* world-space bound, file units (0: none) */
    double cm_per_unit;          /* with a world-space bound: centimetres per file unit, as the
                                    encoder took it (0 without one) */
    int units_guessed;           /* ... guessed from the skeleton (else given, SISR_P_UNITS) */
    double mean_error;           /* the transform coding (SISR_P_MEAN_ERROR): the mean rotation
                                    error the encoder aimed at, degrees (0: none) */
    int lossless_zeros;          /* lossless: values padded with zeros past the decimals they
                                    hold are coded as what they hold (flag ZEROS, SPEC.md 6.7) */
    int playback;                /* the blocks are in the playback coding (SISR_P_PLAYBACK) */
} sisr_info;

/* ------------------------------------------------------------------ dictionaries */

/* Training parameters (sisr_train_defaults gives the documented defaults). */
typedef struct {
    int n_basis;          /* N bases (default 15, the paper's) */
    int len;              /* L samples per basis (default 32: see README "Sparse model") */
    int K;                /* bases per activation in the alternation (default 1) */
    int iterations;       /* alternations (default 12) */
    double inst_len;      /* samples per action instance after speed normalisation (= len) */
    double rho;           /* activations per L samples (default 0.5) */
    uint64_t max_samples; /* training samples per clip at the normalised rate (0 = all) */
    uint64_t seed;        /* random initialisation (default 1) */
    int threads;          /* threads for reading the clips and the sparse coding step
                             (default 1; 0 = all cores); the result does not depend on it */
} sisr_train_params;

SISR_API void sisr_train_defaults(sisr_train_params *p);

/* Learns a dictionary from BVH files (Split Bregman + coherent batch OMP on the speed-
 * normalised rotation channels, SPEC.md 13) and returns the .sisd image in *out (malloc'ed,
 * *out_len bytes).  msg receives progress lines (may be NULL); err (may be NULL, size
 * errlen) the detail of an error.  Deterministic for given files and parameters. */
SISR_API int sisr_train_dictionary(const char *const *files, size_t nfiles, const sisr_train_params *p,
                          const char *about, sisr_message_fn msg, void *opaque,
                          unsigned char **out, size_t *out_len, char *err, size_t errlen);

/* Read the header, index and trailer (the whole stream if it cannot seek). */
SISR_API int sisr_get_info(sisr_dctx *dctx, FILE *in, sisr_info *info);


/* ------------------------------------------------------------------ archives */

/* An archive holds many clips, each under a relative path, with the dictionaries they need
 * (SPEC.md 14).  Reading one needs a seekable input: the index at the end is read at open and
 * each clip, or each block of a frame range, is reached by one seek.  A plain one-clip file
 * opens as an archive of one clip.  Errors are reported through the dctx (sisr_dctx_message).
 * sisr_archive_info, the decode functions and sisr_player_open take the archive's lock, so
 * calls of them from several threads on one handle are safe but run one at a time (and share
 * the dctx's message); the listing functions only read what open read; close waits for none
 * of them.  To decode clips in parallel open one handle per thread (each with its own FILE
 * and dctx), or open players (sisr_player_open, "playback" below), which decode without the
 * archive. */
typedef struct sisr_archive_s sisr_archive;

typedef struct {
    const char *name;            /* relative path of the clip (for a plain file: its name) */
    uint64_t frames;
    unsigned channels;           /* values per frame */
    const char *frame_time_text; /* as in the input */
    double frame_time;           /* seconds */
    uint64_t original_size;      /* bytes of the input BVH file */
    uint64_t compressed_size;    /* bytes of the clip's sections in the archive */
    uint64_t output_size;        /* bytes of the BVH file the decoder writes */
} sisr_clip_entry;

SISR_API int sisr_archive_open(sisr_dctx *dctx, FILE *in, sisr_archive **out);
SISR_API void sisr_archive_close(sisr_archive *a);
SISR_API size_t sisr_archive_clips(const sisr_archive *a);
/* 1 if the file is an archive (has an ARCHIVE_INDEX), 0 for a plain one-clip file. */
SISR_API int sisr_archive_indexed(const sisr_archive *a);
/* Entry i (< sisr_archive_clips); strings live as long as the archive. */
SISR_API void sisr_archive_entry(const sisr_archive *a, size_t i, sisr_clip_entry *e);
/* What -lv shows of clip i (its CLIP and CLIP_END are read; strings live until the next call
 * on the dctx); compressed_size is the clip's sections. */
SISR_API int sisr_archive_info(sisr_archive *a, size_t i, sisr_info *info);
/* The index of the clip named NAME, or -1. */
SISR_API long sisr_archive_find(const sisr_archive *a, const char *name);
/* Bytes of the file that are not in any clip: header, dictionaries, index, END. */
SISR_API uint64_t sisr_archive_overhead(const sisr_archive *a);
/* Clip i as a whole BVH file (out NULL: decode and verify every checksum, as -t does). */
SISR_API int sisr_archive_decode(sisr_archive *a, size_t i, FILE *out);
/* Frames [first, first + count) of clip i (count 0 = to the end) as a complete BVH file; an
 * empty or partly outside range as for sisr_decompress_range. */
SISR_API int sisr_archive_decode_range(sisr_archive *a, size_t i, uint64_t first, uint64_t count, FILE *out);
/* Frames [first, first + count) of clip i into values (count x channels floats, frame-major,
 * the channels in the file's order): the numbers the BVH text of a full decode holds, each
 * rounded to float.  For playback: only the blocks holding those frames are read and, in a
 * lossy clip, their numbers are made without writing their text, so what is checked is the
 * CRC of each section read (the compressed bytes); sisr_archive_decode (and -t) also checks
 * the CRCs of the decoded text.  first + count beyond the clip is SISR_E_PARAM. */
SISR_API int sisr_archive_decode_frames(sisr_archive *a, size_t i, uint64_t first, uint64_t count,
                               float *values);
/* Bytes read from the file since sisr_archive_open (its own reads included). */
SISR_API uint64_t sisr_archive_bytes_read(const sisr_archive *a);

/* ------------------------------------------------------------------ playback */

/* A player samples the pose of one clip at any time, for a game engine, a crowd or a viewer.
 * It takes what it needs from the archive when it opens (the clip's blocks, compressed, its
 * skeleton and dictionary) and decodes a block
 * only when a sample needs it, keeping the last two, so sequential playback decodes each
 * block once.  sisr_player_open may be called from several threads on one archive at once
 * (it takes the archive's lock; the archive may then be closed); a player is one thread's
 * at a time, and players share nothing, so many threads sample many players without locks.
 * A player holds the clip's compressed blocks and two decoded blocks (the largest block's
 * frames x channels floats each); open refuses one that would pass the dctx's memory limit
 * (SISR_E_MEMLIMIT).  Errors: SISR_E_* codes; the message of a failed sisr_player_open is
 * the archive's dctx's, which another thread's call may overwrite (sisr_player_open_file
 * gives each call its own). */
typedef struct sisr_player_s sisr_player;

enum {
    SISR_LAYOUT_CHANNELS = 0, /* the file's channels in its order, C floats: positions as
                                 decoded, each joint's angles in its own channel order,
                                 degrees, on the branch nearest the frame before */
    SISR_LAYOUT_LOCAL_QT = 1, /* per joint (ROOT and JOINT nodes in file order) 7 floats: the
                                 unit quaternion x, y, z, w (w >= 0) of its rotation and its
                                 translation from the parent (the OFFSET with the position
                                 channels in place of its components) */
    SISR_LAYOUT_WORLD = 2     /* per node (joints and End Sites in file order) 3 floats: its
                                 world position, the forward kinematics of SPEC.md 10.1 */
};

/* A player of clip `clip` of a (for a plain file: clip 0). */
SISR_API int sisr_player_open(sisr_player **p, const sisr_archive *a, size_t clip);
/* The same for a .sisr file by its path (its first clip, or the clip named `clip` of an
 * archive when not NULL); err (errlen bytes, may be NULL) receives the message of an error. */
SISR_API int sisr_player_open_file(sisr_player **p, const char *path, const char *clip, char *err,
                          size_t errlen);
SISR_API void sisr_player_free(sisr_player *p);
SISR_API uint64_t sisr_player_frames(const sisr_player *p);
SISR_API double sisr_player_frame_time(const sisr_player *p);
/* The clip's skeleton: joint names, parents, offsets, channels (lives as long as p). */
SISR_API const sisr_skeleton *sisr_player_skeleton(const sisr_player *p);
/* Floats a sample of `layout` writes (0 for an unknown layout). */
SISR_API size_t sisr_player_layout_size(const sisr_player *p, int layout);
/* The pose at t seconds (frame k at t = k * frame time; clamped to the clip): between two
 * frames positions are interpolated linearly and rotations by quaternion slerp along the
 * shorter arc (never by lerping Euler angles); within a billionth of a frame of a frame's
 * time, that frame as decoded (SISR_LAYOUT_CHANNELS: the numbers sisr_archive_decode_frames
 * gives).  SISR_OK, SISR_E_PARAM (t NaN, a clip of no frames, an unknown layout), or the
 * decoder's error. */
SISR_API int sisr_player_sample(sisr_player *p, double t, int layout, float *out);
/* The pose of frame f (< frames), as decoded. */
SISR_API int sisr_player_frame(sisr_player *p, uint64_t f, int layout, float *out);
/* Frames [first, first + count) of `layout` into out (count times
 * sisr_player_layout_size(p, layout) floats, frame after frame), each as sisr_player_frame
 * gives it: what bindings (the Python package) call to fill an array in one call.
 * first + count beyond the clip is SISR_E_PARAM (nothing written). */
SISR_API int sisr_player_frames_into(sisr_player *p, uint64_t first, uint64_t count, int layout,
                                     float *out);
/* What the last failed call of p was about. */
SISR_API const char *sisr_player_message(const sisr_player *p);

/* Writing an archive (encoder library).  Clips come in as one-clip .sisr images, as
 * sisr_compress_stream makes them (so they can be coded in parallel, one cctx per thread,
 * and stored in order): each is stored under its relative path with its bytes unchanged but
 * for the name and the index offsets.  The output is written front to back (a pipe is fine);
 * on error, discard it. */
typedef struct sisr_archive_writer_s sisr_archive_writer;

SISR_API sisr_archive_writer *sisr_archive_writer_create(FILE *out);
SISR_API void sisr_archive_writer_free(sisr_archive_writer *w);
SISR_API const char *sisr_archive_writer_message(const sisr_archive_writer *w);
/* Embed a .sisd image (a DICTIONARY section), before any clip: the archive's clips that use
 * it then decode without -D. */
SISR_API int sisr_archive_writer_add_dictionary(sisr_archive_writer *w, const void *image, size_t len);
/* Append mode: copy the dictionaries and every clip of an existing archive (or plain file)
 * verbatim, first thing.  `old` must be seekable. */
SISR_API int sisr_archive_writer_copy(sisr_archive_writer *w, sisr_dctx *dctx, FILE *old);
/* Store the one-clip .sisr image data[0..len) as the clip NAME (a relative path: '/'
 * separated, no "." or ".." component, no backslash).  SISR_E_PARAM for a bad name or an
 * image that is not one clip. */
SISR_API int sisr_archive_writer_add(sisr_archive_writer *w, const void *data, size_t len, const char *name);
/* Write the index and END.  SISR_E_PARAM if two clips have the same name. */
SISR_API int sisr_archive_writer_finish(sisr_archive_writer *w);

#ifdef __cplusplus
}
#endif
#endif /* SISR_H */
