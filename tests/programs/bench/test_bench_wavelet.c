/*
 * test_bench_wavelet.c - the wavelet baseline of the benchmark (programs/bench/codec_wavelet.c).
 *
 *   transform   every wavelet (CDF 9/7, (4,2), (4,4)) and 1..8 levels on random signals of
 *               every length 1..300: the inverse gives the input back (max error < 1e-9); a
 *               constant has zero details; a cubic has zero details away from the ends for
 *               the interpolating ones.
 *   bound       a round trip of corpus/bvh/walk.bvh and jump.bvh (wrapped headings) at steps
 *               0.01 .. 8: every rotation and position error is within the guaranteed bound
 *               step * max_t sum_k e_k |phi_k(t)| (e_k the largest quantisation error of
 *               coefficient k in steps, phi_k its synthesis function, computed here from
 *               impulse responses; 3.09 step for the default at 480 frames), for every
 *               wavelet and with per-level steps; empirically the max error is below 2 step
 *               and the mean error and the size decrease as the step does.
 *   bytes       the decoder needs only the bytes and the skeleton (not the clip's values);
 *               encoding is deterministic; short clips (0..3 frames); truncated, corrupt or
 *               mismatched input is rejected.
 *   settings    the sweep: `points` steps from 0.01 to 8 deg, geometric, then 16 .. 256 deg;
 *               capped by max.
 *   corpus      with SISR_CORPUS_DIR: the CMU clips at step 0.85 beat 61.9:1 vs float32 (the
 *               quick bior4.4 script of ../shared/BASELINES.md) at no more mean error than
 *               its 0.045 deg (85.7:1 at 0.042 / 1.10 deg mean / max on the 16 clips).
 *
 */
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

#include "bench.h"
#include "wavelet_baseline.h"

/* ------------------------------------------------------------------ helpers */

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static uint64_t rnd(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}
static double rnd_unit(void) { return (double)(rnd() >> 11) * (1.0 / 9007199254740992.0); }

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

static const char *kind_name(int kind)
{
    return kind == WL_CDF97 ? "CDF 9/7" : kind == WL_I42 ? "(4,2)" : "(4,4)";
}

/* Wrap-aware absolute difference in degrees. */
static double wrap_diff(double a, double b)
{
    double d = fmod(fabs(a - b), 360.0);
    return d > 180 ? 360 - d : d;
}

typedef struct {
    double rot_mean, rot_max, pos_max;
    double rot_ratio, pos_ratio; /* max error / guaranteed bound */
    size_t bytes;
    int rc;
} trip;

/* Guaranteed bound, in steps, of the error of any sample for n frames with the encoder's
 * current settings: max over t of sum_k e_k |phi_k(t)| * step_k / step. */
static double guaranteed_bound(size_t n)
{
    wl_layout ly;
    wl_layout_init(&ly, n, wl_cfg.levels);
    double bs[WL_MAX_LEVELS + 1];
    wl_band_steps(1.0, &ly, wl_cfg.beta8, bs);
    double rho = wl_cfg.rho64 / 64.0, r = wl_cfg.round;
    double ed = fmax(1 - r, fmax(r + rho, 1 - r - rho));
    double *acc = calloc(n ? n : 1, sizeof *acc), *x = xmalloc(n * sizeof *x),
           *tmp = xmalloc(n * sizeof *tmp);
    for (int b = 0; b <= ly.L; b++)
        for (size_t k = ly.off[b]; k < ly.off[b] + ly.len[b]; k++) {
            memset(x, 0, n * sizeof *x);
            x[k] = 1;
            wl_inverse(x, n, ly.L, wl_cfg.kind, tmp);
            double w = (b == 0 ? 0.5 : ed) * bs[b];
            for (size_t t = 0; t < n; t++) acc[t] += w * fabs(x[t]);
        }
    double g = 0;
    for (size_t t = 0; t < n; t++) g = fmax(g, acc[t]);
    free(acc);
    free(x);
    free(tmp);
    return g;
}

/* Encode and decode clip c at step `step` (decoding with a copy of the clip whose values are
 * gone: the decoder may use only the bytes and the skeleton). */
