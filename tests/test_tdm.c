/*
 * test_tdm.c - the CCSDS TDM (503.0-B-2 KVN) reader and writer
 * (support/tdm.c).
 *
 * Independent answers: the fixture's values are the decimal numbers of its
 * text, turned into metres / radians / epochs here by hand (km -> m by
 * writing the metre literal, day-of-year -> calendar date worked out in
 * the comment); the round trip compares against the plain CSV reader,
 * which is a second, separately tested parser (test_obsfile.c) of the
 * same values; the malformed table states for each file the line a human
 * finds wrong by reading it.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "obsfile.h"
#include "tdm.h"
#include "selfcal/constants.h"
#include "selfcal/status.h"

static sc_epoch
iso(const char *s)
{
    sc_epoch t;
    assert_int_equal(sc_time_from_iso(NULL, s, &t), SC_OK);
    return t;
}

static void
same_epoch(sc_epoch got, sc_epoch want, const char *what)
{
    if (got.s != want.s || got.f != want.f) {
        fprintf(stderr, "%s: epoch want %lld + %.17g got %lld + %.17g\n", what,
                (long long)want.s, want.f, (long long)got.s, got.f);
        fail();
    }
}

/* bit-identical doubles (the claim is "identical values", so tol = 0) */
static void
same(double got, double want, const char *what, size_t i)
{
    if (!(got == want)) {
        fprintf(stderr, "%s[%zu]: want %.17g got %.17g (must be identical)\n", what, i, want, got);
        fail();
    }
}

/* ------------------------------------------------------------------------ */

static void
test_fixture(void **state)
{
    obsfile_data d;
    tdm_info in;
    tdm_error e;
    double lat;
    const double deg = SC_DEG_RAD;
    /* the six observations the fixture's text holds; 2026 day 060 is
     * 31 (Jan) + 28 (Feb) + 1 = 1 March */
    struct { const char *t; double r_m, az_deg, el_deg; unsigned flags; } want[6] = {
        {"2026-03-01T04:00:16.500Z", 2780002.049539, 158.764680205042, 3.798455538301, 0},
        {"2026-03-01T04:00:16.600Z", 2779334.108559, 158.777111065622, 3.812516899376, 0},
        {"2026-03-01T04:00:16.700Z", 2778677.967450, 158.751232450272, 3.816643424297, 0},
        {"2026-03-01T04:10:00Z", 0.0, 359.5, 45.25, SC_OBS_NO_RANGE},
        /* 1500.5 km with CORRECTION_RANGE = -0.0125 km not yet applied */
        {"2026-03-01T04:10:01.25Z", 1500487.5, 0.125, 45.0, 0},
        {"2026-03-01T04:10:02Z", 1500237.5, 0.0, 0.0, SC_OBS_NO_ANGLES}};
    size_t i;
    (void)state;
    obsfile_data_init(&d);
    assert_int_equal(tdm_read("data/tdm/radar-pass.tdm", NULL, NULL, &d, &in, &e), 0);
    assert_int_equal((int)d.n, 6);
    for (i = 0; i < 6; i++) {
        same_epoch(d.obs[i].t, iso(want[i].t), want[i].t);
        assert_int_equal(d.obs[i].flags, want[i].flags);
        same(d.obs[i].range_m, want[i].r_m, "range_m", i);
        same(d.obs[i].az_rad, want[i].az_deg * deg, "az_rad", i);
        same(d.obs[i].el_rad, want[i].el_deg * deg, "el_rad", i);
    }
    assert_int_equal(in.n_segments, 3);
    assert_string_equal(in.version, "2.0");
    assert_string_equal(in.originator, "SELFCAL");
    assert_string_equal(in.message_id, "fixture-0001");
    assert_string_equal(in.station, "RADAR-40N116E");
    assert_string_equal(in.object, "2026-001A");
    assert_int_equal(in.tag_ref, SC_TAG_RECEIVE);
    assert_int_equal(in.n_range, 5);
    assert_int_equal(in.n_angle, 5);
    assert_int_equal(in.n_range_only, 1);
    assert_int_equal(in.n_angles_only, 1);
    assert_int_equal(in.n_ignored, 1);
    assert_string_equal(in.ignored_types, "DOPPLER_INSTANTANEOUS");
    /* the header's "COMMENT key: value" is metadata, as in the CSV */
    assert_int_equal(obsfile_meta_number(&d.meta, "station", "lat_deg", &lat), 0);
    assert_true(lat == 40.0);
    assert_string_equal(obsfile_meta_get(&d.meta, "tdm_station"), "RADAR-40N116E");
    assert_string_equal(obsfile_meta_get(&d.meta, "timetag_ref"), "receive");
    assert_null(obsfile_meta_get(&d.meta, "Segment 1"));
    obsfile_free(&d);
}

/* the same text with CR, CR LF and LF CR line ends reads the same, and an
 * error is reported on the same line (503.0-B-2 4.2.11) */
