/*
 * test_model.c - the sparse model in the codec: dictionary images (.sisd), the model syntax
 * of a MODEL_BLOCK (written then read back), the B-spline resampler, the smoother at cuts,
 * the built-in dictionary, and sisri_model_fit recovering a block made of dictionary atoms.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dict_write.h"
#include "intcode_enc.h"
#include "rc_enc.h"
#include "dict.h"
#include "model.h"
#include "model_enc.h"
#include "resample.h"
#include "sisr.h"

static uint64_t rng = 88172645463325252ull;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void test_dict_image(void)
{
    sparse_dict d = {3, 8, malloc(24 * sizeof(double))};
    for (int i = 0; i < 24; i++) d.b[i] = sin(0.3 * i) + 0.1 * i;
    sisr_buf img = {0};
    uint32_t id = 0;
    CHECK(sisri_dict_serialise(&d, "test", &img, &id) == SISR_OK && id != 0, "dict: serialise");
    sisr_dict p;
    CHECK(sisri_dict_parse(img.data, img.len, &p) == SISR_OK, "dict: parse");
    int same = p.d.n == 3 && p.d.len == 8 && p.id == id && strcmp(p.about, "test") == 0;
    for (int i = 0; i < 24 && same; i++) same = p.d.b[i] == (double)(float)d.b[i];
    CHECK(same, "dict: values are the binary32 roundings, ID and text kept");
    sisri_dict_free(&p);
    /* the ID follows the content */
    float f[24];
    for (int i = 0; i < 24; i++) f[i] = (float)d.b[i];
    CHECK(sisri_dict_content_id(3, 8, f) == id, "dict: ID = content ID");
    f[5] = nextafterf(f[5], 10.0f);
    CHECK(sisri_dict_content_id(3, 8, f) != id, "dict: one ulp changes the ID");
    /* every single-byte change is rejected */
    int all = 1;
    for (size_t i = 0; i < img.len; i++) {
        unsigned char *c = malloc(img.len);
        memcpy(c, img.data, img.len);
        c[i] ^= 0x41;
        int rc = sisri_dict_parse(c, img.len, &p);
        sisri_dict_free(&p);
        if (rc == SISR_OK) all = 0;
        free(c);
    }
    CHECK(all, "dict: every byte flip rejected");
    int trunc = 1;
    for (size_t n = 0; n < img.len; n++) {
        int rc = sisri_dict_parse(img.data, n, &p);
        sisri_dict_free(&p);
        if (rc == SISR_OK) trunc = 0;
    }
    CHECK(trunc, "dict: every truncation rejected");
    CHECK(sisri_dict_parse((const unsigned char *)"\x89SISR\r\n\x1a........", 20, &p) == SISR_E_FORMAT, "dict: a .sisr file is not a dictionary");
    sisri_dict_free(&p);
    /* version 2 with its CRC fixed: unsupported */
    unsigned char *c = malloc(img.len);
    memcpy(c, img.data, img.len);
    c[8] = 2;
    sisr_put_le32(c + img.len - 4, sisri_crc32(0, c, img.len - 4));
    CHECK(sisri_dict_parse(c, img.len, &p) == SISR_E_UNSUPPORTED, "dict: version 2 is unsupported");
    sisri_dict_free(&p);
    free(c);
    sisr_buf_free(&img);
    free(d.b);
}

static void test_builtin(void)
{
    const sisr_dict *b = sisri_dict_builtin();
    if (!CHECK(b != NULL, "builtin dictionary parses")) return;
    CHECKF(b->d.n == 15 && b->d.len == 32, "builtin: N 15, L 32 (got %d x %d)", b->d.n, b->d.len);
    int unit = 1;
    for (int i = 0; i < b->d.n; i++) {
        double e = 0;
        for (int t = 0; t < b->d.len; t++) e += b->d.b[i * b->d.len + t] * b->d.b[i * b->d.len + t];
        if (fabs(e - 1) > 1e-5) unit = 0;
    }
    CHECK(unit, "builtin: bases of unit norm");
    CHECK(sisri_dict_builtin() == b, "builtin: parsed once");
}

