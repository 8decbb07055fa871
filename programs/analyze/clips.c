/*
 * clips.c - reading the clips sisr-analyze works on (clips.h).
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream, fmemopen, lstat */
#include "clips.h"

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "sisr.h"

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

void an_clip_free(an_clip *c)
{
    if (!c) return;
    free(c->name);
    free(c->member);
    sisr_motion m = {c->h, c->n, c->frames};
    sisr_motion_free(&m);
    memset(c, 0, sizeof *c);
}

int an_clip_read(FILE *in, const char *name, an_clip *c, char *err, size_t errlen)
{
    memset(c, 0, sizeof *c);
    sisr_motion m;
    if (sisr_motion_read(in, name, &m, err, errlen) != SISR_OK) return -1;
    c->h = m.skel;
    c->frames = m.values;
    c->n = (size_t)m.frames;
    c->name = dup_str(name);
    if (!c->name) {
        snprintf(err, errlen, "%s: out of memory", name);
        an_clip_free(c);
        return -1;
    }
    return 0;
}

static an_clip *clipset_slot(an_clipset *set)
{
    if (set->n == set->cap) {
        size_t ncap = set->cap ? 2 * set->cap : 16;
        an_clip *nv = realloc(set->v, ncap * sizeof *nv);
        if (!nv) return NULL;
        set->v = nv;
        set->cap = ncap;
    }
    return &set->v[set->n];
}

void an_clipset_free(an_clipset *set)
{
    for (size_t i = 0; i < set->n; i++) an_clip_free(&set->v[i]);
    free(set->v);
    memset(set, 0, sizeof *set);
}

static int add_bvh_file(an_clipset *set, const char *path, char *err, size_t errlen)
{
    an_clip *c = clipset_slot(set);
    if (!c) {
        snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    int rc = an_clip_read(f, path, c, err, errlen);
    fclose(f);
    if (rc == 0) set->n++;
    return rc;
}

static int has_suffix(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcmp(s + a - b, suf) == 0;
}

static int name_cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every regular *.bvh file below dir, sorted (symbolic links are skipped, as find does). */
static int walk_dir(const char *dir, char ***list, size_t *n, size_t *cap, char *err, size_t errlen)
{
    DIR *d = opendir(dir);
    if (!d) {
        snprintf(err, errlen, "%s: %s", dir, strerror(errno));
        return -1;
    }
    struct dirent *e;
    int rc = 0;
    while (rc == 0 && (e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        size_t len = strlen(dir) + strlen(e->d_name) + 2;
        char *p = malloc(len);
        if (!p) {
            snprintf(err, errlen, "%s: out of memory", dir);
            rc = -1;
            break;
        }
        snprintf(p, len, "%s%s%s", dir, has_suffix(dir, "/") ? "" : "/", e->d_name);
        struct stat st;
        if (lstat(p, &st) != 0) {
            snprintf(err, errlen, "%s: %s", p, strerror(errno));
            free(p);
            rc = -1;
        } else if (S_ISDIR(st.st_mode)) {
            rc = walk_dir(p, list, n, cap, err, errlen);
            free(p);
        } else if (S_ISREG(st.st_mode) && has_suffix(e->d_name, ".bvh")) {
            if (*n == *cap) {
                size_t ncap = *cap ? 2 * *cap : 64;
                char **nl = realloc(*list, ncap * sizeof *nl);
                if (!nl) {
                    snprintf(err, errlen, "%s: out of memory", dir);
                    free(p);
                    rc = -1;
                    break;
                }
                *list = nl;
                *cap = ncap;
            }
            (*list)[(*n)++] = p;
        } else {
            free(p);
        }
    }
    closedir(d);
    return rc;
}

static int add_archive(an_clipset *set, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    sisr_dctx *dctx = sisr_dctx_create();
    sisr_archive *a = NULL;
    int ret = -1;
    if (!dctx) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    int rc = sisr_archive_open(dctx, f, &a);
    if (rc != SISR_OK) {
        const char *m = sisr_dctx_message(dctx);
        snprintf(err, errlen, "%s: %s", path, m && *m ? m : sisr_error_name(rc));
        goto done;
    }
    for (size_t i = 0; i < sisr_archive_clips(a); i++) {
        sisr_clip_entry e;
        sisr_archive_entry(a, i, &e);
        char *buf = NULL;
        size_t len = 0;
        FILE *mem = open_memstream(&buf, &len);
        if (!mem) {
            snprintf(err, errlen, "%s: out of memory", path);
            goto done;
        }
        rc = sisr_archive_decode(a, i, mem);
        fclose(mem);
        if (rc != SISR_OK) {
            const char *m = sisr_dctx_message(dctx);
            snprintf(err, errlen, "%s: %s: %s", path, e.name, m && *m ? m : sisr_error_name(rc));
            free(buf);
            goto done;
        }
        size_t nlen = strlen(path) + strlen(e.name) + 2;
        char *name = malloc(nlen);
        an_clip *c = clipset_slot(set);
        FILE *in = len ? fmemopen(buf, len, "rb") : NULL;
        if (!name || !c || !in) {
            snprintf(err, errlen, "%s: out of memory", path);
            free(name);
            free(buf);
            if (in) fclose(in);
            goto done;
        }
        snprintf(name, nlen, "%s:%s", path, e.name);
        rc = an_clip_read(in, name, c, err, errlen);
        fclose(in);
        free(buf);
        free(name);
        if (rc != 0) goto done;
        c->member = dup_str(e.name);
        set->n++;
        if (!c->member) {
            snprintf(err, errlen, "%s: out of memory", path);
            goto done;
        }
    }
    ret = 0;
done:
    sisr_archive_close(a);
    sisr_dctx_free(dctx);
    fclose(f);
    return ret;
}

int an_clipset_add(an_clipset *set, const char *operand, char *err, size_t errlen)
{
    struct stat st;
    if (stat(operand, &st) != 0) {
        snprintf(err, errlen, "%s: %s", operand, strerror(errno));
        return -1;
    }
    if (S_ISDIR(st.st_mode)) {
        char **list = NULL;
        size_t n = 0, cap = 0;
        int rc = walk_dir(operand, &list, &n, &cap, err, errlen);
        if (rc == 0) qsort(list, n, sizeof *list, name_cmp);
        for (size_t i = 0; i < n && rc == 0; i++) rc = add_bvh_file(set, list[i], err, errlen);
        for (size_t i = 0; i < n; i++) free(list[i]);
        free(list);
        if (rc == 0 && n == 0) {
            snprintf(err, errlen, "%s: no .bvh file in this directory", operand);
            rc = -1;
        }
        return rc;
    }
    if (has_suffix(operand, ".sisr")) return add_archive(set, operand, err, errlen);
    return add_bvh_file(set, operand, err, errlen);
}
