/* vocab.h - the skeleton vocabulary (SPEC.md Appendix B): the raw-content zstd dictionary a
 * CLIP's prefix is compressed with under flag VOCAB (5.1), built once on first use. */
#ifndef SISR_VOCAB_H
#define SISR_VOCAB_H

#include <stddef.h>

/* The vocabulary's bytes and length; NULL (length 0) only when out of memory. */
const unsigned char *sisri_vocab(size_t *len);

#endif
