/*
 * cmd_fk_error.c - sisr-analyze fk-error: where the world-space error of a decoded clip goes.
 *
 * The original and the decoded clip (a BVH file, or a .sisr file decoded here) are run through
 * the forward kinematics of SPEC.md 10.1 (sisr_skeleton_positions: what sisrz --max-fk-error
 * bounds); per node (joint or End Site) and frame, the distance between the two positions.
 * The report: the nodes by their largest distance, a summary against the bound (--bound, or
 * the one the .sisr file was made with), and with -o an SVG of the figure at the worst frame
 * coloured by the error and of the error over time (fk_svg.h).
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "fk_svg.h"
#include "sisr.h"

#define DEFAULT_TOP 15

static void help(void)
{
    fputs("Usage: sisr-analyze fk-error [OPTION]... ORIG.bvh DECODED\n"
          "Where the world-space error of a decoded clip goes: every joint and End Site of\n"
          "every frame is placed by forward kinematics (SPEC.md 10.1, what sisrz\n"
          "--max-fk-error bounds) in the original and in DECODED (a decoded .bvh file, or a\n"
          ".sisr file of one clip, decoded here), and their distance is taken.  Prints the\n"
          "nodes by their largest error (End Sites as PARENT/End; frames count from 0, as\n"
          "unsisrz --frames does) and a summary line: the largest error, where and when, the\n"
          "mean, and whether the bound holds.  Distances are in the file's units, and in cm\n"
          "by the unit sisrz takes (the .sisr file's, else guessed from the skeleton).\n"
          "The exit status is 0 also when the bound is exceeded (the report says EXCEEDED).\n\n"
          "  -b, --bound D          the bound to check, in file units (default: the\n"
          "                         --max-fk-error a .sisr DECODED was made with, else none)\n"
          "  -o, --output FILE.svg  also draw it: the figure at the worst frame, its bones\n"
          "                         coloured by their largest error, and the largest error per\n"
          "                         frame against the bound\n"
          "  -n, --top N            rows in the table (default 15; 0: every node)\n"
          "  -h, --help             display this help and exit\n", stdout);
}

/* A clip and what is known of its bound. */
typedef struct {
    sisr_motion m;
    int from_sisr;
    double fk_bound;    /* the .sisr file's --max-fk-error (0: none) */
    double cm_per_unit; /* the .sisr file's unit with a world-space bound (0: none) */
} clip;

/* Reads path: BVH text, or (allow_sisr) a .sisr file, told apart by the first byte (a .sisr
 * file begins with 0x89, which no BVH text does).  0, or -1 with the message printed. */
static int read_clip(const char *path, int allow_sisr, clip *c)
{
    memset(c, 0, sizeof *c);
    FILE *f = fopen(path, "rb");
    if (!f) {
        an_error("%s: %s", path, strerror(errno));
        return -1;
    }
    int first = getc(f);
    if (first != EOF) ungetc(first, f);
    int rc, ret = 0;
    if (first != 0x89) {
        char err[1024] = "";
        rc = sisr_motion_read(f, path, &c->m, err, sizeof err);
        if (rc != SISR_OK) {
            an_error("%s", err[0] ? err : sisr_error_name(rc));
            ret = -1;
        }
        fclose(f);
        return ret;
    }
    if (!allow_sisr) {
        an_error("%s: a .sisr file; the original must be a BVH file", path);
        fclose(f);
        return -1;
    }
    sisr_dctx *dctx = sisr_dctx_create();
    if (!dctx) {
        an_error("%s: out of memory", path);
        fclose(f);
        return -1;
    }
    sisr_info info;
    rc = sisr_get_info(dctx, f, &info);
    if (rc == SISR_OK) {
        c->fk_bound = info.max_fk_error;
        c->cm_per_unit = info.max_fk_error > 0 ? info.cm_per_unit : 0.0;
        if (fseek(f, 0, SEEK_SET) != 0) {
            an_error("%s: cannot seek back to decode it: %s", path, strerror(errno));
            ret = -1;
        } else {
            rc = sisr_decompress_motion(dctx, f, &c->m);
        }
    }
    if (ret == 0 && rc != SISR_OK) {
        /* an archive of several clips: say how to get one */
        sisr_archive *ar = NULL;
        size_t nclips = 0;
        if (fseek(f, 0, SEEK_SET) == 0 && sisr_archive_open(dctx, f, &ar) == SISR_OK) nclips = sisr_archive_clips(ar);
        sisr_archive_close(ar);
        if (nclips > 1) {
            an_error("%s: an archive of %zu clips; extract the one to compare (unsisrz --clip NAME -c %s > "
                     "CLIP.bvh) and give that", path, nclips, path);
        } else {
            const char *msg = sisr_dctx_message(dctx);
            an_error("%s: %s", path, msg && *msg ? msg : sisr_error_name(rc));
        }
        ret = -1;
    }
    c->from_sisr = 1;
    sisr_dctx_free(dctx);
    fclose(f);
    return ret;
}

