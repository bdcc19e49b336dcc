/*
 * test_io_met.c - the meteorological sensor's input (io/io_met.c):
 * NMEA 0183 MDA sentences and the three-register Modbus map.
 *
 * Known answers: sentences whose checksums were computed here by the
 * XOR of the characters between '$' and '*' (the NMEA rule), the first
 * one also by Python; 1.0132 bar = 1013.2 hPa exactly; 29.9213
 * inHg x 33.8638866667 hPa/inHg = 1013.2515 hPa (the standard atmosphere
 * is 29.9213 inHg to the 6 digits given).  Tolerances:
 * 1e-9 hPa on decimal values (rounding of the decimal parse), 2e-3 hPa on
 * the inHg conversion (the 6 digits given: 1e-4 inHg = 3.4e-3 hPa, half
 * of it the rounding).  Malformed sentences: each
 * refused with a reason.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "io_mbmap.h"
#include "io_met.h"

/* a sentence from its body: "$" body "*" checksum */
static void
nmea(char *out, size_t n, const char *body)
{
    unsigned s = 0;
    const char *p;
    for (p = body; *p; p++)
        s ^= (unsigned char)*p;
    snprintf(out, n, "$%s*%02X", body, s);
}

static void
test_mda_known(void **state)
{
    char line[160], err[200];
    io_met_values v;
    (void)state;
    /* the first as written out, checksum 46 computed by Python's XOR fold
     * (a second implementation of the rule), then through nmea() */
    assert_int_equal(io_met_parse_nmea("$WIMDA,29.9213,I,1.0132,B,15.0,C,,,60.0,,7.3,C,,,,,,,,*46",
                                       &v, err, sizeof err), 1);
    nmea(line, sizeof line, "WIMDA,29.9213,I,1.0132,B,15.0,C,,,60.0,,7.3,C,,,,,,,,");
    assert_string_equal(line, "$WIMDA,29.9213,I,1.0132,B,15.0,C,,,60.0,,7.3,C,,,,,,,,*46");
    assert_int_equal(io_met_parse_nmea(line, &v, err, sizeof err), 1);
    assert_true(fabs(v.p_hpa - 1013.2) < 1e-9);     /* the bar field wins */
    assert_true(fabs(v.t_c - 15.0) < 1e-12);
    assert_true(fabs(v.rh_percent - 60.0) < 1e-12);
    nmea(line, sizeof line, "WIMDA,29.9213,I,,,-12.5,C,,,5,,,,,,,,,,");
    assert_int_equal(io_met_parse_nmea(line, &v, err, sizeof err), 1);
    assert_true(fabs(v.p_hpa - 1013.25) < 2e-3);    /* inHg only: 6 digits */
    assert_true(fabs(v.t_c + 12.5) < 1e-12);
    assert_true(fabs(v.rh_percent - 5.0) < 1e-12);
    /* lower-case checksum digits, another talker */
    nmea(line, sizeof line, "IIMDA,,,0.9500,B,5.0,C,,,40.0,,,");
    for (char *p = strchr(line, '*'); *p; p++)
        *p = (char)(*p >= 'A' && *p <= 'F' ? *p - 'A' + 'a' : *p);
    assert_int_equal(io_met_parse_nmea(line, &v, err, sizeof err), 1);
    assert_true(fabs(v.p_hpa - 950.0) < 1e-9);
    /* another sentence with a good checksum: ignored */
    nmea(line, sizeof line, "GPZDA,120000.00,01,03,2026,00,00");
    assert_int_equal(io_met_parse_nmea(line, &v, err, sizeof err), 0);
}

static void
test_mda_refused(void **state)
{
    static const char *const bodies[] = {
        "WIMDA,,,,,15.0,C,,,60.0",              /* no pressure */
        "WIMDA,,,1.0132,B,,C,,,60.0",           /* no temperature */
        "WIMDA,,,1.0132,B,15.0,C,,,",           /* no humidity */
        "WIMDA,,,1.0132,X,15.0,C,,,60.0",       /* bar unit wrong */
        "WIMDA,,,1.0132,B,15.0,F,,,60.0",       /* Fahrenheit */
        "WIMDA,,,1.0132,B,15.0,C,,,160.0",      /* humidity out of range */
        "WIMDA,,,2.5,B,15.0,C,,,60.0",          /* 2500 hPa */
        "WIMDA,,,1.0132,B,75.0,C,,,60.0",       /* 75 C */
        "WIMDA,,,1.01x2,B,15.0,C,,,60.0",       /* malformed number */
        "WIMDA,,,0x1,B,15.0,C,,,60.0",          /* hex is not decimal */
        "WIMDA,,,1.0132,B,15.0,C",              /* too few fields */
        "WIMDA,,,1.0132,B,15.0,C,,,60.0,,,,,,,,,,,,,,,,",   /* too many */
        "wiMDA,,,1.0132,B,15.0,C,,,60.0",       /* address */
        "WIMDA,,,nan,B,15.0,C,,,60.0",
    };
    char line[200], err[200];
    io_met_values v;
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bodies / sizeof bodies[0]; i++) {
        nmea(line, sizeof line, bodies[i]);
        err[0] = '\0';
        assert_int_equal(io_met_parse_nmea(line, &v, err, sizeof err), -1);
        assert_true(err[0] != '\0');
    }
    nmea(line, sizeof line, "WIMDA,,,1.0132,B,15.0,C,,,60.0");
    line[10] = '2';                                     /* one digit changed */
    assert_int_equal(io_met_parse_nmea(line, &v, err, sizeof err), -1);
    assert_non_null(strstr(err, "checksum"));
    assert_int_equal(io_met_parse_nmea("$WIMDA,,,1.0132,B,15.0,C,,,60.0", &v, err, sizeof err), -1);
    assert_int_equal(io_met_parse_nmea("WIMDA,,,1.0132,B,15.0,C,,,60.0*00", &v, err, sizeof err), -1);
    assert_int_equal(io_met_parse_nmea("$WIMDA,,,1.0132,B,15.0,C,,,60.0*1", &v, err, sizeof err), -1);
    assert_int_equal(io_met_parse_nmea("$WIMDA*4G", &v, err, sizeof err), -1);
    assert_int_equal(io_met_parse_nmea("", &v, err, sizeof err), -1);
}

