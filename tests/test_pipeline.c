/*
 * test_pipeline.c - the preprocessing pipeline end to end on the seed's
 * scenario, and "each step matters".
 *
 * The pass: the seed's 70-degree pass (800 km near-polar LEO over 40 N
 * 116 E, J2..J6 in simulator and estimator), 10 Hz, simulated by lib/sim.c
 * with the seed's Table 1 case 1 biases (R0 210 m, A0 11 mrad, E0 -21
 * mrad), the seed's noise (5 m, 0.14, 0.14 mrad), and what a real radar
 * adds (sim.h note 6, sc_sim_corrupt):
 *   - standard-atmosphere refraction by the ray trace (bending 3.3 mrad and
 *     delay 24 m at 5 deg),
 *   - 1 % isolated outliers at 20 sigma per channel, two bursts of 5
 *     samples at 20 sigma in all channels, one 3 s gap,
 *   - the natural crossing of north (the azimuth runs 158 -> 351 deg
 *     through 0 at 35 deg elevation),
 *   - a 2 ms latency of the timing chain,
 *   - a known pointing model (collimation, non-orthogonality, tilt, droop,
 *     range scale and offset), which the pipeline's step 4 is given.
 * The pipeline is re-run from the raw data with the estimated E0 and R0
 * (the refraction depends on the true apparent elevation, el - E0: with
 * E0 = -21 mrad that is 0.6 mrad of bending at 5 deg; its parallax on the
 * true range); three rounds.
 *
 * Independent answer: the biases put into the simulation; the estimator's
 * formal sigmas scale the tolerances.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "seedpass.h"
#include "selfcal/selfcal.h"
#include "selfcal/estimate.h"
#include "selfcal/prep.h"
#include "selfcal/sim.h"

#define MAX_OBS 12000
#define NODES 2048

static sc_obs g_all[MAX_OBS], g_obs[MAX_OBS], g_raw_n[MAX_OBS], g_raw_c[MAX_OBS];
static unsigned char g_truth_n[MAX_OBS], g_truth_c[MAX_OBS], g_mark[MAX_OBS];
static double g_t[MAX_OBS], g_fit[MAX_OBS], g_scr[MAX_OBS];
static sc_refr_table g_table;
static sc_traj_node g_nodes[NODES];

static const double g_bias[3] = {210.0, 11e-3, -21e-3};
static const double g_sigma[3] = {5.0, 0.14e-3, 0.14e-3};

typedef struct {
    int noise;                /* seed noise and outliers (else noise-free) */
    double mask_deg;
    double lowel_el_rad, lowel_range_m;   /* unmodelled low-elevation error */
} sim_opts;

typedef struct {
    sc_station st;
    sc_iframe fr_sim, fr_est;
    sc_force_model fm_sim, fm_est;
    int n;                    /* raw[0 .. n-1]: the pass as recorded */
    sc_obs *raw;
    unsigned char *truth;     /* sc_sim_corrupt's outlier marks */
} pass;

static void
pointing_model(sc_prep_pointing *pm)
{
    memset(pm, 0, sizeof *pm);
    pm->collimation_rad = 0.5e-3;
    pm->nonorth_rad = 0.3e-3;
    pm->tilt_rad = 0.2e-3;
    pm->tilt_az_rad = 30.0 * SC_DEG_RAD;
    pm->droop_rad = 0.4e-3;
    pm->range_scale = 20e-6;
    pm->range_offset_m = 3.0;
}

