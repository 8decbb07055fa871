/*
 * codec_sisr.c - sisr itself behind the benchmark's codec interface (bench.h), through the
 * public API only (include/sisr.h): the BVH text is compressed by sisr_compress_stream, the
 * .sisr bytes decompressed by sisr_decompress_stream, and the decoded BVH text parsed back
 * into values by the project's reader (parse.c), so decode time includes writing and reading
 * the text, as a user of unsisrz pays it.
 *
 *   sisr        --method auto        (the default: since sisr 0.7 the predictive coder in the
 *                                    playback coding; --no-playback: per block the smaller coder)
 *   sisr-model  --method sisr        (sparse model + residual on every rotation channel)
 *   predictive  --method predictive  (the error-bounded predictive coder alone)
 *   sisr-fk     --max-fk-error D     (the world-space bound, D in cm: SISR_P_MAX_FK_ERROR_CM)
 *   sisr-fk-rc  --max-fk-error D --no-playback (the same bound, sisr 0.6's range-coded blocks)
 *
 * Settings: --max-error e from 0.005 to 16 degrees (beyond the presets, so that the coarse
 * matched-error columns are reached), geometric, `points` of them (rounded to
 * 3 significant digits, the label "e=0.1" being the exact value used); the position bound
 * is sisr's automatic one (SISR_P_MAX_POS_ERROR 0: S * 0.1 * e * pi / 180, S the rest pose's
 * bounding-box diagonal).  The original file name is not stored (in_name NULL).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "bench.h"
#include "parse.h"
#include "sisr.h"

#define SISR_E_LO 0.005
#define SISR_E_HI 16.0

int bench_sisr_compress(const unsigned char *text, size_t len, int method, double max_error,
                        unsigned char **out, size_t *out_len)
{
    return bench_sisr_compress_fk(text, len, method, max_error, 0, out, out_len);
}

static int compress_with(const unsigned char *text, size_t len, int method, double max_error,
                         double max_fk_cm, double mean_error, int playback, unsigned char **out,
                         size_t *out_len);

int bench_sisr_compress_fk(const unsigned char *text, size_t len, int method, double max_error,
                           double max_fk_cm, unsigned char **out, size_t *out_len)
{
    return compress_with(text, len, method, max_error, max_fk_cm, 0, -1, out, out_len);
}

int bench_sisr_compress_mean(const unsigned char *text, size_t len, double mean_error,
                             unsigned char **out, size_t *out_len)
{
    return compress_with(text, len, SISR_METHOD_PREDICTIVE, 0, 0, mean_error, -1, out, out_len);
}

/* playback: SISR_P_PLAYBACK's value, -1 the library's default */
static int compress_with(const unsigned char *text, size_t len, int method, double max_error,
                         double max_fk_cm, double mean_error, int playback, unsigned char **out,
                         size_t *out_len)
{
    *out = NULL;
    *out_len = 0;
    if (!text || len == 0) return SISR_E_PARAM;
    sisr_cctx *cc = sisr_cctx_create();
    if (!cc) return SISR_E_NOMEM;
    int rc = sisr_cctx_set_param(cc, SISR_P_METHOD, method);
    if (rc == SISR_OK && max_fk_cm > 0) rc = sisr_cctx_set_param(cc, SISR_P_MAX_FK_ERROR_CM, max_fk_cm);
    if (rc == SISR_OK && mean_error > 0) rc = sisr_cctx_set_param(cc, SISR_P_MEAN_ERROR, mean_error);
    if (rc == SISR_OK && playback >= 0) rc = sisr_cctx_set_param(cc, SISR_P_PLAYBACK, playback);
    if (rc == SISR_OK && max_error > 0) rc = sisr_cctx_set_param(cc, SISR_P_MAX_ERROR, max_error);
    if (rc == SISR_OK) rc = sisr_cctx_set_param(cc, SISR_P_MAX_POS_ERROR, 0);
    if (rc == SISR_OK) rc = sisr_cctx_set_param(cc, SISR_P_INPUT_SIZE, (double)len);
    /* The encoder seeks back to patch the frame count when its output can seek: a tmpfile
     * does that as a file does (glibc's open_memstream does not keep the end in place). */
    FILE *in = NULL, *o = NULL;
    unsigned char *buf = NULL;
    size_t blen = 0;
    if (rc == SISR_OK) {
        in = fmemopen((void *)(uintptr_t)text, len, "rb");
        o = tmpfile();
        if (!in) rc = SISR_E_NOMEM;
        else if (!o) rc = SISR_E_IO;
    }
    if (rc == SISR_OK) rc = sisr_compress_stream(cc, in, NULL, o);
    if (in) fclose(in);
    if (rc == SISR_OK) {
        off_t end = fseeko(o, 0, SEEK_END) == 0 ? ftello(o) : -1;
        if (end < 0) rc = SISR_E_IO;
        else if (!(buf = malloc(end ? (size_t)end : 1))) rc = SISR_E_NOMEM;
        else if (fseeko(o, 0, SEEK_SET) != 0 || fread(buf, 1, (size_t)end, o) != (size_t)end)
            rc = SISR_E_IO;
        blen = end > 0 ? (size_t)end : 0;
    }
    if (o) fclose(o);
    sisr_cctx_free(cc);
    if (rc != SISR_OK) {
        free(buf);
        return rc;
    }
    *out = buf;
    *out_len = blen;
    return SISR_OK;
}

