/*
 * test_prep.c - the preprocessing steps one by one on synthetic series
 * (lib/prep.c, lib/prep_stat.c).
 *
 * Independent answers: the sigma of the white noise added (seeded GSL);
 * the azimuth track before wrapping; the values before outliers were
 * added (positions known); an exact rotation of the mount for the tilt
 * terms; closed forms for the latency, the range scale and the cut-off.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/prep.h"
#include "selfcal/status.h"
#include "selfcal/time.h"

#define N 10000

static sc_obs g_obs[N], g_ref[N];
static double g_t[N], g_fit[N], g_scr[N];
static unsigned char g_mark[N];
static sc_refr_table g_table;

static sc_prep_work
work(void)
{
    sc_prep_work w;
    w.cap = N;
    w.t = g_t;
    w.fit = g_fit;
    w.scratch = g_scr;
    w.mark = g_mark;
    w.table = &g_table;
    return w;
}

/* a degree-5 polynomial in each channel (a pass-like range and angles over
 * 1000 s at 10 Hz) plus white noise of sigma[ch] */
static void
make_series(int n, const double sigma[3], unsigned long seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    sc_epoch t0 = {0, 0.0};
    int i;
    gsl_rng_set(r, seed);
    for (i = 0; i < n; i++) {
        double t = 0.1 * i, u = t / 1000.0;
        g_obs[i].t = sc_time_add(t0, t);
        g_obs[i].range_m = 2.5e6 - 4.0e6 * u + 6.0e6 * u * u - 3.0e6 * u * u * u
                           + 2.0e5 * u * u * u * u - 1.0e5 * u * u * u * u * u;
        g_obs[i].az_rad = 2.0 + 1.5 * u - 0.8 * u * u + 0.3 * u * u * u
                          - 0.2 * u * u * u * u + 0.1 * u * u * u * u * u;
        g_obs[i].el_rad = 0.1 + 2.0 * u - 2.0 * u * u + 0.1 * u * u * u
                          + 0.05 * u * u * u * u - 0.02 * u * u * u * u * u;
        g_obs[i].flags = 0;
        g_ref[i] = g_obs[i];
        g_obs[i].range_m += sigma[0] * gsl_ran_gaussian(r, 1.0);
        g_obs[i].az_rad += sigma[1] * gsl_ran_gaussian(r, 1.0);
        g_obs[i].el_rad += sigma[2] * gsl_ran_gaussian(r, 1.0);
    }
    gsl_rng_free(r);
}

static const double g_sig[3] = {5.0, 0.14e-3, 0.14e-3};

/*
 * Variate differences on 10,000 points of white noise of known sigma on a
 * degree-5 polynomial: within 5 % (the figure; the estimator's own
 * sd is 1.26 % (prep.h note 1), so 5 % is 4 sd).  The fit residuals and
 * the MAD estimate likewise (sd 1 % and 2 %).
 */
static void
test_noise_on_polynomial(void **s)
{
    sc_prep_noise_config c;
    sc_prep_noise_stats st;
    sc_prep_config d;
    sc_prep_work w = work();
    unsigned long seed;
    int ch;
    (void)s;
    sc_prep_defaults(&d);
    c = d.noise;
    for (seed = 1; seed <= 3; seed++) {
        make_series(N, g_sig, seed);
        assert_int_equal(sc_prep_times(g_obs, N, &w), SC_OK);
        memset(g_mark, 0, sizeof g_mark);
        assert_int_equal(sc_prep_noise(&c, g_obs, N, &w, &st), SC_OK);
        for (ch = 0; ch < 3; ch++) {
            printf("  seed %lu ch %d: VD %.5g, fit %.5g, MAD %.5g, want %.5g\n", seed, ch,
                   st.sigma_vd[ch], st.sigma_fit[ch], st.sigma_mad[ch], g_sig[ch]);
            tu_close_rel(st.sigma_vd[ch], g_sig[ch], 0.05, 0.0, "variate-difference sigma");
            tu_close_rel(st.sigma_fit[ch], g_sig[ch], 0.05, 0.0, "fit-residual sigma");
            tu_close_rel(st.sigma_mad[ch], g_sig[ch], 0.05, 0.0, "MAD sigma");
        }
        tu_close(st.step_s, 0.1, 1e-9, "nominal step");
    }
    /* k = 2 on the same data is biased by the polynomial: the reason for
     * k = 6 (prep.h note 1); here the range's D^2 of the signal is ~5e-3
     * m only, so k = 2 still works - the test shows k = 1 does not */
    c.diff_order = 1;
    assert_int_equal(sc_prep_noise(&c, g_obs, N, &w, &st), SC_OK);
    printf("  k = 1: range VD %.4g m (signal's first difference dominates)\n", st.sigma_vd[0]);
    assert_true(st.sigma_vd[0] > 10.0 * g_sig[0]);
}

