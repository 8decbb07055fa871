/*
 * test_rc_cost.c - the encoder's rate estimate (lib/compress/rc_cost.h):
 *   - ic_update2 moves the models exactly as the real coder (sisri_ic_encode2) moves them, on
 *     integers of every size and sign, zeros included;
 *   - the estimated bits of a stream, summed as it is coded, are within 1 % (plus a few bytes
 *     of the coder's flush) of what the range coder writes, on a skewed source and on a flat
 *     one;
 *   - a bit the model has learnt to expect costs well under one bit, the other well over.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "intcode.h"
#include "intcode_enc.h"
#include "rc_cost.h"
#include "rc_enc.h"

static uint64_t rng = 88172645463325252ull;
static uint64_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

/* A Laplacian-like integer of scale s (s = 0: mostly zeros), sometimes huge. */
static int64_t draw(double s)
{
    uint64_t u = next();
    if (u % 997 == 0) return (int64_t)(next() >> 4) * (u & 1 ? 1 : -1);
    double x = ((double)(u >> 11) + 0.5) / 9007199254740992.0;
    double m = -s * log(x);
    int64_t v = (int64_t)floor(m);
    return (next() & 1) ? -v : v;
}

static void run(const char *name, double s, size_t count)
{
    static rc_cost t;
    rc_cost_init(&t);
    rc_enc e;
    sisri_rc_enc_init(&e);
    rc_prob zc[2], ze[2];
    ic_model mc, me;
    rc_probs_init(zc, 2);
    rc_probs_init(ze, 2);
    sisri_ic_model_init(&mc, 1);
    sisri_ic_model_init(&me, 1);
    double bits = 0;
    int same = 1;
    for (size_t i = 0; i < count; i++) {
        int64_t r = draw(s);
        int k = (int)(i & 1);
        bits += ic_cost2(&t, &ze[k], &me, r);
        ic_update2(&ze[k], &me, r);
        sisri_ic_encode2(&e, &zc[k], &mc, r);
        if (memcmp(&zc[k], &ze[k], sizeof zc[k]) != 0 || memcmp(&mc, &me, sizeof mc) != 0) same = 0;
    }
    sisri_rc_enc_finish(&e);
    double real = 8.0 * (double)e.len;
    CHECKF(same, "%s: ic_update2 leaves the models as the coder does (%zu integers)", name, count);
    CHECKF(fabs(bits - real) <= 0.01 * real + 64, "%s: estimate %.0f bits, coder %.0f bits (within 1 %%)",
           name, bits, real);
    sisri_rc_enc_free(&e);
}

int main(void)
{
    run("mostly zeros", 0.15, 20000);
    run("scale 3", 3.0, 20000);
    run("scale 200", 200.0, 5000);

    rc_cost t;
    rc_cost_init(&t);
    rc_prob p;
    rc_probs_init(&p, 1);
    CHECK(fabs(rc_cost_bit(&t, &p, 0) - 1.0) < 0.01 && fabs(rc_cost_bit(&t, &p, 1) - 1.0) < 0.01,
          "a fresh model: one bit either way");
    for (int i = 0; i < 400; i++) rc_update(&p, 0);
    CHECKF(rc_cost_bit(&t, &p, 0) < 0.05 && rc_cost_bit(&t, &p, 1) > 5,
           "after 400 zeros: a zero %.4f bits, a one %.2f bits", rc_cost_bit(&t, &p, 0), rc_cost_bit(&t, &p, 1));
    return check_done();
}
