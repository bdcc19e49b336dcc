/*
 * selfcalctl - talk to selfcald over its control socket.
 *
 * usage: selfcalctl [--socket PATH] [--json] [--timeout S] [--interval S] COMMAND
 *   COMMAND: status | passes | corrections | campaign | reports | report ID
 *            | approve | pause | resume
 *            | watch [--interval S] (status every S seconds until interrupted)
 *
 * Exit status: 0 the daemon answered, and for approve / pause / resume
 * confirmed that it acted; 1 the daemon refused (approve with no proposal,
 * under an alarm, or no longer allowed by the policy; a request it does
 * not understand); 2 usage error; 3 daemon unreachable: the socket cannot
 * be connected (missing, permission: the user must be in the socket's
 * group), no whole reply within the timeout (a stopped or stuck daemon),
 * the connection closed without a reply, or the daemon too busy.  Never 0
 * unless the daemon confirmed: a silent close is not an answer.
 *
 * Actions are always asked as "COMMAND json": their answer, {"ok": true |
 * false, "message": "..."}, says whether the daemon acted; in text mode
 * the message is printed.  SIGPIPE is ignored (a daemon that closes early
 * is an error to report, not a reason to die silently).
 */
#define _GNU_SOURCE /* MSG_NOSIGNAL on old glibc */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

#define DEFAULT_SOCKET "/run/selfcal/control.sock"
#define DEFAULT_TIMEOUT_S 10.0

enum { EXIT_OK = 0, EXIT_REFUSED = 1, EXIT_USAGE = 2, EXIT_UNREACHABLE = 3 };

static const char usage_text[] =
    "usage: selfcalctl [--socket PATH] [--json] [--timeout S] [--interval S] COMMAND\n"
    "  status       units, link health, time sync, current pass, last and fused\n"
    "               estimates, write-back state, fault counters\n"
    "  passes       every recorded pass and its estimate\n"
    "  corrections  the history of corrections written\n"
    "  campaign     the latest campaign update: terms with formal and consider\n"
    "               sigmas and observability verdicts, clusters and link\n"
    "               decisions, per-pass residuals\n"
    "  reports      the passes whose report is archived, and where\n"
    "  report ID    one pass's record and its archived report (report.html,\n"
    "               report.json, preprocessing.json, pass.tdm)\n"
    "  approve      write the proposed correction (write-back mode propose)\n"
    "  pause        stop writing corrections\n"
    "  resume       allow writing again (clears a write-back alarm)\n"
    "  watch        status, refreshed every --interval S seconds (default 2)\n"
    "               until interrupted; a daemon that does not answer is said\n"
    "               and retried\n"
    "  --socket PATH  control socket (default " DEFAULT_SOCKET ")\n"
    "  --json         one JSON object instead of text\n"
    "  --interval S   watch: seconds between refreshes, (0.2, 3600]\n"
    "  --timeout S    give up when the daemon has not answered within S seconds\n"
    "                 (default 10)\n"
    "  -h, --help     this text;  --version  the version\n"
    "Options may come before or after the command; a value as the next argument\n"
    "or after '='.\n"
    "Exit status: 0 ok (an action confirmed by the daemon); 1 refused by the daemon;\n"
    "2 usage; 3 daemon unreachable (no connection, no reply within the timeout, busy).\n";

static const char *const commands[] = {"status", "passes", "corrections", "campaign", "reports",
                                       "report", "approve", "pause", "resume"};
#define N_COMMANDS 9
#define CMD_REPORT 5           /* report ID: the one with an argument */
#define FIRST_ACTION 6         /* approve, pause, resume: the daemon acts */

typedef struct {
    char *p;
    size_t n, cap;
} reply;

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int
unreachable(const char *path, const char *what, int err)
{
    fprintf(stderr, "selfcalctl: daemon unreachable: %s: %s%s%s\n", path, what,
            err ? ": " : "", err ? strerror(err) : "");
    return EXIT_UNREACHABLE;
}

/* connect and send the request, each bounded by the timeout (a Unix
 * socket's connect waits while the daemon's backlog is full) */
static int
connect_send(const char *path, const char *req, double timeout_s, int *fdp)
{
    struct sockaddr_un a;
    struct timeval tv;
    int fd;
    size_t len = strlen(req);
    memset(&a, 0, sizeof(a));
    a.sun_family = AF_UNIX;
    memcpy(a.sun_path, path, strlen(path) + 1);
    if ((fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0)) < 0)
        return unreachable(path, "socket", errno);
    tv.tv_sec = (time_t)timeout_s;
    tv.tv_usec = (suseconds_t)((timeout_s - (double)tv.tv_sec) * 1e6);
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
    if (connect(fd, (struct sockaddr *)&a, sizeof(a)) < 0) {
        int e = errno;
        close(fd);
        return unreachable(path, e == EAGAIN || e == EINPROGRESS ? "connect timed out"
                                                                 : "connect", e);
    }
    if (send(fd, req, len, MSG_NOSIGNAL) != (ssize_t)len) {
        int e = errno;
        close(fd);
        return unreachable(path, "request not sent", e);
    }
    *fdp = fd;
    return EXIT_OK;
}

