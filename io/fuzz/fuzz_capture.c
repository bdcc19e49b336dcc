/*
 * fuzz_capture.c - libFuzzer harness for the capture reader and the replay
 * chain behind it (io_capture.c, io_config.c, io_pipe.c: lexer, Modbus
 * map decoder, ZDA driver, time tags, merge).  The input is a capture file
 * held in memory; the reader must either refuse it with a message or
 * return records whose lengths fit, and stop (cleanly or with an error)
 * without reading past the end.  Built and run by run.sh.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_capture.h"
#include "io_pipe.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void
on_record(void *ctx, const io_record *r)
{
    unsigned long *n = ctx;
    if (!(r->obs.range_m >= 0.0) && !(r->obs.flags & SC_OBS_NO_RANGE))
        abort();
    (*n)++;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static io_capture_reader r;
    static io_pipe p;
    io_cap_record rec;
    char err[512];
    unsigned long n = 0, recs = 0;
    void *copy;
    FILE *f;
    int st;
    if (size == 0)
        return 0;
    copy = malloc(size);
    memcpy(copy, data, size);
    f = fmemopen(copy, size, "rb");
    if (!f) {
        free(copy);
        return 0;
    }
    if (io_capture_open_stream(&r, f, "fuzz", err, sizeof err) == 0 &&
        io_pipe_init(&p, &r.cfg, NULL, on_record, &n) == 0) {
        while ((st = io_capture_next(&r, &rec, err, sizeof err)) == 1) {
            if (rec.len > IO_CAP_MAX_DATA || rec.offset < 0 || (size_t)rec.offset >= size)
                abort();
            io_pipe_input(&p, rec.port, rec.type, rec.data, rec.len, &rec.rx);
            recs++;
        }
        io_pipe_finish(&p);
        if (recs != r.records)
            abort();
    } else if (err[0] == '\0') {
        abort(); /* a refusal always says why */
    }
    fclose(f);
    free(copy);
    return 0;
}
