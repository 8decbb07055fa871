/*
 * gen_clips.c - synthetic BVH clips for corpus/bvh (standalone: no libsisr, deterministic).
 *
 *   gen_clips [DIR]             writes DIR/walk.bvh run.bvh jump.bvh walk30_allpos.bvh
 *                               (DIR defaults to corpus/bvh; `make corpus` runs this)
 *   gen_clips --long N OUT.bvh  writes a walk of N frames at 120 fps (memory tests)
 *
 * Skeleton: a 24-joint humanoid (Y up, Z forward, centimetres), root Hips with
 * `Xposition Yposition Zposition Zrotation Xrotation Yrotation`, every other joint
 * `Zrotation Xrotation Yrotation`, End Sites on the head, hands and toes.  walk30_allpos puts
 * 6 channels (position + ZXY rotation) on every joint, as the Bandai-Namco dataset does.
 *
 * Motion: a periodic gait (hips, knees, ankles, spine, shoulders, elbows) with a root that
 * moves forward, bobs and sways, plus small Gaussian noise from a fixed-seed generator.  The
 * walk and the run go round in circles and the jump spins 180 degrees per jump, so the root's
 * Y rotation turns through more than 360 degrees; angles are written wrapped into [-180, 180),
 * so the files jump by 360 degrees as real clips do.  Values are printed with 4 decimals, as in
 * the CMU (cgspeed) files.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NJ 24
#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

enum {
    HIPS, SPINE, SPINE1, SPINE2, SPINE3, NECK, NECK1, HEAD,
    LSHOULDER, LARM, LFOREARM, LHAND,
    RSHOULDER, RARM, RFOREARM, RHAND,
    LUPLEG, LLEG, LFOOT, LTOE,
    RUPLEG, RLEG, RFOOT, RTOE
};

typedef struct {
    const char *name;
    int parent;
    double offset[3];
    int has_end;
    double end[3];
} joint_def;

/* Depth-first file order: every joint's children follow it, in table order. */
static const joint_def skel[NJ] = {
    {"Hips", -1, {0, 0, 0}, 0, {0, 0, 0}},
    {"Spine", HIPS, {0, 9.5, -0.8}, 0, {0, 0, 0}},
    {"Spine1", SPINE, {0, 10.2, 0.4}, 0, {0, 0, 0}},
    {"Spine2", SPINE1, {0, 10.1, 0.6}, 0, {0, 0, 0}},
    {"Spine3", SPINE2, {0, 9.8, 0.3}, 0, {0, 0, 0}},
    {"Neck", SPINE3, {0, 11.6, -0.5}, 0, {0, 0, 0}},
    {"Neck1", NECK, {0, 4.9, 0.7}, 0, {0, 0, 0}},
    {"Head", NECK1, {0, 7.8, 1.1}, 1, {0, 16.4, 0.9}},
    {"LeftShoulder", SPINE3, {3.9, 8.2, -0.6}, 0, {0, 0, 0}},
    {"LeftArm", LSHOULDER, {14.3, 0, 0}, 0, {0, 0, 0}},
    {"LeftForeArm", LARM, {27.6, 0, 0}, 0, {0, 0, 0}},
    {"LeftHand", LFOREARM, {24.9, 0, 0}, 1, {17.8, 0, 0}},
    {"RightShoulder", SPINE3, {-3.9, 8.2, -0.6}, 0, {0, 0, 0}},
    {"RightArm", RSHOULDER, {-14.3, 0, 0}, 0, {0, 0, 0}},
    {"RightForeArm", RARM, {-27.6, 0, 0}, 0, {0, 0, 0}},
    {"RightHand", RFOREARM, {-24.9, 0, 0}, 1, {-17.8, 0, 0}},
    {"LeftUpLeg", HIPS, {8.9, -5.1, 0.2}, 0, {0, 0, 0}},
    {"LeftLeg", LUPLEG, {0, -43.4, 0.3}, 0, {0, 0, 0}},
    {"LeftFoot", LLEG, {0, -42.1, -0.9}, 0, {0, 0, 0}},
    {"LeftToeBase", LFOOT, {0, -7.6, 13.8}, 1, {0, -0.4, 6.2}},
    {"RightUpLeg", HIPS, {-8.9, -5.1, 0.2}, 0, {0, 0, 0}},
    {"RightLeg", RUPLEG, {0, -43.4, 0.3}, 0, {0, 0, 0}},
    {"RightFoot", RLEG, {0, -42.1, -0.9}, 0, {0, 0, 0}},
    {"RightToeBase", RFOOT, {0, -7.6, 13.8}, 1, {0, -0.4, 6.2}},
};

