/*
 * io_frames.c - wire frames and the byte-at-a-time lexer (io_frames.h,
 * docs/wire-protocols.md).  After gpsd's packet.c: a small state machine
 * that hunts for the sync word, trusts LEN only within bounds, checks the
 * CRC, and on any failure drops a single byte and re-lexes the rest.
 */
#include <string.h>

#include "io_bytes.h"
#include "io_crc.h"
#include "io_frames.h"

#define PDEG_360 360000000000000LL
#define PDEG_90 90000000000000LL
#define UM_MAX 100000000000000LL  /* 1e8 m: far beyond any radar */

enum { HUNT0, HUNT1, GETLEN, BODY };

int
io_frame_length(int type)
{
    switch (type) {
    case IO_FT_ANGLES: return IO_LEN_ANGLES;
    case IO_FT_RANGE: return IO_LEN_RANGE;
    case IO_FT_ZERO_SET:
    case IO_FT_ZERO_REPORT: return IO_LEN_ZERO;
    case IO_FT_ZERO_QUERY: return IO_LEN_QUERY;
    default: return 0;
    }
}

static void
put_payload(const io_frame *f, uint8_t *b)
{
    switch (f->type) {
    case IO_FT_ANGLES:
        io_put_i64(b + 20, f->v[0]);
        io_put_i64(b + 28, f->v[1]);
        io_put_i32(b + 36, f->rate[0]);
        io_put_i32(b + 40, f->rate[1]);
        break;
    case IO_FT_RANGE:
        io_put_i64(b + 20, f->v[0]);
        io_put_i32(b + 28, f->rate[0]);
        break;
    case IO_FT_ZERO_SET:
    case IO_FT_ZERO_REPORT:
        io_put_i64(b + 20, f->v[0]);
        io_put_i64(b + 28, f->v[1]);
        io_put_i64(b + 36, f->v[2]);
        break;
    default:
        break;
    }
}

int
io_frame_encode(const io_frame *f, uint8_t *b, size_t cap)
{
    int len = io_frame_length(f->type);
    if (len == 0 || cap < (size_t)len)
        return -1;
    memset(b, 0, (size_t)len);
    b[0] = IO_SYNC0;
    b[1] = IO_SYNC1;
    b[2] = (uint8_t)len;
    b[3] = f->type;
    io_put_u16(b + 4, f->counter);
    io_put_u16(b + 6, f->doy);
    io_put_u32(b + 8, f->sod);
    io_put_u32(b + 12, f->ns);
    io_put_u16(b + 16, f->status);
    b[18] = f->target;
    b[19] = f->unit;
    put_payload(f, b);
    io_put_u16(b + len - 2, io_crc16(b, (size_t)(len - 2)));
    return len;
}

static int
fields_ok(const io_frame *f)
{
    if (f->doy > 366 || f->sod > 86400 || f->ns >= 1000000000u)
        return 0;
    if (f->doy == 0 && (f->status & IO_ST_TIME_VALID))
        return 0;
    if (f->type == IO_FT_ANGLES)
        return f->v[0] >= 0 && f->v[0] < PDEG_360 && f->v[1] >= -PDEG_90 && f->v[1] <= PDEG_90;
    if (f->type == IO_FT_RANGE)
        return f->v[0] >= 0 && f->v[0] < UM_MAX;
    return 1;
}

int
io_frame_decode(const uint8_t *b, size_t n, io_frame *out)
{
    io_frame f;
    int len;
    if (n < IO_FRAME_MIN || n > IO_FRAME_MAX || b[2] != n)
        return IO_FR_BAD_LENGTH;
    if (io_get_u16(b + n - 2) != io_crc16(b, n - 2))
        return IO_FR_BAD_CRC;
    len = io_frame_length(b[3]);
    if (len == 0)
        return IO_FR_BAD_TYPE;
    if ((size_t)len != n)
        return IO_FR_BAD_LENGTH;
    memset(&f, 0, sizeof f);
    f.type = b[3];
    f.counter = io_get_u16(b + 4);
    f.doy = io_get_u16(b + 6);
    f.sod = io_get_u32(b + 8);
    f.ns = io_get_u32(b + 12);
    f.status = io_get_u16(b + 16);
    f.target = b[18];
    f.unit = b[19];
    if (f.type == IO_FT_ANGLES) {
        f.v[0] = io_get_i64(b + 20);
        f.v[1] = io_get_i64(b + 28);
        f.rate[0] = io_get_i32(b + 36);
        f.rate[1] = io_get_i32(b + 40);
    } else if (f.type == IO_FT_RANGE) {
        f.v[0] = io_get_i64(b + 20);
        f.rate[0] = io_get_i32(b + 28);
    } else if (f.type == IO_FT_ZERO_SET || f.type == IO_FT_ZERO_REPORT) {
        f.v[0] = io_get_i64(b + 20);
        f.v[1] = io_get_i64(b + 28);
        f.v[2] = io_get_i64(b + 36);
    }
    if (!fields_ok(&f))
        return IO_FR_BAD_FIELD;
    *out = f;
    return IO_FR_OK;
}

