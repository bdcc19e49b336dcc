/*
 * prep_stat.c - steps 2 and 3 of the preprocessing: random-error
 * statistics (variate differences, polynomial residuals) and outlier
 * detection / replacement by a sliding polynomial fit.  See selfcal/prep.h.
 */
#include <math.h>
#include <string.h>

#include "selfcal/prep.h"
#include "selfcal/status.h"

#define NB (SC_PREP_MAX_DEGREE + 1)
/* 1 / Phi^-1(3/4): MAD to sigma for a Gaussian */
#define MAD_SIGMA 1.482602218505602

static const unsigned char ch_mark[3] = {SC_PREP_MARK_RANGE, SC_PREP_MARK_AZ, SC_PREP_MARK_EL};

static double
chan(const sc_obs *o, int ch)
{
    return ch == SC_PREP_RANGE ? o->range_m : ch == SC_PREP_AZ ? o->az_rad : o->el_rad;
}

static void
chan_set(sc_obs *o, int ch, double v)
{
    if (ch == SC_PREP_RANGE)
        o->range_m = v;
    else if (ch == SC_PREP_AZ)
        o->az_rad = v;
    else
        o->el_rad = v;
}

/* the channel is present (not flagged out) */
static int
chan_ok(const sc_obs *o, int ch)
{
    return !(o->flags & (ch == SC_PREP_RANGE ? SC_OBS_NO_RANGE : SC_OBS_NO_ANGLES));
}

/* k-th smallest of x[0..n-1] (Hoare's selection; reorders x), O(n) */
static double
select_k(double *x, int n, int k)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        double piv = x[lo + (hi - lo) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (x[i] < piv)
                i++;
            while (x[j] > piv)
                j--;
            if (i <= j) {
                double t = x[i];
                x[i++] = x[j];
                x[j--] = t;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break;
    }
    return x[k];
}

static double
median(double *x, int n)
{
    double a = select_k(x, n, n / 2);
    return n % 2 ? a : 0.5 * (a + select_k(x, n / 2, n / 2 - 1) );
}

static double
binom(int n, int k)
{
    double b = 1.0;
    int i;
    for (i = 1; i <= k; i++)
        b = b * (n - k + i) / i;
    return b;
}

/* nominal sample interval: the median spacing */
static double
nominal_step(const double *t, int n, double *scratch)
{
    int i;
    if (n < 2)
        return 0.0;
    for (i = 0; i + 1 < n; i++)
        scratch[i] = t[i + 1] - t[i];
    return median(scratch, n - 1);
}

/* ---- polynomial block fits ------------------------------------------ */

typedef struct {
    int m;                    /* coefficients: degree + 1 */
    double tm, th;            /* x = (t - tm) / th in [-1, 1] */
    double c[NB];
} poly;

static int
chol_solve(int m, double a[NB][NB], double b[NB])
{
    int i, j, k;
    for (j = 0; j < m; j++) {
        double d = a[j][j];
        for (k = 0; k < j; k++)
            d -= a[j][k] * a[j][k];
        if (!(d > 1e-12 * (a[j][j] > 0 ? a[j][j] : 1.0)))
            return -1;
        a[j][j] = sqrt(d);
        for (i = j + 1; i < m; i++) {
            double s = a[i][j];
            for (k = 0; k < j; k++)
                s -= a[i][k] * a[j][k];
            a[i][j] = s / a[j][j];
        }
    }
    for (i = 0; i < m; i++) {
        for (k = 0; k < i; k++)
            b[i] -= a[i][k] * b[k];
        b[i] /= a[i][i];
    }
    for (i = m - 1; i >= 0; i--) {
        for (k = i + 1; k < m; k++)
            b[i] -= a[k][i] * b[k];
        b[i] /= a[i][i];
    }
    return 0;
}

static double
poly_eval(const poly *p, double t)
{
    double x = (t - p->tm) / p->th, v = 0.0;
    int k;
    for (k = p->m - 1; k >= 0; k--)
        v = v * x + p->c[k];
    return v;
}

/* fit channel ch over obs[lo..hi-1], skipping flagged-out and marked
 * points and those with skip[i - lo] set (skip may be NULL); returns the
 * number used, or -1 if too few / singular */
