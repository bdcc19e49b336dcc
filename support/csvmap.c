/*
 * csvmap.c - a station's own observation CSV through a column mapping.
 * See csvmap.h.
 */
#include "csvmap.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

#define MIL_RAD (SC_2PI / 6400.0)
#define GPS_TAI_S 19.0            /* TAI - GPS */
#define MAX_FIELDS 256

/* ---- the mapping ---------------------------------------------------------- */

static int
merr(char *err, size_t n, const char *fmt, ...)
{
    va_list ap;
    if (n) {
        va_start(ap, fmt);
        vsnprintf(err, n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static int
lower_eq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* "NAME[:UNIT]" or "#N[:UNIT]"; kind 0 time, 1 range, 2 angle */
static int
parse_col(csvmap_col *c, const char *key, const char *v, int kind, char *err, size_t n)
{
    char buf[OBSFILE_VALUE_MAX];
    char *unit;
    snprintf(buf, sizeof buf, "%s", v);
    unit = strchr(buf, ':');
    if (unit)
        *unit++ = '\0';
    memset(c, 0, sizeof(*c));
    c->given = 1;
    c->to_si = 1.0;
    if (buf[0] == '#') {
        char *e;
        long p;
        errno = 0;
        p = strtol(buf + 1, &e, 10);
        if (e == buf + 1 || *e || errno || p < 1 || p > MAX_FIELDS)
            return merr(err, n, "%s=%s: a position is #1..#%d", key, v, MAX_FIELDS);
        c->pos = (int)p;
    } else {
        if (!buf[0] || strlen(buf) >= sizeof(c->name))
            return merr(err, n, "%s=%s: a column name (1..%d characters) or #N", key, v,
                        (int)sizeof(c->name) - 1);
        snprintf(c->name, sizeof c->name, "%s", buf);
    }
    if (kind == 0) {
        if (unit)
            return merr(err, n, "%s=%s: the time takes no unit (time_format, scale)", key, v);
        return 0;
    }
    if (!unit)
        return merr(err, n, "%s=%s: give the unit, e.g. %s=%s:%s", key, v, key, buf,
                    kind == 1 ? "m" : "deg");
    if (kind == 1 && lower_eq(unit, "m"))
        c->to_si = 1.0;
    else if (kind == 1 && lower_eq(unit, "km"))
        c->to_si = 1000.0;
    else if (kind == 2 && lower_eq(unit, "deg"))
        c->to_si = SC_DEG_RAD;
    else if (kind == 2 && lower_eq(unit, "rad"))
        c->to_si = 1.0;
    else if (kind == 2 && lower_eq(unit, "mrad"))
        c->to_si = 1e-3;
    else if (kind == 2 && lower_eq(unit, "mil"))
        c->to_si = MIL_RAD;
    else
        return merr(err, n, "%s=%s: unit '%s' is not %s", key, v, unit,
                    kind == 1 ? "m or km" : "deg, rad, mil or mrad");
    return 0;
}

static int
days_in(int y, int m)
{
    static const int d[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    return m == 2 && ((y % 4 == 0 && y % 100 != 0) || y % 400 == 0) ? 29 : d[m - 1];
}

static int
setting(csvmap *m, const char *key, const char *v, char *err, size_t n)
{
    if (!strcmp(key, "time"))
        return parse_col(&m->time, key, v, 0, err, n);
    if (!strcmp(key, "range"))
        return parse_col(&m->range, key, v, 1, err, n);
    if (!strcmp(key, "az"))
        return parse_col(&m->az, key, v, 2, err, n);
    if (!strcmp(key, "el"))
        return parse_col(&m->el, key, v, 2, err, n);
    if (!strcmp(key, "time_format")) {
        if (lower_eq(v, "iso"))
            m->time_format = CSVMAP_ISO;
        else if (lower_eq(v, "sod"))
            m->time_format = CSVMAP_SOD;
        else
            return merr(err, n, "time_format=%s: iso or sod", v);
        return 0;
    }
    if (!strcmp(key, "scale")) {
        if (lower_eq(v, "utc"))
            m->scale = CSVMAP_UTC;
        else if (lower_eq(v, "tai"))
            m->scale = CSVMAP_TAI;
        else if (lower_eq(v, "gps"))
            m->scale = CSVMAP_GPS;
        else
            return merr(err, n, "scale=%s: utc, tai or gps", v);
        return 0;
    }
    if (!strcmp(key, "date")) {
        int y, mo, d, k;
        if (strlen(v) != 10 || sscanf(v, "%4d-%2d-%2d%n", &y, &mo, &d, &k) != 3 || k != 10 ||
            v[4] != '-' || v[7] != '-' || y < OBSFILE_YEAR_MIN || y > OBSFILE_YEAR_MAX ||
            mo < 1 || mo > 12 || d < 1 || d > days_in(y, mo))
            return merr(err, n, "date=%s: YYYY-MM-DD, a real day in %d..%d", v,
                        OBSFILE_YEAR_MIN, OBSFILE_YEAR_MAX);
        m->year = y, m->month = mo, m->day = d;
        m->have_date = 1;
        return 0;
    }
    if (!strcmp(key, "delim")) {
        if (lower_eq(v, "comma") || !strcmp(v, ","))
            m->delim = ',';
        else if (lower_eq(v, "semicolon"))
            m->delim = ';';
        else if (lower_eq(v, "tab"))
            m->delim = '\t';
        else if (lower_eq(v, "space"))
            m->delim = ' ';
        else
            return merr(err, n, "delim=%s: comma, semicolon, tab or space", v);
        return 0;
    }
    if (!strcmp(key, "header")) {
        if (lower_eq(v, "yes"))
            m->header = 1;
        else if (lower_eq(v, "no"))
            m->header = 0;
        else
            return merr(err, n, "header=%s: yes or no", v);
        return 0;
    }
    if (!strcmp(key, "comment")) {
        if (lower_eq(v, "none"))
            m->comment = 0;
        else if (strlen(v) == 1 && ispunct((unsigned char)v[0]) && v[0] != '=' && v[0] != ';')
            m->comment = v[0];
        else
            return merr(err, n, "comment=%s: one punctuation character, or none", v);
        return 0;
    }
    return merr(err, n, "'%s': not a mapping key (time, range, az, el, time_format, date, "
                "scale, delim, header, comment)", key);
}

int
csvmap_parse(csvmap *m, const char *spec, char *err, size_t n)
{
    const char *p = spec;
    memset(m, 0, sizeof(*m));
    m->delim = ',';
    m->header = 1;
    m->comment = '#';
    if (!spec)
        return merr(err, n, "no mapping");
    while (*p) {
        char tok[OBSFILE_VALUE_MAX], *eq;
        size_t k = 0;
        if (isspace((unsigned char)*p) || *p == ';') {
            p++;
            continue;
        }
        if (*p == '#') {
            while (*p && *p != '\n')
                p++;
            continue;
        }
        while (*p && !isspace((unsigned char)*p) && *p != ';') {
            if (k + 1 >= sizeof tok)
                return merr(err, n, "a setting longer than %d characters", (int)sizeof tok - 1);
            tok[k++] = *p++;
        }
        tok[k] = '\0';
        if (!(eq = strchr(tok, '=')) || eq == tok || !eq[1])
            return merr(err, n, "'%s': expected KEY=VALUE", tok);
        *eq = '\0';
        if (setting(m, tok, eq + 1, err, n) < 0)
            return -1;
    }
    if (!m->time.given || !m->range.given || !m->az.given || !m->el.given)
        return merr(err, n, "the mapping needs time, range, az and el (missing: %s%s%s%s)",
                    m->time.given ? "" : "time ", m->range.given ? "" : "range ",
                    m->az.given ? "" : "az ", m->el.given ? "" : "el");
    if (m->time_format == CSVMAP_SOD && !m->have_date)
        return merr(err, n, "time_format=sod needs date=YYYY-MM-DD (the day of second 0)");
    if (!m->header && (!m->time.pos || !m->range.pos || !m->az.pos || !m->el.pos))
        return merr(err, n, "header=no: every column by position (#N)");
    return 0;
}

static char *
slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *b = NULL;
    size_t cap = 0, n = 0;
    if (!f)
        return NULL;
    for (;;) {
        size_t r;
        if (n + 4096 + 1 > cap) {
            char *nb = realloc(b, cap = 2 * cap + 8192);
            if (!nb) {
                free(b);
                fclose(f);
                errno = ENOMEM;
                return NULL;
            }
            b = nb;
        }
        r = fread(b + n, 1, cap - n - 1, f);
        n += r;
        if (r == 0)
            break;
    }
    if (ferror(f)) {
        free(b);
        fclose(f);
        return NULL;
    }
    fclose(f);
    b[n] = '\0';
    *len = n;
    return b;
}

int
csvmap_load(csvmap *m, const char *arg, char *err, size_t n)
{
    char *text;
    size_t len = 0;
    int st;
    if (!arg || arg[0] != '@')
        return csvmap_parse(m, arg, err, n);
    if (!(text = slurp(arg + 1, &len)))
        return merr(err, n, "%s: %s", arg + 1, strerror(errno));
    if (strlen(text) != len) {
        free(text);
        return merr(err, n, "%s: a NUL byte: not a mapping file", arg + 1);
    }
    st = csvmap_parse(m, text, err, n);
    if (st < 0 && n) {
        char tmp[OBSFILE_MSG_MAX];
        snprintf(tmp, sizeof tmp, "%.200s: %.500s", arg + 1, err);
        snprintf(err, n, "%s", tmp);
    }
    free(text);
    return st;
}

/* ---- reading ------------------------------------------------------------------ */

typedef struct {
    const csvmap *m;
    const char *name;
    const sc_leap_table *lt;
    obsfile_data *d;
    obsfile_error *err;
    int line;
    int pos[4];                   /* time, range, az, el: 0-based field */
    int need;                     /* fields a line must have */
    /* seconds of day: the day and its start */
    int y, mo, dd;
    sc_epoch day0;
    double last_sod;
    int have_sod;
} reader;

static int
fail(reader *r, obsfile_errkind kind, const char *fmt, ...)
{
    char what[OBSFILE_MSG_MAX / 2];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    r->err->kind = kind;
    r->err->line = r->line;
    if (r->line > 0)
        snprintf(r->err->msg, sizeof r->err->msg, "%.300s:%d: %s", r->name, r->line, what);
    else
        snprintf(r->err->msg, sizeof r->err->msg, "%.300s: %s", r->name, what);
    return -1;
}

/* split a line into fields (in place): trimmed, surrounding quotes off */
static int
split(char *s, char delim, char **f, int max)
{
    int n = 0, i;
    if (delim == ' ') {
        while (*s) {
            while (*s == ' ' || *s == '\t')
                s++;
            if (!*s)
                break;
            if (n == max)
                return -1;
            f[n++] = s;
            while (*s && *s != ' ' && *s != '\t')
                s++;
            if (*s)
                *s++ = '\0';
        }
    } else {
        for (;;) {
            char *e = strchr(s, delim);
            if (n == max)
                return -1;
            f[n++] = s;
            if (!e)
                break;
            *e = '\0';
            s = e + 1;
        }
    }
    for (i = 0; i < n; i++) {
        char *a = f[i], *b;
        while (*a == ' ' || *a == '\t')
            a++;
        b = a + strlen(a);
        while (b > a && (b[-1] == ' ' || b[-1] == '\t'))
            *--b = '\0';
        if (b - a >= 2 && a[0] == '"' && b[-1] == '"') {
            b[-1] = '\0';
            a++;
        }
        f[i] = a;
    }
    return n;
}

/* an epoch from a calendar time in the mapping's scale; 1 = past the
 * leap table */
static int
civil_epoch(reader *r, const sc_civil *c, sc_epoch *t)
{
    int st;
    if (r->m->scale == CSVMAP_UTC) {
        st = sc_time_from_utc(r->lt, c, t);
    } else {
        /* a calendar reading in TAI: as if UTC, less that day's TAI - UTC
         * (no second 60: TAI and GPS time have no leap seconds) */
        double dat;
        if (c->second >= 60.0)
            return SC_EINVAL;
        st = sc_time_from_utc(r->lt, c, t);
        if (st >= 0)
            st = sc_time_dat(r->lt, c->year, c->month, c->day, &dat);
        if (st < 0)
            return st;
        *t = sc_time_add(*t, -dat + (r->m->scale == CSVMAP_GPS ? GPS_TAI_S : 0.0));
        st = 0;       /* no leap second enters */
    }
    return st < 0 ? st : st == SC_WARN_LEAP_STALE ? 1 : 0;
}

static int
day_start(reader *r)
{
    sc_civil c;
    int st;
    memset(&c, 0, sizeof c);
    c.year = r->y, c.month = r->mo, c.day = r->dd;
    st = civil_epoch(r, &c, &r->day0);
    if (st < 0)
        return fail(r, OBSFILE_E_TIME, "the day %04d-%02d-%02d cannot be converted (%s)", r->y,
                    r->mo, r->dd, sc_strerror(st));
    return st;
}

static int
parse_time(reader *r, const char *s, sc_epoch *t, int *stale)
{
    int st;
    if (r->m->time_format == CSVMAP_ISO) {
        char iso[80];
        sc_civil c;
        size_t n = strlen(s);
        if (n == 0 || n > 60)
            return fail(r, OBSFILE_E_TIME, "time '%s' is not ISO-8601 "
                        "(YYYY-MM-DDThh:mm:ss[.f][Z])", s);
        snprintf(iso, sizeof iso, "%s%s", s, s[n - 1] == 'Z' ? "" : "Z");
        if (sc_time_parse_iso(iso, &c) < 0)
            return fail(r, OBSFILE_E_TIME, "time '%s' is not ISO-8601 "
                        "(YYYY-MM-DDThh:mm:ss[.f][Z])", s);
        if (c.year < OBSFILE_YEAR_MIN || c.year > OBSFILE_YEAR_MAX)
            return fail(r, OBSFILE_E_TIME, "time '%s': year outside %d..%d", s,
                        OBSFILE_YEAR_MIN, OBSFILE_YEAR_MAX);
        if ((st = civil_epoch(r, &c, t)) < 0)
            return fail(r, OBSFILE_E_TIME, "time '%s': not a valid instant in %s (%s)", s,
                        r->m->scale == CSVMAP_UTC ? "UTC" : r->m->scale == CSVMAP_TAI ? "TAI"
                                                                                 : "GPS time",
                        sc_strerror(st));
        *stale = st;
        return 0;
    } else {
        double sod;
        if (sc_parse_decimal_all(s, &sod) != SC_OK || !isfinite(sod))
            return fail(r, OBSFILE_E_TIME, "time '%s' is not a number of seconds of day", s);
        if (!(sod >= 0.0 && sod < 2.0 * 86400.0))
            return fail(r, OBSFILE_E_TIME, "time %s s: outside 0..172800 s of the day", s);
        if (r->have_sod && sod < r->last_sod - 43200.0) {
            /* the next day: a pass over midnight */
            if (++r->dd > days_in(r->y, r->mo)) {
                r->dd = 1;
                if (++r->mo > 12)
                    r->mo = 1, r->y++;
            }
            if (r->y > OBSFILE_YEAR_MAX)
                return fail(r, OBSFILE_E_TIME, "past the year %d", OBSFILE_YEAR_MAX);
            if ((st = day_start(r)) < 0)
                return -1;
        }
        r->have_sod = 1;
        r->last_sod = sod;
        *t = sc_time_add(r->day0, sod);
        *stale = 0;
        if (r->m->scale == CSVMAP_UTC && r->lt && r->lt->expiry_mjd > 0) {
            /* a tag past the table's expiry, as sc_time_from_utc says */
            sc_civil c;
            if (sc_time_to_utc(r->lt, *t, &c) >= 0) {
                sc_epoch t2;
                *stale = sc_time_from_utc(r->lt, &c, &t2) == SC_WARN_LEAP_STALE;
            }
        }
        return 0;
    }
}

static int
number(reader *r, const char *what, const char *s, double *v)
{
    int st = sc_parse_decimal_all(s, v);
    if (st == SC_EDOMAIN)
        return fail(r, OBSFILE_E_NONFINITE, "%s '%s' overflows", what, s);
    if (st != SC_OK)
        return fail(r, OBSFILE_E_NUMBER, "%s '%s' is not a number", what, s);
    return 0;
}

static int
grow(reader *r)
{
    obsfile_data *d = r->d;
    if (d->n < d->cap)
        return 0;
    {
        size_t nc = d->cap ? 2 * d->cap : 1024;
        sc_obs *no = realloc(d->obs, nc * sizeof(*no));
        if (!no)
            return fail(r, OBSFILE_E_NOMEM, "out of memory");
        d->obs = no;
        d->cap = nc;
    }
    return 0;
}

static int
header_line(reader *r, char *line)
{
    char *f[MAX_FIELDS];
    const csvmap_col *c[4] = {&r->m->time, &r->m->range, &r->m->az, &r->m->el};
    int n = split(line, r->m->delim, f, MAX_FIELDS), i, k;
    if (n < 0)
        return fail(r, OBSFILE_E_HEADER, "more than %d columns", MAX_FIELDS);
    for (k = 0; k < 4; k++) {
        if (c[k]->pos) {
            if (c[k]->pos > n)
                return fail(r, OBSFILE_E_HEADER, "column #%d mapped, the header has %d",
                            c[k]->pos, n);
            r->pos[k] = c[k]->pos - 1;
            continue;
        }
        for (i = 0; i < n && !lower_eq(f[i], c[k]->name); i++)
            ;
        if (i == n)
            return fail(r, OBSFILE_E_HEADER, "no column '%s' in the header (mapped as %s)",
                        c[k]->name, k == 0 ? "time" : k == 1 ? "range" : k == 2 ? "az" : "el");
        r->pos[k] = i;
    }
    for (i = 0; i < n && i < OBSFILE_MAX_COLUMNS; i++)
        snprintf(r->d->meta.column[i], OBSFILE_KEY_MAX, "%s", f[i]);
    r->d->meta.n_columns = n < OBSFILE_MAX_COLUMNS ? n : OBSFILE_MAX_COLUMNS;
    return 0;
}

static int
data_line(reader *r, char *line)
{
    char *f[MAX_FIELDS];
    int n = split(line, r->m->delim, f, MAX_FIELDS), stale = 0, k;
    double v[3];
    sc_obs o;
    static const char *const what[3] = {"range", "az", "el"};
    const csvmap_col *c[3] = {&r->m->range, &r->m->az, &r->m->el};
    if (n < 0)
        return fail(r, OBSFILE_E_FIELDS, "more than %d fields", MAX_FIELDS);
    if (n < r->need)
        return fail(r, OBSFILE_E_FIELDS, "%d field(s), the mapping reads field %d", n, r->need);
    memset(&o, 0, sizeof o);
    if (!f[r->pos[0]][0])
        return fail(r, OBSFILE_E_FIELDS, "empty time field");
    if (parse_time(r, f[r->pos[0]], &o.t, &stale) < 0)
        return -1;
    for (k = 0; k < 3; k++) {
        if (!f[r->pos[k + 1]][0])
            return fail(r, OBSFILE_E_FIELDS, "empty %s field", what[k]);
        if (number(r, what[k], f[r->pos[k + 1]], &v[k]) < 0)
            return -1;
        v[k] *= c[k]->to_si;
        if (!isfinite(v[k]))
            return fail(r, OBSFILE_E_NONFINITE, "%s '%s' is not finite", what[k],
                        f[r->pos[k + 1]]);
    }
    if (!(v[0] > 0.0 && v[0] <= OBSFILE_RANGE_MAX_M))
        return fail(r, OBSFILE_E_RANGE, "range %.17g m outside (0, %.0f]", v[0],
                    OBSFILE_RANGE_MAX_M);
    if (!(fabs(v[2]) <= 0.5 * SC_PI))
        return fail(r, OBSFILE_E_ANGLE, "elevation %.17g deg outside [-90, 90]",
                    v[2] / SC_DEG_RAD);
    if (r->d->n > 0 && !(sc_time_diff(o.t, r->d->obs[r->d->n - 1].t) > 0.0))
        return fail(r, OBSFILE_E_ORDER, "time '%s' is not after the previous line's",
                    f[r->pos[0]]);
    o.range_m = v[0];
    o.az_rad = sc_wrap_2pi(v[1]);
    o.el_rad = v[2];
    if (grow(r) < 0)
        return -1;
    r->d->obs[r->d->n++] = o;
    if (stale)
        r->d->n_leap_stale++;
    return 0;
}

int
csvmap_read_text(const csvmap *m, const char *text, const char *name,
                 const sc_leap_table *lt, obsfile_data *d, obsfile_error *err)
{
    reader r;
    const char *p = text;
    int k, have_header;
    memset(&r, 0, sizeof r);
    r.m = m;
    r.name = name ? name : "(text)";
    r.lt = lt;
    r.d = d;
    r.err = err;
    memset(err, 0, sizeof(*err));
    obsfile_data_init(d);
    if (!m || !text)
        return fail(&r, OBSFILE_E_IO, "no mapping or no text");
    have_header = !m->header;
    if (!m->header) {
        r.pos[0] = m->time.pos - 1;
        r.pos[1] = m->range.pos - 1;
        r.pos[2] = m->az.pos - 1;
        r.pos[3] = m->el.pos - 1;
    }
    if (m->time_format == CSVMAP_SOD) {
        r.y = m->year, r.mo = m->month, r.dd = m->day;
        if (day_start(&r) < 0)
            goto bad;
    }
    if (!strncmp(p, "\xef\xbb\xbf", 3))
        p += 3;                   /* a UTF-8 byte-order mark */
    while (*p) {
        char line[OBSFILE_LINE_MAX + 2];
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        const char *q;
        r.line++;
        if (len > OBSFILE_LINE_MAX) {
            fail(&r, OBSFILE_E_MALFORMED, "line longer than %d characters", OBSFILE_LINE_MAX);
            goto bad;
        }
        memcpy(line, p, len);
        line[len] = '\0';
        p = e ? e + 1 : p + len;
        if (len && line[len - 1] == '\r')
            line[--len] = '\0';
        for (q = line; *q == ' ' || *q == '\t'; q++)
            ;
        if (!*q || (m->comment && *q == m->comment))
            continue;
        for (q = line; *q; q++)
            if ((unsigned char)*q < 0x20 && *q != '\t') {
                fail(&r, OBSFILE_E_MALFORMED, "control character 0x%02x",
                     (unsigned)(unsigned char)*q);
                goto bad;
            }
        if (!have_header) {
            if (header_line(&r, line) < 0)
                goto bad;
            have_header = 1;
            continue;
        }
        if (!r.need)
            for (k = 0; k < 4; k++)
                if (r.pos[k] + 1 > r.need)
                    r.need = r.pos[k] + 1;
        if (data_line(&r, line) < 0)
            goto bad;
    }
    if (d->n == 0) {
        r.line = 0;
        fail(&r, OBSFILE_E_EMPTY, have_header && m->header ? "no observation after the header"
                                                          : "no observation");
        goto bad;
    }
    {
        obsfile_meta *mt = &d->meta;
        snprintf(mt->e[0].key, OBSFILE_KEY_MAX, "format");
        snprintf(mt->e[0].value, OBSFILE_VALUE_MAX, "station-csv");
        mt->e[0].line = 0;
        mt->n = 1;
        if (mt->n_columns < 4) {
            /* header=no: the mapped columns */
            static const char *const nm[4] = {"utc", "range_m", "az_deg", "el_deg"};
            for (k = 0; k < 4; k++)
                snprintf(mt->column[k], OBSFILE_KEY_MAX, "%s", nm[k]);
            mt->n_columns = 4;
        }
    }
    return d->n_leap_stale > 0 ? 1 : 0;
bad:
    obsfile_free(d);
    obsfile_data_init(d);
    return -1;
}

int
csvmap_read(const csvmap *m, const char *path, const sc_leap_table *lt, obsfile_data *d,
            obsfile_error *err)
{
    size_t len = 0;
    char *text = slurp(path, &len);
    int st;
    memset(err, 0, sizeof(*err));
    obsfile_data_init(d);
    if (!text) {
        err->kind = OBSFILE_E_IO;
        snprintf(err->msg, sizeof err->msg, "%s: %s", path, strerror(errno));
        return -1;
    }
    if (strlen(text) != len) {
        size_t at = strlen(text);
        int line = 1;
        size_t i;
        for (i = 0; i < at; i++)
            line += text[i] == '\n';
        free(text);
        err->kind = OBSFILE_E_MALFORMED;
        err->line = line;
        snprintf(err->msg, sizeof err->msg, "%s:%d: a NUL byte: not a text file", path, line);
        return -1;
    }
    st = csvmap_read_text(m, text, path, lt, d, err);
    free(text);
    return st;
}
