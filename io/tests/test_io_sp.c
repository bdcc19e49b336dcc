/*
 * test_io_sp.c - the libserialport port (io/io_port_sp.c) with every
 * sp_* call replaced at link time (-Wl,--wrap=sp_..., daemon/CMakeLists.txt):
 * the fakes below play a scripted serial line (short reads, timeouts, EIO
 * when the adapter is unplugged, a port that is missing for a while) and
 * a fake monotonic clock drives the reopen backoff.
 *
 * Independent answers: the script itself (bytes and results the fake line
 * delivers), the backoff schedule written out (250, 500, 1000, ... ms,
 * capped at 30 s: io_port.h), and the frames the lexer must find in bytes
 * the test encoded.
 */
#include <errno.h>
#include <libserialport.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "io_frames.h"
#include "io_port.h"

/* ------------------------------------------------------------------------ */
/* the fake line */

typedef struct { int ret; const uint8_t *bytes; } step;

static struct {
    int present;              /* the port exists (sp_get_port_by_name works) */
    int opened, closed, freed, lookups;
    int baud, bits, stopbits;
    enum sp_parity parity;
    enum sp_flowcontrol flow;
    const step *script;
    int n_steps, pos;
    int err;                  /* sp_last_error_code */
    unsigned last_timeout;
    size_t written;
} g;

static int64_t g_now;
static struct sp_port *const FAKE = (struct sp_port *)(uintptr_t)0x1000;

static int64_t fake_now(void) { return g_now; }

enum sp_return __wrap_sp_get_port_by_name(const char *name, struct sp_port **p);
enum sp_return __wrap_sp_open(struct sp_port *p, enum sp_mode m);
enum sp_return __wrap_sp_close(struct sp_port *p);
void __wrap_sp_free_port(struct sp_port *p);
enum sp_return __wrap_sp_set_baudrate(struct sp_port *p, int b);
enum sp_return __wrap_sp_set_bits(struct sp_port *p, int b);
enum sp_return __wrap_sp_set_parity(struct sp_port *p, enum sp_parity x);
enum sp_return __wrap_sp_set_stopbits(struct sp_port *p, int s);
enum sp_return __wrap_sp_set_flowcontrol(struct sp_port *p, enum sp_flowcontrol f);
enum sp_return __wrap_sp_blocking_read_next(struct sp_port *p, void *buf, size_t n, unsigned t);
enum sp_return __wrap_sp_blocking_write(struct sp_port *p, const void *buf, size_t n, unsigned t);
int __wrap_sp_last_error_code(void);
enum sp_return __wrap_sp_get_port_handle(const struct sp_port *p, void *h);

enum sp_return
__wrap_sp_get_port_by_name(const char *name, struct sp_port **p)
{
    g.lookups++;
    if (!g.present || strcmp(name, "/dev/ttyUSB0")) {
        g.err = ENOENT;
        return SP_ERR_ARG;
    }
    *p = FAKE;
    return SP_OK;
}

enum sp_return
__wrap_sp_open(struct sp_port *p, enum sp_mode m)
{
    assert_ptr_equal(p, FAKE);
    assert_int_equal(m, SP_MODE_READ_WRITE);
    g.opened++;
    return SP_OK;
}

enum sp_return __wrap_sp_close(struct sp_port *p) { assert_ptr_equal(p, FAKE); g.closed++; return SP_OK; }
void __wrap_sp_free_port(struct sp_port *p) { assert_ptr_equal(p, FAKE); g.freed++; }
enum sp_return __wrap_sp_set_baudrate(struct sp_port *p, int b) { (void)p; g.baud = b; return SP_OK; }
enum sp_return __wrap_sp_set_bits(struct sp_port *p, int b) { (void)p; g.bits = b; return SP_OK; }
enum sp_return __wrap_sp_set_parity(struct sp_port *p, enum sp_parity x) { (void)p; g.parity = x; return SP_OK; }
enum sp_return __wrap_sp_set_stopbits(struct sp_port *p, int s) { (void)p; g.stopbits = s; return SP_OK; }
enum sp_return __wrap_sp_set_flowcontrol(struct sp_port *p, enum sp_flowcontrol f) { (void)p; g.flow = f; return SP_OK; }
int __wrap_sp_last_error_code(void) { return g.err; }

enum sp_return
__wrap_sp_get_port_handle(const struct sp_port *p, void *h)
{
    (void)p;
    *(int *)h = 42;
    return SP_OK;
}

enum sp_return
__wrap_sp_blocking_read_next(struct sp_port *p, void *buf, size_t n, unsigned t)
{
    const step *s;
    assert_ptr_equal(p, FAKE);
    g.last_timeout = t;
    assert_true(g.pos < g.n_steps);
    s = &g.script[g.pos++];
    if (s->ret > 0) {
        assert_true((size_t)s->ret <= n);
        memcpy(buf, s->bytes, (size_t)s->ret);
    } else if (s->ret < 0) {
        g.err = EIO;
    }
    return (enum sp_return)s->ret;
}

enum sp_return
__wrap_sp_blocking_write(struct sp_port *p, const void *buf, size_t n, unsigned t)
{
    (void)p; (void)buf; (void)t;
    /* a slow line: at most 10 bytes per call */
    g.written += n < 10 ? n : 10;
    return (enum sp_return)(n < 10 ? n : 10);
}

/* ------------------------------------------------------------------------ */

static uint8_t g_stream[3 * IO_FRAME_MAX];
static size_t g_stream_n;

