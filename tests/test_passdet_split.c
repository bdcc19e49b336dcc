/*
 * test_passdet_split.c - sc_arc_split and sc_arc_gap_default (issue 12) on
 * observation arrays whose arcs are known by construction: 10 Hz passes
 * with an elevation profile, separated by gaps of chosen lengths; no gap;
 * one point; a gap of exactly the threshold (not split) and just above it
 * (split); unsorted and non-finite tags refused; too small an arcs[]
 * (SC_EFULL with the count needed); the default threshold at 10 Hz and at
 * 30 s sampling.
 */
#include <math.h>

#include "testutil.h"
#include "selfcal/constants.h"
#include "selfcal/passdet.h"
#include "selfcal/status.h"

#define MAXN 40000

static sc_obs obs[MAXN];

static sc_epoch
at(double t)
{
    sc_epoch e = {800000000, 0.25};
    return sc_time_add(e, t);
}

/* append a pass of dur s at rate hz beginning at t0, peak elevation peak_deg */
static long
add_pass(long n, double t0, double dur, double hz, double peak_deg)
{
    long k, m = (long)(dur * hz + 0.5);
    for (k = 0; k <= m; k++) {
        double t = (double)k / hz;
        sc_obs *o = &obs[n++];
        o->t = at(t0 + t);
        o->range_m = 1e6;
        o->az_rad = 1.0;
        o->el_rad = (5.0 + (peak_deg - 5.0) * sin(SC_PI * t / dur)) * SC_DEG_RAD;
        o->flags = 0;
    }
    return n;
}

static void
test_two_passes_and_three(void **state)
{
    sc_arc_span a[4];
    long n = 0, n1;
    int na = -1;
    (void)state;
    n = add_pass(n, 0.0, 600.0, 10.0, 70.0);
    n1 = n;
    n = add_pass(n, 600.0 + 5400.0, 480.0, 10.0, 30.0);
    assert_int_equal(sc_arc_split(obs, n, 60.0, a, 4, &na), SC_OK);
    assert_int_equal(na, 2);
    assert_int_equal(a[0].first, 0);
    assert_int_equal(a[0].n, n1);
    assert_int_equal(a[1].first, n1);
    assert_int_equal(a[1].n, n - n1);
    TU_CLOSE(a[0].duration_s, 600.0, 1e-6);
    TU_CLOSE(a[1].duration_s, 480.0, 1e-6);
    TU_CLOSE(sc_time_diff(a[1].t_start, at(0.0)), 6000.0, 1e-6);
    TU_CLOSE(sc_time_diff(a[0].t_end, at(0.0)), 600.0, 1e-6);
    TU_CLOSE(a[0].gap_before_s, 0.0, 0.0);
    TU_CLOSE(a[1].gap_before_s, 5400.0, 1e-6);
    TU_CLOSE(a[0].max_el_rad, 70.0 * SC_DEG_RAD, 1e-9);
    TU_CLOSE(a[1].max_el_rad, 30.0 * SC_DEG_RAD, 1e-9);
    /* a third, short one 61 s later */
    n = add_pass(n, 6000.0 + 480.0 + 61.0, 20.0, 10.0, 10.0);
    assert_int_equal(sc_arc_split(obs, n, 60.0, a, 4, &na), SC_OK);
    assert_int_equal(na, 3);
    TU_CLOSE(a[2].gap_before_s, 61.0, 1e-6);
    assert_int_equal(a[2].n, 201);
    assert_int_equal(a[0].n + a[1].n + a[2].n, n);
    /* too small an arcs[]: the first two filled, the count needed */
    na = -1;
    assert_int_equal(sc_arc_split(obs, n, 60.0, a, 2, &na), SC_EFULL);
    assert_int_equal(na, 3);
    assert_int_equal(a[1].n, n - n1 - 201);
    /* counting only */
    assert_int_equal(sc_arc_split(obs, n, 60.0, NULL, 0, &na), SC_EFULL);
    assert_int_equal(na, 3);
}

