/*
 * test_orbit_j2.c - the propagators with the real force model
 * (sc_force_accel_cb, lib/force.c) truncated to J2:
 * - the secular drift of the right ascension of the ascending node over
 *   one day against the first-order analytic rate
 *   dOmega/dt = -3/2 n J2 (Re/p)^2 cos i  (Kozai 1959, AJ 64, 367;
 *   Vallado 2013, ch. 9), for two inclinations;
 * - the STM carried through the force model's own partials against
 *   central finite differences of the propagation.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "selfcal/selfcal.h"
#include "testutil.h"

#define CAP 4000
#define DAY_S 86400.0

/* a ZONAL model truncated to J2, no frame: the rotation axis is the
 * inertial z axis (force.h), so the node regresses about z */
static void
j2_model(sc_force_model *fm)
{
    sc_force_defaults(fm);
    fm->kind = SC_GRAV_ZONAL;
    fm->zonal_nmax = 2;
    fm->frame = NULL;
    assert_int_equal(sc_force_init(fm, -DAY_S, 2.0 * DAY_S), SC_OK);
}

static sc_kepler_elements
leo(double inc_deg)
{
    sc_kepler_elements el = {SC_WGS84_A_M + 800e3, 0.001, 0.0, 0.3, 0.7, 0.2};
    el.i_rad = inc_deg * SC_DEG_RAD;
    return el;
}

/* time of z = 0 (ascending) in [t0, t1] by bisection on the dense output,
 * to 1e-7 s (the node then moves < 1 mm along the orbit) */
static double
node_time(const sc_traj *tr, double t0, double t1)
{
    double x[6];
    while (t1 - t0 > 1e-7) {
        double tm = 0.5 * (t0 + t1);
        assert_int_equal(sc_traj_eval(tr, tm, x, NULL), SC_OK);
        if (x[2] < 0.0)
            t0 = tm;
        else
            t1 = tm;
    }
    return 0.5 * (t0 + t1);
}

/* least-squares slope of y(t) */
static double
slope(const double *t, const double *y, int n)
{
    double st = 0, sy = 0, stt = 0, sty = 0;
    int k;
    for (k = 0; k < n; k++) {
        st += t[k];
        sy += y[k];
        stt += t[k] * t[k];
        sty += t[k] * y[k];
    }
    return (n * sty - st * sy) / (n * stt - st * st);
}

/*
 * One day with RKF78 at the library defaults.  The osculating RAAN is
 * sampled at each ascending node crossing: its short-period J2 terms
 * depend on the argument of latitude u, which is 0 there every time, so
 * they cancel from the slope (what remains varies with e ~ 1e-3 times the
 * slow perigee drift).  The rate uses mean elements: time averages of the
 * osculating a, e, i over the integer number of revolutions between the
 * first and last crossing (first-order short-period terms average out).
 * Tolerance 1% (the requirement); neglected: J2^2 terms and the second-
 * order difference between averaged and mean elements, both ~J2 = 1e-3
 * relative.  The measured relative difference is printed.
 */
static void
check_raan_rate(double inc_deg)
{
    sc_force_model fm;
    sc_prop_config pc;
    sc_traj tr;
    sc_traj_node *buf = malloc(sizeof(sc_traj_node) * CAP);
    sc_kepler_elements el0 = leo(inc_deg), el;
    double x0[6], x[6], tn[40], om[40], sa = 0, se = 0, si = 0, p, n, rate, fit, ends;
    int i, k, nn = 0, ns = 0;
    assert_non_null(buf);
    j2_model(&fm);
    assert_int_equal(sc_kepler_to_state(fm.gm_m3_s2, &el0, x0), SC_OK);
    sc_prop_defaults(&pc);
    pc.with_stm = 0;
    assert_int_equal(sc_traj_init(&tr, buf, CAP), SC_OK);
    assert_int_equal(sc_propagate(&pc, sc_force_accel_cb, &fm, x0, 0.0, 0.0, DAY_S, &tr),
                     SC_OK);
    for (i = 0; i + 1 < tr.n && nn < 40; i++) {
        if (tr.node[i].x[2] < 0.0 && tr.node[i + 1].x[2] >= 0.0) {
            tn[nn] = node_time(&tr, tr.node[i].t_s, tr.node[i + 1].t_s);
            assert_int_equal(sc_traj_eval(&tr, tn[nn], x, NULL), SC_OK);
            assert_int_equal(sc_kepler_from_state(fm.gm_m3_s2, x, &el), SC_OK);
            om[nn] = el.raan_rad;
            if (nn > 0)  /* unwrap across 0 / 2 pi */
                om[nn] += SC_2PI * round((om[nn - 1] - om[nn]) / SC_2PI);
            nn++;
        }
    }
    assert_true(nn >= 13);
    for (k = 0; k < 20000; k++) {
        double t = tn[0] + (tn[nn - 1] - tn[0]) * (k + 0.5) / 20000.0;
        assert_int_equal(sc_traj_eval(&tr, t, x, NULL), SC_OK);
        assert_int_equal(sc_kepler_from_state(fm.gm_m3_s2, x, &el), SC_OK);
        sa += el.a_m;
        se += el.e;
        si += el.i_rad;
        ns++;
    }
    sa /= ns;
    se /= ns;
    si /= ns;
    p = sa * (1.0 - se * se);
    n = sqrt(fm.gm_m3_s2 / (sa * sa * sa));
    rate = -1.5 * n * fm.j[2] * (fm.re_m / p) * (fm.re_m / p) * cos(si);
    fit = slope(tn, om, nn);
    ends = (om[nn - 1] - om[0]) / (tn[nn - 1] - tn[0]);
    print_message("  i = %.1f deg: %d node crossings; dOmega/dt fit %.6e, ends %.6e, "
                  "analytic %.6e rad/s (%.4f deg/day); rel. diff %.2e, %.2e\n",
                  inc_deg, nn, fit, ends, rate, rate * DAY_S / SC_DEG_RAD,
                  fit / rate - 1.0, ends / rate - 1.0);
    tu_close(fit / rate, 1.0, 0.01, "RAAN rate (line fit) / analytic J2 rate");
    tu_close(ends / rate, 1.0, 0.01, "RAAN rate (first to last node) / analytic J2 rate");
    free(buf);
}

