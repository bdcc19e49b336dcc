/*
 * test_estimate.c - the single-arc estimator on simulated passes.
 *
 * The simulator (lib/sim.c) uses the same observation model with tighter
 * integrator settings (RKF78 rel 1e-13, abs 1e-7 m, 30 s) than the
 * estimator (RKF78 rel 1e-12, abs 1e-6 m, 60 s), so a noise-free solve is
 * not an inverse crime: what is left is integration and interpolation
 * error, below 1e-5 m over a pass.
 *
 * Scenario (the seed's): an 800 km near-polar LEO (the orbit of the
 * independent Orekit pass in tests/data) seen from 40 N 116 E, 10 Hz,
 * 5-degree mask; the seed's three Table 1 bias cases.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "testutil.h"
#include "selfcal/selfcal.h"
#include "selfcal/estimate.h"

#define MAX_OBS 12000
#define NODES 2048

static sc_obs g_obs[MAX_OBS];
static sc_traj_node g_nodes[NODES];
static sc_gravity_field g_field;

typedef struct {
    sc_station st;
    sc_iframe fr_sim, fr_est;
    sc_force_model fm_sim, fm_est;
    int first, n;             /* the pass inside g_obs */
    double max_el;
} scenario;

/* gravity: 0 = J2..J6, 1 = 20x20 + Sun + Moon */
static void
setup_force(sc_force_model *fm, const sc_iframe *fr, int full, double t0, double t1)
{
    sc_force_defaults(fm);
    fm->frame = fr;
    if (full) {
        fm->kind = SC_GRAV_FIELD;
        fm->field = &g_field;
        fm->field_nmax = fm->field_mmax = 20;
        fm->third_body = SC_THIRD_SUN | SC_THIRD_MOON;
    } else {
        fm->kind = SC_GRAV_ZONAL;
        fm->zonal_nmax = 6;
    }
    assert_int_equal(sc_force_init(fm, t0, t1), SC_OK);
}

static void
simulate(scenario *sc, const double bias[3], const double sigma[3],
         unsigned long seed, int full)
{
    static sc_sim_pass passes[8];
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD,
                             346.09502 * SC_DEG_RAD, 90.0 * SC_DEG_RAD,
                             287.574175 * SC_DEG_RAD};
    sc_sim_config cfg;
    sc_epoch t0;
    int n_out = 0, n_pass = 0, i, best = 0;

    assert_int_equal(sc_gravity_field_eigen6s(&g_field, 20), SC_OK);
    assert_int_equal(sc_station_init(&sc->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD,
                                     50.0, 0.0, 0.0), SC_OK);
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&sc->fr_sim, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA,
                               0.0, 1000.0) >= 0);
    setup_force(&sc->fm_sim, &sc->fr_sim, full, 0.0, 1000.0);
    sc_sim_defaults(&cfg);
    {
        /* the elements are GCRS (EME2000 in the Orekit header): turn the
         * state into the instant inertial frame, r_I = C(T0) r_GCRS */
        double xg[6], c0[3][3];
        int a, k;
        assert_int_equal(sc_kepler_to_state(full ? g_field.gm_m3_s2 : SC_WGS84_GM_M3_S2,
                                            &el, xg), SC_OK);
        sc_iframe_gcrs_matrix(&sc->fr_sim, c0);
        for (a = 0; a < 3; a++) {
            cfg.x0[a] = cfg.x0[3 + a] = 0.0;
            for (k = 0; k < 3; k++) {
                cfg.x0[a] += c0[a][k] * xg[k];
                cfg.x0[3 + a] += c0[a][k] * xg[3 + k];
            }
        }
    }
    cfg.bias_range_m = bias[0];
    cfg.bias_az_rad = bias[1];
    cfg.bias_el_rad = bias[2];
    cfg.sigma_range_m = sigma[0];
    cfg.sigma_az_rad = sigma[1];
    cfg.sigma_el_rad = sigma[2];
    cfg.seed = seed;
    cfg.rate_hz = 10.0;
    cfg.mask_rad = 5.0 * SC_DEG_RAD;
    cfg.span_s = 1000.0;
    assert_int_equal(sc_sim_run(&cfg, &sc->st, &sc->fr_sim, &sc->fm_sim, g_nodes, NODES,
                                g_obs, MAX_OBS, &n_out, passes, 8, &n_pass), SC_OK);
    assert_true(n_pass >= 1);
    for (i = 1; i < n_pass; i++)
        if (passes[i].max_el_rad > passes[best].max_el_rad)
            best = i;
    sc->first = passes[best].first;
    sc->n = passes[best].n;
    sc->max_el = passes[best].max_el_rad;
    assert_true(sc->max_el > 60.0 * SC_DEG_RAD); /* the 70-degree pass */
    {
        /* estimator frame at mid-pass */
        sc_epoch tm = sc_time_add(g_obs[sc->first].t,
                                  0.5 * sc_time_diff(g_obs[sc->first + sc->n - 1].t,
                                                     g_obs[sc->first].t));
        double span = sc_time_diff(g_obs[sc->first + sc->n - 1].t, tm) + 10.0;
        assert_true(sc_iframe_init(&sc->fr_est, NULL, tm, 0.0, 0.0, 0.0, SC_IFRAME_ERFA,
                                   -span, span) >= 0);
        setup_force(&sc->fm_est, &sc->fr_est, full, -span, span);
    }
}

