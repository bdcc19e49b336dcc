/*
 * test_sim.c - the pass simulator (lib/sim.c).
 *
 * Independent answers: the test's own propagation (one piece, the same
 * tight settings) and sc_obs_predict at each sample's true time; the GSL
 * mt19937 stream replayed here; sample statistics against the requested
 * sigmas; the rise and set times against the elevation on either side.
 *
 * Scenario: the 800 km near-polar orbit of the seed-like demo (a 70-degree
 * pass over 40 N 116 E in the first 15 minutes), J2..J6 gravity so that a
 * few hours cost little.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "selfcal/selfcal.h"

#define MAX_OBS 40000
#define NODES 4096
#define MAX_PASS 16

static sc_traj_node g_work[NODES], g_ref_nodes[NODES];
static sc_obs g_a[MAX_OBS], g_b[MAX_OBS];
static sc_sim_pass g_pa[MAX_PASS], g_pb[MAX_PASS];

typedef struct {
    sc_station st;
    sc_iframe fr;
    sc_force_model fm;
    sc_sim_config cfg;
    sc_traj ref;              /* the test's own trajectory */
} sim_case;

static void
case_setup(sim_case *c, double span_s, double rate_hz)
{
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD, 346.09502 * SC_DEG_RAD,
                             90.0 * SC_DEG_RAD, 287.574175 * SC_DEG_RAD};
    sc_epoch t0;
    double m;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_int_equal(sc_station_init(&c->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0,
                                     0.0, 0.0), SC_OK);
    sc_sim_defaults(&c->cfg);
    c->cfg.span_s = span_s;
    c->cfg.rate_hz = rate_hz;
    c->cfg.bias_dt_s = 0.01;   /* the margin below is for |dT| up to 10 ms */
    m = sc_sim_margin_s(&c->cfg);
    c->cfg.bias_dt_s = 0.0;
    assert_true(sc_iframe_init(&c->fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -m,
                               span_s + m) >= 0);
    sc_force_defaults(&c->fm);
    c->fm.kind = SC_GRAV_ZONAL;
    c->fm.zonal_nmax = 6;
    c->fm.frame = &c->fr;
    assert_int_equal(sc_force_init(&c->fm, -m, span_s + m), SC_OK);
    /* the elements are GCRS ones (as in selfcal-sim): r_I = C(T0) r_GCRS */
    {
        double x[6], c0[3][3];
        int i;
        assert_int_equal(sc_kepler_to_state(SC_WGS84_GM_M3_S2, &el, x), SC_OK);
        sc_iframe_gcrs_matrix(&c->fr, c0);
        for (i = 0; i < 3; i++) {
            c->cfg.x0[i] = c0[i][0] * x[0] + c0[i][1] * x[1] + c0[i][2] * x[2];
            c->cfg.x0[3 + i] = c0[i][0] * x[3] + c0[i][1] * x[4] + c0[i][2] * x[5];
        }
    }
}

/* the test's own propagation over the whole span, in one piece */
static void
case_reference(sim_case *c)
{
    sc_prop_config pc;
    double m = 2.0;
    sc_prop_defaults(&pc);
    pc.rel_tol = 1e-13;
    pc.abs_tol_m = 1e-7;
    pc.max_step_s = 30.0;
    pc.with_stm = 0;
    assert_int_equal(sc_traj_init(&c->ref, g_ref_nodes, NODES), SC_OK);
    assert_int_equal(sc_propagate(&pc, sc_force_accel_cb, &c->fm, c->cfg.x0, 0.0, -m,
                                  c->cfg.span_s + m, &c->ref), SC_OK);
}

static int
run(const sim_case *c, const sc_sim_config *cfg, sc_obs *out, sc_sim_pass *pass, int *n_pass)
{
    int n = 0;
    assert_int_equal(sc_sim_run(cfg, &c->st, &c->fr, &c->fm, g_work, NODES, out, MAX_OBS, &n,
                                pass, MAX_PASS, n_pass), SC_OK);
    return n;
}

