/*
 * bvhcmp.c - compare the motion data of two BVH files, independently of libsisr.
 *
 * Usage: bvhcmp [--max-rot E] [--max-pos P] [--max-fk D] [--same-skeleton] ORIG.bvh DECODED.bvh
 *
 * The tests and `make demo` use it to check what unsisrz writes, so it deliberately shares no
 * code with the library: its own small parser reads the CHANNELS lines of the HIERARCHY (to
 * know which values are rotations and which are positions), skips to MOTION, Frames: and
 * Frame Time:, then reads every remaining number with strtod.
 *
 * Prints one line
 *   frames=N channels=C max_rot=.. mean_rot=.. max_pos=.. mean_pos=.. worst=F:K max_rot_wrapped=..
 * Errors are plain absolute differences |a - b| (the decoder restores the original angle
 * range); max_rot_wrapped = max of min_k |a - b + 360k| is for information only.
 *
 * With --max-fk D (or always, printed as max_fk=), the world position of every joint and End
 * Site in every frame by forward kinematics of ORIG's hierarchy: a node's local transform is
 * a translation, its OFFSET with each position channel replacing its axis's component, then
 * the rotations of its rotation channels in the order they are listed (intrinsic, degrees),
 * composed from the root down; max_fk is the largest distance between the two files' points,
 * worst_fk=frame:node.  The rotation code is this file's own (a 3x3 matrix per node).  worst is the
 * frame:channel (both from 0) of the largest rotation error (position error if the clip has no
 * rotation channels).
 *
 * Exit status: 0 files agree within the bounds; 1 the frame or channel counts (or channel
 * kinds) differ, a bound is exceeded (each offending sample is reported, the first 10 in
 * full), DECODED's Frames: line is wrong, or with --same-skeleton the text before the MOTION
 * line differs (a leading UTF-8 BOM aside); 2 usage or parse error.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_REPORTS 10

typedef struct {
    const char *path;
    char *buf;           /* whole file, NUL-terminated */
    size_t len;
    size_t text_off;     /* first byte after a UTF-8 BOM */
    size_t motion_line;  /* offset of the start of the line holding MOTION */
    int nch;
    unsigned char *is_rot; /* per channel: 1 rotation, 0 position */
    char **label;          /* per channel: "Joint.Xrotation" */
    long long frames_declared; /* -1 when unparseable */
    /* the hierarchy, for --max-fk: nodes (ROOT, JOINT, End Site) in file order */
    int nnodes;
    int *parent;           /* -1 for a root */
    double (*offset)[3];
    int *first_ch, *nchan; /* channels of the node: [first_ch, first_ch + nchan) */
    unsigned char *axis;   /* per channel: 0 X, 1 Y, 2 Z */
    double *v;
    size_t nv;
    size_t frames;
} bvh_file;

static void die_oom(void)
{
    fprintf(stderr, "bvhcmp: out of memory\n");
    exit(2);
}

static void *xrealloc(void *p, size_t n)
{
    void *q = realloc(p, n ? n : 1);
    if (q == NULL)
        die_oom();
    return q;
}

static unsigned line_of(const bvh_file *f, const char *p)
{
    unsigned line = 1;
    for (const char *q = f->buf; q < p; q++)
        line += (*q == '\n');
    return line;
}

static int parse_error(const bvh_file *f, const char *at, const char *what)
{
    fprintf(stderr, "bvhcmp: %s:%u: %s\n", f->path, line_of(f, at), what);
    return -1;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

/* Next whitespace-separated token: sets *tok, returns its length (0 at the end). */
static size_t next_token(const char **p, const char **tok)
{
    const char *s = *p;
    while (*s != '\0' && is_space(*s))
        s++;
    const char *e = s;
    while (*e != '\0' && !is_space(*e))
        e++;
    *tok = s;
    *p = e;
    return (size_t)(e - s);
}

static int tok_is(const char *tok, size_t n, const char *word)
{
    size_t wn = strlen(word);
    if (n != wn)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char a = tok[i], b = word[i];
        if (a >= 'A' && a <= 'Z')
            a = (char)(a - 'A' + 'a');
        if (b >= 'A' && b <= 'Z')
            b = (char)(b - 'A' + 'a');
        if (a != b)
            return 0;
    }
    return 1;
}

