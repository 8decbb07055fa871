/*
 * options.c - the command line of sisrz/unsisrz: the options (gzip/zstd habits, see
 * sisrz.c), their values checked before any file is touched, and the parameters they give
 * the library (cli_apply_*: the library names a parameter in its messages, the caller adds
 * the option's spelling).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "msg.h"
#include "options.h"


enum {
    OPT_RM = 256,
    OPT_FAST,
    OPT_BEST,
    OPT_MAX_ERROR,
    OPT_MAX_POS_ERROR,
    OPT_MAX_FK_ERROR,
    OPT_UNITS,
    OPT_LOSSLESS,
    OPT_PLAYBACK,
    OPT_NO_PLAYBACK,
    OPT_BLOCK_FRAMES,
    OPT_METHOD,
    OPT_MEMLIMIT,
    OPT_FRAMES,
    OPT_TRAIN,
    OPT_EXPLAIN,
    OPT_APPEND,
    OPT_CLIP,
    OPT_MAX_OUTPUT,
    OPT_MEAN_ERROR
};

typedef struct {
    const char *name;
    int has_arg;
    int val;
} long_option;

static const long_option long_options[] = {
    { "stdout", 0, 'c' },        { "to-stdout", 0, 'c' },
    { "decompress", 0, 'd' },    { "uncompress", 0, 'd' },
    { "compress", 0, 'z' },      { "force", 0, 'f' },
    { "keep", 0, 'k' },          { "rm", 0, OPT_RM },
    { "test", 0, 't' },          { "list", 0, 'l' },
    { "verbose", 0, 'v' },       { "quiet", 0, 'q' },
    { "recursive", 0, 'r' },     { "suffix", 1, 'S' },
    { "output", 1, 'o' },        { "help", 0, 'h' },
    { "version", 0, 'V' },       { "fast", 0, OPT_FAST },
    { "best", 0, OPT_BEST },     { "max-error", 1, OPT_MAX_ERROR },
    { "max-pos-error", 1, OPT_MAX_POS_ERROR },
    { "max-fk-error", 1, OPT_MAX_FK_ERROR }, { "units", 1, OPT_UNITS },
    { "lossless", 0, OPT_LOSSLESS }, { "playback", 0, OPT_PLAYBACK },
    { "no-playback", 0, OPT_NO_PLAYBACK },
    { "block-frames", 1, OPT_BLOCK_FRAMES },
    { "method", 1, OPT_METHOD }, { "memlimit", 1, OPT_MEMLIMIT },
    { "frames", 1, OPT_FRAMES },
    { "dictionary", 1, 'D' },    { "train", 0, OPT_TRAIN },
    { "explain", 1, OPT_EXPLAIN },
    { "threads", 1, 'T' },       { "append", 0, OPT_APPEND },
    { "clip", 1, OPT_CLIP },     { "directory", 1, 'C' },
    { "max-output", 1, OPT_MAX_OUTPUT },
    { "mean-error", 1, OPT_MEAN_ERROR },
};
#define N_LONG (sizeof long_options / sizeof long_options[0])

static void usage_line(FILE *f)
{
    fprintf(f, "Usage: sisrz [OPTION]... [FILE]...\n"
               "       unsisrz [OPTION]... [FILE]...   (same as sisrz -d)\n");
}

static void help(void)
{
    usage_line(stdout);
    printf(
        "Compress BVH motion-capture files into .sisr files (or decompress them).\n"
        "With no FILE, or when FILE is -, read standard input and write standard output.\n"
        "Input files are kept unless --rm is given.\n"
        "\n"
        "Operation:\n"
        "  -z, --compress       compress (default when run as sisrz)\n"
        "  -d, --decompress     decompress (default when run as unsisrz)\n"
        "  -t, --test           decode and verify checksums, write nothing\n"
        "  -l, --list           list the contents of .sisr files (-lv: more detail)\n"
        "\n"
        "Files:\n"
        "  -c, --stdout         write to standard output, keep the input files\n"
        "  -o, --output=FILE    write to FILE; with several inputs or -r, FILE is one\n"
        "                       archive of all of them (see Archives)\n"
        "  -S, --suffix=.SUF    use suffix .SUF instead of " DEFAULT_SUFFIX "\n"
        "  -f, --force          overwrite existing output files, follow symbolic links,\n"
        "                       read/write compressed data from/to a terminal\n"
        "  -k, --keep           keep the input files (default)\n"
        "      --rm             remove each input file after its output has been written\n"
        "                       and verified\n"
        "  -r, --recursive      compress every *.bvh (decompress every *.sisr) file in\n"
        "                       the given directories\n"
        "\n"
        "Compression:\n"
        "  -1 .. -9             error-bound preset (default -5): -1 most accurate,\n"
        "                       -9 smallest file\n"
        "      --fast, --best   same as -1, -9\n"
        "      --max-error=DEG  maximum rotation error in degrees\n"
        "      --max-pos-error=X  maximum position error in file units (0 = automatic)\n"
        "      --mean-error=DEG the smallest file whose mean rotation error is DEG (within\n"
        "                       5 %% on real clips): the transform coding.  Every value also\n"
        "                       within --max-error / --max-pos-error when given, else\n"
        "                       40 DEG (at most 90), or with --max-fk-error every point\n"
        "                       within it (each channel's bound its own, at most 10 deg;\n"
        "                       the mean then at most DEG); the presets do not apply\n"
        "      --max-fk-error=D[cm|mm|m|in]  every joint and End Site of every frame within\n"
        "                       D of where it is in the input (world space, by the file's\n"
        "                       own hierarchy); D in file units, or in the unit given,\n"
        "                       through the file's length unit (see --units; -l shows it).\n"
        "                       With --max-error / --max-pos-error both bounds hold\n"
        "      --units=U        the file's length unit: cm, mm, m, in, or a length such as\n"
        "                       5.644cm (default: guessed from the skeleton's size)\n"
        "      --lossless       reproduce the input file byte for byte\n"
        "      --no-playback    blocks range-coded as by sisr 0.6 (about 1 %% smaller, 1.5 to\n"
        "                       3.5 times slower to decode; --method auto then tries the\n"
        "                       sparse model); --playback: the default, blocks coded for\n"
        "                       fast decoding (lossy, without --mean-error or --method sisr)\n"
        "      --block-frames=N frames per independently decodable block (16..65536)\n"
        "      --method=M       auto (default: the predictive coder; with --no-playback per\n"
        "                       block and channel the smaller of the sparse model + residual\n"
        "                       and the predictive coder alone), predictive, or sisr (the\n"
        "                       model on every rotation channel)\n"
        "  -D, --dictionary=F   use the .sisd dictionary F (both directions) instead of the\n"
        "                       built-in one\n"
        "\n"
        "Dictionaries and inspection:\n"
        "      --train FILE...  learn a dictionary from BVH files, write it to -o NAME.sisd\n"
        "                       (-o NAME.sisr: an archive with the dictionary embedded)\n"
        "      --explain=DIR    write the dictionary and each input's activations as CSV\n"
        "                       (runs sisr-analyze explain -o DIR)\n"
        "                       and SVG plots into DIR (no .sisr output)\n"
        "\n"
        "Archives (one .sisr of many clips, each under its path):\n"
        "  sisrz -r DIR -o NAME.sisr    store every *.bvh below DIR (or FILES -o NAME.sisr)\n"
        "      --train          with -o NAME.sisr: learn a dictionary from the clips and\n"
        "                       embed it in the archive\n"
        "      --append         add the inputs to the existing archive -o NAME.sisr\n"
        "  unsisrz NAME.sisr    restore every clip under the current folder\n"
        "  -C, --directory=DIR  ... or under DIR\n"
        "      --clip=PATH      only the clip PATH (with -c: to standard output)\n"
        "  -T, --threads=N      code or decode N clips or blocks at once (0 = all cores);\n"
        "                       the output is the same for any N\n"
        "\n"
        "Decompression:\n"
        "      --memlimit=SIZE  refuse files needing more memory (suffix K, M, G / KiB, MiB, GiB)\n"
        "      --max-output=SIZE  refuse files (or clips) that would decode to more than SIZE\n"
        "                       bytes of BVH (default: no limit; -l shows the decoded size)\n"
        "      --frames=A:B     decode frames A to B-1 only (A: = to the end)\n"
        "\n"
        "Other:\n"
        "  -v, --verbose        report sizes and ratios (-t: print OK for each file)\n"
        "  -q, --quiet          suppress warnings and the progress indicator\n"
        "  -h, --help           display this help and exit\n"
        "  -V, --version        display the version and exit\n"
        "\n"
        "Exit status: 0 success, 1 error, 2 warning.\n");
}

/* "sisrz: MESSAGE" on stderr. */
static void vcomplain(const char *fmt, va_list ap)
{
    fprintf(stderr, "%s: ", msg_progname());
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

_Noreturn void usage_error(const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vcomplain(fmt, ap);
    va_end(ap);
    usage_line(stderr);
    fprintf(stderr, "Try '%s --help' for more information.\n", msg_progname());
    exit(EXIT_ERROR);
}

/* A command-line error: message, exit 1 before any file is touched. */
_Noreturn void die(const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vcomplain(fmt, ap);
    va_end(ap);
    exit(EXIT_ERROR);
}

/* ------------------------------------------------------------------ values */

static int parse_u64(const char *s, const char **end, uint64_t *out)
{
    uint64_t v = 0;
    const char *p = s;

    if (*p < '0' || *p > '9')
        return -1;
    for (; *p >= '0' && *p <= '9'; p++) {
        unsigned d = (unsigned)(*p - '0');
        if (v > (UINT64_MAX - d) / 10)
            return -1;
        v = v * 10 + d;
    }
    *out = v;
    *end = p;
    return 0;
}

static double parse_number(const char *opt, const char *s, int allow_zero)
{
    char *end;
    double v;

    errno = 0;
    v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v) || v < 0 || (v == 0 && !allow_zero))
        die("invalid value for %s: '%s' (expected a positive number)", opt, s);
    return v;
}

