/*
 * test_force_hp.c - the Harris-Priester drag mode and solar radiation
 * pressure of the force model (lib/force.c), and that the exponential
 * mode is unchanged.
 *
 * Independent answers used: the published table (Montenbruck & Gill 2000,
 * Table 3.8) typed in again here, with the closed forms of exponential
 * interpolation (the geometric mean half-way between two heights, the
 * scale height from two rows); the drag formula with the density so
 * obtained and the relative wind formed here from sc_iframe_to_itrs;
 * central finite differences for da/dr and da/dv; P_sun Cr A/m at exactly
 * 1 AU; the Sun's visible fraction by casting rays across its disc against
 * a sphere of radius 6378137 m; values of a, da/dr, da/dv printed (%a) by
 * the exponential mode before this file's models were added.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/selfcal.h"
#include "testutil.h"

#define B_M2_KG 0.01
#define CRAM_M2_KG 0.02

/* the largest |got - want| / tol of a test, printed at its end */
static double worst;

static void
chk(double got, double want, double tol, const char *what)
{
    double d = fabs(got - want), q = d == 0.0 ? 0.0 : d / tol;
    if (q > worst || isnan(q))
        worst = q;
    tu_close(got, want, tol, what);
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

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* y = M x, or M' x with transpose (Debian's erfa.h takes no const) */
static void
mxv(double m[3][3], const double x[3], int transpose, double y[3])
{
    double t[3];
    int i;
    for (i = 0; i < 3; i++)
        t[i] = transpose ? m[0][i] * x[0] + m[1][i] * x[1] + m[2][i] * x[2]
                         : m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2];
    memcpy(y, t, sizeof t);
}

