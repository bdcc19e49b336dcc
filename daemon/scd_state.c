/*
 * scd_state.c - pass results and correction history, replaced atomically
 * (scd_state.h).
 *
 * Record lines are "pass key=v1,v2,... key=..." with every number printed
 * %.17g (round-trip exact), so a reload gives back the same doubles and
 * the fused estimate recomputed at start-up is bit-identical.
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_state.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scd_log.h"

#define PASS_FILE "passes.txt"
#define CORR_FILE "corrections.txt"

static struct {
    char dir[256];
    scd_pass_rec *pass;
    int n_pass;
    scd_corr_rec *corr;
    int n_corr;
    int dirty_pass, dirty_corr;
} S;

unsigned long
scd_state_crc32(const char *p, size_t n)
{
    unsigned long crc = 0xFFFFFFFFul;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        crc ^= (unsigned char)p[i];
        for (k = 0; k < 8; k++)  /* IEEE 802.3 polynomial, reflected */
            crc = (crc >> 1) ^ (0xEDB88320ul & (0ul - (crc & 1ul)));
    }
    return (crc ^ 0xFFFFFFFFul) & 0xFFFFFFFFul;
}

/* ---- atomic replacement ---------------------------------------------- */

static int
write_all(int fd, const char *p, size_t len)
{
    while (len > 0) {
        ssize_t w = write(fd, p, len);
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0)
            return -errno;
        p += w;
        len -= (size_t)w;
    }
    return 0;
}

int
scd_state_write_atomic(const char *dir, const char *name, const char *data, size_t len)
{
    char tmp[512], dst[512];
    int fd, st, dfd;
    snprintf(tmp, sizeof(tmp), "%s/.%s.tmp", dir, name);
    snprintf(dst, sizeof(dst), "%s/%s", dir, name);
    if ((fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640)) < 0)
        return -errno;
    st = write_all(fd, data, len);
    if (st == 0 && fsync(fd) < 0)
        st = -errno;
    if (close(fd) < 0 && st == 0)
        st = -errno;
    if (st == 0 && rename(tmp, dst) < 0)
        st = -errno;
    if (st < 0) {
        unlink(tmp);
        return st;
    }
    /* the rename itself is durable only once the directory is synced */
    if ((dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0)
        return -errno;
    st = fsync(dfd) < 0 ? -errno : 0;
    close(dfd);
    return st;
}

/* ---- formatting ------------------------------------------------------- */

static void
put_nums(FILE *f, const char *key, const double *x, int n)
{
    int i;
    fprintf(f, " %s=", key);
    for (i = 0; i < n; i++)
        fprintf(f, "%s%.17g", i ? "," : "", x[i]);
}

static void
put_epoch(FILE *f, const char *key, sc_epoch t)
{
    double x[2] = {(double)t.s, t.f};
    put_nums(f, key, x, 2);
}

static int
any_nonzero(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (x[i] != 0)
            return 1;
    return 0;
}

static int
all_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

static void
format_pass(FILE *f, const scd_pass_rec *r)
{
    double m[5] = {(double)r->n, r->max_el_rad, r->quality, r->end_reason, r->status};
    double u[4] = {r->np, r->sigma0_sq, (double)r->n_used, r->agree};
    fprintf(f, "pass id=%ld", r->id);
    put_epoch(f, "t0", r->t_start);
    put_epoch(f, "t1", r->t_end);
    put_nums(f, "info", m, 5);
    put_nums(f, "est", u, 4);
    put_nums(f, "b", r->b, SC_WB_N);
    put_nums(f, "lam", &r->lam[0][0], SC_WB_N * SC_WB_N);
    put_nums(f, "eta", r->eta, SC_WB_N);
    put_nums(f, "sig", r->sigma, SC_WB_N);
    put_nums(f, "c", r->c, SC_WB_N);
    put_nums(f, "rms", r->rms, 3);
    if (any_nonzero(r->c + SC_WB_N, SCD_PM_N))  /* optional, as taint */
        put_nums(f, "pm", r->c + SC_WB_N, SCD_PM_N);
    if (r->taint)  /* optional: files from before it load unchanged */
        fprintf(f, " taint=%d", r->taint);
    if (r->points || r->link_only || r->target >= 0) {  /* optional, as taint */
        double cp[3] = {r->target, r->points, r->link_only};
        put_nums(f, "camp", cp, 3);
    }
    if (r->eop_quality) {  /* optional: 0 (observed, zeros) is not written */
        double e[4] = {r->eop[0], r->eop[1], r->eop[2], r->eop_quality};
        put_nums(f, "eop", e, 4);
    } else if (r->eop[0] != 0 || r->eop[1] != 0 || r->eop[2] != 0) {
        double e[4] = {r->eop[0], r->eop[1], r->eop[2], 0};
        put_nums(f, "eop", e, 4);
    }
    if (r->met_source) {   /* optional, as eop */
        double mt[6] = {r->met[0], r->met[1], r->met[2], r->met_source, r->met_age_s, r->met_n};
        put_nums(f, "met", mt, 6);
    }
    fputc('\n', f);
}