static int
solve(scenario *sc, sc_est_config *ec, sc_est_result *res)
{
    ec->force = &sc->fm_est;
    return sc_estimate(ec, &sc->st, &sc->fr_est, g_obs + sc->first, sc->n, NULL,
                       g_nodes, NODES, NULL, res);
}

static void
noise_free_case(double r0, double e0_mrad, double a0_mrad, int full,
                double tol_r, double tol_ang)
{
    static scenario sc;
    sc_est_config ec;
    sc_est_result res;
    double bias[3] = {r0, a0_mrad * 1e-3, e0_mrad * 1e-3}, zero[3] = {0, 0, 0};
    int st;

    simulate(&sc, bias, zero, 1, full);
    sc_est_defaults(&ec);
    st = solve(&sc, &ec, &res);
    printf("  %s: n %d, iter %d, R0 err %.3e m, A0 err %.3e mrad, E0 err %.3e mrad, "
           "rms %.2e m %.2e %.2e rad, rcond %.1e\n",
           full ? "20x20+Sun+Moon" : "J2..J6", sc.n, res.iterations,
           res.bias[0] - r0, (res.bias[1] - bias[1]) * 1e3,
           (res.bias[2] - bias[2]) * 1e3, res.rms[0], res.rms[1], res.rms[2], res.rcond);
    assert_int_equal(st, SC_OK);
    assert_true(res.converged);
    tu_close(res.bias[0], r0, tol_r, "R0 (m)");
    tu_close(res.bias[1], bias[1], tol_ang, "A0 (rad)");
    tu_close(res.bias[2], bias[2], tol_ang, "E0 (rad)");
    assert_int_equal(res.n_edited[0] + res.n_edited[1] + res.n_edited[2], 0);
}

/*
 * Issue targets: J2..J6 in both, within 0.1 mm and 1e-6 mrad (1e-9 rad);
 * full field + Sun + Moon in both, within 1 cm and 1e-4 mrad.
 */
static void test_table1_case1_j6(void **s) { (void)s; noise_free_case(210, -21, 11, 0, 1e-4, 1e-9); }
static void test_table1_case2_j6(void **s) { (void)s; noise_free_case(810, -21, 11, 0, 1e-4, 1e-9); }
static void test_table1_case3_j6(void **s) { (void)s; noise_free_case(500, 21, 14, 0, 1e-4, 1e-9); }
static void test_table1_case1_full(void **s) { (void)s; noise_free_case(210, -21, 11, 1, 1e-2, 1e-7); }
static void test_table1_case2_full(void **s) { (void)s; noise_free_case(810, -21, 11, 1, 1e-2, 1e-7); }
static void test_table1_case3_full(void **s) { (void)s; noise_free_case(500, 21, 14, 1, 1e-2, 1e-7); }

