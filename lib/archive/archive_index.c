/*
 * archive_index.c - the ARCHIVE_INDEX section and the rules for clip paths (see archive.h).
 */
#include <stdlib.h>
#include <string.h>

#include "archive.h"
#include "clip.h"
#include "container.h"
#include "sisr.h"

void sisri_archive_index_free(archive_index *ix)
{
    for (size_t i = 0; i < ix->n; i++) {
        free(ix->e[i].name);
        free(ix->e[i].frame_time_text);
    }
    free(ix->e);
    memset(ix, 0, sizeof *ix);
}

static char *dup_text(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = 0;
    }
    return d;
}

int sisri_archive_index_add(archive_index *ix, const archive_entry *e)
{
    if (ix->n == ix->cap) {
        size_t cap = ix->cap ? 2 * ix->cap : 16;
        archive_entry *ne = realloc(ix->e, cap * sizeof *ne);
        if (!ne) return SISR_E_NOMEM;
        ix->e = ne;
        ix->cap = cap;
    }
    archive_entry *d = &ix->e[ix->n];
    *d = *e;
    d->name = dup_text(e->name, strlen(e->name));
    d->frame_time_text = dup_text(e->frame_time_text, strlen(e->frame_time_text));
    if (!d->name || !d->frame_time_text) {
        free(d->name);
        free(d->frame_time_text);
        return SISR_E_NOMEM;
    }
    ix->n++;
    return SISR_OK;
}

int sisri_archive_index_write(const archive_index *ix, sisr_buf *out)
{
    sisr_buf_varint(out, ix->n);
    for (size_t i = 0; i < ix->n; i++) {
        const archive_entry *e = &ix->e[i];
        sisr_buf_varint(out, e->clip_off);
        sisr_buf_varint(out, e->clip_end_off - e->clip_off);
        sisr_buf_varint(out, e->group_len - (e->clip_end_off - e->clip_off));
        sisr_buf_varint(out, e->frames);
        sisr_buf_varint(out, e->channels);
        sisr_buf_varint(out, e->original_size);
        sisr_buf_varint(out, e->output_size);
        sisr_buf_bytes(out, e->name, strlen(e->name));
        sisr_buf_bytes(out, e->frame_time_text, strlen(e->frame_time_text));
    }
    return out->oom ? SISR_E_NOMEM : SISR_OK;
}

int sisri_archive_name_ok(const char *name, size_t len)
{
    if (len == 0 || len > SISR_LIMIT_NAME || name[0] == '/') return 0;
    size_t start = 0;
    for (size_t i = 0; i <= len; i++) {
        if (i < len) {
            unsigned char c = (unsigned char)name[i];
            if (c < 0x20 || c == 0x7F || c == '\\') return 0;
            if (c != '/') continue;
        }
        size_t clen = i - start;
        if (clen == 0) return 0;                                         /* "a//b", "a/" */
        if (clen == 1 && name[start] == '.') return 0;                   /* "." */
        if (clen == 2 && name[start] == '.' && name[start + 1] == '.') return 0; /* ".." */
        start = i + 1;
    }
    return 1;
}

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every name distinct: sort a copy of the pointers, compare neighbours. */
int sisri_archive_index_names_distinct(const archive_index *ix)
{
    if (ix->n < 2) return SISR_OK;
    char **names = malloc(ix->n * sizeof *names);
    if (!names) return SISR_E_NOMEM;
    for (size_t i = 0; i < ix->n; i++) names[i] = ix->e[i].name;
    qsort(names, ix->n, sizeof *names, cmp_names);
    int rc = SISR_OK;
    for (size_t i = 1; i < ix->n && rc == SISR_OK; i++)
        if (strcmp(names[i - 1], names[i]) == 0) rc = SISR_E_CORRUPT;
    free(names);
    return rc;
}

int sisri_archive_index_read(archive_index *ix, const unsigned char *p, size_t len, uint64_t index_off,
                       uint64_t memlimit)
{
    memset(ix, 0, sizeof *ix);
    sisr_rd r;
    sisr_rd_init(&r, p, len);
    uint64_t n = sisr_rd_varint(&r);
    /* an entry takes at least 9 bytes, so a count beyond len/9 cannot be honest */
    if (r.err || n == 0 || n > SISR_ARCHIVE_MAX_CLIPS || n > len / 9) return SISR_E_CORRUPT;
    if (n * (sizeof(archive_entry) + 64) > memlimit) return SISR_E_MEMLIMIT;
    ix->e = calloc((size_t)n, sizeof *ix->e);
    if (!ix->e) return SISR_E_NOMEM;
    ix->cap = (size_t)n;
    uint64_t prev_end = SISR_FILE_HEADER_LEN;
    int rc = SISR_OK;
    for (uint64_t i = 0; i < n; i++) {
        archive_entry *e = &ix->e[i];
        e->clip_off = sisr_rd_varint(&r);
        uint64_t to_end = sisr_rd_varint(&r), end_len = sisr_rd_varint(&r);
        e->frames = sisr_rd_varint(&r);
        uint64_t ch = sisr_rd_varint(&r);
        e->original_size = sisr_rd_varint(&r);
        e->output_size = sisr_rd_varint(&r);
        size_t nl, fl;
        const unsigned char *nm = sisr_rd_bytes(&r, &nl, SISR_LIMIT_NAME);
        const unsigned char *ft = sisr_rd_bytes(&r, &fl, SISR_LIMIT_NAME);
        if (r.err || !nm || !ft) { rc = SISR_E_CORRUPT; break; }
        /* groups in file order, each at least a CLIP and a CLIP_END section, inside the file */
        if (e->clip_off < prev_end || to_end < SISR_SECTION_OVERHEAD ||
            end_len < SISR_SECTION_OVERHEAD || e->clip_off > index_off ||
            to_end > index_off - e->clip_off || end_len > index_off - e->clip_off - to_end ||
            ch == 0 || ch > SISR_LIMIT_CHANNELS || !sisri_archive_name_ok((const char *)nm, nl) ||
            memchr(ft, 0, fl)) {
            rc = SISR_E_CORRUPT;
            break;
        }
        e->clip_end_off = e->clip_off + to_end;
        e->group_len = to_end + end_len;
        e->channels = (uint32_t)ch;
        prev_end = e->clip_off + e->group_len;
        e->name = dup_text((const char *)nm, nl);
        e->frame_time_text = dup_text((const char *)ft, fl);
        ix->n++;
        if (!e->name || !e->frame_time_text) { rc = SISR_E_NOMEM; break; }
        if (!sisri_clip_frame_time_ok(e->frame_time_text)) { rc = SISR_E_CORRUPT; break; }
    }
    if (rc == SISR_OK && sisr_rd_left(&r) != 0) rc = SISR_E_CORRUPT;
    if (rc == SISR_OK) rc = sisri_archive_index_names_distinct(ix);
    if (rc) sisri_archive_index_free(ix);
    return rc;
}

long sisri_archive_index_find(const archive_index *ix, const char *name)
{
    for (size_t i = 0; i < ix->n; i++)
        if (strcmp(ix->e[i].name, name) == 0) return (long)i;
    return -1;
}