static void
format_corr(FILE *f, const scd_corr_rec *r)
{
    double m[6] = {r->t_unix, r->result, r->approved, (double)r->pass_first,
                   (double)r->pass_last, r->n_passes};
    fprintf(f, "corr id=%ld", r->id);
    put_nums(f, "info", m, 6);
    put_nums(f, "old", r->c_old, SC_WB_N);
    put_nums(f, "new", r->c_new, SC_WB_N);
    put_nums(f, "b", r->b, SC_WB_N);
    put_nums(f, "sigma", r->sigma, SC_WB_N);
    /* the pointing terms: optional (records from before them, and records
     * of units without registers for them, have none) */
    if (any_nonzero(r->c_old + SC_WB_N, SCD_PM_N) || any_nonzero(r->c_new + SC_WB_N, SCD_PM_N)) {
        put_nums(f, "pmold", r->c_old + SC_WB_N, SCD_PM_N);
        put_nums(f, "pmnew", r->c_new + SC_WB_N, SCD_PM_N);
        put_nums(f, "pmb", r->b + SC_WB_N, SCD_PM_N);
        put_nums(f, "pmsigma", r->sigma + SC_WB_N, SCD_PM_N);
    }
    fputc('\n', f);
}

/* header, records, and the checksummed end line */
static int
format_file(const char *kind, const void *recs, int n, char **text, size_t *len)
{
    char *buf = NULL;
    size_t sz = 0;
    FILE *f = open_memstream(&buf, &sz);
    int i;
    if (!f)
        return -1;
    fprintf(f, "# selfcald state: %s (do not edit: checksummed)\n", kind);
    for (i = 0; i < n; i++) {
        if (!strcmp(kind, "passes"))
            format_pass(f, (const scd_pass_rec *)recs + i);
        else
            format_corr(f, (const scd_corr_rec *)recs + i);
    }
    if (fclose(f) != 0) {
        free(buf);
        return -1;
    }
    *text = buf;
    *len = sz;
    {
        char end[64];
        int m = snprintf(end, sizeof(end), "end %d %08lx\n", n, scd_state_crc32(buf, sz));
        char *nb = realloc(buf, sz + (size_t)m + 1);
        if (!nb) {
            free(buf);
            return -1;
        }
        memcpy(nb + sz, end, (size_t)m + 1);
        *text = nb;
        *len = sz + (size_t)m;
    }
    return 0;
}

int
scd_state_format_passes(const scd_pass_rec *r, int n, char **text, size_t *len)
{
    return format_file("passes", r, n, text, len);
}

int
scd_state_format_corr(const scd_corr_rec *r, int n, char **text, size_t *len)
{
    return format_file("corrections", r, n, text, len);
}

/* ---- parsing ------------------------------------------------------------ */

/* n comma-separated numbers after " key=" in line; 0 or -1 */
static int
get_nums(const char *line, const char *key, double *x, int n)
{
    char pat[32];
    const char *p;
    char *end;
    int i;
    snprintf(pat, sizeof(pat), " %s=", key);
    if (!(p = strstr(line, pat)))
        return -1;
    p += strlen(pat);
    for (i = 0; i < n; i++) {
        x[i] = strtod(p, &end);
        if (end == p || (i + 1 < n ? *end != ',' : (*end != ' ' && *end != '\0')))
            return -1;
        p = end + 1;
    }
    return 0;
}

/*
 * Integer fields are printed as integers but read as doubles: a value the
 * target type cannot hold (a CRC-valid "info=8.26e89", a hand-edited file)
 * must be refused before the cast, which would be undefined (C99 6.3.1.4p1).
 * The bounds are the type's, or 2^53 for longs and int64 seconds (beyond
 * that a double no longer holds every integer, and no count or time of
 * ours comes near it); the value must also be whole.  0, or -1 with why.
 */
