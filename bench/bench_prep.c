/*
 * bench_prep.c - cost of the preprocessing pipeline (lib/prep.c, every
 * step on, the ray-traced refraction table built each run) against the
 * single-arc solve, on the seed's scenario: the central 10 minutes of the
 * 70-degree pass at 20 Hz (12,000 observations, bench_solve's case 1), and
 * the scaling at 3k, 12k, 48k observations (5, 20, 80 Hz).
 * The requirement (issue 4): the pipeline at most 20 % of the solve.
 * Wall clock, one thread, median of RUNS.  Usage: bench_prep [RUNS] (21)
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "models.h"
#include "benchutil.h"
#include "scenario.h"
#include "selfcal/prep.h"

#define NODES 4096

static sc_traj_node nodes[NODES];

typedef struct {
    sc_obs *obs;
    sc_prep_work w;
} bench_mem;

static void
alloc_mem(bench_mem *m, int n)
{
    m->obs = malloc((size_t)n * sizeof *m->obs);
    m->w.cap = n;
    m->w.t = malloc((size_t)n * sizeof(double));
    m->w.fit = malloc((size_t)n * sizeof(double));
    m->w.scratch = malloc((size_t)n * sizeof(double));
    m->w.mark = malloc((size_t)n);
    m->w.table = malloc(sizeof *m->w.table);
    if (!m->obs || !m->w.t || !m->w.fit || !m->w.scratch || !m->w.mark || !m->w.table) {
        fprintf(stderr, "bench_prep: out of memory\n");
        exit(1);
    }
}

static void
free_mem(bench_mem *m)
{
    free(m->obs);
    free(m->w.t);
    free(m->w.fit);
    free(m->w.scratch);
    free(m->w.mark);
    free(m->w.table);
}

/* median pipeline time on a fresh copy of the pass each run */
static double
median_prep(const scenario *s, int first, int n, int runs, sc_prep_stats *st)
{
    double *t = malloc((size_t)runs * sizeof(*t)), med;
    sc_prep_config pc;
    bench_mem m;
    int k;
    alloc_mem(&m, n);
    sc_prep_defaults(&pc);
    pc.refr.enable = 1;
    for (k = 0; k < runs; k++) {
        double t0;
        memcpy(m.obs, s->obs + first, (size_t)n * sizeof *m.obs);
        t0 = bench_now_s();
        if (sc_prep_run(&pc, m.obs, n, &m.w, st) != SC_OK) {
            fprintf(stderr, "bench_prep: pipeline failed\n");
            exit(1);
        }
        t[k] = bench_now_s() - t0;
    }
    qsort(t, (size_t)runs, sizeof(*t), bench_cmp_double);
    med = t[runs / 2];
    free(t);
    free_mem(&m);
    return med;
}

static double
median_solve(const scenario *s, int first, int n, int runs)
{
    double *t = malloc((size_t)runs * sizeof(*t)), med;
    sc_est_config ec;
    sc_est_result r;
    int k;
    scenario_est_config(s, &ec);
    for (k = 0; k < runs; k++) {
        double t0 = bench_now_s();
        if (sc_estimate(&ec, &s->st, &s->fr_est, s->obs + first, n, NULL, nodes, NODES,
                        NULL, &r) != SC_OK) {
            fprintf(stderr, "bench_prep: solve failed: %s\n", r.why);
            exit(1);
        }
        t[k] = bench_now_s() - t0;
    }
    qsort(t, (size_t)runs, sizeof(*t), bench_cmp_double);
    med = t[runs / 2];
    free(t);
    return med;
}

static void
setup(scenario *s, double rate_hz)
{
    scenario_defaults(s);
    s->gravity = MODELS_ZONAL6;
    s->rate_hz = rate_hz;
    s->bias[0] = 210.0;
    s->bias[1] = 11e-3;
    s->bias[2] = -21e-3;
    s->sigma[0] = 5.0;
    s->sigma[1] = s->sigma[2] = 0.14e-3;
    if (scenario_run(s) != SC_OK) {
        fprintf(stderr, "bench_prep: simulation failed\n");
        exit(1);
    }
}

int
main(int argc, char **argv)
{
    static scenario s;
    static const double rates[3] = {5.0, 20.0, 80.0};
    int runs = argc > 1 ? atoi(argv[1]) : 21, first, n, k;
    sc_prep_stats st;
    double tp, ts;
    if (runs < 1)
        runs = 1;
    printf("selfcal %s bench_prep: preprocessing pipeline (all steps, ray-traced refraction\n"
           "table built per run) vs the single-arc solve, median of %d runs, wall clock\n",
           sc_version(), runs);
    setup(&s, 20.0);
    bench_central_600s(s.obs, s.n, &first, &n);
    tp = median_prep(&s, first, n, runs, &st);
    ts = median_solve(&s, first, n, runs);
    printf("%-40s %6d obs  pipeline %7.2f ms (%.3f us/obs)  solve %7.2f ms  ratio %.1f %%\n",
           "20 Hz, 10 min, J2..J6, light time", n, tp * 1e3, tp / n * 1e6, ts * 1e3,
           100.0 * tp / ts);
    scenario_free(&s);
    for (k = 0; k < 3; k++) {
        setup(&s, rates[k]);
        bench_central_600s(s.obs, s.n, &first, &n);
        tp = median_prep(&s, first, n, runs, &st);
        printf("%-40s %6d obs  pipeline %7.2f ms (%.3f us/obs)\n", "scaling", n, tp * 1e3,
               tp / n * 1e6);
        scenario_free(&s);
    }
    return 0;
}
