/*
 * scd_conf.c - the INI configuration: one table of typed keys, file:line
 * errors, cross-key checks, reload keeping the old configuration on error
 * (scd_conf.h).
 *
 * The file is read by support/inipolicy.c, selfcal-replay's --config
 * reading rules too: each key with its line; over-long lines, keys or
 * sections given twice, continuation lines and unknown sections refused
 * at their line; the first error of the file kept.
 *
 * The preprocessing sections go key by key to prepconf_set (one parser
 * for selfcal-replay and the daemon: the same keys, units, ranges and
 * messages); this file owns [pipeline] enable, and applies the daemon's defaults
 * and cross-key rules (set_prep, check_prep).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_conf.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <syslog.h>

#include "inipolicy.h"
#include "leapfile.h"
#include "models.h"
#include "scd_log.h"
#include "scd_units.h"
#include "selfcal/constants.h"
#include "selfcal/campaign.h"
#include "selfcal/frames.h"
#include "selfcal/status.h"
#include "selfcal/parse.h"

enum { K_DOUBLE, K_INT, K_LONG, K_BOOL, K_GRAVITY, K_PATH, K_NAME, K_LEVEL, K_WBMODE,
       K_COMPONENTS, K_BACKEND, K_EDITK, K_TERMS, K_METSRC, K_METFB };

typedef struct {
    const char *section, *name;
    int type;
    size_t off;
    double lo, hi;        /* accepted range, in the file's unit */
    double scale;         /* file unit -> internal unit */
    size_t size;          /* K_PATH / K_NAME buffer */
} key_def;

#define OFF(m) offsetof(scd_config, m)
#define MRAD 1e-3
#define DEG SC_DEG_RAD