static void
test_line_ends(void **state)
{
    char *text = tu_read_file("data/tdm/radar-pass.tdm"), *conv;
    static const char *const ends[3] = {"\r", "\r\n", "\n\r"};
    obsfile_data ref, d;
    tdm_error e;
    size_t n = strlen(text), i, k, j;
    (void)state;
    obsfile_data_init(&ref);
    obsfile_data_init(&d);
    assert_int_equal(tdm_read_buffer(text, n, "lf", NULL, NULL, &ref, NULL, &e), 0);
    conv = malloc(2 * n + 64);
    for (k = 0; k < 3; k++) {
        for (i = j = 0; i < n; i++) {
            if (text[i] == '\n') {
                memcpy(conv + j, ends[k], strlen(ends[k]));
                j += strlen(ends[k]);
            } else {
                conv[j++] = text[i];
            }
        }
        assert_int_equal(tdm_read_buffer(conv, j, "conv", NULL, NULL, &d, NULL, &e), 0);
        assert_int_equal((int)d.n, (int)ref.n);
        assert_memory_equal(d.obs, ref.obs, ref.n * sizeof *ref.obs);
        /* break line 34 (the second RANGE): "RANGE =" -> "RANGE ==" */
        {
            char *p = strstr(conv, "RANGE = 2026-03-01T04:00:16.600");
            memmove(p + 8, p + 7, strlen(p + 7) + 1);
            p[7] = '=';
            assert_int_equal(tdm_read_buffer(conv, j + 1, "conv", NULL, NULL, &d, NULL, &e), -1);
            if (e.line != 34) {
                fprintf(stderr, "line end %zu: error on line %d, want 34: %s\n", k, e.line, e.msg);
                fail();
            }
        }
    }
    free(conv);
    free(text);
    obsfile_free(&ref);
    obsfile_free(&d);
}

/* ------------------------------------------------------------------------ */
/* the demo pass (selfcal-sim output): CSV -> TDM -> observations identical
 * to the CSV reader's, and back to CSV text identical line for line */

static size_t
data_lines(const char *text, const char ***out)
{
    const char *p = strstr(text, "\nutc,");
    size_t n = 0, cap = 1024;
    const char **v = malloc(cap * sizeof *v);
    assert_non_null(p);
    p = strchr(p + 1, '\n') + 1;
    while (*p) {
        if (n == cap)
            v = realloc(v, (cap *= 2) * sizeof *v);
        v[n++] = p;
        p = strchr(p, '\n');
        if (!p)
            break;
        p++;
    }
    *out = v;
    return n;
}

static char *
slurp(FILE *f)
{
    long n;
    char *b;
    fflush(f);
    n = ftell(f);
    b = malloc((size_t)n + 1);
    rewind(f);
    assert_int_equal((long)fread(b, 1, (size_t)n, f), n);
    b[n] = '\0';
    return b;
}

static void
round_trip(const obsfile_data *csv, const tdm_write_config *wc, double tol_m)
{
    FILE *f = tmpfile();
    tdm_read_config rc;
    obsfile_data d;
    tdm_info in;
    tdm_error e;
    size_t i;
    assert_non_null(f);
    obsfile_data_init(&d);
    tdm_read_defaults(&rc);
    rc.range_conv = wc->range_conv;
    assert_true(tdm_write(f, "tmp", NULL, wc, &csv->meta, csv->obs, csv->n, &e) >= 0);
    rewind(f);
    if (tdm_read_stream(f, "tmp", NULL, &rc, &d, &in, &e) < 0) {
        fprintf(stderr, "%s\n", e.msg);
        fail();
    }
    fclose(f);
    assert_int_equal((int)d.n, (int)csv->n);
    for (i = 0; i < d.n; i++) {
        same_epoch(d.obs[i].t, csv->obs[i].t, "t");
        if (tol_m == 0.0)
            same(d.obs[i].range_m, csv->obs[i].range_m, "range_m", i);
        else
            tu_close(d.obs[i].range_m, csv->obs[i].range_m, tol_m, "range_m (s units)");
        same(d.obs[i].az_rad, csv->obs[i].az_rad, "az_rad", i);
        same(d.obs[i].el_rad, csv->obs[i].el_rad, "el_rad", i);
        assert_int_equal(d.obs[i].flags, 0);
    }
    assert_string_equal(obsfile_meta_get(&d.meta, "generator"),
                        obsfile_meta_get(&csv->meta, "generator"));
    assert_string_equal(obsfile_meta_get(&d.meta, "orbit_state"),
                        obsfile_meta_get(&csv->meta, "orbit_state"));
    obsfile_free(&d);
}

static void
test_demo_round_trip(void **state)
{
    obsfile_data csv, d;
    obsfile_error oe;
    tdm_write_config wc;
    tdm_error e;
    FILE *f;
    char *orig, *back;
    const char **lo, **lb;
    size_t no, nb, i;
    (void)state;
    obsfile_data_init(&csv);
    obsfile_data_init(&d);
    assert_int_equal(obsfile_read("../data/demo/demo-pass.csv", NULL, &csv, &oe), 0);
    tdm_write_defaults(&wc);
    wc.creation_date = "2026-03-01T05:00:00";
    round_trip(&csv, &wc, 0.0);          /* km, half the round trip */
    wc.range_conv = TDM_RANGE_ROUND_TRIP; /* 2 R is exact in binary */
    round_trip(&csv, &wc, 0.0);
    wc.segment_gap_s = 0.05;             /* every observation its own segment */
    round_trip(&csv, &wc, 0.0);
    /* seconds: R / c printed with 17 digits and multiplied back by c: two
     * roundings of relative 1.1e-16 each on R < 3.2e6 m, 7e-10 m; allow
     * 1e-8 m (the CSV itself resolves 1e-6 m) */
    wc.range_units = TDM_UNITS_S;
    wc.segment_gap_s = 60.0;
    round_trip(&csv, &wc, 1e-8);

    /* CSV -> TDM -> CSV: the data lines are the same text */
    tdm_write_defaults(&wc);
    wc.creation_date = "2026-03-01T05:00:00";
    f = tmpfile();
    assert_int_equal(tdm_write(f, "tmp", NULL, &wc, &csv.meta, csv.obs, csv.n, &e), 0);
    rewind(f);
    assert_int_equal(tdm_read_stream(f, "tmp", NULL, NULL, &d, NULL, &e), 0);
    fclose(f);
    f = tmpfile();
    assert_int_equal(obsfile_write(f, "tmp", NULL, &d.meta, d.obs, d.n, &oe), 0);
    back = slurp(f);
    fclose(f);
    orig = tu_read_file("../data/demo/demo-pass.csv");
    no = data_lines(orig, &lo);
    nb = data_lines(back, &lb);
    assert_int_equal((int)nb, (int)no);
    for (i = 0; i < no; i++) {
        size_t len = strcspn(lo[i], "\n");
        if (strncmp(lo[i], lb[i], len + 1) != 0) {
            fprintf(stderr, "data line %zu differs:\n  %.*s\n  %.*s\n", i + 1, (int)len, lo[i],
                    (int)strcspn(lb[i], "\n"), lb[i]);
            fail();
        }
    }
    free(lo);
    free(lb);
    free(orig);
    free(back);
    obsfile_free(&d);
    obsfile_free(&csv);
}

