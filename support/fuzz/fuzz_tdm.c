/*
 * fuzz_tdm.c - libFuzzer harness for the CCSDS TDM reader
 * (support/tdm.c): any bytes must give either observations that obey
 * the reader's contract or an error with a message, never a crash, a leak
 * or undefined behaviour.  Built and run by support/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tdm.h"
#include "selfcal/constants.h"
#include "selfcal/time.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    obsfile_data d;
    tdm_info in;
    tdm_error e;
    tdm_read_config rc;
    size_t i;
    int st;
    obsfile_data_init(&d);
    tdm_read_defaults(&rc);
    rc.range_conv = size % 2 ? TDM_RANGE_ROUND_TRIP : TDM_RANGE_HALF_ROUND_TRIP;
    st = tdm_read_buffer((const char *)data, size, "fuzz", NULL, &rc, &d, &in, &e);
    if (st < 0) {
        if (d.n != 0 || d.obs != NULL || e.msg[0] == '\0' || e.kind == TDM_OK)
            abort();
        return 0;
    }
    /* the contract of a successful read */
    if (d.n == 0)
        abort();
    for (i = 0; i < d.n; i++) {
        const sc_obs *o = &d.obs[i];
        if (i > 0 && !(sc_time_diff(o->t, d.obs[i - 1].t) > 0.0))
            abort();
        if (!(o->flags & SC_OBS_NO_RANGE) && !(o->range_m > 0.0 && isfinite(o->range_m)))
            abort();
        if (!(o->flags & SC_OBS_NO_ANGLES) &&
            !(o->az_rad >= 0.0 && o->az_rad < 2.0 * SC_PI && fabs(o->el_rad) <= 0.5 * SC_PI + 1e-15))
            abort();
        if ((o->flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) == (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            abort();
    }
    obsfile_free(&d);
    return 0;
}