/* the whole reply, until the daemon closes, within the deadline.  A reset
 * after the reply (the daemon closed with our request unread) ends it as
 * a close does */
static int
read_reply(int fd, const char *path, double deadline, reply *r)
{
    for (;;) {
        struct pollfd p = {fd, POLLIN, 0};
        double left = deadline - mono_s();
        ssize_t k;
        if (left <= 0)
            return unreachable(path, "no reply within the timeout (daemon stopped or stuck?)",
                               0);
        if (poll(&p, 1, (int)(left * 1e3) + 1) < 0) {
            if (errno == EINTR)
                continue;
            return unreachable(path, "poll", errno);
        }
        if (!p.revents)
            continue;
        if (r->cap - r->n < 4096) {
            char *q = realloc(r->p, r->cap * 2 + 8192);
            if (!q)
                return unreachable(path, "reply too large", ENOMEM);
            r->p = q;
            r->cap = r->cap * 2 + 8192;
        }
        k = recv(fd, r->p + r->n, r->cap - r->n - 1, 0);
        if (k > 0) {
            r->n += (size_t)k;
            continue;
        }
        if (k == 0 || errno == ECONNRESET)
            break;
        if (errno != EINTR && errno != EAGAIN)
            return unreachable(path, "read", errno);
    }
    r->p[r->n] = '\0';
    return EXIT_OK;
}

/* the "message" of an action's JSON answer, in place */
static const char *
message_of(char *json)
{
    char *m = strstr(json, "\"message\": \""), *e;
    if (!m)
        return json;
    m += 12;
    if ((e = strrchr(m, '"')) != NULL)
        *e = '\0';
    return m;
}

/* what the reply says: printed; the exit status */
static int
judge(const char *path, const char *cmd, int action, int json, reply *r)
{
    if (r->n == 0)
        return unreachable(path, "the connection closed without a reply", 0);
    if (r->p[r->n - 1] != '\n' || memchr(r->p, '\0', r->n))
        return unreachable(path, "the reply was cut short", 0);
    if (!strncmp(r->p, "error: busy", 11))
        return unreachable(path, r->p + 7, 0);
    if (!strncmp(r->p, "error: ", 7)) {
        fprintf(stderr, "selfcalctl: %s: the daemon refused the request: %s", cmd, r->p + 7);
        return EXIT_REFUSED;
    }
    if (!action && !strncmp(r->p, "refused: ", 9)) {
        fprintf(stderr, "selfcalctl: %s: %s", cmd, r->p + 9);
        return EXIT_REFUSED;
    }
    if (!action) {
        fwrite(r->p, 1, r->n, stdout);
        return !strncmp(r->p, "{\"ok\": false", 12) ? EXIT_REFUSED : EXIT_OK;
    }
    if (json)
        fwrite(r->p, 1, r->n, stdout);
    if (!strncmp(r->p, "{\"ok\": true", 11)) {
        if (!json)
            printf("%s\n", message_of(r->p));
        return EXIT_OK;
    }
    if (!strncmp(r->p, "{\"ok\": false", 12)) {
        fprintf(stderr, "selfcalctl: %s: %s\n", cmd, message_of(r->p));
        return EXIT_REFUSED;
    }
    return unreachable(path, "the daemon's answer does not say whether it acted", 0);
}

static int
talk(const char *path, int k, const char *arg, int json, double timeout_s)
{
    char req[96];
    reply r = {NULL, 0, 0};
    int fd = -1, action = k >= FIRST_ACTION, st;
    double deadline = mono_s() + timeout_s;
    snprintf(req, sizeof(req), "%s%s%s%s\n", commands[k], arg ? " " : "", arg ? arg : "",
             json || action ? " json" : "");
    if ((st = connect_send(path, req, timeout_s, &fd)) != EXIT_OK)
        return st;
    st = read_reply(fd, path, deadline, &r);
    close(fd);
    if (st == EXIT_OK)
        st = judge(path, commands[k], action, json, &r);
    free(r.p);
    if (fflush(stdout) != 0 && st == EXIT_OK) {
        fprintf(stderr, "selfcalctl: stdout: %s\n", strerror(errno));
        st = EXIT_REFUSED;
    }
    return st;
}

/* watch: status again and again, the screen cleared before each (a
 * terminal), until SIGINT / SIGTERM */
