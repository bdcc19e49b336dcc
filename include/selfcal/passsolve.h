/*
 * selfcal/passsolve.h - one pass, raw observations to the final bias
 * estimate: the single-pass recipe of selfcal-replay and selfcald in one
 * call (preprocessing, normal points, the solve, in rounds until the
 * biases settle).
 *
 * How to solve a pass (what both programs do):
 *
 *   sc_pass_frame_span(obs, n, &t0, &half);      T0 and the span to cover
 *   sc_station_init(&st, ...);                   the radar
 *   sc_iframe_init(&fr, lt, t0, ..., -half, half);
 *   sc_force_init(&fm, -half, half) (fm.frame = &fr), or two-body
 *   sc_est_defaults(&ec); ec.force = &fm; sigmas, light time, tag ...
 *   sc_pass_defaults(&pc);                       the recipe; set the
 *   pc.prep.refr.atmos.station_h_m, .lat_rad     site's atmosphere, the
 *   pc.prep.syst.model, pc.prep.time.latency_s   radar's known terms
 *   size = sc_pass_work_size(&pc, &ec, obs, n);  caller's memory
 *   st = sc_pass_solve(&pc, &ec, &st, &fr, obs, n, buf, size, &res);
 *
 * The library allocates nothing, prints nothing and never aborts: the
 * caller owns the workspace, the result's arrays point into it.  Prefix
 * sc_pass_.
 */
#ifndef SELFCAL_PASSSOLVE_H
#define SELFCAL_PASSSOLVE_H

#include <stddef.h>

#include "selfcal/estimate.h"
#include "selfcal/npoint.h"
#include "selfcal/prep.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

#define SC_PASS_MAX_ROUNDS 20

/* the recipe around the solve (sc_pass_defaults gives every default) */
typedef struct {
    int prep_enable;          /* 1: the preprocessing (prep.h) before each
                                 solve, in rounds (default 1); 0: one solve
                                 of the raw pass */
    sc_prep_config prep;      /* the seven steps (default sc_prep_defaults);
                                 its refr/cutoff el_bias_rad and
                                 range_bias_m are ignored: each round sets
                                 them to the current E0 and R0 */
    int max_rounds;           /* at most this many preprocessing + solve
                                 rounds, 1..SC_PASS_MAX_ROUNDS (default 10) */
    double round_tol_sigma;   /* the rounds stop once no bias moved by more
                                 than this many formal sigmas since the
                                 previous round, 0..1 (default 0.01; 0 =
                                 every round) */
    double first_min_el_rad;  /* the first round's solve cut-off, when the
                                 refraction is on and this is above
                                 prep.cutoff.solve_min_el_rad (default
                                 15 deg; 0 = the configured cut-off): note 2 */
    double npoint_bin_s;      /* > 0: a pass of more than npoint_min_obs
                                 samples is solved from normal points of
                                 this bin (npoint.h), s (default 1; 0 = off) */
    long npoint_min_obs;      /* default 20000 (at 10 Hz: passes beyond
                                 33 minutes; at 100 Hz: 3.3 minutes) */
} sc_pass_config;

/* where a failure came from (sc_pass_result.stage) */
typedef enum {
    SC_PASS_STAGE_NONE = 0,   /* success, or the arguments (SC_EINVAL,
                                 SC_EFULL before anything ran) */
    SC_PASS_STAGE_PREP = 1,   /* the preprocessing failed */
    SC_PASS_STAGE_NPOINT = 2, /* the normal points failed */
    SC_PASS_STAGE_SOLVE = 3   /* sc_estimate (est.why says why) */
} sc_pass_stage;

