/*
 * sisr_experimental.h - the study surface of libsisr: what the analysis tool (sisr-analyze),
 * the benchmark's baselines (sisr-bench) and research code use beyond the codec's stable API
 * (sisr.h).  As zstd does with ZSTD_STATIC_LINKING_ONLY, it is seen only when the includer
 * asks for it:
 *
 *     #define SISR_EXPERIMENTAL
 *     #include "sisr_experimental.h"
 *
 * and it may change from one release to the next (link statically to use it).  It holds:
 *
 *   - dictionaries of the sparse model as numbers (bases), the built-in one or a .sisd image;
 *   - activations and the coherent non-negative batch OMP that finds them (paper Eq. 9);
 *   - the jerk-envelope action segmentation (paper section 4) and the resamplers;
 *   - the model coder's view of one block (segments, continuous branch, activations,
 *     reconstruction), as `sisrz --method sisr` fits it;
 *   - the adaptive binary range coder and the integer models the codec codes with (SPEC.md
 *     6.1, 6.2), for baselines that want the same entropy coder, and its byte buffers.
 *
 * The SISR_P_MODEL_* parameters of sisr.h are the encoder's side of the same surface.
 */
#ifndef SISR_EXPERIMENTAL_H
#define SISR_EXPERIMENTAL_H
#ifdef SISR_EXPERIMENTAL

#include <stddef.h>
#include <stdint.h>

#include "sisr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ dictionaries */

#define SISR_X_MAX_K 4 /* bases per activation (paper: 4) */

/* N basis functions of L samples each, row-major: b[i * len + t]. */
typedef struct sisr_x_bases {
    int n, len;
    double *b;
} sisr_x_bases;

/* A dictionary: its bases (each exactly a binary32 value), content ID (SPEC.md 13) and the
 * free text of how it was made. */
typedef struct sisr_x_dict {
    sisr_x_bases d;
    uint32_t id;
    char *about;
} sisr_x_dict;

/* The dictionary built into the library (NULL only when out of memory); never freed. */
SISR_API const sisr_x_dict *sisr_x_dict_builtin(void);
/* Parses a .sisd image into *out (free with sisr_x_dict_free, also after an error):
 * SISR_OK, SISR_E_FORMAT, SISR_E_UNSUPPORTED, SISR_E_CORRUPT, SISR_E_TRUNCATED, SISR_E_NOMEM. */
SISR_API int sisr_x_dict_load(const void *image, size_t len, sisr_x_dict *out);
SISR_API void sisr_x_dict_free(sisr_x_dict *d);
/* What a sisr_x_dict_load error means, in words that name .sisd (not .sisr). */
SISR_API const char *sisr_x_dict_error(int rc);

/* ------------------------------------------------------------------ sparse coding */

/* One activation of one signal: start time t (basis sample 0 lands on signal sample t; t may
 * be negative down to -(len - 1)) and nb <= K bases with non-negative weights. */
typedef struct sisr_x_atom {
    int32_t t;
    uint8_t nb;
    uint8_t basis[SISR_X_MAX_K];
    double w[SISR_X_MAX_K];
} sisr_x_atom;

typedef struct sisr_x_omp_params {
    int K;                /* bases per activation, 1..SISR_X_MAX_K */
    size_t max_atoms;     /* activation budget per group of signals (0: no limit) */
    double target_rms;    /* stop at this RMS residual of the group */
    double mu1;           /* L1 cost of the weights (paper Eq. 4's mu1), >= 0 */
} sisr_x_omp_params;

/* Coherent non-negative batch OMP: m signals of n samples S[j * n + t] sharing activation
 * times, each its own bases and weights.  atoms[j] (malloc'ed, the caller frees each) gets
 * natoms[j] activations of signal j by time; residual (m * n, may be NULL) what is left. */
SISR_API int sisr_x_sparse_code(const sisr_x_bases *d, const double *S, size_t m, size_t n,
                       const sisr_x_omp_params *p, sisr_x_atom **atoms, size_t *natoms,
                       double *residual);
/* out[0..n) = the sum of the activations' weighted bases (samples outside [0, n) dropped). */
SISR_API void sisr_x_reconstruct(const sisr_x_bases *d, const sisr_x_atom *atoms, size_t natoms,
                        double *out, size_t n);

/* ------------------------------------------------------------------ segmentation */

typedef struct sisr_x_seg_params {
    double smooth_hz;      /* pre-smoothing cut-off before the jerk, Hz (default 6) */
    int smooth_order;      /* 2 or 4 (default 4) */
    double env_hz;         /* envelope low-pass cut-off, Hz (default 4) */
    int env_order;         /* 2 or 4 (default 2) */
    double epsilon;        /* alignment threshold of a cluster's extrema times, s (0.1) */
    double min_support;    /* fraction of the active joints a cut needs (default 0.5) */
    double min_gap;        /* least distance between cuts and from a clip end, s (0.25) */
    double active_frac;    /* joint activity threshold (default 0.05) */
    double min_prominence; /* extremum prominence / peak value (default 0.1) */
    double target_len;     /* samples per action instance after resampling (default 100) */
    int keep_env;          /* 1: keep the filtered envelopes in the result */
} sisr_x_seg_params;

