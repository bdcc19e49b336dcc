/*
 * test_fusion.c - pass fusion (lib/fusion.c) against independent answers:
 *  - fusing per-pass reduced information = the joint mode (b) solve
 *    linearised at each pass's orbit (sc_ma_linear_step on the two-arc
 *    problem: the same algebra done the other way round), to 1e-9; and
 *    within 1e-3 sigma of the converged joint solve (the difference is
 *    the problem's nonlinearity over one sigma);
 *  - corrections: a pass measured with a correction c in force sees
 *    b_raw + c (fusion.h), and the fused raw bias does not change;
 *  - exact text round trip;
 *  - drift: 3-sigma steps flagged with the detection rate of the
 *    closed-form noncentral chi-square power; the false-alarm rate at the
 *    gate's 1%; with forgetting, a ramp followed with the closed-form lag
 *    of an exponentially weighted mean.
 * Passes: tools/common/multiscen.c "sats3", its 70- and 60-degree passes
 * (each must be solvable alone: the 13-degree pass after the 70-degree
 * one is not - A0 and the orbit are inseparable on it - and is refused
 * as ill-conditioned), 20x20 + Sun + Moon, 2 Hz, the seed's noise.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "multiscen.h"
#include "selfcal/fusion.h"

#define NODES 2048

static sc_traj_node g_nodes[NODES];
static sc_ma_work g_ws;
static sc_ma_result g_res;
static multiscen g_ms;
static sc_ma_problem g_pb;         /* the joint problem of the two passes */
static sc_fuse_pass g_pass[2];     /* the two real passes, no correction */

/* one pass alone: arc k's frame and force, radar 0, track k; no editing
 * (so that the joint linear step sees the same points) */
static void
solve_pass(multiscen *ms, int k, sc_ma_result *res)
{
    sc_ma_problem pb;
    sc_ma_defaults(&pb);
    pb.edit_k = 0.0;
    sc_ma_add_arc(&pb, &ms->fr_est[k], &ms->fm_est[k]);
    sc_ma_add_radar(&pb, &ms->st[0]);
    sc_ma_add_track(&pb, 0, 0, ms->track[k].obs, ms->track[k].n);
    int st = sc_ma_solve(&pb, NULL, &g_ws, g_nodes, NODES, res);
    if (st != SC_OK)
        printf("  pass %d: %s, rcond %.3g %.3g\n", k, res->why, res->rcond_bias, res->rcond_arc_min);
    assert_int_equal(st, SC_OK);
}

static void
to_pass(const sc_ma_result *res, const sc_obs *o, int n, const double c[3], sc_fuse_pass *p)
{
    double lam[4][4], eta[4], bl[4];
    int nb, i, j;
    assert_int_equal(sc_ma_radar_info(res, 0, &nb, lam, eta, bl), SC_OK);
    assert_int_equal(nb, 3);
    memset(p, 0, sizeof(*p));
    p->nb = 3;
    p->t = sc_time_add(o[0].t, 0.5 * sc_time_diff(o[n - 1].t, o[0].t));
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++)
            p->lambda[i][j] = lam[i][j];
        p->eta[i] = eta[i];
        p->b_lin[i] = bl[i];
        p->correction[i] = c ? c[i] : 0.0;
    }
}

static int
setup(void **state)
{
    static sc_ma_result r;
    int k;
    (void)state;
    ms_defaults(&g_ms, MS_SATS3);
    g_ms.rate_hz = 2.0;
    if (ms_build(&g_ms) != SC_OK)
        return -1;
    ms_noise(&g_ms, 21);
    sc_ma_defaults(&g_pb);
    g_pb.edit_k = 0.0;
    sc_ma_add_radar(&g_pb, &g_ms.st[0]);
    for (k = 0; k < 2; k++) {
        sc_ma_add_arc(&g_pb, &g_ms.fr_est[k], &g_ms.fm_est[k]);
        sc_ma_add_track(&g_pb, k, 0, g_ms.track[k].obs, g_ms.track[k].n);
    }
    for (k = 0; k < 2; k++) {
        solve_pass(&g_ms, k, &r);
        to_pass(&r, g_ms.track[k].obs, g_ms.track[k].n, NULL, &g_pass[k]);
    }
    return 0;
}

