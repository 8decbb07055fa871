/* parse.c - decoded BVH text back into values with the project's reader (parse.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "bvh.h"
#include "parse.h"
#include "sisr.h"

int bench_parse_bvh_frames(const unsigned char *text, size_t len, int C, size_t nframes,
                           double *v)
{
    if (!text || len == 0 || C < 0) return SISR_E_CORRUPT;
    /* fmemopen reads only ("rb"): the cast drops const for its signature alone */
    FILE *f = fmemopen((void *)(uintptr_t)text, len, "rb");
    if (!f) return SISR_E_NOMEM;
    bvh_reader *rd = bvh_reader_create(f, "(decoded)");
    bvh_header h = {0};
    int rc = rd ? bvh_read_header(rd, &h) : SISR_E_NOMEM;
    if (rc == SISR_OK && h.nchannels != C) rc = SISR_E_CORRUPT;
    size_t got = 0;
    while (rc == SISR_OK && got < nframes) {
        long r = bvh_read_frames(rd, v + got * (size_t)C, nframes - got, NULL);
        if (r < 0) rc = (int)r;
        else if (r == 0) rc = SISR_E_CORRUPT; /* fewer frames than the clip */
        else got += (size_t)r;
    }
    if (rc == SISR_OK) { /* and no more */
        double *extra = malloc(sizeof *extra * (size_t)(C > 0 ? C : 1));
        if (!extra) rc = SISR_E_NOMEM;
        else if (bvh_read_frames(rd, extra, 1, NULL) != 0) rc = SISR_E_CORRUPT;
        free(extra);
    }
    bvh_header_free(&h);
    bvh_reader_free(rd);
    fclose(f);
    return rc;
}

int bench_parse_bvh_values(const bench_clip *c, const unsigned char *text, size_t len, double *v)
{
    return bench_parse_bvh_frames(text, len, c->C, c->n, v);
}