/* every key; the example file documents each one (conf/selfcald.conf.example) */
static const key_def keys[] = {
    {"daemon", "state_dir", K_PATH, OFF(state_dir), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"daemon", "control_socket", K_PATH, OFF(control_socket), 0, 0, 1, SCD_CONF_SOCK_MAX},
    {"daemon", "control_group", K_NAME, OFF(control_group), 0, 0, 1, 64},
    {"daemon", "log_level", K_LEVEL, OFF(log_level), 0, 0, 1, 0},
    {"daemon", "worker_queue", K_INT, OFF(worker_queue), 1, 64, 1, 0},
    {"daemon", "max_pass_points", K_LONG, OFF(max_pass_points), 1000, 2e6, 1, 0},
    {"daemon", "status_interval_s", K_DOUBLE, OFF(status_interval_s), 0.1, 3600, 1, 0},
    {"daemon", "read_batch_ms", K_INT, OFF(read_batch_ms), 0, 200, 1, 0},
    {"daemon", "capture", K_BOOL, OFF(capture), 0, 0, 1, 0},
    {"daemon", "reports_keep", K_INT, OFF(reports_keep), 0, 100000, 1, 0},
    {"daemon", "capture_max_mb", K_DOUBLE, OFF(capture_max_mb), 1, 1e6, 1, 0},
    {"daemon", "capture_max_age_days", K_DOUBLE, OFF(capture_max_age_days), 0.01, 3650, 1, 0},
    {"station", "lat_deg", K_DOUBLE, OFF(lat_deg), -90, 90, 1, 0},
    {"station", "lon_deg", K_DOUBLE, OFF(lon_deg), -360, 360, 1, 0},
    {"station", "h_m", K_DOUBLE, OFF(h_m), -1000, 10000, 1, 0},
    {"pass", "mask_deg", K_DOUBLE, OFF(pass.mask_rad), -5, 89, DEG, 0},
    {"pass", "hysteresis_deg", K_DOUBLE, OFF(pass.hysteresis_rad), 0, 10, DEG, 0},
    {"pass", "max_gap_s", K_DOUBLE, OFF(pass.max_gap_s), 0.01, 3600, 1, 0},
    {"pass", "min_duration_s", K_DOUBLE, OFF(pass.min_duration_s), 1, 86400, 1, 0},
    {"pass", "min_max_el_deg", K_DOUBLE, OFF(pass.min_max_el_rad), 0, 90, DEG, 0},
    {"pass", "min_points", K_LONG, OFF(pass.min_points), 20, 2e6, 1, 0},
    {"estimator", "gravity", K_GRAVITY, OFF(gravity), 0, 0, 1, 0},
    {"estimator", "sun_moon", K_BOOL, OFF(sun_moon), 0, 0, 1, 0},
    {"estimator", "light_time", K_BOOL, OFF(light_time), 0, 0, 1, 0},
    {"estimator", "estimate_dt", K_BOOL, OFF(estimate_dt), 0, 0, 1, 0},
    {"estimator", "weights_from_data", K_BOOL, OFF(weights_from_data), 0, 0, 1, 0},
    {"estimator", "max_iter", K_INT, OFF(max_iter), 1, 1000, 1, 0},
    {"estimator", "sigma_range_m", K_DOUBLE, OFF(sigma[0]), 1e-4, 1e4, 1, 0},
    {"estimator", "sigma_az_mrad", K_DOUBLE, OFF(sigma[1]), 1e-5, 100, MRAD, 0},
    {"estimator", "sigma_el_mrad", K_DOUBLE, OFF(sigma[2]), 1e-5, 100, MRAD, 0},
    {"estimator", "edit_k", K_EDITK, OFF(edit_k), 0, 100, 1, 0},
    {"estimator", "normal_point_s", K_DOUBLE, OFF(normal_point_s), 0, 60, 1, 0},
    {"estimator", "normal_point_min_obs", K_LONG, OFF(normal_point_min_obs), 0, 2e6, 1, 0},
    {"estimator", "leap_seconds", K_PATH, OFF(leap_seconds), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"fusion", "forget_days", K_DOUBLE, OFF(fusion_forget_days), 0, 36500, 1, 0},
    {"fusion", "gate_chi2", K_DOUBLE, OFF(fusion_gate_chi2), 0, 1000, 1, 0},
    {"fusion", "confirm_n", K_INT, OFF(fusion_confirm_n), 0, 100, 1, 0},
    {"eop", "file", K_PATH, OFF(eop_file), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"met", "source", K_METSRC, OFF(met_source), 0, 0, 1, 0},
    {"met", "port", K_NAME, OFF(met_port), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"met", "baud", K_INT, OFF(met_baud), 300, 921600, 1, 0},
    {"met", "poll_s", K_DOUBLE, OFF(met_poll_s), 0.5, 3600, 1, 0},
    {"met", "max_age_s", K_DOUBLE, OFF(met_max_age_s), 1, 86400, 1, 0},
    {"met", "fallback", K_METFB, OFF(met_fallback), 0, 0, 1, 0},
    {"campaign", "enable", K_BOOL, OFF(camp_enable), 0, 0, 1, 0},
    {"campaign", "gravity", K_GRAVITY, OFF(camp_gravity), 0, 0, 1, 0},
    {"campaign", "stm_degree", K_INT, OFF(camp_stm_degree), 0, 40, 1, 0},
    {"campaign", "span_days", K_DOUBLE, OFF(camp_span_days), 0.05, 60, 1, 0},
    {"campaign", "link_window_revs", K_DOUBLE, OFF(camp_link_window_revs), 0, 20, 1, 0},
    {"campaign", "forget_days", K_DOUBLE, OFF(camp_forget_days), 0, 36500, 1, 0},
    {"campaign", "keep_days", K_DOUBLE, OFF(camp_keep_days), 0, 36500, 1, 0},
    {"campaign", "normal_point_s", K_DOUBLE, OFF(camp_bin_s), 0.1, 30, 1, 0},
    {"campaign", "drag_b_m2_kg", K_DOUBLE, OFF(camp_drag_b), 0, 1, 1, 0},
    {"campaign", "agree_k", K_DOUBLE, OFF(camp_agree_k), 0.5, 100, 1, 0},
    {"campaign", "link_min_max_el_deg", K_DOUBLE, OFF(camp_link_min_el_rad), 0, 90, DEG, 0},
    {"campaign", "terms", K_TERMS, OFF(camp_terms), 0, 0, 1, 0},
    {"campaign", "target", K_INT, OFF(camp_target), -1, 2147483647.0, 1, 0},
    {"campaign", "refraction_coupling", K_BOOL, OFF(camp_refr_coupling), 0, 0, 1, 0},
    {"writeback", "mode", K_WBMODE, OFF(wb.mode), 0, 0, 1, 0},
    {"writeback", "components", K_COMPONENTS, OFF(wb.enabled), 0, 0, 1, 0},
    {"writeback", "k_sigma", K_DOUBLE, OFF(wb.k_sigma), 1, 100, 1, 0},
    {"writeback", "min_passes", K_INT, OFF(wb.min_passes), 1, 1000, 1, 0},
    {"writeback", "min_recent_agree", K_INT, OFF(wb.min_recent_agree), 1, 1000, 1, 0},
    {"writeback", "retries", K_INT, OFF(wb_retries), 0, 10, 1, 0},
    {"writeback", "readback_timeout_s", K_DOUBLE, OFF(wb_readback_s), 0.1, 60, 1, 0},
    {"writeback", "max_sigma_range_m", K_DOUBLE, OFF(wb.max_sigma[0]), 1e-4, 1e3, 1, 0},
    {"writeback", "max_sigma_az_mrad", K_DOUBLE, OFF(wb.max_sigma[1]), 1e-6, 10, MRAD, 0},
    {"writeback", "max_sigma_el_mrad", K_DOUBLE, OFF(wb.max_sigma[2]), 1e-6, 10, MRAD, 0},
    {"writeback", "max_sigma_time_s", K_DOUBLE, OFF(wb.max_sigma[3]), 1e-9, 1, 1, 0},
    {"writeback", "max_sigma_pointing_mrad", K_DOUBLE, OFF(wb_pm_max_sigma_rad), 1e-6, 10, MRAD, 0},
    {"writeback", "max_sigma_range_scale_ppm", K_DOUBLE, OFF(wb_pm_max_sigma_rs), 1e-4, 1e3, 1e-6, 0},
    {"writeback", "min_change_pointing_mrad", K_DOUBLE, OFF(wb_pm_min_change_rad), 0, 10, MRAD, 0},
    {"writeback", "max_step_pointing_mrad", K_DOUBLE, OFF(wb_pm_max_step_rad), 1e-6, 100, MRAD, 0},
    {"writeback", "max_abs_pointing_mrad", K_DOUBLE, OFF(wb_pm_max_abs_rad), 1e-6, 1000, MRAD, 0},
    {"writeback", "verify_tol_pointing_mrad", K_DOUBLE, OFF(wb_pm_verify_tol_rad), 0, 1, MRAD, 0},
    {"writeback", "min_change_range_scale_ppm", K_DOUBLE, OFF(wb_pm_min_change_rs), 0, 1e3, 1e-6, 0},
    {"writeback", "max_step_range_scale_ppm", K_DOUBLE, OFF(wb_pm_max_step_rs), 1e-4, 1e4, 1e-6, 0},
    {"writeback", "max_abs_range_scale_ppm", K_DOUBLE, OFF(wb_pm_max_abs_rs), 1e-4, 1e5, 1e-6, 0},
    {"writeback", "verify_tol_range_scale_ppm", K_DOUBLE, OFF(wb_pm_verify_tol_rs), 0, 10, 1e-6, 0},
    {"writeback", "min_change_range_m", K_DOUBLE, OFF(wb.min_change[0]), 0, 1e3, 1, 0},
    {"writeback", "min_change_az_mrad", K_DOUBLE, OFF(wb.min_change[1]), 0, 10, MRAD, 0},
    {"writeback", "min_change_el_mrad", K_DOUBLE, OFF(wb.min_change[2]), 0, 10, MRAD, 0},
    {"writeback", "min_change_time_s", K_DOUBLE, OFF(wb.min_change[3]), 0, 1, 1, 0},
    {"writeback", "max_step_range_m", K_DOUBLE, OFF(wb.max_step[0]), 1e-3, 1e4, 1, 0},
    {"writeback", "max_step_az_mrad", K_DOUBLE, OFF(wb.max_step[1]), 1e-6, 100, MRAD, 0},
    {"writeback", "max_step_el_mrad", K_DOUBLE, OFF(wb.max_step[2]), 1e-6, 100, MRAD, 0},
    {"writeback", "max_step_time_s", K_DOUBLE, OFF(wb.max_step[3]), 1e-9, 10, 1, 0},
    {"writeback", "max_abs_range_m", K_DOUBLE, OFF(wb.max_abs[0]), 1e-3, 1e5, 1, 0},
    {"writeback", "max_abs_az_mrad", K_DOUBLE, OFF(wb.max_abs[1]), 1e-6, 1000, MRAD, 0},
    {"writeback", "max_abs_el_mrad", K_DOUBLE, OFF(wb.max_abs[2]), 1e-6, 1000, MRAD, 0},
    {"writeback", "max_abs_time_s", K_DOUBLE, OFF(wb.max_abs[3]), 1e-9, 100, 1, 0},
    {"writeback", "verify_tol_range_m", K_DOUBLE, OFF(wb_verify_tol[0]), 0, 10, 1, 0},
    {"writeback", "verify_tol_az_mrad", K_DOUBLE, OFF(wb_verify_tol[1]), 0, 1, MRAD, 0},
    {"writeback", "verify_tol_el_mrad", K_DOUBLE, OFF(wb_verify_tol[2]), 0, 1, MRAD, 0},
    {"writeback", "verify_tol_time_s", K_DOUBLE, OFF(wb_verify_tol[3]), 0, 1, 1, 0},
    {"corrections", "backend", K_BACKEND, OFF(corr_backend), 0, 0, 1, 0},
    {"corrections", "file", K_PATH, OFF(corr_file), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"net", "enable", K_BOOL, OFF(net_enable), 0, 0, 1, 0},
    {"net", "host", K_NAME, OFF(net_host), 0, 0, 1, 256},
    {"net", "port", K_INT, OFF(net_port), 1, 65535, 1, 0},
    {"net", "radar_id", K_NAME, OFF(net_radar_id), 0, 0, 1, 64},
    {"net", "client_id", K_NAME, OFF(net_client_id), 0, 0, 1, 64},
    {"net", "prefix", K_NAME, OFF(net_prefix), 0, 0, 1, 128},
    {"net", "password_file", K_PATH, OFF(net_password_file), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"net", "cafile", K_PATH, OFF(net_cafile), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"net", "certfile", K_PATH, OFF(net_certfile), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"net", "keyfile", K_PATH, OFF(net_keyfile), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"net", "queue_dir", K_PATH, OFF(net_queue_dir), 0, 0, 1, SCD_CONF_PATH_MAX},
    {"net", "resend_s", K_DOUBLE, OFF(net_resend_s), 0, 86400 * 30.0, 1, 0},
    {"net", "resend_max_age_days", K_DOUBLE, OFF(net_resend_max_age_days), 0.001, 3650, 1, 0},
};
#define N_KEYS ((int)(sizeof(keys) / sizeof(keys[0])))