/*
 * The two-body analytic model on a real-like pass (simulated with the
 * 20x20 field, Sun and Moon): what model error it leaves.  Expected:
 * 100 to 300 m of misfit and azimuth-bias errors of ~100 mrad.  The test
 * records the numbers (printed; README quotes them) and asserts that they
 * are of that size: a two-body fit good to metres would mean the simulator
 * lost its perturbations.
 */
/*
 * The pole rule (sc_estimate note 5): within 0.57 deg of either pole the
 * azimuth zero is refused with SC_ESINGULAR and its reason, north and
 * south alike, before any solve (before it, the same near-pole pass gave
 * rc 4 at +89.95 deg and rc 0 with sigma A0 122 mrad at -89.95 deg, by
 * the rounding of rcond); 0.1 deg farther out the rule does not apply.
 */
static void
test_pole_rule(void **s)
{
    static scenario sc;
    static const double lat_deg[4] = {89.7, -89.7, 89.99, -90.0 + 1e-9};
    const double bias[3] = {210.0, 11e-3, -21e-3}, sigma[3] = {5.0, 0.14e-3, 0.14e-3};
    sc_est_config ec;
    sc_est_result res;
    int i;
    (void)s;
    simulate(&sc, bias, sigma, 1, 0);
    for (i = 0; i < 4; i++) {
        assert_int_equal(sc_station_init(&sc.st, lat_deg[i] * SC_DEG_RAD, 116.0 * SC_DEG_RAD,
                                         50.0, 0.0, 0.0), SC_OK);
        sc_est_defaults(&ec);
        assert_int_equal(solve(&sc, &ec, &res), SC_ESINGULAR);
        assert_non_null(strstr(res.why, "pole"));
        assert_int_equal(res.iterations, 0);
    }
    printf("  %+.2f .. %+.9f deg: %s\n", lat_deg[0], lat_deg[3], res.why);
    /* the rule's edge: cos(lat) = 0.01 at 89.427 deg; 89.3 is outside it (the
     * pass, simulated from 40 N, then fits badly or not at all, but not by
     * this rule), a deflection of the vertical moving 89.3 inside it is
     * refused */
    for (i = -1; i <= 1; i += 2) {
        assert_int_equal(sc_station_init(&sc.st, i * 89.3 * SC_DEG_RAD, 116.0 * SC_DEG_RAD,
                                         50.0, 0.0, 0.0), SC_OK);
        sc_est_defaults(&ec);
        (void)solve(&sc, &ec, &res);
        assert_true(res.why == NULL || strstr(res.why, "pole") == NULL);
        assert_int_equal(sc_station_init(&sc.st, i * 89.3 * SC_DEG_RAD, 116.0 * SC_DEG_RAD,
                                         50.0, i * 0.2 * SC_DEG_RAD, 0.0), SC_OK);
        sc_est_defaults(&ec);
        assert_int_equal(solve(&sc, &ec, &res), SC_ESINGULAR);
        assert_non_null(strstr(res.why, "pole"));
    }
}

