/*
 * bench_campaign.c - the campaign solve on a simulated campaign
 * (tools/common/campscen.h): the time to solve it on one core, the cost
 * per added pass in a rolling update, and the recovered terms against
 * the truth.
 *
 *   bench_campaign [DAYS [SATS [SEED]]]     (default 7 3 1)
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
