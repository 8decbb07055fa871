/*
 * labels.c - MANIFEST.tsv and action classes (labels.h).
 */
#define _POSIX_C_SOURCE 200809L /* getline, strdup */
#include "labels.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const an_class_names[AN_NCLASSES] = {"walk", "run", "jump", "dance", "box", "kick"};

static const struct {
    const char *word;
    int cls;
} class_words[] = {
    {"walk", 0}, {"run", 1}, {"jog", 1}, {"dash", 1}, {"jump", 2}, {"dance", 3},
    {"box", 4},  {"punch", 4}, {"strike", 4}, {"kick", 5},
};

int an_action_class(const char *label)
{
    size_t n = strlen(label);
    char *low = malloc(n + 1);
    if (!low) return -1;
    for (size_t i = 0; i <= n; i++) low[i] = (char)tolower((unsigned char)label[i]);
    int best = -1;
    size_t best_at = n + 1;
    for (size_t w = 0; w < sizeof class_words / sizeof class_words[0]; w++) {
        const char *hit = strstr(low, class_words[w].word);
        if (hit && (size_t)(hit - low) < best_at) {
            best_at = (size_t)(hit - low);
            best = class_words[w].cls;
        }
    }
    free(low);
    return best;
}

void an_manifest_free(an_manifest *m)
{
    for (size_t i = 0; i < m->n; i++) {
        free(m->path[i]);
        free(m->label[i]);
    }
    free(m->path);
    free(m->label);
    memset(m, 0, sizeof *m);
}

/* Field k of a tab-separated line (no copy: the line is cut in place). */
static int split_tabs(char *line, char **f, int max)
{
    int n = 0;
    line[strcspn(line, "\r\n")] = 0;
    for (char *p = line; n < max;) {
        f[n++] = p;
        char *t = strchr(p, '\t');
        if (!t) break;
        *t = 0;
        p = t + 1;
    }
    return n;
}

int an_manifest_read(const char *file, an_manifest *m, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    FILE *f = fopen(file, "r");
    if (!f) {
        snprintf(err, errlen, "%s: %s", file, strerror(errno));
        return -1;
    }
    char *line = NULL, *fld[64];
    size_t cap = 0, lcap = 0;
    long lineno = 0;
    int pcol = -1, lcol = -1, ret = -1;
    while (getline(&line, &cap, f) > 0) {
        lineno++;
        int nf = split_tabs(line, fld, 64);
        if (lineno == 1) {
            for (int k = 0; k < nf; k++) {
                if (strcmp(fld[k], "path") == 0) pcol = k;
                if (strcmp(fld[k], "label") == 0) lcol = k;
            }
            if (pcol < 0 || lcol < 0) {
                snprintf(err, errlen, "%s:1: expected a header line with \"path\" and \"label\" columns", file);
                goto done;
            }
            continue;
        }
        if (nf == 1 && fld[0][0] == 0) continue; /* empty line */
        if (nf <= pcol || nf <= lcol) {
            snprintf(err, errlen, "%s:%ld: expected %d tab-separated fields, found %d", file, lineno,
                     (pcol > lcol ? pcol : lcol) + 1, nf);
            goto done;
        }
        if (m->n == lcap) {
            size_t nc = lcap ? 2 * lcap : 64;
            char **np = realloc(m->path, nc * sizeof *np);
            if (np) m->path = np;
            char **nl = np ? realloc(m->label, nc * sizeof *nl) : NULL;
            if (!np || !nl) {
                snprintf(err, errlen, "%s: out of memory", file);
                goto done;
            }
            m->label = nl;
            lcap = nc;
        }
        m->path[m->n] = strdup(fld[pcol]);
        m->label[m->n] = strdup(fld[lcol]);
        m->n++;
        if (!m->path[m->n - 1] || !m->label[m->n - 1]) {
            snprintf(err, errlen, "%s: out of memory", file);
            goto done;
        }
    }
    if (lineno == 0) {
        snprintf(err, errlen, "%s:1: expected a header line with \"path\" and \"label\" columns", file);
        goto done;
    }
    ret = 0;
done:
    free(line);
    fclose(f);
    if (ret) an_manifest_free(m);
    return ret;
}

const char *an_manifest_label(const an_manifest *m, const char *name)
{
    size_t nl = strlen(name);
    for (size_t i = 0; i < m->n; i++) {
        size_t pl = strlen(m->path[i]);
        if (pl == 0 || pl > nl) continue;
        if (strcmp(name + nl - pl, m->path[i]) != 0) continue;
        if (pl == nl || name[nl - pl - 1] == '/' || name[nl - pl - 1] == ':') return m->label[i];
    }
    return NULL;
}