/* Case-insensitive "does tok[0..n) start with prefix". */
static int tok_starts(const char *tok, size_t n, const char *prefix)
{
    size_t pn = strlen(prefix);
    return n >= pn && tok_is(tok, pn, prefix);
}

static int tok_ends(const char *tok, size_t n, const char *suffix)
{
    size_t sn = strlen(suffix);
    return n >= sn && tok_is(tok + n - sn, sn, suffix);
}

static int read_file(bvh_file *f)
{
    FILE *fp = fopen(f->path, "rb");
    if (fp == NULL) {
        fprintf(stderr, "bvhcmp: %s: %s\n", f->path, strerror(errno));
        return -1;
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = xrealloc(NULL, cap);
    for (;;) {
        if (cap - len < 2) {
            if (cap > ((size_t)-1) / 2)
                die_oom();
            cap *= 2;
            buf = xrealloc(buf, cap);
        }
        size_t got = fread(buf + len, 1, cap - len - 1, fp);
        len += got;
        if (got == 0)
            break;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (bad) {
        fprintf(stderr, "bvhcmp: %s: read error\n", f->path);
        free(buf);
        return -1;
    }
    buf[len] = '\0';
    if (memchr(buf, '\0', len) != NULL) {
        fprintf(stderr, "bvhcmp: %s: contains a NUL byte: not a BVH file\n", f->path);
        free(buf);
        return -1;
    }
    f->buf = buf;
    f->len = len;
    return 0;
}

/* The rest of the line after p, trimmed, without a trailing "{": a joint name. */
static char *rest_of_line(const char **p)
{
    const char *s = *p;
    while (*s == ' ' || *s == '\t')
        s++;
    const char *e = s;
    while (*e != '\0' && *e != '\n' && *e != '\r')
        e++;
    *p = e;
    while (e > s && is_space(e[-1]))
        e--;
    if (e > s && e[-1] == '{') {
        e--;
        while (e > s && is_space(e[-1]))
            e--;
    }
    size_t n = (size_t)(e - s);
    char *name = xrealloc(NULL, n + 1);
    memcpy(name, s, n);
    name[n] = '\0';
    return name;
}

static int parse_number_token(const bvh_file *f, const char **p, double *out, const char *what)
{
    const char *tok;
    size_t n = next_token(p, &tok);
    if (n == 0)
        return parse_error(f, tok, what);
    char *end;
    *out = strtod(tok, &end);
    if (end != tok + n)
        return parse_error(f, tok, what);
    return 0;
}

static int parse_bvh(bvh_file *f)
{
    const char *p = f->buf, *tok;
    size_t n;
    char *joint = NULL;
    int cap = 0, ncap = 0, depth = 0, pending = -1;
    int stack[1024];

    if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
        p += 3;
    f->text_off = (size_t)(p - f->buf);

    n = next_token(&p, &tok);
    if (!tok_is(tok, n, "HIERARCHY"))
        return parse_error(f, tok, "expected HIERARCHY");
    for (;;) {
        n = next_token(&p, &tok);
        if (n == 0) {
            free(joint);
            return parse_error(f, tok, "no MOTION section");
        }
        if (tok_is(tok, n, "ROOT") || tok_is(tok, n, "JOINT") || tok_is(tok, n, "End")) {
            free(joint);
            joint = rest_of_line(&p);
            if (f->nnodes == ncap) {
                ncap = ncap ? 2 * ncap : 64;
                f->parent = xrealloc(f->parent, (size_t)ncap * sizeof *f->parent);
                f->offset = xrealloc(f->offset, (size_t)ncap * sizeof *f->offset);
                f->first_ch = xrealloc(f->first_ch, (size_t)ncap * sizeof *f->first_ch);
                f->nchan = xrealloc(f->nchan, (size_t)ncap * sizeof *f->nchan);
            }
            pending = f->nnodes++;
            f->parent[pending] = depth > 0 ? stack[depth - 1] : -1;
            f->offset[pending][0] = f->offset[pending][1] = f->offset[pending][2] = 0;
            f->first_ch[pending] = f->nch;
            f->nchan[pending] = 0;
        } else if (tok_is(tok, n, "OFFSET")) {
            double d;
            for (int i = 0; i < 3; i++) {
                if (parse_number_token(f, &p, &d, "bad OFFSET value") != 0) {
                    free(joint);
                    return -1;
                }
                if (depth > 0)
                    f->offset[stack[depth - 1]][i] = d;
            }
        } else if (tok_is(tok, n, "CHANNELS")) {
            double d;
            if (parse_number_token(f, &p, &d, "bad CHANNELS count") != 0) {
                free(joint);
                return -1;
            }
            if (d < 0 || d > 64 || d != floor(d)) {
                free(joint);
                return parse_error(f, tok, "bad CHANNELS count");
            }
            for (int i = 0; i < (int)d; i++) {
                n = next_token(&p, &tok);
                int rot = tok_ends(tok, n, "rotation");
                if (!rot && !tok_ends(tok, n, "position")) {
                    free(joint);
                    return parse_error(f, tok, "bad channel name");
                }
                if (f->nch == cap) {
                    cap = cap ? 2 * cap : 64;
                    f->is_rot = xrealloc(f->is_rot, (size_t)cap);
                    f->axis = xrealloc(f->axis, (size_t)cap);
                    f->label = xrealloc(f->label, (size_t)cap * sizeof *f->label);
                }
                f->axis[f->nch] = (unsigned char)(n > 0 ? (tok[0] | 0x20) - 'x' : 0);
                if (f->axis[f->nch] > 2)
                    return parse_error(f, tok, "bad channel name");
                if (depth > 0)
                    f->nchan[stack[depth - 1]]++;
                const char *jn = joint ? joint : "?";
                size_t ln = strlen(jn) + 1 + n + 1;
                char *label = xrealloc(NULL, ln);
                snprintf(label, ln, "%s.%.*s", jn, (int)n, tok);
                f->is_rot[f->nch] = (unsigned char)rot;
                f->label[f->nch] = label;
                f->nch++;
            }
        } else if (tok_is(tok, n, "{")) {
            if (pending < 0 || depth >= 1024)
                return parse_error(f, tok, "unexpected {");
            stack[depth++] = pending;
            pending = -1;
        } else if (tok_is(tok, n, "}")) {
            if (depth == 0)
                return parse_error(f, tok, "unexpected }");
            depth--;
        } else if (tok_is(tok, n, "MOTION")) {
            const char *ls = tok;
            while (ls > f->buf + f->text_off && ls[-1] != '\n' && ls[-1] != '\r')
                ls--;
            f->motion_line = (size_t)(ls - f->buf);
            break;
        } else {
            free(joint);
            return parse_error(f, tok, "unexpected token in HIERARCHY");
        }
    }
    free(joint);

    /* Frames: N  (also "Frames:N") */
    n = next_token(&p, &tok);
    if (!tok_starts(tok, n, "Frames:"))
        return parse_error(f, tok, "expected Frames:");
    {
        const char *num = tok + 7;
        size_t nn = n - 7;
        if (nn == 0)
            nn = next_token(&p, &num);
        char *end;
        long long v = strtoll(num, &end, 10);
        f->frames_declared = (nn > 0 && end == num + nn && v >= 0) ? v : -1;
    }
    /* Frame Time: T  (also "Frame Time:T") */
    n = next_token(&p, &tok);
    if (!tok_is(tok, n, "Frame"))
        return parse_error(f, tok, "expected Frame Time:");
    n = next_token(&p, &tok);
    if (!tok_starts(tok, n, "Time:"))
        return parse_error(f, tok, "expected Frame Time:");
    if (n == 5)
        next_token(&p, &tok);

    size_t vcap = 0;
    for (;;) {
        while (*p != '\0' && is_space(*p))
            p++;
        if (*p == '\0')
            break;
        char *end;
        double d = strtod(p, &end);
        if (end == p || (*end != '\0' && !is_space(*end)))
            return parse_error(f, p, "bad number in the motion data");
        if (f->nv == vcap) {
            vcap = vcap ? 2 * vcap : 4096;
            if (vcap > ((size_t)-1) / sizeof(double))
                die_oom();
            f->v = xrealloc(f->v, vcap * sizeof(double));
        }
        f->v[f->nv++] = d;
        p = end;
    }
    if (f->nch == 0) {
        f->frames = 0;
        if (f->nv != 0)
            return parse_error(f, p, "motion values but no channels");
        return 0;
    }
    if (f->nv % (size_t)f->nch != 0) {
        fprintf(stderr, "bvhcmp: %s: %zu motion values is not a multiple of %d channels\n",
                f->path, f->nv, f->nch);
        return -1;
    }
    f->frames = f->nv / (size_t)f->nch;
    return 0;
}

static void free_bvh(bvh_file *f)
{
    free(f->parent);
    free(f->offset);
    free(f->first_ch);
    free(f->nchan);
    free(f->axis);
    for (int i = 0; i < f->nch; i++)
        free(f->label[i]);
    free(f->label);
    free(f->is_rot);
    free(f->v);
    free(f->buf);
}

static int same_skeleton(const bvh_file *a, const bvh_file *b)
{
    const char *sa = a->buf + a->text_off, *sb = b->buf + b->text_off;
    size_t na = a->motion_line - a->text_off, nb = b->motion_line - b->text_off;
    if (na == nb && memcmp(sa, sb, na) == 0)
        return 1;
    size_t i = 0;
    while (i < na && i < nb && sa[i] == sb[i])
        i++;
    fprintf(stderr, "bvhcmp: the text before MOTION differs: %s line %u, %s line %u (byte %zu)\n",
            a->path, line_of(a, sa + i), b->path, line_of(b, sb + i), i);
    return 0;
}

/* World positions of every node of frame t of f into pos[3 * nnodes], with the hierarchy
 * of h (ORIG's: both files hold the same one).  rot: scratch of 9 * nnodes. */
static void world_positions(const bvh_file *h, const bvh_file *f, size_t t, double *pos, double *rot)
{
    const double *v = f->v + t * (size_t)f->nch;
    for (int j = 0; j < h->nnodes; j++) {
        double off[3] = {h->offset[j][0], h->offset[j][1], h->offset[j][2]};
        double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        for (int k = 0; k < h->nchan[j]; k++) {
            int c = h->first_ch[j] + k, ax = h->axis[c];
            if (!h->is_rot[c]) {
                off[ax] = v[c];
                continue;
            }
            double a = v[c] * (3.14159265358979323846 / 180.0), ca = cos(a), sa = sin(a);
            double e[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
            int i1 = (ax + 1) % 3, i2 = (ax + 2) % 3; /* rotation about ax */
            e[i1 * 3 + i1] = ca; e[i1 * 3 + i2] = -sa;
            e[i2 * 3 + i1] = sa; e[i2 * 3 + i2] = ca;
            double m[9];
            for (int x = 0; x < 3; x++)
                for (int y = 0; y < 3; y++)
                    m[x * 3 + y] = r[x * 3] * e[y] + r[x * 3 + 1] * e[3 + y] + r[x * 3 + 2] * e[6 + y];
            memcpy(r, m, sizeof m);
        }
        int p = h->parent[j];
        double *pj = pos + 3 * j, *rj = rot + 9 * j;
        if (p < 0) {
            memcpy(pj, off, sizeof off);
            memcpy(rj, r, sizeof r);
            continue;
        }
        const double *pp = pos + 3 * p, *rp = rot + 9 * p;
        for (int x = 0; x < 3; x++) {
            pj[x] = pp[x] + rp[x * 3] * off[0] + rp[x * 3 + 1] * off[1] + rp[x * 3 + 2] * off[2];
            for (int y = 0; y < 3; y++)
                rj[x * 3 + y] = rp[x * 3] * r[y] + rp[x * 3 + 1] * r[3 + y] + rp[x * 3 + 2] * r[6 + y];
        }
    }
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: bvhcmp [--max-rot E] [--max-pos P] [--max-fk D] [--same-skeleton] ORIG.bvh DECODED.bvh\n"
            "  --max-rot E      fail if any rotation value differs by more than E degrees\n"
            "  --max-pos P      fail if any position value differs by more than P units\n"
            "  --max-fk D       fail if any joint or End Site is more than D units from its world\n"
            "                   position in ORIG (forward kinematics), in any frame\n"
            "  --same-skeleton  fail unless the text before the MOTION line is identical\n"
            "                   (a leading UTF-8 BOM aside)\n"
            "prints frames= channels= max_rot= mean_rot= max_pos= mean_pos= worst=frame:channel\n"
            "max_rot_wrapped=; exit 0 ok, 1 difference, 2 usage or parse error\n");
}

static int parse_bound(const char *s, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !(d >= 0) || isinf(d)) {
        fprintf(stderr, "bvhcmp: bad bound '%s'\n", s);
        return -1;
    }
    *out = d;
    return 0;
}

static double sample_error(double a, double b)
{
    if (isnan(a) || isnan(b))
        return (isnan(a) && isnan(b)) ? 0.0 : INFINITY;
    if (a == b)
        return 0.0; /* also equal infinities */
    return fabs(a - b);
}

int main(int argc, char **argv)
{
    double max_rot_bound = -1, max_pos_bound = -1, max_fk_bound = -1;
    int want_same_skeleton = 0;
    const char *paths[2];
    int npaths = 0, opts_done = 0;

    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        const char *val = NULL;
        if (!opts_done && strcmp(arg, "--") == 0) {
            opts_done = 1;
        } else if (!opts_done && (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0)) {
            usage(stdout);
            return 0;
        } else if (!opts_done && strcmp(arg, "--same-skeleton") == 0) {
            want_same_skeleton = 1;
        } else if (!opts_done && (strncmp(arg, "--max-rot", 9) == 0 ||
                                  strncmp(arg, "--max-pos", 9) == 0) &&
                   (arg[9] == '\0' || arg[9] == '=')) {
            if (arg[9] == '=')
                val = arg + 10;
            else if (i + 1 < argc)
                val = argv[++i];
            else {
                fprintf(stderr, "bvhcmp: %s needs a value\n", arg);
                return 2;
            }
            if (parse_bound(val, arg[6] == 'r' ? &max_rot_bound : &max_pos_bound) != 0)
                return 2;
        } else if (!opts_done && strncmp(arg, "--max-fk", 8) == 0 && (arg[8] == '\0' || arg[8] == '=')) {
            if (arg[8] == '=')
                val = arg + 9;
            else if (i + 1 < argc)
                val = argv[++i];
            else {
                fprintf(stderr, "bvhcmp: %s needs a value\n", arg);
                return 2;
            }
            if (parse_bound(val, &max_fk_bound) != 0)
                return 2;
        } else if (!opts_done && arg[0] == '-' && arg[1] != '\0') {
            fprintf(stderr, "bvhcmp: unknown option %s\n", arg);
            usage(stderr);
            return 2;
        } else if (npaths < 2) {
            paths[npaths++] = arg;
        } else {
            usage(stderr);
            return 2;
        }
    }
    if (npaths != 2) {
        usage(stderr);
        return 2;
    }

    bvh_file f[2];
    memset(f, 0, sizeof f);
    for (int k = 0; k < 2; k++) {
        f[k].path = paths[k];
        if (read_file(&f[k]) != 0 || parse_bvh(&f[k]) != 0) {
            free_bvh(&f[0]);
            free_bvh(&f[1]);
            return 2;
        }
    }
    const bvh_file *a = &f[0], *b = &f[1];
    int status = 0;

    if (a->nch != b->nch || a->frames != b->frames) {
        fprintf(stderr, "bvhcmp: %s has %zu frames of %d channels, %s has %zu frames of %d\n",
                a->path, a->frames, a->nch, b->path, b->frames, b->nch);
        free_bvh(&f[0]);
        free_bvh(&f[1]);
        return 1;
    }
    for (int c = 0; c < a->nch; c++)
        if (a->is_rot[c] != b->is_rot[c]) {
            fprintf(stderr, "bvhcmp: channel %d is %s in %s but %s in %s\n", c, a->label[c],
                    a->path, b->label[c], b->path);
            status = 1;
            break;
        }
    if (b->frames_declared != (long long)b->frames &&
        b->frames_declared != a->frames_declared) {
        fprintf(stderr, "bvhcmp: %s says Frames: %lld but has %zu frames\n", b->path,
                b->frames_declared, b->frames);
        status = 1;
    }
    if (want_same_skeleton && !same_skeleton(a, b))
        status = 1;

    double max_err[2] = {0, 0}, sum_err[2] = {0, 0}, max_wrapped = 0;
    size_t count[2] = {0, 0}, worst[2] = {0, 0}, over = 0;
    double bound[2] = {max_pos_bound, max_rot_bound};
    static const char *const bound_name[2] = {"--max-pos", "--max-rot"};

    for (size_t i = 0; i < a->nv; i++) {
        int c = (int)(i % (size_t)a->nch);
        int kind = a->is_rot[c];
        double d = sample_error(a->v[i], b->v[i]);
        if (d > max_err[kind] || (count[kind] == 0 && d >= max_err[kind])) {
            max_err[kind] = d;
            worst[kind] = i;
        }
        sum_err[kind] += d;
        count[kind]++;
        if (kind) {
            double w = isfinite(d) ? fabs(remainder(a->v[i] - b->v[i], 360.0)) : d;
            if (w > max_wrapped)
                max_wrapped = w;
        }
        if (bound[kind] >= 0 && !(d <= bound[kind])) {
            if (over < MAX_REPORTS)
                fprintf(stderr,
                        "bvhcmp: frame %zu channel %d (%s): %.17g vs %.17g, |diff| %.6g > %s %g\n",
                        i / (size_t)a->nch, c, a->label[c], a->v[i], b->v[i], d,
                        bound_name[kind], bound[kind]);
            over++;
        }
    }
    if (over > 0) {
        if (over > MAX_REPORTS)
            fprintf(stderr, "bvhcmp: ... %zu samples in all exceed the bounds\n", over);
        status = 1;
    }

    /* forward kinematics of both, every node of every frame */
    double max_fk = 0;
    size_t fk_over = 0, worst_fk_t = 0;
    int worst_fk_j = 0;
    if (a->nnodes > 0) {
        double *pa = xrealloc(NULL, 3 * (size_t)a->nnodes * sizeof *pa);
        double *pb = xrealloc(NULL, 3 * (size_t)a->nnodes * sizeof *pb);
        double *ra = xrealloc(NULL, 9 * (size_t)a->nnodes * sizeof *ra);
        for (size_t t = 0; t < a->frames; t++) {
            world_positions(a, a, t, pa, ra);
            world_positions(a, b, t, pb, ra);
            for (int j = 0; j < a->nnodes; j++) {
                double dx = pa[3 * j] - pb[3 * j], dy = pa[3 * j + 1] - pb[3 * j + 1];
                double dz = pa[3 * j + 2] - pb[3 * j + 2], d = sqrt(dx * dx + dy * dy + dz * dz);
                if (!(d <= max_fk)) {
                    max_fk = d;
                    worst_fk_t = t;
                    worst_fk_j = j;
                }
                if (max_fk_bound >= 0 && !(d <= max_fk_bound)) {
                    if (fk_over < MAX_REPORTS)
                        fprintf(stderr, "bvhcmp: frame %zu node %d: world position %.6g from the "
                                "original's > --max-fk %g\n", t, j, d, max_fk_bound);
                    fk_over++;
                }
            }
        }
        free(pa);
        free(pb);
        free(ra);
    }
    if (fk_over > 0) {
        if (fk_over > MAX_REPORTS)
            fprintf(stderr, "bvhcmp: ... %zu points in all exceed --max-fk\n", fk_over);
        status = 1;
    }

    int wk = count[1] > 0 ? 1 : 0;
    size_t w = worst[wk];
    printf("frames=%zu channels=%d max_rot=%.6g mean_rot=%.6g max_pos=%.6g mean_pos=%.6g "
           "worst=%zu:%zu max_rot_wrapped=%.6g max_fk=%.6g worst_fk=%zu:%d\n",
           a->frames, a->nch, max_err[1], count[1] ? sum_err[1] / (double)count[1] : 0.0,
           max_err[0], count[0] ? sum_err[0] / (double)count[0] : 0.0,
           a->nch ? w / (size_t)a->nch : 0, a->nch ? w % (size_t)a->nch : 0, max_wrapped,
           max_fk, worst_fk_t, worst_fk_j);
    if (fflush(stdout) != 0)
        status = 2;
    free_bvh(&f[0]);
    free_bvh(&f[1]);
    return status;
}
