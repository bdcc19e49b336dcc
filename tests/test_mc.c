/*
 * test_mc.c - the estimator's statistics on noisy data: a seeded Monte
 * Carlo (tools/common/mc.c, the engine of selfcal-mc) on the seed's pass
 * with the seed's noise (5 m, 0.14 mrad, 0.14 mrad), J2..J6 in simulator
 * and estimator.  If the estimate is the least-squares one and its
 * covariance the right one, then for each bias the mean error is zero
 * within its standard error, the sample standard deviation equals the
 * formal sigma, and the NEES of the bias triple is chi-square(3).
 *
 * N = 50 runs here (selfcal-mc runs 200 for the README).  Bounds are 3
 * standard errors of each statistic at N = 50, so the check can fail:
 *   mean error:   3 s / sqrt(N)
 *   sample sigma: relative standard error 1/sqrt(2 (N-1)) = 10.1%: 30%
 *   NEES mean:    3 +- 3 sqrt(6/N) = 3 +- 1.04
 *   KS distance:  below the 5% critical value 1.358/sqrt(N) = 0.192
 * The runs are seeded, so the test is deterministic.
 */
#include <math.h>
#include <stdio.h>

#include "testutil.h"
#include "mc.h"
#include "models.h"

#define RUNS 50

static void
test_monte_carlo_consistency(void **state)
{
    static scenario sc;
    mc_config mc = {RUNS, 1000, {5.0, 0.14e-3, 0.14e-3}};
    mc_summary s;
    int i;
    (void)state;
    scenario_defaults(&sc);
    sc.bias[0] = 210.0;
    sc.bias[1] = 11e-3;
    sc.bias[2] = -21e-3;
    assert_int_equal(scenario_run(&sc), SC_OK);
    assert_int_equal(mc_run(&sc, &mc, &s, NULL, NULL), SC_OK);
    assert_int_equal(s.n_fail, 0);
    for (i = 0; i < 3; i++) {
        double se = s.std_err[i] / sqrt((double)s.n_ok);
        printf("  bias %d: mean err %.4g (se %.3g), sample sigma %.4g, formal %.4g\n", i,
               s.mean_err[i], se, s.std_err[i], s.mean_sigma[i]);
        assert_true(fabs(s.mean_err[i]) < 3.0 * se);
        tu_close_rel(s.std_err[i], s.mean_sigma[i], 3.0 / sqrt(2.0 * (RUNS - 1)), 0.0,
                     "sample sigma vs formal sigma");
    }
    printf("  NEES mean %.3f, KS D %.4f\n", s.nees_mean, s.ks_d);
    TU_CLOSE(s.nees_mean, 3.0, 3.0 * sqrt(6.0 / RUNS));
    assert_true(s.ks_d < 1.358 / sqrt((double)RUNS));
    scenario_free(&sc);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_monte_carlo_consistency),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
