/* passdet.c - pass detection state machine; see selfcal/passdet.h */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/passdet.h"
#include "selfcal/status.h"

void
sc_passdet_defaults(sc_passdet_config *pc)
{
    pc->mask_rad = 5.0 * SC_DEG_RAD;
    pc->hysteresis_rad = 0.25 * SC_DEG_RAD;
    pc->max_gap_s = 10.0;
    pc->min_duration_s = 120.0;
    pc->min_max_el_rad = 20.0 * SC_DEG_RAD;
    pc->min_points = 100;
}

int
sc_passdet_init(sc_passdet *pd, const sc_passdet_config *pc)
{
    if (!pd || !pc || !isfinite(pc->mask_rad) || !(pc->hysteresis_rad >= 0) ||
        !(pc->hysteresis_rad <= 0.5 * SC_PI) || !(pc->max_gap_s > 0) ||
        !(pc->min_duration_s >= 0) || !isfinite(pc->min_max_el_rad) || pc->min_points < 1)
        return SC_EINVAL;
    memset(pd, 0, sizeof(*pd));
    pd->cfg = *pc;
    return SC_OK;
}

static void
classify(const sc_passdet_config *c, sc_pass_info *p)
{
    double dur = sc_time_diff(p->t_end, p->t_start);
    if (dur < c->min_duration_s)
        p->quality = SC_PASS_TOO_SHORT;
    else if (p->max_el_rad < c->min_max_el_rad)
        p->quality = SC_PASS_TOO_LOW;
    else if (p->n < c->min_points)
        p->quality = SC_PASS_TOO_FEW;
    else
        p->quality = SC_PASS_USABLE;
}

static int
end_pass(sc_passdet *pd, int reason, sc_pass_info *ended)
{
    pd->active = 0;
    pd->cur.end_reason = reason;
    classify(&pd->cfg, &pd->cur);
    if (ended)
        *ended = pd->cur;
    return SC_PASSDET_ENDED;
}

static void
begin_pass(sc_passdet *pd, sc_epoch t, double el, int target)
{
    memset(&pd->cur, 0, sizeof(pd->cur));
    pd->active = 1;
    pd->cur.t_start = pd->cur.t_end = t;
    pd->cur.target = target;
    pd->cur.first_seq = pd->seq;
    pd->cur.n = 1;
    pd->cur.max_el_rad = el;
}

/* why the open pass ends at this sample, 0 if it goes on */
static int
end_reason(const sc_passdet *pd, sc_epoch t, double el, int tracking, int target)
{
    if (sc_time_diff(t, pd->cur.t_end) > pd->cfg.max_gap_s)
        return SC_PASS_END_GAP;
    if (!tracking)
        return SC_PASS_END_LOSS_OF_TRACK;
    if (target != pd->cur.target)
        return SC_PASS_END_TARGET_CHANGE;
    if (el < pd->cfg.mask_rad - pd->cfg.hysteresis_rad)
        return SC_PASS_END_BELOW_MASK;
    return 0;
}

int
sc_passdet_feed(sc_passdet *pd, sc_epoch t, double el_rad, int tracking, int target,
                sc_pass_info *ended)
{
    int r = 0, why;
    if (!pd || !isfinite(el_rad) || !isfinite(t.f))
        return SC_EINVAL;
    if (pd->active && sc_time_diff(t, pd->cur.t_end) < 0.0)
        return SC_EINVAL;
    if (pd->active) {
        why = end_reason(pd, t, el_rad, tracking, target);
        if (!why) {
            pd->cur.t_end = t;
            pd->cur.n++;
            if (el_rad > pd->cur.max_el_rad)
                pd->cur.max_el_rad = el_rad;
            pd->seq++;
            return SC_PASSDET_IN_PASS;
        }
        r |= end_pass(pd, why, ended);
    }
    if (tracking && el_rad >= pd->cfg.mask_rad) {
        begin_pass(pd, t, el_rad, target);
        r |= SC_PASSDET_STARTED | SC_PASSDET_IN_PASS;
    }
    pd->seq++;
    return r;
}

int
sc_passdet_flush(sc_passdet *pd, sc_pass_info *ended)
{
    if (!pd || !pd->active)
        return 0;
    return end_pass(pd, SC_PASS_END_FLUSH, ended);
}

