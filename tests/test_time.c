/*
 * test_time.c - epochs, leap seconds, ISO-8601 text, Julian dates.
 *
 * Independent answers: TAI-UTC as published in IERS Bulletin C (and the
 * dates of the leap seconds); ERFA's own UTC->TAI (eraDtf2d + eraUtctai),
 * which knows the leap second days through eraDat; closed-form day
 * arithmetic; round trips.  tests/data/leap-seconds.list is a copy of
 * Debian 12's /usr/share/zoneinfo/leap-seconds.list (expiry 2026-06-28),
 * kept so that the tests do not depend on the machine's tzdata.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/selfcal.h"
#include "testutil.h"

#define DATA_LIST "data/leap-seconds.list"
#define SYSTEM_LIST "/usr/share/zoneinfo/leap-seconds.list"

/* MJD of a Gregorian date, through ERFA (independent of time.c's path) */
static long
mjd_of(int y, int m, int d)
{
    double a, b;
    assert_int_equal(eraCal2jd(y, m, d, &a, &b), 0);
    return (long)b;
}

/* epoch of a UTC instant given TAI-UTC, closed form */
static sc_epoch
closed_epoch(int y, int mo, int d, int h, int mi, int s, int dat)
{
    sc_epoch e;
    e.s = (int64_t)(mjd_of(y, mo, d) - 51544) * 86400 + h * 3600 + mi * 60 + s + dat;
    e.f = 0.0;
    return e;
}

static int
load(const char *path, sc_leap_table *t)
{
    char *txt = tu_read_file(path);
    int st;
    if (!txt)
        return 0;
    st = sc_leap_parse(t, txt);
    free(txt);
    assert_int_equal(st, SC_OK);
    return 1;
}

/* the lists to try: NULL (ERFA only), the copy, the system file if any */
static int
tables(sc_leap_table tab[2], const sc_leap_table *lts[3])
{
    int n = 0;
    lts[n++] = NULL;
    assert_true(load(DATA_LIST, &tab[0]));
    lts[n++] = &tab[0];
    if (load(SYSTEM_LIST, &tab[1]))
        lts[n++] = &tab[1];
    return n;
}

/* ------------------------------------------------------------------------ */

static void
test_leap_parse_copy(void **state)
{
    sc_leap_table t;
    int i;
    (void)state;
    assert_true(load(DATA_LIST, &t));
    /* 28 entries: 10 s on 1972-01-01, then 27 leap seconds to 2017-01-01 */
    assert_int_equal(t.n, 28);
    assert_int_equal(t.entry[0].mjd, mjd_of(1972, 1, 1));
    TU_CLOSE(t.entry[0].dat_s, 10.0, 0.0);
    assert_int_equal(t.entry[27].mjd, mjd_of(2017, 1, 1));
    TU_CLOSE(t.entry[27].dat_s, 37.0, 0.0);
    /* "#@ 3991593600" = 2026-06-28, the expiry Debian 12 ships */
    assert_int_equal(t.expiry_mjd, mjd_of(2026, 6, 28));
    /* every entry agrees with ERFA's table (eraDat), an independent copy of
     * Bulletin C: the new value from its date, the old one the day before */
    for (i = 0; i < t.n; i++) {
        int y, m, d, jy, jm, jd;
        double fd, de;
        assert_int_equal(eraJd2cal(2400000.5, (double)t.entry[i].mjd, &y, &m, &d, &fd), 0);
        assert_true(eraDat(y, m, d, 0.0, &de) >= 0);
        TU_CLOSE(t.entry[i].dat_s, de, 0.0);
        assert_int_equal(d, 1);
        if (i > 0) {
            assert_int_equal(eraJd2cal(2400000.5, (double)t.entry[i].mjd - 1, &jy, &jm, &jd, &fd), 0);
            assert_true(eraDat(jy, jm, jd, 0.0, &de) >= 0);
            TU_CLOSE(t.entry[i - 1].dat_s, de, 0.0);
        }
    }
}

