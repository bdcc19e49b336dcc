/*
 * io_config.c - the unit I/O configuration from "key = value" lines
 * (io_config.h).
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "io_err.h"
#include "io_config.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

const char *const io_protocol_names[4] = {"frames", "modbus-tcp", "modbus-rtu", "zda"};


void
io_config_init(io_config *c)
{
    memset(c, 0, sizeof *c);
    c->max_host_offset_s = -1.0;
    io_merge_defaults(&c->merge);
}

int
io_unit_reply_ms(const io_unit_config *u)
{
    int ms = u->poll_ms * IO_REPLY_PER_POLL;
    if (u->reply_ms > 0)
        return u->reply_ms;
    return ms < IO_REPLY_MIN_MS ? IO_REPLY_MIN_MS : ms > IO_REPLY_MAX_MS ? IO_REPLY_MAX_MS : ms;
}

static int
get_double(const char *v, double lo, double hi, double *x, char *err, size_t n)
{
    double y = 0.0;
    /* decimal notation only (selfcal/parse.h): no "0x28", "inf", "nan" */
    if (sc_parse_decimal_all(v, &y) != SC_OK || y < lo || y > hi) {
        io_fail(err, n, "'%s': expected a number in [%g, %g] (decimal notation)", v, lo, hi);
        return -1;
    }
    *x = y;
    return 0;
}

static int
get_int(const char *v, long lo, long hi, int *x, char *err, size_t n)
{
    char *end;
    long y;
    errno = 0;
    y = strtol(v, &end, 10);
    while (*end && isspace((unsigned char)*end))
        end++;
    if (end == v || *end || errno || y < lo || y > hi)
        return io_fail(err, n, "'%s': expected an integer in [%ld, %ld]", v, lo, hi);
    *x = (int)y;
    return 0;
}

static int
get_bool(const char *v, int *x, char *err, size_t n)
{
    if (!strcmp(v, "yes") || !strcmp(v, "true") || !strcmp(v, "1"))
        return (*x = 1), 0;
    if (!strcmp(v, "no") || !strcmp(v, "false") || !strcmp(v, "0"))
        return (*x = 0), 0;
    return io_fail(err, n, "'%s': expected yes or no", v);
}

static int
get_text(const char *v, char *dst, size_t cap, char *err, size_t n)
{
    size_t len = strlen(v);
    if (len == 0 || len >= cap || strchr(v, '\n'))
        return io_fail(err, n, "'%s': expected 1..%zu characters on one line", v, cap - 1);
    memcpy(dst, v, len + 1);
    return 0;
}

static io_unit_config *
unit_named(io_config *c, const char *name, size_t len, char *err, size_t n)
{
    int i;
    io_unit_config *u;
    size_t k;
    if (len == 0 || len >= IO_NAME_MAX) {
        io_fail(err, n, "unit name of %zu characters (1..%d)", len, IO_NAME_MAX - 1);
        return NULL;
    }
    for (k = 0; k < len; k++)
        if (!isalnum((unsigned char)name[k]) && name[k] != '_' && name[k] != '-') {
            io_fail(err, n, "unit name: only letters, digits, '_' and '-'");
            return NULL;
        }
    for (i = 0; i < c->n_units; i++)
        if (strlen(c->unit[i].name) == len && !memcmp(c->unit[i].name, name, len))
            return &c->unit[i];
    if (c->n_units == IO_MAX_UNITS) {
        io_fail(err, n, "more than %d units", IO_MAX_UNITS);
        return NULL;
    }
    u = &c->unit[c->n_units++];
    memset(u, 0, sizeof *u);
    memcpy(u->name, name, len);
    u->name[len] = '\0';
    u->baud = 115200;
    u->unit_time = 1;
    u->poll_ms = 100;
    u->idle_poll_ms = IO_IDLE_POLL_MS;
    io_mb_map_clear(&u->map);
    return u;
}

