/*
 * capinfo - what a unit capture holds, through the daemon's own replay
 * chain (io_capture_to_obs: capture reader, lexer, time tags, merge), as
 * key=value lines for the live fault and kill tests:
 *
 *   records obs torn frames garbage bad_crc truncated too_short too_long
 *   bad_length bad_type bad_field samples zero_reports first_t last_t
 *
 * (first_t / last_t: TAI seconds of the first and last observation).
 *
 * usage: capinfo [--csv FROM TO OUT] CAPTURE
 *   --csv: also write the observations with FROM <= t <= TO (TAI s, as
 *   first_t) that have angles - the samples the daemon's pass detector
 *   takes - to OUT as an observation CSV (docs/obs-format.md: its
 *   resolutions are the wire's, so the values round-trip exactly)
 * Exit status: 0 read to its end; 1 read up to a torn last record (a
 * capture cut mid-write: everything before it returned); 2 damaged or
 * unreadable (the message names the byte offset); 3 usage.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_pipe.h"
#include "obsfile.h"

static double
tai_s(const sc_obs *o)
{
    return (double)o->t.s + o->t.f;
}

/* the observations in [from, to] with angles, as a CSV */
static int
write_span(const sc_obs *obs, size_t n, double from, double to, const char *path)
{
    sc_obs *sel = malloc((n ? n : 1) * sizeof *sel);
    obsfile_error e;
    size_t i, k = 0;
    FILE *f;
    int st;
    if (!sel || !(f = fopen(path, "w"))) {
        free(sel);
        fprintf(stderr, "capinfo: %s: cannot write\n", path);
        return -1;
    }
    for (i = 0; i < n; i++)
        if (tai_s(&obs[i]) >= from && tai_s(&obs[i]) <= to && !(obs[i].flags & SC_OBS_NO_ANGLES))
            sel[k++] = obs[i];
    st = obsfile_write(f, path, NULL, NULL, sel, k, &e);
    if (fclose(f) != 0 || st < 0) {
        fprintf(stderr, "capinfo: %s: %s\n", path, st < 0 ? e.msg : "write error");
        st = -1;
    }
    printf("span_obs=%zu\n", k);
    free(sel);
    return st < 0 ? -1 : 0;
}

int
main(int argc, char **argv)
{
    static io_config cfg;
    io_replay_stats s;
    sc_obs *obs = NULL;
    size_t n = 0;
    char err[512];
    int st, csv = argc == 6 && !strcmp(argv[1], "--csv");
    const char *path = argv[argc - 1];
    if (argc != 2 && !csv) {
        fputs("usage: capinfo [--csv FROM TO OUT] CAPTURE\n", stderr);
        return 3;
    }
    st = io_capture_to_obs(path, NULL, &obs, &n, &s, &cfg, err, sizeof err);
    if (st < 0) {
        fprintf(stderr, "capinfo: %s\n", err);
        return 2;
    }
    printf("records=%lu\nobs=%lu\ntorn=%d\nframes=%lu\ngarbage=%lu\nbad_crc=%lu\n"
           "truncated=%lu\ntoo_short=%lu\ntoo_long=%lu\nbad_length=%lu\nbad_type=%lu\n"
           "bad_field=%lu\nsamples=%lu\nzero_reports=%lu\n",
           s.records, s.obs, s.torn, s.lex.frames, s.lex.garbage, s.lex.bad_crc,
           s.lex.truncated, s.lex.too_short, s.lex.too_long, s.lex.bad_length, s.lex.bad_type,
           s.lex.bad_field, s.unit.samples, s.unit.zero_reports);
    if (n > 0)
        printf("first_t=%.9f\nlast_t=%.9f\n", (double)obs[0].t.s + obs[0].t.f,
               (double)obs[n - 1].t.s + obs[n - 1].t.f);
    if (csv && write_span(obs, n, strtod(argv[2], NULL), strtod(argv[3], NULL), argv[4]) < 0) {
        free(obs);
        return 2;
    }
    free(obs);
    return st == 1 ? 1 : 0;
}