/* leap second: a tag inside 2016-12-31T23:59:60 goes out and comes back;
 * one on a day without a leap second is refused */
static void
test_leap_second(void **state)
{
    sc_obs o[3];
    FILE *f = tmpfile();
    obsfile_data d;
    tdm_error e;
    char *text;
    int i;
    (void)state;
    obsfile_data_init(&d);
    for (i = 0; i < 3; i++) {
        o[i].t = sc_time_add(iso("2016-12-31T23:59:59.5Z"), 0.5 * i);
        o[i].range_m = 1e6 + i;
        o[i].az_rad = 1.0;
        o[i].el_rad = 0.5;
        o[i].flags = 0;
    }
    assert_int_equal(tdm_write(f, "tmp", NULL, NULL, NULL, o, 3, &e), 0);
    text = slurp(f);
    fclose(f);
    assert_non_null(strstr(text, "RANGE = 2016-12-31T23:59:60.000 1000.001000000\n"));
    assert_int_equal(tdm_read_buffer(text, strlen(text), "t", NULL, NULL, &d, NULL, &e), 0);
    assert_int_equal((int)d.n, 3);
    for (i = 0; i < 3; i++)
        same_epoch(d.obs[i].t, o[i].t, "leap");
    free(text);
    obsfile_free(&d);
}

/* ------------------------------------------------------------------------ */
/* the writer refuses what cannot be stored, and writes nothing then */

static void
test_writer_refuses(void **state)
{
    sc_obs o[2];
    tdm_write_config wc;
    tdm_error e;
    FILE *f;
    int k;
    (void)state;
    for (k = 0; k < 8; k++) {
        memset(o, 0, sizeof o);
        o[0].t = iso("2026-03-01T04:00:00Z");
        o[1].t = iso("2026-03-01T04:00:01Z");
        o[0].range_m = o[1].range_m = 1e6;
        o[0].el_rad = o[1].el_rad = 0.5;
        tdm_write_defaults(&wc);
        switch (k) {
        case 0: wc.tag_ref = SC_TAG_BOUNCE; break;
        case 1: o[1].range_m = NAN; break;
        case 2: o[1].el_rad = 1.6; break;
        case 3: o[1].t = o[0].t; break;
        case 4: o[1].range_m = -1.0; break;
        case 5: o[1].range_m = 1e50; break;   /* km_text's fixed buffer: a crash */
        case 6: /* 2300: int64 ns overflow (a leap-table warning, 1) */
            assert_int_equal(sc_time_from_iso(NULL, "2300-03-01T04:00:00Z", &o[1].t), 1);
            break;
        default: wc.station = "two\tfields"; break;
        }
        f = tmpfile();
        assert_int_equal(tdm_write(f, "out", NULL, &wc, NULL, o, 2, &e), -1);
        assert_int_equal((int)ftell(f), 0);
        fclose(f);
    }
    assert_int_equal(e.kind, TDM_E_META);
}

/* ------------------------------------------------------------------------ */
/* the table of malformed files: a small valid TDM with lines replaced */

static const char *const base[] = {
    "CCSDS_TDM_VERS = 2.0",                   /* 1 */
    "CREATION_DATE = 2026-03-01T05:00:00",    /* 2 */
    "ORIGINATOR = SELFCAL",                   /* 3 */
    "META_START",                             /* 4 */
    "TIME_SYSTEM = UTC",                      /* 5 */
    "PARTICIPANT_1 = RADAR",                  /* 6 */
    "PARTICIPANT_2 = SAT",                    /* 7 */
    "MODE = SEQUENTIAL",                      /* 8 */
    "PATH = 1,2,1",                           /* 9 */
    "RANGE_UNITS = km",                       /* 10 */
    "ANGLE_TYPE = AZEL",                      /* 11 */
    "META_STOP",                              /* 12 */
    "DATA_START",                             /* 13 */
    "RANGE = 2026-03-01T04:00:00 1000.0",     /* 14 */
    "ANGLE_1 = 2026-03-01T04:00:00 10.0",     /* 15 */
    "ANGLE_2 = 2026-03-01T04:00:00 20.0",     /* 16 */
    "DATA_STOP",                              /* 17 */
};
#define NBASE 17

