/*
 * time.c - epochs without loss to 1 ns, UTC <-> TAI through leap-second
 * tables (ERFA's compiled-in one and tzdata's leap-seconds.list), ISO-8601
 * text, two-part Julian dates for ERFA.  See selfcal/time.h.
 *
 * Epoch origin: 2000-01-01T00:00:00 TAI = MJD 51544.0 TAI.  A UTC day of
 * MJD m starts at TAI second (m - 51544) * 86400 + dat(m) of that scale,
 * where dat(m) = TAI - UTC in force on that day; the day lasts
 * 86400 + dat(m + 1) - dat(m) SI seconds (86401 with a leap second).
 */
#include <math.h>
#include <stdint.h>

#include <erfa.h>
#include <erfaextra.h>

#include "selfcal/constants.h"
#include "selfcal/status.h"
#include "selfcal/time.h"

#define MJD_J2000 51544L          /* 2000-01-01 */
#define MJD_NTP0 15020L           /* 1900-01-01, origin of NTP seconds */
#define MJD_1972 41317L           /* 1972-01-01, start of integer TAI-UTC */
#define DAY_S 86400L
#define NTP_1972 2272060800LL     /* NTP seconds at 1972-01-01 */
#define ISO_LEN 20                /* "YYYY-MM-DDThh:mm:ssZ" without fraction */

/* ------------------------------------------------------------------------ */
/* calendar helpers */

static int64_t
floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

/* Gregorian date -> MJD; 0 or SC_EINVAL (eraCal2jd checks month lengths) */
static int
cal_to_mjd(int y, int m, int d, long *mjd)
{
    double djm0, djm;
    if (eraCal2jd(y, m, d, &djm0, &djm) != 0)
        return SC_EINVAL;
    *mjd = (long)djm;
    return SC_OK;
}

static int
mjd_to_cal(long mjd, int *y, int *m, int *d)
{
    double fd;
    return eraJd2cal(SC_MJD_JD, (double)mjd, y, m, d, &fd) == 0 ? SC_OK : SC_EINVAL;
}

/* ------------------------------------------------------------------------ */
/* leap-second list parsing */

static const char *
skip_blank(const char *p)
{
    while (*p == ' ' || *p == '\t' || *p == '\r')
        p++;
    return p;
}

/* unsigned decimal integer; NULL if no digit or on overflow of 18 digits */
static const char *
read_uint(const char *p, long long *v)
{
    long long x = 0;
    int n = 0;
    while (*p >= '0' && *p <= '9') {
        if (++n > 18)
            return NULL;
        x = x * 10 + (*p++ - '0');
    }
    if (n == 0)
        return NULL;
    *v = x;
    return p;
}

static int
at_line_end(const char *p)
{
    p = skip_blank(p);
    return *p == '\n' || *p == '\0';
}

/* NTP seconds of a 0h UTC instant -> MJD; SC_EPARSE unless a whole day */
static int
ntp_to_mjd(long long ntp, long *mjd)
{
    if (ntp % DAY_S != 0)
        return SC_EPARSE;
    *mjd = MJD_NTP0 + (long)(ntp / DAY_S);
    return SC_OK;
}

/* "#@ NTP" or "#$ NTP" line (p after the two characters) */
static int
parse_stamp(const char *p, long *mjd)
{
    long long ntp;
    p = read_uint(skip_blank(p), &ntp);
    if (!p || !at_line_end(p))
        return SC_EPARSE;
    return ntp_to_mjd(ntp, mjd);
}

/* "NTP DAT [# comment]" data line, checked against the previous entry */
static int
parse_entry(const char *p, sc_leap_table *t)
{
    long long ntp, dat;
    long mjd;
    p = read_uint(p, &ntp);
    if (!p || (*p != ' ' && *p != '\t'))
        return SC_EPARSE;
    p = read_uint(skip_blank(p), &dat);
    if (!p)
        return SC_EPARSE;
    p = skip_blank(p);
    if (*p != '#' && !at_line_end(p))
        return SC_EPARSE;
    if (ntp < NTP_1972 || dat > 1000 || ntp_to_mjd(ntp, &mjd) != SC_OK)
        return SC_EPARSE;
    if (t->n > 0) {
        /* leap seconds come one at a time, at later dates */
        double step = (double)dat - t->entry[t->n - 1].dat_s;
        if (mjd <= t->entry[t->n - 1].mjd || fabs(step) != 1.0)
            return SC_EPARSE;
    }
    if (t->n >= SC_LEAP_MAX)
        return SC_EFULL;
    t->entry[t->n].mjd = mjd;
    t->entry[t->n].dat_s = (double)dat;
    t->n++;
    return SC_OK;
}

