/*
 * csvmap.h - a station's own observation CSV read through a column
 * mapping (docs/obs-format.md, "A station's own CSV"): which column holds
 * the time, range, azimuth and elevation (by header name or position),
 * their units (m or km; deg, rad, mil or mrad), the time as ISO-8601 or
 * as seconds of a given day, in UTC, TAI or GPS time, the delimiter, a
 * comment character.  The result is the project's obsfile_data, so every
 * tool that reads an observation CSV reads such a file without
 * conversion.
 *
 * The mapping is text: settings KEY=VALUE separated by blanks, newlines
 * or ';' ('#' to the end of a line is a comment), e.g.
 *   time=UTC_TIME range=R_KM:km az=AZ:mil el=EL:deg
 *   time=#1 time_format=sod date=2026-03-01 scale=gps delim=space header=no
 * Keys: time, range, az, el (a column: a header name, or #N counted from
 * 1; range and angles with ":UNIT"), time_format (iso | sod), date
 * (YYYY-MM-DD, the day of sod 0; required with sod), scale (utc | tai |
 * gps), delim (comma | semicolon | tab | space: any run of blanks),
 * header (yes | no: the first line that is not a comment names the
 * columns), comment (a character; default '#').  A mil is 2 pi / 6400
 * (NATO).
 *
 * Seconds of day: SI seconds from the day's 00:00 in the scale; a value
 * more than 12 h below the previous one starts the next day (a pass over
 * midnight).  ISO times may use ' ' for 'T' and may omit the 'Z'; in TAI
 * and GPS no second 60 exists.  Every line is checked as the project's
 * CSV is (finite values, range in (0, 1e9 m], elevation within +-90 deg,
 * time strictly increasing); the azimuth is wrapped into [0, 360).
 * Errors name the file and line.
 */
#ifndef SELFCAL_SUPPORT_CSVMAP_H
#define SELFCAL_SUPPORT_CSVMAP_H

#include <stddef.h>

#include "obsfile.h"
#include "selfcal/time.h"

enum { CSVMAP_ISO = 0, CSVMAP_SOD = 1 };
enum { CSVMAP_UTC = 0, CSVMAP_TAI = 1, CSVMAP_GPS = 2 };

typedef struct {
    char name[OBSFILE_KEY_MAX];   /* by header name, or "" */
    int pos;                      /* by position (1-based), 0 by name */
    double to_si;                 /* unit factor: to m or rad */
    int given;
} csvmap_col;

typedef struct {
    csvmap_col time, range, az, el;
    int time_format;              /* CSVMAP_ISO / CSVMAP_SOD */
    int scale;                    /* CSVMAP_UTC / TAI / GPS */
    int have_date;
    int year, month, day;
    char delim;                   /* ',' ';' '\t', or ' ' (blank runs) */
    int header;                   /* 1: a header line names the columns */
    char comment;                 /* 0: none */
} csvmap;

/* csvmap_parse - the mapping from its text; 0, or -1 with a message */
int csvmap_parse(csvmap *m, const char *spec, char *err, size_t n);

/* csvmap_load - the mapping from "@FILE" (its text) or the text itself */
int csvmap_load(csvmap *m, const char *arg, char *err, size_t n);

/*
 * csvmap_read_text / csvmap_read - the observations of a station CSV.
 * Given: m, the text (NUL-terminated) or a path, a name for messages, lt
 *   (NULL: ERFA's table).
 * Returned: *d (as obsfile_read: malloc'd, time order; meta "format" =
 *   "station-csv"), 0, or 1 when some tags lie past the leap table's
 *   validity (counted in d->n_leap_stale); -1 with *err ("NAME:LINE:
 *   what"), d empty.
 */
int csvmap_read_text(const csvmap *m, const char *text, const char *name,
                     const sc_leap_table *lt, obsfile_data *d, obsfile_error *err);
int csvmap_read(const csvmap *m, const char *path, const sc_leap_table *lt, obsfile_data *d,
                obsfile_error *err);

#endif
