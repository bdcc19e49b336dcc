/*
 * tleorbit.c - a TLE against one pass (tleorbit.h).
 */
#include "tleorbit.h"

#include <math.h>
#include <string.h>

#include <stdlib.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "tle.h"
#include "selfcal/constants.h"
#include "selfcal/status.h"

/* TAI - UTC at a TAI epoch */
static int
dat_at(const sc_leap_table *lt, sc_epoch t, double *dat)
{
    sc_civil c;
    int st = sc_time_to_utc(lt, t, &c);
    if (st < 0)
        return st;
    return sc_time_dat(lt, c.year, c.month, c.day, dat);
}

int
tleorbit_from_tle(tleorbit *o, const sc_tle *t, const sc_leap_table *lt, sc_epoch t0,
                  double dut1_s, double xp_rad, double yp_rad, char *err, size_t n)
{
    static const double sp[3] = TLEORBIT_SIG_POS_DEFAULT, sv[3] = TLEORBIT_SIG_VEL_DEFAULT;
    double dat_t0, dat_ep;
    int serr = 0, st;
    o->tle = *t;
    if (sc_sgp4_init(&o->sgp, &o->tle, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &serr) < 0) {
        snprintf(err, n, "satellite %ld: SGP4 cannot start from these elements (error %d)",
                 o->tle.satnum, serr);
        return -1;
    }
    if ((st = tle_epoch(&o->tle, lt, &o->epoch_tai)) < 0 || (st = dat_at(lt, t0, &dat_t0)) < 0 ||
        (st = dat_at(lt, o->epoch_tai, &dat_ep)) < 0) {
        snprintf(err, n, "the epochs: %s", sc_strerror(st));
        return -1;
    }
    /* SGP4 counts UTC minutes: a leap second between the epoch and T0 is
     * not a second of the theory's time */
    o->epoch_tai = sc_time_add(o->epoch_tai, dat_t0 - dat_ep);
    o->ut1_tai_s = dut1_s - dat_t0;
    o->xp_rad = xp_rad;
    o->yp_rad = yp_rad;
    memcpy(o->sig_pos, sp, sizeof sp);
    memcpy(o->sig_vel, sv, sizeof sv);
    return 0;
}

int
tleorbit_load(tleorbit *o, const char *path, long satnum, const sc_leap_table *lt,
              sc_epoch t0, double dut1_s, double xp_rad, double yp_rad, char *err, size_t n)
{
    tle_set set;
    const tle_entry *e;
    sc_tle t;
    char why[200];
    memset(o, 0, sizeof(*o));
    if (tle_load(path, &set, err, n) < 0)
        return -1;
    if (satnum >= 0) {
        e = tle_find(&set, satnum);
        if (!e) {
            snprintf(err, n, "%s: no element set of satellite %ld", path, satnum);
            tle_free(&set);
            return -1;
        }
    } else {
        e = tle_find(&set, set.e[set.n - 1].tle.satnum);
        for (int i = 0; i < set.n; i++)
            if (set.e[i].tle.satnum != e->tle.satnum) {
                snprintf(err, n, "%s: sets of several satellites: say which (--tle-sat N)",
                         path);
                tle_free(&set);
                return -1;
            }
    }
    t = e->tle;
    snprintf(o->name, sizeof o->name, "%s", e->name);
    tle_free(&set);
    if (tleorbit_from_tle(o, &t, lt, t0, dut1_s, xp_rad, yp_rad, why, sizeof why) < 0) {
        snprintf(err, n, "%s: %s", path, why);
        return -1;
    }
    o->path = path;
    return 0;
}

/* an ITRS state (m, m/s) at t_s to fr's instant frame:
 * r_I = M' r_ITRS; v_ITRS = M v_I + Mdot r_I */
static int
itrs_to_instant(const sc_iframe *fr, double t_s, const double ri[3], const double vi[3],
                double x[6])
{
    double m[3][3], md[3][3], w[3];
    int i, k, st;
    if ((st = sc_iframe_to_itrs(fr, t_s, m, md)) < 0)
        return st;
    for (i = 0; i < 3; i++) {
        x[i] = 0.0;
        for (k = 0; k < 3; k++)
            x[i] += m[k][i] * ri[k];
    }
    for (i = 0; i < 3; i++) {
        w[i] = vi[i];
        for (k = 0; k < 3; k++)
            w[i] -= md[i][k] * x[k];
    }
    for (i = 0; i < 3; i++) {
        x[3 + i] = 0.0;
        for (k = 0; k < 3; k++)
            x[3 + i] += m[k][i] * w[k];
    }
    return SC_OK;
}

