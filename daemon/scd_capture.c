/*
 * scd_capture.c - live capture files, rotation and retention (scd_capture.h).
 */
#define _GNU_SOURCE /* sync_file_range */
#include "scd_capture.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "scd_log.h"

#define MIB (1024.0 * 1024.0)
#define SEG_MIN_BYTES (1.0 * MIB)
#define SEG_MAX_BYTES (256.0 * MIB)
#define SEG_MAX_AGE_S 86400.0
#define RETRY_S 10.0
#define SYNC_S 5.0
#define PRUNE_S 3600.0
#define PRUNE_MAX_FILES 8192

#ifdef SELFCAL_HAVE_IO
#include "io_capture.h"
static io_capture_writer C_w;     /* large (a record buffer): not on a stack */
static const io_config *C_io;
#endif

static struct {
    char dir[SCD_CONF_PATH_MAX + 16];
    double max_bytes, max_age_s, seg_bytes, seg_age_s;
    double opened, next_retry, next_sync, next_prune;
    unsigned seq;
    int dirty;
    scd_capture_stats st;
} C;

static double
clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

void
scd_capture_conf(const scd_config *c)
{
    C.max_bytes = c->capture_max_mb * MIB;
    C.max_age_s = c->capture_max_age_days * 86400.0;
    C.seg_bytes = clamp(C.max_bytes / 8.0, SEG_MIN_BYTES, SEG_MAX_BYTES);
    C.seg_age_s = clamp(C.max_age_s / 8.0, 60.0, SEG_MAX_AGE_S);
}

/* ---- retention (no I/O library needed) ---- */

typedef struct {
    char name[256];
    double mtime;
    unsigned long long size;
} cap_file;

static int
is_capture_name(const char *s)
{
    size_t n = strlen(s);
    return n > 9 && !strncmp(s, "live-", 5) && !strcmp(s + n - 4, ".cap");
}

static int
by_age(const void *a, const void *b)
{
    const cap_file *x = a, *y = b;
    if (x->mtime != y->mtime)
        return x->mtime < y->mtime ? -1 : 1;
    return strcmp(x->name, y->name);
}

/* the live-*.cap files of dir (keep excluded from the list but counted in
 * *keep_bytes), oldest first; *n files in a malloc'd array */
static cap_file *
list_captures(const char *dir, const char *keep, int *n, unsigned long long *keep_bytes)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    cap_file *v = NULL;
    int cap = 0;
    *n = 0;
    *keep_bytes = 0;
    if (!d)
        return NULL;
    while ((e = readdir(d)) && *n < PRUNE_MAX_FILES) {
        char p[SCD_CONF_PATH_MAX + 300];
        struct stat sb;
        if (!is_capture_name(e->d_name) || strlen(e->d_name) >= sizeof(v->name))
            continue;
        snprintf(p, sizeof(p), "%s/%s", dir, e->d_name);
        if (stat(p, &sb) < 0 || !S_ISREG(sb.st_mode))
            continue;
        if (keep && !strcmp(keep, p)) {
            *keep_bytes = (unsigned long long)sb.st_size;
            continue;
        }
        if (*n == cap) {
            cap_file *w = realloc(v, (size_t)(cap = cap ? 2 * cap : 64) * sizeof(*v));
            if (!w)
                break;
            v = w;
        }
        snprintf(v[*n].name, sizeof(v->name), "%s", e->d_name);
        v[*n].mtime = (double)sb.st_mtime;
        v[*n].size = (unsigned long long)sb.st_size;
        (*n)++;
    }
    closedir(d);
    if (v)
        qsort(v, (size_t)*n, sizeof(*v), by_age);
    return v;
}

int
scd_capture_prune_dir(const char *dir, const char *keep, unsigned long long max_bytes,
                     double max_age_s, double now)
{
    unsigned long long total, keep_bytes;
    int n, i, removed = 0;
    cap_file *v;
    errno = 0;
    v = list_captures(dir, keep, &n, &keep_bytes);
    if (!v)
        return n == 0 && errno == 0 ? 0 : -1;
    total = keep_bytes;
    for (i = 0; i < n; i++)
        total += v[i].size;
    for (i = 0; i < n; i++) {
        char p[SCD_CONF_PATH_MAX + 300];
        if (total <= max_bytes && now - v[i].mtime <= max_age_s)
            break;
        snprintf(p, sizeof(p), "%s/%s", dir, v[i].name);
        if (unlink(p) == 0) {
            removed++;
            total -= v[i].size;
            scd_log(LOG_INFO, "capture %s removed (%s)", p,
                   now - v[i].mtime > max_age_s ? "older than capture_max_age_days"
                                                : "captures above capture_max_mb");
        } else {
            scd_log(LOG_WARNING, "capture %s: cannot remove: %s", p, strerror(errno));
        }
    }
    free(v);
    return removed;
}

#ifdef SELFCAL_HAVE_IO

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* a crash inside a header write leaves NAME.part: not a capture */
static void
remove_parts(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d)
        return;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        char p[SCD_CONF_PATH_MAX + 300];
        if (n > 5 && !strcmp(e->d_name + n - 5, ".part") && !strncmp(e->d_name, "live-", 5)) {
            snprintf(p, sizeof(p), "%s/%s", dir, e->d_name);
            if (unlink(p) == 0)
                scd_log(LOG_NOTICE, "capture %s: removed (a header never completed)", p);
        }
    }
    closedir(d);
}

