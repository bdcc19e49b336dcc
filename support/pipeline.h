/*
 * pipeline.h - the preprocessing configuration (prepconf) as the pass
 * solve's (selfcal/passsolve.h: sc_pass_solve runs the recipe), and the
 * statistics it returns as text and JSON.  Shared by selfcal-replay and
 * the daemon.  Support code: prefix pipeline_.
 */
#ifndef SELFCAL_TOOLS_PIPELINE_H
#define SELFCAL_TOOLS_PIPELINE_H

#include <stdio.h>

#include "jsonw.h"
#include "prepconf.h"
#include "selfcal/estimate.h"
#include "selfcal/passsolve.h"
#include "selfcal/prep.h"

/*
 * pipeline_pass_config - the recipe's part of the configuration file:
 * c->prep_enable = 1, the steps, [pipeline] iterations, round_tol_sigma
 * and first_round_min_el_deg.  The normal points are not touched (the
 * caller's: selfcald's [estimator], selfcal-replay's --normal-points);
 * call sc_pass_defaults first.
 */
void pipeline_pass_config(const prepconf *pc, sc_pass_config *c);

/* pipeline_print_result - the statistics of sc_pass_solve's last round as
 * indented summary lines; c the configuration it was given */
void pipeline_print_result(FILE *f, const sc_pass_result *r, const sc_pass_config *c);

/* pipeline_json_result - the same as an object under key */
void pipeline_json_result(jsonw *w, const char *key, const sc_pass_result *r,
                          const sc_pass_config *c);

/* pipeline_print_npoints - the normal points of sc_pass_solve's last
 * round (r->n_np > 0) from `samples` samples, one line */
void pipeline_print_npoints(FILE *f, const sc_pass_result *r, const sc_pass_config *c,
                            long samples);

/* pipeline_json_npoints - the same as the object "normal_points"
 * ({"enabled": false} when the pass was solved from every sample) */
void pipeline_json_npoints(jsonw *w, const sc_pass_result *r, const sc_pass_config *c,
                           long samples);

/*
 * ---- the rounds stepped by the caller -------------------------------
 * For tests/test_convergence_grid.c until it calls sc_pass_solve; no
 * recipe here: what a round runs and whether another is due are
 * sc_pass_round_config's and sc_pass_round_next's (lib/passsolve.c).
 */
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

/* pipeline_run - obs[0..n-1] = the raw copy preprocessed as round
 * p->rounds (sc_pass_round_config) at E0 el_bias_rad and R0 range_bias_m.
 * Returns an sc_status. */
int pipeline_run(pipeline *p, const prepconf *pc, double el_bias_rad, double range_bias_m,
                 sc_obs *obs);

/* pipeline_round_next - sc_pass_round_next with pc's rounds and tolerance */
int pipeline_round_next(const prepconf *pc, int rounds_done, const sc_est_result *prev,
                        const sc_est_result *cur, int cur_status, sc_est_config *ec,
                        double x0[6]);

/* pipeline_print - pipeline_print_result's lines for p */
void pipeline_print(FILE *f, const pipeline *p, const prepconf *pc);

#endif
