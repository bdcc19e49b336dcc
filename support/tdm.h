/*
 * tdm.h - CCSDS Tracking Data Message (CCSDS 503.0-B-2, June 2020, KVN
 * form): reader and writer for what a tracking radar produces (docs/tdm.md).
 *
 *   CCSDS_TDM_VERS = 2.0
 *   COMMENT station: lat_deg=40 lon_deg=116 h_m=50
 *   CREATION_DATE = 2026-03-01T05:00:00
 *   ORIGINATOR = SELFCAL
 *   META_START
 *   TIME_SYSTEM = UTC
 *   PARTICIPANT_1 = RADAR
 *   PARTICIPANT_2 = UNKNOWN
 *   MODE = SEQUENTIAL
 *   PATH = 1,2,1
 *   TIMETAG_REF = RECEIVE
 *   RANGE_UNITS = km
 *   ANGLE_TYPE = AZEL
 *   META_STOP
 *   DATA_START
 *   RANGE = 2026-03-01T04:00:16.500 2780.002049539
 *   ANGLE_1 = 2026-03-01T04:00:16.500 158.764680205042
 *   ANGLE_2 = 2026-03-01T04:00:16.500 3.798455538301
 *   DATA_STOP
 *
 * What is read: two-way RANGE (PATH a,b,a; RANGE_UNITS km or s),
 * ANGLE_1/ANGLE_2 with ANGLE_TYPE = AZEL (degrees), TIME_SYSTEM = UTC,
 * several segments (the records of all segments are merged by time tag
 * into one pass of one radar and one object); the weather records
 * (PRESSURE hPa, TEMPERATURE K, RHUMIDITY %) become a meteorology series
 * (obsfile_data.met: at each of their tags the latest value of each, from
 * the first tag where all three are known).  The other data types of the
 * standard are checked (time tag, number) and counted, not used.  Header
 * comments of the form "COMMENT key: value" become metadata, exactly like
 * the "# key: value" lines of the observation CSV (docs/obs-format.md), so
 * a CSV converted to TDM and back keeps its metadata.
 *
 * Output: the same obsfile_data that obsfile_read gives (observations in
 * time order: TAI epochs, range in metres (half the round trip, c (t_r -
 * t_t) / 2), angles in radians), plus tdm_info.  Errors: the reader stops
 * at the first bad line, msg = "NAME:LINE: what is wrong".
 *
 * Tools code (not lib/): it may allocate and do I/O.  Prefix tdm_.
 */
#ifndef SELFCAL_TOOLS_TDM_H
#define SELFCAL_TOOLS_TDM_H

#include <stddef.h>
#include <stdio.h>

#include "obsfile.h"
#include "selfcal/obsmodel.h"
#include "selfcal/time.h"

#define TDM_LINE_MAX 254          /* CCSDS 503.0-B-2 4.2.1 */
#define TDM_NAME_MAX 128
#define TDM_MSG_MAX 768
#define TDM_MAX_BYTES (1L << 30)  /* files larger than 1 GiB are refused */

/* how a two-way RANGE value relates to the round trip (the standard
 * leaves it to the ICD, 503.0-B-2 3.5.2.7) */
typedef enum {
    TDM_RANGE_HALF_ROUND_TRIP = 0, /* km: c (t_r - t_t) / 2, selfcal's range;
                                      s: (t_r - t_t) / 2 (default) */
    TDM_RANGE_ROUND_TRIP = 1       /* km: c (t_r - t_t); s: t_r - t_t */
} tdm_range_conv;

typedef enum { TDM_UNITS_KM = 0, TDM_UNITS_S = 1 } tdm_range_units;

typedef enum {
    TDM_OK = 0,
    TDM_E_IO,          /* cannot open / read / write */
    TDM_E_NOMEM,
    TDM_E_SYNTAX,      /* not "KEYWORD = value", bad characters, line too
                          long, lower-case keyword, empty value */
    TDM_E_STRUCTURE,   /* header / META / DATA sections out of place,
                          missing or unterminated */
    TDM_E_KEYWORD,     /* keyword unknown to the standard or not allowed
                          in this section, or given twice */
    TDM_E_VALUE,       /* a metadata value not allowed by the standard */
    TDM_E_UNSUPPORTED, /* valid TDM that selfcal cannot use: TIME_SYSTEM
                          other than UTC, RANGE_UNITS = RU, ANGLE_TYPE other
                          than AZEL, one-way range, ambiguous range, ... */
    TDM_E_TIME,        /* time tag not in the standard's format or invalid */
    TDM_E_NUMBER,      /* not a number, NaN, infinity */
    TDM_E_ORDER,       /* time tags of one data type not increasing */
    TDM_E_ANGLE,       /* ANGLE_1 outside [-180, 360), elevation outside
                          [-90, 90] */
    TDM_E_RANGE,       /* range <= 0 */
    TDM_E_MERGE,       /* records that do not pair up into observations:
                          an ANGLE_1 without its ANGLE_2, two RANGEs at one
                          time tag, segments of different radars/objects */
    TDM_E_EMPTY,       /* no segment, or a data section without records */
    TDM_E_META         /* metadata table full; writer: text not storable */
} tdm_errkind;

typedef struct {
    tdm_errkind kind;
    int line;                     /* 1-based; 0 when not tied to a line */
    char msg[TDM_MSG_MAX];        /* "NAME:LINE: what is wrong" */
} tdm_error;

typedef struct {
    tdm_range_conv range_conv;    /* default TDM_RANGE_HALF_ROUND_TRIP */
} tdm_read_config;

