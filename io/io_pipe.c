/*
 * io_pipe.c - the decoding chain of the daemon and of replay (io_pipe.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_capture.h"
#include "io_mbmap.h"
#include "io_pipe.h"
#include "io_port.h"
#include "selfcal/constants.h"

io_pipe_unit *
io_pipe_unit_of(io_pipe *p, int port_id)
{
    int i;
    for (i = 0; i < p->cfg->n_units; i++)
        if (p->unit[i].u->id == port_id)
            return &p->unit[i];
    return NULL;
}

/* the bound on |unit tag - host tag| in force (tag.max_host_offset_s;
 * auto: a day with year 0, where the host clock already names the year,
 * none with a fixed year, which says the host's date is not to be relied
 * on) */
static double
host_bound_s(const io_config *c)
{
    if (c->max_host_offset_s >= 0.0)
        return c->max_host_offset_s;
    return c->year == 0 ? IO_MAX_HOST_OFFSET_AUTO_S : 0.0;
}

/* tag a sample: host stamp always, unit tag when valid and enabled.
 * Returns -1 for a sample to refuse: its unit tag impossible (day 366 of
 * a common year...) or far from the host clock.  Such a tag is never
 * replaced by the host's: that is another time base, which would put the
 * sample months away from its neighbours. */
static int
tag(io_pipe_unit *pu, io_sample *s, int tag_valid, unsigned doy, uint32_t sod, uint32_t ns)
{
    io_tagger *tg = &pu->pipe->tg;
    double bound;
    if (io_tag_host(tg, &pu->rx, pu->u->latency_s, &s->t_host) < 0) {
        s->t_host.s = 0;
        s->t_host.f = 0.0;
    }
    s->t = s->t_host;
    s->tag_source = IO_TAGSRC_HOST;
    if (pu->u->unit_time && tag_valid) {
        if (io_tag_unit(tg, doy, sod, ns, &pu->rx, &s->t) < 0) {
            pu->st.tag_errors++;
            return -1;
        }
        s->tag_source = IO_TAGSRC_UNIT;
        bound = host_bound_s(pu->pipe->cfg);
        if (bound > 0.0 && s->t_host.s != 0 && fabs(sc_time_diff(s->t, s->t_host)) > bound) {
            pu->st.tag_far_host++;
            return -1;
        }
    }
    if (s->tag_source == IO_TAGSRC_HOST)
        pu->st.host_tags++;
    return 0;
}

static void
deliver(io_pipe_unit *pu, io_sample *s)
{
    io_pipe *p = pu->pipe;
    pu->st.samples++;
    if (p->on_sample)
        p->on_sample(p->ctx, s);
    if (!(s->status & IO_ST_DATA_VALID)) {
        pu->st.not_valid++;
        return;
    }
    io_merge_push(&p->merge, s);
}

static void
count_gap(io_pipe_unit *pu, int k, uint16_t counter)
{
    if (pu->have_counter[k])
        pu->st.counter_gaps += (uint16_t)(counter - pu->last_counter[k] - 1u);
    pu->have_counter[k] = 1;
    pu->last_counter[k] = counter;
}

static void
on_frame(void *ctx, const io_frame *f)
{
    io_pipe_unit *pu = ctx;
    io_sample s;
    if (f->type == IO_FT_ZERO_REPORT) {
        pu->zero[0] = (double)f->v[0] / IO_UM_PER_M;
        pu->zero[1] = (double)f->v[1] / IO_PDEG_PER_DEG;
        pu->zero[2] = (double)f->v[2] / IO_PDEG_PER_DEG;
        pu->have_zero = 1;
        pu->st.zero_reports++;
        return;
    }
    if (f->type != IO_FT_ANGLES && f->type != IO_FT_RANGE)
        return;
    memset(&s, 0, sizeof s);
    count_gap(pu, f->type == IO_FT_RANGE, f->counter);
    if (tag(pu, &s, (f->status & IO_ST_TIME_VALID) && f->doy > 0, f->doy, f->sod, f->ns) < 0)
        return;
    s.status = f->status;
    s.target = f->target;
    s.port = (uint8_t)pu->u->id;
    s.counter = f->counter;
    s.rate_valid = (f->status & IO_ST_RATE_VALID) != 0;
    if (f->type == IO_FT_ANGLES) {
        /* the same two roundings as the CSV reader: decimal -> degrees
         * (one division, correctly rounded), degrees -> radians */
        s.chan = IO_CH_ANGLES;
        s.az_rad = ((double)f->v[0] / IO_PDEG_PER_DEG) * SC_DEG_RAD;
        s.el_rad = ((double)f->v[1] / IO_PDEG_PER_DEG) * SC_DEG_RAD;
        s.az_rate = ((double)f->rate[0] / IO_UDEG_S_PER_DEG_S) * SC_DEG_RAD;
        s.el_rate = ((double)f->rate[1] / IO_UDEG_S_PER_DEG_S) * SC_DEG_RAD;
    } else {
        s.chan = IO_CH_RANGE;
        s.range_m = (double)f->v[0] / IO_UM_PER_M;
        s.range_rate = (double)f->rate[0] / IO_RR_PER_M_S;
    }
    deliver(pu, &s);
}