/* A length unit's centimetres (cm, mm, m, in), 0 if s is none of them. */
static double unit_cm(const char *s)
{
    static const struct { const char *name; double cm; } units[] = {
        {"cm", 1.0}, {"mm", 0.1}, {"m", 100.0}, {"in", 2.54},
    };
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (strcmp(s, units[i].name) == 0) return units[i].cm;
    return 0;
}

/* --max-fk-error D[UNIT]: D in file units, or with a unit in centimetres (*in_cm = 1). */
static double parse_fk_error(const char *opt, const char *s, int *in_cm)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    double cm = *end ? unit_cm(end) : 1.0;
    if (end == s || cm == 0 || errno == ERANGE || !isfinite(v) || !(v > 0))
        die("invalid value for %s: '%s' (expected a positive distance such as 0.5, 1cm, 5mm, "
            "0.01m or 0.4in)", opt, s);
    *in_cm = *end != '\0';
    return v * cm;
}

/* --units U: cm, mm, m, in, or a length NUMBER[UNIT] (default unit cm): centimetres per file
 * unit. */
static double parse_units(const char *opt, const char *s)
{
    double cm = unit_cm(s);
    if (cm > 0) return cm;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    double u = *end ? unit_cm(end) : 1.0;
    if (end == s || u == 0 || errno == ERANGE || !isfinite(v) || !(v > 0))
        die("invalid value for %s: '%s' (expected cm, mm, m, in or a length such as 5.644cm)", opt, s);
    return v * u;
}

