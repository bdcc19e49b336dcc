/*
 * test_gravity_tv.c - EIGEN-6S's time-variable terms (drift, annual and
 * semi-annual), evaluated at an epoch by sc_gravity_field_eigen6s_at and
 * sc_gravity_field_parse_at, against values worked out by hand from the
 * ICGEM lines of data/gravity/eigen-6s-40.txt (the lines of the original
 * eigen-6s.gfc, unchanged); the ICGEM line syntax and its errors; the
 * tools' force set-up evaluating the field at the frame's T0.
 *
 * The rule (EIGEN-6S header; Barthelmes & Foerste 2011): with
 * dt = (t - t0) in Julian years (31557600 s) and t0 = 2005-01-01T12:00 TT,
 *   G(t) = gfct + trnd dt + acos1 cos(2 pi dt) + asin1 sin(2 pi dt)
 *                         + acos2 cos(4 pi dt) + asin2 sin(4 pi dt)
 * (periods 1.0 and 0.5 year).
 *
 * Tolerance: the expected values below were computed in 40-digit decimal
 * arithmetic (mpmath) from the decimal strings of the file.  The library
 * rounds each coefficient to double once (0.5 ulp) and each of the ~11
 * operations once more, so its result is within a few ulp of the largest
 * partial sum, about |gfct|; sin and cos of a phase of up to 2 pi x 42 rad
 * add an error of ulp(264 rad) x amplitude = 5.7e-14 x 1e-10 < 1e-23.  The
 * bound is 8 DBL_EPSILON |G| (8.6e-19 for C20, whose ulp is 5.4e-20, so an
 * absolute 1e-20 is not reachable for it; 1.2e-24 for C21).  Every
 * time-variable part tested is at least 1e-11, i.e. 1e7 times the bound.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "models.h"
#include "selfcal/selfcal.h"

#define GRAVITY_TXT "../data/gravity/eigen-6s-40.txt"

static sc_gravity_field g_a, g_b;

#define TOL(x) (8.0 * DBL_EPSILON * fabs(x))

/* t0 of the file, 2005-01-01T12:00:00 TT = 11:59:27.816 TAI =
 * 11:58:55.816 UTC (TAI - UTC = 32 s in 2005) */
static sc_epoch
epoch_t0(void)
{
    sc_epoch t;
    assert_true(sc_time_from_iso(NULL, "2005-01-01T11:58:55.816Z", &t) >= 0);
    return t;
}

/* the Orekit reference pass's T0, 2026-03-01T04:00:00 UTC */
static sc_epoch
epoch_2026(void)
{
    sc_epoch t;
    assert_true(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t) >= 0);
    return t;
}

/* largest |got - want| / TOL seen, printed per test */
static double g_worst;

static void
close_to(double got, double want, const char *what)
{
    double tol = TOL(want);
    if (fabs(got - want) / tol > g_worst)
        g_worst = fabs(got - want) / tol;
    if (!(fabs(got - want) <= tol)) {
        print_error("%s: got %.20e, want %.20e, |diff| %.3e > %.3e\n", what, got, want,
                    fabs(got - want), tol);
        fail();
    }
}

/*
 * At t0 itself dt = 0: sin = 0, cos = 1, so G = gfct + acos1 + acos2.
 * From the lines of the file (C column; S the same way):
 *   gfct 2 0 -4.84165299820e-04   acos 2 0 4.10019292536e-11 (1.0)
 *                                 acos 2 0 3.33920225943e-11 (0.5)
 *     C20 = -4.84165299820e-04 + 4.10019292536e-11 + 3.33920225943e-11
 *         = -4.841652254260481521e-04
 *   gfct 3 0 9.57211326674e-07, acos -1.76087178236e-11, 1.06252954726e-11
 *     C30 = 9.57204343251649e-07
 *   gfct 4 0 5.39990167207e-07, acos -7.55038367226e-12, 8.18242215021e-12
 *     C40 = 5.3999079924547795e-07
 *   gfct 2 1 C -2.81659771626e-10, acos C -3.25582782159e-12, 2.88077609582e-12
 *     C21 = -2.8203482335177e-10
 *            S  1.44256587723e-09, acos S -8.73783430976e-12, -8.42405495829e-12
 *     S21 = 1.42540398796195e-09
 *   gfct 2 2 C 2.43935822272e-06, acos C 1.77719479818e-11, -1.14657310264e-11
 *     C22 = 2.4393645289369554e-06
 *            S -1.40028526124e-06, acos S 4.65190041988e-11, -1.83387744450e-12
 *     S22 = -1.4002405761132457e-06
 */