/* with 1 % outliers at 20 sigma: the plain VD is inflated, the MAD is not,
 * and the VD without the points step 3 marks is back within 5 % */
static void
test_noise_robust_iteration(void **s)
{
    sc_prep_config d;
    sc_prep_noise_stats st1, st2;
    sc_prep_outlier_stats os;
    sc_prep_work w = work();
    int i, ch;
    (void)s;
    sc_prep_defaults(&d);
    make_series(N, g_sig, 4);
    for (i = 50; i < N; i += 100) {
        g_obs[i].range_m += (i % 200 ? 20.0 : -20.0) * g_sig[0];
        g_obs[i].el_rad += (i % 300 ? 20.0 : -20.0) * g_sig[2];
    }
    assert_int_equal(sc_prep_times(g_obs, N, &w), SC_OK);
    memset(g_mark, 0, sizeof g_mark);
    assert_int_equal(sc_prep_noise(&d.noise, g_obs, N, &w, &st1), SC_OK);
    assert_int_equal(sc_prep_outliers(&d.outlier, st1.sigma, g_obs, N, &w, 0, &os), SC_OK);
    assert_int_equal(sc_prep_noise(&d.noise, g_obs, N, &w, &st2), SC_OK);
    for (ch = 0; ch < 3; ch += 2) {
        printf("  ch %d: VD with outliers %.4g, MAD %.4g, VD after marks %.4g, want %.4g\n", ch,
               st1.sigma_vd[ch], st1.sigma_mad[ch], st2.sigma_vd[ch], g_sig[ch]);
        /* 1 % at 20 sigma adds 4 sigma^2: sqrt(5) = 2.2 */
        assert_true(st1.sigma_vd[ch] > 1.8 * g_sig[ch]);
        /* each outlier spoils k + 1 = 7 differences: 7 % of them, which
         * moves the median of |D| to the 0.5 / 0.93 quantile of the clean
         * ones, +8.9 % at most (if all 7 were huge): 10 % */
        tu_close_rel(st1.sigma_mad[ch], g_sig[ch], 0.10, 0.0, "MAD with outliers");
        tu_close_rel(st2.sigma_vd[ch], g_sig[ch], 0.05, 0.0, "VD after the marks");
    }
}

/*
 * Outliers: isolated ones replaced (value within 5 sigma of the truth, as
 * the fit's own error is 0.5 sigma at most), a burst of 5 cut (max_run 3),
 * every other value bit for bit untouched (POLY: the 5-sigma test on the
 * step-2 sigma has a false-alarm rate of 6e-7 per value, 0.007 expected
 * here).  HAMPEL's threshold comes from the MAD of 32 residuals (itself
 * uncertain by ~20 %), so it raises more false alarms: those values are
 * flagged REPLACED; at most 0.1 % of the values (measured 7 of 12,000).
 */
