/*
 * selfcal/obsmodel.h - the observation record and the two-way radar
 * observation model (range, azimuth, elevation) from the inertial orbit.
 *
 * Light time (DESIGN.md "Observation model"), tag at reception t_r:
 *   bounce    t_b = t_r - |X(t_b) - S(t_r)| / c
 *   transmit  t_t = t_b - |X(t_b) - S(t_t)| / c
 *   range     R   = c (t_r - t_t) / 2
 * solved by fixed-point iteration in the instant inertial frame, the
 * station moving during the flight (Sagnac).  Angles: the line of sight
 * X(t_b) - S(t_r) turned into the station frame at t_r.  With the tag at
 * transmission or at bounce the same equations are solved from that end.
 * Partials: dh/dX0 = dh/dX(t_b) Phi(t_b, T0) (light-time partials dropped,
 * relative error < 3e-5); measurement rates for a time-tag bias.
 * Bias sign: measured = true + bias; a time-tag bias dT means the recorded
 * tag is t_true + dT, so d h / d dT = - rate.
 */
#ifndef SELFCAL_OBSMODEL_H
#define SELFCAL_OBSMODEL_H

#include "selfcal/frames.h"
#include "selfcal/orbit.h"

#ifdef __cplusplus
extern "C" {
#endif

/* one radar observation as the library takes it */
typedef struct {
    sc_epoch t;           /* time tag (TAI epoch) */
    double range_m;
    double az_rad;        /* [0, 2pi) on input from a unit; may be unwrapped */
    double el_rad;
    unsigned flags;       /* SC_OBS_* */
} sc_obs;

enum {
    SC_OBS_NO_RANGE = 1u << 0,   /* range channel missing / unusable */
    SC_OBS_NO_ANGLES = 1u << 1,  /* angle channels missing / unusable */
    SC_OBS_EDITED = 1u << 2,     /* rejected by data editing */
    SC_OBS_REPLACED = 1u << 3    /* value replaced by preprocessing */
};

typedef enum {
    SC_TAG_RECEIVE = 0,
    SC_TAG_TRANSMIT = 1,
    SC_TAG_BOUNCE = 2
} sc_timetag_ref;

typedef struct {
    int light_time;           /* 1: iterate light time (default); 0: R, A,
                                 E from the instantaneous geometry at the tag */
    sc_timetag_ref tag_ref;   /* default SC_TAG_RECEIVE */
    double c_m_s;             /* default SC_C_M_S */
    double tol_s;             /* light-time convergence, default 1e-12 s */
    int max_iter;             /* default 10 */
} sc_obs_config;

void sc_obs_defaults(sc_obs_config *oc);

/* a predicted observation */
typedef struct {
    double range_m, az_rad, el_rad;
    double t_receive_s, t_bounce_s, t_transmit_s; /* s from T0 */
    double rate[3];           /* dR/dt (m/s), dA/dt, dE/dt (rad/s) at the tag */
    double dh_dx0[3][6];      /* rows R, A, E; columns r0, v0 at T0 */
    double dh_dxb[3][6];      /* partials w.r.t. the state at bounce time */
    int iterations;           /* light-time iterations used */
} sc_obs_pred;

/*
 * sc_obs_predict - model range/az/el at a time tag.
 * Given: oc, st (station), fr (instant inertial frame), tr (trajectory
 * covering the tag and the light time around it), t_tag_s (s from T0),
 * want (0: values only; 1: also rates and partials; partials w.r.t. X0
 * need a trajectory propagated with the STM).
 * Returned: *p.  Status: SC_OK, SC_EDOMAIN (light-time span outside the
 * trajectory), SC_ENOCONV, SC_EINVAL (NaN, zenith for partials).
 */
int sc_obs_predict(const sc_obs_config *oc, const sc_station *st,
                   const sc_iframe *fr, const sc_traj *tr, double t_tag_s,
                   int want, sc_obs_pred *p);

#ifdef __cplusplus
}
#endif
#endif
