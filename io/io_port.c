/*
 * io_port.c - the port wrapper (open when due, close on failure, backoff)
 * and the POSIX fd port: ttys and ptys through termios, TCP sockets.
 */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <netdb.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "io_frames.h"
#include "io_port.h"
#include "io_capture.h"

int64_t
io_port_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

void
io_port_set_error(io_port *p, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->last_error, sizeof p->last_error, fmt, ap);
    va_end(ap);
}

void
io_port_init(io_port *p, const io_port_ops *ops, const char *path, int baud)
{
    memset(p, 0, sizeof *p);
    p->ops = ops;
    snprintf(p->path, sizeof p->path, "%s", path ? path : "");
    p->baud = baud > 0 ? baud : 115200;
    p->fd = -1;
    p->backoff_min_ms = 250;
    p->backoff_max_ms = 30000;
    p->backoff_ms = p->backoff_min_ms;
    p->now_ms = io_port_now_ms;
    p->last_port = p->last_type = -1;
}

/* a pty, directly or through a symbolic link (a udev-style name, or the
 * emulator's --link): libserialport cannot open ptys (io_port.h).  The
 * link is resolved once, here; the port is reopened by its own name, so a
 * link that comes back pointing at another pty is followed. */
static int
is_pty_path(const char *path)
{
    char real[PATH_MAX];
    if (!strncmp(path, "/dev/pts/", 9))
        return 1;
    return realpath(path, real) && !strncmp(real, "/dev/pts/", 9);
}

/* a serial path that does not exist yet (the unit not up at start-up, a
 * udev link not made yet): whether it is a pty or a serial line is known
 * only once it exists, so the first open that finds it decides, and the
 * port keeps those operations from then on */
static int
auto_open(io_port *p)
{
    char real[PATH_MAX];
    if (!realpath(p->path, real)) {
        p->last_errno = errno;
        io_port_set_error(p, "%s: no such port: %s", p->path, strerror(errno));
        return -1;
    }
    p->ops = is_pty_path(p->path) ? &io_port_fd_ops : &io_port_sp_ops;
    return p->ops->open(p);
}

static void
auto_close(io_port *p)
{
    (void)p;
}

static long
auto_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    (void)p, (void)buf, (void)n, (void)timeout_ms;
    *rx = io_stamp_now();
    return IO_PORT_EIO;
}

static int
auto_fd(const io_port *p)
{
    (void)p;
    return -1;
}

static const io_port_ops io_port_auto_ops = {"serial (type found at open)", IO_REC_RX, auto_open,
                                             auto_close, auto_read, NULL, auto_fd};

const io_port_ops *
io_port_for(const io_unit_config *u)
{
    char real[PATH_MAX];
    switch (u->protocol) {
    case IO_PROTO_MODBUS_TCP: return &io_port_mbtcp_ops;
    case IO_PROTO_MODBUS_RTU: return &io_port_mbrtu_ops;
    default:
        if (!strncmp(u->port, "tcp:", 4) || !strncmp(u->port, "fd:", 3) ||
            is_pty_path(u->port))
            return &io_port_fd_ops;
        if (u->port[0] == '/' && !realpath(u->port, real))
            return &io_port_auto_ops;
        return &io_port_sp_ops;
    }
}

int
io_port_open(io_port *p)
{
    int64_t now;
    if (p->up)
        return 0;
    now = p->now_ms();
    if (now < p->next_open_ms)
        return IO_PORT_EDOWN;
    if (p->ops->open(p) == 0) {
        p->up = 1;
        p->st.opens++;
        p->backoff_ms = p->backoff_min_ms;
        return 0;
    }
    p->st.open_failures++;
    p->next_open_ms = now + p->backoff_ms;
    p->backoff_ms = p->backoff_ms * 2 > p->backoff_max_ms ? p->backoff_max_ms : p->backoff_ms * 2;
    return IO_PORT_EIO;
}

void
io_port_close(io_port *p)
{
    if (p->up)
        p->ops->close(p);
    p->up = 0;
}

/* a failed port: closed now, first retry after the minimum backoff */
static void
lost(io_port *p)
{
    p->st.errors++;
    io_port_close(p);
    p->next_open_ms = p->now_ms() + p->backoff_min_ms;
    p->backoff_ms = 2 * p->backoff_min_ms > p->backoff_max_ms ? p->backoff_max_ms
                                                              : 2 * p->backoff_min_ms;
}

