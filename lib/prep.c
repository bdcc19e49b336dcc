/*
 * prep.c - the preprocessing steps and the pipeline (seed 1.1).
 * See selfcal/prep.h.  The outlier step is in prep_outlier.c, the noise
 * statistics in prep_noise.c.
 */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/prep.h"
#include "selfcal/status.h"

void
sc_prep_defaults(sc_prep_config *c)
{
    memset(c, 0, sizeof *c);
    c->unwrap.enable = 1;
    c->unwrap.keyhole_el_rad = 85.0 * SC_DEG_RAD;
    c->noise.enable = 1;
    c->noise.diff_order = 6;
    c->noise.fit_degree = 3;
    c->noise.fit_window = 32;
    c->noise.max_gap_s = 2.0;
    c->outlier.enable = 1;
    c->outlier.method = SC_PREP_OUTLIER_POLY;
    c->outlier.window = 32;
    c->outlier.degree = 3;
    c->outlier.k_sigma = 5.0;
    c->outlier.max_run = 3;
    c->outlier.max_iter = 5;
    c->outlier.max_gap_s = 2.0;
    c->outlier.sigma_floor[0] = SC_PREP_SIGMA_FLOOR_RANGE_M;
    c->outlier.sigma_floor[1] = SC_PREP_SIGMA_FLOOR_ANGLE_RAD;
    c->outlier.sigma_floor[2] = SC_PREP_SIGMA_FLOOR_ANGLE_RAD;
    c->syst.enable = 1;
    c->syst.max_el_rad = 89.0 * SC_DEG_RAD;
    c->time.enable = 1;
    c->time.tag_ref = SC_TAG_RECEIVE;
    c->refr.enable = 1;
    c->refr.model = SC_PREP_REFR_RAY;
    sc_refr_atmos_standard(&c->refr.atmos);
    c->refr.tec_tecu = 10.0;
    c->refr.freq_hz = 5.6e9;
    c->refr.shell_h_m = 350e3;
    c->refr.met_max_age_s = SC_PREP_MET_MAX_AGE_S;
    c->cutoff.enable = 1;
    c->cutoff.min_el_rad = 5.0 * SC_DEG_RAD;
}

int
sc_prep_times(const sc_obs *obs, int n, sc_prep_work *w)
{
    int i;
    if (!obs || !w || !w->t || n < 0)
        return SC_EINVAL;
    if (n > w->cap)
        return SC_EFULL;
    for (i = 0; i < n; i++)
        w->t[i] = sc_time_diff(obs[i].t, obs[0].t);
    return SC_OK;
}

/* ---- step 1 --------------------------------------------------------- */

int
sc_prep_unwrap(const sc_prep_unwrap_config *c, sc_obs *obs, int n, sc_prep_unwrap_stats *s)
{
    double prev_raw = 0.0, prev = 0.0;
    int i;
    if (!c || !s || (n > 0 && !obs) || n < 0)
        return SC_EINVAL;
    for (i = 0; i < n; i++)
        if (!isfinite(obs[i].az_rad) || !isfinite(obs[i].el_rad))
            return SC_EINVAL;
    memset(s, 0, sizeof *s);
    for (i = 0; i < n; i++) {
        double raw = obs[i].az_rad, a;
        if (i == 0) {
            a = sc_wrap_2pi(raw);
            s->az_min_rad = s->az_max_rad = a;
        } else {
            double d = raw - prev_raw;
            a = prev + sc_wrap_pi(d);
            /* a raw step longer than half a turn went through north */
            if (fabs(d) > SC_PI)
                s->n_crossings++;
        }
        prev_raw = raw;
        prev = a;
        obs[i].az_rad = a;
        s->az_min_rad = a < s->az_min_rad ? a : s->az_min_rad;
        s->az_max_rad = a > s->az_max_rad ? a : s->az_max_rad;
        if (obs[i].el_rad > c->keyhole_el_rad && !(obs[i].flags & SC_OBS_NO_ANGLES)) {
            obs[i].flags |= SC_OBS_NO_ANGLES | SC_OBS_EDITED;
            s->n_keyhole++;
        }
    }
    return SC_OK;
}

/* ---- step 4 --------------------------------------------------------- */

void
sc_prep_pointing_terms(const sc_prep_pointing *pm, double az_rad, double el_rad,
                       double *daz_rad, double *del_rad)
{
    double ce = cos(el_rad), te = tan(el_rad), da = az_rad - pm->tilt_az_rad;
    *daz_rad = pm->az_zero_rad + pm->collimation_rad / ce + pm->nonorth_rad * te
               + pm->tilt_rad * sin(da) * te;
    *del_rad = pm->el_zero_rad + pm->tilt_rad * cos(da) + pm->droop_rad * ce;
}

