/*
 * cpf.c - ILRS CPF predictions (cpf.h).
 */
#include "cpf.h"
#include "textfile.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/parse.h"
#include "selfcal/status.h"

#define LINE_CHARS 512
#define MAX_FIELDS 32
#define MAX_RECORDS 2000000
#define NPT 10   /* Lagrange points */

typedef struct {
    const char *name;
    int line;
    char *err;
    size_t n;
} where;

static int
bad(const where *w, const char *fmt, ...)
{
    char m[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    snprintf(w->err, w->n, "%s:%d: %s", w->name, w->line, m);
    return -1;
}

static int
split(char *s, char *f[MAX_FIELDS])
{
    int k = 0;
    char *p = s, *t;
    while (k < MAX_FIELDS && (t = strtok(p, " \t"))) {
        f[k++] = t;
        p = NULL;
    }
    return k;
}

static int
num(const where *w, const char *what, const char *s, double *x)
{
    if (sc_parse_decimal_all(s, x) != SC_OK || !isfinite(*x))
        return bad(w, "%s '%s' is not a number", what, s);
    return 0;
}

static int
whole(const where *w, const char *what, const char *s, long lo, long hi, long *x)
{
    char *e;
    long v;
    errno = 0;
    v = strtol(s, &e, 10);
    if (*e || e == s || errno || v < lo || v > hi)
        return bad(w, "%s '%s' is not a whole number in %ld..%ld", what, s, lo, hi);
    *x = v;
    return 0;
}

/* UTC MJD + second of day (86400.x inside a leap second) as TAI */
static int
utc_epoch(const where *w, const sc_leap_table *lt, long mjd, double sod, sc_epoch *t)
{
    sc_civil c;
    double fd;
    int y, m, d;
    if (eraJd2cal(2400000.5, (double)mjd, &y, &m, &d, &fd) != 0)
        return bad(w, "MJD %ld is not a date", mjd);
    c.year = y, c.month = m, c.day = d;
    if (sod >= 86400.0) {
        c.hour = 23, c.minute = 59, c.second = sod - 86340.0;
    } else {
        c.hour = (int)(sod / 3600.0);
        c.minute = (int)((sod - 3600.0 * c.hour) / 60.0);
        c.second = sod - 3600.0 * c.hour - 60.0 * c.minute;
    }
    if (sc_time_from_utc(lt, &c, t) < 0)
        return bad(w, "MJD %ld second %.6f is not a UTC time (a leap second on a day without "
                   "one?)", mjd, sod);
    return 0;
}

static int
grow(const where *w, cpf_eph *c, int *cap)
{
    int nc;
    sc_epoch *t;
    double (*r)[3], (*v)[3];
    if (c->n < *cap)
        return 0;
    if (c->n >= MAX_RECORDS)
        return bad(w, "more than %d records", MAX_RECORDS);
    nc = *cap ? 2 * *cap : 256;
    if (!(t = realloc(c->t, (size_t)nc * sizeof *t)))
        return bad(w, "out of memory");
    c->t = t;
    if (!(r = realloc(c->r, (size_t)nc * sizeof *r)))
        return bad(w, "out of memory");
    c->r = r;
    if (!(v = realloc(c->v, (size_t)nc * sizeof *v)))
        return bad(w, "out of memory");
    c->v = v;
    *cap = nc;
    return 0;
}

static int
header(const where *w, cpf_eph *c, char *f[], int k, int *seen)
{
    long x = 0;
    double s;
    if (!strcmp(f[0], "H1")) {
        if (k < 10 || strcmp(f[1], "CPF"))
            return bad(w, "H1: 'H1 CPF VERSION SOURCE YYYY MM DD HH SEQ SUB TARGET' expected");
        if (whole(w, "H1 version", f[2], 1, 2, &x) < 0)
            return -1;
        c->version = (int)x;
        snprintf(c->source, sizeof c->source, "%s", f[3]);
        snprintf(c->target, sizeof c->target, "%s", k > 10 ? f[10] : f[9]);
        *seen |= 1;
        return 0;
    }
    if (!strcmp(f[0], "H2")) {
        long ref = -1;
        if (!(*seen & 1))
            return bad(w, "H2 before H1");
        if (k < 20)
            return bad(w, "H2: %d fields, at least 20 expected (ids, span, step, frame)", k - 1);
        if (whole(w, "H2 COSPAR", f[1], 0, 99999999, &c->cospar) < 0 ||
            whole(w, "H2 SIC", f[2], 0, 9999, &c->sic) < 0 ||
            whole(w, "H2 NORAD", f[3], 0, 99999999, &c->norad) < 0 ||
            num(w, "H2 step", f[16], &s) < 0 || whole(w, "H2 reference frame", f[19], 0, 9, &ref) < 0)
            return -1;
        if (!(s > 0.0))
            return bad(w, "H2 step %s is not > 0", f[16]);
        if (ref != 0)
            return bad(w, "H2 reference frame %ld: only 0 (geocentric true body-fixed, ITRF) is "
                       "read", ref);
        c->step_s = s;
        *seen |= 2;
        return 0;
    }
    if (!strcmp(f[0], "H9")) {
        if ((*seen & 3) != 3)
            return bad(w, "H9 before H1 and H2");
        *seen |= 4;
        return 0;
    }
    /* H3 .. H8: read and skipped */
    if (f[0][1] >= '3' && f[0][1] <= '8' && !f[0][2])
        return 0;
    return bad(w, "unknown header record '%s'", f[0]);
}

static int
record10(const where *w, const sc_leap_table *lt, cpf_eph *c, char *f[], int k, int *cap)
{
    long dir = 0, mjd = 0;
    double sod = 0.0, x[3] = {0.0, 0.0, 0.0};
    int i;
    if (k < 8)
        return bad(w, "record 10: 'DIR MJD SOD LEAP X Y Z' expected, %d fields", k - 1);
    if (whole(w, "record 10 direction", f[1], 0, 2, &dir) < 0 ||
        whole(w, "record 10 MJD", f[2], 15020, 99999, &mjd) < 0 ||
        num(w, "record 10 second of day", f[3], &sod) < 0)
        return -1;
    if (dir != 0)
        return bad(w, "record 10 direction %ld: only 0 (the instantaneous vector) is read", dir);
    if (!(sod >= 0.0 && sod < 86401.0))
        return bad(w, "record 10 second of day %s outside 0..86401", f[3]);
    for (i = 0; i < 3; i++)
        if (num(w, "record 10 position", f[5 + i], &x[i]) < 0)
            return -1;
    {
        /* between the Earth's surface and twice the Moon's distance (the
         * lunar reflectors have CPFs too); beyond it a wrong unit */
        double r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        if (!(r > 6.0e6))
            return bad(w, "record 10 position |r| below 6000 km: not a satellite");
        if (!(r < 1.0e9))
            return bad(w, "record 10 position |r| %.3g m: beyond 1e9 m (a unit error?)", r);
    }
    if (grow(w, c, cap) < 0 || utc_epoch(w, lt, mjd, sod, &c->t[c->n]) < 0)
        return -1;
    if (c->n > 0 && !(sc_time_diff(c->t[c->n], c->t[c->n - 1]) > 0.0))
        return bad(w, "record 10 epoch not after the previous record's");
    memcpy(c->r[c->n], x, sizeof x);
    c->v[c->n][0] = c->v[c->n][1] = c->v[c->n][2] = NAN;
    c->n++;
    return 0;
}

static int
record20(const where *w, cpf_eph *c, char *f[], int k)
{
    double v[3];
    int i;
    if (k < 5)
        return bad(w, "record 20: 'DIR VX VY VZ' expected");
    if (c->n == 0 || !isnan(c->v[c->n - 1][0]))
        return bad(w, "record 20 without its record 10");
    for (i = 0; i < 3; i++) {
        if (num(w, "record 20 velocity", f[2 + i], &v[i]) < 0)
            return -1;
        if (!(fabs(v[i]) < 2.0e4))
            return bad(w, "record 20 velocity %s m/s: not an orbit's", f[2 + i]);
    }
    memcpy(c->v[c->n - 1], v, sizeof v);
    return 0;
}

int
cpf_parse(const char *text, const char *name, const sc_leap_table *lt, cpf_eph *c, char *err,
          size_t n)
{
    where w = {name ? name : "CPF", 0, err, n};
    const char *p = text;
    char line[LINE_CHARS], *f[MAX_FIELDS];
    int cap = 0, seen = 0, ended = 0, i, k;
    memset(c, 0, sizeof(*c));
    if (!text) {
        bad(&w, "no text");
        return -1;
    }
    while (*p) {
        size_t len = 0;
        w.line++;
        while (*p && *p != '\n') {
            if ((unsigned char)*p < 0x20 && *p != '\t' && *p != '\r') {
                bad(&w, "a control character in the line");
                goto fail;
            }
            if (len + 1 >= sizeof line) {
                bad(&w, "line longer than %d characters", LINE_CHARS - 1);
                goto fail;
            }
            line[len++] = *p++;
        }
        if (*p)
            p++;
        line[len] = '\0';
        k = split(line, f);
        if (k == 0)
            continue;
        if (ended) {
            bad(&w, "a record after 99 (the end of the ephemeris)");
            goto fail;
        }
        if (!strcmp(f[0], "00"))
            continue;
        if (f[0][0] == 'H' || f[0][0] == 'h') {
            if (seen & 4) {
                bad(&w, "a header record after H9");
                goto fail;
            }
            if (header(&w, c, f, k, &seen) < 0)
                goto fail;
            continue;
        }
        if (!(seen & 4)) {
            bad(&w, "a data record before H9 (the header's end)%s",
                seen ? "" : ": not a CPF file (no H1)");
            goto fail;
        }
        if (!strcmp(f[0], "10")) {
            if (record10(&w, lt, c, f, k, &cap) < 0)
                goto fail;
        } else if (!strcmp(f[0], "20")) {
            if (record20(&w, c, f, k) < 0)
                goto fail;
        } else if (!strcmp(f[0], "99")) {
            ended = 1;
        } else if (!strcmp(f[0], "30") || !strcmp(f[0], "40") || !strcmp(f[0], "50") ||
                   !strcmp(f[0], "60") || !strcmp(f[0], "70")) {
            continue;
        } else {
            bad(&w, "unknown record type '%s'", f[0]);
            goto fail;
        }
    }
    if (!(seen & 4)) {
        bad(&w, "no H9: not a CPF file, or its header is cut");
        goto fail;
    }
    if (c->n == 0) {
        bad(&w, "no position record (10)");
        goto fail;
    }
    c->has_vel = 1;
    for (i = 0; i < c->n; i++)
        if (isnan(c->v[i][0]))
            c->has_vel = 0;
    return 0;
fail:
    cpf_free(c);
    return -1;
}

int
cpf_load(const char *path, const sc_leap_table *lt, cpf_eph *c, char *err, size_t n)
{
    char *buf;
    int st;
    memset(c, 0, sizeof(*c));
    if (!(buf = textfile_read(path, 512L << 20, NULL, err, n)))
        return -1;
    st = cpf_parse(buf, path, lt, c, err, n);
    free(buf);
    return st;
}

void
cpf_free(cpf_eph *c)
{
    if (!c)
        return;
    free(c->t);
    free(c->r);
    free(c->v);
    c->t = NULL;
    c->r = c->v = NULL;
    c->n = 0;
}

int
cpf_interp(const cpf_eph *c, sc_epoch t, double x[6])
{
    double s[NPT], dt, l[NPT], dl[NPT];
    int lo, hi, k0, j, m, q, i;
    if (!c || c->n < NPT || !x)
        return -1;
    dt = sc_time_diff(t, c->t[0]);
    if (!(dt >= 0.0) || !(sc_time_diff(t, c->t[c->n - 1]) <= 0.0))
        return -1;
    /* the last record at or before t, by bisection */
    lo = 0;
    hi = c->n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (sc_time_diff(t, c->t[mid]) >= 0.0)
            lo = mid;
        else
            hi = mid;
    }
    k0 = lo - NPT / 2 + 1;
    if (k0 < 0)
        k0 = 0;
    if (k0 > c->n - NPT)
        k0 = c->n - NPT;
    for (j = 0; j < NPT; j++)
        s[j] = sc_time_diff(c->t[k0 + j], t);   /* node times from t: t is 0 */
    /* Lagrange basis at 0 and its derivative */
    for (j = 0; j < NPT; j++) {
        double p = 1.0, dp = 0.0;
        for (m = 0; m < NPT; m++) {
            double term;
            if (m == j)
                continue;
            term = 1.0;
            for (q = 0; q < NPT; q++)
                if (q != j && q != m)
                    term *= (0.0 - s[q]) / (s[j] - s[q]);
            dp += term / (s[j] - s[m]);
            p *= (0.0 - s[m]) / (s[j] - s[m]);
        }
        l[j] = p;
        dl[j] = dp;
    }
    for (i = 0; i < 3; i++) {
        double r = 0.0, v = 0.0;
        for (j = 0; j < NPT; j++) {
            r += l[j] * c->r[k0 + j][i];
            v += c->has_vel ? l[j] * c->v[k0 + j][i] : dl[j] * c->r[k0 + j][i];
        }
        x[i] = r;
        x[3 + i] = v;
    }
    return 0;
}
