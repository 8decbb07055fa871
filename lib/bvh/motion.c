/*
 * motion.c - whole clips in memory (sisr_motion, sisr.h): the one place a BVH file is read
 * into numbers and written back.  Programs and tests read clips through it; the encoder
 * itself streams (sisri_bvh_read_frames) and never holds a whole clip.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "sisr.h"

void sisr_motion_free(sisr_motion *m)
{
    if (!m) return;
    sisri_bvh_header_free(&m->skel);
    free(m->values);
    memset(m, 0, sizeof *m);
}

int sisr_motion_read(FILE *in, const char *name, sisr_motion *m, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    if (err && errlen) err[0] = 0;
    bvh_reader *r = sisri_bvh_reader_create(in, name ? name : "(stdin)");
    if (!r) {
        if (err && errlen) snprintf(err, errlen, "out of memory");
        return SISR_E_NOMEM;
    }
    int rc = sisri_bvh_read_header(r, &m->skel);
    size_t C = rc == SISR_OK ? (size_t)m->skel.nchannels : 0, cap = 0, n = 0;
    while (rc == SISR_OK) {
        if (n + 256 > cap) { /* grow by doubling: the clip length is not known in advance */
            size_t nc = cap ? 2 * cap : 1024;
            double *nv = realloc(m->values, nc * (C ? C : 1) * sizeof *nv);
            if (!nv) { rc = SISR_E_NOMEM; break; }
            m->values = nv;
            cap = nc;
        }
        long got = sisri_bvh_read_frames(r, m->values + n * C, 256, NULL);
        if (got < 0) rc = (int)got;
        if (got <= 0) break;
        n += (size_t)got;
    }
    if (rc && err && errlen)
        snprintf(err, errlen, "%s", rc == SISR_E_NOMEM && !*sisri_bvh_reader_message(r) ? "out of memory"
                                                                               : sisri_bvh_reader_message(r));
    sisri_bvh_reader_free(r);
    m->frames = n;
    if (rc) sisr_motion_free(m);
    return rc;
}

int sisr_motion_read_path(const char *path, sisr_motion *m, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        memset(m, 0, sizeof *m);
        if (err && errlen) snprintf(err, errlen, "%s: cannot open", path);
        return SISR_E_IO;
    }
    int rc = sisr_motion_read(f, path, m, err, errlen);
    fclose(f);
    return rc;
}

int sisr_motion_write(const sisr_motion *m, FILE *out, int decimals)
{
    const sisr_skeleton *s = &m->skel;
    if (decimals < 0 || decimals > 9 || !s->prefix || s->skeleton_off + s->skeleton_len > s->prefix_len)
        return SISR_E_PARAM;
    const char *eol = bvh_eol_text(s->eol);
    int C = s->nchannels;
    if (fwrite(s->prefix + s->skeleton_off, 1, s->skeleton_len, out) != s->skeleton_len ||
        fprintf(out, "MOTION%sFrames: %llu%sFrame Time: %s%s", eol, (unsigned long long)m->frames, eol,
                s->frame_time_text ? s->frame_time_text : "0.0333333", eol) < 0)
        return SISR_E_IO;
    int64_t *q = malloc((size_t)(C ? C : 1) * sizeof *q);
    unsigned char *dec = malloc((size_t)(C ? C : 1));
    char *line = malloc(sisri_bvh_frame_bound(C));
    int rc = q && dec && line ? SISR_OK : SISR_E_NOMEM;
    double scale = pow(10.0, decimals);
    for (int c = 0; c < C && rc == SISR_OK; c++) dec[c] = (unsigned char)decimals;
    for (uint64_t t = 0; t < m->frames && rc == SISR_OK; t++) {
        for (int c = 0; c < C; c++) {
            double v = m->values[t * (uint64_t)C + (uint64_t)c] * scale;
            if (!(fabs(v) < BVH_MAX_FIXED)) { rc = SISR_E_PARAM; break; }
            q[c] = (int64_t)llround(v);
        }
        if (rc) break;
        size_t len = sisri_bvh_format_frame(line, q, dec, C, s->eol);
        if (fwrite(line, 1, len, out) != len) rc = SISR_E_IO;
    }
    free(q);
    free(dec);
    free(line);
    return rc;
}
