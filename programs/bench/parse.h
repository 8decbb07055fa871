/*
 * parse.h - helpers shared by the benchmark's codecs (programs/bench/codec_*.c): BVH text back
 * into values, and sisr's public API on memory buffers.
 */
#ifndef SISR_BENCH_PARSE_H
#define SISR_BENCH_PARSE_H

#include <stddef.h>

#include "bench.h"

/* Parses the BVH text[0..len) (a whole file: header and motion) with the project's reader
 * into v, which holds exactly nframes frames of C values.  SISR_OK, or SISR_E_CORRUPT when
 * the text has another channel count or frame count, or the reader's error. */
int bench_parse_bvh_frames(const unsigned char *text, size_t len, int C, size_t nframes,
                           double *v);

/* The same for a decoded copy of clip c: c->n frames of c->C values. */
int bench_parse_bvh_values(const bench_clip *c, const unsigned char *text, size_t len, double *v);

/* sisr_compress_stream on a BVH text in memory: method a sisr_method, max_error the rotation
 * bound (degrees), the position bound automatic (SISR_P_MAX_POS_ERROR 0: scaled by the
 * skeleton).  *out is malloc'ed.  Defined in codec_sisr.c. */
/* The same with a world-space bound max_fk_cm (centimetres, > 0) instead of (max_error 0) or
 * with an angle bound. */
int bench_sisr_compress_fk(const unsigned char *text, size_t len, int method, double max_error,
                           double max_fk_cm, unsigned char **out, size_t *out_len);
/* The same under a mean-error target (SISR_P_MEAN_ERROR: the transform coding). */
int bench_sisr_compress_mean(const unsigned char *text, size_t len, double mean_error,
                             unsigned char **out, size_t *out_len);
int bench_sisr_compress(const unsigned char *text, size_t len, int method, double max_error,
                        unsigned char **out, size_t *out_len);

/* sisr_decompress_stream from memory into a malloc'ed BVH text. */
int bench_sisr_decompress(const unsigned char *in, size_t len, unsigned char **text,
                          size_t *text_len);

#endif
