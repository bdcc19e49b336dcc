/* replay_multi.c - see replay_multi.h */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "csvmap.h"
#include "eopopt.h"
#include "jsonw.h"
#include "leapfile.h"
#include "models.h"
#include "obsfile.h"
#include "replay_multi.h"
#include "report.h"
#include "selfcal/multiarc.h"
#include "selfcal/passdet.h"
#include "selfcal/selfcal.h"

#define PROG "selfcal-replay"
#define MAX_FILES SC_MA_MAX_TRACKS
#define NAME_MAX_LEN 32
#define NODES 8192
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2, EX_NOCONV = 3, EX_ILLPOSED = 4,
       EX_NODATA = 5, EX_INTERNAL = 6 };

typedef struct {
    char name[NAME_MAX_LEN];
    double geo[3];
    int ref, dt;
    sc_station st;
} mr_radar;

typedef struct {
    char path[1024];
    char radar[NAME_MAX_LEN], sat[NAME_MAX_LEN];
    int radar_ix;
    obsfile_data d;
    double arc_gap_s;             /* the threshold its arcs were split at */
    int n_arcs;                   /* arcs (passes) found in it */
} mr_file;

/* one pass of one file: a track of the problem unless skipped */
typedef struct {
    int file;
    sc_arc_span span;
    int arc_ix;                   /* -1 when skipped */
    char skip[120];               /* why not used, "" */
} mr_track;

typedef struct {
    int linked, quiet;
    int n_radars, n_files, n_arcs, n_tracks;
    mr_radar radar[SC_MA_MAX_RADARS];
    mr_file file[MAX_FILES];
    mr_track track[SC_MA_MAX_TRACKS];
    double arc_gap_s;             /* --arc-gap, 0: sc_arc_gap_default */
    int gravity, sun_moon, light_time;
    double sigma[3], pole_arcsec[2], dut1_s;
    eopopt eop;                   /* --eop; --polar-motion, --dut1 override */
    const char *json_path, *leap_path;
    int have_map;                 /* --csv-map: files read through map */
    csvmap map;
    sc_leap_table lt;
    int use_lt;
    sc_iframe fr[SC_MA_MAX_ARCS];
    sc_force_model fm[SC_MA_MAX_ARCS];
    sc_gravity_field field;
    sc_ma_problem pb;
    sc_ma_work ws;
    sc_ma_result res;
    int status;
} mr_run;

int
replay_multi_wanted(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; i++)
        if (!strncmp(argv[i], "--mode", 6) || !strncmp(argv[i], "--obs", 5))
            return 1;
    return 0;
}

/* NAME=LAT,LON,H[,ref][,dt] */
static int
parse_radar(mr_run *m, const char *v)
{
    const char *eq = strchr(v, '=');
    char buf[128], *tok, *save = NULL;
    mr_radar *r;
    int k = 0;
    if (m->n_radars >= SC_MA_MAX_RADARS)
        return cli_usage_error("--radar: at most %d radars", SC_MA_MAX_RADARS);
    if (!eq || eq == v || (size_t)(eq - v) >= NAME_MAX_LEN || strlen(eq + 1) >= sizeof(buf))
        return cli_usage_error("--radar: expected NAME=LAT,LON,H[,ref][,dt], got '%s'", v);
    r = &m->radar[m->n_radars];
    memset(r, 0, sizeof(*r));
    memcpy(r->name, v, (size_t)(eq - v));
    strcpy(buf, eq + 1);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (k < 3) {
            if (cli_parse_double("--radar", tok, &r->geo[k++]) < 0)
                return -1;
        } else if (!strcmp(tok, "ref")) {
            r->ref = 1;
        } else if (!strcmp(tok, "dt")) {
            r->dt = 1;
        } else {
            return cli_usage_error("--radar: unknown flag '%s' (ref, dt)", tok);
        }
    }
    if (k < 3 || fabs(r->geo[0]) > 90.0)
        return cli_usage_error("--radar: expected NAME=LAT,LON,H[,ref][,dt], got '%s'", v);
    m->n_radars++;
    return 0;
}