static void
simulate(pass *ps, const sim_opts *so)
{
    static sc_sim_pass passes[8];
    sc_sim_config cfg;
    sc_sim_corrupt_config cc;
    sc_epoch t0;
    int n_out = 0, n_pass = 0, best, n;
    assert_int_equal(sc_station_init(&ps->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0,
                                     0.0, 0.0), SC_OK);
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&ps->fr_sim, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -5.0,
                               1000.0) >= 0);
    seed_zonal6(&ps->fm_sim, &ps->fr_sim, -5.0, 1000.0);
    seed_sim_config(&cfg, &ps->fr_sim, g_bias, so->noise ? g_sigma : NULL);
    cfg.mask_rad = so->mask_deg * SC_DEG_RAD;
    pointing_model(&cfg.pointing);
    cfg.lowel_el_rad = so->lowel_el_rad;
    cfg.lowel_range_m = so->lowel_range_m;
    cfg.lowel_top_rad = 5.0 * SC_DEG_RAD;
    assert_int_equal(sc_sim_run(&cfg, &ps->st, &ps->fr_sim, &ps->fm_sim, g_nodes, NODES,
                                g_all, MAX_OBS, &n_out, passes, 8, &n_pass), SC_OK);
    assert_true(n_pass >= 1);
    best = seed_highest(passes, n_pass);
    assert_true(passes[best].max_el_rad > 60.0 * SC_DEG_RAD);
    n = passes[best].n;
    memcpy(ps->raw, g_all + passes[best].first, (size_t)n * sizeof *ps->raw);
    memset(&cc, 0, sizeof cc);
    if (so->noise) {
        cc.outlier_frac = 0.01;
        cc.outlier_k = 20.0;
        cc.n_bursts = 2;
        cc.burst_len = 5;
        cc.burst_k = 20.0;
        cc.n_gaps = 1;
        cc.gap_s = 3.0;
        memcpy(cc.sigma, g_sigma, sizeof cc.sigma);
        cc.seed = 5;
    }
    assert_int_equal(sc_sim_corrupt(&cc, ps->raw, n, &ps->n, ps->truth), SC_OK);
    {
        const sc_obs *r = ps->raw;
        sc_epoch tm = sc_time_add(r[0].t, 0.5 * sc_time_diff(r[ps->n - 1].t, r[0].t));
        double span = 0.5 * sc_time_diff(r[ps->n - 1].t, r[0].t) + 10.0;
        assert_true(sc_iframe_init(&ps->fr_est, NULL, tm, 0.0, 0.0, 0.0, SC_IFRAME_ERFA,
                                   -span, span) >= 0);
        seed_zonal6(&ps->fm_est, &ps->fr_est, -span, span);
    }
}

static void
prep_config(sc_prep_config *pc, int noise)
{
    sc_prep_defaults(pc);
    sc_refr_atmos_standard(&pc->refr.atmos);
    pc->refr.atmos.station_h_m = 50.0;
    pc->refr.atmos.lat_rad = 40.0 * SC_DEG_RAD;
    pc->time.latency_s = 2e-3;
    pointing_model(&pc->syst.model);
    if (!noise) {
        /* no noise, no outliers: nothing for steps 2 and 3 to find (with
         * them on nothing changes, bit for bit: test_noise_free_outliers) */
        pc->noise.enable = 0;
        pc->outlier.enable = 0;
    }
}

static sc_prep_work
work(void)
{
    sc_prep_work w;
    w.cap = MAX_OBS;
    w.t = g_t;
    w.fit = g_fit;
    w.scratch = g_scr;
    w.mark = g_mark;
    w.table = &g_table;
    return w;
}

/* pipeline from the raw data with el_bias, then the solve; rounds times */
static int
run(const pass *ps, sc_prep_config *pc, int edit, int rounds, sc_prep_stats *ps_out,
    sc_est_result *res)
{
    sc_prep_work w = work();
    sc_est_config ec;
    int r, st = SC_OK;
    pc->refr.el_bias_rad = 0.0;
    pc->refr.range_bias_m = 0.0;
    for (r = 0; r < rounds; r++) {
        memcpy(g_obs, ps->raw, (size_t)ps->n * sizeof *g_obs);
        assert_int_equal(sc_prep_run(pc, g_obs, ps->n, &w, ps_out), SC_OK);
        sc_est_defaults(&ec);
        ec.force = &ps->fm_est;
        ec.edit_k = edit ? 5.0 : 0.0;
        st = sc_estimate(&ec, &ps->st, &ps->fr_est, g_obs, ps->n, NULL, g_nodes, NODES,
                         NULL, res);
        /* not converged: go on from the last iterate (a step switched off
         * can leave a misfit the solve does not settle on) */
        if (st < 0 && st != SC_ENOCONV)
            return st;
        pc->refr.el_bias_rad = res->bias[2];
        pc->refr.range_bias_m = res->bias[0];
    }
    return st;
}

