/*
 * test_orbit.c - orbit propagation: analytic two-body (universal
 * variables) against independent closed forms, the STM against finite
 * differences and the symplectic identity, each numerical integrator
 * against the analytic solution, conservation laws, dense output against
 * direct integration, backward propagation, bad input.
 *
 * The force is this file's own point-mass callback with its exact
 * gradient, so every number here is checkable in closed form.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfcal/selfcal.h"
#include "testutil.h"

#define MU SC_WGS84_GM_M3_S2

/* ---- the test's own two-body force ------------------------------------ */

typedef struct {
    double mu;
    long ncall;
    long fail_after;   /* > 0: return fail_status from this call on */
    int fail_status;
    long nan_after;    /* > 0: return NaN accelerations from this call on */
    int warn;          /* returned on every call when non-zero */
} tb_ctx;

/* a = -mu r / r^3, da/dr = mu (3 r r' / r^5 - I / r^3), da/dv = 0 */
static int
tb_accel(void *ctx, double t_s, const double r[3], const double v[3], double a[3],
         double dadr[3][3], double dadv[3][3])
{
    tb_ctx *c = ctx;
    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2], rn = sqrt(r2), r3 = r2 * rn;
    int i, j;
    (void)t_s;
    (void)v;
    c->ncall++;
    if (c->fail_after > 0 && c->ncall >= c->fail_after)
        return c->fail_status;
    for (i = 0; i < 3; i++)
        a[i] = -c->mu * r[i] / r3;
    if (c->nan_after > 0 && c->ncall >= c->nan_after)
        a[0] = NAN;
    if (dadr)
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                dadr[i][j] = c->mu * (3.0 * r[i] * r[j] / (r3 * r2) - (i == j ? 1.0 / r3 : 0.0));
    if (dadv)
        memset(dadv, 0, 9 * sizeof(double));
    return c->warn;
}

static tb_ctx
tb_make(void)
{
    tb_ctx c;
    memset(&c, 0, sizeof c);
    c.mu = MU;
    return c;
}

/* ---- orbits and small helpers ------------------------------------------ */

/* 800 km near-circular sun-synchronous-like LEO (the task's test orbit) */
static const sc_kepler_elements LEO = {SC_WGS84_A_M + 800e3, 0.001, 98.0 * SC_DEG_RAD,
                                       0.3, 0.7, 0.2};
/* Molniya-like: strongly elliptic */
static const sc_kepler_elements MOLNIYA = {26600e3, 0.74, 63.4 * SC_DEG_RAD, 1.2, 4.9, 3.0};

static double
period_s(const sc_kepler_elements *el)
{
    return SC_2PI * sqrt(el->a_m * el->a_m * el->a_m / MU);
}

static void
leo_state(double x[6])
{
    assert_int_equal(sc_kepler_to_state(MU, &LEO, x), SC_OK);
}

static double
dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1])
                + (a[2] - b[2]) * (a[2] - b[2]));
}

static double
norm3(const double *a)
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/*
 * STM comparisons in the orbit's natural units (length L = r0, time
 * tau = sqrt(L^3/mu)): Phi~ = D Phi D^-1 with D = diag(I/L, I tau/L), so
 * the four blocks become dimensionless and comparable.  Returns
 * max|Phi~_a - Phi~_b| / max|Phi~_b|, the relative error used throughout.
 */
static double
stm_rel_err(double pa[6][6], double pb[6][6], double r0)
{
    double tau = sqrt(r0 * r0 * r0 / MU), md = 0.0, mx = 0.0;
    int i, j;
    for (i = 0; i < 6; i++) {
        for (j = 0; j < 6; j++) {
            double s = (i < 3 && j >= 3) ? 1.0 / tau : (i >= 3 && j < 3) ? tau : 1.0;
            md = fmax(md, fabs(pa[i][j] - pb[i][j]) * s);
            mx = fmax(mx, fabs(pb[i][j]) * s);
        }
    }
    return md / mx;
}

/* rotation to a generic orientation: Rz(0.4) Rx(1.1) Rz(-0.8) */
static void
rot_generic(const double in[3], double out[3])
{
    double a = -0.8, b = 1.1, c = 0.4, t[3], u[3];
    t[0] = cos(a) * in[0] - sin(a) * in[1];
    t[1] = sin(a) * in[0] + cos(a) * in[1];
    t[2] = in[2];
    u[0] = t[0];
    u[1] = cos(b) * t[1] - sin(b) * t[2];
    u[2] = sin(b) * t[1] + cos(b) * t[2];
    out[0] = cos(c) * u[0] - sin(c) * u[1];
    out[1] = sin(c) * u[0] + cos(c) * u[1];
    out[2] = u[2];
}

static void
rot_state(const double pf[6], double x[6])
{
    rot_generic(pf, x);
    rot_generic(pf + 3, x + 3);
}

/*
 * Hyperbola (e > 1, periapsis q) at time t from periapsis, by the
 * hyperbolic Kepler equation M = e sinh H - H, M = sqrt(mu/|a|^3) t
 * (Battin 1999, 4.6): x = |a| (e - cosh H), y = |a| sqrt(e^2-1) sinh H.
 */
static void
hyperbola_state(double q, double e, double t, double x[6])
{
    double am = q / (e - 1.0), n = sqrt(MU / (am * am * am)), m = n * t;
    double hh = asinh(m / e), d, pf[6], hdot, b = am * sqrt(e * e - 1.0);
    int it;
    for (it = 0; it < 100; it++) {
        d = (e * sinh(hh) - hh - m) / (e * cosh(hh) - 1.0);
        hh -= d;
        if (fabs(d) < 1e-15 * (1.0 + fabs(hh)))
            break;
    }
    hdot = n / (e * cosh(hh) - 1.0);
    pf[0] = am * (e - cosh(hh));
    pf[1] = b * sinh(hh);
    pf[2] = 0.0;
    pf[3] = -am * sinh(hh) * hdot;
    pf[4] = b * cosh(hh) * hdot;
    pf[5] = 0.0;
    rot_state(pf, x);
}

