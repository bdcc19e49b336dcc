/*
 * test_io_capture.c - capture files (io/io_capture.c).
 *
 * Independent answers: the record layout is checked byte by byte against
 * the table in docs/wire-protocols.md with a CRC-32 computed bit by bit
 * here; a torn last record is made by cutting a good file at every byte
 * offset inside its last record (each cut must give back exactly the
 * records before it and flag the tear); a damaged record in the middle is
 * an error that names its byte offset; a changed configuration line no
 * longer matches the header's digest.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"
#include "io_capture.h"
#include "io_crc.h"
#include "io_pipe.h"

static char g_dir[64];

static uint32_t
crc32_bitwise(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int b;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (b = 0; b < 8; b++)
            c = c & 1u ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    }
    return ~c;
}

static void
config(io_config *c)
{
    char err[200];
    io_config_init(c);
    assert_int_equal(io_config_line(c, "site = test site", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.servo.id = 3", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.servo.port = /dev/ttyS0", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.ranging.id = 4", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.ranging.protocol = modbus-tcp", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.ranging.port = 10.0.0.2:502", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.ranging.latency_s = 0.0125", err, sizeof err), 0);
    assert_int_equal(io_config_finish(c, err, sizeof err), 0);
}

/* N records of growing length into path; returns the offset of each */
static void
write_file(const char *path, int n, long long *off)
{
    io_capture_writer *w = malloc(sizeof *w);
    io_config c;
    char err[200];
    uint8_t data[300];
    int i, k;
    assert_non_null(w);
    config(&c);
    unlink(path);
    assert_int_equal(io_capture_create(w, path, &c, err, sizeof err), 0);
    for (i = 0; i < n; i++) {
        io_stamp rx = {1772337616 + i, 1000 * i};
        for (k = 0; k < 10 * i + 1; k++)
            data[k] = (uint8_t)(i + k);
        off[i] = (long long)w->bytes;
        assert_int_equal(io_capture_write(w, IO_REC_RX, 3 + i % 2, &rx, data, (size_t)(10 * i + 1)), 0);
    }
    off[n] = (long long)w->bytes;
    assert_int_equal(io_capture_close(w), 0);
    free(w);
}

static void
test_record_layout(void **state)
{
    char path[128];
    long long off[2];
    char *text;
    FILE *f;
    uint8_t rec[64];
    (void)state;
    snprintf(path, sizeof path, "%s/one.cap", g_dir);
    write_file(path, 1, off);
    text = tu_read_file(path);
    assert_non_null(text);
    assert_true(!strncmp(text, "# selfcal-capture 1", 19));
    assert_non_null(strstr(text, "\n# site: test site\n"));
    assert_non_null(strstr(text, "\n# config: unit.ranging.latency_s = 0.0125\n"));
    assert_non_null(strstr(text, "\n# end\n"));
    free(text);
    f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fseek(f, off[0], SEEK_SET), 0);
    assert_int_equal(fread(rec, 1, 25, f), 25);
    fclose(f);
    {
        /* magic CA 9E, type 1, port 3, sec 1772337616 = 0x69A3B9D0, ns 0, LEN 1, data 0x00 */
        static const uint8_t want[21] = {0xCA, 0x9E, 0x01, 0x03, 0, 0, 0, 0, 0x69, 0xA3, 0xB9, 0xD0,
                                         0, 0, 0, 0, 0, 0, 0, 1, 0x00};
        uint32_t c = crc32_bitwise(want, 21);
        assert_memory_equal(rec, want, 21);
        assert_int_equal(rec[21], c >> 24);
        assert_int_equal(rec[22], (c >> 16) & 0xFF);
        assert_int_equal(rec[23], (c >> 8) & 0xFF);
        assert_int_equal(rec[24], c & 0xFF);
    }
    assert_int_equal(off[1] - off[0], 25);
}