static void
outliers_case(sc_prep_outlier_method method)
{
    int n_false = 0;
    sc_prep_config d;
    sc_prep_noise_stats ns;
    sc_prep_outlier_stats os;
    sc_prep_work w = work();
    static sc_obs noisy[N];
    static unsigned char is_out[N];
    int i, n = 4000, n_iso = 0;
    sc_prep_defaults(&d);
    d.outlier.method = method;
    make_series(n, g_sig, 9);
    memcpy(noisy, g_obs, (size_t)n * sizeof *noisy);
    memset(is_out, 0, sizeof is_out);
    for (i = 37; i < n; i += 97) {
        g_obs[i].az_rad += (i % 2 ? 20.0 : -20.0) * g_sig[1];
        is_out[i] = 1;
        n_iso++;
    }
    for (i = 2000; i < 2005; i++) {
        g_obs[i].range_m += 20.0 * g_sig[0];
        is_out[i] = 2;
    }
    assert_int_equal(sc_prep_times(g_obs, n, &w), SC_OK);
    memset(g_mark, 0, sizeof g_mark);
    assert_int_equal(sc_prep_noise(&d.noise, g_obs, n, &w, &ns), SC_OK);
    assert_int_equal(sc_prep_outliers(&d.outlier, ns.sigma, g_obs, n, &w, 1, &os), SC_OK);
    printf("  %s: replaced %d/%d/%d, cut %d/%d/%d, runs cut %d, rounds %d\n",
           method == SC_PREP_OUTLIER_POLY ? "poly" : "hampel", os.n_replaced[0],
           os.n_replaced[1], os.n_replaced[2], os.n_cut[0], os.n_cut[1], os.n_cut[2],
           os.n_runs_cut, os.iterations);
    assert_int_equal(os.n_cut[0], 5);
    assert_int_equal(os.n_runs_cut, 1);
    assert_int_equal(os.n_cut[1] + os.n_cut[2], 0);
    for (i = 0; i < n; i++) {
        if (is_out[i] == 1) {
            assert_true(g_obs[i].flags & SC_OBS_REPLACED);
            tu_close(g_obs[i].az_rad, g_ref[i].az_rad, 5.0 * g_sig[1], "replaced azimuth");
            assert_true(g_obs[i].range_m == noisy[i].range_m);
            assert_true(g_obs[i].el_rad == noisy[i].el_rad);
        } else if (is_out[i] == 2) {
            assert_true((g_obs[i].flags & (SC_OBS_NO_RANGE | SC_OBS_EDITED))
                        == (SC_OBS_NO_RANGE | SC_OBS_EDITED));
        } else if (method == SC_PREP_OUTLIER_HAMPEL && g_obs[i].flags == SC_OBS_REPLACED) {
            n_false++;
        } else {
            assert_int_equal(g_obs[i].flags, 0);
            assert_true(g_obs[i].range_m == noisy[i].range_m);
            assert_true(g_obs[i].az_rad == noisy[i].az_rad);
            assert_true(g_obs[i].el_rad == noisy[i].el_rad);
        }
    }
    printf("  false alarms: %d\n", n_false);
    assert_true(n_false <= 3 * n / 1000);
    if (method == SC_PREP_OUTLIER_POLY)
        assert_int_equal(os.n_replaced[0] + os.n_replaced[1] + os.n_replaced[2], n_iso);
}

static void test_outliers_poly(void **s) { (void)s; outliers_case(SC_PREP_OUTLIER_POLY); }
static void test_outliers_hampel(void **s) { (void)s; outliers_case(SC_PREP_OUTLIER_HAMPEL); }

/*
 * Noise-free series (issue 12): the degree-5 polynomial without noise,
 * whose step-2 sigma is the rounding of doubles, and a series whose every
 * channel is exactly constant, whose variate differences are exactly 0.
 * Step 2's sigmas are finite and >= 0 (0 / 0 nowhere: the mean square
 * divides by the count of differences, 9,994 here); step 3, POLY and
 * HAMPEL, with the default floor and with a zero floor (the numerical
 * floor SC_PREP_SIGMA_MIN_* only: the polynomial's cubic misfit over 3.2 s
 * is ~(3.2 s / 1000 s)^4 of its size, far below 1 mm and 1 urad), marks
 * nothing and leaves every value bit for bit; the floor is reported
 * active and is the test's sigma.  Before the floor the constant series'
 * POLY test was refused (sigma 0) and the polynomial's cut most values.
 */
