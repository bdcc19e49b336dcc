/*
 * io_port.h - where unit bytes come from, behind one small ops struct
 * (after chrony's refclock drivers and libmodbus's backends):
 *
 *   io_port_fd_ops      POSIX fd: a tty or pty set raw by termios, or a TCP
 *                       socket ("tcp:HOST:PORT"); what the tests use on ptys
 *                       (libserialport 0.1.1 cannot open a pty: it looks
 *                       ports up in sysfs and needs modem-line ioctls)
 *   io_port_sp_ops      libserialport, for production serial lines
 *   io_port_mbtcp_ops   libmodbus TCP polling master ("HOST:PORT")
 *   io_port_mbrtu_ops   libmodbus RTU polling master (serial device)
 *   io_port_file_ops    a capture file, for replay: each read returns the
 *                       next record with its recorded receive time
 *
 * A read waits up to timeout_ms and stamps what it got with CLOCK_REALTIME
 * read right after the wait ended.  A Modbus "read" is one poll of the
 * map's input block and returns its image (io_mb_image); timeout_ms (or,
 * when 0, the port's reply_ms) bounds the whole reply, not only the wait
 * for its first byte as libmodbus's timeouts do.  io_port_read
 * and io_port_write wrap the ops: a port that fails (unplugged, hung up,
 * peer gone) is closed and reopened with exponential backoff.
 */
#ifndef SELFCAL_IO_PORT_H
#define SELFCAL_IO_PORT_H

#include <stddef.h>
#include <stdint.h>

#include "io_config.h"
#include "io_mbmap.h"
#include "io_tag.h"

/* read / write results besides a byte count (> 0) */
enum {
    IO_PORT_TIMEOUT = 0,          /* nothing within the timeout */
    IO_PORT_EIO = -1,             /* the port failed: it is closed now and
                                     will be reopened with backoff */
    IO_PORT_EDOWN = -2,           /* closed, next open attempt not yet due */
    IO_PORT_EOF = -3,             /* end of a replay file */
    IO_PORT_EPROTO = -4,          /* a bad or exception reply (Modbus); the
                                     port stays open */
    IO_PORT_ESLOW = -5            /* Modbus: a reply begun but not complete
                                     within the port's reply_ms: the port is
                                     closed now and reopened after a backoff
                                     that doubles while the unit stays slow */
};

typedef struct io_port io_port;

typedef struct {
    const char *kind;
    int rec_type;                 /* IO_REC_RX or IO_REC_MODBUS for captures */
    int (*open)(io_port *p);      /* 0, or -1 with p->last_error set */
    void (*close)(io_port *p);
    long (*read)(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx);
    long (*write)(io_port *p, const uint8_t *buf, size_t n, int timeout_ms);
    int (*fd)(const io_port *p);  /* pollable descriptor, or -1 */
} io_port_ops;

typedef struct {
    unsigned long opens, open_failures, reads, bytes, timeouts, errors, writes, exceptions;
    unsigned long slow;           /* replies too slow (IO_PORT_ESLOW) */
} io_port_stats;

struct io_port {
    const io_port_ops *ops;
    char path[IO_PATH_MAX];
    int baud;
    int fd;
    void *h;                      /* backend handle (sp_port, modbus_t, reader) */
    const io_mb_map *map;         /* Modbus ports */
    int up;
    int64_t next_open_ms;
    int backoff_ms, backoff_min_ms, backoff_max_ms;
    int reply_ms;                 /* Modbus: the whole reply of one request
                                     within this (0: IO_REPLY_MAX_MS); a
                                     zero-value read or write, all its
                                     registers within it */
    int slow_backoff_ms;          /* the wait after the last slow reply (0:
                                     the last reply was in time) */
    int64_t (*now_ms)(void);      /* monotonic clock (tests replace it) */
    int last_errno;
    char last_error[200];
    int last_port, last_type;     /* file port: of the record just read */
    io_port_stats st;
};

extern const io_port_ops io_port_fd_ops, io_port_sp_ops, io_port_mbtcp_ops, io_port_mbrtu_ops,
    io_port_file_ops;

/* io_port_init - a closed port; backoff 250 ms doubling to 30 s */
void io_port_init(io_port *p, const io_port_ops *ops, const char *path, int baud);

/* io_port_for - the ops of a unit's protocol (serial frames and ZDA: the
 * fd port for "tcp:", "fd:" and ptys - a path under /dev/pts, or a
 * symbolic link resolving there when this is called - libserialport
 * otherwise) */
const io_port_ops *io_port_for(const io_unit_config *u);

/* io_port_open - open now if closed and due; 0 up, IO_PORT_EDOWN, or
 * IO_PORT_EIO (attempt failed: next one after the backoff) */
int io_port_open(io_port *p);

/* io_port_read / io_port_write - the op, opening first when due, closing
 * on failure (then IO_PORT_EIO) */
long io_port_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx);
long io_port_write(io_port *p, const uint8_t *buf, size_t n, int timeout_ms);

/* io_port_close - close (idempotent) */
void io_port_close(io_port *p);

/* io_port_retry_in_ms - ms until the next open attempt (0 if up or due) */
int io_port_retry_in_ms(const io_port *p);

/* io_port_now_ms - CLOCK_MONOTONIC in ms (the default clock) */
int64_t io_port_now_ms(void);

/* io_port_fd_adopt - an fd port over an already open descriptor (e.g. one
 * end of a socketpair in a test); closing the port closes fd */
void io_port_fd_adopt(io_port *p, int fd);

/* io_port_set_error - printf into p->last_error (for the backends) */
void io_port_set_error(io_port *p, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/*
 * Zero values of a unit (m, deg, deg; measured value sent = raw + zero by
 * the unit's convention: docs/wire-protocols.md).  Modbus: the map's
 * zero_* holding registers (fields not mapped are skipped); serial frames:
 * a ZERO_SET frame (the unit answers with ZERO_REPORT, which the pipeline
 * decodes).  Return 0, IO_PORT_EIO / _EPROTO / _EDOWN, or -10 for a value
 * that does not fit its register.
 */
int io_mb_write_zero(io_port *p, const double zero[3]);
int io_mb_read_zero(io_port *p, double zero[3]);
int io_frames_write_zero(io_port *p, const double zero[3], uint16_t counter);

/*
 * The unit's pointing-model terms (io_mbmap.h IO_MB_PM_*: deg, range scale
 * dimensionless), Modbus only: the map's pm_* holding registers, those not
 * mapped skipped on a write and read as 0.  Returns as the zero values.
 */
int io_mb_write_pm(io_port *p, const double pm[IO_MB_N_PM]);
int io_mb_read_pm(io_port *p, double pm[IO_MB_N_PM]);

#endif
