/* rsb: resample + order-2 predictive baseline for BVH motion, and an error comparator.
 *
 *   rsb enc FILE RATE E EP TMPFILE   -> one stats line per kernel (catmull, natural)
 *        RATE = target fps (0 or >= native: no resampling); E = rotation bound (deg),
 *        EP = position bound (file units). Quantiser step 2E / 2EP.
 *   rsb cmp ORIG.bvh DEC.bvh          -> one stats line ("cmp")
 *
 * Stats line: tag frames channels bytes  nrot sumrot sumsqrot maxrot  nmov summov maxmov  npos sumpos maxpos
 * (nrot etc. are sample counts; "mov" = rotation channels whose unwrapped range > 1 deg).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <ctype.h>

typedef struct {
    int nch, nfr;
    double ft;
    char *isrot; /* 1 rot, 0 pos */
    double *v;   /* nfr x nch, frame-major */
} Bvh;

static char *slurp(const char *fn, long *len) {
    FILE *f = fopen(fn, "rb");
    if (!f) { perror(fn); exit(1); }
    fseek(f, 0, SEEK_END); *len = ftell(f); fseek(f, 0, SEEK_SET);
    char *b = malloc(*len + 1);
    if (fread(b, 1, *len, f) != (size_t)*len) { perror("read"); exit(1); }
    b[*len] = 0; fclose(f); return b;
}

static void load(const char *fn, Bvh *B) {
    long len; char *b = slurp(fn, &len);
    int cap = 64; B->nch = 0; B->isrot = malloc(cap);
    char *p = b, *tok;
    char *save = NULL;
    /* tokenise */
    tok = strtok_r(p, " \t\r\n", &save);
    while (tok) {
        if (!strcmp(tok, "CHANNELS")) {
            int n = atoi(strtok_r(NULL, " \t\r\n", &save));
            for (int i = 0; i < n; i++) {
                char *c = strtok_r(NULL, " \t\r\n", &save);
                if (B->nch >= cap) { cap *= 2; B->isrot = realloc(B->isrot, cap); }
                B->isrot[B->nch++] = strstr(c, "rotation") || strstr(c, "Rotation") ? 1 : 0;
            }
        } else if (!strcmp(tok, "MOTION")) break;
        tok = strtok_r(NULL, " \t\r\n", &save);
    }
    tok = strtok_r(NULL, " \t\r\n", &save); /* Frames: */
    B->nfr = atoi(strtok_r(NULL, " \t\r\n", &save));
    strtok_r(NULL, " \t\r\n", &save); /* Frame */
    strtok_r(NULL, " \t\r\n", &save); /* Time: */
    B->ft = atof(strtok_r(NULL, " \t\r\n", &save));
    long n = (long)B->nfr * B->nch;
    B->v = malloc(sizeof(double) * n);
    for (long i = 0; i < n; i++) {
        tok = strtok_r(NULL, " \t\r\n", &save);
        if (!tok) { fprintf(stderr, "%s: short motion (%ld of %ld)\n", fn, i, n); exit(1); }
        B->v[i] = strtod(tok, NULL);
    }
    free(b);
}

/* x: n values (stride 1). np.unwrap in degrees (period 360, discont 180). */
static void unwrap(double *x, int n) {
    double corr = 0, prev = x[0];
    for (int i = 1; i < n; i++) {
        double d = x[i] - prev;
        double dd = fmod(d + 180.0, 360.0); if (dd < 0) dd += 360.0; dd -= 180.0;
        if (dd == -180.0 && d > 0) dd = 180.0;
        double c = dd - d;
        if (fabs(d) < 180.0) c = 0;
        prev = x[i];
        corr += c;
        x[i] += corr;
    }
}

static double wraperr(double a, double b) {
    double d = fmod(fabs(a - b), 360.0);
    return d > 180.0 ? 360.0 - d : d;
}

/* Catmull-Rom evaluation at fractional knot position u over knots p[0..m-1] */
static double cr_at(const double *p, int m, double u) {
    if (m == 1) return p[0];
    int j = (int)floor(u);
    if (j < 0) j = 0;
    if (j > m - 2) j = m - 2;
    double t = u - j;
    double p1 = p[j], p2 = p[j + 1];
    double p0 = j > 0 ? p[j - 1] : 2 * p1 - p2;
    double p3 = j + 2 < m ? p[j + 2] : 2 * p2 - p1;
    double t2 = t * t, t3 = t2 * t;
    return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
}