static void
test_outliers_noise_free(void **s)
{
    static const double zero[3] = {0.0, 0.0, 0.0};
    sc_prep_config d;
    sc_prep_noise_stats ns;
    sc_prep_outlier_stats os;
    sc_prep_work w = work();
    static sc_obs clean[N];
    int series, method, fl, i, ch;
    (void)s;
    for (series = 0; series < 2; series++) {
        make_series(N, zero, 1);
        if (series == 1)
            for (i = 0; i < N; i++) {
                g_obs[i].range_m = 1.5e6;
                g_obs[i].az_rad = 2.0;
                g_obs[i].el_rad = 0.5;
            }
        memcpy(clean, g_obs, sizeof clean);
        for (method = 0; method < 2; method++)
            for (fl = 0; fl < 2; fl++) {
                sc_prep_defaults(&d);
                d.outlier.method = method ? SC_PREP_OUTLIER_HAMPEL : SC_PREP_OUTLIER_POLY;
                if (fl)
                    memset(d.outlier.sigma_floor, 0, sizeof d.outlier.sigma_floor);
                assert_int_equal(sc_prep_times(g_obs, N, &w), SC_OK);
                memset(g_mark, 0, sizeof g_mark);
                assert_int_equal(sc_prep_noise(&d.noise, g_obs, N, &w, &ns), SC_OK);
                assert_int_equal(sc_prep_outliers(&d.outlier, ns.sigma, g_obs, N, &w, 1, &os),
                                 SC_OK);
                for (ch = 0; ch < 3; ch++) {
                    double want = fl ? (ch ? SC_PREP_SIGMA_MIN_ANGLE_RAD : SC_PREP_SIGMA_MIN_RANGE_M)
                                     : d.outlier.sigma_floor[ch];
                    printf("  %s, %s, floor %s, ch %d: sigma VD %.3g MAD %.3g; test sigma %.3g "
                           "(floor active %d); replaced %d cut %d\n",
                           series ? "constant" : "polynomial", method ? "hampel" : "poly",
                           fl ? "numerical" : "default", ch, ns.sigma_vd[ch], ns.sigma_mad[ch],
                           os.sigma_used[ch], os.floor_active[ch], os.n_replaced[ch],
                           os.n_cut[ch]);
                    assert_true(isfinite(ns.sigma_vd[ch]) && ns.sigma_vd[ch] >= 0.0);
                    assert_true(isfinite(ns.sigma_mad[ch]) && ns.sigma_mad[ch] >= 0.0);
                    assert_true(isfinite(ns.sigma_fit[ch]) && ns.sigma_fit[ch] >= 0.0);
                    if (series == 1)
                        assert_true(ns.sigma_vd[ch] == 0.0 && ns.sigma_mad[ch] == 0.0);
                    assert_int_equal(os.n_replaced[ch] + os.n_cut[ch], 0);
                    assert_true(os.sigma_floor[ch] == want);
                    if (method == 0) {
                        assert_int_equal(os.floor_active[ch], 1);
                        assert_true(os.sigma_used[ch] == want);
                    }
                }
                for (i = 0; i < N; i++) {
                    assert_int_equal(g_mark[i], 0);
                    assert_int_equal(g_obs[i].flags, 0);
                    assert_true(g_obs[i].range_m == clean[i].range_m
                                && g_obs[i].az_rad == clean[i].az_rad
                                && g_obs[i].el_rad == clean[i].el_rad);
                }
            }
    }
    /* a floor that is negative or not finite, a step-2 sigma that is NaN */
    sc_prep_defaults(&d);
    d.outlier.sigma_floor[1] = -1e-6;
    assert_int_equal(sc_prep_outliers(&d.outlier, zero, g_obs, N, &w, 0, &os), SC_EINVAL);
    d.outlier.sigma_floor[1] = INFINITY;
    assert_int_equal(sc_prep_outliers(&d.outlier, zero, g_obs, N, &w, 0, &os), SC_EINVAL);
    sc_prep_defaults(&d);
    {
        const double bad[3] = {1.0, NAN, 1e-4};
        assert_int_equal(sc_prep_outliers(&d.outlier, bad, g_obs, N, &w, 0, &os), SC_EINVAL);
    }
}

/* unwrap through three crossings of north, either way: a = 15 deg sin(2 pi
 * t / 100 s) from t = 10 s to 160 s crosses 0 at 50, 100 and 150 s */
