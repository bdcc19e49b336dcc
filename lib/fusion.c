/*
 * fusion.c - pass fusion of reduced bias information with forgetting,
 * corrections, a chi-square consistency gate and exact text state.
 * See selfcal/fusion.h.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


#include "selfcal/fusion.h"
#include "selfcal/normal.h"
#include "selfcal/status.h"

#define NB SC_FUSE_NB_MAX

/* the chi-square distribution's 99 % points for 1..4 degrees of freedom
 * (6.6349, 9.2103, 11.3449, 13.2767), as GSL's gsl_cdf_chisq_Pinv(0.99, nb)
 * returns them, to the bit: a table instead of the call, so that the
 * fusion never reaches GSL (and its error handler) at all */
typedef char gate_table_covers_nb[NB == 4 ? 1 : -1];
static const double gate_chi2_99[NB] = {
    0x1.a8a2255a6e928p+2, 0x1.26bb1bbb55514p+3, 0x1.6b0925f3ee5a6p+3, 0x1.a8dac2a1d7835p+3
};

int
sc_fuse_init(sc_fusion *f, int nb, double tau_s)
{
    if (!f || nb < 1 || nb > NB || !(tau_s >= 0.0) || !isfinite(tau_s))
        return SC_EINVAL;
    memset(f, 0, sizeof(*f));
    f->nb = nb;
    f->tau_s = tau_s;
    f->gate_chi2 = gate_chi2_99[nb - 1];
    f->confirm_n = 2;
    return SC_OK;
}

/* x = A^-1 v and optionally inv = A^-1, A symmetric nb x nb */
static int
sym_solve(int nb, double a[][NB], const double v[], double x[], double inv[][NB])
{
    sc_normal ne;
    double cov[SC_NP_MAX][SC_NP_MAX], sol[SC_NP_MAX];
    int i, j, st;
    sc_normal_reset(&ne, nb);
    for (i = 0; i < nb; i++) {
        for (j = 0; j <= i; j++)
            ne.n[i][j] = 0.5 * (a[i][j] + a[j][i]);
        ne.b[i] = v ? v[i] : 0.0;
    }
    st = sc_normal_solve(&ne, 0.0, 1e-15, sol, inv ? cov : NULL, NULL);
    if (st < 0)
        return st;
    for (i = 0; i < nb; i++) {
        if (x)
            x[i] = sol[i];
        for (j = 0; j < nb && inv; j++)
            inv[i][j] = cov[i][j];
    }
    return SC_OK;
}

static double
decay(const sc_fusion *f, sc_epoch t)
{
    double dt;
    if (!(f->tau_s > 0.0) || !f->have_t)
        return 1.0;
    dt = sc_time_diff(t, f->t_last);
    return dt > 0.0 ? exp(-dt / f->tau_s) : 1.0;
}

static int
check_pass(const sc_fusion *f, const sc_fuse_pass *p)
{
    int i, j;
    if (!f || !p || p->nb != f->nb || !isfinite(p->t.f))
        return SC_EINVAL;
    for (i = 0; i < p->nb; i++) {
        if (!isfinite(p->eta[i]) || !isfinite(p->b_lin[i]) || !isfinite(p->correction[i]))
            return SC_EINVAL;
        for (j = 0; j < p->nb; j++)
            if (!isfinite(p->lambda[i][j]))
                return SC_EINVAL;
    }
    return SC_OK;
}

/* the pass's estimate of b_raw: u = b_lin + Lambda^-1 eta - c, and
 * Lambda u (its information-form right side) */
static int
pass_estimate(const sc_fuse_pass *p, double u[], double yu[])
{
    double d[NB], lam[NB][NB];
    int i, j, st;
    memcpy(lam, p->lambda, sizeof(lam));
    if ((st = sym_solve(p->nb, lam, p->eta, d, NULL)) < 0)
        return st;
    for (i = 0; i < p->nb; i++)
        u[i] = p->b_lin[i] + d[i] - p->correction[i];
    for (i = 0; i < p->nb; i++) {
        yu[i] = 0.0;
        for (j = 0; j < p->nb; j++)
            yu[i] += p->lambda[i][j] * u[j];
    }
    return SC_OK;
}

