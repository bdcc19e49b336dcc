/*
 * selfcal/status.h - status codes shared by every libselfcal routine.
 *
 * Convention (after ERFA): 0 is success, > 0 a warning (the outputs are
 * valid but the caller should know something), < 0 an error (the outputs
 * are left untouched unless the routine's notes say otherwise).
 */
#ifndef SELFCAL_STATUS_H
#define SELFCAL_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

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
 * sc_gsl_quiet - switch GSL's default (aborting) error handler off.
 * Every libselfcal entry point that may reach GSL calls it; it is also
 * public so that an embedding program can call it once at start-up.
 * Notes: GSL's handler is process-global; this sets it to "off", which is
 * idempotent and safe to repeat.  GSL errors then come back as status codes.
 */
void sc_gsl_quiet(void);

#ifdef __cplusplus
}
#endif
#endif
