/*
 * npoint.c - normal points (selfcal/npoint.h).
 *
 * Passes over caller-owned arrays: check everything and count the bins
 * (so that nothing is written on error); lay the bins out in info[] and
 * sum each bin's moments into work[] (one pass over the samples); form
 * each bin's point from its window's fit, the window's moments being the
 * bins' moments moved to the centre of the point's bin (binomial shift:
 * the cost is per bin, whatever the window's length); the bin's residuals
 * about the fit
 * (one more pass over the samples); then drop the points with no channel.
 *
 * Scaled time: a bin's moments are in v = (t - tb) / hw, tb the bin's
 * centre, hw = (h + 1/2) bin_s, h the bins each side (half_window, fewer
 * when half_window_s bounds it); a window's fit is in the frame of its
 * point's bin, u = (t - tb_b) / hw = v + (tb_j - tb_b) / hw for bin j of
 * the window, so |u| <= 1 over the window (the Hankel matrix of the fit
 * stays well conditioned) and the shift only adds terms of like sign and
 * size (no cancellation).  The bins sit on one grid, so the shifts are
 * by whole bins, i bin_s / hw with |i| <= h: their matrices are made once
 * per call, not per bin and window.  The point's tag tc (its samples'
 * mean) is inside its bin: the fit is evaluated there.
 */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/npoint.h"
#include "selfcal/status.h"

#define ND (SC_NPOINT_MAX_DEGREE + 1)
#define NM (2 * SC_NPOINT_MAX_DEGREE + 1)
#define TWO_PI (2.0 * SC_PI)

void
sc_npoint_defaults(sc_npoint_config *c)
{
    memset(c, 0, sizeof *c);
    c->bin_s = 1.0;
    c->phase_s = 0.0;
    c->degree = 6;
    c->half_window = 6;
    c->half_window_s = 6.0;
    c->min_points = 3;
}

static int
config_ok(const sc_npoint_config *c)
{
    int k;
    if (!(isfinite(c->bin_s) && c->bin_s > 0.0) || !(c->phase_s >= 0.0 && c->phase_s < c->bin_s)
        || c->degree < 0 || c->degree > SC_NPOINT_MAX_DEGREE || c->half_window < 0
        || c->half_window > SC_NPOINT_MAX_HALF || c->min_points < 1
        || !(isfinite(c->half_window_s) && c->half_window_s >= 0.0))
        return 0;
    for (k = 0; k < 3; k++)
        if (!(isfinite(c->sigma[k]) && c->sigma[k] >= 0.0))
            return 0;
    return 1;
}

/* the bins on each side of a bin's fit: half_window, or fewer when that
 * would reach beyond half_window_s */
static int
half_bins(const sc_npoint_config *c)
{
    double k;
    if (c->half_window_s <= 0.0)
        return c->half_window;
    k = floor(c->half_window_s / c->bin_s * (1.0 + 1e-12));
    return k < (double)c->half_window ? (int)k : c->half_window;
}

/* channel ch (0 range, 1 az, 2 el) of o: available?  value; its group
 * (0 range, 1 angles: az and el share SC_OBS_NO_ANGLES) */
static int
avail(const sc_obs *o, int ch)
{
    return ch == 0 ? !(o->flags & SC_OBS_NO_RANGE) : !(o->flags & SC_OBS_NO_ANGLES);
}

static double
value(const sc_obs *o, int ch)
{
    return ch == 0 ? o->range_m : ch == 1 ? o->az_rad : o->el_rad;
}

static int
group(int ch)
{
    return ch == 0 ? 0 : 1;
}

static long
bin_of(const sc_npoint_config *c, double t_rel)
{
    return (long)floor((t_rel + c->phase_s) / c->bin_s);
}

