/*
 * scd_units.c - the adapter between the daemon core and the unit I/O layer
 * (scd_units.h).  Everything that calls the io_* API is in this file.
 *
 * Built with SELFCAL_HAVE_IO (the selfcal_io library exists): the [io]
 * keys are checked by io_config_set / io_config_finish.  Without it, an
 * [io] section is refused and only replay and the file corrections
 * backend are available.
 *
 * Live units: the [io] units are opened through io_port; fd ports (serial
 * frames, ZDA, on a pty or a tty) are polled by the daemon's ppoll loop,
 * Modbus masters are polled on a timer from the loop.  Each read is stamped
 * by io_port (CLOCK_REALTIME right after the wait), written to the capture
 * (state_dir/captures/, when capture = yes) BEFORE it is decoded, then fed
 * to io_pipe; the merged records go to the core's callback as replay's do.
 * Corrections (backend io): the first unit with zero registers - Modbus:
 * io_mb_write_zero / io_mb_read_zero; serial frames: ZERO_SET, and the
 * read-back is the unit's ZERO_REPORT (the port is pumped, through the
 * capture and the pipe, until it arrives or 2 s pass).  The units have no
 * time-tag zero: its correction always reads back 0.
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_units.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "leapfile.h"
#include "obsfile.h"
#include "scd_capture.h"
#include "scd_log.h"
#include "scd_state.h"

#ifdef SELFCAL_HAVE_IO
#include "io_capture.h" /* IO_REC_* */
#include "io_config.h"
#include "io_pipe.h"
#include "io_port.h"
#endif

#define MAX_REPLAY 64

static struct {
    const scd_config *conf;
    scd_sample_cb cb;
    void *ctx;
    sc_leap_table lt;
    int use_lt;
    /* replay */
    char *files[MAX_REPLAY];
    int n_files, cur_file;
    obsfile_data d;
    size_t pos;
    int loaded;
    unsigned long samples;
    /* file corrections backend */
    char corr_dir[256], corr_name[128];
    /* live units: a sample arrived since the last quiet period */
    int live, fresh;
    double last_sample;
    /* the core takes samples only once the loop runs (pass detection is
     * set up after the units; the start-up ZERO_QUERY already reads) */
    int running;
    unsigned long early;
} U;

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- live units ---------------------------------------------------------- */

#ifdef SELFCAL_HAVE_IO

#define LIVE_BUF 4096
#define LIVE_READS_PER_WAKE 8  /* drain a busy fd, but let the loop turn */
#define FAULT_LOG_S 5.0        /* at most one summary line per unit per 5 s
                                  for faults that come in storms */

static struct {
    io_config cfg;
    io_pipe pipe;
    io_port port[IO_MAX_UNITS];
    int64_t next_poll_ms[IO_MAX_UNITS];
    int n;
    int fd_unit[IO_MAX_UNITS];  /* poll set index -> unit */
    int n_fd;
    int zero_unit;              /* unit holding the zero values, -1 none */
    uint16_t zero_counter;
    /* an asynchronous zero-value request (serial: its ZERO_REPORT awaited
     * from the normal reads; scd_units_corr_poll) */
    int zop;                    /* 0 none, 1 awaiting a ZERO_REPORT */
    unsigned long zop_before;   /* zero_reports when it was sent */
    int64_t zop_deadline_ms;
    unsigned long frames_bad;
    int cap_on;
    int64_t last_lock_ms;       /* the last sample with the track LOCK bit */
    /* read batching (read_batch_ms): per fd unit, the last read, and until
     * when not to batch (a host-tagged sample was seen: its tag is the
     * receive time, which batching would make late) */
    int64_t last_read_ms[IO_MAX_UNITS], no_batch_until_ms[IO_MAX_UNITS];
    unsigned long host_tags_seen[IO_MAX_UNITS];
    long last_read_bytes[IO_MAX_UNITS];
    int64_t batch_due_ms;       /* the earliest batched unit's next read, 0 none */
    /* per unit: bad frames and Modbus failures already counted, and those
     * not yet in a log line (storms are summarised, not logged one by one) */
    unsigned long bad_seen[IO_MAX_UNITS], bad_unlogged[IO_MAX_UNITS];
    unsigned long mb_unlogged[IO_MAX_UNITS];
    double fault_logged[IO_MAX_UNITS];
    char mb_last[IO_MAX_UNITS][200];
    /* time not connected (selfcalctl status: units.down_s): per unit, the
     * state last noted, since when it has been down (monotonic s, 0 up),
     * and the time down in outages that are over */
    int noted_up[IO_MAX_UNITS];
    double down_since[IO_MAX_UNITS], down_total[IO_MAX_UNITS];
    /* time tags: refused so far (impossible, far from the host clock, far
     * from their neighbours), jumps and out-of-order drops counted, those
     * not yet in a log line, and when the last line was */
    unsigned long tag_seen[3], tag_unlogged[3], jumps_seen, order_seen, order_unlogged;
    double tag_logged;
    unsigned long mb_slow[IO_MAX_UNITS];
} L;

