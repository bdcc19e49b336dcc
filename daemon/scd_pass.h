/*
 * scd_pass.h - from merged samples to finished passes: feeds sc_passdet,
 * keeps the current pass's observations in a bounded buffer (allocated at
 * start-up: no allocation per sample), and at the end of a pass either
 * records it as not usable or hands it to the worker with the corrections
 * that were in force.  When the worker's result comes back, the pass is
 * fused, recorded, and the write-back policy consulted.
 *
 * Prefix scd_pass_.
 */
#ifndef SELFCAL_SD_PASS_H
#define SELFCAL_SD_PASS_H

#include "scd_conf.h"
#include "scd_units.h"

typedef struct {
    int active;                 /* a pass is open */
    long n;                     /* its samples so far */
    double el_max_deg;
    unsigned long samples, passes_ended, passes_estimated, passes_unusable;
    unsigned long rejected;     /* samples passdet refused (NaN, time order) */
    double last_run_s;          /* wall time of the last estimation */
} scd_pass_status;

int scd_pass_init(const scd_config *c);
void scd_pass_fini(void);
/* a reloaded configuration: pass detection limits change at the next pass */
void scd_pass_conf(const scd_config *c);

/* scd_pass_feed - one merged sample (an scd_sample_cb: ctx unused) */
void scd_pass_feed(void *ctx, const scd_sample *s);
/* scd_pass_flush - end the open pass now (end of a replay file, shutdown) */
void scd_pass_flush(void);
/* scd_pass_corrections_known - the write-back found what the unit holds
 * (a read or a write completed): a pass in progress that started with
 * them unknown or a write in flight takes them (scd_writeback.h) */
void scd_pass_corrections_known(const double c[SCD_NC]);
/* scd_pass_clock_step - the host clock stepped by jump_s: the open pass is
 * ended here and marked SCD_TAINT_CLOCK (estimated and recorded, never
 * fused, so no correction comes from it), and the detector starts afresh
 * (after a backward step, host-tagged samples would otherwise be refused
 * as going back in time until the clock caught up) */
void scd_pass_clock_step(double jump_s);
/* scd_pass_results - take the worker's finished jobs: fuse, record, policy */
void scd_pass_results(void);
/* passes open, queued or being estimated */
int scd_pass_busy(void);

void scd_pass_get_status(scd_pass_status *s);

#endif
