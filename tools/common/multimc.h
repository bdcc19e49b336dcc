/*
 * multimc.h - seeded Monte Carlo of the joint estimator (multiarc.h) on a
 * multi-pass / multi-satellite / multi-radar scenario (multiscen.h): the
 * scenario is simulated once without noise, then run k adds white
 * Gaussian noise (ms_noise, seed seed0 + k), solves, and compares each
 * estimated bias with the truth.
 */
#ifndef SELFCAL_TOOLS_MULTIMC_H
#define SELFCAL_TOOLS_MULTIMC_H

#include <stdio.h>

#include "multiscen.h"

typedef struct {
    int n_ok, n_fail;
    int estimated[MS_MAX_RADARS][4];      /* 1 where the bias is estimated */
    double mean_err[MS_MAX_RADARS][4];    /* estimate - truth: m, rad, rad, s */
    double std_err[MS_MAX_RADARS][4];     /* sample standard deviation */
    double mean_sigma[MS_MAX_RADARS][4];  /* mean formal sigma */
    double mean_corr[MS_MAX_RADARS][4];   /* mean bias-orbit correlation */
    double mean_iter, mean_s0sq;
    double sec_per_run;                   /* CPU seconds per solve */
    int first_fail_status;
    const char *first_fail_why;
} mmc_summary;

/* run `runs` solves; per_run (may be NULL) gets one CSV line each.
 * Returns an sc_status (SC_ENODATA when fewer than 2 runs converged). */
int mmc_run(multiscen *ms, int runs, unsigned long seed0, mmc_summary *out, FILE *per_run,
            void (*progress)(int done, int runs));

#endif