static void
test_no_gap_and_dropouts(void **state)
{
    sc_arc_span a[2];
    long n = add_pass(0, 0.0, 900.0, 10.0, 80.0), k, m = 0;
    int na = -1;
    (void)state;
    assert_int_equal(sc_arc_split(obs, n, 60.0, a, 2, &na), SC_OK);
    assert_int_equal(na, 1);
    assert_int_equal(a[0].first, 0);
    assert_int_equal(a[0].n, n);
    /* a 30 s dropout inside the pass does not split it at 60 s */
    for (k = 0; k < n; k++) {
        double t = sc_time_diff(obs[k].t, at(0.0));
        if (t < 300.0 || t > 330.0)
            obs[m++] = obs[k];
    }
    assert_int_equal(sc_arc_split(obs, m, 60.0, a, 2, &na), SC_OK);
    assert_int_equal(na, 1);
    assert_int_equal(a[0].n, m);
    /* ... but does at 20 s */
    assert_int_equal(sc_arc_split(obs, m, 20.0, a, 2, &na), SC_OK);
    assert_int_equal(na, 2);
    TU_CLOSE(a[1].gap_before_s, 30.2, 1e-6);   /* 299.9 -> 330.1 */
}

static void
test_single_point_and_empty(void **state)
{
    sc_arc_span a[1];
    int na = -1;
    (void)state;
    add_pass(0, 0.0, 100.0, 10.0, 45.0);
    assert_int_equal(sc_arc_split(obs, 1, 60.0, a, 1, &na), SC_OK);
    assert_int_equal(na, 1);
    assert_int_equal(a[0].first, 0);
    assert_int_equal(a[0].n, 1);
    TU_CLOSE(a[0].duration_s, 0.0, 0.0);
    TU_CLOSE(a[0].max_el_rad, 5.0 * SC_DEG_RAD, 1e-12);
    assert_int_equal(sc_arc_split(obs, 0, 60.0, a, 1, &na), SC_OK);
    assert_int_equal(na, 0);
    /* no angles: the highest elevation is -inf */
    obs[0].flags = SC_OBS_NO_ANGLES;
    assert_int_equal(sc_arc_split(obs, 1, 60.0, a, 1, &na), SC_OK);
    assert_true(isinf(a[0].max_el_rad) && a[0].max_el_rad < 0);
}

static void
test_exact_threshold(void **state)
{
    sc_arc_span a[3];
    int na = -1;
    (void)state;
    /* tags 0, 1, 61 (gap exactly 60 s), 121.5 (gap 60.5 s) */
    add_pass(0, 0.0, 4.0, 1.0, 20.0);
    obs[0].t = at(0.0);
    obs[1].t = at(1.0);
    obs[2].t = at(61.0);
    obs[3].t = at(121.5);
    assert_int_equal(sc_arc_split(obs, 4, 60.0, a, 3, &na), SC_OK);
    assert_int_equal(na, 2);
    assert_int_equal(a[0].n, 3);
    assert_int_equal(a[1].first, 3);
    assert_int_equal(a[1].n, 1);
    TU_CLOSE(a[1].gap_before_s, 60.5, 1e-9);
    /* threshold 60.5: exactly it, not split */
    assert_int_equal(sc_arc_split(obs, 4, 60.5, a, 3, &na), SC_OK);
    assert_int_equal(na, 1);
    /* equal tags are in order (no gap): 0, 0, 61, 121.5 -> three arcs */
    obs[1].t = obs[0].t;
    assert_int_equal(sc_arc_split(obs, 4, 60.0, a, 3, &na), SC_OK);
    assert_int_equal(na, 3);
    assert_int_equal(a[0].n, 2);
}

