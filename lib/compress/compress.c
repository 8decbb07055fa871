/*
 * compress.c - sisr_compress_stream: BVH text in, .sisr container out, front to back.
 *
 * The reader delivers the motion in blocks of frames; each block is coded and written at once,
 * so memory is one block (frames x channels) whatever the clip length.  The frame count is
 * known only at the end: it is written in CLIP_END, and patched into the CLIP section when the
 * output is seekable (SISR_CLIP_F_FRAMES_EXACT), which lets a sequential decoder write the
 * "Frames:" line before the motion.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "bvh.h"
#include "block_enc.h"
#include "clip_write.h"
#include "container.h"
#include "dict.h"
#include "fk_block.h"
#include "fk_bound.h"
#include "jobs.h"
#include "model_enc.h"
#include "segment.h"
#include "sisr.h"
#include "token_enc.h"

/* Presets -1..-9: max rotation error in degrees (SPEC.md "Presets"). */
static const double LEVEL_MAX_ERROR[10] = {0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0};
#define DEFAULT_LEVEL 5
/* --mean-error E alone: every rotation value within this many times E (a safety net the
 * wavelet's own errors, about 1.1 to 1.4 steps at most, rarely reach: SPEC.md 10.2) */
#define TRANSFORM_HARD_BOUND 40.0
#define TRANSFORM_HARD_BOUND_MAX 90.0 /* ... and at most what SISR_P_MAX_ERROR may be */

struct sisr_cctx_s {
    int level;
    double max_error, max_pos_error;
    double max_fk_error, max_fk_cm, cm_per_unit; /* SISR_P_MAX_FK_ERROR, _CM, SISR_P_UNITS */
    double mean_error;    /* SISR_P_MEAN_ERROR: the transform coding's target (0: none) */
    int lossless, method;
    int playback;         /* SISR_P_PLAYBACK */
    int threads;          /* blocks coded at once (SISR_P_THREADS) */
    uint32_t block_frames;
    uint64_t input_size;
    sisr_message_fn msg;
    sisr_progress_fn progress;
    void *opaque;
    char message[1024];
    sisr_dict user_dict; /* -D (id 0: none; the built-in one is used) */
    model_params mp;
    seg_params sp;
    sisr_cstats stats;
};

void sisr_cctx_stats(const sisr_cctx *c, sisr_cstats *s)
{
    *s = c->stats;
}

sisr_cctx *sisr_cctx_create(void)
{
    sisr_cctx *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->level = DEFAULT_LEVEL;
    c->block_frames = 4096;
    c->method = SISR_METHOD_AUTO;
    c->playback = 1; /* since sisr 0.7 (SISR_P_PLAYBACK) */
    c->threads = 1;
    sisri_model_params_default(&c->mp);
    sisri_seg_params_default(&c->sp);
    c->sp.target_len = c->mp.inst_len;
    return c;
}

void sisr_cctx_free(sisr_cctx *c)
{
    if (!c) return;
    sisri_dict_free(&c->user_dict);
    free(c);
}

int sisr_cctx_load_dictionary(sisr_cctx *c, const void *data, size_t len)
{
    sisri_dict_free(&c->user_dict);
    int rc = sisri_dict_parse(data, len, &c->user_dict);
    if (rc) {
        sisri_dict_free(&c->user_dict);
        snprintf(c->message, sizeof c->message, "%s", sisri_dict_error(rc));
    }
    return rc;
}

/* Under a mean-error target (SPEC.md 10.2): decimals enough that the text's rounding is a
 * thousandth of the target t. */
static int target_decimals(double t) { return (int)ceil(-log10(t)) + 3; }

/* The dictionary the model uses: -D, else the built-in one. */
static const sisr_dict *cctx_dict(const sisr_cctx *c)
{
    return c->user_dict.id ? &c->user_dict : sisri_dict_builtin();
}

const char *sisr_cctx_message(const sisr_cctx *c) { return c ? c->message : ""; }

void sisr_cctx_set_callbacks(sisr_cctx *c, sisr_message_fn msg, sisr_progress_fn progress,
                             void *opaque)
{
    c->msg = msg;
    c->progress = progress;
    c->opaque = opaque;
}

static int fail(sisr_cctx *c, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->message, sizeof c->message, fmt, ap);
    va_end(ap);
    return code;
}

