/*
 * io_port_mb.c - libmodbus polling master, TCP ("HOST:PORT", or
 * "tcp:HOST:PORT") and RTU (a serial device, 8N1 at the port's baud).
 * A read is one poll of the map's input block (function 04); the image
 * goes to the capture before it is decoded, like serial bytes.  Zero
 * values are written with function 16 and read back with function 03.
 *
 * libmodbus connects and sends each request (modbus_send_raw_request adds
 * the MBAP header or the RTU CRC); the reply is read here, with poll()
 * against one deadline for the whole reply.  libmodbus's own timeouts
 * bound only the wait for the first byte and each gap between bytes: a
 * server that sent its reply one byte every 0.4 s (inside the 0.5 s byte
 * timeout) held the caller - the daemon's one loop - for 38.6 s.  A reply
 * that has begun and is not complete by the deadline is IO_PORT_ESLOW
 * (the wrapper closes the port and reopens it after a backoff); one that
 * has not begun is a timeout, as before.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>
#include <modbus/modbus.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_capture.h"
#include "io_port.h"

static int
mb_connect(io_port *p, modbus_t *ctx)
{
    if (!ctx) {
        io_port_set_error(p, "%s: %s", p->path, modbus_strerror(errno));
        return -1;
    }
    modbus_set_slave(ctx, p->map ? p->map->slave : 1);
    modbus_set_response_timeout(ctx, 1, 0);
    if (modbus_connect(ctx) < 0) {
        p->last_errno = errno;
        io_port_set_error(p, "%s: connect: %s", p->path, modbus_strerror(errno));
        modbus_free(ctx);
        return -1;
    }
    p->h = ctx;
    p->fd = modbus_get_socket(ctx);
    return 0;
}

static int
tcp_open(io_port *p)
{
    char host[IO_PATH_MAX];
    const char *hp = strncmp(p->path, "tcp:", 4) ? p->path : p->path + 4;
    const char *colon = strrchr(hp, ':');
    long port;
    if (!colon || colon == hp || (size_t)(colon - hp) >= sizeof host ||
        (port = strtol(colon + 1, NULL, 10)) <= 0 || port > 65535) {
        io_port_set_error(p, "%s: expected HOST:PORT", p->path);
        return -1;
    }
    memcpy(host, hp, (size_t)(colon - hp));
    host[colon - hp] = '\0';
    return mb_connect(p, modbus_new_tcp(host, (int)port));
}

static int
rtu_open(io_port *p)
{
    return mb_connect(p, modbus_new_rtu(p->path, p->baud, 'N', 8, 1));
}

static void
mb_close(io_port *p)
{
    if (p->h) {
        modbus_close(p->h);
        modbus_free(p->h);
    }
    p->h = NULL;
    p->fd = -1;
}

/* errno after a failed libmodbus call: exception or garbled reply (the
 * link works), timeout, or a failed link */
static long
mb_error(io_port *p, const char *what)
{
    int e = errno;
    p->last_errno = e;
    io_port_set_error(p, "%s: %s: %s", p->path, what, modbus_strerror(e));
    if (e == ETIMEDOUT) {
        modbus_flush(p->h);
        return IO_PORT_TIMEOUT;
    }
    if (e > MODBUS_ENOBASE && e < MODBUS_ENOBASE + 64)
        return IO_PORT_EPROTO;
    if (e == EMBBADCRC || e == EMBBADDATA || e == EMBBADEXC || e == EMBMDATA ||
        e == EMBBADSLAVE || e == EMBUNKEXC) {
        modbus_flush(p->h);
        return IO_PORT_EPROTO;
    }
    return IO_PORT_EIO;
}

#define MB_TCP_HEADER 7   /* MBAP: transaction, protocol, length, unit */