/* note unit i's link state after anything that may have changed it: a
 * loss starts its down time, a reopen ends it */
static void
link_note(int i)
{
    int up = L.port[i].up != 0;
    double now;
    if (up == L.noted_up[i])
        return;
    now = mono_s();
    if (up) {
        if (L.down_since[i] > 0.0)
            L.down_total[i] += now - L.down_since[i];
        L.down_since[i] = 0.0;
    } else {
        L.down_since[i] = now;
    }
    L.noted_up[i] = up;
}

static void
live_record(void *ctx, const io_record *r)
{
    scd_sample s;
    (void)ctx;
    if (!U.running) {  /* captured, decoded, but the core is not up yet */
        U.early++;
        return;
    }
    s.obs = r->obs;
    s.tracking = (r->status_angles & IO_ST_LOCK) != 0;
    if (s.tracking)
        L.last_lock_ms = io_port_now_ms();
    s.target = r->target;
    s.resync = (r->mflags & IO_MRG_RESYNC) != 0;
    U.samples++;
    U.fresh = 1;
    U.last_sample = mono_s();
    U.cb(U.ctx, &s);
}

/* the time-tag faults of the pipe so far: refused tags (impossible, far
 * from the host clock, far from their neighbours) counted and logged as
 * one summary line at most every FAULT_LOG_S, a confirmed jump of a
 * unit's clock logged at once (they are rare), samples out of order
 * counted as time_order */
static void
count_tag_faults(void)
{
    unsigned long now[3] = {0, 0, 0}, ord = L.pipe.merge.st.out_of_order;
    double t = mono_s();
    int i, k, any = 0;
    for (i = 0; i < L.n; i++) {
        now[0] += L.pipe.unit[i].st.tag_errors;
        now[1] += L.pipe.unit[i].st.tag_far_host;
    }
    now[2] = L.pipe.merge.st.tag_refused;
    for (k = 0; k < 3; k++) {
        L.tag_unlogged[k] += now[k] - L.tag_seen[k];
        L.tag_seen[k] = now[k];
        any |= L.tag_unlogged[k] != 0;
    }
    if (ord > L.order_seen) {
        scd_log_fault_count(SCD_F_TIME_ORDER, ord - L.order_seen);
        L.order_unlogged += ord - L.order_seen;
        L.order_seen = ord;
    }
    if (L.pipe.merge.st.tag_jumps > L.jumps_seen) {
        L.jumps_seen = L.pipe.merge.st.tag_jumps;
        scd_log(LOG_WARNING, "time tags jumped by %+.3f s and stayed there (%d samples in a "
               "row): accepted as the unit's new time (%lu jumps so far)",
               L.pipe.merge.st.last_jump_s, L.cfg.merge.jump_confirm, L.jumps_seen);
    }
    if ((!any && !L.order_unlogged) || t - L.tag_logged < FAULT_LOG_S)
        return;
    if (any)
        scd_log(LOG_WARNING, "%lu samples refused for their time tag: %lu impossible, %lu "
               "far from the host clock (tag.max_host_offset_s), %lu far from their "
               "neighbours (merge.max_jump_s; the order of the others kept)",
               L.tag_unlogged[0] + L.tag_unlogged[1] + L.tag_unlogged[2], L.tag_unlogged[0],
               L.tag_unlogged[1], L.tag_unlogged[2]);
    if (L.order_unlogged)
        scd_log(LOG_WARNING, "%lu samples dropped: not after the previous one of their stream",
               L.order_unlogged);
    L.tag_unlogged[0] = L.tag_unlogged[1] = L.tag_unlogged[2] = L.order_unlogged = 0;
    L.tag_logged = t;
}

/* the capture first (what was received, before anything can misread it),
 * then the decoding */
static void
live_bytes(int i, const uint8_t *b, long n, const io_stamp *rx)
{
    const io_unit_config *u = &L.cfg.unit[i];
    int type = L.port[i].ops->rec_type;
    if (L.cap_on)
        scd_capture_write(type, u->id, rx, b, (size_t)n);
    io_pipe_input(&L.pipe, u->id, type, b, (size_t)n, rx);
    count_tag_faults();
    /* a fixed year carries on across 1 January (io_tag.h): the captures
     * made from now on name the year their tags are in, so that each
     * replays alone as it was decoded live */
    if (L.cfg.year > 0 && L.pipe.tg.have_ref)
        L.cfg.year = L.pipe.tg.ref_year;
}

static int
is_modbus(int i)
{
    return L.port[i].ops->rec_type == IO_REC_MODBUS;
}

/* bad frame candidates of unit i so far (the lexer's counters; for
 * Modbus, the images the map refuses) */
