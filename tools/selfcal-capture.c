/*
 * selfcal-capture - what a unit capture holds, and its passes cut out as
 * files: "list" prints the capture's header (site, station, configuration
 * digest) and its passes (arcs at gaps, as selfcal-replay splits a file);
 * "cut" writes one pass (or every pass) as a plain observation CSV or a
 * CCSDS TDM, with the station from the capture, decoded by the daemon's
 * own chain (lexer, time tags, merge: io_capture_to_obs), so that the file
 * holds what the daemon saw.
 *
 * Exit status: 0 ok; 1 bad input data (a damaged capture: its offset, a
 * pass that does not exist) or a write error; 2 usage error.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "leapfile.h"
#include "obsfile.h"
#include "obsinput.h"
#include "tdm.h"
#include "selfcal/selfcal.h"

#define PROG "selfcal-capture"
#define MAX_ARCS 4096
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2 };

static const char usage_text[] =
    "usage: " PROG " list [options] CAPTURE\n"
    "       " PROG " cut [options] CAPTURE (-o OUT | -d DIR)\n"
    "\n"
    "A unit capture (\"# selfcal-capture 1\", what selfcald records: every\n"
    "byte the units sent, docs/wire-protocols.md) is decoded by the daemon's\n"
    "own chain and split into passes at gaps, as selfcal-replay splits a\n"
    "file.  'list' prints the capture's station and its passes (start, end,\n"
    "samples, duration, highest elevation); 'cut' writes passes as files a\n"
    "person or another tool can read: the plain observation CSV\n"
    "(docs/obs-format.md) or a CCSDS TDM (docs/tdm.md), with the station\n"
    "from the capture's header ('# station:' line, TDM COMMENT).\n"
    "\n"
    "Options:\n"
    "  --pass N            cut: the N-th pass (1-based; default: every pass)\n"
    "  --tdm               cut: write TDMs instead of CSVs\n"
    "  -o OUT, --output OUT  cut: the file (one pass)\n"
    "  -d DIR, --dir DIR   cut: a directory (created), one file per pass:\n"
    "                      pass-NNN.csv (or .tdm)\n"
    "  --arc-gap S         a gap between tags longer than S seconds ends a pass\n"
    "                      (default the longer of 60 s and 10 median sampling\n"
    "                      intervals)\n"
    "  --station-name NAME --object NAME  the TDM's participants (RADAR, UNKNOWN)\n"
    "  --leap-seconds FILE leap-second list (default " LEAPFILE_DEFAULT ")\n"
    "  -h, --help          this text;  --version  the version\n"
    "Options take their value as the next argument or after '='.\n"
    "Exit status: 0 ok; 1 bad input data (a damaged capture, a pass that does\n"
    "not exist) or a write error; 2 usage error.\n";

typedef struct {
    int command, cut, tdm, pass;   /* command: 'list' or 'cut' read */
    double arc_gap_s;
    const char *cap, *out, *dir, *leap_path, *station_name, *object;
} cap_opts;

static int
set_value(void *ctx, const char *opt, const char *v)
{
    cap_opts *o = ctx;
    if (!strcmp(opt, "--pass"))
        return cli_parse_int(opt, v, 1, MAX_ARCS, &o->pass);
    if (!strcmp(opt, "-o") || !strcmp(opt, "--output"))
        return (o->out = v), 0;
    if (!strcmp(opt, "-d") || !strcmp(opt, "--dir"))
        return (o->dir = v), 0;
    if (!strcmp(opt, "--leap-seconds"))
        return (o->leap_path = v), 0;
    if (!strcmp(opt, "--station-name"))
        return (o->station_name = v), 0;
    if (!strcmp(opt, "--object"))
        return (o->object = v), 0;
    if (!strcmp(opt, "--arc-gap")) {
        if (cli_parse_double(opt, v, &o->arc_gap_s) < 0)
            return -1;
        return o->arc_gap_s > 0.0 && isfinite(o->arc_gap_s)
               ? 0 : cli_usage_error("%s: expected a gap > 0 s", opt);
    }
    return cli_usage_error("unknown option '%s'", opt);
}

static const cli_opt capture_options[] = {
    {"--pass", 0, CLI_VALUE}, {"--output", 'o', CLI_VALUE}, {"--dir", 'd', CLI_VALUE},
    {"--leap-seconds", 0, CLI_VALUE}, {"--station-name", 0, CLI_VALUE},
    {"--object", 0, CLI_VALUE}, {"--arc-gap", 0, CLI_VALUE}, {"--tdm", 0, CLI_FLAG},
    CLI_OPT_END};

/* the command first ('list' or 'cut'), then options and the CAPTURE */
static int
on_option(void *ctx, const char *opt, const char *v)
{
    cap_opts *o = ctx;
    if (!o->command) {
        if (opt || (strcmp(v, "list") && strcmp(v, "cut")))
            return cli_usage_error("expected a command: 'list' or 'cut'");
        o->cut = !strcmp(v, "cut");
        return (o->command = 1), 0;
    }
    if (!opt) {
        if (o->cap)
            return cli_usage_error("more than one capture ('%s', '%s')", o->cap, v);
        return (o->cap = v), 0;
    }
    if (!v)
        return (o->tdm = 1), 0;   /* --tdm */
    return set_value(o, opt, v);
}