static int
parse_line(const char *p, sc_leap_table *t)
{
    p = skip_blank(p);
    if (p[0] == '#' && p[1] == '@')
        return parse_stamp(p + 2, &t->expiry_mjd);
    if (p[0] == '#' && p[1] == '$')
        return parse_stamp(p + 2, &t->updated_mjd);
    if (p[0] == '#' || at_line_end(p))
        return SC_OK;           /* comment ("#h" hash included) or blank */
    return parse_entry(p, t);
}

int
sc_leap_parse(sc_leap_table *t, const char *text)
{
    sc_leap_table w;
    const char *p = text;
    int st;
    if (!t || !text)
        return SC_EINVAL;
    w.n = 0;
    w.expiry_mjd = 0;
    w.updated_mjd = 0;
    while (*p) {
        if ((st = parse_line(p, &w)) != SC_OK)
            return st;
        while (*p && *p != '\n')
            p++;
        if (*p == '\n')
            p++;
    }
    if (w.n == 0 || (w.expiry_mjd != 0 && w.expiry_mjd <= w.entry[w.n - 1].mjd))
        return SC_EPARSE;
    *t = w;
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* TAI - UTC */

/* MJD of the last change in ERFA's table (read, never set: eraSetLeapSeconds
 * would change a process-global table) */
static long
erfa_last_change_mjd(void)
{
    eraLEAPSECOND *ls;
    long mjd = 0;
    int n = eraGetLeapSeconds(&ls);
    if (n > 0 && cal_to_mjd(ls[n - 1].iyear, ls[n - 1].month, 1, &mjd) != SC_OK)
        mjd = 0;
    return mjd;
}

/* TAI-UTC from the parsed list: SC_OK inside its validity, SC_WARN_LEAP_STALE
 * past it (expiry, or the last entry if it has no expiry), SC_ENODATA before
 * its first entry */
static int
table_dat(const sc_leap_table *lt, long mjd, double *dat)
{
    int i;
    long valid_to;
    if (lt->n <= 0 || mjd < lt->entry[0].mjd)
        return SC_ENODATA;
    for (i = lt->n - 1; lt->entry[i].mjd > mjd; i--)
        ;
    *dat = lt->entry[i].dat_s;
    valid_to = lt->expiry_mjd ? lt->expiry_mjd : lt->entry[lt->n - 1].mjd + 1;
    return mjd < valid_to ? SC_OK : SC_WARN_LEAP_STALE;
}

int
sc_time_dat(const sc_leap_table *lt, int y, int m, int d, double *dat_s)
{
    long mjd;
    double de, dt;
    int je, jt;
    if (!dat_s || cal_to_mjd(y, m, d, &mjd) != SC_OK || mjd < MJD_1972)
        return SC_EINVAL;
    je = eraDat(y, m, d, 0.0, &de);
    if (je < 0)
        return SC_EINVAL;
    jt = lt ? table_dat(lt, mjd, &dt) : SC_ENODATA;
    if (jt == SC_ENODATA) {
        *dat_s = de;
        return je == 1 ? SC_WARN_LEAP_STALE : SC_OK;
    }
    /* both are prefixes of the true table: the one whose last change is
     * later knows every leap second the other knows, and more */
    /* the validity is that of the source used: the list's explicit
     * expiry, or ERFA's own "dubious" horizon when ERFA's table is the
     * newer one.  (With a current list, a date past its expiry warns even
     * where ERFA's release-year + 5 rule would not: the project's rule: past the
     * expiry warn and assume no new leap second.) */
    if (lt->entry[lt->n - 1].mjd >= erfa_last_change_mjd()) {
        *dat_s = dt;
        return jt;
    }
    *dat_s = de;
    return je == 1 ? SC_WARN_LEAP_STALE : SC_OK;
}

/* TAI-UTC on day mjd, and the day's length in SI seconds */
static int
day_info(const sc_leap_table *lt, long mjd, int64_t *dat, int64_t *len)
{
    int y, m, d, st, st1;
    double d0, d1;
    if (mjd_to_cal(mjd, &y, &m, &d) != SC_OK)
        return SC_EINVAL;
    if ((st = sc_time_dat(lt, y, m, d, &d0)) < 0)
        return st;
    if (mjd_to_cal(mjd + 1, &y, &m, &d) != SC_OK)
        return SC_EINVAL;
    if ((st1 = sc_time_dat(lt, y, m, d, &d1)) < 0)
        return st1;
    *dat = llround(d0);
    *len = DAY_S + llround(d1) - *dat;
    return st;
}

/* ------------------------------------------------------------------------ */
/* UTC calendar <-> epoch */

static int
civil_fields_ok(const sc_civil *c)
{
    return c->month >= 1 && c->month <= 12 && c->day >= 1 && c->day <= 31 &&
           c->hour >= 0 && c->hour <= 23 && c->minute >= 0 && c->minute <= 59 &&
           c->second >= 0.0 && c->second < 61.0;   /* false for NaN */
}

int
sc_time_from_utc(const sc_leap_table *lt, const sc_civil *utc, sc_epoch *t)
{
    long mjd;
    int64_t dat, len, sod;
    int st, isec;
    if (!utc || !t || !civil_fields_ok(utc) ||
        cal_to_mjd(utc->year, utc->month, utc->day, &mjd) != SC_OK)
        return SC_EINVAL;
    if ((st = day_info(lt, mjd, &dat, &len)) < 0)
        return st;
    isec = (int)floor(utc->second);
    /* a second 60 exists only as the last second of a day that has one */
    if (isec == 60 && (utc->hour != 23 || utc->minute != 59))
        return SC_EINVAL;
    sod = (int64_t)utc->hour * 3600 + utc->minute * 60 + isec;
    if (sod >= len)
        return SC_EINVAL;
    t->s = ((int64_t)mjd - MJD_J2000) * DAY_S + dat + sod;
    t->f = utc->second - isec;
    return st;
}

/* UTC day containing TAI second s: its MJD, start (epoch s) and TAI-UTC */
static int
find_day(const sc_leap_table *lt, int64_t s, long *mjd, int64_t *start)
{
    long m = (long)(MJD_J2000 + floor_div(s, DAY_S));
    int64_t dat, len;
    int st, i;
    for (i = 0; i < 4; i++) {
        if ((st = day_info(lt, m, &dat, &len)) < 0)
            return st;
        *start = ((int64_t)m - MJD_J2000) * DAY_S + dat;
        if (s < *start)
            m--;
        else if (s >= *start + len)
            m++;
        else {
            *mjd = m;
            return st;
        }
    }
    return SC_EINVAL;   /* cannot happen with |TAI-UTC| < 1 day */
}

int
sc_time_to_utc(const sc_leap_table *lt, sc_epoch t, sc_civil *utc)
{
    long mjd;
    int64_t start, sod;
    int st, y, m, d, isec;
    if (!utc || !isfinite(t.f) || fabs(t.f) > 1e15)
        return SC_EINVAL;
    t = sc_time_norm(t);
    if ((st = find_day(lt, t.s, &mjd, &start)) < 0 || mjd_to_cal(mjd, &y, &m, &d) != SC_OK)
        return st < 0 ? st : SC_EINVAL;
    sod = t.s - start;
    utc->year = y;
    utc->month = m;
    utc->day = d;
    if (sod >= DAY_S) {         /* inside a leap second: 23:59:60.x */
        utc->hour = 23;
        utc->minute = 59;
        isec = (int)(sod - DAY_S + 60);
    } else {
        utc->hour = (int)(sod / 3600);
        utc->minute = (int)(sod % 3600 / 60);
        isec = (int)(sod % 60);
    }
    utc->second = isec + t.f;
    if (utc->second >= isec + 1.0)  /* f within an ulp of 1 must not carry */
        utc->second = nextafter(isec + 1.0, 0.0);
    return st;
}

/* ------------------------------------------------------------------------ */
/* ISO-8601 text */

/* exactly n decimal digits */
static const char *
read_fixed(const char *p, int n, int *v)
{
    int x = 0;
    if (!p)
        return NULL;
    while (n-- > 0) {
        if (*p < '0' || *p > '9')
            return NULL;
        x = x * 10 + (*p++ - '0');
    }
    *v = x;
    return p;
}

static const char *
expect(const char *p, char c)
{
    return (p && *p == c) ? p + 1 : NULL;
}

/* ".ddd..." -> ns (first 9 digits, exact) and the rest as a fraction of a
 * ns in [0, 1); no '.' leaves both zero; '.' without a digit fails */
static const char *
read_fraction(const char *p, int64_t *ns, double *rest)
{
    int k = 0;
    double scale = 0.1;
    *ns = 0;
    *rest = 0.0;
    if (*p != '.')
        return p;
    for (p++; *p >= '0' && *p <= '9'; p++, k++) {
        if (k < 9) {
            *ns = *ns * 10 + (*p - '0');
        } else {
            *rest += (*p - '0') * scale;
            scale *= 0.1;
        }
    }
    if (k == 0)
        return NULL;
    for (; k < 9; k++)
        *ns *= 10;
    return p;
}

/* the whole grammar; *sec the integer second, *frac_s the fraction */
static int
parse_iso(const char *s, sc_civil *c, int *sec, double *frac_s)
{
    const char *p = s;
    int64_t ns;
    double rest;
    long mjd;
    p = read_fixed(p, 4, &c->year);
    p = p ? read_fixed(expect(p, '-'), 2, &c->month) : NULL;
    p = p ? read_fixed(expect(p, '-'), 2, &c->day) : NULL;
    if (!p || (*p != 'T' && *p != ' '))
        return SC_EPARSE;
    p = read_fixed(p + 1, 2, &c->hour);
    p = p ? read_fixed(expect(p, ':'), 2, &c->minute) : NULL;
    p = p ? read_fixed(expect(p, ':'), 2, sec) : NULL;
    p = p ? read_fraction(p, &ns, &rest) : NULL;
    if (p && *p == 'Z')
        p++;
    if (!p || *p != '\0' || c->hour > 23 || c->minute > 59 || *sec > 60 ||
        cal_to_mjd(c->year, c->month, c->day, &mjd) != SC_OK)
        return SC_EPARSE;
    *frac_s = ((double)ns + rest) * 1e-9;
    if (*frac_s >= 1.0)
        *frac_s = nextafter(1.0, 0.0);
    return SC_OK;
}

int
sc_time_parse_iso(const char *s, sc_civil *utc)
{
    sc_civil c;
    int sec;
    double frac;
    if (!s || !utc)
        return SC_EINVAL;
    if (parse_iso(s, &c, &sec, &frac) != SC_OK)
        return SC_EPARSE;
    c.second = sec + frac;
    if (c.second >= sec + 1.0)
        c.second = nextafter(sec + 1.0, 0.0);
    *utc = c;
    return SC_OK;
}

/* n digits of v (v >= 0), zero-padded */
static char *
put_digits(char *p, int64_t v, int n)
{
    int i;
    for (i = n - 1; i >= 0; i--) {
        p[i] = (char)('0' + v % 10);
        v /= 10;
    }
    return p + n;
}

/* write the fields; the caller has done all rounding and carrying */
static int
put_iso(const sc_civil *c, int isec, int64_t units, int nd, char *buf, size_t n)
{
    char *p = buf;
    size_t need = ISO_LEN + (nd > 0 ? (size_t)nd + 1 : 0) + 1;
    if (n < need)
        return SC_EFULL;
    if (c->year < 0 || c->year > 9999)
        return SC_EINVAL;
    p = put_digits(p, c->year, 4);
    *p++ = '-';
    p = put_digits(p, c->month, 2);
    *p++ = '-';
    p = put_digits(p, c->day, 2);
    *p++ = 'T';
    p = put_digits(p, c->hour, 2);
    *p++ = ':';
    p = put_digits(p, c->minute, 2);
    *p++ = ':';
    p = put_digits(p, isec, 2);
    if (nd > 0) {
        *p++ = '.';
        p = put_digits(p, units, nd);
    }
    *p++ = 'Z';
    *p = '\0';
    return SC_OK;
}

static int64_t
pow10_i(int nd)
{
    int64_t p = 1;
    while (nd-- > 0)
        p *= 10;
    return p;
}

/* carry a whole minute into hour, day, month, year */
static int
carry_minute(sc_civil *c)
{
    long mjd;
    if (++c->minute < 60)
        return SC_OK;
    c->minute = 0;
    if (++c->hour < 24)
        return SC_OK;
    c->hour = 0;
    if (cal_to_mjd(c->year, c->month, c->day, &mjd) != SC_OK)
        return SC_EINVAL;
    return mjd_to_cal(mjd + 1, &c->year, &c->month, &c->day);
}

int
sc_time_format_iso(const sc_civil *utc, int ndigits, char *buf, size_t n)
{
    sc_civil c;
    long mjd;
    int64_t p10, units;
    int isec, minute_len;
    if (!utc || !buf || ndigits < 0 || ndigits > 9 || !civil_fields_ok(utc) ||
        cal_to_mjd(utc->year, utc->month, utc->day, &mjd) != SC_OK)
        return SC_EINVAL;
    c = *utc;
    p10 = pow10_i(ndigits);
    isec = (int)floor(c.second);
    units = llround((c.second - isec) * (double)p10);
    if (units >= p10) {
        units -= p10;
        isec++;
    }
    /* without a leap table, a minute has 61 s only if it is already in
     * its second 60 (see the notes in time.h) */
    minute_len = c.second >= 60.0 ? 61 : 60;
    if (isec >= minute_len) {
        isec -= minute_len;
        if (carry_minute(&c) != SC_OK)
            return SC_EINVAL;
    }
    return put_iso(&c, isec, units, ndigits, buf, n);
}

int
sc_time_from_iso(const sc_leap_table *lt, const char *s, sc_epoch *t)
{
    sc_civil c;
    sc_epoch e;
    int sec, st;
    double frac;
    if (!s || !t)
        return SC_EINVAL;
    if (parse_iso(s, &c, &sec, &frac) != SC_OK)
        return SC_EPARSE;
    /* whole second through the calendar, fraction straight into f, so the
     * nanoseconds of the text meet only one rounding */
    c.second = sec;
    if ((st = sc_time_from_utc(lt, &c, &e)) < 0)
        return st;
    e.f = frac;
    *t = e;
    return st;
}

int
sc_time_to_iso(const sc_leap_table *lt, sc_epoch t, int ndigits, char *buf, size_t n)
{
    sc_civil c;
    int64_t p10, units;
    int st, pst;
    if (!buf || ndigits < 0 || ndigits > 9 || !isfinite(t.f) || fabs(t.f) > 1e15)
        return SC_EINVAL;
    /* round on the uniform TAI scale first: the carry then runs through
     * leap seconds by construction */
    t = sc_time_norm(t);
    p10 = pow10_i(ndigits);
    units = llround(t.f * (double)p10);
    if (units >= p10) {
        units -= p10;
        t.s++;
    }
    t.f = 0.0;
    if ((st = sc_time_to_utc(lt, t, &c)) < 0)
        return st;
    pst = put_iso(&c, (int)c.second, units, ndigits, buf, n);
    return pst < 0 ? pst : st;
}

/* ------------------------------------------------------------------------ */
/* arithmetic */

double
sc_time_diff(sc_epoch a, sc_epoch b)
{
    return (double)(a.s - b.s) + (a.f - b.f);
}

sc_epoch
sc_time_norm(sc_epoch t)
{
    double k;
    if (!isfinite(t.f) || fabs(t.f) > 1e15) {
        t.f = NAN;   /* cannot be represented: poison, see time.h */
        return t;
    }
    k = floor(t.f);
    t.s += (int64_t)k;
    t.f -= k;
    if (t.f >= 1.0) {           /* -tiny + 1 rounded up to 1 */
        t.f -= 1.0;
        t.s++;
    }
    return t;
}

sc_epoch
sc_time_add(sc_epoch t, double dt_s)
{
    double di;
    if (!isfinite(dt_s) || fabs(dt_s) > 1e15) {
        t.f = NAN;
        return t;
    }
    di = floor(dt_s);
    t.s += (int64_t)di;
    t.f += dt_s - di;           /* dt - floor(dt) is exact */
    return sc_time_norm(t);
}

/* whole days since 2000-01-01 and the seconds of the day (+ fraction) */
static void
jd_split(sc_epoch t, double offset_s, double *jd1, double *jd2)
{
    int64_t days;
    t = sc_time_norm(t);
    days = floor_div(t.s, DAY_S);
    *jd1 = SC_JD_2000_0H + (double)days;
    *jd2 = ((double)(t.s - days * DAY_S) + t.f + offset_s) / SC_DAY_S;
}

void
sc_time_jd_tai(sc_epoch t, double *jd1, double *jd2)
{
    jd_split(t, 0.0, jd1, jd2);
}

void
sc_time_jd_tt(sc_epoch t, double *jd1, double *jd2)
{
    jd_split(t, SC_TT_TAI_S, jd1, jd2);
}

void
sc_time_jd_ut1(sc_epoch t, double ut1_tai_s, double *jd1, double *jd2)
{
    jd_split(t, ut1_tai_s, jd1, jd2);
}
