/*
 * test_threads.c - the library on two threads at once (run under
 * ThreadSanitizer by scripts/tsan.sh).
 *
 * The test installs its own GSL error handler, then two pthreads each
 * simulate a pass (lib/sim.c, noise from its own seed), solve it with
 * sc_estimate, solve it with the whole recipe (sc_pass_solve: the
 * preprocessing rounds, each thread in its own workspace), solve it again
 * as a one-arc multi-arc problem (sc_ma_solve) and fuse the two reduced
 * bias informations (sc_fuse_*), three times over.  The
 * results must equal, bit for bit, those of the same work done on one
 * thread before; GSL's handler must never have been called, and must still
 * be the test's own afterwards: the library does not touch process-wide
 * state (selfcal/status.h).
 *
 * Scenario: the seed's 800 km near-polar orbit over 40 N 116 E, J2..J6,
 * 1 Hz, 10-degree mask, the seed's case-1 biases and noise; small enough
 * to run in seconds under ThreadSanitizer.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "testutil.h"
#include "selfcal/selfcal.h"
#include "selfcal/estimate.h"
#include "selfcal/fusion.h"
#include "selfcal/multiarc.h"
#include "selfcal/normal.h"
#include "selfcal/passsolve.h"
#include "selfcal/sim.h"

#define MAX_OBS 2000
#define NODES 1024
#define ROUNDS 3

/* compared with memcmp: doubles first, then an even number of ints (no
 * padding; the struct is zeroed before it is filled anyway) */
typedef struct {
    double bias[4], sigma[3], x0[6];
    double ma_bias[4], ma_sigma[3];
    double ps_bias[4], ps_sigma[3];
    double fused[3], fused_cov[3][SC_FUSE_NB_MAX];
    int iterations, n, ma_iterations, outcome[2], ps_rounds;
} job_result;

typedef struct {
    unsigned long seed;
    int status;               /* first failure, SC_OK if none */
    const char *where;
    job_result res;
    /* everything a solve needs, owned by the job */
    sc_obs obs[MAX_OBS];
    sc_traj_node nodes[NODES];
    sc_sim_pass passes[8];
    sc_station st;
    sc_iframe fr_sim, fr_est;
    sc_force_model fm_sim, fm_est;
    sc_est_result est;
    sc_ma_problem pb;
    sc_ma_work ws;
    sc_ma_result ma;
    sc_fusion fu;
    sc_pass_result pr;
    void *pass_work;          /* sc_pass_solve's workspace (the caller's) */
    size_t pass_work_size;
} job;

/* ---- GSL's error handler: the test's own, counting ---- */

static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
static int g_handler_calls;

static void
own_handler(const char *reason, const char *file, int line, int gsl_errno)
{
    (void)reason; (void)file; (void)line; (void)gsl_errno;
    pthread_mutex_lock(&g_lock);
    g_handler_calls++;
    pthread_mutex_unlock(&g_lock);
}

/* ---- one job: simulate, solve, multi-arc solve, fuse ---- */

#define FAIL_IF(cond, what) do { if (cond) { j->where = what; return SC_EINVAL; } } while (0)
#define CHECK(call, what) do { int s_ = (call); if (s_ < 0) { j->where = what; return s_; } } while (0)

static void
force(sc_force_model *fm, const sc_iframe *fr, double t0, double t1)
{
    sc_force_defaults(fm);
    fm->frame = fr;
    fm->kind = SC_GRAV_ZONAL;
    fm->zonal_nmax = 6;
    (void)sc_force_init(fm, t0, t1);
}

