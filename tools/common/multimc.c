/* multimc.c - see multimc.h */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "multimc.h"

#define NODES 2048

typedef struct {
    double s1[MS_MAX_RADARS][4], s2[MS_MAX_RADARS][4], ss[MS_MAX_RADARS][4];
    double sc[MS_MAX_RADARS][4];
    double it, s0;
} sums;

static void
header(const multiscen *ms, FILE *f)
{
    static const char *const nm[4] = {"r0_m", "a0_rad", "e0_rad", "dt_s"};
    int q, i;
    fprintf(f, "run,status,iterations,sigma0_sq");
    for (q = 0; q < ms->n_radars; q++)
        for (i = 0; i < 4; i++)
            fprintf(f, ",err_%s_%d,sigma_%s_%d", nm[i], q, nm[i], q);
    fputc('\n', f);
}

static void
record(const multiscen *ms, const sc_ma_result *r, int run, int st, sums *s, FILE *f)
{
    int q, i;
    if (f)
        fprintf(f, "%d,%d,%d,%.6g", run, st, r->iterations, r->sigma0_sq);
    for (q = 0; q < ms->n_radars; q++)
        for (i = 0; i < 4; i++) {
            double e = r->p.bias[q][i] - ms->bias[q][i];
            if (st == SC_OK && r->bias_index[q][i] >= 0) {
                s->s1[q][i] += e;
                s->s2[q][i] += e * e;
                s->ss[q][i] += r->bias_sigma[q][i];
                s->sc[q][i] += r->bias_orbit_corr[q][i];
            }
            if (f)
                fprintf(f, ",%.9g,%.9g", e, r->bias_sigma[q][i]);
        }
    if (f)
        fputc('\n', f);
    if (st == SC_OK) {
        s->it += r->iterations;
        s->s0 += r->sigma0_sq;
    }
}

static void
summarise(const multiscen *ms, const sc_ma_result *last, const sums *s, mmc_summary *out)
{
    int n = out->n_ok, q, i;
    for (q = 0; q < ms->n_radars; q++)
        for (i = 0; i < 4; i++) {
            out->estimated[q][i] = last->bias_index[q][i] >= 0;
            if (!out->estimated[q][i] || n < 2)
                continue;
            out->mean_err[q][i] = s->s1[q][i] / n;
            out->std_err[q][i] = sqrt(fmax(0.0, (s->s2[q][i] - s->s1[q][i] * s->s1[q][i] / n)
                                           / (n - 1)));
            out->mean_sigma[q][i] = s->ss[q][i] / n;
            out->mean_corr[q][i] = s->sc[q][i] / n;
        }
    if (n > 0) {
        out->mean_iter = s->it / n;
        out->mean_s0sq = s->s0 / n;
    }
}

int
mmc_run(multiscen *ms, int runs, unsigned long seed0, mmc_summary *out, FILE *per_run,
        void (*progress)(int done, int runs))
{
    sc_traj_node *nodes = malloc(NODES * sizeof(*nodes));
    sc_ma_work *ws = malloc(sizeof(*ws));
    sc_ma_result *r = malloc(sizeof(*r)), *last = malloc(sizeof(*last));
    sums *s = calloc(1, sizeof(*s));
    double cpu = 0.0;
    int run, st = SC_OK;
    memset(out, 0, sizeof(*out));
    out->first_fail_why = "";
    if (!nodes || !ws || !r || !last || !s) {
        st = SC_EFULL;
        goto done;
    }
    memset(last, 0, sizeof(*last));
    if (per_run)
        header(ms, per_run);
    for (run = 0; run < runs; run++) {
        clock_t c0;
        int rs;
        ms_noise(ms, seed0 + (unsigned long)run);
        c0 = clock();
        rs = sc_ma_solve(&ms->pb, NULL, ws, nodes, NODES, r);
        cpu += (double)(clock() - c0) / CLOCKS_PER_SEC;
        record(ms, r, run, rs, s, per_run);
        if (progress)
            progress(run + 1, runs);
        if (rs == SC_OK) {
            out->n_ok++;
            *last = *r;
        } else if (out->n_fail++ == 0) {
            out->first_fail_status = rs;
            out->first_fail_why = r->why;
        }
    }
    summarise(ms, last, s, out);
    out->sec_per_run = runs > 0 ? cpu / runs : 0.0;
    st = out->n_ok > 1 ? SC_OK : SC_ENODATA;
done:
    free(nodes);
    free(ws);
    free(r);
    free(last);
    free(s);
    return st;
}
