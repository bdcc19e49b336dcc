/*
 * selfcal-tdm - convert between the plain observation CSV
 * (docs/obs-format.md) and the CCSDS Tracking Data Message (503.0-B-2,
 * KVN; docs/tdm.md), or check a TDM.  selfcal-sim's output becomes a TDM
 * with "selfcal-sim ... -o pass.csv && selfcal-tdm to-tdm pass.csv -o
 * pass.tdm", and reads back to the same values.
 *
 * Exit status: 0 ok; 1 bad input data (file and line named) or write
 * error; 2 usage error.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "csvmap.h"
#include "leapfile.h"
#include "obsfile.h"
#include "tdm.h"
#include "selfcal/selfcal.h"

#define PROG "selfcal-tdm"
enum { EX_OK = 0, EX_DATA = 1, EX_USAGE = 2 };

static const char usage_text[] =
    "usage: " PROG " to-tdm [options] FILE.csv [-o OUT.tdm]\n"
    "       " PROG " to-csv [options] FILE.tdm [-o OUT.csv]\n"
    "       " PROG " check [options] FILE.tdm\n"
    "\n"
    "Converts a plain observation CSV (docs/obs-format.md) into a CCSDS\n"
    "Tracking Data Message (CCSDS 503.0-B-2, KVN, or its XML form; docs/tdm.md)\n"
    "and back, or\n"
    "checks a TDM and prints its summary.  The TDM holds two-way RANGE (km\n"
    "or s), ANGLE_1/ANGLE_2 (ANGLE_TYPE = AZEL, degrees) with UTC time tags;\n"
    "the CSV's '# key: value' lines travel as 'COMMENT key: value' lines in\n"
    "the TDM header.  Both directions are lossless at the CSV's resolution\n"
    "(1 ns, 1e-6 m, 1e-12 deg) with RANGE_UNITS = km.\n"
    "\n"
    "Writing a TDM (to-tdm):\n"
    "  --station-name NAME   PARTICIPANT_1, the radar (default RADAR)\n"
    "  --object NAME         PARTICIPANT_2, the tracked object (default UNKNOWN)\n"
    "  --originator NAME     ORIGINATOR (default SELFCAL)\n"
    "  --message-id ID       MESSAGE_ID (default none)\n"
    "  --creation-date UTC   CREATION_DATE, YYYY-MM-DDThh:mm:ss[.f] (default now)\n"
    "  --range-units km|s    RANGE_UNITS (default km)\n"
    "  --segment-gap S       start a new segment after a gap longer than S\n"
    "                        seconds (default 60; 0: one segment)\n"
    "  --tag receive|transmit  TIMETAG_REF (default: the CSV's '# model: ...\n"
    "                        tag=' entry, else receive)\n"
    "  --xml                 write the XML form (CCSDS 505.0-B-2, NDM/XML) instead\n"
    "                        of KVN; to-csv and check read either form\n"
    "  --csv-map MAP         FILE is a station's own CSV, read through this\n"
    "                        column mapping (docs/obs-format.md; @FILE: a file)\n"
    "Both directions:\n"
    "  --range half|round-trip  what a two-way RANGE means: half the round\n"
    "                        trip, c (t_r - t_t) / 2, selfcal's range (default),\n"
    "                        or the whole round trip, c (t_r - t_t)\n"
    "  --leap-seconds FILE   leap-second list (default " LEAPFILE_DEFAULT ")\n"
    "  -o FILE, --output FILE  output (default stdout)\n"
    "  -h, --help            this text;  --version  the version\n"
    "\n"
    "to-csv refuses a TDM with a time tag that has a range but no angles or\n"
    "angles but no range: the CSV cannot hold a missing value (selfcal-replay\n"
    "reads such a TDM directly).  Records of other TDM data types (Doppler,\n"
    "RCS, weather, ...) are checked, counted and reported, not converted.\n"
    "\n"
    "Exit status: 0 ok; 1 bad input data or write error; 2 usage error.\n";

typedef struct {
    int mode; /* 0 to-tdm, 1 to-csv, 2 check */
    int xml;  /* to-tdm --xml */
    const char *in, *out, *leap_path;
    tdm_write_config wc;
    tdm_read_config rc;
    int have_tag;
    int have_map;
    csvmap map;
} opts;