#define WHOLE_MAX 9007199254740992.0   /* 2^53 */

static int
get_whole(double x, double lo, double hi, const char *key, int i, char *why, size_t n)
{
    if (x >= lo && x <= hi && x == floor(x))
        return 0;
    snprintf(why, n, "%s[%d] = %.17g: not an integer in [%.0f, %.0f]", key, i, x, lo, hi);
    return -1;
}

static int
get_int(double x, const char *key, int i, int *dst, char *why, size_t n)
{
    if (get_whole(x, INT_MIN, INT_MAX, key, i, why, n) < 0)
        return -1;
    *dst = (int)x;
    return 0;
}

static int
get_long(double x, const char *key, int i, long *dst, char *why, size_t n)
{
    if (get_whole(x, -WHOLE_MAX, WHOLE_MAX, key, i, why, n) < 0)
        return -1;
    *dst = (long)x;
    return 0;
}

/* "pass id=N" / "corr id=N": a decimal long (strtol: sscanf's %ld is
 * undefined on overflow, C99 7.19.6.2p10) */
static int
get_id(const char *line, const char *kind, long *id, char *why, size_t n)
{
    size_t k = strlen(kind);
    char *end;
    if (strncmp(line, kind, k) || strncmp(line + k, " id=", 4)) {
        snprintf(why, n, "not a %s record", kind);
        return -1;
    }
    errno = 0;
    *id = strtol(line + k + 4, &end, 10);
    if (end == line + k + 4 || errno || (*end != ' ' && *end != '\0')) {
        snprintf(why, n, "%s id: not a number in range", kind);
        return -1;
    }
    return 0;
}

static int
parse_pass(const char *line, scd_pass_rec *r, char *why, size_t n)
{
    double t0[2], t1[2], m[5], u[4];
    long s0, s1;
    memset(r, 0, sizeof(*r));
    if (get_id(line, "pass", &r->id, why, n) < 0)
        return -1;
    if (get_nums(line, "t0", t0, 2) ||
        get_nums(line, "t1", t1, 2) || get_nums(line, "info", m, 5) ||
        get_nums(line, "est", u, 4) || get_nums(line, "b", r->b, SC_WB_N) ||
        get_nums(line, "lam", &r->lam[0][0], SC_WB_N * SC_WB_N) ||
        get_nums(line, "eta", r->eta, SC_WB_N) || get_nums(line, "sig", r->sigma, SC_WB_N) ||
        get_nums(line, "c", r->c, SC_WB_N) || get_nums(line, "rms", r->rms, 3)) {
        snprintf(why, n, "malformed record");
        return -1;
    }
    if (get_long(t0[0], "t0", 0, &s0, why, n) || get_long(t1[0], "t1", 0, &s1, why, n) ||
        get_long(m[0], "info", 0, &r->n, why, n) || get_int(m[2], "info", 2, &r->quality, why, n) ||
        get_int(m[3], "info", 3, &r->end_reason, why, n) ||
        get_int(m[4], "info", 4, &r->status, why, n) || get_int(u[0], "est", 0, &r->np, why, n) ||
        get_long(u[2], "est", 2, &r->n_used, why, n) || get_int(u[3], "est", 3, &r->agree, why, n))
        return -1;
    r->t_start.s = (int64_t)s0; r->t_start.f = t0[1];
    r->t_end.s = (int64_t)s1; r->t_end.f = t1[1];
    r->max_el_rad = m[1]; r->sigma0_sq = u[1];
    if (strstr(line, " pm=") && (get_nums(line, "pm", r->c + SC_WB_N, SCD_PM_N) ||
                                 !all_finite(r->c + SC_WB_N, SCD_PM_N))) {
        snprintf(why, n, "malformed pm");
        return -1;
    }
    if (strstr(line, " taint=")) {
        double t;
        if (get_nums(line, "taint", &t, 1) || get_whole(t, 0, 255, "taint", 0, why, n) < 0) {
            if (!strstr(why, "taint"))
                snprintf(why, n, "malformed taint");
            return -1;
        }
        r->taint = (int)t;
    }
    r->target = -1;
    if (strstr(line, " camp=")) {
        double cp[3];
        if (get_nums(line, "camp", cp, 3) || get_whole(cp[0], -1, 2147483647.0, "camp", 0, why, n) < 0 ||
            get_whole(cp[1], 0, 1, "camp", 1, why, n) < 0 ||
            get_whole(cp[2], 0, 1, "camp", 2, why, n) < 0) {
            if (!strstr(why, "camp"))
                snprintf(why, n, "malformed camp");
            return -1;
        }
        r->target = (int)cp[0];
        r->points = (int)cp[1];
        r->link_only = (int)cp[2];
    }
    if (strstr(line, " eop=")) {
        double e[4];
        if (get_nums(line, "eop", e, 4) || get_whole(e[3], 0, 9, "eop", 3, why, n) < 0 ||
            !(fabs(e[0]) < 1.0 && fabs(e[1]) < 1e-4 && fabs(e[2]) < 1e-4)) {
            if (!strstr(why, "eop"))
                snprintf(why, n, "malformed eop");
            return -1;
        }
        memcpy(r->eop, e, sizeof(r->eop));
        r->eop_quality = (int)e[3];
    }
    if (strstr(line, " met=")) {
        double mt[6];
        if (get_nums(line, "met", mt, 6) || get_whole(mt[3], 1, 7, "met", 3, why, n) < 0 ||
            get_whole(mt[5], 0, 1e9, "met", 5, why, n) < 0 ||
            !(mt[0] >= 100 && mt[0] <= 1200 && mt[1] >= -100 && mt[1] <= 100 && mt[2] >= 0 &&
              mt[2] <= 100 && (mt[4] == -1 || (mt[4] >= 0 && mt[4] < 1e10)))) {
            if (!strstr(why, "met"))
                snprintf(why, n, "malformed met");
            return -1;
        }
        memcpy(r->met, mt, sizeof(r->met));
        r->met_source = (int)mt[3];
        r->met_age_s = mt[4];
        r->met_n = (int)mt[5];
    }
    return 0;
}

