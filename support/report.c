/*
 * report.c - the calibration report: residuals recomputed with the
 * estimator's model, report.json (docs/report-schema.md) and one
 * self-contained HTML page with inline SVG plots.  See report.h.
 */
#define _POSIX_C_SOURCE 200809L
#include "report.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <fcntl.h>
#include <unistd.h>

#include "jsonw.h"
#include "obsfile.h"
#include "selfcal/constants.h"
#include "selfcal/force.h"
#include "selfcal/frames.h"
#include "selfcal/status.h"

#define MAX_PLOT_POINTS 20000   /* more are thinned for the page (not the JSON) */

/* ------------------------------------------------------------------------ */
/* residuals */

/* propagate x0 over the tags with the estimator's settings, without the
 * STM (RKF error control looks at the state only, so the steps, and the
 * states, are the estimator's own) */
static int
trajectory(const sc_est_config *ec, const sc_iframe *fr, const sc_obs *obs, int n,
           const double x0[6], double dt_s, sc_traj *tr, sc_traj_node **buf)
{
    sc_prop_config pc = ec->prop;
    double pad = 1.0 + fabs(dt_s), t_lo = sc_time_diff(obs[0].t, fr->t0) - pad;
    double t_hi = sc_time_diff(obs[n - 1].t, fr->t0) + pad, step, lo, hi;
    sc_accel_fn f = pc.method == SC_PROP_TWO_BODY ? NULL : sc_force_accel_cb;
    int cap, st = SC_EFULL, tries;
    lo = t_lo < 0.0 ? t_lo : 0.0;
    hi = t_hi > 0.0 ? t_hi : 0.0;
    pc.with_stm = 0;
    step = pc.step_s > 0.0 && pc.step_s < 10.0 ? pc.step_s : 10.0;
    cap = (int)((hi - lo) / step) + 64;
    for (tries = 0; tries < 6 && st == SC_EFULL; tries++, cap *= 4) {
        free(*buf);
        *buf = malloc((size_t)cap * sizeof **buf);
        if (!*buf)
            return SC_EFULL;
        if (sc_traj_init(tr, *buf, cap) < 0)
            return SC_EINVAL;
        st = sc_propagate(&pc, f, (void *)ec->force, x0, 0.0, lo, hi, tr);
    }
    return st;
}

/* observed - (predicted + b) of o's channels (NaN where missing) */
static void
resid3(const sc_obs *o, const sc_obs_pred *p, const double b[3], double r[3])
{
    r[0] = o->flags & SC_OBS_NO_RANGE ? NAN : o->range_m - (p->range_m + b[0]);
    r[1] = o->flags & SC_OBS_NO_ANGLES ? NAN : sc_wrap_pi(o->az_rad - (p->az_rad + b[1]));
    r[2] = o->flags & SC_OBS_NO_ANGLES ? NAN : o->el_rad - (p->el_rad + b[2]);
}

/* both residual sets at the solution's orbit: one trajectory (padded by
 * |dT|), predicted at tag - dT with the biases ("after") and at the tag
 * without them ("before": the same prediction when dT is not estimated) */
static int
residuals_at(const sc_est_config *ec, const sc_station *st, const sc_iframe *fr,
             const sc_obs *obs, int n, const sc_est_result *res, report_resid *out)
{
    static const double zero[3] = {0.0, 0.0, 0.0};
    sc_traj tr;
    sc_traj_node *buf = NULL;
    double dt = res->np > 9 ? res->bias[3] : 0.0;
    int j, s = trajectory(ec, fr, obs, n, res->x0, dt, &tr, &buf);
    for (j = 0; s >= 0 && j < n; j++) {
        const sc_obs *o = &obs[j];
        double t = sc_time_diff(o->t, fr->t0);
        sc_obs_pred p, q;
        s = sc_obs_predict(&ec->obs, st, fr, &tr, t - dt, SC_OBS_WANT_VALUES, &p);
        q = p;
        if (s >= 0 && dt != 0.0)
            s = sc_obs_predict(&ec->obs, st, fr, &tr, t, SC_OBS_WANT_VALUES, &q);
        if (s < 0)
            break;
        resid3(o, &p, res->bias, out[j].after);
        resid3(o, &q, zero, out[j].before);
    }
    free(buf);
    return s < 0 ? s : SC_OK;
}

int
report_residuals(const sc_est_config *ec, const sc_station *st, const sc_iframe *fr,
                 const sc_obs *obs, int n, const sc_est_result *res,
                 const unsigned char *edit, report_resid *out)
{
    report_resid *tmp;
    int j, s;
    if (!ec || !st || !fr || !obs || !res || !out || n < 1)
        return SC_EINVAL;
    tmp = malloc((size_t)n * sizeof *tmp);
    if (!tmp)
        return SC_EFULL;
    for (j = 0; j < n; j++) {
        tmp[j].t_s = sc_time_diff(obs[j].t, fr->t0);
        tmp[j].edit = edit ? edit[j] : 0;
    }
    s = residuals_at(ec, st, fr, obs, n, res, tmp);
    if (s >= 0)
        memcpy(out, tmp, (size_t)n * sizeof *tmp);
    free(tmp);
    return s < 0 ? s : SC_OK;
}

/* ------------------------------------------------------------------------ */
/* the truth, the histogram, the UTC ticks */

int
report_truth_from_meta(const obsfile_meta *m, double bias[4])
{
    double r, a, e, dt;
    if (!m || obsfile_meta_number(m, "bias", "range_m", &r) < 0 ||
        obsfile_meta_number(m, "bias", "az_mrad", &a) < 0 ||
        obsfile_meta_number(m, "bias", "el_mrad", &e) < 0)
        return -1;
    if (obsfile_meta_number(m, "bias", "dt_s", &dt) < 0)
        dt = 0.0;
    bias[0] = r;
    bias[1] = a * 1e-3;
    bias[2] = e * 1e-3;
    bias[3] = dt;
    return 0;
}

int
report_histogram(const report_resid *rr, int n, const double sigma[3], report_hist *h)
{
    int i, j;
    if (!rr || !sigma || !h || n < 0)
        return SC_EINVAL;
    for (i = 0; i < 3; i++)
        if (!(sigma[i] > 0.0) || !isfinite(sigma[i]))
            return SC_EINVAL;
    memset(h, 0, sizeof *h);
    for (i = 0; i < 3; i++) {
        h->sigma[i] = sigma[i];
        for (j = 0; j < n; j++) {
            double z = rr[j].after[i] / sigma[i], b;
            if (!isfinite(z))
                continue;
            if (rr[j].edit & (1u << i)) {
                h->edited[i]++;
                continue;
            }
            h->kept[i]++;
            h->beyond3[i] += fabs(z) > 3.0;
            b = floor((z + REPORT_HIST_Z_MAX) / REPORT_HIST_BIN_Z);
            if (b < 0)
                h->below[i]++;
            else if (b >= REPORT_HIST_BINS)
                h->above[i]++;
            else
                h->count[i][(int)b]++;
        }
    }
    return SC_OK;
}

/* the steps a UTC axis may take, s (then whole days) */
static const int utc_steps[] = {1, 2, 5, 10, 15, 20, 30, 60, 120, 180, 300, 600, 900, 1200,
                                1800, 3600, 7200, 10800, 21600, 43200, 86400};

static double
utc_step(double span, int nt)
{
    size_t k;
    for (k = 0; k < sizeof utc_steps / sizeof utc_steps[0]; k++)
        if (span / utc_steps[k] <= nt)
            return utc_steps[k];
    return 86400.0 * ceil(span / nt / 86400.0);
}

static void
date_text(const sc_civil *c, char *buf, size_t n)
{
    snprintf(buf, n, "%04d-%02d-%02d", c->year, c->month, c->day);
}

/* the epoch of day (days after midnight m0's day) at sod seconds */
static int
utc_at(const sc_leap_table *lt, sc_epoch m0, double day, double sod, sc_epoch *e)
{
    sc_civil c;
    long s = lround(sod);
    /* noon of that day: a leap second moves it by one second only */
    int st = sc_time_to_utc(lt, sc_time_add(m0, day * 86400.0 + 43200.0), &c);
    if (st < 0)
        return st;
    c.hour = (int)(s / 3600);
    c.minute = (int)(s % 3600 / 60);
    c.second = (double)(s % 60);
    return sc_time_from_utc(lt, &c, e);
}

int
report_utc_ticks(const sc_leap_table *lt, sc_epoch t0, double t_lo, double t_hi, int nt,
                 report_tick *out, int max, char *date, size_t n)
{
    sc_civil c0, c1, m;
    sc_epoch m0, e;
    double step, u_lo, u, k;
    int cnt = 0;
    if (!(t_hi >= t_lo) || nt < 1 || max < 0 || !out ||
        sc_time_to_utc(lt, sc_time_add(t0, t_lo), &c0) < 0 ||
        sc_time_to_utc(lt, sc_time_add(t0, t_hi), &c1) < 0)
        return -1;
    m = c0;
    m.hour = m.minute = 0;
    m.second = 0.0;
    if (sc_time_from_utc(lt, &m, &m0) < 0)
        return -1;
    if (date && n) {
        char a[16], b[16];
        date_text(&c0, a, sizeof a);
        date_text(&c1, b, sizeof b);
        if (strcmp(a, b))
            snprintf(date, n, "%s to %s", a, b);
        else
            snprintf(date, n, "%s", a);
    }
    step = utc_step(t_hi - t_lo, nt);
    u_lo = sc_time_diff(sc_time_add(t0, t_lo), m0);   /* ~ UTC seconds of c0's day */
    /* one step either side: a leap second inside the span moves the
     * instants of the labels by a second against the TAI count */
    for (k = floor(u_lo / step) - 1; cnt < max; k++) {
        double day, t;
        unsigned sod;
        u = k * step;
        day = floor(u / 86400.0);
        if (utc_at(lt, m0, day, u - day * 86400.0, &e) < 0)
            return -1;
        t = sc_time_diff(e, t0);
        if (t > t_hi + 1e-6)
            break;
        if (t < t_lo - 1e-6)
            continue;
        sod = (unsigned)lround(u - day * 86400.0);   /* 0 .. 86399 */
        out[cnt].t_s = t;
        snprintf(out[cnt].label, sizeof out[cnt].label, "%02u:%02u:%02u", sod / 3600u % 24u,
                 sod / 60u % 60u, sod % 60u);
        cnt++;
    }
    return cnt;
}

