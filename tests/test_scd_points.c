/*
 * test_scd_points.c - the campaign points files (daemon/scd_points.c):
 * format -> parse gives every number back bit for bit (%.17g), with and
 * without the refraction derivatives (rd=, e0=); a file written before
 * them loads without (refr_de NULL); damaged files are refused with a
 * reason: truncated, checksum, malformed pass line, malformed point, a
 * point's rd missing when the pass line has e0, an implausible rd or e0.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "scd_points.h"
#include "scd_state.h"

static sc_obs g_obs[3];
static double g_sig[3][3], g_rd[3][2];

static void
make(scd_points_pass *p, int with_rd)
{
    int i;
    memset(p, 0, sizeof(*p));
    p->id = 42;
    p->target = 7;
    p->link_only = 1;
    p->t_start.s = 1e9;
    p->t_start.f = 0.125;
    p->t_end.s = 1e9 + 600;
    p->t_end.f = 1.0 / 3.0;
    p->max_el_rad = 0.3;
    p->c[0] = -12.5;
    p->c[1] = 1e-4 / 3.0;
    p->c[2] = -2e-4;
    /* with the refraction derivatives, the unit's pointing terms too (the
     * optional pm= of the pass line) */
    for (i = 0; with_rd && i < SCD_PM_N; i++)
        p->c[SC_WB_N + i] = (i == SCD_PM_RS ? 1e-6 : 1e-5) / (i + 1.0) / 3.0;
    for (i = 0; i < 3; i++) {
        g_obs[i].t.s = (int64_t)1e9 + 10 * i;
        g_obs[i].t.f = 0.1 * i;
        g_obs[i].range_m = 1.2e6 + i / 7.0;
        g_obs[i].az_rad = 1.0 + i / 9.0;
        g_obs[i].el_rad = 0.1 + i / 11.0;
        g_obs[i].flags = (unsigned)i;
        g_sig[i][0] = 2.0 + i;
        g_sig[i][1] = g_sig[i][2] = 1e-5 * (i + 1);
        g_rd[i][0] = -75.0 / (i + 1);
        g_rd[i][1] = -0.0106 / (i + 1);
    }
    p->n = 3;
    p->obs = g_obs;
    p->sigma = g_sig;
    p->refr_de = with_rd ? g_rd : NULL;
    p->e0_rad = with_rd ? -3.1e-4 : 0.0;
}

static void
test_round_trip(void **state)
{
    scd_points_pass p, q;
    char *text, why[160];
    size_t len;
    int k, i;
    (void)state;
    for (k = 0; k < 2; k++) {
        make(&p, k);
        assert_int_equal(scd_points_format(&p, &text, &len), 0);
        assert_int_equal(scd_points_parse(text, &q, why, sizeof(why)), 0);
        assert_int_equal(q.id, 42);
        assert_int_equal(q.n, 3);
        assert_true(q.t_end.f == p.t_end.f);
        assert_memory_equal(q.c, p.c, sizeof(q.c));
        assert_true(k || !strstr(text, " pm="));
        for (i = 0; i < 3; i++) {
            assert_true(q.obs[i].range_m == g_obs[i].range_m);
            assert_true(q.obs[i].el_rad == g_obs[i].el_rad);
            assert_true(q.sigma[i][1] == g_sig[i][1]);
        }
        if (k) {
            assert_non_null(q.refr_de);
            assert_true(q.e0_rad == p.e0_rad);
            for (i = 0; i < 3; i++)
                assert_true(q.refr_de[i][0] == g_rd[i][0] && q.refr_de[i][1] == g_rd[i][1]);
        } else {
            assert_null(q.refr_de);
        }
        scd_points_free_pass(&q);
        free(text);
    }
}

/* the text with one substitution, its end line rewritten (so that only
 * the substitution is wrong) */
static char *
edited(const char *text, const char *from, const char *to, int fix_crc)
{
    const char *at = strstr(text, from);
    char *out, *e;
    size_t a, nf = strlen(from), nt = strlen(to), n = strlen(text);
    assert_non_null(at);
    a = (size_t)(at - text);
    out = malloc(n - nf + nt + 64);
    memcpy(out, text, a);
    memcpy(out + a, to, nt);
    memcpy(out + a + nt, at + nf, n - a - nf + 1);
    if (fix_crc && (e = strstr(out, "\nend "))) {
        unsigned long crc = scd_state_crc32(out, (size_t)(e + 1 - out));
        int lines;
        sscanf(e + 5, "%d", &lines);
        sprintf(e + 1, "end %d %08lx\n", lines, crc);
    }
    return out;
}

static void
test_refused(void **state)
{
    static const struct {
        const char *from, *to;
        int fix_crc;
        const char *why;
    } cases[] = {
        {"end ", "and ", 0, "truncated"},                  /* no end line */
        {"target=7", "target=8", 0, "checksum"},           /* edited, CRC stale */
        {"target=7", "target=x", 1, "malformed pass line"},
        {" n=3", " n=-1", 1, "malformed pass line"},
        {" e0=", " e0=abc", 1, "malformed e0"},
        {" e0=-", " e0=1", 1, "malformed e0"},             /* e0 = 10.00031 rad */
        {" rd=-75,", " rx=-75,", 1, "refraction derivatives"},
        {" pm=", " pm=abc,", 1, "malformed pm"},
        {" pm=", " pm=nan,", 1, "malformed pm"},
        {" rd=-75", " rd=-7e6", 1, "refraction derivatives"},
        {"\np 1000000000,0 ", "\nq 1000000000,0 ", 1, "point 1 malformed"},
        {" 2,1.0000000000000001e-05,", " 0,1.0000000000000001e-05,", 1, "malformed"}, /* sigma 0 */
        {",0.10000000000000001 0 ", ",nan 0 ", 1, "malformed"},
    };
    scd_points_pass p, q;
    char *text, *bad, why[160];
    size_t len, i;
    (void)state;
    make(&p, 1);
    assert_int_equal(scd_points_format(&p, &text, &len), 0);
    if (getenv("SHOW"))
        fputs(text, stdout);
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        bad = edited(text, cases[i].from, cases[i].to, cases[i].fix_crc);
        why[0] = '\0';
        assert_int_equal(scd_points_parse(bad, &q, why, sizeof(why)), -1);
        if (!strstr(why, cases[i].why))
            fail_msg("case %zu: '%s' does not say '%s'", i, why, cases[i].why);
        free(bad);
    }
    free(text);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