static int
parse_corr(const char *line, scd_corr_rec *r, char *why, size_t n)
{
    double m[6];
    memset(r, 0, sizeof(*r));
    if (get_id(line, "corr", &r->id, why, n) < 0)
        return -1;
    if (get_nums(line, "info", m, 6) ||
        get_nums(line, "old", r->c_old, SC_WB_N) || get_nums(line, "new", r->c_new, SC_WB_N) ||
        get_nums(line, "b", r->b, SC_WB_N) || get_nums(line, "sigma", r->sigma, SC_WB_N)) {
        snprintf(why, n, "malformed record");
        return -1;
    }
    if (get_int(m[1], "info", 1, &r->result, why, n) ||
        get_int(m[2], "info", 2, &r->approved, why, n) ||
        get_long(m[3], "info", 3, &r->pass_first, why, n) ||
        get_long(m[4], "info", 4, &r->pass_last, why, n) ||
        get_int(m[5], "info", 5, &r->n_passes, why, n))
        return -1;
    if (strstr(line, " pmold=") &&
        (get_nums(line, "pmold", r->c_old + SC_WB_N, SCD_PM_N) ||
         get_nums(line, "pmnew", r->c_new + SC_WB_N, SCD_PM_N) ||
         get_nums(line, "pmb", r->b + SC_WB_N, SCD_PM_N) ||
         get_nums(line, "pmsigma", r->sigma + SC_WB_N, SCD_PM_N) ||
         !all_finite(r->c_old + SC_WB_N, SCD_PM_N) || !all_finite(r->c_new + SC_WB_N, SCD_PM_N))) {
        snprintf(why, n, "malformed pointing terms");
        return -1;
    }
    r->t_unix = m[0];
    return 0;
}

/* check the end line's count and checksum before believing any record */
static int
check_end(const char *text, const char *name, long *n_rec, char *err, size_t n)
{
    const char *e = strstr(text, "\nend ");
    unsigned long crc = 0;
    long cnt = -1;
    char *q = NULL, *r = NULL;
    /* strtol/strtoul, not sscanf's %ld/%lx: undefined on overflow */
    errno = 0;
    if (e) {
        cnt = strtol(e + 5, &q, 10);
        if (q != e + 5 && *q == ' ' && q[1] != '-')
            crc = strtoul(q + 1, &r, 16);
    }
    if (!e || errno || !r || r == q + 1 || cnt < 0 || crc > 0xFFFFFFFFul || *r != '\n' ||
        r[1] != '\0') {
        snprintf(err, n, "%s: no valid 'end N CRC' line: file truncated or damaged", name);
        return -1;
    }
    if (scd_state_crc32(text, (size_t)(e + 1 - text)) != crc) {
        snprintf(err, n, "%s: checksum mismatch: file damaged", name);
        return -1;
    }
    *n_rec = cnt;
    return 0;
}

