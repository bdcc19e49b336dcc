/*
 * selfcal-netd - the network solver: radars publish their pass records
 * and descriptions to an MQTT 5 broker (docs/net-schema.md); this program
 * subscribes, keeps them in an idempotent store (support/netstore.h),
 * solves the multi-radar campaign (sc_camp_solve, selfcal/campaign.h) once
 * the messages settle, and publishes each radar's corrections, retained.
 * With --publish it is instead a radar's publisher: the passes of
 * recorded files, cut and preprocessed exactly as selfcal-campaign does
 * (tools/common/campaign_in.c), go out as pass records.  With --offline
 * DIR it solves saved messages without a broker.
 *
 * The broker: libmosquitto, MQTT 5, QoS 1, a fixed client id with a
 * persistent session (clean start off, a session expiry), so messages
 * published while this program is away wait for it on the broker.
 *
 * Exit status: 0 done (solved and published; with --publish every message
 * acknowledged); 1 bad input data or a solve that failed; 2 usage error;
 * 3 the broker refused or could not be reached; 6 internal error.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mosquitto.h>
#include <mqtt_protocol.h>

#include "campaign_in.h"
#include "cli.h"
#include "leapfile.h"
#include "models.h"
#include "netmsg.h"
#include "netq.h"
#include "netstore.h"
#include "prepopts_cli.h"
#include "textfile.h"
#include "selfcal/selfcal.h"

#define PROG "selfcal-netd"
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2, EX_BROKER = 3, EX_INTERNAL = 6 };
#define TOPIC_MAX 256
#define NETD_CACHE 256            /* clusters whose linearisation --rolling keeps */
#define NETD_GROUP_CACHE 64       /* ... per neighbourhood (a radar's own) */

static const char usage_text[] =
    "usage: " PROG " [broker options] [solver options]\n"
    "       " PROG " --publish --radar NAME=LAT,LON,H[,ref] [options] FILE[@RADAR[@SAT]] ...\n"
    "       " PROG " --offline DIR [solver options]\n"
    "\n"
    "The network solver of several radars calibrating each other through an\n"
    "MQTT 5 broker (docs/net-schema.md).  It subscribes to PREFIX/+/desc (the\n"
    "radars' descriptions, retained) and PREFIX/+/pass/+ (their pass records),\n"
    "keeps each pass once by (radar, pass id), and when no message has come\n"
    "for --settle seconds solves every radar's terms in one campaign\n"
    "(selfcal/campaign.h: passes of one satellite linked through the\n"
    "dynamics, a reference radar's terms held) and publishes each radar's\n"
    "corrections to PREFIX/RADAR/corr (retained, QoS 1).  A duplicate or a\n"
    "reordered message changes nothing.\n"
    "\n"
    "Broker:\n"
    "  --host HOST         the broker (default 127.0.0.1)\n"
    "  --port N            its port (default 1883; 8883 is usual with TLS)\n"
    "  --client-id ID      the MQTT client id of the persistent session\n"
    "                      (default selfcal-netd, or selfcal-pub-RADAR)\n"
    "  --prefix P          the topic prefix (default selfcal/v1)\n"
    "  --password-file F   a file whose first line is USER:PASSWORD\n"
    "  --cafile F          TLS: the CA certificate(s) the broker's must chain to\n"
    "  --cert F, --key F   TLS: this client's certificate and key (PEM)\n"
    "  --session-expiry S  how long the broker keeps the session while this\n"
    "                      client is away (default 604800 s)\n"
    "Solver:\n"
    "  --reference RADAR   that radar is the reference (every term held); without\n"
    "                      it, the radars whose description says so\n"
    "  --terms LIST        terms estimated for every radar, e.g. R0,IA,IE or zero\n"
    "                      or all (default: each description's)\n"
    "  --consider TERM=SIGMA  the uncertainty a held term adds to the consider\n"
    "                      sigmas (m, mrad, ppm, ms; repeatable): every radar's\n"
    "                      (the publisher: in its descriptions).  DT needs one,\n"
    "                      e.g. DT=1, to be estimated\n"
    "  --settle S          solve when no message has come for S seconds (default 2)\n"
    "  --once              solve once, publish, and exit (with --min-passes)\n"
    "  --min-passes N      with --once: wait for at least N passes (default 1)\n"
    "  --timeout S         give up after S seconds (default 0: never; with --once\n"
    "                      300)\n"
    "  --json OUT          the solution (each radar's corrections) as JSON ('-'\n"
    "                      stdout)\n"
    "  --offline DIR       no broker: solve the messages saved in DIR (*.json)\n"
    "  --span-days D       solve the passes that end within D days of the newest\n"
    "                      one's end (default 3, as selfcald's campaign; 0 all)\n"
    "  --link-window REVS  as selfcal-campaign (default 2)\n"
    "  --stm-degree N      the STM's gravity gradient to degree N (12; 0 all)\n"
    "  --campaign-iter N   the campaign's iteration limit (default 40)\n"
    "  --no-gate           keep every link\n"
    "  --rolling           keep each cluster's linearisation between updates and\n"
    "                      solve only what changed (sc_camp_update: within 1e-3\n"
    "                      sigma of a full solve; default: every update in full)\n"
    "  --each-pass         with --offline: one update per pass in time order, as\n"
    "                      they would arrive, each timed (the cost per update)\n"
    "  --group N           a network of more than N radars (1-4, default 4, the\n"
    "                      campaign's limit) is solved in neighbourhoods: each\n"
    "                      radar's terms from a campaign of it, the references\n"
    "                      and the radars sharing the most passes with it, N in\n"
    "                      all; a new pass updates its radar's neighbourhood\n";

/* split from usage_text: C99 caps a literal at 4095 characters */
static const char usage_more[] =
    "Models (both modes, as selfcal-campaign):\n"
    "  --gravity MODEL     two-body | j2 | zonal6 | 20x20 | 40x40 (default 20x20)\n"
    "  --no-sun-moon       --no-light-time   --tag receive|transmit|bounce\n"
    "  --eop FILE          IERS Earth orientation (default: each pass record's)\n"
    "  --leap-seconds FILE --edit-k K (default 5)\n"
    "  --sigma R_M,A_MRAD,E_MRAD  per-sample noise (default 5,0.14,0.14)\n"
    "Publisher (--publish):\n"
    "  --publish           publish the passes of the FILEs and each radar's\n"
    "                      description, then exit when all are acknowledged\n"
    "  --radar NAME=LAT_DEG,LON_DEG,H_M[,ref]  a radar and its site\n"
    "  --normal-points S[,MIN_OBS]  the passes as normal points of S seconds\n"
    "  --pipeline, --config FILE, --prep SECTION.KEY=VALUE  the preprocessing\n"
    "  --arc-gap S         a gap longer than S seconds ends a pass\n"
    "  --revision N        the records' revision (default 0)\n"
    "  --store DIR         also write every message to DIR (RADAR@desc.json,\n"
    "                      RADAR@pass@ID.json); the solver: read DIR at start-up\n"
    "                      and write there every message it accepts\n"
    "  --queue DIR         write each message to DIR first and remove it when the\n"
    "                      broker has acknowledged it; what is left there (the\n"
    "                      broker down, the run killed) is sent again at the next\n"
    "                      run, with this run's messages\n"
    "  --retry-for S       an unreachable broker tried again every second for S\n"
    "                      seconds (default 0: exit 3 at once)\n"
    "  --no-broker         only --store or --queue, publish nothing\n"
    "  -q, --quiet         only errors   -h, --help   --version\n"
    "Options take their value as the next argument or after '='.\n"
    "\n"
    "Exit status: 0 done; 1 bad input data or a failed solve; 2 usage error;\n"
    "3 the broker refused the connection or could not be reached; 6 internal\n"
    "error.\n";

typedef struct {
    /* broker */
    const char *host, *client_id, *prefix, *pwfile, *cafile, *cert, *key;
    int port, session_expiry;
    /* modes */
    int publish, no_broker, once, quiet;
    const char *offline, *store, *json_path;
    long revision;
    /* solver */
    char reference[NETMSG_ID_MAX];
    unsigned terms;
    double consider[SC_CT_N];     /* --consider, SI (0: not given) */
    int terms_given, min_passes, stm_degree, camp_iter, no_gate;
    double settle_s, timeout_s, link_window, span_days;
    campin in;                    /* the models, and the publisher's input */
    /* state */
    struct mosquitto *m;
    netstore st;
    int connected, refused, n_out, n_pub_refused, stop;
    int ever_connected, failed_connects, sessions_lost;
    /* --rolling: the campaign's cache of cluster linearisations kept
     * between updates (sc_camp_update), cleared when the first pass (the
     * force template's epoch) changes */
    int rolling, each_pass, n_clusters;
    /* neighbourhood solves (--group): the group size; the radars whose
     * passes changed since the last solve (by id); each radar's last
     * corrections (the broker's retained state); with --rolling, a cache
     * per centre radar; the corrections published so far */
    int group, n_dirty, all_dirty, n_last, n_gc;
    char dirty_radar[NETSTORE_MAX_RADARS][NETMSG_ID_MAX];
    struct last_corr { char radar[NETMSG_ID_MAX]; char *text; size_t len; }
        last[NETSTORE_MAX_RADARS];
    struct group_cache { char radar[NETMSG_ID_MAX]; sc_camp_cache cache; sc_camp_lin *lin;
                         sc_epoch first; } *gc;
    const sc_camp_cache *last_cache;
    long n_corr_out;
    double corr_bytes_out;
    /* the publisher's queue (--queue DIR): what was sent, by message id */
    const char *queue;
    double retry_for_s;
    int resend, n_pending, n_sent;
    struct sent_msg { int mid; char name[NETQ_NAME_MAX]; } *sent;
    sc_camp_cache cache;
    sc_camp_lin *lin;
    sc_epoch cache_first;
    double t_last_msg;
    int dirty;
    uint64_t solved_key;
    char solution[NETMSG_ID_MAX];
    int solved_ok;
} netd;

static volatile sig_atomic_t got_signal;

