/*
 * test_scd_conf - selfcald's configuration (daemon/scd_conf.c): a table of
 * invalid configurations, each of which must be rejected with a message
 * "NAME:LINE:" naming the offending line and saying what is wrong; the
 * shipped example loads; unit conversions; the preprocessing sections
 * (prepconf's keys with FILE:LINE, the daemon's defaults); reload keeps the
 * old configuration when the new file is bad and takes new preprocessing
 * keys.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"

#include "ini_cases.h"

#include "scd_conf.h"
#include "scd_log.h"
#include "selfcal/constants.h"

/* a minimal valid file: line 1 [station], 2-4 the keys, 5 [writeback] ... */
#define BASE "[station]\nlat_deg = 40\nlon_deg = 116\nh_m = 50\n"

typedef struct {
    const char *legend;
    const char *text;
    int line;              /* the line the message must name */
    const char *what;      /* and a phrase it must contain */
} bad_case;

static const bad_case bad[] = {
    {"syntax: no '='", BASE "mask_deg 5\n", 5, "syntax error"},
    {"syntax: unclosed section", BASE "[pass\nmask_deg = 5\n", 5, "syntax error"},
    /* refused at the header since one INI policy (support/inipolicy.c) */
    {"unknown section", BASE "[radar]\nx = 1\n", 5, "unknown section [radar]"},
    {"unknown key", BASE "foo = 1\n", 5, "unknown key"},
    {"duplicate key", BASE "lat_deg = 41\n", 5, "given twice (first at line 2)"},
    {"not a number", "[station]\nlat_deg = forty\nlon_deg = 116\nh_m = 50\n", 2,
     "not a number"},
    {"number with a unit suffix", "[station]\nlat_deg = 40 deg\nlon_deg = 116\nh_m = 50\n", 2,
     "not a number"},
    /* issue 14, defect 15: the library's pole rule (frames.h) at start-up,
     * not on every pass */
    {"station at the north pole", "[station]\nlat_deg = 90\nlon_deg = 116\nh_m = 50\n", 2,
     "[station] lat_deg: 90: a station at a pole has no north"},
    {"station at the south pole", "[station]\nh_m = 2835\nlon_deg = 0\nlat_deg = -90\n", 4,
     "[station] lat_deg: -90: a station at a pole has no north"},
    {"latitude out of range", "[station]\nlat_deg = 91\nlon_deg = 116\nh_m = 50\n", 2,
     "outside [-90, 90]"},
    {"NaN", "[station]\nlat_deg = nan\nlon_deg = 116\nh_m = 50\n", 2, "not a number"},
    {"station missing", "[pass]\nmask_deg = 5\n", 2, "required"},
    {"station incomplete", "[station]\nlat_deg = 40\nlon_deg = 116\n", 3, "required"},
    {"integer with a fraction", BASE "[pass]\nmin_points = 100.5\n", 6, "not an integer"},
    {"integer too small", BASE "[daemon]\nworker_queue = 0\n", 6, "not an integer in [1, 64]"},
    {"read batch too long", BASE "[daemon]\nread_batch_ms = 500\n", 6,
     "not an integer in [0, 200]"},
    {"bad boolean", BASE "[estimator]\nsun_moon = maybe\n", 6, "expected yes or no"},
    {"bad gravity", BASE "[estimator]\ngravity = 10x10\n", 6, "expected two-body"},
    {"edit_k between 0 and 2", BASE "[estimator]\nedit_k = 1\n", 6, "or 0 = off"},
    {"sigma zero", BASE "[estimator]\nsigma_range_m = 0\n", 6, "outside"},
    {"relative path", BASE "[daemon]\nstate_dir = var/lib/selfcal\n", 6, "absolute path"},
    {"socket path too long", BASE "[daemon]\ncontrol_socket = /run/"
     "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa.sock\n",
     6, "too long"},
    {"group name with a space", BASE "[daemon]\ncontrol_group = sel fcal\n", 6, "bad character"},
    {"bad log level", BASE "[daemon]\nlog_level = loud\n", 6, "expected err"},
    {"bad write-back mode", BASE "[writeback]\nmode = always\n", 6, "expected off, propose"},
    {"component twice", BASE "[writeback]\ncomponents = range,range\n", 6, "distinct"},
    {"unknown component", BASE "[writeback]\ncomponents = range,spin\n", 6, "distinct"},
    {"auto without a backend", BASE "[writeback]\nmode = auto\n", 6, "needs [corrections]"},
    {"file backend without a file", BASE "[corrections]\nbackend = file\n", 6, "needs file"},
    {"step above the absolute limit", BASE "[writeback]\nmax_step_range_m = 600\n", 6,
     "must not exceed max_abs_range_m"},
    {"min change above the step", BASE "[writeback]\nmax_step_az_mrad = 1\n"
     "min_change_az_mrad = 2\n", 7, "must be below max_step_az_mrad"},
    {"more agreeing passes than passes", BASE "[writeback]\nmin_recent_agree = 4\n"
     "k_sigma = 3\nmin_passes = 3\n", 8, "min_recent_agree must not exceed min_passes"},
    {"time component without estimate_dt", BASE "[writeback]\ncomponents = range,time\n", 6,
     "estimate_dt"},
    /* a single radar's passes cannot separate dT from the orbit (every
     * pass's solve is singular): refused, with the reason, at its line */
    {"estimate_dt on a single radar", BASE "[estimator]\nsun_moon = yes\nestimate_dt = yes\n"
     "max_iter = 30\n", 7, "[estimator] estimate_dt: not supported by selfcald: a single "
     "radar's passes cannot separate a time-tag bias from the orbit"},
    {"estimate_dt with the time component", BASE "[writeback]\ncomponents = range,time\n"
     "[estimator]\nestimate_dt = yes\n", 6, "'time': selfcald estimates no time-tag bias"},
    {"highest elevation below the mask", BASE "[pass]\nmask_deg = 30\n", 6,
     "min_max_el_deg must not be below mask_deg"},
    {"over-long line", BASE "# xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"
     "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"
     "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\n",
     5, "line longer than"},
    {"normal-point bin too long", BASE "[estimator]\nnormal_point_s = 100\n", 6,
     "[estimator] normal_point_s: 100 outside [0, 60]"},
    /* the preprocessing sections: prepconf_set's checks and messages, with
     * the line (one case per kind of error: range, word, type, section key) */
    {"pipeline rounds out of range", BASE "[pipeline]\niterations = 0\n", 6,
     "[pipeline] iterations: 0 is outside [1, 20]"},
    {"pipeline enable not a boolean", BASE "[pipeline]\nenable = perhaps\n", 6,
     "[pipeline] enable: 'perhaps': expected yes or no"},
    {"step enable not a boolean", BASE "[unwrap]\nenable = maybe\n", 6,
     "[unwrap] enable: 'maybe' is not yes/no"},
    {"difference order too high", BASE "[noise]\ndiff_order = 11\n", 6,
     "[noise] diff_order: 11 is outside [1, 10]"},
    {"fit window not an integer", BASE "[noise]\nfit_window = 32.5\n", 6,
     "[noise] fit_window: '32.5' is not an integer"},
    {"unknown outlier method", BASE "[outliers]\nmethod = median\n", 6,
     "[outliers] method: 'median' is not poly or hampel"},
    {"outlier k below 2", BASE "[outliers]\nk_sigma = 1.5\n", 6,
     "[outliers] k_sigma: 1.5 is outside [2, 100]"},
    {"negative tilt", BASE "[systematic]\nenable = yes\ntilt_mrad = -0.2\n", 7,
     "[systematic] tilt_mrad: -0.2 is outside [0, 100]"},
    {"pointing terms with step 4 off by default", BASE "[systematic]\ncollimation_mrad = 0.5\n"
     "droop_mrad = 0.4\n", 6, "[systematic] collimation_mrad: given, but step 4 is off"},
    {"negative outlier sigma floor", BASE "[outliers]\nsigma_floor_az_mrad = -0.01\n", 6,
     "[outliers] sigma_floor_az_mrad: -0.01 is outside [0, 100]"},
    {"latency over 10 s", BASE "[timetag]\nlatency_s = 11\n", 6,
     "[timetag] latency_s: 11 is outside [-10, 10]"},
    {"unknown tag reference", BASE "[timetag]\ntag = arrival\n", 6,
     "[timetag] tag: 'arrival' is not receive, transmit or bounce"},
    {"pressure out of range", BASE "[refraction]\npressure_hpa = 50\n", 6,
     "[refraction] pressure_hpa: 50 is outside [100, 1200]"},
    {"temperature not a number", BASE "[refraction]\ntemperature_c = warm\n", 6,
     "[refraction] temperature_c: 'warm' is not a number"},
    {"unknown refraction model", BASE "[refraction]\nmodel = saastamoinen\n", 6,
     "[refraction] model: 'saastamoinen' is not ray or formula"},
    {"preprocessing key given twice", BASE "[refraction]\npressure_hpa = 1000\n"
     "rh_percent = 50\npressure_hpa = 990\n", 8,
     "[refraction] pressure_hpa: given twice (first at line 6)"},
    /* [met]: the sensor's keys and their rules */
    {"met source unknown", BASE "[met]\nsource = nmea\n", 6,
     "[met] source: 'nmea': expected none, serial, modbus-tcp or modbus-rtu"},
    {"met serial without a port", BASE "[met]\nsource = serial\n", 6,
     "[met] source = serial needs port = /dev/..."},
    {"met serial port not a path", BASE "[met]\nsource = serial\nport = ttyUSB2\n", 7,
     "[met] port: 'ttyUSB2' is not a device path"},
    {"met TCP port not HOST:PORT", BASE "[met]\nsource = modbus-tcp\nport = 10.0.0.5\n", 7,
     "is not HOST:PORT"},
    {"met port with source none", BASE "[met]\nport = /dev/ttyUSB2\n", 6,
     "a port or registers given, but source = none"},
    {"met registers on a serial sensor", BASE "[met]\nsource = serial\nport = /dev/ttyS1\n"
     "pressure = input 4 u16 hi-first 0.1\n", 8, "registers are for a Modbus sensor"},
    {"met register malformed", BASE "[met]\nsource = modbus-tcp\nport = h:502\n"
     "humidity = input 2 u16\n", 8, "[met] humidity: expected 'TABLE ADDR TYPE ORDER SCALE'"},
    {"met register holding", BASE "[met]\nsource = modbus-tcp\nport = h:502\n"
     "pressure = holding 0 u16 hi-first 0.1\n", 8, "input registers only"},
    {"met registers overlapping", BASE "[met]\nsource = modbus-rtu\nport = /dev/ttyS1\n"
     "pressure = input 1 u32 hi-first 0.01\n", 8, "overlaps"},
    {"met fixed fallback without values", BASE "[met]\nsource = serial\nport = /dev/ttyS1\n"
     "fallback = fixed\n", 8, "fallback = fixed: give the values it falls back to"},
    {"met max age zero", BASE "[met]\nmax_age_s = 0\n", 6, "[met] max_age_s: 0 outside [1, 86400]"},
    {"met fallback unknown", BASE "[met]\nfallback = zero\n", 6, "expected refuse, fixed or last"},
    {"unknown preprocessing key", BASE "[cutoff]\nmin_el = 5\n", 6,
     "[cutoff] min_el: unknown key"},
#ifndef SELFCAL_HAVE_IO
    {"[io] without the I/O layer", BASE "[io]\nunit.servo.port = /dev/ttyS0\n", 6,
     "without the unit I/O layer"},
#else
    {"[io] key the I/O layer refuses", BASE "[io]\nunit.servo.bogus = 1\n", 6,
     "[io] unit.servo.bogus: "},
#endif
};

