/*
 * selfcal/prep.h - preprocessing of one pass before the bias solve (seed
 * 1.1, its Fig. 2), in order:
 *   1 azimuth wrap correction (unwrap; keyhole: no azimuth above a limit)
 *   2 random-error statistics (variate differences, polynomial residuals)
 *   3 outlier detection and replacement (sliding polynomial, k-sigma or
 *     Hampel; isolated outliers replaced and flagged, long runs cut)
 *   4 known systematic corrections (pointing model, range scale / offset)
 *   5 time-tag corrections (fixed latency; tag reference for the model)
 *   6 tropospheric refraction (ray-traced table or P.834 + Saastamoinen),
 *     optional ionospheric range delay
 *   7 low-elevation cut-off
 * Each step is a function with an enable flag and its own statistics.
 * Everything works in place on the caller's sc_obs array and caller-owned
 * work arrays (sc_prep_work); no heap, cost linear in the number of points.
 *
 * Removal never deletes: a removed point (or channel) is flagged
 * SC_OBS_EDITED plus SC_OBS_NO_RANGE and/or SC_OBS_NO_ANGLES, which the
 * estimator skips; a replaced value is flagged SC_OBS_REPLACED.
 * Sign convention everywhere: measured = true + effect; the corrections
 * subtract the effect.
 */
#ifndef SELFCAL_PREP_H
#define SELFCAL_PREP_H

#include "selfcal/obsmodel.h"
#include "selfcal/refraction.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

/* channels, and the per-point channel marks of sc_prep_work.mark */
enum { SC_PREP_RANGE = 0, SC_PREP_AZ = 1, SC_PREP_EL = 2 };
enum { SC_PREP_MARK_RANGE = 1, SC_PREP_MARK_AZ = 2, SC_PREP_MARK_EL = 4 };

/* largest sliding window and fit degree */
#define SC_PREP_MAX_WINDOW 512
#define SC_PREP_MAX_DEGREE 7
#define SC_PREP_MAX_DIFF 10

/* caller-owned work space for a pass of up to cap points */
typedef struct {
    int cap;
    double *t;                /* cap: tag, s from the first observation */
    double *fit;              /* cap: sliding-fit values of one channel */
    double *scratch;          /* cap: differences, medians */
    unsigned char *mark;      /* cap: SC_PREP_MARK_* of suspected outliers */
    sc_refr_table *table;     /* the refraction table (ray model) */
} sc_prep_work;

/* ---- step 1 --------------------------------------------------------- */
typedef struct {
    int enable;               /* default 1 */
    double keyhole_el_rad;    /* above this measured elevation the azimuth
                                 channel is not used (default 85 deg; >=
                                 pi/2 = never) */
} sc_prep_unwrap_config;

typedef struct {
    int n_crossings;          /* 0/2pi crossings unwrapped (either way) */
    int n_keyhole;            /* points whose angles were dropped */
    double az_min_rad, az_max_rad; /* the unwrapped azimuth's span */
} sc_prep_unwrap_stats;

/*
 * sc_prep_unwrap - make the azimuth continuous: a[i] = a[i-1] + wrap_pi(
 * raw[i] - raw[i-1]), so any number of crossings of north in either
 * direction; the first point keeps its value in [0, 2pi).
 * Given: c; obs[n] in time order.  Returned: obs[].az_rad unwrapped (may
 *   leave [0, 2pi): the estimator wraps its residuals); points above the
 *   keyhole flagged SC_OBS_NO_ANGLES | SC_OBS_EDITED; *s.
 * Status: SC_OK; SC_EINVAL (NULL, n < 0, NaN azimuth).
 * Notes: a step between two samples is taken as the shorter way round, so
 *   the azimuth rate must stay below pi per sample interval outside the
 *   keyhole (at 10 Hz: 31 rad/s; a LEO at 89.9 deg elevation turns at 6).
 *   The keyhole only drops data: the unwrapped azimuth runs on through it.
 *   Both channels are dropped since sc_obs has no azimuth-only flag.
 */
