/*
 * netmsg.h - the messages that radars and the network solver exchange
 * through an MQTT broker (docs/net-schema.md): a radar's pass record (its
 * normal points with their sigmas, the corrections in force, the
 * meteorology and Earth orientation it was processed with), a radar's
 * description (its site, the terms it wants estimated, whether it is a
 * reference), and the solver's per-radar corrections.
 *
 * Each message is one JSON object with "schema": "selfcal-net", an integer
 * "version" and a "kind" ("pass", "radar", "corr").  A reader refuses a
 * version newer than its own (NETMSG_VERSION) and ignores members it does
 * not know (additions an older reader may skip keep the version; a change
 * of meaning bumps it).  Every double is written with %.17g and at least
 * one of '.', 'e' (so -0.0 and 1.0 stay doubles): the round trip is bit
 * for bit.  Quantities are SI (m, rad, s); epochs are TAI as integer
 * seconds since 2000-01-01 and a fraction in [0, 1) (time.h), so 1 ns
 * and better survive.  The points are an array of rows whose columns are
 * named by "point_fields", so a row costs no key per value.
 *
 * Decoding is strict: the whole buffer one JSON value (nothing after it,
 * no NUL byte, nesting at most NETMSG_MAX_DEPTH), every required member of
 * the right type, every number finite, ids of 1..NETMSG_ID_MAX-1
 * characters [A-Za-z0-9_.-] (each is an MQTT topic level), points in time
 * order with sigmas > 0.  A failure returns -1 with a sentence in why
 * and leaves nothing allocated.
 *
 * A pass is identified by (radar, pass_id); its "revision" orders the
 * issues of one pass (netstore.h keeps the highest, so duplicates and
 * reordering change nothing).
 *
 * Prefix netmsg_.  Depends on json-c.
 */
#ifndef SELFCAL_SUPPORT_NETMSG_H
#define SELFCAL_SUPPORT_NETMSG_H

#include <stddef.h>
#include <stdint.h>

#include "selfcal/campaign.h"
#include "selfcal/obsmodel.h"
#include "selfcal/time.h"
#include "selfcal/wbpolicy.h"

#define NETMSG_SCHEMA "selfcal-net"
#define NETMSG_VERSION 1
#define NETMSG_ID_MAX 64              /* ids: 1..63 characters */
#define NETMSG_MAX_POINTS 100000      /* points in one pass record */
#define NETMSG_MAX_PASS_IDS 100000    /* pass ids in one correction */
#define NETMSG_MAX_DEPTH 8            /* JSON nesting */
#define NETMSG_WHY_MAX 200
#define NETMSG_MAX_REVISION (INT64_C(1) << 53)  /* exact as a double too */

enum { NETMSG_KIND_NONE = 0, NETMSG_KIND_PASS = 1, NETMSG_KIND_RADAR = 2,
       NETMSG_KIND_CORR = 3 };

/* one pass of one radar: what the campaign needs of it, as measured */
typedef struct {
    char radar[NETMSG_ID_MAX];
    char pass_id[NETMSG_ID_MAX];  /* unique per radar */
    char target[NETMSG_ID_MAX];   /* satellite (the same text is the same
                                     satellite for every radar) */
    long revision;                /* >= 0; a higher one replaces the pass */
    char source[NETMSG_ID_MAX];   /* who made it ("selfcald 0.1.0"), may be "" */
    sc_epoch t_start, t_end;      /* first and last tag (TAI) */
    double max_el_rad;
    int link_only;                /* 1: too low for a single-pass solve,
                                     kept for linking */
    double c[SC_WB_N];            /* corrections in force during the pass
                                     (wbpolicy.h: range m, azimuth rad,
                                     elevation rad, time tag s); the points
                                     are measured with them: measured =
                                     true + b + c */
    double pm[SC_CT_N];           /* the unit's pointing terms in force
                                     during the pass (campaign.h's CA, NPAE,
                                     TN, TE, TF, RS, ACEC, ACES; the others
                                     0): the points carry their effect at
                                     the measured angles, as they carry c */
    double e0_prep_rad;           /* the elevation bias the refraction was
                                     evaluated at, in the points' frame
                                     (corrections in force included) */
    int have_met;                 /* 1: met[] holds what the refraction
                                     used (mean over the pass) */
    double met[3];                /* pressure hPa, temperature C, RH % */
    int have_eop;                 /* 1: the Earth orientation used */
    sc_epoch eop_t;               /* ... at this epoch */
    double dut1_s, xp_rad, yp_rad;
    int n;                        /* points, 1..NETMSG_MAX_POINTS */
    sc_obs *obs;                  /* [n], in time order (malloc'd) */
    double (*sigma)[3];           /* [n] m, rad, rad, each > 0 */
    double (*refr)[2];            /* [n] or NULL: delay m, bending rad
                                     removed (campaign.h, KR) */
    double (*refr_de)[2];         /* [n] or NULL: their derivatives with
                                     respect to elevation */
} netmsg_pass;

