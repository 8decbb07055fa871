/* fuzz_container.c - the container reader on arbitrary bytes: file header, sections, the
 * index and the clip header (what `sisrz -l` reads), under a 64 MiB memory limit.
 * `make fuzz` links crc_repair.c: its mutator keeps the CRCs right. */
#include "fuzz.h"

#include "sisr.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *f = fuzz_open(data, size);
    sisr_dctx *d = sisr_dctx_create();
    if (f && d) {
        sisr_info info;
        sisr_dctx_set_memlimit(d, 64u << 20);
        (void)sisr_get_info(d, f, &info);
    }
    sisr_dctx_free(d);
    if (f) fclose(f);
    return 0;
}
