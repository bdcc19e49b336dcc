/*
 * kepler.c - two-body analytic propagation by universal variables, with
 * Battin's closed-form state transition matrix, and Keplerian elements
 * <-> state.  See include/selfcal/orbit.h for the contract.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/orbit.h"
#include "selfcal/status.h"
#include "util.h"

/* below this |psi| = |alpha chi^2| the Stumpff functions c2..c5 come from
 * their series: above it the closed forms lose at most a factor 2.5 to
 * cancellation (c5 = (1/6 - c3)/psi at psi = 10), below it the series has
 * no term larger than 0.42 and so no cancellation either */
#define STUMPFF_SERIES_PSI 10.0
/* Laguerre-Conway: order parameter and stopping rule.  The iteration
 * converges cubically, so a last correction below 1e-13 |chi| leaves an
 * error far below double rounding. */
#define LAGUERRE_N 5.0
#define CHI_REL_TOL 1e-13
#define CHI_MAX_ITER 60
#define F_ROUNDING (16.0 * DBL_EPSILON)
#define KEPLER_E_TOL 1e-15
#define KEPLER_MAX_ITER 50

typedef struct {
    double sqmu, r0, sig0, alpha; /* sig0 = r0.v0 / sqrt(mu) (m^0.5) */
} uv_orbit;

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void
cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}


/* c_k(psi) = sum_j (-psi)^j / (k + 2j)!, by the recursion of its terms */
static double
stumpff_series(int k, double psi)
{
    double term = 1.0, sum, fk = 1.0;
    int i, j;
    for (i = 2; i <= k; i++)
        fk *= i;
    term = 1.0 / fk;
    sum = term;
    for (j = 0; j < 40 && fabs(term) > 1e-18 * fabs(sum); j++) {
        term *= -psi / ((double)(k + 2 * j + 1) * (double)(k + 2 * j + 2));
        sum += term;
    }
    return sum;
}

/* Stumpff functions c0..c5 (Battin 1999, 4.5): c0 = cos sqrt(psi),
 * c1 = sin sqrt(psi) / sqrt(psi), c_{k+2} = (1/k! - c_k) / psi */
static void
stumpff(double psi, double c[6])
{
    int k;
    if (psi > 0.0) {
        double x = sqrt(psi);
        c[0] = cos(x);
        c[1] = sin(x) / x;
    } else if (psi < 0.0) {
        double x = sqrt(-psi);
        c[0] = cosh(x);
        c[1] = sinh(x) / x;
    } else {
        c[0] = c[1] = 1.0;
    }
    if (fabs(psi) < STUMPFF_SERIES_PSI) {
        for (k = 2; k < 6; k++)
            c[k] = stumpff_series(k, psi);
        return;
    }
    if (psi > 0.0) {
        double s = sin(0.5 * sqrt(psi));
        c[2] = 2.0 * s * s / psi; /* half-angle: no cancellation near 2 pi k */
    } else {
        c[2] = (1.0 - c[0]) / psi;
    }
    c[3] = (1.0 - c[1]) / psi;
    c[4] = (0.5 - c[2]) / psi;
    c[5] = (1.0 / 6.0 - c[3]) / psi;
}

/* universal functions U_k = chi^k c_k(alpha chi^2), k = 0..5 */
static void
ufuncs(double chi, double alpha, double u[6])
{
    double c[6], p = 1.0;
    int k;
    stumpff(alpha * chi * chi, c);
    for (k = 0; k < 6; k++) {
        u[k] = p * c[k];
        p *= chi;
    }
}

/* starting value (Vallado 2013, alg. 8): elliptic chi = sqrt(mu) dt alpha;
 * hyperbolic from the asymptotic logarithm; near-parabolic sqrt(mu) dt / r0 */
static double
chi_guess(const uv_orbit *o, double dt)
{
    double chi = o->sqmu * dt / o->r0;
    if (o->alpha * o->r0 > 1e-6) {
        chi = o->sqmu * dt * o->alpha;
    } else if (o->alpha * o->r0 < -1e-6) {
        double a = 1.0 / o->alpha, sg = dt > 0.0 ? 1.0 : -1.0;
        double num = -2.0 * o->sqmu * o->sqmu * o->alpha * dt;
        double den = o->sig0 * o->sqmu
                     + sg * sqrt(-o->sqmu * o->sqmu * a) * (1.0 - o->r0 * o->alpha);
        double g = sg * sqrt(-a) * log(num / den);
        if (isfinite(g) && g * dt > 0.0)
            chi = g;
    }
    return chi;
}

