/*
 * test_io_merge.c - pairing of angle and range streams (io/io_merge.c).
 *
 * Independent answer: streams sampled from linear functions of time, on
 * which linear interpolation is exact, so every interpolated value must
 * equal the closed form at the record's epoch up to rounding (a few ulps
 * of the values: tolerances 1e-12 rad and 1e-8 m, far above 10 roundings
 * of 2*pi*1.1e-16 = 7e-16 rad and of 3e6 m * 1.1e-16 = 3e-10 m, far below
 * any interpolation error a wrong bracket would make: >= 1e-5 rad, 10 m).
 * Gaps, missing brackets and out-of-order samples are checked by count and
 * by flag against the schedule the test built.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "io_merge.h"
#include "selfcal/constants.h"

#define MAXR 4096

typedef struct {
    io_record r[MAXR];
    int n;
} sink;

static void
collect(void *ctx, const io_record *r)
{
    sink *s = ctx;
    if (s->n < MAXR)
        s->r[s->n] = *r;
    s->n++;
}

static sc_epoch
at(double t)
{
    sc_epoch e = {830000000, 0.0};
    return sc_time_add(e, t);
}

/* the closed forms; azimuth runs through north (359.9 -> 0.1 deg) */
static double az_of(double t) { double a = 6.27 + 1e-3 * t; return a >= 2 * SC_PI ? a - 2 * SC_PI : a; }
static double el_of(double t) { return 0.3 + 2e-3 * t; }
static double rg_of(double t) { return 2.8e6 - 6500.0 * t; }

static io_sample
angles(double t)
{
    io_sample s;
    memset(&s, 0, sizeof s);
    s.t = s.t_host = at(t);
    s.chan = IO_CH_ANGLES;
    s.az_rad = az_of(t);
    s.el_rad = el_of(t);
    s.status = 0x7A;
    return s;
}

static io_sample
range(double t)
{
    io_sample s;
    memset(&s, 0, sizeof s);
    s.t = s.t_host = at(t);
    s.chan = IO_CH_RANGE;
    s.range_m = rg_of(t);
    s.status = 0x5A;
    return s;
}

static double
t_of(const io_record *r)
{
    return sc_time_diff(r->obs.t, at(0.0));
}

static double
wrap(double a)
{
    return a > SC_PI ? a - 2 * SC_PI : (a <= -SC_PI ? a + 2 * SC_PI : a);
}

/* angles at 20 Hz interpolated onto range at 3 Hz (not a divisor: every
 * record is a true interpolation); arrival interleaved as two units would */
static void
test_interpolation_exact_on_lines(void **state)
{
    static io_merge m;
    static sink s;
    int i, j = 0;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    for (i = 0; i <= 20 * 120; i++) {
        double ta = i / 20.0;
        io_merge_push(&m, &(io_sample){0}); /* an empty sample is ignored */
        io_merge_push(&m, (const io_sample[]){angles(ta)});
        while ((j + 1) / 3.0 + 0.013 <= ta) {
            io_sample r = range((j + 1) / 3.0 + 0.013);
            io_merge_push(&m, &r);
            j++;
        }
    }
    io_merge_flush(&m);
    assert_int_equal(s.n, j);
    for (i = 0; i < s.n; i++) {
        double t = t_of(&s.r[i]);
        assert_true(s.r[i].mflags & IO_MRG_INTERP);
        assert_int_equal(s.r[i].obs.flags, 0);
        tu_close(s.r[i].obs.range_m, rg_of(t), 1e-8, "range (the reference)");
        tu_close(wrap(s.r[i].obs.az_rad - az_of(t)), 0.0, 1e-12, "interpolated azimuth");
        tu_close(s.r[i].obs.el_rad, el_of(t), 1e-12, "interpolated elevation");
        assert_true(s.r[i].obs.az_rad >= 0.0 && s.r[i].obs.az_rad < 2 * SC_PI);
    }
    assert_int_equal(m.st.interpolated, (unsigned long)j);
}

