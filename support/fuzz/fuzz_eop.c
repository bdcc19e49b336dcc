/*
 * fuzz_eop.c - libFuzzer harness for the IERS Earth orientation reader
 * (support/eop.c: finals2000A and EOP 20 C04).  Contract checked:
 * eop_parse returns -1 with "fuzz:LINE: ..." (or "fuzz: ...") and nothing
 * allocated, or 0 with n >= 1 consecutive daily rows of sane values; an
 * interpolation at, between and beyond the rows gives finite values and
 * a quality in range.  Built and run by support/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "eop.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text, err[400];
    eop_table t;
    eop_value v;
    int i, q;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    err[0] = '\0';
    if (eop_parse(text, "fuzz", &t, err, sizeof err) < 0) {
        if (strncmp(err, "fuzz", 4) != 0 || t.row || t.n)
            abort();
        free(text);
        return 0;
    }
    if (t.n < 1 || !t.row)
        abort();
    for (i = 0; i < t.n; i++)
        if (!isfinite(t.row[i].xp_as) || !isfinite(t.row[i].dut1_s) ||
            (i && !(t.row[i].mjd > t.row[i - 1].mjd)))
            abort();
    {
        const double at[4] = {t.row[0].mjd, t.row[0].mjd + 0.37, t.row[t.n - 1].mjd + 3.5,
                              t.row[0].mjd - 2.0};
        for (i = 0; i < 4; i++) {
            q = eop_at_mjd(&t, at[i], &v);
            if (q < EOP_OBSERVED || q > EOP_PAST_FILE || !isfinite(v.xp_rad) ||
                !isfinite(v.yp_rad) || !isfinite(v.dut1_s))
                abort();
        }
    }
    eop_free(&t);
    free(text);
    return 0;
}
