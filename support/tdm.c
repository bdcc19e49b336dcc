/*
 * tdm.c - CCSDS Tracking Data Message (503.0-B-2) KVN reader and writer
 * for radar range and azimuth/elevation.  See tdm.h and docs/tdm.md.
 *
 * The reader is a line-at-a-time state machine over bytes in memory:
 *   VERS -> HEADER -> { META_START meta META_STOP DATA_START data DATA_STOP }+
 * It checks each line against the standard (section 4: printable ASCII,
 * at most 254 characters, "KEYWORD = value"; tables 3-2, 3-3 and 3-5 for
 * the keywords and their values), keeps the RANGE / ANGLE_1 / ANGLE_2
 * records and merges them by time tag into observations at the end.
 */
#define _POSIX_C_SOURCE 200809L
#include "tdm.h"
#include "tdmxml.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "selfcal/constants.h"
#include "selfcal/frames.h"
#include "selfcal/status.h"

/* ------------------------------------------------------------------------ */
/* keyword tables (503.0-B-2 tables 3-2, 3-3, 3-5) */

typedef enum { V_TEXT, V_TIME, V_NUM, V_NONNEG, V_POS, V_INT, V_ENUM, V_PATH } vtype;

typedef struct {
    const char *name;   /* a trailing '_' with indexed = 1: NAME_1 .. NAME_5 */
    int indexed;
    vtype type;
    const char *choices; /* V_ENUM: "A|B|C", compared without case (4.3.7) */
} kwdef;

static const kwdef meta_keys[] = {
    {"TRACK_ID", 0, V_TEXT, NULL},
    {"DATA_TYPES", 0, V_TEXT, NULL},
    {"TIME_SYSTEM", 0, V_TEXT, NULL},
    {"START_TIME", 0, V_TIME, NULL},
    {"STOP_TIME", 0, V_TIME, NULL},
    {"PARTICIPANT_", 1, V_TEXT, NULL},
    {"MODE", 0, V_ENUM, "SEQUENTIAL|SINGLE_DIFF"},
    {"PATH", 0, V_PATH, NULL},
    {"PATH_1", 0, V_PATH, NULL},
    {"PATH_2", 0, V_PATH, NULL},
    {"EPHEMERIS_NAME_", 1, V_TEXT, NULL},
    {"TRANSMIT_BAND", 0, V_TEXT, NULL},
    {"RECEIVE_BAND", 0, V_TEXT, NULL},
    {"TURNAROUND_NUMERATOR", 0, V_INT, NULL},
    {"TURNAROUND_DENOMINATOR", 0, V_INT, NULL},
    {"TIMETAG_REF", 0, V_ENUM, "TRANSMIT|RECEIVE"},
    {"INTEGRATION_INTERVAL", 0, V_POS, NULL},
    {"INTEGRATION_REF", 0, V_ENUM, "START|MIDDLE|END"},
    {"FREQ_OFFSET", 0, V_NUM, NULL},
    {"RANGE_MODE", 0, V_ENUM, "COHERENT|CONSTANT|ONE_WAY"},
    {"RANGE_MODULUS", 0, V_NONNEG, NULL},
    {"RANGE_UNITS", 0, V_ENUM, "KM|S|RU"},
    {"ANGLE_TYPE", 0, V_TEXT, NULL},
    {"REFERENCE_FRAME", 0, V_TEXT, NULL},
    {"INTERPOLATION", 0, V_TEXT, NULL},
    {"INTERPOLATION_DEGREE", 0, V_INT, NULL},
    {"DOPPLER_COUNT_BIAS", 0, V_NUM, NULL},
    {"DOPPLER_COUNT_SCALE", 0, V_INT, NULL},
    {"DOPPLER_COUNT_ROLLOVER", 0, V_ENUM, "YES|NO"},
    {"TRANSMIT_DELAY_", 1, V_NONNEG, NULL},
    {"RECEIVE_DELAY_", 1, V_NONNEG, NULL},
    {"DATA_QUALITY", 0, V_ENUM, "RAW|VALIDATED|DEGRADED"},
    {"CORRECTION_ANGLE_1", 0, V_NUM, NULL},
    {"CORRECTION_ANGLE_2", 0, V_NUM, NULL},
    {"CORRECTION_DOPPLER", 0, V_NUM, NULL},
    {"CORRECTION_MAG", 0, V_NUM, NULL},
    {"CORRECTION_RANGE", 0, V_NUM, NULL},
    {"CORRECTION_RCS", 0, V_NUM, NULL},
    {"CORRECTION_RECEIVE", 0, V_NUM, NULL},
    {"CORRECTION_TRANSMIT", 0, V_NUM, NULL},
    {"CORRECTION_ABERRATION_YEARLY", 0, V_NUM, NULL},
    {"CORRECTION_ABERRATION_DIURNAL", 0, V_NUM, NULL},
    {"CORRECTIONS_APPLIED", 0, V_ENUM, "YES|NO"},
};

/* data types other than RANGE / ANGLE_n: checked and counted, not used */
static const kwdef other_data_keys[] = {
    {"CARRIER_POWER", 0, V_NUM, NULL}, {"CLOCK_BIAS", 0, V_NUM, NULL},
    {"CLOCK_DRIFT", 0, V_NUM, NULL}, {"DOPPLER_COUNT", 0, V_NUM, NULL},
    {"DOPPLER_INSTANTANEOUS", 0, V_NUM, NULL}, {"DOPPLER_INTEGRATED", 0, V_NUM, NULL},
    {"DOR", 0, V_NUM, NULL}, {"MAG", 0, V_NUM, NULL}, {"PC_N0", 0, V_NUM, NULL},
    {"PR_N0", 0, V_NUM, NULL}, {"PRESSURE", 0, V_NUM, NULL}, {"RCS", 0, V_NUM, NULL},
    {"RECEIVE_FREQ", 0, V_NUM, NULL}, {"RECEIVE_FREQ_", 1, V_NUM, NULL},
    {"RECEIVE_PHASE_CT_", 1, V_NUM, NULL}, {"RHUMIDITY", 0, V_NUM, NULL},
    {"STEC", 0, V_NUM, NULL}, {"TEMPERATURE", 0, V_NUM, NULL},
    {"TRANSMIT_FREQ_", 1, V_NUM, NULL}, {"TRANSMIT_FREQ_RATE_", 1, V_NUM, NULL},
    {"TRANSMIT_PHASE_CT_", 1, V_NUM, NULL}, {"TROPO_DRY", 0, V_NUM, NULL},
    {"TROPO_WET", 0, V_NUM, NULL}, {"VLBI_DELAY", 0, V_NUM, NULL},
};

#define N_META_KEYS (sizeof meta_keys / sizeof meta_keys[0])
#define N_OTHER_KEYS (sizeof other_data_keys / sizeof other_data_keys[0])
#define MAX_SEEN 96
#define MAX_PATH 16

/* does key match def (NAME or NAME_1..NAME_5)?  *idx = 1..5 or 0 */
static int
kw_match(const kwdef *d, const char *key, int *idx)
{
    size_t n = strlen(d->name);
    *idx = 0;
    if (!d->indexed)
        return strcmp(d->name, key) == 0;
    if (strncmp(d->name, key, n) != 0 || key[n] < '1' || key[n] > '5' || key[n + 1])
        return 0;
    *idx = key[n] - '0';
    return 1;
}

static const kwdef *
kw_find(const kwdef *tab, size_t n, const char *key, int *idx)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (kw_match(&tab[i], key, idx))
            return &tab[i];
    return NULL;
}

/* ------------------------------------------------------------------------ */
/* parser state */

enum { ST_VERS, ST_HEADER, ST_BODY, ST_META, ST_BETWEEN, ST_DATA };
enum { K_RANGE = 0, K_ANGLE1 = 1, K_ANGLE2 = 2 };

typedef struct {
    sc_epoch t;
    double v;           /* m or rad */
    int kind, line;
} rec;

typedef struct {
    int line;                           /* META_START */
    int time_system;
    char part[6][TDM_NAME_MAX];
    int part_line[6];
    int mode, mode_line;                /* -1 absent, 0 SEQUENTIAL, 1 SINGLE_DIFF */
    int path[MAX_PATH], path_len, path_line;
    int tag_ref;                        /* -1 absent */
    int units, units_line;              /* -1 absent (km), 0 km, 1 s, 2 RU */
    double modulus;
    int modulus_line;
    char angle_type[32];
    int angle_line;
    double corr[3];                     /* range, angle 1, angle 2 */
    int corr_applied;                   /* -1 absent, 0 NO, 1 YES */
    int any_corr;
    double delay[6];                    /* transmit + receive, per participant */
    int has_start, has_stop, start_line, stop_line;
    sc_epoch start, stop;
    char seen[MAX_SEEN][40];
    int n_seen;
    /* data section */
    int data_line, n_records, usable_checked[2];
    struct { char key[40]; sc_epoch t; int line; } last[MAX_SEEN];
    int n_last;
} segment;

/* one weather record: 0 PRESSURE hPa, 1 TEMPERATURE K, 2 RHUMIDITY % */
typedef struct {
    sc_epoch t;
    int k;
    double v;
} wxrec;

