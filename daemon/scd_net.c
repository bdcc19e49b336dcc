/*
 * scd_net.c - pass records to the broker, the network solver's
 * corrections from it (scd_net.h).  libmosquitto without its threads and
 * without its blocking calls: the socket sits in selfcald's ppoll.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "scd_log.h"
#include "scd_net.h"

#ifdef SELFCAL_HAVE_NET
#include <mosquitto.h>

#include "eop.h"
#include "netmsg.h"
#include "netq.h"
#include "scd_met.h"
#include "scd_writeback.h"
#include "selfcal/version.h"

#define NET_KEEPALIVE_S 30
#define NET_RETRY_MIN_S 1.0
#define NET_RETRY_MAX_S 30.0
#define NET_TOPIC_MAX 300

/* a message published and not yet acknowledged: its queue file (or,
 * resent, its file among those awaiting a solution) */
typedef struct {
    int mid;
    int awaiting;              /* a resend from the awaiting directory */
    char name[NETQ_NAME_MAX];
} net_sent;

/* a pass record the broker acknowledged that no solution has listed yet
 * (the end-to-end acknowledgement: a corr message's pass_ids): sent
 * again at next_s, the interval doubling, until one does or it is older
 * than [net] resend_max_age_days */
typedef struct {
    char name[NETQ_NAME_MAX];
    double next_s, interval_s; /* monotonic */
    double since_unix;         /* first acknowledged by the broker */
} net_wait;

static struct {
    int on;
    struct mosquitto *m;
    char host[256], prefix[128], radar[NETMSG_ID_MAX], queue[SCD_CONF_PATH_MAX + 8];
    int port;
    int connected, connecting;
    int tls;                   /* [net] cafile given */
    int connack_refused;       /* this attempt refused by the broker's CONNACK */
    double next_try;           /* monotonic s: the next connection attempt */
    double retry_s;            /* the back-off, doubled to NET_RETRY_MAX_S */
    net_sent *sent;
    int n_sent, cap_sent;
    char awaiting[SCD_CONF_PATH_MAX + 24]; /* QUEUE-awaiting: acknowledged, not yet used */
    double resend_s, max_age_s;            /* [net] resend_s (0: off), resend_max_age_days */
    net_wait *wait;
    int n_wait, cap_wait;
    double agree_k;            /* [campaign] agree_k */
    int agree;                 /* successive solutions that agreed */
    scd_net_status st;
} N;

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
set_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

static void
set_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(N.st.last_error, sizeof(N.st.last_error), fmt, ap);
    va_end(ap);
}

/* USER:PASSWORD from the file's first line (selfcal-netd's format) */
static int
read_password(const char *path, char *user, size_t nu, char *pw, size_t np)
{
    char line[512], *colon;
    FILE *f = fopen(path, "r");
    if (!f)
        return scd_log(LOG_ERR, "net: %s: %s", path, strerror(errno)), -1;
    if (!fgets(line, sizeof(line), f))
        line[0] = '\0';
    fclose(f);
    line[strcspn(line, "\r\n")] = '\0';
    colon = strchr(line, ':');
    if (!colon || colon == line || (size_t)(colon - line) >= nu || strlen(colon + 1) >= np) {
        memset(line, 0, sizeof(line));
        return scd_log(LOG_ERR, "net: %s:1: expected USER:PASSWORD", path), -1;
    }
    *colon = '\0';
    snprintf(user, nu, "%s", line);
    snprintf(pw, np, "%s", colon + 1);
    memset(line, 0, sizeof(line));
    return 0;
}

static int
queue_count(void)
{
    char (*names)[NETQ_NAME_MAX], err[SCD_CONF_PATH_MAX + 200];
    int n = netq_list(N.queue, &names, err, sizeof(err));
    if (n < 0)
        return set_error("%s", err), 0;
    free(names);
    return n;
}

