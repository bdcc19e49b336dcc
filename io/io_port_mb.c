/*
 * io_port_mb.c - libmodbus polling master, TCP ("HOST:PORT", or
 * "tcp:HOST:PORT") and RTU (a serial device, 8N1 at the port's baud).
 * A read is one poll of the map's input block (function 04); the image
 * goes to the capture before it is decoded, like serial bytes.  Zero
 * values are written with function 16 and read back with function 03.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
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

static long
mb_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    uint16_t regs[IO_MB_MAX_BLOCK];
    int r, len;
    if (!p->map)
        return IO_PORT_EPROTO;
    if (timeout_ms > 0)
        modbus_set_response_timeout(p->h, (uint32_t)(timeout_ms / 1000),
                                    (uint32_t)(timeout_ms % 1000) * 1000u);
    r = modbus_read_input_registers(p->h, p->map->in_start, p->map->in_count, regs);
    *rx = io_stamp_now(); /* the reply has just arrived */
    if (r < 0)
        return mb_error(p, "read input registers");
    if (r != p->map->in_count)
        return IO_PORT_EPROTO;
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

int
io_mb_write_zero(io_port *p, const double zero[3])
{
    int k, st = io_port_open(p);
    if (st < 0)
        return st;
    for (k = 0; k < 3; k++) {
        const io_mb_field *f = &p->map->f[IO_MB_ZERO_RANGE + k];
        uint16_t regs[4];
        int64_t raw;
        if (!f->present)
            continue;
        if (io_mb_raw(f, zero[k], &raw) < 0)
            return -10;
        io_mb_put_raw(f, raw, regs, f->addr);
        if (modbus_write_registers(p->h, f->addr, f->words, regs) != f->words) {
            long r = mb_error(p, "write zero value");
            if (r == IO_PORT_EIO)
                io_port_close(p);
            if (r == IO_PORT_EPROTO)
                p->st.exceptions++;
            return r == IO_PORT_TIMEOUT ? IO_PORT_EIO : (int)r;
        }
        p->st.writes++;
    }
    return 0;
}

int
io_mb_read_zero(io_port *p, double zero[3])
{
    int k, st = io_port_open(p);
    double z[3] = {0.0, 0.0, 0.0};
    if (st < 0)
        return st;
    for (k = 0; k < 3; k++) {
        const io_mb_field *f = &p->map->f[IO_MB_ZERO_RANGE + k];
        uint16_t regs[4];
        if (!f->present)
            continue;
        if (modbus_read_registers(p->h, f->addr, f->words, regs) != f->words) {
            long r = mb_error(p, "read zero value");
            if (r == IO_PORT_EIO)
                io_port_close(p);
            if (r == IO_PORT_EPROTO)
                p->st.exceptions++;
            return r == IO_PORT_TIMEOUT ? IO_PORT_EIO : (int)r;
        }
        z[k] = io_mb_value(f, io_mb_get_raw(f, regs, f->addr));
    }
    memcpy(zero, z, sizeof z);
    return 0;
}
