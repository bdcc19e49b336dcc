/* mc.c - see mc.h */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "mc.h"

#define NODES 1024

/* e' P^-1 e for the bias triple (P = 3x3 block of the covariance) */
static double
nees3(const sc_est_result *r, const double e[3])
{
    sc_normal ne;
    double sol[SC_NP_MAX], v = 0.0;
    int i, k;
    sc_normal_reset(&ne, 3);
    for (i = 0; i < 3; i++) {
        for (k = 0; k <= i; k++)
            ne.n[i][k] = r->cov[6 + i][6 + k];
        ne.b[i] = e[i];
    }
    if (sc_normal_solve(&ne, 0.0, 0.0, sol, NULL, NULL) != SC_OK)
        return INFINITY;
    for (i = 0; i < 3; i++)
        v += e[i] * sol[i];
    return v;
}

static int
cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Kolmogorov-Smirnov statistic of the sample against chi2(3) */
static double
ks_chi2_3(double *v, int n)
{
    double d = 0.0;
    int i;
    qsort(v, (size_t)n, sizeof(*v), cmp_double);
    for (i = 0; i < n; i++) {
        double f = gsl_cdf_chisq_P(v[i], 3.0);
        double a = fabs(f - (double)i / n), b = fabs((double)(i + 1) / n - f);
        if (a > d) d = a;
        if (b > d) d = b;
    }
    return d;
}

static void
add_noise(const scenario *sc, const mc_config *mc, gsl_rng *rng, sc_obs *o)
{
    int j;
    for (j = 0; j < sc->n; j++) {
        o[j] = sc->obs[j];
        o[j].range_m += gsl_ran_gaussian(rng, mc->sigma[0]);
        o[j].az_rad += gsl_ran_gaussian(rng, mc->sigma[1]);
        o[j].el_rad += gsl_ran_gaussian(rng, mc->sigma[2]);
        /* keep the unit's convention: azimuth in [0, 2pi) */
        o[j].az_rad = sc_wrap_2pi(o[j].az_rad);
    }
}

int
mc_run(scenario *sc, const mc_config *mc, mc_summary *out, FILE *per_run,
       void (*progress)(int done, int runs))
{
    sc_traj_node *nodes = malloc(NODES * sizeof(*nodes));
    sc_obs *o = malloc((size_t)sc->n * sizeof(*o));
    double *nees = malloc((size_t)mc->runs * sizeof(*nees));
    double s1[3] = {0}, s2[3] = {0}, ss[3] = {0}, it = 0;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    sc_est_config ec;
    int run, i, n = 0;

    memset(out, 0, sizeof(*out));
    if (!nodes || !o || !nees || !rng) {
        free(nodes); free(o); free(nees);
        if (rng) gsl_rng_free(rng);
        return SC_EFULL;
    }
    scenario_est_config(sc, &ec);
    ec.sigma_range_m = mc->sigma[0];
    ec.sigma_az_rad = mc->sigma[1];
    ec.sigma_el_rad = mc->sigma[2];
    if (per_run)
        fprintf(per_run, "run,status,iterations,err_r0_m,err_a0_mrad,err_e0_mrad,"
                "sigma_r0_m,sigma_a0_mrad,sigma_e0_mrad,nees\n");
    for (run = 0; run < mc->runs; run++) {
        sc_est_result r;
        double e[3];
        int st;
        if (progress && run > 0)
            progress(run, mc->runs);
        gsl_rng_set(rng, mc->seed0 + (unsigned long)run);
        add_noise(sc, mc, rng, o);
        st = sc_estimate(&ec, &sc->st, &sc->fr_est, o, sc->n, NULL, nodes, NODES, NULL, &r);
        if (st != SC_OK) {
            out->n_fail++;
            if (per_run)
                fprintf(per_run, "%d,%d,%d,,,,,,,\n", run, st, r.iterations);
            continue;
        }
        for (i = 0; i < 3; i++) {
            e[i] = r.bias[i] - sc->bias[i];
            s1[i] += e[i];
            s2[i] += e[i] * e[i];
            ss[i] += r.sigma[6 + i];
        }
        nees[n++] = nees3(&r, e);
        it += r.iterations;
        if (per_run)
            fprintf(per_run, "%d,0,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g\n", run, r.iterations,
                    e[0], e[1] * 1e3, e[2] * 1e3, r.sigma[6], r.sigma[7] * 1e3,
                    r.sigma[8] * 1e3, nees[n - 1]);
    }
    if (progress)
        progress(mc->runs, mc->runs);
    out->n_ok = n;
    if (n > 1) {
        double above = 0, sum = 0;
        for (i = 0; i < 3; i++) {
            out->mean_err[i] = s1[i] / n;
            out->std_err[i] = sqrt((s2[i] - s1[i] * s1[i] / n) / (n - 1));
            out->mean_sigma[i] = ss[i] / n;
        }
        for (i = 0; i < n; i++) {
            sum += nees[i];
            above += nees[i] > 7.814727903251178;
        }
        out->nees_mean = sum / n;
        out->nees_frac_95 = above / n;
        out->ks_d = ks_chi2_3(nees, n);
        out->mean_iter = it / n;
    }
    free(nodes); free(o); free(nees);
    gsl_rng_free(rng);
    return n > 1 ? SC_OK : SC_ENODATA;
}
