/*
 * selfcal/estimate.h - single-arc self-calibration: the satellite state at
 * T0 and the radar zero values (R0, A0, E0[, dT]) estimated together by
 * weighted least squares (Zhang, Zhao & Cui 2018, sections 2.2-2.4;
 * docs/convergence.md: how the iteration follows the A0/orbit valley).
 *
 * Parameters p = (r0, v0, R0, A0, E0[, dT]) with the state in the instant
 * inertial frame at T0 (m, m/s), R0 in m, A0 and E0 in rad, dT in s.
 * Model for an observation tagged t:  z = h(X(t - dT)) + (R0, A0, E0).
 * Gauss-Newton with the exact Jacobian through the state transition matrix,
 * Levenberg-Marquardt damping while the cost does not decrease, k-sigma
 * editing between iterations, per component.  Normal equations 9x9 (10x10
 * with dT) accumulated observation by observation (selfcal/normal.h).
 */
#ifndef SELFCAL_ESTIMATE_H
#define SELFCAL_ESTIMATE_H

#include "selfcal/force.h"
#include "selfcal/normal.h"
#include "selfcal/obsmodel.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

/* parameter indices */
enum { SC_P_RX = 0, SC_P_RY, SC_P_RZ, SC_P_VX, SC_P_VY, SC_P_VZ,
       SC_P_R0 = 6, SC_P_A0 = 7, SC_P_E0 = 8, SC_P_DT = 9 };

/* per-observation edit flags (output, caller's array) */
enum { SC_EDIT_RANGE = 1, SC_EDIT_AZ = 2, SC_EDIT_EL = 4 };

typedef struct {
    sc_prop_config prop;          /* propagator (STM is switched on) */
    const sc_force_model *force;  /* initialised over the pass (ignored
                                     for TWO_BODY) */
    sc_obs_config obs;            /* light time, tag reference */
    double sigma_range_m, sigma_az_rad, sigma_el_rad; /* weights 1/sigma^2 */
    int weights_from_data;        /* 1: after a first convergence, reweight
                                     each component by its residual rms */
    int estimate_dt;              /* 1: estimate the time-tag bias too */
    double prior[4], prior_sigma[4]; /* R0, A0, E0, dT priors; sigma 0 = none */
    int state_prior;              /* 1: a prior on the state at T0 (a TLE's
                                     or a prediction's orbit), note 6 */
    double state_prior_x[6];      /* its mean, instant inertial frame at T0
                                     (m, m/s) */
    double state_prior_cov[6][6]; /* its covariance (m^2, m^2/s, m^2/s^2),
                                     positive definite */
    int max_iter;                 /* default 30 */
    double conv_tol;              /* converged when a step max |dp_i| / sigma_i
                                     is below tol (default 1e-3: convergence
                                     is quadratic, so what is left after that
                                     step is ~1e-6 sigma; the noise-free
                                     Table 1 errors are the same as at 1e-4) */
    double edit_k;                /* k-sigma editing threshold, 0 = off
                                     (default 5) */
    double rcond_min;             /* refuse below this (default 1e-14) */
    int min_obs;                  /* fewer usable observations: SC_ENODATA
                                     (default 20) */
    double min_arc_s;             /* shorter arcs: SC_ENODATA (default 60 s) */
    double low_el_rad;            /* flag passes whose highest measured
                                     elevation is below this (default 10 deg) */
    double min_max_el_rad;        /* refuse (SC_ENODATA) passes whose highest
                                     measured elevation is below this
                                     (default 15 deg; 0 = never): one such
                                     pass leaves R0 at hundreds of metres and
                                     A0 at milliradians (the seed's noise),
                                     along a valley so flat that the solve
                                     may need more than 10 iterations */
    double many_edited_frac;      /* flag when more than this fraction of a
                                     component is edited (default 0.1) */
    int warm_start;               /* 1: start from x0_guess and start_bias
                                     (a solution of nearly the same data,
                                     e.g. the previous pipeline round),
                                     without the first stage */
    double start_bias[4];         /* R0 m, A0 rad, E0 rad, dT s */
    unsigned solve_flags;         /* SC_EST_STAGED | SC_EST_CHART |
                                     SC_EST_TURN | SC_EST_CORRECT (the
                                     default: all four);
                                     see sc_estimate note 2 */
} sc_est_config;

/* how the iteration steps (sc_est_config.solve_flags) */
enum {
    SC_EST_STAGED = 1u << 0,      /* first the orbit alone, biases held */
    SC_EST_CHART = 1u << 1,       /* state steps in the topocentric chart */
    SC_EST_TURN = 1u << 2,        /* an A0 step turns the orbit with it */
    SC_EST_CORRECT = 1u << 3      /* a failed step is corrected by an
                                     orbit-only step before damping */
};

