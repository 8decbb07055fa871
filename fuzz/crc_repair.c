/* crc_repair.c - CRC repair of .sisr / .sisd bytes, and the libFuzzer mutator built on it
 * (see crc_repair.h).  The CRC is the library's own (sisri_crc32), so the repair cannot drift
 * from what the decoder checks; the layout is SPEC.md 3, 4 and 13. */
#include "crc_repair.h"

#include <stdlib.h>
#include <string.h>

#include "bytes.h"
#include "container.h"
#include "dict.h"

/* Where the section at pos ends (its payload CRC included), or 0 when it runs past n. */
static size_t section_end(const uint8_t *p, size_t n, size_t pos)
{
    if (n - pos < SISR_SECTION_OVERHEAD) return 0;
    uint32_t len = sisr_le32(p + pos + 4);
    if (len > n - pos - SISR_SECTION_OVERHEAD) return 0;
    return pos + SISR_SECTION_OVERHEAD + len;
}

static size_t put_varint(uint8_t *p, uint64_t v)
{
    size_t n = 0;
    for (; v >= 0x80; v >>= 7) p[n++] = (uint8_t)(v | 0x80);
    p[n++] = (uint8_t)v;
    return n;
}

/* A .sisd image: the ID, then the CRC of everything before the last 4 bytes (which covers
 * the ID).  The reader computes the ID from N and L re-encoded as shortest varints, so this
 * does too (a mutated, overlong varint then still gets the ID the reader expects).  The ID is
 * only repaired for N and L the reader accepts: it rejects any other before looking at it. */
static void repair_sisd(uint8_t *p, size_t n)
{
    if (n < SISD_MAGIC_LEN + 8 + 4 || memcmp(p, SISD_MAGIC, SISD_MAGIC_LEN) != 0) return;
    sisr_rd r;
    sisr_rd_init(&r, p + SISD_MAGIC_LEN + 8, n - SISD_MAGIC_LEN - 8 - 4);
    uint64_t nb = sisr_rd_varint(&r), len = sisr_rd_varint(&r);
    if (!r.err && nb <= SISD_MAX_BASES && len <= SISD_MAX_LEN && sisr_rd_left(&r) >= nb * len * 4) {
        uint8_t v[20];
        size_t k = put_varint(v, nb);
        k += put_varint(v + k, len);
        uint32_t id = sisri_crc32(sisri_crc32(0, v, k), r.p, (size_t)(nb * len * 4));
        sisr_put_le32(p + SISD_MAGIC_LEN + 4, id ? id : 1);
    }
    sisr_put_le32(p + n - 4, sisri_crc32(0, p, n - 4));
}

size_t fuzz_repair_crcs(uint8_t *p, size_t n)
{
    if (n >= SISD_MAGIC_LEN && memcmp(p, SISD_MAGIC, SISD_MAGIC_LEN) == 0) {
        repair_sisd(p, n);
        return 0;
    }
    if (n < SISR_FILE_HEADER_LEN || memcmp(p, SISR_MAGIC, SISR_MAGIC_LEN) != 0) return 0;
    sisr_put_le32(p + 12, sisri_crc32(0, p, 12));
    size_t pos = SISR_FILE_HEADER_LEN, k = 0;
    while (n - pos >= SISR_SECTION_HEADER_LEN) {
        uint8_t *h = p + pos;
        /* a section cut short by the end still gets a good header: the decoder then sees a
         * truncated file, not a corrupt one */
        sisr_put_le32(h + 8, sisri_crc32(0, h, 8));
        size_t end = section_end(p, n, pos);
        if (!end) break;
        uint32_t len = sisr_le32(h + 4);
        if (h[0] == SISR_SEC_DICTIONARY) repair_sisd(h + SISR_SECTION_HEADER_LEN, len);
        sisr_put_le32(h + SISR_SECTION_HEADER_LEN + len, sisri_crc32(0, h + SISR_SECTION_HEADER_LEN, len));
        pos = end;
        k++;
    }
    return k;
}

#ifdef SISR_LIBFUZZER
size_t LLVMFuzzerMutate(uint8_t *data, size_t size, size_t max_size);

