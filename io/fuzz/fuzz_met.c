/*
 * fuzz_met.c - libFuzzer harness for the meteorological sensor's input
 * (io/io_met.c): the bytes go through the line assembler, every line
 * through the NMEA parser; the same bytes are also decoded as a Modbus
 * input-block image with the default map.  Contract checked: a line is
 * NUL-terminated and shorter than IO_MET_LINE_MAX; the parser returns
 * -1 with a message, 0, or 1 with every value finite and in range
 * (pressure 100..1200 hPa, temperature -90..60 C, humidity 0..100 %);
 * decode returns -1 with a message or 0 with values in range.  Built and
 * run by io/fuzz/run-all.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io_met.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void
in_range(const io_met_values *v)
{
    if (!(v->p_hpa >= 100 && v->p_hpa <= 1200 && v->t_c >= -90 && v->t_c <= 60 &&
          v->rh_percent >= 0 && v->rh_percent <= 100))
        abort();
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    io_met_line l;
    io_met_map m;
    io_met_values v;
    const char *line;
    char err[200];
    size_t i;
    int r;
    io_met_line_init(&l);
    for (i = 0; i < size; i++) {
        if (io_met_line_feed(&l, data[i], &line) != 1)
            continue;
        if (strlen(line) >= IO_MET_LINE_MAX)
            abort();
        err[0] = '\0';
        r = io_met_parse_nmea(line, &v, err, sizeof err);
        if (r == 1)
            in_range(&v);
        else if (r == -1 && !err[0])
            abort();
        else if (r != 0 && r != -1)
            abort();
    }
    io_met_map_default(&m);
    err[0] = '\0';
    r = io_met_decode(&m, data, size, &v, err, sizeof err);
    if (r == 0)
        in_range(&v);
    else if (r != -1 || !err[0])
        abort();
    return 0;
}
