/*
 * scd_writeback.h - the write-back of zero-value corrections: the policy
 * (sc_wb_decide on the fused estimate, or the campaign's; and, where the
 * unit has registers for them, the campaign's pointing terms,
 * scd_camp_pm_decide) decides; this module writes, reads
 * back, verifies, retries, and on repeated mismatch raises the alarm and
 * stops writing until an operator resumes.  Every write is recorded in
 * scd_state before it is made (PENDING) and updated after the read-back
 * (VERIFIED / FAILED); a crash between the two is resolved at start-up by
 * reading the unit.  Writes start only between passes.  Reads and writes
 * are steps of a state machine run by scd_writeback_tick: a request is
 * sent, its answer taken at a later turn of the loop (serial: the unit's
 * ZERO_REPORT, up to 2 s; Modbus: one bounded request per step), so the
 * loop never waits for the unit.
 *
 * Prefix scd_writeback_.
 */
#ifndef SELFCAL_SD_WRITEBACK_H
#define SELFCAL_SD_WRITEBACK_H

#include "scd_conf.h"
#include "selfcal/wbpolicy.h"

typedef struct {
    int mode;                      /* SC_WB_* */
    int paused, alarm, have_proposal, have_pending;
    double c[SCD_NC];              /* corrections the unit holds (last read):
                                      the zero values, then its pointing
                                      terms (scd_conf.h; 0 without
                                      registers) */
    double proposal[SCD_NC];       /* waiting for "approve" */
    unsigned pm_mapped;            /* pointing terms the unit has registers
                                      for (bit k: term k) */
    const char *last_why;          /* the policy's last sentence */
    unsigned long writes, verified, failed;
    int corr_known;                /* 0: the unit's corrections not read yet
                                      (unit not up at start): nothing is
                                      decided or written until they are */
    unsigned long corr_tries;      /* reads tried while unknown */
    char proposal_from[80];        /* "" the daemon's own estimate; "net
                                      SOLUTION": the network solver's */
} scd_wb_status;

/* scd_writeback_init - read the unit's corrections, reconcile PENDING
 * records.  A unit that does not answer yet does not stop the start: the
 * read is retried from scd_writeback_tick with a backoff (1 s doubling
 * to 10 s), reported in the status, and the PENDING records are
 * reconciled once it answers.  Return 0. */
int scd_writeback_init(const scd_config *c);
void scd_writeback_fini(void);
/* scd_writeback_conf - a reloaded configuration */
void scd_writeback_conf(const scd_config *c);

/* scd_writeback_corrections - what the unit applies now, as last read or
 * verified (no I/O: the unit is re-read between passes, every 30 s, by the
 * tick; a value changed at the unit by hand is logged).  Returns
 * SCD_WB_C_KNOWN; SCD_WB_C_UNKNOWN, never read (c then 0); or
 * SCD_WB_C_WRITING, a write in flight (c the old value): a pass that starts
 * so is kept out of the campaign and the fusion, and is given the values
 * the unit is found to hold when the read or write completes
 * (scd_pass_corrections_known) */
enum { SCD_WB_C_UNKNOWN = 0, SCD_WB_C_KNOWN = 1, SCD_WB_C_WRITING = 2 };
int scd_writeback_corrections(double c[SCD_NC]);

/* scd_writeback_consider - run the policy on the fused estimate (after each
 * fusion update); may queue a write (auto) or a proposal (propose) */
void scd_writeback_consider(void);

/* scd_writeback_network - the network solver's zero values for this radar
 * (solution id; b: its physical range m, azimuth rad, elevation rad
 * biases with their sigmas, as the campaign's: measured = true + b + c;
 * the passes of the solve; agree: successive solutions that agreed,
 * scd_net.h) through the same sc_wb_decide as the daemon's own estimate.
 * In propose mode only: a correction due becomes a proposal marked as the
 * network's (it replaces a proposal of the daemon's own, and is replaced
 * by a later one of either), approved through the same re-check against
 * the same network input; the time tag and the pointing terms are kept.
 * Off or auto: nothing (logged): a network solution is never written
 * without an operator */
void scd_writeback_network(const char *solution, const double b[3], const double sigma[3],
                           int n_passes, int agree);

/* scd_writeback_tick - carry out a queued write when no pass is open */
void scd_writeback_tick(int pass_active);

/* operator actions (control socket); 0 ok, -1 with why */
int scd_writeback_approve(const char **why);
void scd_writeback_pause(void);
void scd_writeback_resume(void);   /* also clears the alarm */

void scd_writeback_status(scd_wb_status *s);

#endif
