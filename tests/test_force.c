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

#define GRAVITY_TXT "../data/gravity/eigen-6s-40.txt"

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

/* the largest |got - want| / tol seen in the current test, printed at its
 * end so that the margins are on record */
static double worst;

static void
chk(double got, double want, double tol, const char *what)
{
    double d = fabs(got - want), q = d == 0.0 ? 0.0 : d / tol;
    if (q > worst || isnan(q))
        worst = q;
    tu_close(got, want, tol, what);
}

static void
chk_rel(double got, double want, double rel, double floor, const char *what)
{
    double s = fabs(want) > floor ? fabs(want) : floor;
    chk(got, want, rel * s, what);
}

static int
reset_worst(void **state)
{
    (void)state;
    worst = 0.0;
    return 0;
}

static int
print_worst(void **state)
{
    (void)state;
    print_message("    worst |got - want| / tol = %.3g\n", worst);
    return 0;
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
    /* static (the gfct values): spot values read from the text (lines
     * "gfct 2 0 -4.84165299820e-04 ...", "gfct 40 40 -1.77701427571e-09
     * 6.03090675178e-10 ..."); the time-variable evaluation is tested in
     * tests/test_gravity_tv.c */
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
        chk_rel(u, potential_gsl(&g40, 40, r), 1e-14, 0.0, "U 40x40 vs GSL");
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
        chk_rel(u, ug, 1e-11, 0.0, "U small terms vs GSL");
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
                chk(a[i], afd[i], 3e-8, "a vs dU/dr, full field");
            /* small terms only (|U| < 350 m^2/s^2, a ~ 1e-4 m/s^2), h = 4 m:
             * U itself carries ~20 eps |U| of rounding (sum of ~900
             * recursed terms), so the difference ~20 eps |U| / h < 2e-13;
             * truncation h^2/6 |a| (n/r)^2 < 3e-14 for n <= 40.  Tolerance
             * 2e-13 m/s^2, ~1e-9 of the acceleration tested */
            assert_int_equal(sc_gravity_field_accel(&gtmp, deg[d], deg[d], r, a, NULL), SC_OK);
            grad_fd(&gtmp, deg[d], r, 4.0, afd);
            for (i = 0; i < 3; i++)
                chk(a[i], afd[i], 2e-13, "a vs dU/dr, small terms");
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
                chk_rel(a[i], a2[i], 1e-15, 1e-12, "a with/without gradient");
            /* full field, h = 5 m: rounding eps |a| / h ~ 2e-16, truncation
             * h^2 a'''/6 ~ 3e-18; entries ~ 1e-6 1/s^2: tolerance 1e-15 */
            jac_fd(&g40, deg[d], r, 5.0, gfd);
            for (i = 0; i < 3; i++)
                for (c = 0; c < 3; c++)
                    chk(gr[i][c], gfd[i][c], 1e-15, "da/dr vs FD, full field");
            /* small terms (entries up to ~1e-10 1/s^2), h = 5 m: a carries
             * ~20 eps |a| < 7e-19 m/s^2 of rounding (|a| < 3e-4), i.e.
             * < 1.4e-19 in the difference; truncation ~1e-20 (scaled from
             * h = 20 m, where it dominates at 1.8e-19).  Tolerance 3e-19,
             * ~3e-9 of the largest entries */
            assert_int_equal(sc_gravity_field_accel(&gtmp, deg[d], deg[d], r, a, gr), SC_OK);
            jac_fd(&gtmp, deg[d], r, 5.0, gfd);
            for (i = 0; i < 3; i++)
                for (c = 0; c < 3; c++)
                    chk(gr[i][c], gfd[i][c], 3e-19, "da/dr vs FD, small terms");
            /* symmetric, and trace-free (Laplace) to rounding: 1e-24 is
             * 1e-14 of the small-terms entries (~1e-10 1/s^2) */
            chk(gr[0][1], gr[1][0], 1e-30, "symmetry");
            chk(gr[0][0] + gr[1][1] + gr[2][2], 0.0, 1e-24, "trace");
        }
}

/*
 * The truncated gradient (sc_gravity_field_accel_grad): the acceleration
 * is the full field's, bit for bit (the same sum in the same order), and
 * the gradient is the field truncated to grad_nmax's gradient (the same
 * terms, summed from another degree: to 1e-15 relative); grad_nmax at or
 * above nmax, or negative, is sc_gravity_field_accel.
 */