/* nu' (A^-1 + B^-1)^-1 nu for informations a, b and estimates ua, ub */
static int
chi2_between(int nb, double a[][NB], const double ua[], double b[][NB], const double ub[],
             double *chi2)
{
    double ca[NB][NB], cb[NB][NB], s[NB][NB], nu[NB] = {0}, x[NB];
    int i, j, st;
    if ((st = sym_solve(nb, a, NULL, NULL, ca)) < 0 || (st = sym_solve(nb, b, NULL, NULL, cb)) < 0)
        return st;
    for (i = 0; i < nb; i++) {
        nu[i] = ua[i] - ub[i];
        for (j = 0; j < nb; j++)
            s[i][j] = ca[i][j] + cb[i][j];
    }
    if ((st = sym_solve(nb, s, nu, x, NULL)) < 0)
        return st;
    *chi2 = 0.0;
    for (i = 0; i < nb; i++)
        *chi2 += nu[i] * x[i];
    return SC_OK;
}

/* the fused information and estimate with forgetting up to t */
static int
fused_at(const sc_fusion *f, sc_epoch t, double info[][NB], double y[], double b[])
{
    double w = decay(f, t);
    double inf2[NB][NB];
    int i, j;
    for (i = 0; i < f->nb; i++) {
        for (j = 0; j < f->nb; j++)
            info[i][j] = inf2[i][j] = w * f->info[i][j];
        y[i] = w * f->y[i];
    }
    return sym_solve(f->nb, inf2, y, b, NULL);
}

int
sc_fuse_check(const sc_fusion *f, const sc_fuse_pass *pass, double *chi2, double u[])
{
    double uu[NB], yu[NB], info[NB][NB], y[NB], b[NB], lam[NB][NB];
    int st;
    if (!chi2)
        return SC_EINVAL;
    if ((st = check_pass(f, pass)) < 0)
        return st;
    if ((st = pass_estimate(pass, uu, yu)) < 0)
        return st;
    *chi2 = 0.0;
    if (f->n_merged > 0) {
        if ((st = fused_at(f, pass->t, info, y, b)) < 0)
            return st;
        memcpy(lam, pass->lambda, sizeof(lam));
        if ((st = chi2_between(f->nb, lam, uu, info, b, chi2)) < 0)
            return st;
    }
    if (u)
        memcpy(u, uu, (size_t)f->nb * sizeof(double));
    return SC_OK;
}

static void
accumulate(int nb, double info[][NB], double y[], double w, const sc_fuse_pass *p,
           const double yu[])
{
    int i, j;
    for (i = 0; i < nb; i++) {
        for (j = 0; j < nb; j++)
            info[i][j] = w * info[i][j] + 0.5 * (p->lambda[i][j] + p->lambda[j][i]);
        y[i] = w * y[i] + yu[i];
    }
}

/* the flagged pass p joins the pending set; 1 if the set now confirms */
static int
hold(sc_fusion *f, const sc_fuse_pass *p, const double u[], const double yu[])
{
    double pb[NB], lam[NB][NB], pinfo[NB][NB], c2;
    int agree = 1;
    if (f->n_pending > 0) {
        memcpy(pinfo, f->p_info, sizeof(pinfo));
        memcpy(lam, p->lambda, sizeof(lam));
        agree = sym_solve(f->nb, pinfo, f->p_y, pb, NULL) == SC_OK &&
                chi2_between(f->nb, lam, u, pinfo, pb, &c2) == SC_OK && c2 <= f->gate_chi2;
    }
    if (!agree) {
        /* not the same new level either: start the pending set again */
        memset(f->p_info, 0, sizeof(f->p_info));
        memset(f->p_y, 0, sizeof(f->p_y));
        f->n_pending = 0;
    }
    accumulate(f->nb, f->p_info, f->p_y, 1.0, p, yu);
    f->n_pending++;
    f->t_pending = p->t;
    return f->confirm_n > 0 && f->n_pending >= f->confirm_n;
}

