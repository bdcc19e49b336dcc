/*
 * test_kernel.c - the single-pass solve's fast kernel gives the numbers of
 * the plain one, bit for bit (issue 19):
 *  - sc_obs_predict_at with sc_obs_station_at equals sc_obs_predict for
 *    every tag reference, with and without light time, for every `want`;
 *    SC_OBS_WANT_STATE equals _PARTIALS but for the rates (zero);
 *  - the trajectory's hinted evaluation (lib/trajeval.h) equals
 *    sc_traj_eval, with right, wrong and no hints, at node times and at
 *    the ends;
 *  - sc_estimate with a work space large enough for the per-tag station
 *    motion (computed once per solve) and the spare edit flags (no repeat
 *    evaluation at the solution) equals the solve without it, every byte
 *    of the result and of the edit flags: converged, edited, stopped
 *    early; with dT estimated (no per-tag cache) too;
 *  - the converged step is no longer evaluated (estimate.c, lm_settle):
 *    the reported state is the one the evaluated step gave, and its
 *    covariance (from the evaluation one step before) equals, to 1e-6 of
 *    every sigma, the one of the old, exact method (the residuals and
 *    normal matrix evaluated at the reported state itself, here by a warm
 *    start from it: its first evaluation is at that state, bit for bit);
 *    a solve stopped one iteration short still reports not converged.
 * The seed's scenario (tools/common/scenario.h): J2..J6, RKF78, 20 Hz.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "scenario.h"
#include "models.h"
#include "trajeval.h"

#define NODES 8192

static sc_traj_node g_nodes[NODES];

static scenario g_s;
static int g_first, g_n;

/* the central 300 s of the seed's 70-degree pass at 20 Hz, with noise */
static void
setup_once(void)
{
    static int done;
    double mid;
    int j;
    if (done)
        return;
    scenario_defaults(&g_s);
    g_s.gravity = MODELS_ZONAL6;
    g_s.rate_hz = 20.0;
    g_s.bias[0] = 210.0;
    g_s.bias[1] = 11e-3;
    g_s.bias[2] = -21e-3;
    g_s.sigma[0] = 5.0;
    g_s.sigma[1] = g_s.sigma[2] = 0.14e-3;
    assert_int_equal(scenario_run(&g_s), SC_OK);
    mid = 0.5 * sc_time_diff(g_s.obs[g_s.n - 1].t, g_s.obs[0].t);
    g_first = -1;
    for (j = 0; j < g_s.n; j++) {
        double t = sc_time_diff(g_s.obs[j].t, g_s.obs[0].t) - mid;
        if (t >= -150.0 && t < 150.0) {
            if (g_first < 0)
                g_first = j;
            g_n = j - g_first + 1;
        }
    }
    done = 1;
}

/* the true orbit over [-200, 200] s with its STM */
static void
true_trajectory(sc_est_config *ec, sc_traj *tr)
{
    scenario_est_config(&g_s, ec);
    assert_int_equal(sc_traj_init(tr, g_nodes, NODES), SC_OK);
    assert_true(sc_propagate(&ec->prop, sc_force_accel_cb, (void *)ec->force, g_s.x0_true_est,
                             0.0, -200.0, 200.0, tr) >= 0);
    assert_true(tr->n > 3);
}

static void
test_predict_at(void **state)
{
    static const sc_timetag_ref refs[3] = {SC_TAG_RECEIVE, SC_TAG_TRANSMIT, SC_TAG_BOUNCE};
    sc_est_config ec;
    sc_traj tr;
    int r, lt, want, k, checked = 0;
    (void)state;
    setup_once();
    true_trajectory(&ec, &tr);
    for (lt = 0; lt < 2; lt++)
        for (r = 0; r < 3; r++)
            for (k = 0; k < 41; k++) {
                double t = -150.0 + 7.5 * k + 1e-3 * k;
                sc_obs_config oc = ec.obs;
                sc_obs_station ks;
                oc.light_time = lt;
                oc.tag_ref = refs[r];
                assert_int_equal(sc_obs_station_at(&g_s.fr_est, &g_s.st, t, &ks), SC_OK);
                for (want = 0; want <= 3; want++) {
                    sc_obs_pred a, b;
                    memset(&a, 0x5a, sizeof a);
                    memset(&b, 0xa5, sizeof b);
                    assert_int_equal(sc_obs_predict(&oc, &g_s.st, &g_s.fr_est, &tr, t,
                                                    want == 3 ? 1 : want, &a), SC_OK);
                    assert_int_equal(sc_obs_predict_at(&oc, &g_s.st, &g_s.fr_est, &tr, &ks,
                                                       want, &b), SC_OK);
                    if (want == SC_OBS_WANT_STATE) {
                        assert_true(b.rate[0] == 0.0 && b.rate[1] == 0.0 && b.rate[2] == 0.0);
                        memcpy(b.rate, a.rate, sizeof b.rate);
                    }
                    /* every field is a double or the int at the end: the
                     * bytes up to it compare the values bit for bit */
                    assert_memory_equal(&a, &b, offsetof(sc_obs_pred, iterations));
                    assert_int_equal(a.iterations, b.iterations);
                    checked++;
                }
            }
    printf("  %d predictions equal bit for bit\n", checked);
    {
        sc_obs_station ks;
        sc_obs_pred p;
        assert_int_equal(sc_obs_station_at(&g_s.fr_est, &g_s.st, 0.0, &ks), SC_OK);
        assert_int_equal(sc_obs_predict_at(&ec.obs, &g_s.st, &g_s.fr_est, &tr, NULL, 1, &p),
                         SC_EINVAL);
        assert_int_equal(sc_obs_predict_at(&ec.obs, &g_s.st, &g_s.fr_est, &tr, &ks, 4, &p),
                         SC_EINVAL);
        assert_int_equal(sc_obs_station_at(&g_s.fr_est, &g_s.st, NAN, &ks), SC_EINVAL);
    }
}

