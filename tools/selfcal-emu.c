/*
 * selfcal-emu - a servo-plus-ranging unit emulator: plays simulated passes
 * (observation CSVs from selfcal-sim) as the wire frames of
 * docs/wire-protocols.md on a pty, or as a Modbus TCP or RTU server, in
 * real time or faster, with fault injection; accepts zero-value writes and
 * applies them to every value it sends afterwards, as a real unit does:
 *
 *   value sent = CSV value + zero value   (range m, azimuth and elevation deg)
 *
 * and, over Modbus, where the register map has pointing-model fields
 * (pm_*), the unit's pointing model at the CSV's angles (deg; range scale
 * dimensionless; docs/wire-protocols.md):
 *
 *   az += CA sec E + NPAE tan E + TN sin A tan E - TE cos A tan E
 *         + ACEC cos A + ACES sin A
 *   el += TN cos A + TE sin A + TF cos E          range += RS range
 *
 * (the CSV already holds true + bias, so writing zero = -bias cancels the
 * bias).  Started by tests: it prints one readiness line
 *   READY <serial|modbus-tcp|modbus-rtu> <pty path | HOST:PORT> pid=<pid>
 * on stdout (and into --ready-file), and stops on SIGTERM (exit 0).
 *
 * Exit status: 0 stopped by SIGTERM/SIGINT or done (--exit-at-end);
 * 1 bad input data; 2 usage error; 3 system error (pty, socket).
 */
#define _DEFAULT_SOURCE
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "io_config.h"
#include "io_frames.h"
#include "io_mbmap.h"
#include "io_tag.h"
#include "leapfile.h"
#include "obsfile.h"
#include "selfcal/constants.h"

#define PROG "selfcal-emu"
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2, EX_SYS = 3 };
enum { MODE_SERIAL, MODE_TCP, MODE_RTU };
#define EMU_MAX_DOWN 8
#define EMU_MAX_FILES 128

static const char usage_text[] =
    "usage: " PROG " [options] PASS.csv [PASS.csv ...]\n"
    "\n"
    "Plays the passes (selfcal-sim CSVs) as a servo-plus-ranging unit would\n"
    "send them.  Wire formats: docs/wire-protocols.md.\n"
    "Output (one):\n"
    "  --serial              angle and range frames on a new pty (default)\n"
    "  --modbus-tcp H:P      Modbus TCP server on H:P (P = 0: a free port)\n"
    "  --modbus-rtu          Modbus RTU server on a new pty\n"
    "  --map FILE            register map, 'key = value' lines (default map otherwise)\n"
    "  --slave N             Modbus unit id (default 1, or the map's)\n"
    "Pacing:\n"
    "  --speed X             X times real time (default 1); 0 = as fast as read\n"
    "  --step                Modbus: each poll of the input block serves the next sample\n"
    "  --gap S               idle seconds between passes (default 5, scaled by speed)\n"
    "  --exit-at-end         exit after the last pass (default: idle until SIGTERM)\n"
    "  --start-on-connect    Modbus TCP: the play clock starts at the first client\n"
    "                        connection (a test's daemon may take a while to start)\n"
    "  --start-on-poll       Modbus: the play clock starts at the first read of the\n"
    "                        input block (the daemon polls it only once its main\n"
    "                        loop runs: a daemon slow to start misses nothing)\n"
    "  --max-lag-ms N        Modbus, a client connected: in a pass the play clock\n"
    "                        runs at most N ms of wall time past the client's last\n"
    "                        read of the input block, then waits for its next read\n"
    "                        (at 100 times real time a client descheduled for 100 ms\n"
    "                        on a busy machine would miss 10 s of samples); held_ms,\n"
    "                        holds in the stats say how long and how often it waited\n"
    "Frames:\n"
    "  --range-every N       one range frame per N angle frames (default 1)\n"
    "  --no-time-tag         no timing-system tag in the frames (TIME_VALID clear)\n"
    "  --target N            target id 0..255 (default 1)\n"
    "  --targets N1,N2,...   target id of each pass file, in order (one per file;\n"
    "                        a campaign of several satellites)\n"
    "  --link PATH           keep a symlink PATH -> the current pty\n"
    ;
/* in two parts: C99 compilers need not take a string over 4095 bytes */
static const char usage_text2[] =
    "Faults (probabilities per frame or reply, seeded):\n"
    "  --seed N              (default 1)\n"
    "  --garbage P           1..16 random bytes before a frame\n"
    "  --bad-crc P           a frame with a CRC bit flipped\n"
    "  --drop P              a frame not sent\n"
    "  --truncate P          only the first half of a frame sent\n"
    "  --exception P         Modbus: reply with exception 6 (server busy)\n"
    "  --delay P             Modbus: reply --delay-ms late (default 1500)\n"
    "  --zero-report-delay-ms N  serial: the ZERO_REPORT answering a ZERO_SET\n"
    "                        sent N ms late (the zeros applied at once)\n"
    "  --disconnect-after N  after N frames / replies hang up (pty: a new pty\n"
    "                        after --reconnect-ms, default 500, new READY line;\n"
    "                        TCP: the connection is closed)\n"
    "Faults at a chosen moment (T: emulated s from the start, as the passes\n"
    "joined by --gap are played; deterministic, no randomness in when):\n"
    "  --down-at T           the unit goes away: pty closed and the --link\n"
    "                        removed (serial, RTU), or listening socket and\n"
    "                        connection closed (TCP: connections refused)...\n"
    "  --down-for S          ...for S s of WALL time (default 3); then a new pty\n"
    "                        at the --link (new READY line) or the same TCP port\n"
    "                        again; samples due meanwhile are lost, as a real\n"
    "                        unit's would be; both repeatable (up to 8, in\n"
    "                        time order): the k-th --down-for is the k-th\n"
    "                        --down-at's\n"
    "  --storm-at T          serial: a garbage storm of random bytes (any value,\n"
    "                        false sync words included) filling the line between\n"
    "                        frames...\n"
    "  --storm-for S         ...for S emulated s (default 60)\n"
    "  --storm-rate B        line rate in bytes per emulated s (default 11520:\n"
    "                        115200 baud 8N1); frames take their share\n"
    "  --storm-cut P         during the storm, a frame cut by 1..64 random bytes\n"
    "                        inserted at a random point (default 0.25)\n"
    "  --future-at T         serial: before the sample due at T, one extra ANGLES +\n"
    "                        RANGE pair (valid CRC, that sample's values) tagged\n"
    "  --future-days D       ...D days ahead (default 30; negative: behind)\n"
    "  --tag-shift-at T      from the sample due at T on, every tag shifted by\n"
    "  --tag-shift S         ...S seconds (the unit's clock jumps; default 3600)\n"
    "Reports:\n"
    "  --ready-file PATH     write the READY line to PATH too (atomically)\n"
    "  --stats-file PATH     what was sent and injected, key=value lines: kept up\n"
    "                        to date while playing (every 0.1 s of wall time and\n"
    "                        at each outage's start and end, replaced atomically;\n"
    "                        play_ms: the emulated time played, passes_done,\n"
    "                        down_now, down_wall_ms), final=1 in the one at exit\n"
    "  -h, --help, --version\n"
    "\n"
    "Exit status: 0 stopped (SIGTERM/SIGINT) or done; 1 bad input data;\n"
    "2 usage error; 3 system error.\n";

/* one sample in wire units */
typedef struct {
    sc_epoch t;
    uint16_t doy;
    uint32_t sod, ns;
    int64_t az, el, range;     /* 1e-12 deg, 1e-12 deg, 1e-6 m */
    int32_t az_rate, el_rate;  /* 1e-6 deg/s */
    int32_t range_rate;        /* 1e-4 m/s */
    int pass_start;            /* first sample of a pass */
    int target;                /* target id sent with it */
    double play_s;             /* when to send it, s of emulated time from the
                                  start (passes joined by --gap) */
} emu_sample;

typedef struct {
    unsigned long angles, ranges, garbage_bursts, garbage_bytes, bad_crc, dropped, truncated;
    unsigned long exceptions, delays, disconnects, zero_sets, zero_queries, replies, served;
    unsigned long downs, down_lost, storm_bytes, storm_cut, storm_frames, holds;
    unsigned long future_frames, shifted;
} emu_stats;