static int
pointing_ok(const sc_prep_pointing *pm)
{
    double v[9] = {pm->az_zero_rad, pm->el_zero_rad, pm->collimation_rad, pm->nonorth_rad,
                   pm->droop_rad, pm->tilt_rad, pm->tilt_az_rad, pm->range_scale,
                   pm->range_offset_m};
    int i;
    for (i = 0; i < 9; i++)
        if (!isfinite(v[i]))
            return 0;
    return pm->range_scale > -1.0;
}

static void
track_max(double *m, double x)
{
    if (fabs(x) > *m)
        *m = fabs(x);
}

int
sc_prep_systematic(const sc_prep_syst_config *c, sc_obs *obs, int n, sc_prep_syst_stats *s)
{
    const sc_prep_pointing *pm;
    int i;
    if (!c || !s || (n > 0 && !obs) || n < 0 || !pointing_ok(&c->model))
        return SC_EINVAL;
    memset(s, 0, sizeof *s);
    pm = &c->model;
    for (i = 0; i < n; i++) {
        sc_obs *o = &obs[i];
        int changed = 0;
        if (!(o->flags & SC_OBS_NO_RANGE) && (pm->range_scale != 0.0 || pm->range_offset_m != 0.0)) {
            double r = (o->range_m - pm->range_offset_m) / (1.0 + pm->range_scale);
            track_max(&s->max_drange_m, o->range_m - r);
            o->range_m = r;
            changed = 1;
        }
        if (!(o->flags & SC_OBS_NO_ANGLES)) {
            double da, de;
            if (fabs(o->el_rad) > c->max_el_rad) {
                o->flags |= SC_OBS_NO_ANGLES | SC_OBS_EDITED;
                s->n_flagged++;
            } else {
                sc_prep_pointing_terms(pm, o->az_rad, o->el_rad, &da, &de);
                if (da != 0.0 || de != 0.0) {
                    o->az_rad -= da;
                    o->el_rad -= de;
                    track_max(&s->max_daz_rad, da);
                    track_max(&s->max_del_rad, de);
                    changed = 1;
                }
            }
        }
        s->n_changed += changed;
    }
    return SC_OK;
}

/* ---- step 5 --------------------------------------------------------- */

int
sc_prep_timetag(const sc_prep_time_config *c, sc_obs *obs, int n, sc_prep_work *w,
                sc_prep_time_stats *s)
{
    int i;
    if (!c || !s || (n > 0 && !obs) || n < 0 || !(fabs(c->latency_s) <= 10.0))
        return SC_EINVAL;
    memset(s, 0, sizeof *s);
    s->shift_s = -c->latency_s;
    if (c->latency_s == 0.0)
        return SC_OK;
    for (i = 0; i < n; i++)
        obs[i].t = sc_time_add(obs[i].t, -c->latency_s);
    s->n_changed = n;
    /* the relative times do not change: every tag moves by the same */
    (void)w;
    return SC_OK;
}

/* ---- step 6 --------------------------------------------------------- */

static void
flag_out(sc_obs *o)
{
    o->flags |= SC_OBS_EDITED | SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES;
}

/* bending and delay by P.834 and Saastamoinen at apparent elevation e */
static int
formula_effects(const sc_prep_refr_config *c, double zhd, double zwd, double e,
                double *bend, double *delay)
{
    double h = c->atmos.station_h_m < 0.0 ? 0.0 : c->atmos.station_h_m;
    int st = sc_refr_p834_bending(e, h, bend);
    if (st < 0)
        return st;
    *delay = zhd * sc_refr_chao_dry(e - *bend) + zwd * sc_refr_chao_wet(e - *bend);
    return SC_OK;
}

