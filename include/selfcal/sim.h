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
#include "selfcal/prep.h"
#include "selfcal/refraction.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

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
    /* forward effects of a real radar (all off at the defaults; order of
     * application in sc_sim_run note 6) */
    double latency_s;         /* known latency of the timing chain: the
                                 recorded tag = true tag + bias_dt_s +
                                 latency_s (s) */
    int refraction;           /* 1: tropospheric bending and delay by the
                                 ray trace (refraction.h) through atmos */
    sc_refr_atmos atmos;      /* default sc_refr_atmos_standard */
    double iono_tec_tecu;     /* vertical TEC (TECU); 0 = no ionosphere */
    double iono_freq_hz, iono_shell_m;  /* carrier; shell height (350 km) */
    sc_prep_pointing pointing;/* known systematic errors (prep.h step 4):
                                 pointing terms and range scale / offset */
    double lowel_range_m, lowel_el_rad; /* unmodelled low-elevation error
                                 (multipath, anomalous refraction): added
                                 times (1 - E / lowel_top_rad)^2 below
                                 lowel_top_rad, E the true elevation */
    double lowel_top_rad;
} sc_sim_config;

/*
 * sc_sim_defaults - 10 Hz, 5 deg mask, 1 day, no bias, no noise, seed 1,
 * no minimum pass length, x0 zero (the caller sets the orbit), observation
 * model sc_obs_defaults (light time on, tag at reception); no forward
 * effects (latency 0, refraction off with atmos = the standard atmosphere,
 * no ionosphere (shell 350 km, carrier 5.6 GHz), zero pointing model, no
 * low-elevation error).
 */
void sc_sim_defaults(sc_sim_config *sc);

/* sc_sim_pass.flags */
enum {
    SC_SIM_PASS_OPEN_START = 1, /* above the mask at the span's first sample:
                                   t_rise_s is that sample's true time */
    SC_SIM_PASS_OPEN_END = 2    /* still above the mask at the last sample
                                   (or out_cap reached): t_set_s likewise */
};

/* one pass in the output: observations out[first .. first+n-1] */
typedef struct {
    int first, n;
    double max_el_rad;        /* largest true elevation among the samples */
    double t_max_el_s;        /* s from T0 (true time of that sample) */
    double t_rise_s, t_set_s; /* true elevation crossing the mask, s from T0
                                 (true time, TAI), by bisection to 1e-6 s */
    unsigned flags;           /* SC_SIM_PASS_* */
} sc_sim_pass;

/*
 * sc_sim_margin_s - how far beyond [0, span_s] (s, each side) the
 * simulator evaluates the trajectory, hence the frame and the force model:
 * 1 s (light time and a safety margin) + one sample interval (the rise
 * bisection starts at the sample before the first one above the mask)
 * + |bias_dt_s + latency_s| (true times are the recorded tags minus dT
 * and the latency).
 */
double sc_sim_margin_s(const sc_sim_config *sc);

