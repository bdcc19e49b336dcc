/*
 * fuzz_tle.c - libFuzzer harness for the two-line element reader
 * (support/tle.c).  The input is a file; its first byte chooses the strict
 * reader or the verification-set reader (checksums off, line 2 may carry
 * "start stop step").  Contract checked: tle_parse_flags returns -1 with a
 * message "NAME:LINE: ..." and no set, or 0 with n >= 1 sets, each with
 * finite elements in their ranges (inclination 0..pi, node, perigee and
 * anomaly in [0, 2 pi), eccentricity in [0, 1), mean motion > 0), an epoch
 * day in [1, 367) and a Julian date that is the year's.  Built and run by
 * support/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tle.h"
#include "selfcal/constants.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text, err[300];
    tle_set set;
    int i, st, flags;
    if (size < 1 || !(text = malloc(size)))
        return 0;
    flags = (data[0] & 1) ? TLE_VERIFICATION : 0;
    memcpy(text, data + 1, size - 1);
    text[size - 1] = '\0';
    err[0] = '\0';
    st = tle_parse_flags(text, "fuzz", flags, &set, err, sizeof err);
    if (st < 0) {
        if (strncmp(err, "fuzz:", 5) != 0 || set.n != 0 || set.e != NULL)
            abort();
    } else {
        if (st != 0 || set.n < 1 || !set.e)
            abort();
        for (i = 0; i < set.n; i++) {
            const sc_tle *t = &set.e[i].tle;
            if (!(t->inclo_rad >= 0.0 && t->inclo_rad <= SC_PI + 1e-12) ||
                !(t->nodeo_rad >= 0.0 && t->nodeo_rad < 2.0 * SC_PI) ||
                !(t->argpo_rad >= 0.0 && t->argpo_rad < 2.0 * SC_PI) ||
                !(t->mo_rad >= 0.0 && t->mo_rad < 2.0 * SC_PI) ||
                !(t->ecco >= 0.0 && t->ecco < 1.0) || !(t->no_kozai_rad_min > 0.0) ||
                !isfinite(t->ndot) || !isfinite(t->nddot) || !isfinite(t->bstar) ||
                !(t->epoch_days >= 1.0 && t->epoch_days < 367.0) ||
                !(t->jd_epoch_frac >= 0.0 && t->jd_epoch_frac < 1.0) ||
                fabs(t->jd_epoch - (1721058.5 + 365.2425 * t->epoch_year)) > 400.0)
                abort();
        }
        tle_free(&set);
    }
    free(text);
    return 0;
}
