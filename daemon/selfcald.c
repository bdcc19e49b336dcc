/*
 * selfcald - the selfcal daemon: makes calibration a by-product of normal
 * tracking.  It reads the units (scd_units), detects passes (scd_pass),
 * estimates them off the I/O path (scd_worker), fuses them (scd_fuse),
 * writes corrections back when the policy allows (scd_writeback), keeps
 * its state durable (scd_state), answers selfcalctl (scd_ctl) and talks to
 * systemd (sd_notify).  One single-threaded ppoll loop; signals arrive
 * through a signalfd, so no handler runs anywhere.
 *
 * usage: selfcald [--config FILE] [--stderr] [--replay FILE]... [--stay] [--check]
 *
 * Exit status: 0 stopped by SIGTERM/SIGINT or replay finished; 1 start-up
 * failure (configuration, state, ports: the message says which, with
 * FILE:LINE for configuration errors); 2 usage error; 3 another selfcald
 * runs on the same state directory (its lock) or control socket: nothing
 * of it was touched.
 */
#define _GNU_SOURCE /* ppoll */
#include <errno.h>
#include <getopt.h>
#include <malloc.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/signalfd.h>
#include <time.h>
#include <unistd.h>

#include "scd_capture.h"
#include "scd_conf.h"
#include "selfcal/version.h"
#include "scd_ctl.h"
#include "scd_camp.h"
#include "scd_eop.h"
#include "scd_fuse.h"
#include "scd_met.h"
#include "scd_net.h"
#include "scd_points.h"
#include "scd_log.h"
#include "scd_notify.h"
#include "scd_pass.h"
#include "scd_state.h"
#include "scd_units.h"
#include "scd_worker.h"
#include "scd_writeback.h"
#include "selfcal/status.h"

#define MAX_FDS 64
#define REPLAY_CHUNK 4000      /* samples fed per loop turn in replay */

static const char usage_text[] =
    "usage: selfcald [--config FILE] [--stderr] [--replay FILE]...\n"
    "  --config FILE  configuration (default " SCD_CONF_DEFAULT_PATH ")\n"
    "  --stderr       log to stderr instead of syslog\n"
    "  --replay FILE  feed a recorded pass (observation CSV) through the same\n"
    "                 pass / estimation / fusion / write-back path instead of\n"
    "                 live units; repeatable; exits when all are done\n"
    "  --stay         after the replay, keep serving until SIGTERM\n"
    "  --check        check the configuration and exit (0 valid, 1 not)\n"
    "  -h, --help     this text;  --version  the version\n"
    "Options take their value as the next argument or after '='.\n"
    "Exit status: 0 stopped or replay done; 1 start-up failure; 2 usage;\n"
    "3 another selfcald holds the state directory or the control socket.\n"
    "Every key at its default: " SCD_CONF_EXAMPLE_PATH "; selfcald.conf(5).\n";

typedef struct {
    const char *config;
    int to_stderr, check, stay, n_replay;
    const char *replay[64];
} opts;

static struct {
    int sfd;
    int quit;
    int replay, replay_wait, replay_done;
    double t_mono, t_real;     /* clock pair of the last turn (jump detection) */
    double next_status;
} M;

/* one line "selfcald: <before>ARG<after>" (an option without its
 * "=value") and the --help hint; -1 */
static int
usage_error(const char *before, const char *arg, const char *after)
{
    int n = (int)(strncmp(arg, "--", 2) ? strlen(arg) : strcspn(arg, "="));
    fprintf(stderr, "selfcald: %s%.*s%s\n(selfcald --help for the options)\n", before, n, arg,
            after);
    return -1;
}

