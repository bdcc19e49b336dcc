/*
 * campmc.h - Monte Carlo of the campaign solve on a simulated campaign
 * (campscen.h): one simulation, then runs of noise seeds; per term the
 * sample mean and standard deviation of the estimates against the mean
 * formal and consider sigmas.  Used by tools/selfcal-campmc and
 * tests/test_campmc.c.
 */
#ifndef SELFCAL_TOOLS_CAMPMC_H
#define SELFCAL_TOOLS_CAMPMC_H

#include <stdio.h>

#include "campscen.h"

typedef struct {
    int runs, failed;
    unsigned long seed0;
    int n_est;                        /* runs where the term was estimated */
    double mean_err[SC_CT_N];         /* sample mean of estimate - truth */
    double sd[SC_CT_N];               /* sample standard deviation */
    double sigma[SC_CT_N];            /* mean formal sigma */
    double sigma_consider[SC_CT_N];   /* mean consider sigma */
    int estimated[SC_CT_N];           /* runs with the term estimated */
    int within3[SC_CT_N];             /* runs within 3 formal sigma */
    double seconds;                   /* wall time of the solves */
} campmc_result;

/* run `runs` solves of cs (built) with seeds seed0, seed0 + 1, ...;
 * progress (may be NULL) is called after each run; returns an sc_status
 * (runs that fail are counted in failed, not fatal) */
int campmc_run(campscen *cs, const sc_camp_config *c, const sc_camp_radar *r, int runs,
               unsigned long seed0, void (*progress)(int done, int runs),
               campmc_result *out);

/* when set (non-NULL), campmc_run prints one line per run to it: seed,
 * status, iterations, clusters, links split, each term's error / sigma */
extern FILE *campmc_trace;

#endif
