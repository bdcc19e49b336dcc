/*
 * test_multiarc.c - the joint estimator (lib/multiarc.c) against
 * independent answers:
 *  - one arc seen by one radar (mode (b) with one arc) against the
 *    single-arc estimator sc_estimate on the same data: a second
 *    implementation of the same least-squares problem (one 9x9 matrix
 *    instead of blocks);
 *  - the block-eliminated step and covariance against a dense solve of
 *    the full normal matrix built here, from sc_obs_predict, for four arcs,
 *    two radars and a time-tag bias (31 parameters);
 *  - noise-free data: the truth the simulator used;
 *  - a 1 ms time-tag error: biased zero values without dT; recovered within
 *    3 sigma with a second radar as the time reference;
 *  - limits and diagnostics.
 * Scenario: tools/common/multiscen.c, full 20x20 field + Sun + Moon in
 * simulator and estimator, at 2 Hz to keep the program short (the 10 Hz
 * figures are selfcal-multimc's, docs/multiarc.md).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "testutil.h"
#include "multiscen.h"
#include "selfcal/estimate.h"

#define NODES 2048
#define RATE_HZ 2.0

static sc_traj_node g_nodes[NODES];
static sc_ma_work g_ws;
static sc_ma_result g_res;

static void
build(multiscen *ms, int config, int noisy)
{
    ms_defaults(ms, config);
    ms->rate_hz = RATE_HZ;
    assert_int_equal(ms_build(ms), SC_OK);
    if (noisy)
        ms_noise(ms, 11);
}

/* ---- mode (b) with one arc = sc_estimate ------------------------------- */

static void
test_one_arc_equals_single_arc(void **state)
{
    static multiscen ms;
    sc_est_config ec;
    sc_est_result er;
    int i, k;
    (void)state;
    build(&ms, MS_SINGLE, 1);
    sc_est_defaults(&ec);
    ec.force = &ms.fm_est[0];
    assert_int_equal(sc_estimate(&ec, &ms.st[0], &ms.fr_est[0], ms.track[0].obs, ms.track[0].n,
                                 NULL, g_nodes, NODES, NULL, &er), SC_OK);
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    /* the estimates to 1e-9 relative (the requirement): both follow
     * the same iteration, so only the linear algebra's rounding differs.
     * Covariances are inverses of the normal matrix: their rounding is
     * ~eps / rcond of the scaled 9x9 matrix in each method, so they are
     * held to ctol = 1e-9 + 16 eps / rcond (stated, printed) */
    const double ctol = 1e-9 + 16.0 * 2.2e-16 / er.rcond;
    printf("  iterations: single %d, joint %d; rcond %.3g: covariance tolerance %.3g\n",
           er.iterations, g_res.iterations, er.rcond, ctol);
    for (i = 0; i < 3; i++) {
        printf("  bias %d: %.17g vs %.17g, sigma rel diff %.2e\n", i, g_res.p.bias[0][i],
               er.bias[i], g_res.bias_sigma[0][i] / er.sigma[6 + i] - 1.0);
        tu_close_rel(g_res.p.bias[0][i], er.bias[i], 1e-9, 0.0, "bias");
        tu_close_rel(g_res.bias_sigma[0][i], er.sigma[6 + i], ctol, 0.0, "bias sigma");
        tu_close(g_res.bias_orbit_corr[0][i], er.bias_orbit_corr[i], ctol, "bias-orbit corr");
        for (k = 0; k < 3; k++) {
            double scale = sqrt(er.reduced.n[i > k ? i : k][i > k ? i : k] *
                                er.reduced.n[i > k ? k : i][i > k ? k : i]);
            tu_close(g_res.info_b[i][k], er.reduced.n[i > k ? i : k][i > k ? k : i],
                     ctol * scale, "reduced information");
            tu_close(g_res.cov_b[i][k], er.cov[6 + i][6 + k],
                     ctol * er.sigma[6 + i] * er.sigma[6 + k], "bias covariance");
        }
    }
    for (k = 0; k < 6; k++) {
        /* the state to 1e-9 of its formal sigma (1e-9 of |r| would be
         * 7 mm, no test at all) */
        tu_close(g_res.p.x[0][k], er.x0[k], 1e-9 * er.sigma[k], "state");
        tu_close_rel(g_res.x_sigma[0][k], er.sigma[k], ctol, 0.0, "state sigma");
    }
    tu_close_rel(g_res.sigma0_sq, er.sigma0_sq, 1e-9, 0.0, "variance factor");
    ms_free(&ms);
}

/* ---- block elimination = dense solve ----------------------------------- */