static void
check_eval(const sc_traj *tr, double t, int hint)
{
    double x[6], phi[6][6], xh[6], pr[3][6];
    int h = hint, h2 = hint;
    assert_int_equal(sc_traj_eval(tr, t, x, phi), SC_OK);
    assert_int_equal(sc_traj_eval_hint(tr, t, xh, pr, &h), SC_OK);
    assert_memory_equal(x, xh, sizeof x);
    assert_memory_equal(phi, pr, sizeof pr);
    assert_int_equal(sc_traj_eval_hint(tr, t, NULL, pr, &h2), SC_OK);
    assert_memory_equal(phi, pr, sizeof pr);
    assert_int_equal(h, h2);
    assert_true(h >= 0 && h < tr->n - 1);
    assert_true(tr->node[h].t_s <= t && t <= tr->node[h + 1].t_s);
}

static void
test_traj_hint(void **state)
{
    sc_est_config ec;
    sc_traj tr;
    double x[6];
    int i, k, h = -1;
    (void)state;
    setup_once();
    true_trajectory(&ec, &tr);
    for (i = 0; i < tr.n; i++) {
        /* node times exactly: the binary search's bracket, whatever the hint */
        for (k = -1; k < tr.n; k += 3)
            check_eval(&tr, tr.node[i].t_s, k);
        check_eval(&tr, tr.node[i].t_s, i > 0 ? i - 1 : 0);
        check_eval(&tr, tr.node[i].t_s, i);
    }
    for (k = 0; k <= 400; k++)
        check_eval(&tr, -200.0 + k, k % tr.n - 1);
    check_eval(&tr, tr.t_end_s, tr.n - 2);
    check_eval(&tr, tr.t_end_s, 0);
    assert_int_equal(sc_traj_eval_hint(&tr, tr.t_end_s + 1e-3, x, NULL, &h), SC_EDOMAIN);
    assert_int_equal(sc_traj_eval_hint(&tr, NAN, x, NULL, &h), SC_EINVAL);
    assert_int_equal(sc_traj_eval_hint(&tr, 0.0, NULL, NULL, &h), SC_EINVAL);
}

/* the solve with nodes work nodes: result and edit flags */
static int
solve(const sc_est_config *ec, int nodes, sc_est_result *r, unsigned char *edit)
{
    memset(r, 0, sizeof *r);
    memset(edit, 0, (size_t)g_n);
    return sc_estimate(ec, &g_s.st, &g_s.fr_est, g_s.obs + g_first, g_n, NULL, g_nodes, nodes,
                       edit, r);
}

static void
compare(const sc_est_config *ec, int want_status)
{
    sc_est_result a, b;
    unsigned char *ea = malloc((size_t)g_n), *eb = malloc((size_t)g_n);
    int sa, sb, k;
    assert_non_null(ea);
    assert_non_null(eb);
    /* 200 nodes: no room for the tags (6,000 x 224 bytes), the plain path */
    sa = solve(ec, 200, &a, ea);
    sb = solve(ec, NODES, &b, eb);
    assert_int_equal(sa, want_status);
    assert_int_equal(sb, sa);
    assert_memory_equal(a.x0, b.x0, sizeof a.x0);
    assert_memory_equal(a.bias, b.bias, sizeof a.bias);
    assert_memory_equal(a.cov, b.cov, sizeof a.cov);
    assert_memory_equal(a.rms, b.rms, sizeof a.rms);
    assert_memory_equal(&a.sigma0_sq, &b.sigma0_sq, sizeof a.sigma0_sq);
    assert_memory_equal(&a.reduced, &b.reduced, sizeof a.reduced);
    assert_int_equal(a.iterations, b.iterations);
    for (k = 0; k < 3; k++) {
        assert_int_equal(a.n_used[k], b.n_used[k]);
        assert_int_equal(a.n_edited[k], b.n_edited[k]);
    }
    assert_memory_equal(ea, eb, (size_t)g_n);
    printf("  np %d: %d iterations, R0 %.6f m, A0 %.9f mrad, edited %d %d %d: equal\n", a.np,
           a.iterations, a.bias[0], a.bias[1] * 1e3, a.n_edited[0], a.n_edited[1],
           a.n_edited[2]);
    free(ea);
    free(eb);
}

