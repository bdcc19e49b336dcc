/*
 * tstamp.c - prefixes every line read on stdin with the time it arrived:
 *
 *   REALTIME MONO line
 *
 * (CLOCK_REALTIME and CLOCK_MONOTONIC, s, 6 decimals) and writes it to
 * stdout, flushed per line.  The daemon's --stderr log lines carry no time;
 * bench/daemon/run.sh pipes them through this.  Resolution: the stamp is
 * taken when read(2) returns the line, so it lags the daemon's write by
 * the pipe hand-off and this process's wake-up (microseconds on an idle
 * core, up to a scheduling slice on a busy one).  Exit: 0 at end of input.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double
clk(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int
main(void)
{
    char buf[8192], line[8192];
    size_t have = 0;
    ssize_t k;
    double r = 0.0, m = 0.0;
    int stamped = 0;
    while ((k = read(0, buf, sizeof buf)) > 0) {
        size_t i;
        if (!stamped) {
            r = clk(CLOCK_REALTIME);
            m = clk(CLOCK_MONOTONIC);
        }
        for (i = 0; i < (size_t)k; i++) {
            if (have < sizeof line - 1)
                line[have++] = buf[i];
            if (buf[i] == '\n') {
                line[have] = '\0';
                printf("%.6f %.6f %s", r, m, line);
                fflush(stdout);
                have = 0;
                stamped = 0;
            } else {
                stamped = 1;
            }
        }
        /* the next read's time stamps the next line; a line cut across
         * reads keeps the time its first bytes arrived */
        if (have == 0)
            stamped = 0;
    }
    if (have > 0) {
        line[have] = '\0';
        printf("%.6f %.6f %s\n", r, m, line);
    }
    return 0;
}
