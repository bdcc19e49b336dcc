/*
 * sd_fuse.h - the daemon's use of lib/fusion.c: the fused raw bias of the
 * radar from the pass records, rebuilt from sd_state at start-up (the
 * records carry each pass's reduced information, linearisation point and
 * the corrections in force), updated after each estimated pass, and turned
 * into the write-back policy's input.
 *
 * Prefix sd_fuse_.
 */
#ifndef SELFCAL_SD_FUSE_H
#define SELFCAL_SD_FUSE_H

#include "sd_conf.h"
#include "sd_state.h"
#include "selfcal/fusion.h"
#include "selfcal/wbpolicy.h"

/* sd_fuse_init - empty fusion for the configuration, then every usable
 * pass record of sd_state in order.  Return 0, -1 (bad configuration). */
int sd_fuse_init(const sd_config *c);
void sd_fuse_fini(void);

/* sd_fuse_add - one estimated pass (status >= 0, np == nb); sets rec->agree
 * (1 merged / first / restart, 0 flagged).  Returns SC_FUSE_* or < 0 when
 * the pass cannot be used (not estimated, singular information). */
int sd_fuse_add(sd_pass_rec *rec, double *chi2);

/* sd_fuse_input - the policy's input: fused b_raw and sigmas, corrections
 * now c, passes merged, consecutive latest passes agreeing.
 * Return 0, or SC_ENODATA (nothing fused yet). */
int sd_fuse_input(const double c[SC_WB_N], sc_wb_input *in, long *pass_first,
                  long *pass_last);

const sc_fusion *sd_fuse_state(void);

#endif
