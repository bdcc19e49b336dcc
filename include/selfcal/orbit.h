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

#include "selfcal/api.h"

SC_BEGIN_DECLS

/*
 * The acceleration callback: a(t, r, v) in the inertial frame, and its
 * partials (dadr, dadv may be NULL when the STM is not wanted: the callee
 * then skips them).  Returns an sc_status: an error (< 0) aborts the
 * propagation and is passed through by sc_propagate; a warning (> 0) does
 * not abort, and the largest warning seen is sc_propagate's status.
 * With the STM on, sc_propagate zeroes dadr and dadv before each call, so
 * a callee whose force has no velocity dependence may leave dadv alone.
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

/* ABM orders accepted */
#define SC_ABM_ORDER_MIN 4
#define SC_ABM_ORDER_MAX 12

/* RKF: velocity error tolerance = abs_tol_m / SC_PROP_VEL_SCALE_S */
#define SC_PROP_VEL_SCALE_S 1000.0

typedef struct {
    sc_prop_method method;
    double step_s;        /* RK4/ABM step; RKF initial step (0 = automatic) */
    double max_step_s;    /* RKF largest step (also bounds node spacing) */
    double min_step_s;    /* RKF smallest step before SC_ESTEP
                             (<= 0: 1e-9 s) */
    double rel_tol;       /* RKF local error tolerance, relative */
    double abs_tol_m;     /* RKF local error tolerance, absolute (position m;
                             velocity scaled by 1/1000 s) */
    int abm_order;        /* ABM order, 4..12 */
    int with_stm;         /* 1: integrate Phi too */
    double gm_m3_s2;      /* TWO_BODY only */
} sc_prop_config;

/*
 * sc_prop_defaults - default propagator settings.
 * Returned: *pc = RKF78, rel_tol 1e-12, abs_tol 1e-6 m, max step 60 s,
 * min step 1e-6 s, initial step automatic, STM on, ABM order 8, RK4/ABM
 * step 10 s, WGS-84 GM (for TWO_BODY).
 * Notes: with these settings (two-body LEO, 800 km) RKF78 takes 102 steps
 * per revolution (the 60 s maximum step binds; 1327 callback calls with
 * the STM), ends 8e-7 m from the analytic orbit after one revolution, and
 * its dense output error is 1e-5 m (see test_orbit.c).
 */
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
    int n_reject;         /* RKF steps rejected by the error control */
} sc_traj;

/*
 * sc_traj_init - attach a caller-owned node buffer to a trajectory.
 * Given: buf (array of cap nodes, cap >= 1).
 * Returned: *tr, empty (n = 0).
 * Status: SC_OK, SC_EINVAL (NULL, cap < 1).
 */
int sc_traj_init(sc_traj *tr, sc_traj_node *buf, int cap);

