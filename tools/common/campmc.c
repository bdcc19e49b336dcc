/* campmc.c - see campmc.h */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "campmc.h"

FILE *campmc_trace = NULL;

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int
campmc_run(campscen *cs, const sc_camp_config *c, const sc_camp_radar *r, int runs,
           unsigned long seed0, void (*progress)(int done, int runs), campmc_result *out)
{
    double sum[SC_CT_N] = {0}, sum2[SC_CT_N] = {0};
    size_t size;
    void *buf;
    int k, t, st;
    double t0 = now_s();
    memset(out, 0, sizeof(*out));
    out->runs = runs;
    out->seed0 = seed0;
    for (k = 0; k < runs; k++) {
        sc_camp_result res;
        if ((st = cs_noise(cs, seed0 + (unsigned long)k)) < 0)
            return st;
        size = sc_camp_work_size(c, cs->cp, cs->n_pass, 1);
        if (!size || !(buf = malloc(size)))
            return SC_EFULL;
        st = sc_camp_solve(c, r, 1, cs->cp, cs->n_pass, buf, size, &res);
        if (campmc_trace) {
            fprintf(campmc_trace, "run seed %lu: status %d, %d iterations, %d clusters, %d split:",
                    seed0 + (unsigned long)k, st, res.iterations, res.n_clusters,
                    res.n_links_split);
            for (t = 0; t < SC_CT_N; t++)
                if (res.term[0][t].status == SC_CAMP_ESTIMATED && res.term[0][t].sigma > 0.0)
                    fprintf(campmc_trace, " %s %+.2f", sc_camp_term_name(t),
                            (res.term[0][t].value - cs->terms[t]) / res.term[0][t].sigma);
            fputc('\n', campmc_trace);
        }
        if (st < 0) {
            out->failed++;
        } else {
            for (t = 0; t < SC_CT_N; t++) {
                const sc_camp_term *tm = &res.term[0][t];
                double e = tm->value - cs->terms[t];
                if (tm->status != SC_CAMP_ESTIMATED)
                    continue;
                out->estimated[t]++;
                sum[t] += e;
                sum2[t] += e * e;
                out->sigma[t] += tm->sigma;
                out->sigma_consider[t] += tm->sigma_consider;
                if (fabs(e) < 3.0 * tm->sigma)
                    out->within3[t]++;
            }
        }
        free(buf);
        if (progress)
            progress(k + 1, runs);
    }
    for (t = 0; t < SC_CT_N; t++) {
        int n = out->estimated[t];
        if (n < 1)
            continue;
        out->mean_err[t] = sum[t] / n;
        out->sd[t] = n > 1 ? sqrt((sum2[t] - sum[t] * sum[t] / n) / (n - 1)) : 0.0;
        out->sigma[t] /= n;
        out->sigma_consider[t] /= n;
    }
    out->seconds = now_s() - t0;
    return SC_OK;
}
