/*
 * selfcal/obsmodel.h - the observation record and the two-way radar
 * observation model (range, azimuth, elevation) from the inertial orbit.
 *
 * Light time, tag at reception t_r:
 *   bounce    t_b = t_r - |X(t_b) - S(t_r)| / c
 *   transmit  t_t = t_b - |X(t_b) - S(t_t)| / c
 *   range     R   = c (t_r - t_t) / 2
 * solved by fixed-point iteration in the instant inertial frame, the
 * station moving during the flight (Sagnac).  Angles: the line of sight
 * X(t_b) - S(t_r) turned into the station frame at t_r.  With the tag at
 * transmission or at bounce the same equations are solved from that end.
 * Partials: dh/dX0 = dh/dX(t_b) Phi(t_b, T0).  With the tag at reception
 * (the default) they are exact: the light time's own dependence on the
 * state (the bounce instant moves with the orbit) is included.  With the
 * tag at transmission or bounce the light-time partials are dropped: the
 * relative error this leaves is of the order of (|v_sat| + |v_station|)/c,
 * below 3e-5 for a LEO (7.6 km/s + 0.4 km/s).  Both checked against finite
 * differences in tests/test_obsmodel.c.
 * Measurement rates are exact derivatives of the modelled values with
 * respect to the tag (light-time factors included).
 * Bias sign: measured = true + bias; a time-tag bias dT means the recorded
 * tag is t_true + dT, so the model of a recorded tag t is h(t - dT) and
 * d h / d dT = - rate.
 */
#ifndef SELFCAL_OBSMODEL_H
#define SELFCAL_OBSMODEL_H

#include "selfcal/frames.h"
#include "selfcal/orbit.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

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

/*
 * sc_obs_defaults - light time on, tag at reception, c = SC_C_M_S,
 * tol_s = 1e-12 s, max_iter = 10.
 * Notes: each leg of the light time is a fixed-point iteration contracting
 * by |v| / c (2.5e-5 for the satellite's leg, 1.5e-6 for the station's), so
 * from the geometric first guess two or three iterations per leg reach
 * 1e-12 s; what is left after the stop is below |v| tol / c, 1e-16 s
 * (3e-8 m of range).  The satellite is evaluated at the previous iterate,
 * off by at most tol: 7.6e-9 m along the track.
 */
void sc_obs_defaults(sc_obs_config *oc);

/* what sc_obs_predict computes besides the values */
enum {
    SC_OBS_WANT_VALUES = 0,   /* range, az, el and the three times */
    SC_OBS_WANT_PARTIALS = 1, /* + rates, dh_dxb and dh_dx0 (the trajectory
                                 must carry the STM) */
    SC_OBS_WANT_RATES = 2,    /* + rates and dh_dxb; dh_dx0 set to zero (any
                                 trajectory) */
    SC_OBS_WANT_STATE = 3     /* dh_dxb and dh_dx0 as _PARTIALS, the rates
                                 not computed (zero): a solve without a
                                 time-tag bias needs no rates */
};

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
 * sc_obs_predict - model range, azimuth and elevation at a time tag.
 *
 * Given:
 *   oc       light-time switch, tag reference, c, tolerance
 *   st       station (sc_station_init): X_G0 and R_lp
 *   fr       instant inertial frame at T0 (sc_iframe_init)
 *   tr       trajectory in the instant inertial frame covering the bounce
 *            time (t_b = t_tag - light time for a reception tag)
 *   t_tag_s  the tag, s from T0 (TAI), at oc->tag_ref
 *   want     SC_OBS_WANT_VALUES, _PARTIALS, _RATES or _STATE (the enum)
 * Returned (*p):
 *   range_m  c (t_r - t_t) / 2, computed as c (tau_down + tau_up) / 2 from
 *            the two legs so that no precision is lost to the size of t
 *   az_rad   [0, 2pi), from north clockwise; el_rad [-pi/2, pi/2]: the
 *            direction of X(t_b) - S(t_r) in the station frame at t_r,
 *            x_nue = R_lp' M(t_r) (X(t_b) - S(t_r))
 *   t_receive_s, t_bounce_s, t_transmit_s  the three instants (s from T0);
 *            all equal to the tag when oc->light_time is 0
 *   rate     d(R, A, E)/d(tag): exact for the model, including the
 *            light-time factors dt_b/dt_tag = (c + u.V_S)/(c + u.V_X) etc.
 *   dh_dxb   rows R, A, E, columns (r, v) at t_b: range (u_down + u_up)/2,
 *            angles d(A,E)/dx_nue R_lp' M(t_r); velocity columns zero
 *   dh_dx0   dh_dxb Phi(t_b, T0)
 *   iterations  trajectory / station evaluations in the light-time loops
 * Status: SC_OK; SC_EINVAL (NULL, NaN tag, bad config, want unknown,
 *   PARTIALS without an STM, zenith or zero range when rates or partials
 *   are wanted); SC_EDOMAIN (tag or light-time span outside the
 *   trajectory); SC_ENOCONV (light time not converged in max_iter); or an
 *   error of the frame.  On error *p is untouched.
 * Notes:
 *   1. dh_dx0 is exact with the tag at reception; with the tag at
 *      transmission or bounce the light-time partials are dropped
 *      (obsmodel.h top): relative error of order (|v_sat| + |v_station|)/c.
 *      dh_dxb always holds the instants fixed.  With light_time = 0 the
 *      partials are exact for the instantaneous model.
 *   2. A time-tag bias dT (recorded = true + dT) has partials -rate.
 *   3. No heap; safe to call from several threads on shared inputs.
 * References: Montenbruck & Gill,
 *   Satellite Orbits (2000), 6.2.2 (two-way light time); seed paper 2.2.
 */
int sc_obs_predict(const sc_obs_config *oc, const sc_station *st,
                   const sc_iframe *fr, const sc_traj *tr, double t_tag_s,
                   int want, sc_obs_pred *p);

/* the station's inertial motion around one tag (sc_obs_station_at): what
 * sc_obs_predict derives from the frame at every call, kept so that a
 * solve whose tags do not move (no time-tag bias estimated) computes it
 * once per tag instead of once per tag and iteration */
typedef struct {
    double t_s;               /* the tag, s from T0 */
    double m[3][3], mdot[3][3]; /* M(t) (sc_iframe_to_itrs) and its rate */
    double s[3], v[3], a[3];  /* station position (m), velocity (m/s) and
                                 acceleration (m/s^2), instant inertial */
} sc_obs_station;

/*
 * sc_obs_station_at - the station's motion at tag t_s for
 * sc_obs_predict_at.
 * Given: fr, st, t_s (s from T0).  Returned: *k.
 * Status: SC_OK; SC_EINVAL (NULL, NaN); an error of sc_iframe_to_itrs.
 */
int sc_obs_station_at(const sc_iframe *fr, const sc_station *st, double t_s,
                      sc_obs_station *k);

/*
 * sc_obs_predict_at - sc_obs_predict at the tag k->t_s, with the station's
 * motion there given (sc_obs_station_at of the same fr and st).
 * Returned and status: as sc_obs_predict, bit for bit (sc_obs_predict is
 * sc_obs_station_at followed by this).
 */
int sc_obs_predict_at(const sc_obs_config *oc, const sc_station *st, const sc_iframe *fr,
                      const sc_traj *tr, const sc_obs_station *k, int want, sc_obs_pred *p);

SC_END_DECLS

#endif