static unsigned long
bad_frames(int i)
{
    io_pipe_unit *pu = io_pipe_unit_of(&L.pipe, L.cfg.unit[i].id);
    const io_lexer_stats *x;
    if (!pu)
        return 0;
    x = &pu->lx.st;
    return x->bad_crc + x->truncated + x->too_short + x->too_long + x->bad_length +
           x->bad_field + pu->st.decode_errors;
}

/* the storm-prone faults of unit i: counted at once (SCD_F_FRAME per bad
 * frame, SCD_F_MODBUS per failed or timed-out request), logged as one
 * summary line at most every FAULT_LOG_S */
static void
count_faults(int i, int mb_failed)
{
    unsigned long bad = bad_frames(i);
    double now = mono_s();
    if (bad > L.bad_seen[i]) {
        scd_log_fault_count(SCD_F_FRAME, bad - L.bad_seen[i]);
        L.bad_unlogged[i] += bad - L.bad_seen[i];
        L.bad_seen[i] = bad;
    }
    if (mb_failed) {
        scd_log_fault_count(SCD_F_MODBUS, 1);
        L.mb_unlogged[i]++;
        memcpy(L.mb_last[i], L.port[i].last_error, sizeof(L.mb_last[i]));
        L.mb_last[i][sizeof(L.mb_last[i]) - 1] = '\0';
    }
    if ((!L.bad_unlogged[i] && !L.mb_unlogged[i]) || now - L.fault_logged[i] < FAULT_LOG_S)
        return;
    if (L.bad_unlogged[i]) {
        io_pipe_unit *pu = io_pipe_unit_of(&L.pipe, L.cfg.unit[i].id);
        scd_log(LOG_WARNING, "unit %s: %lu bad frames (%lu garbage bytes so far): frames "
               "around them still decoded", L.cfg.unit[i].name, L.bad_unlogged[i],
               pu ? pu->lx.st.garbage : 0);
    }
    if (L.mb_unlogged[i])
        scd_log(LOG_WARNING, "unit %s: %lu Modbus requests failed or timed out (last: %s)",
               L.cfg.unit[i].name, L.mb_unlogged[i], L.mb_last[i]);
    L.bad_unlogged[i] = L.mb_unlogged[i] = 0;
    L.fault_logged[i] = now;
}

/* one read of unit i (timeout_ms: 0 after ppoll said readable) */
static long
live_read(int i, int timeout_ms)
{
    static uint8_t buf[LIVE_BUF];
    io_stamp rx;
    io_port *p = &L.port[i];
    int was_up = p->up;
    long r = io_port_read(p, buf, sizeof(buf), timeout_ms, &rx);
    if (r > 0)
        live_bytes(i, buf, r, &rx);
    else if (r == IO_PORT_EIO && was_up)
        scd_log_fault(SCD_F_PORT, "unit %s (%s): %s; reopening with backoff", L.cfg.unit[i].name,
                     p->path, p->last_error);
    else if (r == IO_PORT_ESLOW) {
        /* the wrapper closed the port: the reply's rest goes with the
         * connection; its backoff doubles while the unit stays slow, which
         * bounds these lines */
        L.mb_slow[i]++;
        scd_log(LOG_WARNING, "unit %s: %s; link slow: closed, reopening in %d ms (%lu slow "
               "replies so far, each a poll lost)", L.cfg.unit[i].name, p->last_error,
               p->slow_backoff_ms, L.mb_slow[i]);
    }
    /* a Modbus exception, garbled reply or reply timeout: the link stays
     * up (io_port_mb flushed what came late) and the next poll is due */
    count_faults(i, is_modbus(i) && was_up && (r == IO_PORT_EPROTO || r == IO_PORT_TIMEOUT));
    if (!was_up && p->up)
        scd_log(LOG_NOTICE, "unit %s: %s open%s", L.cfg.unit[i].name, p->path,
               p->st.opens > 1 ? " again" : "");
    link_note(i);
    return r;
}