int sisr_cctx_set_param(sisr_cctx *c, sisr_param p, double v)
{
    switch (p) {
    case SISR_P_LEVEL:
        if (!(v >= 1 && v <= 9) || v != floor(v)) return fail(c, SISR_E_PARAM, "level must be 1..9");
        c->level = (int)v;
        c->max_error = 0;
        return SISR_OK;
    case SISR_P_MAX_ERROR:
        if (!(v >= 1e-6 && v <= 90)) return fail(c, SISR_E_PARAM, "the max error must be in [1e-6, 90] degrees");
        c->max_error = v;
        return SISR_OK;
    case SISR_P_MAX_POS_ERROR:
        if (!(v == 0 || (v >= 1e-6 && v <= 1e6)))
            return fail(c, SISR_E_PARAM, "the max position error must be 0 (automatic) or in [1e-6, 1e6]");
        c->max_pos_error = v;
        return SISR_OK;
    case SISR_P_LOSSLESS:
        c->lossless = v != 0;
        return SISR_OK;
    case SISR_P_PLAYBACK:
        if (v != 0 && v != 1) return fail(c, SISR_E_PARAM, "playback must be 0 or 1");
        c->playback = (int)v;
        return SISR_OK;
    case SISR_P_MEAN_ERROR:
        if (!(v == 0 || (v >= 1e-4 && v <= 10)))
            return fail(c, SISR_E_PARAM, "the mean error must be 0 (none) or in [1e-4, 10] degrees");
        c->mean_error = v;
        return SISR_OK;
    case SISR_P_MAX_FK_ERROR:
    case SISR_P_MAX_FK_ERROR_CM:
        if (!(v == 0 || (v >= 1e-6 && v <= 1e9)))
            return fail(c, SISR_E_PARAM, "the max world-space error must be 0 (none) or in [1e-6, 1e9]");
        c->max_fk_error = p == SISR_P_MAX_FK_ERROR ? v : 0;
        c->max_fk_cm = p == SISR_P_MAX_FK_ERROR_CM ? v : 0;
        return SISR_OK;
    case SISR_P_UNITS:
        if (!(v == 0 || (v >= 1e-6 && v <= 1e6)))
            return fail(c, SISR_E_PARAM, "the units must be 0 (guess) or centimetres per file unit in [1e-6, 1e6]");
        c->cm_per_unit = v;
        return SISR_OK;
    case SISR_P_BLOCK_FRAMES:
        if (!(v >= 16 && v <= SISR_LIMIT_BLOCK_FRAMES) || v != floor(v))
            return fail(c, SISR_E_PARAM, "the block frames must be 16..%d", SISR_LIMIT_BLOCK_FRAMES);
        c->block_frames = (uint32_t)v;
        return SISR_OK;
    case SISR_P_METHOD:
        if (v != SISR_METHOD_AUTO && v != SISR_METHOD_PREDICTIVE && v != SISR_METHOD_SISR)
            return fail(c, SISR_E_PARAM, "unknown method");
        c->method = (int)v;
        return SISR_OK;
    case SISR_P_INPUT_SIZE:
        c->input_size = v > 0 ? (uint64_t)v : 0;
        return SISR_OK;
    case SISR_P_MODEL_K:
        if (!(v >= 1 && v <= MODEL_MAX_NB) || v != floor(v)) return fail(c, SISR_E_PARAM, "model K must be 1..%d", MODEL_MAX_NB);
        c->mp.K = (int)v;
        return SISR_OK;
    case SISR_P_MODEL_RHO:
        if (!(v > 0 && v <= 64)) return fail(c, SISR_E_PARAM, "model rho must be in (0, 64]");
        c->mp.rho = v;
        return SISR_OK;
    case SISR_P_MODEL_INST_LEN:
        if (!(v >= 4 && v <= 1024)) return fail(c, SISR_E_PARAM, "model instance length must be 4..1024");
        c->mp.inst_len = v;
        c->sp.target_len = v;
        return SISR_OK;
    case SISR_P_MODEL_SPEED:
        if (v != MODEL_SPEED_GLOBAL && v != MODEL_SPEED_INSTANCE) return fail(c, SISR_E_PARAM, "model speed must be 0 or 1");
        c->mp.speed = (int)v;
        return SISR_OK;
    case SISR_P_MODEL_SMOOTH:
        if (!(v >= 0 && v <= MODEL_MAX_SMOOTH) || v != floor(v)) return fail(c, SISR_E_PARAM, "model smoother must be 0..%d", MODEL_MAX_SMOOTH);
        c->mp.smooth = (int)v;
        return SISR_OK;
    case SISR_P_MODEL_WEXP:
        if (!(v >= MODEL_WEXP_MIN && v <= MODEL_WEXP_MAX) || v != floor(v)) return fail(c, SISR_E_PARAM, "model weight exponent out of range");
        c->mp.wexp = (int)v;
        return SISR_OK;
    case SISR_P_MODEL_FORM:
        if (v != MODEL_FORM_FREE && v != MODEL_FORM_EQ1 && v != MODEL_FORM_BOTH) return fail(c, SISR_E_PARAM, "model form must be 0, 1 or 2");
        c->mp.form = (int)v;
        return SISR_OK;
    case SISR_P_MODEL_RATE:
        c->mp.rate = v != 0;
        return SISR_OK;
    case SISR_P_MODEL_SHARED:
        c->mp.shared = v != 0;
        return SISR_OK;
    case SISR_P_THREADS:
        if (!(v >= 0 && v <= 256) || v != floor(v)) return fail(c, SISR_E_PARAM, "threads must be 0..256");
        c->threads = v == 0 ? sisr_cores() : (int)v;
        return SISR_OK;
    case SISR_P_MODEL_TARGET:
        if (!(v >= 0 && v <= 90)) return fail(c, SISR_E_PARAM, "model target must be in [0, 90]");
        c->mp.target_rms = v;
        return SISR_OK;
    }
    return fail(c, SISR_E_PARAM, "unknown parameter %d", (int)p);
}



