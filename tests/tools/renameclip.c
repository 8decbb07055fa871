/*
 * renameclip.c - make a hostile archive for tests/cli/test_archive.sh (it does not use
 * libsisr, so the library's own checks cannot hide a bug in them):
 *
 *   renameclip FILE OLD NEW > OUT
 *
 * copies the .sisr FILE with every occurrence of OLD replaced by NEW (the same length) in
 * every section payload, and every payload CRC-32 recomputed: a well-formed file whose clip
 * paths say whatever NEW says ("../evil.bvh", "/etc/evil").  Exit 0, or 2 on a usage error.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint32_t crc32(const unsigned char *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

int main(int argc, char **argv)
{
    if (argc != 4 || strlen(argv[2]) != strlen(argv[3]) || !*argv[2]) {
        fprintf(stderr, "usage: renameclip FILE OLD NEW (OLD and NEW of the same length)\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 2; }
    size_t cap = 1 << 20, len = 0, got;
    unsigned char *b = malloc(cap);
    while (b && (got = fread(b + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) b = realloc(b, cap *= 2);
    }
    fclose(f);
    if (!b || len < 16) { fprintf(stderr, "%s: too short\n", argv[1]); return 2; }
    size_t ol = strlen(argv[2]);
    for (size_t off = 16; off + 16 <= len;) {
        uint32_t l = le32(b + off + 4);
        if (off + 16 + (size_t)l > len) break;
        unsigned char *p = b + off + 12;
        for (size_t i = 0; i + ol <= l; i++)
            if (memcmp(p + i, argv[2], ol) == 0) memcpy(p + i, argv[3], ol);
        uint32_t c = crc32(p, l);
        p[l] = (unsigned char)c;
        p[l + 1] = (unsigned char)(c >> 8);
        p[l + 2] = (unsigned char)(c >> 16);
        p[l + 3] = (unsigned char)(c >> 24);
        off += 16 + (size_t)l;
    }
    return fwrite(b, 1, len, stdout) == len && fflush(stdout) == 0 ? 0 : 2;
}
