/*
 * obsfile.c - the plain observation CSV: strict reader, checked writer.
 * Format: docs/obs-format.md.  See obsfile.h.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "obsfile.h"
#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/status.h"
#include "selfcal/parse.h"

static const char *const header_cols[4] = {"utc", "range_m", "az_deg", "el_deg"};

const char *
obsfile_errkind_name(obsfile_errkind k)
{
    static const char *const names[] = {
        "ok", "I/O error", "out of memory", "bad header", "malformed line",
        "wrong field count", "bad time tag", "not a number", "not finite",
        "time not increasing", "angle out of range", "range out of bounds",
        "no observations", "bad metadata"};
    return (unsigned)k < sizeof names / sizeof names[0] ? names[k] : "unknown";
}

void
obsfile_data_init(obsfile_data *d)
{
    memset(d, 0, sizeof *d);
}

void
obsfile_free(obsfile_data *d)
{
    free(d->obs);
    free(d->met);
    obsfile_data_init(d);
}

void
obsfile_meta_init(obsfile_meta *m)
{
    memset(m, 0, sizeof *m);
}

static int
key_char(int ch)
{
    return isalnum(ch) || ch == '_' || ch == '.' || ch == '-';
}

/* a valid key: [A-Za-z0-9_.-]+, shorter than OBSFILE_KEY_MAX */
static int
valid_key(const char *k, size_t len)
{
    size_t i;
    if (len == 0 || len >= OBSFILE_KEY_MAX)
        return 0;
    for (i = 0; i < len; i++)
        if (!key_char((unsigned char)k[i]))
            return 0;
    return 1;
}

static int
meta_store(obsfile_meta *m, const char *key, size_t klen, const char *val, int line)
{
    size_t i, vlen = strlen(val);
    if (m->n >= OBSFILE_MAX_META || !valid_key(key, klen) || vlen >= OBSFILE_VALUE_MAX)
        return -1;
    memcpy(m->e[m->n].key, key, klen);
    m->e[m->n].key[klen] = '\0';
    for (i = 0; i < vlen; i++) /* one line per entry in the file */
        m->e[m->n].value[i] = (val[i] == '\n' || val[i] == '\r') ? ' ' : val[i];
    m->e[m->n].value[vlen] = '\0';
    m->e[m->n].line = line;
    m->n++;
    return 0;
}

int
obsfile_meta_add(obsfile_meta *m, const char *key, const char *fmt, ...)
{
    char val[OBSFILE_VALUE_MAX];
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(val, sizeof val, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof val)
        return -1;
    return meta_store(m, key, strlen(key), val, 0);
}

const char *
obsfile_meta_get(const obsfile_meta *m, const char *key)
{
    int i;
    for (i = 0; i < m->n; i++)
        if (strcmp(m->e[i].key, key) == 0)
            return m->e[i].value;
    return NULL;
}

int
obsfile_meta_number(const obsfile_meta *m, const char *key, const char *field, double *x)
{
    const char *v = obsfile_meta_get(m, key), *p;
    size_t fl = strlen(field);
    const char *end;
    double y;
    if (!v)
        return -1;
    for (p = v; (p = strstr(p, field)) != NULL; p += fl) {
        /* a whole word: start of value or after a blank, then '=' */
        if ((p != v && !isspace((unsigned char)p[-1])) || p[fl] != '=')
            continue;
        if (sc_parse_decimal(p + fl + 1, &end, &y) != SC_OK
            || (*end && !isspace((unsigned char)*end)))
            return -1; /* decimal notation only (selfcal/parse.h) */
        *x = y;
        return 0;
    }
    return -1;
}

void
obsfile_format_double(double x, char *buf, size_t n)
{
    int prec;
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            return;
    }
}

