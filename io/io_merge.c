/*
 * io_merge.c - pairing of angle and range streams by time (io_merge.h).
 */
#include <math.h>
#include <string.h>

#include "io_merge.h"
#include "selfcal/constants.h"

void
io_merge_defaults(io_merge_config *c)
{
    c->reference = IO_CH_RANGE;
    c->max_gap_s = 0.5;
    c->max_jump_s = IO_MERGE_MAX_JUMP_S;
    c->jump_confirm = IO_MERGE_JUMP_CONFIRM;
}

void
io_merge_init(io_merge *m, const io_merge_config *c, io_record_cb cb, void *ctx)
{
    memset(m, 0, sizeof *m);
    if (c)
        m->c = *c;
    else
        io_merge_defaults(&m->c);
    if (m->c.reference != IO_CH_ANGLES)
        m->c.reference = IO_CH_RANGE;
    if (!(m->c.max_jump_s >= 0.0))
        m->c.max_jump_s = IO_MERGE_MAX_JUMP_S;
    if (m->c.jump_confirm < 2 || m->c.jump_confirm > IO_MERGE_HOLD)
        m->c.jump_confirm = IO_MERGE_JUMP_CONFIRM;
    m->cb = cb;
    m->ctx = ctx;
}

static const io_sample *
ring_at(const io_merge *m, unsigned i) /* i = 0 oldest */
{
    return &m->ring[(m->r_head + i) % IO_MERGE_RING];
}

static double
wrap_pi(double a)
{
    while (a > SC_PI)
        a -= 2.0 * SC_PI;
    while (a <= -SC_PI)
        a += 2.0 * SC_PI;
    return a;
}

/* copy the other stream's channel of s (weights: exact copy when w is
 * absent, so a sample at the same epoch passes through bit for bit) */
static void
set_other(io_record *r, unsigned other, const io_sample *a, const io_sample *b, double w)
{
    if (other == IO_CH_ANGLES) {
        if (!b) {
            r->obs.az_rad = a->az_rad;
            r->obs.el_rad = a->el_rad;
        } else {
            double az = a->az_rad + w * wrap_pi(b->az_rad - a->az_rad);
            if (az < 0.0)
                az += 2.0 * SC_PI;
            else if (az >= 2.0 * SC_PI)
                az -= 2.0 * SC_PI;
            r->obs.az_rad = az;
            r->obs.el_rad = a->el_rad + w * (b->el_rad - a->el_rad);
        }
        r->status_angles = (b && w > 0.5 ? b : a)->status;
    } else {
        r->obs.range_m = b ? a->range_m + w * (b->range_m - a->range_m) : a->range_m;
        r->status_range = (b && w > 0.5 ? b : a)->status;
    }
}

static void
set_missing(io_record *r, unsigned other, unsigned why)
{
    r->obs.flags |= other == IO_CH_ANGLES ? SC_OBS_NO_ANGLES : SC_OBS_NO_RANGE;
    r->mflags |= why;
}

static void
emit(io_merge *m, io_record *r)
{
    m->st.records++;
    if (r->mflags & IO_MRG_EXACT) m->st.exact++;
    if (r->mflags & IO_MRG_INTERP) m->st.interpolated++;
    if (r->mflags & IO_MRG_GAP) m->st.gaps++;
    if (r->mflags & IO_MRG_NO_BRACKET) m->st.no_bracket++;
    if (r->mflags & IO_MRG_COMBINED) m->st.combined++;
    if (m->resync) {
        r->mflags |= IO_MRG_RESYNC;
        m->resync = 0;
    }
    if (m->cb)
        m->cb(m->ctx, r);
}