/* ------------------------------------------------------------------------ */
/* warnings in words (the texts selfcal-replay prints) */

int
report_warning_texts(const sc_est_result *e, char out[][REPORT_WARN_LEN], int max)
{
    static const char *const what[4] = {"range", "azimuth", "elevation", "time-tag"};
    unsigned bit;
    int k, n = 0;
    for (k = 0; k < e->np - 6 && n < max; k++)
        if (e->bias_orbit_corr[k] > 0.99)
            snprintf(out[n++], REPORT_WARN_LEN, "%s bias correlated %.4f with the orbit: poorly "
                     "separated on one arc; add a second arc or radar, or a prior", what[k],
                     e->bias_orbit_corr[k]);
    for (bit = 1; bit <= SC_EST_WARN_ILL_CONDITIONED && n < max; bit <<= 1) {
        if (!(e->warn & bit) || bit == SC_EST_WARN_BIAS_CORRELATED)
            continue;
        if (bit == SC_EST_WARN_LOW_ELEVATION)
            snprintf(out[n++], REPORT_WARN_LEN, "highest elevation %.1f deg: %s",
                     e->max_el_rad / SC_DEG_RAD, sc_est_warn_text(bit));
        else if (bit == SC_EST_WARN_HIGH_VARIANCE)
            snprintf(out[n++], REPORT_WARN_LEN, "variance factor %.3g: %s", e->sigma0_sq,
                     sc_est_warn_text(bit));
        else if (bit == SC_EST_WARN_MANY_EDITED)
            snprintf(out[n++], REPORT_WARN_LEN, "edited %d/%d/%d of %d/%d/%d (R/A/E): %s",
                     e->n_edited[0], e->n_edited[1], e->n_edited[2],
                     e->n_used[0] + e->n_edited[0], e->n_used[1] + e->n_edited[1],
                     e->n_used[2] + e->n_edited[2], sc_est_warn_text(bit));
        else
            snprintf(out[n++], REPORT_WARN_LEN, "rcond %.1e: %s", e->rcond,
                     sc_est_warn_text(bit));
    }
    return n;
}

/* ------------------------------------------------------------------------ */
/* shared pieces */

typedef struct {
    const report_input *in;
    report_resid *rr;             /* NULL when the residuals failed */
    int have_solution;
    char warn[REPORT_WARN_MAX][REPORT_WARN_LEN];
    int n_warn;
    int n_est_warn;               /* the first n_est_warn are the estimator's */
    char t0[64];
    int *idx;                     /* the observations report.json's series hold */
    int n_idx;
    report_hist hist;             /* of the "after" residuals (with rr) */
    int have_hist;
} report_ctx;

/* ------------------------------------------------------------------------ */
/* decimation of report.json's series */

#define PICK_PER_BUCKET 13        /* the first, and min and max of 6 series */

static double
resid_value(const report_resid *r, int s)
{
    return s < 3 ? r->before[s] : r->after[s - 3];
}

static void
pick_bucket(const report_resid *rr, int lo, int hi, unsigned char *keep)
{
    int s, j;
    keep[lo] = 1;
    for (s = 0; rr && s < 6; s++) {
        int jmin = -1, jmax = -1;
        for (j = lo; j < hi; j++) {
            double v = resid_value(&rr[j], s);
            if (!isfinite(v))
                continue;
            if (jmin < 0 || v < resid_value(&rr[jmin], s))
                jmin = j;
            if (jmax < 0 || v > resid_value(&rr[jmax], s))
                jmax = j;
        }
        if (jmin >= 0)
            keep[jmin] = keep[jmax] = 1;
    }
}

int
report_series_pick(const report_resid *rr, int n, int max, int *idx)
{
    unsigned char *keep;
    int j, m = 0, n_edit = 0, every, kept = 2, nb, b, per = rr ? PICK_PER_BUCKET : 1;
    if (n <= max) {
        for (j = 0; j < n; j++)
            idx[j] = j;
        return n;
    }
    if (!(keep = calloc((size_t)n, 1)))
        return -1;
    keep[0] = keep[n - 1] = 1;
    for (j = 0; rr && j < n; j++)
        n_edit += rr[j].edit != 0;
    every = n_edit > max / 4 ? (n_edit + max / 4 - 1) / (max / 4) : 1;
    for (j = 0, n_edit = 0; rr && j < n; j++)
        if (rr[j].edit && n_edit++ % every == 0 && !keep[j])
            keep[j] = 1, kept++;
    nb = (max - kept) / per;
    for (b = 0; b < nb; b++)
        pick_bucket(rr, (int)((double)b * n / nb), (int)((double)(b + 1) * n / nb), keep);
    for (j = 0; j < n; j++)
        if (keep[j])
            idx[m++] = j;
    free(keep);
    return m;
}

static const char *const param_names[SC_NP_MAX] = {
    "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s",
    "range_bias_m", "azimuth_bias_rad", "elevation_bias_rad", "time_tag_bias_s"};
static const char *const param_short[SC_NP_MAX] = {
    "x", "y", "z", "vx", "vy", "vz", "R0", "A0", "E0", "dT"};
/* bias k: display scale and unit (m, mrad, mrad, ms) */
static const double bias_scale[4] = {1.0, 1e3, 1e3, 1e3};
static const char *const bias_unit[4] = {"m", "mrad", "mrad", "ms"};
static const char *const bias_name[4] = {"range bias R0", "azimuth bias A0",
                                         "elevation bias E0", "time-tag bias dT"};
static const char *const comp_name[3] = {"range", "azimuth", "elevation"};
static const char *const comp_unit[3] = {"m", "mrad", "mrad"};
static const char *const comp_key[3] = {"range_m", "azimuth_mrad", "elevation_mrad"};

static int
nbias(const sc_est_result *e)
{
    return e->np > 9 ? 4 : 3;
}

/* ------------------------------------------------------------------------ */
/* report.json */

/* the blocks every selfcal JSON document shares (report.h) */

void
report_json_head(jsonw *w, const char *kind)
{
    jsonw_str(w, "schema", REPORT_SCHEMA);
    jsonw_str(w, "kind", kind);
}

void
report_json_rae(jsonw *w, const char *key, const double *v, int with_dt)
{
    jsonw_object(w, key);
    jsonw_num(w, "range_m", v[0]);
    jsonw_num(w, "azimuth_mrad", v[1] * 1e3);
    jsonw_num(w, "elevation_mrad", v[2] * 1e3);
    if (with_dt)
        jsonw_num(w, "time_tag_s", v[3]);
    jsonw_end(w);
}

void
report_json_counts(jsonw *w, const char *key, const int n[3])
{
    int i;
    jsonw_object(w, key);
    for (i = 0; i < 3; i++)
        jsonw_int(w, comp_name[i], n[i]);
    jsonw_end(w);
}

void
report_json_components(jsonw *w, const char *key, const double *v, int with_dt)
{
    int i;
    jsonw_object(w, key);
    for (i = 0; i < 3; i++)
        jsonw_num(w, comp_name[i], v[i]);
    if (with_dt)
        jsonw_num(w, "time_tag", v[3]);
    jsonw_end(w);
}

void
report_json_state(jsonw *w, const sc_iframe *fr, const sc_leap_table *lt, const double x[6],
                  const double *sigma)
{
    double m[3][3], md[3][3], ve[3];
    char t0[64];
    int i;
    obsfile_format_utc(lt, fr->t0, t0, sizeof t0);
    jsonw_object(w, "state0");
    jsonw_str(w, "t0_utc", t0);
    jsonw_str(w, "inertial_frame", "instant inertial frame at T0 (ITRS at T0 frozen in GCRS)");
    jsonw_object(w, "inertial");
    jsonw_nums(w, "r_m", x, 3);
    jsonw_nums(w, "v_m_s", x + 3, 3);
    jsonw_end(w);
    if (sigma) {
        jsonw_object(w, "inertial_sigma");
        jsonw_nums(w, "r_m", sigma, 3);
        jsonw_nums(w, "v_m_s", sigma + 3, 3);
        jsonw_end(w);
    }
    if (sc_iframe_to_itrs(fr, 0.0, m, md) >= 0) {
        for (i = 0; i < 3; i++)
            ve[i] = m[i][0] * x[3] + m[i][1] * x[4] + m[i][2] * x[5] +
                    md[i][0] * x[0] + md[i][1] * x[1] + md[i][2] * x[2];
        jsonw_object(w, "ecef");
        jsonw_nums(w, "r_m", x, 3); /* M(T0) = I: the frames coincide at T0 */
        jsonw_nums(w, "v_m_s", ve, 3);
        jsonw_end(w);
    }
    jsonw_end(w);
}

