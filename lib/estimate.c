/*
 * estimate.c - single-arc self-calibration by weighted least squares.
 * See selfcal/estimate.h; seed 2.4.
 */
#include <math.h>
#include <string.h>

#include "chol.h"
#include "lm.h"
#include "selfcal/constants.h"
#include "selfcal/estimate.h"
#include "selfcal/status.h"

#define IOD_HALF_WINDOW_S 150.0
/* first-round gates when the initial orbit rejected samples (sc_estimate) */
#define EST_GROSS_RANGE_M 1e5
#define EST_GROSS_ANGLE_RAD 0.2
#define IOD_DEGREE 5

void
sc_est_defaults(sc_est_config *ec)
{
    int i;
    memset(ec, 0, sizeof(*ec));
    sc_prop_defaults(&ec->prop);
    ec->prop.with_stm = 1;
    sc_obs_defaults(&ec->obs);
    ec->sigma_range_m = 5.0;
    ec->sigma_az_rad = 0.14e-3;
    ec->sigma_el_rad = 0.14e-3;
    for (i = 0; i < 4; i++)
        ec->prior[i] = ec->prior_sigma[i] = 0.0;
    ec->max_iter = 30;
    ec->conv_tol = 1e-3;
    ec->edit_k = 5.0;
    ec->rcond_min = 1e-14;
    ec->min_obs = 20;
    ec->min_arc_s = 60.0;
    ec->low_el_rad = 10.0 * SC_DEG_RAD;
    ec->min_max_el_rad = 15.0 * SC_DEG_RAD;
    ec->many_edited_frac = 0.1;
    ec->solve_flags = SC_EST_STAGED | SC_EST_CHART | SC_EST_TURN | SC_EST_CORRECT;
}

const char *
sc_est_warn_text(unsigned bit)
{
    switch (bit) {
    case SC_EST_WARN_LOW_ELEVATION:
        return "low pass: the highest elevation is below the limit, biases poorly separated";
    case SC_EST_WARN_BIAS_CORRELATED:
        return "a bias is correlated above 0.99 with the orbit: add a second arc or radar, or a prior";
    case SC_EST_WARN_HIGH_VARIANCE:
        return "variance factor above 4: residuals larger than the weights (model error or sigmas too small)";
    case SC_EST_WARN_MANY_EDITED:
        return "more than the allowed fraction of points edited: bad data (jumps, wrong unit) likely";
    case SC_EST_WARN_ILL_CONDITIONED:
        return "normal matrix nearly singular (rcond below 1e-10)";
    default:
        return "";
    }
}

/* ------------------------------------------------------------------------ */
/* initial orbit */

/* measured position of one observation in the instant inertial frame;
 * ks (may be NULL): the solve's record of the station's motion at this
 * tag, whose M(t) is the same matrix (filled here if not yet) */
static int
obs_position(const sc_station *st, const sc_iframe *fr, const sc_obs *o,
             double t_s, sc_obs_station *ks, double r_i[3])
{
    double x[3], e[3], mm[3][3];
    double (*m)[3] = mm;
    int i, stt;
    sc_rae_to_nue(o->range_m, o->az_rad, o->el_rad, x);
    sc_station_nue_to_ecef(st, x, e);
    if (ks) {
        if (!(ks->t_s == t_s) && (stt = sc_obs_station_at(fr, st, t_s, ks)) < 0)
            return stt;
        m = ks->m;
    } else if ((stt = sc_iframe_to_itrs(fr, t_s, mm, NULL)) < 0) {
        return stt;
    }
    for (i = 0; i < 3; i++)
        r_i[i] = m[0][i] * e[0] + m[1][i] * e[1] + m[2][i] * e[2];
    return SC_OK;
}

/* The robust part (issue 14): a gross sample (a range of 9e7 m, an
 * elevation of 90 deg) pulls an unweighted fit kilometres off and the solve
 * never recovers.  The plain fit is kept when no sample lies beyond
 * max(IOD_REJECT_FLOOR_M, IOD_REJECT_K x the median position residual): at
 * the seed's noise the median is ~150 m, the largest of 3000 clean
 * residuals ~4 sigma, so clean data keep the plain fit to the bit.  Else
 * the fit is redone without the samples beyond the threshold, from the
 * last fit, until their number stops changing (a trimmed least-squares
 * iteration: Rousseeuw & Leroy 1987, Robust Regression and Outlier
 * Detection, ch. 1 and 5).  More than IOD_MAX_REJECT_FRAC rejected is no
 * longer "a few bad samples" and is refused. */
#define IOD_REJECT_K 10.0
#define IOD_REJECT_FLOOR_M 1000.0
#define IOD_MAX_REJECT_FRAC 0.2
#define IOD_MAX_PASSES 20
#define IOD_SCALE_SAMPLES 512

typedef struct {
    const sc_station *st;
    const sc_iframe *fr;
    const sc_obs *obs;
    sc_obs_station *kin;      /* NULL, or the solve's per-tag records */
    int n, deg;
    double c[3][SC_NP_MAX];   /* current fit, coordinates of tau = t / window */
    double thr;               /* residual above which a sample is rejected */
} iod_fit;

static int
iod_usable(const iod_fit *f, int j, double *t)
{
    *t = sc_time_diff(f->obs[j].t, f->fr->t0);
    return fabs(*t) <= IOD_HALF_WINDOW_S &&
           !(f->obs[j].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES));
}

static void
iod_powers(const iod_fit *f, double t, double h[SC_NP_MAX])
{
    double tau = t / IOD_HALF_WINDOW_S;
    int k;
    h[0] = 1.0;
    for (k = 1; k <= f->deg; k++)
        h[k] = h[k - 1] * tau;
}

/* distance, m, of sample j's measured position (r) from the current fit */
static double
iod_residual(const iod_fit *f, double t, const double r[3])
{
    double h[SC_NP_MAX], d2 = 0.0;
    int a, k;
    iod_powers(f, t, h);
    for (a = 0; a < 3; a++) {
        double p = 0.0;
        for (k = 0; k <= f->deg; k++)
            p += f->c[a][k] * h[k];
        d2 += (r[a] - p) * (r[a] - p);
    }
    return sqrt(d2);
}

/* one fit over the usable samples within f->thr of the current fit
 * (f->thr = inf: all of them); the new coefficients replace f->c */
static int
iod_refit(iod_fit *f)
{
    sc_normal fit[3];
    double c[3][SC_NP_MAX];
    int j, k, stt;
    for (k = 0; k < 3; k++)
        sc_normal_reset(&fit[k], f->deg + 1);
    for (j = 0; j < f->n; j++) {
        double t, r[3], h[SC_NP_MAX];
        if (!iod_usable(f, j, &t))
            continue;
        if (!isfinite(f->obs[j].range_m) || !isfinite(f->obs[j].az_rad) ||
            !isfinite(f->obs[j].el_rad))
            return SC_EINVAL;
        stt = obs_position(f->st, f->fr, &f->obs[j], t, f->kin ? &f->kin[j] : NULL, r);
        if (stt < 0)
            return stt;
        if (isfinite(f->thr) && !(iod_residual(f, t, r) <= f->thr))
            continue;
        iod_powers(f, t, h);
        for (k = 0; k < 3; k++)
            sc_normal_add_row(&fit[k], h, r[k], 1.0);
    }
    for (k = 0; k < 3; k++) {
        stt = sc_normal_solve(&fit[k], 0.0, 1e-15, c[k], NULL, NULL);
        if (stt < 0)
            return stt == SC_ESINGULAR ? SC_ENODATA : stt;
    }
    memcpy(f->c, c, sizeof(c));
    return SC_OK;
}

static void
sort_doubles(double *v, int m)
{
    int i, j;
    for (i = 1; i < m; i++) {
        double x = v[i];
        for (j = i; j > 0 && v[j - 1] > x; j--)
            v[j] = v[j - 1];
        v[j] = x;
    }
}

/* the rejection threshold from the median residual of (at most
 * IOD_SCALE_SAMPLES, evenly spread) usable samples, and the number of
 * usable samples beyond it (*first: the first of them, or -1) */
static int
iod_screen(iod_fit *f, int used, int *rejected, int *first)
{
    double v[IOD_SCALE_SAMPLES], t, r[3];
    int j, m = 0, u = 0, stride = used / IOD_SCALE_SAMPLES + 1, stt;
    for (j = 0; j < f->n; j++) {
        if (!iod_usable(f, j, &t) || u++ % stride)
            continue;
        if ((stt = obs_position(f->st, f->fr, &f->obs[j], t, f->kin ? &f->kin[j] : NULL, r))
            < 0)
            return stt;
        if (m < IOD_SCALE_SAMPLES)
            v[m++] = iod_residual(f, t, r);
    }
    sort_doubles(v, m);
    f->thr = fmax(IOD_REJECT_FLOOR_M, IOD_REJECT_K * v[m / 2]);
    *rejected = 0;
    *first = -1;
    for (j = 0; j < f->n; j++) {
        if (!iod_usable(f, j, &t))
            continue;
        if ((stt = obs_position(f->st, f->fr, &f->obs[j], t, f->kin ? &f->kin[j] : NULL, r))
            < 0)
            return stt;
        if (!(iod_residual(f, t, r) <= f->thr)) {
            if (*first < 0)
                *first = j;
            ++*rejected;
        }
    }
    return SC_OK;
}

