/*
 * obsmodel.c - two-way radar observation model: light time in the instant
 * inertial frame with the station moving during the flight, angles in the
 * station frame at reception, rates and partials.  See selfcal/obsmodel.h.
 *
 * Naming: the down leg runs from the satellite at t_b to the receiver at
 * t_r (tau_down = t_r - t_b, vector X(t_b) - S(t_r)); the up leg from the
 * transmitter at t_t to the satellite (tau_up = t_b - t_t, vector
 * X(t_b) - S(t_t)).  One antenna transmits and receives.
 */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/obsmodel.h"
#include "selfcal/status.h"
#include "trajeval.h"

void
sc_obs_defaults(sc_obs_config *oc)
{
    oc->light_time = 1;
    oc->tag_ref = SC_TAG_RECEIVE;
    oc->c_m_s = SC_C_M_S;
    oc->tol_s = 1e-12;
    oc->max_iter = 10;
}

/*
 * The station's inertial motion around the tag t_ref (sc_obs_station):
 * position, velocity and acceleration from one exact frame evaluation,
 * A = (Mdot' M) V (the Earth's angular velocity as a cross-product
 * matrix).  Over the flight (|t - t_ref| < 30 ms for any LEO range) the
 * second-order Taylor expansion is exact to (1/6) w^3 R dt^3 < 1e-11 m,
 * so the light-time iterations need no further frame evaluation.
 */
typedef sc_obs_station sta_kin;

/* everything one evaluation needs, passed around as one pointer */
typedef struct {
    const sc_obs_config *oc;
    const sc_station *st;
    const sc_iframe *fr;
    const sc_traj *tr;
    const sta_kin *kin;
    int hint;                 /* the trajectory's last bracket */
} obs_ctx;

int
sc_obs_station_at(const sc_iframe *fr, const sc_station *sta, double t_ref, sc_obs_station *k)
{
    const double *x;
    double om[3][3];
    int i, j, st;
    if (!fr || !sta || !k)
        return SC_EINVAL;
    if ((st = sc_iframe_to_itrs(fr, t_ref, k->m, k->mdot)) < 0)
        return st;
    x = sta->r_ecef_m;
    k->t_s = t_ref;
    for (i = 0; i < 3; i++) {
        k->s[i] = k->m[0][i] * x[0] + k->m[1][i] * x[1] + k->m[2][i] * x[2];
        k->v[i] = k->mdot[0][i] * x[0] + k->mdot[1][i] * x[1] + k->mdot[2][i] * x[2];
    }
    /* V = Mdot' X = (Mdot' M) S: Mdot' M is the angular velocity's matrix */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            om[i][j] = k->mdot[0][i] * k->m[0][j] + k->mdot[1][i] * k->m[1][j] +
                       k->mdot[2][i] * k->m[2][j];
    for (i = 0; i < 3; i++)
        k->a[i] = om[i][0] * k->v[0] + om[i][1] * k->v[1] + om[i][2] * k->v[2];
    return SC_OK;
}

static void
kin_station(const sta_kin *k, double t, double pos[3], double vel[3])
{
    double dt = t - k->t_s;
    int i;
    for (i = 0; i < 3; i++) {
        pos[i] = k->s[i] + dt * (k->v[i] + 0.5 * dt * k->a[i]);
        vel[i] = k->v[i] + dt * k->a[i];
    }
}

/* the solved geometry */
typedef struct {
    double t_r, t_b, t_t;        /* s from T0 */
    double tau_down, tau_up;     /* s */
    double xb[6];                /* satellite at t_b (inertial) */
    double sr[3], vsr[3];        /* station at t_r */
    double s_t[3], vst[3];       /* station at t_t */
    double ud[3], uu[3];         /* unit vectors station -> satellite, down
                                    (S(t_r) -> X_b) and up (S(t_t) -> X_b):
                                    set by derivatives() for the rates and
                                    partials */
    int iter;
} lt_geom;

enum { END_SAT = 0, END_STATION = 1 };

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double
dist3(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(dot3(d, d));
}

