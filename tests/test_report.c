/*
 * test_report.c - the calibration report (support/report.c): the
 * residuals it recomputes and the files it writes.
 *
 * Independent answers:
 *  - a noise-free two-body pass made here from the analytic Kepler
 *    solution and the frame/station transforms (no sc_propagate, no
 *    sc_obs_predict): the "before" residuals are recomputed the same
 *    hand-made way at the solution's orbit without biases and equal the
 *    biases put in, and the "after" residuals must vanish (the fit is
 *    exact); with a time-tag bias, "before" is R0 - range rate x dT;
 *  - the demo pass with the full model: the "after" residuals of the
 *    points the estimator kept reproduce the rms, mean and edit counts
 *    the estimator accumulated itself during its last evaluation;
 *  - the page and the JSON hold the numbers of the result they were given
 *    (formatted here from the result): the histograms' counts against a
 *    count made here from the residuals, the UTC ticks of a known epoch
 *    (and across a leap second), one marker per observation in every
 *    scatter panel, edited points (gross errors put into the demo pass)
 *    counted and drawn hollow, the truth from the file's header.
 *
 * "test_report --write-demo CSV DIR [--outliers]" writes the demo pass's
 * report to DIR and exits (the driver for tests/sh_report_chromium.sh and
 * tools/report-screenshot.sh); --outliers puts test_edited_points' gross
 * errors into the pass first, to see edited points drawn.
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

static const char *const comp_names[3] = {"range", "azimuth", "elevation"};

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
    /* the simulator's true biases, as selfcal-replay passes them */
    in->have_truth = report_truth_from_meta(&demo.d.meta, in->truth_bias) == 0;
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

/* the demo's true state at 2026-03-01T04:00:00 UTC (its '# orbit_state') */
static const double demo_xt[6] = {-3920247.6354062837, 5613042.866159903, 2149428.3158655213,
                                  2164.072794314499, -1190.810357497549, 7032.922028309007};

/* a noise-free two-body pass of demo_xt at 1 Hz above 5 deg, by hand,
 * with biases bias[3] and the tags recorded dt_s late; *fe the
 * estimator's frame (mid-pass), ec two-body without light time or
 * editing.  Returns the count (obs of 800). */
static int
two_body_pass(const double bias[3], double dt_s, sc_station *st, sc_iframe *fe, sc_obs *obs,
              sc_est_config *ec)
{
    sc_iframe fg;
    sc_epoch tg;
    int n = 0, k;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &tg), SC_OK);
    sc_station_init(st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    assert_int_equal(sc_iframe_init(&fg, NULL, tg, 0, 0, 0, SC_IFRAME_ERFA, -100, 900), SC_OK);
    for (k = 20; k <= 740 && n < 800; k++) {
        double z[3];
        rae_by_hand(&fg, st, demo_xt, k, z);
        if (z[2] < 5.0 * SC_DEG_RAD)
            continue;
        obs[n].t = sc_time_add(tg, k + dt_s);
        obs[n].range_m = z[0] + bias[0];
        obs[n].az_rad = sc_wrap_2pi(z[1] + bias[1]);
        obs[n].el_rad = z[2] + bias[2];
        obs[n].flags = 0;
        n++;
    }
    assert_true(n > 500);
    /* the estimator's frame at mid-pass: two-body motion is the same in
     * any instant inertial frame */
    assert_int_equal(sc_iframe_init(fe, NULL, obs[n / 2].t, 0, 0, 0, SC_IFRAME_ERFA, -500, 500),
                     SC_OK);
    sc_est_defaults(ec);
    ec->prop.method = SC_PROP_TWO_BODY;
    ec->prop.gm_m3_s2 = SC_WGS84_GM_M3_S2;
    ec->obs.light_time = 0;
    ec->edit_k = 0.0;
    return n;
}

