/*
 * test_force.c - the force model: gravity field (parse, embedded copy,
 * potential, acceleration, gradient), zonal model, drag, Sun and Moon.
 *
 * Independent answers used: an evaluation of the potential in spherical
 * coordinates with GSL's Legendre functions; central finite differences of
 * the potential (for the acceleration) and of the acceleration (for the
 * gradient); the textbook J2 formula at a hand-worked point; drag at the
 * equator and the pole where the height is |r| - a or |r| - b; ERFA
 * ephemerides called directly; published distance ranges of Sun and Moon;
 * the first-order tidal formula.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>
#include <gsl/gsl_sf_legendre.h>

#include "selfcal/selfcal.h"
#include "testutil.h"

#define GRAVITY_TXT "../data/gravity/eigen-6s-static-40.txt"

/* one shared field: 27 kB each, keep them off the stack */
static sc_gravity_field g40, gtmp;

/* test points: geocentric latitude (deg), longitude (deg), altitude above
 * 6378137 m (km); equator, both poles exactly, near-pole, mid latitudes,
 * 300..2000 km */
static const double pts[][3] = {
    {0.0, 0.0, 300.0},     {0.0, 123.0, 2000.0}, {90.0, 0.0, 800.0},
    {-90.0, 0.0, 1500.0},  {89.9999, 40.0, 500.0}, {45.0, -60.0, 500.0},
    {-37.0, 200.0, 1200.0}, {60.0, 10.0, 700.0},  {-71.0, -140.0, 350.0}};
#define NPTS ((int)(sizeof pts / sizeof pts[0]))

static void
point(int k, double r[3])
{
    double lat = pts[k][0] * SC_DEG_RAD, lon = pts[k][1] * SC_DEG_RAD;
    double rr = SC_WGS84_A_M + 1e3 * pts[k][2];
    if (fabs(pts[k][0]) == 90.0) {
        /* exactly on the axis: x = y = 0, the pole of the recursion */
        r[0] = r[1] = 0.0;
        r[2] = pts[k][0] > 0 ? rr : -rr;
        return;
    }
    r[0] = rr * cos(lat) * cos(lon);
    r[1] = rr * cos(lat) * sin(lon);
    r[2] = rr * sin(lat);
}

