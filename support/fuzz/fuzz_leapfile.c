/*
 * fuzz_leapfile.c - libFuzzer harness for the leap-second reader
 * (support/leapfile.c over lib/time.c's sc_leap_parse).  The bytes are
 * written to a memory file (memfd) and read by leapfile_load through
 * /proc/self/fd, with an expiry check date taken from the first bytes.
 * Contract checked: the status is LEAPFILE_OK, _EXPIRED or _ERROR (never
 * _ABSENT for an explicit path); OK and EXPIRED fill the table and set
 * use_table, ERROR leaves use_table 0 with a message; a filled table has
 * 1..SC_LEAP_MAX entries on 0h UTC dates from 1972 on, strictly
 * increasing, TAI-UTC integral and stepping by +-1 s, an expiry (if any)
 * after the last entry, EXPIRED only when the expiry is before the check
 * date; sc_time_dat with the table returns finite values.  Built and run
 * by support/fuzz/run-all.sh.
 */
#define _GNU_SOURCE /* memfd_create */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "leapfile.h"
#include "selfcal/time.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MJD_1972 41317L

static void
check_table(const sc_leap_table *t, int st, long check_mjd)
{
    int i;
    double dat;
    if (t->n < 1 || t->n > SC_LEAP_MAX)
        abort();
    for (i = 0; i < t->n; i++) {
        if (t->entry[i].mjd < MJD_1972 || !isfinite(t->entry[i].dat_s) ||
            t->entry[i].dat_s != floor(t->entry[i].dat_s))
            abort();
        if (i > 0 && (t->entry[i].mjd <= t->entry[i - 1].mjd ||
                      fabs(t->entry[i].dat_s - t->entry[i - 1].dat_s) != 1.0))
            abort();
    }
    if (t->expiry_mjd != 0 && t->expiry_mjd <= t->entry[t->n - 1].mjd)
        abort();
    if (st == LEAPFILE_EXPIRED && !(check_mjd > 0 && t->expiry_mjd != 0 && t->expiry_mjd < check_mjd))
        abort();
    /* the table in use: dates around its span */
    if (sc_time_dat(t, 1972, 1, 1, &dat) >= 0 && !isfinite(dat))
        abort();
    if (sc_time_dat(t, 2026, 6, 30, &dat) >= 0 && !isfinite(dat))
        abort();
    if (sc_time_dat(t, 2400, 12, 31, &dat) >= 0 && !isfinite(dat))
        abort();
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int fd = -1;
    char path[64], msg[512];
    sc_leap_table t;
    long check_mjd = 0;
    int st, use = -1;
    if (fd < 0 && (fd = memfd_create("fuzz-leap", 0)) < 0)
        abort();
    if (size >= 2 && data[0] == 'M') {
        /* "M" then a byte: a check date from 1972 to 2100 */
        check_mjd = MJD_1972 + (long)data[1] * 180;
        data += 2;
        size -= 2;
    }
    if (ftruncate(fd, 0) < 0 || pwrite(fd, data, size, 0) != (ssize_t)size)
        abort();
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    memset(&t, 0, sizeof t);
    memset(msg, 'x', sizeof msg);
    st = leapfile_load(path, check_mjd, &t, &use, msg, sizeof msg);
    if (memchr(msg, '\0', sizeof msg) == NULL)
        abort();
    switch (st) {
    case LEAPFILE_ERROR:
        if (use != 0 || msg[0] == '\0')
            abort();
        break;
    case LEAPFILE_OK:
    case LEAPFILE_EXPIRED:
        if (use != 1)
            abort();
        check_table(&t, st, check_mjd);
        break;
    default:
        abort();
    }
    return 0;
}
