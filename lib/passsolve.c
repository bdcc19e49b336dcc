/*
 * passsolve.c - one pass from raw observations to the final estimate:
 * preprocessing and solve in rounds, normal points for long passes.  See
 * selfcal/passsolve.h.
 */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/passsolve.h"
#include "selfcal/status.h"
#include "selfcal/time.h"

/* the frame and force model cover the pass and this much on each side
 * (light time, the propagator's first and last steps) */
#define SPAN_MARGIN_S 60.0
/* trajectory nodes: one per step of at most this, plus a margin */
#define NODE_STEP_MAX_S 10.0
#define NODE_SPARE 64
#define ALIGN 16

/* steps 1-5's work arrays (3 doubles and a byte per sample) live in the
 * round copy's memory while that is unused: it must be large enough */
typedef char obs_holds_prep_work[sizeof(sc_obs) >= 3 * sizeof(double) + 1 ? 1 : -1];

/* where each array lies in the workspace (offsets from the aligned base) */
typedef struct {
    int prep, np, n_nodes, np_cap;
    size_t raw15, obs, table, edit, nodes, np_obs, np_info, np_bin, np_count, scratch;
    size_t total;
} layout;

/* the workspace carved */
typedef struct {
    sc_obs *raw15;            /* the pass after steps 1-5 (prep) */
    sc_obs *obs;              /* the round's preprocessed pass (prep) */
    sc_prep_work pw;          /* steps 1-5: arrays inside obs[] */
    sc_refr_table *table;
    double *scratch;          /* n: the sample interval's median */
    unsigned char *edit;
    sc_traj_node *nodes;
    int n_nodes;
    sc_npoint_config npc;
    sc_obs *np;
    sc_npoint_info *npi;
    sc_npoint_bin *npw;
    double *np_count;
    int np_cap;
    int have15;
} pass_work;

void
sc_pass_defaults(sc_pass_config *c)
{
    memset(c, 0, sizeof *c);
    c->prep_enable = 1;
    sc_prep_defaults(&c->prep);
    c->max_rounds = 10;
    c->round_tol_sigma = 0.01;
    c->first_min_el_rad = 15.0 * SC_DEG_RAD;
    c->npoint_bin_s = 1.0;
    c->npoint_min_obs = 20000;
}

int
sc_pass_frame_span(const sc_obs *obs, int n, sc_epoch *t0, double *half_span_s)
{
    double span;
    if (!obs || n < 1 || !t0 || !half_span_s)
        return SC_EINVAL;
    span = sc_time_diff(obs[n - 1].t, obs[0].t);
    *t0 = sc_time_add(obs[0].t, 0.5 * span);
    *half_span_s = 0.5 * span + SPAN_MARGIN_S;
    return SC_OK;
}

static size_t
up(size_t x)
{
    return (x + ALIGN - 1) & ~(size_t)(ALIGN - 1);
}

/* one region of b bytes at the end of the layout; its offset */
static size_t
take(layout *L, size_t b)
{
    size_t at = L->total;
    L->total = up(L->total + b);
    return at;
}

static int
config_ok(const sc_pass_config *c)
{
    return c->max_rounds >= 1 && c->max_rounds <= SC_PASS_MAX_ROUNDS
           && c->round_tol_sigma >= 0.0 && c->round_tol_sigma <= 1.0
           && c->first_min_el_rad >= 0.0 && c->first_min_el_rad <= 0.5 * SC_PI
           && c->npoint_bin_s >= 0.0 && isfinite(c->npoint_bin_s) && c->npoint_min_obs >= 0;
}