static int
initial_orbit(const sc_station *st, const sc_iframe *fr, const sc_obs *obs, int n,
              sc_obs_station *kin, double x0[6], int *rejected, int *first)
{
    iod_fit f;
    int j, k, used = 0, stt, pass, last = -1;
    double t;

    *rejected = 0;
    *first = -1;
    if (!st || !fr || !obs || !x0 || n < 1)
        return SC_EINVAL;
    memset(&f, 0, sizeof(f));
    f.st = st; f.fr = fr; f.obs = obs; f.n = n; f.kin = kin;
    for (j = 0; j < n; j++)
        used += iod_usable(&f, j, &t);
    if (used < 12)
        return SC_ENODATA;
    f.deg = used >= 60 ? IOD_DEGREE : 3;
    f.thr = INFINITY;
    if ((stt = iod_refit(&f)) < 0)
        return stt;
    for (pass = 0; pass < IOD_MAX_PASSES; pass++) {
        if ((stt = iod_screen(&f, used, rejected, first)) < 0)
            return stt;
        if (*rejected == 0 || *rejected == last)
            break;
        if (*rejected > IOD_MAX_REJECT_FRAC * used || used - *rejected < 12)
            return SC_ENODATA;
        last = *rejected;
        if ((stt = iod_refit(&f)) < 0)
            return stt;
    }
    if (*rejected > IOD_MAX_REJECT_FRAC * used)
        return SC_ENODATA;
    for (k = 0; k < 3; k++) {
        x0[k] = f.c[k][0];
        x0[3 + k] = f.c[k][1] / IOD_HALF_WINDOW_S;
    }
    return SC_OK;
}

int
sc_est_initial_orbit(const sc_station *st, const sc_iframe *fr,
                     const sc_obs *obs, int n, double x0[6])
{
    int rejected, first;
    return initial_orbit(st, fr, obs, n, NULL, x0, &rejected, &first);
}

/* ------------------------------------------------------------------------ */
/* one evaluation of the model at a parameter vector */

typedef struct {
    const sc_est_config *ec;
    const sc_station *st;
    const sc_iframe *fr;
    const sc_obs *obs;
    int n, np;
    sc_traj tr;
    double t_lo, t_hi;        /* span of the tags, s from T0 */
    double sig[3];            /* weighting sigmas */
    double w[3];              /* 1 / sig^2 */
    double thr[3];            /* editing thresholds (|residual|), inf = off */
    unsigned char *edit;
    unsigned char *flags;     /* where evaluate() writes each observation's
                                 SC_EDIT_* (NULL: nowhere) */
    unsigned char *fl_spare;  /* n bytes of work space (or NULL): with
                                 edit, the accepted iterate's flags and the
                                 trial's alternate between edit and this,
                                 so the solution's flags need no repeat
                                 evaluation */
    int stride;               /* every stride-th observation (first stage) */
    int has_sprior;           /* a state prior: its information */
    double sprior_w[6][6];    /* C^-1 (estimate.h note 6) */
    sc_obs_station *kin;      /* NULL, or the station's motion at each tag
                                 (t_s NaN until first needed): the tags do
                                 not move when dT is not estimated */
    int want;                 /* SC_OBS_WANT_STATE, or _PARTIALS with dT */
    sc_traj_node *work;       /* the caller's work space, work_cap nodes */
    int work_cap;
    int tr_valid;             /* tr is the propagation of tr_x over */
    double tr_x[6], tr_lo, tr_hi;  /* [tr_lo, tr_hi]: evaluating the same
                                 state again (after a stage or an editing
                                 round) reuses it, the same nodes bit for
                                 bit */
} est_ctx;

typedef struct {
    sc_normal ne;             /* data only */
    double chi2;              /* data + priors */
    double clip;              /* sum of w thr^2 over the edited components */
    double cost;              /* chi2 + clip: what the iteration minimises.
                                 An edited residual counts as its threshold,
                                 so the cost stays continuous when a point
                                 crosses it between two trials (dropping it
                                 instead made the cost jump by its w r^2, and
                                 a point hovering at the threshold froze the
                                 iteration: 30 iterations for 0.06 sigma) */
    double sum[3], sum2[3];
    double maxabs[3];         /* largest |residual| of the used points */
    double minedit[3];        /* smallest |residual| of the edited points */
    int used[3], edited[3];
} est_eval;

static void
add_priors(const est_ctx *c, const double p[], sc_normal *ne, double *chi2)
{
    int k;
    if (c->has_sprior) {
        double d[6], wd[6], q = 0.0;
        int i, j;
        for (i = 0; i < 6; i++)
            d[i] = c->ec->state_prior_x[i] - p[i];
        for (i = 0; i < 6; i++) {
            wd[i] = 0.0;
            for (j = 0; j < 6; j++)
                wd[i] += c->sprior_w[i][j] * d[j];
            q += d[i] * wd[i];
        }
        if (ne) {
            for (i = 0; i < 6; i++) {
                for (j = 0; j <= i; j++)
                    ne->n[i][j] += c->sprior_w[i][j];
                ne->b[i] += wd[i];
            }
            ne->chi2 += q;
        }
        if (chi2)
            *chi2 += q;
    }
    for (k = 0; k < c->np - 6; k++) {
        double s = c->ec->prior_sigma[k], d;
        if (!(s > 0.0))
            continue;
        d = c->ec->prior[k] - p[6 + k];
        if (ne)
            sc_normal_add_prior(ne, 6 + k, d, s);
        if (chi2)
            *chi2 += d * d / (s * s);
    }
}

/* residuals and the prediction of observation j (its partials are the
 * rows: [pr->dh_dx0[i], the unit vector of bias i, (-pr->rate[i]: dT)]);
 * returns status */
static int
obs_rows(const est_ctx *c, const double p[], int j, double r[3], sc_obs_pred *pr)
{
    const sc_obs *o = &c->obs[j];
    double dt = c->np > 9 ? p[SC_P_DT] : 0.0;
    double t = sc_time_diff(o->t, c->fr->t0) - dt;
    int stt;

    if (c->kin) {
        sc_obs_station *ks = &c->kin[j];
        if (!(ks->t_s == t) && (stt = sc_obs_station_at(c->fr, c->st, t, ks)) < 0)
            return stt;
        stt = sc_obs_predict_at(&c->ec->obs, c->st, c->fr, &c->tr, ks, c->want, pr);
    } else {
        stt = sc_obs_predict(&c->ec->obs, c->st, c->fr, &c->tr, t, c->want, pr);
    }
    if (stt < 0)
        return stt;
    r[0] = o->range_m - (pr->range_m + p[SC_P_R0]);
    r[1] = sc_wrap_pi(o->az_rad - (pr->az_rad + p[SC_P_A0]));
    r[2] = o->el_rad - (pr->el_rad + p[SC_P_E0]);
    return SC_OK;
}

static int
component_missing(const sc_obs *o, int i)
{
    return i == 0 ? (o->flags & SC_OBS_NO_RANGE) != 0 : (o->flags & SC_OBS_NO_ANGLES) != 0;
}

/*
 * The rows of one observation's used components (bit i of `used`: 0 R,
 * 1 A, 2 E) into the normals, using the shape of H: [g (6 state
 * partials), the unit vector of bias i, (-rate: dT)].  The same sums as
 * sc_normal_add_row per row without its multiplications by the bias
 * columns' zeros (21 + 6 + 1 multiply-adds instead of 45, 55 with dT),
 * and the rows fused: each element of the state block is loaded and
 * stored once per observation, its terms added in the component order,
 * so the sums are bit for bit those of the rows one after the other (all
 * three components, the common case, written out: the same sums in the
 * same order, without the index table).
 */
