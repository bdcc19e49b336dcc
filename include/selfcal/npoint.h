/*
 * selfcal/npoint.h - normal points: a long, dense pass compressed into one
 * point per bin of a few seconds, the practice of satellite laser ranging
 * (ILRS normal points), so that the bias solve costs per bin instead of
 * per sample (a 10-minute pass at 100 Hz: 60,000 samples, 600 points).
 *
 * Run after the preprocessing (prep.h): the outliers edited, the
 * corrections applied.  Each channel (range; azimuth and elevation, which
 * share SC_OBS_NO_ANGLES) is compressed over the bin's samples where it is
 * available; the point's value is the channel's value at the bin's
 * representative time (the mean tag of the bin's samples), with the motion
 * inside the bin accounted for, and its variance is sigma^2 / n for white
 * noise of sigma over n samples (sc_npoint_make, notes 1-3).
 *
 * No heap, no I/O: the caller owns every array.  Prefix sc_npoint_.
 */
#ifndef SELFCAL_NPOINT_H
#define SELFCAL_NPOINT_H

#include "selfcal/obsmodel.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

#define SC_NPOINT_MAX_DEGREE 8    /* local polynomial degree */
#define SC_NPOINT_MAX_HALF 12     /* neighbouring bins on each side */

typedef struct {
    double bin_s;             /* bin length, s (default 1) */
    double phase_s;           /* bins are [t0 - phase + k bin, t0 - phase +
                                 (k+1) bin), t0 the first tag; in [0, bin_s)
                                 (default 0; half the sample interval keeps
                                 the samples of a regular grid off the
                                 edges) */
    int degree;               /* degree of the local fit (default 6,
                                 0..SC_NPOINT_MAX_DEGREE) */
    int half_window;          /* the fit for a bin spans it and this many
                                 bins on each side (default 6: 13 bins;
                                 0..SC_NPOINT_MAX_HALF) ... */
    double half_window_s;     /* ... but no more than this many seconds on
                                 each side: floor(half_window_s / bin_s)
                                 bins when fewer (default 6 s: the 1-s
                                 bins' 6; 0 = half_window whatever the
                                 bins' length).  A fit over a long window
                                 cannot follow a fast-changing azimuth:
                                 with 5-s bins and 6 of them each side
                                 (65 s), a pass above 85 degrees had
                                 azimuth errors of several mrad at the
                                 keyhole; bounded to 15 s, under 0.1 */
    int min_points;           /* a channel with fewer samples in a bin is
                                 not formed there (default 3, >= 1) */
    double sigma[3];          /* per-sample noise sigma of range, azimuth,
                                 elevation (m, rad, rad) for the points'
                                 sigmas; 0 = from the residuals about the
                                 local fit (default 0) */
} sc_npoint_config;

/* what one normal point is made of */
typedef struct {
    int first, count;         /* its bin: input samples first .. first +
                                 count - 1 */
    int n[3];                 /* samples used: range, azimuth, elevation
                                 (0: channel not formed, flagged) */
    double sigma[3];          /* the point's sigma, sigma / sqrt(n): m, rad,
                                 rad (0 where not formed) */
    double rms[3];            /* rms of the bin's samples about the local
                                 fit (diagnostic) */
} sc_npoint_info;

typedef struct {
    int n_in;                 /* samples given */
    int n_bins;               /* bins holding at least one sample */
    int n_out;                /* points returned (a channel formed) */
    int n_short[3];           /* bins where a channel had samples but fewer
                                 than min_points (R, A, E) */
    int n_unfit[3];           /* bins where the local fit had fewer than
                                 degree + 2 samples or was singular */
} sc_npoint_stats;

/* caller-owned work space, one per bin (its contents are npoint.c's):
 * each bin's moments, so that a window's fit costs per bin, not per
 * sample */
typedef struct {
    double m[2][2 * SC_NPOINT_MAX_DEGREE + 1];   /* sums of v^j */
    double my[3][SC_NPOINT_MAX_DEGREE + 1];      /* sums of (x - ref) v^j */
    double ref[3], az_last, az_end, tb, tsum;
    int n[2], n_time;
} sc_npoint_bin;

/* sc_npoint_defaults - 1 s bins, phase 0, degree 6 over 13 bins, at
 * least 3 samples per channel, sigmas from the residuals */
void sc_npoint_defaults(sc_npoint_config *c);

