/*
 * test_campaign.c - the campaign solve (lib/campaign.c) against
 * independent answers:
 *  - the global partials against the preprocessing's step-4 model
 *    (sc_prep_pointing_terms, written separately) by central differences;
 *  - equivalences to 1e-9: a campaign of one pass with the zero set =
 *    sc_estimate; one cluster of two passes = sc_ma_solve's linked arc;
 *    independent passes = the fusion (sc_fuse) of each pass's reduced
 *    bias information at the solution;
 *  - the gates: a term the passes cannot see is held and says why; a
 *    manoeuvre between two passes fails the link gate and splits them;
 *  - recovery on a 3-day, 3-satellite simulated campaign with a truth
 *    richer than the estimator (campscen.h: 40x40 + drag [+ SRP] against
 *    20x20 + a drag scale) and every pointing term: each term within 3
 *    sigma; the same passes with the pointing terms left out move the
 *    zero values by many sigma.
 * The 7-day figures and the Monte Carlo are bench/bench_campaign's and
 * tools/selfcal-campmc's (README).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "campscen.h"
#include "multiscen.h"
#include "selfcal/estimate.h"
#include "selfcal/fusion.h"

#define NODES 2048

static sc_traj_node g_nodes[NODES];
static sc_ma_work g_ws;
static sc_ma_result g_mres;

static void *
camp_buf(const sc_camp_config *c, const sc_camp_pass *ps, int n, size_t *size)
{
    void *b;
    *size = sc_camp_work_size(c, ps, n, 1);
    assert_true(*size > 0);
    b = malloc(*size);
    assert_non_null(b);
    return b;
}

/* the configuration that makes a campaign the older solves' problem:
 * no editing, no gates, no drag, tight convergence */
static void
plain_config(const multiscen *ms, sc_camp_config *c, sc_camp_radar *r)
{
    sc_camp_defaults(c);
    c->force = &ms->fm_est[0];
    c->edit_k = 0.0;
    c->gate = 0;
    c->drag_after_revs = -1.0;
    c->obs_max_sigma_ratio = 1e30;
    c->conv_tol = 1e-9;
    c->max_iter = 80;
    c->min_obs = 20;
    sc_camp_radar_defaults(r, &ms->st[0]);
    r->estimate = SC_CT_ZERO_SET;
    memcpy(r->sigma, ms->sigma, sizeof(r->sigma));
}

static void
ms_build2(multiscen *ms, int config)
{
    ms_defaults(ms, config);
    ms->rate_hz = 2.0;
    assert_int_equal(ms_build(ms), SC_OK);
    ms_noise(ms, 11);
}

static void
set_pass(sc_camp_pass *p, const multiscen *ms, int k)
{
    memset(p, 0, sizeof(*p));
    p->target = ms->track[k].sat;
    p->radar = 0;
    p->obs = ms->track[k].obs;
    p->n = ms->track[k].n;
}

/* ---- partials ----------------------------------------------------------- */

static void
test_partials_match_step4(void **state)
{
    /* every angle term of step 4 (prep.h) as the campaign writes it,
     * differenced: the derivative of dA, dE with respect to each term at
     * 40 measured directions; step 4 is linear in its terms except the
     * tilt (first order there too), so central differences of 1e-6 rad
     * are exact to rounding: 1e-9 relative */
    static const double az[5] = {0.1, 1.3, 2.9, 4.0, 5.9}, el[8] = {
        0.05, 0.2, 0.5, 0.8, 1.0, 1.2, 1.4, 1.5};
    int i, j, t;
    (void)state;
    for (i = 0; i < 5; i++)
        for (j = 0; j < 8; j++) {
            double d[3][SC_CT_N], rate[3] = {7000.0, 0.01, -0.002}, refr[2] = {2.4, 3e-4};
            sc_camp_partials(az[i], el[j], 1.2e6, rate, refr, d);
            for (t = SC_CT_IA; t <= SC_CT_TF; t++) {
                sc_prep_pointing pp, pm;
                double h = 1e-6, dap, dep, dam, dem, tn = 0.0, te = 0.0;
                memset(&pp, 0, sizeof(pp));
                switch (t) {
                case SC_CT_IA: pp.az_zero_rad = h; break;
                case SC_CT_IE: pp.el_zero_rad = h; break;
                case SC_CT_CA: pp.collimation_rad = h; break;
                case SC_CT_NPAE: pp.nonorth_rad = h; break;
                case SC_CT_TF: pp.droop_rad = h; break;
                case SC_CT_TN: tn = h; break;
                case SC_CT_TE: te = h; break;
                default: break;
                }
                pm = pp;
                if (t == SC_CT_TN || t == SC_CT_TE) {
                    pp.tilt_rad = pm.tilt_rad = h;
                    pp.tilt_az_rad = atan2(te, tn);
                    pm.tilt_az_rad = atan2(-te, -tn);
                } else {
                    pm.az_zero_rad = -pp.az_zero_rad;
                    pm.el_zero_rad = -pp.el_zero_rad;
                    pm.collimation_rad = -pp.collimation_rad;
                    pm.nonorth_rad = -pp.nonorth_rad;
                    pm.droop_rad = -pp.droop_rad;
                }
                sc_prep_pointing_terms(&pp, az[i], el[j], &dap, &dep);
                sc_prep_pointing_terms(&pm, az[i], el[j], &dam, &dem);
                tu_close((dap - dam) / (2 * h), d[1][t], 1e-9 * (1.0 + fabs(d[1][t])), "dA");
                tu_close((dep - dem) / (2 * h), d[2][t], 1e-9 * (1.0 + fabs(d[2][t])), "dE");
            }
            /* range: R = (1 + RS) R_true + R0 + KR delay; dT: minus the rates */
            tu_close(d[0][SC_CT_RS], 1.2e6, 0.0, "dR/dRS");
            tu_close(d[0][SC_CT_R0], 1.0, 0.0, "dR/dR0");
            tu_close(d[0][SC_CT_KR], 2.4, 0.0, "dR/dKR");
            tu_close(d[2][SC_CT_KR], 3e-4, 0.0, "dE/dKR");
            tu_close(d[1][SC_CT_ACEC], cos(az[i]), 1e-15, "dA/dACEC");
            tu_close(d[1][SC_CT_ACES], sin(az[i]), 1e-15, "dA/dACES");
            tu_close(d[0][SC_CT_DT], -7000.0, 0.0, "dR/dDT");
        }
}

