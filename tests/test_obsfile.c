/*
 * test_obsfile.c - the plain observation CSV (support/obsfile.c) and
 * the leap-second file loader (support/leapfile.c).
 *
 * Round trip: values written and read back must agree to the format's
 * resolution (1 ns, 1e-6 m, 1e-12 deg), and a second write of what was
 * read must give the same bytes.  The independent answers are the input
 * values themselves, and for the leap second inside a record the IERS
 * Bulletin C date of the 2016-12-31 leap second.  Malformed inputs: a
 * table of texts, each with the error kind and line number it must give.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "obsfile.h"
#include "leapfile.h"
#include "selfcal/selfcal.h"

#define N_RT 500

static sc_obs g_in[N_RT];

/* epoch rounded to whole ns, as an integer count (the format's unit) */
static long long
ns_of(sc_epoch t)
{
    return (long long)t.s * 1000000000LL + (long long)floor(t.f * 1e9 + 0.5);
}

/* deterministic, irregular values covering the whole legal ranges */
static void
make_obs(sc_obs *o, int n, sc_epoch t0)
{
    int i;
    for (i = 0; i < n; i++) {
        /* 0.1 s steps plus an odd number of ns, exactly representable in ns */
        long long ns = 100000000LL * i + (long long)((i * 7919) % 1000003);
        o[i].t = sc_time_add(t0, (double)(ns / 1000000000LL));
        o[i].t.f += (double)(ns % 1000000000LL) * 1e-9;
        o[i].t = sc_time_norm(o[i].t);
        o[i].range_m = 150000.0 + 12345.678901234 * i + 1e-7 * (i % 10);
        o[i].az_rad = fmod(0.0137 * i * i, SC_2PI);
        o[i].el_rad = (-5.0 + 94.99999 * (double)i / (n - 1)) * SC_DEG_RAD;
        o[i].flags = 0;
    }
    if (n < 5)
        return;
    /* edge angles: azimuth just below 2 pi and exactly 0, elevation +-90 */
    o[1].az_rad = SC_2PI - 1e-15;  /* 360 - 6e-14 deg: rounds to 360 */
    o[2].az_rad = 0.0;
    o[3].el_rad = 0.5 * SC_PI;
    o[4].el_rad = -0.5 * SC_PI;
}

static char *
write_to_string(const obsfile_meta *m, const sc_obs *o, int n, int *status)
{
    FILE *f = tmpfile();
    obsfile_error err;
    char *buf;
    long len;
    assert_non_null(f);
    *status = obsfile_write(f, "tmp", NULL, m, o, (size_t)n, &err);
    if (*status < 0 && strncmp(err.msg, "tmp: observation ", 17) != 0)
        print_error("write failed without naming the observation: %s\n", err.msg);
    len = ftell(f);
    rewind(f);
    buf = malloc((size_t)len + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)len, f), (size_t)len);
    buf[len] = '\0';
    fclose(f);
    return buf;
}

