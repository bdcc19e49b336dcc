/*
 * test_io_tag.c - time tags (io/io_tag.c) and the ZDA timing-unit
 * driver (io/io_timing.c).
 *
 * Independent answers: the library's ISO-8601 parser (sc_time_from_iso, a
 * separate code path through the calendar) for every unit tag, including
 * the leap second at the end of 2016; POSIX times of known instants
 * (1483228800 = 2017-01-01T00:00:00Z, by the POSIX formula days*86400);
 * the checksum of the NMEA example sentence
 * "$GPZDA,201530.00,04,07,2002,00,00*60" (NMEA 0183 documentation,
 * checked by hand: XOR of the characters = 0x60).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "io_capture.h"
#include "io_frames.h"
#include "io_pipe.h"
#include "io_tag.h"
#include "io_timing.h"
#include "selfcal/status.h"

static void
expect_iso(io_tagger *tg, unsigned doy, uint32_t sod, uint32_t ns, const char *iso)
{
    sc_epoch got, want;
    assert_true(sc_time_from_iso(NULL, iso, &want) >= 0);
    assert_true(io_tag_unit(tg, doy, sod, ns, NULL, &got) >= 0);
    if (got.s != want.s || got.f != want.f)
        fprintf(stderr, "%s: got %lld + %.17g, want %lld + %.17g\n", iso, (long long)got.s, got.f,
                (long long)want.s, want.f);
    /* bit-identical: both put ns * 1e-9 into f, whole seconds into s */
    assert_true(got.s == want.s && got.f == want.f);
}

static void
test_unit_tags_vs_iso(void **state)
{
    io_tagger tg;
    (void)state;
    io_tagger_init(&tg, NULL, 2026);
    expect_iso(&tg, 60, 14416, 500000000, "2026-03-01T04:00:16.500Z");
    expect_iso(&tg, 60, 14416, 1, "2026-03-01T04:00:16.000000001Z");
    expect_iso(&tg, 1, 0, 0, "2026-01-01T00:00:00Z");
    /* the year carries on from the previous tag (test_year_rollover):
     * a tag of 31 December in a stream now at 1 January is the year
     * before, so this one starts a new tagger */
    io_tagger_init(&tg, NULL, 2026);
    expect_iso(&tg, 365, 86399, 999999999, "2026-12-31T23:59:59.999999999Z");
    io_tagger_init(&tg, NULL, 2016);
    expect_iso(&tg, 366, 86399, 0, "2016-12-31T23:59:59Z");
    expect_iso(&tg, 366, 86400, 500000000, "2016-12-31T23:59:60.5Z");
    io_tagger_init(&tg, NULL, 2024);
    expect_iso(&tg, 366, 3600, 0, "2024-12-31T01:00:00Z");
    io_tagger_init(&tg, NULL, 2024);
    expect_iso(&tg, 60, 0, 0, "2024-02-29T00:00:00Z");
}

static void
test_unit_tags_refused(void **state)
{
    io_tagger tg;
    sc_epoch t;
    (void)state;
    io_tagger_init(&tg, NULL, 2026);
    assert_int_equal(io_tag_unit(&tg, 366, 0, 0, NULL, &t), SC_EINVAL);   /* common year */
    assert_int_equal(io_tag_unit(&tg, 60, 86400, 0, NULL, &t), SC_EINVAL); /* no leap second */
    assert_int_equal(io_tag_unit(&tg, 0, 0, 0, NULL, &t), SC_EINVAL);
    assert_int_equal(io_tag_unit(&tg, 60, 0, 1000000000u, NULL, &t), SC_EINVAL);
    io_tagger_init(&tg, NULL, 0);
    assert_int_equal(io_tag_unit(&tg, 60, 0, 0, NULL, &t), SC_EINVAL); /* year from host, no host */
}

/* a fixed year is the first tag's; a pass across 1 January keeps both
 * halves: day 1 after day 365 is the next year's (and after day 366 of a
 * leap year), a late day-365 tag after day 1 the year before; the tags
 * run on second by second across midnight */
