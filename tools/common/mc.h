/*
 * mc.h - seeded Monte Carlo of the single-arc estimator on the seed's
 * scenario (scenario.h): simulate the pass once without noise, then for
 * each run add white Gaussian noise (GSL mt19937 seeded seed0 + run, three
 * draws per sample in the order range, az, el: the simulator's own
 * recipe), estimate, and compare with the truth.
 */
#ifndef SELFCAL_TOOLS_MC_H
#define SELFCAL_TOOLS_MC_H

#include <stdio.h>

#include "scenario.h"

typedef struct {
    int runs;
    unsigned long seed0;
    double sigma[3];          /* noise and weights: m, rad, rad */
} mc_config;

typedef struct {
    int n_ok, n_fail;         /* converged runs / runs that failed */
    double mean_err[3];       /* mean of (estimate - truth), m, rad, rad */
    double std_err[3];        /* sample standard deviation of the error */
    double mean_sigma[3];     /* mean formal sigma */
    double nees_mean;         /* mean of e' P^-1 e over the bias triple */
    double nees_frac_95;      /* fraction above chi2(3)'s 95% point 7.8147 */
    double ks_d;              /* Kolmogorov-Smirnov D of NEES vs chi2(3) */
    double mean_iter;
} mc_summary;

/* run it; per_run (may be NULL) gets one CSV line per run.  sc_status */
int mc_run(scenario *sc, const mc_config *mc, mc_summary *out, FILE *per_run,
           void (*progress)(int done, int runs));

#endif
