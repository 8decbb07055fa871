/*
 * decoder_only.c - unsisrz in miniature, linked against libsisr_dec.a (the library without its
 * *_enc.c files) by `make check-decoder`: if it links, the decoder does not need encoder-only
 * code.  Reads a .sisr stream on stdin and writes the BVH text to stdout.
 */
#include <stdio.h>

#include "sisr.h"

int main(void)
{
    sisr_dctx *dctx = sisr_dctx_create();
    if (dctx == NULL) {
        fprintf(stderr, "decoder_only: out of memory\n");
        return 1;
    }
    int rc = sisr_decompress_stream(dctx, stdin, stdout);
    if (rc != SISR_OK)
        fprintf(stderr, "decoder_only: %s: %s\n", sisr_error_name(rc), sisr_dctx_message(dctx));
    sisr_dctx_free(dctx);
    if (fflush(stdout) != 0 && rc == SISR_OK) {
        perror("decoder_only: stdout");
        rc = SISR_E_IO;
    }
    return rc == SISR_OK ? 0 : 1;
}