int
scd_state_parse(const char *text, const char *name, scd_pass_rec *passes, int *n_passes,
               scd_corr_rec *corr, int *n_corr, char *err, size_t n)
{
    long cnt, got = 0;
    int line = 0;
    const char *p = text;
    if (check_end(text, name, &cnt, err, n) < 0)
        return -1;
    while (*p && strncmp(p, "end ", 4)) {
        const char *nl = strchr(p, '\n');
        char buf[2048], why[160];
        size_t l = nl ? (size_t)(nl - p) : strlen(p);
        line++;
        if (l >= sizeof(buf)) {
            snprintf(err, n, "%s:%d: line too long", name, line);
            return -1;
        }
        memcpy(buf, p, l);
        buf[l] = '\0';
        p += l + (nl ? 1 : 0);
        if (buf[0] == '#')
            continue;
        if ((passes ? got >= SCD_STATE_MAX_PASSES : got >= SCD_STATE_MAX_CORR) ||
            !(passes || corr)) {
            snprintf(err, n, "%s:%d: too many records", name, line);
            return -1;
        }
        if (passes ? parse_pass(buf, &passes[got], why, sizeof(why))
                   : parse_corr(buf, &corr[got], why, sizeof(why))) {
            snprintf(err, n, "%s:%d: record refused: %s", name, line, why);
            return -1;
        }
        got++;
    }
    if (got != cnt) {
        snprintf(err, n, "%s: %ld records, end line says %ld", name, got, cnt);
        return -1;
    }
    if (n_passes)
        *n_passes = (int)got;
    if (n_corr)
        *n_corr = (int)got;
    return 0;
}

/* ---- the files --------------------------------------------------------- */

static int
load_file(const char *name, int passes, char *err, size_t n)
{
    char path[512], *text;
    FILE *f;
    long sz;
    int st;
    snprintf(path, sizeof(path), "%s/%s", S.dir, name);
    if (!(f = fopen(path, "r"))) {
        if (errno == ENOENT)
            return 0;  /* first start */
        snprintf(err, n, "%s: %s", path, strerror(errno));
        return -1;
    }
    fseek(f, 0, SEEK_END);
    sz = ftell(f);
    rewind(f);
    if (sz < 0 || !(text = malloc((size_t)sz + 1))) {
        fclose(f);
        snprintf(err, n, "%s: cannot read", path);
        return -1;
    }
    st = fread(text, 1, (size_t)sz, f) == (size_t)sz ? 0 : -1;
    fclose(f);
    text[sz] = '\0';
    if (st == 0)
        st = scd_state_parse(text, path, passes ? S.pass : NULL, passes ? &S.n_pass : NULL,
                            passes ? NULL : S.corr, passes ? NULL : &S.n_corr, err, n);
    else
        snprintf(err, n, "%s: read error", path);
    free(text);
    return st;
}

/* the lock file: an flock held while the state is open (released by the
 * kernel when the process dies, however it dies); it holds the pid of the
 * holder for the message a second daemon gives */
static int lock_fd = -1;

static int
lock_dir(const char *dir, char *err, size_t n)
{
    char path[512], pid[32] = "";
    ssize_t k;
    snprintf(path, sizeof(path), "%s/%s", dir, SCD_STATE_LOCK_FILE);
    if ((lock_fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0640)) < 0) {
        snprintf(err, n, "%s: cannot open the lock file: %s", path, strerror(errno));
        return -1;
    }
    if (flock(lock_fd, LOCK_EX | LOCK_NB) < 0) {
        int e = errno;
        if ((k = pread(lock_fd, pid, sizeof(pid) - 1, 0)) > 0)
            pid[k] = '\0';
        pid[strcspn(pid, "\n")] = '\0';
        close(lock_fd);
        lock_fd = -1;
        if (e != EWOULDBLOCK) {
            snprintf(err, n, "%s: cannot lock: %s", path, strerror(e));
            return -1;
        }
        snprintf(err, n, "%s is in use by another selfcald (pid %s, lock %s): not started",
                 dir, pid[0] ? pid : "unknown", path);
        return -2;
    }
    snprintf(pid, sizeof(pid), "%ld\n", (long)getpid());
    if (ftruncate(lock_fd, 0) < 0 || pwrite(lock_fd, pid, strlen(pid), 0) < 0)
        scd_log(LOG_WARNING, "state: %s: pid not recorded: %s", path, strerror(errno));
    return 0;
}

