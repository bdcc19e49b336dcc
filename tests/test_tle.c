/*
 * test_tle.c - the two-line element reader (support/tle.c).
 *
 * Known answers: the ISS set that CelesTrak's and Wikipedia's format notes
 * decode field by field (2008 day 264.51782528, B* -0.11606e-4, ...), each
 * field to the digits printed (elements converted to the theory's units:
 * rad, rad/min, with the reference's factor 1440 / 2 pi); its epoch as a
 * civil time (2008-09-20 12:25:40.104192 UTC, from the day fraction);
 * Alpha-5 catalogue numbers (A0001 = 100001, Z9999 = 339999, I and O not
 * letters of the scheme); the verification set of Vallado et al. (2006,
 * tests/data/sgp4: a real excerpt with 33 sets) read whole in
 * verification mode and refused in strict mode at its first deliberate
 * checksum error, with its line.  Then malformed sets and files, each
 * refused with what and FILE:LINE.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "tle.h"
#include "selfcal/constants.h"
#include "selfcal/status.h"
#include "selfcal/time.h"
#include "testutil.h"

#define VER "data/sgp4/SGP4-VER.TLE"
#define XPDOTP (1440.0 / (2.0 * SC_PI))

static const char iss1[] = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927";
static const char iss2[] = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

/* a line with its checksum recomputed (column 69) */
static void
fix(char *l)
{
    int i, s = 0;
    for (i = 0; i < 68; i++)
        s += (l[i] >= '0' && l[i] <= '9') ? l[i] - '0' : l[i] == '-';
    l[68] = (char)('0' + s % 10);
}

static void
test_iss_fields(void **state)
{
    sc_tle t;
    char err[200];
    sc_epoch e;
    sc_civil c;
    (void)state;
    assert_int_equal(tle_parse_lines(iss1, iss2, &t, err, sizeof err), 0);
    assert_int_equal(t.satnum, 25544);
    assert_int_equal(t.classification, 'U');
    assert_string_equal(t.intldesg, "98067A");
    assert_int_equal(t.epoch_year, 2008);
    /* the fields are decimal text: read to the double nearest the digits,
     * so 1e-15 relative (one or two ulps after the unit conversion) */
    tu_close_rel(t.epoch_days, 264.51782528, 1e-15, 1.0, "epoch day");
    tu_close_rel(t.ndot, -0.00002182 / (XPDOTP * 1440.0), 1e-15, 0.0, "ndot rad/min^2");
    assert_true(t.nddot == 0.0);
    tu_close_rel(t.bstar, -0.11606e-4, 1e-15, 0.0, "B*");
    assert_int_equal(t.ephtype, 0);
    assert_int_equal(t.elnum, 292);
    tu_close_rel(t.inclo_rad, 51.6416 * SC_DEG_RAD, 1e-15, 0.0, "inclination");
    tu_close_rel(t.nodeo_rad, 247.4627 * SC_DEG_RAD, 1e-15, 0.0, "node");
    tu_close_rel(t.ecco, 0.0006703, 1e-15, 0.0, "eccentricity");
    tu_close_rel(t.argpo_rad, 130.5360 * SC_DEG_RAD, 1e-15, 0.0, "perigee");
    tu_close_rel(t.mo_rad, 325.0288 * SC_DEG_RAD, 1e-15, 0.0, "mean anomaly");
    tu_close_rel(t.no_kozai_rad_min, 15.72125391 / XPDOTP, 1e-15, 0.0, "mean motion");
    assert_int_equal(t.revnum, 56353);
    /* 2008 is a leap year: day 264 = 20 September; JD of that 0h 2454729.5 */
    assert_true(t.jd_epoch == 2454729.5);
    tu_close(t.jd_epoch_frac, 0.51782528, 1e-15, "epoch fraction");
    assert_int_equal(tle_epoch(&t, NULL, &e), SC_OK);
    assert_int_equal(sc_time_to_utc(NULL, e, &c), SC_OK);
    assert_int_equal(c.year, 2008);
    assert_int_equal(c.month, 9);
    assert_int_equal(c.day, 20);
    assert_int_equal(c.hour, 12);
    assert_int_equal(c.minute, 25);
    /* 0.51782528 d = 44740.104192 s: 40.104192 s past 12:25; the day
     * fraction times 86400 in double, 1e-9 s */
    tu_close(c.second, 40.104192, 1e-9, "epoch second");
}