static void
test_at_t0(void **state)
{
    (void)state;
    g_worst = 0.0;
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_a, 40, epoch_t0()), SC_OK);
    assert_int_equal(g_a.time_variable, 1);
    close_to(g_a.c[2][0], -4.841652254260481521e-04, "C20(t0)");
    close_to(g_a.c[3][0], 9.57204343251649e-07, "C30(t0)");
    close_to(g_a.c[4][0], 5.3999079924547795e-07, "C40(t0)");
    close_to(g_a.c[2][1], -2.8203482335177e-10, "C21(t0)");
    close_to(g_a.s[2][1], 1.42540398796195e-09, "S21(t0)");
    close_to(g_a.c[2][2], 2.4393645289369554e-06, "C22(t0)");
    close_to(g_a.s[2][2], -1.4002405761132457e-06, "S22(t0)");
    assert_true(g_a.s[2][0] == 0.0 && g_a.c[0][0] == 1.0 && g_a.c[1][0] == 0.0);
    print_message("    worst |got - want| / tol = %.3g\n", g_worst);
}

/*
 * At 2026-03-01T04:00:00 UTC = 04:01:09.184 TT:
 *   MJD 61100 - MJD 53371 = 7729 days, minus 0.5 (t0 at noon), plus
 *   (4 x 3600 + 37 + 32.184) / 86400 = 0.167467407407..., so
 *   dt = 7728.667467407407407 days = 21.15993830912363424 Julian years;
 *   cos(2 pi dt) = 0.53615402906244321228, sin(2 pi dt) = 0.84412016746438939664,
 *   cos(4 pi dt) = -0.42507771424021759861, sin(4 pi dt) = 0.90515685759779332768.
 * C20: trnd -1.26059939709e-11, acos1 4.10019292536e-11, asin1 5.32367408468e-11,
 *      acos2 3.33920225943e-11, asin2 -2.44369818145e-11:
 *   -4.84165299820e-04 - 2.6674205474942847e-10 + 2.1983349568650895e-11
 *   + 4.4938206598859115e-11 - 1.4194204638242745e-11 - 2.2119301668387242e-11
 *   = -4.8416553595400488855e-04
 * C30: trnd -8.37191630994e-12, asin1 9.47617140143e-11, asin2 -9.12524501214e-12
 *   (acos as above): 9.57211326674e-07 - 1.7714923264747638e-10
 *   - 9.4409850077467962e-12 + 7.9990273902963492e-11 - 4.5165763126197406e-12
 *   - 8.2597780999985798e-12 = 9.57091950375835122e-07
 * C40: trnd 1.24909421173e-12, asin1 -3.49716489378e-12, asin2 -1.53713963319e-11:
 *   5.39990167207e-07 + 2.6430756462490215e-11 - 4.0481686268494847e-12
 *   - 2.9520274157881572e-12 - 3.4781653045597932e-12 - 1.3913524800672851e-11
 *   = 5.3999220607731461993e-07
 * C21: trnd -1.67484228102e-11, asin1 -1.03600699563e-11, asin2 1.28329661995e-12:
 *   -2.81659771626e-10 - 3.5439559343895109e-10 - 1.745625204479076e-12
 *   - 8.7451439864547453e-12 - 1.2245537180490237e-12 + 1.1615847358798117e-12
 *   = -6.4660910323805412792e-10
 * S21: trnd 1.20876400278e-11, asin1 -1.56306404108e-11, asin2 2.50783416330e-12:
 *   1.44256587723e-09 + 2.5577371729114149e-10 - 4.6848250704578765e-12
 *   - 1.3194138801140148e-11 + 3.5808780263038848e-12 + 2.2699832906290193e-12
 *   = 1.6863114919664763706e-09
 * C22: trnd 2.63805105735e-13, asin1 1.02157406803e-11, asin2 -4.58853372312e-12:
 *   2.43935822272e-06 + 5.5820997629844374e-12 + 9.5285015147302262e-12
 *   + 8.6233127338276113e-12 + 4.873826736795256e-12 - 4.1533427658008023e-12
 *   = 2.4393826771179825367e-06
 * S22: trnd -3.70207190376e-12, asin1 -3.01092378069e-11, asin2 3.74091868454e-12:
 *   -1.40028526124e-06 - 7.8335613099501488e-11 + 2.4941351529159333e-11
 *   - 2.5415814859785553e-11 + 7.7954043230475151e-13 + 3.3861182010270971e-12
 *   = -1.4003599056577967959e-06
 */