static void
test_year_rollover(void **state)
{
    io_tagger tg;
    sc_epoch t, prev;
    uint32_t k;
    (void)state;
    io_tagger_init(&tg, NULL, 2026);
    expect_iso(&tg, 365, 86390, 0, "2026-12-31T23:59:50Z");
    expect_iso(&tg, 1, 10, 0, "2027-01-01T00:00:10Z");
    expect_iso(&tg, 365, 86399, 500000000, "2026-12-31T23:59:59.5Z"); /* a straggler */
    expect_iso(&tg, 2, 0, 0, "2027-01-02T00:00:00Z");
    expect_iso(&tg, 150, 0, 0, "2027-05-30T00:00:00Z"); /* and the year stays */
    io_tagger_init(&tg, NULL, 2028);
    expect_iso(&tg, 366, 86399, 0, "2028-12-31T23:59:59Z");
    expect_iso(&tg, 1, 0, 0, "2029-01-01T00:00:00Z");
    /* 20 minutes across midnight, one tag a second: each 1 s after the last */
    io_tagger_init(&tg, NULL, 2026);
    for (k = 0; k < 1200; k++) {
        uint32_t s = (86400 - 600 + k) % 86400;
        assert_true(io_tag_unit(&tg, k < 600 ? 365 : 1, s, 0, NULL, &t) >= 0);
        if (k > 0 && sc_time_diff(t, prev) != 1.0)
            fprintf(stderr, "tag %u: %.9f s after the last\n", k, sc_time_diff(t, prev));
        assert_true(k == 0 || sc_time_diff(t, prev) == 1.0);
        prev = t;
    }
}

/* day 366 of a common year is no day: refused, with a fixed or a derived
 * year, and the year of the next tag is still the previous tag's */
static void
test_day_366_refused(void **state)
{
    io_tagger tg;
    sc_epoch t;
    io_stamp h = {1814400000, 0}; /* 2027-07-01T00:00:00Z */
    (void)state;
    io_tagger_init(&tg, NULL, 2026);
    expect_iso(&tg, 365, 86000, 0, "2026-12-31T23:53:20Z");
    assert_int_equal(io_tag_unit(&tg, 366, 100, 0, NULL, &t), SC_EINVAL);
    expect_iso(&tg, 1, 100, 0, "2027-01-01T00:01:40Z");
    /* mid-2027: the next day 366 (2028) is more than half a year away */
    io_tagger_init(&tg, NULL, 2027);
    expect_iso(&tg, 182, 0, 0, "2027-07-01T00:00:00Z");
    assert_int_equal(io_tag_unit(&tg, 366, 0, 0, NULL, &t), SC_EINVAL);
    io_tagger_init(&tg, NULL, 0);
    assert_int_equal(io_tag_unit(&tg, 366, 0, 0, &h, &t), SC_EINVAL);
}

/* ------------------------------------------------------------------------ */
/* the pipe's tag rules: an impossible tag or one far from the host
 * receive time refuses its sample (it is never given the host's tag) */

static unsigned long n_records;

static void
count_record(void *ctx, const io_record *r)
{
    (void)ctx;
    (void)r;
    n_records++;
}

/* an ANGLES and a RANGE frame tagged doy/sod, received at host */
static void
send_pair(io_pipe *p, unsigned doy, uint32_t sod, uint32_t ns, io_stamp host)
{
    io_frame f;
    uint8_t b[IO_FRAME_MAX];
    int k, len;
    for (k = 0; k < 2; k++) {
        memset(&f, 0, sizeof f);
        f.type = k ? IO_FT_RANGE : IO_FT_ANGLES;
        f.status = IO_ST_TIME_VALID | IO_ST_DATA_VALID | IO_ST_LOCK | IO_MODE_AUTOTRACK;
        f.doy = (uint16_t)doy;
        f.sod = sod;
        f.ns = ns;
        f.v[0] = k ? 2000000000000LL : 100000000000000LL; /* 2e6 m; 100 deg */
        f.v[1] = 30000000000000LL;                        /* 30 deg */
        len = io_frame_encode(&f, b, sizeof b);
        assert_true(len > 0);
        io_pipe_input(p, 1, IO_REC_RX, b, (size_t)len, &host);
    }
}

/* 10 Hz from 2027-07-01T00:00:00Z, received when tagged; at sample 50 a
 * pair tagged day 366 (2027 is a common year) and one two days ahead */
static void
run_pipe(io_pipe *p, const io_config *c)
{
    io_stamp h = {1814400000, 0};
    int i;
    n_records = 0;
    assert_int_equal(io_pipe_init(p, c, NULL, count_record, NULL), 0);
    for (i = 0; i < 100; i++) {
        h.sec = 1814400000 + i / 10;
        h.nsec = (i % 10) * 100000000;
        if (i == 50) {
            send_pair(p, 366, (uint32_t)(i / 10), (uint32_t)h.nsec, h);
            send_pair(p, 184, (uint32_t)(i / 10), (uint32_t)h.nsec, h);
        }
        send_pair(p, 182, (uint32_t)(i / 10), (uint32_t)h.nsec, h);
    }
    io_pipe_finish(p);
}

