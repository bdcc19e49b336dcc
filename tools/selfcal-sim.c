/*
 * selfcal-sim - simulate the radar observations of a satellite's passes
 * over a station (lib/sim.c) and write them as a plain observation CSV
 * (docs/obs-format.md); or check such a file (--check).
 *
 * Exit status: 0 success, 1 a run-time or data error (the message names
 * the file and line where a file is involved), 2 a usage error.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "cli.h"
#include "eopopt.h"
#include "leapfile.h"
#include "models.h"
#include "obsfile.h"
#include "selfcal/selfcal.h"
#include "tle.h"
#include "tleorbit.h"

#define PROG "selfcal-sim"
#define NODES 4096
#define EXIT_USAGE 2

static const char usage_text[] =
    "usage: " PROG " --station LAT,LON,H --epoch ISO (--elements ... | --state ...)\n"
    "                   [options] [-o FILE]\n"
    "       " PROG " --check FILE\n"
    "\n"
    "Simulates what a two-way tracking radar measures (range, azimuth,\n"
    "elevation at 10 Hz by default) over every pass of a satellite above the\n"
    "elevation mask, with biases (measured = true + bias) and Gaussian noise,\n"
    "and writes the plain observation CSV (docs/obs-format.md).  The run's\n"
    "settings and the true orbit are recorded as '# key: value' lines.\n"
    "A one-paragraph summary of each pass goes to stderr.\n"
    "\n"
    "Station and time:\n"
    "  --station LAT_DEG,LON_DEG,H_M  geodetic WGS-84 latitude, east longitude\n"
    "                        (degrees), height above the ellipsoid (m); required\n"
    "  --epoch ISO           T0, UTC, e.g. 2026-03-01T04:00:00Z; required.  The\n"
    "                        orbit is given at T0 and the instant inertial frame\n"
    "                        is the Earth-fixed frame at T0 frozen in space\n"
    "  --span S              simulate T0 .. T0 + S seconds (default 86400)\n"
    "  --rate HZ             samples per second (default 10); tags T0 + k/HZ\n"
    "  --mask DEG            elevation mask on the true elevation (default 5)\n"
    "  --min-pass S          drop passes shorter than S seconds (default 0)\n"
    "  --pass N              write only the N-th pass found (1-based; default\n"
    "                        all); every pass is still summarised\n"
    "Orbit (one of):\n"
    "  --elements A_M,E,I_DEG,RAAN_DEG,ARGP_DEG,M_DEG\n"
    "                        osculating Keplerian elements at T0 (M = mean\n"
    "                        anomaly), in GCRS unless --orbit-frame instant; GM\n"
    "                        is the gravity model's (EIGEN-6S 3.986004415e14 for\n"
    "                        the fields, WGS-84 3.986004418e14 otherwise)\n"
    "  --state X,Y,Z,VX,VY,VZ  position (m) and velocity (m/s) at T0 in the\n"
    "                        instant inertial frame unless --orbit-frame gcrs\n"
    "  --orbit-frame instant|gcrs  frame of --elements / --state (defaults:\n"
    "                        gcrs for elements, instant for a state); GCRS\n"
    "                        vectors are turned into the instant frame by C(T0)\n"
    "Radar errors:\n"
    "  --bias R_M,A_MRAD,E_MRAD[,DT_S]  range, azimuth, elevation biases and a\n"
    "                        time-tag bias (recorded tag = true tag + DT_S);\n"
    "                        measured = true + bias; default 0,0,0,0\n"
    "  --sigma R_M,A_MRAD,E_MRAD  white Gaussian noise sigmas (default 0,0,0)\n"
    "  --seed N              noise seed, GSL mt19937 (default 1); three draws\n"
    "                        per sample in the order range, az, el\n"
    "Models:\n"
    "  --gravity MODEL       two-body | j2 | zonal6 | 20x20 | 40x40 (default\n"
    "                        20x20: EIGEN-6S to degree and order 20)\n"
    "  --sun-moon, --no-sun-moon  Sun and Moon point masses (default on, off\n"
    "                        with --gravity two-body unless --sun-moon is given)\n"
    "  --no-light-time       instantaneous geometry at the tag (no light time)\n"
    "  --tag receive|transmit|bounce  what the time tag refers to (default\n"
    "                        receive)\n"
    "  --frame-model iau2006|seed|seed-era  Earth orientation: IAU 2006/2000A\n"
    "                        through ERFA (default), or the seed paper's\n"
    "                        fixed-axis rotation at the WGS-84 rate (seed) or\n"
    "                        at the Earth rotation angle's rate (seed-era)\n"
    "  --polar-motion XP_ARCSEC,YP_ARCSEC  pole coordinates (default 0,0)\n"
    "  --dut1 S              UT1 - UTC in seconds (default 0)\n"
    "  --eop FILE            the pole and UT1 - UTC at T0 from an IERS file\n"
    "                        (finals2000A or C04); the two above override it\n"
    "  --leap-seconds FILE   leap-second list (default " LEAPFILE_DEFAULT ";\n"
    "                        if that is absent ERFA's table is used, with a\n"
    "                        warning)\n";

/* the forward effects (split from usage_text: C99 caps a literal at 4095) */
static const char usage_effects[] =
    "What a real radar adds (all off by default; prep.h's steps remove them):\n"
    "  --latency S           timing-chain latency: tags late by S (s)\n"
    "  --refraction P_HPA,T_C,RH_PCT[,H_M]  tropospheric bending and delay by the\n"
    "                        ray trace through N(h) = N0 exp(-h/H) (N0 from P.453,\n"
    "                        H default 7350 m); needs --mask >= 3\n"
    "  --iono TEC_TECU,F_GHZ[,SHELL_KM]  ionospheric range delay 40.3 TEC/f^2,\n"
    "                        thin shell (default 350 km)\n"
    "  --pointing COLL,NONORTH,TILT,TILT_AZ_DEG,DROOP  pointing terms in mrad\n"
    "                        (collimation sec E, non-orthogonality tan E, axis\n"
    "                        tilt toward TILT_AZ_DEG, droop cos E)\n"
    "  --range-scale PPM,OFFSET_M  range scale error and fixed range offset\n"
    "  --lowel-error EL_MRAD,RANGE_M,TOP_DEG  unmodelled low-elevation error\n"
    "                        (multipath), times (1 - E/TOP)^2 below TOP_DEG\n"
    "  --outliers FRAC,K     isolated outliers: a fraction FRAC of each channel's\n"
    "                        samples off by +-K sigma (--sigma's)\n"
    "  --bursts N,LEN,K      N bursts of LEN samples off by +-K sigma, all channels\n"
    "  --gaps N,LEN_S        N gaps of LEN_S seconds cut out of each pass\n"
    "  --corrupt-seed N      seed of outliers, bursts and gaps (default --seed + 1)\n";