static volatile sig_atomic_t watch_stop;
static void on_stop(int sig) { (void)sig; watch_stop = 1; }

static int
watch(const char *path, int json, double timeout_s, double interval_s)
{
    int tty = isatty(STDOUT_FILENO);
    signal(SIGINT, on_stop);
    signal(SIGTERM, on_stop);
    while (!watch_stop) {
        struct timespec ts;
        time_t now = time(NULL);
        struct tm tm;
        char t[32];
        int st;
        gmtime_r(&now, &tm);
        strftime(t, sizeof(t), "%Y-%m-%dT%H:%M:%SZ", &tm);
        if (tty)
            fputs("\033[H\033[2J", stdout);
        if (!json)
            printf("selfcalctl watch: %s (every %g s; Ctrl-C ends)\n", t, interval_s);
        fflush(stdout);
        st = talk(path, 0, NULL, json, timeout_s);
        if (st == EXIT_UNREACHABLE)
            printf("(the daemon did not answer: retrying)\n");
        fflush(stdout);
        ts.tv_sec = (time_t)interval_s;
        ts.tv_nsec = (long)((interval_s - (double)ts.tv_sec) * 1e9);
        nanosleep(&ts, NULL);
    }
    return EXIT_OK;
}

/* one line "selfcalctl: what 'arg'" and the --help hint; EXIT_USAGE */
static int
bad_usage(const char *what, const char *arg)
{
    cli_usage_error("%s%s%s%s", what, arg ? " '" : "", arg ? arg : "", arg ? "'" : "");
    return EXIT_USAGE;
}

typedef struct {
    const char *path, *cmd, *arg;
    double timeout_s, interval_s;
    int json;
} ctl_opts;

static const cli_opt ctl_options[] = {
    {"--socket", 0, CLI_VALUE}, {"--timeout", 0, CLI_VALUE}, {"--interval", 0, CLI_VALUE},
    {"--json", 0, CLI_FLAG}, CLI_OPT_END};

/* options anywhere; the first operand the command, a second one only
 * for report (its ID) */
static int
on_option(void *ctx, const char *opt, const char *v)
{
    ctl_opts *o = ctx;
    char *end;
    if (!opt) {
        if (!o->cmd)
            o->cmd = v;
        else if (!strcmp(o->cmd, "report") && !o->arg)
            o->arg = v;
        else
            return bad_usage("bad argument", v), -1;
    } else if (!strcmp(opt, "--json")) {
        o->json = 1;
    } else if (!strcmp(opt, "--socket")) {
        o->path = v;
    } else if (!strcmp(opt, "--timeout")) {
        o->timeout_s = strtod(v, &end);
        if (*end || end == v || !(o->timeout_s > 0 && o->timeout_s <= 3600))
            return bad_usage("--timeout: not a number of seconds in (0, 3600]:", v), -1;
    } else {   /* --interval */
        o->interval_s = strtod(v, &end);
        if (*end || end == v || !(o->interval_s > 0.2 && o->interval_s <= 3600))
            return bad_usage("--interval: not a number of seconds in (0.2, 3600]:", v), -1;
    }
    return 0;
}

int
main(int argc, char **argv)
{
    ctl_opts o = {DEFAULT_SOCKET, NULL, NULL, DEFAULT_TIMEOUT_S, 2.0, 0};
    const char *path, *cmd, *arg;
    double timeout_s, interval_s;
    int k, json, st;
    cli_set_prog("selfcalctl");
    signal(SIGPIPE, SIG_IGN);
    st = cli_parse(argc, argv, ctl_options, on_option, &o);
    if (st == CLI_HELP)
        fputs(usage_text, stdout);
    if (st != CLI_RUN)
        return st < 0 ? EXIT_USAGE : EXIT_OK;
    path = o.path, cmd = o.cmd, arg = o.arg, json = o.json;
    timeout_s = o.timeout_s, interval_s = o.interval_s;
    if (strlen(path) >= sizeof(((struct sockaddr_un *)0)->sun_path))
        return bad_usage("socket path too long:", path);
    if (cmd && !strcmp(cmd, "watch"))
        return watch(path, json, timeout_s, interval_s);
    if (cmd && !strcmp(cmd, "report")) {
        /* a pass id: digits only (it goes into the request line) */
        if (!arg || !arg[0] || strspn(arg, "0123456789") != strlen(arg) || strlen(arg) > 12)
            return bad_usage("report: a pass id (digits) is needed, got", arg ? arg : "nothing");
        return talk(path, CMD_REPORT, arg, json, timeout_s);
    }
    for (k = 0; cmd && k < N_COMMANDS; k++)
        if (!strcmp(cmd, commands[k]))
            return talk(path, k, NULL, json, timeout_s);
    return bad_usage(cmd ? "unknown command" : "no command", cmd);
}