static void
test_truncated_gradient(void **state)
{
    double r[3], a[3], a40[3], g[3][3], g12[3][3], gf[3][3], at[3];
    int k, i, c;
    (void)state;
    for (k = 0; k < NPTS; k++) {
        point(k, r);
        assert_int_equal(sc_gravity_field_accel_grad(&g40, 40, 40, 12, r, a, g), SC_OK);
        assert_int_equal(sc_gravity_field_accel(&g40, 40, 40, r, a40, gf), SC_OK);
        assert_int_equal(sc_gravity_field_accel(&g40, 12, 12, r, at, g12), SC_OK);
        for (i = 0; i < 3; i++) {
            assert_true(a[i] == a40[i]);
            for (c = 0; c < 3; c++)
                chk(g[i][c], g12[i][c], 1e-15 * fabs(g12[0][0]) + 1e-22, "gradient 12 of 40");
        }
        /* what it leaves out: the gradient's degrees 13-40, ~1e-3..1e-4 of
         * J2's part at LEO heights */
        assert_true(fabs(g[0][0] - gf[0][0]) > 0.0);
        assert_int_equal(sc_gravity_field_accel_grad(&g40, 40, 40, 40, r, a, g), SC_OK);
        for (i = 0; i < 3; i++)
            for (c = 0; c < 3; c++)
                assert_true(g[i][c] == gf[i][c]);
        assert_int_equal(sc_gravity_field_accel_grad(&g40, 40, 40, -1, r, a, g), SC_OK);
        assert_true(g[1][2] == gf[1][2]);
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
            chk(a[i], af[i], 1e-14 * norm3(af), "zonal vs field mmax=0: a");
        gmax = 0.0;
        for (i = 0; i < 3; i++)
            for (c = 0; c < 3; c++)
                gmax = fmax(gmax, fabs(gf[i][c]));
        for (i = 0; i < 3; i++)
            for (c = 0; c < 3; c++)
                chk(gz[i][c], gf[i][c], 1e-14 * gmax, "zonal vs field mmax=0: G");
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
        chk(a[i] - ap[i], want[i], 1e-14, "J2 textbook");
    /* central term: |a| = GM / r^2, along -r; gradient GM (3 rr' - r^2 I)/r^5 */
    chk_rel(norm3(ap), SC_WGS84_GM_M3_S2 / 5e13, 1e-15, 0.0, "|a| = GM/r^2");
    for (i = 0; i < 3; i++) {
        chk_rel(ap[i], -SC_WGS84_GM_M3_S2 / 5e13 * r[i] / rr, 1e-15, 1e-3, "a along -r");
        for (j = 0; j < 3; j++)
            chk(gp[i][j], SC_WGS84_GM_M3_S2 * (3.0 * r[i] * r[j] - (i == j) * 5e13)
                     / pow(rr, 5.0), 1e-21, "point-mass gradient");
    }
    /* the default J2 is EGM2008's (NGA.STND.0036 Table 5.1):
     * -sqrt(5) * -0.484165143790815e-03 */
    chk_rel(fm.j[2], sqrt(5.0) * 0.484165143790815e-03, 1e-15, 0.0, "default J2");
}

/* ------------------------------------------------------------------------ */
/* drag */

#define B_M2_KG 0.02

/* a drag-only model: the central GM is set to 1 m^3/s^2 so that gravity
 * (~2e-14 m/s^2) does not mask the ~1e-6 m/s^2 of drag in the differences */
static void
drag_model(sc_force_model *fm, const sc_iframe *fr)
{
    sc_force_defaults(fm);
    fm->gm_m3_s2 = 1.0;
    fm->drag = 1;
    fm->drag_b_m2_kg = B_M2_KG;
    fm->frame = fr;
    assert_int_equal(sc_force_init(fm, -1e4, 1e4), SC_OK);
}

/* drag part of sc_force_accel: total minus the (1 m^3/s^2) central term */
static void
drag_only(const sc_force_model *fm, double t, const double r[3], const double v[3],
          double a[3], double dadr[3][3], double dadv[3][3])
{
    double rr = norm3(r);
    int i;
    assert_int_equal(sc_force_accel(fm, t, r, v, a, dadr, dadv), SC_OK);
    for (i = 0; i < 3; i++)
        a[i] += fm->gm_m3_s2 * r[i] / (rr * rr * rr);
}

/* check a = -1/2 rho B |w| w: direction and magnitude */
static void
check_drag(const double a[3], const double w[3], double rho, const char *what)
{
    double ww = norm3(w), want = 0.5 * rho * B_M2_KG * ww * ww, cosang;
    /* rho from an exact height: relative 1e-12 (eraGc2gd's height is good
     * to ~1e-9 m, exp(1e-9/H) - 1 ~ 2e-14) */
    chk_rel(norm3(a), want, 1e-12, 0.0, what);
    cosang = -(a[0] * w[0] + a[1] * w[1] + a[2] * w[2]) / (norm3(a) * ww);
    /* antiparallel to w to rounding (1 - cos ~ angle^2 / 2) */
    chk(cosang, 1.0, 1e-14, "drag opposite to v_rel");
}

static void
test_drag_closed_form(void **state)
{
    sc_force_model fm;
    double r[3], v[3], w[3], a[3], rho, b = SC_WGS84_A_M * (1.0 - SC_WGS84_F);
    (void)state;
    drag_model(&fm, NULL);
    /* equator, longitude 0, h = |r| - a = 400 km = h0: rho = rho0; without
     * a frame the atmosphere turns at omega_WGS84 about the inertial z:
     * v_rel = v - omega z x r = (vx, vy - omega x, vz) */
    r[0] = SC_WGS84_A_M + 400e3;
    r[1] = r[2] = 0.0;
    v[0] = 10.0;
    v[1] = 7670.0;
    v[2] = 20.0;
    w[0] = v[0];
    w[1] = v[1] - SC_WGS84_OMEGA_RAD_S * r[0];
    w[2] = v[2];
    drag_only(&fm, 0.0, r, v, a, NULL, NULL);
    check_drag(a, w, fm.drag_rho0_kg_m3, "drag at the equator");
    /* north pole, h = |r| - b = 350 km; omega x r = 0 there */
    r[0] = r[1] = 0.0;
    r[2] = b + 350e3;
    v[0] = 7700.0;
    v[1] = -30.0;
    v[2] = 0.0;
    rho = fm.drag_rho0_kg_m3 * exp(50e3 / fm.drag_scale_h_m);
    drag_only(&fm, 0.0, r, v, a, NULL, NULL);
    check_drag(a, v, rho, "drag at the pole");
}

/* central differences of the drag-only acceleration in r (step hr) and v
 * (step hv) against dadr, dadv */
static void
check_drag_partials(const sc_force_model *fm, double t, const double r[3], const double v[3])
{
    double a[3], ga[3][3], gv[3][3], gv2[3][3], ap[3], am[3], nr = 0.0, nv = 0.0;
    int i, c;
    drag_only(fm, t, r, v, a, ga, gv);
    drag_only(fm, t, r, v, a, NULL, gv2);
    for (i = 0; i < 3; i++)
        for (c = 0; c < 3; c++) {
            /* dadv does not depend on whether dadr is wanted */
            chk(gv2[i][c], gv[i][c], 0.0, "dadv alone");
            nr = fmax(nr, fabs(ga[i][c]));
            nv = fmax(nv, fabs(gv[i][c]));
        }
    for (c = 0; c < 3; c++) {
        double rp[3], rm[3], vp[3], vm[3];
        memcpy(rp, r, sizeof rp);
        memcpy(rm, r, sizeof rm);
        memcpy(vp, v, sizeof vp);
        memcpy(vm, v, sizeof vm);
        rp[c] += 10.0;
        rm[c] -= 10.0;
        vp[c] += 0.1;
        vm[c] -= 0.1;
        drag_only(fm, t, rp, v, ap, NULL, NULL);
        drag_only(fm, t, rm, v, am, NULL, NULL);
        /* h = 10 m: truncation (h/H)^2/6 ~ 5e-9 relative; tolerance 1e-7 of
         * the largest entry (~4e-11 1/s^2) */
        for (i = 0; i < 3; i++)
            chk(ga[i][c], (ap[i] - am[i]) / 20.0, 1e-7 * nr, "drag da/dr vs FD");
        drag_only(fm, t, r, vp, ap, NULL, NULL);
        drag_only(fm, t, r, vm, am, NULL, NULL);
        /* h = 0.1 m/s on |w| ~ 7 km/s: truncation (h/|w|)^2 ~ 2e-10 */
        for (i = 0; i < 3; i++)
            chk(gv[i][c], (ap[i] - am[i]) / 0.2, 1e-8 * nv, "drag da/dv vs FD");
    }
}

static void
test_drag_partials(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    sc_epoch t0;
    const double r[3] = {3.9e6, -2.1e6, 5.0e6}, v[3] = {-4200.0, 2100.0, 5600.0};
    (void)state;
    /* without a frame, then with the ERFA frame at a time away from T0 */
    drag_model(&fm, NULL);
    check_drag_partials(&fm, 0.0, r, v);
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0.1, 1e-6, 2e-6, SC_IFRAME_ERFA, -1e4, 1e4) >= 0);
    drag_model(&fm, &fr);
    check_drag_partials(&fm, 1234.5, r, v);
}