#define SEG2(part1, t) "META_START\nTIME_SYSTEM = UTC\nPARTICIPANT_1 = " part1 "\n" \
    "PARTICIPANT_2 = SAT\nPATH = 1,2,1\nRANGE_UNITS = km\nMETA_STOP\nDATA_START\n" \
    "RANGE = " t " 1000.0\nDATA_STOP"

typedef struct {
    const char *legend;
    int from, to;          /* replace base lines from..to (1-based; from =
                              NBASE + 1 appends) */
    const char *text;      /* replacement, may hold '\n'; NULL deletes */
    int line;              /* the line to be reported */
    tdm_errkind kind;
    const char *says;      /* a piece of the message */
} bad_case;

static const bad_case bad[] = {
    {"empty file", 1, NBASE, NULL, 0, TDM_E_EMPTY, "no CCSDS_TDM_VERS"},
    {"comment before the version", 1, 1, "COMMENT hello", 1, TDM_E_STRUCTURE, "before CCSDS_TDM_VERS"},
    {"version 3.0", 1, 1, "CCSDS_TDM_VERS = 3.0", 1, TDM_E_UNSUPPORTED, "1.x and 2.x"},
    {"no version line", 1, 1, NULL, 1, TDM_E_STRUCTURE, "must be CCSDS_TDM_VERS"},
    {"no CREATION_DATE", 2, 2, NULL, 3, TDM_E_STRUCTURE, "CREATION_DATE"},
    {"30 February", 2, 2, "CREATION_DATE = 2026-02-30T05:00:00", 2, TDM_E_TIME, "2026-02-30"},
    {"unknown header keyword", 3, 3, "ORIGINATOR = SELFCAL\nOBJECT_NAME = SAT", 4, TDM_E_KEYWORD, "OBJECT_NAME"},
    {"no segment", 4, NBASE, NULL, 3, TDM_E_EMPTY, "no segment"},
    {"META_START with a value", 4, 4, "META_START = 1", 4, TDM_E_SYNTAX, "alone on its line"},
    {"lower-case keyword", 5, 5, "time_system = UTC", 5, TDM_E_SYNTAX, "upper case"},
    {"TIME_SYSTEM TAI", 5, 5, "TIME_SYSTEM = TAI", 5, TDM_E_UNSUPPORTED, "TIME_SYSTEM = TAI"},
    {"TIME_SYSTEM missing", 5, 5, NULL, 11, TDM_E_STRUCTURE, "no TIME_SYSTEM"},
    {"keyword twice", 6, 6, "PARTICIPANT_1 = RADAR\nPARTICIPANT_1 = RADAR2", 7, TDM_E_KEYWORD, "twice"},
    {"PARTICIPANT_6", 7, 7, "PARTICIPANT_6 = SAT", 7, TDM_E_KEYWORD, "PARTICIPANT_6"},
    {"no '='", 7, 7, "PARTICIPANT_2 SAT", 7, TDM_E_SYNTAX, "KEYWORD = value"},
    {"empty value", 7, 7, "PARTICIPANT_2 =", 7, TDM_E_SYNTAX, "empty value"},
    {"TAB character", 7, 7, "PARTICIPANT_2 =\tSAT", 7, TDM_E_SYNTAX, "0x09"},
    {"non-ASCII byte", 7, 7, "PARTICIPANT_2 = SAT\xc3\xa9", 7, TDM_E_SYNTAX, "0xc3"},
    {"line of 260 characters", 7, 7, "PARTICIPANT_2 = SATXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXX", 7, TDM_E_SYNTAX, "at most 254"},
    {"MODE not in the standard", 8, 8, "MODE = PARALLEL", 8, TDM_E_VALUE, "SEQUENTIAL|SINGLE_DIFF"},
    {"differenced range", 8, 8, "MODE = SINGLE_DIFF", 14, TDM_E_UNSUPPORTED, "SINGLE_DIFF"},
    {"PATH with blanks", 9, 9, "PATH = 1, 2, 1", 9, TDM_E_VALUE, "no blanks"},
    {"PATH names an undefined participant", 9, 9, "PATH = 1,3,1", 12, TDM_E_VALUE, "participant 3"},
    {"one-way range", 9, 9, "PATH = 2,1", 14, TDM_E_UNSUPPORTED, "two-way"},
    {"RANGE_UNITS m", 10, 10, "RANGE_UNITS = m", 10, TDM_E_VALUE, "KM|S|RU"},
    {"RANGE_UNITS RU", 10, 10, "RANGE_UNITS = RU", 14, TDM_E_UNSUPPORTED, "RU"},
    {"ambiguous range", 10, 10, "RANGE_MODULUS = 32768.0\nRANGE_UNITS = km", 15, TDM_E_UNSUPPORTED, "ambiguous"},
    {"CORRECTION without CORRECTIONS_APPLIED", 10, 10, "RANGE_UNITS = km\nCORRECTION_RANGE = 0.01", 13, TDM_E_STRUCTURE, "CORRECTIONS_APPLIED"},
    {"ANGLE_TYPE RADEC", 11, 11, "ANGLE_TYPE = RADEC", 15, TDM_E_UNSUPPORTED, "RADEC"},
    {"no ANGLE_TYPE", 11, 11, NULL, 14, TDM_E_UNSUPPORTED, "ANGLE_TYPE"},
    {"data record in the metadata", 11, 11, "ANGLE_TYPE = AZEL\nRANGE = 2026-03-01T04:00:00 1000.0", 12, TDM_E_KEYWORD, "data records go"},
    {"no META_STOP", 12, 12, NULL, 12, TDM_E_STRUCTURE, "DATA_START out of place"},
    {"empty data section", 14, 16, NULL, 14, TDM_E_EMPTY, "from line 13"},
    {"no DATA_STOP", 17, 17, NULL, 13, TDM_E_STRUCTURE, "without DATA_STOP"},
    {"time tag without seconds", 14, 14, "RANGE = 2026-03-01T04:00 1000.0", 14, TDM_E_TIME, "4.3.9"},
    {"day 366 of a common year", 14, 14, "RANGE = 2026-366T04:00:00 1000.0", 14, TDM_E_TIME, "day of year 366"},
    {"time-zone offset", 14, 14, "RANGE = 2026-03-01T04:00:00+01:00 1000.0", 14, TDM_E_TIME, "4.3.9"},
    {"leap second on a day without one", 14, 14, "RANGE = 2026-03-01T23:59:60 1000.0", 14, TDM_E_TIME, "valid UTC"},
    {"NaN", 14, 14, "RANGE = 2026-03-01T04:00:00 NaN", 14, TDM_E_NUMBER, "not a number"},
    {"trailing unit", 14, 14, "RANGE = 2026-03-01T04:00:00 1000.0km", 14, TDM_E_NUMBER, "1000.0km"},
    {"hexadecimal", 14, 14, "RANGE = 2026-03-01T04:00:00 0x1p10", 14, TDM_E_NUMBER, "not a number"},
    {"negative range", 14, 14, "RANGE = 2026-03-01T04:00:00 -1000.0", 14, TDM_E_RANGE, "not positive"},
    {"three fields", 14, 14, "RANGE = 2026-03-01T04:00:00 1000.0 5", 14, TDM_E_SYNTAX, "two fields"},
    {"no measurement", 14, 14, "RANGE = 2026-03-01T04:00:00", 14, TDM_E_SYNTAX, "timetag measurement"},
    {"azimuth 360", 15, 15, "ANGLE_1 = 2026-03-01T04:00:00 360.0", 15, TDM_E_ANGLE, "[-180, 360)"},
    {"elevation 95", 16, 16, "ANGLE_2 = 2026-03-01T04:00:00 95.0", 16, TDM_E_ANGLE, "[-90, 90]"},
    {"unknown data keyword", 16, 16, "ANGLE_3 = 2026-03-01T04:00:00 20.0", 16, TDM_E_KEYWORD, "ANGLE_3"},
    {"metadata keyword in the data", 16, 16, "ANGLE_TYPE = AZEL", 16, TDM_E_SYNTAX, "timetag measurement"},
    {"ANGLE_1 without ANGLE_2", 16, 16, NULL, 15, TDM_E_MERGE, "in pairs"},
    {"time going back", 16, 16, "ANGLE_2 = 2026-03-01T04:00:00 20.0\nRANGE = 2026-03-01T03:59:59 1000.0", 17, TDM_E_ORDER, "line 14"},
    {"a time tag repeated", 16, 16, "ANGLE_2 = 2026-03-01T04:00:00 20.0\nRANGE = 2026-03-01T04:00:00 1001.0", 17, TDM_E_ORDER, "no repeats"},
    {"after STOP_TIME", 5, 5, "TIME_SYSTEM = UTC\nSTOP_TIME = 2026-03-01T03:00:00", 15, TDM_E_TIME, "STOP_TIME"},
    {"comment between segments", NBASE + 1, NBASE + 1, "COMMENT late", 18, TDM_E_STRUCTURE, "outside"},
    {"keyword between segments", NBASE + 1, NBASE + 1, "TIME_SYSTEM = UTC", 18, TDM_E_STRUCTURE, "META_START"},
    {"a segment of another radar", NBASE + 1, NBASE + 1, SEG2("OTHER", "2026-03-01T04:00:01"), 26, TDM_E_MERGE, "one radar"},
    {"two ranges at one time tag", NBASE + 1, NBASE + 1, SEG2("RADAR", "2026-03-01T04:00:00"), 26, TDM_E_MERGE, "line 14"},
    /* issue 14: absurd ranges, dates outside 1972..2100, a repeated key */
    {"range 1e41 km", 14, 14, "RANGE = 2026-03-01T04:00:00 1e41", 14, TDM_E_RANGE, "above 1e+09 m"},
    {"range just above 1e9 m", 14, 14, "RANGE = 2026-03-01T04:00:00 1000000.000001", 14, TDM_E_RANGE, "above 1e+09 m"},
    {"year 9999", 14, 14, "RANGE = 9999-03-01T04:00:00 1000.0", 14, TDM_E_TIME, "year 9999 outside the supported 1972..2100"},
    {"year 2300, day of year", 14, 14, "RANGE = 2300-060T04:00:00 1000.0", 14, TDM_E_TIME, "year 2300"},
    {"creation in 1960", 2, 2, "CREATION_DATE = 1960-03-01T05:00:00", 2, TDM_E_TIME, "year 1960"},
    {"station comment twice", 3, 3, "ORIGINATOR = SELFCAL\nCOMMENT station: lat_deg=40 lon_deg=116 h_m=50\n"
     "COMMENT station: lat_deg=41 lon_deg=116 h_m=50", 5, TDM_E_META, "given twice (first at line 4)"},
    {"a COMMENT with a reader's own key", 3, 3, "ORIGINATOR = SELFCAL\nCOMMENT tdm_station: X", 4, TDM_E_META, "makes this entry itself"},
};

