/*
 * clips.h - the clips sisr-analyze works on: BVH files read whole into memory, from files,
 * from directories (every *.bvh below, in name order) or from .sisr archives (every clip,
 * decoded with the library).  Analysis needs every frame of a clip at once (segmentation
 * filters forward and backward), and the corpora it is meant for fit in memory.
 */
#ifndef SISR_ANALYZE_CLIPS_H
#define SISR_ANALYZE_CLIPS_H

#include <stddef.h>
#include <stdio.h>

#include "sisr.h"

typedef struct {
    char *name;        /* the path as given, or "ARCHIVE:member" for a clip of an archive */
    char *member;      /* the member path of an archive clip, else NULL */
    sisr_skeleton h;
    double *frames;    /* n * h.nchannels values, frame-major, as in the file */
    size_t n;
} an_clip;

/* Reads a BVH stream whole.  On failure *c is freed and err holds "name:line:col: ..." (the
 * reader's message). Returns 0 or -1. */
int an_clip_read(FILE *in, const char *name, an_clip *c, char *err, size_t errlen);
void an_clip_free(an_clip *c);

typedef struct {
    an_clip *v;
    size_t n, cap;
} an_clipset;

/* Adds what each operand names: a directory (every regular *.bvh file below it, in byte
 * order of the paths; symbolic links are not followed), a .sisr file (every clip of it) or a
 * BVH file.  Stops at the first error (err set), returns 0 or -1.  The set keeps what was
 * added before an error; free it with an_clipset_free either way. */
int an_clipset_add(an_clipset *set, const char *operand, char *err, size_t errlen);
void an_clipset_free(an_clipset *set);

#endif
