/*
 * eop.h - Earth orientation parameters from the IERS files: polar motion
 * xp, yp, UT1 - UTC and the celestial pole offsets dX, dY, read from the
 * Rapid Service/Prediction Center's finals2000A (fixed columns, each value
 * flagged I for observed or P for predicted) or from EOP 20 C04 (the
 * combined series, all observed), and interpolated to an epoch.
 *
 * Interpolation: four-point Lagrange over the daily values around the
 * epoch (the IERS's own interpolation without the tidal terms, which
 * stay below 1 mas / 0.1 ms), UT1 - UTC made continuous across a leap
 * second in the stencil first.  The answer says what it rests on:
 * observed values, predictions (any point of the stencil predicted), or
 * nothing at all: before the file or past its end the nearest day's
 * values are returned and flagged, so that a caller can warn and mark
 * what it computed, never use them silently.
 *
 * dX, dY are read and returned; the instant inertial frame (frames.h)
 * uses the IAU 2006/2000A model without them (their ~0.3 mas moves a
 * direction by 1.5 nrad).
 *
 * Prefix eop_.
 */
#ifndef SELFCAL_SUPPORT_EOP_H
#define SELFCAL_SUPPORT_EOP_H

#include <stddef.h>

#include "selfcal/time.h"

enum { EOP_FINALS2000A = 1, EOP_C04 = 2 };

/* what an interpolated value rests on (worst of its stencil) */
enum { EOP_OBSERVED = 0, EOP_PREDICTED = 1, EOP_BEFORE_FILE = 2, EOP_PAST_FILE = 3 };

typedef struct {
    double mjd;               /* UTC, 0h */
    double xp_as, yp_as;      /* arcsec */
    double dut1_s;            /* UT1 - UTC, s */
    double dx_mas, dy_mas;    /* celestial pole offsets (0 where absent) */
    unsigned char pred;       /* 1: the polar motion or UT1 is a prediction */
} eop_row;

typedef struct {
    int format;               /* EOP_FINALS2000A / EOP_C04 */
    int n;
    eop_row *row;             /* [n], consecutive days */
    double last_observed_mjd; /* the last day with observed values (0 none) */
} eop_table;

typedef struct {
    double dut1_s, xp_rad, yp_rad, dx_rad, dy_rad;
    int quality;              /* EOP_OBSERVED ... EOP_PAST_FILE */
    double days_outside;      /* before / past the file: how far, days */
} eop_value;

/* eop_parse - text (a whole file, named name in messages) into *t (rows
 * malloc'd; eop_free).  The format is recognised from the lines.  Return
 * 0, or -1 with "NAME:LINE: why" in err (nothing allocated). */
int eop_parse(const char *text, const char *name, eop_table *t, char *err, size_t n);
/* eop_load - the same from a file */
int eop_load(const char *path, eop_table *t, char *err, size_t n);
void eop_free(eop_table *t);

/* eop_at_mjd - the values at mjd_utc (days, UTC); returns v->quality, or
 * -1 for an empty table */
int eop_at_mjd(const eop_table *t, double mjd_utc, eop_value *v);
/* eop_at - the same at a TAI epoch (lt: leap table or NULL) */
int eop_at(const eop_table *t, const sc_leap_table *lt, sc_epoch tai, eop_value *v);

/* eop_quality_text - "observed", "predicted", "before the file", "past the
 * file's end" */
const char *eop_quality_text(int quality);

/* the MJD (UTC) of a TAI epoch; NAN when the conversion fails */
double eop_mjd_utc(const sc_leap_table *lt, sc_epoch tai);

#endif
