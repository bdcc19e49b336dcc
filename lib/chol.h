/*
 * chol.h - the library's one scaled Cholesky factorisation (private, not
 * installed): factor, solve, inverse and the reciprocal condition number
 * of a small symmetric positive definite matrix.  Used by normal.c (the
 * single-arc normal equations) and multiarc.c (arc blocks, the reduced
 * bias system).
 *
 * The matrix is scaled first, C = S A S with S = diag(A)^-1/2 (metres,
 * m/s and radians differ by twelve orders of magnitude); the factor, the
 * solve, the inverse and the condition estimate are those of C, the solve
 * and the inverse are scaled back.  Fixed size, no heap, no GSL: nothing
 * here can reach GSL's error handler.
 *
 * The arithmetic is done in the order of GSL 2.7's unblocked routines with
 * its reference CBLAS (gaxpy Cholesky, Golub & Van Loan 2013, Matrix
 * Computations, 4th ed., Algorithm 4.2.1; forward and back substitution;
 * the inverse by LAPACK's DTRTI2 and DLAUU2 steps; Higham 1988, ACM TOMS
 * 14(4) 381-396, for the 1-norm of the inverse), so the results are those
 * the library computed when it called GSL for them, to the last bit.
 */
#ifndef SELFCAL_LIB_CHOL_H
#define SELFCAL_LIB_CHOL_H

#define SC_CHOL_MAX 52   /* largest order (a campaign's global system: 4 radars x 13 terms) */

typedef struct {
    int n;
    double s[SC_CHOL_MAX];                /* scaling 1/sqrt(a_ii) */
    double l[SC_CHOL_MAX][SC_CHOL_MAX];   /* lower: the factor of C;
                                             upper: C itself */
    double rcond;                         /* 1-norm reciprocal condition
                                             number estimate of C */
} sc_chol;

/*
 * sc_chol_factor - factor A + lambda diag(A).
 * Given: a, element (i, j) at a[i * lda + j], only the lower triangle
 * (i >= j) read; n (1..SC_CHOL_MAX); lambda >= 0 (Levenberg-Marquardt
 * damping of the diagonal).
 * Returned: *c, with c->rcond.
 * Status: SC_OK; SC_EINVAL (n out of range, a NaN or an infinity);
 * SC_ESINGULAR (a diagonal element <= 0, or not positive definite).
 */
int sc_chol_factor(sc_chol *c, const double *a, int lda, int n, double lambda);

/* sc_chol_solve - x := A^-1 x (x[n]) with the factor of sc_chol_factor */
void sc_chol_solve(const sc_chol *c, double x[]);

/*
 * sc_chol_inverse - inv := A^-1, both triangles (symmetric), element
 * (i, j) at inv[i * ldi + j].
 */
void sc_chol_inverse(const sc_chol *c, double *inv, int ldi);

#endif
