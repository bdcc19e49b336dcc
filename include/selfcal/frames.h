/*
 * selfcal/frames.h - WGS-84 geodesy, the station measurement frame, range /
 * azimuth / elevation, and the instant inertial frame at T0.
 *
 * Station measurement frame (seed 2.2): x north, y up, z east (right-handed),
 * x = R cosE cosA, y = R sinE, z = R cosE sinA.  Azimuth from north,
 * clockwise toward east, in [0, 2pi); elevation above the local horizontal.
 *
 * Instant inertial frame: r_I = C(T0) r_GCRS, where
 * C(t) is the GCRS-to-ITRS matrix of IAU 2006/2000A (ERFA: C = W R3(ERA) Q).
 * Then r_ITRS(t) = M(t) r_I with M(t) = C(t) C(T0)'.  The seed's shortcut
 * M(t) = R3(omega (t - T0)) is kept as an option.
 *
 * The frames module does no allocation and keeps no state; every matrix is
 * r[row][column] and acts on column vectors.
 */
#ifndef SELFCAL_FRAMES_H
#define SELFCAL_FRAMES_H

#include "selfcal/time.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

/*
 * sc_geodetic_to_ecef - WGS-84 geodetic -> ECEF.
 * Given:
 *   lat_rad  geodetic latitude, [-pi/2, pi/2]
 *   lon_rad  longitude, east positive (any value)
 *   h_m      height above the ellipsoid, m
 * Returned: r_m[3], ECEF (ITRS) position, m.
 * Status: SC_OK; SC_EINVAL for NaN, |lat| > pi/2 or a height ERFA refuses.
 * References: NIMA TR8350.2; ERFA eraGd2gc (ERFA_WGS84).
 */
int sc_geodetic_to_ecef(double lat_rad, double lon_rad, double h_m, double r_m[3]);

/*
 * sc_ecef_to_geodetic - ECEF -> WGS-84 geodetic.
 * Given: r_m[3], ECEF position, m.
 * Returned: *lat_rad in [-pi/2, pi/2], *lon_rad in (-pi, pi], *h_m, m.
 * Status: SC_OK; SC_EINVAL for NaN or a point closer than 1000 km to the
 *   centre (inside the ellipse's evolute, 43 km, the normal is not unique;
 *   no station lives 5000 km underground).
 * Notes: eraGc2gd (Fukushima's method) loses accuracy away from the
 *   surface (2e-5 m at 2000 km, 1e-3 m at 36000 km); one Newton step on the
 *   residual of eraGd2gc brings the round trip to 2.4e-9 m (measured, -1 km
 *   to +2000 km, poles and antimeridian included).  At a pole the longitude
 *   is the one of the x, y components (0 for x = y = 0).
 * References: ERFA eraGc2gd, eraGd2gc (ERFA_WGS84).
 */
int sc_ecef_to_geodetic(const double r_m[3], double *lat_rad, double *lon_rad, double *h_m);

/* a radar station: geodetic position, optional deflection of the vertical */
typedef struct {
    double lat_rad, lon_rad, h_m;  /* geodetic, WGS-84 */
    double xi_rad, eta_rad;        /* deflection of the vertical: xi north-
                                      south, eta east-west component (astro
                                      minus geodetic), 0 for the geodetic frame */
    double r_ecef_m[3];            /* X_G0 */
    double r_lp[3][3];             /* R_lp: columns north, up, east unit
                                      vectors, in ECEF (r_lp[i][j] = ECEF
                                      component i of axis j) */
} sc_station;