void
report_json_estimate(jsonw *w, const sc_est_result *e, int status, const sc_iframe *fr,
                     const sc_leap_table *lt, const char *const *extra, int n_extra)
{
    char warn[REPORT_WARN_MAX][REPORT_WARN_LEN];
    double sig[4], cor[4];
    int i, dt = e->np > 9, nw = report_warning_texts(e, warn, REPORT_WARN_MAX);
    for (i = 0; i < 4; i++) {
        sig[i] = e->sigma[6 + i];
        cor[i] = -e->bias[i];
    }
    jsonw_str(w, "status", sc_strerror(status));
    jsonw_str(w, "reason", e->why ? e->why : "");
    jsonw_bool(w, "converged", e->converged);
    jsonw_int(w, "iterations", e->iterations);
    report_json_rae(w, "bias", e->bias, dt);
    report_json_rae(w, "sigma", sig, dt);
    report_json_rae(w, "correction", cor, dt);
    report_json_rae(w, "rms", e->rms, 0);
    report_json_rae(w, "mean_residual", e->mean, 0);
    jsonw_int(w, "n_obs", e->n_obs);
    report_json_counts(w, "n_used", e->n_used);
    report_json_counts(w, "n_edited", e->n_edited);
    jsonw_num(w, "variance_factor", e->sigma0_sq);
    jsonw_num(w, "rcond", e->rcond);
    jsonw_num(w, "arc_s", e->arc_s);
    jsonw_num(w, "max_elevation_deg", e->max_el_rad / SC_DEG_RAD);
    report_json_components(w, "bias_orbit_correlation", e->bias_orbit_corr, dt);
    jsonw_object(w, "correlation");
    jsonw_array(w, "names");
    for (i = 0; i < e->np; i++)
        jsonw_str(w, NULL, param_names[i]);
    jsonw_end(w);
    jsonw_array(w, "matrix");
    for (i = 0; i < e->np; i++)
        jsonw_nums(w, NULL, e->corr[i], e->np);
    jsonw_end(w);
    jsonw_end(w);
    jsonw_int(w, "quality_flags", (long)e->warn);
    jsonw_array(w, "warnings");
    for (i = 0; i < nw; i++)
        jsonw_str(w, NULL, warn[i]);
    for (i = 0; i < n_extra; i++)
        jsonw_str(w, NULL, extra[i]);
    jsonw_end(w);
    if (fr) {
        double srtn[6];
        report_json_state(w, fr, lt, e->x0, NULL);
        if (sc_est_rtn_sigma(e->x0, e->cov, srtn) == SC_OK)
            jsonw_nums(w, "orbit_sigma_rtn_m_m_s", srtn, 6);
    }
}

/* "decimated", "points_total" and "index" of a series block */
static void
json_series_head(jsonw *w, const report_ctx *c)
{
    int j;
    jsonw_bool(w, "decimated", c->n_idx < c->in->n);
    jsonw_int(w, "points_total", c->in->n);
    jsonw_array(w, "index");
    for (j = 0; j < c->n_idx; j++)
        jsonw_int(w, NULL, c->idx[j]);
    jsonw_end(w);
}

static void
json_residual_block(jsonw *w, const report_ctx *c, const char *key, int after, double *v)
{
    int i, j;
    jsonw_object(w, key);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < c->n_idx; j++) {
            const report_resid *r = &c->rr[c->idx[j]];
            v[j] = (after ? r->after[i] : r->before[i]) * (i ? 1e3 : 1.0);
        }
        jsonw_nums(w, comp_key[i], v, c->n_idx);
    }
    jsonw_end(w);
}

static void
json_series(jsonw *w, const report_ctx *c)
{
    const report_input *in = c->in;
    int j, m = c->n_idx;
    double *v = malloc((size_t)(m > 0 ? m : 1) * sizeof *v);
    if (!v || !c->idx)
        goto out;
    if (c->rr) {
        jsonw_object(w, "residuals");
        json_series_head(w, c);
        for (j = 0; j < m; j++)
            v[j] = c->rr[c->idx[j]].t_s;
        jsonw_nums(w, "t_s", v, m);
        jsonw_array(w, "edited");
        for (j = 0; j < m; j++)
            jsonw_int(w, NULL, c->rr[c->idx[j]].edit);
        jsonw_end(w);
        json_residual_block(w, c, "before", 0, v);
        json_residual_block(w, c, "after", 1, v);
        jsonw_end(w);
    }
    jsonw_object(w, "sky_track");
    json_series_head(w, c);
    for (j = 0; j < m; j++) {
        const sc_obs *o = &in->obs[c->idx[j]];
        v[j] = o->flags & SC_OBS_NO_ANGLES ? NAN : sc_wrap_2pi(o->az_rad) / SC_DEG_RAD;
    }
    jsonw_nums(w, "azimuth_deg", v, m);
    for (j = 0; j < m; j++) {
        const sc_obs *o = &in->obs[c->idx[j]];
        v[j] = o->flags & SC_OBS_NO_ANGLES ? NAN : o->el_rad / SC_DEG_RAD;
    }
    jsonw_nums(w, "elevation_deg", v, m);
    jsonw_end(w);
out:
    free(v);
}

static void
json_history(jsonw *w, const report_input *in)
{
    int i, k;
    jsonw_array(w, "history");
    for (i = 0; i < in->n_history; i++) {
        const report_history_entry *h = &in->history[i];
        jsonw_object(w, NULL);
        jsonw_str(w, "label", h->label);
        for (k = 0; k < 2; k++) {
            const double *b = k ? h->fused_bias : h->bias, *s = k ? h->fused_sigma : h->sigma;
            jsonw_object(w, k ? "fused" : "pass");
            report_json_rae(w, "bias", b, h->np > 3);
            report_json_rae(w, "sigma", s, h->np > 3);
            jsonw_end(w);
        }
        jsonw_end(w);
    }
    jsonw_end(w);
}

/* "truth": the true biases the input carried, the estimate's error and
 * that error in its formal sigmas */
static void
json_truth(jsonw *w, const report_input *in)
{
    const sc_est_result *e = in->res;
    double err[4], z[4];
    int k, dt = e->np > 9;
    for (k = 0; k < 4; k++) {
        err[k] = e->bias[k] - in->truth_bias[k];
        z[k] = e->sigma[6 + k] > 0 ? err[k] / e->sigma[6 + k] : NAN;
    }
    jsonw_object(w, "truth");
    report_json_rae(w, "bias", in->truth_bias, dt);
    report_json_rae(w, "error", err, dt);
    report_json_components(w, "error_over_sigma", z, dt);
    jsonw_end(w);
}

/* "normalised_residuals": the histogram of the "after" residuals over
 * the weights' sigmas (report_hist) */
static void
json_hist(jsonw *w, const report_hist *h)
{
    int i, b;
    jsonw_object(w, "normalised_residuals");
    jsonw_num(w, "z_min", -REPORT_HIST_Z_MAX);
    jsonw_num(w, "bin_width", REPORT_HIST_BIN_Z);
    jsonw_int(w, "bins", REPORT_HIST_BINS);
    report_json_rae(w, "sigma", h->sigma, 0);
    jsonw_object(w, "counts");
    for (i = 0; i < 3; i++) {
        jsonw_array(w, comp_name[i]);
        for (b = 0; b < REPORT_HIST_BINS; b++)
            jsonw_int(w, NULL, h->count[i][b]);
        jsonw_end(w);
    }
    jsonw_end(w);
    report_json_counts(w, "n_below", h->below);
    report_json_counts(w, "n_above", h->above);
    report_json_counts(w, "n_kept", h->kept);
    report_json_counts(w, "n_beyond_3", h->beyond3);
    report_json_counts(w, "n_edited", h->edited);
    jsonw_end(w);
}

static void
write_json(FILE *f, const report_ctx *c)
{
    const report_input *in = c->in;
    const char *extra[REPORT_WARN_MAX];
    jsonw w;
    int k;
    for (k = c->n_est_warn; k < c->n_warn; k++)
        extra[k - c->n_est_warn] = c->warn[k];
    jsonw_init(&w, f);
    jsonw_object(&w, NULL);
    report_json_head(&w, "report");
    jsonw_str(&w, "tool", in->tool ? in->tool : "");
    jsonw_str(&w, "source", in->source ? in->source : "");
    jsonw_object(&w, "station");
    jsonw_num(&w, "lat_deg", in->station_llh[0]);
    jsonw_num(&w, "lon_deg", in->station_llh[1]);
    jsonw_num(&w, "h_m", in->station_llh[2]);
    jsonw_end(&w);
    jsonw_str(&w, "model_text", in->model_text ? in->model_text : "");
    report_json_estimate(&w, in->res, in->status, in->fr, in->lt, extra,
                         c->n_warn - c->n_est_warn);
    if (in->have_truth && c->have_solution)
        json_truth(&w, in);
    json_history(&w, in);
    if (c->have_hist)
        json_hist(&w, &c->hist);
    json_series(&w, c);
    jsonw_end(&w);
    fputc('\n', f);
}

/* ------------------------------------------------------------------------ */
/* HTML and SVG */

static void
esc(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
    }
}

