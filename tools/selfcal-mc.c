/*
 * selfcal-mc - Monte Carlo of single-arc self-calibration on the seed's
 * scenario: noise sigmas in, the statistics of the bias errors out (mean,
 * standard deviation, mean formal sigma, NEES against chi-square(3)).
 *
 * Exit status: 0 done, 2 usage error, 1 failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "mc.h"
#include "models.h"
#include "progress.h"
#include "selfcal/status.h"

#define PROG "selfcal-mc"

static const char usage_text[] =
    "usage: " PROG " [--runs N] [--seed S] [--sigma R_M,A_MRAD,E_MRAD]\n"
    "                  [--bias R_M,A_MRAD,E_MRAD] [--gravity MODEL] [--rate HZ]\n"
    "                  [--csv FILE] [--sun-moon] [-q]\n"
    "\n"
    "Simulates the seed paper's pass (800 km near-polar LEO over 40 N 116 E,\n"
    "the 70-degree pass, 5-degree mask) once, then N times adds seeded white\n"
    "noise and estimates the biases with the single-arc estimator (the same\n"
    "model in simulator and estimator, tighter integration in the simulator).\n"
    "Prints, per bias, the mean error with its standard error, the sample\n"
    "standard deviation next to the mean formal sigma, and the normalised\n"
    "estimation error squared (NEES) of the bias triple against chi2(3).\n"
    "\n"
    "  --runs N        runs (default 200)\n"
    "  --seed S        first noise seed (default 1; run k uses S + k)\n"
    "  --sigma ...     noise and weights (default 5,0.14,0.14: the seed's)\n"
    "  --bias ...      true biases (default 210,11,-21: Table 1 case 1)\n"
    "  --gravity M     two-body | j2 | zonal6 | 20x20 | 40x40 (default zonal6)\n"
    "  --sun-moon      add Sun and Moon (default off)\n"
    "  --rate HZ       sample rate (default 10)\n"
    "  --csv FILE      one line per run\n"
    "  -q, --quiet     no progress line (shown on stderr when it is a terminal)\n"
    "  -h, --help      this text;  --version  the version\n";

typedef struct {
    scenario *sc;
    mc_config mc;
    double bias[3];
    const char *csv;
    int quiet;
} mc_opts;

static const cli_opt mc_options[] = {
    {"--runs", 0, CLI_VALUE}, {"--seed", 0, CLI_VALUE}, {"--sigma", 0, CLI_VALUE},
    {"--bias", 0, CLI_VALUE}, {"--gravity", 0, CLI_VALUE}, {"--rate", 0, CLI_VALUE},
    {"--csv", 0, CLI_VALUE}, {"--sun-moon", 0, CLI_FLAG}, {"--quiet", 'q', CLI_FLAG},
    CLI_OPT_END};

static int
set_option(void *ctx, const char *a, const char *val)
{
    mc_opts *o = ctx;
    double v[3];
    int st;
    if (!a)
        return cli_usage_error("unexpected argument '%s'", val);
    if (!strcmp(a, "--sun-moon"))
        return o->sc->sun_moon = 1, 0;
    if (!strcmp(a, "-q") || !strcmp(a, "--quiet"))
        return o->quiet = 1, 0;
    if (!strcmp(a, "--runs"))
        return cli_parse_int(a, val, 2, 1000000, &o->mc.runs);
    if (!strcmp(a, "--seed")) {
        int sd;
        st = cli_parse_int(a, val, 0, 2147483647, &sd);
        o->mc.seed0 = (unsigned long)sd;
        return st;
    }
    if (!strcmp(a, "--sigma")) {
        if (cli_parse_list(a, val, 3, 3, v, "R_M,A_MRAD,E_MRAD") < 0)
            return -1;
        o->mc.sigma[0] = v[0]; o->mc.sigma[1] = v[1] * 1e-3; o->mc.sigma[2] = v[2] * 1e-3;
        return v[0] > 0 && v[1] > 0 && v[2] > 0
               ? 0 : cli_usage_error("--sigma: every sigma must be > 0");
    }
    if (!strcmp(a, "--bias")) {
        if (cli_parse_list(a, val, 3, 3, v, "R_M,A_MRAD,E_MRAD") < 0)
            return -1;
        o->bias[0] = v[0]; o->bias[1] = v[1] * 1e-3; o->bias[2] = v[2] * 1e-3;
        /* 10 km and 100 mrad: five times the biases the solve is shown
         * to converge from (README); beyond, a typo, not a radar */
        if (cli_check_range(a, v[0], -1e4, 1e4, "R_M must be within 10 km") < 0
            || cli_check_range(a, v[1], -100, 100, "A_MRAD must be within 100 mrad") < 0
            || cli_check_range(a, v[2], -100, 100, "E_MRAD must be within 100 mrad") < 0)
            return -1;
        return 0;
    }
    if (!strcmp(a, "--gravity"))
        return cli_parse_choice(a, val, models_gravity_names, MODELS_N_GRAVITY, &o->sc->gravity);
    if (!strcmp(a, "--rate")) {
        if (cli_parse_double(a, val, &o->sc->rate_hz) < 0)
            return -1;
        return o->sc->rate_hz > 0 && o->sc->rate_hz <= 1000
               ? 0 : cli_usage_error("--rate: expected (0, 1000] Hz");
    }
    return (o->csv = val), 0;   /* --csv */
}

