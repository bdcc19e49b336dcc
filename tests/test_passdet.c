/*
 * test_passdet.c - the daemon's pass detector on synthetic sample streams
 * whose passes are known by construction: an elevation profile
 * el(t) = 70 deg * sin(pi t / 750 s) at 10 Hz, with loss of track, target
 * changes, gaps, short and low passes, a clock going backwards.
 */
#include <math.h>

#include "testutil.h"
#include "selfcal/constants.h"
#include "selfcal/passdet.h"
#include "selfcal/status.h"

#define RATE 10.0

static sc_epoch
at(double t)
{
    sc_epoch e = {800000000, 0.0};
    return sc_time_add(e, t);
}

static double
profile(double t, double peak_deg, double dur)
{
    return peak_deg * SC_DEG_RAD * sin(SC_PI * t / dur);
}

typedef struct {
    int n_end, n_start;
    sc_pass_info last[4];
} tally;

static void
feed(sc_passdet *pd, tally *ty, double t, double el, int trk, int tgt)
{
    sc_pass_info e;
    int r = sc_passdet_feed(pd, at(t), el, trk, tgt, &e);
    assert_true(r >= 0);
    if (r & SC_PASSDET_ENDED) {
        assert_true(ty->n_end < 4);
        ty->last[ty->n_end++] = e;
    }
    if (r & SC_PASSDET_STARTED)
        ty->n_start++;
}

static void
init(sc_passdet *pd, tally *ty)
{
    sc_passdet_config c;
    sc_passdet_defaults(&c);
    assert_int_equal(sc_passdet_init(pd, &c), SC_OK);
    ty->n_end = ty->n_start = 0;
}

static void
test_one_pass(void **state)
{
    sc_passdet pd;
    tally ty;
    int k;
    long expect = 0;
    double first = -1, last = -1;
    (void)state;
    init(&pd, &ty);
    for (k = 0; k <= 7500; k++) {
        double t = k / RATE, el = profile(t, 70.0, 750.0);
        /* from the first sample at the mask to the last above the mask
         * less the hysteresis (0.25 deg) */
        if (first < 0 ? el >= 5.0 * SC_DEG_RAD : el >= 4.75 * SC_DEG_RAD) {
            expect++;
            if (first < 0)
                first = t;
            last = t;
        }
        feed(&pd, &ty, t, el, 1, 7);
    }
    assert_int_equal(ty.n_start, 1);
    assert_int_equal(ty.n_end, 1);
    assert_int_equal(ty.last[0].n, expect);
    TU_CLOSE(sc_time_diff(ty.last[0].t_start, at(0)), first, 1e-9);
    TU_CLOSE(sc_time_diff(ty.last[0].t_end, at(0)), last, 1e-9);
    assert_int_equal(ty.last[0].end_reason, SC_PASS_END_BELOW_MASK);
    assert_int_equal(ty.last[0].quality, SC_PASS_USABLE);
    assert_int_equal(ty.last[0].target, 7);
    /* the peak sample is at t = 375 s exactly: 70 degrees */
    TU_CLOSE(ty.last[0].max_el_rad, 70.0 * SC_DEG_RAD, 1e-12);
}

/* noise at the mask: a pass whose elevation dithers +-0.05 deg about 5
 * deg for its first and last minute (a radar's 1 mrad noise) stays one
 * pass; without the hysteresis it falls into pieces */
static void
test_hysteresis(void **state)
{
    sc_passdet pd;
    sc_passdet_config c;
    tally ty;
    int k, h, k_first;
    (void)state;
    for (h = 0; h < 2; h++) {
        k_first = -1;
        sc_passdet_defaults(&c);
        if (h == 0)
            c.hysteresis_rad = 0.0;
        assert_int_equal(sc_passdet_init(&pd, &c), SC_OK);
        ty.n_end = ty.n_start = 0;
        for (k = 0; k <= 6000; k++) {
            double t = k / RATE, el;
            if (t < 60.0 || t > 540.0)
                el = (5.0 + ((k * 7919) % 11 - 5) * 0.01) * SC_DEG_RAD;
            else
                el = (5.0 + 40.0 * sin(SC_PI * (t - 60.0) / 480.0)) * SC_DEG_RAD;
            if (h == 0 && ty.n_end >= 3)
                break;   /* broken up: enough seen */
            if (k_first < 0 && el >= c.mask_rad)
                k_first = k;
            feed(&pd, &ty, t, el, 1, 3);
        }
        sc_passdet_flush(&pd, &ty.last[ty.n_end < 4 ? ty.n_end++ : 3]);
        if (h == 0) {
            assert_true(ty.n_start >= 3);
        } else {
            assert_int_equal(ty.n_start, 1);
            assert_int_equal(ty.n_end, 1);
            /* every sample from the first at the mask on */
            assert_int_equal(ty.last[0].n, 6001 - k_first);
        }
    }
    /* a negative hysteresis is refused */
    sc_passdet_defaults(&c);
    c.hysteresis_rad = -0.1;
    assert_int_equal(sc_passdet_init(&pd, &c), SC_EINVAL);
}