const char *
sc_pass_quality_text(int q)
{
    switch (q) {
    case SC_PASS_USABLE: return "usable";
    case SC_PASS_TOO_SHORT: return "too short";
    case SC_PASS_TOO_LOW: return "too low";
    case SC_PASS_TOO_FEW: return "too few points";
    default: return "unknown";
    }
}

const char *
sc_pass_end_text(int r)
{
    switch (r) {
    case SC_PASS_END_LOSS_OF_TRACK: return "loss of track";
    case SC_PASS_END_TARGET_CHANGE: return "target change";
    case SC_PASS_END_BELOW_MASK: return "below the mask";
    case SC_PASS_END_GAP: return "gap in the data";
    case SC_PASS_END_FLUSH: return "flushed (shutdown, or the unit went silent)";
    default: return "unknown";
    }
}

/* ---- arcs of a recorded observation array ------------------------------ */

/* the tags are finite and non-decreasing */
static int
tags_sorted(const sc_obs *obs, long n)
{
    long j;
    for (j = 0; j < n; j++) {
        if (!isfinite(obs[j].t.f))
            return 0;
        if (j > 0 && sc_time_diff(obs[j].t, obs[j - 1].t) < 0.0)
            return 0;
    }
    return 1;
}

int
sc_arc_gap_default(const sc_obs *obs, long n, double *gap_s)
{
    double lo, hi, med;
    long j, m, want;
    int it;
    if (!gap_s || n < 0 || (n > 0 && !obs) || !tags_sorted(obs, n))
        return SC_EINVAL;
    if (n < 2) {
        *gap_s = SC_ARC_GAP_MIN_S;
        return SC_OK;
    }
    /* median of the m intervals: the smallest value with at least
     * want = ceil(m / 2) intervals at or below it */
    m = n - 1;
    want = (m + 1) / 2;
    lo = hi = sc_time_diff(obs[1].t, obs[0].t);
    for (j = 2; j < n; j++) {
        double d = sc_time_diff(obs[j].t, obs[j - 1].t);
        lo = d < lo ? d : lo;
        hi = d > hi ? d : hi;
    }
    for (it = 0; it < 200 && hi - lo > 1e-9 * hi; it++) {
        double mid = 0.5 * (lo + hi);
        long c = 0;
        for (j = 1; j < n; j++)
            c += sc_time_diff(obs[j].t, obs[j - 1].t) <= mid;
        if (c >= want)
            hi = mid;
        else
            lo = mid;
    }
    med = hi;
    *gap_s = SC_ARC_GAP_INTERVALS * med > SC_ARC_GAP_MIN_S ? SC_ARC_GAP_INTERVALS * med
                                                           : SC_ARC_GAP_MIN_S;
    return SC_OK;
}

int
sc_arc_split(const sc_obs *obs, long n, double max_gap_s, sc_arc_span *arcs,
             int max_arcs, int *n_arcs)
{
    sc_arc_span cur;
    long j;
    int k = 0;
    if (!n_arcs || n < 0 || max_arcs < 0 || (n > 0 && !obs) || (max_arcs > 0 && !arcs) ||
        !(max_gap_s > 0.0) || !isfinite(max_gap_s) || !tags_sorted(obs, n))
        return SC_EINVAL;
    for (j = 0; j < n; j++) {
        const sc_obs *o = &obs[j];
        double gap = j > 0 ? sc_time_diff(o->t, obs[j - 1].t) : 0.0;
        if (j == 0 || gap > max_gap_s) {
            if (j > 0) {
                if (k < max_arcs)
                    arcs[k] = cur;
                k++;
            }
            memset(&cur, 0, sizeof(cur));
            cur.first = j;
            cur.t_start = o->t;
            cur.max_el_rad = -INFINITY;
            cur.gap_before_s = gap;
        }
        cur.n++;
        cur.t_end = o->t;
        cur.duration_s = sc_time_diff(cur.t_end, cur.t_start);
        if (!(o->flags & SC_OBS_NO_ANGLES) && o->el_rad > cur.max_el_rad)
            cur.max_el_rad = o->el_rad;
    }
    if (n > 0) {
        if (k < max_arcs)
            arcs[k] = cur;
        k++;
    }
    *n_arcs = k;
    return k > max_arcs ? SC_EFULL : SC_OK;
}
