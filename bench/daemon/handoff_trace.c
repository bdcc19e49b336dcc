/*
 * handoff_trace.c - an LD_PRELOAD shim for the latency part of the daemon's
 * resources benchmark (bench/daemon/run.sh): it time-stamps the moments the
 * daemon does not log, by the library calls that mark them, and appends one
 * line per event to HANDOFF_TRACE_FILE:
 *
 *   submit REALTIME MONO tid      pthread_cond_signal: scd_worker_submit()
 *                                 hands a finished pass to the worker (the
 *                                 daemon's only other call is at shutdown)
 *   wake REALTIME MONO tid        pthread_cond_wait returned: the worker
 *                                 took the job (or a spurious wake-up)
 *   fsync REALTIME MONO tid DUR   fsync / fdatasync, DUR its duration (s)
 *
 * REALTIME = CLOCK_REALTIME s (to compare with the capture's receive
 * stamps), MONO = CLOCK_MONOTONIC s (to compare with the log timestamper,
 * bench/daemon/tstamp.c).  Resolution: clock_gettime's (ns); the cost of
 * one event line is one write(2).  Not part of any product; Linux + glibc.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

typedef int (*sig_fn)(pthread_cond_t *);
typedef int (*wait_fn)(pthread_cond_t *, pthread_mutex_t *);
typedef int (*fsync_fn)(int);

static sig_fn real_signal;
static wait_fn real_wait;
static fsync_fn real_fsync, real_fdatasync;
static int out_fd = -1;

static double
clk(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
sym(void *dst, const char *name)
{
    void *p = dlsym(RTLD_NEXT, name);
    memcpy(dst, &p, sizeof p);
}

__attribute__((constructor)) static void
ht_init(void)
{
    const char *path = getenv("HANDOFF_TRACE_FILE");
    sym(&real_signal, "pthread_cond_signal");
    sym(&real_wait, "pthread_cond_wait");
    sym(&real_fsync, "fsync");
    sym(&real_fdatasync, "fdatasync");
    if (path && path[0])
        out_fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
}

static void
event(const char *what, double real, double mono, double dur)
{
    char line[160];
    int n;
    if (out_fd < 0)
        return;
    n = snprintf(line, sizeof line, "%s %.6f %.6f %ld %.6f\n", what, real, mono,
                 (long)syscall(SYS_gettid), dur);
    if (n > 0 && write(out_fd, line, (size_t)n) < 0)
        out_fd = -1;
}

int
pthread_cond_signal(pthread_cond_t *c)
{
    event("submit", clk(CLOCK_REALTIME), clk(CLOCK_MONOTONIC), 0.0);
    return real_signal(c);
}

int
pthread_cond_wait(pthread_cond_t *c, pthread_mutex_t *m)
{
    int r = real_wait(c, m);
    event("wake", clk(CLOCK_REALTIME), clk(CLOCK_MONOTONIC), 0.0);
    return r;
}

static int
timed(fsync_fn f, int fd)
{
    double r0 = clk(CLOCK_REALTIME), m0 = clk(CLOCK_MONOTONIC);
    int r = f(fd);
    event("fsync", r0, m0, clk(CLOCK_MONOTONIC) - m0);
    return r;
}

int
fsync(int fd)
{
    return timed(real_fsync, fd);
}

int
fdatasync(int fd)
{
    return timed(real_fdatasync, fd);
}