typedef enum { WALK, RUN, JUMP } motion_kind;

typedef struct {
    motion_kind kind;
    double fps;
    const char *frame_time; /* verbatim Frame Time text */
    long frames;
    int all_pos;            /* 6 channels on every joint */
    uint64_t seed;
    double turn_deg;        /* heading change over the clip (walk/run); per jump (jump) */
} clip_spec;

typedef struct {
    double pos[3];          /* root position */
    double rot[NJ][3];      /* Z, X, Y rotation per joint, degrees (channel order) */
} pose;

/* ---------------------------------------------------------------- deterministic noise */

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double rng_uniform(uint64_t *s) /* (0, 1) */
{
    return ((double)(rng_next(s) >> 11) + 0.5) / 9007199254740992.0;
}

static double rng_gauss(uint64_t *s)
{
    double u = rng_uniform(s), v = rng_uniform(s);
    return sqrt(-2.0 * log(u)) * cos(2.0 * PI * v);
}

/* ---------------------------------------------------------------- rotations */

typedef double mat3[3][3];

static void mat_axis(mat3 m, int axis, double deg)
{
    double c = cos(deg * DEG), s = sin(deg * DEG);
    memset(m, 0, sizeof(mat3));
    int a = (axis + 1) % 3, b = (axis + 2) % 3;
    m[axis][axis] = 1;
    m[a][a] = c;
    m[a][b] = -s;
    m[b][a] = s;
    m[b][b] = c;
}

static void mat_mul(mat3 out, mat3 x, mat3 y)
{
    mat3 t;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[i][j] = x[i][0] * y[0][j] + x[i][1] * y[1][j] + x[i][2] * y[2][j];
    memcpy(out, t, sizeof t);
}

/* Body orientation heading (about Y), then pitch (about X), then roll (about Z), expressed
 * as the BVH channel triple Z, X, Y with R = Rz * Rx * Ry. */
static void body_to_zxy(double heading, double pitch, double roll, double zxy[3])
{
    mat3 ry, rx, rz, m;
    mat_axis(ry, 1, heading);
    mat_axis(rx, 0, pitch);
    mat_axis(rz, 2, roll);
    mat_mul(m, ry, rx);
    mat_mul(m, m, rz);
    /* Rz(a) Rx(b) Ry(c): m[2][1] = sin b, m[2][0] = -cos b sin c, m[2][2] = cos b cos c,
     * m[0][1] = -sin a cos b, m[1][1] = cos a cos b. */
    double sb = m[2][1] > 1 ? 1 : (m[2][1] < -1 ? -1 : m[2][1]);
    zxy[0] = atan2(-m[0][1], m[1][1]) / DEG;
    zxy[1] = asin(sb) / DEG;
    zxy[2] = atan2(-m[2][0], m[2][2]) / DEG;
}

/* Into [-180, 180) after rounding to the 4 printed decimals. */
static double wrap_deg(double d)
{
    d = fmod(d, 360.0);
    if (d < -180.0)
        d += 360.0;
    if (d >= 180.0)
        d -= 360.0;
    if (floor(d * 1e4 + 0.5) >= 180.0 * 1e4)
        d -= 360.0;
    return d;
}

/* ---------------------------------------------------------------- gait */

static double clamp01(double x)
{
    return x < 0 ? 0 : (x > 1 ? 1 : x);
}

static double smoothstep(double x)
{
    x = clamp01(x);
    return x * x * (3 - 2 * x);
}

typedef struct {
    double cycle_hz, speed, hip_amp, hip_bias, knee_swing, knee_stance, ankle_amp;
    double arm_swing, elbow_bias, elbow_amp, lean, bob, height, sway;
} gait_params;

static const gait_params walk_gait = {0.9, 130, 22, 6, 52, 12, 12, 18, 14, 8, 3, 1.6, 95.2, 2.2};
static const gait_params run_gait = {1.45, 340, 36, 10, 95, 30, 18, 34, 78, 14, 10, 4.0, 92.5, 1.5};

