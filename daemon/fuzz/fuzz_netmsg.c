/*
 * fuzz_netmsg.c - libFuzzer harness for the network messages
 * (support/netmsg.c: the JSON a broker delivers from anyone who can
 * publish).  The first byte chooses the reader: a pass record, a radar
 * description, a radar's corrections, or the envelope alone (netmsg_kind,
 * netmsg_topic); the rest is the message.  Contract checked:
 *  - a refusal is -1 with a reason (why non-empty) and the output zeroed
 *    (no array left to free);
 *  - an accepted message re-encodes (the encoder's checks are the
 *    decoder's), the encoding decodes again, and that re-encodes to the
 *    same bytes (a round trip is a fixed point: nothing is lost or
 *    altered on the way to the solver's store);
 *  - the envelope readers agree with the decoders: a message a decoder
 *    accepts has that kind, and its topic is made.
 *  Built and run by daemon/fuzz/run.sh (where json-c is installed: netmsg
 * is in selfcald_core with the network mode).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "netmsg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* every byte of p is 0 */
static int
all_zero(const void *p, size_t n)
{
    const unsigned char *c = p;
    size_t i;
    for (i = 0; i < n; i++)
        if (c[i])
            return 0;
    return 1;
}

/* text[len] decodes as kind and the re-encoding is a fixed point */
static void
round_trip(int kind, const char *text, size_t len)
{
    char why[NETMSG_WHY_MAX], *t2 = NULL;
    size_t l2 = 0;
    int st = -1;
    if (kind == NETMSG_KIND_PASS) {
        netmsg_pass p;
        st = netmsg_decode_pass(text, len, &p, why, sizeof why);
        if (st == 0)
            st = netmsg_encode_pass(&p, &t2, &l2, why, sizeof why);
        netmsg_pass_free(&p);
    } else if (kind == NETMSG_KIND_RADAR) {
        netmsg_radar r;
        st = netmsg_decode_radar(text, len, &r, why, sizeof why);
        if (st == 0)
            st = netmsg_encode_radar(&r, &t2, &l2, why, sizeof why);
    } else {
        netmsg_corr c;
        st = netmsg_decode_corr(text, len, &c, why, sizeof why);
        if (st == 0)
            st = netmsg_encode_corr(&c, &t2, &l2, why, sizeof why);
        netmsg_corr_free(&c);
    }
    if (st != 0 || l2 != len || memcmp(t2, text, len) != 0)
        abort();
    free(t2);
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char why[NETMSG_WHY_MAX], topic[512], *text = NULL;
    const char *buf = (const char *)data + 1;
    size_t len = size ? size - 1 : 0, tl = 0;
    int sel, st, kind = NETMSG_KIND_NONE, retain;
    if (size < 1)
        return 0;
    sel = data[0] % 4;
    why[0] = '\0';
    if (sel == 0) {
        netmsg_pass p;
        st = netmsg_decode_pass(buf, len, &p, why, sizeof why);
        if (st < 0 && (!why[0] || !all_zero(&p, sizeof p)))
            abort();
        if (st == 0) {
            kind = NETMSG_KIND_PASS;
            if (p.n < 1 || p.n > NETMSG_MAX_POINTS ||
                netmsg_encode_pass(&p, &text, &tl, why, sizeof why) < 0)
                abort();
        }
        netmsg_pass_free(&p);
    } else if (sel == 1) {
        netmsg_radar r;
        st = netmsg_decode_radar(buf, len, &r, why, sizeof why);
        if (st < 0 && (!why[0] || !all_zero(&r, sizeof r)))
            abort();
        if (st == 0) {
            kind = NETMSG_KIND_RADAR;
            if (netmsg_encode_radar(&r, &text, &tl, why, sizeof why) < 0)
                abort();
        }
    } else if (sel == 2) {
        netmsg_corr c;
        st = netmsg_decode_corr(buf, len, &c, why, sizeof why);
        if (st < 0 && (!why[0] || !all_zero(&c, sizeof c)))
            abort();
        if (st == 0) {
            kind = NETMSG_KIND_CORR;
            if (c.n_pass_ids < 0 || (c.n_pass_ids > 0 && !c.pass_ids) ||
                netmsg_encode_corr(&c, &text, &tl, why, sizeof why) < 0)
                abort();
        }
        netmsg_corr_free(&c);
    } else {
        /* the envelope alone: a kind, or none with a reason; a topic for
         * every kind it names */
        kind = netmsg_kind(buf, len, why, sizeof why);
        if (kind == NETMSG_KIND_NONE && !why[0])
            abort();
        st = netmsg_topic(buf, len, "selfcal/v1", topic, sizeof topic, &retain, why, sizeof why);
        if (st == 0 && (strncmp(topic, "selfcal/v1/", 11) != 0 || kind == NETMSG_KIND_NONE))
            abort();
        return 0;
    }
    if (!text)
        return 0;
    /* what a decoder took: its kind, its topic, and a fixed point */
    if (netmsg_kind(text, tl, why, sizeof why) != kind ||
        netmsg_kind(buf, len, why, sizeof why) != kind ||
        netmsg_topic(text, tl, "selfcal/v1", topic, sizeof topic, &retain, why, sizeof why) < 0)
        abort();
    round_trip(kind, text, tl);
    free(text);
    return 0;
}
