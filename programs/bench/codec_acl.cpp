/*
 * codec_acl.cpp - ACL 2.1.0 (nfrechette/acl, the Animation Compression Library of game
 * engines, header-only C++, MIT) as a baseline of sisr-bench (issue 15).  Built only when
 * ../shared/third_party holds acl-2.1.0 and rtm (Makefile, "ACL baseline"); never copied into
 * the project.  C++17, C entry points: bench_codec_acl, bench_codec_acl_nopre and
 * bench_acl_pose_ns (bench.h).
 *
 * Tracks.  Every node of the BVH hierarchy, joints AND End Sites, is one transform track
 * (rtm::qvvf) with its parent's index: translation = the node's OFFSET, with the components
 * that the node's position channels carry replaced by their values (fk.c's rule); rotation =
 * the product of the node's rotation channels in the order the CHANNELS line lists them
 * (R = R1 R2 R3, intrinsic, degrees: fk.c and metrics.c's local_quat), computed in double and
 * rounded to float; scale 1.  Sample rate 1 / Frame Time.
 *
 * Compression.  "acl": first ACL's recommended pre-processing (acl/compression/
 * pre_process.h: pre_process_actions::recommended = normalise rotations, optimise looping,
 * sanitise constant and default tracks; precision policy lossy, the same error metric and
 * precision), then acl::compress_track_list with acl::get_default_compression_settings()
 * (level automatic, variable bit rate rotations quatf_drop_w_variable and translations
 * vector3f_variable, loop optimisation and trivial keyframe stripping on) and
 * qvvf_transform_error_metric.  "acl-nopre": the same without the pre-processing.  The
 * setting is every track's `precision` (ACL's error threshold, in file units: cm for these
 * clips), swept geometrically from 0.001 to 10; the shell distance (ACL's virtual vertex
 * distance) stays at ACL's default 3 file units, the harness's shell metric.
 *
 * Why the pre-processing: without it ACL's bytes do not fall monotonically with the
 * precision.  On cmu_daz/02_01 (344 frames, 43 joints + 14 End Sites) precision 0.5 / 0.8 / 1
 * / 1.5 / 2 / 3 gave 11335 / 14661 / 14563 / 7425 / 12404 / 28451 bytes raw, and 11306 / 9228
 * / 8390 / 7250 / 6699 / 5858 pre-processed; over the 16 cmu_daz clips every clip grew 2 to
 * 3.1 times from precision 1 to 3.16 raw.  ACL's docs say why: collapsing constant and
 * default sub-tracks yields values the optimiser never reaches on the raw data, so it "tries
 * too hard"; the lossy pre-processing snaps them first, within the precision.  The harness
 * measures the errors against the original values either way.
 *
 * Accuracy floor.  ACL's default rotation format drops w (quatf_drop_w_variable: w rebuilt
 * as sqrt(1 - x^2 - y^2 - z^2) in float), which loses precision for local rotations near 180
 * deg (w near 0): the Hips and UpperLeg tracks of the Bandai-Namco clips reach w = 0, and
 * bandai1's FK max stays at 0.03 to 0.04 (at the toes) for every precision from 0.001 to
 * 0.014; corpus/bvh/jump.bvh's root (Y rotation near 180) gives 0.016 at 0.001.  Elsewhere a
 * joint's FK error may exceed the precision a little (ACL bounds its shell metric, points 3
 * units from each joint and End Site, in float): 1.07 to 1.3 times on walk.bvh.
 *
 * Bytes.  Exactly the compressed_tracks buffer (get_size()).  Nothing else is counted: with
 * the default metadata settings ACL stores no hierarchy, names or descriptions (its decoder
 * returns local transforms by track index and does not need them); the channel layout and
 * the hierarchy are what every codec of the harness takes from the clip's header.
 *
 * Decoding.  The buffer is copied to 16-byte aligned memory and checked (size equal to the
 * bytes given, compressed_tracks::is_valid with the hash, track and sample counts matching the
 * clip), so a damaged or truncated buffer is an error, not a crash; then
 * decompression_context<default_transform_decompression_settings>, and for every frame f
 * seek(f / sample_rate, nearest) + decompress_tracks, the local transforms back into the
 * file's channels: positions from the translation, Euler angles in the file's order from the
 * rotation (below).
 *
 * Euler angles.  ACL keeps rotations, not Euler triples; every rotation has two triples in a
 * given order (for Tait-Bryan orders (a, b, c) and (a + 180, 180 - b, c + 180)), with the same
 * forward kinematics but not the same wrap-aware Euler error of the harness (metrics.c).  For
 * 3 distinct axes i, j, k with parity e (+1 for XYZ, YZX, ZXY): sin b = e R[i][k] with
 * cos b = hypot(R[i][i], R[i][j]) >= 0, c = atan2(-e R[i][j], R[i][i]); for i j i orders
 * cos b = R[i][i] with sin b >= 0, c = atan2(R[i][j], e R[i][k]); a then from the residual
 * R R_k(c)^T R_j(b)^T (a rotation about i), which keeps R_i(a) R_j(b) R_k(c) = R exact near
 * gimbal lock too.  The triple is the principal one (|b| <= 90 deg), which is the files'
 * convention: of the 0.85 M middle angles of the 39 corpus clips, 99.8 % lie within +-90 deg
 * (the rest in cmu_daz/13_18 and cmu_mb/01_01), and choosing instead the triple nearest to the
 * previous frame's (continuity) gave 10 times the mean Euler error at precision 0.001 (the
 * files switch to the principal triple where the motion crosses b = 90).  In gimbal lock (|cos
 * b| below 1e-6) c is the previous frame's and a takes the rest.  Other channel sets (1, 2 or
 * more than 3 rotations, repeated axes other than i j i) are fitted by Gauss-Newton from the
 * previous frame's angles.  Nothing of the file's own branch is stored, so the Euler errors
 * of this codec include branch flips wherever the file leaves the principal triple or splits
 * a locked a and c otherwise (two eye joints of cmu_iclone at b = -90, their a = 0 and
 * c = 180, come back as 90 and 90): read its FK errors (joint and end site positions) as its
 * accuracy.
 *
 * Decode time per pose (bench_acl_pose_ns, bench.h): the context initialised once, then every
 * frame decompressed (seek + decompress_tracks into float arrays; no Euler conversion),
 * thread CPU time, median of the rounds of bench_pose_median_ns (pose_time.c).  The rounding
 * policy does not matter: nearest, none (interpolating) and floor all took 600 to 670 ns for
 * the 57 tracks of cmu_daz/02_01.
 */
