/*
 * selfcal-campaign - a calibration campaign from many recorded files at
 * once: each file cut into its passes, each pass preprocessed and solved
 * on its own as selfcal-replay does (sc_pass_solve), then every pass of
 * every satellite and radar in one campaign solve (sc_camp_solve,
 * selfcal/campaign.h): passes linked through the dynamics in clusters,
 * each radar's pointing model and range calibration estimated.
 * docs/campaign-tool.md.
 *
 * Exit status as selfcal-replay's: 0 converged; 1 bad input data; 2 usage
 * error; 3 not converged; 4 ill-posed; 5 too few usable observations; 6
 * internal error.
 */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "campaign_in.h"
#include "campaign_out.h"
#include "cli.h"
#include "leapfile.h"
#include "models.h"
#include "obsinput.h"
#include "prepopts_cli.h"
#include "progress.h"
#include "replay_multi.h"
#include "selfcal/campaign.h"
#include "selfcal/selfcal.h"

#define PROG "selfcal-campaign"
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2, EX_NOCONV = 3, EX_ILLPOSED = 4,
       EX_NODATA = 5, EX_INTERNAL = 6 };

static const char usage_main[] =
    "usage: " PROG " [--radar NAME=LAT,LON,H[,ref][,config=FILE] ...] [options]\n"
    "                        FILE[@RADAR[@SATELLITE]] ...\n"
    "\n"
    "Calibrates one or more tracking radars from their own tracking of LEO\n"
    "satellites over a campaign of many passes.  Every FILE (plain observation\n"
    "CSV, CCSDS TDM or unit capture, as selfcal-replay reads them) is cut into\n"
    "its passes at gaps; each pass is preprocessed and solved on its own exactly\n"
    "as selfcal-replay's single-pass mode does (--config, --pipeline: the\n"
    "pipeline, normal points, the single-pass solve); a pass whose solve fails\n"
    "is listed with the reason and left out.  The preprocessed points of the\n"
    "others go into one campaign solve (selfcal/campaign.h): the passes of one\n"
    "satellite that start within --link-window revolutions of a cluster's first\n"
    "pass share one orbit, and each radar's terms are estimated:\n"
    "  R0 range zero (m), IA azimuth zero, IE elevation zero, CA collimation,\n"
    "  NPAE axis non-perpendicularity, TN, TE azimuth-axis tilt north and east,\n"
    "  TF flexure (mrad), RS range scale (ppm); optional ACEC, ACES azimuth\n"
    "  encoder eccentricity (mrad), KR refraction scale error (dimensionless),\n"
    "  DT time-tag bias (ms; needs a reference radar).  Sign: measured = true +\n"
    "  term.\n"
    "A term the passes cannot determine is held (the observability gate) and\n"
    "said so; a cluster whose passes do not fit one orbit is split (the link\n"
    "gate).\n"
    "\n"
    "Radars and satellites:\n"
    "  --radar NAME=LAT_DEG,LON_DEG,H_M[,ref][,config=FILE]  a radar's site;\n"
    "                      ref: a reference radar, every term held (at --value,\n"
    "                      default 0);\n"
    "                      config=FILE: its own preprocessing configuration (its\n"
    "                      atmosphere and known pointing model; default --config).\n"
    "                      Without --radar each distinct '# station:' line of the\n"
    "                      files is a radar (named by '# radar:' or the TDM's\n"
    "                      radar participant)\n"
    "  FILE@RADAR@SAT      the radar and satellite of FILE; without them the radar\n"
    "                      is the only one, or the one the file names ('# radar:',\n"
    "                      TDM participant) or whose site its '# station:' line\n"
    "                      gives; the satellite is the file's '# target:' line or\n"
    "                      its TDM object participant (docs/obs-format.md)\n"
    "  --obs FILE[@RADAR[@SAT]]  the same as an option\n"
    "Campaign:\n"
    "  --terms LIST        terms estimated, e.g. R0,IA,IE,CA,NPAE,TN,TE,TF,RS (the\n"
    "                      default); 'zero' = R0,IA,IE; 'all' = every term\n"
    "  --prior [RADAR.]TERM=SIGMA  a prior of SIGMA (report units: m, mrad, ppm,\n"
    "                      ms) on an estimated term, about --value (repeatable)\n"
    "  --value [RADAR.]TERM=VALUE  a held term's value or a prior's mean (report\n"
    "                      units; default 0)\n"
    "  --consider [RADAR.]TERM=SIGMA  the uncertainty a held term adds to the\n"
    "                      consider sigmas (defaults: R0 2 m, angles 0.1 mrad, RS\n"
    "                      10 ppm, KR 0.05, DT 1 ms)\n"
    "  --link-window REVS  passes of a satellite starting within REVS revolutions\n"
    "                      of a cluster's first pass share its orbit (default 2;\n"
    "                      0 = each pass its own orbit)\n"
    "  --no-gate           keep every link (no consistency test)\n"
    "  --gate-alpha P      the link gate's false-split probability (default 1e-3)\n"
    "  --obs-max-ratio R   hold a term whose sigma exceeds R times its consider\n"
    "                      sigma (default 0.5)\n"
    "  --drag B_M2_KG      exponential drag, ballistic coefficient B = Cd A/m, in\n"
    "                      every orbit (default off)\n"
    "  --drag-after REVS   clusters longer than REVS revolutions get a 7th\n"
    "                      parameter: a constant empirical along-track\n"
    "                      acceleration (default 1; < 0 never)\n"
    "  --drag-scale        that parameter is B instead (needs --drag)\n"
    "  --campaign-iter N   the campaign's iteration limit (default 40)\n"
    "  --stm-degree N      the STM's gravity gradient to degree N (12; 0 all)\n"
    "  --dry-run           read, cut and solve the passes, list them, stop\n";

