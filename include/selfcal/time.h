/*
 * selfcal/time.h - absolute epochs without loss to 1 ns, UTC <-> TAI with
 * leap seconds, ISO-8601 text, Julian dates for ERFA.
 *
 * Representation: an sc_epoch counts TAI seconds since 2000-01-01T00:00:00
 * TAI as an integer part s and a fraction f in [0, 1).  TAI is uniform, so
 * differences of epochs are physical durations; TT = TAI + 32.184 s.
 * Inside a pass, arithmetic uses double seconds relative to an epoch T0
 * (sc_time_diff / sc_time_add).
 *
 * Leap seconds: ERFA's eraDat carries a compiled-in table that goes stale;
 * the system's tzdata file leap-seconds.list (IERS/NIST format) carries a
 * newer one with an expiry date.  The library does no file I/O: the caller
 * reads the file into memory and hands the text to sc_leap_parse().  Every
 * conversion takes an optional table (NULL = ERFA only).  Past the last
 * source's validity the conversion still succeeds, assumes no new leap
 * second, and returns SC_WARN_LEAP_STALE.
 */
#ifndef SELFCAL_TIME_H
#define SELFCAL_TIME_H

#include <stddef.h>
#include <stdint.h>
#include "selfcal/api.h"

SC_BEGIN_DECLS

/* TAI seconds since 2000-01-01T00:00:00 TAI = s + f, 0 <= f < 1 */
typedef struct {
    int64_t s;
    double f;
} sc_epoch;

/* a UTC calendar date and time; second in [0, 60), or [60, 61) inside a
 * positive leap second */
typedef struct {
    int year, month, day;
    int hour, minute;
    double second;
} sc_civil;

#define SC_LEAP_MAX 64

/* a leap-second table: TAI-UTC (s) in force from each UTC date on */
typedef struct {
    int n;
    struct {
        long mjd;         /* UTC date (MJD, 0h) from which dat applies */
        double dat_s;     /* TAI - UTC, seconds */
    } entry[SC_LEAP_MAX];
    long expiry_mjd;      /* file's "#@" expiry (MJD), 0 if none */
    long updated_mjd;     /* file's "#$" last update (MJD), 0 if none */
} sc_leap_table;

/*
 * sc_leap_parse - read a leap-seconds.list text (IERS / NIST / tzdata).
 * Given:
 *   text    NUL-terminated contents of the file (the caller reads it: the
 *           library does no file I/O)
 * Returned:
 *   *t      the table: one entry per data line "NTP-seconds TAI-UTC
 *           [# comment]", the "#@" expiry and "#$" last-update stamps as MJD
 * Status: SC_OK; SC_EPARSE (with *t untouched) for a line that is not a
 *   comment, a blank or a well-formed entry, an instant that is not 0h UTC
 *   or is before 1972, dates out of order, a step of TAI-UTC other than
 *   +-1 s, no entry at all, or an expiry not after the last entry;
 *   SC_EFULL for more than SC_LEAP_MAX entries; SC_EINVAL for NULL.
 * Notes:
 *   1. NTP seconds count from 1900-01-01T00:00:00 (MJD 15020).
 *   2. The "#h" SHA-1 line is not verified; the structural checks above
 *      catch truncation and most garbling.
 * References: IERS Bulletin C; the file's own header.
 */
int sc_leap_parse(sc_leap_table *t, const char *text);

/*
 * sc_time_dat - TAI-UTC at a UTC date.
 * Given:
 *   lt      parsed leap-seconds.list, or NULL for ERFA's table only
 *   y,m,d   UTC Gregorian calendar date
 * Returned:
 *   *dat_s  TAI - UTC in force on that day, s (an integer from 1972 on)
 * Status: SC_OK; SC_WARN_LEAP_STALE when the date is past the validity of
 *   both sources (the list: its "#@" expiry, or its last entry if it has
 *   none; ERFA: the years eraDat calls dubious, 2027 on for ERFA 2.0.0):
 *   the last known value is returned, no new leap second assumed;
 *   SC_EINVAL for an invalid date or one before 1972 (selfcal does not
 *   model the rubber seconds of 1960-1971).
 * Notes:
 *   1. Both sources are prefixes of the same IERS table, so "the newer
 *      wins" is decided by the later last change: the list if its last
 *      entry is not older than ERFA's, ERFA otherwise.
 *   2. ERFA's table is only read (eraDat, eraGetLeapSeconds), never set:
 *      eraSetLeapSeconds changes a process-global.
 * References: IERS Bulletin C; ERFA eraDat.
 */
int sc_time_dat(const sc_leap_table *lt, int y, int m, int d, double *dat_s);

/*
 * sc_time_from_utc - UTC calendar -> epoch.
 * Given:
 *   lt      leap table or NULL (see sc_time_dat)
 *   utc     UTC date and time; second in [0, 60), or [60, 61) in the last
 *           minute of a day that ends with a leap second
 * Returned:
 *   *t      TAI epoch; t->f is utc->second minus its integer part, exact
 * Status: as sc_time_dat for the day; SC_EINVAL for fields out of range,
 *   NaN, or a second 60 on a day (or minute) without a leap second.
 */
int sc_time_from_utc(const sc_leap_table *lt, const sc_civil *utc, sc_epoch *t);

/*
 * sc_time_to_utc - epoch -> UTC calendar.
 * Given: lt (or NULL), t (f need not be normalised).
 * Returned: *utc; inside a leap second 23:59:60.x.
 * Status: as sc_time_dat; SC_EINVAL for a non-finite f or an epoch before
 *   1972-01-01 UTC.
 * Notes: utc->second = integer second + f in double: about 7e-15 s of
 *   resolution near 60 s, far below 1 ns.
 */
