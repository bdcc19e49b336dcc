/*
 * scd_ctl.c - the control socket and its commands (scd_ctl.h).
 */
#define _GNU_SOURCE /* accept4 */
#include "scd_ctl.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <erfa.h>

#include "jsonw.h"
#ifdef SELFCAL_HAVE_NET
#include "netmsg.h"
#endif
#include "report.h"
#include "scd_camp.h"
#include "scd_eop.h"
#include "scd_met.h"
#include "scd_net.h"
#include "scd_capture.h"
#include "scd_fuse.h"
#include "scd_log.h"
#include "scd_pass.h"
#include "scd_points.h"
#include "scd_state.h"
#include "scd_units.h"
#include "scd_worker.h"
#include "scd_writeback.h"
#include "selfcal/campaign.h"
#include "selfcal/constants.h"
#include "selfcal/status.h"

/* the unit's pointing terms (scd_conf.h order), for the text outputs */
static const char *const pm_names[SCD_PM_N] = {"CA", "NPAE", "TN", "TE", "TF", "RS", "ACEC",
                                               "ACES"};
static double pm_scale(int k) { return k == SCD_PM_RS ? 1e6 : 1e3; }
static const char *pm_unit(int k) { return k == SCD_PM_RS ? "ppm" : "mrad"; }

#define SC_ARCSEC_RAD_LOCAL (SC_PI / (180.0 * 3600.0))
#include "selfcal/passdet.h"

typedef struct {
    int fd;
    char buf[128];
    size_t n;
    double t_open;
} client;

static struct {
    int lfd;
    char path[SCD_CONF_SOCK_MAX];
    client cl[SCD_CTL_MAX_CLIENTS];
    char reports[SCD_CONF_PATH_MAX + 32];  /* where the latest report is */
    char archive[SCD_CONF_PATH_MAX + 32];  /* reports/archive */
    long camp_seq_archived;                /* the last update archived */
    int reports_keep;
} C = {-1, "", {{0}}, "", "", 0, 0};

static int campaign_entry(const struct dirent *d);
static void reply_campaign(FILE *f, int json);

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int
set_group(const char *path, const char *group)
{
    struct group *g;
    if (!group[0])
        return 0;
    if (!(g = getgrnam(group)) || chown(path, (uid_t)-1, g->gr_gid) < 0) {
        scd_log(LOG_ERR, "control socket %s: group %s: %s", path, group,
               g ? strerror(errno) : "no such group");
        return -1;
    }
    return 0;
}

/* someone answers on path: a live daemon (perhaps on another state
 * directory) whose socket must not be taken away.  Non-blocking: a full
 * backlog (EAGAIN) is a live listener too */
static int
socket_live(const struct sockaddr_un *a)
{
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0), live;
    if (fd < 0)
        return 0;
    live = connect(fd, (const struct sockaddr *)a, sizeof(*a)) == 0 || errno == EAGAIN ||
           errno == EINPROGRESS;
    close(fd);
    return live;
}

int
scd_ctl_init(const scd_config *c)
{
    struct sockaddr_un a;
    int i;
    for (i = 0; i < SCD_CTL_MAX_CLIENTS; i++)
        C.cl[i].fd = -1;
    memset(&a, 0, sizeof(a));
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof(a.sun_path), "%s", c->control_socket);
    snprintf(C.path, sizeof(C.path), "%s", c->control_socket);
    snprintf(C.reports, sizeof(C.reports), "%s/reports/latest", c->state_dir);
    snprintf(C.archive, sizeof(C.archive), "%s/reports/archive", c->state_dir);
    C.reports_keep = c->reports_keep;
    C.lfd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (C.lfd < 0)
        return scd_log(LOG_ERR, "control socket: %s", strerror(errno)), -1;
    if (socket_live(&a)) {
        scd_log(LOG_ERR, "control socket %s: another process is listening on it (another "
               "selfcald?): not replaced, not started", a.sun_path);
        close(C.lfd);
        C.lfd = -1;
        return -2;
    }
    unlink(a.sun_path); /* stale: nobody listens */
    if (bind(C.lfd, (struct sockaddr *)&a, sizeof(a)) < 0 || listen(C.lfd, 32) < 0 ||
        chmod(a.sun_path, 0660) < 0) {
        scd_log(LOG_ERR, "control socket %s: %s", a.sun_path, strerror(errno));
        close(C.lfd);
        C.lfd = -1;
        return -1;
    }
    return set_group(a.sun_path, c->control_group);
}

void
scd_ctl_fini(void)
{
    int i;
    for (i = 0; i < SCD_CTL_MAX_CLIENTS; i++)
        if (C.cl[i].fd >= 0) {
            close(C.cl[i].fd);
            C.cl[i].fd = -1;
        }
    if (C.lfd >= 0) {
        close(C.lfd);
        unlink(C.path);
    }
    C.lfd = -1;
}

int
scd_ctl_pollfds(struct pollfd *fds, int max)
{
    int i, n = 0;
    if (C.lfd < 0 || max < 1)
        return 0;
    fds[n].fd = C.lfd;
    fds[n++].events = POLLIN;
    for (i = 0; i < SCD_CTL_MAX_CLIENTS && n < max; i++) {
        fds[n].fd = C.cl[i].fd;   /* -1 entries are ignored by poll */
        fds[n++].events = POLLIN;
    }
    return n;
}

/* ---- replies ----------------------------------------------------------- */

static const char *const corr_result[] = {"pending", "verified", "failed", "unknown"};

/* an epoch as UTC ISO-8601 (ms) */
static void
json_utc(jsonw *w, const char *key, sc_epoch t)
{
    char buf[48];
    if (sc_time_to_iso(NULL, t, 3, buf, sizeof(buf)) < 0)
        snprintf(buf, sizeof(buf), "invalid");
    jsonw_str(w, key, buf);
}

static const char *
utc_text(sc_epoch t, char *buf, size_t n)
{
    if (sc_time_to_iso(NULL, t, 0, buf, n) < 0)
        snprintf(buf, n, "invalid");
    return buf;
}