static void
test_two_body_model_error(void **s)
{
    static scenario sc;
    sc_est_config ec;
    sc_est_result res;
    double bias[3] = {210.0, 11e-3, -21e-3}, zero[3] = {0, 0, 0};
    int st;
    (void)s;
    simulate(&sc, bias, zero, 1, 1);
    sc_est_defaults(&ec);
    ec.prop.method = SC_PROP_TWO_BODY;
    ec.prop.gm_m3_s2 = g_field.gm_m3_s2;
    ec.edit_k = 0.0; /* a model error is not an outlier: keep every point */
    st = solve(&sc, &ec, &res);
    printf("  two-body on 20x20+Sun+Moon data: status %d, rms %.1f m, %.3f mrad, %.3f mrad;"
           " bias errors %+.1f m, %+.2f mrad, %+.3f mrad\n", st, res.rms[0],
           res.rms[1] * 1e3, res.rms[2] * 1e3, res.bias[0] - bias[0],
           (res.bias[1] - bias[1]) * 1e3, (res.bias[2] - bias[2]) * 1e3);
    assert_int_equal(st, SC_OK);
    assert_true(res.rms[0] > 1.0 || res.rms[1] > 1e-5 || res.rms[2] > 1e-5);
    assert_true(fabs(res.bias[0] - bias[0]) > 1.0 || fabs(res.bias[1] - bias[1]) > 1e-4);
}

/*
 * A prior on the state (estimate.h note 6), two ways.
 * (1) Information added: the noisy seed pass solved alone gives x, C0;
 *     solved again with a prior centred on that x with covariance P (RTN
 *     100 / 500 / 150 m, 0.1 / 0.5 / 0.15 m/s), the least-squares point
 *     is the same (the prior's gradient is zero there; only the
 *     linearisation's second order moves it: 1e-3 sigma allowed, measured
 *     below 1e-5) and the covariance is (C0^-1 + [P^-1 0; 0 0])^-1,
 *     computed here from C0 by GSL's LU (an independent route): the
 *     sigmas of R0, A0, E0 to 1e-6 relative (the two inverses' rounding
 *     in a matrix of condition ~1e12 after scaling: ~1e-8 seen).
 * (2) A fresh TLE-class prior at the true orbit (the noise-free pass's
 *     solution, within 0.1 mm of the simulated one): A0's sigma falls
 *     from ~0.26 mrad to ~0.02 (the TLE prior of issue 17: 0.259 ->
 *     0.020), and every bias stays within 3 sigma of the truth.
 * And a covariance that is not positive definite is refused.
 */