static char *
build(const bad_case *c, size_t *len)
{
    char *t = malloc(16384);
    size_t n = 0;
    int i;
    for (i = 1; i <= NBASE + 1; i++) {
        const char *s = i <= NBASE ? base[i - 1] : NULL;
        if (i == c->from && c->text)
            n += (size_t)sprintf(t + n, "%s\n", c->text);
        if (i >= c->from && i <= c->to)
            continue;
        if (s)
            n += (size_t)sprintf(t + n, "%s\n", s);
    }
    *len = n;
    return t;
}

static void
test_malformed_table(void **state)
{
    size_t k, len;
    obsfile_data d;
    tdm_error e;
    int failed = 0;
    char *t;
    (void)state;
    obsfile_data_init(&d);
    /* the base itself is valid */
    {
        bad_case ok = {"base", 0, -1, NULL, 0, TDM_OK, ""};
        t = build(&ok, &len);
        assert_int_equal(tdm_read_buffer(t, len, "base", NULL, NULL, &d, NULL, &e), 0);
        assert_int_equal((int)d.n, 1);
        free(t);
    }
    for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char pre[32];
        t = build(&bad[k], &len);
        if (tdm_read_buffer(t, len, "bad.tdm", NULL, NULL, &d, NULL, &e) != -1) {
            fprintf(stderr, "%s: accepted\n", bad[k].legend);
            failed++;
        } else if (e.line != bad[k].line || e.kind != bad[k].kind ||
                   !strstr(e.msg, bad[k].says)) {
            fprintf(stderr, "%s: want line %d kind %s text '%s'; got line %d kind %s: %s\n",
                    bad[k].legend, bad[k].line, tdm_errkind_name(bad[k].kind), bad[k].says,
                    e.line, tdm_errkind_name(e.kind), e.msg);
            failed++;
        } else {
            snprintf(pre, sizeof pre, "bad.tdm:%d: ", e.line);
            if (e.line > 0 && strncmp(e.msg, pre, strlen(pre))) {
                fprintf(stderr, "%s: message does not start with '%s': %s\n", bad[k].legend,
                        pre, e.msg);
                failed++;
            }
        }
        assert_int_equal((int)d.n, 0); /* emptied on error */
        free(t);
    }
    assert_int_equal(failed, 0);
}

