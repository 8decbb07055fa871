/* fuzz_roundtrip.c - compress then decompress whatever parses as BVH, and check the promise
 * inside the target: lossless gives the very bytes back; lossy gives every value within the
 * bound (checked here on the parsed values, not by the encoder's bookkeeping).  The first
 * byte picks the mode and preset; the method alternates between auto, predictive and sisr;
 * bit 4 of a lossy one adds a mean-error target of 0.03 times the preset (the transform
 * coding: every value then within its hard bound, the CLIP's max_error), and with bit 3 also a
 * world-space bound of half the preset in file units (flags TRANSFORM and FK: the CLIP's
 * max_error is then the largest any class's step allows, which every value keeps too). */
#include "fuzz.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sisr.h"

/* All values of a BVH text; NULL if it does not parse.  rot (may be NULL, 1024 entries):
 * whether each channel is a rotation. */
static double *values_of(const uint8_t *p, size_t n, size_t *frames, int *channels,
                         unsigned char *rot)
{
    FILE *f = fuzz_open(p, n);
    if (!f) return NULL;
    sisr_motion m;
    int rc = sisr_motion_read(f, "fuzz", &m, NULL, 0);
    fclose(f);
    if (rc != SISR_OK) return NULL;
    if (m.skel.nchannels <= 0 || m.skel.nchannels > 1024) {
        sisr_motion_free(&m);
        return NULL;
    }
    for (int j = 0; rot && j < m.skel.nnodes; j++)
        for (int q = 0; q < m.skel.nodes[j].nch; q++)
            rot[m.skel.nodes[j].first_channel + q] = SISR_IS_ROT(m.skel.nodes[j].ch[q]);
    double *v = m.values;
    *frames = (size_t)m.frames;
    *channels = m.skel.nchannels;
    m.values = NULL; /* kept by the caller */
    sisr_motion_free(&m);
    return v;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2 || size > 1 << 20) return 0;
    unsigned mode = data[0];
    const uint8_t *bvh = data + 1;
    size_t n = size - 1, frames = 0;
    int C = 0;
    static unsigned char rot[1024];
    double *orig = values_of(bvh, n, &frames, &C, rot);
    if (!orig) return 0;
    int lossless = mode & 1, level = 1 + (int)((mode >> 1) % 9), method = (int)((mode >> 5) % 3);
    sisr_cctx *c = sisr_cctx_create();
    FILE *in = fuzz_open(bvh, n), *z = tmpfile();
    sisr_cctx_set_param(c, SISR_P_LEVEL, level);
    sisr_cctx_set_param(c, SISR_P_LOSSLESS, lossless);
    sisr_cctx_set_param(c, SISR_P_METHOD, method);
    int mean = !lossless && (mode & 0x10);
    /* blocks of 32 under a mean target: the joints' mixing needs 32 frames (SPEC.md 10.2) */
    sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, mean ? 32 : 16);
    if (mean) sisr_cctx_set_param(c, SISR_P_MEAN_ERROR, 0.03 * level);
    if (mean && (mode & 0x08)) sisr_cctx_set_param(c, SISR_P_MAX_FK_ERROR, 0.5 * level);
    int rc = sisr_compress_stream(c, in, "fuzz", z);
    if (rc == SISR_OK) {
        /* the encoder accepted it: the decoder must give it back, within the promise */
        char *dec = NULL;
        size_t dlen = 0;
        FILE *out = open_memstream(&dec, &dlen);
        rewind(z);
        sisr_dctx *d = sisr_dctx_create();
        int drc = sisr_decompress_stream(d, z, out);
        fclose(out);
        if (drc != SISR_OK) abort();
        if (lossless) {
            if (dlen != n || memcmp(dec, bvh, n) != 0) abort();
        } else {
            size_t f2 = 0;
            int C2 = 0;
            double *back = values_of((const uint8_t *)dec, dlen, &f2, &C2, NULL);
            if (!back || f2 != frames || C2 != C) abort();
            sisr_info info;
            rewind(z);
            if (sisr_get_info(d, z, &info) != SISR_OK) abort();
            for (size_t i = 0; i < frames * (size_t)C; i++) {
                double bound = rot[i % (size_t)C] ? info.max_error : info.max_pos_error;
                if (!(fabs(back[i] - orig[i]) <= bound)) abort();
            }
            free(back);
        }
        sisr_dctx_free(d);
        free(dec);
    }
    sisr_cctx_free(c);
    fclose(in);
    fclose(z);
    free(orig);
    return 0;
}
