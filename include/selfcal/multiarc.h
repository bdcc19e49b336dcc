/*
 * selfcal/multiarc.h - joint self-calibration over several arcs,
 * satellites and radars (seed section 4: the dual-arc, multi-satellite
 * multi-arc and multi-radar modes).
 *
 * The problem is made of
 *   arcs    state blocks: the satellite state (r, v) at the arc's epoch T0
 *           in the instant inertial frame at T0 (m, m/s), optionally a drag
 *           parameter B = Cd A / m (m^2/kg) as a 7th parameter.  One arc
 *           may hold several passes of one satellite: they are then linked
 *           dynamically through the one state, propagated across the gap
 *           with the arc's force model (mode (a)).  Independent arcs
 *           (several passes each with its own state, or several
 *           satellites) share only the radar biases (mode (b)).
 *   radars  bias blocks (R0 m, A0 rad, E0 rad [, dT s]), each with its own
 *           station and weights; a radar may be held fixed (a reference
 *           radar) or given a prior per bias.
 *   tracks  the observations of one arc by one radar (one pass, sorted).
 * Each observation touches one arc block and one radar block, so the
 * normal matrix is block-arrow shaped: the 6x6 (7x7) arc blocks are
 * eliminated one by one (Schur complements) and the small reduced bias
 * system is solved; memory is fixed-size (the limits below, no heap).
 *
 * Model for an observation of radar q tagged t, of arc k:
 *   z = h_q(X_k(t - dT_q)) + (R0_q, A0_q, E0_q)
 * measured = true + bias; a time-tag bias means the recorded
 * tag is the true one plus dT.
 */
#ifndef SELFCAL_MULTIARC_H
#define SELFCAL_MULTIARC_H

#include "selfcal/force.h"
#include "selfcal/obsmodel.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

/* compile-time limits: a problem beyond them is refused with SC_EFULL and
 * a reason naming the limit */
#define SC_MA_MAX_ARCS 16
#define SC_MA_MAX_RADARS 4
#define SC_MA_MAX_TRACKS 32
#define SC_MA_NX_MAX 7                       /* r, v, B */
#define SC_MA_NB_MAX (4 * SC_MA_MAX_RADARS)  /* estimated biases */

/* bias indices within a radar block */
enum { SC_MA_R0 = 0, SC_MA_A0 = 1, SC_MA_E0 = 2, SC_MA_DT = 3 };

typedef struct {
    const sc_iframe *fr;          /* frame at the arc's epoch T0 (the state's
                                     epoch; tags are taken relative to it) */
    const sc_force_model *force;  /* initialised over every track of the
                                     arc (ignored for TWO_BODY) */
    int estimate_drag;            /* 1: B as a 7th parameter; force->drag
                                     must be on; its drag_b_m2_kg is the
                                     starting value */
    int have_guess;               /* 1: start from x0_guess */
    double x0_guess[6];
} sc_ma_arc;

typedef struct {
    const sc_station *st;
    int estimate_dt;              /* 1: time-tag bias estimated */
    int fixed;                    /* 1: reference radar, biases held at bias[] */
    double bias[4];               /* held values (fixed) or prior means */
    double prior_sigma[4];        /* > 0: prior on that bias (not fixed) */
    double sigma[3];              /* weights: m, rad, rad (> 0) */
} sc_ma_radar;

typedef struct {
    int arc, radar;               /* indices into the problem */
    const sc_obs *obs;            /* sorted by time; caller-owned */
    int n;
} sc_ma_track;

