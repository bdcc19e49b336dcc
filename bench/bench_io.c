/*
 * bench_io - decoding, time-tagging and merging of unit frames, the
 * daemon's and replay's path (io/io_pipe.c), in frames per second.
 *
 *   bench_io [N_PAIRS]   (default 1,000,000 angle + 1,000,000 range frames)
 *
 * 1. in memory: reads of 4 KiB of frames fed to io_pipe_input as the
 *    daemon does after each port read (lexer + CRC, tags, merge);
 * 2. from a capture file: the same bytes written as capture records, then
 *    io_capture_to_obs (file read + record CRC-32 + the same chain).
 * Angles and range at 100 Hz each, range the reference, the angles 3 ms
 * later than the range (every record a true interpolation).  The target
 * is one million frames per second or more.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "io_capture.h"
#include "io_frames.h"
#include "io_pipe.h"

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static unsigned long g_records;
static void on_record(void *ctx, const io_record *r) { (void)ctx; (void)r; g_records++; }

/* frame pair k: range at k/100 s, angles 3 ms later */
static size_t
pair(uint8_t *b, long k)
{
    io_frame f;
    long ms = 10 * k, ams = ms + 3;
    size_t n;
    memset(&f, 0, sizeof f);
    f.status = 0x7A;
    f.type = IO_FT_RANGE;
    f.counter = (uint16_t)k;
    f.doy = (uint16_t)(1 + ms / 86400000);
    f.sod = (uint32_t)(ms / 1000 % 86400);
    f.ns = (uint32_t)(ms % 1000) * 1000000u;
    f.v[0] = 1000000000000LL + 650000LL * (k % 100000);
    n = (size_t)io_frame_encode(&f, b, IO_FRAME_MAX);
    f.type = IO_FT_ANGLES;
    f.doy = (uint16_t)(1 + ams / 86400000);
    f.sod = (uint32_t)(ams / 1000 % 86400);
    f.ns = (uint32_t)(ams % 1000) * 1000000u;
    f.v[0] = (k * 1000000000LL) % 360000000000000LL;
    f.v[1] = 45000000000000LL;
    return n + (size_t)io_frame_encode(&f, b + n, IO_FRAME_MAX);
}

int
main(int argc, char **argv)
{
    static io_pipe p;
    static io_capture_writer w;
    io_config c;
    io_replay_stats rs;
    char err[300], path[64];
    long np = argc > 1 ? atol(argv[1]) : 1000000, k;
    size_t cap = (size_t)np * (IO_LEN_ANGLES + IO_LEN_RANGE), n = 0, pos;
    uint8_t *buf = malloc(cap);
    sc_obs *obs = NULL;
    size_t nobs = 0;
    double t0, t1;
    if (!buf || np <= 0)
        return 1;
    for (k = 0; k < np; k++)
        n += pair(buf + n, k);
    io_config_init(&c);
    io_config_line(&c, "year = 2026", err, sizeof err);
    io_config_line(&c, "unit.radar.id = 1", err, sizeof err);
    io_config_finish(&c, err, sizeof err);

    /* 1. in memory */
    io_pipe_init(&p, &c, NULL, on_record, NULL);
    t0 = now_s();
    for (pos = 0; pos < n; pos += 4096) {
        io_stamp rx = {1767225600 + (int64_t)(pos / 8000), 0};
        io_pipe_input(&p, 1, IO_REC_RX, buf + pos, n - pos < 4096 ? n - pos : 4096, &rx);
    }
    io_pipe_finish(&p);
    t1 = now_s();
    printf("in memory:    %ld frames, %lu records in %.3f s: %.2f M frames/s (%.0f ns/frame)\n",
           2 * np, g_records, t1 - t0, 2e-6 * (double)np / (t1 - t0), (t1 - t0) / (2e-9 * (double)np));

    /* 2. through a capture file */
    snprintf(path, sizeof path, "/tmp/bench_io.%ld.cap", (long)getpid());
    unlink(path);
    if (io_capture_create(&w, path, &c, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    for (pos = 0; pos < n; pos += 4096) {
        io_stamp rx = {1767225600 + (int64_t)(pos / 8000), 0};
        io_capture_write(&w, IO_REC_RX, 1, &rx, buf + pos, n - pos < 4096 ? n - pos : 4096);
    }
    io_capture_close(&w);
    t0 = now_s();
    if (io_capture_to_obs(path, NULL, &obs, &nobs, &rs, NULL, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    t1 = now_s();
    printf("from capture: %lu frames, %zu obs (%lu interpolated) in %.3f s: %.2f M frames/s "
           "(%.0f ns/frame)\n", rs.lex.frames, nobs, rs.merge.interpolated, t1 - t0,
           1e-6 * (double)rs.lex.frames / (t1 - t0), (t1 - t0) / (1e-9 * (double)rs.lex.frames));
    unlink(path);
    free(obs);
    free(buf);
    return 0;
}
