/*
 * test_cpf.c - ILRS CPF predictions (support/cpf.c).
 *
 * Known answers on a real prediction: the first day of CNES's Jason-3 CPF
 * of 2018-06-13 (tests/data/cpf, from Orekit's test resources, see
 * REFERENCE-ORIGIN.md): its header fields, 360 records at 240 s, the first
 * and the last records' epochs and positions as printed (1 mm).  The
 * interpolation: through the records themselves (the Lagrange polynomial
 * passes through its nodes: 1e-6 m, rounding of 7000 km sums); its velocity
 * against a fourth-order central difference of the interpolated positions
 * (h = 0.5 s: truncation h^4/30 |x^(5)| ~ n^5 r h^4 / 30 ~ 3e-11 m/s,
 * rounding ~1e-9 m / h: 1e-7 m/s allowed);
 * and a record left out and predicted from its neighbours (a gap of 480 s,
 * twice the file's spacing: the worst case of the 10-point interpolant, a
 * bound on it at the file's own spacing), measured.  Epochs outside the
 * records refused.  Then malformed files, each refused with NAME:LINE.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cpf.h"
#include "selfcal/status.h"
#include "selfcal/time.h"
#include "testutil.h"

#define J3 "data/cpf/jason3_cpf_180613_16401-day1.cne"

static sc_epoch
epoch(const char *iso)
{
    sc_epoch t;
    assert_int_equal(sc_time_from_iso(NULL, iso, &t), SC_OK);
    return t;
}

static void
test_jason3(void **state)
{
    cpf_eph c;
    char err[300];
    double x[6], xp[6], xm[6], xp2[6], xm2[6];
    int k, i;
    (void)state;
    assert_int_equal(cpf_load(J3, NULL, &c, err, sizeof err), 0);
    assert_int_equal(c.version, 2);
    assert_string_equal(c.source, "CNE");
    assert_string_equal(c.target, "jason3");
    assert_int_equal(c.cospar, 1600201);
    assert_int_equal(c.sic, 4379);
    assert_int_equal(c.norad, 41240);
    assert_true(c.step_s == 240.0);
    assert_int_equal(c.n, 360);
    assert_false(c.has_vel);
    tu_close(sc_time_diff(c.t[0], epoch("2018-06-13T00:00:00Z")), 0.0, 1e-9, "first epoch");
    tu_close(sc_time_diff(c.t[359], epoch("2018-06-13T23:56:00Z")), 0.0, 1e-9, "last epoch");
    tu_close(c.r[0][0], 6566174.663, 5e-4, "first x");
    tu_close(c.r[0][2], -3022783.901, 5e-4, "first z");
    /* through its nodes */
    for (k = 0; k < c.n; k += 37) {
        assert_int_equal(cpf_interp(&c, c.t[k], x), 0);
        for (i = 0; i < 3; i++)
            tu_close(x[i], c.r[k][i], 1e-6, "interpolant at a record");
    }
    /* velocity = d(position)/dt, between records */
    for (k = 5; k < c.n - 5; k += 53) {
        sc_epoch t = sc_time_add(c.t[k], 97.3);
        assert_int_equal(cpf_interp(&c, t, x), 0);
        assert_int_equal(cpf_interp(&c, sc_time_add(t, 0.5), xp), 0);
        assert_int_equal(cpf_interp(&c, sc_time_add(t, -0.5), xm), 0);
        assert_int_equal(cpf_interp(&c, sc_time_add(t, 1.0), xp2), 0);
        assert_int_equal(cpf_interp(&c, sc_time_add(t, -1.0), xm2), 0);
        for (i = 0; i < 3; i++)
            tu_close(x[3 + i], (8.0 * (xp[i] - xm[i]) - (xp2[i] - xm2[i])) / 6.0, 1e-7,
                     "velocity vs central difference");
        /* an ITRF LEO velocity: 6.5 .. 7.5 km/s */
        assert_true(sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) > 6000.0);
    }
    /* outside the records */
    assert_int_equal(cpf_interp(&c, sc_time_add(c.t[0], -1.0), x), -1);
    assert_int_equal(cpf_interp(&c, sc_time_add(c.t[359], 1.0), x), -1);
    {
        /* a record left out: predicted from the others */
        cpf_eph d = c;
        double worst = 0.0;
        static sc_epoch t[360];
        static double r[360][3], v[360][3];
        for (k = 20; k < 340; k += 10) {
            int j, m = 0;
            for (j = 0; j < c.n; j++) {
                if (j == k)
                    continue;
                t[m] = c.t[j];
                memcpy(r[m], c.r[j], sizeof r[m]);
                memcpy(v[m], c.v[j], sizeof v[m]);
                m++;
            }
            d.t = t, d.r = r, d.v = v, d.n = m;
            assert_int_equal(cpf_interp(&d, c.t[k], x), 0);
            for (i = 0; i < 3; i++)
                worst = fmax(worst, fabs(x[i] - c.r[k][i]));
        }
        print_message("    a record left out (a 480 s gap): worst %.3f m\n", worst);
        /* measured 0.30 m (at the file's own 240 s it is far smaller: the
         * error goes as the gap to the 10th power); 0.5 m is the bound
         * asserted at twice the file's spacing */
        assert_true(worst < 0.5);
    }
    cpf_free(&c);
}

