/*
 * fuzz_mbmap.c - libFuzzer harness for the Modbus register maps and the
 * decoding of their register replies (io/io_mbmap.c): io_mb_map_set /
 * io_mb_map_finish on "key = value" lines, then io_mb_decode on an
 * input-block image.  Input: one mode byte; when bit 1 is set, map lines
 * up to the first NUL (else the default map); the rest is the registers
 * (bit 0 set: the harness writes the image header for the map's block,
 * as io_mb_image does after a poll) or the whole image (bit 0 clear).
 * Contract checked: set and finish return 0 or -1 with a message; a
 * finished map has a block of 1..125 registers that holds every present
 * input field, and each field's text (io_mb_field_text) sets the same
 * field again; decode returns 0 or -1 and on 0 gives az in [0, 360),
 * |el| <= 90, range >= 0, every value finite, a time tag's ns < 1e9 and
 * sod < 86401.  Built and run by io/fuzz/run-all.sh.
 */
#define _POSIX_C_SOURCE 200809L /* strnlen */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_mbmap.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void
msg_ok(const char *err, size_t n)
{
    if (memchr(err, '\0', n) == NULL || err[0] == '\0')
        abort();
}

/* the map's lines from text: "key = value", '#' comments; 0 or -1 */
static int
load_map(io_mb_map *m, char *text)
{
    char err[256], *line = text, *next;
    io_mb_map_clear(m);
    for (; line; line = next) {
        char *eq, *k, *v, *e;
        if ((next = strchr(line, '\n')))
            *next++ = '\0';
        if (line[0] == '#' || !(eq = strchr(line, '=')))
            continue;
        *eq = '\0';
        for (k = line; *k == ' '; k++)
            ;
        for (e = eq; e > k && e[-1] == ' '; e--)
            e[-1] = '\0';
        for (v = eq + 1; *v == ' '; v++)
            ;
        memset(err, 'x', sizeof err);
        if (io_mb_map_set(m, k, v, err, sizeof err) < 0) {
            msg_ok(err, sizeof err);
            return -1;
        }
    }
    memset(err, 'x', sizeof err);
    if (io_mb_map_finish(m, err, sizeof err) < 0) {
        msg_ok(err, sizeof err);
        return -1;
    }
    return 0;
}

static void
check_map(const io_mb_map *m)
{
    int k;
    if (m->in_count < 1 || m->in_count > IO_MB_MAX_BLOCK ||
        (unsigned)m->in_start + m->in_count > 65536u)
        abort();
    for (k = 0; k < IO_MB_NFIELDS; k++) {
        const io_mb_field *f = &m->f[k];
        char text[128], err[256];
        io_mb_map again;
        if (!f->present)
            continue;
        if (f->words != 1 && f->words != 2 && f->words != 4)
            abort();
        if (!f->holding && (f->addr < m->in_start ||
                            (unsigned)f->addr + (unsigned)f->words > (unsigned)m->in_start + m->in_count))
            abort();
        if (!isfinite(f->mul) || !isfinite(f->div) || f->div == 0.0)
            abort();
        io_mb_field_text(f, text, sizeof text);
        io_mb_map_clear(&again);
        if (io_mb_map_set(&again, io_mb_field_names[k], text, err, sizeof err) < 0) {
            fprintf(stderr, "%s = %s: refused: %s\n", io_mb_field_names[k], text, err);
            abort();
        }
        if (memcmp(&again.f[k], f, sizeof *f) != 0) {
            fprintf(stderr, "%s = %s: not the same field again\n", io_mb_field_names[k], text);
            abort();
        }
    }
}

static void
check_values(const io_mb_values *v)
{
    if (v->have_angles && !(v->az_deg >= 0.0 && v->az_deg < 360.0 && fabs(v->el_deg) <= 90.0))
        abort();
    if (v->have_range && !(v->range_m >= 0.0 && isfinite(v->range_m))) {
        fprintf(stderr, "range %g accepted\n", v->range_m);
        abort();
    }
    if (!isfinite(v->az_rate_deg_s) || !isfinite(v->el_rate_deg_s) || !isfinite(v->range_rate_m_s)) {
        fprintf(stderr, "rates %g %g %g accepted\n", v->az_rate_deg_s, v->el_rate_deg_s,
                v->range_rate_m_s);
        abort();
    }
    if (v->have_time && (v->ns >= 1000000000u || v->sod > 86400u || v->doy < 1 || v->doy > 366))
        abort();
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static io_mb_map m;
    uint8_t img[IO_MB_IMAGE_MAX];
    io_mb_values v;
    size_t n;
    int mode;
    if (size < 1)
        return 0;
    mode = data[0];
    data++;
    size--;
    if (mode & 2) {
        size_t len = strnlen((const char *)data, size);
        char *text = malloc(len + 1);
        if (!text)
            return 0;
        memcpy(text, data, len);
        text[len] = '\0';
        if (load_map(&m, text) < 0) {
            free(text);
            return 0;
        }
        free(text);
        data += len + (len < size);
        size -= len + (len < size);
    } else {
        io_mb_map_default(&m);
    }
    check_map(&m);
    if (mode & 1) {
        uint16_t regs[IO_MB_MAX_BLOCK] = {0};
        size_t i;
        for (i = 0; i < m.in_count && 2 * i + 1 < size; i++)
            regs[i] = (uint16_t)(data[2 * i] << 8 | data[2 * i + 1]);
        if (io_mb_image(img, sizeof img, 4, m.slave, m.in_start, m.in_count, regs) < 0)
            abort();
        n = IO_MB_IMAGE_HDR + 2u * m.in_count;
    } else {
        n = size < sizeof img ? size : sizeof img;
        memcpy(img, data, n);
    }
    memset(&v, 0, sizeof v);
    switch (io_mb_decode(&m, img, n, &v)) {
    case 0:
        check_values(&v);
        break;
    case -1:
        break;
    default:
        abort();
    }
    return 0;
}