/* p with room for one more element (n used of *cap, doubled when full):
 * p itself, the larger block, or NULL (out of memory, in the status; p
 * left as it was) */
static void *
grow(void *p, int *cap, int n, size_t size)
{
    void *q;
    int c;
    if (n < *cap)
        return p;
    c = *cap ? 2 * *cap : 16;
    if (!(q = realloc(p, (size_t)c * size)))
        return set_error("out of memory"), NULL;
    *cap = c;
    return q;
}

static int
publish(const char *name, const char *text, size_t len, int awaiting)
{
    char topic[NET_TOPIC_MAX], why[NETMSG_WHY_MAX];
    void *q;
    int retain, mid, rc;
    if (netmsg_topic(text, len, N.prefix, topic, sizeof(topic), &retain, why, sizeof(why)) < 0) {
        set_error("%s/%s: left in the queue: %s", N.queue, name, why);
        return -1;
    }
    if (!(q = grow(N.sent, &N.cap_sent, N.n_sent, sizeof(*N.sent))))
        return -1;
    N.sent = q;
    rc = mosquitto_publish_v5(N.m, &mid, topic, (int)len, text, 1, retain, NULL);
    if (rc != MOSQ_ERR_SUCCESS) {
        set_error("%s: publish failed: %s", topic, mosquitto_strerror(rc));
        return -1;
    }
    N.sent[N.n_sent].mid = mid;
    N.sent[N.n_sent].awaiting = awaiting;
    snprintf(N.sent[N.n_sent].name, NETQ_NAME_MAX, "%s", name);
    N.n_sent++;
    N.st.published++;
    return 0;
}

/* every message of the queue published again (a new connection) */
static void
resend_queue(void)
{
    char (*names)[NETQ_NAME_MAX], err[SCD_CONF_PATH_MAX + 200];
    int i, n = netq_list(N.queue, &names, err, sizeof(err)), sent = 0;
    N.n_sent = 0;
    if (n < 0) {
        set_error("%s", err);
        scd_log(LOG_WARNING, "net: %s", err);
        return;
    }
    for (i = 0; i < n; i++) {
        size_t len;
        char *text = netq_read(N.queue, names[i], &len, err, sizeof(err));
        if (!text)
            set_error("%s", err);
        else if (publish(names[i], text, len, 0) == 0)
            sent++;
        free(text);
    }
    free(names);
    if (sent > 0)
        scd_log(LOG_INFO, "net: %d queued message%s published", sent, sent == 1 ? "" : "s");
}

/* a connection attempt failed with rc (errno e): the reason in the status */
static void
connect_error(int rc, int e)
{
    /* a TLS handshake that fails is a protocol error or an errno other
     * than the broker being away: say what to look at */
    int unreachable = rc == MOSQ_ERR_ERRNO && (e == ECONNREFUSED || e == ETIMEDOUT ||
                                               e == EHOSTUNREACH || e == ENETUNREACH);
    set_error("cannot connect to %s:%d%s: %s%s", N.host, N.port, N.tls ? " over TLS" : "",
              rc == MOSQ_ERR_ERRNO ? strerror(e) : mosquitto_strerror(rc),
              N.tls && !unreachable ? " (the TLS handshake failed: this radar's certificate "
              "refused by the broker, or the broker's not signed by [net] cafile)" : "");
}

static void
on_connect(struct mosquitto *m, void *obj, int rc, int flags, const mosquitto_property *p)
{
    char topic[NET_TOPIC_MAX];
    (void)obj, (void)flags, (void)p;
    N.connecting = 0;
    if (rc != 0) {
        N.connack_refused = 1;
        set_error("the broker refused the connection: %s", mosquitto_reason_string(rc));
        scd_log(LOG_WARNING, "net: %s:%d: %s", N.host, N.port, N.st.last_error);
        return;
    }
    N.connected = 1;
    N.retry_s = NET_RETRY_MIN_S;
    N.st.connects++;
    scd_log(LOG_NOTICE, "net: connected to %s:%d as radar %s", N.host, N.port, N.radar);
    snprintf(topic, sizeof(topic), "%s/%s/corr", N.prefix, N.radar);
    if ((rc = mosquitto_subscribe_v5(m, NULL, topic, 1, 0, NULL)) != MOSQ_ERR_SUCCESS)
        set_error("%s: subscribe failed: %s", topic, mosquitto_strerror(rc));
    resend_queue();
}