static int
teardown(void **state)
{
    (void)state;
    ms_free(&g_ms);
    return 0;
}

static void
fuse_two(sc_fusion *f, const sc_fuse_pass p[2])
{
    int out, k;
    double c2;
    assert_int_equal(sc_fuse_init(f, 3, 0.0), SC_OK);
    f->gate_chi2 = 1e300;   /* the equivalence is about the algebra */
    for (k = 0; k < 2; k++)
        assert_int_equal(sc_fuse_add(f, &p[k], &out, &c2), SC_OK);
    assert_int_equal(f->n_merged, 2);
}

static void
test_fusion_equals_joint(void **state)
{
    static sc_ma_result r1, r2;
    sc_fusion f;
    sc_ma_params p, dp;
    double b[3], cov[3][SC_FUSE_NB_MAX];
    int i, k;
    (void)state;
    fuse_two(&f, g_pass);
    assert_int_equal(sc_fuse_estimate(&f, NULL, b, cov, NULL), SC_OK);
    /* the joint problem linearised at each pass's own orbit */
    solve_pass(&g_ms, 0, &r1);
    solve_pass(&g_ms, 1, &r2);
    memset(&p, 0, sizeof(p));
    memcpy(p.x[0], r1.p.x[0], sizeof(p.x[0]));
    memcpy(p.x[1], r2.p.x[0], sizeof(p.x[1]));
    memcpy(p.bias[0], r1.p.bias[0], sizeof(p.bias[0]));
    assert_int_equal(sc_ma_linear_step(&g_pb, &p, &g_ws, g_nodes, NODES, &dp, &g_res), SC_OK);
    for (i = 0; i < 3; i++) {
        double sig = sqrt(g_res.cov_b[i][i]);
        printf("  bias %d: fused %.15g, joint step %.15g (sigma %.3g)\n", i, b[i],
               p.bias[0][i] + dp.bias[0][i], sig);
        /* 1e-9 relative to the value (or the sigma for a value near 0) */
        tu_close(b[i], p.bias[0][i] + dp.bias[0][i], 1e-9 * fmax(fabs(b[i]), sig), "fused");
        for (k = 0; k < 3; k++)
            tu_close(cov[i][k], g_res.cov_b[i][k],
                     1e-9 * sqrt(g_res.cov_b[i][i] * g_res.cov_b[k][k]), "fused covariance");
    }
    /* the converged joint solve: one more Gauss-Newton step's worth of
     * nonlinearity, which at one sigma of orbit change is far below 1e-3
     * sigma (measured and printed) */
    assert_int_equal(sc_ma_solve(&g_pb, NULL, &g_ws, g_nodes, NODES, &g_res), SC_OK);
    for (i = 0; i < 3; i++) {
        double sig = g_res.bias_sigma[0][i];
        printf("  bias %d: converged joint differs by %.3g sigma\n", i,
               (b[i] - g_res.p.bias[0][i]) / sig);
        TU_CLOSE(b[i], g_res.p.bias[0][i], 1e-3 * sig);
    }
}

