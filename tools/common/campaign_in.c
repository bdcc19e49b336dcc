/* campaign_in.c - see campaign_in.h */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "campaign_in.h"
#include "cli.h"
#include "leapfile.h"
#include "models.h"
#include "selfcal/estimate.h"
#include "selfcal/refraction.h"
#include "selfcal/selfcal.h"

void
campin_opts_defaults(campin_opts *o)
{
    memset(o, 0, sizeof *o);
    o->m.gravity = MODELS_FIELD20;
    o->m.sun_moon = 1;
    o->m.light_time = 1;
    o->m.method = SC_PROP_RKF78;
    o->m.step_s = 5.0;
    o->m.sigma[0] = 5.0;
    o->m.sigma[1] = o->m.sigma[2] = 0.14;
    o->m.edit_k = 5.0;
    o->m.max_iter = 30;
    o->m.np_min_obs = 20000;
}

/* one flag of --radar after the site: ref, config=FILE */
static int
radar_flag(campin_radar *r, const char *tok)
{
    if (!strcmp(tok, "ref")) {
        r->ref = 1;
        return 0;
    }
    if (!strncmp(tok, "config=", 7) && tok[7] && strlen(tok + 7) < sizeof r->config) {
        strcpy(r->config, tok + 7);
        return 0;
    }
    return cli_usage_error("--radar: unknown flag '%s' (ref, config=FILE)", tok);
}

int
campin_add_radar(campin *c, const char *v)
{
    const char *eq = strchr(v, '=');
    char buf[1200], *tok, *save = NULL;
    campin_radar *r;
    int k = 0, j;
    if (c->n_radars >= SC_CAMP_MAX_RADARS)
        return cli_usage_error("--radar: at most %d radars", SC_CAMP_MAX_RADARS);
    if (!eq || eq == v || (size_t)(eq - v) >= CAMPIN_NAME_MAX || strlen(eq + 1) >= sizeof buf
        || memchr(v, '@', (size_t)(eq - v)))
        return cli_usage_error("--radar: expected NAME=LAT,LON,H[,ref][,config=FILE], got '%s'",
                               v);
    r = &c->radar[c->n_radars];
    memset(r, 0, sizeof *r);
    memcpy(r->name, v, (size_t)(eq - v));
    for (j = 0; j < c->n_radars; j++)
        if (!strcmp(c->radar[j].name, r->name))
            return cli_usage_error("--radar: '%s' given twice", r->name);
    strcpy(buf, eq + 1);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (k < 3) {
            if (cli_parse_double("--radar", tok, &r->geo[k++]) < 0)
                return -1;
        } else if (radar_flag(r, tok) < 0) {
            return -1;
        }
    }
    if (k < 3)
        return cli_usage_error("--radar: expected NAME=LAT,LON,H[,ref][,config=FILE], got '%s'",
                               v);
    if (fabs(r->geo[0]) > 90.0 || fabs(r->geo[1]) > 360.0 || r->geo[2] < -1000.0
        || r->geo[2] > 10000.0)
        return cli_usage_error("--radar %s: site out of range (lat [-90,90], lon [-360,360] "
                               "deg, h [-1000,10000] m)", r->name);
    c->n_radars++;
    return 0;
}

static int
exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* s[0 .. n-1] into out (of size cap) when it fits and names a file */
static int
prefix_exists(const char *s, size_t n, char *out, size_t cap)
{
    if (n == 0 || n >= cap)
        return 0;
    memcpy(out, s, n);
    out[n] = '\0';
    return exists(out);
}

static int
copy_name(char *out, const char *s, size_t n, const char *v)
{
    if (n >= CAMPIN_NAME_MAX || memchr(s, '@', n))
        return cli_usage_error("expected FILE[@RADAR[@SATELLITE]], got '%s'", v);
    memcpy(out, s, n);
    out[n] = '\0';
    return 0;
}

/* FILE[@RADAR[@SAT]]: an existing file's name is taken whole (a path may
 * hold '@'); else FILE@RADAR@SAT, else FILE@RADAR, whichever names an
 * existing file; else the whole (the reader says it cannot open it) */
