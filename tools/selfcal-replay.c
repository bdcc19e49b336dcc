/*
 * selfcal-replay - calibrate a radar's zero values from one recorded pass:
 * reads a plain observation CSV (docs/obs-format.md), estimates the
 * satellite state at mid-pass and the biases R0, A0, E0 (optionally the
 * time-tag bias) with lib/estimate.c, prints a summary, writes a JSON
 * report.  The same library call as the daemon: sc_pass_solve
 * (selfcal/passsolve.h), preprocessing and solve rounds.
 *
 * Exit status (documented in --help and README):
 *   0 converged;  1 bad input data (file, line named);  2 usage error;
 *   3 not converged;  4 ill-posed (unobservable / ill-conditioned);
 *   5 too few usable observations;  6 internal error.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cli.h"
#include "eopopt.h"
#include "metfile.h"
#include "ndm.h"
#include "jsonw.h"
#include "leapfile.h"
#include "models.h"
#include "obsfile.h"
#include "obsinput.h"
#include "passsetup.h"
#include "pipeline.h"
#include "prepconf.h"
#include "prepopts_cli.h"
#include "replay_multi.h"
#include "report.h"
#include "selfcal/estimate.h"
#include "selfcal/passdet.h"
#include "selfcal/passsolve.h"
#include "selfcal/selfcal.h"
#include "tleorbit.h"

#define PROG "selfcal-replay"
#define MAX_FILE_ARCS 64          /* arcs (passes) of one file */
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2, EX_NOCONV = 3, EX_ILLPOSED = 4,
       EX_NODATA = 5, EX_INTERNAL = 6 };

static const char usage_text[] =
    "usage: " PROG " [--station LAT_DEG,LON_DEG,H_M] [options] [--json OUT] FILE\n"
    "\n"
    "Estimates a radar's range, azimuth and elevation zero values (and\n"
    "optionally its time-tag bias) together with the satellite's orbit from\n"
    "one pass in FILE (plain observation CSV, docs/obs-format.md).  The\n"
    "station comes from --station or from the file's '# station:' line.\n"
    "Bias sign: measured = true + bias; the correction to apply is -bias.\n"
    "\n"
    "Models (defaults suit a real LEO pass):\n"
    "  --gravity MODEL     two-body | j2 | zonal6 | 20x20 | 40x40 (default 20x20,\n"
    "                      EIGEN-6S); two-body propagates analytically\n"
    "  --no-sun-moon       drop the Sun and Moon point masses (default on)\n"
    "  --propagator P      rkf78 | rkf45 | rk4 | abm (default rkf78)\n"
    "  --step S            RK4 / ABM step, s (default 5)\n"
    "  --no-light-time     instantaneous geometry (default: two-way light time)\n"
    "  --tag receive|transmit|bounce  what the time tags refer to (default receive)\n"
    "  --frame-model iau2006|seed|seed-era  Earth orientation: IAU 2006/2000A\n"
    "                      through ERFA (default), or the seed paper's fixed-axis\n"
    "                      rotation at WGS-84's omega or at the ERA rate\n"
    "  --eop FILE          IERS finals2000A or EOP 20 C04: the pole and UT1 - UTC\n"
    "                      at T0 (interpolated; a warning when predicted or past\n"
    "                      the file); --polar-motion and --dut1 override it\n"
    "  --polar-motion XP_ARCSEC,YP_ARCSEC  pole coordinates (default 0,0)\n"
    "  --dut1 S            UT1 - UTC, s (default 0)\n"
    "  --leap-seconds FILE leap-second list (default " LEAPFILE_DEFAULT ")\n"
    "Estimator:\n"
    "  --sigma R_M,A_MRAD,E_MRAD  weights 1/sigma^2 (default 5,0.14,0.14)\n"
    "  --weights-from-data reweight each component by its residual rms\n"
    "  --estimate-dt       estimate the time-tag bias too\n"
    "  --prior R_M,A_MRAD,E_MRAD,SR_M,SA_MRAD,SE_MRAD  prior values and sigmas\n"
    "  --edit-k K          k-sigma residual editing (default 5; 0 = off)\n"
    "  --max-iter N        iteration limit (default 30)\n"
    "  --tle FILE          check the pass's orbit against a TLE (SGP4); with\n"
    "                      --tle-prior use it as a prior when they agree\n"
    "  --tle-sat N, --tle-sigma R,T,N[,VR,VT,VN]  its satellite, its RTN sigmas\n"
    "                      (m, m/s; default 100,500,150,0.5,0.2,0.15)\n"
    "  --cpf FILE, --cpf-prior, --cpf-sigma ...  the same with an ILRS CPF\n"
    "                      prediction (default sigmas 2,10,2,0.011,0.0044,0.0022)\n"
    "  --min-max-el DEG    refuse a pass whose highest elevation is below DEG\n"
    "                      (default 15; 0 = never): its biases are not\n"
    "                      determined on one pass (link it: --mode linked)\n";

/* split from usage_text: C99 caps a literal at 4095 characters */
static const char usage_prep[] =
    "Preprocessing (seed 1.1; off unless one of these is given):\n"
    "  --config FILE       preprocessing configuration, INI, one section per step\n"
    "                      (every key: conf/selfcal.conf.example); runs the pipeline\n"
    "  --pipeline          run the pipeline with its defaults (standard atmosphere)\n"
    "  --prep SECTION.KEY=VALUE  set one configuration key, after --config\n"
    "                      (repeatable), e.g. --prep refraction.pressure_hpa=990\n"
    "  --no-unwrap, --no-noise, --no-outliers, --no-systematic, --no-timetag,\n"
    "  --no-refraction, --no-cutoff  switch one step off\n"
    "  --latency S         timing-chain latency to remove ([timetag] latency_s)\n"
    "  --met P_HPA,T_C,RH_PCT  surface pressure, temperature, humidity\n"
    "  --met-file FILE     a meteorology series (utc,pressure_hpa,temperature_c,\n"
    "                      rh_percent): each point refracted with the record in\n"
    "                      force at its tag (at most 900 s away)\n"
    "  --refraction-model ray|formula  ray-traced table (default) or P.834 +\n"
    "                      Saastamoinen\n"
    "  --cutoff DEG        low-elevation cut-off ([cutoff] min_el_deg, default 5)\n"
    "  --outlier-k K       k-sigma of the outlier test (default 5)\n"
    "  The pipeline runs before each solve; the refraction is redone with the\n"
    "  estimated E0 and R0 until no bias moves by more than [pipeline]\n"
    "  round_tol_sigma (0.01) formal sigma, at most [pipeline] iterations\n"
    "  rounds (10).\n"
    "  --normal-points S[,MIN_OBS]  solve a pass of more than MIN_OBS samples\n"
    "                      (default 20000, as selfcald) from normal points of\n"
    "                      S seconds (default off; selfcald: 1 s)\n";

/* split from usage_text: C99 caps a literal at 4095 characters */
static const char usage_input[] =
    "Input: FILE is a plain observation CSV, a CCSDS TDM (KVN; detected by\n"
    "its first keyword CCSDS_TDM_VERS; docs/tdm.md) or a unit capture\n"
    "(\"# selfcal-capture 1\"; decoded by the daemon's own chain,\n"
    "docs/wire-protocols.md)\n"
    "  --tdm-range half|round-trip  what a two-way TDM RANGE holds (default half)\n"
    "  --csv-map MAP       a station's own CSV through a column mapping, e.g.\n"
    "                      'time=UTC range=R:km az=AZ:mil el=EL:deg' (@FILE: from\n"
    "                      a file; docs/obs-format.md)\n"
    "  --arc-gap S         a gap between tags longer than S seconds ends an arc\n"
    "                      (pass); default the longer of 60 s and 10 median\n"
    "                      sampling intervals.  A file holding several arcs is\n"
    "                      listed and each arc solved on its own (too short\n"
    "                      ones skipped, with the reason); the multi-arc modes\n"
    "                      solve them together\n"
    "Several files (the multi-arc modes, docs/multiarc.md):\n"
    "  --mode linked|indep --radar NAME=LAT,LON,H[,ref][,dt] ... \\\n"
    "      --obs FILE@RADAR@SATELLITE ...   (with --gravity, --no-sun-moon,\n"
    "      --no-light-time, --sigma, --eop, --polar-motion, --dut1, --arc-gap, --json);\n"
    "      a file of several arcs gives several arcs of its satellite\n"
    "Output:\n"
    "  --json OUT          write the JSON report to OUT ('-' = stdout)\n"
    "  --report DIR        write DIR/report.json and DIR/report.html (plots)\n"
    "  --oem FILE, --opm FILE  the estimated orbit as a CCSDS OEM (over the pass,\n"
    "                      every --oem-step S, default 10) or OPM (at T0), with\n"
    "                      the covariance at T0; --orbit-frame gcrf|itrf (gcrf)\n"
    "  --report-full       report.json with every observation (default: at most\n"
    "                      5000 per series, the edited ones and extremes kept)\n"
    "  -q, --quiet         no summary on stdout\n"
    "  -h, --help          this text;  --version  the version\n"
    "\n"
    "Exit status: 0 converged; 1 bad input data; 2 usage error; 3 not\n"
    "converged; 4 ill-posed (unobservable or ill-conditioned); 5 too few\n"
    "usable observations; 6 internal error.\n";

