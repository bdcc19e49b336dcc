/*
 * test_refraction.c - refractivity, the ray trace, P.834, Saastamoinen,
 * the ionospheric delay (lib/refraction.c).
 *
 * Independent answers: P.834 eq. (1) and Saastamoinen's formula evaluated
 * by hand (python, double precision) from the published coefficients;
 * saturation vapour pressures from the CRC Handbook (Wexler); closed forms
 * at the zenith and in the flat-Earth limit (Snell n cos(theta) = const);
 * a second, independent ray integration in Cartesian coordinates (the ray
 * equation d(n t)/ds = grad n by RK4); the classical bending integral.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "selfcal/constants.h"
#include "selfcal/refraction.h"
#include "selfcal/status.h"

/* P.834 eq. (1) at h = 0, E = 5, 10, 20, 30, 45 deg: 1 / (1.314 + 0.6437 E
 * + 0.02869 E^2) degrees, evaluated by hand with python */
static void
test_p834_published(void **s)
{
    static const double e_deg[5] = {5, 10, 20, 30, 45};
    static const double want_deg[5] = {0.1904852612029144, 0.09416195856873823,
                                       0.038965087281795506, 0.021530379365284416,
                                       0.011315065160631493};
    int k;
    (void)s;
    for (k = 0; k < 5; k++) {
        double tau;
        assert_int_equal(sc_refr_p834_bending(e_deg[k] * SC_DEG_RAD, 0.0, &tau), SC_OK);
        printf("  P.834 at %2.0f deg: %.6f deg (%.4f mrad)\n", e_deg[k], tau / SC_DEG_RAD,
               tau * 1e3);
        /* rounding only: 1e-15 relative */
        tu_close_rel(tau / SC_DEG_RAD, want_deg[k], 1e-14, 0.0, "P.834 tau (deg)");
    }
    /* the height term: at h = 1 km, E = 10: 1 / (1.314 + 6.437 + 2.869 +
     * 0.2305 + 0.9428 + 1.096 + 0.008583) deg, by hand */
    {
        double tau;
        assert_int_equal(sc_refr_p834_bending(10.0 * SC_DEG_RAD, 1000.0, &tau), SC_OK);
        tu_close_rel(tau / SC_DEG_RAD, 1.0 / 12.897883, 1e-12, 0.0, "P.834 tau at 1 km");
    }
    {
        double tau;
        assert_int_equal(sc_refr_p834_bending(-0.01, 0.0, &tau), SC_EINVAL);
        assert_int_equal(sc_refr_p834_bending(0.1, 3500.0, &tau), SC_EINVAL);
        assert_int_equal(sc_refr_p834_bending(NAN, 0.0, &tau), SC_EINVAL);
    }
}

/* Saastamoinen: ZHD = 0.0022768 P / f; at 45 deg latitude and sea level
 * f = 1: 2.30697 m at 1013.25 hPa (by hand: 0.0022768 * 1013.25); the
 * issue's "about 2.3 m" */
static void
test_saastamoinen_zenith(void **s)
{
    double zhd, zwd;
    (void)s;
    assert_int_equal(sc_refr_saastamoinen(1013.25, 288.15, 10.0, 45.0 * SC_DEG_RAD, 0.0,
                                          &zhd, &zwd), SC_OK);
    printf("  ZHD %.5f m, ZWD %.5f m (e = 10 hPa)\n", zhd, zwd);
    tu_close(zhd, 2.30697, 1e-5, "ZHD at 45 deg, 1013.25 hPa");
    /* ZWD = 0.002277 (1255 / 288.15 + 0.05) 10 = 0.1003103 m by hand */
    tu_close(zwd, 0.1003103, 1e-7, "ZWD at 10 hPa, 288.15 K");
    /* equator, 1 km: divided by 1 - 0.00266 - 0.00028 = 0.99706 */
    assert_int_equal(sc_refr_saastamoinen(1013.25, 288.15, 0.0, 0.0, 1000.0, &zhd, &zwd), SC_OK);
    tu_close(zhd, 2.30697 / 0.99706, 1e-5, "ZHD at the equator, 1 km");
    assert_int_equal(sc_refr_saastamoinen(-1.0, 288.15, 0.0, 0.0, 0.0, &zhd, &zwd), SC_EINVAL);
}

/* saturation vapour pressure over water (CRC Handbook, Wexler): 0 C
 * 6.1121 hPa, 20 C 23.388, 30 C 42.455; P.453's formula is an
 * approximation good to ~0.1 % here: tolerance 0.2 % (with EF divided out) */
