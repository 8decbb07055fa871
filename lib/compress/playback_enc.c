/* playback_enc.c - the coded part of a playback block (playback_enc.h, SPEC.md 6.12). */
#include "playback_enc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "playback.h"
#include "predict.h"
#include "sisr.h"

/* The branch state as events: for each frame and unit where (f, k) differs from the frame
 * before (frame 0: from f = 0, k = 0), what changed. */
static int write_branch(const clip_desc *clip, const block_branch *br, size_t n, sisr_buf *out)
{
    int C = clip->nchannels;
    int *uch = malloc(sizeof(int) * (size_t)(3 * C + 3)), *usz = malloc(sizeof(int) * (size_t)(C + 1));
    sisr_buf ev = {0};
    if (!uch || !usz) { free(uch); free(usz); return SISR_E_NOMEM; }
    int nu = sisri_branch_units(clip, uch, usz);
    uint64_t count = 0;
    size_t t_prev = 0;
    for (size_t t = 0; t < n; t++)
        for (int u = 0; u < nu; u++) {
            unsigned what = 0;
            int64_t dk[3] = {0, 0, 0};
            for (int j = 0; j < usz[u]; j++) {
                size_t i = t * (size_t)C + (size_t)uch[3 * u + j];
                int32_t a = br->a[i], pa = t ? br->a[i - (size_t)C] : 0;
                int f = a & 1, pf = pa & 1;
                if (j == 0 && f != pf) what |= 1;
                dk[j] = ((int64_t)a - f) / 2 - ((int64_t)pa - pf) / 2;
                if (dk[j]) what |= 2u << j;
            }
            if (!what) continue;
            sisr_buf_varint(&ev, t - t_prev);
            sisr_buf_varint(&ev, (uint64_t)u);
            sisr_buf_u8(&ev, what);
            for (int j = 0; j < usz[u]; j++)
                if (what & (2u << j)) sisr_buf_svarint(&ev, dk[j]);
            t_prev = t;
            count++;
        }
    sisr_buf_varint(out, count);
    sisr_buf_put(out, ev.data, ev.len);
    int rc = ev.oom ? SISR_E_NOMEM : SISR_OK;
    sisr_buf_free(&ev);
    free(uch);
    free(usz);
    return rc;
}

/* Bits of the symbols counted in cnt[0..smax) under the table (z, d). */
static double table_bits(const uint32_t *cnt, unsigned smax, unsigned z, unsigned d)
{
    uint16_t f[PB_SYMBOLS];
    if (sisri_pb_table_freqs(smax, z, d, f) != SISR_OK) return INFINITY;
    double bits = 0;
    for (unsigned s = 0; s < smax; s++)
        if (cnt[s]) bits += cnt[s] * (PB_SCALE_BITS - log2(f[s]));
    return bits;
}

/* A context's table parameters: z from the share of zeros, d by a coarse then a fine search
 * of the fewest bits, then z refined around its first guess. */
static void choose_table(const uint32_t *cnt, unsigned smax, unsigned *z_out, unsigned *d_out)
{
    uint64_t N = 0;
    for (unsigned s = 0; s < smax; s++) N += cnt[s];
    unsigned zmax = (PB_SCALE - (smax - 1)) / 16;
    if (zmax > 255) zmax = 255;
    double zr = 256.0 * (double)cnt[0] / (double)(N ? N : 1);
    unsigned z = zr < 1 ? 1 : zr > zmax ? zmax : (unsigned)lround(zr);
    unsigned best_d = 0;
    double best = INFINITY;
    for (unsigned d = 0; d < 256; d += 8) {
        double b = table_bits(cnt, smax, z, d);
        if (b < best) { best = b; best_d = d; }
    }
    unsigned lo = best_d >= 7 ? best_d - 7 : 0, hi = best_d + 7 > 255 ? 255 : best_d + 7;
    for (unsigned d = lo; d <= hi; d++) {
        double b = table_bits(cnt, smax, z, d);
        if (b < best) { best = b; best_d = d; }
    }
    unsigned best_z = z;
    static const int dz[] = {-8, -4, -2, -1, 1, 2, 4, 8};
    for (size_t k = 0; k < sizeof dz / sizeof dz[0]; k++) {
        int zz = (int)z + dz[k];
        if (zz < 1 || zz > (int)zmax) continue;
        double b = table_bits(cnt, smax, (unsigned)zz, best_d);
        if (b < best) { best = b; best_z = (unsigned)zz; }
    }
    *z_out = best_z;
    *d_out = best_d;
}