typedef struct {
    int have_station;
    double station[3];
    int gravity, sun_moon, light_time, tag, frame_model, quiet;
    sc_prop_method method;
    double step_s, pole_arcsec[2], dut1_s;
    double sigma[3], prior[6];
    int have_prior, weights_from_data, estimate_dt, max_iter;
    double edit_k;
    double min_max_el_deg;        /* refuse lower passes (sc_est_config) */
    double arc_gap_s;             /* 0: sc_arc_gap_default */
    const char *leap_path, *json_path, *file, *report_dir;
    int tdm_range;                /* tdm_range_conv */
    double np_bin_s;              /* --normal-points: 0 off */
    long np_min_obs;
    int tag_given;
    int report_full;              /* --report-full: report.json in full */
    const char *eop_path;         /* --eop */
    const char *met_path;         /* --met-file */
    const char *oem_path, *opm_path;  /* --oem, --opm */
    int orbit_frame;              /* --orbit-frame: NDM_GCRF / NDM_ITRF */
    double oem_step_s;            /* --oem-step */
    int pole_given, dut1_given;   /* --polar-motion, --dut1 (override --eop) */
    const char *tle_path;         /* --tle, or --cpf (ref_kind) */
    int ref_kind;                 /* TLEORBIT_TLE / TLEORBIT_CPF */
    long tle_sat;                 /* --tle-sat (-1: the file's one satellite) */
    int tle_prior, have_tle_sig;  /* --tle-prior, --tle-sigma given */
    double tle_sig[6];
    prepopts pp;                  /* the preprocessing options (passsetup.h) */
} replay_opts;

static void
opts_defaults(replay_opts *o)
{
    memset(o, 0, sizeof(*o));
    o->gravity = MODELS_FIELD20;
    o->sun_moon = 1;
    o->light_time = 1;
    o->method = SC_PROP_RKF78;
    o->step_s = 5.0;
    o->sigma[0] = 5.0;
    o->sigma[1] = o->sigma[2] = 0.14;
    o->edit_k = 5.0;
    o->max_iter = 30;
    o->min_max_el_deg = 15.0;
    o->np_min_obs = 20000;
    o->tle_sat = -1;
    o->oem_step_s = 10.0;
}

static int
set_value(void *ctx, const char *opt, const char *v)
{
    replay_opts *o = ctx;
    int m;
    if (!strcmp(opt, "--station")) {
        o->have_station = 1;
        return cli_parse_list(opt, v, 3, 3, o->station, "LAT_DEG,LON_DEG,H_M") < 0 ? -1 : 0;
    }
    if (!strcmp(opt, "--gravity"))
        return cli_parse_choice(opt, v, models_gravity_names, MODELS_N_GRAVITY, &o->gravity);
    if (!strcmp(opt, "--propagator")) {
        if (cli_parse_choice(opt, v, models_prop_names, MODELS_N_PROP, &m) < 0)
            return -1;
        if (m == SC_PROP_TWO_BODY)
            return cli_usage_error("%s: use --gravity two-body for analytic propagation", opt);
        o->method = (sc_prop_method)m;
        return 0;
    }
    if (!strcmp(opt, "--step"))
        return cli_parse_double(opt, v, &o->step_s);
    if (!strcmp(opt, "--tag"))
        return (o->tag_given = 1), cli_parse_choice(opt, v, models_tag_names, MODELS_N_TAG, &o->tag);
    if (!strcmp(opt, "--frame-model"))
        return cli_parse_choice(opt, v, models_frame_names, MODELS_N_FRAME, &o->frame_model);
    if (!strcmp(opt, "--polar-motion"))
        return o->pole_given = 1,
               cli_parse_list(opt, v, 2, 2, o->pole_arcsec, "XP_ARCSEC,YP_ARCSEC") < 0 ? -1 : 0;
    if (!strcmp(opt, "--dut1"))
        return o->dut1_given = 1, cli_parse_double(opt, v, &o->dut1_s);
    if (!strcmp(opt, "--eop"))
        return (o->eop_path = v), 0;
    if (!strcmp(opt, "--met-file"))
        return (o->met_path = v), (o->pp.prep = 1), 0;
    if (!strcmp(opt, "--leap-seconds"))
        return (o->leap_path = v), 0;
    if (!strcmp(opt, "--sigma"))
        return cli_parse_list(opt, v, 3, 3, o->sigma, "R_M,A_MRAD,E_MRAD") < 0 ? -1 : 0;
    if (!strcmp(opt, "--prior")) {
        o->have_prior = 1;
        return cli_parse_list(opt, v, 6, 6, o->prior, "R_M,A_MRAD,E_MRAD,SR_M,SA_MRAD,SE_MRAD") < 0 ? -1 : 0;
    }
    if (!strcmp(opt, "--tle") || !strcmp(opt, "--cpf")) {
        int kind = opt[2] == 'c' ? TLEORBIT_CPF : TLEORBIT_TLE;
        if (o->tle_path && o->ref_kind != kind)
            return cli_usage_error("--tle and --cpf: one reference orbit at a time");
        o->ref_kind = kind;
        return (o->tle_path = v), 0;
    }
    if (!strcmp(opt, "--oem"))
        return (o->oem_path = v), 0;
    if (!strcmp(opt, "--opm"))
        return (o->opm_path = v), 0;
    if (!strcmp(opt, "--orbit-frame")) {
        static const char *const fr[] = {"gcrf", "itrf"};
        return cli_parse_choice(opt, v, fr, 2, &o->orbit_frame);
    }
    if (!strcmp(opt, "--oem-step")) {
        if (cli_parse_double(opt, v, &o->oem_step_s) < 0)
            return -1;
        return o->oem_step_s >= 0.1 && o->oem_step_s <= 3600.0
               ? 0 : cli_usage_error("%s: expected 0.1 .. 3600 s", opt);
    }
    if (!strcmp(opt, "--tle-sat")) {
        unsigned long u;
        if (cli_parse_ulong(opt, v, &u) < 0)
            return -1;
        return u > 339999ul ? cli_usage_error("%s: a catalogue number is at most 339999", opt)
                            : (o->tle_sat = (long)u, 0);
    }
    if (!strcmp(opt, "--tle-sigma") || !strcmp(opt, "--cpf-sigma")) {
        double d[6] = TLEORBIT_SIG_POS_DEFAULT_VEL, dc[6] = TLEORBIT_CPF_SIG_DEFAULT;
        int k, nv;
        if (opt[2] == 'c')
            memcpy(d, dc, sizeof d);
        nv = cli_parse_list(opt, v, 3, 6, d, "R,T,N[,VR,VT,VN]");
        if (nv < 0)
            return -1;
        if (nv != 3 && nv != 6)
            return cli_usage_error("%s: three position sigmas, or six with the velocities", opt);
        for (k = 0; k < 6; k++)
            if (!(d[k] > 0.0) || !isfinite(d[k]))
                return cli_usage_error("%s: every sigma must be > 0", opt);
        memcpy(o->tle_sig, d, sizeof d);
        o->have_tle_sig = 1;
        return 0;
    }
    if (!strcmp(opt, "--edit-k"))
        return cli_parse_double(opt, v, &o->edit_k);
    if (!strcmp(opt, "--max-iter"))
        return cli_parse_int(opt, v, 1, 1000, &o->max_iter);
    if (!strcmp(opt, "--min-max-el")) {
        if (cli_parse_double(opt, v, &o->min_max_el_deg) < 0)
            return -1;
        return o->min_max_el_deg >= 0.0 && o->min_max_el_deg <= 90.0
               ? 0 : cli_usage_error("--min-max-el: expected 0..90 degrees");
    }
    if (!strcmp(opt, "--json"))
        return (o->json_path = v), 0;
    if (!strcmp(opt, "--report"))
        return (o->report_dir = v), 0;
    if (!strcmp(opt, "--csv-map"))
        return obsinput_csvmap_option(v);
    if (!strcmp(opt, "--arc-gap")) {
        if (cli_parse_double(opt, v, &o->arc_gap_s) < 0)
            return -1;
        if (!(o->arc_gap_s > 0.0) || !isfinite(o->arc_gap_s))
            return cli_usage_error("%s: expected a gap > 0 s, got '%s'", opt, v);
        return 0;
    }
    if (!strcmp(opt, "--normal-points")) {
        double v2[2] = {0.0, 20000.0};
        if (cli_parse_list(opt, v, 1, 2, v2, "S[,MIN_OBS]") < 0)
            return -1;
        if (!(v2[0] >= 0.0 && v2[0] <= 60.0) || !(v2[1] >= 0.0 && v2[1] <= 2e6))
            return cli_usage_error("%s: expected S in 0..60 s, MIN_OBS in 0..2000000", opt);
        o->np_bin_s = v2[0];
        o->np_min_obs = (long)v2[1];
        return 0;
    }
    if (!strcmp(opt, "--tdm-range")) {
        static const char *const conv[] = {"half", "round-trip"};
        return cli_parse_choice(opt, v, conv, 2, &o->tdm_range);
    }
    {
        int st = prepopts_value(&o->pp, opt, v);   /* passsetup.h */
        return st == 1 ? cli_usage_error("unknown option '%s'", opt) : st;
    }
}