static void
json_pass(jsonw *w, const scd_pass_rec *r)
{
    jsonw_object(w, NULL);
    jsonw_int(w, "id", r->id);
    json_utc(w, "start_utc", r->t_start);
    json_utc(w, "end_utc", r->t_end);
    jsonw_int(w, "target", r->target);
    jsonw_bool(w, "campaign_points", r->points);
    jsonw_bool(w, "link_only", r->link_only);
    jsonw_object(w, "eop_used");
    jsonw_num(w, "ut1_utc_s", r->eop[0]);
    jsonw_num(w, "xp_arcsec", r->eop[1] / SC_ARCSEC_RAD_LOCAL);
    jsonw_num(w, "yp_arcsec", r->eop[2] / SC_ARCSEC_RAD_LOCAL);
    jsonw_str(w, "data", scd_eop_quality_text(r->eop_quality));
    jsonw_end(w);
    jsonw_object(w, "met_used");
    jsonw_str(w, "source", scd_met_source_text(r->met_source));
    jsonw_bool(w, "stale", scd_met_is_stale(r->met_source));
    if (r->met_source) {
        jsonw_num(w, "pressure_hpa", r->met[0]);
        jsonw_num(w, "temperature_c", r->met[1]);
        jsonw_num(w, "rh_percent", r->met[2]);
    } else {
        jsonw_num(w, "pressure_hpa", NAN);
        jsonw_num(w, "temperature_c", NAN);
        jsonw_num(w, "rh_percent", NAN);
    }
    if (r->met_age_s >= 0 && r->met_source)
        jsonw_num(w, "reading_age_s", r->met_age_s);
    else
        jsonw_num(w, "reading_age_s", NAN);
    jsonw_int(w, "readings", r->met_n);
    jsonw_end(w);
    jsonw_num(w, "t_start_tai_s", (double)r->t_start.s + r->t_start.f);
    jsonw_num(w, "duration_s", sc_time_diff(r->t_end, r->t_start));
    jsonw_int(w, "samples", r->n);
    jsonw_num(w, "max_elevation_deg", r->max_el_rad / SC_DEG_RAD);
    jsonw_str(w, "quality", sc_pass_quality_text(r->quality));
    jsonw_str(w, "ended_by", sc_pass_end_text(r->end_reason));
    jsonw_bool(w, "estimated", r->status != SCD_PASS_NOT_ESTIMATED && r->status >= 0);
    if (r->status != SCD_PASS_NOT_ESTIMATED && r->status >= 0) {
        /* the shared blocks (docs/report-schema.md); the arrays after
         * them are schema 1's, kept for the daemon's tests */
        report_json_rae(w, "bias", r->b, r->np > 3);
        report_json_rae(w, "sigma", r->sigma, r->np > 3);
        report_json_rae(w, "rms", r->rms, 0);
        report_json_rae(w, "correction_in_force", r->c, 1);
        jsonw_nums(w, "bias_m_rad_rad", r->b, 3);
        jsonw_nums(w, "sigma_m_rad_rad", r->sigma, 3);
        jsonw_nums(w, "corrections_in_force", r->c, 4);
        jsonw_nums(w, "pointing_in_force", r->c + SC_WB_N, SCD_PM_N);
        jsonw_num(w, "variance_factor", r->sigma0_sq);
        jsonw_int(w, "agrees", r->agree);
    }
    /* kept out of the fusion, and why */
    jsonw_bool(w, "fused_excluded", r->taint != 0);
    if (r->taint & SCD_TAINT_CLOCK)
        jsonw_str(w, "excluded_because", "host clock stepped during the pass");
    else if (r->taint & SCD_TAINT_CORR)
        jsonw_str(w, "excluded_because", "the unit's corrections in force were not known");
    else if (r->taint & SCD_TAINT_MET)
        jsonw_str(w, "excluded_because", "stale meteorology ([met] fallback refuse)");
    jsonw_end(w);
}

static void
text_pass(FILE *f, const scd_pass_rec *r)
{
    char t0[48];
    fprintf(f, "pass %ld: %s, satellite %d, %4.0f s, %ld samples, max el %5.1f deg, %s%s, "
            "ended by %s", r->id, utc_text(r->t_start, t0, sizeof(t0)), r->target,
            sc_time_diff(r->t_end, r->t_start), r->n, r->max_el_rad / SC_DEG_RAD,
            sc_pass_quality_text(r->quality), r->link_only ? " (kept for linking)" : "",
            sc_pass_end_text(r->end_reason));
    if (r->status != SCD_PASS_NOT_ESTIMATED && r->status >= 0)
        fprintf(f, "\n    bias range %+.3f m  az %+.5f mrad  el %+.5f mrad  (+- %.3f, %.5f, "
                "%.5f)%s", r->b[0], r->b[1] * 1e3, r->b[2] * 1e3, r->sigma[0],
                r->sigma[1] * 1e3, r->sigma[2] * 1e3,
                r->taint & SCD_TAINT_CLOCK ? "  NOT FUSED: host clock stepped"
                : r->taint & SCD_TAINT_MET ? "  NOT FUSED: stale meteorology"
                : r->agree == 0 ? "  DISAGREES" : "");
    else if (r->status < 0)
        fprintf(f, "\n    estimation failed (status %d)", r->status);
    fputc('\n', f);
}

static void
reply_passes(FILE *f, int json)
{
    int i, n = scd_state_n_passes();
    jsonw w;
    if (json) {
        jsonw_init(&w, f);
        jsonw_object(&w, NULL);
        report_json_head(&w, "daemon-passes");
        jsonw_array(&w, "passes");
        for (i = 0; i < n; i++)
            json_pass(&w, scd_state_pass(i));
        jsonw_end(&w);
        jsonw_end(&w);
        fputc('\n', f);
        return;
    }
    for (i = 0; i < n; i++)
        text_pass(f, scd_state_pass(i));
    if (!n)
        fprintf(f, "no passes recorded\n");
}

/* the directory of pass r's archived report, 0 when it exists */
static int
archive_dir(const scd_pass_rec *r, char *dir, size_t n)
{
    char name[32];
    struct stat sb;
    size_t len = strlen(C.reports);
    if (r->status < 0 || r->status == SCD_PASS_NOT_ESTIMATED ||
        scd_worker_archive_name(r->t_start, name, sizeof(name)) < 0 || len < 7)
        return -1;
    /* C.reports is ".../reports/latest" */
    if (snprintf(dir, n, "%.*sarchive/%s", (int)(len - 6), C.reports, name) >= (int)n)
        return -1;
    return stat(dir, &sb) == 0 && S_ISDIR(sb.st_mode) ? 0 : -1;
}

static void
json_report_entry(jsonw *w, const scd_pass_rec *r, const char *dir)
{
    char path[SCD_CONF_PATH_MAX + 96];
    jsonw_object(w, NULL);
    jsonw_int(w, "id", r->id);
    json_utc(w, "start_utc", r->t_start);
    jsonw_int(w, "target", r->target);
    jsonw_num(w, "max_elevation_deg", r->max_el_rad / SC_DEG_RAD);
    jsonw_str(w, "directory", dir);
    snprintf(path, sizeof(path), "%s/report.html", dir);
    jsonw_str(w, "html", path);
    snprintf(path, sizeof(path), "%s/report.json", dir);
    jsonw_str(w, "json", path);
    jsonw_end(w);
}