/*
 * Solve F(chi) = r0 U1 + sig0 U2 + U3 - sqrt(mu) dt = 0 (Battin 4.5) by the
 * Laguerre-Conway iteration: F' = r(chi) > 0, so the iteration is safe from
 * any start for every conic (Conway 1986).  It stops when the correction
 * is below CHI_REL_TOL |chi|, or when F is at its rounding level, or, after
 * CHI_MAX_ITER, accepts chi if F is within F_ROUNDING of it: on far
 * hyperbolic arcs the terms of F grow like exp(chi) and cancel, and chi
 * cannot be determined better.
 */
static double
kepler_f(const uv_orbit *o, double dt, const double u[6], double *fscale)
{
    *fscale = fabs(o->r0 * u[1]) + fabs(o->sig0 * u[2]) + fabs(u[3]) + fabs(o->sqmu * dt);
    return o->r0 * u[1] + o->sig0 * u[2] + u[3] - o->sqmu * dt;
}

static int
solve_chi(const uv_orbit *o, double dt, double *chi_out, double u[6])
{
    double chi = chi_guess(o, dt), f, fp, fpp, disc, delta, fscale;
    int it;
    for (it = 0; it < CHI_MAX_ITER; it++) {
        ufuncs(chi, o->alpha, u);
        f = kepler_f(o, dt, u, &fscale);
        if (fabs(f) <= DBL_EPSILON * fscale)
            break;
        fp = o->r0 * u[0] + o->sig0 * u[1] + u[2];
        fpp = o->sig0 * u[0] + (1.0 - o->alpha * o->r0) * u[1];
        disc = sqrt(fabs((LAGUERRE_N - 1.0) * (LAGUERRE_N - 1.0) * fp * fp
                         - LAGUERRE_N * (LAGUERRE_N - 1.0) * f * fpp));
        delta = LAGUERRE_N * f / (fp + (fp >= 0.0 ? disc : -disc));
        if (!isfinite(delta))
            return SC_ENOCONV;
        chi -= delta;
        if (fabs(delta) <= CHI_REL_TOL * fabs(chi)) {
            ufuncs(chi, o->alpha, u);
            break;
        }
    }
    if (it == CHI_MAX_ITER) {
        ufuncs(chi, o->alpha, u);
        f = kepler_f(o, dt, u, &fscale);
        if (!(fabs(f) <= F_ROUNDING * fscale))
            return SC_ENOCONV;
    }
    *chi_out = chi;
    return SC_OK;
}

/* Battin's quantity C = (3 U5 - chi U4 - sqrt(mu) dt U2) / sqrt(mu) and
 * the four 3x3 blocks of Phi (Battin 1999, sect. 9.7) */
typedef struct {
    const double *r0v, *v0v, *rv, *vv;
    double r0, r, mu, f, g, fd, gd, cc;
} battin_in;

static void
battin_stm(const battin_in *b, double phi[6][6])
{
    double dv[3], dr[3], w[3];
    double r03 = b->r0 * b->r0 * b->r0, r3 = b->r * b->r * b->r;
    double rv_dot = dot3(b->rv, b->vv), r2 = b->r * b->r;
    int i, j;
    for (i = 0; i < 3; i++) {
        dv[i] = b->vv[i] - b->v0v[i];
        dr[i] = b->rv[i] - b->r0v[i];
        /* w = (r v' - v r') r */
        w[i] = b->rv[i] * rv_dot - b->vv[i] * r2;
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            double id = i == j ? 1.0 : 0.0;
            phi[i][j] = b->r / b->mu * dv[i] * dv[j]
                        + (b->r0 * (1.0 - b->f) * b->rv[i] * b->r0v[j]
                           + b->cc * b->vv[i] * b->r0v[j]) / r03
                        + b->f * id;
            phi[i][j + 3] = b->r0 / b->mu * (1.0 - b->f)
                                * (dr[i] * b->v0v[j] - dv[i] * b->r0v[j])
                            + b->cc / b->mu * b->vv[i] * b->v0v[j] + b->g * id;
            phi[i + 3][j] = -dv[i] * b->r0v[j] / (b->r0 * b->r0)
                            - b->rv[i] * dv[j] / r2
                            + b->fd * (id - b->rv[i] * b->rv[j] / r2
                                       + w[i] * dv[j] / (b->mu * b->r))
                            - b->mu * b->cc / (r3 * r03) * b->rv[i] * b->r0v[j];
            phi[i + 3][j + 3] = b->r0 / b->mu * dv[i] * dv[j]
                                + (b->r0 * (1.0 - b->f) * b->rv[i] * b->r0v[j]
                                   - b->cc * b->rv[i] * b->v0v[j]) / r3
                                + b->gd * id;
        }
    }
}

