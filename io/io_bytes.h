/*
 * io_bytes.h - explicit big-endian field readers and writers.  Wire
 * formats are read byte by byte, never by memcpy of a struct: the layout
 * of a C struct (padding, byte order) is not a wire format.
 */
#ifndef SELFCAL_IO_BYTES_H
#define SELFCAL_IO_BYTES_H

#include <stdint.h>

static inline uint16_t
io_get_u16(const uint8_t *p)
{
    return (uint16_t)((unsigned)p[0] << 8 | p[1]);
}

static inline uint32_t
io_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static inline uint64_t
io_get_u64(const uint8_t *p)
{
    return (uint64_t)io_get_u32(p) << 32 | io_get_u32(p + 4);
}

/* two's complement without implementation-defined conversions */
static inline int32_t
io_get_i32(const uint8_t *p)
{
    uint32_t u = io_get_u32(p);
    return u < 0x80000000u ? (int32_t)u : (int32_t)(u - 0x80000000u) - INT32_MAX - 1;
}

static inline int64_t
io_get_i64(const uint8_t *p)
{
    uint64_t u = io_get_u64(p);
    return u < 0x8000000000000000u ? (int64_t)u
                                   : (int64_t)(u - 0x8000000000000000u) - INT64_MAX - 1;
}

static inline void
io_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v >> 8);
    p[1] = (uint8_t)v;
}

static inline void
io_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

static inline void
io_put_u64(uint8_t *p, uint64_t v)
{
    io_put_u32(p, (uint32_t)(v >> 32));
    io_put_u32(p + 4, (uint32_t)v);
}

static inline void
io_put_i32(uint8_t *p, int32_t v)
{
    io_put_u32(p, (uint32_t)v);
}

static inline void
io_put_i64(uint8_t *p, int64_t v)
{
    io_put_u64(p, (uint64_t)v);
}

#endif
