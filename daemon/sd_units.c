/*
 * sd_units.c - the adapter between the daemon core and the unit I/O layer
 * (sd_units.h).  Everything that calls the io_* API is in this file.
 *
 * Built with SELFCAL_HAVE_IO (the selfcal_io library exists): the [io]
 * keys are checked by io_config_set / io_config_finish.  Without it, an
 * [io] section is refused and only replay and the file corrections
 * backend are available.
 *
 * Live units (serial / Modbus ports driven from the poll loop) are NOT yet
 * wired: the I/O layer's port and driver API had not landed when this was
 * written; sd_units_init refuses backend io with a message saying so.
 */
#define _POSIX_C_SOURCE 200809L
#include "sd_units.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "leapfile.h"
#include "obsfile.h"
#include "sd_log.h"
#include "sd_state.h"

#ifdef SELFCAL_HAVE_IO
#include "io_config.h"
#endif

#define MAX_REPLAY 64

static struct {
    const sd_config *conf;
    sd_sample_cb cb;
    void *ctx;
    sc_leap_table lt;
    int use_lt;
    /* replay */
    char *files[MAX_REPLAY];
    int n_files, cur_file;
    obsfile_data d;
    size_t pos;
    int loaded;
    unsigned long samples;
    /* file corrections backend */
    char corr_dir[256], corr_name[128];
} U;

int
sd_units_check_conf(const sd_config *c, const char *name, char *msg, size_t n, int *line)
{
#ifdef SELFCAL_HAVE_IO
    static io_config io;  /* large; checked on the main thread only */
    char e[256];
    int i;
    io_config_init(&io);
    for (i = 0; i < c->n_io; i++)
        if (io_config_set(&io, c->io[i].key, c->io[i].value, e, sizeof(e)) < 0) {
            snprintf(msg, n, "[io] %s: %s", c->io[i].key, e);
            *line = c->io[i].line;
            return -1;
        }
    if (c->n_io > 0 && io_config_finish(&io, e, sizeof(e)) < 0) {
        snprintf(msg, n, "[io]: %s", e);
        *line = c->io[c->n_io - 1].line;
        return -1;
    }
#else
    if (c->n_io > 0) {
        snprintf(msg, n, "[io] %s: this selfcald was built without the unit I/O layer",
                 c->io[0].key);
        *line = c->io[0].line;
        return -1;
    }
#endif
    (void)name;
    return 0;
}

static int
split_corr_path(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash || slash == path || (size_t)(slash - path) >= sizeof(U.corr_dir) ||
        strlen(slash + 1) >= sizeof(U.corr_name) || !slash[1])
        return -1;
    memcpy(U.corr_dir, path, (size_t)(slash - path));
    U.corr_dir[slash - path] = '\0';
    snprintf(U.corr_name, sizeof(U.corr_name), "%s", slash + 1);
    return 0;
}

int
sd_units_init(const sd_config *c, sd_sample_cb cb, void *ctx)
{
    char msg[512];
    int st;
    memset(&U, 0, sizeof(U));
    U.conf = c;
    U.cb = cb;
    U.ctx = ctx;
    obsfile_data_init(&U.d);
    st = leapfile_load(c->leap_seconds, leapfile_today_mjd(), &U.lt, &U.use_lt, msg,
                       sizeof(msg));
    if (st == LEAPFILE_ERROR) {
        sd_log(LOG_ERR, "%s", msg);
        return -1;
    }
    if (msg[0])
        sd_log(LOG_WARNING, "%s", msg);
    if (c->corr_backend == SD_CORR_FILE && split_corr_path(c->corr_file) < 0) {
        sd_log(LOG_ERR, "[corrections] file %s: not a usable path", c->corr_file);
        return -1;
    }
    if (c->corr_backend == SD_CORR_IO || c->n_io > 0) {
        sd_log(LOG_ERR, "live units ([io], backend io) are not wired into this selfcald yet");
        return -1;
    }
    return 0;
}

void
sd_units_fini(void)
{
    int i;
    obsfile_free(&U.d);
    for (i = 0; i < U.n_files; i++)
        free(U.files[i]);
    U.n_files = 0;
}

int
sd_units_pollfds(struct pollfd *fds, int max)
{
    (void)fds;
    (void)max;
    return 0;
}

void
sd_units_handle(const struct pollfd *fds, int n)
{
    (void)fds;
    (void)n;
}