/* Lagrange coefficients from the universal functions (Battin 4.5):
 * r = r0 U0 + sig0 U1 + U2, f = 1 - U2/r0, g = (r0 U1 + sig0 U2)/sqrt(mu),
 * fdot = -sqrt(mu) U1 / (r r0), gdot = 1 - U2/r */
static void
lagrange(const uv_orbit *o, const double u[6], battin_in *b)
{
    b->r0 = o->r0;
    b->r = o->r0 * u[0] + o->sig0 * u[1] + u[2];
    b->f = 1.0 - u[2] / o->r0;
    b->g = (o->r0 * u[1] + o->sig0 * u[2]) / o->sqmu;
    b->fd = -o->sqmu * u[1] / (b->r * o->r0);
    b->gd = 1.0 - u[2] / b->r;
}

static void
identity6(double phi[6][6])
{
    int i, j;
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            phi[i][j] = i == j ? 1.0 : 0.0;
}

int
sc_kepler_propagate(double gm_m3_s2, const double x0[6], double dt_s,
                    double x[6], double phi[6][6])
{
    uv_orbit o;
    battin_in b;
    double u[6], chi, xo[6], po[6][6];
    int i, st;
    if (!x0 || !x || !(gm_m3_s2 > 0.0) || !isfinite(gm_m3_s2) || !sc_util_finite(x0, 6)
        || !isfinite(dt_s))
        return SC_EINVAL;
    o.r0 = sqrt(dot3(x0, x0));
    if (!(o.r0 > 0.0))
        return SC_EINVAL;
    o.sqmu = sqrt(gm_m3_s2);
    o.sig0 = dot3(x0, x0 + 3) / o.sqmu;
    o.alpha = 2.0 / o.r0 - dot3(x0 + 3, x0 + 3) / gm_m3_s2;
    if (dt_s == 0.0) {
        memcpy(x, x0, sizeof xo);
        if (phi)
            identity6(phi);
        return SC_OK;
    }
    st = solve_chi(&o, dt_s, &chi, u);
    if (st)
        return st;
    b.mu = gm_m3_s2;
    lagrange(&o, u, &b);
    for (i = 0; i < 3; i++) {
        xo[i] = b.f * x0[i] + b.g * x0[i + 3];
        xo[i + 3] = b.fd * x0[i] + b.gd * x0[i + 3];
    }
    if (!sc_util_finite(xo, 6))
        return SC_ENOCONV;
    if (phi) {
        b.r0v = x0;
        b.v0v = x0 + 3;
        b.rv = xo;
        b.vv = xo + 3;
        b.cc = (3.0 * u[5] - chi * u[4] - o.sqmu * dt_s * u[2]) / o.sqmu;
        battin_stm(&b, po);
        memcpy(phi, po, sizeof po);
    }
    memcpy(x, xo, sizeof xo);
    return SC_OK;
}

/* ---- Keplerian elements ------------------------------------------------ */

/* E - e sin E = M by Newton; e < 1.  Start (Vallado alg. 2): M + e sin M,
 * or pi for e > 0.8, from which Newton is monotone for every M. */
static int
solve_kepler_e(double m, double e, double *ecc_anom)
{
    double ea, d;
    int it;
    m = remainder(m, SC_2PI);
    ea = e > 0.8 ? (m >= 0.0 ? SC_PI : -SC_PI) : m + e * sin(m);
    for (it = 0; it < KEPLER_MAX_ITER; it++) {
        d = (ea - e * sin(ea) - m) / (1.0 - e * cos(ea));
        ea -= d;
        if (fabs(d) <= KEPLER_E_TOL * (1.0 + fabs(ea))) {
            *ecc_anom = ea;
            return SC_OK;
        }
    }
    return SC_ENOCONV;
}

/* perifocal unit vectors P (to periapsis) and Q (90 deg ahead) */
static void
perifocal_axes(const sc_kepler_elements *el, double p[3], double q[3])
{
    double co = cos(el->raan_rad), so = sin(el->raan_rad);
    double cw = cos(el->argp_rad), sw = sin(el->argp_rad);
    double ci = cos(el->i_rad), si = sin(el->i_rad);
    p[0] = co * cw - so * sw * ci;
    p[1] = so * cw + co * sw * ci;
    p[2] = sw * si;
    q[0] = -co * sw - so * cw * ci;
    q[1] = -so * sw + co * cw * ci;
    q[2] = cw * si;
}

