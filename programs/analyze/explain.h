/*
 * explain.h - the sparse model of BVH files as CSV and SVG (explain.c has the outputs):
 * `sisr-analyze explain -o DIR FILE.bvh...`, and `sisrz --explain=DIR`, which runs it.
 */
#ifndef SISR_ANALYZE_EXPLAIN_H
#define SISR_ANALYZE_EXPLAIN_H

#include <stddef.h>

typedef struct {
    const char *dir;            /* where the files go (made if missing, one level) */
    const char *dict_path;      /* -D, for messages (NULL: the built-in dictionary) */
    const unsigned char *dict_data; /* the .sisd image of -D, or NULL */
    size_t dict_len;
    int block_frames;           /* 0: the codec's 4096 */
    int verbose, quiet;
} explain_options;

/* One BVH file's model into opt->dir; errors are printed and set the exit status (msg.h). */
void explain_one(const explain_options *opt, const char *path);

#endif