static void
unit_diff(const double a[3], const double b[3], double u[3])
{
    double d = dist3(a, b);
    int i;
    for (i = 0; i < 3; i++)
        u[i] = (a[i] - b[i]) / d;
}

/* position and velocity of one end of a leg at t (inertial) */
static int
end_state(obs_ctx *c, int which, double t, double pos[3], double vel[3])
{
    double x[6];
    int st;
    if (which == END_STATION) {
        kin_station(c->kin, t, pos, vel);
        return SC_OK;
    }
    st = sc_traj_eval_hint(c->tr, t, x, NULL, &c->hint);
    if (st < 0)
        return st;
    memcpy(pos, x, 3 * sizeof(double));
    memcpy(vel, x + 3, 3 * sizeof(double));
    return SC_OK;
}

/*
 * Solve tau = |Y(t_fix + sgn tau) - P| / c for the moving end Y by fixed-
 * point iteration from tau.  Returns Y and its velocity at the last
 * iterate (t_fix + sgn tau_previous, within tol of the solution).
 */
static int
leg_solve(obs_ctx *c, int which, double t_fix, double sgn,
          const double p[3], double *tau, double y[3], double vy[3], int *iter)
{
    double t = *tau;
    int k;
    for (k = 0; k < c->oc->max_iter; k++) {
        double tn;
        int st = end_state(c, which, t_fix + sgn * t, y, vy);
        if (st < 0)
            return st;
        (*iter)++;
        tn = dist3(y, p) / c->oc->c_m_s;
        if (fabs(tn - t) <= c->oc->tol_s) {
            *tau = tn;
            return SC_OK;
        }
        t = tn;
    }
    return SC_ENOCONV;
}

/*
 * First guess for a leg whose moving end is the satellite: start at the
 * tag itself (tau = 0), or at the nearest end of the trajectory when the
 * tag lies just outside it, so that a bounce time still inside the span is
 * found rather than refused.
 */
static double
sat_first_tau(obs_ctx *c, double t_fix, double sgn, const double p[3])
{
    const sc_traj *tr = c->tr;
    double t = t_fix, x[6], u[3], rho;
    if (t < tr->t_begin_s)
        t = tr->t_begin_s;
    if (t > tr->t_end_s)
        t = tr->t_end_s;
    if (t != t_fix || sc_traj_eval_hint(tr, t, x, NULL, &c->hint) < 0)
        return sgn * (t - t_fix) > 0.0 ? sgn * (t - t_fix) : 0.0;
    /* first order in the satellite's motion: c tau = |X(t_fix) + sgn V tau
     * - P|, so tau = rho / (c - sgn u.V); off by a tau^2 / c (< 1e-12 s) */
    rho = dist3(x, p);
    unit_diff(x, p, u);
    return rho / (c->oc->c_m_s - sgn * dot3(u, x + 3));
}

/* tag at reception: down leg (satellite moves), then up leg (station) */
static int
solve_receive(obs_ctx *c, double tag, lt_geom *g)
{
    int st;
    g->t_r = tag;
    if ((st = end_state(c, END_STATION, g->t_r, g->sr, g->vsr)) < 0)
        return st;
    g->tau_down = sat_first_tau(c, tag, -1.0, g->sr);
    st = leg_solve(c, END_SAT, g->t_r, -1.0, g->sr, &g->tau_down, g->xb, g->xb + 3, &g->iter);
    if (st < 0)
        return st;
    g->t_b = g->t_r - g->tau_down;
    g->tau_up = g->tau_down;
    st = leg_solve(c, END_STATION, g->t_b, -1.0, g->xb, &g->tau_up, g->s_t, g->vst, &g->iter);
    g->t_t = g->t_b - g->tau_up;
    return st;
}

