/*
 * frames.c - WGS-84 geodesy, the station frame (north, up, east), range /
 * azimuth / elevation, and the instant inertial frame at T0.  See
 * selfcal/frames.h.
 *
 * Instant inertial frame: C(t) = W R3(ERA) Q(t) (GCRS -> ITRS, IAU
 * 2006/2000A, CIO based; ERFA's eraC2tcio order), M(t) = C(t) C(T0)'.
 * Q(t) comes from the CIP X, Y and the CIO locator s, tabulated at nodes
 * and interpolated by cubic Lagrange polynomials; ERA is linear in UT1
 * (exact: eraEra00 is linear in its argument); W is frozen at T0 (s'
 * drifts by 47 microarcsec per century: 6e-15 rad per day).
 */
#include <math.h>
#include <string.h>

#include <erfa.h>
#include <erfam.h>

#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/status.h"

/* ECEF -> geodetic is refused this close to the centre (m): the normal to
 * the ellipsoid stops being unique inside its evolute (a e^2 = 43 km) and
 * no radar lives 5000 km underground */
#define GEOC_MIN_RADIUS_M 1.0e6

/* half-width (s) of the central difference that gives dX/dt, dY/dt, ds/dt
 * outside the tabulated span; X'' is at most ~1e-17 rad/s^2, so the
 * truncation error is ~1e-20 rad/s against rates of ~3e-12 rad/s */
#define XYS_RATE_STEP_S 600.0

/* step (s) along the X, Y, s rate for the derivative of Q: Q is linear to
 * 1e-17 over the resulting 3e-9 rad, and rounding costs 1e-19 rad/s */
#define Q_RATE_STEP_S 1000.0

static int
finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* ------------------------------------------------------------------------ */
/* geodesy */

int
sc_geodetic_to_ecef(double lat_rad, double lon_rad, double h_m, double r_m[3])
{
    double r[3];
    if (!r_m || !isfinite(lat_rad) || !isfinite(lon_rad) || !isfinite(h_m) ||
        fabs(lat_rad) > SC_PI / 2)
        return SC_EINVAL;
    if (eraGd2gc(ERFA_WGS84, lon_rad, lat_rad, h_m, r) != 0)
        return SC_EINVAL;
    memcpy(r_m, r, sizeof r);
    return SC_OK;
}

/* one Newton step on the residual of gd2gc(lat, lon, h) - r: moves h along
 * the normal and lat along the meridian (radius of curvature M + h) */
static void
refine_geodetic(const double r[3], double *lat, double lon, double *h)
{
    const double e2 = SC_WGS84_F * (2.0 - SC_WGS84_F);
    double g[3], d[3], sl = sin(*lat), cl = cos(*lat), w, m_rad;
    int i;
    if (eraGd2gc(ERFA_WGS84, lon, *lat, *h, g) != 0)
        return;
    for (i = 0; i < 3; i++)
        d[i] = r[i] - g[i];
    w = sqrt(1.0 - e2 * sl * sl);
    m_rad = SC_WGS84_A_M * (1.0 - e2) / (w * w * w);
    *h += d[0] * cl * cos(lon) + d[1] * cl * sin(lon) + d[2] * sl;
    *lat += (-d[0] * sl * cos(lon) - d[1] * sl * sin(lon) + d[2] * cl) / (m_rad + *h);
    if (*lat > SC_PI / 2)
        *lat = SC_PI / 2;
    if (*lat < -SC_PI / 2)
        *lat = -SC_PI / 2;
}

int
sc_ecef_to_geodetic(const double r_m[3], double *lat_rad, double *lon_rad, double *h_m)
{
    double r[3], lon, lat, h;
    if (!r_m || !lat_rad || !lon_rad || !h_m || !finite3(r_m))
        return SC_EINVAL;
    memcpy(r, r_m, sizeof r);
    if (sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) < GEOC_MIN_RADIUS_M ||
        eraGc2gd(ERFA_WGS84, r, &lon, &lat, &h) != 0)
        return SC_EINVAL;
    /* eraGc2gd (Fukushima 2006) drifts away from the surface: 2e-5 m at
     * 2000 km, 1e-3 m at 36000 km; one Newton step brings it to 1e-9 m */
    refine_geodetic(r, &lat, lon, &h);
    if (lon <= -SC_PI)
        lon += SC_2PI;
    *lat_rad = lat;
    *lon_rad = lon;
    *h_m = h;
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* station frame */

