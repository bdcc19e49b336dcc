/*
 * propagate.c - numerical orbit propagation with the variational equations
 * (RK4, RKF7(8), RKF4(5), Adams-Bashforth-Moulton PECE), the trajectory
 * node buffer and its dense output.  See include/selfcal/orbit.h.
 *
 * The integrated vector is y = (r, v, Phi): 6 components, or 42 with the
 * STM (Phi row-major).  All work arrays are fixed-size, on the stack.
 */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/orbit.h"
#include "selfcal/status.h"
#include "trajeval.h"
#include "util.h"

#define NY 42
#define RK_MAX_STAGES 13
/* RKF step-size control (Hairer, Norsett & Wanner 1993, II.4) */
#define STEP_SAFETY 0.9
#define STEP_FAC_MIN 0.2
#define STEP_FAC_MAX 5.0
#define MIN_STEP_FLOOR_S 1e-9
/* RKF78 substeps per ABM starting step: the 8th-order local error of a
 * 2.5 s substep in LEO is ~1e-24 of the radius, so the start never
 * dominates the Adams error */
#define ABM_START_SUBSTEPS 4
/* fixed-step grids: a remainder below this fraction of the step is
 * rounding, not a step */
#define GRID_EPS 1e-9

/* an explicit Runge-Kutta table; b: propagated solution, e: b - b_low
 * (NULL for none), q: order of the lower solution (error ~ h^(q+1)) */
typedef struct {
    int s, q;
    const double *c, *a, *b, *e;
} rk_table;

static const double rk4_c[4] = {0.0, 0.5, 0.5, 1.0};
static const double rk4_a[16] = {0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1.0, 0};
static const double rk4_b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
static const rk_table tab_rk4 = {4, 4, rk4_c, rk4_a, rk4_b, NULL};

/* Fehlberg 1969 (NASA TR R-315), table III: 4th/5th order pair */
static const double f45_c[6] = {0.0, 0.25, 0.375, 12.0 / 13.0, 1.0, 0.5};
static const double f45_a[36] = {
    0, 0, 0, 0, 0, 0,
    0.25, 0, 0, 0, 0, 0,
    3.0 / 32.0, 9.0 / 32.0, 0, 0, 0, 0,
    1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0, 0, 0, 0,
    439.0 / 216.0, -8.0, 3680.0 / 513.0, -845.0 / 4104.0, 0, 0,
    -8.0 / 27.0, 2.0, -3544.0 / 2565.0, 1859.0 / 4104.0, -11.0 / 40.0, 0};
static const double f45_b[6] = {16.0 / 135.0, 0.0, 6656.0 / 12825.0,
                                28561.0 / 56430.0, -9.0 / 50.0, 2.0 / 55.0};
/* b5 - b4, b4 = (25/216, 0, 1408/2565, 2197/4104, -1/5, 0) */
static const double f45_e[6] = {1.0 / 360.0, 0.0, -128.0 / 4275.0,
                                -2197.0 / 75240.0, 1.0 / 50.0, 2.0 / 55.0};
static const rk_table tab_rkf45 = {6, 4, f45_c, f45_a, f45_b, f45_e};

/* Fehlberg 1968 (NASA TR R-287), table X: 7th/8th order pair, 13 stages */
static const double f78_c[13] = {0.0, 2.0 / 27.0, 1.0 / 9.0, 1.0 / 6.0, 5.0 / 12.0,
                                 0.5, 5.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0, 1.0 / 3.0,
                                 1.0, 0.0, 1.0};