static void
test_round_trip(void **state)
{
    obsfile_meta m;
    obsfile_data d;
    obsfile_error err;
    sc_epoch t0;
    char *text, *text2, num[40];
    double x, gm = 3.986004415e14, odd = 0.1 + 0.2;
    int i, st;
    (void)state;

    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    make_obs(g_in, N_RT, t0);
    obsfile_meta_init(&m);
    obsfile_format_double(odd, num, sizeof num);
    assert_int_equal(obsfile_meta_add(&m, "station", "lat_deg=40 lon_deg=116.25 h_m=-12.5"), 0);
    assert_int_equal(obsfile_meta_add(&m, "orbit_state", "frame=instant gm=%.17g x_m=%s", gm, num), 0);
    text = write_to_string(&m, g_in, N_RT, &st);
    assert_int_equal(st, 0);

    obsfile_data_init(&d);
    st = obsfile_read_text(text, "rt", NULL, &d, &err);
    if (st < 0)
        print_error("%s\n", err.msg);
    assert_int_equal(st, 0);
    assert_int_equal((int)d.n, N_RT);
    assert_int_equal(d.meta.n_columns, 4);
    for (i = 0; i < N_RT; i++) {
        /* time: the input is on whole ns, so the ns counts are identical */
        assert_true(ns_of(d.obs[i].t) == ns_of(g_in[i].t));
        /* range printed to 1e-6 m: |err| <= 0.5e-6 m, plus the double's
         * own rounding at 6e6 m (1e-9 m) */
        tu_close(d.obs[i].range_m, g_in[i].range_m, 0.5e-6 + 1e-9, "range (m)");
        /* angles printed to 1e-12 deg: 0.5e-12 deg = 8.7e-15 rad, plus
         * 2e-15 rad for the deg <-> rad products */
        tu_close(sc_wrap_pi(d.obs[i].az_rad - g_in[i].az_rad), 0.0, 1.1e-14, "az (rad)");
        tu_close(d.obs[i].el_rad, g_in[i].el_rad, 1.1e-14, "el (rad)");
    }
    /* az just below 2 pi prints as 0 (it would round to 360.000...) */
    tu_close(d.obs[1].az_rad, 0.0, 1e-15, "az near 2 pi");
    assert_true(d.obs[1].az_rad >= 0.0);

    /* metadata back, numbers lossless */
    assert_int_equal(obsfile_meta_number(&d.meta, "station", "lon_deg", &x), 0);
    assert_true(x == 116.25);
    assert_int_equal(obsfile_meta_number(&d.meta, "station", "h_m", &x), 0);
    assert_true(x == -12.5);
    assert_int_equal(obsfile_meta_number(&d.meta, "orbit_state", "gm", &x), 0);
    assert_true(x == gm);
    assert_int_equal(obsfile_meta_number(&d.meta, "orbit_state", "x_m", &x), 0);
    assert_true(x == odd);
    assert_int_equal(obsfile_meta_number(&d.meta, "station", "lat", &x), -1);
    assert_non_null(obsfile_meta_get(&d.meta, "format"));

    /* idempotent: writing what was read gives the same text */
    text2 = write_to_string(&d.meta, d.obs, (int)d.n, &st);
    assert_int_equal(st, 0);
    assert_string_equal(text, text2);
    obsfile_free(&d);
    free(text);
    free(text2);
}