static void
record_init(io_record *r, const io_sample *s)
{
    memset(r, 0, sizeof *r);
    r->obs.t = s->t;
    r->t_host = s->t_host;
    r->tag_source = s->tag_source;
    r->target = s->target;
    if (s->chan & IO_CH_ANGLES) {
        r->obs.az_rad = s->az_rad;
        r->obs.el_rad = s->el_rad;
        r->status_angles = s->status;
    }
    if (s->chan & IO_CH_RANGE) {
        r->obs.range_m = s->range_m;
        r->status_range = s->status;
    }
}

/* decide one reference sample against the ring as it stands */
static void
resolve(io_merge *m, const io_sample *ref)
{
    unsigned other = m->c.reference == IO_CH_RANGE ? IO_CH_ANGLES : IO_CH_RANGE;
    unsigned i = m->r_n;
    io_record r;
    record_init(&r, ref);
    /* newest first: pending epochs are recent */
    while (i > 0 && sc_time_diff(ring_at(m, i - 1)->t, ref->t) >= 0.0)
        i--;
    if (i == m->r_n) {
        set_missing(&r, other, IO_MRG_NO_BRACKET);
    } else if (sc_time_diff(ring_at(m, i)->t, ref->t) == 0.0) {
        set_other(&r, other, ring_at(m, i), NULL, 0.0);
        r.mflags |= IO_MRG_EXACT;
    } else if (i == 0) {
        set_missing(&r, other, IO_MRG_NO_BRACKET);
    } else {
        const io_sample *a = ring_at(m, i - 1), *b = ring_at(m, i);
        double span = sc_time_diff(b->t, a->t);
        if (span > m->c.max_gap_s) {
            set_missing(&r, other, IO_MRG_GAP);
        } else {
            set_other(&r, other, a, b, sc_time_diff(ref->t, a->t) / span);
            r.mflags |= IO_MRG_INTERP;
        }
    }
    emit(m, &r);
}

static void
pop_pending(io_merge *m)
{
    resolve(m, &m->pend[m->p_head]);
    m->p_head = (m->p_head + 1) % IO_MERGE_PENDING;
    m->p_n--;
}

static void
flush_pending(io_merge *m)
{
    while (m->p_n > 0)
        pop_pending(m);
}

static int
in_order(sc_epoch *last, int *have, sc_epoch t)
{
    if (*have && sc_time_diff(t, *last) <= 0.0)
        return 0;
    *last = t;
    *have = 1;
    return 1;
}

static void
push_other(io_merge *m, const io_sample *s)
{
    if (m->r_n == IO_MERGE_RING) {
        m->r_head = (m->r_head + 1) % IO_MERGE_RING;
        m->r_n--;
    }
    m->ring[(m->r_head + m->r_n) % IO_MERGE_RING] = *s;
    m->r_n++;
    while (m->p_n > 0 && sc_time_diff(m->pend[m->p_head].t, s->t) <= 0.0)
        pop_pending(m);
}

static void
push_ref(io_merge *m, const io_sample *s)
{
    if (m->p_n == 0 && m->have_other && sc_time_diff(m->last_other, s->t) >= 0.0) {
        resolve(m, s);
        return;
    }
    if (m->p_n == IO_MERGE_PENDING) {
        m->st.overflow++;
        pop_pending(m);
    }
    m->pend[(m->p_head + m->p_n) % IO_MERGE_PENDING] = *s;
    m->p_n++;
}

/* the order check and the merge proper, for a sample the guard let through */
static void
merge_sample(io_merge *m, const io_sample *s)
{
    unsigned ref = m->c.reference;
    if (s->chan == IO_CH_BOTH) {
        io_record r;
        if (!in_order(&m->last_other, &m->have_other, s->t)) {
            m->st.out_of_order++;
            return;
        }
        push_other(m, s);
        m->have_ref = 1;
        m->last_ref = s->t;
        record_init(&r, s);
        r.mflags = IO_MRG_COMBINED;
        emit(m, &r);
    } else if (s->chan == ref) {
        if (!in_order(&m->last_ref, &m->have_ref, s->t)) {
            m->st.out_of_order++;
            return;
        }
        push_ref(m, s);
    } else if (s->chan == (IO_CH_BOTH & ~ref)) {
        if (!in_order(&m->last_other, &m->have_other, s->t)) {
            m->st.out_of_order++;
            return;
        }
        push_other(m, s);
    }
}