static void
test_alpha5_and_years(void **state)
{
    char l1[80], l2[80], err[200];
    sc_tle t;
    (void)state;
    memcpy(l1, iss1, sizeof iss1);
    memcpy(l2, iss2, sizeof iss2);
    memcpy(l1 + 2, "A0001", 5);
    memcpy(l2 + 2, "A0001", 5);
    fix(l1), fix(l2);
    assert_int_equal(tle_parse_lines(l1, l2, &t, err, sizeof err), 0);
    assert_int_equal(t.satnum, 100001);
    memcpy(l1 + 2, "Z9999", 5);
    memcpy(l2 + 2, "Z9999", 5);
    fix(l1), fix(l2);
    assert_int_equal(tle_parse_lines(l1, l2, &t, err, sizeof err), 0);
    /* Z is the 24th letter of A-Z without I and O: (33 * 10000) + 9999 */
    assert_int_equal(t.satnum, 339999);
    memcpy(l1 + 2, "I0001", 5);
    memcpy(l2 + 2, "I0001", 5);
    fix(l1), fix(l2);
    assert_int_equal(tle_parse_lines(l1, l2, &t, err, sizeof err), -1);
    assert_non_null(strstr(err, "catalogue number"));
    /* years: 57 -> 1957, 56 -> 2056 (the format's window) */
    memcpy(l1, iss1, sizeof iss1);
    memcpy(l2, iss2, sizeof iss2);
    memcpy(l1 + 18, "57", 2);
    fix(l1), fix(l2);
    assert_int_equal(tle_parse_lines(l1, l2, &t, err, sizeof err), 0);
    assert_int_equal(t.epoch_year, 1957);
    memcpy(l1 + 18, "56", 2);
    fix(l1);
    assert_int_equal(tle_parse_lines(l1, l2, &t, err, sizeof err), 0);
    assert_int_equal(t.epoch_year, 2056);
    /* trailing blanks and a CR are not part of the line */
    snprintf(l1, sizeof l1, "%s  \r", iss1);
    assert_int_equal(tle_parse_lines(l1, iss2, &t, err, sizeof err), 0);
}

static void
test_verification_file(void **state)
{
    tle_set s;
    char err[300];
    char *text = tu_read_file(VER);
    const tle_entry *e;
    (void)state;
    assert_non_null(text);
    assert_int_equal(tle_parse_flags(text, VER, TLE_VERIFICATION, &s, err, sizeof err), 0);
    assert_int_equal(s.n, 33);
    /* the first case: 00005, its span 0..4320 min by 360 */
    assert_int_equal(s.e[0].tle.satnum, 5);
    assert_true(s.e[0].ver_stop_min == 4320.0 && s.e[0].ver_step_min == 360.0);
    assert_int_equal(s.e[0].line, 3);
    e = tle_find(&s, 4632);
    assert_non_null(e);
    assert_true(e->ver_start_min == -5184.0 && e->ver_stop_min == -4896.0);
    assert_null(tle_find(&s, 99999999));
    tle_free(&s);
    /* strict: the set's deliberate checksum errors (33333 ...) refused, or
     * the first line past 69 columns: either way with the file's line */
    assert_int_equal(tle_parse(text, VER, &s, err, sizeof err), -1);
    print_message("strict: %s\n", err);
    assert_true(strncmp(err, VER ":", strlen(VER) + 1) == 0);
    assert_int_equal(s.n, 0);
    free(text);
}

