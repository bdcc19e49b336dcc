/*
 * test_io_emu.c - the unit I/O against real peers on this machine: the
 * emulator (tools/selfcal-emu) started by the test, waited for by its
 * READY line, stopped by its pid.
 *
 *   serial frames on a pty through the termios port, captured, replayed:
 *     the observations from the capture are bit-identical to those the
 *     CSV reader gives for the simulator's CSV (independent path: strtod
 *     of the CSV text vs fixed point on the wire), and the estimate from
 *     the capture equals the estimate from the CSV to 1e-9 relative;
 *   faults on the serial line: frames delivered = frames sent - frames
 *     the emulator broke (its own count), and the lexer counts each kind;
 *   Modbus TCP on 127.0.0.1 (a free port chosen by the kernel) with
 *     exceptions injected, a zero-value write, its read-back, and the values
 *     that follow shifted by exactly the written zero values;
 *   Modbus RTU on a pty with a lo-first word-order map from a file;
 *   Modbus TCP disconnects: the port reopens with backoff, nothing lost.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "testutil.h"
#include "io_capture.h"
#include "io_pipe.h"
#include "io_port.h"
#include "leapfile.h"
#include "models.h"
#include "obsfile.h"
#include "selfcal/estimate.h"
#include "selfcal/selfcal.h"

#define PASS_CSV "../data/demo/demo-pass.csv"

static sc_leap_table g_lt;
static const sc_leap_table *g_ltp;
static obsfile_data g_csv;
static char g_tmp[256];
/* an emulator still running when a test fails: stopped by pid afterwards */
static pid_t g_running = -1;

/* ------------------------------------------------------------------------ */
/* the emulator as a child process */

typedef struct {
    pid_t pid;
    FILE *out;
    char kind[32], where[256];
} emu_proc;

static void
emu_start(emu_proc *e, const char *const *args)
{
    const char *bin = getenv("SELFCAL_BINARY_DIR");
    char path[512], line[512];
    const char *argv[40];
    int fd[2], n = 0, i;
    struct pollfd p;
    assert_non_null(bin);
    snprintf(path, sizeof path, "%s/tools/selfcal-emu", bin);
    argv[n++] = path;
    for (i = 0; args[i]; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    assert_int_equal(pipe(fd), 0);
    e->pid = fork();
    assert_true(e->pid >= 0);
    if (e->pid == 0) {
        dup2(fd[1], 1);
        close(fd[0]);
        close(fd[1]);
        execv(path, (char *const *)argv);
        _exit(127);
    }
    close(fd[1]);
    g_running = e->pid;
    e->out = fdopen(fd[0], "r");
    /* the readiness signal: one line, within 20 s (ASan start-up included) */
    p.fd = fd[0];
    p.events = POLLIN;
    assert_true(poll(&p, 1, 20000) == 1);
    assert_non_null(fgets(line, sizeof line, e->out));
    assert_int_equal(sscanf(line, "READY %31s %255s", e->kind, e->where), 2);
}

/* stop by pid; the emulator's exit status must be 0 */
static void
emu_stop(emu_proc *e)
{
    int status = 0;
    assert_int_equal(kill(e->pid, SIGTERM), 0);
    assert_int_equal(waitpid(e->pid, &status, 0), e->pid);
    g_running = -1;
    fclose(e->out);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
}


static int
stop_leftover(void **state)
{
    (void)state;
    if (g_running > 0) {
        kill(g_running, SIGTERM);
        waitpid(g_running, NULL, 0);
    }
    g_running = -1;
    return 0;
}

static unsigned long
stat_of(const char *path, const char *key)
{
    char line[128];
    size_t kl = strlen(key);
    FILE *f = fopen(path, "r");
    unsigned long v = 0;
    assert_non_null(f);
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, key, kl) && line[kl] == '=')
            v = strtoul(line + kl + 1, NULL, 10);
    fclose(f);
    return v;
}

