/*
 * test_scd_worker - the estimation worker's bounded queue
 * (daemon/scd_worker.c) with a fake estimator that blocks until released:
 * exactly `depth` jobs are accepted (queued + running + finished but not
 * taken), the next is refused without blocking; results come back in
 * submission order with the eventfd readable; after taking them the queue
 * accepts again.  And the write-back policy wiring: scd_fuse's input to
 * sc_wb_decide for two agreeing passes (independent answer: the
 * information-weighted mean of the two pass estimates, closed form).
 *
 * The estimation itself with the preprocessing pipeline (scd_worker_estimate
 * on a pass simulated by lib/sim.c with what a real radar adds: ray-traced
 * refraction, a pointing model, latency, isolated outliers):
 *  - pipeline on: the biases within 3 formal sigma of the simulated ones
 *    (the independent answer); pipeline off: far off (numbers printed);
 *  - the same pass and configuration through selfcal-replay (the tool,
 *    run as a program on the pass written as CSV): the same estimate and
 *    statistics to the last bit (both call sc_pass_solve), with and
 *    without normal points;
 *  - a 10-minute 100 Hz pass: normal points give the all-sample answer
 *    to < 0.1 sigma; the worker's wall time both ways (printed, not
 *    asserted: a benchmark figure, not a test).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "testutil.h"
#include "seedpass.h"

#include "leapfile.h"
#include "models.h"
#include "obsfile.h"
#include "scd_fuse.h"
#include "scd_log.h"
#include "scd_worker.h"
#include "selfcal/selfcal.h"
#include "selfcal/sim.h"

static pthread_mutex_t gate_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t gate_cv = PTHREAD_COND_INITIALIZER;
static int gate_open;

static void
fake_estimate(scd_job *job, const sc_leap_table *lt)
{
    (void)lt;
    pthread_mutex_lock(&gate_mu);
    while (!gate_open)
        pthread_cond_wait(&gate_cv, &gate_mu);
    pthread_mutex_unlock(&gate_mu);
    job->rec.status = 0;
    job->rec.n = job->n;
}

static void
open_gate(int v)
{
    pthread_mutex_lock(&gate_mu);
    gate_open = v;
    pthread_cond_broadcast(&gate_cv);
    pthread_mutex_unlock(&gate_mu);
}

static void
test_queue_bounds(void **state)
{
    const int depth = 3;
    scd_job job, got;
    int i;
    struct pollfd p;
    (void)state;
    open_gate(0);
    assert_int_equal(scd_worker_init(depth, fake_estimate, NULL), 0);
    memset(&job, 0, sizeof(job));
    for (i = 0; i < depth; i++) {
        job.n = 100 + i;
        assert_int_equal(scd_worker_submit(&job), 0);
    }
    job.n = 999;
    assert_int_equal(scd_worker_submit(&job), -1);  /* full: refused at once */
    assert_int_equal(scd_worker_busy(), depth);
    open_gate(1);
    for (i = 0; i < depth; i++) {
        p.fd = scd_worker_fd();
        p.events = POLLIN;
        while (!scd_worker_result(&got)) {
            assert_int_equal(poll(&p, 1, 5000), 1); /* woken by the eventfd */
            scd_worker_ack();
        }
        assert_int_equal(got.rec.n, 100 + i);      /* FIFO */
    }
    assert_int_equal(scd_worker_busy(), 0);
    job.n = 7;
    assert_int_equal(scd_worker_submit(&job), 0);
    while (!scd_worker_result(&got)) {
        p.fd = scd_worker_fd();
        p.events = POLLIN;
        poll(&p, 1, 5000);
        scd_worker_ack();
    }
    assert_int_equal(got.rec.n, 7);
    scd_worker_fini();
}

/* two passes with diagonal information L1, L2 and raw estimates u1, u2
 * (b_lin - c, eta = 0): the fused raw bias is (L1 u1 + L2 u2) / (L1 + L2)
 * per component, sigma = 1/sqrt(L1 + L2); the corrections c of the first
 * pass shift what it saw, not the raw bias.  Tolerance 1e-12 relative:
 * a few roundings of a 3x3 solve on a diagonal matrix. */