static int
set_flag(replay_opts *o, const char *opt)
{
    if (!strcmp(opt, "--no-sun-moon"))
        o->sun_moon = 0;
    else if (!strcmp(opt, "--no-light-time"))
        o->light_time = 0;
    else if (!strcmp(opt, "--weights-from-data"))
        o->weights_from_data = 1;
    else if (!strcmp(opt, "--estimate-dt"))
        o->estimate_dt = 1;
    else if (!strcmp(opt, "--report-full"))
        o->report_full = 1;
    else if (!strcmp(opt, "--tle-prior") || !strcmp(opt, "--cpf-prior"))
        o->tle_prior = 1;
    else if (!strcmp(opt, "-q") || !strcmp(opt, "--quiet"))
        o->quiet = 1;
    else
        return prepopts_flag(&o->pp, opt);
    return 0;
}

static const cli_opt replay_options[] = {
    {"--station", 0, CLI_VALUE}, {"--gravity", 0, CLI_VALUE}, {"--propagator", 0, CLI_VALUE},
    {"--step", 0, CLI_VALUE}, {"--tag", 0, CLI_VALUE}, {"--frame-model", 0, CLI_VALUE},
    {"--polar-motion", 0, CLI_VALUE}, {"--dut1", 0, CLI_VALUE}, {"--eop", 0, CLI_VALUE},
    {"--met-file", 0, CLI_VALUE}, {"--leap-seconds", 0, CLI_VALUE}, {"--sigma", 0, CLI_VALUE},
    {"--prior", 0, CLI_VALUE}, {"--tle", 0, CLI_VALUE}, {"--cpf", 0, CLI_VALUE},
    {"--oem", 0, CLI_VALUE}, {"--opm", 0, CLI_VALUE}, {"--orbit-frame", 0, CLI_VALUE},
    {"--oem-step", 0, CLI_VALUE}, {"--tle-sat", 0, CLI_VALUE}, {"--tle-sigma", 0, CLI_VALUE},
    {"--cpf-sigma", 0, CLI_VALUE}, {"--edit-k", 0, CLI_VALUE}, {"--max-iter", 0, CLI_VALUE},
    {"--min-max-el", 0, CLI_VALUE}, {"--json", 0, CLI_VALUE}, {"--report", 0, CLI_VALUE},
    {"--csv-map", 0, CLI_VALUE}, {"--arc-gap", 0, CLI_VALUE},
    {"--normal-points", 0, CLI_VALUE}, {"--tdm-range", 0, CLI_VALUE},
    {"--no-sun-moon", 0, CLI_FLAG}, {"--no-light-time", 0, CLI_FLAG},
    {"--weights-from-data", 0, CLI_FLAG}, {"--estimate-dt", 0, CLI_FLAG},
    {"--report-full", 0, CLI_FLAG}, {"--tle-prior", 0, CLI_FLAG}, {"--cpf-prior", 0, CLI_FLAG},
    {"--quiet", 'q', CLI_FLAG}, PREPOPTS_CLI_OPTIONS, CLI_OPT_END};

static int
on_option(void *ctx, const char *opt, const char *v)
{
    replay_opts *o = ctx;
    if (!opt) {
        if (o->file)
            return cli_usage_error("more than one input file ('%s', '%s')", o->file, v);
        o->file = v;
        return 0;
    }
    if (!v)
        return set_flag(o, opt) < 0 ? -1 : 0;
    return set_value(o, opt, v);
}

/* returns CLI_RUN, CLI_HELP, CLI_VERSION (printed) or -1 (usage error) */
static int
parse_args(int argc, char **argv, replay_opts *o)
{
    int st = cli_parse(argc, argv, replay_options, on_option, o);
    if (st != CLI_RUN)
        return st;
    if (!o->file)
        return cli_usage_error("no input FILE");
    if (!(o->sigma[0] > 0 && o->sigma[1] > 0 && o->sigma[2] > 0))
        return cli_usage_error("--sigma: every sigma must be > 0");
    if (o->have_prior && !(o->prior[3] > 0 && o->prior[4] > 0 && o->prior[5] > 0))
        return cli_usage_error("--prior: the three sigmas must be > 0");
    if ((o->tle_prior || o->have_tle_sig || o->tle_sat >= 0) && !o->tle_path)
        return cli_usage_error("--tle-prior, --tle-sat, --tle-sigma (--cpf-...) need --tle FILE "
                               "(--cpf FILE)");
    if (!(o->edit_k == 0 || o->edit_k >= 2))
        return cli_usage_error("--edit-k: expected 0 (off) or a value >= 2");
    /* 10 ms already costs 35 s on the demo pass with RK4, and 1e-6 s ended
     * in a misleading "observations out of order"; the EOP bounded as the
     * simulator bounds them (|UT1 - UTC| < 0.9 s by definition, the pole
     * within 1 arcsec): 1e300 was an "internal" exit 6 */
    if (!(o->step_s >= 0.01 && o->step_s <= 120))
        return cli_usage_error("--step: expected a value in [0.01, 120] s, got %g", o->step_s);
    if (!(fabs(o->dut1_s) < 1.0))
        return cli_usage_error("--dut1: UT1 - UTC must be within 1 s, got %g", o->dut1_s);
    if (!(fabs(o->pole_arcsec[0]) <= 10.0 && fabs(o->pole_arcsec[1]) <= 10.0))
        return cli_usage_error("--polar-motion: pole coordinates must be within 10 arcsec");
    return 0;
}