/* reports: the passes whose report is archived (state_dir/reports/archive) */
static void
reply_reports(FILE *f, int json)
{
    char dir[SCD_CONF_PATH_MAX + 64], t0[48];
    int i, n = scd_state_n_passes(), k = 0;
    jsonw w;
    if (json) {
        jsonw_init(&w, f);
        jsonw_object(&w, NULL);
        report_json_head(&w, "daemon-reports");
        jsonw_array(&w, "reports");
    }
    for (i = 0; i < n; i++) {
        const scd_pass_rec *r = scd_state_pass(i);
        if (archive_dir(r, dir, sizeof(dir)) < 0)
            continue;
        k++;
        if (json)
            json_report_entry(&w, r, dir);
        else
            fprintf(f, "pass %ld: %s, satellite %d, max el %5.1f deg: %s/report.html\n", r->id,
                    utc_text(r->t_start, t0, sizeof(t0)), r->target, r->max_el_rad / SC_DEG_RAD,
                    dir);
    }
    {
        struct dirent **names = NULL;
        int m = scandir(C.archive, &names, campaign_entry, alphasort), j;
        if (json) {
            jsonw_end(&w);
            jsonw_array(&w, "campaigns");
        }
        for (j = 0; j < m; j++) {
            if (snprintf(dir, sizeof(dir), "%s/%s", C.archive, names[j]->d_name) < (int)sizeof(dir)) {
                if (json)
                    jsonw_str(&w, NULL, dir);
                else
                    fprintf(f, "campaign update %.16s: %s\n", names[j]->d_name + 9, dir);
                k++;
            }
            free(names[j]);
        }
        free(names);
    }
    if (json) {
        jsonw_end(&w);
        jsonw_end(&w);
        fputc('\n', f);
    } else if (!k) {
        fprintf(f, "no archived reports\n");
    }
}

/* "campaign-YYYYmmddTHHMMSSZ-SEQ.json" */
static int
campaign_entry(const struct dirent *d)
{
    size_t n = strlen(d->d_name);
    return !strncmp(d->d_name, "campaign-", 9) && n > 30 && !strcmp(d->d_name + n - 5, ".json");
}

void
scd_ctl_archive_campaign(void)
{
    const scd_camp_summary *cs = scd_camp_latest();
    char path[SCD_CONF_PATH_MAX + 96], tmp[SCD_CONF_PATH_MAX + 128], stamp[32];
    struct dirent **names = NULL;
    struct tm tm;
    time_t tt;
    FILE *f;
    int n, i, bad;
    if (!cs || cs->seq == C.camp_seq_archived || C.reports_keep <= 0)
        return;
    C.camp_seq_archived = cs->seq;
    tt = (time_t)cs->t_unix;
    gmtime_r(&tt, &tm);
    strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", &tm);
    snprintf(path, sizeof(path), "%s/campaign-%s-%06ld.json", C.archive, stamp, cs->seq % 1000000);
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    if (mkdir(C.archive, 0750) < 0 && errno != EEXIST) {
        scd_log_fault(SCD_F_STATE, "reports: cannot create %s: %s", C.archive, strerror(errno));
        return;
    }
    if (!(f = fopen(tmp, "w"))) {
        scd_log_fault(SCD_F_STATE, "reports: %s: %s", tmp, strerror(errno));
        return;
    }
    reply_campaign(f, 1);
    bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) < 0) {
        scd_log_fault(SCD_F_STATE, "reports: %s not written: %s", path, strerror(errno));
        unlink(tmp);
        return;
    }
    if ((n = scandir(C.archive, &names, campaign_entry, alphasort)) < 0)
        return;
    for (i = 0; i < n; i++) {
        if (i < n - C.reports_keep &&
            snprintf(path, sizeof(path), "%s/%s", C.archive, names[i]->d_name) < (int)sizeof(path))
            unlink(path);
        free(names[i]);
    }
    free(names);
}

/* report ID: one pass's record and where its archived report is */
static void
reply_report(FILE *f, int json, const char *id_text)
{
    char dir[SCD_CONF_PATH_MAX + 64], *end;
    long id = strtol(id_text, &end, 10);
    int i, n = scd_state_n_passes();
    jsonw w;
    for (i = 0; *end == '\0' && end != id_text && i < n; i++) {
        const scd_pass_rec *r = scd_state_pass(i);
        if (r->id != id)
            continue;
        if (archive_dir(r, dir, sizeof(dir)) < 0) {
            fprintf(f, json ? "{\"ok\": false, \"message\": \"pass %ld has no archived report\"}\n"
                            : "refused: pass %ld has no archived report\n", id);
            return;
        }
        if (json) {
            jsonw_init(&w, f);
            jsonw_object(&w, NULL);
            report_json_head(&w, "daemon-report");
            jsonw_object(&w, "report");
            jsonw_str(&w, "directory", dir);
            jsonw_end(&w);
            jsonw_array(&w, "pass");
            json_pass(&w, r);
            jsonw_end(&w);
            jsonw_end(&w);
            fputc('\n', f);
        } else {
            text_pass(f, r);
            fprintf(f, "report: %s/report.html (and report.json, preprocessing.json, pass.tdm)\n", dir);
        }
        return;
    }
    scd_log_fault(SCD_F_CONTROL, "control: report of an unknown pass");
    fprintf(f, json ? "{\"ok\": false, \"message\": \"no pass %s\"}\n" : "refused: no pass %s\n",
            id_text);
}

static void
reply_corrections(FILE *f, int json)
{
    int i, k, n = scd_state_n_corr();
    jsonw w;
    if (json) {
        jsonw_init(&w, f);
        jsonw_object(&w, NULL);
        report_json_head(&w, "daemon-corrections");
        jsonw_array(&w, "corrections");
    }
    for (i = 0; i < n; i++) {
        const scd_corr_rec *r = scd_state_corr(i);
        char tu[32];
        {
            time_t tt = (time_t)r->t_unix;
            struct tm tm;
            gmtime_r(&tt, &tm);
            strftime(tu, sizeof(tu), "%Y-%m-%dT%H:%M:%SZ", &tm);
        }
        if (!json) {
            fprintf(f, "correction %ld at %s: %s%s; range %+.4f -> %+.4f m, az %+.6f -> "
                    "%+.6f mrad, el %+.6f -> %+.6f mrad; passes %ld..%ld (%d fused)\n",
                    r->id, tu, corr_result[r->result & 3],
                    r->approved ? " (approved)" : "", r->c_old[0], r->c_new[0],
                    r->c_old[1] * 1e3, r->c_new[1] * 1e3, r->c_old[2] * 1e3,
                    r->c_new[2] * 1e3, r->pass_first, r->pass_last, r->n_passes);
            for (k = 0; k < SCD_PM_N; k++)
                if (r->c_old[SC_WB_N + k] != r->c_new[SC_WB_N + k])
                    fprintf(f, "  pointing %s %+.6f -> %+.6f %s\n", pm_names[k],
                            r->c_old[SC_WB_N + k] * pm_scale(k), r->c_new[SC_WB_N + k] * pm_scale(k),
                            pm_unit(k));
            continue;
        }
        jsonw_object(&w, NULL);
        jsonw_int(&w, "id", r->id);
        jsonw_num(&w, "time_unix_s", r->t_unix);
        jsonw_str(&w, "time_utc", tu);
        jsonw_str(&w, "result", corr_result[r->result & 3]);
        jsonw_bool(&w, "approved", r->approved);
        jsonw_nums(&w, "old", r->c_old, 4);
        jsonw_nums(&w, "new", r->c_new, 4);
        jsonw_nums(&w, "fused_bias", r->b, 4);
        jsonw_nums(&w, "fused_sigma", r->sigma, 4);
        jsonw_nums(&w, "pointing_old", r->c_old + SC_WB_N, SCD_PM_N);
        jsonw_nums(&w, "pointing_new", r->c_new + SC_WB_N, SCD_PM_N);
        jsonw_nums(&w, "pointing_estimate", r->b + SC_WB_N, SCD_PM_N);
        jsonw_nums(&w, "pointing_sigma", r->sigma + SC_WB_N, SCD_PM_N);
        jsonw_int(&w, "pass_first", r->pass_first);
        jsonw_int(&w, "pass_last", r->pass_last);
        jsonw_int(&w, "n_passes", r->n_passes);
        jsonw_end(&w);
    }
    if (json) {
        jsonw_end(&w);
        jsonw_end(&w);
        fputc('\n', f);
    } else if (!n) {
        fprintf(f, "no corrections written\n");
    }
}