static void
test_residuals_two_body(void **state)
{
    static const double bias[3] = {210.0, 11e-3, -21e-3};
    sc_iframe fe;
    sc_station st;
    sc_obs obs[800];
    sc_est_config ec;
    sc_est_result res;
    sc_traj_node nodes[8];
    report_resid *rr;
    double worst_b[3] = {0, 0, 0}, worst_a[3] = {0, 0, 0}, worst_t[3] = {0, 0, 0};
    int n, j, i;
    (void)state;
    n = two_body_pass(bias, 0.0, &st, &fe, obs, &ec);
    assert_int_equal(sc_estimate(&ec, &st, &fe, obs, n, NULL, nodes, 8, NULL, &res), SC_OK);
    rr = malloc((size_t)n * sizeof *rr);
    assert_int_equal(report_residuals(&ec, &st, &fe, obs, n, &res, NULL, rr), SC_OK);
    for (j = 0; j < n; j++) {
        double h[3], want[3];
        rae_by_hand(&fe, &st, res.x0, rr[j].t_s, h);
        want[0] = obs[j].range_m - h[0];
        want[1] = sc_wrap_pi(obs[j].az_rad - h[1]);
        want[2] = obs[j].el_rad - h[2];
        for (i = 0; i < 3; i++) {
            worst_b[i] = fmax(worst_b[i], fabs(rr[j].before[i] - want[i]));
            worst_a[i] = fmax(worst_a[i], fabs(rr[j].after[i]));
            worst_t[i] = fmax(worst_t[i], fabs(rr[j].before[i] - bias[i]));
        }
    }
    fprintf(stderr, "before vs by hand: %.2e m %.2e rad %.2e rad; |after| max %.2e m %.2e rad "
            "%.2e rad; |before - true bias| max %.2e m %.2e rad %.2e rad\n", worst_b[0],
            worst_b[1], worst_b[2], worst_a[0], worst_a[1], worst_a[2], worst_t[0], worst_t[1],
            worst_t[2]);
    /* before: observed - modelled at the solution's orbit, no biases; the
     * same Kepler solution and the same frame table (sc_iframe_to_itrs) on
     * two routes through the geometry (sc_obs_predict vs the hand-made
     * chain): they differ by rounding of 3e6 m vectors, ~1e-9 m, and of the
     * angles, ~1e-15 rad; bounds 1e-7 m and 1e-13 rad (a 1 us tag error
     * alone would be 7 mm) */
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
    /* so "before" is the bias signature: the true biases put into the
     * data, flat over the pass (the fit found them; the same bounds as
     * "after", the estimate being as exact as the orbit) */
    tu_close(worst_t[0], 0.0, 1e-7, "before range - R0 (m)");
    tu_close(worst_t[1], 0.0, 3e-12, "before azimuth - A0 (rad)");
    tu_close(worst_t[2], 0.0, 3e-12, "before elevation - E0 (rad)");
    free(rr);
}

/* with a time-tag bias, at the true parameters (a result made here, no
 * estimate: one noise-free pass does not separate dT from the orbit's
 * along-track position, the normal matrix is singular): "before" is
 * observed - modelled at the tag as recorded, without biases, by hand; it
 * holds R0 - (range rate) dT, the tag bias's signature; "after" vanishes */