/* tag at transmission: up leg (satellite moves), then down leg (station) */
static int
solve_transmit(obs_ctx *c, double tag, lt_geom *g)
{
    int st;
    g->t_t = tag;
    if ((st = end_state(c, END_STATION, g->t_t, g->s_t, g->vst)) < 0)
        return st;
    g->tau_up = sat_first_tau(c, tag, 1.0, g->s_t);
    st = leg_solve(c, END_SAT, g->t_t, 1.0, g->s_t, &g->tau_up, g->xb, g->xb + 3, &g->iter);
    if (st < 0)
        return st;
    g->t_b = g->t_t + g->tau_up;
    g->tau_down = g->tau_up;
    st = leg_solve(c, END_STATION, g->t_b, 1.0, g->xb, &g->tau_down, g->sr, g->vsr, &g->iter);
    g->t_r = g->t_b + g->tau_down;
    return st;
}

/* tag at the bounce: both legs have the station as the moving end */
static int
solve_bounce(obs_ctx *c, double tag, lt_geom *g)
{
    double tau0;
    int st;
    g->t_b = tag;
    if ((st = end_state(c, END_SAT, g->t_b, g->xb, g->xb + 3)) < 0)
        return st;
    /* first guess for both legs: the geometric distance at the bounce */
    if ((st = end_state(c, END_STATION, g->t_b, g->sr, g->vsr)) < 0)
        return st;
    tau0 = dist3(g->xb, g->sr) / c->oc->c_m_s;
    g->tau_down = g->tau_up = tau0;
    st = leg_solve(c, END_STATION, g->t_b, 1.0, g->xb, &g->tau_down, g->sr, g->vsr, &g->iter);
    if (st < 0)
        return st;
    st = leg_solve(c, END_STATION, g->t_b, -1.0, g->xb, &g->tau_up, g->s_t, g->vst, &g->iter);
    g->t_r = g->t_b + g->tau_down;
    g->t_t = g->t_b - g->tau_up;
    return st;
}

/* instantaneous geometry: all three instants at the tag */
static int
solve_instant(obs_ctx *c, double tag, lt_geom *g)
{
    int st;
    g->t_r = g->t_b = g->t_t = tag;
    g->tau_down = g->tau_up = 0.0;
    if ((st = end_state(c, END_SAT, tag, g->xb, g->xb + 3)) < 0)
        return st;
    if ((st = end_state(c, END_STATION, tag, g->sr, g->vsr)) < 0)
        return st;
    memcpy(g->s_t, g->sr, sizeof g->sr);
    memcpy(g->vst, g->vsr, sizeof g->vsr);
    return SC_OK;
}

static int
solve_geometry(obs_ctx *c, double tag, lt_geom *g)
{
    memset(g, 0, sizeof *g);
    if (!c->oc->light_time)
        return solve_instant(c, tag, g);
    switch (c->oc->tag_ref) {
    case SC_TAG_RECEIVE:
        return solve_receive(c, tag, g);
    case SC_TAG_TRANSMIT:
        return solve_transmit(c, tag, g);
    case SC_TAG_BOUNCE:
        return solve_bounce(c, tag, g);
    }
    return SC_EINVAL;
}

/* ECEF (ITRS) vector -> station frame (north, up, east): R_lp' v */
static void
to_nue(const sc_station *st, const double v[3], double n[3])
{
    int j;
    for (j = 0; j < 3; j++)
        n[j] = st->r_lp[0][j] * v[0] + st->r_lp[1][j] * v[1] + st->r_lp[2][j] * v[2];
}

static void
mat_vec(double a[3][3], const double x[3], double y[3])
{
    int i;
    for (i = 0; i < 3; i++)
        y[i] = a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2];
}

/*
 * d(t_r, t_b, t_t)/d(tag).  Differentiating c tau_down = |X(t_b) - S(t_r)|
 * and c tau_up = |X(t_b) - S(t_t)| gives
 *   dt_r (c + u_d.V_Sr) = dt_b (c + u_d.V_X)
 *   dt_t (c - u_u.V_St) = dt_b (c - u_u.V_X)
 * with the tag's own derivative 1.  Returned as dt_b and the offsets
 * k_r - 1, k_t - 1 of the ratios dt_r/dt_b, dt_t/dt_b, kept apart from 1
 * so that the range rate c dt_b (k_r - k_t) / 2 does not cancel.
 */