typedef struct {
    int mode, step, no_tag, exit_at_end, target, range_every, slave, start_on_connect;
    int start_on_poll;
    double speed, gap_s, p_garbage, p_crc, p_drop, p_trunc, p_exc, p_delay;
    int delay_ms, reconnect_ms, max_lag_ms;
    int zero_report_delay_ms;  /* serial: ZERO_REPORT sent this late */
    double down_at[EMU_MAX_DOWN], down_for[EMU_MAX_DOWN];
    int n_down_at, n_down_for;
    double storm_at, storm_for, storm_rate, p_storm_cut;
    double future_at, future_days, shift_at, shift_s;
    unsigned long seed, disconnect_after;
    const char *tcp_addr, *map_path, *link_path, *ready_path, *stats_path;
    const char *files[EMU_MAX_FILES];
    int n_files;
    int targets[EMU_MAX_FILES];  /* --targets: per file (n_targets of them) */
    int n_targets;
} emu_opts;

typedef struct {
    emu_opts o;
    emu_sample *s;
    size_t n;
    int cur_load;              /* file being loaded (its --targets entry) */
    io_mb_map map;
    int64_t zero[3];           /* applied zero values, wire units */
    double pm[IO_MB_N_PM];     /* applied pointing-model terms (Modbus pm_*
                                  registers): deg, range scale 1 */
    unsigned long pm_changes;  /* times the client changed them */
    uint16_t counter[2];
    emu_stats st;
    unsigned long rng;
    int master, slave_fd;      /* pty */
    char pty[256];
    unsigned long since_connect;
    uint8_t report[IO_FRAME_MAX];  /* a ZERO_REPORT waiting for a frame
                                      boundary (report_len > 0) */
    int report_len;
    double report_due;         /* mono s: not before (--zero-report-delay-ms) */
    int storming;              /* the sample being sent is inside the storm */
    emu_sample future;         /* --future-at: the extra sample, sent before
                                  sample future_i */
    size_t future_i;
    int n_down;                /* --down-at events that have happened */
    /* the live stats (--stats-file): the emulated time played (s from the
     * start of the playback, the passes joined by --gap), the wall time of
     * the play clock's start, the outage in progress (1) and the wall time
     * of the outages (s), the last write (monotonic s) */
    double play_pos, wall0, down_wall, stats_written, held;
    int down_now;
} emu;

static volatile sig_atomic_t g_stop;

static void
on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* ------------------------------------------------------------------------ */
/* small helpers */

static double
urand(emu *e)
{
    /* 64-bit LCG (Knuth MMIX); the top 53 bits */
    e->rng = e->rng * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(e->rng >> 11) * (1.0 / 9007199254740992.0);
}

static int
chance(emu *e, double p)
{
    return p > 0.0 && urand(e) < p;
}

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
sleep_s(double s)
{
    struct timespec ts;
    if (s <= 0.0)
        return;
    ts.tv_sec = (time_t)s;
    ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
    nanosleep(&ts, NULL);
}

static int
sys_error(const char *fmt, ...)
{
    va_list ap;
    int e = errno;
    va_start(ap, fmt);
    fprintf(stderr, PROG ": ");
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, ": %s\n", strerror(e));
    return EX_SYS;
}

/* ------------------------------------------------------------------------ */
/* options */

static int
set_value(emu_opts *o, const char *opt, const char *v)
{
    int k;
    if (!strcmp(opt, "--modbus-tcp")) return o->mode = MODE_TCP, o->tcp_addr = v, 0;
    if (!strcmp(opt, "--map")) return o->map_path = v, 0;
    if (!strcmp(opt, "--slave")) return cli_parse_int(opt, v, 1, 247, &o->slave);
    if (!strcmp(opt, "--speed")) return cli_parse_double(opt, v, &o->speed);
    if (!strcmp(opt, "--max-lag-ms")) return cli_parse_int(opt, v, 1, 60000, &o->max_lag_ms);
    if (!strcmp(opt, "--gap")) return cli_parse_double(opt, v, &o->gap_s);
    if (!strcmp(opt, "--range-every")) return cli_parse_int(opt, v, 1, 1000, &o->range_every);
    if (!strcmp(opt, "--target")) return cli_parse_int(opt, v, 0, 255, &o->target);
    if (!strcmp(opt, "--targets")) {
        char buf[1024], *tok, *save = NULL;
        if (strlen(v) >= sizeof(buf))
            return cli_usage_error("--targets: list too long");
        memcpy(buf, v, strlen(v) + 1);
        for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
            if (o->n_targets == EMU_MAX_FILES)
                return cli_usage_error("--targets: at most %d", EMU_MAX_FILES);
            if (cli_parse_int(opt, tok, 0, 255, &o->targets[o->n_targets]) != 0)
                return -1;
            o->n_targets++;
        }
        return 0;
    }
    if (!strcmp(opt, "--link")) return o->link_path = v, 0;
    if (!strcmp(opt, "--seed")) return cli_parse_ulong(opt, v, &o->seed);
    if (!strcmp(opt, "--garbage")) return cli_parse_double(opt, v, &o->p_garbage);
    if (!strcmp(opt, "--bad-crc")) return cli_parse_double(opt, v, &o->p_crc);
    if (!strcmp(opt, "--drop")) return cli_parse_double(opt, v, &o->p_drop);
    if (!strcmp(opt, "--truncate")) return cli_parse_double(opt, v, &o->p_trunc);
    if (!strcmp(opt, "--exception")) return cli_parse_double(opt, v, &o->p_exc);
    if (!strcmp(opt, "--delay")) return cli_parse_double(opt, v, &o->p_delay);
    if (!strcmp(opt, "--delay-ms")) return cli_parse_int(opt, v, 0, 60000, &o->delay_ms);
    if (!strcmp(opt, "--zero-report-delay-ms"))
        return cli_parse_int(opt, v, 0, 60000, &o->zero_report_delay_ms);
    if (!strcmp(opt, "--reconnect-ms")) return cli_parse_int(opt, v, 0, 60000, &o->reconnect_ms);
    if (!strcmp(opt, "--disconnect-after")) {
        if (cli_parse_int(opt, v, 1, 2000000000, &k) < 0)
            return -1;
        return o->disconnect_after = (unsigned long)k, 0;
    }
    if (!strcmp(opt, "--down-at") || !strcmp(opt, "--down-for")) {
        int at = !strcmp(opt, "--down-at"), *n = at ? &o->n_down_at : &o->n_down_for;
        if (*n == EMU_MAX_DOWN)
            return cli_usage_error("at most %d %s", EMU_MAX_DOWN, opt);
        return cli_parse_double(opt, v, at ? &o->down_at[(*n)++] : &o->down_for[(*n)++]);
    }
    if (!strcmp(opt, "--storm-at")) return cli_parse_double(opt, v, &o->storm_at);
    if (!strcmp(opt, "--storm-for")) return cli_parse_double(opt, v, &o->storm_for);
    if (!strcmp(opt, "--storm-rate")) return cli_parse_double(opt, v, &o->storm_rate);
    if (!strcmp(opt, "--storm-cut")) return cli_parse_double(opt, v, &o->p_storm_cut);
    if (!strcmp(opt, "--future-at")) return cli_parse_double(opt, v, &o->future_at);
    if (!strcmp(opt, "--future-days")) return cli_parse_double(opt, v, &o->future_days);
    if (!strcmp(opt, "--tag-shift-at")) return cli_parse_double(opt, v, &o->shift_at);
    if (!strcmp(opt, "--tag-shift")) return cli_parse_double(opt, v, &o->shift_s);
    if (!strcmp(opt, "--ready-file")) return o->ready_path = v, 0;
    if (!strcmp(opt, "--stats-file")) return o->stats_path = v, 0;
    return cli_usage_error("unknown option '%s'", opt);
}

