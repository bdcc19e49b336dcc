/*
 * test_wbpolicy.c - the write-back policy from a table of situations whose
 * outcome follows from the rules by hand (wbpolicy.h): significance
 * k sigma and a minimum change, precision, step clamping, absolute limits,
 * the number of passes and their agreement, and the three modes.
 */
#include <math.h>
#include <string.h>

#include "testutil.h"
#include "selfcal/status.h"
#include "selfcal/wbpolicy.h"

typedef struct {
    const char *legend;
    sc_wb_mode mode;
    double b[3], sigma[3], c[3];
    int passes, agree;
    int action;
    double c_new[3];
    unsigned changed;
} wb_case;

static const wb_case cases[] = {
    /* the seed's case 1 biases, precise after several passes: each step
     * clamped to 50 m / 2 mrad toward -b */
    {"auto, large biases, clamped", SC_WB_AUTO, {210, 11e-3, -21e-3}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 3, 3, SC_WB_DO_WRITE, {-50, -2e-3, 2e-3}, 7u},
    /* within a step: the full correction -b */
    {"auto, small biases, full step", SC_WB_AUTO, {12, 0.5e-3, -0.2e-3}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 3, 3, SC_WB_DO_WRITE, {-12, -0.5e-3, 0.2e-3}, 7u},
    /* already corrected: residual r = b + c = 0.1 m, 1e-6 rad: not significant */
    {"auto, converged", SC_WB_AUTO, {210, 11e-3, -21e-3}, {1.0, 0.01e-3, 0.001e-3},
     {-209.9, -10.999e-3, 21e-3}, 5, 5, SC_WB_NONE, {-209.9, -10.999e-3, 21e-3}, 0u},
    /* range significant, azimuth within 3 sigma: only the range changes */
    {"auto, one component", SC_WB_AUTO, {20, 0.02e-3, 0}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 3, 3, SC_WB_DO_WRITE, {-20, 0, 0}, 1u},
    /* sigma above 2 m / 0.05 mrad: nothing written */
    {"auto, imprecise", SC_WB_AUTO, {210, 11e-3, -21e-3}, {3.0, 0.3e-3, 0.1e-3},
     {0, 0, 0}, 3, 3, SC_WB_NONE, {0, 0, 0}, 0u},
    /* the step would leave |c| <= 500 m: refused whole */
    {"auto, absolute limit", SC_WB_AUTO, {600, 0, 0}, {1.0, 0.01e-3, 0.001e-3},
     {-480, 0, 0}, 3, 3, SC_WB_REFUSE, {-480, 0, 0}, 0u},
    {"auto, too few passes", SC_WB_AUTO, {12, 0, 0}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 1, 1, SC_WB_NONE, {0, 0, 0}, 0u},
    {"auto, recent passes disagree", SC_WB_AUTO, {12, 0, 0}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 5, 1, SC_WB_NONE, {0, 0, 0}, 0u},
    {"propose", SC_WB_PROPOSE, {12, 0, 0}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 3, 3, SC_WB_DO_PROPOSE, {-12, 0, 0}, 1u},
    {"off", SC_WB_OFF, {12, 0, 0}, {1.0, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 3, 3, SC_WB_NONE, {0, 0, 0}, 0u},
    /* 0.4 m is 4 sigma at 0.1 m but below the 0.5 m minimum change */
    {"below the unit's resolution", SC_WB_AUTO, {0.4, 0, 0}, {0.1, 0.01e-3, 0.001e-3},
     {0, 0, 0}, 3, 3, SC_WB_NONE, {0, 0, 0}, 0u},
};

static void
test_table(void **state)
{
    size_t i;
    int k;
    (void)state;
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        const wb_case *t = &cases[i];
        sc_wb_config wc;
        sc_wb_input in;
        sc_wb_decision d;
        sc_wb_defaults(&wc);
        wc.mode = t->mode;
        memset(&in, 0, sizeof(in));
        for (k = 0; k < 3; k++) {
            in.b[k] = t->b[k];
            in.sigma[k] = t->sigma[k];
            in.c[k] = t->c[k];
        }
        in.sigma[3] = 1.0;
        in.n_passes = t->passes;
        in.n_recent_agree = t->agree;
        assert_int_equal(sc_wb_decide(&wc, &in, &d), SC_OK);
        if (d.action != t->action || d.changed != t->changed) {
            print_error("case '%s': action %d (want %d), changed %u (want %u): %s\n",
                        t->legend, d.action, t->action, d.changed, t->changed, d.why);
            fail();
        }
        for (k = 0; k < 3; k++)
            tu_close(d.c_new[k], t->c_new[k], 1e-12 * (1.0 + fabs(t->c_new[k])), t->legend);
        assert_non_null(d.why);
    }
}

static void
test_bad_input(void **state)
{
    sc_wb_config wc;
    sc_wb_input in;
    sc_wb_decision d;
    (void)state;
    sc_wb_defaults(&wc);
    memset(&in, 0, sizeof(in));
    in.sigma[0] = in.sigma[1] = in.sigma[2] = 1.0;
    in.b[1] = NAN;
    assert_int_equal(sc_wb_decide(&wc, &in, &d), SC_EINVAL);
    in.b[1] = 0.0;
    in.sigma[2] = 0.0;
    assert_int_equal(sc_wb_decide(&wc, &in, &d), SC_EINVAL);
    in.sigma[2] = 1.0;
    wc.k_sigma = 0.0;
    assert_int_equal(sc_wb_decide(&wc, &in, &d), SC_EINVAL);
}

