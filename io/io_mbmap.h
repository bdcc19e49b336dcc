/*
 * io_mbmap.h - a Modbus unit's register map, described by configuration:
 * which register holds which quantity, its width, signedness, word order
 * and scale.  Measurements, their latched time tag and status are input
 * registers (function 04), polled as one block; the zero values are
 * holding registers (functions 03 / 16).  docs/wire-protocols.md has the
 * default map (the emulator's) and the syntax.
 *
 * One line per field:   FIELD = TABLE ADDR TYPE ORDER SCALE
 *   TABLE  input | holding
 *   ADDR   0..65535, the first register of the field (protocol address)
 *   TYPE   u16 s16 u32 s32 u64 s64 (1, 2 or 4 registers)
 *   ORDER  hi-first | lo-first: which register holds the most significant
 *          word (inside a register the bytes are big-endian, by Modbus)
 *   SCALE  value = raw * SCALE in the field's unit; a negative scale flips
 *          the sign.  A scale whose inverse is an integer (1e-12, 0.001)
 *          is applied as a division by that integer, so decimal scales are
 *          exact: raw / 1e12 is the double nearest the decimal value.
 * Field units: az el zero_az zero_el and the angular pointing terms
 * pm_ca pm_npae pm_tn pm_te pm_tf pm_acec pm_aces deg; range zero_range m;
 * pm_rs dimensionless (1e-6 = 1 ppm); az_rate el_rate deg/s; range_rate
 * m/s; doy day; sod s; subsec s; status target counter raw (scale 1).
 * The zero and pointing fields are holding registers, the others input.
 * Other keys: slave = 1..247; status.mode_shift, status.mode_bits,
 * status.lock_bit, status.time_valid_bit, status.rate_valid_bit,
 * status.data_valid_bit (bit positions in the unit's status register,
 * mapped onto the frame's IO_ST_* bits).
 */
#ifndef SELFCAL_IO_MBMAP_H
#define SELFCAL_IO_MBMAP_H

/* the largest range io_mb_decode accepts, m (the observation readers' bound) */
#define IO_MB_RANGE_MAX_M 1e9

#include <stddef.h>
#include <stdint.h>

enum {
    IO_MB_AZ, IO_MB_EL, IO_MB_RANGE, IO_MB_AZ_RATE, IO_MB_EL_RATE, IO_MB_RANGE_RATE,
    IO_MB_DOY, IO_MB_SOD, IO_MB_SUBSEC, IO_MB_STATUS, IO_MB_TARGET, IO_MB_COUNTER,
    IO_MB_ZERO_RANGE, IO_MB_ZERO_AZ, IO_MB_ZERO_EL,
    /* the unit's pointing model (optional holding registers), in this
     * order: collimation, axis non-perpendicularity, azimuth-axis tilt
     * north and east, flexure, range scale, azimuth encoder eccentricity
     * cos A and sin A terms (docs/wire-protocols.md: how a unit applies
     * them) */
    IO_MB_PM_CA, IO_MB_PM_NPAE, IO_MB_PM_TN, IO_MB_PM_TE, IO_MB_PM_TF, IO_MB_PM_RS,
    IO_MB_PM_ACEC, IO_MB_PM_ACES, IO_MB_NFIELDS
};
#define IO_MB_FIRST_ZERO IO_MB_ZERO_RANGE
#define IO_MB_N_PM 8               /* pointing-model fields, from IO_MB_PM_CA */

#define IO_MB_MAX_BLOCK 125       /* registers per read (Modbus limit) */
#define IO_MB_IMAGE_HDR 6
#define IO_MB_IMAGE_MAX (IO_MB_IMAGE_HDR + 2 * IO_MB_MAX_BLOCK)

typedef struct {
    int present;
    int holding;                  /* 0 input register, 1 holding register */
    uint16_t addr;
    int words;                    /* 1, 2, 4 */
    int is_signed;
    int lo_first;                 /* least significant word first */
    double mul, div;              /* value = raw * mul / div */
} io_mb_field;

typedef struct {
    io_mb_field f[IO_MB_NFIELDS];
    int slave;
    int mode_shift, mode_bits, lock_bit, time_bit, rate_bit, valid_bit;
    uint16_t in_start, in_count;  /* the input block, from the fields */
} io_mb_map;

extern const char *const io_mb_field_names[IO_MB_NFIELDS];

/* io_mb_map_clear - no fields; slave 1; status bits as the frames' */
void io_mb_map_clear(io_mb_map *m);

/* io_mb_map_default - the default map (docs/wire-protocols.md) */
void io_mb_map_default(io_mb_map *m);

/*
 * io_mb_map_set - one "key = value" of the map (key without any prefix).
 * Returns 0, or -1 with a message in err (what is wrong, without file
 * and line: the caller adds them).
 */
int io_mb_map_set(io_mb_map *m, const char *key, const char *value, char *err, size_t errn);

/*
 * io_mb_map_finish - check the map and compute the input block: az and
 * el together or neither, range or angles present, zero fields holding,
 * measurement fields input, no two fields overlapping, block <= 125
 * registers, status / target / counter with scale 1.  0 or -1 (err).
 */
int io_mb_map_finish(io_mb_map *m, char *err, size_t errn);

/* io_mb_field_parse - one field from "TABLE ADDR TYPE ORDER SCALE" (for
 * other register maps: io_met.h); 0, or -1 with a message in err */
int io_mb_field_parse(io_mb_field *f, const char *v, char *err, size_t errn);

/* io_mb_field_text - a field back as its "TABLE ADDR TYPE ORDER SCALE"
 * text (for captures and digests); buf of n >= 64 */
void io_mb_field_text(const io_mb_field *f, char *buf, size_t n);

/* decoded contents of one input block */
typedef struct {
    int have_angles, have_range, have_rates, have_time;
    double az_deg, el_deg, range_m, az_rate_deg_s, el_rate_deg_s, range_rate_m_s;
    unsigned doy;
    uint32_t sod, ns;             /* tag resolved to 1 ns */
    uint16_t status;              /* mapped onto IO_ST_* */
    unsigned target, counter;
} io_mb_values;

/*
 * io_mb_image - the capture image of a block read: table (4 input, 3
 * holding), slave, start, count, then the registers big-endian.  Returns
 * its length (IO_MB_IMAGE_HDR + 2 count), or -1 if count is too large.
 */
int io_mb_image(uint8_t *buf, size_t cap, int table, int slave, uint16_t start,
                uint16_t count, const uint16_t *regs);

/*
 * io_mb_decode - an input-block image into values.  Returns 0, or -1 if
 * the image does not cover the map's input block or a field is out of
 * range (az outside [0, 360), |el| > 90, range < 0, time fields).
 */
int io_mb_decode(const io_mb_map *m, const uint8_t *img, size_t n, io_mb_values *v);

/* raw integer of a field from registers regs[] that start at address base */
int64_t io_mb_get_raw(const io_mb_field *f, const uint16_t *regs, uint16_t base);

/* store raw into regs[] (starting at base): words in the field's order */
void io_mb_put_raw(const io_mb_field *f, int64_t raw, uint16_t *regs, uint16_t base);

/* value <-> raw with the field's scale (raw rounded to nearest) */
double io_mb_value(const io_mb_field *f, int64_t raw);
int io_mb_raw(const io_mb_field *f, double value, int64_t *raw);

#endif