/* s lies far from the time base (t, t_host) of its stream: more than
 * max_jump_s before it, or ahead of it by more than the host clock
 * advanced plus max_jump_s.  Without host stamps (0) on either side the
 * host is taken to have advanced as the tag did. */
static int
far_from(const io_merge *m, sc_epoch t, sc_epoch t_host, const io_sample *s)
{
    double dt = sc_time_diff(s->t, t), dh;
    if (dt < -m->c.max_jump_s)
        return 1;
    if (t_host.s == 0 || s->t_host.s == 0)
        return 0;
    dh = sc_time_diff(s->t_host, t_host);
    return dt > (dh > 0.0 ? dh : 0.0) + m->c.max_jump_s;
}

static void
guard_accept(io_merge *m, io_merge_guard *g, const io_sample *s)
{
    g->t = s->t;
    g->t_host = s->t_host;
    g->have = 1;
    merge_sample(m, s);
}

/* a backward jump of stream k confirmed: what waits is decided as it
 * stands, the stream's order state (and its ring, for the other stream)
 * starts afresh, the next record says so */
static void
restart_stream(io_merge *m, int k)
{
    flush_pending(m);
    if (k == 0) {
        m->have_ref = 0;
    } else {
        m->have_other = 0;
        m->r_head = m->r_n = 0;
    }
    m->resync = 1;
}

static void
guard_confirm(io_merge *m, io_merge_guard *g, int k)
{
    unsigned i, n = g->n_hold;
    double jump = sc_time_diff(g->hold[0].t, g->t);
    /* the jump itself: less the time that passed (by the host clock) */
    if (g->t_host.s != 0 && g->hold[0].t_host.s != 0)
        jump -= sc_time_diff(g->hold[0].t_host, g->t_host);
    m->st.tag_jumps++;
    m->st.last_jump_s = jump;
    g->n_hold = 0;
    if (jump < 0.0)
        restart_stream(m, k);
    for (i = 0; i < n; i++)
        guard_accept(m, g, &g->hold[i]);
}

void
io_merge_push(io_merge *m, const io_sample *s)
{
    int k = s->chan == m->c.reference ? 0 : 1;
    io_merge_guard *g = &m->guard[k];
    if (s->chan != IO_CH_ANGLES && s->chan != IO_CH_RANGE && s->chan != IO_CH_BOTH)
        return; /* no measurement */
    if (m->c.max_jump_s <= 0.0 || !g->have) {
        guard_accept(m, g, s);
        return;
    }
    if (!far_from(m, g->t, g->t_host, s)) {
        /* back on the time base: whatever was held was wrong */
        m->st.tag_refused += g->n_hold;
        g->n_hold = 0;
        guard_accept(m, g, s);
        return;
    }
    if (g->n_hold > 0 && far_from(m, g->hold[g->n_hold - 1].t, g->hold[g->n_hold - 1].t_host, s)) {
        /* fits neither the base nor the held ones: those were wrong */
        m->st.tag_refused += g->n_hold;
        g->n_hold = 0;
    }
    g->hold[g->n_hold++] = *s;
    if (g->n_hold >= (unsigned)m->c.jump_confirm)
        guard_confirm(m, g, k);
}

void
io_merge_expire(io_merge *m, sc_epoch t_now, double wait_s)
{
    while (m->p_n > 0 && sc_time_diff(t_now, m->pend[m->p_head].t) > wait_s)
        pop_pending(m);
}

void
io_merge_flush(io_merge *m)
{
    int k;
    for (k = 0; k < 2; k++) {
        m->st.tag_refused += m->guard[k].n_hold;
        m->guard[k].n_hold = 0;
    }
    flush_pending(m);
}