/* columns north, up, east of the frame whose vertical has latitude phi and
 * longitude lam (ECEF components) */
static void
nue_axes(double phi, double lam, double r[3][3])
{
    double sp = sin(phi), cp = cos(phi), sl = sin(lam), cl = cos(lam);
    r[0][0] = -sp * cl; r[1][0] = -sp * sl; r[2][0] = cp;    /* north */
    r[0][1] = cp * cl;  r[1][1] = cp * sl;  r[2][1] = sp;    /* up */
    r[0][2] = -sl;      r[1][2] = cl;       r[2][2] = 0.0;   /* east */
}

int
sc_station_init(sc_station *st, double lat_rad, double lon_rad, double h_m,
                double xi_rad, double eta_rad)
{
    double r[3], phi_a, lam_a, cp = cos(lat_rad);
    if (!st || !isfinite(xi_rad) || !isfinite(eta_rad) ||
        sc_geodetic_to_ecef(lat_rad, lon_rad, h_m, r) != SC_OK)
        return SC_EINVAL;
    phi_a = lat_rad + xi_rad;
    /* a vertical at a pole (sc_station_init note 3): no north, so no
     * azimuth; the same test for eta, which is undefined there too */
    if (fabs(phi_a) > SC_PI / 2 || fabs(cos(phi_a)) < SC_POLE_COS_MIN ||
        fabs(cp) < SC_POLE_COS_MIN)
        return SC_EINVAL;
    lam_a = lon_rad + (eta_rad != 0.0 ? eta_rad / cp : 0.0);
    st->lat_rad = lat_rad;
    st->lon_rad = lon_rad;
    st->h_m = h_m;
    st->xi_rad = xi_rad;
    st->eta_rad = eta_rad;
    memcpy(st->r_ecef_m, r, sizeof r);
    nue_axes(phi_a, lam_a, st->r_lp);
    return SC_OK;
}

void
sc_station_ecef_to_nue(const sc_station *st, const double r_ecef_m[3], double x_nue_m[3])
{
    double d[3];
    int i, j;
    for (i = 0; i < 3; i++)
        d[i] = r_ecef_m[i] - st->r_ecef_m[i];
    for (j = 0; j < 3; j++)
        x_nue_m[j] = st->r_lp[0][j] * d[0] + st->r_lp[1][j] * d[1] + st->r_lp[2][j] * d[2];
}

void
sc_station_nue_to_ecef(const sc_station *st, const double x_nue_m[3], double r_ecef_m[3])
{
    int i;
    for (i = 0; i < 3; i++)
        r_ecef_m[i] = st->r_ecef_m[i] + st->r_lp[i][0] * x_nue_m[0] +
                      st->r_lp[i][1] * x_nue_m[1] + st->r_lp[i][2] * x_nue_m[2];
}

int
sc_nue_to_rae(const double x_m[3], double *range_m, double *az_rad, double *el_rad)
{
    double rho, r;
    if (!x_m || !range_m || !az_rad || !el_rad || !finite3(x_m))
        return SC_EINVAL;
    rho = hypot(x_m[0], x_m[2]);
    r = hypot(rho, x_m[1]);
    if (r == 0.0)
        return SC_EINVAL;
    *range_m = r;
    *az_rad = rho > 0.0 ? sc_wrap_2pi(atan2(x_m[2], x_m[0])) : 0.0;
    *el_rad = atan2(x_m[1], rho);
    return SC_OK;
}

void
sc_rae_to_nue(double range_m, double az_rad, double el_rad, double x_m[3])
{
    double ce = cos(el_rad);
    x_m[0] = range_m * ce * cos(az_rad);
    x_m[1] = range_m * sin(el_rad);
    x_m[2] = range_m * ce * sin(az_rad);
}

