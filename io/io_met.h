/*
 * io_met.h - surface meteorology from a station's sensor: pressure,
 * temperature and relative humidity, for the refraction correction.
 *
 * Two ways in (docs/wire-protocols.md, "Meteorological sensor"):
 *
 *   serial  NMEA 0183 MDA sentences ("meteorological composite", sent by
 *           most marine and many industrial weather stations), one per
 *           line, checksum required:
 *             $WIMDA,29.9213,I,1.0132,B,15.0,C,,,60.0,,7.3,C,,,,,,,,*hh
 *           field 1/2 pressure in inches of mercury "I", 3/4 in bar "B"
 *           (the bar value is used when both are given), 5/6 air
 *           temperature "C", 9 relative humidity in percent; the others
 *           (water temperature, dew point, wind) are not used.  Any
 *           talker id; other sentences with a good checksum are ignored.
 *   Modbus  three registers of a map like the units' (io_mbmap.h):
 *             pressure    = input 0 u16 hi-first 0.1      hPa
 *             temperature = input 1 s16 hi-first 0.01     deg C
 *             humidity    = input 2 u16 hi-first 0.1      %
 *             slave       = 1
 *           polled as one input block.
 *
 * A reading is accepted only with all three values in range: pressure
 * 100..1200 hPa, temperature -90..60 deg C, humidity 0..100 %.
 * No heap, no I/O.  Prefix io_met_.
 */
#ifndef SELFCAL_IO_MET_H
#define SELFCAL_IO_MET_H

#include <stddef.h>
#include <stdint.h>

#include "io_mbmap.h"

/* NMEA 0183 allows 82 characters; longer lines are dropped whole */
#define IO_MET_LINE_MAX 128

typedef struct {
    double p_hpa, t_c, rh_percent;
} io_met_values;

/* io_met_check - 0 when all three values are finite and in range, else
 * -1 with the reason in err */
int io_met_check(const io_met_values *v, char *err, size_t n);

/* line assembly from a byte stream: CR, LF or both end a line */
typedef struct {
    char buf[IO_MET_LINE_MAX];
    size_t n;
    int dropping;             /* inside an over-long line */
} io_met_line;

void io_met_line_init(io_met_line *l);
/*
 * io_met_line_feed - one byte.  Returns 1 when a line is complete (*line
 * points at it, NUL-terminated, valid until the next call), -1 when an
 * over-long line (or one with a NUL) ended and was dropped, else 0.
 * Empty lines are skipped.
 */
int io_met_line_feed(io_met_line *l, uint8_t byte, const char **line);

/*
 * io_met_parse_nmea - one line.  Returns 1 with *v filled for a good MDA
 * sentence, 0 for another NMEA sentence with a good checksum (ignored),
 * -1 (err says why) for anything else: no '$', bad or missing checksum,
 * an MDA sentence with a value missing, malformed or out of range.
 */
int io_met_parse_nmea(const char *line, io_met_values *v, char *err, size_t n);

/* the Modbus registers */
typedef struct {
    io_mb_field f[3];         /* pressure, temperature, humidity */
    io_mb_map poll;           /* slave and the input block, for io_port */
} io_met_map;

extern const char *const io_met_field_names[3];

/* io_met_map_default - the map above */
void io_met_map_default(io_met_map *m);
/* io_met_map_set - "pressure", "temperature", "humidity" (a field as in
 * io_mbmap.h; input registers only) or "slave"; 0 or -1 (err) */
int io_met_map_set(io_met_map *m, const char *key, const char *value, char *err, size_t n);
/* io_met_map_finish - the block (at most 125 registers, no overlaps); 0 or -1 */
int io_met_map_finish(io_met_map *m, char *err, size_t n);
/* io_met_decode - an input-block image (io_mb_image) into values; 0, or
 * -1 (err) when the image does not cover the block or a value is out of
 * range */
int io_met_decode(const io_met_map *m, const uint8_t *img, size_t len, io_met_values *v,
                  char *err, size_t n);

#endif
