/*
 * force.c - the force model in the instant inertial frame at T0: central
 * body, zonal harmonics (closed form) or the full field (gravity.c),
 * exponential or Harris-Priester drag, Sun and Moon (ERFA ephemerides,
 * tabulated and interpolated), cannonball solar radiation pressure with a
 * conical shadow, with the partials da/dr and da/dv for the STM.
 */
#include <math.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/selfcal.h"

/* Lagrange interpolation of the Sun and Moon tables: 8 points (degree 7).
 * With nodes 1 h apart the Moon's error is ~ r (n h)^8 / 1000 < 1 mm
 * (n = 2.7e-6 rad/s); tests/test_force.c measures it. */
#define EPH_ORDER 8
#define EPH_MIN_STEP_S 3600.0
/* longest step tabulated; longer spans are evaluated directly by ERFA */
#define EPH_MAX_STEP_S 21600.0

/*
 * EGM2008 fully normalised zonal coefficients C_n0 (tide-free), as given
 * for use with the WGS 84 a and GM in NGA.STND.0036_1.0.0_WGS84 (2014),
 * Table 5.1; J_n = -sqrt(2n+1) C_n0.
 */
static const double egm2008_cn0[7] = {
    0.0, 0.0, -0.484165143790815e-03, 0.957161207093473e-06,
    0.539965866638991e-06, 0.686702913736681e-07, -0.149953927978527e-06};

/*
 * Harris-Priester densities for mean solar activity, Montenbruck & Gill
 * (2000) Table 3.8: height (km), minimum (antapex) and maximum (apex)
 * density (g/km^3 = 1e-12 kg/m^3).
 */
#define HP_NH 50
static const double hp_h_km[HP_NH] = {
    100, 120, 130, 140, 150, 160, 170, 180, 190, 200, 210, 220, 230, 240, 250,
    260, 270, 280, 290, 300, 320, 340, 360, 380, 400, 420, 440, 460, 480, 500,
    520, 540, 560, 580, 600, 620, 640, 660, 680, 700, 720, 740, 760, 780, 800,
    840, 880, 920, 960, 1000};
static const double hp_min[HP_NH] = {
    497400.0, 24900.0, 8377.0, 3899.0, 2122.0, 1263.0, 800.8, 528.3, 361.7,
    255.7, 183.9, 134.1, 99.49, 74.88, 57.09, 44.03, 34.30, 26.97, 21.39,
    17.08, 10.99, 7.214, 4.824, 3.274, 2.249, 1.558, 1.091, 0.7701, 0.5474,
    0.3916, 0.2819, 0.2042, 0.1488, 0.1092, 0.08070, 0.06012, 0.04519,
    0.03430, 0.02632, 0.02043, 0.01607, 0.01281, 0.01036, 0.008496,
    0.007069, 0.004680, 0.003200, 0.002210, 0.001560, 0.001150};
static const double hp_max[HP_NH] = {
    497400.0, 24900.0, 8710.0, 4059.0, 2215.0, 1344.0, 875.8, 601.0, 429.7,
    316.2, 239.6, 185.3, 145.5, 115.7, 93.08, 75.55, 61.82, 50.95, 42.26,
    35.26, 25.11, 18.19, 13.37, 9.955, 7.492, 5.684, 4.355, 3.362, 2.612,
    2.042, 1.605, 1.267, 1.005, 0.7997, 0.6390, 0.5123, 0.4121, 0.3325,
    0.2691, 0.2185, 0.1779, 0.1452, 0.1190, 0.09776, 0.08059, 0.05741,
    0.04210, 0.03130, 0.02360, 0.01810};
/* the bulge's apex lags the sub-solar point by 30 deg (M&G 3.5.2) */
#define HP_LAG_RAD (30.0 * SC_DEG_RAD)

/* Legendre polynomials P_n(u) = sum_k leg[n][k] u^(n-2k), n = 2..6 (exact) */
static const double leg[7][4] = {
    {1.0, 0.0, 0.0, 0.0},
    {1.0, 0.0, 0.0, 0.0},
    {1.5, -0.5, 0.0, 0.0},
    {2.5, -1.5, 0.0, 0.0},
    {4.375, -3.75, 0.375, 0.0},
    {7.875, -8.75, 1.875, 0.0},
    {14.4375, -19.6875, 6.5625, -0.3125}};