int
sd_units_timeout_ms(void)
{
    return -1;
}

void
sd_units_tick(void)
{
}

/* ---- replay ------------------------------------------------------------- */

int
sd_units_replay_add(const char *path)
{
    if (U.n_files >= MAX_REPLAY || !(U.files[U.n_files] = strdup(path)))
        return -1;
    U.n_files++;
    return 0;
}

static int
replay_open(void)
{
    obsfile_error err;
    if (obsfile_read(U.files[U.cur_file], U.use_lt ? &U.lt : NULL, &U.d, &err) < 0) {
        sd_log(LOG_ERR, "replay: %s", err.msg);
        return -1;
    }
    U.pos = 0;
    U.loaded = 1;
    sd_log(LOG_INFO, "replay: %s: %zu observations", U.files[U.cur_file], U.d.n);
    return 0;
}

int
sd_units_replay_step(long max)
{
    double c[SC_WB_N] = {0, 0, 0, 0};
    long k;
    if (U.cur_file >= U.n_files)
        return -1;
    if (!U.loaded && replay_open() < 0) {
        U.cur_file++;
        return 0;
    }
    /* the corrections the "unit" holds now are applied as a unit would */
    if (U.conf->corr_backend == SD_CORR_FILE && sd_units_read_corr(c) < 0)
        c[0] = c[1] = c[2] = c[3] = 0;
    for (k = 0; k < max && U.pos < U.d.n; k++, U.pos++) {
        sd_sample s;
        s.obs = U.d.obs[U.pos];
        s.obs.range_m += c[0];
        s.obs.az_rad = fmod(s.obs.az_rad + c[1] + 2 * 3.14159265358979323846,
                            2 * 3.14159265358979323846);
        s.obs.el_rad += c[2];
        s.obs.t = sc_time_add(s.obs.t, c[3]);
        s.tracking = 1;
        s.target = U.cur_file;  /* each file is another satellite */
        U.samples++;
        U.cb(U.ctx, &s);
    }
    if (U.pos < U.d.n)
        return 1;
    U.loaded = 0;
    U.cur_file++;
    return 0;
}

/* ---- corrections -------------------------------------------------------- */

int
sd_units_read_corr(double c[SC_WB_N])
{
    char path[512];
    FILE *f;
    double v[SC_WB_N];
    int got;
    if (U.conf->corr_backend != SD_CORR_FILE)
        return -1;
    snprintf(path, sizeof(path), "%s/%s", U.corr_dir, U.corr_name);
    if (!(f = fopen(path, "r"))) {
        if (errno == ENOENT) {  /* a unit fresh from the factory: zeros */
            c[0] = c[1] = c[2] = c[3] = 0;
            return 0;
        }
        sd_log_fault(SD_F_PORT, "corrections: %s: %s", path, strerror(errno));
        return -1;
    }
    got = fscanf(f, "range_m = %lg\nazimuth_rad = %lg\nelevation_rad = %lg\ntime_s = %lg",
                 &v[0], &v[1], &v[2], &v[3]);
    fclose(f);
    if (got != 4 || !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]) || !isfinite(v[3])) {
        sd_log_fault(SD_F_PORT, "corrections: %s: unreadable registers", path);
        return -1;
    }
    memcpy(c, v, sizeof(v));
    return 0;
}

int
sd_units_write_corr(const double c[SC_WB_N])
{
    char text[256];
    int n, st;
    if (U.conf->corr_backend != SD_CORR_FILE)
        return -1;
    n = snprintf(text, sizeof(text), "range_m = %.17g\nazimuth_rad = %.17g\n"
                 "elevation_rad = %.17g\ntime_s = %.17g\n", c[0], c[1], c[2], c[3]);
    st = sd_state_write_atomic(U.corr_dir, U.corr_name, text, (size_t)n);
    if (st < 0) {
        sd_log_fault(st == -ENOSPC ? SD_F_DISK_FULL : SD_F_PORT, "corrections: write %s/%s: %s",
                     U.corr_dir, U.corr_name, strerror(-st));
        return -1;
    }
    return 0;
}

void
sd_units_get_health(sd_units_health *h)
{
    memset(h, 0, sizeof(*h));
    h->live = 0;
    h->samples = U.samples;
    h->link_up = 1;
    h->time_sync = -1;
    snprintf(h->text, sizeof(h->text), "%s", U.n_files ? "replay" : "no live units wired");
}
