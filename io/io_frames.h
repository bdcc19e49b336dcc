/*
 * io_frames.h - the binary serial frames of the servo (angles) and ranging
 * units, their encoder/decoder, and the byte-at-a-time frame lexer.
 * Byte tables: docs/wire-protocols.md.  All fields big-endian.
 *
 *   off len  field
 *    0   2   sync EB 90
 *    2   1   LEN: total frame length, sync to CRC inclusive
 *    3   1   TYPE (IO_FT_*)
 *    4   2   COUNTER, per unit, +1 per frame sent, wraps at 65536
 *    6   2   DOY day of year of the time tag, 1..366 (UTC); 0 = no tag
 *    8   4   SOD second of the UTC day, 0..86400 (86400 in a leap second)
 *   12   4   NS  nanoseconds of the second, 0..999999999
 *   16   2   STATUS (IO_ST_*)
 *   18   1   TARGET id (0 = none)
 *   19   1   UNIT address (1 servo, 2 ranging by convention)
 *   20   .   payload (by TYPE)
 *  LEN-2 2   CRC-16/CCITT-FALSE over bytes 0 .. LEN-3
 *
 * Payloads (fixed point, two's complement):
 *   ANGLES  az  i64 1e-12 deg [0, 360e12); el i64 1e-12 deg [-90e12, 90e12];
 *           az rate, el rate i32 1e-6 deg/s                      (LEN 46)
 *   RANGE   range i64 1e-6 m [0, 1e14); range rate i32 1e-4 m/s  (LEN 34)
 *   ZERO_SET / ZERO_REPORT  range zero i64 1e-6 m, az zero i64 1e-12 deg,
 *           el zero i64 1e-12 deg                                (LEN 46)
 *   ZERO_QUERY  no payload                                       (LEN 22)
 * The resolutions carry the observation CSV's (1e-6 m, 1e-12 deg, 1 ns)
 * without loss, so a pass sent over the wire decodes to the same doubles.
 */
#ifndef SELFCAL_IO_FRAMES_H
#define SELFCAL_IO_FRAMES_H

#include <stddef.h>
#include <stdint.h>

#define IO_SYNC0 0xEBu
#define IO_SYNC1 0x90u
#define IO_FRAME_HDR 20
#define IO_FRAME_MIN 22           /* header + CRC */
#define IO_FRAME_MAX 64           /* longer LEN fields are refused */

enum {
    IO_FT_ANGLES = 0x01,
    IO_FT_RANGE = 0x02,
    IO_FT_ZERO_SET = 0x10,        /* host -> unit */
    IO_FT_ZERO_REPORT = 0x11,     /* unit -> host: zero values in force */
    IO_FT_ZERO_QUERY = 0x12       /* host -> unit: ask for a report */
};

enum {
    IO_LEN_ANGLES = 46,
    IO_LEN_RANGE = 34,
    IO_LEN_ZERO = 46,
    IO_LEN_QUERY = 22
};

/* STATUS bits */
enum {
    IO_ST_MODE_MASK = 0x0007,     /* IO_MODE_* */
    IO_ST_LOCK = 0x0008,          /* angle track / range gate locked */
    IO_ST_TIME_VALID = 0x0010,    /* DOY/SOD/NS from the timing system */
    IO_ST_RATE_VALID = 0x0020,    /* rate fields meaningful */
    IO_ST_DATA_VALID = 0x0040,    /* measurement fields meaningful */
    IO_ST_TIME_HOLDOVER = 0x0080  /* unit's time source free-running */
};

enum { IO_MODE_IDLE = 0, IO_MODE_SLEW = 1, IO_MODE_AUTOTRACK = 2,
       IO_MODE_PROGRAM = 3, IO_MODE_MANUAL = 4 };

/* wire units */
#define IO_PDEG_PER_DEG 1e12      /* angles: 1e-12 degree */
#define IO_UM_PER_M 1e6           /* range, range zero: 1e-6 m */
#define IO_UDEG_S_PER_DEG_S 1e6   /* angle rates: 1e-6 deg/s */
#define IO_RR_PER_M_S 1e4         /* range rate: 1e-4 m/s */