static const double f78_a[169] = {
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    2.0 / 27.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    1.0 / 36.0, 1.0 / 12.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    1.0 / 24.0, 0, 1.0 / 8.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    5.0 / 12.0, 0, -25.0 / 16.0, 25.0 / 16.0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    1.0 / 20.0, 0, 0, 0.25, 0.2, 0, 0, 0, 0, 0, 0, 0, 0,
    -25.0 / 108.0, 0, 0, 125.0 / 108.0, -65.0 / 27.0, 125.0 / 54.0, 0, 0, 0, 0, 0, 0, 0,
    31.0 / 300.0, 0, 0, 0, 61.0 / 225.0, -2.0 / 9.0, 13.0 / 900.0, 0, 0, 0, 0, 0, 0,
    2.0, 0, 0, -53.0 / 6.0, 704.0 / 45.0, -107.0 / 9.0, 67.0 / 90.0, 3.0, 0, 0, 0, 0, 0,
    -91.0 / 108.0, 0, 0, 23.0 / 108.0, -976.0 / 135.0, 311.0 / 54.0, -19.0 / 60.0,
    17.0 / 6.0, -1.0 / 12.0, 0, 0, 0, 0,
    2383.0 / 4100.0, 0, 0, -341.0 / 164.0, 4496.0 / 1025.0, -301.0 / 82.0,
    2133.0 / 4100.0, 45.0 / 82.0, 45.0 / 164.0, 18.0 / 41.0, 0, 0, 0,
    3.0 / 205.0, 0, 0, 0, 0, -6.0 / 41.0, -3.0 / 205.0, -3.0 / 41.0, 3.0 / 41.0,
    6.0 / 41.0, 0, 0, 0,
    -1777.0 / 4100.0, 0, 0, -341.0 / 164.0, 4496.0 / 1025.0, -289.0 / 82.0,
    2193.0 / 4100.0, 51.0 / 82.0, 33.0 / 164.0, 12.0 / 41.0, 0, 1.0, 0};
/* 8th-order weights; the 7th-order ones replace stages 11, 12 by 0, 10 */
static const double f78_b[13] = {0, 0, 0, 0, 0, 34.0 / 105.0, 9.0 / 35.0, 9.0 / 35.0,
                                 9.0 / 280.0, 9.0 / 280.0, 0, 41.0 / 840.0,
                                 41.0 / 840.0};
static const double f78_e[13] = {-41.0 / 840.0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                 -41.0 / 840.0, 41.0 / 840.0, 41.0 / 840.0};
static const rk_table tab_rkf78 = {13, 7, f78_c, f78_a, f78_b, f78_e};

/* the callback with its bookkeeping */
typedef struct {
    sc_accel_fn f;
    void *ctx;
    int ny;       /* 6 or 42 */
    int n_rhs;
    int warn;     /* largest warning status returned by f */
} rhs_ctx;

/* the integrator's position: time, y and dy/dt there */
typedef struct {
    double t;
    double y[NY], dy[NY];
} cursor;


/*
 * dy/dt: rdot = v, vdot = a, and the variational equations
 * dPhi/dt = [[0, I], [G, H]] Phi with G = da/dr, H = da/dv
 * (Montenbruck & Gill 2000, 7.1.2).
 */
static int
rhs(rhs_ctx *rc, double t, const double y[NY], double dy[NY])
{
    double a[3], g[3][3], hv[3][3];
    int i, j, k, st;
    const double (*phi)[6] = (const double (*)[6])(y + 6);
    double (*dphi)[6] = (double (*)[6])(dy + 6);
    memset(g, 0, sizeof g);
    memset(hv, 0, sizeof hv);
    rc->n_rhs++;
    st = rc->f(rc->ctx, t, y, y + 3, a, rc->ny > 6 ? g : NULL, rc->ny > 6 ? hv : NULL);
    if (st < 0)
        return st;
    if (st > rc->warn)
        rc->warn = st;
    for (i = 0; i < 3; i++) {
        dy[i] = y[i + 3];
        dy[i + 3] = a[i];
    }
    if (rc->ny == 6)
        return SC_OK;
    for (j = 0; j < 6; j++) {
        for (i = 0; i < 3; i++) {
            double s = 0.0;
            dphi[i][j] = phi[i + 3][j];
            for (k = 0; k < 3; k++)
                s += g[i][k] * phi[k][j] + hv[i][k] * phi[k + 3][j];
            dphi[i + 3][j] = s;
        }
    }
    return SC_OK;
}

/*
 * One explicit RK step of size h from c (dy at c already known: first
 * stage).  Returned: ynew and, when the table has one, the error estimate
 * of the state components err[6].
 */
static int
erk_step(const rk_table *tb, rhs_ctx *rc, const cursor *c, double h,
         double ynew[NY], double err[6])
{
    double k[RK_MAX_STAGES][NY], ys[NY];
    int i, j, m, st, n = rc->ny;
    memcpy(k[0], c->dy, sizeof(double) * (size_t)n);
    for (i = 1; i < tb->s; i++) {
        for (m = 0; m < n; m++) {
            double s = 0.0;
            for (j = 0; j < i; j++)
                s += tb->a[i * tb->s + j] * k[j][m];
            ys[m] = c->y[m] + h * s;
        }
        st = rhs(rc, c->t + tb->c[i] * h, ys, k[i]);
        if (st < 0)
            return st;
    }
    for (m = 0; m < n; m++) {
        double s = 0.0;
        for (j = 0; j < tb->s; j++)
            s += tb->b[j] * k[j][m];
        ynew[m] = c->y[m] + h * s;
    }
    for (m = 0; tb->e && m < 6; m++) {
        double s = 0.0;
        for (j = 0; j < tb->s; j++)
            s += tb->e[j] * k[j][m];
        err[m] = h * s;
    }
    return SC_OK;
}

