/* fk_block.c - the step scale of a block under a world-space bound (fk_block.h). */
#include "fk_block.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fk_bound.h"
#include "sisr.h"

int sisri_fk_text_values(const block_text *t, size_t n, int C, double *v)
{
    const char *p = t->text, *end = t->text + t->len;
    for (size_t i = 0; i < n * (size_t)C; i++) {
        while (p < end && (*p == ' ' || *p == '\r' || *p == '\n')) p++;
        if (p >= end) return SISR_E_GENERIC;
        char *e;
        v[i] = strtod(p, &e); /* the block text is NUL-free and ends in a line ending */
        if (e == p) return SISR_E_GENERIC;
        p = e;
    }
    return SISR_OK;
}

typedef struct {
    const bvh_header *h;
    const clip_desc *base;
    const double *values;
    size_t n;
    clip_desc desc;     /* base with the scaled channels */
    double *dec;        /* the decoded values read back */
} trial;

/* Codes the block at scale q with enc into payload/text: its world-space error in *err. */
static int try_scale(trial *t, int q, fk_encode_fn enc, void *arg, sisr_buf *payload,
                     block_text *text, double *err)
{
    sisri_block_scale_channels(t->base, q, t->desc.ch);
    t->desc.scale_q = q;
    payload->len = 0;
    text->len = 0;
    int rc = enc(arg, &t->desc, payload, text);
    if (rc == SISR_OK) rc = sisri_fk_text_values(text, t->n, t->h->nchannels, t->dec);
    if (rc == SISR_OK) {
        *err = sisri_fk_max_error(t->h, t->values, t->dec, t->n, NULL, NULL);
        if (isnan(*err)) rc = SISR_E_NOMEM;
    }
    return rc;
}

static void swap_bufs(sisr_buf *a, block_text *at, sisr_buf *b, block_text *bt)
{
    sisr_buf tb = *a;
    *a = *b;
    *b = tb;
    block_text tt = *at;
    *at = *bt;
    *bt = tt;
}

/* Eighths of an octave from error e to the bound D (the errors scale about as the steps do). */
static int scale_steps(double e, double D)
{
    if (!(e > 0)) return SISR_BLOCK_SCALE_MAX;
    double k = 8.0 * log2(D / e);
    return k > SISR_BLOCK_SCALE_MAX ? SISR_BLOCK_SCALE_MAX : k < SISR_BLOCK_SCALE_MIN ? SISR_BLOCK_SCALE_MIN : (int)floor(k);
}

int sisri_fk_code_block(const bvh_header *h, const clip_desc *desc, double D, const double *values,
                        size_t n, fk_encode_fn search, fk_encode_fn final, void *arg,
                        sisr_buf *payload, block_text *text, int *used_final, fk_block_result *res)
{
    int C = desc->nchannels;
    trial t = {h, desc, values, n, *desc, NULL};
    t.desc.ch = malloc((size_t)(C ? C : 1) * sizeof *t.desc.ch);
    t.dec = malloc(((size_t)C * n + 1) * sizeof *t.dec);
    sisr_buf alt = {0};
    block_text alt_text = {0};
    *used_final = 0;
    memset(res, 0, sizeof *res);
    int rc = t.desc.ch && t.dec ? SISR_OK : SISR_E_NOMEM;
    /* pass: the coarsest scale known to keep the bound (its block in payload/text);
     * fail: the finest known to break it */
    int pass = 0, have = 0, fail = SISR_BLOCK_SCALE_MAX + 1, q = 0;
    double pass_err = 0, e = 0;
    while (rc == SISR_OK) {
        rc = try_scale(&t, q, search, arg, &alt, &alt_text, &e);
        if (rc) break;
        res->trials++;
        if (e <= D) {
            pass = q;
            pass_err = e;
            have = 1;
            swap_bufs(payload, text, &alt, &alt_text);
        } else {
            fail = q;
        }
        /* next: towards the bound by the errors' ratio, within (pass, fail) */
        int next;
        if (!have) {
            int k = scale_steps(e, D);
            next = q + (k < -1 ? k : -1);
            if (next < SISR_BLOCK_SCALE_MIN) next = q > SISR_BLOCK_SCALE_MIN ? SISR_BLOCK_SCALE_MIN : q - 1;
            if (next < SISR_BLOCK_SCALE_MIN) break; /* nothing keeps the bound */
        } else {
            int k = scale_steps(pass_err, D);
            next = pass + (k > 1 ? k : 1);
            if (next >= fail) next = pass + (fail - pass) / 2;
            if (next > SISR_BLOCK_SCALE_MAX || next <= pass || res->trials >= 9) break;
        }
        q = next;
    }
    if (rc == SISR_OK && !have) rc = SISR_E_PARAM;
    if (rc == SISR_OK) {
        res->q = pass;
        res->error = pass_err;
    }
    if (rc == SISR_OK && final) {
        rc = try_scale(&t, pass, final, arg, &alt, &alt_text, &e);
        res->trials++;
        if (rc == SISR_OK && e <= D && alt.len < payload->len) {
            swap_bufs(payload, text, &alt, &alt_text);
            res->error = e;
            *used_final = 1;
        }
    }
    sisr_buf_free(&alt);
    sisri_block_text_free(&alt_text);
    free(t.desc.ch);
    free(t.dec);
    return rc;
}