static int
simulate(job *j, int *first, int *n)
{
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD, 346.09502 * SC_DEG_RAD,
                             90.0 * SC_DEG_RAD, 287.574175 * SC_DEG_RAD};
    sc_sim_config cfg;
    sc_epoch t0, tm;
    double span, xg[6], c0[3][3];
    int n_out = 0, n_pass = 0, i, a, best = 0;

    CHECK(sc_station_init(&j->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0),
          "station");
    CHECK(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), "epoch");
    CHECK(sc_iframe_init(&j->fr_sim, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, 0.0, 1000.0),
          "simulator frame");
    force(&j->fm_sim, &j->fr_sim, 0.0, 1000.0);
    sc_sim_defaults(&cfg);
    CHECK(sc_kepler_to_state(SC_WGS84_GM_M3_S2, &el, xg), "elements");
    /* the elements are GCRS: the state in the instant inertial frame at T0 */
    sc_iframe_gcrs_matrix(&j->fr_sim, c0);
    for (a = 0; a < 6; a++) {
        const double *m = c0[a % 3], *v = xg + (a < 3 ? 0 : 3);
        cfg.x0[a] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
    }
    cfg.bias_range_m = 210.0;
    cfg.bias_az_rad = 11e-3;
    cfg.bias_el_rad = -21e-3;
    cfg.sigma_range_m = 5.0;
    cfg.sigma_az_rad = cfg.sigma_el_rad = 0.14e-3;
    cfg.seed = j->seed;
    cfg.rate_hz = 1.0;
    cfg.mask_rad = 10.0 * SC_DEG_RAD;
    cfg.span_s = 1000.0;
    CHECK(sc_sim_run(&cfg, &j->st, &j->fr_sim, &j->fm_sim, j->nodes, NODES, j->obs, MAX_OBS,
                     &n_out, j->passes, 8, &n_pass), "simulation");
    FAIL_IF(n_pass < 1, "no pass simulated");
    for (i = 1; i < n_pass; i++)
        if (j->passes[i].max_el_rad > j->passes[best].max_el_rad)
            best = i;
    *first = j->passes[best].first;
    *n = j->passes[best].n;
    tm = sc_time_add(j->obs[*first].t,
                     0.5 * sc_time_diff(j->obs[*first + *n - 1].t, j->obs[*first].t));
    span = sc_time_diff(j->obs[*first + *n - 1].t, tm) + 10.0;
    CHECK(sc_iframe_init(&j->fr_est, NULL, tm, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -span, span),
          "estimator frame");
    force(&j->fm_est, &j->fr_est, -span, span);
    return SC_OK;
}

static int
fuse(job *j, sc_epoch t)
{
    sc_fuse_pass ps;
    double lam[4][4], eta[4], blin[4], chi2, full[SC_NP_MAX][SC_NP_MAX];
    int nb, a, b;

    CHECK(sc_fuse_init(&j->fu, 3, 0.0), "fusion init");
    memset(&ps, 0, sizeof(ps));
    ps.t = t;
    ps.nb = 3;
    sc_normal_full(&j->est.reduced, full);
    for (a = 0; a < 3; a++) {
        for (b = 0; b < 3; b++)
            ps.lambda[a][b] = full[a][b];
        ps.eta[a] = j->est.reduced.b[a];
        ps.b_lin[a] = j->est.bias[a];
    }
    CHECK(sc_fuse_add(&j->fu, &ps, &j->res.outcome[0], &chi2), "fusion of the single arc");
    CHECK(sc_ma_radar_info(&j->ma, 0, &nb, lam, eta, blin), "radar information");
    FAIL_IF(nb != 3, "radar information: nb");
    ps.t = sc_time_add(t, 6000.0);
    for (a = 0; a < 3; a++) {
        for (b = 0; b < 3; b++)
            ps.lambda[a][b] = lam[a][b];
        ps.eta[a] = eta[a];
        ps.b_lin[a] = blin[a];
    }
    CHECK(sc_fuse_add(&j->fu, &ps, &j->res.outcome[1], &chi2), "fusion of the multi-arc");
    CHECK(sc_fuse_estimate(&j->fu, NULL, j->res.fused, j->res.fused_cov, NULL), "fused estimate");
    return SC_OK;
}

/* the recipe on the pass, in the job's own workspace (allocated by the
 * test, once, at the size the library asks for) */
static int
pass_solve(job *j, const sc_est_config *ec, int first, int n)
{
    sc_pass_config pc;
    size_t size;
    int k;
    sc_pass_defaults(&pc);
    pc.prep.refr.enable = 0;  /* the simulated pass carries no refraction */
    size = sc_pass_work_size(&pc, ec, j->obs + first, n);
    FAIL_IF(size == 0, "sc_pass_work_size");
    if (size > j->pass_work_size) {
        free(j->pass_work);
        j->pass_work_size = 0;
        FAIL_IF(!(j->pass_work = malloc(size)), "workspace");
        j->pass_work_size = size;
    }
    CHECK(sc_pass_solve(&pc, ec, &j->st, &j->fr_est, j->obs + first, n, j->pass_work,
                        j->pass_work_size, &j->pr), "sc_pass_solve");
    j->res.ps_rounds = j->pr.rounds;
    for (k = 0; k < 4; k++)
        j->res.ps_bias[k] = j->pr.est.bias[k];
    for (k = 0; k < 3; k++)
        j->res.ps_sigma[k] = j->pr.est.sigma[6 + k];
    return SC_OK;
}

