/*
 * suffix.h - output names: clip.bvh <-> clip.sisr.
 *
 * Compression replaces a trailing ".bvh" (any case) by the suffix, or appends the suffix to a
 * name without ".bvh".  Decompression strips the suffix (any case) and adds ".bvh".
 */
#ifndef SISRZ_SUFFIX_H
#define SISRZ_SUFFIX_H

/* Nonzero if NAME ends with SUFFIX (ASCII case-insensitive) and has something before it. */
int has_suffix(const char *name, const char *suffix);

/* Newly allocated output names (NULL if out of memory).  decompressed_name() returns NULL
 * too when NAME does not end with SUFFIX: the caller reports "unknown suffix". */
char *compressed_name(const char *name, const char *suffix);
char *decompressed_name(const char *name, const char *suffix);

#endif
