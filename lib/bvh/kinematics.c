/* kinematics.c - world positions of every joint and End Site of a frame (bvh.h; the forward
 * kinematics of SPEC.md 10.1: each rotation channel turns about its own axis after the ones
 * before it on its line, position channels replace the OFFSET's components). */
#include <math.h>
#include <string.h>

#include "bvh.h"
#include "sisr.h"

#define DEG (3.14159265358979323846 / 180.0)

void sisri_rotate_about_axis(double r[9], int ax, double degrees)
{
    double ca = cos(degrees * DEG), sa = sin(degrees * DEG), m[9];
    int i1 = (ax + 1) % 3, i2 = (ax + 2) % 3;
    /* r = r * R_ax: columns i1, i2 of r mix */
    memcpy(m, r, sizeof m);
    for (int row = 0; row < 3; row++) {
        m[row * 3 + i1] = r[row * 3 + i1] * ca + r[row * 3 + i2] * sa;
        m[row * 3 + i2] = -r[row * 3 + i1] * sa + r[row * 3 + i2] * ca;
    }
    memcpy(r, m, sizeof m);
}

void sisri_fk_positions(const bvh_header *h, const double *v, double *pos, double *rot)
{
    for (int j = 0; j < h->nnodes; j++) {
        const bvh_node *nd = &h->nodes[j];
        double off[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
        double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        for (int k = 0; k < nd->nch; k++) {
            double x = v[nd->first_channel + k];
            int ax = BVH_AXIS(nd->ch[k]);
            if (!BVH_IS_ROT(nd->ch[k])) {
                off[ax] = x;
                continue;
            }
            sisri_rotate_about_axis(r, ax, x);
        }
        double *pj = pos + 3 * j, *rj = rot + 9 * j;
        if (nd->parent < 0) {
            memcpy(pj, off, sizeof off);
            memcpy(rj, r, sizeof r);
            continue;
        }
        const double *pp = pos + 3 * nd->parent, *rp = rot + 9 * nd->parent;
        for (int x = 0; x < 3; x++) {
            pj[x] = pp[x] + rp[x * 3] * off[0] + rp[x * 3 + 1] * off[1] + rp[x * 3 + 2] * off[2];
            for (int y = 0; y < 3; y++)
                rj[x * 3 + y] = rp[x * 3] * r[y] + rp[x * 3 + 1] * r[3 + y] + rp[x * 3 + 2] * r[6 + y];
        }
    }
}

void sisr_skeleton_positions(const sisr_skeleton *skel, const double *frame, double *pos, double *scratch)
{
    sisri_fk_positions(skel, frame, pos, scratch);
}
