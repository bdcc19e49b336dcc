/*
 * capmake - a unit capture made from an observation CSV, as selfcald would
 * have recorded it from one framed serial unit (docs/wire-protocols.md):
 * for each observation an ANGLES and a RANGE frame (autotrack, locked,
 * time and data valid, the unit's own time tag = the observation's), each
 * an RX record received 5 ms after its tag.  The capture's header carries
 * the station when given.  For the tests of selfcal-capture and of replayed
 * captures.
 *
 * usage: capmake [--station LAT,LON,H] IN.csv OUT.cap
 * Exit status: 0 written; 1 an error (the message says which); 2 usage.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>

#include "io_capture.h"
#include "io_config.h"
#include "io_frames.h"
#include "obsfile.h"
#include "selfcal/constants.h"
#include "selfcal/time.h"

static int
config(io_config *c, const char *station, int year)
{
    char err[256], line[300];
    const char *lines[] = {"site = capmake", "unit.radar.id = 1", "unit.radar.protocol = frames",
                           "unit.radar.port = /dev/null", "unit.radar.unit_time = yes"};
    size_t i;
    io_config_init(c);
    for (i = 0; i < sizeof lines / sizeof lines[0]; i++)
        if (io_config_line(c, lines[i], err, sizeof err) < 0)
            return fprintf(stderr, "capmake: %s\n", err), -1;
    snprintf(line, sizeof line, "year = %d", year);
    if (io_config_line(c, line, err, sizeof err) < 0)
        return fprintf(stderr, "capmake: %s\n", err), -1;
    if (station) {
        double v[3];
        if (sscanf(station, "%lf,%lf,%lf", &v[0], &v[1], &v[2]) != 3)
            return fprintf(stderr, "capmake: --station LAT,LON,H\n"), -1;
        snprintf(line, sizeof line, "station = %.17g %.17g %.17g", v[0], v[1], v[2]);
        if (io_config_line(c, line, err, sizeof err) < 0)
            return fprintf(stderr, "capmake: %s\n", err), -1;
    }
    if (io_config_finish(c, err, sizeof err) < 0)
        return fprintf(stderr, "capmake: %s\n", err), -1;
    return 0;
}

int
main(int argc, char **argv)
{
    static io_config cfg;
    const char *station = NULL, *in, *out;
    obsfile_data d;
    obsfile_error e;
    io_capture_writer w;
    char err[256];
    size_t i;
    int a = 1;
    uint16_t counter = 0;
    if (argc >= 3 && !strcmp(argv[1], "--station")) {
        station = argv[2];
        a = 3;
    }
    if (argc - a != 2) {
        fprintf(stderr, "usage: capmake [--station LAT,LON,H] IN.csv OUT.cap\n");
        return 2;
    }
    in = argv[a];
    out = argv[a + 1];
    obsfile_data_init(&d);
    if (obsfile_read(in, NULL, &d, &e) < 0 || d.n == 0) {
        fprintf(stderr, "capmake: %s\n", d.n ? e.msg : "no observation");
        return 1;
    }
    {
        sc_civil c0;
        if (sc_time_to_utc(NULL, d.obs[0].t, &c0) < 0 || config(&cfg, station, c0.year) < 0)
            return 1;
    }
    remove(out);
    if (io_capture_create(&w, out, &cfg, err, sizeof err) < 0) {
        fprintf(stderr, "capmake: %s\n", err);
        return 1;
    }
    for (i = 0; i < d.n; i++) {
        const sc_obs *o = &d.obs[i];
        sc_civil c;
        io_frame f;
        io_stamp rx;
        uint8_t buf[2 * IO_FRAME_MAX];
        int n1, n2, doy;
        double sod, djm0, djm, djm1;
        if (sc_time_to_utc(NULL, o->t, &c) < 0 || eraCal2jd(c.year, c.month, c.day, &djm0,
                                                                  &djm) < 0 ||
            eraCal2jd(c.year, 1, 1, &djm0, &djm1) < 0)
            return fprintf(stderr, "capmake: observation %zu: a bad time\n", i), 1;
        doy = (int)(djm - djm1) + 1;
        sod = c.hour * 3600.0 + c.minute * 60.0 + c.second;
        memset(&f, 0, sizeof f);
        f.type = IO_FT_ANGLES;
        f.target = 1;
        f.unit = 1;
        f.counter = counter++;
        f.doy = (uint16_t)doy;
        f.sod = (uint32_t)floor(sod);
        f.ns = (uint32_t)llround((sod - floor(sod)) * 1e9);
        if (f.ns >= 1000000000u) {
            f.ns -= 1000000000u;
            f.sod++;
        }
        f.status = IO_MODE_AUTOTRACK | IO_ST_LOCK | IO_ST_TIME_VALID | IO_ST_DATA_VALID;
        f.v[0] = llround(o->az_rad / SC_DEG_RAD * IO_PDEG_PER_DEG);
        if (f.v[0] >= (int64_t)(360.0 * IO_PDEG_PER_DEG))
            f.v[0] = 0;
        f.v[1] = llround(o->el_rad / SC_DEG_RAD * IO_PDEG_PER_DEG);
        n1 = io_frame_encode(&f, buf, sizeof buf);
        f.type = IO_FT_RANGE;
        f.counter = counter++;
        f.v[0] = llround(o->range_m * IO_UM_PER_M);
        f.v[1] = 0;
        n2 = n1 > 0 ? io_frame_encode(&f, buf + n1, sizeof buf - (size_t)n1) : -1;
        if (n1 < 0 || n2 < 0)
            return fprintf(stderr, "capmake: observation %zu: cannot encode\n", i), 1;
        /* received 5 ms after the tag, POSIX time (UTC seconds since 1970) */
        {
            double unix_s = (djm - 40587.0) * 86400.0 + sod + 0.005;
            rx.sec = (int64_t)floor(unix_s);
            rx.nsec = (int32_t)((unix_s - floor(unix_s)) * 1e9);
        }
        if (io_capture_write(&w, IO_REC_RX, 1, &rx, buf, (size_t)(n1 + n2)) < 0)
            return fprintf(stderr, "capmake: %s: write error\n", out), 1;
    }
    if (io_capture_close(&w) < 0)
        return fprintf(stderr, "capmake: %s: close error\n", out), 1;
    obsfile_free(&d);
    return 0;
}
