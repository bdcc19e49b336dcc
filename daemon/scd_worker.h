/*
 * scd_worker.h - estimation off the I/O path: one worker thread with a
 * bounded queue of finished passes.  The main loop submits a pass (its
 * observations stay in a buffer owned by scd_pass until the result comes
 * back) and is woken through an eventfd when a result is ready, so no
 * frame waits while a pass is being estimated.  A full queue refuses the
 * submission (the caller records the pass as not estimated and counts the
 * fault): nothing blocks the loop.
 *
 * Prefix scd_worker_.
 */
#ifndef SELFCAL_SD_WORKER_H
#define SELFCAL_SD_WORKER_H

#include "scd_conf.h"
#include "scd_fuse.h"
#include "scd_met.h"
#include "scd_state.h"
#include "selfcal/npoint.h"
#include "selfcal/obsmodel.h"
#include "selfcal/passdet.h"

/* what one estimation needs, copied at submission (a reload meanwhile does
 * not change a job in flight) */
typedef struct {
    double lat_deg, lon_deg, h_m;
    int gravity, sun_moon, light_time, estimate_dt, weights_from_data, max_iter;
    double sigma[3], edit_k;
    double normal_point_s;  /* > 0: passes of more than normal_point_min_obs
                               samples are solved from normal points of
                               this bin (lib/npoint.c) */
    long normal_point_min_obs;
    int prep_enable;        /* 1: the preprocessing before the solve, at
                               most prep.iterations rounds (sc_pass_solve,
                               as selfcal-replay) */
    prepconf prep;          /* steps, station height and latitude set */
    double eop[3];          /* UT1-UTC (s), xp, yp (rad) at mid-pass */
    double camp_bin_s;      /* > 0: the campaign's normal points of this
                               bin are formed from what the solve saw
                               (scd_job.pts); 0: none */
    int report_keep;        /* passes' reports kept in report_dir/archive */
    report_history_entry history[SCD_FUSE_HISTORY];  /* the report's history
                                                        plot (scd_fuse.h) */
    int n_history;
    char report_dir[512];   /* "": none; else reports go to
                               report_dir/latest/ (report.json, report.html,
                               pass.tdm) after every estimated pass */
} scd_est_params;

typedef struct {
    sc_pass_info info;
    const sc_obs *obs;      /* the pass buffer (scd_pass owns it) */
    long n;
    int buf;                /* buffer index, handed back with the result */
    double c[SCD_NC];       /* corrections in effect during the pass */
    scd_est_params par;
    /* filled by the worker */
    scd_pass_rec rec;        /* id left 0 */
    sc_prep_stats prep_st;  /* the pipeline's last round (prep_enable) */
    int prep_rounds;        /* pipeline rounds run (0: pipeline off) */
    int n_np;               /* normal points solved (0: all samples) */
    sc_npoint_stats np_st;  /* of the last round's compression */
    int np_nominal[2];      /* samples per full bin: range, angles */
    const char *why;        /* the estimator's reason on failure */
    int buf_held;           /* 1: the worker still reads the pass buffer
                               (the report's TDM export); it is given back
                               by scd_worker_released, not with the result */
    double run_s;           /* wall time of the estimation */
    int eop_quality;        /* what par.eop rests on (scd_eop.h) */
    scd_met_used met;       /* the meteorology in par.prep (scd_met.h) */
    int link_only;          /* 1: a pass below the single-pass elevation
                               limit: preprocessed (the first round's
                               cut-off at the configured one) for its
                               campaign points; its own solve is not fused */
    /* the campaign's points (par.camp_bin_s > 0), malloc'd by the worker,
     * freed by the receiver: NULL when none could be formed */
    sc_obs *pts;
    double (*pts_sigma)[3];
    double (*pts_refr_de)[2];   /* NULL, or per point dD/dE (m/rad), dB/dE
                                   (rad/rad) of the refraction removed */
    double pts_e0;              /* the E0 that refraction was evaluated at
                                   (rad, the pass's frame: with c) */
    int n_pts;
} scd_job;

/* scd_worker_archive_name - the directory name of a pass's archived
 * report under report_dir/archive: "pass-YYYYmmddTHHMMSSZ" of its start
 * (UTC, ERFA's leap seconds); 0, or -1 */
int scd_worker_archive_name(sc_epoch t_start, char *buf, size_t n);

/* estimator function (replaceable for tests: a fake that sleeps) */
typedef void (*scd_worker_fn)(scd_job *job, const sc_leap_table *lt);

/* scd_worker_init - queue of depth jobs; fn NULL = scd_worker_estimate.
 * lt may be NULL (ERFA's leap table).  Return 0 or -1. */
int scd_worker_init(int depth, scd_worker_fn fn, const sc_leap_table *lt);
void scd_worker_fini(void);

/* scd_worker_submit - queue a copy of *job; 0, or -1 when the queue is full */
int scd_worker_submit(const scd_job *job);
/* scd_worker_result - take one finished job; 1 got one, 0 none */
int scd_worker_result(scd_job *job);
/* scd_worker_released - a pass buffer the worker no longer reads (of a job
 * whose result had buf_held); 1 got one in *buf, 0 none */
int scd_worker_released(int *buf);
/* eventfd readable when results wait (for ppoll); scd_worker_ack clears it */
int scd_worker_fd(void);
void scd_worker_ack(void);
/* jobs queued or running (0 = idle) */
int scd_worker_busy(void);

/*
 * scd_worker_estimate - the estimation itself: pass -> record (used by the
 * thread), through sc_pass_solve (selfcal/passsolve.h), the call
 * selfcal-replay makes: with par.prep_enable the preprocessing and the
 * solve in rounds until the biases settle (at most prep.iterations), each
 * round's refraction and cut-off at the previous round's E0 and R0; with
 * par.normal_point_s > 0 and more than normal_point_min_obs samples each
 * round's solve sees the normal points of the (preprocessed) pass,
 * weighted sigma / sqrt(samples per full bin).  The pass buffer job->obs
 * is not changed.  The result is selfcal-replay's --config (and
 * --normal-points) on the same pass, to the last bit (test_scd_worker).
 */
void scd_worker_estimate(scd_job *job, const sc_leap_table *lt);

#endif