static int
live_init(const scd_config *c)
{
    char e[256];
    int i;
    memset(&L, 0, sizeof(L));
    L.zero_unit = -1;
    io_config_init(&L.cfg);
    for (i = 0; i < c->n_io; i++)
        if (io_config_set(&L.cfg, c->io[i].key, c->io[i].value, e, sizeof(e)) < 0)
            return scd_log(LOG_ERR, "[io] %s: %s", c->io[i].key, e), -1;
    if (io_config_finish(&L.cfg, e, sizeof(e)) < 0 || L.cfg.n_units < 1)
        return scd_log(LOG_ERR, "[io]: %s", L.cfg.n_units < 1 ? "no unit" : e), -1;
    if (!L.cfg.have_station) {
        /* the capture's header carries the station ([station]), so that a
         * capture replays and cuts with its own position (selfcal-capture) */
        L.cfg.station[0] = c->lat_deg;
        L.cfg.station[1] = c->lon_deg;
        L.cfg.station[2] = c->h_m;
        L.cfg.have_station = 1;
    }
    if (io_pipe_init(&L.pipe, &L.cfg, U.use_lt ? &U.lt : NULL, live_record, NULL) < 0)
        return scd_log(LOG_ERR, "[io]: no unit"), -1;
    if (c->capture && scd_capture_init(c, &L.cfg) < 0)
        return -1;
    L.cap_on = c->capture;
    L.n = L.cfg.n_units;
    for (i = 0; i < L.n; i++) {
        const io_unit_config *u = &L.cfg.unit[i];
        io_port_init(&L.port[i], io_port_for(u), u->port, u->baud);
        L.port[i].map = &u->map;
        /* a Modbus reply, whole, within this: the loop's longest wait */
        L.port[i].reply_ms = io_unit_reply_ms(u);
        if (L.zero_unit < 0 && (u->protocol == IO_PROTO_FRAMES ||
                                ((u->protocol == IO_PROTO_MODBUS_TCP ||
                                  u->protocol == IO_PROTO_MODBUS_RTU) &&
                                 u->map.f[IO_MB_ZERO_RANGE].present)))
            L.zero_unit = i;
        /* a unit not there yet is not fatal: it is retried with backoff */
        if (io_port_open(&L.port[i]) != 0)
            scd_log_fault(SCD_F_PORT, "unit %s (%s): %s; retrying with backoff", u->name, u->port,
                         L.port[i].last_error);
        /* a unit not there at start-up is down from now */
        L.noted_up[i] = 1;
        link_note(i);
    }
    if (c->corr_backend == SCD_CORR_IO && L.zero_unit < 0)
        return scd_log(LOG_ERR, "[corrections] backend io: no [io] unit has zero registers"), -1;
    U.live = 1;
    scd_log(LOG_INFO, "%d live unit(s)", L.n);
    return 0;
}

static void
live_fini(void)
{
    int i;
    if (!U.live)
        return;
    /* the core is already down (scd_pass_fini ran): what the flush still
     * decodes is not fed to it */
    U.running = 0;
    io_pipe_finish(&L.pipe);
    for (i = 0; i < L.n; i++)
        io_port_close(&L.port[i]);
    if (L.cap_on)
        scd_capture_fini();
    L.cap_on = 0;
    U.live = 0;
}

/* unit i is read in batches now: its samples carry the unit's own time
 * tags (the receive stamp is not their time), it has sent samples, none
 * host-tagged for 10 s, its last read was under 1 KiB, and it was read
 * less than read_batch_ms ago */
static int
batch_wait(int i, int64_t now)
{
    const io_pipe_unit *pu = io_pipe_unit_of(&L.pipe, L.cfg.unit[i].id);
    int batch = U.conf->read_batch_ms;
    if (batch <= 0 || !L.cfg.unit[i].unit_time || !pu || pu->st.samples == 0)
        return 0;
    if (pu->st.host_tags != L.host_tags_seen[i]) {
        L.host_tags_seen[i] = pu->st.host_tags;
        L.no_batch_until_ms[i] = now + 10000;
    }
    /* a read of more than 1 KiB: the line is fast for the batch (a kernel
     * buffer filling up would hold the sender back): read at once */
    if (now < L.no_batch_until_ms[i] || now - L.last_read_ms[i] >= batch ||
        L.last_read_bytes[i] > 1024)
        return 0;
    if (!L.batch_due_ms || L.last_read_ms[i] + batch < L.batch_due_ms)
        L.batch_due_ms = L.last_read_ms[i] + batch;
    return 1;
}

static int
live_pollfds(struct pollfd *fds, int max)
{
    int i, fd;
    int64_t now = io_port_now_ms();
    L.n_fd = 0;
    L.batch_due_ms = 0;
    if (!U.live)
        return 0;
    for (i = 0; i < L.n && L.n_fd < max; i++) {
        if (is_modbus(i) || !L.port[i].up || (fd = L.port[i].ops->fd(&L.port[i])) < 0 ||
            batch_wait(i, now))
            continue;
        fds[L.n_fd].fd = fd;
        fds[L.n_fd].events = POLLIN;
        fds[L.n_fd].revents = 0;
        L.fd_unit[L.n_fd++] = i;
    }
    return L.n_fd;
}

static void
live_handle(const struct pollfd *fds, int n)
{
    int k, j;
    for (k = 0; k < n && k < L.n_fd; k++) {
        if (!fds[k].revents)
            continue;
        /* POLLHUP / POLLERR: the read fails and the port is reopened.  A
         * read that did not fill the buffer took all there was: the next
         * one would only say EAGAIN (a system call saved per wake-up) */
        L.last_read_ms[L.fd_unit[k]] = io_port_now_ms();
        L.last_read_bytes[L.fd_unit[k]] = 0;
        for (j = 0; j < LIVE_READS_PER_WAKE; j++) {
            long r = live_read(L.fd_unit[k], 0);
            if (r > 0)
                L.last_read_bytes[L.fd_unit[k]] += r;
            if (r <= 0 || r < LIVE_BUF || (fds[k].revents & (POLLHUP | POLLERR)))
                break;
        }
    }
}

