/*
 * tle.c - two-line element sets (tle.h).
 *
 * Columns (1-based; Spacetrack Report #3 and CelesTrak's format notes):
 * line 1: 1 '1', 3-7 catalogue number, 8 classification, 10-17
 * international designator, 19-20 epoch year, 21-32 epoch day, 34-43 first
 * derivative of the mean motion / 2 (rev/day^2), 45-52 second derivative
 * / 6 (rev/day^3, implied decimal), 54-61 B* (1/earth radii, implied
 * decimal), 63 ephemeris type, 65-68 element set number, 69 checksum;
 * line 2: 1 '2', 3-7 catalogue number, 9-16 inclination, 18-25 node, 27-33
 * eccentricity (implied leading decimal point), 35-42 argument of perigee,
 * 44-51 mean anomaly (deg), 53-63 mean motion (rev/day), 64-68 revolution
 * number, 69 checksum.
 */
#include "tle.h"
#include "textfile.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/constants.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

#define TLE_COLS 69
/* longest line kept for a message or a name */
#define LINE_BUF 160
/* minutes per day, and rev/day -> rad/min (the reference's xpdotp) */
#define MIN_PER_DAY 1440.0
#define XPDOTP (MIN_PER_DAY / (2.0 * SC_PI))

/* the text of columns a..b (1-based, inclusive) of line */
static void
cols(const char *line, int a, int b, char *out, size_t n)
{
    int k = 0, i;
    for (i = a - 1; i < b && k + 1 < (int)n; i++)
        out[k++] = line[i];
    out[k] = '\0';
}

/* a decimal number filling columns a..b (blanks around it allowed, nothing
 * else; a leading "." or "-." as the mean motion's derivative is written,
 * " .00000023", "-.00000084"); 0 ok, -1 not a number */
static int
num(const char *line, int a, int b, double *x)
{
    char buf[32], tmp[40];
    const char *p;
    double v;
    cols(line, a, b, buf, sizeof buf);
    for (p = buf; *p == ' '; p++)
        ;
    if ((p[0] == '-' || p[0] == '+') && p[1] == '.')
        snprintf(tmp, sizeof tmp, "%c0%s", p[0], p + 1);
    else if (p[0] == '.')
        snprintf(tmp, sizeof tmp, "0%s", p);
    else
        snprintf(tmp, sizeof tmp, "%s", p);
    if (sc_parse_decimal_all(tmp, &v) != SC_OK || !isfinite(v))
        return -1;
    *x = v;
    return 0;
}

/* an unsigned integer in columns a..b (leading blanks allowed; all blank is
 * 0 when blank_ok); 0 ok, -1 not */
static int
uint_cols(const char *line, int a, int b, int blank_ok, long *x)
{
    long v = 0;
    int i, seen = 0;
    for (i = a - 1; i < b; i++) {
        char c = line[i];
        if (c == ' ' && !seen)
            continue;
        if (!isdigit((unsigned char)c))
            return -1;
        v = 10 * v + (c - '0');
        seen = 1;
    }
    if (!seen && !blank_ok)
        return -1;
    *x = v;
    return 0;
}

/* "+NNNNN-E" (sign or blank, 5 digits, exponent sign, 1 digit) in columns
 * a..a+7: +-0.NNNNN x 10^(+-E) */
static int
implied(const char *line, int a, double *x)
{
    const char *p = line + a - 1;
    double m = 0.0;
    int i, e;
    if (p[0] != ' ' && p[0] != '+' && p[0] != '-')
        return -1;
    for (i = 1; i <= 5; i++) {
        if (!isdigit((unsigned char)p[i]))
            return -1;
        m = 10.0 * m + (p[i] - '0');
    }
    if ((p[6] != '-' && p[6] != '+' && p[6] != ' ') || !isdigit((unsigned char)p[7]))
        return -1;
    e = p[7] - '0';
    if (p[6] == '-')
        e = -e;
    m *= 1e-5;
    *x = (p[0] == '-' ? -m : m) * pow(10.0, e);
    return 0;
}

