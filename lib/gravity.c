/*
 * gravity.c - spherical-harmonic gravity field: parsing (plain "n m C S"
 * and ICGEM lines), the embedded EIGEN-6S copy, its time-variable terms
 * evaluated at an epoch (Foerste et al. 2011; Barthelmes & Foerste 2011),
 * potential, acceleration and gravity gradient in ITRS.
 *
 * Method: the Cunningham (1970) / Montenbruck & Gill (2000, sec. 3.2)
 * solid harmonics V_nm + i W_nm = (R/r)^(n+1) P_nm(sin phi) e^(i m lambda),
 * here fully normalised (E_nm below, the normalisation of the
 * coefficients moved onto the functions so that C_nm E_nm keeps its size),
 * built by recursions in Cartesian coordinates.  No latitude or longitude
 * appears, so nothing is singular at the poles, and the normalised
 * recursion neither overflows nor underflows at the degrees used here.
 *
 * Derivatives: with D+ = d/dx + i d/dy, D- = d/dx - i d/dy and d/dz, each
 * E_nm is mapped onto one harmonic of degree n+1 (Cunningham's relations):
 *   R D+ E_nm = alpha_nm E_n+1,m+1,  R D- E_nm = lambda_nm E_n+1,m-1,
 *   R dz E_nm = gamma_nm E_n+1,m,    with E_n,-k = conj(E_n,k).
 * Then d/dx = (D+ + D-)/2, d/dy = (D+ - D-)/(2i), and the second
 * derivatives follow by applying the same relations twice
 * (D+ D- = -dzz by Laplace's equation), so the gradient is analytic and
 * costs one more degree of recursion.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/selfcal.h"
#include "gravity_rows.h"

/* the table generated from data/gravity/ by cmake/EmbedGravity.cmake */
extern const sc_gravity_row sc_eigen6s_rows[];
extern const int sc_eigen6s_count, sc_eigen6s_nmax;
extern const double sc_eigen6s_gm_m3_s2, sc_eigen6s_re_m;

/* harmonics are needed to degree nmax + 2 (gradient) */
#define HMAX (SC_GRAVITY_NMAX + 2)
/* sqrt(k) for k up to 2 * HMAX + 3 (factor (2n+3) at n = HMAX) */
#define SQ_N (2 * HMAX + 4)
/* longest coefficient line accepted by the parser, characters */
#define LINE_MAX_CHARS 256

typedef struct {
    double re, im;
} cx;

/* solid harmonics E_nm = v + i w, 0 <= m <= n <= nd, m <= md */
typedef struct {
    int nd, md;
    double v[HMAX + 1][HMAX + 1], w[HMAX + 1][HMAX + 1];
    double sq[SQ_N], rs[SQ_N];   /* sqrt(k), 1/sqrt(k) */
    double sqp[SQ_N];            /* sqrt(k (k+1)) */
    double cn[HMAX + 1];         /* sqrt((2n+1)/(2n+3)) */
} harm;

/* ------------------------------------------------------------------------ */
/* parsing and evaluation of the time-variable terms */

/* distinct periods of acos/asin terms a field may have */
#define MAX_PERIODS 4
/* tokens on one line: key L M C S sC sS arg, one more to detect excess */
#define MAX_TOKENS 9

/* bits of builder.seen[n][m] */
#define SEEN_BASE 1u  /* gfc, gfct or "n m C S" */
#define SEEN_GFCT 2u  /* ... and it was a gfct */
#define SEEN_TRND 4u
/* then bit 3 + 2k: acos of period k, bit 4 + 2k: asin of period k */

/* a field being built, line by line (or row by row from the table) */
typedef struct {
    sc_gravity_field f;
    unsigned short seen[SC_GRAVITY_NMAX + 1][SC_GRAVITY_NMAX + 1];
    int nmax, nfound;
    int tv;            /* evaluate the time-variable terms at t */
    sc_epoch t;
    int have_t0;
    double t0_date;    /* yyyymmdd */
    int t0_sod;        /* s of the day, TT */
    double dt_y;       /* (t - t0) / SC_GRAVITY_YEAR_S, once t0 is known */
    int nper;
    double per[MAX_PERIODS];
} builder;

