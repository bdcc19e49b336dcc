/*
 * io_capture.c - capture writer and reader (io_capture.h).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "io_err.h"
#include "io_bytes.h"
#include "io_capture.h"
#include "io_crc.h"

#define FORMAT_LINE "# selfcal-capture 1"


int
io_capture_header(const io_config *c, char *buf, size_t n)
{
    char when[32];
    time_t now = time(NULL);
    struct tm tm;
    int len, k;
    gmtime_r(&now, &tm);
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    len = snprintf(buf, n,
                   FORMAT_LINE " (docs/wire-protocols.md)\n"
                   "# site: %s\n"
                   "# created_utc: %s\n"
                   "# units: %d\n"
                   "# config_digest: fnv1a64:%016" PRIx64 "\n",
                   c->site[0] ? c->site : "-", when, c->n_units, io_config_digest(c));
    if (len < 0)
        return len;
    k = io_config_text(c, "# config: ", (size_t)len < n ? buf + len : NULL,
                       (size_t)len < n ? n - (size_t)len : 0);
    len += k;
    k = snprintf((size_t)len < n ? buf + len : NULL, (size_t)len < n ? n - (size_t)len : 0,
                 "# end\n");
    return len + k;
}

static int
write_all(int fd, const uint8_t *p, size_t n)
{
    while (n > 0) {
        ssize_t k = write(fd, p, n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            return -1;
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

int
io_capture_create(io_capture_writer *w, const char *path, const io_config *c, char *err,
                  size_t n)
{
    int len = io_capture_header(c, NULL, 0);
    char *hdr;
    memset(w, 0, sizeof *w);
    w->fd = -1;
    if (len <= 0 || len > IO_CAP_MAX_HEADER)
        return io_fail(err, n, "%s: configuration too large for a capture header", path);
    if (!(hdr = malloc((size_t)len + 1)))
        return io_fail(err, n, "%s: out of memory", path);
    io_capture_header(c, hdr, (size_t)len + 1);
    w->fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0640);
    if (w->fd < 0 || write_all(w->fd, (const uint8_t *)hdr, (size_t)len) < 0) {
        int e = errno;
        free(hdr);
        if (w->fd >= 0)
            close(w->fd);
        w->fd = -1;
        return io_fail(err, n, "%s: %s", path, strerror(e));
    }
    free(hdr);
    w->bytes = (unsigned long long)len;
    return 0;
}

int
io_capture_write(io_capture_writer *w, int type, int port, const io_stamp *rx,
                 const uint8_t *data, size_t n)
{
    uint8_t *b = w->buf;
    size_t len = IO_CAP_REC_HDR + n + 4;
    if (w->fd < 0 || n > IO_CAP_MAX_DATA || type < 1 || type > 255 || port < 0 || port > 255) {
        w->errno_saved = EINVAL;
        return -1;
    }
    b[0] = IO_CAP_MAGIC0;
    b[1] = IO_CAP_MAGIC1;
    b[2] = (uint8_t)type;
    b[3] = (uint8_t)port;
    io_put_i64(b + 4, rx->sec);
    io_put_u32(b + 12, (uint32_t)rx->nsec);
    io_put_u32(b + 16, (uint32_t)n);
    if (n)
        memcpy(b + IO_CAP_REC_HDR, data, n);
    io_put_u32(b + IO_CAP_REC_HDR + n, io_crc32(b, IO_CAP_REC_HDR + n));
    if (write_all(w->fd, b, len) < 0) {
        w->failed = 1;
        w->errno_saved = errno;
        return -1;
    }
    w->records++;
    w->bytes += len;
    return 0;
}

int
io_capture_sync(io_capture_writer *w)
{
    return w->fd >= 0 ? fdatasync(w->fd) : -1;
}

int
io_capture_close(io_capture_writer *w)
{
    int r = 0;
    if (w->fd >= 0)
        r = close(w->fd);
    w->fd = -1;
    return r;
}

/* ------------------------------------------------------------------------ */
/* reader */

static int
read_line(FILE *f, char *buf, size_t cap, size_t *len)
{
    size_t k = 0;
    int ch;
    while ((ch = getc(f)) != EOF) {
        if (k + 1 >= cap)
            return -2;
        buf[k++] = (char)ch;
        if (ch == '\n')
            break;
    }
    buf[k] = '\0';
    *len = k;
    return k == 0 ? -1 : 0;
}

static int
header_line(io_capture_reader *r, const char *line, int lineno, char *err, size_t n)
{
    char e2[300];
    const char *v;
    if (line[0] != '#')
        return io_fail(err, n, "%s:%d: header line does not start with '#'", r->name, lineno);
    if (!strncmp(line, "# config: ", 10)) {
        if (io_config_line(&r->cfg, line + 10, e2, sizeof e2) < 0)
            return io_fail(err, n, "%s:%d: %s", r->name, lineno, e2);
    } else if (!strncmp(line, "# config_digest: ", 17)) {
        v = line + 17;
        if (strncmp(v, "fnv1a64:", 8) || sscanf(v + 8, "%" SCNx64, &r->digest) != 1)
            return io_fail(err, n, "%s:%d: bad config_digest", r->name, lineno);
    }
    return 0;
}

