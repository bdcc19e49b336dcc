/*
 * test_csvmap.c - a station's own CSV through a column mapping
 * (support/csvmap.c).
 *
 * Known answers: the independent reference pass (tests/data, made with
 * Orekit: REFERENCE-ORIGIN.md) read by the project's CSV reader, written
 * here in three other layouts a station might use - GPS seconds of day
 * with km and NATO mils, semicolon-separated, columns in another order;
 * TAI ISO times without 'Z', 'T' as a blank, rad, tab-separated;
 * positions only, no header, blank-separated UTC with mrad - and read
 * back through a mapping: every observation the same instant (to the
 * 1e-6 s printed), range to 1e-6 m and angles to 1e-12 rad (the printed
 * digits).  The scale offsets are the published ones (TAI - UTC = 37 s,
 * GPS = TAI - 19 s since 2017), the mil 2 pi / 6400.  Then a pass over
 * midnight in seconds of day, a leap table's expiry counted by tag, and
 * malformed files and mappings, each refused with what and where.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "csvmap.h"
#include "obsfile.h"
#include "selfcal/constants.h"
#include "selfcal/status.h"
#include "selfcal/time.h"

#define REF "data/independent-pass-40n116e-lighttime.csv"
#define MIL (SC_2PI / 6400.0)

static obsfile_data g_ref;

static int
setup(void **state)
{
    obsfile_error e;
    (void)state;
    obsfile_data_init(&g_ref);
    if (obsfile_read(REF, NULL, &g_ref, &e) < 0) {
        fprintf(stderr, "%s\n", e.msg);
        return -1;
    }
    return 0;
}

static int
teardown(void **state)
{
    (void)state;
    obsfile_free(&g_ref);
    return 0;
}

/* text buffer */
typedef struct {
    char *s;
    size_t n, cap;
} buf;

static void
add(buf *b, const char *fmt, ...)
{
    va_list ap;
    int k;
    if (b->cap - b->n < 512) {
        b->cap = b->cap ? 2 * b->cap : 1 << 20;
        b->s = realloc(b->s, b->cap);
        assert_non_null(b->s);
    }
    va_start(ap, fmt);
    k = vsnprintf(b->s + b->n, b->cap - b->n, fmt, ap);
    va_end(ap);
    assert_true(k > 0 && (size_t)k < b->cap - b->n);
    b->n += (size_t)k;
}

/* seconds of the UTC day 2026-03-01 of an epoch */
static double
sod_utc(sc_epoch t)
{
    sc_epoch d0;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T00:00:00Z", &d0), SC_OK);
    return sc_time_diff(t, d0);
}

static void
compare(const obsfile_data *d, double tol_t, double tol_r, double tol_a)
{
    size_t i;
    double wt = 0, wr = 0, wa = 0;
    assert_int_equal(d->n, g_ref.n);
    for (i = 0; i < d->n; i++) {
        const sc_obs *a = &d->obs[i], *b = &g_ref.obs[i];
        double da = fabs(remainder(a->az_rad - b->az_rad, SC_2PI));
        wt = fmax(wt, fabs(sc_time_diff(a->t, b->t)));
        wr = fmax(wr, fabs(a->range_m - b->range_m));
        wa = fmax(wa, fmax(da, fabs(a->el_rad - b->el_rad)));
    }
    printf("  %zu observations: time %.2e s, range %.2e m, angles %.2e rad\n", d->n, wt, wr, wa);
    assert_true(wt <= tol_t);
    assert_true(wr <= tol_r);
    assert_true(wa <= tol_a);
}

static void
read_ok(const char *map, const char *text, obsfile_data *d)
{
    csvmap m;
    obsfile_error e;
    char err[512];
    if (csvmap_parse(&m, map, err, sizeof err) < 0)
        fail_msg("mapping: %s", err);
    if (csvmap_read_text(&m, text, "station.csv", NULL, d, &e) < 0)
        fail_msg("read: %s", e.msg);
}