static int
fit_block_skip(const sc_obs *obs, const double *t, const unsigned char *mark, int ch,
               int lo, int hi, int degree, const unsigned char *skip, poly *p)
{
    double a[NB][NB], x0 = 0.0;
    int i, j, k, used = 0;
    memset(a, 0, sizeof a);
    memset(p, 0, sizeof *p);
    p->m = degree + 1;
    p->tm = 0.5 * (t[lo] + t[hi - 1]);
    p->th = 0.5 * (t[hi - 1] - t[lo]);
    if (!(p->th > 0.0))
        return -1;
    /* values relative to the first usable one: keeps the range's 1e6 m out
     * of the normal equations' rounding */
    for (i = lo; i < hi; i++)
        if (chan_ok(&obs[i], ch) && !(mark[i] & ch_mark[ch])) {
            x0 = chan(&obs[i], ch);
            break;
        }
    for (i = lo; i < hi; i++) {
        double x, pw[NB], y;
        if (!chan_ok(&obs[i], ch) || (mark[i] & ch_mark[ch]) || (skip && skip[i - lo]))
            continue;
        x = (t[i] - p->tm) / p->th;
        y = chan(&obs[i], ch) - x0;
        pw[0] = 1.0;
        for (k = 1; k < p->m; k++)
            pw[k] = pw[k - 1] * x;
        for (j = 0; j < p->m; j++) {
            p->c[j] += pw[j] * y;
            for (k = 0; k <= j; k++)
                a[j][k] += pw[j] * pw[k];
        }
        used++;
    }
    if (used < p->m + 1 || chol_solve(p->m, a, p->c) < 0)
        return -1;
    p->c[0] += x0;
    return used;
}

static int
fit_block(const sc_obs *obs, const double *t, const unsigned char *mark, int ch,
          int lo, int hi, int degree, poly *p)
{
    return fit_block_skip(obs, t, mark, ch, lo, hi, degree, NULL, p);
}

/* segment ends: the next index after s0 where a gap > max_gap_s starts */
static int
segment_end(const double *t, int n, int s0, double max_gap_s)
{
    int i = s0 + 1;
    while (i < n && t[i] - t[i - 1] <= max_gap_s)
        i++;
    return i;
}

/* ---- step 2 --------------------------------------------------------- */

/* variate differences of one channel */
static void
noise_vd(const sc_prep_noise_config *c, const sc_obs *obs, int n, sc_prep_work *w,
         double h, int ch, sc_prep_noise_stats *s)
{
    int k = c->diff_order, i, j, m = 0;
    double cb = binom(2 * k, k), ss = 0.0, coef[SC_PREP_MAX_DIFF + 1];
    for (j = 0; j <= k; j++)
        coef[j] = ((k - j) % 2 ? -1.0 : 1.0) * binom(k, j);
    for (i = 0; i + k < n; i++) {
        double d = 0.0;
        if (fabs(w->t[i + k] - w->t[i] - k * h) > 0.1 * h)
            continue;
        for (j = 0; j <= k; j++) {
            const sc_obs *o = &obs[i + j];
            if (!chan_ok(o, ch) || (w->mark[i + j] & ch_mark[ch]))
                break;
            d += coef[j] * chan(o, ch);
        }
        if (j <= k)
            continue;
        w->scratch[m++] = d;
        ss += d * d;
    }
    s->n_diff[ch] = m;
    if (m < 2 * k + 10)
        return;
    s->sigma_vd[ch] = sqrt(ss / m / cb);
    for (i = 0; i < m; i++)
        w->scratch[i] = fabs(w->scratch[i]);
    s->sigma_mad[ch] = MAD_SIGMA * median(w->scratch, m) / sqrt(cb);
}