static void
cross3(const double a[3], const double b[3], double c[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(c, t, sizeof t);
}

static void
unit3(double a[3])
{
    double n = norm3(a);
    a[0] /= n;
    a[1] /= n;
    a[2] /= n;
}

/* M&G (2000) Table 3.8, mean solar activity: h (km), rho_min, rho_max
 * (g/km^3) */
static const double table[][3] = {
    {100, 497400.0, 497400.0}, {120, 24900.0, 24900.0}, {130, 8377.0, 8710.0},
    {140, 3899.0, 4059.0},     {150, 2122.0, 2215.0},   {160, 1263.0, 1344.0},
    {170, 800.8, 875.8},       {180, 528.3, 601.0},     {190, 361.7, 429.7},
    {200, 255.7, 316.2},       {210, 183.9, 239.6},     {220, 134.1, 185.3},
    {230, 99.49, 145.5},       {240, 74.88, 115.7},     {250, 57.09, 93.08},
    {260, 44.03, 75.55},       {270, 34.30, 61.82},     {280, 26.97, 50.95},
    {290, 21.39, 42.26},       {300, 17.08, 35.26},     {320, 10.99, 25.11},
    {340, 7.214, 18.19},       {360, 4.824, 13.37},     {380, 3.274, 9.955},
    {400, 2.249, 7.492},       {420, 1.558, 5.684},     {440, 1.091, 4.355},
    {460, 0.7701, 3.362},      {480, 0.5474, 2.612},    {500, 0.3916, 2.042},
    {520, 0.2819, 1.605},      {540, 0.2042, 1.267},    {560, 0.1488, 1.005},
    {580, 0.1092, 0.7997},     {600, 0.08070, 0.6390},  {620, 0.06012, 0.5123},
    {640, 0.04519, 0.4121},    {660, 0.03430, 0.3325},  {680, 0.02632, 0.2691},
    {700, 0.02043, 0.2185},    {720, 0.01607, 0.1779},  {740, 0.01281, 0.1452},
    {760, 0.01036, 0.1190},    {780, 0.008496, 0.09776}, {800, 0.007069, 0.08059},
    {840, 0.004680, 0.05741},  {880, 0.003200, 0.04210}, {920, 0.002210, 0.03130},
    {960, 0.001560, 0.02360},  {1000, 0.001150, 0.01810}};
#define NT ((int)(sizeof table / sizeof table[0]))

/* the reference density: row k <= h < row k+1, geometric interpolation
 * written as rho_k (rho_k+1/rho_k)^x, a different form from the library */
static double
ref_density(double h_m, double c, double n)
{
    int k = 0;
    double x, lo, hi;
    while (k < NT - 2 && table[k + 1][0] * 1e3 <= h_m)
        k++;
    x = (h_m - table[k][0] * 1e3) / ((table[k + 1][0] - table[k][0]) * 1e3);
    lo = 1e-12 * table[k][1] * pow(table[k + 1][1] / table[k][1], x);
    hi = 1e-12 * table[k][2] * pow(table[k + 1][2] / table[k][2], x);
    return lo + (hi - lo) * pow(cos(0.5 * acos(c)), n);
}

/* ------------------------------------------------------------------------ */
/* the density function */

static void
test_hp_table_nodes(void **state)
{
    double rho, d[2], c8 = 0.125;
    int k;
    (void)state;
    for (k = 0; k < NT; k++) {
        double h = table[k][0] * 1e3, lo = 1e-12 * table[k][1], hi = 1e-12 * table[k][2];
        /* at a row the exponent is 0: the tabulated value to a few ulp
         * (the g/km^3 -> kg/m^3 product) */
        assert_int_equal(sc_force_hp_density(h, -1.0, 6.0, &rho, NULL), SC_OK);
        chk(rho, lo, 4e-16 * lo, "rho_min at a table height");
        assert_int_equal(sc_force_hp_density(h, 1.0, 6.0, &rho, NULL), SC_OK);
        chk(rho, hi, 4e-16 * hi, "rho_max at a table height");
        /* psi = 90 deg: cos^6(45 deg) = 1/8, cos^2 = 1/2 */
        assert_int_equal(sc_force_hp_density(h, 0.0, 6.0, &rho, NULL), SC_OK);
        chk(rho, lo + (hi - lo) * c8, 1e-15 * hi, "psi = 90 deg, n = 6");
        assert_int_equal(sc_force_hp_density(h, 0.0, 2.0, &rho, NULL), SC_OK);
        chk(rho, 0.5 * (lo + hi), 1e-15 * hi, "psi = 90 deg, n = 2");
        if (k + 1 < NT) {
            double hm = 0.5 * (table[k][0] + table[k + 1][0]) * 1e3;
            double lo1 = 1e-12 * table[k + 1][1], hi1 = 1e-12 * table[k + 1][2];
            double hs = (table[k + 1][0] - table[k][0]) * 1e3 / log(lo / lo1);
            /* half-way: the geometric mean; the slope: -rho/H_m with H_m
             * from the two rows (both closed form) */
            assert_int_equal(sc_force_hp_density(hm, -1.0, 6.0, &rho, d), SC_OK);
            chk(rho, sqrt(lo * lo1), 2e-15 * lo, "geometric mean half-way (min)");
            chk(d[0], -rho / hs, 1e-13 * rho / hs, "drho/dh = -rho/H (min)");
            assert_int_equal(sc_force_hp_density(hm, 1.0, 6.0, &rho, NULL), SC_OK);
            chk(rho, sqrt(hi * hi1), 2e-15 * hi, "geometric mean half-way (max)");
        }
    }
    /* beyond the table: continuous at 1000 km and at 100 km */
    assert_int_equal(sc_force_hp_density(1000e3 + 1e-3, -1.0, 6.0, &rho, NULL), SC_OK);
    /* 1 mm over a scale height of 131 km: 7.6e-9 */
    chk(rho, 1.15e-15, 1e-8 * 1.15e-15, "just above 1000 km");
    assert_int_equal(sc_force_hp_density(100e3 - 1e-3, 1.0, 6.0, &rho, NULL), SC_OK);
    chk(rho, 4.974e-7, 1e-6 * 4.974e-7, "just below 100 km");
}

/* the two derivatives against central differences, off the rows */
static void
test_hp_density_derivatives(void **state)
{
    static const double hs[] = {125e3, 333e3, 401e3, 777e3, 990e3};
    static const double cs[] = {-0.9, -0.2, 0.35, 0.8};
    static const double ns[] = {2.0, 6.0, 3.0};
    int i, j, k;
    (void)state;
    for (i = 0; i < 5; i++)
        for (j = 0; j < 4; j++)
            for (k = 0; k < 3; k++) {
                double r0, rp, rm, d[2], eh = 10.0, ec = 1e-5;
                assert_int_equal(sc_force_hp_density(hs[i], cs[j], ns[k], &r0, d), SC_OK);
                /* the reference form agrees to rounding */
                chk(r0, ref_density(hs[i], cs[j], ns[k]), 1e-13 * r0, "two forms of rho");
                sc_force_hp_density(hs[i] + eh, cs[j], ns[k], &rp, NULL);
                sc_force_hp_density(hs[i] - eh, cs[j], ns[k], &rm, NULL);
                /* truncation (eh/H)^2/6 < 1e-5 for H >= 6 km */
                chk(d[0], (rp - rm) / (2.0 * eh), 1e-5 * fabs(d[0]), "drho/dh vs FD");
                sc_force_hp_density(hs[i], cs[j] + ec, ns[k], &rp, NULL);
                sc_force_hp_density(hs[i], cs[j] - ec, ns[k], &rm, NULL);
                chk(d[1], (rp - rm) / (2.0 * ec), 1e-7 * r0, "drho/dcos vs FD");
            }
}

/* ------------------------------------------------------------------------ */
/* Harris-Priester drag through sc_force_accel */

static void
frame_at(sc_iframe *fr, const char *iso)
{
    sc_epoch t0;
    assert_int_equal(sc_time_from_iso(NULL, iso, &t0), SC_OK);
    assert_true(sc_iframe_init(fr, NULL, t0, -0.2, 3e-6, 1e-6, SC_IFRAME_ERFA, -2e4, 2e4) >= 0);
}

/* a model whose central GM (1 m^3/s^2, ~2e-14 m/s^2) does not mask drag */
static void
hp_model(sc_force_model *fm, const sc_iframe *fr, double n)
{
    sc_force_defaults(fm);
    fm->gm_m3_s2 = 1.0;
    fm->drag = SC_DRAG_HP;
    fm->drag_b_m2_kg = B_M2_KG;
    fm->drag_hp_n = n;
    fm->frame = fr;
    assert_int_equal(sc_force_init(fm, -2e4, 2e4), SC_OK);
    /* the Sun is tabulated without third bodies */
    assert_true(fm->eph_n > 0 && fm->third_body == 0);
}

/* the total acceleration less the 1 m^3/s^2 central term */
static void
perturbing(const sc_force_model *fm, double t, const double r[3], const double v[3],
           double a[3], double dadr[3][3], double dadv[3][3])
{
    double rr = norm3(r);
    int i;
    assert_int_equal(sc_force_accel(fm, t, r, v, a, dadr, dadv), SC_OK);
    for (i = 0; i < 3; i++)
        a[i] += fm->gm_m3_s2 * r[i] / (rr * rr * rr);
}

/* the bulge's apex in inertial axes, formed here: M' Rz(30 deg) M s/|s| */
static void
apex_inertial(const sc_force_model *fm, double t, double eb[3])
{
    double s[3], mo[3], m[3][3], se[3], be[3], l = 30.0 * SC_DEG_RAD;
    int i;
    assert_int_equal(sc_force_sun_moon(fm, t, s, mo), SC_OK);
    assert_int_equal(sc_iframe_to_itrs(fm->frame, t, m, NULL), SC_OK);
    mxv(m, s, 0, se);
    be[0] = cos(l) * se[0] - sin(l) * se[1];
    be[1] = sin(l) * se[0] + cos(l) * se[1];
    be[2] = se[2];
    mxv(m, be, 1, eb);
    for (i = 0; i < 3; i++)
        eb[i] /= norm3(s);
}

/* w = M' (M v + Mdot r) and the geodetic height */
static void
wind_height(const sc_force_model *fm, double t, const double r[3], const double v[3],
            double w[3], double *h)
{
    double m[3][3], md[3][3], re[3], ve[3], x[3], lon, lat;
    int i;
    assert_int_equal(sc_iframe_to_itrs(fm->frame, t, m, md), SC_OK);
    mxv(m, r, 0, re);
    mxv(m, v, 0, ve);
    mxv(md, r, 0, x);
    for (i = 0; i < 3; i++)
        ve[i] += x[i];
    mxv(m, ve, 1, w);
    assert_int_equal(eraGc2gd(1, re, &lon, &lat, h), 0);
}

/* the density the acceleration implies, |a| / (B |w|^2 / 2), checking
 * that a is opposite to w */
static double
implied_density(const double a[3], const double w[3])
{
    double ww = norm3(w), cosang = -dot3(a, w) / (norm3(a) * ww);
    chk(cosang, 1.0, 1e-14, "drag opposite to the relative wind");
    return norm3(a) / (0.5 * B_M2_KG * ww * ww);
}

/* a circular-speed velocity perpendicular to r */
static void
velocity_for(const double r[3], double v[3])
{
    double z[3] = {0.3, -0.2, 0.93}, c[3], s = 7.67e3;
    int i;
    cross3(r, z, c);
    for (i = 0; i < 3; i++)
        v[i] = s * c[i] / norm3(c);
}

static void
test_hp_day_night(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    double eb[3], r[3], v[3], w[3], a[3], h, h0 = 0.0, rho[3], q, ratio_band;
    const double t = 1234.0, rr = SC_WGS84_A_M + 400e3;
    int side, i;
    (void)state;
    frame_at(&fr, "2026-03-20T06:00:00Z");
    hp_model(&fm, &fr, 6.0);
    apex_inertial(&fm, t, eb);
    /* the apex, the antapex, and 90 deg from both (in the plane of the
     * apex and the inertial z) */
    for (side = 0; side < 3; side++) {
        double c = side == 0 ? 1.0 : side == 1 ? -1.0 : 0.0, p[3], z[3] = {0, 0, 1};
        cross3(eb, z, p);
        cross3(p, eb, p);
        for (i = 0; i < 3; i++)
            r[i] = rr * (side < 2 ? c * eb[i] : p[i] / norm3(p));
        velocity_for(r, v);
        perturbing(&fm, t, r, v, a, NULL, NULL);
        wind_height(&fm, t, r, v, w, &h);
        rho[side] = implied_density(a, w);
        if (side == 0)
            h0 = h;
        /* the drag formula with the table's density (its own
         * interpolation) at the same height: 1e-12 (height and cos psi to
         * rounding) */
        chk(rho[side], ref_density(h, c, 6.0), 1e-12 * rho[side], "rho from a vs table");
        print_message("    side %d: h = %.6f km, rho = %.6e kg/m^3\n", side, h / 1e3, rho[side]);
    }
    /* day / night inside the band 1 .. rho_max/rho_min at 400 km (3.331);
     * the apex and antapex lie at +-lat, so at one height (400 km: the
     * Sun is near the equator at this equinox), and the ratio is the
     * band's upper edge there: 7.492/2.249 at 400 km, growing by 4.6e-6
     * per m above it */
    q = rho[0] / rho[1];
    ratio_band = ref_density(h0, 1.0, 6.0) / ref_density(h0, -1.0, 6.0);
    print_message("    day/night %.7f, band 1 .. %.7f at that height (%.7f at 400 km)\n", q,
                  ratio_band, 7.492 / 2.249);
    assert_true(q > 1.0 && q <= ratio_band * (1.0 + 1e-12));
    chk(q, ratio_band, 1e-12 * ratio_band, "day/night = rho_M/rho_m");
    /* 90 deg from the apex (at another latitude, so 421 km): inside its
     * own height's band, 1/8 of the way up for n = 6 */
    wind_height(&fm, t, r, v, w, &h);
    assert_true(rho[2] > ref_density(h, -1.0, 6.0) && rho[2] < ref_density(h, 1.0, 6.0));
}

/* da/dr and da/dv against central differences of sc_force_accel */
static void
hp_partials_at(const sc_force_model *fm, double t, const double r[3], const double v[3],
               double *err_r, double *err_v)
{
    double a[3], g[3][3], gv[3][3], ap[3], am[3], x[3], gmax = 0.0, vmax = 0.0;
    const double er = 2.0, ev = 0.01;
    int i, j;
    perturbing(fm, t, r, v, a, g, gv);
    /* subtract the central term's gradient (1 m^3/s^2) from g */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double rr = norm3(r);
            g[i][j] -= fm->gm_m3_s2 * (3.0 * r[i] * r[j] / pow(rr, 5.0) - (i == j) / pow(rr, 3.0));
            gmax = fmax(gmax, fabs(g[i][j]));
            vmax = fmax(vmax, fabs(gv[i][j]));
        }
    *err_r = *err_v = 0.0;
    for (j = 0; j < 3; j++) {
        memcpy(x, r, sizeof x);
        x[j] = r[j] + er;
        perturbing(fm, t, x, v, ap, NULL, NULL);
        x[j] = r[j] - er;
        perturbing(fm, t, x, v, am, NULL, NULL);
        for (i = 0; i < 3; i++)
            *err_r = fmax(*err_r, fabs(g[i][j] - (ap[i] - am[i]) / (2.0 * er)) / gmax);
        memcpy(x, v, sizeof x);
        x[j] = v[j] + ev;
        perturbing(fm, t, r, x, ap, NULL, NULL);
        x[j] = v[j] - ev;
        perturbing(fm, t, r, x, am, NULL, NULL);
        for (i = 0; i < 3; i++)
            *err_v = fmax(*err_v, fabs(gv[i][j] - (ap[i] - am[i]) / (2.0 * ev)) / vmax);
    }
}

