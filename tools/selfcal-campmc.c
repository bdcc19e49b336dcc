/*
 * selfcal-campmc - Monte Carlo of the campaign solve: a simulated
 * campaign (one radar, up to three satellites, every pointing term), one
 * simulation, then RUNS noise draws solved each; per term the sample
 * standard deviation of the estimates against the mean formal sigma (the
 * same model in simulator and estimator) or the mean consider sigma (the
 * simulator's truth richer than the estimator).
 *
 *   selfcal-campmc [--days D] [--sats N] [--runs N] [--seed S] [--same-model]
 *                  [--truth-field 20|40] [--truth-drag off|exp|hp] [--no-srp]
 *                  [--np-bin S] [--verbose] [--quiet]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campmc.h"
#include "cli.h"
#include "models.h"
#include "progress.h"

/* on a terminal the progress line; else (a log) a line every 10 runs, as
 * before the progress line existed; nothing with --quiet */
static progress pg;
static int quiet;

static void
show_progress(int done, int runs)
{
    if (pg.on)
        progress_show(&pg, done);
    else if (!quiet && (done % 10 == 0 || done == runs))
        fprintf(stderr, "selfcal-campmc: %d / %d runs\n", done, runs);
}

static void
usage(FILE *f)
{
    fputs("usage: selfcal-campmc [--days D] [--sats N] [--runs N] [--seed S] [--same-model]\n"
          "                      [--truth-field 20|40] [--truth-drag off|exp|hp] [--no-srp]\n"
          "                      [--np-bin S] [--verbose] [-q]\n"
          "  A simulated calibration campaign (one radar at 40 N 116 E, N <= 3 satellites\n"
          "  in different planes, D days at 5 Hz, every pointing term at 0.05-0.2 mrad,\n"
          "  RS 8 ppm, the seed's noise, 1-s normal points) solved RUNS times with noise\n"
          "  seeds S, S+1, ...  Default: 3 days, 3 satellites, 100 runs, seed 1, the\n"
          "  truth richer than the estimator (40x40 + Harris-Priester drag + solar\n"
          "  pressure against 20x20 + a drag scale).  --same-model: the simulator uses\n"
          "  the estimator's model (20x20, exponential drag), so the formal sigmas are\n"
          "  tested.  --truth-field, --truth-drag, --no-srp change one part of the\n"
          "  richer truth (default 40, hp, with solar pressure); --np-bin the\n"
          "  normal-point bin (default 1 s; 0 = the samples).  Prints per term: mean\n"
          "  error, sample sd, mean formal and consider sigma, sd / sigma, runs within\n"
          "  3 sigma (--verbose: also one line per run).  -q, --quiet: no progress\n"
          "  (a line rewritten in place when stderr is a terminal, else a line every\n"
          "  10 runs).  -h, --help this text; --version the version.\n"
          "  Exit 0; 1 on bad usage; 2 when the scenario cannot be built.\n", f);
}

typedef struct {
    double days, np_bin;
    int sats, runs, same, truth_field, no_srp, truth_drag;
    unsigned long seed;
} campmc_opts;

static const cli_opt campmc_options[] = {
    {"--days", 0, CLI_VALUE}, {"--sats", 0, CLI_VALUE}, {"--runs", 0, CLI_VALUE},
    {"--seed", 0, CLI_VALUE}, {"--same-model", 0, CLI_FLAG},
    {"--truth-field", 0, CLI_VALUE}, {"--no-srp", 0, CLI_FLAG},
    {"--truth-drag", 0, CLI_VALUE}, {"--np-bin", 0, CLI_VALUE},
    {"--verbose", 0, CLI_FLAG}, {"--quiet", 'q', CLI_FLAG}, CLI_OPT_END};

