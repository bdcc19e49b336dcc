/*
 * scd_fuse.h - the daemon's use of lib/fusion.c: the fused raw bias of the
 * radar from the pass records, rebuilt from scd_state at start-up (the
 * records carry each pass's reduced information, linearisation point and
 * the corrections in force), updated after each estimated pass, and turned
 * into the write-back policy's input.
 *
 * Prefix scd_fuse_.
 */
#ifndef SELFCAL_SD_FUSE_H
#define SELFCAL_SD_FUSE_H

#include "scd_conf.h"
#include "report.h"
#include "scd_state.h"
#include "selfcal/fusion.h"
#include "selfcal/wbpolicy.h"

/* scd_fuse_init - empty fusion for the configuration, then every usable
 * pass record of scd_state in order.  Return 0, -1 (bad configuration). */
int scd_fuse_init(const scd_config *c);

/* scd_fuse_refused - usable stored records the fusion refused at init (a
 * non-finite number: each is logged, the first five by id) */
int scd_fuse_refused(void);
void scd_fuse_fini(void);

/* scd_fuse_add - one estimated pass (status >= 0, np == nb); sets rec->agree
 * (1 merged / first / restart, 0 flagged).  Returns SC_FUSE_* or < 0 when
 * the pass cannot be used (not estimated, singular information). */
int scd_fuse_add(scd_pass_rec *rec, double *chi2);

/* scd_fuse_input - the policy's input: fused b_raw and sigmas, corrections
 * now c, passes merged, consecutive latest passes agreeing.
 * Return 0, or SC_ENODATA (nothing fused yet). */
int scd_fuse_input(const double c[SC_WB_N], sc_wb_input *in, long *pass_first,
                  long *pass_last);

const sc_fusion *scd_fuse_state(void);

/* the history plot of a pass's report: the last SCD_FUSE_HISTORY merged
 * passes, each its own estimate of the raw bias (b - c) with its sigmas
 * and the fused estimate after it (rebuilt from the records at start) */
#define SCD_FUSE_HISTORY 30
int scd_fuse_history(report_history_entry *out, int max);

#endif
