/*
 * motion_decode.c - sisr_decompress_motion (sisr.h): a one-clip file decoded into numbers.
 * The clip is decoded to its BVH text exactly as sisr_decompress_stream writes it (every
 * checksum verified) and that text parsed back, so the values are those of the text.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dctx.h"

int sisr_decompress_motion(sisr_dctx *d, FILE *in, sisr_motion *m)
{
    memset(m, 0, sizeof *m);
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem) return sisri_dctx_fail_code(d, SISR_E_NOMEM, NULL);
    int rc = sisr_decompress_stream(d, in, mem);
    if (fclose(mem) != 0 && rc == SISR_OK) rc = sisri_dctx_fail_code(d, SISR_E_NOMEM, NULL);
    if (rc == SISR_OK) {
        FILE *t = fmemopen(text, len ? len : 1, "rb");
        if (!t) rc = sisri_dctx_fail_code(d, SISR_E_NOMEM, NULL);
        else {
            if (len == 0) fgetc(t); /* fmemopen refuses size 0: an empty text is at its end */
            rc = sisr_motion_read(t, "(decoded)", m, d->message, sizeof d->message);
            fclose(t);
        }
    }
    free(text);
    return rc;
}
