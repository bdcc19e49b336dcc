/*
 * pipeline.h - run the configured preprocessing (lib/prep.c) on a pass
 * read by the tools, keep the raw copy for the re-runs with the estimated
 * E0 and R0, and report each step's statistics (text and JSON).  Shared by
 * selfcal-replay and the daemon.  Tools code: prefix pipeline_.
 */
#ifndef SELFCAL_TOOLS_PIPELINE_H
#define SELFCAL_TOOLS_PIPELINE_H

#include <stdio.h>

#include "jsonw.h"
#include "prepconf.h"
#include "selfcal/estimate.h"
#include "selfcal/prep.h"

typedef struct {
    int n, cap;
    sc_obs *raw;              /* the observations as read */
    sc_prep_work w;           /* malloc'd work arrays and table */
    sc_prep_stats st;         /* of the last run */
    int rounds;               /* runs so far */
    double el_bias_rad, range_bias_m;  /* what the last run used */
} pipeline;

/* pipeline_init - keep a copy of obs[n] and allocate the work space.
 * Returns 0, -1 out of memory. */
int pipeline_init(pipeline *p, const sc_obs *obs, int n);
void pipeline_free(pipeline *p);

/*
 * pipeline_run - obs[0..n-1] = the raw copy preprocessed with pc, the
 * refraction and cut-off taken at el - el_bias_rad and range -
 * range_bias_m (the current estimates of E0 and R0).  Returns an sc_status.
 */
int pipeline_run(pipeline *p, const prepconf *pc, double el_bias_rad, double range_bias_m,
                 sc_obs *obs);

/*
 * pipeline_round_config - the preprocessing of round `round` (0 = the
 * first): pc's, with the refraction and cut-off at el - el_bias_rad and
 * range - range_bias_m, and in the first round, with the refraction on, the
 * solve's cut-off raised to pc->first_min_el_rad: until E0 is estimated
 * the bending of the lowest points is unknown by d(bending)/dE x E0 (2 mrad
 * at 5 deg for a 50 mrad E0, 0.2 mrad at 15 deg), and that error, pulled
 * along the A0 valley, can take the first solve hundreds of milliradians
 * away.
 */
void pipeline_round_config(const prepconf *pc, int round, double el_bias_rad,
                           double range_bias_m, sc_prep_config *c);

/*
 * pipeline_round_next - after a round's solve: 1 if another round is due
 * (fewer than pc->iterations rounds so far, and the solve did not
 * converge, or some bias moved by more than pc->round_tol_sigma formal
 * sigmas since the previous round, or this was the first), 0 if the rounds
 * are done (or the solve failed otherwise); after a converged round *ec is
 * set to start the next from its solution (warm_start, start_bias) and x0
 * to its state, after an unconverged one from the pass's own orbit.  prev is the previous round's result
 * (NULL after the first).  The recipe of selfcal-replay and selfcald.
 */
int pipeline_round_next(const prepconf *pc, int rounds_done, const sc_est_result *prev,
                        const sc_est_result *cur, int cur_status, sc_est_config *ec,
                        double x0[6]);

/* pipeline_print - the statistics as indented summary lines */
void pipeline_print(FILE *f, const pipeline *p, const prepconf *pc);

/* pipeline_json - the statistics as an object under key */
void pipeline_json(jsonw *w, const char *key, const pipeline *p, const prepconf *pc);

#endif