/* ------------------------------------------------------------------------ */
/* small 3-vector helpers */

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int
finite3(const double a[3])
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

/* y = M x, or M' x with transpose */
static void
mat_vec(double m[3][3], const double x[3], int transpose, double y[3])
{
    int i;
    for (i = 0; i < 3; i++)
        y[i] = transpose ? m[0][i] * x[0] + m[1][i] * x[1] + m[2][i] * x[2]
                         : m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2];
}

/* g_I = M' g_E M */
static void
rotate_gradient(double m[3][3], double ge[3][3], double gi[3][3])
{
    double t[3][3];
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            t[i][j] = ge[i][0] * m[0][j] + ge[i][1] * m[1][j] + ge[i][2] * m[2][j];
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0.0;
            for (k = 0; k < 3; k++)
                s += m[k][i] * t[k][j];
            gi[i][j] = s;
        }
}

/* ------------------------------------------------------------------------ */
/* defaults */

void
sc_force_defaults(sc_force_model *fm)
{
    int n;
    if (!fm)
        return;
    memset(fm, 0, sizeof *fm);
    fm->kind = SC_GRAV_POINT;
    fm->gm_m3_s2 = SC_WGS84_GM_M3_S2;
    fm->re_m = SC_WGS84_A_M;
    fm->zonal_nmax = 6;
    for (n = 2; n <= 6; n++)
        fm->j[n] = -sqrt(2.0 * n + 1.0) * egm2008_cn0[n];
    fm->field_nmax = fm->field_mmax = 20;
    /* exponential atmosphere at 400 km: Vallado (2013) Table 8-4 */
    fm->drag_rho0_kg_m3 = 3.725e-12;
    fm->drag_h0_m = 400e3;
    fm->drag_scale_h_m = 58.515e3;
    /* Harris-Priester cos^n: M&G 3.5.2, n = 6 for polar orbits */
    fm->drag_hp_n = 6.0;
}

void
sc_force_zonal_from_field(sc_force_model *fm, const sc_gravity_field *g, int nmax)
{
    int n;
    if (!fm || !g)
        return;
    if (nmax > 6)
        nmax = 6;
    if (nmax > g->nmax)
        nmax = g->nmax;
    if (nmax < 2)
        nmax = 2;
    fm->kind = SC_GRAV_ZONAL;
    fm->gm_m3_s2 = g->gm_m3_s2;
    fm->re_m = g->re_m;
    fm->zonal_nmax = nmax;
    memset(fm->j, 0, sizeof fm->j);
    for (n = 2; n <= nmax; n++)
        fm->j[n] = -sqrt(2.0 * n + 1.0) * g->c[n][0];
}

/* ------------------------------------------------------------------------ */
/* Sun and Moon */

/*
 * Sun and Moon in the instant inertial frame, straight from ERFA:
 * Sun = -(heliocentric Earth) of eraEpv00, Moon = eraMoon98, both GCRS (AU),
 * then r_I = C(T0) r_GCRS.  TT is used for TDB (< 2 ms apart).
 * Returns eraEpv00's status (1: date outside 1900-2100).
 */
static int
eph_direct(const sc_iframe *f, double t_s, double sun[3], double moon[3])
{
    double jd1, jd2, pvh[2][3], pvb[2][3], pvm[2][3], c0[3][3], s[3], m[3];
    int i, st;
    sc_time_jd_tt(sc_time_add(f->t0, t_s), &jd1, &jd2);
    st = eraEpv00(jd1, jd2, pvh, pvb);
    eraMoon98(jd1, jd2, pvm);
    for (i = 0; i < 3; i++) {
        s[i] = -pvh[0][i] * SC_AU_M;
        m[i] = pvm[0][i] * SC_AU_M;
    }
    sc_iframe_gcrs_matrix(f, c0);
    mat_vec(c0, s, 0, sun);
    mat_vec(c0, m, 0, moon);
    return st;
}

