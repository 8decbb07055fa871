/* fk.c - forward kinematics of one BVH frame (bench.h bench_fk), shared by the metrics and
 * the Arikan baseline (its virtual markers). */
#include <math.h>
#include <string.h>

#include "bench.h"

/* r = a b for 3x3 row-major matrices (r may not alias a or b). */
static void mat_mul(const double *a, const double *b, double *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* The rotation by deg degrees about axis 0 (X), 1 (Y) or 2 (Z). */
static void axis_rot(int axis, double deg, double *m)
{
    double a = deg * (3.14159265358979323846 / 180.0), c = cos(a), s = sin(a);
    memset(m, 0, 9 * sizeof *m);
    if (axis == 0) { m[0] = 1; m[4] = c; m[5] = -s; m[7] = s; m[8] = c; }
    else if (axis == 1) { m[4] = 1; m[0] = c; m[2] = s; m[6] = -s; m[8] = c; }
    else { m[8] = 1; m[0] = c; m[1] = -s; m[3] = s; m[4] = c; }
}

void bench_fk(const sisr_skeleton *h, const double *frame, double *pos, double *rot)
{
    double local[9], tmp[9], r[9], world[9];
    /* nodes come parents first, so one pass suffices */
    static const double ID[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int i = 0; i < h->nnodes; i++) {
        const sisr_joint *nd = &h->nodes[i];
        double off[3] = {nd->offset[0], nd->offset[1], nd->offset[2]};
        memcpy(local, ID, sizeof local);
        for (int k = 0; k < nd->nch; k++) {
            int kind = nd->ch[k];
            double v = frame[nd->first_channel + k];
            if (SISR_IS_ROT(kind)) {
                axis_rot(SISR_AXIS(kind), v, r);
                mat_mul(local, r, tmp);
                memcpy(local, tmp, sizeof local);
            } else {
                off[SISR_AXIS(kind)] = v;
            }
        }
        const double *pr = NULL, *pp = NULL;
        if (nd->parent >= 0) {
            pp = pos + 3 * nd->parent;
            pr = rot + 9 * nd->parent;
        }
        if (pr) {
            for (int a = 0; a < 3; a++)
                pos[3 * i + a] = pp[a] + pr[3 * a] * off[0] + pr[3 * a + 1] * off[1] + pr[3 * a + 2] * off[2];
            mat_mul(pr, local, world);
        } else {
            for (int a = 0; a < 3; a++) pos[3 * i + a] = off[a];
            memcpy(world, local, sizeof world);
        }
        memcpy(rot + 9 * i, world, sizeof world);
    }
}