/* The same skeleton (names, hierarchy, channels; the OFFSETs may differ, they count in the
 * error) and the same frames; else the message, -1. */
static int same_shape(const char *na, const sisr_motion *a, const char *nb, const sisr_motion *b)
{
    const sisr_skeleton *s = &a->skel, *t = &b->skel;
    if (a->frames != b->frames) {
        an_error("%s and %s differ in frames (%llu vs %llu)", na, nb, (unsigned long long)a->frames,
                 (unsigned long long)b->frames);
        return -1;
    }
    if (s->nnodes != t->nnodes) {
        an_error("%s and %s differ in skeleton: %d vs %d nodes (joints and End Sites)", na, nb, s->nnodes,
                 t->nnodes);
        return -1;
    }
    if (s->nchannels != t->nchannels) {
        an_error("%s and %s differ in channels (%d vs %d)", na, nb, s->nchannels, t->nchannels);
        return -1;
    }
    for (int k = 0; k < s->nnodes; k++) {
        const sisr_joint *p = &s->nodes[k], *q = &t->nodes[k];
        if (p->parent != q->parent || p->is_end_site != q->is_end_site || strcmp(p->name, q->name) != 0) {
            an_error("%s and %s differ in skeleton: node %d is %s '%s' vs %s '%s'", na, nb, k,
                     p->is_end_site ? "End Site" : "joint", p->name, q->is_end_site ? "End Site" : "joint",
                     q->name);
            return -1;
        }
        if (p->nch != q->nch || memcmp(p->ch, q->ch, (size_t)p->nch) != 0) {
            an_error("%s and %s differ in the channels of node %d '%s'", na, nb, k, p->name);
            return -1;
        }
    }
    return 0;
}

/* "Hips", or "Head/End" for an End Site (the name written after "End Site" is rarely used). */
static char *node_name(const sisr_skeleton *s, int k)
{
    const sisr_joint *j = &s->nodes[k];
    const char *base = j->is_end_site && j->parent >= 0 ? s->nodes[j->parent].name : j->name;
    if (!base || !*base) base = "(unnamed)";
    size_t n = strlen(base) + 5;
    char *r = malloc(n);
    if (r) snprintf(r, n, "%s%s", base, j->is_end_site ? "/End" : "");
    return r;
}

/* "0.4123 units = 0.4123 cm" */
static void both_units(char *buf, size_t size, double v, double cm)
{
    snprintf(buf, size, "%s units = %s cm", fk_fmt(v, 4).s, fk_fmt(v * cm, 4).s);
}