int
sc_rae_partials(const double x_m[3], double d[3][3])
{
    double x, y, z, rho2, rho, r2, r;
    if (!x_m || !d || !finite3(x_m))
        return SC_EINVAL;
    x = x_m[0];
    y = x_m[1];
    z = x_m[2];
    rho2 = x * x + z * z;
    if (rho2 == 0.0)
        return SC_EINVAL;   /* origin or zenith: azimuth undefined */
    rho = sqrt(rho2);
    r2 = rho2 + y * y;
    r = sqrt(r2);
    /* R = |x|; A = atan2(z, x); E = atan2(y, rho) */
    d[0][0] = x / r;  d[0][1] = y / r;  d[0][2] = z / r;
    d[1][0] = -z / rho2;  d[1][1] = 0.0;  d[1][2] = x / rho2;
    d[2][0] = -x * y / (r2 * rho);  d[2][1] = rho / r2;  d[2][2] = -z * y / (r2 * rho);
    return SC_OK;
}

double
sc_wrap_pi(double a_rad)
{
    double r;
    if (a_rad > -SC_PI && a_rad <= SC_PI)
        return a_rad;                 /* what fmod and the tests below give */
    r = fmod(a_rad, SC_2PI);          /* exact, in (-2pi, 2pi) */
    if (r > SC_PI)
        r -= SC_2PI;
    else if (r <= -SC_PI)
        r += SC_2PI;
    return r;
}

double
sc_wrap_2pi(double a_rad)
{
    double r;
    if (a_rad >= 0.0 && a_rad < SC_2PI)
        return a_rad + 0.0;           /* what fmod and the tests below give */
    r = fmod(a_rad, SC_2PI);
    if (r < 0.0)
        r += SC_2PI;
    if (r >= SC_2PI)   /* -tiny + 2pi rounded up */
        r = 0.0;
    return r + 0.0;    /* no -0 */
}

/* ------------------------------------------------------------------------ */
/* instant inertial frame: small matrix helpers */

/* c = a b' */
static void
mat_mul_t(double a[3][3], double b[3][3], double c[3][3])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            c[i][j] = a[i][0] * b[j][0] + a[i][1] * b[j][1] + a[i][2] * b[j][2];
}

static void
mat_mul(double a[3][3], double b[3][3], double c[3][3])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

/* R3(theta) (ERFA's eraRz convention) and its derivative times rate */
static void
rot3(double theta, double rate, double r[3][3], double dr[3][3])
{
    double s = sin(theta), c = cos(theta);
    memset(r, 0, 9 * sizeof r[0][0]);
    r[0][0] = c;  r[0][1] = s;
    r[1][0] = -s; r[1][1] = c;
    r[2][2] = 1.0;
    if (!dr)
        return;
    memset(dr, 0, 9 * sizeof dr[0][0]);
    dr[0][0] = -s * rate; dr[0][1] = c * rate;
    dr[1][0] = -c * rate; dr[1][1] = -s * rate;
}

/* ------------------------------------------------------------------------ */
/* instant inertial frame: the pieces of C(t) */

static void
jd_tt_at(const sc_iframe *f, double t_s, double *jd1, double *jd2)
{
    sc_time_jd_tt(sc_time_add(f->t0, t_s), jd1, jd2);
}

static void
xys_direct(const sc_iframe *f, double t_s, double p[3])
{
    double j1, j2;
    jd_tt_at(f, t_s, &j1, &j2);
    eraXys06a(j1, j2, &p[0], &p[1], &p[2]);
}

static void
xys_rate_direct(const sc_iframe *f, double t_s, double pdot[3])
{
    double a[3], b[3];
    int i;
    xys_direct(f, t_s + XYS_RATE_STEP_S, a);
    xys_direct(f, t_s - XYS_RATE_STEP_S, b);
    for (i = 0; i < 3; i++)
        pdot[i] = (a[i] - b[i]) / (2.0 * XYS_RATE_STEP_S);
}