/* split from usage_main: C99 caps a literal at 4095 characters */
static const char usage_models[] =
    "A pass that never rises above 15 deg fails its single-pass solve with the\n"
    "default preprocessing (the first round solves above [pipeline]\n"
    "first_round_min_el_deg): give --prep pipeline.first_round_min_el_deg=0 to\n"
    "keep the low passes a linked cluster needs.\n"
    "Models and the single-pass solve (as selfcal-replay):\n"
    "  --gravity MODEL     two-body | j2 | zonal6 | 20x20 | 40x40 (default 20x20)\n"
    "  --no-sun-moon       drop the Sun and Moon point masses\n"
    "  --propagator P      rkf78 | rkf45 | rk4 | abm (default rkf78); --step S\n"
    "  --no-light-time     instantaneous geometry (default two-way light time)\n"
    "  --tag receive|transmit|bounce  what the tags refer to (default receive, or\n"
    "                      the configurations' [timetag] tag, or the TDMs')\n"
    "  --frame-model iau2006|seed|seed-era   --polar-motion XP,YP (arcsec)\n"
    "  --dut1 S            UT1 - UTC   --leap-seconds FILE\n"
    "  --eop FILE          IERS finals2000A / C04: the pole and UT1 - UTC at each\n"
    "                      pass and cluster epoch (--polar-motion, --dut1 override)\n"
    "  --sigma R_M,A_MRAD,E_MRAD  per-sample noise (default 5,0.14,0.14)\n"
    "  --edit-k K          k-sigma editing, both solves (default 5; 0 off)\n"
    "  --max-iter N        single-pass iteration limit (default 30)\n"
    "  --min-max-el DEG    leave out passes lower than DEG (default 0: a low pass\n"
    "                      helps a linked cluster)\n"
    "  --arc-gap S         a gap longer than S seconds ends a pass (default the\n"
    "                      longer of 60 s and 10 sampling intervals, per file)\n"
    "  --csv-map MAP       the CSVs through a column mapping (docs/obs-format.md)\n"
    "  --tdm-range half|round-trip  what a two-way TDM RANGE holds\n"
    "  --normal-points S[,MIN_OBS]  passes of more than MIN_OBS samples (20000)\n"
    "                      as normal points of S seconds (default off)\n"
    "Preprocessing (off unless one of these is given; docs/preprocessing.md):\n"
    "  --config FILE       preprocessing INI (conf/selfcal.conf.example) for the\n"
    "                      radars without their own config=FILE\n"
    "  --pipeline          the pipeline with its defaults\n"
    "  --prep SECTION.KEY=VALUE  one key on top (repeatable)\n"
    "  --no-unwrap, --no-noise, --no-outliers, --no-systematic, --no-timetag,\n"
    "  --no-refraction, --no-cutoff   --latency S   --met P_HPA,T_C,RH_PCT\n"
    "  --refraction-model ray|formula   --cutoff DEG   --outlier-k K\n"
    "Output:\n"
    "  (stdout)            the summary: each term with its formal and consider\n"
    "                      sigma, held terms and why, the link decisions, the\n"
    "                      passes' residual rms (-q: none)\n"
    "  --json OUT          the JSON document (kind \"campaign\"; '-' = stdout):\n"
    "                      terms, correlation matrix, cluster states in GCRS and\n"
    "                      ITRS with sigmas, passes, links, verdicts\n"
    "  --report OUT.html   one self-contained HTML page (inline SVG)\n"
    "  --write-systematic [RADAR=]OUT.ini  the radar's pointing model as the\n"
    "                      [systematic] section of the preprocessing (step 4): the\n"
    "                      known model plus the estimate, for selfcal-replay\n"
    "                      --config (RADAR= needed with several radars)\n"
    "  -q, --quiet         no summary, no progress line (on a terminal: the\n"
    "                      passes' solves, pass N/M)   -h, --help   --version\n"
    "Options take their value as the next argument or after '='.\n"
    "\n"
    "Exit status: 0 converged; 1 bad input data; 2 usage error; 3 not\n"
    "converged; 4 ill-posed (a singular system after the gates); 5 too few\n"
    "usable observations (no pass usable); 6 internal error.\n";