static void
test_lines(void **state)
{
    io_met_line l;
    const char *line = NULL;
    const char *in = "\r\n$A*00\r\nabc\n\n";
    char big[300];
    int got = 0, r;
    size_t i;
    (void)state;
    io_met_line_init(&l);
    for (i = 0; in[i]; i++)
        if (io_met_line_feed(&l, (uint8_t)in[i], &line) == 1) {
            assert_string_equal(line, got == 0 ? "$A*00" : "abc");
            got++;
        }
    assert_int_equal(got, 2);
    /* an over-long line is dropped whole, the next one is read */
    memset(big, 'x', sizeof big);
    for (i = 0; i < sizeof big; i++)
        assert_int_equal(io_met_line_feed(&l, (uint8_t)big[i], &line), 0);
    assert_int_equal(io_met_line_feed(&l, '\n', &line), -1);
    io_met_line_feed(&l, 'o', &line);
    io_met_line_feed(&l, 'k', &line);
    assert_int_equal(io_met_line_feed(&l, '\r', &line), 1);
    assert_string_equal(line, "ok");
    /* a NUL inside a line drops it */
    io_met_line_feed(&l, 'a', &line);
    io_met_line_feed(&l, 0, &line);
    io_met_line_feed(&l, 'b', &line);
    r = io_met_line_feed(&l, '\n', &line);
    assert_int_equal(r, -1);
}

static void
test_modbus(void **state)
{
    io_met_map m;
    io_met_values v;
    uint8_t img[IO_MB_IMAGE_MAX];
    uint16_t regs[8] = {0};
    char err[200];
    int len;
    (void)state;
    io_met_map_default(&m);
    assert_int_equal(m.poll.in_start, 0);
    assert_int_equal(m.poll.in_count, 3);
    regs[0] = 9502;                 /* 950.2 hPa */
    regs[1] = (uint16_t)(int16_t)-1234;    /* -12.34 C */
    regs[2] = 455;                  /* 45.5 % */
    len = io_mb_image(img, sizeof img, 4, 1, 0, 3, regs);
    assert_int_equal(io_met_decode(&m, img, (size_t)len, &v, err, sizeof err), 0);
    assert_true(fabs(v.p_hpa - 950.2) < 1e-9);
    assert_true(fabs(v.t_c + 12.34) < 1e-9);
    assert_true(fabs(v.rh_percent - 45.5) < 1e-9);
    /* out of range: humidity 120 % */
    regs[2] = 1200;
    len = io_mb_image(img, sizeof img, 4, 1, 0, 3, regs);
    assert_int_equal(io_met_decode(&m, img, (size_t)len, &v, err, sizeof err), -1);
    /* a short reply */
    len = io_mb_image(img, sizeof img, 4, 1, 0, 2, regs);
    assert_int_equal(io_met_decode(&m, img, (size_t)len, &v, err, sizeof err), -1);
    /* another map: pressure as u32 in Pa at 100, temperature in 0.1 K */
    assert_int_equal(io_met_map_set(&m, "pressure", "input 100 u32 hi-first 0.01", err, sizeof err), 0);
    assert_int_equal(io_met_map_set(&m, "temperature", "input 102 u16 hi-first 0.1", err, sizeof err), 0);
    assert_int_equal(io_met_map_set(&m, "humidity", "input 103 u16 hi-first 1", err, sizeof err), 0);
    assert_int_equal(io_met_map_finish(&m, err, sizeof err), 0);
    assert_int_equal(m.poll.in_start, 100);
    assert_int_equal(m.poll.in_count, 4);
    /* refused */
    assert_int_equal(io_met_map_set(&m, "pressure", "holding 0 u16 hi-first 0.1", err, sizeof err), -1);
    assert_int_equal(io_met_map_set(&m, "wind", "input 0 u16 hi-first 0.1", err, sizeof err), -1);
    assert_int_equal(io_met_map_set(&m, "slave", "0", err, sizeof err), -1);
    assert_int_equal(io_met_map_set(&m, "slave", "248", err, sizeof err), -1);
    assert_int_equal(io_met_map_set(&m, "humidity", "input 101 u16 hi-first 1", err, sizeof err), 0);
    assert_int_equal(io_met_map_finish(&m, err, sizeof err), -1);   /* overlaps pressure */
    assert_non_null(strstr(err, "overlaps"));
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mda_known),
        cmocka_unit_test(test_mda_refused),
        cmocka_unit_test(test_lines),
        cmocka_unit_test(test_modbus),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
