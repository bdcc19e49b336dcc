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

static int
residuals_at(const sc_est_config *ec, const sc_station *st, const sc_iframe *fr,
             const sc_obs *obs, int n, const double x0[6], const double bias[4], int with_dt,
             report_resid *out, int after)
{
    sc_traj tr;
    sc_traj_node *buf = NULL;
    double dt = with_dt ? bias[3] : 0.0;
    int j, s = trajectory(ec, fr, obs, n, x0, dt, &tr, &buf);
    for (j = 0; s >= 0 && j < n; j++) {
        const sc_obs *o = &obs[j];
        double *r = after ? out[j].after : out[j].before;
        sc_obs_pred p;
        s = sc_obs_predict(&ec->obs, st, fr, &tr, sc_time_diff(o->t, fr->t0) - dt,
                           SC_OBS_WANT_VALUES, &p);
        if (s < 0)
            break;
        r[0] = o->flags & SC_OBS_NO_RANGE ? NAN : o->range_m - (p.range_m + bias[0]);
        r[1] = o->flags & SC_OBS_NO_ANGLES ? NAN : sc_wrap_pi(o->az_rad - (p.az_rad + bias[1]));
        r[2] = o->flags & SC_OBS_NO_ANGLES ? NAN : o->el_rad - (p.el_rad + bias[2]);
    }
    free(buf);
    return s < 0 ? s : SC_OK;
}

int
report_residuals(const sc_est_config *ec, const sc_station *st, const sc_iframe *fr,
                 const sc_obs *obs, int n, const sc_est_result *res,
                 const unsigned char *edit, report_resid *out)
{
    static const double zero[4] = {0.0, 0.0, 0.0, 0.0};
    double x0[6];
    report_resid *tmp;
    int j, s, s0;
    if (!ec || !st || !fr || !obs || !res || !out || n < 1)
        return SC_EINVAL;
    tmp = malloc((size_t)n * sizeof *tmp);
    if (!tmp)
        return SC_EFULL;
    for (j = 0; j < n; j++) {
        tmp[j].t_s = sc_time_diff(obs[j].t, fr->t0);
        tmp[j].edit = edit ? edit[j] : 0;
        tmp[j].before[0] = tmp[j].before[1] = tmp[j].before[2] = NAN;
    }
    s = residuals_at(ec, st, fr, obs, n, res->x0, res->bias, res->np > 9, tmp, 1);
    s0 = sc_est_initial_orbit(st, fr, obs, n, x0);
    if (s >= 0 && s0 >= 0)
        s0 = residuals_at(ec, st, fr, obs, n, x0, zero, 0, tmp, 0);
    if (s >= 0)
        memcpy(out, tmp, (size_t)n * sizeof *tmp);
    free(tmp);
    return s < 0 ? s : s0 < 0 ? SC_ENODATA : SC_OK;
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
    json_history(&w, in);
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

static void
axes(FILE *f, const frame *fr, const char *xlabel, const char *ylabel)
{
    double s, v;
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" class=\"area\"/>\n",
            fr->l, fr->t, fr->w, fr->h);
    s = nice_step(fr->y1 - fr->y0, 5);
    for (v = ceil(fr->y0 / s) * s; v <= fr->y1 + 1e-9 * s; v += s) {
        double y = py(fr, v), vv = fabs(v) < 1e-9 * s ? 0.0 : v;
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" class=\"yt\">%.6g</text>\n", fr->l, fr->l + fr->w,
                y, y, vv == 0.0 ? "zero" : "grid", fr->l - 4, y + 3, vv);
    }
    s = nice_step(fr->x1 - fr->x0, 6);
    for (v = ceil(fr->x0 / s) * s; v <= fr->x1 + 1e-9 * s; v += s) {
        double x = px(fr, v);
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" class=\"grid\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" class=\"xt\">%.6g</text>\n", x, x, fr->t,
                fr->t + fr->h, x, fr->t + fr->h + 13, fabs(v) < 1e-9 * s ? 0.0 : v);
    }
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"xl\">%s</text>", fr->l + fr->w / 2,
            fr->t + fr->h + 28, xlabel);
    fprintf(f, "<text x=\"12\" y=\"%.1f\" class=\"yl\" transform=\"rotate(-90 12 %.1f)\">%s"
            "</text>\n", fr->t + fr->h / 2, fr->t + fr->h / 2, ylabel);
}

