/*
 * test_report.c - the calibration report (support/report.c): the
 * residuals it recomputes and the files it writes.
 *
 * Independent answers:
 *  - a noise-free two-body pass made here from the analytic Kepler
 *    solution and the frame/station transforms (no sc_propagate, no
 *    sc_obs_predict): the "before" residuals are recomputed the same
 *    hand-made way at the initial orbit, and the "after" residuals must
 *    vanish (the fit is exact);
 *  - the demo pass with the full model: the "after" residuals of the
 *    points the estimator kept reproduce the rms, mean and edit counts
 *    the estimator accumulated itself during its last evaluation;
 *  - the page and the JSON hold the numbers of the result they were given
 *    (formatted here from the result).
 *
 * "test_report --write-demo DIR" writes the demo pass's report to DIR and
 * exits (the driver for tests/sh_report_chromium.sh and
 * tools/report-screenshot.sh).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"
#include "models.h"
#include "obsfile.h"
#include "report.h"
#include "selfcal/selfcal.h"

/* ------------------------------------------------------------------------ */
/* the demo pass, solved as selfcal-replay solves it (its defaults) */

typedef struct {
    obsfile_data d;
    sc_station st;
    sc_iframe fr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_est_config ec;
    sc_est_result res;
    unsigned char *edit;
    int status;
} solved;

static solved demo;

static int
solve_demo(const char *csv)
{
    obsfile_error e;
    sc_traj_node *nodes;
    double span, half, lat, lon, h;
    sc_epoch t0;
    int n_nodes;
    obsfile_data_init(&demo.d);
    if (obsfile_read(csv, NULL, &demo.d, &e) < 0) {
        fprintf(stderr, "%s\n", e.msg);
        return -1;
    }
    if (obsfile_meta_number(&demo.d.meta, "station", "lat_deg", &lat) < 0 ||
        obsfile_meta_number(&demo.d.meta, "station", "lon_deg", &lon) < 0 ||
        obsfile_meta_number(&demo.d.meta, "station", "h_m", &h) < 0)
        return -1;
    sc_station_init(&demo.st, lat * SC_DEG_RAD, lon * SC_DEG_RAD, h, 0.0, 0.0);
    span = sc_time_diff(demo.d.obs[demo.d.n - 1].t, demo.d.obs[0].t);
    t0 = sc_time_add(demo.d.obs[0].t, 0.5 * span);
    half = 0.5 * span + 60.0;
    if (sc_iframe_init(&demo.fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -half, half) < 0 ||
        models_force_setup(MODELS_FIELD20, 1, &demo.fr, &demo.field, &demo.fm, -half, half) < 0)
        return -1;
    sc_est_defaults(&demo.ec);
    demo.ec.force = &demo.fm;
    demo.ec.prop.gm_m3_s2 = models_gm(MODELS_FIELD20);
    n_nodes = (int)(2.0 * half / 5.0) + 64;
    nodes = malloc((size_t)n_nodes * sizeof *nodes);
    demo.edit = malloc(demo.d.n);
    demo.status = sc_estimate(&demo.ec, &demo.st, &demo.fr, demo.d.obs, (int)demo.d.n, NULL,
                              nodes, n_nodes, demo.edit, &demo.res);
    free(nodes);
    return demo.status;
}

static void
demo_input(report_input *in, const char *src)
{
    memset(in, 0, sizeof *in);
    in->tool = "test_report (selfcal " SELFCAL_VERSION_STRING ")";
    in->source = src;
    in->station_llh[0] = demo.st.lat_rad / SC_DEG_RAD;
    in->station_llh[1] = demo.st.lon_rad / SC_DEG_RAD;
    in->station_llh[2] = demo.st.h_m;
    in->st = &demo.st;
    in->fr = &demo.fr;
    in->ec = &demo.ec;
    in->obs = demo.d.obs;
    in->n = (int)demo.d.n;
    in->res = &demo.res;
    in->status = demo.status;
    in->edit = demo.edit;
    in->model_text = "EIGEN-6S 20x20, Sun and Moon, RKF7(8), two-way light time, tag at "
                     "reception, IAU 2006/2000A";
}

static int
group_setup(void **state)
{
    (void)state;
    return solve_demo("../data/demo/demo-pass.csv") == SC_OK ? 0 : -1;
}