/* one frame, fields in wire units (no conversion, no loss) */
typedef struct {
    uint8_t type, target, unit;
    uint16_t counter, doy, status;
    uint32_t sod, ns;
    int64_t v[3];                 /* ANGLES az, el; RANGE range; ZERO r, a, e */
    int32_t rate[2];              /* ANGLES az, el rate; RANGE range rate */
} io_frame;

/*
 * io_frame_encode - a frame into buf (cap >= its LEN), CRC appended.
 * Returns LEN, or -1 for an unknown type or cap too small.
 */
int io_frame_encode(const io_frame *f, uint8_t *buf, size_t cap);

/* io_frame_length - LEN of a type, 0 if unknown */
int io_frame_length(int type);

/* decode outcomes (io_frame_decode's return) */
enum {
    IO_FR_OK = 0,
    IO_FR_BAD_CRC = -1,
    IO_FR_BAD_LENGTH = -2,        /* LEN field vs n, or vs the type's LEN */
    IO_FR_BAD_TYPE = -3,          /* CRC good, type unknown */
    IO_FR_BAD_FIELD = -4          /* CRC good, a field out of its range */
};

/*
 * io_frame_decode - check and decode buf[0..n) holding one whole frame.
 * Returns IO_FR_OK with *f filled, or an IO_FR_* error (*f untouched).
 * Field ranges: DOY 0..366, SOD 0..86400, NS < 1e9, angles and range as
 * in the table above (DOY 0 with TIME_VALID set is a bad field).
 */
int io_frame_decode(const uint8_t *buf, size_t n, io_frame *f);

/* lexer fault counters */
typedef struct {
    unsigned long bytes;          /* every byte pushed */
    unsigned long frames;         /* good frames delivered */
    unsigned long garbage;        /* bytes skipped while hunting a sync word */
    unsigned long bad_crc;        /* candidate frames with a wrong CRC */
    unsigned long truncated;      /* frames cut short: a new frame began
                                     inside them, or the stream ended */
    unsigned long too_short;      /* LEN below IO_FRAME_MIN */
    unsigned long too_long;       /* LEN above IO_FRAME_MAX (oversized) */
    unsigned long bad_length;     /* LEN not that of the frame's type */
    unsigned long bad_type;       /* good CRC, unknown type (skipped) */
    unsigned long bad_field;      /* good CRC, a field out of range */
} io_lexer_stats;

typedef void (*io_frame_cb)(void *ctx, const io_frame *f);

typedef struct {
    uint8_t buf[IO_FRAME_MAX];
    unsigned have, need;
    int state;
    unsigned suspect;             /* bytes still being re-lexed from a
                                     candidate that failed its CRC */
    int start_suspect;            /* current candidate began among them */
    int failed_crc;               /* that failure was counted as bad_crc */
    io_frame_cb cb;
    void *ctx;
    io_lexer_stats st;
} io_lexer;

/* io_lexer_init - empty lexer delivering frames to cb(ctx, frame) */
void io_lexer_init(io_lexer *lx, io_frame_cb cb, void *ctx);

/*
 * io_lexer_push - one byte.  A good frame goes to the callback at once
 * (several may come out of one byte after a resynchronisation).
 * Resynchronisation: a candidate that fails (bad LEN, CRC, type, field)
 * is dropped by one byte only and the rest re-lexed, so a good frame that
 * began inside a damaged one is found.  No allocation, O(LEN) per byte at
 * worst.
 */
void io_lexer_push(io_lexer *lx, uint8_t b);

/* io_lexer_feed - n bytes, as io_lexer_push on each */
void io_lexer_feed(io_lexer *lx, const uint8_t *p, size_t n);

/* io_lexer_flush - end of the stream or a silent line: a partial frame
 * is counted as truncated and dropped */
void io_lexer_flush(io_lexer *lx);

#endif
