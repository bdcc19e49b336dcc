/*
 * test_npoint.c - normal points (lib/npoint.c), each claim against an
 * independent answer:
 *  - a polynomial signal of degree <= the fit degree (irregular tags, a
 *    gap inside a bin, a long gap) is reproduced exactly: the polynomial
 *    evaluated at the point's tag;
 *  - a plain mean (degree 0, one bin) carries the curvature error
 *    a (n^2 - 1) h^2 / 24 of n uniform samples (closed form);
 *  - white noise of known sigma: the points' scatter is sigma / sqrt(n)
 *    (seeded, within 3 standard errors), neighbours uncorrelated, the
 *    sigmas from the residuals match;
 *  - the azimuth across north (wrapped input and unwrapped input);
 *  - 5-s bins at 2 Hz through an 86-degree pass's keyhole: the window
 *    bounded in time follows the azimuth (the closed-form signal), and
 *    what that costs in variance;
 *  - flags: missing channels, short bins, lone bins, empty points;
 *  - NaN, bad configuration, unsorted tags, a small output: refused with
 *    nothing written;
 *  - the key claim: on simulated 10-minute 100 Hz passes (noise, biases;
 *    four geometries from 31 to 83 degrees, five seeds) the bias estimate
 *    from normal points equals the estimate from all 60,000 samples to
 *    < 0.1 formal sigma, and the formal sigmas agree within 5 %.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "selfcal/selfcal.h"
#include "selfcal/estimate.h"
#include "selfcal/npoint.h"
#include "selfcal/sim.h"

#define TWO_PI (2.0 * SC_PI)

static sc_epoch g_t0 = {1772337600, 0.25};   /* 2026-03-01T04:00:00 (TAI s) */

/* the test signals: polynomials in t (s from g_t0) */
static double
poly(const double *c, int d, double t)
{
    double v = c[d];
    int k;
    for (k = d - 1; k >= 0; k--)
        v = v * t + c[k];
    return v;
}

static const double c_range[5] = {1.2e6, -6500.0, 4.1, 0.031, -2.2e-4};
static const double c_az[5] = {1.0, 0.012, -3.0e-4, 2.0e-6, -1.5e-8};
static const double c_el[5] = {0.3, 0.004, 1.0e-4, -1.0e-6, 4.0e-9};

static void
fill(sc_obs *o, double t, int deg)
{
    o->t = sc_time_add(g_t0, t);
    o->range_m = poly(c_range, deg, t);
    o->az_rad = poly(c_az, deg, t);
    o->el_rad = poly(c_el, deg, t);
    o->flags = 0;
}

static sc_obs g_in[70000], g_out[70000];
static sc_npoint_info g_info[70000];
static sc_npoint_bin g_work[70000];

/*
 * Degree-4 signals, 60 s at ~100 Hz with tags jittered by up to +-3 ms,
 * no samples in [20.2, 20.7) s (a gap inside a bin) and none in [40, 52) s
 * (longer than the 5-bin window: the bins after it are fitted from one
 * side only).  Independent answer: the polynomials at the points' tags.
 * Tolerance 1e-12 relative (range 1.2e6 m: 1.2e-6 m; angles ~1 rad):
 * the fit's rounding on values that change by 35 km over a window is
 * ~1e-9 m, far below.
 */