static void
test_fusion_wiring(void **state)
{
    static scd_config c;
    scd_pass_rec r[2];
    sc_wb_input in;
    double L[2][3] = {{0.25, 4e6, 1e8}, {1.0, 1e7, 4e8}};
    double u[2][3] = {{12.5, 0.4e-3, -0.31e-3}, {11.9, 0.55e-3, -0.299e-3}};
    double cnow[4] = {-10, 0, 0.3e-3, 0};
    int i, k;
    char err[256];
    (void)state;
    assert_int_equal(scd_conf_load_text("[station]\nlat_deg=40\nlon_deg=116\nh_m=50\n", "w",
                                       &c, err, sizeof(err)), 0);
    assert_int_equal(scd_fuse_init(&c), 0);
    for (i = 0; i < 2; i++) {
        memset(&r[i], 0, sizeof(r[i]));
        r[i].id = i + 1;
        r[i].np = 3;
        r[i].t_start.s = 1000 * i;
        r[i].t_end.s = 1000 * i + 600;
        for (k = 0; k < 3; k++) {
            r[i].c[k] = i == 1 ? cnow[k] : 0.0;
            r[i].b[k] = u[i][k] + r[i].c[k];   /* seen = raw + c */
            r[i].lam[k][k] = L[i][k];
        }
        assert_true(scd_fuse_add(&r[i], NULL) >= 0);
        assert_int_equal(r[i].agree, 1);
    }
    assert_int_equal(scd_fuse_input(cnow, &in, NULL, NULL), 0);
    assert_int_equal(in.n_passes, 2);
    assert_int_equal(in.n_recent_agree, 2);
    for (k = 0; k < 3; k++) {
        double want = (L[0][k] * u[0][k] + L[1][k] * u[1][k]) / (L[0][k] + L[1][k]);
        tu_close_rel(in.b[k], want, 1e-12, 0, "fused raw bias");
        tu_close_rel(in.sigma[k], 1 / sqrt(L[0][k] + L[1][k]), 1e-12, 0, "fused sigma");
        TU_CLOSE(in.c[k], cnow[k], 0);
    }
    scd_fuse_fini();
}

/* ---- the estimation with the pipeline ------------------------------- */

/* the seed's scenario: 800 km near-polar LEO, the 70-degree pass over
 * 40 N 116 E; Table 1 case 1 biases, the seed's noise */
static const double g_bias[3] = {210.0, 11e-3, -21e-3};
static const double g_sigma[3] = {5.0, 0.14e-3, 0.14e-3};

/* the radar's known terms, given to the pipeline as configuration */
#define RADAR_PREP "[timetag]\nlatency_s = 0.002\n[systematic]\nenable = yes\n" \
    "collimation_mrad = 0.5\nnonorth_mrad = 0.3\ntilt_mrad = 0.2\ntilt_az_deg = 30\n" \
    "droop_mrad = 0.4\nrange_scale_ppm = 20\nrange_offset_m = 3\n"
#define STATION "[station]\nlat_deg = 40\nlon_deg = 116\nh_m = 50\n"

static sc_leap_table g_lt;
static const sc_leap_table *g_ltp;   /* the leap table selfcal-replay uses */

static void
load_leap(void)
{
    char msg[512];
    int use = 0;
    assert_true(leapfile_load(NULL, 0, &g_lt, &use, msg, sizeof(msg)) != LEAPFILE_ERROR);
    g_ltp = use ? &g_lt : NULL;
}

typedef struct {
    double rate_hz;
    double keep_s;            /* > 0: only the central keep_s of the pass */
    unsigned long seed;
    double raan_deg;          /* the geometry (346.09502: the seed's pass) */
    int outliers;             /* 1 % isolated outliers at 20 sigma */
} sim_opts;

/* the highest pass of the span, with every forward effect of a real
 * radar the pipeline removes (sim.h note 6): malloc'd, *n points */