static int
group_teardown(void **state)
{
    (void)state;
    obsfile_free(&demo.d);
    free(demo.edit);
    return 0;
}

/* ------------------------------------------------------------------------ */

/* (R, A, E) of the two-body state x0 (instant frame fr) at t (s from T0),
 * without light time, by hand: Kepler, M(t), station frame */
static void
rae_by_hand(const sc_iframe *fr, const sc_station *st, const double x0[6], double t,
            double rae[3])
{
    double x[6], m[3][3], r[3], nue[3];
    int i;
    assert_int_equal(sc_kepler_propagate(SC_WGS84_GM_M3_S2, x0, t, x, NULL), SC_OK);
    assert_int_equal(sc_iframe_to_itrs(fr, t, m, NULL), SC_OK);
    for (i = 0; i < 3; i++)
        r[i] = m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2];
    sc_station_ecef_to_nue(st, r, nue);
    assert_int_equal(sc_nue_to_rae(nue, &rae[0], &rae[1], &rae[2]), SC_OK);
}

static void
test_residuals_two_body(void **state)
{
    /* the demo's true state at 2026-03-01T04:00:00 UTC (its '# orbit_state') */
    static const double xt[6] = {-3920247.6354062837, 5613042.866159903, 2149428.3158655213,
                                 2164.072794314499, -1190.810357497549, 7032.922028309007};
    static const double bias[3] = {210.0, 11e-3, -21e-3};
    sc_iframe fg, fe;
    sc_station st;
    sc_obs obs[800];
    sc_est_config ec;
    sc_est_result res;
    sc_traj_node nodes[8];
    report_resid *rr;
    double x_init[6], worst_b[3] = {0, 0, 0}, worst_a[3] = {0, 0, 0};
    sc_epoch tg;
    int n = 0, j, i, k;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &tg), SC_OK);
    sc_station_init(&st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    assert_int_equal(sc_iframe_init(&fg, NULL, tg, 0, 0, 0, SC_IFRAME_ERFA, -100, 900), SC_OK);
    for (k = 20; k <= 740 && n < 800; k++) {
        double z[3];
        rae_by_hand(&fg, &st, xt, k, z);
        if (z[2] < 5.0 * SC_DEG_RAD)
            continue;
        obs[n].t = sc_time_add(tg, k);
        obs[n].range_m = z[0] + bias[0];
        obs[n].az_rad = sc_wrap_2pi(z[1] + bias[1]);
        obs[n].el_rad = z[2] + bias[2];
        obs[n].flags = 0;
        n++;
    }
    assert_true(n > 500);
    /* the estimator's frame at mid-pass: two-body motion is the same in
     * any instant inertial frame */
    assert_int_equal(sc_iframe_init(&fe, NULL, obs[n / 2].t, 0, 0, 0, SC_IFRAME_ERFA, -500, 500),
                     SC_OK);
    sc_est_defaults(&ec);
    ec.prop.method = SC_PROP_TWO_BODY;
    ec.prop.gm_m3_s2 = SC_WGS84_GM_M3_S2;
    ec.obs.light_time = 0;
    ec.edit_k = 0.0;
    assert_int_equal(sc_estimate(&ec, &st, &fe, obs, n, NULL, nodes, 8, NULL, &res), SC_OK);
    rr = malloc((size_t)n * sizeof *rr);
    assert_int_equal(report_residuals(&ec, &st, &fe, obs, n, &res, NULL, rr), SC_OK);
    assert_int_equal(sc_est_initial_orbit(&st, &fe, obs, n, x_init), SC_OK);
    for (j = 0; j < n; j++) {
        double h[3], want[3];
        rae_by_hand(&fe, &st, x_init, rr[j].t_s, h);
        want[0] = obs[j].range_m - h[0];
        want[1] = sc_wrap_pi(obs[j].az_rad - h[1]);
        want[2] = obs[j].el_rad - h[2];
        for (i = 0; i < 3; i++) {
            worst_b[i] = fmax(worst_b[i], fabs(rr[j].before[i] - want[i]));
            worst_a[i] = fmax(worst_a[i], fabs(rr[j].after[i]));
        }
    }
    fprintf(stderr, "before vs by hand: %.2e m %.2e rad %.2e rad; |after| max %.2e m %.2e rad "
            "%.2e rad\n", worst_b[0], worst_b[1], worst_b[2], worst_a[0], worst_a[1], worst_a[2]);
    /* before: the same Kepler solution and the same frame table
     * (sc_iframe_to_itrs) on two routes through the geometry
     * (sc_obs_predict vs the hand-made chain): they differ by rounding of
     * 3e6 m vectors, ~1e-9 m, and of the angles, ~1e-15 rad (measured
     * 5.4e-9 m, 6.9e-15 rad); bounds 1e-7 m and 1e-13 rad (a 1 us tag
     * error alone would be 7 mm) */
    tu_close(worst_b[0], 0.0, 1e-7, "before range vs by hand (m)");
    tu_close(worst_b[1], 0.0, 1e-13, "before azimuth vs by hand (rad)");
    tu_close(worst_b[2], 0.0, 1e-13, "before elevation vs by hand (rad)");
    /* after: the data are exact, so is the fit; what is left is the
     * estimator's last step, ~1e-8 of the formal sigmas of a 5 m /
     * 0.14 mrad weighting (estimate.h, conv_tol): 5e-8 m, 1.4e-12 rad,
     * plus rounding (measured 3.7e-9 m, 8.9e-15 rad); bounds 1e-7 m,
     * 3e-12 rad */
    tu_close(worst_a[0], 0.0, 1e-7, "after range (m)");
    tu_close(worst_a[1], 0.0, 3e-12, "after azimuth (rad)");
    tu_close(worst_a[2], 0.0, 3e-12, "after elevation (rad)");
    /* before is not trivially zero: the biases are in it */
    assert_true(fabs(rr[n / 2].before[0]) > 1.0);
    free(rr);
}