/* bias errors in formal sigmas; the largest of the three */
static double
errors(const sc_est_result *res, const char *what, double e_sig[3])
{
    double m = 0.0;
    int k;
    for (k = 0; k < 3; k++) {
        e_sig[k] = (res->bias[k] - g_bias[k]) / res->sigma[6 + k];
        m = fabs(e_sig[k]) > m ? fabs(e_sig[k]) : m;
    }
    printf("  %-34s R0 %+9.3f m  A0 %+9.5f mrad  E0 %+9.5f mrad  (%+.1f %+.1f %+.1f sigma;"
           " sigma %.3f m %.5f %.5f mrad)\n", what, res->bias[0] - g_bias[0],
           (res->bias[1] - g_bias[1]) * 1e3, (res->bias[2] - g_bias[2]) * 1e3, e_sig[0],
           e_sig[1], e_sig[2], res->sigma[6], res->sigma[7] * 1e3, res->sigma[8] * 1e3);
    return m;
}

static pass g_noisy, g_clean;
static int g_have_noisy, g_have_clean;

/*
 * The pass of every test here: the radar tracks down to 3 deg, and below
 * 5 deg its data carry an unmodelled error (multipath): 20 mrad and 200 m
 * at the horizon times (1 - E / 5 deg)^2, i.e. 3.2 mrad and 32 m at 3 deg
 * (a quarter of a 1-degree beam), 0.8 mrad and 8 m at 4 deg,
 * nothing from 5 deg up - which the cut-off at 5 deg removes.
 */
static const pass *
get_pass(int noise)
{
    sim_opts so = {noise, 3.0, 20e-3, 200.0};
    pass *ps = noise ? &g_noisy : &g_clean;
    int *have = noise ? &g_have_noisy : &g_have_clean;
    if (!*have) {
        ps->raw = noise ? g_raw_n : g_raw_c;
        ps->truth = noise ? g_truth_n : g_truth_c;
        simulate(ps, &so);
    }
    *have = 1;
    return ps;
}

static void
report(const pass *ps, const sc_prep_stats *st)
{
    printf("  pass: %d points; crossings %d; sigma VD %.3f m %.4f %.4f mrad (first, with "
           "the outliers: %.3f m %.4f %.4f); replaced %d/%d/%d, cut %d/%d/%d (%d runs); "
           "refraction max %.3f mrad %.2f m; cut-off %d\n", ps->n, st->unwrap.n_crossings,
           st->noise.sigma_vd[0], st->noise.sigma_vd[1] * 1e3, st->noise.sigma_vd[2] * 1e3,
           st->noise_first.sigma_vd[0], st->noise_first.sigma_vd[1] * 1e3,
           st->noise_first.sigma_vd[2] * 1e3, st->outlier.n_replaced[0],
           st->outlier.n_replaced[1], st->outlier.n_replaced[2], st->outlier.n_cut[0],
           st->outlier.n_cut[1], st->outlier.n_cut[2], st->outlier.n_runs_cut,
           st->refr.max_del_rad * 1e3, st->refr.max_drange_m, st->cutoff.n_cut);
}

/*
 * End to end, seed noise: after the pipeline the biases are within 3
 * formal sigma (the requirement: a correct pipeline leaves only
 * the noise, whose effect is N(0, 1) in these units).  The outlier step
 * changes exactly the outliers: a value that differs from the run without
 * step 3 belongs to an outlier the simulator made (truth), and every
 * isolated outlier is replaced (20 sigma against a 5-sigma test).
 */