/* 64, 64K, 64KiB, 64M, 64MiB, 1G, 1GiB (powers of 1024; KB etc. accepted too). */
static uint64_t parse_size(const char *opt, const char *s)
{
    const char *p;
    uint64_t v, mul = 1;

    if (parse_u64(s, &p, &v) != 0)
        die("invalid value for %s: '%s' (expected a size such as 512M)", opt, s);
    switch (*p) {
    case '\0': break;
    case 'k': case 'K': mul = 1ull << 10; p++; break;
    case 'm': case 'M': mul = 1ull << 20; p++; break;
    case 'g': case 'G': mul = 1ull << 30; p++; break;
    default: die("invalid value for %s: '%s' (expected a size such as 512M)", opt, s);
    }
    if (mul > 1) {
        if (p[0] == 'i' && p[1] == 'B')
            p += 2;
        else if (p[0] == 'B')
            p++;
    }
    if (*p != '\0' || v == 0)
        die("invalid value for %s: '%s' (expected a size such as 512M)", opt, s);
    if (v > UINT64_MAX / mul)
        die("invalid value for %s: '%s' (too large)", opt, s);
    return v * mul;
}

/* A:B (frames A..B-1), A: (A to the end), :B (0..B-1). */
static void parse_frames(cli_options *o, const char *s)
{
    const char *p = s;
    uint64_t a = 0, b = 0;

    if (*p != ':' && parse_u64(p, &p, &a) != 0)
        goto bad;
    if (*p++ != ':')
        goto bad;
    if (*p == '\0') {
        o->frame_first = a;
        o->frame_count = 0;
    } else {
        if (parse_u64(p, &p, &b) != 0 || *p != '\0')
            goto bad;
        if (b <= a)
            die("invalid value for %s: '%s' (B must be greater than A)", "--frames", s);
        o->frame_first = a;
        o->frame_count = b - a;
    }
    o->have_frames = 1;
    return;
bad:
    die("invalid value for %s: '%s' (expected A:B or A:)", "--frames", s);
}