static void legs(pose *p, double ph, const gait_params *g, int upleg)
{
    double s = sin(ph);
    double swing = pow(0.5 + 0.5 * sin(ph + 0.8), 4);           /* knee lift in swing */
    double load = pow(fmax(0.0, sin(2 * ph - 0.4)), 2) * (cos(ph) < 0); /* loading response */
    double side = upleg == LUPLEG ? 1 : -1;
    p->rot[upleg][0] = side * (2.5 + 2.0 * sin(ph + 1.1));      /* Z: abduction */
    p->rot[upleg][1] = -(g->hip_bias + g->hip_amp * s);         /* X: flexion (forward < 0) */
    p->rot[upleg][2] = side * 3.0 * sin(ph);                    /* Y: internal rotation */
    p->rot[upleg + 1][0] = side * 0.8 * s;
    p->rot[upleg + 1][1] = 4.0 + g->knee_swing * swing + g->knee_stance * load; /* knee */
    p->rot[upleg + 1][2] = side * 1.5 * sin(ph + 0.3);
    p->rot[upleg + 2][0] = side * 1.2 * sin(ph - 0.7);
    p->rot[upleg + 2][1] = -g->ankle_amp * sin(ph - 0.5) - 3.0;  /* ankle */
    p->rot[upleg + 2][2] = side * 2.0 * cos(ph);
    p->rot[upleg + 3][1] = 14.0 * pow(fmax(0.0, sin(ph - 2.2)), 3); /* toe break */
}

static void arms(pose *p, double ph, double swing, double elbow_bias, double elbow_amp,
                 double raise, int shoulder)
{
    double side = shoulder == LSHOULDER ? 1 : -1;
    p->rot[shoulder][0] = side * (2.0 + 1.5 * sin(2 * ph) + 0.3 * raise);
    p->rot[shoulder][2] = side * 1.2 * sin(ph);
    /* arm down from the T-pose, swinging opposite to the leg of its side */
    p->rot[shoulder + 1][0] = side * (-78.0 + 4.0 * cos(ph) + raise);
    p->rot[shoulder + 1][1] = 4.0 + 3.0 * sin(ph + 0.5);
    p->rot[shoulder + 1][2] = side * swing * sin(ph + PI);
    p->rot[shoulder + 2][2] = side * (elbow_bias + elbow_amp * (0.5 + 0.5 * sin(ph + PI + 0.6)));
    p->rot[shoulder + 2][1] = 6.0 * sin(ph);
    p->rot[shoulder + 3][0] = side * (5.0 + 3.0 * sin(ph + 1.0));
    p->rot[shoulder + 3][1] = 8.0 * sin(ph + 0.4);
}

static void spine(pose *p, double ph, double lean, double twist)
{
    for (int j = SPINE; j <= SPINE3; j++) {
        p->rot[j][0] = 0.8 * sin(ph);
        p->rot[j][1] = lean * 0.25 + 0.6 * sin(2 * ph);
        p->rot[j][2] = -twist * 0.25 * sin(ph);
    }
    p->rot[NECK][1] = -lean * 0.5 + 1.0 * sin(2 * ph + 0.5);
    p->rot[NECK][2] = twist * 0.3 * sin(ph);
    p->rot[NECK1][1] = -0.8 * sin(2 * ph + 0.5);
    p->rot[HEAD][0] = 0.6 * sin(ph + 0.3);
    p->rot[HEAD][1] = -lean * 0.3 - 1.5 * sin(2 * ph + 0.9);
    p->rot[HEAD][2] = 2.0 * sin(0.13 * ph);
}

static void gait_pose(pose *p, double t, const clip_spec *c, const gait_params *g)
{
    double duration = (double)(c->frames > 1 ? c->frames : 1) / c->fps;
    double omega = c->turn_deg / duration * DEG; /* rad/s */
    double ph = 2 * PI * g->cycle_hz * t;
    double h = omega * t;                         /* heading, rad */
    double r = omega != 0 ? g->speed / omega : 0;
    double fwd_x = sin(h), fwd_z = cos(h);

    memset(p, 0, sizeof *p);
    if (omega != 0) {
        p->pos[0] = r * (1 - cos(h));
        p->pos[2] = r * sin(h);
    } else {
        p->pos[2] = g->speed * t;
    }
    /* speed modulation along the heading, lateral sway across it */
    double surge = -1.2 * sin(2 * ph), sway = g->sway * sin(ph);
    p->pos[0] += surge * fwd_x + sway * fwd_z;
    p->pos[2] += surge * fwd_z - sway * fwd_x;
    p->pos[1] = g->height + g->bob * cos(2 * ph);

    body_to_zxy(h / DEG + 4.0 * sin(ph), g->lean + 1.0 * sin(2 * ph), 2.0 * sin(ph),
                p->rot[HIPS]);
    legs(p, ph, g, LUPLEG);
    legs(p, ph + PI, g, RUPLEG);
    spine(p, ph, g->lean, 8.0);
    arms(p, ph + PI, g->arm_swing, g->elbow_bias, g->elbow_amp, 0, LSHOULDER);
    arms(p, ph, g->arm_swing, g->elbow_bias, g->elbow_amp, 0, RSHOULDER);
}