/* append a node (t, y, dy); SC_EFULL past the buffer, SC_ESTEP if the
 * state is not finite (a diverging or NaN-producing force) */
static int
push_node(sc_traj *tr, const cursor *c, int ny)
{
    sc_traj_node *nd;
    if (!sc_util_finite(c->y, ny) || !sc_util_finite(c->dy, ny))
        return SC_ESTEP;
    if (tr->n >= tr->cap)
        return SC_EFULL;
    nd = &tr->node[tr->n++];
    nd->t_s = c->t;
    memcpy(nd->x, c->y, sizeof nd->x);
    memcpy(nd->a, c->dy + 3, sizeof nd->a);
    if (ny > 6) {
        memcpy(nd->phi, c->y + 6, sizeof nd->phi);
        memcpy(nd->phidot, c->dy + 6, sizeof nd->phidot);
    } else {
        memset(nd->phi, 0, sizeof nd->phi);
        memset(nd->phidot, 0, sizeof nd->phidot);
    }
    return SC_OK;
}

/* finish an accepted step: y = ynew at t, derivative there, node */
static int
advance(rhs_ctx *rc, sc_traj *tr, cursor *c, double t, const double ynew[NY])
{
    int st;
    c->t = t;
    memcpy(c->y, ynew, sizeof(double) * (size_t)rc->ny);
    st = rhs(rc, t, c->y, c->dy);
    return st < 0 ? st : push_node(tr, c, rc->ny);
}

/* steps of a fixed-step grid from t0 toward t1 (the last may be short) */
static long
grid_steps(double t0, double t1, double h)
{
    double q = fabs(t1 - t0) / h;
    long n = (long)ceil(q - GRID_EPS);
    return t1 == t0 ? 0 : (n < 1 ? 1 : n);
}

static double
grid_time(double t0, double t1, double hs, long k, long n)
{
    return k == n ? t1 : t0 + (double)k * hs;
}

static int
run_rk4(const sc_prop_config *pc, rhs_ctx *rc, cursor *c, double t1, sc_traj *tr)
{
    double ynew[NY], t0 = c->t, hs = t1 > t0 ? pc->step_s : -pc->step_s;
    long k, n = grid_steps(t0, t1, pc->step_s);
    int st;
    for (k = 1; k <= n; k++) {
        double tk = grid_time(t0, t1, hs, k, n);
        st = erk_step(&tab_rk4, rc, c, tk - c->t, ynew, NULL);
        if (st < 0 || (st = advance(rc, tr, c, tk, ynew)) < 0)
            return st;
    }
    return SC_OK;
}

/* max-norm of the error against the tolerance (orbit.h, note 2) */
static double
err_norm(const sc_prop_config *pc, const double y[NY], const double yn[NY],
         const double err[6])
{
    double r = fmax(sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]),
                    sqrt(yn[0] * yn[0] + yn[1] * yn[1] + yn[2] * yn[2]));
    double v = fmax(sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5]),
                    sqrt(yn[3] * yn[3] + yn[4] * yn[4] + yn[5] * yn[5]));
    double sr = pc->abs_tol_m + pc->rel_tol * r;
    double sv = pc->abs_tol_m / SC_PROP_VEL_SCALE_S + pc->rel_tol * v;
    double m = 0.0;
    int i;
    for (i = 0; i < 3; i++) {
        m = fmax(m, fabs(err[i]) / sr);
        m = fmax(m, fabs(err[i + 3]) / sv);
    }
    return isfinite(err[0] + err[1] + err[2] + err[3] + err[4] + err[5]) ? m : HUGE_VAL;
}