static int build_clip(sisr_cctx *c, const bvh_header *h, const char *name, clip_info *ci)
{
    memset(ci, 0, sizeof *ci);
    const char *base = name ? strrchr(name, '/') : NULL;
    base = base ? base + 1 : (name ? name : "");
    if (!strcmp(base, "(stdin)") || !strcmp(base, "-")) base = "";
    ci->name = strdup(base);
    ci->frame_time_text = strdup(h->frame_time_text ? h->frame_time_text : "");
    ci->prefix = malloc(h->prefix_len ? h->prefix_len : 1);
    ci->desc.ch = calloc((size_t)(h->nchannels ? h->nchannels : 1), sizeof(clip_channel));
    if (!ci->name || !ci->frame_time_text || !ci->prefix || !ci->desc.ch) return SISR_E_NOMEM;
    memcpy(ci->prefix, h->prefix, h->prefix_len);
    ci->prefix_len = h->prefix_len;
    ci->skeleton_off = h->skeleton_off;
    ci->skeleton_len = h->skeleton_len;
    ci->frames = h->frames_declared > 0 ? (uint64_t)h->frames_declared : 0;
    ci->block_frames = c->block_frames;
    ci->method = (unsigned)c->method;
    /* The model is lossy only (the lossless coder codes the exact tokens). */
    if (c->lossless) ci->method = SISR_METHOD_PREDICTIVE;
    if (ci->method != SISR_METHOD_PREDICTIVE) {
        const sisr_dict *dict = cctx_dict(c);
        if (dict) ci->dict_id = dict->id;
        else ci->method = SISR_METHOD_PREDICTIVE; /* no dictionary in this build */
    }
    ci->njoints = (unsigned)h->njoints;
    ci->nend_sites = (unsigned)(h->nnodes - h->njoints);
    ci->desc.lossless = c->lossless;
    ci->desc.eol = h->eol;
    ci->desc.nchannels = h->nchannels;
    ci->flags = (c->lossless ? SISR_CLIP_F_LOSSLESS : 0) | (h->eol == BVH_EOL_CRLF ? SISR_CLIP_F_CRLF : 0) |
                (h->eol == BVH_EOL_CR && !c->lossless ? SISR_CLIP_F_CR : 0);

    int transform = c->mean_error > 0 && !c->lossless;
    if (c->playback && !c->lossless && !transform && c->method != SISR_METHOD_SISR) {
        /* the playback coding (SPEC.md 6.12): predictive blocks only (under auto the sparse
         * model won no block of the corpus or of the sample clips, see README) */
        ci->flags |= SISR_CLIP_F_FLAGS2;
        ci->flags2 |= SISR_CLIP_F2_PLAYBACK;
        ci->desc.playback = 1;
        ci->method = SISR_METHOD_PREDICTIVE;
        ci->dict_id = 0;
    }
    double e = c->max_error > 0 ? c->max_error
               : transform  ? fmin(TRANSFORM_HARD_BOUND * c->mean_error, TRANSFORM_HARD_BOUND_MAX)
                            : LEVEL_MAX_ERROR[c->level];
    double ep = c->max_pos_error;
    if (ep == 0) {
        /* An angle error e at a bone a tenth of the skeleton long moves its end by this much:
         * a position bound that scales with the figure, not with the file's length unit. */
        double S = sisri_skeleton_size(h);
        ep = (S > 0 ? S : 1.0) * 0.1 * e * (3.14159265358979323846 / 180.0);
        if (ep < 1e-6) ep = 1e-6;
        /* at most what SISR_P_MAX_POS_ERROR allows: a skeleton with an absurd OFFSET (found by
         * fuzz_roundtrip: 5e99) would otherwise give a step the format refuses (SPEC 5.1:
         * step < 1e9), a file its own decoder calls corrupt */
        if (ep > 1e6) ep = 1e6;
    }
    if (!c->lossless) {
        ci->max_error = e;
        ci->max_pos_error = ep;
    }
    sisri_clip_desc_roles(&ci->desc, h);
    if (!c->lossless)
        for (int ch = 0; ch < h->nchannels; ch++)
            sisri_clip_channel_set_bound(&ci->desc.ch[ch], BVH_IS_ROT(ci->desc.ch[ch].kind) ? e : ep);
    if (transform) {
        /* the transform coding (SPEC.md 10.2): the hard bounds above, and decimals enough
         * that the text's rounding is a thousandth of the target (positions: of the target's
         * position equivalent, the bound's ratio) */
        ci->flags |= SISR_CLIP_F_TRANSFORM;
        ci->desc.transform = 1;
        ci->desc.mean_target = c->mean_error;
        ci->mean_error = c->mean_error;
        for (int ch = 0; ch < h->nchannels; ch++) {
            clip_channel *cc = &ci->desc.ch[ch];
            double target = BVH_IS_ROT(cc->kind) ? c->mean_error : ep * (c->mean_error / e);
            sisri_clip_channel_set_decimals(cc, target_decimals(target));
        }
    }
    return SISR_OK;
}