static void
test_residuals_two_body_dt(void **state)
{
    static const double bias[3] = {210.0, 11e-3, -21e-3};
    const double dt = 2e-3;
    sc_iframe fe, fg;
    sc_station st;
    sc_obs obs[800];
    sc_est_config ec;
    sc_est_result res;
    report_resid *rr;
    sc_epoch tg;
    double worst_b = 0, worst_a[3] = {0, 0, 0}, worst_sig = 0, span = 0;
    int n, j, i;
    (void)state;
    n = two_body_pass(bias, dt, &st, &fe, obs, &ec);
    /* the pass's own frame (T0 04:00:00), where demo_xt is the state */
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &tg), SC_OK);
    assert_int_equal(sc_iframe_init(&fg, NULL, tg, 0, 0, 0, SC_IFRAME_ERFA, -100, 900), SC_OK);
    memset(&res, 0, sizeof res);
    res.np = 10;
    memcpy(res.x0, demo_xt, sizeof res.x0);
    memcpy(res.bias, bias, sizeof bias);
    res.bias[3] = dt;
    rr = malloc((size_t)n * sizeof *rr);
    assert_int_equal(report_residuals(&ec, &st, &fg, obs, n, &res, NULL, rr), SC_OK);
    for (j = 0; j < n; j++) {
        double h[3], hp[3], hm[3], rate;
        rae_by_hand(&fg, &st, demo_xt, rr[j].t_s, h);
        worst_b = fmax(worst_b, fabs(rr[j].before[0] - (obs[j].range_m - h[0])));
        for (i = 0; i < 3; i++)
            worst_a[i] = fmax(worst_a[i], fabs(rr[j].after[i]));
        /* the signature R0 - rate dT, the rate by a central difference
         * over 1 s (its error, the third derivative / 24, < 1e-3 m/s) */
        rae_by_hand(&fg, &st, demo_xt, rr[j].t_s + 0.5, hp);
        rae_by_hand(&fg, &st, demo_xt, rr[j].t_s - 0.5, hm);
        rate = hp[0] - hm[0];
        worst_sig = fmax(worst_sig, fabs(rr[j].before[0] - (bias[0] - rate * dt)));
        span = fmax(span, fabs(rate * dt));
    }
    fprintf(stderr, "dT %.0e s: before range vs by hand %.2e m; |after| %.2e m %.2e rad %.2e "
            "rad; before - (R0 - rate dT) %.2e m of a signature up to %.2f m\n", dt, worst_b,
            worst_a[0], worst_a[1], worst_a[2], worst_sig, span);
    /* by hand at the recorded tag: rounding, as without dT (1e-7 m) */
    tu_close(worst_b, 0.0, 1e-7, "before range vs by hand at the tag (m)");
    /* the true parameters: after = rounding (bounds as before) */
    tu_close(worst_a[0], 0.0, 1e-7, "after range (m)");
    tu_close(worst_a[1], 0.0, 3e-12, "after azimuth (rad)");
    tu_close(worst_a[2], 0.0, 3e-12, "after elevation (rad)");
    /* the signature to first order in dT: the second-order term
     * (range acceleration) dT^2 / 2 is < 120 m/s^2 x 4e-6 s^2 / 2 =
     * 2.4e-4 m, the rate's error x dT < 2e-6 m; bound 1e-3 m, of a
     * signature of up to ~13 m (range rate ~6.5 km/s x 2 ms) */
    assert_true(span > 5.0);
    tu_close(worst_sig, 0.0, 1e-3, "before range - (R0 - rate dT) (m)");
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

/* ------------------------------------------------------------------------ */
/* the page's panels, read back from the HTML and the JSON */

/* the text of <svg id="ID" ...> to its </svg> (malloc'd; fails if absent) */
static char *
svg_of(const char *html, const char *id)
{
    char key[96];
    const char *a, *b;
    char *s;
    snprintf(key, sizeof key, "<svg id=\"%s\"", id);
    a = strstr(html, key);
    if (!a) {
        fprintf(stderr, "report.html has no %s\n", key);
        fail();
    }
    b = strstr(a, "</svg>");
    assert_non_null(b);
    s = malloc((size_t)(b - a) + 1);
    memcpy(s, a, (size_t)(b - a));
    s[b - a] = '\0';
    return s;
}

/* the markers of the path of class cls in svg: one 'M' each */
static int
path_moves(const char *svg, const char *cls)
{
    char key[64];
    const char *p;
    int m = 0;
    snprintf(key, sizeof key, "<path class=\"%s\" d=\"", cls);
    p = strstr(svg, key);
    assert_non_null(p);
    for (p += strlen(key); *p && *p != '"'; p++)
        m += *p == 'M';
    return m;
}

static int
count_of(const char *text, const char *piece)
{
    int m = 0;
    for (; (text = strstr(text, piece)) != NULL; text += strlen(piece))
        m++;
    return m;
}