/* FILE@RADAR@SAT */
static int
parse_obs(mr_run *m, const char *v)
{
    const char *a = strrchr(v, '@'), *b;
    mr_file *f;
    if (m->n_files >= MAX_FILES)
        return cli_usage_error("--obs: at most %d files", MAX_FILES);
    b = a ? a - 1 : NULL;
    while (b && b > v && *b != '@')
        b--;
    if (!a || !b || b <= v || *b != '@' || a - b - 1 >= NAME_MAX_LEN || strlen(a + 1) >= NAME_MAX_LEN
        || a == b + 1 || !a[1] || (size_t)(b - v) >= sizeof(f->path))
        return cli_usage_error("--obs: expected FILE@RADAR@SATELLITE, got '%s'", v);
    f = &m->file[m->n_files++];
    memset(f, 0, sizeof(*f));
    memcpy(f->path, v, (size_t)(b - v));
    memcpy(f->radar, b + 1, (size_t)(a - b - 1));
    strcpy(f->sat, a + 1);
    return 0;
}

static int
parse_args(mr_run *m, int argc, char **argv)
{
    int i, k;
    memset(m, 0, sizeof(*m));
    m->gravity = MODELS_FIELD20;
    m->sun_moon = 1;
    m->light_time = 1;
    m->sigma[0] = 5.0;
    m->sigma[1] = m->sigma[2] = 0.14;
    m->linked = -1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int st = 0;
        if (!strcmp(a, "--no-sun-moon")) { m->sun_moon = 0; continue; }
        if (!strcmp(a, "--no-light-time")) { m->light_time = 0; continue; }
        if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) { m->quiet = 1; continue; }
        if (!v)
            return cli_usage_error("option '%s' needs a value (or is unknown)", a);
        i++;
        if (!strcmp(a, "--mode")) {
            static const char *const modes[] = {"indep", "linked"};
            st = cli_parse_choice(a, v, modes, 2, &k);
            m->linked = k;
        } else if (!strcmp(a, "--radar")) st = parse_radar(m, v);
        else if (!strcmp(a, "--obs")) st = parse_obs(m, v);
        else if (!strcmp(a, "--gravity"))
            st = cli_parse_choice(a, v, models_gravity_names, MODELS_N_GRAVITY, &m->gravity);
        else if (!strcmp(a, "--sigma")) st = cli_parse_list(a, v, 3, 3, m->sigma, "R_M,A_MRAD,E_MRAD");
        else if (!strcmp(a, "--polar-motion")) {
            st = cli_parse_list(a, v, 2, 2, m->pole_arcsec, "XP_ARCSEC,YP_ARCSEC");
            if (st >= 0)   /* the count of values read */
                st = cli_check_range(a, fabs(m->pole_arcsec[0]) > fabs(m->pole_arcsec[1])
                                            ? fabs(m->pole_arcsec[0]) : fabs(m->pole_arcsec[1]),
                                     0.0, 10.0, "pole coordinates must be within 10 arcsec");
            m->eop.pole_given = 1;
            memcpy(m->eop.pole_arcsec, m->pole_arcsec, sizeof m->pole_arcsec);
        }
        else if (!strcmp(a, "--dut1")) {
            st = cli_parse_double(a, v, &m->dut1_s);
            if (st == 0)   /* as selfcal-replay and selfcal-sim */
                st = cli_check_range(a, m->dut1_s, -1.0, 1.0, "UT1 - UTC must be within 1 s");
            m->eop.dut1_given = 1;
            m->eop.dut1_s = m->dut1_s;
        }
        else if (!strcmp(a, "--eop")) m->eop.path = v;
        else if (!strcmp(a, "--json")) m->json_path = v;
        else if (!strcmp(a, "--leap-seconds")) m->leap_path = v;
        else if (!strcmp(a, "--csv-map")) {
            char err[OBSFILE_MSG_MAX];
            st = csvmap_load(&m->map, v, err, sizeof err) < 0
                 ? cli_usage_error("--csv-map: %s", err) : 0;
            m->have_map = st == 0;
        }
        else if (!strcmp(a, "--arc-gap")) {
            st = cli_parse_double(a, v, &m->arc_gap_s);
            if (st == 0 && (!(m->arc_gap_s > 0.0) || !isfinite(m->arc_gap_s)))
                st = cli_usage_error("%s: expected a gap > 0 s, got '%s'", a, v);
        }
        else st = cli_usage_error("unknown option '%s' in the multi-arc mode", a);
        if (st < 0)
            return -1;
    }
    if (m->linked < 0)
        return cli_usage_error("--mode linked|indep is required with --obs");
    if (m->n_files < 1 || m->n_radars < 1)
        return cli_usage_error("give at least one --radar and one --obs FILE@RADAR@SAT");
    if (m->gravity == MODELS_TWO_BODY)
        return cli_usage_error("the multi-arc mode needs a numerical model (not two-body)");
    if (!(m->sigma[0] > 0 && m->sigma[1] > 0 && m->sigma[2] > 0))
        return cli_usage_error("--sigma: every sigma must be > 0");
    return 0;
}