int cli_apply_cparams(sisr_cctx *cctx, const cli_options *o, const char **which)
{
    int rc = SISR_OK;

#define SET(cond, name, param, value)                                                      \
    do {                                                                                   \
        if (rc == SISR_OK && (cond)) {                                                     \
            *which = (name);                                                               \
            rc = sisr_cctx_set_param(cctx, (param), (value));                              \
        }                                                                                  \
    } while (0)
    /* the preset first: explicit bounds then override what it chose */
    SET(o->level > 0, "level", SISR_P_LEVEL, (double)o->level);
    SET(o->have_max_error, "--max-error", SISR_P_MAX_ERROR, o->max_error);
    SET(o->have_max_pos_error, "--max-pos-error", SISR_P_MAX_POS_ERROR, o->max_pos_error);
    SET(o->have_mean_error, "--mean-error", SISR_P_MEAN_ERROR, o->mean_error);
    SET(o->have_max_fk_error, "--max-fk-error",
        o->max_fk_in_cm ? SISR_P_MAX_FK_ERROR_CM : SISR_P_MAX_FK_ERROR, o->max_fk_error);
    SET(o->units_cm > 0, "--units", SISR_P_UNITS, o->units_cm);
    SET(o->lossless, "--lossless", SISR_P_LOSSLESS, 1.0);
    SET(o->playback != 0, o->playback > 0 ? "--playback" : "--no-playback", SISR_P_PLAYBACK, o->playback > 0);
    SET(o->block_frames > 0, "--block-frames", SISR_P_BLOCK_FRAMES, (double)o->block_frames);
    SET(o->method >= 0, "--method", SISR_P_METHOD, (double)o->method);
    SET(o->threads != 1, "-T", SISR_P_THREADS, (double)o->threads);
#undef SET
    if (rc == SISR_OK && o->dict_data) {
        *which = "-D";
        rc = sisr_cctx_load_dictionary(cctx, o->dict_data, o->dict_len);
    }
    if (rc == SISR_OK)
        *which = NULL;
    return rc;
}

int cli_apply_cdict(sisr_cctx *cctx, const cli_options *o)
{
    return o->dict_data ? sisr_cctx_load_dictionary(cctx, o->dict_data, o->dict_len) : SISR_OK;
}

int cli_apply_ddict(sisr_dctx *dctx, const cli_options *o)
{
    int rc = o->threads != 1 ? sisr_dctx_set_threads(dctx, o->threads) : SISR_OK;
    if (rc == SISR_OK && o->dict_data) rc = sisr_dctx_load_dictionary(dctx, o->dict_data, o->dict_len);
    if (rc != SISR_OK)
        msg_error("%s: %s", o->dict_path, sisr_dctx_message(dctx));
    return rc;
}

