/* multiscen.c - see multiscen.h */
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "models.h"
#include "multiscen.h"
#include "scenario.h"

#define SIM_NODES 4096
#define SIM_MAX_OBS 400000
#define SIM_MAX_PASS 16
#define FRAME_PAD_S 60.0

const char *const ms_config_names[MS_N_CONFIG] = {"single", "linked", "indep", "sats3",
                                                  "radars2", "radars2ref"};

/* node shifts of the three planes (scenario.h: raan_offset_deg) */
static const double sat_raan_deg[MS_MAX_SATS] = {0.0, -8.0, 10.0};
/* the second radar: 500 km north along the meridian (500 km / 6371 km
 * of arc = 4.4966 deg) */
#define RADAR2_LAT_DEG 44.4966

void
ms_defaults(multiscen *ms, int config)
{
    memset(ms, 0, sizeof(*ms));
    ms->config = config;
    ms->gravity = MODELS_FIELD20;
    ms->sun_moon = 1;
    ms->rate_hz = 10.0;
    ms->mask_deg = 5.0;
    ms->bias[0][0] = 210.0;
    ms->bias[0][1] = 11e-3;
    ms->bias[0][2] = -21e-3;
    ms->bias[1][0] = -50.0;
    ms->bias[1][1] = -4e-3;
    ms->bias[1][2] = 6e-3;
    ms->sigma[0] = 5.0;
    ms->sigma[1] = ms->sigma[2] = 0.14e-3;
}

static int
sat_state(const multiscen *ms, int s, double x0[6])
{
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD, 346.09502 * SC_DEG_RAD,
                             90.0 * SC_DEG_RAD, 287.574175 * SC_DEG_RAD};
    double xg[6];
    int st;
    el.raan_rad += sat_raan_deg[s] * SC_DEG_RAD;
    if ((st = sc_kepler_to_state(models_gm(ms->gravity), &el, xg)) < 0)
        return st;
    scenario_gcrs_to_frame(&ms->fr_sim, xg, x0);
    return SC_OK;
}

/* which passes of (sat, radar) the configuration takes: -1 the highest,
 * otherwise the index in time order */
typedef struct {
    int sat, radar, pass, arc;
} track_spec;

static int
specs(const multiscen *ms, track_spec sp[MS_MAX_TRACKS], double *span)
{
    static const track_spec single[] = {{0, 0, -1, 0}};
    static const track_spec linked[] = {{0, 0, 0, 0}, {0, 0, 1, 0}};
    static const track_spec indep[] = {{0, 0, 0, 0}, {0, 0, 1, 1}};
    static const track_spec sats3[] = {{0, 0, -1, 0}, {1, 0, -1, 1}, {2, 0, -1, 2}};
    static const track_spec radars[] = {{0, 0, -1, 0}, {0, 1, -1, 0}};
    const track_spec *t;
    int n;
    *span = 1500.0;
    switch (ms->config) {
    case MS_SINGLE: t = single; n = 1; break;
    case MS_LINKED: t = linked; n = 2; *span = 7200.0; break;
    case MS_INDEP: t = indep; n = 2; *span = 7200.0; break;
    case MS_SATS3: t = sats3; n = 3; break;
    case MS_RADARS2: case MS_RADARS2REF: t = radars; n = 2; break;
    default: return SC_EINVAL;
    }
    memcpy(sp, t, (size_t)n * sizeof(*t));
    return n;
}

