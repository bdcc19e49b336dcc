/*
 * clockstep.c - an LD_PRELOAD shim that steps the host's wall clock for
 * one process, at a moment a test chooses, without touching the machine's
 * clock: CLOCK_REALTIME (and _COARSE), gettimeofday() and time() are
 * shifted by the number of seconds written in the file named by
 * SHIM_CLOCK_FILE (re-read at most every 20 ms of CLOCK_MONOTONIC, so a
 * test steps the clock by replacing that file; a missing or unreadable
 * file is an offset of 0).  CLOCK_MONOTONIC and the other clocks are left
 * alone, as a real step (settimeofday, an NTP step) leaves them.
 *
 *   SHIM_CLOCK_FILE=/tmp/x/offset LD_PRELOAD=.../libscd_clockstep.so selfcald ...
 *   echo 3600 > /tmp/x/offset.tmp && mv /tmp/x/offset.tmp /tmp/x/offset
 *
 * Used by tests/sh_selfcald_fault_clock.sh.  Built as a shared library by
 * tests/shim/CMakeLists.txt (or by the test itself with cc when absent).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/time.h>
#include <time.h>

typedef int (*clock_gettime_fn)(clockid_t, struct timespec *);

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static clock_gettime_fn real_clock_gettime;
static double offset_s, next_read_s;

static clock_gettime_fn
real(void)
{
    if (!real_clock_gettime)
        real_clock_gettime = (clock_gettime_fn)dlsym(RTLD_NEXT, "clock_gettime");
    return real_clock_gettime;
}

/* the offset in force, from SHIM_CLOCK_FILE, re-read every 20 ms */
static double
offset(void)
{
    struct timespec m;
    double now, off;
    const char *path = getenv("SHIM_CLOCK_FILE");
    if (!path || !real() || real()(CLOCK_MONOTONIC, &m) != 0)
        return 0.0;
    now = (double)m.tv_sec + 1e-9 * (double)m.tv_nsec;
    pthread_mutex_lock(&lock);
    if (now >= next_read_s) {
        FILE *f = fopen(path, "r");
        double v = 0.0;
        if (f) {
            if (fscanf(f, "%lf", &v) != 1)
                v = 0.0;
            fclose(f);
        }
        offset_s = v;
        next_read_s = now + 0.02;
    }
    off = offset_s;
    pthread_mutex_unlock(&lock);
    return off;
}

static void
shift(struct timespec *ts, double off)
{
    long long ns = (long long)ts->tv_nsec + (long long)((off - (double)(long long)off) * 1e9);
    ts->tv_sec += (time_t)(long long)off;
    while (ns < 0) {
        ns += 1000000000LL;
        ts->tv_sec--;
    }
    while (ns >= 1000000000LL) {
        ns -= 1000000000LL;
        ts->tv_sec++;
    }
    ts->tv_nsec = (long)ns;
}

int
clock_gettime(clockid_t id, struct timespec *ts)
{
    int r;
    if (!real())
        return -1;
    r = real()(id, ts);
    if (r == 0 && (id == CLOCK_REALTIME || id == CLOCK_REALTIME_COARSE))
        shift(ts, offset());
    return r;
}

int
gettimeofday(struct timeval *tv, void *tz)
{
    struct timespec ts;
    (void)tz;
    if (clock_gettime(CLOCK_REALTIME, &ts) != 0)
        return -1;
    tv->tv_sec = ts.tv_sec;
    tv->tv_usec = (suseconds_t)(ts.tv_nsec / 1000);
    return 0;
}

time_t
time(time_t *t)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_REALTIME, &ts) != 0)
        return (time_t)-1;
    if (t)
        *t = ts.tv_sec;
    return ts.tv_sec;
}