#define MAX_TERM_SETTINGS 64
typedef struct {
    char radar[CAMPIN_NAME_MAX];  /* "" = every radar */
    int term, kind;               /* kind: 0 prior, 1 value, 2 consider */
    double v;                     /* report units */
} term_setting;

typedef struct {
    campin in;
    unsigned terms;
    int terms_given;
    double link_window, gate_alpha, obs_ratio, drag_after;
    int no_gate, camp_iter, dry_run, drag_scale, stm_degree;
    int n_set;
    term_setting set[MAX_TERM_SETTINGS];
    const char *json_path, *html_path;
    int n_syst;
    char syst_radar[SC_CAMP_MAX_RADARS][CAMPIN_NAME_MAX];
    const char *syst_path[SC_CAMP_MAX_RADARS];
    /* the solve */
    sc_camp_config cfg;
    sc_camp_radar radars[SC_CAMP_MAX_RADARS];
    sc_iframe tfr;                /* the force template's frame */
    sc_gravity_field field;
    sc_force_model fm;
    sc_camp_result res;
    void *work;
    int status;
} camp_run;

static int
term_index(const char *s, size_t n)
{
    int k;
    for (k = 0; k < SC_CT_N; k++)
        if (strlen(sc_camp_term_name(k)) == n && !strncasecmp(sc_camp_term_name(k), s, n))
            return k;
    return -1;
}

static int
parse_terms(camp_run *c, const char *v)
{
    const char *p = v;
    if (!strcmp(v, "zero") || !strcmp(v, "all")) {
        c->terms = !strcmp(v, "zero") ? SC_CT_ZERO_SET : (1u << SC_CT_N) - 1u;
        c->terms_given = 1;
        return 0;
    }
    c->terms = 0;
    while (*p) {
        size_t n = strcspn(p, ",");
        int k = term_index(p, n);
        if (k < 0)
            return cli_usage_error("--terms: unknown term '%.*s' (R0 IA IE CA NPAE TN TE TF "
                                   "RS ACEC ACES KR DT)", (int)n, p);
        c->terms |= SC_CT_BIT(k);
        p += n + (p[n] == ',');
    }
    if (!c->terms)
        return cli_usage_error("--terms: no term given");
    c->terms_given = 1;
    return 0;
}

/* [RADAR.]TERM=NUMBER */
static int
parse_term_setting(camp_run *c, const char *opt, const char *v, int kind)
{
    const char *eq = strchr(v, '='), *dot;
    term_setting *t;
    if (c->n_set >= MAX_TERM_SETTINGS)
        return cli_usage_error("%s: too many term settings", opt);
    if (!eq)
        return cli_usage_error("%s: expected [RADAR.]TERM=NUMBER, got '%s'", opt, v);
    t = &c->set[c->n_set];
    memset(t, 0, sizeof *t);
    dot = memchr(v, '.', (size_t)(eq - v));
    if (dot) {
        if ((size_t)(dot - v) >= CAMPIN_NAME_MAX)
            return cli_usage_error("%s: radar name too long", opt);
        memcpy(t->radar, v, (size_t)(dot - v));
    }
    t->term = term_index(dot ? dot + 1 : v, (size_t)(eq - (dot ? dot + 1 : v)));
    if (t->term < 0)
        return cli_usage_error("%s: unknown term in '%s'", opt, v);
    t->kind = kind;
    if (cli_parse_double(opt, eq + 1, &t->v) < 0)
        return -1;
    if (kind != 1 && !(t->v > 0.0))
        return cli_usage_error("%s: a sigma must be > 0, got '%s'", opt, eq + 1);
    c->n_set++;
    return 0;
}