/* CRC-16/MODBUS (poly 0xA001 reflected, init 0xFFFF), of an RTU frame */
static uint16_t
crc_modbus(const uint8_t *b, size_t n)
{
    uint16_t c = 0xFFFF;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= b[i];
        for (k = 0; k < 8; k++)
            c = (uint16_t)(c & 1u ? (c >> 1) ^ 0xA001u : c >> 1);
    }
    return c;
}

static int64_t
mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* the reply's length: the header (TCP) or slave (RTU), then the PDU of
 * pdu_len bytes, or of 2 for an exception (function | 0x80); 0 while the
 * function code has not arrived */
static int
reply_len(int tcp, const uint8_t *b, int got, int pdu_len)
{
    int h = tcp ? MB_TCP_HEADER : 1;
    if (got < h + 1)
        return 0;
    if (b[h] & 0x80)
        pdu_len = 2;
    return h + pdu_len + (tcp ? 0 : 2);
}

/* the reply read within the deadline: its length, IO_PORT_TIMEOUT (not
 * a byte), IO_PORT_ESLOW (begun, not complete), IO_PORT_EIO (link) */
static int
read_reply(io_port *p, uint8_t *b, int max, int pdu_len, int64_t end)
{
    int tcp = p->ops == &io_port_mbtcp_ops, got = 0, want = 0;
    while (want == 0 || got < want) {
        struct pollfd pf;
        int64_t left = end - mono_ms();
        ssize_t r;
        pf.fd = p->fd;
        pf.events = POLLIN;
        pf.revents = 0;
        if (left <= 0 || poll(&pf, 1, (int)left) == 0) {
            if (!got) {
                errno = ETIMEDOUT;
                return IO_PORT_TIMEOUT;
            }
            io_port_set_error(p, "%s: reply not complete within %d ms (%d of %d bytes)",
                              p->path, p->reply_ms, got, want ? want : pdu_len);
            return IO_PORT_ESLOW;
        }
        /* the head (up to the function code) first: nothing read past
         * this reply's end */
        r = read(p->fd, b + got, (size_t)((want ? want : (tcp ? MB_TCP_HEADER + 1 : 2)) - got));
        if (r < 0 && (errno == EINTR || errno == EAGAIN))
            continue;
        if (r <= 0) {
            p->last_errno = r < 0 ? errno : ECONNRESET;
            io_port_set_error(p, "%s: %s", p->path, r < 0 ? strerror(errno) : "peer closed");
            return IO_PORT_EIO;
        }
        got += (int)r;
        if (!want && (want = reply_len(tcp, b, got, pdu_len)) > max)
            want = max;
    }
    return got;
}

/* check a whole reply; the PDU (function code first) at *pdu.  1, or
 * IO_PORT_EPROTO (an exception, or a garbled reply: flushed) */
static long
check_reply(io_port *p, uint8_t *b, int len, int fc, uint8_t **pdu)
{
    int tcp = p->ops == &io_port_mbtcp_ops, h = tcp ? MB_TCP_HEADER : 1;
    int slave = p->map ? p->map->slave : 1;
    if (tcp ? (b[2] | b[3]) != 0 || ((b[4] << 8) | b[5]) != len - 6 || b[0] | b[1]
            : crc_modbus(b, (size_t)len - 2) != (uint16_t)(b[len - 2] | (b[len - 1] << 8))) {
        io_port_set_error(p, "%s: garbled reply", p->path);
        modbus_flush(p->h);
        return IO_PORT_EPROTO;
    }
    if (b[h - 1] != slave && !(tcp && b[h - 1] == 0xFF)) {
        io_port_set_error(p, "%s: reply from unit %d", p->path, b[h - 1]);
        modbus_flush(p->h);
        return IO_PORT_EPROTO;
    }
    if (b[h] == (fc | 0x80)) {
        p->last_errno = MODBUS_ENOBASE + b[h + 1];
        io_port_set_error(p, "%s: %s", p->path, modbus_strerror(p->last_errno));
        return IO_PORT_EPROTO;
    }
    if (b[h] != fc) {
        io_port_set_error(p, "%s: reply to function %d, asked %d", p->path, b[h], fc);
        modbus_flush(p->h);
        return IO_PORT_EPROTO;
    }
    *pdu = b + h;
    return 1;
}

