/*
 * normal.c - fixed-size normal equations: accumulation, scaled Cholesky
 * solve with a condition estimate, Schur-complement reduction.
 * See selfcal/normal.h.
 */
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>

#include "selfcal/normal.h"
#include "selfcal/status.h"

int
sc_normal_reset(sc_normal *ne, int np)
{
    if (!ne || np < 1 || np > SC_NP_MAX)
        return SC_EINVAL;
    memset(ne, 0, sizeof(*ne));
    ne->np = np;
    return SC_OK;
}

void
sc_normal_add_row(sc_normal *ne, const double h[], double r, double w)
{
    int i, j;
    for (i = 0; i < ne->np; i++) {
        double whi = w * h[i];
        for (j = 0; j <= i; j++)
            ne->n[i][j] += whi * h[j];
        ne->b[i] += whi * r;
    }
    ne->chi2 += w * r * r;
    ne->n_rows++;
}

int
sc_normal_add_prior(sc_normal *ne, int k, double dv, double sigma)
{
    double w;
    if (!ne || k < 0 || k >= ne->np || !(sigma > 0.0) || !isfinite(dv))
        return SC_EINVAL;
    w = 1.0 / (sigma * sigma);
    ne->n[k][k] += w;
    ne->b[k] += w * dv;
    ne->chi2 += w * dv * dv;
    return SC_OK;
}

int
sc_normal_merge(sc_normal *ne, const sc_normal *other)
{
    int i, j;
    if (!ne || !other || ne->np != other->np)
        return SC_EINVAL;
    for (i = 0; i < ne->np; i++) {
        for (j = 0; j <= i; j++)
            ne->n[i][j] += other->n[i][j];
        ne->b[i] += other->b[i];
    }
    ne->chi2 += other->chi2;
    ne->n_rows += other->n_rows;
    return SC_OK;
}

void
sc_normal_full(const sc_normal *ne, double m[][SC_NP_MAX])
{
    int i, j;
    for (i = 0; i < ne->np; i++)
        for (j = 0; j <= i; j++)
            m[i][j] = m[j][i] = ne->n[i][j];
}

/*
 * Scaled Cholesky of the leading k x k block of a (row stride SC_NP_MAX):
 * s[i] = 1/sqrt(a_ii), c = S A S factored in place into l (GSL's
 * decomp1 keeps L in the lower triangle, A in the upper).  Returns the
 * reciprocal condition number in *rcond.
 */
static int
scaled_cholesky(double a[][SC_NP_MAX], int k, double s[], double l[],
                double *rcond)
{
    double work[3 * SC_NP_MAX];
    gsl_matrix_view lv = gsl_matrix_view_array(l, (size_t)k, (size_t)k);
    gsl_vector_view wv = gsl_vector_view_array(work, (size_t)(3 * k));
    int i, j;

    sc_gsl_quiet();
    for (i = 0; i < k; i++) {
        if (!(a[i][i] > 0.0) || !isfinite(a[i][i]))
            return a[i][i] != a[i][i] ? SC_EINVAL : SC_ESINGULAR;
        s[i] = 1.0 / sqrt(a[i][i]);
    }
    for (i = 0; i < k; i++)
        for (j = 0; j < k; j++) {
            double v = a[i > j ? i : j][i > j ? j : i];
            if (!isfinite(v))
                return SC_EINVAL;
            l[i * k + j] = s[i] * v * s[j];
        }
    if (gsl_linalg_cholesky_decomp1(&lv.matrix) != GSL_SUCCESS)
        return SC_ESINGULAR;
    if (gsl_linalg_cholesky_rcond(&lv.matrix, rcond, &wv.vector) != GSL_SUCCESS)
        return SC_ESINGULAR;
    return SC_OK;
}

