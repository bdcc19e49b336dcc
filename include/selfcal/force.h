/*
 * selfcal/force.h - the force model in the instant inertial frame at T0:
 * central body, zonal harmonics J2..J6 or a full spherical-harmonic field
 * (evaluated in ITRS through sc_iframe_to_itrs), optional drag (exponential
 * or Harris-Priester atmosphere), optional Sun and Moon point masses (ERFA
 * ephemerides), optional cannonball solar radiation pressure.  Each evaluation
 * returns the acceleration and its partials with respect to position and
 * velocity, for the variational equations of the state transition matrix.
 */
#ifndef SELFCAL_FORCE_H
#define SELFCAL_FORCE_H

#include "selfcal/frames.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

#define SC_GRAVITY_NMAX 40
/* the year of the time-variable terms' drifts and periods: the Julian year
 * (365.25 days of 86400 SI seconds), as Orekit's ICGEM reader */
#define SC_GRAVITY_YEAR_S 31557600.0

/* a spherical-harmonic gravity field, fully normalised coefficients
 * (c[n][m], s[n][m], 0 <= m <= n <= nmax), with its own GM and radius.
 * A field with time-variable terms is held as its value at one epoch. */
typedef struct {
    int nmax;
    double gm_m3_s2;
    double re_m;
    double c[SC_GRAVITY_NMAX + 1][SC_GRAVITY_NMAX + 1];
    double s[SC_GRAVITY_NMAX + 1][SC_GRAVITY_NMAX + 1];
    int time_variable;   /* 1: time-variable terms evaluated at epoch;
                            0: static (gfct values taken as constants) */
    sc_epoch epoch;      /* that epoch (TAI); {0, 0} when static */
} sc_gravity_field;

/*
 * sc_gravity_field_parse_at - read a gravity field from text and evaluate
 * its time-variable terms at an epoch.
 * sc_gravity_field_parse - the same, static: time-variable terms dropped.
 *
 * Given:
 *   text      NUL-terminated; blank lines, '#' comment lines, and
 *             coefficient lines of two kinds (blanks or tabs between
 *             fields; Fortran 'D' exponents accepted in the numbers):
 *               n m C S                     a static coefficient
 *               key L M C S [sC sS] [arg]   an ICGEM format 1.0 data line:
 *                 gfc  L M C S [sC sS]        static
 *                 gfct L M C S [sC sS] t0     value at t0, yyyymmdd[.hhmm]
 *                 trnd L M C S [sC sS]        drift per year ('dot' too)
 *                 acos L M C S [sC sS] p      cosine amplitude, period p
 *                 asin L M C S [sC sS] p      sine amplitude   (years)
 *             (sC, sS: the formal errors, read and not used).  A comment
 *             containing "earth_gravity_constant X" sets GM = X (m^3/s^2),
 *             one containing "radius Y" the reference radius Y (m); both
 *             are required.
 *   nmax      truncate to this degree, 0 <= nmax <= SC_GRAVITY_NMAX
 *             (lines of higher degree are checked for syntax, then skipped)
 *   t         (_at only) the epoch (TAI) at which to evaluate the field
 * Returned:
 *   g         the field; g->nmax = min(nmax, highest degree in the text);
 *             coefficients absent from the text are 0, except C00 = 1;
 *             g->time_variable = 1 and g->epoch = t (_at), 0 and {0, 0}
 *             (static)
 *   bad_line  (may be NULL) on SC_EPARSE, the 1-based number of the first
 *             bad line, or 0 if GM or the radius is missing
 * Status: SC_OK; SC_EPARSE (a line of neither kind, m > n, a non-finite
 *   number, a static or gfct term given twice for one (n, m), S_n0 != 0 in
 *   any term, a trnd/acos/asin line before its (n, m)'s gfct line or given
 *   twice, a bad date, a second t0, a period not positive or more than 4
 *   distinct periods, a line over 256 characters, GM or radius missing);
 *   SC_EINVAL (NULL, nmax out of range, t not finite).  g is untouched on
 *   error.
 * Notes:
 *  1 A coefficient with time-variable terms is, with dt = (t - t0) /
 *    SC_GRAVITY_YEAR_S,
 *      G(t) = gfct + trnd dt + sum over its periods p of
 *             acos_p cos(2 pi dt / p) + asin_p sin(2 pi dt / p),
 *    the terms added in the order of the lines (the rule stated in the
 *    EIGEN-6S header; keywords of Barthelmes and Foerste 2011).  Static
 *    (sc_gravity_field_parse): G = gfct, the other terms dropped.
 *  2 t0: yyyymmdd.hhmm is that time, yyyymmdd alone 12:00, both in TT (the
 *    reading of Orekit's ICGEMFormatReader, 13.x; the EIGEN-6S file gives
 *    t0 only as yyyymmdd, without a time scale).
 *    Read as 00:00 instead, EIGEN-6S moves by 1.2e-12 at most (C20, its
 *    annual and semi-annual terms); as UTC instead of TT, by 2e-15.
 *  3 Numbers are read with strtod, i.e. in the C locale's notation (the
 *    default unless the program calls setlocale).
 *  4 The ICGEM header (begin_of_head .. end_of_head) is not read: give GM
 *    and the radius in '#' comments, the data lines as they are.
 * References: F. Barthelmes, C. Foerste, The ICGEM-format, GFZ Potsdam,
 *   2011 (ICGEM-Format-2011.pdf); C. Foerste et al., EIGEN-6, Geophysical
 *   Research Abstracts 13, EGU2011-3242-2, 2011.
 */
