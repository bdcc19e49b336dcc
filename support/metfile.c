/*
 * metfile.c - surface meteorology series (metfile.h).
 */
#include "metfile.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "textfile.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

#define LINE_CHARS 256
#define MAX_RECORDS 10000000

static int
bad(char *err, size_t n, const char *name, int line, const char *fmt, ...)
{
    char m[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    snprintf(err, n, "%s:%d: %s", name, line, m);
    return -1;
}

/* the k-th comma-separated field of line (NUL-terminated in place) */
static int
fields(char *line, char *f[5])
{
    int k = 0;
    char *p = line;
    f[k++] = p;
    while ((p = strchr(p, ',')) && k < 5) {
        *p++ = '\0';
        f[k++] = p;
    }
    return p ? 6 : k;
}

static char *
trim(char *s)
{
    size_t k;
    while (*s == ' ' || *s == '\t')
        s++;
    k = strlen(s);
    while (k && (s[k - 1] == ' ' || s[k - 1] == '\t' || s[k - 1] == '\r'))
        s[--k] = '\0';
    return s;
}

int
metfile_parse(const char *text, const char *name, const sc_leap_table *lt, metfile *m,
              char *err, size_t n)
{
    const char *p = text;
    int line = 0, have_header = 0, cap = 0;
    memset(m, 0, sizeof(*m));
    if (!name)
        name = "met";
    while (p && *p) {
        char buf[LINE_CHARS], *f[5], *s;
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        sc_prep_met r;
        double v[3];
        int k, i;
        line++;
        if (len >= sizeof buf) {
            bad(err, n, name, line, "line longer than %d characters", LINE_CHARS - 1);
            goto fail;
        }
        memcpy(buf, p, len);
        buf[len] = '\0';
        p = nl ? nl + 1 : NULL;
        for (i = 0; buf[i]; i++)
            if ((unsigned char)buf[i] < 0x20 && buf[i] != '\t' && buf[i] != '\r') {
                bad(err, n, name, line, "a control character in the line");
                goto fail;
            }
        s = trim(buf);
        if (!*s || *s == '#')
            continue;
        if (!have_header) {
            if (strcmp(s, "utc,pressure_hpa,temperature_c,rh_percent")) {
                bad(err, n, name, line, "the header must be 'utc,pressure_hpa,temperature_c,"
                    "rh_percent', not '%.60s'", s);
                goto fail;
            }
            have_header = 1;
            continue;
        }
        if ((k = fields(s, f)) != 4) {
            bad(err, n, name, line, "%d fields, 4 expected (utc,pressure_hpa,temperature_c,"
                "rh_percent)", k > 5 ? 5 : k);
            goto fail;
        }
        if (sc_time_from_iso(lt, trim(f[0]), &r.t) < 0) {
            bad(err, n, name, line, "time '%.40s' is not an ISO-8601 UTC time", trim(f[0]));
            goto fail;
        }
        for (i = 0; i < 3; i++)
            if (sc_parse_decimal_all(trim(f[1 + i]), &v[i]) != SC_OK) {
                bad(err, n, name, line, "'%.40s' is not a number", trim(f[1 + i]));
                goto fail;
            }
        if (!(v[0] >= 100.0 && v[0] <= 1200.0)) {
            bad(err, n, name, line, "pressure %g hPa outside 100..1200", v[0]);
            goto fail;
        }
        if (!(v[1] >= -90.0 && v[1] <= 65.0)) {
            bad(err, n, name, line, "temperature %g degC outside -90..65", v[1]);
            goto fail;
        }
        if (!(v[2] >= 0.0 && v[2] <= 100.0)) {
            bad(err, n, name, line, "humidity %g %% outside 0..100", v[2]);
            goto fail;
        }
        if (m->n > 0 && !(sc_time_diff(r.t, m->rec[m->n - 1].t) > 0.0)) {
            bad(err, n, name, line, "time not after the previous record's");
            goto fail;
        }
        if (m->n == cap) {
            sc_prep_met *q;
            if (cap >= MAX_RECORDS) {
                bad(err, n, name, line, "more than %d records", MAX_RECORDS);
                goto fail;
            }
            cap = cap ? 2 * cap : 256;
            if (!(q = realloc(m->rec, (size_t)cap * sizeof *q))) {
                bad(err, n, name, line, "out of memory");
                goto fail;
            }
            m->rec = q;
        }
        r.pressure_hpa = v[0];
        r.temperature_k = v[1] + 273.15;
        r.rh_percent = v[2];
        m->rec[m->n++] = r;
    }
    if (m->n == 0) {
        bad(err, n, name, line, have_header ? "no record" : "no header line: not a met file");
        goto fail;
    }
    return 0;
fail:
    metfile_free(m);
    return -1;
}

int
metfile_load(const char *path, const sc_leap_table *lt, metfile *m, char *err, size_t n)
{
    char *buf;
    int st;
    memset(m, 0, sizeof(*m));
    if (!(buf = textfile_read(path, 256L << 20, NULL, err, n)))
        return -1;
    st = metfile_parse(buf, path, lt, m, err, n);
    free(buf);
    return st;
}

void
metfile_free(metfile *m)
{
    if (!m)
        return;
    free(m->rec);
    m->rec = NULL;
    m->n = 0;
}