/* first RKF step: the given one, or tol^(1/(q+1)) of the time scale r/v */
static double
rkf_first_step(const sc_prop_config *pc, const rk_table *tb, const cursor *c)
{
    double r = sqrt(c->y[0] * c->y[0] + c->y[1] * c->y[1] + c->y[2] * c->y[2]);
    double v = sqrt(c->y[3] * c->y[3] + c->y[4] * c->y[4] + c->y[5] * c->y[5]);
    double tol = pc->rel_tol + pc->abs_tol_m / fmax(r, 1.0), h;
    if (pc->step_s > 0.0)
        h = pc->step_s;
    else
        h = pow(tol, 1.0 / (tb->q + 1)) * r / fmax(v, 1e-3);
    return fmin(h, pc->max_step_s);
}

static double
step_factor(const rk_table *tb, double en)
{
    double fac;
    if (!(en < HUGE_VAL))
        return STEP_FAC_MIN;
    fac = en > 0.0 ? STEP_SAFETY * pow(en, -1.0 / (tb->q + 1)) : STEP_FAC_MAX;
    return fmin(STEP_FAC_MAX, fmax(STEP_FAC_MIN, fac));
}

static int
run_rkf(const sc_prop_config *pc, const rk_table *tb, rhs_ctx *rc, cursor *c,
        double t1, sc_traj *tr)
{
    double ynew[NY], err[6], sg = t1 > c->t ? 1.0 : -1.0;
    double h = rkf_first_step(pc, tb, c);
    double hmin = pc->min_step_s > 0.0 ? pc->min_step_s : MIN_STEP_FLOOR_S;
    int st;
    while (c->t != t1) {
        double rem = fabs(t1 - c->t), hh = fmin(h, rem), en;
        int last = hh == rem;
        st = erk_step(tb, rc, c, sg * hh, ynew, err);
        if (st < 0)
            return st;
        en = err_norm(pc, c->y, ynew, err);
        if (en <= 1.0) {
            st = advance(rc, tr, c, last ? t1 : c->t + sg * hh, ynew);
            if (st < 0)
                return st;
        } else {
            tr->n_reject++;
        }
        h = fmin(pc->max_step_s, hh * step_factor(tb, en));
        if (en > 1.0 && h < hmin)
            return SC_ESTEP;
    }
    return SC_OK;
}

/*
 * Adams coefficients in ordinate form for order k (Hairer, Norsett &
 * Wanner 1993, III.1): backward-difference coefficients gamma_j (explicit)
 * and gamma*_j (implicit) from their generating-function recursions
 *   gamma_j  = 1 - sum_{i<j} gamma_i  / (j + 1 - i)
 *   gamma*_j =   - sum_{i<j} gamma*_i / (j + 1 - i),
 * then beta_i = (-1)^i sum_{j=i}^{k-1} C(j, i) gamma_j, so that
 *   AB: y_{n+1} = y_n + h sum_i beta_i  f_{n-i}
 *   AM: y_{n+1} = y_n + h sum_i beta*_i f_{n+1-i}.
 */
static void
abm_coeffs(int k, double beta[SC_ABM_ORDER_MAX], double betas[SC_ABM_ORDER_MAX])
{
    double g[SC_ABM_ORDER_MAX], gs[SC_ABM_ORDER_MAX];
    double cb[SC_ABM_ORDER_MAX][SC_ABM_ORDER_MAX];
    int i, j;
    for (j = 0; j < k; j++) {
        g[j] = 1.0;
        gs[j] = j == 0 ? 1.0 : 0.0;
        for (i = 0; i < j; i++) {
            g[j] -= g[i] / (double)(j + 1 - i);
            gs[j] -= gs[i] / (double)(j + 1 - i);
        }
        for (i = 0; i <= j; i++)
            cb[j][i] = (i == 0 || i == j) ? 1.0 : cb[j - 1][i - 1] + cb[j - 1][i];
    }
    for (i = 0; i < k; i++) {
        double sb = 0.0, ss = 0.0;
        for (j = i; j < k; j++) {
            sb += cb[j][i] * g[j];
            ss += cb[j][i] * gs[j];
        }
        beta[i] = (i % 2 ? -1.0 : 1.0) * sb;
        betas[i] = (i % 2 ? -1.0 : 1.0) * ss;
    }
}

/* an ABM starting (or final short) step: RKF78's 8th-order formula in
 * ABM_START_SUBSTEPS substeps; only the end point becomes a node */