static int
sim_track(multiscen *ms, const track_spec *sp, double span, sc_traj_node *nodes, sc_obs *all,
          int k)
{
    sc_sim_config cfg;
    sc_sim_pass pa[SIM_MAX_PASS];
    int n_out = 0, n_pass = 0, best = 0, i, st;
    sc_sim_defaults(&cfg);
    memcpy(cfg.x0, ms->x0_sim[sp->sat], sizeof(cfg.x0));
    cfg.bias_range_m = ms->bias[sp->radar][0];
    cfg.bias_az_rad = ms->bias[sp->radar][1];
    cfg.bias_el_rad = ms->bias[sp->radar][2];
    cfg.bias_dt_s = ms->bias[sp->radar][3];
    cfg.rate_hz = ms->rate_hz;
    cfg.mask_rad = ms->mask_deg * SC_DEG_RAD;
    cfg.span_s = span;
    st = sc_sim_run(&cfg, &ms->st[sp->radar], &ms->fr_sim, &ms->fm_sim, nodes, SIM_NODES, all,
                    SIM_MAX_OBS, &n_out, pa, SIM_MAX_PASS, &n_pass);
    if (st < 0)
        return st;
    for (i = 1; i < n_pass; i++)
        if (pa[i].max_el_rad > pa[best].max_el_rad)
            best = i;
    if (sp->pass >= 0)
        best = sp->pass;
    if (best >= n_pass)
        return SC_ENODATA;
    ms->track[k].sat = sp->sat;
    ms->track[k].radar = sp->radar;
    ms->track[k].arc = sp->arc;
    ms->track[k].n = pa[best].n;
    ms->track[k].max_el_rad = pa[best].max_el_rad;
    ms->track[k].clean = malloc((size_t)pa[best].n * sizeof(sc_obs));
    ms->track[k].obs = malloc((size_t)pa[best].n * sizeof(sc_obs));
    if (!ms->track[k].clean || !ms->track[k].obs)
        return SC_EFULL;
    memcpy(ms->track[k].clean, all + pa[best].first, (size_t)pa[best].n * sizeof(sc_obs));
    memcpy(ms->track[k].obs, ms->track[k].clean, (size_t)pa[best].n * sizeof(sc_obs));
    return SC_OK;
}

/* the truth at the arc's T0: the simulator's state carried there and
 * turned from its inertial frame into the arc's (scenario.c) */
static int
truth_at(multiscen *ms, int sat, sc_epoch t0, double x_out[6], sc_traj_node *nodes)
{
    sc_prop_config pc;
    sc_traj tr;
    double t = sc_time_diff(t0, ms->fr_sim.t0), x[6], m[3][3], md[3][3];
    int i, k, st;
    sc_prop_defaults(&pc);
    pc.with_stm = 0;
    pc.rel_tol = 1e-13;
    pc.abs_tol_m = 1e-7;
    pc.max_step_s = 30.0;
    sc_traj_init(&tr, nodes, SIM_NODES);
    st = sc_propagate(&pc, sc_force_accel_cb, &ms->fm_sim, ms->x0_sim[sat], 0.0, 0.0, t, &tr);
    if (st >= 0)
        st = sc_traj_eval(&tr, t, x, NULL);
    if (st < 0)
        return st;
    sc_iframe_to_itrs(&ms->fr_sim, t, m, md);
    /* r_I2 = M1(t) r_I1; the velocity in the frozen frame is M1 v_I1 (the
     * Mdot term would give the Earth-fixed velocity) */
    for (i = 0; i < 3; i++) {
        x_out[i] = x_out[3 + i] = 0.0;
        for (k = 0; k < 3; k++) {
            x_out[i] += m[i][k] * x[k];
            x_out[3 + i] += m[i][k] * x[3 + k];
        }
    }
    return SC_OK;
}

static int
setup_arc(multiscen *ms, int a, sc_traj_node *nodes)
{
    sc_epoch lo = {0, 0.0}, hi = {0, 0.0}, t0 = {0, 0.0};
    double b, e;
    int k, first = 1, sat = 0, st;
    for (k = 0; k < ms->n_tracks; k++) {
        const sc_obs *o = ms->track[k].clean;
        if (ms->track[k].arc != a)
            continue;
        if (first) {
            /* T0 at the middle of the arc's first track */
            t0 = sc_time_add(o[0].t, 0.5 * sc_time_diff(o[ms->track[k].n - 1].t, o[0].t));
            lo = o[0].t;
            hi = o[ms->track[k].n - 1].t;
            sat = ms->track[k].sat;
            first = 0;
        }
        if (sc_time_diff(o[0].t, lo) < 0)
            lo = o[0].t;
        if (sc_time_diff(o[ms->track[k].n - 1].t, hi) > 0)
            hi = o[ms->track[k].n - 1].t;
    }
    if (first)
        return SC_ENODATA;
    b = sc_time_diff(lo, t0) - FRAME_PAD_S;
    e = sc_time_diff(hi, t0) + FRAME_PAD_S;
    st = sc_iframe_init(&ms->fr_est[a], NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, b, e);
    if (st >= 0)
        st = models_force_setup(ms->gravity, ms->sun_moon, &ms->fr_est[a], &ms->field_est[a],
                                &ms->fm_est[a], b, e);
    if (st >= 0)
        st = truth_at(ms, sat, t0, ms->x0_true[a], nodes);
    return st < 0 ? st : SC_OK;
}