static void
test_at_2026(void **state)
{
    sc_epoch t = epoch_2026();
    (void)state;
    g_worst = 0.0;
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_a, 40, t), SC_OK);
    assert_int_equal(g_a.time_variable, 1);
    assert_true(g_a.epoch.s == t.s && g_a.epoch.f == t.f);
    close_to(g_a.c[2][0], -4.8416553595400488855e-04, "C20(2026)");
    close_to(g_a.c[3][0], 9.57091950375835122e-07, "C30(2026)");
    close_to(g_a.c[4][0], 5.3999220607731461993e-07, "C40(2026)");
    close_to(g_a.c[2][1], -6.4660910323805412792e-10, "C21(2026)");
    close_to(g_a.s[2][1], 1.6863114919664763706e-09, "S21(2026)");
    close_to(g_a.c[2][2], 2.4393826771179825367e-06, "C22(2026)");
    close_to(g_a.s[2][2], -1.4003599056577967959e-06, "S22(2026)");
    print_message("    worst |got - want| / tol = %.3g\n", g_worst);
    print_message("    C20(2026-03-01) - gfct = %.4e, C21 %.4e -> %.4e\n",
                  g_a.c[2][0] - -4.84165299820e-04, -2.81659771626e-10, g_a.c[2][1]);
    /* the static mode is the gfct column, as the field was before */
    assert_int_equal(sc_gravity_field_eigen6s(&g_b, 40), SC_OK);
    assert_int_equal(g_b.time_variable, 0);
    assert_true(g_b.epoch.s == 0 && g_b.epoch.f == 0.0);
    assert_true(g_b.c[2][0] == -4.84165299820e-04 && g_b.c[2][1] == -2.81659771626e-10 &&
                g_b.s[2][1] == 1.44256587723e-09);
    /* degree 41 and above do not exist; d/o 40 is time-variable too:
     * gfct 40 40 -1.77701427571e-09, trnd 40 40 ... */
    assert_true(g_a.c[40][40] != g_b.c[40][40]);
    assert_true(fabs(g_a.c[40][40] - g_b.c[40][40]) < 1e-11);
}

/*
 * The drift alone: 21 Julian years after t0 (2026-01-01T18:00 TT) the
 * annual and semi-annual terms are back to their t0 phase, so
 *   C20(t0 + 21 y) - C20(t0) = 21 x trnd = 21 x -1.26059939709e-11
 *                            = -2.647258733889e-10.
 * Both values carry up to 8.6e-19 (TOL of C20): bound 2 x TOL.
 * Also C21 (21 x -1.67484228102e-11 = -3.517168790142e-10) and S21
 * (21 x 1.20876400278e-11 = 2.538404405838e-10).
 */
static void
test_drift_21_years(void **state)
{
    sc_epoch t0 = epoch_t0(), t21 = sc_time_add(t0, 21.0 * SC_GRAVITY_YEAR_S);
    double d;
    (void)state;
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_a, 4, t0), SC_OK);
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_b, 4, t21), SC_OK);
    d = g_b.c[2][0] - g_a.c[2][0];
    print_message("    C20 drift 2005.0 -> 2026.0: %.10e (21 trnd = -2.647258733889e-10)\n", d);
    assert_true(fabs(d - -2.647258733889e-10) <= 2.0 * TOL(g_a.c[2][0]));
    d = g_b.c[2][1] - g_a.c[2][1];
    assert_true(fabs(d - -3.517168790142e-10) <= 2.0 * TOL(g_b.c[2][1]));
    d = g_b.s[2][1] - g_a.s[2][1];
    assert_true(fabs(d - 2.538404405838e-10) <= 2.0 * TOL(g_b.s[2][1]));
    /* -2.6e-10 against the "below 1e-11" */
    assert_true(g_b.c[2][0] - g_a.c[2][0] < -2.6e-10);
}

/* the parser and the embedded table give the same bits at any epoch */
static void
test_parse_equals_embedded(void **state)
{
    char *txt = tu_read_file(GRAVITY_TXT);
    sc_epoch ts[3];
    int k, n, m, diff = 0, bad = -1;
    (void)state;
    assert_non_null(txt);
    ts[0] = epoch_t0();
    ts[1] = epoch_2026();
    ts[2] = sc_time_add(ts[1], -1.0e9); /* 1994 */
    for (k = 0; k < 3; k++) {
        assert_int_equal(sc_gravity_field_parse_at(&g_a, txt, 40, ts[k], &bad), SC_OK);
        assert_int_equal(sc_gravity_field_eigen6s_at(&g_b, 40, ts[k]), SC_OK);
        assert_int_equal(g_a.nmax, 40);
        assert_true(g_a.gm_m3_s2 == g_b.gm_m3_s2 && g_a.re_m == g_b.re_m);
        assert_true(g_a.time_variable == 1 && g_a.epoch.s == ts[k].s);
        for (n = 0; n <= 40; n++)
            for (m = 0; m <= n; m++)
                diff += g_a.c[n][m] != g_b.c[n][m] || g_a.s[n][m] != g_b.s[n][m];
    }
    assert_int_equal(diff, 0);
    /* truncated: degree 12 of the same */
    assert_int_equal(sc_gravity_field_parse_at(&g_a, txt, 12, ts[2], NULL), SC_OK);
    assert_int_equal(g_a.nmax, 12);
    assert_true(g_a.c[12][7] == g_b.c[12][7] && g_a.c[13][0] == 0.0);
    free(txt);
}