static void
test_end_to_end_noise(void **s)
{
    static sc_obs off[MAX_OBS];
    const pass *ps = get_pass(1);
    sc_prep_config pc;
    sc_prep_stats st, st_off;
    sc_est_result res;
    sc_prep_work w = work();
    double e[3];
    int i, ch, n_iso = 0, n_changed = 0;
    (void)s;
    prep_config(&pc, 1);
    assert_int_equal(run(ps, &pc, 1, 3, &st, &res), SC_OK);
    report(ps, &st);
    assert_true(errors(&res, "all steps, seed noise", e) <= 3.0);
    /* the azimuth crosses north once; near the crossing the noise (0.14
     * mrad) is as large as the motion per sample (0.17 mrad), so the raw
     * series may cross back and forth: an odd number */
    assert_int_equal(st.unwrap.n_crossings % 2, 1);
    /* steps 1-3 with and without step 3 (the later steps mix channels:
     * the range's refraction is a function of the elevation) */
    pc.syst.enable = pc.time.enable = pc.refr.enable = pc.cutoff.enable = 0;
    memcpy(g_obs, ps->raw, (size_t)ps->n * sizeof *g_obs);
    assert_int_equal(sc_prep_run(&pc, g_obs, ps->n, &w, &st), SC_OK);
    memcpy(off, ps->raw, (size_t)ps->n * sizeof *off);
    pc.outlier.enable = 0;
    assert_int_equal(sc_prep_run(&pc, off, ps->n, &w, &st_off), SC_OK);
    for (i = 0; i < ps->n; i++)
        for (ch = 0; ch < 3; ch++) {
            double a = ch == 0 ? g_obs[i].range_m : ch == 1 ? g_obs[i].az_rad : g_obs[i].el_rad;
            double b = ch == 0 ? off[i].range_m : ch == 1 ? off[i].az_rad : off[i].el_rad;
            unsigned cut = ch == 0 ? SC_OBS_NO_RANGE : SC_OBS_NO_ANGLES;
            unsigned char bit = (unsigned char)(1u << ch);
            int isolated = (ps->truth[i] & bit) && !(i > 0 && (ps->truth[i - 1] & bit))
                           && !(i + 1 < ps->n && (ps->truth[i + 1] & bit));
            if ((g_obs[i].flags & cut) && !(off[i].flags & cut))
                continue;   /* cut by step 3 */
            if (a != b) {
                n_changed++;
                assert_true(ps->truth[i] & bit);
            }
            if (isolated && (off[i].flags & cut) == 0) {
                n_iso++;
                assert_true(a != b);
            }
        }
    printf("  step 3 changed %d values, all of them outliers; %d isolated outliers, all "
           "replaced\n", n_changed, n_iso);
    assert_true(n_iso > 150);
}

/*
 * Noise-free, refraction corrected by the ray-traced table (the model the
 * simulator traces directly): the documented mismatch is the table's
 * interpolation (refraction.h: 1e-9 rad and 1e-4 m in the corrections)
 * and the E0 iteration's remainder (the refraction's sensitivity to E0 is
 * below 0.03 per round, three rounds from -21 mrad: < 1e-6 mrad).  Bound:
 * 1e-5 mrad and 1 mm per bias - what 1e-9 rad / 1e-4 m per point can
 * become through the solve's bias-orbit coupling (the formal sigmas per
 * point are 5 m / 1.86 m and 0.14 / 0.004 mrad: a factor 35 at most from
 * point to E0) with a margin of 3.
 */
static void
test_noise_free_ray(void **s)
{
    const pass *ps = get_pass(0);
    sc_prep_config pc;
    sc_prep_stats st;
    sc_est_result res;
    double e[3];
    (void)s;
    prep_config(&pc, 0);
    assert_int_equal(run(ps, &pc, 1, 6, &st, &res), SC_OK);
    errors(&res, "noise-free, ray-traced table", e);
    tu_close(res.bias[0], g_bias[0], 1e-3, "R0 (m)");
    tu_close(res.bias[1], g_bias[1], 1e-8, "A0 (rad)");
    tu_close(res.bias[2], g_bias[2], 1e-8, "E0 (rad)");
}

/*
 * Noise-free, refraction corrected by the formulas (P.834 bending,
 * Saastamoinen + Chao delay) while the truth is the ray trace: the
 * documented mismatch of the formula model.  P.834 is a low-elevation fit
 * (refraction.h: at 45 deg 0.20 mrad against 0.31 of the ray trace), so
 * the formula model is NOT good enough at the seed's precision: E0 is off
 * by more than 10 formal sigma.  Printed for docs/preprocessing.md.
 */