/* the same epochs: values pass through bit for bit */
static void
test_same_epochs_exact(void **state)
{
    static io_merge m;
    static sink s;
    int i;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    for (i = 0; i < 100; i++) {
        io_sample a = angles(0.1 * i), r = range(0.1 * i);
        /* range first half the time: arrival order must not matter */
        if (i % 2) { io_merge_push(&m, &r); io_merge_push(&m, &a); }
        else { io_merge_push(&m, &a); io_merge_push(&m, &r); }
    }
    io_merge_flush(&m);
    assert_int_equal(s.n, 100);
    for (i = 0; i < 100; i++) {
        io_sample a = angles(0.1 * i), r = range(0.1 * i);
        assert_true(s.r[i].mflags & IO_MRG_EXACT);
        assert_true(s.r[i].obs.az_rad == a.az_rad && s.r[i].obs.el_rad == a.el_rad &&
                    s.r[i].obs.range_m == r.range_m);
        assert_int_equal(s.r[i].status_angles, 0x7A);
        assert_int_equal(s.r[i].status_range, 0x5A);
    }
}

/* a 2 s hole in the angles: ranges inside it keep their range, lose their
 * angles, flagged as a gap; never interpolated across */
static void
test_gap_flagged(void **state)
{
    static io_merge m;
    static sink s;
    int i, gaps = 0, interp = 0;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    for (i = 0; i <= 200; i++) {
        double t = 0.1 * i;
        if (!(t > 10.05 && t < 12.05)) {
            io_sample a = angles(t);
            io_merge_push(&m, &a);
        }
        if (i % 4 == 1) {
            io_sample r = range(t + 0.05);
            io_merge_push(&m, &r);
        }
    }
    io_merge_flush(&m);
    for (i = 0; i < s.n; i++) {
        double t = t_of(&s.r[i]);
        int inside = t > 10.0 && t < 12.1;
        if (inside) {
            assert_true(s.r[i].mflags & IO_MRG_GAP);
            assert_int_equal(s.r[i].obs.flags, SC_OBS_NO_ANGLES);
            tu_close(s.r[i].obs.range_m, rg_of(t), 1e-8, "range kept in the gap");
            gaps++;
        } else if (t < 20.0) {
            assert_true(s.r[i].mflags & IO_MRG_INTERP);
            interp++;
        }
    }
    /* range epochs 10.15, 10.55, 10.95, 11.35, 11.75 lie in the hole
     * (angles 10.0 .. 12.1 bracket them: 2.1 s > max gap 0.5 s) */
    assert_int_equal(gaps, 5);
    assert_int_equal(m.st.gaps, 5);
    assert_true(interp > 40);
}

/* ranges before the first and after the last angle: no extrapolation */
static void
test_no_extrapolation(void **state)
{
    static io_merge m;
    static sink s;
    int i;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    for (i = 0; i < 5; i++) {
        io_sample r = range(0.1 * i);
        io_merge_push(&m, &r);
    }
    for (i = 5; i < 20; i++) {
        io_sample a = angles(0.1 * i);
        io_merge_push(&m, &a);
    }
    for (i = 20; i < 25; i++) {
        io_sample r = range(0.1 * i + 0.05);
        io_merge_push(&m, &r);
    }
    assert_int_equal(s.n, 5); /* the early ones are decided: the angles passed them */
    io_merge_flush(&m);       /* the late ones only at the end */
    assert_int_equal(s.n, 10);
    for (i = 0; i < 10; i++) {
        assert_true(s.r[i].mflags & IO_MRG_NO_BRACKET);
        assert_int_equal(s.r[i].obs.flags, SC_OBS_NO_ANGLES);
        assert_true(s.r[i].obs.az_rad == 0.0 && s.r[i].obs.el_rad == 0.0);
    }
}