static void
test_polynomial_exact(void **state)
{
    sc_npoint_config c;
    sc_npoint_stats st;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    int n = 0, i, m, j;
    double t, worst[3] = {0, 0, 0};
    (void)state;
    gsl_rng_set(r, 3);
    for (i = 0; i < 6000; i++) {
        t = 0.01 * i + 0.003 * (2.0 * gsl_rng_uniform(r) - 1.0);
        if ((t >= 20.2 && t < 20.7) || (t >= 40.0 && t < 52.0))
            continue;
        fill(&g_in[n++], t, 4);
    }
    gsl_rng_free(r);
    sc_npoint_defaults(&c);
    c.phase_s = 0.005;
    assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, 70000, &m, &st), SC_OK);
    assert_int_equal(st.n_in, n);
    assert_int_equal(m, st.n_bins);
    assert_true(m >= 48 && m <= 50);          /* 60 bins minus the 12 s gap */
    for (j = 0; j < m; j++) {
        double tj = sc_time_diff(g_out[j].t, g_t0);
        double e[3];
        assert_int_equal(g_out[j].flags, 0);
        e[0] = fabs(g_out[j].range_m - poly(c_range, 4, tj)) / 1.2e6;
        e[1] = fabs(g_out[j].az_rad - poly(c_az, 4, tj));
        e[2] = fabs(g_out[j].el_rad - poly(c_el, 4, tj));
        for (i = 0; i < 3; i++)
            worst[i] = e[i] > worst[i] ? e[i] : worst[i];
        assert_true(g_info[j].n[0] == g_info[j].count && g_info[j].n[1] == g_info[j].count);
    }
    printf("  degree-4 signals, %d points from %d samples: largest relative error %.1e %.1e "
           "%.1e (R, A, E)\n", m, n, worst[0], worst[1], worst[2]);
    for (i = 0; i < 3; i++)
        TU_CLOSE(worst[i], 0.0, 1e-12);
}

/*
 * Degree 0 over one bin is the plain mean: for x = a t^2 / 2 sampled at
 * n uniform tags h apart, the mean exceeds x(tc) by a (n^2 - 1) h^2 / 24
 * (closed form: the variance of the tags).  A degree-2 fit (the default
 * window) removes it.  Tolerances: 1e-12 relative of the curvature term.
 */
static void
test_plain_mean_curvature(void **state)
{
    sc_npoint_config c;
    sc_npoint_stats st;
    const double a = 7e-3, h = 0.01;   /* the 85-degree azimuth's rad/s^2 */
    int i, m, n = 300;
    double want = a * (100.0 * 100.0 - 1.0) * h * h / 24.0;
    (void)state;
    for (i = 0; i < n; i++) {
        double t = h * i;
        g_in[i].t = sc_time_add(g_t0, t);
        g_in[i].range_m = 1e6;
        g_in[i].az_rad = 3.0 + 0.5 * a * t * t;
        g_in[i].el_rad = 0.5;
        g_in[i].flags = 0;
    }
    sc_npoint_defaults(&c);
    c.degree = 0;
    c.half_window = 0;
    c.phase_s = 0.5 * h;
    assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, n, &m, &st), SC_OK);
    assert_int_equal(m, 3);
    for (i = 0; i < m; i++) {
        double tj = sc_time_diff(g_out[i].t, g_t0);
        double e = g_out[i].az_rad - (3.0 + 0.5 * a * tj * tj);
        tu_close_rel(e, want, 1e-9, 0, "plain-mean curvature error");
    }
    printf("  plain mean over 1 s: curvature error %.3e rad (a T^2/24 = %.3e)\n", want,
           a / 24.0);
    c.degree = 2;
    c.half_window = 1;
    assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, n, &m, &st), SC_OK);
    for (i = 0; i < m; i++) {
        double tj = sc_time_diff(g_out[i].t, g_t0);
        TU_CLOSE(g_out[i].az_rad, 3.0 + 0.5 * a * tj * tj, 1e-12);
    }
}

/*
 * White noise of sigma on a smooth (cubic) signal, 100 Hz, 3000 bins of
 * 100 samples.  Independent answers: the noise-free signal at each
 * point's tag and sigma / sqrt(100).  The sample variance of the errors
 * over M = 3000 points has relative standard error sqrt(2 / M) = 2.6 %:
 * required within 3 SE (plus the ~0.2 % the fit correction adds, note 2);
 * the mean within 3 SE of 0; the lag-1 correlation within 3 / sqrt(M);
 * the sigmas from the residuals (sigma = 0 in the configuration): their
 * mean square within 3 SE of sigma^2 / 100 (SE sqrt(2 / (99 M)) = 0.26 %,
 * plus the fit's degrees of freedom taken from the bin, 5/500 = 1 %).
 */
