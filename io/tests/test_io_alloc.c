/*
 * test_io_alloc.c - no heap allocation per frame: malloc, calloc, realloc
 * and free are wrapped at link time (-Wl,--wrap=..., daemon/CMakeLists.txt)
 * and counted while 100,000 angle and range frames (plus Modbus block
 * images, a ZDA line every 100 frames and injected garbage) go through the
 * daemon's per-read path: capture record written, lexer / map decoder /
 * timing driver, time tags across a UTC day boundary, merge, records out.
 * Set-up (capture header, pipe init) may allocate; the loop must not.
 * The count must be exactly 0: allocation here is a yes/no question.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"
#include "io_capture.h"
#include "io_frames.h"
#include "io_mbmap.h"
#include "io_pipe.h"
#include "io_timing.h"

static unsigned long g_calls;
static int g_counting;

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t k);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t k);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

void *__wrap_malloc(size_t n) { g_calls += (unsigned long)g_counting; return __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t k) { g_calls += (unsigned long)g_counting; return __real_calloc(n, k); }
void *__wrap_realloc(void *p, size_t n) { g_calls += (unsigned long)g_counting; return __real_realloc(p, n); }
void __wrap_free(void *p) { g_calls += (unsigned long)(g_counting && p); __real_free(p); }

static unsigned long g_records;
static void on_record(void *ctx, const io_record *r) { (void)ctx; (void)r; g_records++; }

static void
config(io_config *c)
{
    char err[200];
    io_config_init(c);
    assert_int_equal(io_config_line(c, "year = 2026", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.radar.id = 1", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.mb.id = 2", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.mb.protocol = modbus-tcp", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.clock.id = 3", err, sizeof err), 0);
    assert_int_equal(io_config_line(c, "unit.clock.protocol = zda", err, sizeof err), 0);
    assert_int_equal(io_config_finish(c, err, sizeof err), 0);
}

static void
test_no_allocation_per_frame(void **state)
{
    static io_config c;
    static io_pipe p;
    static io_capture_writer w;
    char err[200], path[64], zda[64];
    uint8_t b[2 * IO_FRAME_MAX + 8], img[IO_MB_IMAGE_MAX];
    uint16_t regs[26];
    io_mb_map map;
    int i;
    (void)state;
    config(&c);
    snprintf(path, sizeof path, "/tmp/test_io_alloc.%ld.cap", (long)getpid());
    unlink(path);
    assert_int_equal(io_capture_create(&w, path, &c, err, sizeof err), 0);
    assert_int_equal(io_pipe_init(&p, &c, NULL, on_record, NULL), 0);
    io_mb_map_default(&map);
    /* the wrappers see the library's calls: the digest allocates once */
    g_counting = 1;
    io_config_digest(&c);
    assert_int_equal(g_calls, 2); /* malloc + free */
    g_calls = 0;
    for (i = 0; i < 100000; i++) {
        io_frame f;
        io_stamp rx = {1772409590 + i / 10, (i % 10) * 100000000}; /* crosses 0h UTC */
        size_t n = 0;
        memset(&f, 0, sizeof f);
        f.status = 0x7A;
        f.doy = (uint16_t)(60 + (14390 + i / 10) / 86400);
        f.sod = (uint32_t)((14390 + i / 10) % 86400);
        f.ns = (uint32_t)(i % 10) * 100000000u;
        f.type = IO_FT_ANGLES;
        f.counter = (uint16_t)i;
        f.v[0] = 1000000000LL * i;
        f.v[1] = 1000000000LL;
        n += (size_t)io_frame_encode(&f, b, sizeof b);
        if (i % 5 == 0) {
            f.type = IO_FT_RANGE;
            f.v[0] = 1000000000000LL + i;
            n += (size_t)io_frame_encode(&f, b + n, sizeof b - n);
        }
        if (i % 97 == 0)
            b[n++] = 0x55; /* garbage */
        assert_int_equal(io_capture_write(&w, IO_REC_RX, 1, &rx, b, n), 0);
        io_pipe_input(&p, 1, IO_REC_RX, b, n, &rx);
        if (i % 10 == 0) {
            int len;
            memset(regs, 0, sizeof regs);
            regs[1] = 0x7A;
            regs[3] = 60;
            regs[5] = (uint16_t)(i / 10);
            regs[11] = 1000;
            regs[19] = 1000;
            len = io_mb_image(img, sizeof img, 4, 1, 0, 26, regs);
            io_pipe_input(&p, 2, IO_REC_MODBUS, img, (size_t)len, &rx);
        }
        if (i % 100 == 0) {
            int len = io_zda_format(zda, sizeof zda, 2026, 3, 1, 4, 0, 0, 0);
            io_pipe_input(&p, 3, IO_REC_RX, (const uint8_t *)zda, (size_t)len, &rx);
        }
    }
    io_pipe_finish(&p);
    g_counting = 0;
    printf("  %lu records, %lu frames, %lu allocator calls in the loop\n", g_records,
           p.unit[0].lx.st.frames, g_calls);
    assert_int_equal(p.unit[0].lx.st.frames, 120000);
    assert_true(g_records >= 20000);
    assert_int_equal(p.unit[1].st.samples, 10000);
    assert_int_equal(p.unit[2].tm.st.messages, 1000);
    assert_int_equal(g_calls, 0);
    io_capture_close(&w);
    unlink(path);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_allocation_per_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