static int
set_flag(emu_opts *o, const char *a)
{
    if (!strcmp(a, "--serial")) o->mode = MODE_SERIAL;
    else if (!strcmp(a, "--modbus-rtu")) o->mode = MODE_RTU;
    else if (!strcmp(a, "--step")) o->step = 1;
    else if (!strcmp(a, "--no-time-tag")) o->no_tag = 1;
    else if (!strcmp(a, "--exit-at-end")) o->exit_at_end = 1;
    else if (!strcmp(a, "--start-on-connect")) o->start_on_connect = 1;
    else if (!strcmp(a, "--start-on-poll")) o->start_on_poll = 1;
    else return 1;
    return 0;
}

static int
check_opts(const emu_opts *o)
{
    const double p[] = {o->p_garbage, o->p_crc, o->p_drop, o->p_trunc, o->p_exc, o->p_delay,
                        o->p_storm_cut};
    size_t i;
    if (o->n_targets > 0 && o->n_targets != o->n_files)
        return cli_usage_error("--targets: %d ids for %d files", o->n_targets, o->n_files);
    if (o->n_files == 0)
        return cli_usage_error("no PASS.csv given");
    for (i = 0; i < sizeof p / sizeof p[0]; i++)
        if (!(p[i] >= 0.0 && p[i] <= 1.0))
            return cli_usage_error("fault probabilities must be in [0, 1]");
    if (!(o->speed >= 0.0 && o->speed <= 1e6) || !(o->gap_s >= 0.0))
        return cli_usage_error("--speed in [0, 1e6], --gap >= 0");
    if (o->start_on_connect && o->mode != MODE_TCP)
        return cli_usage_error("--start-on-connect is for --modbus-tcp");
    if ((o->step || o->start_on_poll) && o->mode == MODE_SERIAL)
        return cli_usage_error("--step and --start-on-poll are for the Modbus modes");
    for (i = 0; i < EMU_MAX_DOWN; i++)
        if (!(o->down_for[i] >= 0.0 && o->down_for[i] <= 3600.0) ||
            (i > 0 && i < (size_t)o->n_down_at && !(o->down_at[i] > o->down_at[i - 1])))
            return cli_usage_error("--down-for in [0, 3600] s, --down-at in time order");
    if (!(o->storm_for >= 0.0) ||
        !(o->storm_rate > 0.0 && o->storm_rate <= 1e7))
        return cli_usage_error("--storm-for >= 0, --storm-rate in (0, 1e7] bytes/s");
    if (o->storm_at >= 0.0 && o->mode != MODE_SERIAL)
        return cli_usage_error("--storm-at is for --serial");
    if (o->future_at >= 0.0 && o->mode != MODE_SERIAL)
        return cli_usage_error("--future-at is for --serial");
    if (fabs(o->future_days) > 3650.0 || fabs(o->shift_s) > 3650.0 * 86400.0)
        return cli_usage_error("--future-days, --tag-shift within 10 years");
    return 0;
}

static const cli_opt emu_options[] = {
    {"--modbus-tcp", 0, CLI_VALUE}, {"--map", 0, CLI_VALUE}, {"--slave", 0, CLI_VALUE},
    {"--speed", 0, CLI_VALUE}, {"--max-lag-ms", 0, CLI_VALUE}, {"--gap", 0, CLI_VALUE},
    {"--range-every", 0, CLI_VALUE}, {"--target", 0, CLI_VALUE}, {"--targets", 0, CLI_VALUE},
    {"--link", 0, CLI_VALUE}, {"--seed", 0, CLI_VALUE}, {"--garbage", 0, CLI_VALUE},
    {"--bad-crc", 0, CLI_VALUE}, {"--drop", 0, CLI_VALUE}, {"--truncate", 0, CLI_VALUE},
    {"--exception", 0, CLI_VALUE}, {"--delay", 0, CLI_VALUE}, {"--delay-ms", 0, CLI_VALUE},
    {"--zero-report-delay-ms", 0, CLI_VALUE}, {"--reconnect-ms", 0, CLI_VALUE},
    {"--disconnect-after", 0, CLI_VALUE}, {"--down-at", 0, CLI_VALUE},
    {"--down-for", 0, CLI_VALUE}, {"--storm-at", 0, CLI_VALUE}, {"--storm-for", 0, CLI_VALUE},
    {"--storm-rate", 0, CLI_VALUE}, {"--storm-cut", 0, CLI_VALUE},
    {"--future-at", 0, CLI_VALUE}, {"--future-days", 0, CLI_VALUE},
    {"--tag-shift-at", 0, CLI_VALUE}, {"--tag-shift", 0, CLI_VALUE},
    {"--ready-file", 0, CLI_VALUE}, {"--stats-file", 0, CLI_VALUE}, {"--serial", 0, CLI_FLAG},
    {"--modbus-rtu", 0, CLI_FLAG}, {"--step", 0, CLI_FLAG}, {"--no-time-tag", 0, CLI_FLAG},
    {"--exit-at-end", 0, CLI_FLAG}, {"--start-on-connect", 0, CLI_FLAG},
    {"--start-on-poll", 0, CLI_FLAG}, CLI_OPT_END};

static int
on_option(void *ctx, const char *opt, const char *v)
{
    emu_opts *o = ctx;
    if (!opt) {
        if (o->n_files == EMU_MAX_FILES)
            return cli_usage_error("at most %d passes", EMU_MAX_FILES);
        o->files[o->n_files++] = v;
        return 0;
    }
    if (!v)
        return set_flag(o, opt) == 0 ? 0 : -1;
    return set_value(o, opt, v);
}

/* CLI_RUN, CLI_HELP, CLI_VERSION (printed) or -1 (usage error) */
static int
parse_args(int argc, char **argv, emu_opts *o)
{
    int st = cli_parse(argc, argv, emu_options, on_option, o);
    return st != CLI_RUN ? st : check_opts(o);
}

/* ------------------------------------------------------------------------ */
/* the passes in wire units */

static int
utc_fields(const sc_leap_table *lt, sc_epoch t, emu_sample *s)
{
    sc_civil c;
    sc_epoch w = t;
    int64_t ns = llround(t.f * 1e9); /* t.f = ns * 1e-9 from the CSV reader */
    if (ns >= 1000000000) {
        ns -= 1000000000;
        w.s++;
    }
    w.f = 0.0;
    if (sc_time_to_utc(lt, w, &c) < 0)
        return -1;
    s->doy = (uint16_t)io_date_to_doy(c.year, c.month, c.day);
    s->sod = (uint32_t)(c.hour * 3600 + c.minute * 60 + (int)c.second);
    s->ns = (uint32_t)ns;
    return 0;
}

static int32_t
rate_of(int64_t a, int64_t b, double dt, double per, int wrap)
{
    double d = (double)(b - a);
    if (wrap && d > 180e12) d -= 360e12;
    if (wrap && d < -180e12) d += 360e12;
    d = d / 1e6 / dt * per; /* pdeg -> udeg (angles) or um -> 1e-4 m (range: per 1e-2) */
    if (d > 2e9) d = 2e9;
    if (d < -2e9) d = -2e9;
    return (int32_t)llround(d);
}

static void
fill_rates(emu_sample *s, size_t n, double gap_s)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (i > 0)
            s[i].play_s = s[i - 1].play_s + (s[i].pass_start ? gap_s : sc_time_diff(s[i].t, s[i - 1].t));
        size_t a = i > 0 && !s[i].pass_start ? i - 1 : i;
        size_t b = i + 1 < n && !s[i + 1].pass_start ? i + 1 : i;
        double dt = sc_time_diff(s[b].t, s[a].t);
        if (a == b || dt <= 0.0)
            continue;
        s[i].az_rate = rate_of(s[a].az, s[b].az, dt, 1.0, 1);
        s[i].el_rate = rate_of(s[a].el, s[b].el, dt, 1.0, 0);
        s[i].range_rate = (int32_t)llround((double)(s[b].range - s[a].range) / dt / 100.0);
    }
}

