/*
 * scd_capture.h - the daemon's live capture files and their rotation.
 *
 * Every byte read from a unit is written, with its receive time, to the
 * current capture file (io_capture format) before it is decoded.  Files
 * live in state_dir/captures/ and are named
 *
 *     live-YYYYmmddTHHMMSSZ-PID-SEQ.cap   (UTC of creation, SEQ 6 digits)
 *
 * A file is created as NAME.part, its header written, and renamed to NAME:
 * a capture file therefore always has a whole header, and a crash at any
 * moment later leaves at most a torn last record, at which the reader
 * stops cleanly.  Left-over .part files (a crash inside the header write)
 * are removed at start.  Every 5 s the write-out of what was written is
 * started (sync_file_range, which does not wait: the poll loop must not
 * stall); at rotation and at close the file is fdatasync'ed.
 *
 * Rotation: a new file is started between passes once the current one has
 * reached the segment size (capture_max_mb / 8, within 1..256 MiB) or the
 * segment age (capture_max_age_days / 8, at most one day); inside a pass
 * only at twice the segment size, so a pass normally stays in one file.
 * Retention: after each rotation, at start and every hour, the oldest
 * live-*.cap files are removed while the directory holds more than
 * capture_max_mb or while they are older than capture_max_age_days (by
 * modification time, i.e. their last record).  The current file is never
 * removed; files not named live-*.cap are never touched.
 *
 * Faults: a write that fails (ENOSPC, EDQUOT, EFBIG: SCD_F_DISK_FULL; other
 * errors SCD_F_PORT) closes the file (replayable up to its last whole
 * record) and suspends capturing; the bytes not captured are counted, the
 * decoding goes on (the capture never stops the tracking), and every 10 s
 * a new file is tried until one can be written again.
 *
 * Prefix scd_capture_.
 */
#ifndef SELFCAL_SD_CAPTURE_H
#define SELFCAL_SD_CAPTURE_H

#include <stddef.h>
#include <stdint.h>

#include "scd_conf.h"

typedef struct {
    int on;                       /* configured (capture = yes, live units) */
    int writing;                  /* a file is open and writable */
    char path[600];               /* current (or last) file */
    unsigned long files_made, files_removed, write_faults;
    unsigned long long bytes_file, bytes_total, bytes_lost;
} scd_capture_stats;

#ifdef SELFCAL_HAVE_IO
#include "io_config.h"
#include "io_tag.h"

/*
 * scd_capture_init - captures for the unit configuration io (whose text
 * goes into every header) under c->state_dir/captures.  Returns 0, or -1
 * (logged) when the directory cannot be made or the first file cannot be
 * created (a start-up error: the operator asked for captures).
 */
int scd_capture_init(const scd_config *c, const io_config *io);

/* scd_capture_write - one record (io_capture_write's arguments); failures
 * are logged, counted, and suspend capturing (see above) */
void scd_capture_write(int type, int port, const io_stamp *rx, const uint8_t *data, size_t n);
#endif

/* scd_capture_conf - the limits after a reload (capture_max_mb and
 * capture_max_age_days can change; capture on/off needs a restart) */
void scd_capture_conf(const scd_config *c);

/* scd_capture_tick - rotation, retention, retries, and the periodic
 * write-out (every 5 s); in_pass: a pass is in progress */
void scd_capture_tick(int in_pass);

/* scd_capture_fini - sync and close the current file */
void scd_capture_fini(void);

void scd_capture_get_stats(scd_capture_stats *s);

/*
 * scd_capture_prune_dir - the retention rule on dir, keeping the file
 * named keep (may be NULL): remove the oldest live-*.cap while their total
 * exceeds max_bytes or while older than max_age_s at time now (POSIX s).
 * Returns the number of files removed, -1 if dir cannot be read.
 */
int scd_capture_prune_dir(const char *dir, const char *keep, unsigned long long max_bytes,
                         double max_age_s, double now);

#endif