/* the effects (measured minus true) on one point; SC_EDOMAIN: out of range */
static int
refr_effects(const sc_prep_refr_config *c, const sc_refr_table *tb, double zhd, double zwd,
             const sc_obs *o, double *bend, double *delay)
{
    double e_app = o->el_rad - c->el_bias_rad, r = o->range_m - c->range_bias_m, eg, rg;
    int st;
    if (!(e_app >= SC_REFR_MIN_EL_RAD && e_app <= 0.5 * SC_PI))
        return SC_EDOMAIN;
    if (c->model == SC_PREP_REFR_RAY) {
        if ((st = sc_refr_correct_ray(tb, e_app, r, &eg, &rg)) < 0)
            return st;
        *bend = e_app - eg;
        *delay = r - rg;
    } else if ((st = formula_effects(c, zhd, zwd, e_app, bend, delay)) < 0) {
        return st;
    }
    if (c->iono) {
        double di;
        if ((st = sc_refr_iono_delay(c->tec_tecu, c->freq_hz, e_app - *bend, c->shell_h_m,
                                     c->atmos.earth_radius_m, &di)) < 0)
            return st;
        *delay += di;
    }
    return SC_OK;
}

static int
refr_setup(const sc_prep_refr_config *c, sc_prep_work *w, double *zhd, double *zwd,
           double *n0)
{
    const sc_refr_atmos *a = &c->atmos;
    sc_refr_model m;
    double e;
    int st;
    if ((st = sc_refr_model_init(a, &m)) < 0)
        return st;
    *n0 = m.n0_units;
    if (c->model == SC_PREP_REFR_RAY) {
        if (!w || !w->table)
            return SC_EINVAL;
        return sc_refr_table_init(a, w->table);
    }
    if (c->model != SC_PREP_REFR_FORMULA)
        return SC_EINVAL;
    if ((st = sc_refr_vapour(a->pressure_hpa, a->temperature_k, a->rh_percent, &e)) < 0)
        return st;
    return sc_refr_saastamoinen(a->pressure_hpa, a->temperature_k, e, a->lat_rad,
                                a->station_h_m, zhd, zwd);
}

/* the met series: in time order, values in range; every observation
 * within max_age of the record it takes */
static int
met_check(const sc_prep_refr_config *c, const sc_obs *obs, int n, sc_prep_refr_stats *s)
{
    double age = c->met_max_age_s > 0.0 ? c->met_max_age_s : SC_PREP_MET_MAX_AGE_S;
    int i, k = 0;
    for (i = 0; i < c->n_met; i++) {
        const sc_prep_met *m = &c->met[i];
        if (!(m->pressure_hpa > 100.0 && m->pressure_hpa < 1200.0) ||
            !(m->temperature_k > 180.0 && m->temperature_k < 340.0) ||
            !(m->rh_percent >= 0.0 && m->rh_percent <= 100.0) || !isfinite(m->t.f) ||
            (i > 0 && !(sc_time_diff(m->t, c->met[i - 1].t) > 0.0)))
            return SC_EINVAL;
    }
    for (i = 0; i < n; i++) {
        double d;
        while (k + 1 < c->n_met && sc_time_diff(obs[i].t, c->met[k + 1].t) >= 0.0)
            k++;
        d = fabs(sc_time_diff(obs[i].t, c->met[k].t));
        if (d > s->max_met_age_s)
            s->max_met_age_s = d;
        if (d > age)
            return SC_EDOMAIN;
    }
    return SC_OK;
}