/* demo pass, full model: the recomputed "after" residuals of the kept
 * points give the estimator's own rms, mean and edit counts */
static void
test_residuals_match_estimator(void **state)
{
    int n = (int)demo.d.n, j, i, used[3] = {0, 0, 0}, edited[3] = {0, 0, 0};
    double s1[3] = {0, 0, 0}, s2[3] = {0, 0, 0};
    report_resid *rr = malloc((size_t)n * sizeof *rr);
    (void)state;
    assert_int_equal(report_residuals(&demo.ec, &demo.st, &demo.fr, demo.d.obs, n, &demo.res,
                                      demo.edit, rr), SC_OK);
    for (j = 0; j < n; j++)
        for (i = 0; i < 3; i++) {
            if (rr[j].edit & (1u << i)) {
                edited[i]++;
                continue;
            }
            used[i]++;
            s1[i] += rr[j].after[i];
            s2[i] += rr[j].after[i] * rr[j].after[i];
        }
    for (i = 0; i < 3; i++) {
        double rms = sqrt(s2[i] / used[i]), mean = s1[i] / used[i];
        assert_int_equal(used[i], demo.res.n_used[i]);
        assert_int_equal(edited[i], demo.res.n_edited[i]);
        /* the same model at the same parameters, integrated without the STM
         * (the RKF step control looks at the state only, so the steps are
         * the same): agreement to rounding, ~1e-13 relative; bound 1e-9 */
        tu_close_rel(rms, demo.res.rms[i], 1e-9, 0.0, "rms of the after residuals");
        tu_close(mean, demo.res.mean[i], 1e-9 * demo.res.rms[i], "mean of the after residuals");
    }
    free(rr);
}

/* ------------------------------------------------------------------------ */
/* the files */

static char *
temp_dir(void)
{
    char *d = strdup("/tmp/test_report.XXXXXX");
    assert_non_null(mkdtemp(d));
    return d;
}

static char *
read_in(const char *dir, const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return tu_read_file(path);
}

static void
must_hold(const char *text, const char *piece, const char *file)
{
    if (!strstr(text, piece)) {
        fprintf(stderr, "%s does not hold '%s'\n", file, piece);
        fail();
    }
}

static void
remove_dir(char *dir)
{
    char path[512];
    snprintf(path, sizeof path, "%s/report.json", dir);
    remove(path);
    snprintf(path, sizeof path, "%s/report.html", dir);
    remove(path);
    rmdir(dir);
    free(dir);
}