static void
test_estimate_same(void **state)
{
    sc_est_config ec;
    (void)state;
    setup_once();
    scenario_est_config(&g_s, &ec);
    compare(&ec, SC_OK);
    /* tighter editing: some points edited, so the flags are compared */
    ec.edit_k = 2.5;
    compare(&ec, SC_OK);
    /* stopped before convergence, in the editing rounds and in the first
     * stage: the flags by a repeat evaluation, as before */
    ec.max_iter = 8;
    compare(&ec, SC_ENOCONV);
    ec.max_iter = 1;
    compare(&ec, SC_ENOCONV);
    ec.max_iter = 30;
    ec.edit_k = 5.0;
    ec.estimate_dt = 1;
    ec.prior[3] = 0.0;
    ec.prior_sigma[3] = 1e-3;
    compare(&ec, SC_OK);
}

/* |a - b| within tol of sigma, for every parameter */
static double
worst_sigma(const sc_est_result *a, const double *va, const double *vb)
{
    double m = 0.0;
    int i;
    for (i = 0; i < a->np; i++) {
        double d = fabs(va[i] - vb[i]) / a->sigma[i];
        if (d > m)
            m = d;
    }
    return m;
}

/* the parameters of a result: the state, then the biases */
static void
params(const sc_est_result *r, double p[SC_NP_MAX])
{
    int i;
    for (i = 0; i < r->np; i++)
        p[i] = i < 6 ? r->x0[i] : r->bias[i - 6];
}

static void
check_settled(sc_est_config *ec)
{
    sc_est_result a, ref;
    sc_est_config wc = *ec;
    unsigned char *ea = malloc((size_t)g_n), *eb = malloc((size_t)g_n);
    double pa[SC_NP_MAX], pr[SC_NP_MAX], db, ds;
    int k, it;
    assert_non_null(ea);
    assert_non_null(eb);
    assert_int_equal(solve(ec, NODES, &a, ea), SC_OK);
    assert_true(a.converged);
    /* the reference: everything evaluated at the reported state itself
     * (a warm start evaluates there first; its converged step is not
     * evaluated, so its covariance and residuals are that state's) */
    wc.warm_start = 1;
    for (k = 0; k < 4; k++)
        wc.start_bias[k] = a.bias[k];
    memset(&ref, 0, sizeof ref);
    memset(eb, 0, (size_t)g_n);
    assert_int_equal(sc_estimate(&wc, &g_s.st, &g_s.fr_est, g_s.obs + g_first, g_n, a.x0,
                                 g_nodes, NODES, eb, &ref), SC_OK);
    assert_int_equal(ref.iterations, 1);
    assert_int_equal(ref.np, a.np);
    params(&a, pa);
    params(&ref, pr);
    db = worst_sigma(&a, pa, pr);
    ds = worst_sigma(&a, a.sigma, ref.sigma);
    assert_true(db < 1e-6);
    assert_true(ds < 1e-6);
    for (k = 0; k < 3; k++) {
        assert_int_equal(a.n_used[k], ref.n_used[k]);
        assert_int_equal(a.n_edited[k], ref.n_edited[k]);
        assert_true(fabs(a.rms[k] - ref.rms[k]) <= 1e-6 * ref.rms[k]);
    }
    assert_memory_equal(ea, eb, (size_t)g_n);
    printf("  np %d: %d iterations; at the reported state: the state %.1e sigma, the sigmas "
           "%.1e sigma away\n", a.np, a.iterations, db, ds);
    /* one iteration short: not converged, and said so */
    it = a.iterations;
    wc = *ec;
    wc.max_iter = it - 1;
    assert_int_equal(solve(&wc, NODES, &ref, eb), SC_ENOCONV);
    assert_false(ref.converged);
    assert_string_equal(ref.why, "not converged within the iteration limit");
    wc.max_iter = it;
    assert_int_equal(solve(&wc, NODES, &ref, eb), SC_OK);
    assert_true(ref.converged);
    assert_memory_equal(ref.bias, a.bias, sizeof a.bias);
    free(ea);
    free(eb);
}

static void
test_settled(void **state)
{
    sc_est_config ec;
    (void)state;
    setup_once();
    scenario_est_config(&g_s, &ec);
    check_settled(&ec);
    ec.estimate_dt = 1;
    ec.prior[3] = 0.0;
    ec.prior_sigma[3] = 1e-3;
    check_settled(&ec);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_predict_at),
        cmocka_unit_test(test_traj_hint),
        cmocka_unit_test(test_estimate_same),
        cmocka_unit_test(test_settled),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