static void
field_clear(sc_gravity_field *g)
{
    memset(g, 0, sizeof *g);
    /* C00 = 1 by definition of GM; a "0 0" line may still override it */
    g->c[0][0] = 1.0;
}

static void
builder_init(builder *b, int nmax, int tv, sc_epoch t)
{
    memset(b, 0, sizeof *b);
    field_clear(&b->f);
    b->nmax = nmax;
    b->tv = tv;
    b->t = t;
    if (tv) {
        b->f.time_variable = 1;
        b->f.epoch = t;
    }
}

/* t0 of a gfct line, date yyyymmdd and second of the day in TT, as a TAI
 * epoch; 0 if valid */
static int
icgem_epoch(double date, int sod, sc_epoch *e)
{
    double djm0, djm;
    long ymd;
    if (!(date >= 10000101.0 && date <= 99991231.0) || date != floor(date) ||
        sod < 0 || sod >= 86400)
        return -1;
    ymd = (long)date;
    if (eraCal2jd((int)(ymd / 10000), (int)(ymd / 100 % 100), (int)(ymd % 100), &djm0, &djm))
        return -1;
    /* djm: MJD at 0h; sc_epoch counts from MJD 51544.0 */
    e->s = ((int64_t)djm - 51544) * 86400 + sod;
    e->f = 0.0;
    *e = sc_time_add(*e, -SC_TT_TAI_S);
    return 0;
}

/* index of period p in b->per, added if new; -1 if not positive or too many */
static int
period_index(builder *b, double p)
{
    int k;
    if (!(p > 0.0) || !isfinite(p))
        return -1;
    for (k = 0; k < b->nper; k++)
        if (b->per[k] == p)
            return k;
    if (b->nper == MAX_PERIODS)
        return -1;
    b->per[b->nper] = p;
    return b->nper++;
}

/*
 * one term (a line of the text or a row of the table) into b; 0 ok, -1 a
 * bad term.  The terms of one (n, m) are added in the order they come,
 * G = gfct + trnd dt + acos cos(..) + asin sin(..) ..., so that the parser
 * and the table give the same bits.
 */
static int
add_term(builder *b, int key, int n, int m, double c, double s, double arg, int sod)
{
    unsigned bits;
    int k = 0;
    double x;
    if (n < 0 || m < 0 || m > n || !isfinite(c) || !isfinite(s) || (m == 0 && s != 0.0))
        return -1;
    if (key == SC_GROW_GFCT) {
        if (!b->have_t0) {
            sc_epoch t0;
            if (icgem_epoch(arg, sod, &t0))
                return -1;
            b->have_t0 = 1;
            b->t0_date = arg;
            b->t0_sod = sod;
            if (b->tv)
                b->dt_y = sc_time_diff(b->t, t0) / SC_GRAVITY_YEAR_S;
        } else if (arg != b->t0_date || sod != b->t0_sod) {
            return -1; /* one reference epoch per field */
        }
    } else if (key == SC_GROW_ACOS || key == SC_GROW_ASIN) {
        if ((k = period_index(b, arg)) < 0)
            return -1;
    } else if (key != SC_GROW_GFC && key != SC_GROW_TRND) {
        return -1;
    }
    if (n > b->nmax)
        return 0;
    bits = b->seen[n][m];
    switch (key) {
    case SC_GROW_GFC:
    case SC_GROW_GFCT:
        if (bits & SEEN_BASE)
            return -1;
        bits |= SEEN_BASE | (key == SC_GROW_GFCT ? SEEN_GFCT : 0u);
        b->f.c[n][m] = c;
        b->f.s[n][m] = s;
        if (n > b->nfound)
            b->nfound = n;
        break;
    case SC_GROW_TRND:
        if (!(bits & SEEN_GFCT) || (bits & SEEN_TRND))
            return -1;
        bits |= SEEN_TRND;
        if (b->tv) {
            b->f.c[n][m] += c * b->dt_y;
            b->f.s[n][m] += s * b->dt_y;
        }
        break;
    default: /* ACOS, ASIN */
    {
        unsigned bit = 1u << (3 + 2 * k + (key == SC_GROW_ASIN));
        if (!(bits & SEEN_GFCT) || (bits & bit))
            return -1;
        bits |= bit;
        if (b->tv) {
            x = SC_2PI * b->dt_y / arg;
            x = key == SC_GROW_ACOS ? cos(x) : sin(x);
            b->f.c[n][m] += c * x;
            b->f.s[n][m] += s * x;
        }
        break;
    }
    }
    b->seen[n][m] = (unsigned short)bits;
    return 0;
}