/* every section: selfcald's and the preprocessing ones */
static const char *const all_sections[] = {"daemon", "station", "pass", "estimator", "fusion",
                                           "campaign", "eop", "met", "writeback", "corrections", "net", "io", "pipeline",
                                           "unwrap", "noise", "outliers", "systematic",
                                           "timetag", "refraction", "cutoff"};
/* the preprocessing sections, parsed by prepconf_set */
static const char *const prep_sections[] = {"pipeline", "unwrap", "noise", "outliers",
                                            "systematic", "timetag", "refraction", "cutoff"};
#define N_PREP_SECTIONS ((int)(sizeof(prep_sections) / sizeof(prep_sections[0])))
static const char *const comp_names[SC_WB_N] = {"range", "azimuth", "elevation", "time"};
static const char *const mode_names[3] = {"off", "propose", "auto"};
static const char *const backend_names[3] = {"none", "file", "io"};
static const char *const met_source_names[4] = {"none", "serial", "modbus-tcp", "modbus-rtu"};
static const char *const met_fallback_names[3] = {"refuse", "fixed", "last"};

/* one parse */
typedef struct {
    scd_config *c;
    const char *name;
    inipolicy ip;          /* the reading, and the first error of the file */
    int line;              /* the key's line; after the parse, the lines read */
    int key_line[N_KEYS];  /* where each key was set, 0 = default */
    int syst_enable_line;  /* [systematic] enable given there, 0 = not */
    int syst_term_line;    /* the first other [systematic] key */
    int met_map_line;      /* the last [met] register key given, 0 none */
    char syst_term[32];
} parse_ctx;

