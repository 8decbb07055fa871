/*
 * token.h - number tokens of lossless mode.  A token such as "-0.00125238", ".0083333",
 * "1.11442e-15" or "+3." is split into an integer mantissa M, a decimal exponent X (the value
 * is M * 10^X) and a style (the spelling: fixed or scientific, 'e' or 'E', leading zero,
 * signs, exponent digits).  sisri_token_render() rebuilds the exact text from the three; the
 * encoder keeps a token this way only if the rebuilt text equals the original, and stores
 * any other token verbatim (TOKEN_VERBATIM), so every byte is reproduced.
 */
#ifndef SISR_TOKEN_H
#define SISR_TOKEN_H

#include <stddef.h>
#include <stdint.h>

#define TOK_SCI 0x001        /* d.ddde-XX */
#define TOK_UPPER_E 0x002    /* 'E' */
#define TOK_NO_LEAD0 0x004   /* ".5" instead of "0.5" (fixed, |v| < 1) */
#define TOK_PLUS 0x008       /* explicit '+' before a non-negative mantissa */
#define TOK_EXP_PLUS 0x010   /* explicit '+' before a non-negative exponent */
#define TOK_EXP_DIGITS 0x060 /* exponent written with at least 1 + ((style >> 5) & 3) digits */
#define TOK_TRAIL_DOT 0x080  /* "3." : a point with no digits after it */
#define TOK_NEG_ZERO 0x100   /* "-0.0": a minus sign on a zero mantissa */
#define TOKEN_VERBATIM 0x1FF /* the style value that means "stored as text" */
#define TOKEN_STYLE_BITS 9

#define TOKEN_MAX_X 40 /* |X| above this: verbatim */
/* Flag ZEROS (SPEC.md 6.7): a channel's mantissas in a block are multiples of 10^z, z <= 18,
 * coded as mantissa / 10^z at exponent x + z (the count in a 5-level bit tree). */
#define TOKEN_ZEROS_BITS 5
#define TOKEN_ZEROS_MAX 18
#define TOKEN_MAX_LEN 64

/* Writes the token into dst (room for TOKEN_MAX_LEN bytes); returns its length, 0 if the
 * combination is impossible (then the encoder stores the token verbatim). */
size_t sisri_token_render(char *dst, int64_t m, int x, unsigned style);


/* m * 10^x as a double, computed the same way by encoder and decoder. */
double sisri_token_value(int64_t m, int x);

/* p / 10^x, the scaling of a prediction onto a token's grid (same in encoder and decoder). */
double sisri_token_scale(double p, int x);

/* strtod of a verbatim token (at most TOKEN_VERBATIM_MAX bytes). */
#define TOKEN_VERBATIM_MAX 512
double sisri_token_verbatim_value(const char *text, size_t len);

/* 10^k for 0 <= k <= 40 as int64 where it fits (k <= 18), else 0. */
int64_t sisri_token_pow10i(int k);

#endif
