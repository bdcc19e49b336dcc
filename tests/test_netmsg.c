/*
 * test_netmsg.c - the network messages (support/netmsg.c) and their
 * idempotent store (support/netstore.c), docs/net-schema.md.
 *
 *  - round trips bit for bit: a pass record whose numbers include the
 *    awkward doubles (-0.0, 1.0, the smallest subnormal, 1e300, a
 *    fraction just below 1, pi's neighbours), with both refraction
 *    columns; a radar description; a correction; each decoded value's
 *    bits equal the encoded one's, and encoding the decoded message gives
 *    the same text;
 *  - malformed messages from a table (legend, text, what the error must
 *    say), every truncation of a valid message, and garbage bytes: each
 *    refused with a reason and nothing allocated;
 *  - a newer schema version refused, an older reader's unknown members
 *    ignored;
 *  - the store: a duplicate changes nothing, the same passes in another
 *    order give the same key, a higher revision replaces, a lower one is
 *    stale, the same revision with other content is a conflict;
 *  - the queue directory (support/netq.c) and a message's topic.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"
#include "netmsg.h"
#include "netq.h"
#include "netstore.h"
#include "selfcal/selfcal.h"

#define NPT 40

static uint64_t
bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static void
same_bits(double got, double want, const char *what, int i)
{
    if (bits(got) != bits(want))
        fail_msg("%s[%d]: got %.17g (%016llx), want %.17g (%016llx)", what, i, got,
                 (unsigned long long)bits(got), want, (unsigned long long)bits(want));
}

/* a pass with awkward numbers; arrays malloc'd */
static void
make_pass(netmsg_pass *p, const char *radar, const char *id, int t0)
{
    static const double odd[] = {-0.0, 1.0, 4.9406564584124654e-324, 1e300, 0.99999999999999989,
                                 3.1415926535897931, 3.1415926535897927, -2.5e-17, 6378137.0};
    int i, k;
    memset(p, 0, sizeof *p);
    snprintf(p->radar, sizeof p->radar, "%s", radar);
    snprintf(p->pass_id, sizeof p->pass_id, "%s", id);
    snprintf(p->target, sizeof p->target, "25544");
    snprintf(p->source, sizeof p->source, "test_netmsg");
    p->revision = 0;
    p->t_start.s = 825000000 + t0;
    p->t_start.f = 0.125;
    p->t_end.s = p->t_start.s + NPT;
    p->t_end.f = 0.99999999999999989;
    p->max_el_rad = 1.2217304763960306;
    p->c[0] = -210.0;
    p->c[1] = -0.011;
    p->c[2] = 0.021;
    p->c[3] = -0.0;
    p->e0_prep_rad = 0.021 - 1e-9;
    p->pm[SC_CT_CA] = 1.5e-4;
    p->pm[SC_CT_RS] = -8e-6;
    p->have_met = 1;
    p->met[0] = 1013.25, p->met[1] = 15.0, p->met[2] = 60.0;
    p->have_eop = 1;
    p->eop_t = p->t_start;
    p->dut1_s = 0.0672045, p->xp_rad = 5.094e-7, p->yp_rad = 1.887e-6;
    p->n = NPT;
    p->obs = calloc(NPT, sizeof *p->obs);
    p->sigma = calloc(NPT, sizeof *p->sigma);
    p->refr = calloc(NPT, sizeof *p->refr);
    p->refr_de = calloc(NPT, sizeof *p->refr_de);
    assert_non_null(p->obs && p->sigma && p->refr && p->refr_de);
    for (i = 0; i < NPT; i++) {
        double u = odd[i % 9];
        p->obs[i].t.s = p->t_start.s + i;
        p->obs[i].t.f = i == NPT - 1 ? 0.99999999999999989 : (double)i / 7.0 - floor(i / 7.0);
        p->obs[i].range_m = 1.0e6 + 1234.5678901234567 * i + (i % 9 == 2 ? u : 0.0);
        p->obs[i].az_rad = i % 9 == 0 ? -0.0 : sin(0.1 * i) + 3.0;
        p->obs[i].el_rad = 0.1 + 0.02 * i + u * 1e-20;
        p->obs[i].flags = (unsigned)(i % 16);
        for (k = 0; k < 3; k++)
            p->sigma[i][k] = (k ? 1.4e-4 : 5.0) / sqrt(1.0 + i + k);
        p->refr[i][0] = u == 1e300 ? 1e300 : 2.3 + u;
        p->refr[i][1] = 1e-3 / (1.0 + i);
        p->refr_de[i][0] = -1.0 / 3.0 * i;
        p->refr_de[i][1] = -0.017;
    }
}