static int
parse_syst(camp_run *c, const char *v)
{
    const char *eq = strchr(v, '=');
    int k = c->n_syst;
    if (k >= SC_CAMP_MAX_RADARS)
        return cli_usage_error("--write-systematic: at most %d files", SC_CAMP_MAX_RADARS);
    c->syst_radar[k][0] = '\0';
    c->syst_path[k] = v;
    if (eq && (size_t)(eq - v) < CAMPIN_NAME_MAX && !memchr(v, '/', (size_t)(eq - v))) {
        memcpy(c->syst_radar[k], v, (size_t)(eq - v));
        c->syst_radar[k][eq - v] = '\0';
        c->syst_path[k] = eq + 1;
    }
    if (!c->syst_path[k][0])
        return cli_usage_error("--write-systematic: no file name");
    c->n_syst++;
    return 0;
}

/* the model and single-pass options: 0 handled, 1 not one, -1 error */
static int
set_model_value(campin_opts *o, const char *opt, const char *v)
{
    int m;
    if (!strcmp(opt, "--gravity"))
        return cli_parse_choice(opt, v, models_gravity_names, MODELS_N_GRAVITY, &o->m.gravity);
    if (!strcmp(opt, "--propagator")) {
        if (cli_parse_choice(opt, v, models_prop_names, MODELS_N_PROP, &m) < 0)
            return -1;
        if (m == SC_PROP_TWO_BODY)
            return cli_usage_error("%s: use --gravity two-body for analytic propagation", opt);
        o->m.method = m;
        return 0;
    }
    if (!strcmp(opt, "--step"))
        return cli_parse_double(opt, v, &o->m.step_s);
    if (!strcmp(opt, "--tag"))
        return (o->tag_given = 1), cli_parse_choice(opt, v, models_tag_names, MODELS_N_TAG, &o->m.tag);
    if (!strcmp(opt, "--frame-model"))
        return cli_parse_choice(opt, v, models_frame_names, MODELS_N_FRAME, &o->m.frame_model);
    if (!strcmp(opt, "--polar-motion")) {
        if (cli_parse_list(opt, v, 2, 2, o->m.pole_arcsec, "XP_ARCSEC,YP_ARCSEC") < 0)
            return -1;
        memcpy(o->eop.pole_arcsec, o->m.pole_arcsec, sizeof o->eop.pole_arcsec);
        return o->eop.pole_given = 1, 0;
    }
    if (!strcmp(opt, "--dut1")) {
        if (cli_parse_double(opt, v, &o->m.dut1_s) < 0)
            return -1;
        o->eop.dut1_s = o->m.dut1_s;
        return o->eop.dut1_given = 1, 0;
    }
    if (!strcmp(opt, "--eop"))
        return (o->eop.path = v), 0;
    if (!strcmp(opt, "--leap-seconds"))
        return (o->leap_path = v), 0;
    if (!strcmp(opt, "--sigma"))
        return cli_parse_list(opt, v, 3, 3, o->m.sigma, "R_M,A_MRAD,E_MRAD") < 0 ? -1 : 0;
    if (!strcmp(opt, "--edit-k"))
        return cli_parse_double(opt, v, &o->m.edit_k);
    if (!strcmp(opt, "--max-iter"))
        return cli_parse_int(opt, v, 1, 1000, &o->m.max_iter);
    if (!strcmp(opt, "--min-max-el"))
        return cli_parse_double(opt, v, &o->m.min_max_el_deg) < 0
               ? -1 : cli_check_range(opt, o->m.min_max_el_deg, 0.0, 90.0, "expected 0..90 degrees");
    if (!strcmp(opt, "--arc-gap")) {
        if (cli_parse_double(opt, v, &o->arc_gap_s) < 0)
            return -1;
        return o->arc_gap_s > 0.0 && isfinite(o->arc_gap_s)
               ? 0 : cli_usage_error("%s: expected a gap > 0 s, got '%s'", opt, v);
    }
    if (!strcmp(opt, "--normal-points")) {
        double v2[2] = {0.0, 20000.0};
        if (cli_parse_list(opt, v, 1, 2, v2, "S[,MIN_OBS]") < 0)
            return -1;
        if (!(v2[0] >= 0.0 && v2[0] <= 60.0) || !(v2[1] >= 0.0 && v2[1] <= 2e6))
            return cli_usage_error("%s: expected S in 0..60 s, MIN_OBS in 0..2000000", opt);
        o->m.np_bin_s = v2[0];
        o->m.np_min_obs = (long)v2[1];
        return 0;
    }
    if (!strcmp(opt, "--csv-map"))
        return obsinput_csvmap_option(v);
    if (!strcmp(opt, "--tdm-range")) {
        static const char *const conv[] = {"half", "round-trip"};
        return cli_parse_choice(opt, v, conv, 2, &o->tdm_range);
    }
    if (!strcmp(opt, "--drag")) {
        if (cli_parse_double(opt, v, &o->m.drag_b) < 0)
            return -1;
        return cli_check_range(opt, o->m.drag_b, 1e-6, 10.0, "expected B in 1e-6..10 m^2/kg");
    }
    return prepopts_value(&o->pp, opt, v);   /* passsetup.h */
}