static void
test_leap_parse_garbled(void **state)
{
    static const struct {
        const char *legend, *text;
    } bad[] = {
        {"empty", ""},
        {"comments only", "# nothing\n#@\t3991593600\n"},
        {"junk line", "2272060800\t10\t# 1 Jan 1972\nhello world\n"},
        {"letter in number", "2272060800\t10\n2287785600\t1x\n"},
        {"missing TAI-UTC", "2272060800\t10\n2287785600\n"},
        {"not a whole day", "2272060801\t10\n"},
        {"before 1972", "2208988800\t10\n"},
        {"dates out of order", "2287785600\t11\n2272060800\t10\n"},
        {"jump of 2 s", "2272060800\t10\n2287785600\t12\n"},
        {"same value twice", "2272060800\t10\n2287785600\t10\n"},
        {"bad expiry", "2272060800\t10\n#@\tsoon\n"},
        {"expiry before last entry", "2287785600\t11\n#@\t2272060800\n"},
        {"trailing junk", "2272060800\t10 11\n"},
        {"negative", "-2272060800\t10\n"},
    };
    sc_leap_table t, ref;
    char *txt;
    size_t i;
    (void)state;
    memset(&t, 0x5a, sizeof t);
    ref = t;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int st = sc_leap_parse(&t, bad[i].text);
        if (st != SC_EPARSE)
            print_error("case '%s': status %d\n", bad[i].legend, st);
        assert_int_equal(st, SC_EPARSE);
        assert_memory_equal(&t, &ref, sizeof t);   /* untouched on error */
    }
    /* the real file with one entry garbled: 2017's 37 s written as 38 */
    txt = tu_read_file(DATA_LIST);
    assert_non_null(txt);
    {
        char *p = strstr(txt, "3692217600      37");
        assert_non_null(p);
        p[17] = '8';
        assert_int_equal(sc_leap_parse(&t, txt), SC_EPARSE);
        p[17] = '7';
        p[3] = 'x';   /* a letter inside the NTP seconds */
        assert_int_equal(sc_leap_parse(&t, txt), SC_EPARSE);
    }
    free(txt);
    assert_int_equal(sc_leap_parse(&t, NULL), SC_EINVAL);
}

static void
test_dat_published(void **state)
{
    /* IERS Bulletin C: TAI-UTC from each date (and 1 s less the day before) */
    static const struct {
        int y, m, d;
        double dat;
    } pub[] = {
        {1972, 1, 1, 10}, {1972, 6, 30, 10}, {1972, 7, 1, 11}, {1980, 1, 1, 19},
        {1998, 12, 31, 31}, {1999, 1, 1, 32}, {2005, 12, 31, 32}, {2006, 1, 1, 33},
        {2012, 7, 1, 35}, {2015, 7, 1, 36}, {2016, 12, 31, 36}, {2017, 1, 1, 37},
        {2024, 6, 1, 37},
    };
    sc_leap_table tab[2];
    const sc_leap_table *lts[3];
    int n = tables(tab, lts), k;
    size_t i;
    double dat = -1.0;
    (void)state;
    for (k = 0; k < n; k++) {
        for (i = 0; i < sizeof pub / sizeof pub[0]; i++) {
            assert_int_equal(sc_time_dat(lts[k], pub[i].y, pub[i].m, pub[i].d, &dat), SC_OK);
            TU_CLOSE(dat, pub[i].dat, 0.0);   /* integers: exact */
        }
        /* before 1972 (rubber seconds) and impossible dates are refused */
        assert_int_equal(sc_time_dat(lts[k], 1971, 12, 31, &dat), SC_EINVAL);
        assert_int_equal(sc_time_dat(lts[k], 2017, 2, 29, &dat), SC_EINVAL);
        assert_int_equal(sc_time_dat(lts[k], 2017, 13, 1, &dat), SC_EINVAL);
    }
}

/* epoch of an ISO UTC text through ERFA's own UTC handling */
static void
erfa_tai_jd(int y, int mo, int d, int h, int mi, double s, double *a, double *b)
{
    double u1, u2;
    assert_int_equal(eraDtf2d("UTC", y, mo, d, h, mi, s, &u1, &u2), 0);
    assert_int_equal(eraUtctai(u1, u2, a, b), 0);
}