static void
test_pipe_tag_rules(void **state)
{
    static io_config c;
    static io_pipe p;
    char err[200];
    (void)state;
    io_config_init(&c);
    assert_int_equal(io_config_line(&c, "unit.u.id = 1", err, sizeof err), 0);
    assert_int_equal(io_config_line(&c, "unit.u.port = tcp:127.0.0.1:9", err, sizeof err), 0);
    assert_int_equal(io_config_finish(&c, err, sizeof err), 0);
    /* year 0: the host bound is a day (auto) */
    run_pipe(&p, &c);
    assert_int_equal(p.unit[0].st.tag_errors, 2);
    assert_int_equal(p.unit[0].st.tag_far_host, 2);
    assert_int_equal(p.unit[0].st.host_tags, 0);
    assert_int_equal(p.merge.st.tag_refused, 0);
    assert_int_equal(n_records, 100);
    /* a fixed year: no host bound (auto); the far pair is refused by the
     * merge's guard, as in a replay */
    assert_int_equal(io_config_line(&c, "year = 2027", err, sizeof err), 0);
    run_pipe(&p, &c);
    assert_int_equal(p.unit[0].st.tag_errors, 2);
    assert_int_equal(p.unit[0].st.tag_far_host, 0);
    assert_int_equal(p.merge.st.tag_refused, 2);
    assert_int_equal(n_records, 100);
    /* an explicit bound of 1 h with a fixed year */
    assert_int_equal(io_config_line(&c, "tag.max_host_offset_s = 3600", err, sizeof err), 0);
    run_pipe(&p, &c);
    assert_int_equal(p.unit[0].st.tag_far_host, 2);
    assert_int_equal(n_records, 100);
}

/* year 0: the year that puts the tag nearest the host clock */
static void
test_year_from_host(void **state)
{
    io_tagger tg;
    sc_epoch t, want;
    io_stamp h = {1798761599, 0}; /* 2026-12-31T23:59:59Z */
    (void)state;
    io_tagger_init(&tg, NULL, 0);
    assert_true(io_tag_unit(&tg, 1, 10, 0, &h, &t) >= 0);
    assert_true(sc_time_from_iso(NULL, "2027-01-01T00:00:10Z", &want) >= 0);
    assert_true(t.s == want.s);
    h.sec = 1798761600 + 3600; /* 2027-01-01T01:00:00Z */
    assert_true(io_tag_unit(&tg, 365, 86000, 0, &h, &t) >= 0);
    assert_true(sc_time_from_iso(NULL, "2026-12-31T23:53:20Z", &want) >= 0);
    assert_true(t.s == want.s);
}

static void
test_host_tags(void **state)
{
    io_tagger tg;
    sc_epoch t, want;
    io_stamp h = {1483228800, 0};
    (void)state;
    io_tagger_init(&tg, NULL, 0);
    assert_true(io_tag_host(&tg, &h, 0.0, &t) >= 0);
    assert_true(sc_time_from_iso(NULL, "2017-01-01T00:00:00Z", &want) >= 0);
    assert_true(t.s == want.s && t.f == 0.0);
    h.sec = 1483228799;
    h.nsec = 500000000;
    assert_true(io_tag_host(&tg, &h, 0.0, &t) >= 0);
    assert_true(sc_time_from_iso(NULL, "2016-12-31T23:59:59.5Z", &want) >= 0);
    assert_true(t.s == want.s && t.f == want.f);
    /* minus a latency of 12.5 ms; the difference of epochs is a duration
     * (1e-12 s: double rounding of a 0.5 s fraction, far below a ns) */
    assert_true(io_tag_host(&tg, &h, 0.0125, &t) >= 0);
    tu_close(sc_time_diff(t, want), -0.0125, 1e-12, "host tag minus latency");
    h.nsec = 1000000000;
    assert_int_equal(io_tag_host(&tg, &h, 0.0, &t), SC_EINVAL);
}

/* ------------------------------------------------------------------------ */
/* ZDA */