static void
on_modbus(io_pipe_unit *pu, const uint8_t *b, size_t n)
{
    io_mb_values v;
    io_sample s;
    if (io_mb_decode(&pu->u->map, b, n, &v) < 0) {
        pu->st.decode_errors++;
        return;
    }
    memset(&s, 0, sizeof s);
    if (tag(pu, &s, v.have_time && (v.status & IO_ST_TIME_VALID), v.doy, v.sod, v.ns) < 0)
        return;
    if (pu->have_last && s.tag_source == IO_TAGSRC_UNIT && sc_time_diff(s.t, pu->last_t) == 0.0) {
        pu->st.repeats++; /* polled faster than the unit latches */
        return;
    }
    if (pu->u->map.f[IO_MB_COUNTER].present)
        count_gap(pu, 0, (uint16_t)v.counter);
    pu->have_last = 1;
    pu->last_t = s.t;
    s.status = v.status;
    s.target = (uint8_t)v.target;
    s.port = (uint8_t)pu->u->id;
    s.counter = (uint16_t)v.counter;
    s.rate_valid = v.have_rates;
    s.chan = (v.have_angles ? IO_CH_ANGLES : 0u) | (v.have_range ? IO_CH_RANGE : 0u);
    s.az_rad = v.az_deg * SC_DEG_RAD;
    s.el_rad = v.el_deg * SC_DEG_RAD;
    s.range_m = v.range_m;
    s.az_rate = v.az_rate_deg_s * SC_DEG_RAD;
    s.el_rate = v.el_rate_deg_s * SC_DEG_RAD;
    s.range_rate = v.range_rate_m_s;
    deliver(pu, &s);
}

int
io_pipe_init(io_pipe *p, const io_config *c, const sc_leap_table *lt, io_record_cb cb, void *ctx)
{
    int i;
    memset(p, 0, sizeof *p);
    if (c->n_units < 1)
        return -1;
    p->cfg = c;
    p->ctx = ctx;
    io_tagger_init(&p->tg, lt, c->year);
    io_merge_init(&p->merge, &c->merge, cb, ctx);
    for (i = 0; i < c->n_units; i++) {
        io_pipe_unit *pu = &p->unit[i];
        io_timing_config tc;
        pu->pipe = p;
        pu->u = &c->unit[i];
        io_lexer_init(&pu->lx, on_frame, pu);
        io_timing_defaults(&tc);
        tc.latency_s = pu->u->latency_s;
        io_timing_init(&pu->tm, &tc, lt);
    }
    return 0;
}

void
io_pipe_input(io_pipe *p, int port_id, int rec_type, const uint8_t *b, size_t n,
              const io_stamp *rx)
{
    io_pipe_unit *pu = io_pipe_unit_of(p, port_id);
    if (!pu) {
        p->unknown_port++;
        return;
    }
    pu->rx = *rx;
    if (rec_type == IO_REC_MODBUS) {
        if (pu->u->protocol == IO_PROTO_MODBUS_TCP || pu->u->protocol == IO_PROTO_MODBUS_RTU)
            on_modbus(pu, b, n);
        else
            pu->st.decode_errors++;
    } else if (rec_type == IO_REC_RX) {
        if (pu->u->protocol == IO_PROTO_ZDA)
            io_timing_feed(&pu->tm, b, n, rx);
        else if (pu->u->protocol == IO_PROTO_FRAMES)
            io_lexer_feed(&pu->lx, b, n);
        else
            pu->st.decode_errors++;
    }
}

void
io_pipe_finish(io_pipe *p)
{
    int i;
    for (i = 0; i < p->cfg->n_units; i++)
        io_lexer_flush(&p->unit[i].lx);
    io_merge_flush(&p->merge);
}

