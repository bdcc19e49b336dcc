/*
 * io_timing.h - the timing-unit driver: NMEA 0183 ZDA time messages from
 * the station's timing system (a GNSS-disciplined clock), read over a
 * serial line, give the offset of the host clock and flag loss of
 * synchronisation.
 *
 *   $GPZDA,hhmmss.ss,dd,mm,yyyy,zh,zm*CS<CR><LF>
 * UTC time of the second mark (the PPS edge) that precedes the sentence,
 * day, month, year, local zone (ignored), CS = XOR of the characters
 * between '$' and '*', two hex digits.  Any talker (GP, GN, GL, ...).
 * The sentence leaves the timing unit a fixed delay after its second mark
 * (configured as latency_s, measured once against the PPS); so
 *   offset = (host receive time - latency_s) - ZDA time
 * is how far the host clock is ahead of the timing system.  Sentences
 * other than ZDA are counted and ignored.
 */
#ifndef SELFCAL_IO_TIMING_H
#define SELFCAL_IO_TIMING_H

#include <stddef.h>
#include <stdint.h>

#include "io_tag.h"

#define IO_NMEA_MAX 82            /* NMEA 0183 sentence limit, $ to LF */
#define IO_TIMING_HIST 8

typedef struct {
    double latency_s;             /* sentence delay after the second mark */
    double timeout_s;             /* no good ZDA for longer: lost (3 s) */
    double max_offset_s;          /* |offset| above this: not disciplined
                                     (0.01 s) */
    double jump_s;                /* offset step counted as a jump (0.5 s) */
} io_timing_config;

/* status flags (io_timing_status) */
enum {
    IO_TS_NEVER = 1u << 0,        /* no good ZDA yet */
    IO_TS_LOST = 1u << 1,         /* none for longer than timeout_s */
    IO_TS_OFFSET = 1u << 2,       /* |median offset| > max_offset_s */
    IO_TS_JUMPED = 1u << 3        /* the last offset stepped by > jump_s */
};

typedef struct {
    unsigned long sentences, messages, bad_checksum, too_long, not_zda, bad_fields, jumps;
} io_timing_stats;

typedef struct {
    io_timing_config c;
    io_tagger tg;
    char line[IO_NMEA_MAX + 1];
    unsigned len;
    int in_sentence;
    int have;
    io_stamp last_rx;             /* host stamp of the last good ZDA */
    double offset_s;              /* last offset */
    double hist[IO_TIMING_HIST];
    int nh, hpos;
    int jumped;
    io_timing_stats st;
} io_timing;

/* io_timing_defaults - latency 0, timeout 3 s, max offset 10 ms, jump 0.5 s */
void io_timing_defaults(io_timing_config *c);

void io_timing_init(io_timing *t, const io_timing_config *c, const sc_leap_table *lt);

/* io_timing_feed - bytes of the serial line received at rx (one stamp for
 * the whole read: the stamp of the read that completes a sentence is its
 * receive time) */
void io_timing_feed(io_timing *t, const uint8_t *p, size_t n, const io_stamp *rx);

/*
 * io_timing_status - IO_TS_* flags at host time now; *offset_s (may be
 * NULL) the median of the last IO_TIMING_HIST offsets (s, host minus
 * timing system; 0 before the first message).
 */
unsigned io_timing_status(const io_timing *t, const io_stamp *now, double *offset_s);

/*
 * io_zda_format - a ZDA sentence for UTC y-m-d h:m:s.cc (centiseconds),
 * with CR LF; buf of n >= 48.  Returns its length.
 */
int io_zda_format(char *buf, size_t n, int year, int month, int day, int hour, int minute,
                  int sec, int centis);

#endif
