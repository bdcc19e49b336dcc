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

static int
valid(const sc_wb_config *wc, const sc_wb_input *in)
{
    int k;
    if (wc->mode < SC_WB_OFF || wc->mode > SC_WB_AUTO || !(wc->k_sigma > 0))
        return 0;
    for (k = 0; k < SC_WB_N; k++) {
        if (!((wc->enabled >> k) & 1u))
            continue;
        if (!isfinite(in->b[k]) || !isfinite(in->c[k]) || !(in->sigma[k] > 0) ||
            !isfinite(in->sigma[k]) || !(wc->max_step[k] > 0) || !(wc->max_abs[k] > 0))
            return 0;
    }
    return 1;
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
    int k;
    if (!wc || !in || !d || !valid(wc, in))
        return SC_EINVAL;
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