/* ------------------------------------------------------------------------ */
/* the daemon's path: port -> capture -> pipe -> records */

typedef struct {
    sc_obs *obs;
    size_t n, cap;
} rec_sink;

static void
collect(void *ctx, const io_record *r)
{
    rec_sink *k = ctx;
    if (k->n == k->cap) {
        k->cap = k->cap ? 2 * k->cap : 8192;
        k->obs = realloc(k->obs, k->cap * sizeof *k->obs);
        assert_non_null(k->obs);
    }
    k->obs[k->n++] = r->obs;
}

typedef struct {
    io_config cfg;
    io_port port;
    io_capture_writer w;
    io_pipe pipe;
    rec_sink live;
    char cap_path[300];
} live_run;

static void
live_init(live_run *L, const char *name, int protocol, const char *port, const char *map_file)
{
    char err[256], line[400];
    memset(L, 0, sizeof *L);
    io_config_init(&L->cfg);
    assert_int_equal(io_config_line(&L->cfg, "site = test_io_emu", err, sizeof err), 0);
    assert_int_equal(io_config_line(&L->cfg, "year = 2026", err, sizeof err), 0);
    assert_int_equal(io_config_line(&L->cfg, "unit.radar.id = 1", err, sizeof err), 0);
    snprintf(line, sizeof line, "unit.radar.protocol = %s", io_protocol_names[protocol]);
    assert_int_equal(io_config_line(&L->cfg, line, err, sizeof err), 0);
    snprintf(line, sizeof line, "unit.radar.port = %s", port);
    assert_int_equal(io_config_line(&L->cfg, line, err, sizeof err), 0);
    if (map_file) {
        FILE *f = fopen(map_file, "r");
        char l2[300];
        assert_non_null(f);
        while (fgets(l2, sizeof l2, f)) {
            if (l2[0] == '#' || l2[0] == '\n')
                continue;
            snprintf(line, sizeof line, "unit.radar.map.%s", l2);
            assert_int_equal(io_config_line(&L->cfg, line, err, sizeof err), 0);
        }
        fclose(f);
    }
    assert_int_equal(io_config_finish(&L->cfg, err, sizeof err), 0);
    snprintf(L->cap_path, sizeof L->cap_path, "%s/%s.cap", g_tmp, name);
    unlink(L->cap_path);
    assert_int_equal(io_capture_create(&L->w, L->cap_path, &L->cfg, err, sizeof err), 0);
    io_port_init(&L->port, io_port_for(&L->cfg.unit[0]), port, 115200);
    L->port.map = &L->cfg.unit[0].map;
    assert_int_equal(io_pipe_init(&L->pipe, &L->cfg, g_ltp, collect, &L->live), 0);
}

/* one read: captured first, then decoded (the daemon's order) */
static long
live_step(live_run *L, int timeout_ms)
{
    uint8_t buf[4096];
    io_stamp rx;
    long r = io_port_read(&L->port, buf, sizeof buf, timeout_ms, &rx);
    if (r > 0) {
        assert_int_equal(io_capture_write(&L->w, L->port.ops->rec_type, 1, &rx, buf, (size_t)r), 0);
        io_pipe_input(&L->pipe, 1, L->port.ops->rec_type, buf, (size_t)r, &rx);
    }
    return r;
}

static void
live_end(live_run *L)
{
    io_pipe_finish(&L->pipe);
    io_port_close(&L->port);
    assert_int_equal(io_capture_close(&L->w), 0);
}

static int
obs_same(const sc_obs *a, const sc_obs *b)
{
    return a->t.s == b->t.s && a->t.f == b->t.f && a->range_m == b->range_m &&
           a->az_rad == b->az_rad && a->el_rad == b->el_rad && a->flags == b->flags;
}

