/* wbpolicy.c - the write-back policy; see selfcal/wbpolicy.h */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/status.h"
#include "selfcal/wbpolicy.h"

void
sc_wb_defaults(sc_wb_config *wc)
{
    static const double max_sigma[SC_WB_N] = {2.0, 0.05e-3, 0.05e-3, 1e-4};
    static const double min_change[SC_WB_N] = {0.5, 0.01e-3, 0.01e-3, 1e-5};
    static const double max_step[SC_WB_N] = {50.0, 2e-3, 2e-3, 1e-3};
    static const double max_abs[SC_WB_N] = {500.0, 20e-3, 20e-3, 1e-2};
    memset(wc, 0, sizeof(*wc));
    wc->mode = SC_WB_PROPOSE;
    wc->enabled = 7u;
    memcpy(wc->max_sigma, max_sigma, sizeof(max_sigma));
    memcpy(wc->min_change, min_change, sizeof(min_change));
    memcpy(wc->max_step, max_step, sizeof(max_step));
    memcpy(wc->max_abs, max_abs, sizeof(max_abs));
    wc->k_sigma = 3.0;
    wc->min_passes = 2;
    wc->min_recent_agree = 2;
}

/* a finite number above lo (or at it, when lo_ok) */
static int
finite_above(double x, double lo, int lo_ok)
{
    return isfinite(x) && (x > lo || (lo_ok && x == lo));
}

/* the thresholds: NULL if usable, else why not.  A NaN threshold makes
 * every comparison with it false, which for max_sigma read as "precise
 * enough" and let a write through: every one is checked here */
static const char *
bad_config(const sc_wb_config *wc)
{
    int k;
    if (wc->mode < SC_WB_OFF || wc->mode > SC_WB_AUTO)
        return "invalid policy: mode is not off, propose or auto; nothing written";
    if (!finite_above(wc->k_sigma, 0.0, 0))
        return "invalid policy: k_sigma is not a positive number; nothing written";
    if (wc->min_passes < 0 || wc->min_recent_agree < 0)
        return "invalid policy: min_passes or min_recent_agree negative; nothing written";
    for (k = 0; k < SC_WB_N; k++) {
        if (!((wc->enabled >> k) & 1u))
            continue;
        if (!finite_above(wc->max_sigma[k], 0.0, 0))
            return "invalid policy: a max_sigma is not a positive number; nothing written";
        if (!finite_above(wc->min_change[k], 0.0, 1))
            return "invalid policy: a min_change is negative or not a number; nothing written";
        if (!finite_above(wc->max_step[k], 0.0, 0))
            return "invalid policy: a max_step is not a positive number; nothing written";
        if (!finite_above(wc->max_abs[k], 0.0, 0))
            return "invalid policy: a max_abs is not a positive number; nothing written";
    }
    return NULL;
}

static const char *
bad_input(const sc_wb_config *wc, const sc_wb_input *in)
{
    int k;
    for (k = 0; k < SC_WB_N; k++) {
        if (!((wc->enabled >> k) & 1u))
            continue;
        if (!isfinite(in->b[k]) || !isfinite(in->c[k]) || !finite_above(in->sigma[k], 0.0, 0))
            return "invalid input: a bias, sigma or correction is not a number (or sigma "
                   "<= 0); nothing written";
    }
    return NULL;
}

/* component k: its new value and outcome bits */
static unsigned
component(const sc_wb_config *wc, const sc_wb_input *in, int k, double *c_new)
{
    double r = in->b[k] + in->c[k], d = -r;
    unsigned f = 0;
    *c_new = in->c[k];
    if (in->sigma[k] >= wc->max_sigma[k])
        f |= SC_WB_C_IMPRECISE;
    if (fabs(r) > wc->k_sigma * in->sigma[k] && fabs(r) > wc->min_change[k])
        f |= SC_WB_C_SIGNIFICANT;
    if (!(f & SC_WB_C_SIGNIFICANT) || (f & SC_WB_C_IMPRECISE))
        return f;
    if (fabs(d) > wc->max_step[k]) {
        d = d > 0 ? wc->max_step[k] : -wc->max_step[k];
        f |= SC_WB_C_CLAMPED;
    }
    *c_new = in->c[k] + d;
    if (fabs(*c_new) > wc->max_abs[k])
        f |= SC_WB_C_LIMIT;
    return f;
}

/* the action for the collected component outcomes */
static void
conclude(const sc_wb_config *wc, const sc_wb_input *in, sc_wb_decision *d,
         unsigned any_sig, unsigned any_imprecise, unsigned any_limit)
{
    if (!any_sig) {
        d->action = SC_WB_NONE;
        d->why = any_imprecise ? "estimate not precise enough yet" : "no significant change";
    } else if (any_limit) {
        d->action = SC_WB_REFUSE;
        d->why = "the correction would leave the absolute limits: refused, alarm";
    } else if (in->n_passes < wc->min_passes) {
        d->action = SC_WB_NONE;
        d->why = "too few passes fused";
    } else if (in->n_recent_agree < wc->min_recent_agree) {
        d->action = SC_WB_NONE;
        d->why = "recent passes disagree";
    } else if (wc->mode == SC_WB_OFF) {
        d->action = SC_WB_NONE;
        d->why = "write-back is off";
    } else if (wc->mode == SC_WB_PROPOSE) {
        d->action = SC_WB_DO_PROPOSE;
        d->why = "correction proposed: waiting for an operator's approval";
    } else {
        d->action = SC_WB_DO_WRITE;
        d->why = "correction justified: write, read back, verify";
    }
}

int
sc_wb_decide(const sc_wb_config *wc, const sc_wb_input *in, sc_wb_decision *d)
{
    unsigned impr = 0, lim = 0;
    sc_wb_decision out;
    const char *bad = NULL;
    int k;
    if (!d)
        return SC_EINVAL;
    if (!wc || !in || (bad = bad_config(wc)) != NULL || (bad = bad_input(wc, in)) != NULL) {
        /* not the ERFA rule (outputs untouched on error): a caller that
         * misses the status must find "do nothing" and the reason, not a
         * stale decision */
        memset(d, 0, sizeof(*d));
        d->action = SC_WB_NONE;
        if (in)
            memcpy(d->c_new, in->c, sizeof(d->c_new));
        d->why = wc && in ? bad : "invalid call: no configuration or input; nothing written";
        return SC_EINVAL;
    }
    memset(&out, 0, sizeof(out));
    for (k = 0; k < SC_WB_N; k++) {
        out.c_new[k] = in->c[k];
        if (!((wc->enabled >> k) & 1u))
            continue;
        out.comp[k] = component(wc, in, k, &out.c_new[k]);
        impr |= out.comp[k] & SC_WB_C_IMPRECISE;
        lim |= out.comp[k] & SC_WB_C_LIMIT;
        if (out.c_new[k] != in->c[k])
            out.changed |= 1u << k;
    }
    /* a significant but imprecise component blocks nothing else; it is
     * simply not changed (component() left it) */
    conclude(wc, in, &out, (out.changed != 0) ? 1u : 0u, impr, lim);
    if (out.action == SC_WB_NONE || out.action == SC_WB_REFUSE) {
        for (k = 0; k < SC_WB_N; k++)
            out.c_new[k] = in->c[k];
        out.changed = 0;
    }
    *d = out;
    return SC_OK;
}
