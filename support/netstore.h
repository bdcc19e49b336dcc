/*
 * netstore.h - the network solver's idempotent store of what the radars
 * published (netmsg.h): pass records keyed by (radar, pass id), radar
 * descriptions keyed by radar.  A message already held with the same
 * content is a duplicate and changes nothing; a higher revision replaces
 * the one held, a lower one is stale and ignored; the same revision with
 * other content is a conflict (the first is kept, the sender is at fault).
 * The outcome therefore depends only on the set of messages, not on their
 * order or repetition, and netstore_key names that set.
 *
 * Prefix netstore_.
 */
#ifndef SELFCAL_SUPPORT_NETSTORE_H
#define SELFCAL_SUPPORT_NETSTORE_H

#include <stddef.h>
#include <stdint.h>

#include "netmsg.h"

#define NETSTORE_MAX_RADARS 256

enum { NETSTORE_ERROR = -1, NETSTORE_NEW = 0, NETSTORE_REPLACED = 1, NETSTORE_DUPLICATE = 2,
       NETSTORE_STALE = 3, NETSTORE_CONFLICT = 4, NETSTORE_FULL = 5 };

typedef struct {
    netmsg_pass p;
    uint64_t digest;              /* of its canonical encoding */
} netstore_pass;

typedef struct {
    netmsg_radar r;
    uint64_t digest;
} netstore_radar;

typedef struct {
    int n, cap;
    netstore_pass *pass;          /* [n], sorted by (radar, pass_id) */
    int n_radar;
    netstore_radar radar[NETSTORE_MAX_RADARS];  /* sorted by id */
    long changes;                 /* new and replaced messages so far */
    long count[NETSTORE_FULL + 1];/* outcomes so far, by NETSTORE_* */
} netstore;

void netstore_init(netstore *s);
void netstore_free(netstore *s);

/*
 * netstore_put_pass - file *p (decoded; its arrays are taken over in every
 * case and *p is zeroed).  Returns NETSTORE_NEW, _REPLACED, _DUPLICATE,
 * _STALE, _CONFLICT, or NETSTORE_ERROR (out of memory, p invalid).
 */
int netstore_put_pass(netstore *s, netmsg_pass *p);
/* netstore_put_radar - the same for a description (copied); _FULL when
 * NETSTORE_MAX_RADARS are held */
int netstore_put_radar(netstore *s, const netmsg_radar *r);

/* the pass (radar, pass_id) or NULL; the radar or NULL */
const netstore_pass *netstore_find_pass(const netstore *s, const char *radar, const char *id);
const netstore_radar *netstore_find_radar(const netstore *s, const char *radar);

/* netstore_key - a digest of everything held (order-independent: the
 * store is sorted) */
uint64_t netstore_key(const netstore *s);

/* a word for a NETSTORE_* outcome ("new", "duplicate", ...) */
const char *netstore_outcome_name(int outcome);

#endif