static void
test_unwrap_three_crossings(void **s)
{
    sc_prep_unwrap_config c = {1, 85.0 * SC_DEG_RAD};
    sc_prep_unwrap_stats st;
    sc_epoch t0 = {0, 0.0};
    int i, n = 1501;
    (void)s;
    for (i = 0; i < n; i++) {
        double t = 10.0 + 0.1 * i;
        g_ref[i].az_rad = 15.0 * SC_DEG_RAD * sin(SC_2PI * t / 100.0);
        g_obs[i].t = sc_time_add(t0, t);
        g_obs[i].az_rad = sc_wrap_2pi(g_ref[i].az_rad);
        g_obs[i].el_rad = i == 700 ? 86.0 * SC_DEG_RAD : 0.5;
        g_obs[i].range_m = 1e6;
        g_obs[i].flags = 0;
    }
    assert_int_equal(sc_prep_unwrap(&c, g_obs, n, &st), SC_OK);
    assert_int_equal(st.n_crossings, 3);
    assert_int_equal(st.n_keyhole, 1);
    assert_true(g_obs[700].flags & SC_OBS_NO_ANGLES);
    for (i = 0; i < n; i++)
        /* the first value starts positive, so no turn is added: exact up
         * to the wrap's rounding (1e-15) */
        tu_close(g_obs[i].az_rad, g_ref[i].az_rad, 1e-14, "unwrapped azimuth");
    /* the other way round: starting just west of north */
    for (i = 0; i < n; i++)
        g_obs[i].az_rad = sc_wrap_2pi(-g_ref[i].az_rad);
    assert_int_equal(sc_prep_unwrap(&c, g_obs, n, &st), SC_OK);
    assert_int_equal(st.n_crossings, 3);
    for (i = 0; i < n; i++)
        tu_close(g_obs[i].az_rad, SC_2PI - g_ref[i].az_rad, 1e-13, "unwrapped azimuth (west)");
}

/* rotate v about the unit axis k by angle a (Rodrigues) */
static void
rotate(const double k[3], double a, const double v[3], double out[3])
{
    double c = cos(a), sn = sin(a), kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    double x[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                   k[0] * v[1] - k[1] * v[0]};
    int i;
    for (i = 0; i < 3; i++)
        out[i] = v[i] * c + x[i] * sn + k[i] * kv * (1.0 - c);
}

/*
 * The tilt terms against an exact rotation: the mount's axes are the
 * local (north, up, east) turned by the tilt i about the horizontal axis
 * k = up x h (h the unit vector toward At), which takes up into the tilted
 * azimuth axis; the mount sees v' = R(k, -i) v.  First order in i: the
 * difference is O(i^2 (1 + tan^2 E)); tolerance 3 i^2 (1 + tan^2 E).
 */
static void
test_tilt_terms_exact(void **s)
{
    sc_prep_pointing pm;
    double i_t = 1e-3, at = 30.0 * SC_DEG_RAD, k[3] = {sin(at), 0.0, -cos(at)};
    double a, e;
    (void)s;
    memset(&pm, 0, sizeof pm);
    pm.tilt_rad = i_t;
    pm.tilt_az_rad = at;
    for (a = 0.1; a < SC_2PI; a += 0.7)
        for (e = 0.1; e < 1.1; e += 0.3) {
            double v[3], vm[3], r, am, em, da, de, tol = 3.0 * i_t * i_t * (1.0 + tan(e) * tan(e));
            sc_rae_to_nue(1.0, a, e, v);
            rotate(k, -i_t, v, vm);
            assert_int_equal(sc_nue_to_rae(vm, &r, &am, &em), SC_OK);
            sc_prep_pointing_terms(&pm, am, em, &da, &de);
            tu_close(sc_wrap_pi(am - a), da, tol, "tilt dA");
            tu_close(em - e, de, tol, "tilt dE");
        }
}

/* step 4: the corrections invert the model exactly (range scale, offset);
 * step 5: tags move by -latency; step 7: the cut-off on el - E0 */
