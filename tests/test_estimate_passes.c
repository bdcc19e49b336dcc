/*
 * test_estimate_passes.c - the estimator on other passes and bad ones.
 *
 * Geometry: the seed's orbit with its node shifted gives passes from 70 to
 * under 10 degrees of maximum elevation over the same radar.  From the
 * initial orbit of the pass itself (no TLE) the solve must converge for
 * every pass above 20 degrees, with the seed's biases and noise, and the
 * biases must come out within 4 formal sigmas (a failed convergence to a
 * wrong minimum would be off by thousands of sigmas).
 *
 * Bad passes (issue 3): too short, maximum elevation below 10 degrees,
 * constant observations, NaN, a 90-degree azimuth jump: each a clear
 * status with a reason, or a flagged result; never NaN in the result.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "scenario.h"
#include "selfcal/estimate.h"

#define NODES 2048

static sc_traj_node g_nodes[NODES];

static void
assert_no_nan(const sc_est_result *r)
{
    const double *d = (const double *)r->cov;
    size_t i;
    for (i = 0; i < sizeof(r->cov) / sizeof(double); i++)
        assert_false(isnan(d[i]));
    for (i = 0; i < 6; i++)
        assert_false(isnan(r->x0[i]));
    for (i = 0; i < 4; i++)
        assert_false(isnan(r->bias[i]) || isnan(r->bias_orbit_corr[i]));
    for (i = 0; i < 3; i++)
        assert_false(isnan(r->rms[i]) || isnan(r->mean[i]));
    for (i = 0; i < SC_NP_MAX; i++)
        assert_false(isnan(r->sigma[i]));
    assert_false(isnan(r->sigma0_sq) || isnan(r->rcond));
    assert_non_null(r->why);
}

static void
make_seeded(scenario *s, double raan_offset_deg, int noisy, unsigned long seed)
{
    scenario_defaults(s);
    s->seed = seed;
    s->raan_offset_deg = raan_offset_deg;
    s->bias[0] = 210.0;
    s->bias[1] = 11e-3;
    s->bias[2] = -21e-3;
    if (noisy) {
        s->sigma[0] = 5.0;
        s->sigma[1] = s->sigma[2] = 0.14e-3;
    }
    assert_int_equal(scenario_run(s), SC_OK);
}

static void
make(scenario *s, double raan_offset_deg, int noisy)
{
    make_seeded(s, raan_offset_deg, noisy, 1);
}

static int
solve(scenario *s, const sc_obs *obs, int n, sc_est_result *r)
{
    sc_est_config ec;
    int st;
    scenario_est_config(s, &ec);
    st = sc_estimate(&ec, &s->st, &s->fr_est, obs, n, NULL, g_nodes, NODES, NULL, r);
    assert_no_nan(r);
    return st;
}

static void
test_converges_above_20_deg(void **state)
{
    /* node shifts giving maximum elevations of about 70, 60, 42, 30, 26,
     * 22 and 21 degrees; three noise seeds each */
    static const double shift[] = {0, -8, -12, 10, 12, 14, -20};
    int i, k;
    unsigned long seed;
    (void)state;
    for (i = 0; i < (int)(sizeof(shift) / sizeof(shift[0])); i++)
        for (seed = 1; seed <= 3; seed++) {
            static scenario s;
            sc_est_result r;
            int st;
            make_seeded(&s, shift[i], 1, seed);
            assert_true(s.max_el_rad > 20.0 * SC_DEG_RAD);
            st = solve(&s, s.obs, s.n, &r);
            printf("  max el %5.1f deg seed %lu: status %d, %d iterations, errors %+.2f m "
                   "%+.4f %+.5f mrad (sigma %.2f m %.4f %.5f mrad)\n",
                   s.max_el_rad / SC_DEG_RAD, seed, st, r.iterations, r.bias[0] - s.bias[0],
                   (r.bias[1] - s.bias[1]) * 1e3, (r.bias[2] - s.bias[2]) * 1e3, r.sigma[6],
                   r.sigma[7] * 1e3, r.sigma[8] * 1e3);
            assert_int_equal(st, SC_OK);
            /* Gauss-Newton from the pass's own initial orbit: quadratic
             * convergence in a handful of iterations, not a crawl */
            assert_true(r.iterations <= 10);
            for (k = 0; k < 3; k++)
                assert_true(fabs(r.bias[k] - s.bias[k]) < 4.0 * r.sigma[6 + k]);
            assert_false(r.warn & SC_EST_WARN_LOW_ELEVATION);
            scenario_free(&s);
        }
}

static void
test_too_short(void **state)
{
    static scenario s;
    sc_est_result r;
    (void)state;
    make(&s, 0, 1);
    /* 30 s of data at 10 Hz from mid-pass */
    assert_int_equal(solve(&s, s.obs + s.n / 2, 300, &r), SC_ENODATA);
    assert_string_equal(r.why, "arc too short");
    scenario_free(&s);
}