static trip round_trip(const bench_clip *c, double step, double bound)
{
    trip r;
    memset(&r, 0, sizeof r);
    bench_setting s;
    memset(&s, 0, sizeof s);
    s.param = step;
    unsigned char *bytes = NULL;
    size_t len = 0;
    r.rc = bench_codec_wavelet.encode(c, &s, NULL, &bytes, &len);
    if (r.rc) return r;
    r.bytes = len;
    bench_clip blind = *c;
    blind.v = NULL;
    double *v = xmalloc(c->n * (size_t)c->C * sizeof *v);
    r.rc = bench_codec_wavelet.decode(&blind, &s, NULL, bytes, len, v);
    free(bytes);
    if (r.rc) {
        free(v);
        return r;
    }
    unsigned char *isrot = wl_channel_is_rot(&c->h, c->C);
    double S = bench_skeleton_size(&c->h);
    double rstep = (float)step;
    double pstep = (float)(wl_cfg.pos_scale * step * (S > 0 ? S : 1.0) * 0.1 *
                           (3.14159265358979323846 / 180.0));
    double sum = 0;
    size_t cnt = 0;
    for (size_t t = 0; t < c->n; t++)
        for (int j = 0; j < c->C; j++) {
            size_t i = t * (size_t)c->C + (size_t)j;
            if (isrot[j]) {
                double d = wrap_diff(c->v[i], v[i]);
                sum += d;
                cnt++;
                r.rot_max = fmax(r.rot_max, d);
                r.rot_ratio = fmax(r.rot_ratio, d / (bound * rstep));
            } else {
                double d = fabs(c->v[i] - v[i]);
                r.pos_max = fmax(r.pos_max, d);
                r.pos_ratio = fmax(r.pos_ratio, d / (bound * pstep));
            }
        }
    r.rot_mean = cnt ? sum / (double)cnt : 0;
    free(isrot);
    free(v);
    return r;
}

static int load(bench_clip *c, const char *path)
{
    char err[512];
    return bench_clip_load(c, path, path, err, sizeof err);
}

/* ------------------------------------------------------------------ transform */

static void test_transform(void)
{
    const int kinds[3] = {WL_CDF97, WL_I42, WL_I44};
    double *x = xmalloc(300 * sizeof *x), *y = xmalloc(300 * sizeof *y),
           *tmp = xmalloc(300 * sizeof *tmp);
    for (int ki = 0; ki < 3; ki++) {
        int kind = kinds[ki];
        double worst = 0, worst_const = 0;
        int levels_ok = 1;
        for (int levels = 1; levels <= 8; levels++)
            for (size_t n = 1; n <= 300; n++) {
                /* a random walk plus white noise, values up to a few hundred */
                double w = 200 * (rnd_unit() - 0.5);
                for (size_t t = 0; t < n; t++) {
                    w += 5 * (rnd_unit() - 0.5);
                    x[t] = y[t] = w + 50 * (rnd_unit() - 0.5);
                }
                int L = wl_forward(y, n, levels, kind, tmp);
                if (L != wl_levels(n, levels) || (n >= 2 && L < 1) || (n == 1 && L != 0))
                    levels_ok = 0;
                wl_inverse(y, n, levels, kind, tmp);
                for (size_t t = 0; t < n; t++) worst = fmax(worst, fabs(x[t] - y[t]));
                /* a constant: every detail is zero */
                for (size_t t = 0; t < n; t++) y[t] = 37.25;
                wl_forward(y, n, levels, kind, tmp);
                for (size_t t = wl_approx_len(n, L); t < n; t++)
                    worst_const = fmax(worst_const, fabs(y[t]));
            }
        CHECKF(worst < 1e-9 && levels_ok,
               "%s: inverse(forward(x)) == x on random signals of lengths 1..300, 1..8 levels "
               "(max error %.3g)", kind_name(kind), worst);
        CHECKF(worst_const < 1e-9, "%s: a constant has zero details (max %.3g)",
               kind_name(kind), worst_const);
    }
    /* the cubic predict: details of a cubic vanish away from the ends (one level) */
    for (int kind = WL_I42; kind <= WL_I44; kind++) {
        size_t n = 64;
        for (size_t t = 0; t < n; t++) {
            double u = (double)t / 10;
            y[t] = 1 - 2 * u + 0.5 * u * u - 0.1 * u * u * u;
        }
        wl_forward(y, n, 1, kind, tmp);
        double worst = 0;
        for (size_t i = 2; i + 2 < n / 2; i++) worst = fmax(worst, fabs(y[n / 2 + i]));
        CHECKF(worst < 1e-9, "%s: interior details of a cubic are zero (max %.3g)",
               kind_name(kind), worst);
    }
    /* lengths of the bands add up and follow ceil/floor halving */
    wl_layout ly;
    wl_layout_init(&ly, 301, 6);
    size_t total = 0;
    for (int b = 0; b <= ly.L; b++) total += ly.len[b];
    CHECK(ly.L == 6 && ly.len[0] == 5 && ly.len[ly.L] == 150 && ly.off[ly.L] == 151 &&
              total == 301,
          "Mallat layout of 301 samples, 6 levels: a6 = 5, d1 = 150 at 151, lengths add up");
    free(x);
    free(y);
    free(tmp);
}