/* split from usage_text too */
static const char usage_output[] =
    "Output:\n"
    "  -o FILE, --output FILE  write the CSV to FILE (default stdout)\n"
    "  --tle-out FILE        also write the TLE (epoch T0, satellite 99999) whose\n"
    "                        SGP4 orbit fits the true one best over the span (at\n"
    "                        most a day): a catalogue element set of the\n"
    "                        simulated satellite, for selfcal-replay --tle\n"
    "  --cpf-out FILE        also write the true orbit as an ILRS CPF prediction\n"
    "                        (ITRF positions every 60 s over the span, at most a\n"
    "                        day), for selfcal-replay --cpf\n"
    "  --check FILE          validate an observation CSV and print its summary;\n"
    "                        the first bad line is reported as FILE:LINE: what\n"
    "  -h, --help            this text;  --version  the version\n"
    "Options take their value as the next argument or after '='.\n"
    "Exit status: 0 success; 1 a run-time or data error (no pass found, a\n"
    "file that cannot be read or written, a bad line: FILE:LINE: what); 2 a\n"
    "usage error (unknown option, bad or missing value).\n";

typedef struct {
    int have_station;
    double station[3];
    int orbit_kind;               /* 0 none, 1 elements, 2 state */
    double orbit[6];
    int orbit_frame;              /* -1 default, 0 instant, 1 gcrs */
    const char *epoch;
    double span_s, rate_hz, mask_deg, min_pass_s;
    double bias[4], sigma[3];
    unsigned long seed;
    int gravity;                  /* MODELS_* (models.h) */
    int sun_moon;                 /* -1 default, 0, 1 */
    int light_time;
    sc_timetag_ref tag;
    int frame_model;
    double pole_arcsec[2], dut1_s;
    long pass;                    /* 0 all */
    double latency_s;
    int refraction, iono;
    double met[4], iono_v[3], pointing[5], range_scale[2], lowel[3];
    double outliers[2], bursts[3], gaps[2];
    int have_corrupt_seed;
    unsigned long corrupt_seed;
    const char *leap_path, *out_path, *check_path;
    const char *tle_path;     /* --tle-out */
    const char *cpf_path;     /* --cpf-out */
    eopopt eop;               /* --eop: the pole and UT1 at T0 */
} sim_opts;

static const char *const orbit_frame_names[] = {"instant", "gcrs"};

/* the forward effects' options: 0 set, -1 error, 1 not one of them */
static int
set_effect_opt(sim_opts *o, const char *opt, const char *v)
{
    int k;
    if (!strcmp(opt, "--latency"))
        return cli_parse_double(opt, v, &o->latency_s);
    if (!strcmp(opt, "--refraction")) {
        o->met[3] = 7350.0;
        o->refraction = 1;
        return cli_parse_list(opt, v, 3, 4, o->met, "P_HPA,T_C,RH_PCT[,H_M]") < 0 ? -1 : 0;
    }
    if (!strcmp(opt, "--iono")) {
        o->iono_v[2] = 350.0;
        o->iono = 1;
        return cli_parse_list(opt, v, 2, 3, o->iono_v, "TEC_TECU,F_GHZ[,SHELL_KM]") < 0 ? -1 : 0;
    }
    if (!strcmp(opt, "--pointing"))
        return cli_parse_list(opt, v, 5, 5, o->pointing,
                              "COLL,NONORTH,TILT,TILT_AZ_DEG,DROOP") < 0 ? -1 : 0;
    if (!strcmp(opt, "--range-scale"))
        return cli_parse_list(opt, v, 2, 2, o->range_scale, "PPM,OFFSET_M") < 0 ? -1 : 0;
    if (!strcmp(opt, "--lowel-error"))
        return cli_parse_list(opt, v, 3, 3, o->lowel, "EL_MRAD,RANGE_M,TOP_DEG") < 0 ? -1 : 0;
    if (!strcmp(opt, "--outliers"))
        return cli_parse_list(opt, v, 2, 2, o->outliers, "FRAC,K") < 0 ? -1 : 0;
    if (!strcmp(opt, "--bursts")) {
        if (cli_parse_list(opt, v, 3, 3, o->bursts, "N,LEN,K") < 0)
            return -1;
        for (k = 0; k < 2; k++)
            if (o->bursts[k] != floor(o->bursts[k]) || o->bursts[k] < 0 || o->bursts[k] > 1e6)
                return cli_usage_error("%s: N and LEN must be whole numbers >= 0", opt);
        return 0;
    }
    if (!strcmp(opt, "--gaps")) {
        if (cli_parse_list(opt, v, 2, 2, o->gaps, "N,LEN_S") < 0)
            return -1;
        if (o->gaps[0] != floor(o->gaps[0]) || o->gaps[0] < 0 || o->gaps[0] > 1e6)
            return cli_usage_error("%s: N must be a whole number >= 0", opt);
        return 0;
    }
    if (!strcmp(opt, "--corrupt-seed")) {
        o->have_corrupt_seed = 1;
        return cli_parse_ulong(opt, v, &o->corrupt_seed);
    }
    return 1; /* not a value option */
}

/* options that take a value */
static int
set_value_opt(sim_opts *o, const char *opt, const char *v)
{
    int k = 0;
    if (!strcmp(opt, "--station")) {
        o->have_station = 1;
        return cli_parse_list(opt, v, 3, 3, o->station, "LAT_DEG,LON_DEG,H_M") < 0 ? -1 : 0;
    }
    if (!strcmp(opt, "--elements") || !strcmp(opt, "--state")) {
        if (o->orbit_kind)
            return cli_usage_error("%s: the orbit is already given", opt);
        o->orbit_kind = opt[2] == 'e' ? 1 : 2;
        return cli_parse_list(opt, v, 6, 6, o->orbit, o->orbit_kind == 1
                          ? "A_M,E,I_DEG,RAAN_DEG,ARGP_DEG,M_DEG" : "X,Y,Z,VX,VY,VZ") < 0 ? -1 : 0;
    }
    if (!strcmp(opt, "--epoch")) {
        o->epoch = v;
        return 0;
    }
    if (!strcmp(opt, "--span"))
        return cli_parse_double(opt, v, &o->span_s);
    if (!strcmp(opt, "--rate"))
        return cli_parse_double(opt, v, &o->rate_hz);
    if (!strcmp(opt, "--mask"))
        return cli_parse_double(opt, v, &o->mask_deg);
    if (!strcmp(opt, "--min-pass"))
        return cli_parse_double(opt, v, &o->min_pass_s);
    if (!strcmp(opt, "--bias"))
        return cli_parse_list(opt, v, 3, 4, o->bias, "R_M,A_MRAD,E_MRAD[,DT_S]") < 0 ? -1 : 0;
    if (!strcmp(opt, "--sigma"))
        return cli_parse_list(opt, v, 3, 3, o->sigma, "R_M,A_MRAD,E_MRAD") < 0 ? -1 : 0;
    if (!strcmp(opt, "--seed"))
        return cli_parse_ulong(opt, v, &o->seed);
    if (!strcmp(opt, "--gravity"))
        return cli_parse_choice(opt, v, models_gravity_names, MODELS_N_GRAVITY, &o->gravity);
    if (!strcmp(opt, "--tag")) {
        if (cli_parse_choice(opt, v, models_tag_names, MODELS_N_TAG, &k) < 0)
            return -1;
        o->tag = (sc_timetag_ref)k;
        return 0;
    }
    if (!strcmp(opt, "--frame-model"))
        return cli_parse_choice(opt, v, models_frame_names, MODELS_N_FRAME, &o->frame_model);
    if (!strcmp(opt, "--orbit-frame"))
        return cli_parse_choice(opt, v, orbit_frame_names, 2, &o->orbit_frame);
    if (!strcmp(opt, "--polar-motion"))
        return o->eop.pole_given = 1,
               cli_parse_list(opt, v, 2, 2, o->pole_arcsec, "XP_ARCSEC,YP_ARCSEC") < 0 ? -1 : 0;
    if (!strcmp(opt, "--dut1"))
        return o->eop.dut1_given = 1, cli_parse_double(opt, v, &o->dut1_s);
    if (!strcmp(opt, "--pass")) {
        unsigned long n;
        if (cli_parse_ulong(opt, v, &n) < 0)
            return -1;
        if (n < 1 || n > 1000000)
            return cli_usage_error("%s: expected a pass number >= 1, got '%s'", opt, v);
        o->pass = (long)n;
        return 0;
    }
    if (!strcmp(opt, "--leap-seconds")) {
        o->leap_path = v;
        return 0;
    }
    if (!strcmp(opt, "-o") || !strcmp(opt, "--output")) {
        o->out_path = v;
        return 0;
    }
    if (!strcmp(opt, "--check")) {
        o->check_path = v;
        return 0;
    }
    if (!strcmp(opt, "--eop")) {
        o->eop.path = v;
        return 0;
    }
    if (!strcmp(opt, "--cpf-out")) {
        o->cpf_path = v;
        return 0;
    }
    if (!strcmp(opt, "--tle-out")) {
        o->tle_path = v;
        return 0;
    }
    return set_effect_opt(o, opt, v);
}