/* natural cubic spline second derivatives, uniform unit spacing */
static void nat_m(const double *p, int m, double *M) {
    for (int i = 0; i < m; i++) M[i] = 0;
    if (m < 3) return;
    int n = m - 2; /* unknowns M[1..m-2] */
    double *c = malloc(sizeof(double) * n), *d = malloc(sizeof(double) * n);
    for (int i = 0; i < n; i++) {
        double r = 6.0 * (p[i + 2] - 2 * p[i + 1] + p[i]);
        double b = 4.0;
        if (i == 0) { c[i] = 1.0 / b; d[i] = r / b; }
        else { double w = b - c[i - 1]; c[i] = 1.0 / w; d[i] = (r - d[i - 1]) / w; }
    }
    M[n] = d[n - 1];
    for (int i = n - 2; i >= 0; i--) M[i + 1] = d[i] - c[i] * M[i + 2];
    free(c); free(d);
}
static double nat_at(const double *p, const double *M, int m, double u) {
    if (m == 1) return p[0];
    int j = (int)floor(u);
    if (j < 0) j = 0;
    if (j > m - 2) j = m - 2;
    double t = u - j, s = 1 - t;
    return s * p[j] + t * p[j + 1] + ((s * s * s - s) * M[j] + (t * t * t - t) * M[j + 1]) / 6.0;
}

typedef struct { double nrot, sumrot, sqrot, maxrot, nmov, summov, maxmov, npos, sumpos, maxpos; } Stats;

static void addstats(Stats *S, const Bvh *B, const double *rawch /*orig raw chan*/, const double *dec, int c, int mov) {
    for (int i = 0; i < B->nfr; i++) {
        double a = rawch[i], b = dec[i];
        if (B->isrot[c]) {
            double e = wraperr(a, b);
            S->nrot++; S->sumrot += e; S->sqrot += e * e; if (e > S->maxrot) S->maxrot = e;
            if (mov) { S->nmov++; S->summov += e; if (e > S->maxmov) S->maxmov = e; }
        } else {
            double e = fabs(a - b);
            S->npos++; S->sumpos += e; if (e > S->maxpos) S->maxpos = e;
        }
    }
}
static void prstats(const char *tag, const Bvh *B, long bytes, const Stats *S) {
    printf("%s %d %d %ld  %.0f %.9g %.9g %.9g  %.0f %.9g %.9g  %.0f %.9g %.9g\n", tag, B->nfr, B->nch, bytes,
           S->nrot, S->sumrot, S->sqrot, S->maxrot, S->nmov, S->summov, S->maxmov, S->npos, S->sumpos, S->maxpos);
}

static void chan(const Bvh *B, int c, double *out) { for (int i = 0; i < B->nfr; i++) out[i] = B->v[(long)i * B->nch + c]; }

static int is_moving(const Bvh *B, int c, double *tmp) {
    if (!B->isrot[c]) return 0;
    chan(B, c, tmp); unwrap(tmp, B->nfr);
    double lo = tmp[0], hi = tmp[0];
    for (int i = 1; i < B->nfr; i++) { if (tmp[i] < lo) lo = tmp[i]; if (tmp[i] > hi) hi = tmp[i]; }
    return hi - lo > 1.0;
}

static unsigned char *obuf; static long olen, ocap;
static void put_varint(unsigned long long z) {
    while (1) {
        if (olen + 16 > ocap) { ocap = ocap * 2 + 1024; obuf = realloc(obuf, ocap); }
        unsigned char byte = z & 0x7f; z >>= 7;
        if (z) { obuf[olen++] = byte | 0x80; } else { obuf[olen++] = byte; break; }
    }
}

