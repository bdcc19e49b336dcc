/*
 * scd_met.c - the meteorological sensor and what each pass uses
 * (scd_met.h).  The serial sensor is read when its descriptor is
 * readable (no wait); a Modbus sensor is polled from the tick, one
 * request bounded by reply_ms.
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_met.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "io_config.h"
#include "io_met.h"
#include "io_port.h"
#include "scd_log.h"

#define MET_REPLY_MS 1000

static const char *const source_names[4] = {"none", "serial", "modbus-tcp", "modbus-rtu"};
static const char *const fallback_names[3] = {"refuse", "fixed", "last"};
static const char *const used_names[SCD_MET_N] = {
    "refraction off", "sensor", "sensor (reading before the pass)", "configured",
    "standard atmosphere (not configured)", "stale: configured values",
    "stale: last reading", "stale: refused"};

static struct {
    int on;                    /* a sensor configured */
    int src, fallback, refr_enable;
    unsigned given;
    double max_age_s, poll_s;
    sc_refr_atmos conf;        /* the [refraction] values (or standard) */
    io_port port;
    io_met_map map;
    io_met_line line;
    int port_was_up, port_failed;
    double next_poll;
    /* readings */
    int have;
    io_met_values last;
    double last_t;             /* monotonic s */
    double sum[3];
    int n_pass;
    unsigned long readings, bad, port_failures, stale_passes;
    int bad_run;               /* garbage since the last good line */
    int stale_said;
    int last_pass_source;
    double t_start;            /* monotonic s at start-up */
    char last_error[200];
} S;

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
take_conf(const scd_config *c)
{
    S.fallback = c->met_fallback;
    S.max_age_s = c->met_max_age_s;
    S.poll_s = c->met_poll_s;
    S.conf = c->prep.prep.refr.atmos;
    S.given = c->refr_given;
    S.refr_enable = c->prep_enable && c->prep.prep.refr.enable;
}

static void
say_conf(void)
{
    if (!S.refr_enable) {
        scd_log(LOG_INFO, "met: refraction off, no meteorology used");
        return;
    }
    if (!S.on && S.given != SCD_REFR_GIVEN_ALL) {
        /* ISO 2533 troposphere: what the pressure would be at the height */
        double h = S.conf.station_h_m;
        double p_h = 1013.25 * pow((288.15 - 0.0065 * h) / 288.15, 5.25588);
        scd_log(LOG_WARNING, "met: no sensor ([met] source = none) and [refraction] pressure_hpa, "
                "temperature_c, rh_percent not all given: the refraction uses %.2f hPa, %.1f C, "
                "%.0f %% (the sea-level standard atmosphere for those not given); at the "
                "station's %.0f m the standard pressure is %.1f hPa, and the bending scales "
                "with it: configure a [met] sensor or the site's values", S.conf.pressure_hpa,
                S.conf.temperature_k - 273.15, S.conf.rh_percent, h, p_h);
        return;
    }
    if (!S.on) {
        scd_log(LOG_INFO, "met: no sensor: the configured %.1f hPa, %.1f C, %.0f %% for every pass",
                S.conf.pressure_hpa, S.conf.temperature_k - 273.15, S.conf.rh_percent);
        return;
    }
    scd_log(LOG_INFO, "met: %s sensor on %s, stale after %.0f s, fallback %s", source_names[S.src],
            S.port.path, S.max_age_s, fallback_names[S.fallback]);
}

int
scd_met_init(const scd_config *c)
{
    io_unit_config u;
    memset(&S, 0, sizeof(S));
    S.last_pass_source = -1;
    S.t_start = mono_s();
    S.src = c->met_source;
    S.on = S.src != SCD_MET_SRC_NONE;
    take_conf(c);
    io_met_line_init(&S.line);
    if (S.on) {
        memset(&u, 0, sizeof(u));
        u.protocol = S.src == SCD_MET_SRC_MBTCP   ? IO_PROTO_MODBUS_TCP
                     : S.src == SCD_MET_SRC_MBRTU ? IO_PROTO_MODBUS_RTU
                                                  : IO_PROTO_FRAMES;
        snprintf(u.port, sizeof(u.port), "%s", c->met_port);
        u.baud = c->met_baud;
        io_port_init(&S.port, io_port_for(&u), c->met_port, c->met_baud);
        S.map = c->met_map;
        S.port.map = &S.map.poll;
        S.port.reply_ms = MET_REPLY_MS;
        S.port.backoff_max_ms = 10000;
        if (io_port_open(&S.port) != 0) {
            S.port_failed = 1;
            S.port_failures++;
            snprintf(S.last_error, sizeof(S.last_error), "%s", S.port.last_error);
            scd_log_fault(SCD_F_MET, "met: sensor port %s not open (%s): retrying; passes meanwhile "
                          "take the fallback (%s)", c->met_port, S.port.last_error,
                          fallback_names[S.fallback]);
        }
    }
    say_conf();
    return 0;
}