/* a 1-2-5 tick step giving about nt intervals over span */
static double
nice_step(double span, int nt)
{
    double raw = span / nt, mag = pow(10.0, floor(log10(raw))), r = raw / mag;
    return (r < 1.5 ? 1.0 : r < 3.0 ? 2.0 : r < 7.0 ? 5.0 : 10.0) * mag;
}

typedef struct {
    double x0, x1, y0, y1;        /* data window */
    double l, t, w, h;            /* plot area in px */
} frame;

/*
 * Panel geometry, px: wide panels two a row, narrow ones three (the page
 * is 1180 px wide).  The right margin holds half an "hh:mm:ss" label
 * (~25 px at 11 px); the x tick labels sit 16 px below the area, clear
 * of the lowest y label's box.
 */
#define WIDE_W 560
#define NARROW_W 376
#define PANEL_H 204
#define TICKS_MAX 32

static frame
panel_frame(int narrow)
{
    frame fr = {0.0, 1.0, 0.0, 1.0, 64.0, 8.0, 466.0, 160.0};
    if (narrow) {
        fr.l = 52.0;
        fr.w = 300.0;
    }
    return fr;
}

static double
px(const frame *fr, double x)
{
    return fr->l + (x - fr->x0) / (fr->x1 - fr->x0) * fr->w;
}

static double
py(const frame *fr, double y)
{
    double v = fr->t + (fr->y1 - y) / (fr->y1 - fr->y0) * fr->h;
    return v < fr->t ? fr->t : v > fr->t + fr->h ? fr->t + fr->h : v;
}

static void
widen(double *lo, double *hi)
{
    if (!(*hi > *lo)) {
        double d = fabs(*lo) > 0 ? 0.1 * fabs(*lo) : 1.0;
        *lo -= d;
        *hi += d;
    }
}

/* ticks at a 1-2-5 step (at least min_step) over [x0, x1]; wrap360:
 * labels modulo 360 (an azimuth axis shifted to (-180, 180]) */
static int
num_ticks(double x0, double x1, int nt, double min_step, int wrap360, report_tick *out)
{
    double s = fmax(nice_step(x1 - x0, nt), min_step), k;
    int m = 0;
    for (k = ceil(x0 / s - 1e-9); k * s <= x1 + 1e-9 * s && m < TICKS_MAX; k++) {
        double v = k * s, lab = fabs(v) < 1e-9 * s ? 0.0 : v;
        if (wrap360 && lab < 0)
            lab += 360.0;
        out[m].t_s = v;
        snprintf(out[m].label, sizeof out[m].label, "%.6g", lab);
        m++;
    }
    return m;
}

/* the plot area, its y grid at a 1-2-5 step, the x ticks given, the labels */
static void
axes(FILE *f, const frame *fr, const report_tick *xt, int nxt, const char *xlabel,
     const char *ylabel)
{
    report_tick yt[TICKS_MAX];
    int k, ny = num_ticks(fr->y0, fr->y1, 5, 0.0, 0, yt);
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" class=\"area\"/>\n",
            fr->l, fr->t, fr->w, fr->h);
    for (k = 0; k < ny; k++) {
        double y = py(fr, yt[k].t_s);
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" class=\"yt\">%s</text>\n", fr->l, fr->l + fr->w,
                y, y, yt[k].t_s == 0.0 ? "zero" : "grid", fr->l - 4, y + 3, yt[k].label);
    }
    for (k = 0; k < nxt; k++) {
        double x = px(fr, xt[k].t_s);
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" class=\"grid\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" class=\"xt\">%s</text>\n", x, x, fr->t,
                fr->t + fr->h, x, fr->t + fr->h + 16, xt[k].label);
    }
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"xl\">%s</text>", fr->l + fr->w / 2,
            fr->t + fr->h + 31, xlabel);
    fprintf(f, "<text x=\"11\" y=\"%.1f\" class=\"yl\" transform=\"rotate(-90 11 %.1f)\">%s"
            "</text>\n", fr->t + fr->h / 2, fr->t + fr->h / 2, ylabel);
}

/* a figure: the caption in HTML (it wraps: no title is ever clipped),
 * then the plot; fig_open, the caption's text, fig_svg, the plot, fig_close */
static void
fig_open(FILE *f, int w)
{
    fprintf(f, "<figure class=\"fig\" style=\"width:%dpx\"><figcaption>", w);
}

static void
fig_svg(FILE *f, const char *id, const char *cls, int w, int h)
{
    fprintf(f, "</figcaption>\n<svg id=\"%s\" class=\"%s\" width=\"%d\" height=\"%d\" "
            "viewBox=\"0 0 %d %d\" xmlns=\"http://www.w3.org/2000/svg\">\n", id, cls, w, h, w,
            h);
}

static void
fig_close(FILE *f)
{
    fputs("</svg></figure>\n", f);
}

/* a horizontal reference line at y (class "ref-est" or "ref-truth") */
static void
hline(FILE *f, const frame *fr, double y, const char *cls)
{
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>\n", fr->l,
            fr->l + fr->w, py(fr, y), py(fr, y), cls);
}

static int
is_edited(const report_resid *rr, int j, unsigned mask)
{
    return rr && (rr[j].edit & mask) != 0;
}

/* the y window over the kept points (and the extra values, e.g. the
 * reference lines), zero included, 5 % margins */
static void
fit_y(frame *fr, const double *y, const report_resid *rr, unsigned mask, int n,
      const double *extra, int n_extra)
{
    double lo = INFINITY, hi = -INFINITY;
    int j;
    for (j = 0; j < n; j++)
        if (isfinite(y[j]) && !is_edited(rr, j, mask)) {
            lo = fmin(lo, y[j]);
            hi = fmax(hi, y[j]);
        }
    for (j = 0; j < n_extra; j++)
        if (isfinite(extra[j])) {
            lo = fmin(lo, extra[j]);
            hi = fmax(hi, extra[j]);
        }
    if (!(hi >= lo))
        lo = hi = 0.0;
    lo = fmin(lo, 0.0);
    hi = fmax(hi, 0.0);
    widen(&lo, &hi);
    fr->y0 = lo - 0.05 * (hi - lo);
    fr->y1 = hi + 0.05 * (hi - lo);
}

static void
fit_x(frame *fr, const double *x, int n, double pad)
{
    double lo = INFINITY, hi = -INFINITY;
    int j;
    for (j = 0; j < n; j++)
        if (isfinite(x[j])) {
            lo = fmin(lo, x[j]);
            hi = fmax(hi, x[j]);
        }
    if (!(hi >= lo))
        lo = hi = 0.0;
    widen(&lo, &hi);
    fr->x0 = lo - pad * (hi - lo);
    fr->x1 = hi + pad * (hi - lo);
}

/* the points of a panel: kept ones as dots (every thin-th: one "M" each),
 * edited ones (rr[j].edit & mask) as hollow circles, every one; edited
 * points beyond the window sit on its border.  Returns the edited drawn. */
static int
scatter(FILE *f, const frame *fr, const double *x, const double *y, const report_resid *rr,
        unsigned mask, int n, int thin)
{
    int j, n_edit = 0;
    fputs("<path class=\"pts\" d=\"", f);
    for (j = 0; j < n; j += thin)
        if (isfinite(x[j]) && isfinite(y[j]) && !is_edited(rr, j, mask))
            fprintf(f, "M%.1f %.1fh0", px(fr, x[j]), py(fr, y[j]));
    fputs("\"/>\n<path class=\"edit\" d=\"", f);
    for (j = 0; j < n; j++)
        if (isfinite(x[j]) && isfinite(y[j]) && is_edited(rr, j, mask)) {
            fprintf(f, "M%.1f %.1fm-3 0a3 3 0 1 0 6 0a3 3 0 1 0 -6 0", px(fr, x[j]),
                    py(fr, y[j]));
            n_edit++;
        }
    fputs("\"/>\n", f);
    return n_edit;
}

static int
plot_thin(int n)
{
    return n > MAX_PLOT_POINTS ? (n + MAX_PLOT_POINTS - 1) / MAX_PLOT_POINTS : 1;
}

static int
count_edited(const double *x, const double *y, const report_resid *rr, unsigned mask, int n)
{
    int j, m = 0;
    for (j = 0; j < n; j++)
        m += isfinite(x[j]) && isfinite(y[j]) && is_edited(rr, j, mask);
    return m;
}

static void
edited_note(FILE *f, int n_edit, int thin)
{
    fprintf(f, " <span class=\"sub\">&#183; %d edited (hollow circles)%s</span>", n_edit,
            thin > 1 ? ", every point not shown" : "");
}

/* residual i (before or after) of every point, display units */
static void
resid_series(const report_ctx *c, int i, int after, double *y)
{
    double sc = i ? 1e3 : 1.0;
    int j;
    for (j = 0; j < c->in->n; j++)
        y[j] = (after ? c->rr[j].after[i] : c->rr[j].before[i]) * sc;
}

/* the x ticks of a time axis (s from T0): UTC, or seconds when the time
 * code refuses the epochs; xlabel receives the axis title */
static int
time_ticks(const report_ctx *c, const frame *fr, report_tick *xt, char *xlabel, size_t n)
{
    char date[48];
    int m = report_utc_ticks(c->in->lt, c->in->fr->t0, fr->x0, fr->x1, 6, xt, TICKS_MAX, date,
                             sizeof date);
    if (m >= 0) {
        snprintf(xlabel, n, "UTC on %s", date);
        return m;
    }
    snprintf(xlabel, n, "time from T0 (s)");
    return num_ticks(fr->x0, fr->x1, 6, 0.0, 0, xt);
}

