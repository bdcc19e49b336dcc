/*
 * selfcal/sgp4.h - the SGP4/SDP4 analytic propagator of two-line element
 * sets (NORAD's general perturbations theory, as revised by Vallado,
 * Crawford, Hujsak and Kelso 2006), for a TLE used as an orbit prior or to
 * check an estimated orbit.  Prefix sc_sgp4_.
 *
 * A TLE's elements are mean elements of this theory, not osculating ones:
 * they mean something only through this propagator, and its output is in
 * its own frame, TEME (true equator, mean equinox of date), km and km/s.
 * sc_sgp4_teme_to_itrs takes it to the ITRS with the GMST of IAU 1982 and
 * the polar motion, as Vallado et al. (2006, sect. on TEME) prescribe.
 *
 * Accuracy: SGP4 itself is a ~1 km theory at epoch growing by 1-3 km per
 * day; this implementation reproduces the reference code's output (the
 * verification set of Vallado et al. 2006) to the tolerance stated in
 * tests/test_sgp4.c.
 */
#ifndef SELFCAL_SGP4_H
#define SELFCAL_SGP4_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

/* the mean elements of one TLE, units of the theory (sc_tle_parse in
 * support/tle.h fills it from the two lines) */
typedef struct {
    long satnum;              /* catalogue number (Alpha-5 letters decoded) */
    char classification;      /* 'U', 'C', 'S' or ' ' */
    char intldesg[9];         /* international designator, NUL-terminated */
    int epoch_year;           /* four digits (57-99: 19xx, 00-56: 20xx) */
    double epoch_days;        /* day of the year with fraction, 1.0 = 1 Jan 0h UTC */
    double jd_epoch;          /* UTC Julian date of the epoch, whole part + 0.5 ... */
    double jd_epoch_frac;     /* ... and the fraction: jd_epoch + jd_epoch_frac */
    double ndot;              /* first derivative of mean motion / 2, rad/min^2 */
    double nddot;             /* second derivative / 6, rad/min^3 */
    double bstar;             /* drag term B*, 1/earth radii */
    int ephtype;              /* ephemeris type (0 in practice) */
    int elnum;                /* element set number */
    double inclo_rad;         /* inclination, rad */
    double nodeo_rad;         /* right ascension of the ascending node, rad */
    double ecco;              /* eccentricity */
    double argpo_rad;         /* argument of perigee, rad */
    double mo_rad;            /* mean anomaly, rad */
    double no_kozai_rad_min;  /* mean motion as published (Kozai), rad/min */
    long revnum;              /* revolution number at epoch */
} sc_tle;

/* the gravity constants of the theory */
enum sc_sgp4_gravity {
    SC_SGP4_WGS72 = 0,        /* the standard: what space-track's TLEs assume */
    SC_SGP4_WGS72OLD = 1,     /* Spacetrack Report #3's rounded constants */
    SC_SGP4_WGS84 = 2
};

/* operation modes of the reference code */
enum sc_sgp4_opsmode {
    SC_SGP4_IMPROVED = 0,     /* 'i': the 2006 revision (default) */
    SC_SGP4_AFSPC = 1         /* 'a': AFSPC's historical code (GMST and
                                 node quadrant as it computes them) */
};

/* the reference code's error codes (sc_sgp4_propagate's *err) */
enum sc_sgp4_error {
    SC_SGP4_OK = 0,
    SC_SGP4_EMEAN_ECC = 1,    /* mean eccentricity outside [0, 1) */
    SC_SGP4_EMEAN_MOTION = 2, /* mean motion below zero */
    SC_SGP4_EPERT_ECC = 3,    /* perturbed eccentricity outside [0, 1] */
    SC_SGP4_ESEMILATUS = 4,   /* semi-latus rectum below zero */
    SC_SGP4_EDECAYED = 6      /* the satellite has decayed (r < 1 earth radius) */
};

/* everything the propagation needs, computed once per TLE by
 * sc_sgp4_init; opaque in use, plain data (may be copied).  Past tle,
 * gravity and opsmode the fields are private: the reference code's
 * coefficients under its names (Earth radii and minutes, rad). */
typedef struct {
    sc_tle tle;
    int gravity, opsmode;
    int elerr;                /* SC_SGP4_* the elements fail with at any time
                                 (eccentricity outside [0, 1), n <= 0), else 0 */
    double tumin, mu, radiusearthkm, xke, j2, j3, j4, j3oj2;
    /* near earth */
    int isimp;
    char method;              /* 'n' near earth, 'd' deep space */
    double aycof, con41, cc1, cc4, cc5, d2, d3, d4, delmo, eta, argpdot,
        omgcof, sinmao, t2cof, t3cof, t4cof, t5cof, x1mth2, x7thm1, mdot,
        nodedot, xlcof, xmcof, nodecf;
    /* deep space */
    int irez;
    double d2201, d2211, d3210, d3222, d4410, d4422, d5220, d5232, d5421,
        d5433, dedt, del1, del2, del3, didt, dmdt, dnodt, domdt, e3, ee2,
        peo, pgho, pho, pinco, plo, se2, se3, sgh2, sgh3, sgh4, sh2, sh3,
        si2, si3, sl2, sl3, sl4, gsto, xfact, xgh2, xgh3, xgh4, xh2, xh3,
        xi2, xi3, xl2, xl3, xl4, xlamo, zmol, zmos;
    /* the resonance integrator at the epoch (time, min; mean longitude,
     * rad; mean motion, rad/min): every propagation starts from it */
    double atime0, xli0, xni0;
    /* the elements the propagation starts from (no_unkozai: Brouwer) */
    double ecco, inclo, nodeo, argpo, mo, no_unkozai, bstar;
    double epoch_days_1950;   /* days from 1949 Dec 31 0h UTC */
} sc_sgp4;