static void
test_leap_second_2016(void **state)
{
    sc_leap_table tab[2];
    const sc_leap_table *lts[3];
    int n = tables(tab, lts), k;
    (void)state;
    for (k = 0; k < n; k++) {
        sc_epoch e59, e60, e0, e60h, w;
        sc_civil c;
        char buf[40];
        double a, b, j1, j2;
        assert_int_equal(sc_time_from_iso(lts[k], "2016-12-31T23:59:59Z", &e59), SC_OK);
        assert_int_equal(sc_time_from_iso(lts[k], "2016-12-31T23:59:60Z", &e60), SC_OK);
        assert_int_equal(sc_time_from_iso(lts[k], "2017-01-01T00:00:00Z", &e0), SC_OK);
        /* the day that ends with a leap second lasts 86401 s */
        TU_CLOSE(sc_time_diff(e0, e59), 2.0, 0.0);
        TU_CLOSE(sc_time_diff(e60, e59), 1.0, 0.0);
        /* closed form: 2017-01-01T00:00:00 UTC = 00:00:37 TAI */
        w = closed_epoch(2017, 1, 1, 0, 0, 0, 37);
        assert_true(e0.s == w.s && e0.f == 0.0);
        /* back to text, and into the calendar inside the leap second */
        assert_int_equal(sc_time_to_iso(lts[k], e60, 0, buf, sizeof buf), SC_OK);
        assert_string_equal(buf, "2016-12-31T23:59:60Z");
        assert_int_equal(sc_time_from_iso(lts[k], "2016-12-31T23:59:60.25Z", &e60h), SC_OK);
        assert_int_equal(sc_time_to_utc(lts[k], e60h, &c), SC_OK);
        assert_int_equal(c.hour * 100 + c.minute, 2359);
        TU_CLOSE(c.second, 60.25, 0.0);
        assert_int_equal(sc_time_to_iso(lts[k], e60h, 3, buf, sizeof buf), SC_OK);
        assert_string_equal(buf, "2016-12-31T23:59:60.250Z");
        /* ERFA's own UTC->TAI for 23:59:60.25 agrees (its day fraction
         * carries ~1e-16 day = 1e-11 s of rounding; 1e-9 s allowed) */
        erfa_tai_jd(2016, 12, 31, 23, 59, 60.25, &a, &b);
        sc_time_jd_tai(e60h, &j1, &j2);
        tu_close(((a - j1) + (b - j2)) * 86400.0, 0.0, 1e-9, "ERFA TAI - ours (s)");
    }
}

static void
test_second60_rejected(void **state)
{
    static const char *const bad[] = {
        "2016-12-30T23:59:60Z",   /* the day before the leap second */
        "2016-12-31T23:58:60Z",   /* right day, wrong minute */
        "2016-12-31T22:59:60Z",
        "2015-12-31T23:59:60Z",   /* year end without a leap second */
        "2017-06-30T23:59:60Z",   /* mid-year without one */
    };
    sc_leap_table tab[2];
    const sc_leap_table *lts[3];
    int n = tables(tab, lts), k;
    size_t i;
    sc_epoch e;
    sc_civil c;
    (void)state;
    for (k = 0; k < n; k++) {
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            /* text is well formed: the parser accepts it ... */
            assert_int_equal(sc_time_parse_iso(bad[i], &c), SC_OK);
            /* ... the calendar does not */
            assert_int_equal(sc_time_from_iso(lts[k], bad[i], &e), SC_EINVAL);
            assert_int_equal(sc_time_from_utc(lts[k], &c, &e), SC_EINVAL);
        }
        /* the real ones of 2015 and 1972 pass */
        assert_int_equal(sc_time_from_iso(lts[k], "2015-06-30T23:59:60.5Z", &e), SC_OK);
        assert_int_equal(sc_time_from_iso(lts[k], "1972-06-30T23:59:60Z", &e), SC_OK);
    }
}

static void
test_stale_2027(void **state)
{
    sc_leap_table tab[2];
    const sc_leap_table *lts[3];
    int n = tables(tab, lts), k;
    (void)state;
    for (k = 0; k < n; k++) {
        sc_epoch e, w = closed_epoch(2027, 3, 1, 12, 0, 0, 37);
        char buf[40];
        double dat;
        /* past the list's expiry (2026-06-28) and ERFA 2.0.0's limit (2026):
         * converted anyway, no new leap second, and a warning */
        assert_int_equal(sc_time_from_iso(lts[k], "2027-03-01T12:00:00Z", &e),
                         SC_WARN_LEAP_STALE);
        assert_true(e.s == w.s && e.f == 0.0);
        assert_int_equal(sc_time_to_iso(lts[k], e, 0, buf, sizeof buf), SC_WARN_LEAP_STALE);
        assert_string_equal(buf, "2027-03-01T12:00:00Z");
        assert_int_equal(sc_time_dat(lts[k], 2027, 3, 1, &dat), SC_WARN_LEAP_STALE);
        TU_CLOSE(dat, 37.0, 0.0);
        /* inside the validity: no warning */
        assert_int_equal(sc_time_from_iso(lts[k], "2025-01-01T00:00:00Z", &e), SC_OK);
    }
}

