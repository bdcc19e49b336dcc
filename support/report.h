/*
 * report.h - the calibration report of one pass: DIR/report.json (schema
 * in docs/report-schema.md) and DIR/report.html, one self-contained page
 * (no network, inline SVG) with the residuals before and after the fit,
 * against UTC, the residuals after the fit against elevation and
 * azimuth, their histograms in units of the weights' sigmas with N(0, 1),
 * the sky track with the edited points, the bias estimates with 1- and
 * 3-sigma bars (and the true biases when the input carries them), the
 * fused estimate's history over several passes, the correlation matrix as
 * a heat map and the observability warnings in words.
 *
 * The per-observation residuals are recomputed here from the result with
 * the estimator's own model (sc_propagate + sc_obs_predict), both at the
 * solution's orbit: "before" without the biases (the measurements against
 * the orbit alone, so R0, A0, E0 show as offsets and dT as range rate x
 * dT), "after" with them.
 *
 * Tools code (not lib/): it may allocate and do I/O.  Prefix report_.
 */
#ifndef SELFCAL_TOOLS_REPORT_H
#define SELFCAL_TOOLS_REPORT_H

#include <stddef.h>

#include "jsonw.h"
#include "obsfile.h"
#include "selfcal/estimate.h"
#include "selfcal/time.h"

#define REPORT_WARN_MAX 16
#define REPORT_WARN_LEN 240

/* one observation's residuals z - (h + bias): range m, azimuth rad
 * (wrapped to (-pi, pi]), elevation rad; NaN where the channel is missing */
typedef struct {
    double t_s;                   /* time tag - T0, s */
    double before[3];             /* the solution's orbit, no biases */
    double after[3];              /* the solution, biases applied */
    unsigned char edit;           /* SC_EDIT_* flags at the solution */
} report_resid;

/*
 * report_residuals - residuals of every observation at the solution's
 * orbit without the biases ("before": observed - modelled at the tag as
 * recorded) and with them ("after": observed - (modelled at tag - dT +
 * bias), the estimator's own residual), with the estimator's model.
 * Given: ec, st, fr, obs[n] as given to sc_estimate; res its result;
 * edit[n] its edit flags (NULL: none).
 * Returned: out[n].
 * Status: SC_OK; propagation / observation-model errors (out untouched).
 * Notes: without a time-tag bias, before = after + (R0, A0, E0) to
 * rounding; the orbit both are taken at has absorbed what of the biases
 * it could (one pass: most of A0, correlation 1.0), so "before" shows
 * the biases the fit separated, not the raw track's distance from truth.
 */
int report_residuals(const sc_est_config *ec, const sc_station *st, const sc_iframe *fr,
                     const sc_obs *obs, int n, const sc_est_result *res,
                     const unsigned char *edit, report_resid *out);

/* one pass of a fused series: the pass's own estimate and the fused one
 * after it (R0 m, A0 rad, E0 rad, dT s) */
typedef struct {
    char label[64];               /* e.g. the pass's start, UTC */
    int np;                       /* 3, or 4 with dT */
    double bias[4], sigma[4];
    double fused_bias[4], fused_sigma[4];
} report_history_entry;

typedef struct {
    const char *tool;             /* "selfcal-replay 0.1.0" */
    const char *source;           /* the observation file */
    const sc_leap_table *lt;      /* for UTC text (NULL: ERFA's table) */
    double station_llh[3];        /* lat deg, lon deg, h m (for the text) */
    const sc_station *st;
    const sc_iframe *fr;
    const sc_est_config *ec;
    const sc_obs *obs;
    int n;
    const sc_est_result *res;
    int status;                   /* what sc_estimate returned */
    const unsigned char *edit;    /* sc_estimate's edit[] (may be NULL) */
    const char *model_text;       /* one line on the models (may be NULL) */
    const char *const *extra_warnings; /* shown after the estimator's */
    int n_extra_warnings;
    const report_history_entry *history; /* n_history >= 2: history plot */
    int n_history;
    int full_series;              /* 1: every observation in report.json's
                                     residual and sky-track series; 0 (the
                                     default, selfcald's): at most
                                     REPORT_SERIES_MAX, report_series_pick */
    int have_truth;               /* 1: truth_bias holds the true zero
                                     values (report_truth_from_meta) */
    double truth_bias[4];         /* R0 m, A0 rad, E0 rad, dT s */
} report_input;

/*
 * report_truth_from_meta - the true biases a simulated observation file
 * states in its header ("# bias: range_m= az_mrad= el_mrad= dt_s=", the
 * key selfcal-sim writes, docs/obs-format.md).
 * Given: m (may be NULL).  Returned: bias[4] = R0 m, A0 rad, E0 rad, dT s
 * (dT 0 when the field is absent); untouched when absent.
 * Return: 0 found (range_m, az_mrad and el_mrad all finite numbers), -1 not.
 */
int report_truth_from_meta(const obsfile_meta *m, double bias[4]);

/* the normalised residuals' histogram: z = residual / sigma of the kept
 * (not edited) points of each component, in REPORT_HIST_BINS bins of
 * REPORT_HIST_BIN_Z over [-REPORT_HIST_Z_MAX, REPORT_HIST_Z_MAX) */
#define REPORT_HIST_Z_MAX 5.0
#define REPORT_HIST_BIN_Z 0.25
#define REPORT_HIST_BINS 40

typedef struct {
    double sigma[3];              /* z's unit: m, rad, rad */
    int count[3][REPORT_HIST_BINS]; /* bin b: [-Z_MAX + b BIN_Z, + BIN_Z) */
    int below[3], above[3];       /* kept points beyond the bins */
    int kept[3];                  /* finite, not edited: the bins + below
                                     + above */
    int beyond3[3];               /* kept points with |z| > 3 */
    int edited[3];                /* finite and edited (not in the bins) */
} report_hist;