/* options without a value (cli_parse knows them all): 0 */
static int
set_flag_opt(sim_opts *o, const char *opt)
{
    if (!strcmp(opt, "--sun-moon"))
        o->sun_moon = 1;
    else if (!strcmp(opt, "--no-sun-moon"))
        o->sun_moon = 0;
    else if (!strcmp(opt, "--no-light-time"))
        o->light_time = 0;
    return 0;
}

static void
opts_defaults(sim_opts *o)
{
    memset(o, 0, sizeof *o);
    o->orbit_frame = -1;
    o->span_s = SC_DAY_S;
    o->rate_hz = 10.0;
    o->mask_deg = 5.0;
    o->seed = 1;
    o->gravity = 3;
    o->sun_moon = -1;
    o->light_time = 1;
    o->tag = SC_TAG_RECEIVE;
}

/* every option; the values are read by set_value_opt, the flags by
 * set_flag_opt */
static const cli_opt sim_options[] = {
    {"--station", 0, CLI_VALUE}, {"--elements", 0, CLI_VALUE}, {"--state", 0, CLI_VALUE},
    {"--epoch", 0, CLI_VALUE}, {"--span", 0, CLI_VALUE}, {"--rate", 0, CLI_VALUE},
    {"--mask", 0, CLI_VALUE}, {"--min-pass", 0, CLI_VALUE}, {"--bias", 0, CLI_VALUE},
    {"--sigma", 0, CLI_VALUE}, {"--seed", 0, CLI_VALUE}, {"--gravity", 0, CLI_VALUE},
    {"--tag", 0, CLI_VALUE}, {"--frame-model", 0, CLI_VALUE},
    {"--orbit-frame", 0, CLI_VALUE}, {"--polar-motion", 0, CLI_VALUE},
    {"--dut1", 0, CLI_VALUE}, {"--pass", 0, CLI_VALUE}, {"--leap-seconds", 0, CLI_VALUE},
    {"--output", 'o', CLI_VALUE}, {"--check", 0, CLI_VALUE}, {"--latency", 0, CLI_VALUE},
    {"--refraction", 0, CLI_VALUE}, {"--iono", 0, CLI_VALUE}, {"--pointing", 0, CLI_VALUE},
    {"--range-scale", 0, CLI_VALUE}, {"--lowel-error", 0, CLI_VALUE},
    {"--outliers", 0, CLI_VALUE}, {"--bursts", 0, CLI_VALUE}, {"--gaps", 0, CLI_VALUE},
    {"--corrupt-seed", 0, CLI_VALUE}, {"--tle-out", 0, CLI_VALUE}, {"--eop", 0, CLI_VALUE},
    {"--cpf-out", 0, CLI_VALUE}, {"--sun-moon", 0, CLI_FLAG}, {"--no-sun-moon", 0, CLI_FLAG},
    {"--no-light-time", 0, CLI_FLAG}, CLI_OPT_END};

static int
on_option(void *ctx, const char *opt, const char *v)
{
    if (!opt)
        return cli_usage_error("unexpected argument '%s'", v);
    if (!v)
        return set_flag_opt(ctx, opt);
    return set_value_opt(ctx, opt, v);
}

/* 0 run, 1 help, 2 version printed, -1 usage error (message printed) */
static int
parse_args(int argc, char **argv, sim_opts *o)
{
    opts_defaults(o);
    return cli_parse(argc, argv, sim_options, on_option, o);
}

/* ------------------------------------------------------------------------ */
/* checks of the option values */

static int
range_error(const char *opt, const char *what)
{
    return cli_usage_error("%s: %s", opt, what);
}

static int
check_orbit(const sim_opts *o)
{
    const double *v = o->orbit;
    if (o->orbit_kind == 0)
        return cli_usage_error("no orbit: give --elements or --state");
    if (o->orbit_kind == 1) {
        if (!(v[0] > 0.0))
            return range_error("--elements", "semi-major axis A_M must be > 0");
        if (!(v[1] >= 0.0 && v[1] < 1.0))
            return range_error("--elements", "eccentricity E must be in [0, 1)");
        if (!(v[2] >= 0.0 && v[2] <= 180.0))
            return range_error("--elements", "inclination I_DEG must be in [0, 180]");
    } else if (sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) < SC_WGS84_A_M * 0.9) {
        return range_error("--state", "the position is inside the Earth");
    }
    return 0;
}