static void
check_pass_equal(const netmsg_pass *a, const netmsg_pass *b)
{
    int i, k;
    assert_string_equal(a->radar, b->radar);
    assert_string_equal(a->pass_id, b->pass_id);
    assert_string_equal(a->target, b->target);
    assert_string_equal(a->source, b->source);
    assert_int_equal(a->revision, b->revision);
    assert_true(a->t_start.s == b->t_start.s && a->t_end.s == b->t_end.s);
    same_bits(a->t_start.f, b->t_start.f, "t_start.f", 0);
    same_bits(a->t_end.f, b->t_end.f, "t_end.f", 0);
    same_bits(a->max_el_rad, b->max_el_rad, "max_el", 0);
    for (k = 0; k < SC_WB_N; k++)
        same_bits(a->c[k], b->c[k], "c", k);
    same_bits(a->e0_prep_rad, b->e0_prep_rad, "e0", 0);
    for (k = 0; k < SC_CT_N; k++)
        same_bits(a->pm[k], b->pm[k], "pm", k);
    assert_int_equal(a->have_met, b->have_met);
    assert_int_equal(a->have_eop, b->have_eop);
    for (k = 0; a->have_met && k < 3; k++)
        same_bits(a->met[k], b->met[k], "met", k);
    if (a->have_eop) {
        assert_true(a->eop_t.s == b->eop_t.s);
        same_bits(a->eop_t.f, b->eop_t.f, "eop_t.f", 0);
        same_bits(a->dut1_s, b->dut1_s, "dut1", 0);
        same_bits(a->xp_rad, b->xp_rad, "xp", 0);
        same_bits(a->yp_rad, b->yp_rad, "yp", 0);
    }
    assert_int_equal(a->n, b->n);
    assert_true((a->refr == NULL) == (b->refr == NULL));
    assert_true((a->refr_de == NULL) == (b->refr_de == NULL));
    for (i = 0; i < a->n; i++) {
        assert_true(a->obs[i].t.s == b->obs[i].t.s);
        assert_int_equal(a->obs[i].flags, b->obs[i].flags);
        same_bits(a->obs[i].t.f, b->obs[i].t.f, "t.f", i);
        same_bits(a->obs[i].range_m, b->obs[i].range_m, "range", i);
        same_bits(a->obs[i].az_rad, b->obs[i].az_rad, "az", i);
        same_bits(a->obs[i].el_rad, b->obs[i].el_rad, "el", i);
        for (k = 0; k < 3; k++)
            same_bits(a->sigma[i][k], b->sigma[i][k], "sigma", i);
        for (k = 0; a->refr && k < 2; k++)
            same_bits(a->refr[i][k], b->refr[i][k], "refr", i);
        for (k = 0; a->refr_de && k < 2; k++)
            same_bits(a->refr_de[i][k], b->refr_de[i][k], "refr_de", i);
    }
}

