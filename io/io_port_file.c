/*
 * io_port_file.c - the replay port: a capture file read record by record,
 * each read returning the record's bytes with its recorded receive time
 * (p->last_port, p->last_type say which unit and kind).  Records of
 * every port come through one file port; the pipeline dispatches them by
 * port id exactly as the daemon does for live ports.
 */
#include <stdlib.h>
#include <string.h>

#include "io_capture.h"
#include "io_port.h"

static int
file_open(io_port *p)
{
    io_capture_reader *r = malloc(sizeof *r);
    if (!r) {
        io_port_set_error(p, "%s: out of memory", p->path);
        return -1;
    }
    if (io_capture_open(r, p->path, p->last_error, sizeof p->last_error) < 0) {
        free(r);
        return -1;
    }
    p->h = r;
    return 0;
}

static void
file_close(io_port *p)
{
    if (p->h) {
        io_capture_close_reader(p->h);
        free(p->h);
    }
    p->h = NULL;
}

static long
file_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    io_cap_record rec;
    int st;
    (void)timeout_ms;
    for (;;) {
        st = io_capture_next(p->h, &rec, p->last_error, sizeof p->last_error);
        if (st == 0)
            return IO_PORT_EOF;
        if (st < 0)
            return IO_PORT_EPROTO;
        if (rec.len > 0 && rec.len <= n && rec.type != IO_REC_NOTE && rec.type != IO_REC_TX)
            break;
    }
    memcpy(buf, rec.data, rec.len);
    *rx = rec.rx;
    p->last_port = rec.port;
    p->last_type = rec.type;
    return (long)rec.len;
}

static int
file_fd(const io_port *p)
{
    (void)p;
    return -1;
}

const io_port_ops io_port_file_ops = {"file", IO_REC_RX, file_open, file_close, file_read, NULL,
                                      file_fd};