static void
test_white_noise(void **state)
{
    const int nb = 3000, per = 100;
    const double sg[3] = {5.0, 0.14e-3, 0.2e-3};
    sc_npoint_config c;
    sc_npoint_stats st;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0}, lag[3] = {0, 0, 0}, prev[3] = {0, 0, 0};
    double msig[3] = {0, 0, 0};
    int i, m, k, n = nb * per;
    static sc_obs *in;
    (void)state;
    in = malloc((size_t)n * sizeof(*in));
    assert_non_null(in);
    gsl_rng_set(r, 17);
    for (i = 0; i < n; i++) {
        double t = 0.01 * i;
        in[i].t = sc_time_add(g_t0, t);
        in[i].range_m = poly(c_range, 3, t * 0.02) + gsl_ran_gaussian(r, sg[0]);
        in[i].az_rad = poly(c_az, 3, t * 0.02) + gsl_ran_gaussian(r, sg[1]);
        in[i].el_rad = poly(c_el, 3, t * 0.02) + gsl_ran_gaussian(r, sg[2]);
        in[i].flags = 0;
    }
    gsl_rng_free(r);
    sc_npoint_defaults(&c);
    c.phase_s = 0.005;
    assert_int_equal(sc_npoint_make(&c, in, n, g_out, g_info, g_work, 70000, &m, &st), SC_OK);
    assert_int_equal(m, nb);
    for (i = 0; i < m; i++) {
        double tj = sc_time_diff(g_out[i].t, g_t0) * 0.02;
        double e[3];
        e[0] = g_out[i].range_m - poly(c_range, 3, tj);
        e[1] = g_out[i].az_rad - poly(c_az, 3, tj);
        e[2] = g_out[i].el_rad - poly(c_el, 3, tj);
        for (k = 0; k < 3; k++) {
            e[k] /= sg[k] / sqrt((double)per);   /* in units of the point's sigma */
            sum[k] += e[k];
            sum2[k] += e[k] * e[k];
            if (i > 0)
                lag[k] += e[k] * prev[k];
            prev[k] = e[k];
            msig[k] += g_info[i].sigma[k] * g_info[i].sigma[k] / (sg[k] * sg[k] / per);
        }
        assert_int_equal(g_info[i].n[0], per);
    }
    for (k = 0; k < 3; k++) {
        double mean = sum[k] / m, var = sum2[k] / m - mean * mean, rho = lag[k] / (m - 1) / var;
        printf("  channel %d: scatter / (sigma/sqrt(n)) %.4f, mean %+.4f, lag-1 corr %+.4f, "
               "residual sigmas^2 / want %.4f\n", k, sqrt(var), mean, rho, msig[k] / m);
        TU_CLOSE(var, 1.0, 3.0 * sqrt(2.0 / m) + 0.002);
        TU_CLOSE(mean, 0.0, 3.0 / sqrt((double)m));
        TU_CLOSE(rho, 0.0, 3.0 / sqrt((double)m));
        TU_CLOSE(msig[k] / m, 1.0, 3.0 * sqrt(2.0 / (99.0 * m)) + 0.01);
    }
    /* with the sigmas configured: exactly sigma / sqrt(n) */
    memcpy(c.sigma, sg, sizeof(c.sigma));
    assert_int_equal(sc_npoint_make(&c, in, n, g_out, g_info, g_work, 70000, &m, &st), SC_OK);
    for (k = 0; k < 3; k++)
        tu_close_rel(g_info[7].sigma[k], sg[k] / 10.0, 1e-15, 0, "configured sigma / sqrt(n)");
    free(in);
}

/*
 * The azimuth across north, both ways, wrapped to [0, 2pi) as a unit
 * sends it, and unwrapped (continuous past 2pi) as the pipeline leaves
 * it.  Independent answer: the continuous linear-plus-quadratic azimuth
 * at the point's tag; wrapped input gives points in [0, 2pi) equal to it
 * modulo 2pi, unwrapped input gives it on its own branch.  1e-12 rad.
 */