/* the catalogue number: 5 digits (leading blanks allowed) or Alpha-5 */
static int
satnum_cols(const char *line, long *satnum)
{
    const char *p = line + 2;
    char c = p[0];
    long v;
    if (c >= 'A' && c <= 'Z') {
        if (c == 'I' || c == 'O' || uint_cols(line, 4, 7, 0, &v) < 0)
            return -1;
        for (int i = 1; i < 5; i++)
            if (!isdigit((unsigned char)p[i]))
                return -1;
        v += 10000L * (c - 'A' + 10 - (c > 'I') - (c > 'O'));
    } else if (uint_cols(line, 3, 7, 0, &v) < 0) {
        return -1;
    }
    *satnum = v;
    return 0;
}

static int
checksum(const char *line)
{
    int i, s = 0;
    for (i = 0; i < TLE_COLS - 1; i++) {
        if (isdigit((unsigned char)line[i]))
            s += line[i] - '0';
        else if (line[i] == '-')
            s++;
    }
    return s % 10;
}

/* the line without trailing blanks and CR, padded with blanks to LINE_BUF;
 * its length, or -1 when longer than the buffer */
static int
trimmed(const char *in, char out[LINE_BUF])
{
    size_t n = strlen(in);
    while (n > 0 && (in[n - 1] == ' ' || in[n - 1] == '\r' || in[n - 1] == '\t'))
        n--;
    if (n >= LINE_BUF)
        return -1;
    memset(out, ' ', LINE_BUF);
    memcpy(out, in, n);
    out[LINE_BUF - 1] = '\0';
    return (int)n;
}

/* the punctuation of a line (the reference reader's column checks) */
static const char *
layout(const char *l, int which)
{
    static const int c1[] = {2, 9, 24, 33, 35, 44, 53, 62, 64};
    static const int c2[] = {2, 8, 12, 17, 21, 26, 34, 38, 43, 47, 52};
    const int *c = which == 1 ? c1 : c2;
    int i, n = which == 1 ? (int)(sizeof c1 / sizeof c1[0]) : (int)(sizeof c2 / sizeof c2[0]);
    if (l[0] != (which == 1 ? '1' : '2'))
        return which == 1 ? "does not start with '1 '" : "does not start with '2 '";
    for (i = 0; i < n; i++) {
        /* '.' where a decimal point belongs, ' ' elsewhere */
        int dot = which == 1 ? (c[i] == 24 || c[i] == 35)
                             : (c[i] == 12 || c[i] == 21 || c[i] == 38 || c[i] == 47);
        if (l[c[i] - 1] != (dot ? '.' : ' '))
            return dot ? "a decimal point is missing in its fixed column"
                       : "a blank separator column holds a character";
    }
    return NULL;
}