int sc_prep_unwrap(const sc_prep_unwrap_config *c, sc_obs *obs, int n,
                   sc_prep_unwrap_stats *s);

/* ---- step 2 --------------------------------------------------------- */
typedef struct {
    int enable;               /* default 1 */
    int diff_order;           /* k of the variate-difference method
                                 (default 6; 1..SC_PREP_MAX_DIFF) */
    int fit_degree;           /* polynomial-residual method (default 3) */
    int fit_window;           /* points per fit block (default 32) */
    double max_gap_s;         /* a larger gap between tags splits the pass
                                 into segments (default 2 s) */
} sc_prep_noise_config;

typedef struct {
    double sigma_vd[3];       /* sqrt(mean (D^k x)^2 / C(2k, k)) over the
                                 differences of unmarked points: m, rad, rad */
    double sigma_mad[3];      /* 1.4826 median |D^k x| / sqrt(C(2k, k)):
                                 the robust first estimate */
    double sigma_fit[3];      /* polynomial-fit residuals, unmarked points */
    double sigma[3];          /* the one used by step 3: sigma_vd when
                                 outlier marks exist, else sigma_mad */
    int n_diff[3], n_fit[3];  /* differences / points used */
    double step_s;            /* nominal sample interval (median) */
} sc_prep_noise_stats;

/*
 * sc_prep_noise - random-error statistics per channel (range, azimuth,
 * elevation), on points without SC_OBS_NO_* flags and without marks.
 * Given: c; obs[n] (azimuth unwrapped); w->t[] filled (sc_prep_times),
 *   w->mark[] (0 = none; marks from sc_prep_outliers exclude points).
 * Returned: *s.  Work: w->scratch.
 * Status: SC_OK; SC_ENODATA (a channel has fewer than 2k + 10 usable
 *   differences: its sigmas are 0); SC_EINVAL (bad config, NULL).
 * Notes:
 *   1. Variate differences: for white noise of variance s^2, D^k x has
 *      variance C(2k, k) s^2; a smooth signal's k-th difference is
 *      ~ (h w)^k times its size (h the interval, w its angular frequency).
 *      k = 6: exact for polynomials to degree 5 (the seed's initial-orbit
 *      fit uses degree 5 over 300 s: a pass is that smooth); at 10 Hz on
 *      the seed's pass h w < 0.005 outside the keyhole, so the signal's
 *      D^6 is < 1e-13 of the angles and range; k = 2 would leave 0.5 m of
 *      range D^2 against 12 m of noise D^2 (a 2 % bias of sigma^2).  The
 *      statistical cost of k is small: the relative sd of the sigma
 *      estimate is sqrt(C(4k, 2k) / C(2k, k)^2 / (2n)): 1.07 % (k = 3),
 *      1.26 % (k = 6) for n = 10,000.
 *   2. Only differences over k + 1 consecutive, evenly spaced points
 *      (within 10 % of the nominal interval) count: gaps never bridge.
 *   3. Fit residuals: blocks of fit_window points, sum r^2 / (n - blocks
 *      (degree + 1)).
 *   4. Noise-free data: the sigmas are the rounding (or exactly 0 for an
 *      exactly representable series), never NaN; step 3 then tests
 *      against its floor.
 */
int sc_prep_noise(const sc_prep_noise_config *c, const sc_obs *obs, int n,
                  sc_prep_work *w, sc_prep_noise_stats *s);

/* ---- step 3 --------------------------------------------------------- */
typedef enum {
    SC_PREP_OUTLIER_POLY = 0,   /* |r| > k sigma (sigma from step 2) */
    SC_PREP_OUTLIER_HAMPEL = 1  /* |r - median| > k 1.4826 MAD per block,
                                   the fit started least-trimmed (refit
                                   without the 25 % largest residuals);
                                   more false alarms than POLY (a MAD of 32
                                   residuals is uncertain by ~20 %) */
} sc_prep_outlier_method;