static void
on_disconnect(struct mosquitto *m, void *obj, int rc, const mosquitto_property *p)
{
    (void)m, (void)obj, (void)p;
    if (N.connected && rc != 0) {
        set_error("the broker went away: %s", mosquitto_strerror(rc));
        scd_log(LOG_WARNING, "net: %s:%d: %s: reconnecting, passes queued meanwhile", N.host,
                N.port, N.st.last_error);
    }
    N.connected = N.connecting = 0;
    N.n_sent = 0;              /* the queue is published again at the next connection */
    N.next_try = mono_s() + N.retry_s;
}

/* name's place among the records awaiting a solution, or -1 */
static int
wait_find(const char *name)
{
    int i;
    for (i = 0; i < N.n_wait; i++)
        if (!strcmp(N.wait[i].name, name))
            return i;
    return -1;
}

/* name awaits a solution from now (since_unix: when the broker first had
 * it); 0, or -1 (out of memory: it is simply not sent again) */
static int
wait_add(const char *name, double since_unix)
{
    void *q;
    if (wait_find(name) >= 0)
        return 0;
    if (!(q = grow(N.wait, &N.cap_wait, N.n_wait, sizeof(*N.wait))))
        return -1;
    N.wait = q;
    snprintf(N.wait[N.n_wait].name, NETQ_NAME_MAX, "%s", name);
    N.wait[N.n_wait].interval_s = N.resend_s;
    N.wait[N.n_wait].next_s = mono_s() + N.resend_s;
    N.wait[N.n_wait].since_unix = since_unix;
    N.n_wait++;
    N.st.awaiting = N.n_wait;
    return 0;
}

/* the i-th awaiting record done with: used by a solution, or too old */
static void
wait_drop(int i)
{
    if (netq_remove(N.awaiting, N.wait[i].name) < 0 && errno != ENOENT)
        set_error("%s/%s: %s", N.awaiting, N.wait[i].name, strerror(errno));
    N.wait[i] = N.wait[--N.n_wait];
    N.st.awaiting = N.n_wait;
}

/* a pass record the broker acknowledged: from the queue to the records
 * awaiting a solution (written there before it leaves the queue) */
static int
to_awaiting(const char *name)
{
    char err[SCD_CONF_PATH_MAX + 200];
    size_t len;
    char *text;
    int rc = 0;
    if (!N.resend_s || !strstr(name, "@pass@"))
        return 0;
    if (!(text = netq_read(N.queue, name, &len, err, sizeof(err))) ||
        netq_put(N.awaiting, name, text, len, err, sizeof(err)) < 0) {
        set_error("%s", err);
        rc = -1;
    } else {
        rc = wait_add(name, (double)time(NULL));
    }
    free(text);
    return rc;
}

static void
on_publish(struct mosquitto *m, void *obj, int mid, int rc, const mosquitto_property *p)
{
    int i;
    (void)m, (void)obj, (void)p;
    for (i = 0; i < N.n_sent && N.sent[i].mid != mid; i++)
        ;
    if (i == N.n_sent)
        return;
    if (rc >= 0x80) {
        /* refused (the ACL): kept in the queue, sent again at the next
         * connection, where an operator's fix of the ACL lets it through */
        N.st.refused++;
        set_error("%s refused by the broker: %s", N.sent[i].name, mosquitto_reason_string(rc));
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
    } else if (N.sent[i].awaiting) {
        N.st.acked++;             /* a resend: it still awaits a solution */
    } else if (to_awaiting(N.sent[i].name) < 0) {
        /* kept in the queue: sent again at the next connection */
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
    } else if (netq_remove(N.queue, N.sent[i].name) < 0) {
        set_error("%s/%s: %s", N.queue, N.sent[i].name, strerror(errno));
    } else {
        N.st.acked++;
    }
    N.sent[i] = N.sent[--N.n_sent];
}