static void
test_hp_partials(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    static const double pts[][3] = {
        {-2.2e6, 4.1e6, 5.2e6}, {6.1e6, 2.9e6, -0.9e6}, {1.0e6, -6.4e6, 2.9e6},
        {-4.0e6, -3.3e6, -4.6e6}};
    double r[3], v[3], er, ev, wr = 0.0, wv = 0.0, bulge = 0.0;
    int k, n;
    (void)state;
    frame_at(&fr, "2026-09-02T17:30:00Z");
    for (n = 2; n <= 6; n += 4) {
        hp_model(&fm, &fr, n);
        for (k = 0; k < 4; k++) {
            double eb[3], c, d[2], rho, w[3], h;
            memcpy(r, pts[k], sizeof r);
            velocity_for(r, v);
            hp_partials_at(&fm, 500.0, r, v, &er, &ev);
            wr = fmax(wr, er);
            wv = fmax(wv, ev);
            /* size of the bulge's part of drho/dr against the height's:
             * |drho/dc| |grad c| / |drho/dh|, |grad c| = sin psi / |r| */
            apex_inertial(&fm, 500.0, eb);
            c = dot3(eb, r) / norm3(r);
            wind_height(&fm, 500.0, r, v, w, &h);
            sc_force_hp_density(h, c, n, &rho, d);
            bulge = fmax(bulge, fabs(d[1]) * sqrt(1.0 - c * c) / norm3(r) / fabs(d[0]));
        }
    }
    print_message("    da/dr vs FD: %.2e, da/dv vs FD: %.2e (of the largest element); "
                  "bulge/height part of drho/dr up to %.2e\n", wr, wv, bulge);
    /* da/dr: truncation (er/H)^2/6 ~ 2e-10 at H = 60 km, rounding of
     * ~1e-7 m/s^2 over 2 er ~ 1e-23 against 1e-12 1/s^2; the bulge term
     * (~1e-2 of the whole, printed above) is thus resolved 1e6 times over.
     * Measured 6.8e-10 (smaller elements, relative to the largest); da/dv:
     * (ev/|w|)^2 ~ 2e-12, measured 4.4e-11. */
    chk(wr, 0.0, 1e-8, "HP da/dr vs FD (relative to its largest element)");
    chk(wv, 0.0, 1e-9, "HP da/dv vs FD (relative to its largest element)");
    assert_true(bulge > 1e-3);
}