static int
start_step(rhs_ctx *rc, cursor *c, double t_next, sc_traj *tr)
{
    double ynew[NY], err[6], t0 = c->t, h = (t_next - t0) / ABM_START_SUBSTEPS;
    int i, st;
    for (i = 1; i <= ABM_START_SUBSTEPS; i++) {
        st = erk_step(&tab_rkf78, rc, c, h, ynew, err);
        if (st < 0)
            return st;
        c->t = i == ABM_START_SUBSTEPS ? t_next : t0 + i * h;
        memcpy(c->y, ynew, sizeof(double) * (size_t)rc->ny);
        st = rhs(rc, c->t, c->y, c->dy);
        if (st < 0)
            return st;
    }
    return push_node(tr, c, rc->ny);
}

/* Adams history, newest first: fh[0] = f_n, fh[1] = f_{n-1}, ... */
typedef struct {
    int k, nh;
    double beta[SC_ABM_ORDER_MAX], betas[SC_ABM_ORDER_MAX];
    double fh[SC_ABM_ORDER_MAX][NY];
} abm_state;

static void
abm_push(abm_state *ab, const double f[NY], int ny)
{
    int i;
    for (i = (ab->nh < ab->k ? ab->nh : ab->k - 1); i > 0; i--)
        memcpy(ab->fh[i], ab->fh[i - 1], sizeof(double) * (size_t)ny);
    memcpy(ab->fh[0], f, sizeof(double) * (size_t)ny);
    if (ab->nh < ab->k)
        ab->nh++;
}

/* one PECE step of size h to t_next (Hairer, Norsett & Wanner III.1) */
static int
pece_step(abm_state *ab, rhs_ctx *rc, cursor *c, double h, double t_next)
{
    double yp[NY], fp[NY], yc[NY];
    int i, m, st, n = rc->ny;
    for (m = 0; m < n; m++) {
        double s = 0.0;
        for (i = 0; i < ab->k; i++)
            s += ab->beta[i] * ab->fh[i][m];
        yp[m] = c->y[m] + h * s;
    }
    st = rhs(rc, t_next, yp, fp);
    if (st < 0)
        return st;
    for (m = 0; m < n; m++) {
        double s = ab->betas[0] * fp[m];
        for (i = 1; i < ab->k; i++)
            s += ab->betas[i] * ab->fh[i - 1][m];
        yc[m] = c->y[m] + h * s;
    }
    c->t = t_next;
    memcpy(c->y, yc, sizeof(double) * (size_t)n);
    return rhs(rc, t_next, c->y, c->dy);
}

static int
run_abm(const sc_prop_config *pc, rhs_ctx *rc, cursor *c, double t1, sc_traj *tr)
{
    abm_state ab;
    double t0 = c->t, hs = t1 > t0 ? pc->step_s : -pc->step_s;
    long k, n = grid_steps(t0, t1, pc->step_s);
    int st;
    ab.k = pc->abm_order;
    ab.nh = 0;
    abm_coeffs(ab.k, ab.beta, ab.betas);
    abm_push(&ab, c->dy, rc->ny);
    for (k = 1; k <= n; k++) {
        double tk = grid_time(t0, t1, hs, k, n);
        double h = tk - c->t;
        if (ab.nh < ab.k || fabs(h - hs) > GRID_EPS * pc->step_s) {
            st = start_step(rc, c, tk, tr);
        } else {
            st = pece_step(&ab, rc, c, h, tk);
            if (st >= 0)
                st = push_node(tr, c, rc->ny);
        }
        if (st < 0)
            return st;
        abm_push(&ab, c->dy, rc->ny);
    }
    return SC_OK;
}

static int
run_method(const sc_prop_config *pc, rhs_ctx *rc, cursor *c, double t1, sc_traj *tr)
{
    switch (pc->method) {
    case SC_PROP_RK4: return run_rk4(pc, rc, c, t1, tr);
    case SC_PROP_RKF78: return run_rkf(pc, &tab_rkf78, rc, c, t1, tr);
    case SC_PROP_RKF45: return run_rkf(pc, &tab_rkf45, rc, c, t1, tr);
    case SC_PROP_ABM: return run_abm(pc, rc, c, t1, tr);
    default: return SC_EINVAL;
    }
}

void
sc_prop_defaults(sc_prop_config *pc)
{
    if (!pc)
        return;
    memset(pc, 0, sizeof *pc);
    pc->method = SC_PROP_RKF78;
    pc->step_s = 10.0;
    pc->max_step_s = 60.0;
    pc->min_step_s = 1e-6;
    pc->rel_tol = 1e-12;
    pc->abs_tol_m = 1e-6;
    pc->abm_order = 8;
    pc->with_stm = 1;
    pc->gm_m3_s2 = SC_WGS84_GM_M3_S2;
}