static sc_obs_pred
ref_predict(const sim_case *c, double t)
{
    sc_obs_pred p;
    assert_int_equal(sc_obs_predict(&c->cfg.obs, &c->st, &c->fr, &c->ref, t, 0, &p), SC_OK);
    return p;
}

static int
same_obs(const sc_obs *a, const sc_obs *b, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (a[i].t.s != b[i].t.s || a[i].t.f != b[i].t.f || a[i].range_m != b[i].range_m
            || a[i].az_rad != b[i].az_rad || a[i].el_rad != b[i].el_rad)
            return 0;
    return 1;
}

/* ---- determinism --------------------------------------------------------- */

static void
test_same_seed_same_output(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    int na, nb, npa, npb;
    (void)state;
    case_setup(&c, 900.0, 10.0);
    cfg = c.cfg;
    cfg.sigma_range_m = 5.0;
    cfg.sigma_az_rad = cfg.sigma_el_rad = 0.14e-3;
    cfg.seed = 7;
    na = run(&c, &cfg, g_a, g_pa, &npa);
    nb = run(&c, &cfg, g_b, g_pb, &npb);
    assert_true(na > 5000);
    assert_int_equal(na, nb);
    assert_int_equal(npa, npb);
    assert_true(same_obs(g_a, g_b, na));
    cfg.seed = 8;
    nb = run(&c, &cfg, g_b, g_pb, &npb);
    assert_int_equal(na, nb);            /* the samples are the same ... */
    assert_false(same_obs(g_a, g_b, na)); /* ... the noise is not */
    assert_true(g_a[0].t.s == g_b[0].t.s && g_a[0].t.f == g_b[0].t.f);
}

/* ---- noise ----------------------------------------------------------------- */

static void
stats(const double *x, int n, double *mean, double *sd)
{
    double s = 0.0, q = 0.0;
    int i;
    for (i = 0; i < n; i++)
        s += x[i];
    *mean = s / n;
    for (i = 0; i < n; i++)
        q += (x[i] - *mean) * (x[i] - *mean);
    *sd = sqrt(q / (n - 1));
}

static void
test_noise(void **state)
{
    static sim_case c;
    static double d[3][MAX_OBS];
    sc_sim_config cfg;
    double sig[3] = {5.0, 0.14e-3, 0.14e-3}, mean, sd;
    const char *name[3] = {"range", "az", "el"};
    gsl_rng *rng;
    int na, nb, npa, npb, i, k;
    (void)state;
    case_setup(&c, 900.0, 10.0);
    cfg = c.cfg;
    cfg.seed = 12345;
    na = run(&c, &cfg, g_a, g_pa, &npa);           /* noise-free */
    cfg.sigma_range_m = sig[0];
    cfg.sigma_az_rad = sig[1];
    cfg.sigma_el_rad = sig[2];
    nb = run(&c, &cfg, g_b, g_pb, &npb);
    assert_int_equal(na, nb);
    /* the documented stream: mt19937 seeded with 'seed', three
     * gsl_ran_gaussian(rng, 1) per sample in the order R, A, E */
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    assert_non_null(rng);
    gsl_rng_set(rng, cfg.seed);
    for (i = 0; i < na; i++) {
        assert_true(g_a[i].t.s == g_b[i].t.s && g_a[i].t.f == g_b[i].t.f);
        d[0][i] = g_b[i].range_m - g_a[i].range_m;
        d[1][i] = sc_wrap_pi(g_b[i].az_rad - g_a[i].az_rad);
        d[2][i] = g_b[i].el_rad - g_a[i].el_rad;
        for (k = 0; k < 3; k++) {
            /* a range of 3e6 m carries 5e-10 m of rounding: 1e-9 of sigma */
            double z = gsl_ran_gaussian(rng, 1.0);
            tu_close(d[k][i] / sig[k], z, 1e-8, "noise / sigma vs the replayed draw");
        }
    }
    gsl_rng_free(rng);
    for (k = 0; k < 3; k++) {
        stats(d[k], na, &mean, &sd);
        printf("  %-5s n %d: mean %+.3e (3 SE %.3e), sd %.5e (want %.5e, 3 SE %.3e)\n",
               name[k], na, mean, 3 * sig[k] / sqrt(na), sd, sig[k],
               3 * sig[k] / sqrt(2.0 * (na - 1)));
        /* within 3 standard errors: SE(mean) = sigma / sqrt(n), SE(sd) =
         * sigma / sqrt(2 (n - 1)) for a Gaussian */
        tu_close(mean, 0.0, 3.0 * sig[k] / sqrt(na), "noise mean");
        tu_close(sd, sig[k], 3.0 * sig[k] / sqrt(2.0 * (na - 1)), "noise sd");
    }
}