/* -D: the whole file, read once. */
void read_dictionary(cli_options *o)
{
    FILE *f = fopen(o->dict_path, "rb");
    size_t cap = 1 << 16, len = 0;
    unsigned char *buf = malloc(cap);
    if (!f) die("%s: %s", o->dict_path, strerror(errno));
    while (buf) {
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (len < cap) break;
        if (cap >= (64u << 20)) die("%s: too large for a dictionary", o->dict_path);
        unsigned char *nb = realloc(buf, cap *= 2);
        if (!nb) free(buf);
        buf = nb;
    }
    if (!buf) die("%s", strerror(ENOMEM));
    if (ferror(f)) die("%s: read error: %s", o->dict_path, strerror(errno));
    fclose(f);
    o->dict_data = buf;
    o->dict_len = len;
    sisr_dctx *d = sisr_dctx_create(); /* check it now, before any file is touched */
    if (!d) die("%s", strerror(ENOMEM));
    int rc = sisr_dctx_load_dictionary(d, buf, len);
    if (rc != SISR_OK) die("%s: %s", o->dict_path, sisr_dctx_message(d));
    sisr_dctx_free(d);
}

/* ------------------------------------------------------------------ parsing */


const char *memlimit_text; /* as given, for messages */

static void set_option(cli_options *o, mode_flags *m, int c, const char *arg, const char *spelled)
{
    uint64_t v;
    const char *end;

    switch (c) {
    case 'c': o->to_stdout = 1; break;
    case 'd': m->decompress = 1; break;
    case 'z': m->decompress = 0; m->test = 0; m->list = 0; break;
    case 'f': o->force = 1; break;
    case 'k': o->rm = 0; break;
    case OPT_RM: o->rm = 1; break;
    case 't': m->test = 1; break;
    case 'l': m->list = 1; break;
    case 'v': o->verbose++; o->quiet = 0; break;
    case 'q': o->quiet = 1; o->verbose = 0; break;
    case 'r': o->recursive = 1; break;
    case 'S':
        if (*arg == '\0' || strchr(arg, '/'))
            die("invalid suffix '%s'", arg);
        o->suffix = arg;
        break;
    case 'o': o->output = arg; break;
    case 'h': help(); exit(fflush(stdout) == 0 ? EXIT_OK : EXIT_ERROR);
    case 'V':
        printf("sisrz %s (format %d)\n", sisr_version_string(), SISR_FORMAT_VERSION);
        exit(fflush(stdout) == 0 ? EXIT_OK : EXIT_ERROR);
    case '1': case '2': case '3': case '4': case '5': case '6': case '7': case '8': case '9':
        o->level = c - '0';
        break;
    case OPT_FAST: o->level = 1; break;
    case OPT_BEST: o->level = 9; break;
    case OPT_MAX_ERROR:
        o->max_error = parse_number(spelled, arg, 0);
        o->have_max_error = 1;
        break;
    case OPT_MEAN_ERROR:
        o->mean_error = parse_number(spelled, arg, 0);
        o->have_mean_error = 1;
        break;
    case OPT_MAX_POS_ERROR:
        o->max_pos_error = parse_number(spelled, arg, 1);
        o->have_max_pos_error = 1;
        break;
    case OPT_MAX_FK_ERROR:
        o->max_fk_error = parse_fk_error(spelled, arg, &o->max_fk_in_cm);
        o->have_max_fk_error = 1;
        break;
    case OPT_UNITS: o->units_cm = parse_units(spelled, arg); break;
    case OPT_LOSSLESS: o->lossless = 1; break;
    case OPT_PLAYBACK: o->playback = 1; break;
    case OPT_NO_PLAYBACK: o->playback = -1; break;
    case OPT_BLOCK_FRAMES:
        if (parse_u64(arg, &end, &v) != 0 || *end != '\0' || v == 0 || v > 1u << 30)
            die("invalid value for %s: '%s' (expected a number of frames)", spelled, arg);
        o->block_frames = (int)v;
        break;
    case OPT_METHOD:
        if (strcmp(arg, "predictive") == 0)
            o->method = SISR_METHOD_PREDICTIVE;
        else if (strcmp(arg, "auto") == 0)
            o->method = SISR_METHOD_AUTO;
        else if (strcmp(arg, "sisr") == 0)
            o->method = SISR_METHOD_SISR;
        else
            die("invalid value for %s: '%s' (expected auto, predictive or sisr)", spelled, arg);
        break;
    case OPT_MEMLIMIT:
        o->memlimit = parse_size(spelled, arg);
        memlimit_text = arg;
        o->have_memlimit = 1;
        break;
    case OPT_FRAMES: parse_frames(o, arg); break;
    case OPT_MAX_OUTPUT: o->max_output = parse_size(spelled, arg); break;
    case 'D': o->dict_path = arg; break;
    case OPT_TRAIN: o->train = 1; break;
    case OPT_APPEND: o->append = 1; break;
    case OPT_CLIP:
        if (*arg == '\0') die("invalid value for %s: '' (expected a clip path)", spelled);
        o->clip = arg;
        break;
    case 'C':
        if (*arg == '\0') die("invalid value for %s: '' (expected a directory)", spelled);
        o->dir = arg;
        break;
    case 'T':
        if (parse_u64(arg, &end, &v) != 0 || *end != '\0' || v > 256)
            die("invalid value for %s: '%s' (expected 0..256 threads, 0 = all cores)", spelled, arg);
        o->threads = (int)v;
        break;
    case OPT_EXPLAIN:
        if (*arg == '\0') die("invalid value for %s: '' (expected a directory)", spelled);
        o->explain_dir = arg;
        break;
    default: break;
    }
}