typedef struct {
    const char *name;
    const sc_leap_table *lt;
    tdm_read_config cfg;
    obsfile_data *d;
    tdm_info *info;
    tdm_error *err;
    int lineno, state;
    int have_creation, have_originator, header_line;
    segment seg;
    int first_data_seg_line;            /* META_START of the segment that set
                                           the station and object */
    char station_norm[TDM_NAME_MAX], object_norm[TDM_NAME_MAX];
    int tag_ref;                        /* -1 until a data-bearing segment */
    rec *r;
    size_t n_rec, cap_rec;
    wxrec *wx;                          /* weather records (PRESSURE ...) */
    size_t n_wx, cap_wx;
    const int *linemap;           /* XML: the XML line of each KVN line */
    int n_linemap;
} parser;

static int
fail(parser *p, tdm_errkind kind, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static int
fail(parser *p, tdm_errkind kind, const char *fmt, ...)
{
    char what[TDM_MSG_MAX - 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    p->err->kind = kind;
    p->err->line = p->lineno;
    if (p->linemap && p->lineno >= 1 && p->lineno <= p->n_linemap)
        p->err->line = p->linemap[p->lineno - 1];
    if (p->err->line > 0)
        snprintf(p->err->msg, sizeof p->err->msg, "%s:%d: %s", p->name, p->err->line, what);
    else
        snprintf(p->err->msg, sizeof p->err->msg, "%s: %s", p->name, what);
    return -1;
}

const char *
tdm_errkind_name(tdm_errkind k)
{
    static const char *const names[] = {
        "ok", "i/o error", "out of memory", "syntax", "structure", "keyword", "bad value",
        "unsupported", "bad time tag", "not a number", "time not increasing",
        "angle out of range", "range not positive", "records do not pair up",
        "no data", "metadata"};
    return (unsigned)k < sizeof names / sizeof names[0] ? names[k] : "?";
}

/* ------------------------------------------------------------------------ */
/* values */

static int
ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (toupper((unsigned char)*a) != toupper((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* is v one of "A|B|C" (case-insensitive)?  returns its index or -1 */
static int
choice_index(const char *choices, const char *v)
{
    const char *c = choices;
    int i = 0;
    while (*c) {
        const char *e = strchr(c, '|');
        size_t n = e ? (size_t)(e - c) : strlen(c), k;
        if (strlen(v) == n) {
            for (k = 0; k < n && toupper((unsigned char)v[k]) == c[k]; k++)
                ;
            if (k == n)
                return i;
        }
        if (!e)
            break;
        c = e + 1;
        i++;
    }
    return -1;
}

/*
 * A number as 503.0-B-2 4.3.2-4.3.5 allows it: [+-]D+[.D+][(E|e)[+-]D+].
 * The value is multiplied by 10^shift exactly, by moving the decimal
 * exponent in the text before strtod's one correctly rounded conversion
 * (so "2780.002049539" km gives the same double as "2780002.049539" m).
 * Returns 0, -1 syntax (NaN, Inf, hex, blanks...), -2 not finite.
 */
static int
scan_number(const char *s, int shift, double *x)
{
    char buf[TDM_LINE_MAX + 32];
    const char *q = s;
    long e = 0;
    size_t n;
    if (*q == '+' || *q == '-')
        q++;
    if (!isdigit((unsigned char)*q))
        return -1;
    while (isdigit((unsigned char)*q))
        q++;
    if (*q == '.') {
        q++;
        if (!isdigit((unsigned char)*q))
            return -1;
        while (isdigit((unsigned char)*q))
            q++;
    }
    n = (size_t)(q - s);
    if (*q == 'e' || *q == 'E') {
        const char *ed;
        int neg = 0, nd = 0;
        q++;
        if (*q == '+' || *q == '-')
            neg = *q++ == '-';
        ed = q;
        while (isdigit((unsigned char)*q)) {
            if (nd++ < 6)
                e = 10 * e + (*q - '0');
            q++;
        }
        if (q == ed)
            return -1;
        if (nd > 6)
            return -2;
        e = neg ? -e : e;
    }
    if (*q || n >= sizeof buf - 24)
        return -1;
    memcpy(buf, s, n);
    snprintf(buf + n, sizeof buf - n, "e%ld", e + shift);
    *x = strtod(buf, NULL);
    return isfinite(*x) ? 0 : -2;
}

static int
number(parser *p, const char *what, const char *s, int shift, double *x)
{
    int st = scan_number(s, shift, x);
    if (st == -1)
        return fail(p, TDM_E_NUMBER, "%s: '%s' is not a number ([+-]digits[.digits][E[+-]digits]; "
                    "NaN and infinities are not allowed, 503.0-B-2 4.3.5)", what, s);
    if (st == -2)
        return fail(p, TDM_E_NUMBER, "%s: '%s' is out of the range of a double", what, s);
    return 0;
}

static int
leap_year(int y)
{
    return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

static int
digits(const char *s, int n)
{
    int i, v = 0;
    for (i = 0; i < n; i++) {
        if (!isdigit((unsigned char)s[i]))
            return -1;
        v = 10 * v + (s[i] - '0');
    }
    return v;
}

/*
 * A time tag, 503.0-B-2 4.3.9: YYYY-MM-DDThh:mm:ss[.d..d][Z] or
 * YYYY-DDDThh:mm:ss[.d..d][Z], UTC here.  Rewritten as ISO calendar text
 * and handed to sc_time_from_iso, which keeps the first 9 fractional
 * digits exactly and knows the leap seconds.
 */
static int
scan_time_any(parser *p, const char *what, const char *s, sc_epoch *t);

/* a header's instant (creation date, segment limits): not a time tag of
 * the data, so not counted past the leap-second table (the data's own
 * tags are) */
static int
scan_time(parser *p, const char *what, const char *s, sc_epoch *t)
{
    int keep = p->d->n_leap_stale;
    int st = scan_time_any(p, what, s, t);
    p->d->n_leap_stale = keep;
    return st;
}

static int
scan_time_any(parser *p, const char *what, const char *s, sc_epoch *t)
{
    char iso[TDM_LINE_MAX + 32];
    int y = digits(s, 4), mo, dd, st;
    const char *rest;
    size_t n;
    if (y < 0 || s[4] != '-')
        goto bad;
    if (y < OBSFILE_YEAR_MIN || y > OBSFILE_YEAR_MAX)
        return fail(p, TDM_E_TIME, "%s: '%s': year %d outside the supported %d..%d (UTC with "
                    "leap seconds)", what, s, y, OBSFILE_YEAR_MIN, OBSFILE_YEAR_MAX);
    if (digits(s + 5, 3) >= 0 && s[8] == 'T') {
        static const int cum[2][13] = {
            {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334, 365},
            {0, 31, 60, 91, 121, 152, 182, 213, 244, 274, 305, 335, 366}};
        int doy = digits(s + 5, 3), lp = leap_year(y);
        if (doy < 1 || doy > cum[lp][12])
            return fail(p, TDM_E_TIME, "%s: '%s': day of year %d does not exist in %d", what, s,
                        doy, y);
        for (mo = 1; cum[lp][mo] < doy; mo++)
            ;
        dd = doy - cum[lp][mo - 1];
        rest = s + 8;
    } else if ((mo = digits(s + 5, 2)) >= 0 && s[7] == '-' && (dd = digits(s + 8, 2)) >= 0 &&
               s[10] == 'T') {
        rest = s + 10;
    } else {
        goto bad;
    }
    /* rest = "Thh:mm:ss[.d..d][Z]" */
    if (digits(rest + 1, 2) < 0 || rest[3] != ':' || digits(rest + 4, 2) < 0 || rest[6] != ':' ||
        digits(rest + 7, 2) < 0)
        goto bad;
    n = 9;
    if (rest[n] == '.') {
        n++;
        if (!isdigit((unsigned char)rest[n]))
            goto bad;
        while (isdigit((unsigned char)rest[n]))
            n++;
    }
    if (rest[n] == 'Z')
        n++;
    if (rest[n] != '\0')
        goto bad;
    snprintf(iso, sizeof iso, "%04d-%02d-%02d%.*sZ", y, mo, dd,
             (int)(rest[n - 1] == 'Z' ? n - 1 : n), rest);
    st = sc_time_from_iso(p->lt, iso, t);
    if (st == SC_WARN_LEAP_STALE) {
        p->d->n_leap_stale++;
        return 0;
    }
    if (st < 0)
        return fail(p, TDM_E_TIME, "%s: '%s' is not a valid UTC instant (%s)", what, s,
                    st == SC_EPARSE ? "a field out of range" : "no such second: leap second?");
    return 0;
bad:
    return fail(p, TDM_E_TIME, "%s: '%s' is not a time tag YYYY-MM-DDThh:mm:ss[.fff][Z] or "
                "YYYY-DDDThh:mm:ss[.fff][Z] (503.0-B-2 4.3.9)", what, s);
}

/* "1,2,1": participant indices 1..5, commas, no blanks (table 3-3) */
static int
scan_path(parser *p, const char *key, const char *v, int *path, int *len)
{
    int n = 0;
    const char *q = v;
    for (;;) {
        if (*q < '1' || *q > '5' || n >= MAX_PATH)
            break;
        path[n++] = *q++ - '0';
        if (*q == '\0') {
            if (n < 2)
                break;
            if (len)
                *len = n;
            return 0;
        }
        if (*q++ != ',')
            break;
    }
    return fail(p, TDM_E_VALUE, "%s = %s: expected participant indices 1..5 separated by commas, "
                "no blanks, at least two (e.g. 1,2,1)", key, v);
}

/* 4.3.8: underscores are blanks, runs of blanks one blank; case is not
 * significant: a canonical form to compare participant names */
static void
norm_name(const char *s, char *out, size_t n)
{
    size_t k = 0;
    int blank = 0;
    for (; *s && k + 1 < n; s++) {
        int c = *s == '_' ? ' ' : (unsigned char)*s;
        if (c == ' ') {
            blank = k > 0;
            continue;
        }
        if (blank && k + 2 < n)
            out[k++] = ' ';
        blank = 0;
        out[k++] = (char)toupper(c);
    }
    out[k] = '\0';
}

static void
copy_text(char *dst, size_t n, const char *src)
{
    snprintf(dst, n, "%s", src);
}

/* ------------------------------------------------------------------------ */
/* header */

static int
header_kv(parser *p, const char *key, const char *val)
{
    sc_epoch t;
    if (!strcmp(key, "CCSDS_TDM_VERS"))
        return fail(p, TDM_E_STRUCTURE, "CCSDS_TDM_VERS given twice (first at line %d)",
                    p->header_line);
    if (!strcmp(key, "CREATION_DATE")) {
        if (p->have_creation)
            return fail(p, TDM_E_KEYWORD, "CREATION_DATE given twice");
        if (scan_time(p, "CREATION_DATE", val, &t) < 0)
            return -1;
        p->have_creation = 1;
        copy_text(p->info->creation_date, sizeof p->info->creation_date, val);
        return 0;
    }
    if (!strcmp(key, "ORIGINATOR")) {
        if (p->have_originator)
            return fail(p, TDM_E_KEYWORD, "ORIGINATOR given twice");
        p->have_originator = 1;
        copy_text(p->info->originator, sizeof p->info->originator, val);
        return 0;
    }
    if (!strcmp(key, "MESSAGE_ID")) {
        if (p->info->message_id[0])
            return fail(p, TDM_E_KEYWORD, "MESSAGE_ID given twice");
        copy_text(p->info->message_id, sizeof p->info->message_id, val);
        return 0;
    }
    return fail(p, TDM_E_KEYWORD, "'%s' is not a header keyword (503.0-B-2 table 3-2: "
                "CCSDS_TDM_VERS, COMMENT, CREATION_DATE, ORIGINATOR, MESSAGE_ID)%s", key,
                kw_find(meta_keys, N_META_KEYS, key, &(int){0}) ? "; metadata goes between "
                "META_START and META_STOP" : "");
}

static int
version_kv(parser *p, const char *key, const char *val)
{
    if (strcmp(key, "CCSDS_TDM_VERS"))
        return fail(p, TDM_E_STRUCTURE, "the first line must be CCSDS_TDM_VERS = 2.0 (or 1.0), "
                    "not '%s' (503.0-B-2 3.2.1)", key);
    if (!((val[0] == '1' || val[0] == '2') && val[1] == '.' && isdigit((unsigned char)val[2]) &&
          strspn(val + 2, "0123456789") == strlen(val + 2)))
        return fail(p, TDM_E_UNSUPPORTED, "CCSDS_TDM_VERS = %s: versions 1.x and 2.x are read",
                    val);
    copy_text(p->info->version, sizeof p->info->version, val);
    p->header_line = p->lineno;
    p->state = ST_HEADER;
    return 0;
}

/* "COMMENT key: value" in the header -> metadata, as the CSV's "# key: value" */
static int
header_comment(parser *p, const char *text)
{
    const char *k = text, *e;
    int i;
    while (*k == ' ')
        k++;
    for (e = k; isalnum((unsigned char)*e) || *e == '_' || *e == '.' || *e == '-'; e++)
        ;
    if (e == k || *e != ':' || (e[1] != ' ' && e[1] != '\0'))
        return 0;
    {
        char key[OBSFILE_KEY_MAX];
        const char *v = e + 1;
        if ((size_t)(e - k) >= sizeof key)
            return fail(p, TDM_E_META, "comment key longer than %d characters",
                        OBSFILE_KEY_MAX - 1);
        memcpy(key, k, (size_t)(e - k));
        key[e - k] = '\0';
        while (*v == ' ')
            v++;
        static const char *const own[] = {"tdm", "tdm_originator", "tdm_creation_date",
                                          "tdm_message_id", "tdm_station", "tdm_object",
                                          "timetag_ref"};
        for (i = 0; i < (int)(sizeof own / sizeof own[0]); i++)
            if (!strcmp(own[i], key)) /* else twice in the CSV made from it */
                return fail(p, TDM_E_META, "COMMENT %s: the reader makes this entry itself "
                            "from the message (docs/tdm.md)", key);
        for (i = 0; i < p->d->meta.n; i++)
            if (!strcmp(p->d->meta.e[i].key, key))
                return fail(p, TDM_E_META, "COMMENT %s: given twice (first at line %d): one "
                            "line per key", key, p->d->meta.e[i].line);
        if (obsfile_meta_add(&p->d->meta, key, "%s", v) < 0)
            return fail(p, TDM_E_META, "metadata table full (%d entries)", OBSFILE_MAX_META);
        p->d->meta.e[p->d->meta.n - 1].line = p->lineno;
    }
    return 0;
}

/* ------------------------------------------------------------------------ */
/* metadata section */

static void
segment_begin(parser *p)
{
    segment *s = &p->seg;
    memset(s, 0, sizeof *s);
    s->line = p->lineno;
    s->mode = s->tag_ref = s->units = s->corr_applied = -1;
}

static int
check_value(parser *p, const kwdef *d, const char *key, const char *val)
{
    double x;
    switch (d->type) {
    case V_TEXT:
        return 0;
    case V_TIME: {
        sc_epoch t;
        return scan_time(p, key, val, &t);
    }
    case V_PATH:
        return scan_path(p, key, val, (int[MAX_PATH]){0}, NULL);
    case V_ENUM:
        if (choice_index(d->choices, val) < 0)
            return fail(p, TDM_E_VALUE, "%s = %s: allowed values are %s (503.0-B-2 table 3-3)",
                        key, val, d->choices);
        return 0;
    case V_INT: {
        const char *q = val + (val[0] == '+' || val[0] == '-');
        if (!*q || strspn(q, "0123456789") != strlen(q) || strlen(q) > 10)
            return fail(p, TDM_E_NUMBER, "%s = %s: expected an integer", key, val);
        return 0;
    }
    default:
        if (number(p, key, val, 0, &x) < 0)
            return -1;
        if ((d->type == V_NONNEG && x < 0) || (d->type == V_POS && !(x > 0)))
            return fail(p, TDM_E_VALUE, "%s = %s: must be %s", key, val,
                        d->type == V_POS ? "positive" : "non-negative");
        return 0;
    }
}

/* the values selfcal uses, already checked by check_value */
static int
meta_use(parser *p, const char *key, int idx, const char *val)
{
    segment *s = &p->seg;
    if (!strcmp(key, "TIME_SYSTEM")) {
        if (!ieq(val, "UTC"))
            return fail(p, TDM_E_UNSUPPORTED, "TIME_SYSTEM = %s is not supported: selfcal reads "
                        "UTC time tags only", val);
        s->time_system = 1;
    } else if (idx && !strncmp(key, "PARTICIPANT_", 12)) {
        copy_text(s->part[idx], sizeof s->part[idx], val);
        s->part_line[idx] = p->lineno;
    } else if (!strcmp(key, "MODE")) {
        s->mode = choice_index("SEQUENTIAL|SINGLE_DIFF", val);
        s->mode_line = p->lineno;
    } else if (!strcmp(key, "PATH")) {
        s->path_line = p->lineno;
        return scan_path(p, key, val, s->path, &s->path_len);
    } else if (!strcmp(key, "TIMETAG_REF")) {
        s->tag_ref = choice_index("RECEIVE|TRANSMIT", val) == 0 ? SC_TAG_RECEIVE : SC_TAG_TRANSMIT;
    } else if (!strcmp(key, "RANGE_UNITS")) {
        s->units = choice_index("KM|S|RU", val);
        s->units_line = p->lineno;
    } else if (!strcmp(key, "RANGE_MODULUS")) {
        s->modulus_line = p->lineno;
        return number(p, key, val, 0, &s->modulus);
    } else if (!strcmp(key, "ANGLE_TYPE")) {
        copy_text(s->angle_type, sizeof s->angle_type, val);
        s->angle_line = p->lineno;
    } else if (!strncmp(key, "CORRECTION_", 11)) {
        int k = !strcmp(key, "CORRECTION_RANGE") ? 0 : !strcmp(key, "CORRECTION_ANGLE_1") ? 1
                : !strcmp(key, "CORRECTION_ANGLE_2") ? 2 : -1;
        s->any_corr = 1;
        if (k >= 0)
            return number(p, key, val, 0, &s->corr[k]);
    } else if (!strcmp(key, "CORRECTIONS_APPLIED")) {
        s->corr_applied = choice_index("NO|YES", val);
    } else if (idx && (!strncmp(key, "TRANSMIT_DELAY_", 15) || !strncmp(key, "RECEIVE_DELAY_", 14))) {
        double x;
        if (number(p, key, val, 0, &x) < 0)
            return -1;
        s->delay[idx] += x;
    } else if (!strcmp(key, "START_TIME") || !strcmp(key, "STOP_TIME")) {
        int start = key[2] == 'A';
        if (scan_time(p, key, val, start ? &s->start : &s->stop) < 0)
            return -1;
        *(start ? &s->has_start : &s->has_stop) = 1;
        *(start ? &s->start_line : &s->stop_line) = p->lineno;
    }
    return 0;
}

static int
meta_kv(parser *p, const char *key, const char *val)
{
    segment *s = &p->seg;
    int idx, i;
    const kwdef *d = kw_find(meta_keys, N_META_KEYS, key, &idx);
    if (!d)
        return fail(p, TDM_E_KEYWORD, "'%s' is not a metadata keyword (503.0-B-2 table 3-3)%s",
                    key, (!strcmp(key, "RANGE") || !strncmp(key, "ANGLE_", 6) ||
                          kw_find(other_data_keys, N_OTHER_KEYS, key, &idx))
                             ? "; data records go between DATA_START and DATA_STOP" : "");
    for (i = 0; i < s->n_seen; i++)
        if (!strcmp(s->seen[i], key))
            return fail(p, TDM_E_KEYWORD, "%s given twice in one metadata section", key);
    if (s->n_seen < MAX_SEEN)
        copy_text(s->seen[s->n_seen++], sizeof s->seen[0], key);
    if (check_value(p, d, key, val) < 0)
        return -1;
    return meta_use(p, key, idx, val);
}

/* META_STOP: the section's mandatory items and cross-checks */
static int
meta_end(parser *p)
{
    segment *s = &p->seg;
    int i, n = 0;
    if (!s->time_system)
        return fail(p, TDM_E_STRUCTURE, "metadata section from line %d has no TIME_SYSTEM "
                    "(mandatory, 503.0-B-2 table 3-3)", s->line);
    for (i = 1; i <= 5; i++)
        n += s->part[i][0] != '\0';
    if (n == 0)
        return fail(p, TDM_E_STRUCTURE, "metadata section from line %d has no PARTICIPANT_1..5 "
                    "(at least one is mandatory)", s->line);
    for (i = 0; i < s->path_len; i++)
        if (!s->part[s->path[i]][0])
            return fail(p, TDM_E_VALUE, "PATH (line %d) names participant %d, which is not "
                        "defined in this metadata section", s->path_line, s->path[i]);
    if (s->any_corr && s->corr_applied < 0)
        return fail(p, TDM_E_STRUCTURE, "CORRECTION_* given without CORRECTIONS_APPLIED = YES|NO "
                    "(required, 503.0-B-2 3.4.15.3)");
    if (s->has_start && s->has_stop && sc_time_diff(s->stop, s->start) < 0)
        return fail(p, TDM_E_VALUE, "STOP_TIME (line %d) before START_TIME (line %d)",
                    s->stop_line, s->start_line);
    return 0;
}

/* ------------------------------------------------------------------------ */
/* data section */

/* the station is the last participant of PATH, the object the one before */
static int
same_radar(parser *p, const char *what)
{
    segment *s = &p->seg;
    const char *st = s->part[s->path[s->path_len - 1]], *ob = s->part[s->path[s->path_len - 2]];
    char sn[TDM_NAME_MAX], on[TDM_NAME_MAX];
    int tag = s->tag_ref < 0 ? SC_TAG_RECEIVE : s->tag_ref;
    norm_name(st, sn, sizeof sn);
    norm_name(ob, on, sizeof on);
    if (p->tag_ref < 0) {
        copy_text(p->info->station, sizeof p->info->station, st);
        copy_text(p->info->object, sizeof p->info->object, ob);
        copy_text(p->station_norm, sizeof p->station_norm, sn);
        copy_text(p->object_norm, sizeof p->object_norm, on);
        p->tag_ref = tag;
        p->info->tag_ref = (sc_timetag_ref)tag;
        p->first_data_seg_line = s->line;
        p->info->delay_s = s->delay[s->path[s->path_len - 1]];
        return 0;
    }
    if (strcmp(sn, p->station_norm) || strcmp(on, p->object_norm))
        return fail(p, TDM_E_MERGE, "%s of %s tracking %s, but the segment from line %d is %s "
                    "tracking %s: one read takes one radar's pass of one object", what, st, ob,
                    p->first_data_seg_line, p->info->station, p->info->object);
    if (tag != p->tag_ref)
        return fail(p, TDM_E_MERGE, "TIMETAG_REF %s differs from the segment from line %d "
                    "(%s): selfcal takes one time-tag reference per pass",
                    tag ? "TRANSMIT" : "RECEIVE", p->first_data_seg_line,
                    p->tag_ref ? "TRANSMIT" : "RECEIVE");
    return 0;
}

static int
usable_range(parser *p)
{
    segment *s = &p->seg;
    if (s->mode == 1)
        return fail(p, TDM_E_UNSUPPORTED, "differenced range (MODE = SINGLE_DIFF, line %d) is "
                    "not a radar range", s->mode_line);
    if (s->path_len == 0)
        return fail(p, TDM_E_UNSUPPORTED, "RANGE needs PATH in the metadata (two-way: PATH = "
                    "1,2,1)");
    if (s->path_len != 3 || s->path[0] != s->path[2] || s->path[0] == s->path[1])
        return fail(p, TDM_E_UNSUPPORTED, "RANGE with PATH (line %d) other than a,b,a: selfcal "
                    "takes two-way radar range only", s->path_line);
    if (s->units == 2)
        return fail(p, TDM_E_UNSUPPORTED, "RANGE_UNITS = RU (line %d): range units are defined "
                    "by an ICD; give km or s", s->units_line);
    if (s->modulus != 0.0)
        return fail(p, TDM_E_UNSUPPORTED, "RANGE_MODULUS (line %d) is not 0: ambiguous range "
                    "is not resolved here", s->modulus_line);
    return same_radar(p, "RANGE");
}

static int
usable_angles(parser *p)
{
    segment *s = &p->seg;
    if (!s->angle_type[0])
        return fail(p, TDM_E_UNSUPPORTED, "ANGLE_1/ANGLE_2 need ANGLE_TYPE = AZEL in the "
                    "metadata from line %d", s->line);
    if (!ieq(s->angle_type, "AZEL"))
        return fail(p, TDM_E_UNSUPPORTED, "ANGLE_TYPE = %s (line %d) is not supported: selfcal "
                    "reads azimuth and elevation (AZEL)", s->angle_type, s->angle_line);
    if (s->mode == 1)
        return fail(p, TDM_E_UNSUPPORTED, "angles with MODE = SINGLE_DIFF (line %d)",
                    s->mode_line);
    if (s->path_len == 0)
        return fail(p, TDM_E_UNSUPPORTED, "angles need PATH in the metadata (e.g. PATH = 1,2,1:"
                    " the angles point from the last participant to the one before)");
    return same_radar(p, "angles");
}

/* chronological per keyword, and keyword/time tag unique (3.4.10, 3.4.11) */
static int
check_order(parser *p, const char *key, sc_epoch t)
{
    segment *s = &p->seg;
    int i;
    for (i = 0; i < s->n_last && strcmp(s->last[i].key, key); i++)
        ;
    if (i < s->n_last) {
        if (sc_time_diff(t, s->last[i].t) <= 0.0)
            return fail(p, TDM_E_ORDER, "%s time tag not after the previous %s (line %d): each "
                        "data type in chronological order, no repeats (503.0-B-2 3.4.10)", key,
                        key, s->last[i].line);
    } else if (i < MAX_SEEN) {
        s->n_last++;
        copy_text(s->last[i].key, sizeof s->last[i].key, key);
    } else {
        return 0;
    }
    s->last[i].t = t;
    s->last[i].line = p->lineno;
    return 0;
}

static int
add_rec(parser *p, int kind, sc_epoch t, double v)
{
    if (p->n_rec == p->cap_rec) {
        size_t cap = p->cap_rec ? 2 * p->cap_rec : 1024;
        rec *q = realloc(p->r, cap * sizeof *q);
        if (!q)
            return fail(p, TDM_E_NOMEM, "out of memory");
        p->r = q;
        p->cap_rec = cap;
    }
    p->r[p->n_rec].t = t;
    p->r[p->n_rec].v = v;
    p->r[p->n_rec].kind = kind;
    p->r[p->n_rec].line = p->lineno;
    p->n_rec++;
    return 0;
}

static int
range_value(parser *p, const char *m, double *r_m)
{
    segment *s = &p->seg;
    int rt = p->cfg.range_conv == TDM_RANGE_ROUND_TRIP;
    double c;
    if (s->units == 1) {   /* seconds of light time */
        if (number(p, "RANGE", m, 0, r_m) < 0)
            return -1;
        *r_m = (*r_m + (s->corr_applied == 0 ? s->corr[0] : 0.0)) * SC_C_M_S;
    } else {               /* km: absent RANGE_UNITS means km (table 3-3) */
        if (number(p, "RANGE", m, 3, r_m) < 0)
            return -1;
        if (s->corr_applied == 0 && s->corr[0] != 0.0)
            *r_m += s->corr[0] * 1e3;
    }
    c = rt ? 0.5 : 1.0;
    *r_m *= c;
    if (!(*r_m > 0.0))
        return fail(p, TDM_E_RANGE, "RANGE %s is not positive", m);
    if (*r_m > OBSFILE_RANGE_MAX_M)
        return fail(p, TDM_E_RANGE, "RANGE %s: %.6g m above %g m (2.6 times the Moon's "
                    "distance: a unit or scaling error?)", m, *r_m, OBSFILE_RANGE_MAX_M);
    return 0;
}

static int
angle_value(parser *p, int kind, const char *m, double *a_rad)
{
    segment *s = &p->seg;
    double deg;
    if (number(p, kind == K_ANGLE1 ? "ANGLE_1" : "ANGLE_2", m, 0, &deg) < 0)
        return -1;
    if (s->corr_applied == 0)
        deg += s->corr[kind];
    if (kind == K_ANGLE1) {
        if (deg < -180.0 || deg >= 360.0)
            return fail(p, TDM_E_ANGLE, "ANGLE_1 %s outside [-180, 360) deg (503.0-B-2 3.5.4.2)", m);
        if (deg < 0.0)
            deg += 360.0;
        if (deg >= 360.0) /* -1e-14 + 360 rounds to 360 */
            deg = 0.0;
    } else if (deg < -90.0 || deg > 90.0) {
        return fail(p, TDM_E_ANGLE, "ANGLE_2 (elevation) %s outside [-90, 90] deg", m);
    }
    *a_rad = deg * SC_DEG_RAD;
    if (kind == K_ANGLE1 && *a_rad >= 2.0 * SC_PI) /* 359.99999999999994 deg */
        *a_rad = 0.0;
    return 0;
}

static void
note_ignored(parser *p, const char *key)
{
    tdm_info *in = p->info;
    size_t n = strlen(in->ignored_types), k = strlen(key);
    const char *q = in->ignored_types;
    in->n_ignored++;
    while ((q = strstr(q, key)) != NULL) {
        if ((q == in->ignored_types || q[-1] == ',') && (q[k] == ',' || q[k] == '\0'))
            return;
        q += k;
    }
    if (n + k + 2 < sizeof in->ignored_types)
        snprintf(in->ignored_types + n, sizeof in->ignored_types - n, "%s%s", n ? "," : "", key);
}

/* a weather record, its value in the standard's unit checked (503.0-B-2
 * table 3-5: PRESSURE hPa, TEMPERATURE K, RHUMIDITY %) */
static int
add_wx(parser *p, const char *key, int k, sc_epoch t, double v)
{
    static const double lo[3] = {100.0, 180.0, 0.0}, hi[3] = {1200.0, 340.0, 100.0};
    static const char *const unit[3] = {"hPa", "K", "%"};
    if (!(v >= lo[k] && v <= hi[k]))
        return fail(p, TDM_E_VALUE, "%s %g %s outside %g..%g", key, v, unit[k], lo[k], hi[k]);
    if (p->n_wx == p->cap_wx) {
        size_t nc = p->cap_wx ? 2 * p->cap_wx : 256;
        wxrec *q = realloc(p->wx, nc * sizeof *q);
        if (!q)
            return fail(p, TDM_E_NOMEM, "out of memory");
        p->wx = q;
        p->cap_wx = nc;
    }
    p->wx[p->n_wx].t = t;
    p->wx[p->n_wx].k = k;
    p->wx[p->n_wx].v = v;
    p->n_wx++;
    p->info->n_weather++;
    return 0;
}

static int
wx_cmp(const void *a, const void *b)
{
    double d = sc_time_diff(((const wxrec *)a)->t, ((const wxrec *)b)->t);
    return d < 0 ? -1 : d > 0 ? 1 : 0;
}

/* the weather records as a met series: at each time tag the latest value
 * of each of the three, from the first tag at which all three are known */
static int
wx_series(parser *p)
{
    double cur[3] = {NAN, NAN, NAN};
    size_t i = 0;
    if (p->n_wx == 0)
        return 0;
    qsort(p->wx, p->n_wx, sizeof *p->wx, wx_cmp);
    if (!(p->d->met = malloc(p->n_wx * sizeof *p->d->met)))
        return fail(p, TDM_E_NOMEM, "out of memory");
    while (i < p->n_wx) {
        sc_epoch t = p->wx[i].t;
        while (i < p->n_wx && sc_time_diff(p->wx[i].t, t) == 0.0) {
            cur[p->wx[i].k] = p->wx[i].v;
            i++;
        }
        if (isnan(cur[0]) || isnan(cur[1]) || isnan(cur[2]))
            continue;
        p->d->met[p->d->n_met].t = t;
        p->d->met[p->d->n_met].pressure_hpa = cur[0];
        p->d->met[p->d->n_met].temperature_k = cur[1];
        p->d->met[p->d->n_met].rh_percent = cur[2];
        p->d->n_met++;
    }
    if (p->d->n_met == 0) {
        free(p->d->met);
        p->d->met = NULL;
    }
    return 0;
}

static int
data_kv(parser *p, const char *key, char *val)
{
    segment *s = &p->seg;
    char *m = val;
    int kind, idx;
    sc_epoch t;
    double v;
    while (*m && *m != ' ')
        m++;
    if (*m != ' ')
        return fail(p, TDM_E_SYNTAX, "%s: expected 'timetag measurement' after '='", key);
    *m++ = '\0';
    while (*m == ' ')
        m++;
    if (!*m || strchr(m, ' '))
        return fail(p, TDM_E_SYNTAX, "%s: expected 'timetag measurement' after '=' (two "
                    "fields, 503.0-B-2 3.4.1)", key);
    kind = !strcmp(key, "RANGE") ? K_RANGE : !strcmp(key, "ANGLE_1") ? K_ANGLE1
           : !strcmp(key, "ANGLE_2") ? K_ANGLE2 : -1;
    if (kind < 0 && !kw_find(other_data_keys, N_OTHER_KEYS, key, &idx))
        return fail(p, TDM_E_KEYWORD, "'%s' is not a data keyword (503.0-B-2 table 3-5)%s", key,
                    kw_find(meta_keys, N_META_KEYS, key, &idx)
                        ? "; metadata goes between META_START and META_STOP" : "");
    if (scan_time_any(p, key, val, &t) < 0 || check_order(p, key, t) < 0)
        return -1;
    if ((s->has_start && sc_time_diff(t, s->start) < 0) ||
        (s->has_stop && sc_time_diff(t, s->stop) > 0))
        return fail(p, TDM_E_TIME, "%s time tag %s outside this segment's START_TIME..STOP_TIME",
                    key, val);
    s->n_records++;
    if (kind < 0) {
        int w = !strcmp(key, "PRESSURE") ? 0 : !strcmp(key, "TEMPERATURE") ? 1
                : !strcmp(key, "RHUMIDITY") ? 2 : -1;
        if (number(p, key, m, 0, &v) < 0)
            return -1;
        if (w < 0) {
            note_ignored(p, key);
            return 0;
        }
        return add_wx(p, key, w, t, v);
    }
    if (!s->usable_checked[kind > 0]) {
        if ((kind == K_RANGE ? usable_range(p) : usable_angles(p)) < 0)
            return -1;
        s->usable_checked[kind > 0] = 1;
    }
    if ((kind == K_RANGE ? range_value(p, m, &v) : angle_value(p, kind, m, &v)) < 0)
        return -1;
    return add_rec(p, kind, t, v);
}

/* ------------------------------------------------------------------------ */
/* lines */

static int
structural(parser *p, const char *w)
{
    static const char *const expect[] = {"CCSDS_TDM_VERS", "", "META_START", "META_STOP",
                                         "DATA_START", "DATA_STOP"};
    int want = !strcmp(w, "META_START") ? ST_BODY : !strcmp(w, "META_STOP") ? ST_META
               : !strcmp(w, "DATA_START") ? ST_BETWEEN : ST_DATA;
    int ok = p->state == want || (want == ST_BODY && p->state == ST_HEADER);
    if (!ok)
        return fail(p, TDM_E_STRUCTURE, "%s out of place: expected %s here", w,
                    p->state == ST_HEADER ? "a header keyword or META_START" : expect[p->state]);
    switch (want) {
    case ST_BODY:
        if (p->state == ST_HEADER && (!p->have_creation || !p->have_originator))
            return fail(p, TDM_E_STRUCTURE, "header without %s (mandatory, 503.0-B-2 table 3-2)",
                        !p->have_creation ? "CREATION_DATE" : "ORIGINATOR");
        segment_begin(p);
        p->state = ST_META;
        return 0;
    case ST_META:
        p->state = ST_BETWEEN;
        return meta_end(p);
    case ST_BETWEEN:
        p->seg.data_line = p->lineno;
        p->state = ST_DATA;
        return 0;
    default:
        if (p->seg.n_records == 0)
            return fail(p, TDM_E_EMPTY, "data section from line %d has no tracking data record "
                        "(at least one, 503.0-B-2 3.1.3)", p->seg.data_line);
        p->info->n_segments++;
        p->state = ST_BODY;
        return 0;
    }
}

static int
comment(parser *p, const char *text)
{
    if (p->state == ST_VERS)
        return fail(p, TDM_E_STRUCTURE, "COMMENT before CCSDS_TDM_VERS (the first line must be "
                    "the version, 503.0-B-2 3.2.1)");
    if (p->state == ST_BODY || p->state == ST_BETWEEN)
        return fail(p, TDM_E_STRUCTURE, "COMMENT outside a header, metadata or data section "
                    "(503.0-B-2 4.5.2)");
    return p->state == ST_HEADER ? header_comment(p, text) : 0;
}

/* split "KEYWORD = value" (blanks around '=' optional, 4.2.5) */
static int
keyword_line(parser *p, char *line)
{
    char *eq = strchr(line, '='), *k, *v, *e;
    if (!eq)
        return fail(p, TDM_E_SYNTAX, "expected 'KEYWORD = value', COMMENT or a section keyword");
    for (e = eq; e > line && e[-1] == ' '; e--)
        ;
    *e = '\0';
    k = line;
    for (v = eq + 1; *v == ' '; v++)
        ;
    if (!*k)
        return fail(p, TDM_E_SYNTAX, "no keyword before '='");
    if (strspn(k, "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != strlen(k))
        return fail(p, TDM_E_SYNTAX, "keyword '%s': keywords are upper case letters, digits and "
                    "'_', no blanks (503.0-B-2 4.2.6)", k);
    if (!*v)
        return fail(p, TDM_E_SYNTAX, "%s: empty value (503.0-B-2 4.3.1)", k);
    switch (p->state) {
    case ST_VERS: return version_kv(p, k, v);
    case ST_HEADER: return header_kv(p, k, v);
    case ST_META: return meta_kv(p, k, v);
    case ST_DATA: return data_kv(p, k, v);
    default:
        return fail(p, TDM_E_STRUCTURE, "'%s' outside a section: expected %s", k,
                    p->state == ST_BODY ? "META_START" : "DATA_START");
    }
}

static int
is_word(const char *line, const char *w)
{
    size_t n = strlen(w);
    return !strncmp(line, w, n) && (line[n] == '\0' || line[n] == ' ' || line[n] == '=');
}

static int
feed_line(parser *p, const char *raw, size_t len)
{
    char line[TDM_LINE_MAX + 1], *s, *e;
    size_t i;
    static const char *const words[] = {"META_START", "META_STOP", "DATA_START", "DATA_STOP"};
    if (len > TDM_LINE_MAX)
        return fail(p, TDM_E_SYNTAX, "line of %zu characters: at most %d (503.0-B-2 4.2.1)",
                    len, TDM_LINE_MAX);
    for (i = 0; i < len; i++) {
        unsigned char c = (unsigned char)raw[i];
        if (c < 0x20 || c > 0x7e)
            return fail(p, TDM_E_SYNTAX, "byte 0x%02x at column %zu: only printable ASCII and "
                        "blanks are allowed (503.0-B-2 4.2.1)", c, i + 1);
    }
    memcpy(line, raw, len);
    line[len] = '\0';
    for (s = line; *s == ' '; s++)
        ;
    for (e = s + strlen(s); e > s && e[-1] == ' '; e--)
        ;
    *e = '\0';
    if (!*s)
        return 0; /* blank lines anywhere (4.2.10) */
    if (!strncmp(s, "COMMENT", 7) && (s[7] == '\0' || s[7] == ' '))
        return comment(p, s + 7 + (s[7] == ' '));
    for (i = 0; i < 4; i++)
        if (is_word(s, words[i])) {
            if (strcmp(s, words[i]))
                return fail(p, TDM_E_SYNTAX, "%s must be alone on its line", words[i]);
            return structural(p, words[i]);
        }
    return keyword_line(p, s);
}

/* ------------------------------------------------------------------------ */
/* merging the records into observations */

static int
rec_cmp(const void *a, const void *b)
{
    const rec *x = a, *y = b;
    if (x->t.s != y->t.s)
        return x->t.s < y->t.s ? -1 : 1;
    if (x->t.f != y->t.f)
        return x->t.f < y->t.f ? -1 : 1;
    if (x->kind != y->kind)
        return x->kind - y->kind;
    return x->line - y->line;
}

static int
merge_group(parser *p, const rec *g, size_t n, sc_obs *o)
{
    const rec *have[3] = {NULL, NULL, NULL};
    size_t i;
    memset(o, 0, sizeof *o);
    o->t = g[0].t;
    for (i = 0; i < n; i++) {
        if (have[g[i].kind]) {
            p->lineno = g[i].line;
            return fail(p, TDM_E_MERGE, "a second %s at the time tag of line %d (another "
                        "segment): one value per time tag", g[i].kind == K_RANGE ? "RANGE"
                        : g[i].kind == K_ANGLE1 ? "ANGLE_1" : "ANGLE_2", have[g[i].kind]->line);
        }
        have[g[i].kind] = &g[i];
    }
    if (!have[K_ANGLE1] != !have[K_ANGLE2]) {
        p->lineno = (have[K_ANGLE1] ? have[K_ANGLE1] : have[K_ANGLE2])->line;
        return fail(p, TDM_E_MERGE, "%s without %s at the same time tag: azimuth and elevation "
                    "come in pairs", have[K_ANGLE1] ? "ANGLE_1" : "ANGLE_2",
                    have[K_ANGLE1] ? "ANGLE_2" : "ANGLE_1");
    }
    if (have[K_RANGE])
        o->range_m = have[K_RANGE]->v;
    else
        o->flags |= SC_OBS_NO_RANGE;
    if (have[K_ANGLE1]) {
        o->az_rad = have[K_ANGLE1]->v;
        o->el_rad = have[K_ANGLE2]->v;
        p->info->n_angle++;
    } else {
        o->flags |= SC_OBS_NO_ANGLES;
    }
    p->info->n_range += have[K_RANGE] != NULL;
    p->info->n_range_only += (o->flags & SC_OBS_NO_ANGLES) != 0;
    p->info->n_angles_only += (o->flags & SC_OBS_NO_RANGE) != 0;
    return 0;
}

static int
merge(parser *p)
{
    size_t i = 0, j, n = 0;
    obsfile_data *d = p->d;
    if (p->n_rec == 0) {
        p->lineno = 0;
        return fail(p, TDM_E_EMPTY, "no RANGE, ANGLE_1 or ANGLE_2 record in %d segment(s)%s%s",
                    p->info->n_segments, p->info->n_ignored ? ": only " : "",
                    p->info->ignored_types);
    }
    qsort(p->r, p->n_rec, sizeof *p->r, rec_cmp);
    d->obs = malloc(p->n_rec * sizeof *d->obs);
    if (!d->obs)
        return fail(p, TDM_E_NOMEM, "out of memory");
    d->cap = p->n_rec;
    while (i < p->n_rec) {
        for (j = i + 1; j < p->n_rec && p->r[j].t.s == p->r[i].t.s && p->r[j].t.f == p->r[i].t.f;
             j++)
            ;
        if (merge_group(p, p->r + i, j - i, &d->obs[n]) < 0)
            return -1;
        n++;
        i = j;
    }
    d->n = n;
    return 0;
}

/* tdm_* metadata entries describing the message (docs/tdm.md) */
static int
add_info_meta(parser *p)
{
    obsfile_meta *m = &p->d->meta;
    const tdm_info *in = p->info;
    int st = 0;
    static const char *const cols[4] = {"utc", "range_m", "az_deg", "el_deg"};
    int i;
    st |= obsfile_meta_add(m, "tdm", "version=%s segments=%d range=%s", in->version,
                           in->n_segments, p->cfg.range_conv == TDM_RANGE_ROUND_TRIP
                                               ? "round_trip" : "half_round_trip");
    st |= obsfile_meta_add(m, "tdm_originator", "%s", in->originator);
    st |= obsfile_meta_add(m, "tdm_creation_date", "%s", in->creation_date);
    if (in->message_id[0])
        st |= obsfile_meta_add(m, "tdm_message_id", "%s", in->message_id);
    st |= obsfile_meta_add(m, "tdm_station", "%s", in->station);
    st |= obsfile_meta_add(m, "tdm_object", "%s", in->object);
    st |= obsfile_meta_add(m, "timetag_ref", "%s", in->tag_ref == SC_TAG_TRANSMIT ? "transmit"
                                                                                  : "receive");
    m->n_columns = 4;
    for (i = 0; i < 4; i++)
        copy_text(m->column[i], sizeof m->column[i], cols[i]);
    if (st) {
        p->lineno = 0;
        return fail(p, TDM_E_META, "metadata table full (%d entries)", OBSFILE_MAX_META);
    }
    return 0;
}

static int
finish(parser *p)
{
    int last = p->lineno;
    if (p->state == ST_VERS)
        return fail(p, TDM_E_EMPTY, "no CCSDS_TDM_VERS line: empty or not a TDM");
    if (p->state == ST_META || p->state == ST_BETWEEN) {
        p->lineno = p->seg.line;
        return fail(p, TDM_E_STRUCTURE, "%s (the file ends at line %d)", p->state == ST_META
                    ? "META_START without META_STOP" : "metadata section without DATA_START "
                    "after it", last);
    }
    if (p->state == ST_DATA) {
        p->lineno = p->seg.data_line;
        return fail(p, TDM_E_STRUCTURE, "DATA_START without DATA_STOP (the file ends at line "
                    "%d)", last);
    }
    if (p->info->n_segments == 0)
        return fail(p, TDM_E_EMPTY, "no segment (META_START ... DATA_STOP) after the header");
    if (merge(p) < 0 || wx_series(p) < 0)
        return -1;
    return add_info_meta(p);
}

void
tdm_read_defaults(tdm_read_config *c)
{
    memset(c, 0, sizeof *c);
    c->range_conv = TDM_RANGE_HALF_ROUND_TRIP;
}

/* the next line [*start, end) and where the one after begins; a line ends
 * at CR, LF, CR LF or LF CR (503.0-B-2 4.2.11) */
static size_t
next_line(const char *buf, size_t len, size_t pos, size_t *next)
{
    size_t e = pos;
    while (e < len && buf[e] != '\n' && buf[e] != '\r')
        e++;
    *next = e;
    if (e < len) {
        (*next)++;
        if (*next < len && (buf[*next] == '\n' || buf[*next] == '\r') && buf[*next] != buf[e])
            (*next)++;
    }
    return e;
}

int
tdm_read_buffer(const char *buf, size_t len, const char *name, const sc_leap_table *lt,
                const tdm_read_config *cfg, obsfile_data *d, tdm_info *info, tdm_error *err)
{
    parser p;
    tdm_info local;
    tdmxml_kvn xml;
    size_t pos = 0;
    int st = 0;
    memset(&p, 0, sizeof p);
    memset(&xml, 0, sizeof xml);
    p.name = name ? name : "(buffer)";
    p.lt = lt;
    if (cfg)
        p.cfg = *cfg;
    else
        tdm_read_defaults(&p.cfg);
    p.d = d;
    p.info = info ? info : &local;
    p.err = err;
    p.tag_ref = -1;
    memset(p.info, 0, sizeof *p.info);
    memset(err, 0, sizeof *err);
    obsfile_free(d);
    if (tdmxml_is_xml(buf, len)) {
        /* the XML form: its KVN lines through the same reader */
        char m[TDM_MSG_MAX - 256];
        int xl = 0;
        if (memchr(buf, '\0', len) || tdmxml_to_kvn(buf, len, p.name, &xml, m, sizeof m, &xl) < 0) {
            p.lineno = 0;
            err->kind = TDM_E_SYNTAX;
            err->line = xl;
            if (xl > 0)
                snprintf(err->msg, sizeof err->msg, "%s:%d: %s", p.name, xl,
                         memchr(buf, '\0', len) ? "a NUL byte" : m);
            else
                snprintf(err->msg, sizeof err->msg, "%s: %s", p.name,
                         memchr(buf, '\0', len) ? "a NUL byte" : m);
            return -1;
        }
        buf = xml.text;
        len = xml.len;
        p.linemap = xml.line;
        p.n_linemap = xml.n;
    } else if (len >= 3 && !memcmp(buf, "\xef\xbb\xbf", 3)) {
        pos = 3; /* a UTF-8 byte-order mark some editors add */
    }
    while (pos < len && st == 0) {
        size_t next, e = next_line(buf, len, pos, &next);
        p.lineno++;
        st = feed_line(&p, buf + pos, e - pos);
        pos = next;
    }
    if (st == 0)
        st = finish(&p);
    free(p.r);
    free(p.wx);
    tdmxml_free(&xml);
    if (st < 0) {
        obsfile_free(d);
        return -1;
    }
    return d->n_leap_stale > 0 ? 1 : 0;
}

int
tdm_read_stream(FILE *f, const char *name, const sc_leap_table *lt, const tdm_read_config *cfg,
                obsfile_data *d, tdm_info *info, tdm_error *err)
{
    char *buf = NULL;
    size_t len = 0, cap = 0;
    int st;
    for (;;) {
        size_t got;
        if (len == cap) {
            char *q;
            if (cap >= (size_t)TDM_MAX_BYTES) {
                free(buf);
                obsfile_free(d);
                err->kind = TDM_E_IO;
                err->line = 0;
                snprintf(err->msg, sizeof err->msg, "%s: larger than %ld bytes", name,
                         TDM_MAX_BYTES);
                return -1;
            }
            cap = cap ? 2 * cap : 65536;
            q = realloc(buf, cap);
            if (!q) {
                free(buf);
                obsfile_free(d);
                err->kind = TDM_E_NOMEM;
                err->line = 0;
                snprintf(err->msg, sizeof err->msg, "%s: out of memory", name);
                return -1;
            }
            buf = q;
        }
        got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        free(buf);
        obsfile_free(d);
        err->kind = TDM_E_IO;
        err->line = 0;
        snprintf(err->msg, sizeof err->msg, "%s: read error: %s", name, strerror(errno));
        return -1;
    }
    st = tdm_read_buffer(buf ? buf : "", len, name, lt, cfg, d, info, err);
    free(buf);
    return st;
}

int
tdm_read(const char *path, const sc_leap_table *lt, const tdm_read_config *cfg, obsfile_data *d,
         tdm_info *info, tdm_error *err)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    int st;
    if (!f) {
        obsfile_free(d);
        err->kind = TDM_E_IO;
        err->line = 0;
        snprintf(err->msg, sizeof err->msg, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    st = tdm_read_stream(f, path, lt, cfg, d, info, err);
    if (f != stdin)
        fclose(f);
    return st;
}

/* ------------------------------------------------------------------------ */
/* writer */

void
tdm_write_defaults(tdm_write_config *c)
{
    memset(c, 0, sizeof *c);
    c->originator = "SELFCAL";
    c->station = "RADAR";
    c->object = "UNKNOWN";
    c->tag_ref = SC_TAG_RECEIVE;
    c->range_units = TDM_UNITS_KM;
    c->range_conv = TDM_RANGE_HALF_ROUND_TRIP;
    c->segment_gap_s = 60.0;
}

static int
wfail(tdm_error *err, const char *name, tdm_errkind kind, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int
wfail(tdm_error *err, const char *name, tdm_errkind kind, const char *fmt, ...)
{
    char what[TDM_MSG_MAX - 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    err->kind = kind;
    err->line = 0;
    snprintf(err->msg, sizeof err->msg, "%s: %s", name, what);
    return -1;
}

static int64_t
epoch_ns(sc_epoch t)
{
    return t.s * INT64_C(1000000000) + (int64_t)floor(t.f * 1e9 + 0.5);
}

/* printable ASCII, no leading/trailing blank, fits a line with room */
static int
storable(const char *s, size_t max)
{
    size_t i, n = strlen(s);
    if (n == 0 || n > max || s[0] == ' ' || s[n - 1] == ' ')
        return 0;
    for (i = 0; i < n; i++)
        if ((unsigned char)s[i] < 0x20 || (unsigned char)s[i] > 0x7e)
            return 0;
    return 1;
}

static int
check_write(const tdm_write_config *c, const char *name, const sc_leap_table *lt,
            const obsfile_meta *meta, const sc_obs *obs, size_t n, tdm_error *err)
{
    size_t i;
    int64_t prev = 0;
    const char *txt[3] = {c->originator, c->station, c->object};
    static const char *const what[3] = {"originator", "station name", "object name"};
    if (c->tag_ref != SC_TAG_RECEIVE && c->tag_ref != SC_TAG_TRANSMIT)
        return wfail(err, name, TDM_E_UNSUPPORTED, "a TDM tags at reception or transmission "
                     "(TIMETAG_REF); bounce-time tags cannot be written");
    for (i = 0; i < 3; i++)
        if (!txt[i] || !storable(txt[i], 100))
            return wfail(err, name, TDM_E_META, "%s '%s' is not printable ASCII of 1..100 "
                         "characters without leading or trailing blanks", what[i],
                         txt[i] ? txt[i] : "(null)");
    if (c->message_id && !storable(c->message_id, 100))
        return wfail(err, name, TDM_E_META, "message id is not printable ASCII of 1..100 chars");
    for (i = 0; meta && i < (size_t)meta->n; i++)
        if (strlen(meta->e[i].key) + strlen(meta->e[i].value) + 10 > TDM_LINE_MAX ||
            (meta->e[i].value[0] && !storable(meta->e[i].value, TDM_LINE_MAX)))
            return wfail(err, name, TDM_E_META, "metadata '%s' does not fit a COMMENT line "
                         "(printable ASCII, %d characters)", meta->e[i].key, TDM_LINE_MAX);
    if (n == 0)
        return wfail(err, name, TDM_E_EMPTY, "no observation to write");
    for (i = 0; i < n; i++) {
        const sc_obs *o = &obs[i];
        char utc[64];
        int64_t ns;
        int year;
        if (!isfinite(o->range_m) || !isfinite(o->az_rad) || !isfinite(o->el_rad) ||
            !isfinite(o->t.f))
            return wfail(err, name, TDM_E_NUMBER, "observation %zu: a value is not finite", i + 1);
        /* the date first: epoch_ns overflows int64 after 2292 */
        if (obsfile_format_utc(lt, o->t, utc, sizeof utc) < 0 || !obsfile_year_ok(utc, &year))
            return wfail(err, name, TDM_E_TIME, "observation %zu: time tag outside the "
                         "supported years %d..%d", i + 1, OBSFILE_YEAR_MIN, OBSFILE_YEAR_MAX);
        ns = epoch_ns(o->t);
        if ((o->flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) == (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            return wfail(err, name, TDM_E_EMPTY, "observation %zu has neither range nor angles",
                         i + 1);
        if (!(o->flags & SC_OBS_NO_RANGE) && !(o->range_m >= 0.5e-6))
            return wfail(err, name, TDM_E_RANGE, "observation %zu: range %.17g m is not "
                         "positive", i + 1, o->range_m);
        /* the reader bounds the range after halving a round trip: this number */
        if (!(o->flags & SC_OBS_NO_RANGE) && o->range_m > OBSFILE_RANGE_MAX_M)
            return wfail(err, name, TDM_E_RANGE, "observation %zu: range %.17g m above %g m",
                         i + 1, o->range_m, OBSFILE_RANGE_MAX_M);
        if (!(o->flags & SC_OBS_NO_ANGLES) && fabs(o->el_rad / SC_DEG_RAD) > 90.0 + 0.5e-12)
            return wfail(err, name, TDM_E_ANGLE, "observation %zu: elevation %.12f deg outside "
                         "[-90, 90]", i + 1, o->el_rad / SC_DEG_RAD);
        if (i > 0 && ns <= prev)
            return wfail(err, name, TDM_E_ORDER, "observation %zu: time tag not after the "
                         "previous one at 1 ns", i + 1);
        prev = ns;
    }
    return 0;
}

/* a UTC tag as the CSV writer prints it (3..9 digits), without the 'Z' */
static int
tag_text(const sc_leap_table *lt, sc_epoch t, char *buf, size_t n)
{
    int st = obsfile_format_utc(lt, t, buf, n);
    char *z = strchr(buf, 'Z');
    if (st >= 0 && z)
        *z = '\0';
    return st;
}

static int
skip_meta_key(const char *k)
{
    return !strcmp(k, "format") || !strncmp(k, "tdm", 3) || !strcmp(k, "timetag_ref");
}

static void
write_header(FILE *f, const tdm_write_config *c, const obsfile_meta *meta)
{
    char now[32];
    int i;
    fprintf(f, "CCSDS_TDM_VERS = 2.0\n");
    for (i = 0; meta && i < meta->n; i++)
        if (!skip_meta_key(meta->e[i].key))
            fprintf(f, "COMMENT %s: %s\n", meta->e[i].key, meta->e[i].value);
    if (!c->creation_date) {
        time_t t = time(NULL);
        struct tm tmv, *g = gmtime(&t);
        if (g)
            tmv = *g;
        else
            memset(&tmv, 0, sizeof tmv);
        strftime(now, sizeof now, "%Y-%m-%dT%H:%M:%S", &tmv);
    }
    fprintf(f, "CREATION_DATE = %s\n", c->creation_date ? c->creation_date : now);
    fprintf(f, "ORIGINATOR = %s\n", c->originator);
    if (c->message_id)
        fprintf(f, "MESSAGE_ID = %s\n", c->message_id);
}

static void
write_meta(FILE *f, const tdm_write_config *c, const char *t0, const char *t1)
{
    int s = c->range_units == TDM_UNITS_S, rt = c->range_conv == TDM_RANGE_ROUND_TRIP;
    fprintf(f, "\nMETA_START\n");
    fprintf(f, "COMMENT two-way radar range, RANGE = %s%s (selfcal, docs/tdm.md)\n",
            s ? "" : "c ", rt ? "(t_r - t_t)" : "(t_r - t_t) / 2");
    fprintf(f, "TIME_SYSTEM = UTC\nSTART_TIME = %s\nSTOP_TIME = %s\n", t0, t1);
    fprintf(f, "PARTICIPANT_1 = %s\nPARTICIPANT_2 = %s\n", c->station, c->object);
    fprintf(f, "MODE = SEQUENTIAL\nPATH = 1,2,1\n");
    fprintf(f, "TIMETAG_REF = %s\n", c->tag_ref == SC_TAG_TRANSMIT ? "TRANSMIT" : "RECEIVE");
    fprintf(f, "RANGE_UNITS = %s\nANGLE_TYPE = AZEL\nMETA_STOP\n\nDATA_START\n", s ? "s" : "km");
}

static double
az_deg_out(double az_rad)
{
    double a = sc_wrap_2pi(az_rad) / SC_DEG_RAD;
    return a >= 360.0 - 0.5e-12 ? 0.0 : a;
}

/*
 * Metres printed as the CSV prints them (%.6f), then the decimal point
 * moved three places: the km text is the same decimal number, so reading
 * it back (scan_number shifts the exponent the other way) gives the same
 * double as the CSV, with no rounding of a product r * 1e-3 in between.
 */
static int
km_text(double r_m, char *buf, size_t n)
{
    char m[64], ip[72];
    const char *dot;
    int len, k, pad, w;
    if (!isfinite(r_m) || r_m < 0.0)
        return -1;
    len = snprintf(m, sizeof m, "%.6f", r_m);
    if (len < 0 || (size_t)len >= sizeof m || !(dot = strchr(m, '.')))
        return -1;     /* above 1e56 m: the writer's check stops it long before */
    k = (int)(dot - m);               /* digits before the point, >= 1 */
    pad = k < 4 ? 4 - k : 0;          /* 12.5 m -> "0012" -> 0.012 km */
    w = snprintf(ip, sizeof ip, "%.*s%.*s", pad, "000", k, m);
    if (w < 4 || (size_t)w >= sizeof ip)
        return -1;
    len = snprintf(buf, n, "%.*s.%s%s", w - 3, ip, ip + w - 3, dot + 1);
    return len < 0 || (size_t)len >= n ? -1 : 0;
}

static int
write_record(FILE *f, const tdm_write_config *c, const char *tag, const sc_obs *o)
{
    double k = c->range_conv == TDM_RANGE_ROUND_TRIP ? 2.0 : 1.0;
    char km[96];
    if (!(o->flags & SC_OBS_NO_RANGE)) {
        if (c->range_units == TDM_UNITS_S)
            fprintf(f, "RANGE = %s %.16e\n", tag, k * o->range_m / SC_C_M_S);
        else if (km_text(k * o->range_m, km, sizeof km) < 0)
            return -1;
        else
            fprintf(f, "RANGE = %s %s\n", tag, km);
    }
    if (!(o->flags & SC_OBS_NO_ANGLES)) {
        fprintf(f, "ANGLE_1 = %s %.12f\n", tag, az_deg_out(o->az_rad));
        fprintf(f, "ANGLE_2 = %s %.12f\n", tag, o->el_rad / SC_DEG_RAD);
    }
    return 0;
}

int
tdm_write(FILE *f, const char *name, const sc_leap_table *lt, const tdm_write_config *cfg,
          const obsfile_meta *meta, const sc_obs *obs, size_t n, tdm_error *err)
{
    tdm_write_config c;
    size_t i = 0;
    int stale = 0;
    if (cfg)
        c = *cfg;
    else
        tdm_write_defaults(&c);
    memset(err, 0, sizeof *err);
    if (check_write(&c, name, lt, meta, obs, n, err) < 0)
        return -1;
    if (c.creation_date) {
        sc_epoch t;
        char iso[96];
        snprintf(iso, sizeof iso, "%sZ", c.creation_date);
        if (strlen(c.creation_date) > 60 || sc_time_from_iso(lt, iso, &t) < 0)
            return wfail(err, name, TDM_E_TIME, "creation date '%s' is not "
                         "YYYY-MM-DDThh:mm:ss[.f] UTC (no 'Z')", c.creation_date);
    }
    write_header(f, &c, meta);
    while (i < n) {
        size_t j = i + 1, k;
        char t0[64], t1[64];
        while (j < n && !(c.segment_gap_s > 0 && sc_time_diff(obs[j].t, obs[j - 1].t) > c.segment_gap_s))
            j++;
        if (tag_text(lt, obs[i].t, t0, sizeof t0) < 0 || tag_text(lt, obs[j - 1].t, t1, sizeof t1) < 0)
            return wfail(err, name, TDM_E_TIME, "observation %zu: cannot format its time tag",
                         i + 1);
        write_meta(f, &c, t0, t1);
        for (k = i; k < j; k++) {
            char tag[64];
            int st = tag_text(lt, obs[k].t, tag, sizeof tag);
            if (st < 0)
                return wfail(err, name, TDM_E_TIME, "observation %zu: cannot format its time "
                             "tag: %s", k + 1, sc_strerror(st));
            stale |= st == SC_WARN_LEAP_STALE;
            if (write_record(f, &c, tag, &obs[k]) < 0)
                return wfail(err, name, TDM_E_RANGE, "observation %zu: range %.17g m cannot "
                             "be written in km", k + 1, obs[k].range_m);
        }
        fprintf(f, "DATA_STOP\n");
        i = j;
    }
    if (fflush(f) != 0 || ferror(f))
        return wfail(err, name, TDM_E_IO, "write error: %s", strerror(errno));
    return stale ? 1 : 0;
}

int
tdm_write_xml(FILE *f, const char *name, const sc_leap_table *lt, const tdm_write_config *cfg,
              const obsfile_meta *meta, const sc_obs *obs, size_t n, tdm_error *err)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    int st;
    if (!m) {
        err->kind = TDM_E_NOMEM;
        err->line = 0;
        snprintf(err->msg, sizeof err->msg, "%s: out of memory", name);
        return -1;
    }
    st = tdm_write(m, name, lt, cfg, meta, obs, n, err);
    if (fclose(m) != 0 && st >= 0) {
        err->kind = TDM_E_NOMEM;
        snprintf(err->msg, sizeof err->msg, "%s: out of memory", name);
        st = -1;
    }
    if (st >= 0 && tdmxml_from_kvn(buf, len, f) < 0) {
        err->kind = TDM_E_IO;
        err->line = 0;
        snprintf(err->msg, sizeof err->msg, "%s: write error", name);
        st = -1;
    }
    free(buf);
    return st;
}
