/*
 * test_wavelet.c - the transform coding of a channel (lib/common/wavelet.h, SPEC.md 6.10):
 *   - the band layout of 6.10 for every n and L;
 *   - perfect reconstruction: the inverse undoes the forward transform (to rounding) for every
 *     length 1..70 and longer ones, at every level count;
 *   - the (4,4) wavelet's detail coefficients vanish on cubics away from the ends, and on
 *     constants everywhere (so a constant channel codes as zeros);
 *   - the codes of several channels in one range coder (detail flags, cross-channel contexts,
 *     corrections, huge and zero codes, n = 1 and 2) decode to exactly what was coded, and the
 *     decoded values equal the reconstruction computed directly;
 *   - a coder cut short is reported (d.over), never read past;
 *   - the mixing of a joint (6.11): the matrix of an integer quaternion is a rotation (to
 *     rounding), its entries exactly the quotients SPEC.md gives, components out of range or
 *     all zero refused; mixing with R after R^T gives the channels back.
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
#include "block.h"
#include "intcode_enc.h"
#include "rc_enc.h"
#include "wavelet_dec.h"
#include "wavelet_enc.h"

static const size_t LENGTHS[] = {127, 128, 129, 300, 1000, 4096};
static const int LEVELS[] = {0, 1, 2, 3, 6, 10, 15};
#define NLEV (int)(sizeof LEVELS / sizeof LEVELS[0])

static void test_layout(void)
{
    int ok = 1;
    char first[160] = "";
    for (size_t n = 1; n <= 5000 && ok; n++)
        for (int L = 0; L <= WL_MAX_LEVELS && ok; L++) {
            wl_bands b;
            sisri_wl_layout(n, L, &b);
            /* 6.10: m_0 = n; while j < L and m_j >= 2: m_{j+1} = ceil(m_j / 2) */
            size_t m = n;
            int j = 0;
            while (j < L && m >= 2) {
                m = (m + 1) / 2;
                j++;
                if (b.m[j] != m) ok = 0;
            }
            if (b.J != j || b.m[0] != n) ok = 0;
            if (!ok) snprintf(first, sizeof first, "n %zu L %d: J %d (expected %d)", n, L, b.J, j);
        }
    CHECKF(ok, "band layout of SPEC.md 6.10 for n 1..5000, L 0..15 %s", first);
}

static void test_perfect_reconstruction(void)
{
    double worst = 0;
    size_t worst_n = 0;
    int worst_L = 0;
    size_t cap = 4096;
    double *x = xmalloc(cap * sizeof *x), *w = xmalloc(cap * sizeof *w), *tmp = xmalloc(cap * sizeof *tmp);
    for (size_t k = 0; k < 70 + sizeof LENGTHS / sizeof LENGTHS[0]; k++) {
        size_t n = k < 70 ? k + 1 : LENGTHS[k - 70];
        for (int li = 0; li < NLEV; li++) {
            wl_bands b;
            sisri_wl_layout(n, LEVELS[li], &b);
            for (size_t t = 0; t < n; t++) x[t] = w[t] = 360 * rnd_unit() - 180;
            sisri_wl_forward(&b, w, tmp);
            sisri_wl_inverse(&b, w, tmp);
            for (size_t t = 0; t < n; t++)
                if (fabs(w[t] - x[t]) > worst) worst = fabs(w[t] - x[t]), worst_n = n, worst_L = LEVELS[li];
        }
    }
    CHECKF(worst < 1e-10, "perfect reconstruction at zero quantisation, n 1..70 and up to 4096, L 0..15: "
           "worst error %.3g deg (n %zu, L %d)", worst, worst_n, worst_L);
    free(x);
    free(w);
    free(tmp);
}

static void test_vanishing(void)
{
    size_t n = 300;
    double *w = xmalloc(n * sizeof *w), *tmp = xmalloc(n * sizeof *tmp);
    wl_bands b;
    sisri_wl_layout(n, 1, &b);
    double worst = 0;
    for (int deg = 0; deg <= 3; deg++) {
        for (size_t t = 0; t < n; t++) {
            double u = (double)t / (double)n;
            w[t] = 10 + 40 * u - (deg >= 2 ? 30 * u * u : 0) + (deg >= 3 ? 25 * u * u * u : 0);
        }
        sisri_wl_forward(&b, w, tmp);
        /* one level: details at b.m[1] + i; i = 2 .. len-3 see no reflection */
        size_t len = b.m[0] - b.m[1];
        for (size_t i = 2; i + 2 < len; i++)
            if (fabs(w[b.m[1] + i]) > worst) worst = fabs(w[b.m[1] + i]);
    }
    CHECKF(worst < 1e-10, "(4,4) details vanish on polynomials up to cubics (interior): worst %.3g", worst);

    for (size_t nn = 1; nn <= 300; nn += 13) {
        sisri_wl_layout(nn, 10, &b);
        for (size_t t = 0; t < nn; t++) w[t] = -123.456;
        sisri_wl_forward(&b, w, tmp);
        for (size_t i = b.m[b.J]; i < nn; i++)
            if (fabs(w[i]) > worst) worst = fabs(w[i]);
    }
    CHECKF(worst < 1e-10, "a constant channel has no detail (every length, 10 levels): worst %.3g", worst);
    free(w);
    free(tmp);
}