static double
norm3(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static int
setup_field(void **state)
{
    (void)state;
    return sc_gravity_field_eigen6s(&g40, 40) == SC_OK ? 0 : -1;
}

/* a copy of the field without its two largest terms (C00, C20), so that
 * the tests below see the small terms at a relative precision */
static void
small_terms(sc_gravity_field *g)
{
    *g = g40;
    g->c[0][0] = 0.0;
    g->c[2][0] = 0.0;
}

#ifdef FORCE_TEST_STANDIN_FRAMES
/* local stand-in for lib/frames.c while it is being written (compile with
 * -DFORCE_TEST_STANDIN_FRAMES): rotation at the ERA rate about an axis
 * tilted by 1e-3 rad, an arbitrary fixed C(T0) */
static void
rot3(double th, double m[3][3])
{
    memset(m, 0, 9 * sizeof(double));
    m[0][0] = m[1][1] = cos(th);
    m[0][1] = sin(th);
    m[1][0] = -sin(th);
    m[2][2] = 1.0;
}

int
sc_iframe_init(sc_iframe *f, const sc_leap_table *lt, sc_epoch t0, double dut1_s,
               double xp_rad, double yp_rad, sc_iframe_model model, double t_begin_s,
               double t_end_s)
{
    (void)lt, (void)dut1_s, (void)xp_rad, (void)yp_rad, (void)t_begin_s, (void)t_end_s;
    memset(f, 0, sizeof *f);
    f->t0 = t0;
    f->model = model;
    eraIr(f->c0);
    eraRx(0.4, f->c0);
    eraRz(1.1, f->c0);
    return SC_OK;
}

int
sc_iframe_to_itrs(const sc_iframe *f, double t_s, double m[3][3], double mdot[3][3])
{
    double r[3][3], d[3][3], x[3][3], th = SC_ERA_RATE_RAD_S * t_s;
    (void)f;
    rot3(th, r);
    eraIr(x);
    eraRx(1e-3, x);
    eraRxr(x, r, m);
    if (mdot) {
        memset(d, 0, sizeof d);
        d[0][0] = d[1][1] = -sin(th) * SC_ERA_RATE_RAD_S;
        d[0][1] = cos(th) * SC_ERA_RATE_RAD_S;
        d[1][0] = -cos(th) * SC_ERA_RATE_RAD_S;
        eraRxr(x, d, mdot);
    }
    return isfinite(t_s) ? SC_OK : SC_EINVAL;
}

void
sc_iframe_gcrs_matrix(const sc_iframe *f, double c0[3][3])
{
    memcpy(c0, f->c0, sizeof f->c0);
}
#endif

/* ------------------------------------------------------------------------ */
/* parse and embedded copy */

static void
test_embedded_equals_parsed(void **state)
{
    char *txt = tu_read_file(GRAVITY_TXT);
    int bad = -1, n, m, diff = 0;
    (void)state;
    assert_non_null(txt);
    assert_int_equal(sc_gravity_field_parse(&gtmp, txt, 40, &bad), SC_OK);
    free(txt);
    assert_int_equal(gtmp.nmax, 40);
    /* the header line says "earth_gravity_constant 3.986004415e14 ...
     * radius 6378136.46 m" */
    assert_true(gtmp.gm_m3_s2 == 3.986004415e14);
    assert_true(gtmp.re_m == 6378136.46);
    /* bit-identical: both read the same decimal strings */
    assert_true(g40.gm_m3_s2 == gtmp.gm_m3_s2 && g40.re_m == gtmp.re_m);
    for (n = 0; n <= 40; n++)
        for (m = 0; m <= n; m++)
            diff += g40.c[n][m] != gtmp.c[n][m] || g40.s[n][m] != gtmp.s[n][m];
    assert_int_equal(diff, 0);
    /* spot values read from the text (line "2 0 -4.84165299820000e-04 ...",
     * "40 40 -1.77701427571000e-09 6.03090675178000e-10") */
    assert_true(g40.c[2][0] == -4.84165299820000e-04);
    assert_true(g40.c[40][40] == -1.77701427571000e-09);
    assert_true(g40.s[40][40] == 6.03090675178000e-10);
    /* truncation keeps the low degrees and drops the rest */
    assert_int_equal(sc_gravity_field_eigen6s(&gtmp, 12), SC_OK);
    assert_int_equal(gtmp.nmax, 12);
    assert_true(gtmp.c[12][7] == g40.c[12][7] && gtmp.c[13][0] == 0.0);
}

static void
test_parse_errors(void **state)
{
    static const struct {
        const char *text;
        int status, line;
    } cases[] = {
        {"# earth_gravity_constant 4e14 radius 6.4e6\n2 0 1e-3 0\n2 1 x 0\n", SC_EPARSE, 3},
        {"# earth_gravity_constant 4e14 radius 6.4e6\n\n\n3 4 1e-6 0\n", SC_EPARSE, 4},
        {"# earth_gravity_constant 4e14 radius 6.4e6\n2 0 1e-3\n", SC_EPARSE, 2},
        {"# earth_gravity_constant 4e14 radius 6.4e6\n2 0 1e-3 0 7\n", SC_EPARSE, 2},
        {"# earth_gravity_constant 4e14 radius 6.4e6\n2 2 1 2\n2 2 1 2\n", SC_EPARSE, 3},
        {"# earth_gravity_constant 4e14 radius 6.4e6\n2 2 nan 0\n", SC_EPARSE, 2},
        {"# earth_gravity_constant 4e14 radius 6.4e6\n2 0 1e-3 5e-7\n", SC_EPARSE, 2},
        {"# earth_gravity_constant 4e14 radius 6.4e6\r\n-2 0 1 0\r\n", SC_EPARSE, 2},
        {"# radius 6.4e6\n2 0 1e-3 0\n", SC_EPARSE, 0},
        {"# earth_gravity_constant 4e14\n2 0 1e-3 0\n", SC_EPARSE, 0},
    };
    int k, bad;
    (void)state;
    for (k = 0; k < (int)(sizeof cases / sizeof cases[0]); k++) {
        bad = -1;
        gtmp.nmax = 99; /* sentinel: must stay */
        assert_int_equal(sc_gravity_field_parse(&gtmp, cases[k].text, 40, &bad), cases[k].status);
        assert_int_equal(bad, cases[k].line);
        assert_int_equal(gtmp.nmax, 99);
    }
    /* the same text parses when fixed; CRLF, Fortran D exponents, tabs */
    assert_int_equal(sc_gravity_field_parse(&gtmp, "# earth_gravity_constant 4e14 radius 6.4e6\r\n"
                                                   "2\t0  -1.5D-3 0\r\n", 40, NULL), SC_OK);
    assert_int_equal(gtmp.nmax, 2);
    assert_true(gtmp.c[2][0] == -1.5e-3 && gtmp.c[0][0] == 1.0);
    assert_true(gtmp.gm_m3_s2 == 4e14 && gtmp.re_m == 6.4e6);
    /* nmax out of range, NULL text */
    assert_int_equal(sc_gravity_field_parse(&gtmp, "", 41, NULL), SC_EINVAL);
    assert_int_equal(sc_gravity_field_parse(&gtmp, NULL, 4, NULL), SC_EINVAL);
    assert_int_equal(sc_gravity_field_eigen6s(&gtmp, 41), SC_EINVAL);
    assert_int_equal(sc_gravity_field_eigen6s(&gtmp, -1), SC_EINVAL);
}

/* ------------------------------------------------------------------------ */
/* potential, acceleration, gradient of the field */

/* U from spherical coordinates and GSL's Schmidt functions: P_nm (fully
 * normalised, no Condon-Shortley phase) = sqrt(2n+1) S_nm */
static double
potential_gsl(const sc_gravity_field *g, int nmax, const double r[3])
{
    double res[1000], rr = norm3(r), x = r[2] / rr, lon = atan2(r[1], r[0]);
    double sum = 0.0;
    int n, m;
    assert_true(gsl_sf_legendre_array_n((size_t)nmax) <= 1000);
    assert_int_equal(gsl_sf_legendre_array(GSL_SF_LEGENDRE_SCHMIDT, (size_t)nmax, x, res), 0);
    for (n = nmax; n >= 0; n--)
        for (m = n; m >= 0; m--) {
            double p = sqrt(2.0 * n + 1.0) * res[gsl_sf_legendre_array_index((size_t)n, (size_t)m)];
            sum += pow(g->re_m / rr, n) * p * (g->c[n][m] * cos(m * lon) + g->s[n][m] * sin(m * lon));
        }
    return g->gm_m3_s2 / rr * sum;
}

static void
test_potential_vs_gsl(void **state)
{
    double r[3], u, ug;
    int k;
    (void)state;
    small_terms(&gtmp);
    for (k = 0; k < NPTS; k++) {
        point(k, r);
        /* full field: relative 1e-14 (double rounding of ~900 terms) */
        assert_int_equal(sc_gravity_field_potential(&g40, 40, 40, r, &u), SC_OK);
        tu_close_rel(u, potential_gsl(&g40, 40, r), 1e-14, 0.0, "U 40x40 vs GSL");
        /* without C00 and C20 (|U| ~ 100 m^2/s^2, the high-degree terms
         * ~1e-2 of it): relative 1e-11 covers GSL's own recursion error
         * (~1e-13 at degree 40) and catches a wrong normalisation of any
         * term larger than ~1e-9 of the whole */
        assert_int_equal(sc_gravity_field_potential(&gtmp, 40, 40, r, &u), SC_OK);
        ug = potential_gsl(&gtmp, 40, r);
        /* GSL takes only x = sin(lat) and forms cos(lat) = sqrt(1 - x^2),
         * which near the pole loses eps / (1 - x^2) relative (3e-5 at
         * 89.9999 deg): the reference is not good enough there (the
         * recursion is, see the finite-difference tests) */
        if (fabs(pts[k][0]) > 89.0 && fabs(pts[k][0]) < 90.0)
            continue;
        tu_close_rel(u, ug, 1e-11, 0.0, "U small terms vs GSL");
    }
}

/* central differences of U, step h (m) */
static void
grad_fd(const sc_gravity_field *g, int n, const double r[3], double h, double a[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        double rp[3], rm[3], up, um;
        memcpy(rp, r, sizeof rp);
        memcpy(rm, r, sizeof rm);
        rp[i] += h;
        rm[i] -= h;
        assert_int_equal(sc_gravity_field_potential(g, n, n, rp, &up), SC_OK);
        assert_int_equal(sc_gravity_field_potential(g, n, n, rm, &um), SC_OK);
        a[i] = (up - um) / (2.0 * h);
    }
}

static void
test_accel_vs_potential(void **state)
{
    static const int deg[2] = {20, 40};
    double r[3], a[3], afd[3];
    int k, d, i;
    (void)state;
    small_terms(&gtmp);
    for (d = 0; d < 2; d++)
        for (k = 0; k < NPTS; k++) {
            point(k, r);
            /* full field, h = 1 m: the difference of two U ~ 6e7 m^2/s^2
             * carries ~eps U / h ~ 7e-9 m/s^2 of rounding (truncation
             * h^2 U'''/6 ~ 2e-13): tolerance 3e-8 m/s^2 (a ~ 8 m/s^2) */
            assert_int_equal(sc_gravity_field_accel(&g40, deg[d], deg[d], r, a, NULL), SC_OK);
            grad_fd(&g40, deg[d], r, 1.0, afd);
            for (i = 0; i < 3; i++)
                tu_close(a[i], afd[i], 3e-8, "a vs dU/dr, full field");
            /* small terms only (|U| < 350 m^2/s^2, a ~ 1e-4 m/s^2), h = 4 m:
             * U itself carries ~20 eps |U| of rounding (sum of ~900
             * recursed terms), so the difference ~20 eps |U| / h < 2e-13;
             * truncation h^2/6 |a| (n/r)^2 < 3e-14 for n <= 40.  Tolerance
             * 2e-13 m/s^2, ~1e-9 of the acceleration tested */
            assert_int_equal(sc_gravity_field_accel(&gtmp, deg[d], deg[d], r, a, NULL), SC_OK);
            grad_fd(&gtmp, deg[d], r, 4.0, afd);
            for (i = 0; i < 3; i++)
                tu_close(a[i], afd[i], 2e-13, "a vs dU/dr, small terms");
        }
}

static void
jac_fd(const sc_gravity_field *g, int n, const double r[3], double h, double j[3][3])
{
    int i, c;
    for (c = 0; c < 3; c++) {
        double rp[3], rm[3], ap[3], am[3];
        memcpy(rp, r, sizeof rp);
        memcpy(rm, r, sizeof rm);
        rp[c] += h;
        rm[c] -= h;
        assert_int_equal(sc_gravity_field_accel(g, n, n, rp, ap, NULL), SC_OK);
        assert_int_equal(sc_gravity_field_accel(g, n, n, rm, am, NULL), SC_OK);
        for (i = 0; i < 3; i++)
            j[i][c] = (ap[i] - am[i]) / (2.0 * h);
    }
}

static void
test_gradient_vs_accel(void **state)
{
    static const int deg[2] = {20, 40};
    double r[3], a[3], a2[3], gr[3][3], gfd[3][3];
    int k, d, i, c;
    (void)state;
    small_terms(&gtmp);
    for (d = 0; d < 2; d++)
        for (k = 0; k < NPTS; k++) {
            point(k, r);
            assert_int_equal(sc_gravity_field_accel(&g40, deg[d], deg[d], r, a, gr), SC_OK);
            /* the acceleration must not depend on whether the gradient
             * is asked for (same recursion, one degree more) */
            assert_int_equal(sc_gravity_field_accel(&g40, deg[d], deg[d], r, a2, NULL), SC_OK);
            for (i = 0; i < 3; i++)
                tu_close_rel(a[i], a2[i], 1e-15, 1e-12, "a with/without gradient");
            /* full field, h = 5 m: rounding eps |a| / h ~ 2e-16, truncation
             * h^2 a'''/6 ~ 3e-18; entries ~ 1e-6 1/s^2: tolerance 1e-15 */
            jac_fd(&g40, deg[d], r, 5.0, gfd);
            for (i = 0; i < 3; i++)
                for (c = 0; c < 3; c++)
                    tu_close(gr[i][c], gfd[i][c], 1e-15, "da/dr vs FD, full field");
            /* small terms (entries ~1e-11 1/s^2), h = 5 m: rounding
             * eps 5e-5 / 5 ~ 1e-21; tolerance 1e-19 (1e-8 of the entries) */
            assert_int_equal(sc_gravity_field_accel(&gtmp, deg[d], deg[d], r, a, gr), SC_OK);
            jac_fd(&gtmp, deg[d], r, 5.0, gfd);
            for (i = 0; i < 3; i++)
                for (c = 0; c < 3; c++)
                    tu_close(gr[i][c], gfd[i][c], 1e-19, "da/dr vs FD, small terms");
            /* symmetric and trace-free (Laplace) to rounding */
            tu_close(gr[0][1], gr[1][0], 1e-30, "symmetry");
            tu_close(gr[0][0] + gr[1][1] + gr[2][2], 0.0, 1e-24, "trace");
        }
}

/* ------------------------------------------------------------------------ */
/* zonal model */

static void
test_zonal_equals_field(void **state)
{
    sc_force_model fm;
    double r[3], a[3], af[3], gz[3][3], gf[3][3], gmax;
    int k, i, c;
    (void)state;
    sc_force_defaults(&fm);
    sc_force_zonal_from_field(&fm, &g40, 6);
    assert_int_equal(fm.kind, SC_GRAV_ZONAL);
    assert_int_equal(fm.zonal_nmax, 6);
    assert_true(fm.gm_m3_s2 == g40.gm_m3_s2 && fm.re_m == g40.re_m);
    /* frame NULL: the inertial frame is taken as Earth-fixed (z = axis),
     * so r is an ITRS point here */
    assert_int_equal(sc_force_init(&fm, 0.0, 0.0), SC_OK);
    for (k = 0; k < NPTS; k++) {
        point(k, r);
        assert_int_equal(sc_force_accel(&fm, 0.0, r, NULL, a, gz, NULL), SC_OK);
        assert_int_equal(sc_gravity_field_accel(&g40, 6, 0, r, af, gf), SC_OK);
        /* two different evaluations (closed-form Legendre polynomials vs
         * the recursion): relative 1e-14 of |a|, and of the largest
         * gradient entry */
        for (i = 0; i < 3; i++)
            tu_close(a[i], af[i], 1e-14 * norm3(af), "zonal vs field mmax=0: a");
        gmax = 0.0;
        for (i = 0; i < 3; i++)
            for (c = 0; c < 3; c++)
                gmax = fmax(gmax, fabs(gf[i][c]));
        for (i = 0; i < 3; i++)
            for (c = 0; c < 3; c++)
                tu_close(gz[i][c], gf[i][c], 1e-14 * gmax, "zonal vs field mmax=0: G");
    }
}

static void
test_j2_textbook(void **state)
{
    sc_force_model fm, pm;
    /* hand-worked point r = (5000, 3000, 4000) km: |r|^2 = 5e13 m^2,
     * (z/r)^2 = 16/50 = 0.32, so 1 - 5 (z/r)^2 = -0.6, 3 - 5 (z/r)^2 = 1.4.
     * a_J2 = -(3/2) J2 GM R^2 / r^5 (x (1 - 5 z^2/r^2), y (...), z (3 - ...))
     * (Vallado 2013 eq. 8-23 / Montenbruck & Gill 2000 eq. 3.31) */
    const double r[3] = {5.0e6, 3.0e6, 4.0e6};
    double a[3], ap[3], gp[3][3], want[3], k, rr = sqrt(5e13);
    int i, j;
    (void)state;
    sc_force_defaults(&fm);
    fm.kind = SC_GRAV_ZONAL;
    fm.zonal_nmax = 2;
    assert_int_equal(sc_force_init(&fm, 0.0, 0.0), SC_OK);
    sc_force_defaults(&pm);
    assert_int_equal(sc_force_init(&pm, 0.0, 0.0), SC_OK);
    assert_int_equal(sc_force_accel(&fm, 0.0, r, NULL, a, NULL, NULL), SC_OK);
    assert_int_equal(sc_force_accel(&pm, 0.0, r, NULL, ap, gp, NULL), SC_OK);
    k = -1.5 * fm.j[2] * fm.gm_m3_s2 * fm.re_m * fm.re_m / pow(rr, 5.0);
    want[0] = k * r[0] * -0.6;
    want[1] = k * r[1] * -0.6;
    want[2] = k * r[2] * 1.4;
    /* a - a_central cancels the 8 m/s^2 central term: rounding ~2 ulp of
     * 8 = 2e-15; tolerance 1e-14 m/s^2 (the J2 term is ~1e-2) */
    for (i = 0; i < 3; i++)
        tu_close(a[i] - ap[i], want[i], 1e-14, "J2 textbook");
    /* central term: |a| = GM / r^2, along -r; gradient GM (3 rr' - r^2 I)/r^5 */
    tu_close_rel(norm3(ap), SC_WGS84_GM_M3_S2 / 5e13, 1e-15, 0.0, "|a| = GM/r^2");
    for (i = 0; i < 3; i++) {
        tu_close_rel(ap[i], -SC_WGS84_GM_M3_S2 / 5e13 * r[i] / rr, 1e-15, 1e-3, "a along -r");
        for (j = 0; j < 3; j++)
            tu_close(gp[i][j], SC_WGS84_GM_M3_S2 * (3.0 * r[i] * r[j] - (i == j) * 5e13)
                     / pow(rr, 5.0), 1e-21, "point-mass gradient");
    }
    /* the default J2 is EGM2008's (NGA.STND.0036 Table 5.1):
     * -sqrt(5) * -0.484165143790815e-03 */
    tu_close_rel(fm.j[2], sqrt(5.0) * 0.484165143790815e-03, 1e-15, 0.0, "default J2");
}

/* ------------------------------------------------------------------------ */

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_embedded_equals_parsed),
        cmocka_unit_test(test_parse_errors),
        cmocka_unit_test(test_potential_vs_gsl),
        cmocka_unit_test(test_accel_vs_potential),
        cmocka_unit_test(test_gradient_vs_accel),
        cmocka_unit_test(test_zonal_equals_field),
        cmocka_unit_test(test_j2_textbook),
    };
    return cmocka_run_group_tests(tests, setup_field, NULL);
}