int
sc_kepler_to_state(double gm_m3_s2, const sc_kepler_elements *el, double x[6])
{
    double ea, p[3], q[3], b, n, ce, se, edot, xp, yp, vxp, vyp;
    int i, st;
    if (!el || !x || !(gm_m3_s2 > 0.0) || !isfinite(gm_m3_s2) || !(el->a_m > 0.0)
        || !isfinite(el->a_m) || !(el->e >= 0.0 && el->e < 1.0)
        || !isfinite(el->i_rad) || !isfinite(el->raan_rad)
        || !isfinite(el->argp_rad) || !isfinite(el->m_rad))
        return SC_EINVAL;
    st = solve_kepler_e(el->m_rad, el->e, &ea);
    if (st)
        return st;
    ce = cos(ea);
    se = sin(ea);
    b = el->a_m * sqrt(1.0 - el->e * el->e);
    n = sqrt(gm_m3_s2 / (el->a_m * el->a_m * el->a_m));
    edot = n / (1.0 - el->e * ce);
    xp = el->a_m * (ce - el->e);
    yp = b * se;
    vxp = -el->a_m * se * edot;
    vyp = b * ce * edot;
    perifocal_axes(el, p, q);
    for (i = 0; i < 3; i++) {
        x[i] = xp * p[i] + yp * q[i];
        x[i + 3] = vxp * p[i] + vyp * q[i];
    }
    return SC_OK;
}

static double
wrap_2pi(double a)
{
    a = fmod(a, SC_2PI);
    return a < 0.0 ? a + SC_2PI : a;
}

/* node direction p0 and the in-plane normal q0 = h x p0 (units); raan */
static void
node_frame(const double h[3], double p0[3], double q0[3], double *raan)
{
    double hn = sqrt(dot3(h, h)), hu[3], nxy = sqrt(h[0] * h[0] + h[1] * h[1]);
    int i;
    for (i = 0; i < 3; i++)
        hu[i] = h[i] / hn;
    if (nxy < 1e-12 * hn) {
        /* equatorial: no node; measure from the x axis */
        *raan = 0.0;
        p0[0] = 1.0;
        p0[1] = p0[2] = 0.0;
    } else {
        /* node vector z x h = (-hy, hx, 0) */
        p0[0] = -h[1] / nxy;
        p0[1] = h[0] / nxy;
        p0[2] = 0.0;
        *raan = wrap_2pi(atan2(p0[1], p0[0]));
    }
    cross3(hu, p0, q0);
}

int
sc_kepler_from_state(double gm_m3_s2, const double x[6], sc_kepler_elements *el)
{
    double h[3], p0[3], q0[3], r, v2, rv, a, ecos, esin, e, ea, nu, u, raan;
    if (!x || !el || !(gm_m3_s2 > 0.0) || !isfinite(gm_m3_s2) || !sc_util_finite(x, 6))
        return SC_EINVAL;
    r = sqrt(dot3(x, x));
    v2 = dot3(x + 3, x + 3);
    rv = dot3(x, x + 3);
    cross3(x, x + 3, h);
    if (!(r > 0.0) || !(sqrt(dot3(h, h)) > 1e-12 * r * sqrt(v2)))
        return SC_EINVAL;
    a = 1.0 / (2.0 / r - v2 / gm_m3_s2);
    if (!(a > 0.0) || !isfinite(a))
        return SC_EINVAL;
    /* e cos E = 1 - r/a, e sin E = r.v / sqrt(mu a) (Battin 4.3) */
    ecos = 1.0 - r / a;
    esin = rv / sqrt(gm_m3_s2 * a);
    e = hypot(ecos, esin);
    if (!(e < 1.0))
        return SC_EINVAL;
    node_frame(h, p0, q0, &raan);
    u = atan2(dot3(x, q0), dot3(x, p0));  /* argument of latitude */
    if (e < 1e-14) {
        ea = nu = u;                       /* circular: periapsis at the node */
    } else {
        ea = atan2(esin, ecos);
        nu = atan2(sqrt(1.0 - e * e) * sin(ea), cos(ea) - e);
    }
    el->a_m = a;
    el->e = e;
    el->i_rad = atan2(hypot(h[0], h[1]), h[2]);
    el->raan_rad = raan;
    el->argp_rad = wrap_2pi(u - nu);
    el->m_rad = wrap_2pi(ea - e * sin(ea));
    return SC_OK;
}