static void
feed(io_timing *t, const char *s, int64_t sec, int32_t nsec)
{
    io_stamp rx = {sec, nsec};
    io_timing_feed(t, (const uint8_t *)s, strlen(s), &rx);
}

static void
test_zda_format(void **state)
{
    char b[64];
    (void)state;
    assert_int_equal(io_zda_format(b, sizeof b, 2002, 7, 4, 20, 15, 30, 0), 38);
    assert_string_equal(b, "$GPZDA,201530.00,04,07,2002,00,00*60\r\n");
}

/* 2026-03-01T04:00:16Z is POSIX 1772337616 */
static void
test_zda_offset_and_flags(void **state)
{
    io_timing t;
    io_timing_config c;
    io_stamp now;
    double off;
    char b[64];
    int i;
    (void)state;
    io_timing_defaults(&c);
    c.latency_s = 0.050;
    io_timing_init(&t, &c, NULL);
    now.sec = 1772337616;
    now.nsec = 0;
    assert_true(io_timing_status(&t, &now, NULL) & IO_TS_NEVER);
    /* sentences arriving 53 ms after each second: host 3 ms ahead */
    for (i = 0; i < 10; i++) {
        io_zda_format(b, sizeof b, 2026, 3, 1, 4, 0, 16 + i, 0);
        feed(&t, b, 1772337616 + i, 53000000);
    }
    assert_int_equal(t.st.messages, 10);
    now.sec = 1772337626;
    assert_int_equal(io_timing_status(&t, &now, &off), 0);
    /* 1e-9 s: ns stamps and double differences of epochs */
    tu_close(off, 0.003, 1e-9, "host clock offset");
    /* silence for more than 3 s: lost */
    now.sec = 1772337630;
    assert_true(io_timing_status(&t, &now, NULL) & IO_TS_LOST);
    /* a host clock 1 h off: a jump, then a large offset */
    io_zda_format(b, sizeof b, 2026, 3, 1, 4, 0, 30, 0);
    feed(&t, b, 1772337630 + 3600, 50000000);
    now.sec = 1772337630 + 3600;
    assert_int_equal(io_timing_status(&t, &now, &off), IO_TS_JUMPED | IO_TS_OFFSET);
    tu_close(off, 3600.0, 1e-9, "offset after the jump");
    assert_int_equal(t.st.jumps, 1);
}

static void
test_zda_bad_sentences(void **state)
{
    io_timing t;
    (void)state;
    io_timing_init(&t, NULL, NULL);
    feed(&t, "$GPZDA,201530.00,04,07,2002,00,00*61\r\n", 1025813730, 0);   /* checksum */
    feed(&t, "$GPRMC,201530.00,A,4807.038,N,01131.000,E,,,040702,,*35\r\n", 1025813730, 0);
    feed(&t, "$GPZDA,2015", 1025813730, 0);                                /* cut short */
    feed(&t, "$GPZDA,201530.00,04,07,2002,00,00*60\r\n", 1025813730, 0);   /* good */
    feed(&t, "$GPZDA,251530.00,04,07,2002,00,00*", 1025813730, 0);
    {
        /* hour 25 with a correct checksum: a bad field */
        char b[64];
        unsigned x = 0;
        const char *s = "GPZDA,251530.00,04,07,2002,00,00";
        size_t i;
        for (i = 0; s[i]; i++)
            x ^= (unsigned char)s[i];
        snprintf(b, sizeof b, "%02X\r\n", x);
        feed(&t, b, 1025813730, 0);
    }
    assert_int_equal(t.st.messages, 1);
    assert_int_equal(t.st.bad_checksum, 1);
    assert_int_equal(t.st.not_zda, 1); /* the RMC, checksum 0x35 right */
    assert_int_equal(t.st.too_long, 1);
    assert_int_equal(t.st.bad_fields, 1);
    /* 2002-07-04T20:15:30Z = POSIX 1025813730: offset 0 */
    tu_close(t.offset_s, 0.0, 1e-9, "offset of the good sentence");
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unit_tags_vs_iso),
        cmocka_unit_test(test_unit_tags_refused),
        cmocka_unit_test(test_year_from_host),
        cmocka_unit_test(test_year_rollover),
        cmocka_unit_test(test_day_366_refused),
        cmocka_unit_test(test_pipe_tag_rules),
        cmocka_unit_test(test_host_tags),
        cmocka_unit_test(test_zda_format),
        cmocka_unit_test(test_zda_offset_and_flags),
        cmocka_unit_test(test_zda_bad_sentences),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