/* ------------------------------------------------------------------------ */
/* the exponential mode is unchanged */

static void
test_exp_mode_unchanged(void **state)
{
    /* printed with %a by tests at commit 719b1ec (before HP and SRP):
     * a, da/dr, da/dv (row-major) for ZONAL J2..J6 + exponential drag,
     * B = 0.012, at t = 2500 s, r = (-2.2e6, 4.1e6, 5.1e6) m,
     * v = (-5.1e3, -4.4e3, 1.3e3) m/s: without a frame, and with the frame
     * of 2026-06-15T12:00Z (dut1 -0.2 s, xp 3e-6, yp 1e-6) plus Sun and
     * Moon */
    static const double want[2][21] = {
        {0x1.5454310c8ec05p+1, -0x1.3d1fe71c9bb72p+2, -0x1.8b90680cb1ca1p+2,
         -0x1.c3f9b74c86ff7p-21, -0x1.6ee123f65ad7fp-21, -0x1.ca77e9199c6a2p-21,
         -0x1.6ee100938c43bp-21, 0x1.17215c006d84ap-24, 0x1.ab35646c98099p-20,
         -0x1.ca77ce9f3c078p-21, 0x1.ab3574e565e6dp-20, 0x1.a1158b9e263fbp-21,
         -0x1.7b748ae6357cfp-36, -0x1.d5c6a19574723p-38, 0x1.20195f57b35fcp-39,
         -0x1.d5c6a19574723p-38, -0x1.5e2aef0f6f6e6p-36, 0x1.fcd0bf9828261p-40,
         0x1.20195f57b35fcp-39, 0x1.fcd0bf9828261p-40, -0x1.003598321867ep-36},
        {0x1.545435be4f457p+1, -0x1.3d1fe98884381p+2, -0x1.8b906ab5f4a49p+2,
         -0x1.c3f9b01c3c7b2p-21, -0x1.6ee1232d10f2cp-21, -0x1.ca77e33e0f3e7p-21,
         -0x1.6ee0ffca42bcap-21, 0x1.172132d272f0fp-24, 0x1.ab3564bf741b5p-20,
         -0x1.ca77c8c3aee6cp-21, 0x1.ab35753841991p-20, 0x1.a11589939b0eap-21,
         -0x1.7b748c3d43e98p-36, -0x1.d5c6a156bb44ap-38, 0x1.20195931d7c22p-39,
         -0x1.d5c6a156bb44ap-38, -0x1.5e2aed661ed86p-36, 0x1.fcd0ae407b739p-40,
         0x1.20195931d7c22p-39, 0x1.fcd0ae407b739p-40, -0x1.0035975ff0343p-36}};
    sc_force_model fm;
    sc_iframe fr;
    sc_epoch t0;
    double r[3] = {-2.2e6, 4.1e6, 5.1e6}, v[3] = {-5.1e3, -4.4e3, 1.3e3}, got[21];
    int c, i, diff;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-06-15T12:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, -0.2, 3e-6, 1e-6, SC_IFRAME_ERFA, -1e4, 1e4) >= 0);
    for (c = 0; c < 2; c++) {
        sc_force_defaults(&fm);
        fm.kind = SC_GRAV_ZONAL;
        fm.drag = SC_DRAG_EXP;
        fm.drag_b_m2_kg = 0.012;
        fm.drag_hp_n = 2.0; /* not read by the exponential mode */
        if (c == 1) {
            fm.frame = &fr;
            fm.third_body = SC_THIRD_SUN | SC_THIRD_MOON;
        }
        assert_int_equal(sc_force_init(&fm, -1e4, 1e4), SC_OK);
        assert_int_equal(sc_force_accel(&fm, 2500.0, r, v, got, (double(*)[3])(got + 3),
                                        (double(*)[3])(got + 12)),
                         SC_OK);
        for (i = 0, diff = 0; i < 21; i++) {
#if defined(__x86_64__) || (defined(__i386__) && defined(__SSE2_MATH__))
            /* SSE2 arithmetic: bit for bit */
            diff += got[i] != want[c][i];
#else
            /* elsewhere the compiler may contract to FMA: 4 ulp */
            diff += fabs(got[i] - want[c][i]) > 8.9e-16 * fabs(want[c][i]);
#endif
        }
        if (diff)
            print_message("    case %d: %d of 21 values differ\n", c, diff);
        assert_int_equal(diff, 0);
    }
}

