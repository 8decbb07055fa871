/* pose.c - rotations of a node as matrices, quaternions and Euler angles (pose.h). */
#include "pose.h"

#include <math.h>
#include <string.h>

#define DEG (3.14159265358979323846 / 180.0)

void sisri_pose_node_matrix(const bvh_node *nd, const double *v, double r[9])
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(r, I, sizeof I);
    for (int k = 0; k < nd->nch; k++)
        if (BVH_IS_ROT(nd->ch[k])) sisri_rotate_about_axis(r, BVH_AXIS(nd->ch[k]), v[nd->first_channel + k]);
}

/* sin and cos of x (radians, |x| below 2^20): x less the nearest multiple k of pi/2 (pi/2 in
 * two parts, the first of 33 bits, so that k times it is exact while k < 2^20), then the
 * Taylor series to r^15 and r^16, whose remainders on |r| <= pi/4 are below 1e-16, and the
 * quadrant k mod 4.  Within 2.2e-16 of libm's (measured on 10 million x in [-1e6, 1e6]),
 * without its calls: the local quaternions of a pose are 3 of these per joint. */
static inline void fast_sincos(double x, double *s, double *c)
{
    const double two_over_pi = 0.63661977236758134308, pio2_hi = 1.57079632673412561417,
                 pio2_lo = 6.07710050650619224932e-11;
    double kf = x * two_over_pi;
    int64_t k = (int64_t)(kf + (kf >= 0 ? 0.5 : -0.5));
    double r = (x - (double)k * pio2_hi) - (double)k * pio2_lo, r2 = r * r;
    double sp = r * (1 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
                r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000))))))));
    double cp = 1 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200 + r2 * (1.0 / 20922789888000))))))));
    switch (k & 3) {
    case 0: *s = sp, *c = cp; break;
    case 1: *s = cp, *c = -sp; break;
    case 2: *s = -sp, *c = -cp; break;
    default: *s = -cp, *c = sp; break;
    }
}

void sisri_pose_node_quat(const bvh_node *nd, const double *v, double q[4])
{
    double x = 0, y = 0, z = 0, w = 1;
    for (int k = 0; k < nd->nch; k++) {
        if (!BVH_IS_ROT(nd->ch[k])) continue;
        double h = v[nd->first_channel + k] * (0.5 * DEG), s, c, nx, ny, nz, nw;
        if (fabs(h) < 0x1p20) fast_sincos(h, &s, &c);
        else s = sin(h), c = cos(h);
        /* q = q * (axis sin h, cos h): a turn about the channel's own axis after the others */
        switch (BVH_AXIS(nd->ch[k])) {
        case 0: nw = w * c - x * s; nx = x * c + w * s; ny = y * c + z * s; nz = z * c - y * s; break;
        case 1: nw = w * c - y * s; nx = x * c - z * s; ny = y * c + w * s; nz = z * c + x * s; break;
        default: nw = w * c - z * s; nx = x * c + y * s; ny = y * c - x * s; nz = z * c + w * s; break;
        }
        x = nx, y = ny, z = nz, w = nw;
    }
    q[0] = x, q[1] = y, q[2] = z, q[3] = w;
}

void sisri_quat_from_matrix(const double r[9], double q[4])
{
    /* the largest of w, x, y, z is found first so that nothing is divided by a small one */
    double tr = r[0] + r[4] + r[8];
    if (tr > 0) {
        double s = 2 * sqrt(1 + tr);
        q[3] = s / 4;
        q[0] = (r[7] - r[5]) / s;
        q[1] = (r[2] - r[6]) / s;
        q[2] = (r[3] - r[1]) / s;
    } else if (r[0] > r[4] && r[0] > r[8]) {
        double s = 2 * sqrt(1 + r[0] - r[4] - r[8]);
        q[3] = (r[7] - r[5]) / s;
        q[0] = s / 4;
        q[1] = (r[1] + r[3]) / s;
        q[2] = (r[2] + r[6]) / s;
    } else if (r[4] > r[8]) {
        double s = 2 * sqrt(1 + r[4] - r[0] - r[8]);
        q[3] = (r[2] - r[6]) / s;
        q[0] = (r[1] + r[3]) / s;
        q[1] = s / 4;
        q[2] = (r[5] + r[7]) / s;
    } else {
        double s = 2 * sqrt(1 + r[8] - r[0] - r[4]);
        q[3] = (r[3] - r[1]) / s;
        q[0] = (r[2] + r[6]) / s;
        q[1] = (r[5] + r[7]) / s;
        q[2] = s / 4;
    }
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double sign = q[3] < 0 ? -1 : 1; /* w >= 0: one of the two quaternions of r */
    for (int k = 0; k < 4; k++) q[k] *= sign / n;
}