int
campin_add_file(campin *c, const char *v)
{
    campin_file *f;
    const char *a, *b = NULL, *p;
    size_t len = strlen(v);
    if (c->n_files >= CAMPIN_MAX_FILES)
        return cli_usage_error("at most %d observation files", CAMPIN_MAX_FILES);
    f = &c->file[c->n_files];
    memset(f, 0, sizeof *f);
    if (len >= sizeof f->path)
        return cli_usage_error("file name too long: '%.40s...'", v);
    c->n_files++;
    strcpy(f->path, v);
    if (exists(v) || !(a = strrchr(v, '@')))
        return 0;
    for (p = a - 1; p > v; p--)
        if (*p == '@') {
            b = p;
            break;
        }
    if (b && prefix_exists(v, (size_t)(b - v), f->path, sizeof f->path))
        return copy_name(f->radar, b + 1, (size_t)(a - b - 1), v) < 0
               ? -1 : copy_name(f->sat, a + 1, strlen(a + 1), v);
    if (prefix_exists(v, (size_t)(a - v), f->path, sizeof f->path) || !b)
        return copy_name(f->radar, a + 1, strlen(a + 1), v);
    /* neither names a file: FILE@RADAR@SAT, the reader names FILE */
    memcpy(f->path, v, (size_t)(b - v));
    f->path[b - v] = '\0';
    return copy_name(f->radar, b + 1, (size_t)(a - b - 1), v) < 0
           ? -1 : copy_name(f->sat, a + 1, strlen(a + 1), v);
}

/* ---- reading and assigning ------------------------------------------- */

static int
read_files(campin *c, const char *prog)
{
    char msg[512];
    /* the data's dates decide the leap-second warning (below), not
     * today's */
    int i, st = leapfile_load(c->o.leap_path, 0, &c->lt, &c->use_lt, msg, sizeof msg);
    if (st == LEAPFILE_ERROR) {
        fprintf(stderr, "%s: %s\n", prog, msg);
        return -1;
    }
    if (msg[0])
        fprintf(stderr, "%s: warning: %s\n", prog, msg);
    for (i = 0; i < c->n_files; i++) {
        campin_file *f = &c->file[i];
        obsfile_data_init(&f->d);
        if (obsinput_read(prog, f->path, c->use_lt ? &c->lt : NULL, c->o.tdm_range, &f->d,
                          &f->info) < 0)
            return -1;
        if (f->d.n_leap_stale > 0)
            fprintf(stderr, "%s: %s: warning: %d time tags past the leap-second table's "
                    "validity: no new leap second assumed\n", prog, f->path,
                    f->d.n_leap_stale);
    }
    return 0;
}

/* the file's own site: '# station:' (a capture's digest becomes one) */
static int
file_site(const campin_file *f, double geo[3])
{
    const obsfile_meta *m = &f->d.meta;
    return obsfile_meta_number(m, "station", "lat_deg", &geo[0]) == 0 &&
           obsfile_meta_number(m, "station", "lon_deg", &geo[1]) == 0 &&
           obsfile_meta_number(m, "station", "h_m", &geo[2]) == 0 ? 0 : -1;
}

/* the radar name a file carries: '# radar:' or the TDM's radar participant */
static const char *
file_radar_name(const campin_file *f)
{
    const char *v = obsfile_meta_get(&f->d.meta, "radar");
    if (v && v[0])
        return v;
    v = obsfile_meta_get(&f->d.meta, "tdm_station");
    if (v && v[0])
        return v;
    return f->info.station[0] ? f->info.station : NULL;
}

static int
same_site(const double a[3], const double b[3])
{
    /* 1e-5 deg ~ 1 m; a file's station line is printed to 1e-9 deg */
    return fabs(a[0] - b[0]) < 1e-5 && fabs(a[1] - b[1]) < 1e-5 && fabs(a[2] - b[2]) < 1.0;
}

static int
find_radar(const campin *c, const char *name)
{
    int j;
    for (j = 0; name && j < c->n_radars; j++)
        if (!strcmp(c->radar[j].name, name))
            return j;
    return -1;
}

