/*
 * scd_points.c - the campaign's per-pass normal points on disk and in
 * memory (scd_points.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_points.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scd_log.h"
#include "scd_state.h"

static struct {
    char dir[300];            /* state_dir/points */
    scd_points_pass pass[SCD_POINTS_MAX_PASSES];
    int n;
    int missing;
} Q;

static void
file_name(long id, char *buf, size_t n)
{
    snprintf(buf, n, "pass-%06ld.txt", id);
}

void
scd_points_free_pass(scd_points_pass *p)
{
    free(p->obs);
    free(p->sigma);
    free(p->refr_de);
    p->obs = NULL;
    p->sigma = NULL;
    p->refr_de = NULL;
    p->n = 0;
}

/* ---- text ---------------------------------------------------------------- */

int
scd_points_format(const scd_points_pass *p, char **text, size_t *len)
{
    char *buf = NULL;
    size_t sz = 0;
    FILE *f = open_memstream(&buf, &sz);
    long i;
    if (!f)
        return -1;
    fprintf(f, "# selfcald campaign points: one pass's normal points (tag TAI s,frac; "
            "range m, az rad, el rad, flags; sigmas)\n");
    fprintf(f, "pass id=%ld target=%d link_only=%d t0=%.17g,%.17g t1=%.17g,%.17g max_el=%.17g "
            "c=%.17g,%.17g,%.17g,%.17g n=%d", p->id, p->target, p->link_only,
            (double)p->t_start.s, p->t_start.f, (double)p->t_end.s, p->t_end.f, p->max_el_rad,
            p->c[0], p->c[1], p->c[2], p->c[3], p->n);
    if (p->refr_de)
        fprintf(f, " e0=%.17g", p->e0_rad);
    for (i = 0; i < SCD_PM_N && p->c[SC_WB_N + i] == 0; i++)
        ;
    if (i < SCD_PM_N)  /* optional: the unit's pointing terms in force */
        fprintf(f, " pm=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", p->c[4], p->c[5],
                p->c[6], p->c[7], p->c[8], p->c[9], p->c[10], p->c[11]);
    fputc('\n', f);
    for (i = 0; i < p->n; i++) {
        const sc_obs *o = &p->obs[i];
        fprintf(f, "p %.17g,%.17g %.17g,%.17g,%.17g %u %.17g,%.17g,%.17g", (double)o->t.s,
                o->t.f, o->range_m, o->az_rad, o->el_rad, o->flags, p->sigma[i][0],
                p->sigma[i][1], p->sigma[i][2]);
        if (p->refr_de)
            fprintf(f, " rd=%.17g,%.17g", p->refr_de[i][0], p->refr_de[i][1]);
        fputc('\n', f);
    }
    if (fclose(f) != 0) {
        free(buf);
        return -1;
    }
    {
        /* the end line over everything before it, as the state files */
        unsigned long crc = scd_state_crc32(buf, sz);
        char end[64];
        int m = snprintf(end, sizeof(end), "end %d %08lx\n", p->n + 1, crc);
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

static int
finite_all(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

int
scd_points_parse(const char *text, scd_points_pass *p, char *why, size_t n)
{
    const char *e = strstr(text, "\nend "), *s;
    unsigned long crc;
    long cnt, i;
    double t0[2], t1[2];
    char *q;
    memset(p, 0, sizeof(*p));
    if (!e) {
        snprintf(why, n, "no 'end N CRC' line: truncated");
        return -1;
    }
    errno = 0;
    cnt = strtol(e + 5, &q, 10);
    crc = *q == ' ' ? strtoul(q + 1, &q, 16) : 0;
    if (errno || *q != '\n' || q[1] != '\0' || scd_state_crc32(text, (size_t)(e + 1 - text)) != crc) {
        snprintf(why, n, "end line or checksum wrong: damaged");
        return -1;
    }
    if (!(s = strstr(text, "\npass id=")) ||
        sscanf(s + 1, "pass id=%ld target=%d link_only=%d t0=%lf,%lf t1=%lf,%lf max_el=%lf "
               "c=%lf,%lf,%lf,%lf n=%d", &p->id, &p->target, &p->link_only, &t0[0], &t0[1],
               &t1[0], &t1[1], &p->max_el_rad, &p->c[0], &p->c[1], &p->c[2], &p->c[3],
               &p->n) != 13 || p->n < 0 || p->n > 1000000 || cnt != p->n + 1 ||
        !finite_all(t0, 2) || !finite_all(t1, 2) || !finite_all(p->c, SC_WB_N) ||
        fabs(t0[0]) > 9e15 || fabs(t1[0]) > 9e15) {
        snprintf(why, n, "malformed pass line");
        p->n = 0;
        return -1;
    }
    p->t_start.s = (int64_t)t0[0];
    p->t_start.f = t0[1];
    p->t_end.s = (int64_t)t1[0];
    p->t_end.f = t1[1];
    {
        /* optional e0= on the pass line: the points carry rd= */
        const char *eol = strchr(s + 1, '\n'), *e0 = strstr(s + 1, " e0=");
        int have = e0 && eol && e0 < eol;
        const char *pm = strstr(s + 1, " pm=");
        double *pq = p->c + SC_WB_N;
        if (have && (sscanf(e0, " e0=%lf", &p->e0_rad) != 1 || !(fabs(p->e0_rad) < 0.1))) {
            snprintf(why, n, "malformed e0 on the pass line");
            p->n = 0;
            return -1;
        }
        if (pm && eol && pm < eol &&
            (sscanf(pm, " pm=%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &pq[0], &pq[1], &pq[2], &pq[3],
                    &pq[4], &pq[5], &pq[6], &pq[7]) != SCD_PM_N || !finite_all(pq, SCD_PM_N))) {
            snprintf(why, n, "malformed pm on the pass line");
            p->n = 0;
            return -1;
        }
        if (have && !(p->refr_de = calloc((size_t)p->n + 1, sizeof(*p->refr_de)))) {
            snprintf(why, n, "out of memory");
            p->n = 0;
            return -1;
        }
    }
    p->obs = calloc((size_t)p->n + 1, sizeof(*p->obs));
    p->sigma = calloc((size_t)p->n + 1, sizeof(*p->sigma));
    if (!p->obs || !p->sigma) {
        scd_points_free_pass(p);
        snprintf(why, n, "out of memory");
        return -1;
    }
    s = strchr(s + 1, '\n');
    for (i = 0; i < p->n; i++) {
        double t[2], v[3], sg[3];
        unsigned fl;
        int used = 0;
        if (!s || sscanf(s + 1, "p %lf,%lf %lf,%lf,%lf %u %lf,%lf,%lf%n", &t[0], &t[1], &v[0],
                         &v[1], &v[2], &fl, &sg[0], &sg[1], &sg[2], &used) != 9 ||
            !finite_all(t, 2) || !finite_all(v, 3) || !finite_all(sg, 3) ||
            fabs(t[0]) > 9e15 || sg[0] <= 0 || sg[1] <= 0 || sg[2] <= 0) {
            snprintf(why, n, "point %ld malformed", i + 1);
            scd_points_free_pass(p);
            return -1;
        }
        if (p->refr_de) {   /* " rd=dD/dE,dB/dE" */
            double *rd = p->refr_de[i];
            if (sscanf(s + 1 + used, " rd=%lf,%lf", &rd[0], &rd[1]) != 2 ||
                !(fabs(rd[0]) < 1e5 && fabs(rd[1]) < 1.0)) {
                snprintf(why, n, "point %ld: refraction derivatives malformed", i + 1);
                scd_points_free_pass(p);
                return -1;
            }
        }
        p->obs[i].t.s = (int64_t)t[0];
        p->obs[i].t.f = t[1];
        p->obs[i].range_m = v[0];
        p->obs[i].az_rad = v[1];
        p->obs[i].el_rad = v[2];
        p->obs[i].flags = fl;
        memcpy(p->sigma[i], sg, sizeof(sg));
        s = strchr(s + 1, '\n');
    }
    return 0;
}

/* ---- memory -------------------------------------------------------------- */

static int
keep_copy(const scd_points_pass *p)
{
    scd_points_pass *d;
    int k;
    if (Q.n >= SCD_POINTS_MAX_PASSES) {
        /* the oldest makes room (the span keeps far fewer) */
        scd_points_free_pass(&Q.pass[0]);
        memmove(Q.pass, Q.pass + 1, (size_t)(Q.n - 1) * sizeof(Q.pass[0]));
        Q.n--;
    }
    for (k = Q.n; k > 0 && Q.pass[k - 1].id > p->id; k--)
        ;
    if (k > 0 && Q.pass[k - 1].id == p->id) {  /* the same id again: replace */
        scd_points_free_pass(&Q.pass[k - 1]);
        k--;
    } else {
        memmove(Q.pass + k + 1, Q.pass + k, (size_t)(Q.n - k) * sizeof(Q.pass[0]));
        Q.n++;
    }
    d = &Q.pass[k];
    *d = *p;
    d->obs = malloc(((size_t)p->n + 1) * sizeof(*d->obs));
    d->sigma = malloc(((size_t)p->n + 1) * sizeof(*d->sigma));
    d->refr_de = p->refr_de ? malloc(((size_t)p->n + 1) * sizeof(*d->refr_de)) : NULL;
    if (!d->obs || !d->sigma || (p->refr_de && !d->refr_de)) {
        scd_points_free_pass(d);
        memmove(Q.pass + k, Q.pass + k + 1, (size_t)(Q.n - k - 1) * sizeof(Q.pass[0]));
        Q.n--;
        return -1;
    }
    memcpy(d->obs, p->obs, (size_t)p->n * sizeof(*d->obs));
    memcpy(d->sigma, p->sigma, (size_t)p->n * sizeof(*d->sigma));
    if (p->refr_de)
        memcpy(d->refr_de, p->refr_de, (size_t)p->n * sizeof(*d->refr_de));
    return 0;
}

int
scd_points_store(const scd_points_pass *p)
{
    char name[64], *text;
    size_t len;
    int st;
    if (keep_copy(p) < 0) {
        scd_log_fault(SCD_F_STATE, "points of pass %ld: out of memory", p->id);
        return -1;
    }
    file_name(p->id, name, sizeof(name));
    if (scd_points_format(p, &text, &len) < 0) {
        scd_log_fault(SCD_F_STATE, "points of pass %ld: out of memory", p->id);
        return -1;
    }
    st = scd_state_write_atomic(Q.dir, name, text, len);
    free(text);
    if (st < 0) {
        scd_log_fault(st == -ENOSPC || st == -EDQUOT || st == -EFBIG ? SCD_F_DISK_FULL
                      : SCD_F_STATE, "points of pass %ld: %s/%s not written: %s (kept in "
                      "memory for this run)", p->id, Q.dir, name, strerror(-st));
        return -1;
    }
    return 0;
}

void
scd_points_prune(sc_epoch t_now, double span_s, double keep_s)
{
    int k = 0, i;
    while (k < Q.n && sc_time_diff(t_now, Q.pass[k].t_end) > span_s)
        k++;
    for (i = 0; i < k; i++)
        scd_points_free_pass(&Q.pass[i]);
    if (k > 0) {
        memmove(Q.pass, Q.pass + k, (size_t)(Q.n - k) * sizeof(Q.pass[0]));
        Q.n -= k;
    }
    /* retention on disk: the files of records that ended keep_s ago */
    if (keep_s > 0)
        for (i = 0; i < scd_state_n_passes(); i++) {
            const scd_pass_rec *r = scd_state_pass(i);
            char name[64], path[400];
            if (!r->points || sc_time_diff(t_now, r->t_end) <= keep_s)
                continue;
            file_name(r->id, name, sizeof(name));
            snprintf(path, sizeof(path), "%s/%s", Q.dir, name);
            if (unlink(path) == 0)
                scd_log(LOG_INFO, "points of pass %ld removed (older than the retention)",
                        r->id);
        }
}

int scd_points_n(void) { return Q.n; }
const scd_points_pass *scd_points_get(int i) { return i >= 0 && i < Q.n ? &Q.pass[i] : NULL; }
int scd_points_missing(void) { return Q.missing; }

static char *
read_text(const char *path)
{
    FILE *f = fopen(path, "r");
    char *buf;
    long sz;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (sz = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0 ||
        !(buf = malloc((size_t)sz + 1))) {
        fclose(f);
        return NULL;
    }
    if (fread(buf, 1, (size_t)sz, f) != (size_t)sz) {
        fclose(f);
        free(buf);
        return NULL;
    }
    buf[sz] = '\0';
    fclose(f);
    return buf;
}

/* files named pass-N.txt for which no record N exists */
static void
remove_orphans(void)
{
    DIR *d = opendir(Q.dir);
    struct dirent *de;
    long last = scd_state_n_passes() ? scd_state_pass(scd_state_n_passes() - 1)->id : 0;
    if (!d)
        return;
    while ((de = readdir(d))) {
        long id;
        char tail[8], path[600];
        if (sscanf(de->d_name, "pass-%ld.%4s", &id, tail) != 2 || strcmp(tail, "txt") ||
            id <= last)
            continue;
        snprintf(path, sizeof(path), "%s/%s", Q.dir, de->d_name);
        if (unlink(path) == 0)
            scd_log(LOG_NOTICE, "points: %s removed: its pass was never recorded (stopped "
                    "between the two writes)", path);
    }
    closedir(d);
}

int
scd_points_init(const char *state_dir, double span_s, long also_id, char *err, size_t n)
{
    int i, np = scd_state_n_passes();
    sc_epoch last, also;
    int have_also = 0;
    memset(&Q, 0, sizeof(Q));
    if (snprintf(Q.dir, sizeof(Q.dir), "%s/%s", state_dir, SCD_POINTS_DIR) >= (int)sizeof(Q.dir)) {
        snprintf(err, n, "state directory name too long");
        return -1;
    }
    if (mkdir(Q.dir, 0750) < 0 && errno != EEXIST) {
        snprintf(err, n, "cannot create %s: %s", Q.dir, strerror(errno));
        return -1;
    }
    remove_orphans();
    if (np == 0)
        return 0;
    last = scd_state_pass(np - 1)->t_end;
    for (i = 0; i < np && also_id > 0; i++)
        if (scd_state_pass(i)->id == also_id) {
            also = scd_state_pass(i)->t_end;
            have_also = 1;
        }
    for (i = 0; i < np; i++) {
        const scd_pass_rec *r = scd_state_pass(i);
        char name[64], path[400], why[128] = "", *text;
        scd_points_pass p;
        double d_also = have_also ? sc_time_diff(also, r->t_end) : -1.0;
        if (!r->points || (sc_time_diff(last, r->t_end) > span_s &&
                           !(d_also >= 0.0 && d_also <= span_s)))
            continue;
        file_name(r->id, name, sizeof(name));
        snprintf(path, sizeof(path), "%s/%s", Q.dir, name);
        if (!(text = read_text(path))) {
            Q.missing++;
            scd_log_fault(SCD_F_STATE, "points of pass %ld: %s: %s: the campaign goes on "
                          "without it", r->id, path, strerror(errno));
            continue;
        }
        if (scd_points_parse(text, &p, why, sizeof(why)) < 0 || p.id != r->id) {
            Q.missing++;
            scd_log_fault(SCD_F_STATE, "points of pass %ld: %s: %s: the campaign goes on "
                          "without it", r->id, path, p.id != r->id && !why[0] ? "wrong pass id"
                          : why);
            scd_points_free_pass(&p);
            free(text);
            continue;
        }
        free(text);
        if (keep_copy(&p) < 0)
            Q.missing++;
        scd_points_free_pass(&p);
    }
    return 0;
}

void
scd_points_fini(void)
{
    int i;
    for (i = 0; i < Q.n; i++)
        scd_points_free_pass(&Q.pass[i]);
    Q.n = 0;
}