static void
test_pass_round_trip(void **state)
{
    netmsg_pass p, q;
    char *t1, *t2, why[NETMSG_WHY_MAX];
    size_t n1, n2;
    (void)state;
    make_pass(&p, "A", "20260301T040632Z", 0);
    assert_int_equal(netmsg_encode_pass(&p, &t1, &n1, why, sizeof why), 0);
    assert_int_equal(strlen(t1), n1);
    assert_int_equal(netmsg_kind(t1, n1, why, sizeof why), NETMSG_KIND_PASS);
    if (netmsg_decode_pass(t1, n1, &q, why, sizeof why) < 0)
        fail_msg("decode: %s", why);
    check_pass_equal(&q, &p);
    assert_int_equal(netmsg_encode_pass(&q, &t2, &n2, why, sizeof why), 0);
    assert_int_equal(n1, n2);
    assert_memory_equal(t1, t2, n1);
    printf("pass record of %d points with both refraction columns: %zu bytes, bit for bit\n",
           NPT, n1);
    free(t1);
    free(t2);
    netmsg_pass_free(&q);
    /* without the optional parts */
    free(p.refr), p.refr = NULL;
    free(p.refr_de), p.refr_de = NULL;
    p.have_met = p.have_eop = 0;
    assert_int_equal(netmsg_encode_pass(&p, &t1, &n1, why, sizeof why), 0);
    assert_int_equal(netmsg_decode_pass(t1, n1, &q, why, sizeof why), 0);
    check_pass_equal(&q, &p);
    assert_null(strstr(t1, "meteorology"));
    free(t1);
    netmsg_pass_free(&q);
    netmsg_pass_free(&p);
}

static void
test_radar_corr_round_trip(void **state)
{
    netmsg_radar r, r2;
    netmsg_corr c, c2;
    char *t1, *t2, why[NETMSG_WHY_MAX];
    size_t n1, n2;
    int k;
    (void)state;
    netmsg_radar_defaults(&r);
    snprintf(r.radar, sizeof r.radar, "radar-B.2");
    r.lat_deg = 44.4966, r.lon_deg = 116.0, r.h_m = 50.0;
    r.reference = 1;
    r.estimate = SC_CT_ZERO_SET | SC_CT_BIT(SC_CT_DT);
    r.value[SC_CT_R0] = -0.0, r.value[SC_CT_IA] = 1e-3 / 3.0;
    r.prior_sigma[SC_CT_DT] = 1e-3;
    r.consider_sigma[SC_CT_DT] = 1e-3 / 7.0;
    r.revision = 7;
    r.tag_ref = SC_TAG_TRANSMIT;
    assert_int_equal(netmsg_encode_radar(&r, &t1, &n1, why, sizeof why), 0);
    assert_int_equal(netmsg_decode_radar(t1, n1, &r2, why, sizeof why), 0);
    assert_string_equal(r2.radar, r.radar);
    assert_int_equal(r2.estimate, r.estimate);
    assert_int_equal(r2.reference, 1);
    assert_int_equal(r2.tag_ref, SC_TAG_TRANSMIT);
    assert_int_equal(r2.revision, 7);
    same_bits(r2.lat_deg, r.lat_deg, "lat", 0);
    for (k = 0; k < SC_CT_N; k++) {
        /* -0.0 is not written (a zero value is the default): +0 back */
        if (k != SC_CT_R0)
            same_bits(r2.value[k], r.value[k], "value", k);
        same_bits(r2.prior_sigma[k], r.prior_sigma[k], "prior", k);
        same_bits(r2.consider_sigma[k], r.consider_sigma[k], "consider", k);
    }
    assert_int_equal(netmsg_encode_radar(&r2, &t2, &n2, why, sizeof why), 0);
    assert_true(n1 == n2 && !memcmp(t1, t2, n1));
    free(t1), free(t2);

    memset(&c, 0, sizeof c);
    snprintf(c.radar, sizeof c.radar, "A");
    snprintf(c.solution, sizeof c.solution, "0123456789abcdef");
    snprintf(c.reference, sizeof c.reference, "B");
    c.converged = 1, c.iterations = 4, c.n_radars = 2, c.n_passes_total = 2, c.n_clusters = 1;
    c.sigma0_sq = 1.0000000000000002;
    for (k = 0; k < SC_CT_N; k++) {
        c.term[k].value = k * 1.1e-5 - 3e-5;
        c.term[k].sigma = k < 3 ? 1.7e-6 * (k + 1) : 0.0;
        c.term[k].sigma_consider = c.term[k].sigma * 1.5;
        c.term[k].status = k < 3 ? SC_CAMP_ESTIMATED : SC_CAMP_NOT_WANTED;
    }
    c.n_pass_ids = 2;
    c.pass_ids = calloc(2, sizeof *c.pass_ids);
    snprintf(c.pass_ids[0], NETMSG_ID_MAX, "p1");
    snprintf(c.pass_ids[1], NETMSG_ID_MAX, "p2");
    assert_int_equal(netmsg_encode_corr(&c, &t1, &n1, why, sizeof why), 0);
    if (netmsg_decode_corr(t1, n1, &c2, why, sizeof why) < 0)
        fail_msg("decode corr: %s", why);
    for (k = 0; k < SC_CT_N; k++) {
        same_bits(c2.term[k].value, c.term[k].value, "term value", k);
        same_bits(c2.term[k].sigma, c.term[k].sigma, "term sigma", k);
        assert_int_equal(c2.term[k].status, c.term[k].status);
    }
    assert_int_equal(c2.n_pass_ids, 2);
    assert_string_equal(c2.pass_ids[1], "p2");
    assert_string_equal(c2.reference, "B");
    assert_int_equal(netmsg_encode_corr(&c2, &t2, &n2, why, sizeof why), 0);
    assert_true(n1 == n2 && !memcmp(t1, t2, n1));
    free(t1), free(t2);
    netmsg_corr_free(&c);
    netmsg_corr_free(&c2);
}