typedef struct {
    int enable;               /* default 1 */
    sc_prep_outlier_method method;  /* default POLY */
    int window;               /* points per fit block (default 32) */
    int degree;               /* default 3 */
    double k_sigma;           /* default 5 */
    int max_run;              /* longer runs of outliers are cut, shorter
                                 ones replaced (default 3) */
    int max_iter;             /* refit rounds (default 5) */
    double max_gap_s;         /* segments as in step 2 (default 2 s) */
    double sigma_floor[3];    /* the least sigma the test uses, m rad rad:
                                 the test is |r| > k max(sigma, floor)
                                 (HAMPEL: k max(1.4826 MAD, floor)); default
                                 SC_PREP_SIGMA_FLOOR_FRAC times the
                                 estimator's default a-priori sigmas
                                 (sc_est_defaults: 5 m, 0.14 mrad), i.e.
                                 0.5 m, 0.014 mrad: a caller whose solve
                                 weights with other a-priori sigmas passes
                                 that fraction of those.  0 leaves only the
                                 numerical floor SC_PREP_SIGMA_MIN_* (note 4
                                 of sc_prep_outliers) */
} sc_prep_outlier_config;

/* the default floor: this fraction of the a-priori sigmas */
#define SC_PREP_SIGMA_FLOOR_FRAC 0.1
#define SC_PREP_SIGMA_FLOOR_RANGE_M (SC_PREP_SIGMA_FLOOR_FRAC * 5.0)
#define SC_PREP_SIGMA_FLOOR_ANGLE_RAD (SC_PREP_SIGMA_FLOOR_FRAC * 0.14e-3)
/* the numerical floor, under any configured one: m, rad */
#define SC_PREP_SIGMA_MIN_RANGE_M 1e-3
#define SC_PREP_SIGMA_MIN_ANGLE_RAD 1e-6

typedef struct {
    int n_replaced[3];        /* values replaced by the fit (per channel) */
    int n_cut[3];             /* values cut in runs longer than max_run */
    int n_runs_cut;           /* such runs */
    int n_unfit;              /* points in segments too short to fit */
    int iterations;           /* refit rounds used (largest channel) */
    double sigma_floor[3];    /* the floor applied: max(c->sigma_floor,
                                 SC_PREP_SIGMA_MIN_*), m rad rad */
    double sigma_used[3];     /* POLY: the sigma of the test, max(step 2's
                                 sigma, floor); HAMPEL: the floor (each
                                 block's MAD sigma, at least this) */
    int floor_active[3];      /* 1: the floor was above the estimated sigma
                                 (POLY: step 2's; HAMPEL: a block's MAD, in
                                 at least one block of the last round) */
} sc_prep_outlier_stats;