int
sc_normal_solve(const sc_normal *ne, double lambda, double rcond_min,
                double dx[], double cov[][SC_NP_MAX], double *rcond)
{
    double a[SC_NP_MAX][SC_NP_MAX], s[SC_NP_MAX], l[SC_NP_MAX * SC_NP_MAX];
    double y[SC_NP_MAX], rc = 0.0;
    int np, i, j, st;

    if (!ne || !dx || !(lambda >= 0.0))
        return SC_EINVAL;
    np = ne->np;
    for (i = 0; i < np; i++) {
        for (j = 0; j <= i; j++)
            a[i][j] = ne->n[i][j];
        a[i][i] *= 1.0 + lambda;
        if (!isfinite(ne->b[i]))
            return SC_EINVAL;
    }
    st = scaled_cholesky(a, np, s, l, &rc);
    if (rcond)
        *rcond = st == SC_OK ? rc : 0.0;
    if (st != SC_OK)
        return st;
    if (rc < rcond_min)
        return SC_ESINGULAR;
    {
        gsl_matrix_view lv = gsl_matrix_view_array(l, (size_t)np, (size_t)np);
        gsl_vector_view yv = gsl_vector_view_array(y, (size_t)np);
        for (i = 0; i < np; i++)
            y[i] = s[i] * ne->b[i];
        if (gsl_linalg_cholesky_svx(&lv.matrix, &yv.vector) != GSL_SUCCESS)
            return SC_ESINGULAR;
        if (cov && gsl_linalg_cholesky_invert(&lv.matrix) != GSL_SUCCESS)
            return SC_ESINGULAR;
    }
    for (i = 0; i < np; i++)
        dx[i] = s[i] * y[i];
    if (cov)
        for (i = 0; i < np; i++)
            for (j = 0; j < np; j++)
                cov[i][j] = s[i] * l[i * np + j] * s[j];
    return SC_OK;
}

int
sc_normal_reduce(const sc_normal *ne, int nx, sc_normal *out)
{
    double a[SC_NP_MAX][SC_NP_MAX], s[SC_NP_MAX], l[SC_NP_MAX * SC_NP_MAX];
    double full[SC_NP_MAX][SC_NP_MAX], rc, z[SC_NP_MAX];
    int np, nb, i, j, k, st;

    if (!ne || !out || nx < 1 || nx >= ne->np)
        return SC_EINVAL;
    np = ne->np;
    nb = np - nx;
    sc_normal_full(ne, full);
    for (i = 0; i < nx; i++)
        for (j = 0; j <= i; j++)
            a[i][j] = full[i][j];
    st = scaled_cholesky(a, nx, s, l, &rc);
    if (st != SC_OK)
        return st;
    {
        /* columns of N11^-1 [N12 | b1], one solve each (nx <= 9) */
        gsl_matrix_view lv = gsl_matrix_view_array(l, (size_t)nx, (size_t)nx);
        double sol[SC_NP_MAX + 1][SC_NP_MAX];
        for (k = 0; k <= nb; k++) {
            gsl_vector_view zv = gsl_vector_view_array(z, (size_t)nx);
            for (i = 0; i < nx; i++)
                z[i] = s[i] * (k < nb ? full[i][nx + k] : ne->b[i]);
            if (gsl_linalg_cholesky_svx(&lv.matrix, &zv.vector) != GSL_SUCCESS)
                return SC_ESINGULAR;
            for (i = 0; i < nx; i++)
                sol[k][i] = s[i] * z[i];
        }
        sc_normal_reset(out, nb);
        for (i = 0; i < nb; i++) {
            for (j = 0; j <= i; j++) {
                double v = full[nx + i][nx + j];
                for (k = 0; k < nx; k++)
                    v -= full[nx + i][k] * sol[j][k];
                out->n[i][j] = v;
            }
            out->b[i] = ne->b[nx + i];
            for (k = 0; k < nx; k++)
                out->b[i] -= full[nx + i][k] * sol[nb][k];
        }
        out->chi2 = ne->chi2;
        for (k = 0; k < nx; k++)
            out->chi2 -= ne->b[k] * sol[nb][k];
        out->n_rows = ne->n_rows;
    }
    return SC_OK;
}