static void
test_find_newest(void **state)
{
    char l1[80], text[400], err[200];
    tle_set s;
    const tle_entry *e;
    (void)state;
    memcpy(l1, iss1, sizeof iss1);
    memcpy(l1 + 20, "300", 3); /* day 300: newer than 264 */
    fix(l1);
    snprintf(text, sizeof text, "0 ISS (ZARYA)\n%s\n%s\n%s\n%s\n", l1, iss2, iss1, iss2);
    assert_int_equal(tle_parse(text, "two.tle", &s, err, sizeof err), 0);
    assert_int_equal(s.n, 2);
    assert_string_equal(s.e[0].name, "ISS (ZARYA)");
    assert_string_equal(s.e[1].name, "");
    e = tle_find(&s, 25544);
    assert_ptr_equal(e, &s.e[0]);
    tle_free(&s);
}

/*
 * The writer: the ISS set written back is the input text, column for
 * column (every field at its printed precision, the checksums); Alpha-5
 * numbers, an epoch from a TAI time rounded to the format's 1e-8 day, and
 * elements that do not fit the format refused.
 */
static void
test_format_round_trip(void **state)
{
    sc_tle t, u;
    char l1[70], l2[70], a[80], b[80], err[200];
    sc_epoch e;
    sc_civil c;
    (void)state;
    assert_int_equal(tle_parse_lines(iss1, iss2, &t, err, sizeof err), 0);
    assert_int_equal(tle_format(&t, l1, l2), 0);
    assert_string_equal(l1, iss1);
    assert_string_equal(l2, iss2);
    memcpy(a, iss1, sizeof iss1);
    memcpy(b, iss2, sizeof iss2);
    memcpy(a + 2, "Z9999", 5);
    memcpy(b + 2, "Z9999", 5);
    fix(a), fix(b);
    assert_int_equal(tle_parse_lines(a, b, &t, err, sizeof err), 0);
    assert_int_equal(tle_format(&t, l1, l2), 0);
    assert_string_equal(l1, a);
    assert_string_equal(l2, b);
    /* 2026-03-01T04:00:00.0004 UTC -> day 60.16666667 (rounded), and back */
    c.year = 2026, c.month = 3, c.day = 1, c.hour = 4, c.minute = 0, c.second = 0.0004;
    assert_int_equal(sc_time_from_utc(NULL, &c, &e), SC_OK);
    assert_int_equal(tle_set_epoch(&t, NULL, e), SC_OK);
    assert_int_equal(t.epoch_year, 2026);
    assert_true(t.jd_epoch == 2461100.5);
    tu_close(t.jd_epoch_frac, 0.16666667, 1e-16, "epoch fraction rounded to 1e-8 d");
    assert_int_equal(tle_format(&t, l1, l2), 0);
    assert_int_equal(tle_parse_lines(l1, l2, &u, err, sizeof err), 0);
    assert_true(u.jd_epoch == t.jd_epoch);
    tu_close(u.jd_epoch_frac, t.jd_epoch_frac, 1e-16, "epoch fraction read back");
    assert_non_null(strstr(l1, "26060.16666667"));
    /* the format's limits */
    u = t;
    u.ecco = 1.2;
    assert_int_equal(tle_format(&u, l1, l2), -1);
    u = t;
    u.satnum = 340000;
    assert_int_equal(tle_format(&u, l1, l2), -1);
}

/* a malformed file: refused, nothing returned, the message names the file,
 * the line and what */
static void
refused(const char *text, int line, const char *what)
{
    tle_set s;
    char err[300], where[40];
    int st = tle_parse(text, "bad.tle", &s, err, sizeof err);
    if (st != -1 || s.n != 0 || s.e != NULL)
        fail_msg("accepted (%d): %s", st, what);
    snprintf(where, sizeof where, "bad.tle:%d: ", line);
    if (strncmp(err, where, strlen(where)) != 0 || !strstr(err, what))
        fail_msg("want '%s...%s', got '%s'", where, what, err);
}