static int
unit_set(io_unit_config *u, const char *k, const char *v, char *err, size_t n)
{
    int i;
    if (!strcmp(k, "id"))
        return get_int(v, 1, 255, &u->id, err, n);
    if (!strcmp(k, "protocol")) {
        for (i = 0; i < 4; i++)
            if (!strcmp(v, io_protocol_names[i]))
                return (u->protocol = i), 0;
        return io_fail(err, n, "protocol '%s': expected frames, modbus-tcp, modbus-rtu or zda", v);
    }
    if (!strcmp(k, "port"))
        return get_text(v, u->port, sizeof u->port, err, n);
    if (!strcmp(k, "baud"))
        return get_int(v, 50, 4000000, &u->baud, err, n);
    if (!strcmp(k, "latency_s")) {
        double x;
        if (get_double(v, -1.0, 10.0, &x, err, n) < 0)
            return -1;
        return (u->latency_s = x), 0;
    }
    if (!strcmp(k, "unit_time"))
        return get_bool(v, &u->unit_time, err, n);
    if (!strcmp(k, "poll_ms"))
        return get_int(v, 1, 60000, &u->poll_ms, err, n);
    if (!strcmp(k, "idle_poll_ms"))
        return get_int(v, 1, 60000, &u->idle_poll_ms, err, n);
    if (!strcmp(k, "reply_ms")) {
        if (!strcmp(v, "auto"))
            return (u->reply_ms = 0), 0;
        return get_int(v, 10, 10000, &u->reply_ms, err, n);
    }
    if (!strncmp(k, "map.", 4)) {
        u->map_set = 1;
        return io_mb_map_set(&u->map, k + 4, v, err, n);
    }
    return io_fail(err, n, "unknown unit key '%s'", k);
}

int
io_config_set(io_config *c, const char *key, const char *v, char *err, size_t n)
{
    if (!strcmp(key, "site"))
        return get_text(v, c->site, sizeof c->site, err, n);
    if (!strcmp(key, "station")) {
        char extra[2];
        double s[3];
        if (sscanf(v, "%lf %lf %lf %1s", &s[0], &s[1], &s[2], extra) != 3 || fabs(s[0]) > 90 ||
            fabs(s[1]) > 360 || s[2] < -1000 || s[2] > 10000)
            return io_fail(err, n, "station '%s': expected LAT_DEG LON_DEG H_M", v);
        memcpy(c->station, s, sizeof s);
        return (c->have_station = 1), 0;
    }
    if (!strcmp(key, "year")) {
        if (get_int(v, 0, 2200, &c->year, err, n) < 0)
            return -1;
        return c->year != 0 && c->year < 1972 ? io_fail(err, n, "year before 1972") : 0;
    }
    if (!strcmp(key, "merge.reference")) {
        if (!strcmp(v, "range"))
            return (c->merge.reference = IO_CH_RANGE), 0;
        if (!strcmp(v, "angles"))
            return (c->merge.reference = IO_CH_ANGLES), 0;
        return io_fail(err, n, "merge.reference '%s': expected range or angles", v);
    }
    if (!strcmp(key, "merge.max_gap_s"))
        return get_double(v, 1e-6, 3600.0, &c->merge.max_gap_s, err, n);
    if (!strcmp(key, "merge.max_jump_s"))
        return get_double(v, 0.0, 1e7, &c->merge.max_jump_s, err, n);
    if (!strcmp(key, "merge.jump_confirm"))
        return get_int(v, 2, IO_MERGE_HOLD, &c->merge.jump_confirm, err, n);
    if (!strcmp(key, "tag.max_host_offset_s")) {
        if (!strcmp(v, "auto"))
            return (c->max_host_offset_s = -1.0), 0;
        return get_double(v, 0.0, 1e9, &c->max_host_offset_s, err, n);
    }
    if (!strncmp(key, "unit.", 5)) {
        const char *name = key + 5, *dot = strchr(name, '.');
        io_unit_config *u;
        if (!dot)
            return io_fail(err, n, "'%s': expected unit.NAME.KEY", key);
        if (!(u = unit_named(c, name, (size_t)(dot - name), err, n)))
            return -1;
        return unit_set(u, dot + 1, v, err, n);
    }
    return io_fail(err, n, "unknown key '%s'", key);
}

