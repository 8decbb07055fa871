/*
 * test_fk_bound.c - the world-space bound's allocation (lib/compress/fk_bound.h) and the
 * format's step ladder (lib/common/block.h): lever arms of a chain with known answers (path
 * lengths for the composition, distances from the axes in a pose, a twist's zero), the
 * model's bounds against its closed form, the scaled allocation inside the composition's set
 * and on the ladder, a long End Site tightening its ancestors only, the world positions and
 * the unit guess.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "block.h"
#include "bvh.h"
#include "check.h"
#include "fk_bound.h"
#include "sisr.h"

#define DEG (3.14159265358979323846 / 180.0)

/* A header and n frames read from BVH text. */
typedef struct {
    bvh_header h;
    double *v;
    size_t n;
} clip;

static int load(const char *text, clip *c)
{
    memset(c, 0, sizeof *c);
    FILE *f = tmpfile();
    if (!f || fputs(text, f) < 0) return -1;
    rewind(f);
    bvh_reader *r = sisri_bvh_reader_create(f, "t.bvh");
    int rc = r ? sisri_bvh_read_header(r, &c->h) : -1;
    if (rc == 0) {
        c->v = malloc(sizeof(double) * ((size_t)c->h.nchannels * 1000 + 1));
        long got = sisri_bvh_read_frames(r, c->v, 1000, NULL);
        rc = got < 0 ? -1 : 0;
        c->n = got > 0 ? (size_t)got : 0;
    }
    sisri_bvh_reader_free(r);
    fclose(f);
    return rc;
}

static void unload(clip *c)
{
    sisri_bvh_header_free(&c->h);
    free(c->v);
}

/* ROOT R (positions, then Z X Y) -> A (0,10,0) -> B (0,5,0) -> End (0,2,0), and a branch
 * R -> S (4,0,0) -> End (0,0,L) with L = side_end.  Points: R 0, A 1, B 2, End 3, S 4,
 * End 5.  Channels: R 0..5, A 6..8, B 9..11, S 12..14. */
static char *chain_text(double b_end, double side_end, const char *motion)
{
    static char buf[1 << 16];
    snprintf(buf, sizeof buf,
             "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n"
             " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
             " JOINT A\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
             "  JOINT B\n  {\n   OFFSET 0 5 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
             "   End Site\n   {\n    OFFSET 0 %g 0\n   }\n  }\n }\n"
             " JOINT S\n {\n  OFFSET 4 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
             "  End Site\n  {\n   OFFSET 0 0 %g\n  }\n }\n}\nMOTION\n%s",
             b_end, side_end, motion);
    return buf;
}

static const char REST[] = "Frames: 1\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";

/* 200 frames: every rotation channel a sum of two sines of its own periods (20 degrees), the
 * root moving too: every channel moves, with second differences far above the bounds. */
static char *moving_motion(void)
{
    static char buf[1 << 16];
    size_t o = (size_t)snprintf(buf, sizeof buf, "Frames: 200\nFrame Time: 0.01\n");
    for (int t = 0; t < 200; t++) {
        for (int c = 0; c < 15; c++) {
            double x = c < 3 ? 30.0 * sin(0.05 * t * (c + 1))
                             : 20.0 * sin(0.11 * t * (1 + 0.13 * c)) + 9.0 * sin(0.7 * t + c);
            o += (size_t)snprintf(buf + o, sizeof buf - o, "%s%.4f", c ? " " : "", x);
        }
        o += (size_t)snprintf(buf + o, sizeof buf - o, "\n");
    }
    return buf;
}

static double at(const double *m, int C, int p, int c) { return m[(size_t)p * (size_t)C + (size_t)c]; }