/* the runs (the per-run CSV to csv, may be NULL), the progress line on a
 * terminal */
static int
run_mc(scenario *sc, const mc_opts *o, mc_summary *s, FILE *csv)
{
    int st;
    progress_start(&progress_global, "run", o->mc.runs, o->quiet);
    st = mc_run(sc, &o->mc, s, csv, progress_cb);
    progress_end(&progress_global);
    return st;
}

int
main(int argc, char **argv)
{
    static scenario sc;
    mc_opts o = {&sc, {200, 1, {5.0, 0.14e-3, 0.14e-3}}, {210.0, 11e-3, -21e-3}, NULL, 0};
    mc_summary s;
    cli_out out;
    int i, st;
    cli_set_prog(PROG);
    sc_gsl_quiet();   /* the Monte Carlo drivers call GSL themselves */
    scenario_defaults(&sc);
    st = cli_parse(argc, argv, mc_options, set_option, &o);
    if (st == CLI_HELP)
        fputs(usage_text, stdout);
    if (st != CLI_RUN)
        return st < 0 ? 2 : 0;
    for (i = 0; i < 3; i++)
        sc.bias[i] = o.bias[i];
    if ((st = scenario_run(&sc)) < 0) {
        fprintf(stderr, PROG ": simulation failed: %s\n", sc_strerror(st));
        return 1;
    }
    /* the CSV through a temporary renamed over it when complete (cli.h) */
    if (o.csv && cli_out_open(&out, o.csv) < 0)
        return 1;
    st = run_mc(&sc, &o, &s, o.csv ? out.f : NULL);
    if (st < 0)
        fprintf(stderr, PROG ": %s\n", sc_strerror(st));
    if ((o.csv && cli_out_close(&out, st >= 0) < 0) || st < 0)
        return 1;
    printf("%d runs (%d failed), %d observations per pass, max elevation %.1f deg, "
           "gravity %s, mean %.1f iterations\n", s.n_ok + s.n_fail, s.n_fail, sc.n,
           sc.max_el_rad / SC_DEG_RAD, models_gravity_names[sc.gravity], s.mean_iter);
    printf("noise sigma %.3g m, %.3g mrad, %.3g mrad\n", o.mc.sigma[0], o.mc.sigma[1] * 1e3,
           o.mc.sigma[2] * 1e3);
    printf("%-10s %14s %12s %14s %14s %8s\n", "bias", "mean error", "std error",
           "sample sigma", "formal sigma", "ratio");
    for (i = 0; i < 3; i++) {
        static const char *const nm[3] = {"R0 (m)", "A0 (mrad)", "E0 (mrad)"};
        double u = i ? 1e3 : 1.0;
        printf("%-10s %+14.6g %12.3g %14.6g %14.6g %8.4f\n", nm[i], s.mean_err[i] * u,
               s.std_err[i] / sqrt(s.n_ok) * u, s.std_err[i] * u, s.mean_sigma[i] * u,
               s.std_err[i] / s.mean_sigma[i]);
    }
    printf("NEES of (R0, A0, E0): mean %.3f (chi2(3): 3 +- %.3f), above the 95%% point "
           "%.1f%% (expected 5%%), KS D %.4f (5%% critical %.4f)\n", s.nees_mean, sqrt(6.0 / s.n_ok),
           100 * s.nees_frac_95, s.ks_d, 1.358 / sqrt(s.n_ok));
    return s.n_fail ? 1 : 0;
}