/* {legend, text, what the reason must contain} */
typedef struct {
    const char *legend, *text, *why;
} bad_case;

#define ENV "\"schema\":\"selfcal-net\",\"version\":1,"
#define PASS_HEAD ENV "\"kind\":\"pass\",\"radar\":\"A\",\"pass_id\":\"p1\",\"target\":\"s1\"," \
    "\"t_start\":[100,0.0],\"t_end\":[101,0.5],\"max_el_rad\":1.0," \
    "\"correction_in_force\":{\"range_m\":0.0,\"azimuth_rad\":0.0,\"elevation_rad\":0.0,\"time_s\":0.0}," \
    "\"e0_prep_rad\":0.0,"
#define FIELDS "\"point_fields\":[\"tai_s\",\"tai_f\",\"range_m\",\"az_rad\",\"el_rad\",\"flags\"," \
    "\"sigma_range_m\",\"sigma_az_rad\",\"sigma_el_rad\"],"

static const bad_case bad[] = {
    {"empty", "", "empty message"},
    {"not JSON", "hello", "not JSON"},
    {"open brace only", "{", "truncated"},
    {"an array", "[1,2]", "expected a JSON object"},
    {"trailing garbage", "{" ENV "\"kind\":\"pass\"} x", "after the value"},
    {"two values", "{} {}", "after the value"},
    {"no schema", "{\"version\":1,\"kind\":\"pass\"}", "schema: missing"},
    {"other schema", "{\"schema\":\"selfcal-report/2\",\"version\":1,\"kind\":\"pass\"}",
     "is not selfcal-net"},
    {"newer version", "{\"schema\":\"selfcal-net\",\"version\":2,\"kind\":\"pass\"}",
     "schema version 2 is newer than this reader's (1)"},
    {"version a string", "{\"schema\":\"selfcal-net\",\"version\":\"1\",\"kind\":\"pass\"}",
     "version: expected an integer"},
    {"version 0", "{\"schema\":\"selfcal-net\",\"version\":0,\"kind\":\"pass\"}",
     "version: expected an integer in [1"},
    {"unknown kind", "{" ENV "\"kind\":\"gossip\"}", "unknown kind"},
    {"other kind", "{" ENV "\"kind\":\"radar\"}", "expected 'pass', got 'radar'"},
    {"no points", "{" PASS_HEAD FIELDS "\"points\":[]}", "expected 1..100000 points, got 0"},
    {"NaN literal", "{" PASS_HEAD FIELDS "\"points\":[[100,NaN,1,1,1,0,1,1,1]]}",
     "tai_f is not a finite number"},
    {"a row too short", "{" PASS_HEAD FIELDS "\"points\":[[100,0.5,1,1,1,0,1,1]]}",
     "point 1: expected an array of 9 values"},
    {"sigma zero", "{" PASS_HEAD FIELDS "\"points\":[[100,0.5,1,1,1,0,1,0.0,1]]}",
     "point 1: sigma_az_rad must be a finite number > 0"},
    {"out of order", "{" PASS_HEAD FIELDS "\"points\":[[100,0.5,1,1,1,0,1,1,1],"
     "[100,0.25,1,1,1,0,1,1,1]]}", "point 2 is earlier than point 1"},
    {"fraction 1", "{" PASS_HEAD FIELDS "\"points\":[[100,1.0,1,1,1,0,1,1,1]]}",
     "tai_f must lie in [0, 1)"},
    {"tag a double", "{" PASS_HEAD FIELDS "\"points\":[[100.5,0.5,1,1,1,0,1,1,1]]}",
     "tai_s and flags must be integers"},
    {"huge number", "{" PASS_HEAD FIELDS "\"points\":[[100,0.5,1e999,1,1,0,1,1,1]]}",
     "range_m is not a finite number"},
    {"a column missing", "{" PASS_HEAD "\"point_fields\":[\"tai_s\",\"tai_f\",\"range_m\","
     "\"az_rad\",\"el_rad\",\"flags\",\"sigma_range_m\",\"sigma_az_rad\",\"x\"],"
     "\"points\":[[100,0.5,1,1,1,0,1,1,1]]}", "'sigma_el_rad' missing"},
    {"a lone refraction column", "{" PASS_HEAD "\"point_fields\":[\"tai_s\",\"tai_f\",\"range_m\","
     "\"az_rad\",\"el_rad\",\"flags\",\"sigma_range_m\",\"sigma_az_rad\",\"sigma_el_rad\","
     "\"refr_delay_m\"],\"points\":[[100,0.5,1,1,1,0,1,1,1,2]]}", "without its pair"},
    {"a slash in the radar id", "{" ENV "\"kind\":\"pass\",\"radar\":\"A/B\"}",
     "radar: 'A/B' is no id"},
    {"an MQTT wildcard in the pass id", "{" ENV "\"kind\":\"pass\",\"radar\":\"A\","
     "\"pass_id\":\"p#\"}", "pass_id: 'p#' is no id"},
    {"t_end before t_start", "{" ENV "\"kind\":\"pass\",\"radar\":\"A\",\"pass_id\":\"p1\","
     "\"target\":\"s1\",\"t_start\":[100,0.0],\"t_end\":[99,0.5],\"max_el_rad\":1.0,"
     "\"correction_in_force\":{\"range_m\":0.0,\"azimuth_rad\":0.0,\"elevation_rad\":0.0,"
     "\"time_s\":0.0},\"e0_prep_rad\":0.0}", "t_end: before t_start"},
    {"correction a string", "{" ENV "\"kind\":\"pass\",\"radar\":\"A\",\"pass_id\":\"p1\","
     "\"target\":\"s1\",\"t_start\":[100,0.0],\"t_end\":[101,0.5],\"max_el_rad\":1.0,"
     "\"correction_in_force\":{\"range_m\":\"0\"}}", "range_m: expected a number, got a string"},
    {"too deep", "{" ENV "\"kind\":\"pass\",\"x\":[[[[[[[[[[[1]]]]]]]]]]]}", "not JSON"},
    {"a zero value as a pointing term", "{" PASS_HEAD "\"pointing_in_force\":{\"IA\":1e-3},"
     FIELDS "\"points\":[[100,0.5,1,1,1,0,1,1,1]]}", "pointing_in_force: IA is no pointing term"},
    {"a radar without site", "{" ENV "\"kind\":\"radar\",\"radar\":\"A\"}", "site: missing"},
    {"a radar's unknown term", "{" ENV "\"kind\":\"radar\",\"radar\":\"A\",\"site\":{\"lat_deg\":1,"
     "\"lon_deg\":2,\"h_m\":3},\"reference\":false,\"estimate\":[\"R0\",\"XX\"]}",
     "estimate: item 2 is no term name"},
    {"a radar at latitude 91", "{" ENV "\"kind\":\"radar\",\"radar\":\"A\",\"site\":{"
     "\"lat_deg\":91,\"lon_deg\":2,\"h_m\":3},\"reference\":false,\"estimate\":[]}",
     "site: latitude, longitude or height out of range"},
    {"a correction without terms", "{" ENV "\"kind\":\"corr\",\"radar\":\"A\",\"solution\":\"s\","
     "\"reference\":\"\",\"status\":0,\"converged\":true,\"iterations\":1,\"n_radars\":1,"
     "\"n_passes_total\":1,\"n_clusters\":1,\"sigma0_sq\":1.0}", "terms: missing"},
};

