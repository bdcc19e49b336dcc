/* campscen.c - see campscen.h */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "campscen.h"
#include "models.h"
#include "scenario.h"

#define SIM_NODES 4096
#define SIM_MAX_OBS 2000000
#define SIM_MAX_PASS 120

/* the three satellites: a (m), e, i, node offset, argument of perigee,
 * mean anomaly at the epoch */
static const sc_kepler_elements sats[CS_MAX_SATS] = {
    {7178137.0, 0.001, 98.0 * SC_DEG_RAD, 346.09502 * SC_DEG_RAD, 90.0 * SC_DEG_RAD,
     287.574175 * SC_DEG_RAD},
    {7028137.0, 0.0015, 53.0 * SC_DEG_RAD, 46.09502 * SC_DEG_RAD, 30.0 * SC_DEG_RAD,
     100.0 * SC_DEG_RAD},
    {7378137.0, 0.002, 74.0 * SC_DEG_RAD, 106.09502 * SC_DEG_RAD, 200.0 * SC_DEG_RAD,
     20.0 * SC_DEG_RAD}};

void
cs_defaults(campscen *cs)
{
    int k;
    memset(cs, 0, sizeof(*cs));
    cs->days = 7.0;
    cs->rate_hz = 5.0;
    cs->mask_deg = 10.0;
    cs->min_pass_s = 240.0;
    cs->n_sats = 3;
    cs->truth_gravity = MODELS_FIELD40;
    cs->est_gravity = MODELS_FIELD20;
    cs->truth_drag = SC_DRAG_HP;
    cs->truth_srp = 1;
    cs->b_m2_kg[0] = 0.02;
    cs->b_m2_kg[1] = 0.03;
    cs->b_m2_kg[2] = 0.01;
    for (k = 0; k < CS_MAX_SATS; k++)
        cs->cr_am_m2_kg[k] = 0.02;
    cs->terms[SC_CT_R0] = 12.0;
    cs->terms[SC_CT_IA] = 0.18e-3;
    cs->terms[SC_CT_IE] = -0.12e-3;
    cs->terms[SC_CT_CA] = 0.10e-3;
    cs->terms[SC_CT_NPAE] = -0.08e-3;
    cs->terms[SC_CT_TN] = 0.06e-3;
    cs->terms[SC_CT_TE] = -0.05e-3;
    cs->terms[SC_CT_TF] = 0.15e-3;
    cs->terms[SC_CT_RS] = 8e-6;
    cs->sigma[0] = 5.0;
    cs->sigma[1] = cs->sigma[2] = 0.14e-3;
    cs->np_bin_s = 1.0;
}

static int
sat_state(const campscen *cs, int s, double x0[6])
{
    double xg[6];
    int st;
    if ((st = sc_kepler_to_state(models_gm(cs->truth_gravity), &sats[s], xg)) < 0)
        return st;
    scenario_gcrs_to_frame(&cs->fr_sim, xg, x0);
    return SC_OK;
}

static void
sim_pointing(const campscen *cs, sc_sim_config *cfg)
{
    const double *t = cs->terms;
    double rs = t[SC_CT_RS];
    /* the simulator's range is (1 + scale)(R + bias) + offset: the bias
     * that gives R0 = (1 + RS) bias */
    cfg->bias_range_m = t[SC_CT_R0] / (1.0 + rs);
    cfg->bias_az_rad = t[SC_CT_IA];
    cfg->bias_el_rad = t[SC_CT_IE];
    cfg->bias_dt_s = t[SC_CT_DT];
    cfg->pointing.collimation_rad = t[SC_CT_CA];
    cfg->pointing.nonorth_rad = t[SC_CT_NPAE];
    cfg->pointing.droop_rad = t[SC_CT_TF];
    cfg->pointing.tilt_rad = hypot(t[SC_CT_TN], t[SC_CT_TE]);
    cfg->pointing.tilt_az_rad = atan2(t[SC_CT_TE], t[SC_CT_TN]);
    cfg->pointing.range_scale = rs;
}

static int
sim_sat(campscen *cs, int s, sc_traj_node *nodes, sc_obs *all, sc_sim_pass *pa)
{
    sc_sim_config cfg;
    sc_force_model fm = cs->fm_sim;
    int n_out = 0, n_pass = 0, i, st;
    sc_sim_defaults(&cfg);
    if ((st = sat_state(cs, s, cfg.x0)) < 0)
        return st;
    sim_pointing(cs, &cfg);
    cfg.rate_hz = cs->rate_hz;
    cfg.mask_rad = cs->mask_deg * SC_DEG_RAD;
    cfg.span_s = cs->days * 86400.0;
    cfg.min_pass_s = cs->min_pass_s;
    if (cs->truth_drag) {
        fm.drag = cs->truth_drag;
        fm.drag_b_m2_kg = cs->b_m2_kg[s];
    }
    if (cs->truth_srp) {
        fm.srp = 1;
        fm.srp_cr_am_m2_kg = cs->cr_am_m2_kg[s];
    }
    st = sc_sim_run(&cfg, &cs->st, &cs->fr_sim, &fm, nodes, SIM_NODES, all, SIM_MAX_OBS,
                    &n_out, pa, SIM_MAX_PASS, &n_pass);
    if (st < 0)
        return st;
    for (i = 0; i < n_pass; i++) {
        cs_pass *p;
        if (pa[i].flags & (SC_SIM_PASS_OPEN_START | SC_SIM_PASS_OPEN_END))
            continue;
        if (cs->n_pass >= CS_MAX_PASS)
            return SC_EFULL;
        p = &cs->pass[cs->n_pass++];
        p->sat = s;
        p->n_raw = pa[i].n;
        p->max_el_rad = pa[i].max_el_rad;
        p->clean = malloc((size_t)p->n_raw * sizeof(sc_obs));
        p->raw = malloc((size_t)p->n_raw * sizeof(sc_obs));
        p->np = malloc((size_t)p->n_raw * sizeof(sc_obs));
        p->np_sigma = malloc((size_t)p->n_raw * sizeof(p->np_sigma[0]));
        p->np_info = malloc((size_t)p->n_raw * sizeof(sc_npoint_info));
        p->np_work = malloc((size_t)p->n_raw * sizeof(sc_npoint_bin));
        if (!p->clean || !p->raw || !p->np || !p->np_sigma || !p->np_info || !p->np_work)
            return SC_EFULL;
        memcpy(p->clean, all + pa[i].first, (size_t)p->n_raw * sizeof(sc_obs));
    }
    return SC_OK;
}

