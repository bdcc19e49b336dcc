/*
 * campaign.c - calibration campaigns: clusters of linked passes and each
 * radar's pointing model, by Gauss-Newton with block elimination of the
 * cluster states.  See selfcal/campaign.h.
 *
 * The iteration is the library's one (lm.c), as in multiarc.c, so that a
 * campaign reduced to one cluster and the zero set is sc_ma_solve's
 * problem; the differences are the global block (every SC_CT_* term of
 * every radar is accumulated, a selectable subset is estimated), the
 * clusters formed here with their own frames and force models in the
 * caller's buffer, per-point weights, and the two gates.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "chol.h"
#include "lm.h"
#include "selfcal/campaign.h"
#include "selfcal/constants.h"
#include "selfcal/estimate.h"
#include "selfcal/frames.h"
#include "selfcal/status.h"

#define NX SC_CAMP_NX_MAX
#define NG SC_CAMP_NG_MAX
#define CT SC_CT_N

typedef char ng_fits_chol[NG <= SC_CHOL_MAX ? 1 : -1];

/* ------------------------------------------------------------------------ */
/* names, defaults */

static const char *const term_names[CT] = {"R0", "IA", "IE", "CA", "NPAE", "TN", "TE",
                                           "TF", "RS", "ACEC", "ACES", "KR", "DT"};

const char *
sc_camp_term_name(int term)
{
    return term >= 0 && term < CT ? term_names[term] : "";
}

double
sc_camp_term_unit_scale(int term, const char **unit)
{
    const char *u = "mrad";
    double s = 1e3;
    if (term == SC_CT_R0)
        u = "m", s = 1.0;
    else if (term == SC_CT_RS)
        u = "ppm", s = 1e6;
    else if (term == SC_CT_KR)
        u = "", s = 1.0;
    else if (term == SC_CT_DT)
        u = "ms", s = 1e3;
    if (unit)
        *unit = u;
    return s;
}

const char *
sc_camp_status_text(int status)
{
    switch (status) {
    case SC_CAMP_ESTIMATED: return "estimated";
    case SC_CAMP_NOT_WANTED: return "not estimated (not asked for): held at its value";
    case SC_CAMP_HELD_SIGMA: return "held: the passes do not determine it (its sigma is above "
                                    "the allowed fraction of its a-priori uncertainty); fly "
                                    "the geometry that shows it";
    case SC_CAMP_HELD_VIF: return "held: degenerate with the other terms in this geometry "
                                  "(variance inflation above the limit)";
    case SC_CAMP_HELD_NOINFO: return "held: no information in the data";
    case SC_CAMP_REFERENCE: return "reference radar: held";
    default: return "";
    }
}

void
sc_camp_defaults(sc_camp_config *c)
{
    memset(c, 0, sizeof(*c));
    c->frame_model = SC_IFRAME_ERFA;
    sc_prop_defaults(&c->prop);
    c->prop.with_stm = 1;
    sc_obs_defaults(&c->obs);
    c->link_window_revs = 2.0;
    c->drag_after_revs = 1.0;
    c->gate = 1;
    c->gate_alpha = 1e-3;
    c->max_gate_rounds = 4;
    c->obs_max_sigma_ratio = 0.5;
    c->obs_max_vif = 1e6;
    c->max_iter = 40;
    c->conv_tol = 1e-3;
    c->edit_k = 5.0;
    c->rcond_min = 1e-12;
    c->min_obs = 10;
    c->min_arc_s = 60.0;
    c->drag_db_rel = 1e-3;
    c->drag_prior_rel = 1.0;
    c->cluster_extra = SC_CAMP_EXTRA_ALONG;
    c->along_prior_m_s2 = 1e-6;
}

void
sc_camp_radar_defaults(sc_camp_radar *r, const sc_station *st)
{
    int t;
    memset(r, 0, sizeof(*r));
    r->st = st;
    r->estimate = SC_CT_DEFAULT_SET;
    for (t = 0; t < CT; t++)
        r->consider_sigma[t] = 0.1e-3;
    r->consider_sigma[SC_CT_R0] = 50.0;
    r->consider_sigma[SC_CT_IA] = r->consider_sigma[SC_CT_IE] = 10e-3;
    r->consider_sigma[SC_CT_RS] = 10e-6;
    r->consider_sigma[SC_CT_KR] = 0.05;
    r->consider_sigma[SC_CT_DT] = 0.0;
    r->sigma[0] = 5.0;
    r->sigma[1] = r->sigma[2] = 0.14e-3;
}

void
sc_camp_partials(double az, double el, double r_true, const double rate[3],
                 const double refr[2], double d[3][SC_CT_N])
{
    double ce = cos(el), te = tan(el), sa = sin(az), ca = cos(az);
    memset(d, 0, 3 * sizeof(d[0]));
    d[0][SC_CT_R0] = 1.0;
    d[0][SC_CT_RS] = r_true;
    d[1][SC_CT_IA] = 1.0;
    d[1][SC_CT_CA] = 1.0 / ce;
    d[1][SC_CT_NPAE] = te;
    d[1][SC_CT_TN] = sa * te;
    d[1][SC_CT_TE] = -ca * te;
    d[1][SC_CT_ACEC] = ca;
    d[1][SC_CT_ACES] = sa;
    d[2][SC_CT_IE] = 1.0;
    d[2][SC_CT_TN] = ca;
    d[2][SC_CT_TE] = sa;
    d[2][SC_CT_TF] = ce;
    if (refr) {
        d[0][SC_CT_KR] = refr[0];
        d[2][SC_CT_KR] = refr[1];
    }
    if (rate) {
        d[0][SC_CT_DT] = -rate[0];
        d[1][SC_CT_DT] = -rate[1];
        d[2][SC_CT_DT] = -rate[2];
    }
}

/* ------------------------------------------------------------------------ */
/* workspace */

/* one cluster's frame, dynamics and normal blocks */
typedef struct {
    sc_iframe fr;
    sc_force_model fm;
    const int *plist;             /* its passes */
    int np, target;
    int ref;                      /* plist[ref]: the pass of its epoch */
    int nx;                       /* 6 or 7 */
    double t_lo, t_hi;            /* tag span from t0, s */
    double period_s;
    double nxx[NX][NX], bx[NX];
    double nxg[NX][NG];
    double y[NX][NG], z[NX], c[NX][NX];
    /* its share of the global sums (lower triangle), cost and editing */
    double ngg[NG][NG], bg[NG], chi2, edit_cost;
    double nsum2[SC_CAMP_MAX_RADARS][3], nmax[SC_CAMP_MAX_RADARS][3];
    int nused[SC_CAMP_MAX_RADARS][3], nedit[SC_CAMP_MAX_RADARS][3];
    const sc_camp_lin *lin;       /* kept: its cached linearisation */
    uint64_t key;                 /* digest of its passes */
    int fm_ready;                 /* fm initialised over its span */
} cl_work;

/* per pass, before clustering */
typedef struct {
    sc_epoch t_first, t_mid;
    double period_s;              /* from its initial orbit, 0 = none */
    double max_el_rad;
    uint64_t key;                 /* its digest (the cache) */
} pass_info;

typedef struct {
    cl_work *cl;                  /* [n_pass + 1]: the last is a scratch slot */
    pass_info *pi;                /* [n_pass] */
    double *xp, *xt, *dx;         /* [(n_pass + 1) * NX]: current, trial,
                                     step of every cluster state */
    int *ids;                     /* [n_pass + 1]: 0, 1, 2, ... (cluster
                                     slot lists) */
    sc_traj_node *nodes;
    int cap;
    double (*iq)[6], (*gq)[6];    /* [cap]: the along-track partials' table */
    /* the global system over every term of every radar */
    double ngg[NG][NG], bg[NG];
    double chi2;                  /* of the used points (and priors) */
    double edit_cost;             /* thr^2 per edited point */
} camp_ws;

static size_t
align_up(size_t n)
{
    return (n + 63u) & ~(size_t)63u;
}

static int
nodes_needed(const sc_camp_config *c, const sc_camp_pass *passes, int n_pass)
{
    /* a cluster spans at most link_window_revs revolutions of <= 4 h (a
     * satellite a radar tracks is below ~6000 km) plus its last pass; one
     * node per max step (60 s by default), a margin, twice for drag */
    double longest = 0.0, win, step;
    int j;
    for (j = 0; j < n_pass; j++) {
        double d = sc_time_diff(passes[j].obs[passes[j].n - 1].t, passes[j].obs[0].t);
        if (d > longest)
            longest = d;
    }
    win = (c->link_window_revs > 0.0 ? c->link_window_revs : 0.0) * 4.0 * 3600.0;
    step = c->prop.max_step_s > 1.0 ? c->prop.max_step_s : 1.0;
    if (step > 60.0)
        step = 60.0;
    return 2 * (int)((win + longest + 600.0) / step * 1.3 + 200.0);
}

size_t
sc_camp_work_size(const sc_camp_config *c, const sc_camp_pass *passes, int n_pass,
                  int n_radar)
{
    size_t s = 0;
    int j;
    if (!c || !passes || n_pass < 1 || n_radar < 1 || n_radar > SC_CAMP_MAX_RADARS)
        return 0;
    for (j = 0; j < n_pass; j++)
        if (!passes[j].obs || passes[j].n < 1)
            return 0;
    s += align_up(sizeof(camp_ws));
    s += align_up((size_t)(n_pass + 1) * sizeof(cl_work));
    s += align_up((size_t)n_pass * sizeof(pass_info));
    s += 3 * align_up((size_t)(n_pass + 1) * NX * sizeof(double));
    s += align_up((size_t)n_pass * sizeof(sc_camp_cluster));
    s += align_up((size_t)n_pass * sizeof(sc_camp_pass_stat));
    s += align_up((size_t)n_pass * sizeof(int));
    s += align_up((size_t)(n_pass + 1) * sizeof(int));
    s += align_up((size_t)nodes_needed(c, passes, n_pass) * sizeof(sc_traj_node));
    s += 2 * align_up((size_t)nodes_needed(c, passes, n_pass) * 6 * sizeof(double));
    return s + 64;
}

static void *
take(unsigned char **p, size_t n)
{
    void *r = *p;
    *p += align_up(n);
    return r;
}

/* ------------------------------------------------------------------------ */
/* the solve context: a set of clusters, an estimated subset of globals */

typedef struct {
    const sc_camp_config *c;
    const sc_camp_radar *rd;
    int n_radar;
    const sc_camp_pass *ps;
    int n_pass;
    camp_ws *ws;
    int ngf;                      /* n_radar * CT */
    /* the clusters of this solve: indices into ws->cl */
    const int *cls;
    int n_cls;
    /* globals: est[i] 1 when gi estimated; e2g[] the estimated ones */
    int est[NG], ne, e2g[NG];
    double g[NG], gt[NG], dg[NG]; /* current, trial, step (all ngf) */
    /* per pass statistics: into stat[pass] or, when scratch, all in one */
    sc_camp_pass_stat *stat;
    sc_camp_pass_stat scratch;
    int use_scratch;
    double thr[SC_CAMP_MAX_RADARS][3]; /* normalised editing thresholds */
    double nsum2[SC_CAMP_MAX_RADARS][3], nmax[SC_CAMP_MAX_RADARS][3];
    int nused[SC_CAMP_MAX_RADARS][3], nedit[SC_CAMP_MAX_RADARS][3];
    int edit;                     /* editing rounds allowed */
    /* the last solve's reduced system */
    double s[NG][NG], e[NG], cb[NG][NG];
    double rcond_g, rcond_cl;
} camp_ctx;

static double *
xstate(const camp_ctx *x, double *base, int slot)
{
    (void)x;
    return base + (size_t)slot * NX;
}

/* ------------------------------------------------------------------------ */
/* evaluation */

typedef struct {
    sc_traj tr, tr_b;
    double db;
    int quad;                     /* 1: the 7th partials from the STM
                                     (along_table), else tr_b */
    double (*iq)[6], (*gq)[6];    /* at tr's nodes: the integral, integrand */
    double i0[6];
} cl_traj;
/* ------------------------------------------------------------------------ */
/* the along-track acceleration's partials from the STM */

/* y = M^-1 b for a 6x6 M (Gaussian elimination, partial pivoting) */
static int
solve6(double m_in[6][6], const double b[6], double y[6])
{
    double m[6][6], v[6];
    int i, j, k;
    memcpy(m, m_in, sizeof(m));
    memcpy(v, b, sizeof(v));
    for (k = 0; k < 6; k++) {
        int p = k;
        for (i = k + 1; i < 6; i++)
            if (fabs(m[i][k]) > fabs(m[p][k]))
                p = i;
        if (!(fabs(m[p][k]) > 0.0))
            return SC_ESINGULAR;
        if (p != k) {
            double t;
            for (j = 0; j < 6; j++)
                t = m[k][j], m[k][j] = m[p][j], m[p][j] = t;
            t = v[k], v[k] = v[p], v[p] = t;
        }
        for (i = k + 1; i < 6; i++) {
            double f = m[i][k] / m[k][k];
            for (j = k; j < 6; j++)
                m[i][j] -= f * m[k][j];
            v[i] -= f * v[k];
        }
    }
    for (i = 5; i >= 0; i--) {
        double s = v[i];
        for (j = i + 1; j < 6; j++)
            s -= m[i][j] * y[j];
        y[i] = s / m[i][i];
    }
    return SC_OK;
}

