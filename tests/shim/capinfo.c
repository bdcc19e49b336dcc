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
 * usage: capinfo CAPTURE
 * Exit status: 0 read to its end; 1 read up to a torn last record (a
 * capture cut mid-write: everything before it returned); 2 damaged or
 * unreadable (the message names the byte offset); 3 usage.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>

#include "io_pipe.h"

int
main(int argc, char **argv)
{
    static io_config cfg;
    io_replay_stats s;
    sc_obs *obs = NULL;
    size_t n = 0;
    char err[512];
    int st;
    if (argc != 2) {
        fputs("usage: capinfo CAPTURE\n", stderr);
        return 3;
    }
    st = io_capture_to_obs(argv[1], NULL, &obs, &n, &s, &cfg, err, sizeof err);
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
    free(obs);
    return st == 1 ? 1 : 0;
}