/* ------------------------------------------------------------------------ */
/* solar radiation pressure */

static void
srp_model(sc_force_model *fm, const sc_iframe *fr)
{
    sc_force_defaults(fm);
    fm->gm_m3_s2 = 1.0;
    fm->srp = 1;
    fm->srp_cr_am_m2_kg = CRAM_M2_KG;
    fm->frame = fr;
    assert_int_equal(sc_force_init(fm, -2e4, 2e4), SC_OK);
    assert_true(fm->eph_n > 0 && fm->third_body == 0);
}

static void
test_srp_sunlight(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    double s[3], mo[3], u[3], r[3], d[3], a[3], dd, want, nu;
    const double t = 100.0;
    int i;
    (void)state;
    /* aphelion season: |s| ~ 1.0167 AU, so r = (|s| - 1 AU) s/|s| is 2.5e9 m
     * sunward of the Earth, in sunlight, exactly 1 AU from the Sun */
    frame_at(&fr, "2026-07-04T00:00:00Z");
    srp_model(&fm, &fr);
    assert_int_equal(sc_force_sun_moon(&fm, t, s, mo), SC_OK);
    for (i = 0; i < 3; i++)
        u[i] = s[i] / norm3(s);
    for (i = 0; i < 3; i++)
        r[i] = (norm3(s) - SC_AU_M) * u[i];
    perturbing(&fm, t, r, NULL, a, NULL, NULL);
    /* P Cr A/m = 4.56e-6 N/m^2 * 0.02 m^2/kg; |s - r| = 1 AU to 1e-16 */
    chk(norm3(a), 4.56e-6 * CRAM_M2_KG, 1e-14 * 4.56e-6 * CRAM_M2_KG, "|a| at 1 AU");
    chk(dot3(a, u) / norm3(a), -1.0, 1e-15, "a away from the Sun (1 AU)");
    print_message("    |a| at 1 AU = %.6e m/s^2 (%g m from the Earth)\n", norm3(a), norm3(r));
    /* the sub-solar LEO point: nu = 1 and the inverse square */
    for (i = 0; i < 3; i++)
        r[i] = 7e6 * u[i];
    perturbing(&fm, t, r, NULL, a, NULL, NULL);
    for (i = 0; i < 3; i++)
        d[i] = s[i] - r[i];
    dd = norm3(d);
    want = 4.56e-6 * CRAM_M2_KG * (SC_AU_M / dd) * (SC_AU_M / dd);
    chk(norm3(a), want, 1e-14 * want, "|a| sub-solar LEO");
    chk(dot3(a, d) / (norm3(a) * dd), -1.0, 1e-15, "a away from the Sun (LEO)");
    assert_int_equal(sc_force_shadow(r, s, &nu), SC_OK);
    assert_true(nu == 1.0);
    /* behind the Earth: no radiation at all */
    for (i = 0; i < 3; i++)
        r[i] = -7e6 * u[i];
    perturbing(&fm, t, r, NULL, a, NULL, NULL);
    assert_true(norm3(a) < 1e-25);
    assert_int_equal(sc_force_shadow(r, s, &nu), SC_OK);
    assert_true(nu == 0.0);
}

