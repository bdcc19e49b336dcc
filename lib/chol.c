/*
 * chol.c - scaled Cholesky: factor, solve, inverse, condition estimate.
 * See chol.h.  Every loop keeps the summation order of the routine it
 * replaces (GSL 2.7 with its reference CBLAS), so the results are
 * unchanged to the bit.
 */
#include <math.h>

#include "chol.h"
#include "selfcal/status.h"

/*
 * Gaxpy Cholesky in place on the lower triangle of c->l (Golub & Van Loan
 * Algorithm 4.2.1): column j less the combination of the previous columns,
 * then scaled by the reciprocal of its pivot's root.
 */
static int
factor_lower(sc_chol *c)
{
    int n = c->n, i, j, k;
    for (j = 0; j < n; j++) {
        double ajj, r;
        for (i = j; i < n && j > 0; i++) {
            double t = 0.0;
            for (k = 0; k < j; k++)
                t += c->l[j][k] * c->l[i][k];
            c->l[i][j] += -1.0 * t;
        }
        ajj = c->l[j][j];
        if (!(ajj > 0.0))
            return SC_ESINGULAR;
        r = 1.0 / sqrt(ajj);
        for (i = j; i < n; i++)
            c->l[i][j] *= r;
    }
    return SC_OK;
}

/* x := L^-1 x, then x := L^-T x: C^-1 x for the scaled matrix */
static void
solve_scaled(const sc_chol *c, double x[])
{
    int n = c->n, i, j;
    if (n < 1)
        return;
    x[0] = x[0] / c->l[0][0];
    for (i = 1; i < n; i++) {
        double t = x[i];
        for (j = 0; j < i; j++)
            t -= c->l[i][j] * x[j];
        x[i] = t / c->l[i][i];
    }
    x[n - 1] = x[n - 1] / c->l[n - 1][n - 1];
    for (i = n - 1; i-- > 0;) {
        double t = x[i];
        for (j = i + 1; j < n; j++)
            t -= c->l[j][i] * x[j];
        x[i] = t / c->l[i][i];
    }
}

/* ||C||_1 from the factor's diagonal (L L' rebuilt) and C's strict upper
 * triangle, column sums accumulated as they are reached */
static double
norm1(const sc_chol *c)
{
    double w[SC_CHOL_MAX], max = 0.0;
    int n = c->n, i, j;
    for (j = 0; j < n; j++) {
        double sum = 0.0, ajj = 0.0;
        for (i = 0; i <= j; i++)
            ajj += c->l[j][i] * c->l[j][i];
        for (i = 0; i < j; i++) {
            double v = fabs(c->l[i][j]);
            sum += v;
            w[i] += v;
        }
        w[j] = sum + fabs(ajj);
    }
    for (i = 0; i < n; i++)
        max = fmax(max, w[i]);
    return max;
}

static double
asum(const double x[], int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++)
        s += fabs(x[i]);
    return s;
}

static double
sign_of(double x)
{
    return x >= 0.0 ? 1.0 : -1.0;
}

/*
 * ||C^-1||_1 estimated after Higham (1988), "FORTRAN codes for estimating
 * the one-norm of a real or complex matrix, with applications to condition
 * estimation", ACM TOMS 14(4) 381-396 (Hager's method; C symmetric, so
 * C^-T = C^-1): at most five sign-vector iterations, then the alternating
 * test vector.
 */
static double
inv_norm1(const sc_chol *c)
{
    double x[SC_CHOL_MAX], v[SC_CHOL_MAX], xi[SC_CHOL_MAX], gamma, gamma_old, t;
    int n = c->n, i, k;
    for (i = 0; i < n; i++)
        v[i] = x[i] = 1.0 / (double)n;
    solve_scaled(c, v);
    gamma = asum(v, n);
    for (i = 0; i < n; i++)
        x[i] = xi[i] = sign_of(v[i]);
    solve_scaled(c, x);
    for (k = 0; k < 5; k++) {
        int j = 0, same = 1;
        double m = 0.0;
        for (i = 0; i < n; i++)
            if (fabs(x[i]) > m) {
                m = fabs(x[i]);
                j = i;
            }
        for (i = 0; i < n; i++)
            v[i] = i == j ? 1.0 : 0.0;
        solve_scaled(c, v);
        gamma_old = gamma;
        gamma = asum(v, n);
        for (i = 0; i < n; i++)
            same &= sign_of(v[i]) == sign_of(xi[i]);
        if (same || gamma < gamma_old)
            break;
        for (i = 0; i < n; i++)
            x[i] = xi[i] = sign_of(v[i]);
        solve_scaled(c, x);
    }
    if (n < 2)
        return gamma;   /* the alternating vector needs two elements */
    t = 1.0;
    for (i = 0; i < n; i++) {
        x[i] = t * (1.0 + (double)i / (n - 1.0));
        t = -t;
    }
    solve_scaled(c, x);
    t = 2.0 * asum(x, n) / (3.0 * n);
    return t > gamma ? t : gamma;
}

