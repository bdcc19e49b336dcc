/*
 * selfcal/refraction.h - tropospheric refraction (refractivity, elevation
 * bending, range delay) and the ionospheric range delay, for correcting
 * radar observations (lib/prep.c) and simulating them (lib/sim.c).
 *
 * Sign convention (seed 1.1 (6)): measured = true + effect.
 * The apparent elevation is higher than the geometric one by the bending;
 * the measured range is longer than the geometric one by the delay.
 *
 * Models:
 *   refractivity    ITU-R P.453: N = 77.6 / T (P + 4810 e / T), e from the
 *                   relative humidity with P.453's saturation formula
 *   ray trace       spherical Earth, exponential profile N(h) = N0 exp(-h/H)
 *                   above the station (N0 the surface value), Snell's law
 *                   for a spherically stratified medium n r cos(theta) =
 *                   const, bending, geometry and excess path integrated
 *                   numerically up to SC_REFR_TOP_M; the accurate model
 *   P.834 formula   ITU-R P.834 eq. (1): total bending from the apparent
 *                   elevation and the station height (reference atmosphere)
 *   Saastamoinen    zenith hydrostatic and wet delays, Chao's mapping
 *   ionosphere      40.3 TEC / f^2 at zenith, thin-shell mapping
 * Pure C99, no heap, no state.
 */
#ifndef SELFCAL_REFRACTION_H
#define SELFCAL_REFRACTION_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

/* the ray trace is integrated up to this height above the station (m);
 * the exponential profile leaves N0 exp(-100/7.35) ~ 4e-4 N-units above it:
 * less than 3e-6 m of path and 1e-11 rad of bending */
#define SC_REFR_TOP_M 100000.0
/* lowest apparent elevation the ray trace accepts (rad, 3 deg): below ~1.7
 * deg (N0 up to 450) the comparison ray of the same Snell invariant, on
 * which the integrals are differences, no longer starts at the station */
#define SC_REFR_MIN_EL_RAD (3.0 * 3.14159265358979323846 / 180.0)
/* nodes of a correction table (sc_refr_table) */
#define SC_REFR_TABLE_MAX 800

/* surface meteorology and the profile */
typedef struct {
    double pressure_hpa;      /* total pressure at the station, hPa */
    double temperature_k;     /* K */
    double rh_percent;        /* relative humidity, 0..100 % */
    double scale_height_m;    /* H of N(h) = N0 exp(-h/H), m (default 7350:
                                 P.453's reference atmosphere) */
    double earth_radius_m;    /* sphere through sea level, m (default 6371000) */
    double station_h_m;       /* station height above sea level, m */
    double lat_rad;           /* station latitude (Saastamoinen's gravity) */
} sc_refr_atmos;

/* sc_refr_atmos_standard - 1013.25 hPa, 288.15 K (15 C), 60 % (N0 ~ 319),
 * H 7350 m, R 6371000 m, station at sea level, latitude 0 */
void sc_refr_atmos_standard(sc_refr_atmos *a);

/*
 * sc_refr_vapour - water vapour pressure from the relative humidity.
 * Given: p_hpa (hPa), t_k (K), rh_percent (0..100).
 * Returned: *e_hpa = rh/100 * e_s, e_s = EF a exp((b - t/d) t / (t + c)),
 *   t in deg C, water: a 6.1121, b 18.678, c 257.14, d 234.5,
 *   EF = 1 + 1e-4 (7.2 + p (0.0320 + 5.9e-6 t^2)).
 * Status: SC_OK; SC_EINVAL (NaN, p <= 0, t outside 150..350 K, rh outside
 *   0..100).
 * References: ITU-R P.453-14 (2019), eqs. (9)-(10).
 */
int sc_refr_vapour(double p_hpa, double t_k, double rh_percent, double *e_hpa);

/*
 * sc_refr_refractivity - radio refractivity N = (n - 1) 1e6.
 * Given: p_hpa total pressure, t_k, rh_percent.
 * Returned: *n_units = 77.6 / T (P + 4810 e / T), P and e in hPa, T in K.
 * Status: as sc_refr_vapour.
 * References: ITU-R P.453-14, eq. (1) with (2)-(3) merged (its "simpler"
 *   form, accurate to 0.02 % of N below 30 GHz).
 */
int sc_refr_refractivity(double p_hpa, double t_k, double rh_percent, double *n_units);

/* a prepared ray-trace model */
typedef struct {
    double n0_units;          /* surface refractivity */
    double h_m;               /* scale height */
    double r0_m;              /* station radius: earth_radius + station_h */
} sc_refr_model;