static int
run_job(job *j)
{
    sc_est_config ec;
    int first = 0, n = 0, k, st;

    memset(&j->res, 0, sizeof(j->res));
    if ((st = simulate(j, &first, &n)) < 0)
        return st;
    sc_est_defaults(&ec);
    ec.force = &j->fm_est;
    CHECK(sc_estimate(&ec, &j->st, &j->fr_est, j->obs + first, n, NULL, j->nodes, NODES, NULL,
                      &j->est), "sc_estimate");
    j->res.n = n;
    j->res.iterations = j->est.iterations;
    for (k = 0; k < 4; k++)
        j->res.bias[k] = j->est.bias[k];
    for (k = 0; k < 3; k++)
        j->res.sigma[k] = j->est.sigma[6 + k];
    memcpy(j->res.x0, j->est.x0, sizeof(j->res.x0));

    CHECK(pass_solve(j, &ec, first, n), "sc_pass_solve");

    sc_ma_defaults(&j->pb);
    CHECK(sc_ma_add_arc(&j->pb, &j->fr_est, &j->fm_est), "multi-arc: arc");
    CHECK(sc_ma_add_radar(&j->pb, &j->st), "multi-arc: radar");
    CHECK(sc_ma_add_track(&j->pb, 0, 0, j->obs + first, n), "multi-arc: track");
    CHECK(sc_ma_solve(&j->pb, NULL, &j->ws, j->nodes, NODES, &j->ma), "sc_ma_solve");
    j->res.ma_iterations = j->ma.iterations;
    for (k = 0; k < 4; k++)
        j->res.ma_bias[k] = j->ma.p.bias[0][k];
    for (k = 0; k < 3; k++)
        j->res.ma_sigma[k] = j->ma.bias_sigma[0][k];
    return fuse(j, j->fr_est.t0);
}

static void *
thread_main(void *arg)
{
    job *j = arg;
    int r;
    for (r = 0; r < ROUNDS && j->status == SC_OK; r++)
        j->status = run_job(j);
    return NULL;
}

static int
same_result(const job_result *a, const job_result *b)
{
    return memcmp(a, b, sizeof(*a)) == 0;
}

static void
test_two_threads(void **state)
{
    static job ref[2], par[2];
    static const unsigned long seed[2] = {11, 12};
    pthread_t th[2];
    gsl_error_handler_t *prev;
    int i;
    (void)state;

    prev = gsl_set_error_handler(&own_handler);
    /* on one thread first: the reference */
    for (i = 0; i < 2; i++) {
        ref[i].seed = seed[i];
        ref[i].status = run_job(&ref[i]);
        if (ref[i].status < 0)
            fprintf(stderr, "reference job %d: %s: %s\n", i, ref[i].where,
                    sc_strerror(ref[i].status));
        assert_int_equal(ref[i].status, SC_OK);
        printf("  seed %lu: %d obs, %d iterations, R0 %+.4f m A0 %+.6f mrad E0 %+.6f mrad; "
               "recipe %d rounds, R0 %+.4f m; multi-arc %d iterations; fused R0 %+.4f m "
               "(outcomes %d %d)\n",
               seed[i], ref[i].res.n, ref[i].res.iterations, ref[i].res.bias[0],
               ref[i].res.bias[1] * 1e3, ref[i].res.bias[2] * 1e3, ref[i].res.ps_rounds,
               ref[i].res.ps_bias[0], ref[i].res.ma_iterations, ref[i].res.fused[0],
               ref[i].res.outcome[0], ref[i].res.outcome[1]);
    }
    assert_false(same_result(&ref[0].res, &ref[1].res)); /* two different passes */
    /* then both at once */
    for (i = 0; i < 2; i++) {
        par[i].seed = seed[i];
        par[i].status = SC_OK;
        assert_int_equal(pthread_create(&th[i], NULL, thread_main, &par[i]), 0);
    }
    for (i = 0; i < 2; i++)
        assert_int_equal(pthread_join(th[i], NULL), 0);
    for (i = 0; i < 2; i++) {
        if (par[i].status < 0)
            fprintf(stderr, "thread %d: %s: %s\n", i, par[i].where, sc_strerror(par[i].status));
        assert_int_equal(par[i].status, SC_OK);
        assert_true(same_result(&par[i].res, &ref[i].res));
    }
    for (i = 0; i < 2; i++) {
        free(ref[i].pass_work);
        free(par[i].pass_work);
    }
    /* GSL's handler: never called, and still the test's own */
    assert_int_equal(g_handler_calls, 0);
    assert_true(gsl_set_error_handler(prev) == &own_handler);
}

/* the fusion's gate for every nb, without GSL (it was gsl_cdf_chisq_Pinv) */
static void
test_fusion_gate(void **state)
{
    static const double want[4] = {6.6348966010212, 9.2103403719762, 11.344866730144,
                                   13.276704135988};
    sc_fusion f;
    int nb;
    (void)state;
    for (nb = 1; nb <= 4; nb++) {
        assert_int_equal(sc_fuse_init(&f, nb, 0.0), SC_OK);
        tu_close(f.gate_chi2, want[nb - 1], 1e-11, "chi2 99% point");
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_threads),
        cmocka_unit_test(test_fusion_gate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
