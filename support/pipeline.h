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

#endif