static void
test_bad_table(void **state)
{
    size_t i;
    int failures = 0;
    static scd_config c;
    (void)state;
    for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        char err[SCD_CONF_MSG_MAX], want[32];
        int st = scd_conf_load_text(bad[i].text, "t.conf", &c, err, sizeof(err));
        snprintf(want, sizeof(want), "t.conf:%d: ", bad[i].line);
        if (st != -1 || strncmp(err, want, strlen(want)) || !strstr(err, bad[i].what)) {
            fprintf(stderr, "case %zu '%s': status %d, message '%s'; want -1, '%s...%s'\n", i,
                    bad[i].legend, st, st ? err : "", want, bad[i].what);
            failures++;
        }
    }
    assert_true(sizeof(bad) / sizeof(bad[0]) >= 20);
    assert_int_equal(failures, 0);
}

/* issue 14, defect 8: the INI inputs selfcal-replay's reader must refuse
 * as this one does, with the same whole message (tests/ini_cases.h; the
 * same table in tests/test_prepconf.c), from text and from a file */
static void
test_shared_ini_table(void **state)
{
    static scd_config c;
    char text[2048], err[SCD_CONF_MSG_MAX], want[SCD_CONF_MSG_MAX];
    char path[] = "/tmp/test_scd_conf_ini.XXXXXX";
    int i, fd, failures = 0;
    (void)state;
    for (i = 0; i < N_INI_CASES; i++) {
        snprintf(text, sizeof(text), "%s%s", BASE, ini_cases[i].text);
        err[0] = '\0';
        snprintf(want, sizeof(want), "t.conf:%s", ini_cases[i].msg);
        if (scd_conf_load_text(text, "t.conf", &c, err, sizeof(err)) != -1 || strcmp(err, want)) {
            fprintf(stderr, "text '%s': '%s'\n  want '%s'\n", ini_cases[i].legend, err, want);
            failures++;
        }
        assert_true((fd = mkstemp(path)) >= 0);
        assert_int_equal(write(fd, text, strlen(text)), (long)strlen(text));
        close(fd);
        err[0] = '\0';
        snprintf(want, sizeof(want), "%s:%s", path, ini_cases[i].msg);
        if (scd_conf_load(path, &c, err, sizeof(err)) != -1 || strcmp(err, want)) {
            fprintf(stderr, "file '%s': '%s'\n  want '%s'\n", ini_cases[i].legend, err, want);
            failures++;
        }
        unlink(path);
        memcpy(path + strlen(path) - 6, "XXXXXX", 6);
    }
    assert_int_equal(failures, 0);
}