static int
set_value(void *ctx, const char *opt, const char *v)
{
    opts *o = ctx;
    static const char *const units[] = {"km", "s"}, *const conv[] = {"half", "round-trip"},
                             *const tags[] = {"receive", "transmit"};
    int k;
    if (!strcmp(opt, "--station-name"))
        return (o->wc.station = v), 0;
    if (!strcmp(opt, "--object"))
        return (o->wc.object = v), 0;
    if (!strcmp(opt, "--originator"))
        return (o->wc.originator = v), 0;
    if (!strcmp(opt, "--message-id"))
        return (o->wc.message_id = v), 0;
    if (!strcmp(opt, "--creation-date"))
        return (o->wc.creation_date = v), 0;
    if (!strcmp(opt, "--leap-seconds"))
        return (o->leap_path = v), 0;
    if (!strcmp(opt, "--csv-map")) {
        char err[OBSFILE_MSG_MAX];
        if (csvmap_load(&o->map, v, err, sizeof err) < 0)
            return cli_usage_error("--csv-map: %s", err);
        o->have_map = 1;
        return 0;
    }
    if (!strcmp(opt, "-o") || !strcmp(opt, "--output"))
        return (o->out = v), 0;
    if (!strcmp(opt, "--segment-gap")) {
        if (cli_parse_double(opt, v, &o->wc.segment_gap_s) < 0)
            return -1;
        return o->wc.segment_gap_s >= 0 ? 0 : cli_usage_error("%s: expected S >= 0", opt);
    }
    if (!strcmp(opt, "--range-units")) {
        if (cli_parse_choice(opt, v, units, 2, &k) < 0)
            return -1;
        return (o->wc.range_units = (tdm_range_units)k), 0;
    }
    if (!strcmp(opt, "--range")) {
        if (cli_parse_choice(opt, v, conv, 2, &k) < 0)
            return -1;
        o->wc.range_conv = o->rc.range_conv = (tdm_range_conv)k;
        return 0;
    }
    if (!strcmp(opt, "--tag")) {
        if (cli_parse_choice(opt, v, tags, 2, &k) < 0)
            return -1;
        o->have_tag = 1;
        return (o->wc.tag_ref = k ? SC_TAG_TRANSMIT : SC_TAG_RECEIVE), 0;
    }
    return cli_usage_error("unknown option '%s'", opt);
}

static const cli_opt tdm_options[] = {
    {"--station-name", 0, CLI_VALUE}, {"--object", 0, CLI_VALUE},
    {"--originator", 0, CLI_VALUE}, {"--message-id", 0, CLI_VALUE},
    {"--creation-date", 0, CLI_VALUE}, {"--leap-seconds", 0, CLI_VALUE},
    {"--csv-map", 0, CLI_VALUE}, {"--output", 'o', CLI_VALUE},
    {"--segment-gap", 0, CLI_VALUE}, {"--range-units", 0, CLI_VALUE},
    {"--range", 0, CLI_VALUE}, {"--tag", 0, CLI_VALUE}, {"--xml", 0, CLI_FLAG}, CLI_OPT_END};

/* the command first (mode -1 until it is read), then options and the one
 * input FILE in any order */
static int
on_option(void *ctx, const char *opt, const char *v)
{
    static const char *const modes[] = {"to-tdm", "to-csv", "check"};
    opts *o = ctx;
    if (!opt && o->mode < 0)
        return cli_parse_choice("command", v, modes, 3, &o->mode);
    if (o->mode < 0)
        return cli_usage_error("expected a command (to-tdm, to-csv or check) before %s", opt);
    if (!opt) {
        if (o->in)
            return cli_usage_error("more than one input file ('%s', '%s')", o->in, v);
        return (o->in = v), 0;
    }
    if (!v)
        return (o->xml = 1), 0;   /* --xml */
    return set_value(o, opt, v);
}

/* returns CLI_RUN, CLI_HELP, CLI_VERSION (printed) or -1 (usage error) */
static int
parse_args(int argc, char **argv, opts *o)
{
    int st;
    tdm_write_defaults(&o->wc);
    tdm_read_defaults(&o->rc);
    o->mode = -1;
    if ((st = cli_parse(argc, argv, tdm_options, on_option, o)) != CLI_RUN)
        return st;
    if (o->mode < 0)
        return cli_usage_error("expected a command: to-tdm, to-csv or check");
    if (!o->in)
        return cli_usage_error("no input FILE");
    if (o->mode == 2 && o->out)
        return cli_usage_error("check writes no output file");
    if (o->xml && o->mode != 0)
        return cli_usage_error("--xml is for to-tdm (to-csv and check read either form)");
    return 0;
}

/* the CSV's "# model: ... tag=transmit ..." entry, if any */
static int
csv_tag(const obsfile_meta *m, sc_timetag_ref *tag)
{
    const char *v = obsfile_meta_get(m, "model"), *t;
    if (!v || !(t = strstr(v, "tag=")) || (t > v && t[-1] != ' '))
        return 0;
    t += 4;
    if (!strncmp(t, "receive", 7))
        *tag = SC_TAG_RECEIVE;
    else if (!strncmp(t, "transmit", 8))
        *tag = SC_TAG_TRANSMIT;
    else {
        fprintf(stderr, PROG ": the CSV's time tags refer to '%.20s': a TDM tags at reception "
                "or transmission only (TIMETAG_REF)\n", t);
        return -1;
    }
    return 0;
}

/* the output through a temporary file renamed over the target when
 * complete (cli.h): an error never removes what the tool did not create */
static int
close_out(cli_out *out, int ok)
{
    return cli_out_close(out, ok) < 0 ? EX_DATA : EX_OK;
}