/* the integrand Phi(t)^-1 [0; u(t)] from a state and its STM (u the unit
 * velocity: the direction the constant acceleration acts in) */
static int
along_g(const double xs[6], double phi[6][6], double g[6])
{
    double b[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double vn = sqrt(xs[3] * xs[3] + xs[4] * xs[4] + xs[5] * xs[5]);
    int i;
    if (!(vn > 0.0))
        return SC_EDOMAIN;
    for (i = 0; i < 3; i++)
        b[3 + i] = xs[3 + i] / vn;
    return solve6(phi, b, g);
}

/* the integral of the integrand from the bracket node at or below t to t
 * (Simpson, the midpoint from the trajectory) plus the table's value at
 * that node */
static int
along_int(const cl_traj *ct, double t, double out[6])
{
    const sc_traj *tr = &ct->tr;
    int lo = 0, hi = tr->n - 1, i, st;
    double xs[6], phi[6][6], gm[6], gt[6], h;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (tr->node[mid].t_s <= t)
            lo = mid;
        else
            hi = mid;
    }
    h = t - tr->node[lo].t_s;
    if ((st = sc_traj_eval(tr, tr->node[lo].t_s + 0.5 * h, xs, phi)) < 0 ||
        (st = along_g(xs, phi, gm)) < 0 || (st = sc_traj_eval(tr, t, xs, phi)) < 0 ||
        (st = along_g(xs, phi, gt)) < 0)
        return st;
    for (i = 0; i < 6; i++)
        out[i] = ct->iq[lo][i] + h / 6.0 * (ct->gq[lo][i] + 4.0 * gm[i] + gt[i]);
    return SC_OK;
}

/*
 * The sensitivity of the state to a constant along-track acceleration p,
 *   S(t) = dx(t)/dp = Phi(t) int_0^t Phi(tau)^-1 [0; u(tau)] dtau,
 * (the variational equation dS/dt = A S + [0; u], S(0) = 0, whose A the
 * STM already carries, p's own velocity dependence included): the
 * integral tabulated at the trajectory's nodes by Simpson's rule on each
 * node interval (<= 60 s of a ~6000 s orbit: ~1e-7 relative), here its
 * table and its value at 0.
 */
static int
along_table(cl_traj *ct, double (*iq)[6], double (*gq)[6])
{
    const sc_traj *tr = &ct->tr;
    int k, i, st;
    ct->iq = iq;
    ct->gq = gq;
    if (tr->n < 2)
        return SC_ENODATA;
    for (k = 0; k < tr->n; k++)
        if ((st = along_g(tr->node[k].x, tr->node[k].phi, gq[k])) < 0)
            return st;
    memset(iq[0], 0, sizeof(iq[0]));
    for (k = 1; k < tr->n; k++) {
        double ta = tr->node[k - 1].t_s, tb = tr->node[k].t_s, xs[6], phi[6][6], gm[6];
        if ((st = sc_traj_eval(tr, 0.5 * (ta + tb), xs, phi)) < 0 ||
            (st = along_g(xs, phi, gm)) < 0)
            return st;
        for (i = 0; i < 6; i++)
            iq[k][i] = iq[k - 1][i] + (tb - ta) / 6.0 * (gq[k - 1][i] + 4.0 * gm[i] + gq[k][i]);
    }
    return along_int(ct, 0.0, ct->i0);
}

/* dx(t_b)/dp from the table: Phi(t_b) (I(t_b) - I(0)) */
static int
along_partial(const cl_traj *ct, double t_b, double s[6])
{
    double xs[6], phi[6][6], it[6];
    int i, j, st;
    if ((st = along_int(ct, t_b, it)) < 0 || (st = sc_traj_eval(&ct->tr, t_b, xs, phi)) < 0)
        return st;
    for (i = 0; i < 6; i++)
        it[i] -= ct->i0[i];
    for (i = 0; i < 6; i++) {
        s[i] = 0.0;
        for (j = 0; j < 6; j++)
            s[i] += phi[i][j] * it[j];
    }
    return SC_OK;
}



/* the force model plus an empirical constant along-track acceleration
 * at (m/s^2) along the inertial velocity, with its partials */
typedef struct {
    const sc_force_model *fm;
    double at;
} emp_ctx;

static int
emp_accel(void *ctx, double t_s, const double r[3], const double v[3], double a[3],
          double dadr[3][3], double dadv[3][3])
{
    const emp_ctx *e = ctx;
    double vn, u[3];
    int i, j, st = sc_force_accel(e->fm, t_s, r, v, a, dadr, dadv);
    if (st < 0 || e->at == 0.0 || !v)
        return st;
    vn = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(vn > 0.0))
        return SC_EDOMAIN;
    for (i = 0; i < 3; i++)
        u[i] = v[i] / vn;
    for (i = 0; i < 3; i++) {
        a[i] += e->at * u[i];
        if (dadv)
            for (j = 0; j < 3; j++)
                dadv[i][j] += e->at * ((i == j) - u[i] * u[j]) / vn;
    }
    return st;
}

static int cluster_force(const camp_ctx *x, int slot, const char **why);

static int
propagate_cluster(const camp_ctx *x, int slot, const double *xs, int want_stm, cl_traj *ct)
{
    const sc_camp_config *c = x->c;
    cl_work *w = &x->ws->cl[slot];
    double pad = 1.0, lo, hi;
    sc_accel_fn f = c->prop.method == SC_PROP_TWO_BODY ? NULL : sc_force_accel_cb;
    const char *why = "";
    int q, st;
    if ((st = cluster_force(x, slot, &why)) < 0)
        return st;
    for (q = 0; q < x->n_radar; q++)
        if (1.0 + fabs(x->g[q * CT + SC_CT_DT]) > pad)
            pad = 1.0 + fabs(x->g[q * CT + SC_CT_DT]);
    lo = w->t_lo - pad < 0.0 ? w->t_lo - pad : 0.0;
    hi = w->t_hi + pad > 0.0 ? w->t_hi + pad : 0.0;
    if (w->nx == 6) {
        sc_prop_config pc = c->prop;
        pc.with_stm = pc.with_stm && want_stm;
        if (sc_traj_init(&ct->tr, x->ws->nodes, x->ws->cap) < 0)
            return SC_EINVAL;
        return sc_propagate(&pc, f, &w->fm, xs, 0.0, lo, hi, &ct->tr);
    } else if (c->cluster_extra == SC_CAMP_EXTRA_ALONG && c->extra_partials == SC_CAMP_PARTIALS_STM
               && c->prop.with_stm) {
        /* the along-track acceleration: its partials from the STM */
        sc_force_model fm = w->fm;
        emp_ctx e;
        e.fm = &fm;
        e.at = xs[6];
        ct->quad = 0;
        if (sc_traj_init(&ct->tr, x->ws->nodes, x->ws->cap) < 0)
            return SC_EINVAL;
        st = sc_propagate(&c->prop, emp_accel, &e, xs, 0.0, lo, hi, &ct->tr);
        if (st < 0 || !want_stm)
            return st;
        ct->quad = 1;
        return along_table(ct, x->ws->iq, x->ws->gq);
    } else {
        /* the 7th parameter enters the acceleration linearly: a forward
         * difference of the trajectory gives its partials to the
         * second-order coupling of the tiny step with the orbit change */
        sc_force_model fm = w->fm;
        sc_prop_config pc = c->prop;
        emp_ctx e;
        double p7 = xs[6];
        ct->quad = 0;
        if (sc_traj_init(&ct->tr, x->ws->nodes, x->ws->cap / 2) < 0 ||
            sc_traj_init(&ct->tr_b, x->ws->nodes + x->ws->cap / 2,
                         x->ws->cap - x->ws->cap / 2) < 0)
            return SC_EINVAL;
        e.fm = &fm;
        e.at = 0.0;
        pc.with_stm = pc.with_stm && want_stm;
        if (c->cluster_extra == SC_CAMP_EXTRA_DRAG) {
            ct->db = fmax(fabs(p7) * c->drag_db_rel, 1e-6);
            fm.drag_b_m2_kg = p7;
        } else {
            ct->db = 1e-9;
            e.at = p7;
        }
        st = sc_propagate(&pc, emp_accel, &e, xs, 0.0, lo, hi, &ct->tr);
        if (st < 0 || !want_stm)
            return st;
        if (c->cluster_extra == SC_CAMP_EXTRA_DRAG)
            fm.drag_b_m2_kg = p7 + ct->db;
        else
            e.at = p7 + ct->db;
        pc.with_stm = 0;
        return sc_propagate(&pc, emp_accel, &e, xs, 0.0, lo, hi, &ct->tr_b);
    }
}

static int
missing(const sc_obs *o, int i)
{
    return i == 0 ? (o->flags & SC_OBS_NO_RANGE) != 0 : (o->flags & SC_OBS_NO_ANGLES) != 0;
}

/* 1 / cos E above which an angle row is not used (E beyond ~89.4 deg:
 * sec E and tan E of the pointing terms unbounded at the zenith) */
#define SEC_E_MAX 100.0

static void
add_row(cl_work *w, int q, const double h[NX], const double d[CT], double r, double wt)
{
    int nx = w->nx, a, b, i, j, g0 = q * CT;
    double wh[NX], wd[CT];
    for (a = 0; a < nx; a++)
        wh[a] = wt * h[a];
    for (i = 0; i < CT; i++)
        wd[i] = wt * d[i];
    for (a = 0; a < nx; a++) {
        for (b = 0; b <= a; b++)
            w->nxx[a][b] += wh[a] * h[b];
        for (i = 0; i < CT; i++)
            if (d[i] != 0.0)
                w->nxg[a][g0 + i] += wh[a] * d[i];
        w->bx[a] += wh[a] * r;
    }
    for (i = 0; i < CT; i++) {
        if (d[i] == 0.0)
            continue;
        for (j = 0; j <= i; j++)
            if (d[j] != 0.0)
                w->ngg[g0 + i][g0 + j] += wd[i] * d[j];
        w->bg[g0 + i] += wd[i] * r;
    }
    w->chi2 += wt * r * r;
}

static int
eval_pass(camp_ctx *x, int slot, const double *g, int pidx, const cl_traj *ct)
{
    const sc_camp_pass *p = &x->ps[pidx];
    const sc_camp_radar *rd = &x->rd[p->radar];
    cl_work *w = &x->ws->cl[slot];
    sc_camp_pass_stat *s = x->use_scratch ? &x->scratch : &x->stat[pidx];
    const double *gq = g + p->radar * CT;
    int q = p->radar, j, i, k, st;
    double one_rs = 1.0 + gq[SC_CT_RS];
    for (j = 0; j < p->n; j++) {
        const sc_obs *o = &p->obs[j];
        const double *refr = p->refr ? p->refr[j] : NULL;
        double tt = sc_time_diff(o->t, w->fr.t0) - gq[SC_CT_DT], d[3][CT], hx[3][NX];
        double model[3], r[3], sig[3];
        sc_obs_pred pr;
        st = sc_obs_predict(&x->c->obs, rd->st, &w->fr, &ct->tr, tt, SC_OBS_WANT_PARTIALS,
                            &pr);
        if (st < 0)
            return st;
        sc_camp_partials(o->az_rad, o->el_rad, pr.range_m, pr.rate, refr, d);
        for (i = 0; i < 3; i++) {
            model[i] = (i == 0 ? pr.range_m : i == 1 ? pr.az_rad : pr.el_rad);
            for (k = 0; k < CT; k++)
                if (k != SC_CT_DT && k != SC_CT_RS)
                    model[i] += d[i][k] * gq[k];
            for (k = 0; k < 6; k++)
                hx[i][k] = pr.dh_dx0[i][k];
        }
        /* range: (1 + RS) R_true + R0 + KR dR; its state and dT partials
         * carry the scale */
        model[0] = one_rs * pr.range_m + gq[SC_CT_R0] + d[0][SC_CT_KR] * gq[SC_CT_KR];
        if (p->refr_de) {
            /* the refraction was removed at E - e0_prep, the model's
             * apparent elevation is E - bE: the first-order difference,
             * through the elevation terms */
            static const int et[4] = {SC_CT_IE, SC_CT_TN, SC_CT_TE, SC_CT_TF};
            double be = 0.0, dd = p->refr_de[j][0], db = p->refr_de[j][1], de[4];
            for (k = 0; k < 4; k++) {
                de[k] = d[2][et[k]];
                be += de[k] * gq[et[k]];
            }
            model[0] -= dd * (be - p->e0_prep);
            model[2] -= db * (be - p->e0_prep);
            for (k = 0; k < 4; k++) {
                d[0][et[k]] -= dd * de[k];
                d[2][et[k]] -= db * de[k];
            }
        }
        for (k = 0; k < 6; k++)
            hx[0][k] *= one_rs;
        d[0][SC_CT_DT] *= one_rs;
        if (w->nx == 7 && ct->quad) {
            double sp[6];
            if ((st = along_partial(ct, pr.t_bounce_s, sp)) < 0)
                return st;
            for (i = 0; i < 3; i++) {
                hx[i][6] = 0.0;
                for (k = 0; k < 6; k++)
                    hx[i][6] += pr.dh_dxb[i][k] * sp[k];
            }
            hx[0][6] *= one_rs;
        } else if (w->nx == 7) {
            double x1[6], x2[6];
            st = sc_traj_eval(&ct->tr, pr.t_bounce_s, x1, NULL);
            if (st >= 0)
                st = sc_traj_eval(&ct->tr_b, pr.t_bounce_s, x2, NULL);
            if (st < 0)
                return st;
            for (i = 0; i < 3; i++) {
                hx[i][6] = 0.0;
                for (k = 0; k < 6; k++)
                    hx[i][6] += pr.dh_dxb[i][k] * (x2[k] - x1[k]) / ct->db;
            }
            hx[0][6] *= one_rs;
        }
        r[0] = o->range_m - model[0];
        r[1] = sc_wrap_pi(o->az_rad - model[1]);
        r[2] = o->el_rad - model[2];
        for (i = 0; i < 3; i++)
            sig[i] = p->sigma ? p->sigma[j][i] : rd->sigma[i];
        for (i = 0; i < 3; i++) {
            double nr;
            if (missing(o, i))
                continue;
            if (!isfinite(r[i]) || !(sig[i] > 0.0))
                return SC_EINVAL;
            nr = r[i] / sig[i];
            if ((i > 0 && fabs(d[1][SC_CT_CA]) > SEC_E_MAX) || fabs(nr) > x->thr[q][i]) {
                w->nedit[q][i]++;
                s->n_edited[i]++;
                /* the cost is continuous across the threshold (a
                 * truncated quadratic, as sc_estimate's): an edited
                 * point costs thr^2, so a step that moves a point across
                 * it does not jump the cost */
                if (fabs(nr) > x->thr[q][i])
                    w->edit_cost += x->thr[q][i] * x->thr[q][i];
                continue;
            }
            add_row(w, q, hx[i], d[i], r[i], 1.0 / (sig[i] * sig[i]));
            w->nsum2[q][i] += nr * nr;
            if (fabs(nr) > w->nmax[q][i])
                w->nmax[q][i] = fabs(nr);
            w->nused[q][i]++;
            s->n_used[i]++;
            s->rms[i] += r[i] * r[i];
            s->mean[i] += r[i];
            s->chi2 += nr * nr;
        }
    }
    return SC_OK;
}