static int
check_effects(const sim_opts *o)
{
    if (!(fabs(o->latency_s) <= 1.0))
        return range_error("--latency", "must be within 1 s");
    if (o->refraction && !(o->mask_deg >= 3.0))
        return range_error("--refraction", "the ray trace needs --mask 3 or higher");
    if (o->refraction && !(o->met[0] >= 100.0 && o->met[0] <= 1200.0 && o->met[1] >= -90.0
                           && o->met[1] <= 60.0 && o->met[2] >= 0.0 && o->met[2] <= 100.0
                           && o->met[3] >= 1000.0 && o->met[3] <= 20000.0))
        return range_error("--refraction", "P in [100, 1200] hPa, T in [-90, 60] C, RH in "
                           "[0, 100] %, H in [1000, 20000] m");
    if (o->iono && !(o->iono_v[0] >= 0.0 && o->iono_v[1] > 0.0 && o->iono_v[2] > 0.0))
        return range_error("--iono", "TEC >= 0, frequency and shell height > 0");
    if (!(o->range_scale[0] > -1e6))
        return range_error("--range-scale", "scale must be > -1e6 ppm");
    if (!(o->lowel[2] >= 0.0 && o->lowel[2] < 90.0))
        return range_error("--lowel-error", "TOP_DEG must be in [0, 90)");
    if (!(o->outliers[0] >= 0.0 && o->outliers[0] <= 0.2))
        return range_error("--outliers", "FRAC must be in [0, 0.2]");
    if (!(o->gaps[1] >= 0.0))
        return range_error("--gaps", "LEN_S must be >= 0");
    return 0;
}

static int
check_values(const sim_opts *o)
{
    if (!(fabs(o->station[0]) <= 90.0))
        return range_error("--station", "latitude must be in [-90, 90] degrees");
    if (!(o->station[1] >= -180.0 && o->station[1] <= 360.0))
        return range_error("--station", "longitude must be in [-180, 360] degrees");
    if (!(o->station[2] > -12000.0 && o->station[2] < 100000.0))
        return range_error("--station", "height must be in (-12000, 100000) m");
    if (!(o->span_s > 0.0 && o->span_s <= 30.0 * SC_DAY_S))
        return range_error("--span", "must be in (0, 30 days]");
    if (!(o->rate_hz > 0.0 && o->rate_hz <= 1000.0))
        return range_error("--rate", "must be in (0, 1000] Hz");
    if (o->span_s * o->rate_hz > 5e7)
        return range_error("--span/--rate", "more than 5e7 samples in the span");
    if (!(o->mask_deg >= -90.0 && o->mask_deg < 90.0))
        return range_error("--mask", "must be in [-90, 90) degrees");
    if (!(o->min_pass_s >= 0.0))
        return range_error("--min-pass", "must be >= 0 s");
    if (o->sigma[0] < 0.0 || o->sigma[1] < 0.0 || o->sigma[2] < 0.0)
        return range_error("--sigma", "sigmas must be >= 0");
    if (!(fabs(o->bias[3]) <= 10.0))
        return range_error("--bias", "time-tag bias DT_S must be within 10 s");
    if (!(fabs(o->dut1_s) < 1.0))
        return range_error("--dut1", "UT1 - UTC must be within 1 s");
    if (!(fabs(o->pole_arcsec[0]) <= 10.0 && fabs(o->pole_arcsec[1]) <= 10.0))
        return range_error("--polar-motion", "pole coordinates must be within 10 arcsec");
    if (check_effects(o) < 0)
        return -1;
    return check_orbit(o);
}

static int
check_opts(const sim_opts *o)
{
    if (o->check_path) {
        if (o->have_station || o->orbit_kind || o->epoch || o->out_path || o->pass)
            return cli_usage_error("--check takes no simulation options (only "
                               "--leap-seconds)");
        return 0;
    }
    if (!o->have_station)
        return cli_usage_error("no station: give --station LAT_DEG,LON_DEG,H_M");
    if (!o->epoch)
        return cli_usage_error("no epoch: give --epoch ISO (UTC, e.g. "
                           "2026-03-01T04:00:00Z)");
    {
        int year; /* what the observation files can hold (obsfile.h) */
        if (!obsfile_year_ok(o->epoch, &year) && year >= 0)
            return cli_usage_error("--epoch: year %d outside the supported %d..%d", year,
                                   OBSFILE_YEAR_MIN, OBSFILE_YEAR_MAX);
    }
    return check_values(o);
}

/* ------------------------------------------------------------------------ */
/* set-up */

typedef struct {
    sc_leap_table leap;
    const sc_leap_table *lt;      /* &leap or NULL (ERFA's table) */
    char leap_note[256];
    sc_epoch t0;
    sc_station st;
    sc_iframe fr;
    sc_force_model fm;
    sc_sim_config cfg;
    double gm_m3_s2;              /* for the elements */
    const sim_opts *opts;
    double dut1_s, pole_arcsec[2];  /* the Earth orientation at T0 used */
} sim_setup;

static sc_gravity_field g_field;
static sc_traj_node g_nodes[NODES];

static void
warn(const char *what)
{
    fprintf(stderr, PROG ": warning: %s\n", what);
}

static int
fail_status(const char *what, int st)
{
    fprintf(stderr, PROG ": %s: %s\n", what, sc_strerror(st));
    return -1;
}

static int
setup_leap(const sim_opts *o, sim_setup *s)
{
    char msg[512];
    /* the simulated epoch decides the leap-second warning (setup), not
     * today */
    int use = 0, st = leapfile_load(o->leap_path, 0, &s->leap, &use, msg, sizeof msg);
    if (st == LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return -1;
    }
    if (st != LEAPFILE_OK)
        warn(msg);
    s->lt = use ? &s->leap : NULL;
    if (use)
        snprintf(s->leap_note, sizeof s->leap_note, "file=%s expiry_mjd=%ld",
                 o->leap_path ? o->leap_path : LEAPFILE_DEFAULT, s->leap.expiry_mjd);
    else
        snprintf(s->leap_note, sizeof s->leap_note, "erfa");
    return 0;
}

static int
setup_force(const sim_opts *o, sim_setup *s, double margin)
{
    /* Sun and Moon: on by default except with two-body gravity */
    int sun_moon = o->sun_moon == 1 || (o->sun_moon == -1 && o->gravity != MODELS_TWO_BODY);
    int st = models_force_setup(o->gravity, sun_moon, &s->fr, &g_field, &s->fm, -margin,
                                o->span_s + margin);
    if (st < 0)
        return fail_status("force model", st);
    s->gm_m3_s2 = models_gm(o->gravity);
    return 0;
}

/* the orbit as a state in the instant inertial frame at T0 */
static int
setup_orbit(const sim_opts *o, sim_setup *s)
{
    double x[6], c0[3][3];
    int gcrs = o->orbit_frame == -1 ? o->orbit_kind == 1 : o->orbit_frame == 1, i, st;
    if (o->orbit_kind == 1) {
        sc_kepler_elements el;
        el.a_m = o->orbit[0];
        el.e = o->orbit[1];
        el.i_rad = o->orbit[2] * SC_DEG_RAD;
        el.raan_rad = o->orbit[3] * SC_DEG_RAD;
        el.argp_rad = o->orbit[4] * SC_DEG_RAD;
        el.m_rad = o->orbit[5] * SC_DEG_RAD;
        if ((st = sc_kepler_to_state(s->gm_m3_s2, &el, x)) < 0)
            return fail_status("--elements", st);
    } else {
        memcpy(x, o->orbit, sizeof x);
    }
    if (!gcrs) {
        memcpy(s->cfg.x0, x, sizeof x);
        return 0;
    }
    sc_iframe_gcrs_matrix(&s->fr, c0);
    for (i = 0; i < 3; i++) {
        s->cfg.x0[i] = c0[i][0] * x[0] + c0[i][1] * x[1] + c0[i][2] * x[2];
        s->cfg.x0[3 + i] = c0[i][0] * x[3] + c0[i][1] * x[4] + c0[i][2] * x[5];
    }
    return 0;
}