/* with the Debian 12 list (expiry 2026-06-28), a date after the expiry
 * warns even though ERFA 2.0.0 still counts 2026 as valid: the list is the
 * source used, and past the expiry the rule is to warn */
static void
test_stale_after_list_expiry(void **state)
{
    sc_leap_table t;
    double dat;
    (void)state;
    assert_true(load(DATA_LIST, &t));
    assert_int_equal(sc_time_dat(&t, 2026, 6, 27, &dat), SC_OK);
    assert_int_equal(sc_time_dat(&t, 2026, 12, 13, &dat), SC_WARN_LEAP_STALE);
    TU_CLOSE(dat, 37.0, 0.0);
    /* ERFA alone has no expiry before 2027 */
    assert_int_equal(sc_time_dat(NULL, 2026, 12, 13, &dat), SC_OK);
}

/* a list as a future Bulletin C might give it: a leap second at the end of
 * 2026 and an expiry in 2027; and an old list that stops in 2012 */
static void
test_newer_source_wins(void **state)
{
    char *txt = tu_read_file(DATA_LIST), *future, *p;
    sc_leap_table fut, old;
    sc_epoch e59, e0;
    double dat;
    size_t len;
    (void)state;
    assert_non_null(txt);
    len = strlen(txt);
    future = malloc(len + 64);
    assert_non_null(future);
    memcpy(future, txt, len + 1);
    /* expiry 2027-12-28 = NTP 4038940800; entry 2027-01-01 = NTP 4007750400 */
    p = strstr(future, "#@\t3991593600");
    assert_non_null(p);
    memcpy(p, "#@\t4038940800", 13);
    strcat(future, "4007750400\t38\t# 1 Jan 2027\n");
    assert_int_equal(sc_leap_parse(&fut, future), SC_OK);
    assert_int_equal(sc_time_dat(&fut, 2027, 3, 1, &dat), SC_OK);
    TU_CLOSE(dat, 38.0, 0.0);
    /* the new leap second exists with the new list and not without it */
    assert_int_equal(sc_time_from_iso(&fut, "2026-12-31T23:59:60Z", &e59), SC_OK);
    assert_int_equal(sc_time_from_iso(NULL, "2026-12-31T23:59:60Z", &e59), SC_EINVAL);
    assert_int_equal(sc_time_from_iso(&fut, "2026-12-31T23:59:59Z", &e59), SC_OK);
    assert_int_equal(sc_time_from_iso(&fut, "2027-01-01T00:00:00Z", &e0), SC_OK);
    TU_CLOSE(sc_time_diff(e0, e59), 2.0, 0.0);
    /* an old list (cut after 2012-07-01, expiring 2012-12-28 = NTP
     * 3565641600): ERFA knows more and wins */
    p = strstr(txt, "3644697600");
    assert_non_null(p);
    *p = '\0';
    strcat(txt, "#@\t3565641600\n");
    assert_int_equal(sc_leap_parse(&old, txt), SC_OK);
    assert_int_equal(old.n, 26);
    assert_int_equal(sc_time_dat(&old, 2020, 1, 1, &dat), SC_OK);
    TU_CLOSE(dat, 37.0, 0.0);
    free(future);
    free(txt);
}

/* 64-bit LCG (Knuth MMIX), reproducible across platforms */
static uint64_t
lcg(uint64_t *x)
{
    *x = *x * 6364136223846793005ULL + 1442695040888963407ULL;
    return *x >> 11;
}

