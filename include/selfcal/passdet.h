/*
 * selfcal/passdet.h - pass detection for the daemon: a small state machine
 * fed one merged sample at a time (time, elevation, tracking, target id).
 *
 * A pass begins with a sample taken while the radar is tracking and the
 * elevation is at or above the mask; it ends at loss of track, a change of
 * target, a drop below the mask, or a gap between samples longer than
 * max_gap_s.  An ended pass is classified: usable, too short, too low, too
 * few points (DESIGN.md "I/O and the daemon"; issue 7).  No heap, no I/O.
 */
#ifndef SELFCAL_PASSDET_H
#define SELFCAL_PASSDET_H

#include "selfcal/time.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double mask_rad;          /* elevation mask (default 5 deg) */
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

#ifdef __cplusplus
}
#endif
#endif
