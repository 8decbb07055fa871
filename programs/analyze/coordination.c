/*
 * coordination.c - the activation alignment score (coordination.h).
 */
#include "coordination.h"

#include <math.h>

double an_pair_alignment(const double *ta, const double *tb, int nseg)
{
    double sum = 0.0;
    int m = 0;
    for (int s = 0; s < nseg; s++)
        if (!isnan(ta[s]) && !isnan(tb[s])) {
            sum += ta[s] - tb[s];
            m++;
        }
    if (m < 2) return -1.0;
    double mean = sum / m, ss = 0.0;
    for (int s = 0; s < nseg; s++)
        if (!isnan(ta[s]) && !isnan(tb[s])) {
            double e = (ta[s] - tb[s]) - mean;
            ss += e * e;
        }
    return sqrt(ss / m);
}

double an_alignment_score(const double *times, int njoints, int nseg, const unsigned char *use,
                          int *ja, int *jb)
{
    double best = -1.0;
    for (int a = 0; a < njoints; a++) {
        if (use && !use[a]) continue;
        for (int b = a + 1; b < njoints; b++) {
            if (use && !use[b]) continue;
            double s = an_pair_alignment(times + (long)a * nseg, times + (long)b * nseg, nseg);
            if (s > best) {
                best = s;
                if (ja) *ja = a;
                if (jb) *jb = b;
            }
        }
    }
    return best;
}
