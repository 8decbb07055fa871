/* crc_repair.h - puts right the CRC-32s of a mutated .sisr file or .sisd image, so that the
 * fuzzer's mutations reach the parsers behind the checksums (issue 13) instead of all being
 * rejected as corrupt at the first CRC.
 *
 * crc_repair.c also holds libFuzzer's custom mutator and cross-over (only when built with
 * -DSISR_LIBFUZZER: the Makefile's fuzz target links it into the targets that read .sisr or
 * .sisd bytes; the replay driver of `make test` does not link it and runs inputs as saved).
 * Built with -DCRC_REPAIR_MAIN it is a tool that repairs the files named on its command line
 * in place (for hand-made reproducers), e.g. from the top:
 *     eval $(make -s test-env)
 *     $SISR_CC $SISR_CFLAGS -DCRC_REPAIR_MAIN fuzz/crc_repair.c -o crc_repair $SISR_LDLIBS */
#ifndef SISR_FUZZ_CRC_REPAIR_H
#define SISR_FUZZ_CRC_REPAIR_H

#include <stddef.h>
#include <stdint.h>

/* In place, on data[0..size): by the magic, either a .sisd image (its ID and final CRC) or a
 * .sisr file (the file header CRC, then section by section the header CRC, the image of a
 * DICTIONARY payload and the payload CRC, up to the first section that runs past the end,
 * whose header CRC is still repaired).  Anything else is left alone.  Returns the number of
 * sections walked (0 for a .sisd image or an unknown input). */
size_t fuzz_repair_crcs(uint8_t *data, size_t size);

#endif