static void test_levers(void)
{
    clip c;
    if (!CHECK(load(chain_text(2, 3, REST), &c) == 0, "levers: chain parses")) return;
    fk_levers l;
    CHECK(sisri_fk_levers(&c.h, c.v, c.n, &l) == SISR_OK, "levers: computed");
    int C = l.nchannels;
    CHECKF(l.npoints == 6 && C == 15, "levers: 6 points, 15 channels (%d, %d)", l.npoints, C);
    /* the composition: path lengths from the channel's joint down to the point */
    CHECK(fabs(at(l.a, C, 3, 3) - 17 * DEG) < 1e-12, "levers: root rotation to the tip, 10+5+2");
    CHECK(fabs(at(l.a, C, 3, 6) - 7 * DEG) < 1e-12, "levers: A to the tip, 5+2");
    CHECK(fabs(at(l.a, C, 3, 9) - 2 * DEG) < 1e-12, "levers: B to its End Site, 2");
    CHECK(at(l.a, C, 2, 9) == 0, "levers: a joint's own rotation does not move it");
    CHECK(at(l.a, C, 3, 0) == 1 && at(l.a, C, 5, 2) == 1, "levers: root position channels, 1 everywhere");
    CHECK(at(l.a, C, 5, 6) == 0 && at(l.a, C, 3, 12) == 0, "levers: other branches, 0");
    CHECK(fabs(at(l.a, C, 5, 3) - 7 * DEG) < 1e-12, "levers: root to the side tip, 4+3");
    /* in the rest pose: distances from the axes (Z, X, Y at the root) */
    CHECK(fabs(at(l.j, C, 3, 3) - 17 * DEG) < 1e-9, "pose levers: Z axis, tip 17 away");
    CHECK(fabs(at(l.j, C, 3, 4) - 17 * DEG) < 1e-9, "pose levers: X axis, tip 17 away");
    CHECK(fabs(at(l.j, C, 3, 5)) < 1e-9, "pose levers: Y is the chain's own axis: a twist moves the tip by 0");
    CHECK(fabs(at(l.j, C, 5, 5) - 5 * DEG) < 1e-9, "pose levers: side tip (4,0,3) from the Y axis: 5");
    for (int p = 0; p < l.npoints; p++)
        for (int k = 0; k < C; k++)
            if (!(at(l.j, C, p, k) <= at(l.a, C, p, k) + 1e-12)) {
                CHECKF(0, "pose levers never exceed path lengths (point %d channel %d)", p, k);
                p = l.npoints;
                break;
            }
    sisri_fk_levers_free(&l);
    unload(&c);
}

/* One point, three channels of levers 3, 2, 1 with the same busy residuals: the model's
 * optimum has j_c b_c equal, sum (j_c b_c)^2 = D^2, so b_c = D / (sqrt(3) j_c). */
static void test_model_closed_form(void)
{
    double a[3] = {3, 2, 1}, j[3] = {3, 2, 1}, hist[3 * 160], cap[3] = {100, 100, 100}, b[3];
    memset(hist, 0, sizeof hist);
    for (int c = 0; c < 3; c++) hist[c * 160 + 150] = 1000; /* residuals ~ 2^17.6: high rate */
    fk_levers l = {1, 3, a, j};
    fk_rate rt = {3, hist};
    double D = 0.5;
    CHECK(sisri_fk_model_bounds(&l, &rt, D, cap, b) == SISR_OK, "model: solved");
    int ok = 1;
    for (int c = 0; c < 3; c++) ok &= fabs(b[c] / (D / (sqrt(3.0) * j[c])) - 1) < 0.01;
    CHECKF(ok, "model: b = D / (sqrt 3 j) (%.5g %.5g %.5g vs %.5g %.5g %.5g)", b[0], b[1], b[2],
           D / (sqrt(3.0) * 3), D / (sqrt(3.0) * 2), D / sqrt(3.0));
    /* a channel that does not move is free at any bound: it takes the finest */
    memset(hist + 320, 0, 160 * sizeof *hist);
    CHECK(sisri_fk_model_bounds(&l, &rt, D, cap, b) == SISR_OK && b[2] <= 1.0001e-6,
          "model: a still channel gets the finest bound (it costs nothing)");
    /* a cap holds */
    hist[320 + 150] = 1000;
    cap[2] = 0.01;
    CHECK(sisri_fk_model_bounds(&l, &rt, D, cap, b) == SISR_OK && b[2] <= 0.01, "model: the cap holds");
}