/* the angles as the reference (a slow servo, a fast ranging unit) */
static void
test_angles_reference(void **state)
{
    static io_merge m;
    static sink s;
    io_merge_config c;
    int i;
    (void)state;
    io_merge_defaults(&c);
    c.reference = IO_CH_ANGLES;
    s.n = 0;
    io_merge_init(&m, &c, collect, &s);
    for (i = 0; i < 1000; i++) {
        io_sample r = range(0.01 * i);
        io_merge_push(&m, &r);
        if (i % 7 == 3) {
            io_sample a = angles(0.01 * i + 0.004);
            io_merge_push(&m, &a);
        }
    }
    io_merge_flush(&m);
    assert_int_equal(s.n, 143);
    for (i = 0; i < s.n - 1; i++) {
        double t = t_of(&s.r[i]);
        assert_true(s.r[i].mflags & IO_MRG_INTERP);
        tu_close(s.r[i].obs.range_m, rg_of(t), 1e-8, "interpolated range");
        assert_true(s.r[i].obs.az_rad == az_of(t) || fabs(wrap(s.r[i].obs.az_rad - az_of(t))) < 1e-15);
    }
}

/* out of order and repeated samples are dropped and counted */
static void
test_out_of_order(void **state)
{
    static io_merge m;
    static sink s;
    io_sample a0 = angles(1.0), a1 = angles(0.9), a2 = angles(1.0), a3 = angles(1.1);
    io_sample r0 = range(1.05), r1 = range(1.05);
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    io_merge_push(&m, &a0);
    io_merge_push(&m, &a1);
    io_merge_push(&m, &a2);
    io_merge_push(&m, &r0);
    io_merge_push(&m, &r1);
    io_merge_push(&m, &a3);
    io_merge_flush(&m);
    assert_int_equal(m.st.out_of_order, 3);
    assert_int_equal(s.n, 1);
    tu_close(s.r[0].obs.el_rad, el_of(1.05), 1e-12, "elevation at 1.05 s");
}

/* combined samples are records by themselves; expiry decides old waiting
 * references when the other unit is silent */
static void
test_combined_and_expiry(void **state)
{
    static io_merge m;
    static sink s;
    io_sample c = angles(5.0), r = range(6.0);
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    c.chan = IO_CH_BOTH;
    c.range_m = 1234.5;
    io_merge_push(&m, &c);
    assert_int_equal(s.n, 1);
    assert_true(s.r[0].mflags & IO_MRG_COMBINED);
    assert_true(s.r[0].obs.range_m == 1234.5 && s.r[0].obs.az_rad == c.az_rad);
    io_merge_push(&m, &r);
    io_merge_expire(&m, at(6.5), 1.0);
    assert_int_equal(s.n, 1); /* waited 0.5 s of 1 s */
    io_merge_expire(&m, at(7.5), 1.0);
    assert_int_equal(s.n, 2);
    assert_true(s.r[1].mflags & IO_MRG_NO_BRACKET);
}

/* ------------------------------------------------------------------------ */
/* the time-tag guard */

/* angles and range at 10 Hz from t0 for n samples, tags shifted by
 * shift_s, received in real time (host = the unshifted time); returns the
 * records made so far */
static void
play(io_merge *m, double t0, int n, double shift_s)
{
    int i;
    for (i = 0; i < n; i++) {
        double t = t0 + 0.1 * i;
        io_sample a = angles(t + shift_s), r = range(t + shift_s);
        a.t_host = r.t_host = at(t);
        io_merge_push(m, &a);
        io_merge_push(m, &r);
    }
}

/* one valid angle + range pair tagged 30 days ahead, mid-stream: both
 * refused and counted, every later sample merged, nothing out of order */
static void
test_future_tag_refused(void **state)
{
    static io_merge m;
    static sink s;
    io_sample a, r;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    play(&m, 0.0, 100, 0.0);
    a = angles(10.0 + 30 * 86400.0);
    r = range(10.0 + 30 * 86400.0);
    a.t_host = r.t_host = at(9.95);
    io_merge_push(&m, &a);
    io_merge_push(&m, &r);
    play(&m, 10.0, 1000, 0.0);
    io_merge_flush(&m);
    assert_int_equal(m.st.tag_refused, 2);
    assert_int_equal(m.st.tag_jumps, 0);
    assert_int_equal(m.st.out_of_order, 0);
    assert_int_equal(s.n, 1100);
    assert_true(t_of(&s.r[s.n - 1]) == 109.9 || fabs(t_of(&s.r[s.n - 1]) - 109.9) < 1e-6);
    assert_int_equal(m.st.exact, 1100);
    /* the same far tag at the very end of the data: never confirmed */
    a.t_host = r.t_host = at(200.0);
    io_merge_push(&m, &a);
    io_merge_push(&m, &r);
    io_merge_flush(&m);
    assert_int_equal(m.st.tag_refused, 4);
    assert_int_equal(s.n, 1100);
}