/*
 * sc_sgp4_init - prepare the propagation of one TLE.
 * Given:    tle       mean elements (support/tle.h's tle_parse_lines)
 *           gravity   SC_SGP4_WGS72 (the verification set's and
 *                     space-track's), _WGS72OLD or _WGS84
 *           opsmode   SC_SGP4_IMPROVED or SC_SGP4_AFSPC
 * Returned: s         ready for sc_sgp4_propagate
 *           *err      (may be NULL) the reference code's error code of the
 *                     propagation to the epoch it makes (SC_SGP4_*)
 * Status:   SC_OK; SC_EINVAL (NULL, a NaN or infinite element, unknown
 *           gravity or opsmode; s untouched); SC_EDOMAIN the propagation
 *           to the epoch failed (*err says why; s is filled: with an
 *           eccentricity outside [0, 1) (SC_SGP4_EMEAN_ECC) or a mean
 *           motion <= 0 (SC_SGP4_EMEAN_MOTION), which the reference code
 *           does not check and turns into NaN, every propagation fails
 *           the same way; otherwise s is the reference's, and other times
 *           may propagate as they do there).
 * Notes: the epoch is (jd_epoch + jd_epoch_frac) - 2433281.5 days, the
 *   Julian date summed first as the reference code does: that double's
 *   rounding (< 2.3e-10 day) moves the verification set's most eccentric
 *   orbit by 4e-6 km, so it is kept.
 * References: Vallado, D. A., Crawford, P., Hujsak, R., Kelso, T. S. 2006,
 *   "Revisiting Spacetrack Report #3", AIAA 2006-6753 (sgp4init,
 *   initl, dscom, dpper, dsinit); Hoots, F. R., Roehrich, R. L. 1980,
 *   Spacetrack Report #3.
 */
int sc_sgp4_init(sc_sgp4 *s, const sc_tle *tle, int gravity, int opsmode, int *err);

/*
 * sc_sgp4_propagate - the state at tsince minutes from the TLE's epoch.
 * Given:    s          from sc_sgp4_init (not modified: the resonance
 *                      integrator of deep-space orbits restarts from the
 *                      epoch at every call, in the reference code's 720 min
 *                      steps, so the result does not depend on the calls
 *                      before)
 *           tsince_min minutes from the epoch (either sign)
 * Returned: r_km[3], v_km_s[3]  TEME position (km) and velocity (km/s)
 *           *err       (may be NULL) SC_SGP4_* code
 * Status:   SC_OK; SC_EINVAL (NULL, tsince NaN or infinite); SC_EDOMAIN
 *           the theory fails at that time (*err says why; r and v
 *           untouched, except for SC_SGP4_EDECAYED where they hold the
 *           decayed state, as the reference code returns it).
 */
int sc_sgp4_propagate(const sc_sgp4 *s, double tsince_min, double r_km[3], double v_km_s[3],
                      int *err);

/*
 * sc_sgp4_gstime - Greenwich mean sidereal time of IAU 1982 (the angle
 * TEME is rotated by), rad in [0, 2 pi).
 * Given: jdut1, the UT1 Julian date (one double, as the reference code).
 * Reference: Vallado 2006; IAU 1982 (Aoki et al. 1982).
 */
double sc_sgp4_gstime(double jdut1);

/*
 * sc_sgp4_teme_to_itrs - a TEME state to the ITRS.
 * Given:    jd_ut1_1, jd_ut1_2  the UT1 Julian date in two parts
 *           xp_rad, yp_rad      polar motion (0 when not known: < 20 m)
 *           r_teme, v_teme      TEME position and velocity (any length unit,
 *                               per second)
 * Returned: r_itrs, v_itrs      ITRS, same units (may alias the inputs)
 * Notes: r_pef = R3(GMST82) r_teme, v_pef = R3(GMST82) v_teme - w x r_pef
 *   (GMST82: sc_sgp4_gstime's polynomial evaluated on the two parts
 *   without summing them; w = 7.29211514670698e-5 rad/s, the reference's
 *   rate, 7.1e-12 rad/s below GMST82's own, and the length-of-day
 *   variation is neglected: < 1e-3 m/s), then r_itrs = W r_pef,
 *   v_itrs = W v_pef with W = R1(-yp) R2(-xp), exact rotations (ERFA's
 *   eraPom00 with s' = 0; the reference's teme2ecef applies
 *   R2(-xp) R1(-yp), the same but for a second-order term xp yp
 *   < 1e-11 rad).
 * Reference: Vallado et al. 2006, sect. "TEME" and teme2ecef.
 */
void sc_sgp4_teme_to_itrs(double jd_ut1_1, double jd_ut1_2, double xp_rad, double yp_rad,
                          const double r_teme[3], const double v_teme[3], double r_itrs[3],
                          double v_itrs[3]);

SC_END_DECLS

#endif