/* residual i against time (UTC), before (after = 0: the solution's orbit
 * without the biases, with the estimate and the truth as dashed lines) or
 * after the fit */
static void
svg_residuals(FILE *f, const report_ctx *c, double *x, double *y, int i, int after)
{
    const report_input *in = c->in;
    double refs[2], sc = i ? 1e3 : 1.0;
    int j, n = in->n, thin = plot_thin(n), nxt, n_ref = 0;
    frame fr = panel_frame(0);
    report_tick xt[TICKS_MAX];
    char id[48], xlabel[80];
    for (j = 0; j < n; j++)
        x[j] = c->rr[j].t_s;
    resid_series(c, i, after, y);
    if (!after) {
        refs[n_ref++] = in->res->bias[i] * sc;
        if (in->have_truth)
            refs[n_ref++] = in->truth_bias[i] * sc;
    }
    fit_y(&fr, y, c->rr, 1u << i, n, refs, n_ref);
    fr.x0 = x[0];
    fr.x1 = x[n - 1];
    widen(&fr.x0, &fr.x1);
    nxt = time_ticks(c, &fr, xt, xlabel, sizeof xlabel);
    fig_open(f, WIDE_W);
    if (after)
        fprintf(f, "%s residual after the fit (%s)", comp_name[i], comp_unit[i]);
    else
        fprintf(f, "%s residual before the fit (%s): the solution's orbit, biases not applied"
                " <span class=\"sub\">&#183; dashed: the estimate %+.4g %s%s</span>", comp_name[i],
                comp_unit[i], in->res->bias[i] * sc, comp_unit[i],
                in->have_truth ? ", green: the truth" : "");
    edited_note(f, count_edited(x, y, c->rr, 1u << i, n), thin);
    snprintf(id, sizeof id, "plot-res-%s-%s", comp_name[i], after ? "after" : "before");
    fig_svg(f, id, "plot", WIDE_W, PANEL_H);
    axes(f, &fr, xt, nxt, xlabel, comp_unit[i]);
    if (!after) {
        hline(f, &fr, refs[0], "ref-est");
        if (n_ref > 1)
            hline(f, &fr, refs[1], "ref-truth");
    }
    scatter(f, &fr, x, y, c->rr, 1u << i, n, thin);
    fig_close(f);
}

/* azimuths in degrees, [0, 360) or, when the track is shorter that way
 * (it crosses north), (-180, 180]; returns 1 for the latter */
static int
azimuth_degrees(const sc_obs *obs, int n, double *x)
{
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    int j, k, shift;
    for (j = 0; j < n; j++) {
        double a = sc_wrap_2pi(obs[j].az_rad) / SC_DEG_RAD, v[2];
        if (obs[j].flags & SC_OBS_NO_ANGLES)
            continue;
        v[0] = a;
        v[1] = a > 180.0 ? a - 360.0 : a;
        for (k = 0; k < 2; k++) {
            lo[k] = fmin(lo[k], v[k]);
            hi[k] = fmax(hi[k], v[k]);
        }
    }
    shift = hi[1] - lo[1] < hi[0] - lo[0];
    for (j = 0; j < n; j++) {
        double a = sc_wrap_2pi(obs[j].az_rad) / SC_DEG_RAD;
        x[j] = obs[j].flags & SC_OBS_NO_ANGLES ? NAN : shift && a > 180.0 ? a - 360.0 : a;
    }
    return shift;
}

/* residual i after the fit against the measured elevation (what = 0) or
 * azimuth (what = 1) */
static void
svg_resid_vs(FILE *f, const report_ctx *c, double *x, double *y, int i, int what)
{
    const report_input *in = c->in;
    int j, n = in->n, thin = plot_thin(n), nxt, wrap = 0;
    frame fr = panel_frame(1);
    report_tick xt[TICKS_MAX];
    char id[48];
    if (what == 0)
        for (j = 0; j < n; j++)
            x[j] = in->obs[j].flags & SC_OBS_NO_ANGLES ? NAN : in->obs[j].el_rad / SC_DEG_RAD;
    else
        wrap = azimuth_degrees(in->obs, n, x);
    resid_series(c, i, 1, y);
    fit_y(&fr, y, c->rr, 1u << i, n, NULL, 0);
    fit_x(&fr, x, n, 0.02);
    nxt = num_ticks(fr.x0, fr.x1, 5, 0.0, wrap, xt);
    fig_open(f, NARROW_W);
    fprintf(f, "%s residual after the fit (%s) against %s", comp_name[i], comp_unit[i],
            what ? "azimuth" : "elevation");
    edited_note(f, count_edited(x, y, c->rr, 1u << i, n), thin);
    snprintf(id, sizeof id, "plot-res%s-%s", what ? "az" : "el", comp_name[i]);
    fig_svg(f, id, "plot", NARROW_W, PANEL_H);
    axes(f, &fr, xt, nxt, what ? "azimuth (deg)" : "elevation (deg)", comp_unit[i]);
    scatter(f, &fr, x, y, c->rr, 1u << i, n, thin);
    fig_close(f);
}

/* the N(0, 1) probability of |z| > 3 */
#define P_BEYOND_3SIGMA 0.0026997960632601866

/* the histogram of residual i / sigma (kept points) with N(0, 1) scaled
 * to their count, and the |z| = 3 lines */
static void
svg_hist(FILE *f, const report_ctx *c, int i)
{
    const report_hist *h = &c->hist;
    const double bw = REPORT_HIST_BIN_Z, sc = i ? 1e3 : 1.0;
    double top = 0.0, peak = h->kept[i] * bw / sqrt(SC_2PI), z;
    int b, nxt;
    frame fr = panel_frame(1);
    report_tick xt[TICKS_MAX];
    char id[48];
    for (b = 0; b < REPORT_HIST_BINS; b++)
        top = fmax(top, h->count[i][b]);
    fr.x0 = -REPORT_HIST_Z_MAX;
    fr.x1 = REPORT_HIST_Z_MAX;
    fr.y0 = 0.0;
    fr.y1 = 1.08 * fmax(fmax(top, peak), 1.0);
    nxt = num_ticks(fr.x0, fr.x1, 5, 0.0, 0, xt);
    fig_open(f, NARROW_W);
    fprintf(f, "%s residual / &#963; (&#963; = %.4g %s, the weights&#8217;) <span "
            "class=\"sub\">&#183; %d kept, |z| &gt; 3: %d (N(0,1): %.1f) &#183; %d edited &#183; "
            "beyond &#177;%g: %d</span>", comp_name[i], h->sigma[i] * sc, comp_unit[i],
            h->kept[i], h->beyond3[i], h->kept[i] * P_BEYOND_3SIGMA, h->edited[i],
            REPORT_HIST_Z_MAX, h->below[i] + h->above[i]);
    snprintf(id, sizeof id, "plot-hist-%s", comp_name[i]);
    fig_svg(f, id, "plot", NARROW_W, PANEL_H);
    axes(f, &fr, xt, nxt, "z = residual / &#963;", "count");
    for (b = 0; b < REPORT_HIST_BINS; b++) {
        double z0 = -REPORT_HIST_Z_MAX + b * bw, y = py(&fr, h->count[i][b]);
        fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" class=\"bar\">"
                "<title>[%g, %g): %d</title></rect>\n", px(&fr, z0), y,
                px(&fr, z0 + bw) - px(&fr, z0), fr.t + fr.h - y, z0, z0 + bw, h->count[i][b]);
    }
    for (b = -1; b <= 1; b += 2)
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" class=\"ref-est\"/>\n",
                px(&fr, 3.0 * b), px(&fr, 3.0 * b), fr.t, fr.t + fr.h);
    fputs("<path class=\"gauss\" d=\"", f);
    for (z = -REPORT_HIST_Z_MAX, b = 0; z <= REPORT_HIST_Z_MAX + 1e-9; z += 0.1, b++)
        fprintf(f, "%c%.1f %.1f", b ? 'L' : 'M', px(&fr, z), py(&fr, peak * exp(-0.5 * z * z)));
    fputs("\"/>\n", f);
    fig_close(f);
}

/* the bearing (rad) of the sky plot's ring labels: of the eight between
 * the grid lines, the one farthest from every point of the track */
static double
label_bearing(const report_input *in)
{
    double best = 0.25 * SC_PI, best_d = -1.0;
    int k, j;
    for (k = 0; k < 8; k++) {
        double b = (22.5 + 45.0 * k) * SC_DEG_RAD, d = SC_PI;
        for (j = 0; j < in->n; j++)
            if (!(in->obs[j].flags & SC_OBS_NO_ANGLES))
                d = fmin(d, fabs(sc_wrap_pi(in->obs[j].az_rad - b)));
        if (d > best_d) {
            best_d = d;
            best = b;
        }
    }
    return best;
}

/* the sky track: azimuth clockwise from north, zenith at the centre; the
 * kept points dots, the edited ones (any channel) hollow circles, rise a
 * square, set a filled circle */