static int
load_pass(emu *e, const char *path, const sc_leap_table *lt)
{
    obsfile_data d;
    obsfile_error err;
    size_t i;
    emu_sample *ns;
    obsfile_data_init(&d);
    if (obsfile_read(path, lt, &d, &err) < 0) {
        fprintf(stderr, PROG ": %s\n", err.msg);
        return -1;
    }
    if (!(ns = realloc(e->s, (e->n + d.n) * sizeof *ns))) {
        fprintf(stderr, PROG ": out of memory\n");
        obsfile_free(&d);
        return -1;
    }
    e->s = ns;
    for (i = 0; i < d.n; i++) {
        emu_sample *s = &e->s[e->n + i];
        const sc_obs *o = &d.obs[i];
        memset(s, 0, sizeof *s);
        s->t = o->t;
        s->pass_start = i == 0;
        s->target = e->o.n_targets > 0 ? e->o.targets[e->cur_load] : e->o.target;
        /* back to the CSV's decimal digits: exact (docs/wire-protocols.md) */
        s->range = llround(o->range_m * 1e6);
        s->az = llround(o->az_rad / SC_DEG_RAD * 1e12);
        s->el = llround(o->el_rad / SC_DEG_RAD * 1e12);
        if (utc_fields(lt, o->t, s) < 0) {
            fprintf(stderr, PROG ": %s: observation %zu: time tag not convertible\n", path, i + 1);
            obsfile_free(&d);
            return -1;
        }
    }
    e->n += d.n;
    obsfile_free(&d);
    return 0;
}

