/*
 * test_intcode.c - the integer models (lib/common/intcode.h, lib/compress/intcode_enc.h): every
 * bit length 0..62 and both signs, the extremes.
 */
#define _GNU_SOURCE /* MAP_ANONYMOUS, fopencookie */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "sisr.h"
#include "unit.h"
#include "intcode.h"
#include "intcode_enc.h"
#include "rc.h"
#include "rc_enc.h"

/* ------------------------------------------------------------------ intcode */

static void test_intcode(void)
{
    size_t n = 0, cap = 63 * 2 * 200 + 64;
    int64_t *v = xmalloc(cap * sizeof *v);
    for (int b = 0; b <= 62; b++)
        for (int sgn = 0; sgn < 2; sgn++)
            for (int k = 0; k < 200; k++) {
                uint64_t mag = b == 0 ? 0 : ((uint64_t)1 << (b - 1)) | (rnd() & mask_bits(b - 1));
                if (k == 0 && b > 0) mag = (uint64_t)1 << (b - 1);
                if (k == 1 && b > 0) mag = mask_bits(b);
                v[n++] = sgn ? -(int64_t)mag : (int64_t)mag;
            }
    const int64_t ext[] = {(int64_t)1 << 62, -((int64_t)1 << 62), ((int64_t)1 << 62) - 1,
                           -(((int64_t)1 << 62) - 1), INT64_MAX, -INT64_MAX, 0, 1, -1, 0};
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; i++) v[n++] = ext[i];
    /* shuffle half of them so that contexts see mixtures, keep the sorted half */
    for (size_t i = n / 2; i + 1 < n; i++) {
        size_t j = i + rnd_below(n - i);
        int64_t tmp = v[i];
        v[i] = v[j];
        v[j] = tmp;
    }

    ic_model m[IC_BUCKETS];
    sisri_ic_model_init(m, IC_BUCKETS);
    rc_enc e;
    sisri_rc_enc_init(&e);
    int64_t prev = 0;
    for (size_t i = 0; i < n; i++) {
        sisri_ic_encode(&e, &m[ic_bucket(prev)], v[i]);
        prev = v[i];
    }
    sisri_rc_enc_finish(&e);
    sisri_ic_model_init(m, IC_BUCKETS);
    rc_dec d;
    rc_dec_init(&d, e.buf, e.len);
    prev = 0;
    size_t bad = n;
    for (size_t i = 0; i < n; i++) {
        int64_t r = ic_decode(&d, &m[ic_bucket(prev)]);
        if (r != v[i] && bad == n) bad = i;
        prev = r;
    }
    CHECKF(bad == n && !d.over,
           "intcode: %zu integers of every bit length 0..62, both signs, +-2^62, +-INT64_MAX "
           "round-trip (first mismatch %zu: %lld)", n, bad, bad < n ? (long long)v[bad] : 0LL);
    sisri_rc_enc_free(&e);

    int okb = ic_bitlen(0) == 0 && ic_bitlen(1) == 1 && ic_bitlen(UINT64_MAX) == 64 &&
              ic_bitlen((uint64_t)1 << 62) == 63;
    CHECK(okb, "intcode: ic_bitlen of 0, 1, 2^62, UINT64_MAX");
    CHECK(ic_bucket(0) == 0 && ic_bucket(-1) == 1 && ic_bucket(3) == 2 && ic_bucket(-15) == 3 &&
              ic_bucket(255) == 4 && ic_bucket(256) == 5 && ic_bucket(INT64_MIN) == 5,
          "intcode: ic_bucket boundaries (also INT64_MIN)");

    /* a single value per stream, for every bit length: the smallest streams decode too */
    int all = 1;
    for (int b = 0; b <= 62 && all; b++) {
        int64_t x = b ? -(int64_t)mask_bits(b) : 0;
        sisri_ic_model_init(m, 1);
        sisri_rc_enc_init(&e);
        sisri_ic_encode(&e, &m[0], x);
        sisri_rc_enc_finish(&e);
        sisri_ic_model_init(m, 1);
        rc_dec_init(&d, e.buf, e.len);
        if (ic_decode(&d, &m[0]) != x || d.over) all = 0;
        sisri_rc_enc_free(&e);
    }
    CHECK(all, "intcode: one value per stream, every bit length");
    free(v);
}

int main(void)
{
    test_intcode();
    return check_done();
}