/* Lossy coding needs every value's text round(v 10^d) exact in binary64 (below 2^52, with
 * margin for the quantiser) and |v| < 1e9 (the coder's range): the reader checks each value
 * against its channel's limit as it parses it, so a value out of reach is reported with its
 * file:line:col instead of failing the encoder's own bound check later.  *out holds the C
 * limits then the C bounds (freed by the caller). */
static int set_value_limits(bvh_reader *r, const clip_info *ci, double **out)
{
    int C = ci->desc.nchannels;
    double *lim = malloc(2 * (size_t)(C ? C : 1) * sizeof *lim);
    if (!lim) return SISR_E_NOMEM;
    for (int k = 0; k < C; k++) {
        const clip_channel *ch = &ci->desc.ch[k];
        double exact = 4503599627370496.0 / pow(10.0, ch->out_dec); /* 2^52 / 10^d */
        lim[k] = exact < 1e9 ? exact : 1e9;
        lim[C + k] = ch->bound;
    }
    sisri_bvh_reader_set_limits(r, lim, lim + C);
    *out = lim;
    return SISR_OK;
}

/* Default caps of a world-space bound's channels when no angle or position bound is given:
 * no rotation error beyond FK_CAP_DEGREES (a joint turned further looks wrong whatever its
 * lever), no position error beyond the world-space bound itself. */
#define FK_CAP_DEGREES 10.0

/* --max-fk-error: every channel's bound from the lever arms of the skeleton and the channels'
 * rates in the frames values[0..n) (the first block: a joint's position channels may lengthen
 * its bone), with the caps: the classes of the CLIP (the bound at scale 0, the largest step a
 * block's scale may reach) and its world-space fields. */
static int fk_bounds(const sisr_cctx *c, const bvh_header *h, const double *values, size_t n,
                     clip_info *ci)
{
    int C = h->nchannels;
    double cm = c->cm_per_unit > 0 ? c->cm_per_unit : sisri_skeleton_cm_per_unit(h);
    double D = c->max_fk_error > 0 ? c->max_fk_error : c->max_fk_cm / cm;
    fk_levers lv;
    fk_rate rt;
    memset(&rt, 0, sizeof rt);
    double *cap = malloc(2 * (size_t)(C ? C : 1) * sizeof *cap), *b = cap + (C ? C : 1);
    int *ladder = malloc((size_t)(C ? C : 1) * sizeof *ladder);
    int rc = cap && ladder ? sisri_fk_levers(h, values, n, &lv) : SISR_E_NOMEM;
    if (rc) {
        free(cap);
        free(ladder);
        return rc;
    }
    for (int k = 0; k < C; k++)
        cap[k] = BVH_IS_ROT(ci->desc.ch[k].kind) ? (c->max_error > 0 ? c->max_error : FK_CAP_DEGREES)
                                                 : (c->max_pos_error > 0 ? c->max_pos_error : D);
    rc = sisri_fk_rate(h, values, n, &rt);
    if (rc == SISR_OK) rc = sisri_fk_allocate(&lv, &rt, D, cap, b, ladder);
    /* under a mean-error target too (TRANSFORM, SPEC.md 10.2): decimals enough for it, the
     * position channels' target in proportion to their bounds (the largest rotation bound's
     * to E) */
    double rot_bound = 0;
    for (int k = 0; rc == SISR_OK && k < C; k++)
        if (BVH_IS_ROT(ci->desc.ch[k].kind) && b[k] > rot_bound) rot_bound = b[k];
    if (rc == SISR_OK) {
        ci->max_error = ci->max_pos_error = 0;
        for (int k = 0; k < C && rc == SISR_OK; k++) {
            clip_channel *ch = &ci->desc.ch[k];
            int top;
            sisri_fk_ladder_below(cap[k], &top);
            if (top < ladder[k]) top = ladder[k];
            /* decimals as for any bound (SPEC.md 10), from the bound at scale 0 */
            int d = (int)ceil(-log10(b[k])) + 2;
            if (ci->desc.transform) {
                int rot = BVH_IS_ROT(ci->desc.ch[k].kind);
                double t = rot ? c->mean_error : rot_bound > 0 ? c->mean_error * b[k] / rot_bound : 0;
                int dt = t > 0 ? target_decimals(t) : 0;
                if (dt > d) d = dt;
            }
            d = d < 1 ? 1 : d > 9 ? 9 : d;
            rc = sisri_fk_class(ch, (unsigned)d, ladder[k], top);
            /* the fields tell the largest error of a channel any block's scale allows */
            double most = 0.5 * ch->max_step + pow(10.0, -d);
            double *m = BVH_IS_ROT(ch->kind) ? &ci->max_error : &ci->max_pos_error;
            if (most > *m) *m = most;
        }
        if (rc) rc = SISR_E_GENERIC; /* bounds the ladder cannot hold: not from these inputs */
    }
    if (rc == SISR_OK) {
        ci->flags |= SISR_CLIP_F_FK;
        ci->desc.block_scale = 1;
        ci->max_fk_error = D;
        ci->cm_per_unit = cm;
        ci->units_guessed = !(c->cm_per_unit > 0);
    }
    sisri_fk_rate_free(&rt);
    sisri_fk_levers_free(&lv);
    free(cap);
    free(ladder);
    return rc;
}