/* ---- equivalences ------------------------------------------------------- */

static void
test_one_pass_equals_pass_solve(void **state)
{
    static multiscen ms;
    sc_est_config ec;
    sc_est_result er;
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_pass p;
    sc_camp_result res;
    size_t size;
    void *buf;
    int i;
    (void)state;
    ms_build2(&ms, MS_SINGLE);
    sc_est_defaults(&ec);
    ec.force = &ms.fm_est[0];
    ec.edit_k = 0.0;
    ec.conv_tol = 1e-9;
    ec.max_iter = 80;
    assert_int_equal(sc_estimate(&ec, &ms.st[0], &ms.fr_est[0], ms.track[0].obs, ms.track[0].n,
                                 NULL, g_nodes, NODES, NULL, &er), SC_OK);
    plain_config(&ms, &c, &r);
    set_pass(&p, &ms, 0);
    buf = camp_buf(&c, &p, 1, &size);
    assert_int_equal(sc_camp_solve(&c, &r, 1, &p, 1, buf, size, &res), SC_OK);
    printf("  one pass: R0 %.9f / %.9f m, A0 %.12f / %.12f mrad\n", res.term[0][0].value,
           er.bias[0], res.term[0][1].value * 1e3, er.bias[1] * 1e3);
    /* the estimate to 1e-9 of its sigma; sigmas and the state's to 1e-9
     * relative plus the covariance's rounding (~eps / rcond, rcond of the
     * scaled 9x9 matrix; printed) */
    {
        const double ctol = 1e-9 + 16.0 * 2.2e-16 / er.rcond;
        for (i = 0; i < 3; i++) {
            tu_close(res.term[0][i].value, er.bias[i], 1e-9 * er.sigma[6 + i], "zero value");
            tu_close_rel(res.term[0][i].sigma, er.sigma[6 + i], ctol, 0.0, "its sigma");
        }
        for (i = 0; i < 6; i++) {
            tu_close(res.cluster[0].x[i], er.x0[i], 1e-9 * er.sigma[i], "state");
            tu_close_rel(res.cluster[0].sigma[i], er.sigma[i], ctol, 0.0, "state sigma");
        }
        tu_close_rel(res.sigma0_sq, er.sigma0_sq, 1e-9, 0.0, "variance factor");
    }
    assert_int_equal(res.n_clusters, 1);
    assert_int_equal(res.cluster[0].link, SC_CAMP_LINK_SINGLE);
    free(buf);
    ms_free(&ms);
}