/* Repeated standing jumps, each 1.25 s: crouch, take-off, flight with a half turn, landing. */
static void jump_pose(pose *p, double t, const clip_spec *c)
{
    const double period = 1.25;
    double k = floor(t / period), u = t / period - k; /* jump number, phase in [0, 1) */
    double crouch = 0, flight = 0, height = 0;
    if (u < 0.30) {
        crouch = smoothstep(u / 0.30);                      /* going down */
    } else if (u < 0.38) {
        crouch = 1 - smoothstep((u - 0.30) / 0.08);         /* extension */
    } else if (u < 0.70) {
        double v = (u - 0.38) / 0.32;                       /* flight, 0.4 s */
        flight = 1;
        height = 4 * v * (1 - v);
    } else if (u < 0.82) {
        crouch = 0.8 * smoothstep((u - 0.70) / 0.12);       /* landing */
    } else {
        crouch = 0.8 * (1 - smoothstep((u - 0.82) / 0.18));
    }
    double spin = c->turn_deg * (k + smoothstep((u - 0.38) / 0.32)); /* degrees */
    double ph = 2 * PI * u;

    memset(p, 0, sizeof *p);
    double travel = 30.0 * (k + smoothstep((u - 0.38) / 0.32));
    p->pos[0] = 12.0 * sin(0.7 * t) + 0.4 * travel;
    p->pos[2] = travel;
    p->pos[1] = 96.0 - 24.0 * crouch + 38.0 * height;
    body_to_zxy(spin, 4.0 + 25.0 * crouch - 6.0 * flight * height, 1.5 * sin(ph), p->rot[HIPS]);

    for (int side = 0; side < 2; side++) {
        int up = side ? RUPLEG : LUPLEG;
        double sg = side ? -1 : 1;
        double tuck = flight * height;
        p->rot[up][0] = sg * (3.0 + 2.0 * crouch);
        p->rot[up][1] = -(55.0 * crouch + 35.0 * tuck);
        p->rot[up][2] = sg * (4.0 * crouch);
        p->rot[up + 1][1] = 4.0 + 95.0 * crouch + 60.0 * tuck;
        p->rot[up + 2][1] = -30.0 * crouch + 25.0 * flight * (1 - height) - 12.0 * tuck;
        p->rot[up + 2][2] = sg * 1.5 * sin(ph);
        p->rot[up + 3][1] = 10.0 * flight;
    }
    spine(p, ph, 18.0 * crouch, 3.0);
    /* arms swing back in the crouch and up at take-off */
    double raise = 60.0 * flight * (1 - 0.5 * height) - 15.0 * crouch;
    arms(p, 0.3 * ph, 6.0, 20 + 30 * crouch, 10, raise, LSHOULDER);
    arms(p, 0.3 * ph + PI, 6.0, 20 + 30 * crouch, 10, raise, RSHOULDER);
    p->rot[LARM][2] += -40.0 * crouch + 50.0 * flight;
    p->rot[RARM][2] -= -40.0 * crouch + 50.0 * flight;
}

/* ---------------------------------------------------------------- writing */