static void warn(sisr_cctx *c, const char *fmt, ...)
{
    if (!c->msg) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    c->msg(c->opaque, 1, buf);
}

/* A lossy block under --method auto or sisr.  sisr: the model on every rotation unit.  auto:
 * the block coded with the model (each channel keeping it only where estimated cheaper) and
 * without; the smaller is kept, so auto is never larger than predictive.  The chosen payload
 * and text end up in payload / out_text, the section type in *sec_type. */
static int encode_model_block(const sisr_cctx *c, const bvh_header *h, const clip_info *ci,
                              const clip_desc *desc, const double *values, size_t n, uint64_t first, sisr_buf *payload,
                              block_text *out_text, sisr_buf *alt, block_text *alt_text,
                              int *sec_type, sisr_cstats *st, int model_only)
{
    const sisr_dict *dict = cctx_dict(c);
    seg_result sr;
    memset(&sr, 0, sizeof sr);
    model_segments seg = {NULL, 0, 0};
    if (sisri_seg_analyze_bvh(h, values, n, &c->sp, &sr) == SISR_OK) {
        seg.cuts = sr.cuts;
        seg.ncuts = sr.ncuts;
        seg.avg_len = sr.avg_len;
    }
    block_model_opt mo = {&dict->d, &c->mp, &seg, ci->method == SISR_METHOD_SISR, 0, 0};
    int rc;
    if (ci->method == SISR_METHOD_SISR || model_only) {
        /* (model_only: the caller has the predictive block already and keeps the smaller) */
        rc = sisri_block_encode(desc, values, NULL, n, first, &mo, payload, out_text);
        *sec_type = SISR_SEC_MODEL_BLOCK;
        st->model_blocks++;
        st->model_channels += mo.kept_channels;
        st->model_bytes += mo.model_bytes;
    } else {
        rc = sisri_block_encode(desc, values, NULL, n, first, NULL, payload, out_text);
        *sec_type = SISR_SEC_BLOCK;
        alt->len = 0;
        alt_text->len = 0;
        if (rc == SISR_OK) rc = sisri_block_encode(desc, values, NULL, n, first, &mo, alt, alt_text);
        if (rc == SISR_OK && mo.kept_channels > 0 && alt->len < payload->len) {
            sisr_buf tb = *payload;
            *payload = *alt;
            *alt = tb;
            block_text tt = *out_text;
            *out_text = *alt_text;
            *alt_text = tt;
            *sec_type = SISR_SEC_MODEL_BLOCK;
            st->model_blocks++;
            st->model_channels += mo.kept_channels;
            st->model_bytes += mo.model_bytes;
        }
    }
    sisri_seg_result_free(&sr);
    return rc;
}

/* One block of a batch: its frames in, its payload and decoded text out.  The blocks of a
 * batch are coded at once (jobs.h) and written in order. */
typedef struct {
    double *values;
    bvh_block_text txt;
    size_t n;
    uint64_t first;
    sisr_buf payload, alt;
    block_text text, alt_text;
    int sec_type, rc;
    sisr_cstats st;
    int fk_q;          /* flag FK: the block's step scale, its world-space error, encodes */
    double fk_error;
    unsigned fk_trials;
} block_job;