static void
test_two_passes_equal_linked_arc(void **state)
{
    static multiscen ms;
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_pass p[2];
    sc_camp_result res;
    size_t size;
    void *buf;
    int i, k;
    (void)state;
    ms_build2(&ms, MS_LINKED);
    ms.pb.edit_k = 0.0;
    ms.pb.conv_tol = 1e-9;
    ms.pb.max_iter = 80;
    assert_int_equal(sc_ma_solve(&ms.pb, NULL, &g_ws, g_nodes, NODES, &g_mres), SC_OK);
    plain_config(&ms, &c, &r);
    for (k = 0; k < 2; k++)
        set_pass(&p[k], &ms, k);
    buf = camp_buf(&c, p, 2, &size);
    assert_int_equal(sc_camp_solve(&c, &r, 1, p, 2, buf, size, &res), SC_OK);
    assert_int_equal(res.n_clusters, 1);
    assert_int_equal(res.cluster[0].n_pass, 2);
    /* the same epoch: the first pass is the higher one (70 deg vs 13) */
    tu_close(sc_time_diff(res.cluster[0].t0, ms.fr_est[0].t0), 0.0, 1e-9, "epoch");
    printf("  linked: A0 %.12f / %.12f mrad (sigma %.3g / %.3g)\n", res.term[0][1].value * 1e3,
           g_mres.p.bias[0][1] * 1e3, res.term[0][1].sigma * 1e3, g_mres.bias_sigma[0][1] * 1e3);
    {
        const double ctol = 1e-9 + 16.0 * 2.2e-16 / fmin(g_mres.rcond_bias, g_mres.rcond_arc_min);
        for (i = 0; i < 3; i++) {
            tu_close(res.term[0][i].value, g_mres.p.bias[0][i], 1e-9 * g_mres.bias_sigma[0][i],
                     "zero value");
            tu_close_rel(res.term[0][i].sigma, g_mres.bias_sigma[0][i], ctol, 0.0, "sigma");
        }
        for (i = 0; i < 6; i++) {
            tu_close(res.cluster[0].x[i], g_mres.p.x[0][i], 1e-9 * g_mres.x_sigma[0][i], "state");
            tu_close_rel(res.cluster[0].sigma[i], g_mres.x_sigma[0][i], ctol, 0.0,
                         "state sigma");
        }
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++)
                tu_close(res.cov[i][k], g_mres.cov_b[i][k],
                         ctol * g_mres.bias_sigma[0][i] * g_mres.bias_sigma[0][k], "cov");
    }
    free(buf);
    ms_free(&ms);
}

static void
test_independent_passes_equal_fusion(void **state)
{
    static multiscen ms;
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_pass p[2];
    sc_camp_result res;
    sc_fusion f;
    double b[SC_FUSE_NB_MAX], cov[SC_FUSE_NB_MAX][SC_FUSE_NB_MAX];
    size_t size;
    void *buf;
    int i, k, outcome, st;
    double rc_min = 1.0, ctol;
    (void)state;
    ms_build2(&ms, MS_INDEP);
    /* one gravity field for both passes, as the campaign has (its template's:
     * the field's time-variable terms at the first pass's epoch; per-arc
     * epochs 100 min apart move the covariances by 1e-8, measured) */
    ms.fm_est[1].field = &ms.field_est[0];
    plain_config(&ms, &c, &r);
    c.link_window_revs = 0.0;
    for (k = 0; k < 2; k++)
        set_pass(&p[k], &ms, k);
    buf = camp_buf(&c, p, 2, &size);
    assert_int_equal(sc_camp_solve(&c, &r, 1, p, 2, buf, size, &res), SC_OK);
    assert_int_equal(res.n_clusters, 2);
    /* each pass's reduced bias information at the campaign's solution
     * (its state, the common zero values), from the multi-arc algebra
     * (sc_ma_linear_step) on that pass alone, fused */
    assert_int_equal(sc_fuse_init(&f, 3, 0.0), SC_OK);
    f.gate_chi2 = 1e30;
    for (k = 0; k < 2; k++) {
        sc_ma_problem pb;
        sc_ma_params pp, dp;
        sc_fuse_pass fp;
        int cl = res.pass[k].cluster, nb;
        double lam[4][4], eta[4], blin[4];
        sc_ma_defaults(&pb);
        sc_ma_add_arc(&pb, &ms.fr_est[k], &ms.fm_est[k]);
        pb.radar[sc_ma_add_radar(&pb, &ms.st[0])].sigma[0] = ms.sigma[0];
        memcpy(pb.radar[0].sigma, ms.sigma, sizeof(ms.sigma));
        sc_ma_add_track(&pb, 0, 0, ms.track[k].obs, ms.track[k].n);
        pb.edit_k = 0.0;
        tu_close(sc_time_diff(res.cluster[cl].t0, ms.fr_est[k].t0), 0.0, 1e-9, "epoch");
        memset(&pp, 0, sizeof(pp));
        memcpy(pp.x[0], res.cluster[cl].x, 6 * sizeof(double));
        for (i = 0; i < 3; i++)
            pp.bias[0][i] = res.term[0][i].value;
        st = sc_ma_linear_step(&pb, &pp, &g_ws, g_nodes, NODES, &dp, &g_mres);
        if (st < 0)
            printf("  sc_ma_linear_step: %s\n", g_mres.why);
        assert_int_equal(st, SC_OK);
        assert_int_equal(sc_ma_radar_info(&g_mres, 0, &nb, lam, eta, blin), SC_OK);
        rc_min = fmin(rc_min, fmin(g_mres.rcond_bias, g_mres.rcond_arc_min));
        memset(&fp, 0, sizeof(fp));
        fp.t = ms.fr_est[k].t0;
        fp.nb = 3;
        for (i = 0; i < 3; i++) {
            memcpy(fp.lambda[i], lam[i], 3 * sizeof(double));
            fp.eta[i] = eta[i];
            fp.b_lin[i] = blin[i];
        }
        {
            double chi2;
            assert_int_equal(sc_fuse_add(&f, &fp, &outcome, &chi2), SC_OK);
        }
    }
    assert_int_equal(sc_fuse_estimate(&f, NULL, b, cov, NULL), SC_OK);
    /* covariances are inverses through the arc blocks (scaled rcond ~1e-7)
     * and a Schur complement that cancels all but 1 - R^2 of each bias's
     * information (rcond_bias): two codes summing in different orders
     * differ by ~eps / rcond relative; the tolerance is 1e-9 + 16 eps /
     * (the smallest of them), as in the other equivalences (printed; the
     * measured difference is 1e-8) */
    ctol = 1e-9 + 16.0 * 2.2e-16 / rc_min;
    printf("  smallest rcond %.3g: covariance tolerance %.3g\n", rc_min, ctol);
    /* the fusion is the joint solution linearised at the point: it equals
     * the campaign's value plus one more Gauss-Newton step of the joint
     * problem from there (ms.pb: the two passes as two arcs, the multi-arc
     * algebra), which is the convergence left (printed) */
    {
        sc_ma_params pp, dp;
        memset(&pp, 0, sizeof(pp));
        for (k = 0; k < 2; k++)
            memcpy(pp.x[k], res.cluster[res.pass[k].cluster].x, 6 * sizeof(double));
        for (i = 0; i < 3; i++)
            pp.bias[0][i] = res.term[0][i].value;
        ms.pb.edit_k = 0.0;
        assert_int_equal(sc_ma_linear_step(&ms.pb, &pp, &g_ws, g_nodes, NODES, &dp, &g_mres),
                         SC_OK);
        for (i = 0; i < 3; i++) {
            double want = res.term[0][i].value + dp.bias[0][i];
            printf("  fusion %d: %.12g / campaign %.12g + step %.3g sigma (sigma %.3g / %.3g)\n",
                   i, b[i], res.term[0][i].value, dp.bias[0][i] / res.term[0][i].sigma,
                   sqrt(cov[i][i]), res.term[0][i].sigma);
            tu_close(b[i], want, 1e-9 * res.term[0][i].sigma, "fused value");
            /* converged: the step left is far below the sigma */
            assert_true(fabs(dp.bias[0][i]) < 1e-6 * res.term[0][i].sigma);
            for (k = 0; k < 3; k++)
                tu_close(cov[i][k], res.cov[i][k],
                         ctol * res.term[0][i].sigma * res.term[0][k].sigma,
                         "fused covariance");
        }
    }
    free(buf);
    ms_free(&ms);
}