void
scd_met_fini(void)
{
    if (S.on)
        io_port_close(&S.port);
    S.on = 0;
}

void
scd_met_conf(const scd_config *c)
{
    take_conf(c);
    say_conf();
}

static void
got_reading(const io_met_values *v)
{
    double t = mono_s();
    if (S.stale_said)
        scd_log(LOG_NOTICE, "met: readings again (%.1f hPa, %.1f C, %.0f %%) after %.0f s",
                v->p_hpa, v->t_c, v->rh_percent, S.have ? t - S.last_t : 0.0);
    if (S.bad_run)
        scd_log(LOG_NOTICE, "met: good readings again after %d bad", S.bad_run);
    S.stale_said = 0;
    S.bad_run = 0;
    S.have = 1;
    S.last = *v;
    S.last_t = t;
    S.readings++;
    S.sum[0] += v->p_hpa;
    S.sum[1] += v->t_c;
    S.sum[2] += v->rh_percent;
    S.n_pass++;
}

static void
got_bad(const char *why)
{
    S.bad++;
    snprintf(S.last_error, sizeof(S.last_error), "%s", why);
    if (S.bad_run++ == 0)
        scd_log_fault(SCD_F_MET, "met: bad reading from the sensor (%s); counted, not used", why);
}

static void
port_down(void)
{
    if (S.port_was_up || !S.port_failed) {
        S.port_failures++;
        snprintf(S.last_error, sizeof(S.last_error), "%s", S.port.last_error);
        scd_log_fault(SCD_F_MET, "met: sensor port %s lost (%s): reopening", S.port.path,
                      S.port.last_error);
    }
    S.port_was_up = 0;
    S.port_failed = 1;
}

int
scd_met_pollfds(struct pollfd *fds, int max)
{
    int fd;
    if (!S.on || S.src != SCD_MET_SRC_SERIAL || max < 1 || !S.port.up)
        return 0;
    if ((fd = S.port.ops->fd(&S.port)) < 0)
        return 0;
    fds[0].fd = fd;
    fds[0].events = POLLIN;
    fds[0].revents = 0;
    return 1;
}

void
scd_met_handle(const struct pollfd *fds, int n)
{
    uint8_t buf[512];
    io_stamp rx;
    io_met_values v;
    const char *line;
    char why[160];
    long got, i;
    int r;
    if (n < 1 || !fds[0].revents)
        return;
    got = io_port_read(&S.port, buf, sizeof(buf), 0, &rx);
    if (got < 0) {
        port_down();
        return;
    }
    S.port_was_up = 1;
    S.port_failed = 0;
    for (i = 0; i < got; i++) {
        r = io_met_line_feed(&S.line, buf[i], &line);
        if (r < 0) {
            got_bad("an over-long line or a NUL byte");
        } else if (r > 0) {
            r = io_met_parse_nmea(line, &v, why, sizeof(why));
            if (r > 0)
                got_reading(&v);
            else if (r < 0)
                got_bad(why);
        }
    }
}

int
scd_met_timeout_ms(void)
{
    double dt;
    if (!S.on)
        return -1;
    if (!S.port.up)
        return io_port_retry_in_ms(&S.port) + 1;
    if (S.src == SCD_MET_SRC_SERIAL)
        return -1;
    dt = S.next_poll - mono_s();
    return dt <= 0 ? 0 : (int)(dt * 1000.0) + 1;
}

static void
poll_modbus(void)
{
    uint8_t img[IO_MB_IMAGE_MAX];
    io_stamp rx;
    io_met_values v;
    char why[160];
    long got = io_port_read(&S.port, img, sizeof(img), 0, &rx);
    if (got == IO_PORT_EPROTO) {
        got_bad("an exception or malformed Modbus reply");
        return;
    }
    if (got <= 0) {
        port_down();
        return;
    }
    S.port_was_up = 1;
    S.port_failed = 0;
    if (io_met_decode(&S.map, img, (size_t)got, &v, why, sizeof(why)) < 0)
        got_bad(why);
    else
        got_reading(&v);
}

void
scd_met_tick(void)
{
    double t;
    if (!S.on)
        return;
    t = mono_s();
    if (!S.port.up && io_port_retry_in_ms(&S.port) == 0) {
        if (io_port_open(&S.port) == 0) {
            scd_log(LOG_NOTICE, "met: sensor port %s open", S.port.path);
            S.port_failed = 0;
            S.port_was_up = 1;
            S.next_poll = t;
        } else if (!S.port_failed) {
            port_down();
        }
    }
    if (S.port.up && S.src != SCD_MET_SRC_SERIAL && t >= S.next_poll) {
        S.next_poll = t + S.poll_s;
        poll_modbus();
    }
    /* said once when the sensor goes quiet (not only at a pass end) */
    if (S.refr_enable && !S.stale_said && t - (S.have ? S.last_t : S.t_start) > S.max_age_s) {
        S.stale_said = 1;
        scd_log_fault(SCD_F_MET, "met: no good reading for %.0f s (more than max_age_s %.0f)%s: "
                      "passes take the fallback (%s) until it reads again",
                      t - (S.have ? S.last_t : S.t_start), S.max_age_s,
                      S.have ? "" : " since start-up", fallback_names[S.fallback]);
    }
}

