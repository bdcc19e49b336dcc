/*
 * scd_log.c - levels, syslog or stderr, fault counters (scd_log.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_log.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static pthread_mutex_t log_lock = PTHREAD_MUTEX_INITIALIZER;
static int log_level = LOG_INFO;
static int log_stderr = 1;
static unsigned long fault_count[SCD_F_N];

static const char *const fault_names[SCD_F_N] = {
    "config", "port", "modbus", "frame", "clock", "time_order", "state", "disk_full",
    "pass_overflow", "queue_full", "estimate", "inconsistent", "wb_verify", "wb_alarm",
    "control", "eop", "met"};

static const char *const level_names[LOG_DEBUG + 1] = {
    "emerg", "alert", "crit", "err", "warning", "notice", "info", "debug"};

void
scd_log_init(int level, int to_stderr)
{
    pthread_mutex_lock(&log_lock);
    log_level = level;
    log_stderr = to_stderr;
    memset(fault_count, 0, sizeof(fault_count));
    pthread_mutex_unlock(&log_lock);
    if (!to_stderr)
        openlog("selfcald", LOG_PID | LOG_NDELAY, LOG_DAEMON);
}

void
scd_log_fini(void)
{
    if (!log_stderr)
        closelog();
}

void
scd_log_set_level(int level)
{
    pthread_mutex_lock(&log_lock);
    log_level = level;
    pthread_mutex_unlock(&log_lock);
}

static void
vlog(int level, const char *fmt, va_list ap)
{
    char msg[1024];
    vsnprintf(msg, sizeof(msg), fmt, ap);
    pthread_mutex_lock(&log_lock);
    if (level <= log_level) {
        if (log_stderr)
            fprintf(stderr, "selfcald: %s: %s\n", level_names[level], msg);
        else
            syslog(level, "%s", msg);
    }
    pthread_mutex_unlock(&log_lock);
}

void
scd_log(int level, const char *fmt, ...)
{
    va_list ap;
    if (level < 0 || level > LOG_DEBUG)
        level = LOG_ERR;
    va_start(ap, fmt);
    vlog(level, fmt, ap);
    va_end(ap);
}

void
scd_log_fault(scd_fault k, const char *fmt, ...)
{
    va_list ap;
    if ((int)k < 0 || k >= SCD_F_N)
        k = SCD_F_CONTROL;
    pthread_mutex_lock(&log_lock);
    fault_count[k]++;
    pthread_mutex_unlock(&log_lock);
    va_start(ap, fmt);
    vlog(LOG_WARNING, fmt, ap);
    va_end(ap);
}

void
scd_log_fault_count(scd_fault k, unsigned long n)
{
    if ((int)k < 0 || k >= SCD_F_N)
        k = SCD_F_CONTROL;
    pthread_mutex_lock(&log_lock);
    fault_count[k] += n;
    pthread_mutex_unlock(&log_lock);
}

unsigned long
scd_log_count(scd_fault k)
{
    unsigned long n;
    if ((int)k < 0 || k >= SCD_F_N)
        return 0;
    pthread_mutex_lock(&log_lock);
    n = fault_count[k];
    pthread_mutex_unlock(&log_lock);
    return n;
}

const char *
scd_log_fault_name(scd_fault k)
{
    return (int)k >= 0 && k < SCD_F_N ? fault_names[k] : "?";
}

int
scd_log_level_from_name(const char *s)
{
    int i;
    for (i = LOG_ERR; i <= LOG_DEBUG; i++)
        if (!strcmp(s, level_names[i]))
            return i;
    return -1;
}