/* the corrections: this radar's, a new solution, converged, status 0 */
static void
take_corr(const char *buf, size_t len)
{
    netmsg_corr c;
    char why[NETMSG_WHY_MAX], dt_text[64];
    int k;
    if (netmsg_decode_corr(buf, len, &c, why, sizeof(why)) < 0) {
        N.st.corr_refused++;
        set_error("corrections refused: %s", why);
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
        return;
    }
    /* the solver has these passes (whatever its solve gave): they are
     * sent no more */
    for (k = 0; k < c.n_pass_ids && !strcmp(c.radar, N.radar); k++) {
        char name[NETQ_NAME_MAX];
        int w;
        if (netq_name(NETMSG_KIND_PASS, N.radar, c.pass_ids[k], name, sizeof(name)) == 0 &&
            (w = wait_find(name)) >= 0) {
            wait_drop(w);
            N.st.used++;
        }
    }
    if (strcmp(c.radar, N.radar) || c.status != 0 || !c.converged) {
        N.st.corr_refused++;
        set_error("corrections of solution %s refused: %s", c.solution,
                  strcmp(c.radar, N.radar) ? "another radar's" : c.status != 0
                  ? "the solve failed" : "not converged");
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
    } else if (strcmp(c.solution, N.st.solution)) {
        /* agreement with the last accepted solution, the campaign's rule:
         * each zero value within agree_k of its sigma (scd_camp.c) */
        int agree = N.st.solution[0] != '\0';
        for (k = 0; k < 3 && agree; k++)
            if (fabs(c.term[SC_CT_R0 + k].value - N.st.value[k]) >
                N.agree_k * c.term[SC_CT_R0 + k].sigma)
                agree = 0;
        N.agree = agree ? N.agree + 1 : 1;
        N.st.agree = N.agree;
        N.st.corr_received++;
        snprintf(N.st.solution, sizeof(N.st.solution), "%s", c.solution);
        snprintf(N.st.reference, sizeof(N.st.reference), "%s", c.reference);
        N.st.received_unix = (double)time(NULL);
        N.st.n_passes = c.n_passes_total;
        N.st.n_radars = c.n_radars;
        N.st.iterations = c.iterations;
        N.st.sigma0_sq = c.sigma0_sq;
        for (k = 0; k < 3; k++) {
            N.st.value[k] = c.term[SC_CT_R0 + k].value;
            N.st.sigma[k] = c.term[SC_CT_R0 + k].sigma;
        }
        /* the time-tag bias: reported (the clock's error against the
         * reference), never written (the timing system is not the servo's) */
        N.st.dt_status = c.term[SC_CT_DT].status;
        N.st.dt_s = N.st.dt_status == SC_CAMP_ESTIMATED ? c.term[SC_CT_DT].value : 0.0;
        N.st.dt_sigma_s = N.st.dt_status == SC_CAMP_ESTIMATED ? c.term[SC_CT_DT].sigma : 0.0;
        if (N.st.dt_status == SC_CAMP_ESTIMATED)
            snprintf(dt_text, sizeof(dt_text), ", dT %+.4f +- %.4f ms", N.st.dt_s * 1e3,
                     N.st.dt_sigma_s * 1e3);
        else
            dt_text[0] = '\0';
        scd_log(LOG_NOTICE, "net: corrections of solution %s (%d radars, %d passes, reference "
                "%s): R0 %+.3f +- %.3f m, IA %+.5f +- %.5f mrad, IE %+.5f +- %.5f mrad%s "
                "(%d agreeing)", c.solution, c.n_radars, c.n_passes_total,
                c.reference[0] ? c.reference : "none", N.st.value[0], N.st.sigma[0],
                N.st.value[1] * 1e3, N.st.sigma[1] * 1e3, N.st.value[2] * 1e3,
                N.st.sigma[2] * 1e3, dt_text, N.agree);
        scd_writeback_network(c.solution, N.st.value, N.st.sigma, c.n_passes_total, N.agree);
    }
    netmsg_corr_free(&c);
}

