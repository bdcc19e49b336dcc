/*
 * eop.c - IERS Earth orientation files and their interpolation (eop.h).
 *
 * finals2000A columns (1-based, the IERS readme.finals2000A): 1-6 date,
 * 8-15 MJD, 17 flag of the polar motion (I / P), 19-27 PM-x, 38-46 PM-y
 * (arcsec), 58 flag of UT1, 59-68 UT1-UTC (s), 96 flag of the nutation,
 * 98-106 dX, 117-125 dY (mas).  A line whose polar motion is blank ends
 * the data (the file's tail past the predictions).
 * EOP 20 C04: '#' comment lines, then "YR MM DD HH MJD x y UT1-UTC dX dY
 * ..." separated by blanks (x, y arcsec, UT1-UTC s, dX dY mas).
 */
#include "eop.h"
#include "textfile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/constants.h"

#define AS_RAD (SC_PI / (180.0 * 3600.0))

/* a fixed-width field (1-based columns a..b) as a number; 1 blank, 0 ok,
 * -1 not a number */
static int
field(const char *line, size_t len, int a, int b, double *x)
{
    char buf[32], *e;
    int i, k = 0;
    for (i = a - 1; i < b && (size_t)i < len && k < (int)sizeof(buf) - 1; i++)
        buf[k++] = line[i];
    buf[k] = '\0';
    for (i = 0; buf[i] == ' '; i++)
        ;
    if (!buf[i])
        return 1;
    errno = 0;
    *x = strtod(buf + i, &e);
    while (*e == ' ')
        e++;
    return (*e || errno || !isfinite(*x)) ? -1 : 0;
}

static char
flag_at(const char *line, size_t len, int col)
{
    return (size_t)col <= len ? line[col - 1] : ' ';
}

static int
sane(const eop_row *r)
{
    return fabs(r->xp_as) < 2.0 && fabs(r->yp_as) < 2.0 && fabs(r->dut1_s) < 1.0 &&
           fabs(r->dx_mas) < 100.0 && fabs(r->dy_mas) < 100.0 && r->mjd > 30000 &&
           r->mjd < 100000;
}

/* one finals2000A line: 1 row, 0 end of the data, -1 bad */
static int
finals_line(const char *line, size_t len, eop_row *r, const char **why)
{
    double v;
    char fp = flag_at(line, len, 17), fu = flag_at(line, len, 58);
    memset(r, 0, sizeof(*r));
    if (len < 68) {
        *why = "line shorter than the UT1-UTC column (68)";
        return len < 27 ? 0 : -1;
    }
    if (field(line, len, 8, 15, &r->mjd) != 0) {
        *why = "no MJD in columns 8-15";
        return -1;
    }
    if (field(line, len, 19, 27, &r->xp_as) == 1)
        return 0;   /* no polar motion: past the predictions */
    if (field(line, len, 19, 27, &r->xp_as) < 0 || field(line, len, 38, 46, &r->yp_as) != 0 ||
        field(line, len, 59, 68, &r->dut1_s) != 0) {
        *why = "PM-x (19-27), PM-y (38-46) or UT1-UTC (59-68) not a number";
        return -1;
    }
    if ((fp != 'I' && fp != 'P') || (fu != 'I' && fu != 'P')) {
        *why = "flag in column 17 or 58 not I or P";
        return -1;
    }
    if (field(line, len, 98, 106, &v) == 0)
        r->dx_mas = v;
    if (field(line, len, 117, 125, &v) == 0)
        r->dy_mas = v;
    r->pred = fp == 'P' || fu == 'P';
    if (!sane(r)) {
        *why = "a value out of range (|xp|, |yp| < 2\", |UT1-UTC| < 1 s)";
        return -1;
    }
    return 1;
}

static int
c04_line(const char *line, eop_row *r, const char **why)
{
    double yr, mo, dy, hh;
    memset(r, 0, sizeof(*r));
    if (sscanf(line, "%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &yr, &mo, &dy, &hh, &r->mjd,
               &r->xp_as, &r->yp_as, &r->dut1_s, &r->dx_mas, &r->dy_mas) != 10) {
        *why = "not 'YR MM DD HH MJD x y UT1-UTC dX dY ...'";
        return -1;
    }
    if (!sane(r)) {
        *why = "a value out of range (|xp|, |yp| < 2\", |UT1-UTC| < 1 s)";
        return -1;
    }
    return 1;
}