/* 0 run, 1 help or version printed, -1 usage error */
static int
parse_args(int argc, char **argv, opts *o)
{
    enum { OPT_CONFIG = 256, OPT_REPLAY, OPT_STDERR, OPT_STAY, OPT_CHECK, OPT_VERSION };
    static const struct option lo[] = {
        {"config", required_argument, NULL, OPT_CONFIG},
        {"replay", required_argument, NULL, OPT_REPLAY},
        {"stderr", no_argument, NULL, OPT_STDERR}, {"stay", no_argument, NULL, OPT_STAY},
        {"check", no_argument, NULL, OPT_CHECK}, {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, OPT_VERSION}, {NULL, 0, NULL, 0}};
    int c;
    memset(o, 0, sizeof(*o));
    o->config = SCD_CONF_DEFAULT_PATH;
    opterr = 0;   /* our own one-line messages */
    while ((c = getopt_long(argc, argv, "+:h", lo, NULL)) != -1) {
        switch (c) {
        case 'h': return fputs(usage_text, stdout), 1;
        case OPT_VERSION: return printf("selfcald (selfcal) %s\n", SELFCAL_VERSION_STRING), 1;
        case OPT_STDERR: o->to_stderr = 1; break;
        case OPT_STAY: o->stay = 1; break;
        case OPT_CHECK: o->check = o->to_stderr = 1; break;
        case OPT_CONFIG: o->config = optarg; break;
        case OPT_REPLAY:
            if (o->n_replay == 64)
                return usage_error("--replay ", optarg, ": at most 64 replays");
            o->replay[o->n_replay++] = optarg;
            break;
        case ':': return usage_error("", argv[optind - 1], " needs a value");
        default:   /* '?': unknown, or a value given to a flag */
            if (optopt >= OPT_STDERR || optopt == 'h')
                return usage_error("", argv[optind - 1], " takes no value");
            if (optopt)
                return fprintf(stderr, "selfcald: unknown option '-%c'\n(selfcald --help for "
                               "the options)\n", optopt), -1;
            return usage_error("unknown option '", argv[optind - 1], "'");
        }
    }
    if (optind < argc)
        return usage_error("unexpected argument '", argv[optind], "'");
    return 0;
}

static double
clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int
signals_init(void)
{
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGTERM);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGHUP);
    signal(SIGPIPE, SIG_IGN);
    if (sigprocmask(SIG_BLOCK, &s, NULL) < 0)
        return -1;
    M.sfd = signalfd(-1, &s, SFD_NONBLOCK | SFD_CLOEXEC);
    return M.sfd < 0 ? -1 : 0;
}

static void
reload(void)
{
    char err[SCD_CONF_MSG_MAX];
    const scd_config *c;
    scd_notify_reloading(0);
    if (scd_conf_reload(err, sizeof(err)) < 0) {
        scd_log_fault(SCD_F_CONFIG, "reload refused, old configuration kept: %s", err);
    } else {
        c = scd_conf_get();
        scd_log_set_level(c->log_level);
        scd_pass_conf(c);
        scd_writeback_conf(c);
        scd_camp_conf(c);
        scd_eop_conf(c);
        scd_met_conf(c);
        scd_units_conf(c);
        scd_capture_conf(c);
        scd_net_conf(c);
        scd_log(LOG_NOTICE, "configuration reloaded from %s", c->path);
    }
    scd_notify_reloading(1);
}

static void
handle_signals(void)
{
    struct signalfd_siginfo si;
    while (read(M.sfd, &si, sizeof(si)) == (ssize_t)sizeof(si)) {
        if (si.ssi_signo == SIGHUP)
            reload();
        else
            M.quit = 1;
    }
}

/* the wall clock moving differently from the monotonic one: a step */
static void
check_clock(void)
{
    double m = clock_s(CLOCK_MONOTONIC), r = clock_s(CLOCK_REALTIME);
    double jump = (r - M.t_real) - (m - M.t_mono);
    if (M.t_mono > 0 && fabs(jump) > 1.0) {
        scd_log_fault(SCD_F_CLOCK, "host clock stepped by %+.3f s", jump);
        scd_pass_clock_step(jump);
    }
    M.t_mono = m;
    M.t_real = r;
}

static void
status_line(void)
{
    scd_pass_status ps;
    char s[200];
    scd_pass_get_status(&ps);
    snprintf(s, sizeof(s), "%s; %lu passes, %lu estimated", ps.active ? "in a pass" : "idle",
             ps.passes_ended, ps.passes_estimated);
    scd_notify_status(s);
}

/* replay: one file at a time; after each, wait until its pass has been
 * estimated and any write-back done, as between two real passes */