static void
svg_sky(FILE *f, const report_input *in, const report_resid *rr)
{
    const double cx = 170, cy = 156, R = 135;
    double lab;
    int j, k, first = -1, last = -1, n_edit = 0, thin = plot_thin(in->n);
    static const char *const card[4] = {"N", "E", "S", "W"};
    for (j = 0; j < in->n; j++)
        if (!(in->obs[j].flags & SC_OBS_NO_ANGLES)) {
            last = j;
            first = first < 0 ? j : first;
            n_edit += is_edited(rr, j, SC_EDIT_RANGE | SC_EDIT_AZ | SC_EDIT_EL);
        }
    fig_open(f, 340);
    fprintf(f, "sky track <span class=\"sub\">(azimuth from north, clockwise; elevation) "
            "&#183; &#9632; rise, &#9679; set &#183; %d edited (hollow circles)%s</span>", n_edit,
            thin > 1 ? ", every point not shown" : "");
    fig_svg(f, "plot-sky", "plot", 340, 312);
    lab = label_bearing(in);
    for (k = 0; k <= 2; k++) {
        double r = R * (3 - k) / 3.0 - 8;
        fprintf(f, "<circle cx=\"%.0f\" cy=\"%.0f\" r=\"%.1f\" class=\"ring\"/><text x=\"%.1f\" "
                "y=\"%.1f\" class=\"rl\">%d&#176;</text>\n", cx, cy, R * (3 - k) / 3.0,
                cx + r * sin(lab), cy - r * cos(lab) + 4, 30 * k);
    }
    for (k = 0; k < 12; k++) {
        double a = k * 30.0 * SC_DEG_RAD;
        fprintf(f, "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.1f\" y2=\"%.1f\" class=\"grid\"/>\n", cx,
                cy, cx + R * sin(a), cy - R * cos(a));
    }
    for (k = 0; k < 4; k++) {
        double a = k * 90.0 * SC_DEG_RAD;
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"card\">%s</text>\n",
                cx + (R + 11) * sin(a), cy - (R + 11) * cos(a) + 4, card[k]);
    }
    for (k = 0; k < 2; k++) {
        fputs(k ? "\"/>\n<path class=\"edit\" d=\"" : "<path class=\"pts\" d=\"", f);
        for (j = 0; j < in->n; j++) {
            const sc_obs *o = &in->obs[j];
            double r = fmax((90.0 - o->el_rad / SC_DEG_RAD) / 90.0 * R, 0.0);
            double x = cx + r * sin(o->az_rad), y = cy - r * cos(o->az_rad);
            int ed = is_edited(rr, j, SC_EDIT_RANGE | SC_EDIT_AZ | SC_EDIT_EL);
            if ((o->flags & SC_OBS_NO_ANGLES) || ed != k || (!k && j % thin))
                continue;
            if (k)
                fprintf(f, "M%.1f %.1fm-3 0a3 3 0 1 0 6 0a3 3 0 1 0 -6 0", x, y);
            else
                fprintf(f, "M%.1f %.1fh0", x, y);
        }
    }
    fputs("\"/>\n", f);
    for (k = 0; k < 2 && first >= 0; k++) {
        const sc_obs *o = &in->obs[k ? last : first];
        double r = fmax((90.0 - o->el_rad / SC_DEG_RAD) / 90.0 * R, 0.0);
        double x = cx + r * sin(o->az_rad), y = cy - r * cos(o->az_rad);
        if (k)
            fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4.5\" class=\"mark\"/>\n", x, y);
        else
            fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"8\" height=\"8\" class=\"mark\"/>\n",
                    x - 4, y - 4);
    }
    fig_close(f);
}

/* one bias: the estimate with its 1- and 3-sigma bars, zero, the truth */
static void
svg_bias(FILE *f, const report_input *in, int k)
{
    const sc_est_result *e = in->res;
    double s = bias_scale[k], b = e->bias[k] * s, sg = e->sigma[6 + k] * s, lo, hi;
    double tr = in->truth_bias[k] * s, u = sg > 0 ? sg : 1;
    frame fr = {0, 0, 0, 1, 28, 0, 504, 0};
    report_tick xt[TICKS_MAX];
    char id[32];
    int j, nxt;
    lo = b - 4 * u;
    hi = b + 4 * u;
    if (in->have_truth) {
        lo = fmin(lo, tr - u);
        hi = fmax(hi, tr + u);
    }
    fr.x0 = lo;
    fr.x1 = hi;
    fig_open(f, WIDE_W);
    fprintf(f, "%s = %+.6g %s, 1&#963; %.3g %s <span class=\"sub\">(thick: 1&#963;, thin: "
            "3&#963;) &#183; ", bias_name[k], b, bias_unit[k], sg, bias_unit[k]);
    if (0.0 >= lo && 0.0 <= hi)
        fputs("zero: the black line", f);
    else
        fprintf(f, "zero is %.3g&#963; away", sg > 0 ? fabs(b) / sg : 0.0);
    if (in->have_truth)
        fprintf(f, " &#183; <span class=\"truth-key\">truth %+.6g %s</span>, estimate &#8722; "
                "truth %+.2f&#963;", tr, bias_unit[k], sg > 0 ? (b - tr) / sg : 0.0);
    fputs("</span>", f);
    snprintf(id, sizeof id, "plot-bias-%s", param_short[6 + k]);
    fig_svg(f, id, "plot bias", WIDE_W, 50);
    nxt = num_ticks(lo, hi, 6, 0.0, 0, xt);
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"28\" y2=\"28\" class=\"grid\"/>\n", fr.l,
            fr.l + fr.w);
    for (j = 0; j < nxt; j++)
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"25\" y2=\"31\" class=\"grid\"/><text "
                "x=\"%.1f\" y=\"44\" class=\"xt\">%s</text>\n", px(&fr, xt[j].t_s),
                px(&fr, xt[j].t_s), px(&fr, xt[j].t_s), xt[j].label);
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"14\" y2=\"14\" class=\"bar3\"/>\n",
            px(&fr, b - 3 * sg), px(&fr, b + 3 * sg));
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"14\" y2=\"14\" class=\"bar1\"/>\n",
            px(&fr, b - sg), px(&fr, b + sg));
    if (0.0 >= lo && 0.0 <= hi)
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"2\" y2=\"30\" class=\"zero\"/>\n",
                px(&fr, 0.0), px(&fr, 0.0));
    if (in->have_truth)
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"2\" y2=\"26\" class=\"truth\"/>\n",
                px(&fr, tr), px(&fr, tr));
    fprintf(f, "<circle cx=\"%.1f\" cy=\"14\" r=\"4\" class=\"est\"/>\n", px(&fr, b));
    fig_close(f);
}

/* several passes: each pass's estimate (grey, 1 and 3 sigma) and the
 * fused estimate after it (blue line, 1-sigma band); the truth green */
static void
svg_history(FILE *f, const report_input *in, int k)
{
    const report_history_entry *h = in->history;
    int i, n = in->n_history, nxt;
    double s = bias_scale[k], lo = INFINITY, hi = -INFINITY;
    frame fr = panel_frame(0);
    report_tick xt[TICKS_MAX];
    char id[32];
    for (i = 0; i < n; i++) {
        double a = h[i].bias[k] * s, sa = 3 * h[i].sigma[k] * s;
        double b = h[i].fused_bias[k] * s, sb = h[i].fused_sigma[k] * s;
        lo = fmin(lo, fmin(a - sa, b - sb));
        hi = fmax(hi, fmax(a + sa, b + sb));
    }
    if (in->have_truth) {
        lo = fmin(lo, in->truth_bias[k] * s);
        hi = fmax(hi, in->truth_bias[k] * s);
    }
    widen(&lo, &hi);
    fr.x0 = 0.5;
    fr.x1 = n + 0.5;
    fr.y0 = lo;
    fr.y1 = hi;
    nxt = num_ticks(fr.x0, fr.x1, 6, 1.0, 0, xt);
    fig_open(f, WIDE_W);
    fprintf(f, "%s over %d passes (%s) <span class=\"sub\">&#183; grey each pass, blue the fused "
            "estimate%s</span>", bias_name[k], n, bias_unit[k],
            in->have_truth ? ", green the truth" : "");
    snprintf(id, sizeof id, "plot-history-%s", param_short[6 + k]);
    fig_svg(f, id, "plot", WIDE_W, PANEL_H);
    axes(f, &fr, xt, nxt, "pass", bias_unit[k]);
    fputs("<path class=\"band\" d=\"", f);
    for (i = 0; i < n; i++)
        fprintf(f, "%c%.1f %.1f", i ? 'L' : 'M', px(&fr, i + 1.0),
                py(&fr, (h[i].fused_bias[k] + h[i].fused_sigma[k]) * s));
    for (i = n - 1; i >= 0; i--)
        fprintf(f, "L%.1f %.1f", px(&fr, i + 1.0),
                py(&fr, (h[i].fused_bias[k] - h[i].fused_sigma[k]) * s));
    fputs("Z\"/>\n<path class=\"fused\" d=\"", f);
    for (i = 0; i < n; i++)
        fprintf(f, "%c%.1f %.1f", i ? 'L' : 'M', px(&fr, i + 1.0), py(&fr, h[i].fused_bias[k] * s));
    fputs("\"/>\n", f);
    if (in->have_truth)
        hline(f, &fr, in->truth_bias[k] * s, "ref-truth");
    for (i = 0; i < n; i++) {
        double x = px(&fr, i + 1.0), b = h[i].bias[k] * s, sg = h[i].sigma[k] * s;
        fprintf(f, "<g><title>");
        esc(f, h[i].label);
        fprintf(f, ": pass %+.6g, fused %+.6g +- %.3g %s</title><line x1=\"%.1f\" x2=\"%.1f\" "
                "y1=\"%.1f\" y2=\"%.1f\" class=\"hbar3\"/><line x1=\"%.1f\" x2=\"%.1f\" "
                "y1=\"%.1f\" y2=\"%.1f\" class=\"hbar1\"/><circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" "
                "class=\"hest\"/></g>\n", b, h[i].fused_bias[k] * s, h[i].fused_sigma[k] * s,
                bias_unit[k], x, x, py(&fr, b - 3 * sg), py(&fr, b + 3 * sg), x, x,
                py(&fr, b - sg), py(&fr, b + sg), x, py(&fr, b));
    }
    fig_close(f);
}