int bench_sisr_decompress(const unsigned char *in, size_t len, unsigned char **text,
                          size_t *text_len)
{
    *text = NULL;
    *text_len = 0;
    if (!in || len == 0) return SISR_E_TRUNCATED;
    sisr_dctx *dc = sisr_dctx_create();
    if (!dc) return SISR_E_NOMEM;
    FILE *f = fmemopen((void *)(uintptr_t)in, len, "rb");
    char *buf = NULL;
    size_t blen = 0;
    FILE *o = open_memstream(&buf, &blen);
    int rc = f && o ? sisr_decompress_stream(dc, f, o) : SISR_E_NOMEM;
    if (f) fclose(f);
    if (o && fclose(o) != 0 && rc == SISR_OK) rc = SISR_E_IO;
    sisr_dctx_free(dc);
    if (rc != SISR_OK) {
        free(buf);
        return rc;
    }
    *text = (unsigned char *)buf;
    *text_len = blen;
    return SISR_OK;
}

/* k = min(points, max) settings from lo to hi, geometric (one point: `one`), each rounded to
 * 3 significant digits and labelled prefix + number + suffix. */
static int geometric_settings(int points, bench_setting *out, int max, double lo, double hi,
                              double one, const char *prefix, const char *suffix)
{
    int k = points < max ? points : max;
    if (k <= 0) return 0;
    for (int i = 0; i < k; i++) {
        double v = k == 1 ? one : lo * pow(hi / lo, (double)i / (k - 1));
        char num[32];
        snprintf(num, sizeof num, "%.3g", v);
        out[i].param = strtod(num, NULL);
        snprintf(out[i].label, sizeof out[i].label, "%s%s%s", prefix, num, suffix);
    }
    return k;
}

/* e from SISR_E_LO to SISR_E_HI, geometric; one point: sisr's default 0.1. */
static int sisr_settings(int points, bench_setting *out, int max)
{
    return geometric_settings(points, out, max, SISR_E_LO, SISR_E_HI, 0.1, "e=", "");
}

/* sisr-fk: the world-space bound D from 0.01 to 10 cm, geometric (one point: 1 cm). */
#define SISR_FK_LO 0.01
#define SISR_FK_HI 10.0

static int fk_settings(int points, bench_setting *out, int max)
{
    return geometric_settings(points, out, max, SISR_FK_LO, SISR_FK_HI, 1.0, "fk=", "cm");
}

/* sisr-rd: the mean-error target from 0.01 to 5 deg, geometric (one point: 0.25 deg). */
#define SISR_RD_LO 0.01
#define SISR_RD_HI 5.0

static int rd_settings(int points, bench_setting *out, int max)
{
    return geometric_settings(points, out, max, SISR_RD_LO, SISR_RD_HI, 0.25, "mean=", "");
}

static int enc_rd(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                  size_t *out_len)
{
    (void)ctx;
    return bench_sisr_compress_mean(c->text, c->text_len, s->param, out, out_len);
}