/* issue 14, defect 9: an empty file has no line to blame, and the parser
 * used line 0 as "no error", so it loaded (station NaN).  Every file
 * without the required keys must be refused with "NAME: " (no line) or
 * "NAME:LINE: " and the missing keys named; also from a file on disk */
static void
test_empty_refused(void **state)
{
    static const char *const texts[] = {"", "\n", "# only a comment\n", "[station]\n"};
    static scd_config c;
    char err[SCD_CONF_MSG_MAX], path[] = "/tmp/test_scd_conf_empty.XXXXXX";
    size_t i;
    int fd;
    (void)state;
    for (i = 0; i < sizeof(texts) / sizeof(texts[0]); i++) {
        err[0] = '\0';
        assert_int_equal(scd_conf_load_text(texts[i], "e.conf", &c, err, sizeof(err)), -1);
        fprintf(stderr, "'%s': %s\n", texts[i], err);
        assert_true(!strncmp(err, i == 0 ? "e.conf: " : "e.conf:", i == 0 ? 8 : 7));
        assert_non_null(strstr(err, "[station] lat_deg, lon_deg, h_m: required"));
    }
    assert_int_equal(scd_conf_load_text("[station]\nlat_deg = 1\nh_m = 2\n", "e.conf", &c,
                                        err, sizeof(err)), -1);
    assert_non_null(strstr(err, "e.conf:3: [station] lon_deg: required"));
    assert_true((fd = mkstemp(path)) >= 0);
    close(fd);
    assert_int_equal(scd_conf_load(path, &c, err, sizeof(err)), -1);
    assert_true(!strncmp(err, path, strlen(path)) && !strncmp(err + strlen(path), ": [station]", 11));
    assert_int_equal(scd_conf_init(path, err, sizeof(err)), -1);
    assert_null(scd_conf_get());
    unlink(path);
}

