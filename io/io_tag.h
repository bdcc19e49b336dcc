/*
 * io_tag.h - time tags of frames: the timing system's tag carried in the
 * frame (UTC day of year, second of day, nanoseconds), or the host's
 * receive time (CLOCK_REALTIME, read right after the poll woke, assumed
 * disciplined to the timing system) minus a configured latency.  Both are
 * turned into TAI epochs (selfcal/time.h) with the leap-second table.
 *
 * Cost: the calendar work (sc_time_from_utc, the leap table) is done once
 * per UTC day and cached, so a tag costs a few additions.
 */
#ifndef SELFCAL_IO_TAG_H
#define SELFCAL_IO_TAG_H

#include <stdint.h>

#include "selfcal/time.h"

/* a host clock reading: CLOCK_REALTIME, POSIX seconds since 1970 (UTC,
 * leap seconds not counted) and nanoseconds */
typedef struct {
    int64_t sec;
    int32_t nsec;
} io_stamp;

/* io_stamp_now - CLOCK_REALTIME now */
io_stamp io_stamp_now(void);

typedef struct {
    const sc_leap_table *lt;      /* NULL: ERFA's table */
    int year;                     /* year of the first unit tag, which is
                                     then carried on from tag to tag (a
                                     day-1 tag after day 365/366 is the
                                     next year's); 0: each tag in the year
                                     that puts it nearest the host time */
    int c_year, c_doy;            /* cached day of the unit tags */
    sc_epoch c_day0;              /* its 0h UTC as TAI */
    int c_leap;                   /* that day ends with a leap second */
    int c_status;
    int64_t h_day;                /* cached POSIX day of host stamps */
    sc_epoch h_day0;
    int h_status;
    int have_ref, ref_year;       /* fixed year: the previous tag's year */
    double ref_posix;             /* ... and the tag (POSIX s) */
    unsigned long n_stale;        /* tags past the leap table's validity */
} io_tagger;

/* io_tagger_init - lt may be NULL (ERFA's table); year 0 = nearest */
void io_tagger_init(io_tagger *tg, const sc_leap_table *lt, int year);

/*
 * io_tag_unit - a frame's UTC tag as a TAI epoch.
 * Given: doy 1..366, sod 0..86400 (86400 only on a day that ends with a
 * leap second), ns < 1e9; host the receive stamp (used only when
 * tg->year is 0, to pick the year: of host's year -1, 0, +1 the one whose
 * tag lies nearest the host time, within half a year of it).  With a
 * fixed year the first tag is in that year and each later one in the
 * year, of the previous tag's -1, 0, +1, that puts it nearest the
 * previous tag (within half a year): a pass across 1 January keeps both
 * halves, a tag of day 366 in a common year is no day at all.
 * Returned: *t = TAI of 0h of that day + sod, f = ns * 1e-9 (the same
 * single rounding as the observation CSV reader's, so a tag decodes to
 * the same epoch as its ISO text).
 * Status: SC_OK, SC_WARN_LEAP_STALE, SC_EINVAL (day 366 of a common year,
 * sod 86400 on a day without a leap second, fields out of range).
 * A refused tag leaves the reference for the next one unchanged.
 */
int io_tag_unit(io_tagger *tg, unsigned doy, uint32_t sod, uint32_t ns,
                const io_stamp *host, sc_epoch *t);

/*
 * io_tag_host - a host stamp minus latency_s as a TAI epoch.
 * Notes: POSIX time repeats the second 23:59:60 as 00:00:00; a stamp
 * inside a positive leap second is therefore one second late (documented
 * limitation of every POSIX clock; the unit's own tag has no such hole).
 * Status: SC_OK, SC_WARN_LEAP_STALE, SC_EINVAL (nsec out of range, NaN
 * latency, before 1972).
 */
int io_tag_host(io_tagger *tg, const io_stamp *host, double latency_s, sc_epoch *t);

/* io_doy_to_date - day of year -> month, day; -1 if doy is not in year */
int io_doy_to_date(int year, unsigned doy, int *month, int *day);

/* io_date_to_doy - month, day -> day of year (no checks beyond ranges) */
unsigned io_date_to_doy(int year, int month, int day);

#endif