/* everything one solve needs, kept off the stack */
typedef struct {
    replay_opts o;
    sc_leap_table lt;
    int use_lt;
    obsfile_data d;
    sc_station st;
    sc_iframe fr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_est_config ec;
    int status;
    double half_span_s;
    prepconf pc;                  /* preprocessing (o.pp.prep) */
    sc_pass_config pcfg;          /* the recipe sc_pass_solve runs */
    sc_pass_result pr;            /* what it returned (pr.est: the estimate) */
    void *work;                   /* its workspace */
    /* the file's arcs (passes): each solved on its own when several */
    obsfile_data all;             /* the whole file (r->d holds one arc) */
    double arc_gap_s;
    int n_arcs, arc;              /* arc: the one being solved, 0-based */
    sc_arc_span arcs[MAX_FILE_ARCS];
    char skip[MAX_FILE_ARCS][120];   /* why an arc was not solved, "" */
    int arc_exit[MAX_FILE_ARCS];
    eopopt eo;                    /* --eop */
    metfile met;                  /* --met-file */
    tleorbit tle;                 /* --tle: the TLE ... */
    tleorbit_check tc;            /* ... against this pass */
    int have_tc;
} replay;

static int
load_station(replay *r)
{
    double lat, lon, h;
    const obsfile_meta *m = &r->d.meta;
    if (r->o.have_station) {
        lat = r->o.station[0]; lon = r->o.station[1]; h = r->o.station[2];
    } else if (obsfile_meta_number(m, "station", "lat_deg", &lat) == 0 &&
               obsfile_meta_number(m, "station", "lon_deg", &lon) == 0 &&
               obsfile_meta_number(m, "station", "h_m", &h) == 0) {
        /* from the file's own header */
    } else {
        fprintf(stderr, PROG ": %s: no station: give --station LAT_DEG,LON_DEG,H_M "
                "(the file has no '# station: lat_deg=.. lon_deg=.. h_m=..' line)\n", r->o.file);
        return -1;
    }
    if (fabs(lat) > 90.0 || fabs(lon) > 360.0 || h < -1000.0 || h > 10000.0) {
        fprintf(stderr, PROG ": station %.9g,%.9g,%.9g out of range (lat [-90,90], "
                "lon [-360,360] deg, h [-1000,10000] m)\n", lat, lon, h);
        return -1;
    }
    r->o.station[0] = lat; r->o.station[1] = lon; r->o.station[2] = h;
    if (sc_station_init(&r->st, lat * SC_DEG_RAD, lon * SC_DEG_RAD, h, 0.0, 0.0) < 0) {
        fprintf(stderr, PROG ": station at latitude %.9g deg: at a pole the station frame's "
                "azimuth is undefined (sc_station_init note 3)\n", lat);
        return -1;
    }
    return 0;
}

/* the single-pass recipe's choices (passsetup.h, shared with
 * selfcal-campaign) from the options */
static void
to_setup(const replay_opts *o, passsetup_opts *p)
{
    memset(p, 0, sizeof *p);
    p->gravity = o->gravity;
    p->sun_moon = o->sun_moon;
    p->light_time = o->light_time;
    p->tag = o->tag;
    p->frame_model = o->frame_model;
    p->method = (int)o->method;
    p->step_s = o->step_s;
    memcpy(p->pole_arcsec, o->pole_arcsec, sizeof p->pole_arcsec);
    p->dut1_s = o->dut1_s;
    memcpy(p->sigma, o->sigma, sizeof p->sigma);
    p->weights_from_data = o->weights_from_data;
    p->estimate_dt = o->estimate_dt;
    p->max_iter = o->max_iter;
    p->edit_k = o->edit_k;
    p->min_max_el_deg = o->min_max_el_deg;
    p->have_prior = o->have_prior;
    memcpy(p->prior, o->prior, sizeof p->prior);
    p->np_bin_s = o->np_bin_s;
    p->np_min_obs = o->np_min_obs;
}

/* T0 at mid-pass, the frame and the force model around it */
static int
setup_models(replay *r)
{
    passsetup_opts po;
    to_setup(&r->o, &po);
    return passsetup_models(&po, r->use_lt ? &r->lt : NULL, r->d.obs, (int)r->d.n, &r->fr,
                            &r->field, &r->fm, &r->half_span_s);
}

static void
setup_estimator(replay *r)
{
    passsetup_opts po;
    to_setup(&r->o, &po);
    passsetup_estimator(&po, &r->fm, r->o.pp.prep ? &r->pc : NULL, &r->ec, &r->pcfg);
}


static void
print_summary(const replay *r)
{
    const sc_est_result *e = &r->pr.est;
    char t0[64], w[REPORT_WARN_MAX][REPORT_WARN_LEN];
    int k, nw = report_warning_texts(e, w, REPORT_WARN_MAX);
    obsfile_format_utc(r->use_lt ? &r->lt : NULL, r->fr.t0, t0, sizeof(t0));
    printf("%s: %zu observations, T0 %s, %s after %d iterations (%s)\n", r->o.file,
           r->d.n, t0, e->converged ? "converged" : "NOT converged", e->iterations,
           sc_strerror(r->status));
    printf("  range bias     R0 = %+14.4f m     +- %.4f m\n", e->bias[0], e->sigma[6]);
    printf("  azimuth bias   A0 = %+14.6f mrad  +- %.6f mrad\n", e->bias[1] * 1e3, e->sigma[7] * 1e3);
    printf("  elevation bias E0 = %+14.6f mrad  +- %.6f mrad\n", e->bias[2] * 1e3, e->sigma[8] * 1e3);
    if (e->np > 9)
        printf("  time-tag bias  dT = %+14.9f s     +- %.9f s\n", e->bias[3], e->sigma[9]);
    printf("  residual rms: %.4f m, %.6f mrad, %.6f mrad; used %d/%d/%d, edited %d/%d/%d\n",
           e->rms[0], e->rms[1] * 1e3, e->rms[2] * 1e3, e->n_used[0], e->n_used[1],
           e->n_used[2], e->n_edited[0], e->n_edited[1], e->n_edited[2]);
    printf("  variance factor %.4g, rcond %.2e; bias-orbit correlation R0 %.3f A0 %.3f E0 %.3f\n",
           e->sigma0_sq, e->rcond, e->bias_orbit_corr[0], e->bias_orbit_corr[1],
           e->bias_orbit_corr[2]);
    for (k = 0; k < nw; k++)
        printf("  warning: %s\n", w[k]);
    printf("  corrections to apply (-bias): range %+.4f m, azimuth %+.6f mrad, elevation %+.6f mrad\n",
           -e->bias[0], -e->bias[1] * 1e3, -e->bias[2] * 1e3);
}

static void
json_model(jsonw *w, const replay *r)
{
    jsonw_object(w, "model");
    jsonw_str(w, "gravity", models_gravity_names[r->o.gravity]);
    jsonw_bool(w, "sun_moon", r->o.sun_moon && r->o.gravity != MODELS_TWO_BODY);
    jsonw_str(w, "propagator", models_prop_names[r->o.gravity == MODELS_TWO_BODY
                                                 ? SC_PROP_TWO_BODY : r->o.method]);
    jsonw_bool(w, "light_time", r->o.light_time);
    jsonw_str(w, "time_tag", models_tag_names[r->o.tag]);
    jsonw_str(w, "frame_model", models_frame_names[r->o.frame_model]);
    jsonw_nums(w, "polar_motion_arcsec", r->o.pole_arcsec, 2);
    jsonw_num(w, "dut1_s", r->o.dut1_s);
    if (r->o.eop_path) {
        jsonw_str(w, "eop_file", r->o.eop_path);
        jsonw_str(w, "eop_quality", eop_quality_text(r->eo.last_quality));
    }
    jsonw_nums(w, "station_lat_lon_deg_h_m", r->o.station, 3);
    jsonw_nums(w, "sigma_weights_m_mrad_mrad", r->o.sigma, 3);
    jsonw_bool(w, "weights_from_data", r->o.weights_from_data);
    jsonw_bool(w, "estimate_time_tag_bias", r->o.estimate_dt);
    jsonw_num(w, "edit_k", r->o.edit_k);
    jsonw_end(w);
}