static int
live_timeout_ms(void)
{
    int64_t now;
    int i, t = -1, d;
    if (!U.live)
        return -1;
    now = io_port_now_ms();
    if (L.batch_due_ms)
        t = L.batch_due_ms > now ? (int)(L.batch_due_ms - now) : 0;
    for (i = 0; i < L.n; i++) {
        if (is_modbus(i))
            d = L.next_poll_ms[i] > now ? (int)(L.next_poll_ms[i] - now) : 0;
        else if (!L.port[i].up)
            d = io_port_retry_in_ms(&L.port[i]);
        else
            continue;
        if (t < 0 || d < t)
            t = d;
    }
    return t;
}

/* a Modbus unit's poll period: poll_ms while the radar tracks (or did in
 * the last 2 s), idle_poll_ms otherwise (a pass is found within that;
 * polling a silent unit at the tracking rate cost ~2.5 % of a core) */
static int
poll_period_ms(int i, int64_t now)
{
    const io_unit_config *u = &L.cfg.unit[i];
    if (now - L.last_lock_ms < 2000 || u->idle_poll_ms <= u->poll_ms)
        return u->poll_ms;
    return u->idle_poll_ms;
}

static void
live_tick(void)
{
    int64_t now;
    int i;
    if (!U.live)
        return;
    now = io_port_now_ms();
    for (i = 0; i < L.n; i++) {
        io_port *p = &L.port[i];
        if (is_modbus(i)) {
            if (now < L.next_poll_ms[i])
                continue;
            L.next_poll_ms[i] = now + poll_period_ms(i, now);
            /* the whole reply within the port's reply_ms (unit.NAME.
             * reply_ms; not the poll period: a reply that came after a
             * short one would be taken for the next poll's) */
            (void)live_read(i, 0);
        } else if (!p->up && io_port_retry_in_ms(p) == 0) {
            if (io_port_open(p) == 0)
                scd_log(LOG_NOTICE, "unit %s: %s open again", L.cfg.unit[i].name, p->path);
            link_note(i);
        }
    }
}

/* the unit holding the zero values is open (a write now can be verified) */
static int
live_corr_ready(void)
{
    return L.zero_unit >= 0 && L.port[L.zero_unit].up;
}

/* the asynchronous forms: a request sent, its answer taken by
 * live_corr_poll from what the normal reads decode */
static int
live_zero_values(double c[SCD_NC], const double z[3], const double *pm)
{
    const double d2r = 3.14159265358979323846 / 180.0;
    int k;
    c[0] = z[0];
    c[1] = z[1] * d2r;
    c[2] = z[2] * d2r;
    c[3] = 0;
    for (k = 0; k < SCD_PM_N; k++)  /* deg, the range scale dimensionless */
        c[SC_WB_N + k] = pm ? (k == SCD_PM_RS ? pm[k] : pm[k] * d2r) : 0.0;
    return 0;
}

/* the pointing-model terms the unit holding the zero values has registers
 * for (Modbus pm_* fields): bit k for term k */
static unsigned
live_pm_mapped(void)
{
    int zu = L.zero_unit, k;
    unsigned m = 0;
    if (!U.live || zu < 0 || !is_modbus(zu))
        return 0;
    for (k = 0; k < SCD_PM_N; k++)
        if (L.cfg.unit[zu].map.f[IO_MB_PM_CA + k].present)
            m |= 1u << k;
    return m;
}