/* no --radar: each site of the files' '# station:' lines is a radar */
static int
radars_from_files(campin *c, const char *prog)
{
    int i, j;
    for (i = 0; i < c->n_files; i++) {
        campin_file *f = &c->file[i];
        const char *nm = f->radar[0] ? f->radar : file_radar_name(f);
        double geo[3];
        if (file_site(f, geo) < 0) {
            fprintf(stderr, "%s: %s: no radar: give --radar NAME=LAT,LON,H (the file has no "
                    "'# station: lat_deg=.. lon_deg=.. h_m=..' line)\n", prog, f->path);
            return -1;
        }
        for (j = 0; j < c->n_radars; j++)
            if (same_site(c->radar[j].geo, geo))
                break;
        if (j == c->n_radars) {
            campin_radar *r;
            if (c->n_radars >= SC_CAMP_MAX_RADARS) {
                fprintf(stderr, "%s: the files name more than %d sites\n", prog,
                        SC_CAMP_MAX_RADARS);
                return -1;
            }
            r = &c->radar[c->n_radars++];
            memset(r, 0, sizeof *r);
            memcpy(r->geo, geo, sizeof geo);
            if (nm && strlen(nm) < CAMPIN_NAME_MAX && find_radar(c, nm) < 0)
                strcpy(r->name, nm);
            else
                snprintf(r->name, sizeof r->name, "site%d", j + 1);
        }
        f->radar_ix = j;
    }
    return 0;
}

static int
assign_radar(campin *c, campin_file *f, const char *prog)
{
    const char *nm = f->radar[0] ? f->radar : file_radar_name(f);
    double geo[3];
    int j;
    f->radar_ix = find_radar(c, nm);
    if (f->radar_ix >= 0)
        return 0;
    if (f->radar[0]) {
        fprintf(stderr, "%s: %s: no --radar named '%s'\n", prog, f->path, f->radar);
        return -1;
    }
    if (c->n_radars == 1) {
        f->radar_ix = 0;
        return 0;
    }
    for (j = 0; file_site(f, geo) == 0 && j < c->n_radars; j++)
        if (same_site(c->radar[j].geo, geo)) {
            f->radar_ix = j;
            return 0;
        }
    fprintf(stderr, "%s: %s: which radar? give FILE@RADAR (neither its radar name nor its "
            "'# station:' line matches a --radar)\n", prog, f->path);
    return -1;
}

static int
assign_target(campin *c, campin_file *f, const char *prog)
{
    const char *nm = NULL, *v;
    int j;
    if (f->sat[0]) {
        nm = f->sat;
        f->sat_from = "command line";
    } else if ((v = obsfile_meta_get(&f->d.meta, "target")) && v[0]) {
        nm = v;
        f->sat_from = "'# target:' line";
    } else if ((v = obsfile_meta_get(&f->d.meta, "tdm_object")) && v[0] && strcmp(v, "UNKNOWN")) {
        nm = v;
        f->sat_from = "TDM participant";
    } else if (f->info.object[0] && strcmp(f->info.object, "UNKNOWN")) {
        nm = f->info.object;
        f->sat_from = "TDM participant";
    }
    if (!nm || strlen(nm) >= CAMPIN_NAME_MAX) {
        fprintf(stderr, "%s: %s: which satellite? give FILE@RADAR@SATELLITE, or a "
                "'# target: NAME' line (docs/obs-format.md) or a TDM object participant\n",
                prog, f->path);
        return -1;
    }
    for (j = 0; j < c->n_targets; j++)
        if (!strcmp(c->target[j], nm))
            break;
    if (j == c->n_targets) {
        if (c->n_targets >= CAMPIN_MAX_TARGETS) {
            fprintf(stderr, "%s: more than %d satellites\n", prog, CAMPIN_MAX_TARGETS);
            return -1;
        }
        strcpy(c->target[c->n_targets++], nm);
    }
    f->target_ix = j;
    return 0;
}