int sc_gravity_field_parse_at(sc_gravity_field *g, const char *text, int nmax,
                              sc_epoch t, int *bad_line);
int sc_gravity_field_parse(sc_gravity_field *g, const char *text, int nmax, int *bad_line);

/*
 * sc_gravity_field_eigen6s_at - the EIGEN-6S field to degree nmax at epoch
 * t, from the copy compiled into the library (data/gravity/eigen-6s-40.txt:
 * GFZ/GRGS, Foerste et al. 2011; GM 3.986004415e14, radius 6378136.46 m,
 * tide-free; time-variable terms for degrees 2..40).
 * sc_gravity_field_eigen6s - the same, static: the gfct values (epoch
 * 2005-01-01) as constants, drift and periodic terms dropped.
 *
 * Given: nmax, 0 <= nmax <= 40; t (_at), TAI.
 * Returned: g (g->nmax = nmax; time_variable and epoch as in
 *   sc_gravity_field_parse_at).
 * Status: SC_OK, SC_EINVAL (NULL, nmax out of range, t not finite; g
 *   untouched).
 * Notes:
 *  1 The terms are evaluated as in sc_gravity_field_parse_at (notes 1, 2).
 *    Evaluate at the arc's T0: over a 15-minute pass the coefficients
 *    change by less than 3e-14, over a day by 2.5e-12 (C20).  From
 *    2005-01-01 to 2026 the drift alone moves C20 by -2.6e-10; the largest
 *    change against the static values by 2026 is 4.7e-10 (S31).
 *  2 cmake/EmbedGravity.cmake turns the text into a table at build time,
 *    keeping each number's decimal string, and the table goes through the
 *    same evaluation as the parser, so the result is bit for bit that of
 *    sc_gravity_field_parse_at (static: _parse) on the shipped file.
 * References: as sc_gravity_field_parse_at.
 */
int sc_gravity_field_eigen6s_at(sc_gravity_field *g, int nmax, sc_epoch t);
int sc_gravity_field_eigen6s(sc_gravity_field *g, int nmax);

typedef enum {
    SC_GRAV_POINT = 0,   /* central body only */
    SC_GRAV_ZONAL = 1,   /* GM + J2..Jn (n <= 6), unnormalised, axis = ITRS z */
    SC_GRAV_FIELD = 2    /* full field to (nmax, mmax), in ITRS */
} sc_gravity_kind;

enum { SC_THIRD_SUN = 1, SC_THIRD_MOON = 2 };

/* values of sc_force_model.drag */
enum { SC_DRAG_OFF = 0, SC_DRAG_EXP = 1, SC_DRAG_HP = 2 };

/* solar radiation pressure at 1 AU (N/m^2), Montenbruck & Gill (2000)
 * sec. 3.4.1, and the Sun's radius for the shadow (m), their sec. 3.4.2 */
#define SC_SRP_P_SUN_N_M2 4.56e-6
#define SC_SUN_RADIUS_M 696000e3

#define SC_FORCE_MAX_EPH_NODES 97