/*
 * report_histogram - the histogram of rr[n]'s "after" residuals over
 * sigma[3] (sc_est_result.weight_sigma: the weights of the last
 * iteration, which the editing threshold also scales).
 * Return: SC_OK; SC_EINVAL (a sigma not > 0, n < 0, NULL).
 */
int report_histogram(const report_resid *rr, int n, const double sigma[3], report_hist *h);

/* one tick of a time axis: where (s from T0) and its UTC label */
typedef struct {
    double t_s;
    char label[16];               /* "hh:mm:ss" */
} report_tick;

/*
 * report_utc_ticks - the ticks of a UTC axis over [t_lo, t_hi] (s from
 * t0): whole multiples of the UTC time of day by the smallest step of 1,
 * 2, 5, 10, 15, 20, 30 s, 1, 2, 3, 5, 10, 15, 20, 30 min, 1, 2, 3, 6, 12 h
 * or whole days that gives at most nt intervals, each at its UTC instant
 * (a leap second inside the span makes one interval a second longer; the
 * labels stay true UTC).
 * Given: lt (NULL: ERFA's table), t0, t_lo <= t_hi, nt >= 1, max.
 * Returned: out[0 .. m-1], increasing t_s; date (n bytes): "YYYY-MM-DD",
 * t_lo's UTC date, and " to YYYY-MM-DD" when t_hi's differs.
 * Return: m (0 .. max), or -1 (an epoch the time code refuses).
 */
int report_utc_ticks(const sc_leap_table *lt, sc_epoch t0, double t_lo, double t_hi, int nt,
                     report_tick *out, int max, char *date, size_t n);

/* the most observations report.json's series hold by default: 5000
 * points of ~290 bytes is ~1.5 MB, where a 2e6-point pass in full is
 * ~0.57 GB (docs/report-schema.md, "Decimation") */
#define REPORT_SERIES_MAX 5000

/*
 * report_series_pick - the observations report.json keeps when n > max:
 * the first and the last; every edited one (rr[j].edit != 0) up to max/4,
 * evenly thinned beyond; and, in (max - the above)/13 equal buckets of
 * time, each bucket's first observation and, for each of the six residual
 * series (before and after, range / azimuth / elevation), its smallest
 * and its largest value - so the extremes and the edited points survive
 * and the series keep their shape.  rr may be NULL (no residuals: the
 * sky track only; buckets of one).
 * Given: rr[n] (or NULL), n >= 1, max >= 64.
 * Returned: idx[0 .. m-1], increasing (idx holds n).  Return: m (<= max,
 * = n when n <= max), or -1 out of memory.
 */
int report_series_pick(const report_resid *rr, int n, int max, int *idx);

/*
 * report_warning_texts - the estimator's quality flags and bias-orbit
 * correlations as sentences with their numbers (the texts selfcal-replay
 * prints).  Returns how many were written to out (at most max).
 */
int report_warning_texts(const sc_est_result *e, char out[][REPORT_WARN_LEN], int max);

/*
 * The JSON schema every selfcal JSON document follows (docs/report-schema.md):
 * report.json, selfcal-replay --json (one arc, several arcs, multi-arc),
 * selfcalctl --json.  Every document's first member is "schema":
 * REPORT_SCHEMA, its second "kind" (what document it is).  The blocks
 * shared by them are written by these functions only, so the same
 * quantity has the same key and type everywhere.
 */
#define REPORT_SCHEMA "selfcal-report/2"

/* "schema": REPORT_SCHEMA and "kind": kind (an object open in w) */
void report_json_head(jsonw *w, const char *kind);

/* key: {"range_m", "azimuth_mrad", "elevation_mrad"[, "time_tag_s"]} from
 * v = R0 m, A0 rad, E0 rad[, dT s]; with_dt: the fourth member too */
void report_json_rae(jsonw *w, const char *key, const double *v, int with_dt);

/* key: {"range", "azimuth", "elevation"} integer counts */
void report_json_counts(jsonw *w, const char *key, const int n[3]);

/* key: {"range", "azimuth", "elevation"[, "time_tag"]} plain numbers
 * (dimensionless, e.g. correlations) */
void report_json_components(jsonw *w, const char *key, const double *v, int with_dt);

/*
 * report_json_estimate - the members of one single-arc estimate (an object
 * open in w): status, reason, converged, iterations, bias, sigma,
 * correction, rms, mean_residual, n_obs, n_used, n_edited,
 * variance_factor, rcond, arc_s, max_elevation_deg,
 * bias_orbit_correlation, correlation, quality_flags, warnings (the
 * estimator's, then extra[n_extra]), state0 (fr, lt for its epoch).
 */
void report_json_estimate(jsonw *w, const sc_est_result *e, int status, const sc_iframe *fr,
                          const sc_leap_table *lt, const char *const *extra, int n_extra);

/*
 * report_json_state - "state0": {"t0_utc", "inertial_frame", "inertial":
 * {"r_m", "v_m_s"}[, "inertial_sigma": {"r_m", "v_m_s"}], "ecef": {"r_m",
 * "v_m_s"}} for the state x[6] at fr's T0 (sigma may be NULL).
 */
void report_json_state(jsonw *w, const sc_iframe *fr, const sc_leap_table *lt,
                       const double x[6], const double *sigma);

/*
 * report_write - write DIR/report.json and DIR/report.html (DIR is
 * created if missing; each file is written to a temporary name and
 * renamed, so a reader never sees half a report).
 * Return: 0 ok; -1 error with msg (of n bytes) naming the file.
 */
int report_write(const char *dir, const report_input *in, char *msg, size_t n);

#endif