static int
set_value(void *ctx, const char *opt, const char *v)
{
    camp_run *c = ctx;
    if (!strcmp(opt, "--radar"))
        return campin_add_radar(&c->in, v);
    if (!strcmp(opt, "--obs"))
        return campin_add_file(&c->in, v);
    if (!strcmp(opt, "--terms"))
        return parse_terms(c, v);
    if (!strcmp(opt, "--prior"))
        return parse_term_setting(c, opt, v, 0);
    if (!strcmp(opt, "--value"))
        return parse_term_setting(c, opt, v, 1);
    if (!strcmp(opt, "--consider"))
        return parse_term_setting(c, opt, v, 2);
    if (!strcmp(opt, "--link-window"))
        return cli_parse_double(opt, v, &c->link_window) < 0
               ? -1 : cli_check_range(opt, c->link_window, 0.0, 1000.0, "expected 0..1000 revolutions");
    if (!strcmp(opt, "--gate-alpha"))
        return cli_parse_double(opt, v, &c->gate_alpha) < 0
               ? -1 : cli_check_range(opt, c->gate_alpha, 1e-12, 0.5, "expected 1e-12..0.5");
    if (!strcmp(opt, "--obs-max-ratio"))
        return cli_parse_double(opt, v, &c->obs_ratio) < 0
               ? -1 : cli_check_range(opt, c->obs_ratio, 1e-6, 1e6, "expected a ratio > 0");
    if (!strcmp(opt, "--drag-after"))
        return cli_parse_double(opt, v, &c->drag_after);
    if (!strcmp(opt, "--campaign-iter"))
        return cli_parse_int(opt, v, 1, 1000, &c->camp_iter);
    if (!strcmp(opt, "--stm-degree"))
        return cli_parse_int(opt, v, 0, 40, &c->stm_degree);
    if (!strcmp(opt, "--json"))
        return (c->json_path = v), 0;
    if (!strcmp(opt, "--report"))
        return (c->html_path = v), 0;
    if (!strcmp(opt, "--write-systematic"))
        return parse_syst(c, v);
    {
        int st = set_model_value(&c->in.o, opt, v);
        return st == 1 ? cli_usage_error("unknown option '%s'", opt) : st;
    }
}

/* the options without a value: 0 handled, 1 not one, -1 error */
static int
set_flag(camp_run *c, const char *opt)
{
    campin_opts *o = &c->in.o;
    if (!strcmp(opt, "--no-sun-moon"))
        o->m.sun_moon = 0;
    else if (!strcmp(opt, "--no-light-time"))
        o->m.light_time = 0;
    else if (!strcmp(opt, "--no-gate"))
        c->no_gate = 1;
    else if (!strcmp(opt, "--drag-scale"))
        c->drag_scale = 1;
    else if (!strcmp(opt, "--dry-run"))
        c->dry_run = 1;
    else if (!strcmp(opt, "-q") || !strcmp(opt, "--quiet"))
        o->quiet = 1;
    else
        return prepopts_flag(&o->pp, opt);   /* --pipeline, --no-STEP */
    return 0;
}