static void
test_state_prior(void **s)
{
    static scenario sc;
    const double bias[3] = {210.0, 11e-3, -21e-3}, sigma[3] = {5.0, 0.14e-3, 0.14e-3};
    const double zero[3] = {0, 0, 0};
    const double sp[3] = {100.0, 500.0, 150.0}, sv[3] = {0.1, 0.5, 0.15};
    sc_est_config ec;
    sc_est_result r0, r1;
    double x_true[6], info[9][9], cinv[9][9];
    gsl_matrix *m = gsl_matrix_alloc(9, 9), *mi = gsl_matrix_alloc(9, 9);
    gsl_permutation *pm = gsl_permutation_alloc(9);
    int i, j, sg;
    (void)s;
    /* the truth at T0: the noise-free pass's own solution */
    simulate(&sc, bias, zero, 1, 0);
    sc_est_defaults(&ec);
    assert_int_equal(solve(&sc, &ec, &r0), SC_OK);
    memcpy(x_true, r0.x0, sizeof x_true);

    simulate(&sc, bias, sigma, 7, 0);
    sc_est_defaults(&ec);
    assert_int_equal(solve(&sc, &ec, &r0), SC_OK);
    /* (1) */
    ec.state_prior = 1;
    memcpy(ec.state_prior_x, r0.x0, sizeof ec.state_prior_x);
    assert_int_equal(sc_est_rtn_cov(r0.x0, sp, sv, ec.state_prior_cov), SC_OK);
    assert_int_equal(solve(&sc, &ec, &r1), SC_OK);
    for (i = 0; i < 9; i++)
        for (j = 0; j < 9; j++)
            gsl_matrix_set(m, i, j, r0.cov[i][j]);
    gsl_linalg_LU_decomp(m, pm, &sg);
    gsl_linalg_LU_invert(m, pm, mi);
    for (i = 0; i < 9; i++)
        for (j = 0; j < 9; j++)
            info[i][j] = gsl_matrix_get(mi, i, j);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            gsl_matrix_set(m, i, j, ec.state_prior_cov[i][j]);
    gsl_matrix_view p6 = gsl_matrix_submatrix(m, 0, 0, 6, 6);
    gsl_matrix_view q6 = gsl_matrix_submatrix(mi, 0, 0, 6, 6);
    gsl_permutation *p6p = gsl_permutation_alloc(6);
    gsl_linalg_LU_decomp(&p6.matrix, p6p, &sg);
    gsl_linalg_LU_invert(&p6.matrix, p6p, &q6.matrix);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            info[i][j] += gsl_matrix_get(mi, i, j);
    for (i = 0; i < 9; i++)
        for (j = 0; j < 9; j++)
            gsl_matrix_set(m, i, j, info[i][j]);
    gsl_linalg_LU_decomp(m, pm, &sg);
    gsl_linalg_LU_invert(m, pm, mi);
    for (i = 0; i < 9; i++)
        for (j = 0; j < 9; j++)
            cinv[i][j] = gsl_matrix_get(mi, i, j);
    printf("  prior at the solution: A0 sigma %.4f -> %.4f mrad (predicted %.4f), "
           "R0 %.2f -> %.2f m; A0 moved %.2e sigma\n", r0.sigma[7] * 1e3, r1.sigma[7] * 1e3,
           sqrt(cinv[7][7]) * 1e3, r0.sigma[6], r1.sigma[6],
           (r1.bias[1] - r0.bias[1]) / r1.sigma[7]);
    for (i = 6; i < 9; i++) {
        tu_close_rel(r1.sigma[i], sqrt(cinv[i][i]), 1e-6, 0.0, "sigma with the prior");
        tu_close(r1.bias[i - 6], r0.bias[i - 6], 1e-3 * r1.sigma[i], "bias with a centred prior");
    }
    /* (2) */
    memcpy(ec.state_prior_x, x_true, sizeof ec.state_prior_x);
    assert_int_equal(sc_est_rtn_cov(x_true, sp, sv, ec.state_prior_cov), SC_OK);
    assert_int_equal(solve(&sc, &ec, &r1), SC_OK);
    printf("  TLE-class prior at the truth: A0 sigma %.4f -> %.4f mrad, error %+.2f sigma; "
           "R0 sigma %.2f -> %.2f m, error %+.2f sigma; E0 error %+.2f sigma\n",
           r0.sigma[7] * 1e3, r1.sigma[7] * 1e3, (r1.bias[1] - bias[1]) / r1.sigma[7],
           r0.sigma[6], r1.sigma[6], (r1.bias[0] - bias[0]) / r1.sigma[6],
           (r1.bias[2] - bias[2]) / r1.sigma[8]);
    assert_true(r0.sigma[7] > 0.15e-3 && r1.sigma[7] < 0.04e-3);
    for (i = 0; i < 3; i++)
        assert_true(fabs(r1.bias[i] - bias[i]) < 3.0 * r1.sigma[6 + i]);
    /* not positive definite */
    ec.state_prior_cov[2][2] = -1.0;
    assert_int_equal(solve(&sc, &ec, &r1), SC_EINVAL);
    assert_non_null(strstr(r1.why, "positive definite"));
    gsl_permutation_free(p6p);
    gsl_permutation_free(pm);
    gsl_matrix_free(m);
    gsl_matrix_free(mi);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table1_case1_j6),
        cmocka_unit_test(test_table1_case2_j6),
        cmocka_unit_test(test_table1_case3_j6),
        cmocka_unit_test(test_table1_case1_full),
        cmocka_unit_test(test_table1_case2_full),
        cmocka_unit_test(test_table1_case3_full),
        cmocka_unit_test(test_two_body_model_error),
        cmocka_unit_test(test_pole_rule),
        cmocka_unit_test(test_state_prior),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