static void
test_azimuth_wrap(void **state)
{
    sc_npoint_config c;
    sc_npoint_stats st;
    int dir, wrapped, i, m, n = 1000;
    (void)state;
    sc_npoint_defaults(&c);
    c.phase_s = 0.005;
    for (dir = -1; dir <= 1; dir += 2)
        for (wrapped = 0; wrapped <= 1; wrapped++) {
            /* crosses north at t = 5 s, mid-bin */
            double a0 = TWO_PI - dir * 0.05, rate = dir * 0.01, acc = 2e-4;
            int crossed = 0;
            for (i = 0; i < n; i++) {
                double t = 0.01 * i, a = a0 + rate * t + 0.5 * acc * t * t;
                fill(&g_in[i], t, 1);
                g_in[i].az_rad = wrapped ? fmod(a, TWO_PI) : a;
            }
            assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, n, &m, &st), SC_OK);
            assert_int_equal(m, 10);
            for (i = 0; i < m; i++) {
                double t = sc_time_diff(g_out[i].t, g_t0), a = a0 + rate * t + 0.5 * acc * t * t;
                double got = g_out[i].az_rad;
                if (wrapped) {
                    assert_true(got >= 0.0 && got < TWO_PI);
                    TU_CLOSE(sc_wrap_pi(got - a), 0.0, 1e-12);
                } else {
                    TU_CLOSE(got, a, 1e-12);
                }
                crossed += (a < TWO_PI) != (a0 < TWO_PI);
            }
            assert_true(crossed > 0);   /* the points span the crossing */
        }
}

/*
 * Flags.  100 Hz, 10 bins, linear signals; bin 2: range flagged on every
 * sample (the point has angles only, NO_RANGE); bin 4: angles on all but
 * 2 samples flagged (fewer than min_points = 3: NO_ANGLES, counted
 * short); bin 6: everything flagged (no point); bin 8: every other range
 * sample flagged, their values NaN (used: 50 samples, values exact).
 * Independent answer: the counts by construction, the signal at the tags.
 */
static void
test_flags(void **state)
{
    sc_npoint_config c;
    sc_npoint_stats st;
    int i, m, n = 1000, j;
    (void)state;
    for (i = 0; i < n; i++) {
        int b = i / 100;
        fill(&g_in[i], 0.01 * i, 1);
        if (b == 2)
            g_in[i].flags |= SC_OBS_NO_RANGE | SC_OBS_EDITED;
        if (b == 4 && i % 100 >= 2)
            g_in[i].flags |= SC_OBS_NO_ANGLES;
        if (b == 6)
            g_in[i].flags |= SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES;
        if (b == 8 && i % 2) {
            g_in[i].flags |= SC_OBS_NO_RANGE;
            g_in[i].range_m = NAN;
        }
    }
    sc_npoint_defaults(&c);
    c.phase_s = 0.005;
    assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, n, &m, &st), SC_OK);
    assert_int_equal(st.n_bins, 10);
    assert_int_equal(m, 9);
    assert_int_equal(st.n_short[1], 1);
    assert_int_equal(st.n_short[2], 1);
    assert_int_equal(st.n_short[0], 0);
    for (j = 0; j < m; j++) {
        int b = g_info[j].first / 100;
        double t = sc_time_diff(g_out[j].t, g_t0);
        unsigned want = b == 2 ? SC_OBS_NO_RANGE : b == 4 ? SC_OBS_NO_ANGLES : 0u;
        assert_true(b != 6);
        assert_int_equal(g_out[j].flags, want);
        assert_int_equal(g_info[j].n[0], b == 2 ? 0 : b == 8 ? 50 : 100);
        assert_int_equal(g_info[j].n[1], b == 4 ? 0 : 100);
        if (!(want & SC_OBS_NO_RANGE))
            tu_close_rel(g_out[j].range_m, poly(c_range, 1, t), 1e-12, 0, "range");
        if (!(want & SC_OBS_NO_ANGLES))
            TU_CLOSE(g_out[j].el_rad, poly(c_el, 1, t), 1e-12);
    }
    /* a lone bin: 3 samples with 20 s empty on both sides: short of the
     * degree + 2 = 8 the fit needs, so not formed (unfit) */
    for (i = 0; i < 3; i++)
        fill(&g_in[i], 30.0 + 0.01 * i, 1);
    for (i = 3; i < 103; i++)
        fill(&g_in[i], 50.0 + 0.01 * i, 1);
    assert_int_equal(sc_npoint_make(&c, g_in, 103, g_out, g_info, g_work, 103, &m, &st), SC_OK);
    assert_int_equal(st.n_unfit[0], 1);
    assert_int_equal(st.n_unfit[1], 1);
    assert_int_equal(m, st.n_bins - 1);
}

