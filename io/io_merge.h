/*
 * io_merge.h - pair angle and range samples from units at different rates
 * into observation records (sc_obs).
 *
 * The reference (slower) stream sets the epochs of the records; the other
 * stream is interpolated linearly onto them between the two samples that
 * bracket each epoch.  A record whose bracket is wider than max_gap_s, or
 * that has no bracket (before the first or after the last sample of the
 * other stream), keeps its own channel and has the other one flagged
 * missing (SC_OBS_NO_RANGE / SC_OBS_NO_ANGLES): the merge never
 * extrapolates and never interpolates across a gap.  A sample that
 * carries both channels (a combined unit, e.g. a Modbus block with angles
 * and range latched together) is a record by itself.
 *
 * Fixed memory: a ring of the other stream's recent samples and a queue
 * of reference samples waiting for their upper bracket; no allocation.
 */
#ifndef SELFCAL_IO_MERGE_H
#define SELFCAL_IO_MERGE_H

#include <stdint.h>

#include "io_tag.h"
#include "selfcal/obsmodel.h"

#define IO_MERGE_RING 1024        /* other-stream samples kept */
#define IO_MERGE_PENDING 256      /* reference samples waiting */
#define IO_MERGE_HOLD 16          /* suspect samples held per stream while a
                                     time jump is being confirmed */
#define IO_MERGE_MAX_JUMP_S 10.0  /* merge.max_jump_s default */
#define IO_MERGE_JUMP_CONFIRM 5   /* merge.jump_confirm default */

enum { IO_CH_ANGLES = 1, IO_CH_RANGE = 2, IO_CH_BOTH = 3 };
enum { IO_TAGSRC_UNIT = 1, IO_TAGSRC_HOST = 2 };

/* one decoded, tagged measurement of one unit */
typedef struct {
    sc_epoch t;                   /* the tag used: unit's when valid, else host */
    sc_epoch t_host;              /* host receive time - latency (always) */
    int tag_source;               /* IO_TAGSRC_* of t */
    unsigned chan;                /* IO_CH_* present */
    double az_rad, el_rad, range_m;
    double az_rate, el_rate, range_rate; /* rad/s, m/s; valid if rate_valid */
    int rate_valid;
    uint16_t status;              /* IO_ST_* of the unit */
    uint8_t target, port;
    uint16_t counter;
} io_sample;

/* record flags (io_record.mflags) */
enum {
    IO_MRG_EXACT = 1u << 0,       /* other channel sampled at the same epoch */
    IO_MRG_INTERP = 1u << 1,      /* other channel interpolated */
    IO_MRG_GAP = 1u << 2,         /* bracket wider than max_gap_s: missing */
    IO_MRG_NO_BRACKET = 1u << 3,  /* outside the other stream: missing */
    IO_MRG_COMBINED = 1u << 4,    /* both channels from one sample */
    IO_MRG_RESYNC = 1u << 5       /* the first record after a confirmed
                                     backward jump of a stream's tags: what
                                     follows may be earlier than what went
                                     before (a consumer's own order state
                                     must start afresh) */
};

/* one merged record */
typedef struct {
    sc_obs obs;                   /* t, range, az, el; flags SC_OBS_NO_* */
    unsigned mflags;              /* IO_MRG_* */
    sc_epoch t_host;              /* of the reference sample */
    int tag_source;
    uint16_t status_angles, status_range;
    uint8_t target;
} io_record;

typedef void (*io_record_cb)(void *ctx, const io_record *r);

typedef struct {
    unsigned reference;           /* IO_CH_RANGE (default) or IO_CH_ANGLES */
    double max_gap_s;             /* widest bracket interpolated across
                                     (default 0.5 s) */
    double max_jump_s;            /* the time-tag guard (below): a tag more
                                     than this before its stream's previous
                                     one, or ahead of it by more than the
                                     host clock advanced plus this, is
                                     suspect (default 10 s; 0: no guard) */
    int jump_confirm;             /* suspect tags that continue each other
                                     before a jump is believed (default 5,
                                     2..IO_MERGE_HOLD) */
} io_merge_config;

typedef struct {
    unsigned long records, exact, interpolated, gaps, no_bracket, combined;
    unsigned long out_of_order;   /* samples not after the previous one of
                                     their stream: dropped */
    unsigned long overflow;       /* reference samples resolved early because
                                     the queue was full */
    unsigned long tag_refused;    /* samples whose tag was far from their
                                     neighbours' (the guard): dropped */
    unsigned long tag_jumps;      /* jumps of a stream's tags confirmed and
                                     accepted (forward and backward) */
    double last_jump_s;           /* the size of the last one (s, signed) */
} io_merge_stats;

/* the time-tag guard of one stream: its last accepted sample (tag and
 * host time) and the suspect samples held since */
typedef struct {
    sc_epoch t, t_host;
    int have;
    io_sample hold[IO_MERGE_HOLD];
    unsigned n_hold;
} io_merge_guard;

typedef struct {
    io_merge_config c;
    io_sample ring[IO_MERGE_RING];    /* other stream, time order */
    unsigned r_head, r_n;
    io_sample pend[IO_MERGE_PENDING]; /* reference stream, time order */
    unsigned p_head, p_n;
    sc_epoch last_ref, last_other;
    int have_ref, have_other;
    io_merge_guard guard[2];          /* reference stream, other stream
                                         (combined samples: the other's) */
    int resync;                       /* mark the next record IO_MRG_RESYNC */
    io_record_cb cb;
    void *ctx;
    io_merge_stats st;
} io_merge;

/* io_merge_defaults - reference range, max gap 0.5 s, max jump 10 s,
 * jumps confirmed by 5 samples */
void io_merge_defaults(io_merge_config *c);

void io_merge_init(io_merge *m, const io_merge_config *c, io_record_cb cb, void *ctx);

/*
 * io_merge_push - one sample; records go to the callback as soon as they
 * are decided (a reference sample waits until the other stream has passed
 * its epoch).  Per stream, samples must come in increasing tag order;
 * others are dropped and counted.
 *
 * The time-tag guard (max_jump_s > 0), per stream, before the order
 * check: a tag is suspect when it lies more than max_jump_s before the
 * stream's last accepted tag, or runs ahead of it by more than the host
 * clock advanced between the two samples (t_host) plus max_jump_s (a tag
 * cannot advance faster than time; a gap between passes advances both).
 * A suspect sample is held, not merged.  The next sample decides: one
 * that continues from the last accepted tag proves the held ones wrong
 * (dropped, counted tag_refused: one bad tag never moves the order
 * state); jump_confirm suspect samples in a row, each continuing from
 * the one before, prove a real jump of the unit's clock: they are merged
 * in order and counted (tag_jumps), and after a backward jump the merge
 * starts afresh (waiting references decided, the other stream's ring
 * emptied when it is the one that jumped, the next record marked
 * IO_MRG_RESYNC).  A sample that fits neither drops the held ones and is
 * held itself.
 */
void io_merge_push(io_merge *m, const io_sample *s);

/*
 * io_merge_expire - decide every waiting reference sample older than
 * t_now - wait_s as it stands (no upper bracket: other channel missing).
 * For a live daemon when the other unit falls silent.
 */
void io_merge_expire(io_merge *m, sc_epoch t_now, double wait_s);

/* io_merge_flush - end of data: decide everything still waiting (held
 * suspect samples, never confirmed, are dropped and counted) */
void io_merge_flush(io_merge *m);

#endif