/* polynomial residuals of one channel, non-overlapping blocks */
static void
noise_fit(const sc_prep_noise_config *c, const sc_obs *obs, int n, const sc_prep_work *w,
          int ch, sc_prep_noise_stats *s)
{
    double ss = 0.0;
    int s0 = 0, dof = 0, used_all = 0;
    while (s0 < n) {
        int s1 = segment_end(w->t, n, s0, c->max_gap_s), lo;
        for (lo = s0; lo < s1; lo += c->fit_window) {
            int hi = lo + c->fit_window < s1 ? lo + c->fit_window : s1, i, used;
            poly p;
            if (hi - lo < c->fit_degree + 3
                || (used = fit_block(obs, w->t, w->mark, ch, lo, hi, c->fit_degree, &p)) < 0)
                continue;
            for (i = lo; i < hi; i++)
                if (chan_ok(&obs[i], ch) && !(w->mark[i] & ch_mark[ch])) {
                    double r = chan(&obs[i], ch) - poly_eval(&p, w->t[i]);
                    ss += r * r;
                }
            dof += used - p.m;
            used_all += used;
        }
        s0 = s1;
    }
    s->n_fit[ch] = used_all;
    if (dof > 0)
        s->sigma_fit[ch] = sqrt(ss / dof);
}

int
sc_prep_noise(const sc_prep_noise_config *c, const sc_obs *obs, int n, sc_prep_work *w,
              sc_prep_noise_stats *s)
{
    int ch, any_mark = 0, i, st = SC_OK;
    double h;
    if (!c || !obs || !w || !s || n < 1 || n > w->cap || !w->t || !w->scratch || !w->mark)
        return SC_EINVAL;
    if (c->diff_order < 1 || c->diff_order > SC_PREP_MAX_DIFF || c->fit_degree < 0
        || c->fit_degree > SC_PREP_MAX_DEGREE || c->fit_window < c->fit_degree + 3
        || c->fit_window > SC_PREP_MAX_WINDOW || !(c->max_gap_s > 0.0))
        return SC_EINVAL;
    memset(s, 0, sizeof *s);
    h = nominal_step(w->t, n, w->scratch);
    s->step_s = h;
    for (i = 0; i < n; i++)
        any_mark |= w->mark[i];
    for (ch = 0; ch < 3; ch++) {
        noise_vd(c, obs, n, w, h, ch, s);
        noise_fit(c, obs, n, w, ch, s);
        s->sigma[ch] = (any_mark & ch_mark[ch]) ? s->sigma_vd[ch] : s->sigma_mad[ch];
        if (s->n_diff[ch] < 2 * c->diff_order + 10)
            st = SC_ENODATA;
    }
    return st;
}

/* ---- step 3 --------------------------------------------------------- */

typedef struct {
    const sc_prep_outlier_config *c;
    sc_obs *obs;
    int n;
    sc_prep_work *w;
    int ch;
    double sigma;             /* POLY: of the test, floor included */
    double floor;             /* the floor of the test's sigma */
    int n_unfit;
    int floored;              /* HAMPEL: blocks whose MAD sigma was below
                                 the floor, this round */
} outlier_ctx;

/* the k-sigma or Hampel threshold of a block and its residual centre */
static void
block_threshold(outlier_ctx *x, const poly *p, int lo, int hi, double *centre,
                double *thr)
{
    double buf[SC_PREP_MAX_WINDOW], sig;
    int i, m = 0;
    *centre = 0.0;
    *thr = x->c->k_sigma * x->sigma;
    if (x->c->method != SC_PREP_OUTLIER_HAMPEL)
        return;
    for (i = lo; i < hi; i++)
        if (chan_ok(&x->obs[i], x->ch))
            buf[m++] = chan(&x->obs[i], x->ch) - poly_eval(p, x->w->t[i]);
    if (m < 3)
        return;
    *centre = median(buf, m);
    for (i = 0; i < m; i++)
        buf[i] = fabs(buf[i] - *centre);
    sig = MAD_SIGMA * median(buf, m);
    if (sig < x->floor) {
        sig = x->floor;
        x->floored++;
    }
    *thr = x->c->k_sigma * sig;
}

/*
 * The Hampel method's fit must not be pulled by a burst before anything is
 * marked (its MAD would then hide the burst): a least-trimmed start, the
 * fit refitted without the quarter of the points with the largest
 * residuals (a burst of 5 in 32 is 16 %).
 */
