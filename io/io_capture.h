/*
 * io_capture.h - capture files: every byte received from a unit, written
 * with its host receive time before it is decoded, so that any pass can be
 * replayed through the same decoding (docs/wire-protocols.md "Captures").
 *
 * A text header of '#' lines (format, site, creation time, configuration
 * digest, the configuration itself as "# config: key = value" lines),
 * ended by "# end", then append-only binary records, big-endian:
 *
 *   off len  field
 *    0   2   magic CA 9E
 *    2   1   type (IO_REC_*)
 *    3   1   port id (the unit's id in the configuration)
 *    4   8   host receive time, POSIX seconds (CLOCK_REALTIME), signed
 *   12   4   nanoseconds 0..999999999
 *   16   4   LEN of the data, 0..IO_CAP_MAX_DATA
 *   20  LEN  data: the bytes as read (or a Modbus register image)
 * 20+LEN 4   CRC-32 of bytes 0 .. 19+LEN
 *
 * Each record goes out in one write(2) on an O_APPEND descriptor: a crash
 * leaves at most the last record torn, and the reader stops cleanly there.
 */
#ifndef SELFCAL_IO_CAPTURE_H
#define SELFCAL_IO_CAPTURE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "io_config.h"
#include "io_tag.h"

#define IO_CAP_MAGIC0 0xCAu
#define IO_CAP_MAGIC1 0x9Eu
#define IO_CAP_REC_HDR 20
#define IO_CAP_MAX_DATA 65536
#define IO_CAP_MAX_RECORD (IO_CAP_REC_HDR + IO_CAP_MAX_DATA + 4)
#define IO_CAP_MAX_HEADER (1 << 20)

enum {
    IO_REC_RX = 1,                /* bytes received on a serial/socket port */
    IO_REC_TX = 2,                /* bytes sent to a unit (commands) */
    IO_REC_MODBUS = 3,            /* a Modbus block read (io_mb_image) */
    IO_REC_NOTE = 4               /* an event as text (port up/down, ...) */
};

typedef struct {
    int fd;
    unsigned long records;
    unsigned long long bytes;     /* file size written so far */
    int failed;                   /* a write failed: errno_saved */
    int errno_saved;
    uint8_t buf[IO_CAP_MAX_RECORD];
} io_capture_writer;

/*
 * io_capture_create - a new capture file (never overwrites: O_EXCL) with
 * its header from c.  Returns 0, or -1 with "PATH: why" in err.
 */
int io_capture_create(io_capture_writer *w, const char *path, const io_config *c, char *err,
                      size_t n);

/*
 * io_capture_write - one record; data of n <= IO_CAP_MAX_DATA bytes.
 * Returns 0, or -1 (errno kept in w->errno_saved; the record is not in
 * the file, or is torn if the disk filled in the middle).
 */
int io_capture_write(io_capture_writer *w, int type, int port, const io_stamp *rx,
                     const uint8_t *data, size_t n);

/* io_capture_sync - fdatasync; io_capture_close - close (0 or -1) */
int io_capture_sync(io_capture_writer *w);
int io_capture_close(io_capture_writer *w);

/* io_capture_header - the header text for c into buf[n] (as snprintf) */
int io_capture_header(const io_config *c, char *buf, size_t n);

/* one record as read */
typedef struct {
    int type, port;
    io_stamp rx;
    const uint8_t *data;          /* valid until the next read */
    size_t len;
    long long offset;             /* of the record in the file */
} io_cap_record;

typedef struct {
    FILE *f;
    int own;
    char name[IO_PATH_MAX];
    io_config cfg;                /* from the header's config lines */
    uint64_t digest;              /* as written in the header */
    long long offset;             /* next record */
    unsigned long records;
    int torn;                     /* the last record was torn (clean stop) */
    long long torn_offset;
    int header_lines;
    uint8_t data[IO_CAP_MAX_DATA + 4];
} io_capture_reader;

/*
 * io_capture_open - open a capture and read its header: the format line,
 * the configuration lines (parsed and checked with io_config_*) and the
 * digest, which must match the configuration.  io_capture_open_stream
 * reads from an open stream (not closed by io_capture_close_reader).
 * Returns 0, or -1 with "NAME:LINE: why" in err.
 */
int io_capture_open(io_capture_reader *r, const char *path, char *err, size_t n);
int io_capture_open_stream(io_capture_reader *r, FILE *f, const char *name, char *err,
                           size_t n);

/*
 * io_capture_next - the next record.  Returns 1 (a record), 0 (the end:
 * clean, or a torn last record, then r->torn is set), or -1 (a damaged
 * record with data after it: err names the byte offset and what is wrong).
 * A torn last record is one cut short by the end of the file, one whose
 * CRC fails with nothing after it, or a tail of zero bytes (a file
 * extended by the file system but never written).
 */
int io_capture_next(io_capture_reader *r, io_cap_record *rec, char *err, size_t n);

void io_capture_close_reader(io_capture_reader *r);

#endif
