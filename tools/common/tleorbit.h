/*
 * tleorbit.h - a two-line element set against one pass: its orbit in the
 * pass's instant inertial frame (SGP4, TEME -> ITRS with GMST 1982, UT1
 * and the polar motion of the run -> the frame at T0), the consistency
 * test of the TLE against the orbit the pass alone gives, and the TLE as
 * a prior on the state at T0 with a stated covariance (RTN sigmas).
 *
 * Why the test comes first: one pass cannot separate A0 from a turn of the
 * orbit about the station's vertical, so a prior on the orbit is a prior
 * on A0, and an error of the TLE in its plane moves A0 almost one to one.
 * The TLE is used only when the pass's own orbit agrees with it within
 * their combined covariance (chi-square of the 6 state differences below
 * TLEORBIT_CHI2_MAX); the sensitivity of A0 to the TLE's along-track error
 * is reported with the result.
 *
 * Tools code: prefix tleorbit_.
 */
#ifndef SELFCAL_TOOLS_TLEORBIT_H
#define SELFCAL_TOOLS_TLEORBIT_H

#include <stdio.h>

#include "cpf.h"
#include "jsonw.h"
#include "selfcal/estimate.h"
#include "selfcal/frames.h"
#include "selfcal/orbit.h"
#include "selfcal/sgp4.h"
#include "selfcal/time.h"

/* chi-square of 6 degrees of freedom at 0.999: 22.46 */
#define TLEORBIT_CHI2_MAX 22.46

/* the default sigmas of a fresh TLE's state (RTN: radial, along-track,
 * cross-track), m and m/s: a day-old element set of a LEO satellite
 * (the along-track error dominates and grows ~1-3 km a day); the
 * velocities follow from them on a near-circular orbit: n dT radial,
 * 2 n dR along-track, n dN cross-track, n ~ 1.1e-3 rad/s */
#define TLEORBIT_SIG_POS_DEFAULT {100.0, 500.0, 150.0}
#define TLEORBIT_SIG_VEL_DEFAULT {0.5, 0.2, 0.15}
#define TLEORBIT_SIG_POS_DEFAULT_VEL {100.0, 500.0, 150.0, 0.5, 0.2, 0.15}
/* a fresh ILRS CPF prediction of a LEO satellite: metres, its along-track
 * error (the drag it predicts) the largest; velocities as above */
#define TLEORBIT_CPF_SIG_DEFAULT {2.0, 10.0, 2.0, 0.011, 0.0044, 0.0022}

/* what the reference orbit is */
enum { TLEORBIT_TLE = 0, TLEORBIT_CPF = 1 };

typedef struct {
    int kind;                     /* TLEORBIT_TLE / TLEORBIT_CPF */
    cpf_eph cpf;                  /* CPF: the prediction (tleorbit_free) */
    sc_sgp4 sgp;
    sc_tle tle;
    char name[64];
    const char *path;
    sc_epoch epoch_tai;           /* the TLE's epoch */
    double ut1_tai_s;             /* UT1 - TAI of the run (dut1 - dat at T0) */
    double xp_rad, yp_rad;
    double sig_pos[3], sig_vel[3];
} tleorbit;

/* the comparison with the pass's own orbit, and what the prior did */
typedef struct {
    double age_days;              /* T0 - the TLE's epoch */
    double x_tle[6];              /* the TLE's state at T0, frame at T0 */
    double d_rtn[6];              /* pass orbit - TLE at T0: R, T, N (m), their rates (m/s) */
    double s_rtn[6];              /* the combined sigma of each (pass + TLE) */
    double chi2;                  /* d' (C_pass + C_tle)^-1 d, 6 dof */
    double max_rtn_pass_m[3];     /* largest |pass orbit - TLE| over the pass, R T N */
    double rms_rtn_pass_m[3];     /* and their rms (31 points over the tags) */
    int consistent;               /* chi2 <= TLEORBIT_CHI2_MAX */
    int used;                     /* the TLE was used as a prior */
    double sigma_no_prior[3];     /* R0 m, A0 rad, E0 rad without the prior */
    double bias_no_prior[3];
    double sigma_prior[3];        /* ... and with it */
    double da0_dalong_rad_m;      /* d(A0)/d(the TLE's along-track position) */
    double da0_dcross_rad_m;      /* ... cross-track position */
    double da0_dnode;             /* d(A0)/d(a turn of the TLE's orbit about the
                                     Earth's axis, its node), rad/rad */
    double da0_dturn;             /* ... about the station's vertical through
                                     the station (the one-pass valley) */
    double dr0_dradial;           /* d(R0)/d(the TLE's radial position), m/m */
} tleorbit_check;

