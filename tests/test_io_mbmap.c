/*
 * test_io_mbmap.c - Modbus register maps and the unit I/O configuration
 * (io/io_mbmap.c, io/io_config.c).
 *
 * Independent answers: registers written out by hand from the word order
 * (hi-first: most significant word at the lowest address) and two's
 * complement; the decoded values against the decimal values the raw
 * integers stand for (strtod of the decimal text: the same double a CSV
 * reader gets); a table of invalid maps and configuration lines, each
 * refused with a message naming what is wrong.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "io_config.h"
#include "io_frames.h"
#include "io_mbmap.h"

static void
test_word_order_and_sign(void **state)
{
    io_mb_field f;
    uint16_t r[4];
    char err[200];
    io_mb_map m;
    (void)state;
    io_mb_map_clear(&m);
    assert_int_equal(io_mb_map_set(&m, "range", "input 10 u64 hi-first 1", err, sizeof err), 0);
    f = m.f[IO_MB_RANGE];
    r[0] = 0x0102; r[1] = 0x0304; r[2] = 0x0506; r[3] = 0x0708;
    assert_true(io_mb_get_raw(&f, r, 10) == 0x0102030405060708LL);
    assert_int_equal(io_mb_map_set(&m, "range", "input 10 u64 lo-first 1", err, sizeof err), 0);
    f = m.f[IO_MB_RANGE];
    assert_true(io_mb_get_raw(&f, r, 10) == 0x0708050603040102LL);
    /* -2 in s32: FFFF FFFE; lo-first: FFFE FFFF */
    assert_int_equal(io_mb_map_set(&m, "el", "input 0 s32 lo-first 1", err, sizeof err), 0);
    f = m.f[IO_MB_EL];
    r[0] = 0xFFFE; r[1] = 0xFFFF;
    assert_true(io_mb_get_raw(&f, r, 0) == -2);
    io_mb_put_raw(&f, -70000, r, 0); /* -70000 = 0xFFFEEE90 */
    assert_true(r[0] == 0xEE90 && r[1] == 0xFFFE);
    assert_int_equal(io_mb_map_set(&m, "el", "input 0 s16 hi-first -0.01", err, sizeof err), 0);
    f = m.f[IO_MB_EL];
    r[0] = 0x8000; /* -32768 * -0.01 = 327.68 */
    assert_true(io_mb_get_raw(&f, r, 0) == -32768);
    assert_true(io_mb_value(&f, -32768) == strtod("327.68", NULL));
    assert_int_equal(io_mb_map_set(&m, "el", "input 0 s64 hi-first 1", err, sizeof err), 0);
    f = m.f[IO_MB_EL];
    r[0] = 0xFFFF; r[1] = 0xFFFF; r[2] = 0xFFFF; r[3] = 0xFFFF;
    assert_true(io_mb_get_raw(&f, r, 0) == -1);
}

/* decimal scales are divisions: the value is the double nearest the
 * decimal number the raw integer stands for */
static void
test_exact_scales(void **state)
{
    static const struct { const char *scale; int64_t raw; const char *decimal; } t[] = {
        {"1e-12", 158764680205042LL, "158.764680205042"},
        {"1e-6", 2780002049539LL, "2780002.049539"},
        {"0.001", 86399999LL, "86399.999"},
        {"1e-9", 999999999LL, "0.999999999"},
        {"-1e-12", 3798455538301LL, "-3.798455538301"},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof t / sizeof t[0]; i++) {
        io_mb_map m;
        char err[200], v[80];
        int64_t back;
        io_mb_map_clear(&m);
        snprintf(v, sizeof v, "input 0 s64 hi-first %s", t[i].scale);
        assert_int_equal(io_mb_map_set(&m, "az", v, err, sizeof err), 0);
        assert_true(io_mb_value(&m.f[IO_MB_AZ], t[i].raw) == strtod(t[i].decimal, NULL));
        assert_int_equal(io_mb_raw(&m.f[IO_MB_AZ], strtod(t[i].decimal, NULL), &back), 0);
        assert_true(back == t[i].raw);
    }
}

