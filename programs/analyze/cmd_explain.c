/*
 * cmd_explain.c - sisr-analyze explain [-o DIR] [-D FILE] [--block-frames N] [-v|-q] FILE...:
 * the dictionary and each clip's segments and activations as CSV and SVG (explain.c).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "explain.h"
#include "msg.h"

static void help(FILE *out)
{
    fputs("Usage: sisr-analyze explain -o DIR [OPTION]... FILE.bvh...\n"
          "The sparse model as the codec sees it: DIR/dictionary.csv and .svg (the bases),\n"
          "and for each FILE its action segments, activations (CSV) and a plot of its most\n"
          "active joints with the model's reconstruction (SVG).\n\n"
          "  -o, --output DIR       the folder to write into (made if missing)\n"
          "  -D, --dictionary FILE  the .sisd dictionary (default: the built-in one)\n"
          "      --block-frames N   frames per block, as sisrz's (default 4096)\n"
          "  -v, --verbose          a line per block\n"
          "  -q, --quiet            no summary line per clip\n", out);
}

/* The whole -D file (at most 64 MiB); NULL after printing an error. */
static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        an_error("%s: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    unsigned char *b = malloc(cap);
    while (b) {
        n += fread(b + n, 1, cap - n, f);
        if (n < cap || cap >= (64u << 20)) break;
        unsigned char *nb = realloc(b, cap *= 2);
        if (!nb) free(b);
        b = nb;
    }
    int bad = ferror(f);
    fclose(f);
    if (!b || bad) {
        an_error("%s: %s", path, b ? "read error" : strerror(ENOMEM));
        free(b);
        return NULL;
    }
    *len = n;
    return b;
}

int cmd_explain(int argc, char **argv)
{
    enum { OPT_BLOCK = 1000 };
    static const struct option lo[] = {{"output", 1, 0, 'o'}, {"dictionary", 1, 0, 'D'},
                                       {"block-frames", 1, 0, OPT_BLOCK}, {"verbose", 0, 0, 'v'},
                                       {"quiet", 0, 0, 'q'}, {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
    explain_options o;
    memset(&o, 0, sizeof o);
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:D:vqh", lo, NULL)) != -1) {
        switch (c) {
        case 'o': o.dir = optarg; break;
        case 'D': o.dict_path = optarg; break;
        case OPT_BLOCK: {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || v < 1 || v > 65536)
                return an_usage_error("explain", "invalid value for --block-frames: '%s'", optarg);
            o.block_frames = (int)v;
            break;
        }
        case 'v': o.verbose = 1; o.quiet = 0; break;
        case 'q': o.quiet = 1; o.verbose = 0; break;
        case 'h': help(stdout); return 0;
        default: return an_usage_error("explain", "unknown option");
        }
    }
    if (!o.dir || !*o.dir) return an_usage_error("explain", "-o DIR is needed");
    if (optind >= argc) return an_usage_error("explain", "no BVH files");
    unsigned char *dict = NULL;
    if (o.dict_path && !(dict = read_all(o.dict_path, &o.dict_len))) return 1;
    o.dict_data = dict;
    msg_set_quiet(o.quiet);
    for (int i = optind; i < argc; i++) explain_one(&o, argv[i]);
    free(dict);
    return msg_status();
}
