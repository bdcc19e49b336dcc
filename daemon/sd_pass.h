/*
 * sd_pass.h - from merged samples to finished passes: feeds sc_passdet,
 * keeps the current pass's observations in a bounded buffer (allocated at
 * start-up: no allocation per sample), and at the end of a pass either
 * records it as not usable or hands it to the worker with the corrections
 * that were in force.  When the worker's result comes back, the pass is
 * fused, recorded, and the write-back policy consulted.
 *
 * Prefix sd_pass_.
 */
#ifndef SELFCAL_SD_PASS_H
#define SELFCAL_SD_PASS_H

#include "sd_conf.h"
#include "sd_units.h"

typedef struct {
    int active;                 /* a pass is open */
    long n;                     /* its samples so far */
    double el_max_deg;
    unsigned long samples, passes_ended, passes_estimated, passes_unusable;
    unsigned long rejected;     /* samples passdet refused (NaN, time order) */
    double last_run_s;          /* wall time of the last estimation */
} sd_pass_status;

int sd_pass_init(const sd_config *c);
void sd_pass_fini(void);
/* a reloaded configuration: pass detection limits change at the next pass */
void sd_pass_conf(const sd_config *c);

/* sd_pass_feed - one merged sample (an sd_sample_cb: ctx unused) */
void sd_pass_feed(void *ctx, const sd_sample *s);
/* sd_pass_flush - end the open pass now (end of a replay file, shutdown) */
void sd_pass_flush(void);
/* sd_pass_clock_step - the host clock stepped by jump_s: the open pass is
 * ended here and marked SD_TAINT_CLOCK (estimated and recorded, never
 * fused, so no correction comes from it), and the detector starts afresh
 * (after a backward step, host-tagged samples would otherwise be refused
 * as going back in time until the clock caught up) */
void sd_pass_clock_step(double jump_s);
/* sd_pass_results - take the worker's finished jobs: fuse, record, policy */
void sd_pass_results(void);
/* passes open, queued or being estimated */
int sd_pass_busy(void);

void sd_pass_get_status(sd_pass_status *s);

#endif