/* the default map's block, decoded from registers written by hand */
static void
test_default_map_decode(void **state)
{
    io_mb_map m;
    io_mb_values v;
    uint16_t regs[26];
    uint8_t img[IO_MB_IMAGE_MAX];
    int n;
    (void)state;
    io_mb_map_default(&m);
    assert_int_equal(m.in_start, 0);
    assert_int_equal(m.in_count, 26);
    memset(regs, 0, sizeof regs);
    regs[0] = 41;                       /* counter */
    regs[1] = 0x007A;                   /* status: autotrack, lock, time, rate, valid */
    regs[2] = 3;                        /* target */
    regs[3] = 60;                       /* doy */
    regs[4] = 0x0000; regs[5] = 0x3850; /* sod 14416 */
    regs[6] = 0x1DCD; regs[7] = 0x6500; /* 500000000 ns */
    regs[8] = 0x0000; regs[9] = 0x9065; regs[10] = 0x485D; regs[11] = 0xD2F2; /* az pdeg */
    regs[12] = 0xFFFF; regs[13] = 0xFCD1; regs[14] = 0x17BE; regs[15] = 0x4800; /* el -3.5 deg */
    regs[16] = 0x0000; regs[17] = 0x0287; regs[18] = 0x4508; regs[19] = 0xDE03; /* range um */
    regs[24] = 0xFFFE; regs[25] = 0x1DC0; /* range rate -123456e-4 m/s */
    n = io_mb_image(img, sizeof img, 4, 1, 0, 26, regs);
    assert_int_equal(n, 6 + 52);
    assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), 0);
    assert_true(v.have_angles && v.have_range && v.have_time && v.have_rates);
    assert_true(v.az_deg == strtod("158.764680205042", NULL));
    assert_true(v.el_deg == -3.5);
    assert_true(v.range_m == strtod("2780002.049539", NULL));
    assert_true(v.range_rate_m_s == strtod("-12.3456", NULL));
    assert_int_equal(v.doy, 60);
    assert_int_equal(v.sod, 14416);
    assert_int_equal(v.ns, 500000000);
    assert_int_equal(v.status, 0x7A);
    assert_int_equal(v.counter, 41);
    assert_int_equal(v.target, 3);
    /* a block that does not cover the map, a wrong table: refused */
    n = io_mb_image(img, sizeof img, 4, 1, 1, 25, regs + 1);
    assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), -1);
    n = io_mb_image(img, sizeof img, 3, 1, 0, 26, regs);
    assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), -1);
    /* an azimuth of 360 deg: refused */
    regs[8] = 0x0001; regs[9] = 0x476B; regs[10] = 0x081E; regs[11] = 0x8000; /* 360e12 */
    n = io_mb_image(img, sizeof img, 4, 1, 0, 26, regs);
    assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), -1);
}

/*
 * A map scale so large that the field's raw values overflow to infinity
 * (found by fuzz_mbmap: "range = input 0 u32 hi-first 1e306" with
 * 0xffffffff decoded as range +inf, accepted; the same for a rate): the
 * decoder refuses a range outside [0, 1e9] m and any non-finite rate.
 */
static void
test_overflowing_scale(void **state)
{
    static const char *const field[2] = {"range", "az_rate"};
    io_mb_map m;
    io_mb_values v;
    uint16_t regs[4] = {0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF};
    uint8_t img[IO_MB_IMAGE_MAX];
    char err[256];
    int n, k;
    (void)state;
    for (k = 0; k < 2; k++) {
        io_mb_map_clear(&m);
        assert_int_equal(io_mb_map_set(&m, field[k], "input 0 u32 hi-first 1e306", err,
                                       sizeof err), 0);
        if (k == 1)
            assert_int_equal(io_mb_map_set(&m, "range", "input 2 u32 hi-first 1e-6", err,
                                           sizeof err), 0);
        assert_int_equal(io_mb_map_finish(&m, err, sizeof err), 0);
        n = io_mb_image(img, sizeof img, 4, 1, 0, 4, regs);
        assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), -1);
    }
    /* 1e9 m itself is taken, just above it is not */
    io_mb_map_clear(&m);
    assert_int_equal(io_mb_map_set(&m, "range", "input 0 u32 hi-first 1", err, sizeof err), 0);
    assert_int_equal(io_mb_map_finish(&m, err, sizeof err), 0);
    regs[0] = 0x3B9A; regs[1] = 0xCA00;          /* 1000000000 */
    n = io_mb_image(img, sizeof img, 4, 1, 0, 2, regs);
    assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), 0);
    assert_true(v.range_m == 1e9);
    regs[1] = 0xCA01;
    n = io_mb_image(img, sizeof img, 4, 1, 0, 2, regs);
    assert_int_equal(io_mb_decode(&m, img, (size_t)n, &v), -1);
}