/* ------------------------------------------------------------------ round trips */

static void test_round_trip(const char *path, int sweep)
{
    bench_clip c;
    if (load(&c, path) != SISR_OK) {
        SKIP(path, "cannot load (run make corpus)");
        return;
    }
    /* the clip wraps: some rotation channel jumps by more than 180 degrees */
    unsigned char *isrot = wl_channel_is_rot(&c.h, c.C);
    int wraps = 0;
    for (size_t t = 1; t < c.n && !wraps; t++)
        for (int j = 0; j < c.C; j++)
            if (isrot[j] && fabs(c.v[t * (size_t)c.C + (size_t)j] -
                                 c.v[(t - 1) * (size_t)c.C + (size_t)j]) > 180)
                wraps = 1;
    free(isrot);
    CHECKF(wraps, "%s: has a 360-degree wrap (the unwrapping is exercised)", path);

    double G = guaranteed_bound(c.n);
    CHECKF(G > 0.5 && G < 4, "%s: guaranteed bound %.3f step for %zu frames (default wavelet)",
           path, G, c.n);
    const double steps[] = {0.01, 0.03, 0.1, 0.3, 1, 2, 4, 8};
    const int nsteps = sweep ? 8 : 3;
    trip prev;
    memset(&prev, 0, sizeof prev);
    int in_bound = 1, below2 = 1, mono_size = 1, mono_err = 1, ok = 1;
    double worst_ratio = 0, worst_emp = 0;
    for (int k = 0; k < nsteps; k++) {
        double step = sweep ? steps[k] : steps[2 * k + 2];
        trip r = round_trip(&c, step, G);
        if (r.rc) { ok = 0; break; }
        if (r.rot_ratio > 1 + 1e-9 || r.pos_ratio > 1 + 1e-9) in_bound = 0;
        if (r.rot_max >= 2 * (float)step) below2 = 0;
        worst_ratio = fmax(worst_ratio, fmax(r.rot_ratio, r.pos_ratio));
        worst_emp = fmax(worst_emp, r.rot_max / step);
        if (k > 0 && !(r.bytes < prev.bytes)) mono_size = 0;
        if (k > 0 && !(r.rot_mean > prev.rot_mean && r.rot_max > prev.rot_max)) mono_err = 0;
        if (sweep)
            printf("     step %-5g %7zu bytes  %6.1f:1 vs float32  rotation mean %.4f max %.4f "
                   "deg  position max %.4f\n",
                   step, r.bytes, 4.0 * (double)c.n * c.C / (double)r.bytes, r.rot_mean,
                   r.rot_max, r.pos_max);
        prev = r;
    }
    CHECKF(ok, "%s: encode and decode succeed at every step", path);
    CHECKF(in_bound,
           "%s: every rotation and position error within the guaranteed bound (worst %.3f of "
           "it)", path, worst_ratio);
    CHECKF(below2, "%s: max rotation error < 2 step at every step (worst %.3f step)", path,
           worst_emp);
    CHECKF(mono_size, "%s: the size decreases as the step grows", path);
    CHECKF(mono_err, "%s: the mean and max errors decrease with the step", path);
    bench_clip_free(&c);
}

/* Every wavelet and per-level steps, through the bytes (the decoder reads kind, levels, beta
 * and rho from them). */
