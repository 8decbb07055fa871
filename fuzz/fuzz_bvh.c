/* fuzz_bvh.c - the BVH reader on arbitrary bytes: header, then every frame, with the block
 * texts of lossless mode.  Must never crash, hang or read out of bounds; errors are fine. */
#include "fuzz.h"

#include <stdlib.h>

#include "bvh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *f = fuzz_open(data, size);
    if (!f) return 0;
    bvh_reader *r = sisri_bvh_reader_create(f, "fuzz");
    bvh_header h = {0};
    if (r && sisri_bvh_read_header(r, &h) == 0 && h.nchannels > 0 && h.nchannels <= 4096) {
        double *v = malloc(sizeof(double) * 64 * (size_t)h.nchannels);
        bvh_block_text t = {0};
        for (int i = 0; v && i < 1000; i++)
            if (sisri_bvh_read_frames(r, v, 64, &t) <= 0) break;
        sisri_bvh_block_text_free(&t);
        free(v);
    }
    sisri_bvh_header_free(&h);
    if (r) sisri_bvh_reader_free(r);
    fclose(f);
    return 0;
}