typedef struct {
    sc_gravity_kind kind;
    double gm_m3_s2;            /* central GM (POINT, ZONAL) */
    double re_m;                /* reference radius (ZONAL) */
    int zonal_nmax;             /* 2..6 (ZONAL) */
    double j[7];                /* J2..J6 in j[2]..j[6] (ZONAL) */
    const sc_gravity_field *field; /* FIELD: coefficients, GM and radius */
    int field_nmax, field_mmax; /* FIELD truncation */
    int grad_nmax;              /* FIELD: degree of the gradient da/dr (the
                                   STM's; the acceleration keeps
                                   field_nmax); 0: the field's own */
    int third_body;             /* SC_THIRD_SUN | SC_THIRD_MOON */
    int drag;                   /* SC_DRAG_OFF (0), SC_DRAG_EXP (1):
                                   exponential atmosphere, SC_DRAG_HP (2):
                                   Harris-Priester (needs the frame) */
    double drag_b_m2_kg;        /* B = Cd A / m (both modes) */
    double drag_rho0_kg_m3;     /* EXP: density at drag_h0_m */
    double drag_h0_m, drag_scale_h_m; /* EXP: reference height, scale height */
    double drag_hp_n;           /* HP: exponent n of cos^n(psi/2), >= 0;
                                   2 low-inclination, 6 polar orbits */
    int srp;                    /* 0 off, 1 cannonball solar radiation
                                   pressure with the conical Earth shadow
                                   (needs the frame) */
    double srp_cr_am_m2_kg;     /* Cr A / m (m^2/kg), >= 0 */
    const sc_iframe *frame;     /* ITRS <-> inertial; required for FIELD
                                   and third bodies; optional for ZONAL
                                   and drag (NULL: inertial z = Earth's
                                   axis, rate omega_WGS84) */
    /* Sun and Moon positions in the instant inertial frame (m), tabulated by
     * sc_force_init at equal steps from eph_t_begin_s, interpolated */
    double eph_t_begin_s, eph_step_s;
    int eph_n;
    double sun_m[SC_FORCE_MAX_EPH_NODES][3];
    double moon_m[SC_FORCE_MAX_EPH_NODES][3];
} sc_force_model;

/*
 * sc_force_defaults - a POINT model with the WGS-84 GM, and everything
 * else ready so that setting kind = SC_GRAV_ZONAL gives the cheap default.
 *
 * Returned: *fm, zeroed, then
 *   kind = SC_GRAV_POINT, gm = 3.986004418e14 m^3/s^2 (WGS-84),
 *   re = 6378137 m (WGS-84 a), zonal_nmax = 6,
 *   j[2..6] = -sqrt(2n+1) C_n0 with the EGM2008 tide-free C_n0 as
 *     tabulated for use with WGS-84 a and GM in NGA.STND.0036_1.0.0_WGS84
 *     (2014) Table 5.1: J2 = 1.08262617e-3, J3 = -2.53241052e-6,
 *     J4 = -1.61989760e-6, J5 = -2.27753591e-7, J6 = 5.40666576e-7,
 *   field_nmax = field_mmax = 20 (field NULL),
 *   drag off, B = 0; atmosphere rho0 = 3.725e-12 kg/m^3 at h0 = 400 km,
 *     scale height 58.515 km (Vallado 2013, Table 8-4),
 *   Harris-Priester exponent drag_hp_n = 6 (Montenbruck & Gill 2000,
 *     sec. 3.5.2: n = 6 for polar orbits, 2 for low inclinations),
 *   srp off, srp_cr_am_m2_kg = 0,
 *   no third bodies, frame NULL, no ephemeris table.
 */
void sc_force_defaults(sc_force_model *fm);

/*
 * sc_force_zonal_from_field - the zonal part of a field as a ZONAL model.
 *
 * Given: g, nmax (clamped to 2 .. min(6, g->nmax)).
 * Returned: fm->kind = SC_GRAV_ZONAL, gm and re from the field,
 *   zonal_nmax, j[n] = -sqrt(2n+1) C_n0 (other j[] zero).  The other
 *   members of *fm (drag, third bodies, frame) are left as they were.
 *   Nothing is done if fm or g is NULL.
 * Notes: the field's C00 is taken as 1 and its degree-1 terms as 0
 *   (geocentric); the result equals sc_gravity_field_accel(g, nmax, 0, ...)
 *   to rounding (tested to 1e-14).
 */
void sc_force_zonal_from_field(sc_force_model *fm, const sc_gravity_field *g, int nmax);