/* what the message held besides the observations */
typedef struct {
    char version[16];             /* CCSDS_TDM_VERS */
    char originator[TDM_NAME_MAX], message_id[TDM_NAME_MAX];
    char creation_date[64];
    int n_segments;
    char station[TDM_NAME_MAX];   /* the radar: last participant of PATH */
    char object[TDM_NAME_MAX];    /* the tracked object: the one before it */
    sc_timetag_ref tag_ref;       /* TIMETAG_REF (RECEIVE when absent) */
    long n_range, n_angle;        /* RANGE records, ANGLE_1/ANGLE_2 pairs */
    long n_range_only, n_angles_only; /* observations with one channel
                                         (flags SC_OBS_NO_ANGLES / _NO_RANGE) */
    long n_weather;               /* PRESSURE, TEMPERATURE, RHUMIDITY
                                     records: d->met (obsfile.h) */
    long n_ignored;               /* records of data types not used */
    char ignored_types[256];      /* their keywords, comma-separated */
    double delay_s;               /* TRANSMIT_DELAY + RECEIVE_DELAY of the
                                     station (not applied: see docs/tdm.md) */
    int corrections_applied;      /* CORRECTION_RANGE/ANGLE_n added by the
                                     reader (CORRECTIONS_APPLIED = NO) */
} tdm_info;

void tdm_read_defaults(tdm_read_config *c);

/*
 * tdm_read - read a whole KVN TDM.
 * Given: path; lt leap table for UTC -> TAI (NULL: ERFA's); cfg (NULL:
 * defaults).
 * Returned: *d (set up by obsfile_data_init, or holding an earlier read,
 * which is freed first): observations in time order, meta = the header's
 * "COMMENT key: value" lines plus tdm_* entries (docs/tdm.md); *info (may
 * be NULL).  An observation with no RANGE at its time tag has range_m = 0
 * and SC_OBS_NO_RANGE; one with no angles az = el = 0 and SC_OBS_NO_ANGLES.
 * Return: 0 ok, 1 ok but tags past the leap table (d->n_leap_stale), -1
 * error (*err set, *d emptied).
 */
int tdm_read(const char *path, const sc_leap_table *lt, const tdm_read_config *cfg,
             obsfile_data *d, tdm_info *info, tdm_error *err);

/* the same from bytes in memory (buf need not be NUL-terminated; a NUL
 * byte is an error) and from an open stream; name is used in messages */
int tdm_read_buffer(const char *buf, size_t len, const char *name, const sc_leap_table *lt,
                    const tdm_read_config *cfg, obsfile_data *d, tdm_info *info,
                    tdm_error *err);
int tdm_read_stream(FILE *f, const char *name, const sc_leap_table *lt,
                    const tdm_read_config *cfg, obsfile_data *d, tdm_info *info,
                    tdm_error *err);

typedef struct {
    const char *originator;       /* ORIGINATOR, default "SELFCAL" */
    const char *message_id;       /* MESSAGE_ID, NULL: none */
    const char *creation_date;    /* CREATION_DATE, UTC ISO text; NULL: now */
    const char *station;          /* PARTICIPANT_1, default "RADAR" */
    const char *object;           /* PARTICIPANT_2, default "UNKNOWN" */
    sc_timetag_ref tag_ref;       /* RECEIVE or TRANSMIT (BOUNCE: error) */
    tdm_range_units range_units;  /* default km */
    tdm_range_conv range_conv;    /* default half the round trip */
    double segment_gap_s;         /* a new segment after a gap longer than
                                     this (default 60 s; 0: one segment) */
} tdm_write_config;

void tdm_write_defaults(tdm_write_config *c);

/*
 * tdm_write - write obs[n] as a KVN TDM 2.0: header (meta entries as
 * "COMMENT key: value", except "format"), then one segment per run of
 * observations without a gap longer than segment_gap_s, each with
 * TIME_SYSTEM = UTC, START/STOP_TIME, PARTICIPANT_1/2, MODE = SEQUENTIAL,
 * PATH = 1,2,1, TIMETAG_REF, RANGE_UNITS, ANGLE_TYPE = AZEL and one RANGE,
 * ANGLE_1, ANGLE_2 line per observation (a channel flagged missing is
 * left out).  Time tags with 3..9 fractional digits (exact at 1 ns),
 * RANGE %.9f km (1e-6 m) or %.16e s, angles %.12f deg: the values a CSV
 * of the same observations holds, so both read back identically.
 * Every record is checked first (finite, range > 0, el in [-90, 90],
 * strictly increasing at 1 ns); if one fails nothing is written.
 * Return: 0 ok, 1 ok with tags past the leap table, -1 error (*err).
 */
int tdm_write(FILE *f, const char *name, const sc_leap_table *lt,
              const tdm_write_config *cfg, const obsfile_meta *meta,
              const sc_obs *obs, size_t n, tdm_error *err);

/* tdm_write_xml - the same message in its XML form (CCSDS 505.0-B-2,
 * NDM/XML: <tdm id="CCSDS_TDM_VERS">, header, segments of metadata and
 * observations); tdm_read reads either form.  Return as tdm_write. */
int tdm_write_xml(FILE *f, const char *name, const sc_leap_table *lt,
                  const tdm_write_config *cfg, const obsfile_meta *meta,
                  const sc_obs *obs, size_t n, tdm_error *err);

/* short name of an error kind, e.g. "unsupported" */
const char *tdm_errkind_name(tdm_errkind k);

#endif