static int
eph_tabulate(sc_force_model *fm, double t_begin_s, double t_end_s)
{
    double span = t_end_s - t_begin_s, h = span / 87.5;
    int k, n, warn = 0;
    if (h < EPH_MIN_STEP_S)
        h = EPH_MIN_STEP_S;
    fm->eph_n = 0;
    if (h > EPH_MAX_STEP_S)
        return SC_OK; /* direct evaluation, see sc_force_init's notes */
    /* 4 steps of margin on each side keep the stencil centred */
    n = (int)ceil(span / h) + 9;
    if (n > SC_FORCE_MAX_EPH_NODES)
        return SC_EINVAL; /* cannot happen with h >= span / 87.5 */
    fm->eph_t_begin_s = t_begin_s - 4.0 * h;
    fm->eph_step_s = h;
    for (k = 0; k < n; k++)
        warn |= eph_direct(fm->frame, fm->eph_t_begin_s + k * h, fm->sun_m[k], fm->moon_m[k]);
    fm->eph_n = n;
    return warn ? SC_WARN_DUBIOUS : SC_OK;
}

/* interpolated (or, outside the table, direct) Sun and Moon positions */
static void
eph_eval(const sc_force_model *fm, double t_s, double sun[3], double moon[3])
{
    double s, x, num[EPH_ORDER], pre[EPH_ORDER + 1], suf[EPH_ORDER + 1];
    /* Lagrange denominators prod_{k != j} (j - k) for nodes 0..7 */
    static const double den[EPH_ORDER] = {-5040.0, 720.0, -240.0, 144.0,
                                          -144.0, 240.0, -720.0, 5040.0};
    int k0, j, i;
    s = fm->eph_n > 0 ? (t_s - fm->eph_t_begin_s) / fm->eph_step_s : -1.0;
    if (!(s >= 0.0 && s <= (double)(fm->eph_n - 1))) {
        eph_direct(fm->frame, t_s, sun, moon);
        return;
    }
    k0 = (int)floor(s) - (EPH_ORDER / 2 - 1);
    if (k0 < 0)
        k0 = 0;
    if (k0 > fm->eph_n - EPH_ORDER)
        k0 = fm->eph_n - EPH_ORDER;
    x = s - k0;
    pre[0] = suf[EPH_ORDER] = 1.0;
    for (j = 0; j < EPH_ORDER; j++)
        pre[j + 1] = pre[j] * (x - j);
    for (j = EPH_ORDER - 1; j >= 0; j--)
        suf[j] = suf[j + 1] * (x - j);
    for (j = 0; j < EPH_ORDER; j++)
        num[j] = pre[j] * suf[j + 1] / den[j];
    for (i = 0; i < 3; i++) {
        double a = 0.0, b = 0.0;
        for (j = 0; j < EPH_ORDER; j++) {
            a += num[j] * fm->sun_m[k0 + j][i];
            b += num[j] * fm->moon_m[k0 + j][i];
        }
        sun[i] = a;
        moon[i] = b;
    }
}

/* indirect (tidal) point-mass term: a += GM (d/|d|^3 - s/|s|^3), d = s - r */
static void
third_body(double gm, const double s[3], const double r[3], double a[3], double g[3][3])
{
    double d[3], dd, d3, s3;
    int i, j;
    for (i = 0; i < 3; i++)
        d[i] = s[i] - r[i];
    dd = sqrt(dot3(d, d));
    d3 = dd * dd * dd;
    s3 = sqrt(dot3(s, s));
    s3 = s3 * s3 * s3;
    for (i = 0; i < 3; i++)
        a[i] += gm * (d[i] / d3 - s[i] / s3);
    if (!g)
        return;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            g[i][j] += gm * (3.0 * d[i] * d[j] / (d3 * dd * dd) - (i == j ? 1.0 / d3 : 0.0));
}

/* ------------------------------------------------------------------------ */
/* gravity of the Earth */

static void
point_mass(double gm, const double r[3], double a[3], double g[3][3])
{
    double rr = sqrt(dot3(r, r)), r3 = rr * rr * rr;
    int i, j;
    for (i = 0; i < 3; i++)
        a[i] = -gm * r[i] / r3;
    if (!g)
        return;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            g[i][j] = gm * (3.0 * r[i] * r[j] / (r3 * rr * rr) - (i == j ? 1.0 / r3 : 0.0));
}