int
tleorbit_state(const tleorbit *o, const sc_iframe *fr, double t_s, double x[6])
{
    sc_epoch t = sc_time_add(fr->t0, t_s);
    double r[3], v[3], ri[3], vi[3], j1, j2, xe[6];
    int i, st, err = 0;
    if (o->kind == TLEORBIT_CPF) {
        if (cpf_interp(&o->cpf, t, xe) < 0)
            return SC_EDOMAIN;
        return itrs_to_instant(fr, t_s, xe, xe + 3, x);
    }
    st = sc_sgp4_propagate(&o->sgp, sc_time_diff(t, o->epoch_tai) / 60.0, r, v, &err);
    if (st < 0)
        return st;
    sc_time_jd_ut1(t, o->ut1_tai_s, &j1, &j2);
    sc_sgp4_teme_to_itrs(j1, j2, o->xp_rad, o->yp_rad, r, v, ri, vi);
    for (i = 0; i < 3; i++) {
        ri[i] *= 1e3;
        vi[i] *= 1e3;
    }
    return itrs_to_instant(fr, t_s, ri, vi, x);
}

int
tleorbit_load_cpf(tleorbit *o, const char *path, const sc_leap_table *lt, sc_epoch t0,
                  double dut1_s, double xp_rad, double yp_rad, char *err, size_t n)
{
    static const double sig[6] = TLEORBIT_CPF_SIG_DEFAULT;
    double dat;
    memset(o, 0, sizeof(*o));
    if (cpf_load(path, lt, &o->cpf, err, n) < 0)
        return -1;
    if (o->cpf.n < 10) {
        snprintf(err, n, "%s: %d position records, 10 at least are interpolated", path, o->cpf.n);
        cpf_free(&o->cpf);
        return -1;
    }
    o->kind = TLEORBIT_CPF;
    o->path = path;
    snprintf(o->name, sizeof o->name, "%s", o->cpf.target);
    o->tle.satnum = o->cpf.norad;
    o->epoch_tai = o->cpf.t[0];
    if (dat_at(lt, t0, &dat) < 0) {
        snprintf(err, n, "%s: no TAI - UTC at the pass's T0", path);
        cpf_free(&o->cpf);
        return -1;
    }
    o->ut1_tai_s = dut1_s - dat;
    o->xp_rad = xp_rad;
    o->yp_rad = yp_rad;
    memcpy(o->sig_pos, sig, sizeof o->sig_pos);
    memcpy(o->sig_vel, sig + 3, sizeof o->sig_vel);
    return 0;
}

void
tleorbit_free(tleorbit *o)
{
    if (o && o->kind == TLEORBIT_CPF)
        cpf_free(&o->cpf);
}

const char *
tleorbit_kind_name(const tleorbit *o)
{
    return o->kind == TLEORBIT_CPF ? "CPF" : "TLE";
}

/* the RTN axes of a state: rows R, T, N (a state of an orbit: never
 * degenerate here) */
static void
rtn_axes(const double x[6], double a[3][3])
{
    if (sc_est_rtn_axes(x, a) < 0)
        memset(a, 0, 9 * sizeof a[0][0]);
}

