/*
 * scd_notify.c - READY / STATUS / WATCHDOG (scd_notify.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_notify.h"

#include <stdint.h>
#include <stdio.h>
#include <time.h>

#ifdef SELFCAL_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

static struct {
    uint64_t wd_usec;     /* 0 = no watchdog */
    double next_wd;       /* CLOCK_MONOTONIC, s */
} N;

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
notify_send(const char *msg)
{
#ifdef SELFCAL_HAVE_SYSTEMD
    sd_notify(0, msg);
#else
    (void)msg;
#endif
}

void
scd_notify_init(void)
{
    N.wd_usec = 0;
#ifdef SELFCAL_HAVE_SYSTEMD
    if (sd_watchdog_enabled(0, &N.wd_usec) <= 0)
        N.wd_usec = 0;
#endif
    N.next_wd = mono_s();
}

void
scd_notify_fini(void)
{
    notify_send("STOPPING=1");
}

void
scd_notify_ready(const char *status)
{
    char msg[300];
    snprintf(msg, sizeof(msg), "READY=1\nSTATUS=%s", status);
    notify_send(msg);
}

void
scd_notify_status(const char *status)
{
    char msg[300];
    snprintf(msg, sizeof(msg), "STATUS=%s", status);
    notify_send(msg);
}

void
scd_notify_reloading(int done)
{
    notify_send(done ? "READY=1" : "RELOADING=1");
}

int
scd_notify_tick(void)
{
    double t = mono_s(), half;
    if (!N.wd_usec)
        return -1;
    half = 0.5e-6 * (double)N.wd_usec;
    if (t >= N.next_wd) {
        notify_send("WATCHDOG=1");
        N.next_wd = t + half;
    }
    return (int)((N.next_wd - t) * 1e3) + 1;
}