/* the correlation matrix: red +1, white 0, blue -1 */
static void
svg_corr(FILE *f, const sc_est_result *e)
{
    int i, j, np = e->np, cell = 40, off = 36, size = off + np * cell + 8;
    fig_open(f, size);
    fputs("correlation matrix", f);
    fig_svg(f, "plot-correlation", "plot", size, size);
    for (i = 0; i < np; i++) {
        fprintf(f, "<text x=\"%d\" y=\"%d\" class=\"card\">%s</text>", off + i * cell + cell / 2,
                off - 8, param_short[i]);
        fprintf(f, "<text x=\"%d\" y=\"%d\" class=\"yt\">%s</text>\n", off - 4,
                off + i * cell + cell / 2 + 4, param_short[i]);
        for (j = 0; j < np; j++) {
            double r = e->corr[i][j], a = fabs(r) > 1 ? 1 : fabs(r);
            int lvl = (int)lround(255.0 * (1.0 - a));
            fprintf(f, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"rgb(%d,%d,%d)\">"
                    "<title>%s-%s %.6f</title></rect><text x=\"%d\" y=\"%d\" class=\"cell%s\">%.2f"
                    "</text>\n", off + j * cell, off + i * cell, cell - 1, cell - 1,
                    r >= 0 ? 255 : lvl, lvl, r >= 0 ? lvl : 255, param_short[i], param_short[j],
                    r, off + j * cell + cell / 2, off + i * cell + cell / 2 + 4,
                    a > 0.6 ? " inv" : "", r);
        }
    }
    fig_close(f);
}

static const char css[] =
    "body{font:14px/1.4 sans-serif;margin:16px 24px;color:#222;max-width:1180px}"
    "h1{font-size:20px;overflow-wrap:anywhere}"
    "h2{font-size:16px;margin-top:22px;border-bottom:1px solid #ccc}"
    "table{border-collapse:collapse}td,th{padding:2px 10px;text-align:right;"
    "border-bottom:1px solid #eee}td{white-space:nowrap}th{text-align:left}td.l{text-align:left}"
    ".grid-2{display:flex;flex-wrap:wrap;gap:10px 8px}.grid-2.top{align-items:flex-start}"
    ".fig{margin:0;display:flex;flex-direction:column}.fig figcaption{flex:1;font-size:12px;"
    "font-weight:bold;line-height:1.3;margin:0 0 2px;overflow-wrap:anywhere}.fig .sub{font-weight:normal;color:#555}"
    ".truth-key{color:#1a8a3a}"
    ".plot{display:block}.plot text{font:11px sans-serif;fill:#333}"
    ".area{fill:#fbfbfb;stroke:#999}.grid{stroke:#ddd}.zero{stroke:#555;stroke-width:1.2}"
    ".yt{text-anchor:end}.xt,.xl,.yl,.card,.rl{text-anchor:middle}.rl{fill:#777}"
    ".pts{stroke:#1f5fa8;stroke-width:2.2;stroke-linecap:round;fill:none}"
    ".edit{stroke:#d62728;stroke-width:1.3;fill:none}.ring{fill:none;stroke:#bbb}"
    ".mark{fill:#222}.bar{fill:#9dbbe0;stroke:#fff;stroke-width:.5}"
    ".gauss{fill:none;stroke:#c0392b;stroke-width:1.6}"
    ".ref-est{stroke:#1f5fa8;stroke-width:1.2;stroke-dasharray:5 3}"
    ".ref-truth,.truth{stroke:#1a8a3a;stroke-width:2;stroke-dasharray:2 2}"
    ".bar1{stroke:#1f5fa8;stroke-width:7}.bar3{stroke:#1f5fa8;stroke-width:2}"
    ".est{fill:#fff;stroke:#000;stroke-width:1.5}.band{fill:#a8c8ef;opacity:.6}"
    ".fused{stroke:#1f5fa8;stroke-width:2;fill:none}.hbar1{stroke:#777;stroke-width:4}"
    ".hbar3{stroke:#999;stroke-width:1.2}.hest{fill:#444}"
    ".cell{text-anchor:middle;font-size:10px}.cell.inv{fill:#fff}"
    ".warn li{color:#8a4b00}.ok{color:#2a7a2a}.bad{color:#b00}";

/*
 * The page's own script: the number of plots, and what the browser finds
 * wrong with the SVG text as it lays it out - a text whose box leaves its
 * plot (clipped) and two texts whose boxes intersect (overlapping) - for
 * the tests to read back from the DOM (tests/sh_report_chromium.sh).
 */
static const char self_check[] =
    "<script>\n"
    "/* self-checks the tests read back: the plots; SVG text outside its plot\n"
    "   or overlapping other text, as laid out */\n"
    "(function () {\n"
    "  var plots = document.querySelectorAll('svg.plot'), out = 0, over = 0, bad = [];\n"
    "  function cut(a, b) {\n"
    "    return Math.min(a.right, b.right) - Math.max(a.left, b.left) > 1 &&\n"
    "      Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > 1;\n"
    "  }\n"
    "  plots.forEach(function (s) {\n"
    "    var S = s.getBoundingClientRect(), seen = [];\n"
    "    s.querySelectorAll('text').forEach(function (t) {\n"
    "      var b = t.getBoundingClientRect();\n"
    "      if (b.left < S.left - 0.5 || b.right > S.right + 0.5 || b.top < S.top - 0.5 ||\n"
    "          b.bottom > S.bottom + 0.5) {\n"
    "        out++;\n"
    "        bad.push(s.id + ': \"' + t.textContent + '\" outside');\n"
    "      }\n"
    "      seen.forEach(function (p) {\n"
    "        if (cut(p.b, b)) {\n"
    "          over++;\n"
    "          bad.push(s.id + ': \"' + p.t + '\" / \"' + t.textContent + '\"');\n"
    "        }\n"
    "      });\n"
    "      seen.push({b: b, t: t.textContent});\n"
    "    });\n"
    "  });\n"
    "  document.body.setAttribute('data-plots', String(plots.length));\n"
    "  document.body.setAttribute('data-text-outside', String(out));\n"
    "  document.body.setAttribute('data-text-overlaps', String(over));\n"
    "  document.body.setAttribute('data-text-problems', bad.slice(0, 10).join('; '));\n"
    "})();\n"
    "</script>\n";

static void
html_summary(FILE *f, const report_ctx *c)
{
    const report_input *in = c->in;
    const sc_est_result *e = in->res;
    int k;
    fputs("<h2>Estimate</h2>\n<table id=\"summary\"><tr><th>zero value</th><th>estimate</th>"
          "<th>1&#963;</th><th>correction to apply (&#8722;bias)</th><th>correlation with "
          "the orbit</th>", f);
    if (in->have_truth)
        fputs("<th>truth (the file&#8217;s header)</th><th>estimate &#8722; truth</th>", f);
    fputs("</tr>\n", f);
    for (k = 0; k < nbias(e); k++) {
        int prec = k == 0 ? 4 : 6;
        double s = bias_scale[k], d = e->bias[k] - in->truth_bias[k];
        fprintf(f, "<tr><td class=\"l\">%s</td><td id=\"bias-%s\">%+.*f %s</td><td>%.*f %s"
                "</td><td>%+.*f %s</td><td>%.4f</td>", bias_name[k], param_short[6 + k],
                prec, e->bias[k] * s, bias_unit[k], prec, e->sigma[6 + k] * s, bias_unit[k],
                prec, -e->bias[k] * s, bias_unit[k], e->bias_orbit_corr[k]);
        if (in->have_truth)
            fprintf(f, "<td id=\"truth-%s\">%+.*f %s</td><td>%+.*f %s (%+.2f&#963;)</td>",
                    param_short[6 + k], prec, in->truth_bias[k] * s, bias_unit[k], prec, d * s,
                    bias_unit[k], e->sigma[6 + k] > 0 ? d / e->sigma[6 + k] : 0.0);
        fputs("</tr>\n", f);
    }
    fputs("</table>\n<table id=\"fit\">", f);
    fprintf(f, "<tr><th>status</th><td class=\"l %s\">%s%s%s (%s after %d iterations)</td></tr>\n",
            in->status >= 0 ? "ok" : "bad", sc_strerror(in->status),
            e->why && e->why[0] ? ": " : "", e->why ? e->why : "",
            e->converged ? "converged" : "not converged", e->iterations);
    fprintf(f, "<tr><th>residual rms</th><td class=\"l\">%.4f m, %.6f mrad, %.6f mrad</td>"
            "</tr>\n", e->rms[0], e->rms[1] * 1e3, e->rms[2] * 1e3);
    fprintf(f, "<tr><th>used / edited</th><td class=\"l\">range %d / %d, azimuth %d / %d, "
            "elevation %d / %d of %d observations</td></tr>\n", e->n_used[0], e->n_edited[0],
            e->n_used[1], e->n_edited[1], e->n_used[2], e->n_edited[2], e->n_obs);
    fprintf(f, "<tr><th>variance factor</th><td class=\"l\">%.4g</td></tr><tr><th>rcond</th>"
            "<td class=\"l\">%.2e</td></tr><tr><th>arc, highest elevation</th><td class=\"l\">"
            "%.1f s, %.2f&#176;</td></tr>\n</table>\n", e->sigma0_sq, e->rcond, e->arc_s,
            e->max_el_rad / SC_DEG_RAD);
}