static sc_obs *
simulate(const sim_opts *so, long *n)
{
    static sc_iframe fr;
    static sc_force_model fm;
    static sc_traj_node nodes[2048];
    sc_sim_pass passes[8];
    sc_sim_config cfg;
    sc_sim_corrupt_config cc;
    sc_station st;
    sc_epoch t0;
    int cap = (int)(900.0 * so->rate_hz) + 10, n_out = 0, n_pass = 0, best, m;
    sc_obs *all = malloc((size_t)cap * sizeof(*all)), *out;
    unsigned char *truth = malloc((size_t)cap);
    assert_non_null(all);
    assert_non_null(truth);
    assert_int_equal(sc_station_init(&st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0, 0),
                     SC_OK);
    assert_int_equal(sc_time_from_iso(g_ltp, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, g_ltp, t0, 0, 0, 0, SC_IFRAME_ERFA, -5.0, 1000.0) >= 0);
    seed_zonal6(&fm, &fr, -5.0, 1000.0);
    seed_sim_config(&cfg, &fr, g_bias, g_sigma);
    seed_state(&fr, so->raan_deg, cfg.x0);
    cfg.seed = so->seed;
    cfg.rate_hz = so->rate_hz;
    cfg.pointing.collimation_rad = 0.5e-3;
    cfg.pointing.nonorth_rad = 0.3e-3;
    cfg.pointing.tilt_rad = 0.2e-3;
    cfg.pointing.tilt_az_rad = 30.0 * SC_DEG_RAD;
    cfg.pointing.droop_rad = 0.4e-3;
    cfg.pointing.range_scale = 20e-6;
    cfg.pointing.range_offset_m = 3.0;
    assert_int_equal(sc_sim_run(&cfg, &st, &fr, &fm, nodes, 2048, all, cap, &n_out, passes, 8,
                                &n_pass), SC_OK);
    assert_true(n_pass >= 1);
    best = seed_highest(passes, n_pass);
    out = all + passes[best].first;
    m = passes[best].n;
    if (so->keep_s > 0) {
        int mid = (int)((passes[best].t_max_el_s - sc_time_diff(out[0].t, t0)) * so->rate_hz);
        int half = (int)(0.5 * so->keep_s * so->rate_hz);
        int lo = mid - half < 0 ? 0 : mid - half, hi = lo + 2 * half > m ? m : lo + 2 * half;
        out += lo;
        m = hi - lo;
    }
    memset(&cc, 0, sizeof(cc));
    if (so->outliers) {
        cc.outlier_frac = 0.01;
        cc.outlier_k = 20.0;
        memcpy(cc.sigma, g_sigma, sizeof(cc.sigma));
        cc.seed = so->seed + 100;
    }
    assert_int_equal(sc_sim_corrupt(&cc, out, m, &m, truth), SC_OK);
    memmove(all, out, (size_t)m * sizeof(*all));
    free(truth);
    *n = m;
    return all;
}

/* what fill_est_params (daemon/scd_pass.c) puts into a job */
static void
params_from_conf(const char *text, scd_est_params *p)
{
    static scd_config c;
    char err[SCD_CONF_MSG_MAX] = "";
    if (scd_conf_load_text(text, "w.conf", &c, err, sizeof(err)) != 0)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(scd_conf_load_text(text, "w.conf", &c, err, sizeof(err)), 0);
    memset(p, 0, sizeof(*p));
    p->lat_deg = c.lat_deg; p->lon_deg = c.lon_deg; p->h_m = c.h_m;
    p->gravity = c.gravity; p->sun_moon = c.sun_moon; p->light_time = c.light_time;
    p->estimate_dt = c.estimate_dt; p->weights_from_data = c.weights_from_data;
    p->max_iter = c.max_iter;
    memcpy(p->sigma, c.sigma, sizeof(p->sigma));
    p->edit_k = c.edit_k;
    p->normal_point_s = c.normal_point_s;
    p->normal_point_min_obs = c.normal_point_min_obs;
    p->prep_enable = c.prep_enable;
    p->prep = c.prep;
}

static const sc_obs *g_pass;      /* the 10 Hz pass, read back from CSV */
static long g_n;
static char g_dir[64];

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the worker on obs[n] configured by conf; reports under g_dir/sub unless
 * sub is NULL */