/* Several channels through one coder: what sisri_block_encode / decode do per block. */
static int roundtrip(size_t n, int L, int nch, int kind, char *why, size_t whylen)
{
    wl_bands b;
    sisri_wl_layout(n, L, &b);
    int64_t *q = xmalloc((size_t)nch * n * sizeof *q), *corr = xmalloc((size_t)nch * n * sizeof *corr);
    unsigned char *has_corr = xmalloc((size_t)nch);
    for (int c = 0; c < nch; c++) {
        int64_t *qc = q + (size_t)c * n;
        int quiet = kind == 1 || (c % 3 == 1);
        for (size_t i = 0; i < n; i++) {
            uint64_t r = rnd();
            int64_t mag = (r & 7) == 0 ? (int64_t)(rnd() & mask_bits(40)) : (int64_t)(r >> 60) - 8;
            qc[i] = i < b.m[b.J] ? mag : quiet ? 0 : ((r >> 8) & 3) ? 0 : mag;
        }
        has_corr[c] = kind == 2 || (c % 4 == 3);
        for (size_t t = 0; t < n; t++)
            corr[(size_t)c * n + t] = has_corr[c] && (rnd() & 3) == 0 ? (int64_t)(rnd() % 9) - 4 : 0;
    }
    rc_enc e;
    sisri_rc_enc_init(&e);
    block_models *md = xmalloc(sizeof *md);
    sisri_block_models_init(md);
    const int64_t *xq = NULL;
    int det = 1;
    for (int c = 0; c < nch; c++) {
        const int64_t *qc = q + (size_t)c * n;
        sisri_wl_channel_encode(&e, md, &b, &det, qc, xq, has_corr[c] ? corr + (size_t)c * n : NULL);
        if (det) xq = qc;
    }
    sisri_rc_enc_finish(&e);

    int ok = !e.oom;
    rc_dec d;
    rc_dec_init(&d, e.buf, e.len);
    sisri_block_models_init(md);
    int64_t *dq = xmalloc((size_t)nch * n * sizeof *dq);
    double *v = xmalloc(n * sizeof *v), *ref = xmalloc(n * sizeof *ref), *tmp = xmalloc(n * sizeof *tmp);
    const int64_t *dxq = NULL;
    det = 1;
    double step = 0.37, cstep = 1.9;
    for (int c = 0; c < nch && ok; c++) {
        int64_t *dc = dq + (size_t)c * n;
        int64_t *dcorr = xmalloc(n * sizeof *dcorr);
        int hc = sisri_wl_channel_decode(&d, md, &b, step, 10, &det, dc, dxq, v, tmp, dcorr);
        if (hc != has_corr[c] || (hc && memcmp(dcorr, corr + (size_t)c * n, n * sizeof *dcorr) != 0)) {
            snprintf(why, whylen, "channel %d: corrections differ", c);
            ok = 0;
        }
        if (hc)
            for (size_t t = 0; t < n; t++) v[t] = v[t] + (double)dcorr[t] * cstep;
        free(dcorr);
        if (det) dxq = dc;
        if (d.over) { snprintf(why, whylen, "channel %d: coder ran out", c); ok = 0; break; }
        if (memcmp(dc, q + (size_t)c * n, n * sizeof *dc) != 0) {
            snprintf(why, whylen, "channel %d: codes differ", c);
            ok = 0;
            break;
        }
        /* the values: dequantise, inverse, correction, computed here directly */
        sisri_wl_dequantise(&b, q + (size_t)c * n, step, 10, ref);
        sisri_wl_inverse(&b, ref, tmp);
        if (has_corr[c])
            for (size_t t = 0; t < n; t++) ref[t] = ref[t] + (double)corr[(size_t)c * n + t] * cstep;
        if (memcmp(v, ref, n * sizeof *v) != 0) {
            snprintf(why, whylen, "channel %d: values differ", c);
            ok = 0;
        }
    }
    /* the same data cut short: the decoder notices, whatever it has read */
    if (ok && e.len > 8) {
        rc_dec_init(&d, e.buf, e.len / 2);
        sisri_block_models_init(md);
        dxq = NULL;
        det = 1;
        for (int c = 0; c < nch && !d.over; c++) {
            int64_t *dc = dq + (size_t)c * n;
            int64_t *dcorr = xmalloc(n * sizeof *dcorr);
            sisri_wl_channel_decode(&d, md, &b, step, 10, &det, dc, dxq, v, tmp, dcorr);
            free(dcorr);
            if (det) dxq = dc;
        }
        if (!d.over) { snprintf(why, whylen, "half the data decoded without running out"); ok = 0; }
    }
    sisri_rc_enc_free(&e);
    free(md); free(q); free(corr); free(has_corr); free(dq); free(v); free(ref); free(tmp);
    return ok;
}