/* each bad case differs from a valid file by the one thing it tests: the
 * base alone must load, or the table would prove nothing */
static void
test_base_is_valid(void **state)
{
    static scd_config c;
    char err[SCD_CONF_MSG_MAX] = "";
    (void)state;
    if (scd_conf_load_text(BASE, "t.conf", &c, err, sizeof(err)) != 0)
        fprintf(stderr, "base: %s\n", err);
    assert_int_equal(scd_conf_load_text(BASE, "t.conf", &c, err, sizeof(err)), 0);
    assert_int_equal(c.wb.mode, SC_WB_OFF);
    assert_int_equal(c.corr_backend, SCD_CORR_NONE);
}

/* units: degrees and mrad in the file, rad inside (closed form: x pi/180,
 * x 1e-3); exact to 1 ulp-level rounding of one multiplication */
static void
test_units(void **state)
{
    static scd_config c;
    char err[SCD_CONF_MSG_MAX] = "";
    const char *text = BASE "[pass]\nmask_deg = 7.5\nmin_max_el_deg = 25\n"
                       "[estimator]\nsigma_az_mrad = 0.2\n"
                       "[writeback]\nmode = propose\ncomponents = range,elevation\n"
                       "max_step_el_mrad = 1.5\n[corrections]\nbackend = file\n"
                       "file = /tmp/x/corr.txt\n";
    (void)state;
    assert_int_equal(scd_conf_load_text(text, "u.conf", &c, err, sizeof(err)), 0);
    TU_CLOSE(c.pass.mask_rad, 7.5 * 3.14159265358979323846 / 180, 1e-16);
    TU_CLOSE(c.pass.min_max_el_rad, 25 * 3.14159265358979323846 / 180, 1e-16);
    TU_CLOSE(c.sigma[1], 0.2e-3, 1e-19);
    TU_CLOSE(c.wb.max_step[2], 1.5e-3, 1e-19);
    TU_CLOSE(c.lat_deg, 40, 0);
    assert_int_equal(c.wb.mode, SC_WB_PROPOSE);
    assert_int_equal(c.wb.enabled, 1u | 4u);
    assert_string_equal(c.corr_file, "/tmp/x/corr.txt");
}

