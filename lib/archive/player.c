/*
 * player.c - sisr_player (sisr.h "playback"): the pose of a clip at any time.
 *
 * At open the player copies what it needs out of the archive (sisri_archive_player_clip):
 * the compressed blocks, the channels, the skeleton and the dictionary.  A sample finds the
 * two frames around its time, decodes the blocks holding them if they are not among the two
 * kept, and blends the frames: positions linearly, each joint's rotation by slerp of its
 * quaternions (pose.c), its angles then read back in the joint's own channel order on the
 * branch nearest the earlier frame's angles.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SISR_EXPERIMENTAL
#include "archive.h"
#include "block_dec.h"
#include "dctx.h"
#include "pose.h"

#define PLAYER_SLOTS 2 /* decoded blocks kept: the frames around a block boundary */

struct sisr_player_s {
    player_clip pc;
    block_model_opt mo;
    int C;
    struct {
        long block;    /* -1: empty */
        float *v;      /* its frames, n x C */
        unsigned age;
    } slot[PLAYER_SLOTS];
    unsigned clock;
    block_text text;   /* lossless blocks: decoded text */
    double *a, *b, *mix;   /* C values of the two frames and of their blend */
    double *pos, *rot;     /* forward kinematics scratch */
    char message[256];
};

static int fail(sisr_player *p, int rc, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->message, sizeof p->message, fmt, ap);
    va_end(ap);
    return rc;
}

static int player_init(sisr_player *p)
{
    p->C = p->pc.desc.nchannels;
    if (p->pc.bases.n) p->mo.dict = &p->pc.bases;
    size_t C = p->C ? (size_t)p->C : 1, nn = p->pc.skel.nnodes ? (size_t)p->pc.skel.nnodes : 1;
    for (int s = 0; s < PLAYER_SLOTS; s++) {
        p->slot[s].block = -1;
        /* the largest block the index has (sisri_archive_player_clip checked it against the
         * memory limit), not the clip's nominal block size */
        p->slot[s].v = malloc((size_t)(p->pc.max_block ? p->pc.max_block : 1) * C * sizeof(float));
        if (!p->slot[s].v) return SISR_E_NOMEM;
    }
    p->a = malloc(C * sizeof *p->a);
    p->b = malloc(C * sizeof *p->b);
    p->mix = malloc(C * sizeof *p->mix);
    p->pos = malloc(3 * nn * sizeof *p->pos);
    p->rot = malloc(9 * nn * sizeof *p->rot);
    return p->a && p->b && p->mix && p->pos && p->rot ? SISR_OK : SISR_E_NOMEM;
}

int sisr_player_open(sisr_player **out, const sisr_archive *a, size_t clip)
{
    *out = NULL;
    sisr_player *p = calloc(1, sizeof *p);
    if (!p) return SISR_E_NOMEM;
    int rc = sisri_archive_player_clip(a, clip, &p->pc);
    if (rc == SISR_OK) rc = player_init(p);
    if (rc) {
        sisr_player_free(p);
        return rc;
    }
    *out = p;
    return SISR_OK;
}

int sisr_player_open_file(sisr_player **out, const char *path, const char *clip, char *err,
                          size_t errlen)
{
    *out = NULL;
    if (err && errlen) err[0] = 0;
    sisr_dctx *d = sisr_dctx_create();
    if (!d) return SISR_E_NOMEM;
    FILE *f = fopen(path, "rb");
    sisr_archive *a = NULL;
    int rc = f ? sisr_archive_open(d, f, &a) : SISR_E_IO;
    long i = 0;
    if (rc == SISR_OK && clip) {
        i = sisr_archive_find(a, clip);
        if (i < 0) rc = sisri_dctx_fail(d, SISR_E_PARAM, "no clip named '%s' in the archive", clip);
    }
    if (rc == SISR_OK) rc = sisr_player_open(out, a, (size_t)i);
    if (rc && err && errlen)
        snprintf(err, errlen, "%s: %s", path, !f ? "cannot open" : d->message[0] ? d->message :
                 sisr_error_name(rc));
    sisr_archive_close(a);
    if (f) fclose(f);
    sisr_dctx_free(d);
    return rc;
}

void sisr_player_free(sisr_player *p)
{
    if (!p) return;
    sisri_player_clip_free(&p->pc);
    for (int s = 0; s < PLAYER_SLOTS; s++) free(p->slot[s].v);
    sisri_block_text_free(&p->text);
    free(p->a);
    free(p->b);
    free(p->mix);
    free(p->pos);
    free(p->rot);
    free(p);
}

void sisr_x_player_forget(sisr_player *p)
{
    for (int s = 0; s < PLAYER_SLOTS; s++) p->slot[s].block = -1;
}