static void
test_iso_roundtrip_1ns(void **state)
{
    sc_leap_table t;
    sc_epoch lo = closed_epoch(1972, 1, 1, 0, 0, 0, 10);
    sc_epoch hi = closed_epoch(2026, 6, 1, 0, 0, 0, 37);
    uint64_t x = 12345;
    double worst[2] = {0.0, 0.0};
    int i;
    (void)state;
    assert_true(load(DATA_LIST, &t));
    for (i = 0; i < 20000; i++) {
        sc_epoch e, back;
        char b1[40], b2[40];
        int on_grid = i % 2;
        e.s = lo.s + (int64_t)(lcg(&x) % (uint64_t)(hi.s - lo.s));
        if (i < 40)   /* the leap seconds themselves and their neighbours */
            e = closed_epoch(2016, 12, 31, 23, 59, 58 + i % 4, 36);
        e.f = on_grid ? (double)(lcg(&x) % 1000000000ULL) * 1e-9
                      : (double)(lcg(&x) >> 1) / 4503599627370496.0;
        assert_int_equal(sc_time_to_iso(&t, e, 9, b1, sizeof b1), SC_OK);
        assert_int_equal(sc_time_from_iso(&t, b1, &back), SC_OK);
        /* off the grid: rounding to 9 digits, <= 0.5 ns (+2e-16 for the
         * double fraction); on the grid: only the double's representation
         * of k*1e-9, |err| <= 1.2e-16 s, so 1e-15 */
        tu_close(sc_time_diff(back, e), 0.0, on_grid ? 1e-15 : 0.5e-9 + 2e-16,
                 "ISO round trip (s)");
        if (fabs(sc_time_diff(back, e)) > worst[on_grid])
            worst[on_grid] = fabs(sc_time_diff(back, e));
        assert_int_equal(sc_time_to_iso(&t, back, 9, b2, sizeof b2), SC_OK);
        assert_string_equal(b1, b2);
    }
    print_message("ISO round trip: max %.3e s off the ns grid, %.3e s on it\n",
                  worst[0], worst[1]);
}