/*
 * tleorbit_load - the set of satellite satnum (< 0: the file's only or
 * last set) from a TLE file, ready to propagate; the run's leap table,
 * T0, UT1 - UTC and pole for the frame conversions.  Returns 0, or -1
 * with the reason in err (file:line for a malformed file).
 */
int tleorbit_load(tleorbit *o, const char *path, long satnum, const sc_leap_table *lt,
                  sc_epoch t0, double dut1_s, double xp_rad, double yp_rad, char *err,
                  size_t n);

/* tleorbit_load_cpf - an ILRS CPF prediction as the reference orbit
 * (its ITRF positions interpolated, cpf.h); the same arguments.  Returns
 * 0, or -1 with the reason (FILE:LINE) in err. */
int tleorbit_load_cpf(tleorbit *o, const char *path, const sc_leap_table *lt, sc_epoch t0,
                      double dut1_s, double xp_rad, double yp_rad, char *err, size_t n);
void tleorbit_free(tleorbit *o);
/* "TLE" or "CPF" */
const char *tleorbit_kind_name(const tleorbit *o);

/* tleorbit_from_tle - the same from elements in memory (o->path NULL) */
int tleorbit_from_tle(tleorbit *o, const sc_tle *t, const sc_leap_table *lt, sc_epoch t0,
                      double dut1_s, double xp_rad, double yp_rad, char *err, size_t n);

/*
 * tleorbit_fit - the TLE (mean elements at epoch, B* and the derivatives
 * zero) whose SGP4 orbit is nearest, in the least-squares sense, to
 * positions of a trajectory: what a catalogue's element set of that
 * satellite would be (selfcal-sim --tle-out).  Samples every step_s over
 * [t_lo, t_hi] (s from fr's T0, inside tr's span), epoch at fr's T0 +
 * t_epoch_s (rounded to the format's 1e-8 day).  Elements (n, e cos w,
 * e sin w, i, node, M + w) by GSL's Levenberg-Marquardt (trust region),
 * from the osculating elements of tr at the epoch in TEME.
 * Returned: *t (satnum and the designator set from the arguments);
 *   *rms_m the position rms of the fit (SGP4's own theory error on a real
 *   force model: hundreds of metres over a day for a LEO).
 * Returns 0, or -1 with the reason in err.
 */
int tleorbit_fit(const sc_iframe *fr, const sc_leap_table *lt, double dut1_s, double xp_rad,
                 double yp_rad, const sc_traj *tr, double t_lo, double t_hi, double step_s,
                 double t_epoch_s, long satnum, sc_tle *t, double *rms_m, char *err, size_t n);

/*
 * tleorbit_state - the TLE's state at t_s seconds from fr's T0, in fr's
 * instant inertial frame (m, m/s).  Returns an sc_status; SC_EDOMAIN when
 * SGP4 fails there (decayed, ...).
 */
int tleorbit_state(const tleorbit *o, const sc_iframe *fr, double t_s, double x[6]);

/*
 * tleorbit_compare - the consistency test: the TLE at T0 against the
 * pass's own solution (res: its x0 and the state block of its
 * covariance) in the RTN axes of the TLE's orbit; then both orbits over
 * the pass [t_lo, t_hi] (s from T0; the pass orbit propagated from res->x0
 * with ec's propagator and force model).  Fills c (age, x_tle, d_rtn,
 * s_rtn, chi2, consistent, the pass's max and rms).  Returns an
 * sc_status.
 */
int tleorbit_compare(const tleorbit *o, const sc_iframe *fr, const sc_est_config *ec,
                     const sc_est_result *res, double t_lo, double t_hi, tleorbit_check *c);

/*
 * tleorbit_set_prior - ec's state prior from the TLE at T0 (c->x_tle) and
 * the RTN sigmas of o.  Returns an sc_status.
 */
int tleorbit_set_prior(const tleorbit *o, const tleorbit_check *c, sc_est_config *ec);

/*
 * tleorbit_sensitivity - after the solve with the prior (res), how the
 * biases follow the prior's mean: d(estimate)/d(x_prior) = Cov P^-1 (the
 * gain of a linear least-squares prior), along the TLE's along-track,
 * cross-track and radial axes at T0 and for a turn of its orbit about the
 * Earth's axis (the node; the frame's z axis is the pole at T0) and about
 * the station's vertical through the station (the direction one pass
 * cannot tell from A0: there A0 follows the prior one to one).
 */
void tleorbit_sensitivity(const tleorbit *o, const sc_station *st, const sc_est_config *ec,
                          const sc_est_result *res, tleorbit_check *c);

/* the summary lines, and the JSON object "tle" (an object member of w) */
void tleorbit_print(FILE *f, const tleorbit *o, const tleorbit_check *c);
void tleorbit_json(jsonw *w, const tleorbit *o, const tleorbit_check *c);

#endif