typedef struct {
    const sisr_cctx *c;
    const bvh_header *h;
    const clip_info *ci;
    block_job *jobs;
} batch;

/* The encoders of a block under a world-space bound (fk_block.h): predictive, and the
 * clip's method. */
typedef struct {
    batch *b;
    block_job *jb;
} fk_arg;

static int fk_predictive(void *arg, const clip_desc *desc, sisr_buf *payload, block_text *text)
{
    fk_arg *a = arg;
    return sisri_block_encode(desc, a->jb->values, NULL, a->jb->n, a->jb->first, NULL, payload, text);
}

static int fk_method(void *arg, const clip_desc *desc, sisr_buf *payload, block_text *text)
{
    fk_arg *a = arg;
    block_job *jb = a->jb;
    memset(&jb->st, 0, sizeof jb->st);
    /* under auto the scale search's predictive block is at hand: only the model is tried */
    return encode_model_block(a->b->c, a->b->h, a->b->ci, desc, jb->values, jb->n, jb->first, payload,
                              text, &jb->alt, &jb->alt_text, &jb->sec_type, &jb->st, 1);
}

static void code_block(void *arg, int j)
{
    batch *b = arg;
    block_job *jb = &b->jobs[j];
    jb->payload.len = 0;
    jb->text.len = 0;
    jb->sec_type = SISR_SEC_BLOCK;
    memset(&jb->st, 0, sizeof jb->st);
    const clip_info *ci = b->ci;
    if (ci->flags & SISR_CLIP_F_FK) {
        /* the coarsest step scale whose decoded text keeps the world-space bound: searched
         * with the predictive coder (quick), then the clip's method at that scale */
        fk_arg a = {b, jb};
        int sisr = ci->method == SISR_METHOD_SISR, model = ci->method != SISR_METHOD_PREDICTIVE;
        int used_final = 0;
        fk_block_result res;
        jb->rc = sisri_fk_code_block(b->h, &ci->desc, ci->max_fk_error, jb->values, jb->n,
                                     sisr ? fk_method : fk_predictive, model && !sisr ? fk_method : NULL,
                                     &a, &jb->payload, &jb->text, &used_final, &res);
        if (!sisr && !used_final) {
            jb->sec_type = SISR_SEC_BLOCK;
            memset(&jb->st, 0, sizeof jb->st);
        }
        jb->fk_q = res.q;
        jb->fk_error = res.error;
        jb->fk_trials = (unsigned)res.trials;
        return;
    }
    jb->rc = ci->method == SISR_METHOD_PREDICTIVE
                 ? sisri_block_encode(&ci->desc, jb->values, b->c->lossless ? &jb->txt : NULL, jb->n,
                                jb->first, NULL, &jb->payload, &jb->text)
                 : encode_model_block(b->c, b->h, ci, &ci->desc, jb->values, jb->n, jb->first, &jb->payload,
                                      &jb->text, &jb->alt, &jb->alt_text, &jb->sec_type, &jb->st, 0);
}

static void free_jobs(block_job *jobs, int n)
{
    for (int j = 0; jobs && j < n; j++) {
        free(jobs[j].values);
        sisri_bvh_block_text_free(&jobs[j].txt);
        sisr_buf_free(&jobs[j].payload);
        sisr_buf_free(&jobs[j].alt);
        sisri_block_text_free(&jobs[j].text);
        sisri_block_text_free(&jobs[j].alt_text);
    }
    free(jobs);
}