static void
json_mjd_utc(jsonw *w, const char *key, double mjd)
{
    char buf[32];
    int y, m, d;
    double fd;
    if (mjd <= 0 || eraJd2cal(2400000.5, mjd, &y, &m, &d, &fd) != 0) {
        jsonw_str(w, key, "");
        return;
    }
    snprintf(buf, sizeof(buf), "%04d-%02d-%02d", y, m, d);
    jsonw_str(w, key, buf);
}

static void
json_met(jsonw *w)
{
    scd_met_status ms;
    scd_met_status_get(&ms);
    jsonw_object(w, "met");
    jsonw_str(w, "source", ms.source);
    jsonw_str(w, "port", ms.port);
    jsonw_str(w, "state", ms.state);
    jsonw_bool(w, "stale", !strcmp(ms.state, "stale") || !strcmp(ms.state, "no reading yet"));
    jsonw_str(w, "fallback", ms.fallback);
    jsonw_bool(w, "port_up", ms.port_up);
    if (ms.have) {
        jsonw_num(w, "pressure_hpa", ms.p_hpa);
        jsonw_num(w, "temperature_c", ms.t_c);
        jsonw_num(w, "rh_percent", ms.rh_percent);
        jsonw_num(w, "age_s", ms.age_s);
    } else {
        jsonw_num(w, "pressure_hpa", NAN);
        jsonw_num(w, "temperature_c", NAN);
        jsonw_num(w, "rh_percent", NAN);
        jsonw_num(w, "age_s", NAN);
    }
    jsonw_num(w, "max_age_s", ms.max_age_s);
    jsonw_int(w, "readings", (long)ms.readings);
    jsonw_int(w, "bad", (long)ms.bad);
    jsonw_int(w, "port_failures", (long)ms.port_failures);
    jsonw_int(w, "stale_passes", (long)ms.stale_passes);
    jsonw_str(w, "last_pass", ms.last_pass_source < 0 ? "" : scd_met_source_text(ms.last_pass_source));
    jsonw_str(w, "last_error", ms.last_error);
    jsonw_end(w);
}

static void
json_eop(jsonw *w)
{
    scd_eop_status es;
    scd_eop_status_get(&es);
    jsonw_object(w, "eop");
    jsonw_str(w, "file", es.path);
    jsonw_str(w, "state", es.state);
    jsonw_str(w, "format", es.format == EOP_FINALS2000A ? "finals2000A"
              : es.format == EOP_C04 ? "EOP 20 C04" : "");
    json_mjd_utc(w, "first_day_utc", es.first_mjd);
    json_mjd_utc(w, "last_observed_day_utc", es.last_observed_mjd);
    json_mjd_utc(w, "last_day_utc", es.last_mjd);
    jsonw_int(w, "reloads", (long)es.reloads);
    jsonw_str(w, "last_pass_data", scd_eop_quality_text(es.last_quality));
    jsonw_bool(w, "stale", es.last_quality == EOP_PAST_FILE || es.last_quality == EOP_BEFORE_FILE);
    jsonw_bool(w, "predicted", es.last_quality == EOP_PREDICTED);
    jsonw_end(w);
}

/* the network mode (scd_net.h): the link, the queue, the corrections */
static void
json_net(jsonw *w)
{
    scd_net_status ns;
    scd_net_status_get(&ns);
    jsonw_object(w, "net");
    jsonw_bool(w, "enabled", ns.enabled);
    jsonw_bool(w, "connected", ns.connected);
    jsonw_str(w, "broker", ns.broker);
    jsonw_str(w, "radar", ns.radar);
    jsonw_int(w, "queued", ns.queued);
    jsonw_int(w, "published", (long)ns.published);
    jsonw_int(w, "acked", (long)ns.acked);
    jsonw_int(w, "refused", (long)ns.refused);
    jsonw_int(w, "connects", (long)ns.connects);
    jsonw_str(w, "last_error", ns.last_error);
    jsonw_int(w, "corrections_received", (long)ns.corr_received);
    jsonw_int(w, "corrections_refused", (long)ns.corr_refused);
    jsonw_int(w, "awaiting_solution", ns.awaiting);
    jsonw_int(w, "used_by_solution", (long)ns.used);
    jsonw_int(w, "resent", (long)ns.resent);
    jsonw_int(w, "given_up", (long)ns.given_up);
    jsonw_object(w, "corrections");
    jsonw_str(w, "solution", ns.solution);
    if (ns.solution[0]) {
        jsonw_str(w, "reference", ns.reference);
        jsonw_num(w, "received_unix_s", ns.received_unix);
        jsonw_int(w, "radars", ns.n_radars);
        jsonw_int(w, "passes", ns.n_passes);
        jsonw_int(w, "iterations", ns.iterations);
        jsonw_int(w, "agreeing", ns.agree);
        jsonw_num(w, "variance_factor", ns.sigma0_sq);
        jsonw_nums(w, "zero_values_m_rad_rad", ns.value, 3);
        jsonw_nums(w, "sigma_m_rad_rad", ns.sigma, 3);
#ifdef SELFCAL_HAVE_NET
        /* a solution is only ever received by the network mode */
        jsonw_str(w, "time_tag_bias_status", netmsg_status_name(ns.dt_status));
        if (ns.dt_status == SC_CAMP_ESTIMATED) {
            jsonw_num(w, "time_tag_bias_s", ns.dt_s);
            jsonw_num(w, "time_tag_bias_sigma_s", ns.dt_sigma_s);
        }
#endif
    }
    jsonw_end(w);
    jsonw_end(w);
}

static void
json_camp_brief(jsonw *w)
{
    const scd_camp_summary *s = scd_camp_latest();
    const scd_config *c = scd_conf_get();
    jsonw_object(w, "campaign");
    /* no configuration (the control fuzzer runs the socket alone) reads as
     * the campaign off */
    jsonw_bool(w, "enabled", c && c->camp_enable);
    jsonw_bool(w, "busy", scd_camp_busy());
    jsonw_str(w, "restart_check", scd_camp_restart_check());
    jsonw_int(w, "points_missing", scd_points_missing());
    jsonw_int(w, "passes_held", scd_points_n());
    jsonw_bool(w, "valid", s && s->status >= 0);
    if (s) {
        jsonw_int(w, "update", s->seq);
        jsonw_str(w, "status", sc_strerror(s->status));
        jsonw_str(w, "why", s->why);
        jsonw_num(w, "run_s", s->run_s);
        jsonw_int(w, "passes", s->n_passes);
        jsonw_int(w, "clusters", s->n_clusters);
        jsonw_int(w, "linked_passes", s->n_linked);
        jsonw_int(w, "splits", s->n_split);
        jsonw_int(w, "iterations", s->iterations);
        jsonw_int(w, "pass_first", s->id_first);
        jsonw_int(w, "pass_last", s->id_last);
        jsonw_nums(w, "zero_values_m_rad_rad", s->b, 3);
        jsonw_nums(w, "sigma_m_rad_rad", s->sigma, 3);
        jsonw_int(w, "recent_agree", s->n_recent_agree);
        if (c && s->status >= 0) {
            scd_camp_pm pm[SCD_CAMP_N_PM];
            jsonw_int(w, "pointing_changes_proposed", scd_camp_pointing(s, c, pm));
        }
    }
    jsonw_end(w);
}

