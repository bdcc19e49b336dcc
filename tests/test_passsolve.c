/*
 * test_passsolve.c - the single-pass recipe as one library call
 * (lib/passsolve.c, selfcal/passsolve.h).
 *
 * The pass: the seed's 70-degree pass (800 km near-polar LEO over 40 N
 * 116 E, J2..J6 in simulator and estimator), 10 Hz, simulated by lib/sim.c
 * with the seed's Table 1 case 1 biases (R0 210 m, A0 11 mrad, E0 -21
 * mrad), the seed's noise (5 m, 0.14, 0.14 mrad), ray-traced refraction
 * through the standard atmosphere, a 2 ms latency and 1 % isolated
 * outliers at 20 sigma (sc_sim_corrupt).  Independent answer: the biases
 * put into the simulation; the formal sigmas scale the tolerances.
 *
 *  - the recipe recovers them within 3 formal sigma (only the noise is
 *    left, N(0, 1) in these units); without the preprocessing the
 *    refraction puts them hundreds of sigma off;
 *  - normal points (1 s bins of 10 samples) give the all-sample biases
 *    within 0.1 formal sigma and the sigmas within 5 %;
 *  - errors: a workspace one byte short (SC_EFULL), a NaN (SC_EINVAL), a
 *    pass culminating below 15 deg (SC_ENODATA, with the reason), a bad
 *    configuration (SC_EINVAL), each said in res.why;
 *  - no heap: malloc, calloc, realloc and free are replaced in this
 *    program (glibc's __libc_* behind them; every call in the process,
 *    GSL's and ERFA's too, comes here) and counted across a whole solve
 *    with the preprocessing and normal points: the count must be 0
 *    (skipped under the sanitizers, which bring their own allocator).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "seedpass.h"
#include "selfcal/selfcal.h"
#include "selfcal/estimate.h"
#include "selfcal/passsolve.h"
#include "selfcal/sim.h"

/* ---- counting the heap ---------------------------------------------- */

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define NO_MALLOC_COUNT 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || !defined(__GLIBC__)
#define NO_MALLOC_COUNT 1
#endif

/* volatile: the compiler takes malloc and free for calls that touch no
 * global of this program, and would keep these in registers across them */
static volatile unsigned long g_heap_calls;
static volatile int g_counting;
static void *volatile g_probe;

#ifndef NO_MALLOC_COUNT
/* the program's own allocator, glibc's behind it: every call made in this
 * process (the library, GSL, ERFA, libc) passes here */
void *__libc_malloc(size_t n);
void *__libc_calloc(size_t n, size_t k);
void *__libc_realloc(void *p, size_t n);
void __libc_free(void *p);

void *
malloc(size_t n)
{
    g_heap_calls += (unsigned long)g_counting;
    return __libc_malloc(n);
}

void *
calloc(size_t n, size_t k)
{
    g_heap_calls += (unsigned long)g_counting;
    return __libc_calloc(n, k);
}

void *
realloc(void *p, size_t n)
{
    g_heap_calls += (unsigned long)g_counting;
    return __libc_realloc(p, n);
}

void
free(void *p)
{
    g_heap_calls += (unsigned long)(g_counting && p);
    __libc_free(p);
}
#endif

/* ---- the pass --------------------------------------------------------- */

#define MAX_OBS 12000
#define NODES 2048

static const double g_bias[3] = {210.0, 11e-3, -21e-3};
static const double g_sigma[3] = {5.0, 0.14e-3, 0.14e-3};

typedef struct {
    sc_station st;
    sc_iframe fr;             /* the solve's, at mid-pass */
    sc_force_model fm;
    int n;
    sc_obs obs[MAX_OBS];
} pass;

static pass g_pass;
static int g_have;