static void
clear_share(cl_work *w)
{
    memset(w->nxx, 0, sizeof(w->nxx));
    memset(w->nxg, 0, sizeof(w->nxg));
    memset(w->bx, 0, sizeof(w->bx));
    memset(w->ngg, 0, sizeof(w->ngg));
    memset(w->bg, 0, sizeof(w->bg));
    w->chi2 = w->edit_cost = 0.0;
    memset(w->nsum2, 0, sizeof(w->nsum2));
    memset(w->nmax, 0, sizeof(w->nmax));
    memset(w->nused, 0, sizeof(w->nused));
    memset(w->nedit, 0, sizeof(w->nedit));
}

/* the global sums and editing statistics start again (the clusters'
 * shares are added by sum_share) */
static void
clear_totals(camp_ctx *x)
{
    camp_ws *ws = x->ws;
    memset(ws->ngg, 0, sizeof(ws->ngg));
    memset(ws->bg, 0, sizeof(ws->bg));
    ws->chi2 = 0.0;
    ws->edit_cost = 0.0;
    memset(x->nsum2, 0, sizeof(x->nsum2));
    memset(x->nmax, 0, sizeof(x->nmax));
    memset(x->nused, 0, sizeof(x->nused));
    memset(x->nedit, 0, sizeof(x->nedit));
}

/* add a cluster's share to the totals */
static void
sum_share(camp_ctx *x, const cl_work *w)
{
    camp_ws *ws = x->ws;
    int i, j, q;
    for (i = 0; i < x->ngf; i++) {
        for (j = 0; j <= i; j++)
            ws->ngg[i][j] += w->ngg[i][j];
        ws->bg[i] += w->bg[i];
    }
    ws->chi2 += w->chi2;
    ws->edit_cost += w->edit_cost;
    for (q = 0; q < x->n_radar; q++)
        for (i = 0; i < 3; i++) {
            x->nsum2[q][i] += w->nsum2[q][i];
            x->nmax[q][i] = fmax(x->nmax[q][i], w->nmax[q][i]);
            x->nused[q][i] += w->nused[q][i];
            x->nedit[q][i] += w->nedit[q][i];
        }
}

/* the upper triangle of the global sums from the lower */
static void
mirror_totals(camp_ctx *x)
{
    int i, j;
    for (i = 0; i < x->ngf; i++)
        for (j = 0; j < i; j++)
            x->ws->ngg[j][i] = x->ws->ngg[i][j];
}

/* the totals again from every cluster's share (after the link gate's
 * single-pass fits used the shared sums) */
static void
resum(camp_ctx *x)
{
    int k;
    clear_totals(x);
    for (k = 0; k < x->n_cls; k++)
        sum_share(x, &x->ws->cl[x->cls[k]]);
    mirror_totals(x);
}

/*
 * A kept cluster's share at (xs, g) from its cached linearisation at
 * (x*, g*): with d = (xs - x*, g - g*) and N, b*, chi2* its blocks there,
 *   b(d) = b* - N d,   chi2(d) = chi2* - 2 b*'d + d'N d = chi2* - (b* + b(d))'d
 * (the residuals linear in d); the normals N unchanged, its editing and
 * pass statistics those of its point.
 */
static void
share_from_cache(camp_ctx *x, cl_work *w, const double *xs, const double *g)
{
    const sc_camp_lin *l = w->lin;
    double dx[NX], dg[NG], c2;
    int nx = w->nx, ngf = x->ngf, a, b, i, j;
    for (a = 0; a < nx; a++)
        dx[a] = xs[a] - l->x[a];
    for (i = 0; i < ngf; i++)
        dg[i] = g[i] - l->g[i];
    memcpy(w->nxx, l->nxx, sizeof(w->nxx));
    memcpy(w->nxg, l->nxg, sizeof(w->nxg));
    memcpy(w->ngg, l->ngg, sizeof(w->ngg));
    c2 = l->chi2;
    for (a = 0; a < nx; a++) {
        double v = l->bx[a];
        for (b = 0; b < nx; b++)
            v -= (b <= a ? l->nxx[a][b] : l->nxx[b][a]) * dx[b];
        for (i = 0; i < ngf; i++)
            v -= l->nxg[a][i] * dg[i];
        w->bx[a] = v;
        c2 -= (l->bx[a] + v) * dx[a];
    }
    for (i = 0; i < ngf; i++) {
        double v = l->bg[i];
        for (a = 0; a < nx; a++)
            v -= l->nxg[a][i] * dx[a];
        for (j = 0; j < ngf; j++)
            v -= (j <= i ? l->ngg[i][j] : l->ngg[j][i]) * dg[j];
        w->bg[i] = v;
        c2 -= (l->bg[i] + v) * dg[i];
    }
    w->chi2 = c2;
    w->edit_cost = l->edit_cost;
    memcpy(w->nsum2, l->nsum2, sizeof(w->nsum2));
    memcpy(w->nmax, l->nmax, sizeof(w->nmax));
    memcpy(w->nused, l->nused, sizeof(w->nused));
    memcpy(w->nedit, l->nedit, sizeof(w->nedit));
    for (j = 0; j < w->np && j < SC_CAMP_LIN_MAX_PASS; j++) {
        sc_camp_pass_stat *s = &x->stat[w->plist[j]];
        int cl = s->cluster;
        *s = l->pass[j];
        s->cluster = cl;
    }
}

static void
reset_sums(camp_ctx *x)
{
    camp_ws *ws = x->ws;
    int k, j;
    clear_totals(x);
    for (k = 0; k < x->n_cls; k++) {
        cl_work *w = &ws->cl[x->cls[k]];
        clear_share(w);
        for (j = 0; j < w->np && !x->use_scratch; j++) {
            sc_camp_pass_stat *s = &x->stat[w->plist[j]];
            int cl = s->cluster;
            double ca = s->chi2_alone, me = s->max_el_rad;
            memset(s, 0, sizeof(*s));
            s->cluster = cl;
            s->chi2_alone = ca;
            s->max_el_rad = me;
        }
    }
    memset(&x->scratch, 0, sizeof(x->scratch));
}

/* prior of an estimated global: its weight, 0 for none */
static double
prior_w(const camp_ctx *x, int gi)
{
    double s = x->rd[gi / CT].prior_sigma[gi % CT];
    return s > 0.0 ? 1.0 / (s * s) : 0.0;
}

/* the cost at the current sums: data, edited points, priors of the
 * estimated globals at g */
static double
total_cost(const camp_ctx *x, const double *g)
{
    double cost = x->ws->chi2 + x->ws->edit_cost;
    int i;
    for (i = 0; i < x->ngf; i++) {
        double pw = x->est[i] ? prior_w(x, i) : 0.0, dv;
        if (pw > 0.0) {
            dv = x->rd[i / CT].value[i % CT] - g[i];
            cost += pw * dv * dv;
        }
    }
    return cost;
}