/* An explicit table for cnt[0..smax) (SPEC.md 6.12: smax with bit 7 set): frequencies in
 * proportion to the counts, at least 1 where a count is, the rounding left to the most
 * frequent symbol; its coded bits, table included. */
static double explicit_table(const uint32_t *cnt, unsigned smax, uint16_t *f)
{
    uint64_t N = 0;
    unsigned top = 0;
    for (unsigned s = 0; s < smax; s++) {
        N += cnt[s];
        if (cnt[s] > cnt[top]) top = s;
    }
    int64_t sum = 0;
    for (unsigned s = 0; s < smax; s++) {
        int64_t v = cnt[s] ? (int64_t)((double)cnt[s] * PB_SCALE / (double)N + 0.5) : 0;
        if (cnt[s] && v < 1) v = 1;
        f[s] = (uint16_t)v;
        sum += v;
    }
    /* the most frequent symbol takes the difference; if that would leave it below its share
     * of one, take from the others in turn (only with many rare symbols) */
    int64_t diff = PB_SCALE - sum;
    while (f[top] + diff < 1) {
        for (unsigned s = 0; s < smax && f[top] + diff < 1; s++)
            if (s != top && f[s] > 1) { f[s]--; diff++; }
    }
    f[top] = (uint16_t)(f[top] + diff);
    double bits = 0;
    for (unsigned s = 0; s < smax; s++) {
        if (cnt[s]) bits += cnt[s] * (PB_SCALE_BITS - log2(f[s]));
        if (s + 1 < smax) bits += 8.0 * (f[s] < 128 ? 1 : f[s] < 16384 ? 2 : 3);
    }
    return bits;
}

/* Extra bits, least significant first from each byte's bit 0. */
typedef struct {
    sisr_buf *out;
    uint64_t acc;
    int cnt;
} bit_writer;

static void bits_put(bit_writer *w, uint64_t v, int n) /* n <= 60 */
{
    while (n > 0) {
        int take = n > 32 ? 32 : n;
        w->acc |= (v & ((UINT64_C(1) << take) - 1)) << w->cnt;
        w->cnt += take;
        v >>= take;
        n -= take;
        while (w->cnt >= 8) {
            sisr_buf_u8(w->out, (unsigned)(w->acc & 0xFF));
            w->acc >>= 8;
            w->cnt -= 8;
        }
    }
}

