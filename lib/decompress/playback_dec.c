/* playback_dec.c - decoder of a playback block's coded part (playback_dec.h, SPEC.md 6.12).
 * Never trusts the payload: every index is bounded before use, a read past either stream
 * marks the block corrupt, and the states must end where the encoder started them. */
#include "playback_dec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "container.h"
#include "playback.h"
#include "predict.h"
#include "sisr.h"

/* A context's table.  A slot's symbol: the first whose range ends past it, from the symbol
 * of the slot's 16-slot group on (a 4096-entry slot table cost 4 KB of writes per context and
 * block, which a player's random access pays for every block it decodes). */
#define PB_GROUP_BITS 4
typedef struct {
    unsigned smax;
    uint16_t f[PB_SYMBOLS], cum[PB_SYMBOLS], end[PB_SYMBOLS];
    uint8_t first[PB_SCALE >> PB_GROUP_BITS]; /* the symbol of slot 16 k */
} pb_table;

typedef struct {
    uint32_t x[PB_STATES];
    const unsigned char *p, *end;
    int over;
} rans_dec;

/* The extra bits: least significant first, from each byte's bit 0. */
typedef struct {
    const unsigned char *p, *end;
    uint64_t buf;
    int cnt, over;
} bit_reader;

static inline uint64_t bits_read32(bit_reader *b, int n) /* n <= 32 */
{
    while (b->cnt < n) {
        if (b->p < b->end) b->buf |= (uint64_t)*b->p++ << b->cnt;
        else b->over = 1;
        b->cnt += 8;
    }
    uint64_t v = b->buf & ((UINT64_C(1) << n) - 1);
    b->buf >>= n;
    b->cnt -= n;
    return v;
}

static inline uint64_t bits_read(bit_reader *b, int n) /* n <= 60 */
{
    if (n <= 32) return bits_read32(b, n);
    uint64_t lo = bits_read32(b, 32);
    return lo | bits_read32(b, n - 32) << 32;
}

static inline unsigned rans_get(rans_dec *d, int j, const pb_table *t)
{
    uint32_t x = d->x[j];
    uint32_t slot = x & (PB_SCALE - 1);
    unsigned s = t->first[slot >> PB_GROUP_BITS];
    while (slot >= t->end[s]) s++; /* ends at the last symbol: its end is PB_SCALE */
    x = t->f[s] * (x >> PB_SCALE_BITS) + slot - t->cum[s];
    while (x < PB_RANS_L) {
        if (d->p < d->end) x = (x << 8) | *d->p++;
        else { d->over = 1; x = PB_RANS_L; }
    }
    d->x[j] = x;
    return s;
}

static int read_tables(sisr_rd *rd, pb_table *tab)
{
    for (int x = 0; x < PB_CONTEXTS; x++) {
        pb_table *t = &tab[x];
        unsigned sb = sisr_rd_u8(rd);
        t->smax = sb & ~PB_EXPLICIT;
        if (rd->err || t->smax > PB_SYMBOLS || (sb == PB_EXPLICIT) || (sb & PB_EXPLICIT && t->smax < 2))
            return SISR_E_CORRUPT;
        if (t->smax == 0) continue;
        if (sb & PB_EXPLICIT) {
            /* the frequencies but the last, which takes the rest (at least 1) */
            uint64_t sum = 0;
            for (unsigned s = 0; s + 1 < t->smax; s++) {
                uint64_t v = sisr_rd_varint(rd);
                if (rd->err || v > PB_SCALE - 1 - sum) return SISR_E_CORRUPT;
                t->f[s] = (uint16_t)v;
                sum += v;
            }
            t->f[t->smax - 1] = (uint16_t)(PB_SCALE - sum);
        } else if (t->smax == 1) {
            t->f[0] = PB_SCALE;
        } else {
            unsigned z = sisr_rd_u8(rd), d = sisr_rd_u8(rd);
            if (rd->err || sisri_pb_table_freqs(t->smax, z, d, t->f) != SISR_OK) return SISR_E_CORRUPT;
        }
        unsigned c = 0, g = 0;
        for (unsigned s = 0; s < t->smax; s++) {
            t->cum[s] = (uint16_t)c;
            c += t->f[s];
            t->end[s] = (uint16_t)c;
            for (; (g << PB_GROUP_BITS) < c; g++) t->first[g] = (uint8_t)s;
        }
    }
    return SISR_OK;
}

/* The branch events of 6.12, each with its unit's state after it, and the units. */
typedef struct {
    uint32_t t, unit;
    uint8_t f;         /* the unit's flip after the event */
    int32_t k[3];      /* and its k */
} pb_event;

typedef struct {
    int nu, *uch, *usz;   /* units (sisri_branch_units) */
    int *unit_of, *j_of;  /* per channel: its unit (-1: a position) and place in it */
    pb_event *ev;
    size_t E;
    size_t *first;        /* per unit: its events ev[order[first[u] .. first[u+1])] */
    size_t *order;
} pb_branch;

static void branch_free(pb_branch *b)
{
    free(b->uch); free(b->usz); free(b->unit_of); free(b->j_of); free(b->ev); free(b->first); free(b->order);
}