static int
live_corr_start(const double *cw)
{
    const double r2d = 180.0 / 3.14159265358979323846;
    double z[3], pm[SCD_PM_N];
    int zu = L.zero_unit, r, k;
    io_pipe_unit *pu;
    if (!U.live || zu < 0)
        return -1;
    if (cw) {                 /* the units' zero values: m, deg, deg */
        z[0] = cw[0];
        z[1] = cw[1] * r2d;
        z[2] = cw[2] * r2d;
        if (cw[3] != 0)
            scd_log(LOG_WARNING, "unit %s has no time-tag zero: %+.3g s not written",
                   L.cfg.unit[zu].name, cw[3]);
        for (k = 0; k < SCD_PM_N; k++) {
            pm[k] = k == SCD_PM_RS ? cw[SC_WB_N + k] : cw[SC_WB_N + k] * r2d;
            if (pm[k] != 0 && !(live_pm_mapped() & (1u << k)))
                scd_log(LOG_WARNING, "unit %s has no register for pointing term %d: not "
                       "written", L.cfg.unit[zu].name, k);
        }
    }
    if (is_modbus(zu)) {      /* bounded requests now; the read-back in poll */
        if (!cw)
            return 1;
        if ((r = io_mb_write_zero(&L.port[zu], z)) != 0 ||
            (live_pm_mapped() && (r = io_mb_write_pm(&L.port[zu], pm)) != 0)) {
            scd_log_fault(SCD_F_PORT, "unit %s: zero values not written (%d): %s",
                         L.cfg.unit[zu].name, r, L.port[zu].last_error);
            return -1;
        }
        return 1;
    }
    if (!(pu = io_pipe_unit_of(&L.pipe, L.cfg.unit[zu].id)))
        return -1;
    if (!cw && pu->have_zero)  /* the unit reports its zeros: known now */
        return 0;
    L.zop_before = pu->st.zero_reports;
    if (cw) {
        r = io_frames_write_zero(&L.port[zu], z, L.zero_counter++);
    } else {
        io_frame f;
        uint8_t b[IO_FRAME_MAX];
        int len;
        memset(&f, 0, sizeof(f));
        f.type = IO_FT_ZERO_QUERY;
        f.counter = L.zero_counter++;
        len = io_frame_encode(&f, b, sizeof(b));
        r = len > 0 && io_port_write(&L.port[zu], b, (size_t)len, 200) == len ? 0 : -1;
    }
    if (r != 0) {
        scd_log_fault(SCD_F_PORT, "unit %s: %s not sent: %s", L.cfg.unit[zu].name,
                     cw ? "ZERO_SET" : "ZERO_QUERY", L.port[zu].last_error);
        return -1;
    }
    L.zop = 1;
    L.zop_deadline_ms = io_port_now_ms() + (int64_t)(U.conf->wb_readback_s * 1000.0);
    return 1;
}

static int
live_corr_poll(double c[SCD_NC])
{
    double z[3], pm[SCD_PM_N];
    int zu = L.zero_unit, r;
    io_pipe_unit *pu;
    if (!U.live || zu < 0)
        return -1;
    if (is_modbus(zu)) {
        if ((r = io_mb_read_zero(&L.port[zu], z)) != 0 ||
            (r = io_mb_read_pm(&L.port[zu], pm)) != 0) {
            scd_log_fault(SCD_F_PORT, "unit %s: zero registers not read (%d): %s",
                         L.cfg.unit[zu].name, r, L.port[zu].last_error);
            return -1;
        }
        return live_zero_values(c, z, pm);
    }
    if (!(pu = io_pipe_unit_of(&L.pipe, L.cfg.unit[zu].id)))
        return -1;
    if (!L.zop)
        return pu->have_zero ? live_zero_values(c, pu->zero, NULL) : -1;
    if (pu->st.zero_reports > L.zop_before) {
        L.zop = 0;
        return live_zero_values(c, pu->zero, NULL);
    }
    if (io_port_now_ms() < L.zop_deadline_ms)
        return 1;
    L.zop = 0;
    scd_log_fault(SCD_F_PORT, "unit %s: no ZERO_REPORT within %.1f s ([writeback] "
                 "readback_timeout_s)", L.cfg.unit[zu].name, U.conf->wb_readback_s);
    return -1;
}

static void
live_health(scd_units_health *h)
{
    int i, up = 0;
    size_t off = 0;
    unsigned long bad = 0;
    if (!U.live)
        return;
    h->live = 1;
    h->n_units = L.n;
    h->time_sync = -1;
    for (i = 0; i < L.n; i++) {
        io_pipe_unit *pu = io_pipe_unit_of(&L.pipe, L.cfg.unit[i].id);
        link_note(i);
        h->down_s += L.down_total[i] + (L.down_since[i] > 0.0 ? mono_s() - L.down_since[i] : 0.0);
        up += L.port[i].up;
        h->reopen += L.port[i].st.opens > 0 ? L.port[i].st.opens - 1 : 0;
        h->mb_slow += L.mb_slow[i];
        h->slow |= L.port[i].slow_backoff_ms > 0;
        if (pu) {
            bad += pu->lx.st.bad_crc + pu->lx.st.truncated + pu->st.decode_errors;
            if (pu->st.samples)
                h->time_sync = (pu->st.host_tags == 0) ? 1 : (h->time_sync == 1 ? 1 : 0);
        }
        if (off < sizeof(h->text))
            off += (size_t)snprintf(h->text + off, sizeof(h->text) - off, "%s%s %s %s%s%s",
                                    i ? "; " : "", L.cfg.unit[i].name,
                                    io_protocol_names[L.cfg.unit[i].protocol], L.port[i].path,
                                    L.port[i].slow_backoff_ms > 0 ? " SLOW" : "",
                                    L.port[i].up ? " up" : " DOWN");
    }
    h->tag_refused = L.tag_seen[0] + L.tag_seen[1] + L.tag_seen[2];
    h->tag_jumps = L.jumps_seen;
    h->last_jump_s = L.pipe.merge.st.last_jump_s;
    h->frames_bad = bad;
    h->link_up = up == L.n;
}

#else /* no unit I/O layer: scd_units_check_conf has refused [io] already */