/* a NUL byte inside the buffer is an error, not the end of the text */
static void
test_nul_byte(void **state)
{
    static const char text[] = "CCSDS_TDM_VERS = 2.0\nCREATION_DATE = 2026-03-01T05:00:00\0\n";
    obsfile_data d;
    tdm_error e;
    (void)state;
    obsfile_data_init(&d);
    assert_int_equal(tdm_read_buffer(text, sizeof text - 1, "nul", NULL, NULL, &d, NULL, &e), -1);
    assert_int_equal(e.line, 2);
    assert_non_null(strstr(e.msg, "0x00"));
}

/* 503.0-B-2 4.2.1: at most 254 characters; 254 is read, 255 is not */
static void
test_line_limit(void **state)
{
    obsfile_data d;
    tdm_error e;
    size_t len, n;
    int extra;
    (void)state;
    obsfile_data_init(&d);
    for (extra = 0; extra <= 1; extra++) {
        char line[300];
        bad_case c = {"limit", 7, 7, line, 0, TDM_OK, ""};
        char *t;
        n = (size_t)snprintf(line, sizeof line, "PARTICIPANT_2 = ");
        while (n < 254 + (size_t)extra)
            line[n++] = 'S';
        line[n] = '\0';
        t = build(&c, &len);
        assert_int_equal(tdm_read_buffer(t, len, "limit", NULL, NULL, &d, NULL, &e),
                         extra ? -1 : 0);
        if (extra)
            assert_int_equal(e.line, 7);
        free(t);
    }
    obsfile_free(&d);
}

/* ------------------------------------------------------------------------ */
/* the XML form (CCSDS 505.0-B-2) */

/*
 * Known answer: an XML TDM written by another library (beyond 0.9, from
 * the first 30 observations of the demo pass's KVN TDM: REFERENCE-ORIGIN.md)
 * read to the KVN's observations: epochs exact (written to the us), range
 * to its 6 printed decimals of km (5e-4 m), angles to beyond's 2 decimals
 * of a degree (5e-3 deg).  beyond writes version 1.0 and no TIMETAG_REF
 * (reception, the default).
 */
static void
test_xml_beyond(void **state)
{
    obsfile_data x, k;
    tdm_info in;
    tdm_error e;
    size_t i;
    (void)state;
    obsfile_data_init(&x);
    obsfile_data_init(&k);
    if (tdm_read("data/tdm/beyond-0.9-tdm.xml", NULL, NULL, &x, &in, &e) < 0)
        fail_msg("%s", e.msg);
    assert_string_equal(in.version, "1.0");
    assert_int_equal((int)x.n, 30);
    assert_int_equal(in.tag_ref, SC_TAG_RECEIVE);
    assert_string_equal(in.station, "RADAR");
    {
        /* the demo pass (whose KVN TDM beyond read) */
        obsfile_error oe;
        assert_true(obsfile_read("../data/demo/demo-pass.csv", NULL, &k, &oe) >= 0);
    }
    for (i = 0; i < x.n; i++) {
        assert_true(sc_time_diff(x.obs[i].t, k.obs[i].t) == 0.0);
        if (fabs(x.obs[i].range_m - k.obs[i].range_m) > 5e-4 ||
            fabs(x.obs[i].az_rad - k.obs[i].az_rad) > 5e-3 * SC_DEG_RAD ||
            fabs(x.obs[i].el_rad - k.obs[i].el_rad) > 5e-3 * SC_DEG_RAD)
            fail_msg("observation %zu: %.6f m %.6f %.6f deg vs %.6f m %.6f %.6f deg", i,
                     x.obs[i].range_m, x.obs[i].az_rad / SC_DEG_RAD, x.obs[i].el_rad / SC_DEG_RAD,
                     k.obs[i].range_m, k.obs[i].az_rad / SC_DEG_RAD, k.obs[i].el_rad / SC_DEG_RAD);
    }
    obsfile_free(&x);
    obsfile_free(&k);
}