/* the integers of the JSON array "key": [...] first found after from */
static int
json_ints(const char *from, const char *key, int *v, int max)
{
    char k[64];
    const char *p;
    char *end;
    int m = 0;
    snprintf(k, sizeof k, "\"%s\": [", key);
    p = strstr(from, k);
    assert_non_null(p);
    for (p += strlen(k); m < max; p = end) {
        while (*p == ' ' || *p == '\n' || *p == ',')
            p++;
        if (*p == ']')
            break;
        v[m++] = (int)strtol(p, &end, 10);
        assert_true(end > p);
    }
    return m;
}

/* the integer "key": N first found after from */
static int
json_int(const char *from, const char *key)
{
    char k[64];
    const char *p;
    snprintf(k, sizeof k, "\"%s\": ", key);
    p = strstr(from, k);
    assert_non_null(p);
    return (int)strtol(p + strlen(k), NULL, 10);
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
        "id=\"plot-history-E0\"", "id=\"warnings\"", "id=\"plot-resel-range\"",
        "id=\"plot-resel-azimuth\"", "id=\"plot-resel-elevation\"", "id=\"plot-resaz-range\"",
        "id=\"plot-resaz-azimuth\"", "id=\"plot-resaz-elevation\"", "id=\"plot-hist-range\"",
        "id=\"plot-hist-azimuth\"", "id=\"plot-hist-elevation\""};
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
    /* every plot's title is an HTML caption, which wraps (an SVG title was
     * clipped at the plot's edge: "... elevati"), one per plot */
    assert_null(strstr(html, "class=\"title\""));
    assert_int_equal(count_of(html, "<figcaption>"), count_of(html, "class=\"plot"));
    assert_int_equal(count_of(html, "class=\"plot"), 23);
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

/* the histogram: report_histogram, report.json's normalised_residuals and
 * the page's bars against a count made here, bin by bin, from the "after"
 * residuals; the kept and edited counts against the estimator's own */
static void
test_histogram(void **state)
{
    int n = (int)demo.d.n, j, i, b;
    report_resid *rr = malloc((size_t)n * sizeof *rr);
    report_hist h;
    report_input in;
    char *dir = temp_dir(), *json, *html, msg[512], want[160];
    const char *blk;
    (void)state;
    assert_int_equal(report_residuals(&demo.ec, &demo.st, &demo.fr, demo.d.obs, n, &demo.res,
                                      demo.edit, rr), SC_OK);
    assert_int_equal(report_histogram(rr, n, demo.res.weight_sigma, &h), SC_OK);
    demo_input(&in, "demo-pass.csv");
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    json = read_in(dir, "report.json");
    html = read_in(dir, "report.html");
    blk = strstr(json, "\"normalised_residuals\"");
    assert_non_null(blk);
    for (i = 0; i < 3; i++) {
        int cnt[REPORT_HIST_BINS] = {0}, got[REPORT_HIST_BINS + 1], kept = 0, ed = 0, big = 0;
        int out = 0, sum = 0;
        char *svg, id[48];
        for (j = 0; j < n; j++) {
            double z = rr[j].after[i] / demo.res.weight_sigma[i];
            if (rr[j].edit & (1u << i)) {
                ed++;
                continue;
            }
            kept++;
            big += fabs(z) > 3.0;
            for (b = 0; b < REPORT_HIST_BINS; b++)
                if (z >= -5.0 + 0.25 * b && z < -5.0 + 0.25 * (b + 1))
                    break;
            if (b < REPORT_HIST_BINS)
                cnt[b]++;
            else
                out++;
        }
        assert_int_equal(kept, demo.res.n_used[i]);
        assert_int_equal(ed, demo.res.n_edited[i]);
        assert_int_equal(h.kept[i], kept);
        assert_int_equal(h.edited[i], ed);
        assert_int_equal(h.beyond3[i], big);
        assert_int_equal(h.below[i] + h.above[i], out);
        assert_int_equal(json_ints(strstr(blk, "\"counts\""), comp_names[i], got,
                                   REPORT_HIST_BINS + 1), REPORT_HIST_BINS);
        for (b = 0; b < REPORT_HIST_BINS; b++) {
            assert_int_equal(h.count[i][b], cnt[b]);
            assert_int_equal(got[b], cnt[b]);
            sum += cnt[b];
        }
        assert_int_equal(sum + out, kept);
        printf("  %s: %d kept, |z| > 3: %d, edited %d, beyond +-5: %d\n", comp_names[i], kept,
               big, ed, out);
        /* the page: 40 bars, each titled with its count; the caption's counts */
        snprintf(id, sizeof id, "plot-hist-%s", comp_names[i]);
        svg = svg_of(html, id);
        assert_int_equal(count_of(svg, "class=\"bar\""), REPORT_HIST_BINS);
        for (b = 0; b < REPORT_HIST_BINS; b++) {
            snprintf(want, sizeof want, "<title>[%g, %g): %d</title>", -5.0 + 0.25 * b,
                     -5.0 + 0.25 * (b + 1), cnt[b]);
            must_hold(svg, want, id);
        }
        free(svg);
        snprintf(want, sizeof want, "%d kept, |z| &gt; 3: %d (N(0,1): %.1f) &#183; %d edited", kept,
                 big, kept * 0.0026997960632601866, ed);
        must_hold(html, want, "report.html");
    }
    assert_int_equal(json_int(strstr(blk, "\"n_beyond_3\""), "range"), h.beyond3[0]);
    assert_int_equal(json_int(strstr(blk, "\"n_kept\""), "elevation"), h.kept[2]);
    /* a sigma not > 0 is refused */
    {
        double bad[3] = {5.0, 0.0, 1e-4};
        assert_int_equal(report_histogram(rr, n, bad, &h), SC_EINVAL);
    }
    free(json);
    free(html);
    free(rr);
    remove_dir(dir);
}