/* a few bad tags in a row (fewer than jump_confirm), scattered: refused */
static void
test_scattered_bad_tags(void **state)
{
    static io_merge m;
    static sink s;
    int i;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    play(&m, 0.0, 50, 0.0);
    for (i = 0; i < 4; i++) { /* 4 < 5 angles, each far from the last too */
        io_sample a = angles(5.0 + 86400.0 * (i + 1) * (i % 2 ? -1 : 1));
        a.t_host = at(4.95);
        io_merge_push(&m, &a);
    }
    play(&m, 5.0, 50, 0.0);
    io_merge_flush(&m);
    assert_int_equal(m.st.tag_refused, 4);
    assert_int_equal(m.st.tag_jumps, 0);
    assert_int_equal(s.n, 100);
}

/* the unit's clock really jumps (every later tag 1 h ahead, or 1 day
 * back): accepted after jump_confirm samples, counted once per stream, no
 * sample lost; after the backward jump the first record says RESYNC and
 * every later sample is merged */
static void
test_clock_jump_confirmed(void **state)
{
    static io_merge m;
    static sink s;
    int i, resync = -1;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    play(&m, 0.0, 100, 0.0);
    play(&m, 10.0, 300, 3600.0);
    assert_int_equal(m.st.tag_jumps, 2);
    tu_close(m.st.last_jump_s, 3600.0, 1e-6, "forward jump");
    play(&m, 40.0, 300, 3600.0 - 86400.0);
    io_merge_flush(&m);
    assert_int_equal(m.st.tag_jumps, 4);
    tu_close(m.st.last_jump_s, -86400.0, 1e-6, "backward jump");
    assert_int_equal(m.st.tag_refused, 0);
    assert_int_equal(m.st.out_of_order, 0);
    assert_int_equal(s.n, 700);
    for (i = 0; i < s.n; i++)
        if (s.r[i].mflags & IO_MRG_RESYNC) {
            assert_int_equal(resync, -1);
            resync = i;
        }
    /* the first record after the jump back: one of the new time base */
    assert_true(resync >= 400);
    tu_close(t_of(&s.r[resync]), 40.0 + 3600.0 - 86400.0, 0.5, "first record after the jump");
    for (i = resync + 1; i < s.n; i++)
        assert_true(t_of(&s.r[i]) > t_of(&s.r[i - 1]));
    tu_close(t_of(&s.r[s.n - 1]), 69.9 + 3600.0 - 86400.0, 1e-6, "last record");
}

/* a pass gap: the tag advances with the host clock, however long */
static void
test_gap_is_no_jump(void **state)
{
    static io_merge m;
    static sink s;
    (void)state;
    s.n = 0;
    io_merge_init(&m, NULL, collect, &s);
    play(&m, 0.0, 100, 0.0);
    play(&m, 7200.0, 100, 0.0);
    io_merge_flush(&m);
    assert_int_equal(m.st.tag_jumps, 0);
    assert_int_equal(m.st.tag_refused, 0);
    assert_int_equal(s.n, 200);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_interpolation_exact_on_lines),
        cmocka_unit_test(test_same_epochs_exact),
        cmocka_unit_test(test_gap_flagged),
        cmocka_unit_test(test_no_extrapolation),
        cmocka_unit_test(test_angles_reference),
        cmocka_unit_test(test_out_of_order),
        cmocka_unit_test(test_combined_and_expiry),
        cmocka_unit_test(test_future_tag_refused),
        cmocka_unit_test(test_scattered_bad_tags),
        cmocka_unit_test(test_clock_jump_confirmed),
        cmocka_unit_test(test_gap_is_no_jump),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
