/*
 * io_mbmap.c - configurable Modbus register maps (io_mbmap.h).
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_err.h"
#include "io_bytes.h"
#include "io_frames.h"
#include "io_mbmap.h"

const char *const io_mb_field_names[IO_MB_NFIELDS] = {
    "az", "el", "range", "az_rate", "el_rate", "range_rate", "doy", "sod", "subsec",
    "status", "target", "counter", "zero_range", "zero_az", "zero_el",
    "pm_ca", "pm_npae", "pm_tn", "pm_te", "pm_tf", "pm_rs", "pm_acec", "pm_aces"};


void
io_mb_map_clear(io_mb_map *m)
{
    memset(m, 0, sizeof *m);
    m->slave = 1;
    m->mode_shift = 0;
    m->mode_bits = 3;
    m->lock_bit = 3;
    m->time_bit = 4;
    m->rate_bit = 5;
    m->valid_bit = 6;
}

void
io_mb_map_default(io_mb_map *m)
{
    static const char *const lines[][2] = {
        {"counter", "input 0 u16 hi-first 1"},
        {"status", "input 1 u16 hi-first 1"},
        {"target", "input 2 u16 hi-first 1"},
        {"doy", "input 3 u16 hi-first 1"},
        {"sod", "input 4 u32 hi-first 1"},
        {"subsec", "input 6 u32 hi-first 1e-9"},
        {"az", "input 8 s64 hi-first 1e-12"},
        {"el", "input 12 s64 hi-first 1e-12"},
        {"range", "input 16 s64 hi-first 1e-6"},
        {"az_rate", "input 20 s32 hi-first 1e-6"},
        {"el_rate", "input 22 s32 hi-first 1e-6"},
        {"range_rate", "input 24 s32 hi-first 1e-4"},
        {"zero_range", "holding 0 s64 hi-first 1e-6"},
        {"zero_az", "holding 4 s64 hi-first 1e-12"},
        {"zero_el", "holding 8 s64 hi-first 1e-12"}};
    size_t i;
    io_mb_map_clear(m);
    for (i = 0; i < sizeof lines / sizeof lines[0]; i++)
        io_mb_map_set(m, lines[i][0], lines[i][1], NULL, 0);
    io_mb_map_finish(m, NULL, 0);
}

/* a scale: exact division when its inverse is an integer */
static void
set_scale(io_mb_field *f, double s)
{
    double inv = 1.0 / fabs(s), r = floor(inv + 0.5);
    if (fabs(s) < 1.0 && r <= 9007199254740992.0 && fabs(inv - r) <= 1e-9 * r) {
        f->mul = s < 0 ? -1.0 : 1.0;
        f->div = r;
    } else {
        f->mul = s;
        f->div = 1.0;
    }
}

int
io_mb_field_parse(io_mb_field *f, const char *v, char *err, size_t n)
{
    char table[16], type[8], order[16], extra[2];
    unsigned long addr;
    double s;
    io_mb_field g;
    memset(&g, 0, sizeof g);
    if (sscanf(v, "%15s %lu %7s %15s %lf %1s", table, &addr, type, order, &s, extra) != 5)
        return io_fail(err, n, "expected 'TABLE ADDR TYPE ORDER SCALE', got '%s'", v);
    if (!strcmp(table, "input"))
        g.holding = 0;
    else if (!strcmp(table, "holding"))
        g.holding = 1;
    else
        return io_fail(err, n, "table '%s': expected input or holding", table);
    if (addr > 65535)
        return io_fail(err, n, "address %lu outside 0..65535", addr);
    g.addr = (uint16_t)addr;
    if ((type[0] != 'u' && type[0] != 's') ||
        (strcmp(type + 1, "16") && strcmp(type + 1, "32") && strcmp(type + 1, "64")))
        return io_fail(err, n, "type '%s': expected u16 s16 u32 s32 u64 s64", type);
    g.is_signed = type[0] == 's';
    g.words = atoi(type + 1) / 16;
    if (!strcmp(order, "hi-first"))
        g.lo_first = 0;
    else if (!strcmp(order, "lo-first"))
        g.lo_first = 1;
    else
        return io_fail(err, n, "word order '%s': expected hi-first or lo-first", order);
    if (!isfinite(s) || s == 0.0)
        return io_fail(err, n, "scale %g: expected a finite non-zero number", s);
    if (g.addr + g.words > 65536)
        return io_fail(err, n, "field runs past register 65535");
    set_scale(&g, s);
    g.present = 1;
    *f = g;
    return 0;
}

