/*
 * selfcal/orbit.h - orbit propagation with the 6x6 state transition matrix.
 *
 * State x = (r, v) in the instant inertial frame at T0 (m, m/s); times are
 * seconds from T0.  Propagators: two-body analytic (universal variables),
 * fixed-step RK4, adaptive Runge-Kutta-Fehlberg 7(8) (and 4(5)), and a
 * fixed-step Adams-Bashforth-Moulton predictor-corrector started by RK.
 * Each numerical method integrates the variational equations
 *   dPhi/dt = [[0, I], [da/dr, da/dv]] Phi,  Phi(t0) = I
 * alongside the state.  A propagation fills a caller-owned trajectory (an
 * array of nodes) from t_begin to t_end (both directions from the initial
 * epoch); sc_traj_eval gives the state and Phi at any time in the span by
 * Hermite interpolation (dense output).  No heap is used.
 */
#ifndef SELFCAL_ORBIT_H
#define SELFCAL_ORBIT_H

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The acceleration callback: a(t, r, v) in the inertial frame, and its
 * partials (dadr, dadv may be NULL when the STM is not wanted: the callee
 * then skips them).  Returns an sc_status; non-zero aborts the propagation.
 */
typedef int (*sc_accel_fn)(void *ctx, double t_s, const double r_m[3],
                           const double v_m_s[3], double a[3],
                           double dadr[3][3], double dadv[3][3]);

typedef enum {
    SC_PROP_TWO_BODY = 0, /* analytic Kepler (universal variables); uses gm */
    SC_PROP_RK4 = 1,      /* classical RK4, fixed step */
    SC_PROP_RKF78 = 2,    /* Runge-Kutta-Fehlberg 7(8), adaptive */
    SC_PROP_RKF45 = 3,    /* Runge-Kutta-Fehlberg 4(5), adaptive */
    SC_PROP_ABM = 4       /* Adams-Bashforth-Moulton PECE, fixed step, RK start */
} sc_prop_method;

typedef struct {
    sc_prop_method method;
    double step_s;        /* RK4/ABM step; RKF initial step (0 = automatic) */
    double max_step_s;    /* RKF largest step (also bounds node spacing) */
    double min_step_s;    /* RKF smallest step before SC_ESTEP */
    double rel_tol;       /* RKF local error tolerance, relative */
    double abs_tol_m;     /* RKF local error tolerance, absolute (position m;
                             velocity scaled by 1/1000 s) */
    int abm_order;        /* ABM order, 4..12 */
    int with_stm;         /* 1: integrate Phi too */
    double gm_m3_s2;      /* TWO_BODY only */
} sc_prop_config;

/* sc_prop_defaults - RKF78, rel 1e-12, abs 1e-6 m, max step 60 s, STM on,
 * ABM order 8, RK4/ABM step 10 s, WGS-84 GM */
void sc_prop_defaults(sc_prop_config *pc);

/* one node of a trajectory: state, acceleration, STM and its derivative */
typedef struct {
    double t_s;
    double x[6];
    double a[3];
    double phi[6][6];
    double phidot[6][6];
} sc_traj_node;

typedef struct {
    sc_traj_node *node;   /* caller's array, sorted by t_s */
    int cap, n;
    int with_stm;
    sc_prop_method method;
    double gm_m3_s2;      /* TWO_BODY: evaluated analytically from node[0] */
    double t_begin_s, t_end_s;
    int n_rhs;            /* right-hand-side evaluations used (statistics) */
} sc_traj;

/* sc_traj_init - attach a caller-owned node buffer of cap entries */
int sc_traj_init(sc_traj *tr, sc_traj_node *buf, int cap);

/*
 * sc_propagate - propagate x0 (at t = t0_s) over [t_begin_s, t_end_s],
 * t_begin_s <= t0_s <= t_end_s, filling tr.
 * Given: pc, f/ctx (ignored for TWO_BODY), x0[6], t0_s, span.
 * Returned: tr (nodes in increasing time).
 * Status: SC_OK, SC_EINVAL, SC_EFULL (node buffer too small for the steps
 * needed), SC_ESTEP, or the callback's error.
 */
int sc_propagate(const sc_prop_config *pc, sc_accel_fn f, void *ctx,
                 const double x0[6], double t0_s, double t_begin_s,
                 double t_end_s, sc_traj *tr);

/*
 * sc_traj_eval - state and STM Phi(t, t0) at t_s inside the span (dense
 * output, quintic Hermite in position).  phi may be NULL.
 * Status: SC_OK, SC_EDOMAIN outside [t_begin, t_end], SC_EINVAL.
 */
int sc_traj_eval(const sc_traj *tr, double t_s, double x[6], double phi[6][6]);

/*
 * sc_kepler_propagate - two-body analytic propagation by universal
 * variables (Vallado alg. 8 / Battin ch. 4), with the STM (Battin 9.7 /
 * Shepperd 1985) when phi is not NULL.  Any conic.
 * Status: SC_OK, SC_EINVAL, SC_ENOCONV.
 */
int sc_kepler_propagate(double gm_m3_s2, const double x0[6], double dt_s,
                        double x[6], double phi[6][6]);

/* classical Keplerian elements: a (m), e, i, raan, argp, mean anomaly (rad) */
typedef struct {
    double a_m, e, i_rad, raan_rad, argp_rad, m_rad;
} sc_kepler_elements;

/* elements <-> state, elliptic orbits (e < 1).  Status: SC_OK, SC_EINVAL */
int sc_kepler_to_state(double gm_m3_s2, const sc_kepler_elements *el, double x[6]);
int sc_kepler_from_state(double gm_m3_s2, const double x[6], sc_kepler_elements *el);

#ifdef __cplusplus
}
#endif
#endif
