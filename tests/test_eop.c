/*
 * test_eop.c - the IERS Earth orientation reader (support/eop.c).
 *
 * Independent answers: the values printed in the IERS finals2000A
 * excerpt itself (data/eop/, 2025-12-01 .. 2026-08-31: the interpolation
 * must return a day's values exactly at 0h UTC), the flags of that file
 * (observed to 2026-03-12, predictions after, the file's last day
 * 2026-08-31), a smooth function (a cubic: reproduced exactly by the
 * four-point interpolation, to rounding), and a synthetic leap second
 * (UT1 - UTC jumps by +1 s: the interpolated UT1 - UTC must stay within
 * the day's drift of the neighbouring values, not land halfway).
 * Malformed files: each refused with its line number.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "eop.h"
#include "selfcal/selfcal.h"

#define AS (SC_PI / (180.0 * 3600.0))
#define FINALS "../data/eop/finals2000A-2025-12-to-2026-08.all"

static void
test_finals_nodes(void **state)
{
    eop_table t;
    eop_value v;
    char err[256];
    sc_epoch tai;
    (void)state;
    assert_int_equal(eop_load(FINALS, &t, err, sizeof(err)), 0);
    assert_int_equal(t.format, EOP_FINALS2000A);
    assert_int_equal(t.n, 274);
    /* the README: observed values run to 2026-03-12 (MJD 61111) */
    TU_CLOSE(t.last_observed_mjd, 61111.0, 0.0);
    /* 2026-03-01 0h: the file's line "26 3 1 61100.00 I 0.105079 ... 0.389075
     * ... I 0.0672045"; a node is returned exactly (tolerance: rounding of
     * the Lagrange weights, 1e-15 relative) */
    assert_int_equal(eop_at_mjd(&t, 61100.0, &v), EOP_OBSERVED);
    TU_CLOSE(v.xp_rad / AS, 0.105079, 1e-12);
    TU_CLOSE(v.yp_rad / AS, 0.389075, 1e-12);
    TU_CLOSE(v.dut1_s, 0.0672045, 1e-12);
    /* the same through a TAI epoch: 2026-03-01T00:00:00 UTC */
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T00:00:00Z", &tai), SC_OK);
    TU_CLOSE(eop_mjd_utc(NULL, tai), 61100.0, 1e-9);
    assert_int_equal(eop_at(&t, NULL, tai, &v), EOP_OBSERVED);
    TU_CLOSE(v.yp_rad / AS, 0.389075, 1e-12);
    /* 04:00 UTC (the reference pass's T0), between the 1st (0.105079) and
     * the 2nd (0.104991): the four-point value departs from the linear one
     * by at most u (1 - u) / 2 times the largest second difference of the
     * stencil's values (u = 1/6; the file's 2026-02-28 .. 03-03 give
     * 2.6e-4" for x): the tolerance is that bound, from the file */
    {
        const eop_row *r = &t.row[61099 - 61010];
        double u = 4.0 / 24.0, d2x = 0, d2u = 0;
        int k;
        for (k = 0; k < 2; k++) {
            d2x = fmax(d2x, fabs(r[k].xp_as - 2 * r[k + 1].xp_as + r[k + 2].xp_as));
            d2u = fmax(d2u, fabs(r[k].dut1_s - 2 * r[k + 1].dut1_s + r[k + 2].dut1_s));
        }
        TU_CLOSE(r[1].mjd, 61100.0, 0.0);
        assert_int_equal(eop_at_mjd(&t, 61100.0 + u, &v), EOP_OBSERVED);
        TU_CLOSE(v.xp_rad / AS, 0.105079 + (0.104991 - 0.105079) * u, 0.5 * u * (1 - u) * d2x);
        TU_CLOSE(v.dut1_s, 0.0672045 + (0.0669120 - 0.0672045) * u, 0.5 * u * (1 - u) * d2u);
    }
    eop_free(&t);
}

static void
test_finals_flags(void **state)
{
    eop_table t;
    eop_value v;
    char err[256];
    (void)state;
    assert_int_equal(eop_load(FINALS, &t, err, sizeof(err)), 0);
    /* the stencil of 2026-03-10 12h is days 9..12: all observed */
    assert_int_equal(eop_at_mjd(&t, 61109.5, &v), EOP_OBSERVED);
    /* 2026-03-11 12h: days 10..13, the 13th a prediction */
    assert_int_equal(eop_at_mjd(&t, 61110.5, &v), EOP_PREDICTED);
    assert_int_equal(eop_at_mjd(&t, 61200.0, &v), EOP_PREDICTED);
    /* past the last day (2026-08-31 = 61283) and before the first */
    assert_int_equal(eop_at_mjd(&t, 61290.0, &v), EOP_PAST_FILE);
    TU_CLOSE(v.days_outside, 7.0, 1e-9);
    assert_int_equal(eop_at_mjd(&t, 61000.0, &v), EOP_BEFORE_FILE);
    TU_CLOSE(v.days_outside, 10.0, 1e-9);
    assert_string_equal(eop_quality_text(EOP_PAST_FILE), "past the file's end");
    eop_free(&t);
}

