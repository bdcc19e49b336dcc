/*
 * fuzz_csvmap.c - libFuzzer harness for the station-CSV reader and its
 * mapping (support/csvmap.c).  The input's first line (up to the first
 * newline) is a mapping; when it does not parse, one of four fixed
 * mappings (ISO UTC by name, GPS seconds of day by position without a
 * header, TAI blank-separated, mils and km) is taken by the first byte;
 * the rest is the file.  Contract checked: csvmap_parse returns 0 or -1
 * with a message; csvmap_read_text returns -1 with a kind, a message and
 * no data, or 0 / 1 with n >= 1 observations in strictly increasing
 * time, each with range in (0, 1e9], az in [0, 2 pi), |el| <= pi/2, and
 * n_leap_stale > 0 exactly when the status is 1.  Built and run by
 * support/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "csvmap.h"
#include "selfcal/constants.h"
#include "selfcal/time.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char *const fixed[4] = {
    "time=utc range=range_m:m az=az_deg:deg el=el_deg:deg",
    "time=#1 time_format=sod date=2026-03-01 scale=gps range=#4:km az=#2:mil el=#3:deg "
    "delim=semicolon header=no",
    "time=T range=R:m az=A:rad el=E:mrad scale=tai delim=space comment=%",
    "time=t range=r:km az=a:mil el=e:mrad delim=tab",
};

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text, *nl, err[600];
    csvmap m;
    obsfile_data d;
    obsfile_error e;
    size_t i;
    int st;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    nl = strchr(text, '\n');
    if (nl)
        *nl = '\0';
    err[0] = '\0';
    st = csvmap_parse(&m, text, err, sizeof err);
    if (st != 0 && (st != -1 || !err[0]))
        abort();
    if (st < 0 && csvmap_parse(&m, fixed[size ? data[0] % 4 : 0], err, sizeof err) < 0)
        abort();
    st = csvmap_read_text(&m, nl ? nl + 1 : "", "fuzz", NULL, &d, &e);
    if (st < 0) {
        if (st != -1 || d.n != 0 || !e.msg[0] || e.kind == OBSFILE_OK)
            abort();
    } else {
        if (st > 1 || d.n == 0 || !d.obs || (st == 1) != (d.n_leap_stale > 0))
            abort();
        for (i = 0; i < d.n; i++) {
            const sc_obs *o = &d.obs[i];
            if (!isfinite(o->t.f) || (i > 0 && !(sc_time_diff(o->t, d.obs[i - 1].t) > 0.0)))
                abort();
            if (!(o->range_m > 0.0 && o->range_m <= OBSFILE_RANGE_MAX_M))
                abort();
            if (!(o->az_rad >= 0.0 && o->az_rad < SC_2PI && fabs(o->el_rad) <= 0.5 * SC_PI))
                abort();
        }
    }
    obsfile_free(&d);
    free(text);
    return 0;
}
