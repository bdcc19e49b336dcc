/*
 * selfcal/sim.h - the pass simulator: a station, an orbit, biases and noise
 * in; the observations of every pass above the elevation mask out.  It uses
 * the observation model of obsmodel.h with integrator settings tighter than
 * any estimator setting (RKF78, rel 1e-13, abs 1e-7 m, max step 30 s), so
 * tests on simulated data are not an inverse crime.
 */
#ifndef SELFCAL_SIM_H
#define SELFCAL_SIM_H

#include "selfcal/force.h"
#include "selfcal/obsmodel.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    /* orbit: a state in the instant inertial frame at the orbit epoch
     * t0 (= the frame's T0); fill from elements with sc_kepler_to_state */
    double x0[6];
    /* biases, measured = true + bias: range m, az rad, el rad, time tag s
     * (recorded tag = true tag + dt) */
    double bias_range_m, bias_az_rad, bias_el_rad, bias_dt_s;
    /* white Gaussian noise sigmas; 0 = none */
    double sigma_range_m, sigma_az_rad, sigma_el_rad;
    unsigned long seed;       /* GSL mt19937 seed */
    double rate_hz;           /* samples per second */
    double mask_rad;          /* elevation mask on the true elevation */
    double span_s;            /* simulate [0, span_s] from T0 */
    double min_pass_s;        /* passes shorter than this are dropped */
    sc_obs_config obs;        /* light time, tag reference */
} sc_sim_config;

/* sc_sim_defaults - 10 Hz, 5 deg mask, 1 day, no bias, no noise, seed 1 */
void sc_sim_defaults(sc_sim_config *sc);

/* one pass in the output: observations out[first .. first+n-1] */
typedef struct {
    int first, n;
    double max_el_rad;
    double t_max_el_s;        /* s from T0 */
} sc_sim_pass;

/*
 * sc_sim_run - simulate.
 * Given: sc, st, fr (frame at T0; its span should cover [0, span_s]), fm
 * (force model, initialised over the span), work/work_cap (trajectory node
 * buffer for the propagation; a chunk at a time, so a few thousand suffice),
 * out/out_cap, passes/pass_cap.
 * Returned: out[0..*n_out-1] (time tags = T0 + t, TAI epochs), passes.
 * Status: SC_OK, SC_EFULL (buffers too small: what fitted is returned),
 * SC_EINVAL, or a propagation error.
 * Notes: identical output for the same inputs and seed.  The noise is drawn
 * per sample in the order range, az, el.
 */
int sc_sim_run(const sc_sim_config *sc, const sc_station *st, const sc_iframe *fr,
               const sc_force_model *fm, sc_traj_node *work, int work_cap,
               sc_obs *out, int out_cap, int *n_out,
               sc_sim_pass *passes, int pass_cap, int *n_pass);

#ifdef __cplusplus
}
#endif
#endif