/*
 * one request (req: slave, function, data) and its reply within the
 * deadline end (monotonic ms); pdu_len the normal reply's PDU length.
 * Returns 1 with *pdu, or IO_PORT_TIMEOUT (0) / _EPROTO / _ESLOW / _EIO.
 */
static long
mb_transact(io_port *p, const uint8_t *req, int req_len, int pdu_len, int64_t end,
            uint8_t *b, int max, uint8_t **pdu)
{
    int len;
    if (modbus_send_raw_request(p->h, req, req_len) < 0)
        return mb_error(p, "send request");
    len = read_reply(p, b, max, pdu_len, end);
    if (len == IO_PORT_TIMEOUT) {
        p->last_errno = ETIMEDOUT;
        io_port_set_error(p, "%s: no reply within %d ms", p->path, p->reply_ms);
        modbus_flush(p->h); /* a late reply is not taken for the next one's */
        return IO_PORT_TIMEOUT;
    }
    if (len < 0)
        return len;
    return check_reply(p, b, len, req[1], pdu);
}

static int
reply_ms(const io_port *p, int timeout_ms)
{
    return timeout_ms > 0 ? timeout_ms : p->reply_ms > 0 ? p->reply_ms : 1000;
}

/* read n registers (function 3 or 4) at addr within the deadline: 1, or
 * as mb_transact (IO_PORT_TIMEOUT is 0) */
static long
mb_registers(io_port *p, int fc, int addr, int n, uint16_t *regs, int64_t end)
{
    uint8_t req[6], b[MB_TCP_HEADER + 2 + 2 * IO_MB_MAX_BLOCK + 2], *pdu;
    long r;
    int k;
    req[0] = (uint8_t)(p->map ? p->map->slave : 1);
    req[1] = (uint8_t)fc;
    req[2] = (uint8_t)(addr >> 8); req[3] = (uint8_t)addr;
    req[4] = (uint8_t)(n >> 8); req[5] = (uint8_t)n;
    if ((r = mb_transact(p, req, 6, 2 + 2 * n, end, b, (int)sizeof b, &pdu)) <= 0)
        return r;
    if (pdu[1] != 2 * n) {
        io_port_set_error(p, "%s: %d bytes of registers, asked %d", p->path, pdu[1], 2 * n);
        modbus_flush(p->h);
        return IO_PORT_EPROTO;
    }
    for (k = 0; k < n; k++)
        regs[k] = (uint16_t)((pdu[2 + 2 * k] << 8) | pdu[3 + 2 * k]);
    return 1;
}

/* write n holding registers at addr (function 16) within the deadline:
 * 1, or as mb_transact */
static long
mb_write_registers(io_port *p, int addr, int n, const uint16_t *regs, int64_t end)
{
    uint8_t req[7 + 2 * 4], b[MB_TCP_HEADER + 5 + 2], *pdu;
    int k;
    req[0] = (uint8_t)(p->map ? p->map->slave : 1);
    req[1] = 16;
    req[2] = (uint8_t)(addr >> 8); req[3] = (uint8_t)addr;
    req[4] = (uint8_t)(n >> 8); req[5] = (uint8_t)n;
    req[6] = (uint8_t)(2 * n);
    for (k = 0; k < n && k < 4; k++) {
        req[7 + 2 * k] = (uint8_t)(regs[k] >> 8);
        req[8 + 2 * k] = (uint8_t)regs[k];
    }
    return mb_transact(p, req, 7 + 2 * n, 5, end, b, (int)sizeof b, &pdu);
}