typedef struct {
    int n_arcs, n_radars, n_tracks;
    sc_ma_arc arc[SC_MA_MAX_ARCS];
    sc_ma_radar radar[SC_MA_MAX_RADARS];
    sc_ma_track track[SC_MA_MAX_TRACKS];
    sc_prop_config prop;          /* propagator (STM switched on) */
    sc_obs_config obs;            /* light time, tag reference */
    int max_iter;                 /* default 30 */
    double conv_tol;              /* largest step / formal sigma (1e-4) */
    double edit_k;                /* k-sigma editing per radar and
                                     component, 0 = off (default 5) */
    double rcond_min;             /* refuse when rcond_bias or an arc
                                     block's rcond is below (default 1e-12:
                                     below it the eliminated information
                                     of a bias is rounding, 1e-4 relative
                                     at the limit) */
    int min_obs;                  /* per track (default 20) */
    double min_arc_s;             /* per track (default 60 s) */
    double corr_warn;             /* bias-orbit correlation warned above
                                     (default 0.99) */
    double drag_db_rel;           /* finite-difference step of B, relative
                                     (default 1e-3; absolute floor 1e-6) */
} sc_ma_problem;

/* the parameter vector */
typedef struct {
    double x[SC_MA_MAX_ARCS][SC_MA_NX_MAX]; /* r, v (m, m/s) at the arc's
                                               T0; [6] = B (m^2/kg) */
    double bias[SC_MA_MAX_RADARS][4];       /* R0 m, A0 rad, E0 rad, dT s */
} sc_ma_params;

/* result quality flags (sc_ma_result.warn) */
enum {
    SC_MA_WARN_BIAS_CORRELATED = 1u << 0, /* a bias correlated above
                                             corr_warn with the orbits */
    SC_MA_WARN_HIGH_VARIANCE = 1u << 1,   /* variance factor > 4 */
    SC_MA_WARN_MANY_EDITED = 1u << 2,     /* > 10% of a component edited */
    SC_MA_WARN_ILL_CONDITIONED = 1u << 3  /* an rcond below 1e-10 */
};

typedef struct {
    sc_ma_params p;               /* the estimate */
    int nb;                       /* number of estimated biases */
    int bias_index[SC_MA_MAX_RADARS][4]; /* position in cov_b, -1 = not
                                            estimated (fixed, dT off) */
    int nx[SC_MA_MAX_ARCS];       /* 6 or 7 */
    double cov_b[SC_MA_NB_MAX][SC_MA_NB_MAX]; /* formal covariance of the
                                     estimated biases (a priori weights) */
    double cov_x[SC_MA_MAX_ARCS][SC_MA_NX_MAX][SC_MA_NX_MAX];
    double bias_sigma[SC_MA_MAX_RADARS][4];   /* 0 when not estimated */
    double x_sigma[SC_MA_MAX_ARCS][SC_MA_NX_MAX];
    double bias_orbit_corr[SC_MA_MAX_RADARS][4]; /* multiple correlation of
                                     each bias with all the orbit parameters
                                     (the other biases free), [0, 1] */
    double info_b[SC_MA_NB_MAX][SC_MA_NB_MAX]; /* reduced bias information
                                     Lambda = N_bb - sum N_bx N_xx^-1 N_xb
                                     from the data (no priors) at the
                                     solution, for pass fusion */
    double eta_b[SC_MA_NB_MAX];   /* its right side at the solution */
    double rcond_bias;            /* min of the scaled reduced bias system's
                                     rcond and of min_i S_ii / N_bb,ii
                                     (= 1 - R_i^2: what the elimination left
                                     of each bias's information) */
    double rcond_arc_min;         /* smallest over the scaled arc blocks */
    double cond_est;              /* 1 / min(rcond_bias, rcond_arc_min) */
    double sigma0_sq;             /* chi2 / (rows - parameters) */
    double chi2;
    long n_rows;
    int iterations, converged;
    int n_used[SC_MA_MAX_RADARS][3], n_edited[SC_MA_MAX_RADARS][3];
    double rms[SC_MA_MAX_RADARS][3];  /* residual rms of the used points */
    double lambda_final;          /* LM damping at the end */
    unsigned warn;                /* SC_MA_WARN_* */
    const char *why;              /* static reason for a failure, or "" */
} sc_ma_result;

