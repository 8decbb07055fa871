/* intcode_enc.c - encoder side of intcode.h. */
#include "intcode.h"

void ic_encode(rc_enc *e, ic_model *m, int64_t r)
{
    if (r == 0) {
        rc_enc_tree(e, m->tree, IC_TREE_BITS, 0);
        return;
    }
    uint64_t mag = r < 0 ? (uint64_t)0 - (uint64_t)r : (uint64_t)r;
    int nb = ic_bitlen(mag);
    unsigned tok = (unsigned)(2 * nb - 1 + (r < 0));
    rc_enc_tree(e, m->tree, IC_TREE_BITS, tok);
    if (nb >= 2) {
        rc_enc_bit(e, &m->second[nb], (unsigned)(mag >> (nb - 2)) & 1);
        if (nb >= 3) rc_enc_direct(e, mag & ((UINT64_C(1) << (nb - 2)) - 1), nb - 2);
    }
}