static void
set_err(parse_ctx *p, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void
set_err(parse_ctx *p, int line, const char *fmt, ...)
{
    char msg[SCD_CONF_MSG_MAX - 64];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    /* the first error of the file is kept; line 0: none to name (an
     * empty file missing a required key) */
    inipolicy_fail(&p->ip, line, "%s", msg);
}

void
scd_conf_defaults(scd_config *c)
{
    int k;
    memset(c, 0, sizeof(*c));
    snprintf(c->state_dir, sizeof(c->state_dir), "/var/lib/selfcal");
    snprintf(c->control_socket, sizeof(c->control_socket), "/run/selfcal/control.sock");
    c->log_level = LOG_INFO;
    c->worker_queue = 4;
    c->max_pass_points = 200000;    /* 20 min at 100 Hz, ~8 MB */
    c->status_interval_s = 5.0;
    c->read_batch_ms = 50;
    c->capture = 1;
    c->reports_keep = 500;
    c->capture_max_mb = 1024;
    c->capture_max_age_days = 90;
    c->lat_deg = c->lon_deg = c->h_m = NAN;   /* required */
    sc_passdet_defaults(&c->pass);
    c->gravity = MODELS_FIELD20;
    c->sun_moon = c->light_time = 1;
    c->max_iter = 30;
    c->sigma[0] = 5.0;
    c->sigma[1] = c->sigma[2] = 0.14 * MRAD;  /* as the file gives it (and
                                                selfcal-replay): 0.14e-3 is
                                                one ulp away */
    c->edit_k = 5.0;
    /* normal points for long dense passes (60,000 samples of a 10-minute
     * pass at 100 Hz -> 600 points): the solve's cost per bin, the answer
     * within a few hundredths of a sigma (test_npoint) */
    c->normal_point_s = 1.0;
    c->normal_point_min_obs = 20000;
    snprintf(c->leap_seconds, sizeof(c->leap_seconds), "%s", LEAPFILE_DEFAULT);
    /* preprocessing: selfcal-replay's defaults (prepconf), the pipeline
     * on; step 4 off: its pointing terms are site data no default knows
     * (an explicit [systematic] enable is required with them, check_prep) */
    c->prep_enable = 1;
    prepconf_defaults(&c->prep);
    c->prep.prep.syst.enable = 0;
    c->fusion_forget_days = 0;
    c->fusion_gate_chi2 = 0;
    snprintf(c->net_host, sizeof(c->net_host), "127.0.0.1");
    c->net_port = 1883;
    c->net_resend_s = 900.0;
    c->net_resend_max_age_days = 3.0;
    snprintf(c->net_prefix, sizeof(c->net_prefix), "selfcal/v1");
    c->fusion_confirm_n = 2;
    c->camp_enable = 1;
    c->camp_span_days = 3;
    c->camp_gravity = MODELS_FIELD40;
    c->camp_stm_degree = 8;
    c->camp_link_window_revs = 2;
    c->camp_forget_days = 0;
    c->camp_keep_days = 30;
    c->camp_bin_s = 1;
    c->camp_drag_b = 0.01;
    c->camp_agree_k = 3;
    c->camp_link_min_el_rad = 5 * DEG;
    c->camp_terms = SC_CT_DEFAULT_SET;
    c->camp_target = -1;
    c->camp_refr_coupling = 1;
    sc_wb_defaults(&c->wb);
    c->wb.mode = SC_WB_OFF;         /* nothing is written unless configured */
    c->wb_retries = 2;
    c->wb_readback_s = 2.0;
    for (k = 0; k < SC_WB_N; k++)   /* a verified write must read back exact to
                                       well below the smallest change allowed */
        c->wb_verify_tol[k] = 0.01 * c->wb.min_change[k];
    c->wb_pm_max_sigma_rad = 0.01 * MRAD;
    c->wb_pm_max_sigma_rs = 1e-6;
    c->wb_pm_min_change_rad = 0.002 * MRAD;
    c->wb_pm_max_step_rad = 0.5 * MRAD;
    c->wb_pm_max_abs_rad = 5 * MRAD;
    c->wb_pm_verify_tol_rad = 0.01 * c->wb_pm_min_change_rad;
    c->wb_pm_min_change_rs = 0.2e-6;
    c->wb_pm_max_step_rs = 50e-6;
    c->wb_pm_max_abs_rs = 500e-6;
    c->wb_pm_verify_tol_rs = 0.01 * c->wb_pm_min_change_rs;
    c->corr_backend = SCD_CORR_NONE;
    c->met_source = SCD_MET_SRC_NONE;
    c->met_baud = 4800;             /* NMEA 0183's rate */
    c->met_poll_s = 10;
    c->met_max_age_s = 300;
    c->met_fallback = SCD_MET_FB_REFUSE;
    io_met_map_default(&c->met_map);
}

/* ---- typed value parsers: the whole value must be one token ------------ */

static int
parse_double(const char *v, double *x)
{
    /* decimal notation only (selfcal/parse.h): no "0x28", "inf", "nan" */
    return sc_parse_decimal_all(v, x) == SC_OK ? 0 : -1;
}

static int
parse_long(const char *v, long *x)
{
    char *end;
    errno = 0;
    *x = strtol(v, &end, 10);
    return end != v && *end == '\0' && errno == 0 ? 0 : -1;
}

static int
parse_choice(const char *v, const char *const *names, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!strcmp(v, names[i]))
            return i;
    return -1;
}

static int
parse_bool(const char *v)
{
    static const char *const yes[] = {"yes", "true", "on", "1"};
    static const char *const no[] = {"no", "false", "off", "0"};
    if (parse_choice(v, yes, 4) >= 0)
        return 1;
    return parse_choice(v, no, 4) >= 0 ? 0 : -1;
}

/* "range,azimuth" -> bits; "none" -> 0 */
static int
parse_components(const char *v, unsigned *bits)
{
    char buf[128], *tok, *save = NULL;
    int k;
    *bits = 0;
    if (!strcmp(v, "none"))
        return 0;
    if (strlen(v) >= sizeof(buf) || !v[0])
        return -1;
    memcpy(buf, v, strlen(v) + 1);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if ((k = parse_choice(tok, comp_names, SC_WB_N)) < 0 || (*bits & (1u << k)))
            return -1;
        *bits |= 1u << k;
    }
    return 0;
}

/* "R0,IA,IE,CA" -> SC_CT_BIT set; the zero values are always in it, KR
 * and dT are not offered (the daemon keeps no per-point refraction and has
 * no reference radar) */
static int
parse_terms(const char *v, unsigned *bits)
{
    char buf[160], *tok, *save = NULL;
    int k;
    *bits = 0;
    if (strlen(v) >= sizeof(buf) || !v[0])
        return -1;
    memcpy(buf, v, strlen(v) + 1);
    for (tok = strtok_r(buf, ", ", &save); tok; tok = strtok_r(NULL, ", ", &save)) {
        for (k = 0; k < SC_CT_N; k++)
            if (!strcasecmp(tok, sc_camp_term_name(k)))
                break;
        if (k == SC_CT_N || k == SC_CT_KR || k == SC_CT_DT || (*bits & SC_CT_BIT(k)))
            return -1;
        *bits |= SC_CT_BIT(k);
    }
    return (*bits & SC_CT_ZERO_SET) == SC_CT_ZERO_SET ? 0 : -1;
}

static int
set_number(parse_ctx *p, const key_def *d, const char *v, void *dst)
{
    double x;
    long l;
    if (d->type == K_DOUBLE || d->type == K_EDITK) {
        if (parse_double(v, &x) < 0) {
            set_err(p, p->line, "[%s] %s: '%s' is not a number", d->section, d->name, v);
            return -1;
        }
        if (x < d->lo || x > d->hi || (d->type == K_EDITK && x != 0 && x < 2)) {
            set_err(p, p->line, "[%s] %s: %g outside [%g, %g]%s", d->section, d->name, x,
                    d->type == K_EDITK ? 2.0 : d->lo, d->hi,
                    d->type == K_EDITK ? " (or 0 = off)" : "");
            return -1;
        }
        *(double *)dst = x * d->scale;
        return 0;
    }
    if (parse_long(v, &l) < 0 || (double)l < d->lo || (double)l > d->hi) {
        set_err(p, p->line, "[%s] %s: '%s' is not an integer in [%.0f, %.0f]", d->section,
                d->name, v, d->lo, d->hi);
        return -1;
    }
    if (d->type == K_INT)
        *(int *)dst = (int)l;
    else
        *(long *)dst = l;
    return 0;
}