/* the layout for this pass; 0 on bad arguments */
static int
layout_of(const sc_pass_config *c, const sc_est_config *ec, const sc_obs *obs, int n,
          layout *L)
{
    double span, step, nodes;
    size_t un = (size_t)n;
    memset(L, 0, sizeof *L);
    if (!c || !ec || !obs || n < 1 || !isfinite(obs[0].t.f) || !isfinite(obs[n - 1].t.f)
        || !config_ok(c))
        return 0;
    span = sc_time_diff(obs[n - 1].t, obs[0].t);
    step = ec->prop.step_s > 0.0 && ec->prop.step_s < NODE_STEP_MAX_S ? ec->prop.step_s
           : NODE_STEP_MAX_S;
    nodes = (span + 2.0 * SPAN_MARGIN_S) / step + NODE_SPARE;
    if (!(span >= 0.0) || nodes > 1e7)
        return 0;
    L->n_nodes = (int)nodes;
    L->prep = c->prep_enable;
    L->np = c->npoint_bin_s > 0.0 && n > c->npoint_min_obs && n >= 3;
    if (L->np) {
        double cap = floor(span / c->npoint_bin_s) + 3.0;
        L->np_cap = cap < (double)n ? (int)cap : n;
    }
    /* beyond the trajectory's nodes, the solve's per-tag station motion and
     * spare edit flags (sc_estimate note 7), for what it solves: the
     * samples or their normal points */
    L->n_nodes += (int)((((size_t)(L->np ? L->np_cap : n)) * (sizeof(sc_obs_station) + 1)
                         + sizeof(sc_traj_node) - 1) / sizeof(sc_traj_node));
    if (L->prep) {
        L->raw15 = take(L, un * sizeof(sc_obs));
        L->obs = take(L, un * sizeof(sc_obs));
        L->table = take(L, sizeof(sc_refr_table));
    }
    L->edit = take(L, un);
    L->nodes = take(L, (size_t)L->n_nodes * sizeof(sc_traj_node));
    if (L->np) {
        /* bins k = floor((t - t_first + phase) / bin), phase < bin: at
         * most floor(span / bin) + 2 of them (one spare): np_cap above */
        L->np_obs = take(L, (size_t)L->np_cap * sizeof(sc_obs));
        L->np_info = take(L, (size_t)L->np_cap * sizeof(sc_npoint_info));
        L->np_bin = take(L, (size_t)L->np_cap * sizeof(sc_npoint_bin));
        L->np_count = take(L, (size_t)L->np_cap * sizeof(double));
        /* the interval's median in the round copy's memory (unused then) */
        L->scratch = L->prep ? L->obs : take(L, un * sizeof(double));
    }
    L->total += ALIGN - 1;   /* room to align the caller's buffer */
    return 1;
}

size_t
sc_pass_work_size(const sc_pass_config *c, const sc_est_config *ec, const sc_obs *obs, int n)
{
    layout L;
    return layout_of(c, ec, obs, n, &L) ? L.total : 0;
}

static void
carve(const layout *L, void *work, int n, pass_work *w)
{
    unsigned char *b = (unsigned char *)(((uintptr_t)work + ALIGN - 1)
                                         & ~(uintptr_t)(ALIGN - 1));
    memset(w, 0, sizeof *w);
    if (L->prep) {
        w->raw15 = (sc_obs *)(void *)(b + L->raw15);
        w->obs = (sc_obs *)(void *)(b + L->obs);
        w->table = (sc_refr_table *)(void *)(b + L->table);
        w->pw.cap = n;
        w->pw.t = (double *)(void *)(b + L->obs);
        w->pw.fit = w->pw.t + n;
        w->pw.scratch = w->pw.fit + n;
        w->pw.mark = (unsigned char *)(w->pw.scratch + n);
        w->pw.table = w->table;
    }
    w->edit = b + L->edit;
    w->nodes = (sc_traj_node *)(void *)(b + L->nodes);
    w->n_nodes = L->n_nodes;
    if (L->np) {
        w->np = (sc_obs *)(void *)(b + L->np_obs);
        w->npi = (sc_npoint_info *)(void *)(b + L->np_info);
        w->npw = (sc_npoint_bin *)(void *)(b + L->np_bin);
        w->np_count = (double *)(void *)(b + L->np_count);
        w->scratch = (double *)(void *)(b + L->scratch);
        w->np_cap = L->np_cap;
    }
}

/* the k-th smallest of x[0..n-1] (k 0-based; x reordered in place, no
 * allocation): Hoare's selection as Wirth writes it, O(n) expected; the
 * value is the sorted array's x[k], whatever the algorithm */
static double
kth_smallest(double *x, int n, int k)
{
    int l = 0, m = n - 1;
    while (l < m) {
        double v = x[k];
        int i = l, j = m;
        do {
            while (x[i] < v)
                i++;
            while (v < x[j])
                j--;
            if (i <= j) {
                double t = x[i];
                x[i] = x[j];
                x[j] = t;
                i++;
                j--;
            }
        } while (i <= j);
        if (j < k)
            l = i;
        if (k < i)
            m = j;
    }
    return x[k];
}

/* normal points (note 3): bins of bin_s from half the median sample
 * interval before the first sample, at least half the nominal count */
static void
npoint_setup(const sc_pass_config *c, const sc_est_config *ec, const sc_obs *obs, int n,
             pass_work *w)
{
    double step;
    int i, nom;
    for (i = 1; i < n; i++)
        w->scratch[i - 1] = sc_time_diff(obs[i].t, obs[i - 1].t);
    step = n > 1 ? kth_smallest(w->scratch, n - 1, (n - 1) / 2) : 0.0;
    sc_npoint_defaults(&w->npc);
    w->npc.bin_s = c->npoint_bin_s;
    w->npc.phase_s = step > 0.0 && 0.5 * step < c->npoint_bin_s ? 0.5 * step : 0.0;
    nom = step > 0.0 ? (int)floor(c->npoint_bin_s / step + 0.5) : 1;
    w->npc.min_points = nom / 2 > 3 ? nom / 2 : 3;
    w->npc.sigma[0] = ec->sigma_range_m;
    w->npc.sigma[1] = ec->sigma_az_rad;
    w->npc.sigma[2] = ec->sigma_el_rad;
}