static int
to_tdm(opts *o, const sc_leap_table *lt)
{
    obsfile_data d;
    obsfile_error e;
    tdm_error te;
    cli_out out;
    int st;
    obsfile_data_init(&d);
    if ((o->have_map ? csvmap_read(&o->map, o->in, lt, &d, &e) : obsfile_read(o->in, lt, &d, &e))
        < 0) {
        fprintf(stderr, PROG ": %s\n", e.msg);
        return EX_DATA;
    }
    if (!o->have_tag && csv_tag(&d.meta, &o->wc.tag_ref) < 0) {
        obsfile_free(&d);
        return EX_DATA;
    }
    if (d.n_leap_stale)
        fprintf(stderr, PROG ": warning: %d time tags past the leap-second table's validity: "
                "no new leap second assumed\n", d.n_leap_stale);
    if (cli_out_open(&out, o->out) < 0) {
        obsfile_free(&d);
        return EX_DATA;
    }
    st = (o->xml ? tdm_write_xml : tdm_write)(out.f, out.path, lt, &o->wc, &d.meta, d.obs, d.n,
                                              &te);
    if (st < 0)
        fprintf(stderr, PROG ": %s\n", te.msg);
    obsfile_free(&d);
    return close_out(&out, st >= 0);
}

static void
summary(FILE *f, const opts *o, const obsfile_data *d, const tdm_info *in,
        const sc_leap_table *lt)
{
    char t0[64], t1[64];
    obsfile_format_utc(lt, d->obs[0].t, t0, sizeof t0);
    obsfile_format_utc(lt, d->obs[d->n - 1].t, t1, sizeof t1);
    fprintf(f, "%s: CCSDS TDM %s, %d segment(s), %zu observations (%ld ranges, %ld angle "
            "pairs; %ld range only, %ld angles only), %s .. %s, station '%s' tracking '%s', "
            "time tags at %s\n", o->in, in->version, in->n_segments, d->n, in->n_range,
            in->n_angle, in->n_range_only, in->n_angles_only, t0, t1, in->station, in->object,
            in->tag_ref == SC_TAG_TRANSMIT ? "transmission" : "reception");
    if (in->n_ignored)
        fprintf(f, "%s: %ld records of other data types not used: %s\n", o->in, in->n_ignored,
                in->ignored_types);
    if (in->delay_s != 0.0)
        fprintf(f, "%s: the station's TRANSMIT_DELAY + RECEIVE_DELAY = %.9g s is not applied: "
                "the range bias then includes c * %.9g / 2 m\n", o->in, in->delay_s, in->delay_s);
}

static int
from_tdm(opts *o, const sc_leap_table *lt)
{
    obsfile_data d;
    obsfile_error e;
    tdm_error te;
    tdm_info in;
    cli_out out;
    size_t i;
    int st;
    obsfile_data_init(&d);
    if (tdm_read(o->in, lt, &o->rc, &d, &in, &te) < 0) {
        fprintf(stderr, PROG ": %s\n", te.msg);
        return EX_DATA;
    }
    if (d.n_leap_stale)
        fprintf(stderr, PROG ": warning: %d time tags past the leap-second table's validity: "
                "no new leap second assumed\n", d.n_leap_stale);
    summary(o->mode == 2 ? stdout : stderr, o, &d, &in, lt);
    if (o->mode == 2) {
        obsfile_free(&d);
        return EX_OK;
    }
    for (i = 0; i < d.n; i++)
        if (d.obs[i].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) {
            char t[64];
            obsfile_format_utc(lt, d.obs[i].t, t, sizeof t);
            fprintf(stderr, PROG ": %s: the observation at %s has %s: the CSV cannot hold a "
                    "missing value (selfcal-replay reads the TDM directly)\n", o->in, t,
                    d.obs[i].flags & SC_OBS_NO_RANGE ? "angles but no RANGE" : "a RANGE but no "
                    "angles");
            obsfile_free(&d);
            return EX_DATA;
        }
    if (cli_out_open(&out, o->out) < 0) {
        obsfile_free(&d);
        return EX_DATA;
    }
    st = obsfile_write(out.f, out.path, lt, &d.meta, d.obs, d.n, &e);
    if (st < 0)
        fprintf(stderr, PROG ": %s\n", e.msg);
    obsfile_free(&d);
    return close_out(&out, st >= 0);
}

int
main(int argc, char **argv)
{
    static opts o;
    sc_leap_table lt;
    char msg[512];
    int use_lt = 0, st;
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
    /* the data's dates decide the leap-second warning (each tag past the
     * table's expiry is counted by the reader), not today's */
    st = leapfile_load(o.leap_path, 0, &lt, &use_lt, msg, sizeof msg);
    if (st == LEAPFILE_ERROR) {
        fprintf(stderr, PROG ": %s\n", msg);
        return EX_DATA;
    }
    if (msg[0])
        fprintf(stderr, PROG ": warning: %s\n", msg);
    return o.mode == 0 ? to_tdm(&o, use_lt ? &lt : NULL) : from_tdm(&o, use_lt ? &lt : NULL);
}