/* the pointing model's proposal (scd_camp.h) */
static void
json_pointing(jsonw *w, const scd_camp_summary *s)
{
    scd_camp_pm pm[SCD_CAMP_N_PM];
    const scd_config *c = scd_conf_get();
    int i;
    if (!c)
        return;
    scd_camp_pointing(s, c, pm);
    jsonw_object(w, "pointing_proposal");
    jsonw_str(w, "written", scd_units_pm_mapped()
                                ? "by the write-back policy, for the terms the unit has "
                                  "registers for"
                                : "never: the unit has no registers for pointing terms");
    jsonw_num(w, "k_sigma", c->wb.k_sigma);
    jsonw_array(w, "terms");
    for (i = 0; i < SCD_CAMP_N_PM; i++) {
        const char *unit;
        double sc = sc_camp_term_unit_scale(pm[i].term, &unit);
        jsonw_object(w, NULL);
        jsonw_str(w, "name", sc_camp_term_name(pm[i].term));
        jsonw_str(w, "unit", unit);
        jsonw_str(w, "state", scd_camp_pm_state_text(pm[i].state));
        jsonw_num(w, "value", pm[i].value * sc);
        jsonw_num(w, "sigma", pm[i].sigma * sc);
        jsonw_num(w, "significance", pm[i].z);
        jsonw_num(w, "proposed_change", pm[i].proposed * sc);
        jsonw_bool(w, "register", (scd_units_pm_mapped() >> i) & 1u);
        jsonw_num(w, "held", pm[i].held * sc);
        jsonw_num(w, "proposed_value", pm[i].target * sc);
        jsonw_end(w);
    }
    jsonw_end(w);
    jsonw_end(w);
}

static void
text_pointing(FILE *f, const scd_camp_summary *s)
{
    scd_camp_pm pm[SCD_CAMP_N_PM];
    const scd_config *c = scd_conf_get();
    int i;
    if (!c || s->status < 0)
        return;
    scd_camp_pointing(s, c, pm);
    if (scd_units_pm_mapped())
        fprintf(f, "  pointing model (proposed changes; written by the write-back policy where "
                "the unit has registers: *):\n");
    else
        fprintf(f, "  pointing model (proposed changes; never written: the unit has no "
                "registers for them):\n");
    for (i = 0; i < SCD_CAMP_N_PM; i++) {
        const char *unit;
        double sc = sc_camp_term_unit_scale(pm[i].term, &unit);
        if (pm[i].state == SCD_PM_NOT_ESTIMATED)
            continue;
        if (pm[i].state == SCD_PM_PROPOSED)
            fprintf(f, "    %-5s%s change %+.6f %s (%.1f sigma; unit holds %+.6f)\n",
                    sc_camp_term_name(pm[i].term),
                    (scd_units_pm_mapped() >> i) & 1u ? "*" : " ", pm[i].proposed * sc, unit,
                    pm[i].z, pm[i].held * sc);
        else if (pm[i].held != 0)
            fprintf(f, "    %-5s%s %s: the unit shows %+.6f (term %+.6f +- %.6f, register "
                    "%+.6f %s)\n", sc_camp_term_name(pm[i].term),
                    (scd_units_pm_mapped() >> i) & 1u ? "*" : " ",
                    scd_camp_pm_state_text(pm[i].state), (pm[i].value + pm[i].held) * sc,
                    pm[i].value * sc, pm[i].sigma * sc, pm[i].held * sc, unit);
        else
            fprintf(f, "    %-5s%s %s (%+.6f +- %.6f %s)\n", sc_camp_term_name(pm[i].term),
                    (scd_units_pm_mapped() >> i) & 1u ? "*" : " ",
                    scd_camp_pm_state_text(pm[i].state), pm[i].value * sc, pm[i].sigma * sc,
                    unit);
    }
}