/* quality flags of a result (sc_est_result.warn) */
enum {
    SC_EST_WARN_LOW_ELEVATION = 1u << 0,  /* max elevation below low_el_rad */
    SC_EST_WARN_BIAS_CORRELATED = 1u << 1,/* a bias correlated > 0.99 with
                                             the orbit (poorly separated) */
    SC_EST_WARN_HIGH_VARIANCE = 1u << 2,  /* variance factor > 4: residuals
                                             larger than the weights say */
    SC_EST_WARN_MANY_EDITED = 1u << 3,    /* many points edited: bad data
                                             (jumps, wrong unit) likely */
    SC_EST_WARN_ILL_CONDITIONED = 1u << 4 /* rcond below 1e-10 */
};

/* sc_est_defaults - the defaults above, sigmas 5 m, 0.14 mrad, 0.14 mrad
 * (the seed's noise), RKF78 propagation, light time on, tag at reception */
void sc_est_defaults(sc_est_config *ec);

typedef struct {
    int np;                       /* 9 or 10 */
    double x0[6];                 /* state at T0, instant inertial frame */
    double bias[4];               /* R0 m, A0 rad, E0 rad, dT s */
    double cov[SC_NP_MAX][SC_NP_MAX];  /* formal covariance (a priori
                                     weights, not scaled by sigma0^2) */
    double corr[SC_NP_MAX][SC_NP_MAX]; /* correlation matrix */
    double sigma[SC_NP_MAX];      /* formal sigmas, sqrt(diag cov) */
    double bias_orbit_corr[4];    /* multiple correlation of each bias with
                                     the 6 state parameters, [0, 1] */
    double sigma0_sq;             /* a-posteriori variance factor
                                     chi2 / (n_rows - np) */
    double rcond;                 /* of the scaled normal matrix */
    int iterations, converged;    /* iterations of both stages */
    int iterations_orbit;         /* of which the first stage (the orbit
                                     alone, biases held, on a subsample) */
    int n_obs;                    /* observations given */
    int n_used[3], n_edited[3];   /* per component R, A, E */
    double rms[3], mean[3];       /* residuals of the used points: m, rad, rad */
    double weight_sigma[3];       /* sigmas used for the final weights */
    sc_normal reduced;            /* bias information with the state
                                     eliminated (Lambda, eta at the solution),
                                     for pass fusion */
    double lambda_final;          /* LM damping at the end (0 = pure GN) */
    unsigned warn;                /* SC_EST_WARN_* */
    const char *why;              /* static text: why it failed, or "" */
    double arc_s;                 /* first to last tag, s */
    double max_el_rad;            /* highest measured elevation */
    int bad_obs;                  /* index of the observation an SC_EINVAL
                                     refusal names (non-finite, tag not
                                     after the previous one), else -1 */
    int iod_rejected;             /* samples the robust initial orbit
                                     rejected (0 with x0_guess) */
    int n_gross;                  /* samples off every line through two
                                     neighbours, in one channel (note 4) */
} sc_est_result;

/* sc_est_warn_text - a sentence for one SC_EST_WARN_* bit (static) */
const char *sc_est_warn_text(unsigned bit);

/*
 * sc_est_initial_orbit - state at T0 from the pass itself: the measured
 * positions turned into the instant inertial frame and fitted, per
 * coordinate, by a polynomial in time around T0 (degree 5 over at most
 * +-150 s, fewer if the pass is short); r and v are its value and slope.
 * Given: st, fr (frame at T0), obs[n] (times as epochs), t0.
 * Returned: x0[6].  Status: SC_OK, SC_ENODATA (fewer than 12 points in the
 * window, or more than 20 % of them gross outliers), SC_EINVAL.
 * Notes:
 *   1. Robust to gross samples (a trimmed least-squares iteration;
 *      Rousseeuw & Leroy 1987, Robust Regression and Outlier Detection):
 *      a sample whose measured position lies farther from the fit than
 *      max(1 km, 10 x the median distance) is rejected and the fit redone
 *      without it, from the last fit, until the number rejected stops
 *      changing.  The median distance is ~1.2 sigma of the position noise
 *      (150-200 m at the seed's 0.14 mrad), so noise never reaches the
 *      threshold and clean data keep the plain fit bit for bit.  More
 *      than 20 % rejected is not "a few bad samples": SC_ENODATA (the
 *      preprocessing's outlier step is the tool for such data).
 */
int sc_est_initial_orbit(const sc_station *st, const sc_iframe *fr,
                         const sc_obs *obs, int n, double x0[6]);