static int
set_text(parse_ctx *p, const key_def *d, const char *v, char *dst)
{
    size_t len = strlen(v), i;
    if (len == 0 || len >= d->size) {
        set_err(p, p->line, "[%s] %s: %s (at most %zu characters)", d->section, d->name,
                len ? "too long" : "empty", d->size - 1);
        return -1;
    }
    if (d->type == K_PATH && v[0] != '/') {
        set_err(p, p->line, "[%s] %s: '%s' is not an absolute path", d->section, d->name, v);
        return -1;
    }
    for (i = 0; i < len; i++)
        if ((unsigned char)v[i] < 0x20 || (d->type == K_NAME && v[i] == ' ')) {
            set_err(p, p->line, "[%s] %s: bad character in '%s'", d->section, d->name, v);
            return -1;
        }
    memcpy(dst, v, len + 1);
    return 0;
}

static int
set_choice(parse_ctx *p, const key_def *d, const char *v, void *dst)
{
    int i = -1;
    unsigned bits;
    const char *form = "";
    switch (d->type) {
    case K_BOOL: i = parse_bool(v); form = "yes or no"; break;
    case K_LEVEL: i = scd_log_level_from_name(v); form = "err, warning, notice, info or debug"; break;
    case K_GRAVITY:
        i = parse_choice(v, models_gravity_names, MODELS_N_GRAVITY);
        form = "two-body, j2, zonal6, 20x20 or 40x40";
        break;
    case K_WBMODE: i = parse_choice(v, mode_names, 3); form = "off, propose or auto"; break;
    case K_BACKEND: i = parse_choice(v, backend_names, 3); form = "none, file or io"; break;
    case K_METSRC:
        i = parse_choice(v, met_source_names, 4);
        form = "none, serial, modbus-tcp or modbus-rtu";
        break;
    case K_METFB: i = parse_choice(v, met_fallback_names, 3); form = "refuse, fixed or last"; break;
    case K_TERMS:
        if (parse_terms(v, &bits) == 0) {
            *(unsigned *)dst = bits;
            return 0;
        }
        form = "a comma list of distinct campaign terms (R0, IA, IE, CA, NPAE, TN, TE, TF, RS, "
               "ACEC, ACES; at least R0, IA, IE)";
        break;
    case K_COMPONENTS:
        if (parse_components(v, &bits) == 0) {
            *(unsigned *)dst = bits;
            return 0;
        }
        form = "none, or a comma list of distinct range, azimuth, elevation, time";
        break;
    default: break;
    }
    if (i < 0) {
        set_err(p, p->line, "[%s] %s: '%s': expected %s", d->section, d->name, v, form);
        return -1;
    }
    if (d->type == K_WBMODE)
        *(sc_wb_mode *)dst = (sc_wb_mode)i;
    else
        *(int *)dst = i;
    return 0;
}

static int
set_key(parse_ctx *p, int k, const char *v)
{
    const key_def *d = &keys[k];
    void *dst = (char *)p->c + d->off;
    p->key_line[k] = p->line;  /* once: inipolicy refuses a key given twice */
    switch (d->type) {
    case K_DOUBLE: case K_INT: case K_LONG: case K_EDITK: return set_number(p, d, v, dst);
    case K_PATH: case K_NAME: return set_text(p, d, v, (char *)dst);
    default: return set_choice(p, d, v, dst);
    }
}

static int
add_io(parse_ctx *p, const char *name, const char *v)
{
    scd_config *c = p->c;
    if (c->n_io >= SCD_CONF_IO_MAX || strlen(name) >= sizeof(c->io[0].key) ||
        strlen(v) >= sizeof(c->io[0].value)) {
        set_err(p, p->line, "[io] %s: too many keys (%d) or key/value too long", name,
                SCD_CONF_IO_MAX);
        return -1;
    }
    snprintf(c->io[c->n_io].key, sizeof(c->io[0].key), "%s", name);
    snprintf(c->io[c->n_io].value, sizeof(c->io[0].value), "%s", v);
    c->io[c->n_io++].line = p->line;
    return 0;
}

/* one key of a preprocessing section */
static int
set_prep(parse_ctx *p, const char *section, const char *name, const char *v)
{
    char why[400];
    int b;
    if (!strcmp(section, "pipeline") && !strcmp(name, "enable")) {
        if ((b = parse_bool(v)) < 0) {
            set_err(p, p->line, "[pipeline] enable: '%s': expected yes or no", v);
            return -1;
        }
        p->c->prep_enable = b;
    } else if (prepconf_set(&p->c->prep, section, name, v, why, sizeof(why)) < 0) {
        set_err(p, p->line, "%s", why);
        return -1;
    }
    if (!strcmp(section, "refraction"))
        p->c->refr_given |= !strcmp(name, "pressure_hpa")    ? SCD_REFR_GIVEN_P
                            : !strcmp(name, "temperature_c") ? SCD_REFR_GIVEN_T
                            : !strcmp(name, "rh_percent")    ? SCD_REFR_GIVEN_RH : 0u;
    if (!strcmp(section, "systematic")) {
        if (!strcmp(name, "enable"))
            p->syst_enable_line = p->line;
        else if (!p->syst_term_line) {
            p->syst_term_line = p->line;
            snprintf(p->syst_term, sizeof(p->syst_term), "%s", name);
        }
    }
    return 0;
}

/* a key, at its line (inipolicy has refused unknown sections, keys given
 * twice and the rest of its rules) */
