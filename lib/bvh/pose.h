/*
 * pose.h - a node's rotation as a matrix and a quaternion, back to Euler angles, and the
 * interpolation of rotations (pose.c): what sisr_player_sample needs to blend two frames
 * without lerping Euler angles across a wrap.
 *
 * Conventions are those of the forward kinematics (kinematics.c, SPEC.md 10.1): a node's
 * rotation channels compose in file order, each turning about its own axis after the ones
 * before it, R = R_a(v_a) R_b(v_b) R_c(v_c), row-major, angles in degrees.  Quaternions are
 * (x, y, z, w) with w >= 0 where it matters, unit length.
 */
#ifndef SISR_POSE_H
#define SISR_POSE_H

#include "bvh.h"

/* R of node nd's rotation channels in frame values v (the identity without any). */
void sisri_pose_node_matrix(const bvh_node *nd, const double *v, double r[9]);

/* The quaternion of the same rotation, composed directly from the channels' half angles (one
 * sine and cosine each; the sign of the product, not normalised to w >= 0). */
void sisri_pose_node_quat(const bvh_node *nd, const double *v, double q[4]);

void sisri_quat_from_matrix(const double r[9], double q[4]);
void sisri_matrix_from_quat(const double q[4], double r[9]);

/* The rotation a fraction t of the way from a to b along the shorter arc (slerp; nlerp
 * where the two are within 1e-6 rad). */
void sisri_quat_slerp(const double a[4], const double b[4], double t, double out[4]);

/* The angles (degrees) about the distinct axes ax[0], ax[1], ax[2] (0 x, 1 y, 2 z) whose
 * composition R_ax0 R_ax1 R_ax2 is r: of the two equivalent triples and their 360-degree
 * turns, the one nearest to ref (each angle within 180 degrees of ref's). */
void sisri_euler_from_matrix(const double r[9], const int ax[3], const double ref[3], double out[3]);

/* x + 360 k nearest to ref. */
double sisri_angle_near(double x, double ref);

#endif
