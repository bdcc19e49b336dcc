/*
 * multiarc.c - joint self-calibration over several arcs, satellites and
 * radars by Gauss-Newton with block elimination of the arc blocks.
 * See selfcal/multiarc.h; seed sections 2.4, 4.
 *
 * The iteration is sc_estimate's (estimate.c): the same LM core (lm.c:
 * damping schedule, convergence tests, editing rounds) from the same
 * initial orbit, so that one arc seen by one radar gives the single-arc
 * solution; only the linear algebra differs (blocks instead of one 9x9
 * matrix) and the valley steps of sc_estimate are not (yet) used.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "chol.h"
#include "lm.h"
#include "selfcal/constants.h"
#include "selfcal/estimate.h"
#include "selfcal/multiarc.h"
#include "selfcal/status.h"

#define MD SC_MA_NB_MAX            /* stride of the dense helpers (>= 7) */

/* the dense helpers' stride is the Cholesky's (chol.h) */
typedef char md_fits_chol[MD <= SC_CHOL_MAX ? 1 : -1];

void
sc_ma_defaults(sc_ma_problem *pb)
{
    memset(pb, 0, sizeof(*pb));
    sc_prop_defaults(&pb->prop);
    pb->prop.with_stm = 1;
    sc_obs_defaults(&pb->obs);
    pb->max_iter = 30;
    pb->conv_tol = 1e-4;
    pb->edit_k = 5.0;
    pb->rcond_min = 1e-12;
    pb->min_obs = 20;
    pb->min_arc_s = 60.0;
    pb->corr_warn = 0.99;
    pb->drag_db_rel = 1e-3;
}

int
sc_ma_add_arc(sc_ma_problem *pb, const sc_iframe *fr, const sc_force_model *force)
{
    sc_ma_arc *a;
    if (!pb || !fr)
        return SC_EINVAL;
    if (pb->n_arcs >= SC_MA_MAX_ARCS)
        return SC_EFULL;
    a = &pb->arc[pb->n_arcs];
    memset(a, 0, sizeof(*a));
    a->fr = fr;
    a->force = force;
    return pb->n_arcs++;
}

int
sc_ma_add_radar(sc_ma_problem *pb, const sc_station *st)
{
    sc_ma_radar *r;
    if (!pb || !st)
        return SC_EINVAL;
    if (pb->n_radars >= SC_MA_MAX_RADARS)
        return SC_EFULL;
    r = &pb->radar[pb->n_radars];
    memset(r, 0, sizeof(*r));
    r->st = st;
    r->sigma[0] = 5.0;
    r->sigma[1] = r->sigma[2] = 0.14e-3;
    return pb->n_radars++;
}

int
sc_ma_add_track(sc_ma_problem *pb, int arc, int radar, const sc_obs *obs, int n)
{
    sc_ma_track *t;
    if (!pb || !obs || n < 1 || arc < 0 || arc >= pb->n_arcs || radar < 0 ||
        radar >= pb->n_radars)
        return SC_EINVAL;
    if (pb->n_tracks >= SC_MA_MAX_TRACKS)
        return SC_EFULL;
    t = &pb->track[pb->n_tracks];
    t->arc = arc;
    t->radar = radar;
    t->obs = obs;
    t->n = n;
    return pb->n_tracks++;
}

const char *
sc_ma_warn_text(unsigned bit)
{
    switch (bit) {
    case SC_MA_WARN_BIAS_CORRELATED:
        return "a bias is highly correlated with the orbits: add an arc, a satellite or a radar, or a prior";
    case SC_MA_WARN_HIGH_VARIANCE:
        return "variance factor above 4: residuals larger than the weights (model error or sigmas too small)";
    case SC_MA_WARN_MANY_EDITED:
        return "more than 10% of a component edited: bad data (jumps, wrong unit) likely";
    case SC_MA_WARN_ILL_CONDITIONED:
        return "normal matrix nearly singular (rcond below 1e-10)";
    default:
        return "";
    }
}

/* ------------------------------------------------------------------------ */
/* context */

typedef struct {
    const sc_ma_problem *pb;
    sc_ma_work *ws;
    int nb, bidx[SC_MA_MAX_RADARS][4], nx[SC_MA_MAX_ARCS];
    double w[SC_MA_MAX_RADARS][3];
    double t_lo[SC_MA_MAX_ARCS], t_hi[SC_MA_MAX_ARCS]; /* tag spans from T0 */
} ma_ctx;

static void
set_indices(ma_ctx *c)
{
    const sc_ma_problem *pb = c->pb;
    int q, i, k;
    c->nb = 0;
    for (q = 0; q < SC_MA_MAX_RADARS; q++)
        for (i = 0; i < 4; i++)
            c->bidx[q][i] = -1;     /* radars not in the problem */
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            int on = !pb->radar[q].fixed && (i < 3 || pb->radar[q].estimate_dt);
            c->bidx[q][i] = on ? c->nb++ : -1;
        }
    for (k = 0; k < pb->n_arcs; k++)
        c->nx[k] = pb->arc[k].estimate_drag ? 7 : 6;
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 3; i++)
            c->w[q][i] = 1.0 / (pb->radar[q].sigma[i] * pb->radar[q].sigma[i]);
}

