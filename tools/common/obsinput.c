/* obsinput.c - see obsinput.h (moved here from selfcal-replay.c) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>

#include "obsinput.h"

#include "cli.h"
#ifdef SELFCAL_HAVE_IO
#include "io_pipe.h"
#endif

/* a CCSDS TDM begins with the keyword CCSDS_TDM_VERS (after blank lines) */
/* after an XML declaration: is the root element <tdm */
static int
xml_is_tdm(FILE *f)
{
    char line[256];
    int k;
    for (k = 0; k < 50 && fgets(line, sizeof line, f); k++) {
        const char *p = strstr(line, "<tdm");
        if (p && (p[4] == ' ' || p[4] == '>' || p[4] == '\t' || p[4] == '\n' || p[4] == '\r'))
            return 1;
        if (strstr(line, "<") && !strstr(line, "<!--") && !strstr(line, "<?"))
            return 0;   /* another root element */
    }
    return 0;
}

int
obsinput_is_tdm(const char *path)
{
    char line[256];
    FILE *f = fopen(path, "r");
    int yes = 0;
    if (!f)
        return 0;   /* the CSV reader reports the error */
    while (fgets(line, sizeof(line), f)) {
        const char *p = line;
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
            p++;
        if (!*p)
            continue;
        /* KVN's first keyword, or the XML form (<?xml ...?> then <tdm ...>, or
         * <tdm ...> directly); the reader checks the rest */
        if (!strncmp(p, "\xef\xbb\xbf", 3))
            p += 3;
        yes = !strncmp(p, "CCSDS_TDM_VERS", 14) || !strncmp(p, "<tdm", 4) ||
              (!strncmp(p, "<?xml", 5) && (strstr(p, "<tdm") || xml_is_tdm(f)));
        break;
    }
    fclose(f);
    return yes;
}

/* a unit capture (docs/wire-protocols.md) begins "# selfcal-capture 1" */
int
obsinput_is_capture(const char *path)
{
    char line[64];
    FILE *f = fopen(path, "r");
    int yes;
    if (!f)
        return 0;
    yes = fgets(line, sizeof(line), f) && !strncmp(line, "# selfcal-capture", 17);
    fclose(f);
    return yes;
}

/*
 * A capture through the daemon's own decoding chain (lexer, time tags,
 * merge: io_capture_to_obs), so that a replayed capture gives what the
 * daemon saw; its configuration digest and station come with it.
 */
static int
read_capture(const char *prog, const char *path, const sc_leap_table *lt, obsfile_data *d)
{
#ifdef SELFCAL_HAVE_IO
    static io_config cfg;
    io_replay_stats rs;
    sc_obs *obs = NULL;
    size_t n = 0;
    char err[512];
    int st = io_capture_to_obs(path, lt, &obs, &n, &rs, &cfg, err, sizeof(err));
    if (st < 0) {
        fprintf(stderr, "%s: %s\n", prog, err);
        return -1;
    }
    if (st == 1)
        fprintf(stderr, "%s: %s: warning: the last record is torn (a capture cut "
                "mid-write): replayed up to it\n", prog, path);
    obsfile_free(d);
    d->obs = obs;
    d->n = d->cap = n;
    if (cfg.have_station)
        obsfile_meta_add(&d->meta, "station", "lat_deg=%.17g lon_deg=%.17g h_m=%.17g",
                         cfg.station[0], cfg.station[1], cfg.station[2]);
    if (n == 0) {
        fprintf(stderr, "%s: %s: the capture holds no observation\n", prog, path);
        return -1;
    }
    return 0;
#else
    (void)lt;
    (void)d;
    fprintf(stderr, "%s: %s: a unit capture, but this build has no I/O layer "
            "(configured with SELFCAL_BUILD_DAEMON=OFF)\n", prog, path);
    return -1;
#endif
}

static int
read_tdm(const char *prog, const char *path, const sc_leap_table *lt, int tdm_range,
         obsfile_data *d, obsinput_info *info)
{
    tdm_read_config rc;
    tdm_info ti;
    tdm_error terr;
    tdm_read_defaults(&rc);
    rc.range_conv = (tdm_range_conv)tdm_range;
    if (tdm_read(path, lt, &rc, d, &ti, &terr) < 0) {
        fprintf(stderr, "%s: %s\n", prog, terr.msg);
        return -1;
    }
    info->have_tag = 1;
    info->tag_ref = (int)ti.tag_ref;
    snprintf(info->station, sizeof info->station, "%s", ti.station);
    snprintf(info->object, sizeof info->object, "%s", ti.object);
    if (ti.n_ignored > 0)
        fprintf(stderr, "%s: %s: %ld records of data types not used were ignored\n", prog,
                path, ti.n_ignored);
    if (ti.delay_s != 0.0)
        fprintf(stderr, "%s: %s: TRANSMIT/RECEIVE_DELAY %.9g s not applied: the range "
                "bias includes it\n", prog, path, ti.delay_s);
    return 0;
}

/* a station's own CSV layout (--csv-map): the plain CSV reader's stand-in */
static const csvmap *g_map;

void
obsinput_set_csvmap(const csvmap *m)
{
    g_map = m;
}

int
obsinput_read(const char *prog, const char *path, const sc_leap_table *lt, int tdm_range,
              obsfile_data *d, obsinput_info *info)
{
    obsinput_info dummy;
    obsfile_error err;
    if (!info)
        info = &dummy;
    memset(info, 0, sizeof *info);
    if (obsinput_is_tdm(path)) {
        info->kind = OBSINPUT_TDM;
        return read_tdm(prog, path, lt, tdm_range, d, info);
    }
    if (obsinput_is_capture(path)) {
        info->kind = OBSINPUT_CAPTURE;
        return read_capture(prog, path, lt, d);
    }
    info->kind = OBSINPUT_CSV;
    if (g_map) {
        if (csvmap_read(g_map, path, lt, d, &err) < 0) {
            fprintf(stderr, "%s: %s\n", prog, err.msg);
            return -1;
        }
        return 0;
    }
    if (obsfile_read(path, lt, d, &err) < 0) {
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        return -1;
    }
    return 0;
}

int
obsinput_csvmap_option(const char *v)
{
    static csvmap map;
    char err[OBSFILE_MSG_MAX];
    if (csvmap_load(&map, v, err, sizeof err) < 0)
        return cli_usage_error("--csv-map: %s", err);
    obsinput_set_csvmap(&map);
    return 0;
}
