/*
 * coordination.h - the alignment score of paper section 5.5.  Each joint has a sequence of
 * activation times, one per segment (decompose.h: the strongest activation of the joint in
 * that segment).  The alignment score of two joints is the zero-mean standard deviation of
 * the differences between their corresponding times,
 *     d_s = t_a(s) - t_b(s),   score(a, b) = sqrt(mean_s (d_s - mean(d))^2),
 * over the segments where both have an activation (a constant lag between two joints is
 * coordination, not a lack of it, so the mean difference is taken out).  The activation
 * alignment score is the largest pairwise score: the worst-coordinated pair of joints.
 */
#ifndef SISR_ANALYZE_COORDINATION_H
#define SISR_ANALYZE_COORDINATION_H

/* times[j * nseg + s]: joint j's time in segment s, NaN where it has none.  use[j] (may be
 * NULL: all) selects the joints compared.  Pairs with fewer than 2 common segments are
 * skipped.  Returns the largest pairwise score (in the unit of the times) and the pair in
 * *ja, *jb (may be NULL), or -1 when no pair qualifies. */
double an_alignment_score(const double *times, int njoints, int nseg, const unsigned char *use,
                          int *ja, int *jb);

/* The pairwise score of two sequences (the same convention; -1 with fewer than 2 pairs). */
double an_pair_alignment(const double *ta, const double *tb, int nseg);

#endif