/* everything checked before anything is written; the non-empty bins */
static int
check_and_count(const sc_npoint_config *c, const sc_obs *obs, int n, int *n_bins)
{
    long k, last = 0;
    int i, ch, nb = 0;
    for (i = 0; i < n; i++) {
        double t = sc_time_diff(obs[i].t, obs[0].t);
        if (!isfinite(obs[i].t.f) || !isfinite(t) || t < 0.0 ||
            (i > 0 && sc_time_diff(obs[i].t, obs[i - 1].t) < 0.0))
            return SC_EINVAL;
        for (ch = 0; ch < 3; ch++)
            if (avail(&obs[i], ch) && !isfinite(value(&obs[i], ch)))
                return SC_EINVAL;
        k = bin_of(c, t);
        if (i == 0 || k != last)
            nb++;
        last = k;
    }
    *n_bins = nb;
    return SC_OK;
}

/* one sample into its bin's moments; x - ref with ref the bin's first
 * value of the channel, the azimuth unwrapped sample by sample */
static void
add_sample(const sc_npoint_config *c, sc_npoint_bin *b, const sc_obs *o, double t, double hw)
{
    double v = (t - b->tb) / hw, p, y[3] = {0.0, 0.0, 0.0}, pw[NM];
    int ch, g, j;
    if (avail(o, 0) || avail(o, 1)) {
        b->tsum += t;
        b->n_time++;
    }
    for (ch = 0; ch < 3; ch++) {
        double x = value(o, ch);
        if (!avail(o, ch))
            continue;
        if (b->n[group(ch)] == 0) {
            b->ref[ch] = x;
            if (ch == 1)
                b->az_last = x, b->az_end = 0.0;
        }
        if (ch == 1) {
            b->az_end += sc_wrap_pi(x - b->az_last);
            b->az_last = x;
            y[ch] = b->az_end;
        } else {
            y[ch] = x - b->ref[ch];
        }
    }
    for (j = 0, p = 1.0; j <= 2 * c->degree; j++, p *= v)
        pw[j] = p;
    for (g = 0; g < 2; g++) {
        if (!avail(o, g))
            continue;
        for (j = 0; j <= 2 * c->degree; j++)
            b->m[g][j] += pw[j];
        if (g == 0) {
            for (j = 0; j <= c->degree; j++)
                b->my[0][j] += pw[j] * y[0];
        } else {
            for (j = 0; j <= c->degree; j++) {
                b->my[1][j] += pw[j] * y[1];
                b->my[2][j] += pw[j] * y[2];
            }
        }
        b->n[g]++;
    }
}

/* info[b].first / count and work[b]'s moments of every non-empty bin */
static void
lay_out_bins(const sc_npoint_config *c, const sc_obs *obs, int n, sc_npoint_info *info,
             sc_npoint_bin *work)
{
    double hw = (half_bins(c) + 0.5) * c->bin_s;
    long k, last = 0;
    int i, b = -1;
    for (i = 0; i < n; i++) {
        double t = sc_time_diff(obs[i].t, obs[0].t);
        k = bin_of(c, t);
        if (i == 0 || k != last) {
            b++;
            memset(&info[b], 0, sizeof info[b]);
            memset(&work[b], 0, sizeof work[b]);
            info[b].first = i;
            work[b].tb = ((double)k + 0.5) * c->bin_s - c->phase_s;
        }
        info[b].count++;
        add_sample(c, &work[b], &obs[i], t, hw);
        last = k;
    }
}

/* moments about v moved to u = v + d: out[k] = sum_m C(k, m) d^(k-m) in[m],
 * k <= kmax.  The matrix (lower triangle, row k from T + k (k + 1) / 2) is
 * made once per bin and window and applied to the bin's moments of both
 * groups and their three channels */
#define TRI(k) ((k) * ((k) + 1) / 2)