/*
 * sc_propagate - propagate x0 (at t = t0_s) over [t_begin_s, t_end_s],
 * t_begin_s <= t0_s <= t_end_s, filling tr.
 * Given:
 *   pc        method and settings (see sc_prop_config)
 *   f, ctx    acceleration callback and its context (ignored for TWO_BODY)
 *   x0[6]     state at t0_s: r (m), v (m/s), inertial frame
 *   t0_s, t_begin_s, t_end_s   epoch and span (s from T0)
 * Returned:
 *   tr        nodes in increasing time, node[0].t_s = t_begin_s,
 *             node[n-1].t_s = t_end_s, one node exactly at t0_s; each with
 *             the state, the acceleration, Phi(t, t0) and dPhi/dt (from the
 *             variational equations, zero when with_stm = 0).  TWO_BODY
 *             stores the single node x0 and evaluates analytically.
 * Status: SC_OK, > 0 the largest warning the callback returned (the
 *   trajectory is valid), SC_EINVAL (NULL, NaN, t0 outside the span, bad
 *   settings), SC_EFULL (node buffer too small for the steps needed),
 *   SC_ESTEP (RKF step below min_step, or a non-finite state), SC_ENOCONV
 *   (TWO_BODY Kepler solve), or the callback's error.
 * Notes:
 * 1) The integration runs from t0 backward to t_begin and forward to
 *    t_end; the nodes are the integrator's steps (RK4/ABM: the uniform grid
 *    t0 + k step_s, the last step shortened to end on the span).
 * 2) Integrated system: y = (r, v, Phi) (42 components, or 6 without the
 *    STM); Phi is row-major 6x6.  RKF error control uses the state only:
 *    |err_r| <= abs_tol + rel_tol |r|, |err_v| <= abs_tol/1000 s +
 *    rel_tol |v| (max norm), step factor 0.9 (1/err)^(1/(q+1)) within
 *    [0.2, 5] with q = 7 (RKF78) or 4 (RKF45); the higher-order solution
 *    is propagated (local extrapolation).
 * 3) ABM of order k: k-step Adams-Bashforth predictor and (k-1)-step
 *    Adams-Moulton corrector, both of order k, in PECE mode (two callback
 *    evaluations per step); the first k-1 steps and a final shortened
 *    step are made with the RKF78 8th-order formula in 4 substeps.
 * 4) On error tr->n is set to 0: the node buffer is the routine's working
 *    space, so its previous contents are lost.
 * 5) No allocation; the work arrays (about 10 kB) are on the stack.
 * References: Fehlberg, E. 1968, NASA TR R-287 (RKF7(8)); Fehlberg, E.
 *   1969, NASA TR R-315 (RKF4(5)); Hairer, Norsett & Wanner 1993, Solving
 *   ODEs I, II.4 (step control) and III.1 (Adams methods); Montenbruck &
 *   Gill 2000, Satellite Orbits, 4.1-4.2 and 7.1 (variational equations).
 */
int sc_propagate(const sc_prop_config *pc, sc_accel_fn f, void *ctx,
                 const double x0[6], double t0_s, double t_begin_s,
                 double t_end_s, sc_traj *tr);

/*
 * sc_traj_eval - state and STM Phi(t, t0) at t_s inside the span (dense
 * output).
 * Given: tr (filled by sc_propagate), t_s (s from T0).
 * Returned: x[6] (m, m/s); phi[6][6] (may be NULL).
 * Status: SC_OK, SC_EDOMAIN outside [t_begin, t_end], SC_EINVAL (NULL,
 *   NaN, empty trajectory, phi asked of a trajectory without the STM),
 *   or sc_kepler_propagate's status (TWO_BODY).
 * Notes:
 * 1) Position: quintic Hermite from (r, v, a) at the two bracketing nodes;
 *    velocity: its time derivative.  Phi: its position rows are
 *    interpolated the same way, from (Phi_r, Phi_v, dPhi_v/dt), since
 *    d(Phi_r)/dt = Phi_v exactly; its velocity rows are the derivative.
 *    This is the quintic analogue of the cubic Hermite from (phi, phidot),
 *    and is needed: in LEO at 60 s node spacing (the RKF78 default) a
 *    cubic in Phi leaves 6e-7 relative error at mid-step, the quintic
 *    5e-11 at mid-step and 3e-9 near s = 0.28 (the velocity rows, as a
 *    derivative, are the weaker part; the error grows like h^5, so keep
 *    max_step_s <= 60 s for 1e-8).  Position: 1e-5 m at 60 s (the
 *    quintic's error bound a n^6 (h/2)^6 / 720), velocity 5e-7 m/s.
 *    Relative errors of Phi are in the orbit's natural units (length r0,
 *    time sqrt(r0^3/mu)); see test_orbit.c.
 * 2) TWO_BODY: sc_kepler_propagate from node[0].
 * 3) No allocation; binary search for the bracket (O(log n)).
 */
int sc_traj_eval(const sc_traj *tr, double t_s, double x[6], double phi[6][6]);