/* one arc of the file: where it lies, and why it was skipped */
static void
json_arc(jsonw *w, const replay *r, int a)
{
    const sc_arc_span *s = &r->arcs[a];
    char t[64];
    jsonw_int(w, "index", a + 1);
    obsfile_format_utc(r->use_lt ? &r->lt : NULL, s->t_start, t, sizeof t);
    jsonw_str(w, "t_start_utc", t);
    obsfile_format_utc(r->use_lt ? &r->lt : NULL, s->t_end, t, sizeof t);
    jsonw_str(w, "t_end_utc", t);
    jsonw_int(w, "n_obs", s->n);
    jsonw_num(w, "duration_s", s->duration_s);
    jsonw_num(w, "max_elevation_deg", s->max_el_rad / SC_DEG_RAD);
    jsonw_num(w, "gap_before_s", s->gap_before_s);
    jsonw_bool(w, "solved", !r->skip[a][0]);
    jsonw_str(w, "skipped_because", r->skip[a]);
}

/* the estimate's members (an object open in w): the shared estimate block
 * (report.h, docs/report-schema.md), then the preprocessing */
static void
json_estimate(jsonw *w, const replay *r)
{
    report_json_estimate(w, &r->pr.est, r->status, &r->fr, r->use_lt ? &r->lt : NULL, NULL, 0);
    if (r->have_tc)
        tleorbit_json(w, &r->tle, &r->tc);
    if (r->o.pp.prep) {
        pipeline_json_result(w, "preprocessing", &r->pr, &r->pcfg);
    } else {
        jsonw_object(w, "preprocessing");
        jsonw_bool(w, "enabled", 0);
        jsonw_end(w);
    }
}

/* a file of one arc: the estimate at the top level, and the arc */
static void
write_json(FILE *f, const replay *r)
{
    jsonw w;
    jsonw_init(&w, f);
    jsonw_object(&w, NULL);
    report_json_head(&w, "estimate");
    jsonw_str(&w, "tool", PROG " " SELFCAL_VERSION_STRING);
    jsonw_str(&w, "source", r->o.file);
    jsonw_int(&w, "exit_code", replay_exit_code(r->status));
    json_estimate(&w, r);
    json_model(&w, r);
    jsonw_num(&w, "arc_gap_s", r->arc_gap_s);
    jsonw_array(&w, "arcs");
    jsonw_object(&w, NULL);
    json_arc(&w, r, 0);
    jsonw_end(&w);
    jsonw_end(&w);
    jsonw_end(&w);
    fputc('\n', f);
}

static int
load_input(replay *r)
{
    obsinput_info info;
    char msg[512];
    /* the data's dates decide the leap-second warning (n_leap_stale
     * below), not today's */
    int st = leapfile_load(r->o.leap_path, 0, &r->lt, &r->use_lt, msg, sizeof(msg));
    if (st == LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return EX_DATA;
    }
    if (msg[0])
        fprintf(stderr, PROG ": warning: %s\n", msg);
    /* CSV, TDM or capture: tools/common/obsinput.c */
    if (obsinput_read(PROG, r->o.file, r->use_lt ? &r->lt : NULL, r->o.tdm_range, &r->d,
                      &info) < 0)
        return EX_DATA;
    if (info.have_tag && !r->o.tag_given)
        r->o.tag = info.tag_ref;
    if (r->d.n_leap_stale > 0)
        fprintf(stderr, PROG ": warning: %d time tags past the leap-second table's "
                "validity: no new leap second assumed\n", r->d.n_leap_stale);
    return load_station(r) < 0 ? EX_DATA : EX_OK;
}

static int
write_report(const replay *r)
{
    cli_out out;
    if (!r->o.json_path)
        return EX_OK;
    if (cli_out_open(&out, r->o.json_path) < 0)
        return EX_DATA;
    write_json(out.f, r);
    if (cli_out_close(&out, 1) < 0)   /* says what failed */
        return EX_DATA;
    return EX_OK;
}

static int
write_html_report(const replay *r, const char *dir)
{
    report_input in;
    char msg[512], model[256];
    if (!dir)
        return EX_OK;
    snprintf(model, sizeof(model), "gravity %s%s, %s, %s light time, tag at %s, frames %s",
             models_gravity_names[r->o.gravity],
             r->o.sun_moon && r->o.gravity != MODELS_TWO_BODY ? " + Sun + Moon" : "",
             models_prop_names[r->ec.prop.method], r->o.light_time ? "two-way" : "no",
             models_tag_names[r->o.tag], models_frame_names[r->o.frame_model]);
    memset(&in, 0, sizeof(in));
    in.tool = PROG " " SELFCAL_VERSION_STRING;
    in.source = r->o.file;
    in.lt = r->use_lt ? &r->lt : NULL;
    memcpy(in.station_llh, r->o.station, sizeof(in.station_llh));
    in.st = &r->st;
    in.fr = &r->fr;
    in.ec = &r->ec;
    in.obs = r->pr.solved;
    in.n = r->pr.n_solved;
    in.res = &r->pr.est;
    in.status = r->status;
    in.edit = r->pr.edit;
    in.model_text = model;
    in.full_series = r->o.report_full;
    /* the true biases a simulated file's header states ("# bias:") */
    in.have_truth = report_truth_from_meta(&r->d.meta, in.truth_bias) == 0;
    if (report_write(dir, &in, msg, sizeof(msg)) < 0) {
        fprintf(stderr, PROG ": %s\n", msg);
        return EX_DATA;
    }
    return EX_OK;
}

/* the configuration: file, then the command line's settings in order;
 * the station's height and latitude for the refraction unless given
 * (passsetup_prep) */
static int
setup_prep(replay *r)
{
    int st = passsetup_prep(PROG, &r->o.pp, r->o.pp.config, r->o.sigma, r->o.station, &r->pc);
    if (st != 0)
        return st == 1 ? EX_DATA : EX_USAGE;
    if (r->pc.have_tag && !r->o.tag_given)
        r->o.tag = (int)r->pc.prep.time.tag_ref;
    return EX_OK;
}

/* the pass through sc_pass_solve (preprocessing and solve rounds, the
 * refraction redone at the estimated E0 and R0 until the biases settle;
 * without the pipeline one solve) */
static int
solve(replay *r)
{
    size_t size = sc_pass_work_size(&r->pcfg, &r->ec, r->d.obs, (int)r->d.n);
    free(r->work);
    if (!size || !(r->work = malloc(size))) {
        r->work = NULL;
        fprintf(stderr, PROG ": %s\n", size ? "out of memory" : "observations out of order");
        return size ? EX_INTERNAL : EX_DATA;
    }
    r->status = sc_pass_solve(&r->pcfg, &r->ec, &r->st, &r->fr, r->d.obs, (int)r->d.n, r->work,
                              size, &r->pr);
    if (r->pr.stage == SC_PASS_STAGE_PREP || r->pr.stage == SC_PASS_STAGE_NPOINT) {
        fprintf(stderr, PROG ": %s: %s: %s\n", r->o.file, r->pr.why, sc_strerror(r->status));
        return EX_DATA;
    }
    return EX_OK;
}

/* --tle: the TLE against the pass's own orbit, then (--tle-prior) the
 * pass solved again with it as a prior, when they agree (tleorbit.h) */
