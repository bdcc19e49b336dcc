/*
 * test_prepconf - selfcal-replay's --config reader (support/prepconf.c)
 * under the one INI policy (support/inipolicy.c): the shared table of bad
 * inputs (tests/ini_cases.h) refused with exactly the message selfcald's
 * parser gives (tests/test_scd_conf.c runs the same table), from text and
 * from a file; a valid file loads, and the shipped example too.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"

#include "ini_cases.h"
#include "prepconf.h"
#include "selfcal/constants.h"

/* a valid base of 4 lines: the cases start at line 5 */
#define PBASE "[pipeline]\niterations = 3\n[unwrap]\nenable = yes\n"

static int
check_case(const ini_case *k, int from_file)
{
    static prepconf pc;
    char text[2048], err[700] = "", want[700], path[] = "/tmp/test_prepconf.XXXXXX";
    int st, fd;
    snprintf(text, sizeof(text), "%s%s", PBASE, k->text);
    prepconf_defaults(&pc);
    if (!from_file) {
        st = prepconf_load_string(text, "t.conf", &pc, err, sizeof(err));
        snprintf(want, sizeof(want), "t.conf:%s", k->msg);
    } else {
        assert_true((fd = mkstemp(path)) >= 0);
        assert_int_equal(write(fd, text, strlen(text)), (long)strlen(text));
        close(fd);
        st = prepconf_load(path, &pc, err, sizeof(err));
        unlink(path);
        snprintf(want, sizeof(want), "%s:%s", path, k->msg);
    }
    if (st != -1 || strcmp(err, want)) {
        fprintf(stderr, "%s '%s': status %d, message\n  '%s'; want -1,\n  '%s'\n",
                from_file ? "file" : "text", k->legend, st, err, want);
        return 1;
    }
    return 0;
}

static void
test_shared_table(void **state)
{
    int i, failures = 0;
    (void)state;
    for (i = 0; i < N_INI_CASES; i++)
        failures += check_case(&ini_cases[i], 0) + check_case(&ini_cases[i], 1);
    assert_int_equal(failures, 0);
}

/* the base loads (or the table proves nothing); values are taken */
static void
test_base_and_values(void **state)
{
    static prepconf pc;
    char err[700] = "";
    (void)state;
    prepconf_defaults(&pc);
    assert_int_equal(prepconf_load_string(PBASE "[cutoff]\nmin_el_deg = 7.5 ; inline\n", "t.conf",
                                          &pc, err, sizeof(err)), 0);
    assert_int_equal(pc.iterations, 3);
    assert_true(fabs(pc.prep.cutoff.min_el_rad - 7.5 * SC_DEG_RAD) < 1e-15);
    /* the long line's trailing key must not have set anything */
    prepconf_defaults(&pc);
    assert_int_equal(prepconf_load_string(PBASE "[cutoff]\n;" X100 X100 "min_el_deg = 60\n",
                                          "t.conf", &pc, err, sizeof(err)), -1);
    assert_true(fabs(pc.prep.cutoff.min_el_rad - 60 * SC_DEG_RAD) > 1e-6);
}

/* keys before a section, and the example shipped */
static void
test_edges(void **state)
{
    static prepconf pc;
    char err[700] = "", path[512];
    const char *src = getenv("SELFCAL_SOURCE_DIR");
    (void)state;
    prepconf_defaults(&pc);
    assert_int_equal(prepconf_load_string("# c\niterations = 3\n", "t.conf", &pc, err,
                                          sizeof(err)), -1);
    assert_string_equal(err, "t.conf:2: iterations: a key before any [section]");
    assert_int_equal(prepconf_load_string("[cutoff]\n= 5\n", "t.conf", &pc, err, sizeof(err)),
                     -1);
    assert_string_equal(err, "t.conf:2: [cutoff]: a value without a key");
    assert_int_equal(prepconf_load_string("\xEF\xBB\xBF[pipeline]\niterations = 2\n", "t.conf",
                                          &pc, err, sizeof(err)), 0);
    snprintf(path, sizeof(path), "%s/conf/selfcal.conf.example", src ? src : "..");
    prepconf_defaults(&pc);
    if (prepconf_load(path, &pc, err, sizeof(err)) != 0)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(prepconf_load(path, &pc, err, sizeof(err)), 0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_table),
        cmocka_unit_test(test_base_and_values),
        cmocka_unit_test(test_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
