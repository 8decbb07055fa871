/* intcode_enc.c - encoder side of intcode.h. */
#include "intcode.h"
#include "intcode_enc.h"

void sisri_ic_encode(rc_enc *e, ic_model *m, int64_t r) { sisri_ic_encode2(e, &m->zero, m, r); }

void sisri_ic_encode2(rc_enc *e, rc_prob *zero, ic_model *m, int64_t r)
{
    sisri_rc_enc_bit(e, zero, r != 0);
    if (r == 0) return;
    uint64_t mag = r < 0 ? (uint64_t)0 - (uint64_t)r : (uint64_t)r;
    int nb = ic_bitlen(mag);
    sisri_rc_enc_bit(e, &m->sign, r < 0);
    sisri_rc_enc_tree(e, m->tree, IC_TREE_BITS, (unsigned)(nb - 1));
    if (nb >= 2) {
        sisri_rc_enc_bit(e, &m->second[nb], (unsigned)(mag >> (nb - 2)) & 1);
        if (nb >= 3) sisri_rc_enc_direct(e, mag & ((UINT64_C(1) << (nb - 2)) - 1), nb - 2);
    }
}
