/*
 * selfcal/passdet.h - pass detection for the daemon: a small state machine
 * fed one merged sample at a time (time, elevation, tracking, target id).
 *
 * A pass begins with a sample taken while the radar is tracking and the
 * elevation is at or above the mask; it ends at loss of track, a change of
 * target, a drop below the mask by more than the hysteresis (samples
 * between the two stay in the pass), or a gap between samples longer than
 * max_gap_s.  An ended pass is classified: usable, too short, too low, too
 * few points (issue 7).  No heap, no I/O.
 *
 * For a recorded file: sc_arc_split cuts a time-ordered observation array
 * into arcs (passes) at gaps longer than a threshold (issue 12).
 */
#ifndef SELFCAL_PASSDET_H
#define SELFCAL_PASSDET_H

#include "selfcal/obsmodel.h"
#include "selfcal/time.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

typedef struct {
    double mask_rad;          /* elevation mask (default 5 deg) */
    double hysteresis_rad;    /* an open pass ends below mask - this, so
                                 that noise at the mask does not cut it
                                 into pieces (default 0.25 deg, >= 0) */
    double max_gap_s;         /* longer gap ends the pass (default 10 s) */
    double min_duration_s;    /* shorter passes are SC_PASS_TOO_SHORT (120 s) */
    double min_max_el_rad;    /* lower passes are SC_PASS_TOO_LOW (20 deg) */
    long min_points;          /* fewer samples: SC_PASS_TOO_FEW (100) */
} sc_passdet_config;

void sc_passdet_defaults(sc_passdet_config *pc);

/* SC_PASS_END_FLUSH: sc_passdet_flush (shutdown, or a unit gone silent) */
enum { SC_PASS_END_LOSS_OF_TRACK = 1, SC_PASS_END_TARGET_CHANGE, SC_PASS_END_BELOW_MASK,
       SC_PASS_END_GAP, SC_PASS_END_FLUSH };
enum { SC_PASS_USABLE = 0, SC_PASS_TOO_SHORT, SC_PASS_TOO_LOW, SC_PASS_TOO_FEW };

typedef struct {
    sc_epoch t_start, t_end;  /* first and last sample of the pass */
    int target;               /* target id while in the pass */
    long n;                   /* samples in the pass */
    long first_seq;           /* sequence number (feed count) of the first */
    double max_el_rad;
    int end_reason;           /* SC_PASS_END_* */
    int quality;              /* SC_PASS_* */
} sc_pass_info;

typedef struct {
    sc_passdet_config cfg;
    int active;
    sc_pass_info cur;
    long seq;                 /* samples fed so far */
} sc_passdet;

/* sc_passdet_init - Status: SC_OK, SC_EINVAL (bad config, NaN) */
int sc_passdet_init(sc_passdet *pd, const sc_passdet_config *pc);

/* bits of sc_passdet_feed's return value (>= 0) */
enum { SC_PASSDET_ENDED = 1, SC_PASSDET_STARTED = 2, SC_PASSDET_IN_PASS = 4 };

/*
 * sc_passdet_feed - one sample.
 * Given: t (time tag), el_rad (measured elevation), tracking (the unit's
 * tracking/lock status), target (target id; any int).
 * Returned: a combination of SC_PASSDET_* bits: ENDED with *ended filled
 * (the pass ended before this sample); STARTED (this sample begins a pass);
 * IN_PASS (this sample belongs to the current pass).  A sample may end
 * one pass and start the next (a target change).  < 0: SC_EINVAL for NaN,
 * or a time going backwards (the sample is ignored, the state kept).
 */
int sc_passdet_feed(sc_passdet *pd, sc_epoch t, double el_rad, int tracking, int target,
                    sc_pass_info *ended);

/* sc_passdet_flush - end the current pass now (shutdown); returns
 * SC_PASSDET_ENDED with *ended filled, or 0 when no pass is open */
int sc_passdet_flush(sc_passdet *pd, sc_pass_info *ended);

/* sc_pass_quality_text / sc_pass_end_text - static words for the codes */
const char *sc_pass_quality_text(int quality);
const char *sc_pass_end_text(int reason);

/* ---- arcs of a recorded observation array ------------------------------ */

/* the default gap threshold: the longer of SC_ARC_GAP_MIN_S and
 * SC_ARC_GAP_INTERVALS times the median sampling interval */
#define SC_ARC_GAP_MIN_S 60.0
#define SC_ARC_GAP_INTERVALS 10.0

/* one arc: obs[first .. first + n - 1] */
typedef struct {
    long first;               /* index of the arc's first observation */
    long n;                   /* observations in the arc (>= 1) */
    sc_epoch t_start, t_end;  /* its first and last time tags */
    double duration_s;        /* t_end - t_start, s */
    double max_el_rad;        /* highest elevation of an observation with
                                 angles (-inf if none has angles) */
    double gap_before_s;      /* t_start - the previous arc's t_end, s
                                 (0 for the first arc) */
} sc_arc_span;

/*
 * sc_arc_gap_default - the gap threshold sc_arc_split is given by default.
 * Given: obs[n], time-ordered (tags non-decreasing).
 * Returned: *gap_s = max(SC_ARC_GAP_MIN_S, SC_ARC_GAP_INTERVALS x the
 *   median of the n - 1 intervals between consecutive tags), s; for n < 2
 *   SC_ARC_GAP_MIN_S.
 * Status: SC_OK; SC_EINVAL (NULL, n < 0, a non-finite tag, a tag before
 *   the previous one; *gap_s untouched).
 * Notes: no work array: the median is found by bisection on the interval
 *   value (each step counts the intervals at or below the trial value;
 *   ~60 passes over the data), to 1e-9 relative.  A 10 Hz radar gives
 *   60 s; data every 30 s give 300 s.  A LEO pass lasts up to ~20 min and
 *   the same satellite's next pass comes >= ~80 min later, so any gap
 *   between passes is longer; dropouts inside a pass are seconds.
 */
int sc_arc_gap_default(const sc_obs *obs, long n, double *gap_s);

/*
 * sc_arc_split - split a time-ordered observation array into arcs at gaps.
 * Given: obs[n], tags non-decreasing; max_gap_s (s, > 0): consecutive tags
 *   further apart than max_gap_s begin a new arc (a gap of exactly
 *   max_gap_s does not split); max_arcs, the size of arcs[].
 * Returned: *n_arcs, the number of arcs in the data (also when larger than
 *   max_arcs); arcs[0 .. min(*n_arcs, max_arcs) - 1] in time order; they
 *   cover obs[] without overlap.  n == 0 gives *n_arcs = 0.
 * Status: SC_OK; SC_EFULL (more than max_arcs arcs: the first max_arcs
 *   are filled, *n_arcs holds the count needed); SC_EINVAL (NULL pointer,
 *   n < 0, max_arcs < 0, max_gap_s not > 0 or not finite, a non-finite
 *   tag, a tag before the previous one: the input is not time-sorted;
 *   nothing returned).
 * Notes: caller-owned arrays, no allocation.  Only the time tags decide;
 *   an arc's quality (duration, points, elevation) is the caller's to
 *   judge (the estimator's own minimums: sc_est_config.min_obs, min_arc_s).
 */
int sc_arc_split(const sc_obs *obs, long n, double max_gap_s, sc_arc_span *arcs,
                 int max_arcs, int *n_arcs);

SC_END_DECLS

#endif