typedef struct {
    sc_est_result est;        /* the last round's estimate (zero when no
                                 solve ran) */
    int status;               /* what sc_pass_solve returned */
    sc_pass_stage stage;      /* where it failed */
    const char *why;          /* static text: why it failed, or "" */
    int rounds;               /* solves done (1.. max_rounds; 0 none) */
    int iterations_max;       /* the most iterations of any round's solve */
    /* preprocessing (prep_enable; else zero) */
    sc_prep_stats prep;       /* of the last round */
    int prep_rounds;          /* preprocessing runs (= rounds, or 0) */
    double prep_el_bias_rad;  /* the E0 and R0 the last round's refraction */
    double prep_range_bias_m; /* and cut-off were taken at */
    /* normal points (0: every sample solved) */
    int n_np;                 /* points of the last round's solve */
    sc_npoint_stats np;       /* of the last round's compression */
    int np_nominal[2];        /* samples per full bin: range, angles */
    /* what the callers report: pointers into the caller's workspace (or
     * to the caller's obs), valid until the workspace is reused */
    const sc_obs *prepped;    /* the preprocessed pass, n points (the last
                                 round's; NULL with the preprocessing off) */
    const sc_obs *solved;     /* what the last solve saw: the normal
                                 points, the preprocessed or the raw pass */
    int n_solved;
    const unsigned char *edit;/* SC_EDIT_* of solved[] at the solution */
} sc_pass_result;

/* sc_pass_defaults - preprocessing on (sc_prep_defaults: standard
 * atmosphere at sea level, set the site's), at most 10 rounds stopping at
 * 0.01 sigma, the first round's solve above 15 deg, 1 s normal points for
 * passes of more than 20,000 samples (selfcald's defaults) */
void sc_pass_defaults(sc_pass_config *c);

/*
 * sc_pass_frame_span - the epoch T0 the solve refers to and the span the
 * frame and force model must cover.
 * Given: obs[n], n >= 1, in time order.
 * Returned: *t0 mid-pass (first tag + half the span); *half_span_s half
 *   the span plus 60 s (the light time and the propagator's end steps),
 *   for sc_iframe_init / sc_force_init over [-half, +half].
 * Status: SC_OK; SC_EINVAL (NULL, n < 1).
 */
int sc_pass_frame_span(const sc_obs *obs, int n, sc_epoch *t0, double *half_span_s);

/*
 * sc_pass_work_size - the bytes of workspace sc_pass_solve needs.
 * Given: c, ec (the propagator step), obs[n] (its first and last tags).
 * Returned: bytes (any alignment of the buffer will do), 0 on bad
 *   arguments (NULL, n < 1, non-finite tags).
 * Notes: 97 bytes per sample with the preprocessing (the pass after
 *   steps 1-5, kept for the later rounds, the round's copy, the edit
 *   flags; the per-sample work arrays of steps 1-5 share the round copy's
 *   memory), 1 without (9 with normal points), plus the trajectory nodes
 *   (656 bytes per propagator step of at most 10 s over the frame span)
 *   and, with normal points, 690 bytes per bin; and 225 bytes per point
 *   solved (each sample, or each normal point) for the solve's per-tag
 *   station motion and spare edit flags (sc_estimate note 7: the frame
 *   once per tag, no repeat evaluation at the solution).  A 10-minute
 *   100 Hz pass with the preprocessing: 19.5 MB, 6.5 MB with 1 s normal
 *   points.
 */
size_t sc_pass_work_size(const sc_pass_config *c, const sc_est_config *ec,
                         const sc_obs *obs, int n);

/*
 * sc_pass_round_config - the preprocessing of round `round` (0 = the
 * first): c->prep with the refraction and the cut-off at el - e0_rad and
 * range - r0_m, and in the first round with the refraction on the solve's
 * cut-off raised to c->first_min_el_rad (note 2).  For an embedder that
 * steps the rounds itself; sc_pass_solve calls it.
 */
void sc_pass_round_config(const sc_pass_config *c, int round, double e0_rad, double r0_m,
                          sc_prep_config *out);

/*
 * sc_pass_round_next - after a round's solve: 1 if another round is due,
 * 0 if the rounds are done.  Due when fewer than c->max_rounds rounds are
 * done and the solve did not converge (SC_ENOCONV: the next round cold,
 * from the pass's own orbit, ec->warm_start = 0), or it converged and this
 * was the first round (prev NULL) or a bias moved by more than
 * c->round_tol_sigma formal sigmas since prev; then ec->warm_start = 1,
 * ec->start_bias and x0 the solution.  Any other status ends the rounds.
 */
