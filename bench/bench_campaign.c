/*
 * bench_campaign.c - the campaign solve on a simulated campaign
 * (tools/common/campscen.h): the time to solve it on one core, the cost
 * per added pass in a rolling update, and the recovered terms against
 * the truth.
 *
 *   bench_campaign [DAYS [SATS [SEED]]]     (default 7 3 1)
 *   bench_campaign rolling [DAYS [N [DEG [GRAD]]]] (default 3 8 20 0): the
 *       campaign grown a pass at a time with the cache (sc_camp_update),
 *       the last N updates timed, then the difference to a solve without
 *       it; DEG 40: the 40x40 field in the estimate (the daemon's
 *       default); GRAD > 0: the gradient (the STM's) to that degree only
 *   bench_campaign geometry [DAYS]          (default 3): the same passes
 *       in subsets (northbound or southbound only, low or high only, one
 *       side of the zenith): which terms each geometry determines
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "benchutil.h"
#include "campscen.h"
#include "models.h"

static void
print_result(const campscen *cs, const sc_camp_result *res)
{
    int t;
    printf("clusters %d (links tested %d, split %d), iterations %d, sigma0^2 %.3f, rows %ld\n",
           res->n_clusters, res->n_links_tested, res->n_links_split, res->iterations,
           res->sigma0_sq, res->n_rows);
    for (t = 0; t < SC_CT_N; t++) {
        const sc_camp_term *tm = &res->term[0][t];
        const char *u;
        double s = sc_camp_term_unit_scale(t, &u);
        double dv = tm->value - cs->terms[t];
        printf("  %-5s %12.6f %-4s truth %10.6f  err %+9.6f  sigma %.6f consider %.6f  "
               "(%+.2f sigma)  alone %.3g vif %.3g  %s\n",
               sc_camp_term_name(t), tm->value * s, u, cs->terms[t] * s, dv * s, tm->sigma * s,
               tm->sigma_consider * s, tm->sigma > 0 ? dv / tm->sigma : 0.0,
               tm->sigma_alone * s, tm->vif, sc_camp_status_text(tm->status));
    }
}

/* pass properties from its samples: northbound (rises in the south
 * half), culminates east of the station, max elevation */
static void
pass_geometry(const cs_pass *p, int *north, int *east)
{
    int j, jm = 0;
    for (j = 0; j < p->n_raw; j++)
        if (p->clean[j].el_rad > p->clean[jm].el_rad)
            jm = j;
    *north = cos(p->clean[0].az_rad) < cos(p->clean[p->n_raw - 1].az_rad);
    *east = sin(p->clean[jm].az_rad) > 0.0;
}

static int
geometry(double days)
{
    static campscen cs;
    static const char *const names[] = {"all passes", "northbound only", "southbound only",
                                        "max el < 40 deg", "max el >= 40 deg",
                                        "culminating east", "culminating west"};
    sc_camp_pass sub[CS_MAX_PASS];
    sc_camp_config c;
    sc_camp_radar r;
    int set, k, t, st;
    cs_defaults(&cs);
    cs.days = days;
    if ((st = cs_build(&cs)) < 0 || (st = cs_noise(&cs, 1)) < 0)
        return 1;
    cs_camp_setup(&cs, &c, &r);
    printf("%.0f days, 3 satellites, %d passes; sigma of each term (mrad; R0 m, RS ppm), "
           "'held' when the gate holds it\n%-18s %3s", days, cs.n_pass, "geometry", "n");
    for (t = 0; t <= SC_CT_RS; t++)
        printf(" %8s", sc_camp_term_name(t));
    printf("\n");
    for (set = 0; set < 7; set++) {
        sc_camp_result res;
        size_t size;
        void *buf;
        int n = 0;
        for (k = 0; k < cs.n_pass; k++) {
            int north, east, take;
            double me = cs.pass[k].max_el_rad / SC_DEG_RAD;
            pass_geometry(&cs.pass[k], &north, &east);
            take = set == 0 || (set == 1 && north) || (set == 2 && !north) ||
                   (set == 3 && me < 40.0) || (set == 4 && me >= 40.0) || (set == 5 && east) ||
                   (set == 6 && !east);
            if (take)
                sub[n++] = cs.cp[k];
        }
        size = sc_camp_work_size(&c, sub, n, 1);
        buf = malloc(size);
        st = sc_camp_solve(&c, &r, 1, sub, n, buf, size, &res);
        printf("%-18s %3d", names[set], n);
        for (t = 0; t <= SC_CT_RS; t++) {
            const sc_camp_term *tm = &res.term[0][t];
            if (st < 0 && st != SC_ENOCONV)
                printf(" %8s", "fail");
            else if (tm->status != SC_CAMP_ESTIMATED)
                printf(" %8s", "held");
            else
                printf(" %8.4f", tm->sigma * sc_camp_term_unit_scale(t, NULL));
        }
        printf("%s\n", st == SC_ENOCONV ? "  (not converged)" : "");
        fflush(stdout);
        free(buf);
    }
    cs_free(&cs);
    return 0;
}