static void
setup_config(const sim_opts *o, sc_sim_config *c)
{
    sc_sim_defaults(c);
    c->bias_range_m = o->bias[0];
    c->bias_az_rad = o->bias[1] * SC_MRAD_RAD;
    c->bias_el_rad = o->bias[2] * SC_MRAD_RAD;
    c->bias_dt_s = o->bias[3];
    c->sigma_range_m = o->sigma[0];
    c->sigma_az_rad = o->sigma[1] * SC_MRAD_RAD;
    c->sigma_el_rad = o->sigma[2] * SC_MRAD_RAD;
    c->seed = o->seed;
    c->rate_hz = o->rate_hz;
    c->mask_rad = o->mask_deg * SC_DEG_RAD;
    c->span_s = o->span_s;
    c->min_pass_s = o->min_pass_s;
    c->obs.light_time = o->light_time;
    c->obs.tag_ref = o->tag;
    c->latency_s = o->latency_s;
    c->refraction = o->refraction;
    if (o->refraction) {
        c->atmos.pressure_hpa = o->met[0];
        c->atmos.temperature_k = o->met[1] + 273.15;
        c->atmos.rh_percent = o->met[2];
        c->atmos.scale_height_m = o->met[3];
        c->atmos.station_h_m = o->station[2] < -500.0 ? -500.0
                               : o->station[2] > 9000.0 ? 9000.0 : o->station[2];
        c->atmos.lat_rad = o->station[0] * SC_DEG_RAD;
    }
    if (o->iono) {
        c->iono_tec_tecu = o->iono_v[0];
        c->iono_freq_hz = o->iono_v[1] * 1e9;
        c->iono_shell_m = o->iono_v[2] * 1e3;
    }
    c->pointing.collimation_rad = o->pointing[0] * SC_MRAD_RAD;
    c->pointing.nonorth_rad = o->pointing[1] * SC_MRAD_RAD;
    c->pointing.tilt_rad = o->pointing[2] * SC_MRAD_RAD;
    c->pointing.tilt_az_rad = o->pointing[3] * SC_DEG_RAD;
    c->pointing.droop_rad = o->pointing[4] * SC_MRAD_RAD;
    c->pointing.range_scale = o->range_scale[0] * 1e-6;
    c->pointing.range_offset_m = o->range_scale[1];
    c->lowel_el_rad = o->lowel[0] * SC_MRAD_RAD;
    c->lowel_range_m = o->lowel[1];
    c->lowel_top_rad = o->lowel[2] * SC_DEG_RAD;
}

static int
setup_all(const sim_opts *o, sim_setup *s)
{
    double margin;
    int st;
    s->opts = o;
    if (setup_leap(o, s) < 0)
        return -1;
    st = sc_time_from_iso(s->lt, o->epoch, &s->t0);
    if (st < 0) {
        cli_usage_error("--epoch: '%s' is not an ISO-8601 UTC time "
                    "(YYYY-MM-DDThh:mm:ss[.fff]Z)", o->epoch);
        return -2;
    }
    if (st == SC_WARN_LEAP_STALE)
        warn("the epoch is past the leap-second table's validity: no new leap second assumed");
    st = sc_station_init(&s->st, o->station[0] * SC_DEG_RAD, o->station[1] * SC_DEG_RAD,
                         o->station[2], 0.0, 0.0);
    if (st < 0)
        return fail_status("--station", st);
    setup_config(o, &s->cfg);
    margin = sc_sim_margin_s(&s->cfg) + 1.0;
    /* the Earth orientation at T0: --eop's (those given on the command line
     * kept), or the command line's */
    {
        eopopt e = o->eop;
        memcpy(e.pole_arcsec, o->pole_arcsec, sizeof e.pole_arcsec);
        e.dut1_s = o->dut1_s;
        st = eopopt_at(&e, PROG, s->lt, s->t0, &s->dut1_s, &s->pole_arcsec[0],
                       &s->pole_arcsec[1]);
        eopopt_free(&e);
        if (st < 0)
            return -1;
    }
    st = sc_iframe_init(&s->fr, s->lt, s->t0, s->dut1_s, s->pole_arcsec[0] * SC_ARCSEC_RAD,
                        s->pole_arcsec[1] * SC_ARCSEC_RAD,
                        models_frame_models[o->frame_model],
                        -margin, o->span_s + margin);
    if (st < 0)
        return fail_status("instant inertial frame", st);
    if (setup_force(o, s, margin) < 0)
        return -1;
    return setup_orbit(o, s);
}

/* ------------------------------------------------------------------------ */
/* simulation */

typedef struct {
    sc_obs *obs;
    int n_obs, cap_obs;
    sc_sim_pass *pass;
    int n_pass, cap_pass;
} sim_output;

/* outliers, bursts and gaps, pass by pass; the passes are compacted in place */
static int
corrupt_passes(const sim_setup *s, sim_output *r)
{
    const sim_opts *o = s->opts;
    sc_sim_corrupt_config cc;
    unsigned char *truth;
    int i, w = 0, st;
    if (o->outliers[0] == 0.0 && o->bursts[0] == 0.0 && o->gaps[0] == 0.0)
        return 0;
    memset(&cc, 0, sizeof cc);
    cc.outlier_frac = o->outliers[0];
    cc.outlier_k = o->outliers[1];
    cc.n_bursts = (int)o->bursts[0];
    cc.burst_len = (int)o->bursts[1];
    cc.burst_k = o->bursts[2];
    cc.n_gaps = (int)o->gaps[0];
    cc.gap_s = o->gaps[1];
    cc.sigma[0] = s->cfg.sigma_range_m;
    cc.sigma[1] = s->cfg.sigma_az_rad;
    cc.sigma[2] = s->cfg.sigma_el_rad;
    truth = malloc((size_t)(r->n_obs > 0 ? r->n_obs : 1));
    if (!truth) {
        fprintf(stderr, PROG ": out of memory\n");
        return -1;
    }
    for (i = 0; i < r->n_pass; i++) {
        sc_sim_pass *p = &r->pass[i];
        int n = 0;
        cc.seed = (o->have_corrupt_seed ? o->corrupt_seed : o->seed + 1) + (unsigned long)i;
        if ((st = sc_sim_corrupt(&cc, r->obs + p->first, p->n, &n, truth)) < 0) {
            free(truth);
            fprintf(stderr, PROG ": pass %d: outliers/bursts/gaps: %s (do %d bursts of %d "
                    "fit in %d samples?)\n", i + 1, sc_strerror(st), cc.n_bursts, cc.burst_len,
                    p->n);
            return -1;
        }
        memmove(r->obs + w, r->obs + p->first, (size_t)n * sizeof *r->obs);
        p->first = w;
        p->n = n;
        w += n;
    }
    r->n_obs = w;
    free(truth);
    return 0;
}

