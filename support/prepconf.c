/* prepconf.c - see prepconf.h */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "inipolicy.h"
#include "prepconf.h"
#include "selfcal/constants.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

void
prepconf_defaults(prepconf *pc)
{
    memset(pc, 0, sizeof *pc);
    sc_prep_defaults(&pc->prep);
    pc->iterations = 10;
    pc->round_tol_sigma = 0.01;
    pc->first_min_el_rad = 15.0 * SC_DEG_RAD;
}

/* typed value parsers: 0 ok, -1 with why */
static int
get_double(const char *v, double lo, double hi, double *x, char *why, size_t n)
{
    double d = 0.0;
    /* decimal notation only (selfcal/parse.h): no "0x28", "inf", "nan" */
    if (sc_parse_decimal_all(v, &d) != SC_OK) {
        snprintf(why, n, "'%s' is not a number (decimal notation)", v);
        return -1;
    }
    if (d < lo || d > hi) {
        snprintf(why, n, "%g is outside [%g, %g]", d, lo, hi);
        return -1;
    }
    *x = d;
    return 0;
}

static int
get_int(const char *v, int lo, int hi, int *x, char *why, size_t n)
{
    double d;
    if (get_double(v, lo, hi, &d, why, n) < 0)
        return -1;
    if (d != floor(d)) {
        snprintf(why, n, "'%s' is not an integer", v);
        return -1;
    }
    *x = (int)d;
    return 0;
}

static int
get_bool(const char *v, int *x, char *why, size_t n)
{
    if (!strcmp(v, "yes") || !strcmp(v, "true") || !strcmp(v, "on") || !strcmp(v, "1"))
        *x = 1;
    else if (!strcmp(v, "no") || !strcmp(v, "false") || !strcmp(v, "off") || !strcmp(v, "0"))
        *x = 0;
    else {
        snprintf(why, n, "'%s' is not yes/no", v);
        return -1;
    }
    return 0;
}

/* a value in a unit turned into SI by the factor */
static int
get_scaled(const char *v, double lo, double hi, double f, double *x, char *why, size_t n)
{
    double d;
    if (get_double(v, lo, hi, &d, why, n) < 0)
        return -1;
    *x = d * f;
    return 0;
}

#define KEY(name) (!strcmp(key, name))
#define UNKNOWN -2

static int
set_unwrap(sc_prep_unwrap_config *c, const char *key, const char *v, char *why, size_t n)
{
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("keyhole_el_deg"))
        return get_scaled(v, 0.0, 90.0, SC_DEG_RAD, &c->keyhole_el_rad, why, n);
    return UNKNOWN;
}

static int
set_noise(sc_prep_noise_config *c, const char *key, const char *v, char *why, size_t n)
{
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("diff_order")) return get_int(v, 1, SC_PREP_MAX_DIFF, &c->diff_order, why, n);
    if (KEY("fit_degree")) return get_int(v, 0, SC_PREP_MAX_DEGREE, &c->fit_degree, why, n);
    if (KEY("fit_window")) return get_int(v, 4, SC_PREP_MAX_WINDOW, &c->fit_window, why, n);
    if (KEY("max_gap_s")) return get_double(v, 1e-6, 1e6, &c->max_gap_s, why, n);
    return UNKNOWN;
}

/* [outliers] sigma_floor_*: m, mrad, mrad; 0 = only the numerical floor */
static int
set_floor(prepconf *pc, int k, const char *v, char *why, size_t n)
{
    static const double hi[3] = {1e4, 100.0, 100.0}, f[3] = {1.0, 1e-3, 1e-3};
    if (get_scaled(v, 0.0, hi[k], f[k], &pc->prep.outlier.sigma_floor[k], why, n) < 0)
        return -1;
    pc->have_floor[k] = 1;
    return 0;
}

static int
set_outliers(prepconf *pc, const char *key, const char *v, char *why, size_t n)
{
    sc_prep_outlier_config *c = &pc->prep.outlier;
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("method")) {
        if (!strcmp(v, "poly"))
            c->method = SC_PREP_OUTLIER_POLY;
        else if (!strcmp(v, "hampel"))
            c->method = SC_PREP_OUTLIER_HAMPEL;
        else {
            snprintf(why, n, "'%s' is not poly or hampel", v);
            return -1;
        }
        return 0;
    }
    if (KEY("k_sigma")) return get_double(v, 2.0, 100.0, &c->k_sigma, why, n);
    if (KEY("window")) return get_int(v, 4, SC_PREP_MAX_WINDOW, &c->window, why, n);
    if (KEY("degree")) return get_int(v, 0, SC_PREP_MAX_DEGREE, &c->degree, why, n);
    if (KEY("max_run")) return get_int(v, 0, 1000, &c->max_run, why, n);
    if (KEY("max_iter")) return get_int(v, 1, 100, &c->max_iter, why, n);
    if (KEY("max_gap_s")) return get_double(v, 1e-6, 1e6, &c->max_gap_s, why, n);
    if (KEY("sigma_floor_range_m")) return set_floor(pc, 0, v, why, n);
    if (KEY("sigma_floor_az_mrad")) return set_floor(pc, 1, v, why, n);
    if (KEY("sigma_floor_el_mrad")) return set_floor(pc, 2, v, why, n);
    return UNKNOWN;
}