/* the combined problem: sats3's three arcs seen by radar 0, and radars2's
 * arc seen by radars 0 and 1; radar 1 estimates dT */
static void
combined(multiscen *a, multiscen *b, sc_ma_problem *pb)
{
    int k;
    build(a, MS_SATS3, 1);
    build(b, MS_RADARS2, 1);
    *pb = a->pb;
    sc_ma_add_arc(pb, &b->fr_est[0], &b->fm_est[0]);
    pb->radar[sc_ma_add_radar(pb, &b->st[1])].estimate_dt = 1;
    for (k = 0; k < b->n_tracks; k++)
        sc_ma_add_track(pb, 3, b->track[k].radar, b->track[k].obs, b->track[k].n);
}

#define NPD (4 * 6 + 3 + 4)

/* parameter index in the dense layout: arcs first, then biases */
static int
dense_bias(int q, int i)
{
    return 24 + (q == 0 ? i : 3 + i);
}

/* the trajectory of arc k over the span sc_ma_solve uses (multiarc.h:
 * the tags of all its tracks, padded by 1 s + |dT|, and T0), so that both
 * evaluate the same nodes and only the linear algebra is compared */
static void
arc_traj(const sc_ma_problem *pb, const sc_ma_params *p, int k, sc_traj *tr)
{
    double lo = 0.0, hi = 0.0, pad = 1.0;
    int j;
    for (j = 0; j < pb->n_tracks; j++) {
        const sc_ma_track *t = &pb->track[j];
        if (t->arc == k)
            pad = fmax(pad, 1.0 + fabs(p->bias[t->radar][3]));
    }
    for (j = 0; j < pb->n_tracks; j++) {
        const sc_ma_track *t = &pb->track[j];
        if (t->arc != k)
            continue;
        lo = fmin(lo, sc_time_diff(t->obs[0].t, pb->arc[k].fr->t0) - pad);
        hi = fmax(hi, sc_time_diff(t->obs[t->n - 1].t, pb->arc[k].fr->t0) + pad);
    }
    sc_traj_init(tr, g_nodes, NODES);
    assert_true(sc_propagate(&pb->prop, sc_force_accel_cb, (void *)pb->arc[k].force, p->x[k],
                             0.0, lo, hi, tr) >= 0);
}

/* the full normal matrix at p, built here */
static void
dense_normals(const sc_ma_problem *pb, const sc_ma_params *p, double *n, double *b)
{
    int j, k, i, a, c, arc;
    memset(n, 0, NPD * NPD * sizeof(double));
    memset(b, 0, NPD * sizeof(double));
    for (arc = 0; arc < pb->n_arcs; arc++) {
        sc_traj tr;
        arc_traj(pb, p, arc, &tr);
        for (j = 0; j < pb->n_tracks; j++) {
            const sc_ma_track *t = &pb->track[j];
            const sc_ma_radar *rd = &pb->radar[t->radar];
            const sc_iframe *fr = pb->arc[t->arc].fr;
            if (t->arc != arc)
                continue;
            for (k = 0; k < t->n; k++) {
                const sc_obs *o = &t->obs[k];
                const double *bs = p->bias[t->radar];
                double tt = sc_time_diff(o->t, fr->t0) - (rd->estimate_dt ? bs[3] : 0.0), r[3];
                sc_obs_pred pr;
                assert_int_equal(sc_obs_predict(&pb->obs, rd->st, fr, &tr, tt, 1, &pr), SC_OK);
                r[0] = o->range_m - (pr.range_m + bs[0]);
                r[1] = sc_wrap_pi(o->az_rad - (pr.az_rad + bs[1]));
                r[2] = o->el_rad - (pr.el_rad + bs[2]);
                for (i = 0; i < 3; i++) {
                    double h[NPD] = {0}, w = 1.0 / (rd->sigma[i] * rd->sigma[i]);
                    for (a = 0; a < 6; a++)
                        h[6 * t->arc + a] = pr.dh_dx0[i][a];
                    h[dense_bias(t->radar, i)] = 1.0;
                    if (rd->estimate_dt)
                        h[dense_bias(t->radar, 3)] = -pr.rate[i];
                    for (a = 0; a < NPD; a++) {
                        for (c = 0; c < NPD; c++)
                            n[a * NPD + c] += h[a] * w * h[c];
                        b[a] += h[a] * w * r[i];
                    }
                }
            }
        }
    }
}

