/*
 * selfcal/status.h - status codes shared by every libselfcal routine.
 *
 * Convention (after ERFA): 0 is success, > 0 a warning (the outputs are
 * valid but the caller should know something), < 0 an error (the outputs
 * are left untouched unless the routine's notes say otherwise).
 */
#ifndef SELFCAL_STATUS_H
#define SELFCAL_STATUS_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

enum sc_status {
    SC_OK = 0,

    /* warnings */
    SC_WARN_LEAP_STALE = 1,   /* date past the leap-second table's validity:
                                 no new leap second assumed */
    SC_WARN_DUBIOUS = 2,      /* result valid but of reduced accuracy
                                 (e.g. date outside a model's range) */

    /* errors */
    SC_EINVAL = -1,           /* bad argument: NULL, NaN, out of range */
    SC_EPARSE = -2,           /* text could not be parsed */
    SC_EFULL = -3,            /* caller-provided buffer too small */
    SC_EDOMAIN = -4,          /* time outside the span of a trajectory or table */
    SC_ENOCONV = -5,          /* an iteration did not converge */
    SC_ESTEP = -6,            /* integrator step size underflow / failure */
    SC_ESINGULAR = -7,        /* singular or ill-conditioned matrix */
    SC_EGSL = -8,             /* a GSL routine reported an error */
    SC_EERFA = -9,            /* an ERFA routine reported an error */
    SC_ENODATA = -10,         /* not enough data for the requested operation */
    SC_EUNSUPPORTED = -11     /* option not supported by this routine */
};

/*
 * sc_strerror - short English text for a status code.
 * Given: status, any int.  Returned: static string, never NULL.
 */
const char *sc_strerror(int status);

/*
 * GSL's error handler.  GSL reports an error by calling one process-wide
 * handler, whose default prints and calls abort().  The library's
 * guarantee:
 *   1. no libselfcal routine reads or changes GSL's handler (it is the
 *      program's, like the locale and the signal dispositions), so two
 *      threads may call the library at once and an embedder's own handler
 *      stays in place;
 *   2. no libselfcal routine calls GSL in a way that can reach the handler:
 *      the linear algebra is the library's own (no GSL linalg), the fusion's
 *      chi-square gate is a table, and the simulator's random generator
 *      (GSL's mt19937) keeps its state on the routine's stack instead of
 *      gsl_rng_alloc, with every gsl_rng_uniform_int argument in range.
 * So the default handler may stay installed; library errors come back as
 * status codes.
 *
 * sc_gsl_quiet - a convenience for programs: switch GSL's default
 * (aborting) handler off, for the program's own GSL calls.
 * Notes: GSL's handler is process-global and setting it is not
 * thread-safe: call it once from main() before any thread starts (the
 * tools and selfcald do), or install your own handler instead.  The
 * library itself never calls it.
 */
void sc_gsl_quiet(void);

SC_END_DECLS

#endif
