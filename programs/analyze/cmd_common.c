/*
 * cmd_common.c - what the subcommands share (cmd.h).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "sisr.h"

void an_error(const char *fmt, ...)
{
    va_list ap;
    fputs("sisr-analyze: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int an_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "sisr-analyze %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry 'sisr-analyze %s --help' for more information.\n", cmd);
    return 1;
}

int an_parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (!*s || *end || errno || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

int an_parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (!*s || *end || errno || !isfinite(v) || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

void an_common_init(an_common *c)
{
    memset(c, 0, sizeof *c);
    an_params_default(&c->p);
}

int an_common_option(an_common *c, const char *cmd, int opt, const char *arg)
{
    long v;
    switch (opt) {
    case 'D':
        c->dict_path = arg;
        return 1;
    case AN_OPT_SAMPLES:
        if (an_parse_int(arg, 4, 1024, &v)) {
            an_usage_error(cmd, "--samples: expected a whole number from 4 to 1024, not '%s'", arg);
            return -1;
        }
        c->p.M = (int)v;
        return 1;
    case AN_OPT_BASES:
        if (an_parse_int(arg, 1, SISR_X_MAX_K, &v)) {
            an_usage_error(cmd, "--bases: expected 1 to %d, not '%s'", SISR_X_MAX_K, arg);
            return -1;
        }
        c->p.K = (int)v;
        return 1;
    case AN_OPT_PER_BASIS:
        c->p.per_basis = 1;
        return 1;
    }
    return 0;
}

int an_common_ready(an_common *c)
{
    if (!c->dict_path) {
        const sisr_x_dict *b = sisr_x_dict_builtin();
        if (!b) {
            an_error("out of memory");
            return -1;
        }
        c->dict = &b->d;
        return 0;
    }
    FILE *f = fopen(c->dict_path, "rb");
    if (!f) {
        an_error("%s: %s", c->dict_path, strerror(errno));
        return -1;
    }
    unsigned char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len == cap) {
            cap = cap ? 2 * cap : 65536;
            unsigned char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                an_error("%s: out of memory", c->dict_path);
                return -1;
            }
            buf = nb;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) break;
    }
    int rerr = ferror(f);
    fclose(f);
    if (rerr) {
        free(buf);
        an_error("%s: read error", c->dict_path);
        return -1;
    }
    int rc = sisr_x_dict_load(buf, len, &c->own);
    free(buf);
    if (rc != SISR_OK) {
        an_error("%s: not a usable .sisd dictionary (%s)", c->dict_path, sisr_error_name(rc));
        sisr_x_dict_free(&c->own);
        return -1;
    }
    c->dict = &c->own.d;
    if (c->dict->n < c->p.K) {
        an_error("%s: %d bases, fewer than --bases %d", c->dict_path, c->dict->n, c->p.K);
        return -1;
    }
    return 0;
}

void an_common_free(an_common *c)
{
    if (c->dict_path) sisr_x_dict_free(&c->own);
}

int an_load(an_clipset *set, char *const *operands, int n)
{
    char err[1024];
    for (int i = 0; i < n; i++)
        if (an_clipset_add(set, operands[i], err, sizeof err) != 0) {
            an_error("%s", err);
            return -1;
        }
    return 0;
}

int an_decompose_clip(const an_common *cm, const an_clip *c, an_decomp *dc)
{
    int rc = an_decompose(c, cm->dict, &cm->p, dc);
    if (rc == SISR_OK) return 0;
    if (rc == SISR_E_PARAM && dc->nrot == 0)
        an_error("%s: no rotation channels: nothing to analyse", c->name);
    else
        an_error("%s: %s", c->name, sisr_error_name(rc));
    an_decomp_free(dc);
    return -1;
}

int an_out_open(an_out *o, const char *path)
{
    memset(o, 0, sizeof *o);
    if (!path || strcmp(path, "-") == 0)
        out_open_stdout(&o->out);
    else if (out_open_file(&o->out, path) != 0)
        return -1;
    o->f = o->out.fp;
    return 0;
}

int an_out_close(an_out *o)
{
    o->f = NULL;
    if (out_close(&o->out, NULL, 0) != 0) return -1;
    return out_commit(&o->out, 1);
}

void an_out_abandon(an_out *o)
{
    o->f = NULL;
    out_abort(&o->out);
}
