/*
 * scd_eop.c - the daemon's Earth orientation table (scd_eop.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_eop.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "scd_log.h"

static struct {
    const scd_config *conf;
    eop_table t;
    int have;
    const char *state;
    struct timespec mtime;
    off_t size;
    int stat_ok;
    unsigned long reloads;
    int warned_past, warned_pred, warned_none;
    int last_quality;
    char path[SCD_CONF_PATH_MAX];   /* the file loaded from (a reload
                                       frees the configuration it came
                                       from) */
} E;

static int
changed(const struct stat *st)
{
    return !E.stat_ok || st->st_mtim.tv_sec != E.mtime.tv_sec ||
           st->st_mtim.tv_nsec != E.mtime.tv_nsec || st->st_size != E.size;
}

static void
load(int at_start)
{
    const char *path = E.conf->eop_file;
    struct stat st;
    eop_table nt;
    char err[400];
    if (!path[0]) {
        E.state = "none configured";
        return;
    }
    if (stat(path, &st) < 0) {
        if (E.stat_ok || at_start) {
            scd_log_fault(SCD_F_EOP, "eop: %s: %s: %s", path, strerror(errno),
                          E.have ? "the table loaded before is kept" :
                          "polar motion and UT1-UTC taken as zero until it appears");
        }
        E.stat_ok = 0;
        if (!E.have)
            E.state = "missing";
        return;
    }
    if (!changed(&st))
        return;
    E.stat_ok = 1;
    E.mtime = st.st_mtim;
    E.size = st.st_size;
    if (eop_load(path, &nt, err, sizeof(err)) < 0) {
        scd_log_fault(SCD_F_EOP, "eop: %s: %s", err, E.have ? "the table loaded before is kept"
                      : "polar motion and UT1-UTC taken as zero");
        E.state = E.have ? "damaged (old table kept)" : "damaged";
        return;
    }
    if (E.have)
        eop_free(&E.t);
    E.t = nt;
    E.have = 1;
    E.state = "loaded";
    E.warned_past = E.warned_pred = 0;
    if (!at_start)
        E.reloads++;
    scd_log(LOG_NOTICE, "eop: %s %s: %d days, MJD %.0f .. %.0f, observed to %.0f", path,
            at_start ? "loaded" : "reloaded", nt.n, nt.row[0].mjd, nt.row[nt.n - 1].mjd,
            nt.last_observed_mjd);
}

int
scd_eop_init(const scd_config *c)
{
    memset(&E, 0, sizeof(E));
    E.conf = c;
    snprintf(E.path, sizeof(E.path), "%s", c->eop_file);
    E.last_quality = SCD_EOP_NONE;
    load(1);
    if (!E.have)
        scd_log(LOG_WARNING, "eop: %s: polar motion and UT1-UTC are taken as zero (up to "
                "~0.5\" and 0.9 s: metres at the satellite); set [eop] file to the IERS "
                "finals2000A or EOP 20 C04 file", E.state);
    return 0;
}

void
scd_eop_fini(void)
{
    if (E.have)
        eop_free(&E.t);
    memset(&E, 0, sizeof(E));
}

void
scd_eop_conf(const scd_config *c)
{
    /* E.conf may point to the configuration the reload just freed: only
     * the new one is read */
    int other = strcmp(c->eop_file, E.path) != 0;
    E.conf = c;
    if (other) {
        snprintf(E.path, sizeof(E.path), "%s", c->eop_file);
        E.stat_ok = 0;
        load(0);
    }
}

void
scd_eop_tick(void)
{
    if (E.conf)
        load(0);
}

void
scd_eop_get(sc_epoch t, scd_eop_used *u)
{
    eop_value v;
    memset(u, 0, sizeof(*u));
    u->quality = SCD_EOP_NONE;
    if (!E.have || eop_at(&E.t, NULL, t, &v) < 0) {
        if (!E.warned_none++ && E.conf && E.conf->eop_file[0])
            scd_log(LOG_WARNING, "eop: no table (%s): this pass uses zero polar motion and "
                    "UT1-UTC", E.state);
        E.last_quality = u->quality;
        return;
    }
    u->dut1_s = v.dut1_s;
    u->xp_rad = v.xp_rad;
    u->yp_rad = v.yp_rad;
    u->quality = v.quality;
    E.last_quality = v.quality;
    if ((v.quality == EOP_PAST_FILE || v.quality == EOP_BEFORE_FILE) && !E.warned_past++)
        scd_log_fault(SCD_F_EOP, "eop: %s: the pass lies %.1f days %s: its nearest day's "
                      "values are used (stale); update the file", E.conf->eop_file,
                      v.days_outside, v.quality == EOP_PAST_FILE ? "past the file's end"
                      : "before the file");
    else if (v.quality == EOP_PREDICTED && !E.warned_pred++) {
        double mjd = eop_mjd_utc(NULL, t);
        scd_log(mjd - E.t.last_observed_mjd > 30 ? LOG_WARNING : LOG_INFO,
                "eop: %s: predictions in use (%.0f days past the last observed day)",
                E.conf->eop_file, mjd - E.t.last_observed_mjd);
    }
}

int
scd_eop_copy(sc_epoch t0, sc_epoch t1, eop_table *dst)
{
    double m0 = eop_mjd_utc(NULL, t0) - 5, m1 = eop_mjd_utc(NULL, t1) + 5;
    int i0, i1;
    memset(dst, 0, sizeof(*dst));
    if (!E.have || !isfinite(m0) || !isfinite(m1))
        return -1;
    i0 = (int)floor(m0 - E.t.row[0].mjd);
    i1 = (int)ceil(m1 - E.t.row[0].mjd);
    if (i0 < 0)
        i0 = 0;
    if (i1 > E.t.n - 1)
        i1 = E.t.n - 1;
    if (i1 - i0 + 1 < 4) {   /* the span lies off the file: its nearest 4 */
        if (i0 > E.t.n - 4)
            i0 = E.t.n - 4;
        i1 = i0 + 3;
        if (i0 < 0)
            return -1;
    }
    dst->row = malloc((size_t)(i1 - i0 + 1) * sizeof(*dst->row));
    if (!dst->row)
        return -1;
    memcpy(dst->row, E.t.row + i0, (size_t)(i1 - i0 + 1) * sizeof(*dst->row));
    dst->n = i1 - i0 + 1;
    dst->format = E.t.format;
    dst->last_observed_mjd = E.t.last_observed_mjd;
    return 0;
}

void
scd_eop_status_get(scd_eop_status *s)
{
    memset(s, 0, sizeof(*s));
    s->state = E.state ? E.state : "none configured";
    s->path = E.conf ? E.conf->eop_file : "";
    s->reloads = E.reloads;
    s->last_quality = E.last_quality;
    if (E.have) {
        s->format = E.t.format;
        s->first_mjd = E.t.row[0].mjd;
        s->last_mjd = E.t.row[E.t.n - 1].mjd;
        s->last_observed_mjd = E.t.last_observed_mjd;
    }
}

const char *
scd_eop_quality_text(int q)
{
    return q == SCD_EOP_NONE ? "none (zeros)" : eop_quality_text(q);
}