/* the highest pass of the span, with refraction, latency and outliers */
static void
simulate(pass *ps)
{
    static sc_obs all[MAX_OBS];
    static sc_traj_node nodes[NODES];
    static sc_iframe fr;
    static sc_force_model fm;
    static unsigned char truth[MAX_OBS];
    sc_sim_pass passes[8];
    sc_sim_config cfg;
    sc_sim_corrupt_config cc;
    sc_epoch t0;
    double half;
    int n_out = 0, n_pass = 0, best;
    assert_int_equal(sc_station_init(&ps->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0,
                                     0.0, 0.0), SC_OK);
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    assert_true(sc_iframe_init(&fr, NULL, t0, 0, 0, 0, SC_IFRAME_ERFA, -5.0, 1000.0) >= 0);
    seed_zonal6(&fm, &fr, -5.0, 1000.0);
    seed_sim_config(&cfg, &fr, g_bias, g_sigma);
    assert_int_equal(sc_sim_run(&cfg, &ps->st, &fr, &fm, nodes, NODES, all, MAX_OBS, &n_out,
                                passes, 8, &n_pass), SC_OK);
    assert_true(n_pass >= 1);
    best = seed_highest(passes, n_pass);
    assert_true(passes[best].max_el_rad > 60.0 * SC_DEG_RAD);
    memset(&cc, 0, sizeof cc);
    cc.outlier_frac = 0.01;
    cc.outlier_k = 20.0;
    memcpy(cc.sigma, g_sigma, sizeof cc.sigma);
    cc.seed = 5;
    assert_int_equal(sc_sim_corrupt(&cc, all + passes[best].first, passes[best].n, &ps->n,
                                    truth), SC_OK);
    memcpy(ps->obs, all + passes[best].first, (size_t)ps->n * sizeof *ps->obs);
    assert_int_equal(sc_pass_frame_span(ps->obs, ps->n, &t0, &half), SC_OK);
    assert_true(sc_iframe_init(&ps->fr, NULL, t0, 0, 0, 0, SC_IFRAME_ERFA, -half, half) >= 0);
    seed_zonal6(&ps->fm, &ps->fr, -half, half);
}

static const pass *
get_pass(void)
{
    if (!g_have)
        simulate(&g_pass);
    g_have = 1;
    return &g_pass;
}

/* the estimator and the recipe for this radar: zonal J2..J6, the site's
 * atmosphere and latency known; normal points off unless asked */
static void
configure(const pass *ps, sc_est_config *ec, sc_pass_config *pc)
{
    sc_est_defaults(ec);
    ec->force = &ps->fm;
    sc_pass_defaults(pc);
    sc_refr_atmos_standard(&pc->prep.refr.atmos);
    pc->prep.refr.atmos.station_h_m = 50.0;
    pc->prep.refr.atmos.lat_rad = 40.0 * SC_DEG_RAD;
    pc->prep.time.latency_s = 2e-3;
    pc->npoint_bin_s = 0.0;
}

/* the solve in a workspace of the queried size (plus `short_by` fewer) */
static int
solve(const pass *ps, const sc_obs *obs, int n, const sc_est_config *ec,
      const sc_pass_config *pc, size_t short_by, void **buf, sc_pass_result *res)
{
    size_t size = sc_pass_work_size(pc, ec, obs, n);
    assert_true(size > short_by);
    *buf = malloc(size);
    assert_non_null(*buf);
    return sc_pass_solve(pc, ec, &ps->st, &ps->fr, obs, n, *buf, size - short_by, res);
}

/* bias errors in formal sigmas; the largest */
static double
errors(const sc_pass_result *r, const char *what)
{
    double e[3], m = 0.0;
    int k;
    for (k = 0; k < 3; k++) {
        e[k] = (r->est.bias[k] - g_bias[k]) / r->est.sigma[6 + k];
        m = fabs(e[k]) > m ? fabs(e[k]) : m;
    }
    printf("  %-22s status %d, %d round(s), R0 %+9.3f m A0 %+9.5f mrad E0 %+9.5f mrad "
           "(%+.2f %+.2f %+.2f sigma)\n", what, r->status, r->rounds,
           r->est.bias[0] - g_bias[0], (r->est.bias[1] - g_bias[1]) * 1e3,
           (r->est.bias[2] - g_bias[2]) * 1e3, e[0], e[1], e[2]);
    return m;
}

/*
 * The recipe: the biases within 3 formal sigma; rounds until they settle
 * (at least one to confirm, fewer than the cap of 10); the result says
 * what the solve saw (the preprocessed pass, every sample) and what the
 * preprocessing did.  Without it: the refraction (3.3 mrad, 24 m at 5
 * deg) in the biases, more than 10 sigma off.
 */