/* cubic Lagrange weights and their derivatives (per second) at t, and the
 * first node of the stencil */
static int
cubic_weights(const sc_iframe *f, double t_s, double w[4], double dw[4])
{
    double u = (t_s - f->t_begin_s) / f->node_step_s, x;
    int k = (int)floor(u) - 1;
    if (k < 0)
        k = 0;
    if (k > f->n_nodes - 4)
        k = f->n_nodes - 4;
    x = u - k;
    w[0] = -(x - 1) * (x - 2) * (x - 3) / 6;
    w[1] = x * (x - 2) * (x - 3) / 2;
    w[2] = -x * (x - 1) * (x - 3) / 2;
    w[3] = x * (x - 1) * (x - 2) / 6;
    dw[0] = -((x - 2) * (x - 3) + (x - 1) * (x - 3) + (x - 1) * (x - 2)) / (6 * f->node_step_s);
    dw[1] = ((x - 2) * (x - 3) + x * (x - 3) + x * (x - 2)) / (2 * f->node_step_s);
    dw[2] = -((x - 1) * (x - 3) + x * (x - 3) + x * (x - 1)) / (2 * f->node_step_s);
    dw[3] = ((x - 1) * (x - 2) + x * (x - 2) + x * (x - 1)) / (6 * f->node_step_s);
    return k;
}

/* G(t) = Q(t) C(T0)' and its rate from the node table */
static void
g_interp(const sc_iframe *f, double t_s, double g[3][3], double gdot[3][3])
{
    double w[4], dw[4];
    int k = cubic_weights(f, t_s, w, dw), i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            const double a = f->g[k][i][j], b = f->g[k + 1][i][j];
            const double c = f->g[k + 2][i][j], d = f->g[k + 3][i][j];
            g[i][j] = w[0] * a + w[1] * b + w[2] * c + w[3] * d;
            gdot[i][j] = dw[0] * a + dw[1] * b + dw[2] * c + dw[3] * d;
        }
}

/* dQ/dt from the X, Y, s rates, by a central difference along them */
static void
q_rate(const double p[3], const double pdot[3], double qdot[3][3])
{
    double qa[3][3], qb[3][3];
    const double h = Q_RATE_STEP_S;
    int i, j;
    eraC2ixys(p[0] + pdot[0] * h, p[1] + pdot[1] * h, p[2] + pdot[2] * h, qa);
    eraC2ixys(p[0] - pdot[0] * h, p[1] - pdot[1] * h, p[2] - pdot[2] * h, qb);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            qdot[i][j] = (qa[i][j] - qb[i][j]) / (2.0 * h);
}

/* C = W R3(era) Q and, if cdot, dC/dt = W (dR3 Q + R3 dQ) */
static void
c_of(double w[3][3], double era, const double p[3], const double pdot[3],
     double c[3][3], double cdot[3][3])
{
    double q[3][3], r[3][3], dr[3][3], wr[3][3], a[3][3], b[3][3], qd[3][3];
    int i, j;
    eraC2ixys(p[0], p[1], p[2], q);
    rot3(era, SC_ERA_RATE_RAD_S, r, cdot ? dr : NULL);
    mat_mul(w, r, wr);
    mat_mul(wr, q, c);
    if (!cdot)
        return;
    q_rate(p, pdot, qd);
    mat_mul(wr, qd, a);
    mat_mul(w, dr, b);
    mat_mul(b, q, wr);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            cdot[i][j] = wr[i][j] + a[i][j];
}

static int
in_table(const sc_iframe *f, double t_s)
{
    return f->n_nodes >= 4 && t_s >= f->t_begin_s &&
           t_s <= f->t_begin_s + (f->n_nodes - 1) * f->node_step_s;
}