static void
test_drag_with_frame(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    sc_epoch t0;
    double m[3][3], md[3][3], r[3], v[3], re[3], ve[3], w[3], a[3], lat, lon, h, t = 800.0;
    int i;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0.1, 1e-6, 2e-6, SC_IFRAME_ERFA, -1e4, 1e4) >= 0);
    drag_model(&fm, &fr);
    assert_int_equal(sc_iframe_to_itrs(&fr, t, m, md), SC_OK);
    /* a point 420 km above 30 N, 75 E of the ITRS at time t, moving
     * north-east at 7.6 km/s relative to the ground */
    assert_int_equal(sc_geodetic_to_ecef(30.0 * SC_DEG_RAD, 75.0 * SC_DEG_RAD, 420e3, re), SC_OK);
    ve[0] = -3000.0;
    ve[1] = 1200.0;
    ve[2] = 6800.0;
    /* r_I = M' r_E, v_I = M' (v_E - Mdot r_I) */
    for (i = 0; i < 3; i++)
        r[i] = m[0][i] * re[0] + m[1][i] * re[1] + m[2][i] * re[2];
    for (i = 0; i < 3; i++)
        w[i] = ve[i] - (md[i][0] * r[0] + md[i][1] * r[1] + md[i][2] * r[2]);
    for (i = 0; i < 3; i++)
        v[i] = m[0][i] * w[0] + m[1][i] * w[1] + m[2][i] * w[2];
    /* the air is at rest in ITRS: v_rel = M' v_E */
    for (i = 0; i < 3; i++)
        w[i] = m[0][i] * ve[0] + m[1][i] * ve[1] + m[2][i] * ve[2];
    /* the height from frames.c's own geodetic inverse (a second code path) */
    assert_int_equal(sc_ecef_to_geodetic(re, &lat, &lon, &h), SC_OK);
    drag_only(&fm, t, r, v, a, NULL, NULL);
    check_drag(a, w, fm.drag_rho0_kg_m3 * exp(-(h - fm.drag_h0_m) / fm.drag_scale_h_m),
               "drag with the ERFA frame");
}