/* the passes in time order of their first tag */
static void
time_order(const campscen *cs, int *ord)
{
    int i, j;
    for (i = 0; i < cs->n_pass; i++)
        ord[i] = i;
    for (i = 1; i < cs->n_pass; i++) {
        int v = ord[i];
        for (j = i; j > 0 && sc_time_diff(cs->cp[ord[j - 1]].obs[0].t, cs->cp[v].obs[0].t) > 0;
             j--)
            ord[j] = ord[j - 1];
        ord[j] = v;
    }
}

/*
 * rolling: the campaign grown a pass at a time in time order, as the
 * daemon does at every pass end, each update with the cache of the one
 * before (sc_camp_update); the last N updates timed; then the full
 * campaign solved without the cache, and the difference of every term in
 * its sigma.
 */
static int
rolling(double days, int n_upd, int deg, int grad)
{
    static campscen cs;
    static sc_camp_lin lin[128];
    sc_camp_pass sub[CS_MAX_PASS];
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_result res, full;
    sc_camp_cache cache;
    int ord[CS_MAX_PASS], n, k, t, st = SC_OK;
    size_t size;
    void *buf, *buf2;
    double worst = 0.0, worst_s = 0.0, t0, t1;
    cs_defaults(&cs);
    cs.days = days;
    if (deg == 40)
        cs.est_gravity = MODELS_FIELD40;
    if ((st = cs_build(&cs)) < 0 || (st = cs_noise(&cs, 1)) < 0)
        return 1;
    cs_camp_setup(&cs, &c, &r);
    cs.fm_est.grad_nmax = grad;
    time_order(&cs, ord);
    for (k = 0; k < cs.n_pass; k++)
        sub[k] = cs.cp[ord[k]];
    sc_camp_cache_init(&cache, lin, 128);
    size = sc_camp_work_size(&c, sub, cs.n_pass, 1);
    buf = malloc(size);
    buf2 = malloc(size);
    if (!buf || !buf2)
        return 1;
    printf("%.0f days, %d passes, %dx%d (gradient %d); updates with the cache (%.1f MB for 128 "
           "clusters)\n", days, cs.n_pass, deg, deg, grad > 0 ? grad : deg,
           (double)sizeof(lin) / 1e6);
    for (n = cs.n_pass - n_upd; n <= cs.n_pass; n++) {
        t0 = bench_now_s();
        st = sc_camp_update(&c, &r, 1, sub, n, buf, size, &cache, &res);
        t1 = bench_now_s();
        printf("  %2d passes: %-8s %8.1f ms  clusters %2d: reused %2d, warm %d, cold %d, "
               "stale %d, not kept %d; iterations %d\n", n, sc_strerror(st), 1e3 * (t1 - t0),
               res.n_clusters, cache.n_reused, cache.n_warm, cache.n_cold, cache.n_stale,
               cache.n_not_kept, res.iterations);
        if (st < 0 && st != SC_ENOCONV)
            return 1;
    }
    t0 = bench_now_s();
    st = sc_camp_solve(&c, &r, 1, sub, cs.n_pass, buf2, size, &full);
    t1 = bench_now_s();
    printf("  the same %d passes without the cache: %s %.1f ms, iterations %d\n", cs.n_pass,
           sc_strerror(st), 1e3 * (t1 - t0), full.iterations);
    for (t = 0; t < SC_CT_N; t++) {
        const sc_camp_term *a = &res.term[0][t], *b = &full.term[0][t];
        double dv, ds;
        if (b->status != SC_CAMP_ESTIMATED)
            continue;
        dv = (a->value - b->value) / b->sigma;
        ds = a->sigma / b->sigma - 1.0;
        printf("  %-5s full %+.9e sigma %.6e; incremental - full %+.2e sigma, sigma ratio - 1 "
               "%+.2e%s\n", sc_camp_term_name(t), b->value, b->sigma, dv, ds,
               a->status != b->status ? " (status differs)" : "");
        worst = fmax(worst, fabs(dv));
        worst_s = fmax(worst_s, fabs(ds));
    }
    printf("  largest: %.2e sigma in value, %.2e in sigma\n", worst, worst_s);
    free(buf);
    free(buf2);
    cs_free(&cs);
    return 0;
}

