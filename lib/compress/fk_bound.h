/*
 * fk_bound.h - a guaranteed bound on the world position of every joint and End Site
 * (--max-fk-error, SPEC.md 10.1): the per-channel bounds that keep it, and the check.
 *
 * The composition (rigorous, first order is exact as an upper bound):
 *   - the rotation of a joint is the product of its Euler channels' rotations; an error of
 *     e_k degrees on each channel turns it by at most theta = sum_k e_k (pi / 180) (each
 *     perturbed factor is a rotation by e_k, and the geodesic distance is bi-invariant);
 *   - a rotation by theta moves a point at distance L from the joint by 2 L sin(theta / 2)
 *     <= theta L;
 *   - along a chain the displacements add (telescoping, every rotation preserving lengths):
 *     a point p moves by at most  sum over its ancestors j (and itself) of theta_j L_j(p)
 *     plus the position errors of the channels on that path, where L_j(p) is the length of
 *     the path from j to p (the sum of the local translations' lengths, the largest over the
 *     frames seen).
 * So every point p gives a linear constraint  sum_c a[p][c] b_c <= D  on the channel bounds
 * b_c (a: lever arms per degree for rotation channels, 1 for position channels; a position
 * channel's error adds along its axis, and |e| <= sum of the axes' errors).
 *
 * The allocation (the bounds' shape): that composition adds every error at its worst, while
 * the errors of many channels mostly do not line up, and a channel turning about an axis
 * near its bone (a twist) hardly moves what hangs below.  So the shape minimises an estimate
 * of the bits, sum_c sum_t log2(1 + |r_t| / (2 b_c)) over each channel's second differences
 * r_t, under  sum_c (j[p][c] b_c)^2 <= D^2,  j the lever of the poses seen (the distance of p
 * from the channel's axis): convex, solved by exponentiated dual ascent on the points'
 * multipliers and a bisection per channel.  It is then scaled by one factor into the
 * composition's set (the bound holds by construction at scale 0) and rounded down onto the
 * format's ladder 2^(k/8), so that channels share classes.  The blocks' step scales
 * (fk_block.h) then find how far the real errors let every step grow.
 */
#ifndef SISR_FK_BOUND_H
#define SISR_FK_BOUND_H

#include <stddef.h>

#include "bvh.h"

typedef struct {
    int npoints, nchannels;
    double *a;          /* npoints x nchannels, row-major: a[p * nchannels + c]: the lever arm
                           per degree of a rotation channel (path length), 1 for a position
                           channel on p's path, 0 for a channel not above p */
    double *j;          /* the same in the poses seen: p's distance from a rotation channel's
                           axis, largest over every 4th frame (per degree) */
} fk_levers;

/* The lever arms of skeleton h with the local translations of the frames values[0..n)
 * (n x h->nchannels; a joint's position channels replace its OFFSET's components, as BVH
 * readers do).  SISR_OK or SISR_E_NOMEM. */
int sisri_fk_levers(const bvh_header *h, const double *values, size_t n, fk_levers *out);
void sisri_fk_levers_free(fk_levers *l);

/* The rate model of the channels: per channel a histogram of the magnitudes of its second
 * differences over the frames values[0..n). */
typedef struct {
    int nchannels;
    double *hist;
} fk_rate;
int sisri_fk_rate(const bvh_header *h, const double *values, size_t n, fk_rate *out);
void sisri_fk_rate_free(fk_rate *r);

/* The allocation's model (SPEC.md 10.1, step 2): the bounds b (nchannels, each within
 * [1e-6, cap]) that minimise the estimated bits subject to sum_c (j[p][c] b_c)^2 <= D^2 for
 * every point p.  SISR_OK, SISR_E_NOMEM. */
int sisri_fk_model_bounds(const fk_levers *l, const fk_rate *rt, double D, const double *cap,
                          double *b);

/* Channel bounds b (nchannels) with every point within D by the composition (sum_c a[p][c]
 * b_c <= D): the model's, scaled by one factor into that set and rounded down onto the ladder,
 * each b[c] = 2^(ladder[c] / 8); caps cap per channel (> 0).  SISR_OK, SISR_E_NOMEM. */
int sisri_fk_allocate(const fk_levers *l, const fk_rate *rt, double D, const double *cap,
                      double *b, int *ladder);

/* The largest 2^(k / 8) <= v (the format's ladder, SPEC.md 5.1), its index in *k. */
double sisri_fk_ladder_below(double v, int *k);

/* The largest distance between the world positions of any node of h in frames orig[0..n)
 * and in dec[0..n) (both n x h->nchannels), and where (frame, node).  NaN when out of
 * memory. */
double sisri_fk_max_error(const bvh_header *h, const double *orig, const double *dec, size_t n,
                          size_t *worst_frame, int *worst_node);


#endif