/*
 * sc_kepler_propagate - two-body analytic propagation by universal
 * variables, with the STM when phi is not NULL.  Any conic.
 * Given: gm_m3_s2 (> 0), x0[6] (m, m/s), dt_s (s, either sign).
 * Returned: x[6] at t0 + dt; phi[6][6] = dx/dx0 (may be NULL).
 * Status: SC_OK, SC_EINVAL (NaN, gm <= 0, r0 = 0), SC_ENOCONV (the
 *   universal Kepler equation did not converge; not seen in tests).
 * Notes:
 * 1) Universal Kepler equation sqrt(mu) dt = r0 U1 + sigma0 U2 + U3 in the
 *    universal anomaly chi, U_k = chi^k c_k(alpha chi^2) (Stumpff
 *    functions, series for |alpha chi^2| < 10), alpha = 2/r0 - v0^2/mu,
 *    solved by the Laguerre-Conway iteration (n = 5) from Vallado's
 *    starting values; Lagrange f, g, fdot, gdot.
 * 2) STM: Battin's closed form (1999, sect. 9.7, p. 467), with
 *    C = (3 U5 - chi U4 - sqrt(mu) dt U2) / sqrt(mu).
 * 3) Accuracy: about 1e-15 relative per revolution in the state (double
 *    rounding); multi-revolution arcs are solved directly (no reduction
 *    modulo the period, which would break the STM).
 * 4) Limitation: a hyperbolic arc started far out and ending near
 *    periapsis (r0 >> r) is worse conditioned in this formulation than
 *    the problem itself: the terms of the Kepler equation grow like
 *    exp(|dH|) and cancel, so chi is found only to its rounding level
 *    (accepted after CHI_MAX_ITER when |F| <= 16 eps sum|terms|).  Seen:
 *    3.6 cm (3e-12 r0) for e = 4, r0 = 1.3e10 m back to 7000 km after
 *    1e6 s.  Elliptic orbits and outbound arcs are not affected.
 * References: Battin, R. H. 1999, An Introduction to the Mathematics and
 *   Methods of Astrodynamics, rev. ed., AIAA, ch. 4 and sect. 9.7;
 *   Conway, B. A. 1986, Celest. Mech. 39, 199 (Laguerre); Vallado, D. A.
 *   2013, Fundamentals of Astrodynamics and Applications, 4th ed., alg. 8;
 *   Shepperd, S. W. 1985, Celest. Mech. 35, 129 (the same STM by
 *   another route).
 */
int sc_kepler_propagate(double gm_m3_s2, const double x0[6], double dt_s,
                        double x[6], double phi[6][6]);

/* classical Keplerian elements: a (m), e, i, raan, argp, mean anomaly (rad) */
typedef struct {
    double a_m, e, i_rad, raan_rad, argp_rad, m_rad;
} sc_kepler_elements;

/*
 * sc_kepler_to_state - Keplerian elements to state, elliptic orbits.
 * Given: gm_m3_s2 (> 0), el: a > 0 (m), 0 <= e < 1, angles in radians
 *   (any range).
 * Returned: x[6] (m, m/s) in the frame the elements refer to.
 * Status: SC_OK, SC_EINVAL (NaN, out of range), SC_ENOCONV (Kepler's
 *   equation; not seen).
 * Notes: Kepler's equation E - e sin E = M by Newton from E = M + e sin M
 *   (pi for e > 0.8).  References: Vallado 2013, alg. 2 and 10.
 */
int sc_kepler_to_state(double gm_m3_s2, const sc_kepler_elements *el, double x[6]);

/*
 * sc_kepler_from_state - state to Keplerian elements, elliptic orbits.
 * Given: gm_m3_s2 (> 0), x[6] (m, m/s).
 * Returned: *el: a (m), e, i in [0, pi], raan, argp, m in [0, 2pi).
 * Status: SC_OK, SC_EINVAL (NaN, not elliptic, rectilinear).
 * Notes: for an equatorial orbit (sin i < 1e-12) raan = 0 and argp is
 *   measured from the x axis; for a circular one (e < 1e-14) argp = 0 and
 *   m is measured from the node (argument of latitude).  The state is
 *   reproduced by sc_kepler_to_state in every case.
 * References: Vallado 2013, alg. 9.
 */
int sc_kepler_from_state(double gm_m3_s2, const double x[6], sc_kepler_elements *el);

SC_END_DECLS

#endif