static void
replay_turn(void)
{
    scd_wb_status ws;
    int r;
    if (M.replay_done)
        return;
    if (M.replay_wait) {
        scd_writeback_status(&ws);
        /* the next file once this one's passes are estimated, the
         * campaign updated and its write made: a replay gives the answers
         * of a live run whose passes are hours apart */
        if (!scd_pass_busy() && !scd_camp_busy() && !ws.have_pending)
            M.replay_wait = 0;
        return;
    }
    r = scd_units_replay_step(REPLAY_CHUNK);
    if (r == 0) {
        scd_pass_flush();
        M.replay_wait = 1;
    } else if (r < 0) {
        M.replay_done = 1;
    }
}

static int
collect_fds(struct pollfd *fds, int *n_ctl, int *n_units, int *n_met, int *n_net)
{
    int n = 0;
    fds[n].fd = M.sfd;
    fds[n++].events = POLLIN;
    fds[n].fd = scd_worker_fd();
    fds[n++].events = POLLIN;
    fds[n].fd = scd_camp_fd();
    fds[n++].events = POLLIN;
    *n_ctl = scd_ctl_pollfds(fds + n, MAX_FDS - n);
    n += *n_ctl;
    *n_units = scd_units_pollfds(fds + n, MAX_FDS - n);
    n += *n_units;
    *n_met = scd_met_pollfds(fds + n, MAX_FDS - n);
    n += *n_met;
    *n_net = scd_net_pollfds(fds + n, MAX_FDS - n);
    return n + *n_net;
}

static int
timeout_ms(void)
{
    int t = 500, u = scd_units_timeout_ms(), w = scd_notify_tick(), m = scd_met_timeout_ms();
    int q = scd_net_timeout_ms();
    if (M.replay && !M.replay_done && !M.replay_wait)
        return 0;
    if (u >= 0 && u < t)
        t = u;
    if (w >= 0 && w < t)
        t = w;
    if (m >= 0 && m < t)
        t = m;
    if (q >= 0 && q < t)
        t = q;
    return t;
}

static void
loop_turn(void)
{
    struct pollfd fds[MAX_FDS];
    int n_ctl, n_units, n_met, n_net;
    int n = collect_fds(fds, &n_ctl, &n_units, &n_met, &n_net), t = timeout_ms();
    struct timespec ts = {t / 1000, (long)(t % 1000) * 1000000L};
    if (ppoll(fds, (nfds_t)n, &ts, NULL) < 0 && errno != EINTR) {
        scd_log(LOG_ERR, "ppoll: %s", strerror(errno));
        return;
    }
    check_clock();
    if (fds[0].revents)
        handle_signals();
    if (fds[1].revents)
        scd_pass_results();
    if (fds[2].revents) {
        scd_camp_results();
        scd_ctl_archive_campaign();
    }
    scd_ctl_handle(fds + 3, n_ctl);
    scd_units_handle(fds + 3 + n_ctl, n_units);
    scd_met_handle(fds + 3 + n_ctl + n_units, n_met);
    scd_net_handle(fds + 3 + n_ctl + n_units + n_met, n_net);
    scd_units_tick();
    scd_met_tick();
    scd_net_tick();
    if (scd_units_went_quiet())
        scd_pass_flush();
    if (M.replay)
        replay_turn();
    {
        scd_pass_status ps;
        scd_pass_get_status(&ps);
        scd_writeback_tick(ps.active);  /* writes only between passes */
        scd_capture_tick(ps.active);    /* rotates between passes */
    }
    if (clock_s(CLOCK_MONOTONIC) >= M.next_status) {
        scd_state_tick();
        scd_eop_tick();
        status_line();
        M.next_status = clock_s(CLOCK_MONOTONIC) + scd_conf_get()->status_interval_s;
    }
}

/* the order tells the architecture: configuration and logging; durable
 * state; the fusion rebuilt from it; the units and their corrections; the
 * write-back (reconciled with the unit); the worker; pass detection; the
 * control socket; and only then READY */