/* files -> radars */
static int
assign(mr_run *m)
{
    int i, j;
    for (i = 0; i < m->n_files; i++) {
        mr_file *f = &m->file[i];
        f->radar_ix = -1;
        for (j = 0; j < m->n_radars; j++)
            if (!strcmp(f->radar, m->radar[j].name))
                f->radar_ix = j;
        if (f->radar_ix < 0) {
            fprintf(stderr, PROG ": --obs %s: no --radar named '%s'\n", f->path, f->radar);
            return -1;
        }
    }
    return 0;
}

/*
 * Each file split into its passes at gaps (sc_arc_split): every pass is a
 * track; tracks too short for the estimator are listed and skipped.  The
 * tracks' arcs: one per satellite (linked: all its passes, from every
 * file, linked through the dynamics) or one per pass (indep).
 */
static int
split_tracks(mr_run *m)
{
    sc_ma_problem dflt;
    int i, j, k, st;
    sc_ma_defaults(&dflt);
    for (i = 0; i < m->n_files; i++) {
        mr_file *f = &m->file[i];
        sc_arc_span sp[SC_MA_MAX_TRACKS];
        f->arc_gap_s = m->arc_gap_s;
        if (!(f->arc_gap_s > 0.0) && sc_arc_gap_default(f->d.obs, (long)f->d.n, &f->arc_gap_s) < 0)
            f->arc_gap_s = SC_ARC_GAP_MIN_S;
        st = sc_arc_split(f->d.obs, (long)f->d.n, f->arc_gap_s, sp, SC_MA_MAX_TRACKS, &f->n_arcs);
        if (st < 0 || m->n_tracks + f->n_arcs > SC_MA_MAX_TRACKS) {
            fprintf(stderr, PROG ": %s: %d arcs at gaps > %g s: more than the %d tracks one "
                    "run takes; split the file or give a longer --arc-gap\n", f->path,
                    f->n_arcs, f->arc_gap_s, SC_MA_MAX_TRACKS);
            return -1;
        }
        for (k = 0; k < f->n_arcs; k++) {
            mr_track *t = &m->track[m->n_tracks++];
            memset(t, 0, sizeof(*t));
            t->file = i;
            t->span = sp[k];
            t->arc_ix = -1;
            /* a low pass is no reason to skip a track: linked, it is what
             * separates A0 from the orbit */
            obsfile_arc_unusable(f->d.obs, &sp[k], dflt.min_obs, dflt.min_arc_s, 0.0, t->skip,
                                 sizeof t->skip);
        }
    }
    for (i = 0; i < m->n_tracks; i++) {
        mr_track *t = &m->track[i];
        if (t->skip[0])
            continue;
        for (j = 0; m->linked && j < i; j++)
            if (m->track[j].arc_ix >= 0 &&
                !strcmp(m->file[m->track[j].file].sat, m->file[t->file].sat))
                t->arc_ix = m->track[j].arc_ix;
        if (t->arc_ix < 0) {
            if (m->n_arcs >= SC_MA_MAX_ARCS) {
                fprintf(stderr, PROG ": more than %d arcs (indep: one per pass)\n",
                        SC_MA_MAX_ARCS);
                return -1;
            }
            t->arc_ix = m->n_arcs++;
        }
    }
    return 0;
}