static void
run_job(const char *conf, const sc_obs *obs, long n, const char *sub, scd_job *job)
{
    memset(job, 0, sizeof(*job));
    job->obs = obs;
    job->n = n;
    params_from_conf(conf, &job->par);
    if (sub)
        snprintf(job->par.report_dir, sizeof(job->par.report_dir), "%s/%s", g_dir, sub);
    job->run_s = now_s();
    scd_worker_estimate(job, g_ltp);
    job->run_s = now_s() - job->run_s;
}

/* the largest |bias error| / formal sigma of a record; prints them */
static double
err_sigma(const scd_job *job, const char *what)
{
    const scd_pass_rec *r = &job->rec;
    double e[3], m = 0;
    int k;
    for (k = 0; k < 3; k++) {
        e[k] = (r->b[k] - g_bias[k]) / r->sigma[k];
        m = fabs(e[k]) > m ? fabs(e[k]) : m;
    }
    printf("  %-22s status %d, R0 %+9.3f m A0 %+9.5f mrad E0 %+9.5f mrad (%+.2f %+.2f %+.2f "
           "sigma), %ld points, %.0f ms\n", what, r->status, r->b[0] - g_bias[0],
           (r->b[1] - g_bias[1]) * 1e3, (r->b[2] - g_bias[2]) * 1e3, e[0], e[1], e[2], job->n,
           job->run_s * 1e3);
    return m;
}


/*
 * The 10 Hz pass (seed noise, 1 % outliers at 20 sigma, refraction,
 * pointing model, 2 ms latency) written as CSV and read back, so that the
 * worker and selfcal-replay see the same numbers.
 */
static void
make_pass(void)
{
    sim_opts so = {10.0, 0.0, 11, 346.09502, 1};
    obsfile_data d;
    obsfile_error oe;
    char path[128];
    FILE *f;
    long n;
    sc_obs *obs;
    if (g_pass)
        return;
    snprintf(g_dir, sizeof(g_dir), "/tmp/test_scd_worker_XXXXXX");
    assert_non_null(mkdtemp(g_dir));
    obs = simulate(&so, &n);
    snprintf(path, sizeof(path), "%s/pass.csv", g_dir);
    assert_non_null(f = fopen(path, "w"));
    assert_true(obsfile_write(f, path, g_ltp, NULL, obs, (size_t)n, &oe) >= 0);
    assert_int_equal(fclose(f), 0);
    free(obs);
    obsfile_data_init(&d);
    assert_true(obsfile_read(path, g_ltp, &d, &oe) >= 0);
    g_pass = d.obs;       /* kept to the end of the program */
    g_n = (long)d.n;
}

/*
 * Pipeline on: the biases within 3 formal sigma of the truth (only noise
 * is left, N(0, 1) in these units).  Off: refraction (3.3 mrad, 24 m at
 * 5 deg) and the pointing model are then in the biases: the error must
 * exceed 10 sigma (docs/preprocessing.md: hundreds with refraction).
 * The pipeline's statistics come back with the job (3 rounds, outliers
 * replaced) and go to preprocessing.json next to the report.
 */
static void
test_pipeline_on_off(void **state)
{
    char conf[1024], path[160];
    scd_job on, off;
    char *js;
    (void)state;
    make_pass();
    snprintf(conf, sizeof(conf), STATION "[estimator]\ngravity = zonal6\nsun_moon = no\n"
             RADAR_PREP);
    run_job(conf, g_pass, g_n, "reports", &on);
    assert_int_equal(on.rec.status, SC_OK);
    assert_true(err_sigma(&on, "pipeline on") <= 3.0);
    /* rounds until the biases settle (0.01 sigma): at least one round to
     * confirm, well below the cap of 10 */
    assert_true(on.prep_rounds >= 2 && on.prep_rounds < 10);
    assert_int_equal(on.prep_st.n_in, (int)g_n);
    assert_true(on.prep_st.outlier.n_replaced[0] > 0 && on.prep_st.refr.n_changed > 0);
    snprintf(path, sizeof(path), "%s/reports/latest/preprocessing.json", g_dir);
    assert_non_null(js = tu_read_file(path));
    {
        char want[40];
        snprintf(want, sizeof(want), "\"rounds\": %d", on.prep_rounds);
        assert_non_null(strstr(js, want));
    }
    assert_non_null(strstr(js, "\"refraction\": {"));
    free(js);
    strcat(conf, "[pipeline]\nenable = no\n");
    run_job(conf, g_pass, g_n, NULL, &off);
    assert_int_equal(off.prep_rounds, 0);
    /* the raw pass may not converge: the last iterate is what it gives */
    assert_true(off.rec.status == SC_OK || off.rec.status == SC_ENOCONV);
    assert_true(err_sigma(&off, "pipeline off") > 10.0);
}