/* ---- gates -------------------------------------------------------------- */

/* the gate's rule on one result: an estimated term passes it, a held one
 * failed it (or had no information), and says why */
static int
check_gate_rule(const sc_camp_config *c, const sc_camp_radar *r, const sc_camp_result *res)
{
    int t, n_held = 0;
    for (t = 0; t < SC_CT_N; t++) {
        const sc_camp_term *tm = &res->term[0][t];
        double cs = r->consider_sigma[t];
        printf("  %-5s status %d sigma %.3g gate sigma %.3g (limit %.3g) vif %.3g\n",
               sc_camp_term_name(t), tm->status, tm->sigma, tm->gate_sigma,
               c->obs_max_sigma_ratio * cs, tm->vif);
        if (tm->status == SC_CAMP_ESTIMATED) {
            assert_true(tm->gate_sigma <= c->obs_max_sigma_ratio * cs);
            assert_true(tm->sigma > 0.0 && tm->sigma_consider >= tm->sigma);
        } else if (tm->status == SC_CAMP_HELD_SIGMA || tm->status == SC_CAMP_HELD_VIF ||
                   tm->status == SC_CAMP_HELD_NOINFO) {
            n_held++;
            assert_true(tm->sigma == 0.0);
            assert_true(tm->value == r->value[t]);
            assert_true(strlen(sc_camp_status_text(tm->status)) > 10);
            if (tm->status == SC_CAMP_HELD_SIGMA)
                assert_true(tm->gate_sigma > c->obs_max_sigma_ratio * cs);
            if (tm->status == SC_CAMP_HELD_VIF)
                assert_true(tm->vif > c->obs_max_vif);
        } else {
            assert_int_equal(tm->status, SC_CAMP_NOT_WANTED);
        }
    }
    assert_int_equal(res->n_held, n_held);
    return n_held;
}

static void
test_observability_gate_holds_and_says_why(void **state)
{
    /* every term of the default set and KR from one pass: the seed's
     * 70-degree pass, then the 13-degree one that follows it.  The high
     * pass determines most pointing terms formally (elevations from 10 to
     * 70 deg separate sec E, tan E and cos E); the low pass cannot (sec E,
     * tan E, cos E nearly constant and equal), so more are held there.
     * KR has no refraction values: no information in either. */
    static multiscen ms;
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_pass p;
    sc_camp_result res;
    size_t size;
    void *buf;
    int k, held[2];
    (void)state;
    ms_build2(&ms, MS_LINKED);
    for (k = 0; k < 2; k++) {
        sc_camp_defaults(&c);
        c.force = &ms.fm_est[0];
        sc_camp_radar_defaults(&r, &ms.st[0]);
        r.estimate = SC_CT_DEFAULT_SET | SC_CT_BIT(SC_CT_KR);
        set_pass(&p, &ms, k);
        buf = camp_buf(&c, &p, 1, &size);
        assert_int_equal(sc_camp_solve(&c, &r, 1, &p, 1, buf, size, &res), SC_OK);
        printf(" pass %d (max el %.0f deg):\n", k, ms.track[k].max_el_rad / SC_DEG_RAD);
        held[k] = check_gate_rule(&c, &r, &res);
        assert_int_equal(res.term[0][SC_CT_KR].status, SC_CAMP_HELD_NOINFO);
        assert_int_equal(res.term[0][SC_CT_IE].status, SC_CAMP_ESTIMATED);
        free(buf);
    }
    assert_true(held[1] > held[0]);
    assert_true(held[1] >= 4);
    ms_free(&ms);
}