/* the median samples per formed point of group g (0 range, 1 angles) */
static int
nominal_count(pass_work *w, int n_np, int g)
{
    int i, k = 0;
    for (i = 0; i < n_np; i++)
        if (w->npi[i].n[g] > 0)
            w->np_count[k++] = (double)w->npi[i].n[g];
    return k > 0 ? (int)kth_smallest(w->np_count, k, k / 2) : 1;
}

/* the round's solve input: src, or its normal points, the weights
 * sigma / sqrt(nominal count) */
static int
round_input(const sc_est_config *ec, const sc_obs *src, int n, pass_work *w,
            sc_est_config *e, sc_pass_result *res, const sc_obs **in, int *n_in)
{
    int st, nr, na;
    *in = src;
    *n_in = n;
    if (!w->np)
        return SC_OK;
    if ((st = sc_npoint_make(&w->npc, src, n, w->np, w->npi, w->npw, w->np_cap, &res->n_np,
                             &res->np)) < 0)
        return st;
    nr = nominal_count(w, res->n_np, 0);
    na = nominal_count(w, res->n_np, 1);
    res->np_nominal[0] = nr;
    res->np_nominal[1] = na;
    e->sigma_range_m = ec->sigma_range_m / sqrt((double)nr);
    e->sigma_az_rad = ec->sigma_az_rad / sqrt((double)na);
    e->sigma_el_rad = ec->sigma_el_rad / sqrt((double)na);
    *in = w->np;
    *n_in = res->n_np;
    return SC_OK;
}

void
sc_pass_round_config(const sc_pass_config *c, int round, double e0_rad, double r0_m,
                     sc_prep_config *out)
{
    *out = c->prep;
    out->refr.el_bias_rad = e0_rad;
    out->refr.range_bias_m = r0_m;
    out->cutoff.el_bias_rad = e0_rad;
    if (round == 0 && out->refr.enable && c->first_min_el_rad > out->cutoff.solve_min_el_rad)
        out->cutoff.solve_min_el_rad = c->first_min_el_rad;
}

/*
 * One round's preprocessing: steps 1-5 (which do not depend on E0 and R0)
 * once, in place on raw15; each round copies that and redoes steps 6 and
 * 7.  Bit for bit sc_prep_run from the raw pass: the same steps in the
 * same order on the same arrays, and steps 6-7 read nothing of the work
 * space but the table step 6 rebuilds (they get a work space without the
 * per-sample arrays, which share the round copy's memory).
 */
