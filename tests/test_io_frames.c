/*
 * test_io_frames.c - wire frames and the frame lexer (io/io_frames.c).
 *
 * Independent answers: the published check values of CRC-16/CCITT-FALSE
 * and CRC-32 (Greg Cook's CRC catalogue: 0x29B1, 0xCBF43926) and a
 * bit-by-bit CRC-16 written here from the polynomial; a frame laid out by
 * hand from the byte table in docs/wire-protocols.md; and, for the lexer,
 * a table of {legend, stream, expected counters} whose expectations follow
 * from the lexing rules by counting bytes (written out per case).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "io_crc.h"
#include "io_frames.h"

/* CRC-16/CCITT-FALSE bit by bit, from the polynomial (not the table) */
static uint16_t
crc16_bitwise(const uint8_t *p, size_t n)
{
    uint16_t c = 0xFFFF;
    size_t i;
    int b;
    for (i = 0; i < n; i++) {
        c ^= (uint16_t)(p[i] << 8);
        for (b = 0; b < 8; b++)
            c = (uint16_t)(c & 0x8000 ? (c << 1) ^ 0x1021 : c << 1);
    }
    return c;
}

static void
test_crc_check_values(void **state)
{
    const uint8_t *s = (const uint8_t *)"123456789";
    uint8_t buf[300];
    int i;
    (void)state;
    assert_int_equal(io_crc16(s, 9), 0x29B1);
    assert_int_equal(io_crc32(s, 9), 0xCBF43926u);
    /* continuation equals one pass */
    assert_int_equal(io_crc32_update(io_crc32(s, 4), s + 4, 5), 0xCBF43926u);
    assert_int_equal(io_crc16_update(io_crc16(s, 4), s + 4, 5), 0x29B1);
    for (i = 0; i < 300; i++)
        buf[i] = (uint8_t)(i * 37 + 11);
    assert_int_equal(io_crc16(buf, 300), crc16_bitwise(buf, 300));
}

/* an ANGLES frame laid out by hand from the table */
static void
test_angles_layout(void **state)
{
    static const uint8_t want_head[44] = {
        0xEB, 0x90, 46, 0x01,           /* sync, LEN, TYPE */
        0x12, 0x34,                     /* COUNTER 0x1234 */
        0x00, 0x3C,                     /* DOY 60 */
        0x00, 0x00, 0x38, 0x50,         /* SOD 14416 = 04:00:16 */
        0x1D, 0xCD, 0x65, 0x00,         /* NS 500000000 */
        0x00, 0x7A,                     /* STATUS autotrack|lock|time|rate|valid */
        0x07, 0x01,                     /* TARGET 7, UNIT 1 */
        /* az 158.764680205042 deg = 158764680205042 pdeg = 0x00009065485DD2F2 */
        0x00, 0x00, 0x90, 0x65, 0x48, 0x5D, 0xD2, 0xF2,
        /* el -3.5 deg = -3500000000000 pdeg: two's complement */
        0xFF, 0xFF, 0xFC, 0xD1, 0x17, 0xBE, 0x48, 0x00,
        0x00, 0x00, 0x30, 0x39,         /* az rate 12345 udeg/s */
        0xFF, 0xFF, 0xFF, 0xFF};        /* el rate -1 udeg/s */
    io_frame f, g;
    uint8_t b[IO_FRAME_MAX];
    uint16_t crc;
    (void)state;
    memset(&f, 0, sizeof f);
    f.type = IO_FT_ANGLES;
    f.counter = 0x1234;
    f.doy = 60;
    f.sod = 14416;
    f.ns = 500000000;
    f.status = IO_MODE_AUTOTRACK | IO_ST_LOCK | IO_ST_TIME_VALID | IO_ST_RATE_VALID | IO_ST_DATA_VALID;
    f.target = 7;
    f.unit = 1;
    f.v[0] = 158764680205042LL;
    f.v[1] = -3500000000000LL;
    f.rate[0] = 12345;
    f.rate[1] = -1;
    assert_int_equal(io_frame_encode(&f, b, sizeof b), 46);
    assert_memory_equal(b, want_head, 44);
    crc = crc16_bitwise(want_head, 44);
    assert_int_equal(b[44], crc >> 8);
    assert_int_equal(b[45], crc & 0xFF);
    assert_int_equal(io_frame_decode(b, 46, &g), IO_FR_OK);
    assert_memory_equal(&f, &g, sizeof f);
}

