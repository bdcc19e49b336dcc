/*
 * eopopt.h - the tools' --eop FILE: the Earth orientation (pole, UT1 -
 * UTC) at any epoch from an IERS file (support/eop.h), with --polar-motion
 * and --dut1 as overrides, and one warning per kind when the values used
 * are predictions or lie outside the file.  Tools code: prefix eopopt_.
 */
#ifndef SELFCAL_TOOLS_EOPOPT_H
#define SELFCAL_TOOLS_EOPOPT_H

#include "eop.h"
#include "selfcal/time.h"

typedef struct {
    const char *path;             /* --eop FILE (NULL: the fixed values) */
    int pole_given, dut1_given;   /* --polar-motion, --dut1 given */
    double pole_arcsec[2], dut1_s;/* their values (or the defaults, 0) */
    /* state */
    eop_table t;
    int loaded;
    int warned[4];                /* per quality: the warning printed */
    int last_quality;             /* of the last eopopt_at (EOP_OBSERVED
                                     without a file) */
} eopopt;

/* eopopt_load - read the file when one is given (once); 0, or -1 after
 * "PROG: --eop FILE:LINE: why" on stderr */
int eopopt_load(eopopt *e, const char *prog);

/*
 * eopopt_at - the values at t (TAI): the file's, interpolated, except
 * what --polar-motion / --dut1 override; the fixed values without a file.
 * A warning on stderr the first time the file gives predictions, or t is
 * before it or past its end.  Returns 0, or -1 (no values: an empty
 * table, a failed conversion).
 */
int eopopt_at(eopopt *e, const char *prog, const sc_leap_table *lt, sc_epoch t, double *dut1_s,
              double *xp_arcsec, double *yp_arcsec);

void eopopt_free(eopopt *e);

#endif