/* files of several passes: "FILE: 2 arcs found (gaps > 60 s): ..." on stderr */
static void
print_tracks(const mr_run *m)
{
    int i, k;
    for (i = 0; i < m->n_files; i++) {
        const mr_file *f = &m->file[i];
        int skipped = 0;
        for (k = 0; k < m->n_tracks; k++)
            skipped += m->track[k].file == i && m->track[k].skip[0];
        if (f->n_arcs < 2 && !skipped)
            continue;
        fprintf(stderr, PROG ": %s: %d arc%s found (gaps > %g s), %d used as tracks of "
                "satellite %s:\n", f->path, f->n_arcs, f->n_arcs == 1 ? "" : "s",
                f->arc_gap_s, f->n_arcs - skipped, f->sat);
        for (k = 0; k < m->n_tracks; k++) {
            const mr_track *t = &m->track[k];
            char txt[200];
            if (t->file != i)
                continue;
            obsfile_arc_text(m->use_lt ? &m->lt : NULL, &t->span, txt, sizeof txt);
            fprintf(stderr, "  track %d: %s%s%s\n", k + 1, txt,
                    t->skip[0] ? ": skipped, " : "", t->skip);
        }
    }
}

static int
read_files(mr_run *m)
{
    char msg[512];
    int i;
    /* the data's dates decide the leap-second warning, not today's */
    if (leapfile_load(m->leap_path, 0, &m->lt, &m->use_lt, msg, sizeof(msg)) ==
        LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return -1;
    }
    for (i = 0; i < m->n_files; i++) {
        obsfile_error err;
        if ((m->have_map ? csvmap_read(&m->map, m->file[i].path, m->use_lt ? &m->lt : NULL,
                                       &m->file[i].d, &err)
                         : obsfile_read(m->file[i].path, m->use_lt ? &m->lt : NULL,
                                        &m->file[i].d, &err)) < 0) {
            fprintf(stderr, PROG ": %s\n", err.msg);
            return -1;
        }
        if (m->file[i].d.n_leap_stale > 0)
            fprintf(stderr, PROG ": %s: warning: %d time tags past the leap-second table's "
                    "validity: no new leap second assumed\n", m->file[i].path,
                    m->file[i].d.n_leap_stale);
    }
    return 0;
}