static int
key_fn(inipolicy *ip, void *user, int line, const char *section, const char *name,
       const char *value)
{
    parse_ctx *p = user;
    int k;
    (void)ip;
    p->line = line;
    if (parse_choice(section, prep_sections, N_PREP_SECTIONS) >= 0)
        return set_prep(p, section, name, value);
    if (!strcmp(section, "io"))
        return add_io(p, name, value);
    if (!strcmp(section, "met") && (!strcmp(name, "pressure") || !strcmp(name, "temperature") ||
                                    !strcmp(name, "humidity") || !strcmp(name, "slave"))) {
        char why[200];
        p->met_map_line = line;
        if (io_met_map_set(&p->c->met_map, name, value, why, sizeof(why)) < 0) {
            set_err(p, line, "[met] %s: %s", name, why);
            return -1;
        }
        return 0;
    }
    for (k = 0; k < N_KEYS; k++)
        if (!strcmp(keys[k].section, section) && !strcmp(keys[k].name, name))
            return set_key(p, k, value);
    set_err(p, p->line, "[%s] %s: unknown key", section, name);
    return -1;
}

static int
key_index(const char *section, const char *name)
{
    int k;
    for (k = 0; k < N_KEYS; k++)
        if (!strcmp(keys[k].section, section) && !strcmp(keys[k].name, name))
            return k;
    return -1;
}

/* the line to blame for a rule between keys a and b: the later one given */
static int
blame(const parse_ctx *p, const char *sa, const char *a, const char *sb, const char *b)
{
    int la = p->key_line[key_index(sa, a)], lb = b ? p->key_line[key_index(sb, b)] : 0;
    int l = la > lb ? la : lb;
    return l > 0 ? l : p->line;
}

static void
check_writeback(parse_ctx *p)
{
    static const char *const unit[SC_WB_N] = {"range_m", "az_mrad", "el_mrad", "time_s"};
    const sc_wb_config *w = &p->c->wb;
    char a[64], b[64];
    int k;
    for (k = 0; k < SC_WB_N; k++) {
        snprintf(a, sizeof(a), "min_change_%s", unit[k]);
        snprintf(b, sizeof(b), "max_step_%s", unit[k]);
        if (!(w->min_change[k] < w->max_step[k]))
            set_err(p, blame(p, "writeback", a, "writeback", b), "[writeback] %s must be "
                    "below %s", a, b);
        snprintf(a, sizeof(a), "max_abs_%s", unit[k]);
        if (!(w->max_step[k] <= w->max_abs[k]))
            set_err(p, blame(p, "writeback", a, "writeback", b), "[writeback] %s must not "
                    "exceed %s", b, a);
    }
    if (!(p->c->wb_pm_min_change_rad < p->c->wb_pm_max_step_rad))
        set_err(p, blame(p, "writeback", "min_change_pointing_mrad", "writeback",
                         "max_step_pointing_mrad"),
                "[writeback] min_change_pointing_mrad must be below max_step_pointing_mrad");
    if (!(p->c->wb_pm_max_step_rad <= p->c->wb_pm_max_abs_rad))
        set_err(p, blame(p, "writeback", "max_abs_pointing_mrad", "writeback",
                         "max_step_pointing_mrad"),
                "[writeback] max_step_pointing_mrad must not exceed max_abs_pointing_mrad");
    if (!(p->c->wb_pm_min_change_rs < p->c->wb_pm_max_step_rs))
        set_err(p, blame(p, "writeback", "min_change_range_scale_ppm", "writeback",
                         "max_step_range_scale_ppm"),
                "[writeback] min_change_range_scale_ppm must be below max_step_range_scale_ppm");
    if (!(p->c->wb_pm_max_step_rs <= p->c->wb_pm_max_abs_rs))
        set_err(p, blame(p, "writeback", "max_abs_range_scale_ppm", "writeback",
                         "max_step_range_scale_ppm"),
                "[writeback] max_step_range_scale_ppm must not exceed max_abs_range_scale_ppm");
    if (w->min_recent_agree > w->min_passes)
        set_err(p, blame(p, "writeback", "min_recent_agree", "writeback", "min_passes"),
                "[writeback] min_recent_agree must not exceed min_passes");
    if (w->enabled & (1u << 3))
        set_err(p, blame(p, "writeback", "components", NULL, NULL),
                "[writeback] components: 'time': selfcald estimates no time-tag bias "
                "(see [estimator] estimate_dt), so there is none to write");
    if (w->mode != SC_WB_OFF && p->c->corr_backend == SCD_CORR_NONE)
        set_err(p, blame(p, "writeback", "mode", "corrections", "backend"),
                "[writeback] mode %s needs [corrections] backend = file or io",
                mode_names[w->mode]);
}

/*
 * Preprocessing after the whole file: pointing terms given while step 4
 * is off by the daemon's default would be silently unused (a wrong
 * calibration), so they need an explicit enable; the refraction's station
 * height (unless [refraction] station_h_m) and latitude come from
 * [station], clamped to prepconf's range, as selfcal-replay's setup_prep.
 */
static void
check_prep(parse_ctx *p)
{
    sc_refr_atmos *a = &p->c->prep.prep.refr.atmos;
    double h = p->c->h_m;
    if (p->syst_term_line && !p->syst_enable_line)
        set_err(p, p->syst_term_line, "[systematic] %s: given, but step 4 is off by "
                "selfcald's default: say enable = yes (or no) in [systematic]", p->syst_term);
    if (!p->c->prep.have_station_h && !isnan(h))
        a->station_h_m = h < -500.0 ? -500.0 : h > 9000.0 ? 9000.0 : h;
    /* the outlier test's sigma floor: a tenth of the solve's a-priori
     * sigmas unless [outliers] sigma_floor_* says (docs/preprocessing.md) */
    prepconf_floor_default(&p->c->prep, p->c->sigma);
    if (!isnan(p->c->lat_deg))
        a->lat_rad = p->c->lat_deg * DEG;
}

/*
 * [estimator] estimate_dt = yes is refused: the daemon solves one radar's
 * passes one at a time, and there the orbit absorbs a time-tag bias as an
 * along-track shift (1 ms = 7.5 m; docs/multiarc.md "Time-tag bias"): every
 * pass's normal matrix is singular (rcond at rounding level), on any number
 * of passes of that radar.  A prior would not help honestly: each pass has
 * its own free orbit, so the fused dT would be the prior back.  dT needs a
 * time reference (a second radar on the same passes, solved together:
 * selfcal-replay --mode linked --radar ...,ref --radar ...,dt).
 */