int
eop_parse(const char *text, const char *name, eop_table *t, char *err, size_t n)
{
    const char *p = text;
    int line = 0, cap = 0, done = 0;
    memset(t, 0, sizeof(*t));
    while (*p && !done) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        char buf[512];
        const char *why = "";
        eop_row r;
        int st;
        line++;
        if (len >= sizeof(buf))
            len = sizeof(buf) - 1;
        memcpy(buf, p, len);
        buf[len] = '\0';
        if (len && buf[len - 1] == '\r')
            buf[--len] = '\0';
        p = nl ? nl + 1 : p + strlen(p);
        if (buf[0] == '#' || strspn(buf, " \t") == len)
            continue;
        if (!t->format)
            t->format = len >= 68 && buf[16] == 'I' ? EOP_FINALS2000A
                        : len >= 68 && buf[16] == 'P' ? EOP_FINALS2000A : EOP_C04;
        st = t->format == EOP_FINALS2000A ? finals_line(buf, len, &r, &why) : c04_line(buf, &r, &why);
        if (st == 0) {
            done = 1;
            break;
        }
        if (st < 0 || (t->n > 0 && fabs(r.mjd - t->row[t->n - 1].mjd - 1.0) > 1e-6)) {
            snprintf(err, n, "%s:%d: %s", name, line,
                     st < 0 ? why : "not the day after the previous line (daily values wanted)");
            eop_free(t);
            return -1;
        }
        if (t->n == cap) {
            size_t nc = cap ? 2 * (size_t)cap : 512;
            eop_row *nr = nc <= 1000000 ? realloc(t->row, nc * sizeof(*nr)) : NULL;
            if (!nr) {
                snprintf(err, n, "%s: out of memory", name);
                eop_free(t);
                return -1;
            }
            t->row = nr;
            cap = (int)nc;
        }
        t->row[t->n++] = r;
        if (!r.pred)
            t->last_observed_mjd = r.mjd;
    }
    if (t->n < 4) {
        snprintf(err, n, "%s: %d daily values (at least 4 wanted): not an IERS finals2000A or "
                 "EOP 20 C04 file", name, t->n);
        eop_free(t);
        return -1;
    }
    return 0;
}

int
eop_load(const char *path, eop_table *t, char *err, size_t n)
{
    char *buf;
    int st;
    memset(t, 0, sizeof(*t));
    if (!(buf = textfile_read(path, 64L << 20, NULL, err, n)))
        return -1;
    st = eop_parse(buf, path, t, err, n);
    free(buf);
    return st;
}

void
eop_free(eop_table *t)
{
    free(t->row);
    memset(t, 0, sizeof(*t));
}

int
eop_at_mjd(const eop_table *t, double mjd, eop_value *v)
{
    const eop_row *r;
    double x[4], ut[4], ref, w[4];
    int i0, k, j, pred = 0;
    memset(v, 0, sizeof(*v));
    if (!t || t->n < 4 || !isfinite(mjd))
        return -1;
    r = t->row;
    if (mjd < r[0].mjd || mjd > r[t->n - 1].mjd) {
        const eop_row *e = mjd < r[0].mjd ? &r[0] : &r[t->n - 1];
        v->quality = mjd < r[0].mjd ? EOP_BEFORE_FILE : EOP_PAST_FILE;
        v->days_outside = fabs(mjd - e->mjd);
        v->xp_rad = e->xp_as * AS_RAD;
        v->yp_rad = e->yp_as * AS_RAD;
        v->dut1_s = e->dut1_s;
        v->dx_rad = e->dx_mas * 1e-3 * AS_RAD;
        v->dy_rad = e->dy_mas * 1e-3 * AS_RAD;
        return v->quality;
    }
    /* the stencil: the day at or before mjd, one before, two after
     * (shifted inside the table at its ends) */
    i0 = (int)floor(mjd - r[0].mjd) - 1;
    if (i0 < 0)
        i0 = 0;
    if (i0 > t->n - 4)
        i0 = t->n - 4;
    for (k = 0; k < 4; k++) {
        x[k] = r[i0 + k].mjd;
        pred |= r[i0 + k].pred;
    }
    for (k = 0; k < 4; k++) {
        w[k] = 1.0;
        for (j = 0; j < 4; j++)
            if (j != k)
                w[k] *= (mjd - x[j]) / (x[k] - x[j]);
    }
    /* UT1 - UTC continuous across a leap second: relative to the day the
     * epoch lies in (its UTC) */
    k = (int)floor(mjd - x[0]);
    if (k > 3)
        k = 3;
    ref = r[i0 + k].dut1_s;
    for (j = 0; j < 4; j++) {
        ut[j] = r[i0 + j].dut1_s;
        ut[j] -= floor(ut[j] - ref + 0.5);
    }
    for (k = 0; k < 4; k++) {
        v->xp_rad += w[k] * r[i0 + k].xp_as * AS_RAD;
        v->yp_rad += w[k] * r[i0 + k].yp_as * AS_RAD;
        v->dut1_s += w[k] * ut[k];
        v->dx_rad += w[k] * r[i0 + k].dx_mas * 1e-3 * AS_RAD;
        v->dy_rad += w[k] * r[i0 + k].dy_mas * 1e-3 * AS_RAD;
    }
    v->quality = pred ? EOP_PREDICTED : EOP_OBSERVED;
    return v->quality;
}

double
eop_mjd_utc(const sc_leap_table *lt, sc_epoch tai)
{
    sc_civil c;
    double djm0, djm;
    if (sc_time_to_utc(lt, tai, &c) < 0 || eraCal2jd(c.year, c.month, c.day, &djm0, &djm) != 0)
        return NAN;
    /* a leap second's 60th second counts into the day's last second */
    return djm + (c.hour * 3600.0 + c.minute * 60.0 + (c.second < 60 ? c.second : 59.999999999)) /
                 86400.0;
}

int
eop_at(const eop_table *t, const sc_leap_table *lt, sc_epoch tai, eop_value *v)
{
    return eop_at_mjd(t, eop_mjd_utc(lt, tai), v);
}

const char *
eop_quality_text(int q)
{
    switch (q) {
    case EOP_OBSERVED: return "observed";
    case EOP_PREDICTED: return "predicted";
    case EOP_BEFORE_FILE: return "before the file";
    case EOP_PAST_FILE: return "past the file's end";
    default: return "none";
    }
}