static void
test_link_gate_splits_a_manoeuvre(void **state)
{
    /* the linked scenario's second pass taken from an orbit given a
     * 5 cm/s along-track kick between the passes: no single orbit joins
     * them, the gate must split; the clean pair must be kept */
    static multiscen ms;
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_pass p[2];
    sc_camp_result res;
    size_t size;
    void *buf;
    int k, pass;
    (void)state;
    ms_build2(&ms, MS_LINKED);
    for (pass = 0; pass < 2; pass++) {
        sc_camp_defaults(&c);
        c.force = &ms.fm_est[0];
        c.drag_after_revs = -1.0;
        sc_camp_radar_defaults(&r, &ms.st[0]);
        r.estimate = SC_CT_ZERO_SET;
        memcpy(r.sigma, ms.sigma, sizeof(r.sigma));
        for (k = 0; k < 2; k++)
            set_pass(&p[k], &ms, k);
        if (pass == 1) {
            /* the second pass 1.5 km along the track from where the
             * first pass's orbit puts it (its tags 0.2 s late: a
             * manoeuvre between the passes, or another object taken for
             * this one); one orbit can absorb it only with a 160 m change
             * of semi-major axis, which the first pass does not allow.
             * (40 ms, 300 m along track, is absorbed: statistic 10 against
             * 22.7.) */
            for (k = 0; k < ms.track[1].n; k++)
                ms.track[1].obs[k].t = sc_time_add(ms.track[1].obs[k].t, 0.2);
        }
        buf = camp_buf(&c, p, 2, &size);
        assert_int_equal(sc_camp_solve(&c, &r, 1, p, 2, buf, size, &res), SC_OK);
        printf("  %s: %d clusters, tested %d, split %d, statistic %.1f limit %.1f\n",
               pass ? "kicked" : "clean", res.n_clusters, res.n_links_tested,
               res.n_links_split,
               res.cluster[0].from_split ? res.cluster[0].split_chi2 : res.cluster[0].link_chi2,
               res.cluster[0].from_split ? res.cluster[0].split_limit
                                         : res.cluster[0].link_limit);
        if (pass == 0) {
            assert_int_equal(res.n_clusters, 1);
            assert_int_equal(res.cluster[0].link, SC_CAMP_LINK_KEPT);
        } else {
            assert_int_equal(res.n_links_split, 1);
            assert_int_equal(res.n_clusters, 2);
            assert_true(res.cluster[0].from_split && res.cluster[1].from_split);
            assert_true(res.cluster[0].split_chi2 > res.cluster[0].split_limit);
        }
        free(buf);
    }
    ms_free(&ms);
}

/* ---- recovery ----------------------------------------------------------- */

static campscen g_cs;

