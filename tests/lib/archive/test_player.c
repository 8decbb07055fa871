/*
 * test_player.c - sisr_player (sisr.h "playback") and its rotation arithmetic (pose.h):
 *
 *   pose         every Euler order: angles -> matrix -> angles gives the same rotation (and,
 *                with the angles as reference, the same angles); quaternion <-> matrix; slerp
 *                ends, midpoint, shorter arc
 *   frames       every frame of the sample clips (lossy, lossless, blocks of 16, the sparse
 *                model, a world-space bound) at t = k * frame time equals
 *                sisr_archive_decode_frames' floats, in any order of access
 *   between      a time between frames against an independent blend: quaternions composed
 *                from axis quaternions (no matrices), slerp written here, positions lerped;
 *                the world layout against sisr_skeleton_positions of the channels layout
 *   wraps        an angle through +-180 and an Euler flip (the twin triple of a rotation)
 *                blend along the short way
 *   threads      4 threads, each its own player of one shared archive: the same floats as
 *                one thread
 *   playback     the playback coding (SISR_P_PLAYBACK, SPEC.md 6.12): players on such files
 *                as above, and every frame's floats bit for bit those of the range-coded file
 *                of the same clip and settings (SISR_P_PLAYBACK 0), on the sample clips and
 *                every corpus clip
 *   errors       NaN time, an unknown layout, a frame past the end, a missing file, a
 *                corrupt one, an unknown clip name
 */
#define _GNU_SOURCE
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "pose.h"
#include "sisr.h"

#define PI 3.14159265358979323846

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static double mat_diff(const double a[9], const double b[9])
{
    double m = 0;
    for (int k = 0; k < 9; k++) m = fmax(m, fabs(a[k] - b[k]));
    return m;
}

static void compose(const int ax[3], const double e[3], double r[9])
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(r, I, sizeof I);
    for (int k = 0; k < 3; k++) sisri_rotate_about_axis(r, ax[k], e[k]);
}

static void test_pose(void)
{
    static const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    uint64_t s = 7;
    for (int o = 0; o < 6; o++) {
        double worst = 0, worst_angles = 0, worst_q = 0;
        for (int i = 0; i < 2000; i++) {
            double e[3] = {360 * urand(&s) - 180, 178 * urand(&s) - 89, 360 * urand(&s) - 180}, r[9], back[9];
            if (i < 4) e[1] = i < 2 ? 90 : -90; /* gimbal lock */
            compose(orders[o], e, r);
            double ref[3] = {e[0] + 3 * urand(&s), e[1], e[2] - 2 * urand(&s)}, out[3];
            sisri_euler_from_matrix(r, orders[o], ref, out);
            compose(orders[o], out, back);
            worst = fmax(worst, mat_diff(r, back));
            if (i >= 4)
                for (int k = 0; k < 3; k++) worst_angles = fmax(worst_angles, fabs(out[k] - e[k]));
            double q[4], rq[9];
            sisri_quat_from_matrix(r, q);
            sisri_matrix_from_quat(q, rq);
            worst_q = fmax(worst_q, mat_diff(r, rq));
        }
        CHECKF(worst < 1e-9, "pose: order %d%d%d: Euler angles back to the same rotation (max %.2g)",
               orders[o][0], orders[o][1], orders[o][2], worst);
        CHECKF(worst_angles < 1e-7, "pose: order %d%d%d: ... and the same angles near them (max %.2g deg)",
               orders[o][0], orders[o][1], orders[o][2], worst_angles);
        CHECKF(worst_q < 1e-12, "pose: order %d%d%d: quaternion and back (max %.2g)", orders[o][0],
               orders[o][1], orders[o][2], worst_q);
    }
    /* a node's quaternion from its half angles against its matrix, for channel lines of
     * every order, with position channels among them and repeated axes */
    static const unsigned char lines[4][6] = {{SISR_XPOS, SISR_ZROT, SISR_YPOS, SISR_XROT, SISR_YROT, SISR_ZPOS},
                                              {SISR_YROT, SISR_XROT, SISR_ZROT},
                                              {SISR_XROT, SISR_YROT, SISR_XROT},
                                              {SISR_ZROT, SISR_XROT}};
    static const int nch[4] = {6, 3, 3, 2};
    double worst_nq = 0;
    for (int l = 0; l < 4; l++)
        for (int i = 0; i < 500; i++) {
            sisr_joint nd;
            memset(&nd, 0, sizeof nd);
            nd.nch = nch[l];
            memcpy(nd.ch, lines[l], 6);
            double v[6], r[9], q[4], rq[9];
            for (int k = 0; k < 6; k++) v[k] = 720 * urand(&s) - 360;
            sisri_pose_node_matrix(&nd, v, r);
            sisri_pose_node_quat(&nd, v, q);
            sisri_matrix_from_quat(q, rq);
            worst_nq = fmax(worst_nq, mat_diff(r, rq));
        }
    CHECKF(worst_nq < 1e-12, "pose: a node's quaternion from half angles is its matrix's rotation (max %.2g)", worst_nq);
    /* the twin triple of a rotation, with the twin as reference: the twin comes back */
    int ax[3] = {2, 0, 1};
    double e[3] = {30, 40, 50}, twin[3] = {210, 140, 230}, r[9], r2[9], out[3];
    compose(ax, e, r);
    compose(ax, twin, r2);
    CHECK(mat_diff(r, r2) < 1e-12, "pose: (a + 180, 180 - b, c + 180) is the same rotation");
    sisri_euler_from_matrix(r, ax, twin, out);
    CHECK(fabs(out[0] - 210) + fabs(out[1] - 140) + fabs(out[2] - 230) < 1e-9,
          "pose: the twin triple read back near the twin");
    /* slerp */
    double qa[4] = {0, 0, 0, 1}, qb[4] = {0, 0, sin(PI / 4), cos(PI / 4)}, q[4], qn[4];
    sisri_quat_slerp(qa, qb, 0, q);
    CHECK(fabs(q[3] - 1) < 1e-15, "slerp: t = 0 is the first");
    sisri_quat_slerp(qa, qb, 1, q);
    CHECK(fabs(q[2] - qb[2]) + fabs(q[3] - qb[3]) < 1e-15, "slerp: t = 1 is the second");
    sisri_quat_slerp(qa, qb, 0.5, q);
    CHECK(fabs(q[2] - sin(PI / 8)) + fabs(q[3] - cos(PI / 8)) < 1e-15, "slerp: the midpoint of 90 deg is 45");
    double nb[4] = {-qb[0], -qb[1], -qb[2], -qb[3]};
    sisri_quat_slerp(qa, nb, 0.5, qn);
    CHECK(fabs(fabs(qn[2]) - sin(PI / 8)) + fabs(fabs(qn[3]) - cos(PI / 8)) < 1e-15,
          "slerp: -q as the second end takes the same shorter arc");
}