static int enc_fk(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                  size_t *out_len)
{
    (void)ctx;
    return bench_sisr_compress_fk(c->text, c->text_len, SISR_METHOD_AUTO, 0, s->param, out, out_len);
}

static int enc_fk_range(const bench_clip *c, const bench_setting *s, void *ctx,
                        unsigned char **out, size_t *out_len)
{
    (void)ctx;
    return compress_with(c->text, c->text_len, SISR_METHOD_AUTO, 0, s->param, 0, 0, out, out_len);
}

static int encode_method(const bench_clip *c, const bench_setting *s, int method,
                         unsigned char **out, size_t *out_len)
{
    return bench_sisr_compress(c->text, c->text_len, method, s->param, out, out_len);
}

static int enc_auto(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                    size_t *out_len)
{
    (void)ctx;
    return encode_method(c, s, SISR_METHOD_AUTO, out, out_len);
}

static int enc_model(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                     size_t *out_len)
{
    (void)ctx;
    return encode_method(c, s, SISR_METHOD_SISR, out, out_len);
}

static int enc_pred(const bench_clip *c, const bench_setting *s, void *ctx, unsigned char **out,
                    size_t *out_len)
{
    (void)ctx;
    return encode_method(c, s, SISR_METHOD_PREDICTIVE, out, out_len);
}

static int sisr_decode(const bench_clip *c, const bench_setting *s, void *ctx,
                       const unsigned char *in, size_t len, double *v)
{
    (void)s;
    (void)ctx;
    unsigned char *text;
    size_t tlen;
    int rc = bench_sisr_decompress(in, len, &text, &tlen);
    if (rc != SISR_OK) return rc;
    rc = bench_parse_bvh_values(c, text, tlen, v);
    free(text);
    return rc;
}

const bench_codec bench_codec_sisr = {
    .name = "sisr",
    .about = "sisr --method auto (the default), --max-error 0.005..16 deg geometric, position "
             "bound automatic (S * 0.1 * e * pi / 180)",
    .lossless = 0,
    .settings = sisr_settings,
    .encode = enc_auto,
    .decode = sisr_decode,
};

const bench_codec bench_codec_sisr_fk = {
    .name = "sisr-fk",
    .about = "sisr --max-fk-error D (every joint and End Site within D of its world position; "
             "SPEC.md 10.1), D 0.01..10 cm geometric through the unit sisr guesses, the "
             "default coding (since sisr 0.7 the playback coding of SPEC.md 6.12)",
    .lossless = 0,
    .settings = fk_settings,
    .encode = enc_fk,
    .decode = sisr_decode,
};

const bench_codec bench_codec_sisr_fk_range = {
    .name = "sisr-fk-rc",
    .about = "sisr --max-fk-error D --no-playback (sisr-fk's bound in the adaptive range-coded "
             "blocks of sisr 0.6, --method auto)",
    .lossless = 0,
    .settings = fk_settings,
    .encode = enc_fk_range,
    .decode = sisr_decode,
};

const bench_codec bench_codec_sisr_model = {
    .name = "sisr-model",
    .about = "sisr --method sisr (sparse model + residual on every rotation channel, built-in "
             "dictionary), --max-error 0.005..16 deg, position bound automatic",
    .lossless = 0,
    .settings = sisr_settings,
    .encode = enc_model,
    .decode = sisr_decode,
};

const bench_codec bench_codec_predictive = {
    .name = "predictive",
    .about = "sisr --method predictive (the error-bounded predictive coder alone), "
             "--max-error 0.005..16 deg, position bound automatic",
    .lossless = 0,
    .settings = sisr_settings,
    .encode = enc_pred,
    .decode = sisr_decode,
};

const bench_codec bench_codec_sisr_rd = {
    .name = "sisr-rd",
    .about = "sisr --mean-error E (the transform coding, SPEC.md 6.10: the mean absolute "
             "rotation error E within 5 %, every value within 40 E), E 0.01..5 deg geometric",
    .lossless = 0,
    .settings = rd_settings,
    .encode = enc_rd,
    .decode = sisr_decode,
};