static int
assign(campin *c, const char *prog)
{
    int i, from_files = c->n_radars == 0;
    if (from_files && radars_from_files(c, prog) < 0)
        return -1;
    for (i = 0; i < c->n_files; i++)
        if ((!from_files && assign_radar(c, &c->file[i], prog) < 0)
            || assign_target(c, &c->file[i], prog) < 0)
            return -1;
    for (i = 0; i < c->n_radars; i++) {
        const campin_radar *r = &c->radar[i];
        if (sc_station_init(&c->radar[i].st, r->geo[0] * SC_DEG_RAD, r->geo[1] * SC_DEG_RAD,
                            r->geo[2], 0.0, 0.0) < 0) {
            fprintf(stderr, "%s: radar %s at latitude %.9g deg: at a pole the station frame's "
                    "azimuth is undefined (sc_station_init note 3)\n", prog, r->name, r->geo[0]);
            return -1;
        }
    }
    return 0;
}

/* ---- the preprocessing of each radar --------------------------------- */

/* selfcal-replay's setup_prep for radar r (passsetup_prep): its file
 * (or --config), then the command line's settings, the outlier floor
 * from --sigma, the site's height and latitude for the refraction */
static int
setup_prep(campin *c, campin_radar *r, const char *prog)
{
    return passsetup_prep(prog, &c->o.pp, r->config[0] ? r->config : c->o.pp.config,
                          c->o.m.sigma, r->geo, &r->pc);
}

/* one time-tag reference for the campaign: --tag, else the one the
 * configurations and TDM files agree on */
static int
settle_tag(campin *c, const char *prog)
{
    int i, tag = -1;
    const char *from = NULL;
    if (c->o.tag_given)
        return 0;
    for (i = 0; c->o.pp.prep && i < c->n_radars; i++)
        if (c->radar[i].pc.have_tag) {
            int t = (int)c->radar[i].pc.prep.time.tag_ref;
            if (tag >= 0 && t != tag)
                goto differ;
            tag = t;
            from = "configuration";
        }
    for (i = 0; i < c->n_files; i++)
        if (c->file[i].info.have_tag) {
            if (tag >= 0 && c->file[i].info.tag_ref != tag)
                goto differ;
            tag = c->file[i].info.tag_ref;
            from = c->file[i].path;
        }
    if (tag >= 0)
        c->o.m.tag = tag;
    return 0;
differ:
    fprintf(stderr, "%s: the files and configurations give different time-tag references "
            "(%s and others): give --tag\n", prog, from ? from : "?");
    return -1;
}

/* ---- the passes ------------------------------------------------------ */

static int
cut_passes(campin *c, const char *prog)
{
    int i, k, st;
    for (i = 0; i < c->n_files; i++) {
        campin_file *f = &c->file[i];
        sc_arc_span sp[CAMPIN_MAX_PASSES];
        f->arc_gap_s = c->o.arc_gap_s;
        if (!(f->arc_gap_s > 0.0) && sc_arc_gap_default(f->d.obs, (long)f->d.n, &f->arc_gap_s) < 0)
            f->arc_gap_s = SC_ARC_GAP_MIN_S;
        st = sc_arc_split(f->d.obs, (long)f->d.n, f->arc_gap_s, sp, CAMPIN_MAX_PASSES,
                          &f->n_arcs);
        if (st < 0 || c->n_passes + f->n_arcs > CAMPIN_MAX_PASSES) {
            fprintf(stderr, "%s: %s: %d passes at gaps > %g s: more than the %d one run "
                    "takes; split the campaign or give a longer --arc-gap\n", prog, f->path,
                    f->n_arcs, f->arc_gap_s, CAMPIN_MAX_PASSES);
            return -1;
        }
        for (k = 0; k < f->n_arcs; k++) {
            campin_pass *p = &c->pass[c->n_passes++];
            memset(p, 0, sizeof *p);
            p->file = i;
            p->arc = k;
            p->span = sp[k];
            p->cp = -1;
            if (obsfile_arc_unusable(f->d.obs, &sp[k], c->o.min_obs, c->o.min_arc_s,
                                     c->o.m.min_max_el_deg * SC_DEG_RAD, p->why, sizeof p->why))
                c->n_skipped++;
        }
    }
    return 0;
}

/* frames, force model and estimator of one pass, set up as
 * selfcal-replay's single-pass mode sets them up (passsetup.h) */
typedef struct {
    sc_iframe fr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_est_config ec;
    sc_pass_config pcfg;
    sc_pass_result pr;
    sc_refr_table tb;
} pass_setup;