static void
add_rows(sc_normal *ne, const sc_obs_pred *pr, const double r[3], const double w[3],
         unsigned used)
{
    const double (*h)[6] = pr->dh_dx0;
    double wg[3][6];
    int a, b, i, m = 0, id[3];
    for (i = 0; i < 3; i++) {
        if (!(used & (1u << i)))
            continue;
        id[m++] = i;
        for (a = 0; a < 6; a++)
            wg[i][a] = w[i] * h[i][a];
    }
    if (m == 3) {
        /* every sum in the order of the general case below */
        for (a = 0; a < 6; a++) {
            double wa0 = wg[0][a], wa1 = wg[1][a], wa2 = wg[2][a];
            for (b = 0; b <= a; b++) {
                double v = ne->n[a][b];
                v += wa0 * h[0][b];
                v += wa1 * h[1][b];
                v += wa2 * h[2][b];
                ne->n[a][b] = v;
            }
            ne->b[a] = ((ne->b[a] + wa0 * r[0]) + wa1 * r[1]) + wa2 * r[2];
        }
        for (i = 0; i < 3; i++) {
            double *nb = ne->n[6 + i];
            for (a = 0; a < 6; a++)
                nb[a] += wg[i][a];
            nb[6 + i] += w[i];
            ne->b[6 + i] += w[i] * r[i];
        }
        if (ne->np > 9) {
            double *nd = ne->n[SC_P_DT];
            for (i = 0; i < 3; i++) {
                double d = -pr->rate[i], wd = w[i] * d;
                for (a = 0; a < 6; a++)
                    nd[a] += wd * h[i][a];
                nd[6 + i] += wd;
                nd[SC_P_DT] += wd * d;
                ne->b[SC_P_DT] += wd * r[i];
            }
        }
        for (i = 0; i < 3; i++)
            ne->chi2 += w[i] * r[i] * r[i];
        ne->n_rows += 3;
        return;
    } else {
        for (a = 0; a < 6; a++)
            for (b = 0; b <= a; b++)
                for (i = 0; i < m; i++)
                    ne->n[a][b] += wg[id[i]][a] * h[id[i]][b];
    }
    for (a = 0; a < 6; a++)
        for (i = 0; i < m; i++)
            ne->b[a] += wg[id[i]][a] * r[id[i]];
    for (i = 0; i < m; i++) {
        int k = id[i], bi = 6 + k;
        for (a = 0; a < 6; a++)
            ne->n[bi][a] += wg[k][a];
        ne->n[bi][bi] += w[k];
        ne->b[bi] += w[k] * r[k];
    }
    if (ne->np > 9) {
        for (i = 0; i < m; i++) {
            int k = id[i];
            double d = -pr->rate[k], wd = w[k] * d;
            for (a = 0; a < 6; a++)
                ne->n[SC_P_DT][a] += wd * h[k][a];
            ne->n[SC_P_DT][6 + k] += wd;
            ne->n[SC_P_DT][SC_P_DT] += wd * d;
            ne->b[SC_P_DT] += wd * r[k];
        }
    }
    for (i = 0; i < m; i++)
        ne->chi2 += w[id[i]] * r[id[i]] * r[id[i]];
    ne->n_rows += m;
}

/* the trajectory from p[0..5] over [lo, hi] into c->tr, unless c->tr
 * already is that one */
static int
propagate(est_ctx *c, const double p[], double lo, double hi)
{
    sc_accel_fn f = c->ec->prop.method == SC_PROP_TWO_BODY ? NULL : sc_force_accel_cb;
    int stt;
    if (c->tr_valid && lo == c->tr_lo && hi == c->tr_hi && !memcmp(p, c->tr_x, sizeof c->tr_x))
        return SC_OK;
    c->tr_valid = 0;
    stt = sc_propagate(&c->ec->prop, f, (void *)c->ec->force, p, 0.0, lo, hi, &c->tr);
    if (stt == SC_EFULL && c->kin) {
        /* the tags' share of the work space was wanted for the nodes: the
         * solve goes on without it (the same numbers, computed per call) */
        c->kin = NULL;
        c->fl_spare = c->flags = NULL;   /* the final flags by a repeat */
        if (sc_traj_init(&c->tr, c->work, c->work_cap) < 0)
            return SC_EINVAL;
        stt = sc_propagate(&c->ec->prop, f, (void *)c->ec->force, p, 0.0, lo, hi, &c->tr);
    }
    if (stt != SC_OK)
        return stt;
    memcpy(c->tr_x, p, sizeof c->tr_x);
    c->tr_lo = lo;
    c->tr_hi = hi;
    c->tr_valid = 1;
    return SC_OK;
}

static int
evaluate(est_ctx *c, const double p[], est_eval *ev)
{
    double pad = 1.0 + (c->np > 9 ? fabs(p[SC_P_DT]) : 0.0);
    double lo = c->t_lo - pad < 0.0 ? c->t_lo - pad : 0.0;
    double hi = c->t_hi + pad > 0.0 ? c->t_hi + pad : 0.0;
    int j, i, stt;

    memset(ev, 0, sizeof(*ev));
    sc_normal_reset(&ev->ne, c->np);
    stt = propagate(c, p, lo, hi);
    if (stt < 0)
        return stt;
    for (j = 0; j < c->n; j += c->stride) {
        double r[3];
        sc_obs_pred pr;
        unsigned char fl = 0;
        unsigned used = 0;
        stt = obs_rows(c, p, j, r, &pr);
        if (stt < 0)
            return stt;
        for (i = 0; i < 3; i++) {
            if (component_missing(&c->obs[j], i))
                continue;
            if (!isfinite(r[i]))
                return SC_EINVAL;
            if (fabs(r[i]) > c->thr[i]) {
                fl |= (unsigned char)(1u << i);
                if (ev->edited[i] == 0 || fabs(r[i]) < ev->minedit[i])
                    ev->minedit[i] = fabs(r[i]);
                ev->edited[i]++;
                ev->clip += c->w[i] * c->thr[i] * c->thr[i];
                continue;
            }
            used |= 1u << i;
            ev->sum[i] += r[i];
            ev->sum2[i] += r[i] * r[i];
            if (fabs(r[i]) > ev->maxabs[i])
                ev->maxabs[i] = fabs(r[i]);
            ev->used[i]++;
        }
        add_rows(&ev->ne, &pr, r, c->w, used);
        if (c->flags)
            c->flags[j] = fl;
    }
    ev->chi2 = ev->ne.chi2;
    add_priors(c, p, NULL, &ev->chi2);
    ev->cost = ev->chi2 + ev->clip;
    return SC_OK;
}

static double
comp_rms(const est_eval *ev, int i)
{
    return ev->used[i] > 0 ? sqrt(ev->sum2[i] / ev->used[i]) : 0.0;
}

/* ------------------------------------------------------------------------ */
/* results */

static void
set_warnings(const est_ctx *c, sc_est_result *res)
{
    int k;
    res->warn = 0;
    if (res->max_el_rad < c->ec->low_el_rad)
        res->warn |= SC_EST_WARN_LOW_ELEVATION;
    for (k = 0; k < c->np - 6; k++)
        if (res->bias_orbit_corr[k] > 0.99)
            res->warn |= SC_EST_WARN_BIAS_CORRELATED;
    if (res->sigma0_sq > 4.0)
        res->warn |= SC_EST_WARN_HIGH_VARIANCE;
    for (k = 0; k < 3; k++) {
        int tot = res->n_used[k] + res->n_edited[k];
        if (tot > 0 && res->n_edited[k] > c->ec->many_edited_frac * tot)
            res->warn |= SC_EST_WARN_MANY_EDITED;
    }
    if (res->rcond < 1e-10)
        res->warn |= SC_EST_WARN_ILL_CONDITIONED;
}

/* multiple correlation of parameter i with parameters 0..5 */
static double
multiple_corr(double cov[][SC_NP_MAX], int i)
{
    sc_normal ss;
    double sol[SC_NP_MAX], v = 0.0;
    int a, b;
    sc_normal_reset(&ss, 6);
    for (a = 0; a < 6; a++) {
        for (b = 0; b <= a; b++)
            ss.n[a][b] = cov[a][b];
        ss.b[a] = cov[a][i];
    }
    if (sc_normal_solve(&ss, 0.0, 0.0, sol, NULL, NULL) != SC_OK || !(cov[i][i] > 0))
        return 1.0;
    for (a = 0; a < 6; a++)
        v += cov[i][a] * sol[a];
    v /= cov[i][i];
    return v > 1.0 ? 1.0 : (v < 0.0 ? 0.0 : sqrt(v));
}

static void
fill_result(const est_ctx *c, const double p[], const est_eval *ev,
            double cov[][SC_NP_MAX], double rcond, sc_est_result *res)
{
    int i, k;
    long rows = ev->used[0] + ev->used[1] + ev->used[2];
    res->np = c->np;
    for (k = 0; k < 6; k++)
        res->x0[k] = p[k];
    for (k = 0; k < 4; k++)
        res->bias[k] = 6 + k < c->np ? p[6 + k] : 0.0;
    for (i = 0; i < c->np; i++) {
        res->sigma[i] = sqrt(cov[i][i]);
        for (k = 0; k < c->np; k++)
            res->cov[i][k] = cov[i][k];
    }
    for (i = 0; i < c->np; i++)
        for (k = 0; k < c->np; k++)
            res->corr[i][k] = cov[i][k] / (res->sigma[i] * res->sigma[k]);
    for (k = 0; k < c->np - 6; k++)
        res->bias_orbit_corr[k] = multiple_corr(cov, 6 + k);
    res->sigma0_sq = rows > c->np ? ev->chi2 / (double)(rows - c->np) : 0.0;
    res->rcond = rcond;
    for (i = 0; i < 3; i++) {
        res->n_used[i] = ev->used[i];
        res->n_edited[i] = ev->edited[i];
        res->mean[i] = ev->used[i] ? ev->sum[i] / ev->used[i] : 0.0;
        res->rms[i] = comp_rms(ev, i);
        res->weight_sigma[i] = c->sig[i];
    }
    if (c->has_sprior) {
        /* the bias information given the prior too (estimate.h note 6) */
        sc_normal ne = ev->ne;
        int a, b;
        for (a = 0; a < 6; a++)
            for (b = 0; b <= a; b++)
                ne.n[a][b] += c->sprior_w[a][b];
        sc_normal_reduce(&ne, 6, &res->reduced);
    } else {
        sc_normal_reduce(&ev->ne, 6, &res->reduced);
    }
    set_warnings(c, res);
}