/* invalid maps: each refused, the message says why */
static void
test_bad_maps(void **state)
{
    static const struct { const char *key, *value, *why; } lines[] = {
        {"az", "inputs 0 s64 hi-first 1e-12", "expected input or holding"},
        {"az", "input 70000 s64 hi-first 1", "outside 0..65535"},
        {"az", "input 65534 s64 hi-first 1", "past register 65535"},
        {"az", "input 0 s8 hi-first 1", "expected u16 s16"},
        {"az", "input 0 f32 hi-first 1", "expected u16 s16"},
        {"az", "input 0 s64 big 1", "expected hi-first or lo-first"},
        {"az", "input 0 s64 hi-first 0", "finite non-zero"},
        {"az", "input 0 s64 hi-first nan", "finite non-zero"},
        {"az", "input 0 s64 hi-first", "expected 'TABLE ADDR TYPE ORDER SCALE'"},
        {"az", "input 0 s64 hi-first 1 extra", "expected 'TABLE ADDR TYPE ORDER SCALE'"},
        {"azimuth", "input 0 s64 hi-first 1", "unknown register-map key"},
        {"slave", "0", "broadcast"},
        {"slave", "248", "expected an integer 0..247"},
        {"status.lock_bit", "16", "expected an integer 0..15"},
    };
    static const struct { const char *l[4]; const char *why; } maps[] = {
        {{"az = input 0 s64 hi-first 1e-12", NULL}, "az and el must both be mapped"},
        {{"doy = input 0 u16 hi-first 1", NULL}, "no measurement mapped"},
        {{"range = input 0 s64 hi-first 1e-6", "doy = input 4 u16 hi-first 1", NULL}, "time tag"},
        {{"range = input 0 s64 hi-first 1e-6", "zero_range = input 4 s64 hi-first 1e-6", NULL},
         "zero_range must be in holding registers"},
        {{"range = holding 0 s64 hi-first 1e-6", NULL}, "range must be in input registers"},
        {{"range = input 0 s64 hi-first 1e-6", "pm_tf = input 4 s64 hi-first 1e-12", NULL},
         "pm_tf must be in holding registers"},
        {{"range = input 0 s64 hi-first 1e-6", "zero_range = holding 0 s64 hi-first 1e-6",
          "pm_rs = holding 2 s32 hi-first 1e-9", NULL}, "pm_rs overlaps zero_range"},
        {{"range = input 0 s64 hi-first 1e-6", "status = input 3 u16 hi-first 1", NULL},
         "status overlaps range"},
        {{"range = input 0 s64 hi-first 1e-6", "status = input 200 u16 hi-first 1", NULL},
         "more than one read"},
        {{"range = input 0 s64 hi-first 1e-6", "counter = input 9 u16 hi-first 2", NULL},
         "counter takes scale 1"},
    };
    size_t i, k;
    char err[200];
    io_mb_map m;
    (void)state;
    for (i = 0; i < sizeof lines / sizeof lines[0]; i++) {
        io_mb_map_clear(&m);
        err[0] = '\0';
        assert_int_equal(io_mb_map_set(&m, lines[i].key, lines[i].value, err, sizeof err), -1);
        if (!strstr(err, lines[i].why))
            fprintf(stderr, "'%s = %s': got '%s', want '%s'\n", lines[i].key, lines[i].value, err,
                    lines[i].why);
        assert_non_null(strstr(err, lines[i].why));
    }
    for (i = 0; i < sizeof maps / sizeof maps[0]; i++) {
        io_config c;
        io_config_init(&c);
        assert_int_equal(io_config_line(&c, "unit.u.id = 1", err, sizeof err), 0);
        assert_int_equal(io_config_line(&c, "unit.u.protocol = modbus-tcp", err, sizeof err), 0);
        for (k = 0; maps[i].l[k]; k++) {
            char line[200];
            snprintf(line, sizeof line, "unit.u.map.%s", maps[i].l[k]);
            assert_int_equal(io_config_line(&c, line, err, sizeof err), 0);
        }
        err[0] = '\0';
        assert_int_equal(io_config_finish(&c, err, sizeof err), -1);
        if (!strstr(err, maps[i].why))
            fprintf(stderr, "map %zu: got '%s', want '%s'\n", i, err, maps[i].why);
        assert_non_null(strstr(err, maps[i].why));
    }
}