/* the visible fraction of the Sun's disc from r by ray casting: an n x n
 * grid over the disc, each ray tested against the sphere |x| = R */
static double
ray_fraction(const double r[3], const double s[3], int n)
{
    double d[3], u[3], e1[3], e2[3], z[3] = {0.0, 0.0, 1.0}, a, rr = SC_WGS84_A_M;
    int i, j, k, lit = 0, all = 0;
    for (k = 0; k < 3; k++)
        d[k] = s[k] - r[k];
    for (k = 0; k < 3; k++)
        u[k] = d[k] / norm3(d);
    a = asin(SC_SUN_RADIUS_M / norm3(d));
    cross3(u, z, e1);
    unit3(e1);
    cross3(u, e1, e2);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double x = -1.0 + (2.0 * i + 1.0) / n, y = -1.0 + (2.0 * j + 1.0) / n, dir[3], tc, p[3];
            if (x * x + y * y > 1.0)
                continue;
            all++;
            for (k = 0; k < 3; k++)
                dir[k] = u[k] + tan(a * sqrt(x * x + y * y)) / sqrt(x * x + y * y + 1e-300)
                                    * (x * e1[k] + y * e2[k]);
            unit3(dir);
            tc = -dot3(r, dir);
            for (k = 0; k < 3; k++)
                p[k] = r[k] + tc * dir[k];
            lit += !(tc > 0.0 && norm3(p) < rr);
        }
    return (double)lit / all;
}