/* ------------------------------------------------------------------------ */
/* the solve */

/* spread of the measurements: a satellite moves, a stuck unit does not */
static int
constant_data(const sc_obs *obs, int n)
{
    double rmin = obs[0].range_m, rmax = rmin, amax = 0.0, emin = obs[0].el_rad, emax = emin;
    int j;
    for (j = 1; j < n; j++) {
        double da = fabs(sc_wrap_pi(obs[j].az_rad - obs[0].az_rad));
        rmin = fmin(rmin, obs[j].range_m);
        rmax = fmax(rmax, obs[j].range_m);
        emin = fmin(emin, obs[j].el_rad);
        emax = fmax(emax, obs[j].el_rad);
        amax = fmax(amax, da);
    }
    /* a LEO moves kilometres and milliradians in seconds: 1 m and 1e-6 rad
     * over the whole arc is a frozen output, not a pass */
    return rmax - rmin < 1.0 && amax < 1e-6 && emax - emin < 1e-6;
}

static int
check_input(const sc_est_config *ec, const sc_station *st, const sc_iframe *fr,
            const sc_obs *obs, int n, double *t_lo, double *t_hi, sc_est_result *res)
{
    int j, usable = 0;
    if (!(ec->sigma_range_m > 0) || !(ec->sigma_az_rad > 0) || !(ec->sigma_el_rad > 0))
        return res->why = "weights: every sigma must be > 0", SC_EINVAL;
    /* note 5: the azimuth zero is not separable from the orbit at a pole */
    if (!(fabs(cos(st->lat_rad + st->xi_rad)) >= SC_EST_POLE_COS_MIN))
        return res->why = "station within 0.57 deg of a pole: the azimuth zero cannot be "
                          "told from the orbit's node (sc_estimate note 5)",
               SC_ESINGULAR;
    for (j = 0; j < n; j++) {
        if (!isfinite(obs[j].range_m) || !isfinite(obs[j].az_rad) ||
            !isfinite(obs[j].el_rad) || !isfinite(obs[j].t.f))
            return res->bad_obs = j, res->why = "non-finite observation (NaN or infinity)",
                   SC_EINVAL;
        /* tags strictly increase (sc_estimate note 4): a repeated tag is
         * refused, not dropped, as the file readers refuse it */
        if (j > 0 && !(sc_time_diff(obs[j].t, obs[j - 1].t) > 0.0))
            return res->bad_obs = j,
                   res->why = "time tag not after the previous one (duplicated or out of "
                              "order; bad_obs is its index)",
                   SC_EINVAL;
        if ((obs[j].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
            (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            usable++;
        if (obs[j].el_rad > res->max_el_rad)
            res->max_el_rad = obs[j].el_rad;
    }
    if (usable < (ec->min_obs > 4 ? ec->min_obs : 4))
        return res->why = "too few usable observations", SC_ENODATA;
    *t_lo = sc_time_diff(obs[0].t, fr->t0);
    *t_hi = sc_time_diff(obs[n - 1].t, fr->t0);
    res->arc_s = *t_hi - *t_lo;
    if (res->arc_s < ec->min_arc_s)
        return res->why = "arc too short", SC_ENODATA;
    if (constant_data(obs, n))
        return res->why = "observations constant over the arc: no satellite motion", SC_ENODATA;
    if (res->max_el_rad < ec->min_max_el_rad)
        return res->why = "pass too low: its highest elevation is below the single-pass "
                          "minimum (min_max_el), the biases would not be determined",
               SC_ENODATA;
    return SC_OK;
}

/*
 * Gross samples anywhere in the pass (the initial orbit sees only its
 * +-150 s window; a range of 9e7 m at the pass's ends, ungated, still took
 * the first round 2e5 sigma away): a sample is gross in a channel when it
 * lies farther than floor + (accel / 2) |(t - ta)(t - tb)| from every line
 * through two neighbours a, b around it ((j-2, j-1), (j-1, j+1), (j+1,
 * j+2), those with the channel): the error bound of linear interpolation
 * for a second derivative below accel.  Each channel on its own, because
 * a constant bias leaves a channel as smooth as it was, while the measured
 * positions of a biased zenith pass are not smooth at all (an elevation
 * bias of 50 mrad turns with the azimuth: 50 km/s^2 at 1 Hz).  Range: 10
 * km and 500 m/s^2 (a LEO's range acceleration is below v^2 / range ~ 120
 * m/s^2); elevation and azimuth x cos(elevation) (the angle on the sky):
 * 0.1 rad and 1 rad/s^2 (an 89.5-degree pass: 0.01 and 0.07 rad/s^2).  The
 * noise (5 m, 0.14 mrad, tripled by extrapolation) stays far below the
 * floors.  One bad sample makes its neighbours' lines through it miss, but
 * their third line agrees.
 */
#define GROSS_RANGE_FLOOR_M 1e4
#define GROSS_RANGE_ACCEL_M_S2 500.0
#define GROSS_ANGLE_FLOOR_RAD 0.1
#define GROSS_ANGLE_ACCEL_RAD_S2 1.0

/* channel c (0 range, 1 azimuth, 2 elevation) of o; the azimuth as the
 * wrapped difference from ref's */
static double
channel(const sc_obs *o, const sc_obs *ref, int c)
{
    return c == 0 ? o->range_m : c == 2 ? o->el_rad : sc_wrap_pi(o->az_rad - ref->az_rad);
}

static int
has_channel(const sc_obs *o, int c)
{
    return !(o->flags & (c == 0 ? SC_OBS_NO_RANGE : SC_OBS_NO_ANGLES));
}

/* is channel c of obs[j] off every line through two of its neighbours?
 * (azimuth: the miss times cos(elevation), the angle on the sky) */
static int
gross_in(const sc_obs *obs, int n, int j, int c)
{
    static const int pair[3][2] = {{-2, -1}, {-1, 1}, {1, 2}};
    double floor_ = c ? GROSS_ANGLE_FLOOR_RAD : GROSS_RANGE_FLOOR_M;
    double accel = c ? GROSS_ANGLE_ACCEL_RAD_S2 : GROSS_RANGE_ACCEL_M_S2;
    double x = channel(&obs[j], &obs[j], c), scale = c == 1 ? fabs(cos(obs[j].el_rad)) : 1.0;
    int k, lines = 0, off = 0;
    for (k = 0; k < 3; k++) {
        int a = j + pair[k][0], b = j + pair[k][1];
        double ta, tb, xa, xb, miss;
        if (a < 0 || b >= n || !has_channel(&obs[a], c) || !has_channel(&obs[b], c))
            continue;
        ta = sc_time_diff(obs[a].t, obs[j].t);
        tb = sc_time_diff(obs[b].t, obs[j].t);
        xa = channel(&obs[a], &obs[j], c);
        xb = channel(&obs[b], &obs[j], c);
        miss = scale * fabs(x - (xa + (-ta / (tb - ta)) * (xb - xa)));
        lines++;
        off += !(miss <= floor_ + 0.5 * accel * fabs(ta * tb));
    }
    return lines > 0 && off == lines;
}

static int
count_gross(const sc_obs *obs, int n)
{
    int j, c, gross = 0;
    for (j = 0; j < n; j++) {
        int any = 0;
        for (c = 0; c < 3; c++)
            any |= has_channel(&obs[j], c) && gross_in(obs, n, j, c);
        gross += any;
    }
    return gross;
}

/* largest step relative to the formal sigma */
static double
step_ratio(const double dp[], double cov[][SC_NP_MAX], int np)
{
    double m = 0.0;
    int i;
    for (i = 0; i < np; i++) {
        double s = sqrt(cov[i][i]), q = s > 0 ? fabs(dp[i]) / s : INFINITY;
        if (q > m)
            m = q;
    }
    return m;
}

/*
 * New editing thresholds k max(rms, sigma) from the residuals at the
 * solution; returns 1 if the set of edited points would change (a used
 * point now beyond its threshold, or an edited one that may come back), so
 * that another round of iterations is needed.
 */
static int
update_thresholds(est_ctx *c, const est_eval *ev)
{
    int i, changed = 0;
    for (i = 0; i < 3; i++) {
        double s = comp_rms(ev, i), thr;
        if (s < c->sig[i])
            s = c->sig[i];
        thr = c->ec->edit_k * s;
        /* another round only if the new threshold changes which points
         * are edited: a used point beyond it, or an edited one within */
        if (ev->maxabs[i] > thr || (ev->edited[i] > 0 && ev->minedit[i] <= thr))
            changed = 1;
        c->thr[i] = thr;
    }
    return changed;
}

/* the first stage fits the orbit to at most ORBIT_STAGE_OBS observations
 * spread evenly over the pass: it only has to bring the orbit near the
 * biased track, and a 100 Hz pass would pay for it in full otherwise */
#define ORBIT_STAGE_OBS 500

static int
orbit_stage_stride(int n)
{
    return n > ORBIT_STAGE_OBS ? (n + ORBIT_STAGE_OBS - 1) / ORBIT_STAGE_OBS : 1;
}

static int
solve_step(est_ctx *c, const double p[], const est_eval *ev, double lambda,
           double dp[], double cov[][SC_NP_MAX], double *rcond)
{
    sc_normal ne = ev->ne;
    add_priors(c, p, &ne, NULL);
    return sc_normal_solve(&ne, lambda, c->ec->rcond_min, dp, cov, rcond);
}

/* the generator of the azimuth valley at p: d(state)/d(turn) for the
 * trajectory turned right-handed about the station's vertical through the
 * station (which lowers every true azimuth by the angle and keeps range and
 * elevation) */
static void
valley_generator(const est_ctx *c, const double p[], double w[6])
{
    const sc_station *st = c->st;
    double u[3], d[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = st->r_lp[k][1];
        d[k] = p[k] - st->r_ecef_m[k];
    }
    w[0] = u[1] * d[2] - u[2] * d[1];
    w[1] = u[2] * d[0] - u[0] * d[2];
    w[2] = u[0] * d[1] - u[1] * d[0];
    w[3] = u[1] * p[5] - u[2] * p[4];
    w[4] = u[2] * p[3] - u[0] * p[5];
    w[5] = u[0] * p[4] - u[1] * p[3];
}

/*
 * The topocentric chart of the state at the current iterate: position from
 * the station S as range R along the line of sight u, and small turns
 * alpha (toward e1, horizontal) and beta (toward e2, the elevation
 * direction) of that line; velocity as (Rdot, R alphadot, R betadot) on
 * the turned frame (u, e1, e2).  A step of the biases is mimicked by the
 * orbit mostly through such turns and range changes; in Cartesian
 * coordinates a turn of 20 mrad at 1500 km is a straight 30 km step that
 * also lengthens the range by 300 m, in the chart it is one coordinate.
 */
typedef struct {
    double u[3], e1[3], e2[3];
    double range, rdot, adot, bdot;  /* m, m/s, rad/s, rad/s */
} est_chart;

static void
chart_at(const est_ctx *c, const double p[], est_chart *ch)
{
    const sc_station *st = c->st;
    double up[3], n;
    int k;
    for (k = 0; k < 3; k++) {
        ch->u[k] = p[k] - st->r_ecef_m[k];
        up[k] = st->r_lp[k][1];
    }
    ch->range = sqrt(ch->u[0] * ch->u[0] + ch->u[1] * ch->u[1] + ch->u[2] * ch->u[2]);
    for (k = 0; k < 3; k++)
        ch->u[k] /= ch->range;
    ch->e1[0] = up[1] * ch->u[2] - up[2] * ch->u[1];
    ch->e1[1] = up[2] * ch->u[0] - up[0] * ch->u[2];
    ch->e1[2] = up[0] * ch->u[1] - up[1] * ch->u[0];
    n = sqrt(ch->e1[0] * ch->e1[0] + ch->e1[1] * ch->e1[1] + ch->e1[2] * ch->e1[2]);
    if (n < 1e-6) {
        /* the line of sight at the zenith: any horizontal direction */
        for (k = 0; k < 3; k++)
            ch->e1[k] = st->r_lp[k][0];
        n = 1.0;
    }
    for (k = 0; k < 3; k++)
        ch->e1[k] /= n;
    ch->e2[0] = ch->u[1] * ch->e1[2] - ch->u[2] * ch->e1[1];
    ch->e2[1] = ch->u[2] * ch->e1[0] - ch->u[0] * ch->e1[2];
    ch->e2[2] = ch->u[0] * ch->e1[1] - ch->u[1] * ch->e1[0];
    ch->rdot = ch->adot = ch->bdot = 0.0;
    for (k = 0; k < 3; k++) {
        ch->rdot += p[3 + k] * ch->u[k];
        ch->adot += p[3 + k] * ch->e1[k] / ch->range;
        ch->bdot += p[3 + k] * ch->e2[k] / ch->range;
    }
}

/* t[i][j] = d(state_i)/d(chart_j) at the chart's base point */
static void
chart_jacobian(const est_chart *ch, double t[][SC_NP_MAX])
{
    double r = ch->range;
    int k;
    for (k = 0; k < 3; k++) {
        t[k][0] = ch->u[k];
        t[k][1] = r * ch->e1[k];
        t[k][2] = r * ch->e2[k];
        t[k][3] = t[k][4] = t[k][5] = 0.0;
        t[3 + k][0] = ch->adot * ch->e1[k] + ch->bdot * ch->e2[k];
        t[3 + k][1] = ch->rdot * ch->e1[k] - r * ch->adot * ch->u[k];
        t[3 + k][2] = ch->rdot * ch->e2[k] - r * ch->bdot * ch->u[k];
        t[3 + k][3] = ch->u[k];
        t[3 + k][4] = r * ch->e1[k];
        t[3 + k][5] = r * ch->e2[k];
    }
}

/* the state at chart coordinates dq[0..5] from the base point */
static void
chart_apply(const est_chart *ch, const sc_station *st, const double dq[], double x[6])
{
    double th = hypot(dq[1], dq[2]), u[3], e1[3], e2[3], kv[3], r = ch->range + dq[0];
    double cs = cos(th), sn = sin(th), ra = r * (ch->adot + dq[4]),
           rb = r * (ch->bdot + dq[5]), rd = ch->rdot + dq[3];
    int k;
    for (k = 0; k < 3; k++)
        kv[k] = th > 0.0 ? (dq[1] * ch->e1[k] + dq[2] * ch->e2[k]) / th : 0.0;
    /* the turn in the plane (u, k) by th: u -> cos u + sin k, k -> cos k -
     * sin u, the normal to that plane unchanged */
    {
        double k1 = th > 0.0 ? dq[1] / th : 0.0, k2 = th > 0.0 ? dq[2] / th : 0.0;
        for (k = 0; k < 3; k++) {
            double kk = cs * kv[k] - sn * ch->u[k];
            u[k] = cs * ch->u[k] + sn * kv[k];
            /* e1 = k1 k + (e1 - k1 k): only its k part turns */
            e1[k] = ch->e1[k] + k1 * (kk - kv[k]);
            e2[k] = ch->e2[k] + k2 * (kk - kv[k]);
        }
    }
    for (k = 0; k < 3; k++) {
        x[k] = st->r_ecef_m[k] + r * u[k];
        x[3 + k] = rd * u[k] + ra * e1[k] + rb * e2[k];
    }
}

static void
transform_normal(sc_normal *ne, double t[][SC_NP_MAX])
{
    double m[SC_NP_MAX][SC_NP_MAX], mt[SC_NP_MAX][SC_NP_MAX], b[SC_NP_MAX];
    int i, j, k, np = ne->np;
    sc_normal_full(ne, m);
    for (i = 0; i < np; i++)
        for (j = 0; j < np; j++) {
            mt[i][j] = 0.0;
            for (k = 0; k < np; k++)
                mt[i][j] += m[i][k] * t[k][j];
        }
    for (i = 0; i < np; i++) {
        b[i] = 0.0;
        for (k = 0; k < np; k++)
            b[i] += t[k][i] * ne->b[k];
        for (j = 0; j <= i; j++) {
            double v = 0.0;
            for (k = 0; k < np; k++)
                v += t[k][i] * mt[k][j];
            ne->n[i][j] = v;
        }
    }
    for (i = 0; i < np; i++)
        ne->b[i] = b[i];
}

/* the cost reduction the linear model predicts for the step dq of the
 * normal system ne: 2 b'dq - dq' N dq (ne's lower triangle) */
static double
predicted_reduction(const sc_normal *ne, const double dq[])
{
    double r = 0.0;
    int i, k;
    for (i = 0; i < ne->np; i++) {
        r += 2.0 * ne->b[i] * dq[i] - ne->n[i][i] * dq[i] * dq[i];
        for (k = 0; k < i; k++)
            r -= 2.0 * ne->n[i][k] * dq[i] * dq[k];
    }
    return r;
}

static int
solve_valley(est_ctx *c, const double p[], const est_eval *ev, double lambda,
             int orbit_only, double dq[], double cov[][SC_NP_MAX], double *rcond,
             double *pred)
{
    sc_normal ne = ev->ne;
    double w[6], t[SC_NP_MAX][SC_NP_MAX];
    est_chart ch;
    int i, k;
    add_priors(c, p, &ne, NULL);
    for (i = 0; i < c->np; i++)
        for (k = 0; k < c->np; k++)
            t[i][k] = i == k ? 1.0 : 0.0;
    if (c->ec->solve_flags & SC_EST_CHART) {
        chart_at(c, p, &ch);
        chart_jacobian(&ch, t);
    }
    if (c->ec->solve_flags & SC_EST_TURN) {
        valley_generator(c, p, w);
        for (i = 0; i < 6; i++)
            t[i][SC_P_A0] = w[i];
    }
    transform_normal(&ne, t);
    if (orbit_only) {
        /* the state block alone: the biases held */
        int st;
        ne.np = 6;
        st = sc_normal_solve(&ne, lambda, c->ec->rcond_min, dq, cov, rcond);
        if (st < 0)
            return st;
        if (pred)
            *pred = predicted_reduction(&ne, dq);
        for (i = 6; i < c->np; i++) {
            dq[i] = 0.0;
            for (k = 0; k < c->np; k++)
                cov[i][k] = cov[k][i] = i == k ? 1.0 : 0.0;
        }
        return SC_OK;
    }
    i = sc_normal_solve(&ne, lambda, c->ec->rcond_min, dq, cov, rcond);
    if (i == SC_OK && pred)
        *pred = predicted_reduction(&ne, dq);
    return i;
}

/* p + dq, dq in the coordinates of solve_step: the state stepped in the
 * chart (or in Cartesian coordinates), then turned by dA0 about the
 * station's vertical (Rodrigues' formula); the biases added */
static void
step_apply(const est_ctx *c, const double p[], const double dq[], double out[])
{
    const sc_station *st = c->st;
    double th = (c->ec->solve_flags & SC_EST_TURN) ? dq[SC_P_A0] : 0.0;
    double u[3], x[6], cs = cos(th), sn = sin(th);
    int k, j;
    for (k = 0; k < 3; k++)
        u[k] = st->r_lp[k][1];
    if (c->ec->solve_flags & SC_EST_CHART) {
        est_chart ch;
        chart_at(c, p, &ch);
        chart_apply(&ch, st, dq, x);
    } else {
        for (k = 0; k < 6; k++)
            x[k] = p[k] + dq[k];
    }
    for (k = 0; k < 3; k++)
        x[k] -= st->r_ecef_m[k];
    for (j = 0; j < 6; j += 3) {
        double *v = x + j, ud = u[0] * v[0] + u[1] * v[1] + u[2] * v[2], uxv[3];
        uxv[0] = u[1] * v[2] - u[2] * v[1];
        uxv[1] = u[2] * v[0] - u[0] * v[2];
        uxv[2] = u[0] * v[1] - u[1] * v[0];
        for (k = 0; k < 3; k++)
            out[j + k] = v[k] * cs + uxv[k] * sn + u[k] * ud * (1.0 - cs) +
                         (j == 0 ? st->r_ecef_m[k] : 0.0);
    }
    for (k = 6; k < c->np; k++)
        out[k] = p[k] + dq[k];
}

typedef struct {
    est_ctx *c;
    double p[SC_NP_MAX];      /* the current point and its evaluation */
    est_eval ev;
    double dp[SC_NP_MAX];     /* the step from p (solve_valley's coordinates) */
    double ptry[SC_NP_MAX];   /* p + dp and its evaluation */
    est_eval trial;
    int reweighted;
    double last[SC_NP_MAX];   /* the last accepted undamped step, in formal
                                 sigmas (0: none) */
    int sub_iterations;       /* on the subsample after the first stage */
    unsigned char *fl_acc;    /* the flags of p's evaluation (ev), and */
    unsigned char *fl_try;    /* where the next evaluation writes (c->flags);
                                 both NULL without edit or c->fl_spare */
    int stale;                /* 1: p was moved by a converged step without
                                 being evaluated (lm_settle), ev is the
                                 evaluation one step before */
    double reach;             /* that step's length in the normal matrix's
                                 metric, sqrt(dp' N dp) */
} est_state;

/* the evaluation in c->flags became the current point's */
static void
flags_accepted(est_state *s)
{
    unsigned char *t = s->fl_acc;
    if (!s->fl_try || !s->c->flags)
        return;
    s->fl_acc = s->fl_try;
    s->fl_try = t;
    s->c->flags = t;
}


/*
 * Where the valley is flat and the data disagree with the model (a
 * pipeline round whose refraction was taken at a poor E0), the neglected
 * second-order term of the Hessian can be most of the Gauss-Newton one
 * along the valley, and the undamped iteration overshoots by a constant
 * factor: each step the last one reversed and shortened by r (measured
 * r = 0.77, 30 iterations to go nowhere).  The fixed point of such an
 * iteration lies at dp / (1 + r) (Aitken's extrapolation of a linearly
 * converging sequence), so a step that reverses the last one (cosine below
 * -0.9, in formal sigmas) is shortened so.  The step is remembered in
 * formal sigmas of the current coordinates (which turn little between
 * iterations).
 */
static void
damp_oscillation(const sc_lm *lm, est_state *s, double dp[], double cov[][SC_NP_MAX],
                 double *pred)
{
    double z[SC_NP_MAX], zz = 0.0, ll = 0.0, zl = 0.0, r;
    int i, np = s->c->np;
    for (i = 0; i < np; i++) {
        double sg = sqrt(cov[i][i]);
        z[i] = sg > 0.0 ? dp[i] / sg : 0.0;
        zz += z[i] * z[i];
        ll += s->last[i] * s->last[i];
        zl += z[i] * s->last[i];
    }
    if (lm->lambda == 0.0 && !lm->staged && ll > 0.0 && zz > 0.0 &&
        zl < -0.9 * sqrt(zz * ll) && zz < ll) {
        r = sqrt(zz / ll);
        for (i = 0; i < np; i++) {
            dp[i] /= 1.0 + r;
            z[i] /= 1.0 + r;
        }
        *pred /= 1.0 + r;
    }
    for (i = 0; i < np; i++)
        s->last[i] = lm->lambda == 0.0 ? z[i] : 0.0;
}

/* ---- the callbacks of the LM core (lm.h) ---- */

static int
lm_step(sc_lm *lm, double *q, double *pred)
{
    est_state *s = lm->ctx;
    double cov[SC_NP_MAX][SC_NP_MAX], rc;
    int stt = solve_valley(s->c, s->p, &s->ev, lm->lambda, lm->staged, s->dp, cov, &rc, pred);
    if (stt < 0)
        return stt;
    *q = step_ratio(s->dp, cov, s->c->np);
    damp_oscillation(lm, s, s->dp, cov, pred);
    return SC_OK;
}

static int
lm_trial(sc_lm *lm, double *cost)
{
    est_state *s = lm->ctx;
    int stt;
    step_apply(s->c, s->p, s->dp, s->ptry);
    stt = evaluate(s->c, s->ptry, &s->trial);
    *cost = s->trial.cost;
    return stt;
}

static void
lm_accept(sc_lm *lm)
{
    est_state *s = lm->ctx;
    memcpy(s->p, s->ptry, sizeof(s->p));
    s->ev = s->trial;
    flags_accepted(s);
}

/*
 * A worse trial: the step in the biases may be right and the orbit off the
 * curved valley floor by the step's second-order terms; one orbit-only
 * step from the trial, with its biases held, puts it back (a second-order
 * correction), and is kept if it gains a quarter of what the step promised
 * (a corrected step that barely improves would creep).
 */
static int
lm_rescue(sc_lm *lm, double pred)
{
    est_state *s = lm->ctx;
    est_ctx *c = s->c;
    double dq2[SC_NP_MAX], cov2[SC_NP_MAX][SC_NP_MAX], rc2, p2[SC_NP_MAX];
    est_eval t2;
    if (!(c->ec->solve_flags & SC_EST_CORRECT) ||
        solve_valley(c, s->ptry, &s->trial, 0.0, 1, dq2, cov2, &rc2, NULL) != SC_OK)
        return 0;
    step_apply(c, s->ptry, dq2, p2);
    if (evaluate(c, p2, &t2) != SC_OK || !(s->ev.cost - t2.cost >= 0.25 * pred))
        return 0;
    memcpy(s->p, p2, sizeof(p2));
    s->ev = t2;
    flags_accepted(s);
    lm->cost = t2.cost;
    return 1;
}

static int
lm_reevaluate(sc_lm *lm)
{
    est_state *s = lm->ctx;
    int stt = evaluate(s->c, s->p, &s->ev);
    flags_accepted(s);
    lm->cost = s->ev.cost;
    s->stale = 0;
    return stt;
}

/*
 * Convergence without the last evaluation.  The converged Gauss-Newton
 * step (below conv_tol formal sigmas) used to be evaluated only to be
 * accepted: its cost is not compared, and what the evaluation gave was the
 * normal matrix, the residual statistics and the edit flags one tiny step
 * further.  Now the point moves by the step (the same state as before, bit
 * for bit) and keeps the evaluation it was computed from: the covariance
 * is the last linearisation's (a step of 1e-3 sigma changes it by far less
 * than 1e-6 of itself), the edit flags and counts are the same whenever no
 * residual can cross a threshold over the step (same_set), the residual
 * statistics (rms, mean, chi2) are those one step before.  Whatever needs
 * the residuals at the new point (an edit round that may change the set,
 * a reweighting round) first evaluates there (lm_refresh), so that every
 * later iterate is the one of the full evaluation.
 */
static int
lm_settle(sc_lm *lm, double pred)
{
    est_state *s = lm->ctx;
    step_apply(s->c, s->p, s->dp, s->ptry);
    memcpy(s->p, s->ptry, sizeof(s->p));
    s->stale = 1;
    s->reach = sqrt(fabs(pred));
    return 1;
}

/*
 * 1 if, over the step that left ev stale, no residual can cross thr[]: ev
 * had no edited component and every used one is below thr by more than it
 * can move.  A used row h (weight w = 1/sig^2, a row of N) has leverage
 * w h'N^-1 h <= 1, so |h'dp| <= sig sqrt(dp'N dp) = sig reach (the step
 * is linear to far better than the factor 2 allowed for).
 */
static int
same_set(const est_state *s, const double thr[3])
{
    const est_ctx *c = s->c;
    int i;
    for (i = 0; i < 3; i++) {
        double m = 2.0 * c->sig[i] * s->reach;
        if (s->ev.edited[i] > 0)
            return 0;
        if (s->ev.used[i] > 0 && !(s->ev.maxabs[i] + m < thr[i]))
            return 0;
    }
    return 1;
}

/* the residuals at p itself, when ev is stale: the evaluation the
 * converged step had before (lm_settle) */
static int
lm_refresh(sc_lm *lm)
{
    est_state *s = lm->ctx;
    int stt;
    if (!s->stale)
        return SC_OK;
    stt = lm_reevaluate(lm);
    if (stt < 0)
        s->stale = 2;   /* failed: sc_estimate reports it */
    return stt;
}

/* would lm_edit's new thresholds (at ev, moved by at most m, lowered
 * by edit_k m) be certain to leave the set as it is */
static int
same_set_new(const est_state *s)
{
    const est_ctx *c = s->c;
    double thr[3];
    int i;
    if (!(c->ec->edit_k > 0))
        return 1;
    for (i = 0; i < 3; i++) {
        double r = comp_rms(&s->ev, i), m = 2.0 * c->sig[i] * s->reach;
        thr[i] = c->ec->edit_k * ((r > c->sig[i] ? r : c->sig[i]) - m);
    }
    return same_set(s, thr);
}

static int
reweight_pending(const est_state *s)
{
    return s->c->ec->weights_from_data && !s->reweighted;
}

static const sc_lm_ops est_lm_sub_ops;

/* the subsample's own iteration pays when a full evaluation costs many
 * subsample ones (below this stride, 4,000 observations, each iteration
 * on it costs a propagation for little saved) */
#define SUB_MIN_STRIDE 8

/*
 * The first stage done: everything free, first on the first stage's
 * subsample until converged (no editing: the thresholds stay as they are),
 * then every observation.  The full data then start a few of the
 * subsample's sigmas from their own solution, inside Gauss-Newton's
 * quadratic convergence, and need three evaluations on the bench's noisy
 * pass, one on its noise-free one (the converged step is not evaluated:
 * lm_settle); the fixed point is the same (bench_solve:
 * the biases and sigmas agree to 1e-7 sigma).  Should the subsample's
 * iteration fail, the full data go on from where the first stage ended.
 */
static int
lm_end_stage(sc_lm *lm)
{
    est_state *s = lm->ctx;
    if (s->c->stride >= SUB_MIN_STRIDE) {
        sc_lm sub = *lm;
        double p0[SC_NP_MAX], cost0 = lm->cost;
        est_eval ev0 = s->ev;
        int st;
        memcpy(p0, s->p, sizeof p0);
        sub.ops = &est_lm_sub_ops;
        sub.staged = 0;
        sub.lambda = 0.0;
        sub.rounds = 0;
        sub.max_iter = lm->max_iter - lm->iterations;
        st = sub.max_iter > 0 ? sc_lm_run(&sub) : SC_ENOCONV;
        s->sub_iterations += sub.iterations;
        lm->max_iter -= sub.iterations;
        if (st < 0 || !sub.converged) {
            memcpy(s->p, p0, sizeof p0);
            s->ev = ev0;
            lm->cost = cost0;
        }
        memset(s->last, 0, sizeof s->last);
    }
    s->c->stride = 1;
    return lm_reevaluate(lm);
}

static int
lm_edit(sc_lm *lm)
{
    est_state *s = lm->ctx;
    if (s->stale && (reweight_pending(s) || !same_set(s, s->c->thr) || !same_set_new(s)) &&
        lm_refresh(lm) < 0)
        return 0;   /* sc_estimate sees the stale point and fails it */
    return s->c->ec->edit_k > 0 && update_thresholds(s->c, &s->ev);
}

static int
lm_reweight(sc_lm *lm)
{
    est_state *s = lm->ctx;
    est_ctx *c = s->c;
    int i;
    if (!reweight_pending(s))
        return 0;
    if (lm_refresh(lm) < 0)
        return 0;   /* as in lm_edit */
    for (i = 0; i < 3; i++) {
        double r = comp_rms(&s->ev, i);
        if (r > 0.0)
            c->sig[i] = r;
        c->w[i] = 1.0 / (c->sig[i] * c->sig[i]);
    }
    s->reweighted = 1;
    return 1;
}

static const sc_lm_ops est_lm_ops = {
    lm_step, lm_trial, lm_accept, NULL, lm_rescue, lm_end_stage,
    lm_edit, lm_reweight, lm_reevaluate, lm_settle
};

/* the subsample's iteration after the first stage (lm_end_stage) */
static const sc_lm_ops est_lm_sub_ops = {
    lm_step, lm_trial, lm_accept, NULL, lm_rescue, NULL, NULL, NULL, lm_reevaluate, lm_settle
};

int
sc_est_rtn_axes(const double x[6], double ax[3][3])
{
    double rn, hn;
    int i;
    if (!x || !ax)
        return SC_EINVAL;
    for (i = 0; i < 6; i++)
        if (!isfinite(x[i]))
            return SC_EINVAL;
    /* ax[0] = R, ax[2] = N, ax[1] = N x R */
    ax[2][0] = x[1] * x[5] - x[2] * x[4];
    ax[2][1] = x[2] * x[3] - x[0] * x[5];
    ax[2][2] = x[0] * x[4] - x[1] * x[3];
    rn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    hn = sqrt(ax[2][0] * ax[2][0] + ax[2][1] * ax[2][1] + ax[2][2] * ax[2][2]);
    if (!(rn > 0.0) || !(hn > 0.0))
        return SC_EINVAL;
    for (i = 0; i < 3; i++) {
        ax[0][i] = x[i] / rn;
        ax[2][i] /= hn;
    }
    ax[1][0] = ax[2][1] * ax[0][2] - ax[2][2] * ax[0][1];
    ax[1][1] = ax[2][2] * ax[0][0] - ax[2][0] * ax[0][2];
    ax[1][2] = ax[2][0] * ax[0][1] - ax[2][1] * ax[0][0];
    return SC_OK;
}

int
sc_est_rtn_cov(const double x[6], const double sig_pos_m[3], const double sig_vel_m_s[3],
               double cov[6][6])
{
    double ax[3][3];
    int i, j, k;
    if (!sig_pos_m || !sig_vel_m_s || !cov || sc_est_rtn_axes(x, ax) < 0)
        return SC_EINVAL;
    for (i = 0; i < 3; i++)
        if (!(sig_pos_m[i] > 0.0) || !(sig_vel_m_s[i] > 0.0) || !isfinite(sig_pos_m[i]) ||
            !isfinite(sig_vel_m_s[i]))
            return SC_EINVAL;
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            cov[i][j] = 0.0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            for (k = 0; k < 3; k++) {
                cov[i][j] += ax[k][i] * ax[k][j] * sig_pos_m[k] * sig_pos_m[k];
                cov[3 + i][3 + j] += ax[k][i] * ax[k][j] * sig_vel_m_s[k] * sig_vel_m_s[k];
            }
    return SC_OK;
}

int
sc_est_rtn_sigma(const double x[6], const double cov[][SC_NP_MAX], double sig[6])
{
    double ax[3][3];
    int i, a, b;
    if (!cov || !sig || sc_est_rtn_axes(x, ax) < 0)
        return SC_EINVAL;
    for (i = 0; i < 6; i++) {
        const double *u = ax[i % 3];
        int o = 3 * (i / 3);
        double v = 0.0;
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++)
                v += u[a] * cov[o + a][o + b] * u[b];
        if (!(v >= 0.0))
            return SC_EINVAL;
        sig[i] = sqrt(v);
    }
    return SC_OK;
}

/* C^-1 of the state prior (symmetrised: only the lower triangle of C is
 * read, as the Cholesky reads it) */
static int
state_prior_info(const sc_est_config *ec, double w[6][6])
{
    sc_chol ch;
    int i, j;
    for (i = 0; i < 6; i++)
        if (!isfinite(ec->state_prior_x[i]))
            return SC_EINVAL;
    if (sc_chol_factor(&ch, &ec->state_prior_cov[0][0], 6, 6, 0.0) < 0)
        return SC_EINVAL;
    sc_chol_inverse(&ch, &w[0][0], 6);
    for (i = 0; i < 6; i++)
        for (j = 0; j < i; j++)
            w[j][i] = w[i][j];
    return SC_OK;
}

/*
 * The per-tag station motion (sc_obs_station) in the work space beyond the
 * trajectory's nodes: with dT not estimated each tag is the same at every
 * evaluation, so its frame (sc_iframe_to_itrs, a fifth of an evaluation)
 * is computed once per solve.  Used when work_cap leaves, after
 * kin_nodes(n) nodes for it, room for the trajectory as sc_pass_work_size
 * sizes it (one node per 10 s over the span and 1 s pads, plus 64); should
 * a propagation need more, evaluate() gives the space back to the nodes.
 */
#define KIN_NODE_STEP_S 10.0
#define KIN_NODE_SPARE 64

static int
kin_nodes(const est_ctx *c)
{
    size_t b = (c->np > 9 ? 0 : (size_t)c->n * sizeof(sc_obs_station)) + (size_t)c->n;
    return (int)((b + sizeof(sc_traj_node) - 1) / sizeof(sc_traj_node));
}

static int
tag_cache(est_ctx *c)
{
    double nodes = (c->t_hi - c->t_lo + 2.0) / KIN_NODE_STEP_S + KIN_NODE_SPARE;
    unsigned char *b;
    int j;
    c->kin = NULL;
    c->fl_spare = NULL;
    if ((double)c->work_cap - (double)kin_nodes(c) < nodes)
        return 0;
    /* the nodes first, the tags and the spare flags in the last
     * kin_nodes() nodes' memory */
    b = (unsigned char *)(void *)(c->work + (c->work_cap - kin_nodes(c)));
    if (c->np <= 9) {
        c->kin = (sc_obs_station *)(void *)b;
        for (j = 0; j < c->n; j++)
            c->kin[j].t_s = NAN;
        b += (size_t)c->n * sizeof(sc_obs_station);
    }
    c->fl_spare = b;
    return 1;
}

static void
init_params(const est_ctx *c, const double x0[6], double p[])
{
    int k;
    for (k = 0; k < 6; k++)
        p[k] = x0[k];
    for (k = 0; k < c->np - 6; k++)
        p[6 + k] = c->ec->warm_start ? c->ec->start_bias[k]
                   : c->ec->prior_sigma[k] > 0.0 ? c->ec->prior[k] : 0.0;
}

int
sc_estimate(const sc_est_config *ec, const sc_station *st,
            const sc_iframe *fr, const sc_obs *obs, int n,
            const double x0_guess[6], sc_traj_node *work, int work_cap,
            unsigned char *edit, sc_est_result *res)
{
    est_ctx c;
    est_state s;
    sc_lm lm;
    double x0[6], cov[SC_NP_MAX][SC_NP_MAX], dp[SC_NP_MAX], rc = 0.0;
    int stt, k, first = -1;

    if (!ec || !st || !fr || !obs || !work || !res || n < 1)
        return SC_EINVAL;
    memset(res, 0, sizeof(*res));
    res->n_obs = n;
    res->bad_obs = -1;
    memset(&c, 0, sizeof(c));
    c.ec = ec; c.st = st; c.fr = fr; c.obs = obs; c.n = n; c.edit = edit;
    c.np = ec->estimate_dt ? 10 : 9;
    c.stride = 1;
    c.sig[0] = ec->sigma_range_m; c.sig[1] = ec->sigma_az_rad; c.sig[2] = ec->sigma_el_rad;
    for (k = 0; k < 3; k++)
        c.w[k] = 1.0 / (c.sig[k] * c.sig[k]);
    for (k = 0; k < 3; k++)
        c.thr[k] = INFINITY;
    res->why = "";
    res->max_el_rad = -SC_PI / 2;
    stt = check_input(ec, st, fr, obs, n, &c.t_lo, &c.t_hi, res);
    if (stt < 0)
        return stt;
    if (ec->state_prior && (stt = state_prior_info(ec, c.sprior_w)) < 0)
        return res->why = "the state prior's covariance is not positive definite (or not "
                          "finite)", stt;
    c.has_sprior = ec->state_prior != 0;
    if (ec->prop.method != SC_PROP_TWO_BODY && !ec->force)
        return SC_EINVAL;
    if (work_cap < 1)
        return SC_EINVAL;
    c.work = work;
    c.work_cap = work_cap;
    c.want = c.np > 9 ? SC_OBS_WANT_PARTIALS : SC_OBS_WANT_STATE;
    if (sc_traj_init(&c.tr, work, tag_cache(&c) ? c.work_cap - kin_nodes(&c) : work_cap) < 0)
        return SC_EINVAL;
    if (ec->warm_start && !x0_guess)
        return res->why = "warm start without a state to start from", SC_EINVAL;
    if (x0_guess) {
        for (k = 0; k < 6; k++)
            x0[k] = x0_guess[k];
    } else if ((stt = initial_orbit(st, fr, obs, n, c.kin, x0, &res->iod_rejected, &first))
               < 0) {
        if (stt == SC_ENODATA && res->iod_rejected > 0)
            return res->bad_obs = first,
                   res->why = "no initial orbit: more than 20 % of the samples around mid-pass "
                              "are off one smooth trajectory (iod_rejected of them, the first "
                              "bad_obs): gross outliers, run the preprocessing",
                   stt;
        return res->why = "no initial orbit: too few points around mid-pass", stt;
    }
    res->n_gross = count_gross(obs, n);
    if (res->iod_rejected > 0 || res->n_gross > 0) {
        /* gross samples (off the initial orbit's fit, or off the line
         * through their neighbours): keep them out of the first round too
         * (a 9e7 m range at full weight drags the first convergence 400 km
         * away, and the editing after it never recovers); the editing
         * rounds set k-sigma thresholds after it.  The gates are far
         * beyond any residual of a clean start (biases of 2 km and 50
         * mrad, the initial orbit's extrapolation), and clean data rarely
         * come here, so their solve is unchanged. */
        c.thr[0] = EST_GROSS_RANGE_M;
        c.thr[1] = c.thr[2] = EST_GROSS_ANGLE_RAD;
    }
    memset(&s, 0, sizeof(s));
    s.c = &c;
    init_params(&c, x0, s.p);
    memset(&lm, 0, sizeof(lm));
    lm.ops = &est_lm_ops;
    lm.ctx = &s;
    lm.conv_tol = ec->conv_tol;
    lm.max_iter = ec->max_iter;
    lm.staged = (ec->solve_flags & SC_EST_STAGED) && !ec->warm_start;
    c.stride = lm.staged ? orbit_stage_stride(n) : 1;
    if (edit && c.fl_spare) {
        s.fl_acc = c.fl_spare;
        s.fl_try = c.flags = edit;
    }
    stt = evaluate(&c, s.p, &s.ev);
    flags_accepted(&s);
    if (stt < 0)
        return res->why = "the model cannot be evaluated at the initial orbit "
                          "(not a satellite pass?)", SC_ENOCONV;
    lm.cost = s.ev.cost;
    stt = sc_lm_run(&lm);
    res->iterations = lm.iterations + s.sub_iterations;
    res->iterations_orbit = lm.iterations_stage;
    res->converged = lm.converged;
    if (s.stale == 1 && !same_set(&s, c.thr))
        lm_refresh(&lm);   /* the edit rounds used up: the flags at p */
    if (s.stale == 2)
        return res->why = "model evaluation failed at the last iterate", SC_ENOCONV;
    if (stt == SC_ESINGULAR)
        return res->why = "unobservable or ill-conditioned: normal matrix singular", stt;
    if (stt == SC_EINVAL)
        return res->why = "non-finite residual", stt;
    /* covariance from the last evaluation (undamped): the last iterate's,
     * or, converged without evaluating the last step (lm_settle), the
     * iterate's one step before */
    if (solve_step(&c, s.p, &s.ev, 0.0, dp, cov, &rc) < 0) {
        res->rcond = rc;
        res->why = "unobservable or ill-conditioned: normal matrix singular at the last iterate";
        return SC_ESINGULAR;
    }
    if (edit && c.flags && stt == SC_OK && lm.converged && c.stride == 1) {
        /* the flags of the accepted iterate, from its own evaluation: the
         * editing round that ended the solve left the edited set as it
         * was, so a repeat would give the same flags and sums */
        if (s.fl_acc != edit)
            memcpy(edit, s.fl_acc, (size_t)n);
    } else if (edit && s.stale) {
        /* converged without evaluating the last step (lm_settle): nothing
         * was edited and nothing crossed a threshold over it (same_set) */
        memset(edit, 0, (size_t)n);
    } else if (edit) {
        /* flags of the accepted iterate (the trials' were not kept) */
        c.flags = edit;
        if (evaluate(&c, s.p, &s.ev) < 0)
            return res->why = "model evaluation failed at the last iterate", SC_ENOCONV;
    }
    fill_result(&c, s.p, &s.ev, cov, rc, res);
    res->lambda_final = lm.lambda;
    if (stt < 0)
        return res->why = stt == SC_ENOCONV ? "diverged: damping limit reached"
                                            : "propagation or observation model failed", stt;
    if (!res->converged)
        res->why = "not converged within the iteration limit";
    return res->converged ? SC_OK : SC_ENOCONV;
}
