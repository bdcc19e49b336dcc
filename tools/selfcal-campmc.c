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
 */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campmc.h"
#include "cli.h"
#include "models.h"

static void
progress(int done, int runs)
{
    if (done % 10 == 0 || done == runs)
        fprintf(stderr, "selfcal-campmc: %d / %d runs\n", done, runs);
}

static void
usage(FILE *f)
{
    fputs("usage: selfcal-campmc [--days D] [--sats N] [--runs N] [--seed S] [--same-model]\n"
          "                      [--truth-field 20|40] [--truth-drag off|exp|hp] [--no-srp]\n"
          "                      [--np-bin S] [--verbose]\n"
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
          "  3 sigma (--verbose: also one line per run).  Exit 0; 1 on bad usage; 2 when the scenario cannot be built.\n", f);
}

int
main(int argc, char **argv)
{
    static const struct option opts[] = {
        {"days", required_argument, NULL, 'd'}, {"sats", required_argument, NULL, 'n'},
        {"runs", required_argument, NULL, 'r'}, {"seed", required_argument, NULL, 's'},
        {"same-model", no_argument, NULL, 'm'}, {"help", no_argument, NULL, 'h'},
        {"truth-field", required_argument, NULL, 'f'}, {"no-srp", no_argument, NULL, 'p'},
        {"truth-drag", required_argument, NULL, 'g'}, {"np-bin", required_argument, NULL, 'b'},
        {"verbose", no_argument, NULL, 'v'},
        {NULL, 0, NULL, 0}};
    static campscen cs;
    sc_camp_config c;
    sc_camp_radar r;
    campmc_result mr;
    double days = 3.0;
    int sats = 3, runs = 100, same = 0, o, t, st, truth_field = 40, no_srp = 0,
        truth_drag = SC_DRAG_HP;
    double np_bin = 1.0;
    unsigned long seed = 1;
    if (cli_version(argc, argv, "selfcal-campmc"))
        return 0;
    sc_gsl_quiet();
    while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        char *end = NULL;
        switch (o) {
        case 'd': days = strtod(optarg, &end); break;
        case 'n': sats = (int)strtol(optarg, &end, 10); break;
        case 'r': runs = (int)strtol(optarg, &end, 10); break;
        case 's': seed = strtoul(optarg, &end, 10); break;
        case 'm': same = 1; break;
        case 'f': truth_field = (int)strtol(optarg, &end, 10); break;
        case 'p': no_srp = 1; break;
        case 'b': np_bin = strtod(optarg, &end); break;
        case 'v': campmc_trace = stdout; break;
        case 'g':
            truth_drag = strcmp(optarg, "exp") == 0 ? SC_DRAG_EXP
                         : strcmp(optarg, "hp") == 0 ? SC_DRAG_HP
                         : strcmp(optarg, "off") == 0 ? SC_DRAG_OFF : -1;
            if (truth_drag < 0) {
                fprintf(stderr, "selfcal-campmc: --truth-drag off|exp|hp\n");
                return 1;
            }
            break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 1;
        }
        if (end && *end) {
            fprintf(stderr, "selfcal-campmc: bad number '%s'\n", optarg);
            return 1;
        }
    }
    if (!(days > 0.0 && days <= 7.0) || sats < 1 || sats > CS_MAX_SATS || runs < 2) {
        fprintf(stderr, "selfcal-campmc: --days in (0, 7], --sats 1..3, --runs >= 2\n");
        return 1;
    }
    cs_defaults(&cs);
    cs.days = days;
    cs.n_sats = sats;
    if (truth_field != 20 && truth_field != 40) {
        fprintf(stderr, "selfcal-campmc: --truth-field 20 or 40\n");
        return 1;
    }
    cs.truth_gravity = truth_field == 20 ? MODELS_FIELD20 : MODELS_FIELD40;
    cs.truth_drag = truth_drag;
    cs.truth_srp = !no_srp;
    cs.np_bin_s = np_bin;
    if (same) {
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
           days, sats, cs.n_pass, same ? "the estimator's model" : "richer than the estimator",
           runs, seed);
    if ((st = campmc_run(&cs, &c, &r, runs, seed, progress, &mr)) < 0) {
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