static void
test_vapour_and_refractivity(void **s)
{
    static const double t_c[3] = {0.0, 20.0, 30.0}, want[3] = {6.1121, 23.388, 42.455};
    int k;
    double n;
    (void)s;
    for (k = 0; k < 3; k++) {
        double e, ef = 1.0 + 1e-4 * (7.2 + 1013.25 * (0.0320 + 5.9e-6 * t_c[k] * t_c[k]));
        assert_int_equal(sc_refr_vapour(1013.25, 273.15 + t_c[k], 100.0, &e), SC_OK);
        tu_close_rel(e / ef, want[k], 2e-3, 0.0, "saturation vapour pressure (hPa)");
    }
    /* dry air: 77.6 * 1013.25 / 288.15 = 272.87246 by hand */
    assert_int_equal(sc_refr_refractivity(1013.25, 288.15, 0.0, &n), SC_OK);
    tu_close(n, 272.87246, 1e-5, "dry N at 1013.25 hPa, 15 C");
    /* the wet term is 3.73256e5 e / T^2 (77.6 * 4810) */
    {
        double e, nw;
        assert_int_equal(sc_refr_vapour(1013.25, 288.15, 60.0, &e), SC_OK);
        assert_int_equal(sc_refr_refractivity(1013.25, 288.15, 60.0, &nw), SC_OK);
        tu_close(nw - n, 373256.0 * e / (288.15 * 288.15), 1e-9, "wet N");
        printf("  standard atmosphere (60 %%): e %.4f hPa, N %.3f\n", e, nw);
    }
    assert_int_equal(sc_refr_refractivity(1013.25, 288.15, 101.0, &n), SC_EINVAL);
    assert_int_equal(sc_refr_refractivity(NAN, 288.15, 50.0, &n), SC_EINVAL);
}

static sc_refr_model
model(double n0, double h, double r0)
{
    sc_refr_model m;
    m.n0_units = n0;
    m.h_m = h;
    m.r0_m = r0;
    return m;
}

/* zenith: the ray is radial, excess = int (n - 1) dh = N0 1e-6 H (1 -
 * exp(-top / H)) exactly, tau = p = 0, q = excess */
static void
test_trace_zenith(void **s)
{
    sc_refr_model m = model(319.0, 7350.0, 6371050.0);
    sc_refr_ray r;
    double want = 319e-6 * 7350.0 * -expm1(-SC_REFR_TOP_M / 7350.0);
    (void)s;
    assert_int_equal(sc_refr_trace(&m, 0.5 * SC_PI, &r), SC_OK);
    /* the quadrature of a smooth exponential: 1e-12 relative */
    tu_close(r.excess_m, want, 1e-9, "zenith excess (m)");
    tu_close(r.q_m, want, 1e-9, "zenith q (m)");
    tu_close(r.tau_rad, 0.0, 1e-15, "zenith tau");
    tu_close(r.p_m, 0.0, 1e-6, "zenith p");
}

/* flat Earth (radius 1e15 m): n0 cos(el) = n_top cos(theta_top), tau =
 * el - theta_top exactly */
static void
test_trace_flat_earth(void **s)
{
    static const double e_deg[4] = {3.0, 5.0, 20.0, 60.0};
    sc_refr_model m = model(320.0, 7350.0, 1e15);
    double n0 = 1.0 + 320e-6, nt = 1.0 + 320e-6 * exp(-SC_REFR_TOP_M / 7350.0);
    int k;
    (void)s;
    for (k = 0; k < 4; k++) {
        sc_refr_ray r;
        double e = e_deg[k] * SC_DEG_RAD, th = acos(n0 * cos(e) / nt);
        assert_int_equal(sc_refr_trace(&m, e, &r), SC_OK);
        /* on a 1e15 m sphere the local elevation grows along the ray by
         * the central angle, < 2e-9 rad at 3 deg (100 km / tan 3 deg /
         * 1e15), changing cot(theta) by < 4e-8 relative: < 3e-10 rad of
         * the 6.5 mrad bending.  Tolerance 5e-10 */
        tu_close(r.tau_rad, e - th, 5e-10, "flat-Earth tau");
    }
}

/*
 * The second method: the ray equation d(n t)/ds = grad n in Cartesian
 * coordinates (x along the azimuth, y up from the Earth's centre), RK4 at
 * 10 m, the last step shortened by bisection to land on the top; the
 * electrical path L = int n ds alongside.
 */
typedef struct {
    double m_n0, m_h, m_r0;
} ode_model;