static void
assert_same_obs(const sc_obs *got, size_t ng, const sc_obs *want, size_t nw, const char *what)
{
    size_t i;
    if (ng != nw)
        fprintf(stderr, "%s: %zu observations, want %zu\n", what, ng, nw);
    assert_int_equal(ng, nw);
    for (i = 0; i < nw; i++)
        if (!obs_same(&got[i], &want[i])) {
            fprintf(stderr, "%s: observation %zu differs: t %lld+%.17g vs %lld+%.17g, range "
                    "%.17g vs %.17g, az %.17g vs %.17g, el %.17g vs %.17g, flags %u vs %u\n",
                    what, i, (long long)got[i].t.s, got[i].t.f, (long long)want[i].t.s,
                    want[i].t.f, got[i].range_m, want[i].range_m, got[i].az_rad,
                    want[i].az_rad, got[i].el_rad, want[i].el_rad, got[i].flags, want[i].flags);
            fail();
        }
}

/* ------------------------------------------------------------------------ */
/* the estimate, set up as selfcal-replay sets it up */

typedef struct {
    sc_station st;
    sc_iframe fr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_est_config ec;
    sc_traj_node nodes[2048];
} est_ctx;

static int
estimate(const sc_obs *obs, size_t n, sc_est_result *res)
{
    static est_ctx c;
    double lat, lon, h, span = sc_time_diff(obs[n - 1].t, obs[0].t), half = 0.5 * span + 60.0;
    assert_int_equal(obsfile_meta_number(&g_csv.meta, "station", "lat_deg", &lat), 0);
    assert_int_equal(obsfile_meta_number(&g_csv.meta, "station", "lon_deg", &lon), 0);
    assert_int_equal(obsfile_meta_number(&g_csv.meta, "station", "h_m", &h), 0);
    assert_int_equal(sc_station_init(&c.st, lat * SC_DEG_RAD, lon * SC_DEG_RAD, h, 0, 0), 0);
    assert_true(sc_iframe_init(&c.fr, g_ltp, sc_time_add(obs[0].t, 0.5 * span), 0.0, 0.0, 0.0,
                               models_frame_models[0], -half, half) >= 0);
    assert_true(models_force_setup(MODELS_FIELD20, 1, &c.fr, &c.field, &c.fm, -half, half) >= 0);
    sc_est_defaults(&c.ec);
    c.ec.force = &c.fm;
    c.ec.prop.gm_m3_s2 = models_gm(MODELS_FIELD20);
    return sc_estimate(&c.ec, &c.st, &c.fr, obs, (int)n, NULL, c.nodes, 2048, NULL, res);
}

/* ------------------------------------------------------------------------ */