static int
setup_pass(const campin *c, const campin_radar *r, const sc_obs *obs, int n, pass_setup *s)
{
    double half;
    passsetup_opts m = c->o.m;
    sc_epoch t0;
    int st;
    /* the Earth orientation at this pass's T0 (--eop) */
    if (c->o.eop.path &&
        (sc_pass_frame_span(obs, n, &t0, &half) < 0 ||
         eopopt_at((eopopt *)&c->o.eop, c->prog, c->use_lt ? &c->lt : NULL, t0, &m.dut1_s,
                   &m.pole_arcsec[0], &m.pole_arcsec[1]) < 0))
        return SC_EDOMAIN;
    st = passsetup_models(&m, c->use_lt ? &c->lt : NULL, obs, n, &s->fr, &s->field, &s->fm,
                          &half);
    if (st < 0)
        return st;
    /* the tag reference settled over the campaign (settle_tag) is in c->o.m */
    passsetup_estimator(&c->o.m, &s->fm, c->o.pp.prep ? &r->pc : NULL, &s->ec, &s->pcfg);
    return SC_OK;
}

/* the bending and delay (measured minus true) the refraction step took
 * off one point, at the apparent elevation el - E0 and range R - R0 it
 * was computed at (prep.c's refr_effects); the corrected point gives
 * them back by a fixed point (d bending / d el < 0.05) */
static int
refr_effects(const sc_prep_refr_config *rc, const sc_refr_table *tb, double zhd, double zwd,
             const sc_obs *o, double out[2])
{
    double bend = 0.0, delay = 0.0;
    int it, st;
    for (it = 0; it < 4; it++) {
        double e = o->el_rad + bend - rc->el_bias_rad, r = o->range_m + delay - rc->range_bias_m;
        double eg, rg;
        if (!(e >= SC_REFR_MIN_EL_RAD && e <= 0.5 * SC_PI))
            return SC_EDOMAIN;
        if (rc->model == SC_PREP_REFR_RAY) {
            if ((st = sc_refr_correct_ray(tb, e, r, &eg, &rg)) < 0)
                return st;
            bend = e - eg;
            delay = r - rg;
        } else {
            double h = rc->atmos.station_h_m < 0.0 ? 0.0 : rc->atmos.station_h_m;
            if ((st = sc_refr_p834_bending(e, h, &bend)) < 0)
                return st;
            delay = zhd * sc_refr_chao_dry(e - bend) + zwd * sc_refr_chao_wet(e - bend);
        }
    }
    out[0] = delay;
    out[1] = bend;
    return SC_OK;
}

/* the refraction of every point (NULL when the step was off); the
 * ionospheric delay is not in it (KR is the troposphere's scale) */
static int
pass_refraction(const pass_setup *s, campin_pass *p, sc_refr_table *tb)
{
    sc_prep_config pc;
    double zhd = 0.0, zwd = 0.0, e;
    int i;
    if (!s->pcfg.prep_enable || !s->pcfg.prep.refr.enable)
        return 0;
    sc_pass_round_config(&s->pcfg, s->pr.rounds > 0 ? s->pr.rounds - 1 : 0,
                         s->pr.prep_el_bias_rad, s->pr.prep_range_bias_m, &pc);
    if (pc.refr.model == SC_PREP_REFR_RAY) {
        if (sc_refr_table_init(&pc.refr.atmos, tb) < 0)
            return -1;
    } else if (sc_refr_vapour(pc.refr.atmos.pressure_hpa, pc.refr.atmos.temperature_k,
                              pc.refr.atmos.rh_percent, &e) < 0 ||
               sc_refr_saastamoinen(pc.refr.atmos.pressure_hpa, pc.refr.atmos.temperature_k, e,
                                    pc.refr.atmos.lat_rad, pc.refr.atmos.station_h_m, &zhd,
                                    &zwd) < 0) {
        return -1;
    }
    if (!(p->refr = calloc((size_t)p->n, sizeof *p->refr)) ||
        !(p->refr_de = calloc((size_t)p->n, sizeof *p->refr_de)))
        return -1;
    for (i = 0; i < p->n; i++) {
        /* the derivatives by central differences in the elevation (2e-4
         * rad: the table's interpolation error, 1e-9 rad, is 5e-6 of it),
         * of whichever model removed it */
        const double h = 2e-4;
        sc_obs lo = p->obs[i], hi = p->obs[i];
        double a[2], b[2];
        lo.el_rad -= h;
        hi.el_rad += h;
        if (refr_effects(&pc.refr, tb, zhd, zwd, &p->obs[i], p->refr[i]) < 0)
            p->refr[i][0] = p->refr[i][1] = 0.0;   /* out of the model's range */
        if (refr_effects(&pc.refr, tb, zhd, zwd, &lo, a) == 0 &&
            refr_effects(&pc.refr, tb, zhd, zwd, &hi, b) == 0) {
            p->refr_de[i][0] = (b[0] - a[0]) / (2 * h);
            p->refr_de[i][1] = (b[1] - a[1]) / (2 * h);
        }
    }
    return 0;
}