static void
test_noise_free_formula(void **s)
{
    const pass *ps = get_pass(0);
    sc_prep_config pc;
    sc_prep_stats st;
    sc_est_result res;
    double e[3];
    (void)s;
    prep_config(&pc, 0);
    pc.refr.model = SC_PREP_REFR_FORMULA;
    assert_int_equal(run(ps, &pc, 1, 3, &st, &res), SC_OK);
    errors(&res, "noise-free, P.834 + Saastamoinen", e);
    assert_true(fabs(e[2]) > 10.0);
}

/* the same observation, bit for bit */
static int
same_obs(const sc_obs *a, const sc_obs *b)
{
    return a->t.s == b->t.s && a->t.f == b->t.f && a->range_m == b->range_m
           && a->az_rad == b->az_rad && a->el_rad == b->el_rad && a->flags == b->flags;
}

/*
 * Issue 12: steps 2 and 3 on a noise-free pass.  Step 2's sigma is then
 * the rounding of doubles (~1e-9 m, ~1e-15 rad), and a 5-sigma test on it
 * flagged the cubic's model curvature everywhere: sc_prep_run failed with
 * SC_ENODATA (the second noise estimate had no unmarked differences left).
 * With the floor (prep.h, sc_prep_outliers note 4) the outlier step
 * changes nothing: no value replaced or cut, every observation bit for bit
 * as with step 3 off, the floor active in all three channels and the
 * test's sigma the floor; the solve then gives the biases to the bounds of
 * test_noise_free_ray (the same data reach it).  Step 2's sigmas stay
 * finite (no 0/0) and below 1e-3 of the floor.
 * The noisy pass: its noise (5 m, 0.14 mrad) is ten times the default
 * floor, which is therefore inactive and the test's sigma is step 2's,
 * bit for bit: the decisions are those without a floor.
 */
static void
test_noise_free_outliers(void **s)
{
    static sc_obs off[MAX_OBS];
    const pass *ps = get_pass(0);
    sc_prep_config pc;
    sc_prep_stats st, st_off;
    sc_est_result res;
    sc_prep_work w = work();
    double e[3];
    int i, ch, n_diff = 0;
    (void)s;
    prep_config(&pc, 1);    /* every step on, as for a noisy pass */
    memcpy(g_obs, ps->raw, (size_t)ps->n * sizeof *g_obs);
    assert_int_equal(sc_prep_run(&pc, g_obs, ps->n, &w, &st), SC_OK);
    pc.outlier.enable = 0;
    memcpy(off, ps->raw, (size_t)ps->n * sizeof *off);
    assert_int_equal(sc_prep_run(&pc, off, ps->n, &w, &st_off), SC_OK);
    for (ch = 0; ch < 3; ch++) {
        printf("  noise-free ch %d: step-2 sigma VD %.3g MAD %.3g fit %.3g; test sigma %.3g "
               "(floor %.3g, active %d); replaced %d cut %d (want 0, 0)\n", ch,
               st.noise.sigma_vd[ch], st.noise_first.sigma_mad[ch], st.noise.sigma_fit[ch],
               st.outlier.sigma_used[ch], st.outlier.sigma_floor[ch],
               st.outlier.floor_active[ch], st.outlier.n_replaced[ch], st.outlier.n_cut[ch]);
        assert_int_equal(st.outlier.n_replaced[ch], 0);
        assert_int_equal(st.outlier.n_cut[ch], 0);
        assert_int_equal(st.outlier.floor_active[ch], 1);
        assert_true(st.outlier.sigma_used[ch] == st.outlier.sigma_floor[ch]);
        assert_true(st.outlier.sigma_floor[ch] == pc.outlier.sigma_floor[ch]);
        assert_true(isfinite(st.noise.sigma_vd[ch]) && isfinite(st.noise.sigma_mad[ch])
                    && isfinite(st.noise.sigma_fit[ch]));
        assert_true(st.noise.sigma_vd[ch] >= 0.0
                    && st.noise.sigma_vd[ch] < 1e-3 * st.outlier.sigma_floor[ch]);
    }
    assert_int_equal(st.outlier.n_runs_cut, 0);
    for (i = 0; i < ps->n; i++)
        n_diff += !same_obs(&g_obs[i], &off[i]);
    printf("  noise-free: %d of %d observations differ from the run without step 3 "
           "(want 0); %d usable\n", n_diff, ps->n, st.n_usable);
    assert_int_equal(n_diff, 0);
    assert_int_equal(st.n_usable, st_off.n_usable);
    pc.outlier.enable = 1;
    assert_int_equal(run(ps, &pc, 1, 6, &st, &res), SC_OK);
    errors(&res, "noise-free, steps 2 and 3 on", e);
    tu_close(res.bias[0], g_bias[0], 1e-3, "R0 (m)");
    tu_close(res.bias[1], g_bias[1], 1e-8, "A0 (rad)");
    tu_close(res.bias[2], g_bias[2], 1e-8, "E0 (rad)");
    /* the noisy pass: the floor inactive, the test's sigma step 2's */
    ps = get_pass(1);
    prep_config(&pc, 1);
    memcpy(g_obs, ps->raw, (size_t)ps->n * sizeof *g_obs);
    assert_int_equal(sc_prep_run(&pc, g_obs, ps->n, &w, &st), SC_OK);
    for (ch = 0; ch < 3; ch++) {
        printf("  noisy ch %d: test sigma %.5g = step 2's %.5g (floor %.3g, active %d)\n", ch,
               st.outlier.sigma_used[ch], st.noise.sigma[ch], st.outlier.sigma_floor[ch],
               st.outlier.floor_active[ch]);
        assert_int_equal(st.outlier.floor_active[ch], 0);
        assert_true(st.outlier.sigma_used[ch] == st.noise.sigma[ch]);
    }
}