static void
test_corrections(void **state)
{
    static sc_ma_result r;
    static sc_obs *saved;
    sc_fusion f, g;
    sc_fuse_pass p2c, pc[2];
    double c[3], braw[3], bref[3], cov[3][SC_FUSE_NB_MAX];
    int i, j, n = g_ms.track[1].n, out;
    double c2;
    (void)state;
    /* after pass 1 the unit is given the correction -b_raw(pass 1) */
    assert_int_equal(sc_fuse_init(&f, 3, 0.0), SC_OK);
    assert_int_equal(sc_fuse_add(&f, &g_pass[0], &out, &c2), SC_OK);
    assert_int_equal(out, SC_FUSE_FIRST);
    assert_int_equal(sc_fuse_estimate(&f, NULL, braw, NULL, c), SC_OK);
    for (i = 0; i < 3; i++)
        TU_CLOSE(c[i], -braw[i], 0.0);
    /* pass 2 as the corrected unit outputs it: raw + c */
    saved = malloc((size_t)n * sizeof(*saved));
    assert_non_null(saved);
    memcpy(saved, g_ms.track[1].obs, (size_t)n * sizeof(*saved));
    for (j = 0; j < n; j++) {
        g_ms.track[1].obs[j].range_m += c[0];
        g_ms.track[1].obs[j].az_rad = sc_wrap_2pi(g_ms.track[1].obs[j].az_rad + c[1]);
        g_ms.track[1].obs[j].el_rad += c[2];
    }
    solve_pass(&g_ms, 1, &r);
    memcpy(g_ms.track[1].obs, saved, (size_t)n * sizeof(*saved));
    free(saved);
    to_pass(&r, g_ms.track[1].obs, n, c, &p2c);
    /* the sign: pass 2 sees b_raw + c (about zero), not b_raw - c */
    for (i = 0; i < 3; i++) {
        printf("  bias %d: seen %+.4g, truth + c %+.4g, sigma %.3g\n", i, p2c.b_lin[i],
               g_ms.bias[0][i] + c[i], r.bias_sigma[0][i]);
        TU_CLOSE(p2c.b_lin[i], g_ms.bias[0][i] + c[i], 4.0 * r.bias_sigma[0][i]);
    }
    /* the fused raw bias equals the one without any correction: shifting
     * the data by a constant moves the bias estimate by it and leaves the
     * orbit and Lambda alone; the two pass-2 solves start from different
     * initial orbits, so they agree to their convergence (1e-4 sigma step,
     * quadratic: ~1e-8 sigma); 1e-6 sigma is the bound */
    assert_int_equal(sc_fuse_add(&f, &p2c, &out, &c2), SC_OK);
    assert_int_equal(out, SC_FUSE_MERGED);
    assert_int_equal(sc_fuse_estimate(&f, NULL, braw, cov, NULL), SC_OK);
    pc[0] = g_pass[0];
    pc[1] = g_pass[1];
    fuse_two(&g, pc);
    assert_int_equal(sc_fuse_estimate(&g, NULL, bref, NULL, NULL), SC_OK);
    for (i = 0; i < 3; i++) {
        double sig = sqrt(cov[i][i]);
        TU_CLOSE(braw[i], bref[i], 1e-6 * sig);
        TU_CLOSE(braw[i], g_ms.bias[0][i], 4.0 * sig);
    }
}

/* ---- synthetic passes: the real pass-1 information, seeded draws ------ */

/* a pass whose estimate of b_raw is b + L z, L L' = Lambda^-1 */
static void
draw_pass(gsl_rng *rng, const sc_fuse_pass *proto, const double b[3], double t_s,
          sc_fuse_pass *p)
{
    double cov[9], z[3];
    gsl_matrix_view cv = gsl_matrix_view_array(cov, 3, 3);
    int i, j;
    for (i = 0; i < 9; i++)
        cov[i] = proto->lambda[i / 3][i % 3];
    gsl_linalg_cholesky_decomp1(&cv.matrix);
    gsl_linalg_cholesky_invert(&cv.matrix);
    gsl_linalg_cholesky_decomp1(&cv.matrix);
    *p = *proto;
    p->t = sc_time_add(proto->t, t_s);
    for (i = 0; i < 3; i++)
        z[i] = gsl_ran_gaussian(rng, 1.0);
    for (i = 0; i < 3; i++) {
        p->eta[i] = 0.0;
        p->correction[i] = 0.0;
        p->b_lin[i] = b[i];
        for (j = 0; j <= i; j++)
            p->b_lin[i] += cov[i * 3 + j] * z[j];
    }
}

