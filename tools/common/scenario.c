/* scenario.c - see scenario.h */
#include <stdlib.h>
#include <string.h>

#include "models.h"
#include "scenario.h"

#define SIM_SPAN_S 1000.0
#define SIM_NODES 4096
#define SIM_MAX_OBS 200000

void
scenario_defaults(scenario *s)
{
    memset(s, 0, sizeof(*s));
    s->gravity = MODELS_ZONAL6;
    s->rate_hz = 10.0;
    s->mask_deg = 5.0;
    s->seed = 1;
}

/* the GCRS elements turned into the instant inertial frame at T0 */
static int
initial_state(const scenario *s, double x0[6])
{
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD,
                             346.09502 * SC_DEG_RAD, 90.0 * SC_DEG_RAD,
                             287.574175 * SC_DEG_RAD};
    double xg[6];
    int st;
    el.raan_rad += s->raan_offset_deg * SC_DEG_RAD;
    st = sc_kepler_to_state(models_gm(s->gravity), &el, xg);
    if (st < 0)
        return st;
    scenario_gcrs_to_frame(&s->fr_sim, xg, x0);
    return SC_OK;
}

static int
simulate(scenario *s, sc_sim_config *cfg, sc_traj_node *nodes)
{
    sc_sim_pass passes[16];
    int n_out = 0, n_pass = 0, i, best = 0, st;
    sc_obs *all = malloc(SIM_MAX_OBS * sizeof(*all));
    if (!all)
        return SC_EFULL;
    st = sc_sim_run(cfg, &s->st, &s->fr_sim, &s->fm_sim, nodes, SIM_NODES, all,
                    SIM_MAX_OBS, &n_out, passes, 16, &n_pass);
    if (st >= 0 && n_pass < 1)
        st = SC_ENODATA;
    if (st >= 0) {
        for (i = 1; i < n_pass; i++)
            if (passes[i].max_el_rad > passes[best].max_el_rad)
                best = i;
        s->n = passes[best].n;
        s->max_el_rad = passes[best].max_el_rad;
        s->obs = malloc((size_t)s->n * sizeof(*s->obs));
        if (s->obs)
            memcpy(s->obs, all + passes[best].first, (size_t)s->n * sizeof(*s->obs));
        else
            st = SC_EFULL;
    }
    free(all);
    return st;
}

/* estimator frame at mid-pass and the true state there */
static int
estimator_frame(scenario *s, const sc_sim_config *cfg, sc_traj_node *nodes)
{
    sc_traj tr;
    sc_prop_config pc;
    double tm_sim, span, m[3][3], x[6];
    sc_epoch tm;
    int st, i, k;
    tm = sc_time_add(s->obs[0].t, 0.5 * sc_time_diff(s->obs[s->n - 1].t, s->obs[0].t));
    span = sc_time_diff(s->obs[s->n - 1].t, tm) + 60.0;
    st = sc_iframe_init(&s->fr_est, NULL, tm, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -span, span);
    if (st < 0)
        return st;
    st = models_force_setup(s->gravity, s->sun_moon, &s->fr_est, &s->field_est, &s->fm_est,
                            -span, span);
    if (st < 0)
        return st;
    /* truth: propagate the simulator's state to mid-pass, then turn it from
     * the simulator's inertial frame into the estimator's (both are ITRS
     * frozen at their T0: r_I2 = M1(t) r_I1 at t = T0_2 - T0_1) */
    tm_sim = sc_time_diff(tm, s->fr_sim.t0);
    sc_prop_defaults(&pc);
    pc.with_stm = 0;
    pc.method = s->gravity == 0 ? SC_PROP_TWO_BODY : SC_PROP_RKF78;
    pc.gm_m3_s2 = models_gm(s->gravity);
    sc_traj_init(&tr, nodes, SIM_NODES);
    st = sc_propagate(&pc, sc_force_accel_cb, &s->fm_sim, cfg->x0, 0.0, 0.0, tm_sim, &tr);
    if (st >= 0)
        st = sc_traj_eval(&tr, tm_sim, x, NULL);
    if (st < 0)
        return st;
    {
        double md[3][3];
        sc_iframe_to_itrs(&s->fr_sim, tm_sim, m, md);
        for (i = 0; i < 3; i++) {
            s->x0_true_est[i] = s->x0_true_est[3 + i] = 0.0;
            for (k = 0; k < 3; k++) {
                s->x0_true_est[i] += m[i][k] * x[k];
                s->x0_true_est[3 + i] += m[i][k] * x[3 + k] + md[i][k] * x[k];
            }
        }
        /* the estimator's frame at its T0 is ITRS at T0 frozen: the velocity
         * in it is the inertial one, i.e. the ITRS velocity plus omega x r;
         * the Mdot term above gave the Earth-fixed velocity, undo it */
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++)
                s->x0_true_est[3 + i] -= md[i][k] * x[k];
    }
    return SC_OK;
}

int
scenario_run(scenario *s)
{
    sc_sim_config cfg;
    sc_traj_node *nodes = malloc(SIM_NODES * sizeof(*nodes));
    sc_epoch t0;
    int st;
    if (!nodes)
        return SC_EFULL;
    sc_station_init(&s->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0);
    st = sc_iframe_init(&s->fr_sim, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, 0.0, SIM_SPAN_S);
    if (st >= 0)
        st = models_force_setup(s->gravity, s->sun_moon, &s->fr_sim, &s->field_sim,
                                &s->fm_sim, 0.0, SIM_SPAN_S);
    sc_sim_defaults(&cfg);
    if (st >= 0)
        st = initial_state(s, cfg.x0);
    cfg.bias_range_m = s->bias[0];
    cfg.bias_az_rad = s->bias[1];
    cfg.bias_el_rad = s->bias[2];
    cfg.bias_dt_s = s->bias[3];
    cfg.sigma_range_m = s->sigma[0];
    cfg.sigma_az_rad = s->sigma[1];
    cfg.sigma_el_rad = s->sigma[2];
    cfg.seed = s->seed;
    cfg.rate_hz = s->rate_hz;
    cfg.mask_rad = s->mask_deg * SC_DEG_RAD;
    cfg.span_s = SIM_SPAN_S;
    if (st >= 0)
        st = simulate(s, &cfg, nodes);
    if (st >= 0)
        st = estimator_frame(s, &cfg, nodes);
    free(nodes);
    return st < 0 ? st : SC_OK;
}

void
scenario_est_config(const scenario *s, sc_est_config *ec)
{
    sc_est_defaults(ec);
    ec->force = &s->fm_est;
    if (s->gravity == MODELS_TWO_BODY) {
        ec->prop.method = SC_PROP_TWO_BODY;
        ec->prop.gm_m3_s2 = models_gm(s->gravity);
    }
}

void
scenario_free(scenario *s)
{
    free(s->obs);
    s->obs = NULL;
}

void
scenario_gcrs_to_frame(const sc_iframe *fr, const double xg[6], double x[6])
{
    double c0[3][3];
    int i, k;
    sc_iframe_gcrs_matrix(fr, c0);
    for (i = 0; i < 3; i++) {
        x[i] = x[3 + i] = 0.0;
        for (k = 0; k < 3; k++) {
            x[i] += c0[i][k] * xg[k];
            x[3 + i] += c0[i][k] * xg[3 + k];
        }
    }
}