static int live_init(const scd_config *c) { (void)c; return scd_log(LOG_ERR, "built without the unit I/O layer"), -1; }
static void live_fini(void) {}
static int live_pollfds(struct pollfd *f, int m) { (void)f; (void)m; return 0; }
static void live_handle(const struct pollfd *f, int n) { (void)f; (void)n; }
static int live_timeout_ms(void) { return -1; }
static void live_tick(void) {}
static int live_corr_ready(void) { return 0; }
static int live_corr_start(const double *c) { (void)c; return -1; }
static int live_corr_poll(double c[SCD_NC]) { (void)c; return -1; }
static unsigned live_pm_mapped(void) { return 0; }
static void live_health(scd_units_health *h) { (void)h; }

#endif


int
scd_units_check_conf(const scd_config *c, const char *name, char *msg, size_t n, int *line)
{
#ifdef SELFCAL_HAVE_IO
    static io_config io;  /* large; checked on the main thread only */
    char e[256];
    int i;
    io_config_init(&io);
    for (i = 0; i < c->n_io; i++)
        if (io_config_set(&io, c->io[i].key, c->io[i].value, e, sizeof(e)) < 0) {
            snprintf(msg, n, "[io] %s: %s", c->io[i].key, e);
            *line = c->io[i].line;
            return -1;
        }
    if (c->n_io > 0 && io_config_finish(&io, e, sizeof(e)) < 0) {
        snprintf(msg, n, "[io]: %s", e);
        *line = c->io[c->n_io - 1].line;
        return -1;
    }
#else
    if (c->n_io > 0) {
        snprintf(msg, n, "[io] %s: this selfcald was built without the unit I/O layer",
                 c->io[0].key);
        *line = c->io[0].line;
        return -1;
    }
#endif
    (void)name;
    return 0;
}

static int
split_corr_path(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash || slash == path || (size_t)(slash - path) >= sizeof(U.corr_dir) ||
        strlen(slash + 1) >= sizeof(U.corr_name) || !slash[1])
        return -1;
    memcpy(U.corr_dir, path, (size_t)(slash - path));
    U.corr_dir[slash - path] = '\0';
    snprintf(U.corr_name, sizeof(U.corr_name), "%s", slash + 1);
    return 0;
}

int
scd_units_init(const scd_config *c, scd_sample_cb cb, void *ctx)
{
    char msg[512];
    int st;
    memset(&U, 0, sizeof(U));
    U.conf = c;
    U.cb = cb;
    U.ctx = ctx;
    obsfile_data_init(&U.d);
    st = leapfile_load(c->leap_seconds, leapfile_today_mjd(), &U.lt, &U.use_lt, msg,
                       sizeof(msg));
    if (st == LEAPFILE_ERROR) {
        scd_log(LOG_ERR, "%s", msg);
        return -1;
    }
    if (msg[0])
        scd_log(LOG_WARNING, "%s", msg);
    if (c->corr_backend == SCD_CORR_FILE && split_corr_path(c->corr_file) < 0) {
        scd_log(LOG_ERR, "[corrections] file %s: not a usable path", c->corr_file);
        return -1;
    }
    if (c->corr_backend == SCD_CORR_IO || c->n_io > 0)
        return live_init(c);
    return 0;
}

void
scd_units_conf(const scd_config *c)
{
    U.conf = c;
}

void
scd_units_fini(void)
{
    int i;
    live_fini();
    obsfile_free(&U.d);
    for (i = 0; i < U.n_files; i++)
        free(U.files[i]);
    U.n_files = 0;
}

int
scd_units_pollfds(struct pollfd *fds, int max)
{
    if (!U.running && U.live && U.early)
        scd_log(LOG_NOTICE, "%lu samples received during start-up (captured, not used for "
               "pass detection)", U.early);
    U.running = 1;
    return live_pollfds(fds, max);
}

void
scd_units_handle(const struct pollfd *fds, int n)
{
    live_handle(fds, n);
}

int
scd_units_timeout_ms(void)
{
    return live_timeout_ms();
}

void
scd_units_tick(void)
{
    live_tick();
}

int
scd_units_went_quiet(void)
{
    double now;
    if (!U.live || !U.fresh)
        return 0;
    now = mono_s();
    if (now - U.last_sample < U.conf->pass.max_gap_s)
        return 0;
    U.fresh = 0;
    return 1;
}

/* ---- replay ------------------------------------------------------------- */

int
scd_units_replay_add(const char *path)
{
    if (U.n_files >= MAX_REPLAY || !(U.files[U.n_files] = strdup(path)))
        return -1;
    U.n_files++;
    return 0;
}

static int
replay_open(void)
{
    obsfile_error err;
    if (obsfile_read(U.files[U.cur_file], U.use_lt ? &U.lt : NULL, &U.d, &err) < 0) {
        scd_log(LOG_ERR, "replay: %s", err.msg);
        return -1;
    }
    U.pos = 0;
    U.loaded = 1;
    scd_log(LOG_INFO, "replay: %s: %zu observations", U.files[U.cur_file], U.d.n);
    return 0;
}

