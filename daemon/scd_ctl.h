/*
 * scd_ctl.h - the control socket: a Unix stream socket (mode 0660, group
 * [daemon] control_group) on which selfcalctl sends one line
 *     COMMAND [json]\n
 * with COMMAND one of status, passes, corrections, approve, pause, resume,
 * and reads the reply (human text, or one JSON object with "json") until
 * the daemon closes the connection.  Clients are non-blocking and few
 * (SCD_CTL_MAX_CLIENTS); a client that sends nothing is dropped after 2 s.
 *
 * Prefix scd_ctl_.
 */
#ifndef SELFCAL_SD_CTL_H
#define SELFCAL_SD_CTL_H

#include <poll.h>

#include "scd_conf.h"

#define SCD_CTL_MAX_CLIENTS 8

/* scd_ctl_init - bind and listen (a stale socket file is replaced).
 * Return 0, -1 (logged: fatal at start-up) */
int scd_ctl_init(const scd_config *c);
void scd_ctl_fini(void);
int scd_ctl_pollfds(struct pollfd *fds, int max);
void scd_ctl_handle(const struct pollfd *fds, int n);

#endif