/* residuals of component i against time, before (after = 0) or after */
static void
svg_residuals(FILE *f, const report_ctx *c, int i, int after)
{
    const report_input *in = c->in;
    double sc = i ? 1e3 : 1.0, lo = INFINITY, hi = -INFINITY;
    int j, n = in->n, thin = n > MAX_PLOT_POINTS ? (n + MAX_PLOT_POINTS - 1) / MAX_PLOT_POINTS : 1;
    int n_edit = 0;
    frame fr = {0, 0, 0, 0, 64, 26, 480, 170};
    for (j = 0; j < n; j++) {
        double y = (after ? c->rr[j].after[i] : c->rr[j].before[i]) * sc;
        if (!isfinite(y) || (c->rr[j].edit & (1u << i)))
            continue;
        lo = y < lo ? y : lo;
        hi = y > hi ? y : hi;
    }
    if (!(hi >= lo))
        lo = hi = 0.0;
    lo = lo > 0 ? 0 : lo;
    hi = hi < 0 ? 0 : hi;
    widen(&lo, &hi);
    fr.x0 = c->rr[0].t_s;
    fr.x1 = c->rr[n - 1].t_s;
    widen(&fr.x0, &fr.x1);
    fr.y0 = lo - 0.05 * (hi - lo);
    fr.y1 = hi + 0.05 * (hi - lo);
    fprintf(f, "<svg id=\"plot-res-%s-%s\" class=\"plot\" width=\"560\" height=\"236\" "
            "viewBox=\"0 0 560 236\" xmlns=\"http://www.w3.org/2000/svg\">\n", comp_name[i],
            after ? "after" : "before");
    fprintf(f, "<text x=\"64\" y=\"16\" class=\"title\">%s residual %s the fit (%s)</text>\n",
            comp_name[i], after ? "after" : "before", comp_unit[i]);
    axes(f, &fr, "time from T0 (s)", comp_unit[i]);
    fputs("<path class=\"pts\" d=\"", f);
    for (j = 0; j < n; j += thin) {
        double y = (after ? c->rr[j].after[i] : c->rr[j].before[i]) * sc;
        if (isfinite(y) && !(c->rr[j].edit & (1u << i)))
            fprintf(f, "M%.1f %.1fh0", px(&fr, c->rr[j].t_s), py(&fr, y));
    }
    fputs("\"/>\n<path class=\"edit\" d=\"", f);
    for (j = 0; j < n; j++) {
        double y = (after ? c->rr[j].after[i] : c->rr[j].before[i]) * sc;
        if (isfinite(y) && (c->rr[j].edit & (1u << i))) {
            fprintf(f, "M%.1f %.1fl6 6m0 -6l-6 6", px(&fr, c->rr[j].t_s) - 3, py(&fr, y) - 3);
            n_edit++;
        }
    }
    fputs("\"/>\n", f);
    fprintf(f, "<text x=\"540\" y=\"16\" class=\"note\">%d edited (red x)%s</text>\n", n_edit,
            thin > 1 ? ", every point not shown" : "");
    fputs("</svg>\n", f);
}

/* the sky track: azimuth clockwise from north, zenith at the centre */
static void
svg_sky(FILE *f, const report_input *in, const report_resid *rr)
{
    const double cx = 170, cy = 165, R = 135;
    int j, k, first = -1, last = -1, thin = in->n > MAX_PLOT_POINTS ? in->n / MAX_PLOT_POINTS + 1 : 1;
    static const char *const card[4] = {"N", "E", "S", "W"};
    fputs("<svg id=\"plot-sky\" class=\"plot\" width=\"340\" height=\"330\" viewBox=\"0 0 340 "
          "330\" xmlns=\"http://www.w3.org/2000/svg\">\n<text x=\"8\" y=\"16\" class=\"title\">"
          "sky track (azimuth from north, clockwise; elevation)</text>\n", f);
    for (k = 0; k <= 2; k++)
        fprintf(f, "<circle cx=\"%.0f\" cy=\"%.0f\" r=\"%.1f\" class=\"ring\"/><text x=\"%.1f\" "
                "y=\"%.1f\" class=\"note\">%d&#176;</text>\n", cx, cy, R * (3 - k) / 3.0,
                cx + 3, cy - R * (3 - k) / 3.0 + 11, 30 * k);
    for (k = 0; k < 12; k++) {
        double a = k * 30.0 * SC_DEG_RAD;
        fprintf(f, "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.1f\" y2=\"%.1f\" class=\"grid\"/>\n", cx,
                cy, cx + R * sin(a), cy - R * cos(a));
    }
    for (k = 0; k < 4; k++) {
        double a = k * 90.0 * SC_DEG_RAD;
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"card\">%s</text>\n",
                cx + (R + 12) * sin(a), cy - (R + 12) * cos(a) + 4, card[k]);
    }
    fputs("<path class=\"pts\" d=\"", f);
    for (j = 0; j < in->n; j++) {
        const sc_obs *o = &in->obs[j];
        double r;
        if (o->flags & SC_OBS_NO_ANGLES)
            continue;
        last = j;
        first = first < 0 ? j : first;
        if (j % thin)
            continue;
        r = (90.0 - o->el_rad / SC_DEG_RAD) / 90.0 * R;
        r = r < 0 ? 0 : r;
        fprintf(f, "M%.1f %.1fh0", cx + r * sin(o->az_rad), cy - r * cos(o->az_rad));
    }
    fputs("\"/>\n<path class=\"edit\" d=\"", f);
    for (j = 0; rr && j < in->n; j++) {
        const sc_obs *o = &in->obs[j];
        double r = (90.0 - o->el_rad / SC_DEG_RAD) / 90.0 * R;
        if (!(o->flags & SC_OBS_NO_ANGLES) && (rr[j].edit & (SC_EDIT_AZ | SC_EDIT_EL)))
            fprintf(f, "M%.1f %.1fl6 6m0 -6l-6 6", cx + r * sin(o->az_rad) - 3,
                    cy - r * cos(o->az_rad) - 3);
    }
    fputs("\"/>\n", f);
    for (k = 0; k < 2 && first >= 0; k++) {
        const sc_obs *o = &in->obs[k ? last : first];
        double r = (90.0 - o->el_rad / SC_DEG_RAD) / 90.0 * R;
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"note\">%s</text>\n",
                cx + r * sin(o->az_rad) + 4, cy - r * cos(o->az_rad) - 4, k ? "end" : "start");
    }
    fputs("</svg>\n", f);
}

