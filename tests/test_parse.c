/*
 * test_parse.c - strict decimal numbers (lib/parse.c, selfcal/parse.h):
 * what is a number and what is not, where it ends, and that the value is
 * strtod's (the C library's correctly rounded conversion) on the same
 * characters, over 200,000 random decimal strings.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

static void
test_accepted(void **state)
{
    static const struct { const char *s; double x; int used; } c[] = {
        {"0", 0.0, 1}, {"-0", -0.0, 2}, {"+12", 12.0, 3}, {"12.5", 12.5, 4},
        {".5", 0.5, 2}, {"5.", 5.0, 2}, {"1e3", 1e3, 3}, {"1E-3", 1e-3, 4},
        {"-2.5e+2", -250.0, 7}, {"7178137.0", 7178137.0, 9},
        {"5e", 5.0, 1},        /* an exponent without digits is not taken */
        {"5e+", 5.0, 1}, {"3,4", 3.0, 1}, {"0x1p3", 0.0, 1},  /* "0", then "x1p3" */
        {"1e-400", 0.0, 6},    /* underflow: zero, no error */
        {"4.9e-324", 4.9e-324, 8},
        {"1.7976931348623157e308", DBL_MAX, 22},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof(c) / sizeof(c[0]); i++) {
        const char *end;
        double x = -1.0;
        assert_int_equal(sc_parse_decimal(c[i].s, &end, &x), SC_OK);
        assert_true(x == c[i].x && signbit(x) == signbit(c[i].x));
        assert_int_equal((int)(end - c[i].s), c[i].used);
    }
}

static void
test_refused(void **state)
{
    static const char *const bad[] = {"", " 1", ".", "+", "-.", "e5", "x", "inf", "nan",
                                      "-inf", "NAN", "infinity", "\t", ","};
    static const char *const bad_all[] = {"0x1p3", "0x28", "1 2", "1e", "12abc", "1.5.2", "",
                                          " ", "inf", "1,5", "--1", "1e+"};
    static const char *const overflow[] = {"1e309", "-1e400", "2e308"};
    size_t i;
    double x = 42.0;
    const char *end;
    (void)state;
    for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        assert_int_equal(sc_parse_decimal(bad[i], &end, &x), SC_EPARSE);
        assert_ptr_equal(end, bad[i]);
        assert_true(x == 42.0);
    }
    for (i = 0; i < sizeof(bad_all) / sizeof(bad_all[0]); i++)
        assert_int_equal(sc_parse_decimal_all(bad_all[i], &x), SC_EPARSE);
    for (i = 0; i < sizeof(overflow) / sizeof(overflow[0]); i++) {
        assert_int_equal(sc_parse_decimal(overflow[i], &end, &x), SC_EDOMAIN);
        assert_int_equal(sc_parse_decimal_all(overflow[i], &x), SC_EDOMAIN);
    }
    assert_true(x == 42.0);
    assert_int_equal(sc_parse_decimal_all("  -3.25e1\t", &x), SC_OK);
    assert_true(x == -32.5);
}

/* random decimal strings, short and long (more than the 127-character
 * copy), against strtod of the same text */
static void
test_random_against_strtod(void **state)
{
    char s[400];
    int k, worst = 0;
    unsigned long r = 12345;
    (void)state;
    for (k = 0; k < 200000; k++) {
        int n = 0, nd, i;
        double x, want;
        const char *end;
#define RND() (r = r * 6364136223846793005UL + 1442695040888963407UL, (int)((r >> 33) % 1000))
        if (RND() % 2)
            s[n++] = RND() % 2 ? '-' : '+';
        nd = 1 + RND() % (k % 10 == 0 ? 300 : 20);
        for (i = 0; i < nd; i++)
            s[n++] = (char)('0' + RND() % 10);
        if (RND() % 2) {
            s[n++] = '.';
            nd = RND() % 20;
            for (i = 0; i < nd; i++)
                s[n++] = (char)('0' + RND() % 10);
        }
        if (RND() % 2)
            n += sprintf(s + n, "e%d", RND() % 700 - 350);
        s[n] = '\0';
        want = strtod(s, NULL);
        if (!isfinite(want)) {
            assert_int_equal(sc_parse_decimal(s, &end, &x), SC_EDOMAIN);
            continue;
        }
        assert_int_equal(sc_parse_decimal(s, &end, &x), SC_OK);
        assert_true(memcmp(&x, &want, sizeof x) == 0);
        assert_ptr_equal(end, s + n);
        worst = n > worst ? n : worst;
    }
    printf("  200000 strings (up to %d characters): sc_parse_decimal = strtod, bit for bit\n",
           worst);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accepted),
        cmocka_unit_test(test_refused),
        cmocka_unit_test(test_random_against_strtod),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