static void
test_known_biases(void **s)
{
    const pass *ps = get_pass();
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result r;
    void *buf;
    int st;
    (void)s;
    configure(ps, &ec, &pc);
    assert_int_equal(solve(ps, ps->obs, ps->n, &ec, &pc, 0, &buf, &r), SC_OK);
    assert_true(errors(&r, "recipe") <= 3.0);
    assert_int_equal(r.status, SC_OK);
    assert_int_equal(r.stage, SC_PASS_STAGE_NONE);
    assert_string_equal(r.why, "");
    assert_true(r.rounds >= 2 && r.rounds < 10);
    assert_int_equal(r.prep_rounds, r.rounds);
    assert_true(r.iterations_max >= r.est.iterations);
    assert_int_equal(r.prep.n_in, ps->n);
    assert_true(r.prep.outlier.n_replaced[0] > 0 && r.prep.refr.n_changed > 0);
    TU_CLOSE(r.prep_el_bias_rad, r.est.bias[2], 0.01 * r.est.sigma[8]);
    assert_non_null(r.prepped);
    assert_ptr_equal(r.solved, r.prepped);
    assert_int_equal(r.n_solved, ps->n);
    assert_non_null(r.edit);
    assert_int_equal(r.n_np, 0);
    free(buf);
    pc.prep_enable = 0;
    st = solve(ps, ps->obs, ps->n, &ec, &pc, 0, &buf, &r);
    /* the raw pass may not converge: the last iterate is what it gives */
    assert_true(st == SC_OK || st == SC_ENOCONV);
    assert_true(errors(&r, "no preprocessing") > 10.0);
    assert_int_equal(r.rounds, 1);
    assert_int_equal(r.prep_rounds, 0);
    assert_null(r.prepped);
    assert_ptr_equal(r.solved, ps->obs);
    free(buf);
}

/*
 * Normal points of 1 s (10 samples a bin, npoint_min_obs 0 so that this
 * pass has them) against every sample: the biases agree within 0.1 formal
 * sigma, the formal sigmas within 5 % (npoint.h note 2: the points carry
 * the samples' information; test_npoint and test_scd_worker show the same
 * at 100 Hz).
 */
static void
test_npoints_agree(void **s)
{
    const pass *ps = get_pass();
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result all, np;
    void *b1, *b2;
    int k;
    (void)s;
    configure(ps, &ec, &pc);
    assert_int_equal(solve(ps, ps->obs, ps->n, &ec, &pc, 0, &b1, &all), SC_OK);
    pc.npoint_bin_s = 1.0;
    pc.npoint_min_obs = 0;
    assert_int_equal(solve(ps, ps->obs, ps->n, &ec, &pc, 0, &b2, &np), SC_OK);
    errors(&all, "all samples");
    errors(&np, "normal points");
    printf("  %d normal points from %d samples, %d / %d per full bin\n", np.n_np, ps->n,
           np.np_nominal[0], np.np_nominal[1]);
    assert_true(np.n_np > 700 && np.n_np < 800);
    assert_int_equal(np.np_nominal[0], 10);
    assert_int_equal(np.n_solved, np.n_np);
    assert_true(np.solved != np.prepped);
    for (k = 0; k < 3; k++) {
        double d = (np.est.bias[k] - all.est.bias[k]) / all.est.sigma[6 + k];
        double q = np.est.sigma[6 + k] / all.est.sigma[6 + k];
        printf("    bias %d: normal points - all %+.4f sigma, sigma ratio %.5f\n", k, d, q);
        TU_CLOSE(d, 0.0, 0.1);
        TU_CLOSE(q, 1.0, 0.05);
    }
    free(b1);
    free(b2);
}

/*
 * Refused before anything runs: a workspace one byte short, or none
 * (SC_EFULL); one NaN range, flagged or not (SC_EINVAL): said in why,
 * nothing solved.
 */
static void
test_bad_input(void **s)
{
    static sc_obs o[MAX_OBS];
    const pass *ps = get_pass();
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result r;
    void *buf;
    (void)s;
    configure(ps, &ec, &pc);
    assert_int_equal(solve(ps, ps->obs, ps->n, &ec, &pc, 1, &buf, &r), SC_EFULL);
    assert_int_equal(r.status, SC_EFULL);
    assert_int_equal(r.rounds, 0);
    assert_non_null(strstr(r.why, "sc_pass_work_size"));
    free(buf);
    assert_int_equal(sc_pass_solve(&pc, &ec, &ps->st, &ps->fr, ps->obs, ps->n, NULL, 0, &r),
                     SC_EFULL);
    printf("  workspace %zu bytes for %d samples; one short: %s\n",
           sc_pass_work_size(&pc, &ec, ps->obs, ps->n), ps->n, r.why);
    memcpy(o, ps->obs, (size_t)ps->n * sizeof *o);
    o[ps->n / 2].range_m = NAN;
    assert_int_equal(solve(ps, o, ps->n, &ec, &pc, 0, &buf, &r), SC_EINVAL);
    assert_int_equal(r.stage, SC_PASS_STAGE_NONE);
    assert_non_null(strstr(r.why, "non-finite"));
    assert_int_equal(r.rounds, 0);
    free(buf);
    o[ps->n / 2].flags |= SC_OBS_NO_RANGE;
    pc.prep_enable = 0;
    assert_int_equal(solve(ps, o, ps->n, &ec, &pc, 0, &buf, &r), SC_EINVAL);
    printf("  NaN: %s (%s)\n", r.why, sc_strerror(r.status));
    free(buf);
}

