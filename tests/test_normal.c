/*
 * test_normal.c - normal equations against an independent method: the
 * weighted least-squares problem solved by Householder QR of the design
 * matrix (GSL), which never forms H'WH.  Columns are scaled like the real
 * problem (metres, m/s, radians: 1e6 .. 1e-6) so the diagonal scaling is
 * exercised.
 */
#include <math.h>
#include <string.h>

#include <gsl/gsl_linalg.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "selfcal/normal.h"
#include "selfcal/status.h"

#define NR 60
#define NP 9

static double g_h[NR][NP], g_r[NR], g_w[NR];

static void
make_problem(unsigned long seed)
{
    static const double colscale[NP] = {1e6, 1e6, 1e6, 1e3, 1e3, 1e3, 1.0, 1e-3, 1e-3};
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    int i, j;
    gsl_rng_set(rng, seed);
    for (i = 0; i < NR; i++) {
        for (j = 0; j < NP; j++)
            g_h[i][j] = gsl_ran_gaussian(rng, 1.0) / colscale[j];
        g_r[i] = gsl_ran_gaussian(rng, 1.0);
        g_w[i] = 0.5 + gsl_rng_uniform(rng);
    }
    gsl_rng_free(rng);
}

/* reference: QR of sqrt(W) H, solution and (R'R)^-1 */
static void
qr_reference(double x[NP], double cov[NP][NP])
{
    gsl_matrix *a = gsl_matrix_alloc(NR, NP);
    gsl_vector *tau = gsl_vector_alloc(NP), *b = gsl_vector_alloc(NR);
    gsl_vector *sol = gsl_vector_alloc(NP), *res = gsl_vector_alloc(NR);
    gsl_matrix *rinv = gsl_matrix_calloc(NP, NP);
    int i, j, k;
    for (i = 0; i < NR; i++) {
        for (j = 0; j < NP; j++)
            gsl_matrix_set(a, i, j, sqrt(g_w[i]) * g_h[i][j]);
        gsl_vector_set(b, i, sqrt(g_w[i]) * g_r[i]);
    }
    gsl_linalg_QR_decomp(a, tau);
    gsl_linalg_QR_lssolve(a, tau, b, sol, res);
    for (j = 0; j < NP; j++)
        x[j] = gsl_vector_get(sol, j);
    /* R^-1 by back substitution, cov = R^-1 R^-T */
    for (k = 0; k < NP; k++)
        for (i = NP - 1; i >= 0; i--) {
            double v = (i == k) ? 1.0 : 0.0;
            for (j = i + 1; j < NP; j++)
                v -= gsl_matrix_get(a, i, j) * gsl_matrix_get(rinv, j, k);
            gsl_matrix_set(rinv, i, k, v / gsl_matrix_get(a, i, i));
        }
    for (i = 0; i < NP; i++)
        for (j = 0; j < NP; j++) {
            double v = 0;
            for (k = 0; k < NP; k++)
                v += gsl_matrix_get(rinv, i, k) * gsl_matrix_get(rinv, j, k);
            cov[i][j] = v;
        }
    gsl_matrix_free(a); gsl_matrix_free(rinv);
    gsl_vector_free(tau); gsl_vector_free(b); gsl_vector_free(sol); gsl_vector_free(res);
}

static void
accumulate(sc_normal *ne)
{
    int i;
    assert_int_equal(sc_normal_reset(ne, NP), SC_OK);
    for (i = 0; i < NR; i++)
        sc_normal_add_row(ne, g_h[i], g_r[i], g_w[i]);
}

static void
test_solve_matches_qr(void **state)
{
    sc_normal ne;
    double dx[SC_NP_MAX], cov[SC_NP_MAX][SC_NP_MAX], rc, xr[NP], cr[NP][NP];
    int i, j;
    (void)state;
    make_problem(7);
    accumulate(&ne);
    assert_int_equal(sc_normal_solve(&ne, 0.0, 1e-12, dx, cov, &rc), SC_OK);
    qr_reference(xr, cr);
    /* a well-conditioned (after scaling) 60x9 problem: both methods are
     * backward stable; 1e-10 relative is far above rounding (cond ~ 10) */
    for (i = 0; i < NP; i++) {
        tu_close_rel(dx[i], xr[i], 1e-10, 1e-300, "dx");
        for (j = 0; j < NP; j++)
            tu_close_rel(cov[i][j], cr[i][j], 1e-9, sqrt(cr[i][i] * cr[j][j]) * 1e-6, "cov");
    }
    /* scaled condition of a random Gaussian 60x9 design: rcond ~ 0.1 .. 1 */
    assert_true(rc > 0.05 && rc <= 1.0);
}

