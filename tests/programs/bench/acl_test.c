/*
 * acl_test.c - the ACL baseline of the benchmark (programs/bench/codec_acl.cpp) behind the
 * bench_codec interface.  Not a test_*.c: tests/run.sh builds those with the C compiler and
 * the project's libraries only, and this one needs codec_acl.o (C++, ACL's headers from
 * ../shared/third_party) and libstdc++; tests/cli/test_bench_acl.sh builds and runs it when
 * the headers are found (SKIP otherwise).
 *
 *   settings    acl and acl-nopre: labelled, precision increasing from 0.001 to 10.
 *   round trip  corpus/bvh/walk.bvh at precision 0.01 and 0.1, errors by the harness's
 *               metrics (bench_metrics): FK mean below the precision, FK max and the shell
 *               max within 1.5 and 1.1 times it (ACL bounds its own shell metric, in float,
 *               over joints and End Sites; a joint's position may miss by a little more: 1.31
 *               times at 0.01 on walk.bvh), rotations (geodesic) within 0.2 and 2 deg, and the
 *               Euler channels too (this clip stays in the principal triple the decoder
 *               chooses).
 *   bytes       fall as the precision loosens (0.001, 0.01, 0.1, 1).
 *   determinism two encodes give the same bytes.
 *   damage      empty, truncated, one byte changed (first, middle, last), a header's count
 *               changed, another clip's skeleton: errors, not crashes.
 *   pose time   bench_pose_timer has one for acl, and it gives a positive ns per pose.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "check.h"
#include "sisr.h"

static int load(bench_clip *c, const char *top, const char *name)
{
    char path[4096], err[512];
    snprintf(path, sizeof path, "%s/corpus/bvh/%s", top, name);
    int rc = bench_clip_load(c, path, name, err, sizeof err);
    if (rc) printf("%s\n", err);
    return rc;
}

static int encode(const bench_codec *cd, const bench_clip *c, double prec, unsigned char **out,
                  size_t *len)
{
    bench_setting s;
    memset(&s, 0, sizeof s);
    s.param = prec;
    snprintf(s.label, sizeof s.label, "prec=%g", prec);
    return cd->encode(c, &s, NULL, out, len);
}

static int decode(const bench_codec *cd, const bench_clip *c, const unsigned char *in, size_t len,
                  double *v)
{
    bench_setting s;
    memset(&s, 0, sizeof s);
    s.param = 1;
    return cd->decode(c, &s, NULL, in, len, v);
}

static void test_settings(const bench_codec *cd)
{
    bench_setting s[64];
    int n = cd->settings(8, s, 64);
    int ok = n == 8 && fabs(s[0].param - 0.001) < 1e-12 && fabs(s[n - 1].param - 10) < 1e-9;
    for (int i = 0; ok && i < n; i++)
        ok = s[i].label[0] && s[i].param > 0 && (i == 0 || s[i].param > s[i - 1].param);
    CHECKF(ok, "%s: 8 settings, precision 0.001 .. 10 increasing, labelled", cd->name);
    CHECKF(cd->settings(64, s, 64) == 64 && cd->settings(100, s, 64) == 64, "%s: at most max settings", cd->name);
    CHECKF(!cd->lossless && cd->encode && cd->decode && cd->about && strstr(cd->about, "ACL"),
           "%s: lossy, functions, about text", cd->name);
}

static void test_round_trip(const bench_codec *cd, const bench_clip *c, double prec)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    double *v = calloc(c->n * (size_t)c->C, sizeof *v);
    int rc = encode(cd, c, prec, &buf, &len);
    if (rc == SISR_OK) rc = decode(cd, c, buf, len, v);
    bench_errors e;
    if (rc == SISR_OK) rc = bench_metrics(&c->h, c->n, c->v, v, &e);
    if (CHECKF(rc == SISR_OK, "%s: walk.bvh at precision %g encodes, decodes and is measured (%s)",
               cd->name, prec, sisr_error_name(rc))) {
        CHECKF(e.fk_mean < prec && e.fk_max < 1.5 * prec && e.shell_max < 1.1 * prec,
               "%s: precision %g: FK mean %.3g, FK max %.3g, shell max %.3g (file units)", cd->name,
               prec, e.fk_mean, e.fk_max, e.shell_max);
        double g = prec * 20; /* 0.2 deg at 0.01 */
        CHECKF(e.geo_max < g && e.rot_max < g, "%s: precision %g: rotations within %g deg (geodesic %.3g, Euler %.3g)",
               cd->name, prec, g, e.geo_max, e.rot_max);
        CHECKF(e.pos_max < 1.5 * prec, "%s: precision %g: root position within %.3g (%.3g)", cd->name, prec, 1.5 * prec, e.pos_max);
    }
    free(buf);
    free(v);
}

