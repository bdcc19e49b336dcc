/*
 * selfcal/force.h - the force model in the instant inertial frame at T0:
 * central body, zonal harmonics J2..J6 or a full spherical-harmonic field
 * (evaluated in ITRS through sc_iframe_to_itrs), optional exponential drag,
 * optional Sun and Moon point masses (ERFA ephemerides).  Each evaluation
 * returns the acceleration and its partials with respect to position and
 * velocity, for the variational equations of the state transition matrix.
 */
#ifndef SELFCAL_FORCE_H
#define SELFCAL_FORCE_H

#include "selfcal/frames.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_GRAVITY_NMAX 40

/* a spherical-harmonic gravity field, fully normalised coefficients
 * (c[n][m], s[n][m], 0 <= m <= n <= nmax), with its own GM and radius */
typedef struct {
    int nmax;
    double gm_m3_s2;
    double re_m;
    double c[SC_GRAVITY_NMAX + 1][SC_GRAVITY_NMAX + 1];
    double s[SC_GRAVITY_NMAX + 1][SC_GRAVITY_NMAX + 1];
} sc_gravity_field;

/*
 * sc_gravity_field_parse - read "n m C S" lines ('#' comments; a comment
 * containing "earth_gravity_constant X" and "radius Y" sets GM and radius).
 * Given: text, nmax (truncate to this degree, <= SC_GRAVITY_NMAX).
 * Status: SC_OK, SC_EPARSE (line number in *bad_line if not NULL), SC_EINVAL.
 */
int sc_gravity_field_parse(sc_gravity_field *g, const char *text, int nmax, int *bad_line);

/*
 * sc_gravity_field_eigen6s - the EIGEN-6S static field to degree nmax,
 * from the copy compiled into the library (data/gravity/, GFZ/GRGS,
 * Foerste et al. 2011; GM 3.986004415e14, radius 6378136.46 m, tide-free).
 */
int sc_gravity_field_eigen6s(sc_gravity_field *g, int nmax);

typedef enum {
    SC_GRAV_POINT = 0,   /* central body only */
    SC_GRAV_ZONAL = 1,   /* GM + J2..Jn (n <= 6), unnormalised, axis = ITRS z */
    SC_GRAV_FIELD = 2    /* full field to (nmax, mmax), in ITRS */
} sc_gravity_kind;

enum { SC_THIRD_SUN = 1, SC_THIRD_MOON = 2 };

#define SC_FORCE_MAX_EPH_NODES 97

typedef struct {
    sc_gravity_kind kind;
    double gm_m3_s2;            /* central GM (POINT, ZONAL) */
    double re_m;                /* reference radius (ZONAL) */
    int zonal_nmax;             /* 2..6 (ZONAL) */
    double j[7];                /* J2..J6 in j[2]..j[6] (ZONAL) */
    const sc_gravity_field *field; /* FIELD: coefficients, GM and radius */
    int field_nmax, field_mmax; /* FIELD truncation */
    int third_body;             /* SC_THIRD_SUN | SC_THIRD_MOON */
    int drag;                   /* 0 off, 1 exponential atmosphere */
    double drag_b_m2_kg;        /* B = Cd A / m */
    double drag_rho0_kg_m3;     /* density at drag_h0_m */
    double drag_h0_m, drag_scale_h_m;
    const sc_iframe *frame;     /* ITRS <-> inertial; required unless POINT
                                   without drag and third bodies */
    /* Sun and Moon positions in the instant inertial frame (m), tabulated by
     * sc_force_init at equal steps from eph_t_begin_s, interpolated */
    double eph_t_begin_s, eph_step_s;
    int eph_n;
    double sun_m[SC_FORCE_MAX_EPH_NODES][3];
    double moon_m[SC_FORCE_MAX_EPH_NODES][3];
} sc_force_model;

/*
 * sc_force_defaults - fill a POINT model with WGS-84 GM, and the default
 * zonal coefficients (EGM2008 J2..J6 with the WGS-84 radius) in j[], so that
 * setting kind = SC_GRAV_ZONAL gives the cheap default.
 */
void sc_force_defaults(sc_force_model *fm);

/*
 * sc_force_zonal_from_field - a ZONAL model equal to the zonal part of a
 * field (J_n = -sqrt(2n+1) C_n0, the field's GM and radius).
 */
void sc_force_zonal_from_field(sc_force_model *fm, const sc_gravity_field *g, int nmax);

/*
 * sc_force_init - validate the model and tabulate what needs tabulating
 * (Sun and Moon) over [t_begin_s, t_end_s] s from T0.  Call after setting
 * the fields above, before sc_force_accel.  Status: SC_OK, SC_EINVAL.
 */
int sc_force_init(sc_force_model *fm, double t_begin_s, double t_end_s);

/*
 * sc_force_accel - acceleration in the instant inertial frame.
 * Given: t_s (s from T0), r_m[3], v_m_s[3] (inertial).
 * Returned: a[3] (m/s^2); dadr[3][3] and dadv[3][3] (may be NULL: skipped).
 * Status: SC_OK, SC_EINVAL (NaN, r inside the Earth's centre region).
 */
int sc_force_accel(const sc_force_model *fm, double t_s, const double r_m[3],
                   const double v_m_s[3], double a[3], double dadr[3][3],
                   double dadv[3][3]);

/* the same with the generic callback signature of orbit.h (ctx = model) */
int sc_force_accel_cb(void *ctx, double t_s, const double r_m[3],
                      const double v_m_s[3], double a[3], double dadr[3][3],
                      double dadv[3][3]);

/*
 * sc_gravity_field_potential / _accel - the field's potential (m^2/s^2)
 * and acceleration (m/s^2) at an ITRS point, truncated to (nmax, mmax),
 * central term included.  Exposed for tests and tools.
 */
int sc_gravity_field_potential(const sc_gravity_field *g, int nmax, int mmax,
                               const double r_itrs_m[3], double *u);
int sc_gravity_field_accel(const sc_gravity_field *g, int nmax, int mmax,
                           const double r_itrs_m[3], double a[3], double dadr[3][3]);

#ifdef __cplusplus
}
#endif
#endif