static int
setup(void **state)
{
    io_frame f;
    int k;
    (void)state;
    memset(&g, 0, sizeof g);
    g.present = 1;
    g_now = 1000000;
    g_stream_n = 0;
    for (k = 0; k < 3; k++) {
        memset(&f, 0, sizeof f);
        f.type = k == 1 ? IO_FT_RANGE : IO_FT_ANGLES;
        f.counter = (uint16_t)k;
        f.v[0] = 1000 + k;
        g_stream_n += (size_t)io_frame_encode(&f, g_stream + g_stream_n, IO_FRAME_MAX);
    }
    return 0;
}

static void
new_port(io_port *p)
{
    io_port_init(p, &io_port_sp_ops, "/dev/ttyUSB0", 57600);
    p->now_ms = fake_now;
}

static int g_frames;
static void count_frame(void *ctx, const io_frame *f) { (void)ctx; (void)f; g_frames++; }

/* short reads of a frame stream: every count passed through, frames found */
static void
test_open_and_short_reads(void **state)
{
    const step script[] = {{5, g_stream}, {1, g_stream + 5}, {0, NULL},
                           {40, g_stream + 6}, {(int)(g_stream_n - 46), g_stream + 46}};
    io_port p;
    io_lexer lx;
    io_stamp rx;
    uint8_t buf[256];
    long r;
    int i;
    (void)state;
    g.script = script;
    g.n_steps = 5;
    new_port(&p);
    io_lexer_init(&lx, count_frame, NULL);
    g_frames = 0;
    for (i = 0; i < 5; i++) {
        r = io_port_read(&p, buf, sizeof buf, 200, &rx);
        assert_int_equal(r, script[i].ret);
        assert_int_equal(g.last_timeout, 200);
        if (r > 0)
            io_lexer_feed(&lx, buf, (size_t)r);
    }
    assert_int_equal(g.opened, 1);
    assert_int_equal(g.baud, 57600);
    assert_int_equal(g.bits, 8);
    assert_int_equal(g.parity, SP_PARITY_NONE);
    assert_int_equal(g.stopbits, 1);
    assert_int_equal(g.flow, SP_FLOWCONTROL_NONE);
    assert_int_equal(g_frames, 3);
    assert_int_equal(p.st.timeouts, 1);
    assert_int_equal(p.st.bytes, g_stream_n);
    assert_int_equal(p.ops->fd(&p), 42);
    io_port_close(&p);
    assert_int_equal(g.closed, 1);
    assert_int_equal(g.freed, 1);
}

/* unplugged: EIO closes the port; it is looked for again on the backoff
 * schedule and reopened when it is back */
static void
test_eio_and_reopen_with_backoff(void **state)
{
    const step script[] = {{3, g_stream}, {SP_ERR_FAIL, NULL}, {4, g_stream + 3}};
    static const int64_t schedule_ms[] = {250, 500, 1000, 2000, 4000, 8000, 16000, 30000, 30000};
    io_port p;
    io_stamp rx;
    uint8_t buf[64];
    int64_t t_fail;
    size_t i;
    (void)state;
    g.script = script;
    g.n_steps = 3;
    new_port(&p);
    assert_int_equal(io_port_read(&p, buf, sizeof buf, 100, &rx), 3);
    assert_int_equal(io_port_read(&p, buf, sizeof buf, 100, &rx), IO_PORT_EIO);
    assert_int_equal(p.last_errno, EIO);
    assert_non_null(strstr(p.last_error, "read"));
    assert_int_equal(g.closed, 1);
    assert_int_equal(p.up, 0);
    assert_int_equal(p.st.errors, 1);
    g.present = 0; /* the adapter is gone */
    t_fail = g_now;
    /* before the first retry is due: no lookup at all */
    g_now = t_fail + 249;
    assert_int_equal(io_port_read(&p, buf, sizeof buf, 100, &rx), IO_PORT_EDOWN);
    assert_int_equal(g.lookups, 1);
    assert_int_equal(io_port_retry_in_ms(&p), 1);
    /* each failed attempt doubles the wait, up to 30 s */
    g_now = t_fail + 250;
    for (i = 0; i < sizeof schedule_ms / sizeof schedule_ms[0]; i++) {
        int before = g.lookups;
        assert_int_equal(io_port_read(&p, buf, sizeof buf, 100, &rx), IO_PORT_EIO);
        assert_int_equal(g.lookups, before + 1);
        if (i + 1 < sizeof schedule_ms / sizeof schedule_ms[0]) {
            int64_t wait = schedule_ms[i + 1];
            g_now += wait - 1;
            assert_int_equal(io_port_read(&p, buf, sizeof buf, 100, &rx), IO_PORT_EDOWN);
            assert_int_equal(g.lookups, before + 1);
            g_now += 1;
        }
    }
    assert_int_equal(p.st.open_failures, sizeof schedule_ms / sizeof schedule_ms[0]);
    /* plugged back in: the next due attempt opens, reads go on */
    g.present = 1;
    g_now += 30000;
    assert_int_equal(io_port_read(&p, buf, sizeof buf, 100, &rx), 4);
    assert_int_equal(g.opened, 2);
    assert_int_equal(p.st.opens, 2);
    /* the backoff starts from the minimum again */
    assert_int_equal(p.backoff_ms, 250);
    io_port_close(&p);
}

/* a slow line writes part of a request: the count says how much */
static void
test_partial_write(void **state)
{
    io_port p;
    uint8_t b[46];
    (void)state;
    new_port(&p);
    memset(b, 0xA5, sizeof b);
    assert_int_equal(io_port_write(&p, b, sizeof b, 100), 10);
    assert_int_equal(g.written, 10);
    io_port_close(&p);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_open_and_short_reads, setup),
        cmocka_unit_test_setup(test_eio_and_reopen_with_backoff, setup),
        cmocka_unit_test_setup(test_partial_write, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