static void test_coding(void)
{
    static const size_t NS[] = {1, 2, 3, 5, 17, 64, 300, 1031};
    for (size_t k = 0; k < sizeof NS / sizeof NS[0]; k++)
        for (int kind = 0; kind < 3; kind++) {
            char why[160] = "";
            int ok = roundtrip(NS[k], 10, 7, kind, why, sizeof why);
            CHECKF(ok, "codes of 7 channels, n %zu, %s: decoded exactly, values as reconstructed %s", NS[k],
                   kind == 0 ? "mixed" : kind == 1 ? "approximation only" : "every channel corrected", why);
        }
    char why[160] = "";
    CHECKF(roundtrip(300, 0, 3, 0, why, sizeof why), "L = 0 (no level: the approximation is the channel) %s", why);
}

static void test_mixing(void)
{
    int ok = 1, exact = 1;
    double worst = 0;
    for (int k = 0; k < 2000; k++) {
        int64_t q[4];
        for (int i = 0; i < 4; i++) q[i] = (int64_t)(rnd() % 129) - 64;
        if (k == 0) q[0] = 64, q[1] = q[2] = q[3] = 0; /* the identity */
        if (!q[0] && !q[1] && !q[2] && !q[3]) q[0] = 1;
        double R[9];
        if (sisri_wl_quat_matrix(q, R) != SISR_OK) { ok = 0; break; }
        int64_t w = q[0], x = q[1], y = q[2], z = q[3], n = w * w + x * x + y * y + z * z;
        if (R[1] != (double)(2 * (x * y - w * z)) / (double)n || R[8] != (double)(w * w - x * x - y * y + z * z) / (double)n)
            exact = 0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double dot = R[3 * i] * R[3 * j] + R[3 * i + 1] * R[3 * j + 1] + R[3 * i + 2] * R[3 * j + 2];
                if (fabs(dot - (i == j)) > worst) worst = fabs(dot - (i == j));
            }
        double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
        if (fabs(det - 1) > 1e-12) ok = 0;
        if (k == 0 && !(R[0] == 1 && R[4] == 1 && R[8] == 1 && R[1] == 0)) ok = 0;
        /* z = R^T x, then mixed back */
        double a[5], b[5], c[5], x0[5], x1[5], x2[5];
        for (int t = 0; t < 5; t++) {
            x0[t] = 360 * rnd_unit() - 180; x1[t] = 360 * rnd_unit() - 180; x2[t] = 360 * rnd_unit() - 180;
            a[t] = R[0] * x0[t] + R[3] * x1[t] + R[6] * x2[t];
            b[t] = R[1] * x0[t] + R[4] * x1[t] + R[7] * x2[t];
            c[t] = R[2] * x0[t] + R[5] * x1[t] + R[8] * x2[t];
        }
        sisri_wl_mix(R, a, b, c, 5);
        for (int t = 0; t < 5; t++)
            if (fabs(a[t] - x0[t]) > 1e-11 || fabs(b[t] - x1[t]) > 1e-11 || fabs(c[t] - x2[t]) > 1e-11) ok = 0;
    }
    CHECKF(ok && worst < 1e-14, "a quaternion's matrix is a rotation (orthonormal to %.2g, det 1) and mixing undoes R^T", worst);
    CHECK(exact, "its entries are the exact integer numerators over n, one division each (SPEC.md 6.11)");
    double R[9];
    int64_t zero[4] = {0, 0, 0, 0}, big[4] = {WL_QUAT_MAX + 1, 0, 0, 0}, neg[4] = {0, -WL_QUAT_MAX - 1, 0, 0},
            top[4] = {WL_QUAT_MAX, WL_QUAT_MAX, -WL_QUAT_MAX, WL_QUAT_MAX};
    CHECK(sisri_wl_quat_matrix(zero, R) == SISR_E_CORRUPT && sisri_wl_quat_matrix(big, R) == SISR_E_CORRUPT &&
              sisri_wl_quat_matrix(neg, R) == SISR_E_CORRUPT && sisri_wl_quat_matrix(top, R) == SISR_OK,
          "quaternions all zero or beyond 2^20 are corrupt; 2^20 itself is not");
}

int main(void)
{
    test_layout();
    test_perfect_reconstruction();
    test_vanishing();
    test_coding();
    test_mixing();
    return check_done();
}