static void
test_low_pass_flagged(void **state)
{
    static scenario s;
    sc_est_result r;
    int st;
    (void)state;
    sc_est_config ec;
    make(&s, 24, 1); /* highest elevation 9.8 degrees */
    assert_true(s.max_el_rad < 10.0 * SC_DEG_RAD);
    /* by default refused, with the reason */
    st = solve(&s, s.obs, s.n, &r);
    printf("  low pass: status %d (%s)\n", st, r.why);
    assert_int_equal(st, SC_ENODATA);
    assert_non_null(strstr(r.why, "too low"));
    /* with the minimum lowered a result may come out, but it must say the
     * pass is low */
    scenario_est_config(&s, &ec);
    ec.min_max_el_rad = 0.0;
    st = sc_estimate(&ec, &s.st, &s.fr_est, s.obs, s.n, NULL, g_nodes, NODES, NULL, &r);
    assert_no_nan(&r);
    printf("  low pass, no minimum: status %d (%s), warn 0x%x, A0 sigma %.3g mrad\n", st, r.why,
           r.warn, r.sigma[7] * 1e3);
    if (st == SC_OK || st == SC_ENOCONV)
        assert_true(r.warn & SC_EST_WARN_LOW_ELEVATION);
    else
        assert_true(st == SC_ESINGULAR);
    scenario_free(&s);
}

static void
test_constant_observations(void **state)
{
    static scenario s;
    sc_est_result r;
    int j;
    (void)state;
    make(&s, 0, 0);
    for (j = 1; j < s.n; j++) {
        sc_epoch t = s.obs[j].t;
        s.obs[j] = s.obs[0];
        s.obs[j].t = t;
    }
    assert_int_equal(solve(&s, s.obs, s.n, &r), SC_ENODATA);
    assert_non_null(strstr(r.why, "constant"));
    scenario_free(&s);
}

static void
test_nan(void **state)
{
    static scenario s;
    sc_est_result r;
    (void)state;
    make(&s, 0, 1);
    s.obs[s.n / 3].el_rad = NAN;
    assert_int_equal(solve(&s, s.obs, s.n, &r), SC_EINVAL);
    assert_non_null(strstr(r.why, "non-finite"));
    scenario_free(&s);
}

static void
test_azimuth_jump(void **state)
{
    static scenario s;
    sc_est_result r;
    int j, st;
    (void)state;
    make(&s, 0, 1);
    /* the azimuth encoder slips by 90 degrees a third of the way in */
    for (j = s.n / 3; j < s.n; j++)
        s.obs[j].az_rad = sc_wrap_2pi(s.obs[j].az_rad + SC_PI / 2);
    st = solve(&s, s.obs, s.n, &r);
    printf("  90-degree jump: status %d (%s), warn 0x%x, edited %d/%d/%d\n", st, r.why, r.warn,
           r.n_edited[0], r.n_edited[1], r.n_edited[2]);
    /* either refused, or flagged: never a clean-looking result */
    if (st == SC_OK)
        assert_true(r.warn & (SC_EST_WARN_MANY_EDITED | SC_EST_WARN_HIGH_VARIANCE));
    else
        assert_true(st == SC_ENOCONV || st == SC_ESINGULAR);
    scenario_free(&s);
}

/* no range channel at all: the range bias has no information, the problem
 * is unobservable and must say so (not a huge sigma, not NaN) */
static void
test_unobservable(void **state)
{
    static scenario s;
    sc_est_result r;
    int j, st;
    (void)state;
    make(&s, 0, 1);
    for (j = 0; j < s.n; j++)
        s.obs[j].flags |= SC_OBS_NO_RANGE;
    /* without ranges there is no initial orbit from the pass: a clear
     * status; */
    assert_int_equal(solve(&s, s.obs, s.n, &r), SC_ENODATA);
    assert_non_null(strstr(r.why, "initial orbit"));
    /* from a given orbit the normal matrix itself must refuse */
    {
        sc_est_config ec;
        scenario_est_config(&s, &ec);
        st = sc_estimate(&ec, &s.st, &s.fr_est, s.obs, s.n, s.x0_true_est, g_nodes, NODES,
                         NULL, &r);
        assert_no_nan(&r);
    }
    printf("  no range channel: status %d (%s)\n", st, r.why);
    assert_int_equal(st, SC_ESINGULAR);
    assert_non_null(strstr(r.why, "unobservable"));
    scenario_free(&s);
}

/* issue 14: one gross sample among the pass's 7,526, solved without the
 * preprocessing pipeline.  The unweighted polynomial initial orbit took it
 * at full weight (rc 3 in selfcal-replay); the robust fit rejects it, the
 * first round is gated, and the solve's own editing drops it after that.
 * Near mid-pass (inside the initial orbit's window) and near the ends
 * (outside it: found as off the line through its neighbours). */