/* one step off, seed noise: the largest bias error in formal sigmas */
static double
step_off(int step, int edit, sc_prep_stats *st, sc_est_result *res, const char *what)
{
    const pass *ps = get_pass(1);
    sc_prep_config pc;
    double e[3];
    prep_config(&pc, 1);
    if (step == 1) pc.unwrap.enable = 0;
    if (step == 3) pc.outlier.enable = 0;
    if (step == 4) pc.syst.enable = 0;
    if (step == 5) pc.time.enable = 0;
    if (step == 6) pc.refr.enable = 0;
    if (step == 7) pc.cutoff.enable = 0;
    int r = run(ps, &pc, edit, 3, st, res);
    if (r != SC_OK)
        printf("  (last solve: %s)\n", sc_strerror(r));
    /* what a step costs is measured at a converged solve only: before the
     * estimator followed the A0 valley (issue 12) the step-7 case stopped
     * unconverged 29 sigma off, and that was taken for the cost */
    assert_int_equal(r, SC_OK);
    return errors(res, what, e);
}

/* steps 4 and 6: without them the biases are off by > 10 formal sigma
 * (measured 47 and 398); step 7: > 5 (measured 6.8, in R0) */
static void
test_step4_systematic_matters(void **s)
{
    sc_prep_stats st;
    sc_est_result res;
    (void)s;
    assert_true(step_off(4, 1, &st, &res, "step 4 (pointing model) off") > 10.0);
}

static void
test_step6_refraction_matters(void **s)
{
    sc_prep_stats st;
    sc_est_result res;
    (void)s;
    assert_true(step_off(6, 1, &st, &res, "step 6 (refraction) off") > 10.0);
}

static void
test_step7_cutoff_matters(void **s)
{
    sc_prep_stats st;
    sc_est_result res;
    (void)s;
    assert_true(step_off(7, 1, &st, &res, "step 7 (cut-off) off") > 5.0);
}

/*
 * Step 5 does NOT matter for the single-arc biases, and this test says so:
 * a fixed tag offset is equivalent to moving the orbit along itself (and,
 * for the station's rotation during the offset, turning it about the
 * Earth's axis, which leaves a zonal field invariant), so the free state
 * absorbs it.  Without the correction the biases move by less than 0.05
 * formal sigma (measured 0.000).  The latency matters where the orbit is
 * constrained (other arcs, radars, a known orbit).
 */
