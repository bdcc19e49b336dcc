/*
 * leapfile.c - load leap-seconds.list into an sc_leap_table.  See
 * leapfile.h.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <erfa.h>

#include "leapfile.h"
#include "selfcal/status.h"

/* the file is about 10 kB; refuse anything absurdly large */
#define LEAPFILE_MAX_BYTES (1L << 20)

long
leapfile_today_mjd(void)
{
    time_t now = time(NULL);
    /* POSIX time counts 86400 s per day from 1970-01-01 = MJD 40587 */
    return 40587L + (long)(now / 86400);
}

/* the whole file as a NUL-terminated malloc'd string, or NULL (errno) */
static char *
slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t n;
    if (!f)
        return NULL;
    buf = malloc(LEAPFILE_MAX_BYTES + 1);
    if (buf) {
        n = fread(buf, 1, LEAPFILE_MAX_BYTES + 1, f);
        if (ferror(f) || n > LEAPFILE_MAX_BYTES) {
            free(buf);
            buf = NULL;
            errno = EFBIG;
        } else {
            buf[n] = '\0';
        }
    }
    fclose(f);
    return buf;
}

static void
mjd_text(long mjd, char *s, size_t n)
{
    int y, m, d;
    double fd;
    if (eraJd2cal(2400000.5, (double)mjd, &y, &m, &d, &fd) == 0)
        snprintf(s, n, "%04d-%02d-%02d", y, m, d);
    else
        snprintf(s, n, "MJD %ld", mjd);
}

int
leapfile_load(const char *path, long check_mjd, sc_leap_table *lt, int *use_table,
              char *msg, size_t n)
{
    const char *p = path ? path : LEAPFILE_DEFAULT;
    sc_leap_table t;
    char *text, when[32];
    int st;
    *use_table = 0;
    if (n)
        msg[0] = '\0';
    if (!(text = slurp(p))) {
        snprintf(msg, n, "%s: %s%s", p, strerror(errno),
                 path ? "" : "; using ERFA's built-in leap-second table");
        return path ? LEAPFILE_ERROR : LEAPFILE_ABSENT;
    }
    st = sc_leap_parse(&t, text);
    free(text);
    if (st < 0) {
        snprintf(msg, n, "%s: not a leap-seconds.list file (%s)", p, sc_strerror(st));
        return LEAPFILE_ERROR;
    }
    *lt = t;
    *use_table = 1;
    if (check_mjd > 0 && t.expiry_mjd > 0 && t.expiry_mjd < check_mjd) {
        mjd_text(t.expiry_mjd, when, sizeof when);
        snprintf(msg, n, "%s expired on %s: dates after it assume no new leap second "
                 "(update tzdata)", p, when);
        return LEAPFILE_EXPIRED;
    }
    return LEAPFILE_OK;
}
