/* passsetup.c - see passsetup.h (moved here from selfcal-replay.c) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "models.h"
#include "passsetup.h"
#include "pipeline.h"
#include "selfcal/selfcal.h"

int
prepopts_queue(prepopts *p, const char *opt, const char *sec, const char *key, const char *v)
{
    if (p->n_set >= PREPOPTS_MAX)
        return cli_usage_error("%s: too many preprocessing settings (64 at most)", opt);
    if (strlen(sec) >= 128 || strlen(key) >= 128 || strlen(v) >= 128)
        return cli_usage_error("%s: setting too long", opt);
    strcpy(p->set[p->n_set][0], sec);
    strcpy(p->set[p->n_set][1], key);
    strcpy(p->set[p->n_set][2], v);
    p->n_set++;
    p->prep = 1;
    return 0;
}

/* --met P,T,RH: three settings */
static int
queue_met(prepopts *p, const char *opt, const char *v)
{
    static const char *const keys[3] = {"pressure_hpa", "temperature_c", "rh_percent"};
    double met[3];
    int k;
    if (cli_parse_list(opt, v, 3, 3, met, "P_HPA,T_C,RH_PCT") < 0)
        return -1;
    for (k = 0; k < 3; k++) {
        char b[40];
        snprintf(b, sizeof b, "%.17g", met[k]);
        if (prepopts_queue(p, opt, "refraction", keys[k], b) < 0)
            return -1;
    }
    return 0;
}

int
prepopts_value(prepopts *p, const char *opt, const char *v)
{
    static const char *const refr_models[2] = {"ray", "formula"};
    int m;
    if (!strcmp(opt, "--config")) {
        p->config = v;
        p->prep = 1;
        return 0;
    }
    if (!strcmp(opt, "--prep")) {
        const char *dot = strchr(v, '.'), *eq = strchr(v, '=');
        char sec[128], key[128];
        if (!dot || !eq || eq < dot || (size_t)(dot - v) >= sizeof sec
            || (size_t)(eq - dot - 1) >= sizeof key)
            return cli_usage_error("%s: expected SECTION.KEY=VALUE, got '%s'", opt, v);
        memcpy(sec, v, (size_t)(dot - v));
        sec[dot - v] = '\0';
        memcpy(key, dot + 1, (size_t)(eq - dot - 1));
        key[eq - dot - 1] = '\0';
        return prepopts_queue(p, opt, sec, key, eq + 1);
    }
    if (!strcmp(opt, "--latency"))
        return prepopts_queue(p, opt, "timetag", "latency_s", v);
    if (!strcmp(opt, "--cutoff"))
        return prepopts_queue(p, opt, "cutoff", "min_el_deg", v);
    if (!strcmp(opt, "--outlier-k"))
        return prepopts_queue(p, opt, "outliers", "k_sigma", v);
    if (!strcmp(opt, "--refraction-model"))
        return cli_parse_choice(opt, v, refr_models, 2, &m) < 0
               ? -1 : prepopts_queue(p, opt, "refraction", "model", v);
    if (!strcmp(opt, "--met"))
        return queue_met(p, opt, v);
    return 1;
}

int
prepopts_flag(prepopts *p, const char *opt)
{
    static const char *const flags[7][2] = {
        {"--no-unwrap", "unwrap"}, {"--no-noise", "noise"}, {"--no-outliers", "outliers"},
        {"--no-systematic", "systematic"}, {"--no-timetag", "timetag"},
        {"--no-refraction", "refraction"}, {"--no-cutoff", "cutoff"}};
    int k;
    if (!strcmp(opt, "--pipeline")) {
        p->prep = 1;
        return 0;
    }
    for (k = 0; k < 7; k++)
        if (!strcmp(opt, flags[k][0]))
            return prepopts_queue(p, opt, flags[k][1], "enable", "no") < 0 ? -1 : 0;
    return 1;
}

