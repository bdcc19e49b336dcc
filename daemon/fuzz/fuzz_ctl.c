/*
 * fuzz_ctl.c - libFuzzer harness for the control protocol
 * (daemon/scd_ctl.c).  The request line parser (run_command) is static:
 * the smallest public entry that takes a client's bytes is the socket
 * itself, so the harness runs the control socket as selfcald does
 * (scd_ctl_init on a socket in a private temporary directory, the state,
 * fusion, write-back and pass modules initialised on an empty state) and
 * per input connects a client, sends the bytes, half-closes, and drives
 * scd_ctl_pollfds / poll / scd_ctl_handle until the daemon drops the
 * client.  Contract checked: the daemon drops every client (no
 * connection leaks, the loop never blocks); a client that sent a request
 * line (a newline, or a full 127-byte buffer) gets exactly one reply,
 * non-empty and ending in a newline, a JSON object ("{" ... "}" and
 * newlines) when the line
 * is "COMMAND json"; a request with a NUL byte gets the NUL refusal; a
 * client that sent no line gets no reply.  Built and run by
 * daemon/fuzz/run.sh.
 */
#define _GNU_SOURCE /* mkdtemp */
#include <errno.h>
#include <poll.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <syslog.h>
#include <unistd.h>

#include "scd_conf.h"
#include "scd_ctl.h"
#include "scd_fuse.h"
#include "scd_log.h"
#include "scd_pass.h"
#include "scd_state.h"
#include "scd_writeback.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define REQ_MAX 127   /* scd_ctl's client buffer, less its NUL */

static scd_config C;
static char dir[64] = "/tmp/selfcal-fuzz-ctl.XXXXXX";

static void
cleanup(void)
{
    char p[160];
    scd_ctl_fini();
    scd_state_fini();
    snprintf(p, sizeof p, "%s/%s", dir, SCD_STATE_LOCK_FILE);
    unlink(p);
    rmdir(dir);
}

static void
setup(void)
{
    char err[512];
    if (!mkdtemp(dir))
        abort();
    scd_log_init(LOG_CRIT, 0);
    scd_conf_defaults(&C);
    C.lat_deg = 40.0;
    C.lon_deg = 116.0;
    C.h_m = 50.0;
    snprintf(C.state_dir, sizeof C.state_dir, "%s", dir);
    snprintf(C.control_socket, sizeof C.control_socket, "%s/control.sock", dir);
    if (scd_state_init(C.state_dir, err, sizeof err) < 0 || scd_fuse_init(&C) < 0 ||
        scd_writeback_init(&C) < 0 || scd_pass_init(&C) < 0 || scd_ctl_init(&C) < 0) {
        fprintf(stderr, "fuzz_ctl: set-up failed: %s\n", err);
        abort();
    }
    atexit(cleanup);
}

/* a client: connect, send, half-close; the daemon's loop until it drops
 * the client (the client reads EOF); the reply in out (NUL-terminated) */
static size_t
exchange(const uint8_t *data, size_t size, char *out, size_t cap)
{
    struct sockaddr_un a;
    struct pollfd fds[1 + 64];
    size_t got = 0, off = 0;
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0), rounds = 0;
    if (fd < 0)
        abort();
    memset(&a, 0, sizeof a);
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof a.sun_path, "%s", C.control_socket);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) < 0)
        abort();
    while (off < size) {
        ssize_t w = send(fd, data + off, size - off, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w <= 0)
            break; /* the daemon has answered and dropped us, or its buffer is full */
        off += (size_t)w;
    }
    shutdown(fd, SHUT_WR);
    for (;;) {
        struct pollfd me = {fd, POLLIN, 0};
        int n = scd_ctl_pollfds(fds, (int)(sizeof fds / sizeof fds[0]));
        if (poll(fds, (nfds_t)n, 0) < 0 && errno != EINTR)
            abort();
        scd_ctl_handle(fds, n);
        while (poll(&me, 1, 0) > 0) {
            ssize_t r = recv(fd, out + got, cap - 1 - got, MSG_DONTWAIT);
            if (r == 0 || (r < 0 && errno != EAGAIN && errno != EINTR)) {
                close(fd);
                out[got] = '\0';
                return got;
            }
            if (r < 0)
                break;
            got += (size_t)r;
            if (got >= cap - 1)
                abort(); /* a reply longer than any the commands make */
        }
        if (++rounds > 1000) {
            fprintf(stderr, "fuzz_ctl: the daemon kept the client for 1000 rounds\n");
            abort();
        }
    }
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char out[1 << 16];
    static int ready;
    size_t n, first = size < REQ_MAX ? size : REQ_MAX;
    const uint8_t *nl = memchr(data, '\n', first), *nul = memchr(data, '\0', first);
    char line[REQ_MAX + 1], cmd[32], opt[16];
    if (!ready) {
        setup();
        ready = 1;
    }
    n = exchange(data, size, out, sizeof out);
    if (nul) {
        /* the NUL check comes first, over the first read (every byte
         * sent, up to the buffer's 127) */
        if (strcmp(out, "error: malformed request: NUL byte\n") != 0)
            abort();
        return 0;
    }
    if (!nl && size < REQ_MAX) {
        if (n != 0)
            abort(); /* no request line: dropped without a reply */
        return 0;
    }
    if (n == 0 || out[n - 1] != '\n' || memchr(out, '\0', n))
        abort();
    memcpy(line, data, first);
    line[first] = '\0';
    line[strcspn(line, "\r\n")] = '\0';
    if (sscanf(line, "%31s %15s", cmd, opt) == 2 && !strcmp(opt, "json")) {
        size_t e = n;
        while (e > 0 && (out[e - 1] == '\n' || out[e - 1] == ' '))
            e--;
        if (out[0] != '{' || e < 2 || out[e - 1] != '}') {
            fprintf(stderr, "fuzz_ctl: not a JSON reply (%zu bytes): %.300s ... %s\n", n, out,
                    out + (n > 40 ? n - 40 : 0));
            abort();
        }
    }
    return 0;
}