int
obsfile_year_ok(const char *iso, int *year)
{
    int i, y = 0;
    for (i = 0; i < 4; i++) {
        if (!isdigit((unsigned char)iso[i])) {
            *year = -1;
            return 0;
        }
        y = 10 * y + (iso[i] - '0');
    }
    *year = iso[4] == '-' ? y : -1;
    return *year >= OBSFILE_YEAR_MIN && *year <= OBSFILE_YEAR_MAX;
}

/* ------------------------------------------------------------------------ */
/* reader */

typedef struct {
    const char *name;
    const sc_leap_table *lt;
    obsfile_data *d;
    obsfile_error *err;
    int lineno;
    int have_header;
    int blank_line;          /* a pending empty line after the header */
    sc_epoch prev;
    int prev_line;
} parser;

static int
fail(parser *p, obsfile_errkind kind, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int
fail(parser *p, obsfile_errkind kind, int line, const char *fmt, ...)
{
    char what[OBSFILE_MSG_MAX - 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    p->err->kind = kind;
    p->err->line = line;
    if (line > 0)
        snprintf(p->err->msg, sizeof p->err->msg, "%s:%d: %s", p->name, line, what);
    else
        snprintf(p->err->msg, sizeof p->err->msg, "%s: %s", p->name, what);
    return -1;
}

static char *
trim(char *s)
{
    char *e;
    while (*s == ' ' || *s == '\t')
        s++;
    e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t'))
        *--e = '\0';
    return s;
}

/* split s at ',' in place; returns the number of fields (up to max + 1,
 * so that "too many" is seen) */
static int
split_fields(char *s, char **f, int max)
{
    int n = 0;
    for (;;) {
        char *c = strchr(s, ',');
        if (n <= max)
            f[n] = s;
        n++;
        if (!c || n > max)
            break;
        *c = '\0';
        s = c + 1;
    }
    return n;
}

/* the line of the entry key already holds, or 0 */
static int
meta_line_of(const obsfile_meta *m, const char *key, size_t klen)
{
    int i;
    for (i = 0; i < m->n; i++)
        if (strlen(m->e[i].key) == klen && !memcmp(m->e[i].key, key, klen))
            return m->e[i].line > 0 ? m->e[i].line : -1;
    return 0;
}

/* '# key: value' -> metadata; anything else is a comment.  An entry that
 * cannot be kept is an error at its own line, never dropped: a reader
 * asking for "station" must not hear "no station line" about a station
 * line that was too long, or the 129th entry */
static int
comment_line(parser *p, const char *line)
{
    const char *k = line + 1, *e;
    char val[OBSFILE_LINE_MAX + 1], *v;
    size_t klen;
    int prev;
    while (*k == ' ' || *k == '\t')
        k++;
    for (e = k; key_char((unsigned char)*e); e++)
        ;
    if (e == k || *e != ':' || (e[1] && e[1] != ' ' && e[1] != '\t'))
        return 0;
    klen = (size_t)(e - k);
    if (klen >= OBSFILE_KEY_MAX)
        return fail(p, OBSFILE_E_META, p->lineno, "metadata key '%.*s...' longer than %d "
                    "characters", 20, k, OBSFILE_KEY_MAX - 1);
    if ((prev = meta_line_of(&p->d->meta, k, klen)) != 0)
        return fail(p, OBSFILE_E_META, p->lineno, "metadata '%.*s' given twice (first at "
                    "line %d): one line per key", (int)klen, k, prev);
    snprintf(val, sizeof val, "%s", e + 1);
    v = trim(val);
    if (strlen(v) >= OBSFILE_VALUE_MAX)
        return fail(p, OBSFILE_E_META, p->lineno, "metadata '%.*s': value of %zu characters, "
                    "at most %d", (int)klen, k, strlen(v), OBSFILE_VALUE_MAX - 1);
    if (p->d->meta.n >= OBSFILE_MAX_META)
        return fail(p, OBSFILE_E_META, p->lineno, "metadata '%.*s': more than %d metadata "
                    "lines", (int)klen, k, OBSFILE_MAX_META);
    return meta_store(&p->d->meta, k, klen, v, p->lineno) < 0
        ? fail(p, OBSFILE_E_META, p->lineno, "metadata '%.*s' cannot be stored", (int)klen, k)
        : 0;
}

static int
header_line(parser *p, char *line)
{
    char *f[OBSFILE_MAX_COLUMNS + 1];
    int n = split_fields(line, f, OBSFILE_MAX_COLUMNS), i;
    obsfile_meta *m = &p->d->meta;
    if (isdigit((unsigned char)line[0]) && n > 1)
        return fail(p, OBSFILE_E_HEADER, p->lineno,
                    "no header line: expected 'utc,range_m,az_deg,el_deg' before the data");
    if (n > OBSFILE_MAX_COLUMNS)
        return fail(p, OBSFILE_E_HEADER, p->lineno, "more than %d columns", OBSFILE_MAX_COLUMNS);
    for (i = 0; i < n; i++) {
        char *c = trim(f[i]);
        if (i < 4 && strcmp(c, header_cols[i]) != 0)
            return fail(p, OBSFILE_E_HEADER, p->lineno,
                        "bad header: column %d is '%s', expected '%s' (the header must "
                        "begin with utc,range_m,az_deg,el_deg)", i + 1, c, header_cols[i]);
        if (!*c || strlen(c) >= OBSFILE_KEY_MAX)
            return fail(p, OBSFILE_E_HEADER, p->lineno, "bad header: column %d has %s name",
                        i + 1, *c ? "a too long" : "an empty");
        snprintf(m->column[i], OBSFILE_KEY_MAX, "%s", c);
    }
    if (n < 4)
        return fail(p, OBSFILE_E_HEADER, p->lineno,
                    "bad header: %d column(s), expected utc,range_m,az_deg,el_deg", n);
    m->n_columns = n;
    p->have_header = 1;
    return 0;
}

/* one numeric field: present, a number, finite */
static int
number_field(parser *p, const char *s, int col, double *x)
{
    const char *end;
    const char *name = p->d->meta.column[col];
    int st;
    if (!*s)
        return fail(p, OBSFILE_E_FIELDS, p->lineno, "empty field %s", name);
    /* decimal notation only (selfcal/parse.h): strtod alone also reads
     * "0x1p3", "inf" and "nan" */
    st = sc_parse_decimal(s, &end, x);
    if (st == SC_EDOMAIN)
        return fail(p, OBSFILE_E_NONFINITE, p->lineno, "%s '%s' is not finite", name, s);
    if (st != SC_OK || *end) {
        char *e;
        double y = strtod(s, &e);   /* "nan", "inf", "infinity": say so */
        if (e != s && !*e && !isfinite(y))
            return fail(p, OBSFILE_E_NONFINITE, p->lineno, "%s '%s' is not finite", name, s);
        if (e == s || *e)  /* not a number in any notation */
            return fail(p, OBSFILE_E_NUMBER, p->lineno, "%s '%s' is not a number", name, s);
        return fail(p, OBSFILE_E_NUMBER, p->lineno, "%s '%s' is not a decimal number "
                    "(digits[.digits][e[+-]digits]; no hexadecimal)", name, s);
    }
    return 0;
}

static int
time_field(parser *p, const char *s, sc_epoch *t)
{
    size_t n = strlen(s);
    int st, year = -1;
    if (n == 0)
        return fail(p, OBSFILE_E_FIELDS, p->lineno, "empty field utc");
    if (s[n - 1] == 'Z' && !obsfile_year_ok(s, &year) && year >= 0)
        return fail(p, OBSFILE_E_TIME, p->lineno, "time tag '%s': year %d outside the "
                    "supported %d..%d (UTC with leap seconds)", s, year, OBSFILE_YEAR_MIN,
                    OBSFILE_YEAR_MAX);
    if (s[n - 1] != 'Z' || year < 0 || (st = sc_time_from_iso(p->lt, s, t)) < 0)
        return fail(p, OBSFILE_E_TIME, p->lineno,
                    "time tag '%s' is not UTC ISO-8601 'YYYY-MM-DDThh:mm:ss[.f...]Z'", s);
    if (st == SC_WARN_LEAP_STALE)
        p->d->n_leap_stale++;
    return 0;
}

static int
check_values(parser *p, double r, double a, double e)
{
    if (!(r > 0.0))
        return fail(p, OBSFILE_E_RANGE, p->lineno, "range_m %.17g is not positive", r);
    if (r > OBSFILE_RANGE_MAX_M)
        return fail(p, OBSFILE_E_RANGE, p->lineno, "range_m %.17g above %g m (2.6 times the "
                    "Moon's distance: a unit or scaling error?)", r, OBSFILE_RANGE_MAX_M);
    if (!(a >= 0.0 && a < 360.0))
        return fail(p, OBSFILE_E_ANGLE, p->lineno, "az_deg %.17g outside [0, 360)", a);
    if (!(e >= -90.0 && e <= 90.0))
        return fail(p, OBSFILE_E_ANGLE, p->lineno, "el_deg %.17g outside [-90, 90]", e);
    return 0;
}

static int
check_order(parser *p, sc_epoch t, const char *tag)
{
    if (p->prev_line == 0)
        return 0;
    if (t.s == p->prev.s && t.f == p->prev.f)
        return fail(p, OBSFILE_E_ORDER, p->lineno,
                    "time tag %s repeats the previous one (line %d)", tag, p->prev_line);
    if (t.s < p->prev.s || (t.s == p->prev.s && t.f < p->prev.f))
        return fail(p, OBSFILE_E_ORDER, p->lineno,
                    "time tag %s goes backwards: before the previous one (line %d)", tag,
                    p->prev_line);
    return 0;
}

static int
append(parser *p, const sc_obs *o)
{
    obsfile_data *d = p->d;
    if (d->n == d->cap) {
        size_t cap = d->cap ? 2 * d->cap : 1024;
        sc_obs *q = realloc(d->obs, cap * sizeof *q);
        if (!q)
            return fail(p, OBSFILE_E_NOMEM, p->lineno, "out of memory");
        d->obs = q;
        d->cap = cap;
    }
    d->obs[d->n++] = *o;
    return 0;
}

static int
data_line(parser *p, char *line)
{
    char *f[OBSFILE_MAX_COLUMNS + 1];
    int nc = p->d->meta.n_columns, n = split_fields(line, f, nc), i;
    double v[3];
    sc_obs o;
    if (n != nc)
        return fail(p, OBSFILE_E_FIELDS, p->lineno, "%d field(s), expected %d (%s%s)", n, nc,
                    "utc,range_m,az_deg,el_deg", nc > 4 ? ",..." : "");
    for (i = 0; i < 4; i++)
        f[i] = trim(f[i]);
    if (time_field(p, f[0], &o.t) < 0)
        return -1;
    for (i = 0; i < 3; i++)
        if (number_field(p, f[1 + i], 1 + i, &v[i]) < 0)
            return -1;
    if (check_values(p, v[0], v[1], v[2]) < 0 || check_order(p, o.t, f[0]) < 0)
        return -1;
    o.range_m = v[0];
    o.az_rad = v[1] * SC_DEG_RAD;
    o.el_rad = v[2] * SC_DEG_RAD;
    o.flags = 0;
    p->prev = o.t;
    p->prev_line = p->lineno;
    return append(p, &o);
}

static int
blank(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return *s == '\0';
}

/* one line without its '\n' (a trailing '\r' is removed here) */
static int
feed_line(parser *p, char *line)
{
    size_t n = strlen(line);
    if (n && line[n - 1] == '\r')
        line[--n] = '\0';
    if (p->lineno == 1 && (unsigned char)line[0] == 0xEF && (unsigned char)line[1] == 0xBB
        && (unsigned char)line[2] == 0xBF)
        memmove(line, line + 3, strlen(line + 3) + 1); /* UTF-8 byte-order mark */
    if (!p->have_header) {
        if (line[0] == '#')
            return comment_line(p, line);
        else if (*trim(line))
            return header_line(p, line);
        return 0;
    }
    if (blank(line)) { /* blank lines may end the file */
        if (!p->blank_line)
            p->blank_line = p->lineno;
        return 0;
    }
    if (p->blank_line)
        return fail(p, OBSFILE_E_MALFORMED, p->blank_line, "empty line among the observations");
    if (line[0] == '#')
        return fail(p, OBSFILE_E_MALFORMED, p->lineno,
                    "comment line after the header (comments go above it)");
    return data_line(p, line);
}

static void
parser_init(parser *p, const char *name, const sc_leap_table *lt, obsfile_data *d,
            obsfile_error *err)
{
    if (d->obs)
        obsfile_free(d);
    obsfile_data_init(d);
    memset(err, 0, sizeof *err);
    memset(p, 0, sizeof *p);
    p->name = name ? name : "(input)";
    p->lt = lt;
    p->d = d;
    p->err = err;
}

static int
parser_finish(parser *p, int st)
{
    if (st == 0 && !p->have_header)
        st = fail(p, OBSFILE_E_HEADER, p->lineno,
                  "no header line 'utc,range_m,az_deg,el_deg' (empty file?)");
    if (st == 0 && p->d->n == 0)
        st = fail(p, OBSFILE_E_EMPTY, p->lineno, "no observations after the header");
    if (st < 0) {
        obsfile_free(p->d);
        return -1;
    }
    return p->d->n_leap_stale > 0 ? 1 : 0;
}

static int
too_long(parser *p)
{
    return fail(p, OBSFILE_E_MALFORMED, p->lineno, "line longer than %d characters",
                OBSFILE_LINE_MAX);
}

enum { RL_EOF = -1, RL_LONG = -2, RL_NUL = -3 };

/*
 * One line of f into buf without its '\n': its length, RL_EOF at the end,
 * RL_LONG when longer than n - 2, or RL_NUL - k for a NUL byte at column
 * k + 1 (fgets would end the C string there and lose the rest silently).
 */
static int
read_line(FILE *f, char *buf, size_t n)
{
    size_t k = 0;
    int c;
    while ((c = getc(f)) != EOF && c != '\n') {
        if (c == '\0')
            return RL_NUL - (int)k;
        if (k + 2 >= n)
            return RL_LONG;
        buf[k++] = (char)c;
    }
    if (c == EOF && k == 0)
        return RL_EOF;
    buf[k] = '\0';
    return (int)k;
}

int
obsfile_read_stream(FILE *f, const char *name, const sc_leap_table *lt,
                    obsfile_data *d, obsfile_error *err)
{
    char buf[OBSFILE_LINE_MAX + 2];
    parser p;
    int st = 0;
    parser_init(&p, name, lt, d, err);
    while (st == 0) {
        int n = read_line(f, buf, sizeof buf);
        if (n == RL_EOF)
            break;
        p.lineno++;
        if (n == RL_LONG)
            st = too_long(&p);
        else if (n < 0) /* RL_NUL - column */
            st = fail(&p, OBSFILE_E_MALFORMED, p.lineno, "NUL byte at column %d: not a "
                      "text file", RL_NUL - n + 1);
        else
            st = feed_line(&p, buf);
    }
    if (st == 0 && ferror(f))
        st = fail(&p, OBSFILE_E_IO, 0, "read error");
    return parser_finish(&p, st);
}

int
obsfile_read_text(const char *text, const char *name, const sc_leap_table *lt,
                  obsfile_data *d, obsfile_error *err)
{
    char buf[OBSFILE_LINE_MAX + 1];
    parser p;
    int st = 0;
    parser_init(&p, name, lt, d, err);
    while (st == 0 && *text) {
        const char *e = strchr(text, '\n');
        size_t n = e ? (size_t)(e - text) : strlen(text);
        p.lineno++;
        if (n > OBSFILE_LINE_MAX) {
            st = too_long(&p);
            break;
        }
        memcpy(buf, text, n);
        buf[n] = '\0';
        st = feed_line(&p, buf);
        text += n + (e ? 1 : 0);
    }
    return parser_finish(&p, st);
}

int
obsfile_read(const char *path, const sc_leap_table *lt, obsfile_data *d, obsfile_error *err)
{
    FILE *f = fopen(path, "r");
    int st;
    if (!f) {
        parser p;
        parser_init(&p, path, lt, d, err);
        fail(&p, OBSFILE_E_IO, 0, "cannot open: %s", strerror(errno));
        return -1;
    }
    st = obsfile_read_stream(f, path, lt, d, err);
    fclose(f);
    return st;
}

/* ------------------------------------------------------------------------ */
/* writer */

/* an epoch rounded to whole nanoseconds, for the order check */
static int64_t
epoch_ns(sc_epoch t)
{
    return t.s * INT64_C(1000000000) + (int64_t)floor(t.f * 1e9 + 0.5);
}

/* azimuth in degrees as it will be printed: [0, 360) after rounding */
static double
az_deg_out(double az_rad)
{
    double a = sc_wrap_2pi(az_rad) / SC_DEG_RAD;
    return a >= 360.0 - 0.5e-12 ? 0.0 : a;
}

/* UTC text with 3..9 fractional digits: the shortest that is exact at 1 ns */
int
obsfile_format_utc(const sc_leap_table *lt, sc_epoch t, char *buf, size_t n)
{
    char *dot, *z;
    int st = sc_time_to_iso(lt, t, 9, buf, n);
    if (st < 0)
        return st;
    dot = strchr(buf, '.');
    z = strchr(buf, 'Z');
    if (dot && z) {
        char *e = z;
        while (e > dot + 4 && e[-1] == '0')
            e--;
        memmove(e, z, strlen(z) + 1);
    }
    return st;
}

static int
check_record(parser *p, const sc_obs *o, size_t i, int64_t *prev_ns)
{
    int line = (int)i + 1, year;
    double el = o->el_rad / SC_DEG_RAD;
    char utc[64];
    int64_t ns;
    p->lineno = 0;
    if (!isfinite(o->range_m) || !isfinite(o->az_rad) || !isfinite(o->el_rad)
        || !isfinite(o->t.f))
        return fail(p, OBSFILE_E_NONFINITE, 0, "observation %d: a value is not finite", line);
    if (!(o->range_m >= 0.5e-6)) /* printed to 1e-6 m: must stay > 0 */
        return fail(p, OBSFILE_E_RANGE, 0, "observation %d: range %.17g m is not positive",
                    line, o->range_m);
    if (o->range_m > OBSFILE_RANGE_MAX_M)
        return fail(p, OBSFILE_E_RANGE, 0, "observation %d: range %.17g m above %g m", line,
                    o->range_m, OBSFILE_RANGE_MAX_M);
    /* the date first: epoch_ns overflows int64 after 2292 */
    if (obsfile_format_utc(p->lt, o->t, utc, sizeof utc) < 0 || !obsfile_year_ok(utc, &year))
        return fail(p, OBSFILE_E_TIME, 0, "observation %d: time tag outside the supported "
                    "years %d..%d", line, OBSFILE_YEAR_MIN, OBSFILE_YEAR_MAX);
    ns = epoch_ns(o->t);
    if (fabs(el) > 90.0 + 0.5e-12)
        return fail(p, OBSFILE_E_ANGLE, 0,
                    "observation %d: elevation %.12f deg outside [-90, 90] (the format "
                    "cannot hold it; a bias took it past the zenith?)", line, el);
    if (i > 0 && ns <= *prev_ns)
        return fail(p, OBSFILE_E_ORDER, 0,
                    "observation %d: time tag not after the previous one at 1 ns", line);
    *prev_ns = ns;
    return 0;
}

static void
write_meta(FILE *f, const obsfile_meta *meta)
{
    int i;
    if (!meta || !obsfile_meta_get(meta, "format"))
        fprintf(f, "# format: selfcal-obs 1 (docs/obs-format.md)\n");
    for (i = 0; meta && i < meta->n; i++)
        fprintf(f, "# %s: %s\n", meta->e[i].key, meta->e[i].value);
}

int
obsfile_write(FILE *f, const char *name, const sc_leap_table *lt,
              const obsfile_meta *meta, const sc_obs *obs, size_t n, obsfile_error *err)
{
    obsfile_data dummy;
    parser p;
    int64_t prev = 0;
    size_t i;
    int stale = 0;
    obsfile_data_init(&dummy);
    parser_init(&p, name, lt, &dummy, err);
    for (i = 0; i < n; i++)
        if (check_record(&p, &obs[i], i, &prev) < 0)
            return -1;
    write_meta(f, meta);
    fprintf(f, "utc,range_m,az_deg,el_deg\n");
    for (i = 0; i < n; i++) {
        char utc[64];
        int st = obsfile_format_utc(lt, obs[i].t, utc, sizeof utc);
        if (st < 0)
            return fail(&p, OBSFILE_E_TIME, 0, "observation %d: cannot format its time "
                        "tag: %s", (int)i + 1, sc_strerror(st));
        stale |= st == SC_WARN_LEAP_STALE;
        fprintf(f, "%s,%.6f,%.12f,%.12f\n", utc, obs[i].range_m, az_deg_out(obs[i].az_rad),
                obs[i].el_rad / SC_DEG_RAD);
    }
    if (fflush(f) != 0 || ferror(f))
        return fail(&p, OBSFILE_E_IO, 0, "write error: %s", strerror(errno));
    return stale ? 1 : 0;
}

void
obsfile_arc_text(const sc_leap_table *lt, const sc_arc_span *a, char *buf, size_t n)
{
    char t0[64], t1[64];
    const char *end = t1;
    obsfile_format_utc(lt, a->t_start, t0, sizeof t0);
    obsfile_format_utc(lt, a->t_end, t1, sizeof t1);
    if (!strncmp(t0, t1, 11) && strlen(t1) > 11)
        end = t1 + 11;      /* same day: the time only */
    if (isfinite(a->max_el_rad))
        snprintf(buf, n, "%s - %s, %ld obs, %.0f s, max el %.1f deg", t0, end, a->n,
                 a->duration_s, a->max_el_rad / SC_DEG_RAD);
    else
        snprintf(buf, n, "%s - %s, %ld obs, %.0f s, no angles", t0, end, a->n, a->duration_s);
}

int
obsfile_arc_unusable(const sc_obs *obs, const sc_arc_span *a, int min_obs, double min_arc_s,
                     double min_max_el_rad, char *why, size_t n)
{
    long j, usable = 0;
    int need = min_obs > 4 ? min_obs : 4;
    double max_el = -SC_PI / 2;
    for (j = a->first; j < a->first + a->n; j++) {
        if ((obs[j].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
            (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            usable++;
        if (obs[j].el_rad > max_el)
            max_el = obs[j].el_rad;
    }
    if (usable < need) {
        snprintf(why, n, "too few usable observations: %ld (minimum %d)", usable, need);
        return 1;
    }
    if (a->duration_s < min_arc_s) {
        snprintf(why, n, "too short: %.0f s (minimum %.0f s)", a->duration_s, min_arc_s);
        return 1;
    }
    if (max_el < min_max_el_rad) {
        snprintf(why, n, "too low for a single-pass solve: highest elevation %.1f deg "
                 "(minimum %.0f deg; --min-max-el, or link it: --mode linked)",
                 max_el / SC_DEG_RAD, min_max_el_rad / SC_DEG_RAD);
        return 1;
    }
    return 0;
}