static int
read_all(const char *path, int *records, int *torn, char *err, size_t n)
{
    io_capture_reader *r = malloc(sizeof *r);
    io_cap_record rec;
    int st, k = 0;
    assert_non_null(r);
    if (io_capture_open(r, path, err, n) < 0) {
        free(r);
        return -2;
    }
    while ((st = io_capture_next(r, &rec, err, n)) == 1) {
        size_t i;
        assert_int_equal(rec.len, (size_t)(10 * k + 1));
        assert_int_equal(rec.port, 3 + k % 2);
        assert_int_equal(rec.rx.sec, 1772337616 + k);
        for (i = 0; i < rec.len; i++)
            assert_int_equal(rec.data[i], (uint8_t)(k + (int)i));
        k++;
    }
    *records = k;
    *torn = r->torn;
    io_capture_close_reader(r);
    free(r);
    return st;
}

static void
copy_prefix(const char *src, const char *dst, long long n)
{
    FILE *a = fopen(src, "rb"), *b = fopen(dst, "wb");
    long long i;
    assert_non_null(a);
    assert_non_null(b);
    for (i = 0; i < n; i++)
        fputc(fgetc(a), b);
    fclose(a);
    fclose(b);
}

/* a file cut anywhere inside its last record: all records before it, torn */
static void
test_torn_at_every_byte(void **state)
{
    char path[128], cut[128], err[300];
    long long off[9], c;
    int recs, torn;
    (void)state;
    snprintf(path, sizeof path, "%s/eight.cap", g_dir);
    snprintf(cut, sizeof cut, "%s/cut.cap", g_dir);
    write_file(path, 8, off);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), 0);
    assert_int_equal(recs, 8);
    assert_int_equal(torn, 0);
    for (c = off[7]; c < off[8]; c++) {
        copy_prefix(path, cut, c);
        assert_int_equal(read_all(cut, &recs, &torn, err, sizeof err), 0);
        assert_int_equal(recs, 7);
        assert_int_equal(torn, c > off[7]);
    }
}

/* a file system that extended the file but never wrote the data: zeros */
static void
test_zero_tail_is_torn(void **state)
{
    char path[128], err[300];
    long long off[4];
    int recs, torn, i;
    FILE *f;
    (void)state;
    snprintf(path, sizeof path, "%s/zeros.cap", g_dir);
    write_file(path, 3, off);
    f = fopen(path, "ab");
    for (i = 0; i < 4096; i++)
        fputc(0, f);
    fclose(f);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), 0);
    assert_int_equal(recs, 3);
    assert_int_equal(torn, 1);
}

/* one flipped bit in a record with records after it: an error at its offset */
static void
test_damage_in_the_middle(void **state)
{
    char path[128], err[300], want[80];
    long long off[6];
    int recs, torn;
    FILE *f;
    (void)state;
    snprintf(path, sizeof path, "%s/damaged.cap", g_dir);
    write_file(path, 5, off);
    f = fopen(path, "r+b");
    fseek(f, off[2] + 22, SEEK_SET);
    fputc(0x5A, f);
    fclose(f);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), -1);
    assert_int_equal(recs, 2);
    snprintf(want, sizeof want, "byte %lld (record 3): CRC mismatch", off[2]);
    if (!strstr(err, want))
        fprintf(stderr, "got '%s', want '%s'\n", err, want);
    assert_non_null(strstr(err, want));
    /* and a broken magic */
    write_file(path, 5, off);
    f = fopen(path, "r+b");
    fseek(f, off[3], SEEK_SET);
    fputc(0x00, f);
    fclose(f);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), -1);
    assert_int_equal(recs, 3);
    assert_non_null(strstr(err, "bad record header"));
}