static void
reply_campaign(FILE *f, int json)
{
    const scd_camp_summary *s = scd_camp_latest();
    jsonw w;
    int k, i;
    if (json) {
        jsonw_init(&w, f);
        jsonw_object(&w, NULL);
        report_json_head(&w, "daemon-campaign");
        json_camp_brief(&w);
        if (s) {
            char t[48];
            time_t tu = (time_t)s->t_unix;
            struct tm tm;
            gmtime_r(&tu, &tm);
            strftime(t, sizeof(t), "%Y-%m-%dT%H:%M:%SZ", &tm);
            jsonw_str(&w, "computed_utc", t);
            json_utc(&w, "first_pass_utc", s->t_first);
            json_utc(&w, "last_pass_utc", s->t_last);
            jsonw_num(&w, "variance_factor", s->sigma0_sq);
            jsonw_array(&w, "terms");
            for (k = 0; k < SC_CT_N; k++) {
                const char *unit;
                double sc = sc_camp_term_unit_scale(k, &unit);
                const sc_camp_term *tm_ = &s->term[k];
                jsonw_object(&w, NULL);
                jsonw_str(&w, "name", sc_camp_term_name(k));
                jsonw_str(&w, "unit", unit);
                jsonw_num(&w, "value", tm_->value * sc);
                jsonw_num(&w, "sigma", tm_->sigma * sc);
                jsonw_num(&w, "sigma_consider", tm_->sigma_consider * sc);
                jsonw_num(&w, "sigma_alone", tm_->sigma_alone * sc);
                jsonw_num(&w, "vif", tm_->vif);
                jsonw_bool(&w, "estimated", tm_->status == SC_CAMP_ESTIMATED);
                jsonw_str(&w, "verdict", sc_camp_status_text(tm_->status));
                jsonw_end(&w);
            }
            jsonw_end(&w);
            json_pointing(&w, s);
            jsonw_array(&w, "clusters");
            for (i = 0; i < s->n_cl; i++) {
                const scd_camp_cl *c = &s->cl[i];
                jsonw_object(&w, NULL);
                jsonw_int(&w, "target", c->target);
                jsonw_int(&w, "passes", c->n_pass);
                jsonw_int(&w, "pass_first", c->first_id);
                jsonw_int(&w, "pass_last", c->last_id);
                jsonw_num(&w, "revolutions", c->revs);
                jsonw_str(&w, "link", c->link == SC_CAMP_LINK_KEPT ? "kept"
                          : c->link == SC_CAMP_LINK_UNTESTED ? "untested" : "single");
                jsonw_num(&w, "link_chi2", c->link_chi2);
                jsonw_num(&w, "link_limit", c->link_limit);
                jsonw_bool(&w, "from_split", c->from_split);
                jsonw_end(&w);
            }
            jsonw_end(&w);
            jsonw_array(&w, "passes");
            for (i = 0; i < s->n_ps; i++) {
                const scd_camp_ps *p = &s->ps[i];
                jsonw_object(&w, NULL);
                jsonw_int(&w, "id", p->id);
                jsonw_int(&w, "cluster", p->cluster);
                jsonw_bool(&w, "link_only", p->link_only);
                jsonw_num(&w, "max_elevation_deg", p->max_el_rad / SC_DEG_RAD);
                jsonw_int(&w, "points_used", p->n_used);
                jsonw_nums(&w, "rms_m_rad_rad", p->rms, 3);
                jsonw_num(&w, "chi2", p->chi2);
                jsonw_end(&w);
            }
            jsonw_end(&w);
        }
        jsonw_end(&w);
        fputc('\n', f);
        return;
    }
    if (!s) {
        fprintf(f, "campaign: %s\n", scd_conf_get() && scd_conf_get()->camp_enable
                ? (scd_camp_busy() ? "the first update is being computed" : "no update yet")
                : "off ([campaign] enable = no: corrections from the fusion)");
        return;
    }
    {
        char t0[48], t1[48];
        fprintf(f, "campaign update %ld: %s; %d passes %s .. %s in %d clusters (%d passes "
                "linked, %d splits), %d iterations, %.2f s%s\n", s->seq, sc_strerror(s->status),
                s->n_passes, utc_text(s->t_first, t0, sizeof(t0)),
                utc_text(s->t_last, t1, sizeof(t1)), s->n_clusters, s->n_linked, s->n_split,
                s->iterations, s->run_s, scd_camp_busy() ? "; an update is running" : "");
    }
    fprintf(f, "  %-5s %14s %12s %12s  %s\n", "term", "value", "sigma", "consider", "verdict");
    for (k = 0; k < SC_CT_N; k++) {
        const char *unit;
        double sc = sc_camp_term_unit_scale(k, &unit);
        const sc_camp_term *t = &s->term[k];
        fprintf(f, "  %-5s %+14.6f %12.6f %12.6f  %s %s\n", sc_camp_term_name(k), t->value * sc,
                t->sigma * sc, t->sigma_consider * sc, unit, sc_camp_status_text(t->status));
    }
    text_pointing(f, s);
    for (i = 0; i < s->n_cl; i++) {
        const scd_camp_cl *c = &s->cl[i];
        if (c->n_pass > 1 || c->from_split)
            fprintf(f, "  cluster %d: satellite %d, passes %ld..%ld (%d), %.2f revs: link %s "
                    "(chi2 %.1f, limit %.1f)%s\n", i + 1, c->target, c->first_id, c->last_id,
                    c->n_pass, c->revs, c->link == SC_CAMP_LINK_KEPT ? "kept" : "untested",
                    c->link_chi2, c->link_limit, c->from_split ? ", made by a split" : "");
    }
    fprintf(f, "  restart check: %s\n", scd_camp_restart_check());
}

static void
json_capture(jsonw *w)
{
    scd_capture_stats cs;
    scd_capture_get_stats(&cs);
    jsonw_object(w, "capture");
    jsonw_bool(w, "on", cs.on);
    jsonw_bool(w, "writing", cs.writing);
    jsonw_str(w, "file", cs.path);
    jsonw_int(w, "files_made", (long)cs.files_made);
    jsonw_int(w, "files_removed", (long)cs.files_removed);
    jsonw_int(w, "write_faults", (long)cs.write_faults);
    jsonw_num(w, "bytes_file", (double)cs.bytes_file);
    jsonw_num(w, "bytes_total", (double)cs.bytes_total);
    jsonw_num(w, "bytes_not_captured", (double)cs.bytes_lost);
    jsonw_end(w);
}

static void
reply_status_json(FILE *f, const scd_pass_status *ps, const scd_wb_status *ws,
                  const scd_units_health *uh, const sc_wb_input *in, int have_fused)
{
    static const char *const modes[3] = {"off", "propose", "auto"};
    jsonw w;
    int k;
    jsonw_init(&w, f);
    jsonw_object(&w, NULL);
    report_json_head(&w, "daemon-status");
    jsonw_object(&w, "units");
    jsonw_bool(&w, "live", uh->live);
    jsonw_bool(&w, "link_up", uh->link_up);
    jsonw_num(&w, "down_s", uh->down_s);
    jsonw_int(&w, "time_sync", uh->time_sync);
    jsonw_int(&w, "samples", (long)uh->samples);
    jsonw_int(&w, "frames_bad", (long)uh->frames_bad);
    jsonw_int(&w, "reopened", (long)uh->reopen);
    jsonw_bool(&w, "slow", uh->slow);
    jsonw_num(&w, "last_time_jump_s", uh->last_jump_s);
    jsonw_str(&w, "text", uh->text);
    jsonw_end(&w);
    jsonw_object(&w, "pass");
    jsonw_bool(&w, "active", ps->active);
    jsonw_int(&w, "samples", ps->n);
    jsonw_int(&w, "ended", (long)ps->passes_ended);
    jsonw_int(&w, "estimated", (long)ps->passes_estimated);
    jsonw_int(&w, "unusable", (long)ps->passes_unusable);
    jsonw_num(&w, "last_estimation_s", ps->last_run_s);
    jsonw_end(&w);
    if (scd_state_n_passes() > 0) {
        jsonw_array(&w, "last_pass");
        json_pass(&w, scd_state_pass(scd_state_n_passes() - 1));
        jsonw_end(&w);
    }
    jsonw_object(&w, "fused");
    jsonw_bool(&w, "valid", have_fused);
    if (have_fused) {
        jsonw_nums(&w, "raw_bias_m_rad_rad_s", in->b, 4);
        jsonw_nums(&w, "sigma", in->sigma, 4);
        jsonw_int(&w, "passes", in->n_passes);
        jsonw_int(&w, "recent_agree", in->n_recent_agree);
    }
    jsonw_end(&w);
    jsonw_object(&w, "writeback");
    jsonw_str(&w, "mode", modes[ws->mode % 3]);
    jsonw_bool(&w, "paused", ws->paused);
    jsonw_bool(&w, "alarm", ws->alarm);
    jsonw_nums(&w, "corrections", ws->c, 4);
    jsonw_nums(&w, "pointing_corrections", ws->c + SC_WB_N, SCD_PM_N);
    jsonw_array(&w, "pointing_registers");
    for (k = 0; k < SCD_PM_N; k++)
        if (scd_units_pm_mapped() & (1u << k))
            jsonw_str(&w, NULL, pm_names[k]);
    jsonw_end(&w);
    jsonw_bool(&w, "pending", ws->have_pending);
    jsonw_bool(&w, "proposal", ws->have_proposal);
    if (ws->have_proposal)
    {
        jsonw_nums(&w, "proposed", ws->proposal, 4);
        jsonw_nums(&w, "proposed_pointing", ws->proposal + SC_WB_N, SCD_PM_N);
        jsonw_str(&w, "proposal_from", ws->proposal_from[0] ? ws->proposal_from : "daemon");
    }
    jsonw_str(&w, "policy", ws->last_why ? ws->last_why : "");
    jsonw_bool(&w, "corrections_known", ws->corr_known);
    jsonw_int(&w, "corrections_reads_tried", (long)ws->corr_tries);
    jsonw_int(&w, "writes", (long)ws->writes);
    jsonw_int(&w, "verified", (long)ws->verified);
    jsonw_int(&w, "failed", (long)ws->failed);
    jsonw_end(&w);
    json_camp_brief(&w);
    json_eop(&w);
    json_met(&w);
    json_net(&w);
    jsonw_str(&w, "latest_report", C.reports);
    json_capture(&w);
    jsonw_object(&w, "faults");
    for (k = 0; k < SCD_F_N; k++)
        jsonw_int(&w, scd_log_fault_name((scd_fault)k), (long)scd_log_count((scd_fault)k));
    /* the units' own counters (scd_units_health) */
    jsonw_int(&w, "time_tag", (long)uh->tag_refused);
    jsonw_int(&w, "time_jump", (long)uh->tag_jumps);
    jsonw_int(&w, "modbus_slow", (long)uh->mb_slow);
    jsonw_end(&w);
    jsonw_end(&w);
    fputc('\n', f);
}