int
sc_chol_factor(sc_chol *c, const double *a, int lda, int n, double lambda)
{
    double an, ainv;
    int i, j, st;
    if (!c || !a || n < 1 || n > SC_CHOL_MAX || lda < n || !(lambda >= 0.0))
        return SC_EINVAL;
    c->n = n;
    c->rcond = 0.0;
    for (i = 0; i < n; i++) {
        double d = a[i * lda + i] * (1.0 + lambda);
        if (!isfinite(d))
            return SC_EINVAL;
        if (!(d > 0.0))
            return SC_ESINGULAR;
        c->s[i] = 1.0 / sqrt(d);
    }
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++) {
            double v = i == j ? a[i * lda + i] * (1.0 + lambda) : a[i * lda + j];
            if (!isfinite(v))
                return SC_EINVAL;
            c->l[i][j] = c->l[j][i] = c->s[i] * v * c->s[j];
        }
    if ((st = factor_lower(c)) < 0)
        return st;
    an = norm1(c);
    if (an == 0.0)
        return SC_OK;
    ainv = inv_norm1(c);
    if (ainv != 0.0)
        c->rcond = (1.0 / an) / ainv;
    return SC_OK;
}

void
sc_chol_solve(const sc_chol *c, double x[])
{
    int i;
    for (i = 0; i < c->n; i++)
        x[i] *= c->s[i];
    solve_scaled(c, x);
    for (i = 0; i < c->n; i++)
        x[i] *= c->s[i];
}

/* m := L^-1 in the lower triangle, columns from the last (DTRTI2) */
static void
invert_lower(double m[][SC_CHOL_MAX], int n)
{
    int i, j, k;
    for (j = n - 1; j >= 0; j--) {
        double ajj;
        m[j][j] = 1.0 / m[j][j];
        ajj = -m[j][j];
        /* column j below the diagonal := L22^-1 (already inverted) times
         * it, from the bottom up, then times -1 / l_jj */
        for (i = n - 1; i > j; i--) {
            double t = 0.0;
            for (k = j + 1; k < i; k++)
                t += m[k][j] * m[i][k];
            m[i][j] = t + m[i][j] * m[i][i];
        }
        for (i = j + 1; i < n; i++)
            m[i][j] *= ajj;
    }
}

/* m := M' M for the lower triangular M in m's lower triangle (DLAUU2) */
static void
lower_ltl(double m[][SC_CHOL_MAX], int n)
{
    int i, j, k;
    for (i = 0; i < n - 1; i++) {
        double mii = m[i][i], t = 0.0;
        for (k = i; k < n; k++)
            t += m[k][i] * m[k][i];
        m[i][i] = t;
        if (i == 0)
            continue;
        if (mii != 1.0)
            for (j = 0; j < i; j++)
                m[i][j] *= mii;
        for (k = i + 1; k < n; k++) {
            double f = 1.0 * m[k][i];
            if (f == 0.0)
                continue;
            for (j = 0; j < i; j++)
                m[i][j] += f * m[k][j];
        }
    }
    {
        double mnn = m[n - 1][n - 1];
        for (j = 0; j < n; j++)
            m[n - 1][j] *= mnn;
    }
}

void
sc_chol_inverse(const sc_chol *c, double *inv, int ldi)
{
    double m[SC_CHOL_MAX][SC_CHOL_MAX];
    int n = c->n, i, j;
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++)
            m[i][j] = c->l[i][j];
    invert_lower(m, n);
    lower_ltl(m, n);
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++)
        {
            inv[i * ldi + j] = c->s[i] * m[i][j] * c->s[j];
            inv[j * ldi + i] = c->s[j] * m[i][j] * c->s[i];
        }
}