static void
pass_sigmas(const sc_fuse_pass *p, double s[3], double pinv[3][3])
{
    double m[9];
    gsl_matrix_view mv = gsl_matrix_view_array(m, 3, 3);
    int i;
    for (i = 0; i < 9; i++)
        m[i] = p->lambda[i / 3][i % 3];
    gsl_linalg_cholesky_decomp1(&mv.matrix);
    gsl_linalg_cholesky_invert(&mv.matrix);
    for (i = 0; i < 9; i++)
        pinv[i / 3][i % 3] = m[i];
    for (i = 0; i < 3; i++)
        s[i] = sqrt(m[i * 4]);
}

/* P(X > x) for noncentral chi2(k, lambda): Poisson mixture of central ones */
static double
ncx2_sf(double x, double k, double lam)
{
    double sum = 0.0, w = exp(-lam / 2);
    int j;
    for (j = 0; j < 200; j++) {
        sum += w * gsl_cdf_chisq_Q(x, k + 2 * j);
        w *= lam / 2 / (j + 1);
    }
    return sum;
}

#define TRIALS 200
#define BEFORE 10
#define PASS_DT_S 6000.0

/* one step case: BEFORE passes at b0, then passes at b0 + d; returns the
 * counts of flagged first post-step passes, of restarts on the second,
 * and of false alarms before the step */
static void
step_case(gsl_rng *rng, const double d[3], int *detected, int *restarted, int *false_alarms,
          int *checks)
{
    double b0[3], b1[3], s[3], pc[3][3];
    int trial, k, i;
    pass_sigmas(&g_pass[0], s, pc);
    for (i = 0; i < 3; i++) {
        b0[i] = g_ms.bias[0][i];
        b1[i] = b0[i] + d[i];
    }
    for (trial = 0; trial < TRIALS; trial++) {
        sc_fusion f;
        sc_fuse_pass p;
        double c2, b[3];
        int out;
        gsl_rng_set(rng, 100 + (unsigned long)trial);
        sc_fuse_init(&f, 3, 0.0);
        for (k = 0; k < BEFORE; k++) {
            draw_pass(rng, &g_pass[0], b0, k * PASS_DT_S, &p);
            assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_OK);
            if (k > 0) {
                (*checks)++;
                *false_alarms += out == SC_FUSE_FLAGGED;
            }
        }
        draw_pass(rng, &g_pass[0], b1, BEFORE * PASS_DT_S, &p);
        assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_OK);
        if (out != SC_FUSE_FLAGGED)
            continue;
        (*detected)++;
        /* a second flagged pass at the new level confirms the step */
        draw_pass(rng, &g_pass[0], b1, (BEFORE + 1) * PASS_DT_S, &p);
        assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_OK);
        if (out != SC_FUSE_RESTARTED)
            continue;
        (*restarted)++;
        assert_int_equal(sc_fuse_estimate(&f, NULL, b, NULL, NULL), SC_OK);
        for (i = 0; i < 3; i++)   /* two passes at b1: sigma s / sqrt 2 */
            TU_CLOSE(b[i], b1[i], 5.0 * s[i] / sqrt(2.0));
    }
}