static void
test_refused(void **state)
{
    sc_arc_span a[3] = {{0}};
    int na = 77;
    double g = -1.0;
    (void)state;
    add_pass(0, 0.0, 10.0, 1.0, 20.0);
    /* unsorted: the fourth tag before the third */
    obs[3].t = at(1.5);
    assert_int_equal(sc_arc_split(obs, 11, 60.0, a, 3, &na), SC_EINVAL);
    assert_int_equal(na, 77);
    assert_int_equal(a[0].n, 0);
    assert_int_equal(sc_arc_gap_default(obs, 11, &g), SC_EINVAL);
    TU_CLOSE(g, -1.0, 0.0);
    obs[3].t = at(3.0);
    obs[5].t.f = NAN;
    assert_int_equal(sc_arc_split(obs, 11, 60.0, a, 3, &na), SC_EINVAL);
    obs[5].t = at(5.0);
    assert_int_equal(sc_arc_split(obs, 11, 60.0, a, 3, &na), SC_OK);
    assert_int_equal(na, 1);
    assert_int_equal(sc_arc_split(obs, 11, 0.0, a, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(obs, 11, -1.0, a, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(obs, 11, NAN, a, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(obs, 11, INFINITY, a, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(NULL, 11, 60.0, a, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(obs, -1, 60.0, a, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(obs, 11, 60.0, NULL, 3, &na), SC_EINVAL);
    assert_int_equal(sc_arc_split(obs, 11, 60.0, a, 3, NULL), SC_EINVAL);
    assert_int_equal(sc_arc_gap_default(obs, 11, NULL), SC_EINVAL);
}

static void
test_default_gap(void **state)
{
    double g = 0.0;
    long n, k;
    (void)state;
    /* 10 Hz with two passes: 10 x 0.1 s < 60 s */
    n = add_pass(0, 0.0, 600.0, 10.0, 70.0);
    n = add_pass(n, 6000.0, 600.0, 10.0, 70.0);
    assert_int_equal(sc_arc_gap_default(obs, n, &g), SC_OK);
    TU_CLOSE(g, SC_ARC_GAP_MIN_S, 0.0);
    /* every 30 s, with a few irregular intervals and one 2 h gap: 300 s */
    n = add_pass(0, 0.0, 1200.0, 1.0 / 30.0, 60.0);
    n = add_pass(n, 1200.0 + 7200.0, 1200.0, 1.0 / 30.0, 60.0);
    obs[3].t = at(95.0);
    assert_int_equal(sc_arc_gap_default(obs, n, &g), SC_OK);
    TU_CLOSE(g, 300.0, 1e-6);
    /* one point, none */
    assert_int_equal(sc_arc_gap_default(obs, 1, &g), SC_OK);
    TU_CLOSE(g, SC_ARC_GAP_MIN_S, 0.0);
    assert_int_equal(sc_arc_gap_default(obs, 0, &g), SC_OK);
    TU_CLOSE(g, SC_ARC_GAP_MIN_S, 0.0);
    /* the median of 1, 2, 3, 100, 100 s intervals is 3 s -> 60 s; of
     * 10, 20, 30, 40 s (ceil(4/2) = 2nd) 20 s -> 200 s */
    for (k = 0; k < 6; k++)
        obs[k].flags = 0;
    obs[0].t = at(0); obs[1].t = at(1); obs[2].t = at(3); obs[3].t = at(6);
    obs[4].t = at(106); obs[5].t = at(206);
    assert_int_equal(sc_arc_gap_default(obs, 6, &g), SC_OK);
    TU_CLOSE(g, 60.0, 0.0);
    obs[0].t = at(0); obs[1].t = at(10); obs[2].t = at(30); obs[3].t = at(60);
    obs[4].t = at(100);
    assert_int_equal(sc_arc_gap_default(obs, 5, &g), SC_OK);
    TU_CLOSE(g, 200.0, 1e-6);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_passes_and_three),
        cmocka_unit_test(test_no_gap_and_dropouts),
        cmocka_unit_test(test_single_point_and_empty),
        cmocka_unit_test(test_exact_threshold),
        cmocka_unit_test(test_refused),
        cmocka_unit_test(test_default_gap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