static int
check_args(const camp_run *c)
{
    const campin_opts *o = &c->in.o;
    int k, r, have_ref = 0;
    if (c->in.n_files < 1)
        return cli_usage_error("no observation FILE");
    if (!(o->m.sigma[0] > 0 && o->m.sigma[1] > 0 && o->m.sigma[2] > 0))
        return cli_usage_error("--sigma: every sigma must be > 0");
    if (!(o->m.edit_k == 0 || o->m.edit_k >= 2))
        return cli_usage_error("--edit-k: expected 0 (off) or a value >= 2");
    if (!(o->m.step_s >= 0.01 && o->m.step_s <= 120))
        return cli_usage_error("--step: expected a value in [0.01, 120] s, got %g", o->m.step_s);
    if (!(fabs(o->m.dut1_s) < 1.0))
        return cli_usage_error("--dut1: UT1 - UTC must be within 1 s, got %g", o->m.dut1_s);
    if (!(fabs(o->m.pole_arcsec[0]) <= 10.0 && fabs(o->m.pole_arcsec[1]) <= 10.0))
        return cli_usage_error("--polar-motion: pole coordinates must be within 10 arcsec");
    if (c->drag_scale && !(o->m.drag_b > 0.0))
        return cli_usage_error("--drag-scale needs --drag B_M2_KG");
    if (o->m.gravity == MODELS_TWO_BODY && o->m.drag_b > 0.0)
        return cli_usage_error("--drag needs a numerical model (not --gravity two-body)");
    for (r = 0; r < c->in.n_radars; r++)
        have_ref |= c->in.radar[r].ref;
    if ((c->terms & SC_CT_BIT(SC_CT_DT)) && !have_ref)
        return cli_usage_error("--terms DT: the time-tag bias needs a reference radar (ref)");
    for (k = 0; k < c->n_set; k++)
        if (c->set[k].radar[0]) {
            for (r = 0; r < c->in.n_radars && strcmp(c->in.radar[r].name, c->set[k].radar); r++)
                ;
            if (r == c->in.n_radars)
                return cli_usage_error("%s.%s: no --radar named '%s'", c->set[k].radar,
                                       sc_camp_term_name(c->set[k].term), c->set[k].radar);
        }
    if (c->n_syst > 1 || (c->n_syst == 1 && c->syst_radar[0][0]))
        for (k = 0; k < c->n_syst; k++)
            if (!c->syst_radar[k][0])
                return cli_usage_error("--write-systematic: give RADAR=FILE for each file "
                                       "when there are several");
    return 0;
}

static const cli_opt campaign_options[] = {
    {"--radar", 0, CLI_VALUE}, {"--obs", 0, CLI_VALUE}, {"--terms", 0, CLI_VALUE},
    {"--prior", 0, CLI_VALUE}, {"--value", 0, CLI_VALUE}, {"--consider", 0, CLI_VALUE},
    {"--link-window", 0, CLI_VALUE}, {"--gate-alpha", 0, CLI_VALUE},
    {"--obs-max-ratio", 0, CLI_VALUE}, {"--drag-after", 0, CLI_VALUE},
    {"--campaign-iter", 0, CLI_VALUE}, {"--stm-degree", 0, CLI_VALUE},
    {"--json", 0, CLI_VALUE}, {"--report", 0, CLI_VALUE}, {"--write-systematic", 0, CLI_VALUE},
    {"--gravity", 0, CLI_VALUE}, {"--propagator", 0, CLI_VALUE}, {"--step", 0, CLI_VALUE},
    {"--tag", 0, CLI_VALUE}, {"--frame-model", 0, CLI_VALUE},
    {"--polar-motion", 0, CLI_VALUE}, {"--dut1", 0, CLI_VALUE}, {"--eop", 0, CLI_VALUE},
    {"--leap-seconds", 0, CLI_VALUE}, {"--sigma", 0, CLI_VALUE}, {"--edit-k", 0, CLI_VALUE},
    {"--max-iter", 0, CLI_VALUE}, {"--min-max-el", 0, CLI_VALUE},
    {"--arc-gap", 0, CLI_VALUE}, {"--normal-points", 0, CLI_VALUE},
    {"--csv-map", 0, CLI_VALUE}, {"--tdm-range", 0, CLI_VALUE}, {"--drag", 0, CLI_VALUE},
    {"--no-sun-moon", 0, CLI_FLAG}, {"--no-light-time", 0, CLI_FLAG},
    {"--no-gate", 0, CLI_FLAG}, {"--drag-scale", 0, CLI_FLAG}, {"--dry-run", 0, CLI_FLAG},
    {"--quiet", 'q', CLI_FLAG}, PREPOPTS_CLI_OPTIONS, CLI_OPT_END};

static int
on_option(void *ctx, const char *opt, const char *v)
{
    camp_run *c = ctx;
    if (!opt)
        return campin_add_file(&c->in, v);
    if (!v)
        return set_flag(c, opt) < 0 ? -1 : 0;
    return set_value(c, opt, v);
}

/* returns CLI_RUN, CLI_HELP, CLI_VERSION (printed) or -1 (usage error) */
static int
parse_args(int argc, char **argv, camp_run *c)
{
    int st = cli_parse(argc, argv, campaign_options, on_option, c);
    return st != CLI_RUN ? st : check_args(c);
}