static void
test_malformed(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char why[NETMSG_WHY_MAX] = "";
        const char *t = bad[i].text;
        size_t len = strlen(t);
        int st;
        if (strstr(t, "\"kind\":\"radar\"")) {
            netmsg_radar r;
            st = netmsg_decode_radar(t, len, &r, why, sizeof why);
        } else if (strstr(t, "\"kind\":\"corr\"")) {
            netmsg_corr c;
            st = netmsg_decode_corr(t, len, &c, why, sizeof why);
            assert_null(c.pass_ids);
        } else {
            netmsg_pass p;
            st = netmsg_decode_pass(t, len, &p, why, sizeof why);
            assert_true(!p.obs && !p.sigma && !p.refr && !p.refr_de);
        }
        if (!strcmp(bad[i].legend, "other kind")) {
            netmsg_pass p;
            st = netmsg_decode_pass(t, len, &p, why, sizeof why);
        }
        if (st != -1 || !strstr(why, bad[i].why))
            fail_msg("%s: status %d, reason '%s', want '%s'", bad[i].legend, st, why,
                     bad[i].why);
        printf("  refused: %-34s %s\n", bad[i].legend, why);
    }
}

/* every truncation of a valid message, a NUL inside it, garbage bytes */
static void
test_truncated_garbage(void **state)
{
    netmsg_pass p, q;
    char *t, why[NETMSG_WHY_MAX];
    size_t n, k;
    unsigned seed = 12345u;
    int i;
    (void)state;
    make_pass(&p, "A", "p1", 0);
    assert_int_equal(netmsg_encode_pass(&p, &t, &n, why, sizeof why), 0);
    for (k = 0; k < n; k++)
        if (netmsg_decode_pass(t, k, &q, why, sizeof why) != -1 || !why[0])
            fail_msg("truncated at %zu of %zu: accepted", k, n);
    t[n / 2] = '\0';
    assert_int_equal(netmsg_decode_pass(t, n, &q, why, sizeof why), -1);
    assert_non_null(strstr(why, "NUL"));
    for (i = 0; i < 2000; i++) {
        char g[300];
        size_t m = 1 + (size_t)(i % 299);
        for (k = 0; k < m; k++) {
            seed = seed * 1103515245u + 12345u;
            g[k] = (char)(1 + (seed >> 16) % 255);
        }
        if (i % 2)
            g[0] = '{';
        assert_int_equal(netmsg_decode_pass(g, m, &q, why, sizeof why), -1);
        assert_true(why[0] != '\0');
    }
    /* a byte flipped inside the points: refused, or decoded to a valid pass */
    for (k = n / 3; k < n / 3 + 200; k++) {
        char *u;
        assert_int_equal(netmsg_encode_pass(&p, &u, &n, why, sizeof why), 0);
        u[k] ^= 0x11;
        if (netmsg_decode_pass(u, n, &q, why, sizeof why) == 0)
            netmsg_pass_free(&q);
        free(u);
    }
    free(t);
    netmsg_pass_free(&p);
}