static void
prune(void)
{
    int r = scd_capture_prune_dir(C.dir, C.st.writing ? C.st.path : NULL,
                                 (unsigned long long)C.max_bytes, C.max_age_s, (double)time(NULL));
    if (r > 0)
        C.st.files_removed += (unsigned long)r;
    else if (r < 0)
        scd_log(LOG_WARNING, "captures: cannot read %s: %s", C.dir, strerror(errno));
    C.next_prune = mono_s() + PRUNE_S;
}

static int
disk_full(int e)
{
    return e == ENOSPC || e == EDQUOT || e == EFBIG;
}

static void
close_current(void)
{
    if (!C.st.writing)
        return;
    if (io_capture_sync(&C_w) < 0 || io_capture_close(&C_w) < 0)
        scd_log_fault(SCD_F_PORT, "capture %s: close failed: %s", C.st.path, strerror(errno));
    C.st.writing = 0;
}

/* a new file: NAME.part with its header, renamed to NAME */
static int
open_new(void)
{
    char stamp[32], part[sizeof(C.st.path) + 8], path[sizeof(C.st.path)], err[512] = "";
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", &tm);
    snprintf(path, sizeof(path), "%s/live-%s-%ld-%06u.cap", C.dir, stamp, (long)getpid(),
             C.seq++);
    snprintf(part, sizeof(part), "%s.part", path);
    if (io_capture_create(&C_w, part, C_io, err, sizeof(err)) < 0 || rename(part, path) < 0) {
        int e = errno;
        if (C_w.fd >= 0)
            io_capture_close(&C_w);
        unlink(part);
        C.st.write_faults++;
        scd_log_fault(disk_full(e) ? SCD_F_DISK_FULL : SCD_F_PORT, "capture: %s; retrying in %.0f s",
                     err[0] ? err : strerror(e), RETRY_S);
        C.next_retry = mono_s() + RETRY_S;
        return -1;
    }
    snprintf(C.st.path, sizeof(C.st.path), "%s", path);
    C.st.writing = 1;
    C.st.files_made++;
    C.st.bytes_file = C_w.bytes;
    C.opened = mono_s();
    scd_log(LOG_INFO, "capture: %s", path);
    return 0;
}

int
scd_capture_init(const scd_config *c, const io_config *io)
{
    memset(&C, 0, sizeof(C));
    C_io = io;
    C.st.on = 1;
    scd_capture_conf(c);
    snprintf(C.dir, sizeof(C.dir), "%s/captures", c->state_dir);
    if (mkdir(C.dir, 0750) < 0 && errno != EEXIST) {
        scd_log(LOG_ERR, "captures: mkdir %s: %s", C.dir, strerror(errno));
        return -1;
    }
    remove_parts(C.dir);
    prune();
    /* the first file must work: the operator asked for captures */
    if (open_new() < 0)
        return -1;
    C.next_sync = mono_s() + SYNC_S;
    return 0;
}

void
scd_capture_write(int type, int port, const io_stamp *rx, const uint8_t *data, size_t n)
{
    if (!C.st.on)
        return;
    if (!C.st.writing) {
        C.st.bytes_lost += n;
        return;
    }
    if (io_capture_write(&C_w, type, port, rx, data, n) < 0) {
        int e = C_w.errno_saved;
        C.st.write_faults++;
        C.st.bytes_lost += n;
        scd_log_fault(disk_full(e) ? SCD_F_DISK_FULL : SCD_F_PORT,
                     "capture %s: %s; file closed (replayable to its last record), "
                     "capturing suspended, retrying every %.0f s",
                     C.st.path, strerror(e), RETRY_S);
        close_current();
        C.next_retry = mono_s() + RETRY_S;
        return;
    }
    C.st.bytes_file = C_w.bytes;
    C.st.bytes_total += n;
    C.dirty = 1;
}

void
scd_capture_tick(int in_pass)
{
    double now;
    if (!C.st.on)
        return;
    now = mono_s();
    if (!C.st.writing) {
        if (now >= C.next_retry && open_new() == 0)
            scd_log(LOG_NOTICE, "capture resumed after %llu bytes not captured",
                   C.st.bytes_lost);
        return;
    }
    if (((double)C_w.bytes >= C.seg_bytes || now - C.opened >= C.seg_age_s) &&
        (!in_pass || (double)C_w.bytes >= 2.0 * C.seg_bytes)) {
        close_current();
        if (open_new() == 0)
            prune();
        return;
    }
    if (C.dirty && now >= C.next_sync) {
        /* start the write-out of what is there without waiting for it: an
         * fdatasync here stalled the poll loop for ~100 ms on a busy disk
         * (a Modbus unit is not buffered: samples lost).  fdatasync at
         * rotation and close. */
#ifdef SYNC_FILE_RANGE_WRITE
        if (sync_file_range(C_w.fd, 0, 0, SYNC_FILE_RANGE_WRITE) < 0)
#else
        if (io_capture_sync(&C_w) < 0)
#endif
            scd_log(LOG_WARNING, "capture %s: sync: %s", C.st.path, strerror(errno));
        C.dirty = 0;
        C.next_sync = now + SYNC_S;
    }
    if (now >= C.next_prune)
        prune();
}

void
scd_capture_fini(void)
{
    close_current();
    C.st.on = 0;
}

#else /* no unit I/O layer: no live captures */

void
scd_capture_tick(int in_pass)
{
    (void)in_pass;
}

void
scd_capture_fini(void)
{
}

#endif

void
scd_capture_get_stats(scd_capture_stats *s)
{
    *s = C.st;
}