static int
parse_bit(int *dst, const char *v, int max, char *err, size_t n)
{
    char *end;
    long x;
    errno = 0;
    x = strtol(v, &end, 10);
    while (*end && isspace((unsigned char)*end))
        end++;
    if (end == v || *end || errno || x < 0 || x > max)
        return io_fail(err, n, "'%s': expected an integer 0..%d", v, max);
    *dst = (int)x;
    return 0;
}

int
io_mb_map_set(io_mb_map *m, const char *key, const char *value, char *err, size_t n)
{
    int i;
    for (i = 0; i < IO_MB_NFIELDS; i++)
        if (!strcmp(key, io_mb_field_names[i]))
            return io_mb_field_parse(&m->f[i], value, err, n);
    if (!strcmp(key, "slave")) {
        if (parse_bit(&m->slave, value, 247, err, n) < 0)
            return -1;
        return m->slave < 1 ? io_fail(err, n, "slave 0 is the broadcast address") : 0;
    }
    if (!strcmp(key, "status.mode_shift")) return parse_bit(&m->mode_shift, value, 15, err, n);
    if (!strcmp(key, "status.mode_bits")) return parse_bit(&m->mode_bits, value, 3, err, n);
    if (!strcmp(key, "status.lock_bit")) return parse_bit(&m->lock_bit, value, 15, err, n);
    if (!strcmp(key, "status.time_valid_bit")) return parse_bit(&m->time_bit, value, 15, err, n);
    if (!strcmp(key, "status.rate_valid_bit")) return parse_bit(&m->rate_bit, value, 15, err, n);
    if (!strcmp(key, "status.data_valid_bit")) return parse_bit(&m->valid_bit, value, 15, err, n);
    return io_fail(err, n, "unknown register-map key '%s'", key);
}

static int
overlap(const io_mb_field *a, const io_mb_field *b)
{
    return a->holding == b->holding && a->addr < b->addr + b->words && b->addr < a->addr + a->words;
}

int
io_mb_map_finish(io_mb_map *m, char *err, size_t n)
{
    int i, j;
    unsigned lo = 65536, hi = 0;
    const io_mb_field *f = m->f;
    if (f[IO_MB_AZ].present != f[IO_MB_EL].present)
        return io_fail(err, n, "az and el must both be mapped, or neither");
    if (!f[IO_MB_AZ].present && !f[IO_MB_RANGE].present)
        return io_fail(err, n, "no measurement mapped (az/el or range)");
    if (f[IO_MB_SOD].present != f[IO_MB_DOY].present || (f[IO_MB_SUBSEC].present && !f[IO_MB_SOD].present))
        return io_fail(err, n, "time tag: doy and sod both, subsec only with them");
    for (i = 0; i < IO_MB_NFIELDS; i++) {
        if (!f[i].present)
            continue;
        if ((i >= IO_MB_FIRST_ZERO) != f[i].holding)
            return io_fail(err, n, "%s must be in %s registers", io_mb_field_names[i],
                        i >= IO_MB_FIRST_ZERO ? "holding" : "input");
        if ((i == IO_MB_STATUS || i == IO_MB_TARGET || i == IO_MB_COUNTER || i == IO_MB_DOY) &&
            (f[i].mul != 1.0 || f[i].div != 1.0))
            return io_fail(err, n, "%s takes scale 1", io_mb_field_names[i]);
        for (j = 0; j < i; j++)
            if (f[j].present && overlap(&f[i], &f[j]))
                return io_fail(err, n, "%s overlaps %s", io_mb_field_names[i], io_mb_field_names[j]);
        if (!f[i].holding) {
            if (f[i].addr < lo) lo = f[i].addr;
            if ((unsigned)f[i].addr + (unsigned)f[i].words > hi) hi = f[i].addr + (unsigned)f[i].words;
        }
    }
    if (hi - lo > IO_MB_MAX_BLOCK)
        return io_fail(err, n, "input fields span %u registers, more than one read (%d)", hi - lo,
                    IO_MB_MAX_BLOCK);
    if (m->mode_shift + m->mode_bits > 16)
        return io_fail(err, n, "status mode field beyond bit 15");
    m->in_start = (uint16_t)lo;
    m->in_count = (uint16_t)(hi - lo);
    return 0;
}