/*
 * Parabola (periapsis q, p = 2q) at time t by Barker's equation
 * D + D^3/3 = 2 sqrt(mu/p^3) t, D = tan(nu/2), solved exactly (Cardano):
 * D = w - 1/w, w^3 = 3A/2 + sqrt(9A^2/4 + 1).
 */
static void
parabola_state(double q, double t, double x[6])
{
    double p = 2.0 * q, aa = 2.0 * sqrt(MU / (p * p * p)) * t;
    double w = cbrt(1.5 * aa + sqrt(2.25 * aa * aa + 1.0)), d = w - 1.0 / w;
    double ddot = 2.0 * sqrt(MU / (p * p * p)) / (1.0 + d * d), pf[6];
    pf[0] = 0.5 * p * (1.0 - d * d);
    pf[1] = p * d;
    pf[2] = 0.0;
    pf[3] = -p * d * ddot;
    pf[4] = p * ddot;
    pf[5] = 0.0;
    rot_state(pf, x);
}

/* one propagation into a malloc'd trajectory (test side: heap allowed) */
typedef struct {
    const char *name;
    sc_prop_method m;
    double step_s, rel, abs_m;
    int order;
} msetting;

/*
 * The settings under test.  Each reaches < 1 mm after one revolution and
 * 1e-12 relative conservation of energy and angular momentum (measured
 * values are printed by the tests): RK4 needs 2 s (10 s gives 1.3 cm);
 * RKF78 at the library defaults is limited by the 60 s maximum step;
 * RKF45 needs rel = 1e-14 with an absolute 1e-14 m (at its default
 * absolute tolerance it conserves energy to only 2e-12); ABM order 8 at
 * the default 10 s.  ABM 4 and 12 exercise the order range.
 */
static const msetting METHODS[] = {
    {"RK4 h=2s", SC_PROP_RK4, 2.0, 0.0, 0.0, 0},
    {"RKF78 defaults", SC_PROP_RKF78, 0.0, 1e-12, 1e-6, 0},
    {"RKF45 rel=1e-14 abs=1e-14m", SC_PROP_RKF45, 0.0, 1e-14, 1e-14, 0},
    {"ABM8 h=10s", SC_PROP_ABM, 10.0, 0.0, 0.0, 8},
    {"ABM4 h=2.5s", SC_PROP_ABM, 2.5, 0.0, 0.0, 4},
    {"ABM12 h=30s", SC_PROP_ABM, 30.0, 0.0, 0.0, 12},
};
#define N_METHODS ((int)(sizeof METHODS / sizeof METHODS[0]))

static void
config_of(const msetting *ms, int with_stm, sc_prop_config *pc)
{
    sc_prop_defaults(pc);
    pc->method = ms->m;
    pc->with_stm = with_stm;
    if (ms->m == SC_PROP_RK4 || ms->m == SC_PROP_ABM)
        pc->step_s = ms->step_s;
    else
        pc->step_s = 0.0;
    if (ms->rel > 0.0) {
        pc->rel_tol = ms->rel;
        pc->abs_tol_m = ms->abs_m;
    }
    if (ms->order)
        pc->abm_order = ms->order;
}

#define CAP 40000

static sc_traj_node *
new_buf(sc_traj *tr)
{
    sc_traj_node *b = malloc(sizeof(sc_traj_node) * CAP);
    assert_non_null(b);
    assert_int_equal(sc_traj_init(tr, b, CAP), SC_OK);
    return b;
}

static void
prop_ok(const sc_prop_config *pc, const double x0[6], double t0, double tb, double te,
        sc_traj *tr)
{
    tb_ctx c = tb_make();
    int st = sc_propagate(pc, tb_accel, &c, x0, t0, tb, te, tr);
    if (st != SC_OK)
        print_error("sc_propagate: %s\n", sc_strerror(st));
    assert_int_equal(st, SC_OK);
}

/* ======================================================================== */
/* analytic two-body                                                         */

/*
 * Universal-variable propagation against Kepler's equation in the mean
 * anomaly: elements at t0, M + n dt, back to a state.  Two independent
 * algorithms (the elements route never uses chi or Stumpff functions).
 * Tolerance 2e-15 a per radian of mean motion (+1), ~10 roundings: the
 * anomaly's rounding grows like 1e-16 rad per radian of arc and either
 * solver's residual is below that; the measured error is printed.
 */
static void
check_vs_elements(const sc_kepler_elements *el0, const double *dts, int ndt)
{
    double x0[6], x[6], xe[6], n = sqrt(MU / pow(el0->a_m, 3));
    sc_kepler_elements el;
    int k;
    assert_int_equal(sc_kepler_to_state(MU, el0, x0), SC_OK);
    assert_int_equal(sc_kepler_from_state(MU, x0, &el), SC_OK);
    for (k = 0; k < ndt; k++) {
        double tol = 2e-15 * el0->a_m * (1.0 + fabs(n * dts[k])), err;
        sc_kepler_elements e1 = el;
        e1.m_rad = el.m_rad + n * dts[k];
        assert_int_equal(sc_kepler_to_state(MU, &e1, xe), SC_OK);
        assert_int_equal(sc_kepler_propagate(MU, x0, dts[k], x, NULL), SC_OK);
        err = dist3(x, xe);
        print_message("  a=%.0f km e=%.3f dt=%.1f s: |dr| = %.2e m (tol %.1e)\n",
                      el0->a_m / 1e3, el0->e, dts[k], err, tol);
        tu_close(err, 0.0, tol, "analytic vs elements, position (m)");
        tu_close(dist3(x + 3, xe + 3), 0.0, tol * n, "analytic vs elements, velocity (m/s)");
    }
}