/* C(t) in full: X, Y, s, ERA and s' from ERFA at t */
static void
c_direct(const sc_iframe *f, double t_s, double c[3][3], double cdot[3][3])
{
    double p[3], pdot[3] = {0, 0, 0}, j1, j2, u1, u2, w[3][3];
    xys_direct(f, t_s, p);
    if (cdot)
        xys_rate_direct(f, t_s, pdot);
    jd_tt_at(f, t_s, &j1, &j2);
    eraPom00(f->xp_rad, f->yp_rad, eraSp00(j1, j2), w);
    sc_time_jd_ut1(sc_time_add(f->t0, t_s), f->ut1_tai_s, &u1, &u2);
    c_of(w, eraEra00(u1, u2), p, pdot, c, cdot);
}

/* ------------------------------------------------------------------------ */
/* instant inertial frame: public */

/* node indices: k_lo nodes before T0 and k_hi after, T0 itself a node, at
 * least 4 in all, at most SC_IFRAME_MAX_NODES (the span is clipped) */
static void
node_range(double t_begin_s, double t_end_s, int *k_lo, int *k_hi)
{
    const int kmax = SC_IFRAME_MAX_NODES - 1, half = kmax / 2;
    double lo = ceil(-t_begin_s / SC_IFRAME_NODE_STEP_S);
    double hi = ceil(t_end_s / SC_IFRAME_NODE_STEP_S);
    int a = lo > kmax ? kmax : (int)lo, b = hi > kmax ? kmax : (int)hi;
    if (a + b > kmax) {
        if (a <= half)
            b = kmax - a;
        else if (b <= half)
            a = kmax - b;
        else
            a = b = half;
    }
    while (a + b < 3) {
        if (b <= a)
            b++;
        else
            a++;
    }
    *k_lo = a;
    *k_hi = b;
}

static void
tabulate(sc_iframe *f, double t_begin_s, double t_end_s)
{
    int a, b, i;
    node_range(t_begin_s, t_end_s, &a, &b);
    f->node_step_s = SC_IFRAME_NODE_STEP_S;
    f->t_begin_s = -a * SC_IFRAME_NODE_STEP_S;
    f->n_nodes = a + b + 1;
    for (i = 0; i < f->n_nodes; i++)
        xys_direct(f, f->t_begin_s + i * SC_IFRAME_NODE_STEP_S, f->xys[i]);
}

/* G = Q C(T0)' at every node (after c0 is known) */
static void
tabulate_g(sc_iframe *f)
{
    double q[3][3];
    int i;
    for (i = 0; i < f->n_nodes; i++) {
        eraC2ixys(f->xys[i][0], f->xys[i][1], f->xys[i][2], q);
        mat_mul_t(q, f->c0, f->g[i]);
    }
}

static int
iframe_args_ok(sc_epoch t0, double dut1_s, double xp_rad, double yp_rad,
               sc_iframe_model model, double t_begin_s, double t_end_s)
{
    return isfinite(t0.f) && isfinite(dut1_s) && fabs(dut1_s) < 1.0 &&
           isfinite(xp_rad) && isfinite(yp_rad) && fabs(xp_rad) < 1e-4 &&
           fabs(yp_rad) < 1e-4 && (model == SC_IFRAME_ERFA ||
           model == SC_IFRAME_SEED_ROTATION || model == SC_IFRAME_SEED_ERA_RATE) &&
           t_begin_s <= 0.0 &&
           t_end_s >= 0.0 && t_end_s - t_begin_s < 1e9;   /* false for NaN */
}