static void
reply_status(FILE *f, int json)
{
    scd_pass_status ps;
    scd_wb_status ws;
    scd_units_health uh;
    sc_wb_input in;
    int k, have;
    scd_pass_get_status(&ps);
    scd_writeback_status(&ws);
    scd_units_get_health(&uh);
    have = scd_fuse_input(ws.c, &in, NULL, NULL) == 0;
    if (json) {
        reply_status_json(f, &ps, &ws, &uh, &in, have);
        return;
    }
    fprintf(f, "units: %s; link %s; time sync %s; %lu samples, %lu bad frames, %lu reopened, "
            "down %.1f s\n",
            uh.text, uh.link_up ? "up" : "DOWN",
            uh.time_sync < 0 ? "unknown" : uh.time_sync ? "ok" : "LOST", uh.samples,
            uh.frames_bad, uh.reopen, uh.down_s);
    fprintf(f, "latest report: %s/report.html (and report.json, pass.tdm)\n", C.reports);
    fprintf(f, "pass: %s", ps.active ? "in a pass" : "no pass");
    if (ps.active)
        fprintf(f, " (%ld samples, max el %.1f deg)", ps.n, ps.el_max_deg);
    fprintf(f, "; %lu ended, %lu estimated, %lu not usable\n", ps.passes_ended,
            ps.passes_estimated, ps.passes_unusable);
    if (scd_state_n_passes() > 0)
        text_pass(f, scd_state_pass(scd_state_n_passes() - 1));
    if (have)
        fprintf(f, "fused raw bias (%d passes, %d agreeing): range %+.3f +- %.3f m, az %+.5f "
                "+- %.5f mrad, el %+.5f +- %.5f mrad\n", in.n_passes, in.n_recent_agree,
                in.b[0], in.sigma[0], in.b[1] * 1e3, in.sigma[1] * 1e3, in.b[2] * 1e3,
                in.sigma[2] * 1e3);
    if (ws.have_proposal && ws.proposal_from[0])
        fprintf(f, "proposed by the network solution %s (selfcalctl approve): range %+.4f m az "
                "%+.6f mrad el %+.6f mrad\n", ws.proposal_from + 4, ws.proposal[0],
                ws.proposal[1] * 1e3, ws.proposal[2] * 1e3);
    else if (ws.have_proposal)
        fprintf(f, "proposed (selfcalctl approve): range %+.4f m az %+.6f mrad el %+.6f mrad\n",
                ws.proposal[0], ws.proposal[1] * 1e3, ws.proposal[2] * 1e3);
    {
        const scd_camp_summary *cs = scd_camp_latest();
        if (cs && cs->status >= 0)
            fprintf(f, "campaign %ld (%d passes, %d linked): R0 %+.3f +- %.3f m, A0 %+.5f +- %.5f "
                    "mrad, E0 %+.5f +- %.5f mrad%s\n", cs->seq, cs->n_passes, cs->n_linked,
                    cs->b[0], cs->sigma[0], cs->b[1] * 1e3, cs->sigma[1] * 1e3, cs->b[2] * 1e3,
                    cs->sigma[2] * 1e3, scd_camp_busy() ? "; updating" : "");
        if (cs && cs->status >= 0 && scd_conf_get()) {
            scd_camp_pm pm[SCD_CAMP_N_PM];
            int n = scd_camp_pointing(cs, scd_conf_get(), pm);
            fprintf(f, "pointing model: %d change%s proposed%s\n", n, n == 1 ? "" : "s",
                    !n ? "" : scd_units_pm_mapped() ? " (selfcalctl campaign; written where the "
                                                      "unit has registers)"
                                                    : " (selfcalctl campaign; never written)");
        }
    }
    {
        scd_eop_status es;
        scd_eop_status_get(&es);
        fprintf(f, "eop: %s%s%s; last pass: %s\n", es.state, es.path[0] ? " " : "", es.path,
                scd_eop_quality_text(es.last_quality));
    }
    {
        scd_met_status ms;
        scd_met_status_get(&ms);
        fprintf(f, "met: %s%s%s, %s", ms.source, ms.port[0] ? " " : "", ms.port, ms.state);
        if (ms.have)
            fprintf(f, " (%.1f hPa, %.1f C, %.0f %%, %.0f s old)", ms.p_hpa, ms.t_c, ms.rh_percent,
                    ms.age_s);
        fprintf(f, "; %lu readings, %lu bad, %lu stale passes; last pass: %s\n", ms.readings,
                ms.bad, ms.stale_passes,
                ms.last_pass_source < 0 ? "none yet" : scd_met_source_text(ms.last_pass_source));
    }
    {
        scd_net_status ns;
        scd_net_status_get(&ns);
        if (ns.enabled)
            fprintf(f, "net: radar %s, broker %s %s; %d queued, %lu published, %lu acknowledged; "
                    "corrections: %s%s%s%s\n", ns.radar, ns.broker,
                    ns.connected ? "connected" : "NOT CONNECTED", ns.queued, ns.published,
                    ns.acked, ns.solution[0] ? "solution " : "none yet", ns.solution,
                    ns.last_error[0] ? "; last error: " : "", ns.last_error);
    }
    fprintf(f, "write-back: %s%s%s; unit holds range %+.4f m az %+.6f mrad el %+.6f mrad; %lu "
            "writes, %lu verified, %lu failed; policy: %s\n",
            ws.mode == 2 ? "auto" : ws.mode == 1 ? "propose" : "off", ws.paused ? ", PAUSED" : "",
            ws.alarm ? ", ALARM" : "", ws.c[0], ws.c[1] * 1e3, ws.c[2] * 1e3, ws.writes,
            ws.verified, ws.failed, ws.last_why ? ws.last_why : "");
    {
        scd_capture_stats cs;
        scd_capture_get_stats(&cs);
        if (cs.on)
            fprintf(f, "capture: %s %s; %lu files made, %lu removed; %llu bytes not captured\n",
                    cs.writing ? "writing" : "SUSPENDED, last", cs.path, cs.files_made,
                    cs.files_removed, cs.bytes_lost);
    }
    fprintf(f, "faults:");
    for (k = 0; k < SCD_F_N; k++)
        fprintf(f, " %s=%lu", scd_log_fault_name((scd_fault)k), scd_log_count((scd_fault)k));
    fprintf(f, " time_tag=%lu time_jump=%lu modbus_slow=%lu\n", uh.tag_refused, uh.tag_jumps,
            uh.mb_slow);
}