/* the pass orbit against the TLE over [t_lo, t_hi], RTN of the TLE's */
static int
compare_pass(const tleorbit *o, const sc_iframe *fr, const sc_est_config *ec,
             const double x0[6], double t_lo, double t_hi, tleorbit_check *c)
{
    enum { NODES = 512, NPTS = 31 };
    sc_traj_node *nodes = malloc(NODES * sizeof *nodes);
    sc_prop_config pc = ec->prop;
    sc_traj tr;
    int j, i, k, st;
    if (!nodes)
        return SC_EFULL;
    pc.with_stm = 0;
    sc_traj_init(&tr, nodes, NODES);
    st = sc_propagate(&pc, sc_force_accel_cb, (void *)ec->force, x0, 0.0, t_lo < 0 ? t_lo : 0.0,
                      t_hi > 0 ? t_hi : 0.0, &tr);
    for (j = 0; st >= 0 && j < NPTS; j++) {
        double t = t_lo + (t_hi - t_lo) * j / (NPTS - 1), xe[6], xt[6], ax[3][3];
        if ((st = sc_traj_eval(&tr, t, xe, NULL)) < 0 || (st = tleorbit_state(o, fr, t, xt)) < 0)
            break;
        rtn_axes(xt, ax);
        for (i = 0; i < 3; i++) {
            double d = 0.0;
            for (k = 0; k < 3; k++)
                d += ax[i][k] * (xe[k] - xt[k]);
            if (fabs(d) > c->max_rtn_pass_m[i])
                c->max_rtn_pass_m[i] = fabs(d);
            c->rms_rtn_pass_m[i] += d * d / NPTS;
        }
    }
    for (i = 0; i < 3; i++)
        c->rms_rtn_pass_m[i] = sqrt(c->rms_rtn_pass_m[i]);
    free(nodes);
    return st < 0 ? st : SC_OK;
}

int
tleorbit_compare(const tleorbit *o, const sc_iframe *fr, const sc_est_config *ec,
                 const sc_est_result *res, double t_lo, double t_hi, tleorbit_check *c)
{
    double ct[6][6], d[6], ax[3][3];
    gsl_matrix *m;
    gsl_vector_view dv;
    gsl_vector *y;
    int i, j, k, st;
    memset(c, 0, sizeof(*c));
    c->age_days = sc_time_diff(fr->t0, o->epoch_tai) / 86400.0;
    if ((st = tleorbit_state(o, fr, 0.0, c->x_tle)) < 0)
        return st;
    if ((st = sc_est_rtn_cov(c->x_tle, o->sig_pos, o->sig_vel, ct)) < 0)
        return st;
    for (i = 0; i < 6; i++)
        d[i] = res->x0[i] - c->x_tle[i];
    rtn_axes(c->x_tle, ax);
    if (!(m = gsl_matrix_alloc(6, 6)) || !(y = gsl_vector_alloc(6))) {
        gsl_matrix_free(m);
        return SC_EFULL;
    }
    /* the combined covariance in RTN: A (C_pass + C_tle) A' */
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            double s = 0.0;
            int a, b;
            for (a = 0; a < 6; a++)
                for (b = 0; b < 6; b++) {
                    double ai = (a / 3 == i / 3) ? ax[i % 3][a % 3] : 0.0;
                    double bj = (b / 3 == j / 3) ? ax[j % 3][b % 3] : 0.0;
                    if (ai != 0.0 && bj != 0.0)
                        s += ai * (res->cov[a][b] + ct[a][b]) * bj;
                }
            gsl_matrix_set(m, i, j, s);
        }
    for (i = 0; i < 6; i++) {
        c->d_rtn[i] = 0.0;
        for (k = 0; k < 3; k++)
            c->d_rtn[i] += ax[i % 3][k] * d[3 * (i / 3) + k];
        c->s_rtn[i] = sqrt(gsl_matrix_get(m, i, i));
    }
    dv = gsl_vector_view_array(c->d_rtn, 6);
    if (gsl_linalg_cholesky_decomp1(m) != 0) {
        gsl_matrix_free(m);
        gsl_vector_free(y);
        return SC_ESINGULAR;
    }
    gsl_linalg_cholesky_solve(m, &dv.vector, y);
    for (i = 0; i < 6; i++)
        c->chi2 += c->d_rtn[i] * gsl_vector_get(y, i);
    c->consistent = c->chi2 <= TLEORBIT_CHI2_MAX;
    for (i = 0; i < 3; i++) {
        c->sigma_no_prior[i] = res->sigma[6 + i];
        c->bias_no_prior[i] = res->bias[i];
    }
    gsl_matrix_free(m);
    gsl_vector_free(y);
    return compare_pass(o, fr, ec, res->x0, t_lo, t_hi, c);
}

int
tleorbit_set_prior(const tleorbit *o, const tleorbit_check *c, sc_est_config *ec)
{
    int st = sc_est_rtn_cov(c->x_tle, o->sig_pos, o->sig_vel, ec->state_prior_cov);
    if (st < 0)
        return st;
    memcpy(ec->state_prior_x, c->x_tle, sizeof ec->state_prior_x);
    ec->state_prior = 1;
    return SC_OK;
}