/*
 * sc_sim_run - simulate the observations of every pass in [0, span_s].
 *
 * Given:
 *   sc        configuration; x0 is the state at T0 (= fr->t0) in the
 *             instant inertial frame
 *   st        station; fr the instant inertial frame at T0
 *   fm        force model (sc_force_init done; best over
 *             [-margin, span_s + margin], sc_sim_margin_s)
 *   work      trajectory node buffer of work_cap nodes; the orbit is
 *             propagated in chunks (one hour, halved while the buffer is
 *             too small), each restarted from the last node of the previous
 *             one, so a few hundred nodes suffice
 *   out       out_cap observations; passes pass_cap passes
 * Returned:
 *   out[0 .. *n_out-1]  recorded tags T0 + k / rate_hz (k = 0, 1, ...,
 *             floor(span_s rate_hz)), in order; the values are the model
 *             at the true time t = k / rate_hz - bias_dt_s - latency_s,
 *             with the forward effects (note 6), plus the biases
 *             (measured = true + bias), plus noise; az wrapped to [0, 2pi);
 *             el is not folded (a bias may take it past pi/2); flags 0
 *   passes[0 .. *n_pass-1]  consecutive samples whose true elevation is at
 *             or above mask_rad form a pass; rise and set are refined by
 *             bisection on the true elevation between the samples around
 *             each crossing
 * Status: SC_OK; SC_EFULL (out or passes too small: what fitted is
 *   returned, the last pass closed with SC_SIM_PASS_OPEN_END; or work too
 *   small for even 10 s of orbit); SC_EINVAL (NULL, NaN, rate <= 0,
 *   span <= 0, negative sigma, mask outside [-pi/2, pi/2]; with refraction
 *   a mask below SC_REFR_MIN_EL_RAD or a bad atmosphere; |latency| > 10 s,
 *   range_scale <= -1, negative lowel_top_rad); SC_EGSL; or an error of
 *   the propagator, the force model, the observation model or the ray
 *   trace.
 * Notes:
 *   1. Propagation: RKF78, rel 1e-13, abs 1e-7 m, max step 30 s, no STM,
 *      the force model given (tighter than the estimator's defaults, so
 *      that tests on simulated data are not an inverse crime).
 *   2. Noise: GSL mt19937 seeded with sc->seed; per emitted sample three
 *      gsl_ran_gaussian(rng, 1) draws in the order range, az, el, scaled by
 *      the sigmas (also drawn when a sigma is 0, so the streams do not
 *      depend on which sigmas are set).  Identical output for identical
 *      inputs, seed and work_cap.
 *   3. The elevation is scanned every 10 s (or every sample if slower) with
 *      its rate; a 10 s block is sampled at the full rate only when an end
 *      is above the mask or the elevation has a maximum inside it, so a
 *      day costs little more than its passes.
 *   4. Passes shorter than min_pass_s (set - rise) are dropped with their
 *      samples (their noise draws are still consumed).
 *   5. No heap: the GSL generator's state is on the stack (the stream is
 *      gsl_rng_alloc's); no GSL call can reach GSL's error handler.
 *   6. Forward effects on each emitted sample, in the order of the
 *      physics: geometric (R, A, E) at the true time -> troposphere (ray
 *      trace: apparent E, electrical R) -> ionospheric range delay at the
 *      apparent E -> pointing terms, which are functions of the encoder
 *      angles A_m = A + bias_az + dA(A_m, E_m), E_m = E + bias_el +
 *      dE(A_m, E_m) (solved by fixed-point iteration to 1e-15 rad, so
 *      that step 4's correction at the measured angles is exact) -> range
 *      (1 + scale) (R + bias) + offset (the range clock's scale error
 *      scales the whole delay, zero value included) -> low-elevation
 *      error -> noise.
 *      With every effect off the output is identical to what it was
 *      without them (same draws, same values).
 *   7. Outliers, bursts and gaps: sc_sim_corrupt, on a pass afterwards.
 */
int sc_sim_run(const sc_sim_config *sc, const sc_station *st, const sc_iframe *fr,
               const sc_force_model *fm, sc_traj_node *work, int work_cap,
               sc_obs *out, int out_cap, int *n_out,
               sc_sim_pass *passes, int pass_cap, int *n_pass);

/* what sc_sim_corrupt does to a pass */
typedef struct {
    double outlier_frac;      /* per channel, the fraction of samples given
                                 an isolated outlier (never two in a row) */
    double outlier_k;         /* its size: +-k sigma of the channel
                                 (random sign) */
    int n_bursts, burst_len;  /* bursts: burst_len consecutive samples with
                                 outliers in all three channels, one sign
                                 per channel and burst */
    double burst_k;
    int n_gaps;               /* gaps: samples within gap_s of a random
                                 start are removed */
    double gap_s;
    double sigma[3];          /* the channels' sigmas (m, rad, rad): the
                                 unit of outlier_k and burst_k */
    unsigned long seed;       /* GSL mt19937, apart from the noise stream */
} sc_sim_corrupt_config;

/*
 * sc_sim_corrupt - add isolated outliers and bursts to one pass and cut
 * gaps out of it.
 * Given: cc; obs[n] (one pass, time order).
 * Returned: obs[0 .. *n_out-1] (compacted: the gaps removed); truth[]
 *   (required, n entries, compacted alike): SC_PREP_MARK_* of the
 *   channels made outliers.  Outliers are added to the values (az rewrapped to
 *   [0, 2pi)).
 * Status: SC_OK; SC_EINVAL (NULL, NaN, fraction outside [0, 0.2], negative
 *   counts, bursts that do not fit (n_bursts (burst_len + 2) > n)); SC_EGSL.
 * Notes: draws: the burst starts (distinct, not overlapping nor touching,
 *   isolated outliers skip their neighbours), then per sample and channel
 *   a uniform for the outlier test and one for the sign, then the gaps.
 *   No heap (the generator's state on the stack, its stream gsl_rng_alloc's).
 */
int sc_sim_corrupt(const sc_sim_corrupt_config *cc, sc_obs *obs, int n, int *n_out,
                   unsigned char *truth);

SC_END_DECLS

#endif