typedef struct sisr_x_seg_segment {
    int start, end;        /* frames [start, end) */
    int len;               /* end - start */
} sisr_x_seg_segment;

typedef struct sisr_x_seg_cluster {
    double t;              /* mean extremum time, frames */
    double apd;            /* average pairwise distance of its extrema times, frames */
    int support;           /* joints in it */
    int accepted;          /* 1 if it became a cut */
} sisr_x_seg_cluster;

typedef struct sisr_x_segments {
    int *cuts;             /* ncuts frame indices, increasing, each in (0, n) */
    int ncuts;
    sisr_x_seg_segment *segs; /* ncuts + 1 segments covering [0, n) */
    int nsegs;
    double avg_len;        /* average action-instance length, frames */
    double factor;         /* target_len / avg_len */
    int nseries;           /* series analysed (joints with rotation channels) */
    int nactive;           /* of them, active */
    int nextrema;          /* extrema of the active series */
    sisr_x_seg_cluster *clusters; /* clusters of at least two joints, by time */
    int nclusters;
    double *env;           /* keep_env: nseries * n envelopes, env[s * n + t], else NULL */
    unsigned char *active; /* keep_env: nseries flags */
} sisr_x_segments;

SISR_API void sisr_x_seg_defaults(sisr_x_seg_params *p);
/* Segments frames [0, n) of values (n x s->nchannels, frame-major, degrees) of a clip with
 * skeleton s: one quaternion series per joint with rotation channels.  *r is overwritten
 * (sisr_x_segments_free, also after an error). */
SISR_API int sisr_x_segment(const sisr_skeleton *s, const double *values, size_t n,
                   const sisr_x_seg_params *p, sisr_x_segments *r);
SISR_API void sisr_x_segments_free(sisr_x_segments *r);

/* Natural cubic spline through in[j * in_stride] (j < n), sampled at m points spread over the
 * same span, into out[j * out_stride]; 0, or -1 for an empty size or a zero stride. */
SISR_API int sisr_x_resample_cubic(const double *in, size_t n, size_t in_stride, double *out, size_t m,
                          size_t out_stride);
/* The samples a clip of n frames becomes at a resampling factor (at least 2). */
SISR_API size_t sisr_x_resample_len(size_t n, double factor);

/* ------------------------------------------------------------------ the model of a block */

/* What the model coder proposes for one block of frames (the free form, every activation
 * its own bases and weights), before the coder keeps it per channel where it pays. */
typedef struct sisr_x_block_model {
    size_t n;              /* frames */
    int nchannels;
    double *cont;          /* n x nchannels: the values on their continuous branch (360
                              degree wraps and Euler triple flips undone), frame-major */
    size_t M;              /* samples of the block's speed-normalised time line */
    int nseg;              /* action segments */
    const uint32_t *seg_frames, *seg_samples; /* nseg each: frames and line samples */
    const size_t *natoms;  /* per channel */
    sisr_x_atom *const *atoms; /* per channel, natoms[c] activations on the line */
    int nunits;            /* rotation units: a joint's Euler triple, or a lone angle */
    const int *unit_ch;    /* 3 per unit: first, middle, last channel (a lone angle: thrice) */
    const int *unit_size;  /* 3 or 1 */
    void *priv;
} sisr_x_block_model;

/* Fits the model to frames [0, n) of values (n x s->nchannels) with dictionary d and the
 * encoder's default parameters.  *m is overwritten (sisr_x_block_model_free). */
SISR_API int sisr_x_block_model_fit(const sisr_skeleton *s, const double *values, size_t n,
                           const sisr_x_bases *d, sisr_x_block_model *m);
/* The model's values of channel c over the block's n frames (as the decoder forms them). */
SISR_API int sisr_x_block_model_values(const sisr_x_block_model *m, const sisr_x_bases *d, int c,
                              double *y);
SISR_API void sisr_x_block_model_free(sisr_x_block_model *m);

/* ------------------------------------------------------------------ the entropy coder */

/* The adaptive binary range coder of SPEC.md 6.1 (15-bit probabilities, two adaptation
 * rates) and the integer model of 6.2, for baselines coded with the same entropy coder.
 * The structures are plain values: arrays of probabilities and models live in the caller's
 * own context structures. */
typedef struct sisr_x_prob {
    uint16_t fast, slow;
} sisr_x_prob;

typedef struct sisr_x_intmodel {
    sisr_x_prob zero, sign;
    sisr_x_prob tree[64];
    sisr_x_prob second[64];
} sisr_x_intmodel;

typedef struct sisr_x_enc {
    unsigned char *buf;    /* after sisr_x_enc_finish: the coded bytes, buf[0..len) */
    size_t len, cap;
    uint64_t low;
    uint32_t range;
    unsigned char cache;
    uint64_t cache_size;
    int oom;               /* a growth failed: the output is incomplete */
} sisr_x_enc;