/* the text of the JSON object "key": {...} in text (braces balanced),
 * malloc'd */
static char *
json_object(const char *text, const char *key)
{
    char k[64], *out;
    const char *o, *q;
    int depth = 0;
    snprintf(k, sizeof(k), "\"%s\": {", key);
    o = strstr(text, k);
    assert_non_null(o);
    for (q = o + strlen(k) - 1; *q; q++) {
        depth += *q == '{';
        depth -= *q == '}';
        if (depth == 0)
            break;
    }
    assert_int_equal(*q, '}');
    out = malloc((size_t)(q - o) + 2);
    assert_non_null(out);
    memcpy(out, o, (size_t)(q - o) + 1);
    out[q - o + 1] = '\0';
    return out;
}

/* the member "key" of both documents, the same text */
static void
same_object(const char *a, const char *b, const char *key)
{
    char *x = json_object(a, key), *y = json_object(b, key);
    if (strcmp(x, y) != 0)
        printf("  \"%s\" differs:\n    worker %s\n    replay %s\n", key, x, y);
    assert_string_equal(x, y);
    free(x);
    free(y);
}

/*
 * The worker = selfcal-replay on the same pass (CSV) and the same
 * configuration, bit for bit: both call sc_pass_solve, so the estimate
 * block of the worker's report.json and of selfcal-replay --json (the
 * same writer, %.17g) must be the same text - bias, sigma, state,
 * residuals, iterations - and so must the preprocessing statistics
 * (preprocessing.json next to the report), with and without normal
 * points (selfcald's [estimator] normal_point_min_obs lowered so that this
 * pass has them; selfcal-replay --normal-points 1,N).  This
 * checks the wiring (models, sigmas, the recipe's configuration), not a
 * second copy of the recipe: there is none.
 */
static void
equals_replay(const char *np_conf, const char *np_opt)
{
    static const char *const keys[] = {"bias", "sigma", "correction", "rms", "mean_residual",
                                       "state0", "n_used", "n_edited"};
    char conf[1024], cmd[1200], path[200], *js, *wr, *wp;
    const char *bin = getenv("SELFCAL_BINARY_DIR");
    scd_job job;
    FILE *f;
    size_t k;
    if (!bin)
        skip();
    make_pass();
    snprintf(path, sizeof(path), "%s/radar.conf", g_dir);
    assert_non_null(f = fopen(path, "w"));
    fputs(RADAR_PREP, f);
    assert_int_equal(fclose(f), 0);
    snprintf(cmd, sizeof(cmd), "%s/tools/selfcal-replay --gravity zonal6 --no-sun-moon "
             "--station 40,116,50 --config %s/radar.conf %s --json %s/replay.json -q "
             "%s/pass.csv", bin, g_dir, np_opt, g_dir, g_dir);
    assert_int_equal(system(cmd), 0);
    snprintf(path, sizeof(path), "%s/replay.json", g_dir);
    assert_non_null(js = tu_read_file(path));
    /* the sigmas as selfcal-replay converts them (0.14 * 1e-3 is one ulp
     * from the daemon's built-in default 0.14e-3) */
    snprintf(conf, sizeof(conf), STATION "[estimator]\ngravity = zonal6\nsun_moon = no\n"
             "sigma_range_m = 5\nsigma_az_mrad = 0.14\nsigma_el_mrad = 0.14\n%s" RADAR_PREP,
             np_conf);
    run_job(conf, g_pass, g_n, "eq", &job);
    assert_int_equal(job.rec.status, SC_OK);
    snprintf(path, sizeof(path), "%s/eq/latest/report.json", g_dir);
    assert_non_null(wr = tu_read_file(path));
    snprintf(path, sizeof(path), "%s/eq/latest/preprocessing.json", g_dir);
    assert_non_null(wp = tu_read_file(path));
    for (k = 0; k < sizeof(keys) / sizeof(keys[0]); k++)
        same_object(wr, js, keys[k]);
    same_object(wp, js, "preprocessing");
    assert_true(np_opt[0] ? job.n_np > 0 : job.n_np == 0);
    printf("  worker = selfcal-replay%s%s: R0 %.17g m, %d rounds, %d normal points\n",
           np_opt[0] ? " " : "", np_opt, job.rec.b[0], job.prep_rounds, job.n_np);
    free(js);
    free(wr);
    free(wp);
}