int
cs_build(campscen *cs)
{
    sc_traj_node *nodes = malloc(SIM_NODES * sizeof(sc_traj_node));
    sc_obs *all = malloc(SIM_MAX_OBS * sizeof(sc_obs));
    sc_sim_pass *pa = malloc(SIM_MAX_PASS * sizeof(sc_sim_pass));
    double span = cs->days * 86400.0;
    sc_epoch t0;
    clock_t c0 = clock();
    int s, st;
    if (!nodes || !all || !pa) {
        free(nodes), free(all), free(pa);
        return SC_EFULL;
    }
    sc_station_init(&cs->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0);
    st = sc_iframe_init(&cs->fr_sim, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -10.0,
                        span + 10.0);
    if (st >= 0)
        st = models_force_setup(cs->truth_gravity, 1, &cs->fr_sim, &cs->field_sim, &cs->fm_sim,
                                -10.0, span + 10.0);
    /* the estimator's template: its frame and span are set per cluster */
    if (st >= 0)
        st = models_force_setup(cs->est_gravity, 1, &cs->fr_sim, &cs->field_est, &cs->fm_est,
                                -10.0, 10.0);
    if (st >= 0) {
        cs->fm_est.drag = 1;
        cs->fm_est.drag_b_m2_kg = 0.02;
    }
    for (s = 0; s < cs->n_sats && st >= 0; s++)
        st = sim_sat(cs, s, nodes, all, pa);
    cs->sim_seconds = (double)(clock() - c0) / CLOCKS_PER_SEC;
    free(nodes), free(all), free(pa);
    return st < 0 ? st : SC_OK;
}

int
cs_noise(campscen *cs, unsigned long seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    sc_npoint_config nc;
    int k, j, st = SC_OK;
    if (!r)
        return SC_EFULL;
    gsl_rng_set(r, seed);
    sc_npoint_defaults(&nc);
    nc.bin_s = cs->np_bin_s;
    nc.phase_s = 0.5 / cs->rate_hz;
    memcpy(nc.sigma, cs->sigma, sizeof(nc.sigma));
    for (k = 0; k < cs->n_pass && st >= 0; k++) {
        cs_pass *p = &cs->pass[k];
        sc_npoint_stats ns;
        for (j = 0; j < p->n_raw; j++) {
            sc_obs *o = &p->raw[j];
            *o = p->clean[j];
            o->range_m += cs->sigma[0] * gsl_ran_gaussian(r, 1.0);
            o->az_rad = sc_wrap_2pi(o->az_rad + cs->sigma[1] * gsl_ran_gaussian(r, 1.0));
            o->el_rad += cs->sigma[2] * gsl_ran_gaussian(r, 1.0);
        }
        if (cs->np_bin_s > 0.0) {
            st = sc_npoint_make(&nc, p->raw, p->n_raw, p->np, p->np_info, p->np_work,
                                p->n_raw, &p->n_np, &ns);
            for (j = 0; j < p->n_np && st >= 0; j++) {
                int i;
                for (i = 0; i < 3; i++)
                    p->np_sigma[j][i] = p->np_info[j].sigma[i] > 0.0 ? p->np_info[j].sigma[i]
                                                                    : cs->sigma[i];
            }
        } else {
            memcpy(p->np, p->raw, (size_t)p->n_raw * sizeof(sc_obs));
            p->n_np = p->n_raw;
            for (j = 0; j < p->n_np; j++)
                memcpy(p->np_sigma[j], cs->sigma, sizeof(cs->sigma));
        }
        if (st >= 0 && p->n_np < 1)
            st = SC_ENODATA;   /* bins shorter than min_points samples */
        memset(&cs->cp[k], 0, sizeof(cs->cp[k]));
        cs->cp[k].target = p->sat;
        cs->cp[k].radar = 0;
        cs->cp[k].obs = p->np;
        cs->cp[k].n = p->n_np;
        cs->cp[k].sigma = (const double (*)[3])p->np_sigma;
    }
    gsl_rng_free(r);
    return st < 0 ? st : SC_OK;
}

void
cs_camp_setup(const campscen *cs, sc_camp_config *c, sc_camp_radar *r)
{
    sc_camp_defaults(c);
    c->force = &cs->fm_est;
    sc_camp_radar_defaults(r, &cs->st);
    memcpy(r->sigma, cs->sigma, sizeof(r->sigma));
}

void
cs_free(campscen *cs)
{
    int k;
    for (k = 0; k < cs->n_pass; k++) {
        cs_pass *p = &cs->pass[k];
        free(p->clean), free(p->raw), free(p->np), free(p->np_sigma), free(p->np_info),
            free(p->np_work);
    }
    cs->n_pass = 0;
}