static int
load_map(emu *e)
{
    char line[1024], err[256];
    io_config c;
    FILE *f;
    int lineno = 0;
    if (!e->o.map_path) {
        io_mb_map_default(&e->map);
    } else {
        if (!(f = fopen(e->o.map_path, "r"))) {
            fprintf(stderr, PROG ": %s: %s\n", e->o.map_path, strerror(errno));
            return -1;
        }
        /* the map lines of a unit in the daemon's keys: unit.emu.map.KEY */
        io_config_init(&c);
        io_config_set(&c, "unit.emu.id", "1", err, sizeof err);
        while (fgets(line, sizeof line, f)) {
            char full[1100];
            lineno++;
            snprintf(full, sizeof full, "unit.emu.map.%s", line);
            if (line[strspn(line, " \t")] == '#' || line[strspn(line, " \t\r\n")] == '\0')
                continue;
            if (io_config_line(&c, full, err, sizeof err) < 0) {
                fprintf(stderr, PROG ": %s:%d: %s\n", e->o.map_path, lineno, err);
                fclose(f);
                return -1;
            }
        }
        fclose(f);
        c.unit[0].protocol = IO_PROTO_MODBUS_TCP;
        if (io_config_finish(&c, err, sizeof err) < 0) {
            fprintf(stderr, PROG ": %s: %s\n", e->o.map_path, err);
            return -1;
        }
        e->map = c.unit[0].map;
    }
    if (e->o.slave)
        e->map.slave = e->o.slave;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* values as sent: CSV + zero */

static int64_t
az_sent(const emu *e, const emu_sample *s)
{
    int64_t a = (s->az + e->zero[1]) % 360000000000000LL;
    return a < 0 ? a + 360000000000000LL : a;
}

static uint16_t
status_bits(const emu *e, int tracking)
{
    uint16_t s = tracking ? (uint16_t)(IO_MODE_AUTOTRACK | IO_ST_LOCK | IO_ST_DATA_VALID |
                                       IO_ST_RATE_VALID)
                          : (uint16_t)IO_MODE_IDLE;
    if (tracking && !e->o.no_tag)
        s |= IO_ST_TIME_VALID;
    return s;
}

static void
make_frame(emu *e, const emu_sample *s, int type, io_frame *f)
{
    memset(f, 0, sizeof *f);
    f->type = (uint8_t)type;
    f->counter = e->counter[type == IO_FT_RANGE]++;
    f->status = status_bits(e, 1);
    if (!e->o.no_tag) {
        f->doy = s->doy;
        f->sod = s->sod;
        f->ns = s->ns;
    }
    f->target = (uint8_t)s->target;
    if (type == IO_FT_ANGLES) {
        f->unit = 1;
        f->v[0] = az_sent(e, s);
        f->v[1] = s->el + e->zero[2];
        f->rate[0] = s->az_rate;
        f->rate[1] = s->el_rate;
    } else {
        f->unit = 2;
        f->v[0] = s->range + e->zero[0];
        f->rate[0] = s->range_rate;
    }
}

/* ------------------------------------------------------------------------ */
/* readiness and reports */

static void
announce(emu *e, const char *kind, const char *where)
{
    char line[400];
    snprintf(line, sizeof line, "READY %s %s pid=%ld\n", kind, where, (long)getpid());
    fputs(line, stdout);
    fflush(stdout);
    if (e->o.ready_path) {
        char tmp[4200];
        FILE *f;
        snprintf(tmp, sizeof tmp, "%s.tmp", e->o.ready_path);
        if ((f = fopen(tmp, "w"))) {
            fputs(line, f);
            if (fclose(f) == 0)
                rename(tmp, e->o.ready_path);
        }
    }
}

/* the stats file, replaced atomically (a test reads it while we play):
 * the counters, and what has been played; final = 1 at exit */
static void
write_stats(emu *e, int final)
{
    FILE *f;
    const emu_stats *s = &e->st;
    char tmp[4200];
    size_t i;
    unsigned long passes_done = 0;
    if (!e->o.stats_path)
        return;
    e->stats_written = mono_s();
    snprintf(tmp, sizeof tmp, "%s.tmp", e->o.stats_path);
    if (!(f = fopen(tmp, "w")))
        return;
    for (i = 0; i < e->n; i++)  /* passes whose last sample has been played */
        if ((i + 1 == e->n || e->s[i + 1].pass_start) && e->s[i].play_s <= e->play_pos)
            passes_done++;
    fprintf(f, "play_ms=%lld\npasses_done=%lu\ndown_now=%d\ndown_wall_ms=%lld\nholds=%lu\n"
            "held_ms=%lld\nfinal=%d\n",
            (long long)llround(e->play_pos * 1e3), passes_done, e->down_now,
            (long long)llround(e->down_wall * 1e3), s->holds,
            (long long)llround(e->held * 1e3), final);
    fprintf(f, "angles=%lu\nranges=%lu\ngarbage_bursts=%lu\ngarbage_bytes=%lu\nbad_crc=%lu\n"
            "dropped=%lu\ntruncated=%lu\nexceptions=%lu\ndelays=%lu\ndisconnects=%lu\n"
            "zero_sets=%lu\nzero_queries=%lu\nreplies=%lu\nserved=%lu\n"
            "downs=%lu\ndown_lost=%lu\nstorm_bytes=%lu\nstorm_cut=%lu\nstorm_frames=%lu\n",
            s->angles, s->ranges, s->garbage_bursts, s->garbage_bytes, s->bad_crc, s->dropped,
            s->truncated, s->exceptions, s->delays, s->disconnects, s->zero_sets,
            s->zero_queries, s->replies, s->served, s->downs, s->down_lost, s->storm_bytes,
            s->storm_cut, s->storm_frames);
    fprintf(f, "future_frames=%lu\nshifted=%lu\n", s->future_frames, s->shifted);
    /* the pointing terms applied (Modbus pm_* registers), deg / 1 */
    fprintf(f, "pm_changes=%lu\n", e->pm_changes);
    for (i = 0; i < IO_MB_N_PM; i++)
        if (e->map.f[IO_MB_PM_CA + i].present)
            fprintf(f, "%s=%.17g\n", io_mb_field_names[IO_MB_PM_CA + i], e->pm[i]);
    if (fclose(f) == 0)
        rename(tmp, e->o.stats_path);
    else
        unlink(tmp);
}

/* the live stats every 0.1 s of wall time */
static void
stats_tick(emu *e)
{
    if (e->o.stats_path && mono_s() - e->stats_written >= 0.1)
        write_stats(e, 0);
}

/* the play clock (speed > 0): the emulated time reached at wall time now,
 * at most `upto` */
static void
clock_to(emu *e, double now, double upto)
{
    double el;
    if (e->o.speed <= 0.0)
        return;
    el = (now - e->wall0) * e->o.speed;
    el = el < upto ? el : upto;
    if (el > e->play_pos)
        e->play_pos = el;
}

/* ------------------------------------------------------------------------ */
/* pty */

static int
pty_open(emu *e)
{
    struct termios t;
    const char *name;
    e->master = posix_openpt(O_RDWR | O_NOCTTY);
    if (e->master < 0 || grantpt(e->master) < 0 || unlockpt(e->master) < 0 ||
        !(name = ptsname(e->master)))
        return sys_error("pty");
    snprintf(e->pty, sizeof e->pty, "%s", name);
    /* hold the slave open, raw: bytes written before the peer opens it wait
     * in its queue unaltered, and the peer's close does not hang us up */
    e->slave_fd = open(e->pty, O_RDWR | O_NOCTTY);
    if (e->slave_fd < 0 || tcgetattr(e->slave_fd, &t) < 0)
        return sys_error("%s", e->pty);
    cfmakeraw(&t);
    if (tcsetattr(e->slave_fd, TCSANOW, &t) < 0)
        return sys_error("%s: raw mode", e->pty);
    fcntl(e->master, F_SETFL, fcntl(e->master, F_GETFL) | O_NONBLOCK);
    if (e->o.link_path) {
        char tmp[4200];
        snprintf(tmp, sizeof tmp, "%s.tmp", e->o.link_path);
        unlink(tmp);
        if (symlink(e->pty, tmp) < 0 || rename(tmp, e->o.link_path) < 0)
            return sys_error("%s", e->o.link_path);
    }
    e->since_connect = 0;
    return 0;
}

static void
pty_close(emu *e)
{
    if (e->master >= 0)
        close(e->master);
    if (e->slave_fd >= 0)
        close(e->slave_fd);
    e->master = e->slave_fd = -1;
}

/* ------------------------------------------------------------------------ */
/* serial mode */

static void
apply_zero_frame(emu *e, const io_frame *f)
{
    io_frame r;
    uint8_t b[IO_FRAME_MAX];
    int len;
    if (f->type == IO_FT_ZERO_SET) {
        e->zero[0] = f->v[0];
        e->zero[1] = f->v[1];
        e->zero[2] = f->v[2];
        e->st.zero_sets++;
    } else if (f->type == IO_FT_ZERO_QUERY) {
        e->st.zero_queries++;
    } else {
        return;
    }
    memset(&r, 0, sizeof r);
    r.type = IO_FT_ZERO_REPORT;
    r.counter = f->counter;
    r.v[0] = e->zero[0];
    r.v[1] = e->zero[1];
    r.v[2] = e->zero[2];
    len = io_frame_encode(&r, b, sizeof b);
    /* not written here: this runs while a data frame may be half written
     * (put_bytes waiting for the peer), and bytes of the report inside it
     * would break that frame; flush_report sends it between frames */
    if (len > 0) {
        memcpy(e->report, b, (size_t)len);
        e->report_len = len;
        e->report_due = mono_s() + (f->type == IO_FT_ZERO_SET ? 1e-3 * e->o.zero_report_delay_ms : 0.0);
    }
}

static void
on_command(void *ctx, const io_frame *f)
{
    apply_zero_frame(ctx, f);
}

/* read and apply whatever the peer sent; wait up to timeout_s for it */
static void
service_commands(emu *e, io_lexer *lx, double timeout_s)
{
    struct pollfd p;
    uint8_t b[512];
    ssize_t k;
    p.fd = e->master;
    p.events = POLLIN;
    if (poll(&p, 1, timeout_s > 0 ? (int)(timeout_s * 1000.0 + 0.5) : 0) <= 0)
        return;
    while ((k = read(e->master, b, sizeof b)) > 0)
        io_lexer_feed(lx, b, (size_t)k);
}

/* write all of b, waiting for the peer to drain the pty */
static int
put_bytes(emu *e, io_lexer *lx, const uint8_t *b, size_t n)
{
    while (n > 0 && !g_stop) {
        ssize_t k = write(e->master, b, n);
        if (k > 0) {
            b += k;
            n -= (size_t)k;
        } else if (k < 0 && errno != EAGAIN && errno != EINTR) {
            return -1;
        } else {
            struct pollfd p;
            p.fd = e->master;
            p.events = POLLOUT;
            poll(&p, 1, 50);
            stats_tick(e);
            service_commands(e, lx, 0);
        }
    }
    return 0;
}

/* send a pending ZERO_REPORT whole, at a frame boundary */
static void
flush_report(emu *e, io_lexer *lx)
{
    uint8_t b[IO_FRAME_MAX];
    int len = e->report_len;
    if (len <= 0 || mono_s() < e->report_due)
        return;
    memcpy(b, e->report, (size_t)len);
    e->report_len = 0;
    if (put_bytes(e, lx, b, (size_t)len) < 0)
        fprintf(stderr, PROG ": zero report not sent\n");
}

/* n random bytes of any value (false sync words included): line noise */
static void
put_noise(emu *e, io_lexer *lx, size_t n)
{
    uint8_t b[512];
    size_t k, m;
    while (n > 0 && !g_stop) {
        m = n < sizeof b ? n : sizeof b;
        for (k = 0; k < m; k++)
            b[k] = (uint8_t)(urand(e) * 256.0);
        if (put_bytes(e, lx, b, m) < 0)
            return;
        e->st.storm_bytes += (unsigned long)m;
        n -= m;
    }
}

static void
send_frame(emu *e, io_lexer *lx, const io_frame *f)
{
    uint8_t b[IO_FRAME_MAX + 16];
    int len = io_frame_encode(f, b + 16, IO_FRAME_MAX), k, g;
    size_t off = 16;
    if (f->type == IO_FT_ANGLES) e->st.angles++; else e->st.ranges++;
    if (chance(e, e->o.p_drop)) {
        e->st.dropped++;
        return;
    }
    if (chance(e, e->o.p_garbage)) {
        g = 1 + (int)(urand(e) * 16.0);
        for (k = 0; k < g; k++) {
            /* never the sync's first byte: the lexer's garbage count then
             * equals the bytes injected */
            uint8_t v = (uint8_t)(urand(e) * 256.0);
            b[16 - g + k] = v == IO_SYNC0 ? 0x00 : v;
        }
        off -= (size_t)g;
        e->st.garbage_bursts++;
        e->st.garbage_bytes += (unsigned long)g;
    }
    if (chance(e, e->o.p_crc)) {
        b[16 + len - 1] ^= 0x01;
        e->st.bad_crc++;
    } else if (chance(e, e->o.p_trunc)) {
        len /= 2;
        e->st.truncated++;
    }
    if (e->storming)
        e->st.storm_frames++;
    if (e->storming && chance(e, e->o.p_storm_cut)) {
        /* noise inside the frame: its head, 1..64 random bytes, its tail */
        size_t head = 1 + (size_t)(urand(e) * (double)(len - 1));
        e->st.storm_cut++;
        put_bytes(e, lx, b + off, head + (16 - off));
        put_noise(e, lx, 1 + (size_t)(urand(e) * 64.0));
        put_bytes(e, lx, b + 16 + head, (size_t)len - head);
    } else {
        put_bytes(e, lx, b + off, (size_t)len + (16 - off));
    }
    e->since_connect++;
    flush_report(e, lx);
}

/* wait until wall-clock time `when` (monotonic), serving commands */
static void
wait_until(emu *e, io_lexer *lx, double when)
{
    double now;
    while (!g_stop && (now = mono_s()) < when) {
        clock_to(e, now, (when - e->wall0) * e->o.speed);
        stats_tick(e);
        service_commands(e, lx, when - now < 0.05 ? when - now : 0.05);
        flush_report(e, lx);
    }
}

static int
reconnect(emu *e)
{
    pty_close(e);
    e->st.disconnects++;
    sleep_s(e->o.reconnect_ms * 1e-3);
    if (pty_open(e) != 0)
        return -1;
    announce(e, e->o.mode == MODE_RTU ? "modbus-rtu" : "serial", e->pty);
    return 0;
}

/* the unit gone (--down-at): pty closed and the link removed for
 * --down-for s of wall time; the samples due meanwhile are never sent (a
 * real unit's line is dead): those of the outage's span on the play clock,
 * from --down-at for --down-for x --speed emulated s, after which the
 * clock resumes (a lag behind the wall clock before the outage, the
 * emulator waiting for a slow reader, is not counted as lost samples).
 * Returns the next sample to send, or -1. */
static long
go_down(emu *e, size_t i)
{
    double at = e->o.down_at[e->n_down];
    double s = e->o.down_for[e->n_down++], until, t0;
    e->st.downs++;
    pty_close(e);
    if (e->o.link_path)
        unlink(e->o.link_path);
    fprintf(stderr, PROG ": down for %.1f s (wall)\n", s);
    t0 = mono_s();
    until = t0 + s;
    e->down_now = 1;
    write_stats(e, 0);
    while (!g_stop && mono_s() < until) {
        sleep_s(until - mono_s() < 0.05 ? until - mono_s() : 0.05);
        e->down_wall += mono_s() - t0;
        t0 = mono_s();
        clock_to(e, t0, at + s * e->o.speed);
        stats_tick(e);
    }
    if (e->o.speed > 0.0) {
        double back = at + s * e->o.speed;
        for (; i < e->n && e->s[i].play_s < back; i++)
            e->st.down_lost++;
        e->wall0 = mono_s() - back / e->o.speed;
        if (back > e->play_pos)
            e->play_pos = back;
    }
    if (pty_open(e) != 0)
        return -1;
    e->down_wall += mono_s() - t0;
    e->down_now = 0;
    write_stats(e, 0);
    announce(e, e->o.mode == MODE_RTU ? "modbus-rtu" : "serial", e->pty);
    return (long)i;
}

/* the emulated time from sample i to the next of its pass (the previous
 * interval for a pass's last sample) */
static double
sample_dt(const emu *e, size_t i)
{
    if (i + 1 < e->n && !e->s[i + 1].pass_start)
        return e->s[i + 1].play_s - e->s[i].play_s;
    if (i > 0 && !e->s[i].pass_start)
        return e->s[i].play_s - e->s[i - 1].play_s;
    return 0.1;
}

/* the sample's frames; in a storm, noise fills the line around them */
static void
send_sample(emu *e, io_lexer *lx, const emu_sample *s, size_t i)
{
    io_frame f;
    int range = i % (size_t)e->o.range_every == 0;
    double noise = 0.0;
    e->storming = e->o.storm_at >= 0.0 && s->play_s >= e->o.storm_at &&
                  s->play_s < e->o.storm_at + e->o.storm_for;
    if (s->play_s > e->play_pos)
        e->play_pos = s->play_s;
    if (e->storming) {
        /* the line's capacity over this sample's interval, less the frames */
        noise = e->o.storm_rate * sample_dt(e, i) - (double)(IO_LEN_ANGLES + (range ? IO_LEN_RANGE : 0));
        if (noise < 0.0)
            noise = 0.0;
        put_noise(e, lx, (size_t)(noise / 2.0));
    }
    make_frame(e, s, IO_FT_ANGLES, &f);
    send_frame(e, lx, &f);
    if (e->storming)
        put_noise(e, lx, (size_t)(noise / 2.0));
    if (range) {
        make_frame(e, s, IO_FT_RANGE, &f);
        send_frame(e, lx, &f);
    }
    e->storming = 0;
}

static int
run_serial(emu *e)
{
    io_lexer lx;
    size_t i;
    long next;
    e->wall0 = mono_s();
    io_lexer_init(&lx, on_command, e);
    if (pty_open(e) != 0)
        return EX_SYS;
    announce(e, "serial", e->pty);
    for (i = 0; i < e->n && !g_stop; i++) {
        const emu_sample *s = &e->s[i];
        /* an outage due before this sample (in a gap, or between two
         * samples) begins at its own time */
        if (e->n_down < e->o.n_down_at && s->play_s >= e->o.down_at[e->n_down]) {
            if (e->o.speed > 0.0)
                wait_until(e, &lx, e->wall0 + e->o.down_at[e->n_down] / e->o.speed);
            if ((next = go_down(e, i)) < 0)
                return EX_SYS;
            if ((i = (size_t)next) >= e->n)
                break;
            s = &e->s[i];
        }
        if (e->o.speed > 0.0)
            wait_until(e, &lx, e->wall0 + s->play_s / e->o.speed);
        else
            service_commands(e, &lx, 0);
        flush_report(e, &lx);
        if (e->o.future_at >= 0.0 && i == e->future_i) {
            io_frame f;
            make_frame(e, &e->future, IO_FT_ANGLES, &f);
            send_frame(e, &lx, &f);
            make_frame(e, &e->future, IO_FT_RANGE, &f);
            send_frame(e, &lx, &f);
            e->st.future_frames += 2;
        }
        send_sample(e, &lx, s, i);
        stats_tick(e);
        if (e->o.disconnect_after && e->since_connect >= e->o.disconnect_after &&
            reconnect(e) < 0)
            return EX_SYS;
    }
    while (!g_stop && !e->o.exit_at_end) {
        clock_to(e, mono_s(), 1e300);
        stats_tick(e);
        service_commands(e, &lx, 0.1);
        flush_report(e, &lx);
    }
    return EX_OK;
}

/* ------------------------------------------------------------------------ */
/* Modbus modes */

static void
put_field(const emu *e, modbus_mapping_t *mm, int id, double value)
{
    const io_mb_field *f = &e->map.f[id];
    int64_t raw;
    if (!f->present || io_mb_raw(f, value, &raw) < 0)
        return;
    io_mb_put_raw(f, raw, f->holding ? mm->tab_registers : mm->tab_input_registers, 0);
}

/* the pointing model's contribution at the sample's angles, wire units
 * (range 1e-6 m, angles 1e-12 deg) */
static void
pointing(const emu *e, const emu_sample *s, int64_t d[3])
{
    const double d2r = 3.14159265358979323846 / 180.0;
    const double *p = e->pm;
    double az = (double)s->az * 1e-12 * d2r, el = (double)s->el * 1e-12 * d2r;
    double ce = cos(el), te = tan(el), ca = cos(az), sa = sin(az);
    d[0] = llround(p[5] * (double)s->range);
    d[1] = llround(1e12 * (p[0] / ce + p[1] * te + p[2] * sa * te - p[3] * ca * te + p[6] * ca +
                           p[7] * sa));
    d[2] = llround(1e12 * (p[2] * ca + p[3] * sa + p[4] * ce));
}

static void
latch(emu *e, modbus_mapping_t *mm, const emu_sample *s, int tracking)
{
    const io_mb_map *m = &e->map;
    uint16_t st = status_bits(e, tracking), raw = 0;
    int64_t d[3], a;
    raw |= (uint16_t)((st & IO_ST_MODE_MASK) << m->mode_shift);
    if (st & IO_ST_LOCK) raw |= (uint16_t)(1u << m->lock_bit);
    if (st & IO_ST_TIME_VALID) raw |= (uint16_t)(1u << m->time_bit);
    if (st & IO_ST_RATE_VALID) raw |= (uint16_t)(1u << m->rate_bit);
    if (st & IO_ST_DATA_VALID) raw |= (uint16_t)(1u << m->valid_bit);
    put_field(e, mm, IO_MB_STATUS, raw);
    put_field(e, mm, IO_MB_COUNTER, (double)(e->counter[0]++));
    put_field(e, mm, IO_MB_TARGET, s->target);
    put_field(e, mm, IO_MB_DOY, e->o.no_tag ? 0 : s->doy);
    put_field(e, mm, IO_MB_SOD, e->o.no_tag ? 0 : s->sod);
    put_field(e, mm, IO_MB_SUBSEC, e->o.no_tag ? 0 : (double)s->ns / 1e9);
    pointing(e, s, d);
    a = (az_sent(e, s) + d[1]) % 360000000000000LL;
    put_field(e, mm, IO_MB_AZ, (double)(a < 0 ? a + 360000000000000LL : a) / 1e12);
    put_field(e, mm, IO_MB_EL, (double)(s->el + e->zero[2] + d[2]) / 1e12);
    put_field(e, mm, IO_MB_RANGE, (double)(s->range + e->zero[0] + d[0]) / 1e6);
    put_field(e, mm, IO_MB_AZ_RATE, s->az_rate / 1e6);
    put_field(e, mm, IO_MB_EL_RATE, s->el_rate / 1e6);
    put_field(e, mm, IO_MB_RANGE_RATE, s->range_rate / 1e4);
}

/* the zero registers as the client left them -> wire units */
static void
read_zero_registers(emu *e, modbus_mapping_t *mm)
{
    static const double per[3] = {1e6, 1e12, 1e12};
    int k;
    for (k = 0; k < 3; k++) {
        const io_mb_field *f = &e->map.f[IO_MB_ZERO_RANGE + k];
        if (f->present)
            e->zero[k] = llround(io_mb_value(f, io_mb_get_raw(f, mm->tab_registers, 0)) * per[k]);
    }
    for (k = 0; k < IO_MB_N_PM; k++) {
        const io_mb_field *f = &e->map.f[IO_MB_PM_CA + k];
        double v;
        if (!f->present)
            continue;
        v = io_mb_value(f, io_mb_get_raw(f, mm->tab_registers, 0));
        if (v != e->pm[k])
            e->pm_changes++;
        e->pm[k] = v;
    }
}

static size_t
max_addr(const io_mb_map *m, int holding)
{
    size_t hi = 1;
    int i;
    for (i = 0; i < IO_MB_NFIELDS; i++)
        if (m->f[i].present && m->f[i].holding == holding && (size_t)m->f[i].addr + (size_t)m->f[i].words > hi)
            hi = (size_t)m->f[i].addr + (size_t)m->f[i].words;
    return hi;
}

typedef struct {
    emu *e;
    modbus_t *ctx;
    char host[128];
    int port;                  /* TCP: the port listened on (to come back to) */
    modbus_mapping_t *mm;
    size_t i;                  /* sample being served */
    double wall0;
    double last_block;         /* --max-lag-ms: the client's last read of the
                                  input block (monotonic s), 0 no client */
    int done;
    int started;               /* --start-on-connect: the clock runs */
} mb_server;

/* the play clock by the wall clock: emulated s since wall0; with
 * --max-lag-ms and a client connected, inside a pass it runs at most
 * max_lag_ms of wall time past the client's last block read (in a gap
 * between passes it runs on, up to the next pass's first sample: no
 * sample is due there) */
static double
play_clock(const mb_server *v)
{
    const emu *e = v->e;
    double el = (mono_s() - v->wall0) * e->o.speed, cap;
    size_t k = v->i;
    if (e->o.max_lag_ms <= 0 || v->last_block <= 0.0)
        return el;
    cap = (v->last_block + e->o.max_lag_ms * 1e-3 - v->wall0) * e->o.speed;
    if (el <= cap)
        return el;
    while (k + 1 < e->n && e->s[k + 1].play_s <= cap)
        k++;
    if (k + 1 >= e->n)
        return el;  /* all played */
    if (e->s[k + 1].pass_start && e->s[k + 1].play_s > cap)
        cap = e->s[k + 1].play_s;
    return el < cap ? el : cap;
}

/* a block read: a clock held since the last one resumes from where it was
 * held (wall0 moved on by the wait) */
static void
block_read(mb_server *v)
{
    emu *e = v->e;
    double now, el, el_free;
    if (e->o.max_lag_ms <= 0)
        return;
    now = mono_s();
    el = play_clock(v);
    el_free = (now - v->wall0) * e->o.speed;
    if (el < el_free) {
        v->wall0 = now - el / e->o.speed;
        e->held += (el_free - el) / e->o.speed;
        e->st.holds++;
    }
    v->last_block = now;
}

/* which sample is current: by step, or by the wall clock */
static void
advance_clock(mb_server *v)
{
    emu *e = v->e;
    double el;
    if (e->o.step || v->done)
        return;
    el = e->o.speed > 0.0 ? play_clock(v) : 1e300;
    while (v->i + 1 < e->n && e->s[v->i + 1].play_s <= el)
        v->i++;
    if (el >= 0.0)  /* --start-on-connect: not before the first client */
        clock_to(e, mono_s(), el);
    if (v->i + 1 >= e->n && el > e->s[e->n - 1].play_s + 1.0)
        v->done = 1;
}

static int
is_block_read(const mb_server *v, const uint8_t *q, int len)
{
    int h = modbus_get_header_length(v->ctx);
    int addr, cnt;
    if (len < h + 5 || q[h] != 0x04)
        return 0;
    addr = q[h + 1] << 8 | q[h + 2];
    cnt = q[h + 3] << 8 | q[h + 4];
    return addr <= v->e->map.in_start && addr + cnt >= v->e->map.in_start + v->e->map.in_count;
}

/* one request: faults, latch, reply, zero registers.  -1 on a lost link */
static int
serve_one(mb_server *v, const uint8_t *q, int len)
{
    emu *e = v->e;
    int block = is_block_read(v, q, len);
    if (chance(e, e->o.p_exc)) {
        e->st.exceptions++;
        modbus_reply_exception(v->ctx, q, MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY);
        return 0;
    }
    if (chance(e, e->o.p_delay)) {
        e->st.delays++;
        sleep_s(e->o.delay_ms * 1e-3);
    }
    if (block && e->o.start_on_poll && !v->started) {
        v->wall0 = mono_s();  /* the play clock starts now */
        v->started = 1;
    }
    if (block && !e->o.step && e->o.speed > 0.0)
        block_read(v);
    advance_clock(v);
    if (block)
        latch(e, v->mm, &e->s[v->i], !v->done);
    if (modbus_reply(v->ctx, q, len, v->mm) < 0)
        return -1;
    e->st.replies++;
    e->since_connect++;
    if (block && !v->done) {
        e->st.served++;
        if (e->o.step && ++v->i >= e->n) {
            v->i = e->n - 1;
            v->done = 1;
        }
    }
    read_zero_registers(e, v->mm);
    return 0;
}

/* --down-at reached (by the sample being served) */
static int
down_due(mb_server *v)
{
    emu *e = v->e;
    double el;
    if (e->n_down >= e->o.n_down_at)
        return 0;
    advance_clock(v);
    /* the play clock: by the sample served (--step) or by the wall clock,
     * so that an outage can begin in a gap between passes */
    el = e->o.step || e->o.speed <= 0.0 ? e->s[v->i].play_s : play_clock(v);
    return el >= e->o.down_at[e->n_down];
}

/* the unit gone for --down-for s of wall time; in wall-clock pacing the
 * samples due meanwhile are never served (lost, as a real unit's) */
static void
mb_down(mb_server *v)
{
    emu *e = v->e;
    size_t i0 = v->i;
    double s = e->o.down_for[e->n_down++], until = mono_s() + s;
    double t0 = mono_s();
    e->st.downs++;
    fprintf(stderr, PROG ": down for %.1f s (wall)\n", s);
    e->down_now = 1;
    write_stats(e, 0);
    while (!g_stop && mono_s() < until) {
        sleep_s(until - mono_s() < 0.05 ? until - mono_s() : 0.05);
        e->down_wall += mono_s() - t0;
        t0 = mono_s();
        advance_clock(v);
        stats_tick(e);
    }
    advance_clock(v);
    e->st.down_lost += (unsigned long)(v->i - i0);
    e->down_wall += mono_s() - t0;
    e->down_now = 0;
    write_stats(e, 0);
}

/* serve requests on the context's current descriptor until it fails (0),
 * the end (1) or --down-at (2) */
static int
serve_link(mb_server *v)
{
    uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
    while (!g_stop) {
        struct pollfd p;
        int len;
        p.fd = modbus_get_socket(v->ctx);
        p.events = POLLIN;
        if (v->done && v->e->o.exit_at_end)
            return 1;
        if (down_due(v))
            return 2;
        stats_tick(v->e);
        if (poll(&p, 1, 100) <= 0)
            continue;
        len = modbus_receive(v->ctx, q);
        if (len == 0)
            continue; /* not for this unit id */
        if (len < 0) {
            if (errno == EMBBADCRC || errno == EMBBADDATA || errno == ETIMEDOUT)
                continue; /* garbled request: a real unit ignores it */
            return 0;
        }
        if (serve_one(v, q, len) < 0)
            return 0;
        if (v->e->o.disconnect_after && v->e->since_connect >= v->e->o.disconnect_after) {
            v->e->since_connect = 0;
            v->e->st.disconnects++;
            return 0;
        }
    }
    return 1;
}

/* listen on v->host:v->port (port 0: the kernel picks one, then kept) */
static int
listen_tcp(mb_server *v, int *ls)
{
    char where[200];
    struct sockaddr_in sa;
    socklen_t sl = sizeof sa;
    if (v->ctx) {
        modbus_set_socket(v->ctx, -1);
        modbus_free(v->ctx);
    }
    if (!(v->ctx = modbus_new_tcp(v->host, v->port)))
        return sys_error("modbus_new_tcp %s:%d", v->host, v->port);
    modbus_set_slave(v->ctx, v->e->map.slave);
    /* modbus_tcp_listen sets SO_REUSEADDR: the port can be taken again at
     * once after a --down-at, connections of the old socket in TIME_WAIT */
    if ((*ls = modbus_tcp_listen(v->ctx, 1)) < 0)
        return sys_error("listen on %s:%d", v->host, v->port);
    /* port 0: the kernel chose a free one; say which */
    if (getsockname(*ls, (struct sockaddr *)&sa, &sl) < 0)
        return sys_error("getsockname");
    v->port = ntohs(sa.sin_port);
    snprintf(where, sizeof where, "%s:%d", v->host, v->port);
    announce(v->e, "modbus-tcp", where);
    return 0;
}

static int
parse_tcp_addr(mb_server *v)
{
    const char *a = v->e->o.tcp_addr, *colon = strrchr(a, ':');
    if (!colon || (size_t)(colon - a) >= sizeof v->host) {
        cli_usage_error("--modbus-tcp: expected HOST:PORT");
        return EX_USAGE;
    }
    memcpy(v->host, a, (size_t)(colon - a));
    v->host[colon - a] = '\0';
    v->port = atoi(colon + 1);
    return 0;
}

static int
run_tcp(mb_server *v)
{
    int ls = -1, st = parse_tcp_addr(v);
    if (st != 0 || (st = listen_tcp(v, &ls)) != 0)
        return st;
    while (!g_stop) {
        struct pollfd p;
        int s;
        p.fd = ls;
        p.events = POLLIN;
        if (v->done && v->e->o.exit_at_end)
            break;
        advance_clock(v);
        stats_tick(v->e);
        if (down_due(v)) {
            st = 2;
        } else {
            if (poll(&p, 1, 100) <= 0)
                continue;
            if ((s = accept(ls, NULL, NULL)) < 0)
                continue;
            if (v->e->o.start_on_connect && !v->started) {
                v->wall0 = mono_s();  /* the play clock starts now */
                v->started = 1;
            }
            modbus_set_socket(v->ctx, s);
            v->e->since_connect = 0;
            st = serve_link(v);
            v->last_block = 0.0;  /* no client: the clock runs */
            close(s);
        }
        if (st == 1)
            break;
        if (st == 2) {  /* gone: connections refused until it comes back */
            close(ls);
            mb_down(v);
            if ((st = listen_tcp(v, &ls)) != 0)
                return st;
        }
    }
    close(ls);
    return EX_OK;
}

static int
run_rtu(mb_server *v)
{
    emu *e = v->e;
    if (!(v->ctx = modbus_new_rtu("/dev/null", 115200, 'N', 8, 1)))
        return sys_error("modbus_new_rtu");
    modbus_set_slave(v->ctx, e->map.slave);
    if (pty_open(e) != 0)
        return EX_SYS;
    announce(e, "modbus-rtu", e->pty);
    while (!g_stop) {
        int st;
        modbus_set_socket(v->ctx, e->master);
        st = serve_link(v);
        v->last_block = 0.0;
        if (st == 1)
            break;
        if (st == 2) {  /* gone: the pty and its link, for --down-for */
            pty_close(e);
            if (e->o.link_path)
                unlink(e->o.link_path);
            mb_down(v);
            if (pty_open(e) != 0)
                return EX_SYS;
            announce(e, "modbus-rtu", e->pty);
        } else if (reconnect(e) < 0) {
            return EX_SYS;
        }
    }
    return EX_OK;
}

static int
run_modbus(emu *e)
{
    mb_server v;
    int st;
    memset(&v, 0, sizeof v);
    v.e = e;
    /* --start-on-connect: no sample is due before the first client */
    v.wall0 = mono_s() + (e->o.start_on_connect || e->o.start_on_poll ? 1e9 : 0.0);
    v.mm = modbus_mapping_new(0, 0, (int)max_addr(&e->map, 1), (int)max_addr(&e->map, 0));
    if (!v.mm)
        return sys_error("modbus_mapping_new");
    latch(e, v.mm, &e->s[0], 0);
    st = e->o.mode == MODE_TCP ? run_tcp(&v) : run_rtu(&v);
    if (v.ctx) {
        modbus_set_socket(v.ctx, -1);
        modbus_free(v.ctx);
    }
    modbus_mapping_free(v.mm);
    return st;
}

/* ------------------------------------------------------------------------ */

/* --future-at and --tag-shift-at: the tags they change, made once */
static int
tag_faults(emu *e, const sc_leap_table *lt)
{
    size_t i;
    if (e->o.future_at >= 0.0) {
        for (i = 0; i < e->n && e->s[i].play_s < e->o.future_at; i++)
            ;
        if (i == e->n)
            return fprintf(stderr, PROG ": --future-at after the last sample\n"), -1;
        e->future_i = i;
        e->future = e->s[i];
        if (utc_fields(lt, sc_time_add(e->s[i].t, e->o.future_days * 86400.0), &e->future) < 0)
            return -1;
    }
    if (e->o.shift_at >= 0.0)
        for (i = 0; i < e->n; i++)
            if (e->s[i].play_s >= e->o.shift_at) {
                if (utc_fields(lt, sc_time_add(e->s[i].t, e->o.shift_s), &e->s[i]) < 0)
                    return -1;
                e->st.shifted++;
            }
    return 0;
}

static int
load_all(emu *e)
{
    static sc_leap_table lt;
    char msg[512];
    int use = 0, i;
    if (leapfile_load(NULL, leapfile_today_mjd(), &lt, &use, msg, sizeof msg) == LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return EX_DATA;
    }
    for (i = 0; i < e->o.n_files; i++)
        if ((e->cur_load = i, load_pass(e, e->o.files[i], use ? &lt : NULL)) < 0)
            return EX_DATA;
    fill_rates(e->s, e->n, e->o.gap_s);
    if (tag_faults(e, use ? &lt : NULL) < 0)
        return EX_DATA;
    return load_map(e) < 0 ? EX_DATA : EX_OK;
}

int
main(int argc, char **argv)
{
    static emu e;
    struct sigaction sa;
    int st;
    cli_set_prog(PROG);
    e.o.speed = 1.0;
    e.o.gap_s = 5.0;
    e.o.range_every = 1;
    e.o.target = 1;
    e.o.seed = 1;
    e.o.delay_ms = 1500;
    e.o.reconnect_ms = 500;
    e.o.storm_at = -1.0;  /* off */
    e.o.future_at = e.o.shift_at = -1.0;
    e.o.future_days = 30.0;
    e.o.shift_s = 3600.0;
    for (st = 0; st < EMU_MAX_DOWN; st++)
        e.o.down_for[st] = 3.0;
    e.o.storm_for = 60.0;
    e.o.storm_rate = 11520.0;
    e.o.p_storm_cut = 0.25;
    e.master = e.slave_fd = -1;
    st = parse_args(argc, argv, &e.o);
    if (st == CLI_HELP)
        fputs(usage_text, stdout), fputs(usage_text2, stdout);
    if (st != CLI_RUN)
        return st < 0 ? EX_USAGE : EX_OK;
    e.rng = e.o.seed;
    if ((st = load_all(&e)) != EX_OK)
        return st;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    st = e.o.mode == MODE_SERIAL ? run_serial(&e) : run_modbus(&e);
    write_stats(&e, 1);
    pty_close(&e);
    free(e.s);
    return st;
}
