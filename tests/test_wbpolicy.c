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

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