static int
check_track(const sc_ma_problem *pb, const sc_ma_track *t, const char **why)
{
    int j, usable = 0;
    for (j = 0; j < t->n; j++) {
        const sc_obs *o = &t->obs[j];
        if (!isfinite(o->range_m) || !isfinite(o->az_rad) || !isfinite(o->el_rad) ||
            !isfinite(o->t.f))
            return *why = "non-finite observation (NaN or infinity)", SC_EINVAL;
        if (j > 0 && sc_time_diff(o->t, t->obs[j - 1].t) < 0.0)
            return *why = "observations of a track not in time order", SC_EINVAL;
        if ((o->flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
            (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            usable++;
    }
    if (usable < (pb->min_obs > 4 ? pb->min_obs : 4))
        return *why = "a track has too few usable observations", SC_ENODATA;
    if (sc_time_diff(t->obs[t->n - 1].t, t->obs[0].t) < pb->min_arc_s)
        return *why = "a track is too short", SC_ENODATA;
    return SC_OK;
}

static int
check_problem(ma_ctx *c, const char **why)
{
    const sc_ma_problem *pb = c->pb;
    int k, q, j, st, seen[SC_MA_MAX_ARCS] = {0};
    if (pb->n_arcs > SC_MA_MAX_ARCS || pb->n_radars > SC_MA_MAX_RADARS ||
        pb->n_tracks > SC_MA_MAX_TRACKS)
        return *why = "too many arcs (SC_MA_MAX_ARCS), radars (SC_MA_MAX_RADARS) or tracks "
                      "(SC_MA_MAX_TRACKS)", SC_EFULL;
    if (pb->n_arcs < 1 || pb->n_radars < 1 || pb->n_tracks < 1)
        return *why = "no arcs, radars or tracks", SC_ENODATA;
    for (q = 0; q < pb->n_radars; q++) {
        const sc_ma_radar *r = &pb->radar[q];
        if (!r->st || !(r->sigma[0] > 0) || !(r->sigma[1] > 0) || !(r->sigma[2] > 0))
            return *why = "radar: station missing or a sigma not > 0", SC_EINVAL;
        for (j = 0; j < 4; j++)
            if (!isfinite(r->bias[j]) || !(r->prior_sigma[j] >= 0.0))
                return *why = "radar: non-finite bias or prior", SC_EINVAL;
    }
    for (k = 0; k < pb->n_arcs; k++) {
        const sc_ma_arc *a = &pb->arc[k];
        if (!a->fr || (pb->prop.method != SC_PROP_TWO_BODY && !a->force))
            return *why = "arc: frame or force model missing", SC_EINVAL;
        if (a->estimate_drag && (pb->prop.method == SC_PROP_TWO_BODY || !a->force->drag))
            return *why = "arc: drag estimated but the force model has no drag", SC_EINVAL;
        c->t_lo[k] = INFINITY;
        c->t_hi[k] = -INFINITY;
    }
    for (j = 0; j < pb->n_tracks; j++) {
        const sc_ma_track *t = &pb->track[j];
        double lo, hi;
        if (t->arc < 0 || t->arc >= pb->n_arcs || t->radar < 0 || t->radar >= pb->n_radars ||
            !t->obs || t->n < 1)
            return *why = "track: bad arc or radar index, or no observations", SC_EINVAL;
        if ((st = check_track(pb, t, why)) < 0)
            return st;
        lo = sc_time_diff(t->obs[0].t, pb->arc[t->arc].fr->t0);
        hi = sc_time_diff(t->obs[t->n - 1].t, pb->arc[t->arc].fr->t0);
        c->t_lo[t->arc] = fmin(c->t_lo[t->arc], lo);
        c->t_hi[t->arc] = fmax(c->t_hi[t->arc], hi);
        seen[t->arc] = 1;
    }
    for (k = 0; k < pb->n_arcs; k++)
        if (!seen[k])
            return *why = "an arc has no track", SC_ENODATA;
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* evaluation: residuals and normals at p */

/* one scalar row: h[nx] state partials, bias column ib (-1 none), time
 * bias column id (-1 none) with partial d; the same operations as
 * estimate.c's add_component */
static void
add_row(sc_ma_work *ws, int k, int nx, const double h[], int ib, int id, double d,
        double r, double w)
{
    double wg[SC_MA_NX_MAX];
    int a, b;
    for (a = 0; a < nx; a++)
        wg[a] = w * h[a];
    for (a = 0; a < nx; a++) {
        for (b = 0; b <= a; b++)
            ws->nxx[k][a][b] += wg[a] * h[b];
        if (ib >= 0)
            ws->nxb[k][a][ib] += wg[a];
        ws->bx[k][a] += wg[a] * r;
    }
    if (ib >= 0) {
        ws->nbb[ib][ib] += w;
        ws->bb[ib] += w * r;
    }
    if (id >= 0) {
        double wd = w * d;
        for (a = 0; a < nx; a++)
            ws->nxb[k][a][id] += wd * h[a];
        if (ib >= 0)
            ws->nbb[id][ib] += wd;
        ws->nbb[id][id] += wd * d;
        ws->bb[id] += wd * r;
    }
    ws->chi2 += w * r * r;
}

typedef struct {
    sc_traj tr, tr_b;         /* trajectory, and with B + dB (drag) */
    double db;
} arc_traj;

static int
propagate_arc(const ma_ctx *c, const sc_ma_params *p, int k, sc_traj_node *nodes, int cap,
              arc_traj *at)
{
    const sc_ma_problem *pb = c->pb;
    const sc_ma_arc *a = &pb->arc[k];
    double pad = 1.0, lo, hi;
    sc_accel_fn f = pb->prop.method == SC_PROP_TWO_BODY ? NULL : sc_force_accel_cb;
    int j, st;
    for (j = 0; j < pb->n_tracks; j++) {
        int q = pb->track[j].radar;
        if (pb->track[j].arc == k && 1.0 + fabs(p->bias[q][3]) > pad)
            pad = 1.0 + fabs(p->bias[q][3]);
    }
    lo = c->t_lo[k] - pad < 0.0 ? c->t_lo[k] - pad : 0.0;
    hi = c->t_hi[k] + pad > 0.0 ? c->t_hi[k] + pad : 0.0;
    if (!a->estimate_drag) {
        if (sc_traj_init(&at->tr, nodes, cap) < 0)
            return SC_EINVAL;
        return sc_propagate(&pb->prop, f, (void *)a->force, p->x[k], 0.0, lo, hi, &at->tr);
    } else {
        /* the drag acceleration is linear in B: a forward difference of the
         * trajectory in B gives dX/dB to the second-order coupling of the
         * tiny B step with the orbit change, far below the noise */
        sc_force_model fm = *a->force;
        sc_prop_config pc = pb->prop;
        double b = p->x[k][6];
        at->db = fmax(fabs(b) * pb->drag_db_rel, 1e-6);
        if (sc_traj_init(&at->tr, nodes, cap / 2) < 0 ||
            sc_traj_init(&at->tr_b, nodes + cap / 2, cap - cap / 2) < 0)
            return SC_EINVAL;
        fm.drag_b_m2_kg = b;
        st = sc_propagate(&pc, f, &fm, p->x[k], 0.0, lo, hi, &at->tr);
        if (st < 0)
            return st;
        fm.drag_b_m2_kg = b + at->db;
        pc.with_stm = 0;
        return sc_propagate(&pc, f, &fm, p->x[k], 0.0, lo, hi, &at->tr_b);
    }
}

static int
component_missing(const sc_obs *o, int i)
{
    return i == 0 ? (o->flags & SC_OBS_NO_RANGE) != 0 : (o->flags & SC_OBS_NO_ANGLES) != 0;
}

/* residuals and partial rows of one observation */
static int
obs_rows(const ma_ctx *c, const sc_ma_params *p, const sc_ma_track *t, const arc_traj *at,
         const sc_obs *o, double r[3], double h[3][SC_MA_NX_MAX], double d[3])
{
    const sc_ma_problem *pb = c->pb;
    const sc_ma_arc *a = &pb->arc[t->arc];
    const sc_ma_radar *rd = &pb->radar[t->radar];
    const double *b = p->bias[t->radar];
    double dt = rd->estimate_dt || rd->fixed ? b[3] : 0.0;
    double tt = sc_time_diff(o->t, a->fr->t0) - dt;
    sc_obs_pred pr;
    int i, k, st;
    st = sc_obs_predict(&pb->obs, rd->st, a->fr, &at->tr, tt, 1, &pr);
    if (st < 0)
        return st;
    r[0] = o->range_m - (pr.range_m + b[0]);
    r[1] = sc_wrap_pi(o->az_rad - (pr.az_rad + b[1]));
    r[2] = o->el_rad - (pr.el_rad + b[2]);
    for (i = 0; i < 3; i++) {
        for (k = 0; k < 6; k++)
            h[i][k] = pr.dh_dx0[i][k];
        d[i] = -pr.rate[i];
    }
    if (a->estimate_drag) {
        double x1[6], x2[6];
        st = sc_traj_eval(&at->tr, pr.t_bounce_s, x1, NULL);
        if (st >= 0)
            st = sc_traj_eval(&at->tr_b, pr.t_bounce_s, x2, NULL);
        if (st < 0)
            return st;
        for (i = 0; i < 3; i++) {
            h[i][6] = 0.0;
            for (k = 0; k < 6; k++)
                h[i][6] += pr.dh_dxb[i][k] * (x2[k] - x1[k]) / at->db;
        }
    }
    return SC_OK;
}

static void
reset_sums(sc_ma_work *ws)
{
    memset(ws->nxx, 0, sizeof(ws->nxx));
    memset(ws->nxb, 0, sizeof(ws->nxb));
    memset(ws->bx, 0, sizeof(ws->bx));
    memset(ws->nbb, 0, sizeof(ws->nbb));
    memset(ws->bb, 0, sizeof(ws->bb));
    memset(ws->sum2, 0, sizeof(ws->sum2));
    memset(ws->maxabs, 0, sizeof(ws->maxabs));
    memset(ws->used, 0, sizeof(ws->used));
    memset(ws->edited, 0, sizeof(ws->edited));
    ws->chi2 = 0.0;
}

static int
eval_track(const ma_ctx *c, const sc_ma_params *p, const sc_ma_track *t, const arc_traj *at)
{
    sc_ma_work *ws = c->ws;
    int q = t->radar, k = t->arc, j, i, st;
    for (j = 0; j < t->n; j++) {
        double r[3], h[3][SC_MA_NX_MAX], d[3];
        st = obs_rows(c, p, t, at, &t->obs[j], r, h, d);
        if (st < 0)
            return st;
        for (i = 0; i < 3; i++) {
            if (component_missing(&t->obs[j], i))
                continue;
            if (!isfinite(r[i]))
                return SC_EINVAL;
            if (fabs(r[i]) > ws->thr[q][i]) {
                ws->edited[q][i]++;
                continue;
            }
            add_row(ws, k, c->nx[k], h[i], c->bidx[q][i], c->bidx[q][3], d[i], r[i],
                    c->w[q][i]);
            ws->sum2[q][i] += r[i] * r[i];
            if (fabs(r[i]) > ws->maxabs[q][i])
                ws->maxabs[q][i] = fabs(r[i]);
            ws->used[q][i]++;
        }
    }
    return SC_OK;
}

/* data normals and chi2 (data + priors) at p, into ws */
static int
evaluate(const ma_ctx *c, const sc_ma_params *p, sc_traj_node *nodes, int cap, double *chi2)
{
    const sc_ma_problem *pb = c->pb;
    sc_ma_work *ws = c->ws;
    int k, j, q, i, st;
    reset_sums(ws);
    for (k = 0; k < pb->n_arcs; k++) {
        arc_traj at;
        st = propagate_arc(c, p, k, nodes, cap, &at);
        if (st < 0)
            return st;
        for (j = 0; j < pb->n_tracks; j++)
            if (pb->track[j].arc == k && (st = eval_track(c, p, &pb->track[j], &at)) < 0)
                return st;
    }
    for (i = 0; i < c->nb; i++)
        for (j = 0; j < i; j++)
            ws->nbb[j][i] = ws->nbb[i][j];
    *chi2 = ws->chi2;
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            double s = pb->radar[q].prior_sigma[i], dv;
            if (c->bidx[q][i] < 0 || !(s > 0.0))
                continue;
            dv = pb->radar[q].bias[i] - p->bias[q][i];
            *chi2 += dv * dv / (s * s);
        }
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* the block-eliminated solve */

typedef struct {
    double s[MD][MD], e[MD];      /* reduced system (priors in, damped) */
    double cb[MD][MD];            /* its inverse */
    double rcond_bias, rcond_arc_min;
} reduced_t;

static void
bias_priors(const ma_ctx *c, const sc_ma_params *p, double s[][MD], double e[], int sign)
{
    const sc_ma_problem *pb = c->pb;
    int q, i;
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            double sg = pb->radar[q].prior_sigma[i], w;
            int ib = c->bidx[q][i];
            if (ib < 0 || !(sg > 0.0))
                continue;
            w = 1.0 / (sg * sg);
            s[ib][ib] += sign * w;
            e[ib] += sign * w * (pb->radar[q].bias[i] - p->bias[q][i]);
        }
}

/* eliminate arc k: ws->y, z, c; subtract from the reduced system */
static int
eliminate_arc(const ma_ctx *c, int k, double lambda, double rcond_min, reduced_t *rd)
{
    sc_ma_work *ws = c->ws;
    int nx = c->nx[k], nb = c->nb, a, b, i, st;
    double m[MD][MD];
    sc_chol ch;
    for (a = 0; a < nx; a++)
        for (b = 0; b <= a; b++)
            m[a][b] = m[b][a] = ws->nxx[k][a][b];
    st = sc_chol_factor(&ch, &m[0][0], MD, nx, lambda);
    if (st < 0)
        return st;
    if (ch.rcond < rd->rcond_arc_min)
        rd->rcond_arc_min = ch.rcond;
    if (ch.rcond < rcond_min)
        return SC_ESINGULAR;
    for (i = 0; i < nb; i++) {
        double col[MD];
        for (a = 0; a < nx; a++)
            col[a] = ws->nxb[k][a][i];
        sc_chol_solve(&ch, col);
        for (a = 0; a < nx; a++)
            ws->y[k][a][i] = col[a];
    }
    for (a = 0; a < nx; a++)
        ws->z[k][a] = ws->bx[k][a];
    sc_chol_solve(&ch, ws->z[k]);
    sc_chol_inverse(&ch, &m[0][0], MD);
    for (a = 0; a < nx; a++)
        for (b = 0; b < nx; b++)
            ws->c[k][a][b] = m[a][b];
    for (i = 0; i < nb; i++) {
        for (b = 0; b < nb; b++)
            for (a = 0; a < nx; a++)
                rd->s[i][b] -= ws->nxb[k][a][i] * ws->y[k][a][b];
        for (a = 0; a < nx; a++)
            rd->e[i] -= ws->nxb[k][a][i] * ws->z[k][a];
    }
    return SC_OK;
}

/* covariance of arc k: C + Y Cb Y' */
static void
arc_cov(const ma_ctx *c, int k, double cb[][MD], double cov[][SC_MA_NX_MAX])
{
    const sc_ma_work *ws = c->ws;
    int nx = c->nx[k], nb = c->nb, a, b, i, j;
    for (a = 0; a < nx; a++)
        for (b = 0; b < nx; b++) {
            double v = ws->c[k][a][b];
            for (i = 0; i < nb; i++)
                for (j = 0; j < nb; j++)
                    v += ws->y[k][a][i] * cb[i][j] * ws->y[k][b][j];
            cov[a][b] = v;
        }
}

/*
 * Solve (N + lambda diag N) dp = b by blocks.  Returns dp, the largest
 * |dp_i| / sigma_i (sigma from the damped inverse, as sc_estimate), and
 * rd (reduced system and its inverse).
 */
static int
solve_blocks(const ma_ctx *c, const sc_ma_params *p, double lambda, sc_ma_params *dp,
             double *ratio, reduced_t *rd)
{
    const sc_ma_problem *pb = c->pb;
    sc_ma_work *ws = c->ws;
    int nb = c->nb, i, j, k, a, st;
    double db[MD], d0[MD], q = 0.0;
    sc_chol ch;

    memset(rd, 0, sizeof(*rd));
    rd->rcond_bias = 1.0;
    rd->rcond_arc_min = 1.0;
    for (i = 0; i < nb; i++) {
        for (j = 0; j < nb; j++)
            rd->s[i][j] = ws->nbb[i][j];
        rd->e[i] = ws->bb[i];
    }
    bias_priors(c, p, rd->s, rd->e, 1);
    for (i = 0; i < nb; i++) {
        rd->s[i][i] *= 1.0 + lambda;
        d0[i] = rd->s[i][i];
    }
    for (k = 0; k < pb->n_arcs; k++)
        if ((st = eliminate_arc(c, k, lambda, pb->rcond_min, rd)) < 0)
            return st;
    memset(dp, 0, sizeof(*dp));
    if (nb > 0) {
        /* S_ii / N_bb,ii = 1 - R_i^2 is what the elimination left of a
         * bias's information; the scaled full matrix has that diagonal in
         * its Schur complement, so its condition number is at least the
         * inverse, and S_ii itself carries a relative rounding error of
         * ~eps / ratio: refuse below rcond_min like a bad Cholesky */
        double left = 1.0;
        for (i = 0; i < nb; i++)
            left = fmin(left, d0[i] > 0.0 ? rd->s[i][i] / d0[i] : 0.0);
        rd->rcond_bias = left;
        if (!(left >= pb->rcond_min))
            return SC_ESINGULAR;
        if ((st = sc_chol_factor(&ch, &rd->s[0][0], MD, nb, 0.0)) < 0)
            return st;
        rd->rcond_bias = fmin(left, ch.rcond);
        if (ch.rcond < pb->rcond_min)
            return SC_ESINGULAR;
        for (i = 0; i < nb; i++)
            db[i] = rd->e[i];
        sc_chol_solve(&ch, db);
        sc_chol_inverse(&ch, &rd->cb[0][0], MD);
        for (i = 0; i < pb->n_radars; i++)
            for (j = 0; j < 4; j++)
                if (c->bidx[i][j] >= 0) {
                    double v = db[c->bidx[i][j]];
                    double s = sqrt(rd->cb[c->bidx[i][j]][c->bidx[i][j]]);
                    dp->bias[i][j] = v;
                    q = fmax(q, s > 0 ? fabs(v) / s : INFINITY);
                }
    }
    for (k = 0; k < pb->n_arcs; k++) {
        double cov[SC_MA_NX_MAX][SC_MA_NX_MAX];
        arc_cov(c, k, rd->cb, cov);
        for (a = 0; a < c->nx[k]; a++) {
            double v = ws->z[k][a], s = sqrt(cov[a][a]);
            for (i = 0; i < nb; i++)
                v -= ws->y[k][a][i] * db[i];
            dp->x[k][a] = v;
            q = fmax(q, s > 0 ? fabs(v) / s : INFINITY);
        }
    }
    *ratio = q;
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* results */

static void
add_params(const ma_ctx *c, const sc_ma_params *p, const sc_ma_params *dp, sc_ma_params *out)
{
    int k, a, q, i;
    *out = *p;
    for (k = 0; k < c->pb->n_arcs; k++)
        for (a = 0; a < c->nx[k]; a++)
            out->x[k][a] = p->x[k][a] + dp->x[k][a];
    for (q = 0; q < c->pb->n_radars; q++)
        for (i = 0; i < 4; i++)
            if (c->bidx[q][i] >= 0)
                out->bias[q][i] = p->bias[q][i] + dp->bias[q][i];
}

/* conditional variance of each bias with the orbits known: (N_bb)^-1 */
static void
bias_corr(const ma_ctx *c, const sc_ma_params *p, reduced_t *rd, sc_ma_result *res)
{
    double nbb[MD][MD], inv[MD][MD], dummy[MD] = {0};
    int q, i, j, nb = c->nb;
    sc_chol ch;
    for (i = 0; i < nb; i++)
        for (j = 0; j < nb; j++)
            nbb[i][j] = c->ws->nbb[i][j];
    bias_priors(c, p, nbb, dummy, 1);
    if (nb < 1 || sc_chol_factor(&ch, &nbb[0][0], MD, nb, 0.0) < 0)
        return;
    sc_chol_inverse(&ch, &inv[0][0], MD);
    for (q = 0; q < c->pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            int ib = c->bidx[q][i];
            double r2;
            if (ib < 0)
                continue;
            r2 = 1.0 - inv[ib][ib] / rd->cb[ib][ib];
            res->bias_orbit_corr[q][i] = r2 > 1.0 ? 1.0 : (r2 < 0.0 ? 0.0 : sqrt(r2));
        }
}

static void
set_warnings(const ma_ctx *c, sc_ma_result *res)
{
    int q, i;
    res->warn = 0;
    for (q = 0; q < c->pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            int tot = i < 3 ? res->n_used[q][i] + res->n_edited[q][i] : 0;
            if (c->bidx[q][i] >= 0 && res->bias_orbit_corr[q][i] > c->pb->corr_warn)
                res->warn |= SC_MA_WARN_BIAS_CORRELATED;
            if (tot > 0 && res->n_edited[q][i] > 0.1 * tot)
                res->warn |= SC_MA_WARN_MANY_EDITED;
        }
    if (res->sigma0_sq > 4.0)
        res->warn |= SC_MA_WARN_HIGH_VARIANCE;
    if (fmin(res->rcond_bias, res->rcond_arc_min) < 1e-10)
        res->warn |= SC_MA_WARN_ILL_CONDITIONED;
}

/* everything at p from ws (evaluated at p) and rd (undamped solve at p) */
static void
fill_result(const ma_ctx *c, const sc_ma_params *p, double chi2, reduced_t *rd,
            sc_ma_result *res)
{
    const sc_ma_problem *pb = c->pb;
    const sc_ma_work *ws = c->ws;
    int k, a, q, i, j, npar = c->nb;
    double s[MD][MD], e[MD];
    res->p = *p;
    res->nb = c->nb;
    memcpy(res->bias_index, c->bidx, sizeof(res->bias_index));
    for (k = 0; k < pb->n_arcs; k++) {
        res->nx[k] = c->nx[k];
        npar += c->nx[k];
        arc_cov(c, k, rd->cb, res->cov_x[k]);
        for (a = 0; a < c->nx[k]; a++)
            res->x_sigma[k][a] = sqrt(res->cov_x[k][a][a]);
    }
    for (i = 0; i < c->nb; i++) {
        for (j = 0; j < c->nb; j++)
            s[i][j] = rd->s[i][j];
        e[i] = rd->e[i];
    }
    bias_priors(c, p, s, e, -1);
    for (i = 0; i < c->nb; i++) {
        for (j = 0; j < c->nb; j++) {
            res->cov_b[i][j] = rd->cb[i][j];
            res->info_b[i][j] = s[i][j];
        }
        res->eta_b[i] = e[i];
    }
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 4; i++)
            res->bias_sigma[q][i] = c->bidx[q][i] >= 0
                ? sqrt(rd->cb[c->bidx[q][i]][c->bidx[q][i]]) : 0.0;
    res->rcond_bias = rd->rcond_bias;
    res->rcond_arc_min = rd->rcond_arc_min;
    res->cond_est = 1.0 / fmax(fmin(rd->rcond_bias, rd->rcond_arc_min), 1e-300);
    res->chi2 = chi2;
    res->n_rows = 0;
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 3; i++) {
            res->n_used[q][i] = ws->used[q][i];
            res->n_edited[q][i] = ws->edited[q][i];
            res->rms[q][i] = ws->used[q][i] ? sqrt(ws->sum2[q][i] / ws->used[q][i]) : 0.0;
            res->n_rows += ws->used[q][i];
        }
    res->sigma0_sq = res->n_rows > npar ? chi2 / (double)(res->n_rows - npar) : 0.0;
    bias_corr(c, p, rd, res);
    set_warnings(c, res);
}

/* ------------------------------------------------------------------------ */
/* the iteration: the LM core's callbacks (lm.h), on blocks */

typedef struct {
    const ma_ctx *c;
    sc_traj_node *nodes;
    int cap;
    sc_ma_params p;           /* the current point (ws holds its normals) */
    sc_ma_params dp, ptry;    /* the step, p + dp */
} ma_state;

static int
lm_step(sc_lm *lm, double *q, double *pred)
{
    ma_state *s = lm->ctx;
    reduced_t rd;
    (void)pred;
    return solve_blocks(s->c, &s->p, lm->lambda, &s->dp, q, &rd);
}

static int
lm_trial(sc_lm *lm, double *cost)
{
    ma_state *s = lm->ctx;
    add_params(s->c, &s->p, &s->dp, &s->ptry);
    return evaluate(s->c, &s->ptry, s->nodes, s->cap, cost);
}

static void
lm_accept(sc_lm *lm)
{
    ma_state *s = lm->ctx;
    s->p = s->ptry;
}

/* ws holds the rejected trial: restore the normals at p */
static int
lm_reject(sc_lm *lm)
{
    ma_state *s = lm->ctx;
    double chi2;
    return evaluate(s->c, &s->p, s->nodes, s->cap, &chi2);
}

static int
lm_reevaluate(sc_lm *lm)
{
    ma_state *s = lm->ctx;
    return evaluate(s->c, &s->p, s->nodes, s->cap, &lm->cost);
}

static int update_thresholds(const ma_ctx *c);

static int
lm_edit(sc_lm *lm)
{
    ma_state *s = lm->ctx;
    return s->c->pb->edit_k > 0 && update_thresholds(s->c);
}

/* no first stage, second-order correction or re-weighting (yet) */
static const sc_lm_ops ma_lm_ops = {
    lm_step, lm_trial, lm_accept, lm_reject, NULL, NULL, lm_edit, NULL, lm_reevaluate, NULL
};

/* new k-sigma thresholds; 1 if the edited set would change */
static int
update_thresholds(const ma_ctx *c)
{
    sc_ma_work *ws = c->ws;
    int q, i, changed = 0;
    for (q = 0; q < c->pb->n_radars; q++)
        for (i = 0; i < 3; i++) {
            double s = ws->used[q][i] ? sqrt(ws->sum2[q][i] / ws->used[q][i]) : 0.0, thr;
            if (s < c->pb->radar[q].sigma[i])
                s = c->pb->radar[q].sigma[i];
            thr = c->pb->edit_k * s;
            if (ws->maxabs[q][i] > thr ||
                (ws->edited[q][i] > 0 && fabs(thr - ws->thr[q][i]) > 1e-3 * thr))
                changed = 1;
            ws->thr[q][i] = thr;
        }
    return changed;
}

static int
initial_orbit(const sc_ma_problem *pb, int k, double x0[6])
{
    int j;
    for (j = 0; j < pb->n_tracks; j++) {
        const sc_ma_track *t = &pb->track[j];
        if (t->arc == k && sc_est_initial_orbit(pb->radar[t->radar].st, pb->arc[k].fr, t->obs,
                                                t->n, x0) == SC_OK)
            return SC_OK;
    }
    return SC_ENODATA;
}

static int solve_core(const sc_ma_problem *pb, const sc_ma_params *p0, sc_ma_work *ws,
                      sc_traj_node *nodes, int cap, sc_ma_result *res);

/*
 * Start of an arc with several tracks (linked passes): the orbit from one
 * pass's polynomial fit is too rough to carry across a gap of hours, so
 * the arc is first solved on that pass alone (its radar's biases free).
 */
static int
refine_linked(const sc_ma_problem *pb, int k, sc_ma_params *p0, sc_ma_work *ws,
              sc_traj_node *nodes, int cap, sc_ma_result *res)
{
    sc_ma_problem sub;
    sc_ma_params g;
    int j, n = 0, first = -1, st;
    memset(&g, 0, sizeof(g));   /* g.x[0] is an output of the fit below */
    for (j = 0; j < pb->n_tracks; j++)
        if (pb->track[j].arc == k) {
            n++;
            if (first < 0 && sc_est_initial_orbit(pb->radar[pb->track[j].radar].st,
                                                  pb->arc[k].fr, pb->track[j].obs,
                                                  pb->track[j].n, g.x[0]) == SC_OK)
                first = j;
        }
    if (n < 2 || first < 0)
        return SC_OK;
    sub = *pb;
    sub.n_arcs = sub.n_radars = sub.n_tracks = 1;
    sub.arc[0] = pb->arc[k];
    sub.arc[0].estimate_drag = 0;
    sub.radar[0] = pb->radar[pb->track[first].radar];
    sub.radar[0].estimate_dt = 0;   /* one pass cannot separate dT from the orbit */
    sub.track[0] = pb->track[first];
    sub.track[0].arc = sub.track[0].radar = 0;
    memset(&g, 0, sizeof(g));
    memcpy(g.x[0], p0->x[k], 6 * sizeof(double));
    memcpy(g.bias[0], p0->bias[pb->track[first].radar], sizeof(g.bias[0]));
    st = solve_core(&sub, &g, ws, nodes, cap, res);
    if (st < 0 && st != SC_ENOCONV)
        return st;
    memcpy(p0->x[k], res->p.x[0], 6 * sizeof(double));
    return SC_OK;
}

static void
init_params(const ma_ctx *c, const sc_ma_params *guess, const double x0[][6], sc_ma_params *p)
{
    const sc_ma_problem *pb = c->pb;
    int k, q, i;
    if (guess)
        *p = *guess;
    else
        memset(p, 0, sizeof(*p));
    for (k = 0; k < pb->n_arcs && !guess && x0; k++) {
        memcpy(p->x[k], x0[k], 6 * sizeof(double));
        if (pb->arc[k].estimate_drag)
            p->x[k][6] = pb->arc[k].force->drag_b_m2_kg;
    }
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            const sc_ma_radar *r = &pb->radar[q];
            if (r->fixed)
                p->bias[q][i] = r->bias[i];
            else if (c->bidx[q][i] < 0)
                p->bias[q][i] = 0.0;
            else if (!guess)
                p->bias[q][i] = r->prior_sigma[i] > 0.0 ? r->bias[i] : 0.0;
        }
}

static int
setup(ma_ctx *c, const sc_ma_problem *pb, sc_ma_work *ws, sc_traj_node *nodes, int cap,
      sc_ma_result *res)
{
    int q, i, st;
    memset(res, 0, sizeof(*res));
    res->why = "";
    if (!nodes || cap < 2)
        return res->why = "no trajectory buffer", SC_EINVAL;
    memset(c, 0, sizeof(*c));
    c->pb = pb;
    c->ws = ws;
    ws->nodes = nodes;
    ws->cap = cap;
    if ((st = check_problem(c, &res->why)) < 0)
        return st;
    set_indices(c);
    for (q = 0; q < SC_MA_MAX_RADARS; q++)
        for (i = 0; i < 3; i++)
            ws->thr[q][i] = INFINITY;
    return SC_OK;
}

static const char *
fail_text(int st)
{
    switch (st) {
    case SC_ESINGULAR: return "unobservable or ill-conditioned: an arc block or the reduced "
                              "bias system is singular";
    case SC_EINVAL: return "non-finite residual";
    case SC_EFULL: return "trajectory buffer too small for an arc";
    case SC_ENOCONV: return "diverged: damping limit reached";
    default: return "propagation or observation model failed";
    }
}

static int
solve_core(const sc_ma_problem *pb, const sc_ma_params *p0, sc_ma_work *ws,
           sc_traj_node *nodes, int cap, sc_ma_result *res)
{
    ma_ctx c;
    ma_state s;
    sc_lm lm;
    sc_ma_params dp;
    reduced_t rd;
    double q;
    int st;

    if ((st = setup(&c, pb, ws, nodes, cap, res)) < 0)
        return st;
    memset(&s, 0, sizeof(s));
    s.c = &c;
    s.nodes = nodes;
    s.cap = cap;
    init_params(&c, p0, NULL, &s.p);
    memset(&lm, 0, sizeof(lm));
    lm.ops = &ma_lm_ops;
    lm.ctx = &s;
    lm.conv_tol = pb->conv_tol;
    lm.max_iter = pb->max_iter;
    if (evaluate(&c, &s.p, nodes, cap, &lm.cost) < 0)
        return res->why = "the model cannot be evaluated at the initial orbits", SC_ENOCONV;
    st = sc_lm_run(&lm);
    res->iterations = lm.iterations;
    if (st == SC_ESINGULAR || st == SC_EINVAL || st == SC_EFULL)
        return res->why = fail_text(st), st;
    /* covariance at the last iterate, undamped (ws holds its normals) */
    if (solve_blocks(&c, &s.p, 0.0, &dp, &q, &rd) < 0) {
        res->why = "unobservable or ill-conditioned at the last iterate";
        return SC_ESINGULAR;
    }
    fill_result(&c, &s.p, lm.cost, &rd, res);
    res->iterations = lm.iterations;
    res->converged = lm.converged;
    res->lambda_final = lm.lambda;
    if (st < 0)
        return res->why = fail_text(st), st;
    if (!lm.converged)
        res->why = "not converged within the iteration limit";
    return lm.converged ? SC_OK : SC_ENOCONV;
}

int
sc_ma_solve(const sc_ma_problem *pb, const sc_ma_params *guess, sc_ma_work *ws,
            sc_traj_node *nodes, int cap, sc_ma_result *res)
{
    ma_ctx c;
    sc_ma_params p0;
    double x0[SC_MA_MAX_ARCS][6];
    int k, st;
    if (!pb || !ws || !res)
        return SC_EINVAL;
    if ((st = setup(&c, pb, ws, nodes, cap, res)) < 0)
        return st;
    for (k = 0; k < pb->n_arcs && !guess; k++) {
        if (pb->arc[k].have_guess)
            memcpy(x0[k], pb->arc[k].x0_guess, sizeof(x0[k]));
        else if (initial_orbit(pb, k, x0[k]) < 0)
            return res->why = "no initial orbit: put the arc's T0 at mid-pass of one of its "
                              "tracks, or give a guess", SC_ENODATA;
    }
    init_params(&c, guess, (const double (*)[6])x0, &p0);
    for (k = 0; k < pb->n_arcs && !guess; k++)
        if (!pb->arc[k].have_guess && (st = refine_linked(pb, k, &p0, ws, nodes, cap, res)) < 0)
            return res->why = "the first pass of a linked arc could not be solved", st;
    return solve_core(pb, &p0, ws, nodes, cap, res);
}

int
sc_ma_linear_step(const sc_ma_problem *pb, const sc_ma_params *p, sc_ma_work *ws,
                  sc_traj_node *nodes, int cap, sc_ma_params *dp, sc_ma_result *res)
{
    ma_ctx c;
    reduced_t rd;
    sc_ma_params pp;
    double chi2, q;
    int st;
    if (!pb || !p || !ws || !dp || !res)
        return SC_EINVAL;
    if ((st = setup(&c, pb, ws, nodes, cap, res)) < 0)
        return st;
    init_params(&c, p, NULL, &pp);
    if ((st = evaluate(&c, &pp, nodes, cap, &chi2)) < 0)
        return res->why = fail_text(st), st;
    if ((st = solve_blocks(&c, &pp, 0.0, dp, &q, &rd)) < 0)
        return res->why = fail_text(st), st;
    fill_result(&c, &pp, chi2, &rd, res);
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* fusion information and diagnostics */

int
sc_ma_radar_info(const sc_ma_result *res, int radar, int *nb, double lam[4][4],
                 double eta[4], double b_lin[4])
{
    double m[MD][MD];
    int own[4], other[MD], n_own = 0, n_oth = 0, i, j, k, q, st;
    if (!res || !nb || !lam || !eta || !b_lin || radar < 0 || radar >= SC_MA_MAX_RADARS ||
        res->bias_index[radar][0] < 0)
        return SC_EINVAL;
    for (i = 0; i < 4; i++)
        if (res->bias_index[radar][i] >= 0)
            own[n_own++] = res->bias_index[radar][i];
    for (q = 0; q < SC_MA_MAX_RADARS; q++)
        for (i = 0; i < 4 && q != radar; i++)
            if (res->bias_index[q][i] >= 0 && res->bias_index[q][i] < res->nb)
                other[n_oth++] = res->bias_index[q][i];
    for (i = 0; i < n_own; i++) {
        for (j = 0; j < n_own; j++)
            lam[i][j] = res->info_b[own[i]][own[j]];
        eta[i] = res->eta_b[own[i]];
    }
    if (n_oth > 0) {
        sc_chol ch;
        for (i = 0; i < n_oth; i++)
            for (j = 0; j < n_oth; j++)
                m[i][j] = res->info_b[other[i]][other[j]];
        if ((st = sc_chol_factor(&ch, &m[0][0], MD, n_oth, 0.0)) < 0)
            return st;
        for (j = 0; j <= n_own; j++) {
            double col[MD];
            for (k = 0; k < n_oth; k++)
                col[k] = j < n_own ? res->info_b[other[k]][own[j]] : res->eta_b[other[k]];
            sc_chol_solve(&ch, col);
            for (i = 0; i < n_own; i++)
                for (k = 0; k < n_oth; k++) {
                    double v = res->info_b[own[i]][other[k]] * col[k];
                    if (j < n_own)
                        lam[i][j] -= v;
                    else
                        eta[i] -= v;
                }
        }
    }
    *nb = n_own;
    for (i = 0; i < 4; i++)
        b_lin[i] = res->p.bias[radar][i];
    return SC_OK;
}

int
sc_ma_diag_text(const sc_ma_problem *pb, const sc_ma_result *res, char *buf, int cap)
{
    static const char *const name[4] = {"range bias R0", "azimuth bias A0",
                                        "elevation bias E0", "time-tag bias dT"};
    static const char *const unit[4] = {"m", "mrad", "mrad", "ms"};
    static const double scale[4] = {1.0, 1e3, 1e3, 1e3};
    int q, i, len = 0, n;
    unsigned bit;
    if (!pb || !res || !buf || cap < 1)
        return SC_EINVAL;
    buf[0] = '\0';
#define APPEND(...)                                                                 \
    do {                                                                            \
        n = snprintf(buf + (len < cap ? len : cap - 1), (size_t)(len < cap ? cap - len : 1), \
                     __VA_ARGS__);                                                  \
        len += n > 0 ? n : 0;                                                       \
    } while (0)
    for (q = 0; q < pb->n_radars; q++)
        for (i = 0; i < 4; i++) {
            double r = res->bias_orbit_corr[q][i];
            if (res->bias_index[q][i] < 0)
                continue;
            APPEND("radar %d %s: sigma %.3g %s, correlation with the orbits %.4f", q, name[i],
                   res->bias_sigma[q][i] * scale[i], unit[i], r);
            if (r > pb->corr_warn)
                APPEND(" - poorly determined: it trades against the orbit; add a second arc "
                       "of the satellite, another satellite or another radar, or give a prior");
            APPEND("\n");
        }
    APPEND("condition estimate %.3g (reduced bias system rcond %.3g, worst arc block %.3g)\n",
           res->cond_est, res->rcond_bias, res->rcond_arc_min);
    for (bit = 1; bit <= SC_MA_WARN_ILL_CONDITIONED; bit <<= 1)
        if (res->warn & bit)
            APPEND("warning: %s\n", sc_ma_warn_text(bit));
#undef APPEND
    return len;
}