static void
time_factors(const obs_ctx *c, const lt_geom *g, double *dtb, double *kr1, double *kt1)
{
    double cc = c->oc->c_m_s, vrel_d[3], vrel_u[3];
    int i;
    for (i = 0; i < 3; i++) {
        vrel_d[i] = g->xb[3 + i] - g->vsr[i];
        vrel_u[i] = g->xb[3 + i] - g->vst[i];
    }
    *kr1 = dot3(g->ud, vrel_d) / (cc + dot3(g->ud, g->vsr));
    *kt1 = -dot3(g->uu, vrel_u) / (cc - dot3(g->uu, g->vst));
    if (c->oc->tag_ref == SC_TAG_RECEIVE)
        *dtb = 1.0 / (1.0 + *kr1);
    else if (c->oc->tag_ref == SC_TAG_TRANSMIT)
        *dtb = 1.0 / (1.0 + *kt1);
    else
        *dtb = 1.0;
}

/*
 * Rates d(R, A, E)/d(tag).  The line of sight in the station frame is
 * n = R_lp' M(t_r) (X(t_b) - S(t_r)), so
 *   dn = R_lp' [Mdot (X_b - S_r) dt_r + M (V_X dt_b - V_Sr dt_r)].
 * Without light time all derivatives of the instants are 1 and dR is the
 * projection of the relative velocity on the line of sight.
 */
static void
obs_rates(const obs_ctx *c, const lt_geom *g, double m[3][3],
          double mdot[3][3], double dae[3][3], double rate[3])
{
    double dtb = 1.0, kr1 = 0.0, kt1 = 0.0, dtr, d[3], w[3], a[3], b[3], dn[3];
    int i;
    if (c->oc->light_time)
        time_factors(c, g, &dtb, &kr1, &kt1);
    dtr = dtb * (1.0 + kr1);
    for (i = 0; i < 3; i++) {
        d[i] = g->xb[i] - g->sr[i];
        w[i] = g->xb[3 + i] * dtb - g->vsr[i] * dtr;
    }
    if (c->oc->light_time) {
        rate[0] = 0.5 * c->oc->c_m_s * dtb * (kr1 - kt1);
    } else {
        rate[0] = dot3(g->ud, w);
    }
    mat_vec(mdot, d, a);
    mat_vec(m, w, b);
    for (i = 0; i < 3; i++)
        a[i] = a[i] * dtr + b[i];
    to_nue(c->st, a, dn);
    rate[1] = dot3(dae[1], dn);
    rate[2] = dot3(dae[2], dn);
}

/*
 * Partials with respect to the state at t_b, the instants held fixed
 * (light-time partials dropped): range (u_down + u_up) / 2, angles
 * d(A, E)/dn R_lp' M(t_r); nothing depends on the velocity at t_b.
 */
static void
bounce_partials(const obs_ctx *c, const lt_geom *g, double m[3][3],
                double dae[3][3], double h[3][6])
{
    double e[3], gk[3];
    int i, k;
    memset(h, 0, 18 * sizeof(double));
    for (k = 0; k < 3; k++) {
        h[0][k] = c->oc->light_time ? 0.5 * (g->ud[k] + g->uu[k]) : g->ud[k];
        for (i = 0; i < 3; i++)
            e[i] = m[i][k];          /* column k of M: image of inertial axis k */
        to_nue(c->st, e, gk);
        h[1][k] = dot3(dae[1], gk);
        h[2][k] = dot3(dae[2], gk);
    }
}

/*
 * Exact position partials with the tag at reception (the design asks for the
 * exact Jacobian: on one arc the normal matrix has rcond ~1e-8, and a
 * relative Jacobian error of 2.7e-5 from dropping the light-time terms is
 * amplified enough to stall Gauss-Newton near the solution).  A change dX
 * of the state at the nominal bounce moves the bounce itself:
 *   c dtau_d = u_d.(dX - V_b dtau_d)      ->  dtau_d = k_d.dX,
 *                                            k_d = u_d / (c + u_d.V_b)
 *   dX_b = (I - V_b k_d') dX = P dX        (the satellite at the new t_b)
 *   c dtau_u = u_u.dX_b + (u_u.V_St)(dtau_d + dtau_u)
 *   dR = (c/2)(dtau_d + dtau_u);  d(A,E) = dae R_lp' M dX_b  (S(t_r) fixed).
 * In the limit c -> inf this is the dropped form ((u_d + u_u)/2, the angle
 * rows unchanged).  Returns the 3x3 partials w.r.t. the position at t_b.
 */