int sc_time_to_utc(const sc_leap_table *lt, sc_epoch t, sc_civil *utc);

/*
 * sc_time_parse_iso - parse "YYYY-MM-DDThh:mm:ss[.f...][Z]" (or ' ' for 'T').
 * Given: s, NUL-terminated text; exactly 4, 2, 2, 2, 2, 2 digits; any
 *   number (>= 1) of fractional digits: the first 9 are kept exactly (as
 *   an integer count of ns), the rest are rounded into the double.
 * Returned: *utc.
 * Status: SC_OK; SC_EPARSE for anything else: fields out of range (month
 *   13, 30 February, hour 24, minute 60, second 61), a '.' without digits,
 *   time-zone offsets, lower-case 't', leading or trailing characters;
 *   SC_EINVAL for NULL.
 * Notes: a second of 60 is accepted here; whether that day has a leap
 *   second is checked by sc_time_from_utc.
 */
int sc_time_parse_iso(const char *s, sc_civil *utc);

/*
 * sc_time_format_iso - "YYYY-MM-DDThh:mm:ss[.fff...]Z".
 * Given: utc; ndigits 0..9 fractional digits; buf of n bytes.
 * Returned: buf, NUL-terminated (20 + ndigits (+1 for the '.') characters).
 * Status: SC_OK; SC_EFULL if n is too small (buf untouched); SC_EINVAL for
 *   an invalid date, fields out of range, NaN, ndigits outside 0..9.
 * Notes:
 *   1. The second is rounded to ndigits (halves away from zero) and the
 *      carry runs into minute, hour, day, month and year.
 *   2. A civil time carries no leap-second knowledge: a minute is taken to
 *      have 61 s only when utc->second is already >= 60.  So
 *      2016-12-31T23:59:59.9999999996 becomes 2017-01-01T00:00:00.000000000
 *      here although that day has a second 60; sc_time_to_iso, which rounds
 *      on the TAI scale, gives 23:59:60.000000000.
 */
int sc_time_format_iso(const sc_civil *utc, int ndigits, char *buf, size_t n);

/*
 * sc_time_from_iso - ISO UTC text straight to an epoch.
 * Given: lt (or NULL), s as for sc_time_parse_iso.
 * Returned: *t; the fractional digits go straight into t->f (one rounding
 *   of the exact ns count into a double, |err| < 1.2e-16 s).
 * Status: SC_EPARSE as sc_time_parse_iso; then as sc_time_from_utc.
 */
int sc_time_from_iso(const sc_leap_table *lt, const char *s, sc_epoch *t);

/*
 * sc_time_to_iso - epoch to ISO UTC text, leap-second aware rounding.
 * Given: lt (or NULL), t, ndigits 0..9, buf of n bytes.
 * Returned: buf as sc_time_format_iso.
 * Status: as sc_time_to_utc; SC_EFULL, SC_EINVAL as sc_time_format_iso.
 * Notes: the epoch is rounded to ndigits on the uniform TAI scale before
 *   it is turned into UTC, so a carry runs into a leap second and out of
 *   it correctly (0.4 ns before 23:59:60 gives 23:59:60.000000000).
 */
int sc_time_to_iso(const sc_leap_table *lt, sc_epoch t, int ndigits, char *buf, size_t n);

/*
 * sc_time_diff - a - b in seconds.
 * Notes: the integer parts are subtracted exactly first; the result
 *   carries the double's relative precision of the difference itself
 *   (1 ns kept next to 1e9 s).
 */
double sc_time_diff(sc_epoch a, sc_epoch b);

/*
 * sc_time_add - t + dt_s seconds, normalised so that 0 <= f < 1.
 * Notes: dt_s is split into an integer and an exact fractional part.  A
 *   non-finite dt_s, or |dt_s| > 1e15 s, returns f = NaN (this routine has
 *   no status; the NaN makes every later conversion fail with SC_EINVAL).
 */
sc_epoch sc_time_add(sc_epoch t, double dt_s);

/*
 * sc_time_norm - bring f into [0, 1), moving whole seconds into s.
 * Notes: a non-finite f or |f| > 1e15 gives f = NaN, as sc_time_add.
 */
sc_epoch sc_time_norm(sc_epoch t);

/*
 * sc_time_jd_tai, sc_time_jd_tt, sc_time_jd_ut1 - two-part Julian dates
 * for ERFA routines.
 * Given: t; for UT1, ut1_tai_s = UT1 - TAI (s) = (UT1 - UTC) - (TAI - UTC).
 * Returned: jd1 = JD at 0h of the TAI day (2451544.5 + whole days since
 *   2000-01-01), jd2 = seconds of that day (+ 32.184 s for TT,
 *   + ut1_tai_s for UT1) / 86400 (jd2 may leave [0, 1) by the offset).
 * Notes: the split keeps about 1e-11 s of resolution (ulp of jd2), the best
 *   a two-part JD offers; ERFA takes jd1 + jd2 in any split.
 * References: ERFA/SOFA "Time scale transformations" cookbook.
 */
void sc_time_jd_tai(sc_epoch t, double *jd1, double *jd2);
void sc_time_jd_tt(sc_epoch t, double *jd1, double *jd2);
void sc_time_jd_ut1(sc_epoch t, double ut1_tai_s, double *jd1, double *jd2);

SC_END_DECLS

#endif