/* the text form of a tag: trailing zeros trimmed to ms, ns kept */
static void
test_time_text(void **state)
{
    sc_epoch t;
    char buf[64];
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:16.500Z", &t), SC_OK);
    assert_int_equal(obsfile_format_utc(NULL, t, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, "2026-03-01T04:00:16.500Z");
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:16.000000001Z", &t), SC_OK);
    assert_int_equal(obsfile_format_utc(NULL, t, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, "2026-03-01T04:00:16.000000001Z");
    /* inside the leap second at the end of 2016 (IERS Bulletin C 52) */
    assert_int_equal(sc_time_from_iso(NULL, "2016-12-31T23:59:60.25Z", &t), SC_OK);
    assert_int_equal(obsfile_format_utc(NULL, t, buf, sizeof buf), SC_OK);
    assert_string_equal(buf, "2016-12-31T23:59:60.250Z");
}

/* extra columns are allowed; CRLF and trailing blank lines too */
static void
test_accepted_variants(void **state)
{
    const char *text =
        "# station: lat_deg=40 lon_deg=116 h_m=50\r\n"
        "#  free comment: a colon after two words is not metadata\r\n"
        "utc,range_m,az_deg,el_deg,snr_db\r\n"
        "2026-03-01T04:00:16.500Z,2779870.304225,158.424865042598,4.831639975761,12\r\n"
        "2026-03-01T04:00:16.6Z, 2779206.038735 ,0,90,\r\n"
        "\r\n"
        "\n";
    obsfile_data d;
    obsfile_error err;
    int st;
    (void)state;
    obsfile_data_init(&d);
    st = obsfile_read_text(text, "variants", NULL, &d, &err);
    if (st < 0)
        print_error("%s\n", err.msg);
    assert_int_equal(st, 0);
    assert_int_equal((int)d.n, 2);
    assert_int_equal(d.meta.n_columns, 5);
    assert_string_equal(d.meta.column[4], "snr_db");
    assert_string_equal(obsfile_meta_get(&d.meta, "station"), "lat_deg=40 lon_deg=116 h_m=50");
    assert_null(obsfile_meta_get(&d.meta, "free"));
    tu_close(d.obs[1].range_m, 2779206.038735, 0.0, "range with blanks around it");
    obsfile_free(&d);
}

typedef struct {
    const char *legend;
    const char *text;
    obsfile_errkind kind;
    int line;
} bad_case;

#define HDR "utc,range_m,az_deg,el_deg\n"
#define OK1 "2026-03-01T04:00:16.500Z,2779870.304225,158.424865042598,4.831639975761\n"

static const bad_case bad_cases[] = {
    {"empty file", "", OBSFILE_E_HEADER, 0},
    {"only comments", "# a: b\n# c\n", OBSFILE_E_HEADER, 2},
    {"header only", "# x: y\n" HDR, OBSFILE_E_EMPTY, 2},
    {"no header, data first", OK1, OBSFILE_E_HEADER, 1},
    {"misspelt column", "# c\nutc,range,az_deg,el_deg\n" OK1, OBSFILE_E_HEADER, 2},
    {"columns out of order", "utc,az_deg,range_m,el_deg\n" OK1, OBSFILE_E_HEADER, 1},
    {"missing column", "utc,range_m,az_deg\n" OK1, OBSFILE_E_HEADER, 1},
    {"empty extra column name", "utc,range_m,az_deg,el_deg,\n" OK1, OBSFILE_E_HEADER, 1},
    {"3 fields", HDR OK1 "2026-03-01T04:00:16.600Z,2779206.038735,158.42\n", OBSFILE_E_FIELDS, 3},
    {"5 fields", HDR OK1 "2026-03-01T04:00:16.600Z,2779206.0,158.4,4.8,1\n", OBSFILE_E_FIELDS, 3},
    {"empty range", HDR "2026-03-01T04:00:16.600Z,,158.4,4.8\n", OBSFILE_E_FIELDS, 2},
    {"empty time", HDR ",1000,158.4,4.8\n", OBSFILE_E_FIELDS, 2},
    {"not a number", HDR OK1 "2026-03-01T04:00:16.600Z,abc,158.4,4.8\n", OBSFILE_E_NUMBER, 3},
    {"trailing junk", HDR "2026-03-01T04:00:16.600Z,1000.5m,158.4,4.8\n", OBSFILE_E_NUMBER, 2},
    {"NaN range", HDR OK1 "2026-03-01T04:00:17Z,nan,158.4,4.8\n", OBSFILE_E_NONFINITE, 3},
    {"NaN az", HDR "2026-03-01T04:00:17Z,1000,NaN,4.8\n", OBSFILE_E_NONFINITE, 2},
    {"inf el", HDR "2026-03-01T04:00:17Z,1000,1,-inf\n", OBSFILE_E_NONFINITE, 2},
    {"month 13", HDR "2026-13-01T04:00:17Z,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"no Z", HDR "2026-03-01T04:00:17,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"offset zone", HDR "2026-03-01T04:00:17+01:00,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"second 60 without leap", HDR "2026-03-01T04:00:60Z,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"garbage time", HDR "yesterday,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"time backwards", HDR "2026-03-01T04:00:17Z,1000,1,1\n2026-03-01T04:00:18Z,1000,1,1\n"
     "2026-03-01T04:00:17.999999999Z,1000,1,1\n", OBSFILE_E_ORDER, 4},
    {"time repeated", HDR "2026-03-01T04:00:17Z,1000,1,1\n2026-03-01T04:00:17.000Z,1000,1,1\n",
     OBSFILE_E_ORDER, 3},
    {"az 360", HDR "2026-03-01T04:00:17Z,1000,360,1\n", OBSFILE_E_ANGLE, 2},
    {"az negative", HDR "2026-03-01T04:00:17Z,1000,-0.001,1\n", OBSFILE_E_ANGLE, 2},
    {"el above 90", HDR "2026-03-01T04:00:17Z,1000,1,90.0000001\n", OBSFILE_E_ANGLE, 2},
    {"el below -90", HDR "2026-03-01T04:00:17Z,1000,1,-91\n", OBSFILE_E_ANGLE, 2},
    {"range zero", HDR "2026-03-01T04:00:17Z,0,1,1\n", OBSFILE_E_RANGE, 2},
    {"range negative", HDR OK1 "2026-03-01T04:00:17Z,-5,1,1\n", OBSFILE_E_RANGE, 3},
    {"comment after header", HDR OK1 "# late comment\n", OBSFILE_E_MALFORMED, 3},
    {"empty line inside", HDR OK1 "\n2026-03-01T04:00:17Z,1000,1,1\n", OBSFILE_E_MALFORMED, 3},
    {"blank line inside", HDR OK1 " \t\n2026-03-01T04:00:17Z,1000,1,1\n", OBSFILE_E_MALFORMED, 3},
    /* issue 14: physically absurd values, dates outside the supported
     * years, hexadecimal numbers, metadata that cannot be kept */
    {"range 1e41 m", HDR OK1 "2026-03-01T04:00:17Z,1e41,1,1\n", OBSFILE_E_RANGE, 3},
    {"range just above 1e9 m", HDR "2026-03-01T04:00:17Z,1000000000.000001,1,1\n",
     OBSFILE_E_RANGE, 2},
    {"year 9999", HDR OK1 "9999-03-01T04:00:17Z,1000,1,1\n", OBSFILE_E_TIME, 3},
    {"year 2101", HDR "2101-01-01T00:00:00Z,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"year 1971", HDR "1971-12-31T23:59:59Z,1000,1,1\n", OBSFILE_E_TIME, 2},
    {"hex range", HDR OK1 "2026-03-01T04:00:17Z,0x1p20,1,1\n", OBSFILE_E_NUMBER, 3},
    {"hex elevation", HDR "2026-03-01T04:00:17Z,1000,1,0x1.8p3\n", OBSFILE_E_NUMBER, 2},
    {"infinity spelt out", HDR "2026-03-01T04:00:17Z,infinity,1,1\n", OBSFILE_E_NONFINITE, 2},
    {"station twice", "# station: lat_deg=40 lon_deg=116 h_m=50\n# c\n"
     "# station: lat_deg=41 lon_deg=116 h_m=50\n" HDR OK1, OBSFILE_E_META, 3},
    {"key too long", "# a_key_of_forty_characters_is_one_too_long: 1\n" HDR OK1,
     OBSFILE_E_META, 1},
};

static void
test_bad_inputs(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *c = &bad_cases[i];
        obsfile_data d;
        obsfile_error err;
        char prefix[64];
        int st;
        obsfile_data_init(&d);
        st = obsfile_read_text(c->text, "bad.csv", NULL, &d, &err);
        if (st != -1 || err.kind != c->kind || err.line != c->line) {
            print_error("case '%s': want kind %s line %d, got status %d kind %s line %d: %s\n",
                        c->legend, obsfile_errkind_name(c->kind), c->line, st,
                        obsfile_errkind_name(err.kind), err.line, err.msg);
            fail();
        }
        /* the message names the file and the line */
        if (c->line > 0)
            snprintf(prefix, sizeof prefix, "bad.csv:%d: ", c->line);
        else
            snprintf(prefix, sizeof prefix, "bad.csv: ");
        assert_true(strncmp(err.msg, prefix, strlen(prefix)) == 0);
        assert_true(strlen(err.msg) > strlen(prefix) + 5);
        assert_null(d.obs);
        assert_int_equal((int)d.n, 0);
    }
}

/* the messages of the issue-14 refusals say what and where (both lines
 * for a repeated key) */
static void
expect_msg(const char *text, obsfile_errkind kind, int line, const char *what)
{
    obsfile_data d;
    obsfile_error err;
    obsfile_data_init(&d);
    assert_int_equal(obsfile_read_text(text, "m.csv", NULL, &d, &err), -1);
    if (err.kind != kind || err.line != line || !strstr(err.msg, what)) {
        print_error("want %s at line %d saying '%s', got %s line %d: %s\n",
                    obsfile_errkind_name(kind), line, what, obsfile_errkind_name(err.kind),
                    err.line, err.msg);
        fail();
    }
}

static void
test_bad_messages(void **state)
{
    (void)state;
    expect_msg(HDR "2026-03-01T04:00:17Z,1e41,1,1\n", OBSFILE_E_RANGE, 2, "above 1e+09 m");
    expect_msg(HDR "9999-03-01T04:00:17Z,1000,1,1\n", OBSFILE_E_TIME, 2,
               "year 9999 outside the supported 1972..2100");
    expect_msg(HDR "2026-03-01T04:00:17Z,0x1p20,1,1\n", OBSFILE_E_NUMBER, 2,
               "not a decimal number");
    {   /* a metadata number in hexadecimal is not a number (strtod reads it) */
        obsfile_meta m;
        double x = 0;
        obsfile_meta_init(&m);
        assert_int_equal(obsfile_meta_add(&m, "station", "lat_deg=0x28 lon_deg=1.16e2 h_m=5."), 0);
        assert_int_equal(obsfile_meta_number(&m, "station", "lat_deg", &x), -1);
        assert_int_equal(obsfile_meta_number(&m, "station", "lon_deg", &x), 0);
        assert_true(x == 116.0);
        assert_int_equal(obsfile_meta_number(&m, "station", "h_m", &x), 0);
        assert_true(x == 5.0);
    }
    expect_msg("# station: lat_deg=40 lon_deg=116 h_m=50\n# c\n"
               "# station: lat_deg=41 lon_deg=116 h_m=50\n" HDR OK1, OBSFILE_E_META, 3,
               "m.csv:3: metadata 'station' given twice (first at line 1)");
}

/* a station line too long to keep, or past the 128th entry, is refused at
 * its own line (it used to be dropped, then "no station line") */
static void
test_meta_limits(void **state)
{
    char *text = malloc(200 * 64 + 2048);
    size_t k;
    int i;
    (void)state;
    assert_non_null(text);
    k = (size_t)sprintf(text, "# station: lat_deg=40 lon_deg=116 h_m=50 ");
    memset(text + k, 'x', 600);
    strcpy(text + k + 600, "\n" HDR OK1);
    expect_msg(text, OBSFILE_E_META, 1, "value of 630 characters, at most 511");
    k = 0;
    for (i = 0; i < OBSFILE_MAX_META; i++)
        k += (size_t)sprintf(text + k, "# key%d: %d\n", i, i);
    sprintf(text + k, "# station: lat_deg=40 lon_deg=116 h_m=50\n" HDR OK1);
    expect_msg(text, OBSFILE_E_META, OBSFILE_MAX_META + 1, "station': more than 128 metadata");
    free(text);
}

/* a NUL byte ends a C string: fgets dropped the rest of its line */
static void
test_nul_byte(void **state)
{
    static const char text[] = HDR OK1 "2026-03-01T04:00:17Z,1000\0,1,1\n";
    FILE *f = tmpfile();
    obsfile_data d;
    obsfile_error err;
    (void)state;
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, sizeof text - 1, f), sizeof text - 1);
    rewind(f);
    obsfile_data_init(&d);
    assert_int_equal(obsfile_read_stream(f, "nul.csv", NULL, &d, &err), -1);
    fclose(f);
    if (err.kind != OBSFILE_E_MALFORMED || err.line != 3 || !strstr(err.msg, "column 26")) {
        print_error("want a NUL at 3:26, got %s line %d: %s\n", obsfile_errkind_name(err.kind),
                    err.line, err.msg);
        fail();
    }
}

