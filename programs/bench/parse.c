/* parse.c - decoded BVH text back into values with the project's reader (parse.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "sisr.h"

int bench_parse_bvh_frames(const unsigned char *text, size_t len, int C, size_t nframes,
                           double *v)
{
    if (!text || len == 0 || C < 0) return SISR_E_CORRUPT;
    /* fmemopen reads only ("rb"): the cast drops const for its signature alone */
    FILE *f = fmemopen((void *)(uintptr_t)text, len, "rb");
    if (!f) return SISR_E_NOMEM;
    sisr_motion m;
    int rc = sisr_motion_read(f, "(decoded)", &m, NULL, 0);
    fclose(f);
    if (rc != SISR_OK) return rc;
    /* exactly the clip's frames and channels, no more, no fewer */
    if (m.skel.nchannels != C || m.frames != nframes) rc = SISR_E_CORRUPT;
    else if (nframes) memcpy(v, m.values, nframes * (size_t)C * sizeof *v);
    sisr_motion_free(&m);
    return rc;
}

int bench_parse_bvh_values(const bench_clip *c, const unsigned char *text, size_t len, double *v)
{
    return bench_parse_bvh_frames(text, len, c->C, c->n, v);
}