static void test_allocation(void)
{
    clip c;
    if (!CHECK(load(chain_text(2, 3, moving_motion()), &c) == 0, "allocation: chain parses")) return;
    fk_levers l;
    fk_rate rt;
    int C = c.h.nchannels;
    double cap[15], b[15];
    int k[15];
    for (int i = 0; i < C; i++) cap[i] = i < 3 ? 1.0 : 10.0;
    CHECK(sisri_fk_levers(&c.h, c.v, c.n, &l) == 0 && sisri_fk_rate(&c.h, c.v, c.n, &rt) == 0,
          "allocation: levers and rates");
    double D = 0.3;
    CHECK(sisri_fk_allocate(&l, &rt, D, cap, b, k) == SISR_OK, "allocation: done");
    double worst = 0;
    for (int p = 0; p < l.npoints; p++) {
        double s = 0;
        for (int i = 0; i < C; i++) s += at(l.a, C, p, i) * b[i];
        if (s > worst) worst = s;
    }
    CHECKF(worst <= D && worst >= D * 0.999 / 1.0905077326652577 * 0.99,
           "allocation: inside the composition's set, the worst point at the bound but for the "
           "ladder (%.6g of %.6g)", worst, D);
    int on = 1;
    for (int i = 0; i < C; i++) on &= b[i] == sisri_block_scale_factor(k[i]) && b[i] <= cap[i];
    CHECK(on, "allocation: every bound on the ladder 2^(k/8), within its cap");
    sisri_fk_rate_free(&rt);
    sisri_fk_levers_free(&l);

    /* the End Site below B made long (2 -> 40): B, A and the root tighten; S, on the other
     * branch, does not (it may loosen: its points share the root's tighter channels) */
    clip c2;
    if (!CHECK(load(chain_text(40, 3, moving_motion()), &c2) == 0, "long End Site: parses")) return;
    double b1[15], b2[15];
    fk_levers l1, l2;
    fk_rate r1, r2;
    sisri_fk_levers(&c.h, c.v, c.n, &l1);
    sisri_fk_rate(&c.h, c.v, c.n, &r1);
    sisri_fk_levers(&c2.h, c2.v, c2.n, &l2);
    sisri_fk_rate(&c2.h, c2.v, c2.n, &r2);
    sisri_fk_model_bounds(&l1, &r1, D, cap, b1);
    sisri_fk_model_bounds(&l2, &r2, D, cap, b2);
    int anc = 1, other = 1, tighter = 0;
    for (int i = 0; i < 12; i++) {
        anc &= b2[i] <= b1[i] * 1.001;
        tighter += b2[i] < b1[i] * 0.9;
    }
    for (int i = 12; i < 15; i++) other &= b2[i] >= b1[i] * 0.999;
    CHECK(anc, "long End Site: no ancestor channel loosens");
    CHECKF(tighter >= 3, "long End Site: its ancestors tighten (%d of 12 channels by 10%% or more)", tighter);
    CHECKF(other, "long End Site: the other branch is not tightened (S: %.4g %.4g %.4g -> %.4g %.4g %.4g)",
           b1[12], b1[13], b1[14], b2[12], b2[13], b2[14]);
    sisri_fk_rate_free(&r1);
    sisri_fk_rate_free(&r2);
    sisri_fk_levers_free(&l1);
    sisri_fk_levers_free(&l2);
    unload(&c2);
    unload(&c);
}