void
tleorbit_sensitivity(const tleorbit *o, const sc_station *st, const sc_est_config *ec,
                     const sc_est_result *res, tleorbit_check *c)
{
    gsl_matrix *p = gsl_matrix_alloc(6, 6), *pi = gsl_matrix_alloc(6, 6);
    double ax[3][3], g[2][6];
    int i, j, k;
    (void)o;
    c->da0_dalong_rad_m = c->dr0_dradial = 0.0;
    for (i = 0; i < 3; i++)
        c->sigma_prior[i] = res->sigma[6 + i];
    if (!p || !pi) {
        gsl_matrix_free(p);
        gsl_matrix_free(pi);
        return;
    }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            gsl_matrix_set(p, i, j, ec->state_prior_cov[i][j]);
    if (gsl_linalg_cholesky_decomp1(p) == 0 && gsl_linalg_cholesky_invert(p) == 0) {
        gsl_matrix_memcpy(pi, p);
        /* G = Cov[bias, state] P^-1: rows R0 (6) and A0 (7) */
        for (i = 0; i < 2; i++)
            for (j = 0; j < 6; j++) {
                g[i][j] = 0.0;
                for (k = 0; k < 6; k++)
                    g[i][j] += res->cov[6 + i][k] * gsl_matrix_get(pi, k, j);
            }
        rtn_axes(c->x_tle, ax);
        c->da0_dcross_rad_m = c->da0_dnode = 0.0;
        for (k = 0; k < 3; k++) {
            c->dr0_dradial += g[0][k] * ax[0][k];
            c->da0_dalong_rad_m += g[1][k] * ax[1][k];
            c->da0_dcross_rad_m += g[1][k] * ax[2][k];
        }
        {
            /* a turn by d about z: dx = (z x r, z x v) d */
            const double *x = c->x_tle;
            double dx[6] = {-x[1], x[0], 0.0, -x[4], x[3], 0.0};
            double u[3], d[3], tw[6];
            for (k = 0; k < 6; k++)
                c->da0_dnode += g[1][k] * dx[k];
            /* about the station's vertical u through the station (the
             * frame is the ITRS at T0: the station's ECEF vectors hold) */
            for (k = 0; k < 3; k++) {
                u[k] = st->r_lp[k][1];
                d[k] = x[k] - st->r_ecef_m[k];
            }
            tw[0] = u[1] * d[2] - u[2] * d[1];
            tw[1] = u[2] * d[0] - u[0] * d[2];
            tw[2] = u[0] * d[1] - u[1] * d[0];
            tw[3] = u[1] * x[5] - u[2] * x[4];
            tw[4] = u[2] * x[3] - u[0] * x[5];
            tw[5] = u[0] * x[4] - u[1] * x[3];
            c->da0_dturn = 0.0;
            for (k = 0; k < 6; k++)
                c->da0_dturn += g[1][k] * tw[k];
        }
    }
    gsl_matrix_free(p);
    gsl_matrix_free(pi);
}