/*
 * sc_estimate - the single-arc solve.
 * Given: ec, st (station), fr (instant inertial frame at T0 = the epoch
 * the state refers to; obs times are relative to fr->t0), obs[n] sorted by
 * time, x0_guess (NULL: sc_est_initial_orbit), work/work_cap trajectory
 * nodes (a 15-minute pass needs ~50 with RKF78, ~200 with RK4 at 5 s;
 * note 7: more makes the solve faster).
 * Returned: *res; edit[n] (may be NULL): SC_EDIT_* flags of each
 * observation at the solution.
 * Status: SC_OK (converged); SC_ENOCONV (not converged in max_iter or
 * diverged: *res holds the last iterate, converged = 0); SC_ESINGULAR
 * (unobservable or ill-conditioned: rcond below rcond_min); SC_ENODATA (too
 * few usable observations, no initial orbit); SC_EINVAL (non-finite input,
 * a time tag not after the previous one: res->bad_obs names the sample);
 * propagation errors.  Never NaN in *res: on errors before any solve its
 * numbers are zero.
 * Notes:
 *   1. Convergence: a step whose largest component is below conv_tol
 *      formal sigmas, undamped, then k-sigma editing and (optionally)
 *      reweighting rounds, each iterated to convergence again.
 *   2. The iteration follows the valley along which a single pass trades
 *      A0 (correlation 1.0000) and R0 (0.9995) against the orbit, so that
 *      biases of kilometres and tens of milliradians converge as fast as
 *      small ones (docs/convergence.md has the grid and the measurements):
 *      SC_EST_STAGED: the first stage fits the orbit alone, the biases held
 *      at zero (or their prior), on at most 500 observations spread over
 *      the pass, until an iteration improves the fit by less than 10 %; it tames the
 *      polynomial initial orbit, whose extrapolation to the ends of a
 *      high pass is kilometres off.  With 4,000 observations or more,
 *      everything is then iterated free on the same subsample until
 *      converged (no editing) before the full data, which then start
 *      inside Gauss-Newton's quadratic convergence (one or two full
 *      evaluations fewer; the same fixed point).  SC_EST_CHART: steps of the state are
 *      taken in a topocentric chart at the iterate (range along the line
 *      of sight, turns of that line, their rates), in which the orbit
 *      mimics a bias by moving one coordinate instead of a straight
 *      Cartesian step of tens of kilometres whose second-order range
 *      change is hundreds of metres.  SC_EST_TURN: a step of A0 turns the
 *      trajectory about the station's vertical by the same angle (which
 *      leaves range and elevation, and the measured azimuth, unchanged),
 *      so that moving along the A0 valley is one coordinate too.
 *      SC_EST_CORRECT: a step that raises the cost is first corrected by
 *      one orbit-only step from the trial point, its biases held (a
 *      second-order correction: the biases were often right and the orbit
 *      off the curved valley floor), and kept if it beats the current
 *      point; else Levenberg-Marquardt damping as usual.  All four change
 *      only how the steps are taken: the fixed point (the least-squares
 *      estimate) and its covariance are the same.
 *   3. warm_start skips the first stage; the pipeline's later rounds (the
 *      refraction redone at the estimated E0) start from the previous
 *      round's solution.
 *   4. Input rules (issue 14).  Time tags strictly increase: a repeated
 *      or earlier tag is refused with SC_EINVAL and its index in
 *      res->bad_obs, not dropped.  Two samples at one instant mean that
 *      the tag or the sample is wrong and the solve cannot tell which; a
 *      silently dropped repeat would hide a timing fault, the very error
 *      a calibration must not absorb; and the file readers (observation
 *      CSV, TDM) refuse a repeated tag with its line, so the library
 *      keeps the same rule.  Gross samples: without x0_guess the initial
 *      orbit rejects them (sc_est_initial_orbit note 1; their number in
 *      res->iod_rejected, SC_ENODATA with the first in res->bad_obs when
 *      more than 20 % of the window); anywhere in the pass a sample that
 *      is, in one channel, more than 10 km of range or 0.1 rad of
 *      elevation or of azimuth x cos(elevation) (plus the bound of 500
 *      m/s^2, 1 rad/s^2 over the gaps) off every line through two of its
 *      neighbours is counted in res->n_gross.  When either found any, the
 *      first round gates residuals beyond 100 km and 0.2 rad (far beyond
 *      any clean start) before the k-sigma editing rounds take over; with
 *      edit_k = 0 (no editing) the gates stay.  One bad sample among
 *      7,526 (a range of 9e7 m or 1e-6 m, azimuth 0, elevation 90 deg)
 *      then costs nothing: the seed's pass converges in 6 iterations
 *      within 1.3 sigma, as without it (test_estimate_passes).
 *   5. Near a pole the azimuth zero is refused, by a stated rule, not by
 *      the rounding of the normal matrix: A0 turns the measured
 *      directions about the station's vertical, and there that vertical
 *      is nearly the Earth's axis, about which the orbit's node turns
 *      too; what separates them shrinks as cos(latitude) (formal sigma of
 *      A0 ~ 1/cos(lat): 3 mrad at 85 deg, 32 mrad at 89.5 deg, 177 mrad at
 *      89.9 deg on a 98-deg LEO pass).  A station whose vertical (lat +
 *      xi) has |cos| below SC_EST_POLE_COS_MIN (0.01: within 0.57 deg of
 *      a pole, where sigma A0 is a hundred times its mid-latitude value)
 *      is refused with SC_ESINGULAR and the reason, north and south alike.
 *   6. A state prior (state_prior = 1) adds the information
 *      C^-1 (C = state_prior_cov) to the state block of the normal
 *      equations and (x_prior - x)' C^-1 (x_prior - x) to the cost, at
 *      every iteration: the estimate is the least-squares one of the data
 *      and the prior together, and its covariance (N_data + C^-1)^-1 in
 *      the state block's sense (a second method in test_estimate: the
 *      information added to the no-prior solution's).  One pass cannot
 *      separate A0 from the orbit's turn about the station's vertical, so
 *      a prior on the orbit is a prior on A0: whatever error the prior's
 *      mean has in its plane (a TLE's node, its along-track position)
 *      moves A0 almost one to one.  The solve does not know; a caller
 *      must say so and check the prior against the data (the residual
 *      state, x - x_prior, in the prior's sigmas).  The initial orbit is
 *      still the data's own (or x0_guess); res->reduced (the bias
 *      information for pass fusion) then includes the prior's, and
 *      fusing passes that share one prior counts it once per pass: fuse
 *      prior-free passes.  A covariance that is not positive definite is
 *      refused (SC_EINVAL, why).
 *   7. Work space and speed.  Without dT estimated the tags are the same
 *      at every evaluation, and the station's motion at each tag
 *      (sc_obs_station_at: the frame's rotation, a fifth of an
 *      evaluation's cost) is computed once per solve when work_cap holds,
 *      besides (arc + 2 s) / 10 s + 64 nodes for the trajectory,
 *      n (sizeof(sc_obs_station) + 1) bytes more (225 per observation:
 *      12,000 observations take 4,116 nodes' memory; with dT 1 byte per
 *      observation).  The byte per observation holds the edit flags of
 *      the accepted iterate while a trial writes edit (with edit given),
 *      so the solution's flags need no repeat evaluation.  Smaller work
 *      spaces solve the same, computing the station's motion per
 *      evaluation and the flags by a repeat; the numbers are the same bit
 *      for bit either way (test_kernel).
 */