/* text: the message; a failure reads "error: ..." or "refused: ..." so
 * that a client can tell it from an answer */
static void
reply_action(FILE *f, int json, int ok, const char *what)
{
    if (json)
        fprintf(f, "{\"ok\": %s, \"message\": \"%s\"}\n", ok ? "true" : "false", what);
    else
        fprintf(f, "%s%s\n", ok || !strncmp(what, "refused: ", 9) ? "" : "error: ", what);
}

static void
run_command(FILE *f, const char *line)
{
    char cmd[32] = "", opt[16] = "", opt2[16] = "";
    const char *why;
    int json, n = sscanf(line, "%31s %15s %15s", cmd, opt, opt2);
    /* a second word "json" always gets a JSON answer, even a refusal */
    if (n >= 2 && !strcmp(cmd, "report") && strcmp(opt, "json")) {   /* report ID [json] */
        json = n == 3 && !strcmp(opt2, "json");
        if (n == 3 && !json) {
            scd_log_fault(SCD_F_CONTROL, "control: malformed request");
            reply_action(f, json, 0, "malformed request");
        } else {
            reply_report(f, json, opt);
        }
        return;
    }
    json = n >= 2 && !strcmp(opt, "json");
    if (n < 1 || n > 2 || (n == 2 && !json)) {
        scd_log_fault(SCD_F_CONTROL, "control: malformed request");
        reply_action(f, json, 0, "malformed request");
    } else if (!strcmp(cmd, "status"))
        reply_status(f, json);
    else if (!strcmp(cmd, "passes"))
        reply_passes(f, json);
    else if (!strcmp(cmd, "corrections"))
        reply_corrections(f, json);
    else if (!strcmp(cmd, "campaign"))
        reply_campaign(f, json);
    else if (!strcmp(cmd, "reports"))
        reply_reports(f, json);
    else if (!strcmp(cmd, "approve")) {
        int ok = scd_writeback_approve(&why) == 0;
        reply_action(f, json, ok, why);
    } else if (!strcmp(cmd, "pause")) {
        scd_writeback_pause();
        reply_action(f, json, 1, "write-back paused");
    } else if (!strcmp(cmd, "resume")) {
        scd_writeback_resume();
        reply_action(f, json, 1, "write-back resumed (alarm cleared)");
    } else {
        scd_log_fault(SCD_F_CONTROL, "control: unknown command");
        reply_action(f, json, 0, "unknown command");
    }
}

/* the reply is small; a send timeout bounds the time a stuck reader can
 * hold the loop */
static void
answer(client *c)
{
    char *out = NULL;
    size_t len = 0, off = 0;
    FILE *f = open_memstream(&out, &len);
    struct timeval tv = {0, 200000};
    int fl;
    if (!f)
        return;
    c->buf[strcspn(c->buf, "\r\n")] = '\0';
    run_command(f, c->buf);
    fclose(f);
    fl = fcntl(c->fd, F_GETFL);
    fcntl(c->fd, F_SETFL, fl & ~O_NONBLOCK);
    setsockopt(c->fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
    while (off < len) {
        ssize_t w = send(c->fd, out + off, len - off, MSG_NOSIGNAL);
        if (w <= 0)
            break;
        off += (size_t)w;
    }
    free(out);
}

static void
drop(client *c)
{
    close(c->fd);
    c->fd = -1;
    c->n = 0;
}

/* a short line to a client, without waiting (the socket buffer is empty) */
static void
send_line(int fd, const char *line)
{
    if (send(fd, line, strlen(line), MSG_NOSIGNAL | MSG_DONTWAIT) < 0)
        return; /* the client has gone: nothing to tell */
}

static void read_client(client *c);

/* the table full: the client open longest without a whole request goes,
 * told why, so that idle connections cannot lock selfcalctl out (they
 * used to be accepted and closed in silence, newest first) */
static client *
evict_oldest(void)
{
    client *o = &C.cl[0];
    int i;
    for (i = 1; i < SCD_CTL_MAX_CLIENTS; i++)
        if (C.cl[i].t_open < o->t_open)
            o = &C.cl[i];
    scd_log_fault(SCD_F_CONTROL, "control: %d clients open: the oldest (%.1f s without a "
                 "request) dropped", SCD_CTL_MAX_CLIENTS, mono_s() - o->t_open);
    send_line(o->fd, "error: busy: dropped, no request sent while other clients waited\n");
    drop(o);
    return o;
}

/* every connection waiting, so that none is left in the backlog to be
 * refused; a request already there is answered at once */
static void
accept_all(void)
{
    int fd, i, k;
    for (k = 0; k < 4 * SCD_CTL_MAX_CLIENTS; k++) {
        client *c = NULL;
        if ((fd = accept4(C.lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC)) < 0)
            return;
        for (i = 0; i < SCD_CTL_MAX_CLIENTS && !c; i++)
            if (C.cl[i].fd < 0)
                c = &C.cl[i];
        if (!c)
            c = evict_oldest();
        c->fd = fd;
        c->n = 0;
        c->t_open = mono_s();
        read_client(c);
    }
}

static void
read_client(client *c)
{
    ssize_t r = recv(c->fd, c->buf + c->n, sizeof(c->buf) - 1 - c->n, 0);
    if (r <= 0) {
        if (r == 0 || (errno != EAGAIN && errno != EINTR))
            drop(c);
        return;
    }
    c->n += (size_t)r;
    c->buf[c->n] = '\0';
    if (memchr(c->buf, '\0', c->n)) {
        /* a request is one text line: a NUL in it hid the newline from
         * the line search, and the client got no reply, only a drop 2 s
         * later */
        scd_log_fault(SCD_F_CONTROL, "control: request with a NUL byte refused");
        send_line(c->fd, "error: malformed request: NUL byte\n");
        drop(c);
    } else if (memchr(c->buf, '\n', c->n) || c->n == sizeof(c->buf) - 1) {
        answer(c);
        drop(c);
    }
}

void
scd_ctl_handle(const struct pollfd *fds, int n)
{
    int i;
    double t = mono_s();
    if (n > 0 && (fds[0].revents & POLLIN))
        accept_all();
    for (i = 0; i < SCD_CTL_MAX_CLIENTS; i++) {
        client *c = &C.cl[i];
        if (c->fd < 0)
            continue;
        if (1 + i < n && fds[1 + i].fd == c->fd && fds[1 + i].revents)
            read_client(c);
        else if (t - c->t_open > 2.0) {
            scd_log_fault(SCD_F_CONTROL, "control: client sent no request within 2 s");
            send_line(c->fd, "error: no request within 2 s\n");
            drop(c);
        }
    }
}
