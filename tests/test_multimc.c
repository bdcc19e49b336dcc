/*
 * test_multimc.c - the joint estimator's statistics on noisy data: a
 * seeded Monte Carlo (tools/common/multimc.c, the engine of
 * selfcal-multimc) of the linked two-pass and the two-radar
 * configurations, 20x20 field + Sun + Moon in simulator and estimator,
 * the seed's noise, 2 Hz (selfcal-multimc runs 200 at 10 Hz for
 * docs/multiarc.md).  If the estimate is the least-squares one and its
 * covariance right, each bias's mean error is zero within its standard
 * error and its sample sigma equals the mean formal sigma.
 *
 * N = 40 runs per configuration.  Bounds are 3 standard errors at N:
 *   mean error:   3 s / sqrt(N)
 *   sample sigma: relative standard error 1/sqrt(2 (N-1)) = 11.3%: 34%
 * Seeded, so deterministic; either bound can fail for a wrong estimator
 * or covariance (a covariance off by 40% fails the second).
 * Also the claims of the README table at this rate: linked A0 sigma below
 * 0.01 mrad x sqrt(5) (2 Hz has 1/5 of the 10 Hz samples; sigma scales as
 * 1/sqrt(n)) and every configuration's R0 and A0 sigma below single arc.
 */
#include <math.h>
#include <stdio.h>

#include "testutil.h"
#include "multimc.h"

#define RUNS 40

static void
run(int config, mmc_summary *s)
{
    static multiscen ms;
    int q, i;
    ms_defaults(&ms, config);
    ms.rate_hz = 2.0;
    assert_int_equal(ms_build(&ms), SC_OK);
    assert_int_equal(mmc_run(&ms, RUNS, 500, s, NULL, NULL), SC_OK);
    assert_int_equal(s->n_fail, 0);
    for (q = 0; q < ms.n_radars; q++)
        for (i = 0; i < 3; i++) {
            double se;
            if (!s->estimated[q][i])
                continue;
            se = s->std_err[q][i] / sqrt((double)s->n_ok);
            printf("  %s radar %d bias %d: mean err %.4g (se %.3g), sample sigma %.4g, formal "
                   "%.4g\n", ms_config_names[config], q, i, s->mean_err[q][i], se,
                   s->std_err[q][i], s->mean_sigma[q][i]);
            assert_true(fabs(s->mean_err[q][i]) < 3.0 * se);
            tu_close_rel(s->std_err[q][i], s->mean_sigma[q][i], 3.0 / sqrt(2.0 * (RUNS - 1)),
                         0.0, "sample sigma vs formal sigma");
        }
    ms_free(&ms);
}

static void
test_linked_and_two_radars(void **state)
{
    mmc_summary single, linked, radars;
    (void)state;
    run(MS_SINGLE, &single);
    run(MS_LINKED, &linked);
    run(MS_RADARS2, &radars);
    assert_true(linked.mean_sigma[0][1] < 0.01e-3 * sqrt(5.0));
    assert_true(linked.mean_sigma[0][0] < single.mean_sigma[0][0]);
    assert_true(radars.mean_sigma[0][0] < single.mean_sigma[0][0]);
    assert_true(radars.mean_sigma[0][1] < single.mean_sigma[0][1]);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linked_and_two_radars),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