int
sc_fuse_add(sc_fusion *f, const sc_fuse_pass *pass, int *outcome, double *chi2)
{
    double u[NB], yu[NB];
    int st;
    if (!outcome || !chi2)
        return SC_EINVAL;
    if ((st = sc_fuse_check(f, pass, chi2, u)) < 0)
        return st;
    pass_estimate(pass, u, yu);
    if (f->n_merged == 0 || *chi2 <= f->gate_chi2) {
        *outcome = f->n_merged == 0 ? SC_FUSE_FIRST : SC_FUSE_MERGED;
        accumulate(f->nb, f->info, f->y, decay(f, pass->t), pass, yu);
        f->n_merged++;
        f->n_pending = 0;
        memset(f->p_info, 0, sizeof(f->p_info));
        memset(f->p_y, 0, sizeof(f->p_y));
    } else {
        f->n_flagged++;
        *outcome = SC_FUSE_FLAGGED;
        if (!hold(f, pass, u, yu))
            return SC_OK;
        /* confirmed step: the held passes become the fused state */
        *outcome = SC_FUSE_RESTARTED;
        memcpy(f->info, f->p_info, sizeof(f->info));
        memcpy(f->y, f->p_y, sizeof(f->y));
        f->n_merged += f->n_pending;
        f->n_restarts++;
        f->n_pending = 0;
        memset(f->p_info, 0, sizeof(f->p_info));
        memset(f->p_y, 0, sizeof(f->p_y));
    }
    f->t_last = pass->t;
    f->have_t = 1;
    return SC_OK;
}