/* ------------------------------------------------------------------------ */
/* replay */

typedef struct {
    sc_obs *obs;
    size_t n, cap;
    int nomem;
} obs_sink;

static void
collect(void *ctx, const io_record *r)
{
    obs_sink *k = ctx;
    if (k->n == k->cap) {
        size_t cap = k->cap ? 2 * k->cap : 4096;
        sc_obs *o = realloc(k->obs, cap * sizeof *o);
        if (!o) {
            k->nomem = 1;
            return;
        }
        k->obs = o;
        k->cap = cap;
    }
    k->obs[k->n++] = r->obs;
}

static void
sum_stats(const io_pipe *p, io_replay_stats *st)
{
    int i;
    for (i = 0; i < p->cfg->n_units; i++) {
        const io_lexer_stats *a = &p->unit[i].lx.st;
        const io_unit_stats *u = &p->unit[i].st;
        st->lex.bytes += a->bytes; st->lex.frames += a->frames;
        st->lex.garbage += a->garbage; st->lex.bad_crc += a->bad_crc;
        st->lex.truncated += a->truncated; st->lex.too_short += a->too_short;
        st->lex.too_long += a->too_long; st->lex.bad_length += a->bad_length;
        st->lex.bad_type += a->bad_type; st->lex.bad_field += a->bad_field;
        st->unit.samples += u->samples; st->unit.not_valid += u->not_valid;
        st->unit.tag_errors += u->tag_errors; st->unit.host_tags += u->host_tags;
        st->unit.tag_far_host += u->tag_far_host;
        st->unit.counter_gaps += u->counter_gaps; st->unit.repeats += u->repeats;
        st->unit.decode_errors += u->decode_errors; st->unit.zero_reports += u->zero_reports;
    }
    st->merge = p->merge.st;
}

/* the replay's working set, off the stack (the pipe holds the merge rings) */
typedef struct {
    io_port port;
    io_pipe pipe;
    obs_sink sink;
    uint8_t buf[IO_CAP_MAX_DATA];
} replay;

static int
replay_run(replay *rp, const sc_leap_table *lt, io_replay_stats *st, char *err, size_t errn)
{
    const io_capture_reader *rd = rp->port.h;
    io_stamp rx;
    long k;
    if (io_pipe_init(&rp->pipe, &rd->cfg, lt, collect, &rp->sink) < 0) {
        snprintf(err, errn, "%s: the capture's configuration has no unit", rp->port.path);
        return -1;
    }
    while ((k = rp->port.ops->read(&rp->port, rp->buf, sizeof rp->buf, 0, &rx)) > 0) {
        io_pipe_input(&rp->pipe, rp->port.last_port, rp->port.last_type, rp->buf, (size_t)k, &rx);
        st->records++;
    }
    if (k != IO_PORT_EOF) {
        snprintf(err, errn, "%s", rp->port.last_error);
        return -1;
    }
    io_pipe_finish(&rp->pipe);
    if (rp->sink.nomem) {
        snprintf(err, errn, "%s: out of memory", rp->port.path);
        return -1;
    }
    sum_stats(&rp->pipe, st);
    st->torn = rd->torn;
    st->obs = rp->sink.n;
    return 0;
}

int
io_capture_to_obs(const char *path, const sc_leap_table *lt, sc_obs **obs, size_t *n,
                  io_replay_stats *st, io_config *cfg, char *err, size_t errn)
{
    replay *rp = calloc(1, sizeof *rp);
    io_replay_stats s;
    int r;
    if (!rp) {
        snprintf(err, errn, "%s: out of memory", path);
        return -1;
    }
    memset(&s, 0, sizeof s);
    io_port_init(&rp->port, &io_port_file_ops, path, 0);
    if (io_port_open(&rp->port) < 0) {
        snprintf(err, errn, "%s", rp->port.last_error);
        free(rp);
        return -1;
    }
    r = replay_run(rp, lt, &s, err, errn);
    if (r == 0) {
        if (cfg)
            *cfg = ((const io_capture_reader *)rp->port.h)->cfg;
        *obs = rp->sink.obs;
        *n = rp->sink.n;
        if (st)
            *st = s;
        r = s.torn ? 1 : 0;
    } else {
        free(rp->sink.obs);
    }
    io_port_close(&rp->port);
    free(rp);
    return r;
}