static int
tle_pass(replay *r)
{
    char err[300];
    int st;
    r->have_tc = 0;
    if (!r->o.tle_path || r->status < 0)
        return EX_OK;
    tleorbit_free(&r->tle);
    st = r->o.ref_kind == TLEORBIT_CPF
         ? tleorbit_load_cpf(&r->tle, r->o.tle_path, r->use_lt ? &r->lt : NULL, r->fr.t0,
                             r->o.dut1_s, r->o.pole_arcsec[0] * SC_ARCSEC_RAD,
                             r->o.pole_arcsec[1] * SC_ARCSEC_RAD, err, sizeof err)
         : tleorbit_load(&r->tle, r->o.tle_path, r->o.tle_sat, r->use_lt ? &r->lt : NULL,
                         r->fr.t0, r->o.dut1_s, r->o.pole_arcsec[0] * SC_ARCSEC_RAD,
                         r->o.pole_arcsec[1] * SC_ARCSEC_RAD, err, sizeof err);
    if (st < 0) {
        fprintf(stderr, PROG ": --%s %s\n", r->o.ref_kind == TLEORBIT_CPF ? "cpf" : "tle", err);
        return EX_DATA;
    }
    if (r->o.have_tle_sig) {
        memcpy(r->tle.sig_pos, r->o.tle_sig, sizeof r->tle.sig_pos);
        memcpy(r->tle.sig_vel, r->o.tle_sig + 3, sizeof r->tle.sig_vel);
    }
    if ((st = tleorbit_compare(&r->tle, &r->fr, &r->ec, &r->pr.est,
                               sc_time_diff(r->d.obs[0].t, r->fr.t0),
                               sc_time_diff(r->d.obs[r->d.n - 1].t, r->fr.t0), &r->tc)) < 0) {
        fprintf(stderr, PROG ": %s: the %s does not reach this pass: %s\n", r->o.tle_path,
                tleorbit_kind_name(&r->tle), sc_strerror(st));
        return EX_DATA;
    }
    r->have_tc = 1;
    if (!r->tc.consistent)
        fprintf(stderr, PROG ": warning: %s: the %s disagrees with the pass's own orbit "
                "(chi2 %.1f > %.2f: %+.1f m radial, %+.1f m along-track, %+.1f m cross-track "
                "at T0)%s\n", r->o.tle_path, tleorbit_kind_name(&r->tle), r->tc.chi2, TLEORBIT_CHI2_MAX, r->tc.d_rtn[0],
                r->tc.d_rtn[1], r->tc.d_rtn[2], r->o.tle_prior ? ": not used as a prior" : "");
    if (!r->o.tle_prior || !r->tc.consistent)
        return EX_OK;
    if ((st = tleorbit_set_prior(&r->tle, &r->tc, &r->ec)) < 0) {
        fprintf(stderr, PROG ": --tle-prior: %s\n", sc_strerror(st));
        return EX_INTERNAL;
    }
    if ((st = solve(r)) != EX_OK)
        return st;
    r->tc.used = r->status >= 0;
    if (r->tc.used)
        tleorbit_sensitivity(&r->tle, &r->st, &r->ec, &r->pr.est, &r->tc);
    return EX_OK;
}

/* --eop: the pole and UT1 - UTC at this pass's T0, unless given on the
 * command line (eopopt.h) */
static int
eop_pass(replay *r)
{
    double half;
    sc_epoch t0;
    if (!r->o.eop_path)
        return EX_OK;
    if (!r->eo.path) {
        /* the command line's values, before any arc takes the file's */
        r->eo.path = r->o.eop_path;
        r->eo.pole_given = r->o.pole_given;
        r->eo.dut1_given = r->o.dut1_given;
        memcpy(r->eo.pole_arcsec, r->o.pole_arcsec, sizeof r->eo.pole_arcsec);
        r->eo.dut1_s = r->o.dut1_s;
    }
    if (sc_pass_frame_span(r->d.obs, (int)r->d.n, &t0, &half) < 0 ||
        eopopt_at(&r->eo, PROG, r->use_lt ? &r->lt : NULL, t0, &r->o.dut1_s,
                  &r->o.pole_arcsec[0], &r->o.pole_arcsec[1]) < 0)
        return EX_DATA;
    return EX_OK;
}

/* --met-file: the series for the refraction step (read once) */
static int
met_pass(replay *r)
{
    char err[400];
    const sc_prep_met *m;
    const char *src = r->o.met_path;
    int nm;
    if (r->o.met_path) {
        if (!r->met.rec && metfile_load(r->o.met_path, r->use_lt ? &r->lt : NULL, &r->met, err,
                                        sizeof err) < 0) {
            fprintf(stderr, PROG ": --met-file %s\n", err);
            return EX_DATA;
        }
        m = r->met.rec;
        nm = r->met.n;
    } else if (r->all.met || r->d.met) {
        /* a TDM's weather records */
        m = r->all.met ? r->all.met : r->d.met;
        nm = r->all.met ? r->all.n_met : r->d.n_met;
        src = "the TDM's weather records";
        if (!r->o.pp.prep) {
            fprintf(stderr, PROG ": note: %s: %d weather records not used: the refraction "
                    "step runs with --pipeline\n", r->o.file, nm);
            return EX_OK;
        }
    } else {
        return EX_OK;
    }
    {
        /* the series must cover the pass (the step's own rule, said here
         * with the times) */
        const sc_obs *a = &r->d.obs[0], *b = &r->d.obs[r->d.n - 1];
        int k = 0;
        double age0 = fabs(sc_time_diff(a->t, m[0].t)), age1;
        while (k + 1 < nm && sc_time_diff(b->t, m[k + 1].t) >= 0.0)
            k++;
        age1 = fabs(sc_time_diff(b->t, m[k].t));
        if ((sc_time_diff(a->t, m[0].t) < 0.0 && age0 > SC_PREP_MET_MAX_AGE_S) ||
            age1 > SC_PREP_MET_MAX_AGE_S) {
            char t0[64], t1[64];
            obsfile_format_utc(r->use_lt ? &r->lt : NULL, m[0].t, t0, sizeof t0);
            obsfile_format_utc(r->use_lt ? &r->lt : NULL, m[nm - 1].t, t1, sizeof t1);
            fprintf(stderr, PROG ": %s: its meteorology records (%s .. %s) do not cover the "
                    "pass: a tag is %.0f s from the record it would take (at most %.0f s)\n",
                    src, t0, t1, age0 > age1 ? age0 : age1, SC_PREP_MET_MAX_AGE_S);
            return EX_DATA;
        }
    }
    r->pcfg.prep.refr.met = m;
    r->pcfg.prep.refr.n_met = nm;
    return EX_OK;
}

/* one pass (r->d): preprocessing, models, solve, summary */
static int
solve_pass(replay *r)
{
    int ex, st;
    if (r->o.pp.prep && (ex = setup_prep(r)) != EX_OK)
        return ex;
    if ((ex = eop_pass(r)) != EX_OK)
        return ex;
    if ((st = setup_models(r)) < 0) {
        fprintf(stderr, PROG ": model set-up failed: %s\n", sc_strerror(st));
        return EX_INTERNAL;
    }
    setup_estimator(r);
    if ((ex = met_pass(r)) != EX_OK)
        return ex;
    if ((ex = solve(r)) != EX_OK)
        return ex;
    if ((ex = tle_pass(r)) != EX_OK)
        return ex;
    if (r->status < 0) {
        char arc[24] = "";
        if (r->n_arcs > 1)
            snprintf(arc, sizeof arc, ": arc %d", r->arc + 1);
        fprintf(stderr, PROG ": %s%s: %s: %s\n", r->o.file, arc,
                r->status == SC_ENOCONV ? "not converged" : "estimation failed",
                r->pr.why[0] ? r->pr.why : sc_strerror(r->status));
    }
    if (!r->o.quiet && (r->status >= 0 || r->status == SC_ENOCONV)) {
        print_summary(r);
        if (r->have_tc)
            tleorbit_print(stdout, &r->tle, &r->tc);
        if (r->pr.n_np > 0)
            pipeline_print_npoints(stdout, &r->pr, &r->pcfg, (long)r->d.n);
        if (r->o.pp.prep)
            pipeline_print_result(stdout, &r->pr, &r->pcfg);
    }
    return EX_OK;
}

/* the file's arcs, split at gaps longer than --arc-gap (or the default) */
static int
find_arcs(replay *r)
{
    sc_est_config dflt;
    int st, k;
    if (r->o.arc_gap_s > 0.0)
        r->arc_gap_s = r->o.arc_gap_s;
    else if (sc_arc_gap_default(r->d.obs, (long)r->d.n, &r->arc_gap_s) < 0)
        r->arc_gap_s = SC_ARC_GAP_MIN_S;
    st = sc_arc_split(r->d.obs, (long)r->d.n, r->arc_gap_s, r->arcs, MAX_FILE_ARCS, &r->n_arcs);
    if (st == SC_EFULL) {
        fprintf(stderr, PROG ": %s: %d arcs at gaps > %g s, more than the %d one run takes: "
                "split the file, or give a longer --arc-gap\n", r->o.file, r->n_arcs,
                r->arc_gap_s, MAX_FILE_ARCS);
        return EX_DATA;
    }
    if (st < 0 || r->n_arcs < 1) {
        fprintf(stderr, PROG ": %s: no observations in time order\n", r->o.file);
        return EX_DATA;
    }
    sc_est_defaults(&dflt);
    for (k = 0; k < r->n_arcs; k++) {
        r->skip[k][0] = '\0';
        if (r->n_arcs > 1)
            obsfile_arc_unusable(r->d.obs, &r->arcs[k], dflt.min_obs, dflt.min_arc_s,
                                 r->o.min_max_el_deg * SC_DEG_RAD, r->skip[k],
                                 sizeof r->skip[k]);
    }
    return EX_OK;
}