static void
receive_partials(const obs_ctx *c, const lt_geom *g, double hb[3][6], double hx[3][3])
{
    const double *ud = g->ud, *uu = g->uu;
    double kd[3], pm[3][3], cc = c->oc->c_m_s, uvst, up[3];
    int i, k;
    for (i = 0; i < 3; i++)
        kd[i] = ud[i] / (cc + dot3(ud, g->xb + 3));
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            pm[i][k] = (i == k ? 1.0 : 0.0) - g->xb[3 + i] * kd[k];
    uvst = dot3(uu, g->vst);
    for (k = 0; k < 3; k++) {
        up[k] = uu[0] * pm[0][k] + uu[1] * pm[1][k] + uu[2] * pm[2][k];
        hx[0][k] = 0.5 * cc * (kd[k] + (up[k] + uvst * kd[k]) / (cc - uvst));
        for (i = 1; i < 3; i++)
            hx[i][k] = hb[i][0] * pm[0][k] + hb[i][1] * pm[1][k] + hb[i][2] * pm[2][k];
    }
}

/* dh_dx0 = dh_dxb Phi(t_b, T0) */
static void
chain_phi(double hb[3][6], double phi[6][6], double h0[3][6])
{
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 6; j++) {
            h0[i][j] = 0.0;
            for (k = 0; k < 6; k++)
                h0[i][j] += hb[i][k] * phi[k][j];
        }
}

/* sc_nue_to_rae's azimuth and elevation (the same expressions), without
 * the range the light time gives otherwise; its SC_EINVAL cases */
static int
nue_to_ae(const double x[3], double *az_rad, double *el_rad)
{
    double rho;
    if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]))
        return SC_EINVAL;
    rho = hypot(x[0], x[2]);
    if (rho == 0.0 && x[1] == 0.0)
        return SC_EINVAL;   /* zero range */
    *az_rad = rho > 0.0 ? sc_wrap_2pi(atan2(x[2], x[0])) : 0.0;
    *el_rad = atan2(x[1], rho);
    return SC_OK;
}

static int
check_config(const sc_obs_config *oc, const sc_station *st, const sc_iframe *fr,
             const sc_traj *tr, int want)
{
    if (!oc || !st || !fr || !tr || !tr->node || tr->n < 1)
        return SC_EINVAL;
    if (!(oc->c_m_s > 0.0) || !(oc->tol_s > 0.0) || oc->max_iter < 1)
        return SC_EINVAL;
    if (oc->tag_ref != SC_TAG_RECEIVE && oc->tag_ref != SC_TAG_TRANSMIT
        && oc->tag_ref != SC_TAG_BOUNCE)
        return SC_EINVAL;
    if (want != SC_OBS_WANT_VALUES && want != SC_OBS_WANT_PARTIALS && want != SC_OBS_WANT_RATES
        && want != SC_OBS_WANT_STATE)
        return SC_EINVAL;
    if ((want == SC_OBS_WANT_PARTIALS || want == SC_OBS_WANT_STATE) && !tr->with_stm)
        return SC_EINVAL;
    return SC_OK;
}

