/* fuzz_decode.c - the whole decoder on arbitrary bytes, once front to back and once through
 * the index for a frame range, under a 64 MiB memory limit and 64 MiB of output.
 * `make fuzz` links crc_repair.c: its mutator keeps the CRCs right. */
#include "fuzz.h"

#include "sisr.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *out = fopen("/dev/null", "wb");
    for (int pass = 0; pass < 2 && out; pass++) {
        FILE *f = fuzz_open(data, size);
        sisr_dctx *d = sisr_dctx_create();
        if (f && d) {
            sisr_dctx_set_memlimit(d, 64u << 20);
            sisr_dctx_set_max_output(d, 64u << 20); /* a bomb would only make the fuzzer slow */
            if (pass == 0) (void)sisr_decompress_stream(d, f, out);
            else (void)sisr_decompress_range(d, f, 3, 20, out);
        }
        sisr_dctx_free(d);
        if (f) fclose(f);
    }
    if (out) fclose(out);
    return 0;
}
