/*
 * selfcal/normal.h - fixed-size weighted least-squares normal equations.
 *
 * N = sum H' W H + prior information, b = sum H' W r, accumulated one
 * observation at a time (no Jacobian stored), at most SC_NP_MAX parameters
 * (9: state + 3 biases; 10 with a time-tag bias).  Solved after diagonal
 * scaling (D N D with D = diag(N)^-1/2: metres, m/s and radians differ by
 * twelve orders of magnitude) by Cholesky, with a 1-norm estimate (Higham
 * 1988) of the reciprocal condition number of the scaled matrix; the
 * library's own routine (no GSL call, nothing can reach GSL's error
 * handler), computed in the order of GSL's, whose results it reproduces.  The Schur
 * complement of a leading block gives the reduced information of the
 * trailing block (seed 2.4).  No heap.
 */
#ifndef SELFCAL_NORMAL_H
#define SELFCAL_NORMAL_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

#define SC_NP_MAX 10

typedef struct {
    int np;                            /* number of parameters */
    double n[SC_NP_MAX][SC_NP_MAX];    /* lower triangle accumulated */
    double b[SC_NP_MAX];
    double chi2;                       /* sum of r' W r */
    long n_rows;                       /* scalar rows accumulated */
} sc_normal;

/* sc_normal_reset - zero N, b, chi2 for np parameters (1..SC_NP_MAX).
 * Status: SC_OK, SC_EINVAL. */
int sc_normal_reset(sc_normal *ne, int np);

/*
 * sc_normal_add_row - add one scalar observation row.
 * Given: h[np] (partials of the model w.r.t. the parameters), r (residual
 * observed - computed), w (weight 1/sigma^2, > 0).
 * Notes: only the lower triangle is touched (np(np+1)/2 multiply-adds).
 */
void sc_normal_add_row(sc_normal *ne, const double h[], double r, double w);

/*
 * sc_normal_add_prior - a prior on parameter k: value - current estimate
 * = dv, with standard deviation sigma (> 0).  Status: SC_OK, SC_EINVAL.
 */
int sc_normal_add_prior(sc_normal *ne, int k, double dv, double sigma);

/* sc_normal_merge - ne += other (same np).  Status: SC_OK, SC_EINVAL. */
int sc_normal_merge(sc_normal *ne, const sc_normal *other);

/*
 * sc_normal_solve - solve (N + lambda diag(N)) dx = b.
 * Given: ne, lambda >= 0 (Levenberg-Marquardt damping, 0 = Gauss-Newton),
 * rcond_min (refuse below this reciprocal condition number of the scaled
 * matrix; 0 = never).
 * Returned: dx[np]; cov[np][np] = (N + lambda diag N)^-1 if cov not NULL;
 * *rcond (may be NULL).
 * Status: SC_OK; SC_ESINGULAR (not positive definite, a zero diagonal
 * = a parameter no observation touches, or rcond < rcond_min: outputs
 * untouched except *rcond); SC_EINVAL (NaN in N or b).
 */
int sc_normal_solve(const sc_normal *ne, double lambda, double rcond_min,
                    double dx[], double cov[][SC_NP_MAX], double *rcond);

/*
 * sc_normal_reduce - eliminate the first nx parameters:
 *   L = N22 - N21 N11^-1 N12,  e = b2 - N21 N11^-1 b1
 * (the information of the trailing np - nx parameters with the leading
 * ones solved for), plus the chi2 correction.  Writes a normal system of
 * np - nx parameters into *out.
 * Status: SC_OK, SC_ESINGULAR (N11 not positive definite), SC_EINVAL.
 */
int sc_normal_reduce(const sc_normal *ne, int nx, sc_normal *out);

/* sc_normal_full - copy N (both triangles) into m */
void sc_normal_full(const sc_normal *ne, double m[][SC_NP_MAX]);

SC_END_DECLS

#endif
