/*
 * test_reference_pass.c - the whole forward model (time, frames, the
 * EIGEN-6S 20x20 field with its time-variable terms at T0, Sun and Moon,
 * RKF78 propagation, two-way light time, az/el) against an independent
 * radar pass generated with Orekit 13.1.8
 * (tests/data/independent-pass-40n116e-lighttime.csv; origin in
 * tests/data/REFERENCE-ORIGIN.md).
 *
 * The truth state is taken from the header in ITRF (relative to the
 * rotating frame) at T0, so that UT1-UTC, which the header does not give,
 * drops out: at t = T0 the instant inertial frame coincides with ITRS, and
 * v_I = v_ITRS - Mdot(0) r.  Each observation minus the header's biases is
 * compared with sc_obs_predict at its reception tag.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "selfcal/selfcal.h"

#define PASS_FILE "data/independent-pass-40n116e-lighttime.csv"
#define MAX_OBS 8000
#define MAX_NODES 512

typedef struct {
    double t_s, range_m, az_rad, el_rad;
} ref_obs;

static ref_obs g_obs[MAX_OBS];
static sc_traj_node g_nodes[MAX_NODES];

/* value after "key:" in the '#' header, as up to 3 numbers */
static int
header_vec(const char *text, const char *key, double v[3])
{
    const char *p = strstr(text, key);
    if (!p)
        return -1;
    p += strlen(key);
    return sscanf(p, "%lf %lf %lf", &v[0], &v[1], &v[2]);
}