static int
start(const opts *o)
{
    char err[SCD_CONF_MSG_MAX];
    const scd_config *c;
    int i;
    scd_log_init(LOG_INFO, o->to_stderr);
    /* blocked before any thread exists, so that every thread inherits the
     * mask and the signals reach only the signalfd */
    if (signals_init() < 0)
        return scd_log(LOG_ERR, "signalfd: %s", strerror(errno)), -1;
    if (scd_conf_init(o->config, err, sizeof(err)) < 0)
        return scd_log(LOG_ERR, "%s", err), -1;
    c = scd_conf_get();
    if (o->check)
        return 1;
    scd_log_set_level(c->log_level);
    sc_gsl_quiet();
#ifdef M_MMAP_THRESHOLD
    /* glibc: every block of 128 KiB or more (a pass's copies in the
     * worker) is its own mapping, returned to the system when freed.  Set
     * explicitly, this also stops glibc from raising the threshold after
     * the first such free, which would keep every later pass's copies in
     * the heap for good (resident memory growing by a pass copy or two) */
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
    if ((i = scd_state_init(c->state_dir, err, sizeof(err))) < 0)
        return scd_log(LOG_ERR, "state: %s", err), i == -2 ? -2 : -1;
    if (scd_fuse_init(c) < 0)
        return scd_log(LOG_ERR, "fusion: bad configuration"), -1;
    if (scd_eop_init(c) < 0)
        return scd_log(LOG_ERR, "eop: start-up failed"), -1;
    if (scd_met_init(c) < 0)
        return scd_log(LOG_ERR, "met: start-up failed"), -1;
    if (scd_points_init(c->state_dir, c->camp_span_days * 86400.0,
                        scd_camp_stored_last(c->state_dir), err, sizeof(err)) < 0)
        return scd_log(LOG_ERR, "campaign points: %s", err), -1;
    if (scd_units_init(c, scd_pass_feed, NULL) < 0)
        return -1;
    for (i = 0; i < o->n_replay; i++)
        if (scd_units_replay_add(o->replay[i]) < 0)
            return scd_log(LOG_ERR, "replay: too many files"), -1;
    if (scd_writeback_init(c) < 0 || scd_worker_init(c->worker_queue, NULL, NULL) < 0 ||
        scd_pass_init(c) < 0 || (i = scd_ctl_init(c)) < 0)
        return scd_log(LOG_ERR, "start-up failed"), i == -2 ? -2 : -1;
    if (scd_camp_init(c) < 0)
        return scd_log(LOG_ERR, "campaign: start-up failed"), -1;
    if (scd_net_init(c) < 0)
        return scd_log(LOG_ERR, "net: start-up failed"), -1;
    scd_notify_init();
    scd_notify_ready("started");
    scd_log(LOG_NOTICE, "started: %d passes and %d corrections on record, write-back %s",
           scd_state_n_passes(), scd_state_n_corr(),
           c->wb.mode == SC_WB_AUTO ? "auto" : c->wb.mode == SC_WB_PROPOSE ? "propose" : "off");
    return 0;
}

static void
stop(void)
{
    scd_notify_fini();
    scd_ctl_fini();
    /* passes already handed over are estimated and recorded first */
    while (scd_worker_busy()) {
        struct pollfd p = {scd_worker_fd(), POLLIN, 0};
        poll(&p, 1, 100);
        scd_pass_results();
    }
    scd_worker_fini();
    /* a campaign solve in progress is waited for (seconds; its result is
     * not used: the campaign is recomputed from the stored points at the
     * next start) */
    scd_camp_fini();
    scd_net_fini();
    scd_pass_fini();
    scd_writeback_fini();
    scd_units_fini();
    scd_fuse_fini();
    scd_points_fini();
    scd_met_fini();
    scd_eop_fini();
    scd_state_tick();
    scd_state_fini();
    scd_conf_fini();
    scd_log(LOG_NOTICE, "stopped");
    scd_log_fini();
}

int
main(int argc, char **argv)
{
    opts o;
    int st = parse_args(argc, argv, &o);
    if (st != 0)
        return st > 0 ? 0 : 2;
    if ((st = start(&o)) != 0)
        return st > 0 ? 0 : st == -2 ? 3 : 1;
    M.replay = o.n_replay > 0;
    while (!M.quit && !(M.replay && !o.stay && M.replay_done && !scd_pass_busy()))
        loop_turn();
    stop();
    return 0;
}