/* ---- biases ---------------------------------------------------------------- */

static void
test_biases(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    int na, nb, npa, npb, i;
    (void)state;
    case_setup(&c, 900.0, 10.0);
    cfg = c.cfg;
    na = run(&c, &cfg, g_a, g_pa, &npa);
    cfg.bias_range_m = 100.0;
    cfg.bias_az_rad = 5e-3;
    cfg.bias_el_rad = -3e-3;
    nb = run(&c, &cfg, g_b, g_pb, &npb);
    assert_int_equal(na, nb);   /* the mask is on the true elevation */
    for (i = 0; i < na; i++) {
        /* measured = true + bias, to the rounding of the sums: 3e6 m ->
         * 5e-10 m, 2 pi -> 9e-16 rad */
        tu_close(g_b[i].range_m - g_a[i].range_m, 100.0, 1e-8, "range bias");
        tu_close(sc_wrap_pi(g_b[i].az_rad - g_a[i].az_rad), 5e-3, 1e-14, "az bias");
        tu_close(g_b[i].el_rad - g_a[i].el_rad, -3e-3, 1e-14, "el bias");
    }
}

static void
test_time_tag_bias(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    double dt = 2.5e-3, wr = 0, wa = 0;
    int na, nb, npa, npb, i;
    (void)state;
    case_setup(&c, 900.0, 10.0);
    case_reference(&c);
    cfg = c.cfg;
    na = run(&c, &cfg, g_a, g_pa, &npa);
    cfg.bias_dt_s = dt;
    nb = run(&c, &cfg, g_b, g_pb, &npb);
    assert_true(abs(na - nb) <= 1);  /* a sample may cross the mask */
    for (i = 0; i < nb; i++) {
        /* recorded tag t = true + dT: the value is h(t - dT) */
        double t = sc_time_diff(g_b[i].t, c.fr.t0);
        sc_obs_pred p = ref_predict(&c, t - dt), q;
        /* the simulator's chunked propagation vs the test's single one:
         * both at rel 1e-13 / 1e-7 m, so millimetres would be a bug;
         * 1e-5 m and 1e-11 rad allow for the integrators' restarts */
        tu_close(g_b[i].range_m, p.range_m, 1e-5, "range at t - dT");
        tu_close(sc_wrap_pi(g_b[i].az_rad - p.az_rad), 0.0, 1e-11, "az at t - dT");
        tu_close(g_b[i].el_rad, p.el_rad, 1e-11, "el at t - dT");
        /* the sign, to first order: h(t - dT) - h(t) = -dT rate; the
         * second order dT^2 |R''| / 2 is below 2e-4 m (|R''| < 60 m/s^2) */
        assert_int_equal(sc_obs_predict(&c.cfg.obs, &c.st, &c.fr, &c.ref, t,
                                        SC_OBS_WANT_RATES, &q), SC_OK);
        wr = fmax(wr, fabs(dt * q.rate[0]));
        tu_close(g_b[i].range_m - q.range_m, -dt * q.rate[0], 2e-4, "range: -dT Rdot");
        wa = fmax(wa, fabs(dt * q.rate[2]));
        tu_close(g_b[i].el_rad - q.el_rad, -dt * q.rate[2], 1e-9, "el: -dT Edot");
    }
    /* the effect is far above the tolerances: 6 km/s x 2.5 ms = 15 m */
    assert_true(wr > 10.0 && wa > 1e-6);
}

