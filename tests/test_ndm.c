/*
 * test_ndm.c - CCSDS orbit messages, OEM and OPM in KVN (support/ndm.c).
 *
 * Known answers: an OPM and an OEM written by another library (beyond 0.9,
 * tests/data/ndm, REFERENCE-ORIGIN.md) read back to the values put in, to
 * the files' printed digits (6 decimals of km and km/s: 5e-4 m, 5e-4 m/s;
 * the covariance to 1e-12 relative, 13 digits printed); the OPM's
 * Keplerian block and META_START lines skipped.  Round trips: an OEM and
 * an OPM written here and read back (17 significant digits: 1e-15
 * relative; epochs to the microsecond written: 5e-7 s).  Epochs in TAI,
 * GPS and TT and the day-of-year form.  Then malformed messages, each
 * refused with what and NAME:LINE.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "ndm.h"
#include "selfcal/status.h"
#include "selfcal/time.h"
#include "testutil.h"

static const double x0[6] = {6503514.0, 1239647.0, -717490.0, -873.160, 8740.420, -4191.076};

static sc_epoch
epoch(const char *iso)
{
    sc_epoch t;
    assert_int_equal(sc_time_from_iso(NULL, iso, &t), SC_OK);
    return t;
}

static void
test_beyond_opm(void **state)
{
    ndm_orbit o;
    char err[300];
    int k;
    (void)state;
    assert_int_equal(ndm_load("data/ndm/beyond-0.9.opm", NULL, &o, err, sizeof err), 0);
    assert_int_equal(o.kind, NDM_OPM);
    assert_int_equal(o.n, 1);
    assert_int_equal(o.frame, NDM_GCRF);
    assert_string_equal(o.object_name, "SELFCALTEST");
    assert_string_equal(o.object_id, "2026-001A");
    tu_close(sc_time_diff(o.t[0], epoch("2026-03-01T04:06:32.7Z")), 0.0, 5e-7, "OPM epoch");
    for (k = 0; k < 6; k++)
        tu_close(o.x[0][k], x0[k], 5e-4, "OPM state (m, m/s)");
    assert_true(o.have_cov);
    tu_close_rel(o.cov[0][0], 1e4, 1e-12, 0.0, "C(x,x) m^2");
    tu_close_rel(o.cov[1][1], 2.5e5, 1e-12, 0.0, "C(y,y)");
    tu_close_rel(o.cov[0][1], 1234.5, 1e-12, 0.0, "C(x,y)");
    tu_close_rel(o.cov[1][0], 1234.5, 1e-12, 0.0, "C(y,x), symmetric");
    tu_close_rel(o.cov[3][0], -2.5, 1e-12, 0.0, "C(vx,x) m^2/s");
    tu_close_rel(o.cov[4][4], 0.04, 1e-12, 0.0, "C(vy,vy) m^2/s^2");
    assert_true(o.cov[2][1] == 0.0);
    ndm_free(&o);
}

static void
test_beyond_oem(void **state)
{
    ndm_orbit o;
    char err[300];
    int i, k;
    const double dx[6] = {1000.0, -2000.0, 3000.0, 1.0, 2.0, 3.0};
    (void)state;
    assert_int_equal(ndm_load("data/ndm/beyond-0.9.oem", NULL, &o, err, sizeof err), 0);
    assert_int_equal(o.kind, NDM_OEM);
    assert_int_equal(o.n, 7);
    assert_int_equal(o.frame, NDM_ITRF);
    assert_false(o.have_cov);
    for (i = 0; i < 7; i++) {
        tu_close(sc_time_diff(o.t[i], epoch("2026-03-01T04:06:32.7Z")), 60.0 * i, 5e-7,
                 "OEM epoch");
        for (k = 0; k < 6; k++)
            tu_close(o.x[i][k], x0[k] + i * dx[k], 5e-4, "OEM state (m, m/s)");
    }
    ndm_free(&o);
}

/* write o, read it back, compare */
static void
round_trip(const ndm_orbit *o)
{
    char *buf = NULL, err[300];
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    ndm_orbit b;
    int i, j;
    assert_non_null(f);
    assert_int_equal(ndm_write(f, o, NULL, epoch("2026-12-21T00:00:00Z"), err, sizeof err), 0);
    fclose(f);
    if (ndm_parse(buf, "rt", NULL, &b, err, sizeof err) != 0)
        fail_msg("%s\n%s", err, buf);
    assert_int_equal(b.kind, o->kind);
    assert_int_equal(b.n, o->kind == NDM_OPM ? 1 : o->n);
    assert_int_equal(b.frame, o->frame);
    assert_string_equal(b.object_name, o->object_name);
    for (i = 0; i < b.n; i++) {
        tu_close(sc_time_diff(b.t[i], o->t[i]), 0.0, 5e-7, "epoch written to 1 us");
        for (j = 0; j < 6; j++)
            tu_close_rel(b.x[i][j], o->x[i][j], 1e-15, 1e-3, "state, 17 digits");
    }
    assert_int_equal(b.have_cov, o->have_cov);
    for (i = 0; o->have_cov && i < 6; i++)
        for (j = 0; j < 6; j++)
            tu_close_rel(b.cov[i][j], o->cov[i][j], 1e-15, 1e-30, "covariance, 17 digits");
    ndm_free(&b);
    free(buf);
}