/*
 * Zonal field U = GM/r [1 - sum_n J_n (R/r)^n P_n(z/r)], written as a sum of
 * terms K u^j / r^(n+1) (u = z/r, K = -GM J_n R^n leg[n][k], j = n - 2k;
 * K = GM, j = n = 0 for the central term).  Each term is z^j r^-q with
 * q = n + 1 + j, whose derivatives are closed-form:
 *   d_i   = r^-(n+2) [j u^(j-1) z_i - q u^j e_i]
 *   d_il  = r^-(n+3) [j(j-1) u^(j-2) z_i z_l - q j u^(j-1) (z_i e_l + e_i z_l)
 *                     - q u^j delta_il + q (q+2) u^j e_i e_l]
 * with e = r/|r| and z the unit vector of the axis.  Four scalar sums then
 * give the whole gradient.
 */
static void
zonal(const sc_force_model *fm, const double r[3], double a[3], double g[3][3])
{
    double rr = sqrt(dot3(r, r)), e[3], u, up[8], rho = fm->re_m / rr;
    double ax = 0.0, az = 0.0, hzz = 0.0, hzx = 0.0, hi = 0.0, hxx = 0.0;
    double kn = fm->gm_m3_s2 / rr; /* GM (R/r)^n / r */
    int n, k, i, l;
    for (i = 0; i < 3; i++)
        e[i] = r[i] / rr;
    u = e[2];
    up[0] = 1.0;
    for (i = 1; i < 8; i++)
        up[i] = up[i - 1] * u;
    for (n = 0; n <= fm->zonal_nmax; n++, kn *= rho) {
        if (n == 1)
            continue;
        for (k = 0; 2 * k <= n; k++) {
            int j = n - 2 * k;
            double q = n + 1 + j, kk = n == 0 ? kn : -kn * fm->j[n] * leg[n][k];
            double t0 = kk * up[j], t1 = j >= 1 ? kk * j * up[j - 1] : 0.0;
            double t2 = j >= 2 ? kk * j * (j - 1) * up[j - 2] : 0.0;
            az += t1;
            ax -= q * t0;
            hzz += t2;
            hzx -= q * t1;
            hi -= q * t0;
            hxx += q * (q + 2.0) * t0;
        }
    }
    for (i = 0; i < 3; i++)
        a[i] = (ax * e[i] + (i == 2 ? az : 0.0)) / rr;
    if (!g)
        return;
    for (i = 0; i < 3; i++)
        for (l = 0; l < 3; l++) {
            double zi = i == 2, zl = l == 2;
            g[i][l] = (hzz * zi * zl + hzx * (zi * e[l] + e[i] * zl)
                       + (i == l ? hi : 0.0) + hxx * e[i] * e[l]) / (rr * rr);
        }
}

/* Earth's gravity at r_e (Earth-fixed components) */
static int
earth_gravity(const sc_force_model *fm, const double re[3], double a[3], double g[3][3])
{
    switch (fm->kind) {
    case SC_GRAV_POINT:
        point_mass(fm->gm_m3_s2, re, a, g);
        return SC_OK;
    case SC_GRAV_ZONAL:
        zonal(fm, re, a, g);
        return SC_OK;
    case SC_GRAV_FIELD:
        return sc_gravity_field_accel_grad(fm->field, fm->field_nmax, fm->field_mmax,
                                           fm->grad_nmax > 0 ? fm->grad_nmax : fm->field_nmax,
                                           re, a, g);
    }
    return SC_EINVAL;
}

/* ------------------------------------------------------------------------ */
/* Harris-Priester atmosphere */