/* run, growing the output arrays while they are what is full */
static int
run_sim(const sim_setup *s, sim_output *r)
{
    long k_max = (long)floor(s->cfg.span_s * s->cfg.rate_hz) + 1;
    int st;
    r->cap_obs = k_max < 200000 ? (int)k_max : 200000;
    r->cap_pass = 64 + (int)(s->cfg.span_s / 1200.0);
    for (;;) {
        sc_obs *o = realloc(r->obs, (size_t)r->cap_obs * sizeof *o);
        sc_sim_pass *p = realloc(r->pass, (size_t)r->cap_pass * sizeof *p);
        if (o)
            r->obs = o;
        if (p)
            r->pass = p;
        if (!o || !p) {
            fprintf(stderr, PROG ": out of memory\n");
            return -1;
        }
        st = sc_sim_run(&s->cfg, &s->st, &s->fr, &s->fm, g_nodes, NODES, r->obs, r->cap_obs,
                        &r->n_obs, r->pass, r->cap_pass, &r->n_pass);
        if (st != SC_EFULL)
            break;
        /* full: the passes' table, or else the samples' (a pass cut at the
         * end of the buffer may have been dropped, leaving n_obs below
         * cap_obs), or else something no growth here can help */
        if (r->n_pass >= r->cap_pass)
            r->cap_pass *= 4;
        else if (r->cap_obs < k_max)
            r->cap_obs = 4L * r->cap_obs < k_max ? 4 * r->cap_obs : (int)k_max;
        else
            break;
    }
    return st < 0 ? fail_status("simulation", st) : corrupt_passes(s, r);
}

static void
utc_text(const sim_setup *s, double t_s, char *buf, size_t n)
{
    if (obsfile_format_utc(s->lt, sc_time_add(s->t0, t_s), buf, n) < 0)
        snprintf(buf, n, "T0%+.3f s", t_s);
}

static void
summarise(const sim_setup *s, const sim_output *r, const sim_opts *o)
{
    int i;
    char a[64], b[64], m[64];
    if (r->n_pass == 0)
        fprintf(stderr, PROG ": no pass above the %g deg mask in %g s from %s.\n",
                o->mask_deg, o->span_s, o->epoch);
    for (i = 0; i < r->n_pass; i++) {
        const sc_sim_pass *p = &r->pass[i];
        utc_text(s, p->t_rise_s, a, sizeof a);
        utc_text(s, p->t_set_s, b, sizeof b);
        utc_text(s, p->t_max_el_s, m, sizeof m);
        fprintf(stderr, PROG ": pass %d of %d%s: %s %s to %s %s, %.3f s; maximum "
                "elevation %.4f deg at %s; %d samples at %g Hz.\n", i + 1, r->n_pass,
                o->pass == i + 1 ? " (written)" : "",
                p->flags & SC_SIM_PASS_OPEN_START ? "from the span's start" : "rise",
                a, p->flags & SC_SIM_PASS_OPEN_END ? "the span's end" : "set", b,
                p->t_set_s - p->t_rise_s, p->max_el_rad / SC_DEG_RAD, m, p->n, o->rate_hz);
    }
}

/* "k1=v1 k2=v2 ..." with lossless numbers */
static void
kv_list(char *buf, size_t n, const char *const *keys, const double *v, int nv)
{
    size_t used = 0;
    int i;
    buf[0] = '\0';
    for (i = 0; i < nv && used < n; i++) {
        char num[40];
        obsfile_format_double(v[i], num, sizeof num);
        used += (size_t)snprintf(buf + used, n - used, "%s%s=%s", i ? " " : "", keys[i], num);
    }
}

static int
meta_orbit(obsfile_meta *m, const sim_opts *o, const sim_setup *s)
{
    static const char *const el_keys[6] = {"a_m", "e", "i_deg", "raan_deg", "argp_deg", "m_deg"};
    static const char *const x_keys[6] = {"x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s"};
    int gcrs = o->orbit_frame == -1 ? o->orbit_kind == 1 : o->orbit_frame == 1;
    char v[OBSFILE_VALUE_MAX], g[40];
    int st = 0;
    kv_list(v, sizeof v, o->orbit_kind == 1 ? el_keys : x_keys, o->orbit, 6);
    obsfile_format_double(s->gm_m3_s2, g, sizeof g);
    st |= obsfile_meta_add(m, o->orbit_kind == 1 ? "orbit_elements" : "orbit_input",
                           "frame=%s %s%s%s", gcrs ? "gcrs" : "instant", v,
                           o->orbit_kind == 1 ? " gm_m3_s2=" : "", o->orbit_kind == 1 ? g : "");
    kv_list(v, sizeof v, x_keys, s->cfg.x0, 6);
    st |= obsfile_meta_add(m, "orbit_state", "frame=instant %s", v);
    return st;
}

/* the forward effects, one line each when used */
static int
meta_effects(obsfile_meta *m, const sim_opts *o)
{
    int st = 0;
    if (o->latency_s != 0.0)
        st |= obsfile_meta_add(m, "latency", "s=%.17g", o->latency_s);
    if (o->refraction)
        st |= obsfile_meta_add(m, "refraction", "model=ray_trace pressure_hpa=%.17g "
                               "temperature_c=%.17g rh_percent=%.17g scale_height_m=%.17g",
                               o->met[0], o->met[1], o->met[2], o->met[3]);
    if (o->iono)
        st |= obsfile_meta_add(m, "ionosphere", "tec_tecu=%.17g freq_ghz=%.17g shell_km=%.17g",
                               o->iono_v[0], o->iono_v[1], o->iono_v[2]);
    if (o->pointing[0] != 0.0 || o->pointing[1] != 0.0 || o->pointing[2] != 0.0
        || o->pointing[4] != 0.0 || o->range_scale[0] != 0.0 || o->range_scale[1] != 0.0)
        st |= obsfile_meta_add(m, "pointing", "collimation_mrad=%.17g nonorth_mrad=%.17g "
                               "tilt_mrad=%.17g tilt_az_deg=%.17g droop_mrad=%.17g "
                               "range_scale_ppm=%.17g range_offset_m=%.17g", o->pointing[0],
                               o->pointing[1], o->pointing[2], o->pointing[3], o->pointing[4],
                               o->range_scale[0], o->range_scale[1]);
    if (o->lowel[2] > 0.0)
        st |= obsfile_meta_add(m, "lowel_error", "el_mrad=%.17g range_m=%.17g top_deg=%.17g",
                               o->lowel[0], o->lowel[1], o->lowel[2]);
    if (o->outliers[0] > 0.0 || o->bursts[0] > 0.0 || o->gaps[0] > 0.0)
        st |= obsfile_meta_add(m, "corruption", "outlier_frac=%.17g outlier_k=%.17g "
                               "bursts=%.17g burst_len=%.17g burst_k=%.17g gaps=%.17g "
                               "gap_s=%.17g seed=%lu", o->outliers[0], o->outliers[1],
                               o->bursts[0], o->bursts[1], o->bursts[2], o->gaps[0],
                               o->gaps[1], o->have_corrupt_seed ? o->corrupt_seed : o->seed + 1);
    return st;
}

