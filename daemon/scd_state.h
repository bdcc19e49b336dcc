/*
 * scd_state.h - what the daemon must never lose: the results of completed
 * passes and the history of corrections written, under the state directory
 * (/var/lib/selfcal).  Two text files, passes.txt and corrections.txt, each
 * replaced atomically as a whole (write a temporary, fsync it, rename it
 * over the old one, fsync the directory): after a crash or a power cut at
 * any moment the file is either the old one or the new one, never a mix.
 * Each file ends in a line "end N CRC32" over everything before it, so a
 * file damaged by other means is detected at start-up and refused
 * (fatal at start-up: an operator must look), never silently rebuilt.
 *
 * A write that fails at run time (disk full) keeps the record in memory,
 * marks the file dirty, counts the fault, and is retried by scd_state_tick.
 *
 * The fused estimate is not stored: it is a pure function of the pass
 * records (each carries the corrections in effect during its pass), so it
 * is recomputed at start-up and cannot disagree with them.
 *
 * Prefix scd_state_.
 */
#ifndef SELFCAL_SD_STATE_H
#define SELFCAL_SD_STATE_H

#include <stddef.h>

#include "scd_conf.h"
#include "selfcal/time.h"
#include "selfcal/wbpolicy.h"

#define SCD_STATE_MAX_PASSES 2000
#define SCD_STATE_MAX_CORR 1000
#define SCD_STATE_LOCK_FILE "selfcald.lock"  /* in the state directory */

/* one completed pass (estimated or not) */
typedef struct {
    long id;                       /* 1, 2, ... */
    sc_epoch t_start, t_end;       /* TAI */
    long n;                        /* samples in the pass */
    double max_el_rad;
    int quality, end_reason;       /* SC_PASS_* */
    int status;                    /* estimator status (sc_status), or
                                      SCD_PASS_NOT_ESTIMATED */
    int np;                        /* biases estimated: 3 or 4 (0 if none) */
    double b[SC_WB_N];             /* bias seen by the pass (with c applied):
                                      the fusion's linearisation point */
    double lam[SC_WB_N][SC_WB_N];  /* reduced bias information (orbit
                                      eliminated), m and rad units */
    double eta[SC_WB_N];           /* reduced right side at b */
    double sigma[SC_WB_N];         /* formal sigmas of b */
    double c[SCD_NC];              /* corrections in effect during the pass
                                      (the zero values, then the unit's
                                      pointing terms: scd_conf.h) */
    double sigma0_sq;
    double rms[3];
    long n_used;
    int agree;                     /* 1 agreed with the fusion, 0 not, -1 n/a */
    int taint;                     /* SCD_TAINT_* bits: estimated and kept,
                                      but never fused (so no correction
                                      comes from it) */
    int target;                    /* satellite id of the pass (-1 unknown) */
    int points;                    /* 1: its campaign points are on disk
                                      (scd_points.h) */
    int link_only;                 /* 1: below [pass] min_max_el_deg: not
                                      estimated alone, kept for linking */
    double eop[3];                 /* Earth orientation used: UT1-UTC (s),
                                      xp, yp (rad) */
    int eop_quality;               /* EOP_* (support/eop.h), 9 none (zeros) */
    double met[3];                 /* meteorology used by the refraction:
                                      hPa, deg C, % */
    int met_source;                /* SCD_MET_* (scd_met.h); 0: refraction
                                      off, none used */
    double met_age_s;              /* of the sensor's newest reading at the
                                      pass end, -1 n/a */
    int met_n;                     /* sensor readings averaged */
} scd_pass_rec;

/* why a pass is kept out of the fusion */
#define SCD_TAINT_CLOCK 1           /* the host clock stepped during it */
#define SCD_TAINT_MET 4             /* stale meteorology, fallback refuse */
#define SCD_TAINT_CORR 2            /* the unit's corrections in force were
                                       unknown (not yet read) */

/* status of a pass that was not estimated (not usable, queue full) */
#define SCD_PASS_NOT_ESTIMATED 100

enum { SCD_CORR_PENDING = 0, SCD_CORR_VERIFIED = 1, SCD_CORR_FAILED = 2, SCD_CORR_UNKNOWN = 3 };

/* one correction written (or tried) */
typedef struct {
    long id;
    double t_unix;                 /* host time of the write, s since 1970 */
    int result;                    /* SCD_CORR_* */
    int approved;                  /* 1: by an operator (propose mode) */
    double c_old[SCD_NC], c_new[SCD_NC]; /* the zero values, then the
                                      pointing terms (scd_conf.h) */
    double b[SCD_NC], sigma[SCD_NC]; /* fused estimate it came from (the
                                      pointing terms: the campaign's) */
    long pass_first, pass_last;    /* passes in the fusion */
    int n_passes;
} scd_corr_rec;

/* scd_state_init - lock dir (flock on dir/selfcald.lock, held until
 * scd_state_fini or the process's end, the pid written in it), then load
 * (or create empty) the files in dir.
 * Return 0; -1 with err (no lock file, unreadable, corrupt: the daemon
 * must not start); -2 with err: dir is locked by another process (a
 * second selfcald on the same state: it would rewrite the same files) */
int scd_state_init(const char *dir, char *err, size_t n);
void scd_state_fini(void);

/* in-memory views (valid until the next add) */
int scd_state_n_passes(void);
const scd_pass_rec *scd_state_pass(int i);       /* 0 = oldest kept */
int scd_state_n_corr(void);
const scd_corr_rec *scd_state_corr(int i);

/* add / update a record and rewrite its file.  The id is assigned.
 * Return 0 written, 1 kept in memory but not yet on disk (fault counted;
 * retried by scd_state_tick), -1 invalid. */
int scd_state_add_pass(scd_pass_rec *r);
int scd_state_add_corr(scd_corr_rec *r);
int scd_state_update_corr(const scd_corr_rec *r);

/* scd_state_tick - retry dirty files; 1 while something is still unwritten */
int scd_state_tick(void);
int scd_state_dirty(void);

/*
 * scd_state_write_atomic - write len bytes as dir/name, atomically (temp,
 * fsync, rename, fsync dir).  Return 0, or -errno (temp removed).
 */
int scd_state_write_atomic(const char *dir, const char *name, const char *data, size_t len);

/* serialisation, exposed for tests: text of all records; parse it back.
 * scd_state_parse returns 0, or -1 with "NAME:LINE: why" in err */
int scd_state_format_passes(const scd_pass_rec *r, int n, char **text, size_t *len);
int scd_state_format_corr(const scd_corr_rec *r, int n, char **text, size_t *len);
int scd_state_parse(const char *text, const char *name, scd_pass_rec *passes, int *n_passes,
                   scd_corr_rec *corr, int *n_corr, char *err, size_t n);

unsigned long scd_state_crc32(const char *p, size_t n);

#endif
