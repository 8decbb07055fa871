/* clip.c - reading the CLIP and CLIP_END payloads (clip.h, SPEC.md 5.1 and 5.3); the writers
 * are the encoder's (lib/compress/clip_write.c). */
#include "clip.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h> /* the decompressor only */

#include "container.h"
#include "sisr.h"
#include "vocab.h"

void sisri_clip_info_free(clip_info *ci)
{
    free(ci->name);
    free(ci->frame_time_text);
    free(ci->desc.ch);
    free(ci->prefix);
    memset(ci, 0, sizeof *ci);
}



static char *dup_bytes(const unsigned char *p, size_t n)
{
    char *s = malloc(n + 1);
    if (s) {
        if (n) memcpy(s, p, n);
        s[n] = 0;
    }
    return s;
}

/* Roles must form well-made units: a lone angle or a position channel anywhere; a triple as
 * first (2), middle (3), last (4) in this order, each on a rotation kind, with no other
 * triple opened in between.  The middle and last name the open triple's first channel. */
static int derive_triples(clip_desc *d)
{
    int open = -1, next = SISR_ROLE_TRIPLE_1;
    for (int c = 0; c < d->nchannels; c++) {
        clip_channel *ch = &d->ch[c];
        ch->triple = c;
        if (ch->role == SISR_ROLE_POSITION) continue;
        if (!BVH_IS_ROT(ch->kind)) return SISR_E_CORRUPT;
        if (ch->role == SISR_ROLE_ANGLE) continue;
        if (ch->role != next) return SISR_E_CORRUPT;
        if (ch->role == SISR_ROLE_TRIPLE_1) open = c;
        ch->triple = open;
        next = ch->role == SISR_ROLE_TRIPLE_3 ? SISR_ROLE_TRIPLE_1 : ch->role + 1;
    }
    return next == SISR_ROLE_TRIPLE_1 ? SISR_OK : SISR_E_CORRUPT; /* no triple left open */
}

/* The frame-time text goes verbatim into the header a decoder writes: it must be what an
 * encoder can have stored, one decimal number token (SPEC.md 5.1), never text that would
 * forge lines ("0.03\nHIERARCHY"). */
int sisri_clip_frame_time_ok(const char *s)
{
    if (!*s) return 0;
    for (const char *p = s; *p; p++)
        if (!strchr("0123456789+-.eE", *p)) return 0;
    char *end;
    double v = strtod(s, &end);
    return *end == 0 && isfinite(v);
}

/* The classes and channel records of a clip without flag FK (SPEC.md 5.1). */
static int read_channel_table(sisr_rd *r, clip_info *ci, unsigned ncls)
{
    clip_channel cls[4];
    memset(cls, 0, sizeof cls);
    for (unsigned k = 0; k < ncls; k++) {
        cls[k].out_dec = (unsigned char)sisr_rd_u8(r);
        cls[k].bound = sisr_rd_f64(r);
        cls[k].step = sisr_rd_f64(r);
        cls[k].max_step = cls[k].step;
        if (cls[k].out_dec > 9) return SISR_E_CORRUPT;
        if (!(ci->flags & SISR_CLIP_F_LOSSLESS) &&
            !(cls[k].step > 0 && cls[k].step < 1e9 && cls[k].bound > 0 && isfinite(cls[k].bound)))
            return SISR_E_CORRUPT;
    }
    for (int c = 0; c < ci->desc.nchannels; c++) {
        unsigned v = sisr_rd_u8(r);
        unsigned kind = v & 7, role = (v >> 3) & 7, k = v >> 6;
        if (kind > BVH_ZROT || role > SISR_ROLE_TRIPLE_3 || k >= ncls) return SISR_E_CORRUPT;
        ci->desc.ch[c] = cls[k];
        ci->desc.ch[c].kind = (unsigned char)kind;
        ci->desc.ch[c].role = (unsigned char)role;
    }
    return r->err ? SISR_E_CORRUPT : derive_triples(&ci->desc);
}