/* normals and cost (data + priors) at (xs of every cluster, g) */
static int
evaluate(camp_ctx *x, double *xbase, const double *g, double *cost)
{
    camp_ws *ws = x->ws;
    int k, j, st;
    double gl[NG];
    memcpy(gl, g, sizeof(gl));
    reset_sums(x);
    for (k = 0; k < x->n_cls; k++) {
        int slot = x->cls[k];
        cl_work *w = &ws->cl[slot];
        const double *xs = xstate(x, xbase, slot);
        cl_traj ct;
        /* the propagation pad looks at the trial's dT */
        double gkeep[NG];
        if (w->lin) {
            share_from_cache(x, w, xs, gl);
            sum_share(x, w);
            continue;
        }
        memcpy(gkeep, x->g, sizeof(gkeep));
        memcpy(x->g, gl, sizeof(gl));
        st = propagate_cluster(x, slot, xs, 1, &ct);
        memcpy(x->g, gkeep, sizeof(gkeep));
        if (st < 0)
            return st;
        for (j = 0; j < w->np; j++)
            if ((st = eval_pass(x, slot, gl, w->plist[j], &ct)) < 0)
                return st;
        if (w->nx == 7 && x->c->cluster_extra == SC_CAMP_EXTRA_ALONG &&
            x->c->along_prior_m_s2 > 0.0) {
            /* the along-track acceleration's prior: 0 +- along_prior */
            double wb = 1.0 / (x->c->along_prior_m_s2 * x->c->along_prior_m_s2);
            w->nxx[6][6] += wb;
            w->bx[6] -= wb * xs[6];
            w->chi2 += wb * xs[6] * xs[6];
        } else if (w->nx == 7 && x->c->drag_prior_rel > 0.0 && w->fm.drag_b_m2_kg > 0.0) {
            /* the drag scale's prior: B0 (the template's) +- drag_prior_rel B0 */
            double sb = x->c->drag_prior_rel * w->fm.drag_b_m2_kg, wb = 1.0 / (sb * sb);
            double db = w->fm.drag_b_m2_kg - xs[6];
            w->nxx[6][6] += wb;
            w->bx[6] += wb * db;
            w->chi2 += wb * db * db;
        }
        sum_share(x, w);
    }
    mirror_totals(x);
    *cost = total_cost(x, gl);
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* the block-eliminated solve */

/* eliminate cluster slot into s (all ngf globals), e */
static int
eliminate(camp_ctx *x, int slot, double lambda, double s[][NG], double e[])
{
    cl_work *w = &x->ws->cl[slot];
    int nx = w->nx, ngf = x->ngf, a, b, i, st;
    double m[NX][NX];
    sc_chol ch;
    for (a = 0; a < nx; a++)
        for (b = 0; b <= a; b++)
            m[a][b] = m[b][a] = w->nxx[a][b];
    st = sc_chol_factor(&ch, &m[0][0], NX, nx, lambda);
    if (st < 0)
        return st;
    if (ch.rcond < x->rcond_cl)
        x->rcond_cl = ch.rcond;
    if (ch.rcond < x->c->rcond_min)
        return SC_ESINGULAR;
    for (i = 0; i < ngf; i++) {
        double col[NX];
        for (a = 0; a < nx; a++)
            col[a] = w->nxg[a][i];
        sc_chol_solve(&ch, col);
        for (a = 0; a < nx; a++)
            w->y[a][i] = col[a];
    }
    for (a = 0; a < nx; a++)
        w->z[a] = w->bx[a];
    sc_chol_solve(&ch, w->z);
    {
        double inv[NX][NX];
        sc_chol_inverse(&ch, &inv[0][0], NX);
        for (a = 0; a < nx; a++)
            for (b = 0; b < nx; b++)
                w->c[a][b] = inv[a][b];
    }
    for (i = 0; i < ngf; i++) {
        for (b = 0; b < ngf; b++) {
            double v = 0.0;
            for (a = 0; a < nx; a++)
                v += w->nxg[a][i] * w->y[a][b];
            s[i][b] -= v;
        }
        for (a = 0; a < nx; a++)
            e[i] -= w->nxg[a][i] * w->z[a];
    }
    return SC_OK;
}

/* the full reduced system over every global at the current normals (no
 * priors, undamped): for the gates and the consider covariance */
static int
reduced_full(camp_ctx *x, double s[][NG], double e[])
{
    int i, j, k, st;
    for (i = 0; i < x->ngf; i++) {
        for (j = 0; j < x->ngf; j++)
            s[i][j] = x->ws->ngg[i][j];
        e[i] = x->ws->bg[i];
    }
    for (k = 0; k < x->n_cls; k++)
        if ((st = eliminate(x, x->cls[k], 0.0, s, e)) < 0)
            return st;
    return SC_OK;
}

/*
 * Solve the damped system by blocks: dg (estimated globals), every
 * cluster's dx, the largest |step| / sigma.  x->s, e, cb keep the
 * estimated reduced system and its inverse (in the e2g order).
 */
static int
solve_blocks(camp_ctx *x, const double *g, double lambda, double *q)
{
    camp_ws *ws = x->ws;
    double sf[NG][NG], ef[NG], d0[NG], dge[NG], ratio = 0.0;
    int ne = x->ne, i, j, k, a, st;
    sc_chol ch;
    x->rcond_g = 1.0;
    x->rcond_cl = 1.0;
    for (i = 0; i < x->ngf; i++) {
        for (j = 0; j < x->ngf; j++)
            sf[i][j] = ws->ngg[i][j];
        ef[i] = ws->bg[i];
    }
    /* priors of estimated terms, then damping, before the elimination
     * (as multiarc.c) */
    for (i = 0; i < x->ngf; i++) {
        double pw = x->est[i] ? prior_w(x, i) : 0.0;
        if (pw > 0.0) {
            sf[i][i] += pw;
            ef[i] += pw * (x->rd[i / CT].value[i % CT] - g[i]);
        }
    }
    for (i = 0; i < x->ngf; i++) {
        sf[i][i] *= 1.0 + lambda;
        d0[i] = sf[i][i];
    }
    for (k = 0; k < x->n_cls; k++)
        if ((st = eliminate(x, x->cls[k], lambda, sf, ef)) < 0)
            return st;
    memset(x->dg, 0, sizeof(x->dg));
    for (i = 0; i < ne; i++) {
        for (j = 0; j < ne; j++)
            x->s[i][j] = sf[x->e2g[i]][x->e2g[j]];
        x->e[i] = ef[x->e2g[i]];
    }
    if (ne > 0) {
        double left = 1.0;
        for (i = 0; i < ne; i++)
            left = fmin(left, d0[x->e2g[i]] > 0.0 ? x->s[i][i] / d0[x->e2g[i]] : 0.0);
        x->rcond_g = left;
        if (!(left >= x->c->rcond_min))
            return SC_ESINGULAR;
        if ((st = sc_chol_factor(&ch, &x->s[0][0], NG, ne, 0.0)) < 0)
            return st;
        x->rcond_g = fmin(left, ch.rcond);
        if (ch.rcond < x->c->rcond_min)
            return SC_ESINGULAR;
        for (i = 0; i < ne; i++)
            dge[i] = x->e[i];
        sc_chol_solve(&ch, dge);
        sc_chol_inverse(&ch, &x->cb[0][0], NG);
        for (i = 0; i < ne; i++) {
            double sg = sqrt(x->cb[i][i]);
            x->dg[x->e2g[i]] = dge[i];
            ratio = fmax(ratio, sg > 0 ? fabs(dge[i]) / sg : INFINITY);
        }
    }
    for (k = 0; k < x->n_cls; k++) {
        int slot = x->cls[k];
        cl_work *w = &ws->cl[slot];
        double *dx = xstate(x, ws->dx, slot);
        for (a = 0; a < w->nx; a++) {
            double v = w->z[a], var = w->c[a][a];
            for (i = 0; i < ne; i++)
                v -= w->y[a][x->e2g[i]] * dge[i];
            for (i = 0; i < ne; i++)
                for (j = 0; j < ne; j++)
                    var += w->y[a][x->e2g[i]] * x->cb[i][j] * w->y[a][x->e2g[j]];
            dx[a] = v;
            ratio = fmax(ratio, var > 0 ? fabs(v) / sqrt(var) : INFINITY);
        }
    }
    *q = ratio;
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* the iteration: lm.c's callbacks */

static void
trial_point(camp_ctx *x)
{
    camp_ws *ws = x->ws;
    int k, a, i;
    for (k = 0; k < x->n_cls; k++) {
        int slot = x->cls[k];
        const double *xp = xstate(x, ws->xp, slot), *dx = xstate(x, ws->dx, slot);
        double *xt = xstate(x, ws->xt, slot);
        for (a = 0; a < NX; a++)
            xt[a] = a < ws->cl[slot].nx ? xp[a] + dx[a] : xp[a];
    }
    for (i = 0; i < NG; i++)
        x->gt[i] = x->g[i] + (i < x->ngf && x->est[i] ? x->dg[i] : 0.0);
}

static int
lm_step(sc_lm *lm, double *q, double *pred)
{
    camp_ctx *x = lm->ctx;
    (void)pred;
    return solve_blocks(x, x->g, lm->lambda, q);
}

static int
lm_trial(sc_lm *lm, double *cost)
{
    camp_ctx *x = lm->ctx;
    trial_point(x);
    return evaluate(x, x->ws->xt, x->gt, cost);
}

static void
lm_accept(sc_lm *lm)
{
    camp_ctx *x = lm->ctx;
    int k;
    for (k = 0; k < x->n_cls; k++) {
        int slot = x->cls[k];
        memcpy(xstate(x, x->ws->xp, slot), xstate(x, x->ws->xt, slot), NX * sizeof(double));
    }
    memcpy(x->g, x->gt, sizeof(x->g));
}

static int
lm_reject(sc_lm *lm)
{
    camp_ctx *x = lm->ctx;
    double cost;
    return evaluate(x, x->ws->xp, x->g, &cost);
}

static int
lm_reevaluate(sc_lm *lm)
{
    camp_ctx *x = lm->ctx;
    return evaluate(x, x->ws->xp, x->g, &lm->cost);
}

/* new normalised k-sigma thresholds; 1 if the edited set would change */
static int
update_thresholds(camp_ctx *x)
{
    int q, i, changed = 0;
    for (q = 0; q < x->n_radar; q++)
        for (i = 0; i < 3; i++) {
            double s = x->nused[q][i] ? sqrt(x->nsum2[q][i] / x->nused[q][i]) : 0.0, thr;
            if (s < 1.0)
                s = 1.0;
            thr = x->c->edit_k * s;
            if (x->nmax[q][i] > thr ||
                (x->nedit[q][i] > 0 && fabs(thr - x->thr[q][i]) > 1e-3 * thr))
                changed = 1;
            x->thr[q][i] = thr;
        }
    return changed;
}

static int
lm_edit(sc_lm *lm)
{
    camp_ctx *x = lm->ctx;
    return x->edit && x->c->edit_k > 0 && update_thresholds(x);
}

static const sc_lm_ops camp_lm_ops = {
    lm_step, lm_trial, lm_accept, lm_reject, NULL, NULL, lm_edit, NULL, lm_reevaluate, NULL
};

static void
set_estimated(camp_ctx *x, const int *est)
{
    int i;
    x->ne = 0;
    for (i = 0; i < NG; i++) {
        x->est[i] = i < x->ngf && est[i];
        if (x->est[i])
            x->e2g[x->ne++] = i;
    }
}

/* run the LM from the current point (fresh: the sums are already
 * there); normals at the end are the solution's, x->s/cb its undamped
 * reduced system */
static int
run_lm(camp_ctx *x, int fresh, int *iterations, int *converged)
{
    sc_lm lm;
    double q;
    int st;
    memset(&lm, 0, sizeof(lm));
    lm.ops = &camp_lm_ops;
    lm.ctx = x;
    lm.conv_tol = x->c->conv_tol;
    lm.max_iter = x->c->max_iter;
    if (fresh)
        lm.cost = total_cost(x, x->g);
    else if ((st = evaluate(x, x->ws->xp, x->g, &lm.cost)) < 0)
        return st;
    st = sc_lm_run(&lm);
    *iterations += lm.iterations;
    *converged = lm.converged;
    if (st < 0 && st != SC_ENOCONV)
        return st;
    {
        int s2 = solve_blocks(x, x->g, 0.0, &q);
        if (s2 < 0)
            return s2;
    }
    if (st < 0)
        return st;
    return lm.converged ? SC_OK : SC_ENOCONV;
}

/* ------------------------------------------------------------------------ */
/* clusters */

static int
frame_at(const sc_camp_config *c, sc_epoch t0, double lo, double hi, sc_iframe *fr)
{
    double dut1 = 0.0, xp = 0.0, yp = 0.0;
    int st;
    if (c->eop && (st = c->eop(c->eop_ctx, t0, &dut1, &xp, &yp)) < 0)
        return st;
    st = sc_iframe_init(fr, c->lt, t0, dut1, xp, yp, (sc_iframe_model)c->frame_model, lo, hi);
    return st < 0 ? st : SC_OK;
}

static sc_epoch
mid_of(const sc_camp_pass *p)
{
    double h = 0.5 * sc_time_diff(p->obs[p->n - 1].t, p->obs[0].t);
    return sc_time_add(p->obs[0].t, h);
}

static double
period_of(const double x[6], double gm)
{
    double r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    double v2 = x[3] * x[3] + x[4] * x[4] + x[5] * x[5];
    double inv_a = 2.0 / r - v2 / gm;
    return inv_a > 0.0 ? SC_2PI * sqrt(1.0 / (inv_a * inv_a * inv_a) / gm) : 0.0;
}

static double
gm_of(const sc_camp_config *c)
{
    if (c->prop.method == SC_PROP_TWO_BODY || !c->force)
        return c->prop.gm_m3_s2 > 0.0 ? c->prop.gm_m3_s2 : SC_WGS84_GM_M3_S2;
    if (c->force->kind == SC_GRAV_FIELD && c->force->field)
        return c->force->field->gm_m3_s2;
    return c->force->gm_m3_s2;
}

/* set a cluster slot up: frame at the mid-time of its first pass over its
 * span, force model, sizes */
static int
cluster_setup(const camp_ctx *x, int slot, const int *plist, int np, int ref, int want_drag,
              const char **why)
{
    const sc_camp_config *c = x->c;
    cl_work *w = &x->ws->cl[slot];
    sc_epoch t0 = mid_of(&x->ps[plist[ref]]);
    double lo = INFINITY, hi = -INFINITY, pad = 60.0;
    int j, st;
    for (j = 0; j < np; j++) {
        const sc_camp_pass *p = &x->ps[plist[j]];
        lo = fmin(lo, sc_time_diff(p->obs[0].t, t0));
        hi = fmax(hi, sc_time_diff(p->obs[p->n - 1].t, t0));
    }
    w->plist = plist;
    w->np = np;
    w->ref = ref;
    w->lin = NULL;
    w->target = x->ps[plist[0]].target;
    w->t_lo = lo;
    w->t_hi = hi;
    if ((st = frame_at(c, t0, fmin(lo - pad, 0.0), fmax(hi + pad, 0.0), &w->fr)) < 0)
        return *why = "the frame of a cluster cannot be set up (EOP or leap table)", st;
    w->nx = want_drag ? 7 : 6;
    w->fm_ready = 0;
    return SC_OK;
}

/* the force model of a set-up slot over its span (a kept cluster never
 * propagates and goes without) */
static int
cluster_force(const camp_ctx *x, int slot, const char **why)
{
    const sc_camp_config *c = x->c;
    cl_work *w = &x->ws->cl[slot];
    int st;
    if (w->fm_ready)
        return SC_OK;
    if (c->force) {
        w->fm = *c->force;
        w->fm.frame = &w->fr;
        st = sc_force_init(&w->fm, fmin(w->t_lo - 60.0, 0.0), fmax(w->t_hi + 60.0, 0.0));
        if (st < 0)
            return *why = "the force model of a cluster cannot be initialised", st;
    } else {
        memset(&w->fm, 0, sizeof(w->fm));
    }
    w->fm_ready = 1;
    return SC_OK;
}

/* both: a slot ready to propagate */
static int
cluster_setup_full(const camp_ctx *x, int slot, const int *plist, int np, int ref,
                   int want_drag, const char **why)
{
    int st = cluster_setup(x, slot, plist, np, ref, want_drag, why);
    return st < 0 ? st : cluster_force(x, slot, why);
}

/* ------------------------------------------------------------------------ */
/* checks */

static int
check_input(const sc_camp_config *c, const sc_camp_radar *rd, int n_radar,
            const sc_camp_pass *ps, int n_pass, const char **why)
{
    int q, j, t, k, have_ref = 0;
    if (n_radar < 1 || n_radar > SC_CAMP_MAX_RADARS)
        return *why = "number of radars outside 1..SC_CAMP_MAX_RADARS", SC_EINVAL;
    if (n_pass < 1)
        return *why = "no passes", SC_ENODATA;
    if (c->prop.method != SC_PROP_TWO_BODY && !c->force)
        return *why = "no force model (only two-body propagation goes without)", SC_EINVAL;
    if (!(c->link_window_revs >= 0.0) || !(c->gate_alpha > 0.0 && c->gate_alpha < 0.5) ||
        !(c->obs_max_sigma_ratio > 0.0) || !(c->obs_max_vif > 1.0) || c->max_iter < 1 ||
        !(c->conv_tol > 0.0) || !(c->edit_k >= 0.0) || !isfinite(c->drag_after_revs))
        return *why = "bad campaign configuration value", SC_EINVAL;
    for (q = 0; q < n_radar; q++) {
        if (!rd[q].st || !(rd[q].sigma[0] > 0) || !(rd[q].sigma[1] > 0) ||
            !(rd[q].sigma[2] > 0))
            return *why = "radar: station missing or a sigma not > 0", SC_EINVAL;
        for (t = 0; t < CT; t++)
            if (!isfinite(rd[q].value[t]) || !(rd[q].prior_sigma[t] >= 0.0) ||
                !(rd[q].consider_sigma[t] >= 0.0) || !isfinite(rd[q].prior_sigma[t]) ||
                !isfinite(rd[q].consider_sigma[t]))
                return *why = "radar: non-finite value, prior or consider sigma", SC_EINVAL;
        if (!(rd[q].value[SC_CT_RS] > -1.0))
            return *why = "radar: range scale <= -1", SC_EINVAL;
        have_ref |= rd[q].reference;
    }
    for (q = 0; q < n_radar; q++)
        if (!rd[q].reference && (rd[q].estimate & SC_CT_BIT(SC_CT_DT)) && !have_ref)
            return *why = "a time-tag bias needs a reference radar (one radar cannot "
                          "separate it from the orbit)", SC_EINVAL;
    for (j = 0; j < n_pass; j++) {
        const sc_camp_pass *p = &ps[j];
        int usable = 0;
        if (p->radar < 0 || p->radar >= n_radar || !p->obs || p->n < 1)
            return *why = "pass: bad radar index or no observations", SC_EINVAL;
        for (k = 0; k < p->n; k++) {
            const sc_obs *o = &p->obs[k];
            if (!isfinite(o->range_m) || !isfinite(o->az_rad) || !isfinite(o->el_rad) ||
                !isfinite(o->t.f))
                return *why = "pass: non-finite observation (NaN or infinity)", SC_EINVAL;
            if (k > 0 && sc_time_diff(o->t, p->obs[k - 1].t) <= 0.0)
                return *why = "pass: observations not in strictly increasing time order",
                       SC_EINVAL;
            if (p->refr_de && k == 0 && !(fabs(p->e0_prep) < 0.1))
                return *why = "pass: e0_prep not finite or beyond 0.1 rad", SC_EINVAL;
            if (p->sigma && !(p->sigma[k][0] > 0.0 && p->sigma[k][1] > 0.0 &&
                              p->sigma[k][2] > 0.0 && isfinite(p->sigma[k][0]) &&
                              isfinite(p->sigma[k][1]) && isfinite(p->sigma[k][2])))
                return *why = "pass: a per-point sigma not > 0", SC_EINVAL;
            if (p->refr && !(isfinite(p->refr[k][0]) && isfinite(p->refr[k][1])))
                return *why = "pass: non-finite refraction value", SC_EINVAL;
            /* a derivative of the refraction beyond 1 (rad/rad) or 1e5 m/rad
             * is no atmosphere's (at 3 deg: ~0.1 and ~1e3) */
            if (p->refr_de && !(fabs(p->refr_de[k][0]) < 1e5 && fabs(p->refr_de[k][1]) < 1.0))
                return *why = "pass: refraction derivative not finite or implausible", SC_EINVAL;
            if ((o->flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
                (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
                usable++;
        }
        if (usable < (c->min_obs > 4 ? c->min_obs : 4))
            return *why = "a pass has too few usable observations", SC_ENODATA;
        if (sc_time_diff(p->obs[p->n - 1].t, p->obs[0].t) < c->min_arc_s)
            return *why = "a pass is too short", SC_ENODATA;
    }
    if (c->drag_after_revs >= 0.0 && c->force && c->force->drag == 0) {
        /* fine: drag is simply not estimated (documented) */
    }
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* observability gate */

/* consider (a-priori) sigma of global gi */
static double
consider_of(const camp_ctx *x, int gi)
{
    const sc_camp_radar *r = &x->rd[gi / CT];
    int t = gi % CT;
    if (r->reference)
        return 0.0;
    return r->prior_sigma[t] > 0.0 ? r->prior_sigma[t] : r->consider_sigma[t];
}

/*
 * From the full reduced system sfull (orbits eliminated, no priors):
 * want[gi] the wanted terms; returns held[gi] = SC_CAMP_HELD_* or 0, and
 * per term the sigma / vif it was judged on.
 */
static int
obs_gate(camp_ctx *x, double sfull[][NG], const int *want, int *held, double *gsig,
         double *gvif)
{
    int cand[NG], nc, i, j, iter;
    for (i = 0; i < x->ngf; i++) {
        held[i] = 0;
        gsig[i] = gvif[i] = 0.0;
    }
    for (iter = 0; iter < NG; iter++) {
        double m[NG][NG], inv[NG][NG], worst = 1.0;
        int iw = -1, kind = 0;
        sc_chol ch;
        nc = 0;
        for (i = 0; i < x->ngf; i++)
            if (want[i] && !held[i]) {
                if (!(sfull[i][i] > 0.0) ||
                    sfull[i][i] * consider_of(x, i) * consider_of(x, i) < 1e-12) {
                    /* no information, or none against its a-priori size:
                     * sigma alone above 1e6 consider sigmas */
                    held[i] = SC_CAMP_HELD_NOINFO;
                    continue;
                }
                cand[nc++] = i;
            }
        if (nc == 0)
            return SC_OK;
        for (i = 0; i < nc; i++)
            for (j = 0; j < nc; j++) {
                m[i][j] = sfull[cand[i]][cand[j]];
                if (i == j)
                    m[i][i] += prior_w(x, cand[i]);
            }
        /* a ridge of 1e-14 of each diagonal keeps a degenerate set
         * factorable, so that its variance inflation can be measured */
        for (i = 0; i < nc; i++)
            m[i][i] *= 1.0 + 1e-14;
        if (sc_chol_factor(&ch, &m[0][0], NG, nc, 0.0) < 0) {
            /* not even that: hold the term with the least information
             * left after the orbits relative to its consider sigma */
            for (i = 0; i < nc; i++) {
                double sc = 1.0 / sqrt(m[i][i]) / consider_of(x, cand[i]);
                if (iw < 0 || sc > worst)
                    iw = i, worst = sc;
            }
            held[cand[iw]] = SC_CAMP_HELD_VIF;
            gvif[cand[iw]] = INFINITY;
            continue;
        }
        sc_chol_inverse(&ch, &inv[0][0], NG);
        for (i = 0; i < nc; i++) {
            int gi = cand[i];
            double sg = sqrt(inv[i][i]), vif = inv[i][i] * m[i][i];
            double cs = consider_of(x, gi), s1 = 0.0, s2;
            gsig[gi] = sg;
            gvif[gi] = vif;
            if (cs > 0.0)
                s1 = sg / (x->c->obs_max_sigma_ratio * cs);
            s2 = vif / x->c->obs_max_vif;
            if (s1 > worst || s2 > worst) {
                worst = fmax(s1, s2);
                iw = i;
                kind = s2 >= s1 ? SC_CAMP_HELD_VIF : SC_CAMP_HELD_SIGMA;
            }
        }
        if (iw < 0)
            return SC_OK;
        held[cand[iw]] = kind;
    }
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* the link gate */

/* upper 1 - alpha point of chi-square with k degrees of freedom by
 * Wilson and Hilferty (1931), z the normal quantile */
static double
chi2_upper(int k, double alpha)
{
    /* normal quantile by Acklam's rational approximation's tail branch is
     * overkill here: bisection on erfc is exact enough (1e-10) */
    double lo = 0.0, hi = 40.0, z, h;
    int it;
    for (it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (0.5 * erfc(mid / 1.41421356237309504880) > alpha)
            lo = mid;
        else
            hi = mid;
    }
    z = 0.5 * (lo + hi);
    h = 2.0 / (9.0 * k);
    return k * pow(1.0 - h + z * sqrt(h), 3.0);
}

/* ------------------------------------------------------------------------ */
/* the driver */

typedef struct {
    const sc_camp_config *c;
    const sc_camp_radar *rd;
    int n_radar;
    const sc_camp_pass *ps;
    int n_pass;
    camp_ws *ws;
    sc_camp_result *res;
    int scratch;                  /* the scratch slot */
} drv;

static void
ctx_init(camp_ctx *x, const drv *d)
{
    int q, i;
    memset(x, 0, sizeof(*x));
    x->c = d->c;
    x->rd = d->rd;
    x->n_radar = d->n_radar;
    x->ps = d->ps;
    x->n_pass = d->n_pass;
    x->ws = d->ws;
    x->ngf = d->n_radar * CT;
    x->stat = d->res->pass;
    for (q = 0; q < SC_CAMP_MAX_RADARS; q++)
        for (i = 0; i < 3; i++)
            x->thr[q][i] = INFINITY;
    for (q = 0; q < d->n_radar; q++)
        for (i = 0; i < CT; i++)
            x->g[q * CT + i] = d->rd[q].value[i];
}

/* fit one pass alone in the scratch slot: est[] the free globals (g
 * start), edit on or with thresholds thr; from xstart (in the frame at
 * the pass's mid-time) or, when NULL, its own initial orbit.  Returns the
 * status, the state (scratch slot of ws->xp), chi2, rows. */
static int
fit_alone(const drv *d, int pidx, const int *est, const double *g, const double thr[][3],
          int edit, const double *xstart, double *chi2, int *rows, const char **why)
{
    camp_ctx x;
    int slot = d->scratch, st, it = 0, conv = 0, i;
    int one[1];
    double *xs;
    ctx_init(&x, d);
    memcpy(x.g, g, sizeof(x.g));
    one[0] = pidx;
    if ((st = cluster_setup(&x, slot, one, 1, 0, 0, why)) < 0)
        return st;
    xs = xstate(&x, d->ws->xp, slot);
    memset(xs, 0, NX * sizeof(double));
    if (xstart)
        memcpy(xs, xstart, 6 * sizeof(double));
    else if (sc_est_initial_orbit(d->rd[d->ps[pidx].radar].st, &d->ws->cl[slot].fr,
                                  d->ps[pidx].obs, d->ps[pidx].n, xs) < 0)
        return *why = "no initial orbit from a pass (too few good points near its "
                      "mid-time)", SC_ENODATA;
    x.cls = &slot;
    x.n_cls = 1;
    x.use_scratch = 1;
    x.edit = edit;
    if (thr)
        for (i = 0; i < SC_CAMP_MAX_RADARS; i++)
            memcpy(x.thr[i], thr[i], sizeof(x.thr[i]));
    set_estimated(&x, est);
    st = run_lm(&x, 0, &it, &conv);
    *chi2 = x.ws->chi2;
    *rows = x.scratch.n_used[0] + x.scratch.n_used[1] + x.scratch.n_used[2];
    d->ws->cl[slot].plist = NULL;
    return st;
}

/* the single-pass solve (sc_estimate: the one that converges from
 * anywhere) of pass pidx in the scratch slot's frame, R0, A0, E0 free,
 * uniform weights (the pass's mean point sigmas); its state into xs */
static int
pass_estimate(const drv *d, int pidx, double xs[6])
{
    const sc_camp_pass *p = &d->ps[pidx];
    const sc_camp_radar *rd = &d->rd[p->radar];
    cl_work *w = &d->ws->cl[d->scratch];
    sc_est_config ec;
    sc_est_result er;
    double s[3] = {0.0, 0.0, 0.0};
    int j, i, st;
    sc_est_defaults(&ec);
    ec.prop = d->c->prop;
    ec.obs = d->c->obs;
    ec.force = d->c->force ? &w->fm : NULL;
    for (i = 0; i < 3; i++) {
        if (p->sigma) {
            for (j = 0; j < p->n; j++)
                s[i] += p->sigma[j][i];
            s[i] /= p->n;
        } else {
            s[i] = rd->sigma[i];
        }
    }
    ec.sigma_range_m = s[0];
    ec.sigma_az_rad = s[1];
    ec.sigma_el_rad = s[2];
    ec.min_obs = d->c->min_obs;
    ec.min_arc_s = d->c->min_arc_s;
    ec.min_max_el_rad = 0.0;
    ec.max_iter = 60;
    for (i = 0; i < 3; i++)
        ec.prior[i] = ec.start_bias[i] = rd->value[i == 0 ? SC_CT_R0 : i == 1 ? SC_CT_IA
                                                                                : SC_CT_IE];
    st = sc_estimate(&ec, rd->st, &w->fr, p->obs, p->n, NULL, d->ws->nodes, d->ws->cap, NULL,
                     &er);
    if (st < 0)
        return st;
    memcpy(xs, er.x0, 6 * sizeof(double));
    return SC_OK;
}

/* the initial state of cluster k: its highest pass solved alone (R0, A0,
 * E0 of its radar free: the one-pass orbit from the polynomial fit is too
 * rough to carry across a gap of hours), carried into the cluster's slot */
static int
start_cluster(const drv *d, int k, const char **why)
{
    const sc_camp_cluster *cl = &d->res->cluster[k];
    int none[NG] = {0}, rows, st, one[1];
    double chi2, xs[6];
    camp_ctx x;
    ctx_init(&x, d);
    one[0] = cl->ref_pass;
    if ((st = cluster_setup_full(&x, d->scratch, one, 1, 0, 0, why)) < 0)
        return st;
    st = pass_estimate(d, cl->ref_pass, xs);
    if (st == SC_OK) {
        memcpy(xstate(&x, d->ws->xp, d->scratch), xs, sizeof(xs));
    } else {
        /* a low pass: its zero values and its orbit are one; the orbit
         * alone, the globals held */
        st = fit_alone(d, cl->ref_pass, none, x.g, NULL, 1, NULL, &chi2, &rows, why);
        if (st < 0 && st != SC_ENOCONV)
            return st == SC_ENODATA ? st : (*why = "the reference pass of a cluster could "
                                                   "not be solved alone", st);
    }
    d->ws->cl[d->scratch].plist = NULL;
    memcpy(xstate(&x, d->ws->xp, k), xstate(&x, d->ws->xp, d->scratch), 6 * sizeof(double));
    if (d->ws->cl[k].nx == 7)
        d->ws->xp[(size_t)k * NX + 6] =
            d->c->cluster_extra == SC_CAMP_EXTRA_DRAG ? d->c->force->drag_b_m2_kg : 0.0;
    d->ws->cl[k].period_s = period_of(xstate(&x, d->ws->xp, k), gm_of(d->c));
    return SC_OK;
}

/* cluster k's state at the mid-time of pass pidx, in the frame at that
 * instant (the scratch slot's after cluster_setup) */
static int
cluster_state_at(camp_ctx *x, int k, const sc_iframe *fr2, double out[6])
{
    cl_work *w = &x->ws->cl[k];
    cl_traj ct;
    double xs[6], c1[3][3], c2[3][3], m[3][3], t;
    int i, j, l, st;
    if ((st = propagate_cluster(x, k, xstate(x, x->ws->xp, k), 0, &ct)) < 0)
        return st;
    t = sc_time_diff(fr2->t0, w->fr.t0);
    if ((st = sc_traj_eval(&ct.tr, t, xs, NULL)) < 0)
        return st;
    /* both frames are the GCRS turned by a fixed matrix: r2 = C2 C1' r1 */
    sc_iframe_gcrs_matrix(&w->fr, c1);
    sc_iframe_gcrs_matrix(fr2, c2);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            m[i][j] = 0.0;
            for (l = 0; l < 3; l++)
                m[i][j] += c2[i][l] * c1[j][l];
        }
    for (i = 0; i < 3; i++) {
        out[i] = out[3 + i] = 0.0;
        for (j = 0; j < 3; j++) {
            out[i] += m[i][j] * xs[j];
            out[3 + i] += m[i][j] * xs[3 + j];
        }
    }
    return SC_OK;
}

static void
sort_passes(const sc_camp_pass *ps, const pass_info *pi, int n, int *order)
{
    int i, j;
    for (i = 0; i < n; i++)
        order[i] = i;
    for (i = 1; i < n; i++) {
        int v = order[i];
        for (j = i; j > 0; j--) {
            int u = order[j - 1];
            if (ps[u].target < ps[v].target ||
                (ps[u].target == ps[v].target &&
                 sc_time_diff(pi[u].t_first, pi[v].t_first) <= 0.0))
                break;
            order[j] = u;
        }
        order[j] = v;
    }
}

/* clusters from the sorted order by the link window */
static int
make_clusters(const drv *d)
{
    sc_camp_result *res = d->res;
    const pass_info *pi = d->ws->pi;
    int i = 0, n = 0;
    while (i < d->n_pass) {
        int s = res->order[i], j = i + 1;
        double win = d->c->link_window_revs * pi[s].period_s;
        while (j < d->n_pass && d->ps[res->order[j]].target == d->ps[s].target &&
               win > 0.0 && sc_time_diff(pi[res->order[j]].t_first, pi[s].t_first) <= win)
            j++;
        memset(&res->cluster[n], 0, sizeof(res->cluster[n]));
        res->cluster[n].target = d->ps[s].target;
        res->cluster[n].first = i;
        res->cluster[n].n_pass = j - i;
        n++;
        i = j;
    }
    return n;
}

/* set cluster k's slot up from res->cluster[k] */
static int
setup_cluster_slot(const drv *d, int k, const char **why)
{
    sc_camp_cluster *cl = &d->res->cluster[k];
    const sc_camp_pass *p0 = &d->ps[d->res->order[cl->first]];
    const sc_camp_pass *pl = &d->ps[d->res->order[cl->first + cl->n_pass - 1]];
    double span = sc_time_diff(pl->obs[pl->n - 1].t, p0->obs[0].t);
    double per = d->ws->pi[d->res->order[cl->first]].period_s;
    int drag = d->c->force && d->c->prop.method != SC_PROP_TWO_BODY &&
               (d->c->force->drag || d->c->cluster_extra == SC_CAMP_EXTRA_ALONG) &&
               d->c->drag_after_revs >= 0.0 && per > 0.0 &&
               span > d->c->drag_after_revs * per;
    camp_ctx x;
    int j, ref = 0;
    double best = -10.0;
    ctx_init(&x, d);
    for (j = 0; j < cl->n_pass; j++) {
        int pidx = d->res->order[cl->first + j];
        d->res->pass[pidx].cluster = k;
        if (d->ws->pi[pidx].max_el_rad > best)
            best = d->ws->pi[pidx].max_el_rad, ref = j;
    }
    cl->span_s = span;
    cl->revs = per > 0.0 ? span / per : 0.0;
    cl->ref_pass = d->res->order[cl->first + ref];
    return cluster_setup(&x, k, &d->res->order[cl->first], cl->n_pass, ref, drag, why);
}

static void
finish_cluster(const camp_ctx *x, int k, sc_camp_cluster *cl)
{
    const cl_work *w = &x->ws->cl[k];
    const double *xs = x->ws->xp + (size_t)k * NX;
    double c0[3][3], m[3][3], md[3][3];
    int a, b, i, j;
    cl->t0 = w->fr.t0;
    cl->nx = w->nx;
    cl->extra = x->c->cluster_extra;
    for (a = 0; a < NX; a++)
        cl->x[a] = a < w->nx ? xs[a] : 0.0;
    for (a = 0; a < w->nx; a++)
        for (b = 0; b < w->nx; b++) {
            double v = w->c[a][b];
            for (i = 0; i < x->ne; i++)
                for (j = 0; j < x->ne; j++)
                    v += w->y[a][x->e2g[i]] * x->cb[i][j] * w->y[b][x->e2g[j]];
            cl->cov[a][b] = v;
        }
    for (a = 0; a < w->nx; a++)
        cl->sigma[a] = sqrt(cl->cov[a][a]);
    /* GCRS: r_I = C(T0) r_GCRS, a fixed rotation (v likewise) */
    sc_iframe_gcrs_matrix(&w->fr, c0);
    for (i = 0; i < 3; i++) {
        cl->x_gcrs[i] = cl->x_gcrs[3 + i] = 0.0;
        for (j = 0; j < 3; j++) {
            cl->x_gcrs[i] += c0[j][i] * xs[j];
            cl->x_gcrs[3 + i] += c0[j][i] * xs[3 + j];
        }
    }
    if (sc_iframe_to_itrs(&w->fr, 0.0, m, md) >= 0)
        for (i = 0; i < 3; i++) {
            cl->x_itrs[i] = cl->x_itrs[3 + i] = 0.0;
            for (j = 0; j < 3; j++) {
                cl->x_itrs[i] += m[i][j] * xs[j];
                cl->x_itrs[3 + i] += m[i][j] * xs[3 + j] + md[i][j] * xs[j];
            }
        }
}

/* terms, covariances and statistics from the solution in x (normals and
 * the undamped reduced system at the solution) */
static int
fill_result(camp_ctx *x, const drv *d, const int *want, const int *held, const double *gsig,
            const double *gvif)
{
    sc_camp_result *res = d->res;
    double sfull[NG][NG], efull[NG], k_mat[NG][NG], qr;
    int cons[NG], ncons = 0, i, j, l, q, t, st, npar = x->ne;
    /* the normals at the solution are the clusters' shares (the link
     * gate's fits used the shared sums); the undamped system, the full
     * reduced one */
    resum(x);
    if ((st = solve_blocks(x, x->g, 0.0, &qr)) < 0 ||
        (st = reduced_full(x, sfull, efull)) < 0)
        return st;
    res->ng = x->ne;
    for (i = 0; i < x->ne; i++) {
        res->g_radar[i] = x->e2g[i] / CT;
        res->g_term[i] = x->e2g[i] % CT;
    }
    for (i = 0; i < x->ngf; i++)
        if (!x->est[i] && consider_of(x, i) > 0.0)
            cons[ncons++] = i;
    /* K = -P S_ec */
    for (i = 0; i < x->ne; i++)
        for (j = 0; j < ncons; j++) {
            double v = 0.0;
            for (l = 0; l < x->ne; l++)
                v -= x->cb[i][l] * sfull[x->e2g[l]][cons[j]];
            k_mat[i][j] = v;
        }
    for (i = 0; i < x->ne; i++)
        for (j = 0; j < x->ne; j++) {
            double v = x->cb[i][j];
            for (l = 0; l < ncons; l++) {
                double cs = consider_of(x, cons[l]);
                v += k_mat[i][l] * cs * cs * k_mat[j][l];
            }
            res->cov[i][j] = x->cb[i][j];
            res->cov_consider[i][j] = v;
        }
    for (i = 0; i < x->ne; i++)
        for (j = 0; j < x->ne; j++)
            res->corr[i][j] = x->cb[i][j] / sqrt(x->cb[i][i] * x->cb[j][j]);
    for (q = 0; q < d->n_radar; q++)
        for (t = 0; t < CT; t++) {
            sc_camp_term *tm = &res->term[q][t];
            int gi = q * CT + t;
            memset(tm, 0, sizeof(*tm));
            tm->value = x->g[gi];
            tm->index = -1;
            tm->gate_sigma = gsig[gi];
            tm->vif = gvif[gi];
            tm->sigma_alone = sfull[gi][gi] + (x->est[gi] ? prior_w(x, gi) : 0.0) > 0.0
                ? 1.0 / sqrt(sfull[gi][gi] + (x->est[gi] ? prior_w(x, gi) : 0.0)) : INFINITY;
            if (x->est[gi]) {
                for (i = 0; i < x->ne; i++)
                    if (x->e2g[i] == gi)
                        tm->index = i;
                tm->status = SC_CAMP_ESTIMATED;
                tm->sigma = sqrt(x->cb[tm->index][tm->index]);
                tm->sigma_consider = sqrt(res->cov_consider[tm->index][tm->index]);
                tm->vif = x->cb[tm->index][tm->index] / (tm->sigma_alone * tm->sigma_alone);
            } else {
                tm->status = d->rd[q].reference ? SC_CAMP_REFERENCE
                             : held[gi] ? held[gi] : SC_CAMP_NOT_WANTED;
                if (!want[gi] && !d->rd[q].reference)
                    tm->status = SC_CAMP_NOT_WANTED;
                for (l = 0; l < ncons; l++)
                    if (cons[l] == gi)
                        for (i = 0; i < x->ne; i++)
                            if (res->g_radar[i] == q)
                                tm->shift_per_consider[res->g_term[i]] =
                                    k_mat[i][l] * consider_of(x, gi);
            }
        }
    res->n_held = 0;
    for (i = 0; i < x->ngf; i++)
        if (want[i] && held[i])
            res->n_held++;
    res->chi2 = 0.0;
    res->n_rows = 0;
    for (j = 0; j < d->n_pass; j++) {
        sc_camp_pass_stat *s = &res->pass[j];
        const sc_camp_pass *p = &d->ps[j];
        double me = -SC_PI;
        for (i = 0; i < 3; i++) {
            if (s->n_used[i] > 0) {
                s->mean[i] /= s->n_used[i];
                s->rms[i] = sqrt(s->rms[i] / s->n_used[i]);
            }
            res->n_rows += s->n_used[i];
        }
        res->chi2 += s->chi2;
        for (i = 0; i < p->n; i++)
            if (p->obs[i].el_rad > me)
                me = p->obs[i].el_rad;
        s->max_el_rad = me;
    }
    for (i = 0; i < res->n_clusters; i++) {
        finish_cluster(x, i, &res->cluster[i]);
        npar += res->cluster[i].nx;
    }
    res->sigma0_sq = res->n_rows > npar ? res->chi2 / (double)(res->n_rows - npar) : 0.0;
    res->rcond_global = x->rcond_g;
    res->rcond_cluster_min = x->rcond_cl;
    return SC_OK;
}

/* the global solve over every cluster with both observability rounds;
 * x is left at the solution */
static int
solve_all(camp_ctx *x, const drv *d, const int *want, int *held, double *gsig, double *gvif)
{
    double sfull[NG][NG], efull[NG], cost;
    int est[NG], round, st, i, conv = 0, changed, fresh = 1;
    sc_camp_result *res = d->res;
    for (round = 0; round < 3; round++) {
        int nh[NG];
        /* later rounds: the sums are the solution's (run_lm) */
        if (round == 0 && (st = evaluate(x, x->ws->xp, x->g, &cost)) < 0)
            return st;
        if ((st = reduced_full(x, sfull, efull)) < 0)
            return st;
        obs_gate(x, sfull, want, nh, gsig, gvif);
        changed = round == 0;
        for (i = 0; i < x->ngf; i++) {
            if (nh[i] != held[i])
                changed = 1;
            held[i] = nh[i];
            est[i] = want[i] && !held[i];
        }
        if (!changed)
            break;
        /* held terms go back to their values (the sums are at the point
         * unless one moves) */
        for (i = 0; i < x->ngf; i++)
            if (!est[i] && x->g[i] != d->rd[i / CT].value[i % CT])
                fresh = 0;
        for (i = 0; i < x->ngf; i++)
            if (!est[i])
                x->g[i] = d->rd[i / CT].value[i % CT];
        set_estimated(x, est);
        st = run_lm(x, fresh, &res->iterations, &conv);
        fresh = 1;
        res->converged = conv;
        if (st < 0)
            return st;
    }
    return SC_OK;
}

/* split cluster k at its widest gap into k and k + 1 */
static void
split_cluster(const drv *d, int k, double stat, double limit)
{
    sc_camp_result *res = d->res;
    sc_camp_cluster *cl = &res->cluster[k];
    int j, at = 1;
    double widest = -1.0;
    for (j = 1; j < cl->n_pass; j++) {
        const sc_camp_pass *a = &d->ps[res->order[cl->first + j - 1]];
        const sc_camp_pass *b = &d->ps[res->order[cl->first + j]];
        double gap = sc_time_diff(b->obs[0].t, a->obs[a->n - 1].t);
        if (gap > widest)
            widest = gap, at = j;
    }
    memmove(&res->cluster[k + 2], &res->cluster[k + 1],
            (size_t)(res->n_clusters - k - 1) * sizeof(res->cluster[0]));
    memmove(&d->ws->cl[k + 2], &d->ws->cl[k + 1],
            (size_t)(res->n_clusters - k - 1) * sizeof(d->ws->cl[0]));
    memmove(d->ws->xp + (size_t)(k + 2) * NX, d->ws->xp + (size_t)(k + 1) * NX,
            (size_t)(res->n_clusters - k - 1) * NX * sizeof(double));
    res->n_clusters++;
    res->cluster[k + 1] = *cl;
    res->cluster[k + 1].first = cl->first + at;
    res->cluster[k + 1].n_pass = cl->n_pass - at;
    cl->n_pass = at;
    for (j = 0; j < 2; j++) {
        res->cluster[k + j].from_split = 1;
        res->cluster[k + j].split_chi2 = stat;
        res->cluster[k + j].split_limit = limit;
        res->cluster[k + j].link = SC_CAMP_LINK_UNTESTED;
    }
}

/* the frames moved with the memmove: repoint every force model */
static void
repoint_frames(const drv *d)
{
    int k;
    for (k = 0; k < d->res->n_clusters; k++) {
        d->ws->cl[k].fm.frame = &d->ws->cl[k].fr;
        d->ws->cl[k].plist = &d->res->order[d->res->cluster[k].first];
        d->ws->cl[k].np = d->res->cluster[k].n_pass;
    }
}

/* test every untested multi-pass cluster; split the failures.  Returns
 * the number split (>= 0) or an error. */
static int
link_gate(camp_ctx *x, const drv *d, const char **why)
{
    sc_camp_result *res = d->res;
    int k, n_split = 0, st;
    int none[NG] = {0};
    for (k = 0; k < res->n_clusters; k++) {
        sc_camp_cluster *cl = &res->cluster[k];
        double chi2_link = 0.0, chi2_alone = 0.0, s0, stat, lim;
        int rows = 0, j, dof;
        if (cl->n_pass < 2) {
            cl->link = SC_CAMP_LINK_SINGLE;
            continue;
        }
        if (cl->link == SC_CAMP_LINK_KEPT)
            continue;
        for (j = 0; j < cl->n_pass; j++) {
            int pidx = res->order[cl->first + j], r, one[1];
            double c2, xs[6];
            chi2_link += res->pass[pidx].chi2;
            one[0] = pidx;
            if ((st = cluster_setup(x, d->scratch, one, 1, 0, 0, why)) < 0 ||
                (st = cluster_state_at(x, k, &d->ws->cl[d->scratch].fr, xs)) < 0)
                return st;
            st = fit_alone(d, pidx, none, x->g, (const double (*)[3])x->thr, 0, xs, &c2, &r,
                           why);
            if (st < 0 && st != SC_ENOCONV)
                return st;
            res->pass[pidx].chi2_alone = c2;
            chi2_alone += c2;
            rows += r;
        }
        dof = 6 * (cl->n_pass - 1) - (d->ws->cl[k].nx - 6);
        s0 = rows > 6 * cl->n_pass ? chi2_alone / (rows - 6 * cl->n_pass) : 1.0;
        if (s0 < 1.0)
            s0 = 1.0;
        stat = (chi2_link - chi2_alone) / s0;
        lim = chi2_upper(dof > 0 ? dof : 1, d->c->gate_alpha);
        cl->link_chi2 = stat;
        cl->link_limit = lim;
        cl->link_dof = dof;
        res->n_links_tested++;
        if (stat <= lim) {
            cl->link = SC_CAMP_LINK_KEPT;
            continue;
        }
        split_cluster(d, k, stat, lim);
        repoint_frames(d);
        n_split++;
        res->n_links_split++;
        /* both halves are set up anew and started from their own first
         * pass */
        if ((st = setup_cluster_slot(d, k, why)) < 0 || (st = start_cluster(d, k, why)) < 0 ||
            (st = setup_cluster_slot(d, k + 1, why)) < 0 ||
            (st = start_cluster(d, k + 1, why)) < 0)
            return st;
        k++;    /* the halves are tested in the next round */
    }
    return n_split;
}

/* ------------------------------------------------------------------------ */
/* the cache of cluster linearisations (sc_camp_update) */

/* FNV-1a, 64 bits, over bytes */
static uint64_t
fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

static uint64_t
fnv_d(uint64_t h, double v)
{
    v += 0.0;                     /* -0 + 0 = +0: -0 and +0 alike */
    return fnv(h, &v, sizeof(v));
}

static uint64_t
fnv_i(uint64_t h, long v)
{
    return fnv(h, &v, sizeof(v));
}

#define FNV_START 14695981039346656037ull

/* everything of a pass its cluster's linearisation depends on: its
 * observations, sigmas, refraction values and derivatives, target, radar,
 * the radar's default sigmas and station */
static uint64_t
pass_digest(const sc_camp_pass *p, const sc_camp_radar *rd)
{
    uint64_t h = FNV_START;
    int j, i;
    h = fnv_i(h, p->target);
    h = fnv_i(h, p->radar);
    h = fnv_i(h, p->n);
    for (j = 0; j < p->n; j++) {
        const sc_obs *o = &p->obs[j];
        h = fnv_i(h, (long)o->t.s);
        h = fnv_d(h, o->t.f);
        h = fnv_d(h, o->range_m);
        h = fnv_d(h, o->az_rad);
        h = fnv_d(h, o->el_rad);
        h = fnv_i(h, (long)o->flags);
        for (i = 0; i < 3 && p->sigma; i++)
            h = fnv_d(h, p->sigma[j][i]);
        for (i = 0; i < 2 && p->refr; i++)
            h = fnv_d(h, p->refr[j][i]);
        for (i = 0; i < 2 && p->refr_de; i++)
            h = fnv_d(h, p->refr_de[j][i]);
    }
    h = fnv_i(h, (p->sigma != NULL) | (p->refr != NULL) << 1 | (p->refr_de != NULL) << 2);
    h = fnv_d(h, p->refr_de ? p->e0_prep : 0.0);
    for (i = 0; i < 3; i++)
        h = fnv_d(h, rd->sigma[i]);
    h = fnv_d(h, rd->st->lat_rad);
    h = fnv_d(h, rd->st->lon_rad);
    h = fnv_d(h, rd->st->h_m);
    h = fnv_d(h, rd->st->xi_rad);
    h = fnv_d(h, rd->st->eta_rad);
    return h ? h : 1;
}

/* the configuration's scalars a linearisation depends on */
static uint64_t
config_digest(const sc_camp_config *c, int n_radar)
{
    uint64_t h = FNV_START;
    h = fnv_i(h, n_radar);
    h = fnv_i(h, c->frame_model);
    h = fnv_i(h, c->prop.method);
    h = fnv_d(h, c->prop.step_s);
    h = fnv_d(h, c->prop.max_step_s);
    h = fnv_d(h, c->prop.min_step_s);
    h = fnv_d(h, c->prop.rel_tol);
    h = fnv_d(h, c->prop.abs_tol_m);
    h = fnv_i(h, c->prop.abm_order);
    h = fnv_i(h, c->prop.with_stm);
    h = fnv_d(h, c->prop.gm_m3_s2);
    h = fnv_i(h, c->obs.light_time);
    h = fnv_i(h, c->obs.tag_ref);
    h = fnv_d(h, c->obs.c_m_s);
    h = fnv_d(h, c->obs.tol_s);
    h = fnv_d(h, c->link_window_revs);
    h = fnv_d(h, c->drag_after_revs);
    h = fnv_i(h, c->cluster_extra);
    h = fnv_i(h, c->extra_partials);
    h = fnv_d(h, c->along_prior_m_s2);
    h = fnv_d(h, c->edit_k);
    h = fnv_d(h, c->drag_db_rel);
    h = fnv_d(h, c->drag_prior_rel);
    if (c->force) {
        h = fnv_i(h, c->force->kind);
        h = fnv_i(h, c->force->field_nmax);
        h = fnv_i(h, c->force->field_mmax);
        h = fnv_i(h, c->force->grad_nmax);
        h = fnv_i(h, c->force->zonal_nmax);
        h = fnv_i(h, c->force->third_body);
        h = fnv_i(h, c->force->drag);
        h = fnv_d(h, c->force->drag_b_m2_kg);
        h = fnv_i(h, c->force->srp);
        h = fnv_d(h, c->force->srp_cr_am_m2_kg);
    }
    return h ? h : 1;
}

void
sc_camp_cache_init(sc_camp_cache *cc, sc_camp_lin *lin, int cap)
{
    if (!cc)
        return;
    memset(cc, 0, sizeof(*cc));
    cc->lin = lin;
    cc->cap = lin && cap > 0 ? cap : 0;
    cc->relin_pos_m = 10.0;
    sc_camp_cache_clear(cc);
}

void
sc_camp_cache_clear(sc_camp_cache *cc)
{
    int i;
    if (!cc)
        return;
    for (i = 0; i < cc->cap; i++)
        cc->lin[i].key = 0;
    cc->have_solution = 0;
    cc->config_key = 0;
    cc->n_pk = 0;
}

/* the digest of cluster k's passes (in its order) */
static uint64_t
cluster_key(const drv *d, int k)
{
    const sc_camp_cluster *cl = &d->res->cluster[k];
    uint64_t h = FNV_START;
    int j;
    for (j = 0; j < cl->n_pass; j++)
        h = fnv_i(h, (long)d->ws->pi[d->res->order[cl->first + j]].key);
    h = fnv_i(h, d->ws->cl[k].nx);
    return h ? h : 1;
}

static sc_camp_lin *
cache_find(const sc_camp_cache *cc, uint64_t key)
{
    int i;
    for (i = 0; i < cc->cap; i++)
        if (cc->lin[i].key == key)
            return &cc->lin[i];
    return NULL;
}

/* the pass of this solve with digest key, -1 */
static int
pass_with_key(const drv *d, int k, uint64_t key)
{
    const sc_camp_cluster *cl = &d->res->cluster[k];
    int j;
    for (j = 0; j < cl->n_pass; j++)
        if (d->ws->pi[d->res->order[cl->first + j]].key == key)
            return d->res->order[cl->first + j];
    return -1;
}

/*
 * New cluster k from a cached one whose epoch pass is among k's passes:
 * its state (taken as it is when the epochs agree, else propagated to
 * k's epoch in the scratch slot).  SC_ENODATA when none is cached.
 */
static int
warm_start(const drv *d, const sc_camp_cache *cc, int k)
{
    const sc_camp_cluster *cl = &d->res->cluster[k];
    cl_work *w = &d->ws->cl[k];
    const sc_camp_lin *best = NULL;
    uint64_t ref_key = d->ws->pi[cl->ref_pass].key;
    double *xk = d->ws->xp + (size_t)k * NX;
    int i, epidx = -1, st;
    for (i = 0; i < cc->cap; i++) {
        const sc_camp_lin *l = &cc->lin[i];
        int e;
        if (!l->key || (e = pass_with_key(d, k, l->ref_key)) < 0)
            continue;
        if (!best || l->ref_key == ref_key || (best->ref_key != ref_key &&
                                               l->n_pass > best->n_pass))
            best = l, epidx = e;
    }
    if (!best)
        return SC_ENODATA;
    if (best->ref_key == ref_key) {
        memcpy(xk, best->x, 6 * sizeof(double));
    } else {
        /* the scratch slot at the cached epoch, spanning cluster k */
        camp_ctx x;
        const char *why = "";
        int pl[3];
        pl[0] = epidx;
        pl[1] = d->res->order[cl->first];
        pl[2] = d->res->order[cl->first + cl->n_pass - 1];
        ctx_init(&x, d);
        if ((st = cluster_setup(&x, d->scratch, pl, 3, 0, best->nx == 7, &why)) < 0)
            return st;
        memcpy(xstate(&x, d->ws->xp, d->scratch), best->x, NX * sizeof(double));
        st = cluster_state_at(&x, d->scratch, &w->fr, xk);
        d->ws->cl[d->scratch].plist = NULL;
        if (st < 0)
            return st;
    }
    if (w->nx == 7)
        xk[6] = best->nx == 7 ? best->x[6]
                : d->c->cluster_extra == SC_CAMP_EXTRA_DRAG ? d->c->force->drag_b_m2_kg : 0.0;
    w->period_s = period_of(xk, gm_of(d->c));
    return SC_OK;
}

/* keep the solution's clusters in the cache (x at the solution, its
 * totals from the shares, res filled) */
static void
cache_store(const drv *d, const camp_ctx *x, sc_camp_cache *cc, long now)
{
    const sc_camp_result *res = d->res;
    int k, i, j, q, free_at = 0;
    for (k = 0; k < res->n_clusters; k++) {
        const cl_work *w = &d->ws->cl[k];
        const sc_camp_cluster *cl = &res->cluster[k];
        const double *xs = d->ws->xp + (size_t)k * NX;
        sc_camp_lin *l;
        if (w->lin) {
            /* kept: still its model unless its state has moved far */
            double dr = 0.0;
            l = (sc_camp_lin *)w->lin;
            for (i = 0; i < 3; i++)
                dr += (xs[i] - l->x[i]) * (xs[i] - l->x[i]);
            if (sqrt(dr) > cc->relin_pos_m) {
                l->stale = 1;
                cc->n_stale++;
            }
            continue;
        }
        if (cl->from_split || cl->n_pass > SC_CAMP_LIN_MAX_PASS) {
            cc->n_not_kept++;
            continue;
        }
        while (free_at < cc->cap && cc->lin[free_at].key && cc->lin[free_at].used == now)
            free_at++;
        if (free_at >= cc->cap) {
            cc->n_not_kept++;
            continue;
        }
        l = &cc->lin[free_at];
        memset(l, 0, sizeof(*l));
        l->key = w->key;
        l->ref_key = d->ws->pi[cl->ref_pass].key;
        l->n_pass = cl->n_pass;
        l->nx = w->nx;
        l->used = now;
        for (j = 0; j < cl->n_pass; j++) {
            int pidx = res->order[cl->first + j];
            sc_camp_pass_stat *s = &l->pass[j];
            l->pass_key[j] = d->ws->pi[pidx].key;
            /* back to sums (share_from_cache hands them to fill_result) */
            *s = res->pass[pidx];
            for (i = 0; i < 3; i++) {
                s->mean[i] *= s->n_used[i];
                s->rms[i] *= s->rms[i] * s->n_used[i];
            }
        }
        memcpy(l->x, xs, sizeof(l->x));
        memcpy(l->g, x->g, sizeof(l->g));
        memcpy(l->nxx, w->nxx, sizeof(l->nxx));
        memcpy(l->bx, w->bx, sizeof(l->bx));
        memcpy(l->nxg, w->nxg, sizeof(l->nxg));
        memcpy(l->ngg, w->ngg, sizeof(l->ngg));
        memcpy(l->bg, w->bg, sizeof(l->bg));
        l->chi2 = w->chi2;
        l->edit_cost = w->edit_cost;
        for (q = 0; q < SC_CAMP_MAX_RADARS; q++)
            for (i = 0; i < 3; i++) {
                l->nsum2[q][i] = w->nsum2[q][i];
                l->nmax[q][i] = w->nmax[q][i];
                l->nused[q][i] = w->nused[q][i];
                l->nedit[q][i] = w->nedit[q][i];
            }
        l->link = cl->link;
        l->link_dof = cl->link_dof;
        l->link_chi2 = cl->link_chi2;
        l->link_limit = cl->link_limit;
    }
    /* what this solution did not use is gone */
    for (i = 0; i < cc->cap; i++)
        if (cc->lin[i].key && cc->lin[i].used != now)
            cc->lin[i].key = 0;
    memcpy(cc->g, x->g, sizeof(cc->g));
    cc->have_solution = 1;
    cc->seq = now;
    cc->n_pk = 0;
    for (j = 0; j < d->n_pass && cc->n_pk < SC_CAMP_CACHE_PASSES; j++) {
        cc->pk[cc->n_pk] = d->ws->pi[j].key;
        cc->pk_period_s[cc->n_pk++] = d->ws->pi[j].period_s;
    }
}

int
sc_camp_solve(const sc_camp_config *c, const sc_camp_radar *radars, int n_radar,
              const sc_camp_pass *passes, int n_pass, void *buf, size_t size,
              sc_camp_result *res)
{
    return sc_camp_update(c, radars, n_radar, passes, n_pass, buf, size, NULL, res);
}

int
sc_camp_update(const sc_camp_config *c, const sc_camp_radar *radars, int n_radar,
               const sc_camp_pass *passes, int n_pass, void *buf, size_t size,
               sc_camp_cache *cache, sc_camp_result *res)
{
    drv d;
    camp_ws *ws;
    unsigned char *p;
    size_t need;
    int want[NG] = {0}, held[NG] = {0};
    double gsig[NG] = {0}, gvif[NG] = {0};
    int j, k, q, t, st, round;
    camp_ctx x;
    const char *why = "";
    long now = 0;

    if (!res)
        return SC_EINVAL;
    memset(res, 0, sizeof(*res));
    res->why = "";
    if (!c || !radars || !passes || !buf)
        return res->why = "NULL argument", SC_EINVAL;
    if ((st = check_input(c, radars, n_radar, passes, n_pass, &res->why)) < 0)
        return st;
    need = sc_camp_work_size(c, passes, n_pass, n_radar);
    if (need == 0 || size < need)
        return res->why = "workspace smaller than sc_camp_work_size", SC_EFULL;
    /* lay the buffer out */
    p = (unsigned char *)(((uintptr_t)buf + 63u) & ~(uintptr_t)63u);
    ws = take(&p, sizeof(camp_ws));
    memset(ws, 0, sizeof(*ws));
    ws->cl = take(&p, (size_t)(n_pass + 1) * sizeof(cl_work));
    ws->pi = take(&p, (size_t)n_pass * sizeof(pass_info));
    ws->xp = take(&p, (size_t)(n_pass + 1) * NX * sizeof(double));
    ws->xt = take(&p, (size_t)(n_pass + 1) * NX * sizeof(double));
    ws->dx = take(&p, (size_t)(n_pass + 1) * NX * sizeof(double));
    res->cluster = take(&p, (size_t)n_pass * sizeof(sc_camp_cluster));
    res->pass = take(&p, (size_t)n_pass * sizeof(sc_camp_pass_stat));
    res->order = take(&p, (size_t)n_pass * sizeof(int));
    ws->ids = take(&p, (size_t)(n_pass + 1) * sizeof(int));
    ws->cap = nodes_needed(c, passes, n_pass);
    ws->nodes = take(&p, (size_t)ws->cap * sizeof(sc_traj_node));
    ws->iq = take(&p, (size_t)ws->cap * 6 * sizeof(double));
    ws->gq = take(&p, (size_t)ws->cap * 6 * sizeof(double));
    memset(ws->cl, 0, (size_t)(n_pass + 1) * sizeof(cl_work));
    memset(ws->xp, 0, (size_t)(n_pass + 1) * NX * sizeof(double));
    memset(ws->xt, 0, (size_t)(n_pass + 1) * NX * sizeof(double));
    memset(ws->dx, 0, (size_t)(n_pass + 1) * NX * sizeof(double));
    memset(res->pass, 0, (size_t)n_pass * sizeof(sc_camp_pass_stat));

    memset(&d, 0, sizeof(d));
    d.c = c;
    d.rd = radars;
    d.n_radar = n_radar;
    d.ps = passes;
    d.n_pass = n_pass;
    d.ws = ws;
    d.res = res;
    d.scratch = n_pass;
    res->n_radars = n_radar;
    res->n_passes = n_pass;
    if (cache && cache->cap < 1)
        cache = NULL;
    if (cache) {
        uint64_t ck = config_digest(c, n_radar);
        if (ck != cache->config_key) {
            sc_camp_cache_clear(cache);
            cache->config_key = ck;
        }
        now = cache->seq + 1;
        cache->n_reused = cache->n_warm = cache->n_cold = cache->n_stale = 0;
        cache->n_not_kept = 0;
        for (j = 0; j < n_pass; j++)
            ws->pi[j].key = pass_digest(&passes[j], &radars[passes[j].radar]);
    }

    /* every pass: its period from its own initial orbit */
    for (j = 0; j < n_pass; j++) {
        double x0[6];
        sc_iframe *fr = &ws->cl[n_pass].fr;
        double h = 0.5 * sc_time_diff(passes[j].obs[passes[j].n - 1].t, passes[j].obs[0].t);
        ws->pi[j].t_first = passes[j].obs[0].t;
        ws->pi[j].max_el_rad = -10.0;
        for (k = 0; k < passes[j].n; k++)
            if (passes[j].obs[k].el_rad > ws->pi[j].max_el_rad)
                ws->pi[j].max_el_rad = passes[j].obs[k].el_rad;
        ws->pi[j].t_mid = mid_of(&passes[j]);
        if (cache) {
            /* its period as the last update found it */
            int i2;
            for (i2 = 0; i2 < cache->n_pk && cache->pk[i2] != ws->pi[j].key; i2++)
                ;
            if (i2 < cache->n_pk) {
                ws->pi[j].period_s = cache->pk_period_s[i2];
                continue;
            }
        }
        if ((st = frame_at(c, ws->pi[j].t_mid, -h - 5.0, h + 5.0, fr)) < 0)
            return res->why = "a pass's frame cannot be set up (EOP or leap table)", st;
        if (sc_est_initial_orbit(radars[passes[j].radar].st, fr, passes[j].obs, passes[j].n,
                                 x0) == SC_OK)
            ws->pi[j].period_s = period_of(x0, gm_of(c));
    }
    sort_passes(passes, ws->pi, n_pass, res->order);
    res->n_clusters = make_clusters(&d);
    for (k = 0; k < res->n_clusters; k++) {
        sc_camp_cluster *cl = &res->cluster[k];
        sc_camp_lin *lin = NULL;
        if ((st = setup_cluster_slot(&d, k, &why)) < 0)
            return res->why = why, st;
        cl->link = cl->n_pass > 1 ? SC_CAMP_LINK_UNTESTED : SC_CAMP_LINK_SINGLE;
        if (cache) {
            ws->cl[k].key = cluster_key(&d, k);
            lin = cache_find(cache, ws->cl[k].key);
            if (lin && (lin->stale || lin->nx != ws->cl[k].nx || lin->n_pass != cl->n_pass))
                lin = NULL;
        }
        if (lin) {
            /* unchanged: its cached model, from its point */
            lin->used = now;
            ws->cl[k].lin = lin;
            memcpy(ws->xp + (size_t)k * NX, lin->x, NX * sizeof(double));
            ws->cl[k].period_s = period_of(lin->x, gm_of(c));
            cl->link = lin->link;
            cl->link_dof = lin->link_dof;
            cl->link_chi2 = lin->link_chi2;
            cl->link_limit = lin->link_limit;
            cache->n_reused++;
        } else if (cache && warm_start(&d, cache, k) == SC_OK) {
            cache->n_warm++;
        } else {
            if ((st = start_cluster(&d, k, &why)) < 0)
                return res->why = why, st;
            if (cache)
                cache->n_cold++;
        }
    }
    for (q = 0; q < n_radar; q++)
        for (t = 0; t < CT; t++)
            want[q * CT + t] = !radars[q].reference && (radars[q].estimate & SC_CT_BIT(t));

    for (k = 0; k <= n_pass; k++)
        ws->ids[k] = k;
    ctx_init(&x, &d);
    if (cache && cache->have_solution) {
        /* from the last solution's globals (the editing thresholds start
         * open, as without the cache: a new cluster's first residuals are
         * large; the kept clusters' edits are their points') */
        for (j = 0; j < x.ngf; j++)
            if (want[j])
                x.g[j] = cache->g[j];
    }
    for (round = 0;; round++) {
        double gkeep[NG];
        int n_split;
        memcpy(gkeep, x.g, sizeof(gkeep));
        ctx_init(&x, &d);
        memcpy(x.g, gkeep, sizeof(gkeep));
        x.cls = ws->ids;
        x.n_cls = res->n_clusters;
        x.edit = 1;
        st = solve_all(&x, &d, want, held, gsig, gvif);
        if (st < 0 && st != SC_ENOCONV)
            return res->why = st == SC_ESINGULAR
                ? "unobservable or ill-conditioned: a cluster block or the global system is "
                  "singular" : "propagation or observation model failed", st;
        if (st == SC_ENOCONV || !c->gate || round >= c->max_gate_rounds)
            break;
        n_split = link_gate(&x, &d, &why);
        if (n_split < 0)
            return res->why = why, n_split;
        res->gate_rounds = round + 1;
        if (n_split == 0)
            break;
    }
    /* normals and the reduced system at the solution are in x */
    if (fill_result(&x, &d, want, held, gsig, gvif) < 0)
        return res->why = "the covariance at the solution cannot be formed", SC_ESINGULAR;
    if (st == SC_ENOCONV)
        return res->why = "not converged within the iteration limit", SC_ENOCONV;
    if (cache)
        cache_store(&d, &x, cache, now);
    return SC_OK;
}