static void
test_loss_of_track_and_target_change(void **state)
{
    sc_passdet pd;
    tally ty;
    int k;
    (void)state;
    init(&pd, &ty);
    for (k = 0; k <= 7500; k++) {
        double t = k / RATE, el = profile(t, 70.0, 750.0);
        int trk = !(t >= 300.0 && t < 310.0);      /* 10 s without lock */
        int tgt = t < 500.0 ? 1 : 2;               /* operator switches target */
        feed(&pd, &ty, t, el, trk, tgt);
    }
    assert_int_equal(ty.n_end, 3);
    assert_int_equal(ty.last[0].end_reason, SC_PASS_END_LOSS_OF_TRACK);
    TU_CLOSE(sc_time_diff(ty.last[0].t_end, at(0)), 299.9, 1e-9);
    assert_int_equal(ty.last[1].end_reason, SC_PASS_END_TARGET_CHANGE);
    TU_CLOSE(sc_time_diff(ty.last[1].t_start, at(0)), 310.0, 1e-9);
    TU_CLOSE(sc_time_diff(ty.last[1].t_end, at(0)), 499.9, 1e-9);
    assert_int_equal(ty.last[1].target, 1);
    /* the sample that changed the target started the third pass */
    TU_CLOSE(sc_time_diff(ty.last[2].t_start, at(0)), 500.0, 1e-9);
    assert_int_equal(ty.last[2].target, 2);
    assert_int_equal(ty.last[2].end_reason, SC_PASS_END_BELOW_MASK);
    assert_int_equal(ty.last[1].n, 1900);
    assert_int_equal(ty.last[1].quality, SC_PASS_USABLE);
}

static void
test_gap_short_low(void **state)
{
    sc_passdet pd;
    tally ty;
    int k;
    (void)state;
    init(&pd, &ty);
    /* a 20 s hole in the data (max gap 10 s) */
    for (k = 0; k <= 7500; k++) {
        double t = k / RATE;
        if (t > 400.0 && t < 420.0)
            continue;
        feed(&pd, &ty, t, profile(t, 70.0, 750.0), 1, 1);
    }
    assert_int_equal(ty.n_end, 2);
    assert_int_equal(ty.last[0].end_reason, SC_PASS_END_GAP);
    TU_CLOSE(sc_time_diff(ty.last[0].t_end, at(0)), 400.0, 1e-9);
    /* short: 60 s above the mask; low: a 15-degree pass */
    init(&pd, &ty);
    for (k = 0; k <= 800; k++)
        feed(&pd, &ty, k / RATE, profile(k / RATE, 30.0, 80.0), 1, 1);
    for (k = 0; k <= 7500; k++)
        feed(&pd, &ty, 1000.0 + k / RATE, profile(k / RATE, 15.0, 750.0), 1, 1);
    assert_int_equal(ty.n_end, 2);
    assert_int_equal(ty.last[0].quality, SC_PASS_TOO_SHORT);
    assert_int_equal(ty.last[1].quality, SC_PASS_TOO_LOW);
    assert_string_equal(sc_pass_quality_text(ty.last[1].quality), "too low");
}

static void
test_bad_input_and_flush(void **state)
{
    sc_passdet pd;
    sc_passdet_config c;
    sc_pass_info e;
    tally ty;
    (void)state;
    init(&pd, &ty);
    feed(&pd, &ty, 10.0, 0.5, 1, 1);
    feed(&pd, &ty, 10.1, 0.5, 1, 1);
    /* time backwards: refused, the pass goes on */
    assert_int_equal(sc_passdet_feed(&pd, at(5.0), 0.5, 1, 1, &e), SC_EINVAL);
    assert_int_equal(sc_passdet_feed(&pd, at(10.2), NAN, 1, 1, &e), SC_EINVAL);
    assert_int_equal(sc_passdet_feed(&pd, at(10.2), 0.5, 1, 1, &e), SC_PASSDET_IN_PASS);
    assert_int_equal(sc_passdet_flush(&pd, &e), SC_PASSDET_ENDED);
    assert_int_equal(e.n, 3);
    assert_int_equal(e.end_reason, SC_PASS_END_FLUSH);
    assert_int_equal(sc_passdet_flush(&pd, &e), 0);
    sc_passdet_defaults(&c);
    c.max_gap_s = 0.0;
    assert_int_equal(sc_passdet_init(&pd, &c), SC_EINVAL);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_pass),
        cmocka_unit_test(test_hysteresis),
        cmocka_unit_test(test_loss_of_track_and_target_change),
        cmocka_unit_test(test_gap_short_low),
        cmocka_unit_test(test_bad_input_and_flush),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