/* UTC ticks: the demo's T0 (04:06:32.750), and across the leap second at
 * the end of 2016, where the tick before midnight is 31 s before it */
static void
test_utc_ticks(void **state)
{
    static const char *const demo_lab[4] = {"04:03:00", "04:06:00", "04:09:00", "04:12:00"};
    static const double demo_t[4] = {-212.75, -32.75, 147.25, 327.25};
    static const char *const leap_lab[5] = {"23:59:00", "23:59:30", "00:00:00", "00:00:30",
                                            "00:01:00"};
    static const double leap_t[5] = {-61, -31, 0, 30, 60};
    report_tick tk[16];
    report_input in;
    sc_epoch t0;
    char date[48], *dir = temp_dir(), *html, *svg, msg[512];
    int m, k;
    (void)state;
    /* 752.5 s in at most 6 intervals: 120 s gives 6.3, so 180 s */
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:06:32.750Z", &t0), SC_OK);
    m = report_utc_ticks(NULL, t0, -376.25, 376.25, 6, tk, 16, date, sizeof date);
    assert_int_equal(m, 4);
    assert_string_equal(date, "2026-03-01");
    for (k = 0; k < m; k++) {
        assert_string_equal(tk[k].label, demo_lab[k]);
        tu_close(tk[k].t_s, demo_t[k], 1e-9, "tick, s from T0");
    }
    /* 2016-12-31T23:59:60 (ERFA's table): 140 s in 30 s steps */
    assert_int_equal(sc_time_from_iso(NULL, "2017-01-01T00:00:00Z", &t0), SC_OK);
    m = report_utc_ticks(NULL, t0, -70.0, 70.0, 6, tk, 16, date, sizeof date);
    assert_int_equal(m, 5);
    assert_string_equal(date, "2016-12-31 to 2017-01-01");
    for (k = 0; k < m; k++) {
        assert_string_equal(tk[k].label, leap_lab[k]);
        tu_close(tk[k].t_s, leap_t[k], 1e-9, "tick across the leap second, s from T0");
    }
    /* the bound is kept, a backward span refused */
    assert_int_equal(report_utc_ticks(NULL, t0, -70.0, 70.0, 6, tk, 2, date, sizeof date), 2);
    assert_int_equal(report_utc_ticks(NULL, t0, 70.0, -70.0, 6, tk, 16, NULL, 0), -1);
    /* the page's time axes: the demo's T0 is its frame's; each tick label
     * at its place (px of the tick on the area's 466 px from x = 64) */
    demo_input(&in, "demo-pass.csv");
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    svg = svg_of(html, "plot-res-range-after");
    must_hold(svg, "UTC on 2026-03-01", "plot-res-range-after");
    {
        double x0 = sc_time_diff(demo.d.obs[0].t, demo.fr.t0);
        double x1 = sc_time_diff(demo.d.obs[demo.d.n - 1].t, demo.fr.t0);
        m = report_utc_ticks(NULL, demo.fr.t0, x0, x1, 6, tk, 16, date, sizeof date);
        assert_true(m >= 3);
        for (k = 0; k < m; k++) {
            char want[96];
            snprintf(want, sizeof want, "x=\"%.1f\" y=\"184.0\" class=\"xt\">%s</text>",
                     64.0 + (tk[k].t_s - x0) / (x1 - x0) * 466.0, tk[k].label);
            must_hold(svg, want, "plot-res-range-after");
        }
    }
    free(svg);
    free(html);
    remove_dir(dir);
}