/* a Modbus met sensor: every key as written; the [refraction] values
 * given are flagged (only all three allow fallback = fixed) */
static void
test_met(void **state)
{
    static scd_config c;
    char err[SCD_CONF_MSG_MAX] = "";
    const char *text = BASE "[refraction]\npressure_hpa = 955\ntemperature_c = 12\nrh_percent = 40\n"
                       "[met]\nsource = modbus-rtu\nport = /dev/ttyS3\nbaud = 19200\n"
                       "pressure = input 10 u32 lo-first 0.01\ntemperature = input 12 s16 "
                       "hi-first 0.1\nhumidity = input 13 u16 hi-first 1\nslave = 7\n"
                       "poll_s = 30\nmax_age_s = 600\nfallback = fixed\n";
    (void)state;
    assert_int_equal(scd_conf_load_text(text, "m.conf", &c, err, sizeof(err)), 0);
    assert_int_equal(c.met_source, SCD_MET_SRC_MBRTU);
    assert_string_equal(c.met_port, "/dev/ttyS3");
    assert_int_equal(c.met_baud, 19200);
    assert_int_equal(c.met_fallback, SCD_MET_FB_FIXED);
    TU_CLOSE(c.met_poll_s, 30, 0);
    TU_CLOSE(c.met_max_age_s, 600, 0);
    assert_int_equal(c.refr_given, SCD_REFR_GIVEN_ALL);
    assert_int_equal(c.met_map.poll.slave, 7);
    assert_int_equal(c.met_map.poll.in_start, 10);
    assert_int_equal(c.met_map.poll.in_count, 4);
    assert_int_equal(c.met_map.f[0].words, 2);
    assert_int_equal(c.met_map.f[0].lo_first, 1);
    assert_int_equal(c.met_map.f[1].is_signed, 1);
    TU_CLOSE(c.prep.prep.refr.atmos.pressure_hpa, 955, 0);
    /* defaults: no sensor, 4800 baud, refuse, 300 s; nothing given */
    assert_int_equal(scd_conf_load_text(BASE, "d.conf", &c, err, sizeof(err)), 0);
    assert_int_equal(c.met_source, SCD_MET_SRC_NONE);
    assert_int_equal(c.met_fallback, SCD_MET_FB_REFUSE);
    assert_int_equal(c.met_baud, 4800);
    TU_CLOSE(c.met_max_age_s, 300, 0);
    assert_int_equal(c.refr_given, 0u);
}