/* ------------------------------------------------------------------------ */
/* the field and the zonal model through the inertial frame */

static void
test_field_in_frame(void **state)
{
    sc_force_model fm, zm;
    sc_iframe fr;
    sc_epoch t0;
    double m[3][3], r[3], re[3], ae[3], ge[3][3], a[3], g[3][3], ap[3], am[3], k[3], u, rr, c;
    const double t = 2500.0;
    int i, j, l;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-06-15T12:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, -0.2, 3e-6, 1e-6, SC_IFRAME_ERFA, -1e4, 1e4) >= 0);
    sc_force_defaults(&fm);
    fm.kind = SC_GRAV_FIELD;
    fm.field = &g40;
    fm.field_nmax = fm.field_mmax = 20;
    fm.frame = &fr;
    assert_int_equal(sc_force_init(&fm, -1e4, 1e4), SC_OK);
    assert_int_equal(sc_iframe_to_itrs(&fr, t, m, NULL), SC_OK);
    r[0] = -2.2e6;
    r[1] = 4.1e6;
    r[2] = 5.3e6;
    assert_int_equal(sc_force_accel(&fm, t, r, NULL, a, g, NULL), SC_OK);
    for (i = 0; i < 3; i++)
        re[i] = m[i][0] * r[0] + m[i][1] * r[1] + m[i][2] * r[2];
    assert_int_equal(sc_gravity_field_accel(&g40, 20, 20, re, ae, ge), SC_OK);
    /* a_I = M' a_E: rounding of two 3x3 products, 1e-15 relative */
    for (i = 0; i < 3; i++)
        chk(a[i], m[0][i] * ae[0] + m[1][i] * ae[1] + m[2][i] * ae[2], 1e-15 * norm3(ae),
            "a_I = M' a_ITRS");
    /* gradient M' G M, checked by central differences in inertial
     * coordinates (h = 5 m, as in test_gradient_vs_accel: 1e-15 1/s^2) */
    for (j = 0; j < 3; j++) {
        double rp[3], rm[3];
        memcpy(rp, r, sizeof rp);
        memcpy(rm, r, sizeof rm);
        rp[j] += 5.0;
        rm[j] -= 5.0;
        assert_int_equal(sc_force_accel_cb(&fm, t, rp, NULL, ap, NULL, NULL), SC_OK);
        assert_int_equal(sc_force_accel_cb(&fm, t, rm, NULL, am, NULL, NULL), SC_OK);
        for (i = 0; i < 3; i++)
            chk(g[i][j], (ap[i] - am[i]) / 10.0, 1e-15, "inertial da/dr vs FD");
    }
    /* ZONAL through the frame: the axis is the ITRS z, k = M' e_z, and
     * a_J2 = -(3/2) J2 GM R^2 / r^5 ((1 - 5 u^2) r + 2 (k.r) k), u = k.r/r
     * (the textbook formula in vector form) */
    sc_force_defaults(&zm);
    zm.kind = SC_GRAV_ZONAL;
    zm.zonal_nmax = 2;
    zm.frame = &fr;
    assert_int_equal(sc_force_init(&zm, -1e4, 1e4), SC_OK);
    assert_int_equal(sc_force_accel(&zm, t, r, NULL, a, NULL, NULL), SC_OK);
    for (i = 0; i < 3; i++)
        k[i] = m[2][i];
    rr = norm3(r);
    u = (k[0] * r[0] + k[1] * r[1] + k[2] * r[2]) / rr;
    c = -1.5 * zm.j[2] * zm.gm_m3_s2 * zm.re_m * zm.re_m / pow(rr, 5.0);
    for (l = 0; l < 3; l++) {
        double want = c * ((1.0 - 5.0 * u * u) * r[l] + 2.0 * u * rr * k[l])
                      - zm.gm_m3_s2 * r[l] / (rr * rr * rr);
        /* 2 ulp of the 8 m/s^2 central term */
        chk(a[l], want, 1e-14, "zonal J2 about the ITRS axis");
    }
}