/* an arc's frame at mid-pass of its first track, spanning all its tracks */
static int
setup_arc(mr_run *m, int a)
{
    const sc_arc_span *first = NULL;
    sc_epoch t0;
    double lo = 0, hi = 0;
    int i, st;
    for (i = 0; i < m->n_tracks && !first; i++)
        if (m->track[i].arc_ix == a)
            first = &m->track[i].span;
    t0 = sc_time_add(first->t_start, 0.5 * first->duration_s);
    for (i = 0; i < m->n_tracks; i++) {
        const sc_arc_span *sp = &m->track[i].span;
        if (m->track[i].arc_ix != a)
            continue;
        lo = fmin(lo, sc_time_diff(sp->t_start, t0));
        hi = fmax(hi, sc_time_diff(sp->t_end, t0));
    }
    {
        /* the Earth orientation at the arc's T0 (--eop, or the fixed values) */
        double dut1, xp, yp;
        if (eopopt_at(&m->eop, PROG, m->use_lt ? &m->lt : NULL, t0, &dut1, &xp, &yp) < 0)
            return SC_EDOMAIN;
        st = sc_iframe_init(&m->fr[a], m->use_lt ? &m->lt : NULL, t0, dut1, xp * SC_ARCSEC_RAD,
                            yp * SC_ARCSEC_RAD, SC_IFRAME_ERFA, lo - 60.0, hi + 60.0);
    }
    if (st < 0)
        return st;
    return models_force_setup(m->gravity, m->sun_moon, &m->fr[a], &m->field, &m->fm[a],
                              lo - 60.0, hi + 60.0);
}

static int
build_problem(mr_run *m)
{
    sc_ma_problem *pb = &m->pb;
    int i, k, st;
    sc_ma_defaults(pb);
    pb->obs.light_time = m->light_time;
    for (i = 0; i < m->n_arcs; i++) {
        if ((st = setup_arc(m, i)) < 0 || (st = sc_ma_add_arc(pb, &m->fr[i], &m->fm[i])) < 0)
            return st;
    }
    for (i = 0; i < m->n_radars; i++) {
        mr_radar *r = &m->radar[i];
        if ((st = sc_station_init(&r->st, r->geo[0] * SC_DEG_RAD, r->geo[1] * SC_DEG_RAD,
                                  r->geo[2], 0.0, 0.0)) < 0 ||
            (st = sc_ma_add_radar(pb, &r->st)) < 0)
            return st;
        pb->radar[st].fixed = r->ref;
        pb->radar[st].estimate_dt = r->dt;
        for (k = 0; k < 3; k++)
            pb->radar[st].sigma[k] = m->sigma[k] * (k ? 1e-3 : 1.0);
    }
    for (i = 0; i < m->n_tracks; i++) {
        const mr_track *t = &m->track[i];
        const mr_file *f = &m->file[t->file];
        if (t->arc_ix < 0)
            continue;
        if ((st = sc_ma_add_track(pb, t->arc_ix, f->radar_ix, f->d.obs + t->span.first,
                                  (int)t->span.n)) < 0)
            return st;
    }
    return SC_OK;
}

int
replay_exit_code(int st)
{
    switch (st) {
    case SC_OK: return EX_OK;
    case SC_ENOCONV: return EX_NOCONV;
    case SC_ESINGULAR: return EX_ILLPOSED;
    case SC_ENODATA: return EX_NODATA;
    case SC_EINVAL: return EX_DATA;
    default: return EX_INTERNAL;
    }
}

static void
print_summary(const mr_run *m)
{
    static char diag[4096];
    const sc_ma_result *r = &m->res;
    int i;
    printf("%s mode: %d files, %d tracks, %d arcs, %d radars; %s after %d iterations (%s)\n",
           m->linked ? "linked" : "independent-arc", m->n_files, m->pb.n_tracks, m->n_arcs,
           m->n_radars,
           r->converged ? "converged" : "NOT converged", r->iterations,
           r->why && r->why[0] ? r->why : sc_strerror(m->status));
    for (i = 0; i < m->n_radars; i++)
        printf("  radar %-8s R0 %+12.4f m +- %.4f   A0 %+10.6f mrad +- %.6f   "
               "E0 %+10.6f mrad +- %.6f%s\n", m->radar[i].name, r->p.bias[i][0],
               r->bias_sigma[i][0], r->p.bias[i][1] * 1e3, r->bias_sigma[i][1] * 1e3,
               r->p.bias[i][2] * 1e3, r->bias_sigma[i][2] * 1e3,
               m->radar[i].ref ? " (reference, held)" : "");
    sc_ma_diag_text(&m->pb, r, diag, (int)sizeof(diag));
    fputs(diag, stdout);
}

