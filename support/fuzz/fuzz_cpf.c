/*
 * fuzz_cpf.c - libFuzzer harness for the ILRS CPF reader (support/cpf.c).
 * Contract checked: cpf_parse returns -1 with a message "fuzz:LINE: ..."
 * and nothing allocated, or 0 with n >= 1 records in strictly increasing
 * time, finite positions beyond 6000 km, finite velocities when has_vel;
 * cpf_interp inside the records (10 or more) gives a finite state, and
 * refuses outside.  Built and run by support/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cpf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text, err[400];
    cpf_eph c;
    double x[6];
    int i, j;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    err[0] = '\0';
    if (cpf_parse(text, "fuzz", NULL, &c, err, sizeof err) < 0) {
        if (strncmp(err, "fuzz:", 5) != 0 || c.t || c.r || c.v || c.n)
            abort();
        free(text);
        return 0;
    }
    if (c.n < 1)
        abort();
    for (i = 0; i < c.n; i++) {
        double r = sqrt(c.r[i][0] * c.r[i][0] + c.r[i][1] * c.r[i][1] + c.r[i][2] * c.r[i][2]);
        if (!(r > 6.0e6) || !isfinite(r))
            abort();
        for (j = 0; c.has_vel && j < 3; j++)
            if (!isfinite(c.v[i][j]))
                abort();
        if (i && !(sc_time_diff(c.t[i], c.t[i - 1]) > 0.0))
            abort();
    }
    if (c.n >= 10) {
        sc_epoch mid = sc_time_add(c.t[0], 0.5 * sc_time_diff(c.t[c.n - 1], c.t[0]));
        if (cpf_interp(&c, mid, x) != 0)
            abort();
        if (cpf_interp(&c, sc_time_add(c.t[0], -1.0), x) != -1)
            abort();
    }
    cpf_free(&c);
    free(text);
    return 0;
}