static void
test_range_and_zero_layout(void **state)
{
    /* range 2780002.049539 m = 2780002049539 um = 0x00000287_4508DE03 */
    static const uint8_t want_payload[12] = {0x00, 0x00, 0x02, 0x87, 0x45, 0x08, 0xDE, 0x03,
                                             0xFF, 0xFE, 0x1D, 0xC0}; /* rate -123456 */
    io_frame f, g;
    uint8_t b[IO_FRAME_MAX];
    (void)state;
    memset(&f, 0, sizeof f);
    f.type = IO_FT_RANGE;
    f.v[0] = 2780002049539LL;
    f.rate[0] = -123456;
    assert_int_equal(io_frame_encode(&f, b, sizeof b), 34);
    assert_int_equal(b[2], 34);
    assert_int_equal(b[3], 0x02);
    assert_memory_equal(b + 20, want_payload, 12);
    assert_int_equal(io_frame_decode(b, 34, &g), IO_FR_OK);
    assert_true(g.v[0] == f.v[0] && g.rate[0] == f.rate[0]);
    /* zero set: three i64, query: header only */
    f.type = IO_FT_ZERO_SET;
    f.v[0] = -210000000;          /* -210 m */
    f.v[1] = -11000000000LL;      /* -0.011 deg */
    f.v[2] = 21000000000LL;
    assert_int_equal(io_frame_encode(&f, b, sizeof b), 46);
    assert_int_equal(io_frame_decode(b, 46, &g), IO_FR_OK);
    assert_true(g.v[0] == f.v[0] && g.v[1] == f.v[1] && g.v[2] == f.v[2]);
    f.type = IO_FT_ZERO_QUERY;
    assert_int_equal(io_frame_encode(&f, b, sizeof b), 22);
    assert_int_equal(io_frame_encode(&f, b, 21), -1);
    f.type = 0x55;
    assert_int_equal(io_frame_encode(&f, b, sizeof b), -1);
}

/* a field out of its range, with a good CRC: refused as a bad field */
static void
test_field_ranges(void **state)
{
    struct { const char *legend; int type, field; int64_t v; int ok; } t[] = {
        {"doy 366", IO_FT_ANGLES, 0, 366, 1},
        {"doy 367", IO_FT_ANGLES, 0, 367, 0},
        {"sod 86400 (leap second)", IO_FT_ANGLES, 1, 86400, 1},
        {"sod 86401", IO_FT_ANGLES, 1, 86401, 0},
        {"ns 999999999", IO_FT_ANGLES, 2, 999999999, 1},
        {"ns 1e9", IO_FT_ANGLES, 2, 1000000000, 0},
        {"az 0", IO_FT_ANGLES, 3, 0, 1},
        {"az 360 deg", IO_FT_ANGLES, 3, 360000000000000LL, 0},
        {"az -1", IO_FT_ANGLES, 3, -1, 0},
        {"el +90 deg", IO_FT_ANGLES, 4, 90000000000000LL, 1},
        {"el -90.000000000001", IO_FT_ANGLES, 4, -90000000000001LL, 0},
        {"range -1 um", IO_FT_RANGE, 3, -1, 0},
        {"range 1e8 m", IO_FT_RANGE, 3, 100000000000000LL, 0},
        {"range 99999999.999999 m", IO_FT_RANGE, 3, 99999999999999LL, 1},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof t / sizeof t[0]; i++) {
        io_frame f, g;
        uint8_t b[IO_FRAME_MAX];
        int len, r;
        memset(&f, 0, sizeof f);
        f.type = (uint8_t)t[i].type;
        f.doy = 1;
        f.status = IO_ST_TIME_VALID;
        if (t[i].field == 0) f.doy = (uint16_t)t[i].v;
        if (t[i].field == 1) f.sod = (uint32_t)t[i].v;
        if (t[i].field == 2) f.ns = (uint32_t)t[i].v;
        if (t[i].field == 3) f.v[0] = t[i].v;
        if (t[i].field == 4) f.v[1] = t[i].v;
        len = io_frame_encode(&f, b, sizeof b);
        r = io_frame_decode(b, (size_t)len, &g);
        if (r != (t[i].ok ? IO_FR_OK : IO_FR_BAD_FIELD))
            fprintf(stderr, "case '%s': got %d\n", t[i].legend, r);
        assert_int_equal(r, t[i].ok ? IO_FR_OK : IO_FR_BAD_FIELD);
    }
}

/* ------------------------------------------------------------------------ */
/* the lexer table */

#define MAXOUT 16