/*
 * sc_force_init - validate the model and tabulate the Sun and Moon.
 *
 * Given: *fm with the members above set; t_begin_s <= t_end_s, the span
 *   (s from T0) over which accelerations will be wanted.
 * Returned: fm->eph_* filled when fm->third_body is set, or drag is
 *   SC_DRAG_HP, or srp is on (the bulge and the radiation need the Sun;
 *   the table, and so the third-body terms, are the same whichever of the
 *   three asks for it).
 * Status: SC_OK; SC_WARN_DUBIOUS (a node outside 1900-2100, where ERFA's
 *   ephemerides lose accuracy); SC_EINVAL (kind unknown, GM or radius not
 *   positive and finite, zonal_nmax outside 2..6, FIELD without field or
 *   frame or with field_nmax > field->nmax, drag not 0, 1 or 2, negative
 *   or non-finite drag parameters or scale height <= 0 (EXP), B or
 *   drag_hp_n negative or non-finite (HP), srp not 0 or 1,
 *   srp_cr_am_m2_kg negative or non-finite, unknown third_body bits,
 *   third bodies, HP drag or srp without a frame, a bad span).
 * Notes:
 *  1 Sun = minus the heliocentric Earth of eraEpv00, Moon = eraMoon98,
 *    both on TT (used for TDB: < 2 ms apart), GCRS, turned into the
 *    instant inertial frame by C(T0) (sc_iframe_gcrs_matrix).
 *  2 Nodes are equally spaced, step h = max(1 h, span / 87.5), from
 *    t_begin - 4h to at least t_end + 4h; positions are interpolated by
 *    8-point Lagrange (degree 7).  Measured errors (tests/test_force.c):
 *    see sc_force_sun_moon.  Spans needing h > 6 h (longer than ~22 days)
 *    are not tabulated: every evaluation then calls ERFA directly
 *    (correct, ~20x slower).  Times outside the table are evaluated
 *    directly too.
 */
int sc_force_init(sc_force_model *fm, double t_begin_s, double t_end_s);

/*
 * sc_force_accel - acceleration in the instant inertial frame, with its
 * partials for the variational equations.
 *
 * Given: fm (after sc_force_init), t_s (s from T0, TAI), r_m[3] and
 *   v_m_s[3] (inertial; v may be NULL when drag is off).
 * Returned: a[3] (m/s^2); dadr[3][3] = da/dr (1/s^2) and dadv[3][3] = da/dv
 *   (1/s; zero unless drag is on); either may be NULL and is then skipped.
 *   Solar radiation pressure adds to a only (note 5).
 * Status: SC_OK; SC_EINVAL (NULL, a NaN or infinite input, r = 0, |r| below
 *   half the reference radius for ZONAL, FIELD or drag, third bodies, HP
 *   drag or srp without a frame, a frame error).
 *   Outputs are untouched on error.
 * Notes:
 *  1 Earth's gravity: POINT -GM r/|r|^3; ZONAL and FIELD are evaluated at
 *    r_ITRS = M(t) r (M from sc_iframe_to_itrs) and turned back,
 *    a = M' a_ITRS, da/dr = M' G M.  ZONAL without a frame uses the
 *    inertial z axis as the Earth's axis (exact for the seed's rotation
 *    model, whose axis is fixed; otherwise off by precession-nutation,
 *    up to ~1e-4 rad over a decade from T0).  ZONAL is closed form
 *    (Legendre polynomials in z/r); FIELD uses sc_gravity_field_accel.
 *  2 Drag: a = -1/2 rho B |w| w, w = v + M' Mdot r the velocity relative to
 *    the atmosphere co-rotating with the Earth (= M' v_ITRS); without a
 *    frame w = v - omega_WGS84 z x r.  rho = rho0 exp(-(h - h0)/H) with h
 *    the height above the WGS-84 ellipsoid (eraGc2gd); dh/dr is the
 *    ellipsoid normal.  The dependence of rho on B, and of M on t, are
 *    not partials here.
 *  3 Harris-Priester drag (SC_DRAG_HP): the same a and w, B = drag_b_m2_kg,
 *    rho from sc_force_hp_density at the same geodetic height h and
 *    cos psi = e_b . r/|r|, e_b the apex of the diurnal bulge: the Sun's
 *    direction turned by 30 deg east about the Earth's axis (in ITRS:
 *    right ascension + 30 deg, same declination).  da/dv is exact;
 *    da/dr = da/dw A - 1/2 B |w| w (drho/dh n + drho/dcos grad cos psi)'
 *    with grad cos psi = (e_b - cos psi r/|r|)/|r|: the whole dependence
 *    on r within a table interval (the bulge term measured up to 1.4% of
 *    the height term).  At the table heights the density's height gradient
 *    jumps (piecewise scale heights) and the upper interval's is used;
 *    the Sun's motion is a time dependence, not a partial.
 *  4 Sun and Moon: the indirect (tidal) form a = GM (d/|d|^3 - s/|s|^3),
 *    d = s - r, gradient GM (3 d d'/|d|^5 - I/|d|^3); GM from
 *    constants.h (DE430).
 *  5 Solar radiation pressure (srp = 1), cannonball:
 *      a = -nu P Cr(A/m) (AU/|d|)^2 d/|d|,   d = s - r,
 *    P = SC_SRP_P_SUN_N_M2, Cr A/m = srp_cr_am_m2_kg, nu from
 *    sc_force_shadow.  Its partials are neglected: in sunlight
 *    |da/dr| <= 3|a|/|d| = 9.1e-19 1/s^2 per 0.01 m^2/kg; across the
 *    penumbra (65 km, ~9 s, for an orbit at 500 km in the Sun's plane)
 *    nu goes from 0 to 1 and |da/dr| reaches 2.3e-12 1/s^2 per
 *    0.01 m^2/kg (tests/test_force_hp.c measures both; the gravity
 *    gradient is ~1e-6 1/s^2).
 */