/* a radar's description (retained on the broker) */
typedef struct {
    char radar[NETMSG_ID_MAX];
    long revision;
    char source[NETMSG_ID_MAX];
    double lat_deg, lon_deg, h_m; /* geodetic (WGS 84), m */
    int reference;                /* 1: every term held (a reference) */
    unsigned estimate;            /* SC_CT_BIT set wanted */
    double value[SC_CT_N];        /* held values / prior means, SI */
    double prior_sigma[SC_CT_N];  /* > 0: a prior, SI; 0 none */
    double consider_sigma[SC_CT_N]; /* > 0: the uncertainty a held term adds
                                     to the consider covariance, SI (dT: the
                                     timing system's, which the gate also
                                     judges dT's sigma against); 0: the
                                     campaign's default */
    double sigma[3];              /* per-sample noise m, rad, rad (> 0) */
    int tag_ref;                  /* sc_timetag_ref of its tags */
} netmsg_radar;

/* one radar's corrections from a network solve */
typedef struct {
    double value, sigma, sigma_consider;   /* SI (campaign.h's units) */
    int status;                   /* SC_CAMP_ESTIMATED ... SC_CAMP_REFERENCE */
} netmsg_term;

typedef struct {
    char radar[NETMSG_ID_MAX];
    char solution[NETMSG_ID_MAX]; /* the solution's id: the same passes and
                                     configuration give the same id */
    char reference[NETMSG_ID_MAX];/* the reference radar, "" none */
    char source[NETMSG_ID_MAX];
    int status;                   /* sc_status of the solve (SC_OK, ...) */
    int converged, iterations;
    int n_radars, n_passes_total, n_clusters;
    double sigma0_sq;
    netmsg_term term[SC_CT_N];    /* R0 .. DT (campaign.h order) */
    int n_pass_ids;               /* this radar's passes used */
    char (*pass_ids)[NETMSG_ID_MAX]; /* [n_pass_ids] (malloc'd), or NULL */
} netmsg_corr;

/*
 * netmsg_encode_pass / _radar / _corr - the message as JSON text.
 * Returned: *text (malloc'd, NUL-terminated; free()) and *len (without
 *   the NUL).  Status: 0, or -1 with why (an invalid field, out of
 *   memory); the same checks as the decoder, so what is sent decodes.
 */
int netmsg_encode_pass(const netmsg_pass *p, char **text, size_t *len, char *why, size_t n);
int netmsg_encode_radar(const netmsg_radar *r, char **text, size_t *len, char *why, size_t n);
int netmsg_encode_corr(const netmsg_corr *c, char **text, size_t *len, char *why, size_t n);

/*
 * netmsg_decode_pass / _radar / _corr - buf[len] (need not be
 * NUL-terminated) into *out (arrays malloc'd: netmsg_pass_free,
 * netmsg_corr_free).  0, or -1 with why and *out zeroed.
 */
int netmsg_decode_pass(const char *buf, size_t len, netmsg_pass *p, char *why, size_t n);
int netmsg_decode_radar(const char *buf, size_t len, netmsg_radar *r, char *why, size_t n);
int netmsg_decode_corr(const char *buf, size_t len, netmsg_corr *c, char *why, size_t n);

/* netmsg_topic - the topic a message goes to under prefix
 * (PREFIX/RADAR/desc, PREFIX/RADAR/pass/PASS_ID, PREFIX/RADAR/corr) and
 * whether it is retained (descriptions and corrections), from its envelope
 * (the points are not decoded); 0, or -1 with why */
int netmsg_topic(const char *buf, size_t len, const char *prefix, char *topic, size_t n,
                 int *retain, char *why, size_t wn);

/* netmsg_kind - the kind of a message (NETMSG_KIND_*) after the envelope's
 * checks (JSON, schema, version); NETMSG_KIND_NONE with why */
int netmsg_kind(const char *buf, size_t len, char *why, size_t n);

void netmsg_pass_free(netmsg_pass *p);
void netmsg_corr_free(netmsg_corr *c);

/* netmsg_radar_defaults - zero, the default estimate set, the seed's
 * sigmas (5 m, 0.14 mrad, 0.14 mrad), tags at reception */
void netmsg_radar_defaults(netmsg_radar *r);

/* netmsg_id_ok - 1 when s is a valid id (above) */
int netmsg_id_ok(const char *s);

/* netmsg_digest - FNV-1a 64 of bytes (message identity, solution ids) */
uint64_t netmsg_digest(const void *buf, size_t len, uint64_t seed);
#define NETMSG_DIGEST_SEED 0xcbf29ce484222325ull

/* 1 when term (SC_CT_*) is one of a unit's pointing terms in force
 * (CA, NPAE, TN, TE, TF, RS, ACEC, ACES) */
int netmsg_pm_term(int term);

/* names of the term statuses in the messages ("estimated", "not_wanted",
 * "held_sigma", "held_vif", "held_noinfo", "reference") */
const char *netmsg_status_name(int status);

#endif