static void
test_equals_replay(void **state)
{
    (void)state;
    equals_replay("", "");
    equals_replay("normal_point_min_obs = 1000\n", "--normal-points 1,1000");
}

/*
 * A 10-minute 100 Hz pass (60,000 samples), pipeline on: solved from all
 * samples ([estimator] normal_point_s = 0, the "before") and from 1 s
 * normal points (the default, "after").  The normal points must not move
 * the answer: |difference| < 0.1 formal sigma per bias and the formal
 * sigmas within 5 % (test_npoint shows the same without the pipeline,
 * over five passes).  The wall times are printed for the resources
 * figures, not asserted (the daemon's models, 20x20 + Sun + Moon, and
 * zonal6 as in the simulation).
 */
static void
test_long_pass_npoints(void **state)
{
    static const char *const models[2] = {"", "[estimator]\ngravity = zonal6\nsun_moon = no\n"};
    sim_opts so = {100.0, 600.0, 7, 346.09502, 1};
    char conf[1024];
    scd_job full, np;
    long n;
    int k, m;
    sc_obs *obs;
    (void)state;
    obs = simulate(&so, &n);
    for (m = 0; m < 2; m++) {
        snprintf(conf, sizeof(conf), STATION "%s%s" RADAR_PREP, models[m][0] ? models[m]
                 : "[estimator]\n", "normal_point_s = 0\n");
        run_job(conf, obs, n, NULL, &full);
        snprintf(conf, sizeof(conf), STATION "%s" RADAR_PREP, models[m]);
        run_job(conf, obs, n, NULL, &np);
        printf("  %s: all samples %.0f ms, normal points (%d from %ld) %.0f ms\n",
               m ? "zonal6" : "20x20 + Sun + Moon", full.run_s * 1e3, np.n_np, n,
               np.run_s * 1e3);
        err_sigma(&full, "all samples");
        err_sigma(&np, "normal points");
        assert_int_equal(full.rec.status, SC_OK);
        assert_int_equal(np.rec.status, SC_OK);
        assert_int_equal(full.n_np, 0);
        assert_true(np.n_np >= 590 && np.n_np <= 601);
        assert_int_equal(np.np_nominal[0], 100);
        for (k = 0; k < 3; k++) {
            double d = (np.rec.b[k] - full.rec.b[k]) / full.rec.sigma[k];
            double r = np.rec.sigma[k] / full.rec.sigma[k];
            printf("    bias %d: normal points - all %+.4f sigma, sigma ratio %.5f\n", k, d, r);
            TU_CLOSE(d, 0.0, 0.1);
            TU_CLOSE(r, 1.0, 0.05);
        }
    }
    free(obs);
}

static int
teardown_all(void **state)
{
    char cmd[128];
    (void)state;
    if (g_dir[0]) {
        snprintf(cmd, sizeof(cmd), "rm -rf %s", g_dir);
        if (system(cmd) != 0)
            fprintf(stderr, "could not remove %s\n", g_dir);
    }
    return 0;
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_queue_bounds),
        cmocka_unit_test(test_fusion_wiring),
        cmocka_unit_test(test_pipeline_on_off),
        cmocka_unit_test(test_equals_replay),
        cmocka_unit_test(test_long_pass_npoints),
    };
    scd_log_init(LOG_CRIT, 1);
    load_leap();
    return cmocka_run_group_tests(tests, NULL, teardown_all);
}
