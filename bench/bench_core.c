/*
 * bench_core.c - cost of the library's inner loops:
 *   - one force evaluation with partials (J2..J6, 20x20 field, + Sun/Moon);
 *   - one propagation step with the STM (RKF78; average over a pass);
 *   - one observation evaluation with light time and partials.
 * Prints microseconds per operation (wall clock, best of 5 repetitions).
 * Usage: bench_core [repetitions-scale]
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "selfcal/selfcal.h"

#define NODES 1024

static sc_traj_node nodes[NODES];
static sc_gravity_field field;

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
setup(sc_station *st, sc_iframe *fr, double x0[6])
{
    sc_epoch t0;
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD,
                             346.0 * SC_DEG_RAD, 90.0 * SC_DEG_RAD, 0.0};
    sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0);
    sc_station_init(st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    sc_iframe_init(fr, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -1000.0, 1000.0);
    sc_kepler_to_state(SC_WGS84_GM_M3_S2, &el, x0);
}

static void
bench_force(const char *name, const sc_force_model *fm, long n)
{
    double r[3] = {6.5e6, 1.9e6, 2.1e6}, v[3] = {-2400.0, -420.0, 7000.0};
    double a[3], dadr[3][3], dadv[3][3], best = 1e30, sink = 0;
    int rep;
    long i;
    for (rep = 0; rep < 5; rep++) {
        double t = now_s();
        for (i = 0; i < n; i++) {
            r[0] += 1e-3;
            sc_force_accel(fm, 1.0, r, v, a, dadr, dadv);
            sink += a[0];
        }
        t = (now_s() - t) / (double)n;
        if (t < best)
            best = t;
    }
    printf("%-44s %9.3f us\n", name, best * 1e6);
    (void)sink;
}

static double
bench_prop(const sc_force_model *fm, const double x0[6], int *steps)
{
    sc_prop_config pc;
    sc_traj tr;
    double best = 1e30;
    int rep;
    sc_prop_defaults(&pc);
    pc.with_stm = 1;
    for (rep = 0; rep < 5; rep++) {
        double t = now_s();
        sc_traj_init(&tr, nodes, NODES);
        if (sc_propagate(&pc, sc_force_accel_cb, (void *)fm, x0, 0.0, -400.0, 400.0, &tr) < 0)
            return -1;
        t = now_s() - t;
        if (t < best)
            best = t;
        *steps = tr.n - 1;
    }
    return best;
}

int
main(int argc, char **argv)
{
    long scale = argc > 1 ? atol(argv[1]) : 1;
    sc_station st;
    sc_iframe fr;
    sc_force_model zon, fld, fld_sm, f40, f40g;
    sc_obs_config oc;
    sc_traj tr;
    sc_prop_config pc;
    double x0[6], best = 1e30, t;
    int steps = 0, rep, i;
    setup(&st, &fr, x0);
    sc_gravity_field_eigen6s(&field, 40);
    sc_force_defaults(&zon);
    zon.kind = SC_GRAV_ZONAL;
    zon.zonal_nmax = 6;
    zon.frame = &fr;
    sc_force_init(&zon, -1000.0, 1000.0);
    fld = zon;
    fld.kind = SC_GRAV_FIELD;
    fld.field = &field;
    fld.field_nmax = fld.field_mmax = 20;
    sc_force_init(&fld, -1000.0, 1000.0);
    fld_sm = fld;
    fld_sm.third_body = SC_THIRD_SUN | SC_THIRD_MOON;
    sc_force_init(&fld_sm, -1000.0, 1000.0);
    /* the campaign's model: 40x40, its gradient (the STM's) to degree 12 */
    f40 = fld;
    f40.field_nmax = f40.field_mmax = 40;
    sc_force_init(&f40, -1000.0, 1000.0);
    f40g = f40;
    f40g.grad_nmax = 12;
    sc_force_init(&f40g, -1000.0, 1000.0);

    printf("selfcal %s bench_core (wall clock, best of 5)\n", sc_version());
    bench_force("force J2..J6 + partials", &zon, 200000 * scale);
    bench_force("force 20x20 field + partials", &fld, 20000 * scale);
    bench_force("force 20x20 + Sun + Moon + partials", &fld_sm, 20000 * scale);
    bench_force("force 40x40 + partials", &f40, 5000 * scale);
    bench_force("force 40x40, partials to degree 12", &f40g, 5000 * scale);

    t = bench_prop(&zon, x0, &steps);
    printf("%-44s %9.3f us  (%d steps over 800 s)\n", "RKF78 step with STM, J2..J6", t / steps * 1e6, steps);
    t = bench_prop(&fld_sm, x0, &steps);
    printf("%-44s %9.3f us  (%d steps over 800 s)\n", "RKF78 step with STM, 20x20 + Sun + Moon", t / steps * 1e6, steps);

    sc_prop_defaults(&pc);
    sc_traj_init(&tr, nodes, NODES);
    sc_propagate(&pc, sc_force_accel_cb, &fld_sm, x0, 0.0, -400.0, 400.0, &tr);
    sc_obs_defaults(&oc);
    for (rep = 0; rep < 5; rep++) {
        long n = 20000 * scale;
        double sink = 0;
        t = now_s();
        for (i = 0; i < n; i++) {
            sc_obs_pred p;
            sc_obs_predict(&oc, &st, &fr, &tr, -300.0 + 600.0 * (double)i / (double)n, 1, &p);
            sink += p.range_m;
        }
        t = (now_s() - t) / (double)n;
        if (t < best)
            best = t;
        (void)sink;
    }
    printf("%-44s %9.3f us\n", "observation + light time + partials", best * 1e6);
    return 0;
}