static int read_branch(sisr_rd *rd, const clip_desc *clip, size_t n, pb_branch *b)
{
    int C = clip->nchannels;
    memset(b, 0, sizeof *b);
    b->uch = malloc(sizeof(int) * (size_t)(3 * C + 3));
    b->usz = malloc(sizeof(int) * (size_t)(C + 1));
    b->unit_of = malloc(sizeof(int) * (size_t)(C + 1));
    b->j_of = malloc(sizeof(int) * (size_t)(C + 1));
    if (!b->uch || !b->usz || !b->unit_of || !b->j_of) return SISR_E_NOMEM;
    int nu = b->nu = sisri_branch_units(clip, b->uch, b->usz);
    for (int c = 0; c < C; c++) b->unit_of[c] = -1;
    for (int u = 0; u < nu; u++)
        for (int j = 0; j < b->usz[u]; j++) {
            b->unit_of[b->uch[3 * u + j]] = u;
            b->j_of[b->uch[3 * u + j]] = j;
        }
    uint64_t E = sisr_rd_varint(rd);
    if (rd->err || E > (uint64_t)n * (uint64_t)nu || E > sisr_rd_left(rd) / 3) return SISR_E_CORRUPT;
    b->E = (size_t)E;
    b->ev = malloc((b->E ? b->E : 1) * sizeof *b->ev);
    b->first = calloc((size_t)nu + 1, sizeof *b->first);
    b->order = malloc((b->E ? b->E : 1) * sizeof *b->order);
    pb_event *state = calloc((size_t)nu + 1, sizeof *state); /* every unit's state so far */
    int rc = SISR_E_NOMEM;
    if (!b->ev || !b->first || !b->order || !state) goto done;
    rc = SISR_E_CORRUPT;
    uint64_t t_prev = 0, u_prev = 0;
    for (size_t e = 0; e < b->E; e++) {
        uint64_t dt = sisr_rd_varint(rd), u = sisr_rd_varint(rd);
        unsigned what = sisr_rd_u8(rd);
        if (rd->err || dt >= n - t_prev || u >= (uint64_t)nu) goto done;
        if (e > 0 && dt == 0 && u <= u_prev) goto done; /* (t, unit) strictly increasing */
        int size = b->usz[u];
        if (what == 0 || (what >> (1 + size)) || ((what & 1) && size != 3)) goto done;
        pb_event *st = &state[u];
        st->f ^= (uint8_t)(what & 1);
        for (int j = 0; j < size; j++) {
            if (!(what & (2u << j))) continue;
            int64_t dk = sisr_rd_svarint(rd); /* |k| <= 2^28: a larger step is corrupt anyway */
            if (rd->err || dk > (1 << 29) || dk < -(1 << 29)) goto done;
            int64_t nk = (int64_t)st->k[j] + dk;
            if (nk > (1 << 28) || nk < -(1 << 28)) goto done;
            st->k[j] = (int32_t)nk;
        }
        t_prev += dt;
        u_prev = u;
        b->ev[e] = *st;
        b->ev[e].t = (uint32_t)t_prev;
        b->ev[e].unit = (uint32_t)u;
        b->first[u + 1]++;
    }
    /* each unit's events, in frame order (a counting sort of the global order) */
    for (int u = 0; u < nu; u++) b->first[u + 1] += b->first[u];
    for (int u = 0; u < nu; u++) state[u].t = 0; /* fill positions */
    for (size_t e = 0; e < b->E; e++) {
        uint32_t u = b->ev[e].unit;
        b->order[b->first[u] + state[u].t++] = e;
    }
    rc = SISR_OK;
done:
    free(state);
    return rc;
}

/* Channel c's values v back on their branch, frames skip..skip+take: as floats into
 * o->vals (n x C: SISR_E_LIMIT when one is too large for the text's shortcut), or as the
 * text's integers round(value 10^d) into o->text (channel-major, SISR_E_CORRUPT when one
 * cannot be written: only damaged data).  Channel by channel, the branch state from the
 * unit's events: writing frame by frame for groups of 4 or 16 channels measured 1.3 to 1.5
 * times slower. */
static int channel_out(const clip_desc *clip, const pb_branch *b, int c, const double *v, size_t n,
                       const pb_out *o)
{
    size_t C = (size_t)clip->nchannels, skip = o->vals ? o->skip : 0, take = o->vals ? o->take : n;
    unsigned d = clip->ch[c].out_dec;
    double p10 = sisri_pow10_small(d);
    int64_t *mq = o->text ? o->text + (size_t)c * o->stride : NULL;
    int32_t *mq32 = o->text32 ? o->text32 + (size_t)c * o->stride : NULL;
    int u = b->unit_of[c], j = b->j_of[c];
    size_t e = u < 0 ? 0 : b->first[u], end = u < 0 ? 0 : b->first[u + 1];
    double a = 0, sg = 1;
    for (size_t t = 0; t < skip + take; t++) {
        while (e < end && b->ev[b->order[e]].t == t) {
            const pb_event *ev = &b->ev[b->order[e++]];
            a = 2.0 * ev->k[j] + ev->f;
            sg = b->usz[u] == 3 && ev->f && j == 1 ? -1.0 : 1.0;
        }
        double val = sg * v[t] + 180.0 * a;
        if (mq32) {
            double y = val * p10;
            if (!(fabs(y) < 2147483647.0)) return fabs(y) < BVH_MAX_FIXED ? SISR_E_LIMIT : SISR_E_CORRUPT;
            mq32[t] = (int32_t)sisri_round_half_away(y);
        } else if (mq) {
            double y = val * p10;
            if (!(fabs(y) < BVH_MAX_FIXED)) return SISR_E_CORRUPT;
            mq[t] = sisri_round_half_away(y);
        } else if (t >= skip && sisri_text_float(val, d, o->vals + (t - skip) * C + (size_t)c)) {
            return SISR_E_LIMIT;
        }
    }
    return SISR_OK;
}