/* ---- passes ---------------------------------------------------------------- */

static void
check_pass(const sim_case *c, const sc_sim_config *cfg, const sc_obs *o, const sc_sim_pass *p)
{
    double dt = 1.0 / cfg->rate_hz, t_first, t_last, h = 1e-3;
    int i;
    t_first = sc_time_diff(o[p->first].t, c->fr.t0) - cfg->bias_dt_s;
    t_last = sc_time_diff(o[p->first + p->n - 1].t, c->fr.t0) - cfg->bias_dt_s;
    /* the samples are the grid points between rise and set */
    assert_true(t_first >= p->t_rise_s && t_first - dt < p->t_rise_s);
    assert_true(t_last <= p->t_set_s && t_last + dt > p->t_set_s);
    assert_true(p->t_max_el_s >= t_first && p->t_max_el_s <= t_last);
    /* rise and set at the mask to 1 ms: the elevation from the test's own
     * trajectory is below the mask 1 ms outside, above it 1 ms inside */
    assert_true(ref_predict(c, p->t_rise_s - h).el_rad < cfg->mask_rad);
    assert_true(ref_predict(c, p->t_rise_s + h).el_rad >= cfg->mask_rad);
    assert_true(ref_predict(c, p->t_set_s - h).el_rad >= cfg->mask_rad);
    assert_true(ref_predict(c, p->t_set_s + h).el_rad < cfg->mask_rad);
    /* and every sample is above it, noise-free: the model itself */
    for (i = 0; i < p->n; i++) {
        double t = sc_time_diff(o[p->first + i].t, c->fr.t0) - cfg->bias_dt_s;
        sc_obs_pred q = ref_predict(c, t);
        assert_true(q.el_rad >= cfg->mask_rad);
        tu_close(o[p->first + i].el_rad - cfg->bias_el_rad, q.el_rad, 1e-11, "el");
    }
}

static void
test_passes_over_a_day(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    int n, np, i, k, wraps = 0;
    (void)state;
    case_setup(&c, 86400.0, 1.0);
    case_reference(&c);
    cfg = c.cfg;
    cfg.mask_rad = 10.0 * SC_DEG_RAD;
    cfg.bias_az_rad = 3.0;     /* turn many azimuths past north */
    cfg.bias_dt_s = -4e-3;
    n = run(&c, &cfg, g_a, g_pa, &np);
    printf("  one day at 1 Hz: %d passes, %d samples\n", np, n);
    assert_true(np >= 3);
    for (k = 0; k < np; k++) {
        printf("    pass %d: %.3f .. %.3f s, max el %.3f deg, %d samples%s\n", k + 1,
               g_pa[k].t_rise_s, g_pa[k].t_set_s, g_pa[k].max_el_rad / SC_DEG_RAD, g_pa[k].n,
               g_pa[k].flags ? " (cut by the span)" : "");
        assert_int_equal(g_pa[k].first, k ? g_pa[k - 1].first + g_pa[k - 1].n : 0);
        if (!g_pa[k].flags)
            check_pass(&c, &cfg, g_a, &g_pa[k]);
    }
    for (i = 0; i < n; i++) {
        assert_true(g_a[i].az_rad >= 0.0 && g_a[i].az_rad < SC_2PI);
        wraps += i > 0 && fabs(g_a[i].az_rad - g_a[i - 1].az_rad) > SC_PI;
    }
    assert_true(wraps >= 1);   /* the [0, 2 pi) wrap was exercised */
}

