/* status.c - status text and the GSL error-handler switch */
#include <gsl/gsl_errno.h>

#include "selfcal/selfcal.h"

const char *
sc_strerror(int status)
{
    switch (status) {
    case SC_OK: return "success";
    case SC_WARN_LEAP_STALE:
        return "date past the leap-second table's validity; no new leap second assumed";
    case SC_WARN_DUBIOUS: return "result of reduced accuracy";
    case SC_EINVAL: return "invalid argument";
    case SC_EPARSE: return "parse error";
    case SC_EFULL: return "buffer too small";
    case SC_EDOMAIN: return "time outside the span covered";
    case SC_ENOCONV: return "iteration did not converge";
    case SC_ESTEP: return "integrator step failure";
    case SC_ESINGULAR: return "singular or ill-conditioned matrix";
    case SC_EGSL: return "GSL error";
    case SC_EERFA: return "ERFA error";
    case SC_ENODATA: return "not enough data";
    case SC_EUNSUPPORTED: return "unsupported option";
    default: return "unknown status";
    }
}

void
sc_gsl_quiet(void)
{
    /* GSL's default handler calls abort(); a library must return a status */
    gsl_set_error_handler_off();
}
