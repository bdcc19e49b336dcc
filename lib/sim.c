/*
 * sim.c - the pass simulator: propagate the orbit in chunks through a
 * bounded node buffer, find the passes above the mask, sample them at the
 * rate with the observation model, apply biases and Gaussian noise.
 * See selfcal/sim.h.
 */
#include <math.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "selfcal/constants.h"
#include "selfcal/sim.h"
#include "selfcal/status.h"

/* the elevation is scanned on blocks of this length (s) */
#define SIM_BLOCK_S 10.0
/* first chunk length (s); halved while the node buffer is too small */
#define SIM_CHUNK_S 3600.0
/* rise / set bisection stops below this interval (s) */
#define SIM_BISECT_S 1e-6
/* light time and safety margin around each chunk (s) */
#define SIM_PAD_S 1.0

void
sc_sim_defaults(sc_sim_config *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->seed = 1;
    sc->rate_hz = 10.0;
    sc->mask_rad = 5.0 * SC_DEG_RAD;
    sc->span_s = SC_DAY_S;
    sc->min_pass_s = 0.0;
    sc_obs_defaults(&sc->obs);
    sc_refr_atmos_standard(&sc->atmos);
    sc->iono_freq_hz = 5.6e9;
    sc->iono_shell_m = 350e3;
}

double
sc_sim_margin_s(const sc_sim_config *sc)
{
    return SIM_PAD_S + 1.0 / sc->rate_hz + fabs(sc->bias_dt_s + sc->latency_s);
}

/* the coarse elevation and its rate at one sample index */
typedef struct {
    long k;
    double el, el_rate;
    int rate_ok;
} coarse_pt;

/*
 * The generator without gsl_rng_alloc: a gsl_rng whose state is this
 * struct's own storage, set by the type's own seeding, so the stream is
 * gsl_rng_alloc + gsl_rng_set's bit for bit while nothing allocates and
 * nothing can reach GSL's error handler (gsl_rng_alloc calls it when out of
 * memory).  mt19937 keeps 624 unsigned longs and an int index (an array of
 * unsigned long is aligned for it); the size is checked at run time
 * against the type's own.
 */
typedef struct {
    gsl_rng r;
    unsigned long state[640];
} sim_rng;

static int
sim_rng_init(sim_rng *g, unsigned long seed)
{
    const gsl_rng_type *t = gsl_rng_mt19937;
    if (!t || t->size > sizeof(g->state))
        return SC_EGSL;
    g->r.type = t;
    g->r.state = g->state;
    gsl_rng_set(&g->r, seed);
    return SC_OK;
}

typedef struct {
    const sc_sim_config *sc;
    const sc_station *st;
    const sc_iframe *fr;
    const sc_force_model *fm;
    sc_traj tr;
    sc_traj_node *work;
    int work_cap;
    double t_carry, x_carry[6];   /* the next chunk starts from this state */
    gsl_rng *rng;                 /* &gen.r */
    sim_rng gen;
    sc_refr_model refr;           /* prepared when sc->refraction */
    sc_obs *out;
    int out_cap, n_out;
    sc_sim_pass *passes;
    int pass_cap, n_pass;
    int open;                     /* a pass is being collected in cur */
    sc_sim_pass cur;
    double t_last;                /* true time of the last sample above */
    long k_max;                   /* last sample index */
    coarse_pt cache;              /* last coarse evaluation */
} sim_ctx;

static double
true_time(const sim_ctx *c, long k)
{
    return (double)k / c->sc->rate_hz - c->sc->bias_dt_s - c->sc->latency_s;
}

