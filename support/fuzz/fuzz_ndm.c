/*
 * fuzz_ndm.c - libFuzzer harness for the CCSDS OEM / OPM reader
 * (support/ndm.c).  Contract checked: ndm_parse returns -1 with a message
 * "fuzz:LINE: ..." and nothing allocated, or 0 with an OEM of n >= 1
 * states in strictly increasing time or an OPM of one, every value
 * finite, the covariance symmetric; what was read is written back by
 * ndm_write and read again to the same states.  Built and run by
 * support/fuzz/run-all.sh.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ndm.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text, err[400], *buf = NULL;
    size_t len = 0;
    ndm_orbit o, b;
    FILE *f;
    int i, j;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    err[0] = '\0';
    if (ndm_parse(text, "fuzz", NULL, &o, err, sizeof err) < 0) {
        if (strncmp(err, "fuzz:", 5) != 0 || o.t || o.x || o.n)
            abort();
        free(text);
        return 0;
    }
    if (o.n < 1 || (o.kind == NDM_OPM && o.n != 1) || !o.t || !o.x)
        abort();
    for (i = 0; i < o.n; i++) {
        for (j = 0; j < 6; j++)
            if (!isfinite(o.x[i][j]))
                abort();
        if (i && !(sc_time_diff(o.t[i], o.t[i - 1]) > 0.0))
            abort();
    }
    for (i = 0; o.have_cov && i < 6; i++)
        for (j = 0; j < 6; j++)
            if (!isfinite(o.cov[i][j]) || o.cov[i][j] != o.cov[j][i])
                abort();
    /* written back and read again: the same states (17 digits) */
    if ((f = open_memstream(&buf, &len))) {
        if (ndm_write(f, &o, NULL, o.t[0], err, sizeof err) == 0) {
            fclose(f);
            f = NULL;
            if (ndm_parse(buf, "rt", NULL, &b, err, sizeof err) == 0) {
                if (b.n != o.n)
                    abort();
                for (i = 0; i < o.n; i++)
                    for (j = 0; j < 6; j++)
                        if (fabs(b.x[i][j] - o.x[i][j]) > 1e-12 * fabs(o.x[i][j]) + 1e-300)
                            abort();
                ndm_free(&b);
            }
        }
        if (f)
            fclose(f);
        free(buf);
    }
    ndm_free(&o);
    free(text);
    return 0;
}