/* a finals2000A line for day mjd with the given values and flags */
static void
finals_line(char *buf, size_t n, double mjd, double x, double y, double ut, char fp, char fu)
{
    char tmp[200];
    memset(tmp, ' ', sizeof(tmp));
    snprintf(tmp, 7, "260301");
    tmp[6] = ' ';
    snprintf(tmp + 7, 9, "%8.2f", mjd);
    tmp[15] = ' ';
    tmp[16] = fp;
    snprintf(tmp + 18, 10, "%9.6f", x);
    tmp[27] = ' ';
    snprintf(tmp + 37, 10, "%9.6f", y);
    tmp[46] = ' ';
    tmp[57] = fu;
    snprintf(tmp + 58, 11, "%10.7f", ut);
    tmp[68] = '\0';
    snprintf(buf, n, "%s\n", tmp);
}

static void
test_cubic_and_leap(void **state)
{
    char text[8192], line[256], err[256];
    size_t len = 0;
    eop_table t;
    eop_value v;
    int d;
    double m0 = 57750.0, tq;
    (void)state;
    /* x a cubic in the day (reproduced exactly), UT1 - UTC drifting
     * from -0.4 s by -0.001 s/day, a +1 s leap second at the end of day 57753
     * (2016-12-31 is MJD 57753: the real one) */
    for (d = 0; d < 8; d++) {
        double u = d, x = 0.1 + 0.001 * u - 2e-5 * u * u + 3e-7 * u * u * u;
        double ut = -0.4 - 0.001 * u + (m0 + d >= 57754.0 ? 1.0 : 0.0);
        finals_line(line, sizeof(line), m0 + d, x, 0.3, ut, 'I', 'I');
        len += (size_t)snprintf(text + len, sizeof(text) - len, "%s", line);
    }
    if (eop_parse(text, "synthetic", &t, err, sizeof(err)) != 0) {
        print_error("%s\n", err);
        fail();
    }
    tq = 2.37;
    assert_int_equal(eop_at_mjd(&t, m0 + tq, &v), EOP_OBSERVED);
    /* tolerance: the file's 1e-6" rounding of each value */
    TU_CLOSE(v.xp_rad / AS, 0.1 + 0.001 * tq - 2e-5 * tq * tq + 3e-7 * tq * tq * tq, 2e-6);
    /* UT1 - UTC on 57753.6 (the leap day, before the leap): continuous,
     * -0.4 - 0.001 * 3.6 (not half a second off) */
    assert_int_equal(eop_at_mjd(&t, 57753.6, &v), EOP_OBSERVED);
    TU_CLOSE(v.dut1_s, -0.4 - 0.001 * 3.6, 1e-6);
    /* and after it, on 57754.4: + 1 s */
    assert_int_equal(eop_at_mjd(&t, 57754.4, &v), EOP_OBSERVED);
    TU_CLOSE(v.dut1_s, 0.6 - 0.001 * 4.4, 1e-6);
    eop_free(&t);
}

static void
test_c04(void **state)
{
    const char *text =
        "# EOP 20 C04 (IAU2000A) ... comment lines\n"
        "#  YR  MM  DD  HH       MJD        x(\")        y(\")  UT1-UTC(s)       dX(\")  ...\n"
        "2026   3   1   0  61100.00   0.105100   0.389000   0.0672000   0.000350   -0.000050\n"
        "2026   3   2   0  61101.00   0.105000   0.389600   0.0669100   0.000340   -0.000060\n"
        "2026   3   3   0  61102.00   0.104900   0.390200   0.0666200   0.000330   -0.000070\n"
        "2026   3   4   0  61103.00   0.104800   0.390800   0.0663300   0.000320   -0.000080\n";
    eop_table t;
    eop_value v;
    char err[256];
    (void)state;
    assert_int_equal(eop_parse(text, "c04", &t, err, sizeof(err)), 0);
    assert_int_equal(t.format, EOP_C04);
    assert_int_equal(t.n, 4);
    TU_CLOSE(t.last_observed_mjd, 61103.0, 0.0);
    assert_int_equal(eop_at_mjd(&t, 61101.0, &v), EOP_OBSERVED);
    TU_CLOSE(v.xp_rad / AS, 0.105, 1e-12);
    /* linear data: exact anywhere inside */
    assert_int_equal(eop_at_mjd(&t, 61101.25, &v), EOP_OBSERVED);
    TU_CLOSE(v.dut1_s, 0.06691 - 0.25 * 0.00029, 1e-12);
    eop_free(&t);
}

static void
test_bad_files(void **state)
{
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"", "0 daily values"},
        {"garbage\nmore garbage\n", "c04:1:"},
        {"2026 3 1 0 61100 0.1 0.3 0.07 0 0\n2026 3 2 0 61102 0.1 0.3 0.07 0 0\n", ":2: not the day after"},
        {"2026 3 1 0 61100 5.0 0.3 0.07 0 0\n", ":1: a value out of range"},
        {"2026 3 1 0 61100 0.1 0.3 nan 0 0\n", ":1:"},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        eop_table t;
        char err[256] = "";
        assert_int_equal(eop_parse(bad[i].text, "c04", &t, err, sizeof(err)), -1);
        if (!strstr(err, bad[i].want)) {
            print_error("case %zu: '%s' does not say '%s'\n", i, err, bad[i].want);
            fail();
        }
        assert_null(t.row);
    }
    {
        eop_table t;
        char err[256];
        assert_int_equal(eop_load("/nonexistent/finals.all", &t, err, sizeof(err)), -1);
        assert_non_null(strstr(err, "No such file"));
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_finals_nodes),
        cmocka_unit_test(test_finals_flags),
        cmocka_unit_test(test_cubic_and_leap),
        cmocka_unit_test(test_c04),
        cmocka_unit_test(test_bad_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