static void test_bspline(void)
{
    double in[10], out[37];
    for (int i = 0; i < 10; i++) in[i] = 3.0 - 0.5 * i;
    sisri_resample_bspline(in, 10, 1, out, 37, 1);
    double err = 0;
    for (int i = 0; i < 37; i++) err = fmax(err, fabs(out[i] - (3.0 - 0.5 * (9.0 * i / 36.0))));
    CHECKF(err < 1e-12, "bspline: reproduces a line (max err %g)", err);
    for (int i = 0; i < 10; i++) in[i] = 7.25;
    sisri_resample_bspline(in, 10, 1, out, 5, 1);
    int cst = 1;
    for (int i = 0; i < 5; i++) cst &= fabs(out[i] - 7.25) < 1e-12;
    CHECK(cst, "bspline: keeps a constant");
    /* C2: the second difference of a fine resampling has no jumps at the knots */
    for (int i = 0; i < 10; i++) in[i] = (i % 3 == 0) ? 1.0 : 0.0;
    double fine[901];
    sisri_resample_bspline(in, 10, 1, fine, 901, 1);
    double jump = 0;
    for (int i = 2; i < 899; i++) {
        double d2a = fine[i + 1] - 2 * fine[i] + fine[i - 1], d2b = fine[i + 2] - 2 * fine[i + 1] + fine[i];
        jump = fmax(jump, fabs(d2b - d2a));
    }
    CHECKF(jump < 1e-5, "bspline: curvature continuous (largest jump of 2nd difference %g)", jump);
}