static void
test_srp_penumbra(void **state)
{
    sc_force_model fm;
    sc_iframe fr;
    double s[3], mo[3], u[3], p[3], z[3] = {0.0, 0.0, 1.0}, r[3], a[3], nu, prev = -1.0;
    double full = 0.0, th, worst_ray = 0.0, grad_pen = 0.0, grad_sun = 0.0;
    const double t = -300.0, rr = SC_WGS84_A_M + 500e3;
    int i, k, npen = 0;
    (void)state;
    frame_at(&fr, "2026-11-11T11:11:00Z");
    srp_model(&fm, &fr);
    assert_int_equal(sc_force_sun_moon(&fm, t, s, mo), SC_OK);
    for (i = 0; i < 3; i++)
        u[i] = s[i] / norm3(s);
    cross3(u, z, p);
    unit3(p);
    /* from behind the Earth (th = 0) to the terminator (th = 90 deg): nu
     * rises from 0 to 1, monotonically, through a penumbra */
    for (k = 0; k <= 9000; k++) {
        th = k * 0.01 * SC_DEG_RAD;
        for (i = 0; i < 3; i++)
            r[i] = rr * (-cos(th) * u[i] + sin(th) * p[i]);
        assert_int_equal(sc_force_shadow(r, s, &nu), SC_OK);
        assert_true(nu >= prev && nu >= 0.0 && nu <= 1.0);
        prev = nu;
        perturbing(&fm, t, r, NULL, a, NULL, NULL);
        if (k == 9000)
            full = norm3(a);
        if (nu > 0.0 && nu < 1.0) {
            double want = ray_fraction(r, s, 400), ap[3], am[3], x[3];
            int j, l;
            npen++;
            worst_ray = fmax(worst_ray, fabs(nu - want));
            /* 400 x 400 rays: the disc's edge cells give ~1/400 */
            chk(nu, want, 4e-3, "nu vs ray casting");
            /* size of the neglected partials: central differences, 5 m */
            for (j = 0; j < 3; j++) {
                memcpy(x, r, sizeof x);
                x[j] += 5.0;
                perturbing(&fm, t, x, NULL, ap, NULL, NULL);
                x[j] -= 10.0;
                perturbing(&fm, t, x, NULL, am, NULL, NULL);
                for (l = 0; l < 3; l++)
                    grad_pen = fmax(grad_pen, fabs(ap[l] - am[l]) / 10.0);
            }
        }
    }
    /* in sunlight (th = 90 deg), the same differences */
    {
        double ap[3], am[3], x[3];
        int j, l;
        for (i = 0; i < 3; i++)
            r[i] = rr * p[i];
        for (j = 0; j < 3; j++) {
            memcpy(x, r, sizeof x);
            x[j] += 1000.0;
            perturbing(&fm, t, x, NULL, ap, NULL, NULL);
            x[j] -= 2000.0;
            perturbing(&fm, t, x, NULL, am, NULL, NULL);
            for (l = 0; l < 3; l++)
                grad_sun = fmax(grad_sun, fabs(ap[l] - am[l]) / 2000.0);
        }
    }
    print_message("    penumbra: %d of 9001 steps of 0.01 deg (%.1f km), nu vs rays %.2e; "
                  "neglected |da/dr| %.2e (penumbra), %.2e (sunlight) 1/s^2 at Cr A/m = %g\n",
                  npen, npen * 0.01 * SC_DEG_RAD * rr / 1e3, worst_ray, grad_pen, grad_sun,
                  CRAM_M2_KG);
    assert_true(npen > 10);
    assert_true(prev == 1.0 && full > 0.0);
    /* the bounds force.h states, per 0.01 m^2/kg */
    assert_true(grad_pen < 5e-12 * CRAM_M2_KG / 0.01);
    assert_true(grad_sun < 9.2e-19 * CRAM_M2_KG / 0.01);
}