/* a pass in progress at the start of the span, and one cut at its end */
static void
test_open_passes(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    int n, np;
    (void)state;
    case_setup(&c, 900.0, 10.0);
    cfg = c.cfg;
    cfg.span_s = 300.0;          /* the pass rises at 16 s and is still up */
    n = run(&c, &cfg, g_a, g_pa, &np);
    assert_int_equal(np, 1);
    assert_true(g_pa[0].flags == SC_SIM_PASS_OPEN_END);
    assert_int_equal(n, g_pa[0].n);
    TU_CLOSE(g_pa[0].t_set_s, 300.0, 1e-9);
    cfg.mask_rad = -0.5 * SC_PI; /* always above: one pass, all samples */
    n = run(&c, &cfg, g_a, g_pa, &np);
    assert_int_equal(np, 1);
    assert_int_equal(n, 3001);
    assert_true(g_pa[0].flags == (SC_SIM_PASS_OPEN_START | SC_SIM_PASS_OPEN_END));
}

/* chunks: a small node buffer gives the same observations, to the
 * integrator's restarts; buffers that are too small give SC_EFULL */
static void
test_chunks_and_full(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    double w = 0;
    int na, nb = 0, npa, npb = 0, i;
    (void)state;
    case_setup(&c, 3000.0, 2.0);
    cfg = c.cfg;
    na = run(&c, &cfg, g_a, g_pa, &npa);
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, 12, g_b, MAX_OBS, &nb, g_pb,
                                MAX_PASS, &npb), SC_OK);
    assert_int_equal(na, nb);
    for (i = 0; i < na; i++) {
        w = fmax(w, fabs(g_a[i].range_m - g_b[i].range_m));
        /* restarting RKF78 (rel 1e-13, 1e-7 m) every few minutes: 1e-5 m */
        tu_close(g_b[i].range_m, g_a[i].range_m, 1e-5, "range, small buffer");
    }
    printf("  12-node buffer vs 4096: max |dR| %.2e m\n", w);
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, 2, g_b, MAX_OBS, &nb, g_pb,
                                MAX_PASS, &npb), SC_EFULL);
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, NODES, g_b, 100, &nb, g_pb,
                                MAX_PASS, &npb), SC_EFULL);
    assert_int_equal(nb, 100);
    assert_int_equal(npb, 1);
    assert_true(g_pb[0].flags & SC_SIM_PASS_OPEN_END);
    for (i = 0; i < 100; i++)
        assert_true(same_obs(&g_a[i], &g_b[i], 1));
}

static void
test_bad_config(void **state)
{
    static sim_case c;
    sc_sim_config cfg;
    int n = -1, np = -1;
    (void)state;
    case_setup(&c, 900.0, 10.0);
    cfg = c.cfg;
    assert_true(cfg.rate_hz == 10.0 && cfg.seed == 1 && cfg.span_s == 900.0);
    cfg.rate_hz = 0.0;
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, NODES, g_a, MAX_OBS, &n,
                                g_pa, MAX_PASS, &np), SC_EINVAL);
    cfg = c.cfg;
    cfg.sigma_el_rad = -1.0;
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, NODES, g_a, MAX_OBS, &n,
                                g_pa, MAX_PASS, &np), SC_EINVAL);
    cfg = c.cfg;
    cfg.x0[2] = NAN;
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, NODES, g_a, MAX_OBS, &n,
                                g_pa, MAX_PASS, &np), SC_EINVAL);
    cfg = c.cfg;
    cfg.mask_rad = 2.0;
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, NODES, g_a, MAX_OBS, &n,
                                g_pa, MAX_PASS, &np), SC_EINVAL);
    assert_int_equal(n, -1);
    cfg = c.cfg;
    cfg.min_pass_s = 1e6;       /* every pass is too short: none kept */
    assert_int_equal(sc_sim_run(&cfg, &c.st, &c.fr, &c.fm, g_work, NODES, g_a, MAX_OBS, &n,
                                g_pa, MAX_PASS, &np), SC_OK);
    assert_int_equal(n, 0);
    assert_int_equal(np, 0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_seed_same_output),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_biases),
        cmocka_unit_test(test_time_tag_bias),
        cmocka_unit_test(test_passes_over_a_day),
        cmocka_unit_test(test_open_passes),
        cmocka_unit_test(test_chunks_and_full),
        cmocka_unit_test(test_bad_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