/* fixed-size workspace: per-arc blocks and the reduced system (~50 kB) */
typedef struct {
    double nxx[SC_MA_MAX_ARCS][SC_MA_NX_MAX][SC_MA_NX_MAX];
    double nxb[SC_MA_MAX_ARCS][SC_MA_NX_MAX][SC_MA_NB_MAX];
    double bx[SC_MA_MAX_ARCS][SC_MA_NX_MAX];
    double nbb[SC_MA_NB_MAX][SC_MA_NB_MAX];
    double bb[SC_MA_NB_MAX];
    double chi2;
    double sum2[SC_MA_MAX_RADARS][3], maxabs[SC_MA_MAX_RADARS][3];
    int used[SC_MA_MAX_RADARS][3], edited[SC_MA_MAX_RADARS][3];
    double thr[SC_MA_MAX_RADARS][3];   /* editing thresholds, inf = off */
    /* elimination: Y = N_xx^-1 N_xb, z = N_xx^-1 b_x, C = N_xx^-1 per arc */
    double y[SC_MA_MAX_ARCS][SC_MA_NX_MAX][SC_MA_NB_MAX];
    double z[SC_MA_MAX_ARCS][SC_MA_NX_MAX];
    double c[SC_MA_MAX_ARCS][SC_MA_NX_MAX][SC_MA_NX_MAX];
    sc_traj_node *nodes;               /* the caller's trajectory buffer */
    int cap;
} sc_ma_work;

/*
 * sc_ma_defaults - an empty problem: no arcs, radars or tracks; RKF78
 * with the STM, light time on, tag at reception, max_iter 30, conv_tol
 * 1e-4, edit_k 5, rcond_min 1e-12, min_obs 20, min_arc_s 60 s,
 * corr_warn 0.99, drag_db_rel 1e-3.
 */
void sc_ma_defaults(sc_ma_problem *pb);

/*
 * sc_ma_add_arc / sc_ma_add_radar / sc_ma_add_track - append a block.
 * Given: pb; for an arc its frame and force model (kept by pointer); for a
 *   radar its station (kept by pointer; weights default to the seed's
 *   5 m, 0.14 mrad, 0.14 mrad, nothing fixed, no dT, no priors); for a
 *   track the arc and radar indices and the caller's observations.
 * Returned: the new block's index (>= 0).
 * Status (when < 0): SC_EFULL beyond SC_MA_MAX_ARCS, SC_MA_MAX_RADARS or
 *   SC_MA_MAX_TRACKS; SC_EINVAL (NULL, index out of range, n < 1).
 */
int sc_ma_add_arc(sc_ma_problem *pb, const sc_iframe *fr, const sc_force_model *force);
int sc_ma_add_radar(sc_ma_problem *pb, const sc_station *st);
int sc_ma_add_track(sc_ma_problem *pb, int arc, int radar, const sc_obs *obs, int n);

