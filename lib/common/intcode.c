/* intcode.c - model initialisation shared by encoder and decoder. */
#include "intcode.h"

void sisri_ic_model_init(ic_model *m, int n)
{
    for (int i = 0; i < n; i++) {
        rc_probs_init(&m[i].zero, 1);
        rc_probs_init(&m[i].sign, 1);
        rc_probs_init(m[i].tree, 1 << IC_TREE_BITS);
        rc_probs_init(m[i].second, 64);
    }
}