static void
test_step_flagged(void **state)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    double s[3], pc[3][3];
    int c, i, j, fa = 0, checks = 0, fa2 = 0, checks2 = 0;
    (void)state;
    pass_sigmas(&g_pass[0], s, pc);
    /* (a) every zero value steps by 3 of its sigmas; (b) A0 alone does */
    for (c = 0; c < 2; c++) {
        double d[3], lam = 0.0, power, se, se2;
        int det = 0, rst = 0;
        for (i = 0; i < 3; i++)
            d[i] = c == 0 || i == 1 ? 3.0 * s[i] : 0.0;
        /* noncentrality of the first pass after the step against the
         * fusion of BEFORE passes: S = P (1 + 1/BEFORE), lambda = d' S^-1 d */
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                lam += d[i] * g_pass[0].lambda[i][j] * d[j] / (1.0 + 1.0 / BEFORE);
        power = ncx2_sf(gsl_cdf_chisq_Pinv(0.99, 3), 3, lam);
        /* the pre-step draws repeat per case (same seeds): count once */
        step_case(rng, d, &det, &rst, c ? &fa2 : &fa, c ? &checks2 : &checks);
        se = sqrt(power * (1 - power) / TRIALS);
        printf("  3-sigma step (%s): lambda %.1f, flagged %d/%d (closed-form power %.3f +- "
               "%.3f), restarted on the next pass %d\n", c ? "A0 alone" : "R0, A0, E0", lam,
               det, TRIALS, power, se, rst);
        /* bounds: 3 standard errors of a binomial proportion */
        TU_CLOSE((double)det / TRIALS, power, 3.0 * se + 0.5 / TRIALS);
        /* a restart needs the second pass flagged too (power) and agreeing
         * with the first (99%; the same gate) */
        se2 = sqrt(0.99 * power * (1 - 0.99 * power) / (det > 0 ? det : 1));
        if (det > 0)
            TU_CLOSE((double)rst / det, 0.99 * power, 3.0 * se2 + 0.5 / det);
    }
    printf("  false alarms before the steps: %d/%d (gate 1%%)\n", fa, checks);
    TU_CLOSE((double)fa / checks, 0.01, 3.0 * sqrt(0.01 * 0.99 / checks));
    gsl_rng_free(rng);
}

#define RAMP_PASSES 40

static void
test_forgetting_follows_ramp(void **state)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    double s[3], pc[3][3], w = exp(-0.5), lag, sd;
    int tau_case, i, k;
    (void)state;
    pass_sigmas(&g_pass[0], s, pc);
    /* the fused estimate with equal informations and weights w^j is the
     * exponentially weighted mean: for a ramp of slope a per pass its lag
     * is a w / (1 - w) and its noise sigma s sqrt((1 - w) / (1 + w)) */
    lag = 0.5 * w / (1.0 - w);
    sd = sqrt((1.0 - w) / (1.0 + w));
    for (tau_case = 0; tau_case < 2; tau_case++) {
        sc_fusion f;
        double b[3], c2, bt[3];
        int out;
        gsl_rng_set(rng, 7);
        /* tau = 2 pass intervals: w = exp(-1/2) */
        sc_fuse_init(&f, 3, tau_case ? 2.0 * PASS_DT_S : 0.0);
        f.gate_chi2 = 1e300; /* forgetting alone (the gate is tested above) */
        for (k = 0; k < RAMP_PASSES; k++) {
            sc_fuse_pass p;
            for (i = 0; i < 3; i++)   /* the zero values drift 0.5 sigma a pass */
                bt[i] = g_ms.bias[0][i] + 0.5 * s[i] * k;
            draw_pass(rng, &g_pass[0], bt, k * PASS_DT_S, &p);
            assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_OK);
        }
        assert_int_equal(sc_fuse_estimate(&f, NULL, b, NULL, NULL), SC_OK);
        for (i = 0; i < 3; i++) {
            double e = (b[i] - bt[i]) / s[i];
            printf("  %s: bias %d lags %.2f sigma (closed form %s)\n",
                   tau_case ? "forgetting tau = 2 passes" : "no forgetting", i, -e,
                   tau_case ? "0.77 +- 0.49" : "~ half the ramp, 9.75");
            if (tau_case)
                TU_CLOSE(-e, lag, 3.0 * sd);
            else
                assert_true(-e > 5.0);
        }
    }
    gsl_rng_free(rng);
}

/* ---- text state --------------------------------------------------------- */