static void
check_estimator(parse_ctx *p)
{
    if (p->c->estimate_dt)
        set_err(p, blame(p, "estimator", "estimate_dt", NULL, NULL),
                "[estimator] estimate_dt: not supported by selfcald: a single radar's "
                "passes cannot separate a time-tag bias from the orbit, which absorbs it "
                "as an along-track shift (1 ms = 7.5 m), so every pass would fail as "
                "singular; dT needs a time reference, a second radar on the same passes "
                "solved together (selfcal-replay --radar NAME=...,dt beside a ref "
                "radar; docs/multiarc.md)");
}

/* [met]: a port for a sensor, the registers complete, a fixed fallback
 * with the values it falls back to */
static void
check_met(parse_ctx *p)
{
    scd_config *c = p->c;
    char why[200];
    int src = c->met_source;
    if (src == SCD_MET_SRC_NONE) {
        if (c->met_port[0] || p->met_map_line)
            set_err(p, c->met_port[0] ? blame(p, "met", "port", NULL, NULL) : p->met_map_line,
                    "[met] a port or registers given, but source = none");
        return;
    }
    if (!c->met_port[0])
        set_err(p, blame(p, "met", "source", NULL, NULL), "[met] source = %s needs port = %s",
                met_source_names[src], src == SCD_MET_SRC_MBTCP ? "HOST:PORT" : "/dev/...");
    else if (src != SCD_MET_SRC_MBTCP && c->met_port[0] != '/')
        set_err(p, blame(p, "met", "port", NULL, NULL), "[met] port: '%s' is not a device path",
                c->met_port);
    else if (src == SCD_MET_SRC_MBTCP && !strchr(c->met_port, ':'))
        set_err(p, blame(p, "met", "port", NULL, NULL), "[met] port: '%s' is not HOST:PORT",
                c->met_port);
    if (src == SCD_MET_SRC_SERIAL && p->met_map_line)
        set_err(p, p->met_map_line, "[met] registers are for a Modbus sensor, source is serial");
    if ((src == SCD_MET_SRC_MBTCP || src == SCD_MET_SRC_MBRTU) &&
        io_met_map_finish(&c->met_map, why, sizeof(why)) < 0)
        set_err(p, p->met_map_line ? p->met_map_line : blame(p, "met", "source", NULL, NULL),
                "[met] registers: %s", why);
    if (c->met_fallback == SCD_MET_FB_FIXED && c->refr_given != SCD_REFR_GIVEN_ALL)
        set_err(p, blame(p, "met", "fallback", NULL, NULL),
                "[met] fallback = fixed: give the values it falls back to, [refraction] "
                "pressure_hpa, temperature_c and rh_percent (the site's means)");
}

/* [net]: the network mode built in, a radar id that is a topic level, a
 * prefix without wildcards, a certificate with its key, the client id */
static void
check_net(parse_ctx *p)
{
    scd_config *c = p->c;
    size_t i;
    if (!c->net_enable)
        return;
#ifndef SELFCAL_HAVE_NET
    set_err(p, blame(p, "net", "enable", NULL, NULL), "[net] enable = yes: this selfcald was "
            "built without the network mode (cmake -DSELFCAL_BUILD_NET=ON, with json-c and "
            "libmosquitto)");
    return;
#endif
    if (!c->net_radar_id[0])
        set_err(p, blame(p, "net", "enable", NULL, NULL), "[net] enable = yes needs radar_id");
    for (i = 0; c->net_radar_id[i]; i++)
        if (!isalnum((unsigned char)c->net_radar_id[i]) && !strchr("_.-", c->net_radar_id[i]))
            break;
    if (c->net_radar_id[i])
        set_err(p, blame(p, "net", "radar_id", NULL, NULL), "[net] radar_id: '%s': letters, "
                "digits, '_', '.' and '-' only (it is a topic level)", c->net_radar_id);
    if (strpbrk(c->net_prefix, "+#") || c->net_prefix[strlen(c->net_prefix) - 1] == '/')
        set_err(p, blame(p, "net", "prefix", NULL, NULL), "[net] prefix: '%s': no wildcard "
                "and no trailing '/'", c->net_prefix);
    if (!c->net_certfile[0] != !c->net_keyfile[0])
        set_err(p, blame(p, "net", "certfile", "net", "keyfile"), "[net] certfile and keyfile "
                "go together");
    if (c->net_certfile[0] && !c->net_cafile[0])
        set_err(p, blame(p, "net", "certfile", NULL, NULL), "[net] certfile needs cafile (TLS)");
    if (!c->net_client_id[0])
        snprintf(c->net_client_id, sizeof(c->net_client_id), "selfcald-%.50s", c->net_radar_id);
}

/* the library's rule for a station frame (a pole has none), not a copy */
static int
station_refused(const scd_config *c)
{
    sc_station st;
    return sc_station_init(&st, c->lat_deg * DEG, c->lon_deg * DEG, c->h_m, 0.0, 0.0) != SC_OK;
}

static void
check_rules(parse_ctx *p)
{
    scd_config *c = p->c;
    check_estimator(p);
    if (isnan(c->lat_deg) || isnan(c->lon_deg) || isnan(c->h_m))
        set_err(p, p->line, "[station] %s%s%s%s%s: required, not given%s",
                isnan(c->lat_deg) ? "lat_deg" : "",
                isnan(c->lat_deg) && (isnan(c->lon_deg) || isnan(c->h_m)) ? ", " : "",
                isnan(c->lon_deg) ? "lon_deg" : "",
                isnan(c->lon_deg) && isnan(c->h_m) ? ", " : "", isnan(c->h_m) ? "h_m" : "",
                p->line > 0 ? " (end of file)" : " (the file is empty)");
    else if (station_refused(c))
        set_err(p, blame(p, "station", "lat_deg", NULL, NULL), "[station] lat_deg: %g: a "
                "station at a pole has no north, so no azimuth (include/selfcal/frames.h, "
                "sc_station_init note 3)", c->lat_deg);
    check_prep(p);
    if (c->pass.min_max_el_rad < c->pass.mask_rad)
        set_err(p, blame(p, "pass", "min_max_el_deg", "pass", "mask_deg"),
                "[pass] min_max_el_deg must not be below mask_deg");
    if (c->corr_backend == SCD_CORR_FILE && !c->corr_file[0])
        set_err(p, blame(p, "corrections", "backend", NULL, NULL),
                "[corrections] backend = file needs file = PATH");
    if (c->corr_backend == SCD_CORR_IO && c->n_io == 0)
        set_err(p, blame(p, "corrections", "backend", NULL, NULL),
                "[corrections] backend = io needs an [io] section with the units");
    check_writeback(p);
    check_met(p);
    check_net(p);
}