int
main(int argc, char **argv)
{
    static campscen cs;
    sc_camp_config c;
    sc_camp_radar r;
    sc_camp_result res;
    double days = argc > 1 ? atof(argv[1]) : 7.0, t0, t1;
    int sats = argc > 2 ? atoi(argv[2]) : 3, st, k;
    unsigned long seed = argc > 3 ? strtoul(argv[3], NULL, 10) : 1;
    size_t size;
    void *buf;
    sc_gsl_quiet();
    if (argc > 1 && strcmp(argv[1], "geometry") == 0)
        return geometry(argc > 2 ? atof(argv[2]) : 3.0);
    if (argc > 1 && strcmp(argv[1], "rolling") == 0)
        return rolling(argc > 2 ? atof(argv[2]) : 3.0, argc > 3 ? atoi(argv[3]) : 8,
                       argc > 4 ? atoi(argv[4]) : 20, argc > 5 ? atoi(argv[5]) : 0);
    cs_defaults(&cs);
    cs.days = days;
    cs.n_sats = sats;
    if ((st = cs_build(&cs)) < 0 || (st = cs_noise(&cs, seed)) < 0) {
        fprintf(stderr, "scenario: %s\n", sc_strerror(st));
        return 1;
    }
    printf("%d passes simulated in %.1f s CPU\n", cs.n_pass, cs.sim_seconds);
    for (k = 0; k < cs.n_pass; k++)
        printf("  pass %2d sat %d: %d samples, %d normal points, max el %.1f deg\n", k,
               cs.pass[k].sat, cs.pass[k].n_raw, cs.pass[k].n_np,
               cs.pass[k].max_el_rad / SC_DEG_RAD);
    cs_camp_setup(&cs, &c, &r);
    size = sc_camp_work_size(&c, cs.cp, cs.n_pass, 1);
    buf = malloc(size);
    printf("workspace %.1f MB\n", (double)size / 1e6);
    t0 = bench_now_s();
    st = sc_camp_solve(&c, &r, 1, cs.cp, cs.n_pass, buf, size, &res);
    t1 = bench_now_s();
    printf("solve: %s (%s) in %.3f s\n", sc_strerror(st), res.why, t1 - t0);
    print_result(&cs, &res);
    for (k = 0; k < res.n_clusters; k++) {
        const sc_camp_cluster *cl = &res.cluster[k];
        printf("  cluster %2d sat %d: %d passes, %.2f revs, nx %d, link %d stat %.1f / %.1f "
               "(dof %d)%s\n", k, cl->target, cl->n_pass, cl->revs, cl->nx, cl->link,
               cl->link_chi2, cl->link_limit, cl->link_dof, cl->from_split ? " split" : "");
    }
    free(buf);
    cs_free(&cs);
    return st < 0 && st != SC_ENOCONV;
}