/*
 * A valid preprocessing configuration: every value as written, in the
 * library's units (closed form: deg x pi/180, mrad x 1e-3, ppm x 1e-6,
 * deg C + 273.15, GHz x 1e9; 1e-16 absolute on radians, one rounding of
 * one multiplication); the daemon's defaults where nothing is said
 * (pipeline on, step 4 off, 3 rounds, refraction station height and
 * latitude from [station]); an explicit station height wins.
 */
static void
test_prep_sections(void **state)
{
    static scd_config c;
    const sc_prep_config *pp = &c.prep.prep;
    char err[SCD_CONF_MSG_MAX] = "";
    const double deg = 3.14159265358979323846 / 180;
    const char *text = "[station]\nlat_deg = 40\nlon_deg = 116\nh_m = 1250\n"
                       "[pipeline]\niterations = 4\n[unwrap]\nkeyhole_el_deg = 80\n"
                       "[noise]\ndiff_order = 4\n[outliers]\nmethod = hampel\nk_sigma = 6\n"
                       "max_run = 2\n[systematic]\nenable = yes\ncollimation_mrad = 0.5\n"
                       "tilt_mrad = 0.2\ntilt_az_deg = 30\nrange_scale_ppm = 20\n"
                       "range_offset_m = 3\n[timetag]\nlatency_s = 0.002\ntag = transmit\n"
                       "[refraction]\nmodel = formula\npressure_hpa = 870\n"
                       "temperature_c = 10\nrh_percent = 40\niono = yes\nfreq_ghz = 5.6\n"
                       "[cutoff]\nmin_el_deg = 6\nsolve_min_el_deg = 10\n";
    (void)state;
    if (scd_conf_load_text(text, "p.conf", &c, err, sizeof(err)) != 0)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(scd_conf_load_text(text, "p.conf", &c, err, sizeof(err)), 0);
    assert_int_equal(c.prep_enable, 1);
    assert_int_equal(c.prep.iterations, 4);
    TU_CLOSE(pp->unwrap.keyhole_el_rad, 80 * deg, 1e-16);
    assert_int_equal(pp->noise.diff_order, 4);
    assert_int_equal(pp->outlier.method, SC_PREP_OUTLIER_HAMPEL);
    TU_CLOSE(pp->outlier.k_sigma, 6, 0);
    assert_int_equal(pp->outlier.max_run, 2);
    assert_int_equal(pp->syst.enable, 1);
    TU_CLOSE(pp->syst.model.collimation_rad, 0.5e-3, 1e-19);
    TU_CLOSE(pp->syst.model.tilt_rad, 0.2e-3, 1e-19);
    TU_CLOSE(pp->syst.model.tilt_az_rad, 30 * deg, 1e-16);
    TU_CLOSE(pp->syst.model.range_scale, 20e-6, 1e-20);
    TU_CLOSE(pp->syst.model.range_offset_m, 3, 0);
    TU_CLOSE(pp->time.latency_s, 0.002, 0);
    assert_int_equal(pp->time.tag_ref, SC_TAG_TRANSMIT);
    assert_int_equal(pp->refr.model, SC_PREP_REFR_FORMULA);
    TU_CLOSE(pp->refr.atmos.pressure_hpa, 870, 0);
    TU_CLOSE(pp->refr.atmos.temperature_k, 283.15, 1e-12);
    TU_CLOSE(pp->refr.atmos.rh_percent, 40, 0);
    assert_int_equal(pp->refr.iono, 1);
    TU_CLOSE(pp->refr.freq_hz, 5.6e9, 1e-6);
    TU_CLOSE(pp->refr.atmos.station_h_m, 1250, 0);       /* from [station] */
    TU_CLOSE(pp->refr.atmos.lat_rad, 40 * deg, 1e-16);
    TU_CLOSE(pp->cutoff.min_el_rad, 6 * deg, 1e-16);
    TU_CLOSE(pp->cutoff.solve_min_el_rad, 10 * deg, 1e-16);
    /* untouched keys keep selfcal-replay's defaults */
    assert_int_equal(pp->noise.fit_degree, 3);
    assert_int_equal(pp->unwrap.enable, 1);
    TU_CLOSE(c.normal_point_s, 1.0, 0);
    assert_int_equal(c.normal_point_min_obs, 20000);
    /* the daemon's defaults; an explicit station height; the switch off */
    assert_int_equal(scd_conf_load_text(BASE "[refraction]\nstation_h_m = 75\n"
                                       "[pipeline]\nenable = no\n", "q.conf", &c, err,
                                       sizeof(err)), 0);
    assert_int_equal(c.prep_enable, 0);
    assert_int_equal(c.prep.prep.syst.enable, 0);
    assert_int_equal(c.prep.iterations, 10);
    TU_CLOSE(c.prep.round_tol_sigma, 0.01, 0);
    TU_CLOSE(c.prep.prep.refr.atmos.station_h_m, 75, 0);
    assert_int_equal(scd_conf_load_text(BASE, "r.conf", &c, err, sizeof(err)), 0);
    assert_int_equal(c.prep_enable, 1);
    assert_int_equal(c.prep.prep.syst.enable, 0);
    TU_CLOSE(c.prep.prep.refr.atmos.station_h_m, 50, 0);
    /* a term with an explicit "enable = no" is accepted (kept, unused) */
    assert_int_equal(scd_conf_load_text(BASE "[systematic]\ndroop_mrad = 0.4\nenable = no\n",
                                       "s.conf", &c, err, sizeof(err)), 0);
    assert_int_equal(c.prep.prep.syst.enable, 0);
    TU_CLOSE(c.prep.prep.syst.model.droop_rad, 0.4e-3, 1e-19);
}

