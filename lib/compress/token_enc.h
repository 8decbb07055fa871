/* token_enc.h - parsing number tokens into (mantissa, exponent, style): the encoder's half of
 * token.h (token_enc.c). */
#ifndef SISR_TOKEN_ENC_H
#define SISR_TOKEN_ENC_H

#include "token.h"

/* Parses text[0..len) into (m, x, style); returns 0 if it does not re-render byte-exactly
 * (the caller then stores it verbatim). */
int sisri_token_parse(const char *text, size_t len, int64_t *m, int *x, unsigned *style);

#endif