static void
html_warnings(FILE *f, const report_ctx *c)
{
    int k;
    fputs("<h2>Observability and quality</h2>\n", f);
    if (c->n_warn == 0) {
        fputs("<p id=\"warnings\" class=\"ok\">No observability or quality warning.</p>\n", f);
        return;
    }
    fputs("<ul id=\"warnings\" class=\"warn\">\n", f);
    for (k = 0; k < c->n_warn; k++) {
        fputs("<li>", f);
        esc(f, c->warn[k]);
        fputs("</li>\n", f);
    }
    fputs("</ul>\n", f);
}

/* the residual sections: against time, against elevation and azimuth,
 * normalised (x, y: scratch of n) */
static void
html_residuals(FILE *f, const report_ctx *c, double *x, double *y)
{
    int i, k;
    fputs("<h2>Residuals against time (observed &#8722; modelled &#8722; bias)</h2>\n<p>Both "
          "at the solution&#8217;s orbit. Before: without the biases, so each panel shows its "
          "bias as an offset from zero (dashed: the estimate", f);
    fputs(c->in->have_truth ? "; green: the truth" : "", f);
    fputs("), and a time-tag bias as range rate &#215; dT. After: with the biases. Hollow "
          "circles: points edited out by the k-sigma test (on the plot&#8217;s edge when "
          "beyond it).</p>\n<div class=\"grid-2\">\n", f);
    for (i = 0; i < 3; i++)
        for (k = 0; k < 2; k++)
            svg_residuals(f, c, x, y, i, k);
    fputs("</div>\n<h2>Residuals after the fit against elevation and azimuth</h2>\n"
          "<div class=\"grid-2\">\n", f);
    for (k = 0; k < 2; k++)
        for (i = 0; i < 3; i++)
            svg_resid_vs(f, c, x, y, i, k);
    fputs("</div>\n", f);
    if (!c->have_hist)
        return;
    fputs("<h2>Normalised residuals</h2>\n<p>Residual after the fit / &#963; of the points kept, "
          "&#963; the weights of the last iteration; the curve is N(0, 1) scaled to their "
          "count, the dashed lines |z| = 3.</p>\n<div class=\"grid-2\">\n", f);
    for (i = 0; i < 3; i++)
        svg_hist(f, c, i);
    fputs("</div>\n", f);
}

static void
write_html(FILE *f, const report_ctx *c)
{
    const report_input *in = c->in;
    const sc_est_result *e = in->res;
    double *x = c->rr ? malloc((size_t)in->n * 2 * sizeof *x) : NULL;
    int k;
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>selfcal "
          "report: ", f);
    esc(f, in->source);
    fprintf(f, "</title>\n<style>%s</style></head>\n<body>\n<h1>Calibration report: ", css);
    esc(f, in->source);
    fputs("</h1>\n<p id=\"meta\">", f);
    esc(f, in->tool);
    fprintf(f, " &#183; T0 %s &#183; station %.6f&#176;, %.6f&#176;, %.1f m &#183; %d "
            "observations", c->t0, in->station_llh[0], in->station_llh[1], in->station_llh[2],
            in->n);
    if (in->model_text) {
        fputs(" &#183; ", f);
        esc(f, in->model_text);
    }
    fputs("<br>Sign convention: measured = true + bias; the correction a unit applies is "
          "&#8722;bias.</p>\n", f);
    html_summary(f, c);
    html_warnings(f, c);
    if (c->have_solution) {
        fputs("<h2>Bias estimates</h2>\n<div class=\"grid-2\">\n", f);
        for (k = 0; k < nbias(e); k++)
            svg_bias(f, in, k);
        fputs("</div>\n", f);
    }
    if (in->n_history >= 2) {
        fputs("<h2>Fused estimate over the passes</h2>\n<div class=\"grid-2\">\n", f);
        for (k = 0; k < in->history[0].np && k < 4; k++)
            svg_history(f, in, k);
        fputs("</div>\n", f);
    }
    if (c->rr && x)
        html_residuals(f, c, x, x + in->n);
    else if (c->rr)
        fputs("<p>No memory for the residual plots.</p>\n", f);
    free(x);
    fputs("<h2>Sky track and correlations</h2>\n<div class=\"grid-2 top\">\n", f);
    svg_sky(f, in, c->rr);
    if (c->have_solution)
        svg_corr(f, e);
    fprintf(f, "</div>\n%s</body></html>\n", self_check);
}

/* ------------------------------------------------------------------------ */

static int
emsg(char *msg, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static int
emsg(char *msg, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (msg && n)
        vsnprintf(msg, n, fmt, ap);
    va_end(ap);
    return -1;
}

/* a temporary file of our own beside the target: created exclusively
 * (O_EXCL: an existing name, a planted symlink or FIFO, is never opened)
 * with the mode the umask gives a new file; -1 when none can be made */
static int
open_own_tmp(const char *dir, const char *name, char *tmp, size_t len)
{
    int k, fd = -1;
    for (k = 0; k < 64; k++) {
        snprintf(tmp, len, "%s/.%s.%ld-%d.tmp", dir, name, (long)getpid(), k);
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST)
            break;
    }
    return fd;
}

/* write through that temporary, then rename: never half a report; on
 * error only the temporary the writer created is removed */
static int
write_file(const char *dir, const char *name, const report_ctx *c,
           void (*fn)(FILE *, const report_ctx *), char *msg, size_t n)
{
    size_t len = strlen(dir) + strlen(name) + 48;
    char *path = malloc(len), *tmp = malloc(len);
    FILE *f = NULL;
    int st = 0, fd;
    if (!path || !tmp) {
        free(path);
        free(tmp);
        return emsg(msg, n, "out of memory");
    }
    snprintf(path, len, "%s/%s", dir, name);
    if ((fd = open_own_tmp(dir, name, tmp, len)) < 0 || !(f = fdopen(fd, "w"))) {
        st = emsg(msg, n, "%s: cannot write: %s", tmp, strerror(errno));
        if (fd >= 0) {
            close(fd);
            unlink(tmp);
        }
    } else {
        fn(f, c);
        if (ferror(f) | fclose(f))
            st = emsg(msg, n, "%s: write failed: %s", tmp, strerror(errno));
        else if (rename(tmp, path) != 0)
            st = emsg(msg, n, "%s: cannot rename to %s: %s", tmp, path, strerror(errno));
        if (st)
            unlink(tmp);
    }
    free(path);
    free(tmp);
    return st;
}

int
report_write(const char *dir, const report_input *in, char *msg, size_t n)
{
    report_ctx c;
    int st, k;
    if (!dir || !in || !in->res || !in->obs || in->n < 1 || !in->fr || !in->st || !in->ec)
        return emsg(msg, n, "report: incomplete input");
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return emsg(msg, n, "%s: cannot create the report directory: %s", dir, strerror(errno));
    memset(&c, 0, sizeof c);
    c.in = in;
    c.have_solution = in->res->iterations > 0 && (in->status >= 0 || in->status == SC_ENOCONV);
    obsfile_format_utc(in->lt, in->fr->t0, c.t0, sizeof c.t0);
    c.n_warn = c.n_est_warn = report_warning_texts(in->res, c.warn, REPORT_WARN_MAX);
    for (k = 0; k < in->n_extra_warnings && c.n_warn < REPORT_WARN_MAX; k++)
        snprintf(c.warn[c.n_warn++], REPORT_WARN_LEN, "%s", in->extra_warnings[k]);
    c.rr = malloc((size_t)in->n * sizeof *c.rr);
    st = c.rr && c.have_solution
             ? report_residuals(in->ec, in->st, in->fr, in->obs, in->n, in->res, in->edit, c.rr)
             : SC_OK;
    if (st < 0) {
        free(c.rr);
        c.rr = NULL;
        if (c.n_warn < REPORT_WARN_MAX)
            snprintf(c.warn[c.n_warn++], REPORT_WARN_LEN, "the residuals could not be "
                     "recomputed: no residual plots");
    } else if (!c.have_solution) {
        free(c.rr);
        c.rr = NULL;
    }
    c.have_hist = c.rr && report_histogram(c.rr, in->n, in->res->weight_sigma, &c.hist) == SC_OK;
    c.idx = malloc((size_t)in->n * sizeof *c.idx);
    c.n_idx = !c.idx ? -1
              : report_series_pick(c.rr, in->n, in->full_series ? in->n : REPORT_SERIES_MAX, c.idx);
    if (c.n_idx < 0) {
        free(c.rr);
        free(c.idx);
        return emsg(msg, n, "report: out of memory");
    }
    st = write_file(dir, "report.json", &c, write_json, msg, n);
    if (st == 0)
        st = write_file(dir, "report.html", &c, write_html, msg, n);
    free(c.rr);
    free(c.idx);
    return st;
}