/* a message of a future minor revision: its unknown members are ignored */
static void
test_unknown_members(void **state)
{
    netmsg_pass p, q;
    char *t, *u, why[NETMSG_WHY_MAX];
    size_t n;
    (void)state;
    make_pass(&p, "A", "p1", 0);
    assert_int_equal(netmsg_encode_pass(&p, &t, &n, why, sizeof why), 0);
    u = malloc(n + 64);
    snprintf(u, n + 64, "{\"future\":{\"x\":[1,2]},%s", t + 1);
    assert_int_equal(netmsg_decode_pass(u, strlen(u), &q, why, sizeof why), 0);
    check_pass_equal(&q, &p);
    free(t), free(u);
    netmsg_pass_free(&q);
    netmsg_pass_free(&p);
}

static int
put_copy(netstore *s, const char *radar, const char *id, int t0, long rev, double dr)
{
    netmsg_pass p;
    make_pass(&p, radar, id, t0);
    p.revision = rev;
    p.obs[3].range_m += dr;
    return netstore_put_pass(s, &p);
}

static void
test_store_idempotent(void **state)
{
    netstore a, b;
    netmsg_radar r;
    uint64_t key;
    (void)state;
    netstore_init(&a);
    netstore_init(&b);
    assert_int_equal(put_copy(&a, "A", "p1", 0, 0, 0.0), NETSTORE_NEW);
    assert_int_equal(put_copy(&a, "B", "p1", 0, 0, 0.0), NETSTORE_NEW);
    assert_int_equal(put_copy(&a, "A", "p2", 6000, 0, 0.0), NETSTORE_NEW);
    key = netstore_key(&a);
    /* the same pass again: a duplicate, nothing changes */
    assert_int_equal(put_copy(&a, "A", "p1", 0, 0, 0.0), NETSTORE_DUPLICATE);
    assert_int_equal(a.n, 3);
    assert_int_equal(a.changes, 3);
    assert_true(netstore_key(&a) == key);
    /* the same set in another order: the same key */
    assert_int_equal(put_copy(&b, "A", "p2", 6000, 0, 0.0), NETSTORE_NEW);
    assert_int_equal(put_copy(&b, "A", "p1", 0, 0, 0.0), NETSTORE_NEW);
    assert_int_equal(put_copy(&b, "A", "p1", 0, 0, 0.0), NETSTORE_DUPLICATE);
    assert_int_equal(put_copy(&b, "B", "p1", 0, 0, 0.0), NETSTORE_NEW);
    assert_true(netstore_key(&b) == key);
    /* other content under the same id and revision: a conflict, kept */
    assert_int_equal(put_copy(&a, "A", "p1", 0, 0, 1.0), NETSTORE_CONFLICT);
    assert_true(netstore_key(&a) == key);
    /* a higher revision replaces it; the lower one then is stale */
    assert_int_equal(put_copy(&a, "A", "p1", 0, 1, 1.0), NETSTORE_REPLACED);
    assert_true(netstore_key(&a) != key);
    assert_int_equal(put_copy(&a, "A", "p1", 0, 0, 0.0), NETSTORE_STALE);
    assert_true(netstore_find_pass(&a, "A", "p1")->p.revision == 1);
    assert_null(netstore_find_pass(&a, "C", "p1"));
    assert_int_equal(a.count[NETSTORE_DUPLICATE], 1);
    assert_int_equal(a.count[NETSTORE_STALE], 1);
    /* descriptions the same way */
    netmsg_radar_defaults(&r);
    snprintf(r.radar, sizeof r.radar, "B");
    r.lat_deg = 44.4966;
    assert_int_equal(netstore_put_radar(&a, &r), NETSTORE_NEW);
    assert_int_equal(netstore_put_radar(&a, &r), NETSTORE_DUPLICATE);
    r.reference = 1;
    assert_int_equal(netstore_put_radar(&a, &r), NETSTORE_CONFLICT);
    r.revision = 1;
    assert_int_equal(netstore_put_radar(&a, &r), NETSTORE_REPLACED);
    assert_int_equal(netstore_find_radar(&a, "B")->r.reference, 1);
    netstore_free(&a);
    netstore_free(&b);
}