int sisr_compress_stream(sisr_cctx *c, FILE *in, const char *in_name, FILE *out)
{
    c->message[0] = 0;
    memset(&c->stats, 0, sizeof c->stats);
    const char *name = in_name ? in_name : "(stdin)";
    bvh_reader *r = sisri_bvh_reader_create(in, name);
    if (!r) return fail(c, SISR_E_NOMEM, "out of memory");
    bvh_header h;
    memset(&h, 0, sizeof h);
    clip_info ci;
    memset(&ci, 0, sizeof ci);
    clip_end ce;
    memset(&ce, 0, sizeof ce);
    sisr_buf payload = {0}, clip_payload = {0};
    block_text out_text = {0};
    int nthreads = c->threads > 0 ? c->threads : 1;
    block_job *jobs = NULL;
    double *limits = NULL;
    uint64_t pos = 0, clip_pos = 0;
    off_t start = ftello(out);

    if (c->mean_error > 0 && c->lossless) {
        fail(c, SISR_E_PARAM, "a mean-error target is lossy: not with lossless coding");
        sisri_bvh_reader_free(r);
        return SISR_E_PARAM;
    }
    int rc = sisri_bvh_read_header(r, &h);
    if (rc) {
        fail(c, rc, "%s", sisri_bvh_reader_message(r));
        goto done;
    }
    rc = build_clip(c, &h, in_name, &ci);
    if (rc) goto oom;
    /* Blocks short enough that the decoder's default memory limit takes them (SPEC.md 8):
     * only clips of more than about 1,300 channels are cut finer than asked. */
    uint64_t per_frame = (uint64_t)(h.nchannels + 1) * SISR_BYTES_PER_VALUE;
    uint64_t fit = SISR_DEFAULT_MEMLIMIT > h.prefix_len ? (SISR_DEFAULT_MEMLIMIT - h.prefix_len) / per_frame : 0;
    if (fit < 1) fit = 1;
    uint32_t block_frames = c->block_frames < fit ? c->block_frames : (uint32_t)fit;
    ci.block_frames = block_frames;
    if (!c->lossless) {
        rc = set_value_limits(r, &ci, &limits);
        if (rc) goto oom;
    }
    size_t nval = (size_t)block_frames * (size_t)(h.nchannels ? h.nchannels : 1);
    jobs = calloc((size_t)nthreads, sizeof *jobs);
    if (!jobs) goto oom;
    for (int j = 0; j < nthreads; j++)
        if (!(jobs[j].values = malloc(nval * sizeof *jobs[j].values))) goto oom;
    int fk = !c->lossless && (c->max_fk_error > 0 || c->max_fk_cm > 0);
    int clip_written = 0;

    uint64_t frames = 0;
    batch bt = {c, &h, &ci, jobs};
    for (int at_end = 0; !at_end;) {
        /* read up to nthreads blocks, code them at once, write them in order */
        int nb = 0;
        uint64_t next = frames;
        while (nb < nthreads) {
            block_job *jb = &jobs[nb];
            long got = sisri_bvh_read_frames(r, jb->values, block_frames, c->lossless ? &jb->txt : NULL);
            if (got < 0) {
                rc = (int)got;
                fail(c, rc, "%s", sisri_bvh_reader_message(r));
                goto done;
            }
            if (got == 0) {
                at_end = 1;
                break;
            }
            jb->n = (size_t)got;
            jb->first = next;
            next += (uint64_t)got;
            nb++;
        }
        if (!clip_written) {
            /* the CLIP after the first batch: a world-space bound allocates the channels' bounds
             * from the bones' lengths in these frames */
            if (fk) {
                rc = fk_bounds(c, &h, jobs[0].values, nb ? jobs[0].n : 0, &ci);
                if (rc == SISR_E_GENERIC) {
                    fail(c, rc, "%s: internal error: the world-space bound's channel bounds are out "
                         "of the format's range; please report", name);
                    goto done;
                }
                if (rc) goto oom;
                c->stats.fk_bound = ci.max_fk_error;
                /* the reader's limits for the rest follow the channels' new decimals */
                double *old = limits;
                rc = set_value_limits(r, &ci, &limits);
                if (rc) goto oom;
                free(old);
            }
            /* flag ZEROS where the first block shows values padded with zeros */
            if (c->lossless && nb && sisri_tokens_padded(jobs[0].txt.text, jobs[0].txt.tok_off,
                                                         jobs[0].txt.tok_len, jobs[0].n, h.nchannels)) {
                ci.flags |= SISR_CLIP_F_FLAGS2;
                ci.flags2 |= SISR_CLIP_F2_ZEROS;
                ci.desc.zeros = 1;
            }
            rc = sisri_write_file_header(out);
            if (rc) goto io;
            pos = SISR_FILE_HEADER_LEN;
            rc = sisri_clip_info_write(&ci, &clip_payload);
            if (rc) goto oom;
            clip_pos = pos;
            rc = sisri_write_section(out, SISR_SEC_CLIP, 0, clip_payload.data, clip_payload.len, &pos);
            if (rc) goto io;
            clip_written = 1;
        }
        sisri_jobs_run(nb, code_block, &bt);
        for (int j = 0; j < nb; j++) {
            block_job *jb = &jobs[j];
            rc = jb->rc;
            if (rc == SISR_E_LIMIT) {
                fail(c, rc, "%s: a value is too large for lossy coding (|v| >= 1e9); use lossless coding", name);
                goto done;
            }
            if (rc == SISR_E_GENERIC) {
                fail(c, rc, "%s: internal error: the error bound check failed; please report", name);
                goto done;
            }
            if (rc == SISR_E_PARAM && fk) {
                fail(c, rc, "%s: frames %llu..%llu: no step scale keeps the world-space bound there "
                     "(bones lengthened by position channels far beyond the first block's); give a "
                     "block size that covers the clip, or angle and position bounds instead", name,
                     (unsigned long long)jb->first, (unsigned long long)(jb->first + jb->n - 1));
                goto done;
            }
            if (fk) {
                if (c->stats.blocks == 0 || jb->fk_q < c->stats.fk_scale_min) c->stats.fk_scale_min = jb->fk_q;
                if (c->stats.blocks == 0 || jb->fk_q > c->stats.fk_scale_max) c->stats.fk_scale_max = jb->fk_q;
                if (jb->fk_error > c->stats.fk_error) c->stats.fk_error = jb->fk_error;
                c->stats.fk_trials += jb->fk_trials;
            }
            if (rc) goto oom;
            uint32_t tcrc = sisri_crc32(0, jb->text.text, jb->text.len);
            ce.motion_crc = sisri_crc32_combine(ce.motion_crc, tcrc, jb->text.len);
            ce.output_size += jb->text.len;
            rc = sisri_clip_end_add(&ce, frames, (uint64_t)jb->n, pos, tcrc);
            if (rc) goto oom;
            rc = sisri_write_section(out, jb->sec_type, 0, jb->payload.data, jb->payload.len, &pos);
            if (rc) goto io;
            frames += (uint64_t)jb->n;
            c->stats.blocks++;
            c->stats.model_blocks += jb->st.model_blocks;
            c->stats.model_channels += jb->st.model_channels;
            c->stats.model_bytes += jb->st.model_bytes;
        }
        if (nb && c->progress && c->progress(c->opaque, sisri_bvh_reader_position(r), c->input_size)) {
            rc = fail(c, SISR_E_INTERRUPTED, "interrupted");
            goto done;
        }
    }
    if (h.frames_declared < 0)
        warn(c, "Frames: says '%s', which is not a frame count; the file has %llu frames, the data "
             "is trusted", h.frames_text, (unsigned long long)frames);
    else if (h.frames_declared != (long long)frames)
        warn(c, "Frames: says %lld but the file has %llu frames; the data is trusted",
             h.frames_declared, (unsigned long long)frames);
    ce.frames = frames;
    ce.original_size = sisri_bvh_reader_position(r);
    if (c->lossless) {
        size_t tl;
        const char *tail = sisri_bvh_reader_tail(r, &tl);
        ce.tail = malloc(tl ? tl : 1);
        if (!ce.tail) goto oom;
        memcpy(ce.tail, tail, tl);
        ce.tail_len = tl;
        ce.motion_crc = sisri_crc32(ce.motion_crc, tail, tl);
        ce.output_size += tl + ci.prefix_len;
        ce.header_crc = sisri_crc32(0, ci.prefix, ci.prefix_len);
    } else {
        out_text.len = 0;
        rc = sisri_clip_lossy_header(&ci, frames, &out_text);
        if (rc) goto oom;
        ce.header_crc = sisri_crc32(0, out_text.text, out_text.len);
        ce.output_size += out_text.len;
    }
    payload.len = 0;
    rc = sisri_clip_end_write(&ce, &payload);
    if (rc) goto oom;
    uint64_t clip_end_pos = pos;
    rc = sisri_write_section(out, SISR_SEC_CLIP_END, 0, payload.data, payload.len, &pos);
    if (rc) goto io;
    unsigned char endp[SISR_END_PAYLOAD_LEN];
    sisr_put_le64(endp, clip_end_pos);
    sisr_put_le64(endp + 8, 1);
    rc = sisri_write_section(out, SISR_SEC_END, 0, endp, sizeof endp, &pos);
    if (rc) goto io;
    /* Patch the final frame count into CLIP when the output can seek.  (A failed flush is
     * a write error, a full disk, and must not be cleared below with a failed seek's.) */
    if (fflush(out) != 0) goto io;
    if (start >= 0 && fseeko(out, start + (off_t)clip_pos, SEEK_SET) == 0) {
        sisr_put_le64(clip_payload.data, frames);
        clip_payload.data[8] |= SISR_CLIP_F_FRAMES_EXACT;
        rc = sisri_write_section(out, SISR_SEC_CLIP, 0, clip_payload.data, clip_payload.len, NULL);
        if (rc || fseeko(out, 0, SEEK_END) != 0) goto io;
    } else {
        clearerr(out);
    }
    if (fflush(out) != 0) goto io;
    rc = SISR_OK;
    goto done;
io:
    rc = fail(c, SISR_E_IO, "write error");
    goto done;
oom:
    if (rc == SISR_OK || rc == SISR_E_NOMEM) rc = fail(c, SISR_E_NOMEM, "out of memory");
done:
    free(limits);
    free_jobs(jobs, nthreads);
    sisr_buf_free(&payload);
    sisr_buf_free(&clip_payload);
    sisri_block_text_free(&out_text);
    sisri_clip_info_free(&ci);
    sisri_clip_end_free(&ce);
    sisri_bvh_header_free(&h);
    sisri_bvh_reader_free(r);
    return rc;
}