/* rates and partials, once the values are known */
static int
derivatives(obs_ctx *c, lt_geom *g, double m[3][3],
            double mdot[3][3], const double nue[3], int want, sc_obs_pred *q)
{
    double dae[3][3], x[6], phi[6][6];
    int st;
    if (sc_rae_partials(nue, dae) < 0)
        return SC_EINVAL;
    /* the two lines of sight, once for the rates and the partials */
    unit_diff(g->xb, g->sr, g->ud);
    unit_diff(g->xb, g->s_t, g->uu);
    if (want != SC_OBS_WANT_STATE)
        obs_rates(c, g, m, mdot, dae, q->rate);
    bounce_partials(c, g, m, dae, q->dh_dxb);
    if (want != SC_OBS_WANT_PARTIALS && want != SC_OBS_WANT_STATE)
        return SC_OK;
    if (c->oc->light_time && c->oc->tag_ref == SC_TAG_RECEIVE) {
        /* exact: only the position rows of Phi enter (nothing depends on
         * the velocity at t_b) */
        double hx[3][3];
        int i, j;
        if ((st = sc_traj_eval_hint(c->tr, g->t_b, NULL, phi, &c->hint)) < 0)
            return st;
        receive_partials(c, g, q->dh_dxb, hx);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 6; j++)
                q->dh_dx0[i][j] = hx[i][0] * phi[0][j] + hx[i][1] * phi[1][j] +
                                  hx[i][2] * phi[2][j];
        return SC_OK;
    }
    if ((st = sc_traj_eval(c->tr, g->t_b, x, phi)) < 0)
        return st;
    chain_phi(q->dh_dxb, phi, q->dh_dx0);
    return SC_OK;
}

int
sc_obs_predict_at(const sc_obs_config *oc, const sc_station *st, const sc_iframe *fr,
                  const sc_traj *tr, const sc_obs_station *ks, int want, sc_obs_pred *p)
{
    obs_ctx c;
    lt_geom g;
    sc_obs_pred q;
    double m[3][3], mdot[3][3], los[3], los_e[3], nue[3], t_tag_s;
    int s, i;

    if (!ks || !p || (s = check_config(oc, st, fr, tr, want)) < 0)
        return SC_EINVAL;
    t_tag_s = ks->t_s;
    if (isnan(t_tag_s))
        return SC_EINVAL;
    if (isinf(t_tag_s))
        return SC_EDOMAIN;
    c.oc = oc;
    c.st = st;
    c.fr = fr;
    c.tr = tr;
    c.kin = ks;
    c.hint = -1;
    if ((s = solve_geometry(&c, t_tag_s, &g)) < 0)
        return s;
    if (g.t_r == t_tag_s) {
        memcpy(m, ks->m, sizeof m);
        memcpy(mdot, ks->mdot, sizeof mdot);
    } else if ((s = sc_iframe_to_itrs(fr, g.t_r, m, mdot)) < 0) {
        return s;
    }
    for (i = 0; i < 3; i++)
        los[i] = g.xb[i] - g.sr[i];
    mat_vec(m, los, los_e);
    to_nue(st, los_e, nue);
    memset(&q, 0, sizeof q);
    if (nue_to_ae(nue, &q.az_rad, &q.el_rad) < 0)
        return SC_EINVAL;
    q.range_m = oc->light_time ? 0.5 * oc->c_m_s * (g.tau_down + g.tau_up) : dist3(g.xb, g.sr);
    q.t_receive_s = g.t_r;
    q.t_bounce_s = g.t_b;
    q.t_transmit_s = g.t_t;
    q.iterations = g.iter;
    if (want != SC_OBS_WANT_VALUES
        && (s = derivatives(&c, &g, m, mdot, nue, want, &q)) < 0)
        return s;
    *p = q;
    return SC_OK;
}

int
sc_obs_predict(const sc_obs_config *oc, const sc_station *st,
               const sc_iframe *fr, const sc_traj *tr, double t_tag_s,
               int want, sc_obs_pred *p)
{
    sc_obs_station ks;
    int s;
    if (!p || (s = check_config(oc, st, fr, tr, want)) < 0 || isnan(t_tag_s))
        return SC_EINVAL;
    if (isinf(t_tag_s))
        return SC_EDOMAIN;
    if ((s = sc_obs_station_at(fr, st, t_tag_s, &ks)) < 0)
        return s;
    return sc_obs_predict_at(oc, st, fr, tr, &ks, want, p);
}