static void
test_files(void **state)
{
    static const char *const ids[] = {
        "id=\"plot-res-range-before\"", "id=\"plot-res-range-after\"",
        "id=\"plot-res-azimuth-before\"", "id=\"plot-res-azimuth-after\"",
        "id=\"plot-res-elevation-before\"", "id=\"plot-res-elevation-after\"",
        "id=\"plot-sky\"", "id=\"plot-bias-R0\"", "id=\"plot-bias-A0\"", "id=\"plot-bias-E0\"",
        "id=\"plot-correlation\"", "id=\"plot-history-R0\"", "id=\"plot-history-A0\"",
        "id=\"plot-history-E0\"", "id=\"warnings\""};
    report_history_entry hist[3];
    report_input in;
    char *dir = temp_dir(), *html, *json, msg[512], want[128], warn[4][REPORT_WARN_LEN];
    const sc_est_result *e = &demo.res;
    int k, nw;
    size_t i;
    (void)state;
    demo_input(&in, "demo-pass.csv <&>");
    /* a history of three passes (the numbers are only drawn, not checked
     * for meaning here: fusion is tested in test_fusion) */
    for (k = 0; k < 3; k++) {
        memset(&hist[k], 0, sizeof hist[k]);
        snprintf(hist[k].label, sizeof hist[k].label, "pass %d", k + 1);
        hist[k].np = 3;
        for (i = 0; i < 3; i++) {
            hist[k].bias[i] = e->bias[i] * (1.0 + 0.01 * k);
            hist[k].sigma[i] = e->sigma[6 + i];
            hist[k].fused_bias[i] = e->bias[i];
            hist[k].fused_sigma[i] = e->sigma[6 + i] / sqrt(k + 1.0);
        }
    }
    in.history = hist;
    in.n_history = 3;
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    json = read_in(dir, "report.json");
    for (i = 0; i < sizeof ids / sizeof ids[0]; i++)
        must_hold(html, ids[i], "report.html");
    /* the numbers of the result, formatted as the page promises */
    snprintf(want, sizeof want, "%+.4f m", e->bias[0]);
    must_hold(html, want, "report.html");
    snprintf(want, sizeof want, "%+.6f mrad", e->bias[1] * 1e3);
    must_hold(html, want, "report.html");
    snprintf(want, sizeof want, "%+.6f mrad", e->bias[2] * 1e3);
    must_hold(html, want, "report.html");
    snprintf(want, sizeof want, "%.4f m", e->sigma[6]);
    must_hold(html, want, "report.html");
    nw = report_warning_texts(e, warn, 4);
    assert_true(nw >= 1); /* one arc: A0 and R0 correlated with the orbit */
    must_hold(html, warn[0], "report.html");
    must_hold(html, "demo-pass.csv &lt;&amp;&gt;", "report.html"); /* escaped */
    /* self-contained: nothing loaded from anywhere (the only URL is the
     * SVG namespace name, which is not fetched) */
    assert_null(strstr(html, "src="));
    assert_null(strstr(html, "href="));
    assert_null(strstr(html, "url("));
    assert_null(strstr(html, "<link"));
    assert_null(strstr(html, "@import"));
    /* report.json */
    must_hold(json, "\"schema\": \"selfcal-report/2\"", "report.json");
    must_hold(json, "\"kind\": \"report\"", "report.json");
    snprintf(want, sizeof want, "\"range_m\": %.17g", e->bias[0]);
    must_hold(json, want, "report.json");
    must_hold(json, "\"residuals\"", "report.json");
    must_hold(json, "\"sky_track\"", "report.json");
    must_hold(json, "\"history\"", "report.json");
    must_hold(json, warn[0], "report.json");
    assert_null(strstr(json, "nan"));
    assert_null(strstr(json, "inf"));
    free(html);
    free(json);
    remove_dir(dir);
}

/* report.json's series bounded (issue 14): at most REPORT_SERIES_MAX
 * points, the edited ones and every series' extremes kept */