/* one radar's biases: the estimate members of the shared schema that a
 * joint solve has per radar (docs/report-schema.md) */
static void
json_radar(jsonw *w, const mr_run *m, int i)
{
    const sc_ma_result *r = &m->res;
    double cor[4];
    int k, dt = m->radar[i].dt, n_obs = 0;
    for (k = 0; k < 4; k++)
        cor[k] = -r->p.bias[i][k];
    for (k = 0; k < m->n_tracks; k++)
        if (m->track[k].arc_ix >= 0 && m->file[m->track[k].file].radar_ix == i)
            n_obs += (int)m->track[k].span.n;
    jsonw_object(w, NULL);
    jsonw_str(w, "name", m->radar[i].name);
    jsonw_bool(w, "reference", m->radar[i].ref);
    report_json_rae(w, "bias", r->p.bias[i], dt);
    report_json_rae(w, "sigma", r->bias_sigma[i], dt);
    report_json_rae(w, "correction", cor, dt);
    report_json_rae(w, "rms", r->rms[i], 0);
    jsonw_int(w, "n_obs", n_obs);
    report_json_counts(w, "n_used", r->n_used[i]);
    report_json_counts(w, "n_edited", r->n_edited[i]);
    report_json_components(w, "bias_orbit_correlation", r->bias_orbit_corr[i], dt);
    jsonw_end(w);
}