/* CLI_RUN, CLI_HELP, CLI_VERSION (printed) or -1 (usage error) */
static int
parse_args(int argc, char **argv, cap_opts *o)
{
    int st;
    memset(o, 0, sizeof *o);
    if ((st = cli_parse(argc, argv, capture_options, on_option, o)) != CLI_RUN)
        return st;
    if (!o->command)
        return cli_usage_error("expected a command: 'list' or 'cut'");
    if (!o->cap)
        return cli_usage_error("no CAPTURE");
    if (!o->cut && (o->out || o->dir || o->tdm || o->pass))
        return cli_usage_error("-o, -d, --tdm and --pass are for 'cut'");
    if (o->cut && !!o->out == !!o->dir)
        return cli_usage_error("cut: one of -o OUT (one pass) or -d DIR");
    return 0;
}

static void
print_station(const obsfile_data *d)
{
    const char *s = obsfile_meta_get(&d->meta, "station");
    printf("  station: %s\n", s ? s : "(none in the capture's configuration: give --station "
           "to selfcal-replay)");
}

static int
write_pass(const cap_opts *o, const sc_leap_table *lt, const obsfile_data *d,
           const sc_arc_span *a, int k, const char *path)
{
    cli_out out;
    int st;
    if (cli_out_open(&out, path) < 0)
        return EX_DATA;
    if (o->tdm) {
        tdm_write_config wc;
        tdm_error e;
        tdm_write_defaults(&wc);
        if (o->station_name)
            wc.station = o->station_name;
        if (o->object)
            wc.object = o->object;
        st = tdm_write(out.f, path, lt, &wc, &d->meta, d->obs + a->first, (size_t)a->n, &e);
        if (st < 0)
            fprintf(stderr, PROG ": %s: %s\n", path, e.msg);
    } else {
        obsfile_error e;
        st = obsfile_write(out.f, path, lt, &d->meta, d->obs + a->first, (size_t)a->n, &e);
        if (st < 0)
            fprintf(stderr, PROG ": %s: %s\n", path, e.msg);
    }
    if (cli_out_close(&out, st >= 0) < 0 || st < 0)
        return EX_DATA;
    fprintf(stderr, PROG ": pass %d: %ld samples -> %s\n", k + 1, (long)a->n, path);
    return EX_OK;
}

static int
run(const cap_opts *o)
{
    static sc_arc_span arcs[MAX_ARCS];
    static sc_leap_table lts;
    const sc_leap_table *lt = NULL;
    obsfile_data d;
    double gap;
    char t[200], path[4096], msg[400];
    int n_arcs = 0, k, st, ex = EX_OK, use_lt = 0;
    st = leapfile_load(o->leap_path, 0, &lts, &use_lt, msg, sizeof msg);
    if (st == LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return EX_DATA;
    }
    if (msg[0])
        fprintf(stderr, PROG ": warning: %s\n", msg);
    lt = use_lt ? &lts : NULL;
    if (!obsinput_is_capture(o->cap)) {
        fprintf(stderr, PROG ": %s: not a unit capture (no '# selfcal-capture' first line)\n",
                o->cap);
        return EX_DATA;
    }
    obsfile_data_init(&d);
    if (obsinput_read(PROG, o->cap, lt, 0, &d, NULL) < 0)
        return EX_DATA;
    gap = o->arc_gap_s;
    if (!(gap > 0.0) && sc_arc_gap_default(d.obs, (long)d.n, &gap) < 0)
        gap = SC_ARC_GAP_MIN_S;
    st = sc_arc_split(d.obs, (long)d.n, gap, arcs, MAX_ARCS, &n_arcs);
    if (st < 0) {
        fprintf(stderr, PROG ": %s: %s\n", o->cap, st == SC_EFULL
                ? "more passes than this tool takes (4096): give a longer --arc-gap"
                : "observations out of time order");
        obsfile_free(&d);
        return EX_DATA;
    }
    if (!o->cut) {
        printf("%s: %zu observations, %d pass%s at gaps > %g s\n", o->cap, d.n, n_arcs,
               n_arcs == 1 ? "" : "es", gap);
        print_station(&d);
        for (k = 0; k < n_arcs; k++) {
            obsfile_arc_text(lt, &arcs[k], t, sizeof t);
            printf("  pass %d: %s\n", k + 1, t);
        }
    } else if (o->pass > n_arcs) {
        fprintf(stderr, PROG ": %s: no pass %d (it holds %d)\n", o->cap, o->pass, n_arcs);
        ex = EX_DATA;
    } else if (o->out) {
        if (!o->pass && n_arcs > 1) {
            fprintf(stderr, PROG ": %s: %d passes: say which (--pass N), or cut them all "
                    "into a directory (-d DIR)\n", o->cap, n_arcs);
            ex = EX_DATA;
        } else {
            ex = write_pass(o, lt, &d, &arcs[o->pass ? o->pass - 1 : 0], o->pass ? o->pass - 1 : 0,
                            o->out);
        }
    } else {
        if (mkdir(o->dir, 0777) < 0 && errno != EEXIST) {
            fprintf(stderr, PROG ": %s: %s\n", o->dir, strerror(errno));
            ex = EX_DATA;
        }
        for (k = 0; ex == EX_OK && k < n_arcs; k++) {
            if (o->pass && k != o->pass - 1)
                continue;
            snprintf(path, sizeof path, "%s/pass-%03d.%s", o->dir, k + 1, o->tdm ? "tdm" : "csv");
            ex = write_pass(o, lt, &d, &arcs[k], k, path);
        }
    }
    obsfile_free(&d);
    return ex;
}

int
main(int argc, char **argv)
{
    cap_opts o;
    int st;
    cli_set_prog(PROG);
    sc_gsl_quiet();
    st = parse_args(argc, argv, &o);
    if (st == CLI_VERSION)
        return EX_OK;
    if (st == CLI_HELP) {
        fputs(usage_text, stdout);
        return EX_OK;
    }
    if (st < 0)
        return EX_USAGE;
    return run(&o);
}