/* the arc listing on stderr: "FILE: 2 arcs found (gaps > 60 s): ..." */
static void
print_arcs(const replay *r)
{
    int k, n_ok = 0;
    for (k = 0; k < r->n_arcs; k++)
        n_ok += !r->skip[k][0];
    fprintf(stderr, PROG ": %s: %d arcs found (gaps > %g s); %d solved each on its own "
            "(--mode indep or linked solves them together):\n", r->o.file, r->n_arcs,
            r->arc_gap_s, n_ok);
    for (k = 0; k < r->n_arcs; k++) {
        char t[200];
        obsfile_arc_text(r->use_lt ? &r->lt : NULL, &r->arcs[k], t, sizeof t);
        fprintf(stderr, "  arc %d: %s%s%s\n", k + 1, t, r->skip[k][0] ? ": skipped, " : "",
                r->skip[k]);
    }
}

/* arc k of the whole file into r->d */
static int
take_arc(replay *r, int k)
{
    const sc_arc_span *a = &r->arcs[k];
    sc_obs *o = malloc((size_t)a->n * sizeof *o);
    if (!o)
        return -1;
    memcpy(o, r->all.obs + a->first, (size_t)a->n * sizeof *o);
    free(r->d.obs);
    r->d.obs = o;
    r->d.n = r->d.cap = (size_t)a->n;
    r->arc = k;
    return 0;
}

/*
 * A file of several arcs: each usable arc solved on its own, its summary
 * headed "arc K/N"; the JSON lists the arcs, each solved one with its
 * estimate; --report DIR writes DIR/arc-K/.  Exit status: that of the
 * first solved arc that did not succeed, 0 when all did, 5 when none
 * could be solved.
 */
static int
solve_arcs(replay *r, FILE *jf, int *json_done)
{
    jsonw w;
    int k, ex, first_bad = EX_OK, n_solved = 0, have_est = 0;
    print_arcs(r);
    r->all = r->d;                 /* the whole file; r->d gets one arc at a time */
    r->d.obs = NULL;
    r->d.met = NULL;               /* r->all owns the file's meteorology */
    r->d.n_met = 0;
    r->d.n = r->d.cap = 0;
    if (jf) {
        jsonw_init(&w, jf);
        jsonw_object(&w, NULL);
        report_json_head(&w, "arcs");
        jsonw_str(&w, "tool", PROG " " SELFCAL_VERSION_STRING);
        jsonw_str(&w, "source", r->o.file);
        jsonw_num(&w, "arc_gap_s", r->arc_gap_s);
        jsonw_array(&w, "arcs");
    }
    for (k = 0; k < r->n_arcs; k++) {
        r->arc_exit[k] = EX_NODATA;
        have_est = 0;
        if (!r->skip[k][0]) {
            if (take_arc(r, k) < 0) {
                fprintf(stderr, PROG ": out of memory\n");
                return EX_INTERNAL;
            }
            if (!r->o.quiet)
                printf("arc %d/%d:\n", k + 1, r->n_arcs);
            ex = solve_pass(r);   /* bad data in one arc (its preprocessing
                                     failed): that arc fails, the others go on */
            if (ex != EX_OK && ex != EX_DATA)
                return ex;
            have_est = ex == EX_OK;
            r->arc_exit[k] = ex != EX_OK ? ex : replay_exit_code(r->status);
            n_solved++;
            if (first_bad == EX_OK)
                first_bad = r->arc_exit[k];
            if (ex == EX_OK && r->o.report_dir) {
                char dir[1100];
                snprintf(dir, sizeof dir, "%s/arc-%d", r->o.report_dir, k + 1);
                if (mkdir(r->o.report_dir, 0777) < 0 && errno != EEXIST) {
                    fprintf(stderr, PROG ": %s: cannot create: %s\n", r->o.report_dir,
                            strerror(errno));
                    return EX_DATA;
                }
                if ((ex = write_html_report(r, dir)) != EX_OK)
                    return ex;
            }
        }
        if (jf) {
            jsonw_object(&w, NULL);
            json_arc(&w, r, k);
            jsonw_int(&w, "exit_code", r->skip[k][0] ? EX_NODATA : r->arc_exit[k]);
            if (!r->skip[k][0] && have_est) {
                jsonw_object(&w, "estimate");
                json_estimate(&w, r);
                jsonw_end(&w);
            }
            jsonw_end(&w);
        }
    }
    ex = n_solved == 0 ? EX_NODATA : first_bad;
    if (n_solved == 0)
        fprintf(stderr, PROG ": %s: no arc long enough to solve\n", r->o.file);
    if (jf) {
        jsonw_end(&w);
        json_model(&w, r);
        jsonw_int(&w, "n_arcs", r->n_arcs);
        jsonw_int(&w, "n_solved", n_solved);
        jsonw_int(&w, "exit_code", ex);
        jsonw_end(&w);
        fputc('\n', jf);
        *json_done = 1;
    }
    return ex;
}

/* run_arcs - solve_arcs with its JSON written through cli_out: a new file
 * replaces the old one only when complete, never half a report */
static int
run_arcs(replay *r)
{
    cli_out out;
    int ex, done = 0;
    if (!r->o.json_path)
        return solve_arcs(r, NULL, &done);
    if (cli_out_open(&out, r->o.json_path) < 0)
        return EX_DATA;
    ex = solve_arcs(r, out.f, &done);
    if (cli_out_close(&out, done) < 0 && done)
        return EX_DATA;
    return ex;
}

/* the estimated orbit in the output frame at t_s from T0: the instant
 * frame is inertial, GCRF = C(T0)' of it; ITRF = M(t) r, M v + Mdot r */
static int
orbit_out(const replay *r, double t_s, const double xi[6], double x[6], double jac[6][6])
{
    double m[3][3], md[3][3];
    int i, k, st;
    if (r->o.orbit_frame == NDM_GCRF) {
        sc_iframe_gcrs_matrix(&r->fr, m);
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++)
                md[i][k] = 0.0;
        /* r_GCRS = C' r_I: transpose in place */
        for (i = 0; i < 3; i++)
            for (k = i + 1; k < 3; k++) {
                double a = m[i][k];
                m[i][k] = m[k][i];
                m[k][i] = a;
            }
    } else if ((st = sc_iframe_to_itrs(&r->fr, t_s, m, md)) < 0) {
        return st;
    }
    for (i = 0; i < 6; i++)
        for (k = 0; k < 6; k++)
            jac[i][k] = 0.0;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++) {
            jac[i][k] = jac[3 + i][3 + k] = m[i][k];
            jac[3 + i][k] = md[i][k];
        }
    for (i = 0; i < 6; i++) {
        x[i] = 0.0;
        for (k = 0; k < 6; k++)
            x[i] += jac[i][k] * xi[k];
    }
    return SC_OK;
}

/* now (the system clock), TAI, for a message's CREATION_DATE */
static sc_epoch
creation_date(const replay *r)
{
    time_t tt = time(NULL);
    struct tm g;
    sc_civil c;
    sc_epoch now = r->fr.t0;
    if (gmtime_r(&tt, &g)) {
        c.year = g.tm_year + 1900, c.month = g.tm_mon + 1, c.day = g.tm_mday;
        c.hour = g.tm_hour, c.minute = g.tm_min, c.second = g.tm_sec < 60 ? g.tm_sec : 59;
        if (sc_time_from_utc(r->use_lt ? &r->lt : NULL, &c, &now) < 0)
            now = r->fr.t0;
    }
    return now;
}