int
sc_traj_init(sc_traj *tr, sc_traj_node *buf, int cap)
{
    if (!tr || !buf || cap < 1)
        return SC_EINVAL;
    memset(tr, 0, sizeof *tr);
    tr->node = buf;
    tr->cap = cap;
    return SC_OK;
}

static int
config_ok(const sc_prop_config *pc)
{
    switch (pc->method) {
    case SC_PROP_TWO_BODY:
        return pc->gm_m3_s2 > 0.0 && isfinite(pc->gm_m3_s2);
    case SC_PROP_RK4:
        return pc->step_s > 0.0 && isfinite(pc->step_s);
    case SC_PROP_ABM:
        return pc->step_s > 0.0 && isfinite(pc->step_s)
               && pc->abm_order >= SC_ABM_ORDER_MIN && pc->abm_order <= SC_ABM_ORDER_MAX;
    case SC_PROP_RKF78:
    case SC_PROP_RKF45:
        return pc->max_step_s > 0.0 && isfinite(pc->max_step_s)
               && pc->rel_tol >= 0.0 && pc->abs_tol_m >= 0.0
               && pc->rel_tol + pc->abs_tol_m > 0.0
               && isfinite(pc->rel_tol + pc->abs_tol_m)
               && isfinite(pc->step_s) && pc->step_s >= 0.0
               && isfinite(pc->min_step_s) && pc->min_step_s <= pc->max_step_s;
    default:
        return 0;
    }
}

/* TWO_BODY: one node, x0 with its two-body acceleration and gradient */
static int
two_body_node(const sc_prop_config *pc, const double x0[6], double t0, sc_traj *tr)
{
    cursor c;
    double r2 = x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2], r, r3;
    double (*phi)[6] = (double (*)[6])(c.y + 6), (*dphi)[6] = (double (*)[6])(c.dy + 6);
    int i, j;
    if (!(r2 > 0.0))
        return SC_EINVAL;
    r = sqrt(r2);
    r3 = r2 * r;
    c.t = t0;
    memset(c.y, 0, sizeof c.y);
    memset(c.dy, 0, sizeof c.dy);
    memcpy(c.y, x0, sizeof(double) * 6);
    for (i = 0; i < 3; i++) {
        c.dy[i] = x0[i + 3];
        c.dy[i + 3] = -pc->gm_m3_s2 * x0[i] / r3;
    }
    for (i = 0; i < 6; i++)
        phi[i][i] = 1.0;
    for (i = 0; i < 3; i++) {
        dphi[i][i + 3] = 1.0;
        for (j = 0; j < 3; j++)
            dphi[i + 3][j] = pc->gm_m3_s2 * (3.0 * x0[i] * x0[j] / (r3 * r2)
                                             - (i == j ? 1.0 / r3 : 0.0));
    }
    return push_node(tr, &c, NY);
}

static void
reverse_nodes(sc_traj *tr)
{
    int i, j;
    for (i = 0, j = tr->n - 1; i < j; i++, j--) {
        sc_traj_node tmp = tr->node[i];
        tr->node[i] = tr->node[j];
        tr->node[j] = tmp;
    }
}

/* numerical: the node at t0, backward to t_begin, reverse, forward */
static int
propagate_num(const sc_prop_config *pc, rhs_ctx *rc, const double x0[6], double t0,
              double tb, double te, sc_traj *tr)
{
    cursor c, c0;
    int i, st;
    c.t = t0;
    memset(c.y, 0, sizeof c.y);
    memcpy(c.y, x0, sizeof(double) * 6);
    for (i = 0; rc->ny > 6 && i < 6; i++)
        c.y[6 + 7 * i] = 1.0;
    st = rhs(rc, t0, c.y, c.dy);
    if (st < 0 || (st = push_node(tr, &c, rc->ny)) < 0)
        return st;
    c0 = c;
    if (tb < t0 && (st = run_method(pc, rc, &c, tb, tr)) < 0)
        return st;
    reverse_nodes(tr);
    if (te > t0 && (st = run_method(pc, rc, &c0, te, tr)) < 0)
        return st;
    return SC_OK;
}

