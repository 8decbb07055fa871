/* clip.c - bench_clip_load: a whole BVH clip in memory, its text and its values (bench.h). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "sisr.h"

void bench_clip_free(bench_clip *c)
{
    free(c->path);
    free(c->name);
    free(c->dataset);
    free(c->label);
    free(c->text);
    sisr_motion m = {c->h, c->n, c->v}; /* the skeleton and values came from sisr_motion_read */
    sisr_motion_free(&m);
    memset(c, 0, sizeof *c);
}

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

int bench_clip_load(bench_clip *c, const char *path, const char *name, char *err, size_t errlen)
{
    memset(c, 0, sizeof *c);
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open", path);
        return SISR_E_IO;
    }
    /* the text */
    size_t cap = 1 << 16, len = 0;
    unsigned char *t = malloc(cap);
    while (t) {
        size_t got = fread(t + len, 1, cap - len, f);
        len += got;
        if (len < cap) break;
        unsigned char *nt = realloc(t, cap *= 2);
        if (!nt) free(t);
        t = nt;
    }
    if (!t) { fclose(f); snprintf(err, errlen, "out of memory"); return SISR_E_NOMEM; }
    c->text = t;
    c->text_len = len;
    /* the values */
    rewind(f);
    sisr_motion m;
    int rc = sisr_motion_read(f, path, &m, err, errlen);
    fclose(f);
    if (rc == SISR_OK) {
        c->h = m.skel;
        c->v = m.values;
        c->n = (size_t)m.frames;
        c->C = m.skel.nchannels;
    }
    const char *slash = strrchr(name, '/');
    char ds[256] = "";
    if (slash && (size_t)(slash - name) < sizeof ds) {
        memcpy(ds, name, (size_t)(slash - name));
        ds[slash - name] = 0;
        const char *inner = strrchr(ds, '/');
        if (inner) memmove(ds, inner + 1, strlen(inner));
    }
    c->path = dup_str(path);
    c->name = dup_str(name);
    c->dataset = dup_str(ds);
    c->label = dup_str("");
    if (!rc && (!c->path || !c->name || !c->dataset || !c->label)) rc = SISR_E_NOMEM;
    if (rc) bench_clip_free(c);
    return rc;
}

double bench_skeleton_size(const sisr_skeleton *h)
{
    if (h->nnodes <= 0) return 0;
    double *pos = malloc(sizeof(double) * 3 * (size_t)h->nnodes);
    if (!pos) return 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        for (int k = 0; k < 3; k++) {
            pos[3 * i + k] = nd->offset[k] + (nd->parent >= 0 ? pos[3 * nd->parent + k] : 0);
            if (pos[3 * i + k] < lo[k]) lo[k] = pos[3 * i + k];
            if (pos[3 * i + k] > hi[k]) hi[k] = pos[3 * i + k];
        }
    }
    free(pos);
    double d = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                    (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return isfinite(d) ? d : 0;
}