static void
setup_problem(multiscen *ms)
{
    sc_ma_problem *pb = &ms->pb;
    int k, q;
    sc_ma_defaults(pb);
    if (ms->gravity == MODELS_TWO_BODY) {
        pb->prop.method = SC_PROP_TWO_BODY;
        pb->prop.gm_m3_s2 = models_gm(ms->gravity);
    }
    for (k = 0; k < ms->n_arcs; k++)
        sc_ma_add_arc(pb, &ms->fr_est[k], &ms->fm_est[k]);
    for (q = 0; q < ms->n_radars; q++) {
        sc_ma_radar *r = &pb->radar[sc_ma_add_radar(pb, &ms->st[q])];
        memcpy(r->sigma, ms->sigma, sizeof(r->sigma));
        r->estimate_dt = q == 0 && ms->estimate_dt; /* radar 1 keeps the time */
        if (q == 1 && ms->config == MS_RADARS2REF) {
            r->fixed = 1;
            memcpy(r->bias, ms->bias[q], sizeof(r->bias));
        }
    }
    for (k = 0; k < ms->n_tracks; k++)
        sc_ma_add_track(pb, ms->track[k].arc, ms->track[k].radar, ms->track[k].obs,
                        ms->track[k].n);
}

static int
build(multiscen *ms, sc_traj_node *nodes, sc_obs *all)
{
    track_spec sp[MS_MAX_TRACKS];
    double span;
    sc_epoch t0;
    int n, k, st;
    if ((n = specs(ms, sp, &span)) < 0)
        return n;
    sc_station_init(&ms->st[0], 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    sc_station_init(&ms->st[1], RADAR2_LAT_DEG * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0, 0.0, 0.0);
    sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0);
    st = sc_iframe_init(&ms->fr_sim, NULL, t0, 0.0, 0.0, 0.0, SC_IFRAME_ERFA, -10.0,
                        span + 10.0);
    if (st >= 0)
        st = models_force_setup(ms->gravity, ms->sun_moon, &ms->fr_sim, &ms->field_sim,
                                &ms->fm_sim, -10.0, span + 10.0);
    for (k = 0; k < n && st >= 0; k++) {
        if (sp[k].sat + 1 > ms->n_sats)
            ms->n_sats = sp[k].sat + 1;
        if (sp[k].radar + 1 > ms->n_radars)
            ms->n_radars = sp[k].radar + 1;
        if (sp[k].arc + 1 > ms->n_arcs)
            ms->n_arcs = sp[k].arc + 1;
    }
    for (k = 0; k < ms->n_sats && st >= 0; k++)
        st = sat_state(ms, k, ms->x0_sim[k]);
    for (k = 0; k < n && st >= 0; k++) {
        st = sim_track(ms, &sp[k], span, nodes, all, k);
        ms->n_tracks = k + 1;
    }
    for (k = 0; k < ms->n_arcs && st >= 0; k++)
        st = setup_arc(ms, k, nodes);
    if (st < 0)
        return st;
    setup_problem(ms);
    return SC_OK;
}

int
ms_build(multiscen *ms)
{
    sc_traj_node *nodes = malloc(SIM_NODES * sizeof(*nodes));
    sc_obs *all = malloc(SIM_MAX_OBS * sizeof(*all));
    int st = nodes && all ? build(ms, nodes, all) : SC_EFULL;
    free(nodes);
    free(all);
    return st;
}

void
ms_noise(multiscen *ms, unsigned long seed)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    int k, j;
    if (!rng)
        return;
    gsl_rng_set(rng, seed);
    for (k = 0; k < ms->n_tracks; k++)
        for (j = 0; j < ms->track[k].n; j++) {
            sc_obs *o = &ms->track[k].obs[j];
            *o = ms->track[k].clean[j];
            o->range_m += gsl_ran_gaussian(rng, ms->sigma[0]);
            o->az_rad = sc_wrap_2pi(o->az_rad + gsl_ran_gaussian(rng, ms->sigma[1]));
            o->el_rad += gsl_ran_gaussian(rng, ms->sigma[2]);
        }
    gsl_rng_free(rng);
}

void
ms_free(multiscen *ms)
{
    int k;
    for (k = 0; k < ms->n_tracks; k++) {
        free(ms->track[k].clean);
        free(ms->track[k].obs);
        ms->track[k].clean = ms->track[k].obs = NULL;
    }
    ms->n_tracks = 0;
}