static int
set_syst(sc_prep_syst_config *c, const char *key, const char *v, char *why, size_t n)
{
    sc_prep_pointing *m = &c->model;
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("az_zero_mrad")) return get_scaled(v, -1e3, 1e3, 1e-3, &m->az_zero_rad, why, n);
    if (KEY("el_zero_mrad")) return get_scaled(v, -1e3, 1e3, 1e-3, &m->el_zero_rad, why, n);
    if (KEY("collimation_mrad"))
        return get_scaled(v, -100.0, 100.0, 1e-3, &m->collimation_rad, why, n);
    if (KEY("nonorth_mrad")) return get_scaled(v, -100.0, 100.0, 1e-3, &m->nonorth_rad, why, n);
    if (KEY("droop_mrad")) return get_scaled(v, -100.0, 100.0, 1e-3, &m->droop_rad, why, n);
    if (KEY("tilt_mrad")) return get_scaled(v, 0.0, 100.0, 1e-3, &m->tilt_rad, why, n);
    if (KEY("tilt_az_deg"))
        return get_scaled(v, -360.0, 360.0, SC_DEG_RAD, &m->tilt_az_rad, why, n);
    if (KEY("range_scale_ppm"))
        return get_scaled(v, -1e4, 1e4, 1e-6, &m->range_scale, why, n);
    if (KEY("range_offset_m")) return get_double(v, -1e5, 1e5, &m->range_offset_m, why, n);
    if (KEY("max_el_deg")) return get_scaled(v, 0.0, 90.0, SC_DEG_RAD, &c->max_el_rad, why, n);
    return UNKNOWN;
}

static int
set_time(prepconf *pc, const char *key, const char *v, char *why, size_t n)
{
    sc_prep_time_config *c = &pc->prep.time;
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("latency_s")) return get_double(v, -10.0, 10.0, &c->latency_s, why, n);
    if (KEY("tag")) {
        if (!strcmp(v, "receive"))
            c->tag_ref = SC_TAG_RECEIVE;
        else if (!strcmp(v, "transmit"))
            c->tag_ref = SC_TAG_TRANSMIT;
        else if (!strcmp(v, "bounce"))
            c->tag_ref = SC_TAG_BOUNCE;
        else {
            snprintf(why, n, "'%s' is not receive, transmit or bounce", v);
            return -1;
        }
        pc->have_tag = 1;
        return 0;
    }
    return UNKNOWN;
}

static int
set_refr(prepconf *pc, const char *key, const char *v, char *why, size_t n)
{
    sc_prep_refr_config *c = &pc->prep.refr;
    sc_refr_atmos *a = &c->atmos;
    double t;
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("model")) {
        if (!strcmp(v, "ray"))
            c->model = SC_PREP_REFR_RAY;
        else if (!strcmp(v, "formula"))
            c->model = SC_PREP_REFR_FORMULA;
        else {
            snprintf(why, n, "'%s' is not ray or formula", v);
            return -1;
        }
        return 0;
    }
    if (KEY("pressure_hpa")) return get_double(v, 100.0, 1200.0, &a->pressure_hpa, why, n);
    if (KEY("temperature_c")) {
        if (get_double(v, -90.0, 60.0, &t, why, n) < 0)
            return -1;
        a->temperature_k = t + 273.15;
        return 0;
    }
    if (KEY("rh_percent")) return get_double(v, 0.0, 100.0, &a->rh_percent, why, n);
    if (KEY("scale_height_m")) return get_double(v, 1000.0, 20000.0, &a->scale_height_m, why, n);
    if (KEY("earth_radius_m")) return get_double(v, 6.3e6, 6.4e6, &a->earth_radius_m, why, n);
    if (KEY("station_h_m")) {
        pc->have_station_h = 1;
        return get_double(v, -500.0, 9000.0, &a->station_h_m, why, n);
    }
    if (KEY("iono")) return get_bool(v, &c->iono, why, n);
    if (KEY("tec_tecu")) return get_double(v, 0.0, 1000.0, &c->tec_tecu, why, n);
    if (KEY("freq_ghz")) return get_scaled(v, 0.01, 1000.0, 1e9, &c->freq_hz, why, n);
    if (KEY("shell_km")) return get_scaled(v, 50.0, 2000.0, 1e3, &c->shell_h_m, why, n);
    return UNKNOWN;
}