static void
test_rcond_and_singular(void **state)
{
    sc_normal ne;
    double dx[SC_NP_MAX], rc;
    double h[2];
    int i;
    (void)state;
    /* diagonal system: scaled matrix is the identity, rcond exactly 1 */
    sc_normal_reset(&ne, 2);
    h[0] = 1e6; h[1] = 0; sc_normal_add_row(&ne, h, 1.0, 1.0);
    h[0] = 0; h[1] = 1e-6; sc_normal_add_row(&ne, h, 1.0, 1.0);
    assert_int_equal(sc_normal_solve(&ne, 0.0, 0.0, dx, NULL, &rc), SC_OK);
    TU_CLOSE(rc, 1.0, 1e-15);
    TU_CLOSE(dx[0], 1e-6, 1e-21);
    TU_CLOSE(dx[1], 1e6, 1e-9);
    /* two nearly collinear columns (angle 1e-7): scaled matrix
     * [[1, c], [c, 1]] with 1 - c ~ 5e-15, rcond = (1-c)/(1+c) ~ 2.5e-15 */
    sc_normal_reset(&ne, 2);
    for (i = 0; i < 10; i++) {
        h[0] = 1.0 + 0.1 * i;
        h[1] = 1e3 * (1.0 + 0.1 * i) * (1.0 + 1e-7 * (i % 2));
        sc_normal_add_row(&ne, h, 1.0, 1.0);
    }
    dx[0] = 42.0;
    assert_int_equal(sc_normal_solve(&ne, 0.0, 1e-10, dx, NULL, &rc), SC_ESINGULAR);
    assert_true(rc < 1e-10);
    TU_CLOSE(dx[0], 42.0, 0.0); /* outputs untouched on error */
    /* a parameter no row touches */
    sc_normal_reset(&ne, 2);
    h[0] = 1; h[1] = 0; sc_normal_add_row(&ne, h, 1.0, 1.0);
    assert_int_equal(sc_normal_solve(&ne, 0.0, 0.0, dx, NULL, &rc), SC_ESINGULAR);
    /* NaN */
    h[1] = NAN; sc_normal_add_row(&ne, h, 1.0, 1.0);
    assert_int_equal(sc_normal_solve(&ne, 0.0, 0.0, dx, NULL, &rc), SC_EINVAL);
    assert_int_equal(sc_normal_reset(&ne, 11), SC_EINVAL);
}

static void
test_reduce_is_schur(void **state)
{
    sc_normal ne, red;
    double dx[SC_NP_MAX], cov[SC_NP_MAX][SC_NP_MAX];
    double dxb[SC_NP_MAX], covb[SC_NP_MAX][SC_NP_MAX];
    int i, j;
    (void)state;
    make_problem(11);
    accumulate(&ne);
    assert_int_equal(sc_normal_solve(&ne, 0.0, 0.0, dx, cov, NULL), SC_OK);
    assert_int_equal(sc_normal_reduce(&ne, 6, &red), SC_OK);
    assert_int_equal(red.np, 3);
    assert_int_equal(sc_normal_solve(&red, 0.0, 0.0, dxb, covb, NULL), SC_OK);
    /* block-inverse identities: the reduced system's solution and inverse
     * are the trailing block of the full ones (seed 2.4) */
    for (i = 0; i < 3; i++) {
        tu_close_rel(dxb[i], dx[6 + i], 1e-10, 1e-300, "reduced dx");
        for (j = 0; j < 3; j++)
            tu_close_rel(covb[i][j], cov[6 + i][6 + j], 1e-9,
                         sqrt(cov[6 + i][6 + i] * cov[6 + j][6 + j]) * 1e-6, "P_C");
    }
    /* chi2 after elimination: min over x of the quadratic = chi2 - b1'N11^-1 b1;
     * the fully minimised value chi2 - b'dx must agree after solving red */
    {
        double full_min = ne.chi2, red_min = red.chi2;
        for (i = 0; i < NP; i++)
            full_min -= ne.b[i] * dx[i];
        for (i = 0; i < 3; i++)
            red_min -= red.b[i] * dxb[i];
        tu_close_rel(red_min, full_min, 1e-9, 1.0, "chi2 min");
        assert_true(full_min > 0);
    }
}

static void
test_prior_and_merge(void **state)
{
    sc_normal a, b;
    double dx[SC_NP_MAX], cov[SC_NP_MAX][SC_NP_MAX];
    double h[1] = {1.0};
    (void)state;
    /* one observation r = 2 (sigma 1) and a prior dv = 0 (sigma 1):
     * the weighted mean is 1 with variance 1/2 */
    sc_normal_reset(&a, 1);
    sc_normal_add_row(&a, h, 2.0, 1.0);
    assert_int_equal(sc_normal_add_prior(&a, 0, 0.0, 1.0), SC_OK);
    sc_normal_solve(&a, 0.0, 0.0, dx, cov, NULL);
    TU_CLOSE(dx[0], 1.0, 1e-15);
    TU_CLOSE(cov[0][0], 0.5, 1e-15);
    assert_int_equal(sc_normal_add_prior(&a, 0, 0.0, 0.0), SC_EINVAL);
    assert_int_equal(sc_normal_add_prior(&a, 1, 0.0, 1.0), SC_EINVAL);
    /* merging two halves equals accumulating all */
    sc_normal_reset(&b, 1);
    sc_normal_add_row(&b, h, 4.0, 2.0);
    assert_int_equal(sc_normal_merge(&a, &b), SC_OK);
    sc_normal_solve(&a, 0.0, 0.0, dx, cov, NULL);
    TU_CLOSE(dx[0], (2.0 + 0.0 + 8.0) / 4.0, 1e-15);
    /* LM damping shrinks the step: (1 + lambda) N dx = b */
    sc_normal_solve(&a, 1.0, 0.0, dx, NULL, NULL);
    TU_CLOSE(dx[0], 10.0 / 8.0, 1e-15);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_solve_matches_qr),
        cmocka_unit_test(test_rcond_and_singular),
        cmocka_unit_test(test_reduce_is_schur),
        cmocka_unit_test(test_prior_and_merge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
