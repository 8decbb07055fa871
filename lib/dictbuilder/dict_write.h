/* dict_write.h - writing a dictionary image (.sisd, SPEC.md 13): the trainer's half of
 * dict.h (dict_write.c). */
#ifndef SISR_DICT_WRITE_H
#define SISR_DICT_WRITE_H

#include <stdint.h>

#include "bytes.h"
#include "dict.h"

/* Serialises bases (rounded to binary32) and the about text; returns SISR_OK or
 * SISR_E_NOMEM / SISR_E_PARAM.  The ID is computed from the rounded values. */
int sisri_dict_serialise(const sparse_dict *d, const char *about, sisr_buf *out,
                        uint32_t *id_out);

#endif