static int
setup(void **state)
{
    obsfile_error err;
    char msg[512];
    int use = 0;
    (void)state;
    sc_gsl_quiet();
    signal(SIGPIPE, SIG_IGN);
    assert_true(leapfile_load(NULL, leapfile_today_mjd(), &g_lt, &use, msg, sizeof msg) !=
                LEAPFILE_ERROR);
    g_ltp = use ? &g_lt : NULL;
    obsfile_data_init(&g_csv);
    if (obsfile_read(PASS_CSV, g_ltp, &g_csv, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    snprintf(g_tmp, sizeof g_tmp, "/tmp/test_io_emu.XXXXXX");
    return mkdtemp(g_tmp) ? 0 : -1;
}

static int
teardown(void **state)
{
    char cmd[400];
    (void)state;
    obsfile_free(&g_csv);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_tmp);
    return system(cmd) == 0 ? 0 : -1;
}

/* the whole pass over a pty, captured, replayed, estimated */
static void
test_serial_pass_capture_replay(void **state)
{
    static live_run L;
    static const char *args[] = {"--serial", "--speed", "0", PASS_CSV, NULL};
    emu_proc e;
    sc_obs *rep = NULL;
    size_t nrep = 0, i;
    io_replay_stats rs;
    sc_est_result ra, rb;
    char err[300];
    int sa, sb, idle = 0;
    double worst = 0.0;
    (void)state;
    emu_start(&e, args);
    assert_string_equal(e.kind, "serial");
    live_init(&L, "serial", IO_PROTO_FRAMES, e.where, NULL);
    while (L.live.n < g_csv.n && idle < 5)
        idle = live_step(&L, 2000) > 0 ? 0 : idle + 1;
    emu_stop(&e);
    live_end(&L);
    /* live decoding: the CSV's doubles exactly */
    assert_same_obs(L.live.obs, L.live.n, g_csv.obs, g_csv.n, "live vs CSV");
    assert_int_equal(L.pipe.unit[0].lx.st.frames, 2 * g_csv.n);
    /* the capture replays to the same records */
    assert_int_equal(io_capture_to_obs(L.cap_path, g_ltp, &rep, &nrep, &rs, NULL, err, sizeof err), 0);
    assert_same_obs(rep, nrep, g_csv.obs, g_csv.n, "capture vs CSV");
    assert_int_equal(rs.merge.exact, g_csv.n);
    assert_int_equal(rs.unit.host_tags, 0);
    /* the estimate from the capture equals the one from the CSV (1e-9
     * relative, the requirement: identical inputs through identical
     * code can only differ if something is nondeterministic) */
    sa = estimate(g_csv.obs, g_csv.n, &ra);
    sb = estimate(rep, nrep, &rb);
    assert_int_equal(sa, SC_OK);
    assert_int_equal(sb, sa);
    for (i = 0; i < 6; i++) {
        double d = fabs(ra.x0[i] - rb.x0[i]) / fabs(ra.x0[i]);
        worst = d > worst ? d : worst;
        tu_close_rel(rb.x0[i], ra.x0[i], 1e-9, 0.0, "state from capture vs CSV");
    }
    for (i = 0; i < 3; i++) {
        double d = fabs(ra.bias[i] - rb.bias[i]) / fabs(ra.bias[i]);
        worst = d > worst ? d : worst;
        tu_close_rel(rb.bias[i], ra.bias[i], 1e-9, 0.0, "bias from capture vs CSV");
    }
    printf("  capture: %lu records, %zu obs; estimate R0 %.6f m A0 %.6f E0 %.6f mrad; "
           "largest relative difference capture vs CSV %.3g\n", rs.records, nrep, rb.bias[0],
           rb.bias[1] * 1e3, rb.bias[2] * 1e3, worst);
    free(rep);
    free(L.live.obs);
}

/* faults injected on the serial line, counted on both sides */
static void
test_serial_faults(void **state)
{
    static live_run L;
    char stats[300];
    const char *args[] = {"--serial", "--speed", "0", "--seed", "7", "--garbage", "0.05",
                          "--bad-crc", "0.02", "--drop", "0.01", "--truncate", "0.01",
                          "--stats-file", stats, PASS_CSV, NULL};
    emu_proc e;
    const io_lexer_stats *lx;
    unsigned long sent, broken, dropped;
    int idle = 0;
    (void)state;
    snprintf(stats, sizeof stats, "%s/faults.stats", g_tmp);
    emu_start(&e, args);
    live_init(&L, "faults", IO_PROTO_FRAMES, e.where, NULL);
    /* the last range frame carries counter n-1; silence for 4 s ends it too */
    while (idle < 2 && !(L.pipe.unit[0].have_counter[1] &&
                         L.pipe.unit[0].last_counter[1] == (uint16_t)(g_csv.n - 1)))
        idle = live_step(&L, 2000) > 0 ? 0 : idle + 1;
    emu_stop(&e);
    live_end(&L);
    lx = &L.pipe.unit[0].lx.st;
    sent = stat_of(stats, "angles") + stat_of(stats, "ranges");
    broken = stat_of(stats, "bad_crc") + stat_of(stats, "truncated");
    dropped = stat_of(stats, "dropped");
    printf("  sent %lu, dropped %lu, bad CRC %lu, truncated %lu, garbage bursts %lu; lexer: "
           "frames %lu bad_crc %lu truncated %lu garbage %lu; counter gaps %lu\n", sent, dropped,
           stat_of(stats, "bad_crc"), stat_of(stats, "truncated"),
           stat_of(stats, "garbage_bursts"), lx->frames, lx->bad_crc, lx->truncated, lx->garbage,
           L.pipe.unit[0].st.counter_gaps);
    assert_true(broken > 10 && dropped > 10 && stat_of(stats, "garbage_bursts") > 10);
    /* every intact frame is found, no broken one is accepted */
    assert_int_equal(lx->frames, sent - dropped - broken);
    /* each broken frame is one rejected candidate (garbage never holds the
     * sync's first byte, and with this seed no payload holds EB 90) */
    assert_int_equal(lx->bad_crc + lx->truncated + lx->too_long + lx->too_short + lx->bad_length +
                     lx->bad_field, broken);
    /* the frame counters see every lost frame but the last of a stream */
    assert_true(L.pipe.unit[0].st.counter_gaps <= dropped + broken);
    assert_true(L.pipe.unit[0].st.counter_gaps + 2 >= dropped + broken);
    free(L.live.obs);
}

/* a ZERO_SET frame to the serial unit: answered with a ZERO_REPORT of the
 * same values, and every record from some point on shifted by exactly the
 * zero values (before it: exactly the CSV) - one switch, never back */
static void
test_serial_zero_write(void **state)
{
    static live_run L;
    static const char *args[] = {"--serial", "--speed", "0", PASS_CSV, NULL};
    const double zero[3] = {-210.0, -0.011, 0.021};
    emu_proc e;
    size_t i, k = 0;
    int idle = 0, sent = 0;
    (void)state;
    emu_start(&e, args);
    live_init(&L, "zero", IO_PROTO_FRAMES, e.where, NULL);
    while (L.live.n < g_csv.n && idle < 5) {
        if (!sent && L.live.n >= 100) {
            assert_int_equal(io_frames_write_zero(&L.port, zero, 7), 0);
            sent = 1;
        }
        idle = live_step(&L, 2000) > 0 ? 0 : idle + 1;
    }
    emu_stop(&e);
    live_end(&L);
    assert_int_equal(L.live.n, g_csv.n);
    assert_int_equal(L.pipe.unit[0].st.zero_reports, 1);
    assert_true(L.pipe.unit[0].zero[0] == zero[0] && L.pipe.unit[0].zero[1] == zero[1] &&
                L.pipe.unit[0].zero[2] == zero[2]);
    while (k < g_csv.n && obs_same(&L.live.obs[k], &g_csv.obs[k]))
        k++;
    printf("  zero values applied from record %zu on\n", k);
    assert_true(k >= 100 && k < g_csv.n);
    {
        /* the write lands between two frames: each channel switches at its
         * own frame, at most one record apart */
        size_t kr = k, ka = k;
        while (kr < g_csv.n && L.live.obs[kr].range_m == g_csv.obs[kr].range_m)
            kr++;
        while (ka < g_csv.n && L.live.obs[ka].el_rad == g_csv.obs[ka].el_rad)
            ka++;
        assert_true(kr <= k + 1 && ka <= k + 1);
        for (i = k; i < g_csv.n; i++) {
            int64_t r = llround(g_csv.obs[i].range_m * 1e6) - 210000000LL;
            int64_t el = llround(g_csv.obs[i].el_rad / SC_DEG_RAD * 1e12) + 21000000000LL;
            if (i >= kr)
                assert_true(L.live.obs[i].range_m == (double)r / 1e6);
            double want = ((double)el / 1e12) * SC_DEG_RAD;
            if (i == ka) {
                /* the merge interpolates the angle stream onto the range
                 * tags: the record at the switch may blend an uncorrected
                 * and a corrected frame, so it lies between the two */
                double lo = fmin(g_csv.obs[i].el_rad, want), hi = fmax(g_csv.obs[i].el_rad, want);
                assert_true(L.live.obs[i].el_rad > lo && L.live.obs[i].el_rad <= hi);
            } else if (i > ka) {
                assert_true(L.live.obs[i].el_rad == want);
            }
        }
    }
    free(L.live.obs);
}

/* poll a Modbus unit in step mode until it reports the end (not valid) */
static void
poll_modbus(live_run *L, size_t zero_at, const double zero[3], size_t stop_after)
{
    size_t polls = 0;
    int eio = 0;
    while (L->pipe.unit[0].st.not_valid == 0 && L->live.n < stop_after && eio < 40) {
        long r;
        if (zero && L->live.n == zero_at) {
            double back[3];
            int k, w = -1, rd = -1;
            /* an injected exception may hit either request: retry a few times,
             * as the daemon does */
            for (k = 0; k < 10 && w != 0; k++)
                w = io_mb_write_zero(&L->port, zero);
            for (k = 0; k < 10 && rd != 0; k++)
                rd = io_mb_read_zero(&L->port, back);
            assert_int_equal(w, 0);
            assert_int_equal(rd, 0);
            assert_true(back[0] == zero[0] && back[1] == zero[1] && back[2] == zero[2]);
            zero = NULL;
        }
        r = live_step(L, 1000);
        if (r == IO_PORT_EIO || r == IO_PORT_EDOWN) {
            eio++;
            /* the port's own backoff decides when it reopens */
            struct timespec ts = {0, 50000000L};
            nanosleep(&ts, NULL);
        }
        polls++;
    }
}

static void
test_modbus_tcp(void **state)
{
    static live_run L;
    char stats[300], where[300];
    const char *args[] = {"--modbus-tcp", "127.0.0.1:0", "--step", "--seed", "3",
                          "--exception", "0.05", "--stats-file", stats, PASS_CSV, NULL};
    const double zero[3] = {-210.0, -0.011, 0.021};
    size_t half = g_csv.n / 2, i;
    sc_obs *want;
    emu_proc e;
    (void)state;
    snprintf(stats, sizeof stats, "%s/tcp.stats", g_tmp);
    emu_start(&e, args);
    assert_string_equal(e.kind, "modbus-tcp");
    snprintf(where, sizeof where, "%s", e.where);
    live_init(&L, "tcp", IO_PROTO_MODBUS_TCP, where, NULL);
    poll_modbus(&L, half, zero, (size_t)-1);
    emu_stop(&e);
    live_end(&L);
    printf("  %zu records, %lu exceptions seen (emulator: %lu), %lu polls\n", L.live.n,
           L.port.st.exceptions, stat_of(stats, "exceptions"), L.port.st.reads);
    assert_true(stat_of(stats, "exceptions") > 50);
    assert_int_equal(L.port.st.exceptions, stat_of(stats, "exceptions"));
    /* what the unit must have sent: the CSV, then CSV + zero (exact in the
     * wire's units: 1e-6 m, 1e-12 deg) */
    want = malloc(g_csv.n * sizeof *want);
    assert_non_null(want);
    for (i = 0; i < g_csv.n; i++) {
        want[i] = g_csv.obs[i];
        if (i >= half) {
            int64_t r = llround(g_csv.obs[i].range_m * 1e6) + llround(zero[0] * 1e6);
            int64_t a = llround(g_csv.obs[i].az_rad / SC_DEG_RAD * 1e12) + llround(zero[1] * 1e12);
            int64_t el = llround(g_csv.obs[i].el_rad / SC_DEG_RAD * 1e12) + llround(zero[2] * 1e12);
            a = ((a % 360000000000000LL) + 360000000000000LL) % 360000000000000LL;
            want[i].range_m = (double)r / 1e6;
            want[i].az_rad = ((double)a / 1e12) * SC_DEG_RAD;
            want[i].el_rad = ((double)el / 1e12) * SC_DEG_RAD;
        }
    }
    assert_same_obs(L.live.obs, L.live.n, want, g_csv.n, "Modbus TCP live vs CSV + zero");
    {
        sc_obs *rep = NULL;
        size_t nrep = 0;
        char err[300];
        assert_int_equal(io_capture_to_obs(L.cap_path, g_ltp, &rep, &nrep, NULL, NULL, err,
                                           sizeof err), 0);
        assert_same_obs(rep, nrep, want, g_csv.n, "Modbus TCP capture vs CSV + zero");
        free(rep);
    }
    free(want);
    free(L.live.obs);
}

static void
test_modbus_tcp_disconnects(void **state)
{
    static live_run L;
    char stats[300];
    const char *args[] = {"--modbus-tcp", "127.0.0.1:0", "--step", "--disconnect-after", "100",
                          "--stats-file", stats, PASS_CSV, NULL};
    emu_proc e;
    (void)state;
    snprintf(stats, sizeof stats, "%s/disc.stats", g_tmp);
    emu_start(&e, args);
    live_init(&L, "disc", IO_PROTO_MODBUS_TCP, e.where, NULL);
    poll_modbus(&L, 0, NULL, 450);
    emu_stop(&e);
    live_end(&L);
    printf("  %zu records, %lu disconnects (emulator), %lu opens, %lu errors\n", L.live.n,
           stat_of(stats, "disconnects"), L.port.st.opens, L.port.st.errors);
    assert_true(stat_of(stats, "disconnects") >= 4);
    assert_int_equal(L.port.st.opens, stat_of(stats, "disconnects") + 1);
    assert_int_equal(L.port.st.errors, stat_of(stats, "disconnects"));
    assert_same_obs(L.live.obs, L.live.n, g_csv.obs, 450, "after reconnections vs CSV");
    free(L.live.obs);
}

static void
test_modbus_rtu_lo_first(void **state)
{
    static live_run L;
    char map[300];
    const char *args[] = {"--modbus-rtu", "--step", "--map", map, PASS_CSV, NULL};
    emu_proc e;
    FILE *f;
    (void)state;
    /* a unit with the other word order, at other addresses, another unit id */
    snprintf(map, sizeof map, "%s/lo.map", g_tmp);
    f = fopen(map, "w");
    assert_non_null(f);
    fputs("# lo-first map\nslave = 17\ncounter = input 100 u16 lo-first 1\n"
          "status = input 101 u16 lo-first 1\ndoy = input 102 u16 lo-first 1\n"
          "sod = input 103 u32 lo-first 1\nsubsec = input 105 u32 lo-first 1e-9\n"
          "az = input 107 s64 lo-first 1e-12\nel = input 111 s64 lo-first 1e-12\n"
          "range = input 115 s64 lo-first 1e-6\nzero_range = holding 10 s64 lo-first 1e-6\n"
          "zero_az = holding 14 s64 lo-first 1e-12\nzero_el = holding 18 s64 lo-first 1e-12\n", f);
    fclose(f);
    emu_start(&e, args);
    assert_string_equal(e.kind, "modbus-rtu");
    live_init(&L, "rtu", IO_PROTO_MODBUS_RTU, e.where, map);
    assert_int_equal(L.cfg.unit[0].map.slave, 17);
    poll_modbus(&L, 0, NULL, 300);
    emu_stop(&e);
    live_end(&L);
    assert_same_obs(L.live.obs, L.live.n, g_csv.obs, 300, "Modbus RTU lo-first vs CSV");
    free(L.live.obs);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_serial_pass_capture_replay, stop_leftover),
        cmocka_unit_test_teardown(test_serial_faults, stop_leftover),
        cmocka_unit_test_teardown(test_serial_zero_write, stop_leftover),
        cmocka_unit_test_teardown(test_modbus_tcp, stop_leftover),
        cmocka_unit_test_teardown(test_modbus_tcp_disconnects, stop_leftover),
        cmocka_unit_test_teardown(test_modbus_rtu_lo_first, stop_leftover),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