int
sc_propagate(const sc_prop_config *pc, sc_accel_fn f, void *ctx,
             const double x0[6], double t0_s, double t_begin_s,
             double t_end_s, sc_traj *tr)
{
    rhs_ctx rc;
    int st;
    if (!pc || !x0 || !tr || !tr->node || tr->cap < 1 || !config_ok(pc)
        || !sc_util_finite(x0, 6) || !isfinite(t0_s) || !isfinite(t_begin_s)
        || !isfinite(t_end_s) || !(t_begin_s <= t0_s && t0_s <= t_end_s)
        || (pc->method != SC_PROP_TWO_BODY && !f))
        return SC_EINVAL;
    tr->n = 0;
    tr->n_rhs = 0;
    tr->n_reject = 0;
    tr->method = pc->method;
    tr->gm_m3_s2 = pc->gm_m3_s2;
    tr->t_begin_s = t_begin_s;
    tr->t_end_s = t_end_s;
    if (pc->method == SC_PROP_TWO_BODY) {
        tr->with_stm = 1;
        st = two_body_node(pc, x0, t0_s, tr);
        if (st < 0)
            tr->n = 0;
        return st;
    }
    rc.f = f;
    rc.ctx = ctx;
    rc.ny = pc->with_stm ? NY : 6;
    rc.n_rhs = 0;
    rc.warn = SC_OK;
    tr->with_stm = pc->with_stm ? 1 : 0;
    st = propagate_num(pc, &rc, x0, t0_s, t_begin_s, t_end_s, tr);
    tr->n_rhs = rc.n_rhs;
    if (st < 0) {
        tr->n = 0;
        return st;
    }
    return rc.warn;
}

/* ---- dense output ------------------------------------------------------- */

/*
 * Quintic Hermite weights on [t0, t0 + h] at s = (t - t0)/h for
 * (p0, d0, dd0, p1, d1, dd1): value weights w[] and derivative weights
 * wd[] (time derivative, 1/s), h factors included.
 */
static inline void
hermite5_values(double s, double h, double w[6])
{
    double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    w[1] = h * (s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5);
    w[2] = h * h * 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5);
    w[3] = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
    w[0] = 1.0 - w[3];
    w[4] = h * (-4.0 * s3 + 7.0 * s4 - 3.0 * s5);
    w[5] = h * h * 0.5 * (s3 - 2.0 * s4 + s5);
}

static inline void
hermite5_weights(double s, double h, double w[6], double wd[6])
{
    double s2 = s * s, s3 = s2 * s, s4 = s3 * s;
    hermite5_values(s, h, w);
    wd[0] = (-30.0 * s2 + 60.0 * s3 - 30.0 * s4) / h;
    wd[1] = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
    wd[2] = h * 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4);
    wd[3] = -wd[0];
    wd[4] = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
    wd[5] = h * 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4);
}

static inline void
hermite5_apply(const double w[6], const double wd[6], const double q0[3],
               const double q1[3], double *val, double *der)
{
    /* q = (p, d, dd) at each end; w0 = 1 - w3 and wd0 = -wd3, so p enters
     * through p1 - p0 only: the velocity then does not suffer the
     * cancellation of two 7000 km positions (3e-10 m/s at 10 s nodes) */
    double dp = q1[0] - q0[0];
    *val = q0[0] + w[3] * dp + w[1] * q0[1] + w[2] * q0[2] + w[4] * q1[1] + w[5] * q1[2];
    *der = wd[3] * dp + wd[1] * q0[1] + wd[2] * q0[2] + wd[4] * q1[1] + wd[5] * q1[2];
}