/* Options may appear anywhere until "--" (GNU style); "-" alone is an operand (stdin). */
int parse_args(int argc, char **argv, cli_options *o, mode_flags *m, char **files)
{
    int nfiles = 0, i, end_of_options = 0;

    for (i = 1; i < argc; i++) {
        char *a = argv[i];

        if (end_of_options || a[0] != '-' || a[1] == '\0') {
            files[nfiles++] = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            end_of_options = 1;
            continue;
        }
        if (a[1] == '-') {
            const char *name = a + 2, *eq = strchr(name, '=');
            size_t len = eq ? (size_t)(eq - name) : strlen(name);
            const long_option *lo = NULL;
            const char *arg = NULL;
            size_t k;

            for (k = 0; k < N_LONG; k++)
                if (strlen(long_options[k].name) == len && strncmp(long_options[k].name, name, len) == 0)
                    lo = &long_options[k];
            if (!lo)
                usage_error("unrecognized option '%s'", a);
            if (lo->has_arg) {
                if (eq)
                    arg = eq + 1;
                else if (i + 1 < argc)
                    arg = argv[++i];
                else
                    usage_error("option '--%s' requires an argument", lo->name);
            } else if (eq) {
                usage_error("option '--%s' doesn't allow an argument", lo->name);
            }
            {
                char spelled[64];
                snprintf(spelled, sizeof spelled, "--%s", lo->name);
                set_option(o, m, lo->val, arg, spelled);
            }
            continue;
        }
        for (const char *p = a + 1; *p; p++) {
            char spelled[3] = { '-', *p, '\0' };
            if (strchr("cdzfktlvqrhV123456789", *p)) {
                set_option(o, m, *p, NULL, spelled);
            } else if (*p == 'S' || *p == 'o' || *p == 'D' || *p == 'C' || *p == 'T') {
                const char *arg;
                if (p[1])
                    arg = p + 1;
                else if (i + 1 < argc)
                    arg = argv[++i];
                else
                    usage_error("option requires an argument -- '%s'", spelled + 1);
                set_option(o, m, *p, arg, spelled);
                break;
            } else {
                usage_error("invalid option -- '%s'", spelled + 1);
            }
        }
    }
    return nfiles;
}