/*
 * sc_refr_model_init - the exponential model from surface meteorology.
 * Given: a (pressure, temperature, humidity, scale height, radius, height).
 * Returned: *m.
 * Status: SC_OK; SC_EINVAL (as sc_refr_vapour; scale height outside
 *   [1000, 20000] m; radius < 1e6 m; station height outside [-500, 9000] m).
 */
int sc_refr_model_init(const sc_refr_atmos *a, sc_refr_model *m);

/* the result of one ray trace */
typedef struct {
    double tau_rad;           /* total bending up to the top: apparent minus
                                 exit direction, both against the station's
                                 horizontal */
    double tau_direct_rad;    /* the same from the classical integral
                                 -int n'/n cot(theta) dh (a check, tests) */
    double p_m;               /* offset of the exit line above the station */
    double q_m;               /* electrical path to the exit minus the exit
                                 point's distance along the exit line */
    double excess_m;          /* int (n - 1) ds along the ray */
    double phi_rad;           /* central angle station -> exit point */
    double path_m;            /* geometric length of the ray to the exit */
} sc_refr_ray;

/*
 * sc_refr_trace - trace a ray from the station at apparent elevation
 * el_app_rad through the exponential profile to SC_REFR_TOP_M.
 * Given: m (sc_refr_model_init), el_app_rad in [SC_REFR_MIN_EL_RAD, pi/2].
 * Returned: *ray.  Above the top the ray is straight: a target on it at
 *   electrical (measured) range R_m lies at
 *     T - S = p n^ + (R_m - q) d,  d = (cos a, sin a), a = el_app - tau,
 *   n^ the upward normal of d in the vertical plane of the azimuth, so its
 *   geometric elevation and range are
 *     E = el_app - tau + atan2(p, R_m - q),  D = hypot(p, R_m - q).
 * Status: SC_OK; SC_EINVAL (NULL, NaN, elevation outside the range).
 * Notes:
 *   1. Snell: n r cos(theta) = c.  The geometry is written as the vacuum
 *      ray of the same invariant c (closed form) plus integrals of the
 *      differences, whose integrands carry the factor n - 1; with
 *      u = 1 - exp(-h/H), (n - 1) dh = N0 1e-6 H du, so every integrand is
 *      smooth in u.  8-point Gauss-Legendre on 8 panels (edges at 0, 1.5,
 *      4, 8, 15, 25, 40, 60, 100 km): 64 evaluations, ~3 us.
 *   2. Accuracy against an adaptive integration and against an independent
 *      Cartesian integration of the ray equation: tests/test_refraction.c.
 * References: ITU-R P.834-9, section 1 (bending integral); Born & Wolf,
 *   Principles of Optics, 3.2 (Bouguer's formula n r sin(z) = const).
 */
int sc_refr_trace(const sc_refr_model *m, double el_app_rad, sc_refr_ray *ray);

/*
 * sc_refr_forward - what a radar measures for a target at geometric
 * elevation el_rad and geometric range range_m: apparent elevation and
 * electrical range (one way), by the ray trace (the simulator's model).
 * Given: m; el_rad >= SC_REFR_MIN_EL_RAD; range_m beyond the top.
 * Returned: *el_app_rad (> el_rad by the bending less the parallax
 *   asin(p / D)), *range_app_m (> range_m by the delay).
 * Status: SC_OK; SC_EINVAL (NaN, out of range, target below the top);
 *   SC_ENOCONV (the fixed point el_app = el + tau - asin(p/D) not within
 *   1e-13 rad in 30 iterations: it contracts by d tau / d el < 0.05).
 */
int sc_refr_forward(const sc_refr_model *m, double el_rad, double range_m,
                    double *el_app_rad, double *range_app_m);

/* a correction table of the ray trace over apparent elevation */
typedef struct {
    sc_refr_model model;
    int n;                    /* nodes */
    double el0_rad, del_rad;  /* first node, spacing */
    double tau[SC_REFR_TABLE_MAX], p[SC_REFR_TABLE_MAX], q[SC_REFR_TABLE_MAX];
} sc_refr_table;