static void
test_syst_time_cutoff(void **s)
{
    sc_prep_syst_config sc;
    sc_prep_syst_stats ss;
    sc_prep_time_config tc = {1, 2e-3, SC_TAG_RECEIVE};
    sc_prep_time_stats ts;
    sc_prep_cutoff_config cc = {1, 5.0 * SC_DEG_RAD, 0.0, -0.02};
    sc_prep_cutoff_stats cs;
    sc_prep_work w = work();
    sc_epoch t0 = {100, 0.25};
    int i, n = 10;
    (void)s;
    memset(&sc, 0, sizeof sc);
    sc.enable = 1;
    sc.max_el_rad = 89.0 * SC_DEG_RAD;
    sc.model.range_scale = 1e-5;
    sc.model.range_offset_m = 3.0;
    sc.model.collimation_rad = 1e-3;
    for (i = 0; i < n; i++) {
        g_obs[i].t = sc_time_add(t0, i);
        g_obs[i].range_m = 1e6 * (1.0 + 1e-5) + 3.0;
        g_obs[i].az_rad = 1.0;
        g_obs[i].el_rad = (1.0 + 1.0 * i) * SC_DEG_RAD;
        g_obs[i].flags = 0;
    }
    g_obs[9].el_rad = 89.5 * SC_DEG_RAD;
    assert_int_equal(sc_prep_systematic(&sc, g_obs, n, &ss), SC_OK);
    tu_close(g_obs[3].range_m, 1e6, 1e-8, "range after scale and offset");
    tu_close(g_obs[3].az_rad, 1.0 - 1e-3 / cos(4.0 * SC_DEG_RAD), 1e-15, "collimation");
    assert_int_equal(ss.n_flagged, 1);
    assert_int_equal(sc_prep_timetag(&tc, g_obs, n, &w, &ts), SC_OK);
    tu_close(sc_time_diff(g_obs[0].t, t0), -2e-3, 1e-12, "latency");
    /* el - E0 < 5 deg: el < 5 deg - 0.02 rad = 3.854 deg: points 0..2 */
    assert_int_equal(sc_prep_cutoff(&cc, g_obs, n, &cs), SC_OK);
    assert_int_equal(cs.n_cut, 3);
    assert_true(g_obs[2].flags & SC_OBS_EDITED);
    assert_false(g_obs[3].flags & SC_OBS_EDITED);
    tc.latency_s = NAN;
    assert_int_equal(sc_prep_timetag(&tc, g_obs, n, &w, &ts), SC_EINVAL);
}

/* bad input: NULL, NaN, bad configurations */
static void
test_bad_input(void **s)
{
    sc_prep_config d;
    sc_prep_stats st;
    sc_prep_work w = work();
    (void)s;
    sc_prep_defaults(&d);
    make_series(100, g_sig, 1);
    assert_int_equal(sc_prep_run(NULL, g_obs, 100, &w, &st), SC_EINVAL);
    assert_int_equal(sc_prep_run(&d, g_obs, 0, &w, &st), SC_EINVAL);
    w.cap = 50;
    assert_int_equal(sc_prep_run(&d, g_obs, 100, &w, &st), SC_EFULL);
    w.cap = N;
    d.noise.diff_order = 0;
    assert_int_equal(sc_prep_run(&d, g_obs, 100, &w, &st), SC_EINVAL);
    sc_prep_defaults(&d);
    d.outlier.window = 2;
    assert_int_equal(sc_prep_run(&d, g_obs, 100, &w, &st), SC_EINVAL);
    sc_prep_defaults(&d);
    g_obs[5].az_rad = NAN;
    assert_int_equal(sc_prep_run(&d, g_obs, 100, &w, &st), SC_EINVAL);
}

/*
 * The refraction step with a meteorology series (sc_prep_refr_config.met):
 * a series of one record equal to atmos gives the constant-atmosphere
 * result bit for bit; a series that changes at t_mid gives, before t_mid,
 * the first atmosphere's result and after it the second's, bit for bit
 * (each point refracted with the record in force at its tag); both models
 * (ray table, P.834 + Saastamoinen).  An observation beyond the age limit
 * is SC_EDOMAIN with nothing changed; a series out of time order or with
 * a value out of range is SC_EINVAL.
 */