/* the radars' terms: the wanted set, priors, held values, consider sigmas */
static void
setup_radars(camp_run *c)
{
    int r, k;
    for (r = 0; r < c->in.n_radars; r++) {
        sc_camp_radar *q = &c->radars[r];
        sc_camp_radar_defaults(q, &c->in.radar[r].st);
        q->reference = c->in.radar[r].ref;
        if (c->terms_given)
            q->estimate = c->terms;
        for (k = 0; k < 3; k++)
            q->sigma[k] = c->in.o.m.sigma[k] * (k ? 1e-3 : 1.0);
        for (k = 0; k < c->n_set; k++) {
            const term_setting *t = &c->set[k];
            const char *unit;
            double u;
            if (t->radar[0] && strcmp(t->radar, c->in.radar[r].name))
                continue;
            u = sc_camp_term_unit_scale(t->term, &unit);
            if (t->kind == 0)
                q->prior_sigma[t->term] = t->v / u;
            else if (t->kind == 1)
                q->value[t->term] = t->v / u;
            else
                q->consider_sigma[t->term] = t->v / u;
        }
    }
}

/* the force template over the campaign, its frame at the first pass's
 * mid-time (the campaign re-initialises a copy per cluster) */
static int
setup_config(camp_run *c)
{
    sc_camp_config *g = &c->cfg;
    const campin_opts *o = &c->in.o;
    const campin_pass *p0 = &c->in.pass[c->in.cp_pass[0]];
    sc_epoch t0 = sc_time_add(p0->span.t_start, 0.5 * p0->span.duration_s);
    int st = campin_model_config(o, c->in.use_lt ? &c->in.lt : NULL, campin_eop, &c->in, t0,
                                 c->stm_degree, &c->tfr, &c->field, &c->fm, g);
    if (st < 0)
        return st;
    g->obs.tag_ref = (sc_timetag_ref)o->m.tag;
    if (c->link_window >= 0.0)
        g->link_window_revs = c->link_window;
    if (c->drag_after > -1e300)
        g->drag_after_revs = c->drag_after;
    g->gate = !c->no_gate;
    if (c->drag_scale)
        g->cluster_extra = SC_CAMP_EXTRA_DRAG;
    if (c->gate_alpha > 0.0)
        g->gate_alpha = c->gate_alpha;
    if (c->obs_ratio > 0.0)
        g->obs_max_sigma_ratio = c->obs_ratio;
    if (c->camp_iter > 0)
        g->max_iter = c->camp_iter;
    setup_radars(c);
    return SC_OK;
}

static int
solve(camp_run *c)
{
    size_t size;
    int st = setup_config(c);
    if (st < 0) {
        fprintf(stderr, PROG ": model set-up failed: %s\n", sc_strerror(st));
        return EX_INTERNAL;
    }
    size = sc_camp_work_size(&c->cfg, c->in.cp, c->in.n_cp, c->in.n_radars);
    if (!size || !(c->work = malloc(size))) {
        fprintf(stderr, PROG ": %s\n", size ? "out of memory" : "the campaign refused its "
                "passes (sc_camp_work_size)");
        return size ? EX_INTERNAL : EX_DATA;
    }
    c->status = sc_camp_solve(&c->cfg, c->radars, c->in.n_radars, c->in.cp, c->in.n_cp,
                              c->work, size, &c->res);
    if (c->status < 0)
        fprintf(stderr, PROG ": campaign solve: %s: %s\n", c->status == SC_ENOCONV
                ? "not converged" : "failed", c->res.why && c->res.why[0] ? c->res.why
                                                                         : sc_strerror(c->status));
    return EX_OK;
}

static void
model_text(const camp_run *c, char *buf, size_t n)
{
    const campin_opts *o = &c->in.o;
    snprintf(buf, n, "gravity %s%s, %s, %s light time, tag at %s, frames %s%s, "
             "preprocessing %s", models_gravity_names[o->m.gravity],
             o->m.sun_moon && o->m.gravity != MODELS_TWO_BODY ? " + Sun + Moon" : "",
             models_prop_names[o->m.gravity == MODELS_TWO_BODY ? SC_PROP_TWO_BODY : o->m.method],
             o->m.light_time ? "two-way" : "no", models_tag_names[o->m.tag],
             models_frame_names[o->m.frame_model], o->m.drag_b > 0.0 ? ", drag" : "",
             o->pp.prep ? "on" : "off");
}

static int
solved_status(int st)
{
    return st >= 0 || st == SC_ENOCONV;
}

/* one output through cli_out: a new file replaces the old only when
 * complete */