/*
 * sc_ma_solve - the joint solve by Gauss-Newton with block elimination.
 *
 * Given: pb (the problem; counts within the limits), guess (may be NULL:
 *   initial orbits from the passes, biases at zero or their prior / held
 *   values), ws (workspace, caller-owned, contents not needed on entry),
 *   nodes[cap] trajectory nodes (one arc is propagated at a time: the
 *   buffer must hold the longest arc, ~50 nodes per pass + ~100 per
 *   100-minute gap with RKF78; twice that with drag estimated).
 * Returned: *res.
 * Status: SC_OK (converged); SC_ENOCONV (not converged or diverged:
 *   res holds the last iterate); SC_ESINGULAR (an arc block or the reduced
 *   bias system not positive definite, or rcond below rcond_min);
 *   SC_ENODATA (a track with too few observations or too short, an arc
 *   without tracks, no initial orbit); SC_EFULL (counts beyond the limits,
 *   or nodes too small); SC_EINVAL (NULL, NaN, unsorted tags, bad
 *   indices, sigmas not > 0, drag without force->drag).  res->why says
 *   which.
 * Notes:
 *  1 Initial orbit of an arc: sc_est_initial_orbit on the first of its
 *    tracks that has 12 points within 150 s of T0 (put T0 at mid-pass of
 *    one of its passes); an arc with several tracks (linked passes) is
 *    first solved on that track alone (its radar's biases free), and the
 *    full problem is started from there.
 *  2 Per iteration: for each arc, one propagation with the STM (two with
 *    drag estimated: dX/dB by a forward difference of B, the drag
 *    acceleration being linear in B), accumulation of N_xx, N_xb, b_x and
 *    of N_bb, b_b; then N_xx^-1 by scaled Cholesky, the reduced system
 *    S = N_bb - sum N_bx N_xx^-1 N_xb, its scaled Cholesky, back
 *    substitution dx_k = N_xx^-1 (b_x - N_xb db).  Levenberg-Marquardt
 *    damping (1 + lambda) on every diagonal while the cost rises;
 *    k-sigma editing per radar and component between convergences, as in
 *    sc_estimate (whose iteration this follows step for step, so that
 *    one arc and one radar give its solution).
 *  3 No heap; cost ~ that of sc_estimate per observation.
 */
int sc_ma_solve(const sc_ma_problem *pb, const sc_ma_params *guess, sc_ma_work *ws,
                sc_traj_node *nodes, int cap, sc_ma_result *res);

/*
 * sc_ma_linear_step - one undamped Gauss-Newton step at p (no editing):
 * the block-eliminated solution of N dp = b, with the covariance N^-1.
 * Given: pb, p, ws, nodes, cap as sc_ma_solve.
 * Returned: dp (the step, same layout as the parameters; entries of
 *   fixed or absent parameters zero); res: cov_b, cov_x, sigmas, info_b
 *   and eta_b at p, rcond values, chi2, bias_orbit_corr (p copied into
 *   res->p; iterations 0).
 * Status: as sc_ma_solve (no SC_ENOCONV).
 * Notes: this is the algebra of one iteration exposed for tests (against
 *   a dense solve of the full normal matrix) and for fusion checks.
 */
int sc_ma_linear_step(const sc_ma_problem *pb, const sc_ma_params *p, sc_ma_work *ws,
                      sc_traj_node *nodes, int cap, sc_ma_params *dp, sc_ma_result *res);

/*
 * sc_ma_radar_info - the information of one radar's biases from a result
 * with the other radars' biases eliminated (Schur complement of info_b):
 * what that radar's pass contributes to pass fusion.
 * Given: res, radar.  Returned: nb (3 or 4, the radar's estimated biases
 *   in the order R0, A0, E0[, dT]), lam[4][4], eta[4] (at res->p), and
 *   b_lin[4] = res->p.bias[radar] (the linearisation point).
 * Status: SC_OK; SC_EINVAL (radar not estimated, or out of range);
 *   SC_ESINGULAR (the other radars' block singular).
 */
int sc_ma_radar_info(const sc_ma_result *res, int radar, int *nb, double lam[4][4],
                     double eta[4], double b_lin[4]);

/*
 * sc_ma_diag_text - plain-language observability diagnostics of a result.
 * Given: pb, res, buf of cap bytes.
 * Returned: buf, NUL-terminated: one line per estimated bias (sigma in
 *   m, mrad or ms, correlation with the orbits; a warning with advice when
 *   the correlation exceeds corr_warn), the condition estimate, and one
 *   line per set warning flag.  Truncated (still terminated) when cap is
 *   too small.
 * Status: the length the full text needs (as snprintf), or SC_EINVAL.
 */
int sc_ma_diag_text(const sc_ma_problem *pb, const sc_ma_result *res, char *buf, int cap);

/* sc_ma_warn_text - a sentence for one SC_MA_WARN_* bit (static) */
const char *sc_ma_warn_text(unsigned bit);

SC_END_DECLS

#endif
