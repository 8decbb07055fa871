/*
 * motion_compress.c - sisr_compress_motion (sisr.h): a clip in memory coded as its BVH text
 * with 9 decimals would be.  The text is made in memory and streamed to the encoder, so the
 * two entry points cannot drift apart (and lossless means byte for byte that text).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>

#include "sisr.h"

int sisr_compress_motion(sisr_cctx *c, const sisr_motion *m, FILE *out)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem) return SISR_E_NOMEM;
    int rc = sisr_motion_write(m, mem, 9);
    if (fclose(mem) != 0 && rc == SISR_OK) rc = SISR_E_NOMEM;
    if (rc == SISR_OK) {
        FILE *in = fmemopen(text, len ? len : 1, "rb");
        if (!in) rc = SISR_E_NOMEM;
        else {
            rc = sisr_compress_stream(c, in, NULL, out);
            fclose(in);
        }
    }
    free(text);
    return rc;
}
