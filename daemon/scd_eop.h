/*
 * scd_eop.h - Earth orientation for the daemon: the IERS file of [eop]
 * file (finals2000A or EOP 20 C04, support/eop.h), reloaded when it
 * changes (checked at every status tick), interpolated for each pass and
 * for the campaign's clusters.
 *
 * Never a silent default: without a file (none configured, missing,
 * unreadable, damaged) polar motion and UT1 - UTC are taken as zero, said
 * at start-up and in the status, counted as an `eop` fault when a
 * configured file cannot be used, and every pass records what it used
 * (observed, predicted, past the file's end, none).  A damaged new file
 * keeps the table that was loaded.
 *
 * Prefix scd_eop_.
 */
#ifndef SELFCAL_SD_EOP_H
#define SELFCAL_SD_EOP_H

#include "eop.h"
#include "scd_conf.h"

/* what a pass used (the pass record keeps it) */
typedef struct {
    double dut1_s, xp_rad, yp_rad;
    int quality;              /* EOP_* or SCD_EOP_NONE */
} scd_eop_used;

#define SCD_EOP_NONE 9        /* no table: zeros */

int scd_eop_init(const scd_config *c);
void scd_eop_fini(void);
void scd_eop_conf(const scd_config *c);
/* scd_eop_tick - reload the file when it changed (or appeared) */
void scd_eop_tick(void);

/* scd_eop_get - the values at a TAI epoch (zeros with SCD_EOP_NONE); a
 * value past the file or on predictions far past the last observed day is
 * logged (once per file and kind) */
void scd_eop_get(sc_epoch t, scd_eop_used *u);

/* scd_eop_copy - the rows covering [t0 - 5 d, t1 + 5 d] into *dst (rows
 * malloc'd, eop_free); 0, or -1 (no table) */
int scd_eop_copy(sc_epoch t0, sc_epoch t1, eop_table *dst);

/* status: "none configured", "missing", "loaded", "damaged (old table
 * kept)", the file, its last observed and last day (MJD, 0 none) */
typedef struct {
    const char *state;
    const char *path;
    int format;
    double last_observed_mjd, last_mjd, first_mjd;
    unsigned long reloads;
    int last_quality;         /* of the last scd_eop_get */
} scd_eop_status;
void scd_eop_status_get(scd_eop_status *s);

const char *scd_eop_quality_text(int quality);

#endif