static int
meta_models(obsfile_meta *m, const sim_opts *o, const sim_setup *s)
{
    static const char *const b_keys[4] = {"range_m", "az_mrad", "el_mrad", "dt_s"};
    static const char *const e_keys[3] = {"xp_arcsec", "yp_arcsec", "dut1_s"};
    double eop[3] = {s->pole_arcsec[0], s->pole_arcsec[1], s->dut1_s};
    char v[OBSFILE_VALUE_MAX];
    int st = 0;
    kv_list(v, sizeof v, b_keys, o->bias, 4);
    st |= obsfile_meta_add(m, "bias", "%s", v);
    kv_list(v, sizeof v, b_keys, o->sigma, 3);
    st |= obsfile_meta_add(m, "sigma", "%s", v);
    st |= obsfile_meta_add(m, "seed", "%lu", o->seed);
    st |= obsfile_meta_add(m, "model", "gravity=%s sun_moon=%s light_time=%s tag=%s "
                           "frame_model=%s", models_gravity_names[o->gravity],
                           s->fm.third_body ? "on" : "off", o->light_time ? "on" : "off",
                           models_tag_names[o->tag], models_frame_names[o->frame_model]);
    kv_list(v, sizeof v, e_keys, eop, 3);
    st |= obsfile_meta_add(m, "eop", "%s", v);
    st |= obsfile_meta_add(m, "leap_seconds", "%s", s->leap_note);
    st |= obsfile_meta_add(m, "sampling", "rate_hz=%.17g mask_deg=%.17g span_s=%.17g "
                           "min_pass_s=%.17g", o->rate_hz, o->mask_deg, o->span_s,
                           o->min_pass_s);
    return st | meta_effects(m, o);
}

static int
meta_passes(obsfile_meta *m, const sim_opts *o, const sim_setup *s, const sim_output *r)
{
    int i, st = 0;
    st |= obsfile_meta_add(m, "passes", "%d found, %s written", r->n_pass,
                           o->pass ? "one" : "all");
    for (i = 0; i < r->n_pass; i++) {
        const sc_sim_pass *p = &r->pass[i];
        char a[64], b[64], key[32];
        if (o->pass && o->pass != i + 1)
            continue;
        utc_text(s, p->t_rise_s, a, sizeof a);
        utc_text(s, p->t_set_s, b, sizeof b);
        snprintf(key, sizeof key, "pass_%d", i + 1);
        st |= obsfile_meta_add(m, key, "rise_utc=%s set_utc=%s max_el_deg=%.6f samples=%d%s%s",
                               a, b, p->max_el_rad / SC_DEG_RAD, p->n,
                               p->flags & SC_SIM_PASS_OPEN_START ? " open_start" : "",
                               p->flags & SC_SIM_PASS_OPEN_END ? " open_end" : "");
    }
    return st;
}

static int
build_meta(obsfile_meta *m, const sim_opts *o, const sim_setup *s, const sim_output *r)
{
    char t0[64], v[OBSFILE_VALUE_MAX];
    int st = 0;
    obsfile_meta_init(m);
    st |= obsfile_meta_add(m, "format", "selfcal-obs 1 (docs/obs-format.md)");
    st |= obsfile_meta_add(m, "generator", PROG " %s", SELFCAL_VERSION_STRING);
    utc_text(s, 0.0, t0, sizeof t0);
    st |= obsfile_meta_add(m, "epoch_utc", "%s", t0);
    {
        static const char *const keys[3] = {"lat_deg", "lon_deg", "h_m"};
        kv_list(v, sizeof v, keys, o->station, 3);
        st |= obsfile_meta_add(m, "station", "%s", v);
    }
    st |= meta_orbit(m, o, s);
    st |= meta_models(m, o, s);
    st |= meta_passes(m, o, s, r);
    if (st) {
        fprintf(stderr, PROG ": too much metadata for the file header (too many passes?)\n");
        return -1;
    }
    return 0;
}

static int
write_output(const sim_opts *o, const sim_setup *s, const sim_output *r)
{
    static obsfile_meta meta;
    obsfile_error err;
    const char *name = o->out_path ? o->out_path : "(stdout)";
    int first = 0, n = r->n_obs, st;
    cli_out out;
    if (o->pass) {
        if (o->pass > r->n_pass) {
            fprintf(stderr, PROG ": --pass %ld: only %d pass(es) found\n", o->pass, r->n_pass);
            return -1;
        }
        first = r->pass[o->pass - 1].first;
        n = r->pass[o->pass - 1].n;
    }
    if (build_meta(&meta, o, s, r) < 0)
        return -1;
    if (cli_out_open(&out, o->out_path) < 0) /* "-" and no -o: stdout */
        return -1;
    st = obsfile_write(out.f, name, s->lt, &meta, r->obs + first, (size_t)n, &err);
    if (st < 0)
        fprintf(stderr, PROG ": %s\n", err.msg);
    /* a temporary beside the target, renamed over it when complete: an
     * error leaves the target as it was and removes nothing but ours */
    return cli_out_close(&out, st >= 0) < 0 ? -1 : 0;
}

/* ------------------------------------------------------------------------ */
/* --tle-out */

/* the TLE whose SGP4 orbit fits the true orbit over the span (a day at
 * most), sampled every 60 s, epoch T0 */
static int
write_tle(const sim_opts *o, const sim_setup *s)
{
    enum { TLE_NODES = 4096 };
    double span = s->cfg.span_s < SC_DAY_S ? s->cfg.span_s : SC_DAY_S, rms = 0.0;
    sc_traj_node *nodes = malloc(TLE_NODES * sizeof *nodes);
    sc_prop_config pc;
    sc_traj tr;
    sc_tle t;
    char l1[70], l2[70], err[300];
    cli_out out;
    int st;
    if (!nodes) {
        fprintf(stderr, PROG ": out of memory\n");
        return -1;
    }
    sc_prop_defaults(&pc);
    sc_traj_init(&tr, nodes, TLE_NODES);
    st = sc_propagate(&pc, sc_force_accel_cb, (void *)&s->fm, s->cfg.x0, 0.0, 0.0, span, &tr);
    if (st < 0 || tleorbit_fit(&s->fr, s->lt, s->dut1_s, s->pole_arcsec[0] * SC_ARCSEC_RAD,
                               s->pole_arcsec[1] * SC_ARCSEC_RAD, &tr, 0.0, span, 60.0, 0.0,
                               99999, &t, &rms, err, sizeof err) < 0) {
        fprintf(stderr, PROG ": --tle-out: %s\n", st < 0 ? sc_strerror(st) : err);
        free(nodes);
        return -1;
    }
    free(nodes);
    if (tle_format(&t, l1, l2) < 0) {
        fprintf(stderr, PROG ": --tle-out: the fitted elements do not fit the format\n");
        return -1;
    }
    fprintf(stderr, PROG ": TLE fitted to the true orbit over %.0f s: position rms %.0f m "
            "(SGP4's theory against the simulated force model)\n", span, rms);
    if (cli_out_open(&out, o->tle_path) < 0)
        return -1;
    fprintf(out.f, "SELFCAL-SIM SEED %lu\n%s\n%s\n", o->seed, l1, l2);
    return cli_out_close(&out, 1) < 0 ? -1 : 0;
}