int sc_force_accel(const sc_force_model *fm, double t_s, const double r_m[3],
                   const double v_m_s[3], double a[3], double dadr[3][3],
                   double dadv[3][3]);

/* the same with the generic callback signature of orbit.h (ctx = model) */
int sc_force_accel_cb(void *ctx, double t_s, const double r_m[3],
                      const double v_m_s[3], double a[3], double dadr[3][3],
                      double dadv[3][3]);

/*
 * sc_force_sun_moon - Sun and Moon positions (m) in the instant inertial
 * frame at t_s (s from T0), as sc_force_accel uses them: interpolated from
 * the table of sc_force_init inside its span, straight from ERFA outside
 * it or without a table.
 * Status: SC_OK, SC_EINVAL (NULL, no frame, NaN t).
 * Notes: against direct ERFA calls (tests/test_force.c, spans of 20 min,
 *   1 day and 20 days, steps 1 h to 5.5 h) the largest differences are
 *   0.5 mm (Moon) and 1 cm (Sun); both are ERFA's own call-to-call
 *   rounding noise (1e-13 of the distance), the interpolation error
 *   itself being ~r (n h)^8 / 1000 < 1e-4 m.
 */
int sc_force_sun_moon(const sc_force_model *fm, double t_s, double sun_m[3],
                      double moon_m[3]);

/*
 * sc_force_hp_density - the Harris-Priester density, mean solar activity.
 *
 * Given:
 *   h_m       height above the WGS-84 ellipsoid (m); sc_force_accel gives
 *             the geodetic height (eraGc2gd), as for the exponential mode
 *   cos_psi   cosine of the angle between the position and the bulge's
 *             apex, -1 <= cos_psi <= 1
 *   n         the exponent of cos^n(psi/2), n >= 0
 * Returned:
 *   rho_kg_m3 the density (kg/m^3)
 *   drho      (may be NULL) drho[0] = drho/dh (kg/m^4),
 *             drho[1] = drho/dcos_psi (kg/m^3)
 * Status: SC_OK; SC_EINVAL (NULL rho, a non-finite argument, cos_psi
 *   outside [-1, 1], n < 0); outputs untouched on error.
 * Notes:
 *  1 rho = rho_m(h) + (rho_M(h) - rho_m(h)) cos^n(psi/2), with
 *    cos^n(psi/2) = ((1 + cos psi)/2)^(n/2), and rho_m, rho_M the minimum
 *    (antapex) and maximum (apex) densities of Montenbruck & Gill (2000)
 *    Table 3.8 (mean solar activity, 50 heights 100..1000 km, g/km^3 =
 *    1e-12 kg/m^3), interpolated exponentially between table heights
 *    h_i <= h < h_i+1: rho_m(h) = rho_m(h_i) exp((h_i - h)/H_m,i) with
 *    H_m,i = (h_i+1 - h_i) / ln(rho_m(h_i) / rho_m(h_i+1)), the same for
 *    rho_M (M&G sec. 3.5.2).  At a table height the result is the
 *    tabulated value.
 *  2 Outside 100..1000 km the end intervals' scale heights continue the
 *    table (M&G's routine returns 0 there): the density stays continuous
 *    at 1000 km (1.15e-15 kg/m^3 on the night side) for orbits that
 *    cross it; below 100 km it is of no physical use.
 *  3 n: M&G recommend 2 for low-inclination and 6 for polar orbits.  For
 *    0 < n < 2 the derivative in cos_psi is infinite at cos_psi = -1;
 *    0 is returned there.
 * References: I. Harris, W. Priester, Time-dependent structure of the
 *   upper atmosphere, J. Atmos. Sci. 19, 286-301, 1962; O. Montenbruck,
 *   E. Gill, Satellite Orbits, Springer 2000, sec. 3.5.2, Table 3.8.
 */