/* one marker per point: every scatter panel of the demo pass draws each
 * observation with that channel once, as a dot when kept, as a hollow
 * circle when edited (ed: edit flags, NULL the demo's); the sky track each
 * observation with angles */
static void
check_markers(const char *html, const sc_obs *obs, int n, const unsigned char *ed)
{
    static const char *const kinds[4] = {"res-%s-before", "res-%s-after", "resel-%s",
                                         "resaz-%s"};
    int i, k, j;
    for (i = 0; i < 3; i++) {
        int kept = 0, edited = 0;
        for (j = 0; j < n; j++) {
            unsigned miss = obs[j].flags & (i ? SC_OBS_NO_ANGLES : SC_OBS_NO_RANGE);
            if (miss || (i == 0 && (obs[j].flags & SC_OBS_NO_ANGLES)))
                continue;
            if (ed[j] & (1u << i))
                edited++;
            else
                kept++;
        }
        for (k = 0; k < 4; k++) {
            char id[48], fmt[48], *svg;
            snprintf(fmt, sizeof fmt, "plot-%s", kinds[k]);
            snprintf(id, sizeof id, fmt, comp_names[i]);
            svg = svg_of(html, id);
            if (path_moves(svg, "pts") != kept || path_moves(svg, "edit") != edited) {
                fprintf(stderr, "%s: %d dots, %d hollow; want %d, %d\n", id,
                        path_moves(svg, "pts"), path_moves(svg, "edit"), kept, edited);
                fail();
            }
            free(svg);
        }
    }
    {
        char *svg = svg_of(html, "plot-sky");
        int kept = 0, edited = 0;
        for (j = 0; j < n; j++)
            if (!(obs[j].flags & SC_OBS_NO_ANGLES)) {
                kept += ed[j] == 0;
                edited += ed[j] != 0;
            }
        assert_int_equal(path_moves(svg, "pts"), kept);
        assert_int_equal(path_moves(svg, "edit"), edited);
        free(svg);
    }
}

static void
test_panel_markers(void **state)
{
    report_input in;
    char *dir = temp_dir(), *html, msg[512];
    (void)state;
    demo_input(&in, "demo-pass.csv");
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    check_markers(html, demo.d.obs, (int)demo.d.n, demo.edit);
    free(html);
    remove_dir(dir);
}

/* gross errors put into a copy of the demo pass: range +120 m (24 sigma)
 * at every 1500th observation from 700, elevation +2.5 mrad (18 sigma)
 * from 1100, azimuth +3 mrad (21 sigma) at every 2500th from 1800 */
