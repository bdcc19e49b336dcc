/*
 * fuzz_prepconf.c - libFuzzer harness for the preprocessing
 * configuration reader (support/prepconf.c, inih's ini_parse_string
 * behind prepconf_load_string: selfcal-replay --config).  The bytes up
 * to the first NUL are the file's text.  Contract checked: the status is
 * 0 or -1; -1 comes with a "NAME:LINE: message" in err (NUL-terminated,
 * starting with the name); 0 leaves the documented bounds: iterations
 * 1..20, round_tol_sigma in [0, 1], first_min_el_rad finite, the have_*
 * flags 0 or 1.  Built and run by support/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "prepconf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    prepconf pc;
    char err[512], *text;
    int st, k;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    prepconf_defaults(&pc);
    memset(err, 'x', sizeof err);
    st = prepconf_load_string(text, "fuzz.conf", &pc, err, sizeof err);
    free(text);
    if (st == -1) {
        if (memchr(err, '\0', sizeof err) == NULL || strncmp(err, "fuzz.conf", 9) != 0)
            abort();
        return 0;
    }
    if (st != 0)
        abort();
    if (pc.iterations < 1 || pc.iterations > 20 || !(pc.round_tol_sigma >= 0.0) ||
        !(pc.round_tol_sigma <= 1.0) || !isfinite(pc.first_min_el_rad))
        abort();
    if ((pc.have_station_h | 1) != 1 || (pc.have_tag | 1) != 1)
        abort();
    for (k = 0; k < 3; k++)
        if ((pc.have_floor[k] | 1) != 1)
            abort();
    return 0;
}