int sc_pass_round_next(const sc_pass_config *c, int rounds_done, const sc_est_result *prev,
                       const sc_est_result *cur, int cur_status, sc_est_config *ec,
                       double x0[6]);

/*
 * sc_pass_solve - the pass's biases from its raw observations.
 *
 * Given:
 *   c        the recipe (above)
 *   ec       the estimator as for sc_estimate (force model, sigmas: the
 *            per-sample noise, light time, tag, editing, priors); not
 *            changed (the rounds work on a copy)
 *   st, fr   station; instant inertial frame at T0 covering the pass
 *            (sc_pass_frame_span)
 *   obs[n]   the raw pass as recorded, in time order; not changed
 *   work     size bytes of caller's memory, at least sc_pass_work_size
 * Returned:
 *   *res     the estimate, the statistics, what the solve saw (above);
 *            filled on every return after the arguments were checked
 * Status: SC_OK (converged); sc_estimate's SC_ENOCONV (res->est the last
 *   iterate), SC_ESINGULAR (unobservable), SC_ENODATA (too few usable
 *   points, a pass too short or too low: res->est.why), SC_EINVAL (a
 *   non-finite tag or value in an available channel, NULL, a bad
 *   configuration: max_rounds outside 1..20, round_tol_sigma outside 0..1,
 *   a negative bin); SC_EFULL (size too small); a preprocessing or normal
 *   point error (res->stage says which).  res->why says it in words.
 *
 * Round by round (k = 0, 1, ...):
 *   1. with c->prep_enable: the raw pass preprocessed (prep.h), refraction
 *      and cut-off at the current E0 and R0 (0 in the first round, then
 *      the previous round's), sc_pass_round_config; steps 1-5 do not
 *      depend on E0 and R0: they run once, in the first round, and later
 *      rounds redo steps 6 and 7 on a copy of that (bit for bit the full
 *      run from the raw pass);
 *   2. with normal points (c->npoint_bin_s > 0 and n > c->npoint_min_obs):
 *      the round's pass compressed (note 3);
 *   3. sc_estimate, the first round from the pass's own orbit, later ones
 *      warm from the previous solution;
 *   4. sc_pass_round_next decides on another round.  Without the
 *      preprocessing there is one round.
 *
 * Notes:
 *   1. Why rounds: the refraction and the cut-off are functions of the
 *      true elevation el - E0 and of the range R - R0.  Three fixed rounds
 *      left A0 0.13 sigma short of the fixed point after a -21 mrad E0
 *      (the first round's refraction error leaks into A0 along the single
 *      pass's A0/orbit valley); rounds until the biases settle take 2-5.
 *   2. The first round's raised cut-off: until E0 is estimated the bending
 *      of the lowest points is unknown by d(bending)/dE x E0 (2 mrad at
 *      5 deg for a 50 mrad E0, 0.2 mrad at 15 deg), and that error, pulled
 *      along the A0 valley, can take the first solve hundreds of
 *      milliradians away.
 *   3. Normal points: bins of npoint_bin_s starting half the median sample
 *      interval before the first sample (a regular grid keeps its samples
 *      off the edges), a channel formed where a bin holds at least half
 *      the nominal count (bin / interval, at least 3), npoint.h's fit
 *      (degree 6 over 13 bins), the per-sample sigmas from ec; the solve
 *      weights them sigma / sqrt(median samples per formed point).  They
 *      give the all-sample biases within 0.055 formal sigma on the seed's
 *      10 Hz pass (10 samples a bin, tests/test_passsolve.c) and on a
 *      10-minute 100 Hz pass, there in a sixth to a tenth of the time
 *      (tests/test_scd_worker.c).
 *   4. No heap, no I/O, no process-wide state: the caller owns everything,
 *      so two threads may solve two passes in two workspaces at once.
 *      GSL's error handler is the caller's (sc_gsl_quiet).
 */
int sc_pass_solve(const sc_pass_config *c, const sc_est_config *ec, const sc_station *st,
                  const sc_iframe *fr, const sc_obs *obs, int n, void *work, size_t size,
                  sc_pass_result *res);

SC_END_DECLS

#endif
