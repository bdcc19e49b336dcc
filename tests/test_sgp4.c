/*
 * test_sgp4.c - the SGP4/SDP4 propagator (lib/sgp4.c) against the
 * verification set of Vallado, Crawford, Hujsak and Kelso (2006):
 * data/sgp4/SGP4-VER.TLE and the reference C++ code's output for it,
 * data/sgp4/tcppver.out (WGS-72, improved mode), iterated as python-sgp4's
 * tests.py does (generate_satellite_output); its error cases; the three
 * gravity models and AFSPC mode against python-sgp4's values; GMST against
 * ERFA's eraGmst82; TEME -> ITRS against ERFA's rotations and its own
 * finite differences; bad input.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "selfcal/selfcal.h"
#include "testutil.h"
#include "tle.h"

#define VER_TLE "data/sgp4/SGP4-VER.TLE"
#define VER_OUT "data/sgp4/tcppver.out"

/* ------------------------------------------------------------------------ */
/* the verification set's two lines */

/* field [c0, c1) of a line (0-based columns) as a NUL-terminated string;
 * 0 when the line is too short */
static int
ver_field(const char *line, size_t c0, size_t c1, char *out, size_t n)
{
    size_t len = strlen(line), k;
    if (c1 > len || c1 - c0 + 1 > n)
        return 0;
    for (k = c0; k < c1; k++)
        out[k - c0] = line[k];
    out[c1 - c0] = '\0';
    return 1;
}

/* a field that must be a number (blanks only: 0) */
static int
ver_num(const char *line, size_t c0, size_t c1, double *x)
{
    char buf[32], *end;
    if (!ver_field(line, c0, c1, buf, sizeof buf))
        return 0;
    *x = strtod(buf, &end);
    while (*end == ' ')
        end++;
    return *end == '\0';
}

/* an implied-decimal field "SNNNNNSE" from column c0: sign, 5 digits of
 * mantissa after the point, the exponent's sign and digit */
static int
ver_implied(const char *line, size_t c0, double *x)
{
    char buf[16];
    double mant, ex;
    if (strlen(line) < c0 + 8)
        return 0;
    buf[0] = line[c0];
    buf[1] = '.';
    memcpy(buf + 2, line + c0 + 1, 5);
    buf[7] = '\0';
    if (!ver_num(buf, 0, 7, &mant) || !ver_num(line, c0 + 6, c0 + 8, &ex))
        return 0;
    *x = mant * pow(10.0, ex);
    return 1;
}

/*
 * ver_parse - one set of the verification file: the fixed columns of
 * CelesTrak's TLE format, in the units of sc_tle, as the reference's
 * twoline2rv reads them; start, stop and step (min) from past column 69
 * of line 2.  Checksums are not checked (the set's malformed cases are
 * meant to reach the propagator).  Returns 0, or -1 on a malformed line.
 */
