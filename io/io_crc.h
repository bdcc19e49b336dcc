/*
 * io_crc.h - the two checksums of the unit I/O: CRC-16/CCITT-FALSE on the
 * wire frames, CRC-32 (IEEE 802.3, as zlib) on capture records.
 *
 *   CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, not reflected, no final
 *                       xor; check value ("123456789") 0x29B1.
 *   CRC-32:             poly 0x04C11DB7 reflected (0xEDB88320), init and
 *                       final xor 0xFFFFFFFF; check value 0xCBF43926.
 * Table-driven (one lookup per byte): the lexer runs at tens of millions
 * of bytes per second.
 */
#ifndef SELFCAL_IO_CRC_H
#define SELFCAL_IO_CRC_H

#include <stddef.h>
#include <stdint.h>

#define IO_CRC16_INIT 0xFFFFu

/* io_crc16_update - continue a CRC-16/CCITT-FALSE over p[0..n) (start
 * with IO_CRC16_INIT; the running value is the CRC, no final step) */
uint16_t io_crc16_update(uint16_t crc, const uint8_t *p, size_t n);
uint16_t io_crc16(const uint8_t *p, size_t n);

/* io_crc32_update - continue a CRC-32 over p[0..n): start with 0, pass
 * the previous return value to continue (the xors are inside) */
uint32_t io_crc32_update(uint32_t crc, const uint8_t *p, size_t n);
uint32_t io_crc32(const uint8_t *p, size_t n);

#endif