/* the queue directory: names, durable put, sorted list, read, remove;
 * the topic of a message from its envelope */
static void
test_queue(void **state)
{
    char dir[] = "/tmp/test_netmsg.XXXXXX", name[NETQ_NAME_MAX], err[1300], topic[256];
    char (*names)[NETQ_NAME_MAX], *t, *back, why[NETMSG_WHY_MAX];
    netmsg_pass p;
    size_t n, len;
    int retain;
    (void)state;
    assert_non_null(mkdtemp(dir));
    assert_int_equal(netq_open(dir, err, sizeof err), 0);
    assert_int_equal(netq_name(NETMSG_KIND_PASS, "A.b", "20260301T040016Z", name, sizeof name), 0);
    assert_string_equal(name, "A.b@pass@20260301T040016Z.json");
    assert_int_equal(netq_name(NETMSG_KIND_RADAR, "A.b", NULL, name, sizeof name), 0);
    assert_string_equal(name, "A.b@desc.json");
    assert_int_equal(netq_name(NETMSG_KIND_PASS, "A/b", "p", name, sizeof name), -1);
    make_pass(&p, "A.b", "p2", 0);
    assert_int_equal(netmsg_encode_pass(&p, &t, &n, why, sizeof why), 0);
    assert_int_equal(netmsg_topic(t, n, "selfcal/v1", topic, sizeof topic, &retain, why,
                                  sizeof why), 0);
    assert_string_equal(topic, "selfcal/v1/A.b/pass/p2");
    assert_int_equal(retain, 0);
    assert_int_equal(netq_put(dir, "A.b@pass@p2.json", t, n, err, sizeof err), 0);
    assert_int_equal(netq_put(dir, "A.b@pass@p1.json", "x", 1, err, sizeof err), 0);
    assert_int_equal(netq_list(dir, &names, err, sizeof err), 2);
    assert_string_equal(names[0], "A.b@pass@p1.json");
    free(names);
    back = netq_read(dir, "A.b@pass@p2.json", &len, err, sizeof err);
    assert_non_null(back);
    assert_true(len == n && !memcmp(back, t, n));
    assert_int_equal(netq_remove(dir, "A.b@pass@p1.json"), 0);
    assert_int_equal(netq_remove(dir, "A.b@pass@p2.json"), 0);
    assert_int_equal(netq_list(dir, &names, err, sizeof err), 0);
    free(names);
    assert_int_equal(netmsg_topic("{}", 2, "p", topic, sizeof topic, &retain, why, sizeof why), -1);
    free(back);
    free(t);
    netmsg_pass_free(&p);
    assert_int_equal(rmdir(dir), 0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pass_round_trip),
        cmocka_unit_test(test_radar_corr_round_trip),
        cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_truncated_garbage),
        cmocka_unit_test(test_unknown_members),
        cmocka_unit_test(test_store_idempotent),
        cmocka_unit_test(test_queue),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
