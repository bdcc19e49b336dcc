/*
 * io_met.c - meteorological sensor input: NMEA 0183 MDA lines and a
 * three-register Modbus map (io_met.h).
 */
#include "io_met.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_bytes.h"
#include "io_err.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

#define INHG_HPA 33.8638866667    /* 1 inch of mercury (0 deg C), hPa */
#define MDA_FIELDS 20

const char *const io_met_field_names[3] = {"pressure", "temperature", "humidity"};

int
io_met_check(const io_met_values *v, char *err, size_t n)
{
    if (!(v->p_hpa >= 100.0 && v->p_hpa <= 1200.0))
        return io_fail(err, n, "pressure %g hPa outside 100..1200", v->p_hpa);
    if (!(v->t_c >= -90.0 && v->t_c <= 60.0))
        return io_fail(err, n, "temperature %g C outside -90..60", v->t_c);
    if (!(v->rh_percent >= 0.0 && v->rh_percent <= 100.0))
        return io_fail(err, n, "humidity %g %% outside 0..100", v->rh_percent);
    return 0;
}

void
io_met_line_init(io_met_line *l)
{
    memset(l, 0, sizeof *l);
}

int
io_met_line_feed(io_met_line *l, uint8_t byte, const char **line)
{
    if (byte == '\r' || byte == '\n') {
        int was = l->dropping;
        size_t len = l->n;
        l->dropping = 0;
        l->n = 0;
        if (was)
            return -1;
        if (len == 0)
            return 0;
        l->buf[len] = '\0';
        *line = l->buf;
        return 1;
    }
    if (l->dropping)
        return 0;
    if (byte == 0 || l->n + 1 >= sizeof l->buf) {
        l->dropping = 1;
        l->n = 0;
        return 0;
    }
    l->buf[l->n++] = (char)byte;
    return 0;
}

static int
hexval(int c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}

/* a decimal field into *x: 1 present, 0 empty, -1 malformed */
static int
field_num(const char *s, size_t len, double *x)
{
    char buf[32];
    if (len == 0)
        return 0;
    if (len >= sizeof buf)
        return -1;
    memcpy(buf, s, len);
    buf[len] = '\0';
    return sc_parse_decimal_all(buf, x) == SC_OK ? 1 : -1;
}

int
io_met_parse_nmea(const char *line, io_met_values *v, char *err, size_t n)
{
    const char *star, *p, *f[MDA_FIELDS + 1];
    size_t len[MDA_FIELDS + 1], body;
    unsigned sum = 0;
    int hi, lo, nf = 0, r;
    double inhg = NAN, bar = NAN, t = NAN, rh = NAN;
    if (line[0] != '$')
        return io_fail(err, n, "not an NMEA sentence (no '$')");
    star = strchr(line, '*');
    if (!star)
        return io_fail(err, n, "no checksum");
    hi = hexval((unsigned char)star[1]);
    lo = hi < 0 ? -1 : hexval((unsigned char)star[2]);
    if (hi < 0 || lo < 0 || star[3] != '\0')
        return io_fail(err, n, "malformed checksum field");
    for (p = line + 1; p < star; p++) {
        if ((unsigned char)*p < 0x20 || (unsigned char)*p > 0x7e)
            return io_fail(err, n, "non-printable character");
        sum ^= (unsigned char)*p;
    }
    if (sum != (unsigned)(hi * 16 + lo))
        return io_fail(err, n, "checksum %02X, sentence sums to %02X", (unsigned)(hi * 16 + lo),
                       sum);
    body = (size_t)(star - line - 1);
    if (body < 5 || !isupper((unsigned char)line[1]) || !isupper((unsigned char)line[2]))
        return io_fail(err, n, "malformed address field");
    if (strncmp(line + 3, "MDA", 3) || (line[6] != ',' && line + 6 != star))
        return 0;   /* another sentence, checksum good: not ours */
    /* the fields after the address */
    p = line + 7;
    while (p <= star && nf <= MDA_FIELDS) {
        const char *e = p;
        while (e < star && *e != ',')
            e++;
        f[nf] = p;
        len[nf++] = (size_t)(e - p);
        p = e + 1;
    }
    if (nf < 9)
        return io_fail(err, n, "MDA with %d fields, at least 9 needed", nf);
    if (nf > MDA_FIELDS)
        return io_fail(err, n, "MDA with more than %d fields", MDA_FIELDS);
#define UNIT_IS(i, c) (len[i] == 1 && f[i][0] == (c))
    if ((r = field_num(f[0], len[0], &inhg)) < 0 || (r > 0 && !UNIT_IS(1, 'I')))
        return io_fail(err, n, "MDA pressure (inches of mercury) malformed");
    if ((r = field_num(f[2], len[2], &bar)) < 0 || (r > 0 && !UNIT_IS(3, 'B')))
        return io_fail(err, n, "MDA pressure (bar) malformed");
    if ((r = field_num(f[4], len[4], &t)) <= 0 || !UNIT_IS(5, 'C'))
        return io_fail(err, n, "MDA air temperature %s", r == 0 ? "missing" : "malformed");
    if ((r = field_num(f[8], len[8], &rh)) <= 0)
        return io_fail(err, n, "MDA relative humidity %s", r == 0 ? "missing" : "malformed");
#undef UNIT_IS
    if (isnan(bar) && isnan(inhg))
        return io_fail(err, n, "MDA without a pressure");
    v->p_hpa = !isnan(bar) ? bar * 1000.0 : inhg * INHG_HPA;
    v->t_c = t;
    v->rh_percent = rh;
    return io_met_check(v, err, n) < 0 ? -1 : 1;
}

