/*
 * scd_units.h - the daemon's one adapter to the unit I/O layer (io/io_*,
 * library selfcal_io, another engineer's API): everything that touches
 * that API is in scd_units.c, so that a change there is absorbed here.
 *
 * What the core sees: merged samples (scd_sample) delivered to a callback,
 * file descriptors to poll, and the unit's zero-value corrections to read
 * and write (internal units: m, rad, rad, s; sign as in wbpolicy.h:
 * measured = true + b + c).
 *
 * Sources of samples: the live units (backend io, built only with
 * selfcal_io), or a replay of observation CSV files (selfcald --replay),
 * which feeds recorded passes through the same pass / worker / write-back
 * path.  In replay the corrections backend "file" behaves like a unit: the
 * corrections it holds are added to every replayed observation, as a
 * real unit adds its zero-value registers to what it sends.
 *
 * Prefix scd_units_.
 */
#ifndef SELFCAL_SD_UNITS_H
#define SELFCAL_SD_UNITS_H

#include <poll.h>
#include <stddef.h>

#include "scd_conf.h"
#include "selfcal/obsmodel.h"
#include "selfcal/wbpolicy.h"

typedef struct {
    sc_obs obs;          /* tag (TAI), range, az, el, SC_OBS_NO_* flags */
    int tracking;        /* the unit reports track / lock */
    int target;          /* target id */
    int resync;          /* the units' time tags jumped back before this
                            sample (confirmed, io_merge.h): what follows
                            may be earlier than what went before, so the
                            pass detector starts afresh */
} scd_sample;

typedef void (*scd_sample_cb)(void *ctx, const scd_sample *s);

/* health of the units for selfcalctl status */
typedef struct {
    int n_units;
    int live;            /* 1: live units, 0: replay or none */
    unsigned long samples, frames_bad, reopen;
    int link_up;         /* all ports open and talking */
    double down_s;       /* s of wall (monotonic) time the units were not
                            connected since start-up, summed over units,
                            an outage in progress included */
    int time_sync;       /* 1 synchronised, 0 lost, -1 unknown */
    /* time tags (docs/daemon-faults.md): samples refused for their tag
     * (impossible, far from the host clock, far from their neighbours),
     * jumps of a unit's clock confirmed and accepted, the last one's size */
    unsigned long tag_refused, tag_jumps;
    double last_jump_s;
    /* Modbus replies not complete within reply_ms (each a lost poll; the
     * port closed and reopened with backoff); a unit slow now */
    unsigned long mb_slow;
    int slow;
    char text[256];      /* one line per unit, for humans */
} scd_units_health;

/*
 * scd_units_check_conf - check the [io] keys and the corrections backend
 * (called by scd_conf).  Return 0, or -1 with msg and the line to blame.
 */
int scd_units_check_conf(const scd_config *conf, const char *name, char *msg, size_t n, int *line);

/* scd_units_init - open the ports of the configuration (fatal errors only at
 * start-up: returns -1 with a message logged); cb gets every sample */
int scd_units_init(const scd_config *conf, scd_sample_cb cb, void *ctx);
void scd_units_fini(void);
/* scd_units_conf - the configuration after a reload (the [io] keys and the
 * corrections backend need a restart; max_gap_s is taken from here) */
void scd_units_conf(const scd_config *conf);

/* poll set: up to max fds; returns how many were filled */
int scd_units_pollfds(struct pollfd *fds, int max);
/* after ppoll: handle the fds returned (same order), tnow = CLOCK_REALTIME */
void scd_units_handle(const struct pollfd *fds, int n);
/* periodic work (Modbus polls, reopen with backoff); ms to the next, -1 none */
int scd_units_timeout_ms(void);
void scd_units_tick(void);
/* scd_units_went_quiet - 1 once when live units have sent no sample for the
 * pass detector's max_gap_s of wall-clock time (a unit that stops sending
 * between passes: the pass in progress is ended then, not at the next
 * pass's first sample), else 0 */
int scd_units_went_quiet(void);

/* replay: queue a CSV file; scd_units_replay_step feeds up to max samples
 * and returns 1 while more remain in the current file, 0 at the end of a
 * file (the next step starts the next one), -1 when all are done */
int scd_units_replay_add(const char *path);
int scd_units_replay_step(long max);

/* corrections: the unit's zero-value registers.
 * scd_units_corr_ready - 1 when a write now could be read back (backend io:
 * the unit holding the zero values is connected; file: always), else 0 */
int scd_units_corr_ready(void);

/*
 * Read and write them without waiting (the write-back's state machine,
 * scd_writeback):
 * scd_units_corr_start sends a write of c (c NULL: a read) and returns 0
 * when the values are known at once (serial: the unit's last ZERO_REPORT),
 * 1 when scd_units_corr_poll must be asked, -1 on failure (logged,
 * counted).  scd_units_corr_poll returns 0 with the unit's values (serial:
 * the ZERO_REPORT that answered; Modbus: the registers read back, one
 * request bounded by reply_ms; file: read back), 1 while the answer is
 * awaited (serial, up to 2 s: the frames keep being read by the loop), -1
 * on failure or timeout.
 */
int scd_units_corr_start(const double *c);
int scd_units_corr_poll(double c[SCD_NC]);

/* scd_units_pm_mapped - the pointing-model terms the unit holding the
 * zero values has registers for (a Modbus map's pm_* fields): bit k for
 * term k of the corrections' SC_WB_N + k (scd_conf.h); 0 for serial
 * units and the file backend.  c passed to scd_units_corr_start has
 * SCD_NC values: the zero values, then the pointing terms (those without
 * registers must be 0); scd_units_corr_poll returns SCD_NC values, 0 for
 * the terms without registers. */
unsigned scd_units_pm_mapped(void);

void scd_units_get_health(scd_units_health *h);

#endif