static int
fail(char *err, size_t n, const char *fmt, ...)
{
    va_list ap;
    if (err && n) {
        va_start(ap, fmt);
        vsnprintf(err, n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static int
parse_line1(const char *l, sc_tle *t, char *err, size_t n)
{
    double day, frac, ndot, nddot, bstar;
    long yy, elnum;
    if (satnum_cols(l, &t->satnum) < 0)
        return fail(err, n, "line 1: catalogue number '%.5s' is not a number", l + 2);
    t->classification = l[7];
    if (!strchr("UCS ", l[7]))
        return fail(err, n, "line 1: classification '%.1s' is not U, C or S", l + 7);
    cols(l, 10, 17, t->intldesg, sizeof t->intldesg);
    for (size_t k = strlen(t->intldesg); k > 0 && t->intldesg[k - 1] == ' '; k--)
        t->intldesg[k - 1] = '\0';
    if (uint_cols(l, 19, 20, 0, &yy) < 0 || l[18] == ' ')
        return fail(err, n, "line 1: epoch year '%.2s' is not two digits", l + 18);
    /* the day's fraction read from its own digits: day - floor(day) would
     * lose ~6e-14 d (5 us) to the day's integer part */
    if (num(l, 21, 32, &day) < 0 || !(day >= 1.0 && day < 367.0) ||
        num(l, 24, 32, &frac) < 0)
        return fail(err, n, "line 1: epoch day '%.12s' is not a day of the year 1..366.x",
                    l + 20);
    if (num(l, 34, 43, &ndot) < 0)
        return fail(err, n, "line 1: mean motion derivative '%.10s' is not a number", l + 33,
                    0);
    if (implied(l, 45, &nddot) < 0)
        return fail(err, n, "line 1: second derivative '%.8s' is not [+-]NNNNN[+-]N", l + 44,
                    0);
    if (implied(l, 54, &bstar) < 0)
        return fail(err, n, "line 1: B* '%.8s' is not [+-]NNNNN[+-]N", l + 53);
    if (!isdigit((unsigned char)l[62]) && l[62] != ' ')
        return fail(err, n, "line 1: ephemeris type '%.1s' is not a digit", l + 62);
    if (uint_cols(l, 65, 68, 1, &elnum) < 0)
        return fail(err, n, "line 1: element set number '%.4s' is not a number", l + 64);
    t->epoch_year = (int)(yy < 57 ? 2000 + yy : 1900 + yy);
    t->epoch_days = day;
    t->jd_epoch_frac = frac;
    if (day >= (((t->epoch_year % 4 == 0 && t->epoch_year % 100 != 0) ||
                 t->epoch_year % 400 == 0) ? 367.0 : 366.0))
        return fail(err, n, "line 1: epoch day %.12s is past the end of the year", l + 20);
    t->ndot = ndot / (XPDOTP * MIN_PER_DAY);
    t->nddot = nddot / (XPDOTP * MIN_PER_DAY * MIN_PER_DAY);
    t->bstar = bstar;
    t->ephtype = l[62] == ' ' ? 0 : l[62] - '0';
    t->elnum = (int)elnum;
    return 0;
}

static int
parse_line2(const char *l, sc_tle *t, char *err, size_t n)
{
    double inc, node, ecc, argp, ma, mm;
    long sat, rev;
    char e7[8];
    int i;
    if (satnum_cols(l, &sat) < 0)
        return fail(err, n, "line 2: catalogue number '%.5s' is not a number", l + 2);
    if (sat != t->satnum)
        return fail(err, n, "line 2: catalogue number %.5s is not line 1's", l + 2);
    if (num(l, 9, 16, &inc) < 0 || !(inc >= 0.0 && inc <= 180.0))
        return fail(err, n, "line 2: inclination '%.8s' is not 0..180 deg", l + 8);
    if (num(l, 18, 25, &node) < 0 || !(node >= 0.0 && node < 360.0))
        return fail(err, n, "line 2: node '%.8s' is not 0..360 deg", l + 17);
    cols(l, 27, 33, e7, sizeof e7);
    for (i = 0; i < 7; i++) {
        if (e7[i] == ' ')
            e7[i] = '0';  /* the reference reads blanks as zeros */
        else if (!isdigit((unsigned char)e7[i]))
            return fail(err, n, "line 2: eccentricity '%.7s' is not 7 digits", l + 26);
    }
    ecc = atof(e7) * 1e-7;
    if (num(l, 35, 42, &argp) < 0 || !(argp >= 0.0 && argp < 360.0))
        return fail(err, n, "line 2: argument of perigee '%.8s' is not 0..360 deg", l + 34,
                    0);
    if (num(l, 44, 51, &ma) < 0 || !(ma >= 0.0 && ma < 360.0))
        return fail(err, n, "line 2: mean anomaly '%.8s' is not 0..360 deg", l + 43);
    if (num(l, 53, 63, &mm) < 0 || !(mm > 0.0 && mm < 20.0))
        return fail(err, n, "line 2: mean motion '%.11s' is not in 0..20 rev/day", l + 52);
    if (uint_cols(l, 64, 68, 1, &rev) < 0)
        return fail(err, n, "line 2: revolution number '%.5s' is not a number", l + 63);
    t->inclo_rad = inc * SC_DEG_RAD;
    t->nodeo_rad = node * SC_DEG_RAD;
    t->ecco = ecc;
    t->argpo_rad = argp * SC_DEG_RAD;
    t->mo_rad = ma * SC_DEG_RAD;
    t->no_kozai_rad_min = mm / XPDOTP;
    t->revnum = rev;
    return 0;
}

/* the epoch's Julian date: that of 1 January 0h plus the day, split as the
 * reference does (whole days + 0.5; the fraction, jd_epoch_frac, was read
 * from the text) */
static void
epoch_jd(sc_tle *t)
{
    double djm0, djm, whole = floor(t->epoch_days);
    eraCal2jd(t->epoch_year, 1, 1, &djm0, &djm);
    t->jd_epoch = djm0 + djm + (whole - 1.0);
}

static int
parse_lines(const char *line1, const char *line2, int verification, sc_tle *t,
            tle_entry *ext, char *err, size_t n)
{
    char l1[LINE_BUF], l2[LINE_BUF];
    const char *why;
    sc_tle tmp;
    int n1, n2;
    if (!line1 || !line2 || !t)
        return fail(err, n, "%s", "no line");
    n1 = trimmed(line1, l1);
    n2 = trimmed(line2, l2);
    if (n1 < 0 || n2 < 0)
        return fail(err, n, "line %s: longer than a TLE line", n1 < 0 ? "1" : "2");
    if (n1 != TLE_COLS)
        return fail(err, n, "line 1: %s characters, a TLE line has 69 (with its checksum)",
                    n1 < TLE_COLS ? "too few" : "too many");
    if (n2 != TLE_COLS && !(verification && n2 > TLE_COLS))
        return fail(err, n, "line 2: %s characters, a TLE line has 69 (with its checksum)",
                    n2 < TLE_COLS ? "too few" : "too many");
    if ((why = layout(l1, 1)))
        return fail(err, n, "line 1: %s", why);
    if ((why = layout(l2, 2)))
        return fail(err, n, "line 2: %s", why);
    memset(&tmp, 0, sizeof tmp);
    if (parse_line1(l1, &tmp, err, n) < 0 || parse_line2(l2, &tmp, err, n) < 0)
        return -1;
    if (!verification) {
        int c1 = checksum(l1), c2 = checksum(l2);
        if (!isdigit((unsigned char)l1[68]) || l1[68] - '0' != c1) {
            char got[2] = {l1[68], '\0'};
            return fail(err, n, "line 1: checksum is '%s', the line adds up to %d", got, c1);
        }
        if (!isdigit((unsigned char)l2[68]) || l2[68] - '0' != c2) {
            char got[2] = {l2[68], '\0'};
            return fail(err, n, "line 2: checksum is '%s', the line adds up to %d", got, c2);
        }
    }
    if (ext) {
        ext->ver_start_min = ext->ver_stop_min = ext->ver_step_min = 0.0;
        if (n2 > TLE_COLS) {
            double v[3];
            const char *p = l2 + TLE_COLS, *e;
            int k;
            for (k = 0; k < 3; k++) {
                while (*p == ' ')
                    p++;
                if (sc_parse_decimal(p, &e, &v[k]) != SC_OK)
                    return fail(err, n, "line 2: columns 70 on are not 'start stop step'%s",
                                "");
                p = e;
            }
            ext->ver_start_min = v[0];
            ext->ver_stop_min = v[1];
            ext->ver_step_min = v[2];
        }
    }
    epoch_jd(&tmp);
    *t = tmp;
    return 0;
}

int
tle_parse_lines(const char *line1, const char *line2, sc_tle *t, char *err, size_t n)
{
    return parse_lines(line1, line2, 0, t, NULL, err, n);
}

int
tle_parse_lines_flags(const char *line1, const char *line2, int flags, tle_entry *e, char *err,
                      size_t n)
{
    if (!e)
        return fail(err, n, "%s", "no entry");
    return parse_lines(line1, line2, (flags & TLE_VERIFICATION) != 0, &e->tle, e, err, n);
}

/* the next line of text into buf (without its newline); NULL at the end */
static const char *
next_line(const char *p, char *buf, size_t n, int *too_long)
{
    size_t k = 0;
    *too_long = 0;
    if (!*p)
        return NULL;
    while (*p && *p != '\n') {
        if (k + 1 < n)
            buf[k++] = *p;
        else
            *too_long = 1;
        p++;
    }
    buf[k] = '\0';
    return *p == '\n' ? p + 1 : p;
}

/* a byte below 0x20 other than tab and CR */
static int
control_char(const char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 && *s != '\t' && *s != '\r')
            return 1;
    return 0;
}

static int
blank(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    return *s == '\0';
}

static int
grow(tle_set *set, int *cap)
{
    tle_entry *e;
    int nc = *cap ? 2 * *cap : 16;
    if (set->n < *cap)
        return 0;
    if (!(e = realloc(set->e, (size_t)nc * sizeof(*e))))
        return -1;
    set->e = e;
    *cap = nc;
    return 0;
}

int
tle_parse_flags(const char *text, const char *name, int flags, tle_set *set, char *err,
                size_t n)
{
    char cur[LINE_BUF + 2], prev1[LINE_BUF + 2], why[200], title[TLE_NAME_MAX];
    const char *p = text;
    int lineno = 0, l1_line = 0, cap = 0, too_long, have1 = 0;
    if (!set)
        return fail(err, n, "%s", "no set");
    memset(set, 0, sizeof(*set));
    if (!text)
        return fail(err, n, "%s: no text", name ? name : "TLE");
    if (!name)
        name = "TLE";
    title[0] = '\0';
    while ((p = next_line(p, cur, sizeof cur, &too_long))) {
        lineno++;
        if (too_long) {
            snprintf(err, n, "%s:%d: line longer than %d characters", name, lineno, LINE_BUF);
            goto bad;
        }
        if (control_char(cur)) {
            snprintf(err, n, "%s:%d: control character in the line", name, lineno);
            goto bad;
        }
        if (!have1 && (blank(cur) || cur[0] == '#'))
            continue;
        if (have1) {
            if (cur[0] != '2') {
                snprintf(err, n, "%s:%d: line 2 of the set of line %d expected, not '%.20s'",
                         name, lineno, l1_line, cur);
                goto bad;
            }
            if (grow(set, &cap) < 0) {
                snprintf(err, n, "%s:%d: out of memory", name, lineno);
                goto bad;
            }
            memset(&set->e[set->n], 0, sizeof(set->e[0]));
            if (parse_lines(prev1, cur, (flags & TLE_VERIFICATION) != 0, &set->e[set->n].tle,
                            &set->e[set->n], why, sizeof why) < 0) {
                snprintf(err, n, "%s:%d: %s", name, strncmp(why, "line 1", 6) ? lineno : l1_line,
                         why);
                goto bad;
            }
            snprintf(set->e[set->n].name, TLE_NAME_MAX, "%s", title);
            set->e[set->n].line = l1_line;
            set->n++;
            have1 = 0;
            title[0] = '\0';
        } else if (cur[0] == '1' && cur[1] == ' ') {
            snprintf(prev1, sizeof prev1, "%s", cur);
            l1_line = lineno;
            have1 = 1;
        } else if (cur[0] == '2' && cur[1] == ' ') {
            snprintf(err, n, "%s:%d: a line 2 without its line 1", name, lineno);
            goto bad;
        } else {
            /* a name line: "0 NAME" (3LE) or the plain title */
            const char *s = cur[0] == '0' && cur[1] == ' ' ? cur + 2 : cur;
            size_t k;
            if (title[0]) {
                snprintf(err, n, "%s:%d: two name lines in a row (or a malformed line 1: '%.20s')",
                         name, lineno, cur);
                goto bad;
            }
            k = strlen(s) < sizeof title - 1 ? strlen(s) : sizeof title - 1;
            memcpy(title, s, k);
            title[k] = '\0';
            for (k = strlen(title); k > 0 && strchr(" \r\t", title[k - 1]); k--)
                title[k - 1] = '\0';
            if (!title[0])
                snprintf(title, sizeof title, "%s", "?");
        }
    }
    if (have1) {
        snprintf(err, n, "%s:%d: line 1 without its line 2 at the end of the file", name, l1_line);
        goto bad;
    }
    if (set->n == 0) {
        snprintf(err, n, "%s:%d: no element set in the file", name, lineno);
        goto bad;
    }
    return 0;
bad:
    free(set->e);
    memset(set, 0, sizeof(*set));
    return -1;
}

int
tle_parse(const char *text, const char *name, tle_set *set, char *err, size_t n)
{
    return tle_parse_flags(text, name, 0, set, err, n);
}

int
tle_load(const char *path, tle_set *set, char *err, size_t n)
{
    char *buf;
    int st;
    if (set)
        memset(set, 0, sizeof(*set));
    if (!(buf = textfile_read(path, 256L << 20, NULL, err, n)))
        return -1;
    st = tle_parse(buf, path, set, err, n);
    free(buf);
    return st;
}

void
tle_free(tle_set *set)
{
    if (!set)
        return;
    free(set->e);
    memset(set, 0, sizeof(*set));
}

const tle_entry *
tle_find(const tle_set *set, long satnum)
{
    const tle_entry *best = NULL;
    int i;
    if (!set)
        return NULL;
    for (i = 0; i < set->n; i++) {
        const sc_tle *t = &set->e[i].tle;
        if (t->satnum != satnum)
            continue;
        if (!best || t->jd_epoch + t->jd_epoch_frac >= best->tle.jd_epoch + best->tle.jd_epoch_frac)
            best = &set->e[i];
    }
    return best;
}

int
tle_epoch(const sc_tle *t, const sc_leap_table *lt, sc_epoch *tai)
{
    sc_civil c;
    double day, sod;
    int st;
    sc_epoch e;
    if (!t || !tai)
        return SC_EINVAL;
    /* 0h UTC of the epoch's day, then the fraction as UTC seconds (a TLE's
     * epoch is never inside a leap second) */
    day = floor(t->epoch_days);
    {
        int iy, im, id;
        double djm0, djm, fd;
        if (eraCal2jd(t->epoch_year, 1, 1, &djm0, &djm) != 0 ||
            eraJd2cal(djm0, djm + day - 1.0, &iy, &im, &id, &fd) != 0)
            return SC_EINVAL;
        c.year = iy;
        c.month = im;
        c.day = id;
    }
    c.hour = c.minute = 0;
    c.second = 0.0;
    if ((st = sc_time_from_utc(lt, &c, &e)) < 0)
        return st;
    sod = t->jd_epoch_frac * 86400.0;
    e.s += (int64_t)floor(sod);
    e.f += sod - floor(sod);
    *tai = e;
    return st;
}

/* +-.NNNNN x 10^E as "SNNNNNsE" (8 characters) */
static void
implied_text(double v, char out[16])
{
    double a = fabs(v), m;
    int e = 0;
    long mi;
    if (a < 1e-10 || !isfinite(a)) {
        snprintf(out, 16, " 00000-0");
        return;
    }
    e = (int)floor(log10(a)) + 1;
    m = a / pow(10.0, e);
    mi = lround(m * 1e5);
    if (mi >= 100000) {
        mi = 10000;
        e++;
    }
    if (e > 9)
        e = 9, mi = 99999;
    if (e < -9) {
        snprintf(out, 16, " 00000-0");
        return;
    }
    snprintf(out, 16, "%c%05d%c%d", v < 0 ? '-' : ' ', (int)(mi % 100000), e < 0 ? '-' : '+',
             abs(e) % 10);
}

static void
satnum_text(long satnum, char out[16])
{
    if (satnum >= 100000 && satnum <= 339999) {
        int k = (int)(satnum / 10000) - 10;  /* 0 = A */
        char c = (char)('A' + k);
        if (c >= 'I')
            c++;
        if (c >= 'O')
            c++;
        snprintf(out, 16, "%c%04d", c, (int)(satnum % 10000));
    } else {
        snprintf(out, 16, "%05d", (int)(satnum % 100000));
    }
}

int
tle_format(const sc_tle *t, char line1[70], char line2[70])
{
    char sat[16], nd[16], bs[16], ndot[24], buf1[128], buf2[128];
    double ndot_rev = t->ndot * XPDOTP * MIN_PER_DAY, deg[4];
    double nrev = t->no_kozai_rad_min * XPDOTP;
    long ecc = lround(t->ecco * 1e7);
    int i;
    if (!(t->ecco >= 0.0 && ecc <= 9999999) || !(nrev > 0.0 && nrev < 100.0) ||
        !(fabs(ndot_rev) < 1.0) || t->satnum < 0 || t->satnum > 339999 ||
        t->epoch_year < 1957 || t->epoch_year > 2056)
        return -1;
    satnum_text(t->satnum, sat);
    implied_text(t->nddot * XPDOTP * MIN_PER_DAY * MIN_PER_DAY, nd);
    implied_text(t->bstar, bs);
    snprintf(ndot, sizeof ndot, "%c.%08d", ndot_rev < 0 ? '-' : ' ',
             (int)(lround(fabs(ndot_rev) * 1e8) % 100000000));
    deg[0] = t->inclo_rad / SC_DEG_RAD;
    deg[1] = fmod(t->nodeo_rad / SC_DEG_RAD + 360.0, 360.0);
    deg[2] = fmod(t->argpo_rad / SC_DEG_RAD + 360.0, 360.0);
    deg[3] = fmod(t->mo_rad / SC_DEG_RAD + 360.0, 360.0);
    for (i = 1; i < 4; i++)
        if (deg[i] >= 359.99995)   /* would print as 360.0000 */
            deg[i] = 0.0;
    snprintf(buf1, sizeof buf1, "1 %s%c %-8.8s %02d%012.8f %s %s %s %d %4d0", sat,
             t->classification ? t->classification : 'U', t->intldesg, t->epoch_year % 100,
             t->epoch_days, ndot, nd, bs, t->ephtype % 10, t->elnum % 10000);
    snprintf(buf2, sizeof buf2, "2 %s %8.4f %8.4f %07ld %8.4f %8.4f %11.8f%5ld0", sat, deg[0],
             deg[1], ecc, deg[2], deg[3], nrev, labs(t->revnum) % 100000);
    if (strlen(buf1) != TLE_COLS || strlen(buf2) != TLE_COLS)
        return -1;
    buf1[68] = (char)('0' + checksum(buf1));
    buf2[68] = (char)('0' + checksum(buf2));
    memcpy(line1, buf1, 70);
    memcpy(line2, buf2, 70);
    return 0;
}

int
tle_set_epoch(sc_tle *t, const sc_leap_table *lt, sc_epoch tai)
{
    sc_civil c;
    double djm0, djm, djm1, sod, frac;
    int st = sc_time_to_utc(lt, tai, &c);
    if (st < 0)
        return st;
    if (eraCal2jd(c.year, 1, 1, &djm0, &djm1) != 0 || eraCal2jd(c.year, c.month, c.day, &djm0, &djm) != 0)
        return SC_EINVAL;
    sod = c.hour * 3600.0 + c.minute * 60.0 + c.second;
    /* the format's 8 decimals of a day (0.864 ms): the epoch is what the
     * text says */
    frac = floor(sod / 86400.0 * 1e8 + 0.5) / 1e8;
    if (frac >= 1.0)
        frac = 1.0 - 1e-8;
    t->epoch_year = c.year;
    t->epoch_days = (djm - djm1 + 1.0) + frac;
    t->jd_epoch = djm0 + djm;
    t->jd_epoch_frac = frac;
    return st;
}