static int
write_out(const char *path, const campout *co, int what, int r)
{
    cli_out out;
    int ok = 1;
    if (cli_out_open(&out, path) < 0)
        return EX_DATA;
    if (what == 0)
        campout_json(out.f, co);
    else if (what == 1)
        campout_html(out.f, co);
    else
        ok = campout_ini(out.f, co, r) == 0;
    return cli_out_close(&out, ok) < 0 ? EX_DATA : EX_OK;
}

/* the radar of --write-systematic k: named, or the only non-reference one */
static int
syst_radar(const camp_run *c, int k)
{
    int r, found = -1;
    for (r = 0; r < c->in.n_radars; r++) {
        if (c->syst_radar[k][0] ? !strcmp(c->syst_radar[k], c->in.radar[r].name)
                                : !c->in.radar[r].ref) {
            if (found >= 0 && !c->syst_radar[k][0]) {
                fprintf(stderr, PROG ": --write-systematic: several radars: give RADAR=FILE\n");
                return -1;
            }
            found = r;
        }
    }
    if (found < 0)
        fprintf(stderr, PROG ": --write-systematic: no radar %s\n",
                c->syst_radar[k][0] ? c->syst_radar[k] : "to write");
    return found;
}

static int
outputs(camp_run *c, int ex)
{
    char mt[400];
    campout co;
    int k, e;
    model_text(c, mt, sizeof mt);
    memset(&co, 0, sizeof co);
    co.in = &c->in;
    co.cfg = &c->cfg;
    co.radars = c->radars;
    co.res = &c->res;
    co.status = c->status;
    co.exit_code = ex;
    co.tool = PROG " " SELFCAL_VERSION_STRING;
    co.model_text = mt;
    if (!c->in.o.quiet && !(c->json_path && !strcmp(c->json_path, "-")))
        campout_summary(stdout, &co);
    if (c->json_path && (e = write_out(c->json_path, &co, 0, 0)) != EX_OK)
        return e;
    if (c->html_path) {
        if (campout_residuals(&co, &c->cfg) < 0 && solved_status(c->status))
            fprintf(stderr, PROG ": %s: the residuals per point could not be formed: the "
                    "page shows each pass's statistics only\n", c->html_path);
        e = write_out(c->html_path, &co, 1, 0);
        campout_free_residuals(&co);
        if (e != EX_OK)
            return e;
    }
    for (k = 0; k < c->n_syst; k++) {
        int r = syst_radar(c, k);
        if (r < 0)
            return EX_USAGE;
        if (c->status < 0) {
            fprintf(stderr, PROG ": %s: not written: the campaign solve %s\n",
                    c->syst_path[k], c->status == SC_ENOCONV ? "did not converge" : "failed");
            continue;
        }
        if ((e = write_out(c->syst_path[k], &co, 2, r)) != EX_OK)
            return e;
    }
    return ex;
}

static int
run(camp_run *c)
{
    int ex;
    /* the passes' solves on a terminal: "pass N/M" (not with --quiet) */
    progress_start(&progress_global, "pass", 0, c->in.o.quiet);
    c->in.progress = progress_cb;
    ex = campin_load(&c->in, PROG);
    progress_end(&progress_global);
    if (c->in.n_passes > 0 && (!c->in.o.quiet || ex != EX_OK))
        campin_print_passes(&c->in, stderr);
    if (ex == EX_NODATA)
        fprintf(stderr, PROG ": no pass usable for the campaign (%d cut, %d too short or too "
                "low, %d failed the pass solve)\n", c->in.n_passes, c->in.n_skipped,
                c->in.n_failed);
    if (ex != EX_OK || c->dry_run)
        return ex;
    if ((ex = solve(c)) != EX_OK)
        return ex;
    return outputs(c, replay_exit_code(c->status));
}

int
main(int argc, char **argv)
{
    static camp_run c;
    sc_camp_config dflt;
    int st, ex;
    cli_set_prog(PROG);
    sc_gsl_quiet();
    memset(&c, 0, sizeof c);
    campin_opts_defaults(&c.in.o);
    sc_camp_defaults(&dflt);
    c.in.o.min_obs = dflt.min_obs;
    c.in.o.min_arc_s = dflt.min_arc_s;
    c.link_window = -1.0;
    c.drag_after = -HUGE_VAL;
    c.stm_degree = -1;
    st = parse_args(argc, argv, &c);
    if (st == CLI_VERSION)
        return EX_OK;
    if (st == CLI_HELP) {
        fputs(usage_main, stdout);
        fputs(usage_models, stdout);
        return EX_OK;
    }
    if (st < 0)
        return EX_USAGE;
    ex = run(&c);
    campin_free(&c.in);
    free(c.work);
    return ex;
}
