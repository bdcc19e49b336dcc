/*
 * bench_campaign.c - the campaign solve on a simulated campaign
 * (tools/common/campscen.h): the time to solve it on one core, the cost
 * per added pass in a rolling update, and the recovered terms against
 * the truth.
 *
 *   bench_campaign [DAYS [SATS [SEED]]]     (default 7 3 1)
 */
#define _POSIX_C_SOURCE 200809L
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
