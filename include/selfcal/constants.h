/*
 * selfcal/constants.h - named physical and geodetic constants, SI units,
 * the unit in every name.  Sources are given per constant.
 */
#ifndef SELFCAL_CONSTANTS_H
#define SELFCAL_CONSTANTS_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

/* speed of light in vacuum (exact, SI) */
#define SC_C_M_S 299792458.0

#define SC_PI 3.14159265358979323846
#define SC_2PI 6.28318530717958647692
#define SC_DEG_RAD (SC_PI / 180.0)            /* radians per degree */
#define SC_ARCSEC_RAD (SC_PI / 648000.0)      /* radians per arcsecond */
#define SC_MRAD_RAD 1e-3                      /* radians per milliradian */

/* WGS-84 ellipsoid (NIMA TR8350.2) */
#define SC_WGS84_A_M 6378137.0
#define SC_WGS84_F (1.0 / 298.257223563)
#define SC_WGS84_GM_M3_S2 3.986004418e14
/* WGS-84 nominal mean angular velocity of the Earth */
#define SC_WGS84_OMEGA_RAD_S 7.292115e-5

/* Earth rotation angle rate, IERS 2010 (ERA = 2pi(0.7790572732640 +
 * 1.00273781191135448 Tu)), in radians per UT1 second */
#define SC_ERA_RATE_RAD_S (SC_2PI * 1.00273781191135448 / 86400.0)

/* TT - TAI (exact, IAU) */
#define SC_TT_TAI_S 32.184

/* Julian date of 2000-01-01T00:00:00 (of any scale), and MJD offset */
#define SC_JD_2000_0H 2451544.5
#define SC_MJD_JD 2400000.5
#define SC_DAY_S 86400.0

/* GM of Sun and Moon, IAU 2009 / DE-430 (m^3/s^2) */
#define SC_GM_SUN_M3_S2 1.32712440041e20
#define SC_GM_MOON_M3_S2 4.902800066e12

/* astronomical unit, IAU 2012 (exact) */
#define SC_AU_M 149597870700.0

SC_END_DECLS

#endif