void
io_mb_field_text(const io_mb_field *f, char *buf, size_t n)
{
    double s = f->mul / f->div;
    char num[32];
    int prec;
    for (prec = 15; prec <= 17; prec++) { /* shortest that reads back */
        snprintf(num, sizeof num, "%.*g", prec, s);
        if (strtod(num, NULL) == s)
            break;
    }
    snprintf(buf, n, "%s %u %c%d %s %s", f->holding ? "holding" : "input", (unsigned)f->addr,
             f->is_signed ? 's' : 'u', 16 * f->words, f->lo_first ? "lo-first" : "hi-first", num);
}

int64_t
io_mb_get_raw(const io_mb_field *f, const uint16_t *regs, uint16_t base)
{
    uint64_t u = 0;
    int i, bits = 16 * f->words;
    for (i = 0; i < f->words; i++) {
        int k = f->lo_first ? f->words - 1 - i : i;
        u = u << 16 | regs[f->addr - base + k];
    }
    if (f->is_signed && bits < 64 && (u >> (bits - 1)) & 1u)
        return (int64_t)(u - ((uint64_t)1 << bits)) ;
    if (f->is_signed && bits == 64)
        return u < 0x8000000000000000u ? (int64_t)u : (int64_t)(u - 0x8000000000000000u) - INT64_MAX - 1;
    return (int64_t)u;
}

void
io_mb_put_raw(const io_mb_field *f, int64_t raw, uint16_t *regs, uint16_t base)
{
    uint64_t u = (uint64_t)raw;
    int i;
    for (i = f->words - 1; i >= 0; i--) {
        int k = f->lo_first ? f->words - 1 - i : i;
        regs[f->addr - base + k] = (uint16_t)(u & 0xFFFFu);
        u >>= 16;
    }
}

double
io_mb_value(const io_mb_field *f, int64_t raw)
{
    return f->div != 1.0 ? (double)raw * f->mul / f->div : (double)raw * f->mul;
}

int
io_mb_raw(const io_mb_field *f, double value, int64_t *raw)
{
    double r = f->div != 1.0 ? value * f->div / f->mul : value / f->mul;
    double lim = ldexp(1.0, 16 * f->words - (f->is_signed ? 1 : 0));
    r = floor(r + 0.5);
    if (!isfinite(r) || r >= lim || r < (f->is_signed ? -lim : 0.0) || fabs(r) >= 9.2e18)
        return -1;
    *raw = (int64_t)r;
    return 0;
}

int
io_mb_image(uint8_t *b, size_t cap, int table, int slave, uint16_t start, uint16_t count,
            const uint16_t *regs)
{
    size_t i, len = IO_MB_IMAGE_HDR + 2u * count;
    if (count > IO_MB_MAX_BLOCK || cap < len)
        return -1;
    b[0] = (uint8_t)table;
    b[1] = (uint8_t)slave;
    io_put_u16(b + 2, start);
    io_put_u16(b + 4, count);
    for (i = 0; i < count; i++)
        io_put_u16(b + IO_MB_IMAGE_HDR + 2 * i, regs[i]);
    return (int)len;
}

static uint16_t
map_status(const io_mb_map *m, uint16_t s)
{
    unsigned mode = (s >> m->mode_shift) & ((1u << m->mode_bits) - 1u);
    uint16_t o = (uint16_t)(mode & IO_ST_MODE_MASK);
    if (s >> m->lock_bit & 1u) o |= IO_ST_LOCK;
    if (s >> m->time_bit & 1u) o |= IO_ST_TIME_VALID;
    if (s >> m->rate_bit & 1u) o |= IO_ST_RATE_VALID;
    if (s >> m->valid_bit & 1u) o |= IO_ST_DATA_VALID;
    return o;
}

static int
decode_time(const io_mb_map *m, const uint16_t *r, uint16_t base, io_mb_values *v)
{
    const io_mb_field *f = m->f;
    double sod, whole, frac_ns;
    int64_t ns;
    v->doy = (unsigned)io_mb_get_raw(&f[IO_MB_DOY], r, base);
    sod = io_mb_value(&f[IO_MB_SOD], io_mb_get_raw(&f[IO_MB_SOD], r, base));
    if (!(sod >= 0.0 && sod < 86401.0) || v->doy > 366)
        return -1;
    whole = floor(sod);
    frac_ns = floor((sod - whole) * 1e9 + 0.5);
    ns = (int64_t)frac_ns;
    if (f[IO_MB_SUBSEC].present) {
        double ss = io_mb_value(&f[IO_MB_SUBSEC], io_mb_get_raw(&f[IO_MB_SUBSEC], r, base));
        if (!(ss >= 0.0 && ss < 1.0))
            return -1;
        ns += (int64_t)floor(ss * 1e9 + 0.5);
    }
    if (ns >= 1000000000) {
        ns -= 1000000000;
        whole += 1.0;
    }
    if (whole > 86400.0)
        return -1;
    v->sod = (uint32_t)whole;
    v->ns = (uint32_t)ns;
    v->have_time = v->doy > 0;
    return 0;
}