/* the docs allow blank lines at the end: blanks and TABs included; the
 * largest range allowed, 1e9 m, and the first and last supported years */
static void
test_accepted_edges(void **state)
{
    static const char *const texts[] = {
        HDR OK1 "  \t \n",
        HDR OK1 " \r\n\t",
        HDR "1972-01-01T00:00:00Z,1000000000,0,0\n2100-12-31T23:59:59.999Z,0.5,1,1\n",
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        obsfile_data d;
        obsfile_error err;
        int st;
        obsfile_data_init(&d);
        st = obsfile_read_text(texts[i], "edge.csv", NULL, &d, &err);
        if (st < 0) /* 1: 2100 is past the leap-second table (a warning) */
            print_error("text %zu: %s\n", i, err.msg);
        assert_true(st >= 0);
        obsfile_free(&d);
    }
}

/* a line longer than the limit */
static void
test_long_line(void **state)
{
    size_t n = OBSFILE_LINE_MAX + 100;
    char *text = malloc(strlen(HDR) + n + 2);
    obsfile_data d;
    obsfile_error err;
    (void)state;
    assert_non_null(text);
    strcpy(text, HDR);
    memset(text + strlen(HDR), '1', n);
    text[strlen(HDR) + n] = '\0';
    obsfile_data_init(&d);
    assert_int_equal(obsfile_read_text(text, "long", NULL, &d, &err), -1);
    assert_int_equal(err.kind, OBSFILE_E_MALFORMED);
    assert_int_equal(err.line, 2);
    free(text);
}