#define NM 40
static void
test_refraction_met_series(void **s)
{
    static sc_obs o0[NM], a[NM], b[NM], x[NM];
    sc_prep_config c;
    sc_prep_refr_stats st;
    sc_prep_work w = work();
    sc_prep_met met[2];
    sc_epoch t0;
    int i, m;
    (void)s;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    for (i = 0; i < NM; i++) {
        memset(&o0[i], 0, sizeof o0[i]);
        o0[i].t = sc_time_add(t0, 20.0 * i);
        o0[i].range_m = 1.5e6 - 2e4 * i;
        o0[i].az_rad = 0.01 * i;
        o0[i].el_rad = (5.0 + 1.5 * i) * SC_DEG_RAD;
    }
    for (m = 0; m < 2; m++) {
        sc_prep_defaults(&c);
        c.refr.model = m ? SC_PREP_REFR_FORMULA : SC_PREP_REFR_RAY;
        c.refr.atmos.pressure_hpa = 1013.25;
        c.refr.atmos.temperature_k = 288.15;
        c.refr.atmos.rh_percent = 60.0;
        memcpy(a, o0, sizeof a);
        assert_int_equal(sc_prep_refraction(&c.refr, a, NM, &w, &st), SC_OK);
        /* one record = atmos */
        met[0].t = t0;
        met[0].pressure_hpa = 1013.25;
        met[0].temperature_k = 288.15;
        met[0].rh_percent = 60.0;
        met[1] = met[0];
        met[1].t = sc_time_add(t0, 400.0);
        met[1].pressure_hpa = 960.0;
        met[1].temperature_k = 303.15;
        met[1].rh_percent = 90.0;
        c.refr.met = met;
        c.refr.n_met = 1;
        memcpy(x, o0, sizeof x);
        assert_int_equal(sc_prep_refraction(&c.refr, x, NM, &w, &st), SC_OK);
        assert_int_equal(st.n_met_used, 1);
        for (i = 0; i < NM; i++)
            assert_true(x[i].el_rad == a[i].el_rad && x[i].range_m == a[i].range_m);
        /* the second atmosphere alone */
        c.refr.met = NULL;
        c.refr.atmos.pressure_hpa = 960.0;
        c.refr.atmos.temperature_k = 303.15;
        c.refr.atmos.rh_percent = 90.0;
        memcpy(b, o0, sizeof b);
        assert_int_equal(sc_prep_refraction(&c.refr, b, NM, &w, &st), SC_OK);
        /* the series: a before 400 s, b from it */
        c.refr.met = met;
        c.refr.n_met = 2;
        memcpy(x, o0, sizeof x);
        assert_int_equal(sc_prep_refraction(&c.refr, x, NM, &w, &st), SC_OK);
        assert_int_equal(st.n_met_used, 2);
        for (i = 0; i < NM; i++) {
            const sc_obs *want = 20.0 * i < 400.0 ? &a[i] : &b[i];
            assert_true(x[i].el_rad == want->el_rad && x[i].range_m == want->range_m);
        }
        /* the two differ: the test is not vacuous (the wet 30 C, 90 % air
         * delays 5 deg by metres more, and bends it by ~0.3 mrad more in the
         * ray model; P.834's bending depends on the height alone) */
        if (!(fabs(a[0].range_m - b[0].range_m) > 0.1) ||
            (m == 0 && !(fabs(a[0].el_rad - b[0].el_rad) > 1e-5)))
            fail_msg("model %d: the two atmospheres give the same corrections", m);
        /* too old: 780 s from its record with a 300 s limit */
        c.refr.met_max_age_s = 300.0;
        memcpy(x, o0, sizeof x);
        assert_int_equal(sc_prep_refraction(&c.refr, x, NM, &w, &st), SC_EDOMAIN);
        for (i = 0; i < NM; i++)
            assert_true(x[i].el_rad == o0[i].el_rad);
        c.refr.met_max_age_s = SC_PREP_MET_MAX_AGE_S;
        /* out of order; a humidity of 120 % */
        met[1].t = t0;
        assert_int_equal(sc_prep_refraction(&c.refr, x, NM, &w, &st), SC_EINVAL);
        met[1].t = sc_time_add(t0, 400.0);
        met[1].rh_percent = 120.0;
        assert_int_equal(sc_prep_refraction(&c.refr, x, NM, &w, &st), SC_EINVAL);
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_noise_on_polynomial),
        cmocka_unit_test(test_noise_robust_iteration),
        cmocka_unit_test(test_outliers_poly),
        cmocka_unit_test(test_outliers_hampel),
        cmocka_unit_test(test_outliers_noise_free),
        cmocka_unit_test(test_unwrap_three_crossings),
        cmocka_unit_test(test_tilt_terms_exact),
        cmocka_unit_test(test_syst_time_cutoff),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_refraction_met_series),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