/* ------------------------------------------------------------------------ */
/* refused */

static void
test_hp_srp_bad_input(void **state)
{
    sc_force_model fm, bad;
    sc_iframe fr;
    double rho = 42.0, nu = 42.0, r[3] = {7e6, 0.0, 0.0}, zero[3] = {0.0, 0.0, 0.0};
    (void)state;
    frame_at(&fr, "2026-03-01T04:00:00Z");
    sc_force_defaults(&fm);
    /* both off by default */
    assert_true(fm.drag == SC_DRAG_OFF && fm.srp == 0 && fm.srp_cr_am_m2_kg == 0.0);
    assert_true(fm.drag_hp_n == 6.0);
    fm.frame = &fr;
    bad = fm;
    bad.drag = 3;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.drag = -1;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad = fm;
    bad.drag = SC_DRAG_HP;
    bad.drag_hp_n = -1.0;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.drag_hp_n = NAN;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.drag_hp_n = 2.0;
    bad.drag_b_m2_kg = -0.01;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.drag_b_m2_kg = 0.01;
    bad.drag_scale_h_m = 0.0; /* the exponential mode's, not read by HP */
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_OK);
    bad.frame = NULL;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad = fm;
    bad.srp = 2;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.srp = 1;
    bad.srp_cr_am_m2_kg = -1e-3;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.srp_cr_am_m2_kg = INFINITY;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    bad.srp_cr_am_m2_kg = 0.02;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_OK);
    bad.frame = NULL;
    assert_int_equal(sc_force_init(&bad, 0.0, 1.0), SC_EINVAL);
    /* the density and shadow functions */
    assert_int_equal(sc_force_hp_density(400e3, 1.0 + 1e-12, 6.0, &rho, NULL), SC_EINVAL);
    assert_int_equal(sc_force_hp_density(400e3, 0.0, -0.5, &rho, NULL), SC_EINVAL);
    assert_int_equal(sc_force_hp_density(NAN, 0.0, 6.0, &rho, NULL), SC_EINVAL);
    assert_int_equal(sc_force_hp_density(400e3, 0.0, 6.0, NULL, NULL), SC_EINVAL);
    assert_true(rho == 42.0);
    assert_int_equal(sc_force_shadow(zero, r, &nu), SC_EINVAL);
    assert_int_equal(sc_force_shadow(r, r, &nu), SC_EINVAL);
    assert_int_equal(sc_force_shadow(r, NULL, &nu), SC_EINVAL);
    assert_true(nu == 42.0);
}

#define T(f) cmocka_unit_test_setup_teardown(f, reset_worst, print_worst)

int
main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_hp_table_nodes),
        T(test_hp_density_derivatives),
        T(test_hp_day_night),
        T(test_hp_partials),
        T(test_exp_mode_unchanged),
        T(test_srp_sunlight),
        T(test_srp_penumbra),
        T(test_hp_srp_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