static void
test_step5_latency_absorbed(void **s)
{
    sc_prep_stats st;
    sc_est_result on, off;
    int k;
    (void)s;
    step_off(0, 1, &st, &on, "all on (reference)");
    step_off(5, 1, &st, &off, "step 5 (latency) off");
    for (k = 0; k < 3; k++)
        tu_close(off.bias[k], on.bias[k], 0.05 * on.sigma[6 + k], "bias, latency off vs on");
}

/*
 * Step 3 off and the estimator's own 5-sigma editing off: random-sign
 * outliers cost precision, not accuracy.  The residual rms grows to the
 * closed form sqrt(sigma^2 + m (20 sigma)^2 / n) with m the outliers the
 * simulator made in the channel (within 10 %: the noise's own sample
 * scatter is 1 %, the outliers' signs and the fit's absorption the rest);
 * the biases stay within 3 formal sigma (measured < 1 sigma).  With 1 %
 * at 20 sigma the "> 10 sigma" does not happen on this pass.
 */
static void
test_step3_outliers_cost_precision(void **s)
{
    const pass *ps = get_pass(1);
    sc_prep_stats st;
    sc_est_result res;
    int i, ch;
    (void)s;
    assert_true(step_off(3, 0, &st, &res, "step 3 off, no estimator editing") <= 3.0);
    for (ch = 0; ch < 3; ch++) {
        int m = 0, used = 0;
        double want;
        for (i = 0; i < ps->n; i++)
            if (!(g_obs[i].flags & SC_OBS_NO_ANGLES)) {
                used++;
                m += (ps->truth[i] >> ch) & 1;
            }
        want = g_sigma[ch] * sqrt(1.0 + 400.0 * m / used);
        printf("  channel %d: rms %.5g, want %.5g (%d outliers in %d)\n", ch, res.rms[ch],
               want, m, used);
        tu_close_rel(res.rms[ch], want, 0.10, 0.0, "rms with the outliers left in");
    }
}

/*
 * Step 1 off: the estimator wraps its azimuth residuals, so the biases do
 * not move (within 0.1 sigma); what breaks is the azimuth's statistics:
 * the variate-difference sigma (first pass, plain mean square) grows more
 * than 100-fold at the crossing, and step 3 cuts the points around it.
 */
static void
test_step1_unwrap_statistics(void **s)
{
    sc_prep_stats st_on, st_off;
    sc_est_result on, off;
    int k;
    (void)s;
    step_off(0, 1, &st_on, &on, "all on (reference)");
    step_off(1, 1, &st_off, &off, "step 1 (unwrap) off");
    printf("  az sigma VD first %.4g -> %.4g mrad; az cut %d -> %d\n",
           st_on.noise_first.sigma_vd[1] * 1e3, st_off.noise_first.sigma_vd[1] * 1e3,
           st_on.outlier.n_cut[1], st_off.outlier.n_cut[1]);
    assert_true(st_off.noise_first.sigma_vd[1] > 100.0 * st_on.noise_first.sigma_vd[1]);
    assert_true(st_off.outlier.n_cut[1] > st_on.outlier.n_cut[1]);
    for (k = 0; k < 3; k++)
        tu_close(off.bias[k], on.bias[k], 0.1 * on.sigma[6 + k], "bias, unwrap off vs on");
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_end_to_end_noise),
        cmocka_unit_test(test_noise_free_ray),
        cmocka_unit_test(test_noise_free_formula),
        cmocka_unit_test(test_noise_free_outliers),
        cmocka_unit_test(test_step1_unwrap_statistics),
        cmocka_unit_test(test_step3_outliers_cost_precision),
        cmocka_unit_test(test_step4_systematic_matters),
        cmocka_unit_test(test_step5_latency_absorbed),
        cmocka_unit_test(test_step6_refraction_matters),
        cmocka_unit_test(test_step7_cutoff_matters),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