static void
test_block_equals_dense(void **state)
{
    static multiscen a, b;
    static sc_ma_problem pb;
    static double n[NPD * NPD], rhs[NPD], s[NPD];
    sc_ma_params p, dp;
    gsl_matrix_view nv = gsl_matrix_view_array(n, NPD, NPD);
    gsl_vector_view bv = gsl_vector_view_array(rhs, NPD);
    int k, i, q, c;
    (void)state;
    combined(&a, &b, &pb);
    /* a point away from the solution: truth + 50 m, 0.05 m/s, biases off */
    memset(&p, 0, sizeof(p));
    for (k = 0; k < 4; k++)
        for (i = 0; i < 6; i++)
            p.x[k][i] = (k < 3 ? a.x0_true[k][i] : b.x0_true[0][i]) + (i < 3 ? 50.0 : 0.05);
    p.bias[1][3] = 2e-3;
    assert_int_equal(sc_ma_linear_step(&pb, &p, &g_ws, g_nodes, NODES, &dp, &g_res), SC_OK);
    dense_normals(&pb, &p, n, rhs);
    /* dense solve: scaled Cholesky of the whole 31x31 matrix (GSL) */
    for (i = 0; i < NPD; i++)
        s[i] = 1.0 / sqrt(n[i * NPD + i]);
    for (i = 0; i < NPD; i++) {
        for (c = 0; c < NPD; c++)
            n[i * NPD + c] *= s[i] * s[c];
        rhs[i] *= s[i];
    }
    assert_int_equal(gsl_linalg_cholesky_decomp1(&nv.matrix), 0);
    assert_int_equal(gsl_linalg_cholesky_svx(&nv.matrix, &bv.vector), 0);
    assert_int_equal(gsl_linalg_cholesky_invert(&nv.matrix), 0);
    /* step and covariance to 1e-9 of the step (or of the sigma if larger,
     * for steps that are near zero) and of sqrt(C_ii C_jj) */
    for (k = 0; k < 4; k++)
        for (i = 0; i < 6; i++) {
            int d = 6 * k + i;
            double want = rhs[d] * s[d], sig = sqrt(n[d * NPD + d]) * s[d];
            tu_close(dp.x[k][i], want, 1e-9 * fmax(fabs(want), sig), "state step");
            tu_close(g_res.x_sigma[k][i], sig, 1e-9 * sig, "state sigma");
        }
    for (q = 0; q < 2; q++)
        for (i = 0; i < (q ? 4 : 3); i++) {
            int d = dense_bias(q, i), ib = g_res.bias_index[q][i];
            double want = rhs[d] * s[d], sig = sqrt(n[d * NPD + d]) * s[d];
            tu_close(dp.bias[q][i], want, 1e-9 * fmax(fabs(want), sig), "bias step");
            for (c = 0; c < 7; c++) {
                int e = 24 + c, qc = c < 3 ? 0 : 1, ic = c < 3 ? c : c - 3;
                int jb = g_res.bias_index[qc][ic];
                double cw = n[d * NPD + e] * s[d] * s[e];
                tu_close(g_res.cov_b[ib][jb], cw, 1e-9 * sig * sqrt(n[e * NPD + e]) * s[e],
                         "bias covariance");
            }
        }
    printf("  31 parameters: dT step %.6g ms (dense %.6g ms), rcond bias %.3g, arcs %.3g\n",
           dp.bias[1][3] * 1e3, rhs[dense_bias(1, 3)] * s[dense_bias(1, 3)] * 1e3,
           g_res.rcond_bias, g_res.rcond_arc_min);
    ms_free(&a);
    ms_free(&b);
}

/* ---- noise-free: the truth --------------------------------------------- */