void
io_met_map_default(io_met_map *m)
{
    memset(m, 0, sizeof *m);
    io_mb_field_parse(&m->f[0], "input 0 u16 hi-first 0.1", NULL, 0);
    io_mb_field_parse(&m->f[1], "input 1 s16 hi-first 0.01", NULL, 0);
    io_mb_field_parse(&m->f[2], "input 2 u16 hi-first 0.1", NULL, 0);
    io_mb_map_clear(&m->poll);
    m->poll.slave = 1;
    io_met_map_finish(m, NULL, 0);
}

int
io_met_map_set(io_met_map *m, const char *key, const char *value, char *err, size_t n)
{
    int i;
    char *end;
    long s;
    for (i = 0; i < 3; i++)
        if (!strcmp(key, io_met_field_names[i])) {
            io_mb_field g;
            if (io_mb_field_parse(&g, value, err, n) < 0)
                return -1;
            if (g.holding)
                return io_fail(err, n, "%s: input registers only", key);
            m->f[i] = g;
            return 0;
        }
    if (!strcmp(key, "slave")) {
        s = strtol(value, &end, 10);
        if (end == value || *end || s < 1 || s > 247)
            return io_fail(err, n, "slave '%s': expected 1..247", value);
        m->poll.slave = (int)s;
        return 0;
    }
    return io_fail(err, n, "unknown meteorology register key '%s'", key);
}

int
io_met_map_finish(io_met_map *m, char *err, size_t n)
{
    unsigned lo = 65536, hi = 0;
    int i, j;
    for (i = 0; i < 3; i++) {
        const io_mb_field *a = &m->f[i];
        if (!a->present)
            return io_fail(err, n, "%s not mapped", io_met_field_names[i]);
        for (j = 0; j < i; j++) {
            const io_mb_field *b = &m->f[j];
            if (a->addr < b->addr + b->words && b->addr < a->addr + a->words)
                return io_fail(err, n, "%s overlaps %s", io_met_field_names[i],
                               io_met_field_names[j]);
        }
        if (a->addr < lo) lo = a->addr;
        if ((unsigned)a->addr + (unsigned)a->words > hi) hi = a->addr + (unsigned)a->words;
    }
    if (hi - lo > IO_MB_MAX_BLOCK)
        return io_fail(err, n, "the fields span %u registers, more than one read (%d)", hi - lo,
                       IO_MB_MAX_BLOCK);
    m->poll.in_start = (uint16_t)lo;
    m->poll.in_count = (uint16_t)(hi - lo);
    return 0;
}

int
io_met_decode(const io_met_map *m, const uint8_t *img, size_t len, io_met_values *v, char *err,
              size_t n)
{
    uint16_t regs[IO_MB_MAX_BLOCK], base, count;
    double x[3];
    size_t i;
    if (len < IO_MB_IMAGE_HDR || img[0] != 4)
        return io_fail(err, n, "not an input-register image");
    base = io_get_u16(img + 2);
    count = io_get_u16(img + 4);
    if (count > IO_MB_MAX_BLOCK || len != IO_MB_IMAGE_HDR + 2u * count ||
        base > m->poll.in_start ||
        (unsigned)base + count < (unsigned)m->poll.in_start + m->poll.in_count)
        return io_fail(err, n, "the reply does not cover registers %u..%u", m->poll.in_start,
                       (unsigned)m->poll.in_start + m->poll.in_count - 1u);
    for (i = 0; i < count; i++)
        regs[i] = io_get_u16(img + IO_MB_IMAGE_HDR + 2 * i);
    for (i = 0; i < 3; i++)
        x[i] = io_mb_value(&m->f[i], io_mb_get_raw(&m->f[i], regs, base));
    v->p_hpa = x[0];
    v->t_c = x[1];
    v->rh_percent = x[2];
    return io_met_check(v, err, n);
}