/* Flag FK: the channel table as one zstd frame of L bytes: K, K classes (decimals, i16 k,
 * i16 m), C records (kind | role << 3, class) (SPEC.md 5.1). */
static int read_fk_table(sisr_rd *r, clip_desc *d)
{
    uint64_t L = sisr_rd_varint(r);
    size_t zn;
    const unsigned char *z = sisr_rd_bytes(r, &zn, sisr_rd_left(r));
    int C = d->nchannels;
    if (r->err || L < 6 || L > 1 + 5 * SISR_MAX_CLASSES + 2 * (uint64_t)C ||
        ZSTD_getFrameContentSize(z, zn) != L || ZSTD_findFrameCompressedSize(z, zn) != zn)
        return SISR_E_CORRUPT; /* one frame, nothing after it (not even a skippable one) */
    unsigned char *t = malloc((size_t)L);
    if (!t) return SISR_E_NOMEM;
    size_t got = ZSTD_decompress(t, (size_t)L, z, zn);
    unsigned K = t[0];
    int rc = ZSTD_isError(got) || got != L || K == 0 || L != 1 + 5 * (uint64_t)K + 2 * (uint64_t)C
                 ? SISR_E_CORRUPT : SISR_OK;
    if (got != L) K = 0; /* t[0] may not have been written */
    clip_channel cls[SISR_MAX_CLASSES];
    memset(cls, 0, sizeof cls);
    for (unsigned k = 0; rc == SISR_OK && k < K; k++) {
        const unsigned char *e = t + 1 + 5 * k;
        rc = sisri_fk_class(&cls[k], e[0], (int16_t)(e[1] | e[2] << 8), (int16_t)(e[3] | e[4] << 8));
    }
    for (int c = 0; rc == SISR_OK && c < C; c++) {
        const unsigned char *e = t + 1 + 5 * K + 2 * c;
        unsigned kind = e[0] & 7, role = e[0] >> 3;
        if (kind > BVH_ZROT || role > SISR_ROLE_TRIPLE_3 || e[1] >= K) rc = SISR_E_CORRUPT;
        else {
            d->ch[c] = cls[e[1]];
            d->ch[c].kind = (unsigned char)kind;
            d->ch[c].role = (unsigned char)role;
        }
    }
    free(t);
    return rc ? rc : derive_triples(d);
}

int sisri_clip_info_read(clip_info *ci, const unsigned char *p, size_t len, uint64_t memlimit)
{
    return sisri_clip_info_read_ref(ci, p, len, memlimit, NULL, 0);
}