/*
 * sc_prep_outliers - detect outliers per channel by a sliding polynomial
 * fit and replace isolated ones / cut long runs.
 * Given: c; sigma[3] (step 2's, m rad rad; used by the POLY method; 0
 *   allowed: a noise-free series' sigma is its rounding);
 *   obs[n]; w->t[] filled; apply (0: only set w->mark[]; 1: also edit).
 * Returned: w->mark[] (the outliers found, SC_PREP_MARK_*); if apply, runs
 *   of at most max_run marked points of a channel replaced by the fit and
 *   flagged SC_OBS_REPLACED, longer runs flagged SC_OBS_EDITED and
 *   SC_OBS_NO_RANGE (range) or SC_OBS_NO_ANGLES (az, el); *s.
 * Status: SC_OK; SC_EINVAL (bad config, NULL, a sigma_floor < 0 or not
 *   finite, a sigma < 0 or not finite with POLY).
 * Notes:
 *   1. The pass is split at gaps > max_gap_s; each segment is covered by
 *      blocks of `window` points every window/2 points; each point is
 *      tested in the block whose centre is nearest (the central half, where
 *      a fit is best), against the block's fit to its unmarked points.
 *      The marks are recomputed from scratch each round until they no
 *      longer change (a burst pulls the first fit; later rounds fit
 *      without it), at most max_iter rounds.
 *   2. A point that is not an outlier is never changed.
 *   3. Cost O(n degree^2) per round.
 *   4. The floor.  Step 2's sigma is the noise; a noise-free series (the
 *      simulator without --sigma, a smoothed track) has a sigma that is
 *      its rounding (5e-15 rad, 3e-7 m for a CSV in um), while the block
 *      fit's residual is the cubic's model curvature (on the seed's 70-deg
 *      pass at 10 Hz up to 0.29 mm, 49 nrad; 4.5 urad in azimuth at 83
 *      deg): a test at k times the rounding cut the range and every
 *      angle of such a pass (6202 and 7526 of its 7526 values).  So the
 *      test's sigma is at least sigma_floor and never below
 *      SC_PREP_SIGMA_MIN_* (1 mm, 1 urad: far above the rounding, below
 *      any radar's noise; a guard against a zero sigma, not a margin for
 *      the curvature near the keyhole, 4.5 urad against its 5-urad test:
 *      the default floor, 14 urad, is that margin).  The default is a tenth
 *      of the a-priori sigma, not the a-priori sigma itself: a radar
 *      measured ten times quieter than the solve assumes is a noise-free
 *      or smoothed series, not noise; but a radar at its a-priori noise
 *      has a step-2 sigma just below it half the time (sd 1.3 %, note 1 of
 *      sc_prep_noise), and a floor there would move its threshold and so
 *      its decisions.  Above the floor the test is what it was without
 *      one, bit for bit.  s->sigma_used / floor_active say which applied.
 */
int sc_prep_outliers(const sc_prep_outlier_config *c, const double sigma[3],
                     sc_obs *obs, int n, sc_prep_work *w, int apply,
                     sc_prep_outlier_stats *s);

/* ---- step 4 --------------------------------------------------------- */
/*
 * Known systematic errors, measured = true + term, the angle terms being
 * functions of the measured (encoder) angles A, E:
 *   dA = az_zero + collimation sec E + nonorth tan E + tilt sin(A - At) tan E
 *   dE = el_zero + tilt cos(A - At) + droop cos E
 *   R_measured = (1 + range_scale) R_true + range_offset
 * Collimation: the beam off the perpendicular to the elevation axis;
 * nonorth: elevation axis not perpendicular to the azimuth axis; tilt: the
 * azimuth axis leaning by `tilt` toward azimuth At (a target toward At is
 * seen higher by the tilt); droop: gravitational flexure.  The tilt terms
 * are first order in the tilt (exact rotation in tests/test_prep.c).
 */
typedef struct {
    double az_zero_rad, el_zero_rad;  /* known encoder zero offsets */
    double collimation_rad, nonorth_rad, droop_rad;
    double tilt_rad, tilt_az_rad;
    double range_scale;               /* dimensionless (1e-6 = 1 ppm) */
    double range_offset_m;
} sc_prep_pointing;

/* sc_prep_pointing_terms - dA, dE (rad) at measured A, E (rad); E must
 * not be +-pi/2 (sec, tan) */
void sc_prep_pointing_terms(const sc_prep_pointing *pm, double az_rad, double el_rad,
                            double *daz_rad, double *del_rad);

typedef struct {
    int enable;               /* default 1 (with a zero model: no change) */
    sc_prep_pointing model;
    double max_el_rad;        /* terms with sec E are not applied above this
                                 (default 89 deg: such points are flagged
                                 NO_ANGLES) */
} sc_prep_syst_config;