static int
trimmed_fit(const outlier_ctx *x, int lo, int hi, poly *p)
{
    double r[SC_PREP_MAX_WINDOW], q[SC_PREP_MAX_WINDOW], cut;
    unsigned char skip[SC_PREP_MAX_WINDOW];
    int i, m = 0;
    if (fit_block(x->obs, x->w->t, x->w->mark, x->ch, lo, hi, x->c->degree, p) < 0)
        return -1;
    for (i = lo; i < hi; i++) {
        r[i - lo] = fabs(chan(&x->obs[i], x->ch) - poly_eval(p, x->w->t[i]));
        if (chan_ok(&x->obs[i], x->ch) && !(x->w->mark[i] & ch_mark[x->ch]))
            q[m++] = r[i - lo];
    }
    if (m < 8)
        return 0;
    cut = select_k(q, m, (3 * m) / 4);
    for (i = lo; i < hi; i++)
        skip[i - lo] = r[i - lo] > cut;
    if (fit_block_skip(x->obs, x->w->t, x->w->mark, x->ch, lo, hi, x->c->degree, skip, p) < 0)
        return fit_block(x->obs, x->w->t, x->w->mark, x->ch, lo, hi, x->c->degree, p);
    return 0;
}

/* one block: fit [lo, hi), test the points it owns [own_lo, own_hi);
 * new marks go to scratch (1.0 marked) */
static void
test_block(outlier_ctx *x, int lo, int hi, int own_lo, int own_hi)
{
    double *t = x->w->t, centre, thr;
    poly p;
    int i, st;
    st = x->c->method == SC_PREP_OUTLIER_HAMPEL
         ? trimmed_fit(x, lo, hi, &p)
         : fit_block(x->obs, t, x->w->mark, x->ch, lo, hi, x->c->degree, &p);
    if (st < 0) {
        for (i = own_lo; i < own_hi; i++) {
            x->w->scratch[i] = 0.0;
            x->w->fit[i] = NAN;
        }
        x->n_unfit += own_hi - own_lo;
        return;
    }
    block_threshold(x, &p, lo, hi, &centre, &thr);
    for (i = own_lo; i < own_hi; i++) {
        double f = poly_eval(&p, t[i]);
        x->w->fit[i] = f + centre;
        x->w->scratch[i] = chan_ok(&x->obs[i], x->ch)
                           && fabs(chan(&x->obs[i], x->ch) - f - centre) > thr ? 1.0 : 0.0;
    }
}

/* cover one segment [s0, s1) with blocks every window/2 points */
static void
test_segment(outlier_ctx *x, int s0, int s1)
{
    int len = s1 - s0, wdw = x->c->window, nb, j, prev_c = 0;
    if (len < x->c->degree + 3) {
        for (j = s0; j < s1; j++) {
            x->w->scratch[j] = 0.0;
            x->w->fit[j] = NAN;
        }
        x->n_unfit += len;
        return;
    }
    if (len <= wdw) {
        test_block(x, s0, s1, s0, s1);
        return;
    }
    nb = (len - wdw + wdw / 2 - 1) / (wdw / 2) + 1;
    for (j = 0; j < nb; j++) {
        int b = s0 + (int)((double)j * (len - wdw) / (nb - 1) + 0.5);
        int cj = b + wdw / 2, own_lo, own_hi;
        int bn = s0 + (int)((double)(j + 1) * (len - wdw) / (nb - 1) + 0.5);
        own_lo = j == 0 ? s0 : (prev_c + cj) / 2;
        own_hi = j == nb - 1 ? s1 : (cj + bn + wdw / 2) / 2;
        test_block(x, b, b + wdw, own_lo, own_hi);
        prev_c = cj;
    }
}

/* rounds of fit + test for one channel until the marks settle */
static int
detect_channel(outlier_ctx *x)
{
    int round, n = x->n, i;
    for (round = 1; round <= x->c->max_iter; round++) {
        int s0 = 0, changed = 0;
        x->n_unfit = 0;
        x->floored = 0;
        while (s0 < n) {
            int s1 = segment_end(x->w->t, n, s0, x->c->max_gap_s);
            test_segment(x, s0, s1);
            s0 = s1;
        }
        for (i = 0; i < n; i++) {
            int was = (x->w->mark[i] & ch_mark[x->ch]) != 0, now = x->w->scratch[i] != 0.0;
            if (was != now) {
                x->w->mark[i] ^= ch_mark[x->ch];
                changed++;
            }
        }
        if (!changed)
            return round;
    }
    return x->c->max_iter;
}