static void
inject_outliers(sc_obs *obs, int n, int put[3])
{
    int j;
    put[0] = put[1] = put[2] = 0;
    for (j = 0; j < n; j++) {
        if (j % 1500 == 700) {
            obs[j].range_m += 120.0;
            put[0]++;
        }
        if (j % 2500 == 1800) {
            obs[j].az_rad = sc_wrap_2pi(obs[j].az_rad + 3e-3);
            put[1]++;
        }
        if (j % 1500 == 1100) {
            obs[j].el_rad += 2.5e-3;
            put[2]++;
        }
    }
}

/* the demo pass with outliers, solved as the demo is (into *res, edit) */
static sc_obs *
solve_with_outliers(sc_est_result *res, unsigned char *edit, int put[3], int *status)
{
    int n = (int)demo.d.n, n_nodes = (int)(2.0 * (0.5 * 752.5 + 60.0) / 5.0) + 64;
    sc_obs *obs = malloc((size_t)n * sizeof *obs);
    sc_traj_node *nodes = malloc((size_t)n_nodes * sizeof *nodes);
    memcpy(obs, demo.d.obs, (size_t)n * sizeof *obs);
    inject_outliers(obs, n, put);
    *status = sc_estimate(&demo.ec, &demo.st, &demo.fr, obs, n, NULL, nodes, n_nodes, edit, res);
    free(nodes);
    return obs;
}

/* edited points: counted, drawn hollow in every panel (once each), left
 * out of the histograms and counted beside them */
static void
test_edited_points(void **state)
{
    int n = (int)demo.d.n, put[3], st, i;
    sc_est_result res;
    unsigned char *edit = malloc((size_t)n);
    sc_obs *obs = solve_with_outliers(&res, edit, put, &st);
    report_input in;
    char *dir = temp_dir(), *html, *json, msg[512], want[96];
    const char *blk;
    (void)state;
    assert_true(st >= 0);
    printf("  injected %d/%d/%d, edited %d/%d/%d (R/A/E)\n", put[0], put[1], put[2],
           res.n_edited[0], res.n_edited[1], res.n_edited[2]);
    for (i = 0; i < 3; i++)
        assert_true(res.n_edited[i] >= put[i]);
    demo_input(&in, "demo-pass.csv with outliers");
    in.obs = obs;
    in.res = &res;
    in.status = st;
    in.edit = edit;
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    json = read_in(dir, "report.json");
    check_markers(html, obs, n, edit);
    blk = strstr(json, "\"normalised_residuals\"");
    assert_non_null(blk);
    for (i = 0; i < 3; i++) {
        assert_int_equal(json_int(strstr(blk, "\"n_edited\""), comp_names[i]), res.n_edited[i]);
        assert_int_equal(json_int(strstr(blk, "\"n_kept\""), comp_names[i]), res.n_used[i]);
        snprintf(want, sizeof want, "&#183; %d edited (hollow circles)", res.n_edited[i]);
        must_hold(html, want, "report.html");
    }
    free(html);
    free(json);
    free(obs);
    free(edit);
    remove_dir(dir);
}

/* the truth: read from the simulator's header, shown beside the estimate
 * and in report.json; absent without it */