/* usable points of the pass's data and their span */
static int
usable(const campin_pass *p, double *span_s)
{
    int i, n = 0, first = -1, last = -1;
    for (i = 0; i < p->n; i++)
        if ((p->obs[i].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            != (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) {
            n++;
            if (first < 0)
                first = i;
            last = i;
        }
    *span_s = n ? sc_time_diff(p->obs[last].t, p->obs[first].t) : 0.0;
    return n;
}

/* the pass data from the recipe's result: the points the last solve saw
 * (normal points or the preprocessed samples) and their sigmas (the
 * solve's: sigma / sqrt(nominal samples per point) for normal points) */
static int
take_result(const campin *c, pass_setup *s, campin_pass *p)
{
    double sr = s->ec.sigma_range_m, sa = s->ec.sigma_az_rad, se = s->ec.sigma_el_rad, span;
    int i, nu;
    p->n = s->pr.n_solved;
    p->obs = malloc((size_t)p->n * sizeof *p->obs);
    p->sigma = malloc((size_t)p->n * sizeof *p->sigma);
    if (!p->obs || !p->sigma)
        return -1;
    memcpy(p->obs, s->pr.solved, (size_t)p->n * sizeof *p->obs);
    if (s->pr.n_np > 0) {
        sr /= sqrt((double)(s->pr.np_nominal[0] > 0 ? s->pr.np_nominal[0] : 1));
        sa /= sqrt((double)(s->pr.np_nominal[1] > 0 ? s->pr.np_nominal[1] : 1));
        se /= sqrt((double)(s->pr.np_nominal[1] > 0 ? s->pr.np_nominal[1] : 1));
    }
    for (i = 0; i < p->n; i++) {
        p->sigma[i][0] = sr;
        p->sigma[i][1] = sa;
        p->sigma[i][2] = se;
    }
    if (pass_refraction(s, p, &s->tb) < 0)
        return -1;
    nu = usable(p, &span);
    if (nu < c->o.min_obs || span < c->o.min_arc_s)
        snprintf(p->why, sizeof p->why, "after the preprocessing %d usable points over %.0f s "
                 "(the campaign needs %d over %.0f s)", nu, span, c->o.min_obs, c->o.min_arc_s);
    return 0;
}

static const char *
stage_text(sc_pass_stage st)
{
    switch (st) {
    case SC_PASS_STAGE_PREP: return "preprocessing";
    case SC_PASS_STAGE_NPOINT: return "normal points";
    case SC_PASS_STAGE_SOLVE: return "single-pass solve";
    default: return "set-up";
    }
}

/* one pass through sc_pass_solve; a failure leaves it out with the reason */
static int
solve_pass(campin *c, campin_pass *p, pass_setup *s, const char *prog)
{
    const campin_file *f = &c->file[p->file];
    const campin_radar *r = &c->radar[f->radar_ix];
    const sc_obs *obs = f->d.obs + p->span.first;
    int n = (int)p->span.n, st, k;
    size_t size;
    void *work;
    p->n_samples = n;
    if ((st = setup_pass(c, r, obs, n, s)) < 0) {
        fprintf(stderr, "%s: %s: pass %d: model set-up failed: %s\n", prog, f->path, p->arc + 1,
                sc_strerror(st));
        return -1;
    }
    size = sc_pass_work_size(&s->pcfg, &s->ec, obs, n);
    if (!size || !(work = malloc(size))) {
        fprintf(stderr, "%s: %s\n", prog, size ? "out of memory" : "observations out of order");
        return -1;
    }
    p->status = sc_pass_solve(&s->pcfg, &s->ec, &r->st, &s->fr, obs, n, work, size, &s->pr);
    p->stage = s->pr.stage;
    p->rounds = s->pr.rounds;
    p->n_np = s->pr.n_np;
    p->e0_rad = s->pr.prep_el_bias_rad;
    p->r0_m = s->pr.prep_range_bias_m;
    for (k = 0; k < 3; k++) {
        p->bias[k] = s->pr.est.bias[k];
        p->bias_sigma[k] = s->pr.est.sigma[6 + k];
    }
    if (p->status < 0) {
        snprintf(p->why, sizeof p->why, "%s failed: %s (%s)", stage_text(p->stage),
                 s->pr.why && s->pr.why[0] ? s->pr.why : sc_strerror(p->status),
                 sc_strerror(p->status));
        c->n_failed++;
    } else if (take_result(c, s, p) < 0) {
        free(work);
        fprintf(stderr, "%s: out of memory\n", prog);
        return -1;
    } else if (p->why[0]) {
        c->n_failed++;
    }
    free(work);
    return 0;
}

/* the used passes in time order of their first tag (the campaign wants
 * them sorted within a target; one order for all is simplest to read) */
static void
collect(campin *c)
{
    int i, j;
    c->n_cp = 0;
    for (i = 0; i < c->n_passes; i++) {
        campin_pass *p = &c->pass[i];
        if (p->why[0] || !p->obs)
            continue;
        for (j = c->n_cp; j > 0 && sc_time_diff(c->pass[c->cp_pass[j - 1]].span.t_start,
                                                 p->span.t_start) > 0.0; j--)
            c->cp_pass[j] = c->cp_pass[j - 1];
        c->cp_pass[j] = i;
        c->n_cp++;
    }
    for (j = 0; j < c->n_cp; j++) {
        campin_pass *p = &c->pass[c->cp_pass[j]];
        const campin_file *f = &c->file[p->file];
        sc_camp_pass *q = &c->cp[j];
        p->used = 1;
        p->cp = j;
        q->target = f->target_ix;
        q->radar = f->radar_ix;
        q->obs = p->obs;
        q->n = p->n;
        q->sigma = (const double (*)[3])p->sigma;
        q->refr = (const double (*)[2])p->refr;
        q->refr_de = (const double (*)[2])p->refr_de;
        q->e0_prep = p->e0_rad;
        c->radar[f->radar_ix].n_passes++;
    }
}

int
campin_load(campin *c, const char *prog)
{
    pass_setup *s;
    int i, ex;
    c->prog = prog;
    if (eopopt_load(&c->o.eop, prog) < 0)
        return 1;
    if (read_files(c, prog) < 0 || assign(c, prog) < 0)
        return 1;
    for (i = 0; c->o.pp.prep && i < c->n_radars; i++)
        if ((ex = setup_prep(c, &c->radar[i], prog)) != 0)
            return ex;
    if (settle_tag(c, prog) < 0 || cut_passes(c, prog) < 0)
        return 1;
    if (!(s = malloc(sizeof *s)))
        return 6;
    for (i = 0; i < c->n_passes; i++) {
        if (!c->pass[i].why[0] && solve_pass(c, &c->pass[i], s, prog) < 0) {
            free(s);
            return 6;
        }
        if (c->progress)
            c->progress(i + 1, c->n_passes);
    }
    free(s);
    collect(c);
    return c->n_cp == 0 ? 5 : 0;   /* the caller lists the passes, then says so */
}

void
campin_print_passes(const campin *c, FILE *out)
{
    int i, k;
    for (i = 0; i < c->n_files; i++) {
        const campin_file *f = &c->file[i];
        fprintf(out, "%s: %d pass%s (gaps > %g s), satellite %s (%s), radar %s\n", f->path,
                f->n_arcs, f->n_arcs == 1 ? "" : "es", f->arc_gap_s, c->target[f->target_ix],
                f->sat_from, c->radar[f->radar_ix].name);
        for (k = 0; k < c->n_passes; k++) {
            const campin_pass *p = &c->pass[k];
            char t[200];
            if (p->file != i)
                continue;
            obsfile_arc_text(c->use_lt ? &c->lt : NULL, &p->span, t, sizeof t);
            if (p->used)
                fprintf(out, "  pass %d: %s: used, %d %s; single pass R0 %+.3f m A0 %+.4f E0 "
                        "%+.4f mrad, %d round%s\n", p->arc + 1, t, p->n,
                        p->n_np ? "normal points" : "points", p->bias[0], p->bias[1] * 1e3,
                        p->bias[2] * 1e3, p->rounds, p->rounds == 1 ? "" : "s");
            else
                fprintf(out, "  pass %d: %s: left out, %s\n", p->arc + 1, t, p->why);
        }
    }
}

int
campin_eop(void *ctx, sc_epoch t, double *dut1_s, double *xp_rad, double *yp_rad)
{
    campin *c = ctx;
    double xp, yp;
    if (eopopt_at(&c->o.eop, c->prog, c->use_lt ? &c->lt : NULL, t, dut1_s, &xp, &yp) < 0)
        return SC_EDOMAIN;
    *xp_rad = xp * SC_ARCSEC_RAD;
    *yp_rad = yp * SC_ARCSEC_RAD;
    return SC_OK;
}

void
campin_known_model(const campin *c, int r, sc_prep_pointing *m)
{
    memset(m, 0, sizeof *m);
    if (c->o.pp.prep && c->radar[r].pc.prep.syst.enable)
        *m = c->radar[r].pc.prep.syst.model;
}

void
campin_free(campin *c)
{
    int i;
    eopopt_free(&c->o.eop);
    for (i = 0; i < c->n_files; i++)
        obsfile_free(&c->file[i].d);
    for (i = 0; i < c->n_passes; i++) {
        free(c->pass[i].obs);
        free(c->pass[i].sigma);
        free(c->pass[i].refr);
        free(c->pass[i].refr_de);
        c->pass[i].obs = NULL;
        c->pass[i].sigma = NULL;
        c->pass[i].refr = NULL;
        c->pass[i].refr_de = NULL;
    }
}

int
campin_model_config(const campin_opts *o, const sc_leap_table *lt, sc_camp_eop_fn eop,
                    void *eop_ctx, sc_epoch t0, int stm_degree, sc_iframe *tfr,
                    sc_gravity_field *field, sc_force_model *fm, sc_camp_config *g)
{
    int st;
    sc_camp_defaults(g);
    g->lt = lt;
    g->eop = eop;
    g->eop_ctx = eop_ctx;
    g->frame_model = (int)models_frame_models[o->m.frame_model];
    if (o->m.gravity != MODELS_TWO_BODY) {
        double dut1 = 0.0, xp = 0.0, yp = 0.0;
        if (eop && eop(eop_ctx, t0, &dut1, &xp, &yp) < 0)
            return SC_EDOMAIN;
        st = sc_iframe_init(tfr, lt, t0, dut1, xp, yp, models_frame_models[o->m.frame_model],
                            -7200.0, 7200.0);
        if (st < 0 || (st = models_force_setup(o->m.gravity, o->m.sun_moon, tfr, field, fm,
                                               -7200.0, 7200.0)) < 0)
            return st;
        if (o->m.drag_b > 0.0) {
            fm->drag = 1;
            fm->drag_b_m2_kg = o->m.drag_b;
        }
        /* the STM's gradient truncated as selfcald's (design.md 6) */
        fm->grad_nmax = stm_degree >= 0 ? stm_degree : 12;
        g->force = fm;
        g->prop.method = (sc_prop_method)o->m.method;
    } else {
        g->force = NULL;
        g->prop.method = SC_PROP_TWO_BODY;
    }
    g->prop.gm_m3_s2 = models_gm(o->m.gravity);
    g->prop.step_s = o->m.step_s;
    g->obs.light_time = o->m.light_time;
    g->edit_k = o->m.edit_k;
    return SC_OK;
}