/*
 * The outlier test's sigma floor (docs/preprocessing.md): a tenth of the
 * [estimator] sigmas unless [outliers] sigma_floor_* is given, per
 * component; mrad x 1e-3 (closed form, 1e-19 absolute: one rounding of
 * one or two multiplications of 1e-5-sized numbers).
 */
static void
test_outlier_floor(void **state)
{
    static scd_config c;
    const double *f = c.prep.prep.outlier.sigma_floor;
    char err[SCD_CONF_MSG_MAX] = "";
    (void)state;
    assert_int_equal(scd_conf_load_text(BASE, "f.conf", &c, err, sizeof(err)), 0);
    TU_CLOSE(f[0], 0.5, 1e-15);
    TU_CLOSE(f[1], 0.014e-3, 1e-19);
    TU_CLOSE(f[2], 0.014e-3, 1e-19);
    assert_int_equal(scd_conf_load_text(BASE "[estimator]\nsigma_range_m = 2\n"
                                       "sigma_el_mrad = 0.3\n[outliers]\n"
                                       "sigma_floor_az_mrad = 0\n", "f.conf", &c, err,
                                       sizeof(err)), 0);
    TU_CLOSE(f[0], 0.2, 1e-15);
    TU_CLOSE(f[1], 0.0, 0);
    TU_CLOSE(f[2], 0.03e-3, 1e-19);
}