static int
ver_parse(const char *line1, const char *line2, sc_tle *t, double *start, double *stop,
          double *step)
{
    const double xpdotp = 1440.0 / (2.0 * SC_PI); /* rev/day per rad/min */
    const double deg2rad = SC_PI / 180.0;
    char buf[32];
    double yy, days, frac, ndot, nddot, bstar, ephtype, elnum, satnum2;
    double incl, node, argp, mo, n, revnum, sat;
    size_t k, ndig;

    memset(t, 0, sizeof *t);
    if (strncmp(line1, "1 ", 2) != 0 || strncmp(line2, "2 ", 2) != 0 || strlen(line1) < 68 ||
        strlen(line2) < 69)
        return -1;
    if (!ver_num(line1, 2, 7, &sat) || !ver_num(line2, 2, 7, &satnum2) || sat != satnum2)
        return -1;
    t->satnum = (long)sat;
    t->classification = line1[7];
    ver_field(line1, 9, 17, t->intldesg, sizeof t->intldesg);
    for (k = strlen(t->intldesg); k > 0 && t->intldesg[k - 1] == ' '; k--)
        t->intldesg[k - 1] = '\0';
    if (!ver_num(line1, 18, 20, &yy) || !ver_num(line1, 20, 32, &days) ||
        !ver_num(line1, 33, 43, &ndot) || !ver_implied(line1, 44, &nddot) ||
        !ver_implied(line1, 53, &bstar) || !ver_num(line1, 62, 63, &ephtype) ||
        !ver_num(line1, 64, 68, &elnum))
        return -1;
    /* line 2; the eccentricity's leading decimal point is implied */
    if (!ver_num(line2, 8, 16, &incl) || !ver_num(line2, 17, 25, &node) ||
        !ver_num(line2, 34, 42, &argp) || !ver_num(line2, 43, 51, &mo) ||
        !ver_num(line2, 52, 63, &n) || !ver_num(line2, 63, 68, &revnum))
        return -1;
    buf[0] = '0';
    buf[1] = '.';
    for (k = 0; k < 7; k++)
        buf[2 + k] = line2[26 + k] == ' ' ? '0' : line2[26 + k];
    buf[9] = '\0';
    if (!ver_num(buf, 0, 9, &t->ecco))
        return -1;
    if (sscanf(line2 + 69, "%lf %lf %lf", start, stop, step) != 3)
        return -1;

    t->epoch_year = yy < 57 ? 2000 + (int)yy : 1900 + (int)yy;
    t->epoch_days = days;
    /* the day's fraction from its digits (exactly the decimal the TLE
     * gives, as python-sgp4's Satrec rounds it), the whole days as
     * year * 365 + leap days + day + JD of 0 Jan of year 0 (1901-2099) */
    frac = 0.0;
    ndig = 0;
    {
        const char *dot = memchr(line1 + 20, '.', 12);
        double num = 0.0;
        if (!dot)
            return -1;
        for (k = 1; dot + k < line1 + 32 && dot[k] >= '0' && dot[k] <= '9'; k++, ndig++)
            num = 10.0 * num + (dot[k] - '0');
        frac = num / pow(10.0, (double)ndig);
    }
    t->jd_epoch = t->epoch_year * 365.0 + (double)((t->epoch_year - 1) / 4) + floor(days) +
                  1721044.5;
    t->jd_epoch_frac = frac;
    t->ndot = ndot / (xpdotp * 1440.0);
    t->nddot = nddot / (xpdotp * 1440.0 * 1440);
    t->bstar = bstar;
    t->ephtype = (int)ephtype;
    t->elnum = (int)elnum;
    t->inclo_rad = incl * deg2rad;
    t->nodeo_rad = node * deg2rad;
    t->argpo_rad = argp * deg2rad;
    t->mo_rad = mo * deg2rad;
    t->no_kozai_rad_min = n / xpdotp;
    t->revnum = (long)revnum;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* helpers */

typedef struct {
    char *text;
    char **l;
    int n;
} lines_t;

/* a file as its lines (CR and LF stripped) */
static void
lines_load(const char *path, lines_t *L)
{
    char *p;
    int cap = 64;
    L->text = tu_read_file(path);
    assert_non_null(L->text);
    L->l = malloc((size_t)cap * sizeof *L->l);
    assert_non_null(L->l);
    L->n = 0;
    for (p = L->text; *p;) {
        char *e = p + strcspn(p, "\n");
        int last = *e == '\0';
        *e = '\0';
        if (e > p && e[-1] == '\r')
            e[-1] = '\0';
        if (L->n == cap) {
            cap *= 2;
            L->l = realloc(L->l, (size_t)cap * sizeof *L->l);
            assert_non_null(L->l);
        }
        L->l[L->n++] = p;
        if (last)
            break;
        p = e + 1;
    }
}

static void
lines_free(lines_t *L)
{
    free(L->l);
    free(L->text);
}

static double
dist3(const double a[3], const double b[3])
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

static double
norm3(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* ------------------------------------------------------------------------ */
/* the verification set */

/* The tolerances, against the reference's printed output.
 * tcppver.out prints r with 8 decimals (km) and v with 9 (km/s): each
 * component is within 5e-9 km and 5e-10 km/s of the reference's double,
 * a vector within sqrt(3) times that (8.7e-9 km, 8.7e-10 km/s).  This code
 * reproduces python-sgp4's pure-Python propagation (the same algorithm in
 * the same operation order) bit for bit over the whole set, and that is as
 * close to the C++ output as the printing allows, except in one place:
 * VER_R_KM, VER_V_KM_S: the print rounding plus 15% (|difference vector|). */
#define VER_R_KM 1e-8
#define VER_V_KM_S 1e-9
/* the exception: 20413's second set, 1844000..1845100 min (3.5 years)
 * from its epoch, where the resonance integrator has taken 2561 steps of
 * 720 min and the satellite is decaying; there the reference's own two
 * versions (python-sgp4 and the C++ of tcppver.out) differ by up to
 * 1.2e-7 km, rounding amplified by the integration; the published
 * tolerance of python-sgp4's test (2e-7 km per component) is kept for
 * it.  Velocity stays within VER_V_KM_S there too. */
#define VER_LONG_MIN 1e6
#define VER_R_LONG_KM 2e-7

typedef struct {
    const lines_t *out;
    int next;                 /* the next line of tcppver.out */
    double prev[7];           /* the last data line compared */
    int have_prev;
    long satnum;
    int nstates;
    double worst_r, worst_r_t, worst_v, worst_v_t, worst_long_r;
    long worst_r_sat, worst_v_sat;
    int err[16], err_sat[16], nerr;
} ver_state;

/* the next line of tcppver.out as t and the state */
static void
ver_expect(ver_state *vs, double x[7])
{
    const char *line;
    assert_true(vs->next < vs->out->n);
    line = vs->out->l[vs->next++];
    assert_int_equal(sscanf(line, "%lf %lf %lf %lf %lf %lf %lf", &x[0], &x[1], &x[2], &x[3],
                            &x[4], &x[5], &x[6]),
                     7);
}

/* one state against the next line */
static void
ver_compare(ver_state *vs, double t, const double r[3], const double v[3])
{
    double x[7], dr, dv;
    char what[96];
    int longrun = fabs(t) > VER_LONG_MIN;
    ver_expect(vs, x);
    /* the time is printed with 8 decimals (and is the same double as
     * tests.py's: accumulated the same way) */
    snprintf(what, sizeof what, "%ld: t (min)", vs->satnum);
    tu_close(x[0], t, 5.1e-9, what);
    dr = dist3(r, x + 1);
    dv = dist3(v, x + 4);
    if (longrun) {
        if (dr > vs->worst_long_r)
            vs->worst_long_r = dr;
    } else if (dr > vs->worst_r) {
        vs->worst_r = dr;
        vs->worst_r_t = t;
        vs->worst_r_sat = vs->satnum;
    }
    if (dv > vs->worst_v) {
        vs->worst_v = dv;
        vs->worst_v_t = t;
        vs->worst_v_sat = vs->satnum;
    }
    snprintf(what, sizeof what, "%ld at %.8f min: |dr| (km)", vs->satnum, t);
    if (longrun) {
        int k;
        for (k = 0; k < 3; k++)
            tu_close(r[k], x[1 + k], VER_R_LONG_KM, what);
    } else {
        tu_close(dr, 0.0, VER_R_KM, what);
    }
    snprintf(what, sizeof what, "%ld at %.8f min: |dv| (km/s)", vs->satnum, t);
    tu_close(dv, 0.0, VER_V_KM_S, what);
    memcpy(vs->prev, x, sizeof x);
    vs->have_prev = 1;
    vs->nstates++;
}

static void
ver_error(ver_state *vs, int e)
{
    assert_true(vs->nerr < 16);
    vs->err[vs->nerr] = e;
    vs->err_sat[vs->nerr] = (int)vs->satnum;
    vs->nerr++;
}

/* one propagation of the loop: 0 to go on, 1 when the set ended in an
 * error (which the reference prints no line for) */
static int
ver_step(ver_state *vs, const sc_sgp4 *s, double t)
{
    double r[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    int e = -1, st = sc_sgp4_propagate(s, t, r, v, &e);
    assert_int_equal(st, e == SC_SGP4_OK ? SC_OK : SC_EDOMAIN);
    if (e != SC_SGP4_OK) {
        if (e == SC_SGP4_EDECAYED)
            /* the decayed state is returned: inside the Earth */
            assert_true(norm3(r) < 6378.135);
        ver_error(vs, e);
        return 1;
    }
    ver_compare(vs, t, r, v);
    return 0;
}

static void
test_verification_set(void **state)
{
    /* tests.py's expected errors, in order, and the sets they end */
    static const int want_err[] = {1, 1, 6, 6, 4, 3, 6};
    static const int want_sat[] = {22312, 28350, 28872, 29141, 33333, 33334, 20413};
    lines_t tle, out;
    ver_state vs;
    int i, k, nsets = 0;
    (void)state;

    lines_load(VER_TLE, &tle);
    lines_load(VER_OUT, &out);
    memset(&vs, 0, sizeof vs);
    vs.out = &out;

    for (i = 0; i < tle.n; i++) {
        sc_tle t;
        sc_sgp4 s;
        double start, stop, step, tsince, r[3], v[3];
        long hdr;
        int e0 = -1, e = -1, st0, st;

        if (tle.l[i][0] != '1')
            continue;
        assert_true(i + 1 < tle.n);
        assert_int_equal(ver_parse(tle.l[i], tle.l[i + 1], &t, &start, &stop, &step), 0);
        {
            /* the project's reader (support/tle.c, verification mode)
             * gives the same elements as this test's own parser: the same
             * digits, converted by the same factors (1 ulp allowed for the
             * order of the operations), the epoch's Julian date exactly */
            tle_entry te;
            char err[200];
            assert_int_equal(tle_parse_lines_flags(tle.l[i], tle.l[i + 1], TLE_VERIFICATION,
                                                   &te, err, sizeof err), 0);
            assert_int_equal(te.tle.satnum, t.satnum);
            assert_true(te.tle.jd_epoch + te.tle.jd_epoch_frac == t.jd_epoch + t.jd_epoch_frac);
            tu_close_rel(te.tle.no_kozai_rad_min, t.no_kozai_rad_min, 3e-16, 0.0, "n");
            tu_close_rel(te.tle.ecco, t.ecco, 3e-16, 0.0, "e");
            tu_close_rel(te.tle.inclo_rad, t.inclo_rad, 3e-16, 0.0, "i");
            tu_close_rel(te.tle.nodeo_rad, t.nodeo_rad, 3e-16, 0.0, "node");
            tu_close_rel(te.tle.argpo_rad, t.argpo_rad, 3e-16, 0.0, "argp");
            tu_close_rel(te.tle.mo_rad, t.mo_rad, 3e-16, 0.0, "M");
            tu_close_rel(te.tle.bstar, t.bstar, 3e-16, 0.0, "B*");
            tu_close_rel(te.tle.ndot, t.ndot, 3e-16, 0.0, "ndot");
            tu_close_rel(te.tle.nddot, t.nddot, 3e-16, 0.0, "nddot");
            assert_true(te.ver_start_min == start && te.ver_stop_min == stop &&
                        te.ver_step_min == step);
        }
        i++;
        nsets++;
        vs.satnum = t.satnum;
        assert_true(vs.next < out.n);
        assert_int_equal(sscanf(out.l[vs.next++], "%ld xx", &hdr), 1);
        assert_int_equal(hdr, t.satnum);

        st0 = sc_sgp4_init(&s, &t, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e0);
        st = sc_sgp4_propagate(&s, 0.0, r, v, &e);
        /* init reports the error of its own propagation to the epoch */
        assert_int_equal(e0, e);
        assert_int_equal(st0, st);
        if (st != SC_OK && e != SC_SGP4_EDECAYED) {
            /* no state at the epoch: the reference prints the previous
             * data line again with t = 0 */
            double x[7];
            ver_error(&vs, e);
            ver_expect(&vs, x);
            assert_true(vs.have_prev);
            assert_true(x[0] == 0.0);
            for (k = 1; k < 7; k++)
                assert_true(x[k] == vs.prev[k]);
            continue;
        }
        ver_compare(&vs, 0.0, r, v);

        /* tests.py's loop, accumulating the step as it does */
        for (tsince = start; tsince <= stop; tsince += step) {
            if (tsince == start && start == 0.0)
                continue; /* the epoch is done */
            if (ver_step(&vs, &s, tsince))
                break;
        }
        if (tsince <= stop)
            continue; /* ended in an error */
        if (tsince - stop < step - 1e-6)
            ver_step(&vs, &s, stop); /* the last line */
    }

    print_message("    %d sets, %d states; worst |dr| %.3g km (%ld at %.8f min), "
                  "|dv| %.3g km/s (%ld at %.8f min); 20413 past 1e6 min: |dr| %.3g km\n",
                  nsets, vs.nstates, vs.worst_r, vs.worst_r_sat, vs.worst_r_t, vs.worst_v,
                  vs.worst_v_sat, vs.worst_v_t, vs.worst_long_r);
    print_message("    errors:");
    for (k = 0; k < vs.nerr; k++)
        print_message(" %d (%d)", vs.err[k], vs.err_sat[k]);
    print_message("\n");

    /* every line of tcppver.out was used */
    assert_int_equal(vs.next, out.n);
    assert_int_equal(out.n, 700);
    assert_int_equal(nsets, 33);
    assert_int_equal(vs.nerr, (int)(sizeof want_err / sizeof want_err[0]));
    for (k = 0; k < vs.nerr; k++) {
        assert_int_equal(vs.err[k], want_err[k]);
        assert_int_equal(vs.err_sat[k], want_sat[k]);
    }
    lines_free(&tle);
    lines_free(&out);
}

/* ------------------------------------------------------------------------ */
/* the gravity models and AFSPC mode */

/* Vanguard 1, the first set of the verification file */
static const char *const VANGUARD1 =
    "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753";
static const char *const VANGUARD2 =
    "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667"
    "     0.00      4320.0        360.00";

static void
parse_or_fail(const char *l1, const char *l2, sc_tle *t)
{
    double a, b, c;
    assert_int_equal(ver_parse(l1, l2, t, &a, &b, &c), 0);
}

static void
test_ver_parse(void **state)
{
    /* python-sgp4 2.15's tests.py, VANGUARD_ATTRS: the reference reader's
     * elements of Vanguard 1, printed with repr() (which round-trips).
     * The same decimal conversions and unit factors in the same order:
     * equal to the last bit. */
    sc_tle t;
    (void)state;
    parse_or_fail(VANGUARD1, VANGUARD2, &t);
    assert_int_equal(t.satnum, 5);
    assert_int_equal(t.epoch_year, 2000);
    assert_true(t.jd_epoch == 2451722.5);
    assert_true(t.jd_epoch_frac == 0.78495062);
    assert_true(t.bstar == 2.8098e-05);
    assert_true(t.ndot == 6.96919666594958e-13);
    assert_true(t.nddot == 0.0);
    assert_true(t.ecco == 0.1859667);
    assert_true(t.argpo_rad == 5.790416027488515);
    assert_true(t.inclo_rad == 0.5980929187319208);
    assert_true(t.mo_rad == 0.3373093125574321);
    assert_true(t.no_kozai_rad_min == 0.04722944544077857);
    assert_true(t.nodeo_rad == 6.08638547138321);
    assert_int_equal(t.revnum, 41366);
    assert_string_equal(t.intldesg, "58002B");
}

static void
test_gravity_models(void **state)
{
    /* python-sgp4 2.15's tests.py (assert_wgs72old, _wgs72, _wgs84): the
     * reference C++ code's positions at 309.67110720001529 min, which that
     * test holds to 12 decimals on Linux x86_64.  1e-9 km: our rounding
     * differs from the C++ at 1e-11 km, and the models differ from each
     * other by 1e-6 km (WGS-72 / WGS-72 old) to 1e-2 km (WGS-84). */
    static const struct {
        int g;
        double r[3];
    } want[] = {
        {SC_SGP4_WGS72OLD, {-3754.251473242793, 7876.346815095482, 4719.220855042922}},
        {SC_SGP4_WGS72, {-3754.2514743216166, 7876.346817439062, 4719.220856478582}},
        {SC_SGP4_WGS84, {-3754.2437675772426, 7876.3549956188945, 4719.227897029576}},
    };
    sc_tle t;
    int i, k;
    (void)state;
    parse_or_fail(VANGUARD1, VANGUARD2, &t);
    for (i = 0; i < 3; i++) {
        sc_sgp4 s;
        double r[3], v[3];
        int e = -1;
        assert_int_equal(sc_sgp4_init(&s, &t, want[i].g, SC_SGP4_IMPROVED, &e), SC_OK);
        assert_int_equal(e, 0);
        assert_int_equal(sc_sgp4_propagate(&s, 309.67110720001529, r, v, &e), SC_OK);
        for (k = 0; k < 3; k++)
            tu_close(r[k], want[i].r[k], 1e-9, "r (km)");
    }
}

static void
test_afspc_mode(void **state)
{
    /* ARIANE 42P+3 R/B (23599, 6.9 deg, e = 0.58): the set's case of the
     * Lyddane quadrant, where AFSPC's code and the improved one part by
     * 1 km after 280 min.  Want: python-sgp4 2.15's pure-Python
     * propagation with opsmode 'a' (sgp4.io.twoline2rv(..., wgs72, 'a')),
     * printed with repr().  The algorithm is the same operation for
     * operation: 1e-8 km and 1e-11 km/s leave room for libm's last bit
     * amplified by the orbit, 0.01% of the 1 km the mode makes. */
    static const char *const l1 =
        "1 23599U 95029B   06171.76535463  .00085586  12891-6  12956-2 0  2905";
    static const char *const l2 =
        "2 23599   6.9327   0.2849 5782022 274.4436  25.2425  4.47796565123555"
        "      0.0       720.0         20.00";
    static const struct {
        double t, r[3], v[3];
    } want[] = {
        {0.0,
         {9892.637943407042, 35.76144969085113, -1.0822883764699749},
         {3.5566432367146295, 6.456009375101949, 0.7836108898499564}},
        {300.0,
         {1153.3149805972723, -6411.986920596424, -779.8728894122893},
         {9.689818101747568, 1.3885984250415078, 0.16786879830198745}},
        {460.0,
         {-2183.7549934835884, 24261.301881255633, 2950.091895601075},
         {-2.60708224127046, -0.23678593722710733, -0.029112844257452936}},
        {720.0,
         {7141.247425264589, 20538.971151583606, 2501.180599656912},
         {-2.2930796234725443, 2.333598992900791, 0.2827274412808922}},
    };
    sc_tle t;
    sc_sgp4 sa, si;
    int i, k, e = -1;
    (void)state;
    parse_or_fail(l1, l2, &t);
    assert_int_equal(sc_sgp4_init(&sa, &t, SC_SGP4_WGS72, SC_SGP4_AFSPC, &e), SC_OK);
    assert_int_equal(sc_sgp4_init(&si, &t, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_OK);
    for (i = 0; i < (int)(sizeof want / sizeof want[0]); i++) {
        double r[3], v[3], ri[3], vi[3];
        assert_int_equal(sc_sgp4_propagate(&sa, want[i].t, r, v, &e), SC_OK);
        for (k = 0; k < 3; k++) {
            tu_close(r[k], want[i].r[k], 1e-8, "AFSPC r (km)");
            tu_close(v[k], want[i].v[k], 1e-11, "AFSPC v (km/s)");
        }
        /* the mode matters here: 0.96 km at 460 min, 0.9 km at 720 */
        assert_int_equal(sc_sgp4_propagate(&si, want[i].t, ri, vi, &e), SC_OK);
        if (want[i].t > 400.0)
            assert_true(dist3(r, ri) > 0.5);
        else
            assert_true(dist3(r, ri) < 1e-9);
    }
}

/* ------------------------------------------------------------------------ */
/* GMST, TEME -> ITRS */

static void
test_gstime_vs_erfa(void **state)
{
    /* UT1 Julian dates: 1958 (Vanguard's launch), 1970, 1994, J2000 and a
     * day fraction, 2006, 2024, 2056 */
    static const double jd[] = {2436204.5,   2440587.5,       2449657.99999999, 2451545.0,
                                2451723.785, 2453901.7653546, 2460676.25,       2471709.9};
    int i;
    (void)state;
    for (i = 0; i < (int)(sizeof jd / sizeof jd[0]); i++) {
        double g = sc_sgp4_gstime(jd[i]), want = eraGmst82(jd[i], 0.0);
        double tc = (jd[i] - 2451545.0) / 36525.0, d;
        /* Both evaluate the same IAU 1982 polynomial of the same double;
         * the reference's arrangement sums it in seconds, up to 3.2e9 |T|
         * s (T in centuries from J2000), and reduces 2.3e5 |T| rad: a few
         * ulps of those are 1e-10 |T| rad.  ERFA keeps the day fraction
         * apart (1e-15 rad).  Tolerance 2e-10 |T| + 1e-13 rad. */
        double tol = 2e-10 * fabs(tc) + 1e-13;
        assert_true(g >= 0.0 && g < 2.0 * SC_PI);
        d = eraAnpm(g - want);
        tu_close(d, 0.0, tol, "gstime - eraGmst82 (rad)");
    }
}

/* ERFA's composition: r_itrs = POM00(xp, yp, s' = 0) Rz(GMST82) r_teme,
 * v_itrs = POM00 (Rz v - w x Rz r) */
static void
erfa_teme_to_itrs(double jd1, double jd2, double xp, double yp, const double r_in[3],
                  const double v_in[3], double ri[3], double vi[3])
{
    const double w = 7.29211514670698e-5;
    double rz[3][3], pom[3][3], rp[3], vp[3], r[3], v[3];
    memcpy(r, r_in, sizeof r);
    memcpy(v, v_in, sizeof v);
    eraIr(rz);
    eraRz(eraGmst82(jd1, jd2), rz);
    eraPom00(xp, yp, 0.0, pom);
    eraRxp(rz, r, rp);
    eraRxp(rz, v, vp);
    vp[0] += w * rp[1];
    vp[1] -= w * rp[0];
    eraRxp(pom, rp, ri);
    eraRxp(pom, vp, vi);
}

static void
test_teme_to_itrs(void **state)
{
    /* TEME states (km, km/s): two of the verification set's epochs (29238
     * and 5) and one at geostationary distance, with polar motions of
     * the size the IERS publishes (arcsec) */
    static const struct {
        double jd1, jd2, xp_as, yp_as, r[3], v[3];
    } c[] = {
        {2453911.5, 0.28732010, 0.05, 0.40,
         {-5566.59512819, -3789.75991159, 67.60382245},
         {2.873759367, -3.825340523, 6.023253926}},
        {2451722.5, 0.78495062, -0.3, -0.1,
         {7022.46529266, -1400.08296755, 0.03995155},
         {1.893841015, 6.405893759, 4.534807250}},
        {2453911.5, 0.04061740, 0.2, 0.35,
         {-42119.1, 3550.2, 12.5}, {-0.2591, -3.0663, 0.0018}},
    };
    int i, k;
    (void)state;
    for (i = 0; i < (int)(sizeof c / sizeof c[0]); i++) {
        double xp = c[i].xp_as * SC_ARCSEC_RAD, yp = c[i].yp_as * SC_ARCSEC_RAD;
        double ri[3], vi[3], re[3], ve[3], rr[3], vv[3], rp[3], rm[3];
        double r0 = norm3(c[i].r), h = 0.1, fd[3];
        sc_sgp4_teme_to_itrs(c[i].jd1, c[i].jd2, xp, yp, c[i].r, c[i].v, ri, vi);

        /* a rotation: |r| kept to the rounding of two 3x3 products,
         * 1e-12 relative (a few 1e-16 expected) */
        tu_close_rel(norm3(ri), r0, 1e-12, 0.0, "|r_itrs| (km)");

        /* ERFA's rotations: the same GMST82 polynomial (two-part dates on
         * both sides, 1e-15 rad apart) and the same polar-motion matrix;
         * 1e-12 relative of |r| and |v| + w |r| */
        erfa_teme_to_itrs(c[i].jd1, c[i].jd2, xp, yp, c[i].r, c[i].v, re, ve);
        for (k = 0; k < 3; k++) {
            tu_close(ri[k], re[k], 1e-12 * r0, "r_itrs vs ERFA (km)");
            tu_close(vi[k], ve[k], 1e-12 * (norm3(c[i].v) + 7.3e-5 * r0), "v_itrs vs ERFA (km/s)");
        }

        /* the velocity against a central difference of the position
         * transform over +-h = 0.1 s of a TEME state moving at v in a
         * straight line (so that dr_teme/dt = v exactly).  Error budget:
         * the transform's w is 7.29211514670698e-5 rad/s while GMST82
         * turns at 7.2921158553e-5, so v_itrs lacks (dw) x r: at most
         * 7.1e-12 |r| km/s; the difference's truncation, w^2 h^2 |v| / 2 +
         * w^3 h^2 |r| / 6 = 2.7e-11 |v| + 6.5e-16 |r|; rounding of the
         * positions and of the dates (ulp 5.6e-17 day) over 2h, 1e-14 |r|.
         * Tolerance 1e-11 |r| + 1e-9 km/s: 7e-8 km/s at 7000 km, against
         * the 0.5 km/s of the w x r term. */
        for (k = 0; k < 3; k++) {
            rp[k] = c[i].r[k] + h * c[i].v[k];
            rm[k] = c[i].r[k] - h * c[i].v[k];
        }
        sc_sgp4_teme_to_itrs(c[i].jd1, c[i].jd2 + h / 86400.0, xp, yp, rp, c[i].v, rr, vv);
        memcpy(rp, rr, sizeof rr);
        sc_sgp4_teme_to_itrs(c[i].jd1, c[i].jd2 - h / 86400.0, xp, yp, rm, c[i].v, rr, vv);
        memcpy(rm, rr, sizeof rr);
        for (k = 0; k < 3; k++) {
            fd[k] = (rp[k] - rm[k]) / (2.0 * h);
            tu_close(vi[k], fd[k], 1e-11 * r0 + 1e-9, "v_itrs vs d r_itrs / dt (km/s)");
        }

        /* in place */
        memcpy(rr, c[i].r, sizeof rr);
        memcpy(vv, c[i].v, sizeof vv);
        sc_sgp4_teme_to_itrs(c[i].jd1, c[i].jd2, xp, yp, rr, vv, rr, vv);
        for (k = 0; k < 3; k++) {
            assert_true(rr[k] == ri[k]);
            assert_true(vv[k] == vi[k]);
        }
    }
}

/* ------------------------------------------------------------------------ */
/* bad input */

static void
test_bad_input(void **state)
{
    sc_tle t, bad;
    sc_sgp4 s;
    double r[3] = {1, 2, 3}, v[3] = {4, 5, 6};
    int e;
    (void)state;
    parse_or_fail(VANGUARD1, VANGUARD2, &t);

    /* NULL, NaN, unknown gravity or mode */
    assert_int_equal(sc_sgp4_init(NULL, &t, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_init(&s, NULL, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_init(&s, &t, 3, SC_SGP4_IMPROVED, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_init(&s, &t, -1, SC_SGP4_IMPROVED, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_init(&s, &t, SC_SGP4_WGS72, 2, &e), SC_EINVAL);
    bad = t;
    bad.inclo_rad = NAN;
    assert_int_equal(sc_sgp4_init(&s, &bad, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_EINVAL);
    bad = t;
    bad.jd_epoch_frac = INFINITY;
    assert_int_equal(sc_sgp4_init(&s, &bad, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_EINVAL);

    /* a good one; err may be NULL */
    assert_int_equal(sc_sgp4_init(&s, &t, SC_SGP4_WGS72, SC_SGP4_IMPROVED, NULL), SC_OK);
    assert_int_equal(sc_sgp4_propagate(&s, 10.0, r, v, NULL), SC_OK);
    assert_int_equal(sc_sgp4_propagate(NULL, 10.0, r, v, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_propagate(&s, 10.0, NULL, v, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_propagate(&s, 10.0, r, NULL, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_propagate(&s, NAN, r, v, &e), SC_EINVAL);
    assert_int_equal(sc_sgp4_propagate(&s, -INFINITY, r, v, &e), SC_EINVAL);

    /* eccentricity outside [0, 1): the mean-eccentricity error at init and
     * at every propagation, r and v untouched */
    {
        static const double ecc[] = {1.0, 1.5, -0.01};
        int i;
        for (i = 0; i < 3; i++) {
            double r1[3] = {7, 8, 9}, v1[3] = {1, 2, 3};
            bad = t;
            bad.ecco = ecc[i];
            e = -1;
            assert_int_equal(sc_sgp4_init(&s, &bad, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e),
                             SC_EDOMAIN);
            assert_int_equal(e, SC_SGP4_EMEAN_ECC);
            e = -1;
            assert_int_equal(sc_sgp4_propagate(&s, 100.0, r1, v1, &e), SC_EDOMAIN);
            assert_int_equal(e, SC_SGP4_EMEAN_ECC);
            assert_true(r1[0] == 7 && r1[1] == 8 && r1[2] == 9);
            assert_true(v1[0] == 1 && v1[1] == 2 && v1[2] == 3);
        }
    }
    /* no mean motion */
    bad = t;
    bad.no_kozai_rad_min = 0.0;
    assert_int_equal(sc_sgp4_init(&s, &bad, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_EDOMAIN);
    assert_int_equal(e, SC_SGP4_EMEAN_MOTION);

    /* an error of the theory leaves r and v untouched: the set's 33333
     * fails with the semi-latus rectum at 25 min */
    {
        static const char *const l1 =
            "1 33333U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534";
        static const char *const l2 =
            "2 33333  96.4736 157.9986 9950000 244.0492 110.6523  4.00004038 10708"
            "      0.0       150.0          5.00";
        double r1[3] = {7, 8, 9}, v1[3] = {1, 2, 3};
        parse_or_fail(l1, l2, &bad);
        assert_int_equal(sc_sgp4_init(&s, &bad, SC_SGP4_WGS72, SC_SGP4_IMPROVED, &e), SC_OK);
        assert_int_equal(sc_sgp4_propagate(&s, 25.0, r1, v1, &e), SC_EDOMAIN);
        assert_int_equal(e, SC_SGP4_ESEMILATUS);
        assert_true(r1[0] == 7 && r1[1] == 8 && r1[2] == 9);
        assert_true(v1[0] == 1 && v1[1] == 2 && v1[2] == 3);
    }
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_verification_set),
        cmocka_unit_test(test_ver_parse),
        cmocka_unit_test(test_gravity_models),
        cmocka_unit_test(test_afspc_mode),
        cmocka_unit_test(test_gstime_vs_erfa),
        cmocka_unit_test(test_teme_to_itrs),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