/* ------------------------------------------------------------------------ */
/* Sun and Moon */

/* straight from ERFA, as the brief prescribes, in the instant inertial frame */
static void
erfa_sun_moon(const sc_iframe *fr, double t, double sun[3], double moon[3])
{
    double j1, j2, pvh[2][3], pvb[2][3], pvm[2][3], c0[3][3], s[3], m[3];
    int i;
    sc_time_jd_tt(sc_time_add(fr->t0, t), &j1, &j2);
    assert_true(eraEpv00(j1, j2, pvh, pvb) == 0);
    eraMoon98(j1, j2, pvm);
    for (i = 0; i < 3; i++) {
        s[i] = -pvh[0][i] * SC_AU_M;
        m[i] = pvm[0][i] * SC_AU_M;
    }
    sc_iframe_gcrs_matrix(fr, c0);
    eraRxp(c0, s, sun);
    eraRxp(c0, m, moon);
}

static void
third_model(sc_force_model *fm, const sc_iframe *fr, int which, double gm, double tb, double te)
{
    sc_force_defaults(fm);
    fm->gm_m3_s2 = gm;
    fm->third_body = which;
    fm->frame = fr;
    assert_int_equal(sc_force_init(fm, tb, te), SC_OK);
}

static void
test_sun_moon_distances(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    sc_epoch t0;
    double s[3], m[3], mmin = 1e30, mmax = 0.0;
    int k;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-01-01T00:00:00Z", &t0), SC_OK);
    /* every 2 days through 2026 */
    for (k = 0; k < 183; k++) {
        sc_epoch t = sc_time_add(t0, k * 2.0 * SC_DAY_S);
        assert_true(sc_iframe_init(&fr, NULL, t, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, 0.0, 0.0) >= 0);
        third_model(&fm, &fr, SC_THIRD_SUN | SC_THIRD_MOON, SC_WGS84_GM_M3_S2, 0.0, 0.0);
        assert_int_equal(sc_force_sun_moon(&fm, 0.0, s, m), SC_OK);
        /* published ranges: Moon 356,400 - 406,700 km (perigee/apogee
         * extremes), Sun 0.98329 - 1.01671 AU (perihelion/aphelion) */
        assert_true(norm3(m) > 356e6 && norm3(m) < 407e6);
        assert_true(norm3(s) > 0.983 * SC_AU_M && norm3(s) < 1.017 * SC_AU_M);
        mmin = fmin(mmin, norm3(m));
        mmax = fmax(mmax, norm3(m));
    }
    /* and the year really spans most of the range (the Moon is not stuck) */
    assert_true(mmin < 362e6 && mmax > 403e6);
}