int
passsetup_prep(const char *prog, const prepopts *p, const char *config,
               const double sigma_m_mrad[3], const double site[3], prepconf *pc)
{
    /* the outlier test's floor from this run's a-priori sigmas, as
     * selfcald does (a tenth of them unless configured) */
    const double sg[3] = {sigma_m_mrad[0], sigma_m_mrad[1] * 1e-3, sigma_m_mrad[2] * 1e-3};
    char err[600];
    int k;
    prepconf_defaults(pc);
    if (config && prepconf_load(config, pc, err, sizeof err) < 0) {
        fprintf(stderr, "%s: %s\n", prog, err);
        return 1;
    }
    for (k = 0; k < p->n_set; k++)
        if (prepconf_set(pc, p->set[k][0], p->set[k][1], p->set[k][2], err, sizeof err) < 0) {
            fprintf(stderr, "%s: command line: %s\n", prog, err);
            return 2;
        }
    prepconf_floor_default(pc, sg);
    if (!pc->have_station_h) {
        double h = site[2];
        pc->prep.refr.atmos.station_h_m = h < -500.0 ? -500.0 : h > 9000.0 ? 9000.0 : h;
    }
    pc->prep.refr.atmos.lat_rad = site[0] * SC_DEG_RAD;
    return 0;
}

int
passsetup_models(const passsetup_opts *o, const sc_leap_table *lt, const sc_obs *obs, int n,
                 sc_iframe *fr, sc_gravity_field *field, sc_force_model *fm,
                 double *half_span_s)
{
    sc_epoch t0;
    int st = sc_pass_frame_span(obs, n, &t0, half_span_s);
    if (st < 0)
        return st;
    st = sc_iframe_init(fr, lt, t0, o->dut1_s, o->pole_arcsec[0] * SC_ARCSEC_RAD,
                        o->pole_arcsec[1] * SC_ARCSEC_RAD, models_frame_models[o->frame_model],
                        -*half_span_s, *half_span_s);
    if (st < 0)
        return st;
    st = models_force_setup(o->gravity, o->sun_moon && o->gravity != MODELS_TWO_BODY, fr, field,
                            fm, -*half_span_s, *half_span_s);
    if (st >= 0 && o->drag_b > 0.0) {
        fm->drag = 1;
        fm->drag_b_m2_kg = o->drag_b;
    }
    return st;
}

void
passsetup_estimator(const passsetup_opts *o, const sc_force_model *fm, const prepconf *pc,
                    sc_est_config *ec, sc_pass_config *pcfg)
{
    int k;
    sc_est_defaults(ec);
    ec->force = fm;
    ec->prop.method = o->gravity == MODELS_TWO_BODY ? SC_PROP_TWO_BODY
                                                    : (sc_prop_method)o->method;
    ec->prop.gm_m3_s2 = models_gm(o->gravity);
    ec->prop.step_s = o->step_s;
    ec->obs.light_time = o->light_time;
    ec->obs.tag_ref = (sc_timetag_ref)o->tag;
    ec->sigma_range_m = o->sigma[0];
    ec->sigma_az_rad = o->sigma[1] * 1e-3;
    ec->sigma_el_rad = o->sigma[2] * 1e-3;
    ec->weights_from_data = o->weights_from_data;
    ec->estimate_dt = o->estimate_dt;
    ec->edit_k = o->edit_k;
    ec->max_iter = o->max_iter;
    ec->min_max_el_rad = o->min_max_el_deg * SC_DEG_RAD;
    if (o->have_prior)
        for (k = 0; k < 3; k++) {
            double u = k == 0 ? 1.0 : 1e-3;
            ec->prior[k] = o->prior[k] * u;
            ec->prior_sigma[k] = o->prior[3 + k] * u;
        }
    sc_pass_defaults(pcfg);
    if (pc)
        pipeline_pass_config(pc, pcfg);
    else
        pcfg->prep_enable = 0;
    pcfg->npoint_bin_s = o->np_bin_s;
    pcfg->npoint_min_obs = o->np_min_obs;
}
