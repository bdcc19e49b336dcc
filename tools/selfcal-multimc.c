/*
 * selfcal-multimc - Monte Carlo of the joint estimator (multiarc.h) for
 * every multi-pass configuration of multiscen.h: per configuration the
 * achieved standard deviation of each bias error next to the mean formal
 * sigma, the mean error, and the mean correlation of each bias with the
 * orbits; one Markdown table row per estimated bias (docs/multiarc.md).
 *
 * Exit status: 0 done, 2 usage error, 1 failure (simulation failed, or a
 * run did not converge).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "models.h"
#include "multimc.h"
#include "progress.h"
#include "selfcal/status.h"

#define PROG "selfcal-multimc"

static const char usage_text[] =
    "usage: " PROG " [--config NAME|all] [--runs N] [--seed S] [--rate HZ]\n"
    "                       [--gravity MODEL] [--no-sun-moon] [--dt-ms X] [--csv FILE]\n"
    "                       [-q]\n"
    "\n"
    "Simulates a configuration once (full field, Sun and Moon by default, in\n"
    "simulator and estimator), then N times adds seeded white noise at the\n"
    "seed's level (5 m, 0.14 mrad, 0.14 mrad) and solves jointly.\n"
    "\n"
    "  --config NAME   single | linked | indep | sats3 | radars2 | radars2ref | all\n"
    "                  (default all)\n"
    "  --runs N        runs per configuration (default 200)\n"
    "  --seed S        first noise seed (default 1; run k uses S + k)\n"
    "  --rate HZ       sample rate (default 10)\n"
    "  --gravity M     two-body | j2 | zonal6 | 20x20 | 40x40 (default 20x20)\n"
    "  --no-sun-moon   leave Sun and Moon out\n"
    "  --dt-ms X       a time-tag bias of X ms on radar 0, estimated\n"
    "  --csv FILE      one line per run (the last configuration's runs when 'all')\n"
    "  -q, --quiet     no progress line (shown on stderr when it is a terminal)\n"
    "  -h, --help      this text;  --version  the version\n";

typedef struct {
    multiscen *o;
    int config, runs, seed, quiet;
    const char *csv;
} mmc_opts;

static void
print_rows(const multiscen *ms, const mmc_summary *s)
{
    static const char *const nm[4] = {"R0 (m)", "A0 (mrad)", "E0 (mrad)", "dT (ms)"};
    static const double u[4] = {1.0, 1e3, 1e3, 1e3};
    int q, i;
    for (q = 0; q < ms->n_radars; q++)
        for (i = 0; i < 4; i++) {
            if (!s->estimated[q][i])
                continue;
            printf("| %-10s | %d | %-9s | %10.4g | %10.4g | %6.3f | %+10.3g | %.5f |\n",
                   ms_config_names[ms->config], q, nm[i], s->std_err[q][i] * u[i],
                   s->mean_sigma[q][i] * u[i], s->std_err[q][i] / s->mean_sigma[q][i],
                   s->mean_err[q][i] * u[i], s->mean_corr[q][i]);
        }
}

/* the runs (the per-run CSV to csv, may be NULL), the progress line on a
 * terminal */
static int
run_mmc(multiscen *ms, const char *name, const mmc_opts *m, mmc_summary *s, FILE *csv)
{
    static char what[48];
    int st;
    snprintf(what, sizeof what, "%s: run", name);
    progress_start(&progress_global, what, m->runs, m->quiet);
    st = mmc_run(ms, m->runs, (unsigned long)m->seed, s, csv, progress_cb);
    progress_end(&progress_global);
    return st;
}

