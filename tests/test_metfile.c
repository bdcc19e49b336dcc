/*
 * test_metfile.c - a station's meteorology series (support/metfile.c):
 * a file read to its values (the pressure and humidity as written, the
 * temperature +273.15 K, the times exactly), comments and a CR LF line
 * end; then malformed files, each refused with what and NAME:LINE.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "metfile.h"
#include "selfcal/status.h"
#include "selfcal/time.h"
#include "testutil.h"

static void
test_read(void **state)
{
    static const char t[] = "# a station's met log\nutc,pressure_hpa,temperature_c,rh_percent\r\n"
                            "2026-03-01T04:00:00Z,1013.2,15.1,61\n"
                            "2026-03-01T04:01:00.5, 1013.0 , -2.5 ,100\n";
    metfile m;
    char err[200];
    sc_epoch e;
    (void)state;
    assert_int_equal(metfile_parse(t, "m.csv", NULL, &m, err, sizeof err), 0);
    assert_int_equal(m.n, 2);
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:01:00.5Z", &e), SC_OK);
    assert_true(sc_time_diff(m.rec[1].t, e) == 0.0);
    assert_true(m.rec[0].pressure_hpa == 1013.2 && m.rec[0].rh_percent == 61.0);
    tu_close(m.rec[0].temperature_k, 288.25, 1e-12, "15.1 C in K");
    tu_close(m.rec[1].temperature_k, 270.65, 1e-12, "-2.5 C in K");
    assert_true(m.rec[1].rh_percent == 100.0);
    metfile_free(&m);
}

static void
refused(const char *text, int line, const char *what)
{
    metfile m;
    char err[300], where[32];
    if (metfile_parse(text, "bad.csv", NULL, &m, err, sizeof err) != -1 || m.rec || m.n)
        fail_msg("accepted: %s", what);
    snprintf(where, sizeof where, "bad.csv:%d: ", line);
    if (strncmp(err, where, strlen(where)) || !strstr(err, what))
        fail_msg("want '%s...%s', got '%s'", where, what, err);
}

#define H "utc,pressure_hpa,temperature_c,rh_percent\n"

static void
test_malformed(void **state)
{
    (void)state;
    refused("", 0, "no header");
    refused("# only a comment\n", 1, "no header");
    refused("time,p,t,rh\n", 1, "the header must be");
    refused(H, 1, "no record");
    refused(H "2026-03-01T04:00:00Z,1013.2,15.1\n", 2, "3 fields");
    refused(H "2026-03-01T04:00:00Z,1013.2,15.1,61,7\n", 2, "5 fields");
    refused(H "2026-03-01 04:00,1013.2,15.1,61\n", 2, "not an ISO-8601");
    refused(H "2026-03-01T04:00:00Z,10x3.2,15.1,61\n", 2, "not a number");
    refused(H "2026-03-01T04:00:00Z,1e999,15.1,61\n", 2, "not a number");
    refused(H "2026-03-01T04:00:00Z,50,15.1,61\n", 2, "pressure");
    refused(H "2026-03-01T04:00:00Z,1013,99,61\n", 2, "temperature");
    refused(H "2026-03-01T04:00:00Z,1013,15,101\n", 2, "humidity");
    refused(H "2026-03-01T04:00:10Z,1013,15,60\n2026-03-01T04:00:10Z,1013,15,60\n", 3,
            "not after the previous");
    refused(H "2026-03-01T04:00:10Z,1013,15,60\x01\n", 2, "control character");
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_read),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