static void
on_message(struct mosquitto *m, void *obj, const struct mosquitto_message *msg,
           const mosquitto_property *p)
{
    (void)m, (void)obj, (void)p;
    take_corr(msg->payload, (size_t)msg->payloadlen);
}

static void
on_log(struct mosquitto *m, void *obj, int level, const char *text)
{
    (void)m, (void)obj;
    if (level & MOSQ_LOG_ERR) {
        set_error("mosquitto: %s", text);
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
    }
}

/* the radar's description, queued (sent at each connection, retained) */
static int
queue_desc(const scd_config *c)
{
    netmsg_radar r;
    char *text, why[NETMSG_WHY_MAX], name[NETQ_NAME_MAX], err[SCD_CONF_PATH_MAX + 200];
    size_t len;
    int k, st;
    netmsg_radar_defaults(&r);
    snprintf(r.radar, sizeof(r.radar), "%s", N.radar);
    snprintf(r.source, sizeof(r.source), "selfcald " SELFCAL_VERSION_STRING);
    r.revision = (long)time(NULL);   /* a restart's description replaces the last */
    r.lat_deg = c->lat_deg;
    r.lon_deg = c->lon_deg;
    r.h_m = c->h_m;
    r.estimate = c->camp_terms;
    for (k = 0; k < 3; k++)
        r.sigma[k] = c->sigma[k];
    if (netmsg_encode_radar(&r, &text, &len, why, sizeof(why)) < 0)
        return scd_log(LOG_ERR, "net: the description: %s", why), -1;
    st = netq_name(NETMSG_KIND_RADAR, N.radar, NULL, name, sizeof(name)) < 0 ? -1
         : netq_put(N.queue, name, text, len, err, sizeof(err));
    free(text);
    if (st < 0)
        scd_log(LOG_ERR, "net: %s", err);
    return st;
}

/* the records awaiting a solution at the last run: awaiting again, since
 * their files' times */
static int
load_awaiting(void)
{
    char (*names)[NETQ_NAME_MAX], err[SCD_CONF_PATH_MAX + 200], path[SCD_CONF_PATH_MAX + 200];
    struct stat sb;
    int i, n;
    if (netq_open(N.awaiting, err, sizeof(err)) < 0 ||
        (n = netq_list(N.awaiting, &names, err, sizeof(err))) < 0)
        return scd_log(LOG_ERR, "net: the records awaiting a solution: %s", err), -1;
    for (i = 0; i < n; i++) {
        snprintf(path, sizeof(path), "%s/%s", N.awaiting, names[i]);
        wait_add(names[i], stat(path, &sb) == 0 ? (double)sb.st_mtime : (double)time(NULL));
    }
    free(names);
    return 0;
}