/* a reply too slow: closed now (what is still on its way goes with the
 * connection), reopened after a wait that doubles while the unit stays
 * slow (a successful open does not reset it; a reply in time does) */
static void
slowed(io_port *p)
{
    int b = p->slow_backoff_ms ? 2 * p->slow_backoff_ms : p->backoff_min_ms;
    p->st.slow++;
    io_port_close(p);
    p->slow_backoff_ms = b > p->backoff_max_ms ? p->backoff_max_ms : b;
    p->next_open_ms = p->now_ms() + p->slow_backoff_ms;
}

long
io_port_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    long r;
    int st = io_port_open(p);
    if (st < 0)
        return st;
    r = p->ops->read(p, buf, n, timeout_ms, rx);
    p->st.reads++;
    if (r > 0)
        p->st.bytes += (unsigned long)r;
    else if (r == IO_PORT_TIMEOUT)
        p->st.timeouts++;
    else if (r == IO_PORT_EPROTO)
        p->st.exceptions++;
    else if (r == IO_PORT_EIO)
        lost(p);
    else if (r == IO_PORT_ESLOW)
        slowed(p);
    if (r > 0)
        p->slow_backoff_ms = 0;
    return r;
}

long
io_port_write(io_port *p, const uint8_t *buf, size_t n, int timeout_ms)
{
    long r;
    int st = io_port_open(p);
    if (st < 0)
        return st;
    if (!p->ops->write)
        return IO_PORT_EPROTO;
    r = p->ops->write(p, buf, n, timeout_ms);
    if (r > 0)
        p->st.writes++;
    if (r == IO_PORT_EIO)
        lost(p);
    return r;
}

int
io_port_retry_in_ms(const io_port *p)
{
    int64_t d;
    if (p->up)
        return 0;
    d = p->next_open_ms - p->now_ms();
    return d > 0 ? (int)d : 0;
}

/* ------------------------------------------------------------------------ */
/* fd port */

static speed_t
baud_code(int baud)
{
    switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return B115200;
    }
}

static int
tty_raw(io_port *p, int fd)
{
    struct termios t;
    if (tcgetattr(fd, &t) < 0)
        return -1;
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, baud_code(p->baud));
    cfsetospeed(&t, baud_code(p->baud));
    return tcsetattr(fd, TCSANOW, &t);
}

static int
tcp_connect(io_port *p, const char *hostport)
{
    char host[IO_PATH_MAX];
    const char *colon = strrchr(hostport, ':');
    struct addrinfo hints, *res, *ai;
    int fd = -1, e;
    if (!colon || colon == hostport || (size_t)(colon - hostport) >= sizeof host) {
        io_port_set_error(p, "%s: expected tcp:HOST:PORT", p->path);
        return -1;
    }
    memcpy(host, hostport, (size_t)(colon - hostport));
    host[colon - hostport] = '\0';
    memset(&hints, 0, sizeof hints);
    hints.ai_socktype = SOCK_STREAM;
    if ((e = getaddrinfo(host, colon + 1, &hints, &res)) != 0) {
        io_port_set_error(p, "%s: %s", p->path, gai_strerror(e));
        return -1;
    }
    for (ai = res; ai; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
        if (fd >= 0 && connect(fd, ai->ai_addr, ai->ai_addrlen) == 0)
            break;
        p->last_errno = errno;
        if (fd >= 0)
            close(fd);
        fd = -1;
    }
    freeaddrinfo(res);
    if (fd < 0)
        io_port_set_error(p, "%s: %s", p->path, strerror(p->last_errno));
    else
        fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    return fd;
}

static int
fd_open(io_port *p)
{
    int fd;
    if (!strncmp(p->path, "fd:", 3))
        return p->fd >= 0 ? 0 : -1; /* adopted: cannot be reopened */
    if (!strncmp(p->path, "tcp:", 4)) {
        if ((fd = tcp_connect(p, p->path + 4)) < 0)
            return -1;
    } else {
        fd = open(p->path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0 || (isatty(fd) && tty_raw(p, fd) < 0)) {
            p->last_errno = errno;
            io_port_set_error(p, "%s: %s", p->path, strerror(errno));
            if (fd >= 0)
                close(fd);
            return -1;
        }
    }
    p->fd = fd;
    return 0;
}