static int
read_header(io_capture_reader *r, char *err, size_t n)
{
    char line[1100], e2[300];
    size_t len, total = 0;
    int lineno = 0, st;
    for (;;) {
        st = read_line(r->f, line, sizeof line, &len);
        lineno++;
        if (st == -2)
            return io_fail(err, n, "%s:%d: header line too long", r->name, lineno);
        if (st < 0 || line[len - 1] != '\n')
            return io_fail(err, n, "%s:%d: header ends without '# end'", r->name, lineno);
        total += len;
        if (total > IO_CAP_MAX_HEADER)
            return io_fail(err, n, "%s:%d: header larger than %d bytes", r->name, lineno,
                        IO_CAP_MAX_HEADER);
        line[--len] = '\0';
        if (lineno == 1 && strncmp(line, FORMAT_LINE, strlen(FORMAT_LINE)))
            return io_fail(err, n, "%s:1: not a selfcal capture (expected '" FORMAT_LINE "')",
                        r->name);
        if (!strcmp(line, "# end"))
            break;
        if (header_line(r, line, lineno, err, n) < 0)
            return -1;
    }
    r->header_lines = lineno;
    r->offset = (long long)total;
    if (io_config_finish(&r->cfg, e2, sizeof e2) < 0)
        return io_fail(err, n, "%s: header configuration: %s", r->name, e2);
    if (io_config_digest(&r->cfg) != r->digest)
        return io_fail(err, n, "%s: configuration digest %016" PRIx64 " does not match the "
                    "header's configuration (%016" PRIx64 ")", r->name, r->digest,
                    io_config_digest(&r->cfg));
    return 0;
}

int
io_capture_open_stream(io_capture_reader *r, FILE *f, const char *name, char *err, size_t n)
{
    memset(r, 0, sizeof *r);
    r->f = f;
    snprintf(r->name, sizeof r->name, "%s", name);
    io_config_init(&r->cfg);
    return read_header(r, err, n);
}

int
io_capture_open(io_capture_reader *r, const char *path, char *err, size_t n)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        memset(r, 0, sizeof *r);
        return io_fail(err, n, "%s: %s", path, strerror(errno));
    }
    if (io_capture_open_stream(r, f, path, err, n) < 0) {
        fclose(f);
        r->f = NULL;
        return -1;
    }
    r->own = 1;
    return 0;
}

void
io_capture_close_reader(io_capture_reader *r)
{
    if (r->f && r->own)
        fclose(r->f);
    r->f = NULL;
}

/* the rest of the file is zeros (given k already-read bytes p[0..k)) */
static int
zero_tail(FILE *f, const uint8_t *p, size_t k)
{
    size_t i;
    int ch;
    for (i = 0; i < k; i++)
        if (p[i])
            return 0;
    while ((ch = getc(f)) != EOF)
        if (ch)
            return 0;
    return 1;
}

static int
torn(io_capture_reader *r)
{
    r->torn = 1;
    r->torn_offset = r->offset;
    return 0;
}

int
io_capture_next(io_capture_reader *r, io_cap_record *rec, char *err, size_t n)
{
    uint8_t h[IO_CAP_REC_HDR];
    size_t k, len;
    uint32_t crc;
    if (!r->f || r->torn)
        return 0;
    k = fread(h, 1, sizeof h, r->f);
    if (k == 0)
        return 0;
    if (k < sizeof h)
        return torn(r);
    len = io_get_u32(h + 16);
    if (h[0] != IO_CAP_MAGIC0 || h[1] != IO_CAP_MAGIC1 || len > IO_CAP_MAX_DATA ||
        io_get_u32(h + 12) >= 1000000000u) {
        if (zero_tail(r->f, h, k))
            return torn(r);
        return io_fail(err, n, "%s: byte %lld (record %lu): bad record header", r->name,
                    r->offset, r->records + 1);
    }
    if (fread(r->data, 1, len + 4, r->f) < len + 4)
        return torn(r);
    crc = io_crc32_update(io_crc32(h, sizeof h), r->data, len);
    if (crc != io_get_u32(r->data + len)) {
        int ch = getc(r->f);
        if (ch == EOF)
            return torn(r);
        return io_fail(err, n, "%s: byte %lld (record %lu): CRC mismatch with data after it",
                    r->name, r->offset, r->records + 1);
    }
    rec->type = h[2];
    rec->port = h[3];
    rec->rx.sec = io_get_i64(h + 4);
    rec->rx.nsec = (int32_t)io_get_u32(h + 12);
    rec->data = r->data;
    rec->len = len;
    rec->offset = r->offset;
    r->offset += (long long)(IO_CAP_REC_HDR + len + 4);
    r->records++;
    return 1;
}