static int
prep_round(const sc_pass_config *c, int round, double e0, double r0, const sc_obs *raw,
           int n, pass_work *w, sc_prep_stats *s)
{
    sc_prep_config pc;
    sc_prep_work w67;
    int st, i;
    sc_pass_round_config(c, round, e0, r0, &pc);
    if (!w->have15) {
        sc_prep_config c15 = c->prep;
        c15.refr.enable = 0;
        c15.cutoff.enable = 0;
        memcpy(w->raw15, raw, (size_t)n * sizeof *raw);
        if ((st = sc_prep_run(&c15, w->raw15, n, &w->pw, s)) < 0)
            return st;
        w->have15 = 1;
    }
    memcpy(w->obs, w->raw15, (size_t)n * sizeof *w->obs);
    memset(&s->refr, 0, sizeof s->refr);
    memset(&s->cutoff, 0, sizeof s->cutoff);
    memset(&w67, 0, sizeof w67);
    w67.cap = n;
    w67.table = w->table;
    if (pc.refr.enable && (st = sc_prep_refraction(&pc.refr, w->obs, n, &w67, &s->refr)) < 0)
        return st;
    if (pc.cutoff.enable && (st = sc_prep_cutoff(&pc.cutoff, w->obs, n, &s->cutoff)) < 0)
        return st;
    s->n_usable = 0;
    for (i = 0; i < n; i++)
        if ((w->obs[i].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
            (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            s->n_usable++;
    return SC_OK;
}

int
sc_pass_round_next(const sc_pass_config *c, int rounds_done, const sc_est_result *prev,
                   const sc_est_result *cur, int cur_status, sc_est_config *ec, double x0[6])
{
    int k, moved = prev == NULL;
    if (rounds_done >= c->max_rounds || (cur_status != SC_OK && cur_status != SC_ENOCONV))
        return 0;
    if (cur_status == SC_ENOCONV) {
        /* the round's data (refraction at a poor E0) may be what kept it
         * from converging: the next round from the pass's own orbit, with
         * this round's E0 and R0 */
        ec->warm_start = 0;
        return 1;
    }
    for (k = 0; prev && k < cur->np - 6; k++)
        if (!(fabs(cur->bias[k] - prev->bias[k]) <= c->round_tol_sigma * cur->sigma[6 + k]))
            moved = 1;
    if (!moved)
        return 0;
    ec->warm_start = 1;
    for (k = 0; k < 4; k++)
        ec->start_bias[k] = cur->bias[k];
    for (k = 0; k < 6; k++)
        x0[k] = cur->x0[k];
    return 1;
}

/* every tag and value finite (sc_estimate's rule: flags do not excuse) */
static int
pass_finite(const sc_obs *obs, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(obs[i].t.f) || !isfinite(obs[i].range_m) || !isfinite(obs[i].az_rad)
            || !isfinite(obs[i].el_rad))
            return 0;
    return 1;
}

static int
fail(sc_pass_result *res, int st, sc_pass_stage stage, const char *why)
{
    res->status = st;
    res->stage = stage;
    res->why = why;
    return st;
}

/* the rounds (passsolve.h, "Round by round") */
static int
solve_rounds(const sc_pass_config *c, const sc_est_config *ec, const sc_station *st,
             const sc_iframe *fr, const sc_obs *obs, int n, pass_work *w, sc_pass_result *res)
{
    sc_est_config e = *ec;
    sc_est_result prev;
    double e0 = 0.0, r0 = 0.0, x0[6];
    const sc_obs *in;
    int k, s, n_in;
    for (k = 0;; k++) {
        if (c->prep_enable) {
            if ((s = prep_round(c, k, e0, r0, obs, n, w, &res->prep)) < 0)
                return fail(res, s, SC_PASS_STAGE_PREP, "preprocessing failed");
            res->prep_rounds = k + 1;
            res->prep_el_bias_rad = e0;
            res->prep_range_bias_m = r0;
            res->prepped = w->obs;
        }
        if ((s = round_input(ec, c->prep_enable ? w->obs : obs, n, w, &e, res, &in, &n_in)) < 0)
            return fail(res, s, SC_PASS_STAGE_NPOINT, "normal points failed");
        memset(w->edit, 0, (size_t)n_in);
        s = sc_estimate(&e, st, fr, in, n_in, e.warm_start ? x0 : NULL, w->nodes, w->n_nodes,
                        w->edit, &res->est);
        res->rounds = k + 1;
        res->solved = in;
        res->n_solved = n_in;
        res->edit = w->edit;
        if (res->est.iterations > res->iterations_max)
            res->iterations_max = res->est.iterations;
        if (!c->prep_enable || !sc_pass_round_next(c, k + 1, k ? &prev : NULL, &res->est, s,
                                                   &e, x0))
            break;
        prev = res->est;
        e0 = res->est.bias[2];
        r0 = res->est.bias[0];
    }
    if (s < 0)
        return fail(res, s, SC_PASS_STAGE_SOLVE, res->est.why ? res->est.why : "");
    res->status = s;
    return s;
}

int
sc_pass_solve(const sc_pass_config *c, const sc_est_config *ec, const sc_station *st,
              const sc_iframe *fr, const sc_obs *obs, int n, void *work, size_t size,
              sc_pass_result *res)
{
    layout L;
    pass_work w;
    if (!res)
        return SC_EINVAL;
    memset(res, 0, sizeof *res);
    res->why = "";
    if (!c || !ec || !st || !fr || !obs || n < 1 || !config_ok(c))
        return fail(res, SC_EINVAL, SC_PASS_STAGE_NONE, "bad argument or configuration");
    if (!pass_finite(obs, n))
        return fail(res, SC_EINVAL, SC_PASS_STAGE_NONE, "non-finite observation (NaN or "
                    "infinity)");
    if (!layout_of(c, ec, obs, n, &L))
        return fail(res, SC_EINVAL, SC_PASS_STAGE_NONE, "tags out of order or span too long");
    if (!work || size < L.total)
        return fail(res, SC_EFULL, SC_PASS_STAGE_NONE, "workspace smaller than "
                    "sc_pass_work_size");
    carve(&L, work, n, &w);
    if (L.np)
        npoint_setup(c, ec, obs, n, &w);
    return solve_rounds(c, ec, st, fr, obs, n, &w, res);
}