/* a number after keyword in a comment line; 0 if found */
static int
comment_value(const char *line, const char *key, double *x)
{
    const char *p = strstr(line, key);
    char *end;
    double v;
    if (!p)
        return -1;
    p += strlen(key);
    if (*p != ' ' && *p != '\t')
        return -1;
    v = strtod(p, &end);
    if (end == p || !isfinite(v) || v <= 0.0)
        return -1;
    *x = v;
    return 0;
}

/* a whole token as a non-negative integer up to 100000; 0 if valid */
static int
tok_int(const char *t, int *v)
{
    char *end;
    long x = strtol(t, &end, 10);
    if (end == t || *end != '\0' || x < 0 || x > 100000)
        return -1;
    *v = (int)x;
    return 0;
}

/* a whole token as a finite number, Fortran 'D' exponents accepted (the
 * token is modified); 0 if valid */
static int
tok_num(char *t, double *v)
{
    char *q, *end;
    for (q = t; *q; q++)
        if (*q == 'd' || *q == 'D')
            *q = 'e';
    *v = strtod(t, &end);
    return end == t || *end != '\0' || !isfinite(*v) ? -1 : 0;
}

/* an ICGEM t0, yyyymmdd or yyyymmdd.hhmm (yyyymmdd alone: 12:00), as the
 * table carries it: date and second of the day; 0 if well formed */
static int
tok_date(const char *t, double *date, int *sod)
{
    long ymd = 0;
    int i;
    for (i = 0; i < 8; i++) {
        if (t[i] < '0' || t[i] > '9')
            return -1;
        ymd = 10 * ymd + (t[i] - '0');
    }
    if (t[8] == '\0') {
        *sod = 43200;
    } else {
        if (t[8] != '.')
            return -1;
        for (i = 9; i < 13; i++)
            if (t[i] < '0' || t[i] > '9')
                return -1;
        if (t[13] != '\0')
            return -1;
        /* minutes above 59 allowed: Orekit reads 20041226.0060 (EIGEN-6S4) */
        *sod = ((t[9] - '0') * 10 + (t[10] - '0')) * 3600 + ((t[11] - '0') * 10 + (t[12] - '0')) * 60;
    }
    *date = (double)ymd;
    return 0;
}

/* blank-separated tokens of buf (modified); their number, MAX_TOKENS if
 * there are more than MAX_TOKENS - 1 */
static int
tokenize(char *buf, char *tok[MAX_TOKENS])
{
    int k = 0;
    char *p = buf;
    for (;;) {
        p += strspn(p, " \t");
        if (*p == '\0' || k == MAX_TOKENS)
            return k;
        tok[k++] = p;
        p += strcspn(p, " \t");
        if (*p != '\0')
            *p++ = '\0';
    }
}