static void
trim(char *s)
{
    size_t len = strlen(s), i = 0;
    while (len > 0 && isspace((unsigned char)s[len - 1]))
        s[--len] = '\0';
    while (isspace((unsigned char)s[i]))
        i++;
    memmove(s, s + i, len - i + 1);
}

int
io_config_line(io_config *c, const char *line, char *err, size_t n)
{
    char buf[1024], *eq;
    size_t len = strlen(line);
    if (len >= sizeof buf)
        return io_fail(err, n, "line longer than %zu characters", sizeof buf - 1);
    memcpy(buf, line, len + 1);
    trim(buf);
    if (buf[0] == '\0' || buf[0] == '#' || buf[0] == ';')
        return 0;
    if (!(eq = strchr(buf, '=')))
        return io_fail(err, n, "expected 'key = value'");
    *eq = '\0';
    trim(buf);
    trim(eq + 1);
    return io_config_set(c, buf, eq + 1, err, n);
}

int
io_config_finish(io_config *c, char *err, size_t n)
{
    int i, j;
    for (i = 0; i < c->n_units; i++) {
        io_unit_config *u = &c->unit[i];
        if (u->id == 0)
            return io_fail(err, n, "unit %s: no id", u->name);
        for (j = 0; j < i; j++)
            if (c->unit[j].id == u->id)
                return io_fail(err, n, "units %s and %s share id %d", c->unit[j].name, u->name, u->id);
        if (u->protocol == IO_PROTO_MODBUS_TCP || u->protocol == IO_PROTO_MODBUS_RTU) {
            char e2[200];
            if (!u->map_set)
                io_mb_map_default(&u->map);
            else if (io_mb_map_finish(&u->map, e2, sizeof e2) < 0)
                return io_fail(err, n, "unit %s: map: %s", u->name, e2);
        }
    }
    return 0;
}

const io_unit_config *
io_config_find(const io_config *c, int id)
{
    int i;
    for (i = 0; i < c->n_units; i++)
        if (c->unit[i].id == id)
            return &c->unit[i];
    return NULL;
}

/* appends like snprintf, tracking the total length */
static void
put(char *buf, size_t n, int *len, const char *prefix, const char *fmt, ...)
{
    va_list ap;
    size_t at = (size_t)*len < n ? (size_t)*len : n;
    int k = snprintf(n ? buf + at : NULL, n - at, "%s", prefix);
    if (k > 0)
        *len += k;
    at = (size_t)*len < n ? (size_t)*len : n;
    va_start(ap, fmt);
    k = vsnprintf(n ? buf + at : NULL, n - at, fmt, ap);
    va_end(ap);
    if (k > 0)
        *len += k;
}

/* shortest of %.15g..%.17g that reads back to x (canonical, lossless) */
static const char *
num(double x, char *buf, size_t n)
{
    int prec;
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    return buf;
}