typedef struct {
    int n_changed;
    int n_flagged;            /* above max_el_rad */
    double max_daz_rad, max_del_rad, max_drange_m;  /* largest |correction| */
} sc_prep_syst_stats;

/* sc_prep_systematic - subtract the known terms (step 4).
 * Status: SC_OK; SC_EINVAL (NULL, NaN in the model, range_scale <= -1). */
int sc_prep_systematic(const sc_prep_syst_config *c, sc_obs *obs, int n,
                       sc_prep_syst_stats *s);

/* ---- step 5 --------------------------------------------------------- */
typedef struct {
    int enable;               /* default 1 */
    double latency_s;         /* fixed latency of the timing chain: the
                                 recorded tag is late by this (s, default 0) */
    sc_timetag_ref tag_ref;   /* what the corrected tags refer to; passed
                                 to the observation model by the caller
                                 (default SC_TAG_RECEIVE) */
} sc_prep_time_config;

typedef struct {
    int n_changed;
    double shift_s;           /* applied to every tag: -latency */
} sc_prep_time_stats;

/* sc_prep_timetag - t = t_recorded - latency (step 5); w->t[] follows.
 * Status: SC_OK; SC_EINVAL (NULL, NaN, |latency| > 10 s). */
int sc_prep_timetag(const sc_prep_time_config *c, sc_obs *obs, int n, sc_prep_work *w,
                    sc_prep_time_stats *s);

/* ---- step 6 --------------------------------------------------------- */
typedef enum {
    SC_PREP_REFR_RAY = 0,     /* the ray-traced table (refraction.h) for
                                 bending and delay */
    SC_PREP_REFR_FORMULA = 1  /* P.834 bending + Saastamoinen with Chao's
                                 mapping */
} sc_prep_refr_model;

/* one surface meteorology record of a series (sc_prep_refr_config.met) */
typedef struct {
    sc_epoch t;               /* TAI */
    double pressure_hpa, temperature_k, rh_percent;
} sc_prep_met;

/* the default age limit of a met record, s (sc_prep_refr_config) */
#define SC_PREP_MET_MAX_AGE_S 900.0

typedef struct {
    int enable;               /* default 1 */
    sc_prep_refr_model model; /* default RAY */
    sc_refr_atmos atmos;      /* surface meteorology (default standard) */
    const sc_prep_met *met;   /* NULL: atmos for every observation; else a
                                 series of n_met records in time order
                                 (note below sc_prep_refraction) */
    int n_met;
    double met_max_age_s;     /* an observation farther than this from the
                                 record it takes: SC_EDOMAIN (default
                                 SC_PREP_MET_MAX_AGE_S) */
    double el_bias_rad;       /* current estimate of the elevation zero
                                 value E0: refraction is a function of the
                                 true apparent elevation, el - E0 (default
                                 0; the caller iterates with the solve) */
    double range_bias_m;      /* current estimate of R0: the parallax of
                                 the bent ray, p / (R - q), is a function of
                                 the true electrical range R_m - R0 (210 m of
                                 R0 is 8e-9 rad at 5 deg; default 0) */
    int iono;                 /* 1: ionospheric range delay (default 0) */
    double tec_tecu, freq_hz, shell_h_m;  /* vertical TEC, carrier, shell
                                 height (defaults 10 TECU, 5.6 GHz, 350 km) */
} sc_prep_refr_config;

typedef struct {
    int n_changed;
    int n_out_of_range;       /* below SC_REFR_MIN_EL_RAD or range inside
                                 the atmosphere: flagged EDITED|NO_* */
    double n0_units;          /* surface refractivity used (with a met
                                 series: of the last record used) */
    int n_met_used;           /* met records a pass took (0: atmos) */
    double max_met_age_s;     /* the largest |tag - its record's time| */
    double max_del_rad, max_drange_m;  /* largest corrections */
} sc_prep_refr_stats;