uint64_t sisr_player_frames(const sisr_player *p) { return p->pc.frames; }
double sisr_player_frame_time(const sisr_player *p) { return p->pc.frame_time; }
const sisr_skeleton *sisr_player_skeleton(const sisr_player *p) { return &p->pc.skel; }
const char *sisr_player_message(const sisr_player *p) { return p->message; }

size_t sisr_player_layout_size(const sisr_player *p, int layout)
{
    switch (layout) {
    case SISR_LAYOUT_CHANNELS: return (size_t)p->C;
    case SISR_LAYOUT_LOCAL_QT: return 7 * (size_t)p->pc.skel.njoints;
    case SISR_LAYOUT_WORLD: return 3 * (size_t)p->pc.skel.nnodes;
    default: return 0;
    }
}

/* Block b decoded into a slot (the least recently used one unless b is kept already). */
static int block_values(sisr_player *p, size_t b, const float **v)
{
    int s, old = 0;
    for (s = 0; s < PLAYER_SLOTS; s++) {
        if (p->slot[s].block == (long)b) break;
        if (p->slot[s].age < p->slot[old].age) old = s;
    }
    if (s == PLAYER_SLOTS) {
        const player_block *pb = &p->pc.blk[b];
        const unsigned char *payload = p->pc.data + pb->off;
        const block_model_opt *mo = pb->model ? &p->mo : NULL;
        uint64_t first;
        size_t n;
        s = old;
        p->slot[s].block = -1;
        int rc = SISR_E_LIMIT;
        if (!p->pc.desc.lossless)
            rc = sisri_block_decode_floats(&p->pc.desc, payload, pb->len, p->pc.block_frames, mo, &first,
                                           &n, NULL, p->slot[s].v, 0, (size_t)pb->n);
        if (rc == SISR_E_LIMIT) {
            /* lossless, or numbers too large for the shortcut: through the text */
            p->text.len = 0;
            rc = sisri_block_decode(&p->pc.desc, payload, pb->len, p->pc.block_frames, mo, &first, &n,
                                    &p->text);
            /* the block must be the one the index names before its text fills the slot, which
             * holds the index's frame count (a damaged text may hold more numbers) */
            if (rc == SISR_OK && (first != pb->first || n != pb->n)) rc = SISR_E_CORRUPT;
            if (rc == SISR_OK && sisri_crc32(0, p->text.text, p->text.len) != pb->text_crc) rc = SISR_E_CORRUPT;
            if (rc == SISR_OK) rc = sisri_dctx_text_floats(p->C, &p->text, 0, pb->n, p->slot[s].v);
        }
        if (rc == SISR_OK && (first != pb->first || n != pb->n)) rc = SISR_E_CORRUPT;
        if (rc) return fail(p, rc, "%s in block %zu (frames %llu..%llu)", sisr_error_name(rc), b,
                            (unsigned long long)pb->first, (unsigned long long)(pb->first + pb->n - 1));
        p->slot[s].block = (long)b;
    }
    p->slot[s].age = ++p->clock;
    *v = p->slot[s].v;
    return SISR_OK;
}

/* Frame f's values as doubles into out. */
static int frame_values(sisr_player *p, uint64_t f, double *out)
{
    size_t lo = 0, hi = p->pc.nblocks;
    while (lo + 1 < hi) { /* the last block starting at or before f */
        size_t mid = lo + (hi - lo) / 2;
        if (p->pc.blk[mid].first <= f) lo = mid;
        else hi = mid;
    }
    const float *v = NULL;
    int rc = block_values(p, lo, &v);
    if (rc) return rc;
    const float *row = v + (size_t)(f - p->pc.blk[lo].first) * (size_t)p->C;
    for (int c = 0; c < p->C; c++) out[c] = row[c];
    return SISR_OK;
}

/* The blend a fraction t of the way from frame values a to b, channel by channel of each
 * node: positions linearly, three rotation channels of distinct axes by slerp, others along
 * the shorter way round. */
static void blend(const sisr_skeleton *sk, const double *a, const double *b, double t, double *out)
{
    for (int j = 0; j < sk->nnodes; j++) {
        const sisr_joint *nd = &sk->nodes[j];
        int rot[6], axes[3], nrot = 0;
        for (int k = 0; k < nd->nch; k++) {
            int c = nd->first_channel + k;
            if (!BVH_IS_ROT(nd->ch[k])) {
                out[c] = a[c] + t * (b[c] - a[c]);
                continue;
            }
            double near = sisri_angle_near(b[c], a[c]);
            out[c] = a[c] + t * (near - a[c]); /* a lone angle: the shorter way round */
            if (nrot < 3) axes[nrot] = BVH_AXIS(nd->ch[k]);
            rot[nrot++] = c;
        }
        if (nrot != 3 || axes[0] == axes[1] || axes[1] == axes[2] || axes[0] == axes[2]) continue;
        double qa[4], qb[4], q[4], r[9], ref[3], e[3];
        sisri_pose_node_quat(nd, a, qa);
        sisri_pose_node_quat(nd, b, qb);
        sisri_quat_slerp(qa, qb, t, q);
        sisri_matrix_from_quat(q, r);
        /* of the two angle triples of the blend, the one nearest the frame before (where the
         * file's own triples flip between the two frames, a blend of the angles would lie
         * between the branches, nearest neither) */
        for (int k = 0; k < 3; k++) ref[k] = a[rot[k]];
        sisri_euler_from_matrix(r, axes, ref, e);
        for (int k = 0; k < 3; k++) out[rot[k]] = e[k];
    }
}