static void
on_signal(int sig)
{
    got_signal = sig;
}

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* this process's CPU time, s */
static double
cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
say(const netd *d, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void
say(const netd *d, const char *fmt, ...)
{
    va_list ap;
    if (d->quiet)
        return;
    va_start(ap, fmt);
    fputs(PROG ": ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

/* ---- options -------------------------------------------------------------- */

static int
parse_terms(netd *d, const char *v)
{
    const char *p = v;
    if (!strcmp(v, "zero") || !strcmp(v, "all")) {
        d->terms = !strcmp(v, "zero") ? SC_CT_ZERO_SET : (1u << SC_CT_N) - 1u;
        return d->terms_given = 1, 0;
    }
    d->terms = 0;
    while (*p) {
        size_t n = strcspn(p, ",");
        int k;
        for (k = 0; k < SC_CT_N && !(strlen(sc_camp_term_name(k)) == n &&
                                     !strncmp(sc_camp_term_name(k), p, n)); k++)
            ;
        if (k == SC_CT_N)
            return cli_usage_error("--terms: unknown term '%.*s' (R0 IA IE CA NPAE TN TE TF "
                                   "RS ACEC ACES KR DT)", (int)n, p);
        d->terms |= SC_CT_BIT(k);
        p += n + (p[n] == ',');
    }
    if (!d->terms)
        return cli_usage_error("--terms: no term given");
    return d->terms_given = 1, 0;
}

/* TERM=SIGMA in the report's units (m, mrad, ppm, ms) */
static int
parse_consider(netd *d, const char *opt, const char *v)
{
    const char *eq = strchr(v, '='), *unit;
    double x;
    int k;
    for (k = 0; eq && k < SC_CT_N; k++)
        if (strlen(sc_camp_term_name(k)) == (size_t)(eq - v) &&
            !strncmp(sc_camp_term_name(k), v, (size_t)(eq - v)))
            break;
    if (!eq || k == SC_CT_N)
        return cli_usage_error("%s: expected TERM=SIGMA (R0 IA IE ... DT), got '%s'", opt, v);
    if (cli_parse_double(opt, eq + 1, &x) < 0)
        return -1;
    if (!(x > 0.0))
        return cli_usage_error("%s: a sigma must be > 0, got '%s'", opt, eq + 1);
    d->consider[k] = x / sc_camp_term_unit_scale(k, &unit);
    return 0;
}

static int
set_model(netd *d, const char *opt, const char *v)
{
    campin_opts *o = &d->in.o;
    if (!strcmp(opt, "--gravity"))
        return cli_parse_choice(opt, v, models_gravity_names, MODELS_N_GRAVITY, &o->m.gravity);
    if (!strcmp(opt, "--tag"))
        return (o->tag_given = 1), cli_parse_choice(opt, v, models_tag_names, MODELS_N_TAG,
                                                    &o->m.tag);
    if (!strcmp(opt, "--eop"))
        return (o->eop.path = v), 0;
    if (!strcmp(opt, "--leap-seconds"))
        return (o->leap_path = v), 0;
    if (!strcmp(opt, "--edit-k"))
        return cli_parse_double(opt, v, &o->m.edit_k);
    if (!strcmp(opt, "--sigma"))
        return cli_parse_list(opt, v, 3, 3, o->m.sigma, "R_M,A_MRAD,E_MRAD") < 0 ? -1 : 0;
    if (!strcmp(opt, "--arc-gap"))
        return cli_parse_double(opt, v, &o->arc_gap_s) < 0 ? -1
               : cli_check_range(opt, o->arc_gap_s, 1e-3, 1e6, "expected a gap > 0 s");
    if (!strcmp(opt, "--normal-points")) {
        double w[2] = {0.0, 20000.0};
        if (cli_parse_list(opt, v, 1, 2, w, "S[,MIN_OBS]") < 0)
            return -1;
        if (!(w[0] >= 0.0 && w[0] <= 60.0) || !(w[1] >= 0.0 && w[1] <= 2e6))
            return cli_usage_error("%s: expected S in 0..60 s, MIN_OBS in 0..2000000", opt);
        o->m.np_bin_s = w[0];
        o->m.np_min_obs = (long)w[1];
        return 0;
    }
    if (!strcmp(opt, "--config") || !strcmp(opt, "--prep"))
        return prepopts_value(&o->pp, opt, v);
    return 1;
}

static int
set_broker(netd *d, const char *opt, const char *v)
{
    int x;
    if (!strcmp(opt, "--host"))
        return (d->host = v), 0;
    if (!strcmp(opt, "--port"))
        return cli_parse_int(opt, v, 1, 65535, &d->port);
    if (!strcmp(opt, "--client-id"))
        return netmsg_id_ok(v) ? (d->client_id = v, 0)
               : cli_usage_error("%s: expected 1-63 characters A-Z a-z 0-9 _ . -", opt);
    if (!strcmp(opt, "--prefix"))
        return strlen(v) > 0 && strlen(v) < 100 && !strpbrk(v, "+#") ? (d->prefix = v, 0)
               : cli_usage_error("%s: expected a topic without wildcards", opt);
    if (!strcmp(opt, "--password-file"))
        return (d->pwfile = v), 0;
    if (!strcmp(opt, "--cafile"))
        return (d->cafile = v), 0;
    if (!strcmp(opt, "--cert"))
        return (d->cert = v), 0;
    if (!strcmp(opt, "--key"))
        return (d->key = v), 0;
    if (!strcmp(opt, "--session-expiry"))
        return cli_parse_int(opt, v, 0, 0x7fffffff, &d->session_expiry);
    if (!strcmp(opt, "--queue"))
        return (d->queue = v), 0;
    if (!strcmp(opt, "--retry-for"))
        return cli_parse_double(opt, v, &d->retry_for_s) < 0 ? -1
               : cli_check_range(opt, d->retry_for_s, 0.0, 1e7, "expected S >= 0");
    if (!strcmp(opt, "--revision"))
        return cli_parse_int(opt, v, 0, 0x7fffffff, &x) < 0 ? -1 : (d->revision = x, 0);
    return 1;
}

static int
set_solver(netd *d, const char *opt, const char *v)
{
    if (!strcmp(opt, "--reference"))
        return netmsg_id_ok(v) ? (snprintf(d->reference, sizeof d->reference, "%s", v), 0)
               : cli_usage_error("%s: '%s' is no radar id", opt, v);
    if (!strcmp(opt, "--terms"))
        return parse_terms(d, v);
    if (!strcmp(opt, "--consider"))
        return parse_consider(d, opt, v);
    if (!strcmp(opt, "--settle"))
        return cli_parse_double(opt, v, &d->settle_s) < 0 ? -1
               : cli_check_range(opt, d->settle_s, 0.0, 3600.0, "expected 0..3600 s");
    if (!strcmp(opt, "--timeout"))
        return cli_parse_double(opt, v, &d->timeout_s) < 0 ? -1
               : cli_check_range(opt, d->timeout_s, 0.0, 1e7, "expected S >= 0");
    if (!strcmp(opt, "--min-passes"))
        return cli_parse_int(opt, v, 0, 1000000, &d->min_passes);
    if (!strcmp(opt, "--json"))
        return (d->json_path = v), 0;
    if (!strcmp(opt, "--offline"))
        return (d->offline = v), 0;
    if (!strcmp(opt, "--store"))
        return (d->store = v), 0;
    if (!strcmp(opt, "--link-window"))
        return cli_parse_double(opt, v, &d->link_window) < 0 ? -1
               : cli_check_range(opt, d->link_window, 0.0, 1000.0, "expected 0..1000 revolutions");
    if (!strcmp(opt, "--stm-degree"))
        return cli_parse_int(opt, v, 0, 40, &d->stm_degree);
    if (!strcmp(opt, "--span-days"))
        return cli_parse_double(opt, v, &d->span_days) < 0 ? -1
               : cli_check_range(opt, d->span_days, 0.0, 3650.0, "expected 0..3650 days");
    if (!strcmp(opt, "--campaign-iter"))
        return cli_parse_int(opt, v, 1, 1000, &d->camp_iter);
    if (!strcmp(opt, "--group"))
        return cli_parse_int(opt, v, 1, SC_CAMP_MAX_RADARS, &d->group);
    if (!strcmp(opt, "--radar"))
        return campin_add_radar(&d->in, v);
    return 1;
}

static int
set_flag(netd *d, const char *opt)
{
    campin_opts *o = &d->in.o;
    if (!strcmp(opt, "--publish"))
        d->publish = 1;
    else if (!strcmp(opt, "--once"))
        d->once = 1;
    else if (!strcmp(opt, "--no-broker"))
        d->no_broker = 1;
    else if (!strcmp(opt, "--no-gate"))
        d->no_gate = 1;
    else if (!strcmp(opt, "--rolling"))
        d->rolling = 1;
    else if (!strcmp(opt, "--each-pass"))
        d->each_pass = 1;
    else if (!strcmp(opt, "--no-sun-moon"))
        o->m.sun_moon = 0;
    else if (!strcmp(opt, "--no-light-time"))
        o->m.light_time = 0;
    else if (!strcmp(opt, "--pipeline"))
        return prepopts_flag(&o->pp, opt);
    else if (!strcmp(opt, "-q") || !strcmp(opt, "--quiet"))
        d->quiet = o->quiet = 1;
    else
        return cli_usage_error("unknown option '%s'", opt);
    return 0;
}

static int
on_option(void *ctx, const char *opt, const char *v)
{
    netd *d = ctx;
    int st;
    if (!opt)
        return d->publish ? campin_add_file(&d->in, v)
                          : cli_usage_error("unexpected operand '%s' (files need --publish)", v);
    if (!v)
        return set_flag(d, opt);
    if ((st = set_broker(d, opt, v)) != 1 || (st = set_solver(d, opt, v)) != 1 ||
        (st = set_model(d, opt, v)) != 1)
        return st;
    return cli_usage_error("unknown option '%s'", opt);
}

static const cli_opt netd_options[] = {
    {"--host", 0, CLI_VALUE}, {"--port", 0, CLI_VALUE}, {"--client-id", 0, CLI_VALUE},
    {"--prefix", 0, CLI_VALUE}, {"--password-file", 0, CLI_VALUE}, {"--cafile", 0, CLI_VALUE},
    {"--cert", 0, CLI_VALUE}, {"--key", 0, CLI_VALUE}, {"--session-expiry", 0, CLI_VALUE},
    {"--reference", 0, CLI_VALUE}, {"--terms", 0, CLI_VALUE}, {"--consider", 0, CLI_VALUE},
    {"--settle", 0, CLI_VALUE},
    {"--once", 0, CLI_FLAG}, {"--min-passes", 0, CLI_VALUE}, {"--timeout", 0, CLI_VALUE},
    {"--json", 0, CLI_VALUE}, {"--offline", 0, CLI_VALUE}, {"--link-window", 0, CLI_VALUE},
    {"--stm-degree", 0, CLI_VALUE}, {"--campaign-iter", 0, CLI_VALUE},
    {"--span-days", 0, CLI_VALUE}, {"--group", 0, CLI_VALUE},
    {"--no-gate", 0, CLI_FLAG}, {"--rolling", 0, CLI_FLAG}, {"--each-pass", 0, CLI_FLAG},
    {"--gravity", 0, CLI_VALUE}, {"--no-sun-moon", 0, CLI_FLAG},
    {"--no-light-time", 0, CLI_FLAG}, {"--tag", 0, CLI_VALUE}, {"--eop", 0, CLI_VALUE},
    {"--leap-seconds", 0, CLI_VALUE}, {"--edit-k", 0, CLI_VALUE}, {"--sigma", 0, CLI_VALUE},
    {"--publish", 0, CLI_FLAG}, {"--radar", 0, CLI_VALUE}, {"--normal-points", 0, CLI_VALUE},
    {"--pipeline", 0, CLI_FLAG}, {"--config", 0, CLI_VALUE}, {"--prep", 0, CLI_VALUE},
    {"--arc-gap", 0, CLI_VALUE}, {"--revision", 0, CLI_VALUE}, {"--queue", 0, CLI_VALUE},
    {"--retry-for", 0, CLI_VALUE}, {"--store", 0, CLI_VALUE},
    {"--no-broker", 0, CLI_FLAG}, {"--quiet", 'q', CLI_FLAG}, CLI_OPT_END};

static int
check_args(netd *d)
{
    const campin_opts *o = &d->in.o;
    if (d->publish && d->in.n_files < 1)
        return cli_usage_error("--publish: no observation FILE");
    if (d->publish && d->in.n_radars < 1)
        return cli_usage_error("--publish: give each radar with --radar NAME=LAT,LON,H");
    if (d->no_broker && !d->store && !d->queue)
        return cli_usage_error("--no-broker needs --store DIR or --queue DIR");
    if (d->queue && !d->publish)
        return cli_usage_error("--queue is the publisher's (--publish)");
    if (d->offline && d->publish)
        return cli_usage_error("--offline and --publish exclude each other");
    if ((d->cert != NULL) != (d->key != NULL) || ((d->cert || d->key) && !d->cafile))
        return cli_usage_error("--cert and --key go together, and with --cafile");
    if (!(o->m.sigma[0] > 0 && o->m.sigma[1] > 0 && o->m.sigma[2] > 0))
        return cli_usage_error("--sigma: every sigma must be > 0");
    if (!(o->m.edit_k == 0 || o->m.edit_k >= 2))
        return cli_usage_error("--edit-k: expected 0 (off) or a value >= 2");
    if (d->each_pass && !d->offline)
        return cli_usage_error("--each-pass needs --offline DIR");
    if (d->once && d->timeout_s == 0.0)
        d->timeout_s = 300.0;
    return 0;
}

/* ---- the broker ------------------------------------------------------------- */

/* USER:PASSWORD from the file's first line */
static int
read_password(const char *path, char *user, size_t nu, char *pw, size_t np)
{
    char line[512], *colon;
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (!fgets(line, sizeof line, f))
        line[0] = '\0';
    fclose(f);
    line[strcspn(line, "\r\n")] = '\0';
    colon = strchr(line, ':');
    if (!colon || colon == line || (size_t)(colon - line) >= nu || strlen(colon + 1) >= np) {
        fprintf(stderr, PROG ": %s:1: expected USER:PASSWORD\n", path);
        return -1;
    }
    *colon = '\0';
    snprintf(user, nu, "%s", line);
    snprintf(pw, np, "%s", colon + 1);
    memset(line, 0, sizeof line);
    return 0;
}

static void handle_message(netd *d, const char *topic, const char *buf, size_t len);
static void store_message(const netd *d, int kind, const char *radar, const char *id,
                          const char *text, size_t len);

static void
on_connect(struct mosquitto *m, void *obj, int rc, int flags, const mosquitto_property *p)
{
    netd *d = obj;
    (void)p;
    if (rc != 0) {
        fprintf(stderr, PROG ": the broker %s:%d refused the connection: %s\n", d->host,
                d->port, mosquitto_reason_string(rc));
        d->refused = 1;
        return;
    }
    /* the solver's session lost although it had one: the broker was
     * restarted without its database (or the session expired); pass
     * records published while the solver was away are lost to it */
    if (!d->publish && d->ever_connected && d->session_expiry > 0 && !(flags & 1)) {
        d->sessions_lost++;
        fprintf(stderr, PROG ": warning: the broker did not keep this solver's session (%d "
                "time(s)): restarted without its database, or the session expired; pass "
                "records published while the solver was away are lost to it (the radars "
                "still hold them in their points files).  The broker must persist its "
                "sessions: persistence true and a short autosave_interval "
                "(docs/net-schema.md, \"The broker\")\n", d->sessions_lost);
    }
    d->connected = d->ever_connected = 1;
    d->failed_connects = 0;
    d->resend = d->publish && d->queue;
    say(d, "connected to %s:%d as %s (%s session)", d->host, d->port, d->client_id,
        flags & 1 ? "resumed" : "new");
    if (!d->publish) {
        char t1[TOPIC_MAX], t2[TOPIC_MAX];
        char *subs[2];
        snprintf(t1, sizeof t1, "%s/+/desc", d->prefix);
        snprintf(t2, sizeof t2, "%s/+/pass/+", d->prefix);
        subs[0] = t1;
        subs[1] = t2;
        if (mosquitto_subscribe_multiple(m, NULL, 2, subs, 1, 0, NULL) != MOSQ_ERR_SUCCESS)
            fprintf(stderr, PROG ": subscribe failed\n");
    }
}

static void
on_disconnect(struct mosquitto *m, void *obj, int rc, const mosquitto_property *p)
{
    netd *d = obj;
    (void)m, (void)p;
    d->connected = 0;
    if (rc != 0 && !d->stop && !d->refused && d->ever_connected)
        fprintf(stderr, PROG ": the broker went away (%s): reconnecting\n",
                mosquitto_strerror(rc));
}

static void
on_publish(struct mosquitto *m, void *obj, int mid, int rc, const mosquitto_property *p)
{
    netd *d = obj;
    (void)m, (void)p;
    int i;
    d->n_out--;
    for (i = 0; i < d->n_sent && d->sent[i].mid != mid; i++)
        ;
    if (rc >= 0x80) {
        fprintf(stderr, PROG ": message %d%s%s refused by the broker: %s\n", mid,
                i < d->n_sent ? " " : "", i < d->n_sent ? d->sent[i].name : "",
                mosquitto_reason_string(rc));
        d->n_pub_refused++;
    } else if (i < d->n_sent && netq_remove(d->queue, d->sent[i].name) < 0) {
        fprintf(stderr, PROG ": %s/%s: %s\n", d->queue, d->sent[i].name, strerror(errno));
    }
    if (i < d->n_sent) {
        d->sent[i].mid = -1;
        d->n_pending--;
    }
}

static void
on_message(struct mosquitto *m, void *obj, const struct mosquitto_message *msg,
           const mosquitto_property *p)
{
    (void)m, (void)p;
    handle_message(obj, msg->topic, msg->payload, (size_t)msg->payloadlen);
}

/* libmosquitto's own errors (TLS: the certificate verification's reason) */
static void
on_log(struct mosquitto *m, void *obj, int level, const char *text)
{
    (void)m, (void)obj;
    if (level & MOSQ_LOG_ERR)
        fprintf(stderr, PROG ": mosquitto: %s\n", text);
}

/* the client, its callbacks, credentials and TLS (no connection yet) */
static int
broker_setup(netd *d)
{
    char user[128], pw[256];
    int rc;
    mosquitto_lib_init();
    if (!(d->m = mosquitto_new(d->client_id, false, d)))
        return fprintf(stderr, PROG ": mosquitto_new: %s\n", strerror(errno)), EX_INTERNAL;
    mosquitto_int_option(d->m, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
    mosquitto_connect_v5_callback_set(d->m, on_connect);
    mosquitto_disconnect_v5_callback_set(d->m, on_disconnect);
    mosquitto_publish_v5_callback_set(d->m, on_publish);
    mosquitto_message_v5_callback_set(d->m, on_message);
    mosquitto_log_callback_set(d->m, on_log);
    if (d->pwfile) {
        if (read_password(d->pwfile, user, sizeof user, pw, sizeof pw) < 0)
            return EX_USAGE;
        rc = mosquitto_username_pw_set(d->m, user, pw);
        memset(pw, 0, sizeof pw);
        if (rc != MOSQ_ERR_SUCCESS)
            return fprintf(stderr, PROG ": %s\n", mosquitto_strerror(rc)), EX_INTERNAL;
    }
    if (d->cafile && (rc = mosquitto_tls_set(d->m, d->cafile, NULL, d->cert, d->key, NULL)) !=
                         MOSQ_ERR_SUCCESS)
        return fprintf(stderr, PROG ": TLS: %s\n", mosquitto_strerror(rc)), EX_USAGE;
    return EX_OK;
}

/* one connection attempt; *unreachable: nothing listens (worth a retry),
 * otherwise the broker or TLS refused (d->refused set).  Quiet: no message
 * for an unreachable broker */
static int
broker_connect(netd *d, int quiet, int *unreachable)
{
    mosquitto_property *props = NULL;
    int rc, e;
    mosquitto_property_add_int32(&props, MQTT_PROP_SESSION_EXPIRY_INTERVAL,
                                 (uint32_t)d->session_expiry);
    rc = mosquitto_connect_bind_v5(d->m, d->host, d->port, 30, NULL, props);
    e = errno;
    mosquitto_property_free_all(&props);
    if (rc == MOSQ_ERR_SUCCESS)
        return EX_OK;
    *unreachable = rc == MOSQ_ERR_ERRNO && (e == ECONNREFUSED || e == ETIMEDOUT ||
                                            e == EHOSTUNREACH || e == ENETUNREACH);
    if (!*unreachable || !quiet)
        fprintf(stderr, PROG ": cannot connect to the broker %s:%d%s: %s%s\n", d->host, d->port,
                d->cafile ? " over TLS" : "", rc == MOSQ_ERR_ERRNO ? strerror(e)
                                                                 : mosquitto_strerror(rc),
                d->cafile && !*unreachable ? " (the TLS handshake failed: this client's "
                "certificate refused by the broker, or the broker's not signed by --cafile)" : "");
    if (!*unreachable)
        d->refused = 1;
    return EX_BROKER;
}

/* the client and its connection; with --retry-for, an unreachable broker
 * is tried again every second for that long */
static int
broker_open(netd *d)
{
    double t0 = now_s();
    int ex = broker_setup(d), unreachable = 0, said = 0;
    struct timespec ts = {1, 0};
    while (ex == EX_OK && (ex = broker_connect(d, d->retry_for_s > 0, &unreachable)) != EX_OK) {
        if (!unreachable || d->retry_for_s <= 0 || got_signal || now_s() - t0 > d->retry_for_s) {
            if (unreachable && d->retry_for_s > 0)
                fprintf(stderr, PROG ": the broker %s:%d could not be reached in %.0f s\n",
                        d->host, d->port, d->retry_for_s);
            return EX_BROKER;
        }
        if (!said++)
            say(d, "the broker %s:%d cannot be reached: retrying for %.0f s", d->host, d->port,
                d->retry_for_s);
        nanosleep(&ts, NULL);
        ex = EX_OK;
    }
    return ex;
}

static void
broker_close(netd *d)
{
    if (!d->m)
        return;
    d->stop = 1;
    if (d->connected)
        mosquitto_disconnect_v5(d->m, 0, NULL);
    mosquitto_destroy(d->m);
    mosquitto_lib_cleanup();
    d->m = NULL;
}

/* one round of the network loop; a lost connection retried (every 0.2 s,
 * for ever once the broker has accepted this client: it may be restarting;
 * before that, a broker that closes the connection three times without an
 * answer refuses this client, e.g. its certificate) */
static int
broker_loop(netd *d, int ms)
{
    int rc = mosquitto_loop(d->m, ms, 1);
    if (rc != MOSQ_ERR_SUCCESS && !d->refused) {
        struct timespec ts = {0, 200 * 1000000L};
        if (!d->ever_connected && ++d->failed_connects >= 3) {
            fprintf(stderr, PROG ": the broker %s:%d closed the connection %d times before "
                    "accepting it (%s): refused\n", d->host, d->port, d->failed_connects,
                    rc == MOSQ_ERR_ERRNO ? strerror(errno) : mosquitto_strerror(rc));
            d->refused = 1;
            return -1;
        }
        nanosleep(&ts, NULL);
        mosquitto_reconnect(d->m);
    }
    return d->refused ? -1 : 0;
}

static int
publish_mid(netd *d, const char *topic, const char *text, size_t len, int retain, int *mid)
{
    int rc = mosquitto_publish_v5(d->m, mid, topic, (int)len, text, 1, retain, NULL);
    if (rc != MOSQ_ERR_SUCCESS) {
        fprintf(stderr, PROG ": %s: publish failed: %s\n", topic, mosquitto_strerror(rc));
        return -1;
    }
    d->n_out++;
    return 0;
}

static int
publish(netd *d, const char *topic, const char *text, size_t len, int retain)
{
    return publish_mid(d, topic, text, len, retain, NULL);
}

/* wait for every acknowledgement (at most timeout_s, 30 s without one) */
static int
drain(netd *d)
{
    double t0 = now_s(), lim = d->timeout_s > 0 ? d->timeout_s : 30.0;
    while (d->n_out > 0 && now_s() - t0 < lim && !got_signal)
        if (broker_loop(d, 100) < 0)
            return -1;
    if (d->n_out > 0)
        fprintf(stderr, PROG ": %d message%s not acknowledged\n", d->n_out,
                d->n_out == 1 ? "" : "s");
    return d->n_out > 0 ? -1 : 0;
}

/* ---- receiving -------------------------------------------------------------- */

/* PREFIX/RADAR/desc or PREFIX/RADAR/pass/ID: the radar and id, the kind */
static int
parse_topic(const netd *d, const char *topic, char *radar, char *id)
{
    size_t np = strlen(d->prefix), n;
    const char *p = topic + np + 1, *s;
    if (strncmp(topic, d->prefix, np) || topic[np] != '/' || !(s = strchr(p, '/')))
        return NETMSG_KIND_NONE;
    n = (size_t)(s - p);
    if (n < 1 || n >= NETMSG_ID_MAX)
        return NETMSG_KIND_NONE;
    memcpy(radar, p, n);
    radar[n] = '\0';
    id[0] = '\0';
    if (!strcmp(s, "/desc"))
        return NETMSG_KIND_RADAR;
    if (!strncmp(s, "/pass/", 6) && strlen(s + 6) < NETMSG_ID_MAX) {
        strcpy(id, s + 6);
        return NETMSG_KIND_PASS;
    }
    return NETMSG_KIND_NONE;
}

/* radar's passes changed (NULL: a description, every radar's) */
static void
mark_dirty(netd *d, const char *radar)
{
    int i;
    if (!radar) {
        d->all_dirty = 1;
        return;
    }
    for (i = 0; i < d->n_dirty && strcmp(d->dirty_radar[i], radar); i++)
        ;
    if (i == d->n_dirty && d->n_dirty < NETSTORE_MAX_RADARS)
        snprintf(d->dirty_radar[d->n_dirty++], NETMSG_ID_MAX, "%s", radar);
    else if (i == d->n_dirty)
        d->all_dirty = 1;
}

static void
handle_message(netd *d, const char *topic, const char *buf, size_t len)
{
    char radar[NETMSG_ID_MAX], id[NETMSG_ID_MAX], why[NETMSG_WHY_MAX] = "";
    int kind = parse_topic(d, topic, radar, id), o = NETSTORE_ERROR;
    if (len == 0)
        return;                       /* a retained message cleared */
    if (kind == NETMSG_KIND_RADAR) {
        netmsg_radar r;
        if (netmsg_decode_radar(buf, len, &r, why, sizeof why) == 0 && strcmp(r.radar, radar))
            snprintf(why, sizeof why, "the message's radar '%s' is not the topic's", r.radar);
        else if (!why[0])
            o = netstore_put_radar(&d->st, &r);
    } else if (kind == NETMSG_KIND_PASS) {
        netmsg_pass p;
        if (netmsg_decode_pass(buf, len, &p, why, sizeof why) == 0 &&
            (strcmp(p.radar, radar) || strcmp(p.pass_id, id))) {
            snprintf(why, sizeof why, "the message's radar and pass id (%s, %s) are not the "
                     "topic's", p.radar, p.pass_id);
            netmsg_pass_free(&p);
        } else if (!why[0]) {
            o = netstore_put_pass(&d->st, &p);
        }
    } else {
        snprintf(why, sizeof why, "not a topic of this schema");
    }
    if (why[0]) {
        fprintf(stderr, PROG ": %s: refused: %s\n", topic, why);
        return;
    }
    say(d, "%s: %s", topic, netstore_outcome_name(o));
    d->t_last_msg = now_s();
    if (o == NETSTORE_NEW || o == NETSTORE_REPLACED) {
        d->dirty = 1;
        mark_dirty(d, kind == NETMSG_KIND_PASS ? radar : NULL);
        store_message(d, kind, radar, id, buf, len);
    }
}

/* the messages saved in dir (netq.h), by their kind */
static int
load_dir(netd *d, const char *dir)
{
    char (*names)[NETQ_NAME_MAX], err[1300];
    int i, n = 0, cnt = netq_list(dir, &names, err, sizeof err);
    if (cnt < 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return -1;
    }
    for (i = 0; i < cnt; i++) {
        char why[NETMSG_WHY_MAX] = "", *text;
        size_t len;
        if (!(text = netq_read(dir, names[i], &len, err, sizeof err))) {
            fprintf(stderr, PROG ": %s\n", err);
            continue;
        }
        switch (netmsg_kind(text, len, why, sizeof why)) {
        case NETMSG_KIND_RADAR: {
            netmsg_radar r;
            if (netmsg_decode_radar(text, len, &r, why, sizeof why) == 0)
                netstore_put_radar(&d->st, &r), n++;
            break;
        }
        case NETMSG_KIND_PASS: {
            netmsg_pass p;
            if (netmsg_decode_pass(text, len, &p, why, sizeof why) == 0)
                netstore_put_pass(&d->st, &p), n++;
            break;
        }
        default:
            break;
        }
        if (why[0])
            fprintf(stderr, PROG ": %s/%s: refused: %s\n", dir, names[i], why);
        free(text);
    }
    free(names);
    say(d, "%s: %d messages, %d radars, %d passes", dir, n, d->st.n_radar, d->st.n);
    return 0;
}

static void
store_message(const netd *d, int kind, const char *radar, const char *id, const char *text,
              size_t len)
{
    char name[NETQ_NAME_MAX], err[1300];
    if (!d->store)
        return;
    if (netq_name(kind, radar, id, name, sizeof name) < 0 ||
        netq_put(d->store, name, text, len, err, sizeof err) < 0)
        fprintf(stderr, PROG ": %s\n", name[0] ? err : "a message without a valid id");
}

/* ---- the solve ---------------------------------------------------------------- */

typedef struct {
    netd *d;
    int n;
    const netstore_pass **src;    /* [n] the passes, in time order */
    sc_camp_pass *cp;             /* [n] */
    sc_obs **own;                 /* [n] copies with the corrections taken off, or NULL */
    int n_radar;
    const netstore_radar *rd[SC_CAMP_MAX_RADARS];
    sc_station st[SC_CAMP_MAX_RADARS];
    sc_camp_radar radars[SC_CAMP_MAX_RADARS];
    sc_camp_config cfg;
    sc_iframe tfr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_camp_result res;
    void *work;
    int status;
    double solve_s;
    const int *member;            /* NULL, or the store's radars to solve */
    int n_member;                 /* (a neighbourhood, ascending) */
    sc_camp_cache *cache;         /* NULL, or the cache of --rolling */
    sc_epoch *cache_first;        /* the first pass it was made with */
} problem;

static int
pass_order(const void *a, const void *b)
{
    const netmsg_pass *p = &(*(const netstore_pass *const *)a)->p;
    const netmsg_pass *q = &(*(const netstore_pass *const *)b)->p;
    double dt = sc_time_diff(p->t_start, q->t_start);
    int c;
    if (dt != 0.0)
        return dt < 0.0 ? -1 : 1;
    return (c = strcmp(p->radar, q->radar)) ? c : strcmp(p->pass_id, q->pass_id);
}

/* Earth orientation: --eop's, or the nearest pass record's, or zero */
static int
net_eop(void *ctx, sc_epoch t, double *dut1_s, double *xp_rad, double *yp_rad)
{
    problem *pb = ctx;
    double best = HUGE_VAL;
    int i;
    if (pb->d->in.o.eop.path)
        return campin_eop(&pb->d->in, t, dut1_s, xp_rad, yp_rad);
    *dut1_s = *xp_rad = *yp_rad = 0.0;
    for (i = 0; i < pb->n; i++) {
        const netmsg_pass *p = &pb->src[i]->p;
        if (p->have_eop && fabs(sc_time_diff(t, p->eop_t)) < best) {
            best = fabs(sc_time_diff(t, p->eop_t));
            *dut1_s = p->dut1_s, *xp_rad = p->xp_rad, *yp_rad = p->yp_rad;
        }
    }
    return SC_OK;
}

/* the radars with a description (or those of pb->member), at most
 * SC_CAMP_MAX_RADARS */
static int
setup_radars(problem *pb)
{
    const netd *d = pb->d;
    int i, k, m = 0;
    pb->n_radar = 0;
    for (i = 0; i < d->st.n_radar; i++) {
        const netmsg_radar *r = &d->st.radar[i].r;
        sc_camp_radar *q = &pb->radars[pb->n_radar];
        if (pb->member) {
            if (m == pb->n_member || pb->member[m] != i)
                continue;
            m++;
        }
        if (pb->n_radar == SC_CAMP_MAX_RADARS) {
            fprintf(stderr, PROG ": more than %d radars: the campaign solves at most %d "
                    "(SC_CAMP_MAX_RADARS); radar %s left out\n", SC_CAMP_MAX_RADARS,
                    SC_CAMP_MAX_RADARS, r->radar);
            continue;
        }
        if (sc_station_init(&pb->st[pb->n_radar], r->lat_deg * SC_DEG_RAD,
                            r->lon_deg * SC_DEG_RAD, r->h_m, 0.0, 0.0) < 0) {
            fprintf(stderr, PROG ": radar %s: its site is refused (a pole?)\n", r->radar);
            continue;
        }
        sc_camp_radar_defaults(q, &pb->st[pb->n_radar]);
        q->reference = d->reference[0] ? !strcmp(d->reference, r->radar) : r->reference;
        q->estimate = d->terms_given ? d->terms : r->estimate;
        for (k = 0; k < 3; k++)
            q->sigma[k] = r->sigma[k];
        for (k = 0; k < SC_CT_N; k++) {
            q->value[k] = r->value[k];
            if (r->prior_sigma[k] > 0.0)
                q->prior_sigma[k] = r->prior_sigma[k];
            if (d->consider[k] > 0.0 || r->consider_sigma[k] > 0.0)
                q->consider_sigma[k] = d->consider[k] > 0.0 ? d->consider[k]
                                                            : r->consider_sigma[k];
        }
        pb->rd[pb->n_radar++] = &d->st.radar[i];
    }
    return pb->n_radar > 0 ? 0 : -1;
}

static int
radar_index(const problem *pb, const char *id)
{
    int r;
    for (r = 0; r < pb->n_radar; r++)
        if (!strcmp(pb->rd[r]->r.radar, id))
            return r;
    return -1;
}

/* the change of range, azimuth, elevation that the pointing terms in
 * force pm[SC_CT_N] make at (az, el, range): to first order, as selfcald's
 * campaign takes them off (the second order, ~ pm^2 tan E, below 1e-8 rad
 * for terms of 0.1 mrad) */
static void
pm_effect(const double *pm, double az, double el, double range, double d[3])
{
    double p[3][SC_CT_N];
    int k, t;
    d[0] = d[1] = d[2] = 0.0;
    for (t = 0; t < SC_CT_N && pm[t] == 0.0; t++)
        ;
    if (t == SC_CT_N)
        return;
    sc_camp_partials(az, el, range, NULL, NULL, p);
    for (k = 0; k < 3; k++)
        for (t = 0; t < SC_CT_N; t++)
            if (netmsg_pm_term(t))
                d[k] += p[k][t] * pm[t];
}

/* one pass into the campaign: the corrections and pointing terms in force
 * taken off (as selfcald's campaign does), the target an index by first
 * appearance */
static int
setup_pass(problem *pb, int i, int r, char (*targets)[NETMSG_ID_MAX], int *n_targets)
{
    const netmsg_pass *p = &pb->src[i]->p;
    sc_camp_pass *q = &pb->cp[i];
    int t, m;
    for (t = 0; t < *n_targets && strcmp(targets[t], p->target); t++)
        ;
    if (t == *n_targets)
        strcpy(targets[(*n_targets)++], p->target);
    q->target = t;
    q->radar = r;
    q->n = p->n;
    q->sigma = (const double (*)[3])p->sigma;
    q->refr = (const double (*)[2])p->refr;
    q->refr_de = (const double (*)[2])p->refr_de;
    q->e0_prep = p->e0_prep_rad - p->c[2];
    q->obs = p->obs;
    for (t = 0; t < SC_CT_N && p->pm[t] == 0.0; t++)
        ;
    if (p->c[0] == 0.0 && p->c[1] == 0.0 && p->c[2] == 0.0 && t == SC_CT_N)
        return 0;
    if (!(pb->own[i] = malloc((size_t)p->n * sizeof *pb->own[i])))
        return -1;
    for (m = 0; m < p->n; m++) {
        sc_obs o = p->obs[m];
        double dp[3];
        pm_effect(p->pm, o.az_rad, o.el_rad, o.range_m, dp);
        o.range_m -= p->c[0] + dp[0];
        o.az_rad = sc_wrap_2pi(o.az_rad - p->c[1] - dp[1]);
        o.el_rad -= p->c[2] + dp[2];
        pb->own[i][m] = o;
    }
    q->obs = pb->own[i];
    return 0;
}

static int
collect_passes(problem *pb)
{
    const netd *d = pb->d;
    char (*targets)[NETMSG_ID_MAX];
    sc_epoch newest = {0, 0.0};
    int i, n = 0, n_targets = 0, waiting = 0, old = 0;
    pb->src = calloc((size_t)d->st.n + 1, sizeof *pb->src);
    pb->cp = calloc((size_t)d->st.n + 1, sizeof *pb->cp);
    pb->own = calloc((size_t)d->st.n + 1, sizeof *pb->own);
    targets = calloc((size_t)d->st.n + 1, sizeof *targets);
    if (!pb->src || !pb->cp || !pb->own || !targets)
        return free(targets), -1;
    for (i = 0; i < d->st.n; i++)
        if (i == 0 || sc_time_diff(d->st.pass[i].p.t_end, newest) > 0.0)
            newest = d->st.pass[i].p.t_end;
    for (i = 0; i < d->st.n; i++) {
        if (d->span_days > 0 &&
            sc_time_diff(newest, d->st.pass[i].p.t_end) > d->span_days * 86400.0)
            old++;
        else if (radar_index(pb, d->st.pass[i].p.radar) >= 0)
            pb->src[n++] = &d->st.pass[i];
        else
            waiting++;
    }
    if (waiting && !pb->member)
        say(d, "%d pass%s of radars without a description left out", waiting,
            waiting == 1 ? "" : "es");
    if (old)
        say(d, "%d pass%s older than the span (%g days) left out", old, old == 1 ? "" : "es",
            d->span_days);
    qsort(pb->src, (size_t)n, sizeof *pb->src, pass_order);
    pb->n = n;
    for (i = 0; i < n; i++)
        if (setup_pass(pb, i, radar_index(pb, pb->src[i]->p.radar), targets, &n_targets) < 0)
            return free(targets), -1;
    free(targets);
    return n;
}

/* selfcal-campaign's configuration (campin_model_config), from the
 * options and the first pass */
static int
setup_config(problem *pb)
{
    const netd *d = pb->d;
    const campin_opts *o = &d->in.o;
    sc_camp_config *g = &pb->cfg;
    const netmsg_pass *p0 = &pb->src[0]->p;
    sc_epoch t0 = sc_time_add(p0->t_start, 0.5 * sc_time_diff(p0->t_end, p0->t_start));
    int st = campin_model_config(o, d->in.use_lt ? &d->in.lt : NULL, net_eop, pb, t0,
                                 d->stm_degree, &pb->tfr, &pb->field, &pb->fm, g);
    if (st < 0)
        return st;
    g->obs.tag_ref = (sc_timetag_ref)(o->tag_given ? o->m.tag : pb->rd[0]->r.tag_ref);
    if (d->link_window >= 0.0)
        g->link_window_revs = d->link_window;
    g->gate = !d->no_gate;
    if (d->camp_iter > 0)
        g->max_iter = d->camp_iter;
    return SC_OK;
}

static void
problem_free(problem *pb)
{
    int i;
    for (i = 0; pb->own && i < pb->n; i++)
        free(pb->own[i]);
    free(pb->own);
    free(pb->src);
    free(pb->cp);
    free(pb->work);
}

/* the solution's id: the store's content and the solver's settings */
static void
solution_id(const netd *d, char *id, size_t n)
{
    char cfg[512];
    const campin_opts *o = &d->in.o;
    uint64_t h = netstore_key(&d->st);
    snprintf(cfg, sizeof cfg, "%s|%g|%x|%d|%g|%d|%d|%d|%d|%d|%d|%g|%s|%d", d->reference,
             d->span_days,
             d->terms_given ? d->terms : 0u, d->stm_degree, d->link_window, d->camp_iter,
             d->no_gate, o->m.gravity, o->m.sun_moon, o->m.light_time,
             o->tag_given ? o->m.tag : -1, o->m.edit_k, o->eop.path ? o->eop.path : "",
             NETMSG_VERSION);
    if (d->st.n_radar > d->group)     /* neighbourhoods: their size too */
        snprintf(cfg + strlen(cfg), sizeof cfg - strlen(cfg), "|group %d", d->group);
    h = netmsg_digest(cfg, strlen(cfg), h);
    h = netmsg_digest(d->consider, sizeof d->consider, h);
    snprintf(id, n, "%016llx", (unsigned long long)h);
}

static int
run_solve(problem *pb)
{
    size_t size;
    double t0 = now_s();
    int st;
    if (setup_radars(pb) < 0 || collect_passes(pb) <= 0) {
        fprintf(stderr, PROG ": nothing to solve (no radar description, or no pass of a "
                "described radar)\n");
        return EX_DATA;
    }
    if ((st = setup_config(pb)) < 0) {
        fprintf(stderr, PROG ": model set-up failed: %s\n", sc_strerror(st));
        return EX_INTERNAL;
    }
    size = sc_camp_work_size(&pb->cfg, pb->cp, pb->n, pb->n_radar);
    if (!size || !(pb->work = malloc(size))) {
        fprintf(stderr, PROG ": %s\n", size ? "out of memory" : "the campaign refused the "
                "passes (sc_camp_work_size)");
        return size ? EX_INTERNAL : EX_DATA;
    }
    if (pb->cache && sc_time_diff(pb->src[0]->p.t_start, *pb->cache_first) != 0.0) {
        sc_camp_cache_clear(pb->cache);
        *pb->cache_first = pb->src[0]->p.t_start;
    }
    pb->status = sc_camp_update(&pb->cfg, pb->radars, pb->n_radar, pb->cp, pb->n, pb->work, size,
                                pb->cache, &pb->res);
    pb->solve_s = now_s() - t0;
    if (pb->status < 0)
        fprintf(stderr, PROG ": campaign solve: %s: %s\n", pb->status == SC_ENOCONV
                ? "not converged" : "failed", pb->res.why && pb->res.why[0] ? pb->res.why
                                                                          : sc_strerror(pb->status));
    return pb->status < 0 && pb->status != SC_ENOCONV ? EX_DATA : EX_OK;
}

/* radar r's corrections from the solve (pass_ids malloc'd) */
static int
make_corr(const problem *pb, int r, netmsg_corr *c)
{
    int k, i;
    memset(c, 0, sizeof *c);
    snprintf(c->radar, sizeof c->radar, "%s", pb->rd[r]->r.radar);
    snprintf(c->solution, sizeof c->solution, "%s", pb->d->solution);
    snprintf(c->source, sizeof c->source, PROG " " SELFCAL_VERSION_STRING);
    for (k = 0; k < pb->n_radar; k++)
        if (pb->radars[k].reference && !c->reference[0])
            snprintf(c->reference, sizeof c->reference, "%s", pb->rd[k]->r.radar);
    c->status = pb->status;
    c->converged = pb->res.converged;
    c->iterations = pb->res.iterations;
    c->n_radars = pb->n_radar;
    c->n_passes_total = pb->n;
    c->n_clusters = pb->res.n_clusters;
    c->sigma0_sq = isfinite(pb->res.sigma0_sq) ? pb->res.sigma0_sq : 0.0;
    for (k = 0; k < SC_CT_N; k++) {
        const sc_camp_term *t = &pb->res.term[r][k];
        c->term[k].value = isfinite(t->value) ? t->value : 0.0;
        c->term[k].sigma = isfinite(t->sigma) ? t->sigma : 0.0;
        c->term[k].sigma_consider = isfinite(t->sigma_consider) ? t->sigma_consider : 0.0;
        c->term[k].status = t->status;
    }
    if (!(c->pass_ids = calloc((size_t)pb->n + 1, sizeof *c->pass_ids)))
        return -1;
    for (i = 0; i < pb->n; i++)
        if (pb->cp[i].radar == r)
            strcpy(c->pass_ids[c->n_pass_ids++], pb->src[i]->p.pass_id);
    return 0;
}

static void
print_corr(const netd *d, const netmsg_corr *c)
{
    static const int show[] = {SC_CT_R0, SC_CT_IA, SC_CT_IE, SC_CT_DT};
    size_t k;
    if (d->quiet)
        return;
    fprintf(stderr, PROG ": radar %s (%d passes):", c->radar, c->n_pass_ids);
    for (k = 0; k < sizeof show / sizeof show[0]; k++) {
        const char *unit;
        double u = sc_camp_term_unit_scale(show[k], &unit);
        const netmsg_term *t = &c->term[show[k]];
        if (t->status == SC_CAMP_ESTIMATED)
            fprintf(stderr, " %s %+.6g +- %.3g %s", sc_camp_term_name(show[k]), t->value * u,
                    t->sigma * u, unit);
    }
    fprintf(stderr, "%s\n", c->reference[0] && !strcmp(c->reference, c->radar)
            ? " (the reference)" : "");
}

/* radar r's corrections encoded (*text malloc'd), shown, published
 * (retained) and counted; EX_* */
static int
publish_radar(netd *d, const problem *pb, int r, char **text, size_t *n)
{
    netmsg_corr c;
    char why[NETMSG_WHY_MAX] = "", topic[TOPIC_MAX];
    int ex = EX_OK;
    *text = NULL;
    if (make_corr(pb, r, &c) < 0 || netmsg_encode_corr(&c, text, n, why, sizeof why) < 0) {
        fprintf(stderr, PROG ": radar %s: corrections not encoded: %s\n", pb->rd[r]->r.radar,
                why);
        netmsg_corr_free(&c);
        return EX_INTERNAL;
    }
    print_corr(d, &c);
    snprintf(topic, sizeof topic, "%s/%s/corr", d->prefix, c.radar);
    if (d->m && publish(d, topic, *text, *n, 1) < 0)
        ex = EX_BROKER;
    d->n_corr_out++;
    d->corr_bytes_out += (double)*n;
    netmsg_corr_free(&c);
    return ex;
}

/* the solution object of --json: head, then the corrections texts[n] */
static char *
solution_json(const netd *d, double solve_s, char *const *texts, const size_t *lens, int n,
              size_t *json_len)
{
    size_t cap = 256, len;
    char *out = malloc(cap), *grown;
    int r;
    if (!out)
        return NULL;
    len = (size_t)snprintf(out, cap, "{\"schema\":\"" NETMSG_SCHEMA "\",\"version\":%d,"
                           "\"kind\":\"solution\",\"solution\":\"%s\",\"solve_s\":%.3f,",
                           NETMSG_VERSION, d->solution, solve_s);
    if (d->st.n_radar > d->group)
        len += (size_t)snprintf(out + len, cap - len, "\"group\":%d,", d->group);
    len += (size_t)snprintf(out + len, cap - len, "\"corrections\":[");
    for (r = 0; r < n; r++) {
        if (!texts[r])
            continue;
        if (len + lens[r] + 8 > cap && (grown = realloc(out, cap = 2 * (len + lens[r] + 8))))
            out = grown;
        if (len + lens[r] + 8 <= cap) {
            if (out[len - 1] != '[')
                out[len++] = ',';
            memcpy(out + len, texts[r], lens[r]);
            len += lens[r];
        }
    }
    memcpy(out + len, "]}\n", 4);
    *json_len = len + 3;
    return out;
}

/* every radar's corrections: published (retained) and kept for --json */
static int
publish_solution(netd *d, const problem *pb, char **json, size_t *json_len)
{
    char *texts[SC_CAMP_MAX_RADARS];
    size_t lens[SC_CAMP_MAX_RADARS];
    int r, ex = EX_OK, e;
    for (r = 0; r < pb->n_radar; r++)
        if ((e = publish_radar(d, pb, r, &texts[r], &lens[r])) != EX_OK && ex != EX_INTERNAL)
            ex = e;
    if (!(*json = solution_json(d, pb->solve_s, texts, lens, pb->n_radar, json_len)))
        ex = EX_INTERNAL;
    for (r = 0; r < pb->n_radar; r++)
        free(texts[r]);
    return ex;
}

static int
write_json(const netd *d, const char *text, size_t len)
{
    cli_out o;
    int ok;
    if (!d->json_path)
        return EX_OK;
    if (cli_out_open(&o, d->json_path) < 0)
        return EX_DATA;
    ok = fwrite(text, 1, len, o.f) == len;
    return cli_out_close(&o, ok) < 0 ? EX_DATA : EX_OK;
}

/* ---- neighbourhoods (--group) ------------------------------------------------ */

static int
is_reference(const netd *d, const netmsg_radar *r)
{
    return d->reference[0] ? !strcmp(d->reference, r->radar) : r->reference;
}

/* the angle between two sites seen from the Earth's centre (rad; a
 * sphere is enough to order neighbours) */
static double
site_angle(const netmsg_radar *a, const netmsg_radar *b)
{
    double f1 = a->lat_deg * SC_DEG_RAD, f2 = b->lat_deg * SC_DEG_RAD;
    double dl = (b->lon_deg - a->lon_deg) * SC_DEG_RAD;
    double h = sin(0.5 * (f2 - f1)) * sin(0.5 * (f2 - f1)) +
               cos(f1) * cos(f2) * sin(0.5 * dl) * sin(0.5 * dl);
    return 2.0 * asin(sqrt(h < 1.0 ? h : 1.0));
}

typedef struct {
    int radar, shared, ref;
    double angle;
    const char *id;
} candidate;

/* references first, then the most passes shared, the nearest, the id */
static int
candidate_order(const void *a, const void *b)
{
    const candidate *p = a, *q = b;
    if (p->ref != q->ref)
        return q->ref - p->ref;
    if (p->shared != q->shared)
        return q->shared - p->shared;
    if (p->angle != q->angle)
        return p->angle < q->angle ? -1 : 1;
    return strcmp(p->id, q->id);
}

/* the store's radar of pass i within the span (its index), or -1 */
static void
pass_radars(const netd *d, int *ridx)
{
    const netstore *st = &d->st;
    sc_epoch newest = {0, 0.0};
    int i;
    for (i = 0; i < st->n; i++)
        if (i == 0 || sc_time_diff(st->pass[i].p.t_end, newest) > 0.0)
            newest = st->pass[i].p.t_end;
    for (i = 0; i < st->n; i++) {
        const netstore_radar *r = netstore_find_radar(st, st->pass[i].p.radar);
        ridx[i] = r && !(d->span_days > 0 && sc_time_diff(newest, st->pass[i].p.t_end) >
                                                 d->span_days * 86400.0)
                  ? (int)(r - st->radar) : -1;
    }
}

/* radar x's neighbourhood: x, and of the radars that share a pass with it
 * (a pass of the same target overlapping one of x's in time, within the
 * span) the references, then those sharing the most passes (ties: the
 * nearest, then the id), d->group in all.  member[] the store's indices,
 * ascending; returns their number, -1 out of memory; *n_own x's passes */
static int
choose_group(const netd *d, int x, int *member, int *n_own)
{
    const netstore *st = &d->st;
    int *ridx = malloc(((size_t)st->n + 1) * sizeof *ridx);
    int *stamp = malloc(((size_t)st->n_radar + 1) * sizeof *stamp);
    candidate *c = calloc((size_t)st->n_radar + 1, sizeof *c);
    int i, j, k, n = 0, m;
    if (!ridx || !stamp || !c)
        return free(ridx), free(stamp), free(c), -1;
    pass_radars(d, ridx);
    for (k = 0; k < st->n_radar; k++) {
        c[k].radar = k;
        c[k].id = st->radar[k].r.radar;
        c[k].angle = site_angle(&st->radar[x].r, &st->radar[k].r);
        stamp[k] = -1;
    }
    *n_own = 0;
    for (i = 0; i < st->n; i++) {
        const netmsg_pass *p = &st->pass[i].p;
        if (ridx[i] != x)
            continue;
        ++*n_own;
        for (j = 0; j < st->n; j++) {
            const netmsg_pass *q = &st->pass[j].p;
            k = ridx[j];
            if (k < 0 || k == x || stamp[k] == i || strcmp(p->target, q->target) ||
                sc_time_diff(q->t_start, p->t_end) > 0.0 ||
                sc_time_diff(p->t_start, q->t_end) > 0.0)
                continue;             /* not a shared pass, or counted */
            stamp[k] = i;
            c[k].shared++;
        }
    }
    for (k = 0; k < st->n_radar; k++)
        if (k != x && c[k].shared > 0) {
            c[n] = c[k];
            c[n].ref = is_reference(d, &st->radar[k].r);
            n++;
        }
    qsort(c, (size_t)n, sizeof *c, candidate_order);
    member[0] = x;
    for (m = 1; m < d->group && m - 1 < n; m++)
        member[m] = c[m - 1].radar;
    for (i = 1; i < m; i++)           /* ascending: the store's order */
        for (j = i; j > 0 && member[j - 1] > member[j]; j--)
            k = member[j], member[j] = member[j - 1], member[j - 1] = k;
    free(ridx);
    free(stamp);
    free(c);
    return m;
}

/* --rolling: the cache of radar id's neighbourhood (NULL without) */
static sc_camp_cache *
group_cache(netd *d, const char *id, sc_epoch **first)
{
    int i;
    if (!d->rolling)
        return NULL;
    if (!d->gc && !(d->gc = calloc(NETSTORE_MAX_RADARS, sizeof *d->gc)))
        return NULL;
    for (i = 0; i < d->n_gc && strcmp(d->gc[i].radar, id); i++)
        ;
    if (i == d->n_gc) {
        if (i == NETSTORE_MAX_RADARS || !(d->gc[i].lin = calloc(NETD_GROUP_CACHE,
                                                                 sizeof *d->gc[i].lin)))
            return NULL;
        snprintf(d->gc[i].radar, sizeof d->gc[i].radar, "%s", id);
        sc_camp_cache_init(&d->gc[i].cache, d->gc[i].lin, NETD_GROUP_CACHE);
        d->n_gc++;
    }
    *first = &d->gc[i].first;
    return &d->gc[i].cache;
}

/* radar id's last corrections kept (text taken over) */
static void
keep_last(netd *d, const char *id, char *text, size_t len)
{
    int i;
    for (i = 0; i < d->n_last && strcmp(d->last[i].radar, id); i++)
        ;
    if (i == NETSTORE_MAX_RADARS) {
        free(text);
        return;
    }
    if (i == d->n_last)
        snprintf(d->last[d->n_last++].radar, NETMSG_ID_MAX, "%s", id);
    free(d->last[i].text);
    d->last[i].text = text;
    d->last[i].len = len;
}

/* radar x's neighbourhood solved, its corrections published */
static int
solve_group(netd *d, int x, double *solve_s)
{
    problem pb;
    int member[SC_CAMP_MAX_RADARS], n_own, r, ex;
    char id[NETMSG_ID_MAX];
    snprintf(id, sizeof id, "%s", d->st.radar[x].r.radar);
    memset(&pb, 0, sizeof pb);
    pb.d = d;
    if ((pb.n_member = choose_group(d, x, member, &n_own)) < 0)
        return EX_INTERNAL;
    if (n_own == 0)
        return EX_OK;                 /* no pass of its own in the span */
    pb.member = member;
    pb.cache = group_cache(d, id, &pb.cache_first);
    ex = run_solve(&pb);
    *solve_s += pb.solve_s;
    if (ex == EX_OK) {
        char *text, names[SC_CAMP_MAX_RADARS * (NETMSG_ID_MAX + 1)] = "";
        size_t len;
        for (r = 0; r < pb.n_radar; r++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", r ? " " : "",
                     pb.rd[r]->r.radar);
        say(d, "radar %s: neighbourhood %s, %d passes, %.2f s: %d iterations, %d clusters, %s",
            id, names, pb.n, pb.solve_s, pb.res.iterations, pb.res.n_clusters,
            pb.res.converged ? "converged" : "not converged");
        r = radar_index(&pb, id);
        ex = publish_radar(d, &pb, r, &text, &len);
        if (text)
            keep_last(d, id, text, len);
    } else {
        fprintf(stderr, PROG ": radar %s: its neighbourhood's solve failed\n", id);
    }
    d->n_clusters = pb.res.n_clusters;
    d->last_cache = pb.cache;
    problem_free(&pb);
    return ex;
}

static int
is_dirty(const netd *d, const char *id)
{
    int i;
    for (i = 0; i < d->n_dirty && strcmp(d->dirty_radar[i], id); i++)
        ;
    return d->all_dirty || i < d->n_dirty;
}

/* a network above the group size: the neighbourhood of every radar whose
 * passes changed solved, its corrections published; --json: every
 * radar's last corrections.  Between two neighbourhoods the broker's
 * connection is served (a full solve of a large network takes minutes,
 * beyond its keepalive): a message taken in then marks its radar for the
 * next solve, and may move the store's indices, so the radars to solve
 * are noted by id first */
static int
solve_groups(netd *d)
{
    char (*centre)[NETMSG_ID_MAX] = calloc(NETSTORE_MAX_RADARS, sizeof *centre);
    char **texts = NULL, *json = NULL;
    size_t *lens = NULL, len = 0;
    uint64_t key = netstore_key(&d->st);
    double solve_s = 0.0;
    int i, j, n = 0, ex = EX_OK, e;
    if (!centre)
        return EX_INTERNAL;
    say(d, "%d radars: in neighbourhoods of %d", d->st.n_radar, d->group);
    for (i = 0; i < d->st.n_radar; i++)
        if (is_dirty(d, d->st.radar[i].r.radar))
            snprintf(centre[n++], NETMSG_ID_MAX, "%s", d->st.radar[i].r.radar);
    d->n_dirty = d->all_dirty = 0;
    for (j = 0; j < n; j++) {
        const netstore_radar *r = netstore_find_radar(&d->st, centre[j]);
        if (!r)
            continue;
        solution_id(d, d->solution, sizeof d->solution);   /* of what it solves */
        if ((e = solve_group(d, (int)(r - d->st.radar), &solve_s)) != EX_OK && ex == EX_OK)
            ex = e;
        if (d->m && j + 1 < n)
            broker_loop(d, 0);
    }
    texts = calloc((size_t)d->st.n_radar + 1, sizeof *texts);
    lens = calloc((size_t)d->st.n_radar + 1, sizeof *lens);
    for (i = 0; texts && lens && i < d->st.n_radar; i++)
        for (j = 0; j < d->n_last; j++)
            if (!strcmp(d->last[j].radar, d->st.radar[i].r.radar))
                texts[i] = d->last[j].text, lens[i] = d->last[j].len;
    if (!texts || !lens || !(json = solution_json(d, solve_s, texts, lens, d->st.n_radar, &len)))
        ex = EX_INTERNAL;
    else if ((e = write_json(d, json, len)) != EX_OK && ex == EX_OK)
        ex = e;
    say(d, "%d neighbourhoods solved in %.2f s", n, solve_s);
    free(json);
    free(texts);
    free(lens);
    free(centre);
    d->solved_key = key;              /* what came in between: solved next */
    d->solved_ok = ex == EX_OK;
    return ex;
}

/* solve what the store holds, publish, write --json */
static int
solve_and_publish(netd *d)
{
    problem pb;
    char *json = NULL;
    size_t len = 0;
    int ex, ex2;
    memset(&pb, 0, sizeof pb);
    pb.d = d;
    solution_id(d, d->solution, sizeof d->solution);
    if (d->st.n_radar > d->group)
        return solve_groups(d);
    d->n_dirty = d->all_dirty = 0;
    pb.cache = d->lin ? &d->cache : NULL;
    pb.cache_first = &d->cache_first;
    d->last_cache = pb.cache;
    say(d, "solving %d passes of %d radars (solution %s)", d->st.n, d->st.n_radar, d->solution);
    ex = run_solve(&pb);
    if (ex == EX_OK) {
        say(d, "solved in %.2f s: %d iterations, %d clusters, %s", pb.solve_s,
            pb.res.iterations, pb.res.n_clusters, pb.res.converged ? "converged"
                                                                    : "not converged");
        ex = publish_solution(d, &pb, &json, &len);
        if ((ex2 = write_json(d, json, len)) != EX_OK && ex == EX_OK)
            ex = ex2;
    }
    free(json);
    problem_free(&pb);
    d->solved_key = netstore_key(&d->st);
    d->solved_ok = ex == EX_OK;
    d->n_clusters = pb.res.n_clusters;
    return ex;
}

/* ---- the modes ----------------------------------------------------------------- */

static int
open_dirs(const netd *d)
{
    char err[1300];
    if ((d->store && netq_open(d->store, err, sizeof err) < 0) ||
        (d->queue && netq_open(d->queue, err, sizeof err) < 0))
        return fprintf(stderr, PROG ": %s\n", err), -1;
    return 0;
}

static int
load_leap(netd *d)
{
    char msg[512];
    int st = leapfile_load(d->in.o.leap_path, 0, &d->in.lt, &d->in.use_lt, msg, sizeof msg);
    d->in.prog = PROG;
    if (st == LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return -1;
    }
    return eopopt_load(&d->in.o.eop, PROG);
}

static int
cmp_time(const void *a, const void *b)
{
    return pass_order(a, b);
}

static int
cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* --each-pass: the passes of the store fed one at a time, in time order
 * (in neighbourhoods: each pass updates its radar's) */
static int
run_each_pass(netd *d)
{
    netstore all = d->st;
    netstore_pass **order = malloc((size_t)all.n * sizeof *order + 1);
    double *t = malloc((size_t)all.n * sizeof *t + 1), t0, c0, cpu_total = 0.0;
    double *cpu = malloc((size_t)all.n * sizeof *cpu + 1);
    int i, ex = EX_OK, quiet = d->quiet;
    if (!order || !t || !cpu)
        return free(order), free(t), free(cpu), EX_INTERNAL;
    netstore_init(&d->st);
    for (i = 0; i < all.n_radar; i++)
        netstore_put_radar(&d->st, &all.radar[i].r);
    for (i = 0; i < all.n; i++)
        order[i] = &all.pass[i];
    qsort(order, (size_t)all.n, sizeof *order, cmp_time);
    d->quiet = 1;
    d->n_dirty = d->all_dirty = 0;
    for (i = 0; i < all.n && ex == EX_OK; i++) {
        const sc_camp_cache *cc;
        char radar[NETMSG_ID_MAX];
        snprintf(radar, sizeof radar, "%s", order[i]->p.radar);
        netstore_put_pass(&d->st, &order[i]->p);      /* takes the pass over */
        mark_dirty(d, radar);
        t0 = now_s();
        c0 = cpu_s();
        ex = solve_and_publish(d);
        t[i] = now_s() - t0;
        cpu[i] = cpu_s() - c0;
        cpu_total += cpu[i];
        cc = d->last_cache;
        if (!quiet)
            fprintf(stderr, PROG ": update %d: %d passes, %.3f s, %d clusters (%d reused, %d "
                    "warm, %d cold)\n", i + 1, d->st.n, t[i], d->n_clusters,
                    cc ? cc->n_reused : 0, cc ? cc->n_warm : 0,
                    cc ? cc->n_cold : d->n_clusters);
    }
    d->quiet = quiet;
    if (i > 0) {
        double last = t[i - 1];
        qsort(t, (size_t)i, sizeof *t, cmp_double);
        qsort(cpu, (size_t)i, sizeof *cpu, cmp_double);
        say(d, "%d updates: median %.3f s, largest %.3f s, the last %.3f s; CPU median %.3f s, "
            "largest %.3f s, total %.1f s; corrections out: %ld messages, %.0f bytes", i,
            t[i / 2], t[i - 1], last, cpu[i / 2], cpu[i - 1], cpu_total, d->n_corr_out,
            d->corr_bytes_out);
    }
    netstore_free(&all);
    free(order);
    free(t);
    free(cpu);
    return ex;
}

static int
run_offline(netd *d)
{
    if (load_leap(d) < 0 || load_dir(d, d->offline) < 0)
        return EX_DATA;
    d->all_dirty = 1;
    return d->each_pass ? run_each_pass(d) : solve_and_publish(d);
}

/* the solver: receive, settle, solve, publish; --once: one solve */
static int
run_solver(netd *d)
{
    double t_start = now_s();
    int ex = EX_OK;
    if (load_leap(d) < 0 || open_dirs(d) < 0 || (d->store && load_dir(d, d->store) < 0))
        return EX_DATA;
    d->dirty = d->st.n > 0;
    d->all_dirty = 1;
    d->t_last_msg = now_s();
    if ((ex = broker_open(d)) != EX_OK)
        return ex;
    while (!got_signal) {
        if (broker_loop(d, 100) < 0) {
            ex = EX_BROKER;
            break;
        }
        if (d->dirty && d->st.n >= d->min_passes && now_s() - d->t_last_msg >= d->settle_s) {
            d->dirty = 0;
            if (netstore_key(&d->st) != d->solved_key || !d->solved_ok)
                ex = solve_and_publish(d);
            if (d->once) {
                if (drain(d) < 0 && ex == EX_OK)
                    ex = EX_BROKER;
                break;
            }
        }
        if (d->timeout_s > 0 && now_s() - t_start > d->timeout_s) {
            fprintf(stderr, PROG ": timed out after %.0f s (%d passes, %d radars held)\n",
                    d->timeout_s, d->st.n, d->st.n_radar);
            ex = EX_DATA;
            break;
        }
    }
    broker_close(d);
    return ex;
}

/* the first tag as UTC, 20260301T040632Z: a pass id that stays the same
 * however often the file is published */
static void
pass_id_of(const netd *d, sc_epoch t, char *id, size_t n)
{
    sc_civil u;
    if (sc_time_to_utc(d->in.use_lt ? &d->in.lt : NULL, t, &u) < 0)
        snprintf(id, n, "t%lld", (long long)t.s);
    else
        snprintf(id, n, "%04d%02d%02dT%02d%02d%02dZ", u.year, u.month, u.day, u.hour, u.minute,
                 (int)floor(u.second));
}

/* campaign pass j as a pass record (its arrays point into the campin) */
static void
make_pass_msg(netd *d, int j, netmsg_pass *p)
{
    const campin *c = &d->in;
    const campin_pass *cp = &c->pass[c->cp_pass[j]];
    const sc_camp_pass *q = &c->cp[j];
    sc_epoch tm;
    int i;
    memset(p, 0, sizeof *p);
    snprintf(p->radar, sizeof p->radar, "%s", c->radar[q->radar].name);
    snprintf(p->target, sizeof p->target, "%s", c->target[q->target]);
    snprintf(p->source, sizeof p->source, PROG " " SELFCAL_VERSION_STRING);
    p->revision = d->revision;
    p->t_start = cp->span.t_start;
    p->t_end = sc_time_add(cp->span.t_start, cp->span.duration_s);
    pass_id_of(d, p->t_start, p->pass_id, sizeof p->pass_id);
    p->max_el_rad = -SC_PI / 2;
    for (i = 0; i < q->n; i++)
        if (q->obs[i].el_rad > p->max_el_rad)
            p->max_el_rad = q->obs[i].el_rad;
    p->e0_prep_rad = q->e0_prep;
    tm = sc_time_add(p->t_start, 0.5 * cp->span.duration_s);
    if (campin_eop(&d->in, tm, &p->dut1_s, &p->xp_rad, &p->yp_rad) == SC_OK)
        p->have_eop = 1, p->eop_t = tm;
    p->n = q->n;
    p->obs = (sc_obs *)q->obs;
    p->sigma = (double (*)[3])q->sigma;
    p->refr = (double (*)[2])q->refr;
    p->refr_de = (double (*)[2])q->refr_de;
}

static void
make_radar_msg(const netd *d, int r, netmsg_radar *m)
{
    const campin_radar *q = &d->in.radar[r];
    int k;
    netmsg_radar_defaults(m);
    snprintf(m->radar, sizeof m->radar, "%s", q->name);
    snprintf(m->source, sizeof m->source, PROG " " SELFCAL_VERSION_STRING);
    m->revision = d->revision;
    m->lat_deg = q->geo[0];
    m->lon_deg = q->geo[1];
    m->h_m = q->geo[2];
    m->reference = q->ref;
    if (d->terms_given)
        m->estimate = d->terms;
    for (k = 0; k < SC_CT_N; k++)
        m->consider_sigma[k] = d->consider[k];
    for (k = 0; k < 3; k++)
        m->sigma[k] = d->in.o.m.sigma[k] * (k ? 1e-3 : 1.0);
    m->tag_ref = d->in.o.m.tag;
}

typedef struct {
    char topic[TOPIC_MAX];
    char *text;
    size_t len;
    int retain;
} outmsg;

/* the descriptions and pass records to send */
static int
make_messages(netd *d, outmsg *out, int *n_out)
{
    char why[NETMSG_WHY_MAX];
    int r, j, n = 0;
    for (r = 0; r < d->in.n_radars; r++) {
        netmsg_radar m;
        make_radar_msg(d, r, &m);
        snprintf(out[n].topic, TOPIC_MAX, "%s/%s/desc", d->prefix, m.radar);
        if (netmsg_encode_radar(&m, &out[n].text, &out[n].len, why, sizeof why) < 0)
            return fprintf(stderr, PROG ": radar %s: %s\n", m.radar, why), -1;
        out[n].retain = 1;
        store_message(d, NETMSG_KIND_RADAR, m.radar, NULL, out[n].text, out[n].len);
        n++;
    }
    for (j = 0; j < d->in.n_cp; j++) {
        netmsg_pass p;
        make_pass_msg(d, j, &p);
        snprintf(out[n].topic, TOPIC_MAX, "%s/%s/pass/%s", d->prefix, p.radar, p.pass_id);
        if (netmsg_encode_pass(&p, &out[n].text, &out[n].len, why, sizeof why) < 0)
            return fprintf(stderr, PROG ": %s: %s\n", out[n].topic, why), -1;
        out[n].retain = 0;
        store_message(d, NETMSG_KIND_PASS, p.radar, p.pass_id, out[n].text, out[n].len);
        say(d, "%s: %d points, %zu bytes", out[n].topic, p.n, out[n].len);
        n++;
    }
    *n_out = n;
    return 0;
}

static int
send_messages(netd *d, const outmsg *out, int n)
{
    double t0 = now_s();
    int i, ex;
    if ((ex = broker_open(d)) != EX_OK) {
        broker_close(d);
        return ex;
    }
    while (!d->connected && !d->refused && !got_signal && now_s() - t0 < 30.0)
        broker_loop(d, 100);
    if (!d->connected) {
        if (!d->refused)
            fprintf(stderr, PROG ": no connection to %s:%d\n", d->host, d->port);
        broker_close(d);
        return EX_BROKER;
    }
    for (i = 0; i < n; i++)
        if (publish(d, out[i].topic, out[i].text, out[i].len, out[i].retain) < 0)
            ex = EX_BROKER;
    if (drain(d) < 0 || d->n_pub_refused > 0)
        ex = EX_BROKER;
    else
        say(d, "%d messages published and acknowledged", n);
    broker_close(d);
    return ex;
}

/* every message in the queue published (again), its id noted */
static int
resend_queue(netd *d)
{
    char (*names)[NETQ_NAME_MAX], err[1300], why[NETMSG_WHY_MAX], topic[TOPIC_MAX];
    int i, retain, cnt = netq_list(d->queue, &names, err, sizeof err);
    if (cnt < 0)
        return fprintf(stderr, PROG ": %s\n", err), -1;
    free(d->sent);
    d->n_sent = d->n_pending = 0;
    if (!(d->sent = calloc((size_t)cnt + 1, sizeof *d->sent)))
        return free(names), -1;
    for (i = 0; i < cnt; i++) {
        size_t len;
        char *text = netq_read(d->queue, names[i], &len, err, sizeof err);
        struct sent_msg *m = &d->sent[d->n_sent];
        if (!text || netmsg_topic(text, len, d->prefix, topic, sizeof topic, &retain, why,
                                  sizeof why) < 0) {
            fprintf(stderr, PROG ": %s/%s: left in the queue: %s\n", d->queue, names[i],
                    text ? why : err);
            free(text);
            continue;
        }
        strcpy(m->name, names[i]);
        if (publish_mid(d, topic, text, len, retain, &m->mid) == 0)
            d->n_sent++, d->n_pending++;
        free(text);
    }
    say(d, "%d message%s of the queue %s published", d->n_pending, d->n_pending == 1 ? "" : "s",
        d->queue);
    free(names);
    return 0;
}

/* --queue: send what the queue holds until each is acknowledged (a lost
 * connection sends the rest again); what is left stays for the next run */
static int
send_queue(netd *d)
{
    char (*names)[NETQ_NAME_MAX], err[1300];
    double t0 = now_s(), lim = (d->retry_for_s > 0 ? d->retry_for_s : 0.0) + 30.0;
    int ex = broker_open(d), left;
    while (ex == EX_OK && !got_signal && now_s() - t0 < lim) {
        if (broker_loop(d, 100) < 0)
            break;
        if (d->resend) {
            d->resend = 0;
            if (resend_queue(d) < 0)
                break;
        }
        if (d->connected && d->n_sent > 0 && d->n_pending == 0)
            break;
        if (d->connected && d->ever_connected && d->n_sent == 0 && !d->resend)
            break;                        /* an empty queue */
    }
    broker_close(d);
    if ((left = netq_list(d->queue, &names, err, sizeof err)) < 0)
        return fprintf(stderr, PROG ": %s\n", err), EX_INTERNAL;
    free(names);
    if (left > 0) {
        fprintf(stderr, PROG ": %d message%s left in the queue %s (sent at the next run)\n",
                left, left == 1 ? "" : "s", d->queue);
        return EX_BROKER;
    }
    say(d, "the queue is empty: every message acknowledged");
    return ex == EX_OK && d->n_pub_refused == 0 ? EX_OK : EX_BROKER;
}

/* the messages written to the queue (the queue's copy is what is sent) */
static int
queue_messages(const netd *d, const outmsg *out, int n)
{
    char err[1300], why[NETMSG_WHY_MAX];
    int i;
    for (i = 0; i < n; i++) {
        char name[NETQ_NAME_MAX], topic[TOPIC_MAX];
        int retain, kind = netmsg_kind(out[i].text, out[i].len, why, sizeof why);
        const char *p = out[i].topic + strlen(d->prefix) + 1, *sl = strchr(p, '/');
        char radar[NETMSG_ID_MAX];
        size_t k = (size_t)(sl - p);
        memcpy(radar, p, k);
        radar[k] = '\0';
        if (netmsg_topic(out[i].text, out[i].len, d->prefix, topic, sizeof topic, &retain, why,
                         sizeof why) < 0 ||
            netq_name(kind, radar, kind == NETMSG_KIND_PASS ? strrchr(topic, '/') + 1 : NULL,
                      name, sizeof name) < 0 ||
            netq_put(d->queue, name, out[i].text, out[i].len, err, sizeof err) < 0)
            return fprintf(stderr, PROG ": the queue: %s\n", err), -1;
    }
    return 0;
}

static int
run_publisher(netd *d)
{
    outmsg *out;
    int n = 0, i, ex = open_dirs(d) < 0 ? EX_DATA : campin_load(&d->in, PROG);
    if (d->in.n_passes > 0 && (!d->quiet || ex != EX_OK))
        campin_print_passes(&d->in, stderr);
    if (ex != EX_OK)
        return ex == 5 ? EX_DATA : ex;
    if (!(out = calloc((size_t)(d->in.n_radars + d->in.n_cp), sizeof *out)))
        return EX_INTERNAL;
    ex = make_messages(d, out, &n) < 0 ? EX_DATA : EX_OK;
    if (ex == EX_OK && d->queue && queue_messages(d, out, n) < 0)
        ex = EX_DATA;
    if (ex == EX_OK && !d->no_broker)
        ex = d->queue ? send_queue(d) : send_messages(d, out, n);
    for (i = 0; i < d->in.n_radars + d->in.n_cp; i++)
        free(out[i].text);
    free(out);
    return ex;
}

static void
defaults(netd *d)
{
    sc_camp_config dflt;
    memset(d, 0, sizeof *d);
    campin_opts_defaults(&d->in.o);
    sc_camp_defaults(&dflt);
    d->in.o.min_obs = dflt.min_obs;
    d->in.o.min_arc_s = dflt.min_arc_s;
    d->host = "127.0.0.1";
    d->port = 1883;
    d->prefix = "selfcal/v1";
    d->session_expiry = 604800;
    d->settle_s = 2.0;
    d->min_passes = 1;
    d->link_window = -1.0;
    d->stm_degree = -1;
    d->span_days = 3.0;
    d->group = SC_CAMP_MAX_RADARS;
    netstore_init(&d->st);
}

static void
signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &sa, NULL);
}

int
main(int argc, char **argv)
{
    static netd d;
    static char cid[NETMSG_ID_MAX];
    int st, ex;
    cli_set_prog(PROG);
    sc_gsl_quiet();
    defaults(&d);
    st = cli_parse(argc, argv, netd_options, on_option, &d);
    if (st == CLI_VERSION)
        return EX_OK;
    if (st == CLI_HELP)
        return fputs(usage_text, stdout), fputs(usage_more, stdout), EX_OK;
    if (st < 0 || check_args(&d) < 0)
        return EX_USAGE;
    if (!d.client_id) {
        snprintf(cid, sizeof cid, d.publish ? "selfcal-pub-%.40s" : "selfcal-netd",
                 d.in.n_radars > 0 ? d.in.radar[0].name : "");
        d.client_id = cid;
    }
    if (d.rolling) {
        if (!(d.lin = calloc(NETD_CACHE, sizeof *d.lin)))
            return fprintf(stderr, PROG ": out of memory\n"), EX_INTERNAL;
        sc_camp_cache_init(&d.cache, d.lin, NETD_CACHE);
    }
    signals();
    ex = d.publish ? run_publisher(&d) : d.offline ? run_offline(&d) : run_solver(&d);
    netstore_free(&d.st);
    campin_free(&d.in);
    free(d.lin);
    free(d.sent);
    for (st = 0; st < d.n_last; st++)
        free(d.last[st].text);
    for (st = 0; st < d.n_gc; st++)
        free(d.gc[st].lin);
    free(d.gc);
    return ex;
}