/* ICGEM line syntax: with and without the sigma columns, 'dot', .hhmm,
 * Fortran exponents, and the errors */
static void
test_icgem_lines(void **state)
{
#define HDR "# earth_gravity_constant 4e14 radius 6.4e6\n"
    static const struct {
        const char *text;
        int status, line;
    } cases[] = {
        /* trnd before its gfct; acos for a gfc (static) coefficient */
        {HDR "trnd 2 0 1e-11 0\ngfct 2 0 -1e-3 0 20050101\n", SC_EPARSE, 2},
        {HDR "gfc 2 0 -1e-3 0\nacos 2 0 1e-11 0 1.0\n", SC_EPARSE, 3},
        /* twice the same term */
        {HDR "gfct 2 0 -1e-3 0 20050101\ntrnd 2 0 1 0\ntrnd 2 0 1 0\n", SC_EPARSE, 4},
        {HDR "gfct 2 0 -1e-3 0 20050101\nasin 2 0 1 0 0.5\nasin 2 0 1 0 0.5\n", SC_EPARSE, 4},
        {HDR "gfct 2 0 -1e-3 0 20050101\ngfc 2 0 -1e-3 0\n", SC_EPARSE, 3},
        /* a second reference epoch; bad dates */
        {HDR "gfct 2 0 -1e-3 0 20050101\ngfct 3 0 1e-6 0 20060101\n", SC_EPARSE, 3},
        {HDR "gfct 2 0 -1e-3 0 20051301\n", SC_EPARSE, 2},
        {HDR "gfct 2 0 -1e-3 0 20050132\n", SC_EPARSE, 2},
        {HDR "gfct 2 0 -1e-3 0 2005010\n", SC_EPARSE, 2},
        {HDR "gfct 2 0 -1e-3 0 20050101.12\n", SC_EPARSE, 2},
        {HDR "gfct 2 0 -1e-3 0 20050101.2400\n", SC_EPARSE, 2},
        /* periods: zero, negative, a fifth one */
        {HDR "gfct 2 0 -1e-3 0 20050101\nacos 2 0 1 0 0\n", SC_EPARSE, 3},
        {HDR "gfct 2 0 -1e-3 0 20050101\nacos 2 0 1 0 -1\n", SC_EPARSE, 3},
        {HDR "gfct 2 0 -1e-3 0 20050101\nacos 2 0 1 0 1\nacos 2 0 1 0 2\n"
             "acos 2 0 1 0 3\nacos 2 0 1 0 4\nacos 2 0 1 0 5\n", SC_EPARSE, 7},
        /* field counts: gfct without t0, trnd with a period, 6 numbers */
        {HDR "gfct 2 0 -1e-3 0\n", SC_EPARSE, 2},
        {HDR "gfct 2 0 -1e-3 0 20050101\ntrnd 2 0 1 0 1.0\n", SC_EPARSE, 3},
        {HDR "gfc 2 0 -1e-3 0 1e-9\n", SC_EPARSE, 2},
        {HDR "gfc 2 0 -1e-3 0 1e-9 0 7 8\n", SC_EPARSE, 2},
        /* unknown key, S of a zonal term, m > n, not a number */
        {HDR "gfcx 2 0 -1e-3 0\n", SC_EPARSE, 2},
        {HDR "gfct 2 0 -1e-3 0 20050101\ntrnd 2 0 1e-11 1e-12\n", SC_EPARSE, 3},
        {HDR "gfc 2 3 1 0\n", SC_EPARSE, 2},
        {HDR "gfc 2 1 1 x\n", SC_EPARSE, 2},
    };
    sc_epoch t = epoch_2026();
    int k, bad;
    (void)state;
    for (k = 0; k < (int)(sizeof cases / sizeof cases[0]); k++) {
        bad = -1;
        g_a.nmax = 99; /* sentinel: must stay */
        assert_int_equal(sc_gravity_field_parse_at(&g_a, cases[k].text, 40, t, &bad),
                         cases[k].status);
        if (bad != cases[k].line)
            print_error("case %d: bad line %d, want %d\n", k, bad, cases[k].line);
        assert_int_equal(bad, cases[k].line);
        assert_int_equal(g_a.nmax, 99);
    }
    /* good: no sigma columns, 'dot' for trnd, D exponents, tabs, CRLF; t0
     * at 06:00 TT and the epoch 1.125 Julian years later: the phases are
     * 2 pi 1.125 = pi/4 (mod 2 pi) for the period 1.0 and 2 pi 1.125 / 0.5
     * = pi/2 (mod 2 pi) for the period 0.5, so
     *   C20 = -1e-3 + 2e-11 x 1.125 + 1e-11 cos(pi/4) + 4e-11 sin(pi/2)
     *       = -1e-3 + 2.25e-11 + 7.0710678118654752e-12 + 4e-11 */
    {
        static const char txt[] = HDR "gfct\t2 0 -1.0D-3 0.0 20050101.0600\r\n"
                                      "dot 2 0 2D-11 0\r\n"
                                      "acos 2 0 1e-11 0 1.0\r\n"
                                      "asin 2 0 4e-11 0 0.5\r\n"
                                      "gfc 3 1 1e-7 2e-7 0 0\r\n";
        sc_epoch t0, t1;
        double want = -1e-3 + 2.25e-11 + 7.0710678118654752e-12 + 4e-11;
        assert_true(sc_time_from_iso(NULL, "2005-01-01T05:58:55.816Z", &t0) >= 0);
        t1 = sc_time_add(t0, 1.125 * SC_GRAVITY_YEAR_S);
        assert_int_equal(sc_gravity_field_parse_at(&g_a, txt, 40, t1, NULL), SC_OK);
        assert_int_equal(g_a.nmax, 3);
        assert_true(fabs(g_a.c[2][0] - want) <= TOL(want));
        assert_true(g_a.c[3][1] == 1e-7 && g_a.s[3][1] == 2e-7);
        /* static: gfct only */
        assert_int_equal(sc_gravity_field_parse(&g_a, txt, 40, NULL), SC_OK);
        assert_true(g_a.c[2][0] == -1e-3 && g_a.time_variable == 0);
        /* a time-variable line above nmax is still checked, then skipped */
        assert_int_equal(sc_gravity_field_parse_at(&g_a, txt, 2, t1, NULL), SC_OK);
        assert_true(g_a.nmax == 2 && g_a.c[3][1] == 0.0);
    }
    /* an old "n m C S" file evaluated at an epoch: nothing varies */
    assert_int_equal(sc_gravity_field_parse_at(&g_a, HDR "2 0 -1e-3 0\n", 40, t, NULL), SC_OK);
    assert_true(g_a.c[2][0] == -1e-3 && g_a.time_variable == 1);
    /* a non-finite epoch */
    t.f = NAN;
    assert_int_equal(sc_gravity_field_parse_at(&g_a, HDR, 40, t, NULL), SC_EINVAL);
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_a, 20, t), SC_EINVAL);
    t.f = 0.0;
    assert_int_equal(sc_gravity_field_eigen6s_at(NULL, 20, t), SC_EINVAL);
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_a, 41, t), SC_EINVAL);
#undef HDR
}

/* the tools' force set-up evaluates the field at the frame's T0 */
static void
test_models_use_t0(void **state)
{
    sc_iframe fr;
    sc_force_model fm;
    sc_epoch t = epoch_2026();
    (void)state;
    assert_true(sc_iframe_init(&fr, NULL, t, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -600.0, 600.0) >= 0);
    assert_true(models_force_setup(MODELS_FIELD20, 0, &fr, &g_b, &fm, -600.0, 600.0) >= 0);
    assert_int_equal(sc_gravity_field_eigen6s_at(&g_a, 20, t), SC_OK);
    assert_true(fm.field == &g_b && g_b.time_variable == 1);
    assert_true(g_b.epoch.s == t.s && g_b.epoch.f == t.f);
    assert_true(g_b.c[2][0] == g_a.c[2][0] && g_b.s[2][1] == g_a.s[2][1]);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_at_t0),
        cmocka_unit_test(test_at_2026),
        cmocka_unit_test(test_drift_21_years),
        cmocka_unit_test(test_parse_equals_embedded),
        cmocka_unit_test(test_icgem_lines),
        cmocka_unit_test(test_models_use_t0),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