int
io_mb_decode(const io_mb_map *m, const uint8_t *img, size_t n, io_mb_values *out)
{
    uint16_t regs[IO_MB_MAX_BLOCK], base, count;
    const io_mb_field *f = m->f;
    io_mb_values v;
    size_t i;
    if (n < IO_MB_IMAGE_HDR || img[0] != 4)
        return -1;
    base = io_get_u16(img + 2);
    count = io_get_u16(img + 4);
    if (count > IO_MB_MAX_BLOCK || n != IO_MB_IMAGE_HDR + 2u * count || base > m->in_start ||
        (unsigned)base + count < (unsigned)m->in_start + m->in_count)
        return -1;
    for (i = 0; i < count; i++)
        regs[i] = io_get_u16(img + IO_MB_IMAGE_HDR + 2 * i);
    memset(&v, 0, sizeof v);
    if (f[IO_MB_AZ].present) {
        v.have_angles = 1;
        v.az_deg = io_mb_value(&f[IO_MB_AZ], io_mb_get_raw(&f[IO_MB_AZ], regs, base));
        v.el_deg = io_mb_value(&f[IO_MB_EL], io_mb_get_raw(&f[IO_MB_EL], regs, base));
        if (!(v.az_deg >= 0.0 && v.az_deg < 360.0 && fabs(v.el_deg) <= 90.0))
            return -1;
    }
    if (f[IO_MB_RANGE].present) {
        v.have_range = 1;
        v.range_m = io_mb_value(&f[IO_MB_RANGE], io_mb_get_raw(&f[IO_MB_RANGE], regs, base));
        /* the observation readers' bound (docs/obs-format.md): a range
         * beyond 1e9 m, or one a huge map scale made infinite, is a scaling
         * error, not a measurement */
        if (!(v.range_m >= 0.0 && v.range_m <= IO_MB_RANGE_MAX_M))
            return -1;
    }
    if (f[IO_MB_AZ_RATE].present)
        v.az_rate_deg_s = io_mb_value(&f[IO_MB_AZ_RATE], io_mb_get_raw(&f[IO_MB_AZ_RATE], regs, base));
    if (f[IO_MB_EL_RATE].present)
        v.el_rate_deg_s = io_mb_value(&f[IO_MB_EL_RATE], io_mb_get_raw(&f[IO_MB_EL_RATE], regs, base));
    if (f[IO_MB_RANGE_RATE].present)
        v.range_rate_m_s = io_mb_value(&f[IO_MB_RANGE_RATE], io_mb_get_raw(&f[IO_MB_RANGE_RATE], regs, base));
    if (!isfinite(v.az_rate_deg_s) || !isfinite(v.el_rate_deg_s) || !isfinite(v.range_rate_m_s))
        return -1;   /* a scale large enough to overflow the field's raw values */
    v.status = f[IO_MB_STATUS].present
                   ? map_status(m, (uint16_t)io_mb_get_raw(&f[IO_MB_STATUS], regs, base))
                   : (uint16_t)(IO_ST_DATA_VALID | IO_ST_LOCK | IO_MODE_AUTOTRACK);
    v.have_rates = (v.status & IO_ST_RATE_VALID) != 0;
    if (f[IO_MB_TARGET].present)
        v.target = (unsigned)io_mb_get_raw(&f[IO_MB_TARGET], regs, base);
    if (f[IO_MB_COUNTER].present)
        v.counter = (unsigned)io_mb_get_raw(&f[IO_MB_COUNTER], regs, base);
    if (f[IO_MB_DOY].present && decode_time(m, regs, base, &v) < 0)
        return -1;
    if (!v.have_time)
        v.status &= (uint16_t)~IO_ST_TIME_VALID;
    *out = v;
    return 0;
}