/* Pascal's triangle, rows 0 .. NM - 1: C(k, m) at TRI(k) + m */
#if SC_NPOINT_MAX_DEGREE != 8
#error "the table of binomials is for SC_NPOINT_MAX_DEGREE 8 (rows 0 .. 16)"
#endif
static const double binom[TRI(NM)] = {
    1, 1, 1, 1, 2, 1, 1, 3, 3, 1, 1, 4, 6, 4, 1, 1, 5, 10, 10, 5, 1, 1, 6, 15, 20, 15, 6, 1,
    1, 7, 21, 35, 35, 21, 7, 1, 1, 8, 28, 56, 70, 56, 28, 8, 1, 1, 9, 36, 84, 126, 126, 84,
    36, 9, 1, 1, 10, 45, 120, 210, 252, 210, 120, 45, 10, 1, 1, 11, 55, 165, 330, 462, 462,
    330, 165, 55, 11, 1, 1, 12, 66, 220, 495, 792, 924, 792, 495, 220, 66, 12, 1, 1, 13, 78,
    286, 715, 1287, 1716, 1716, 1287, 715, 286, 78, 13, 1, 1, 14, 91, 364, 1001, 2002, 3003,
    3432, 3003, 2002, 1001, 364, 91, 14, 1, 1, 15, 105, 455, 1365, 3003, 5005, 6435, 6435,
    5005, 3003, 1365, 455, 105, 15, 1, 1, 16, 120, 560, 1820, 4368, 8008, 11440, 12870,
    11440, 8008, 4368, 1820, 560, 120, 16, 1
};

static void
shift_matrix(double d, int kmax, double *T)
{
    double dp[NM];
    int k, m;
    dp[0] = 1.0;
    for (k = 1; k <= kmax; k++)
        dp[k] = dp[k - 1] * d;
    for (k = 0; k <= kmax; k++)
        for (m = 0; m <= k; m++)
            T[TRI(k) + m] = binom[TRI(k) + m] * dp[k - m];
}

static void
shift(const double *T, const double *in, int kmax, double *out)
{
    int k, m;
    /* two rows at a time: they share the loads of in[] */
    for (k = 0; k + 1 <= kmax; k += 2) {
        const double *r0 = T + TRI(k), *r1 = r0 + k + 1;
        double s0 = 0.0, s1 = 0.0;
        for (m = 0; m <= k; m++) {
            s0 += r0[m] * in[m];
            s1 += r1[m] * in[m];
        }
        out[k] = s0;
        out[k + 1] = s1 + r1[k + 1] * in[k + 1];
    }
    if (k == kmax) {
        const double *r0 = T + TRI(k);
        double s0 = 0.0;
        for (m = 0; m <= k; m++)
            s0 += r0[m] * in[m];
        out[k] = s0;
    }
}

/* the shifts by whole bins, i bin_s / hw for i = -h .. h: matrix i at
 * T + (i + h) TRI(kmax + 1) */
static void
bin_shifts(const sc_npoint_config *c, int kmax, double *T)
{
    int h = half_bins(c), i, sz = TRI(kmax + 1);
    double hw = (h + 0.5) * c->bin_s;
    for (i = -h; i <= h; i++)
        shift_matrix(i * c->bin_s / hw, kmax, T + (i + h) * sz);
}

/* Cholesky factor L of the Hankel matrix G_jk = S[j+k] (j, k <= d):
 * 0 ok, -1 singular (a pivot below 1e-12 of its diagonal) */
static int
chol(const double *S, int d, double L[ND][ND])
{
    int i, j, k, m = d + 1;
    for (i = 0; i < m; i++)
        for (j = 0; j <= i; j++) {
            double v = S[i + j];
            for (k = 0; k < j; k++)
                v -= L[i][k] * L[j][k];
            if (i == j) {
                if (!(v > 1e-12 * S[2 * i]))
                    return -1;
                L[i][i] = sqrt(v);
            } else {
                L[i][j] = v / L[j][j];
            }
        }
    return 0;
}

/* G a = rhs from chol's factor (L not written) */
static void
chol_solve(double L[ND][ND], const double *rhs, int d, double *a)
{
    double y[ND];
    int i, k, m = d + 1;
    for (i = 0; i < m; i++) {
        double v = rhs[i];
        for (k = 0; k < i; k++)
            v -= L[i][k] * y[k];
        y[i] = v / L[i][i];
    }
    for (i = m - 1; i >= 0; i--) {
        double v = y[i];
        for (k = i + 1; k < m; k++)
            v -= L[k][i] * a[k];
        a[i] = v / L[i][i];
    }
}