/* the key of an ICGEM data line, -1 if unknown */
static int
icgem_key(const char *t)
{
    static const struct {
        const char *name;
        int key;
    } keys[] = {{"gfc", SC_GROW_GFC},   {"gfct", SC_GROW_GFCT}, {"trnd", SC_GROW_TRND},
                {"dot", SC_GROW_TRND},  {"acos", SC_GROW_ACOS}, {"asin", SC_GROW_ASIN}};
    size_t i;
    for (i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (strcmp(t, keys[i].name) == 0)
            return keys[i].key;
    return -1;
}

/* one line (NUL-terminated, no newline) into b; 0 ok, -1 parse error */
static int
parse_line(builder *b, char *buf)
{
    char *tok[MAX_TOKENS];
    char *p = buf + strspn(buf, " \t");
    int nt, key = SC_GROW_GFC, n, m, extra, sod = 0, i;
    double c, s, arg = 0.0, sig;
    if (*p == '\0')
        return 0;
    if (*p == '#') {
        comment_value(p, "earth_gravity_constant", &b->f.gm_m3_s2);
        comment_value(p, "radius", &b->f.re_m);
        return 0;
    }
    nt = tokenize(p, tok);
    if ((tok[0][0] >= 'a' && tok[0][0] <= 'z') || (tok[0][0] >= 'A' && tok[0][0] <= 'Z')) {
        /* ICGEM: key L M C S [sC sS] [arg] */
        if ((key = icgem_key(tok[0])) < 0 || nt < 5)
            return -1;
        extra = nt - 5;
        if (key == SC_GROW_GFCT || key == SC_GROW_ACOS || key == SC_GROW_ASIN) {
            if (extra != 1 && extra != 3)
                return -1;
            if (key == SC_GROW_GFCT ? tok_date(tok[nt - 1], &arg, &sod) : tok_num(tok[nt - 1], &arg))
                return -1;
            extra--;
        } else if (extra != 0 && extra != 2) {
            return -1;
        }
        for (i = 0; i < extra; i++)
            if (tok_num(tok[5 + i], &sig))
                return -1;
        if (tok_int(tok[1], &n) || tok_int(tok[2], &m) || tok_num(tok[3], &c) || tok_num(tok[4], &s))
            return -1;
    } else {
        /* n m C S */
        if (nt != 4 || tok_int(tok[0], &n) || tok_int(tok[1], &m) || tok_num(tok[2], &c) ||
            tok_num(tok[3], &s))
            return -1;
    }
    return add_term(b, key, n, m, c, s, arg, sod);
}

static int
parse_text(sc_gravity_field *g, const char *text, int nmax, int tv, sc_epoch t, int *bad_line)
{
    static const sc_epoch zero = {0, 0.0};
    builder b;
    char buf[LINE_MAX_CHARS + 1];
    const char *p = text;
    int line = 0;
    if (!g || !text || nmax < 0 || nmax > SC_GRAVITY_NMAX || !isfinite(t.f))
        return SC_EINVAL;
    builder_init(&b, nmax, tv, tv ? t : zero);
    while (*p) {
        size_t len = strcspn(p, "\n");
        line++;
        if (len > LINE_MAX_CHARS)
            goto bad;
        memcpy(buf, p, len);
        buf[len] = '\0';
        if (len > 0 && buf[len - 1] == '\r')
            buf[len - 1] = '\0';
        if (parse_line(&b, buf))
            goto bad;
        p += len + (p[len] == '\n');
    }
    if (b.f.gm_m3_s2 <= 0.0 || b.f.re_m <= 0.0) {
        line = 0; /* the header is missing, not one line */
        goto bad;
    }
    b.f.nmax = b.nfound;
    *g = b.f;
    return SC_OK;
bad:
    if (bad_line)
        *bad_line = line;
    return SC_EPARSE;
}

int
sc_gravity_field_parse_at(sc_gravity_field *g, const char *text, int nmax, sc_epoch t,
                          int *bad_line)
{
    return parse_text(g, text, nmax, 1, t, bad_line);
}

int
sc_gravity_field_parse(sc_gravity_field *g, const char *text, int nmax, int *bad_line)
{
    static const sc_epoch zero = {0, 0.0};
    return parse_text(g, text, nmax, 0, zero, bad_line);
}

static int
eigen6s(sc_gravity_field *g, int nmax, int tv, sc_epoch t)
{
    static const sc_epoch zero = {0, 0.0};
    builder b;
    int k;
    if (!g || nmax < 0 || nmax > SC_GRAVITY_NMAX || nmax > sc_eigen6s_nmax || !isfinite(t.f))
        return SC_EINVAL;
    builder_init(&b, nmax, tv, tv ? t : zero);
    for (k = 0; k < sc_eigen6s_count; k++) {
        const sc_gravity_row *r = &sc_eigen6s_rows[k];
        /* the build checked the text; a failure here is a corrupt table */
        if (add_term(&b, r->key, r->n, r->m, r->c, r->s, r->arg, r->sod))
            return SC_EPARSE;
    }
    b.f.nmax = nmax;
    b.f.gm_m3_s2 = sc_eigen6s_gm_m3_s2;
    b.f.re_m = sc_eigen6s_re_m;
    *g = b.f;
    return SC_OK;
}

int
sc_gravity_field_eigen6s_at(sc_gravity_field *g, int nmax, sc_epoch t)
{
    return eigen6s(g, nmax, 1, t);
}

int
sc_gravity_field_eigen6s(sc_gravity_field *g, int nmax)
{
    static const sc_epoch zero = {0, 0.0};
    return eigen6s(g, nmax, 0, zero);
}

/* ------------------------------------------------------------------------ */
/* harmonics */

static void
harm_sqrt_tables(harm *h)
{
    int k, kmax = 2 * h->nd + 4;
    h->sq[0] = h->rs[0] = 0.0;
    for (k = 1; k <= kmax && k < SQ_N; k++) {
        h->sq[k] = sqrt((double)k);
        h->rs[k] = 1.0 / h->sq[k];
    }
    for (k = 0; k < kmax && k + 1 < SQ_N; k++)
        h->sqp[k] = h->sq[k] * h->sq[k + 1];
    for (k = 0; k <= h->nd && 2 * k + 3 < SQ_N; k++)
        h->cn[k] = h->sq[2 * k + 1] * h->rs[2 * k + 3];
}

/*
 * Normalised recursions (Holmes & Featherstone 2002 eqs. 11-13 in their
 * solid-harmonic form), u = r / R, rho = 1/|u|^2:
 *   E_00 = 1/|u|
 *   E_mm = sqrt(k (2m+1)/(2m)) rho (ux + i uy) E_m-1,m-1    (k = 2 for m = 1)
 *   E_nm = a_nm uz rho E_n-1,m - b_nm rho E_n-2,m
 *   a_nm = sqrt((2n-1)(2n+1)/((n-m)(n+m)))
 *   b_nm = sqrt((2n+1)(n+m-1)(n-m-1)/((2n-3)(n+m)(n-m)))
 */
static void
harm_fill(harm *h, const double u[3])
{
    const double *sq = h->sq, *rs = h->rs;
    double rho = 1.0 / (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    double zr = u[2] * rho;
    int n, m;
    h->v[0][0] = sqrt(rho);
    h->w[0][0] = 0.0;
    for (m = 0; m <= h->md; m++) {
        if (m > 0) {
            double f = sq[2 * m + 1] * rs[2 * m] * (m == 1 ? sq[2] : 1.0) * rho;
            double pv = h->v[m - 1][m - 1], pw = h->w[m - 1][m - 1];
            h->v[m][m] = f * (u[0] * pv - u[1] * pw);
            h->w[m][m] = f * (u[0] * pw + u[1] * pv);
        }
        if (m + 1 <= h->nd) {
            double a = sq[2 * m + 3]; /* a_m+1,m = sqrt(2m+3) */
            h->v[m + 1][m] = a * zr * h->v[m][m];
            h->w[m + 1][m] = a * zr * h->w[m][m];
        }
        for (n = m + 2; n <= h->nd; n++) {
            double a = sq[2 * n - 1] * sq[2 * n + 1] * rs[n - m] * rs[n + m];
            double b = sq[2 * n + 1] * sq[n + m - 1] * sq[n - m - 1] * rs[2 * n - 3]
                       * rs[n + m] * rs[n - m];
            h->v[n][m] = a * zr * h->v[n - 1][m] - b * rho * h->v[n - 2][m];
            h->w[n][m] = a * zr * h->w[n - 1][m] - b * rho * h->w[n - 2][m];
        }
    }
}

/* E_n,m for m >= -2, with E_n,-k = conj(E_n,k) */
static cx
harm_get(const harm *h, int n, int m)
{
    cx e;
    int k = abs(m);
    e.re = h->v[n][k];
    e.im = m < 0 ? -h->w[n][k] : h->w[n][k];
    return e;
}

/* raising: R D+ E_nm = alpha E_n+1,m+1 (m >= 0) */
static double
f_raise(const harm *h, int n, int m)
{
    double f = -h->cn[n] * h->sqp[n + m + 1];
    return m == 0 ? f * h->rs[2] : f;
}

/* lowering: R D- E_nm = lambda E_n+1,m-1 (m >= 1); for m <= 0 it is the
 * conjugate of raising E_n,|m|, because D- conj(f) = conj(D+ f) */
static double
f_lower(const harm *h, int n, int m)
{
    if (m <= 0)
        return f_raise(h, n, -m);
    return h->cn[n] * h->sqp[n - m + 1] * (m == 1 ? h->sq[2] : 1.0);
}

/* R dz E_nm = gamma E_n+1,m */
static double
f_z(const harm *h, int n, int m)
{
    int k = abs(m);
    return -h->cn[n] * h->sq[n + k + 1] * h->sq[n - k + 1];
}

/* w * f * E_n,m */
static cx
term(cx w, double f, cx e)
{
    cx t;
    t.re = f * (w.re * e.re - w.im * e.im);
    t.im = f * (w.re * e.im + w.im * e.re);
    return t;
}

/* ------------------------------------------------------------------------ */
/* evaluation */

static int
check_args(const sc_gravity_field *g, int nmax, int mmax, const double r[3])
{
    double rr;
    if (!g || !r || nmax < 0 || nmax > g->nmax || nmax > SC_GRAVITY_NMAX || mmax < 0)
        return SC_EINVAL;
    if (!(g->gm_m3_s2 > 0.0) || !(g->re_m > 0.0) || !isfinite(g->gm_m3_s2)
        || !isfinite(g->re_m))
        return SC_EINVAL;
    if (!isfinite(r[0]) || !isfinite(r[1]) || !isfinite(r[2]))
        return SC_EINVAL;
    /* well inside the body the series means nothing and (R/r)^n explodes */
    rr = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (!(rr >= 0.5 * g->re_m))
        return SC_EINVAL;
    return SC_OK;
}

static void
harm_setup(harm *h, const sc_gravity_field *g, int nd, int md, const double r[3])
{
    double u[3];
    int i;
    for (i = 0; i < 3; i++)
        u[i] = r[i] / g->re_m;
    h->nd = nd;
    h->md = md < nd ? md : nd;
    harm_sqrt_tables(h);
    harm_fill(h, u);
}

int
sc_gravity_field_potential(const sc_gravity_field *g, int nmax, int mmax,
                           const double r_itrs_m[3], double *u)
{
    harm h;
    double sum = 0.0;
    int n, m, st = check_args(g, nmax, mmax, r_itrs_m);
    if (st || !u)
        return st ? st : SC_EINVAL;
    if (mmax > nmax)
        mmax = nmax;
    harm_setup(&h, g, nmax, mmax, r_itrs_m);
    /* small terms first, central term last */
    for (n = nmax; n >= 0; n--)
        for (m = (n < mmax ? n : mmax); m >= 0; m--)
            sum += g->c[n][m] * h.v[n][m] + g->s[n][m] * h.w[n][m];
    *u = g->gm_m3_s2 / g->re_m * sum;
    return SC_OK;
}

/* first derivatives of Re(w E_nm), times R: adds to s[3] */
static void
add_first(const harm *h, cx w, int n, int m, double s[3])
{
    cx tp = term(w, f_raise(h, n, m), harm_get(h, n + 1, m + 1));
    cx tm = term(w, f_lower(h, n, m), harm_get(h, n + 1, m - 1));
    cx tz = term(w, f_z(h, n, m), harm_get(h, n + 1, m));
    s[0] += 0.5 * (tp.re + tm.re);
    s[1] += 0.5 * (tp.im - tm.im);
    s[2] += tz.re;
}

/*
 * second derivatives of Re(w E_nm), times R^2: adds to s[6] = xx, xy, xz,
 * yy, yz, zz.  With c++ = w D+D+ E etc.:
 *   xx = Re(c++ + c--)/4 - Re(czz)/2,  yy = -Re(c++ + c--)/4 - Re(czz)/2,
 *   xy = Im(c++ - c--)/4, xz = Re(c+z + c-z)/2, yz = Im(c+z - c-z)/2,
 *   zz = Re(czz).
 */
static void
add_second(const harm *h, cx w, int n, int m, double s[6])
{
    double fz = f_z(h, n, m);
    cx cpp = term(w, f_raise(h, n, m) * f_raise(h, n + 1, m + 1), harm_get(h, n + 2, m + 2));
    cx cmm = term(w, f_lower(h, n, m) * f_lower(h, n + 1, m - 1), harm_get(h, n + 2, m - 2));
    cx czz = term(w, fz * f_z(h, n + 1, m), harm_get(h, n + 2, m));
    cx cpz = term(w, fz * f_raise(h, n + 1, m), harm_get(h, n + 2, m + 1));
    cx cmz = term(w, fz * f_lower(h, n + 1, m), harm_get(h, n + 2, m - 1));
    double q = 0.25 * (cpp.re + cmm.re);
    s[0] += q - 0.5 * czz.re;
    s[1] += 0.25 * (cpp.im - cmm.im);
    s[2] += 0.5 * (cpz.re + cmz.re);
    s[3] += -q - 0.5 * czz.re;
    s[4] += 0.5 * (cpz.im - cmz.im);
    s[5] += czz.re;
}

/*
 * The terms m >= 2 of degree n: add_first (and add_second when s2) with
 * every harmonic of order >= 0 and no factor of m = 0 or 1, written out
 * with the sums in registers (the inner loop of a full field: a sum held
 * in memory made it latency-bound).
 */
static void
degree_m2(const harm *h, const sc_gravity_field *g, int n, int mt, double s1[3], double s2[6])
{
    const double *sq = h->sq, *sqp = h->sqp, *cr = g->c[n], *sr = g->s[n];
    const double *v1 = h->v[n + 1], *w1 = h->w[n + 1];
    double c0 = h->cn[n], x = 0.0, y = 0.0, z = 0.0;
    int m;
    for (m = mt; m >= 2; m--) {
        double wr = cr[m], wi = -sr[m];
        double fr = -sqp[n + m + 1], fl = sqp[n - m + 1], fz = -sq[n + m + 1] * sq[n - m + 1];
        double pr = wr * v1[m + 1] - wi * w1[m + 1], pi = wr * w1[m + 1] + wi * v1[m + 1];
        double mr = wr * v1[m - 1] - wi * w1[m - 1], mi = wr * w1[m - 1] + wi * v1[m - 1];
        x += fr * pr + fl * mr;
        y += fr * pi - fl * mi;
        z += fz * (wr * v1[m] - wi * w1[m]);
    }
    s1[0] += 0.5 * c0 * x;
    s1[1] += 0.5 * c0 * y;
    s1[2] += c0 * z;
    if (s2) {
        const double *v2 = h->v[n + 2], *w2 = h->w[n + 2];
        double c1 = h->cn[n + 1], q = 0.0, xy = 0.0, xz = 0.0, yz = 0.0, zz = 0.0;
        for (m = mt; m >= 2; m--) {
            double wr = cr[m], wi = -sr[m];
            double fz = -sq[n + m + 1] * sq[n - m + 1];
            double fpp = sqp[n + m + 1] * sqp[n + m + 3];
            double fmm = sqp[n - m + 1] * sqp[n - m + 3] * (m == 2 ? sq[2] : 1.0);
            double fzz = -fz * sq[n + m + 2] * sq[n - m + 2];
            double fpz = -fz * sqp[n + m + 2], fmz = fz * sqp[n - m + 2];
            double ppr = wr * v2[m + 2] - wi * w2[m + 2], ppi = wr * w2[m + 2] + wi * v2[m + 2];
            double mmr = wr * v2[m - 2] - wi * w2[m - 2], mmi = wr * w2[m - 2] + wi * v2[m - 2];
            double pzr = wr * v2[m + 1] - wi * w2[m + 1], pzi = wr * w2[m + 1] + wi * v2[m + 1];
            double mzr = wr * v2[m - 1] - wi * w2[m - 1], mzi = wr * w2[m - 1] + wi * v2[m - 1];
            q += fpp * ppr + fmm * mmr;
            xy += fpp * ppi - fmm * mmi;
            xz += fpz * pzr + fmz * mzr;
            yz += fpz * pzi - fmz * mzi;
            zz += fzz * (wr * v2[m] - wi * w2[m]);
        }
        /* the factors cn[n] cn[n+1] common to all five */
        q *= 0.25 * c0 * c1;
        zz *= c0 * c1;
        s2[0] += q - 0.5 * zz;
        s2[1] += 0.25 * c0 * c1 * xy;
        s2[2] += 0.5 * c0 * c1 * xz;
        s2[3] += -q - 0.5 * zz;
        s2[4] += 0.5 * c0 * c1 * yz;
        s2[5] += zz;
    }
}

int
sc_gravity_field_accel(const sc_gravity_field *g, int nmax, int mmax,
                       const double r_itrs_m[3], double a[3], double dadr[3][3])
{
    return sc_gravity_field_accel_grad(g, nmax, mmax, nmax, r_itrs_m, a, dadr);
}

int
sc_gravity_field_accel_grad(const sc_gravity_field *g, int nmax, int mmax, int grad_nmax,
                            const double r_itrs_m[3], double a[3], double dadr[3][3])
{
    harm h;
    double s1[3] = {0.0, 0.0, 0.0}, s2[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double f1, f2;
    int n, m, i, grad = dadr != NULL, st = check_args(g, nmax, mmax, r_itrs_m), nd, md;
    if (st || !a)
        return st ? st : SC_EINVAL;
    if (mmax > nmax)
        mmax = nmax;
    if (grad_nmax < 0 || grad_nmax > nmax)
        grad_nmax = nmax;
    /* the acceleration needs degree n + 1, its gradient n + 2 */
    nd = nmax + 1;
    md = mmax + 1;
    if (grad && grad_nmax + 2 > nd)
        nd = grad_nmax + 2;
    if (grad && (grad_nmax < mmax ? grad_nmax : mmax) + 2 > md)
        md = (grad_nmax < mmax ? grad_nmax : mmax) + 2;
    harm_setup(&h, g, nd, md, r_itrs_m);
    for (n = nmax; n >= 0; n--) {
        int mt = n < mmax ? n : mmax, g2 = grad && n <= grad_nmax;
        if (mt >= 2)
            degree_m2(&h, g, n, mt, s1, g2 ? s2 : NULL);
        for (m = (mt < 1 ? mt : 1); m >= 0; m--) {
            cx w;
            w.re = g->c[n][m];
            w.im = -g->s[n][m];
            if (w.re == 0.0 && w.im == 0.0)
                continue;
            add_first(&h, w, n, m, s1);
            if (g2)
                add_second(&h, w, n, m, s2);
        }
    }
    f1 = g->gm_m3_s2 / (g->re_m * g->re_m);
    for (i = 0; i < 3; i++)
        a[i] = f1 * s1[i];
    if (grad) {
        f2 = f1 / g->re_m;
        dadr[0][0] = f2 * s2[0];
        dadr[0][1] = dadr[1][0] = f2 * s2[1];
        dadr[0][2] = dadr[2][0] = f2 * s2[2];
        dadr[1][1] = f2 * s2[3];
        dadr[1][2] = dadr[2][1] = f2 * s2[4];
        dadr[2][2] = f2 * s2[5];
    }
    return SC_OK;
}