static int
load_pass(const char *text, sc_epoch *t0, int *n)
{
    const char *p = strstr(text, "\nutc,range_m,az_deg,el_deg\n");
    char iso[64];
    double r, a, e;
    sc_epoch t;
    if (!p || sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", t0) < 0)
        return -1;
    p = strchr(p + 1, '\n') + 1;
    *n = 0;
    while (*p && *n < MAX_OBS) {
        if (sscanf(p, "%63[^,],%lf,%lf,%lf", iso, &r, &a, &e) != 4)
            return -1;
        if (sc_time_from_iso(NULL, iso, &t) < 0)
            return -1;
        g_obs[*n].t_s = sc_time_diff(t, *t0);
        g_obs[*n].range_m = r;
        g_obs[*n].az_rad = a * SC_DEG_RAD;
        g_obs[*n].el_rad = e * SC_DEG_RAD;
        (*n)++;
        p = strchr(p, '\n');
        if (!p)
            break;
        p++;
    }
    return 0;
}

static void
test_forward_model(void **state)
{
    char *text = tu_read_file(PASS_FILE);
    sc_epoch t0;
    int n = 0, i, st;
    double xp[3], xv[3], x0[6], m[3][3], mdot[3][3];
    double lat = 40.0 * SC_DEG_RAD, lon = 116.0 * SC_DEG_RAD;
    double max_dr = 0, max_da = 0, max_de = 0;
    static sc_gravity_field field;
    sc_station stn;
    sc_iframe fr;
    sc_force_model fm;
    sc_prop_config pc;
    sc_traj tr;
    sc_obs_config oc;
    (void)state;

    assert_non_null(text);
    assert_int_equal(load_pass(text, &t0, &n), 0);
    assert_int_equal(n, 7525);
    assert_int_equal(header_vec(text, "truth_T0_ITRF_pos_m:", xp), 3);
    assert_int_equal(header_vec(text, "truth_T0_ITRF_vel_mps:", xv), 3);

    assert_int_equal(sc_station_init(&stn, lat, lon, 50.0, 0.0, 0.0), SC_OK);
    st = sc_iframe_init(&fr, NULL, t0, 0.0, 0.105079 * SC_ARCSEC_RAD,
                        0.389075 * SC_ARCSEC_RAD, SC_IFRAME_ERFA,
                        -100.0, 900.0);
    assert_true(st >= 0);
    assert_int_equal(sc_iframe_to_itrs(&fr, 0.0, m, mdot), SC_OK);
    for (i = 0; i < 3; i++) {
        x0[i] = xp[i];
        x0[3 + i] = xv[i] - (mdot[i][0] * xp[0] + mdot[i][1] * xp[1] + mdot[i][2] * xp[2]);
    }

    /* the generator froze EIGEN-6S's time-variable terms at T0 */
    assert_int_equal(sc_gravity_field_eigen6s_at(&field, 20, t0), SC_OK);
    sc_force_defaults(&fm);
    fm.kind = SC_GRAV_FIELD;
    fm.field = &field;
    fm.field_nmax = 20;
    fm.field_mmax = 20;
    fm.third_body = SC_THIRD_SUN | SC_THIRD_MOON;
    fm.frame = &fr;
    assert_int_equal(sc_force_init(&fm, -100.0, 900.0), SC_OK);

    sc_prop_defaults(&pc);
    pc.method = SC_PROP_RKF78;
    pc.rel_tol = 1e-13;
    pc.abs_tol_m = 1e-7;
    pc.max_step_s = 30.0;
    pc.with_stm = 0;
    assert_int_equal(sc_traj_init(&tr, g_nodes, MAX_NODES), SC_OK);
    assert_int_equal(sc_propagate(&pc, sc_force_accel_cb, &fm, x0, 0.0, 0.0,
                                  800.0, &tr), SC_OK);

    sc_obs_defaults(&oc);
    for (i = 0; i < n; i++) {
        sc_obs_pred p;
        double dr, da, de;
        assert_int_equal(sc_obs_predict(&oc, &stn, &fr, &tr, g_obs[i].t_s, 0, &p), SC_OK);
        dr = (g_obs[i].range_m - 100.0) - p.range_m;
        da = sc_wrap_pi((g_obs[i].az_rad - 5e-3) - p.az_rad) * cos(p.el_rad);
        de = (g_obs[i].el_rad + 3e-3) - p.el_rad;
        if (fabs(dr) > max_dr) max_dr = fabs(dr);
        if (fabs(da) > max_da) max_da = fabs(da);
        if (fabs(de) > max_de) max_de = fabs(de);
    }
    printf("reference pass, %d obs: max |dR| %.3e m, max |dA cosE| %.3e rad, "
           "max |dE| %.3e rad\n", n, max_dr, max_da, max_de);
    /*
     * Tolerances.  The file is written with 1e-6 m range and 1e-12 deg
     * (1.7e-14 rad) resolution, so rounding is negligible.  The two
     * implementations differ in the integrator (tolerance 1e-5 m there,
     * 1e-7 m here), the Sun/Moon ephemerides (DE-440 vs ERFA: the tidal
     * acceleration difference integrates to well under 1 mm over 800 s),
     * and the Earth-orientation details (Orekit's EOP nutation corrections
     * dX, dY are constant over the pass and cancel in C(t)C(T0)').  What is
     * left should be well under a millimetre.  The generator froze
     * EIGEN-6S's time-variable terms at T0, as sc_gravity_field_eigen6s_at
     * does here; the static field (gfct values, 2005) left 1.66e-3 m,
     * 8.3e-10 rad and 1.7e-9 rad (measured 2026-12-13), the C20 drift alone
     * being -2.6e-10.  Measured with the terms at T0 (2026-12-20):
     * 7.5e-5 m, 1.05e-10 rad, 5.6e-11 rad; moving the field's epoch by
     * half a day changes dR by 1e-6 m.  The bounds, 0.3 mm and 5e-10 rad
     * (1 mm at 2000 km), are four to nine times that, room for libm/ERFA
     * rounding across platforms, and below what the static field gives, so
     * that dropping the time-variable terms again fails here; they are far
     * below what the calibration targets tolerate (1 cm, 1e-4 mrad) and any
     * real model error (a missed light time is 25 m, the seed's frame
     * shortcut 2 cm, J2-only 0.2 m).
     */
    assert_true(max_dr < 3e-4);
    assert_true(max_da < 5e-10);
    assert_true(max_de < 5e-10);
    free(text);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forward_model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
