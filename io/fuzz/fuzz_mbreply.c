/*
 * fuzz_mbreply.c - libFuzzer harness for the Modbus master's reply
 * handling (io/io_port_mb.c: read_reply, check_reply, mb_registers, over
 * libmodbus's request sending), with the default register map.  The port
 * is a libmodbus context (TCP or RTU, chosen by the first byte) on one
 * end of a socketpair; the rest of the input is what the "unit" sends
 * back, already waiting on the other end, which is then half-closed so
 * that a short reply ends at once (the port reads EOF) instead of at the
 * reply deadline.  The operation (second byte): a poll of the input
 * block through io_port_read, a zero-value read (function 03) or write
 * (function 16).
 * Contract checked: the poll returns the image of the map's block
 * (IO_MB_IMAGE_HDR + 2 in_count bytes, table 4, the map's slave and
 * start, the registers as the reply's bytes) or one of IO_PORT_TIMEOUT /
 * EIO / EPROTO / ESLOW, with the port closed after EIO and ESLOW and a
 * message after any failure; a successful image decodes (io_mb_decode)
 * to 0 or -1; the zero-value read gives finite values or a failure code,
 * the write 0 or a failure code.  Built and run by io/fuzz/run-all.sh.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include <modbus/modbus.h>

#include "io_mbmap.h"
#include "io_port.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int
failure_code(long r)
{
    return r == IO_PORT_TIMEOUT || r == IO_PORT_EIO || r == IO_PORT_EPROTO || r == IO_PORT_ESLOW;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static io_mb_map m;
    static int ready;
    uint8_t img[IO_MB_IMAGE_MAX];
    io_port p;
    io_stamp rx;
    modbus_t *ctx;
    int sv[2], tcp, op;
    size_t off = 0;
    long r;
    if (size < 2)
        return 0;
    if (!ready) {
        io_mb_map_default(&m);
        ready = 1;
    }
    tcp = !(data[0] & 1);
    op = data[1] % 3;
    data += 2;
    size -= 2;
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) < 0)
        abort();
    while (off < size) {
        ssize_t w = write(sv[1], data + off, size - off);
        if (w <= 0)
            break; /* more than the socket holds: the rest is not sent */
        off += (size_t)w;
    }
    shutdown(sv[1], SHUT_WR);
    ctx = tcp ? modbus_new_tcp("127.0.0.1", 1502) : modbus_new_rtu("/dev/null", 115200, 'N', 8, 1);
    if (!ctx)
        abort();
    modbus_set_slave(ctx, m.slave);
    modbus_set_socket(ctx, sv[0]);
    io_port_init(&p, tcp ? &io_port_mbtcp_ops : &io_port_mbrtu_ops, tcp ? "127.0.0.1:1502" : "rtu",
                 115200);
    p.h = ctx;
    p.fd = sv[0];
    p.up = 1;
    p.map = &m;
    p.reply_ms = 200;
    if (op == 0) {
        r = io_port_read(&p, img, sizeof img, 200, &rx);
        if (r > 0) {
            io_mb_values v;
            if (r != (long)(IO_MB_IMAGE_HDR + 2u * m.in_count) || img[0] != 4 || img[1] != m.slave ||
                (img[2] << 8 | img[3]) != m.in_start || (img[4] << 8 | img[5]) != m.in_count)
                abort();
            /* the registers: the reply's bytes after the MBAP header or the
             * slave, the function code and the byte count */
            if (size < (tcp ? 9u : 3u) + 2u * m.in_count ||
                memcmp(img + IO_MB_IMAGE_HDR, data + (tcp ? 9 : 3), 2u * m.in_count) != 0)
                abort();
            if (io_mb_decode(&m, img, (size_t)r, &v) < -1 || io_mb_decode(&m, img, (size_t)r, &v) > 0)
                abort();
        } else if (!failure_code(r) || (r != IO_PORT_TIMEOUT && p.last_error[0] == '\0') ||
                   ((r == IO_PORT_EIO || r == IO_PORT_ESLOW) && p.up)) {
            abort();
        }
    } else if (op == 1) {
        double z[3] = {0.0, 0.0, 0.0};
        int st = io_mb_read_zero(&p, z);
        if (st == 0 && (!isfinite(z[0]) || !isfinite(z[1]) || !isfinite(z[2])))
            abort();
        if (st != 0 && st != IO_PORT_EIO && st != IO_PORT_EPROTO && st != IO_PORT_EDOWN)
            abort();
    } else {
        static const double z[3] = {-12.5, 0.01, -0.02};
        int st = io_mb_write_zero(&p, z);
        if (st != 0 && st != IO_PORT_EIO && st != IO_PORT_EPROTO && st != IO_PORT_EDOWN)
            abort();
    }
    io_port_close(&p);
    if (p.h) { /* not up any more, yet still holding the context */
        modbus_close(p.h);
        modbus_free(p.h);
    }
    close(sv[1]);
    return 0;
}
