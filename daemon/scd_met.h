/*
 * scd_met.h - surface meteorology for the refraction correction: a
 * station's sensor ([met] source = serial: NMEA 0183 MDA lines;
 * modbus-tcp / modbus-rtu: three registers, io/io_met.h), with its age
 * watched and a configured fallback, or the values of [refraction].
 *
 * Never a silent default (docs/daemon.md, "Meteorology"):
 *  - no sensor and [refraction] pressure_hpa / temperature_c / rh_percent
 *    not all given: the sea-level standard atmosphere (1013.25 hPa, 15 C,
 *    60 %, selfcal-replay's default) for those not given, said at
 *    start-up (with what it would be at the station's height), in the
 *    status, and on every pass;
 *  - a sensor: each pass uses the mean of the readings received during
 *    it, or the newest reading when none came during the pass; the
 *    meteorology is stale when the newest reading is older than
 *    max_age_s at the pass's end (a sensor that stopped, sends garbage,
 *    or never answered).  A stale pass takes the configured fallback:
 *      refuse  estimated with the [refraction] values, recorded, marked,
 *              and kept out of the fusion and the campaign (the default)
 *      fixed   the [refraction] values (which must then all be given)
 *      last    the newest reading, however old
 *    and is marked stale in its record, counted, and logged as a `met`
 *    fault; so are a port that fails and garbage after good lines.
 * Readings are stamped with the host's monotonic clock when received;
 * every pass record keeps what it used.  Main thread only.
 *
 * Prefix scd_met_.
 */
#ifndef SELFCAL_SD_MET_H
#define SELFCAL_SD_MET_H

#include <poll.h>

#include "scd_conf.h"
#include "selfcal/refraction.h"

/* what a pass used (the record's met field) */
enum {
    SCD_MET_OFF = 0,          /* refraction off: none used */
    SCD_MET_SENSOR,           /* mean of the readings during the pass */
    SCD_MET_RECENT,           /* the newest reading before it (within max_age) */
    SCD_MET_CONFIGURED,       /* [refraction] values, no sensor */
    SCD_MET_STANDARD,         /* the sea-level standard atmosphere, not
                                 configured */
    SCD_MET_STALE_FIXED,      /* sensor stale: the [refraction] values */
    SCD_MET_STALE_LAST,       /* sensor stale: its newest reading */
    SCD_MET_STALE_REFUSED,    /* sensor stale, fallback refuse: kept out */
    SCD_MET_N
};

typedef struct {
    double p_hpa, t_c, rh_percent;
    int source;               /* SCD_MET_* */
    double age_s;             /* of the newest reading at the pass end; -1 n/a */
    int n;                    /* readings averaged */
} scd_met_used;

int scd_met_init(const scd_config *c);
void scd_met_fini(void);
/* scd_met_conf - after a reload (max_age_s, fallback, the [refraction]
 * values; source, port and registers need a restart) */
void scd_met_conf(const scd_config *c);

int scd_met_pollfds(struct pollfd *fds, int max);
void scd_met_handle(const struct pollfd *fds, int n);
/* Modbus polls and reopening; ms to the next, -1 none */
int scd_met_timeout_ms(void);
void scd_met_tick(void);

/* a pass: readings from scd_met_pass_begin on are averaged for it */
void scd_met_pass_begin(void);
/* scd_met_for_pass - what the pass that ends now uses (logs and counts a
 * stale one) */
void scd_met_for_pass(scd_met_used *u);
/* the values into an atmosphere (source OFF: unchanged) */
void scd_met_apply(const scd_met_used *u, sc_refr_atmos *a);

int scd_met_is_stale(int source);
const char *scd_met_source_text(int source);

typedef struct {
    const char *source;       /* "none", "serial", "modbus-tcp", "modbus-rtu" */
    const char *port;
    const char *state;        /* "fresh", "stale", "no reading yet",
                                 "configured", "standard atmosphere",
                                 "refraction off" */
    const char *fallback;
    int port_up;
    int have;                 /* a reading exists */
    double p_hpa, t_c, rh_percent, age_s;
    double max_age_s;
    unsigned long readings, bad, port_failures, stale_passes;
    int last_pass_source;     /* -1 none yet */
    char last_error[200];
} scd_met_status;
void scd_met_status_get(scd_met_status *s);

#endif