static void
test_kepler_vs_elements(void **state)
{
    double tl = period_s(&LEO), tm = period_s(&MOLNIYA);
    const double dl[] = {1234.5, -4321.0, tl, 10.37 * tl, -3.5 * tl};
    const double dm[] = {600.0, 0.41 * tm, tm, -2.7 * tm};
    (void)state;
    check_vs_elements(&LEO, dl, 5);
    check_vs_elements(&MOLNIYA, dm, 4);
}

/* elements -> state against the circular closed form, and the elliptic
 * relations r = a (1 - e cos E) and vis-viva; state -> elements round trip */
static void
test_elements(void **state)
{
    sc_kepler_elements c = {7e6, 0.0, 0.0, 0.0, 0.0, 1.0}, back;
    double x[6], v = sqrt(MU / 7e6), e, ea, r;
    int k;
    (void)state;
    assert_int_equal(sc_kepler_to_state(MU, &c, x), SC_OK);
    /* circular equatorial: r = a (cos M, sin M, 0), v = sqrt(mu/a)(-sin M, cos M, 0);
     * 1e-8 m = 1.4e-15 relative, double rounding */
    TU_CLOSE(x[0], 7e6 * cos(1.0), 1e-8);
    TU_CLOSE(x[1], 7e6 * sin(1.0), 1e-8);
    TU_CLOSE(x[2], 0.0, 1e-8);
    TU_CLOSE(x[3], -v * sin(1.0), 1e-11);
    TU_CLOSE(x[4], v * cos(1.0), 1e-11);
    TU_CLOSE(x[5], 0.0, 1e-11);
    /* Molniya: radius from Kepler's equation solved here by bisection */
    assert_int_equal(sc_kepler_to_state(MU, &MOLNIYA, x), SC_OK);
    e = MOLNIYA.e;
    {
        double lo = 0.0, hi = SC_2PI;
        for (k = 0; k < 200; k++) {
            ea = 0.5 * (lo + hi);
            if (ea - e * sin(ea) < MOLNIYA.m_rad)
                lo = ea;
            else
                hi = ea;
        }
    }
    r = MOLNIYA.a_m * (1.0 - e * cos(ea));
    tu_close_rel(norm3(x), r, 1e-14, 0.0, "Molniya |r| vs a(1 - e cos E)");
    tu_close_rel(norm3(x + 3) * norm3(x + 3), MU * (2.0 / r - 1.0 / MOLNIYA.a_m), 1e-13,
                 0.0, "Molniya vis-viva");
    /* angular momentum sqrt(mu p) and its direction (i, raan) */
    {
        double h[3] = {x[1] * x[5] - x[2] * x[4], x[2] * x[3] - x[0] * x[5],
                       x[0] * x[4] - x[1] * x[3]};
        double hn = norm3(h);
        tu_close_rel(hn, sqrt(MU * MOLNIYA.a_m * (1 - e * e)), 1e-14, 0.0, "|h|");
        TU_CLOSE(h[2] / hn, cos(MOLNIYA.i_rad), 1e-14);
        TU_CLOSE(h[0] / hn, sin(MOLNIYA.i_rad) * sin(MOLNIYA.raan_rad), 1e-14);
    }
    /* round trip: angles to 1e-12 rad (rounding amplified by 1/e for the
     * LEO's e = 0.001 split between argp and M; their sum to 1e-14) */
    assert_int_equal(sc_kepler_to_state(MU, &LEO, x), SC_OK);
    assert_int_equal(sc_kepler_from_state(MU, x, &back), SC_OK);
    tu_close_rel(back.a_m, LEO.a_m, 1e-14, 0.0, "round trip a");
    TU_CLOSE(back.e, LEO.e, 1e-14);
    TU_CLOSE(back.i_rad, LEO.i_rad, 1e-14);
    TU_CLOSE(back.raan_rad, LEO.raan_rad, 1e-14);
    TU_CLOSE(back.argp_rad, LEO.argp_rad, 1e-11);
    TU_CLOSE(back.m_rad, LEO.m_rad, 1e-11);
    TU_CLOSE(back.argp_rad + back.m_rad, LEO.argp_rad + LEO.m_rad, 1e-13);
}

/* hyperbolic and parabolic arcs against the closed forms above, both
 * directions, through periapsis; 1e-13 relative (~500 roundings; the
 * closed forms' own hyperbolic functions carry a few) */
static void
check_conic(double e, const double *t2s, int n)
{
    const double t1 = -1800.0;
    double x1[6], x2[6], x[6], ep = 0.0, ev = 0.0;
    int k;
    if (e > 1.0)
        hyperbola_state(7000e3, e, t1, x1);
    else
        parabola_state(7000e3, t1, x1);
    for (k = 0; k < n; k++) {
        if (e > 1.0)
            hyperbola_state(7000e3, e, t2s[k], x2);
        else
            parabola_state(7000e3, t2s[k], x2);
        assert_int_equal(sc_kepler_propagate(MU, x1, t2s[k] - t1, x, NULL), SC_OK);
        ep = fmax(ep, dist3(x, x2) / norm3(x2));
        ev = fmax(ev, dist3(x + 3, x2 + 3) / norm3(x2 + 3));
    }
    print_message("  e = %.2f: max |dr|/r = %.2e, |dv|/v = %.2e\n", e, ep, ev);
    tu_close(ep, 0.0, 1e-13, "conic position (relative)");
    tu_close(ev, 0.0, 1e-13, "conic velocity (relative)");
    /* and back from the last (far: 1e6 s) state, where F's terms cancel
     * strongly on hyperbolas (a case that once failed to converge).  The
     * far state is known to a few roundings, ~1e-15 |r2|, i.e. in time
     * to 1e-15 |r2|/|v2|, which moves the near end by |v1| times that:
     * the problem's own conditioning, tolerance 1e-14 |r2| |v1|/|v2|.
     * For e >= 1.8 the universal Kepler equation started far out is worse
     * conditioned than the problem (its terms r0 U1 and sigma0 U2 grow like
     * exp(dH) and cancel; orbit.h, sc_kepler_propagate note 4): there the
     * documented bound 1e-11 |r2| applies (measured and printed). */
    assert_int_equal(sc_kepler_propagate(MU, x2, t1 - t2s[n - 1], x, NULL), SC_OK);
    ep = dist3(x, x1);
    print_message("          return from 1e6 s: |dr| = %.2e m = %.1e r2, v1/v2 = %.1f\n",
                  ep, ep / norm3(x2), norm3(x1 + 3) / norm3(x2 + 3));
    tu_close(ep, 0.0, e < 1.5 ? 1e-14 * norm3(x2) * norm3(x1 + 3) / norm3(x2 + 3)
                              : 1e-11 * norm3(x2), "conic return from far (m)");
}