static void
test_raan_j2(void **state)
{
    (void)state;
    check_raan_rate(98.0);
    check_raan_rate(51.6);
}

/* STM through the force model's partials vs central differences of the
 * propagated state (steps 1 m, 1 mm/s: see test_orbit.c, stm_fd), over one
 * revolution with RKF78 defaults; 1e-6 relative in the natural units */
static void
prop_end(sc_force_model *fm, const sc_prop_config *pc, const double x0[6], double t,
         sc_traj *tr, double x[6])
{
    assert_int_equal(sc_propagate(pc, sc_force_accel_cb, fm, x0, 0.0, 0.0, t, tr), SC_OK);
    memcpy(x, tr->node[tr->n - 1].x, 6 * sizeof(double));
}

static void
test_stm_j2_fd(void **state)
{
    sc_force_model fm;
    sc_prop_config pc;
    sc_traj tr;
    sc_traj_node *buf = malloc(sizeof(sc_traj_node) * CAP);
    sc_kepler_elements el0 = leo(98.0);
    double x0[6], xp[6], xm[6], yp[6], ym[6], x[6], phi[6][6], fd[6][6];
    double t, r0, tau, md = 0.0, mx = 0.0;
    int i, j;
    (void)state;
    assert_non_null(buf);
    j2_model(&fm);
    assert_int_equal(sc_kepler_to_state(fm.gm_m3_s2, &el0, x0), SC_OK);
    t = SC_2PI * sqrt(pow(el0.a_m, 3) / fm.gm_m3_s2);
    assert_int_equal(sc_traj_init(&tr, buf, CAP), SC_OK);
    sc_prop_defaults(&pc);
    pc.with_stm = 0;
    for (j = 0; j < 6; j++) {
        double d = j < 3 ? 1.0 : 1e-3;
        memcpy(xp, x0, sizeof xp);
        memcpy(xm, x0, sizeof xm);
        xp[j] += d;
        xm[j] -= d;
        prop_end(&fm, &pc, xp, t, &tr, yp);
        prop_end(&fm, &pc, xm, t, &tr, ym);
        for (i = 0; i < 6; i++)
            fd[i][j] = (yp[i] - ym[i]) / (2.0 * d);
    }
    pc.with_stm = 1;
    assert_int_equal(sc_propagate(&pc, sc_force_accel_cb, &fm, x0, 0.0, 0.0, t, &tr), SC_OK);
    assert_int_equal(sc_traj_eval(&tr, t, x, phi), SC_OK);
    r0 = sqrt(x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2]);
    tau = sqrt(r0 * r0 * r0 / fm.gm_m3_s2);
    for (i = 0; i < 6; i++) {
        for (j = 0; j < 6; j++) {
            double s = (i < 3 && j >= 3) ? 1.0 / tau : (i >= 3 && j < 3) ? tau : 1.0;
            md = fmax(md, fabs(phi[i][j] - fd[i][j]) * s);
            mx = fmax(mx, fabs(fd[i][j]) * s);
        }
    }
    print_message("  J2 STM vs FD after one revolution: %.2e (rhs calls %d)\n", md / mx,
                  tr.n_rhs);
    tu_close(md / mx, 0.0, 1e-6, "J2 STM vs finite differences");
    free(buf);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_raan_j2),
        cmocka_unit_test(test_stm_j2_fd),
    };
    sc_gsl_quiet();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