/* the warnings in words: the multi-arc diagnostics, one line each */
static void
json_warnings(jsonw *w, const mr_run *m)
{
    static char diag[4096];
    char *line, *save = NULL;
    sc_ma_diag_text(&m->pb, &m->res, diag, (int)sizeof(diag));
    jsonw_array(w, "warnings");
    for (line = strtok_r(diag, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
        if (!strncmp(line, "warning: ", 9) || strstr(line, "poorly determined"))
            jsonw_str(w, NULL, !strncmp(line, "warning: ", 9) ? line + 9 : line);
    jsonw_end(w);
}

static void
write_json(FILE *f, const mr_run *m)
{
    const sc_ma_result *r = &m->res;
    jsonw w;
    int i;
    jsonw_init(&w, f);
    jsonw_object(&w, NULL);
    report_json_head(&w, "multi-arc");
    jsonw_str(&w, "tool", PROG " " SELFCAL_VERSION_STRING);
    jsonw_str(&w, "mode", m->linked ? "linked" : "indep");
    jsonw_int(&w, "exit_code", replay_exit_code(m->status));
    jsonw_str(&w, "status", sc_strerror(m->status));
    jsonw_str(&w, "reason", r->why ? r->why : "");
    jsonw_bool(&w, "converged", r->converged);
    jsonw_int(&w, "iterations", r->iterations);
    jsonw_num(&w, "variance_factor", r->sigma0_sq);
    jsonw_num(&w, "rcond_bias", r->rcond_bias);
    jsonw_num(&w, "rcond_arc_min", r->rcond_arc_min);
    jsonw_int(&w, "quality_flags", (long)r->warn);
    json_warnings(&w, m);
    jsonw_array(&w, "radars");
    for (i = 0; i < m->n_radars; i++)
        json_radar(&w, m, i);
    jsonw_end(&w);
    jsonw_array(&w, "arcs");
    for (i = 0; i < m->n_arcs; i++) {
        jsonw_object(&w, NULL);
        jsonw_int(&w, "index", i + 1);
        report_json_state(&w, &m->fr[i], m->use_lt ? &m->lt : NULL, r->p.x[i], r->x_sigma[i]);
        jsonw_end(&w);
    }
    jsonw_end(&w);
    jsonw_array(&w, "tracks");
    for (i = 0; i < m->n_tracks; i++) {
        const mr_track *t = &m->track[i];
        const mr_file *fl = &m->file[t->file];
        char ts[64];
        jsonw_object(&w, NULL);
        jsonw_str(&w, "source", fl->path);
        jsonw_str(&w, "radar", fl->radar);
        jsonw_str(&w, "satellite", fl->sat);
        jsonw_int(&w, "arc", t->arc_ix + 1);   /* arcs[].index; 0: skipped */
        obsfile_format_utc(m->use_lt ? &m->lt : NULL, t->span.t_start, ts, sizeof ts);
        jsonw_str(&w, "t_start_utc", ts);
        obsfile_format_utc(m->use_lt ? &m->lt : NULL, t->span.t_end, ts, sizeof ts);
        jsonw_str(&w, "t_end_utc", ts);
        jsonw_int(&w, "n_obs", t->span.n);
        jsonw_num(&w, "duration_s", t->span.duration_s);
        jsonw_num(&w, "max_elevation_deg", t->span.max_el_rad / SC_DEG_RAD);
        jsonw_num(&w, "gap_before_s", t->span.gap_before_s);
        jsonw_num(&w, "arc_gap_s", fl->arc_gap_s);
        jsonw_bool(&w, "solved", !t->skip[0]);
        jsonw_str(&w, "skipped_because", t->skip);
        jsonw_end(&w);
    }
    jsonw_end(&w);
    jsonw_object(&w, "model");
    jsonw_str(&w, "gravity", models_gravity_names[m->gravity]);
    jsonw_bool(&w, "sun_moon", m->sun_moon);
    jsonw_bool(&w, "light_time", m->light_time);
    jsonw_nums(&w, "polar_motion_arcsec", m->pole_arcsec, 2);
    jsonw_num(&w, "dut1_s", m->dut1_s);
    jsonw_nums(&w, "sigma_weights_m_mrad_mrad", m->sigma, 3);
    jsonw_end(&w);
    jsonw_end(&w);
    fputc('\n', f);
}

static int
run(mr_run *m)
{
    sc_traj_node *nodes;
    int st;
    if (assign(m) < 0 || read_files(m) < 0 || split_tracks(m) < 0)
        return EX_DATA;
    print_tracks(m);
    if (m->n_arcs == 0) {
        fprintf(stderr, PROG ": no arc long enough to solve\n");
        return EX_NODATA;
    }
    if ((st = build_problem(m)) < 0) {
        fprintf(stderr, PROG ": set-up failed: %s\n", sc_strerror(st));
        return st == SC_EFULL ? EX_USAGE : EX_INTERNAL;
    }
    nodes = malloc(NODES * sizeof(*nodes));
    if (!nodes)
        return EX_INTERNAL;
    m->status = sc_ma_solve(&m->pb, NULL, &m->ws, nodes, NODES, &m->res);
    free(nodes);
    if (m->status < 0)
        fprintf(stderr, PROG ": %s\n", m->res.why && m->res.why[0] ? m->res.why
                                                                   : sc_strerror(m->status));
    /* the summary on stdout unless -q or the JSON goes there */
    if ((m->status >= 0 || m->status == SC_ENOCONV) && !m->quiet &&
        !(m->json_path && !strcmp(m->json_path, "-")))
        print_summary(m);
    if (m->json_path) {   /* through a temporary: never half a report */
        cli_out out;
        if (cli_out_open(&out, m->json_path) < 0)
            return EX_DATA;
        write_json(out.f, m);
        if (cli_out_close(&out, 1) < 0)
            return EX_DATA;
    }
    return replay_exit_code(m->status);
}

int
replay_multi_main(int argc, char **argv)
{
    static mr_run m;
    int ex, i;
    if (parse_args(&m, argc, argv) < 0)
        return EX_USAGE;
    ex = run(&m);
    for (i = 0; i < m.n_files; i++)
        obsfile_free(&m.file[i].d);
    eopopt_free(&m.eop);
    return ex;
}
