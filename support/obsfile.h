/*
 * obsfile.h - the plain observation CSV (docs/obs-format.md): reader and
 * writer for the tools.
 *
 *   # key: value          '#' lines above the header; "key: value" lines
 *   # free comment         are kept as metadata, others are comments
 *   utc,range_m,az_deg,el_deg[,more columns...]
 *   2026-03-01T04:00:16.500Z,2779870.304225,158.424865042598,4.831639975761
 *
 * The reader is strict: it stops at the first bad line and reports the
 * file, the line number and what is wrong; a reader that skips bad lines
 * does not exist here.  Columns after the fourth are allowed (their names
 * are kept, their values must be present but are not interpreted).
 *
 * Tools code (not lib/): it may allocate and do I/O.  Prefix obsfile_.
 */
#ifndef SELFCAL_TOOLS_OBSFILE_H
#define SELFCAL_TOOLS_OBSFILE_H

#include <stddef.h>
#include <stdio.h>

#include "selfcal/obsmodel.h"
#include "selfcal/passdet.h"
#include "selfcal/prep.h"
#include "selfcal/time.h"

#define OBSFILE_MAX_META 128
#define OBSFILE_KEY_MAX 40
#define OBSFILE_VALUE_MAX 512
#define OBSFILE_MAX_COLUMNS 32
#define OBSFILE_LINE_MAX 4096
#define OBSFILE_MSG_MAX 768

/*
 * What the readers and writers take as physically possible (docs/obs-format.md):
 * a range in (0, OBSFILE_RANGE_MAX_M] m - 1e9 m is 2.6 times the Moon's
 * distance, beyond every target a ground radar tracks (LEO to GEO and
 * cislunar space), while a larger number is a unit or scaling error (and
 * the %.6f text of 1e40 m is 47 digits long); dates in the years
 * OBSFILE_YEAR_MIN..OBSFILE_YEAR_MAX - UTC with leap seconds starts on
 * 1972-01-01, and 2100 keeps every epoch far inside the 1 ns integer
 * arithmetic of the writers (int64 nanoseconds since 2000 end in 2292).
 */
#define OBSFILE_RANGE_MAX_M 1e9
#define OBSFILE_YEAR_MIN 1972
#define OBSFILE_YEAR_MAX 2100

/* metadata: the '# key: value' lines and the header's column names */
typedef struct {
    int n;
    struct {
        char key[OBSFILE_KEY_MAX];
        char value[OBSFILE_VALUE_MAX];
        int line;                    /* where it was read, 0 if set in code */
    } e[OBSFILE_MAX_META];
    int n_columns;                   /* >= 4 once a header was read */
    char column[OBSFILE_MAX_COLUMNS][OBSFILE_KEY_MAX];
} obsfile_meta;

/* what was wrong (reader and writer) */
typedef enum {
    OBSFILE_OK = 0,
    OBSFILE_E_IO,          /* cannot open / read / write */
    OBSFILE_E_NOMEM,
    OBSFILE_E_HEADER,      /* header missing or not utc,range_m,az_deg,el_deg */
    OBSFILE_E_MALFORMED,   /* line too long, empty line, comment after the
                              header, stray characters */
    OBSFILE_E_FIELDS,      /* wrong number of fields / empty field */
    OBSFILE_E_TIME,        /* time tag not ISO-8601 UTC with 'Z' */
    OBSFILE_E_NUMBER,      /* a value that is not a number */
    OBSFILE_E_NONFINITE,   /* NaN or infinity */
    OBSFILE_E_ORDER,       /* time tag not after the previous one */
    OBSFILE_E_ANGLE,       /* az outside [0, 360) or el outside [-90, 90] */
    OBSFILE_E_RANGE,       /* range <= 0 or above OBSFILE_RANGE_MAX_M */
    OBSFILE_E_EMPTY,       /* no observation after the header */
    OBSFILE_E_META         /* metadata table full / key too long (writer) */
} obsfile_errkind;

typedef struct {
    obsfile_errkind kind;
    int line;                        /* 1-based; 0 when not tied to a line */
    char msg[OBSFILE_MSG_MAX];       /* "NAME:LINE: what is wrong" */
} obsfile_error;

/* a file read into memory */
typedef struct {
    sc_obs *obs;                     /* malloc'd, n entries, time order */
    size_t n, cap;
    obsfile_meta meta;
    int n_leap_stale;                /* tags past the leap table's validity */
    sc_prep_met *met;                /* a TDM's weather records (PRESSURE,
                                        TEMPERATURE, RHUMIDITY) as a met
                                        series, NULL otherwise (freed by
                                        obsfile_free) */
    int n_met;
} obsfile_data;

