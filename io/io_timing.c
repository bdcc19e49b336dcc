/*
 * io_timing.c - NMEA ZDA timing-unit driver (io_timing.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_timing.h"
#include "selfcal/status.h"

void
io_timing_defaults(io_timing_config *c)
{
    c->latency_s = 0.0;
    c->timeout_s = 3.0;
    c->max_offset_s = 0.01;
    c->jump_s = 0.5;
}

void
io_timing_init(io_timing *t, const io_timing_config *c, const sc_leap_table *lt)
{
    memset(t, 0, sizeof *t);
    if (c)
        t->c = *c;
    else
        io_timing_defaults(&t->c);
    io_tagger_init(&t->tg, lt, 0);
}

static int
hexval(int ch)
{
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    return -1;
}

/* "$..*CS" (CR LF stripped): 0 if the checksum is right */
static int
check_sum(const char *s, size_t len)
{
    unsigned x = 0;
    size_t i;
    int h, l;
    if (len < 4 || s[len - 3] != '*')
        return -1;
    for (i = 1; i < len - 3; i++)
        x ^= (unsigned char)s[i];
    h = hexval((unsigned char)s[len - 2]);
    l = hexval((unsigned char)s[len - 1]);
    return h < 0 || l < 0 || (unsigned)(h * 16 + l) != x ? -1 : 0;
}

/* digits-only field of exactly n characters */
static int
num(const char *s, int n, int *v)
{
    int i, x = 0;
    for (i = 0; i < n; i++) {
        if (s[i] < '0' || s[i] > '9')
            return -1;
        x = 10 * x + (s[i] - '0');
    }
    *v = x;
    return 0;
}

/* ZDA fields -> UTC civil time */
static int
parse_zda(const char *s, sc_civil *c)
{
    char f[6][16];
    const char *p = s + 7; /* after "$xxZDA," */
    int k = 0, h, mi, se;
    size_t len;
    memset(f, 0, sizeof f);
    while (k < 6) {
        const char *e = strpbrk(p, ",*");
        if (!e || (size_t)(e - p) >= sizeof f[0])
            return -1;
        memcpy(f[k], p, (size_t)(e - p));
        k++;
        if (*e == '*')
            break;
        p = e + 1;
    }
    if (k < 4)
        return -1;
    len = strlen(f[0]);
    if (len < 6 || num(f[0], 2, &h) || num(f[0] + 2, 2, &mi) || num(f[0] + 4, 2, &se) ||
        (len > 6 && f[0][6] != '.') || strlen(f[1]) != 2 || strlen(f[2]) != 2 ||
        strlen(f[3]) != 4 || num(f[1], 2, &c->day) || num(f[2], 2, &c->month) ||
        num(f[3], 4, &c->year))
        return -1;
    c->hour = h;
    c->minute = mi;
    c->second = se + (len > 7 ? atof(f[0] + 6) : 0.0);
    return 0;
}

static void
add_offset(io_timing *t, double off, const io_stamp *rx)
{
    t->jumped = t->have && fabs(off - t->offset_s) > t->c.jump_s;
    if (t->jumped) {
        t->st.jumps++;
        t->nh = 0; /* the old offsets describe another clock */
        t->hpos = 0;
    }
    t->offset_s = off;
    t->hist[t->hpos] = off;
    t->hpos = (t->hpos + 1) % IO_TIMING_HIST;
    if (t->nh < IO_TIMING_HIST)
        t->nh++;
    t->have = 1;
    t->last_rx = *rx;
    t->st.messages++;
}

static void
sentence(io_timing *t, const io_stamp *rx)
{
    sc_civil c;
    sc_epoch tz, th;
    size_t len = t->len;
    t->st.sentences++;
    while (len > 0 && (t->line[len - 1] == '\r' || t->line[len - 1] == '\n'))
        len--;
    t->line[len] = '\0';
    if (check_sum(t->line, len) < 0) {
        t->st.bad_checksum++;
        return;
    }
    if (len < 7 || strncmp(t->line + 3, "ZDA,", 4)) {
        t->st.not_zda++;
        return;
    }
    if (parse_zda(t->line, &c) < 0 || sc_time_from_utc(t->tg.lt, &c, &tz) < 0 ||
        io_tag_host(&t->tg, rx, t->c.latency_s, &th) < 0) {
        t->st.bad_fields++;
        return;
    }
    add_offset(t, sc_time_diff(th, tz), rx);
}

void
io_timing_feed(io_timing *t, const uint8_t *p, size_t n, const io_stamp *rx)
{
    size_t i;
    for (i = 0; i < n; i++) {
        char ch = (char)p[i];
        if (ch == '$') {
            if (t->in_sentence)
                t->st.too_long++; /* a sentence cut short: counted once */
            t->in_sentence = 1;
            t->len = 0;
        }
        if (!t->in_sentence)
            continue;
        if (t->len >= IO_NMEA_MAX) {
            t->st.too_long++;
            t->in_sentence = 0;
            continue;
        }
        t->line[t->len++] = ch;
        if (ch == '\n') {
            t->in_sentence = 0;
            sentence(t, rx);
        }
    }
}

static int
cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

unsigned
io_timing_status(const io_timing *t, const io_stamp *now, double *offset_s)
{
    double h[IO_TIMING_HIST], med = 0.0, age;
    unsigned fl = 0;
    if (t->nh > 0) {
        /* entries 0..nh-1 are valid (filled from 0 after start or a jump) */
        memcpy(h, t->hist, sizeof h);
        qsort(h, (size_t)t->nh, sizeof h[0], cmp_double);
        med = t->nh % 2 ? h[t->nh / 2] : 0.5 * (h[t->nh / 2 - 1] + h[t->nh / 2]);
    }
    if (offset_s)
        *offset_s = med;
    if (!t->have)
        return IO_TS_NEVER | IO_TS_LOST;
    age = (double)(now->sec - t->last_rx.sec) + 1e-9 * (double)(now->nsec - t->last_rx.nsec);
    if (age > t->c.timeout_s || age < -t->c.timeout_s)
        fl |= IO_TS_LOST;
    if (fabs(med) > t->c.max_offset_s)
        fl |= IO_TS_OFFSET;
    if (t->jumped)
        fl |= IO_TS_JUMPED;
    return fl;
}

int
io_zda_format(char *buf, size_t n, int year, int month, int day, int hour, int minute, int sec,
              int centis)
{
    unsigned x = 0;
    int len, i;
    len = snprintf(buf, n, "$GPZDA,%02d%02d%02d.%02d,%02d,%02d,%04d,00,00*", hour, minute, sec,
                   centis, day, month, year);
    if (len < 0 || (size_t)len + 5 > n)
        return -1;
    for (i = 1; i < len - 1; i++)
        x ^= (unsigned char)buf[i];
    return len + snprintf(buf + len, n - (size_t)len, "%02X\r\n", x);
}