int sisri_pb_encode(const clip_desc *clip, const block_branch *br, const int *mode,
                    const int64_t *konst, const int64_t *r, const uint8_t *lvl, size_t n, sisr_buf *out)
{
    int C = clip->nchannels;
    int rc = write_branch(clip, br, n, out);
    if (rc) return rc;
    for (int c = 0; c < C; c += 2)
        sisr_buf_u8(out, (unsigned)mode[c] | (c + 1 < C ? (unsigned)mode[c + 1] << 4 : 0));
    for (int c = 0; c < C; c++)
        if (mode[c] == PRED_CONST) sisr_buf_svarint(out, konst[c]);
    /* the residuals' symbols and contexts, in decoding order, and the extra bits */
    size_t total = 0;
    for (int c = 0; c < C; c++) total += mode[c] == PRED_CONST ? 0 : n;
    uint8_t *sym = malloc(total ? total : 1), *ctx = malloc(total ? total : 1);
    unsigned char *rans = malloc(2 * total + 4 * PB_STATES);
    uint32_t (*cnt)[PB_SYMBOLS] = calloc(PB_CONTEXTS, sizeof *cnt);
    sisr_buf extra = {0};
    bit_writer bw = {&extra, 0, 0};
    rc = SISR_E_NOMEM;
    if (!sym || !ctx || !rans || !cnt) goto done;
    size_t i = 0;
    for (int c = 0; c < C; c++) {
        if (mode[c] == PRED_CONST) continue;
        int cls = kind_class(&clip->ch[c]);
        unsigned prev = PB_FIRST;
        for (size_t k = 0; k < n; k++, i++) {
            size_t o = (size_t)c * n + k;
            int e;
            uint64_t u = pb_zigzag(r[o]);
            unsigned s = pb_symbol(u, &e);
            ctx[i] = (uint8_t)pb_context(cls, lvl[o], prev);
            sym[i] = (uint8_t)s;
            cnt[ctx[i]][s]++;
            if (e) bits_put(&bw, u, e); /* (only the low e bits are taken) */
            prev = s;
        }
    }
    if (bw.cnt) sisr_buf_u8(&extra, (unsigned)bw.acc);
    /* the tables */
    uint16_t f[PB_CONTEXTS][PB_SYMBOLS], cum[PB_CONTEXTS][PB_SYMBOLS];
    for (int x = 0; x < PB_CONTEXTS; x++) {
        unsigned smax = 0;
        for (unsigned s = 0; s < PB_SYMBOLS; s++)
            if (cnt[x][s]) smax = s + 1;
        if (smax == 1) f[x][0] = PB_SCALE;
        if (smax >= 2) {
            unsigned z, d;
            uint16_t fe[PB_SYMBOLS];
            choose_table(cnt[x], smax, &z, &d);
            double par = table_bits(cnt[x], smax, z, d) + 16, ex = explicit_table(cnt[x], smax, fe);
            if (ex < par) {
                /* the table itself: smax with bit 7, the frequencies but the last */
                sisr_buf_u8(out, smax | PB_EXPLICIT);
                for (unsigned s = 0; s + 1 < smax; s++) sisr_buf_varint(out, fe[s]);
                memcpy(f[x], fe, smax * sizeof *fe);
            } else {
                sisr_buf_u8(out, smax);
                sisr_buf_u8(out, z);
                sisr_buf_u8(out, d);
                if (sisri_pb_table_freqs(smax, z, d, f[x]) != SISR_OK) { rc = SISR_E_GENERIC; goto done; }
            }
        } else {
            sisr_buf_u8(out, smax);
        }
        unsigned cu = 0;
        for (unsigned s = 0; s < smax; s++) {
            cum[x][s] = (uint16_t)cu;
            cu += f[x][s];
        }
    }
    /* rANS, last residual first, bytes from the end of the buffer towards its start */
    uint32_t st[PB_STATES];
    for (int j = 0; j < PB_STATES; j++) st[j] = PB_RANS_L;
    unsigned char *end = rans + 2 * total + 4 * PB_STATES, *p = end;
    for (size_t k = total; k-- > 0;) {
        int j = (int)(k & (PB_STATES - 1));
        uint32_t fs = f[ctx[k]][sym[k]], x = st[j];
        uint32_t xmax = ((PB_RANS_L >> PB_SCALE_BITS) << 8) * fs;
        while (x >= xmax) {
            *--p = (unsigned char)(x & 0xFF);
            x >>= 8;
        }
        st[j] = ((x / fs) << PB_SCALE_BITS) + (x % fs) + cum[ctx[k]][sym[k]];
    }
    for (int j = PB_STATES; j-- > 0;) {
        p -= 4;
        sisr_put_le32(p, st[j]);
    }
    sisr_buf_varint(out, (uint64_t)(end - p));
    sisr_buf_put(out, p, (size_t)(end - p));
    sisr_buf_put(out, extra.data, extra.len);
    rc = out->oom || extra.oom ? SISR_E_NOMEM : SISR_OK;
done:
    free(sym);
    free(ctx);
    free(rans);
    free(cnt);
    sisr_buf_free(&extra);
    return rc;
}