int sc_force_hp_density(double h_m, double cos_psi, double n, double *rho_kg_m3,
                        double drho[2]);

/*
 * sc_force_shadow - the fraction nu of the Sun's disc seen from r: the
 * conical shadow of a spherical Earth, penumbra included.
 *
 * Given: r_m[3], sun_m[3] the satellite's and the Sun's geocentric
 *   positions (m), any one frame.
 * Returned: *nu, 0 (umbra) .. 1 (full sunlight).
 * Status: SC_OK; SC_EINVAL (NULL, non-finite, r = 0, r = sun); nu
 *   untouched on error.
 * Notes:
 *  1 Montenbruck & Gill (2000) sec. 3.4.2 (conical model): apparent
 *    radii a = asin(R_sun/|s - r|), b = asin(R_E/|r|), separation
 *    c = angle(-r, s - r); nu = 1 for c >= a + b, 0 for c <= b - a,
 *    1 - b^2/a^2 for c <= a - b (annular, only beyond ~1.4e9 m), else
 *    1 - A/(pi a^2) with A the overlap of the two discs.
 *  2 R_E = 6378137 m (WGS-84 a) and R_sun = SC_SUN_RADIUS_M; the
 *    flattening moves the shadow's edge by up to 21 km (~3 s of a LEO
 *    orbit) and refraction and the atmosphere's absorption are not
 *    modelled.  A point with |r| <= R_E gets nu = 0.
 */
int sc_force_shadow(const double r_m[3], const double sun_m[3], double *nu);

/*
 * sc_gravity_field_potential / sc_gravity_field_accel - the field's
 * potential U (m^2/s^2, positive: U = GM/r + ...), acceleration grad U
 * (m/s^2) and gravity gradient dadr (1/s^2, symmetric, may be NULL) at an
 * Earth-fixed (ITRS) point, truncated to degree nmax and order mmax,
 * central term included.
 *
 * Given: g, 0 <= nmax <= g->nmax, mmax >= 0 (values above nmax mean nmax),
 *   r_itrs_m[3].
 * Status: SC_OK; SC_EINVAL (NULL, out of range, NaN, |r| < re/2).
 * Notes: normalised Cunningham / Montenbruck-Gill V, W recursion in
 *   Cartesian coordinates (valid at the poles); the gradient is analytic
 *   (the same recursion one degree further).  Cost measured at -O2 on
 *   one core of a shared Xeon server: 20x20 2.0 us (acceleration), 3.9 us
 *   (with gradient); 40x40 6.9 us and 14 us.  Uses ~32 kB of stack.
 */
int sc_gravity_field_potential(const sc_gravity_field *g, int nmax, int mmax,
                               const double r_itrs_m[3], double *u);
int sc_gravity_field_accel(const sc_gravity_field *g, int nmax, int mmax,
                           const double r_itrs_m[3], double a[3], double dadr[3][3]);

/*
 * sc_gravity_field_accel_grad - the same with the gradient truncated to
 * degree grad_nmax (< 0 or above nmax: nmax, which is
 * sc_gravity_field_accel), the acceleration to nmax.  What a state
 * transition matrix needs: the gradient's high-degree part changes the
 * partials of a 1-2 revolution arc by a relative ~1e-4, while it costs as
 * much again as the acceleration (40x40 with a 12x12 gradient ~7.5 us
 * against 14 us).
 */
int sc_gravity_field_accel_grad(const sc_gravity_field *g, int nmax, int mmax, int grad_nmax,
                                const double r_itrs_m[3], double a[3], double dadr[3][3]);

SC_END_DECLS

#endif