/* A model with random atoms, coded and decoded: the same model comes back. */
static void test_syntax(void)
{
    clip_channel ch[7];
    memset(ch, 0, sizeof ch);
    for (int c = 0; c < 7; c++) {
        ch[c].kind = c < 1 ? 0 : 3 + (c - 1) % 3;
        ch[c].role = c == 0 ? 0 : c < 4 ? 2 + (c - 1) : 1;
        ch[c].triple = c >= 1 && c < 4 ? 1 : c;
    }
    clip_desc clip = {.lossless = 0, .eol = 0, .nchannels = 7, .ch = ch};
    sparse_dict d = {15, 32, calloc(15 * 32, sizeof(double))};
    for (int i = 0; i < 15 * 32; i++) d.b[i] = urand() - 0.5;
    size_t n = 500;
    block_model m;
    sisri_block_model_alloc(&m, 7, 3);
    m.seg_frames[0] = 100; m.seg_frames[1] = 250; m.seg_frames[2] = 150;
    m.seg_samples[0] = 30; m.seg_samples[1] = 64; m.seg_samples[2] = 41;
    m.M = 135;
    m.smooth = 3;
    m.wexp = 2;
    /* the triple shares times -31, 110, 134 (channel 2 skips 110), channel 4 its own, 5 none;
     * channel 3 in the Eq. 1 form */
    /* -31 to 110: a gap larger than M itself (a bound the decoder once got wrong) */
    int32_t tt[3] = {-31, 110, 134};
    for (int c = 1; c <= 4; c++) {
        m.atoms[c] = calloc(3, sizeof(sparse_atom));
        size_t k = 0;
        for (int j = 0; j < 3; j++) {
            if (c == 2 && j == 1) continue;
            if (c == 4 && j > 0) continue;
            sparse_atom *a = &m.atoms[c][k++];
            a->t = c == 4 ? 134 : tt[j];
            a->nb = (uint8_t)(1 + (c + j) % 3);
            for (int q = 0; q < a->nb; q++) {
                a->basis[q] = (uint8_t)((c * 5 + j * 3 + q) % 15);
                a->w[q] = 0.25 * (1 + (c + q + j) % 9);
            }
        }
        m.natoms[c] = k;
    }
    m.form[3] = 1;
    m.tpl_nb[3] = 2;
    m.tpl_id[3][0] = 7; m.tpl_id[3][1] = 2;
    m.tpl_c[3][0] = 8; m.tpl_c[3][1] = 3;
    for (size_t k = 0; k < m.natoms[3]; k++) {
        sparse_atom *a = &m.atoms[3][k];
        a->nb = 2;
        a->basis[0] = 7; a->basis[1] = 2;
        double sq = (double)(5 + 7 * k);
        a->w[0] = (sq * 8.0) * 0.25;
        a->w[1] = (sq * 3.0) * 0.25;
    }
    block_models md;
    sisri_block_models_init(&md);
    rc_enc e;
    sisri_rc_enc_init(&e);
    sisri_model_encode(&e, &md, &clip, &d, &m);
    sisri_rc_enc_finish(&e);
    sisri_block_models_init(&md);
    rc_dec dd;
    rc_dec_init(&dd, e.buf, e.len);
    block_model r;
    int rc = sisri_model_decode(&dd, &md, &clip, &d, n, &r);
    int same = rc == SISR_OK && r.nseg == 3 && r.M == 135 && r.smooth == 3 && r.wexp == 2;
    for (int k = 0; same && k < 3; k++) same = r.seg_frames[k] == m.seg_frames[k] && r.seg_samples[k] == m.seg_samples[k];
    for (int c = 0; same && c < 7; c++) {
        same = r.natoms[c] == m.natoms[c];
        for (size_t k = 0; same && k < m.natoms[c]; k++) {
            const sparse_atom *a = &m.atoms[c][k], *b = &r.atoms[c][k];
            same = a->t == b->t && a->nb == b->nb;
            for (int q = 0; same && q < a->nb; q++) same = a->basis[q] == b->basis[q] && a->w[q] == b->w[q];
        }
    }
    CHECK(same, "syntax: segments, times, bases and weights come back (free and Eq. 1 forms)");
    CHECK(rc == SISR_OK && r.form[3] == 1 && r.form[1] == 0 && r.tpl_nb[3] == 2 && r.tpl_c[3][1] == 3,
          "syntax: the Eq. 1 template comes back");
    /* reconstruction: encoder side = decoder side, bit for bit */
    double *y1 = malloc(n * sizeof *y1), *y2 = malloc(n * sizeof *y2);
    double *w = malloc(sisri_model_work_size(&m, n) * sizeof *w);
    int eq = 1;
    for (int c = 0; c < 7; c++) {
        sisri_model_reconstruct(&m, &d, c, n, y1, w);
        sisri_model_reconstruct(&r, &d, c, n, y2, w);
        eq &= memcmp(y1, y2, n * sizeof *y1) == 0;
    }
    CHECK(eq, "syntax: same reconstruction from the decoded model");
    /* a damaged stream never decodes silently into something out of range */
    int bad = 0;
    for (size_t i = 0; i < e.len; i++) {
        unsigned char *c = malloc(e.len);
        memcpy(c, e.buf, e.len);
        c[i] ^= 0x5A;
        sisri_block_models_init(&md);
        rc_dec_init(&dd, c, e.len);
        block_model x;
        if (sisri_model_decode(&dd, &md, &clip, &d, n, &x) == SISR_OK) {
            for (int cc = 0; cc < 7; cc++)
                for (size_t k = 0; k < x.natoms[cc]; k++)
                    if (x.atoms[cc][k].t < -31 || x.atoms[cc][k].t >= (int32_t)x.M) bad = 1;
        }
        sisri_block_model_free(&x);
        free(c);
    }
    CHECK(!bad, "syntax: damaged streams stay within the stated ranges");
    free(y1); free(y2); free(w);
    sisri_block_model_free(&m);
    sisri_block_model_free(&r);
    sisri_rc_enc_free(&e);
    free(d.b);
}

