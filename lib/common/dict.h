/*
 * dict.h - the shared dictionary of the sparse model (SPEC.md section 13): N basis functions
 * of L samples, stored as IEEE binary32 so that every decoder reads exactly the same doubles.
 * A dictionary is identified by a 32-bit ID derived from its content; a .sisr file that uses
 * the model names the ID in its CLIP section, and a decoder refuses to decode it with any
 * other dictionary ("dictionary mismatch").
 *
 * The serialised form (a .sisd file, and the built-in dictionary compiled into the library)
 * is parsed by sisri_dict_parse; sisri_dict_serialise writes it (the trainer uses it).
 */
#ifndef SISR_DICT_H
#define SISR_DICT_H

#include <stddef.h>
#include <stdint.h>

#include "bytes.h"
#include "sparse.h"

#define SISD_MAGIC "\x89SISD\r\n\x1a"
#define SISD_MAGIC_LEN 8
#define SISD_VERSION 1
#define SISD_MAX_BASES 64   /* basis ids are coded in 6 bits */
#define SISD_MAX_LEN 1024   /* samples per basis */

/* d (d.b: n * len doubles, each exactly a binary32 value), id (never 0), about (free text,
 * may be empty): sisr_experimental.h */
typedef sisr_x_dict sisr_dict;

/* Parses a .sisd image; SISR_OK, SISR_E_FORMAT (not a dictionary), SISR_E_UNSUPPORTED
 * (another version), SISR_E_CORRUPT, SISR_E_TRUNCATED or SISR_E_NOMEM.  *out is
 * overwritten; free with sisri_dict_free (also after an error). */
int sisri_dict_parse(const unsigned char *p, size_t len, sisr_dict *out);

/* What a sisri_dict_parse error means for a .sisd image, in words ("not a .sisd dictionary",
 * "damaged .sisd dictionary (checksum mismatch)", ...): the .sisr wording of
 * sisr_error_name would name the wrong format. */
const char *sisri_dict_error(int rc);

/* The content ID of n bases of len samples given as binary32 values (SPEC.md 13). */
uint32_t sisri_dict_content_id(int n, int len, const float *b);

void sisri_dict_free(sisr_dict *d);

/* The dictionary compiled into the library (dict_builtin.c), parsed once; NULL if it
 * could not be (out of memory). */
const sisr_dict *sisri_dict_builtin(void);

/* The built-in image itself (generated source: see `make builtin-dict`). */
extern const unsigned char sisri_builtin_sisd[];
extern const size_t sisri_builtin_sisd_len;

#endif