static void
test_kepler_hyperbolic_parabolic(void **state)
{
    const double t2s[] = {-3600.0, -300.0, 0.0, 900.0, 7200.0, 86400.0, 1e6};
    (void)state;
    check_conic(1.0, t2s, 7);
    check_conic(1.05, t2s, 7);
    check_conic(1.8, t2s, 7);
    check_conic(4.0, t2s, 7);
}

/*
 * Near-parabolic arcs (e = 1 -+ 1e-7), where the elliptic and hyperbolic
 * closed forms lose their digits, against RKF78 at tight tolerance
 * (rel 1e-14): 1e-9 relative covers the integrator's global error over the
 * 3 h arc (measured and printed).
 */
static void
test_kepler_near_parabolic(void **state)
{
    const double de[] = {-1e-7, 1e-7};
    sc_prop_config pc;
    sc_traj tr;
    sc_traj_node *b = new_buf(&tr);
    double x0[6], x[6], xn[6];
    int i;
    (void)state;
    sc_prop_defaults(&pc);
    pc.rel_tol = 1e-14;
    pc.abs_tol_m = 1e-9;
    pc.with_stm = 0;
    pc.max_step_s = 600.0;
    for (i = 0; i < 2; i++) {
        double q = 7000e3, e = 1.0 + de[i], vp = sqrt(MU * (1.0 + e) / q);
        double pf[6] = {q, 0, 0, 0, vp, 0};
        rot_state(pf, x0);
        prop_ok(&pc, x0, 0.0, -3000.0, 8000.0, &tr);
        assert_int_equal(sc_traj_eval(&tr, 8000.0, xn, NULL), SC_OK);
        assert_int_equal(sc_kepler_propagate(MU, x0, 8000.0, x, NULL), SC_OK);
        print_message("  e = 1%+.0e: |dr|/r analytic vs RKF78 = %.2e\n", de[i],
                      dist3(x, xn) / norm3(xn));
        tu_close_rel(dist3(x, xn), 0.0, 1e-9, norm3(xn), "near-parabolic position");
        assert_int_equal(sc_traj_eval(&tr, -3000.0, xn, NULL), SC_OK);
        assert_int_equal(sc_kepler_propagate(MU, x0, -3000.0, x, NULL), SC_OK);
        tu_close_rel(dist3(x, xn), 0.0, 1e-9, norm3(xn), "near-parabolic backward");
    }
    free(b);
}

/* ---- STM ------------------------------------------------------------------ */

/*
 * Central differences of a propagation x(X0) with steps dr (m), dv (m/s).
 * Steps of 1 m and 1 mm/s rather than 1 mm and 1 um/s: the truncation
 * error is (d/r)^2 times the growth of the third derivative, ~(3 n t)^2/6,
 * i.e. below 1e-12 relative over a revolution, while the rounding error
 * of a 7000 km position (1e-9 m, more for an integrator) over a 2 mm
 * baseline would already be 5e-7 - too close to the 1e-6 tolerance.
 */
typedef int (*prop_fn)(void *ctx, const double x0[6], double xt[6]);

static void
stm_fd(prop_fn pf, void *ctx, const double x0[6], double phi[6][6])
{
    double xp[6], xm[6], yp[6], ym[6];
    int i, j;
    for (j = 0; j < 6; j++) {
        double d = j < 3 ? 1.0 : 1e-3;
        memcpy(xp, x0, sizeof xp);
        memcpy(xm, x0, sizeof xm);
        xp[j] += d;
        xm[j] -= d;
        assert_int_equal(pf(ctx, xp, yp), SC_OK);
        assert_int_equal(pf(ctx, xm, ym), SC_OK);
        for (i = 0; i < 6; i++)
            phi[i][j] = (yp[i] - ym[i]) / (2.0 * d);
    }
}

typedef struct {
    double dt;
} kep_arg;

static int
kep_prop(void *ctx, const double x0[6], double xt[6])
{
    return sc_kepler_propagate(MU, x0, ((kep_arg *)ctx)->dt, xt, NULL);
}

static void
check_kepler_stm(const double x0[6], double dt, const char *what)
{
    double phi[6][6], fd[6][6], x[6], err;
    kep_arg ka;
    ka.dt = dt;
    assert_int_equal(sc_kepler_propagate(MU, x0, dt, x, phi), SC_OK);
    stm_fd(kep_prop, &ka, x0, fd);
    err = stm_rel_err(phi, fd, norm3(x0));
    print_message("  analytic STM vs FD, %s: %.2e\n", what, err);
    tu_close(err, 0.0, 1e-6, what);
}

static void
test_kepler_stm_fd(void **state)
{
    double x0[6], tl = period_s(&LEO), x1[6];
    (void)state;
    leo_state(x0);
    check_kepler_stm(x0, tl, "LEO 1 rev");
    check_kepler_stm(x0, -0.37 * tl, "LEO -0.37 rev");
    check_kepler_stm(x0, 5.2 * tl, "LEO 5.2 rev");
    assert_int_equal(sc_kepler_to_state(MU, &MOLNIYA, x1), SC_OK);
    check_kepler_stm(x1, 0.63 * period_s(&MOLNIYA), "Molniya 0.63 rev");
    hyperbola_state(7000e3, 1.8, -1800.0, x1);
    check_kepler_stm(x1, 4000.0, "hyperbola e=1.8");
    parabola_state(7000e3, -1800.0, x1);
    check_kepler_stm(x1, 4000.0, "parabola");
}