static void test_ladder(void)
{
    int ok = 1, k;
    for (int q = -200; q <= 200; q++) {
        double f = sisri_block_scale_factor(q), g = sisri_block_scale_factor(q + 1);
        ok &= f > 0 && g > f && fabs(f / exp2(q / 8.0) - 1) < 1e-15;
        if (q % 8 == 0) ok &= f == ldexp(1.0, q / 8);
    }
    CHECK(ok, "ladder: F(q) = 2^(q/8), increasing, exact at whole octaves");
    int below = 1;
    for (int i = 0; i < 1000; i++) {
        double v = exp((i - 500) * 0.037);
        double b = sisri_fk_ladder_below(v, &k);
        below &= b <= v && sisri_block_scale_factor(k + 1) > v && b == sisri_block_scale_factor(k);
    }
    CHECK(below, "ladder: the largest step at or below a value");
    clip_channel ch;
    CHECK(sisri_fk_class(&ch, 3, -8, 16) == SISR_OK && ch.bound == 0.5 &&
              ch.step == 2 * (0.5 - 0.001) && ch.max_step == 2 * (4 - 0.001),
          "class: bound, step and largest step from decimals and ladder indices");
    CHECK(sisri_fk_class(&ch, 3, 9, 8) == SISR_E_CORRUPT, "class: k > m is corrupt");
    CHECK(sisri_fk_class(&ch, 3, -80, 0) == SISR_E_CORRUPT, "class: a bound under the text's last decimal is corrupt");
    CHECK(sisri_fk_class(&ch, 10, 0, 0) == SISR_E_CORRUPT, "class: 10 decimals are corrupt");
    clip_channel base[2], out[2];
    sisri_fk_class(&base[0], 4, -16, 8);
    sisri_fk_class(&base[1], 4, -16, -12);
    clip_desc d = {.lossless = 0, .eol = 0, .nchannels = 2, .ch = base, .block_scale = 1, .scale_q = 0};
    sisri_block_scale_channels(&d, 8, out);
    CHECK(out[0].step == base[0].step * 2 && out[1].step == base[1].max_step,
          "block scale: steps times F(q), up to the class's largest step");
    CHECK(fabs(out[0].bound - (out[0].step / 2 + 1e-4)) < 1e-15, "block scale: the bound follows the step");
}

static void test_positions_and_units(void)
{
    clip c;
    if (!CHECK(load(chain_text(2, 3, "Frames: 1\nFrame Time: 0.01\n1 2 3 90 0 0 0 0 0 0 0 0 0 0 0\n"), &c) == 0,
               "positions: parses"))
        return;
    double pos[18], rot[54];
    sisri_fk_positions(&c.h, c.v, pos, rot);
    /* the root at (1,2,3) turned 90 degrees about Z: (0,17,0) goes to (-17,0,0) */
    CHECKF(fabs(pos[9] - (1 - 17)) < 1e-9 && fabs(pos[10] - 2) < 1e-9 && fabs(pos[11] - 3) < 1e-9,
           "positions: the tip at (%.6g, %.6g, %.6g)", pos[9], pos[10], pos[11]);
    double dec[15];
    memcpy(dec, c.v, sizeof dec);
    dec[6] += 1.0; /* A's Z rotation off by one degree: the tip moves 2 sin(0.5 deg) 7 */
    size_t wf;
    int wn;
    double e = sisri_fk_max_error(&c.h, c.v, dec, 1, &wf, &wn);
    CHECKF(fabs(e - 2 * sin(0.5 * DEG) * 7) < 1e-9 && wn == 3, "max error: %.9g at node %d", e, wn);
    CHECKF(sisr_skeleton_cm_per_unit(&c.h) > 5 && sisr_skeleton_cm_per_unit(&c.h) < 20,
           "units: a 20-unit figure is not a person in cm, m, mm or in (%.4g cm per unit)",
           sisr_skeleton_cm_per_unit(&c.h));
    unload(&c);
}

int main(void)
{
    test_levers();
    test_model_closed_form();
    test_allocation();
    test_ladder();
    test_positions_and_units();
    return check_done();
}