static void
test_recovery_three_days(void **state)
{
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_result res;
    size_t size;
    void *buf;
    int t, st;
    double shift[3];
    (void)state;
    cs_defaults(&g_cs);
    g_cs.days = 3.0;
    assert_int_equal(cs_build(&g_cs), SC_OK);
    assert_int_equal(cs_noise(&g_cs, 7), SC_OK);
    cs_camp_setup(&g_cs, &c, &r);
    buf = camp_buf(&c, g_cs.cp, g_cs.n_pass, &size);
    st = sc_camp_solve(&c, &r, 1, g_cs.cp, g_cs.n_pass, buf, size, &res);
    printf("  %d passes, %d clusters (%d links tested, %d split), %d iterations: %s\n",
           g_cs.n_pass, res.n_clusters, res.n_links_tested, res.n_links_split, res.iterations,
           res.why);
    assert_int_equal(st, SC_OK);
    for (t = 0; t < SC_CT_N; t++) {
        const sc_camp_term *tm = &res.term[0][t];
        const char *u;
        double s = sc_camp_term_unit_scale(t, &u), e = tm->value - g_cs.terms[t];
        if (tm->status != SC_CAMP_ESTIMATED)
            continue;
        printf("  %-5s %+.5f %s (truth %+.5f) sigma %.5f: %+.2f sigma\n", sc_camp_term_name(t),
               tm->value * s, u, g_cs.terms[t] * s, tm->sigma * s, e / tm->sigma);
        /* 3 sigma: the 99.7 % band per term */
        assert_true(fabs(e) < 3.0 * tm->sigma);
    }
    /* every term of the default set estimated in this geometry */
    for (t = 0; t <= SC_CT_RS; t++)
        assert_int_equal(res.term[0][t].status, SC_CAMP_ESTIMATED);
    for (t = 0; t < 3; t++)
        shift[t] = res.term[0][t].value;
    /* the zero set alone: the pointing terms left in the data */
    r.estimate = SC_CT_ZERO_SET;
    assert_int_equal(sc_camp_solve(&c, &r, 1, g_cs.cp, g_cs.n_pass, buf, size, &res), SC_OK);
    for (t = 0; t < 3; t++) {
        double e = res.term[0][t].value - g_cs.terms[t];
        printf("  pointing terms left out: %s moves by %+.4g (%+.1f of its sigma %.3g)\n",
               sc_camp_term_name(t), e * sc_camp_term_unit_scale(t, NULL),
               e / res.term[0][t].sigma, res.term[0][t].sigma * sc_camp_term_unit_scale(t, NULL));
        (void)shift;
    }
    /* the reason the campaign estimates the pointing model: without it the
     * azimuth and elevation zeros land many sigma off */
    assert_true(fabs(res.term[0][SC_CT_IA].value - g_cs.terms[SC_CT_IA]) >
                5.0 * res.term[0][SC_CT_IA].sigma);
    assert_true(fabs(res.term[0][SC_CT_IE].value - g_cs.terms[SC_CT_IE]) >
                5.0 * res.term[0][SC_CT_IE].sigma);
    free(buf);
    cs_free(&g_cs);
}


/*
 * The refraction coupling (campaign.h): points whose refraction was
 * removed at an elevation bias e0_prep other than the pointing model's bE
 * hold E - B'(E) (bE - e0_prep) and R - D'(E) (bE - e0_prep).  The same
 * 1-day campaign solved (1) as simulated, (2) with that perturbation
 * applied here from the TRUE terms (B' = -3.2e-4 / sin^2 E, D' = -2.3 cos E
 * / sin^2 E: an exponential atmosphere's cot E and 1/sin E laws, N0 320,
 * 2.3 m at the zenith; e0_prep = 0: the preprocessing knew no E0) and the
 * derivatives given, (3) perturbed but without them.  The model is the
 * perturbation's exact first-order form, so (2) must equal (1): within
 * 0.02 sigma per term (the iteration's convergence and the editing's
 * threshold moving with the residuals; measured 0.005); (3) must not:
 * some term moves by more than 0.1 sigma (measured: TN 0.18, TE 0.14 of
 * a 1-day sigma at this 10-degree mask; relative to the sigma it grows as
 * the square root of the span, and with lower masks as 1 / sin^2 E: the
 * daemon's 5-degree passes kept for linking).
 */
static void
test_refraction_coupling(void **state)
{
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_result r1, r2, r3;
    sc_camp_pass cp[CS_MAX_PASS];
    sc_obs *obs[CS_MAX_PASS];
    double (*de[CS_MAX_PASS])[2];
    size_t size;
    void *buf;
    int i, j, t;
    double worst2 = 0, worst3 = 0;
    const double *g = g_cs.terms;
    (void)state;
    cs_defaults(&g_cs);
    g_cs.days = 1.0;
    assert_int_equal(cs_build(&g_cs), SC_OK);
    assert_int_equal(cs_noise(&g_cs, 7), SC_OK);
    cs_camp_setup(&g_cs, &c, &r);
    buf = camp_buf(&c, g_cs.cp, g_cs.n_pass, &size);
    assert_int_equal(sc_camp_solve(&c, &r, 1, g_cs.cp, g_cs.n_pass, buf, size, &r1), SC_OK);
    for (i = 0; i < g_cs.n_pass; i++) {
        const sc_camp_pass *p = &g_cs.cp[i];
        cp[i] = *p;
        obs[i] = malloc((size_t)p->n * sizeof(*obs[i]));
        de[i] = malloc((size_t)p->n * sizeof(*de[i]));
        assert_non_null(obs[i]);
        assert_non_null(de[i]);
        for (j = 0; j < p->n; j++) {
            sc_obs o = p->obs[j];
            double se = sin(o.el_rad), ce = cos(o.el_rad);
            double be = g[SC_CT_IE] + g[SC_CT_TN] * cos(o.az_rad) + g[SC_CT_TE] * sin(o.az_rad) +
                        g[SC_CT_TF] * ce;
            de[i][j][0] = -2.3 * ce / (se * se);
            de[i][j][1] = -3.2e-4 / (se * se);
            o.range_m -= de[i][j][0] * be;
            o.el_rad -= de[i][j][1] * be;
            obs[i][j] = o;
        }
        cp[i].obs = obs[i];
        cp[i].refr_de = (const double (*)[2])de[i];
        cp[i].e0_prep = 0.0;
    }
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp, g_cs.n_pass, buf, size, &r2), SC_OK);
    for (i = 0; i < g_cs.n_pass; i++)
        cp[i].refr_de = NULL;
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp, g_cs.n_pass, buf, size, &r3), SC_OK);
    for (t = 0; t < SC_CT_N; t++) {
        const sc_camp_term *a = &r1.term[0][t];
        double d2, d3;
        if (a->status != SC_CAMP_ESTIMATED)
            continue;
        d2 = (r2.term[0][t].value - a->value) / a->sigma;
        d3 = (r3.term[0][t].value - a->value) / a->sigma;
        printf("  %-5s coupled %+.4f sigma, uncoupled %+.3f sigma\n", sc_camp_term_name(t), d2,
               d3);
        worst2 = fmax(worst2, fabs(d2));
        worst3 = fmax(worst3, fabs(d3));
    }
    assert_true(worst2 < 0.02);
    assert_true(worst3 > 0.1);
    for (i = 0; i < g_cs.n_pass; i++) {
        free(obs[i]);
        free(de[i]);
    }
    free(buf);
    cs_free(&g_cs);
}