int main(int argc, char **argv) {
    if (argc >= 4 && !strcmp(argv[1], "cmp")) {
        Bvh A, D; load(argv[2], &A); load(argv[3], &D);
        if (A.nfr != D.nfr || A.nch != D.nch) { fprintf(stderr, "shape mismatch %d/%d %d/%d\n", A.nfr, D.nfr, A.nch, D.nch); return 1; }
        Stats S = {0};
        double *r = malloc(sizeof(double) * A.nfr), *d = malloc(sizeof(double) * A.nfr), *t = malloc(sizeof(double) * A.nfr);
        for (int c = 0; c < A.nch; c++) {
            int mov = is_moving(&A, c, t);
            chan(&A, c, r); chan(&D, c, d);
            addstats(&S, &A, r, d, c, mov);
        }
        prstats("cmp", &A, 0, &S);
        return 0;
    }
    if (argc < 7 || strcmp(argv[1], "enc")) { fprintf(stderr, "usage: rsb enc FILE RATE E EP TMP | rsb cmp A B\n"); return 2; }
    Bvh B; load(argv[2], &B);
    double rate = atof(argv[3]), E = atof(argv[4]), EP = atof(argv[5]);
    const char *tmpf = argv[6];
    double native = 1.0 / B.ft;
    int N = B.nfr;
    double s = 1.0; int M = N;
    if (rate > 0 && rate < native * 0.999 && N > 2) {
        double s0 = native / rate;
        M = (int)ceil((N - 1) / s0 - 1e-9) + 1;
        if (M < 2) M = 2;
        s = (double)(N - 1) / (M - 1);
    }
    double *raw = malloc(sizeof(double) * N), *x = malloc(sizeof(double) * N);
    double *k = malloc(sizeof(double) * M), *dq = malloc(sizeof(double) * M), *Mm = malloc(sizeof(double) * M);
    double *rec1 = malloc(sizeof(double) * N), *rec2 = malloc(sizeof(double) * N);
    Stats S1 = {0}, S2 = {0};
    for (int c = 0; c < B.nch; c++) {
        chan(&B, c, raw); memcpy(x, raw, sizeof(double) * N);
        int mov = 0;
        if (B.isrot[c]) {
            unwrap(x, N);
            double lo = x[0], hi = x[0];
            for (int i = 1; i < N; i++) { if (x[i] < lo) lo = x[i]; if (x[i] > hi) hi = x[i]; }
            mov = hi - lo > 1.0;
        }
        /* downsample (Catmull-Rom on the original grid at knot positions j*s) */
        if (M == N) memcpy(k, x, sizeof(double) * N);
        else for (int j = 0; j < M; j++) k[j] = cr_at(x, N, j * s);
        /* order-2 predictive quantiser on decoded values */
        double step = 2.0 * (B.isrot[c] ? E : EP);
        for (int j = 0; j < M; j++) {
            double pred = j == 0 ? 0.0 : j == 1 ? dq[0] : 2 * dq[j - 1] - dq[j - 2];
            long long q = llround((k[j] - pred) / step);
            dq[j] = pred + (double)q * step;
            unsigned long long z = q >= 0 ? (unsigned long long)q << 1 : ((unsigned long long)(-q) << 1) - 1;
            put_varint(z);
        }
        /* upsample back */
        if (M == N) { memcpy(rec1, dq, sizeof(double) * N); memcpy(rec2, dq, sizeof(double) * N); }
        else {
            nat_m(dq, M, Mm);
            for (int i = 0; i < N; i++) {
                double u = i / s;
                rec1[i] = cr_at(dq, M, u);
                rec2[i] = nat_at(dq, Mm, M, u);
            }
        }
        addstats(&S1, &B, raw, rec1, c, mov);
        addstats(&S2, &B, raw, rec2, c, mov);
    }
    FILE *f = fopen(tmpf, "wb"); fwrite(obuf, 1, olen, f); fclose(f);
    char cmd[4096]; snprintf(cmd, sizeof cmd, "zstd -19 -q -c < '%s'", tmpf);
    FILE *pz = popen(cmd, "r"); long bytes = 0; char buf[65536]; size_t r;
    while ((r = fread(buf, 1, sizeof buf, pz)) > 0) bytes += r;
    pclose(pz); remove(tmpf);
    prstats("catmull", &B, bytes, &S1);
    prstats("natural", &B, bytes, &S2);
    fprintf(stderr, "%s M=%d s=%.4f raw_varint=%ld\n", argv[2], M, s, olen);
    return 0;
}