static int
set_option(void *ctx, const char *opt, const char *v)
{
    campmc_opts *o = ctx;
    char *end = NULL;
    if (!opt)
        return cli_usage_error("unexpected argument '%s'", v);
    if (!strcmp(opt, "--same-model")) o->same = 1;
    else if (!strcmp(opt, "--no-srp")) o->no_srp = 1;
    else if (!strcmp(opt, "--verbose")) campmc_trace = stdout;
    else if (!strcmp(opt, "-q") || !strcmp(opt, "--quiet")) quiet = 1;
    else if (!strcmp(opt, "--days")) o->days = strtod(v, &end);
    else if (!strcmp(opt, "--sats")) o->sats = (int)strtol(v, &end, 10);
    else if (!strcmp(opt, "--runs")) o->runs = (int)strtol(v, &end, 10);
    else if (!strcmp(opt, "--seed")) o->seed = strtoul(v, &end, 10);
    else if (!strcmp(opt, "--truth-field")) o->truth_field = (int)strtol(v, &end, 10);
    else if (!strcmp(opt, "--np-bin")) o->np_bin = strtod(v, &end);
    else {   /* --truth-drag */
        o->truth_drag = strcmp(v, "exp") == 0 ? SC_DRAG_EXP
                        : strcmp(v, "hp") == 0 ? SC_DRAG_HP
                        : strcmp(v, "off") == 0 ? SC_DRAG_OFF : -1;
        if (o->truth_drag < 0) {
            fprintf(stderr, "selfcal-campmc: --truth-drag off|exp|hp\n");
            return -1;
        }
    }
    if (end && (*end || end == v)) {
        fprintf(stderr, "selfcal-campmc: bad number '%s'\n", v);
        return -1;
    }
    return 0;
}

int
main(int argc, char **argv)
{
    static campscen cs;
    campmc_opts o = {3.0, 1.0, 3, 100, 0, 40, 0, SC_DRAG_HP, 1};
    sc_camp_config c;
    sc_camp_radar r;
    campmc_result mr;
    int t, st;
    cli_set_prog("selfcal-campmc");
    sc_gsl_quiet();
    st = cli_parse(argc, argv, campmc_options, set_option, &o);
    if (st == CLI_HELP)
        usage(stdout);
    if (st != CLI_RUN)
        return st < 0 ? 1 : 0;
    if (!(o.days > 0.0 && o.days <= 7.0) || o.sats < 1 || o.sats > CS_MAX_SATS || o.runs < 2) {
        fprintf(stderr, "selfcal-campmc: --days in (0, 7], --sats 1..3, --runs >= 2\n");
        return 1;
    }
    cs_defaults(&cs);
    cs.days = o.days;
    cs.n_sats = o.sats;
    if (o.truth_field != 20 && o.truth_field != 40) {
        fprintf(stderr, "selfcal-campmc: --truth-field 20 or 40\n");
        return 1;
    }
    cs.truth_gravity = o.truth_field == 20 ? MODELS_FIELD20 : MODELS_FIELD40;
    cs.truth_drag = o.truth_drag;
    cs.truth_srp = !o.no_srp;
    cs.np_bin_s = o.np_bin;
    if (o.same) {
        cs.truth_gravity = cs.est_gravity;
        cs.truth_drag = SC_DRAG_EXP;
        cs.truth_srp = 0;
    }
    if ((st = cs_build(&cs)) < 0) {
        fprintf(stderr, "selfcal-campmc: scenario: %s\n", sc_strerror(st));
        return 2;
    }
    cs_camp_setup(&cs, &c, &r);
    printf("campaign: %.1f days, %d satellites, %d passes; truth %s; %d runs from seed %lu\n",
           o.days, o.sats, cs.n_pass, o.same ? "the estimator's model" : "richer than the estimator",
           o.runs, o.seed);
    progress_start(&pg, "run", o.runs, quiet);
    st = campmc_run(&cs, &c, &r, o.runs, o.seed, show_progress, &mr);
    progress_end(&pg);
    if (st < 0) {
        fprintf(stderr, "selfcal-campmc: %s\n", sc_strerror(st));
        return 2;
    }
    printf("%d runs, %d failed, %.1f s of solves (%.2f s each)\n", mr.runs, mr.failed,
           mr.seconds, mr.seconds / mr.runs);
    printf("term   unit   mean err     sd         sigma      consider   sd/sigma sd/cons  "
           "within 3 sigma\n");
    for (t = 0; t < SC_CT_N; t++) {
        const char *u;
        double s = sc_camp_term_unit_scale(t, &u);
        if (!mr.estimated[t])
            continue;
        printf("%-6s %-5s %+10.6f %10.6f %10.6f %10.6f %8.3f %8.3f %d / %d\n",
               sc_camp_term_name(t), u, mr.mean_err[t] * s, mr.sd[t] * s, mr.sigma[t] * s,
               mr.sigma_consider[t] * s, mr.sd[t] / mr.sigma[t],
               mr.sd[t] / mr.sigma_consider[t], mr.within3[t], mr.estimated[t]);
    }
    cs_free(&cs);
    return 0;
}