/* the largest interpolation error over a span, at many off-node times */
static void
interp_error(const sc_iframe *fr, double tb, double te, double *es, double *em)
{
    sc_force_model fm;
    double s[3], m[3], s0[3], m0[3], d[3];
    int k, i, n = 400;
    third_model(&fm, fr, SC_THIRD_SUN | SC_THIRD_MOON, SC_WGS84_GM_M3_S2, tb, te);
    *es = *em = 0.0;
    for (k = 0; k <= n; k++) {
        /* an irrational fraction of the step keeps away from the nodes */
        double t = tb + (te - tb) * (k + 0.5 * (sqrt(5.0) - 1.0) * (k < n)) / n;
        assert_int_equal(sc_force_sun_moon(&fm, t, s, m), SC_OK);
        erfa_sun_moon(fr, t, s0, m0);
        for (i = 0; i < 3; i++)
            d[i] = s[i] - s0[i];
        *es = fmax(*es, norm3(d));
        for (i = 0; i < 3; i++)
            d[i] = m[i] - m0[i];
        *em = fmax(*em, norm3(d));
    }
}

static void
test_sun_moon_interpolation(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    sc_epoch t0;
    double es, em, s[3], m[3], s0[3], m0[3];
    int i;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, 0.0, 0.0) >= 0);
    /* a pass and a day: 1 h step.  Interpolation error ~ r (n h)^8 / 1000
     * (degree-7 Lagrange, n = 2.7e-6 rad/s): ~1e-11 m.  What is left is
     * ERFA's own rounding noise from one call to the next, 1e-13 of the
     * distance (4th differences of direct calls 10 s apart: up to 3 cm for
     * eraEpv00, 1 mm for eraMoon98, i.e. ~1 cm and ~0.3 mm single-call
     * noise).  Tolerances: Moon 2 mm, Sun 5 cm.  Either is far below the
     * 1 km the brief allows: 1 km moves the Moon's tidal pull on a LEO by
     * ~1e-11 m/s^2, 2 mm by 2e-17; 5 cm of the Sun's position by 1e-20 */
    interp_error(&fr, -600.0, 600.0, &es, &em);
    print_message("    pass: Sun %.3g m, Moon %.3g m\n", es, em);
    chk(em, 0.0, 2e-3, "Moon interpolation, 20 min");
    chk(es, 0.0, 5e-2, "Sun interpolation, 20 min");
    interp_error(&fr, -43200.0, 43200.0, &es, &em);
    print_message("    1 day: Sun %.3g m, Moon %.3g m\n", es, em);
    chk(em, 0.0, 2e-3, "Moon interpolation, 1 day");
    chk(es, 0.0, 5e-2, "Sun interpolation, 1 day");
    /* 20 days: step 20 d / 87.5 = 5.5 h, near the 6 h limit: (n h)^8 grows
     * 5.5^8 = 8e5 times, to r (n h)^8 / 1000 ~ 2e-5 m, still below the
     * noise: the same tolerances */
    interp_error(&fr, -10 * SC_DAY_S, 10 * SC_DAY_S, &es, &em);
    print_message("    20 days: Sun %.3g m, Moon %.3g m\n", es, em);
    chk(em, 0.0, 2e-3, "Moon interpolation, 20 days");
    chk(es, 0.0, 5e-2, "Sun interpolation, 20 days");
    /* outside the table and for spans too long to tabulate: direct ERFA,
     * the same computation (tolerance: rounding of 4e8 m, 1e-7 m) */
    third_model(&fm, &fr, SC_THIRD_SUN | SC_THIRD_MOON, SC_WGS84_GM_M3_S2, -600.0, 600.0);
    assert_int_equal(sc_force_sun_moon(&fm, 5.0 * SC_DAY_S, s, m), SC_OK);
    erfa_sun_moon(&fr, 5.0 * SC_DAY_S, s0, m0);
    for (i = 0; i < 3; i++) {
        chk(m[i], m0[i], 1e-7, "Moon outside the table");
        chk(s[i], s0[i], 1e-4, "Sun outside the table");
    }
    third_model(&fm, &fr, SC_THIRD_SUN | SC_THIRD_MOON, SC_WGS84_GM_M3_S2, 0.0, 60 * SC_DAY_S);
    assert_int_equal(fm.eph_n, 0);
}

/* tidal accelerations of Sun and Moon on LEO satellites: magnitude and
 * agreement with the first-order tidal formula (GM/s^3)(3 s^(s^.r) - r) */