/* replace short runs of marked points, cut long ones */
static void
apply_channel(outlier_ctx *x, sc_prep_outlier_stats *s)
{
    int n = x->n, i = 0, ch = x->ch;
    unsigned cut = ch == SC_PREP_RANGE ? SC_OBS_NO_RANGE : SC_OBS_NO_ANGLES;
    while (i < n) {
        int j = i, k;
        if (!chan_ok(&x->obs[i], ch) || !(x->w->mark[i] & ch_mark[ch])) {
            i++;
            continue;
        }
        while (j < n && chan_ok(&x->obs[j], ch) && (x->w->mark[j] & ch_mark[ch])
               && (j == i || x->w->t[j] - x->w->t[j - 1] <= x->c->max_gap_s))
            j++;
        for (k = i; k < j; k++) {
            if (j - i <= x->c->max_run && isfinite(x->w->fit[k])) {
                chan_set(&x->obs[k], ch, x->w->fit[k]);
                x->obs[k].flags |= SC_OBS_REPLACED;
                s->n_replaced[ch]++;
            } else {
                x->obs[k].flags |= SC_OBS_EDITED | cut;
                s->n_cut[ch]++;
            }
        }
        if (j - i > x->c->max_run)
            s->n_runs_cut++;
        i = j;
    }
}

int
sc_prep_outliers(const sc_prep_outlier_config *c, const double sigma[3], sc_obs *obs,
                 int n, sc_prep_work *w, int apply, sc_prep_outlier_stats *s)
{
    static const double num_floor[3] = {SC_PREP_SIGMA_MIN_RANGE_M, SC_PREP_SIGMA_MIN_ANGLE_RAD,
                                        SC_PREP_SIGMA_MIN_ANGLE_RAD};
    outlier_ctx x;
    int ch;
    if (!c || !sigma || !obs || !w || !s || n < 1 || n > w->cap || !w->t || !w->fit
        || !w->scratch || !w->mark)
        return SC_EINVAL;
    if (c->window < c->degree + 3 || c->window > SC_PREP_MAX_WINDOW || c->window < 4
        || c->degree < 0 || c->degree > SC_PREP_MAX_DEGREE || !(c->k_sigma > 0.0)
        || c->max_run < 0 || c->max_iter < 1 || !(c->max_gap_s > 0.0))
        return SC_EINVAL;
    for (ch = 0; ch < 3; ch++)
        if (!(c->sigma_floor[ch] >= 0.0 && isfinite(c->sigma_floor[ch]))
            || (c->method == SC_PREP_OUTLIER_POLY
                && !(sigma[ch] >= 0.0 && isfinite(sigma[ch]))))
            return SC_EINVAL;
    memset(s, 0, sizeof *s);
    x.c = c;
    x.obs = obs;
    x.n = n;
    x.w = w;
    for (ch = 0; ch < 3; ch++) {
        int rounds;
        x.ch = ch;
        /* note 4: the test's sigma never below the floor */
        x.floor = c->sigma_floor[ch] > num_floor[ch] ? c->sigma_floor[ch] : num_floor[ch];
        s->sigma_floor[ch] = x.floor;
        if (c->method == SC_PREP_OUTLIER_POLY) {
            s->floor_active[ch] = sigma[ch] < x.floor;
            x.sigma = s->floor_active[ch] ? x.floor : sigma[ch];
        } else {
            x.sigma = x.floor;
        }
        s->sigma_used[ch] = x.sigma;
        rounds = detect_channel(&x);
        if (c->method != SC_PREP_OUTLIER_POLY)
            s->floor_active[ch] = x.floored > 0;
        s->iterations = rounds > s->iterations ? rounds : s->iterations;
        s->n_unfit = x.n_unfit > s->n_unfit ? x.n_unfit : s->n_unfit;
        if (apply)
            apply_channel(&x, s);
    }
    return SC_OK;
}