/* bad input: SC_EINVAL / SC_EFULL and nothing written (out, info and
 * the counts compared byte for byte with what was there) */
static void
test_refused(void **state)
{
    static sc_obs before[200];
    static sc_npoint_info ibefore[200];
    sc_npoint_config c, bad;
    sc_npoint_stats st, st0;
    int i, m = -7, n = 200, k;
    (void)state;
    for (i = 0; i < n; i++)
        fill(&g_in[i], 0.01 * i, 2);
    memset(g_out, 0x5a, sizeof(before));
    memset(g_info, 0x5a, sizeof(ibefore));
    memset(&st, 0x5a, sizeof(st));
    memcpy(before, g_out, sizeof(before));
    memcpy(ibefore, g_info, sizeof(ibefore));
    st0 = st;
    sc_npoint_defaults(&c);
    for (k = 0; k < 11; k++) {
        int want = SC_EINVAL, got;
        bad = c;
        fill(&g_in[50], 0.5, 2);
        fill(&g_in[60], 0.6, 2);
        switch (k) {
        case 0: g_in[50].el_rad = NAN; break;
        case 1: g_in[50].range_m = INFINITY; break;
        case 2: g_in[60].t = sc_time_add(g_t0, 0.1); break;   /* tags going back */
        case 3: bad.bin_s = 0; break;
        case 4: bad.bin_s = NAN; break;
        case 5: bad.degree = SC_NPOINT_MAX_DEGREE + 1; break;
        case 6: bad.half_window = -1; break;
        case 7: bad.phase_s = bad.bin_s; break;
        case 8: bad.min_points = 0; break;
        case 9: bad.sigma[1] = NAN; break;
        default: want = SC_EFULL; break;                     /* 2 bins, room for 1 */
        }
        got = sc_npoint_make(&bad, g_in, n, g_out, g_info, g_work, k == 10 ? 1 : n, &m, &st);
        if (got != want)
            fprintf(stderr, "case %d: status %d, want %d\n", k, got, want);
        assert_int_equal(got, want);
        assert_int_equal(m, -7);
        assert_memory_equal(g_out, before, sizeof(before));
        assert_memory_equal(g_info, ibefore, sizeof(ibefore));
        assert_memory_equal(&st, &st0, sizeof(st));
    }
    assert_int_equal(sc_npoint_make(NULL, g_in, n, g_out, g_info, g_work, n, &m, &st), SC_EINVAL);
    assert_int_equal(sc_npoint_make(&c, g_in, -1, g_out, g_info, g_work, n, &m, &st), SC_EINVAL);
    /* a NaN in a channel that is flagged missing is not input: accepted */
    fill(&g_in[50], 0.5, 2);
    fill(&g_in[60], 0.6, 2);
    g_in[50].el_rad = NAN;
    g_in[50].flags = SC_OBS_NO_ANGLES;
    assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, n, &m, &st), SC_OK);
    assert_int_equal(m, 2);
}

/* ---- the key claim: normal points = all the data, for the solve ---- */

static sc_traj_node g_nodes[2048];

typedef struct {
    double raan_deg;
    unsigned long seed;
} geometry;

/*
 * One 10-minute 100 Hz pass (the central 600 s of the pass over 40 N
 * 116 E; zonal J2..J6 in simulator and estimator, seed noise, Table 1
 * case 1 biases); estimated from all samples and from 1 s normal points
 * (weights sigma / sqrt(100), the nominal count), both from the pass's
 * own initial orbit.
 */