static int
set_cutoff(sc_prep_cutoff_config *c, const char *key, const char *v, char *why, size_t n)
{
    if (KEY("enable")) return get_bool(v, &c->enable, why, n);
    if (KEY("min_el_deg")) return get_scaled(v, -90.0, 90.0, SC_DEG_RAD, &c->min_el_rad, why, n);
    if (KEY("solve_min_el_deg"))
        return get_scaled(v, -90.0, 90.0, SC_DEG_RAD, &c->solve_min_el_rad, why, n);
    return UNKNOWN;
}

/* the sections, one per step of lib/prep.c and [pipeline] */
static const char *const prep_sections[8] = {"pipeline", "unwrap", "noise", "outliers",
                                             "systematic", "timetag", "refraction", "cutoff"};

static int
known_section(const char *s)
{
    int i;
    for (i = 0; i < 8; i++)
        if (!strcmp(s, prep_sections[i]))
            return 1;
    return 0;
}

void
prepconf_floor_default(prepconf *pc, const double sigma[3])
{
    int k;
    for (k = 0; k < 3; k++)
        if (!pc->have_floor[k])
            pc->prep.outlier.sigma_floor[k] = SC_PREP_SIGMA_FLOOR_FRAC * sigma[k];
}

int
prepconf_set(prepconf *pc, const char *section, const char *key, const char *value,
             char *why, size_t n)
{
    char w[200] = "";
    int st = UNKNOWN;
    if (!strcmp(section, "pipeline") && KEY("iterations"))
        st = get_int(value, 1, 20, &pc->iterations, w, sizeof w);
    else if (!strcmp(section, "pipeline") && KEY("round_tol_sigma"))
        st = get_double(value, 0.0, 1.0, &pc->round_tol_sigma, w, sizeof w);
    else if (!strcmp(section, "pipeline") && KEY("first_round_min_el_deg")) {
        st = get_double(value, 0.0, 90.0, &pc->first_min_el_rad, w, sizeof w);
        pc->first_min_el_rad *= SC_DEG_RAD;
    }
    else if (!strcmp(section, "unwrap"))
        st = set_unwrap(&pc->prep.unwrap, key, value, w, sizeof w);
    else if (!strcmp(section, "noise"))
        st = set_noise(&pc->prep.noise, key, value, w, sizeof w);
    else if (!strcmp(section, "outliers"))
        st = set_outliers(pc, key, value, w, sizeof w);
    else if (!strcmp(section, "systematic"))
        st = set_syst(&pc->prep.syst, key, value, w, sizeof w);
    else if (!strcmp(section, "timetag"))
        st = set_time(pc, key, value, w, sizeof w);
    else if (!strcmp(section, "refraction"))
        st = set_refr(pc, key, value, w, sizeof w);
    else if (!strcmp(section, "cutoff"))
        st = set_cutoff(&pc->prep.cutoff, key, value, w, sizeof w);
    if (st == UNKNOWN)
        snprintf(why, n, "[%s] %s: unknown %s", section, key,
                 known_section(section) ? "key" : "section");
    else if (st < 0)
        snprintf(why, n, "[%s] %s: %s", section, key, w);
    return st < 0 ? -1 : 0;
}

/* the file: inipolicy's reading rules (the daemon's), prepconf_set's keys */
static int
key_fn(inipolicy *ip, void *user, int line, const char *section, const char *key,
       const char *value)
{
    char why[400];
    if (prepconf_set(user, section, key, value, why, sizeof why) < 0) {
        inipolicy_fail(ip, line, "%s", why);
        return -1;
    }
    return 0;
}

static int
load(FILE *f, const char *text, const char *name, prepconf *pc, char *err, size_t n)
{
    inipolicy ip;
    int st;
    memset(&ip, 0, sizeof ip);
    ip.name = name;
    ip.sections = prep_sections;
    ip.n_sections = 8;
    ip.key = key_fn;
    ip.user = pc;
    st = f ? inipolicy_parse_file(&ip, f) : inipolicy_parse_text(&ip, text);
    if (st < 0)
        snprintf(err, n, "%s", ip.err);
    inipolicy_fini(&ip);
    return st;
}

int
prepconf_load(const char *path, prepconf *pc, char *err, size_t n)
{
    FILE *f = fopen(path, "r");
    int st;
    if (!f) {
        snprintf(err, n, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    st = load(f, NULL, path, pc, err, n);
    fclose(f);
    return st;
}

int
prepconf_load_string(const char *text, const char *name, prepconf *pc, char *err, size_t n)
{
    return load(NULL, text, name, pc, err, n);
}