/* one bias: the estimate with its 1- and 3-sigma bars, and zero */
static void
svg_bias(FILE *f, const sc_est_result *e, int k)
{
    double s = bias_scale[k], b = e->bias[k] * s, sg = e->sigma[6 + k] * s, lo, hi;
    frame fr = {0, 0, 0, 1, 20, 30, 520, 20};
    lo = b - 4 * (sg > 0 ? sg : 1);
    hi = b + 4 * (sg > 0 ? sg : 1);
    fr.x0 = lo;
    fr.x1 = hi;
    fprintf(f, "<svg id=\"plot-bias-%s\" class=\"plot bias\" width=\"560\" height=\"78\" "
            "viewBox=\"0 0 560 78\" xmlns=\"http://www.w3.org/2000/svg\">\n", param_short[6 + k]);
    fprintf(f, "<text x=\"20\" y=\"16\" class=\"title\">%s = %+.6g %s, 1&#963; %.3g %s "
            "(thick: 1&#963;, thin: 3&#963;)</text>\n", bias_name[k], b, bias_unit[k], sg,
            bias_unit[k]);
    {
        double st = nice_step(hi - lo, 6), v;
        fprintf(f, "<line x1=\"20\" x2=\"540\" y1=\"50\" y2=\"50\" class=\"grid\"/>\n");
        for (v = ceil(lo / st) * st; v <= hi; v += st)
            fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"47\" y2=\"53\" class=\"grid\"/><text "
                    "x=\"%.1f\" y=\"68\" class=\"xt\">%.6g</text>\n", px(&fr, v), px(&fr, v),
                    px(&fr, v), fabs(v) < 1e-9 * st ? 0.0 : v);
    }
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"40\" y2=\"40\" class=\"bar3\"/>\n",
            px(&fr, b - 3 * sg), px(&fr, b + 3 * sg));
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"40\" y2=\"40\" class=\"bar1\"/>\n",
            px(&fr, b - sg), px(&fr, b + sg));
    fprintf(f, "<circle cx=\"%.1f\" cy=\"40\" r=\"4\" class=\"est\"/>\n", px(&fr, b));
    if (0.0 >= lo && 0.0 <= hi)
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"28\" y2=\"56\" class=\"zero\"/>\n",
                px(&fr, 0.0), px(&fr, 0.0));
    else
        fprintf(f, "<text x=\"540\" y=\"30\" class=\"note\">zero is %.3g &#963; away</text>\n",
                sg > 0 ? fabs(b) / sg : 0.0);
    fputs("</svg>\n", f);
}

/* several passes: each pass's estimate (grey, 1 and 3 sigma) and the
 * fused estimate after it (blue line, 1-sigma band) */
