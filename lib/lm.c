/*
 * lm.c - the Gauss-Newton / Levenberg-Marquardt iteration. See lm.h.
 */
#include <math.h>

#include "lm.h"
#include "selfcal/status.h"

static void
take_trial(sc_lm *lm, double cost)
{
    lm->ops->accept(lm);
    lm->cost = cost;
}

/* one damped Gauss-Newton iteration; *done set when converged (or when
 * the first stage is finished) */
static int
iterate(sc_lm *lm, int *done)
{
    const sc_lm_ops *ops = lm->ops;
    double q = 0.0, pred = 0.0, tc = 0.0;
    int st, ok;

    st = ops->step(lm, &q, &pred);
    if (st < 0)
        return st;
    if (!lm->staged && lm->lambda == 0.0 && q < lm->conv_tol && ops->settle &&
        ops->settle(lm, pred)) {
        /* a negligible Gauss-Newton step, taken without evaluating it
         * (the problem keeps the last linearisation, and evaluates should
         * a round after convergence need the residuals at the new point) */
        *done = 1;
        return SC_OK;
    }
    st = ops->trial(lm, &tc);
    if (st < 0 && st != SC_EDOMAIN && st != SC_ESTEP)
        return st;
    ok = st == SC_OK;
    if (ok && lm->staged && tc <= lm->cost && (q < 1.0 || tc > SC_LM_STAGE_GAIN * lm->cost)) {
        /* the held parameters' stage has stopped improving the fit much */
        take_trial(lm, tc);
        *done = 1;
        return SC_OK;
    }
    if (ok && lm->lambda == 0.0 && q < lm->conv_tol) {
        /* a negligible Gauss-Newton step: converged (its cost change is
         * rounding, so it is not compared) */
        take_trial(lm, tc);
        *done = 1;
        return SC_OK;
    }
    if (ok && q < SC_LM_FLAT_STEP && fabs(tc - lm->cost) <= SC_LM_FLAT_COST * lm->cost) {
        /* the cost is flat to rounding and the step far below the formal
         * sigmas: a minimum (large model errors put the cost's rounding
         * noise above what the undamped step test can resolve) */
        take_trial(lm, tc);
        lm->lambda = 0.0;
        *done = 1;
        return SC_OK;
    }
    if (ok && !(tc <= lm->cost) && !lm->staged && ops->rescue && ops->rescue(lm, pred))
        return SC_OK;
    if (!ok || !(tc <= lm->cost)) {
        /* worse: damp harder (Levenberg-Marquardt) and retry from the
         * current point */
        lm->lambda = lm->lambda > 0 ? lm->lambda * 10.0 : SC_LM_LAMBDA_START;
        if (ops->reject && (st = ops->reject(lm)) < 0)
            return st;
        return lm->lambda > SC_LM_LAMBDA_MAX ? SC_ENOCONV : SC_OK;
    }
    take_trial(lm, tc);
    lm->lambda = lm->lambda > SC_LM_LAMBDA_ZERO ? lm->lambda / 10.0 : 0.0;
    return SC_OK;
}

/* after convergence: an editing round, else a re-weighting round;
 * 1 = iterate again, 0 = done, < 0 failure */
static int
next_round(sc_lm *lm)
{
    const sc_lm_ops *ops = lm->ops;
    int again = 0;
    if (ops->edit && lm->rounds < SC_LM_MAX_EDIT_ROUNDS && ops->edit(lm)) {
        lm->rounds++;
        again = 1;
    }
    if (!again && ops->reweight && ops->reweight(lm)) {
        lm->rounds = 0;
        again = 1;
    }
    if (!again)
        return 0;
    lm->lambda = 0.0;
    return ops->reevaluate(lm) < 0 ? -1 : 1;
}

int
sc_lm_run(sc_lm *lm)
{
    int it, st = SC_OK, done = 0;
    lm->converged = 0;
    for (it = 1; it <= lm->max_iter && !lm->converged; it++) {
        st = iterate(lm, &done);
        lm->iterations = it;
        if (st < 0)
            break;
        if (!done)
            continue;
        done = 0;
        if (lm->staged) {
            /* second stage: everything free */
            lm->staged = 0;
            lm->lambda = 0.0;
            lm->iterations_stage = it;
            if (lm->ops->end_stage(lm) < 0) {
                st = SC_ENOCONV;
                break;
            }
            continue;
        }
        st = next_round(lm);
        if (st < 0) {
            st = SC_ENOCONV;
            break;
        }
        lm->converged = st == 0;
        st = SC_OK;
    }
    return st;
}