static void
test_series_pick(void **state)
{
    const int n = 100000;
    report_resid *rr = calloc((size_t)n, sizeof *rr);
    int *idx = malloc((size_t)n * sizeof *idx), j, s, m, k, lo[6], hi[6];
    (void)state;
    assert_non_null(rr);
    assert_non_null(idx);
    for (j = 0; j < n; j++) {
        rr[j].t_s = 0.01 * j;
        for (s = 0; s < 3; s++) {
            rr[j].before[s] = sin(1e-3 * j + s) + 1e-3 * sin(7.7 * j);
            rr[j].after[s] = 1e-3 * sin(3.1 * j + s);
        }
        if (j % 2000 == 1234)
            rr[j].edit = 1; /* 50 edited */
        if (j % 10 == 3)
            rr[j].after[1] = NAN; /* a missing channel */
    }
    rr[77777].after[2] = 42.0;   /* one spike */
    rr[55555].before[0] = -42.0; /* and one the other way */
    for (s = 0; s < 6; s++) {
        lo[s] = hi[s] = -1;
        for (j = 0; j < n; j++) {
            double v = s < 3 ? rr[j].before[s] : rr[j].after[s - 3];
            if (!isfinite(v))
                continue;
            if (lo[s] < 0 || v < (s < 3 ? rr[lo[s]].before[s] : rr[lo[s]].after[s - 3]))
                lo[s] = j;
            if (hi[s] < 0 || v > (s < 3 ? rr[hi[s]].before[s] : rr[hi[s]].after[s - 3]))
                hi[s] = j;
        }
    }
    m = report_series_pick(rr, n, REPORT_SERIES_MAX, idx);
    printf("  %d points: %d kept (max %d)\n", n, m, REPORT_SERIES_MAX);
    assert_true(m > REPORT_SERIES_MAX / 2 && m <= REPORT_SERIES_MAX);
    assert_int_equal(idx[0], 0);
    assert_int_equal(idx[m - 1], n - 1);
    for (k = 1; k < m; k++)
        assert_true(idx[k] > idx[k - 1]);
    for (j = 0; j < n; j++) {
        int found = 0, want = rr[j].edit != 0 || j == 77777 || j == 55555;
        for (s = 0; s < 6; s++)
            want |= j == lo[s] || j == hi[s];
        if (!want)
            continue;
        for (k = 0; k < m && !found; k++)
            found = idx[k] == j;
        if (!found)
            fprintf(stderr, "observation %d (edited or an extreme) not kept\n", j);
        assert_true(found);
    }
    /* very many edited: thinned to a quarter of the budget, still bounded */
    for (j = 0; j < n; j++)
        rr[j].edit = j % 3 == 0 ? 4 : 0;
    m = report_series_pick(rr, n, REPORT_SERIES_MAX, idx);
    assert_true(m <= REPORT_SERIES_MAX);
    for (j = 0, k = 0; j < m; j++)
        k += rr[idx[j]].edit != 0;
    assert_true(k >= REPORT_SERIES_MAX / 4 - 1);
    /* no residuals (a failed estimate: the sky track only) */
    m = report_series_pick(NULL, n, REPORT_SERIES_MAX, idx);
    assert_true(m > REPORT_SERIES_MAX - 10 && m <= REPORT_SERIES_MAX);
    /* short series whole */
    assert_int_equal(report_series_pick(rr, 4000, REPORT_SERIES_MAX, idx), 4000);
    free(rr);
    free(idx);
}

/* the demo's 7,526 points: decimated by default, whole with full_series */
static void
test_decimated_json(void **state)
{
    report_input in;
    char *dir = temp_dir(), *json[2], want[64];
    size_t len[2];
    int k;
    (void)state;
    for (k = 0; k < 2; k++) {
        char msg[512];
        demo_input(&in, "demo-pass.csv");
        in.full_series = k;
        assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
        json[k] = read_in(dir, "report.json");
        len[k] = strlen(json[k]);
        snprintf(want, sizeof want, "\"points_total\": %d", in.n);
        must_hold(json[k], want, "report.json");
        must_hold(json[k], k ? "\"decimated\": false" : "\"decimated\": true", "report.json");
        assert_null(strstr(json[k], k ? "\"decimated\": true" : "\"decimated\": false"));
    }
    printf("  demo report.json: %zu bytes decimated, %zu in full (%d points, %.0f bytes a "
           "point)\n", len[0], len[1], in.n, (double)len[1] / in.n);
    assert_true(len[0] < len[1]);
    /* the estimate's part is the same: only the series differ */
    assert_int_equal(strncmp(json[0], json[1], (size_t)(strstr(json[1], "\"residuals\"") - json[1])),
                     0);
    free(json[0]);
    free(json[1]);
    remove_dir(dir);
}

/* a failed estimate still gives a report that says why, without the
 * plots that need a solution */