static void
np_vs_full(const geometry *g, double *worst_d, double *worst_s)
{
    static sc_iframe fr, fre;
    static sc_force_model fm, fme;
    static sc_sim_pass passes[8];
    static sc_obs *all;
    sc_sim_config cfg;
    sc_station st;
    sc_est_config ec;
    sc_est_result full, np;
    sc_npoint_config c;
    sc_npoint_stats ns;
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD, g->raan_deg * SC_DEG_RAD,
                             90.0 * SC_DEG_RAD, 287.574175 * SC_DEG_RAD};
    double xg[6], c0[3][3], span;
    int cap = 90100, n_out, n_pass, i, a, k, best = 0, lo, m, nnp;
    sc_epoch t0, tm;
    if (!all)
        all = malloc((size_t)cap * sizeof(*all));
    assert_non_null(all);
    assert_int_equal(sc_station_init(&st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0, 0),
                     SC_OK);
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0, 0, 0, SC_IFRAME_ERFA, -5.0, 1000.0) >= 0);
    sc_force_defaults(&fm);
    fm.frame = &fr;
    fm.kind = SC_GRAV_ZONAL;
    fm.zonal_nmax = 6;
    assert_int_equal(sc_force_init(&fm, -5.0, 1000.0), SC_OK);
    sc_sim_defaults(&cfg);
    assert_int_equal(sc_kepler_to_state(SC_WGS84_GM_M3_S2, &el, xg), SC_OK);
    sc_iframe_gcrs_matrix(&fr, c0);
    for (a = 0; a < 3; a++) {
        cfg.x0[a] = cfg.x0[3 + a] = 0.0;
        for (k = 0; k < 3; k++) {
            cfg.x0[a] += c0[a][k] * xg[k];
            cfg.x0[3 + a] += c0[a][k] * xg[3 + k];
        }
    }
    cfg.bias_range_m = 210.0;
    cfg.bias_az_rad = 11e-3;
    cfg.bias_el_rad = -21e-3;
    cfg.sigma_range_m = 5.0;
    cfg.sigma_az_rad = cfg.sigma_el_rad = 0.14e-3;
    cfg.seed = g->seed;
    cfg.rate_hz = 100.0;
    cfg.span_s = 900.0;
    assert_int_equal(sc_sim_run(&cfg, &st, &fr, &fm, g_nodes, 2048, all, cap, &n_out, passes, 8,
                                &n_pass), SC_OK);
    for (i = 1; i < n_pass; i++)
        if (passes[i].max_el_rad > passes[best].max_el_rad)
            best = i;
    m = passes[best].n < 60000 ? passes[best].n : 60000;
    lo = passes[best].first + (passes[best].n - m) / 2;
    span = 0.01 * (m - 1);
    tm = sc_time_add(all[lo].t, 0.5 * span);
    assert_true(sc_iframe_init(&fre, NULL, tm, 0, 0, 0, SC_IFRAME_ERFA, -0.5 * span - 10,
                               0.5 * span + 10) >= 0);
    sc_force_defaults(&fme);
    fme.frame = &fre;
    fme.kind = SC_GRAV_ZONAL;
    fme.zonal_nmax = 6;
    assert_int_equal(sc_force_init(&fme, -0.5 * span - 10, 0.5 * span + 10), SC_OK);
    sc_est_defaults(&ec);
    ec.force = &fme;
    assert_int_equal(sc_estimate(&ec, &st, &fre, all + lo, m, NULL, g_nodes, 2048, NULL, &full),
                     SC_OK);
    sc_npoint_defaults(&c);
    c.phase_s = 0.005;
    c.min_points = 50;
    c.sigma[0] = 5.0;
    c.sigma[1] = c.sigma[2] = 0.14e-3;
    assert_int_equal(sc_npoint_make(&c, all + lo, m, g_out, g_info, g_work, 70000, &nnp, &ns), SC_OK);
    ec.sigma_range_m = 5.0 / 10.0;
    ec.sigma_az_rad = ec.sigma_el_rad = 0.14e-3 / 10.0;
    assert_int_equal(sc_estimate(&ec, &st, &fre, g_out, nnp, NULL, g_nodes, 2048, NULL, &np),
                     SC_OK);
    printf("  RAAN %.2f (max el %.1f deg) seed %lu: %d samples -> %d points; np - full "
           "R0 %+.4f A0 %+.4f E0 %+.4f sigma; sigma np/full %.5f %.5f %.5f; truth - full "
           "%+.2f %+.2f %+.2f sigma\n", g->raan_deg, passes[best].max_el_rad / SC_DEG_RAD,
           g->seed, m, nnp, (np.bias[0] - full.bias[0]) / full.sigma[6],
           (np.bias[1] - full.bias[1]) / full.sigma[7],
           (np.bias[2] - full.bias[2]) / full.sigma[8], np.sigma[6] / full.sigma[6],
           np.sigma[7] / full.sigma[7], np.sigma[8] / full.sigma[8],
           (full.bias[0] - 210.0) / full.sigma[6], (full.bias[1] - 11e-3) / full.sigma[7],
           (full.bias[2] + 21e-3) / full.sigma[8]);
    for (k = 0; k < 3; k++) {
        double d = fabs(np.bias[k] - full.bias[k]) / full.sigma[6 + k];
        double r = fabs(np.sigma[6 + k] / full.sigma[6 + k] - 1.0);
        *worst_d = d > *worst_d ? d : *worst_d;
        *worst_s = r > *worst_s ? r : *worst_s;
    }
}