static void
test_gps_sod_km_mil(void **state)
{
    buf b = {0};
    obsfile_data d;
    size_t i;
    (void)state;
    add(&b, "# a station's tracking file\nEL_DEG;AZ_MIL;R_KM;T_GPS\n");
    for (i = 0; i < g_ref.n; i++) {
        const sc_obs *o = &g_ref.obs[i];
        /* GPS = UTC + 18 s in 2026 */
        add(&b, "%.13f;%.12f;%.12f;%.6f\n", o->el_rad / SC_DEG_RAD, o->az_rad / MIL,
            o->range_m / 1000.0, sod_utc(o->t) + 18.0);
    }
    read_ok("time=T_GPS time_format=sod date=2026-03-01 scale=gps range=R_KM:km "
            "az=AZ_MIL:mil el=EL_DEG:deg delim=semicolon", b.s, &d);
    compare(&d, 1e-6, 1e-6, 1e-12);
    obsfile_free(&d);
    free(b.s);
}

static void
test_tai_iso_rad_tab(void **state)
{
    buf b = {0};
    obsfile_data d;
    size_t i;
    (void)state;
    add(&b, "time\trange\taz\tel\n");
    for (i = 0; i < g_ref.n; i++) {
        const sc_obs *o = &g_ref.obs[i];
        double s = sod_utc(o->t) + 37.0;   /* TAI = UTC + 37 s */
        int h = (int)(s / 3600.0), mi = (int)((s - 3600.0 * h) / 60.0);
        add(&b, "2026-03-01 %02d:%02d:%09.6f\t%.6f\t%.15f\t%.15f\n", h, mi,
            s - 3600.0 * h - 60.0 * mi, o->range_m, o->az_rad, o->el_rad);
    }
    read_ok("time=time scale=tai range=range:m az=az:rad el=el:rad delim=tab", b.s, &d);
    compare(&d, 1e-6, 1e-6, 1e-12);
    obsfile_free(&d);
    free(b.s);
}

static void
test_positions_no_header(void **state)
{
    buf b = {0};
    obsfile_data d;
    size_t i;
    (void)state;
    for (i = 0; i < g_ref.n; i++) {
        const sc_obs *o = &g_ref.obs[i];
        char iso[40];
        assert_int_equal(sc_time_to_iso(NULL, o->t, 3, iso, sizeof iso), SC_OK);
        add(&b, "  %d  %s   %.9f %.12f %.12f\n", (int)i, iso, o->el_rad * 1e3, o->az_rad * 1e3,
            o->range_m);
    }
    read_ok("time=#2 range=#5:m az=#4:mrad el=#3:mrad delim=space header=no", b.s, &d);
    compare(&d, 1e-9, 1e-6, 1e-12);
    assert_string_equal(d.meta.e[0].value, "station-csv");
    obsfile_free(&d);
    free(b.s);
}

/* seconds of day over midnight: the next day; a leap table's expiry by tag */
static void
test_midnight_and_leap_expiry(void **state)
{
    const char *text = "t,r,a,e\n86399.5,1000,10,20\n86399.9,1000,10,20\n0.3,1000,10,20\n";
    obsfile_data d;
    csvmap m;
    obsfile_error e;
    sc_leap_table lt;
    char err[256];
    int st;
    (void)state;
    read_ok("time=t time_format=sod date=2026-12-31 range=r:m az=a:deg el=e:deg", text, &d);
    assert_int_equal(d.n, 3);
    assert_true(fabs(sc_time_diff(d.obs[2].t, d.obs[1].t) - 0.4) < 1e-9);
    {
        sc_epoch t;
        /* (ERFA's own table calls 2027 dubious: status 1) */
        assert_true(sc_time_from_iso(NULL, "2027-01-01T00:00:00.3Z", &t) >= 0);
        assert_true(fabs(sc_time_diff(d.obs[2].t, t)) < 1e-9);
    }
    obsfile_free(&d);
    /* a byte-order mark; CR LF lines, the last one without LF (a
     * fuzzer's find: a lone CR at the end once looped) */
    read_ok("time=t range=r:m az=a:deg el=e:deg",
            "\xef\xbb\xbft,r,a,e\r\n2026-03-01T00:00:00Z,1000,10,20\r\n"
            "2026-03-01T00:00:01Z,1000,10,20\r", &d);
    assert_int_equal(d.n, 2);
    obsfile_free(&d);
    /* a table that expired on 2026-06-28: a tag after it is counted */
    memset(&lt, 0, sizeof lt);
    lt.n = 1;
    lt.entry[0].mjd = 57754;      /* 2017-01-01, 37 s */
    lt.entry[0].dat_s = 37.0;
    lt.expiry_mjd = 61219;        /* 2026-06-28 */
    assert_int_equal(csvmap_parse(&m, "time=t range=r:m az=a:deg el=e:deg", err, sizeof err),
                     0);
    st = csvmap_read_text(&m, "t,r,a,e\n2026-03-01T00:00:00Z,1e3,1,2\n"
                              "2026-08-01T00:00:00Z,1e3,1,2\n", "x", &lt, &d, &e);
    assert_int_equal(st, 1);
    assert_int_equal(d.n_leap_stale, 1);
    obsfile_free(&d);
}

