/*
 * selfcal/wbpolicy.h - the write-back policy: whether a fused bias
 * estimate justifies changing a unit's zero-value corrections, and to
 * what.  Pure logic (no I/O): the daemon calls it after each fusion and
 * does what it says.
 *
 * Conventions: the unit's physical bias b is what it would show
 * with no correction applied, measured = true + b; a correction register
 * holding c makes it show measured = true + b + c (register scale and sign
 * are configuration, turned into this c by the caller).  The ideal
 * correction is c* = -b.  The residual bias the unit shows now is
 * r = b + c; a change d = c_new - c aims at -r.  Components: 0 range (m),
 * 1 azimuth (rad), 2 elevation (rad), 3 time tag (s).
 */
#ifndef SELFCAL_WBPOLICY_H
#define SELFCAL_WBPOLICY_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

#define SC_WB_N 4

typedef enum { SC_WB_OFF = 0, SC_WB_PROPOSE = 1, SC_WB_AUTO = 2 } sc_wb_mode;

typedef struct {
    sc_wb_mode mode;
    unsigned enabled;          /* bit k: component k may be corrected */
    double max_sigma[SC_WB_N]; /* the estimate's sigma must be below this */
    double k_sigma;            /* |r_k| > k_sigma sigma_k to be significant (3) */
    double min_change[SC_WB_N];/* and |r_k| above this (unit resolution) */
    double max_step[SC_WB_N];  /* one write moves c_k by at most this */
    double max_abs[SC_WB_N];   /* |c_new_k| must stay within this */
    int min_passes;            /* fused from at least this many passes (2) */
    int min_recent_agree;      /* the last passes agreeing (chi-square) (2) */
} sc_wb_config;

/* sc_wb_defaults - mode PROPOSE, range/az/el enabled, limits for a typical
 * tracking radar: sigma below 2 m / 0.05 mrad / 0.05 mrad, change above
 * 0.5 m / 0.01 mrad, step at most 50 m / 2 mrad, |c| within 500 m /
 * 20 mrad; time tag disabled */
void sc_wb_defaults(sc_wb_config *wc);

typedef struct {
    double b[SC_WB_N];         /* fused physical bias estimate */
    double sigma[SC_WB_N];     /* its sigmas */
    double c[SC_WB_N];         /* corrections the unit applies now */
    int n_passes;              /* passes in the fused estimate */
    int n_recent_agree;        /* consecutive latest passes that agreed */
} sc_wb_input;

enum { SC_WB_NONE = 0, SC_WB_DO_PROPOSE = 1, SC_WB_DO_WRITE = 2, SC_WB_REFUSE = 3 };

/* per-component outcome bits */
enum { SC_WB_C_SIGNIFICANT = 1, SC_WB_C_IMPRECISE = 2, SC_WB_C_CLAMPED = 4,
       SC_WB_C_LIMIT = 8 };

typedef struct {
    int action;                /* SC_WB_NONE / DO_PROPOSE / DO_WRITE / REFUSE */
    double c_new[SC_WB_N];     /* corrections to write (= c where unchanged) */
    unsigned changed;          /* bit k: c_new[k] != c[k] */
    unsigned comp[SC_WB_N];    /* SC_WB_C_* per component */
    const char *why;           /* static sentence */
} sc_wb_decision;

/*
 * sc_wb_decide - apply the policy.
 * Returned: *d.  Status: SC_OK, SC_EINVAL: an invalid configuration (a
 * threshold of an enabled component NaN or infinite, max_sigma, max_step,
 * max_abs or k_sigma not above 0, min_change below 0, min_passes or
 * min_recent_agree below 0, an unknown mode) or input (b, c or sigma of an
 * enabled component NaN or infinite, sigma <= 0).  On SC_EINVAL *d is
 * still set (unlike most routines here): action SC_WB_NONE, c_new = c,
 * why saying which rule failed; a NaN threshold would otherwise pass every
 * comparison as "within limits".
 * Notes: REFUSE means a correction is due but would leave the absolute
 * limits: nothing is written and the daemon raises an alarm.  A change
 * larger than max_step is clamped to it (moving toward the target).
 * Components that are not significant keep their value.
 */
int sc_wb_decide(const sc_wb_config *wc, const sc_wb_input *in, sc_wb_decision *d);

SC_END_DECLS

#endif