static void
check_truth(multiscen *ms, const char *what)
{
    int q, i, k;
    assert_int_equal(sc_ma_solve(&ms->pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    printf("  %s noise-free: R0 %+.2e m, A0 %+.2e mrad, E0 %+.2e mrad (radar 0)\n", what,
           g_res.p.bias[0][0] - ms->bias[0][0], (g_res.p.bias[0][1] - ms->bias[0][1]) * 1e3,
           (g_res.p.bias[0][2] - ms->bias[0][2]) * 1e3);
    /* the simulator integrates to 1e-13 relative, the estimator to 1e-12
     * (sim.h): orbit differences of ~1e-5 m over an arc, so biases within
     * 1e-3 m and 1e-8 rad (1e-5 mrad) and states within 1 cm of the truth
     * are a margin of 100 over that and far below any noise effect */
    for (q = 0; q < ms->n_radars; q++)
        for (i = 0; i < 3; i++)
            if (g_res.bias_index[q][i] >= 0)
                TU_CLOSE(g_res.p.bias[q][i], ms->bias[q][i], i ? 1e-8 : 1e-3);
    for (k = 0; k < ms->n_arcs; k++)
        for (i = 0; i < 3; i++)
            TU_CLOSE(g_res.p.x[k][i], ms->x0_true[k][i], 1e-2);
}

static void
test_noise_free_truth(void **state)
{
    static const int cfg[] = {MS_LINKED, MS_INDEP, MS_SATS3, MS_RADARS2, MS_RADARS2REF};
    int c;
    (void)state;
    for (c = 0; c < 5; c++) {
        static multiscen ms;
        build(&ms, cfg[c], 0);
        check_truth(&ms, ms_config_names[cfg[c]]);
        ms_free(&ms);
    }
}

/* ---- time-tag bias ------------------------------------------------------ */

static void
test_time_tag_bias(void **state)
{
    static multiscen ms;
    int i;
    (void)state;
    /* single arc, noise-free, dT = 1 ms not estimated.  A clock offset of
     * the only radar is a shift of the orbit in time: the fit takes
     * X(T0) = X_true(T0 - dT) = X_true(T0) - v dT (7.5 m along track) and
     * the zero values are untouched; only the station's own motion in
     * dT (0.36 m at 40 N) cannot be mimicked by the orbit.  So: biases at
     * the noise-free floor of check_truth, the state off by -v dT within
     * 0.5 m (that station motion) */
    ms_defaults(&ms, MS_SINGLE);
    ms.rate_hz = RATE_HZ;
    ms.bias[0][3] = 1e-3;
    assert_int_equal(ms_build(&ms), SC_OK);
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    printf("  single arc, 1 ms not estimated: R0 err %+.2e m, A0 err %+.2e mrad; state off "
           "by %.3f m (v dT = %.3f m)\n", g_res.p.bias[0][0] - ms.bias[0][0],
           (g_res.p.bias[0][1] - ms.bias[0][1]) * 1e3,
           sqrt(pow(g_res.p.x[0][0] - ms.x0_true[0][0], 2) +
                pow(g_res.p.x[0][1] - ms.x0_true[0][1], 2) +
                pow(g_res.p.x[0][2] - ms.x0_true[0][2], 2)),
           1e-3 * sqrt(pow(ms.x0_true[0][3], 2) + pow(ms.x0_true[0][4], 2) +
                       pow(ms.x0_true[0][5], 2)));
    for (i = 0; i < 3; i++)
        TU_CLOSE(g_res.p.bias[0][i], ms.bias[0][i], i ? 1e-8 : 1e-3);
    for (i = 0; i < 3; i++)
        TU_CLOSE(g_res.p.x[0][i] - ms.x0_true[0][i], -ms.x0_true[0][3 + i] * 1e-3, 0.5);
    ms_free(&ms);

    /* two radars, radar 1 the time reference, dT of radar 0 estimated,
     * with the seed's noise: dT and the zero values within 3 sigma */
    ms_defaults(&ms, MS_RADARS2);
    ms.rate_hz = RATE_HZ;
    ms.bias[0][3] = 1e-3;
    ms.estimate_dt = 1;
    assert_int_equal(ms_build(&ms), SC_OK);
    ms_noise(&ms, 5);
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    printf("  two radars, dT estimated: dT %.4f ms (sigma %.4f), corr with orbit %.4f\n",
           g_res.p.bias[0][3] * 1e3, g_res.bias_sigma[0][3] * 1e3, g_res.bias_orbit_corr[0][3]);
    for (i = 0; i < 4; i++)
        TU_CLOSE(g_res.p.bias[0][i], ms.bias[0][i], 3.0 * g_res.bias_sigma[0][i]);
    for (i = 0; i < 3; i++)
        TU_CLOSE(g_res.p.bias[1][i], ms.bias[1][i], 3.0 * g_res.bias_sigma[1][i]);
    /* and the same data without dT: A0 off by many sigmas */
    ms.pb.radar[0].estimate_dt = 0;
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    printf("  two radars, dT ignored: A0 err %+.4f mrad = %.1f sigma\n",
           (g_res.p.bias[0][1] - ms.bias[0][1]) * 1e3,
           (g_res.p.bias[0][1] - ms.bias[0][1]) / g_res.bias_sigma[0][1]);
    assert_true(fabs(g_res.p.bias[0][1] - ms.bias[0][1]) > 5.0 * g_res.bias_sigma[0][1]);
    ms_free(&ms);
}

/* one radar alone cannot tell a clock offset from an along-track shift of
 * the orbit (the only difference is the station's motion in dT, 0.36 m):
 * two linked passes must be refused as ill-conditioned, not "solved" */
static void
test_time_tag_one_radar_refused(void **state)
{
    static multiscen ms;
    char text[2048];
    int st;
    (void)state;
    ms_defaults(&ms, MS_LINKED);
    ms.rate_hz = RATE_HZ;
    ms.bias[0][3] = 1e-3;
    ms.estimate_dt = 1;
    assert_int_equal(ms_build(&ms), SC_OK);
    st = sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res);
    printf("  linked passes, dT estimated: status %d (%s)\n", st, g_res.why);
    assert_int_equal(st, SC_ESINGULAR);
    assert_non_null(strstr(g_res.why, "ill-conditioned"));
    (void)text;
    ms_free(&ms);
}

/* ---- limits and diagnostics --------------------------------------------- */

static void
test_limits(void **state)
{
    static sc_ma_problem pb;
    static multiscen ms;
    sc_iframe fr;
    sc_station st;
    sc_obs o;
    int k;
    (void)state;
    memset(&fr, 0, sizeof(fr));
    memset(&st, 0, sizeof(st));
    memset(&o, 0, sizeof(o));
    sc_ma_defaults(&pb);
    for (k = 0; k < SC_MA_MAX_ARCS; k++)
        assert_int_equal(sc_ma_add_arc(&pb, &fr, NULL), k);
    assert_int_equal(sc_ma_add_arc(&pb, &fr, NULL), SC_EFULL);
    for (k = 0; k < SC_MA_MAX_RADARS; k++)
        assert_int_equal(sc_ma_add_radar(&pb, &st), k);
    assert_int_equal(sc_ma_add_radar(&pb, &st), SC_EFULL);
    for (k = 0; k < SC_MA_MAX_TRACKS; k++)
        assert_int_equal(sc_ma_add_track(&pb, 0, 0, &o, 1), k);
    assert_int_equal(sc_ma_add_track(&pb, 0, 0, &o, 1), SC_EFULL);
    assert_int_equal(sc_ma_add_track(&pb, SC_MA_MAX_ARCS, 0, &o, 1), SC_EINVAL);
    /* a problem filled past the limits by hand: refused, and the reason
     * names the limit */
    pb.n_arcs = SC_MA_MAX_ARCS + 1;
    assert_int_equal(sc_ma_solve(&pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_EFULL);
    assert_non_null(strstr(g_res.why, "SC_MA_MAX_ARCS"));
    /* an arc without a track */
    build(&ms, MS_SINGLE, 1);
    pb = ms.pb;
    sc_ma_add_arc(&pb, &ms.fr_est[0], &ms.fm_est[0]);
    assert_int_equal(sc_ma_solve(&pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_ENODATA);
    assert_non_null(strstr(g_res.why, "no track"));
    ms_free(&ms);
}

static void
test_diagnostics(void **state)
{
    static multiscen ms;
    char text[2048];
    int n;
    (void)state;
    /* single arc: A0's correlation with the orbit above 0.99 (sc_estimate
     * reports 0.9999 on this pass) - the text must say so and advise */
    build(&ms, MS_SINGLE, 1);
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    n = sc_ma_diag_text(&ms.pb, &g_res, text, (int)sizeof(text));
    printf("%s", text);
    assert_true(n > 0 && n < (int)sizeof(text));
    assert_true(g_res.warn & SC_MA_WARN_BIAS_CORRELATED);
    assert_non_null(strstr(text, "azimuth bias A0"));
    assert_non_null(strstr(text, "poorly determined"));
    assert_non_null(strstr(text, "second arc"));
    /* truncation keeps the text terminated and reports the full length */
    assert_int_equal(sc_ma_diag_text(&ms.pb, &g_res, text, 16), n);
    assert_int_equal((int)strlen(text), 15);
    ms_free(&ms);
    /* two radars: A0 no longer tied to the orbit */
    build(&ms, MS_RADARS2REF, 1);
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    sc_ma_diag_text(&ms.pb, &g_res, text, (int)sizeof(text));
    printf("%s", text);
    assert_true(g_res.bias_orbit_corr[0][1] < 0.9);
    ms_free(&ms);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_arc_equals_single_arc),
        cmocka_unit_test(test_block_equals_dense),
        cmocka_unit_test(test_noise_free_truth),
        cmocka_unit_test(test_time_tag_bias),
        cmocka_unit_test(test_time_tag_one_radar_refused),
        cmocka_unit_test(test_limits),
        cmocka_unit_test(test_diagnostics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