static void
test_one_bad_sample(void **state)
{
    static const char *what[] = {"range 9e7 m", "range 1e-6 m", "azimuth 0", "elevation 90 deg"};
    static const double where[] = {0.5, 0.02, 0.25, 0.98};
    int i, k, w;
    (void)state;
    for (i = 0; i < 16; i++) {
        static scenario s;
        sc_est_result r;
        int st, j;
        w = i / 4;
        make(&s, 0, 1);
        j = (int)(where[w] * s.n) + 17;
        if (i % 4 == 0)
            s.obs[j].range_m = 9e7;
        else if (i % 4 == 1)
            s.obs[j].range_m = 1e-6;
        else if (i % 4 == 2)
            s.obs[j].az_rad = 0.0;
        else
            s.obs[j].el_rad = SC_PI / 2;
        st = solve(&s, s.obs, s.n, &r);
        printf("  one bad sample (%s) at %d of %d: status %d (%s), %d iterations, errors "
               "%+.2f m %+.4f %+.5f mrad, edited %d/%d/%d, rejected %d, gross %d\n",
               what[i % 4], j, s.n, st, r.why, r.iterations, r.bias[0] - s.bias[0],
               (r.bias[1] - s.bias[1]) * 1e3, (r.bias[2] - s.bias[2]) * 1e3, r.n_edited[0],
               r.n_edited[1], r.n_edited[2], r.iod_rejected, r.n_gross);
        assert_int_equal(st, SC_OK);
        for (k = 0; k < 3; k++)
            assert_true(fabs(r.bias[k] - s.bias[k]) < 3.0 * r.sigma[6 + k]);
        scenario_free(&s);
    }
}

/* a duplicated time tag: refused with the sample's index (the rule of
 * sc_estimate note 1: tags strictly increase, as the file readers demand) */
static void
test_duplicated_tag(void **state)
{
    static scenario s;
    sc_est_result r;
    int j, st;
    (void)state;
    make(&s, 0, 1);
    j = s.n / 2;
    s.obs[j].t = s.obs[j - 1].t;
    st = solve(&s, s.obs, s.n, &r);
    printf("  duplicated tag at %d: status %d (%s), bad_obs %d\n", j, st, r.why, r.bad_obs);
    assert_int_equal(st, SC_EINVAL);
    assert_non_null(strstr(r.why, "not after the previous"));
    assert_int_equal(r.bad_obs, j);
    /* and out of order likewise */
    s.obs[j].t = s.obs[j - 2].t;
    assert_int_equal(solve(&s, s.obs, s.n, &r), SC_EINVAL);
    assert_int_equal(r.bad_obs, j);
    scenario_free(&s);
}

/* 30 % gross outliers (range, azimuth or elevation replaced by a value
 * drawn over the whole measurement range): a clear refusal or an answer
 * within 3 sigma, never a wrong converged answer */
static void
test_gross_outliers_30pct(void **state)
{
    static scenario s;
    sc_est_result r;
    unsigned long u = 12345;
    int j, k, st, bad = 0;
    (void)state;
    make(&s, 0, 1);
    for (j = 0; j < s.n; j++) {
        double x;
        u = u * 6364136223846793005ul + 1442695040888963407ul;
        if ((u >> 33) % 100 >= 30)
            continue;
        u = u * 6364136223846793005ul + 1442695040888963407ul;
        x = (double)(u >> 11) / 9007199254740992.0;
        switch ((u >> 33) % 3) {
        case 0: s.obs[j].range_m = 1e5 + x * 5e6; break;
        case 1: s.obs[j].az_rad = x * 2.0 * SC_PI; break;
        default: s.obs[j].el_rad = x * SC_PI / 2; break;
        }
        bad++;
    }
    st = solve(&s, s.obs, s.n, &r);
    printf("  %d gross outliers of %d: status %d (%s), errors %+.2f m %+.4f %+.5f mrad\n",
           bad, s.n, st, r.why, r.bias[0] - s.bias[0], (r.bias[1] - s.bias[1]) * 1e3,
           (r.bias[2] - s.bias[2]) * 1e3);
    if (st == SC_OK) {
        for (k = 0; k < 3; k++)
            assert_true(fabs(r.bias[k] - s.bias[k]) < 3.0 * r.sigma[6 + k]);
    } else {
        assert_true(st == SC_ENODATA || st == SC_ENOCONV);
        assert_true(r.why[0] != '\0');
    }
    scenario_free(&s);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_converges_above_20_deg),
        cmocka_unit_test(test_too_short),
        cmocka_unit_test(test_low_pass_flagged),
        cmocka_unit_test(test_constant_observations),
        cmocka_unit_test(test_nan),
        cmocka_unit_test(test_azimuth_jump),
        cmocka_unit_test(test_unobservable),
        cmocka_unit_test(test_one_bad_sample),
        cmocka_unit_test(test_duplicated_tag),
        cmocka_unit_test(test_gross_outliers_30pct),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