static void
test_tidal_magnitude(void **state)
{
    sc_force_model fs, fmn, f0;
    sc_iframe fr;
    sc_epoch t0;
    double s[3], m[3], r[3], a1[3], a0[3], d[3], first[3];
    int k, i, body;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -1e4, 1e4) >= 0);
    third_model(&fs, &fr, SC_THIRD_SUN, SC_WGS84_GM_M3_S2, -1e4, 1e4);
    third_model(&fmn, &fr, SC_THIRD_MOON, SC_WGS84_GM_M3_S2, -1e4, 1e4);
    sc_force_defaults(&f0);
    assert_int_equal(sc_force_init(&f0, -1e4, 1e4), SC_OK);
    assert_int_equal(sc_force_sun_moon(&fs, 100.0, s, m), SC_OK);
    for (k = 0; k < NPTS; k++) {
        point(k, r);
        assert_int_equal(sc_force_accel(&f0, 100.0, r, NULL, a0, NULL, NULL), SC_OK);
        for (body = 0; body < 2; body++) {
            const double *p = body ? m : s;
            double gm = body ? SC_GM_MOON_M3_S2 : SC_GM_SUN_M3_S2, pp = norm3(p);
            double sr = (p[0] * r[0] + p[1] * r[1] + p[2] * r[2]) / pp;
            assert_int_equal(sc_force_accel(body ? &fmn : &fs, 100.0, r, NULL, a1, NULL, NULL), SC_OK);
            for (i = 0; i < 3; i++) {
                d[i] = a1[i] - a0[i];
                first[i] = gm / (pp * pp * pp) * (3.0 * p[i] / pp * sr - r[i]);
            }
            /* LEO range: GM r/s^3 .. 2 GM r/s^3 = 2.6e-7..1.5e-6 m/s^2 for
             * r = 6.7..8.4e6 m (Sun 0.98..1.02 AU, Moon 356..407 Mm) */
            assert_true(norm3(d) > 1e-7 && norm3(d) < 2e-6);
            /* the next (octupole) term is below 3.5 r/s of the first;
             * tolerance 5 r/s relative (Moon ~9%, Sun ~3e-4) */
            for (i = 0; i < 3; i++)
                chk(d[i], first[i], 5.0 * norm3(r) / pp * norm3(first), "tidal vs first order");
        }
    }
}

static void
test_third_body_partials(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    sc_epoch t0;
    const double r[3] = {-3.1e6, 5.2e6, -3.9e6};
    double a[3], g[3][3], ap[3], am[3], gmax = 0.0;
    int i, c;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -1e4, 1e4) >= 0);
    /* GM of the Earth 1 m^3/s^2: the gradient is then Sun + Moon (entries
     * ~1e-13 1/s^2) plus a negligible 3e-21 */
    third_model(&fm, &fr, SC_THIRD_SUN | SC_THIRD_MOON, 1.0, -1e4, 1e4);
    assert_int_equal(sc_force_accel(&fm, 300.0, r, NULL, a, g, NULL), SC_OK);
    for (i = 0; i < 3; i++)
        for (c = 0; c < 3; c++)
            gmax = fmax(gmax, fabs(g[i][c]));
    for (c = 0; c < 3; c++) {
        double rp[3], rm[3];
        memcpy(rp, r, sizeof rp);
        memcpy(rm, r, sizeof rm);
        rp[c] += 3000.0;
        rm[c] -= 3000.0;
        assert_int_equal(sc_force_accel(&fm, 300.0, rp, NULL, ap, NULL, NULL), SC_OK);
        assert_int_equal(sc_force_accel(&fm, 300.0, rm, NULL, am, NULL, NULL), SC_OK);
        /* h = 3 km: the tidal sum d/|d|^3 - s/|s|^3 cancels two terms of
         * GM_sun/s^2 = 6e-3 m/s^2, so each a carries ~few eps 6e-3 ~ 2e-18
         * of rounding, i.e. ~4e-22 in the difference (2e-9 of the largest
         * entry, 2e-13 1/s^2); truncation ~5 (h/d)^2 = 4e-10 relative.
         * Tolerance 1e-8 of the largest entry */
        for (i = 0; i < 3; i++)
            chk(g[i][c], (ap[i] - am[i]) / 6000.0, 1e-8 * gmax, "third-body da/dr vs FD");
    }
}

/* ------------------------------------------------------------------------ */
/* bad input */