/* the writer refuses records the reader would refuse, and writes nothing */
static void
test_writer_checks(void **state)
{
    sc_obs o[2];
    sc_epoch t0;
    char *text;
    int st;
    (void)state;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    make_obs(o, 2, t0);
    o[1].el_rad = 0.5 * SC_PI + 1e-6;      /* past the zenith */
    text = write_to_string(NULL, o, 2, &st);
    assert_int_equal(st, -1);
    assert_string_equal(text, "");
    free(text);
    make_obs(o, 2, t0);
    o[1].t = sc_time_add(o[0].t, 0.3e-9);  /* same tag at 1 ns */
    text = write_to_string(NULL, o, 2, &st);
    assert_int_equal(st, -1);
    free(text);
    make_obs(o, 2, t0);
    o[0].range_m = NAN;
    text = write_to_string(NULL, o, 2, &st);
    assert_int_equal(st, -1);
    free(text);
    make_obs(o, 2, t0);
    o[1].range_m = 1e41;                   /* above the readers' bound */
    text = write_to_string(NULL, o, 2, &st);
    assert_int_equal(st, -1);
    assert_string_equal(text, "");
    free(text);
    /* year 2300: its nanosecond count overflows int64 (UBSan) */
    assert_true(sc_time_from_iso(NULL, "2300-03-01T04:00:00Z", &t0) >= 0);
    make_obs(o, 2, t0);
    text = write_to_string(NULL, o, 2, &st);
    assert_int_equal(st, -1);
    assert_string_equal(text, "");
    free(text);
}