static void
unit_text(const io_unit_config *u, const char *p, char *buf, size_t n, int *len)
{
    char f[96], d[32];
    int i;
    put(buf, n, len, p, "unit.%s.id = %d\n", u->name, u->id);
    put(buf, n, len, p, "unit.%s.protocol = %s\n", u->name, io_protocol_names[u->protocol]);
    if (u->port[0])
        put(buf, n, len, p, "unit.%s.port = %s\n", u->name, u->port);
    put(buf, n, len, p, "unit.%s.baud = %d\n", u->name, u->baud);
    put(buf, n, len, p, "unit.%s.latency_s = %s\n", u->name, num(u->latency_s, d, sizeof d));
    put(buf, n, len, p, "unit.%s.unit_time = %s\n", u->name, u->unit_time ? "yes" : "no");
    put(buf, n, len, p, "unit.%s.poll_ms = %d\n", u->name, u->poll_ms);
    if (u->idle_poll_ms != IO_IDLE_POLL_MS)
        put(buf, n, len, p, "unit.%s.idle_poll_ms = %d\n", u->name, u->idle_poll_ms);
    if (u->reply_ms > 0)
        put(buf, n, len, p, "unit.%s.reply_ms = %d\n", u->name, u->reply_ms);
    if (u->protocol != IO_PROTO_MODBUS_TCP && u->protocol != IO_PROTO_MODBUS_RTU)
        return;
    put(buf, n, len, p, "unit.%s.map.slave = %d\n", u->name, u->map.slave);
    for (i = 0; i < IO_MB_NFIELDS; i++)
        if (u->map.f[i].present) {
            io_mb_field_text(&u->map.f[i], f, sizeof f);
            put(buf, n, len, p, "unit.%s.map.%s = %s\n", u->name, io_mb_field_names[i], f);
        }
    put(buf, n, len, p, "unit.%s.map.status.mode_shift = %d\n", u->name, u->map.mode_shift);
    put(buf, n, len, p, "unit.%s.map.status.mode_bits = %d\n", u->name, u->map.mode_bits);
    put(buf, n, len, p, "unit.%s.map.status.lock_bit = %d\n", u->name, u->map.lock_bit);
    put(buf, n, len, p, "unit.%s.map.status.time_valid_bit = %d\n", u->name, u->map.time_bit);
    put(buf, n, len, p, "unit.%s.map.status.rate_valid_bit = %d\n", u->name, u->map.rate_bit);
    put(buf, n, len, p, "unit.%s.map.status.data_valid_bit = %d\n", u->name, u->map.valid_bit);
}

int
io_config_text(const io_config *c, const char *p, char *buf, size_t n)
{
    int len = 0, i;
    char a[32], b[32], d[32];
    if (n)
        buf[0] = '\0';
    if (c->site[0])
        put(buf, n, &len, p, "site = %s\n", c->site);
    if (c->have_station)
        put(buf, n, &len, p, "station = %s %s %s\n", num(c->station[0], a, sizeof a),
            num(c->station[1], b, sizeof b), num(c->station[2], d, sizeof d));
    put(buf, n, &len, p, "year = %d\n", c->year);
    put(buf, n, &len, p, "merge.reference = %s\n",
        c->merge.reference == IO_CH_ANGLES ? "angles" : "range");
    put(buf, n, &len, p, "merge.max_gap_s = %s\n", num(c->merge.max_gap_s, a, sizeof a));
    /* the keys below only when not their defaults: a capture made before
     * they existed keeps its digest */
    if (c->merge.max_jump_s != IO_MERGE_MAX_JUMP_S)
        put(buf, n, &len, p, "merge.max_jump_s = %s\n", num(c->merge.max_jump_s, a, sizeof a));
    if (c->merge.jump_confirm != IO_MERGE_JUMP_CONFIRM)
        put(buf, n, &len, p, "merge.jump_confirm = %d\n", c->merge.jump_confirm);
    if (c->max_host_offset_s >= 0.0)
        put(buf, n, &len, p, "tag.max_host_offset_s = %s\n",
            num(c->max_host_offset_s, a, sizeof a));
    for (i = 0; i < c->n_units; i++)
        unit_text(&c->unit[i], p, buf, n, &len);
    return len;
}

uint64_t
io_config_digest(const io_config *c)
{
    uint64_t h = 1469598103934665603u;
    int len = io_config_text(c, "", NULL, 0), i;
    char *buf = malloc((size_t)len + 1); /* once per capture, not per frame */
    if (!buf)
        return 0;
    io_config_text(c, "", buf, (size_t)len + 1);
    for (i = 0; i < len; i++) {
        h ^= (unsigned char)buf[i];
        h *= 1099511628211u;
    }
    free(buf);
    return h;
}
