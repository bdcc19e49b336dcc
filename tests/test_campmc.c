/*
 * test_campmc.c - a seeded Monte Carlo of the campaign solve, smaller than
 * selfcal-campmc's (README): 40 noise draws of a 1-day campaign of two
 * satellites at 2 Hz in 2-s normal points, the simulator on the
 * estimator's model (zonal J2..J6, exponential drag; no model error), so
 * the formal sigmas are what is
 * tested: per term the sample standard deviation s against the mean
 * formal sigma.  With white noise and a converged linear problem
 * (n - 1) s^2 / sigma^2 is chi-square with n - 1 degrees of freedom; the
 * band is its two-sided 99.9 % interval (Wilson-Hilferty), so the nine
 * terms together fail by chance with probability 0.9 % - and the seeds
 * are fixed, so the test is deterministic.  The 10 % band of the issue
 * needs ~400 runs (sd of s/sigma is 1/sqrt(2(n-1))): selfcal-campmc.
 * The consider sigma under a richer truth: selfcal-campmc, README.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "campmc.h"
#include "models.h"

#define RUNS 40

/* chi-square quantile by Wilson and Hilferty, z the normal quantile */
static double
chi2_q(int k, double z)
{
    double h = 2.0 / (9.0 * k);
    return k * pow(1.0 - h + z * sqrt(h), 3.0);
}

static void
test_sd_matches_formal_sigma(void **state)
{
    static campscen cs;
    sc_camp_config c;
    sc_camp_radar r;
    campmc_result mr;
    double lo = sqrt(chi2_q(RUNS - 1, -3.2905) / (RUNS - 1));
    double hi = sqrt(chi2_q(RUNS - 1, 3.2905) / (RUNS - 1));
    int t, n_terms = 0;
    (void)state;
    cs_defaults(&cs);
    cs.days = 1.0;
    cs.n_sats = 2;
    cs.rate_hz = 2.0;
    cs.np_bin_s = 2.0;    /* 4 samples a point (a point needs 3) */
    cs.truth_gravity = cs.est_gravity = MODELS_ZONAL6;
    cs.truth_drag = SC_DRAG_EXP;
    cs.truth_srp = 0;
    assert_int_equal(cs_build(&cs), SC_OK);
    cs_camp_setup(&cs, &c, &r);
    assert_int_equal(campmc_run(&cs, &c, &r, RUNS, 1000, NULL, &mr), SC_OK);
    printf("  %d passes, %d runs (%d failed), %.2f s per solve; band %.3f .. %.3f\n", cs.n_pass,
           mr.runs, mr.failed, mr.seconds / mr.runs, lo, hi);
    assert_int_equal(mr.failed, 0);
    for (t = 0; t < SC_CT_N; t++) {
        const char *u;
        double s = sc_camp_term_unit_scale(t, &u), ratio;
        if (!mr.estimated[t])
            continue;
        n_terms++;
        ratio = mr.sd[t] / mr.sigma[t];
        printf("  %-5s mean err %+.3g %s (%.2f sigma/sqrt(n)), sd %.4g, sigma %.4g: "
               "sd/sigma %.3f\n", sc_camp_term_name(t), mr.mean_err[t] * s, u,
               mr.mean_err[t] / (mr.sigma[t] / sqrt(RUNS)), mr.sd[t] * s, mr.sigma[t] * s,
               ratio);
        assert_int_equal(mr.estimated[t], RUNS);
        assert_true(ratio > lo && ratio < hi);
        /* no bias either: the mean error within 3.3 standard errors */
        assert_true(fabs(mr.mean_err[t]) < 3.2905 * mr.sigma[t] / sqrt(RUNS));
    }
    assert_int_equal(n_terms, 9);
    cs_free(&cs);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sd_matches_formal_sigma),
    };
    sc_gsl_quiet();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
