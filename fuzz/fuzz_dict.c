/* fuzz_dict.c - the .sisd reader on arbitrary bytes, as the decoder and the encoder load a
 * user's dictionary (-D).  For one accepted image in 64 (by its CRC), a small generated
 * clip also goes through the sparse model with it and must decode again: a valid image may
 * still hold bases no trainer would make (all zero, 1e6, denormal, longer than a block).
 * Only one in 64: the encoder takes milliseconds, the loads microseconds.
 * `make fuzz` links crc_repair.c: its mutator keeps the ID and the CRC right. */
#include "fuzz.h"

#include <math.h>
#include <stdlib.h>

#include "sisr.h"

/* 40 frames of a root and two joints swinging (text made once). */
static const char *clip_text(size_t *len)
{
    static char buf[16384];
    static size_t n;
    if (n) { *len = n; return buf; }
    n = (size_t)snprintf(buf, sizeof buf,
                         "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
                         "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                         "\tJOINT Leg\n\t{\n\t\tOFFSET 0 -5 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
                         "\t\tJOINT Foot\n\t\t{\n\t\t\tOFFSET 0 -5 0\n"
                         "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
                         "\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 -1 1\n\t\t\t}\n\t\t}\n\t}\n}\n"
                         "MOTION\nFrames: 40\nFrame Time: 0.0333333\n");
    for (int t = 0; t < 40 && n < sizeof buf - 200; t++) {
        double s = sin(t * 0.3), c = cos(t * 0.2);
        n += (size_t)snprintf(buf + n, sizeof buf - n,
                              "%.2f 90.0 %.2f %.2f %.2f %.2f %.2f %.2f 0.00 %.2f %.2f 1.00\n",
                              t * 0.5, s, 3 * c, 10 * s, 170 + 20 * c, 40 * s, 5 * c, 60 * s * s,
                              -20 * c);
    }
    *len = n;
    return buf;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sisr_dctx *d = sisr_dctx_create();
    sisr_cctx *c = sisr_cctx_create();
    if (d && c && sisr_dctx_load_dictionary(d, data, size) == SISR_OK &&
        sisr_cctx_load_dictionary(c, data, size) == SISR_OK &&
        data[size - 4] % 64 == 0 /* the image CRC's low byte */) {
        size_t n;
        const char *text = clip_text(&n);
        FILE *in = fuzz_open((const uint8_t *)text, n), *z = tmpfile();
        sisr_cctx_set_param(c, SISR_P_METHOD, SISR_METHOD_SISR);
        sisr_cctx_set_param(c, SISR_P_BLOCK_FRAMES, 16);
        if (in && z && sisr_compress_stream(c, in, "fuzz", z) == SISR_OK) {
            /* same dictionary on both sides: what the encoder wrote must decode */
            rewind(z);
            if (sisr_decompress_stream(d, z, NULL) != SISR_OK) abort();
        }
        if (in) fclose(in);
        if (z) fclose(z);
    }
    sisr_cctx_free(c);
    sisr_dctx_free(d);
    return 0;
}
