/*
 * bench_solve.c - cost of a full single-arc solve (initial orbit from the
 * pass, Gauss-Newton to convergence, covariance), on the seed's scenario:
 * the central 10 minutes of the 70-degree pass.
 *   1. 20 Hz (12,000 observations), numerical J2..J6, light time: median of
 *      RUNS solves;
 *   2. the same with the 20x20 field, Sun and Moon;
 *   3. time per observation at 1k, 10k and 100k observations (rates 1.67,
 *      16.7 and 167 Hz over the same 10 minutes), J2..J6.
 * Each of 1 and 2 also in normal-point mode (sc_pass_solve without the
 * preprocessing, 1 s normal points: what selfcal-replay and selfcald do
 * with a pass of more than npoint_min_obs samples), and noise-free (the
 * same pass without noise: its biases must be the truth's to the model's
 * accuracy), so that a kernel change can be checked against every digit.
 * Wall clock (and the thread's CPU time beside it), one thread.
 * Usage: bench_solve [RUNS [quick [dt]]]   (default 21; quick: without 3;
 * dt: the time-tag bias estimated too, a 1 ms prior, and printed)
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "selfcal/passsolve.h"

#include "models.h"
#include "benchutil.h"
#include "scenario.h"

/* the trajectory's nodes (~20 used) and, beyond them, room for the
 * solve's per-tag records (sc_estimate note 7: 225 bytes per observation) */
#define TRAJ_NODES 256

static int
work_nodes(int n)
{
    /* sizeof(sc_obs_station) + 1, spelt out so that the bench builds
     * against an older library too (before-and-after measurements) */
    size_t b = (size_t)n * 225;
    return TRAJ_NODES + (int)(b / sizeof(sc_traj_node)) + 1;
}

/* the solution of the last run, printed with the times: a faster kernel
 * must give the same biases */
static sc_est_result g_last;

/* the median CPU time of the last median_* call's runs, s: on a loaded
 * machine the wall clock counts the time the thread waited for a core */
static double g_cpu;

/* 1: estimate dT too (prior 0 +- 1 ms) */
static int g_dt;

static void
est_config(scenario *s, sc_est_config *ec)
{
    scenario_est_config(s, ec);
    if (g_dt) {
        ec->estimate_dt = 1;
        ec->prior[3] = 0.0;
        ec->prior_sigma[3] = 1e-3;
    }
}

static double
cpu_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the medians of wall[] and cpu[] (sorted in place) */
static double
medians(double *wall, double *cpu, int runs)
{
    qsort(wall, (size_t)runs, sizeof(*wall), bench_cmp_double);
    qsort(cpu, (size_t)runs, sizeof(*cpu), bench_cmp_double);
    g_cpu = cpu[runs / 2];
    return wall[runs / 2];
}

static double
median_solve(scenario *s, int runs, int *n_obs, int *iters)
{
    double *t = malloc((size_t)runs * sizeof(*t)), *tc = malloc((size_t)runs * sizeof(*tc));
    double med;
    sc_est_config ec;
    sc_est_result r;
    sc_traj_node *nodes;
    int first, n, k, cap;
    bench_central_600s(s->obs, s->n, &first, &n);
    est_config(s, &ec);
    cap = work_nodes(n);
    nodes = malloc((size_t)cap * sizeof(*nodes));
    if (!t || !tc || !nodes) {
        fprintf(stderr, "bench_solve: out of memory\n");
        exit(1);
    }
    for (k = 0; k < runs; k++) {
        double t0 = bench_now_s(), c0 = cpu_now_s();
        if (sc_estimate(&ec, &s->st, &s->fr_est, s->obs + first, n, NULL, nodes, cap,
                        NULL, &r) != SC_OK) {
            fprintf(stderr, "bench_solve: solve failed: %s\n", r.why);
            exit(1);
        }
        t[k] = bench_now_s() - t0;
        tc[k] = cpu_now_s() - c0;
    }
    med = medians(t, tc, runs);
    free(t);
    free(tc);
    free(nodes);
    *n_obs = n;
    *iters = r.iterations;
    g_last = r;
    return med;
}

/* the same 10 minutes as normal points (sc_pass_solve, no preprocessing,
 * 1 s bins): the median time, points and iterations of the last run */