/*
 * The variance of a point over sigma^2 / n (note 2): the point is the
 * bin's mean less g'a, g_k = mean over the bin of u^k less uc^k, uc the
 * point's tag in the window's frame (k >= 1; g_0 = 0; up[k] = uc^k),
 * a = S^-1 sum_W x_j y_j the window's fit; with white noise of variance
 * sigma^2, Var / sigma^2 = 1 / n - (2 / n) g'S^-1 mb + g'S^-1 g, mb the
 * bin's sums of u^k (the bin is in the window), L the factor of S.
 * *f = n Var / sigma^2; 0, or -1 (not positive).
 */
static int
var_factor(double L[ND][ND], const double *mb, const double *up, int nb, int d,
           double *f)
{
    double gv[ND], z[ND], gz = 0.0, mz = 0.0;
    int k;
    gv[0] = 0.0;
    for (k = 1; k <= d; k++)
        gv[k] = mb[k] / nb - up[k];
    chol_solve(L, gv, d, z);
    for (k = 0; k <= d; k++) {
        gz += gv[k] * z[k];
        mz += mb[k] * z[k];
    }
    *f = 1.0 - 2.0 * mz + nb * gz;
    return *f > 0.0 ? 0 : -1;
}

static double
horner(const double *a, int d, double u)
{
    double v = a[d];
    int k;
    for (k = d - 1; k >= 0; k--)
        v = v * u + a[k];
    return v;
}

/* the window of bin b: bins jlo .. jhi (within half_bins bin numbers);
 * its frame's origin tb (bin b's centre) and scale hw; tc the point's tag
 * (s from the first sample), up[k] = ((tc - tb) / hw)^k */
typedef struct {
    int b, jlo, jhi;
    double tb, tc, hw, up[ND];
} window;

static void
window_of(const sc_npoint_config *c, const sc_npoint_bin *work, int nb, int b, window *w)
{
    double span = (half_bins(c) + 0.5) * c->bin_s;
    int k;
    w->b = w->jlo = w->jhi = b;
    while (w->jlo > 0 && work[b].tb - work[w->jlo - 1].tb < span)
        w->jlo--;
    while (w->jhi < nb - 1 && work[w->jhi + 1].tb - work[b].tb < span)
        w->jhi++;
    w->tb = work[b].tb;
    w->tc = work[b].n_time ? work[b].tsum / work[b].n_time : work[b].tb;
    w->hw = span;
    w->up[0] = 1.0;
    for (k = 1; k <= c->degree; k++)
        w->up[k] = w->up[k - 1] * ((w->tc - w->tb) / span);
}

/* the offset of each window bin's reference from the window's first
 * (jlo) reference, for channel ch; the azimuth chained across the bins
 * (the step from one bin's last sample to the next one's first taken the
 * shorter way round, as inside a bin) */
static void
offsets(const sc_npoint_bin *work, const window *w, int ch, double *off)
{
    int j, g = group(ch), have = 0;
    double o = 0.0, ref0 = 0.0, last = 0.0;
    for (j = w->jlo; j <= w->jhi; j++) {
        const sc_npoint_bin *b = &work[j];
        off[j - w->jlo] = 0.0;
        if (b->n[g] == 0)
            continue;
        if (!have) {
            have = 1;
            ref0 = b->ref[ch];
            o = 0.0;
        } else if (ch == 1) {
            o += sc_wrap_pi(b->ref[ch] - last);
        } else {
            o = b->ref[ch] - ref0;
        }
        off[j - w->jlo] = o;
        if (ch == 1) {
            o += b->az_end;
            last = b->az_last;
        }
    }
}