static void test_variants(const char *path)
{
    bench_clip c;
    if (load(&c, path) != SISR_OK) {
        SKIP("variants", "cannot load corpus/bvh/walk.bvh (run make corpus)");
        return;
    }
    const wl_config saved = wl_cfg;
    const struct { int kind, levels, beta8, rho64; double round; } v[] = {
        {WL_CDF97, 6, 0, 10, 1.0 / 3}, {WL_I42, 6, 0, 10, 1.0 / 3}, {WL_I44, 4, 0, 0, 0.5},
        {WL_I44, 6, 4, 10, 1.0 / 3},   {WL_I44, 6, -4, 10, 1.0 / 3}, {WL_CDF97, 15, 8, 16, 0.25},
    };
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        wl_cfg.kind = v[k].kind;
        wl_cfg.levels = v[k].levels;
        wl_cfg.beta8 = v[k].beta8;
        wl_cfg.rho64 = v[k].rho64;
        wl_cfg.round = v[k].round;
        double G = guaranteed_bound(c.n);
        trip a = round_trip(&c, 0.05, G), b = round_trip(&c, 1.0, G);
        CHECKF(a.rc == 0 && b.rc == 0 && a.rot_ratio <= 1 + 1e-9 && b.rot_ratio <= 1 + 1e-9 &&
                   a.pos_ratio <= 1 + 1e-9 && b.pos_ratio <= 1 + 1e-9 && b.bytes < a.bytes,
               "%s, %d levels, beta %g, r %.2f, rho %g: round trip within the bound %.3f "
               "step (worst %.3f of it), smaller at step 1 than at 0.05",
               kind_name(v[k].kind), v[k].levels, v[k].beta8 / 8.0, v[k].round,
               v[k].rho64 / 64.0, G, fmax(fmax(a.rot_ratio, b.rot_ratio),
                                          fmax(a.pos_ratio, b.pos_ratio)));
    }
    wl_cfg = saved;
    bench_clip_free(&c);
}

/* ------------------------------------------------------------------ bytes */

static void test_bytes(const char *path)
{
    bench_clip c;
    if (load(&c, path) != SISR_OK) {
        SKIP("bytes", "cannot load corpus/bvh/walk.bvh (run make corpus)");
        return;
    }
    bench_setting s;
    memset(&s, 0, sizeof s);
    s.param = 0.5;
    unsigned char *a = NULL, *b = NULL;
    size_t la = 0, lb = 0;
    int ra = bench_codec_wavelet.encode(&c, &s, NULL, &a, &la);
    int rb = bench_codec_wavelet.encode(&c, &s, NULL, &b, &lb);
    CHECK(ra == 0 && rb == 0 && la == lb && la > 20 && !memcmp(a, b, la),
          "encoding is deterministic");
    double *v = xmalloc(c.n * (size_t)c.C * sizeof *v);

    /* truncations: a short header, then every cut of the coded stream */
    int all_rejected = 1, no_crash_ok = 1;
    for (size_t cut = 0; cut < la; cut += cut < 24 ? 1 : 97) {
        int rc = bench_codec_wavelet.decode(&c, &s, NULL, a, cut, v);
        if (cut < 14 && rc == SISR_OK) all_rejected = 0;
        if (cut >= la / 2 && cut < la - 8 && rc == SISR_OK) no_crash_ok = 0;
    }
    CHECK(all_rejected, "a truncated header is rejected");
    CHECK(no_crash_ok, "a stream cut in its second half is rejected as corrupt");
    unsigned char *m = xmalloc(la);
    memcpy(m, a, la);
    m[0] = 99;
    CHECK(bench_codec_wavelet.decode(&c, &s, NULL, m, la, v) == SISR_E_UNSUPPORTED,
          "an unknown version is rejected");
    memcpy(m, a, la);
    m[1] = (unsigned char)(3 | (6 << 4));
    CHECK(bench_codec_wavelet.decode(&c, &s, NULL, m, la, v) == SISR_E_UNSUPPORTED,
          "an unknown wavelet is rejected");
    bench_clip other = c;
    other.n = c.n - 1;
    CHECK(bench_codec_wavelet.decode(&other, &s, NULL, a, la, v) == SISR_E_CORRUPT,
          "bytes of another frame count are rejected");
    free(m);
    free(a);
    free(b);

    /* short clips: 0 to 3 frames */
    int short_ok = 1;
    for (size_t n = 0; n <= 3; n++) {
        bench_clip sc = c;
        sc.n = n;
        unsigned char *o = NULL;
        size_t lo = 0;
        int rc = bench_codec_wavelet.encode(&sc, &s, NULL, &o, &lo);
        if (!rc) rc = bench_codec_wavelet.decode(&sc, &s, NULL, o, lo, v);
        for (size_t i = 0; !rc && i < n * (size_t)c.C; i++)
            if (wrap_diff(v[i], c.v[i]) > 2 * s.param) rc = 1;
        if (rc) short_ok = 0;
        free(o);
    }
    CHECK(short_ok, "clips of 0, 1, 2 and 3 frames round-trip");

    /* a bad step */
    unsigned char *o = NULL;
    size_t lo = 0;
    s.param = 0;
    int r0 = bench_codec_wavelet.encode(&c, &s, NULL, &o, &lo);
    s.param = 1e-300;
    int r1 = bench_codec_wavelet.encode(&c, &s, NULL, &o, &lo);
    CHECK(r0 == SISR_E_PARAM && r1 == SISR_E_PARAM, "a zero or vanishing step is refused");
    free(v);
    bench_clip_free(&c);
}