static void
fmt_civil(int y, int mo, int d, int h, int mi, double s, int nd, const char *want)
{
    sc_civil c;
    char buf[40];
    c.year = y;
    c.month = mo;
    c.day = d;
    c.hour = h;
    c.minute = mi;
    c.second = s;
    assert_int_equal(sc_time_format_iso(&c, nd, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, want);
}

static void
test_iso_rounding_carry(void **state)
{
    sc_leap_table t;
    sc_epoch e;
    sc_civil c;
    char buf[40];
    (void)state;
    /* the civil formatter: a minute has 60 s unless it is in its second 60 */
    fmt_civil(2015, 3, 1, 23, 59, 59.9999999996, 9, "2015-03-02T00:00:00.000000000Z");
    fmt_civil(2015, 12, 31, 23, 59, 59.9999999996, 9, "2016-01-01T00:00:00.000000000Z");
    fmt_civil(2016, 2, 28, 23, 59, 59.9999999996, 9, "2016-02-29T00:00:00.000000000Z");
    fmt_civil(2016, 12, 31, 23, 59, 60.9999999996, 9, "2017-01-01T00:00:00.000000000Z");
    fmt_civil(2016, 12, 31, 23, 59, 60.4, 0, "2016-12-31T23:59:60Z");
    fmt_civil(2016, 12, 31, 23, 59, 60.5, 0, "2017-01-01T00:00:00Z");
    /* 9.25 is exact, a tie: C99 llround rounds it away from zero */
    fmt_civil(2020, 5, 6, 7, 8, 9.25, 1, "2020-05-06T07:08:09.3Z");
    fmt_civil(2020, 5, 6, 7, 59, 59.96, 1, "2020-05-06T08:00:00.0Z");
    fmt_civil(2020, 5, 6, 7, 8, 9.123456789, 9, "2020-05-06T07:08:09.123456789Z");
    /* through the epoch the rounding knows the leap second: 0.4 ns before
     * 23:59:60 rounds to 23:59:60, 0.4 ns before the new year to it */
    assert_true(load(DATA_LIST, &t));
    e = closed_epoch(2016, 12, 31, 23, 59, 59, 36);
    e.f = 0.9999999996;
    assert_int_equal(sc_time_to_iso(&t, e, 9, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, "2016-12-31T23:59:60.000000000Z");
    e.s++;
    assert_int_equal(sc_time_to_iso(&t, e, 9, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, "2017-01-01T00:00:00.000000000Z");
    e = closed_epoch(2015, 12, 31, 23, 59, 59, 36);
    e.f = 0.9999999996;
    assert_int_equal(sc_time_to_iso(&t, e, 9, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, "2016-01-01T00:00:00.000000000Z");
    /* buffer sizes: "YYYY-MM-DDThh:mm:ss.fffZ" needs 25 bytes with the NUL */
    assert_int_equal(sc_time_to_iso(&t, e, 3, buf, 24), SC_EFULL);
    assert_int_equal(sc_time_to_iso(&t, e, 3, buf, 25), SC_OK);
    assert_int_equal(strlen(buf), 24);
    assert_int_equal(sc_time_to_iso(&t, e, 10, buf, sizeof buf), SC_EINVAL);
    c.year = 2016; c.month = 2; c.day = 30; c.hour = 0; c.minute = 0; c.second = 0;
    assert_int_equal(sc_time_format_iso(&c, 0, buf, sizeof buf), SC_EINVAL);
    c.day = 29;
    c.second = NAN;
    assert_int_equal(sc_time_format_iso(&c, 0, buf, sizeof buf), SC_EINVAL);
}

static void
test_iso_parse_fields(void **state)
{
    sc_civil c;
    (void)state;
    assert_int_equal(sc_time_parse_iso("2016-12-31 23:59:60.123456789", &c), SC_OK);
    assert_int_equal(c.year * 10000 + c.month * 100 + c.day, 20161231);
    assert_int_equal(c.hour * 100 + c.minute, 2359);
    /* 9 digits: the nearest double, |err| <= ulp(60)/2 = 3.6e-15 s */
    TU_CLOSE(c.second, 60.123456789, 3.6e-15);
    /* more than 9 digits are rounded, not truncated */
    assert_int_equal(sc_time_parse_iso("2001-02-03T04:05:06.12345678951Z", &c), SC_OK);
    TU_CLOSE(c.second, 6.12345678951, 1e-15);
    assert_int_equal(sc_time_parse_iso("2001-02-03T04:05:06.5", &c), SC_OK);
    TU_CLOSE(c.second, 6.5, 0.0);
    assert_int_equal(sc_time_parse_iso("2000-02-29T00:00:00Z", &c), SC_OK);
}

static void
test_iso_malformed(void **state)
{
    static const char *const bad[] = {
        "",
        "2016",
        "2016-12-31",
        "2016-12-31T23:59",
        "2016-12-31T23:59:5",
        "2016-12-31T23:59:59.",
        "2016-12-31T23:59:59.Z",
        "2016-12-31T23:59:59ZZ",
        "2016-12-31T23:59:59Z ",
        " 2016-12-31T23:59:59Z",
        "2016-12-31T23:59:59 Z",
        "2016-12-31T23:59:59+00:00",
        "2016-12-31t23:59:59Z",
        "2016-12-31X23:59:59Z",
        "2016/12/31T23:59:59Z",
        "16-12-31T23:59:59Z",
        "+2016-12-31T23:59:59Z",
        "2016-1-31T23:59:59Z",
        "2016-13-01T00:00:00Z",
        "2016-00-01T00:00:00Z",
        "2016-12-00T00:00:00Z",
        "2016-12-32T00:00:00Z",
        "2015-02-29T00:00:00Z",
        "1900-02-29T00:00:00Z",
        "2016-04-31T00:00:00Z",
        "2016-12-31T24:00:00Z",
        "2016-12-31T23:60:00Z",
        "2016-12-31T23:59:61Z",
        "2016-12-31T23:59:99Z",
        "2016-12-31T2a:59:59Z",
        "2016-12-31T23:59:59.12a",
        "2016-12-31T23:59:-1Z",
    };
    size_t i;
    sc_civil c, ref;
    sc_epoch e;
    (void)state;
    memset(&c, 0x5a, sizeof c);
    ref = c;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int st = sc_time_parse_iso(bad[i], &c);
        if (st != SC_EPARSE)
            print_error("accepted '%s'\n", bad[i]);
        assert_int_equal(st, SC_EPARSE);
        assert_memory_equal(&c, &ref, sizeof c);
        assert_int_equal(sc_time_from_iso(NULL, bad[i], &e), SC_EPARSE);
    }
    assert_int_equal(sc_time_parse_iso(NULL, &c), SC_EINVAL);
    /* before 1972: well formed, but outside what the library models */
    assert_int_equal(sc_time_from_iso(NULL, "1971-12-31T23:59:59Z", &e), SC_EINVAL);
}

static void
test_julian_dates(void **state)
{
    sc_leap_table t;
    sc_epoch e;
    double a, b, j1, j2, t1, t2, u1, u2, uu1, uu2;
    const double dut1 = -0.1234567;
    (void)state;
    assert_true(load(DATA_LIST, &t));
    assert_int_equal(sc_time_from_iso(&t, "2021-06-15T13:14:15.123456789Z", &e), SC_OK);
    /* TAI through ERFA's own UTC->TAI; 1e-16 day of ERFA rounding = 1e-11 s */
    erfa_tai_jd(2021, 6, 15, 13, 14, 15.123456789, &a, &b);
    sc_time_jd_tai(e, &j1, &j2);
    tu_close(((a - j1) + (b - j2)) * 86400.0, 0.0, 1e-9, "TAI JD vs ERFA (s)");
    /* jd1 carries whole days at 0h, jd2 the fraction of the day */
    TU_CLOSE(j1, 2451544.5 + (double)(mjd_of(2021, 6, 15) - 51544), 0.0);
    assert_true(j2 >= 0.0 && j2 < 1.0);
    /* TT through eraTaitt */
    assert_int_equal(eraTaitt(a, b, &u1, &u2), 0);
    sc_time_jd_tt(e, &t1, &t2);
    tu_close(((u1 - t1) + (u2 - t2)) * 86400.0, 0.0, 1e-9, "TT JD vs ERFA (s)");
    /* UT1 through ERFA's UTC -> UT1 with the same UT1-UTC */
    {
        double c1, c2;
        assert_int_equal(eraDtf2d("UTC", 2021, 6, 15, 13, 14, 15.123456789, &c1, &c2), 0);
        assert_int_equal(eraUtcut1(c1, c2, dut1, &uu1, &uu2), 0);
    }
    sc_time_jd_ut1(e, dut1 - 37.0, &j1, &j2);
    tu_close(((uu1 - j1) + (uu2 - j2)) * 86400.0, 0.0, 1e-9, "UT1 JD vs ERFA (s)");
    /* the origin: 2000-01-01T00:00:00 TAI */
    e.s = 0;
    e.f = 0.0;
    sc_time_jd_tai(e, &j1, &j2);
    TU_CLOSE(j1 + j2, 2451544.5, 0.0);
}

static void
test_arithmetic(void **state)
{
    sc_epoch a = {1000000000, 0.123456789}, b, c;
    (void)state;
    /* a nanosecond survives next to 1e9 s (a single double would keep
     * only 1.2e-7 s there) */
    b = sc_time_add(a, 1e-9);
    assert_true(b.s == a.s);
    TU_CLOSE(sc_time_diff(b, a), 1e-9, 1e-16);
    /* carry and borrow across whole seconds, negative steps */
    b = sc_time_add(a, 0.9);
    assert_true(b.s == a.s + 1);
    TU_CLOSE(b.f, 0.023456789, 1e-15);
    b = sc_time_add(a, -86400.5);
    assert_true(b.s == a.s - 86401);
    TU_CLOSE(b.f, 0.623456789, 1e-15);
    TU_CLOSE(sc_time_diff(b, a), -86400.5, 1e-15);
    /* normalisation: f just below 0 must not leave f == 1 */
    c.s = 5;
    c.f = -1e-20;
    c = sc_time_norm(c);
    assert_true(c.s == 5 && c.f == 0.0);
    c.s = 5;
    c.f = 2.5;
    c = sc_time_norm(c);
    assert_true(c.s == 7 && c.f == 0.5);
    c.f = -2.25;
    c = sc_time_norm(c);
    assert_true(c.s == 4 && c.f == 0.75);
    /* a non-finite step poisons the fraction instead of inventing a time */
    assert_true(isnan(sc_time_add(a, NAN).f));
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_leap_parse_copy),
        cmocka_unit_test(test_leap_parse_garbled),
        cmocka_unit_test(test_dat_published),
        cmocka_unit_test(test_leap_second_2016),
        cmocka_unit_test(test_second60_rejected),
        cmocka_unit_test(test_stale_2027),
        cmocka_unit_test(test_newer_source_wins),
        cmocka_unit_test(test_stale_after_list_expiry),
        cmocka_unit_test(test_iso_roundtrip_1ns),
        cmocka_unit_test(test_iso_rounding_carry),
        cmocka_unit_test(test_iso_parse_fields),
        cmocka_unit_test(test_iso_malformed),
        cmocka_unit_test(test_julian_dates),
        cmocka_unit_test(test_arithmetic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