/*
 * sc_station_init - fill a station.
 * Given:
 *   lat_rad, lon_rad, h_m  geodetic position (WGS-84), as
 *                          sc_geodetic_to_ecef
 *   xi_rad, eta_rad        deflection of the vertical (astronomical minus
 *                          geodetic): xi north-south, eta east-west; 0, 0
 *                          for the geodetic frame
 * Returned: *st: the inputs, X_G0 (r_ecef_m) and R_lp (r_lp).
 * Status: SC_OK; SC_EINVAL for NaN, |lat| > pi/2, |lat + xi| > pi/2, or
 *   a station or vertical at a pole (note 3).
 * Notes:
 *   1. The axes are those of the vertical at astronomical latitude
 *      lat + xi and longitude lon + eta / cos(lat) (Torge, Geodesy, 6.1):
 *      up is that vertical, north is tangent to its meridian (so azimuths
 *      are astronomical, Laplace's A_astro - A_geod = eta tan(lat) holds),
 *      east completes the right-handed set.  The up axis moves by the
 *      spherical distance between the two verticals: exactly xi for a pure
 *      xi, exactly eta on the equator for a pure eta, sqrt(xi^2 + eta^2)
 *      to second order otherwise.
 *   2. X_G0 is always the geodetic position: the deflection turns the
 *      axes, not the station.
 *   3. At a pole there is no north: every direction is south (north at
 *      the south pole), the longitude of a point on the Earth's axis is
 *      undefined, and the formulas of note 1 would take "north" from the
 *      longitude given, so one site spelt with two longitudes would get
 *      two frames turned by their difference.  The vertical then is the
 *      Earth's axis, and an azimuth zero offset is a rotation about it:
 *      an Earth rotation, which no pass separates from the orbit's node.
 *      The rule: |cos(lat)| or |cos(lat + xi)| below SC_POLE_COS_MIN
 *      (1e-12: within 6.4 um of the axis; +-pi/2 in double has cos
 *      6.1e-17) is refused, north and south alike.  Off the pole the
 *      frame is defined, but the azimuth zero is not well determined
 *      close to it: its formal sigma grows as 1/cos(lat) and the normal
 *      matrix's rcond as cos^2(lat) (a 98-deg LEO pass: sigma 3 mrad at
 *      85 deg, 15 mrad at 89, 177 mrad at 89.9); the estimator's rcond
 *      test decides there.
 */
/* a pole for sc_station_init: |cos(latitude)| below this (note 3) */
#define SC_POLE_COS_MIN 1e-12

int sc_station_init(sc_station *st, double lat_rad, double lon_rad, double h_m,
                    double xi_rad, double eta_rad);

/*
 * sc_station_ecef_to_nue - ECEF point -> station-frame vector from the
 * station to the point: x = R_lp' (r - X_G0), components north, up, east, m.
 * sc_station_nue_to_ecef - the inverse: r = X_G0 + R_lp x.
 * Given: st from sc_station_init (not checked: no status), the vector, m.
 */
void sc_station_ecef_to_nue(const sc_station *st, const double r_ecef_m[3], double x_nue_m[3]);
void sc_station_nue_to_ecef(const sc_station *st, const double x_nue_m[3], double r_ecef_m[3]);

/*
 * sc_nue_to_rae - station-frame vector -> range, azimuth, elevation.
 * Given: x_m[3], north, up, east components, m.
 * Returned: *range_m = |x|; *az_rad = atan2(east, north) in [0, 2pi)
 *   (never 2pi, never -0); *el_rad = atan2(up, horizontal) in [-pi/2, pi/2].
 * Status: SC_OK; SC_EINVAL for a zero vector or NaN (outputs untouched).
 * Notes: at the zenith or nadir (horizontal part zero) the azimuth is 0.
 */
int sc_nue_to_rae(const double x_m[3], double *range_m, double *az_rad, double *el_rad);

/*
 * sc_rae_to_nue - range (m), azimuth, elevation (rad) -> station-frame
 * vector x = R (cosE cosA, sinE, cosE sinA), m (seed 2.2).
 */
void sc_rae_to_nue(double range_m, double az_rad, double el_rad, double x_m[3]);

/*
 * sc_rae_partials - Jacobian of (R, A, E) with respect to the station-frame
 * vector.
 * Given: x_m[3] (north, up, east), m.
 * Returned: d[i][j] = d(R, A, E)_i / d(x_north, y_up, z_east)_j: row R in
 *   m/m, rows A and E in rad/m.  With rho = sqrt(x^2 + z^2):
 *   dR = (x, y, z) / R; dA = (-z, 0, x) / rho^2;
 *   dE = (-x y / (R^2 rho), rho / R^2, -z y / (R^2 rho)).
 * Status: SC_OK; SC_EINVAL at the origin, the zenith or nadir (A
 *   undefined), or for NaN.
 */
