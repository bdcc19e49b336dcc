/*
 * fuzz_metfile.c - libFuzzer harness for the meteorology series reader
 * (support/metfile.c).  Contract checked: metfile_parse returns -1 with
 * "fuzz:LINE: ..." and nothing allocated, or 0 with n >= 1 records in
 * strictly increasing time, each in range (100..1200 hPa, 183.15..338.15
 * K, 0..100 %).  Built and run by support/fuzz/run-all.sh.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "metfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text, err[300];
    metfile m;
    int i;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    err[0] = '\0';
    if (metfile_parse(text, "fuzz", NULL, &m, err, sizeof err) < 0) {
        if (strncmp(err, "fuzz:", 5) != 0 || m.rec || m.n)
            abort();
    } else {
        if (m.n < 1)
            abort();
        for (i = 0; i < m.n; i++) {
            const sc_prep_met *r = &m.rec[i];
            if (!(r->pressure_hpa >= 100.0 && r->pressure_hpa <= 1200.0) ||
                !(r->temperature_k >= 183.0 && r->temperature_k <= 338.2) ||
                !(r->rh_percent >= 0.0 && r->rh_percent <= 100.0) ||
                (i && !(sc_time_diff(r->t, m.rec[i - 1].t) > 0.0)))
                abort();
        }
        metfile_free(&m);
    }
    free(text);
    return 0;
}