int sisri_clip_info_read_ref(clip_info *ci, const unsigned char *p, size_t len, uint64_t memlimit,
                       const char *ref_prefix, size_t ref_len)
{
    memset(ci, 0, sizeof *ci);
    sisr_rd r;
    sisr_rd_init(&r, p, len);
    ci->frames = sisr_rd_le64(&r);
    ci->flags = sisr_rd_u8(&r);
    /* the flags' own rules come before every field they govern (SPEC.md 5.1) */
    if ((ci->flags & SISR_CLIP_F_TRANSFORM) && (ci->flags & SISR_CLIP_F_LOSSLESS)) return SISR_E_CORRUPT;
    if ((ci->flags & SISR_CLIP_F_FK) && (ci->flags & SISR_CLIP_F_LOSSLESS)) return SISR_E_CORRUPT;
    if ((ci->flags & SISR_CLIP_F_CRLF) && (ci->flags & SISR_CLIP_F_CR)) return SISR_E_CORRUPT;
    if (ci->flags & SISR_CLIP_F_FLAGS2) {
        ci->flags2 = sisr_rd_u8(&r);
        if (r.err) return SISR_E_CORRUPT;
        if (ci->flags2 == 0 || (ci->flags2 & ~(unsigned)SISR_CLIP_F2_KNOWN) ||
            ((ci->flags2 & SISR_CLIP_F2_ZEROS) && !(ci->flags & SISR_CLIP_F_LOSSLESS)) ||
            ((ci->flags2 & SISR_CLIP_F2_PLAYBACK) && (ci->flags & (SISR_CLIP_F_LOSSLESS | SISR_CLIP_F_TRANSFORM))))
            return SISR_E_UNSUPPORTED;
    }
    ci->method = sisr_rd_u8(&r);
    if ((ci->flags2 & SISR_CLIP_F2_PLAYBACK) && ci->method != SISR_METHOD_PREDICTIVE && !r.err)
        return SISR_E_UNSUPPORTED;
    uint64_t bf = sisr_rd_varint(&r);
    ci->dict_id = sisr_rd_le32(&r);
    size_t n;
    const unsigned char *s = sisr_rd_bytes(&r, &n, SISR_LIMIT_NAME);
    if (!r.err) ci->name = dup_bytes(s, n);
    s = sisr_rd_bytes(&r, &n, 1024);
    if (!r.err) ci->frame_time_text = dup_bytes(s, n);
    uint64_t nj = sisr_rd_varint(&r), ne = sisr_rd_varint(&r);
    ci->max_error = sisr_rd_f64(&r);
    ci->max_pos_error = sisr_rd_f64(&r);
    if (ci->flags & SISR_CLIP_F_TRANSFORM) {
        ci->mean_error = sisr_rd_f64(&r);
        if (!(ci->mean_error > 0 && isfinite(ci->mean_error))) return SISR_E_CORRUPT;
    }
    if (ci->flags & SISR_CLIP_F_FK) {
        ci->max_fk_error = sisr_rd_f64(&r);
        ci->cm_per_unit = sisr_rd_f64(&r);
        unsigned u = sisr_rd_u8(&r);
        if (u > 1) return SISR_E_CORRUPT;
        ci->units_guessed = u == 0;
    }
    uint64_t C = sisr_rd_varint(&r);
    int fk = !!(ci->flags & SISR_CLIP_F_FK);
    unsigned ncls = fk ? 0 : sisr_rd_u8(&r);
    if (r.err) return SISR_E_CORRUPT;
    if (!ci->name || !ci->frame_time_text) return SISR_E_NOMEM;
    if (!sisri_clip_frame_time_ok(ci->frame_time_text)) return SISR_E_CORRUPT;
    if (fk && !(ci->max_fk_error > 0 && isfinite(ci->max_fk_error) && ci->cm_per_unit > 0 &&
                isfinite(ci->cm_per_unit)))
        return SISR_E_CORRUPT;
    if (ci->method > SISR_METHOD_SISR) return SISR_E_UNSUPPORTED;
    if (ci->method != SISR_METHOD_PREDICTIVE && ci->dict_id == 0 && !(ci->flags & SISR_CLIP_F_LOSSLESS))
        return SISR_E_CORRUPT; /* the model methods name their dictionary */
    if (ci->method == SISR_METHOD_PREDICTIVE && ci->dict_id != 0) return SISR_E_CORRUPT;
    if (bf == 0 || bf > SISR_LIMIT_BLOCK_FRAMES || C > SISR_LIMIT_CHANNELS ||
        nj > SISR_LIMIT_NODES || ne > SISR_LIMIT_NODES || ncls > 4 ||
        (!fk && C + 17 * ncls > sisr_rd_left(&r)))
        return SISR_E_CORRUPT;
    ci->block_frames = (uint32_t)bf;
    ci->njoints = (unsigned)nj;
    ci->nend_sites = (unsigned)ne;
    ci->desc.lossless = !!(ci->flags & SISR_CLIP_F_LOSSLESS);
    ci->desc.block_scale = fk;
    ci->desc.transform = !!(ci->flags & SISR_CLIP_F_TRANSFORM);
    ci->desc.zeros = !!(ci->flags2 & SISR_CLIP_F2_ZEROS);
    ci->desc.playback = !!(ci->flags2 & SISR_CLIP_F2_PLAYBACK);
    ci->desc.eol = (ci->flags & SISR_CLIP_F_CRLF) ? BVH_EOL_CRLF : (ci->flags & SISR_CLIP_F_CR) ? BVH_EOL_CR : BVH_EOL_LF;
    ci->desc.nchannels = (int)C;
    ci->desc.ch = calloc(C ? C : 1, sizeof(clip_channel));
    if (!ci->desc.ch) return SISR_E_NOMEM;
    int rc = fk ? read_fk_table(&r, &ci->desc) : read_channel_table(&r, ci, ncls);
    if (rc) return rc;
    if (rc) return rc;
    uint64_t plen = sisr_rd_varint(&r), soff = sisr_rd_varint(&r), slen = sisr_rd_varint(&r);
    ci->prefix_field = (size_t)(r.p - p);
    if (ci->flags & SISR_CLIP_F_PREFIX_REF) {
        ci->prefix_ref = sisr_rd_varint(&r);
        if (r.err || ci->prefix_ref < SISR_FILE_HEADER_LEN) return SISR_E_CORRUPT;
    }
    const unsigned char *z = sisr_rd_bytes(&r, &n, len);
    if (r.err || sisr_rd_left(&r) != 0) return SISR_E_CORRUPT;
    if (plen > BVH_MAX_HEADER || soff > plen || slen > plen - soff) return SISR_E_CORRUPT;
    if (plen > memlimit) return SISR_E_MEMLIMIT;
    unsigned long long fsz = ZSTD_getFrameContentSize(z, n);
    if (fsz != plen || ZSTD_findFrameCompressedSize(z, n) != n) return SISR_E_CORRUPT;
    if ((ci->flags & SISR_CLIP_F_PREFIX_REF) && !ref_prefix) {
        /* the caller reads the clip at prefix_ref and calls again with its prefix */
        ci->prefix_len = plen;
        return SISR_E_DICTIONARY;
    }
    ci->prefix = malloc(plen ? plen : 1);
    if (!ci->prefix) return SISR_E_NOMEM;
    /* the frame's raw-content dictionary (5.1): the vocabulary with VOCAB, then the earlier
     * clip's prefix with PREFIX_REF */
    sisr_buf dict = {0};
    if (ci->flags2 & SISR_CLIP_F2_VOCAB) {
        size_t vl;
        const unsigned char *v = sisri_vocab(&vl);
        if (!v) return SISR_E_NOMEM;
        sisr_buf_put(&dict, v, vl);
    }
    if (ci->flags & SISR_CLIP_F_PREFIX_REF) sisr_buf_put(&dict, ref_prefix, ref_len);
    if (dict.oom) {
        sisr_buf_free(&dict);
        return SISR_E_NOMEM;
    }
    size_t got;
    if (dict.len) {
        ZSTD_DCtx *dz = ZSTD_createDCtx();
        got = dz ? ZSTD_decompress_usingDict(dz, ci->prefix, plen, z, n, dict.data, dict.len) : 0;
        ZSTD_freeDCtx(dz);
        sisr_buf_free(&dict);
        if (!dz) return SISR_E_NOMEM;
    } else {
        got = ZSTD_decompress(ci->prefix, plen, z, n);
    }
    if (ZSTD_isError(got) || got != plen) return SISR_E_CORRUPT;
    ci->prefix_len = plen;
    ci->skeleton_off = soff;
    ci->skeleton_len = slen;
    return SISR_OK;
}