void
tleorbit_print(FILE *f, const tleorbit *o, const tleorbit_check *c)
{
    static const char *const ax[3] = {"radial", "along-track", "cross-track"};
    int i;
    fprintf(f, "  %s %s%s%s (satellite %ld, %s %.1f days before T0): %s\n",
            tleorbit_kind_name(o), o->path, o->name[0] ? " " : "", o->name, o->tle.satnum,
            o->kind == TLEORBIT_CPF ? "first record" : "epoch", c->age_days,
            c->consistent ? "consistent with the pass" : "NOT consistent with the pass");
    fprintf(f, "    pass orbit - %s at T0:", tleorbit_kind_name(o));
    for (i = 0; i < 3; i++)
        fprintf(f, " %s %+.0f m (%.1f sigma)%s", ax[i], c->d_rtn[i],
                fabs(c->d_rtn[i]) / c->s_rtn[i], i < 2 ? "," : "");
    fprintf(f, "; chi2 %.1f (6 dof, limit %.2f)\n", c->chi2, TLEORBIT_CHI2_MAX);
    fprintf(f, "    over the pass: largest |pass orbit - %s| radial %.1f m, along-track %.1f m, "
            "cross-track %.1f m\n", tleorbit_kind_name(o), c->max_rtn_pass_m[0], c->max_rtn_pass_m[1],
            c->max_rtn_pass_m[2]);
    if (c->used) {
        fprintf(f, "    used as a prior (RTN %.0f/%.0f/%.0f m): sigma A0 %.4f -> %.4f mrad, "
                "R0 %.3f -> %.3f m, E0 %.4f -> %.4f mrad (without -> with)\n",
                o->sig_pos[0], o->sig_pos[1], o->sig_pos[2], c->sigma_no_prior[1] * 1e3,
                c->sigma_prior[1] * 1e3, c->sigma_no_prior[0], c->sigma_prior[0],
                c->sigma_no_prior[2] * 1e3, c->sigma_prior[2] * 1e3);
        fprintf(f, "    A0 now rests on the %s's orbit: an error of it that turns it about the "
                "station's vertical moves A0 by %.3f times that angle, one of its node by "
                "%.3f times (1 km cross-track: %+.4f mrad, along-track: %+.4f mrad); 1 km "
                "radial moves R0 by %+.1f m.  Consider the result, do not trust it\n",
                tleorbit_kind_name(o), c->da0_dturn, c->da0_dnode, c->da0_dcross_rad_m * 1e6,
                c->da0_dalong_rad_m * 1e6, c->dr0_dradial * 1e3);
    } else if (!c->consistent) {
        fprintf(f, "    not used as a prior: the %s is wrong for this pass (or its sigmas too "
                "small)\n", tleorbit_kind_name(o));
    }
}

void
tleorbit_json(jsonw *w, const tleorbit *o, const tleorbit_check *c)
{
    jsonw_object(w, o->kind == TLEORBIT_CPF ? "cpf" : "tle");
    jsonw_str(w, "file", o->path);
    jsonw_str(w, "name", o->name);
    jsonw_int(w, "satellite", o->tle.satnum);
    jsonw_num(w, "age_days", c->age_days);
    jsonw_nums(w, "sigma_rtn_m", o->sig_pos, 3);
    jsonw_nums(w, "sigma_rtn_m_s", o->sig_vel, 3);
    jsonw_nums(w, "pass_minus_tle_rtn_m_m_s", c->d_rtn, 6);
    jsonw_nums(w, "combined_sigma_rtn_m_m_s", c->s_rtn, 6);
    jsonw_num(w, "chi2", c->chi2);
    jsonw_nums(w, "pass_max_abs_rtn_m", c->max_rtn_pass_m, 3);
    jsonw_nums(w, "pass_rms_rtn_m", c->rms_rtn_pass_m, 3);
    jsonw_num(w, "chi2_limit", TLEORBIT_CHI2_MAX);
    jsonw_bool(w, "consistent", c->consistent);
    jsonw_bool(w, "used_as_prior", c->used);
    jsonw_nums(w, "bias_without_prior_m_rad_rad", c->bias_no_prior, 3);
    jsonw_nums(w, "sigma_without_prior_m_rad_rad", c->sigma_no_prior, 3);
    if (c->used) {
        jsonw_num(w, "a0_per_along_track_rad_m", c->da0_dalong_rad_m);
        jsonw_num(w, "a0_per_cross_track_rad_m", c->da0_dcross_rad_m);
        jsonw_num(w, "a0_per_node_rad_rad", c->da0_dnode);
        jsonw_num(w, "a0_per_turn_about_vertical_rad_rad", c->da0_dturn);
        jsonw_num(w, "r0_per_radial_m_m", c->dr0_dradial);
    }
    jsonw_end(w);
}

/* ------------------------------------------------------------------------ */
/* fitting a TLE to a trajectory */

typedef struct {
    const sc_iframe *fr;
    const sc_leap_table *lt;
    double dut1_s, xp, yp;
    sc_tle tmpl;
    int ns;
    const double *ts;         /* [ns] sample times, s from T0 */
    const double *rt;         /* [ns][3] truth positions, instant frame, m */
} fit_ctx;

