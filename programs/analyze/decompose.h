/*
 * decompose.h - the representation of paper section 5.4: a clip broken into action segments
 * by the jerk-envelope segmentation (lib/compress/segment.h), and every segment decomposed with ONE
 * activation per joint (Eq. 9: coherent non-negative batch OMP, the joint's rotation
 * channels sharing the activation time, each channel with up to K bases of the shared
 * dictionary and non-negative weights).  The segment's feature is the magnitude of each
 * channel's activation ("only the magnitude of the activations as the weights", section
 * 5.4): the RMS over the segment of what the activation adds to the channel, i.e. each
 * weight times the RMS of the part of its basis that lies inside the segment, summed over
 * the activation's bases (degrees).  The bare weight would not do: OMP may place a basis
 * mostly outside the segment and fit a trend with its tail, at a weight far above the
 * signal's amplitude, and a small change of the input then moves the feature a lot.
 * per_basis keeps every basis apart instead (channels x bases values), which measured worse
 * (README).  The activation
 * time is what the coordination measure of section 5.5 compares across joints.
 *
 * The input of a segment, which PCA and sparse PCA get too: each rotation channel of the
 * segment, unwrapped (a jump of more than 180 degrees between frames is taken as a wrap),
 * resampled to M samples (the length normalisation, lib/common/resample.h) and its mean over the
 * segment removed (the non-negative model describes motion, not posture: the codec removes
 * the mean the same way, model_enc.c).
 */
#ifndef SISR_ANALYZE_DECOMPOSE_H
#define SISR_ANALYZE_DECOMPOSE_H

#define SISR_EXPERIMENTAL
#include "sisr_experimental.h"
#include "clips.h"

typedef struct {
    int M;             /* samples per segment after length normalisation (default 32, the
                          codec's samples per action instance, which the built-in
                          dictionary was learned at) */
    int K;             /* bases per activation, 1..SISR_X_MAX_K (default 1, the codec's
                          choice, model_enc.h; the paper's is 4) */
    int atoms;         /* activations per joint and segment (default 1, section 5.4); the
                          feature and the alignment use the strongest one */
    int per_basis;     /* 0: one magnitude per channel (default); 1: a weight per basis */
    sisr_x_seg_params seg;    /* segmentation (codec defaults) */
} an_params;

void an_params_default(an_params *p);

typedef struct {
    int node;          /* index in h.nodes */
    int nch;           /* rotation channels, 1..3 */
    int ch[3];         /* their index in a frame */
    int first_rot;     /* index of its first channel among the clip's rotation channels */
    int active;        /* 1 if the segmentation counted it as active (segment.h step 4) */
} an_joint;

typedef struct {
    int start, end;    /* frames [start, end) */
    double *time;      /* njoints: the strongest activation's time in frames from the
                          clip's start (the energy centroid of its bases), NaN if none */
    double *w;         /* nrot * fpc, the feature: w[r] the magnitude of channel r's
                          activation (fpc 1), or w[r * nbases + b] that of basis b in it
                          (per_basis); 0 where there is none */
    double *S;         /* nrot * M: the normalised signals (the PCA input) */
    double res2;       /* squared residual over the active joints' channels */
    double sig2;       /* squared signal over the same */
    size_t nres;       /* samples in res2 */
} an_segment;

typedef struct {
    an_joint *joints;
    int njoints;       /* joints with rotation channels (in node order) */
    int nrot;          /* rotation channels */
    int nbases, M;
    int fpc;           /* feature values per channel: 1, or nbases with per_basis */
    double frame_time;
    sisr_x_segments seg;    /* with the envelopes (keep_env) */
    an_segment *segs;
    int nsegs;
} an_decomp;

/* Segments clip c and decomposes every segment.  Returns SISR_OK, SISR_E_PARAM (bad
 * parameters, a dictionary with too few bases for K, or a clip without rotation channels)
 * or SISR_E_NOMEM; *out is overwritten, free it with an_decomp_free (also after an error). */
int an_decompose(const an_clip *c, const sisr_x_bases *d, const an_params *p, an_decomp *out);
void an_decomp_free(an_decomp *dc);

/* The feature length of a decomposition: nrot * fpc. */
int an_feature_len(const an_decomp *dc);

/* A description of what the features of a clip mean: the joint names and rotation channel
 * kinds in frame order.  Two clips' features are comparable exactly when their keys are
 * equal.  malloc'ed; NULL when out of memory. */
char *an_skeleton_key(const sisr_skeleton *h);

/* The segments an evaluation uses from a decomposition: the interior ones (between two cuts,
 * whole action instances) when there is at least one, else all. Returns the first index and
 * sets *count. */
int an_whole_segments(const an_decomp *dc, int *count);

/* The feature of the clip as a whole: the mean of its whole segments' features (all of
 * them when it has no interior segment); out[an_feature_len]. */
void an_clip_feature(const an_decomp *dc, double *out);

/* Root-mean-square residual (degrees) and residual energy / signal energy over all segments
 * (the average approximation error of section 5.5). */
void an_fit_error(const an_decomp *dc, double *rms_deg, double *rel);

#endif