static double
median_npoint(scenario *s, int runs, int *n_np, int *iters)
{
    double *t = malloc((size_t)runs * sizeof(*t)), *tc = malloc((size_t)runs * sizeof(*tc));
    double med;
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result r;
    size_t size;
    void *work;
    int first, n, k;
    bench_central_600s(s->obs, s->n, &first, &n);
    est_config(s, &ec);
    sc_pass_defaults(&pc);
    pc.prep_enable = 0;
    pc.npoint_min_obs = 0;
    size = sc_pass_work_size(&pc, &ec, s->obs + first, n);
    work = malloc(size);
    if (!t || !tc || !work) {
        fprintf(stderr, "bench_solve: out of memory\n");
        exit(1);
    }
    for (k = 0; k < runs; k++) {
        double t0 = bench_now_s(), c0 = cpu_now_s();
        if (sc_pass_solve(&pc, &ec, &s->st, &s->fr_est, s->obs + first, n, work, size, &r)
            != SC_OK) {
            fprintf(stderr, "bench_solve: normal-point solve failed: %s\n", r.why);
            exit(1);
        }
        t[k] = bench_now_s() - t0;
        tc[k] = cpu_now_s() - c0;
    }
    med = medians(t, tc, runs);
    free(t);
    free(tc);
    free(work);
    *n_np = r.n_np;
    *iters = r.est.iterations;
    g_last = r.est;
    return med;
}

/* R0, A0, E0 and their sigmas of the last solve (m, mrad) */
static void
print_biases(const char *what)
{
    printf("    %-10s R0 %.9f +- %.9f m  A0 %.12f +- %.12f mrad  E0 %.12f +- %.12f mrad\n",
           what, g_last.bias[0], g_last.sigma[6], g_last.bias[1] * 1e3, g_last.sigma[7] * 1e3,
           g_last.bias[2] * 1e3, g_last.sigma[8] * 1e3);
    if (g_last.np > 9)
        printf("    %-10s dT %.12f +- %.12f ms\n", "", g_last.bias[3] * 1e3,
               g_last.sigma[9] * 1e3);
}

static void
setup(scenario *s, int gravity, int sun_moon, double rate_hz, int noise)
{
    scenario_defaults(s);
    s->gravity = gravity;
    s->sun_moon = sun_moon;
    s->rate_hz = rate_hz;
    s->bias[0] = 210.0;
    s->bias[1] = 11e-3;
    s->bias[2] = -21e-3;
    s->sigma[0] = noise ? 5.0 : 0.0;
    s->sigma[1] = s->sigma[2] = noise ? 0.14e-3 : 0.0;
    if (scenario_run(s) != SC_OK) {
        fprintf(stderr, "bench_solve: simulation failed\n");
        exit(1);
    }
}

/* one model's rows: full rate (noisy and noise-free) and normal points */
static void
model_rows(const char *name, int gravity, int sun_moon, int runs)
{
    static scenario s;
    char label[64];
    int n, it, noise;
    double t;
    for (noise = 1; noise >= 0; noise--) {
        setup(&s, gravity, sun_moon, 20.0, noise);
        t = median_solve(&s, noise ? runs : 1, &n, &it);
        if (noise) {
            snprintf(label, sizeof label, "20 Hz, 10 min, %s, light time", name);
            printf("%-46s %6d obs %3d iter %9.2f ms  %6.3f us/obs  (CPU %.2f ms)\n", label, n,
                   it, t * 1e3, t / n * 1e6, g_cpu * 1e3);
        }
        print_biases(noise ? "noisy" : "noise-free");
        t = median_npoint(&s, noise ? runs : 1, &n, &it);
        if (noise)
            printf("%-46s %6d pts %3d iter %9.2f ms                   (CPU %.2f ms)\n",
                   "  the same as 1 s normal points", n, it, t * 1e3, g_cpu * 1e3);
        print_biases(noise ? "np noisy" : "np n-free");
        scenario_free(&s);
    }
}

int
main(int argc, char **argv)
{
    static scenario s;
    static const double rates[3] = {1000.0 / 600.0, 10000.0 / 600.0, 100000.0 / 600.0};
    int runs = argc > 1 ? atoi(argv[1]) : 21, quick = argc > 2, n, it, k;
    g_dt = argc > 3 && !strcmp(argv[3], "dt");
    double t;
    if (runs < 1)
        runs = 1;
    printf("selfcal %s bench_solve: full single-arc solve, median of %d runs, wall clock\n",
           sc_version(), runs);
    model_rows("J2..J6", MODELS_ZONAL6, 0, runs);
    model_rows("20x20+Sun+Moon", MODELS_FIELD20, 1, runs);
    for (k = 0; k < 3 && !quick; k++) {
        setup(&s, MODELS_ZONAL6, 0, rates[k], 1);
        t = median_solve(&s, runs > 5 ? runs / 2 + 1 : runs, &n, &it);
        printf("%-46s %6d obs %3d iter %9.2f ms  %6.3f us/obs  (CPU %.2f ms)\n",
               "scaling, J2..J6, light time", n, it, t * 1e3, t / n * 1e6, g_cpu * 1e3);
        scenario_free(&s);
    }
    return 0;
}