/* the bin's residuals about the fits of its group: rms per channel */
static void
bin_rms(const sc_obs *obs, const sc_npoint_info *inf, const sc_npoint_bin *b, const window *w,
        int d, int ch0, int nch, double a[2][ND], const double *boff, double *rms)
{
    double sum2[2] = {0, 0}, az = 0.0, last = 0.0;
    int i, q, started = 0;
    for (i = inf->first; i < inf->first + inf->count; i++) {
        double u;
        if (!avail(&obs[i], ch0))
            continue;
        u = (sc_time_diff(obs[i].t, obs[0].t) - w->tb) / w->hw;
        for (q = 0; q < nch; q++) {
            int ch = ch0 + q;
            double x = value(&obs[i], ch), y, r;
            if (ch == 1) {
                az = started ? az + sc_wrap_pi(x - last) : 0.0;
                last = x;
                y = az;
            } else {
                y = x - b->ref[ch];
            }
            r = y + boff[q] - horner(a[q], d, u);
            sum2[q] += r * r;
        }
        started = 1;
    }
    for (q = 0; q < nch; q++)
        rms[q] = sqrt(sum2[q] / b->n[group(ch0)]);
}

/* a window's moments in u (its frame), both groups: S (sums of u^k), mb
 * (the point's bin's alone), rhs (sums of (x - ref_w) u^k per channel), nw
 * (samples), off (each bin's reference from the window's first, per
 * channel) */
typedef struct {
    double S[2][NM], mb[2][NM], rhs[3][ND];
    double off[3][2 * SC_NPOINT_MAX_HALF + 1];
    int nw[2];
} window_sums;

static void
sum_window(const sc_npoint_config *c, const sc_npoint_bin *work, const window *w,
           const double *Tb, window_sums *a)
{
    double sm[NM], tmp[ND];
    int d = c->degree, h = half_bins(c), sz = TRI(2 * d + 1), j, k, g, ch;
    memset(a, 0, sizeof *a);
    for (ch = 0; ch < 3; ch++)
        offsets(work, w, ch, a->off[ch]);
    for (j = w->jlo; j <= w->jhi; j++) {
        const sc_npoint_bin *b = &work[j];
        /* every sample with both groups: the same sums of the same powers */
        int same = b->n[0] == b->n_time && b->n[1] == b->n_time;
        /* the shift from bin j's frame to the window's, by whole bins */
        int i = (int)lround((b->tb - w->tb) / c->bin_s);
        const double *T = Tb + (i + h) * sz;
        if (b->n[0] == 0 && b->n[1] == 0)
            continue;
        for (g = 0; g < 2; g++) {
            if (b->n[g] == 0)
                continue;
            a->nw[g] += b->n[g];
            if (j == w->b)
                memcpy(sm, b->m[g], sizeof sm);   /* the window's own frame */
            else if (g == 0 || !same)
                shift(T, b->m[g], 2 * d, sm);
            for (k = 0; k <= 2 * d; k++)
                a->S[g][k] += sm[k];
            /* sum (x - ref_w) u^k = sum (x - ref_j) u^k + (ref_j - ref_w) sum u^k */
            for (ch = g; ch <= 2 * g; ch++) {
                double oj = a->off[ch][j - w->jlo];
                const double *my = b->my[ch];
                if (j != w->b) {
                    shift(T, b->my[ch], d, tmp);
                    my = tmp;
                }
                for (k = 0; k <= d; k++)
                    a->rhs[ch][k] += my[k] + oj * sm[k];
            }
            if (j == w->b)
                memcpy(a->mb[g], sm, sizeof a->mb[g]);
        }
    }
}

/*
 * The channels of one group (range; or azimuth and elevation) formed for
 * the window's bin from the window's moments: the fit, the bin's mean
 * with the fit's within-bin motion removed (npoint.h note 1).  Returns 1
 * formed, 0 not (too few samples, singular).
 */
