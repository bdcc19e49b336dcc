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

#ifdef __cplusplus
extern "C" {
#endif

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
} sc_leap_table;

/*
 * sc_leap_parse - read a leap-seconds.list text (NTP-seconds / TAI-UTC
 * lines, "#@" expiry line, other '#' lines comments).
 * Given: text, NUL-terminated contents of the file.
 * Returned: *t filled.  Status: SC_OK, SC_EPARSE (with *t untouched), SC_EFULL.
 */
int sc_leap_parse(sc_leap_table *t, const char *text);

/*
 * sc_time_dat - TAI-UTC (s) at a UTC date.
 * Given: lt (NULL = ERFA only), UTC calendar date y,m,d.
 * Returned: *dat_s.  Status: SC_OK; SC_WARN_LEAP_STALE past the validity of
 * both the table and ERFA (no new leap second assumed); SC_EINVAL for an
 * invalid date or one before 1972 (selfcal does not model rubber seconds).
 * Notes: the newer of the two sources wins where they overlap.
 */
int sc_time_dat(const sc_leap_table *lt, int y, int m, int d, double *dat_s);

/* sc_time_from_utc - UTC calendar -> epoch.  Status as sc_time_dat, plus
 * SC_EINVAL for a second of 60 on a day without a leap second. */
int sc_time_from_utc(const sc_leap_table *lt, const sc_civil *utc, sc_epoch *t);

/* sc_time_to_utc - epoch -> UTC calendar (second 60.x inside a leap
 * second).  Status as sc_time_dat. */
int sc_time_to_utc(const sc_leap_table *lt, sc_epoch t, sc_civil *utc);

/*
 * sc_time_parse_iso - parse "YYYY-MM-DDThh:mm:ss[.fffffffff][Z]" (also ' '
 * for 'T'; up to 9 fractional digits kept exactly, more are rounded).
 * Returned: *utc.  Status: SC_OK or SC_EPARSE (fields out of range, e.g.
 * month 13, second 61, trailing junk).  A second of 60 is accepted here;
 * whether that day has a leap second is checked by sc_time_from_utc.
 */
int sc_time_parse_iso(const char *s, sc_civil *utc);

/*
 * sc_time_format_iso - "YYYY-MM-DDThh:mm:ss.fff...Z" with ndigits (0..9)
 * fractional digits, rounded, carrying into the minute etc. correctly.
 * Status: SC_OK, SC_EFULL if n is too small, SC_EINVAL.
 */
int sc_time_format_iso(const sc_civil *utc, int ndigits, char *buf, size_t n);

/* convenience: parse ISO UTC text straight to an epoch / format an epoch */
int sc_time_from_iso(const sc_leap_table *lt, const char *s, sc_epoch *t);
int sc_time_to_iso(const sc_leap_table *lt, sc_epoch t, int ndigits, char *buf, size_t n);

/* a - b in seconds (exact to the double's precision of the difference) */
double sc_time_diff(sc_epoch a, sc_epoch b);

/* t + dt seconds, normalised so that 0 <= f < 1 */
sc_epoch sc_time_add(sc_epoch t, double dt_s);

/* normalise an epoch whose f is outside [0, 1) */
sc_epoch sc_time_norm(sc_epoch t);

/* two-part Julian dates for ERFA: TAI, TT, and UT1 given UT1-TAI (s) */
void sc_time_jd_tai(sc_epoch t, double *jd1, double *jd2);
void sc_time_jd_tt(sc_epoch t, double *jd1, double *jd2);
void sc_time_jd_ut1(sc_epoch t, double ut1_tai_s, double *jd1, double *jd2);

#ifdef __cplusplus
}
#endif
#endif