/*
 * A pass too low to determine the biases: the rising part of the pass up
 * to 12 deg (the highest elevation below the 15-degree floor,
 * sc_est_config.min_max_el_rad) is refused by the solve with its reason,
 * SC_ENODATA; a bad configuration is refused before anything runs.
 */
static void
test_low_pass_and_config(void **s)
{
    const pass *ps = get_pass();
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result r;
    void *buf;
    int m = 0;
    (void)s;
    configure(ps, &ec, &pc);
    while (m < ps->n && ps->obs[m].el_rad < 12.0 * SC_DEG_RAD)
        m++;
    assert_true(m > 100 && m < ps->n);
    /* through the preprocessing the first round's 15-degree solve
     * cut-off leaves nothing; without it the solve says why */
    assert_int_equal(solve(ps, ps->obs, m, &ec, &pc, 0, &buf, &r), SC_ENODATA);
    assert_int_equal(r.stage, SC_PASS_STAGE_SOLVE);
    assert_true(r.why[0] != '\0');
    assert_int_equal(r.rounds, 1);
    printf("  %d points up to 12 deg: %s (%s)\n", m, r.why, sc_strerror(r.status));
    free(buf);
    pc.prep_enable = 0;
    assert_int_equal(solve(ps, ps->obs, m, &ec, &pc, 0, &buf, &r), SC_ENODATA);
    assert_non_null(strstr(r.why, "elevation"));
    printf("  the same without the preprocessing: %s\n", r.why);
    free(buf);
    pc.prep_enable = 1;
    pc.max_rounds = 0;
    assert_int_equal(sc_pass_solve(&pc, &ec, &ps->st, &ps->fr, ps->obs, ps->n, NULL, 0, &r),
                     SC_EINVAL);
    assert_int_equal(sc_pass_work_size(&pc, &ec, ps->obs, ps->n), 0);
    pc.max_rounds = SC_PASS_MAX_ROUNDS + 1;
    assert_int_equal(sc_pass_solve(&pc, &ec, &ps->st, &ps->fr, ps->obs, ps->n, NULL, 0, &r),
                     SC_EINVAL);
    pc.max_rounds = 10;
    pc.round_tol_sigma = -1.0;
    assert_int_equal(sc_pass_solve(&pc, &ec, &ps->st, &ps->fr, ps->obs, ps->n, NULL, 0, &r),
                     SC_EINVAL);
    printf("  bad configuration: %s\n", r.why);
}

/* a whole solve (preprocessing rounds and normal points): no heap call */
static void
test_no_heap(void **s)
{
    const pass *ps = get_pass();
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result r;
    void *buf;
    size_t size;
    int st;
    (void)s;
#ifdef NO_MALLOC_COUNT
    skip();
#endif
    configure(ps, &ec, &pc);
    pc.npoint_bin_s = 1.0;
    pc.npoint_min_obs = 0;
    size = sc_pass_work_size(&pc, &ec, ps->obs, ps->n);
    buf = malloc(size);
    assert_non_null(buf);
    g_heap_calls = 0;
    g_counting = 1;
    st = sc_pass_solve(&pc, &ec, &ps->st, &ps->fr, ps->obs, ps->n, buf, size, &r);
    g_counting = 0;
    printf("  heap calls during the solve: %lu (%d rounds, %d normal points)\n", g_heap_calls,
           r.rounds, r.n_np);
    assert_int_equal(st, SC_OK);
    assert_true(r.n_np > 0 && r.rounds >= 2);
    assert_int_equal(g_heap_calls, 0);
    /* the counter counts: one malloc and one free here, and the calls a
     * shared library (GSL) makes */
    g_counting = 1;
    g_probe = malloc(16);
    free(g_probe);
    assert_int_equal(g_heap_calls, 2);
    g_probe = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_free(g_probe);
    g_counting = 0;
    printf("  the counter: malloc + free 2, then GSL's generator %lu\n", g_heap_calls - 2);
    assert_true(g_heap_calls > 2);
    free(buf);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_biases),
        cmocka_unit_test(test_npoints_agree),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_low_pass_and_config),
        cmocka_unit_test(test_no_heap),
    };
    sc_gsl_quiet();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