typedef struct {
    io_frame got[MAXOUT];
    int n;
} sink;

static void
collect(void *ctx, const io_frame *f)
{
    sink *s = ctx;
    if (s->n < MAXOUT)
        s->got[s->n] = *f;
    s->n++;
}

/* a good frame k whose bytes hold no 0xEB (so that every garbage count in
 * the table is exact: a rejected candidate's bytes are re-lexed one by one
 * and none of them can start a new candidate) */
static int
frame_bytes(int k, int type, uint8_t *b, io_frame *fo)
{
    io_frame f;
    int len, i, c;
    for (c = 0;; c++) {
        memset(&f, 0, sizeof f);
        f.type = (uint8_t)type;
        f.counter = (uint16_t)(100 * k + c);
        f.doy = 60;
        f.sod = (uint32_t)(14416 + k);
        f.ns = 100000000u * (uint32_t)(k % 10) + 1000u * (uint32_t)c;
        f.status = 0x7A;
        f.target = 1;
        f.unit = 1;
        f.v[0] = type == IO_FT_ANGLES ? 158764680205042LL + k : 2780002049539LL + k;
        f.v[1] = 3798455538301LL;
        len = io_frame_encode(&f, b, IO_FRAME_MAX);
        for (i = 1; i < len && b[i] != 0xEB; i++)
            ;
        if (i == len)
            break;
    }
    if (fo)
        *fo = f;
    return len;
}

/* a frame with a good CRC after its fields were changed */
static int
reseal(uint8_t *b, int len)
{
    uint16_t c = crc16_bitwise(b, (size_t)(len - 2));
    b[len - 2] = (uint8_t)(c >> 8);
    b[len - 1] = (uint8_t)c;
    return len;
}

typedef struct {
    const char *legend;
    uint8_t bytes[512];
    size_t n;
    int flush;                    /* io_lexer_flush at the end */
    int frames;                   /* good frames expected */
    io_lexer_stats want;          /* counters expected (bytes, frames set by the runner) */
} lex_case;

static void
add(lex_case *c, const uint8_t *p, size_t n)
{
    memcpy(c->bytes + c->n, p, n);
    c->n += n;
}

static void
add_frame(lex_case *c, int k, int type)
{
    uint8_t b[IO_FRAME_MAX];
    add(c, b, (size_t)frame_bytes(k, type, b, NULL));
}