static void
test_malformed(void **state)
{
    char a[80], b[80], t[600];
    (void)state;
#define SET(x1, x2) snprintf(t, sizeof t, "# a comment\n%s\n%s\n", (x1), (x2))
    /* 1 checksums */
    memcpy(a, iss1, sizeof iss1);
    a[68] = '5';
    SET(a, iss2);
    refused(t, 2, "checksum");
    memcpy(b, iss2, sizeof iss2);
    b[68] = 'x';
    SET(iss1, b);
    refused(t, 3, "line 2: checksum");
    /* 3 short, long */
    memcpy(a, iss1, sizeof iss1);
    a[60] = '\0';
    SET(a, iss2);
    refused(t, 2, "too few characters");
    snprintf(a, sizeof a, "%s 12", iss1);
    SET(a, iss2);
    refused(t, 2, "too many characters");
    /* 5 catalogue numbers differ */
    memcpy(b, iss2, sizeof iss2);
    memcpy(b + 2, "25545", 5);
    fix(b);
    SET(iss1, b);
    refused(t, 3, "is not line 1's");
    /* 6 a letter in the eccentricity */
    memcpy(b, iss2, sizeof iss2);
    b[28] = 'O';
    fix(b);
    SET(iss1, b);
    refused(t, 3, "eccentricity");
    /* 7 inclination past 180 */
    memcpy(b, iss2, sizeof iss2);
    memcpy(b + 8, "181.6416", 8);
    fix(b);
    SET(iss1, b);
    refused(t, 3, "inclination");
    /* 8 zero mean motion */
    memcpy(b, iss2, sizeof iss2);
    memcpy(b + 52, " 0.00000000", 11);
    fix(b);
    SET(iss1, b);
    refused(t, 3, "mean motion");
    /* 9 B* exponent not a digit */
    memcpy(a, iss1, sizeof iss1);
    a[60] = 'x';
    fix(a);
    SET(a, iss2);
    refused(t, 2, "B*");
    /* 10 epoch day 0, and day 366.5 of a common year */
    memcpy(a, iss1, sizeof iss1);
    memcpy(a + 20, "000.51782528", 12);
    fix(a);
    SET(a, iss2);
    refused(t, 2, "epoch day");
    memcpy(a, iss1, sizeof iss1);
    memcpy(a + 18, "09366.51782528", 14);
    fix(a);
    SET(a, iss2);
    refused(t, 2, "past the end of the year");
    /* 12 a decimal point missing */
    memcpy(b, iss2, sizeof iss2);
    b[11] = '0';
    fix(b);
    SET(iss1, b);
    refused(t, 3, "decimal point");
    /* 13 line 1 at the end without line 2; 14 line 2 without line 1 */
    snprintf(t, sizeof t, "%s\n%s\n%s\n", iss1, iss2, iss1);
    refused(t, 3, "without its line 2");
    snprintf(t, sizeof t, "ISS\n%s\n", iss2);
    refused(t, 2, "without its line 1");
    /* 15 line 1 followed by something else */
    snprintf(t, sizeof t, "%s\nISS\n%s\n", iss1, iss2);
    refused(t, 2, "line 2 of the set of line 1 expected");
    /* 16 a control byte; 17 an empty file; 18 two name lines */
    snprintf(t, sizeof t, "ISS\n%s\n%s\x01\n", iss1, iss2);
    refused(t, 3, "control character");
    refused("# nothing\n\n", 2, "no element set");
    snprintf(t, sizeof t, "ISS\nZARYA\n%s\n%s\n", iss1, iss2);
    refused(t, 2, "two name lines");
    /* 19 a classification that is none */
    memcpy(a, iss1, sizeof iss1);
    a[7] = 'X';
    fix(a);
    SET(a, iss2);
    refused(t, 2, "classification");
#undef SET
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_iss_fields),
        cmocka_unit_test(test_alpha5_and_years),
        cmocka_unit_test(test_verification_file),
        cmocka_unit_test(test_find_newest),
        cmocka_unit_test(test_format_round_trip),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
