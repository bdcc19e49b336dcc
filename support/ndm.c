/*
 * ndm.c - CCSDS Orbit Data Messages, OEM and OPM in KVN (ndm.h).
 *
 * The layout written is CCSDS 502.0-B-2 (Orbit Data Messages, 2009),
 * version 2.0 of both messages: the header (CCSDS_xxx_VERS,
 * CREATION_DATE, ORIGINATOR), the metadata (OBJECT_NAME, OBJECT_ID,
 * CENTER_NAME, REF_FRAME, TIME_SYSTEM; an OEM's between META_START and
 * META_STOP, with START_TIME and STOP_TIME), then an OEM's ephemeris
 * lines "epoch x y z vx vy vz" and its COVARIANCE_START ... STOP block,
 * or an OPM's EPOCH, X ... Z_DOT and CX_X ... CZ_DOT_Z_DOT keywords.
 */
#include "ndm.h"
#include "textfile.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/parse.h"
#include "selfcal/status.h"

#define LINE_MAX_CHARS 512
#define MAX_STATES 1000000

/* the covariance keywords of an OPM, lower triangle by rows */
static const char *const cov_keys[21] = {
    "CX_X", "CY_X", "CY_Y", "CZ_X", "CZ_Y", "CZ_Z",
    "CX_DOT_X", "CX_DOT_Y", "CX_DOT_Z", "CX_DOT_X_DOT",
    "CY_DOT_X", "CY_DOT_Y", "CY_DOT_Z", "CY_DOT_X_DOT", "CY_DOT_Y_DOT",
    "CZ_DOT_X", "CZ_DOT_Y", "CZ_DOT_Z", "CZ_DOT_X_DOT", "CZ_DOT_Y_DOT", "CZ_DOT_Z_DOT"};
static const char *const sv_keys[6] = {"X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT"};

/* (i, j) of the k-th lower-triangle element by rows */
static void
tri(int k, int *i, int *j)
{
    int r = 0;
    while ((r + 1) * (r + 2) / 2 <= k)
        r++;
    *i = r;
    *j = k - r * (r + 1) / 2;
}

/* ------------------------------------------------------------------------ */
/* writing */

static int
epoch_text(const sc_leap_table *lt, sc_epoch t, char *buf, size_t n)
{
    size_t k;
    if (sc_time_to_iso(lt, t, 6, buf, n) < 0)
        return -1;
    k = strlen(buf);
    if (k && buf[k - 1] == 'Z')
        buf[k - 1] = '\0';
    return 0;
}

static const char *
frame_name(int frame)
{
    return frame == NDM_ITRF ? "ITRF2020" : "GCRF";
}

static void
write_cov_lines(FILE *f, const double c[6][6])
{
    int i, j;
    for (i = 0; i < 6; i++) {
        for (j = 0; j <= i; j++)
            fprintf(f, "%s%.16e", j ? " " : "", c[i][j] * 1e-6);
        fputc('\n', f);
    }
}

