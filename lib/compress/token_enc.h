/* token_enc.h - parsing number tokens into (mantissa, exponent, style): the encoder's half of
 * token.h (token_enc.c). */
#ifndef SISR_TOKEN_ENC_H
#define SISR_TOKEN_ENC_H

#include "token.h"

/* Parses text[0..len) into (m, x, style); returns 0 if it does not re-render byte-exactly
 * (the caller then stores it verbatim). */
int sisri_token_parse(const char *text, size_t len, int64_t *m, int *x, unsigned *style);

/* Whether flag ZEROS pays on a block's tokens (n frames of C values, frame-major): its
 * channels that vary and have every mantissa a multiple of 10 (values padded past the
 * decimals they hold, "0.292900", which ZEROS codes as what they hold, SPEC.md 6.7) save at
 * least log2(10) bits a value, more than the count costs every channel (about a bit). */
int sisri_tokens_padded(const char *text, const uint32_t *tok_off, const uint16_t *tok_len,
                        size_t n, int C);

#endif