static void test_bytes(const bench_codec *cd, const bench_clip *c)
{
    static const double P[] = {0.001, 0.01, 0.1, 1};
    size_t prev = 0;
    int ok = 1;
    char sizes[200] = "";
    for (size_t i = 0; i < sizeof P / sizeof P[0]; i++) {
        unsigned char *buf = NULL;
        size_t len = 0;
        if (encode(cd, c, P[i], &buf, &len) != SISR_OK) ok = 0;
        else if (i && len >= prev) ok = 0;
        size_t l = strlen(sizes);
        snprintf(sizes + l, sizeof sizes - l, "%s%zu", i ? " " : "", len);
        prev = len;
        free(buf);
    }
    CHECKF(ok, "%s: bytes fall as the precision loosens from 0.001 to 1 (%s)", cd->name, sizes);
}

static void test_determinism(const bench_codec *cd, const bench_clip *c)
{
    unsigned char *a = NULL, *b = NULL;
    size_t la = 0, lb = 0;
    int ok = encode(cd, c, 0.05, &a, &la) == SISR_OK && encode(cd, c, 0.05, &b, &lb) == SISR_OK &&
             la == lb && memcmp(a, b, la) == 0;
    CHECKF(ok, "%s: the same bytes from two encodes", cd->name);
    free(a);
    free(b);
}

static void test_damage(const bench_codec *cd, const bench_clip *c, const bench_clip *other)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    if (!CHECK(encode(cd, c, 0.05, &buf, &len) == SISR_OK && len > 64, "damage: an encoding")) return;
    double *v = calloc(c->n * (size_t)c->C, sizeof *v);
    unsigned char *d = malloc(len);
    CHECK(decode(cd, c, buf, 0, v) != SISR_OK && decode(cd, c, NULL, 0, v) != SISR_OK,
          "damage: an empty buffer is an error");
    CHECK(decode(cd, c, buf, len / 2, v) != SISR_OK && decode(cd, c, buf, 40, v) != SISR_OK &&
          decode(cd, c, buf, len - 1, v) != SISR_OK, "damage: truncated buffers are errors");
    size_t where[] = {0, 4, 20, len / 2, len - 1};
    int ok = 1;
    for (size_t k = 0; k < sizeof where / sizeof where[0]; k++) {
        memcpy(d, buf, len);
        d[where[k]] ^= 0x5A;
        if (decode(cd, c, d, len, v) == SISR_OK) {
            printf("byte %zu changed: decoded\n", where[k]);
            ok = 0;
        }
    }
    CHECK(ok, "damage: one byte changed (size, hash, header, data, last) is an error");
    unsigned char *big = malloc(len + 16);
    memcpy(big, buf, len);
    memset(big + len, 0, 16);
    CHECK(decode(cd, c, big, len + 16, v) != SISR_OK, "damage: trailing bytes are an error");
    free(big);
    double *w = calloc(other->n * (size_t)other->C, sizeof *w);
    CHECK(decode(cd, other, buf, len, w) != SISR_OK, "damage: another clip's skeleton is an error");
    CHECK(decode(cd, c, buf, len, v) == SISR_OK, "damage: the undamaged buffer still decodes");
    free(w);
    free(d);
    free(v);
    free(buf);
}

static void test_pose_time(const bench_codec *cd, const bench_clip *c)
{
    bench_pose_fn f = bench_pose_timer(cd);
    if (!CHECKF(f != NULL, "%s: has a pose timer", cd->name)) return;
    unsigned char *buf = NULL;
    size_t len = 0;
    double ns = -1;
    if (encode(cd, c, 0.1, &buf, &len) == SISR_OK) ns = f(c, NULL, NULL, buf, len);
    CHECKF(ns > 0 && ns < 1e8, "%s: decode time per pose %.0f ns (%d joints and end sites)", cd->name, ns, c->h.nnodes);
    CHECK(f(c, NULL, NULL, buf, len / 2) < 0, "pose timer: a truncated buffer is an error");
    free(buf);
}

int main(void)
{
    const char *top = getenv("SISR_TOP");
    if (!top) top = ".";
    bench_clip walk, run;
    if (!CHECK(load(&walk, top, "walk.bvh") == SISR_OK && load(&run, top, "walk30_allpos.bvh") == SISR_OK,
               "corpus/bvh/walk.bvh and walk30_allpos.bvh load (make corpus)"))
        return check_done();
    test_settings(&bench_codec_acl);
    test_settings(&bench_codec_acl_nopre);
    test_round_trip(&bench_codec_acl, &walk, 0.01);
    test_round_trip(&bench_codec_acl, &walk, 0.1);
    test_round_trip(&bench_codec_acl_nopre, &walk, 0.01);
    test_bytes(&bench_codec_acl, &walk);
    test_determinism(&bench_codec_acl, &walk);
    test_damage(&bench_codec_acl, &walk, &run);
    test_pose_time(&bench_codec_acl, &walk);
    bench_clip_free(&walk);
    bench_clip_free(&run);
    return check_done();
}