int sisri_pb_decode(const clip_desc *clip, const unsigned char *p, size_t len, size_t n,
                    const pb_out *out)
{
    int C = clip->nchannels;
    sisr_rd rd;
    sisr_rd_init(&rd, p, len);
    pb_branch b;
    int rc = read_branch(&rd, clip, n, &b);
    if (rc) { branch_free(&b); return rc; }
    int limit = 0, bad = 0; /* a value too large for the floats' shortcut, or for the text */
    unsigned char *mode = malloc((size_t)C + 1);
    pb_table *tab = malloc(PB_CONTEXTS * sizeof *tab);
    uint32_t *idx = malloc((n ? n : 1) * sizeof *idx);
    uint8_t *lvl = malloc(n ? n : 1);
    double *v = malloc((n ? n : 1) * sizeof *v); /* one channel, contiguous for the predictors */
    rc = SISR_E_NOMEM;
    if (!mode || !tab || !idx || !lvl || !v) goto done;
    rc = SISR_E_CORRUPT;
    for (int c = 0; c < C; c += 2) {
        unsigned two = sisr_rd_u8(&rd); /* two channels' modes */
        mode[c] = (unsigned char)(two & 15);
        if (c + 1 < C) mode[c + 1] = (unsigned char)(two >> 4);
        else if (two >> 4) goto done;
    }
    if (rd.err) goto done;
    for (int c = 0; c < C; c++) {
        if (mode[c] >= PRED_MODES || !pred_mode_fits(mode[c], n)) goto done;
        if (mode[c] != PRED_CONST) continue;
        int64_t k = sisr_rd_svarint(&rd);
        if (rd.err) goto done;
        double kv = (double)k * (0.5 * clip->ch[c].step);
        for (size_t t = 0; t < n; t++) v[t] = kv;
        int orc = channel_out(clip, &b, c, v, n, out);
        limit |= orc == SISR_E_LIMIT;
        bad |= orc == SISR_E_CORRUPT;
    }
    if (read_tables(&rd, tab)) goto done;
    uint64_t R = sisr_rd_varint(&rd);
    if (rd.err || R < 4 * PB_STATES || R > sisr_rd_left(&rd)) goto done;
    rans_dec d;
    for (int j = 0; j < PB_STATES; j++) {
        d.x[j] = sisr_le32(rd.p + 4 * j);
        if (d.x[j] < PB_RANS_L) goto done;
    }
    d.p = rd.p + 4 * PB_STATES;
    d.end = rd.p + R;
    d.over = 0;
    bit_reader bits = {rd.p + R, rd.end, 0, 0, 0};
    unsigned i = 0;
    for (int c = 0; c < C && !d.over; c++) {
        int m = mode[c];
        if (m == PRED_CONST) continue;
        const clip_channel *ch = &clip->ch[c];
        double step = ch->step;
        int cls = kind_class(ch);
        unsigned prev = PB_FIRST;
        sisri_pred_order(m, n, idx, lvl);
        for (size_t q = 0; q < n; q++, i++) {
            size_t t = idx[q];
            const pb_table *tb = &tab[pb_context(cls, lvl[q], prev)];
            if (!tb->smax) goto done;
            unsigned s = rans_get(&d, (int)(i & (PB_STATES - 1)), tb);
            int e;
            uint64_t u = pb_symbol_lo(s, &e);
            if (e) u += bits_read(&bits, e);
            prev = s;
            v[t] = pred_value(m, v, n, t, lvl[q]) + (double)pb_unzigzag(u) * step;
        }
        int orc = channel_out(clip, &b, c, v, n, out);
        limit |= orc == SISR_E_LIMIT;
        bad |= orc == SISR_E_CORRUPT;
    }
    /* (a read takes whole bytes only as needed: what is left of the last is below 8 bits) */
    if (d.over || bits.over || d.p != d.end || bits.p != bits.end || bits.buf) goto done;
    for (int j = 0; j < PB_STATES; j++)
        if (d.x[j] != PB_RANS_L) goto done;
    rc = bad ? SISR_E_CORRUPT : limit ? SISR_E_LIMIT : SISR_OK;
done:
    branch_free(&b);
    free(mode);
    free(tab);
    free(idx);
    free(lvl);
    free(v);
    return rc;
}