/*
 * sc_est_rtn_cov - a state covariance from sigmas along the orbit's own
 * axes: R radial (r / |r|), T along-track (N x R), N normal (r x v /
 * |r x v|), positions and velocities uncorrelated, for state_prior_cov.
 * Given: x[6] (m, m/s, any inertial frame), sig_pos_m[3] and
 *   sig_vel_m_s[3] in the order R, T, N (each > 0).
 * Returned: cov[6][6] = M diag(sig^2) M' per block, M = [R T N].
 * Status: SC_OK; SC_EINVAL (a sigma not > 0, NaN, r or r x v zero).
 */
int sc_est_rtn_cov(const double x[6], const double sig_pos_m[3], const double sig_vel_m_s[3],
                   double cov[6][6]);

/* sc_est_rtn_axes - the unit vectors R, T, N of a state (rows of ax), as
 * above.  Status: SC_OK; SC_EINVAL (NaN, r or r x v zero). */
int sc_est_rtn_axes(const double x[6], double ax[3][3]);

/*
 * sc_est_rtn_sigma - the sigmas of a state along its own R, T, N axes (as
 * sc_est_rtn_cov): sig[0..2] position (m), sig[3..5] velocity (m/s), from
 * the state block of cov (a result's; rows and columns 0..5 read).
 * Status: SC_OK; SC_EINVAL (NaN, r or r x v zero).
 */
int sc_est_rtn_sigma(const double x[6], const double cov[][SC_NP_MAX], double sig[6]);

/* the pole rule of sc_estimate (note 5) */
#define SC_EST_POLE_COS_MIN 0.01

int sc_estimate(const sc_est_config *ec, const sc_station *st,
                const sc_iframe *fr, const sc_obs *obs, int n,
                const double x0_guess[6], sc_traj_node *work, int work_cap,
                unsigned char *edit, sc_est_result *res);

SC_END_DECLS

#endif
