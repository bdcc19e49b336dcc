/*
 * fuzz_obsfile.c - libFuzzer harness for the observation CSV reader
 * (support/obsfile.c), through its stream entry (fmemopen over the raw
 * bytes, NULs included) or its text entry (the bytes up to the first
 * NUL), chosen by the input's length.  Contract checked: the status is
 * 0, 1 or -1; -1 leaves the data empty with a kind and a message; 0 and
 * 1 give n >= 1 observations in strictly increasing time, each with
 * range > 0 and finite, az in [0, 2 pi), |el| <= pi/2, finite
 * metadata counts, n_leap_stale > 0 exactly when the status is 1.
 * Built and run by support/fuzz/run-all.sh.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "obsfile.h"
#include "selfcal/constants.h"
#include "selfcal/time.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void
check_ok(const obsfile_data *d, int st)
{
    size_t i;
    int k;
    if (d->n == 0 || d->obs == NULL || d->n > d->cap)
        abort();
    if ((st == 1) != (d->n_leap_stale > 0) || d->n_leap_stale < 0)
        abort();
    if (d->meta.n < 0 || d->meta.n > OBSFILE_MAX_META || d->meta.n_columns < 4 ||
        d->meta.n_columns > OBSFILE_MAX_COLUMNS)
        abort();
    for (k = 0; k < d->meta.n; k++)
        if (memchr(d->meta.e[k].key, '\0', OBSFILE_KEY_MAX) == NULL ||
            memchr(d->meta.e[k].value, '\0', OBSFILE_VALUE_MAX) == NULL)
            abort();
    for (i = 0; i < d->n; i++) {
        const sc_obs *o = &d->obs[i];
        if (!isfinite(o->t.f) || o->t.f < 0.0 || o->t.f >= 1.0)
            abort();
        if (i > 0 && !(sc_time_diff(o->t, d->obs[i - 1].t) > 0.0))
            abort();
        if (!(o->flags & SC_OBS_NO_RANGE) && !(o->range_m > 0.0 && isfinite(o->range_m)))
            abort();
        if (!(o->flags & SC_OBS_NO_ANGLES) &&
            !(o->az_rad >= 0.0 && o->az_rad < 2.0 * SC_PI && fabs(o->el_rad) <= 0.5 * SC_PI + 1e-15))
            abort();
    }
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    obsfile_data d;
    obsfile_error e;
    int st;
    obsfile_data_init(&d);
    memset(&e, 0, sizeof e);
    if (size % 4 == 3) {
        /* the text entry: a NUL-terminated copy */
        char *text = malloc(size + 1);
        if (!text)
            return 0;
        memcpy(text, data, size);
        text[size] = '\0';
        st = obsfile_read_text(text, "fuzz", NULL, &d, &e);
        free(text);
    } else {
        FILE *f;
        if (size == 0)
            return 0;
        if (!(f = fmemopen((void *)data, size, "r")))
            return 0;
        st = obsfile_read_stream(f, "fuzz", NULL, &d, &e);
        fclose(f);
    }
    if (st < 0) {
        if (st != -1 || d.n != 0 || d.obs != NULL || e.kind == OBSFILE_OK || e.msg[0] == '\0' ||
            memchr(e.msg, '\0', sizeof e.msg) == NULL || e.line < 0)
            abort();
        return 0;
    }
    if (st > 1)
        abort();
    check_ok(&d, st);
    obsfile_free(&d);
    return 0;
}