/* --oem, --opm: the estimated orbit (a solve that gave an estimate) */
static int
write_orbit_files(replay *r)
{
    enum { NODES = 1024 };
    const sc_est_result *e = &r->pr.est;
    double t_lo, t_hi, jac[6][6], x_t0[6];
    sc_traj_node *nodes;
    sc_prop_config pc = r->ec.prop;
    sc_traj tr;
    ndm_orbit o;
    int kind, nk, k, k0, k1, i, j, a, b, st, ex = EX_OK;
    if ((!r->o.oem_path && !r->o.opm_path) || r->status < 0)
        return EX_OK;
    t_lo = sc_time_diff(r->d.obs[0].t, r->fr.t0);
    t_hi = sc_time_diff(r->d.obs[r->d.n - 1].t, r->fr.t0);
    /* the grid of T0 + k step inside the pass, and its first and last tags:
     * T0 (the covariance's epoch) is one of the states */
    k0 = (int)ceil(t_lo / r->o.oem_step_s);
    k1 = (int)floor(t_hi / r->o.oem_step_s);
    nk = k1 - k0 + 3;
    memset(&o, 0, sizeof o);
    if (!(nodes = malloc(NODES * sizeof *nodes)) || !(o.t = malloc((size_t)nk * sizeof *o.t)) ||
        !(o.x = malloc((size_t)nk * sizeof *o.x))) {
        free(nodes), free(o.t);
        fprintf(stderr, PROG ": out of memory\n");
        return EX_INTERNAL;
    }
    pc.with_stm = 0;
    sc_traj_init(&tr, nodes, NODES);
    st = sc_propagate(&pc, sc_force_accel_cb, (void *)r->ec.force, e->x0, 0.0,
                      t_lo < 0 ? t_lo : 0.0, t_hi > 0 ? t_hi : 0.0, &tr);
    for (k = k0 - 1; st >= 0 && k <= k1 + 1; k++) {
        double t = k < k0 ? t_lo : k > k1 ? t_hi : k * r->o.oem_step_s, xi[6];
        if (o.n && !(t > sc_time_diff(o.t[o.n - 1], r->fr.t0)))
            continue;   /* a tag on the grid: once */
        if ((st = sc_traj_eval(&tr, t, xi, NULL)) < 0 ||
            (st = orbit_out(r, t, xi, o.x[o.n], jac)) < 0)
            break;
        o.t[o.n++] = sc_time_add(r->fr.t0, t);
    }
    if (st < 0) {
        fprintf(stderr, PROG ": --oem/--opm: the orbit cannot be propagated over the pass: %s\n",
                sc_strerror(st));
        free(nodes), free(o.t), free(o.x);
        return EX_INTERNAL;
    }
    o.frame = r->o.orbit_frame;
    o.have_cov = 1;
    o.cov_t = r->fr.t0;
    (void)orbit_out(r, 0.0, e->x0, x_t0, jac);   /* the state and Jacobian at T0 */
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            double c = 0.0;
            for (a = 0; a < 6; a++)
                for (b = 0; b < 6; b++)
                    c += jac[i][a] * e->cov[a][b] * jac[j][b];
            o.cov[i][j] = c;
        }
    snprintf(o.originator, sizeof o.originator, "SELFCAL");
    if (r->have_tc) {
        snprintf(o.object_name, sizeof o.object_name, "%s",
                 r->tle.name[0] ? r->tle.name : "UNKNOWN");
        snprintf(o.object_id, sizeof o.object_id, "%ld", r->tle.tle.satnum);
    }
    o.comment = "orbit estimated by selfcal-replay together with the radar's zero values";
    for (kind = NDM_OEM; kind <= NDM_OPM && ex == EX_OK; kind++) {
        const char *path = kind == NDM_OEM ? r->o.oem_path : r->o.opm_path;
        char err[300];
        cli_out out;
        ndm_orbit w = o;
        if (!path)
            continue;
        if (kind == NDM_OPM) {
            /* one state, at T0, with its covariance */
            w.n = 1;
            w.t = &w.cov_t;
            w.x = &x_t0;
        }
        w.kind = kind;
        if (cli_out_open(&out, path) < 0) {
            ex = EX_DATA;
            break;
        }
        st = ndm_write(out.f, &w, r->use_lt ? &r->lt : NULL, creation_date(r), err, sizeof err);
        if (st < 0)
            fprintf(stderr, PROG ": %s: %s\n", path, err);
        if (cli_out_close(&out, st == 0) < 0 || st < 0)
            ex = EX_DATA;
    }
    free(nodes), free(o.t), free(o.x);
    return ex;
}

static int
run(replay *r)
{
    int ex = load_input(r);
    if (ex != EX_OK)
        return ex;
    if ((ex = find_arcs(r)) != EX_OK)
        return ex;
    if (r->n_arcs > 1)
        return run_arcs(r);
    if ((ex = solve_pass(r)) != EX_OK)
        return ex;
    ex = write_report(r);
    if (ex == EX_OK)
        ex = write_html_report(r, r->o.report_dir);
    if (ex == EX_OK)
        ex = write_orbit_files(r);
    return ex != EX_OK ? ex : replay_exit_code(r->status);
}

/* the multi-arc mode's options, read by tools/common/replay_multi.c */
static const cli_opt multi_options[] = {
    {"--mode", 0, CLI_VALUE}, {"--radar", 0, CLI_VALUE}, {"--obs", 0, CLI_VALUE},
    {"--gravity", 0, CLI_VALUE}, {"--sigma", 0, CLI_VALUE}, {"--polar-motion", 0, CLI_VALUE},
    {"--dut1", 0, CLI_VALUE}, {"--eop", 0, CLI_VALUE}, {"--json", 0, CLI_VALUE},
    {"--leap-seconds", 0, CLI_VALUE}, {"--csv-map", 0, CLI_VALUE}, {"--arc-gap", 0, CLI_VALUE},
    {"--no-sun-moon", 0, CLI_FLAG}, {"--no-light-time", 0, CLI_FLAG},
    {"--quiet", 'q', CLI_FLAG}, CLI_OPT_END};

typedef struct {
    int argc;
    char **argv;
} multi_argv;

static int
multi_take(void *ctx, const char *opt, const char *v)
{
    multi_argv *a = ctx;
    if (opt)
        a->argv[a->argc++] = (char *)opt;
    if (v)
        a->argv[a->argc++] = (char *)v;
    return 0;
}

/* the multi-arc mode: the command line checked by cli_parse and handed to
 * replay_multi_main spelled "--name value", the form its parser reads */
static int
multi_main(int argc, char **argv)
{
    multi_argv a;
    int st, ex;
    if (!(a.argv = calloc(2 * (size_t)argc + 1, sizeof *a.argv)))
        return EX_INTERNAL;
    a.argv[0] = argv[0];
    a.argc = 1;
    st = cli_parse(argc, argv, multi_options, multi_take, &a);
    if (st == CLI_HELP) {
        fputs(usage_text, stdout);
        fputs(usage_prep, stdout);
        fputs(usage_input, stdout);
    }
    ex = st == CLI_RUN ? replay_multi_main(a.argc, a.argv) : st < 0 ? EX_USAGE : EX_OK;
    free(a.argv);
    return ex;
}

int
main(int argc, char **argv)
{
    static replay r;
    int st, ex;
    cli_set_prog(PROG);
    sc_gsl_quiet();
    if (replay_multi_wanted(argc, argv))
        return multi_main(argc, argv);
    opts_defaults(&r.o);
    obsfile_data_init(&r.d);
    obsfile_data_init(&r.all);
    st = parse_args(argc, argv, &r.o);
    if (st == CLI_VERSION)
        return EX_OK;
    if (st == CLI_HELP) {
        fputs(usage_text, stdout);
        fputs(usage_prep, stdout);
        fputs(usage_input, stdout);
        return EX_OK;
    }
    if (st < 0)
        return EX_USAGE;
    ex = run(&r);
    obsfile_free(&r.d);
    obsfile_free(&r.all);
    eopopt_free(&r.eo);
    tleorbit_free(&r.tle);
    metfile_free(&r.met);
    free(r.work);
    return ex;
}