void sisri_matrix_from_quat(const double q[4], double r[9])
{
    double x = q[0], y = q[1], z = q[2], w = q[3];
    r[0] = 1 - 2 * (y * y + z * z);
    r[1] = 2 * (x * y - z * w);
    r[2] = 2 * (x * z + y * w);
    r[3] = 2 * (x * y + z * w);
    r[4] = 1 - 2 * (x * x + z * z);
    r[5] = 2 * (y * z - x * w);
    r[6] = 2 * (x * z - y * w);
    r[7] = 2 * (y * z + x * w);
    r[8] = 1 - 2 * (x * x + y * y);
}

void sisri_quat_slerp(const double a[4], const double b[4], double t, double out[4])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    double s = d < 0 ? -1 : 1; /* q and -q are the same rotation: take the shorter arc */
    d *= s;
    double wa = 1 - t, wb = t;
    if (d < 1 - 1e-12) {
        double th = acos(d > 1 ? 1 : d), st = sin(th);
        if (st > 1e-6) {
            wa = sin((1 - t) * th) / st;
            wb = sin(t * th) / st;
        }
    }
    double n = 0;
    for (int k = 0; k < 4; k++) {
        out[k] = wa * a[k] + wb * s * b[k];
        n += out[k] * out[k];
    }
    n = sqrt(n);
    for (int k = 0; k < 4; k++) out[k] /= n;
}

double sisri_angle_near(double x, double ref)
{
    return x + 360.0 * nearbyint((ref - x) / 360.0);
}

/* R_ax(deg)^T m (row-major 3x3). */
static void unrotate(const double m[9], int ax, double deg, double out[9])
{
    double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    sisri_rotate_about_axis(r, ax, -deg); /* R_ax(-deg) = R_ax(deg)^T */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = r[3 * i] * m[j] + r[3 * i + 1] * m[3 + j] + r[3 * i + 2] * m[6 + j];
}

static double distance(const double a[3], const double ref[3])
{
    double s = 0;
    for (int k = 0; k < 3; k++) s += (a[k] - ref[k]) * (a[k] - ref[k]);
    return s;
}

void sisri_euler_from_matrix(const double r[9], const int ax[3], const double ref[3], double out[3])
{
    int i = ax[0], j = ax[1], k = ax[2];
    /* +1 for a cyclic order of the axes (x y z, y z x, z x y), -1 for the others */
    double s = (j == (i + 1) % 3) ? 1 : -1;
    double sb = s * r[3 * i + k];
    double b = asin(sb > 1 ? 1 : sb < -1 ? -1 : sb) / DEG;
    double a;
    if (1 - fabs(sb) > 1e-12)
        a = atan2(-s * r[3 * j + k], r[3 * k + k]) / DEG;
    else
        a = ref[0]; /* gimbal lock: only a combination of the first and last is defined */
    /* the last angle from what the first two leave: R_k(c) = R_j(b)^T R_i(a)^T r */
    double m1[9], m2[9];
    unrotate(r, i, a, m1);
    unrotate(m1, j, b, m2);
    int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    double c = atan2(m2[3 * k2 + k1], m2[3 * k1 + k1]) / DEG;
    double one[3] = {sisri_angle_near(a, ref[0]), sisri_angle_near(b, ref[1]), sisri_angle_near(c, ref[2])};
    double two[3] = {sisri_angle_near(a + 180, ref[0]), sisri_angle_near(180 - b, ref[1]),
                     sisri_angle_near(c + 180, ref[2])};
    memcpy(out, distance(two, ref) < distance(one, ref) ? two : one, sizeof one);
}