/*
 * Incremental updates (sc_camp_update): the 1-day campaign grown a pass
 * at a time in time order with the cache, as the daemon does at every
 * pass end.  At every update only the cluster the new pass joins (or
 * starts) is solved afresh, every other one is taken from the cache; at
 * the end the result must equal a solve of the same passes without the
 * cache: every term within 1e-3 of its sigma and every sigma within
 * 1e-5 relative (the kept clusters' quadratic models differ from a
 * relinearisation at the solution by the second-order change over their
 * step since their point; measured 2e-5..6e-5 sigma in value, 2e-6 in
 * sigma; bench_campaign rolling on 3 days at 40x40: 1e-5 and 2e-8).  Then the cache
 * must notice what changed: one observation of an old pass altered ->
 * that pass's cluster is solved again (and the result is the altered
 * passes' full solve); the oldest pass dropped (the span rolling on);
 * the editing threshold changed -> nothing reused.
 */
static int
first_tag_before(const sc_camp_pass *a, const sc_camp_pass *b)
{
    return sc_time_diff(a->obs[0].t, b->obs[0].t) < 0.0;
}

static void
assert_same_solution(const sc_camp_result *inc, const sc_camp_result *full, const char *what)
{
    double wv = 0.0, ws = 0.0;
    int t;
    assert_int_equal(inc->n_clusters, full->n_clusters);
    assert_int_equal(inc->n_rows, full->n_rows);
    for (t = 0; t < SC_CT_N; t++) {
        const sc_camp_term *a = &inc->term[0][t], *b = &full->term[0][t];
        assert_int_equal(a->status, b->status);
        if (b->status != SC_CAMP_ESTIMATED)
            continue;
        wv = fmax(wv, fabs(a->value - b->value) / b->sigma);
        ws = fmax(ws, fabs(a->sigma / b->sigma - 1.0));
    }
    printf("  %s: incremental - full: largest %.2e sigma in value, %.2e in sigma "
           "(relative)\n", what, wv, ws);
    assert_true(wv < 1e-3);
    assert_true(ws < 1e-5);
}

