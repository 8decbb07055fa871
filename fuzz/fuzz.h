/* fuzz.h - what the fuzz targets share: the libFuzzer entry point, and a FILE on a buffer. */
#ifndef SISR_FUZZ_H
#define SISR_FUZZ_H

#define _GNU_SOURCE /* fmemopen */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A read-only stream on data (fmemopen refuses size 0: a 0-byte input gets an empty file). */
static inline FILE *fuzz_open(const uint8_t *data, size_t size)
{
    static const uint8_t empty[1] = {0};
    FILE *f = fmemopen((void *)(size ? data : empty), size ? size : 1, "rb");
    if (f && size == 0) fseek(f, 1, SEEK_SET); /* positioned at the end: reads see EOF */
    return f;
}

#endif