static int
finish(parse_ctx *p, char *err, size_t n)
{
    char msg[SCD_CONF_MSG_MAX];
    int line;
    if (!p->ip.have_err)
        check_rules(p);
    if (!p->ip.have_err && scd_units_check_conf(p->c, p->name, msg, sizeof(msg), &line) < 0)
        set_err(p, line, "%s", msg);
    if (p->ip.have_err) {
        snprintf(err, n, "%s", p->ip.err);
        return -1;
    }
    return 0;
}


static int
load(parse_ctx *p, FILE *f, const char *text, scd_config *c, const char *name, char *err,
     size_t n)
{
    int st;
    scd_conf_defaults(c);
    snprintf(c->path, sizeof(c->path), "%s", name);
    p->c = c;
    p->name = name;
    p->ip.name = name;
    p->ip.sections = all_sections;
    p->ip.n_sections = (int)(sizeof(all_sections) / sizeof(all_sections[0]));
    p->ip.key = key_fn;
    p->ip.user = p;
    if (f)
        inipolicy_parse_file(&p->ip, f);
    else
        inipolicy_parse_text(&p->ip, text);
    p->line = p->ip.line;
    st = finish(p, err, n);
    inipolicy_fini(&p->ip);
    return st;
}

int
scd_conf_load(const char *path, scd_config *c, char *err, size_t n)
{
    parse_ctx *p = calloc(1, sizeof(*p));
    FILE *f;
    int st;
    if (!p) {
        snprintf(err, n, "%s: out of memory", path);
        return -1;
    }
    if (!(f = fopen(path, "r"))) {
        snprintf(err, n, "%s: cannot open: %s", path, strerror(errno));
        free(p);
        return -1;
    }
    st = load(p, f, NULL, c, path, err, n);
    fclose(f);
    free(p);
    return st;
}

int
scd_conf_load_text(const char *text, const char *name, scd_config *c, char *err, size_t n)
{
    parse_ctx *p = calloc(1, sizeof(*p));
    int st;
    if (!p) {
        snprintf(err, n, "%s: out of memory", name);
        return -1;
    }
    st = load(p, NULL, text, c, name, err, n);
    free(p);
    return st;
}

/* field by field (a struct's padding is not compared) */
static int
met_map_same(const io_met_map *a, const io_met_map *b)
{
    int i;
    for (i = 0; i < 3; i++) {
        const io_mb_field *x = &a->f[i], *y = &b->f[i];
        if (x->present != y->present || x->addr != y->addr || x->words != y->words ||
            x->is_signed != y->is_signed || x->lo_first != y->lo_first || x->mul != y->mul ||
            x->div != y->div)
            return 0;
    }
    return a->poll.slave == b->poll.slave;
}

int
scd_conf_restart_needed(const scd_config *old, const scd_config *nw, char *what, size_t n)
{
    const char *k = NULL;
    if (strcmp(old->state_dir, nw->state_dir))
        k = "[daemon] state_dir";
    else if (strcmp(old->control_socket, nw->control_socket))
        k = "[daemon] control_socket";
    else if (strcmp(old->control_group, nw->control_group))
        k = "[daemon] control_group";
    else if (old->worker_queue != nw->worker_queue || old->max_pass_points != nw->max_pass_points)
        k = "[daemon] worker_queue / max_pass_points";
    else if (old->met_source != nw->met_source || strcmp(old->met_port, nw->met_port) ||
             old->met_baud != nw->met_baud ||
             !met_map_same(&old->met_map, &nw->met_map))
        k = "[met] source / port / baud / registers";
    else if (old->n_io != nw->n_io ||
             memcmp(old->io, nw->io, (size_t)old->n_io * sizeof(old->io[0])))
        k = "[io]";
    else if (old->net_enable != nw->net_enable || strcmp(old->net_host, nw->net_host) ||
             old->net_port != nw->net_port || strcmp(old->net_radar_id, nw->net_radar_id) ||
             strcmp(old->net_client_id, nw->net_client_id) ||
             strcmp(old->net_prefix, nw->net_prefix) ||
             strcmp(old->net_password_file, nw->net_password_file) ||
             strcmp(old->net_cafile, nw->net_cafile) ||
             strcmp(old->net_certfile, nw->net_certfile) ||
             strcmp(old->net_keyfile, nw->net_keyfile) ||
             strcmp(old->net_queue_dir, nw->net_queue_dir))
        k = "[net]";
    if (k)
        snprintf(what, n, "%s", k);
    return k != NULL;
}

/* ---- the current configuration --------------------------------------- */

static scd_config *current;

int
scd_conf_init(const char *path, char *err, size_t n)
{
    scd_config *c = malloc(sizeof(*c));
    if (!c) {
        snprintf(err, n, "%s: out of memory", path);
        return -1;
    }
    if (scd_conf_load(path, c, err, n) < 0) {
        free(c);
        return -1;
    }
    free(current);
    current = c;
    return 0;
}

const scd_config *
scd_conf_get(void)
{
    return current;
}

int
scd_conf_reload(char *err, size_t n)
{
    scd_config *c = malloc(sizeof(*c));
    char what[64];
    if (!c || !current) {
        free(c);
        snprintf(err, n, "out of memory");
        return -1;
    }
    if (scd_conf_load(current->path, c, err, n) < 0) {
        free(c);
        return -1;
    }
    if (scd_conf_restart_needed(current, c, what, sizeof(what))) {
        snprintf(err, n, "%s: %s changed: needs a restart; the old configuration is kept",
                 current->path, what);
        free(c);
        return -1;
    }
    free(current);
    current = c;
    return 0;
}

void
scd_conf_fini(void)
{
    free(current);
    current = NULL;
}