/*
 * The speed needs normal points; they must not change the answer:
 * |np - full| < 0.1 formal sigma per bias and the formal sigmas within
 * 5 % (both bounds from the brief: a fraction of the sigma that no
 * write-back decision can notice).  Independent answer: the full-data
 * solve of the same pass.
 */
static void
test_np_equals_full(void **state)
{
    static const geometry g[5] = {{356.0, 5}, {350.0, 6}, {346.09502, 7}, {344.0, 8},
                                  {346.09502, 9}};
    double wd = 0, ws = 0;
    int i;
    (void)state;
    for (i = 0; i < 5; i++)
        np_vs_full(&g[i], &wd, &ws);
    printf("  worst: |np - full| %.4f sigma, sigma ratio off by %.4f\n", wd, ws);
    assert_true(wd < 0.1);
    assert_true(ws < 0.05);
}

/*
 * Long bins at a low rate (5-s bins of a 2-Hz radar) through the keyhole:
 * an 86-degree pass's azimuth turns as pi/2 + atan(k t), k = 0.133 /s (the
 * line of sight's rate, 7.45 km/s over 802 km, over the 4-degree zenith
 * distance), the elevation a smooth peak.  Noise-free, 600 s.  Independent
 * answer: the functions at the points' tags.  A fit over the 13 bins of
 * 5 s (65 s, half_window_s = 0: how it was) is 6.9 mrad off at the
 * keyhole, 150 point sigmas (0.14 mrad / sqrt(10) = 44 urad); bounded to
 * 6 s each side (the default: one bin each side, 15 s) 0.136 mrad, 2.4 of
 * the point's sigmas then (57 urad, below): checked as at least 20 times
 * smaller and under 0.15 mrad (a regression bound on the measured value:
 * the bound does not remove the keyhole's error, it makes it of the order
 * of the noise; npoint.h note 2), the elevation's error under a tenth of
 * the point's sigma (4.4 urad).  Then the cost of the short window in
 * variance: white noise (sigma 1 m, configured) on a straight range,
 * 5-s bins at 2 Hz: the points' scatter is larger than sigma^2 / n (x 1.7),
 * and the sigmas they carry say so (scatter / their sigma 1 within 3
 * standard errors: the closed form of var_factor against a Monte Carlo).
 */
static double
keyhole_az(double t)
{
    return 0.5 * SC_PI + atan(0.133 * t);
}

static double
keyhole_el(double t)
{
    return 1.501 - 0.5 * (1.0 - cos(t / 95.0)) - 0.0003 * t * t / (1.0 + 0.003 * t * t);
}