int cmd_fk_error(int argc, char **argv)
{
    static const struct option lo[] = {{"bound", 1, 0, 'b'}, {"output", 1, 0, 'o'}, {"top", 1, 0, 'n'},
                                       {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
    const char *svg_path = NULL;
    double bound = 0;
    int have_bound = 0;
    long top = DEFAULT_TOP;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "b:o:n:h", lo, NULL)) != -1) {
        switch (opt) {
        case 'b':
            if (an_parse_double(optarg, 0, INFINITY, &bound) || !(bound > 0))
                return an_usage_error("fk-error", "--bound: expected a distance in file units above 0, not '%s'",
                                      optarg);
            have_bound = 1;
            break;
        case 'o':
            if (strcmp(optarg, "-") == 0)
                return an_usage_error("fk-error", "-o: the table is on standard output; name a file");
            svg_path = optarg;
            break;
        case 'n':
            if (an_parse_int(optarg, 0, 1000000, &top))
                return an_usage_error("fk-error", "--top: expected a whole number from 0, not '%s'", optarg);
            break;
        case 'h': help(); return 0;
        default: return an_usage_error("fk-error", "bad option");
        }
    }
    if (argc - optind != 2) return an_usage_error("fk-error", "expected two files: ORIG.bvh DECODED");
    const char *na = argv[optind], *nb = argv[optind + 1];

    clip a, b;
    int ret = 1;
    double *pa = NULL, *pb = NULL, *scratch = NULL, *node_max = NULL, *frame_max = NULL;
    size_t *node_frame = NULL;
    int *order = NULL, *parent = NULL;
    char **names = NULL;
    int n = 0;
    memset(&b, 0, sizeof b);
    if (read_clip(na, 0, &a) != 0) goto done;
    if (read_clip(nb, 1, &b) != 0) goto done;
    if (same_shape(na, &a.m, nb, &b.m) != 0) goto done;
    const sisr_skeleton *s = &a.m.skel;
    n = s->nnodes;
    size_t frames = (size_t)a.m.frames, C = (size_t)s->nchannels;
    if (frames == 0 || n == 0) {
        an_error("%s: %s: nothing to compare", na, frames == 0 ? "no frames" : "no joints");
        goto done;
    }
    size_t nn = (size_t)n;
    pa = malloc(3 * nn * sizeof *pa);
    pb = malloc(3 * nn * sizeof *pb);
    scratch = malloc(9 * nn * sizeof *scratch);
    node_max = calloc(nn, sizeof *node_max);
    node_frame = calloc(nn, sizeof *node_frame);
    frame_max = malloc(frames * sizeof *frame_max);
    order = malloc(nn * sizeof *order);
    parent = malloc(nn * sizeof *parent);
    names = calloc(nn, sizeof *names);
    if (!pa || !pb || !scratch || !node_max || !node_frame || !frame_max || !order || !parent || !names) {
        an_error("out of memory");
        goto done;
    }
    for (int k = 0; k < n; k++) {
        parent[k] = s->nodes[k].parent;
        if (!(names[k] = node_name(s, k))) {
            an_error("out of memory");
            goto done;
        }
    }

    /* the distances: per node its largest (the first frame that has it), per frame the largest */
    double sum = 0;
    for (size_t f = 0; f < frames; f++) {
        sisr_skeleton_positions(s, a.m.values + f * C, pa, scratch);
        sisr_skeleton_positions(&b.m.skel, b.m.values + f * C, pb, scratch);
        double fm = 0;
        for (int k = 0; k < n; k++) {
            double dx = pa[3 * k] - pb[3 * k], dy = pa[3 * k + 1] - pb[3 * k + 1], dz = pa[3 * k + 2] - pb[3 * k + 2];
            double e = sqrt(dx * dx + dy * dy + dz * dz);
            sum += e;
            if (e > fm) fm = e;
            if (e > node_max[k]) {
                node_max[k] = e;
                node_frame[k] = f;
            }
        }
        frame_max[f] = fm;
    }
    double mean = sum / ((double)frames * (double)n);
    /* the nodes by their largest error, then in file order */
    for (int k = 0; k < n; k++) order[k] = k;
    for (int i = 1; i < n; i++) {
        int v = order[i], j = i;
        while (j > 0 && node_max[order[j - 1]] < node_max[v]) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = v;
    }
    int worst = order[0];
    size_t worst_frame = node_frame[worst];
    double emax = node_max[worst];

    /* the bound and the unit */
    const char *bound_from = NULL;
    if (have_bound)
        bound_from = "--bound";
    else if (b.fk_bound > 0) {
        bound = b.fk_bound;
        bound_from = "the --max-fk-error DECODED was made with";
    }
    double cm = b.cm_per_unit > 0 ? b.cm_per_unit : sisr_skeleton_cm_per_unit(s);
    const char *cm_from = b.cm_per_unit > 0 ? "as the .sisr file records it" : "guessed from the skeleton";
    if (!(cm > 0) || !isfinite(cm)) {
        cm = 1.0;
        cm_from = "unknown: taken as 1";
    }

    /* the report */
    char u1[96], u2[96], u3[96], summary[600];
    printf("%s vs %s: %zu frames, %d joints and %d End Sites; %s cm per file unit (%s)\n", na, nb, frames,
           s->njoints, n - s->njoints, fk_fmt(cm, 4).s, cm_from);
    if (bound > 0) {
        both_units(u1, sizeof u1, bound, cm);
        printf("bound: %s (%s)\n", u1, bound_from);
    } else {
        printf("bound: none (give one with --bound)\n");
    }
    int shown = top == 0 || top > n ? n : (int)top;
    int wname = 4;
    for (int i = 0; i < shown; i++) {
        int l = (int)strlen(names[order[i]]);
        if (l > wname) wname = l;
    }
    printf("  %-*s %13s %10s %8s\n", wname, "node", "max (units)", "max (cm)", "frame");
    for (int i = 0; i < shown; i++) {
        int k = order[i];
        printf("  %-*s %13s %10s %8zu\n", wname, names[k], fk_fmt(node_max[k], 4).s, fk_fmt(node_max[k] * cm, 4).s,
               node_frame[k]);
    }
    if (shown < n) printf("  ... %d more (at most %s units)\n", n - shown, fk_fmt(node_max[order[shown]], 4).s);
    both_units(u1, sizeof u1, emax, cm);
    both_units(u2, sizeof u2, mean, cm);
    int len = snprintf(summary, sizeof summary, "max %s at %s frame %zu; mean %s; ", u1, names[worst], worst_frame,
                       u2);
    if (len < 0 || (size_t)len >= sizeof summary) len = (int)sizeof summary - 1;
    if (bound > 0) {
        both_units(u3, sizeof u3, bound, cm);
        if (emax <= bound) {
            snprintf(summary + len, sizeof summary - (size_t)len, "bound %s: holds", u3);
        } else {
            size_t fo = 0;
            int no = 0;
            for (size_t f = 0; f < frames; f++) fo += frame_max[f] > bound;
            for (int k = 0; k < n; k++) no += node_max[k] > bound;
            snprintf(summary + len, sizeof summary - (size_t)len,
                     "bound %s: EXCEEDED (in %zu of %zu frames, at %d of %d nodes)", u3, fo, frames, no, n);
        }
    } else {
        snprintf(summary + len, sizeof summary - (size_t)len, "no bound");
    }
    printf("%s\n", summary);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        an_error("standard output: write error");
        goto done;
    }

    if (svg_path) {
        sisr_skeleton_positions(s, a.m.values + worst_frame * C, pa, scratch);
        char title[1024];
        snprintf(title, sizeof title, "fk-error: %s vs %s (%zu frames, %d nodes)", na, nb, frames, n);
        fk_svg_data d = {title, summary, n, parent, (const char *const *)names, pa, node_max,
                         worst, worst_frame, frame_max, frames, bound};
        an_out o;
        if (an_out_open(&o, svg_path) != 0) goto done;
        if (fk_svg_write(o.f, &d) != 0) {
            an_error("%s: write error", svg_path);
            an_out_abandon(&o);
            goto done;
        }
        if (an_out_close(&o) != 0) goto done;
    }
    ret = 0;
done:
    for (int k = 0; names && k < n; k++) free(names[k]);
    free(names);
    free(parent);
    free(order);
    free(frame_max);
    free(node_frame);
    free(node_max);
    free(scratch);
    free(pb);
    free(pa);
    sisr_motion_free(&a.m);
    sisr_motion_free(&b.m);
    return ret;
}