/* obsfile_data_init / obsfile_free - empty set; release the array */
void obsfile_data_init(obsfile_data *d);
void obsfile_free(obsfile_data *d);

/*
 * obsfile_read - read a whole observation file.
 * Given: path; lt the leap-second table for UTC -> TAI (NULL: ERFA's).
 * Returned: *d, which must have been set up by obsfile_data_init (or hold
 * an earlier read: it is freed and reset first).
 * Return: 0 ok, 1 ok but some tags are past the leap table
 * (d->n_leap_stale > 0: no new leap second assumed), -1 error (*err set;
 * *d emptied).
 */
int obsfile_read(const char *path, const sc_leap_table *lt, obsfile_data *d,
                 obsfile_error *err);

/* the same from an open stream (name is used in messages) and from text
 * in memory (lines separated by '\n'; a final newline is optional) */
int obsfile_read_stream(FILE *f, const char *name, const sc_leap_table *lt,
                        obsfile_data *d, obsfile_error *err);
int obsfile_read_text(const char *text, const char *name, const sc_leap_table *lt,
                      obsfile_data *d, obsfile_error *err);

/*
 * obsfile_write - write meta (may be NULL) as '# key: value' lines, the
 * header, and the observations: UTC with 3..9 fractional digits (as many
 * as the value rounded to 1 ns needs), range %.6f m, angles %.12f deg.
 * Every record is checked with the reader's rules first (finite, range in
 * (0, OBSFILE_RANGE_MAX_M], az in [0, 360), el in [-90, 90], a date in the
 * supported years, strictly increasing after rounding to 1 ns): nothing is written if one fails (err names the observation index).
 * Return: 0 ok, 1 ok with tags past the leap table, -1 error.
 */
int obsfile_write(FILE *f, const char *name, const sc_leap_table *lt,
                  const obsfile_meta *meta, const sc_obs *obs, size_t n,
                  obsfile_error *err);

/* metadata helpers: reset; append key with a printf-formatted value
 * (0 ok, -1 table full or key invalid); first value of key or NULL */
void obsfile_meta_init(obsfile_meta *m);
int obsfile_meta_add(obsfile_meta *m, const char *key, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
const char *obsfile_meta_get(const obsfile_meta *m, const char *key);

/*
 * obsfile_meta_number - the number after "field=" in the value of key,
 * e.g. key "station", field "lat_deg" in "lat_deg=40 lon_deg=116 h_m=50".
 * Return: 0 found, -1 key or field absent or not a finite number.
 */
int obsfile_meta_number(const obsfile_meta *m, const char *key, const char *field,
                        double *x);

/*
 * obsfile_format_double - shortest of %.15g, %.16g, %.17g that reads back
 * to the same double (for lossless metadata).  buf of n >= 32 bytes.
 */
void obsfile_format_double(double x, char *buf, size_t n);

/*
 * obsfile_format_utc - an epoch as UTC ISO-8601 with 'Z' and 3..9
 * fractional digits (the fewest that are exact at 1 ns), as the writer
 * prints it.  Return: sc_status of sc_time_to_iso (>0 warning, <0 error).
 */
int obsfile_format_utc(const sc_leap_table *lt, sc_epoch t, char *buf, size_t n);

/*
 * obsfile_arc_text - one arc of a file in words, for the arc listings:
 * "2026-03-01T04:05:00Z - 04:16:00Z, 6601 obs, 660 s, max el 70.1 deg"
 * (the end's date left out when it is the start's).
 */
void obsfile_arc_text(const sc_leap_table *lt, const sc_arc_span *a, char *buf, size_t n);

/*
 * obsfile_arc_unusable - why the arc obs[a->first ..] cannot be solved on
 * its own, with the estimator's minimums (sc_est_config / sc_ma_problem
 * min_obs and min_arc_s, and for a single-pass solve min_max_el_rad, 0
 * for none): "too short: 30 s (minimum 60 s)", "too few usable
 * observations: 12 (minimum 20)" or "too low for a single-pass solve: ...".
 * Returns 1 with why filled when unusable, 0 when the arc can be given to
 * the estimator.
 */
int obsfile_arc_unusable(const sc_obs *obs, const sc_arc_span *a, int min_obs,
                         double min_arc_s, double min_max_el_rad, char *why, size_t n);

/* obsfile_year_ok - the year of ISO text "YYYY-..." lies in
 * OBSFILE_YEAR_MIN..OBSFILE_YEAR_MAX (1), or not / no 4-digit year (0);
 * *year gets the year read (-1 when there is none) */
int obsfile_year_ok(const char *iso, int *year);

/* short name of an error kind, e.g. "bad header" */
const char *obsfile_errkind_name(obsfile_errkind k);

#endif