static void
svg_history(FILE *f, const report_input *in, int k)
{
    const report_history_entry *h = in->history;
    int i, n = in->n_history;
    double s = bias_scale[k], lo = INFINITY, hi = -INFINITY;
    frame fr = {0.5, n + 0.5, 0, 0, 64, 26, 480, 170};
    for (i = 0; i < n; i++) {
        double a = h[i].bias[k] * s, sa = 3 * h[i].sigma[k] * s;
        double b = h[i].fused_bias[k] * s, sb = h[i].fused_sigma[k] * s;
        lo = fmin(lo, fmin(a - sa, b - sb));
        hi = fmax(hi, fmax(a + sa, b + sb));
    }
    widen(&lo, &hi);
    fr.y0 = lo;
    fr.y1 = hi;
    fprintf(f, "<svg id=\"plot-history-%s\" class=\"plot\" width=\"560\" height=\"236\" "
            "viewBox=\"0 0 560 236\" xmlns=\"http://www.w3.org/2000/svg\">\n", param_short[6 + k]);
    fprintf(f, "<text x=\"64\" y=\"16\" class=\"title\">%s over %d passes (%s): grey each "
            "pass, blue the fused estimate</text>\n", bias_name[k], n, bias_unit[k]);
    axes(f, &fr, "pass", bias_unit[k]);
    fputs("<path class=\"band\" d=\"", f);
    for (i = 0; i < n; i++)
        fprintf(f, "%c%.1f %.1f", i ? 'L' : 'M', px(&fr, i + 1.0),
                py(&fr, (h[i].fused_bias[k] + h[i].fused_sigma[k]) * s));
    for (i = n - 1; i >= 0; i--)
        fprintf(f, "L%.1f %.1f", px(&fr, i + 1.0), py(&fr, (h[i].fused_bias[k] - h[i].fused_sigma[k]) * s));
    fputs("Z\"/>\n<path class=\"fused\" d=\"", f);
    for (i = 0; i < n; i++)
        fprintf(f, "%c%.1f %.1f", i ? 'L' : 'M', px(&fr, i + 1.0), py(&fr, h[i].fused_bias[k] * s));
    fputs("\"/>\n", f);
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
    fputs("</svg>\n", f);
}

/* the correlation matrix: red +1, white 0, blue -1 */
static void
svg_corr(FILE *f, const sc_est_result *e)
{
    int i, j, np = e->np, cell = 40, off = 36, size = off + np * cell + 8;
    fprintf(f, "<svg id=\"plot-correlation\" class=\"plot\" width=\"%d\" height=\"%d\" "
            "viewBox=\"0 0 %d %d\" xmlns=\"http://www.w3.org/2000/svg\">\n", size, size + 20,
            size, size + 20);
    fprintf(f, "<text x=\"4\" y=\"14\" class=\"title\">correlation matrix</text>\n");
    for (i = 0; i < np; i++) {
        fprintf(f, "<text x=\"%d\" y=\"%d\" class=\"card\">%s</text>", off + i * cell + cell / 2,
                off - 4 + 16, param_short[i]);
        fprintf(f, "<text x=\"%d\" y=\"%d\" class=\"yt\">%s</text>\n", off - 4,
                off + 20 + i * cell + cell / 2 + 4, param_short[i]);
        for (j = 0; j < np; j++) {
            double r = e->corr[i][j], a = fabs(r) > 1 ? 1 : fabs(r);
            int lvl = (int)lround(255.0 * (1.0 - a));
            fprintf(f, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"rgb(%d,%d,%d)\">"
                    "<title>%s-%s %.6f</title></rect><text x=\"%d\" y=\"%d\" class=\"cell%s\">%.2f"
                    "</text>\n", off + j * cell, off + 20 + i * cell, cell - 1, cell - 1,
                    r >= 0 ? 255 : lvl, lvl, r >= 0 ? lvl : 255, param_short[i], param_short[j],
                    r, off + j * cell + cell / 2, off + 20 + i * cell + cell / 2 + 4,
                    a > 0.6 ? " inv" : "", r);
        }
    }
    fputs("</svg>\n", f);
}