static void
test_truth(void **state)
{
    obsfile_meta m;
    report_input in;
    double b[4] = {7, 7, 7, 7};
    char *dir = temp_dir(), *html, *json, msg[512], want[128];
    const char *blk;
    int k;
    (void)state;
    assert_int_equal(report_truth_from_meta(&demo.d.meta, b), 0);
    tu_close(b[0], 210.0, 0.0, "R0 truth (m)");
    tu_close(b[1], 11e-3, 1e-18, "A0 truth (rad)");
    tu_close(b[2], -21e-3, 1e-18, "E0 truth (rad)");
    tu_close(b[3], 0.0, 0.0, "dT truth (s)");
    obsfile_meta_init(&m);
    b[0] = 7;
    assert_int_equal(report_truth_from_meta(&m, b), -1);
    assert_int_equal(obsfile_meta_add(&m, "bias", "range_m=1 az_mrad=2"), 0);
    assert_int_equal(report_truth_from_meta(&m, b), -1);   /* el_mrad missing */
    assert_int_equal(report_truth_from_meta(NULL, b), -1);
    tu_close(b[0], 7.0, 0.0, "untouched");
    demo_input(&in, "demo-pass.csv");
    assert_true(in.have_truth);
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    json = read_in(dir, "report.json");
    must_hold(html, "id=\"truth-R0\">+210.0000 m", "report.html");
    must_hold(html, "id=\"truth-A0\">+11.000000 mrad", "report.html");
    must_hold(html, "id=\"truth-E0\">-21.000000 mrad", "report.html");
    for (k = 0; k < 3; k++) {
        char *svg, id[32];
        snprintf(id, sizeof id, "plot-bias-%s", k == 0 ? "R0" : k == 1 ? "A0" : "E0");
        svg = svg_of(html, id);
        must_hold(svg, "class=\"truth\"", id);
        free(svg);
    }
    blk = strstr(json, "\"truth\": {");
    assert_non_null(blk);
    must_hold(blk, "\"range_m\": 210", "report.json truth");
    snprintf(want, sizeof want, "\"range_m\": %.17g", demo.res.bias[0] - 210.0);
    must_hold(strstr(blk, "\"error\""), want, "report.json truth.error");
    snprintf(want, sizeof want, "\"range\": %.17g",
             (demo.res.bias[0] - 210.0) / demo.res.sigma[6]);
    must_hold(strstr(blk, "\"error_over_sigma\""), want, "report.json truth.error_over_sigma");
    free(html);
    free(json);
    in.have_truth = 0;
    assert_int_equal(report_write(dir, &in, msg, sizeof msg), 0);
    html = read_in(dir, "report.html");
    json = read_in(dir, "report.json");
    assert_null(strstr(json, "\"truth\""));
    assert_null(strstr(html, "truth-R0"));
    assert_null(strstr(html, "class=\"truth\""));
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
    assert_null(strstr(html, "plot-resel-range"));
    assert_null(strstr(html, "plot-hist-range"));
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
        cmocka_unit_test(test_residuals_two_body_dt),
        cmocka_unit_test(test_residuals_match_estimator),
        cmocka_unit_test(test_files),
        cmocka_unit_test(test_histogram),
        cmocka_unit_test(test_utc_ticks),
        cmocka_unit_test(test_panel_markers),
        cmocka_unit_test(test_edited_points),
        cmocka_unit_test(test_truth),
        cmocka_unit_test(test_failed_estimate),
        cmocka_unit_test(test_series_pick),
        cmocka_unit_test(test_decimated_json),
        cmocka_unit_test(test_unwritable),
        cmocka_unit_test(test_planted_tmp),
    };
    sc_gsl_quiet();
    if ((argc == 4 || (argc == 5 && !strcmp(argv[4], "--outliers"))) &&
        !strcmp(argv[1], "--write-demo")) {
        /* driver: test_report --write-demo CSV DIR [--outliers] */
        report_input in;
        sc_est_result res;
        sc_obs *obs = NULL;
        unsigned char *edit = NULL;
        char msg[512];
        int st = solve_demo(argv[2]), put[3];
        if (st < 0 && st != SC_ENOCONV) {
            fprintf(stderr, "test_report: %s: estimate failed: %s\n", argv[2], sc_strerror(st));
            return 1;
        }
        demo_input(&in, argv[2]);
        if (argc == 5) {
            edit = malloc(demo.d.n);
            obs = solve_with_outliers(&res, edit, put, &st);
            in.obs = obs;
            in.res = &res;
            in.status = st;
            in.edit = edit;
        }
        st = report_write(argv[3], &in, msg, sizeof msg);
        free(obs);
        free(edit);
        if (st < 0) {
            fprintf(stderr, "test_report: %s\n", msg);
            return 1;
        }
        printf("%s/report.html\n", argv[3]);
        return 0;
    }
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