/* Phi' J Phi - J in the natural units of stm_rel_err (where the scaled Phi
 * is symplectic too: D J D = J / (L^2/tau)), relative to max|Phi~|^2 */
static double
symplectic_err(double phi[6][6], double r0)
{
    double tau = sqrt(r0 * r0 * r0 / MU), p[6][6], mx = 0.0, md = 0.0;
    int i, j, k;
    for (i = 0; i < 6; i++) {
        for (j = 0; j < 6; j++) {
            double s = (i < 3 && j >= 3) ? 1.0 / tau : (i >= 3 && j < 3) ? tau : 1.0;
            p[i][j] = phi[i][j] * s;
            mx = fmax(mx, fabs(p[i][j]));
        }
    }
    for (i = 0; i < 6; i++) {
        for (j = 0; j < 6; j++) {
            /* (P' J P)_ij = sum_k P_ki (J P)_kj, (J P)_kj = P_{k+3,j} (k<3), -P_{k-3,j} */
            double s = 0.0, jij = (j == i + 3) ? 1.0 : (i == j + 3) ? -1.0 : 0.0;
            for (k = 0; k < 3; k++)
                s += p[k][i] * p[k + 3][j] - p[k + 3][i] * p[k][j];
            md = fmax(md, fabs(s - jij));
        }
    }
    return md / (mx * mx);
}

/*
 * The symplectic identity (an independent property of Hamiltonian flows)
 * for the analytic STM, and the composition Phi(t2,t0) = Phi(t2,t1)
 * Phi(t1,t0).  Tolerance 1e-13 relative: a few hundred roundings of
 * entries up to max|Phi~| (measured: 1e-14 and below, printed).
 */
static void
test_stm_symplectic_composition(void **state)
{
    double x0[6], x1[6], x2[6], p10[6][6], p21[6][6], p20[6][6], pc[6][6];
    double tl = period_s(&LEO), t1 = 0.43 * tl, t2 = 1.71 * tl, err;
    int i, j, k;
    (void)state;
    leo_state(x0);
    assert_int_equal(sc_kepler_propagate(MU, x0, t1, x1, p10), SC_OK);
    assert_int_equal(sc_kepler_propagate(MU, x1, t2 - t1, x2, p21), SC_OK);
    assert_int_equal(sc_kepler_propagate(MU, x0, t2, x2, p20), SC_OK);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            for (pc[i][j] = 0.0, k = 0; k < 6; k++)
                pc[i][j] += p21[i][k] * p10[k][j];
    err = stm_rel_err(pc, p20, norm3(x0));
    print_message("  composition: %.2e\n", err);
    tu_close(err, 0.0, 1e-13, "Phi(t2,t1) Phi(t1,t0) vs Phi(t2,t0)");
    err = symplectic_err(p20, norm3(x0));
    print_message("  symplectic LEO 1.71 rev: %.2e\n", err);
    tu_close(err, 0.0, 1e-13, "LEO Phi' J Phi - J");
    assert_int_equal(sc_kepler_to_state(MU, &MOLNIYA, x1), SC_OK);
    assert_int_equal(sc_kepler_propagate(MU, x1, 0.77 * period_s(&MOLNIYA), x2, p20), SC_OK);
    err = symplectic_err(p20, norm3(x1));
    print_message("  symplectic Molniya: %.2e\n", err);
    tu_close(err, 0.0, 1e-13, "Molniya Phi' J Phi - J");
    hyperbola_state(7000e3, 1.8, -1800.0, x1);
    assert_int_equal(sc_kepler_propagate(MU, x1, 4000.0, x2, p20), SC_OK);
    err = symplectic_err(p20, norm3(x1));
    print_message("  symplectic hyperbola: %.2e\n", err);
    tu_close(err, 0.0, 1e-13, "hyperbola Phi' J Phi - J");
}

/* ======================================================================== */
/* numerical integrators                                                      */