/* sc_prep_refraction - subtract bending and delay (step 6); with the RAY
 * model w->table is built first (~1 ms).
 * Status: SC_OK; SC_EINVAL (NULL, bad atmosphere, NULL table with RAY, a
 * met series not in time order or with a value out of range);
 * SC_EDOMAIN (with a met series: an observation farther than
 * met_max_age_s from the record it takes; nothing changed then).
 * Note: with a met series each observation takes the record in force at
 * its tag (the last at or before it; before the series, the first), its
 * pressure, temperature and humidity replacing atmos's (height, latitude
 * and the profile's scale height kept); the table (or Saastamoinen's
 * zenith delays) is rebuilt when the record changes (~1 ms each: a
 * record a minute costs ~15 ms a pass).  A record is a step, not
 * interpolated: surface meteorology moves ~0.1 hPa and 0.1 K a minute,
 * 0.5 mm of range and 0.2 urad at 5 degrees. */
int sc_prep_refraction(const sc_prep_refr_config *c, sc_obs *obs, int n,
                       sc_prep_work *w, sc_prep_refr_stats *s);

/* ---- step 7 --------------------------------------------------------- */
typedef struct {
    int enable;               /* default 1 */
    double min_el_rad;        /* default 5 deg */
    double solve_min_el_rad;  /* a higher cut-off for the bias solve only
                                 (default 0: none); applied the same way,
                                 counted apart */
    double el_bias_rad;       /* the cut is on el - E0 (as step 6) */
} sc_prep_cutoff_config;

typedef struct {
    int n_cut, n_solve_cut;
} sc_prep_cutoff_stats;

/* sc_prep_cutoff - flag EDITED|NO_RANGE|NO_ANGLES below the cut-off.
 * Status: SC_OK; SC_EINVAL (NULL). */
int sc_prep_cutoff(const sc_prep_cutoff_config *c, sc_obs *obs, int n,
                   sc_prep_cutoff_stats *s);

/* ---- the pipeline --------------------------------------------------- */
typedef struct {
    sc_prep_unwrap_config unwrap;
    sc_prep_noise_config noise;
    sc_prep_outlier_config outlier;
    sc_prep_syst_config syst;
    sc_prep_time_config time;
    sc_prep_refr_config refr;
    sc_prep_cutoff_config cutoff;
} sc_prep_config;

typedef struct {
    sc_prep_unwrap_stats unwrap;
    sc_prep_noise_stats noise_first, noise;  /* before / after the outliers */
    sc_prep_outlier_stats outlier;
    sc_prep_syst_stats syst;
    sc_prep_time_stats time;
    sc_prep_refr_stats refr;
    sc_prep_cutoff_stats cutoff;
    int n_in, n_usable;       /* points given; with any channel left */
} sc_prep_stats;

/* sc_prep_defaults - every step on with the defaults above */
void sc_prep_defaults(sc_prep_config *c);

/* sc_prep_times - w->t[i] = obs[i].t - obs[0].t (s).
 * Status: SC_OK; SC_EFULL (n > w->cap); SC_EINVAL. */
int sc_prep_times(const sc_obs *obs, int n, sc_prep_work *w);

/*
 * sc_prep_run - the seven steps in order on one pass.
 * Given: c; obs[n] in time order; w with cap >= n.
 * Returned: obs[] edited in place; *s (zero for steps switched off).
 * Status: SC_OK; a step's error.  On error obs[] may be partly edited
 *   (the caller keeps the raw copy: the pipeline is re-run from raw data
 *   when el_bias_rad is updated).
 * Notes: steps 2 and 3 iterate once: noise (robust MAD) -> outlier marks
 *   -> noise without the marked points (the reported statistics) ->
 *   outliers with that sigma, applied.
 */
int sc_prep_run(const sc_prep_config *c, sc_obs *obs, int n, sc_prep_work *w,
                sc_prep_stats *s);

SC_END_DECLS

#endif
