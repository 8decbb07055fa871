/*
 * cmd_coordination.c - sisr-analyze coordination: the two measurements of paper section 5.5
 * for one clip: the activation alignment score (coordination.h) over the active joints and
 * the whole action segments, and the average approximation error of the decomposition.
 */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "coordination.h"
#include "sisr.h"

static void help(void)
{
    fputs("Usage: sisr-analyze coordination [OPTION]... FILE.bvh\n"
          "How well the joints of a clip move together: every action segment is decomposed\n"
          "with one activation per joint; the alignment score is the largest, over pairs of\n"
          "active joints, of the standard deviation of the difference of their activation\n"
          "times once its mean is removed (0: perfectly aligned); the approximation error is\n"
          "the RMS residual of the decomposition.  The paper (section 5.5) separates\n"
          "Parkinson's patients from controls with these two numbers.\n\n"
          "  -a, --atoms N          activations per joint and segment for the approximation\n"
          "                         error (default 1; the alignment uses the strongest)\n"
          AN_COMMON_HELP
          "  -h, --help             display this help and exit\n", stdout);
}

int cmd_coordination(int argc, char **argv)
{
    static const struct option lo[] = {{"atoms", 1, 0, 'a'}, {"help", 0, 0, 'h'}, AN_COMMON_LONGOPTS, {0, 0, 0, 0}};
    an_common cm;
    an_common_init(&cm);
    int opt;
    long v;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "a:D:h", lo, NULL)) != -1) {
        int r = an_common_option(&cm, "coordination", opt, optarg);
        if (r < 0) return 1;
        if (r) continue;
        switch (opt) {
        case 'a':
            if (an_parse_int(optarg, 1, 64, &v))
                return an_usage_error("coordination", "--atoms: expected 1 to 64, not '%s'", optarg);
            cm.p.atoms = (int)v;
            break;
        case 'h': help(); return 0;
        default: return an_usage_error("coordination", "bad option");
        }
    }
    if (argc - optind != 1) return an_usage_error("coordination", "expected one BVH file");
    if (an_common_ready(&cm) != 0) return 1;
    an_clipset set = {0};
    an_decomp dc = {0};
    double *times = NULL;
    unsigned char *use = NULL;
    int ret = 1;
    if (an_load(&set, argv + optind, 1) != 0) goto done;
    if (set.n != 1) {
        an_error("%s: expected one clip, found %zu", argv[optind], set.n);
        goto done;
    }
    const an_clip *c = &set.v[0];
    if (an_decompose_clip(&cm, c, &dc) != 0) goto done;
    int nw, first = an_whole_segments(&dc, &nw);
    times = malloc(((size_t)dc.njoints * (size_t)nw + 1) * sizeof *times);
    use = malloc((size_t)dc.njoints + 1);
    if (!times || !use) {
        an_error("out of memory");
        goto done;
    }
    int nactive = 0;
    for (int j = 0; j < dc.njoints; j++) {
        use[j] = (unsigned char)dc.joints[j].active;
        nactive += use[j];
        for (int s = 0; s < nw; s++) times[(size_t)j * nw + s] = dc.segs[first + s].time[j] * c->h.frame_time;
    }
    int ja = -1, jb = -1;
    double score = an_alignment_score(times, dc.njoints, nw, use, &ja, &jb);
    double rms, rel;
    an_fit_error(&dc, &rms, &rel);
    printf("%s: %zu frames, %d segments (%d whole), %d of %d joints active\n", c->name, c->n, dc.nsegs,
           dc.nsegs >= 3 ? nw : 0, nactive, dc.njoints);
    if (score < 0)
        printf("alignment score: n/a (fewer than 2 segments in which two active joints have an activation)\n");
    else
        printf("alignment score: %.4f s (%.2f frames), worst pair %s / %s\n", score, score / c->h.frame_time,
               c->h.nodes[dc.joints[ja].node].name, c->h.nodes[dc.joints[jb].node].name);
    printf("approximation error: %.3f deg RMS, residual energy %.1f %% of the signal "
           "(%d activation%s per joint and segment, %d samples per segment)\n",
           rms, 100.0 * rel, cm.p.atoms, cm.p.atoms == 1 ? "" : "s", cm.p.M);
    ret = fflush(stdout) == 0 && !ferror(stdout) ? 0 : 1;
    if (ret) an_error("standard output: write error");
done:
    free(times);
    free(use);
    an_decomp_free(&dc);
    an_clipset_free(&set);
    an_common_free(&cm);
    return ret;
}