/* ------------------------------------------------------------------------ */
/* lexer */

void
io_lexer_init(io_lexer *lx, io_frame_cb cb, void *ctx)
{
    memset(lx, 0, sizeof *lx);
    lx->state = HUNT0;
    lx->cb = cb;
    lx->ctx = ctx;
}

static void step(io_lexer *lx, uint8_t b);

/* drop the candidate's first byte and re-lex the others: a frame that
 * began inside a damaged one is still found */
static void
rescan(io_lexer *lx, int crc_failure)
{
    uint8_t tmp[IO_FRAME_MAX];
    unsigned i, n = lx->have;
    memcpy(tmp, lx->buf, n);
    lx->st.garbage++;
    lx->state = HUNT0;
    lx->have = 0;
    if (crc_failure) {
        lx->suspect = n - 1;
        lx->failed_crc = 1;
    }
    for (i = 1; i < n; i++)
        step(lx, tmp[i]);
}

static void
finish(io_lexer *lx)
{
    io_frame f;
    int r = io_frame_decode(lx->buf, lx->have, &f);
    if (r == IO_FR_OK) {
        if (lx->start_suspect && lx->failed_crc) {
            /* the CRC failure was a frame cut short by this one */
            lx->st.bad_crc--;
            lx->st.truncated++;
            lx->failed_crc = 0;
        }
        lx->st.frames++;
        lx->state = HUNT0;
        lx->have = 0;
        if (lx->cb)
            lx->cb(lx->ctx, &f);
        return;
    }
    if (r == IO_FR_BAD_TYPE) {
        /* a well-formed frame of a type this build does not know */
        lx->st.bad_type++;
        lx->state = HUNT0;
        lx->have = 0;
        return;
    }
    if (r == IO_FR_BAD_CRC)
        lx->st.bad_crc++;
    else if (r == IO_FR_BAD_LENGTH)
        lx->st.bad_length++;
    else
        lx->st.bad_field++;
    rescan(lx, r == IO_FR_BAD_CRC);
}

static void
step(io_lexer *lx, uint8_t b)
{
    int in_suspect = lx->suspect > 0;
    if (in_suspect)
        lx->suspect--;
    else
        lx->failed_crc = lx->failed_crc && lx->state != HUNT0;
    switch (lx->state) {
    case HUNT0:
        if (b == IO_SYNC0) {
            lx->buf[0] = b;
            lx->have = 1;
            lx->state = HUNT1;
            lx->start_suspect = in_suspect;
        } else {
            lx->st.garbage++;
        }
        break;
    case HUNT1:
        if (b == IO_SYNC1) {
            lx->buf[1] = b;
            lx->have = 2;
            lx->state = GETLEN;
        } else if (b == IO_SYNC0) {
            lx->st.garbage++; /* EB EB 90: the second EB may start a frame */
            lx->start_suspect = in_suspect;
        } else {
            lx->st.garbage += 2;
            lx->state = HUNT0;
            lx->have = 0;
        }
        break;
    case GETLEN:
        lx->buf[2] = b;
        lx->have = 3;
        if (b < IO_FRAME_MIN || b > IO_FRAME_MAX) {
            if (b < IO_FRAME_MIN)
                lx->st.too_short++;
            else
                lx->st.too_long++;
            rescan(lx, 0);
        } else {
            lx->need = b;
            lx->state = BODY;
        }
        break;
    default:
        lx->buf[lx->have++] = b;
        if (lx->have == lx->need)
            finish(lx);
        break;
    }
}

void
io_lexer_push(io_lexer *lx, uint8_t b)
{
    lx->st.bytes++;
    step(lx, b);
}

void
io_lexer_feed(io_lexer *lx, const uint8_t *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        io_lexer_push(lx, p[i]);
}

void
io_lexer_flush(io_lexer *lx)
{
    if (lx->state == BODY || lx->state == GETLEN)
        lx->st.truncated++;
    else if (lx->state == HUNT1)
        lx->st.garbage++;
    lx->state = HUNT0;
    lx->have = 0;
    lx->suspect = 0;
    lx->failed_crc = 0;
}