static void
test_failed_estimate(void **state)
{
    report_input in;
    sc_est_result bad;
    char *dir = temp_dir(), *html, msg[512];
    (void)state;
    memset(&bad, 0, sizeof bad);
    bad.np = 9;
    bad.n_obs = (int)demo.d.n;
    bad.why = "too few usable observations";
    demo_input(&in, "short.csv");
    in.res = &bad;
    in.status = SC_ENODATA;
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    must_hold(html, "too few usable observations", "report.html");
    must_hold(html, "id=\"plot-sky\"", "report.html");
    assert_null(strstr(html, "plot-res-range-after"));
    assert_null(strstr(html, "plot-correlation"));
    free(html);
    remove_dir(dir);
}

/*
 * Planted temporary names (issue 14, item 7's rule for every writer): a
 * symlink at the name the writer would take first, pointing at a file of
 * someone else's, is neither followed nor removed; the report is written
 * under the next name and renamed into place; no temporary is left.
 * Before, report_write opened ".report.json.tmp" with fopen "w": it wrote
 * through the symlink and removed the name on error.
 */
static void
test_planted_tmp(void **state)
{
    report_input in;
    sc_est_result bad;
    char *dir = temp_dir(), msg[512], victim[512], link[512], *v;
    const char *names[2] = {"report.json", "report.html"};
    FILE *f;
    int k;
    (void)state;
    snprintf(victim, sizeof victim, "%s/victim", dir);
    assert_non_null(f = fopen(victim, "w"));
    fputs("not yours\n", f);
    fclose(f);
    for (k = 0; k < 2; k++) {
        snprintf(link, sizeof link, "%s/.%s.%ld-0.tmp", dir, names[k], (long)getpid());
        assert_int_equal(symlink(victim, link), 0);
        snprintf(link, sizeof link, "%s/.%s.tmp", dir, names[k]);   /* the old fixed name */
        assert_int_equal(symlink(victim, link), 0);
    }
    memset(&bad, 0, sizeof bad);
    bad.np = 9;
    bad.n_obs = (int)demo.d.n;
    bad.why = "too few usable observations";
    demo_input(&in, "planted.csv");
    in.res = &bad;
    in.status = SC_ENODATA;
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    v = read_in(dir, "victim");
    assert_string_equal(v, "not yours\n");
    free(v);
    for (k = 0; k < 2; k++) {
        char path[600];
        snprintf(link, sizeof link, "%s/.%s.%ld-0.tmp", dir, names[k], (long)getpid());
        assert_int_equal(access(link, F_OK), 0);          /* still there, untouched */
        assert_int_equal(unlink(link), 0);
        snprintf(path, sizeof path, "%s/.%s.%ld-1.tmp", dir, names[k], (long)getpid());
        assert_int_not_equal(access(path, F_OK), 0);      /* renamed away */
        snprintf(link, sizeof link, "%s/.%s.tmp", dir, names[k]);
        assert_int_equal(unlink(link), 0);
    }
    v = read_in(dir, "report.json");
    must_hold(v, "too few usable observations", "report.json");
    free(v);
    unlink(victim);
    remove_dir(dir);
}

/* an unwritable directory: an error naming it, no crash */
static void
test_unwritable(void **state)
{
    report_input in;
    char msg[512];
    (void)state;
    demo_input(&in, "x");
    assert_int_equal(report_write("/proc/no/such/dir", &in, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "/proc/no/such/dir"));
}

int
main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_residuals_two_body),
        cmocka_unit_test(test_residuals_match_estimator),
        cmocka_unit_test(test_files),
        cmocka_unit_test(test_failed_estimate),
        cmocka_unit_test(test_series_pick),
        cmocka_unit_test(test_decimated_json),
        cmocka_unit_test(test_unwritable),
        cmocka_unit_test(test_planted_tmp),
    };
    sc_gsl_quiet();
    if (argc == 4 && !strcmp(argv[1], "--write-demo")) {
        /* driver: test_report --write-demo CSV DIR */
        report_input in;
        char msg[512];
        int st = solve_demo(argv[2]);
        if (st < 0 && st != SC_ENOCONV) {
            fprintf(stderr, "test_report: %s: estimate failed: %s\n", argv[2], sc_strerror(st));
            return 1;
        }
        demo_input(&in, argv[2]);
        if (report_write(argv[3], &in, msg, sizeof msg) < 0) {
            fprintf(stderr, "test_report: %s\n", msg);
            return 1;
        }
        printf("%s/report.html\n", argv[3]);
        return 0;
    }
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