/*
 * sc_npoint_make - compress a pass into normal points.
 *
 * Given:
 *   c        configuration (above)
 *   obs[n]   the pass after preprocessing, tags non-decreasing; a channel
 *            is available where its SC_OBS_NO_RANGE / SC_OBS_NO_ANGLES
 *            flag is clear (the estimator's rule); azimuth in rad,
 *            wrapped to [0, 2pi) or unwrapped (continuous)
 *   cap      room in out[], info[] and work[]: at least the number of
 *            non-empty bins (n is always enough; span / bin_s + 2 also)
 *   work[cap] scratch (the bins' moments; undefined on return)
 * Returned:
 *   out[0 .. *n_out-1]   one point per bin where a channel was formed, in
 *            time order: t the mean tag of the bin's samples (those with
 *            any channel available), range_m / az_rad / el_rad the
 *            channels' values at t, flags SC_OBS_NO_RANGE or
 *            SC_OBS_NO_ANGLES where that channel was not formed (nothing
 *            else: EDITED / REPLACED marks stay with the samples)
 *   info[0 .. *n_out-1]  what each point is made of, and its sigmas
 *   *s       statistics
 * Status: SC_OK; SC_EFULL (more non-empty bins than cap); SC_EINVAL
 *   (NULL, n < 0, bad configuration, a NaN or infinite value in an
 *   available channel, tags decreasing).  On error nothing is written.
 *
 * Notes:
 *   1. Why a local fit plus the mean of the residuals.  A plain mean of
 *      a channel over a bin of length T carries a curvature error: for
 *      x(t) = x(tc) + v (t - tc) + a (t - tc)^2 / 2 the mean of uniform
 *      samples is x(tc) + a T^2 / 24.  For the azimuth of a pass whose
 *      highest elevation is 85 deg (800 km: closest approach 70 km in
 *      horizontal distance, az rate 0.11 rad/s), a reaches 7e-3 rad/s^2:
 *      2.9e-4 rad at T = 1 s, twenty times the point's own sigma (0.14
 *      mrad / sqrt(100) = 1.4e-5 rad).  The value at tc of a polynomial
 *      fitted to the bin alone has no such error, but its variance is
 *      larger than sigma^2 / n (2.25 times for a quadratic at the centre
 *      of uniform samples).  This routine does both: a polynomial p of
 *      `degree` is fitted to the channel over the bin and half_window bins
 *      on each side (the window W), and the point is
 *        p(tc) + mean over the bin of (x_i - p(t_i))
 *          = mean(x_i) - sum_k>=1 c_k mean(u_i^k),
 *      the plain mean less the fit's motion between the samples and tc.
 *      Its error is the within-bin variation of the fit's model error
 *      only; a polynomial of degree <= `degree` is reproduced exactly.
 *   2. Variance and the choice of degree and window (computed for 100
 *      samples per bin, uniform, window centred; "error" for an azimuth
 *      atan(k t) with k = 0.107 /s, the 85-degree pass):
 *        degree 2 over  5 bins: variance x 1.020, error 1.1e-5 rad
 *        degree 4 over  5 bins: variance x 1.081, error 2.7e-7 rad
 *        degree 6 over 13 bins: variance x 1.013, error 1.2e-6 rad
 *        degree 6 over 17 bins: variance x 1.006, error 4.1e-6 rad
 *      (the correction's noise comes from the fit's coefficients k >= 1
 *      weighted by the bin's moments ~ (T / W)^k: a longer window makes it
 *      smaller, a higher degree keeps the model error down).  The default,
 *      degree 6 over 13 bins, leaves 1.3 % extra variance, mostly at high
 *      frequency (neighbouring points anticorrelated by ~0.02), which a
 *      smooth orbit fit averages down, and an error below a tenth of the
 *      point's sigma at the keyhole's 85 deg.  That holds for 1-s bins;
 *      the window is bounded in time too (half_window_s, 6 s each side),
 *      since 13 bins of 5 s (65 s) cannot follow the keyhole: on an
 *      86-degree pass at 2 Hz (az = pi/2 + atan(0.133 t)) 6.9 mrad off,
 *      150 point sigmas; bounded to 15 s (one bin each side) 0.136 mrad,
 *      2.4 of the point's sigmas (test_npoint).  Long bins through a pass
 *      above 80 degrees therefore still carry an error of the order of
 *      their noise: use bins of 2 s or less there.  A window shortened
 *      this way has a larger variance (x 1.70 for 5-s bins at 2 Hz), which
 *      the point's sigma carries: info[].sigma = sigma sqrt(f / n), f the
 *      variance factor of the fit in closed form; a full window's f (1.013
 *      above) is left out, as it always was.  info[].sigma =
 *      sigma / sqrt(n) with the configured sigma, or with the rms of the
 *      bin's residuals about the fit (n / (n - 1) corrected) when sigma is
 *      0 (then 0 for a single sample).  The estimator weights each
 *      component with one sigma (sc_est_config): a caller gives it
 *      sigma / sqrt(n_nominal) and keeps the bins nearly full (min_points
 *      near n_nominal); points from partial bins are then over-weighted by
 *      n_nominal / n.
 *   3. Bins: by tag, k = floor((t - t0 + phase_s) / bin_s); only non-empty
 *      bins exist.  A gap inside a bin is no problem (the fit covers it);
 *      a window takes the bins k - h .. k + h that exist (h half_window,
 *      or fewer under half_window_s), so it never spans more than
 *      (2 h + 1) bin_s.  A
 *      channel is formed in a bin when it has at least min_points samples
 *      there and the window at least degree + 2 (one degree of freedom
 *      left) and a non-singular fit; otherwise it is flagged (n_short /
 *      n_unfit) and a point with neither channel formed is left out.
 *   4. Azimuth: unwrapped sample by sample inside each window (a step is
 *      taken the shorter way round, so the rate must stay below pi per
 *      sample interval), fitted and averaged on that branch, and returned
 *      on the branch of the bin's first sample; when that sample is in
 *      [0, 2pi) the point is folded into [0, 2pi) too.
 *   5. Cost O(n degree) per call plus O(bins (2 half_window + 1)
 *      degree^2): each sample is summed once into its bin's moments (in
 *      work[]), a window's moments are its bins' moved to the centre of
 *      the point's bin by the binomial theorem (whole bins, so the 2 h + 1
 *      shift matrices are made once per call: up to 30 kB of stack at
 *      degree 8 and 12 bins each side), and the fit is evaluated at tc.
 * References: ILRS normal point algorithm (Sinclair, "Re: SLR normal point
 *   algorithm", ILRS, 1997): bins of fixed length, the fit residuals
 *   averaged and added back to the fit at the mean epoch.
 */
int sc_npoint_make(const sc_npoint_config *c, const sc_obs *obs, int n, sc_obs *out,
                   sc_npoint_info *info, sc_npoint_bin *work, int cap, int *n_out,
                   sc_npoint_stats *s);

SC_END_DECLS

#endif