/* p = (n rad/min, e cos w, e sin w, i, node, M + w) into t */
static void
fit_elements(const double p[6], sc_tle *t)
{
    double e = hypot(p[1], p[2]), w = atan2(p[2], p[1]);
    t->no_kozai_rad_min = fabs(p[0]);
    t->ecco = e;
    t->inclo_rad = p[3];
    t->nodeo_rad = fmod(fmod(p[4], 2.0 * SC_PI) + 2.0 * SC_PI, 2.0 * SC_PI);
    t->argpo_rad = e > 0.0 ? fmod(w + 2.0 * SC_PI, 2.0 * SC_PI) : 0.0;
    t->mo_rad = fmod(fmod(p[5] - t->argpo_rad, 2.0 * SC_PI) + 2.0 * SC_PI, 2.0 * SC_PI);
}

static int
fit_f(const gsl_vector *x, void *data, gsl_vector *f)
{
    const fit_ctx *c = data;
    double p[6], s[6];
    tleorbit o;
    char err[200];
    int j, k;
    for (k = 0; k < 6; k++)
        p[k] = gsl_vector_get(x, k);
    memset(&o, 0, sizeof o);
    o.tle = c->tmpl;
    fit_elements(p, &o.tle);
    if (!(o.tle.ecco < 0.9) || tleorbit_from_tle(&o, &o.tle, c->lt, c->fr->t0, c->dut1_s, c->xp,
                                                 c->yp, err, sizeof err) < 0)
        return GSL_EDOM;
    for (j = 0; j < c->ns; j++) {
        if (tleorbit_state(&o, c->fr, c->ts[j], s) < 0)
            return GSL_EDOM;
        for (k = 0; k < 3; k++)
            gsl_vector_set(f, 3 * j + k, (s[k] - c->rt[3 * j + k]) * 1e-3);
    }
    return GSL_SUCCESS;
}

/* the TEME state of an instant-frame state at t_s (the inverse of
 * tleorbit_state's chain; the chain is linear in (r, v): probed) */
static int
to_teme(const tleorbit *o, const sc_iframe *fr, double t_s, const double x[6], double xt[6])
{
    sc_epoch t = sc_time_add(fr->t0, t_s);
    double m[3][3], md[3][3], mt[3][3], kt[3][3], ri[3], vi[3], j1, j2, w[3];
    int i, k, st;
    if ((st = sc_iframe_to_itrs(fr, t_s, m, md)) < 0)
        return st;
    for (i = 0; i < 3; i++) {
        ri[i] = vi[i] = 0.0;
        for (k = 0; k < 3; k++) {
            ri[i] += m[i][k] * x[k];
            vi[i] += m[i][k] * x[3 + k] + md[i][k] * x[k];
        }
    }
    sc_time_jd_ut1(t, o->ut1_tai_s, &j1, &j2);
    for (k = 0; k < 3; k++) {
        double e[3] = {0.0, 0.0, 0.0}, z[3] = {0.0, 0.0, 0.0}, a[3], b[3];
        e[k] = 1.0;
        sc_sgp4_teme_to_itrs(j1, j2, o->xp_rad, o->yp_rad, e, z, a, b);
        for (i = 0; i < 3; i++) {
            mt[i][k] = a[i];
            kt[i][k] = b[i];
        }
    }
    for (i = 0; i < 3; i++) {
        xt[i] = 0.0;
        for (k = 0; k < 3; k++)
            xt[i] += mt[k][i] * ri[k];
    }
    for (i = 0; i < 3; i++) {
        w[i] = vi[i];
        for (k = 0; k < 3; k++)
            w[i] -= kt[i][k] * xt[k];
    }
    for (i = 0; i < 3; i++) {
        xt[3 + i] = 0.0;
        for (k = 0; k < 3; k++)
            xt[3 + i] += mt[k][i] * w[k];
    }
    return SC_OK;
}

