/*
 * scenario.h - the seed paper's test scenario, shared by selfcal-mc, the
 * benchmarks and the tests: a radar at 40 N 116 E (50 m), an 800 km
 * near-polar LEO (the orbit of tests/data/independent-pass-...: a =
 * 7178137 m, e = 0.001, i = 98 deg, GCRS RAAN 346.09502, argp 90,
 * M 287.574175 deg at 2026-03-01T04:00:00Z), the 70-degree pass, a rate
 * and mask of choice.  Simulates the pass and prepares the estimator's
 * frame (T0 at mid-pass) and force model.
 */
#ifndef SELFCAL_TOOLS_SCENARIO_H
#define SELFCAL_TOOLS_SCENARIO_H

#include "selfcal/estimate.h"
#include "selfcal/selfcal.h"

typedef struct {
    /* inputs (scenario_defaults fills them) */
    int gravity;                 /* MODELS_* for simulator and estimator */
    int sun_moon;
    double rate_hz, mask_deg;
    double bias[4];              /* m, rad, rad, s */
    double sigma[3];             /* m, rad, rad; noise in the simulation */
    unsigned long seed;
    double raan_offset_deg;      /* shift of the orbit's node: other passes */
    /* outputs */
    sc_station st;
    sc_iframe fr_sim, fr_est;
    sc_gravity_field field_sim, field_est;
    sc_force_model fm_sim, fm_est;
    sc_obs *obs;                 /* the pass (malloc'd) */
    int n;
    double max_el_rad;
    double x0_true_est[6];       /* true state at the estimator's T0 */
} scenario;

void scenario_defaults(scenario *s);

/* simulate and pick the highest pass; returns an sc_status */
int scenario_run(scenario *s);

/* an estimator configuration matching the scenario's models */
void scenario_est_config(const scenario *s, sc_est_config *ec);

void scenario_free(scenario *s);

/* a GCRS state xg (m, m/s) in the instant inertial frame fr:
 * r_I = C(T0) r_GCRS, v likewise (a fixed rotation) */
void scenario_gcrs_to_frame(const sc_iframe *fr, const double xg[6], double x[6]);

#endif
