/*
 * cpf.h - ILRS Consolidated Prediction Format (CPF, versions 1 and 2;
 * Ricklefs 2006 and the ILRS CPF v2 document, 2018): the predicted orbit
 * of a laser-ranging satellite as ITRF positions (record 10, metres, at
 * UTC MJD and second of day) and optionally velocities (record 20),
 * interpolated to any epoch inside the file.
 *
 * Read: H1 (version, source, production date, target name), H2 (COSPAR,
 * SIC and NORAD numbers, span, step, the reference frame: only 0, the
 * geocentric true body-fixed frame, ITRF, is accepted), H9, 10, 20 and 99;
 * the other header records (H3-H8) and data records (30-70) are read and
 * skipped; "00" comment records allowed.  Positions must lie between
 * 6000 km and 1e9 m from the geocentre, velocities below 20 km/s.  Records 10 must have direction
 * flag 0 (the instantaneous geocentre-target vector; 1 and 2 are the
 * transmit and receive legs of lunar predictions) and strictly increasing
 * epochs.  A leap second is handled through the second of day (86400.x
 * inside it).
 *
 * Interpolation: ten-point Lagrange over the records around the epoch (the
 * ILRS recommendation for 9th-10th order), the velocity from the
 * derivative of the position interpolant unless the file carries records
 * 20 (then their own interpolation); no extrapolation past the first or
 * last record.
 *
 * Prefix cpf_.
 */
#ifndef SELFCAL_SUPPORT_CPF_H
#define SELFCAL_SUPPORT_CPF_H

#include <stddef.h>

#include "selfcal/time.h"

typedef struct {
    int version;                  /* 1 or 2 */
    char source[8], target[32];
    long cospar, sic, norad;      /* H2's numbers (0 when absent) */
    double step_s;                /* H2's time between entries */
    int n;                        /* records 10 */
    sc_epoch *t;                  /* [n] TAI */
    double (*r)[3];               /* [n] ITRF, m */
    double (*v)[3];               /* [n] m/s when has_vel */
    int has_vel;                  /* every record 10 followed by its 20 */
} cpf_eph;

/* cpf_parse - a whole file (named name in messages).  Returns 0, or -1
 * with "NAME:LINE: why" in err (nothing allocated).  cpf_free frees. */
int cpf_parse(const char *text, const char *name, const sc_leap_table *lt, cpf_eph *c,
              char *err, size_t n);
int cpf_load(const char *path, const sc_leap_table *lt, cpf_eph *c, char *err, size_t n);
void cpf_free(cpf_eph *c);

/* cpf_interp - the ITRF state (m, m/s) at t (TAI).  Returns 0, or -1 when
 * t is outside the records or the file has fewer than 10 */
int cpf_interp(const cpf_eph *c, sc_epoch t, double x[6]);

#endif