/* ---------------------------------------------------------------- files */

static unsigned char *slurp(FILE *f, size_t *n)
{
    fflush(f);
    fseeko(f, 0, SEEK_END);
    long sz = ftell(f);
    unsigned char *p = malloc(sz > 0 ? (size_t)sz : 1);
    rewind(f);
    *n = sz > 0 && fread(p, 1, (size_t)sz, f) == (size_t)sz ? (size_t)sz : 0;
    return p;
}

/* `path` compressed with (param, value) pairs into a temporary file, rewound. */
static FILE *encode(const char *path, const int *params, const double *values, int np)
{
    sisr_cctx *c = sisr_cctx_create();
    FILE *in = fopen(path, "rb"), *out = tmpfile();
    int rc = in && out ? SISR_OK : SISR_E_IO;
    for (int k = 0; k < np && !rc; k++) rc = sisr_cctx_set_param(c, (sisr_param)params[k], values[k]);
    if (!rc) rc = sisr_compress_stream(c, in, path, out);
    if (in) fclose(in);
    sisr_cctx_free(c);
    if (rc) {
        if (out) fclose(out);
        return NULL;
    }
    rewind(out);
    return out;
}

typedef struct {
    const char *name, *path;
    int np;
    int params[3];
    double values[3];
} setting;

static const setting SETTINGS[] = {
    {"walk default", "corpus/bvh/walk.bvh", 0, {0}, {0}},
    {"run lossless, blocks of 16", "corpus/bvh/run.bvh", 2, {SISR_P_LOSSLESS, SISR_P_BLOCK_FRAMES}, {1, 16}},
    {"jump -9, blocks of 16", "corpus/bvh/jump.bvh", 2, {SISR_P_LEVEL, SISR_P_BLOCK_FRAMES}, {9, 16}},
    {"walk the sparse model", "corpus/bvh/walk.bvh", 2, {SISR_P_METHOD, SISR_P_BLOCK_FRAMES}, {SISR_METHOD_SISR, 64}},
    {"walk30_allpos fk 1", "corpus/bvh/walk30_allpos.bvh", 1, {SISR_P_MAX_FK_ERROR}, {1}},
    {"run mean 0.25", "corpus/bvh/run.bvh", 1, {SISR_P_MEAN_ERROR}, {0.25}},
    {"walk playback", "corpus/bvh/walk.bvh", 1, {SISR_P_PLAYBACK}, {1}},
    {"jump playback -9, blocks of 16", "corpus/bvh/jump.bvh", 3, {SISR_P_PLAYBACK, SISR_P_LEVEL, SISR_P_BLOCK_FRAMES}, {1, 9, 16}},
    {"walk30_allpos playback fk 1", "corpus/bvh/walk30_allpos.bvh", 2, {SISR_P_PLAYBACK, SISR_P_MAX_FK_ERROR}, {1, 1}},
};