#include <acl/compression/compress.h>
#include <acl/compression/pre_process.h>
#include <acl/compression/track_array.h>
#include <acl/compression/transform_error_metrics.h>
#include <acl/core/ansi_allocator.h>
#include <acl/core/compressed_tracks.h>
#include <acl/decompression/decompress.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

extern "C" {
#include "bench.h"
}

namespace {

constexpr double PI = 3.14159265358979323846;
constexpr double RAD = PI / 180.0;
constexpr double DEG = 180.0 / PI;
constexpr double ACL_P_LO = 0.001, ACL_P_HI = 10.0;
constexpr float ACL_SHELL = 3.0F;
/* |cos b| (Tait-Bryan) or |sin b| (proper Euler) below which a and c are treated as locked
 * (c kept from the previous frame): the rotation then misses by at most GIMBAL * 180 deg */
constexpr double GIMBAL = 1e-6;

using acl_context = acl::decompression_context<acl::default_transform_decompression_settings>;

/* ------------------------------------------------------------------ rotations (double) */

/* r = a b for 3x3 row-major matrices. */
void mat_mul(const double *a, const double *b, double *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* r = a b^T */
void mat_mul_t(const double *a, const double *b, double *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
}

/* The rotation by rad radians about axis 0 (X), 1 (Y) or 2 (Z), fk.c's convention. */
void axis_rot(int axis, double rad, double *m)
{
    double c = std::cos(rad), s = std::sin(rad);
    int p = (axis + 1) % 3, q = (axis + 2) % 3;
    std::memset(m, 0, 9 * sizeof *m);
    m[4 * axis] = 1;
    m[3 * p + p] = c;
    m[3 * p + q] = -s;
    m[3 * q + p] = s;
    m[3 * q + q] = c;
}

/* Unit quaternion (w, x, y, z) to a rotation matrix (row-major, acting on column vectors). */
void quat_to_mat(const double *q, double *m)
{
    double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double w = 1, x = 0, y = 0, z = 0;
    if (n > 0 && std::isfinite(n)) { w = q[0] / n; x = q[1] / n; y = q[2] / n; z = q[3] / n; }
    m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y - w * z);     m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z);     m[4] = 1 - 2 * (x * x + z * z); m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y);     m[7] = 2 * (y * z + w * x);     m[8] = 1 - 2 * (x * x + y * y);
}

