/*
 * suffix.c - output names (see suffix.h).
 */
#include "suffix.h"

#include <stdlib.h>
#include <string.h>

#define BVH_SUFFIX ".bvh"

static int lower(int c) { return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c; }

int has_suffix(const char *name, const char *suffix)
{
    size_t n = strlen(name), s = strlen(suffix), i;
    const char *base = strrchr(name, '/');

    base = base ? base + 1 : name;
    if (s == 0 || n <= s || (size_t)(name + n - base) <= s)
        return 0;
    for (i = 0; i < s; i++)
        if (lower((unsigned char)name[n - s + i]) != lower((unsigned char)suffix[i]))
            return 0;
    return 1;
}

static char *concat(const char *a, size_t alen, const char *b)
{
    size_t blen = strlen(b);
    char *r = malloc(alen + blen + 1);

    if (!r)
        return NULL;
    memcpy(r, a, alen);
    memcpy(r + alen, b, blen + 1);
    return r;
}

char *compressed_name(const char *name, const char *suffix)
{
    size_t n = strlen(name);

    if (has_suffix(name, BVH_SUFFIX))
        n -= strlen(BVH_SUFFIX);
    return concat(name, n, suffix);
}

char *decompressed_name(const char *name, const char *suffix)
{
    if (!has_suffix(name, suffix))
        return NULL;
    return concat(name, strlen(name) - strlen(suffix), BVH_SUFFIX);
}
