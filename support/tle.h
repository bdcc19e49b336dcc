/*
 * tle.h - two-line element sets (NORAD/space-track TLE, "2LE", with or
 * without a name line, "3LE"), read into the mean elements of SGP4
 * (selfcal/sgp4.h).
 *
 * Format: two 69-character lines (trailing blanks and CR tolerated),
 * fixed columns as in Spacetrack Report #3 and CelesTrak's "FAQ: Two-Line
 * Element Set Format"; the modulo-10 checksum of each line (digits, '-'
 * counts 1) is checked; the implied-decimal fields (mean motion's second
 * derivative, B*) read as +-.NNNNN x 10^(+-E); the 5-character catalogue
 * number may be an Alpha-5 number (a letter A-Z without I and O, then 4
 * digits: A0000 = 100000).  Both lines must carry the same catalogue
 * number.  A name line (the "0 NAME" of a 3LE or a plain title line) may
 * precede a set; comment lines start with '#'.
 *
 * Prefix tle_.
 */
#ifndef SELFCAL_SUPPORT_TLE_H
#define SELFCAL_SUPPORT_TLE_H

#include <stddef.h>

#include "selfcal/sgp4.h"
#include "selfcal/time.h"

#define TLE_NAME_MAX 64

typedef struct {
    sc_tle tle;
    char name[TLE_NAME_MAX];  /* the name line ("" when none) */
    int line;                 /* the line number of its line 1 */
    /* the verification set's extension: columns 70 on of line 2 hold
     * "start stop step" minutes (0 0 0 when absent) */
    double ver_start_min, ver_stop_min, ver_step_min;
} tle_entry;

typedef struct {
    int n;
    tle_entry *e;             /* [n], in file order (malloc'd; tle_free) */
} tle_set;

/* tle_parse_lines - one set from its two lines (NUL-terminated, without
 * the newline).  Return 0, or -1 with the reason in err ("line 2: checksum
 * 3, the line says 7"); *t is untouched on error. */
int tle_parse_lines(const char *line1, const char *line2, sc_tle *t, char *err, size_t n);

/* flags: TLE_VERIFICATION reads the verification set of Vallado et al.
 * (2006), whose lines carry "start stop step" past column 69 and whose
 * malformed cases have wrong checksums on purpose: checksums not checked,
 * line 2 may be longer */
#define TLE_VERIFICATION 1
int tle_parse_lines_flags(const char *line1, const char *line2, int flags, tle_entry *e,
                          char *err, size_t n);

/* tle_parse - every set of a text (a whole file, named name in messages).
 * Return 0, or -1 with "NAME:LINE: why" in err (nothing allocated).  A
 * text with no set is an error. */
int tle_parse(const char *text, const char *name, tle_set *set, char *err, size_t n);
int tle_parse_flags(const char *text, const char *name, int flags, tle_set *set, char *err,
                    size_t n);
/* tle_load - the same from a file */
int tle_load(const char *path, tle_set *set, char *err, size_t n);
void tle_free(tle_set *set);

/* tle_find - the last set of satellite satnum (the newest of a file in
 * epoch order), NULL when none */
const tle_entry *tle_find(const tle_set *set, long satnum);

/* tle_epoch - the TLE's epoch (UTC) as a TAI epoch (lt: leap table or
 * NULL for the built-in one); returns sc_time_from_utc's status */
int tle_epoch(const sc_tle *t, const sc_leap_table *lt, sc_epoch *tai);

/* tle_format - the two lines of t (69 characters each, NUL-terminated,
 * checksums computed; the fields rounded to the format's digits).
 * Returns 0, or -1 when a field does not fit the format. */
int tle_format(const sc_tle *t, char line1[70], char line2[70]);

/* tle_set_epoch - t's epoch fields (year, day, jd_epoch, jd_epoch_frac)
 * from a TAI epoch, rounded to the format's 1e-8 day; returns
 * sc_time_to_utc's status */
int tle_set_epoch(sc_tle *t, const sc_leap_table *lt, sc_epoch tai);

#endif