/* a KVN TDM and the same message in XML give the same observations, bit
 * for bit (one reader, two syntaxes) */
static const char xml_ok[] =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"                      /* 1 */
    "<tdm id=\"CCSDS_TDM_VERS\" version=\"2.0\">\n"                      /* 2 */
    "  <header>\n"                                                        /* 3 */
    "    <COMMENT>station: lat_deg=40 lon_deg=116 h_m=50</COMMENT>\n"     /* 4 */
    "    <CREATION_DATE>2026-03-01T05:00:00</CREATION_DATE>\n"            /* 5 */
    "    <ORIGINATOR>TEST</ORIGINATOR>\n"                                 /* 6 */
    "  </header>\n"                                                       /* 7 */
    "  <body><segment>\n"                                                 /* 8 */
    "    <metadata>\n"                                                    /* 9 */
    "      <TIME_SYSTEM>UTC</TIME_SYSTEM>\n"                              /* 10 */
    "      <PARTICIPANT_1>RADAR</PARTICIPANT_1>\n"                        /* 11 */
    "      <PARTICIPANT_2>SAT</PARTICIPANT_2>\n"                          /* 12 */
    "      <MODE>SEQUENTIAL</MODE><PATH>1,2,1</PATH>\n"                   /* 13 */
    "      <RANGE_UNITS>km</RANGE_UNITS><ANGLE_TYPE>AZEL</ANGLE_TYPE>\n"  /* 14 */
    "    </metadata>\n"                                                   /* 15 */
    "    <data>\n"                                                        /* 16 */
    "      <observation><EPOCH>2026-03-01T04:00:16.5</EPOCH><RANGE>2780.002049539</RANGE></observation>\n" /* 17 */
    "      <observation><EPOCH>2026-03-01T04:00:16.5</EPOCH><ANGLE_1>158.764680205042</ANGLE_1></observation>\n" /* 18 */
    "      <observation><EPOCH>2026-03-01T04:00:16.5</EPOCH><ANGLE_2>3.798455538301</ANGLE_2></observation>\n" /* 19 */
    "    </data>\n"                                                       /* 20 */
    "  </segment></body>\n"                                               /* 21 */
    "</tdm>\n";
static const char kvn_ok[] =
    "CCSDS_TDM_VERS = 2.0\nCOMMENT station: lat_deg=40 lon_deg=116 h_m=50\n"
    "CREATION_DATE = 2026-03-01T05:00:00\nORIGINATOR = TEST\nMETA_START\nTIME_SYSTEM = UTC\n"
    "PARTICIPANT_1 = RADAR\nPARTICIPANT_2 = SAT\nMODE = SEQUENTIAL\nPATH = 1,2,1\n"
    "RANGE_UNITS = km\nANGLE_TYPE = AZEL\nMETA_STOP\nDATA_START\n"
    "RANGE = 2026-03-01T04:00:16.5 2780.002049539\nANGLE_1 = 2026-03-01T04:00:16.5 158.764680205042\n"
    "ANGLE_2 = 2026-03-01T04:00:16.5 3.798455538301\nDATA_STOP\n";

static void
test_xml_equals_kvn(void **state)
{
    obsfile_data a, b;
    tdm_info ia, ib;
    tdm_error e;
    (void)state;
    obsfile_data_init(&a);
    obsfile_data_init(&b);
    if (tdm_read_buffer(xml_ok, strlen(xml_ok), "x.xml", NULL, NULL, &a, &ia, &e) < 0)
        fail_msg("%s", e.msg);
    assert_int_equal(tdm_read_buffer(kvn_ok, strlen(kvn_ok), "x.tdm", NULL, NULL, &b, &ib, &e), 0);
    assert_int_equal((int)a.n, 1);
    same_epoch(a.obs[0].t, b.obs[0].t, "xml epoch");
    same(a.obs[0].range_m, b.obs[0].range_m, "xml range", 0);
    same(a.obs[0].az_rad, b.obs[0].az_rad, "xml az", 0);
    same(a.obs[0].el_rad, b.obs[0].el_rad, "xml el", 0);
    assert_string_equal(obsfile_meta_get(&a.meta, "station"), "lat_deg=40 lon_deg=116 h_m=50");
    assert_string_equal(ia.object, "SAT");
    obsfile_free(&a);
    obsfile_free(&b);
}

/* malformed XML: each refused with its XML line and what */
static void
replace(char *buf, const char *from, const char *to)
{
    char *p = strstr(buf, from);
    assert_non_null(p);
    memmove(p + strlen(to), p + strlen(from), strlen(p + strlen(from)) + 1);
    memcpy(p, to, strlen(to));
}