static void
test_save_load_exact(void **state)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    sc_fusion f, g;
    char text[4096], text2[4096], small[64];
    double b2[3], c2;
    int k, i, out, n;
    (void)state;
    gsl_rng_set(rng, 3);
    sc_fuse_init(&f, 3, 86400.0 / 3.0);
    for (k = 0; k < 6; k++) {
        sc_fuse_pass p;
        for (i = 0; i < 3; i++)   /* a step after 4 passes: a pending pass */
            b2[i] = g_ms.bias[0][i] + (k >= 4 ? 0.01 * (i + 1) : 0.0);
        draw_pass(rng, &g_pass[0], b2, k * PASS_DT_S + 0.123456789, &p);
        sc_fuse_add(&f, &p, &out, &c2);
    }
    n = sc_fuse_save(&f, text, sizeof(text));
    printf("%s", text);
    assert_true(n > 0 && n < (int)sizeof(text));
    assert_int_equal(sc_fuse_load(&g, text), SC_OK);
    /* every member bit for bit (the struct has no padding-dependent
     * members that load leaves unset: it is zeroed before filling) */
    assert_int_equal(g.nb, f.nb);
    assert_int_equal(g.n_merged, f.n_merged);
    assert_int_equal(g.n_flagged, f.n_flagged);
    assert_int_equal(g.n_pending, f.n_pending);
    assert_int_equal(memcmp(&g.t_last, &f.t_last, sizeof(f.t_last)), 0);
    assert_int_equal(memcmp(g.info, f.info, sizeof(f.info)), 0);
    assert_int_equal(memcmp(g.y, f.y, sizeof(f.y)), 0);
    assert_int_equal(memcmp(g.p_info, f.p_info, sizeof(f.p_info)), 0);
    assert_int_equal(memcmp(&g.tau_s, &f.tau_s, sizeof(f.tau_s)), 0);
    assert_int_equal(memcmp(&g.gate_chi2, &f.gate_chi2, sizeof(f.gate_chi2)), 0);
    assert_int_equal(sc_fuse_save(&g, text2, sizeof(text2)), n);
    assert_string_equal(text, text2);
    /* too small a buffer; damaged texts */
    assert_int_equal(sc_fuse_save(&f, small, sizeof(small)), SC_EFULL);
    assert_int_equal((int)strlen(small), (int)sizeof(small) - 1);
    text2[n - 3] = '\0';
    assert_int_equal(sc_fuse_load(&g, text2), SC_EPARSE);
    strcpy(text2, text);
    text2[15] = '9';        /* the version */
    assert_int_equal(sc_fuse_load(&g, text2), SC_EPARSE);
    strcpy(text2, text);
    *strstr(text2, "info") = 'X';
    assert_int_equal(sc_fuse_load(&g, text2), SC_EPARSE);
    gsl_rng_free(rng);
}

static void
test_bad_input(void **state)
{
    sc_fusion f;
    sc_fuse_pass p = g_pass[0];
    double c2, b[3];
    int out;
    (void)state;
    assert_int_equal(sc_fuse_init(&f, 0, 0.0), SC_EINVAL);
    assert_int_equal(sc_fuse_init(&f, 3, -1.0), SC_EINVAL);
    sc_fuse_init(&f, 3, 0.0);
    assert_int_equal(sc_fuse_estimate(&f, NULL, b, NULL, NULL), SC_ENODATA);
    p.eta[1] = NAN;
    assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_EINVAL);
    p = g_pass[0];
    p.nb = 4;
    assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_EINVAL);
    p = g_pass[0];
    memset(p.lambda, 0, sizeof(p.lambda));
    assert_int_equal(sc_fuse_add(&f, &p, &out, &c2), SC_ESINGULAR);
    assert_int_equal(f.n_merged, 0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fusion_equals_joint),
        cmocka_unit_test(test_corrections),
        cmocka_unit_test(test_step_flagged),
        cmocka_unit_test(test_forgetting_follows_ramp),
        cmocka_unit_test(test_save_load_exact),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