static void
test_keyhole_long_bins(void **state)
{
    sc_npoint_config c;
    sc_npoint_stats st;
    double worst[2] = {0, 0}, worst_el = 0.0, sum2 = 0.0, var, msig = 0.0;
    int i, m, k, n = 1200, pass;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    (void)state;
    for (i = 0; i < n; i++) {
        double t = -300.0 + 0.5 * i;
        g_in[i].t = sc_time_add(g_t0, t);
        g_in[i].range_m = 1.0e6;
        g_in[i].az_rad = keyhole_az(t);
        g_in[i].el_rad = keyhole_el(t);
        g_in[i].flags = 0;
    }
    for (pass = 0; pass < 2; pass++) {
        sc_npoint_defaults(&c);
        c.bin_s = 5.0;
        c.phase_s = 0.25;
        if (pass == 1)
            c.half_window_s = 0.0;     /* 6 bins of 5 s each side */
        assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, 70000, &m, &st),
                         SC_OK);
        assert_int_equal(m, 120);
        for (i = 0; i < m; i++) {
            double t = sc_time_diff(g_out[i].t, g_t0);
            double ea = fabs(sc_wrap_pi(g_out[i].az_rad - keyhole_az(t)));
            double ee = fabs(g_out[i].el_rad - keyhole_el(t));
            worst[pass] = ea > worst[pass] ? ea : worst[pass];
            if (pass == 0)
                worst_el = ee > worst_el ? ee : worst_el;
        }
    }
    printf("  keyhole, 5-s bins at 2 Hz: largest azimuth error %.3g urad with the window "
           "bounded to 15 s, %.3g urad over 65 s; elevation %.3g urad\n", worst[0] * 1e6,
           worst[1] * 1e6, worst_el * 1e6);
    assert_true(worst[0] < 0.15e-3);
    assert_true(worst[1] > 20.0 * worst[0]);
    assert_true(worst_el < 4.4e-6);
    /* the variance of a point from a 15-s window */
    gsl_rng_set(r, 29);
    n = 60000;
    for (i = 0; i < n; i++) {
        double t = 0.5 * i;
        g_in[i].t = sc_time_add(g_t0, t);
        g_in[i].range_m = 1.0e6 + 7000.0 * t + gsl_ran_gaussian(r, 1.0);
        g_in[i].az_rad = 1.0 + 1e-3 * t;
        g_in[i].el_rad = 0.5;
        g_in[i].flags = 0;
    }
    gsl_rng_free(r);
    sc_npoint_defaults(&c);
    c.bin_s = 5.0;
    c.phase_s = 0.25;
    c.sigma[0] = 1.0;     /* the noise's: the points' sigmas are then the formula's alone */
    assert_int_equal(sc_npoint_make(&c, g_in, n, g_out, g_info, g_work, 70000, &m, &st), SC_OK);
    assert_int_equal(m, n / 10);
    for (k = 0, i = 2; i < m - 2; i++, k++) {      /* interior points (both sides) */
        double t = sc_time_diff(g_out[i].t, g_t0);
        double e = g_out[i].range_m - 1.0e6 - 7000.0 * t;
        sum2 += e * e;
        msig += g_info[i].sigma[0] * g_info[i].sigma[0];
    }
    var = sum2 / k;
    msig /= k;
    printf("  5-s bins at 2 Hz, window 15 s: point variance / (sigma^2 / n) %.4f, the points' "
           "sigma^2 / (sigma^2 / n) %.4f (%d points)\n", var * 10.0, msig * 10.0, k);
    /* the short window costs variance (the reason the bound is not
     * tighter), and the points' sigmas say so: the scatter over the
     * sigma they carry is 1 within 3 standard errors (sqrt(2 / k) of a
     * variance; the neighbours' correlation through shared samples
     * widens it a little, 0.01 allowed) */
    assert_true(var * 10.0 > 1.3);
    TU_CLOSE(var / msig, 1.0, 3.0 * sqrt(2.0 / k) + 0.01);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_polynomial_exact), cmocka_unit_test(test_plain_mean_curvature),
        cmocka_unit_test(test_white_noise),      cmocka_unit_test(test_azimuth_wrap),
        cmocka_unit_test(test_flags),            cmocka_unit_test(test_refused),
        cmocka_unit_test(test_np_equals_full),   cmocka_unit_test(test_keyhole_long_bins),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