int
tleorbit_fit(const sc_iframe *fr, const sc_leap_table *lt, double dut1_s, double xp_rad,
             double yp_rad, const sc_traj *tr, double t_lo, double t_hi, double step_s,
             double t_epoch_s, long satnum, sc_tle *t, double *rms_m, char *err, size_t n)
{
    /* WGS-72's GM (the theory's), m^3/s^2 */
    const double gm72 = 398600.8e9;
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_multifit_nlinear_fdf fdf;
    gsl_vector *x0 = NULL;
    fit_ctx c;
    double *buf = NULL, xe[6], xt[6], p[6], chi;
    sc_kepler_elements el;
    tleorbit o;
    int ns, j, k, info = 0, st, ret = -1;
    memset(&c, 0, sizeof c);
    memset(t, 0, sizeof(*t));
    ns = (int)floor((t_hi - t_lo) / step_s) + 1;
    if (!(step_s > 0.0) || ns < 4 || ns > 100000) {
        snprintf(err, n, "the fit's span and step give %d samples", ns);
        return -1;
    }
    t->satnum = satnum;
    t->classification = 'U';
    if ((st = tle_set_epoch(t, lt, sc_time_add(fr->t0, t_epoch_s))) < 0) {
        snprintf(err, n, "the epoch: %s", sc_strerror(st));
        return -1;
    }
    /* the initial elements: osculating, in TEME, at the epoch (the format's
     * rounded one) */
    memset(&o, 0, sizeof o);
    {
        sc_epoch ep;
        double te;
        if (tle_epoch(t, lt, &ep) < 0)
            return snprintf(err, n, "the epoch"), -1;
        te = sc_time_diff(ep, fr->t0);
        {
            double dat;
            if (dat_at(lt, fr->t0, &dat) < 0)
                return snprintf(err, n, "no TAI - UTC at T0"), -1;
            o.ut1_tai_s = dut1_s - dat;
        }
        o.xp_rad = xp_rad;
        o.yp_rad = yp_rad;
        if (sc_traj_eval(tr, te, xe, NULL) < 0 || to_teme(&o, fr, te, xe, xt) < 0 ||
            sc_kepler_from_state(gm72, xt, &el) < 0) {
            snprintf(err, n, "the trajectory does not cover the epoch");
            return -1;
        }
    }
    p[0] = sqrt(gm72 / (el.a_m * el.a_m * el.a_m)) * 60.0;
    p[1] = el.e * cos(el.argp_rad);
    p[2] = el.e * sin(el.argp_rad);
    p[3] = el.i_rad;
    p[4] = el.raan_rad;
    p[5] = el.m_rad + el.argp_rad;
    c.fr = fr;
    c.lt = lt;
    c.dut1_s = dut1_s;
    c.xp = xp_rad;
    c.yp = yp_rad;
    c.tmpl = *t;
    c.ns = ns;
    if (!(buf = malloc((size_t)ns * 4 * sizeof *buf)))
        return snprintf(err, n, "out of memory"), -1;
    c.ts = buf;
    c.rt = buf + ns;
    for (j = 0; j < ns; j++) {
        double s[6];
        buf[j] = t_lo + j * step_s;
        if (sc_traj_eval(tr, buf[j], s, NULL) < 0) {
            snprintf(err, n, "the trajectory does not cover %g s", buf[j]);
            goto done;
        }
        for (k = 0; k < 3; k++)
            buf[ns + 3 * j + k] = s[k];
    }
    fdf.f = fit_f;
    fdf.df = NULL;
    fdf.fvv = NULL;
    fdf.n = (size_t)(3 * ns);
    fdf.p = 6;
    fdf.params = &c;
    if (!(w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, fdf.n, 6)) ||
        !(x0 = gsl_vector_alloc(6))) {
        snprintf(err, n, "out of memory");
        goto done;
    }
    for (k = 0; k < 6; k++)
        gsl_vector_set(x0, k, p[k]);
    if (gsl_multifit_nlinear_init(x0, &fdf, w) != GSL_SUCCESS) {
        snprintf(err, n, "SGP4 fails at the initial elements");
        goto done;
    }
    st = gsl_multifit_nlinear_driver(100, 1e-12, 1e-12, 1e-14, NULL, NULL, &info, w);
    if (st != GSL_SUCCESS && st != GSL_EMAXITER) {
        snprintf(err, n, "the fit failed: %s", gsl_strerror(st));
        goto done;
    }
    for (k = 0; k < 6; k++)
        p[k] = gsl_vector_get(gsl_multifit_nlinear_position(w), k);
    fit_elements(p, t);
    chi = gsl_blas_dnrm2(gsl_multifit_nlinear_residual(w));
    *rms_m = chi * 1e3 / sqrt((double)ns);
    ret = 0;
done:
    gsl_vector_free(x0);
    if (w)
        gsl_multifit_nlinear_free(w);
    free(buf);
    return ret;
}