/* One pose in doubles (v: C values) written out in `layout`. */
static void write_layout(sisr_player *p, const double *v, int layout, float *out)
{
    const sisr_skeleton *sk = &p->pc.skel;
    if (layout == SISR_LAYOUT_CHANNELS) {
        for (int c = 0; c < p->C; c++) out[c] = (float)v[c];
    } else if (layout == SISR_LAYOUT_LOCAL_QT) {
        for (int j = 0; j < sk->nnodes; j++) {
            const sisr_joint *nd = &sk->nodes[j];
            if (nd->is_end_site) continue;
            double q[4], tr[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
            sisri_pose_node_quat(nd, v, q);
            double sign = q[3] < 0 ? -1 : 1; /* w >= 0 */
            for (int k = 0; k < nd->nch; k++)
                if (!BVH_IS_ROT(nd->ch[k])) tr[BVH_AXIS(nd->ch[k])] = v[nd->first_channel + k];
            for (int k = 0; k < 4; k++) *out++ = (float)(sign * q[k]);
            for (int k = 0; k < 3; k++) *out++ = (float)tr[k];
        }
    } else {
        sisri_fk_positions(sk, v, p->pos, p->rot);
        for (int k = 0; k < 3 * sk->nnodes; k++) out[k] = (float)p->pos[k];
    }
}

int sisr_player_frame(sisr_player *p, uint64_t f, int layout, float *out)
{
    p->message[0] = 0;
    if (layout < SISR_LAYOUT_CHANNELS || layout > SISR_LAYOUT_WORLD)
        return fail(p, SISR_E_PARAM, "unknown layout %d", layout);
    if (f >= p->pc.frames)
        return fail(p, SISR_E_PARAM, "frame %llu: the clip has %llu", (unsigned long long)f,
                    (unsigned long long)p->pc.frames);
    int rc = frame_values(p, f, p->a);
    if (rc) return rc;
    write_layout(p, p->a, layout, out); /* float -> double -> float: the decoded floats */
    return SISR_OK;
}

int sisr_player_frames_into(sisr_player *p, uint64_t first, uint64_t count, int layout,
                            float *out)
{
    p->message[0] = 0;
    size_t n = sisr_player_layout_size(p, layout);
    if (n == 0 && layout != SISR_LAYOUT_CHANNELS)
        return fail(p, SISR_E_PARAM, "unknown layout %d", layout);
    if (first > p->pc.frames || count > p->pc.frames - first)
        return fail(p, SISR_E_PARAM, "frames %llu..%llu: the clip has %llu",
                    (unsigned long long)first, (unsigned long long)(first + count),
                    (unsigned long long)p->pc.frames);
    for (uint64_t i = 0; i < count; i++) {
        int rc = sisr_player_frame(p, first + i, layout, out + i * n);
        if (rc) return rc;
    }
    return SISR_OK;
}

int sisr_player_sample(sisr_player *p, double t, int layout, float *out)
{
    p->message[0] = 0;
    if (layout < SISR_LAYOUT_CHANNELS || layout > SISR_LAYOUT_WORLD)
        return fail(p, SISR_E_PARAM, "unknown layout %d", layout);
    if (isnan(t)) return fail(p, SISR_E_PARAM, "the time is not a number");
    if (p->pc.frames == 0) return fail(p, SISR_E_PARAM, "the clip has no frames");
    uint64_t last = p->pc.frames - 1;
    double ft = p->pc.frame_time, f = ft > 0 ? t / ft : 0;
    if (!(f > 0)) f = 0; /* also -inf, and a clip whose frame time is 0 */
    if (f >= (double)last) f = (double)last;
    double k = floor(f), alpha = f - k;
    uint64_t f0 = (uint64_t)k;
    /* within 1e-9 of a frame: that frame exactly (t = k * frame time rarely divides back
     * to k in binary64) */
    if (alpha > 1 - 1e-9) {
        f0++;
        alpha = 0;
    }
    if (alpha < 1e-9 || f0 >= last) return sisr_player_frame(p, f0 > last ? last : f0, layout, out);
    int rc = frame_values(p, f0, p->a);
    if (rc == SISR_OK) rc = frame_values(p, f0 + 1, p->b);
    if (rc) return rc;
    blend(&p->pc.skel, p->a, p->b, alpha, p->mix);
    write_layout(p, p->mix, layout, out);
    return SISR_OK;
}