/* r = a b, Hamilton, w first (metrics.c) */
void quat_mul(const double *a, const double *b, double *r)
{
    r[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    r[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    r[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    r[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

double wrap_pi(double a)
{
    a = std::fmod(a, 2 * PI);
    if (a > PI) a -= 2 * PI;
    if (a <= -PI) a += 2 * PI;
    return a;
}

/* ------------------------------------------------------------------ the channel layout */

struct node_info {
    int nrot;          /* rotation channels */
    int rot_axis[6];   /* their axes in file order */
    int rot_ch[6];     /* their indices in a frame */
    int npos;
    int pos_axis[6];
    int pos_ch[6];
    int kind;          /* 0 none, 1 Tait-Bryan (3 distinct axes), 2 proper Euler (i j i), 3 other */
    int parity;        /* +1 / -1 for kinds 1 and 2 */
};

int parity_of(int i, int j)
{
    return (j - i + 3) % 3 == 1 ? 1 : -1; /* (i, j, k) even iff j follows i cyclically */
}

std::vector<node_info> layout_of(const sisr_skeleton *h)
{
    std::vector<node_info> v((size_t)h->nnodes);
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        node_info &ni = v[(size_t)i];
        std::memset(&ni, 0, sizeof ni);
        for (int k = 0; k < nd->nch && k < 6; k++) {
            int kind = nd->ch[k];
            if (SISR_IS_ROT(kind)) {
                ni.rot_axis[ni.nrot] = SISR_AXIS(kind);
                ni.rot_ch[ni.nrot++] = nd->first_channel + k;
            } else {
                ni.pos_axis[ni.npos] = SISR_AXIS(kind);
                ni.pos_ch[ni.npos++] = nd->first_channel + k;
            }
        }
        const int *ax = ni.rot_axis;
        if (ni.nrot == 0) ni.kind = 0;
        else if (ni.nrot == 3 && ax[0] != ax[1] && ax[1] != ax[2] && ax[0] != ax[2]) ni.kind = 1;
        else if (ni.nrot == 3 && ax[0] == ax[2] && ax[0] != ax[1]) ni.kind = 2;
        else ni.kind = 3;
        if (ni.kind == 1 || ni.kind == 2) ni.parity = parity_of(ax[0], ax[1]);
    }
    return v;
}

int check_skeleton(const sisr_skeleton *h, int C)
{
    if (h->nnodes <= 0 || !h->nodes || h->nchannels != C) return 0;
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        if (nd->parent < -1 || nd->parent >= i || nd->nch < 0 || nd->nch > 6) return 0;
        if (nd->nch > 0 && (nd->first_channel < 0 || nd->first_channel > C - nd->nch)) return 0;
        for (int k = 0; k < nd->nch; k++)
            if (nd->ch[k] > SISR_ZROT) return 0;
    }
    return 1;
}

/* The local transform of a node in one frame: rotation q (w, x, y, z), translation t. */
void node_local(const sisr_joint *nd, const node_info &ni, const double *frame, double *q, double *t)
{
    q[0] = 1;
    q[1] = q[2] = q[3] = 0;
    for (int a = 0; a < 3; a++) t[a] = nd->offset[a];
    for (int k = 0; k < ni.npos; k++) t[ni.pos_axis[k]] = frame[ni.pos_ch[k]];
    for (int k = 0; k < ni.nrot; k++) {
        double half = 0.5 * frame[ni.rot_ch[k]] * RAD, r[4] = {std::cos(half), 0, 0, 0}, tmp[4];
        r[1 + ni.rot_axis[k]] = std::sin(half);
        quat_mul(q, r, tmp);
        std::memcpy(q, tmp, sizeof tmp);
    }
}

/* ------------------------------------------------------------------ Euler extraction */

/* Given b and c of a three-rotation order (axes i, j, k), a from the residual
 * R R_k(c)^T R_j(b)^T, which is the rotation about i that completes R. */
double solve_first(const double *R, int i, int j, int k, double b, double c)
{
    double mk[9], mj[9], t[9], n[9];
    axis_rot(k, c, mk);
    axis_rot(j, b, mj);
    mat_mul_t(R, mk, t);
    mat_mul_t(t, mj, n);
    int p = (i + 1) % 3, q = (i + 2) % 3;
    return std::atan2(n[3 * q + p] - n[3 * p + q], n[3 * p + p] + n[3 * q + q]);
}

/* Kinds 1 and 2: out[3] radians; prev the previous frame's (NULL for the first frame).  The
 * principal triple (Tait-Bryan |b| <= 90 deg, proper Euler b in [0, 180]), the files'
 * convention; near gimbal lock, c is the previous frame's. */
void euler3(const double *R, const node_info &ni, const double *prev, double *out)
{
    const int i = ni.rot_axis[0], j = ni.rot_axis[1], e = ni.parity;
    const int k = 3 - i - j; /* the third axis */
    const int last = ni.kind == 1 ? k : i;
    double b, c, cb;
    if (ni.kind == 1) {
        cb = std::hypot(R[3 * i + i], R[3 * i + j]); /* cos b >= 0: |b| <= 90 */
        b = std::atan2(e * R[3 * i + k], cb);
        c = std::atan2(-e * R[3 * i + j], R[3 * i + i]);
    } else {
        cb = std::hypot(R[3 * i + j], R[3 * i + k]); /* sin b >= 0: b in [0, 180] */
        b = std::atan2(cb, R[3 * i + i]);
        c = std::atan2(R[3 * i + j], e * R[3 * i + k]);
    }
    if (cb < GIMBAL && prev) c = prev[2]; /* only a +- c is known */
    out[1] = b;
    out[2] = wrap_pi(c);
    out[0] = wrap_pi(solve_first(R, i, j, last, b, c));
}

/* Kind 3: least squares (Gauss-Newton on the rotation vector of R(x)^T R) from x = prev. */
void euler_fit(const double *R, const node_info &ni, const double *prev, double *out)
{
    const int m = ni.nrot;
    double x[6] = {0, 0, 0, 0, 0, 0};
    if (prev) std::memcpy(x, prev, sizeof(double) * (size_t)m);
    for (int it = 0; it < 50; it++) {
        /* R(x) = R_0 ... R_{m-1}; the body-frame axis of channel l: (R_{l+1} ... R_{m-1})^T e_l */
        double suffix[7][9], r[9];
        static const double ID[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        std::memcpy(suffix[m], ID, sizeof ID);
        for (int l = m - 1; l >= 0; l--) {
            axis_rot(ni.rot_axis[l], x[l], r);
            mat_mul(r, suffix[l + 1], suffix[l]);
        }
        /* residual: the rotation vector of E = R(x)^T R (small) */
        double E[9];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                E[3 * a + b] = suffix[0][a] * R[b] + suffix[0][3 + a] * R[3 + b] + suffix[0][6 + a] * R[6 + b];
        double w[3] = {0.5 * (E[7] - E[5]), 0.5 * (E[2] - E[6]), 0.5 * (E[3] - E[1])};
        double J[3][6];
        for (int l = 0; l < m; l++) {
            const double *s = suffix[l + 1];
            int a = ni.rot_axis[l];
            for (int d = 0; d < 3; d++) J[d][l] = s[3 * a + d]; /* (S^T e_a)_d = S[a][d] */
        }
        /* normal equations (J^T J + mu I) dx = J^T w */
        double A[6][7];
        for (int p = 0; p < m; p++) {
            for (int q = 0; q < m; q++) {
                double sum = 0;
                for (int d = 0; d < 3; d++) sum += J[d][p] * J[d][q];
                A[p][q] = sum + (p == q ? 1e-9 : 0);
            }
            double sum = 0;
            for (int d = 0; d < 3; d++) sum += J[d][p] * w[d];
            A[p][m] = sum;
        }
        for (int p = 0; p < m; p++) { /* Gauss-Jordan with partial pivoting */
            int piv = p;
            for (int q = p + 1; q < m; q++)
                if (std::fabs(A[q][p]) > std::fabs(A[piv][p])) piv = q;
            if (piv != p)
                for (int q = 0; q <= m; q++) std::swap(A[p][q], A[piv][q]);
            if (std::fabs(A[p][p]) < 1e-300) continue;
            for (int q = 0; q < m; q++) {
                if (q == p) continue;
                double f = A[q][p] / A[p][p];
                for (int s2 = p; s2 <= m; s2++) A[q][s2] -= f * A[p][s2];
            }
        }
        double step = 0;
        for (int p = 0; p < m; p++) {
            double dx = std::fabs(A[p][p]) < 1e-300 ? 0 : A[p][m] / A[p][p];
            if (dx > 0.5) dx = 0.5;
            if (dx < -0.5) dx = -0.5;
            x[p] += dx;
            step = std::fmax(step, std::fabs(dx));
        }
        if (step < 1e-12) break;
    }
    for (int p = 0; p < m; p++) out[p] = wrap_pi(x[p]);
}

/* One decoded node's local transform into the frame's channels. */
void node_channels(const node_info &ni, const double *q, const double *t, const double *prev,
                   double *angles, double *frame)
{
    for (int k = 0; k < ni.npos; k++) frame[ni.pos_ch[k]] = t[ni.pos_axis[k]];
    if (ni.nrot == 0) return;
    double R[9];
    quat_to_mat(q, R);
    if (ni.kind == 1 || ni.kind == 2) euler3(R, ni, prev, angles);
    else euler_fit(R, ni, prev, angles);
    for (int k = 0; k < ni.nrot; k++) frame[ni.rot_ch[k]] = angles[k] * DEG;
}

/* ------------------------------------------------------------------ ACL glue */

/* Writes the decoded local transforms as floats, 4 per track (x y z w; x y z -). */
struct pose_writer : public acl::track_writer {
    float *rot, *trans;
    static constexpr bool skip_all_scales() { return true; }
    void RTM_SIMD_CALL write_rotation(uint32_t i, rtm::quatf_arg0 r) { rtm::quat_store(r, rot + 4 * (size_t)i); }
    void RTM_SIMD_CALL write_translation(uint32_t i, rtm::vector4f_arg0 v) { rtm::vector_store(v, trans + 4 * (size_t)i); }
    void RTM_SIMD_CALL write_scale(uint32_t, rtm::vector4f_arg0) {}
};

/* The compressed buffer in aligned memory, checked against the clip. */
struct acl_view {
    void *mem = nullptr;
    const acl::compressed_tracks *ct = nullptr;
    ~acl_view() { std::free(mem); }
};

int open_view(const bench_clip *c, const unsigned char *in, size_t len, acl_view *v)
{
    if (!check_skeleton(&c->h, c->C) || c->n == 0) return SISR_E_PARAM;
    if (!in || len < 64) return SISR_E_TRUNCATED; /* raw_buffer_header + tracks_header */
    if (len > UINT32_MAX) return SISR_E_CORRUPT;
    size_t cap = (len + 15) / 16 * 16;
    v->mem = std::aligned_alloc(16, cap);
    if (!v->mem) return SISR_E_NOMEM;
    std::memset(v->mem, 0, cap);
    std::memcpy(v->mem, in, len);
    const acl::compressed_tracks *ct = static_cast<const acl::compressed_tracks *>(v->mem);
    uint32_t size;
    std::memcpy(&size, v->mem, sizeof size); /* raw_buffer_header.size, the first field */
    if (size != len) return size > len ? SISR_E_TRUNCATED : SISR_E_CORRUPT;
    if (ct->is_valid(true).any()) return SISR_E_CORRUPT; /* tag, version, hash */
    if (ct->get_track_type() != acl::track_type8::qvvf) return SISR_E_CORRUPT;
    if (ct->get_num_tracks() != (uint32_t)c->h.nnodes) return SISR_E_CORRUPT;
    uint32_t ns = ct->get_num_samples_per_track();
    if (ns != c->n && !(ns + 1 == c->n && ns > 0)) return SISR_E_CORRUPT; /* loop: last dropped */
    float rate = ct->get_sample_rate();
    if (!(rate > 0) || !std::isfinite(rate)) return SISR_E_CORRUPT;
    v->ct = ct;
    return SISR_OK;
}

float frame_time_of(const acl::compressed_tracks *ct, size_t f)
{
    return (float)f / ct->get_sample_rate();
}

/* ------------------------------------------------------------------ codec */

int acl_settings(int points, bench_setting *out, int max)
{
    int k = points < max ? points : max;
    if (k <= 0) return 0;
    for (int i = 0; i < k; i++) {
        double p = k == 1 ? 0.1 : ACL_P_LO * std::pow(ACL_P_HI / ACL_P_LO, (double)i / (k - 1));
        char num[32];
        std::snprintf(num, sizeof num, "%.3g", p);
        out[i].param = std::strtod(num, nullptr);
        std::snprintf(out[i].label, sizeof out[i].label, "prec=%s", num);
    }
    return k;
}

int acl_encode_impl(const bench_clip *c, const bench_setting *s, bool pre, unsigned char **out,
                    size_t *out_len)
{
    const sisr_skeleton *h = &c->h;
    if (!(s->param > 0) || !std::isfinite(s->param) || !check_skeleton(h, c->C) || c->n == 0 ||
        c->n > UINT32_MAX / 2 || !(h->frame_time > 0) || !std::isfinite(1.0 / h->frame_time))
        return SISR_E_PARAM;
    const uint32_t T = (uint32_t)h->nnodes, N = (uint32_t)c->n;
    const float rate = (float)(1.0 / h->frame_time);
    std::vector<node_info> lay = layout_of(h);
    acl::ansi_allocator alloc;
    acl::track_array_qvvf tracks(alloc, T);
    for (uint32_t i = 0; i < T; i++) {
        const sisr_joint *nd = &h->nodes[i];
        acl::track_desc_transformf desc;
        desc.output_index = i;
        desc.parent_index = nd->parent < 0 ? acl::k_invalid_track_index : (uint32_t)nd->parent;
        desc.precision = (float)s->param;
        desc.shell_distance = ACL_SHELL;
        acl::track_qvvf tr = acl::track_qvvf::make_reserve(desc, alloc, N, rate);
        for (uint32_t f = 0; f < N; f++) {
            double q[4], t[3];
            node_local(nd, lay[i], c->v + (size_t)f * (size_t)c->C, q, t);
            tr[f] = rtm::qvv_set(rtm::quat_set((float)q[1], (float)q[2], (float)q[3], (float)q[0]),
                                 rtm::vector_set((float)t[0], (float)t[1], (float)t[2]),
                                 rtm::vector_set(1.0F));
        }
        tracks[i] = std::move(tr);
    }
    acl::qvvf_transform_error_metric metric;
    if (pre) {
        acl::pre_process_settings_t ps;
        ps.actions = acl::pre_process_actions::recommended;
        ps.precision_policy = acl::pre_process_precision_policy::lossy;
        ps.error_metric = &metric;
        acl::error_result pr = acl::pre_process_track_list(alloc, ps, tracks);
        if (pr.any()) {
            std::fprintf(stderr, "codec_acl: pre_process_track_list: %s\n", pr.c_str());
            return SISR_E_GENERIC;
        }
    }
    acl::compression_settings settings = acl::get_default_compression_settings();
    settings.error_metric = &metric;
    acl::output_stats stats;
    acl::compressed_tracks *ct = nullptr;
    acl::error_result res = acl::compress_track_list(alloc, tracks, settings, ct, stats);
    if (res.any() || !ct) {
        std::fprintf(stderr, "codec_acl: compress_track_list: %s\n", res.any() ? res.c_str() : "no output");
        if (ct) alloc.deallocate(ct, ct->get_size());
        return SISR_E_GENERIC;
    }
    size_t size = ct->get_size();
    unsigned char *o = static_cast<unsigned char *>(std::malloc(size ? size : 1));
    if (o) std::memcpy(o, ct, size);
    alloc.deallocate(ct, ct->get_size());
    if (!o) return SISR_E_NOMEM;
    *out = o;
    *out_len = size;
    return SISR_OK;
}

int acl_decode_impl(const bench_clip *c, const unsigned char *in, size_t len, double *v)
{
    acl_view view;
    int rc = open_view(c, in, len, &view);
    if (rc != SISR_OK) return rc;
    const sisr_skeleton *h = &c->h;
    const size_t T = (size_t)h->nnodes, C = (size_t)c->C;
    std::vector<node_info> lay = layout_of(h);
    acl_context ctx;
    if (!ctx.initialize(*view.ct)) return SISR_E_CORRUPT;
    std::vector<float> rot(4 * T), trans(4 * T);
    std::vector<double> ang(6 * T, 0.0);
    pose_writer w;
    w.rot = rot.data();
    w.trans = trans.data();
    for (size_t f = 0; f < c->n; f++) {
        ctx.seek(frame_time_of(view.ct, f), acl::sample_rounding_policy::nearest);
        ctx.decompress_tracks(w);
        double *frame = v + f * C;
        for (size_t i = 0; i < T; i++) {
            const float *r = &rot[4 * i], *t = &trans[4 * i];
            double q[4] = {r[3], r[0], r[1], r[2]}, tt[3] = {t[0], t[1], t[2]};
            for (int a = 0; a < 4; a++)
                if (!std::isfinite(q[a])) return SISR_E_CORRUPT;
            for (int a = 0; a < 3; a++)
                if (!std::isfinite(tt[a])) return SISR_E_CORRUPT;
            double cur[6];
            node_channels(lay[i], q, tt, f ? &ang[6 * i] : nullptr, cur, frame);
            std::memcpy(&ang[6 * i], cur, sizeof(double) * (size_t)lay[i].nrot);
        }
    }
    return SISR_OK;
}

struct pose_round {
    acl_context *ctx;
    const acl::compressed_tracks *ct;
    size_t n;
    pose_writer *w;
    const double *times; /* playback at random times (BENCH_PLAY_RANDOM): n of them */
};

} // namespace

extern "C" {

static int acl_round(void *arg)
{
    pose_round *p = static_cast<pose_round *>(arg);
    for (size_t f = 0; f < p->n; f++) {
        p->ctx->seek(frame_time_of(p->ct, f), acl::sample_rounding_policy::nearest);
        p->ctx->decompress_tracks(*p->w);
    }
    return SISR_OK;
}

/* BENCH_PLAY_RANDOM: a pose at each of the times, interpolated between the two frames. */
static int acl_random_round(void *arg)
{
    pose_round *p = static_cast<pose_round *>(arg);
    for (size_t k = 0; k < p->n; k++) {
        p->ctx->seek((float)p->times[k], acl::sample_rounding_policy::none);
        p->ctx->decompress_tracks(*p->w);
    }
    return SISR_OK;
}

double bench_acl_play_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len, int mode)
{
    (void)s;
    (void)ctx;
    try {
        acl_view view;
        if (open_view(c, in, len, &view) != SISR_OK) return -1;
        acl_context actx;
        if (!actx.initialize(*view.ct)) return -1;
        std::vector<float> rot(4 * (size_t)c->h.nnodes), trans(4 * (size_t)c->h.nnodes);
        pose_writer w;
        w.rot = rot.data();
        w.trans = trans.data();
        double times[BENCH_PLAY_TIMES];
        bench_play_times(c->n, c->h.frame_time, times);
        /* SEQ and QT are one measure: ACL's output is the local transforms */
        pose_round p = {&actx, view.ct, mode == BENCH_PLAY_RANDOM ? (size_t)BENCH_PLAY_TIMES : c->n, &w, times};
        double ns = bench_pose_median_ns(mode == BENCH_PLAY_RANDOM ? acl_random_round : acl_round, &p, p.n);
        volatile float sink = 0;
        for (float x : rot) sink = sink + x;
        (void)sink;
        return ns;
    } catch (...) {
        return -1;
    }
}

static int acl_encode_with(const bench_clip *c, const bench_setting *s, bool pre, unsigned char **out,
                           size_t *out_len)
{
    try {
        return acl_encode_impl(c, s, pre, out, out_len);
    } catch (const std::bad_alloc &) {
        return SISR_E_NOMEM;
    } catch (...) {
        return SISR_E_GENERIC;
    }
}

static int acl_encode(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                      size_t *out_len)
{
    (void)ctx;
    return acl_encode_with(c, s, true, out, out_len);
}

static int acl_encode_nopre(const bench_clip *c, const bench_setting *s, void *ctx,
                            unsigned char **out, size_t *out_len)
{
    (void)ctx;
    return acl_encode_with(c, s, false, out, out_len);
}

static int acl_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                      const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    try {
        return acl_decode_impl(c, in, len, v);
    } catch (const std::bad_alloc &) {
        return SISR_E_NOMEM;
    } catch (...) {
        return SISR_E_GENERIC;
    }
}

/* every frame in turn: what the playback timer's sequential pass measures */
double bench_acl_pose_ns(const bench_clip *c, const bench_setting *s, void *ctx,
                         const unsigned char *in, size_t len)
{
    return bench_acl_play_ns(c, s, ctx, in, len, BENCH_PLAY_SEQ);
}

const bench_codec bench_codec_acl = {
    "acl",
    "ACL 2.1.0 (nfrechette/acl, C++, ../shared/third_party): every joint and End Site a qvvf "
    "track with its parent (OFFSET + position channels, rotation of the Euler channels); "
    "ACL's recommended pre-processing (pre_process_track_list: recommended actions, lossy), "
    "get_default_compression_settings(), qvvf_transform_error_metric; `precision` swept "
    "0.001..10 file units (cm) geometric, shell distance 3 (ACL's default, not swept); bytes = "
    "compressed_tracks::get_size() (ACL stores no hierarchy: the decoder takes it from the "
    "clip's header, nothing else counted); decode: decompression_context "
    "(default_transform_decompression_settings), seek nearest + decompress_tracks at every "
    "frame, Euler angles in the file's order chosen by continuity. ACL keeps rotations, not "
    "Euler triples: read its FK columns; its Euler errors include flips to the equivalent "
    "triple",
    0, /* lossless */
    0, /* reference */
    acl_settings,
    nullptr,
    nullptr,
    acl_encode,
    acl_decode,
};

const bench_codec bench_codec_acl_nopre = {
    "acl-nopre",
    "the same ACL without the pre-processing (compress_track_list on the raw tracks): its "
    "bytes do not fall monotonically with the precision (ACL's constant-track detection cannot "
    "reach values it never sees exactly)",
    0, /* lossless */
    0, /* reference */
    acl_settings,
    nullptr,
    nullptr,
    acl_encode_nopre,
    acl_decode,
};

} // extern "C"
