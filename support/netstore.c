/*
 * netstore.c - the idempotent store of pass records and radar
 * descriptions (netstore.h).  Sorted arrays with binary search: a network
 * of 50 radars and 200 passes a day holds a few thousand passes over the
 * campaign's span.
 */
#include "netstore.h"

#include <stdlib.h>
#include <string.h>

static const char *const outcome_names[] = {"new", "replaced", "duplicate", "stale",
                                            "conflict", "full"};

const char *
netstore_outcome_name(int outcome)
{
    return outcome >= 0 && outcome <= NETSTORE_FULL ? outcome_names[outcome] : "error";
}

void
netstore_init(netstore *s)
{
    memset(s, 0, sizeof *s);
}

void
netstore_free(netstore *s)
{
    int i;
    for (i = 0; i < s->n; i++)
        netmsg_pass_free(&s->pass[i].p);
    free(s->pass);
    memset(s, 0, sizeof *s);
}

static int
pass_cmp(const netmsg_pass *p, const char *radar, const char *id)
{
    int c = strcmp(p->radar, radar);
    return c ? c : strcmp(p->pass_id, id);
}

/* the index of (radar, id), or -(insertion point) - 1 */
static int
pass_index(const netstore *s, const char *radar, const char *id)
{
    int lo = 0, hi = s->n - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2, c = pass_cmp(&s->pass[mid].p, radar, id);
        if (c == 0)
            return mid;
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -lo - 1;
}

static int
outcome(netstore *s, int o)
{
    s->count[o]++;
    if (o == NETSTORE_NEW || o == NETSTORE_REPLACED)
        s->changes++;
    return o;
}

int
netstore_put_pass(netstore *s, netmsg_pass *p)
{
    char *text, why[NETMSG_WHY_MAX];
    size_t len;
    uint64_t d;
    int i;
    if (netmsg_encode_pass(p, &text, &len, why, sizeof why) < 0) {
        netmsg_pass_free(p);
        return NETSTORE_ERROR;
    }
    d = netmsg_digest(text, len, NETMSG_DIGEST_SEED);
    free(text);
    i = pass_index(s, p->radar, p->pass_id);
    if (i >= 0) {
        netstore_pass *h = &s->pass[i];
        int o = p->revision > h->p.revision ? NETSTORE_REPLACED
                : p->revision < h->p.revision ? NETSTORE_STALE
                : d == h->digest ? NETSTORE_DUPLICATE : NETSTORE_CONFLICT;
        if (o == NETSTORE_REPLACED) {
            netmsg_pass_free(&h->p);
            h->p = *p;
            h->digest = d;
            memset(p, 0, sizeof *p);
        } else {
            netmsg_pass_free(p);
        }
        return outcome(s, o);
    }
    i = -i - 1;
    if (s->n == s->cap) {
        int cap = s->cap ? 2 * s->cap : 64;
        netstore_pass *q = realloc(s->pass, (size_t)cap * sizeof *q);
        if (!q) {
            netmsg_pass_free(p);
            return NETSTORE_ERROR;
        }
        s->pass = q;
        s->cap = cap;
    }
    memmove(&s->pass[i + 1], &s->pass[i], (size_t)(s->n - i) * sizeof *s->pass);
    s->pass[i].p = *p;
    s->pass[i].digest = d;
    s->n++;
    memset(p, 0, sizeof *p);
    return outcome(s, NETSTORE_NEW);
}

int
netstore_put_radar(netstore *s, const netmsg_radar *r)
{
    char *text, why[NETMSG_WHY_MAX];
    size_t len;
    uint64_t d;
    int i, o;
    if (netmsg_encode_radar(r, &text, &len, why, sizeof why) < 0)
        return NETSTORE_ERROR;
    d = netmsg_digest(text, len, NETMSG_DIGEST_SEED);
    free(text);
    for (i = 0; i < s->n_radar && strcmp(s->radar[i].r.radar, r->radar) < 0; i++)
        ;
    if (i < s->n_radar && !strcmp(s->radar[i].r.radar, r->radar)) {
        netstore_radar *h = &s->radar[i];
        o = r->revision > h->r.revision ? NETSTORE_REPLACED
            : r->revision < h->r.revision ? NETSTORE_STALE
            : d == h->digest ? NETSTORE_DUPLICATE : NETSTORE_CONFLICT;
        if (o == NETSTORE_REPLACED) {
            h->r = *r;
            h->digest = d;
        }
        return outcome(s, o);
    }
    if (s->n_radar == NETSTORE_MAX_RADARS)
        return outcome(s, NETSTORE_FULL);
    memmove(&s->radar[i + 1], &s->radar[i], (size_t)(s->n_radar - i) * sizeof *s->radar);
    s->radar[i].r = *r;
    s->radar[i].digest = d;
    s->n_radar++;
    return outcome(s, NETSTORE_NEW);
}

const netstore_pass *
netstore_find_pass(const netstore *s, const char *radar, const char *id)
{
    int i = pass_index(s, radar, id);
    return i >= 0 ? &s->pass[i] : NULL;
}

const netstore_radar *
netstore_find_radar(const netstore *s, const char *radar)
{
    int i;
    for (i = 0; i < s->n_radar; i++)
        if (!strcmp(s->radar[i].r.radar, radar))
            return &s->radar[i];
    return NULL;
}

uint64_t
netstore_key(const netstore *s)
{
    uint64_t h = NETMSG_DIGEST_SEED;
    int i;
    for (i = 0; i < s->n_radar; i++)
        h = netmsg_digest(&s->radar[i].digest, sizeof s->radar[i].digest, h);
    for (i = 0; i < s->n; i++)
        h = netmsg_digest(&s->pass[i].digest, sizeof s->pass[i].digest, h);
    return h;
}