int sc_rae_partials(const double x_m[3], double d[3][3]);

/*
 * sc_wrap_pi - an angle (rad) wrapped to (-pi, pi] (azimuth residuals).
 * sc_wrap_2pi - an angle (rad) wrapped to [0, 2pi) (azimuths; never 2pi,
 *   never -0).
 * Notes: fmod is exact, so no turns are lost for large arguments; NaN in,
 *   NaN out.
 */
double sc_wrap_pi(double a_rad);
double sc_wrap_2pi(double a_rad);

/* ------------------------------------------------------------------------ */
/* instant inertial frame */

typedef enum {
    SC_IFRAME_ERFA = 0,          /* IAU 2006/2000A via ERFA (default) */
    SC_IFRAME_SEED_ROTATION = 1, /* seed's shortcut: fixed axis, constant
                                    rate SC_WGS84_OMEGA_RAD_S */
    SC_IFRAME_SEED_ERA_RATE = 2  /* the same shortcut at the Earth rotation
                                    angle's rate SC_ERA_RATE_RAD_S (the one
                                    the quoted 1.7 cm / 15 cm / 1.6 m were
                                    measured with) */
} sc_iframe_model;

#define SC_IFRAME_MAX_NODES 97
/* node spacing of the X, Y, s table, s: cubic interpolation at 2 h
 * leaves < 4e-14 rad (measured against eraXys06a over +-1 day; the limit
 * set is 1e-12 rad); 97 nodes cover 8 days */
#define SC_IFRAME_NODE_STEP_S 7200.0

/*
 * The instant inertial frame at T0 and the machinery to turn it into ITRS
 * at any time t (seconds from T0, TAI).  Filled by sc_iframe_init; the
 * caller owns it; read-only afterwards (safe to share between threads).
 */
typedef struct {
    sc_epoch t0;                 /* T0 (TAI) */
    sc_iframe_model model;
    double dut1_s;               /* UT1 - UTC, s (IERS Bulletin A) */
    double xp_rad, yp_rad;       /* pole coordinates */
    double ut1_tai_s;            /* UT1 - TAI at T0, s (derived) */
    double sp_rad;               /* TIO locator s' at T0 (eraSp00) */
    double era0_rad;             /* Earth rotation angle at T0 */
    double w[3][3];              /* polar motion matrix W (constant) */
    double c0[3][3];             /* C(T0), GCRS -> ITRS at T0 */
    /* precession-nutation interpolation nodes: CIP X, Y and CIO locator s
     * at equally spaced times t_begin + k * node_step */
    double t_begin_s, node_step_s;
    int n_nodes;
    double xys[SC_IFRAME_MAX_NODES][3];
    /* G = Q(t) C(T0)' at the same nodes, so that inside the table
     * M(t) = W R3(ERA(t)) G(t) costs one sincos and two 3x3 products */
    double g[SC_IFRAME_MAX_NODES][3][3];
} sc_iframe;

