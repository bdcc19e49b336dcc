/*
 * normal.c - fixed-size normal equations: accumulation, scaled Cholesky
 * solve with a condition estimate (chol.c), Schur-complement reduction.
 * See selfcal/normal.h.
 */
#include <math.h>
#include <string.h>

#include "chol.h"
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

int
sc_normal_solve(const sc_normal *ne, double lambda, double rcond_min,
                double dx[], double cov[][SC_NP_MAX], double *rcond)
{
    sc_chol ch;
    double y[SC_NP_MAX];
    int np, i, st;

    if (!ne || !dx || !(lambda >= 0.0))
        return SC_EINVAL;
    np = ne->np;
    for (i = 0; i < np; i++)
        if (!isfinite(ne->b[i]))
            return SC_EINVAL;
    st = sc_chol_factor(&ch, &ne->n[0][0], SC_NP_MAX, np, lambda);
    if (rcond)
        *rcond = st == SC_OK ? ch.rcond : 0.0;
    if (st != SC_OK)
        return st;
    if (ch.rcond < rcond_min)
        return SC_ESINGULAR;
    for (i = 0; i < np; i++)
        y[i] = ne->b[i];
    sc_chol_solve(&ch, y);
    for (i = 0; i < np; i++)
        dx[i] = y[i];
    if (cov)
        sc_chol_inverse(&ch, &cov[0][0], SC_NP_MAX);
    return SC_OK;
}

int
sc_normal_reduce(const sc_normal *ne, int nx, sc_normal *out)
{
    double full[SC_NP_MAX][SC_NP_MAX], sol[SC_NP_MAX + 1][SC_NP_MAX];
    sc_chol ch;
    int nb, i, j, k, st;

    if (!ne || !out || nx < 1 || nx >= ne->np)
        return SC_EINVAL;
    nb = ne->np - nx;
    sc_normal_full(ne, full);
    st = sc_chol_factor(&ch, &ne->n[0][0], SC_NP_MAX, nx, 0.0);
    if (st != SC_OK)
        return st;
    /* columns of N11^-1 [N12 | b1], one solve each (nx <= 9) */
    for (k = 0; k <= nb; k++) {
        for (i = 0; i < nx; i++)
            sol[k][i] = k < nb ? full[i][nx + k] : ne->b[i];
        sc_chol_solve(&ch, sol[k]);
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
    return SC_OK;
}
