/*
 * scd_notify.h - systemd's notification protocol (Type=notify): READY=1
 * once the daemon serves, STATUS= lines with the pass state, WATCHDOG=1
 * from the main loop at half the WatchdogSec interval (so a hung loop is
 * restarted).  Through libsystemd when built with it; without it, or when
 * not run by systemd ($NOTIFY_SOCKET unset), every call does nothing.
 *
 * Prefix scd_notify_ (libsystemd's own sd_notify is called only here).
 */
#ifndef SELFCAL_SD_NOTIFY_H
#define SELFCAL_SD_NOTIFY_H

void scd_notify_init(void);
void scd_notify_fini(void);        /* STOPPING=1 */
void scd_notify_ready(const char *status);
void scd_notify_status(const char *status);
void scd_notify_reloading(int done);
/* scd_notify_tick - WATCHDOG=1 when due; returns ms to the next, -1 none */
int scd_notify_tick(void);

#endif