void sisri_clip_end_free(clip_end *ce)
{
    free(ce->blocks);
    free(ce->tail);
    memset(ce, 0, sizeof *ce);
}

int sisri_clip_end_add(clip_end *ce, uint64_t first, uint64_t n, uint64_t offset, uint32_t crc)
{
    if (ce->nblocks == ce->cap) {
        size_t cap = ce->cap ? ce->cap * 2 : 64;
        index_entry *b = realloc(ce->blocks, cap * sizeof *b);
        if (!b) return SISR_E_NOMEM;
        ce->blocks = b;
        ce->cap = cap;
    }
    ce->blocks[ce->nblocks++] = (index_entry){first, n, offset, crc};
    return SISR_OK;
}


int sisri_clip_end_read(clip_end *ce, const unsigned char *p, size_t len, uint64_t memlimit)
{
    memset(ce, 0, sizeof *ce);
    sisr_rd r;
    sisr_rd_init(&r, p, len);
    uint64_t nb = sisr_rd_varint(&r);
    if (r.err || nb > sisr_rd_left(&r) / 6) return SISR_E_CORRUPT;
    if (nb * sizeof(index_entry) > memlimit) return SISR_E_MEMLIMIT;
    uint64_t first = 0, off = 0;
    for (uint64_t i = 0; i < nb; i++) {
        uint64_t n = sisr_rd_varint(&r), d = sisr_rd_varint(&r);
        uint32_t crc = sisr_rd_le32(&r);
        if (r.err || n == 0 || n > SISR_LIMIT_BLOCK_FRAMES || d == 0 || off + d < off) return SISR_E_CORRUPT;
        off += d;
        int rc = sisri_clip_end_add(ce, first, n, off, crc);
        if (rc) return rc;
        first += n;
    }
    ce->frames = sisr_rd_varint(&r);
    ce->original_size = sisr_rd_varint(&r);
    ce->output_size = sisr_rd_varint(&r);
    ce->header_crc = sisr_rd_le32(&r);
    ce->motion_crc = sisr_rd_le32(&r);
    size_t tl;
    const unsigned char *t = sisr_rd_bytes(&r, &tl, len);
    if (r.err || sisr_rd_left(&r) != 0 || ce->frames != first) return SISR_E_CORRUPT;
    ce->tail = dup_bytes(t, tl);
    if (!ce->tail) return SISR_E_NOMEM;
    ce->tail_len = tl;
    return SISR_OK;
}