static void
test_config_lines(void **state)
{
    static const struct { const char *line, *why; } bad[] = {
        {"sight = x", "unknown key 'sight'"},
        {"year = 1960", "year before 1972"},
        {"year = 2026x", "expected an integer"},
        {"merge.reference = both", "expected range or angles"},
        {"merge.max_gap_s = -1", "expected a number"},
        {"merge.max_gap_s = 0x1p-1", "expected a number in [1e-06, 3600] (decimal notation)"},
        {"unit.a b.id = 1", "only letters, digits"},
        {"unit.radar.id = 0", "expected an integer in [1, 255]"},
        {"unit.radar.protocol = serial", "expected frames, modbus-tcp"},
        {"unit.radar.latency_s = 20", "expected a number in [-1, 10]"},
        {"unit.radar.unit_time = maybe", "expected yes or no"},
        {"unit.radar.speed = 1", "unknown unit key 'speed'"},
        {"unit.radar = 1", "expected unit.NAME.KEY"},
        {"station = 40 116", "expected LAT_DEG LON_DEG H_M"},
        {"no equals sign", "expected 'key = value'"},
    };
    size_t i;
    char err[200];
    io_config c, d;
    (void)state;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        io_config_init(&c);
        err[0] = '\0';
        assert_int_equal(io_config_line(&c, bad[i].line, err, sizeof err), -1);
        if (!strstr(err, bad[i].why))
            fprintf(stderr, "'%s': got '%s', want '%s'\n", bad[i].line, err, bad[i].why);
        assert_non_null(strstr(err, bad[i].why));
    }
    /* duplicate ids; a unit without an id */
    io_config_init(&c);
    io_config_line(&c, "unit.a.id = 5", err, sizeof err);
    io_config_line(&c, "unit.b.id = 5", err, sizeof err);
    assert_int_equal(io_config_finish(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "share id 5"));
    /* canonical text parses back to the same configuration (same digest) */
    io_config_init(&c);
    assert_int_equal(io_config_line(&c, "  site = Station 7  ", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "# a comment", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "station = 40.0001 116.3 48.25", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "unit.servo.id = 1", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "unit.servo.latency_s = 0.0031", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "unit.rng.id = 2", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "unit.rng.protocol = modbus-rtu", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "unit.rng.map.range = input 7 u32 lo-first 0.005", err,
                                    sizeof err), 0);
    assert_int_equal(io_config_finish(&c, err, sizeof err), 0);
    {
        char text[8192], *line, *save = NULL;
        io_config_text(&c, "", text, sizeof text);
        io_config_init(&d);
        for (line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
            assert_int_equal(io_config_line(&d, line, err, sizeof err), 0);
        assert_int_equal(io_config_finish(&d, err, sizeof err), 0);
        assert_true(io_config_digest(&c) == io_config_digest(&d));
        assert_true(d.unit[0].latency_s == 0.0031 && d.station[0] == 40.0001);
        assert_true(d.unit[1].map.f[IO_MB_RANGE].lo_first && d.unit[1].map.f[IO_MB_RANGE].div == 200.0);
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_word_order_and_sign),
        cmocka_unit_test(test_exact_scales),
        cmocka_unit_test(test_default_map_decode),
        cmocka_unit_test(test_overflowing_scale),
        cmocka_unit_test(test_bad_maps),
        cmocka_unit_test(test_config_lines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
