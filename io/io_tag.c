/*
 * io_tag.c - unit and host time tags as TAI epochs (io_tag.h).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>
#include <time.h>

#include "io_tag.h"
#include "selfcal/status.h"

static int
is_leap_year(int y)
{
    return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

static const int mdays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};

int
io_doy_to_date(int year, unsigned doy, int *month, int *day)
{
    int m, d = (int)doy;
    if (doy < 1 || doy > (unsigned)(is_leap_year(year) ? 366 : 365))
        return -1;
    for (m = 0; m < 12; m++) {
        int len = mdays[m] + (m == 1 && is_leap_year(year));
        if (d <= len)
            break;
        d -= len;
    }
    *month = m + 1;
    *day = d;
    return 0;
}

unsigned
io_date_to_doy(int year, int month, int day)
{
    int m;
    unsigned doy = (unsigned)day;
    for (m = 1; m < month && m <= 12; m++)
        doy += (unsigned)(mdays[m - 1] + (m == 2 && is_leap_year(year)));
    return doy;
}

io_stamp
io_stamp_now(void)
{
    struct timespec ts;
    io_stamp s;
    clock_gettime(CLOCK_REALTIME, &ts);
    s.sec = (int64_t)ts.tv_sec;
    s.nsec = (int32_t)ts.tv_nsec;
    return s;
}

void
io_tagger_init(io_tagger *tg, const sc_leap_table *lt, int year)
{
    memset(tg, 0, sizeof *tg);
    tg->lt = lt;
    tg->year = year;
    tg->c_doy = -1;
    tg->h_day = INT64_MIN;
}

/* 0h UTC of year/doy as TAI, and whether the day ends with a leap second */
static int
day_start(const sc_leap_table *lt, int year, unsigned doy, sc_epoch *t0, int *leap)
{
    sc_civil c;
    sc_epoch next;
    int st, st2;
    memset(&c, 0, sizeof c);
    c.year = year;
    if (io_doy_to_date(year, doy, &c.month, &c.day) < 0)
        return SC_EINVAL;
    if ((st = sc_time_from_utc(lt, &c, t0)) < 0)
        return st;
    /* the next day's 0h: 86401 TAI seconds later on a leap-second day */
    c.second = 0.0;
    if (doy == (unsigned)(is_leap_year(year) ? 366 : 365)) {
        c.year = year + 1;
        c.month = c.day = 1;
    } else if (io_doy_to_date(year, doy + 1, &c.month, &c.day) < 0) {
        return SC_EINVAL;
    }
    if ((st2 = sc_time_from_utc(lt, &c, &next)) < 0)
        return st2;
    *leap = next.s - t0->s == 86401;
    return st != SC_OK ? st : st2;
}

/* POSIX seconds of year y, day doy, second sod (exact for y >= 1970) */
static double
posix_of(int y, unsigned doy, uint32_t sod)
{
    long days = 365L * (y - 1970) + (y - 1969) / 4 - (y - 1901) / 100 + (y - 1601) / 400;
    return ((double)days + (double)doy - 1.0) * 86400.0 + (double)sod;
}

/* of years cy - 1, cy, cy + 1 the one in which doy exists and puts the tag
 * nearest ref (POSIX s), if within half a year of it; 0 if none */
static int
year_near(int cy, unsigned doy, uint32_t sod, double ref)
{
    int y, best = 0;
    double bestd = 183.0 * 86400.0;
    for (y = cy - 1; y <= cy + 1; y++) {
        double d;
        if (doy < 1 || doy > (unsigned)(is_leap_year(y) ? 366 : 365))
            continue;
        d = fabs(posix_of(y, doy, sod) - ref);
        if (d <= bestd) {
            bestd = d;
            best = y;
        }
    }
    return best;
}

/* the year of a tag: a fixed year until the first tag, then the year that
 * keeps the tag nearest the previous one (so day 1 after day 365 or 366
 * is the next year's, and a late day-365 tag after day 1 the year
 * before); year 0: the year nearest the host stamp.  0: no such year. */
static int
year_for(io_tagger *tg, unsigned doy, uint32_t sod, const io_stamp *host)
{
    time_t hs;
    struct tm tm;
    if (tg->year > 0) {
        if (!tg->have_ref)
            return doy <= (unsigned)(is_leap_year(tg->year) ? 366 : 365) ? tg->year : 0;
        return year_near(tg->ref_year, doy, sod, tg->ref_posix);
    }
    if (!host)
        return 0;
    hs = (time_t)host->sec;
    if (!gmtime_r(&hs, &tm))
        return 0;
    return year_near(tm.tm_year + 1900, doy, sod, (double)host->sec);
}

int
io_tag_unit(io_tagger *tg, unsigned doy, uint32_t sod, uint32_t ns, const io_stamp *host,
            sc_epoch *t)
{
    int year = year_for(tg, doy, sod, host);
    if (year < 1972 || doy < 1 || doy > 366 || sod > 86400 || ns >= 1000000000u)
        return SC_EINVAL;
    if (year != tg->c_year || (int)doy != tg->c_doy) {
        sc_epoch d0;
        int leap = 0, st = day_start(tg->lt, year, doy, &d0, &leap);
        if (st < 0)
            return st;
        tg->c_year = year;
        tg->c_doy = (int)doy;
        tg->c_day0 = d0;
        tg->c_leap = leap;
        tg->c_status = st;
    }
    if (sod == 86400 && !tg->c_leap)
        return SC_EINVAL;
    t->s = tg->c_day0.s + (int64_t)sod;
    t->f = (double)ns * 1e-9;
    if (tg->year > 0) {
        tg->have_ref = 1;
        tg->ref_year = year;
        tg->ref_posix = posix_of(year, doy, sod);
    }
    if (tg->c_status == SC_WARN_LEAP_STALE)
        tg->n_stale++;
    return tg->c_status;
}

int
io_tag_host(io_tagger *tg, const io_stamp *host, double latency_s, sc_epoch *t)
{
    int64_t day, sod;
    sc_epoch e;
    if (!host || host->nsec < 0 || host->nsec >= 1000000000 || !isfinite(latency_s))
        return SC_EINVAL;
    day = host->sec >= 0 ? host->sec / 86400 : -((-host->sec + 86399) / 86400);
    sod = host->sec - day * 86400;
    if (day != tg->h_day) {
        time_t ts = (time_t)(day * 86400);
        struct tm tm;
        sc_civil c;
        int st;
        if (!gmtime_r(&ts, &tm))
            return SC_EINVAL;
        memset(&c, 0, sizeof c);
        c.year = tm.tm_year + 1900;
        c.month = tm.tm_mon + 1;
        c.day = tm.tm_mday;
        if ((st = sc_time_from_utc(tg->lt, &c, &e)) < 0)
            return st;
        tg->h_day = day;
        tg->h_day0 = e;
        tg->h_status = st;
    }
    e.s = tg->h_day0.s + sod;
    e.f = (double)host->nsec * 1e-9;
    *t = latency_s != 0.0 ? sc_time_add(e, -latency_s) : e;
    if (tg->h_status == SC_WARN_LEAP_STALE)
        tg->n_stale++;
    return tg->h_status;
}
