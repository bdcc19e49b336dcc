/*
 * io_config.h - what the unit I/O needs to know: the site, the units
 * (port, protocol, latency, register map) and the merge.  Filled from
 * "key = value" lines (the daemon's INI sections map onto the same keys;
 * a capture's header carries them, so a replay decodes with the very
 * configuration the capture was made with).
 *
 *   site = NAME                       free text, no '\n'
 *   station = LAT_DEG LON_DEG H_M     WGS-84 (optional)
 *   year = 0 | YYYY                   year of the units' day-of-year tags
 *                                     (0: nearest the host clock)
 *   merge.reference = range | angles  the slower stream (records' epochs)
 *   merge.max_gap_s = S               widest bracket interpolated (0.5)
 *   merge.max_jump_s = S              time-tag guard: a tag this far from
 *                                     its neighbours is suspect (10; 0 off)
 *   merge.jump_confirm = N            suspect tags in a row that confirm a
 *                                     jump of the unit's clock (5, 2..16)
 *   tag.max_host_offset_s = S | auto  unit tags farther than S from the host
 *                                     receive time are refused (0: never;
 *                                     auto: 86400 with year 0, never with
 *                                     a fixed year)
 *   unit.NAME.id = 1..255             port id in captures (unique)
 *   unit.NAME.protocol = frames | modbus-tcp | modbus-rtu | zda
 *   unit.NAME.port = PATH | HOST:PORT serial device / pty, or TCP peer
 *   unit.NAME.baud = 115200           serial lines
 *   unit.NAME.latency_s = S           host tag = receive time - latency
 *   unit.NAME.unit_time = yes | no    take the unit's own tag when valid
 *   unit.NAME.poll_ms = 100           Modbus poll period
 *   unit.NAME.idle_poll_ms = 200      ... while the radar is not tracking
 *                                     (no LOCK for 2 s); never faster
 *                                     than poll_ms
 *   unit.NAME.reply_ms = N | auto     Modbus: the whole reply of one request
 *                                     within N ms, or the link is slow
 *                                     (auto: 5 x poll_ms within 500..1000)
 *   unit.NAME.map.FIELD = ...         Modbus register map (io_mbmap.h)
 * Units are created by the first key that names them (at most
 * IO_MAX_UNITS); NAME is [A-Za-z0-9_-]{1,23}.
 */
#ifndef SELFCAL_IO_CONFIG_H
#define SELFCAL_IO_CONFIG_H

#include <stdint.h>
#include <stdio.h>

/* the default of unit.NAME.idle_poll_ms (written into a capture header only
 * when different, so that captures made before the key keep their digest) */
#define IO_IDLE_POLL_MS 200
/* tag.max_host_offset_s = auto with year = 0 (s) */
#define IO_MAX_HOST_OFFSET_AUTO_S 86400.0
/* unit.NAME.reply_ms = auto: IO_REPLY_PER_POLL x poll_ms, clamped */
#define IO_REPLY_PER_POLL 5
#define IO_REPLY_MIN_MS 500
#define IO_REPLY_MAX_MS 1000

#include "io_mbmap.h"
#include "io_merge.h"

#define IO_MAX_UNITS 8
#define IO_NAME_MAX 24
#define IO_PATH_MAX 256

enum { IO_PROTO_FRAMES = 0, IO_PROTO_MODBUS_TCP, IO_PROTO_MODBUS_RTU, IO_PROTO_ZDA };

typedef struct {
    char name[IO_NAME_MAX];
    int id;
    int protocol;
    char port[IO_PATH_MAX];
    int baud;
    double latency_s;
    int unit_time;
    int poll_ms;
    int idle_poll_ms;
    int reply_ms;                 /* 0: auto (io_unit_reply_ms) */
    io_mb_map map;
    int map_set;                  /* a map.* key was given (else default) */
} io_unit_config;

typedef struct {
    char site[128];
    int have_station;
    double station[3];            /* lat_deg, lon_deg, h_m */
    int year;
    double max_host_offset_s;     /* -1: auto (io_pipe.c host_bound_s) */
    io_merge_config merge;
    int n_units;
    io_unit_config unit[IO_MAX_UNITS];
} io_config;

extern const char *const io_protocol_names[4];

void io_config_init(io_config *c);

/* io_config_set - one key; 0, or -1 with what is wrong in err */
int io_config_set(io_config *c, const char *key, const char *value, char *err, size_t n);

/* io_config_line - a "key = value" line ('#' and blank lines ignored):
 * 0 ok, -1 error in err */
int io_config_line(io_config *c, const char *line, char *err, size_t n);

/* io_config_finish - check (ids unique, ports given, maps complete);
 * 0 or -1 (err) */
int io_config_finish(io_config *c, char *err, size_t n);

/* io_unit_reply_ms - the Modbus reply deadline of unit u (ms) */
int io_unit_reply_ms(const io_unit_config *u);

/* io_config_find - the unit with capture port id, or NULL */
const io_unit_config *io_config_find(const io_config *c, int id);

/*
 * io_config_text - the configuration in canonical form, one "key = value"
 * per line, each preceded by prefix; the digest is over this text (with an
 * empty prefix).  Returns the length written (as snprintf) to buf[n].
 */
int io_config_text(const io_config *c, const char *prefix, char *buf, size_t n);

/* io_config_digest - FNV-1a 64 of the canonical text (a change detector,
 * not a cryptographic hash) */
uint64_t io_config_digest(const io_config *c);

#endif