static void
test_example_loads(void **state)
{
    static scd_config c;
    char err[SCD_CONF_MSG_MAX] = "";
    int st;
    (void)state;
    st = scd_conf_load("../conf/selfcald.conf.example", &c, err, sizeof(err));
    if (st)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(st, 0);
}

static void
write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* SIGHUP reload: a bad new file keeps the old values, a good one swaps */
static void
test_reload(void **state)
{
    char path[] = "/tmp/test_scd_conf_XXXXXX", err[SCD_CONF_MSG_MAX];
    int fd = mkstemp(path);
    (void)state;
    assert_true(fd >= 0);
    close(fd);
    write_text(path, BASE "[pass]\nmax_gap_s = 7\n");
    assert_int_equal(scd_conf_init(path, err, sizeof(err)), 0);
    TU_CLOSE(scd_conf_get()->pass.max_gap_s, 7, 0);
    write_text(path, BASE "[pass]\nmax_gap_s = -7\n");
    assert_int_equal(scd_conf_reload(err, sizeof(err)), -1);
    assert_non_null(strstr(err, ":6: "));
    TU_CLOSE(scd_conf_get()->pass.max_gap_s, 7, 0);
    write_text(path, BASE "[pass]\nmax_gap_s = 9\n");
    assert_int_equal(scd_conf_reload(err, sizeof(err)), 0);
    TU_CLOSE(scd_conf_get()->pass.max_gap_s, 9, 0);
    /* preprocessing keys reload (new passes use them), a bad one does not */
    write_text(path, BASE "[pass]\nmax_gap_s = 9\n[refraction]\npressure_hpa = 900\n");
    assert_int_equal(scd_conf_reload(err, sizeof(err)), 0);
    TU_CLOSE(scd_conf_get()->prep.prep.refr.atmos.pressure_hpa, 900, 0);
    write_text(path, BASE "[pass]\nmax_gap_s = 9\n[refraction]\npressure_hpa = 9000\n");
    assert_int_equal(scd_conf_reload(err, sizeof(err)), -1);
    assert_non_null(strstr(err, ":8: [refraction] pressure_hpa: "));
    TU_CLOSE(scd_conf_get()->prep.prep.refr.atmos.pressure_hpa, 900, 0);
    /* estimate_dt = yes by reload: refused with FILE:LINE, old kept */
    write_text(path, BASE "[pass]\nmax_gap_s = 13\n[estimator]\nestimate_dt = yes\n");
    assert_int_equal(scd_conf_reload(err, sizeof(err)), -1);
    assert_non_null(strstr(err, ":8: [estimator] estimate_dt: not supported"));
    TU_CLOSE(scd_conf_get()->pass.max_gap_s, 9, 0);
    assert_int_equal(scd_conf_get()->estimate_dt, 0);
    /* a path key cannot change by reload: refused, old kept */
    write_text(path, BASE "[pass]\nmax_gap_s = 11\n[daemon]\nstate_dir = /tmp/other\n");
    assert_int_equal(scd_conf_reload(err, sizeof(err)), -1);
    assert_non_null(strstr(err, "needs a restart"));
    TU_CLOSE(scd_conf_get()->pass.max_gap_s, 9, 0);
    scd_conf_fini();
    unlink(path);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_base_is_valid), cmocka_unit_test(test_shared_ini_table),
        cmocka_unit_test(test_bad_table),
        cmocka_unit_test(test_units), cmocka_unit_test(test_met),
        cmocka_unit_test(test_prep_sections),
        cmocka_unit_test(test_outlier_floor), cmocka_unit_test(test_example_loads),
        cmocka_unit_test(test_reload), cmocka_unit_test(test_empty_refused),
    };
    scd_log_init(LOG_ERR, 1);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
