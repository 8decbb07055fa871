/*
 * cmd_features.c - sisr-analyze features: every segment of every clip decomposed with one
 * activation per joint (decompose.h), its activation magnitudes written as one CSV row.
 */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "csvout.h"
#include "sisr.h"

static void help(void)
{
    fputs("Usage: sisr-analyze features [OPTION]... SOURCE...\n"
          "One row per action segment: clip, segment number, first frame, end frame (exclusive),\n"
          "whether it is a whole instance (1) or cut by the clip's start or end (0), then the\n"
          "magnitude of each rotation channel's activation (column JOINT.Xrot; with\n"
          "--per-basis the weight of each basis, JOINT.Xrot/bN).  A SOURCE is a BVH file, a directory\n"
          "or a .sisr archive.  All clips must have the same skeleton (the same joints and\n"
          "rotation channels): features of different skeletons are not comparable.\n\n"
          "  -o, --output FILE      write the CSV to FILE instead of standard output\n"
          AN_COMMON_HELP
          "  -h, --help             display this help and exit\n", stdout);
}

static int write_header(FILE *f, const an_clip *c, const an_decomp *dc)
{
    csv_string(f, "clip");
    fputs(",segment,start,end,whole", f);
    for (int j = 0; j < dc->njoints; j++) {
        const sisr_joint *nd = &c->h.nodes[dc->joints[j].node];
        for (int k = 0; k < nd->nch; k++) {
            if (!SISR_IS_ROT(nd->ch[k])) continue;
            for (int b = 0; b < dc->fpc; b++) {
                char col[600];
                if (dc->fpc == 1)
                    snprintf(col, sizeof col, "%s.%crot", nd->name, 'X' + (nd->ch[k] - SISR_XROT));
                else
                    snprintf(col, sizeof col, "%s.%crot/b%d", nd->name, 'X' + (nd->ch[k] - SISR_XROT), b);
                fputc(',', f);
                csv_string(f, col);
            }
        }
    }
    return fputc('\n', f) == EOF ? -1 : 0;
}

int cmd_features(int argc, char **argv)
{
    static const struct option lo[] = {{"output", 1, 0, 'o'}, {"help", 0, 0, 'h'}, AN_COMMON_LONGOPTS, {0, 0, 0, 0}};
    an_common cm;
    an_common_init(&cm);
    const char *out_path = NULL;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:D:h", lo, NULL)) != -1) {
        int r = an_common_option(&cm, "features", opt, optarg);
        if (r < 0) return 1;
        if (r) continue;
        switch (opt) {
        case 'o': out_path = optarg; break;
        case 'h': help(); return 0;
        default: return an_usage_error("features", "bad option");
        }
    }
    if (optind >= argc) return an_usage_error("features", "expected at least one SOURCE");
    if (an_common_ready(&cm) != 0) return 1;
    an_clipset set = {0};
    int ret = 1;
    char *key0 = NULL;
    an_out o;
    int out_open = 0;
    if (an_load(&set, argv + optind, argc - optind) != 0) goto done;
    for (size_t i = 0; i < set.n; i++) {
        char *key = an_skeleton_key(&set.v[i].h);
        if (!key) {
            an_error("out of memory");
            goto done;
        }
        if (!key0) {
            key0 = key;
        } else {
            int same = strcmp(key, key0) == 0;
            free(key);
            if (!same) {
                an_error("%s: its skeleton differs from %s's: features of different skeletons are "
                         "not comparable (run features once per skeleton)", set.v[i].name, set.v[0].name);
                goto done;
            }
        }
    }
    if (an_out_open(&o, out_path) != 0) goto done;
    out_open = 1;
    for (size_t i = 0; i < set.n; i++) {
        an_decomp dc;
        if (an_decompose_clip(&cm, &set.v[i], &dc) != 0) goto done;
        if (i == 0) write_header(o.f, &set.v[i], &dc);
        int D = an_feature_len(&dc), first, nwhole;
        first = an_whole_segments(&dc, &nwhole);
        for (int s = 0; s < dc.nsegs; s++) {
            csv_string(o.f, set.v[i].name);
            fprintf(o.f, ",%d,%d,%d,%d", s + 1, dc.segs[s].start, dc.segs[s].end,
                    dc.nsegs >= 3 && s >= first && s < first + nwhole);
            for (int k = 0; k < D; k++) {
                fputc(',', o.f);
                csv_double(o.f, dc.segs[s].w[k]);
            }
            fputc('\n', o.f);
        }
        an_decomp_free(&dc);
    }
    out_open = 0;
    ret = an_out_close(&o) == 0 ? 0 : 1;
done:
    if (out_open) an_out_abandon(&o);
    free(key0);
    an_clipset_free(&set);
    an_common_free(&cm);
    return ret;
}