/* --cpf-out: the true orbit as a CPF (version 2, target "selfcal-sim",
 * NORAD 99999): ITRF positions every 60 s over the span (a day at most) */
static int
write_cpf(const sim_opts *o, const sim_setup *s)
{
    enum { CPF_NODES = 4096 };
    const double step = 60.0;
    double span = s->cfg.span_s < SC_DAY_S ? s->cfg.span_s : SC_DAY_S;
    sc_traj_node *nodes = malloc(CPF_NODES * sizeof *nodes);
    sc_prop_config pc;
    sc_traj tr;
    sc_civil c0, c1;
    cli_out out;
    int st, k, nk = (int)floor(span / step);
    if (!nodes) {
        fprintf(stderr, PROG ": out of memory\n");
        return -1;
    }
    sc_prop_defaults(&pc);
    sc_traj_init(&tr, nodes, CPF_NODES);
    st = sc_propagate(&pc, sc_force_accel_cb, (void *)&s->fm, s->cfg.x0, 0.0, 0.0, nk * step, &tr);
    if (st < 0 || sc_time_to_utc(s->lt, s->t0, &c0) < 0 ||
        sc_time_to_utc(s->lt, sc_time_add(s->t0, nk * step), &c1) < 0 ||
        cli_out_open(&out, o->cpf_path) < 0) {
        if (st < 0)
            fprintf(stderr, PROG ": --cpf-out: %s\n", sc_strerror(st));
        free(nodes);
        return -1;
    }
    fprintf(out.f, "H1 CPF  2  SIM %4d %2d %2d %2d  1 01 selfcal-sim\n", c0.year, c0.month,
            c0.day, c0.hour);
    fprintf(out.f, "H2  9999901 9999 99999 %4d %2d %2d %2d %2d %2d %4d %2d %2d %2d %2d %2d %5.0f "
            "1 1  0 0 0 1\nH9\n", c0.year, c0.month, c0.day, c0.hour, c0.minute,
            (int)c0.second, c1.year, c1.month, c1.day, c1.hour, c1.minute, (int)c1.second, step);
    for (k = 0; st >= 0 && k <= nk; k++) {
        double x[6], m[3][3], r[3], djm0, djm;
        sc_civil c;
        int i, j;
        if ((st = sc_traj_eval(&tr, k * step, x, NULL)) < 0 ||
            (st = sc_iframe_to_itrs(&s->fr, k * step, m, NULL)) < 0 ||
            (st = sc_time_to_utc(s->lt, sc_time_add(s->t0, k * step), &c)) < 0)
            break;
        for (i = 0; i < 3; i++) {
            r[i] = 0.0;
            for (j = 0; j < 3; j++)
                r[i] += m[i][j] * x[j];
        }
        eraCal2jd(c.year, c.month, c.day, &djm0, &djm);
        fprintf(out.f, "10 0 %5.0f %12.6f  0 %17.3f %17.3f %17.3f\n", djm,
                c.hour * 3600.0 + c.minute * 60.0 + c.second, r[0], r[1], r[2]);
    }
    fprintf(out.f, "99\n");
    free(nodes);
    if (st < 0)
        fprintf(stderr, PROG ": --cpf-out: %s\n", sc_strerror(st));
    return cli_out_close(&out, st >= 0) < 0 || st < 0 ? -1 : 0;
}

/* ------------------------------------------------------------------------ */
/* --check */

static int
check_file(const sim_opts *o)
{
    static sim_setup s;
    obsfile_data d;
    obsfile_error err;
    char a[64], b[64];
    double rmin = INFINITY, rmax = 0.0, emax = -90.0;
    size_t i;
    int st, k;
    if (setup_leap(o, &s) < 0)
        return -1;
    obsfile_data_init(&d);
    if ((st = obsfile_read(o->check_path, s.lt, &d, &err)) < 0) {
        fprintf(stderr, PROG ": %s\n", err.msg);
        return -1;
    }
    if (st > 0)
        warn("some time tags are past the leap-second table's validity");
    for (i = 0; i < d.n; i++) {
        rmin = d.obs[i].range_m < rmin ? d.obs[i].range_m : rmin;
        rmax = d.obs[i].range_m > rmax ? d.obs[i].range_m : rmax;
        emax = d.obs[i].el_rad / SC_DEG_RAD > emax ? d.obs[i].el_rad / SC_DEG_RAD : emax;
    }
    obsfile_format_utc(s.lt, d.obs[0].t, a, sizeof a);
    obsfile_format_utc(s.lt, d.obs[d.n - 1].t, b, sizeof b);
    printf("%s: valid: %zu observations from %s to %s (%.3f s); range %.3f .. %.3f m; "
           "max elevation %.4f deg; %d columns; %d metadata lines", o->check_path, d.n, a, b,
           sc_time_diff(d.obs[d.n - 1].t, d.obs[0].t), rmin, rmax, emax, d.meta.n_columns,
           d.meta.n);
    for (k = 0; k < d.meta.n; k++)
        printf("%s%s", k ? ", " : ": ", d.meta.e[k].key);
    printf("\n");
    obsfile_free(&d);
    return 0;
}

int
main(int argc, char **argv)
{
    static sim_opts o;
    static sim_setup s;
    static sim_output r;
    int st;
    cli_set_prog(PROG);
    st = parse_args(argc, argv, &o);
    if (st == CLI_VERSION)
        return 0;
    if (st == CLI_HELP) {
        fputs(usage_text, stdout);
        fputs(usage_effects, stdout);
        fputs(usage_output, stdout);
        return 0;
    }
    if (st < 0 || check_opts(&o) < 0)
        return EXIT_USAGE;
    if (o.check_path)
        return check_file(&o) < 0 ? 1 : 0;
    st = setup_all(&o, &s);
    if (st < 0)
        return st == -2 ? EXIT_USAGE : 1;
    if (run_sim(&s, &r) < 0)
        return 1;
    summarise(&s, &r, &o);
    if (r.n_pass == 0) {
        fprintf(stderr, PROG ": nothing written\n");
        return 1;
    }
    st = write_output(&o, &s, &r);
    if (st >= 0 && o.tle_path)
        st = write_tle(&o, &s);
    if (st >= 0 && o.cpf_path)
        st = write_cpf(&o, &s);
    free(r.obs);
    free(r.pass);
    return st < 0 ? 1 : 0;
}