int
sc_prep_refraction(const sc_prep_refr_config *c, sc_obs *obs, int n, sc_prep_work *w,
                   sc_prep_refr_stats *s)
{
    double zhd = 0.0, zwd = 0.0, n0 = 0.0;
    sc_prep_refr_config cm;
    int i, st, k = -1;
    if (!c || !s || (n > 0 && !obs) || n < 0 || !isfinite(c->el_bias_rad)
        || !isfinite(c->range_bias_m) || (c->met && c->n_met < 1))
        return SC_EINVAL;
    memset(s, 0, sizeof *s);
    if (c->met && (st = met_check(c, obs, n, s)) < 0)
        return st;
    cm = *c;
    if (!c->met && (st = refr_setup(c, w, &zhd, &zwd, &n0)) < 0)
        return st;
    s->n0_units = n0;
    for (i = 0; i < n; i++) {
        sc_obs *o = &obs[i];
        double bend, delay;
        if (c->met) {
            /* the record in force at this tag; the model rebuilt when it
             * changes */
            int kk = k < 0 ? 0 : k;
            while (kk + 1 < c->n_met && sc_time_diff(o->t, c->met[kk + 1].t) >= 0.0)
                kk++;
            if (kk != k) {
                k = kk;
                cm.atmos.pressure_hpa = c->met[k].pressure_hpa;
                cm.atmos.temperature_k = c->met[k].temperature_k;
                cm.atmos.rh_percent = c->met[k].rh_percent;
                if ((st = refr_setup(&cm, w, &zhd, &zwd, &n0)) < 0)
                    return st;
                s->n0_units = n0;
                s->n_met_used++;
            }
        }
        if ((o->flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) == (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            continue;
        st = refr_effects(&cm, c->model == SC_PREP_REFR_RAY ? w->table : NULL, zhd, zwd, o,
                          &bend, &delay);
        if (st == SC_EDOMAIN) {
            flag_out(o);
            s->n_out_of_range++;
            continue;
        }
        if (st < 0)
            return st;
        if (!(o->flags & SC_OBS_NO_ANGLES))
            o->el_rad -= bend;
        if (!(o->flags & SC_OBS_NO_RANGE))
            o->range_m -= delay;
        track_max(&s->max_del_rad, bend);
        track_max(&s->max_drange_m, delay);
        s->n_changed++;
    }
    return SC_OK;
}

/* ---- step 7 --------------------------------------------------------- */

int
sc_prep_cutoff(const sc_prep_cutoff_config *c, sc_obs *obs, int n, sc_prep_cutoff_stats *s)
{
    int i;
    if (!c || !s || (n > 0 && !obs) || n < 0 || !isfinite(c->min_el_rad)
        || !isfinite(c->solve_min_el_rad) || !isfinite(c->el_bias_rad))
        return SC_EINVAL;
    memset(s, 0, sizeof *s);
    for (i = 0; i < n; i++) {
        double e = obs[i].el_rad - c->el_bias_rad;
        unsigned all = SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES;
        if ((obs[i].flags & all) == all)
            continue;
        if (e < c->min_el_rad) {
            flag_out(&obs[i]);
            s->n_cut++;
        } else if (e < c->solve_min_el_rad) {
            flag_out(&obs[i]);
            s->n_solve_cut++;
        }
    }
    return SC_OK;
}

/* ---- pipeline ------------------------------------------------------- */

static int
steps_1_to_3(const sc_prep_config *c, sc_obs *obs, int n, sc_prep_work *w, sc_prep_stats *s)
{
    int st;
    if (c->unwrap.enable && (st = sc_prep_unwrap(&c->unwrap, obs, n, &s->unwrap)) < 0)
        return st;
    memset(w->mark, 0, (size_t)n);
    if (c->noise.enable) {
        if ((st = sc_prep_noise(&c->noise, obs, n, w, &s->noise_first)) < 0)
            return st;
        s->noise = s->noise_first;
    }
    if (!c->outlier.enable)
        return SC_OK;
    if (!c->noise.enable)
        return SC_EINVAL;   /* the k-sigma test needs the sigmas */
    if (c->outlier.method == SC_PREP_OUTLIER_POLY) {
        /* marks with the robust sigma, then the clean sigma, then edit */
        if ((st = sc_prep_outliers(&c->outlier, s->noise_first.sigma, obs, n, w, 0,
                                   &s->outlier)) < 0)
            return st;
        if ((st = sc_prep_noise(&c->noise, obs, n, w, &s->noise)) < 0)
            return st;
    }
    return sc_prep_outliers(&c->outlier, s->noise.sigma, obs, n, w, 1, &s->outlier);
}

int
sc_prep_run(const sc_prep_config *c, sc_obs *obs, int n, sc_prep_work *w, sc_prep_stats *s)
{
    int st, i;
    if (!c || !obs || !w || !s || n < 1 || !w->mark || !w->fit || !w->scratch)
        return SC_EINVAL;
    memset(s, 0, sizeof *s);
    s->n_in = n;
    if ((st = sc_prep_times(obs, n, w)) < 0)
        return st;
    if ((st = steps_1_to_3(c, obs, n, w, s)) < 0)
        return st;
    if (c->syst.enable && (st = sc_prep_systematic(&c->syst, obs, n, &s->syst)) < 0)
        return st;
    if (c->time.enable && (st = sc_prep_timetag(&c->time, obs, n, w, &s->time)) < 0)
        return st;
    if (c->refr.enable && (st = sc_prep_refraction(&c->refr, obs, n, w, &s->refr)) < 0)
        return st;
    if (c->cutoff.enable) {
        sc_prep_cutoff_config cc = c->cutoff;
        cc.el_bias_rad = c->refr.el_bias_rad;
        if ((st = sc_prep_cutoff(&cc, obs, n, &s->cutoff)) < 0)
            return st;
    }
    for (i = 0; i < n; i++)
        if ((obs[i].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            != (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            s->n_usable++;
    return SC_OK;
}