static void
ode_rhs(const ode_model *om, const double y[5], double f[5])
{
    double rho = hypot(y[0], y[1]);
    double nu = 1e-6 * om->m_n0 * exp(-(rho - om->m_r0) / om->m_h), n = 1.0 + nu;
    double dn = -nu / om->m_h;
    f[0] = y[2] / n;
    f[1] = y[3] / n;
    f[2] = dn * y[0] / rho;
    f[3] = dn * y[1] / rho;
    f[4] = n;
}

static void
rk4(const ode_model *om, double y[5], double h)
{
    double k1[5], k2[5], k3[5], k4[5], t[5];
    int i;
    ode_rhs(om, y, k1);
    for (i = 0; i < 5; i++) t[i] = y[i] + 0.5 * h * k1[i];
    ode_rhs(om, t, k2);
    for (i = 0; i < 5; i++) t[i] = y[i] + 0.5 * h * k2[i];
    ode_rhs(om, t, k3);
    for (i = 0; i < 5; i++) t[i] = y[i] + h * k3[i];
    ode_rhs(om, t, k4);
    for (i = 0; i < 5; i++) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static void
ode_trace(const ode_model *om, double el, double *tau, double *p, double *q, double *exc)
{
    double n0 = 1.0 + 1e-6 * om->m_n0, rt = om->m_r0 + SC_REFR_TOP_M, h = 10.0, s = 0.0;
    double y[5] = {0.0, om->m_r0, n0 * cos(el), n0 * sin(el), 0.0}, a, lam, px, py;
    for (;;) {
        double z[5];
        memcpy(z, y, sizeof z);
        rk4(om, z, h);
        if (hypot(z[0], z[1]) >= rt)
            break;
        memcpy(y, z, sizeof y);
        s += h;
    }
    {
        double lo = 0.0, hi = h;
        while (hi - lo > 1e-7) {
            double mid = 0.5 * (lo + hi), z[5];
            memcpy(z, y, sizeof z);
            rk4(om, z, mid);
            if (hypot(z[0], z[1]) >= rt)
                hi = mid;
            else
                lo = mid;
        }
        rk4(om, y, lo);
        s += lo;
    }
    a = atan2(y[3], y[2]);
    px = y[0];
    py = y[1] - om->m_r0;
    lam = px * cos(a) + py * sin(a);
    *tau = el - a;
    *p = -px * sin(a) + py * cos(a);
    *q = y[4] - lam;
    *exc = y[4] - s;
}

static void
test_trace_vs_ray_equation(void **s)
{
    static const double e_deg[4] = {3.0, 5.0, 10.0, 30.0};
    ode_model om = {319.0, 7350.0, 6371050.0};
    sc_refr_model m = model(om.m_n0, om.m_h, om.m_r0);
    int k;
    (void)s;
    for (k = 0; k < 4; k++) {
        double e = e_deg[k] * SC_DEG_RAD, tau, p, q, exc;
        sc_refr_ray r;
        assert_int_equal(sc_refr_trace(&m, e, &r), SC_OK);
        ode_trace(&om, e, &tau, &p, &q, &exc);
        printf("  %4.1f deg: tau %.9e / %.9e rad, p %.6f / %.6f m, q %.6f / %.6f m\n",
               e_deg[k], r.tau_rad, tau, r.p_m, p, q, r.q_m);
        /* RK4 at 10 m on a path of up to 1400 km: its own error and the
         * rounding of 1e5 steps (1e-16 * 6e6 m each) are below 1e-5 m of
         * position and 1e-11 rad of direction; the bisection lands within
         * 1e-7 m.  Tolerances: 1e-10 rad, 1e-3 m in p (the offset of a
         * line from a point 1000 km away, rounding 1e-4 m), 1e-4 m in q */
        tu_close(r.tau_rad, tau, 1e-10, "tau vs the ray equation");
        tu_close(r.p_m, p, 1e-3, "p vs the ray equation");
        tu_close(r.q_m, q, 1e-4, "q vs the ray equation");
        tu_close(r.excess_m, exc, 1e-4, "excess vs the ray equation");
        /* the classical integral -int n'/n cot(theta) dh, same quadrature
         * nodes but another integrand: 1e-10 rad */
        tu_close(r.tau_direct_rad, r.tau_rad, 1e-10, "tau vs the bending integral");
    }
}

/* P.834's formula is a fit to ray tracing through average atmospheres:
 * against the exponential N0 315, H 7.35 km (P.453's reference) it is
 * within 6 % at 5 and 10 deg (measured +2.3 %, -5.1 %); above it falls
 * off too fast (printed: the documented mismatch) */
static void
test_p834_vs_ray(void **s)
{
    static const double e_deg[6] = {5, 10, 20, 30, 45, 70};
    sc_refr_model m = model(315.0, 7350.0, 6371000.0);
    int k;
    (void)s;
    for (k = 0; k < 6; k++) {
        double e = e_deg[k] * SC_DEG_RAD, t834;
        sc_refr_ray r;
        assert_int_equal(sc_refr_trace(&m, e, &r), SC_OK);
        assert_int_equal(sc_refr_p834_bending(e, 0.0, &t834), SC_OK);
        printf("  %2.0f deg: ray %.4f mrad, P.834 %.4f mrad, difference %+.4f mrad\n",
               e_deg[k], r.tau_rad * 1e3, t834 * 1e3, (t834 - r.tau_rad) * 1e3);
        if (e_deg[k] <= 10.0)
            tu_close_rel(t834, r.tau_rad, 0.06, 0.0, "P.834 vs ray trace");
    }
}

/* the table against direct traces: forward by the trace and a fixed point,
 * back by the interpolated table; 3.1 .. 89.9 deg, 800 .. 3000 km */
static void
test_table_round_trip(void **s)
{
    static sc_refr_table t;
    sc_refr_atmos a;
    double emax = 0.0, rmax = 0.0, e;
    (void)s;
    sc_refr_atmos_standard(&a);
    assert_int_equal(sc_refr_table_init(&a, &t), SC_OK);
    for (e = 3.1; e < 90.0; e += 0.37) {
        double rg = 800e3 + 2200e3 * (90.0 - e) / 90.0, ea, ra, eb, rb;
        assert_int_equal(sc_refr_forward(&t.model, e * SC_DEG_RAD, rg, &ea, &ra), SC_OK);
        assert_true(ea > e * SC_DEG_RAD && ra > rg);
        assert_int_equal(sc_refr_correct_ray(&t, ea, ra, &eb, &rb), SC_OK);
        emax = fabs(eb - e * SC_DEG_RAD) > emax ? fabs(eb - e * SC_DEG_RAD) : emax;
        rmax = fabs(rb - rg) > rmax ? fabs(rb - rg) : rmax;
    }
    printf("  table round trip: %.2e rad, %.2e m\n", emax, rmax);
    /* refraction.h: 1e-9 rad, 1e-5 m (measured 5.7e-10, 5.6e-6, largest
     * in the first table interval) */
    assert_true(emax < 1e-9);
    assert_true(rmax < 1e-5);
    {
        double eb, rb;
        assert_int_equal(sc_refr_correct_ray(&t, 2.0 * SC_DEG_RAD, 2e6, &eb, &rb), SC_EDOMAIN);
        assert_int_equal(sc_refr_correct_ray(&t, NAN, 2e6, &eb, &rb), SC_EINVAL);
        assert_int_equal(sc_refr_forward(&t.model, 2.0 * SC_DEG_RAD, 2e6, &eb, &rb), SC_EINVAL);
    }
}

/* 40.3 TEC / f^2: 10 TECU at 5.6 GHz: 40.3e17 / 3.136e19 = 0.128508 m at
 * the zenith (by hand); thin-shell mapping at 10 deg */
static void
test_iono(void **s)
{
    double d, sz;
    (void)s;
    assert_int_equal(sc_refr_iono_delay(10.0, 5.6e9, 0.5 * SC_PI, 350e3, 6371e3, &d), SC_OK);
    tu_close(d, 0.128508, 1e-6, "zenith iono delay");
    assert_int_equal(sc_refr_iono_delay(10.0, 5.6e9, 10.0 * SC_DEG_RAD, 350e3, 6371e3, &d), SC_OK);
    sz = 6371.0 * cos(10.0 * SC_DEG_RAD) / 6721.0;
    tu_close(d, 0.128508 / sqrt(1.0 - sz * sz), 1e-6, "iono delay at 10 deg");
    assert_int_equal(sc_refr_iono_delay(-1.0, 5.6e9, 1.0, 350e3, 6371e3, &d), SC_EINVAL);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_p834_published),
        cmocka_unit_test(test_saastamoinen_zenith),
        cmocka_unit_test(test_vapour_and_refractivity),
        cmocka_unit_test(test_trace_zenith),
        cmocka_unit_test(test_trace_flat_earth),
        cmocka_unit_test(test_trace_vs_ray_equation),
        cmocka_unit_test(test_p834_vs_ray),
        cmocka_unit_test(test_table_round_trip),
        cmocka_unit_test(test_iono),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