/* malformed mappings and files: refused, saying what (and for files where) */
static void
test_malformed(void **state)
{
    static const char *const bad_maps[] = {
        "time=t range=r az=a:deg el=e:deg",                 /* no unit */
        "time=t range=r:furlong az=a:deg el=e:deg",         /* bad unit */
        "time=t range=r:m az=a:deg",                        /* el missing */
        "time=t time_format=sod range=r:m az=a:deg el=e:deg", /* no date */
        "time=t date=2026-02-30 time_format=sod range=r:m az=a:deg el=e:deg",
        "time=t range=r:m az=a:deg el=e:deg colour=blue",   /* unknown key */
        "time=t range=r:m az=a:deg el=e:deg header=no",     /* names without header */
        "time=#0 range=#2:m az=#3:deg el=#4:deg",           /* position 0 */
        "time=t range=r:m az=a:deg el=e:deg scale=tt",
        "time=t:s range=r:m az=a:deg el=e:deg",             /* unit on time */
        "time=t range=r:m az=a:deg el=e:deg delim=pipe",
        "time range=r:m az=a:deg el=e:deg",                 /* no '=' */
    };
    static const struct {
        const char *text;
        int line;
        const char *what;
    } bad_files[] = {
        {"t,r,a,e\n", 0, "no observation"},
        {"x,r,a,e\n2026-03-01T00:00:00Z,1,2,3\n", 1, "no column 't'"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,1000,10\n", 2, "field"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,1000,ten,20\n", 2, "not a number"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,nan,10,20\n", 2, "not a number"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,-5,10,20\n", 2, "range"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,1000,10,95\n", 2, "elevation"},
        {"t,r,a,e\n2026-03-01T00:00:01Z,1000,10,20\n2026-03-01T00:00:01Z,1000,10,20\n", 3,
         "not after"},
        {"t,r,a,e\n2026-03-01T25:00:00Z,1000,10,20\n", 2, "ISO-8601"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,1000,,20\n", 2, "empty az"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,1000,10,20\x01\n", 2, "control character"},
        {"t,r,a,e\n1960-03-01T00:00:00Z,1000,10,20\n", 2, "year"},
        {"t,r,a,e\n2026-03-01T00:00:00Z,1e999,10,20\n", 2, "overflows"},
    };
    csvmap m;
    obsfile_data d;
    obsfile_error e;
    char err[512], want[64];
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad_maps / sizeof bad_maps[0]; i++) {
        assert_int_equal(csvmap_parse(&m, bad_maps[i], err, sizeof err), -1);
        assert_true(err[0] != '\0');
        printf("  mapping refused: %s\n", err);
    }
    assert_int_equal(csvmap_parse(&m, "time=t range=r:m az=a:deg el=e:deg", err, sizeof err), 0);
    for (i = 0; i < sizeof bad_files / sizeof bad_files[0]; i++) {
        assert_int_equal(csvmap_read_text(&m, bad_files[i].text, "st.csv", NULL, &d, &e), -1);
        printf("  file refused: %s\n", e.msg);
        assert_int_equal(d.n, 0);
        assert_non_null(strstr(e.msg, bad_files[i].what));
        assert_int_equal(e.line, bad_files[i].line);
        if (bad_files[i].line > 0) {
            snprintf(want, sizeof want, "st.csv:%d: ", bad_files[i].line);
            assert_non_null(strstr(e.msg, want));
        }
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gps_sod_km_mil),
        cmocka_unit_test(test_tai_iso_rad_tab),
        cmocka_unit_test(test_positions_no_header),
        cmocka_unit_test(test_midnight_and_leap_expiry),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