/* The settings of a playback test, the range-coded twin of each, with which its floats must
 * agree bit for bit. */
static const setting PLAYBACK_TWINS[] = {
    {"walk", "corpus/bvh/walk.bvh", 0, {0}, {0}},
    {"run -1", "corpus/bvh/run.bvh", 1, {SISR_P_LEVEL}, {1}},
    {"jump -9, blocks of 16", "corpus/bvh/jump.bvh", 2, {SISR_P_LEVEL, SISR_P_BLOCK_FRAMES}, {9, 16}},
    {"walk30_allpos fk 1", "corpus/bvh/walk30_allpos.bvh", 1, {SISR_P_MAX_FK_ERROR}, {1}},
    {"walk max error 0.001", "corpus/bvh/walk.bvh", 1, {SISR_P_MAX_ERROR}, {0.001}},
};

/* The quaternion of a node's rotation channels composed from axis quaternions. */
static void node_quat(const sisr_joint *nd, const double *v, double q[4])
{
    double r[4] = {0, 0, 0, 1};
    for (int k = 0; k < nd->nch; k++) {
        if (nd->ch[k] < SISR_XROT) continue;
        double h = v[nd->first_channel + k] * PI / 360, a[4] = {0, 0, 0, cos(h)}, t[4];
        a[nd->ch[k] - SISR_XROT] = sin(h);
        /* t = r * a */
        t[3] = r[3] * a[3] - r[0] * a[0] - r[1] * a[1] - r[2] * a[2];
        t[0] = r[3] * a[0] + r[0] * a[3] + r[1] * a[2] - r[2] * a[1];
        t[1] = r[3] * a[1] - r[0] * a[2] + r[1] * a[3] + r[2] * a[0];
        t[2] = r[3] * a[2] + r[0] * a[1] - r[1] * a[0] + r[2] * a[3];
        memcpy(r, t, sizeof t);
    }
    memcpy(q, r, sizeof r);
}

static void own_slerp(const double a[4], const double b[4], double t, double out[4])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], bb[4];
    for (int k = 0; k < 4; k++) bb[k] = d < 0 ? -b[k] : b[k];
    d = fabs(d);
    double th = acos(fmin(1, d)), wa = 1 - t, wb = t;
    if (th > 1e-9) {
        wa = sin((1 - t) * th) / sin(th);
        wb = sin(t * th) / sin(th);
    }
    for (int k = 0; k < 4; k++) out[k] = wa * a[k] + wb * bb[k];
}

