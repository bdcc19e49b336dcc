/*
 * scd_ctl.h - the control socket: a Unix stream socket (mode 0660, group
 * [daemon] control_group) on which selfcalctl sends one line
 *     COMMAND [json]\n
 * with COMMAND one of status, passes, corrections, approve, pause, resume,
 * and reads the reply (human text, or one JSON object with "json") until
 * the daemon closes the connection.  Clients are non-blocking and few
 * (SCD_CTL_MAX_CLIENTS); a client that sends nothing is dropped after 2 s,
 * told so; with the table full the oldest client still without a request
 * is dropped (told "error: busy") for the new one.  A request with a NUL
 * byte is answered "error: malformed request".
 *
 * Prefix scd_ctl_.
 */
#ifndef SELFCAL_SD_CTL_H
#define SELFCAL_SD_CTL_H

#include <poll.h>

#include "scd_conf.h"

#define SCD_CTL_MAX_CLIENTS 8

/* scd_ctl_init - bind and listen (a stale socket file, on which nobody
 * listens, is replaced).  Return 0, -1 (logged: fatal at start-up), -2
 * (logged: a live process listens on the socket; it is left alone) */
int scd_ctl_init(const scd_config *c);
void scd_ctl_fini(void);
int scd_ctl_pollfds(struct pollfd *fds, int max);
void scd_ctl_handle(const struct pollfd *fds, int n);
/* scd_ctl_archive_campaign - a new campaign update's JSON (that of
 * `selfcalctl --json campaign`) to state_dir/reports/archive/
 * campaign-<finished UTC>-<seq>.json, the oldest beyond [daemon]
 * reports_keep removed; nothing when the latest update is archived */
void scd_ctl_archive_campaign(void);

#endif