/* Section starts of a .sisr file: 16, then the end of each whole section (at most max). */
static size_t boundaries(const uint8_t *p, size_t n, size_t *off, size_t max)
{
    if (n < SISR_FILE_HEADER_LEN || memcmp(p, SISR_MAGIC, SISR_MAGIC_LEN) != 0) return 0;
    size_t k = 0, pos = SISR_FILE_HEADER_LEN;
    while (pos && k < max) {
        off[k++] = pos;
        pos = section_end(p, n, pos);
    }
    return k;
}

/* Mutates the payload of the section at pos alone and rewrites its length, so an insertion
 * or an erasure keeps the sections after it in step (a whole-file mutation that changes the
 * size leaves a stale length, and the rest of the file reads as garbage). */
static size_t mutate_section(uint8_t *data, size_t size, size_t max_size, size_t pos)
{
    size_t len = sisr_le32(data + pos + 4), pl = pos + SISR_SECTION_HEADER_LEN;
    size_t tail = size - pl - len, room = max_size - (size - len);
    uint8_t *save = malloc(tail);
    if (!save || room == 0) {
        free(save);
        return LLVMFuzzerMutate(data, size, max_size);
    }
    memcpy(save, data + pl + len, tail);
    size_t nl = LLVMFuzzerMutate(data + pl, len, room);
    memcpy(data + pl + nl, save, tail);
    free(save);
    sisr_put_le32(data + pos + 4, (uint32_t)nl);
    return size - len + nl;
}

size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned int seed)
{
    size_t off[64];
    size_t k = size <= max_size ? boundaries(data, size, off, 64) : 0;
    /* boundaries() ends with where the walk stopped: k - 1 whole sections before it */
    if (k > 1 && (seed & 1))
        size = mutate_section(data, size, max_size, off[(seed >> 1) % (k - 1)]);
    else
        size = LLVMFuzzerMutate(data, size, max_size);
    /* One mutation in 16 keeps its bad CRCs: the checks themselves stay covered. */
    if ((seed >> 12) % 16 != 0) fuzz_repair_crcs(data, size);
    return size;
}

/* The head of one file up to a section boundary, then the tail of the other from one: an
 * archive's DICTIONARY in front of another file's clip, one clip's blocks after another's
 * CLIP, an index from another archive. */
size_t LLVMFuzzerCustomCrossOver(const uint8_t *d1, size_t s1, const uint8_t *d2, size_t s2,
                                 uint8_t *out, size_t max_out, unsigned int seed)
{
    size_t o1[64], o2[64];
    size_t k1 = boundaries(d1, s1, o1, 64), k2 = boundaries(d2, s2, o2, 64);
    if (!k1 || !k2) return 0;
    uint32_t r = seed * 2654435761u;
    size_t a = o1[r % k1], b = o2[(r >> 16) % k2];
    size_t n = a + (s2 - b);
    if (n > max_out) n = max_out;
    if (a > n) a = n;
    memcpy(out, d1, a);
    memcpy(out + a, d2 + b, n - a);
    fuzz_repair_crcs(out, n);
    return n;
}
#endif

#ifdef CRC_REPAIR_MAIN
#include <stdio.h>

int main(int argc, char **argv)
{
    int bad = 0;
    for (int i = 1; i < argc; i++) {
        FILE *f = fopen(argv[i], "r+b");
        long n = f && fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
        uint8_t *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
        int ok = buf && fseek(f, 0, SEEK_SET) == 0 && fread(buf, 1, (size_t)n, f) == (size_t)n;
        size_t k = ok ? fuzz_repair_crcs(buf, (size_t)n) : 0;
        ok = ok && fseek(f, 0, SEEK_SET) == 0 && fwrite(buf, 1, (size_t)n, f) == (size_t)n;
        if (f && fclose(f) != 0) ok = 0;
        free(buf);
        if (ok) printf("%s: %zu sections\n", argv[i], k);
        else fprintf(stderr, "crc_repair: %s: cannot repair in place\n", argv[i]);
        bad |= !ok;
    }
    return bad;
}
#endif