int
sc_fuse_estimate(const sc_fusion *f, const sc_epoch *t, double b_raw[],
                 double cov[][SC_FUSE_NB_MAX], double correction[])
{
    double info[NB][NB], y[NB], b[NB], inv[NB][NB];
    int i, j, st;
    if (!f || !b_raw)
        return SC_EINVAL;
    if (f->n_merged < 1)
        return SC_ENODATA;
    if ((st = fused_at(f, t ? *t : f->t_last, info, y, b)) < 0)
        return st;
    if (cov && (st = sym_solve(f->nb, info, NULL, NULL, inv)) < 0)
        return st;
    for (i = 0; i < f->nb; i++) {
        b_raw[i] = b[i];
        if (correction)
            correction[i] = -b[i];
        for (j = 0; j < f->nb && cov; j++)
            cov[i][j] = inv[i][j];
    }
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* text state */

typedef struct {
    char *buf;
    size_t cap, len;
} sbuf;

/* append text (str != NULL) or one number in %.17g (exact round trip) */
static void
put(sbuf *s, const char *str, double v)
{
    int n;
    if (s->len < s->cap)
        n = str ? snprintf(s->buf + s->len, s->cap - s->len, "%s", str)
                : snprintf(s->buf + s->len, s->cap - s->len, " %.17g", v);
    else      /* full (and terminated): only counted, as snprintf counts */
        n = str ? (int)strlen(str) : snprintf(NULL, 0, " %.17g", v);
    s->len += n > 0 ? (size_t)n : 0;
}

static void
put_row(sbuf *s, const char *key, const double *v, int n)
{
    int i;
    put(s, key, 0.0);
    for (i = 0; i < n; i++)
        put(s, NULL, v[i]);
    put(s, "\n", 0.0);
}

int
sc_fuse_save(const sc_fusion *f, char *buf, size_t cap)
{
    sbuf s = {buf, cap, 0};
    double v[8];
    int i;
    if (!f || !buf || cap < 1)
        return SC_EINVAL;
    buf[0] = '\0';
    v[0] = f->nb; v[1] = f->tau_s; v[2] = f->gate_chi2; v[3] = f->confirm_n;
    put(&s, "selfcal-fusion 1\n", 0.0);
    put_row(&s, "config", v, 4);
    v[0] = f->n_merged; v[1] = f->n_flagged; v[2] = f->n_restarts; v[3] = f->have_t;
    v[4] = (double)f->t_last.s; v[5] = f->t_last.f;
    v[6] = f->n_pending;
    put_row(&s, "counts", v, 7);
    v[0] = (double)f->t_pending.s; v[1] = f->t_pending.f;
    put_row(&s, "pending_t", v, 2);
    for (i = 0; i < f->nb; i++)
        put_row(&s, "info", f->info[i], f->nb);
    put_row(&s, "y", f->y, f->nb);
    for (i = 0; i < f->nb; i++)
        put_row(&s, "pending_info", f->p_info[i], f->nb);
    put_row(&s, "pending_y", f->p_y, f->nb);
    if (s.len >= cap)
        return SC_EFULL;
    return (int)s.len;
}

/* "key v1 v2 ... vn\n" at *p; advances *p */
static int
get_row(const char **p, const char *key, double *v, int n)
{
    size_t kl = strlen(key);
    const char *q = *p;
    char *end;
    int i;
    if (strncmp(q, key, kl) != 0 || q[kl] != ' ')
        return SC_EPARSE;
    q += kl;
    for (i = 0; i < n; i++) {
        if (*q != ' ')
            return SC_EPARSE;
        v[i] = strtod(q, &end);
        if (end == q || !isfinite(v[i]))
            return SC_EPARSE;
        q = end;
    }
    if (*q != '\n')
        return SC_EPARSE;
    *p = q + 1;
    return SC_OK;
}

static int
is_int(double v, double lo, double hi)
{
    return v == floor(v) && v >= lo && v <= hi;
}

int
sc_fuse_load(sc_fusion *f, const char *text)
{
    static const char head[] = "selfcal-fusion 1\n";
    sc_fusion g;
    const char *p = text;
    double v[8];
    int i, nb;
    if (!f || !text)
        return SC_EINVAL;
    if (strncmp(p, head, sizeof(head) - 1) != 0)
        return SC_EPARSE;
    p += sizeof(head) - 1;
    memset(&g, 0, sizeof(g));
    if (get_row(&p, "config", v, 4) < 0 || !is_int(v[0], 1, NB) || !(v[1] >= 0) ||
        !(v[2] > 0) || !is_int(v[3], 0, 1e6))
        return SC_EPARSE;
    nb = g.nb = (int)v[0];
    g.tau_s = v[1];
    g.gate_chi2 = v[2];
    g.confirm_n = (int)v[3];
    if (get_row(&p, "counts", v, 7) < 0 || !is_int(v[0], 0, 2e9) || !is_int(v[1], 0, 2e9) ||
        !is_int(v[2], 0, 2e9) || !is_int(v[3], 0, 1) || !is_int(v[4], -9e15, 9e15) ||
        !(v[5] >= 0 && v[5] < 1) || !is_int(v[6], 0, 2e9))
        return SC_EPARSE;
    g.n_merged = (int)v[0]; g.n_flagged = (int)v[1]; g.n_restarts = (int)v[2];
    g.have_t = (int)v[3]; g.t_last.s = (int64_t)v[4]; g.t_last.f = v[5];
    g.n_pending = (int)v[6];
    if (get_row(&p, "pending_t", v, 2) < 0 || !is_int(v[0], -9e15, 9e15) ||
        !(v[1] >= 0 && v[1] < 1))
        return SC_EPARSE;
    g.t_pending.s = (int64_t)v[0];
    g.t_pending.f = v[1];
    for (i = 0; i < nb; i++)
        if (get_row(&p, "info", g.info[i], nb) < 0)
            return SC_EPARSE;
    if (get_row(&p, "y", g.y, nb) < 0)
        return SC_EPARSE;
    for (i = 0; i < nb; i++)
        if (get_row(&p, "pending_info", g.p_info[i], nb) < 0)
            return SC_EPARSE;
    if (get_row(&p, "pending_y", g.p_y, nb) < 0 || *p != '\0')
        return SC_EPARSE;
    *f = g;
    return SC_OK;
}