static void
energy_angmom(const double x[6], double *en, double h[3])
{
    en[0] = 0.5 * (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - MU / norm3(x);
    h[0] = x[1] * x[5] - x[2] * x[4];
    h[1] = x[2] * x[3] - x[0] * x[5];
    h[2] = x[0] * x[4] - x[1] * x[3];
}

/*
 * One revolution of the LEO with each method against the analytic
 * solution: position < 1 mm (the requirement), Phi < 1e-6 relative (the
 * STM requirement); and conservation of energy and angular momentum at
 * every node < 1e-12 relative (the requirement; the settings in METHODS
 * are those that achieve it).  RHS counts per revolution are printed.
 */
static void
test_numeric_one_rev(void **state)
{
    double x0[6], xa[6], pa[6][6], x[6], p[6][6], tl = period_s(&LEO);
    double e0, h0[3];
    sc_traj tr;
    sc_traj_node *b = new_buf(&tr);
    int m, i;
    (void)state;
    leo_state(x0);
    energy_angmom(x0, &e0, h0);
    assert_int_equal(sc_kepler_propagate(MU, x0, tl, xa, pa), SC_OK);
    for (m = 0; m < N_METHODS; m++) {
        sc_prop_config pc;
        double de = 0.0, dh = 0.0, ep, ev, es;
        config_of(&METHODS[m], 1, &pc);
        prop_ok(&pc, x0, 0.0, 0.0, tl, &tr);
        assert_int_equal(sc_traj_eval(&tr, tl, x, p), SC_OK);
        for (i = 0; i < tr.n; i++) {
            double en, h[3];
            energy_angmom(tr.node[i].x, &en, h);
            de = fmax(de, fabs(en - e0) / fabs(e0));
            dh = fmax(dh, dist3(h, h0) / norm3(h0));
        }
        ep = dist3(x, xa);
        ev = dist3(x + 3, xa + 3);
        es = stm_rel_err(p, pa, norm3(x0));
        print_message("  %-28s |dr| %.2e m |dv| %.2e m/s Phi %.1e dE/E %.1e dh/h %.1e "
                      "nodes %d rhs/rev %d rejected %d\n", METHODS[m].name, ep, ev, es, de,
                      dh, tr.n, tr.n_rhs, tr.n_reject);
        tu_close(ep, 0.0, 1e-3, METHODS[m].name);
        tu_close(es, 0.0, 1e-6, "numerical Phi vs analytic");
        tu_close(de, 0.0, 1e-12, "energy conservation");
        tu_close(dh, 0.0, 1e-12, "angular momentum conservation");
    }
    free(b);
}

/* the integrator's STM against central differences of the same integrator
 * (run without the STM: error control uses the state only, so the step
 * sequence is the same) */
typedef struct {
    sc_prop_config pc;
    sc_traj *tr;
    double t;
} num_arg;

static int
num_prop(void *ctx, const double x0[6], double xt[6])
{
    num_arg *na = ctx;
    tb_ctx c = tb_make();
    int st = sc_propagate(&na->pc, tb_accel, &c, x0, 0.0, 0.0, na->t, na->tr);
    if (st == SC_OK)
        memcpy(xt, na->tr->node[na->tr->n - 1].x, 6 * sizeof(double));
    return st;
}

static void
test_numeric_stm_fd(void **state)
{
    double x0[6], fd[6][6], p[6][6], x[6], err;
    sc_traj tr;
    sc_traj_node *b = new_buf(&tr);
    num_arg na;
    int m;
    (void)state;
    leo_state(x0);
    na.tr = &tr;
    na.t = period_s(&LEO);
    for (m = 0; m < N_METHODS; m++) {
        config_of(&METHODS[m], 0, &na.pc);
        stm_fd(num_prop, &na, x0, fd);
        config_of(&METHODS[m], 1, &na.pc);
        prop_ok(&na.pc, x0, 0.0, 0.0, na.t, &tr);
        assert_int_equal(sc_traj_eval(&tr, na.t, x, p), SC_OK);
        err = stm_rel_err(p, fd, norm3(x0));
        print_message("  %-28s STM vs FD: %.2e\n", METHODS[m].name, err);
        tu_close(err, 0.0, 1e-6, METHODS[m].name);
        /* the numerical STM is symplectic to its integration accuracy: the
         * defect is first order in the error dPhi (<= 2 |dPhi|/|Phi|), and
         * every setting here integrates Phi to < 5e-10 relative (measured
         * against the analytic STM in test_numeric_one_rev: <= 1.4e-10) */
        err = symplectic_err(p, norm3(x0));
        print_message("  %-28s symplectic: %.2e\n", METHODS[m].name, err);
        tu_close(err, 0.0, 1e-9, "numerical Phi' J Phi - J");
    }
    free(b);
}

/*
 * Dense output at s = 0.28, 0.5, 0.75 of each step against a direct integration
 * to the same time (same settings: the same steps up to the bracket, then
 * one short step, so the difference is the interpolation error).
 * Position bound: the quintic Hermite error is r^(6)(xi) s^3 (1-s)^3 h^6 /
 * 720; for the near-circular orbit |r^(6)| <= a (1+e) n^6 (1 + 64 e) (the
 * 2n harmonic is of relative size e), so at s = 1/2 the bound is
 * B = 1.07 a n^6 (h/2)^6 / 720 (~1e-5 m at h = 60 s).  Tolerance 1.1 B
 * per interval + 1e-8 m for the two integrations' own difference.
 * Velocity: the derivative of the error term s^3 (1-s)^3 h^6 peaks at
 * 0.054 h^5, i.e. 3.5 B / h; tolerance (6 B + 2e-8 m) / h, where 1e-8 m
 * covers the rounding of the node positions (ulp of 7000 km = 1e-9 m,
 * accumulated over the integration), which the derivative weights
 * (<= 1.9/h) turn into ~2e-10 m/s at 10 s nodes.  Phi: 1e-8 relative (the requirement; a cubic
 * Hermite in Phi measures 6e-7 here, the quintic analogue 5e-11).
 */
static void
check_dense(const msetting *ms, int stride)
{
    sc_prop_config pc;
    sc_traj tr, td;
    sc_traj_node *b = new_buf(&tr), *bd = new_buf(&td);
    double x0[6], tl = period_s(&LEO), n = sqrt(MU / pow(LEO.a_m, 3));
    double mp = 0.0, mv = 0.0, mphi = 0.0, worst_bnd = 0.0;
    int i, q;
    leo_state(x0);
    config_of(ms, 1, &pc);
    prop_ok(&pc, x0, 0.0, 0.0, tl, &tr);
    for (i = 0; i + 1 < tr.n; i += stride) {
        double h = tr.node[i + 1].t_s - tr.node[i].t_s;
        double bnd = 1.07 * LEO.a_m * (1.0 + LEO.e) * pow(n * h / 2.0, 6) / 720.0;
        worst_bnd = fmax(worst_bnd, bnd);
        for (q = 0; q < 3; q++) {
            /* s = 0.28: near the peak of the velocity error term */
            static const double sq[3] = {0.28, 0.5, 0.75};
            double t = tr.node[i].t_s + sq[q] * h, x[6], p[6][6], xd[6], ep, ev, eph;
            assert_int_equal(sc_traj_eval(&tr, t, x, p), SC_OK);
            prop_ok(&pc, x0, 0.0, 0.0, t, &td);
            memcpy(xd, td.node[td.n - 1].x, sizeof xd);
            ep = dist3(x, xd);
            ev = dist3(x + 3, xd + 3);
            eph = stm_rel_err(p, td.node[td.n - 1].phi, norm3(x0));
            mp = fmax(mp, ep);
            mv = fmax(mv, ev);
            mphi = fmax(mphi, eph);
            tu_close(ep, 0.0, 1.1 * bnd + 1e-8, "dense position vs direct (m)");
            tu_close(ev, 0.0, (6.0 * bnd + 2e-8) / h, "dense velocity vs direct (m/s)");
            tu_close(eph, 0.0, 1e-8, "dense Phi vs direct (relative)");
        }
    }
    print_message("  %-28s dense: |dr| %.2e m (bound B %.1e m) |dv| %.2e m/s Phi %.2e\n",
                  ms->name, mp, worst_bnd, mv, mphi);
    free(b);
    free(bd);
}

static void
test_dense_output(void **state)
{
    (void)state;
    check_dense(&METHODS[1], 1);  /* RKF78 defaults: every step */
    check_dense(&METHODS[3], 20); /* ABM8 */
    check_dense(&METHODS[0], 100); /* RK4 */
}

/*
 * A TWO_BODY trajectory (analytic evaluation from x0) against the RKF78
 * trajectory's dense output at off-node times: tolerance 3e-5 m = the
 * dense-output bound above (1e-5 m) plus RKF78's global error (< 1e-6 m)
 * with margin; Phi 1e-8.
 */
static void
test_two_body_traj(void **state)
{
    sc_prop_config pc;
    sc_traj ta, tn;
    sc_traj_node nodes[1], *b = new_buf(&tn);
    double x0[6], tl = period_s(&LEO), xa[6], xn[6], pa[6][6], pn[6][6];
    int k;
    (void)state;
    leo_state(x0);
    sc_prop_defaults(&pc);
    pc.method = SC_PROP_TWO_BODY;
    assert_int_equal(sc_traj_init(&ta, nodes, 1), SC_OK);
    assert_int_equal(sc_propagate(&pc, NULL, NULL, x0, 100.0, -tl, tl, &ta), SC_OK);
    assert_int_equal(ta.n, 1);
    pc.method = SC_PROP_RKF78;
    prop_ok(&pc, x0, 100.0, -tl, tl, &tn);
    for (k = 0; k < 37; k++) {
        double t = -tl + (2.0 * tl) * (k + 0.5) / 37.0;
        assert_int_equal(sc_traj_eval(&ta, t, xa, pa), SC_OK);
        assert_int_equal(sc_traj_eval(&tn, t, xn, pn), SC_OK);
        tu_close(dist3(xa, xn), 0.0, 3e-5, "TWO_BODY vs RKF78 position (m)");
        tu_close(stm_rel_err(pn, pa, norm3(x0)), 0.0, 1e-8, "TWO_BODY vs RKF78 Phi");
    }
    free(b);
}

/*
 * Backward propagation: t_begin = t0 - 1 rev, t_end = t0 + 0.5 rev.
 * Nodes sorted, the span's ends and t0 hit exactly; the state and Phi at
 * t0 - T against the analytic solution (1 mm, 1e-6: the forward
 * requirements), and consistency: from x(t0 - T) forward to t0 returns x0
 * to within twice the one-way error (< 2 mm; measured and printed).
 */
static void
test_backward(void **state)
{
    double x0[6], xa[6], pa[6][6], x[6], p[6][6], xb[6], tl = period_s(&LEO);
    double t0 = 500.0;
    sc_traj tr;
    sc_traj_node *b = new_buf(&tr);
    int m, i, found;
    (void)state;
    leo_state(x0);
    assert_int_equal(sc_kepler_propagate(MU, x0, -tl, xa, pa), SC_OK);
    for (m = 0; m < N_METHODS; m++) {
        sc_prop_config pc;
        double e1, e2;
        config_of(&METHODS[m], 1, &pc);
        prop_ok(&pc, x0, t0, t0 - tl, t0 + 0.5 * tl, &tr);
        assert_true(tr.node[0].t_s == t0 - tl);
        assert_true(tr.node[tr.n - 1].t_s == t0 + 0.5 * tl);
        for (found = 0, i = 0; i < tr.n; i++) {
            if (i > 0)
                assert_true(tr.node[i].t_s > tr.node[i - 1].t_s);
            if (tr.node[i].t_s == t0) {
                found = 1;
                assert_memory_equal(tr.node[i].x, x0, sizeof x0);
            }
        }
        assert_true(found);
        assert_int_equal(sc_traj_eval(&tr, t0 - tl, x, p), SC_OK);
        e1 = dist3(x, xa);
        tu_close(e1, 0.0, 1e-3, "backward position vs analytic (m)");
        tu_close(stm_rel_err(p, pa, norm3(x0)), 0.0, 1e-6, "backward Phi vs analytic");
        memcpy(xb, x, sizeof xb);
        prop_ok(&pc, xb, t0 - tl, t0 - tl, t0, &tr);
        e2 = dist3(tr.node[tr.n - 1].x, x0);
        print_message("  %-28s backward |dr| %.2e m, round trip %.2e m\n", METHODS[m].name,
                      e1, e2);
        tu_close(e2, 0.0, 2e-3, "backward then forward returns x0 (m)");
    }
    free(b);
}

/* ---- bad input -------------------------------------------------------------- */

static void
test_bad_input(void **state)
{
    sc_prop_config pc;
    sc_traj tr;
    sc_traj_node small[5], *b = new_buf(&tr);
    double x0[6], xn[6], x[6], p[6][6], tl = period_s(&LEO);
    tb_ctx c = tb_make();
    int m;
    (void)state;
    leo_state(x0);
    for (m = 0; m < N_METHODS; m++) {
        config_of(&METHODS[m], 1, &pc);
        memcpy(xn, x0, sizeof xn);
        xn[4] = NAN;
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, xn, 0, 0, 100, &tr), SC_EINVAL);
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 10, 100, &tr), SC_EINVAL);
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 200, 10, 100, &tr), SC_EINVAL);
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, NAN, 0, 100, &tr), SC_EINVAL);
        assert_int_equal(sc_propagate(&pc, NULL, &c, x0, 0, 0, 100, &tr), SC_EINVAL);
        /* buffer too small */
        {
            sc_traj ts;
            assert_int_equal(sc_traj_init(&ts, small, 5), SC_OK);
            assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, tl, &ts), SC_EFULL);
            assert_int_equal(ts.n, 0);
        }
        /* the callback's error is passed through; the trajectory is emptied */
        c = tb_make();
        c.fail_after = 50;
        c.fail_status = SC_EDOMAIN;
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, -tl, tl, &tr), SC_EDOMAIN);
        assert_int_equal(tr.n, 0);
        assert_int_equal(sc_traj_eval(&tr, 0.0, x, NULL), SC_EINVAL);
        /* NaN accelerations: the step control (RKF) or the node check stops it */
        c = tb_make();
        c.nan_after = 30;
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, tl, &tr), SC_ESTEP);
        /* a warning does not abort and comes back */
        c = tb_make();
        c.warn = SC_WARN_DUBIOUS;
        assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, 600, &tr), SC_WARN_DUBIOUS);
        assert_true(tr.n > 1);
        c = tb_make();
    }
    /* settings */
    config_of(&METHODS[3], 1, &pc);
    pc.abm_order = 3;
    assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, 100, &tr), SC_EINVAL);
    pc.abm_order = 13;
    assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, 100, &tr), SC_EINVAL);
    config_of(&METHODS[0], 1, &pc);
    pc.step_s = 0.0;
    assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, 100, &tr), SC_EINVAL);
    sc_prop_defaults(&pc);
    pc.max_step_s = 0.0;
    assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, 100, &tr), SC_EINVAL);
    sc_prop_defaults(&pc);
    pc.method = (sc_prop_method)9;
    assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, 100, &tr), SC_EINVAL);
    /* min step too large for the tolerance: SC_ESTEP */
    sc_prop_defaults(&pc);
    pc.max_step_s = 600.0;
    pc.min_step_s = 500.0;
    pc.step_s = 600.0;
    assert_int_equal(sc_propagate(&pc, tb_accel, &c, x0, 0, 0, tl, &tr), SC_ESTEP);
    assert_int_equal(sc_traj_init(&tr, b, 0), SC_EINVAL);
    assert_int_equal(sc_traj_init(&tr, NULL, 10), SC_EINVAL);
    assert_int_equal(sc_traj_init(&tr, b, CAP), SC_OK);

    /* evaluation: outside the span, NaN, phi without the STM; outputs kept */
    sc_prop_defaults(&pc);
    prop_ok(&pc, x0, 0.0, -100.0, 100.0, &tr);
    x[0] = 12345.0;
    p[0][0] = 777.0;
    assert_int_equal(sc_traj_eval(&tr, 100.5, x, p), SC_EDOMAIN);
    assert_int_equal(sc_traj_eval(&tr, -100.5, x, p), SC_EDOMAIN);
    assert_int_equal(sc_traj_eval(&tr, NAN, x, p), SC_EINVAL);
    assert_int_equal(sc_traj_eval(NULL, 0.0, x, p), SC_EINVAL);
    assert_true(x[0] == 12345.0 && p[0][0] == 777.0);
    pc.with_stm = 0;
    prop_ok(&pc, x0, 0.0, -100.0, 100.0, &tr);
    assert_int_equal(sc_traj_eval(&tr, 10.0, x, p), SC_EINVAL);
    assert_int_equal(sc_traj_eval(&tr, 10.0, x, NULL), SC_OK);

    /* analytic */
    x[0] = 12345.0;
    assert_int_equal(sc_kepler_propagate(MU, xn, 10.0, x, p), SC_EINVAL);
    assert_int_equal(sc_kepler_propagate(-MU, x0, 10.0, x, p), SC_EINVAL);
    assert_int_equal(sc_kepler_propagate(MU, x0, NAN, x, p), SC_EINVAL);
    memset(xn, 0, sizeof xn);
    assert_int_equal(sc_kepler_propagate(MU, xn, 10.0, x, p), SC_EINVAL);
    assert_true(x[0] == 12345.0 && p[0][0] == 777.0);
    {
        sc_kepler_elements el = LEO;
        el.e = 1.0;
        assert_int_equal(sc_kepler_to_state(MU, &el, x), SC_EINVAL);
        el = LEO;
        el.a_m = -1.0;
        assert_int_equal(sc_kepler_to_state(MU, &el, x), SC_EINVAL);
        el = LEO;
        el.i_rad = NAN;
        assert_int_equal(sc_kepler_to_state(MU, &el, x), SC_EINVAL);
        hyperbola_state(7000e3, 1.8, 0.0, xn);
        assert_int_equal(sc_kepler_from_state(MU, xn, &el), SC_EINVAL);
        memcpy(xn, x0, sizeof xn);
        memcpy(xn + 3, x0, 3 * sizeof(double)); /* rectilinear: v parallel to r */
        assert_int_equal(sc_kepler_from_state(MU, xn, &el), SC_EINVAL);
    }
    free(b);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kepler_vs_elements),
        cmocka_unit_test(test_elements),
        cmocka_unit_test(test_kepler_hyperbolic_parabolic),
        cmocka_unit_test(test_kepler_near_parabolic),
        cmocka_unit_test(test_kepler_stm_fd),
        cmocka_unit_test(test_stm_symplectic_composition),
        cmocka_unit_test(test_numeric_one_rev),
        cmocka_unit_test(test_numeric_stm_fd),
        cmocka_unit_test(test_dense_output),
        cmocka_unit_test(test_two_body_traj),
        cmocka_unit_test(test_backward),
        cmocka_unit_test(test_bad_input),
    };
    sc_gsl_quiet();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