int
ndm_write(FILE *f, const ndm_orbit *o, const sc_leap_table *lt, sc_epoch creation, char *err,
          size_t n)
{
    char t[64], a[64], b[64];
    int i, k;
    if (!o || o->n < 1 || !o->t || !o->x || (o->kind != NDM_OEM && o->kind != NDM_OPM)) {
        snprintf(err, n, "no state to write");
        return -1;
    }
    for (i = 0; i < o->n; i++)
        for (k = 0; k < 6; k++)
            if (!isfinite(o->x[i][k])) {
                snprintf(err, n, "state %d is not finite", i + 1);
                return -1;
            }
    if (epoch_text(lt, creation, t, sizeof t) < 0 || epoch_text(lt, o->t[0], a, sizeof a) < 0 ||
        epoch_text(lt, o->t[o->n - 1], b, sizeof b) < 0) {
        snprintf(err, n, "an epoch cannot be written in UTC");
        return -1;
    }
    fprintf(f, "CCSDS_%s_VERS = 2.0\n", o->kind == NDM_OEM ? "OEM" : "OPM");
    if (o->comment && o->comment[0])
        fprintf(f, "COMMENT %s\n", o->comment);
    fprintf(f, "CREATION_DATE = %s\nORIGINATOR = %s\n", t,
            o->originator[0] ? o->originator : "SELFCAL");
    if (o->kind == NDM_OEM)
        fprintf(f, "\nMETA_START\n");
    fprintf(f, "OBJECT_NAME = %s\nOBJECT_ID = %s\nCENTER_NAME = EARTH\nREF_FRAME = %s\n"
            "TIME_SYSTEM = UTC\n", o->object_name[0] ? o->object_name : "UNKNOWN",
            o->object_id[0] ? o->object_id : "UNKNOWN", frame_name(o->frame));
    if (o->kind == NDM_OEM) {
        fprintf(f, "START_TIME = %s\nSTOP_TIME = %s\nMETA_STOP\n\n", a, b);
        for (i = 0; i < o->n; i++) {
            if (epoch_text(lt, o->t[i], t, sizeof t) < 0) {
                snprintf(err, n, "state %d: its epoch cannot be written in UTC", i + 1);
                return -1;
            }
            fprintf(f, "%s", t);
            for (k = 0; k < 6; k++)
                fprintf(f, " %.16e", o->x[i][k] * 1e-3);
            fputc('\n', f);
        }
        if (o->have_cov) {
            if (epoch_text(lt, o->cov_t, t, sizeof t) < 0) {
                snprintf(err, n, "the covariance's epoch cannot be written in UTC");
                return -1;
            }
            fprintf(f, "\nCOVARIANCE_START\nEPOCH = %s\nCOV_REF_FRAME = %s\n", t,
                    frame_name(o->frame));
            write_cov_lines(f, o->cov);
            fprintf(f, "COVARIANCE_STOP\n");
        }
    } else {
        fprintf(f, "\nEPOCH = %s\n", a);
        for (k = 0; k < 6; k++)
            fprintf(f, "%-5s = %.16e [km%s]\n", sv_keys[k], o->x[0][k] * 1e-3, k < 3 ? "" : "/s");
        if (o->have_cov && sc_time_diff(o->cov_t, o->t[0]) == 0.0) {
            fprintf(f, "\nCOV_REF_FRAME = %s\n", frame_name(o->frame));
            for (k = 0; k < 21; k++) {
                int r, c;
                tri(k, &r, &c);
                fprintf(f, "%-12s = %.16e\n", cov_keys[k], o->cov[r][c] * 1e-6);
            }
        }
    }
    if (ferror(f)) {
        snprintf(err, n, "write error: %s", strerror(errno));
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------------ */
/* reading */

enum { TS_UTC, TS_TAI, TS_GPS, TS_TT };

typedef struct {
    const char *name;
    const sc_leap_table *lt;
    int line;
    char *err;
    size_t n;
    int ts, ts_seen, cap;
    int in_meta, in_cov, cov_k, cov_epoch_seen, sv_seen, opm_cov_k;
    ndm_orbit *o;
} rd;

static int
bad(rd *r, const char *fmt, ...)
{
    char m[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    snprintf(r->err, r->n, "%s:%d: %s", r->name, r->line, m);
    return -1;
}

/* an epoch in the message's time system */
static int
epoch_of(rd *r, const char *s, sc_epoch *t)
{
    sc_civil c;
    char buf[64];
    size_t k = strlen(s);
    double dat;
    if (k >= sizeof buf)
        return bad(r, "epoch '%.40s...' too long", s);
    memcpy(buf, s, k + 1);
    /* the day-of-year form YYYY-DDDThh:mm:ss */
    if (k >= 8 && buf[4] == '-' && isdigit((unsigned char)buf[5]) &&
        isdigit((unsigned char)buf[6]) && isdigit((unsigned char)buf[7]) && buf[8] == 'T') {
        int y = atoi(buf), doy = atoi(buf + 5), m, d;
        double djm0, djm, fd;
        if (doy < 1 || doy > 366 || eraCal2jd(y, 1, 1, &djm0, &djm) != 0 ||
            eraJd2cal(djm0, djm + doy - 1, &y, &m, &d, &fd) != 0)
            return bad(r, "epoch '%s': not a date", s);
        snprintf(buf, sizeof buf, "%04d-%02d-%02d%s", y, m, d, s + 8);
    }
    if (!r->ts_seen)
        return bad(r, "an epoch before TIME_SYSTEM");
    if (sc_time_parse_iso(buf, &c) != SC_OK)
        return bad(r, "epoch '%s' is not YYYY-MM-DDThh:mm:ss[.f]", s);
    if (r->ts == TS_UTC) {
        if (sc_time_from_utc(r->lt, &c, t) < 0)
            return bad(r, "epoch '%s': not a UTC time (a second 60 on a day without a leap "
                       "second?)", s);
        return 0;
    }
    /* a uniform scale: the civil time as UTC, then its TAI - UTC taken off */
    if (sc_time_from_utc(r->lt, &c, t) < 0 || sc_time_dat(r->lt, c.year, c.month, c.day, &dat) < 0)
        return bad(r, "epoch '%s' out of range", s);
    *t = sc_time_add(*t, -dat + (r->ts == TS_GPS ? 19.0 : r->ts == TS_TT ? -32.184 : 0.0));
    return 0;
}

/* "KEY = VALUE [units]" -> key, value (units dropped); 0, or -1 not KVN */
static int
kvn(char *line, char **key, char **val)
{
    char *eq = strchr(line, '='), *e;
    if (!eq)
        return -1;
    *eq = '\0';
    for (e = eq; e > line && isspace((unsigned char)e[-1]); e--)
        e[-1] = '\0';
    *key = line;
    for (*val = eq + 1; isspace((unsigned char)**val); (*val)++)
        ;
    if ((e = strchr(*val, '[')))
        *e = '\0';
    for (e = *val + strlen(*val); e > *val && isspace((unsigned char)e[-1]); e--)
        e[-1] = '\0';
    return **key ? 0 : -1;
}

static int
number(rd *r, const char *key, const char *s, double *x)
{
    if (sc_parse_decimal_all(s, x) != SC_OK || !isfinite(*x))
        return bad(r, "%s: '%s' is not a number", key, s);
    return 0;
}

static int
grow(rd *r)
{
    ndm_orbit *o = r->o;
    int nc;
    sc_epoch *t;
    double (*x)[6];
    if (o->n < r->cap)
        return 0;
    if (o->n >= MAX_STATES)
        return bad(r, "more than %d states", MAX_STATES);
    nc = r->cap ? 2 * r->cap : 64;
    if (!(t = realloc(o->t, (size_t)nc * sizeof *t)))
        return bad(r, "out of memory");
    o->t = t;
    if (!(x = realloc(o->x, (size_t)nc * sizeof *x)))
        return bad(r, "out of memory");
    o->x = x;
    r->cap = nc;
    return 0;
}

static int
metadata(rd *r, const char *key, const char *val)
{
    ndm_orbit *o = r->o;
    if (!strcmp(key, "OBJECT_NAME"))
        snprintf(o->object_name, sizeof o->object_name, "%s", val);
    else if (!strcmp(key, "OBJECT_ID"))
        snprintf(o->object_id, sizeof o->object_id, "%s", val);
    else if (!strcmp(key, "ORIGINATOR"))
        snprintf(o->originator, sizeof o->originator, "%s", val);
    else if (!strcmp(key, "CENTER_NAME")) {
        if (strcmp(val, "EARTH"))
            return bad(r, "CENTER_NAME %s: only EARTH is read", val);
    } else if (!strcmp(key, "REF_FRAME") || !strcmp(key, "COV_REF_FRAME")) {
        int f = !strcmp(val, "GCRF") || !strcmp(val, "EME2000") ? NDM_GCRF
                : !strncmp(val, "ITRF", 4) ? NDM_ITRF : -1;
        if (f < 0)
            return bad(r, "%s %s: GCRF, EME2000 or ITRF expected", key, val);
        if (!strcmp(key, "COV_REF_FRAME") && f != o->frame)
            return bad(r, "COV_REF_FRAME %s differs from REF_FRAME", val);
        o->frame = f;
    } else if (!strcmp(key, "TIME_SYSTEM")) {
        r->ts = !strcmp(val, "UTC") ? TS_UTC : !strcmp(val, "TAI") ? TS_TAI
                : !strcmp(val, "GPS") ? TS_GPS : !strcmp(val, "TT") ? TS_TT : -1;
        if (r->ts < 0)
            return bad(r, "TIME_SYSTEM %s: UTC, TAI, GPS or TT expected", val);
        r->ts_seen = 1;
    } else {
        return 1; /* not metadata */
    }
    return 0;
}

/* one ephemeris line of an OEM: epoch x y z vx vy vz [ax ay az] (km, km/s) */
static int
oem_line(rd *r, char *line)
{
    ndm_orbit *o = r->o;
    char *tok[11], *p = line;
    int k = 0, i;
    while (k < 11 && (tok[k] = strtok(p, " \t"))) {
        p = NULL;
        k++;
    }
    if (k != 7 && k != 10)
        return bad(r, "an ephemeris line needs an epoch and 6 (or 9) numbers, not %d fields", k);
    if (grow(r) < 0 || epoch_of(r, tok[0], &o->t[o->n]) < 0)
        return -1;
    for (i = 0; i < 6; i++) {
        if (number(r, "state", tok[1 + i], &o->x[o->n][i]) < 0)
            return -1;
        o->x[o->n][i] *= 1e3;
    }
    if (o->n > 0 && !(sc_time_diff(o->t[o->n], o->t[o->n - 1]) > 0.0))
        return bad(r, "epoch %s not after the previous line's", tok[0]);
    o->n++;
    return 0;
}

static int
cov_line(rd *r, char *line)
{
    char *p = line, *t;
    double v;
    while ((t = strtok(p, " \t"))) {
        int i, j;
        p = NULL;
        if (r->cov_k >= 21)
            return bad(r, "more than 21 covariance values");
        if (number(r, "covariance", t, &v) < 0)
            return -1;
        tri(r->cov_k++, &i, &j);
        r->o->cov[i][j] = r->o->cov[j][i] = v * 1e6;
    }
    return 0;
}

static int
opm_key(rd *r, const char *key, const char *val)
{
    ndm_orbit *o = r->o;
    int k;
    if (!strcmp(key, "EPOCH")) {
        if (o->n)
            return bad(r, "a second EPOCH");
        if (grow(r) < 0 || epoch_of(r, val, &o->t[0]) < 0)
            return -1;
        o->n = 1;
        return 0;
    }
    for (k = 0; k < 6; k++)
        if (!strcmp(key, sv_keys[k])) {
            if (!o->n)
                return bad(r, "%s before EPOCH", key);
            if (number(r, key, val, &o->x[0][k]) < 0)
                return -1;
            o->x[0][k] *= 1e3;
            r->sv_seen |= 1 << k;
            return 0;
        }
    for (k = 0; k < 21; k++)
        if (!strcmp(key, cov_keys[k])) {
            int i, j;
            double v;
            if (number(r, key, val, &v) < 0)
                return -1;
            tri(k, &i, &j);
            o->cov[i][j] = o->cov[j][i] = v * 1e6;
            r->opm_cov_k |= 1 << k;
            return 0;
        }
    return 1;
}

static int
parse_line(rd *r, char *line)
{
    ndm_orbit *o = r->o;
    char *key, *val, buf[LINE_MAX_CHARS];
    int st;
    while (*line == ' ' || *line == '\t')
        line++;
    if (!*line || !strncmp(line, "COMMENT", 7))
        return 0;
    if (!o->kind) {
        snprintf(buf, sizeof buf, "%s", line);
        if (kvn(buf, &key, &val) < 0 ||
            (strcmp(key, "CCSDS_OEM_VERS") && strcmp(key, "CCSDS_OPM_VERS")))
            return bad(r, "not an OEM or OPM: the first keyword must be CCSDS_OEM_VERS or "
                       "CCSDS_OPM_VERS");
        if (strcmp(val, "1.0") && strcmp(val, "2.0") && strcmp(val, "3.0"))
            return bad(r, "%s = %s: versions 1.0, 2.0 and 3.0 are read", key, val);
        o->kind = key[7] == 'E' ? NDM_OEM : NDM_OPM;
        return 0;
    }
    if (o->kind == NDM_OPM && (!strcmp(line, "META_START") || !strcmp(line, "META_STOP")))
        return 0; /* not in 502.0-B-2's OPM, but some writers put them */
    if (o->kind == NDM_OEM) {
        if (!strcmp(line, "META_START")) {
            if (o->n)
                return bad(r, "a second segment: one segment is read");
            r->in_meta = 1;
            return 0;
        }
        if (!strcmp(line, "META_STOP"))
            return (r->in_meta = 0), 0;
        if (!strcmp(line, "COVARIANCE_START"))
            return (r->in_cov = 1), 0;
        if (!strcmp(line, "COVARIANCE_STOP")) {
            if (r->cov_k != 21)
                return bad(r, "covariance with %d of 21 values", r->cov_k);
            if (!r->cov_epoch_seen)
                return bad(r, "covariance without EPOCH");
            o->have_cov = 1;
            r->in_cov = 0;
            return 0;
        }
        if (r->in_cov && !strchr(line, '='))
            return cov_line(r, line);
        if (!r->in_meta && !r->in_cov && !strchr(line, '='))
            return oem_line(r, line);
    }
    snprintf(buf, sizeof buf, "%s", line);
    if (kvn(buf, &key, &val) < 0)
        return bad(r, "'%.40s' is not KEY = VALUE", line);
    if (o->kind == NDM_OEM && r->in_cov && !strcmp(key, "EPOCH")) {
        r->cov_epoch_seen = 1;
        return epoch_of(r, val, &o->cov_t);
    }
    if ((st = metadata(r, key, val)) <= 0)
        return st;
    if (o->kind == NDM_OPM && (st = opm_key(r, key, val)) <= 0)
        return st;
    return 0; /* other keywords (USEABLE_START_TIME, INTERPOLATION, the OPM's
                 Keplerian and spacecraft blocks ...): read and skipped */
}

int
ndm_parse(const char *text, const char *name, const sc_leap_table *lt, ndm_orbit *o,
          char *err, size_t n)
{
    rd r;
    const char *p = text;
    char line[LINE_MAX_CHARS];
    memset(o, 0, sizeof(*o));
    memset(&r, 0, sizeof r);
    r.name = name ? name : "NDM";
    r.lt = lt;
    r.err = err;
    r.n = n;
    r.o = o;
    if (!text)
        return bad(&r, "no text");
    while (*p) {
        size_t k = 0;
        r.line++;
        while (*p && *p != '\n') {
            if ((unsigned char)*p < 0x20 && *p != '\t' && *p != '\r') {
                bad(&r, "a control character in the line");
                goto fail;
            }
            if (k + 1 < sizeof line)
                line[k++] = *p;
            else {
                bad(&r, "line longer than %d characters", LINE_MAX_CHARS - 1);
                goto fail;
            }
            p++;
        }
        if (*p)
            p++;
        while (k && (line[k - 1] == '\r' || line[k - 1] == ' ' || line[k - 1] == '\t'))
            k--;
        line[k] = '\0';
        if (parse_line(&r, line) < 0)
            goto fail;
    }
    if (!o->kind) {
        bad(&r, "empty: no CCSDS_OEM_VERS or CCSDS_OPM_VERS");
        goto fail;
    }
    if (r.in_meta || r.in_cov) {
        bad(&r, "the file ends inside %s", r.in_meta ? "META_START" : "COVARIANCE_START");
        goto fail;
    }
    if (o->n == 0) {
        bad(&r, "no state vector");
        goto fail;
    }
    if (o->kind == NDM_OPM) {
        if (r.sv_seen != 0x3f) {
            bad(&r, "the state vector lacks one of X, Y, Z, X_DOT, Y_DOT, Z_DOT");
            goto fail;
        }
        if (r.opm_cov_k && r.opm_cov_k != (1 << 21) - 1) {
            bad(&r, "an incomplete covariance (of the 21 CX_X ... CZ_DOT_Z_DOT)");
            goto fail;
        }
        o->have_cov = r.opm_cov_k != 0;
        o->cov_t = o->t[0];
    }
    return 0;
fail:
    ndm_free(o);
    return -1;
}

int
ndm_load(const char *path, const sc_leap_table *lt, ndm_orbit *o, char *err, size_t n)
{
    char *buf;
    int st;
    memset(o, 0, sizeof(*o));
    if (!(buf = textfile_read(path, 256L << 20, NULL, err, n)))
        return -1;
    st = ndm_parse(buf, path, lt, o, err, n);
    free(buf);
    return st;
}

void
ndm_free(ndm_orbit *o)
{
    if (!o)
        return;
    free(o->t);
    free(o->x);
    o->t = NULL;
    o->x = NULL;
    o->n = 0;
}
