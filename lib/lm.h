/*
 * lm.h - the library's one Gauss-Newton / Levenberg-Marquardt iteration
 * (private, not installed), shared by sc_estimate (estimate.c) and the
 * multi-arc solve (multiarc.c).
 *
 * The core owns the schedule: the damping lambda (0 = Gauss-Newton; up by
 * 10 from LM_LAMBDA_START on a worse trial, down by 10 and to 0 below
 * 1e-7 on a better one, failure beyond LM_LAMBDA_MAX), which trial is
 * accepted, the convergence tests (an undamped step below conv_tol formal
 * sigmas, taken unevaluated when the problem has a settle callback; or a
 * step below 1e-3 sigma with the cost flat to 1e-12), an
 * optional first stage (some parameters held, ended when the fit improves
 * by less than 10 %), the edit rounds after convergence (at most
 * SC_LM_MAX_EDIT_ROUNDS) and a re-weighting round.  The problem owns the
 * parameters, the model, the linear algebra and the step's coordinates,
 * through the callbacks of sc_lm_ops.  The point "current" is the last
 * accepted one, "trial" the one a step leads to.
 */
#ifndef SELFCAL_LIB_LM_H
#define SELFCAL_LIB_LM_H

#define SC_LM_LAMBDA_START 1e-3    /* first damping after a worse trial */
#define SC_LM_LAMBDA_MAX 1e10      /* beyond it: SC_ENOCONV (diverged) */
#define SC_LM_LAMBDA_ZERO 1e-7     /* a better trial below it: undamped */
#define SC_LM_FLAT_STEP 1e-3       /* flat-cost test: step below this (sigma) */
#define SC_LM_FLAT_COST 1e-12      /* ... and cost equal to this fraction */
#define SC_LM_STAGE_GAIN 0.9       /* first stage ends at a gain below 10 % */
#define SC_LM_MAX_EDIT_ROUNDS 4    /* editing rounds after convergence */

typedef struct sc_lm sc_lm;

typedef struct {
    /*
     * step: the damped step at the current point, for lm->lambda (and
     * lm->staged: the first stage's parameters only); kept by the problem.
     * *q = largest |step_i| / sigma_i (formal sigma of the damped system),
     * *pred = the cost reduction the linear model predicts (may be left 0).
     */
    int (*step)(sc_lm *lm, double *q, double *pred);
    /* trial: evaluate current + step; its status and *cost.  SC_EDOMAIN
     * and SC_ESTEP count as a worse trial, other errors end the solve */
    int (*trial)(sc_lm *lm, double *cost);
    /* accept: the trial becomes the current point */
    void (*accept)(sc_lm *lm);
    /* reject (may be NULL): after a worse trial, before a damped retry
     * from the current point (multiarc re-evaluates its workspace) */
    int (*reject)(sc_lm *lm);
    /* rescue (may be NULL): a worse trial outside the first stage may be
     * turned into a better point (estimate.c's second-order correction):
     * returns 1 when it moved the current point and set lm->cost, else 0.
     * pred is the step's predicted reduction. */
    int (*rescue)(sc_lm *lm, double pred);
    /* end_stage (may be NULL if never staged): free every parameter and
     * re-evaluate at the current point; set lm->cost */
    int (*end_stage)(sc_lm *lm);
    /* edit (may be NULL): new editing thresholds from the residuals at the
     * current point; 1 if the set of edited points would change */
    int (*edit)(sc_lm *lm);
    /* reweight (may be NULL): once, weights from the residuals; 1 if done */
    int (*reweight)(sc_lm *lm);
    /* reevaluate: evaluate at the current point after an edit or reweight
     * round (thresholds or weights changed); set lm->cost */
    int (*reevaluate)(sc_lm *lm);
    /* settle (may be NULL): an undamped step below conv_tol outside the
     * first stage (convergence): move the current point by it without
     * evaluating there and return 1 (the problem's edit, reweight and
     * reevaluate then stand on the last evaluation or make a new one), or
     * return 0 to have it evaluated as a trial.  pred as for rescue. */
    int (*settle)(sc_lm *lm, double pred);
} sc_lm_ops;

struct sc_lm {
    const sc_lm_ops *ops;
    void *ctx;                /* the problem */
    double conv_tol;          /* convergence: undamped step < conv_tol sigma */
    int max_iter;
    /* the iteration's state */
    double lambda;
    double cost;              /* at the current point (set by the caller
                                 before sc_lm_run, and by the callbacks
                                 that move or re-evaluate it) */
    int staged;               /* 1: first stage running */
    int rounds;               /* edit rounds done */
    /* results */
    int iterations;           /* iterations run */
    int iterations_stage;     /* of which in the first stage */
    int converged;
};

/*
 * sc_lm_run - iterate from the current point (lm->cost set, lm->lambda,
 * lm->staged as wanted) until converged, the iteration limit, or failure.
 * Status: SC_OK (lm->converged tells which end); SC_ENOCONV (damping
 * limit, or a failed re-evaluation after a stage or round); an error of
 * a callback.
 */
int sc_lm_run(sc_lm *lm);

#endif