/* ------------------------------------------------------------------ settings */

static void test_settings(void)
{
    bench_setting st[64];
    int n = bench_codec_wavelet.settings(8, st, 64);
    int ok = n == 13 && fabs(st[0].param - 0.01) < 1e-12 && fabs(st[7].param - 8) < 1e-12;
    for (int i = 1; ok && i < 8; i++) {
        double ratio = st[i].param / st[i - 1].param, want = pow(800.0, 1.0 / 7);
        if (!(st[i].param > st[i - 1].param) || fabs(ratio / want - 1) > 0.01) ok = 0;
    }
    for (int i = 8; ok && i < n; i++)
        if (st[i].param != 16 * pow(2, i - 8)) ok = 0;
    for (int i = 0; i < n; i++)
        if (strncmp(st[i].label, "step ", 5) != 0) ok = 0;
    CHECKF(ok, "settings(8): 8 steps 0.01 .. 8 deg, geometric, then 16, 32, .., 256 (%s .. %s)",
           st[0].label, st[n - 1].label);
    int n1 = bench_codec_wavelet.settings(1, st, 64);
    int ok1 = n1 == 6 && st[0].param == 1 && st[5].param == 256;
    CHECK(ok1 && bench_codec_wavelet.settings(100, st, 64) == 64 &&
              bench_codec_wavelet.settings(8, st, 9) == 9,
          "settings respects max; one point is step 1 (then the coarse ones)");
    CHECK(!strcmp(bench_codec_wavelet.name, "wavelet") && !bench_codec_wavelet.lossless &&
              !bench_codec_wavelet.prepare && bench_codec_wavelet.about[0],
          "codec identity: name \"wavelet\", lossy, no shared model");
}

/* ------------------------------------------------------------------ real clips */

static void test_corpus(void)
{
    const char *dir = getenv("SISR_CORPUS_DIR");
    if (!dir) {
        SKIP("wavelet on the CMU clips", "SISR_CORPUS_DIR not set");
        return;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/cmu_daz", dir);
    DIR *d = opendir(path);
    if (!d) {
        SKIP("wavelet on the CMU clips", "no cmu_daz folder in the corpus");
        return;
    }
    double raw = 0, bytes = 0, sum = 0, mx = 0;
    size_t cnt = 0;
    int clips = 0, ok = 1;
    struct dirent *de;
    while ((de = readdir(d)) != NULL) {
        size_t l = strlen(de->d_name);
        if (l < 5 || strcmp(de->d_name + l - 4, ".bvh")) continue;
        snprintf(path, sizeof path, "%s/cmu_daz/%s", dir, de->d_name);
        bench_clip c;
        if (load(&c, path) != SISR_OK) { ok = 0; continue; }
        trip r = round_trip(&c, 0.85, 1e300);
        if (r.rc) ok = 0;
        unsigned char *isrot = wl_channel_is_rot(&c.h, c.C);
        size_t nrot = 0;
        for (int j = 0; j < c.C; j++) nrot += isrot[j];
        free(isrot);
        raw += 4.0 * (double)c.n * c.C;
        bytes += (double)r.bytes;
        sum += r.rot_mean * (double)(nrot * c.n);
        cnt += nrot * c.n;
        mx = fmax(mx, r.rot_max);
        clips++;
        bench_clip_free(&c);
    }
    closedir(d);
    double ratio = bytes > 0 ? raw / bytes : 0, mean = cnt ? sum / (double)cnt : 0;
    CHECKF(ok && clips > 0 && ratio > 61.9 && mean <= 0.045 && mx < 1.5,
           "%d CMU clips at step 0.85: %.1f:1 vs float32 at %.4f / %.3f deg mean / max "
           "(BASELINES quick script: 61.9:1 at 0.045 / 1.02)", clips, ratio, mean, mx);
}

int main(void)
{
    test_transform();
    test_round_trip("corpus/bvh/walk.bvh", 1);
    test_round_trip("corpus/bvh/jump.bvh", 0);
    test_variants("corpus/bvh/walk.bvh");
    test_bytes("corpus/bvh/walk.bvh");
    test_settings();
    test_corpus();
    return check_done();
}
