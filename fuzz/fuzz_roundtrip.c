/* fuzz_roundtrip.c - compress then decompress whatever parses as BVH, and check the promise
 * inside the target: lossless gives the very bytes back; lossy gives every value within the
 * bound (checked here on the parsed values, not by the encoder's bookkeeping).  The first
 * byte picks the mode and preset; the method alternates between auto, predictive and sisr. */
#include "fuzz.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "sisr.h"

/* All values of a BVH text; NULL if it does not parse.  rot (may be NULL, 1024 entries):
 * whether each channel is a rotation. */
static double *values_of(const uint8_t *p, size_t n, size_t *frames, int *channels,
                         unsigned char *rot)
{
    FILE *f = fuzz_open(p, n);
    if (!f) return NULL;
    bvh_reader *r = sisri_bvh_reader_create(f, "fuzz");
    bvh_header h = {0};
    double *v = NULL;
    size_t k = 0, cap = 0;
    int ok = r && sisri_bvh_read_header(r, &h) == 0 && h.nchannels > 0 && h.nchannels <= 1024;
    for (int j = 0; ok && rot && j < h.nnodes; j++)
        for (int q = 0; q < h.nodes[j].nch; q++)
            rot[h.nodes[j].first_channel + q] = BVH_IS_ROT(h.nodes[j].ch[q]);
    while (ok) {
        if (k + 64 > cap) {
            cap = cap ? 2 * cap : 256;
            if (cap > 200000) { ok = 0; break; }
            double *nv = realloc(v, cap * (size_t)h.nchannels * sizeof *v);
            if (!nv) { ok = 0; break; }
            v = nv;
        }
        long got = sisri_bvh_read_frames(r, v + k * (size_t)h.nchannels, 64, NULL);
        if (got < 0) ok = 0;
        if (got <= 0) break;
        k += (size_t)got;
    }
    *frames = k;
    *channels = h.nchannels;
    sisri_bvh_header_free(&h);
    if (r) sisri_bvh_reader_free(r);
    fclose(f);
    if (!ok) { free(v); return NULL; }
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
    sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 16);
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