/* a file made by another program (Orekit, tests/data/REFERENCE-ORIGIN.md) */
static void
test_reference_file(void **state)
{
    obsfile_data d;
    obsfile_error err;
    sc_epoch t0;
    int st;
    (void)state;
    obsfile_data_init(&d);
    st = obsfile_read("data/independent-pass-40n116e-lighttime.csv", NULL, &d, &err);
    if (st < 0)
        print_error("%s\n", err.msg);
    assert_int_equal(st, 0);
    /* the generator's header: "samples: 7525", "first_t_s: 16.5" */
    assert_int_equal((int)d.n, 7525);
    assert_string_equal(obsfile_meta_get(&d.meta, "samples"), "7525");
    assert_int_equal(sc_time_from_iso(NULL, obsfile_meta_get(&d.meta, "T0_utc"), &t0), SC_OK);
    tu_close(sc_time_diff(d.obs[0].t, t0), 16.5, 1e-12, "first tag (s from T0)");
    tu_close(sc_time_diff(d.obs[d.n - 1].t, t0), 768.9, 1e-12, "last tag (s from T0)");
    tu_close(d.obs[0].range_m, 2779870.304225, 0.0, "first range (m)");
    obsfile_free(&d);
}

static void
test_leapfile(void **state)
{
    sc_leap_table lt;
    char msg[256];
    int use = -1;
    (void)state;
    /* tests/data/leap-seconds.list expires 2026-06-28 (MJD 61219) */
    assert_int_equal(leapfile_load("data/leap-seconds.list", 61000, &lt, &use, msg, sizeof msg),
                     LEAPFILE_OK);
    assert_int_equal(use, 1);
    assert_int_equal((int)lt.expiry_mjd, 61219);
    assert_string_equal(msg, "");
    assert_int_equal(leapfile_load("data/leap-seconds.list", 61300, &lt, &use, msg, sizeof msg),
                     LEAPFILE_EXPIRED);
    assert_int_equal(use, 1);
    assert_non_null(strstr(msg, "2026-06-28"));
    /* an explicit file that is not there is an error */
    assert_int_equal(leapfile_load("data/no-such-leap-file", 61000, &lt, &use, msg, sizeof msg),
                     LEAPFILE_ERROR);
    assert_int_equal(use, 0);
    assert_non_null(strstr(msg, "data/no-such-leap-file"));
    /* a file that is not a leap-second list */
    assert_int_equal(leapfile_load("data/geodetic_to_ecef.csv", 61000, &lt, &use, msg, sizeof msg),
                     LEAPFILE_ERROR);
    assert_int_equal(use, 0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_time_text),
        cmocka_unit_test(test_accepted_variants),
        cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_long_line),
        cmocka_unit_test(test_bad_messages),
        cmocka_unit_test(test_meta_limits),
        cmocka_unit_test(test_nul_byte),
        cmocka_unit_test(test_accepted_edges),
        cmocka_unit_test(test_writer_checks),
        cmocka_unit_test(test_reference_file),
        cmocka_unit_test(test_leapfile),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
