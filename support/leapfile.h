/*
 * leapfile.h - load the system's leap-second list (IERS/NIST
 * leap-seconds.list, shipped by tzdata) into an sc_leap_table, and say
 * when it is absent or expired.  Tools code: file I/O allowed.
 */
#ifndef SELFCAL_TOOLS_LEAPFILE_H
#define SELFCAL_TOOLS_LEAPFILE_H

#include <stddef.h>

#include "selfcal/time.h"

#define LEAPFILE_DEFAULT "/usr/share/zoneinfo/leap-seconds.list"

enum {
    LEAPFILE_OK = 0,
    LEAPFILE_ABSENT = 1,    /* default file not there: use ERFA's table */
    LEAPFILE_EXPIRED = 2,   /* loaded, but its "#@" expiry is before check_mjd */
    LEAPFILE_ERROR = -1     /* explicit file missing, unreadable or not parsable */
};

/*
 * leapfile_load - read path (NULL: LEAPFILE_DEFAULT) into *lt.
 * Given: check_mjd, the date (MJD) against which the expiry is checked
 * (leapfile_today_mjd() for "now"; <= 0 to skip the check).
 * Returned: *lt filled on LEAPFILE_OK / LEAPFILE_EXPIRED; *use_table 1
 * when *lt should be passed to the time routines, 0 when the caller should
 * pass NULL (ERFA's built-in table).  msg (n bytes) receives a one-line
 * warning or error naming the file, empty on LEAPFILE_OK.
 * Return: one of LEAPFILE_*.  An explicit path that cannot be read is an
 * error (the user asked for it); the default path missing is a warning.
 */
int leapfile_load(const char *path, long check_mjd, sc_leap_table *lt, int *use_table,
                  char *msg, size_t n);

/* leapfile_today_mjd - the current UTC date as an MJD, from time() */
long leapfile_today_mjd(void);

#endif
