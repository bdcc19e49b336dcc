/*
 * io_port_sp.c - serial lines through libserialport (production ports:
 * /dev/ttyS*, /dev/ttyUSB*).  Reads use sp_blocking_read_next, which
 * returns as soon as at least one byte is there: short reads are normal
 * and the lexer takes any split.  A failure (SP_ERR_FAIL: EIO when a USB
 * adapter is unplugged) closes the port; io_port_read reopens it with
 * backoff.  Not for ptys (io_port.h).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <libserialport.h>
#include <string.h>

#include "io_capture.h"
#include "io_port.h"

static int
sp_fail(io_port *p, const char *what)
{
    p->last_errno = sp_last_error_code();
    io_port_set_error(p, "%s: %s: %s", p->path, what, strerror(p->last_errno));
    return -1;
}

static int
spp_open(io_port *p)
{
    struct sp_port *sp = NULL;
    if (sp_get_port_by_name(p->path, &sp) != SP_OK)
        return sp_fail(p, "no such port");
    if (sp_open(sp, SP_MODE_READ_WRITE) != SP_OK) {
        sp_fail(p, "open");
        sp_free_port(sp);
        return -1;
    }
    if (sp_set_baudrate(sp, p->baud) != SP_OK || sp_set_bits(sp, 8) != SP_OK ||
        sp_set_parity(sp, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(sp, 1) != SP_OK ||
        sp_set_flowcontrol(sp, SP_FLOWCONTROL_NONE) != SP_OK) {
        sp_fail(p, "line settings");
        sp_close(sp);
        sp_free_port(sp);
        return -1;
    }
    p->h = sp;
    return 0;
}

static void
spp_close(io_port *p)
{
    if (p->h) {
        sp_close(p->h);
        sp_free_port(p->h);
    }
    p->h = NULL;
}

static long
spp_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    enum sp_return r = sp_blocking_read_next(p->h, buf, n, timeout_ms > 0 ? (unsigned)timeout_ms : 0);
    *rx = io_stamp_now();
    if (r > 0)
        return (long)r;
    if (r == 0)
        return IO_PORT_TIMEOUT;
    sp_fail(p, "read");
    return IO_PORT_EIO;
}

static long
spp_write(io_port *p, const uint8_t *buf, size_t n, int timeout_ms)
{
    enum sp_return r = sp_blocking_write(p->h, buf, n, timeout_ms > 0 ? (unsigned)timeout_ms : 0);
    if (r > 0)
        return (long)r;
    if (r == 0)
        return IO_PORT_TIMEOUT;
    sp_fail(p, "write");
    return IO_PORT_EIO;
}

static int
spp_fd(const io_port *p)
{
    int fd = -1;
    if (!p->h || sp_get_port_handle(p->h, &fd) != SP_OK)
        return -1;
    return fd;
}

const io_port_ops io_port_sp_ops = {"libserialport", IO_REC_RX, spp_open, spp_close, spp_read,
                                    spp_write, spp_fd};