static int
run_config(int config, const multiscen *opt, const mmc_opts *m)
{
    static multiscen ms;
    const char *csv = m->csv;
    mmc_summary s;
    cli_out out;
    int st, k, nobs = 0;
    ms_defaults(&ms, config);
    ms.gravity = opt->gravity;
    ms.sun_moon = opt->sun_moon;
    ms.rate_hz = opt->rate_hz;
    ms.bias[0][3] = opt->bias[0][3];
    ms.estimate_dt = opt->estimate_dt;
    if ((st = ms_build(&ms)) < 0) {
        fprintf(stderr, PROG ": %s: simulation failed: %s\n", ms_config_names[config],
                sc_strerror(st));
        ms_free(&ms);
        return 1;
    }
    /* the CSV through a temporary renamed over it when complete (cli.h) */
    if (csv && cli_out_open(&out, csv) < 0) {
        ms_free(&ms);
        return 1;
    }
    st = run_mmc(&ms, ms_config_names[config], m, &s, csv ? out.f : NULL);
    if (csv && cli_out_close(&out, st >= 0) < 0 && st >= 0)
        st = -1;
    for (k = 0; k < ms.n_tracks; k++)
        nobs += ms.track[k].n;
    printf("<!-- %s: %d runs, %d failed%s%s; %d tracks, %d observations, max el",
           ms_config_names[config], s.n_ok + s.n_fail, s.n_fail, s.n_fail ? ": " : "",
           s.n_fail ? s.first_fail_why : "", ms.n_tracks, nobs);
    for (k = 0; k < ms.n_tracks; k++)
        printf(" %.1f", ms.track[k].max_el_rad / SC_DEG_RAD);
    printf(" deg; %.1f iterations, sigma0^2 %.3f, %.3f s per solve -->\n", s.mean_iter,
           s.mean_s0sq, s.sec_per_run);
    if (st >= 0)
        print_rows(&ms, &s);
    ms_free(&ms);
    return st < 0 || s.n_fail ? 1 : 0;
}

static const cli_opt mmc_options[] = {
    {"--config", 0, CLI_VALUE}, {"--runs", 0, CLI_VALUE}, {"--seed", 0, CLI_VALUE},
    {"--gravity", 0, CLI_VALUE}, {"--rate", 0, CLI_VALUE}, {"--dt-ms", 0, CLI_VALUE},
    {"--csv", 0, CLI_VALUE}, {"--no-sun-moon", 0, CLI_FLAG}, {"--quiet", 'q', CLI_FLAG},
    CLI_OPT_END};

static int
set_option(void *ctx, const char *a, const char *val)
{
    static const char *const cfgs[MS_N_CONFIG + 1] = {"single", "linked", "indep", "sats3",
                                                      "radars2", "radars2ref", "all"};
    mmc_opts *m = ctx;
    multiscen *o = m->o;
    double dt;
    if (!a)
        return cli_usage_error("unexpected argument '%s'", val);
    if (!strcmp(a, "--no-sun-moon"))
        return o->sun_moon = 0, 0;
    if (!strcmp(a, "-q") || !strcmp(a, "--quiet"))
        return m->quiet = 1, 0;
    if (!strcmp(a, "--config"))
        return cli_parse_choice(a, val, cfgs, MS_N_CONFIG + 1, &m->config);
    if (!strcmp(a, "--runs"))
        return cli_parse_int(a, val, 2, 1000000, &m->runs);
    if (!strcmp(a, "--seed"))
        return cli_parse_int(a, val, 0, 2147483647, &m->seed);
    if (!strcmp(a, "--gravity"))
        return cli_parse_choice(a, val, models_gravity_names, MODELS_N_GRAVITY, &o->gravity);
    if (!strcmp(a, "--rate")) {
        if (cli_parse_double(a, val, &o->rate_hz) < 0)
            return -1;
        return o->rate_hz > 0 && o->rate_hz <= 100
               ? 0 : cli_usage_error("--rate: expected (0, 100] Hz");
    }
    if (!strcmp(a, "--dt-ms")) {
        if (cli_parse_double(a, val, &dt) < 0)
            return -1;
        o->bias[0][3] = dt * 1e-3;
        o->estimate_dt = 1;
        return fabs(dt) <= 100 ? 0 : cli_usage_error("--dt-ms: expected |X| <= 100 ms");
    }
    return (m->csv = val), 0;   /* --csv */
}

int
main(int argc, char **argv)
{
    static multiscen opt;
    mmc_opts m = {&opt, MS_N_CONFIG, 200, 1, 0, NULL};
    int st, c, bad = 0;
    cli_set_prog(PROG);
    sc_gsl_quiet();   /* the Monte Carlo drivers call GSL themselves */
    ms_defaults(&opt, 0);
    st = cli_parse(argc, argv, mmc_options, set_option, &m);
    if (st == CLI_HELP)
        fputs(usage_text, stdout);
    if (st != CLI_RUN)
        return st < 0 ? 2 : 0;
    printf("| config | radar | bias | sample sigma | formal sigma | ratio | mean error | "
           "corr with orbit |\n|---|---|---|---|---|---|---|---|\n");
    for (c = 0; c < MS_N_CONFIG; c++) {
        if (m.config != MS_N_CONFIG && c != m.config)
            continue;
        bad |= run_config(c, &opt, &m);
        fflush(stdout);
    }
    return bad;
}