static void test_file(const setting *st)
{
    FILE *f = encode(st->path, st->params, st->values, st->np);
    if (!CHECKF(f != NULL, "%s: encode", st->name)) return;
    sisr_dctx *d = sisr_dctx_create();
    sisr_archive *a = NULL;
    sisr_player *p = NULL;
    int rc = sisr_archive_open(d, f, &a);
    if (rc == SISR_OK) rc = sisr_player_open(&p, a, 0);
    if (!CHECKF(rc == SISR_OK, "%s: open a player (%s)", st->name, sisr_dctx_message(d))) goto done;
    uint64_t F = sisr_player_frames(p);
    const sisr_skeleton *sk = sisr_player_skeleton(p);
    int C = sk->nchannels;
    double ft = sisr_player_frame_time(p);
    float *all = malloc((size_t)F * (size_t)C * sizeof *all), *out = malloc(((size_t)C + 7 * (size_t)sk->nnodes) * sizeof *out);
    rc = sisr_archive_decode_frames(a, 0, 0, F, all);
    CHECKF(rc == SISR_OK && sisr_player_layout_size(p, SISR_LAYOUT_CHANNELS) == (size_t)C &&
           sisr_player_layout_size(p, SISR_LAYOUT_LOCAL_QT) == 7 * (size_t)sk->njoints &&
           sisr_player_layout_size(p, SISR_LAYOUT_WORLD) == 3 * (size_t)sk->nnodes,
           "%s: %llu frames of %d channels, layout sizes", st->name, (unsigned long long)F, C);
    /* every frame at its time, forwards, then backwards and strided (other blocks first) */
    size_t bad = 0;
    for (int pass = 0; pass < 3; pass++)
        for (uint64_t i = 0; i < F; i++) {
            uint64_t k = pass == 0 ? i : pass == 1 ? F - 1 - i : (i * 37) % F;
            if (sisr_player_sample(p, (double)k * ft, SISR_LAYOUT_CHANNELS, out) ||
                memcmp(out, all + k * (uint64_t)C, (size_t)C * sizeof *out) != 0)
                bad++;
        }
    CHECKF(bad == 0, "%s: at t = k * frame time every frame is the decoded one (%zu differ)", st->name, bad);
    /* the local quaternions of a frame: the independent composition of its decoded angles */
    {
        float *q7 = malloc(7 * (size_t)sk->njoints * sizeof *q7);
        double *fv = malloc((size_t)C * sizeof *fv), wq0 = 0;
        for (uint64_t k = 0; k < F; k += 5) {
            sisr_player_frame(p, k, SISR_LAYOUT_LOCAL_QT, q7);
            for (int c = 0; c < C; c++) fv[c] = all[k * (uint64_t)C + (uint64_t)c];
            int jj = 0;
            for (int j = 0; j < sk->nnodes; j++) {
                if (sk->nodes[j].is_end_site) continue;
                double q[4], dot = 0;
                node_quat(&sk->nodes[j], fv, q);
                for (int c = 0; c < 4; c++) dot += q[c] * q7[7 * jj + c];
                wq0 = fmax(wq0, 1 - fabs(dot));
                if (q7[7 * jj + 3] < 0) wq0 = 1; /* w >= 0 */
                jj++;
            }
        }
        CHECKF(wq0 < 1e-7, "%s: a frame's local quaternions (w >= 0) are its angles' (1 - |dot| max %.2g)", st->name, wq0);
        free(q7);
        free(fv);
    }
    /* the world layout at frame times: the kinematics of the decoded frame */
    double *v = malloc((size_t)C * sizeof *v), *pos = malloc(3 * (size_t)sk->nnodes * sizeof *pos),
           *scr = malloc(9 * (size_t)sk->nnodes * sizeof *scr);
    double worst = 0;
    for (uint64_t k = 0; k < F; k += 7) {
        sisr_player_frame(p, k, SISR_LAYOUT_WORLD, out);
        for (int c = 0; c < C; c++) v[c] = all[k * (uint64_t)C + (uint64_t)c];
        sisr_skeleton_positions(sk, v, pos, scr);
        for (int j = 0; j < 3 * sk->nnodes; j++) worst = fmax(worst, fabs(out[j] - (float)pos[j]));
    }
    CHECKF(worst == 0, "%s: the world layout of a frame is its forward kinematics (max %.2g)", st->name, worst);
    /* frames into an array in one call (what the Python package uses): frame by frame's */
    for (int layout = SISR_LAYOUT_CHANNELS; layout <= SISR_LAYOUT_WORLD; layout++) {
        size_t n = sisr_player_layout_size(p, layout);
        uint64_t first = F / 3, count = F - first;
        float *many = malloc((size_t)count * n * sizeof *many), *one = malloc(n * sizeof *one);
        size_t differ = 0;
        rc = sisr_player_frames_into(p, first, count, layout, many);
        for (uint64_t k = 0; k < count && rc == SISR_OK; k++)
            if (sisr_player_frame(p, first + k, layout, one) || memcmp(one, many + k * n, n * sizeof *one)) differ++;
        CHECKF(rc == SISR_OK && differ == 0, "%s: sisr_player_frames_into layout %d, frames %llu.., is frame by frame's (%zu differ)",
               st->name, layout, (unsigned long long)first, differ);
        free(many);
        free(one);
    }
    /* between frames: against the independent blend */
    double wq = 0, wt = 0, wworld = 0, wbranch = 0;
    float *qt = malloc(7 * (size_t)sk->njoints * sizeof *qt), *w = malloc(3 * (size_t)sk->nnodes * sizeof *w);
    double *va = malloc((size_t)C * sizeof *va), *vb = malloc((size_t)C * sizeof *vb);
    for (uint64_t k = 0; k + 1 < F; k += 3) {
        double alpha = 0.1 + 0.8 * (double)(k % 10) / 10;
        double t = ((double)k + alpha) * ft;
        sisr_player_sample(p, t, SISR_LAYOUT_LOCAL_QT, qt);
        sisr_player_sample(p, t, SISR_LAYOUT_CHANNELS, out);
        sisr_player_sample(p, t, SISR_LAYOUT_WORLD, w);
        alpha = t / ft - (double)k; /* what the player computes */
        const float *fa = all + k * (uint64_t)C, *fb = fa + C;
        for (int c = 0; c < C; c++) va[c] = fa[c], vb[c] = fb[c];
        int jj = 0;
        for (int j = 0; j < sk->nnodes; j++) {
            const sisr_joint *nd = &sk->nodes[j];
            if (nd->is_end_site) continue;
            double q0[4], q1[4], q[4], tr[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
            node_quat(nd, va, q0);
            node_quat(nd, vb, q1);
            own_slerp(q0, q1, alpha, q);
            double dot = 0;
            for (int c = 0; c < 4; c++) dot += q[c] * qt[7 * jj + c];
            wq = fmax(wq, 1 - fabs(dot));
            for (int c = 0; c < nd->nch; c++) {
                int ch = nd->first_channel + c;
                if (nd->ch[c] < SISR_XROT) tr[nd->ch[c]] = va[ch] + alpha * (vb[ch] - va[ch]);
            }
            for (int c = 0; c < 3; c++) wt = fmax(wt, fabs(tr[c] - qt[7 * jj + 4 + c]));
            jj++;
        }
        /* the blended angles of a triple are, of the blend's two equivalent triples (a + 180,
         * 180 - b, c + 180 is the other), the one nearer the earlier frame's, each angle within
         * 180 deg of that frame's (sisr.h: "on the branch nearest the frame before") */
        for (int j = 0; j < sk->nnodes; j++) {
            const sisr_joint *nd = &sk->nodes[j];
            int rc3[3], nr = 0;
            for (int c = 0; c < nd->nch && nr < 3; c++)
                if (nd->ch[c] >= SISR_XROT) rc3[nr++] = nd->first_channel + c;
            if (nr != 3) continue;
            double d1 = 0, d2 = 0;
            for (int c = 0; c < 3; c++) {
                double o = out[rc3[c]], ref = va[rc3[c]];
                double tw = c == 1 ? 180 - o : o + 180;
                tw += 360.0 * nearbyint((ref - tw) / 360.0);
                d1 += (o - ref) * (o - ref);
                d2 += (tw - ref) * (tw - ref);
                if (fabs(o - ref) > 180.001) wbranch = fmax(wbranch, 1000);
            }
            if (d1 > d2 + 1e-6) wbranch = fmax(wbranch, sqrt(d1) - sqrt(d2));
        }
        for (int c = 0; c < C; c++) v[c] = out[c];
        sisr_skeleton_positions(sk, v, pos, scr);
        for (int j = 0; j < 3 * sk->nnodes; j++) wworld = fmax(wworld, fabs(w[j] - pos[j]));
    }
    CHECKF(wq < 1e-6, "%s: between frames the joints' quaternions are the slerp of the frames' (1 - |dot| max %.2g)",
           st->name, wq);
    CHECKF(wt < 1e-4, "%s: ... and their translations the lerp (max %.2g units)", st->name, wt);
    CHECKF(wworld < 1e-2, "%s: ... and the world layout the kinematics of the channels layout (max %.2g units)",
           st->name, wworld);
    CHECKF(wbranch == 0, "%s: ... and each triple of the channels layout on the branch nearest the earlier "
           "frame (worst %.2g deg nearer the other)", st->name, wbranch);
    free(qt);
    free(w);
    free(va);
    free(vb);
    free(v);
    free(pos);
    free(scr);
    free(all);
    free(out);
done:
    sisr_player_free(p);
    sisr_archive_close(a);
    sisr_dctx_free(d);
    fclose(f);
}

/* ---------------------------------------------------------------- wraps and flips */

static const char WRAP_BVH[] =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Arm\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 10 0 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 4\nFrame Time: 0.1\n"
    /* the hips' Z through +-180; the arm's triple flipped to its twin (a + 180, 180 - b,
     * c + 180) of nearly the same rotation */
    "0 0 0 179 0 0 30 40 50\n"
    "1 2 3 -179 0 0 211 139 231\n"
    "2 4 6 -170 10 0 31 41 51\n"
    "3 6 9 -160 10 0 32 42 52\n";

static void test_wraps(void)
{
    char path[] = "/tmp/sisr-player-XXXXXX";
    int fd = mkstemp(path);
    FILE *w = fd >= 0 ? fdopen(fd, "wb") : NULL;
    if (!CHECK(w != NULL, "wraps: a temporary clip")) return;
    fputs(WRAP_BVH, w);
    fclose(w);
    int params[1] = {SISR_P_MAX_ERROR};
    double values[1] = {0.01};
    FILE *f = encode(path, params, values, 1);
    remove(path);
    if (!CHECK(f != NULL, "wraps: encode")) return;
    /* through sisr_player_open_file: the file by its path */
    char sisr_path[] = "/tmp/sisr-player-XXXXXX";
    fd = mkstemp(sisr_path);
    size_t n;
    unsigned char *img = slurp(f, &n);
    fclose(f);
    FILE *o = fdopen(fd, "wb");
    fwrite(img, 1, n, o);
    fclose(o);
    free(img);
    sisr_player *p = NULL;
    char err[256];
    int rc = sisr_player_open_file(&p, sisr_path, NULL, err, sizeof err);
    if (!CHECKF(rc == SISR_OK, "wraps: sisr_player_open_file (%s)", err)) goto done;
    float out[9], qt[14];
    sisr_player_sample(p, 0.05, SISR_LAYOUT_CHANNELS, out);
    CHECKF(fabs(fabs(out[3]) - 180) < 0.01, "wraps: 179 -> -179 blends through 180, not 0 (%g)", out[3]);
    float f0[9], f1[9];
    sisr_player_frame(p, 0, SISR_LAYOUT_CHANNELS, f0);
    sisr_player_frame(p, 1, SISR_LAYOUT_CHANNELS, f1);
    CHECKF(fabs(out[0] - 0.5 * (f0[0] + f1[0])) < 1e-6 && fabs(out[2] - 0.5 * (f0[2] + f1[2])) < 1e-6,
           "wraps: positions halfway (%g %g)", out[0], out[2]);
    sisr_player_sample(p, 0.05, SISR_LAYOUT_LOCAL_QT, qt);
    /* the arm's rotation halfway is within a degree of both ends: not a swing through 180 */
    double e0[3] = {30, 40, 50}, r0[9], q0[4];
    int ax[3] = {2, 0, 1};
    compose(ax, e0, r0);
    sisri_quat_from_matrix(r0, q0);
    double dot = fabs(q0[0] * qt[7] + q0[1] * qt[8] + q0[2] * qt[9] + q0[3] * qt[10]);
    CHECKF(2 * acos(fmin(1, dot)) * 180 / PI < 1.5, "wraps: an Euler flip blends along the short way (%.3g deg from frame 0)",
           2 * acos(fmin(1, dot)) * 180 / PI);
    CHECKF(fabs(out[6] - 30.5) < 2 || fabs(out[6] - 210.5) < 2, "wraps: the flipped joint's angles stay on a branch near the frames' (%g %g %g)",
           out[6], out[7], out[8]);
    /* clamping */
    float a[9], b[9];
    sisr_player_sample(p, -5, SISR_LAYOUT_CHANNELS, a);
    sisr_player_frame(p, 0, SISR_LAYOUT_CHANNELS, b);
    CHECK(memcmp(a, b, sizeof a) == 0, "sample before the start is frame 0");
    sisr_player_sample(p, 1e9, SISR_LAYOUT_CHANNELS, a);
    sisr_player_frame(p, 3, SISR_LAYOUT_CHANNELS, b);
    CHECK(memcmp(a, b, sizeof a) == 0, "sample after the end is the last frame");
    /* errors */
    CHECK(sisr_player_sample(p, NAN, SISR_LAYOUT_CHANNELS, a) == SISR_E_PARAM && sisr_player_message(p)[0],
          "errors: a NaN time is SISR_E_PARAM, with a message");
    CHECK(sisr_player_sample(p, 0, 7, a) == SISR_E_PARAM && sisr_player_layout_size(p, 7) == 0,
          "errors: an unknown layout is SISR_E_PARAM");
    CHECK(sisr_player_frame(p, 4, SISR_LAYOUT_CHANNELS, a) == SISR_E_PARAM, "errors: a frame past the end");
    CHECK(sisr_player_frames_into(p, 3, 2, SISR_LAYOUT_CHANNELS, a) == SISR_E_PARAM &&
              sisr_player_frames_into(p, 0, 1, 9, a) == SISR_E_PARAM &&
              sisr_player_frames_into(p, 4, 0, SISR_LAYOUT_CHANNELS, a) == SISR_OK,
          "errors: sisr_player_frames_into past the end or of an unknown layout; an empty range at the end");
    sisr_player_free(p);
    p = NULL;
    CHECK(sisr_player_open_file(&p, sisr_path, "no/such.bvh", err, sizeof err) == SISR_E_PARAM && !p &&
              strstr(err, "no/such.bvh"), "errors: an unknown clip name");
    CHECK(sisr_player_open_file(&p, "/nonexistent/x.sisr", NULL, err, sizeof err) != SISR_OK && !p &&
              strstr(err, "/nonexistent/x.sisr"), "errors: a missing file, named in the message");
    /* a flipped byte in the middle of the file: corrupt at open (CRCs) */
    FILE *g = fopen(sisr_path, "r+b");
    fseek(g, 0, SEEK_END);
    long len = ftell(g);
    fseek(g, len / 2, SEEK_SET);
    int c = fgetc(g);
    fseek(g, len / 2, SEEK_SET);
    fputc(c ^ 0x55, g);
    fclose(g);
    rc = sisr_player_open_file(&p, sisr_path, NULL, err, sizeof err);
    CHECKF(rc != SISR_OK && !p && err[0], "errors: a damaged file is refused (%s)", err);
done:
    sisr_player_free(p);
    remove(sisr_path);
}

/* ---------------------------------------------------------------- threads */

typedef struct {
    const sisr_archive *a;
    float *out;
    size_t per;
    int rc;
} worker;

static void *play(void *arg)
{
    worker *wk = arg;
    sisr_player *p = NULL;
    wk->rc = sisr_player_open(&p, wk->a, 0);
    if (wk->rc) return NULL;
    double dur = (double)sisr_player_frames(p) * sisr_player_frame_time(p);
    uint64_t s = 99;
    size_t C = sisr_player_layout_size(p, SISR_LAYOUT_CHANNELS), W = sisr_player_layout_size(p, SISR_LAYOUT_WORLD);
    float *o = wk->out;
    for (int i = 0; i < 300 && !wk->rc; i++) {
        double t = i < 150 ? i * 0.01 : dur * urand(&s); /* sequential, then random times */
        wk->rc = sisr_player_sample(p, t, SISR_LAYOUT_CHANNELS, o);
        if (!wk->rc) wk->rc = sisr_player_sample(p, t, SISR_LAYOUT_WORLD, o + C);
        o += C + W;
    }
    sisr_player_free(p);
    return NULL;
}

static void test_threads(void)
{
    int params[1] = {SISR_P_BLOCK_FRAMES};
    double values[1] = {32};
    FILE *f = encode("corpus/bvh/walk.bvh", params, values, 1);
    if (!CHECK(f != NULL, "threads: encode")) return;
    sisr_dctx *d = sisr_dctx_create();
    sisr_archive *a = NULL;
    if (sisr_archive_open(d, f, &a) != SISR_OK) {
        CHECK(0, "threads: open");
        goto done;
    }
    {
        size_t per = 0;
        sisr_player *p = NULL;
        if (sisr_player_open(&p, a, 0) == SISR_OK)
            per = 300 * (sisr_player_layout_size(p, SISR_LAYOUT_CHANNELS) + sisr_player_layout_size(p, SISR_LAYOUT_WORLD));
        sisr_player_free(p);
        worker one = {a, malloc(per * sizeof(float)), per, 0};
        play(&one);
        worker wk[4];
        pthread_t th[4];
        for (int k = 0; k < 4; k++) {
            wk[k] = (worker){a, malloc(per * sizeof(float)), per, 0};
            pthread_create(&th[k], NULL, play, &wk[k]);
        }
        int same = one.rc == SISR_OK;
        for (int k = 0; k < 4; k++) {
            pthread_join(th[k], NULL);
            same = same && wk[k].rc == SISR_OK && memcmp(wk[k].out, one.out, per * sizeof(float)) == 0;
            free(wk[k].out);
        }
        CHECKF(same && per > 0, "threads: 4 players of one archive at once, each the floats of one thread alone (%zu floats)", per);
        free(one.out);
    }
    /* the memory limit: walk30_allpos (240 frames of 144 channels, one block) needs 3.35 MB to
     * decode (SPEC.md 8: 240 x 145 x 96 bytes and its 3826-byte prefix), a player 0.28 MB
     * more for its two decoded blocks: under 3.45 MB the decoder fits, the player does not */
    {
        FILE *g = encode("corpus/bvh/walk30_allpos.bvh", NULL, NULL, 0);
        sisr_dctx *d2 = sisr_dctx_create();
        sisr_archive *a2 = NULL;
        sisr_player *p = NULL;
        sisr_dctx_set_memlimit(d2, 3450000);
        int rc = g ? sisr_archive_open(d2, g, &a2) : SISR_E_IO;
        float *v = malloc(240 * 144 * sizeof *v);
        CHECK(rc == SISR_OK && sisr_archive_decode_frames(a2, 0, 0, 240, v) == SISR_OK,
              "memory: under a 3.45 MB limit the clip decodes");
        rc = rc ? rc : sisr_player_open(&p, a2, 0);
        CHECKF(rc == SISR_E_MEMLIMIT && !p, "memory: ... and a player of it is refused (%s)", sisr_dctx_message(d2));
        sisr_dctx_set_memlimit(d2, 4000000);
        rc = a2 ? sisr_player_open(&p, a2, 0) : SISR_E_PARAM;
        CHECK(rc == SISR_OK && p, "memory: ... and opens under 4 MB");
        sisr_player_free(p);
        free(v);
        sisr_archive_close(a2);
        sisr_dctx_free(d2);
        if (g) fclose(g);
    }
done:
    sisr_archive_close(a);
    sisr_dctx_free(d);
    fclose(f);
}

/* Every frame of the clip under st's settings, as floats (F x C into *out). */
static int all_floats(const setting *st, int playback, float **out, uint64_t *F, int *C)
{
    setting s = *st;
    s.params[s.np] = SISR_P_PLAYBACK; /* 0: the range-coded blocks (the method auto's) */
    s.values[s.np] = playback;
    s.np++;
    FILE *f = encode(s.path, s.params, s.values, s.np);
    sisr_dctx *d = sisr_dctx_create();
    sisr_archive *a = NULL;
    sisr_info info;
    int rc = f ? sisr_archive_open(d, f, &a) : SISR_E_IO;
    if (rc == SISR_OK) rc = sisr_archive_info(a, 0, &info);
    if (rc == SISR_OK && info.playback != playback) rc = SISR_E_GENERIC;
    if (rc == SISR_OK) {
        *F = info.frames;
        *C = (int)info.channels;
        *out = malloc((size_t)*F * (size_t)*C * sizeof **out + 1);
        rc = *out ? sisr_archive_decode_frames(a, 0, 0, *F, *out) : SISR_E_NOMEM;
    }
    sisr_archive_close(a);
    sisr_dctx_free(d);
    if (f) fclose(f);
    return rc;
}

/* The playback coding decodes to the very floats of the range-coded file (the same residuals,
 * SPEC.md 6.12), through the fused float path of a playback block. */
static void test_playback_twin(const setting *st)
{
    float *a = NULL, *b = NULL;
    uint64_t Fa = 0, Fb = 0;
    int Ca = 0, Cb = 0;
    int ra = all_floats(st, 1, &a, &Fa, &Ca), rb = all_floats(st, 0, &b, &Fb, &Cb);
    CHECKF(ra == SISR_OK && rb == SISR_OK && Fa == Fb && Ca == Cb && Fa > 0 &&
               memcmp(a, b, (size_t)Fa * (size_t)Ca * sizeof *a) == 0,
           "%s: playback coding, every frame's floats those of the range-coded file (%llu x %d)",
           st->name, (unsigned long long)Fa, Ca);
    free(a);
    free(b);
}

/* Every real clip of the corpus (SISR_CORPUS_DIR, when the tests unpacked it): the default
 * coding, and every fourth clip lossless too, through test_file; every clip's playback twin. */
static void test_corpus(void)
{
    const char *dir = getenv("SISR_CORPUS_DIR");
    if (!dir || !*dir) {
        SKIP("players on the corpus clips", "no corpus (SISR_CORPUS_DIR)");
        return;
    }
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "find '%s' -name '*.bvh' | LC_ALL=C sort", dir);
    FILE *l = popen(cmd, "r");
    char path[1024];
    int k = 0;
    while (l && fgets(path, sizeof path, l)) {
        path[strcspn(path, "\n")] = 0;
        const char *name = strstr(path, dir) == path ? path + strlen(dir) + 1 : path;
        setting st = {name, path, 0, {0}, {0}};
        test_file(&st);
        test_playback_twin(&st);
        if (k++ % 4 == 0) {
            char lname[1100];
            snprintf(lname, sizeof lname, "%s lossless", name);
            setting ll = {lname, path, 1, {SISR_P_LOSSLESS}, {1}};
            test_file(&ll);
        }
    }
    if (l) pclose(l);
    CHECKF(k > 0, "players on the corpus: %d clips", k);
}

int main(void)
{
    test_pose();
    for (size_t k = 0; k < sizeof SETTINGS / sizeof *SETTINGS; k++) test_file(&SETTINGS[k]);
    for (size_t k = 0; k < sizeof PLAYBACK_TWINS / sizeof *PLAYBACK_TWINS; k++) test_playback_twin(&PLAYBACK_TWINS[k]);
    test_wraps();
    test_threads();
    test_corpus();
    return check_done();
}