static void
fd_close(io_port *p)
{
    if (p->fd >= 0)
        close(p->fd);
    p->fd = -1;
}

static long
fd_read(io_port *p, uint8_t *buf, size_t n, int timeout_ms, io_stamp *rx)
{
    struct pollfd pfd;
    ssize_t k;
    int r;
    pfd.fd = p->fd;
    pfd.events = POLLIN;
    pfd.revents = 0;
    /* timeout 0 (the caller's poll said readable): the descriptor is
     * non-blocking, so read at once (one system call less per wake-up) */
    r = timeout_ms == 0 ? 1 : poll(&pfd, 1, timeout_ms);
    *rx = io_stamp_now(); /* right after the wake: the stamp of these bytes */
    if (r == 0 || (r < 0 && errno == EINTR))
        return IO_PORT_TIMEOUT;
    if (r < 0) {
        p->last_errno = errno;
        io_port_set_error(p, "%s: poll: %s", p->path, strerror(errno));
        return IO_PORT_EIO;
    }
    k = read(p->fd, buf, n);
    if (k > 0)
        return (long)k;
    if (k < 0 && (errno == EAGAIN || errno == EINTR))
        return IO_PORT_TIMEOUT;
    p->last_errno = k < 0 ? errno : 0;
    io_port_set_error(p, "%s: %s", p->path, k < 0 ? strerror(errno) : "peer closed / hung up");
    return IO_PORT_EIO;
}

static long
fd_write(io_port *p, const uint8_t *buf, size_t n, int timeout_ms)
{
    size_t done = 0;
    while (done < n) {
        struct pollfd pfd;
        ssize_t k = write(p->fd, buf + done, n - done);
        if (k > 0) {
            done += (size_t)k;
            continue;
        }
        if (k < 0 && errno != EAGAIN && errno != EINTR) {
            p->last_errno = errno;
            io_port_set_error(p, "%s: write: %s", p->path, strerror(errno));
            return IO_PORT_EIO;
        }
        pfd.fd = p->fd;
        pfd.events = POLLOUT;
        if (poll(&pfd, 1, timeout_ms) == 0)
            return done > 0 ? (long)done : IO_PORT_TIMEOUT;
    }
    return (long)done;
}

static int
fd_fd(const io_port *p)
{
    return p->fd;
}

const io_port_ops io_port_fd_ops = {"fd", IO_REC_RX, fd_open, fd_close, fd_read, fd_write, fd_fd};

void
io_port_fd_adopt(io_port *p, int fd)
{
    io_port_init(p, &io_port_fd_ops, "fd:", 0);
    p->fd = fd;
    p->up = 1;
    p->st.opens = 1;
}

/* ------------------------------------------------------------------------ */
/* serial zero-value command */

static int64_t
to_wire(double v, double scale)
{
    double r = v * scale;
    return (int64_t)(r < 0 ? r - 0.5 : r + 0.5);
}

int
io_frames_write_zero(io_port *p, const double zero[3], uint16_t counter)
{
    io_frame f;
    uint8_t b[IO_FRAME_MAX];
    int len;
    long r;
    memset(&f, 0, sizeof f);
    if (!(zero[0] == zero[0] && zero[1] == zero[1] && zero[2] == zero[2]) ||
        zero[0] > 9e6 || zero[0] < -9e6 || zero[1] > 9e6 || zero[1] < -9e6 || zero[2] > 9e6 ||
        zero[2] < -9e6)
        return -10;
    f.type = IO_FT_ZERO_SET;
    f.counter = counter;
    f.v[0] = to_wire(zero[0], IO_UM_PER_M);
    f.v[1] = to_wire(zero[1], IO_PDEG_PER_DEG);
    f.v[2] = to_wire(zero[2], IO_PDEG_PER_DEG);
    len = io_frame_encode(&f, b, sizeof b);
    r = io_port_write(p, b, (size_t)len, 1000);
    return r == len ? 0 : (r < 0 ? (int)r : IO_PORT_EIO);
}