int
scd_net_init(const scd_config *c)
{
    char user[128], pw[256], err[SCD_CONF_PATH_MAX + 200];
    int rc;
    memset(&N, 0, sizeof(N));
    N.st.enabled = N.on = c->net_enable;
    if (!N.on)
        return 0;
    snprintf(N.host, sizeof(N.host), "%s", c->net_host);
    snprintf(N.prefix, sizeof(N.prefix), "%s", c->net_prefix);
    snprintf(N.radar, sizeof(N.radar), "%s", c->net_radar_id);
    N.port = c->net_port;
    N.agree_k = c->camp_agree_k;
    snprintf(N.st.broker, sizeof(N.st.broker), "%s:%d", N.host, N.port);
    snprintf(N.st.radar, sizeof(N.st.radar), "%s", N.radar);
    if (c->net_queue_dir[0])
        snprintf(N.queue, sizeof(N.queue), "%s", c->net_queue_dir);
    else
        snprintf(N.queue, sizeof(N.queue), "%s/net", c->state_dir);
    if (netq_open(N.queue, err, sizeof(err)) < 0)
        return scd_log(LOG_ERR, "net: the queue: %s", err), -1;
    N.resend_s = c->net_resend_s;
    N.max_age_s = c->net_resend_max_age_days * 86400.0;
    snprintf(N.awaiting, sizeof(N.awaiting), "%s-awaiting", N.queue);
    if (N.resend_s > 0 && load_awaiting() < 0)
        return -1;
    if (queue_desc(c) < 0)
        return -1;
    mosquitto_lib_init();
    if (!(N.m = mosquitto_new(c->net_client_id, true, NULL)))
        return scd_log(LOG_ERR, "net: mosquitto_new: %s", strerror(errno)), -1;
    mosquitto_int_option(N.m, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
    mosquitto_connect_v5_callback_set(N.m, on_connect);
    mosquitto_disconnect_v5_callback_set(N.m, on_disconnect);
    mosquitto_publish_v5_callback_set(N.m, on_publish);
    mosquitto_message_v5_callback_set(N.m, on_message);
    mosquitto_log_callback_set(N.m, on_log);
    if (c->net_password_file[0]) {
        if (read_password(c->net_password_file, user, sizeof(user), pw, sizeof(pw)) < 0)
            return -1;
        rc = mosquitto_username_pw_set(N.m, user, pw);
        memset(pw, 0, sizeof(pw));
        if (rc != MOSQ_ERR_SUCCESS)
            return scd_log(LOG_ERR, "net: %s", mosquitto_strerror(rc)), -1;
    }
    if (c->net_cafile[0] &&
        (rc = mosquitto_tls_set(N.m, c->net_cafile, NULL, c->net_certfile[0] ? c->net_certfile
                                : NULL, c->net_keyfile[0] ? c->net_keyfile : NULL, NULL)) !=
        MOSQ_ERR_SUCCESS)
        return scd_log(LOG_ERR, "net: TLS: %s", mosquitto_strerror(rc)), -1;
    N.tls = c->net_cafile[0] != '\0';
    N.retry_s = NET_RETRY_MIN_S;
    N.connecting = 1;
    N.connack_refused = 0;
    rc = mosquitto_connect_bind_async(N.m, N.host, N.port, NET_KEEPALIVE_S, NULL);
    if (rc != MOSQ_ERR_SUCCESS) {
        connect_error(rc, errno);
        scd_log(LOG_WARNING, "net: %s: retrying, passes queued meanwhile", N.st.last_error);
        N.connecting = 0;
        N.next_try = mono_s() + N.retry_s;
    }
    scd_log(LOG_INFO, "net: radar %s, broker %s:%d, queue %s (%d message%s)", N.radar, N.host,
            N.port, N.queue, queue_count(), queue_count() == 1 ? "" : "s");
    return 0;
}

void
scd_net_fini(void)
{
    if (!N.m)
        return;
    if (N.connected)
        mosquitto_disconnect_v5(N.m, 0, NULL);
    mosquitto_loop_write(N.m, 1);
    mosquitto_destroy(N.m);
    mosquitto_lib_cleanup();
    free(N.sent);
    free(N.wait);
    memset(&N, 0, sizeof(N));
}

void
scd_net_conf(const scd_config *c)
{
    (void)c;   /* [net] keys need a restart (scd_conf_restart_needed) */
}

int
scd_net_pollfds(struct pollfd *fds, int max)
{
    int fd;
    if (!N.m || max < 1 || (fd = mosquitto_socket(N.m)) < 0)
        return 0;
    fds[0].fd = fd;
    fds[0].events = (short)(POLLIN | (mosquitto_want_write(N.m) ? POLLOUT : 0));
    fds[0].revents = 0;
    return 1;
}

/* a read or write that failed: libmosquitto has closed the socket */
static void
loop_rc(int rc, const char *what, int was_connecting)
{
    if (rc == MOSQ_ERR_SUCCESS || rc == MOSQ_ERR_NO_CONN)
        return;
    /* was_connecting: before the call (a failure has run on_disconnect,
     * which clears the flags); a CONNACK refusal keeps the broker's reason */
    if (!N.connack_refused) {     /* else the broker's reason stays */
        if (was_connecting)
            connect_error(rc, errno);
        else
            set_error("%s: %s", what, rc == MOSQ_ERR_ERRNO ? strerror(errno)
                                                            : mosquitto_strerror(rc));
    }
    if (mosquitto_socket(N.m) < 0) {
        N.connected = N.connecting = 0;
        N.n_sent = 0;
        N.next_try = mono_s() + N.retry_s;
    }
}

void
scd_net_handle(const struct pollfd *fds, int n)
{
    if (!N.m || n < 1 || !fds[0].revents)
        return;
    if (fds[0].revents & (POLLIN | POLLERR | POLLHUP)) {
        int was = N.connecting && !N.connected;
        loop_rc(mosquitto_loop_read(N.m, 16), "read", was);
    }
    if (mosquitto_socket(N.m) >= 0 && (fds[0].revents & POLLOUT)) {
        int was = N.connecting && !N.connected;
        loop_rc(mosquitto_loop_write(N.m, 16), "write", was);
    }
}

/* the records awaiting a solution that are due: sent again (the solver
 * takes a repeat as a duplicate), or, older than the limit, no longer */
static void
resend_awaiting(void)
{
    char err[SCD_CONF_PATH_MAX + 200];
    double now = mono_s(), age_s;
    int i;
    for (i = 0; i < N.n_wait; i++) {
        net_wait *w = &N.wait[i];
        size_t len;
        char *text;
        if (now < w->next_s)
            continue;
        age_s = (double)time(NULL) - w->since_unix;
        if (age_s > N.max_age_s) {
            scd_log(LOG_WARNING, "net: %s: no solution has listed it in %.1f days: no longer "
                    "sent (the points file keeps it)", w->name, age_s / 86400.0);
            N.st.given_up++;
            wait_drop(i--);
            continue;
        }
        w->interval_s *= 2.0;
        w->next_s = now + w->interval_s;
        if (!(text = netq_read(N.awaiting, w->name, &len, err, sizeof(err)))) {
            set_error("%s", err);
            continue;
        }
        if (publish(w->name, text, len, 1) == 0) {
            N.st.resent++;
            scd_log(LOG_INFO, "net: %s: no solution has listed it yet: sent again (next in "
                    "%.0f s)", w->name, w->interval_s);
        }
        free(text);
    }
}

void
scd_net_tick(void)
{
    double now;
    int rc;
    if (!N.m)
        return;
    if (mosquitto_socket(N.m) >= 0) {
        mosquitto_loop_misc(N.m);
        if (N.connected)
            resend_awaiting();
        return;
    }
    now = mono_s();
    if (now < N.next_try)
        return;
    N.connecting = 1;
    N.connack_refused = 0;
    rc = mosquitto_reconnect_async(N.m);
    if (rc != MOSQ_ERR_SUCCESS) {
        connect_error(rc, errno);
        N.connecting = 0;
    }
    N.retry_s = N.retry_s * 2 > NET_RETRY_MAX_S ? NET_RETRY_MAX_S : N.retry_s * 2;
    N.next_try = now + N.retry_s;
}

int
scd_net_timeout_ms(void)
{
    double d;
    if (!N.m)
        return -1;
    if (mosquitto_socket(N.m) >= 0)
        return 1000;                  /* the keep-alive's clock */
    d = N.next_try - mono_s();
    return d <= 0 ? 0 : d > 1.0 ? 1000 : (int)(d * 1000.0) + 1;
}

void
scd_net_pass(const scd_points_pass *pp, const scd_pass_rec *r)
{
    netmsg_pass p;
    char *text, why[NETMSG_WHY_MAX], name[NETQ_NAME_MAX], err[SCD_CONF_PATH_MAX + 200];
    size_t len;
    int i;
    if (!N.m)
        return;
    memset(&p, 0, sizeof(p));
    snprintf(p.radar, sizeof(p.radar), "%s", N.radar);
    snprintf(p.pass_id, sizeof(p.pass_id), "%06ld", pp->id);
    snprintf(p.target, sizeof(p.target), "%d", pp->target);
    snprintf(p.source, sizeof(p.source), "selfcald " SELFCAL_VERSION_STRING);
    p.t_start = pp->t_start;
    p.t_end = pp->t_end;
    p.max_el_rad = pp->max_el_rad;
    p.link_only = pp->link_only;
    for (i = 0; i < SC_WB_N; i++)
        p.c[i] = pp->c[i];
    for (i = 0; i < SCD_PM_N; i++)
        p.pm[SC_CT_CA + i] = pp->c[SC_WB_N + i];
    p.e0_prep_rad = pp->e0_rad;
    if (r->met_source != SCD_MET_OFF) {
        p.have_met = 1;
        memcpy(p.met, r->met, sizeof(p.met));
    }
    if (r->eop_quality >= EOP_OBSERVED && r->eop_quality <= EOP_PAST_FILE) {
        p.have_eop = 1;
        p.eop_t = sc_time_add(r->t_start, 0.5 * sc_time_diff(r->t_end, r->t_start));
        p.dut1_s = r->eop[0];
        p.xp_rad = r->eop[1];
        p.yp_rad = r->eop[2];
    }
    p.n = pp->n;
    p.obs = pp->obs;
    p.sigma = pp->sigma;
    p.refr_de = pp->refr_de;
    if (netmsg_encode_pass(&p, &text, &len, why, sizeof(why)) < 0) {
        set_error("pass %ld: not published: %s", pp->id, why);
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
        return;
    }
    if (netq_name(NETMSG_KIND_PASS, N.radar, p.pass_id, name, sizeof(name)) < 0 ||
        netq_put(N.queue, name, text, len, err, sizeof(err)) < 0) {
        set_error("pass %ld: not queued: %s", pp->id, err);
        scd_log(LOG_WARNING, "net: %s", N.st.last_error);
    } else if (N.connected) {
        publish(name, text, len, 0);
    }
    scd_log(LOG_INFO, "net: pass %ld: %d points, %zu bytes %s", pp->id, p.n, len,
            N.connected ? "published" : "queued (no broker)");
    free(text);
}

void
scd_net_status_get(scd_net_status *s)
{
    *s = N.st;
    s->connected = N.connected;
    s->queued = N.m ? queue_count() : 0;
}

#else /* no network mode in this build: [net] enable = yes is refused */

int
scd_net_init(const scd_config *c)
{
    (void)c;
    return 0;
}

void scd_net_fini(void) {}
void scd_net_conf(const scd_config *c) { (void)c; }
int scd_net_pollfds(struct pollfd *fds, int max) { (void)fds, (void)max; return 0; }
void scd_net_handle(const struct pollfd *fds, int n) { (void)fds, (void)n; }
void scd_net_tick(void) {}
int scd_net_timeout_ms(void) { return -1; }
void scd_net_pass(const scd_points_pass *p, const scd_pass_rec *r) { (void)p, (void)r; }

void
scd_net_status_get(scd_net_status *s)
{
    memset(s, 0, sizeof(*s));
}

#endif