static long
mb_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    uint16_t regs[IO_MB_MAX_BLOCK];
    long r;
    int len;
    if (!p->map)
        return IO_PORT_EPROTO;
    r = mb_registers(p, 4, p->map->in_start, p->map->in_count, regs,
                     mono_ms() + reply_ms(p, timeout_ms));
    *rx = io_stamp_now(); /* the reply has just arrived */
    if (r <= 0)
        return r;
    len = io_mb_image(buf, n, 4, p->map->slave, p->map->in_start, p->map->in_count, regs);
    return len < 0 ? IO_PORT_EPROTO : len;
}

static int
mb_fd(const io_port *p)
{
    return p->fd;
}

const io_port_ops io_port_mbtcp_ops = {"modbus-tcp", IO_REC_MODBUS, tcp_open, mb_close, mb_read,
                                       NULL, mb_fd};
const io_port_ops io_port_mbrtu_ops = {"modbus-rtu", IO_REC_MODBUS, rtu_open, mb_close, mb_read,
                                       NULL, mb_fd};

/* a zero-value access failed with r: the port closed on a lost link or a
 * slow reply (reopened with backoff), exceptions counted; a timeout here
 * is a failure of the access */
static int
zero_failed(io_port *p, long r)
{
    if (r == IO_PORT_EIO) {
        p->st.errors++;
        io_port_close(p);
    } else if (r == IO_PORT_ESLOW) {
        p->st.slow++;
        io_port_close(p);
        return IO_PORT_EIO;
    } else if (r == IO_PORT_EPROTO) {
        p->st.exceptions++;
    }
    return r == IO_PORT_TIMEOUT ? IO_PORT_EIO : (int)r;
}

/* write fields first .. first + n - 1 that are mapped: one bounded
 * request each, within one reply time */
static int
write_fields(io_port *p, int first, int n, const double *v)
{
    int k, st = io_port_open(p);
    int64_t end = mono_ms() + reply_ms(p, 0);
    if (st < 0)
        return st;
    for (k = 0; k < n; k++) {
        const io_mb_field *f = &p->map->f[first + k];
        uint16_t regs[4];
        int64_t raw;
        long r;
        if (!f->present)
            continue;
        if (io_mb_raw(f, v[k], &raw) < 0)
            return -10;
        io_mb_put_raw(f, raw, regs, f->addr);
        if ((r = mb_write_registers(p, f->addr, f->words, regs, end)) <= 0)
            return zero_failed(p, r);
        p->st.writes++;
    }
    return 0;
}

/* read them (fields not mapped: 0) */
static int
read_fields(io_port *p, int first, int n, double *v)
{
    int k, st = io_port_open(p);
    double z[IO_MB_NFIELDS];
    int64_t end = mono_ms() + reply_ms(p, 0);
    if (st < 0)
        return st;
    for (k = 0; k < n; k++) {
        const io_mb_field *f = &p->map->f[first + k];
        uint16_t regs[4];
        long r;
        z[k] = 0.0;
        if (!f->present)
            continue;
        if ((r = mb_registers(p, 3, f->addr, f->words, regs, end)) <= 0)
            return zero_failed(p, r);
        z[k] = io_mb_value(f, io_mb_get_raw(f, regs, f->addr));
    }
    memcpy(v, z, (size_t)n * sizeof(*v));
    return 0;
}

int
io_mb_write_zero(io_port *p, const double zero[3])
{
    return write_fields(p, IO_MB_ZERO_RANGE, 3, zero);
}

int
io_mb_read_zero(io_port *p, double zero[3])
{
    return read_fields(p, IO_MB_ZERO_RANGE, 3, zero);
}

int
io_mb_write_pm(io_port *p, const double pm[IO_MB_N_PM])
{
    return write_fields(p, IO_MB_PM_CA, IO_MB_N_PM, pm);
}

int
io_mb_read_pm(io_port *p, double pm[IO_MB_N_PM])
{
    return read_fields(p, IO_MB_PM_CA, IO_MB_N_PM, pm);
}
