/* units.c - the size of a skeleton and the guess of its length unit (bvh.h, SPEC.md 10 and
 * 10.1). */
#include <math.h>
#include <stdlib.h>

#include "bvh.h"
#include "sisr.h"

/* Bounding-box diagonal of the rest pose's nodes (skip_roots: those below a ROOT only, so that
 * a ROOT kept as a reference point at the origin, its figure far away, does not count). */
static double rest_pose_size(const bvh_header *h, int skip_roots)
{
    double *pos = malloc(sizeof(double) * 3 * (size_t)(h->nnodes ? h->nnodes : 1));
    if (!pos) return 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < h->nnodes; i++) {
        const bvh_node *nd = &h->nodes[i];
        for (int k = 0; k < 3; k++) {
            pos[3 * i + k] = nd->offset[k] + (nd->parent >= 0 ? pos[3 * nd->parent + k] : 0);
            if (skip_roots && nd->parent < 0) continue;
            if (pos[3 * i + k] < lo[k]) lo[k] = pos[3 * i + k];
            if (pos[3 * i + k] > hi[k]) hi[k] = pos[3 * i + k];
        }
    }
    free(pos);
    if (h->nnodes == 0 || !(hi[0] >= lo[0])) return 0;
    double d = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                    (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return isfinite(d) ? d : 0;
}

/* Bounding-box diagonal of the rest pose: the skeleton's size in file units (the default
 * position bound's scale, SPEC.md 10: every node). */
double sisri_skeleton_size(const bvh_header *h)
{
    return rest_pose_size(h, 0);
}

double sisri_skeleton_cm_per_unit(const bvh_header *h)
{
    double S = h->nnodes > 1 ? rest_pose_size(h, 1) : 0;
    if (!(S > 0)) return 1.0;
    /* a person in a rest pose spans about 2.1 m corner to corner (1.7 m tall, arms out) */
    double g = 210.0 / S;
    static const struct { double lo, hi, cm; } units[] = {
        {0.6, 1.6, 1.0},      /* centimetres (CMU cgspeed/Daz, Bandai-Namco) */
        {60, 160, 100.0},     /* metres */
        {0.06, 0.16, 0.1},    /* millimetres */
        {1.9, 3.4, 2.54},     /* inches */
        {4.5, 7.5, 2.54 / 0.45}, /* "CMU units" of the CMU MotionBuilder rigs, 1/0.45 in */
    };
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (g >= units[i].lo && g <= units[i].hi) return units[i].cm;
    return g; /* no usual unit: the skeleton's own scale */
}

double sisr_skeleton_cm_per_unit(const sisr_skeleton *skel)
{
    return skel ? sisri_skeleton_cm_per_unit(skel) : 0;
}