/* the node bracket: node[i].t <= t <= node[i+1].t (n >= 2) */
static int
find_bracket(const sc_traj *tr, double t)
{
    int lo = 0, hi = tr->n - 1;
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (tr->node[mid].t_s <= t)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

static void
interp_nodes(const sc_traj_node *n0, const sc_traj_node *n1, double t, int stm,
             double x[6], double phi[6][6])
{
    double w[6], wd[6], h = n1->t_s - n0->t_s, q0[3], q1[3];
    int i, j;
    hermite5_weights((t - n0->t_s) / h, h, w, wd);
    for (i = 0; i < 3; i++) {
        q0[0] = n0->x[i], q0[1] = n0->x[i + 3], q0[2] = n0->a[i];
        q1[0] = n1->x[i], q1[1] = n1->x[i + 3], q1[2] = n1->a[i];
        hermite5_apply(w, wd, q0, q1, &x[i], &x[i + 3]);
    }
    for (i = 0; stm && i < 3; i++) {
        for (j = 0; j < 6; j++) {
            /* d(Phi_r)/dt = Phi_v, d(Phi_v)/dt = phidot_v */
            q0[0] = n0->phi[i][j], q0[1] = n0->phi[i + 3][j], q0[2] = n0->phidot[i + 3][j];
            q1[0] = n1->phi[i][j], q1[1] = n1->phi[i + 3][j], q1[2] = n1->phidot[i + 3][j];
            hermite5_apply(w, wd, q0, q1, &phi[i][j], &phi[i + 3][j]);
        }
    }
}

/* find_bracket's answer, without the search when the hint already is it:
 * node[i].t <= t and t < node[i + 1].t, or i the last interval */
static int
bracket_from(const sc_traj *tr, double t, int hint)
{
    if (hint >= 0 && hint < tr->n - 1 && tr->node[hint].t_s <= t
        && (t < tr->node[hint + 1].t_s || hint == tr->n - 2))
        return hint;
    return find_bracket(tr, t);
}

/* interp_nodes for the state (x not NULL) or rows 0..2 of Phi (phi_r not
 * NULL) only: the same weights and sums, hermite5_apply's value */
static void
interp_pos_rows(const sc_traj_node *n0, const sc_traj_node *n1, double t, double x[6],
                double phi_r[3][6])
{
    double w[6], wd[6], h = n1->t_s - n0->t_s, q0[3], q1[3];
    int i, j;
    if (x) {
        hermite5_weights((t - n0->t_s) / h, h, w, wd);
        for (i = 0; i < 3; i++) {
            q0[0] = n0->x[i], q0[1] = n0->x[i + 3], q0[2] = n0->a[i];
            q1[0] = n1->x[i], q1[1] = n1->x[i + 3], q1[2] = n1->a[i];
            hermite5_apply(w, wd, q0, q1, &x[i], &x[i + 3]);
        }
    } else {
        hermite5_values((t - n0->t_s) / h, h, w);
    }
    for (i = 0; phi_r && i < 3; i++)
        for (j = 0; j < 6; j++)
            phi_r[i][j] = n0->phi[i][j]
                          + w[3] * (n1->phi[i][j] - n0->phi[i][j]) + w[1] * n0->phi[i + 3][j]
                          + w[2] * n0->phidot[i + 3][j] + w[4] * n1->phi[i + 3][j]
                          + w[5] * n1->phidot[i + 3][j];
}

int
sc_traj_eval_hint(const sc_traj *tr, double t_s, double x[6], double phi_r[3][6], int *hint)
{
    int i;
    if (!tr || !(x || phi_r) || !hint || !tr->node || tr->n < 1 || !isfinite(t_s)
        || (phi_r && !tr->with_stm))
        return SC_EINVAL;
    if (t_s < tr->t_begin_s || t_s > tr->t_end_s)
        return SC_EDOMAIN;
    if (tr->method == SC_PROP_TWO_BODY || tr->n == 1) {
        double po[6][6], xo[6];
        int st = sc_traj_eval(tr, t_s, xo, phi_r ? po : NULL);
        if (st >= 0 && phi_r)
            memcpy(phi_r, po, 3 * sizeof po[0]);
        if (st >= 0 && x)
            memcpy(x, xo, sizeof xo);
        return st;
    }
    *hint = i = bracket_from(tr, t_s, *hint);
    interp_pos_rows(&tr->node[i], &tr->node[i + 1], t_s, x, phi_r);
    return SC_OK;
}

int
sc_traj_eval(const sc_traj *tr, double t_s, double x[6], double phi[6][6])
{
    double xo[6], po[6][6];
    int i;
    if (!tr || !x || !tr->node || tr->n < 1 || !isfinite(t_s) || (phi && !tr->with_stm))
        return SC_EINVAL;
    if (t_s < tr->t_begin_s || t_s > tr->t_end_s)
        return SC_EDOMAIN;
    if (tr->method == SC_PROP_TWO_BODY)
        return sc_kepler_propagate(tr->gm_m3_s2, tr->node[0].x, t_s - tr->node[0].t_s,
                                   x, phi);
    if (tr->n == 1) {
        memcpy(xo, tr->node[0].x, sizeof xo);
        memcpy(po, tr->node[0].phi, sizeof po);
    } else {
        i = find_bracket(tr, t_s);
        interp_nodes(&tr->node[i], &tr->node[i + 1], t_s, phi != NULL, xo, po);
    }
    memcpy(x, xo, sizeof xo);
    if (phi)
        memcpy(phi, po, sizeof po);
    return SC_OK;
}