static const char css[] =
    "body{font:14px/1.4 sans-serif;margin:16px 24px;color:#222;max-width:1180px}"
    "h1{font-size:20px}h2{font-size:16px;margin-top:22px;border-bottom:1px solid #ccc}"
    "table{border-collapse:collapse}td,th{padding:2px 10px;text-align:right;"
    "border-bottom:1px solid #eee}th{text-align:left}td.l{text-align:left}"
    ".grid-2{display:flex;flex-wrap:wrap;gap:8px}"
    ".plot text{font:11px sans-serif;fill:#333}.plot .title{font-size:12px;font-weight:bold}"
    ".area{fill:#fbfbfb;stroke:#999}.grid{stroke:#ddd}.zero{stroke:#555;stroke-width:1.2}"
    ".yt{text-anchor:end}.xt,.xl,.card{text-anchor:middle}.note{text-anchor:end;fill:#666}"
    ".pts{stroke:#1f5fa8;stroke-width:2.2;stroke-linecap:round;fill:none}"
    ".edit{stroke:#d62728;stroke-width:1.5;fill:none}.ring{fill:none;stroke:#bbb}"
    ".bar1{stroke:#1f5fa8;stroke-width:7}.bar3{stroke:#1f5fa8;stroke-width:2}"
    ".est{fill:#fff;stroke:#000;stroke-width:1.5}.band{fill:#a8c8ef;opacity:.6}"
    ".fused{stroke:#1f5fa8;stroke-width:2;fill:none}.hbar1{stroke:#777;stroke-width:4}"
    ".hbar3{stroke:#999;stroke-width:1.2}.hest{fill:#444}"
    ".cell{text-anchor:middle;font-size:10px}.cell.inv{fill:#fff}"
    ".warn li{color:#8a4b00}.ok{color:#2a7a2a}.bad{color:#b00}";

static void
html_summary(FILE *f, const report_ctx *c)
{
    const sc_est_result *e = c->in->res;
    int k;
    fputs("<h2>Estimate</h2>\n<table id=\"summary\"><tr><th>zero value</th><th>estimate</th>"
          "<th>1&#963;</th><th>correction to apply (&#8722;bias)</th><th>correlation with "
          "the orbit</th></tr>\n", f);
    for (k = 0; k < nbias(e); k++) {
        int prec = k == 0 ? 4 : k == 3 ? 6 : 6;
        double s = bias_scale[k];
        fprintf(f, "<tr><td class=\"l\">%s</td><td id=\"bias-%s\">%+.*f %s</td><td>%.*f %s"
                "</td><td>%+.*f %s</td><td>%.4f</td></tr>\n", bias_name[k], param_short[6 + k],
                prec, e->bias[k] * s, bias_unit[k], prec, e->sigma[6 + k] * s, bias_unit[k],
                prec, -e->bias[k] * s, bias_unit[k], e->bias_orbit_corr[k]);
    }
    fputs("</table>\n<table id=\"fit\">", f);
    fprintf(f, "<tr><th>status</th><td class=\"l %s\">%s%s%s (%s after %d iterations)</td></tr>\n",
            c->in->status >= 0 ? "ok" : "bad", sc_strerror(c->in->status),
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

static void
write_html(FILE *f, const report_ctx *c)
{
    const report_input *in = c->in;
    const sc_est_result *e = in->res;
    int i, k;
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
        fputs("<h2>Bias estimates</h2>\n<div>\n", f);
        for (k = 0; k < nbias(e); k++)
            svg_bias(f, e, k);
        fputs("</div>\n", f);
    }
    if (in->n_history >= 2) {
        fputs("<h2>Fused estimate over the passes</h2>\n<div class=\"grid-2\">\n", f);
        for (k = 0; k < in->history[0].np && k < 4; k++)
            svg_history(f, in, k);
        fputs("</div>\n", f);
    }
    if (c->rr) {
        fputs("<h2>Residuals (observed &#8722; modelled &#8722; bias)</h2>\n<p>Before: at the "
              "pass's own initial orbit with zero biases, where the estimator starts. After: at "
              "the solution. Red crosses: points edited out by the k-sigma test.</p>\n"
              "<div class=\"grid-2\">\n", f);
        for (i = 0; i < 3; i++) {
            svg_residuals(f, c, i, 0);
            if (c->have_solution)
                svg_residuals(f, c, i, 1);
        }
        fputs("</div>\n", f);
    }
    fputs("<h2>Sky track and correlations</h2>\n<div class=\"grid-2\">\n", f);
    svg_sky(f, in, c->rr);
    if (c->have_solution)
        svg_corr(f, e);
    fputs("</div>\n<script>\n/* a self-check the tests read back: plots present */\n"
          "document.body.setAttribute('data-plots',\n"
          "  String(document.querySelectorAll('svg.plot').length));\n</script>\n"
          "</body></html>\n", f);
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
    if (st < 0 && st != SC_ENODATA) { /* ENODATA: no initial orbit, "before" is NaN */
        free(c.rr);
        c.rr = NULL;
        if (c.n_warn < REPORT_WARN_MAX)
            snprintf(c.warn[c.n_warn++], REPORT_WARN_LEN, "the residuals could not be "
                     "recomputed: no residual plots");
    } else if (!c.have_solution) {
        free(c.rr);
        c.rr = NULL;
    }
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