void
scd_met_pass_begin(void)
{
    S.sum[0] = S.sum[1] = S.sum[2] = 0;
    S.n_pass = 0;
}

static void
from_conf(scd_met_used *u)
{
    u->p_hpa = S.conf.pressure_hpa;
    u->t_c = S.conf.temperature_k - 273.15;
    u->rh_percent = S.conf.rh_percent;
}

void
scd_met_for_pass(scd_met_used *u)
{
    double t = mono_s();
    memset(u, 0, sizeof(*u));
    u->age_s = -1;
    if (!S.refr_enable) {
        u->source = SCD_MET_OFF;
        from_conf(u);
    } else if (!S.on) {
        u->source = S.given == SCD_REFR_GIVEN_ALL ? SCD_MET_CONFIGURED : SCD_MET_STANDARD;
        from_conf(u);
    } else if (S.have && t - S.last_t <= S.max_age_s) {
        u->age_s = t - S.last_t;
        if (S.n_pass > 0) {
            u->source = SCD_MET_SENSOR;
            u->n = S.n_pass;
            u->p_hpa = S.sum[0] / S.n_pass;
            u->t_c = S.sum[1] / S.n_pass;
            u->rh_percent = S.sum[2] / S.n_pass;
        } else {
            u->source = SCD_MET_RECENT;
            u->n = 1;
            u->p_hpa = S.last.p_hpa;
            u->t_c = S.last.t_c;
            u->rh_percent = S.last.rh_percent;
        }
    } else {
        u->age_s = S.have ? t - S.last_t : -1;
        if (S.fallback == SCD_MET_FB_LAST && S.have) {
            u->source = SCD_MET_STALE_LAST;
            u->n = 1;
            u->p_hpa = S.last.p_hpa;
            u->t_c = S.last.t_c;
            u->rh_percent = S.last.rh_percent;
        } else {
            u->source = S.fallback == SCD_MET_FB_FIXED ? SCD_MET_STALE_FIXED : SCD_MET_STALE_REFUSED;
            from_conf(u);
        }
        S.stale_passes++;
        scd_log_fault(SCD_F_MET, "met: the pass ends with stale meteorology (%s): %s%s",
                      S.have ? "no reading within max_age_s" : "no reading yet",
                      used_names[u->source],
                      u->source == SCD_MET_STALE_REFUSED ? ", the pass is kept out of the fusion "
                                                           "and the campaign" : "");
    }
    S.last_pass_source = u->source;
    scd_met_pass_begin();
}

void
scd_met_apply(const scd_met_used *u, sc_refr_atmos *a)
{
    if (u->source == SCD_MET_OFF)
        return;
    a->pressure_hpa = u->p_hpa;
    a->temperature_k = u->t_c + 273.15;
    a->rh_percent = u->rh_percent;
}

int
scd_met_is_stale(int source)
{
    return source >= SCD_MET_STALE_FIXED && source < SCD_MET_N;
}

const char *
scd_met_source_text(int source)
{
    return source >= 0 && source < SCD_MET_N ? used_names[source] : "unknown";
}

void
scd_met_status_get(scd_met_status *s)
{
    double t = mono_s();
    memset(s, 0, sizeof(*s));
    s->source = source_names[S.src >= 0 && S.src < 4 ? S.src : 0];
    s->port = S.on ? S.port.path : "";
    s->fallback = fallback_names[S.fallback >= 0 && S.fallback < 3 ? S.fallback : 0];
    s->port_up = S.on && S.port.up;
    s->have = S.have;
    s->p_hpa = S.have ? S.last.p_hpa : NAN;
    s->t_c = S.have ? S.last.t_c : NAN;
    s->rh_percent = S.have ? S.last.rh_percent : NAN;
    s->age_s = S.have ? t - S.last_t : NAN;
    s->max_age_s = S.max_age_s;
    s->readings = S.readings;
    s->bad = S.bad;
    s->port_failures = S.port_failures;
    s->stale_passes = S.stale_passes;
    s->last_pass_source = S.last_pass_source;
    snprintf(s->last_error, sizeof(s->last_error), "%s", S.last_error);
    if (!S.refr_enable)
        s->state = "refraction off";
    else if (!S.on)
        s->state = S.given == SCD_REFR_GIVEN_ALL ? "configured" : "standard atmosphere";
    else if (!S.have)
        s->state = "no reading yet";
    else
        s->state = t - S.last_t <= S.max_age_s ? "fresh" : "stale";
}