typedef struct sisr_x_dec {
    const unsigned char *p, *end;
    uint32_t range, code;
    int over;              /* read past the end: the stream is corrupt */
} sisr_x_dec;

SISR_API void sisr_x_probs_init(sisr_x_prob *p, size_t n);
SISR_API void sisr_x_intmodels_init(sisr_x_intmodel *m, int n);
/* The context bucket of a previous integer's magnitude (0..SISR_X_BUCKETS - 1), and a bit
 * length. */
#define SISR_X_BUCKETS 6
SISR_API int sisr_x_bucket(int64_t v);
SISR_API int sisr_x_bitlen(uint64_t v);

SISR_API void sisr_x_enc_init(sisr_x_enc *e);
SISR_API void sisr_x_enc_bit(sisr_x_enc *e, sisr_x_prob *p, unsigned bit);
SISR_API void sisr_x_enc_tree(sisr_x_enc *e, sisr_x_prob *probs, int bits, unsigned sym);
SISR_API void sisr_x_enc_int(sisr_x_enc *e, sisr_x_intmodel *m, int64_t v);     /* |v| < 2^63 */
/* The same with the zero flag from a finer context than the rest of the model. */
SISR_API void sisr_x_enc_int2(sisr_x_enc *e, sisr_x_prob *zero, sisr_x_intmodel *m, int64_t v);
SISR_API void sisr_x_enc_finish(sisr_x_enc *e);
SISR_API void sisr_x_enc_free(sisr_x_enc *e);

SISR_API void sisr_x_dec_init(sisr_x_dec *d, const unsigned char *p, size_t n);
SISR_API unsigned sisr_x_dec_bit(sisr_x_dec *d, sisr_x_prob *p);
SISR_API unsigned sisr_x_dec_tree(sisr_x_dec *d, sisr_x_prob *probs, int bits);
SISR_API int64_t sisr_x_dec_int(sisr_x_dec *d, sisr_x_intmodel *m);
SISR_API int64_t sisr_x_dec_int2(sisr_x_dec *d, sisr_x_prob *zero, sisr_x_intmodel *m);

/* ------------------------------------------------------------------ byte buffers */

/* A growable byte buffer with the container's little-endian fields and LEB128 varints, and
 * its bounds-checked reader (a read past the end sets err and returns 0). */
typedef struct sisr_buf {
    unsigned char *data;
    size_t len, cap;
    int oom; /* set when a growth failed; later writes are dropped */
} sisr_buf;

SISR_API void sisr_buf_free(sisr_buf *b);
SISR_API int sisr_buf_reserve(sisr_buf *b, size_t extra); /* 0 ok, -1 out of memory */
SISR_API void sisr_buf_put(sisr_buf *b, const void *p, size_t n);
SISR_API void sisr_buf_u8(sisr_buf *b, unsigned v);
SISR_API void sisr_buf_le32(sisr_buf *b, uint32_t v);
SISR_API void sisr_buf_le64(sisr_buf *b, uint64_t v);
SISR_API void sisr_buf_f64(sisr_buf *b, double v);
SISR_API void sisr_buf_varint(sisr_buf *b, uint64_t v);
SISR_API void sisr_buf_svarint(sisr_buf *b, int64_t v); /* zigzag */
SISR_API void sisr_buf_bytes(sisr_buf *b, const void *p, size_t n); /* varint length + bytes */

typedef struct sisr_rd {
    const unsigned char *p, *end;
    int err; /* 1 after any read past the end or a malformed varint */
} sisr_rd;

static inline void sisr_rd_init(sisr_rd *r, const void *p, size_t n)
{
    r->p = (const unsigned char *)p;
    r->end = r->p + n;
    r->err = 0;
}
static inline size_t sisr_rd_left(const sisr_rd *r) { return (size_t)(r->end - r->p); }
SISR_API unsigned sisr_rd_u8(sisr_rd *r);
SISR_API uint32_t sisr_rd_le32(sisr_rd *r);
SISR_API uint64_t sisr_rd_le64(sisr_rd *r);
SISR_API double sisr_rd_f64(sisr_rd *r);
SISR_API uint64_t sisr_rd_varint(sisr_rd *r);
SISR_API int64_t sisr_rd_svarint(sisr_rd *r);
/* varint length + bytes; a pointer into the buffer (not NUL-terminated), or NULL. */
SISR_API const unsigned char *sisr_rd_bytes(sisr_rd *r, size_t *len, size_t max_len);

/* ------------------------------------------------------------------ players */

/* Drops the blocks a player keeps decoded, so that the next sample decodes from the
 * compressed bytes again (what sisr-bench's playback timing needs: a pass over a clip that
 * costs its decoding, not only the blend). */
SISR_API void sisr_x_player_forget(sisr_player *p);

#ifdef __cplusplus
}
#endif
#endif /* SISR_EXPERIMENTAL */
#endif /* SISR_EXPERIMENTAL_H */
