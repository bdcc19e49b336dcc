/*
 * io_pipe.h - the decoding chain shared by the daemon and replay:
 *
 *   bytes of a port (live, or a capture record) -> lexer (serial frames) or
 *   register-map decoder (Modbus images) or ZDA driver (timing unit) ->
 *   time tag (unit's tag when valid and enabled, host stamp - latency
 *   always kept; an impossible unit tag, or one farther from the host
 *   stamp than tag.max_host_offset_s, refuses the sample) -> merge of
 *   angle and range streams (with its time-tag guard) -> io_record.
 * The host stamp is the receive time: live, CLOCK_REALTIME; in replay the
 * one recorded in the capture, so a replay refuses what the daemon did.
 *
 * The daemon writes each read to the capture and then calls
 * io_pipe_input with the same bytes and stamp; replay reads the capture
 * and calls io_pipe_input with the recorded ones.  Nothing else differs.
 * No allocation after io_pipe_init.
 */
#ifndef SELFCAL_IO_PIPE_H
#define SELFCAL_IO_PIPE_H

#include <stddef.h>
#include <stdint.h>

#include "io_config.h"
#include "io_frames.h"
#include "io_merge.h"
#include "io_tag.h"
#include "io_timing.h"

typedef void (*io_sample_cb)(void *ctx, const io_sample *s);

typedef struct {
    unsigned long samples;        /* measurements decoded */
    unsigned long not_valid;      /* without DATA_VALID: not merged */
    unsigned long tag_errors;     /* unit tag impossible (e.g. day 366 of a
                                     common year): the sample refused */
    unsigned long tag_far_host;   /* unit tag farther from the host clock
                                     than tag.max_host_offset_s: refused */
    unsigned long host_tags;      /* tagged by host time */
    unsigned long counter_gaps;   /* frames missing by the frame counter */
    unsigned long repeats;        /* Modbus polls of an unchanged sample */
    unsigned long decode_errors;  /* Modbus images the map refuses */
    unsigned long zero_reports;   /* ZERO_REPORT frames */
} io_unit_stats;

typedef struct io_pipe io_pipe;

typedef struct {
    io_pipe *pipe;
    const io_unit_config *u;
    io_lexer lx;
    io_timing tm;
    io_stamp rx;                  /* stamp of the bytes being lexed */
    int have_counter[2];
    uint16_t last_counter[2];
    int have_last;
    sc_epoch last_t;
    int have_zero;
    double zero[3];               /* last ZERO_REPORT: m, deg, deg */
    io_unit_stats st;
} io_pipe_unit;

struct io_pipe {
    const io_config *cfg;
    io_tagger tg;
    io_pipe_unit unit[IO_MAX_UNITS];
    io_merge merge;
    io_sample_cb on_sample;       /* every decoded sample (may be NULL) */
    void *ctx;
    unsigned long unknown_port;   /* records of a port id not configured */
};

/*
 * io_pipe_init - a pipeline for configuration c (kept by pointer: it must
 * outlive the pipe), leap table lt (NULL: ERFA's), records to cb(ctx).
 * Returns 0, or -1 if c has no unit.
 */
int io_pipe_init(io_pipe *p, const io_config *c, const sc_leap_table *lt, io_record_cb cb,
                 void *ctx);

/* io_pipe_input - bytes of port port_id, record type rec_type (IO_REC_RX
 * or IO_REC_MODBUS; others are ignored), received at rx */
void io_pipe_input(io_pipe *p, int port_id, int rec_type, const uint8_t *b, size_t n,
                   const io_stamp *rx);

/* io_pipe_finish - end of data: partial frames counted truncated, the
 * merge flushed */
void io_pipe_finish(io_pipe *p);

/* io_pipe_unit_of - the unit state of port id, or NULL */
io_pipe_unit *io_pipe_unit_of(io_pipe *p, int port_id);

/* what a replay saw */
typedef struct {
    unsigned long records;        /* capture records read */
    unsigned long obs;            /* observations returned */
    int torn;                     /* the last record was torn */
    io_lexer_stats lex;           /* summed over the units */
    io_unit_stats unit;           /* summed over the units */
    io_merge_stats merge;
} io_replay_stats;

/*
 * io_capture_to_obs - replay a capture file: its records through the file
 * port and io_pipe with the configuration from its own header, exactly
 * as the daemon decodes live.
 * Given: path; lt leap table (NULL: ERFA's).
 * Returned: *obs (malloc'd, *n records in time order; the caller frees),
 *   *st (may be NULL); *cfg (may be NULL) the capture's configuration.
 * Returns 0; 1 when the last record was torn (all before it returned);
 *   -1 on error with "FILE: ..." in err (a damaged record with data
 *   after it, a bad header, no memory); outputs untouched on error.
 */
int io_capture_to_obs(const char *path, const sc_leap_table *lt, sc_obs **obs, size_t *n,
                      io_replay_stats *st, io_config *cfg, char *err, size_t errn);

#endif
