/*
 * test_io_regress.c - captured-frame regressions (after gpsd's): one CTest
 * per capture in io/tests/captures/, each replayed through
 * io_capture_to_obs and printed as text (records and counters), compared
 * with the checked-in CAPTURE.expected.  Rebuild mode (review the diff
 * before committing):
 *   test_io_regress --rebuild CAPTURE      rewrites CAPTURE.expected
 * Exit: 0 same, 1 different (a unified-style first difference printed),
 * 2 usage or unreadable files.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_pipe.h"
#include "selfcal/constants.h"

static int
render(const char *cap, char **out, size_t *len)
{
    sc_obs *obs = NULL;
    size_t n = 0, i;
    io_replay_stats s;
    char err[400], t[64];
    FILE *f = open_memstream(out, len);
    int r = io_capture_to_obs(cap, NULL, &obs, &n, &s, NULL, err, sizeof err);
    if (!f)
        return -1;
    fprintf(f, "# replay of %s (io/tests/test_io_regress.c)\n", strrchr(cap, '/') ? strrchr(cap, '/') + 1 : cap);
    if (r < 0) {
        fprintf(f, "error: %s\n", strstr(err, ": ") ? strstr(err, ": ") + 2 : err);
    } else {
        fprintf(f, "status %d torn %d records %lu obs %lu\n", r, s.torn, s.records, s.obs);
        fprintf(f, "lexer bytes %lu frames %lu garbage %lu bad_crc %lu truncated %lu too_long %lu "
                "too_short %lu bad_length %lu bad_type %lu bad_field %lu\n", s.lex.bytes,
                s.lex.frames, s.lex.garbage, s.lex.bad_crc, s.lex.truncated, s.lex.too_long,
                s.lex.too_short, s.lex.bad_length, s.lex.bad_type, s.lex.bad_field);
        fprintf(f, "units samples %lu not_valid %lu host_tags %lu tag_errors %lu counter_gaps %lu "
                "repeats %lu decode_errors %lu zero_reports %lu\n", s.unit.samples,
                s.unit.not_valid, s.unit.host_tags, s.unit.tag_errors, s.unit.counter_gaps,
                s.unit.repeats, s.unit.decode_errors, s.unit.zero_reports);
        fprintf(f, "merge records %lu exact %lu interpolated %lu gaps %lu no_bracket %lu combined "
                "%lu out_of_order %lu\n", s.merge.records, s.merge.exact, s.merge.interpolated,
                s.merge.gaps, s.merge.no_bracket, s.merge.combined, s.merge.out_of_order);
        for (i = 0; i < n; i++) {
            sc_time_to_iso(NULL, obs[i].t, 9, t, sizeof t);
            fprintf(f, "%s %.6f %.12f %.12f %u\n", t, obs[i].range_m, obs[i].az_rad / SC_DEG_RAD,
                    obs[i].el_rad / SC_DEG_RAD, obs[i].flags);
        }
    }
    free(obs);
    fclose(f);
    return 0;
}

static char *
slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *b;
    long n;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    rewind(f);
    b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    if (b)
        b[n] = '\0';
    fclose(f);
    return b;
}

int
main(int argc, char **argv)
{
    int rebuild = argc == 3 && !strcmp(argv[1], "--rebuild");
    const char *cap = argv[argc - 1];
    char exp[1024], *got = NULL, *want;
    size_t len = 0, line = 1, i;
    if (argc != 2 && !rebuild) {
        fprintf(stderr, "usage: test_io_regress [--rebuild] CAPTURE\n");
        return 2;
    }
    snprintf(exp, sizeof exp, "%s.expected", cap);
    if (render(cap, &got, &len) < 0)
        return 2;
    if (rebuild) {
        FILE *f = fopen(exp, "w");
        if (!f || fwrite(got, 1, len, f) != len || fclose(f) != 0)
            return 2;
        printf("rebuilt %s (review the diff)\n", exp);
        free(got);
        return 0;
    }
    if (!(want = slurp(exp))) {
        fprintf(stderr, "%s: cannot read (make it with --rebuild)\n", exp);
        return 2;
    }
    for (i = 0; got[i] && got[i] == want[i]; i++)
        line += got[i] == '\n';
    if (got[i] != want[i]) {
        fprintf(stderr, "%s: differs from %s at line %zu\n--- want\n%.200s\n+++ got\n%.200s\n", cap,
                exp, line, want + i, got + i);
        free(got);
        free(want);
        return 1;
    }
    printf("%s: %zu lines as expected\n", cap, line - 1);
    free(got);
    free(want);
    return 0;
}