/* issue 14, defect 17: thresholds set through the API, not the daemon's
 * configuration file (which checks ranges).  A NaN max_sigma made
 * "sigma >= max_sigma" false, so an imprecise estimate (3 m, 0.3 mrad
 * against the default 2 m / 0.05 mrad) was written.  Every invalid
 * threshold of an enabled component: SC_EINVAL, no action, c kept, a
 * reason */
static void
test_bad_thresholds(void **state)
{
    enum { MAX_SIGMA, MIN_CHANGE, MAX_STEP, MAX_ABS, K_SIGMA, MIN_PASSES, MIN_AGREE, MODE };
    static const struct {
        const char *legend;
        int which, k;
        double v;
        const char *why;
    } bad[] = {
        {"NaN max_sigma range", MAX_SIGMA, 0, NAN, "max_sigma"},
        {"NaN max_sigma azimuth", MAX_SIGMA, 1, NAN, "max_sigma"},
        {"infinite max_sigma", MAX_SIGMA, 2, INFINITY, "max_sigma"},
        {"negative max_sigma", MAX_SIGMA, 0, -1.0, "max_sigma"},
        {"zero max_sigma", MAX_SIGMA, 1, 0.0, "max_sigma"},
        {"NaN min_change", MIN_CHANGE, 0, NAN, "min_change"},
        {"negative min_change", MIN_CHANGE, 2, -1e-6, "min_change"},
        {"NaN max_step", MAX_STEP, 1, NAN, "max_step"},
        {"negative max_step", MAX_STEP, 0, -50.0, "max_step"},
        {"NaN max_abs", MAX_ABS, 2, NAN, "max_abs"},
        {"infinite max_abs", MAX_ABS, 0, INFINITY, "max_abs"},
        {"NaN k_sigma", K_SIGMA, 0, NAN, "k_sigma"},
        {"negative k_sigma", K_SIGMA, 0, -3.0, "k_sigma"},
        {"negative min_passes", MIN_PASSES, 0, -1, "min_passes"},
        {"negative min_recent_agree", MIN_AGREE, 0, -2, "min_recent_agree"},
        {"unknown mode", MODE, 0, 7, "mode"},
    };
    sc_wb_config wc;
    sc_wb_input in;
    sc_wb_decision d;
    size_t i;
    int k;
    (void)state;
    memset(&in, 0, sizeof(in));
    /* imprecise (3 m, 0.3 mrad, 0.1 mrad) and large: no write with valid
     * thresholds */
    in.b[0] = 210;
    in.b[1] = 11e-3;
    in.b[2] = -21e-3;
    in.sigma[0] = 3.0;
    in.sigma[1] = 0.3e-3;
    in.sigma[2] = 0.1e-3;
    in.sigma[3] = 1.0;
    in.c[0] = 1.5;
    in.n_passes = in.n_recent_agree = 5;
    sc_wb_defaults(&wc);
    wc.mode = SC_WB_AUTO;
    assert_int_equal(sc_wb_decide(&wc, &in, &d), SC_OK);
    assert_int_equal(d.action, SC_WB_NONE);
    for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        sc_wb_defaults(&wc);
        wc.mode = SC_WB_AUTO;
        switch (bad[i].which) {
        case MAX_SIGMA: wc.max_sigma[bad[i].k] = bad[i].v; break;
        case MIN_CHANGE: wc.min_change[bad[i].k] = bad[i].v; break;
        case MAX_STEP: wc.max_step[bad[i].k] = bad[i].v; break;
        case MAX_ABS: wc.max_abs[bad[i].k] = bad[i].v; break;
        case K_SIGMA: wc.k_sigma = bad[i].v; break;
        case MIN_PASSES: wc.min_passes = (int)bad[i].v; break;
        case MIN_AGREE: wc.min_recent_agree = (int)bad[i].v; break;
        default: wc.mode = (sc_wb_mode)(int)bad[i].v; break;
        }
        memset(&d, 0x55, sizeof(d));
        d.action = SC_WB_DO_WRITE; /* a stale decision must not survive */
        if (sc_wb_decide(&wc, &in, &d) != SC_EINVAL || d.action != SC_WB_NONE || !d.why ||
            !strstr(d.why, bad[i].why) || !strstr(d.why, "nothing written") || d.changed) {
            print_error("case '%s': action %d, why '%s'; want SC_EINVAL, no action, '%s'\n",
                        bad[i].legend, d.action, d.why ? d.why : "(null)", bad[i].why);
            fail();
        }
        for (k = 0; k < SC_WB_N; k++)
            assert_true(d.c_new[k] == in.c[k]);
    }
    /* a bad threshold of a component that is not enabled is not used */
    sc_wb_defaults(&wc);
    wc.mode = SC_WB_AUTO;
    wc.max_sigma[3] = NAN;
    assert_int_equal(sc_wb_decide(&wc, &in, &d), SC_OK);
    assert_int_equal(d.action, SC_WB_NONE);
    /* NULL arguments: the status, and a reason when d is there */
    assert_int_equal(sc_wb_decide(NULL, &in, &d), SC_EINVAL);
    assert_int_equal(d.action, SC_WB_NONE);
    assert_non_null(d.why);
    assert_int_equal(sc_wb_decide(&wc, &in, NULL), SC_EINVAL);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_bad_thresholds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
