/*
 * benchutil.h - what the benchmark programs share: a monotonic clock, a
 * comparison for medians, and the central 10 minutes of a pass.
 */
#ifndef SELFCAL_BENCHUTIL_H
#define SELFCAL_BENCHUTIL_H

#include <time.h>

#include "selfcal/obsmodel.h"

static inline double
bench_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* qsort comparison of doubles */
static inline int
bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* obs[*first .. *first + *n - 1]: the 600 s around the middle of a pass */
static inline void
bench_central_600s(const sc_obs *obs, int n_obs, int *first, int *n)
{
    double mid = 0.5 * sc_time_diff(obs[n_obs - 1].t, obs[0].t);
    int j, a = -1, b = 0;
    for (j = 0; j < n_obs; j++) {
        double t = sc_time_diff(obs[j].t, obs[0].t) - mid;
        if (t >= -300.0 && t < 300.0) {
            if (a < 0)
                a = j;
            b = j;
        }
    }
    *first = a;
    *n = b - a + 1;
}

#endif