static void
test_round_trip(void **state)
{
    sc_epoch t[3];
    double x[3][6];
    ndm_orbit o;
    int i, j;
    (void)state;
    memset(&o, 0, sizeof o);
    for (i = 0; i < 3; i++) {
        t[i] = sc_time_add(epoch("2016-12-31T23:59:59.5Z"), 0.75 * i); /* over the leap second */
        for (j = 0; j < 6; j++)
            x[i][j] = x0[j] * (1.0 + 0.1 * i) + 1.0 / 3.0;
    }
    o.kind = NDM_OEM;
    o.frame = NDM_GCRF;
    o.n = 3;
    o.t = t;
    o.x = x;
    snprintf(o.object_name, sizeof o.object_name, "SAT A");
    o.have_cov = 1;
    o.cov_t = t[1];
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            o.cov[i][j] = (i == j ? 10.0 : 0.1) * (1 + i) * (1 + j) / 3.0;
    round_trip(&o);
    o.kind = NDM_OPM;
    o.cov_t = t[0];
    o.frame = NDM_ITRF;
    round_trip(&o);
}

static const char opm_head[] = "CCSDS_OPM_VERS = 2.0\nCREATION_DATE = 2026-03-01T00:00:00\n"
                               "ORIGINATOR = TEST\nOBJECT_NAME = S\nOBJECT_ID = 1\n"
                               "CENTER_NAME = EARTH\nREF_FRAME = GCRF\n";
static const char sv[] = "X = 7000.0\nY = 0\nZ = 0\nX_DOT = 0\nY_DOT = 7.5\nZ_DOT = 0\n";

static void
test_time_systems(void **state)
{
    static const struct {
        const char *ts, *epoch;
        double dt;                /* the epoch minus 2026-03-01T00:00:00 UTC, s */
    } c[] = {
        {"UTC", "2026-03-01T00:00:00", 0.0},
        {"UTC", "2026-060T00:00:00", 0.0},       /* day of the year */
        {"TAI", "2026-03-01T00:00:37", 0.0},     /* TAI - UTC 37 s */
        {"GPS", "2026-03-01T00:00:18", 0.0},     /* GPS = TAI - 19 s */
        {"TT", "2026-03-01T00:01:09.184", 0.0},  /* TT = TAI + 32.184 s */
    };
    char text[600], err[300];
    ndm_orbit o;
    size_t i;
    (void)state;
    for (i = 0; i < sizeof c / sizeof c[0]; i++) {
        snprintf(text, sizeof text, "%sTIME_SYSTEM = %s\nEPOCH = %s\n%s", opm_head, c[i].ts,
                 c[i].epoch, sv);
        if (ndm_parse(text, "ts", NULL, &o, err, sizeof err) != 0)
            fail_msg("%s: %s", c[i].ts, err);
        tu_close(sc_time_diff(o.t[0], epoch("2026-03-01T00:00:00Z")), c[i].dt, 1e-9, c[i].ts);
        assert_false(o.have_cov);
        ndm_free(&o);
    }
}