/* the table interval i with h_i <= h < h_i+1, the end ones beyond the table */
static int
hp_interval(double h_km)
{
    int lo = 0, hi = HP_NH - 2;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (hp_h_km[mid] <= h_km)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

/* rho and (drho/dh, drho/dc) at height h (m) and c = cos psi in [-1, 1] */
static void
hp_eval(double h_m, double c, double n, double *rho, double drho[2])
{
    int i = hp_interval(h_m / 1e3);
    double dh = (hp_h_km[i + 1] - hp_h_km[i]) * 1e3, x = h_m - hp_h_km[i] * 1e3;
    /* 1/H for the two profiles, from consecutive table values */
    double km = log(hp_min[i] / hp_min[i + 1]) / dh, kx = log(hp_max[i] / hp_max[i + 1]) / dh;
    double rm = 1e-12 * hp_min[i] * exp(-km * x), rx = 1e-12 * hp_max[i] * exp(-kx * x);
    double b = 0.5 + 0.5 * c, f, df;
    f = pow(b, 0.5 * n);
    /* d/dc ((1 + c)/2)^(n/2); infinite at c = -1 for 0 < n < 2: 0 there */
    if (n == 2.0)
        df = 0.5;
    else if (n > 0.0 && b > 0.0)
        df = 0.25 * n * pow(b, 0.5 * n - 1.0);
    else
        df = 0.0;
    *rho = rm + (rx - rm) * f;
    if (drho) {
        drho[0] = -km * rm * (1.0 - f) - kx * rx * f;
        drho[1] = (rx - rm) * df;
    }
}

int
sc_force_hp_density(double h_m, double cos_psi, double n, double *rho_kg_m3, double drho[2])
{
    double r, d[2];
    if (!rho_kg_m3 || !isfinite(h_m) || !isfinite(cos_psi) || !isfinite(n)
        || !(cos_psi >= -1.0 && cos_psi <= 1.0) || !(n >= 0.0))
        return SC_EINVAL;
    hp_eval(h_m, cos_psi, n, &r, d);
    *rho_kg_m3 = r;
    if (drho) {
        drho[0] = d[0];
        drho[1] = d[1];
    }
    return SC_OK;
}

/*
 * The bulge's apex e_b (ITRS unit vector) from the Sun in ITRS: the Sun's
 * direction turned by the lag about the Earth's axis (z), i.e. right
 * ascension + 30 deg at the same declination.
 */
static void
hp_apex(const double sun_e[3], double eb[3])
{
    double s = sqrt(dot3(sun_e, sun_e)), cl = cos(HP_LAG_RAD), sl = sin(HP_LAG_RAD);
    eb[0] = (cl * sun_e[0] - sl * sun_e[1]) / s;
    eb[1] = (sl * sun_e[0] + cl * sun_e[1]) / s;
    eb[2] = sun_e[2] / s;
}

/*
 * HP density at the ITRS point re (geodetic height h, normal ne) and its
 * gradient with respect to re: drho/dh ne + drho/dc (e_b - c e_r)/|re|.
 */
static void
hp_at(const sc_force_model *fm, const double re[3], const double sun_e[3], double h,
      const double ne[3], double *rho, double grad_e[3])
{
    double eb[3], rr = sqrt(dot3(re, re)), c, d[2];
    int i;
    hp_apex(sun_e, eb);
    c = dot3(eb, re) / rr;
    c = c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c;
    hp_eval(h, c, fm->drag_hp_n, rho, d);
    for (i = 0; i < 3; i++)
        grad_e[i] = d[0] * ne[i] + d[1] * (eb[i] - c * re[i] / rr) / rr;
}

/* ------------------------------------------------------------------------ */
/* solar radiation pressure */

static double
clamp1(double x)
{
    return x > 1.0 ? 1.0 : x < -1.0 ? -1.0 : x;
}

/* conical shadow of a spherical Earth (M&G 3.4.2); r != 0, r != sun */
static double
shadow_conical(const double r[3], const double sun[3])
{
    double d[3], rr = sqrt(dot3(r, r)), dd, a, b, c, x, y, area;
    int i;
    if (rr <= SC_WGS84_A_M)
        return 0.0;
    for (i = 0; i < 3; i++)
        d[i] = sun[i] - r[i];
    dd = sqrt(dot3(d, d));
    a = asin(fmin(SC_SUN_RADIUS_M / dd, 1.0));
    b = asin(SC_WGS84_A_M / rr);
    c = acos(clamp1(-dot3(r, d) / (rr * dd)));
    if (c >= a + b)
        return 1.0;
    if (c <= b - a)
        return 0.0;
    if (c <= a - b)
        return 1.0 - b * b / (a * a);
    /* overlap of two discs of radii a, b whose centres are c apart */
    x = (c * c + a * a - b * b) / (2.0 * c);
    y = sqrt(fmax(a * a - x * x, 0.0));
    area = a * a * acos(clamp1(x / a)) + b * b * acos(clamp1((c - x) / b)) - c * y;
    return fmin(fmax(1.0 - area / (SC_PI * a * a), 0.0), 1.0);
}

int
sc_force_shadow(const double r_m[3], const double sun_m[3], double *nu)
{
    double d[3];
    int i;
    if (!r_m || !sun_m || !nu || !finite3(r_m) || !finite3(sun_m))
        return SC_EINVAL;
    for (i = 0; i < 3; i++)
        d[i] = sun_m[i] - r_m[i];
    if (!(dot3(r_m, r_m) > 0.0) || !(dot3(d, d) > 0.0))
        return SC_EINVAL;
    *nu = shadow_conical(r_m, sun_m);
    return SC_OK;
}

/* a += -nu P (Cr A/m) (AU/|d|)^2 d/|d|, d = s - r; no partials (force.h) */
static void
srp_accel(const sc_force_model *fm, const double sun[3], const double r[3], double a[3])
{
    double d[3], dd, q, k;
    int i;
    for (i = 0; i < 3; i++)
        d[i] = sun[i] - r[i];
    dd = sqrt(dot3(d, d));
    q = SC_AU_M / dd;
    k = -shadow_conical(r, sun) * SC_SRP_P_SUN_N_M2 * fm->srp_cr_am_m2_kg * q * q / dd;
    for (i = 0; i < 3; i++)
        a[i] += k * d[i];
}

/* ------------------------------------------------------------------------ */
/* drag */

/*
 * a = -1/2 rho(h) B |w| w with w = v + A r the velocity relative to the
 * co-rotating atmosphere (A = M' Mdot, so w = M' v_ITRS; or -[omega z x]
 * without a frame), rho = rho0 exp(-(h - h0)/H), h the height above the
 * WGS-84 ellipsoid (eraGc2gd), whose gradient is the ellipsoid normal n.
 *   da/dw = -1/2 B rho (|w| I + w w'/|w|)
 *   da/dr = da/dw A + 1/2 B |w| w (rho/H) n',   da/dv = da/dw
 * Harris-Priester: rho(h, cos psi) and da/dr = da/dw A - 1/2 B |w| w grad',
 * grad = M' (drho/dh n_E + drho/dc (e_b - c e_r)/|r|).
 */
static void
drag_matrices(double m[3][3], double mdot[3][3], double rm[3][3],
              double amat[3][3])
{
    int i, j;
    memset(rm, 0, 9 * sizeof(double));
    memset(amat, 0, 9 * sizeof(double));
    if (!m || !mdot) {
        /* no frame: the inertial z axis is the rotation axis */
        for (i = 0; i < 3; i++)
            rm[i][i] = 1.0;
        amat[0][1] = SC_WGS84_OMEGA_RAD_S;
        amat[1][0] = -SC_WGS84_OMEGA_RAD_S;
        return;
    }
    memcpy(rm, m, 9 * sizeof(double));
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            amat[i][j] = m[0][i] * mdot[0][j] + m[1][i] * mdot[1][j] + m[2][i] * mdot[2][j];
}

static int
drag(const sc_force_model *fm, const double r[3], const double v[3], const double sun[3],
     double m[3][3], double mdot[3][3], double a[3],
     double dadr[3][3], double dadv[3][3])
{
    double rm[3][3], amat[3][3], re[3], w[3], ww, rho, lon, lat, h, ne[3], n[3];
    double dw[3][3], c, sun_e[3], grad_e[3], grad[3];
    int i, j, k;
    drag_matrices(m, mdot, rm, amat);
    mat_vec(rm, r, 0, re);
    if (eraGc2gd(1, re, &lon, &lat, &h) != 0)
        return SC_EINVAL;
    /* the ellipsoid normal: dh/dr_ITRS */
    ne[0] = cos(lat) * cos(lon);
    ne[1] = cos(lat) * sin(lon);
    ne[2] = sin(lat);
    if (fm->drag == SC_DRAG_HP) {
        mat_vec(rm, sun, 0, sun_e);
        hp_at(fm, re, sun_e, h, ne, &rho, grad_e);
        mat_vec(rm, grad_e, 1, grad);
    } else {
        rho = fm->drag_rho0_kg_m3 * exp(-(h - fm->drag_h0_m) / fm->drag_scale_h_m);
    }
    mat_vec(amat, r, 0, w);
    for (i = 0; i < 3; i++)
        w[i] += v[i];
    ww = sqrt(dot3(w, w));
    c = -0.5 * fm->drag_b_m2_kg * rho;
    for (i = 0; i < 3; i++) {
        a[i] += c * ww * w[i];
        for (j = 0; j < 3; j++)
            dw[i][j] = ww > 0.0 ? c * ((i == j ? ww : 0.0) + w[i] * w[j] / ww) : 0.0;
    }
    if (dadv)
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                dadv[i][j] += dw[i][j];
    if (!dadr)
        return SC_OK;
    mat_vec(rm, ne, 1, n);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            /* d rho/dr: -rho n/H (EXP), grad (HP) */
            double s = fm->drag == SC_DRAG_HP ? -0.5 * fm->drag_b_m2_kg * ww * w[i] * grad[j]
                                              : -c * ww * w[i] * n[j] / fm->drag_scale_h_m;
            for (k = 0; k < 3; k++)
                s += dw[i][k] * amat[k][j];
            dadr[i][j] += s;
        }
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* model */

/* the Sun's position is wanted: third bodies, the bulge, radiation */
static int
needs_sun(const sc_force_model *fm)
{
    return fm->third_body || fm->drag == SC_DRAG_HP || fm->srp;
}

static int
check_model(const sc_force_model *fm)
{
    int k;
    if (!(fm->gm_m3_s2 > 0.0) || !isfinite(fm->gm_m3_s2))
        return SC_EINVAL;
    switch (fm->kind) {
    case SC_GRAV_POINT:
        break;
    case SC_GRAV_ZONAL:
        if (!(fm->re_m > 0.0) || !isfinite(fm->re_m) || fm->zonal_nmax < 2 || fm->zonal_nmax > 6)
            return SC_EINVAL;
        for (k = 2; k <= fm->zonal_nmax; k++)
            if (!isfinite(fm->j[k]))
                return SC_EINVAL;
        break;
    case SC_GRAV_FIELD:
        if (!fm->field || !fm->frame || fm->field_nmax < 0 || fm->field_mmax < 0
            || fm->field_nmax > fm->field->nmax || fm->field_nmax > SC_GRAVITY_NMAX
            || fm->grad_nmax < 0)
            return SC_EINVAL;
        break;
    default:
        return SC_EINVAL;
    }
    if (fm->drag < SC_DRAG_OFF || fm->drag > SC_DRAG_HP)
        return SC_EINVAL;
    if (fm->drag == SC_DRAG_EXP
        && (!(fm->drag_b_m2_kg >= 0.0) || !(fm->drag_rho0_kg_m3 >= 0.0)
            || !(fm->drag_scale_h_m > 0.0) || !isfinite(fm->drag_b_m2_kg)
            || !isfinite(fm->drag_rho0_kg_m3) || !isfinite(fm->drag_h0_m)
            || !isfinite(fm->drag_scale_h_m)))
        return SC_EINVAL;
    if (fm->drag == SC_DRAG_HP
        && (!(fm->drag_b_m2_kg >= 0.0) || !isfinite(fm->drag_b_m2_kg)
            || !(fm->drag_hp_n >= 0.0) || !isfinite(fm->drag_hp_n)))
        return SC_EINVAL;
    if ((fm->srp != 0 && fm->srp != 1)
        || (fm->srp && (!(fm->srp_cr_am_m2_kg >= 0.0) || !isfinite(fm->srp_cr_am_m2_kg))))
        return SC_EINVAL;
    if (needs_sun(fm) && !fm->frame)
        return SC_EINVAL;
    if (fm->third_body & ~(SC_THIRD_SUN | SC_THIRD_MOON))
        return SC_EINVAL;
    if (fm->third_body && !fm->frame)
        return SC_EINVAL;
    return SC_OK;
}

int
sc_force_init(sc_force_model *fm, double t_begin_s, double t_end_s)
{
    int st;
    if (!fm || !isfinite(t_begin_s) || !isfinite(t_end_s) || t_begin_s > t_end_s)
        return SC_EINVAL;
    st = check_model(fm);
    if (st)
        return st;
    fm->eph_n = 0;
    if (needs_sun(fm))
        return eph_tabulate(fm, t_begin_s, t_end_s);
    return SC_OK;
}

/* everything but the Earth's gravity, in the inertial frame */
static int
perturbations(const sc_force_model *fm, double t_s, const double r[3], const double v[3],
              double m[3][3], double mdot[3][3], double a[3],
              double dadr[3][3], double dadv[3][3])
{
    double sun[3] = {0.0, 0.0, 0.0}, moon[3];
    int st;
    if (needs_sun(fm))
        eph_eval(fm, t_s, sun, moon);
    if (fm->drag) {
        st = drag(fm, r, v, sun, m, mdot, a, dadr, dadv);
        if (st)
            return st;
    }
    if (fm->third_body) {
        if (fm->third_body & SC_THIRD_SUN)
            third_body(SC_GM_SUN_M3_S2, sun, r, a, dadr);
        if (fm->third_body & SC_THIRD_MOON)
            third_body(SC_GM_MOON_M3_S2, moon, r, a, dadr);
    }
    if (fm->srp)
        srp_accel(fm, sun, r, a);
    return SC_OK;
}

static int
check_state(const sc_force_model *fm, double t_s, const double r[3], const double v[3])
{
    double rr;
    if (!isfinite(t_s) || !finite3(r) || (v && !finite3(v)) || (fm->drag && !v))
        return SC_EINVAL;
    if ((fm->kind == SC_GRAV_FIELD && (!fm->field || !fm->frame))
        || (needs_sun(fm) && !fm->frame))
        return SC_EINVAL;
    rr = sqrt(dot3(r, r));
    if (!(rr > 0.0))
        return SC_EINVAL;
    /* the harmonic series and the atmosphere mean nothing deep inside the
     * Earth (and exp(-h/H) would overflow): refuse r < R/2 */
    if (fm->kind == SC_GRAV_ZONAL && !(rr >= 0.5 * fm->re_m))
        return SC_EINVAL;
    if (fm->drag && !(rr >= 0.5 * SC_WGS84_A_M))
        return SC_EINVAL;
    return SC_OK;
}

/* Earth's gravity at inertial r: through ITRS when m is given (a = M' a_E,
 * G = M' G_E M), else with the inertial frame taken as Earth-fixed */
static int
earth_inertial(const sc_force_model *fm, double m[3][3], const double r[3], double a[3],
               double g[3][3])
{
    double re[3], ae[3], ge[3][3];
    int st;
    if (!m)
        return earth_gravity(fm, r, a, g);
    mat_vec(m, r, 0, re);
    st = earth_gravity(fm, re, ae, g ? ge : NULL);
    if (st)
        return st;
    mat_vec(m, ae, 1, a);
    if (g)
        rotate_gradient(m, ge, g);
    return SC_OK;
}

int
sc_force_accel(const sc_force_model *fm, double t_s, const double r_m[3],
               const double v_m_s[3], double a[3], double dadr[3][3],
               double dadv[3][3])
{
    double m[3][3], mdot[3][3] = {{0.0}}, ai[3], gi[3][3], vi[3][3];
    int rot, st;
    if (!fm || !r_m || !a)
        return SC_EINVAL;
    st = check_state(fm, t_s, r_m, v_m_s);
    if (st)
        return st;
    /* M(t) is needed for the field's orientation and the air's motion */
    rot = fm->frame && (fm->kind != SC_GRAV_POINT || fm->drag);
    if (rot && sc_iframe_to_itrs(fm->frame, t_s, m, fm->drag ? mdot : NULL) < 0)
        return SC_EINVAL;
    st = earth_inertial(fm, rot ? m : NULL, r_m, ai, dadr ? gi : NULL);
    if (st)
        return st;
    memset(vi, 0, sizeof vi);
    st = perturbations(fm, t_s, r_m, v_m_s, rot ? m : NULL, rot && fm->drag ? mdot : NULL,
                       ai, dadr ? gi : NULL, vi);
    if (st)
        return st;
    memcpy(a, ai, sizeof ai);
    if (dadr)
        memcpy(dadr, gi, sizeof gi);
    if (dadv)
        memcpy(dadv, vi, sizeof vi);
    return SC_OK;
}

int
sc_force_accel_cb(void *ctx, double t_s, const double r_m[3], const double v_m_s[3],
                  double a[3], double dadr[3][3], double dadv[3][3])
{
    return sc_force_accel((const sc_force_model *)ctx, t_s, r_m, v_m_s, a, dadr, dadv);
}

int
sc_force_sun_moon(const sc_force_model *fm, double t_s, double sun_m[3], double moon_m[3])
{
    double s[3], m[3];
    if (!fm || !fm->frame || !sun_m || !moon_m || !isfinite(t_s))
        return SC_EINVAL;
    eph_eval(fm, t_s, s, m);
    memcpy(sun_m, s, sizeof s);
    memcpy(moon_m, m, sizeof m);
    return SC_OK;
}