static int file_read_corr(double c[SCD_NC]);

int
scd_units_replay_step(long max)
{
    double c[SCD_NC] = {0};
    long k;
    if (U.cur_file >= U.n_files)
        return -1;
    if (!U.loaded && replay_open() < 0) {
        U.cur_file++;
        return 0;
    }
    /* the corrections the "unit" holds now are applied as a unit would */
    if (U.conf->corr_backend == SCD_CORR_FILE && file_read_corr(c) < 0)
        memset(c, 0, sizeof(c));
    for (k = 0; k < max && U.pos < U.d.n; k++, U.pos++) {
        scd_sample s;
        s.obs = U.d.obs[U.pos];
        s.obs.range_m += c[0];
        s.obs.az_rad = fmod(s.obs.az_rad + c[1] + 2 * 3.14159265358979323846,
                            2 * 3.14159265358979323846);
        s.obs.el_rad += c[2];
        s.obs.t = sc_time_add(s.obs.t, c[3]);
        s.tracking = 1;
        s.target = U.cur_file;  /* each file is another satellite */
        s.resync = 0;
        U.samples++;
        U.cb(U.ctx, &s);
    }
    if (U.pos < U.d.n)
        return 1;
    U.loaded = 0;
    U.cur_file++;
    return 0;
}

/* ---- corrections -------------------------------------------------------- */

/* the corrections backend "file": a small text file replaced atomically */
static int
file_read_corr(double c[SCD_NC])
{
    char path[512];
    FILE *f;
    double v[SC_WB_N];
    int got;
    if (U.conf->corr_backend != SCD_CORR_FILE)
        return -1;
    snprintf(path, sizeof(path), "%s/%s", U.corr_dir, U.corr_name);
    if (!(f = fopen(path, "r"))) {
        if (errno == ENOENT) {  /* a unit fresh from the factory: zeros */
            memset(c, 0, SCD_NC * sizeof(*c));
            return 0;
        }
        scd_log_fault(SCD_F_PORT, "corrections: %s: %s", path, strerror(errno));
        return -1;
    }
    got = fscanf(f, "range_m = %lg\nazimuth_rad = %lg\nelevation_rad = %lg\ntime_s = %lg",
                 &v[0], &v[1], &v[2], &v[3]);
    fclose(f);
    if (got != 4 || !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]) || !isfinite(v[3])) {
        scd_log_fault(SCD_F_PORT, "corrections: %s: unreadable registers", path);
        return -1;
    }
    memset(c, 0, SCD_NC * sizeof(*c));  /* the file holds no pointing terms */
    memcpy(c, v, sizeof(v));
    return 0;
}

int
scd_units_corr_ready(void)
{
    return U.conf->corr_backend == SCD_CORR_IO ? live_corr_ready() : 1;
}

static int
file_write_corr(const double c[SCD_NC])
{
    char text[256];
    int n, st;
    if (U.conf->corr_backend != SCD_CORR_FILE)
        return -1;
    n = snprintf(text, sizeof(text), "range_m = %.17g\nazimuth_rad = %.17g\n"
                 "elevation_rad = %.17g\ntime_s = %.17g\n", c[0], c[1], c[2], c[3]);
    st = scd_state_write_atomic(U.corr_dir, U.corr_name, text, (size_t)n);
    if (st < 0) {
        scd_log_fault(st == -ENOSPC ? SCD_F_DISK_FULL : SCD_F_PORT, "corrections: write %s/%s: %s",
                     U.corr_dir, U.corr_name, strerror(-st));
        return -1;
    }
    return 0;
}

int
scd_units_corr_start(const double *c)
{
    if (U.conf->corr_backend == SCD_CORR_IO)
        return live_corr_start(c);
    if (U.conf->corr_backend != SCD_CORR_FILE)
        return -1;
    if (!c)
        return 0;     /* a file is read at once */
    return file_write_corr(c) < 0 ? -1 : 1;   /* read back in poll */
}

unsigned
scd_units_pm_mapped(void)
{
    /* asked by the status too, which may come before the units are set up */
    return U.conf && U.conf->corr_backend == SCD_CORR_IO ? live_pm_mapped() : 0;
}

int
scd_units_corr_poll(double c[SCD_NC])
{
    if (U.conf->corr_backend == SCD_CORR_IO)
        return live_corr_poll(c);
    return file_read_corr(c);
}

void
scd_units_get_health(scd_units_health *h)
{
    memset(h, 0, sizeof(*h));
    h->live = 0;
    h->samples = U.samples;
    h->link_up = 1;
    h->time_sync = -1;
    snprintf(h->text, sizeof(h->text), "%s", U.n_files ? "replay" : "no live units");
    live_health(h);
}