static void
refused(const char *text, int line, const char *what)
{
    ndm_orbit o;
    char err[300], where[32];
    if (ndm_parse(text, "bad.ndm", NULL, &o, err, sizeof err) != -1 || o.t || o.x)
        fail_msg("accepted: %s", what);
    snprintf(where, sizeof where, "bad.ndm:%d: ", line);
    if (strncmp(err, where, strlen(where)) || !strstr(err, what))
        fail_msg("want '%s...%s', got '%s'", where, what, err);
}

static void
test_malformed(void **state)
{
    char t[1200];
    static const char oem_head[] = "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2026-03-01T00:00:00\n"
                                   "ORIGINATOR = T\nMETA_START\nOBJECT_NAME = S\nOBJECT_ID = 1\n"
                                   "CENTER_NAME = EARTH\nREF_FRAME = GCRF\nTIME_SYSTEM = UTC\n"
                                   "META_STOP\n";   /* 10 lines */
    (void)state;
    refused("", 0, "empty");
    refused("CCSDS_TDM_VERS = 2.0\n", 1, "not an OEM or OPM");
    refused("CCSDS_OEM_VERS = 9.0\n", 1, "versions");
    snprintf(t, sizeof t, "%s2026-03-01T00:00:00 7000 0 0 0 7.5\n", oem_head);
    refused(t, 11, "6 (or 9) numbers");
    snprintf(t, sizeof t, "%s2026-03-01T00:00:00 7000 0 0 0 7.5 x\n", oem_head);
    refused(t, 11, "not a number");
    snprintf(t, sizeof t, "%s2026-03-01T00:00:10 7000 0 0 0 7.5 0\n"
             "2026-03-01T00:00:05 7000 0 0 0 7.5 0\n", oem_head);
    refused(t, 12, "not after the previous");
    snprintf(t, sizeof t, "%s2026-02-30T00:00:00 7000 0 0 0 7.5 0\n", oem_head);
    refused(t, 11, "is not YYYY-MM-DD");
    snprintf(t, sizeof t, "%s2026-03-01T00:00:00 7000 0 0 0 7.5 0\nCOVARIANCE_START\n"
             "EPOCH = 2026-03-01T00:00:00\n1\n2 3\nCOVARIANCE_STOP\n", oem_head);
    refused(t, 16, "3 of 21 values");
    snprintf(t, sizeof t, "%s2026-03-01T00:00:00 7000 0 0 0 7.5 0\nCOVARIANCE_START\n",
             oem_head);
    refused(t, 12, "ends inside COVARIANCE_START");
    refused("CCSDS_OEM_VERS = 2.0\nMETA_START\nCENTER_NAME = MARS\n", 3, "only EARTH");
    refused("CCSDS_OEM_VERS = 2.0\nMETA_START\nREF_FRAME = TOD\n", 3, "GCRF, EME2000 or ITRF");
    refused("CCSDS_OEM_VERS = 2.0\nMETA_START\nTIME_SYSTEM = UT1\n", 3, "UTC, TAI, GPS or TT");
    snprintf(t, sizeof t, "%sEPOCH = 2026-03-01T00:00:00\n%s", opm_head, sv);
    refused(t, 8, "before TIME_SYSTEM");
    snprintf(t, sizeof t, "%sTIME_SYSTEM = UTC\nEPOCH = 2026-03-01T00:00:00\nX = 1\nY = 2\n",
             opm_head);
    refused(t, 11, "lacks one of X");
    snprintf(t, sizeof t, "%sTIME_SYSTEM = UTC\nEPOCH = 2026-03-01T00:00:00\n%sCX_X = 1\n",
             opm_head, sv);
    refused(t, 16, "incomplete covariance");
    snprintf(t, sizeof t, "%sTIME_SYSTEM = UTC\nEPOCH = 2026-03-01T00:00:00\n%s", opm_head,
             "X = 1e999\n");
    refused(t, 10, "not a number");
    snprintf(t, sizeof t, "%sTIME_SYSTEM = UTC\nthis line has no equals sign\n", opm_head);
    refused(t, 9, "not KEY = VALUE");
    snprintf(t, sizeof t, "%sTIME_SYSTEM = UTC\nEPOCH = 2026-03-01T00:00:00\x01\n", opm_head);
    refused(t, 9, "control character");
    snprintf(t, sizeof t, "%s", oem_head);
    refused(t, 10, "no state vector");
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_beyond_opm),
        cmocka_unit_test(test_beyond_oem),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_time_systems),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
