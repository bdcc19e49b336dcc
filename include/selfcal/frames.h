/*
 * selfcal/frames.h - WGS-84 geodesy, the station measurement frame, range /
 * azimuth / elevation, and the instant inertial frame at T0.
 *
 * Station measurement frame (seed 2.2): x north, y up, z east (right-handed),
 * x = R cosE cosA, y = R sinE, z = R cosE sinA.  Azimuth from north,
 * clockwise toward east, in [0, 2pi); elevation above the local horizontal.
 *
 * Instant inertial frame (DESIGN.md "Frames"): r_I = C(T0) r_GCRS, where
 * C(t) is the GCRS-to-ITRS matrix of IAU 2006/2000A (ERFA: C = W R3(ERA) Q).
 * Then r_ITRS(t) = M(t) r_I with M(t) = C(t) C(T0)'.  The seed's shortcut
 * M(t) = R3(omega (t - T0)) is kept as an option.
 */
#ifndef SELFCAL_FRAMES_H
#define SELFCAL_FRAMES_H

#include "selfcal/time.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * sc_geodetic_to_ecef - WGS-84 geodetic -> ECEF (eraGd2gc).
 * Given: lat_rad (geodetic, [-pi/2, pi/2]), lon_rad (east), h_m (above the
 * ellipsoid).  Returned: r_m[3].  Status: SC_OK, SC_EINVAL (NaN, |lat|>pi/2).
 */
int sc_geodetic_to_ecef(double lat_rad, double lon_rad, double h_m, double r_m[3]);

/*
 * sc_ecef_to_geodetic - ECEF -> WGS-84 geodetic (eraGc2gd).
 * Returned: lat in [-pi/2, pi/2], lon in (-pi, pi], h in m.
 * Status: SC_OK, SC_EINVAL (NaN, or a point too near the centre).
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
 * sc_station_init - fill a station.  With xi = eta = 0 the axes are the
 * geodetic ones (up = ellipsoid normal); otherwise the astronomical ones in
 * which the antenna was levelled (astronomical lat = lat + xi, astronomical
 * lon = lon + eta / cos lat).  Status: SC_OK, SC_EINVAL.
 */
int sc_station_init(sc_station *st, double lat_rad, double lon_rad, double h_m,
                    double xi_rad, double eta_rad);

/* ECEF point -> station frame (north, up, east) components of the vector
 * from the station to the point, m */
void sc_station_ecef_to_nue(const sc_station *st, const double r_ecef_m[3], double x_nue_m[3]);
/* station frame vector -> ECEF point */
void sc_station_nue_to_ecef(const sc_station *st, const double x_nue_m[3], double r_ecef_m[3]);

/*
 * sc_nue_to_rae - station-frame vector -> range (m), azimuth ([0, 2pi)),
 * elevation ([-pi/2, pi/2]).  Status: SC_OK, SC_EINVAL for a zero vector.
 * At the zenith (horizontal part zero) the azimuth is returned as 0.
 */
int sc_nue_to_rae(const double x_m[3], double *range_m, double *az_rad, double *el_rad);

/* sc_rae_to_nue - range, azimuth, elevation -> station-frame vector */
void sc_rae_to_nue(double range_m, double az_rad, double el_rad, double x_m[3]);

/*
 * sc_rae_partials - d(R, A, E)/d(x_north, y_up, z_east) at x (rows R, A, E).
 * Status: SC_OK, SC_EINVAL at the origin or the zenith (A undefined).
 */
int sc_rae_partials(const double x_m[3], double d[3][3]);

/* wrap an angle to (-pi, pi] and to [0, 2pi) */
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
                                    DESIGN.md's 1.7 cm / 15 cm / 1.6 m were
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
} sc_iframe;

/*
 * sc_iframe_init - set up the instant inertial frame at T0.
 * Given: lt (leap table, may be NULL), t0, dut1_s, xp_rad, yp_rad, model,
 * t_begin_s <= 0 <= t_end_s the span (s from T0) over which fast
 * interpolation is wanted (outside it results stay exact, computed directly
 * through ERFA at a higher cost).
 * Returned: *f.  Status: SC_OK, a warning from the leap table, SC_EINVAL.
 */
int sc_iframe_init(sc_iframe *f, const sc_leap_table *lt, sc_epoch t0,
                   double dut1_s, double xp_rad, double yp_rad,
                   sc_iframe_model model, double t_begin_s, double t_end_s);

/*
 * sc_iframe_to_itrs - M(t) with r_ITRS(t) = M(t) r_I, and optionally its
 * time derivative (mdot may be NULL) for v_ITRS = M v_I + Mdot r_I.
 * Given: t_s, seconds from T0 (TAI).  Status: SC_OK, SC_EINVAL (NaN).
 * Notes: interpolation error inside the span below 1e-12 rad (tested).
 */
int sc_iframe_to_itrs(const sc_iframe *f, double t_s, double m[3][3], double mdot[3][3]);

/* sc_iframe_gcrs_matrix - C(T0): r_I = C(T0) r_GCRS (copy of f->c0) */
void sc_iframe_gcrs_matrix(const sc_iframe *f, double c0[3][3]);

/*
 * sc_iframe_station - station position and velocity in the instant
 * inertial frame at time t (s from T0): S_I = M' X_G0, V_I = Mdot' X_G0.
 */
int sc_iframe_station(const sc_iframe *f, const sc_station *st, double t_s,
                      double r_m[3], double v_m_s[3]);

#ifdef __cplusplus
}
#endif
#endif
