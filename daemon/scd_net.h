/*
 * scd_net.h - the daemon's side of the network mode (docs/net-schema.md):
 * each pass whose campaign points are kept is published as a pass record
 * (support/netmsg.h) to an MQTT broker, and the network solver's
 * corrections for this radar are received.
 *
 * Nothing here blocks the poll loop: libmosquitto is driven by hand
 * (its socket in selfcald's ppoll, mosquitto_loop_read / _write / _misc,
 * mosquitto_reconnect_async), so a broker that is down, slow or
 * unreachable costs the loop nothing.  (A [net] host given as a name is
 * resolved by libmosquitto's getaddrinfo, which may block; give an
 * address where the resolver may be slow.)
 *
 * Durability is the queue's, not the broker's: a pass record is written
 * and fsynced into [net] queue_dir (support/netq.h) before it is
 * published with QoS 1, and removed only on the broker's PUBACK; at every
 * (re)connection whatever the queue holds is published again, the radar's
 * description (retained) with it.  A broker that is down while passes
 * end, or a daemon restarted, loses no pass; a repeat is the same bytes
 * under the same (radar, pass_id, revision), which the solver's store
 * counts as a duplicate.  So the session is a clean one (no broker-side
 * state to expire), and the subscription to PREFIX/RADAR/corr is made
 * again at each connection: the retained corrections arrive then.
 *
 * Corrections received are accepted when they are this radar's, of a
 * solution id not seen before, converged and of status 0; they are
 * logged, shown (selfcalctl status, "net") and handed to the write-back
 * policy (scd_writeback_network: in propose mode a proposal, never a
 * write without an operator), with the count of successive solutions
 * whose zero values agreed within [campaign] agree_k of their sigmas, the
 * campaign's rule, as the policy's agreement.
 *
 * Without SELFCAL_HAVE_NET (SELFCAL_BUILD_NET=OFF) the functions do
 * nothing and the configuration refuses [net] enable = yes.
 *
 * Prefix scd_net_.
 */
#ifndef SELFCAL_SD_NET_H
#define SELFCAL_SD_NET_H

#include <poll.h>

#include "scd_conf.h"
#include "scd_points.h"
#include "scd_state.h"

#define SCD_NET_ERR_MAX 200

typedef struct {
    int enabled, connected;
    char broker[300];                /* HOST:PORT */
    char radar[64];
    int queued;                      /* messages in the queue (not acknowledged) */
    unsigned long published, acked, refused, connects;
    char last_error[SCD_NET_ERR_MAX];
    /* the last corrections accepted (solution "" none) */
    char solution[64], reference[64];
    double received_unix;            /* host time, s since 1970 */
    int n_passes, n_radars, iterations;
    double sigma0_sq;
    double value[3], sigma[3];       /* R0 m, IA rad, IE rad */
    int dt_status;                   /* the time-tag bias: its SC_CAMP_* status */
    double dt_s, dt_sigma_s;         /* ... its value and sigma (s) when
                                        estimated (against the reference:
                                        the clock's error); 0 otherwise */
    int agree;                       /* successive solutions that agreed
                                        ([campaign] agree_k) */
    unsigned long corr_received, corr_refused;
    /* the end-to-end acknowledgement: pass records the broker has
     * acknowledged that no solution has listed yet (sent again with
     * back-off), those a solution listed since the start, those sent
     * again, those given up ([net] resend_max_age_days) */
    int awaiting;
    unsigned long used, resent, given_up;
} scd_net_status;

/* scd_net_init - with [net] enable: the queue directory, the client, the
 * description queued, the first connection started (not awaited).  0, or
 * -1 logged (the queue cannot be made, the password file unreadable) */
int scd_net_init(const scd_config *c);
void scd_net_fini(void);
/* a reloaded configuration: [net] keys need a restart (the reload says so) */
void scd_net_conf(const scd_config *c);

/* the client's socket for ppoll (0 or 1 entries), and its handling */
int scd_net_pollfds(struct pollfd *fds, int max);
void scd_net_handle(const struct pollfd *fds, int n);
/* keep-alive, reconnection: every loop turn; ms until it is due again */
void scd_net_tick(void);
int scd_net_timeout_ms(void);

/* scd_net_pass - pass p (its record r) queued and published */
void scd_net_pass(const scd_points_pass *p, const scd_pass_rec *r);

void scd_net_status_get(scd_net_status *s);

#endif