/*
 * sc_refr_table_init - tabulate tau, p, q from SC_REFR_MIN_EL_RAD to pi/2
 * every 0.125 deg (697 traces, ~2 ms).
 * Status: SC_OK; SC_EINVAL (as sc_refr_model_init).
 * Notes: the quantities are smooth in the apparent elevation; four-point
 *   Lagrange interpolation on this grid is good to 1e-9 rad and 1e-5 m
 *   (measured 5.7e-10 rad, 5.6e-6 m in the first interval, far less above:
 *   tests/test_refraction.c, against direct traces).  At 0.25 deg (1e-9
 *   rad at 3-5 deg) the noise-free seed pass already showed 2.5e-8 rad of
 *   A0 error: the azimuth bias, correlated 1.0000 with the orbit, takes up
 *   elevation-dependent errors 10 to 40 times amplified.
 */
int sc_refr_table_init(const sc_refr_atmos *a, sc_refr_table *t);

/*
 * sc_refr_correct_ray - geometric elevation and range from the measured
 * (apparent) elevation and electrical range, by the table.
 * Given: t; el_app_rad >= SC_REFR_MIN_EL_RAD; range_app_m beyond the top.
 * Returned: *el_rad, *range_m (the formula in sc_refr_trace).
 * Status: SC_OK; SC_EDOMAIN (elevation below the table or above pi/2, or
 *   range not beyond the top); SC_EINVAL (NaN).
 */
int sc_refr_correct_ray(const sc_refr_table *t, double el_app_rad, double range_app_m,
                        double *el_rad, double *range_m);

/*
 * sc_refr_p834_bending - total bending by ITU-R P.834 eq. (1):
 *   tau = 1 / (1.314 + 0.6437 E + 0.02869 E^2
 *              + h (0.2305 + 0.09428 E + 0.01096 E^2) + 0.008583 h^2)
 * with E the apparent elevation in DEGREES, h the station height in KM and
 * tau in DEGREES (the Recommendation's units).
 * Given: el_app_rad (any; the formula is defined for E >= 0), h_m.
 * Returned: *tau_rad (converted to radians).
 * Status: SC_OK; SC_EINVAL (NaN, E < 0, h outside [0, 3000] m: P.834's
 *   range of validity for the station height).
 * Notes: the fit is for P.834's reference atmosphere (it ignores the
 *   surface conditions) and for low elevations; above ~10 deg it falls off
 *   as 1/E^2 where the bending falls off as cot E: at 45 deg it gives
 *   0.197 mrad where the ray trace through the same N0 = 315 gives ~0.31
 *   (tests/test_refraction.c prints the comparison).
 */
int sc_refr_p834_bending(double el_app_rad, double h_m, double *tau_rad);

/*
 * sc_refr_saastamoinen - zenith delays.
 * Given: p_hpa, t_k, e_hpa (vapour pressure), lat_rad, h_m (station).
 * Returned: *zhd_m = 0.0022768 P / (1 - 0.00266 cos 2 lat - 0.00028 h_km);
 *   *zwd_m = 0.002277 (1255 / T + 0.05) e.
 * Status: SC_OK; SC_EINVAL (NaN, p <= 0, t <= 0, e < 0).
 * References: Saastamoinen (1972), Geophys. Monogr. 15; Davis et al.
 *   (1985), Radio Science 20(6) (the hydrostatic form).
 */
int sc_refr_saastamoinen(double p_hpa, double t_k, double e_hpa, double lat_rad,
                         double h_m, double *zhd_m, double *zwd_m);

/*
 * sc_refr_chao_dry, sc_refr_chao_wet - Chao's mapping functions
 *   m(E) = 1 / (sin E + a / (tan E + b)), dry a 0.00143, b 0.0445;
 *   wet a 0.00035, b 0.017.  E the elevation, rad (> 0).
 * References: Chao (1974), JPL TR 32-1587.
 */
double sc_refr_chao_dry(double el_rad);
double sc_refr_chao_wet(double el_rad);

/*
 * sc_refr_iono_delay - ionospheric group delay of the range (one way).
 * Given: tec_tecu vertical TEC (1 TECU = 1e16 el/m^2), f_hz carrier,
 *   el_rad, shell_h_m thin-shell height (350 km usual), r_earth_m.
 * Returned: *delay_m = 40.3 TEC / f^2 / cos z', sin z' = R cos E / (R + h).
 * Status: SC_OK; SC_EINVAL (NaN, TEC < 0, f <= 0, shell <= 0).
 * Notes: first order only (no bending of the angles, no higher terms:
 *   below 1 mm for f > 1 GHz at TEC 100).
 */
int sc_refr_iono_delay(double tec_tecu, double f_hz, double el_rad, double shell_h_m,
                       double r_earth_m, double *delay_m);

SC_END_DECLS

#endif