static void write_joint(FILE *f, int j, int depth, int all_pos)
{
    char ind[NJ + 2];
    memset(ind, '\t', (size_t)depth);
    ind[depth] = '\0';
    const joint_def *d = &skel[j];
    if (d->parent < 0)
        fprintf(f, "ROOT %s\n{\n", d->name);
    else
        fprintf(f, "%sJOINT %s\n%s{\n", ind, d->name, ind);
    fprintf(f, "%s\tOFFSET %.4f %.4f %.4f\n", ind, d->offset[0], d->offset[1], d->offset[2]);
    if (d->parent < 0 || all_pos)
        fprintf(f, "%s\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n",
                ind);
    else
        fprintf(f, "%s\tCHANNELS 3 Zrotation Xrotation Yrotation\n", ind);
    for (int k = j + 1; k < NJ; k++)
        if (skel[k].parent == j)
            write_joint(f, k, depth + 1, all_pos);
    if (d->has_end)
        fprintf(f, "%s\tEnd Site\n%s\t{\n%s\t\tOFFSET %.4f %.4f %.4f\n%s\t}\n", ind, ind, ind,
                d->end[0], d->end[1], d->end[2], ind);
    fprintf(f, "%s}\n", ind);
}

static void put_value(FILE *f, double v, int *first)
{
    if (fabs(v) < 0.00005)
        v = 0.0; /* no "-0.0000" */
    fprintf(f, *first ? "%.4f" : " %.4f", v);
    *first = 0;
}

static int write_clip(const char *path, const clip_spec *c)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        fprintf(stderr, "gen_clips: %s: %s\n", path, strerror(errno));
        return -1;
    }
    fputs("HIERARCHY\n", f);
    write_joint(f, HIPS, 0, c->all_pos);
    fprintf(f, "MOTION\nFrames: %ld\nFrame Time: %s\n", c->frames, c->frame_time);

    uint64_t rng = c->seed;
    const double rot_noise = 0.04, pos_noise = 0.03;
    for (long i = 0; i < c->frames; i++) {
        double t = (double)i / c->fps;
        pose p;
        if (c->kind == JUMP)
            jump_pose(&p, t, c);
        else
            gait_pose(&p, t, c, c->kind == RUN ? &run_gait : &walk_gait);
        int first = 1;
        for (int j = 0; j < NJ; j++) {
            if (j == HIPS) {
                for (int a = 0; a < 3; a++)
                    put_value(f, p.pos[a] + pos_noise * rng_gauss(&rng), &first);
            } else if (c->all_pos) {
                for (int a = 0; a < 3; a++)
                    put_value(f, skel[j].offset[a], &first);
            }
            for (int a = 0; a < 3; a++)
                put_value(f, wrap_deg(p.rot[j][a] + rot_noise * rng_gauss(&rng)), &first);
        }
        fputc('\n', f);
    }
    if (ferror(f) | fclose(f)) {
        fprintf(stderr, "gen_clips: %s: write error\n", path);
        return -1;
    }
    return 0;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: gen_clips [DIR]             (default DIR: corpus/bvh)\n"
                 "       gen_clips --long N OUT.bvh  (a walk of N frames at 120 fps)\n");
}

int main(int argc, char **argv)
{
    if (argc > 1 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "--long") == 0) {
        char *end;
        long n = argc == 4 ? strtol(argv[2], &end, 10) : -1;
        if (argc != 4 || *end != '\0' || n < 0) {
            usage(stderr);
            return 2;
        }
        /* one full turn every 20 s, as in a long walk round a field */
        clip_spec c = {WALK, 120, "0.0083333", n, 0, 42, 360.0 * (double)n / (120.0 * 20.0)};
        return write_clip(argv[3], &c) == 0 ? 0 : 1;
    }
    if (argc > 2) {
        usage(stderr);
        return 2;
    }
    const char *dir = argc == 2 ? argv[1] : "corpus/bvh";
    static const struct {
        const char *file;
        clip_spec spec;
    } clips[] = {
        {"walk.bvh", {WALK, 120, "0.0083333", 480, 0, 1, 420}},
        {"run.bvh", {RUN, 120, "0.0083333", 420, 0, 2, 450}},
        {"jump.bvh", {JUMP, 120, "0.0083333", 480, 0, 3, 180}},
        {"walk30_allpos.bvh", {WALK, 30, "0.0333333", 240, 1, 4, 400}},
    };
    for (size_t i = 0; i < sizeof clips / sizeof clips[0]; i++) {
        char path[4096];
        if (snprintf(path, sizeof path, "%s/%s", dir, clips[i].file) >= (int)sizeof path) {
            fprintf(stderr, "gen_clips: path too long\n");
            return 1;
        }
        if (write_clip(path, &clips[i].spec) != 0)
            return 1;
        printf("gen_clips: wrote %s (%ld frames)\n", path, clips[i].spec.frames);
    }
    return 0;
}