/*
 * sc_iframe_init - set up the instant inertial frame at T0.
 * Given:
 *   lt        leap table (NULL = ERFA only), for UT1 - TAI at T0
 *   t0        T0, TAI epoch
 *   dut1_s    UT1 - UTC at T0, s (|dut1| < 1 s)
 *   xp_rad, yp_rad  pole coordinates (IERS Bulletin A), |.| < 1e-4 rad
 *   model     SC_IFRAME_ERFA, or a seed shortcut (see sc_iframe_model)
 *   t_begin_s <= 0 <= t_end_s  the span (s from T0) wanted fast
 * Returned: *f.
 * Status: SC_OK; SC_WARN_LEAP_STALE from the leap table; SC_EINVAL for
 *   NaN, values out of range, t_begin > 0 or t_end < 0.
 * Notes:
 *   1. X, Y, s (eraXys06a, TT) are tabulated every SC_IFRAME_NODE_STEP_S
 *      with T0 itself a node, at least 4 nodes; a span needing more than
 *      SC_IFRAME_MAX_NODES is clipped to 96 steps containing T0 (as
 *      centred as the request allows).  Cost: one eraXys06a (~40 us) per
 *      node, none for the shortcuts.
 *   2. UT1 - TAI = dut1 - (TAI - UTC) is frozen at T0: UT1 and TAI both run
 *      at the SI rate here, so a leap second inside the span changes
 *      nothing, as in reality.
 *   3. C(T0) is evaluated directly (ERA from eraEra00, W from eraPom00 with
 *      s' = eraSp00), also for the shortcuts, which share T0's frame.
 * References: IERS Conventions (2010) ch. 5; ERFA eraXys06a, eraC2ixys,
 *   eraEra00, eraPom00, eraSp00, eraC2tcio.
 */
int sc_iframe_init(sc_iframe *f, const sc_leap_table *lt, sc_epoch t0,
                   double dut1_s, double xp_rad, double yp_rad,
                   sc_iframe_model model, double t_begin_s, double t_end_s);

/*
 * sc_iframe_to_itrs - M(t), with r_ITRS(t) = M(t) r_I, and its rate.
 * Given: f; t_s, seconds from T0 (TAI).
 * Returned: m; mdot (may be NULL) = dM/dt, 1/s, for
 *   v_ITRS = M v_I + Mdot r_I.
 * Status: SC_OK; SC_EINVAL for NaN or NULL f, m.
 * Notes:
 *   1. Inside the table: X, Y, s by cubic Lagrange interpolation (measured
 *      against eraC2t06a over +-1 day: 8.5e-14 rad, interpolation and
 *      eraEra00's rounding together; the contract is 1e-12 rad);
 *      ERA = era0 + SC_ERA_RATE_RAD_S t (exact: eraEra00 is linear in
 *      UT1, which runs with TAI here); W frozen at T0 (s' moves 6e-15 rad
 *      a day).  The tabulated quantity is G = Q(t) C(T0)', interpolated
 *      element by element with the same cubic (G is as smooth as X, Y,
 *      s: the same error budget, measured in the tests); M = W R3(ERA) G.
 *      Cost: one sincos, 9 cubic interpolations and two 3x3 products
 *      (about 0.1 us), no ERFA call.
 *   2. Outside the table: everything from ERFA at t (~40 us; ~120 us with
 *      mdot, whose X, Y, s rates come from a +-600 s central difference).
 *   3. mdot = W (dR3/dt Q + R3 dQ/dt) C(T0)': the ERA rate term and the
 *      precession-nutation term (~3e-12 1/s, 2e-5 m/s at the station;
 *      inside the table from the derivative of the G interpolant).  Checked against a 4th-order
 *      difference of M to 5e-15 1/s.
 *   4. Shortcuts: M = R3(w t), mdot = w dR3/dtheta, w = SC_WGS84_OMEGA_RAD_S
 *      or SC_ERA_RATE_RAD_S.
 */
int sc_iframe_to_itrs(const sc_iframe *f, double t_s, double m[3][3], double mdot[3][3]);

/*
 * sc_iframe_gcrs_matrix - C(T0), GCRS -> instant inertial frame:
 * r_I = C(T0) r_GCRS (a copy of f->c0; for every model).
 */
void sc_iframe_gcrs_matrix(const sc_iframe *f, double c0[3][3]);

/*
 * sc_iframe_station - station position and velocity in the instant
 * inertial frame.
 * Given: f; st; t_s, seconds from T0 (TAI).
 * Returned: r_m = M(t)' X_G0, m; v_m_s = Mdot(t)' X_G0, m/s.
 * Status: as sc_iframe_to_itrs; SC_EINVAL for NULL.
 */
int sc_iframe_station(const sc_iframe *f, const sc_station *st, double t_s,
                      double r_m[3], double v_m_s[3]);

SC_END_DECLS

#endif