/* The smoother: a step at a cut becomes a ramp of 2h + 1 frames, the rest is untouched. */
static void test_smoother(void)
{
    sparse_dict d = {1, 2, (double[]){1.0, 1.0}};
    block_model m;
    sisri_block_model_alloc(&m, 1, 2);
    m.seg_frames[0] = 10; m.seg_frames[1] = 10;
    m.seg_samples[0] = 10; m.seg_samples[1] = 10;
    m.M = 20;
    m.smooth = 2;
    /* atoms at 0,2,4,6,8 make the first segment 1.0; the second stays 0 */
    m.atoms[0] = calloc(5, sizeof(sparse_atom));
    for (int k = 0; k < 5; k++) { m.atoms[0][k].t = 2 * k; m.atoms[0][k].nb = 1; m.atoms[0][k].w[0] = 1; }
    m.natoms[0] = 5;
    double y[20], w[64];
    sisri_model_reconstruct(&m, &d, 0, 20, y, w);
    /* unsmoothed: 1 for t < 10 (B-spline of a constant is constant except at the segment's
     * end where the extrapolation is linear: still 1), 0 after */
    double want[20];
    for (int t = 0; t < 20; t++) want[t] = t < 10 ? 1 : 0;
    double sm[20];
    memcpy(sm, want, sizeof sm);
    for (int t = 8; t < 12; t++) {
        double s = 0;
        for (int i = t - 2; i <= t + 2; i++) s += want[i];
        sm[t] = s / 5;
    }
    double err = 0;
    for (int t = 0; t < 20; t++) err = fmax(err, fabs(y[t] - sm[t]));
    CHECKF(err < 1e-12, "smoother: moving average of 5 frames around the cut (err %g)", err);
    sisri_block_model_free(&m);
}

/* A block made of known atoms of the built-in dictionary: sisri_model_fit explains most of it. */
static void test_fit(void)
{
    const sisr_dict *b = sisri_dict_builtin();
    if (!b) return;
    size_t n = 600;
    clip_channel ch[3];
    memset(ch, 0, sizeof ch);
    for (int c = 0; c < 3; c++) { ch[c].kind = (unsigned char)(3 + c); ch[c].role = (unsigned char)(2 + c); ch[c].triple = 0; }
    clip_desc clip = {.lossless = 0, .eol = 0, .nchannels = 3, .ch = ch};
    model_params p;
    sisri_model_params_default(&p);
    p.rho = 4;
    p.inst_len = 32;
    model_segments seg = {NULL, 0, 150}; /* 600 frames -> 128 samples */
    block_model line;
    sisri_model_line(&p, &seg, n, 3, &line);
    /* the true model: a few atoms per channel on the line */
    sparse_atom at[4];
    memset(at, 0, sizeof at);
    for (int k = 0; k < 4; k++) { at[k].t = 5 + 30 * k; at[k].nb = 1; at[k].basis[0] = (uint8_t)(k * 4 % 15); at[k].w[0] = 20 + 5 * k; }
    double *ln = malloc(line.M * sizeof *ln), *x = malloc(n * 3 * sizeof *x), *col = malloc(n * sizeof *col);
    sisri_sparse_reconstruct(&b->d, at, 4, ln, line.M);
    sisri_resample_bspline(ln, line.M, 1, col, n, 1);
    for (size_t t = 0; t < n; t++)
        for (int c = 0; c < 3; c++) x[t * 3 + (size_t)c] = (c + 1) * col[t] + 10 * c;
    block_model m;
    int rc = sisri_model_fit(&p, &b->d, &clip, x, n, &seg, &m);
    double *y = malloc(n * sizeof *y), *w = malloc(sisri_model_work_size(&m, n) * sizeof *w);
    double e0 = 0, e1 = 0;
    for (int c = 0; c < 3 && rc == SISR_OK; c++) {
        sisri_model_reconstruct(&m, &b->d, c, n, y, w);
        double mean = 0;
        for (size_t t = 0; t < n; t++) mean += x[t * 3 + (size_t)c];
        mean /= (double)n;
        for (size_t t = 0; t < n; t++) {
            double v = x[t * 3 + (size_t)c] - mean;
            e0 += v * v;
            e1 += (v - y[t]) * (v - y[t]);
        }
    }
    CHECKF(rc == SISR_OK && e1 < 0.05 * e0, "fit: atoms of the dictionary explained (residual energy %.3g%%)", 100 * e1 / (e0 > 0 ? e0 : 1));
    sisri_block_model_free(&m);
    sisri_block_model_free(&line);
    free(ln); free(x); free(col); free(y); free(w);
}

int main(void)
{
    test_dict_image();
    test_builtin();
    test_bspline();
    test_syntax();
    test_smoother();
    test_fit();
    return check_done();
}