static void
test_bad_input(void **state)
{
    sc_force_model fm, bad;
    sc_iframe fr;
    sc_epoch t0;
    double r[3] = {7e6, 0.0, 0.0}, v[3] = {0.0, 7.5e3, 0.0}, a[3], g[3][3], u;
    const double zero[3] = {0.0, 0.0, 0.0}, inside[3] = {3e6, 0.0, 0.0};
    int i;
    (void)state;
    sc_force_defaults(&fm);
    fm.kind = SC_GRAV_ZONAL;
    assert_int_equal(sc_force_init(&fm, 0.0, 1.0), SC_OK);
    for (i = 0; i < 3; i++)
        a[i] = 42.0;
    r[1] = NAN;
    assert_int_equal(sc_force_accel(&fm, 0.0, r, v, a, g, NULL), SC_EINVAL);
    r[1] = 0.0;
    v[2] = NAN;
    assert_int_equal(sc_force_accel(&fm, 0.0, r, v, a, g, NULL), SC_EINVAL);
    v[2] = 0.0;
    assert_int_equal(sc_force_accel(&fm, NAN, r, v, a, g, NULL), SC_EINVAL);
    assert_int_equal(sc_force_accel(&fm, 0.0, zero, v, a, g, NULL), SC_EINVAL);
    assert_int_equal(sc_force_accel(&fm, 0.0, inside, v, a, g, NULL), SC_EINVAL);
    assert_int_equal(sc_force_accel(NULL, 0.0, r, v, a, g, NULL), SC_EINVAL);
    /* outputs untouched on error */
    assert_true(a[0] == 42.0 && a[1] == 42.0 && a[2] == 42.0);
    fm.kind = SC_GRAV_POINT;
    assert_int_equal(sc_force_accel(&fm, 0.0, zero, v, a, g, NULL), SC_EINVAL);
    /* drag needs v */
    fm.drag = 1;
    assert_int_equal(sc_force_accel(&fm, 0.0, r, NULL, a, g, NULL), SC_EINVAL);
    /* the field: nmax beyond the field or 40, NaN, r = 0 or deep inside */
    assert_int_equal(sc_gravity_field_eigen6s(&gtmp, 20), SC_OK);
    assert_int_equal(sc_gravity_field_accel(&gtmp, 21, 21, r, a, g), SC_EINVAL);
    assert_int_equal(sc_gravity_field_accel(&g40, 41, 41, r, a, g), SC_EINVAL);
    assert_int_equal(sc_gravity_field_accel(&g40, 20, -1, r, a, g), SC_EINVAL);
    assert_int_equal(sc_gravity_field_potential(&g40, 41, 0, r, &u), SC_EINVAL);
    assert_int_equal(sc_gravity_field_accel(&g40, 20, 20, zero, a, g), SC_EINVAL);
    assert_int_equal(sc_gravity_field_accel(&g40, 20, 20, inside, a, g), SC_EINVAL);
    r[2] = NAN;
    assert_int_equal(sc_gravity_field_accel(&g40, 20, 20, r, a, g), SC_EINVAL);
    assert_int_equal(sc_gravity_field_potential(&g40, 20, 20, r, &u), SC_EINVAL);
    assert_true(a[0] == 42.0);
    /* models sc_force_init refuses */
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, 0.0, 0.0) >= 0);
    sc_force_defaults(&fm);
    bad = fm;
    bad.kind = (sc_gravity_kind)7;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad = fm;
    bad.kind = SC_GRAV_FIELD; /* no field, no frame */
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.field = &gtmp;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.frame = &fr;
    bad.field_nmax = 21; /* gtmp holds 20 */
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.field_nmax = 20;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_OK);
    bad = fm;
    bad.kind = SC_GRAV_ZONAL;
    bad.zonal_nmax = 7;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad = fm;
    bad.gm_m3_s2 = NAN;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad = fm;
    bad.drag = 1;
    bad.drag_scale_h_m = 0.0;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad = fm;
    bad.third_body = SC_THIRD_MOON; /* no frame */
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.third_body = 4;
    bad.frame = &fr;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    assert_int_equal(sc_force_init(&fm, 1.0, 0.0), SC_EINVAL);
    assert_int_equal(sc_force_init(&fm, NAN, 0.0), SC_EINVAL);
    assert_int_equal(sc_force_sun_moon(&fm, 0.0, a, r), SC_EINVAL); /* no frame */
}

/* ------------------------------------------------------------------------ */

#define T(f) cmocka_unit_test_setup_teardown(f, reset_worst, print_worst)

int
main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_embedded_equals_parsed),
        T(test_parse_errors),
        T(test_potential_vs_gsl),
        T(test_accel_vs_potential),
        T(test_gradient_vs_accel),
        T(test_truncated_gradient),
        T(test_zonal_equals_field),
        T(test_j2_textbook),
        T(test_drag_closed_form),
        T(test_drag_partials),
        T(test_drag_with_frame),
        T(test_field_in_frame),
        T(test_sun_moon_distances),
        T(test_sun_moon_interpolation),
        T(test_tidal_magnitude),
        T(test_third_body_partials),
        T(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup_field, NULL);
}