static int
finite_all(const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* the forward effects' settings (sim.h note 6) */
static int
check_effects(const sc_sim_config *sc)
{
    const sc_prep_pointing *pm = &sc->pointing;
    double v[15] = {sc->latency_s, sc->iono_tec_tecu, sc->iono_freq_hz, sc->iono_shell_m,
                    pm->az_zero_rad, pm->el_zero_rad, pm->collimation_rad, pm->nonorth_rad,
                    pm->droop_rad, pm->tilt_rad, pm->tilt_az_rad, pm->range_scale,
                    pm->range_offset_m, sc->lowel_range_m, sc->lowel_el_rad};
    sc_refr_model m;
    if (!finite_all(v, 15) || !isfinite(sc->lowel_top_rad) || sc->lowel_top_rad < 0.0)
        return SC_EINVAL;
    if (fabs(sc->latency_s) > 10.0 || pm->range_scale <= -1.0 || sc->iono_tec_tecu < 0.0)
        return SC_EINVAL;
    if (sc->iono_tec_tecu > 0.0 && !(sc->iono_freq_hz > 0.0 && sc->iono_shell_m > 0.0))
        return SC_EINVAL;
    if (sc->refraction && (sc->mask_rad < SC_REFR_MIN_EL_RAD
                           || sc_refr_model_init(&sc->atmos, &m) < 0))
        return SC_EINVAL;
    return SC_OK;
}

static int
check_config(const sc_sim_config *sc)
{
    double v[11] = {sc->bias_range_m, sc->bias_az_rad, sc->bias_el_rad, sc->bias_dt_s,
                    sc->sigma_range_m, sc->sigma_az_rad, sc->sigma_el_rad,
                    sc->rate_hz, sc->mask_rad, sc->span_s, sc->min_pass_s};
    if (!finite_all(sc->x0, 6) || !finite_all(v, 11))
        return SC_EINVAL;
    if (!(sc->rate_hz > 0.0) || !(sc->span_s > 0.0) || sc->min_pass_s < 0.0)
        return SC_EINVAL;
    if (sc->sigma_range_m < 0.0 || sc->sigma_az_rad < 0.0 || sc->sigma_el_rad < 0.0)
        return SC_EINVAL;
    if (fabs(sc->mask_rad) > 0.5 * SC_PI)
        return SC_EINVAL;
    /* sample indices are stored in int */
    if (sc->span_s * sc->rate_hz > 2.0e9)
        return SC_EINVAL;
    return check_effects(sc);
}

/* propagate the chunk covering true times [t_lo, t_hi] from the carry */
static int
propagate_chunk(sim_ctx *c, double t_lo, double t_hi)
{
    sc_prop_config pc;
    double t0 = c->t_carry;
    int st;
    sc_prop_defaults(&pc);
    pc.method = SC_PROP_RKF78;
    pc.rel_tol = 1e-13;
    pc.abs_tol_m = 1e-7;
    pc.max_step_s = 30.0;
    pc.with_stm = 0;
    if ((st = sc_traj_init(&c->tr, c->work, c->work_cap)) < 0)
        return st;
    return sc_propagate(&pc, sc_force_accel_cb, (void *)c->fm, c->x_carry, t0,
                        t_lo < t0 ? t_lo : t0, t_hi > t0 ? t_hi : t0, &c->tr);
}

static int
predict(const sim_ctx *c, double t, int want, sc_obs_pred *p)
{
    return sc_obs_predict(&c->sc->obs, c->st, c->fr, &c->tr, t, want, p);
}

/* true elevation and its rate at sample k, cached for the next block */
static int
coarse_eval(sim_ctx *c, long k, coarse_pt *q)
{
    sc_obs_pred p;
    int st;
    if (c->cache.k == k) {
        *q = c->cache;
        return SC_OK;
    }
    q->k = k;
    st = predict(c, true_time(c, k), SC_OBS_WANT_RATES, &p);
    q->rate_ok = st >= 0;
    if (st == SC_EINVAL) /* at the zenith the rates do not exist */
        st = predict(c, true_time(c, k), SC_OBS_WANT_VALUES, &p);
    if (st < 0)
        return st;
    q->el = p.el_rad;
    q->el_rate = q->rate_ok ? p.rate[2] : 0.0;
    c->cache = *q;
    return SC_OK;
}

/*
 * The time where the true elevation crosses the mask between t_below
 * (elevation below the mask) and t_above (at or above it), either order.
 */
static int
bisect_mask(const sim_ctx *c, double t_below, double t_above, double *t_cross)
{
    sc_obs_pred p;
    while (fabs(t_above - t_below) > SIM_BISECT_S) {
        double tm = 0.5 * (t_below + t_above);
        int st;
        if ((st = predict(c, tm, SC_OBS_WANT_VALUES, &p)) < 0)
            return st;
        if (p.el_rad >= c->sc->mask_rad)
            t_above = tm;
        else
            t_below = tm;
    }
    *t_cross = 0.5 * (t_below + t_above);
    return SC_OK;
}

static int
open_pass(sim_ctx *c, long k, double t)
{
    int st;
    if (c->n_pass >= c->pass_cap)
        return SC_EFULL;
    memset(&c->cur, 0, sizeof c->cur);
    c->cur.first = c->n_out;
    c->cur.max_el_rad = -SC_PI;
    if (k == 0) {
        c->cur.flags |= SC_SIM_PASS_OPEN_START;
        c->cur.t_rise_s = t;
    } else if ((st = bisect_mask(c, true_time(c, k - 1), t, &c->cur.t_rise_s)) < 0) {
        return st;
    }
    c->open = 1;
    return SC_OK;
}

/* close the open pass; t_below is the first true time below the mask, or
 * NaN when the pass is cut by the end of the span or of the buffer */
static int
close_pass(sim_ctx *c, double t_below)
{
    int st;
    c->open = 0;
    if (isnan(t_below)) {
        c->cur.flags |= SC_SIM_PASS_OPEN_END;
        c->cur.t_set_s = c->t_last;
    } else if ((st = bisect_mask(c, t_below, c->t_last, &c->cur.t_set_s)) < 0) {
        return st;
    }
    c->cur.n = c->n_out - c->cur.first;
    if (c->cur.t_set_s - c->cur.t_rise_s < c->sc->min_pass_s) {
        c->n_out = c->cur.first;
        return SC_OK;
    }
    c->passes[c->n_pass++] = c->cur;
    return SC_OK;
}

/* encoder angles with the pointing terms evaluated at themselves:
 * A_m = A + bias + dA(A_m, E_m), likewise E_m; the terms change by less
 * than 1e-2 of a change of the angles, so the fixed point converges
 * tenfold or faster per round */
static void
pointing_forward(const sc_sim_config *sc, double *az, double *el)
{
    double a0 = *az + sc->bias_az_rad, e0 = *el + sc->bias_el_rad, a = a0, e = e0;
    int it;
    for (it = 0; it < 20; it++) {
        double da, de, an, en;
        sc_prep_pointing_terms(&sc->pointing, a, e, &da, &de);
        an = a0 + da;
        en = e0 + de;
        if (fabs(an - a) < 1e-15 && fabs(en - e) < 1e-15)
            break;
        a = an;
        e = en;
    }
    *az = a;
    *el = e;
}

/* the forward effects (sim.h note 6) on the geometric R, A, E, biases
 * included; without effects exactly value + bias */
static int
forward(const sim_ctx *c, const sc_obs_pred *p, double *r, double *a, double *e)
{
    const sc_sim_config *sc = c->sc;
    double e_true = p->el_rad, f;
    int st;
    *r = p->range_m;
    *a = p->az_rad;
    *e = p->el_rad;
    if (sc->refraction && (st = sc_refr_forward(&c->refr, *e, *r, e, r)) < 0)
        return st;
    if (sc->iono_tec_tecu > 0.0) {
        double d;
        if ((st = sc_refr_iono_delay(sc->iono_tec_tecu, sc->iono_freq_hz, *e, sc->iono_shell_m,
                                     sc->atmos.earth_radius_m, &d)) < 0)
            return st;
        *r += d;
    }
    pointing_forward(sc, a, e);
    /* the scale error of the range clock scales the whole measured delay,
     * the zero value included, so step 4's (R - offset) / (1 + scale)
     * returns R + bias exactly */
    *r = (1.0 + sc->pointing.range_scale) * (*r + sc->bias_range_m) + sc->pointing.range_offset_m;
    if (sc->lowel_top_rad > 0.0 && e_true < sc->lowel_top_rad) {
        f = 1.0 - e_true / sc->lowel_top_rad;
        *r += sc->lowel_range_m * f * f;
        *e += sc->lowel_el_rad * f * f;
    }
    return SC_OK;
}

/* measured = true + effects + bias + noise; the three draws in the order
 * R, A, E */
static int
emit(sim_ctx *c, long k, const sc_obs_pred *p)
{
    const sc_sim_config *sc = c->sc;
    sc_obs *o = &c->out[c->n_out];
    double nr = gsl_ran_gaussian(c->rng, 1.0);
    double na = gsl_ran_gaussian(c->rng, 1.0);
    double ne = gsl_ran_gaussian(c->rng, 1.0);
    double r, a, e;
    int st;
    if ((st = forward(c, p, &r, &a, &e)) < 0)
        return st;
    c->n_out++;
    o->t = sc_time_add(c->fr->t0, (double)k / sc->rate_hz);
    o->range_m = r + sc->sigma_range_m * nr;
    o->az_rad = sc_wrap_2pi(a + sc->sigma_az_rad * na);
    o->el_rad = e + sc->sigma_el_rad * ne;
    o->flags = 0;
    return SC_OK;
}

/* one sample at the full model: extend, open or close a pass */
static int
sample(sim_ctx *c, long k)
{
    double t = true_time(c, k);
    sc_obs_pred p;
    int st;
    if ((st = predict(c, t, SC_OBS_WANT_VALUES, &p)) < 0)
        return st;
    if (p.el_rad < c->sc->mask_rad)
        return c->open ? close_pass(c, t) : SC_OK;
    if (!c->open && (st = open_pass(c, k, t)) < 0)
        return st;
    if (c->n_out >= c->out_cap) {
        close_pass(c, NAN);
        return SC_EFULL;
    }
    if ((st = emit(c, k, &p)) < 0)
        return st;
    if (p.el_rad > c->cur.max_el_rad) {
        c->cur.max_el_rad = p.el_rad;
        c->cur.t_max_el_s = t;
    }
    c->t_last = t;
    return SC_OK;
}

/*
 * One block of samples [ka, kb] (kb the first sample of the next block, or
 * the last sample of the span).  It is sampled at the full rate only if an
 * end is at or above the mask, or the elevation rises at ka and falls at
 * kb (a maximum inside); otherwise a pass still open ends before ka.
 */
static int
run_block(sim_ctx *c, long ka, long kb, long k_end)
{
    coarse_pt a, b;
    long k;
    int st, hot;
    if ((st = coarse_eval(c, ka, &a)) < 0 || (st = coarse_eval(c, kb, &b)) < 0)
        return st;
    hot = a.el >= c->sc->mask_rad || b.el >= c->sc->mask_rad || !a.rate_ok
          || !b.rate_ok || (a.el_rate > 0.0 && b.el_rate < 0.0);
    if (!hot)
        return c->open ? close_pass(c, true_time(c, ka)) : SC_OK;
    for (k = ka; k <= k_end; k++)
        if ((st = sample(c, k)) < 0)
            return st;
    return SC_OK;
}

/* samples [k0, k1] of one chunk, block by block */
static int
run_chunk_blocks(sim_ctx *c, long k0, long k1, long kblock)
{
    long ka;
    for (ka = k0; ka <= k1; ka += kblock) {
        long k_end = ka + kblock - 1 < k1 ? ka + kblock - 1 : k1;
        long kb = k_end + 1 <= c->k_max ? k_end + 1 : k_end;
        int st;
        if ((st = run_block(c, ka, kb, k_end)) < 0)
            return st;
    }
    return SC_OK;
}

/* propagate and process one chunk of samples starting at k0; *k1 returns
 * its last sample.  The chunk shrinks (halving) while the buffer is full. */
static int
run_chunk(sim_ctx *c, long k0, long kblock, long *blocks, long *k1)
{
    double pad = SIM_PAD_S + 1.0 / c->sc->rate_hz;
    int st;
    for (;;) {
        *k1 = k0 + *blocks * kblock - 1;
        if (*k1 > c->k_max)
            *k1 = c->k_max;
        st = propagate_chunk(c, true_time(c, k0) - pad, true_time(c, *k1 + 1) + pad);
        if (st != SC_EFULL || *blocks == 1)
            break;
        *blocks = (*blocks + 1) / 2;
    }
    if (st < 0)
        return st;
    c->cache.k = -1;  /* coarse values belong to the trajectory they came from */
    if ((st = run_chunk_blocks(c, k0, *k1, kblock)) < 0)
        return st;
    c->t_carry = c->tr.node[c->tr.n - 1].t_s;
    memcpy(c->x_carry, c->tr.node[c->tr.n - 1].x, sizeof c->x_carry);
    return SC_OK;
}

static int
run_all(sim_ctx *c)
{
    long kblock = (long)floor(SIM_BLOCK_S * c->sc->rate_hz + 0.5);
    long blocks, k0 = 0, k1 = 0;
    if (kblock < 1)
        kblock = 1;
    blocks = (long)ceil(SIM_CHUNK_S / ((double)kblock / c->sc->rate_hz));
    if (blocks < 1)
        blocks = 1;
    while (k0 <= c->k_max) {
        int st;
        if ((st = run_chunk(c, k0, kblock, &blocks, &k1)) < 0)
            return st;
        k0 = k1 + 1;
    }
    if (c->open)
        close_pass(c, NAN);
    return SC_OK;
}

int
sc_sim_run(const sc_sim_config *sc, const sc_station *st, const sc_iframe *fr,
           const sc_force_model *fm, sc_traj_node *work, int work_cap,
           sc_obs *out, int out_cap, int *n_out,
           sc_sim_pass *passes, int pass_cap, int *n_pass)
{
    sim_ctx c;
    int s;
    if (!sc || !st || !fr || !fm || !work || work_cap < 2 || !out || out_cap < 0
        || !n_out || !passes || pass_cap < 0 || !n_pass)
        return SC_EINVAL;
    if ((s = check_config(sc)) < 0)
        return s;
    memset(&c, 0, sizeof c);
    c.sc = sc;
    c.st = st;
    c.fr = fr;
    c.fm = fm;
    c.work = work;
    c.work_cap = work_cap;
    c.out = out;
    c.out_cap = out_cap;
    c.passes = passes;
    c.pass_cap = pass_cap;
    c.cache.k = -1;
    c.k_max = (long)floor(sc->span_s * sc->rate_hz * (1.0 + 1e-15));
    c.t_carry = 0.0;
    memcpy(c.x_carry, sc->x0, sizeof c.x_carry);
    if (sc->refraction && (s = sc_refr_model_init(&sc->atmos, &c.refr)) < 0)
        return s;
    if ((s = sim_rng_init(&c.gen, sc->seed)) < 0)
        return s;
    c.rng = &c.gen.r;
    s = run_all(&c);
    *n_out = c.n_out;
    *n_pass = c.n_pass;
    return s;
}

/* ---- outliers, bursts, gaps (sc_sim_corrupt) ------------------------- */

static int
corrupt_check(const sc_sim_corrupt_config *cc, const sc_obs *obs, int n, const int *n_out)
{
    double v[6] = {cc->outlier_frac, cc->outlier_k, cc->burst_k, cc->gap_s, 0.0, 0.0};
    int i;
    if (!obs || !n_out || n < 0 || !finite_all(v, 6) || !finite_all(cc->sigma, 3))
        return SC_EINVAL;
    if (cc->outlier_frac < 0.0 || cc->outlier_frac > 0.2 || cc->n_bursts < 0
        || cc->burst_len < 0 || cc->n_gaps < 0 || cc->gap_s < 0.0)
        return SC_EINVAL;
    if (cc->n_bursts > 0 && (long)cc->n_bursts * (cc->burst_len + 2) > n)
        return SC_EINVAL;
    for (i = 0; i < 3; i++)
        if (cc->sigma[i] < 0.0)
            return SC_EINVAL;
    return SC_OK;
}

static void
add_to(sc_obs *o, int ch, double d)
{
    if (ch == SC_PREP_RANGE)
        o->range_m += d;
    else if (ch == SC_PREP_AZ)
        o->az_rad = sc_wrap_2pi(o->az_rad + d);
    else
        o->el_rad += d;
}

/* burst starts: distinct, separated by one clean sample at least */
static void
place_bursts(const sc_sim_corrupt_config *cc, gsl_rng *rng, sc_obs *obs, int n,
             unsigned char *mk)
{
    static const unsigned char bit[3] = {SC_PREP_MARK_RANGE, SC_PREP_MARK_AZ, SC_PREP_MARK_EL};
    int b = 0, tries = 0;
    /* gsl_rng_uniform_int calls GSL's error handler for 0 or for more
     * than the generator's range (2^32 - 1): here 1 <= n - burst_len - 1
     * < 2^31, since corrupt_check holds n >= n_bursts (burst_len + 2) */
    while (b < cc->n_bursts && tries++ < 100000) {
        int s0 = 1 + (int)gsl_rng_uniform_int(rng, (unsigned long)(n - cc->burst_len - 1));
        int j, ch, clash = 0;
        for (j = s0 - 1; j <= s0 + cc->burst_len && j < n; j++)
            clash |= mk[j];
        if (clash)
            continue;
        for (ch = 0; ch < 3; ch++) {
            double sg = gsl_rng_uniform(rng) < 0.5 ? -1.0 : 1.0;
            for (j = s0; j < s0 + cc->burst_len; j++) {
                add_to(&obs[j], ch, sg * cc->burst_k * cc->sigma[ch]);
                mk[j] |= bit[ch];
            }
        }
        b++;
    }
}

static void
place_isolated(const sc_sim_corrupt_config *cc, gsl_rng *rng, sc_obs *obs, int n,
               unsigned char *mk)
{
    static const unsigned char bit[3] = {SC_PREP_MARK_RANGE, SC_PREP_MARK_AZ, SC_PREP_MARK_EL};
    int i, ch;
    for (i = 0; i < n; i++)
        for (ch = 0; ch < 3; ch++) {
            double u = gsl_rng_uniform(rng), sg = gsl_rng_uniform(rng) < 0.5 ? -1.0 : 1.0;
            int near = (i > 0 && (mk[i - 1] & bit[ch])) || (i + 1 < n && (mk[i + 1] & bit[ch]));
            if (u >= cc->outlier_frac || near || (mk[i] & bit[ch]))
                continue;
            add_to(&obs[i], ch, sg * cc->outlier_k * cc->sigma[ch]);
            mk[i] |= bit[ch];
        }
}

/* remove the samples within gap_s after each of n_gaps random starts */
static int
cut_gaps(const sc_sim_corrupt_config *cc, gsl_rng *rng, sc_obs *obs, int n,
         unsigned char *mk, unsigned char *truth)
{
    int g, i, m = 0;
    for (g = 0; g < cc->n_gaps && n > 0; g++) {   /* 1 <= n < 2^31 (as above) */
        int s0 = (int)gsl_rng_uniform_int(rng, (unsigned long)n);
        for (i = s0; i < n && sc_time_diff(obs[i].t, obs[s0].t) < cc->gap_s; i++)
            mk[i] |= 0x80;  /* removal mark */
    }
    for (i = 0; i < n; i++) {
        if (mk[i] & 0x80)
            continue;
        obs[m] = obs[i];
        truth[m++] = mk[i];
    }
    return m;
}

int
sc_sim_corrupt(const sc_sim_corrupt_config *cc, sc_obs *obs, int n, int *n_out,
               unsigned char *truth)
{
    sim_rng gen;
    gsl_rng *rng = &gen.r;
    int s;
    if (!cc || !truth || corrupt_check(cc, obs, n, n_out) < 0)
        return SC_EINVAL;
    if ((s = sim_rng_init(&gen, cc->seed)) < 0)
        return s;
    memset(truth, 0, (size_t)n);
    if (n > 0) {
        place_bursts(cc, rng, obs, n, truth);
        place_isolated(cc, rng, obs, n, truth);
    }
    *n_out = cut_gaps(cc, rng, obs, n, truth, truth);
    return SC_OK;
}