static void
xml_refused2(const char *from, const char *to, const char *from2, const char *to2, int line,
             const char *what)
{
    char buf[4096];
    obsfile_data d;
    tdm_error e;
    char pre[32];
    snprintf(buf, sizeof buf, "%s", xml_ok);
    replace(buf, from, to);
    if (from2)
        replace(buf, from2, to2);
    obsfile_data_init(&d);
    if (tdm_read_buffer(buf, strlen(buf), "bad.xml", NULL, NULL, &d, NULL, &e) != -1)
        fail_msg("accepted: %s", what);
    snprintf(pre, sizeof pre, "bad.xml:%d: ", line);
    if (e.line != line || strncmp(e.msg, pre, strlen(pre)) || !strstr(e.msg, what))
        fail_msg("want '%s...%s', got line %d '%s'", pre, what, e.line, e.msg);
    assert_int_equal((int)d.n, 0);
}

static void
xml_refused(const char *from, const char *to, int line, const char *what)
{
    xml_refused2(from, to, NULL, NULL, line, what);
}

static void
test_xml_malformed(void **state)
{
    (void)state;
    xml_refused("</ORIGINATOR>", "</ORIGINATR>", 6, "XML");                 /* not well-formed */
    xml_refused2("<tdm id", "<tmd id", "</tdm>", "</tmd>", 2, "not <tdm>");
    xml_refused("id=\"CCSDS_TDM_VERS\" ", "", 2, "id=\"CCSDS_TDM_VERS\"");
    xml_refused("  <body>", "  <extra/><body>", 8, "<extra> in <tdm>");
    xml_refused("<segment>", "<segment><extra/>", 8, "<extra> in <segment>");
    xml_refused("<segment>", "<segmnt>", 21, "XML");                         /* mismatched tag */
    xml_refused("<ANGLE_2>3.798455538301</ANGLE_2>",
                "<ANGLE_2>3.798455538301</ANGLE_2><RANGE>1</RANGE>", 19, "two values");
    xml_refused("<EPOCH>2026-03-01T04:00:16.5</EPOCH><RANGE>", "<RANGE>", 17, "without <EPOCH>");
    xml_refused("<ORIGINATOR>TEST</ORIGINATOR>", "<ORIGINATOR>TE<b/>ST</ORIGINATOR>", 6,
                "inside <ORIGINATOR>");
    xml_refused("    </data>", "      <junk/>\n    </data>", 20, "<junk> in <data>");
    /* and what the KVN rules refuse, at its XML line */
    xml_refused("<RANGE>2780.002049539</RANGE>", "<RANGE>27x0</RANGE>", 17, "");
    xml_refused("<TIME_SYSTEM>UTC</TIME_SYSTEM>", "<TIME_SYSTEM>TAI</TIME_SYSTEM>", 10, "TIME_SYSTEM");
    xml_refused("<MODE>SEQUENTIAL</MODE>", "<MODE>SEQUENTIAL</MODE><BOGUS>1</BOGUS>", 13, "BOGUS");
}

/*
 * Weather records (503.0-B-2 table 3-5: PRESSURE hPa, TEMPERATURE K,
 * RHUMIDITY %) become a meteorology series: at each tag the latest value
 * of each, from the first tag where all three are known; not counted as
 * ignored; a value out of its range refused with its line.
 */
static void
test_weather(void **state)
{
    char t[2000];
    obsfile_data d;
    tdm_info in;
    tdm_error e;
    const char *w = "PRESSURE = 2026-03-01T04:00:16.5 1000.5\n"
                    "TEMPERATURE = 2026-03-01T04:00:16.5 290.0\n"
                    "RHUMIDITY = 2026-03-01T04:00:16.6 55\n"
                    "PRESSURE = 2026-03-01T04:00:16.7 1001.0\n";
    char *p;
    (void)state;
    snprintf(t, sizeof t, "%s", kvn_ok);
    p = strstr(t, "DATA_STOP");
    memmove(p + strlen(w), p, strlen(p) + 1);
    memcpy(p, w, strlen(w));
    obsfile_data_init(&d);
    if (tdm_read_buffer(t, strlen(t), "w.tdm", NULL, NULL, &d, &in, &e) < 0)
        fail_msg("%s", e.msg);
    assert_int_equal(in.n_weather, 4);
    assert_int_equal(in.n_ignored, 0);
    assert_int_equal(d.n_met, 2);
    assert_true(d.met[0].pressure_hpa == 1000.5 && d.met[0].temperature_k == 290.0 &&
                d.met[0].rh_percent == 55.0);
    assert_true(sc_time_diff(d.met[0].t, iso("2026-03-01T04:00:16.6Z")) == 0.0);
    assert_true(d.met[1].pressure_hpa == 1001.0 && d.met[1].rh_percent == 55.0);
    obsfile_free(&d);
    assert_null(d.met);
    p = strstr(t, "1000.5");
    memcpy(p, "0050.5", 6);
    assert_int_equal(tdm_read_buffer(t, strlen(t), "w.tdm", NULL, NULL, &d, &in, &e), -1);
    assert_int_equal(e.kind, TDM_E_VALUE);
    assert_non_null(strstr(e.msg, "w.tdm:18: PRESSURE 50.5 hPa outside"));
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixture),
        cmocka_unit_test(test_line_ends),
        cmocka_unit_test(test_demo_round_trip),
        cmocka_unit_test(test_leap_second),
        cmocka_unit_test(test_writer_refuses),
        cmocka_unit_test(test_malformed_table),
        cmocka_unit_test(test_nul_byte),
        cmocka_unit_test(test_line_limit),
        cmocka_unit_test(test_xml_beyond),
        cmocka_unit_test(test_xml_equals_kvn),
        cmocka_unit_test(test_xml_malformed),
        cmocka_unit_test(test_weather),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