int
sc_iframe_init(sc_iframe *f, const sc_leap_table *lt, sc_epoch t0,
               double dut1_s, double xp_rad, double yp_rad,
               sc_iframe_model model, double t_begin_s, double t_end_s)
{
    sc_iframe w;
    sc_civil utc;
    double dat, j1, j2, p[3];
    int st;
    if (!f || !iframe_args_ok(t0, dut1_s, xp_rad, yp_rad, model, t_begin_s, t_end_s))
        return SC_EINVAL;
    memset(&w, 0, sizeof w);
    w.t0 = sc_time_norm(t0);
    /* UT1 - TAI = (UT1 - UTC) - (TAI - UTC), frozen at T0: UT1 and TAI run
     * at the same rate here, so a leap second inside the span changes
     * nothing */
    if ((st = sc_time_to_utc(lt, w.t0, &utc)) < 0 ||
        (st = sc_time_dat(lt, utc.year, utc.month, utc.day, &dat)) < 0)
        return st;
    w.model = model;
    w.dut1_s = dut1_s;
    w.xp_rad = xp_rad;
    w.yp_rad = yp_rad;
    w.ut1_tai_s = dut1_s - dat;
    jd_tt_at(&w, 0.0, &j1, &j2);
    w.sp_rad = eraSp00(j1, j2);
    eraPom00(xp_rad, yp_rad, w.sp_rad, w.w);
    sc_time_jd_ut1(w.t0, w.ut1_tai_s, &j1, &j2);
    w.era0_rad = eraEra00(j1, j2);
    if (model == SC_IFRAME_ERFA)
        tabulate(&w, t_begin_s, t_end_s);
    xys_direct(&w, 0.0, p);
    c_of(w.w, w.era0_rad, p, p, w.c0, NULL);
    if (model == SC_IFRAME_ERFA)
        tabulate_g(&w);
    *f = w;
    return st;
}

static void
seed_matrix(double rate, double t_s, double m[3][3], double mdot[3][3])
{
    double r[3][3], dr[3][3];
    rot3(rate * t_s, rate, r, dr);
    memcpy(m, r, sizeof r);
    if (mdot)
        memcpy(mdot, dr, sizeof dr);
}

/* M = W R3(ERA) G and Mdot = W (dR3 G + R3 Gdot) from the G table */
static void
fast_matrix(const sc_iframe *f, double t_s, double m[3][3], double mdot[3][3])
{
    double g[3][3], gd[3][3], r[3][3], dr[3][3], rg[3][3], a[3][3], b[3][3];
    int i, j;
    g_interp(f, t_s, g, gd);
    rot3(f->era0_rad + SC_ERA_RATE_RAD_S * t_s, SC_ERA_RATE_RAD_S, r, mdot ? dr : NULL);
    mat_mul(r, g, rg);
    mat_mul((double(*)[3])f->w, rg, m);
    if (!mdot)
        return;
    mat_mul(dr, g, a);
    mat_mul(r, gd, b);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            a[i][j] += b[i][j];
    mat_mul((double(*)[3])f->w, a, mdot);
}

int
sc_iframe_to_itrs(const sc_iframe *f, double t_s, double m[3][3], double mdot[3][3])
{
    double c[3][3], cdot[3][3];
    if (!f || !m || !isfinite(t_s))
        return SC_EINVAL;
    if (f->model != SC_IFRAME_ERFA) {
        seed_matrix(f->model == SC_IFRAME_SEED_ROTATION ? SC_WGS84_OMEGA_RAD_S
                                                        : SC_ERA_RATE_RAD_S, t_s, m, mdot);
        return SC_OK;
    }
    if (in_table(f, t_s)) {
        fast_matrix(f, t_s, m, mdot);
        return SC_OK;
    } else {
        c_direct(f, t_s, c, mdot ? cdot : NULL);
    }
    mat_mul_t(c, (double(*)[3])f->c0, m);
    if (mdot)
        mat_mul_t(cdot, (double(*)[3])f->c0, mdot);
    return SC_OK;
}

void
sc_iframe_gcrs_matrix(const sc_iframe *f, double c0[3][3])
{
    memcpy(c0, f->c0, sizeof f->c0);
}

int
sc_iframe_station(const sc_iframe *f, const sc_station *st, double t_s,
                  double r_m[3], double v_m_s[3])
{
    double m[3][3], md[3][3];
    const double *x;
    int i, s;
    if (!st || !r_m || !v_m_s)
        return SC_EINVAL;
    if ((s = sc_iframe_to_itrs(f, t_s, m, md)) != SC_OK)
        return s;
    x = st->r_ecef_m;
    for (i = 0; i < 3; i++) {
        r_m[i] = m[0][i] * x[0] + m[1][i] * x[1] + m[2][i] * x[2];
        v_m_s[i] = md[0][i] * x[0] + md[1][i] * x[1] + md[2][i] * x[2];
    }
    return SC_OK;
}