int sisri_clip_end_same(const clip_end *a, const clip_end *b)
{
    if (a->nblocks != b->nblocks || a->frames != b->frames || a->original_size != b->original_size ||
        a->output_size != b->output_size || a->header_crc != b->header_crc ||
        a->motion_crc != b->motion_crc || a->tail_len != b->tail_len ||
        (a->tail_len && memcmp(a->tail, b->tail, a->tail_len) != 0))
        return 0;
    for (size_t i = 0; i < a->nblocks; i++)
        if (a->blocks[i].first_frame != b->blocks[i].first_frame ||
            a->blocks[i].nframes != b->blocks[i].nframes || a->blocks[i].offset != b->blocks[i].offset ||
            a->blocks[i].text_crc != b->blocks[i].text_crc)
            return 0;
    return 1;
}

int sisri_clip_lossy_header(const clip_info *ci, uint64_t frames, block_text *out)
{
    const char *eol = bvh_eol_text(ci->desc.eol);
    size_t need = ci->skeleton_len + strlen(ci->frame_time_text) + 80;
    if (sisri_block_text_reserve(out, need)) return SISR_E_NOMEM;
    memcpy(out->text + out->len, ci->prefix + ci->skeleton_off, ci->skeleton_len);
    out->len += ci->skeleton_len;
    int k = snprintf(out->text + out->len, out->cap - out->len, "MOTION%sFrames: %llu%sFrame Time: %s%s",
                     eol, (unsigned long long)frames, eol, ci->frame_time_text, eol);
    if (k < 0) return SISR_E_GENERIC;
    out->len += (size_t)k;
    return SISR_OK;
}