int
scd_state_init(const char *dir, char *err, size_t n)
{
    int st;
    scd_state_fini();  /* a second init replaces the first */
    memset(&S, 0, sizeof(S));
    snprintf(S.dir, sizeof(S.dir), "%s", dir);
    if ((st = lock_dir(dir, err, n)) < 0)
        return st;
    S.pass = calloc(SCD_STATE_MAX_PASSES, sizeof(*S.pass));
    S.corr = calloc(SCD_STATE_MAX_CORR, sizeof(*S.corr));
    if (!S.pass || !S.corr) {
        snprintf(err, n, "out of memory");
        scd_state_fini();
        return -1;
    }
    if (load_file(PASS_FILE, 1, err, n) < 0 || load_file(CORR_FILE, 0, err, n) < 0) {
        scd_state_fini();
        return -1;
    }
    return 0;
}

void
scd_state_fini(void)
{
    if (lock_fd >= 0)
        close(lock_fd); /* the lock goes with it */
    lock_fd = -1;
    free(S.pass);
    free(S.corr);
    S.pass = NULL;
    S.corr = NULL;
    S.n_pass = S.n_corr = 0;
}

int scd_state_n_passes(void) { return S.n_pass; }
int scd_state_n_corr(void) { return S.n_corr; }
const scd_pass_rec *scd_state_pass(int i) { return i >= 0 && i < S.n_pass ? &S.pass[i] : NULL; }
const scd_corr_rec *scd_state_corr(int i) { return i >= 0 && i < S.n_corr ? &S.corr[i] : NULL; }

static int
flush_one(int passes)
{
    char *text;
    size_t len;
    int st;
    const char *name = passes ? PASS_FILE : CORR_FILE;
    st = passes ? scd_state_format_passes(S.pass, S.n_pass, &text, &len)
                : scd_state_format_corr(S.corr, S.n_corr, &text, &len);
    if (st < 0)
        st = -ENOMEM;
    else {
        st = scd_state_write_atomic(S.dir, name, text, len);
        free(text);
    }
    if (st < 0) {
        int full = st == -ENOSPC || st == -EDQUOT || st == -EFBIG;
        scd_log_fault(full ? SCD_F_DISK_FULL : SCD_F_STATE, "state: %s/%s not written: %s "
                     "(kept in memory, retried)", S.dir, name, strerror(-st));
        return 1;
    }
    return 0;
}

static int
flush_dirty(void)
{
    if (S.dirty_pass)
        S.dirty_pass = flush_one(1);
    if (S.dirty_corr)
        S.dirty_corr = flush_one(0);
    return S.dirty_pass || S.dirty_corr;
}

int
scd_state_add_pass(scd_pass_rec *r)
{
    if (!S.pass)
        return -1;
    r->id = S.n_pass ? S.pass[S.n_pass - 1].id + 1 : 1;
    if (S.n_pass == SCD_STATE_MAX_PASSES) { /* oldest beyond the cap dropped */
        memmove(S.pass, S.pass + 1, (size_t)(S.n_pass - 1) * sizeof(*S.pass));
        S.n_pass--;
    }
    S.pass[S.n_pass++] = *r;
    S.dirty_pass = 1;
    return flush_dirty() ? 1 : 0;
}

int
scd_state_add_corr(scd_corr_rec *r)
{
    if (!S.corr)
        return -1;
    r->id = S.n_corr ? S.corr[S.n_corr - 1].id + 1 : 1;
    if (S.n_corr == SCD_STATE_MAX_CORR) {
        memmove(S.corr, S.corr + 1, (size_t)(S.n_corr - 1) * sizeof(*S.corr));
        S.n_corr--;
    }
    S.corr[S.n_corr++] = *r;
    S.dirty_corr = 1;
    return flush_dirty() ? 1 : 0;
}

int
scd_state_update_corr(const scd_corr_rec *r)
{
    int i;
    for (i = S.n_corr - 1; i >= 0; i--)
        if (S.corr[i].id == r->id) {
            S.corr[i] = *r;
            S.dirty_corr = 1;
            return flush_dirty() ? 1 : 0;
        }
    return -1;
}

int
scd_state_tick(void)
{
    return flush_dirty();
}

int
scd_state_dirty(void)
{
    return S.dirty_pass || S.dirty_corr;
}