static int
build_cases(lex_case *t)
{
    static const uint8_t junk[7] = {0x00, 0x90, 0x11, 0xFF, 0x90, 0x42, 0x0D};
    uint8_t b[IO_FRAME_MAX];
    int n = 0, len;

    t[n].legend = "one angles frame";
    add_frame(&t[n], 1, IO_FT_ANGLES);
    t[n].frames = 1;
    n++;

    t[n].legend = "back-to-back angles, range, angles";
    add_frame(&t[n], 1, IO_FT_ANGLES);
    add_frame(&t[n], 2, IO_FT_RANGE);
    add_frame(&t[n], 3, IO_FT_ANGLES);
    t[n].frames = 3;
    n++;

    t[n].legend = "7 bytes of garbage, then a frame";
    add(&t[n], junk, 7);
    add_frame(&t[n], 1, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.garbage = 7;
    n++;

    t[n].legend = "EB EB 90...: the second EB starts the frame";
    b[0] = 0xEB;
    add(&t[n], b, 1);
    add_frame(&t[n], 1, IO_FT_RANGE);
    t[n].frames = 1;
    t[n].want.garbage = 1;
    n++;

    t[n].legend = "bad CRC, then a good frame";
    len = frame_bytes(1, IO_FT_ANGLES, b, NULL);
    b[len - 1] ^= 0x40;
    add(&t[n], b, (size_t)len);
    add_frame(&t[n], 2, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.bad_crc = 1;
    t[n].want.garbage = 46; /* the dropped EB + 45 re-lexed bytes, none EB */
    n++;

    t[n].legend = "frame cut after 20 bytes by the next frame";
    len = frame_bytes(1, IO_FT_ANGLES, b, NULL);
    add(&t[n], b, 20);
    add_frame(&t[n], 2, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.truncated = 1;
    t[n].want.garbage = 20; /* the cut frame's 20 bytes */
    n++;

    t[n].legend = "range frame cut after 3 bytes (LEN read) by an angles frame";
    len = frame_bytes(1, IO_FT_RANGE, b, NULL);
    add(&t[n], b, 3);
    add_frame(&t[n], 2, IO_FT_ANGLES);
    add_frame(&t[n], 3, IO_FT_RANGE);
    t[n].frames = 2;
    t[n].want.truncated = 1;
    t[n].want.garbage = 3;
    n++;

    t[n].legend = "oversized LEN 0xFF";
    b[0] = 0xEB; b[1] = 0x90; b[2] = 0xFF;
    add(&t[n], b, 3);
    add_frame(&t[n], 1, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.too_long = 1;
    t[n].want.garbage = 3;
    n++;

    t[n].legend = "LEN 65, one above the maximum";
    b[0] = 0xEB; b[1] = 0x90; b[2] = 65;
    add(&t[n], b, 3);
    add_frame(&t[n], 1, IO_FT_RANGE);
    t[n].frames = 1;
    t[n].want.too_long = 1;
    t[n].want.garbage = 3;
    n++;

    t[n].legend = "undersized LEN 5";
    b[0] = 0xEB; b[1] = 0x90; b[2] = 5;
    add(&t[n], b, 3);
    add_frame(&t[n], 1, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.too_short = 1;
    t[n].want.garbage = 3;
    n++;

    t[n].legend = "angles type with the range LEN, good CRC";
    len = frame_bytes(1, IO_FT_RANGE, b, NULL);
    b[3] = IO_FT_ANGLES;
    reseal(b, len);
    add(&t[n], b, (size_t)len);
    add_frame(&t[n], 2, IO_FT_RANGE);
    t[n].frames = 1;
    t[n].want.bad_length = 1;
    t[n].want.garbage = 34;
    n++;

    t[n].legend = "unknown type 0x7F, good CRC: skipped whole";
    len = frame_bytes(1, IO_FT_ZERO_QUERY, b, NULL);
    b[3] = 0x7F;
    reseal(b, len);
    add(&t[n], b, (size_t)len);
    add_frame(&t[n], 2, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.bad_type = 1;
    n++;

    t[n].legend = "day of year 400, good CRC";
    len = frame_bytes(1, IO_FT_ANGLES, b, NULL);
    b[6] = 0x01; b[7] = 0x90;
    reseal(b, len);
    add(&t[n], b, (size_t)len);
    add_frame(&t[n], 2, IO_FT_ANGLES);
    t[n].frames = 1;
    t[n].want.bad_field = 1;
    t[n].want.garbage = 46;
    n++;

    t[n].legend = "stream ends inside a frame (flush)";
    add_frame(&t[n], 1, IO_FT_ANGLES);
    len = frame_bytes(2, IO_FT_ANGLES, b, NULL);
    add(&t[n], b, 30);
    t[n].flush = 1;
    t[n].frames = 1;
    t[n].want.truncated = 1;
    n++;

    t[n].legend = "garbage, bad CRC, cut frame, oversize, good frame";
    add(&t[n], junk, 5);
    len = frame_bytes(1, IO_FT_RANGE, b, NULL);
    b[25] ^= 0x01;
    add(&t[n], b, (size_t)len);
    len = frame_bytes(2, IO_FT_ANGLES, b, NULL);
    add(&t[n], b, 11);
    add_frame(&t[n], 3, IO_FT_RANGE);
    b[0] = 0xEB; b[1] = 0x90; b[2] = 200;
    add(&t[n], b, 3);
    add_frame(&t[n], 4, IO_FT_ANGLES);
    t[n].frames = 2;
    t[n].want.bad_crc = 1;
    t[n].want.truncated = 1;
    t[n].want.too_long = 1;
    t[n].want.garbage = 5 + 34 + 11 + 3;
    n++;
    return n;
}

static void
check_stats(const char *legend, const char *how, const io_lexer_stats *got,
            const io_lexer_stats *want)
{
    if (memcmp(got, want, sizeof *got) != 0) {
        fprintf(stderr, "case '%s' (%s):\n  want bytes %lu frames %lu garbage %lu crc %lu trunc %lu"
                " long %lu short %lu len %lu type %lu field %lu\n   got bytes %lu frames %lu "
                "garbage %lu crc %lu trunc %lu long %lu short %lu len %lu type %lu field %lu\n",
                legend, how, want->bytes, want->frames, want->garbage, want->bad_crc,
                want->truncated, want->too_long, want->too_short, want->bad_length,
                want->bad_type, want->bad_field, got->bytes, got->frames, got->garbage,
                got->bad_crc, got->truncated, got->too_long, got->too_short, got->bad_length,
                got->bad_type, got->bad_field);
        fail();
    }
}

/* feed in two chunks split at `split` (0 = whole) */
static void
run_case(const lex_case *c, size_t split, sink *out, io_lexer_stats *st)
{
    io_lexer lx;
    memset(out, 0, sizeof *out);
    io_lexer_init(&lx, collect, out);
    io_lexer_feed(&lx, c->bytes, split);
    io_lexer_feed(&lx, c->bytes + split, c->n - split);
    if (c->flush)
        io_lexer_flush(&lx);
    *st = lx.st;
}

static void
test_lexer_table(void **state)
{
    static lex_case t[32];
    int n, i;
    size_t split;
    (void)state;
    memset(t, 0, sizeof t);
    n = build_cases(t);
    for (i = 0; i < n; i++) {
        sink whole, part;
        io_lexer_stats st, st2;
        t[i].want.bytes = t[i].n;
        t[i].want.frames = (unsigned long)t[i].frames;
        run_case(&t[i], 0, &whole, &st);
        check_stats(t[i].legend, "whole", &st, &t[i].want);
        assert_int_equal(whole.n, t[i].frames);
        /* every split point gives the same frames and counters */
        for (split = 1; split < t[i].n; split++) {
            run_case(&t[i], split, &part, &st2);
            check_stats(t[i].legend, "split", &st2, &t[i].want);
            assert_int_equal(part.n, whole.n);
            assert_memory_equal(part.got, whole.got, (size_t)whole.n * sizeof whole.got[0]);
        }
    }
}

/* the frames that come out are the frames that went in */
static void
test_lexer_delivers_content(void **state)
{
    io_frame want[3], got_first;
    uint8_t b[3 * IO_FRAME_MAX];
    size_t n = 0;
    sink s;
    io_lexer lx;
    (void)state;
    n += (size_t)frame_bytes(1, IO_FT_ANGLES, b + n, &want[0]);
    n += (size_t)frame_bytes(2, IO_FT_RANGE, b + n, &want[1]);
    n += (size_t)frame_bytes(3, IO_FT_ANGLES, b + n, &want[2]);
    memset(&s, 0, sizeof s);
    io_lexer_init(&lx, collect, &s);
    io_lexer_feed(&lx, b, n);
    assert_int_equal(s.n, 3);
    got_first = s.got[0];
    assert_memory_equal(&got_first, &want[0], sizeof want[0]);
    /* a range frame carries v[0] and rate[0] only */
    want[1].v[1] = 0;
    assert_memory_equal(&s.got[1], &want[1], sizeof want[1]);
    assert_memory_equal(&s.got[2], &want[2], sizeof want[2]);
}

/* random garbage between good frames, random read sizes: every frame found
 * (the garbage holds no EB 90 sync pair, so it cannot hide one) */
static void
test_lexer_random_chunks(void **state)
{
    static uint8_t buf[200000];
    unsigned long rng = 12345;
    size_t n = 0, pos = 0;
    int k, nf = 0;
    sink s;
    io_lexer lx;
    (void)state;
    for (k = 0; k < 1500; k++) {
        int g, j;
        rng = rng * 6364136223846793005UL + 1442695040888963407UL;
        g = (int)(rng >> 60);
        for (j = 0; j < g; j++) {
            rng = rng * 6364136223846793005UL + 1442695040888963407UL;
            buf[n++] = (uint8_t)((rng >> 33) % 0xEA); /* < 0xEA: never EB */
        }
        n += (size_t)frame_bytes(k % 50, k % 3 ? IO_FT_ANGLES : IO_FT_RANGE, buf + n, NULL);
        nf++;
    }
    memset(&s, 0, sizeof s);
    io_lexer_init(&lx, collect, &s);
    while (pos < n) {
        size_t c;
        rng = rng * 6364136223846793005UL + 1442695040888963407UL;
        c = 1 + (size_t)(rng >> 58);
        if (c > n - pos)
            c = n - pos;
        io_lexer_feed(&lx, buf + pos, c);
        pos += c;
    }
    assert_int_equal(s.n, nf);
    assert_int_equal(lx.st.bad_crc + lx.st.truncated + lx.st.too_long + lx.st.too_short, 0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_check_values),
        cmocka_unit_test(test_angles_layout),
        cmocka_unit_test(test_range_and_zero_layout),
        cmocka_unit_test(test_field_ranges),
        cmocka_unit_test(test_lexer_table),
        cmocka_unit_test(test_lexer_delivers_content),
        cmocka_unit_test(test_lexer_random_chunks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