static int
form_group(const sc_npoint_config *c, const sc_obs *obs, const sc_npoint_bin *work,
           const window *w, const window_sums *ws, int ch0, int nch, sc_obs *o,
           sc_npoint_info *inf, sc_npoint_stats *s)
{
    const sc_npoint_bin *bb = &work[w->b];
    double a[2][ND], L[ND][ND], boff[2], rms[2], f = 1.0;
    int d = c->degree, g = group(ch0), k, q, nb = bb->n[g], nw = ws->nw[g];
    const double *S = ws->S[g], *mb = ws->mb[g];
    if (nb == 0)
        return 0;
    if (nb < c->min_points) {
        for (q = 0; q < nch; q++)
            s->n_short[ch0 + q]++;
        return 0;
    }
    if (nw < d + 2 || chol(S, d, L) < 0) {
        for (q = 0; q < nch; q++)
            s->n_unfit[ch0 + q]++;
        return 0;
    }
    for (q = 0; q < nch; q++)
        chol_solve(L, ws->rhs[ch0 + q], d, a[q]);
    for (q = 0; q < nch; q++) {
        int ch = ch0 + q;
        /* mean(x) - sum_k>=1 c_k (mean(u^k) - uc^k): the plain mean, less
         * the fit's motion between tc and the samples */
        double v = bb->my[ch][0] / nb;
        for (k = 1; k <= d; k++)
            v -= a[q][k] * (mb[k] / nb - w->up[k]);
        boff[q] = ws->off[ch][w->b - w->jlo];
        v += bb->ref[ch];
        if (ch == 1) {
            if (bb->ref[1] >= 0.0 && bb->ref[1] < TWO_PI)
                v = v < 0.0 ? v + TWO_PI : v >= TWO_PI ? v - TWO_PI : v;
            o->az_rad = v;
        } else if (ch == 0) {
            o->range_m = v;
        } else {
            o->el_rad = v;
        }
    }
    bin_rms(obs, inf, bb, w, d, ch0, nch, a, boff, rms);
    /* a window shortened by half_window_s: its fit's noise is not small
     * against the bin's mean; the point's sigma carries it (note 2) */
    if (half_bins(c) < c->half_window && var_factor(L, mb, w->up, nb, d, &f) < 0)
        f = 1.0;
    for (q = 0; q < nch; q++) {
        int ch = ch0 + q;
        double sg = c->sigma[ch] > 0.0 ? c->sigma[ch] : nb > 1 ? rms[q] * sqrt(nb / (nb - 1.0))
                                                               : 0.0;
        inf->n[ch] = nb;
        inf->rms[ch] = rms[q];
        inf->sigma[ch] = sg * sqrt(f / (double)nb);
    }
    return 1;
}

int
sc_npoint_make(const sc_npoint_config *c, const sc_obs *obs, int n, sc_obs *out,
               sc_npoint_info *info, sc_npoint_bin *work, int cap, int *n_out,
               sc_npoint_stats *s)
{
    sc_npoint_stats st;
    /* the shifts by whole bins (bin_shifts): 30 kB at the largest degree
     * and window */
    double Tb[(2 * SC_NPOINT_MAX_HALF + 1) * TRI(NM)];
    int nb = 0, b, m = 0, r, a;
    if (!c || (!obs && n > 0) || !out || !info || !work || !n_out || !s || n < 0 ||
        !config_ok(c))
        return SC_EINVAL;
    if (n > 0 && check_and_count(c, obs, n, &nb) < 0)
        return SC_EINVAL;
    if (nb > cap)
        return SC_EFULL;
    memset(&st, 0, sizeof st);
    st.n_in = n;
    st.n_bins = nb;
    if (n > 0)
        lay_out_bins(c, obs, n, info, work);
    if (nb > 0)
        bin_shifts(c, 2 * c->degree, Tb);
    for (b = 0; b < nb; b++) {
        window w;
        window_sums ws;
        sc_obs *o = &out[b];
        window_of(c, work, nb, b, &w);
        sum_window(c, work, &w, Tb, &ws);
        memset(o, 0, sizeof *o);
        o->t = sc_time_add(obs[0].t, w.tc);
        r = form_group(c, obs, work, &w, &ws, 0, 1, o, &info[b], &st);
        a = form_group(c, obs, work, &w, &ws, 1, 2, o, &info[b], &st);
        o->flags = (r ? 0u : SC_OBS_NO_RANGE) | (a ? 0u : SC_OBS_NO_ANGLES);
    }
    /* only points with a channel formed; m <= b, so in place */
    for (b = 0; b < nb; b++)
        if ((out[b].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
            (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) {
            if (m != b) {
                out[m] = out[b];
                info[m] = info[b];
            }
            m++;
        }
    st.n_out = m;
    *n_out = m;
    *s = st;
    return SC_OK;
}