static void
test_incremental_update_equals_full_solve(void **state)
{
    static sc_camp_lin lin[64];
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_result inc, full;
    sc_camp_cache cache;
    sc_camp_pass cp[CS_MAX_PASS];
    sc_obs *alt;
    size_t size;
    void *buf, *buf2;
    int i, j, n, np;
    (void)state;
    cs_defaults(&g_cs);
    g_cs.days = 1.0;
    assert_int_equal(cs_build(&g_cs), SC_OK);
    assert_int_equal(cs_noise(&g_cs, 7), SC_OK);
    cs_camp_setup(&g_cs, &c, &r);
    np = g_cs.n_pass;
    /* time order */
    for (i = 0; i < np; i++) {
        sc_camp_pass v = g_cs.cp[i];
        for (j = i; j > 0 && first_tag_before(&v, &cp[j - 1]); j--)
            cp[j] = cp[j - 1];
        cp[j] = v;
    }
    buf = camp_buf(&c, cp, np, &size);
    buf2 = malloc(size);
    assert_non_null(buf2);
    sc_camp_cache_init(&cache, lin, 64);
    for (n = np - 5; n <= np; n++) {
        assert_int_equal(sc_camp_update(&c, &r, 1, cp, n, buf, size, &cache, &inc), SC_OK);
        printf("  %2d passes: %2d clusters, %2d reused, %d warm, %d cold, %d iterations\n", n,
               inc.n_clusters, cache.n_reused, cache.n_warm, cache.n_cold, inc.iterations);
        if (n == np - 5) {
            assert_int_equal(cache.n_reused, 0);
            assert_int_equal(cache.n_cold, inc.n_clusters);
        } else {
            /* the new pass's cluster alone is new */
            assert_int_equal(cache.n_reused, inc.n_clusters - 1);
            assert_int_equal(cache.n_warm + cache.n_cold, 1);
        }
    }
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp, np, buf2, size, &full), SC_OK);
    assert_same_solution(&inc, &full, "grown a pass at a time");

    /* an old pass altered: one range 3 m off (an outlier the editing
     * takes; its pass's digest changes) */
    alt = malloc((size_t)cp[2].n * sizeof(*alt));
    assert_non_null(alt);
    memcpy(alt, cp[2].obs, (size_t)cp[2].n * sizeof(*alt));
    alt[cp[2].n / 2].range_m += 3.0;
    cp[2].obs = alt;
    assert_int_equal(sc_camp_update(&c, &r, 1, cp, np, buf, size, &cache, &inc), SC_OK);
    assert_int_equal(cache.n_reused, inc.n_clusters - 1);
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp, np, buf2, size, &full), SC_OK);
    assert_same_solution(&inc, &full, "a pass altered");

    /* the oldest pass out */
    assert_int_equal(sc_camp_update(&c, &r, 1, cp + 1, np - 1, buf, size, &cache, &inc),
                     SC_OK);
    printf("  oldest pass out: %d clusters, %d reused\n", inc.n_clusters, cache.n_reused);
    assert_true(cache.n_reused >= inc.n_clusters - 1);
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp + 1, np - 1, buf2, size, &full), SC_OK);
    assert_same_solution(&inc, &full, "oldest pass out");

    /* another editing threshold: the cache clears itself */
    c.edit_k = 4.0;
    assert_int_equal(sc_camp_update(&c, &r, 1, cp + 1, np - 1, buf, size, &cache, &inc),
                     SC_OK);
    assert_int_equal(cache.n_reused, 0);
    c.edit_k = 5.0;

    /* the STM's gravity gradient truncated (selfcald's stm_degree; here 8
     * of the estimate's 20x20): the same solution within 1e-3 sigma, the
     * sigmas within 1e-4 (the partials of a 1-2 revolution arc change by
     * ~1e-4 relative; measured on 3 days at 12 of 40: 2e-5 and 7e-6) */
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp + 1, np - 1, buf, size, &full), SC_OK);
    g_cs.fm_est.grad_nmax = 8;
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp + 1, np - 1, buf2, size, &inc), SC_OK);
    g_cs.fm_est.grad_nmax = 0;
    {
        double wv = 0.0, ws = 0.0;
        int t;
        for (t = 0; t < SC_CT_N; t++) {
            const sc_camp_term *a = &inc.term[0][t], *b = &full.term[0][t];
            assert_int_equal(a->status, b->status);
            if (b->status != SC_CAMP_ESTIMATED)
                continue;
            wv = fmax(wv, fabs(a->value - b->value) / b->sigma);
            ws = fmax(ws, fabs(a->sigma / b->sigma - 1.0));
        }
        printf("  gradient to degree 8 of 20: largest %.2e sigma in value, %.2e in sigma\n", wv,
               ws);
        assert_true(wv < 1e-3);
        assert_true(ws < 1e-4);
    }

    /* the along-track acceleration's partials from the STM (default)
     * against a second propagation differenced (the clusters of two
     * passes, 1.1 revolutions, have it): the same solution within 1e-4
     * sigma, the sigmas within 1e-5 (Simpson on <= 60 s node intervals,
     * ~1e-7 relative in the partials, against the difference's own
     * second-order error; measured on 3 days at 40x40: 3e-6, 7e-7) */
    c.extra_partials = SC_CAMP_PARTIALS_FD;
    assert_int_equal(sc_camp_solve(&c, &r, 1, cp + 1, np - 1, buf2, size, &inc), SC_OK);
    c.extra_partials = SC_CAMP_PARTIALS_STM;
    {
        double wv = 0.0, ws = 0.0;
        int t, k, n7 = 0;
        for (k = 0; k < full.n_clusters; k++)
            n7 += full.cluster[k].nx == 7;
        for (t = 0; t < SC_CT_N; t++) {
            const sc_camp_term *a = &inc.term[0][t], *b = &full.term[0][t];
            assert_int_equal(a->status, b->status);
            if (b->status != SC_CAMP_ESTIMATED)
                continue;
            wv = fmax(wv, fabs(a->value - b->value) / b->sigma);
            ws = fmax(ws, fabs(a->sigma / b->sigma - 1.0));
        }
        printf("  along-track partials, STM - difference (%d clusters with it): largest %.2e "
               "sigma in value, %.2e in sigma\n", n7, wv, ws);
        assert_true(n7 >= 3);
        assert_true(wv < 1e-4);
        assert_true(ws < 1e-5);
    }
    free(alt);
    free(buf);
    free(buf2);
    cs_free(&g_cs);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_partials_match_step4),
        cmocka_unit_test(test_one_pass_equals_pass_solve),
        cmocka_unit_test(test_two_passes_equal_linked_arc),
        cmocka_unit_test(test_independent_passes_equal_fusion),
        cmocka_unit_test(test_observability_gate_holds_and_says_why),
        cmocka_unit_test(test_link_gate_splits_a_manoeuvre),
        cmocka_unit_test(test_recovery_three_days),
        cmocka_unit_test(test_refraction_coupling),
        cmocka_unit_test(test_incremental_update_equals_full_solve),
    };
    sc_gsl_quiet();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