static void
test_header_checks(void **state)
{
    char path[128], err[300];
    long long off[3];
    char *text, *p;
    FILE *f;
    int recs, torn;
    (void)state;
    snprintf(path, sizeof path, "%s/hdr.cap", g_dir);
    write_file(path, 2, off);
    /* a configuration line edited after the fact: the digest catches it */
    text = tu_read_file(path);
    p = strstr(text, "latency_s = 0.0125");
    assert_non_null(p);
    p[17] = '6';
    f = fopen(path, "wb");
    fwrite(text, 1, (size_t)off[2], f);
    fclose(f);
    free(text);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), -2);
    assert_non_null(strstr(err, "does not match"));
    /* not a capture at all; a header without its end */
    f = fopen(path, "wb");
    fputs("utc,range_m,az_deg,el_deg\n", f);
    fclose(f);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), -2);
    assert_non_null(strstr(err, ":1: not a selfcal capture"));
    f = fopen(path, "wb");
    fputs("# selfcal-capture 1\n# site: x\n", f);
    fclose(f);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), -2);
    assert_non_null(strstr(err, ":3: header ends without '# end'"));
    /* a bad configuration line names its line */
    f = fopen(path, "wb");
    fputs("# selfcal-capture 1\n# config: unit.a.id = 300\n# end\n", f);
    fclose(f);
    assert_int_equal(read_all(path, &recs, &torn, err, sizeof err), -2);
    assert_non_null(strstr(err, ":2: '300': expected an integer in [1, 255]"));
}

/* the writer refuses to overwrite a capture */
/* unit.NAME.idle_poll_ms: absent from the canonical text at its default
 * (captures made before the key existed keep their digest: the committed
 * ones in io/tests/captures still open in test_io_regress), present
 * and round-tripped through a capture header when set */
static void
test_idle_poll_key(void **state)
{
    io_config c, d;
    static io_capture_writer w;
    static io_capture_reader r;
    char path[128], err[200], text[4096];
    (void)state;
    config(&c);
    assert_int_equal(c.unit[0].idle_poll_ms, IO_IDLE_POLL_MS);
    assert_true(io_config_text(&c, "", text, sizeof text) > 0);
    assert_null(strstr(text, "idle_poll_ms"));
    d = c;
    assert_int_equal(io_config_line(&d, "unit.servo.idle_poll_ms = 500", err, sizeof err), 0);
    assert_true(io_config_text(&d, "", text, sizeof text) > 0);
    assert_non_null(strstr(text, "unit.servo.idle_poll_ms = 500\n"));
    assert_true(io_config_digest(&c) != io_config_digest(&d));
    assert_int_equal(io_config_line(&d, "unit.servo.idle_poll_ms = 0", err, sizeof err), -1);
    snprintf(path, sizeof path, "%s/idle.cap", g_dir);
    assert_int_equal(io_capture_create(&w, path, &d, err, sizeof err), 0);
    assert_int_equal(io_capture_close(&w), 0);
    assert_int_equal(io_capture_open(&r, path, err, sizeof err), 0);
    assert_int_equal(r.cfg.unit[0].idle_poll_ms, 500);
    assert_int_equal(r.cfg.unit[1].idle_poll_ms, IO_IDLE_POLL_MS);
    io_capture_close_reader(&r);
}

static void
test_never_overwrites(void **state)
{
    char path[128], err[300];
    long long off[2];
    io_capture_writer *w = malloc(sizeof *w);
    io_config c;
    (void)state;
    snprintf(path, sizeof path, "%s/keep.cap", g_dir);
    write_file(path, 1, off);
    config(&c);
    assert_int_equal(io_capture_create(w, path, &c, err, sizeof err), -1);
    assert_non_null(strstr(err, "File exists"));
    free(w);
}

static int
setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/test_io_capture.XXXXXX");
    return mkdtemp(g_dir) ? 0 : -1;
}

static int
teardown(void **state)
{
    char cmd[128];
    (void)state;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_record_layout),
        cmocka_unit_test(test_torn_at_every_byte),
        cmocka_unit_test(test_zero_tail_is_torn),
        cmocka_unit_test(test_damage_in_the_middle),
        cmocka_unit_test(test_header_checks),
        cmocka_unit_test(test_never_overwrites),
        cmocka_unit_test(test_idle_poll_key),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