static void
refused(const char *text, int line, const char *what)
{
    cpf_eph c;
    char err[300], where[32];
    if (cpf_parse(text, "bad.cpf", NULL, &c, err, sizeof err) != -1 || c.t || c.n)
        fail_msg("accepted: %s", what);
    snprintf(where, sizeof where, "bad.cpf:%d: ", line);
    if (strncmp(err, where, strlen(where)) || !strstr(err, what))
        fail_msg("want '%s...%s', got '%s'", where, what, err);
}

static void
test_malformed(void **state)
{
    static const char h[] = "H1 CPF 2 CNE 2018 6 13 6 164 1 jason3\n"
                            "H2 1600201 4379 41240 2018 6 13 0 0 0 2018 6 18 0 0 0 240 1 1 0 0 0 1\n"
                            "H9\n";
    static const char r10[] = "10 0 58282 0.000000 0 6566174.663 2703003.220 -3022783.901\n";
    char t[1000];
    (void)state;
    refused("", 0, "no H9");
    refused("10 0 58282 0 0 1 2 3\n", 1, "not a CPF file");
    refused("H2 1600201 4379 41240\n", 1, "H2 before H1");
    refused("H1 CPF 2 CNE 2018 6 13 6 164 1 jason3\nH2 1 2 3\n", 2, "at least 20");
    refused("H1 CPF 2 CNE 2018 6 13 6 164 1 jason3\n"
            "H2 1600201 4379 41240 2018 6 13 0 0 0 2018 6 18 0 0 0 240 1 1 1 0 0 1\n", 2,
            "only 0");
    refused("H1 CPF 3 CNE 2018 6 13 6 164 1 jason3\n", 1, "H1 version");
    snprintf(t, sizeof t, "%s10 1 58282 0.0 0 6566174.663 2703003.220 -3022783.901\n", h);
    refused(t, 4, "direction 1");
    snprintf(t, sizeof t, "%s10 0 58282 0.0 0 6566174.663 2703003.2x0 -3022783.901\n", h);
    refused(t, 4, "not a number");
    snprintf(t, sizeof t, "%s10 0 58282 240.0 0 6566174.663 2703003.220 -3022783.901\n%s", h,
             r10);
    refused(t, 5, "not after the previous");
    snprintf(t, sizeof t, "%s20 0 1.0 2.0 3.0\n", h);
    refused(t, 4, "record 20 without its record 10");
    snprintf(t, sizeof t, "%s%s99\n%s", h, r10, r10);
    refused(t, 6, "after 99");
    snprintf(t, sizeof t, "%s55 0 1 2 3\n", h);
    refused(t, 4, "unknown record type");
    snprintf(t, sizeof t, "%s10 0 58282 0.0 0 66174.663 3.220 -2783.901\n", h);
    refused(t, 4, "not a satellite");
    snprintf(t, sizeof t, "%s10 0 58282 0.0 0 6566174.663 2703003.220 -3022783e183\n", h);
    refused(t, 4, "beyond 1e9 m");
    snprintf(t, sizeof t, "%s10 0 58282 90000.0 0 6566174.663 2703003.220 -3022783.901\n", h);
    refused(t, 4, "outside 0..86401");
    snprintf(t, sizeof t, "%s10 0 582x2 0.0 0 6566174.663 2703003.220 -3022783.901\n", h);
    refused(t, 4, "MJD");
    snprintf(t, sizeof t, "%s%sH3 0 0 0\n", h, r10);
    refused(t, 5, "header record after H9");
    snprintf(t, sizeof t, "%s\x01\n", h);
    refused(t, 4, "control character");
    snprintf(t, sizeof t, "%s", h);
    refused(t, 3, "no position record");
    /* a leap second: 86400.5 of 2016-12-31 is 23:59:60.5 */
    {
        cpf_eph c;
        char err[300];
        snprintf(t, sizeof t, "%s10 0 57753 86400.500000 1 6566174.663 2703003.220 -3022783.901\n",
                 h);
        assert_int_equal(cpf_parse(t, "leap", NULL, &c, err, sizeof err), 0);
        tu_close(sc_time_diff(c.t[0], epoch("2017-01-01T00:00:00Z")), -0.5, 1e-9,
                 "inside the leap second");
        cpf_free(&c);
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_jason3),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
