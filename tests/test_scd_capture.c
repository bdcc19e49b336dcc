/*
 * test_scd_capture - the daemon's live capture files (daemon/scd_capture.c):
 * the retention rule on a directory of known files (which ones go is
 * worked out here by hand from the sizes and ages), rotation by size
 * between passes and not inside one, and a file-size limit (EFBIG, the
 * disk-full path).  The independent check of every kept file is the
 * capture reader (io_capture.c): each opens with a whole header, reads to
 * a clean (or torn-last-record) end, and the numbered records in the kept
 * files are exactly the newest ones, in order, with none missing between
 * the first kept and the last written.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "testutil.h"

#include "scd_capture.h"
#include "scd_conf.h"
#include "scd_log.h"

#ifdef SELFCAL_HAVE_IO
#include "io_capture.h"
#include "io_config.h"
#endif

static char g_dir[64];

static void
make_file(const char *name, long size, double age_s)
{
    char p[300];
    struct timespec ts[2];
    FILE *f;
    snprintf(p, sizeof p, "%s/%s", g_dir, name);
    f = fopen(p, "wb");
    assert_non_null(f);
    while (size-- > 0)
        fputc('x', f);
    fclose(f);
    clock_gettime(CLOCK_REALTIME, &ts[0]);
    ts[0].tv_sec -= (time_t)age_s;
    ts[1] = ts[0];
    assert_int_equal(utimensat(AT_FDCWD, p, ts, 0), 0);
}

static int
exists(const char *name)
{
    char p[300];
    snprintf(p, sizeof p, "%s/%s", g_dir, name);
    return access(p, F_OK) == 0;
}

/* five captures 100..500 bytes, 5..1 days old; f5 is the current one.
 * max 1000 bytes, 3.5 days: f1 and f2 go by age (5 d, 4 d), then
 * 300 + 400 + 500 = 1200 > 1000, so f3 goes (900 left): f4 and f5 stay.
 * Names that are not live-*.cap are never touched. */
static void
test_prune_rule(void **state)
{
    const double day = 86400.0;
    char keep[300];
    (void)state;
    make_file("live-1.cap", 100, 5 * day);
    make_file("live-2.cap", 200, 4 * day);
    make_file("live-3.cap", 300, 3 * day);
    make_file("live-4.cap", 400, 2 * day);
    make_file("live-5.cap", 500, 1 * day);
    make_file("notes.cap", 900, 9 * day);
    make_file("live-6.cap.part", 900, 9 * day);
    snprintf(keep, sizeof keep, "%s/live-5.cap", g_dir);
    assert_int_equal(scd_capture_prune_dir(g_dir, keep, 1000, 3.5 * day, (double)time(NULL)), 3);
    assert_false(exists("live-1.cap"));
    assert_false(exists("live-2.cap"));
    assert_false(exists("live-3.cap"));
    assert_true(exists("live-4.cap"));
    assert_true(exists("live-5.cap"));
    assert_true(exists("notes.cap"));
    assert_true(exists("live-6.cap.part"));
    /* a budget below the current file alone: everything else goes, the
     * current file stays */
    assert_int_equal(scd_capture_prune_dir(g_dir, keep, 100, 30 * day, (double)time(NULL)), 1);
    assert_false(exists("live-4.cap"));
    assert_true(exists("live-5.cap"));
    /* nothing to do: 0 */
    assert_int_equal(scd_capture_prune_dir(g_dir, keep, 100, 30 * day, (double)time(NULL)), 0);
    assert_int_equal(scd_capture_prune_dir("/nonexistent/dir", NULL, 1, 1, 0), -1);
}

#ifdef SELFCAL_HAVE_IO

#define REC_DATA 4000

static io_config g_io;

static void
setup_io(void)
{
    char err[200];
    io_config_init(&g_io);
    assert_int_equal(io_config_line(&g_io, "unit.servo.id = 3", err, sizeof err), 0);
    assert_int_equal(io_config_line(&g_io, "unit.servo.port = /dev/null", err, sizeof err), 0);
    assert_int_equal(io_config_finish(&g_io, err, sizeof err), 0);
}

static void
conf_for(scd_config *c, double max_mb)
{
    scd_conf_defaults(c);
    snprintf(c->state_dir, sizeof c->state_dir, "%s", g_dir);
    c->capture = 1;
    c->capture_max_mb = max_mb;
    c->capture_max_age_days = 90;
}

static void
write_numbered(unsigned k)
{
    static uint8_t d[REC_DATA];
    io_stamp rx;
    memset(&rx, 0, sizeof rx);
    rx.sec = 1700000000 + (int64_t)k;
    memset(d, (int)(k & 0xFF), sizeof d);
    memcpy(d, &k, sizeof k);
    scd_capture_write(IO_REC_RX, 3, &rx, d, sizeof d);
}

typedef struct {
    int n_files;
    unsigned first, last, count;
    unsigned long long bytes;
    int torn;
} scan_result;

static int
by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* read every live-*.cap in name order with the capture reader; records
 * must be numbered consecutively across all files */
static void
scan(scan_result *s)
{
    char dir[128], *names[4096], err[300];
    DIR *d;
    struct dirent *e;
    int n = 0, i;
    static io_capture_reader r;
    memset(s, 0, sizeof *s);
    snprintf(dir, sizeof dir, "%s/captures", g_dir);
    d = opendir(dir);
    assert_non_null(d);
    while ((e = readdir(d)) && n < 4096)
        if (!strncmp(e->d_name, "live-", 5))
            names[n++] = strdup(e->d_name);
    closedir(d);
    qsort(names, (size_t)n, sizeof *names, by_name);
    for (i = 0; i < n; i++) {
        char p[400];
        io_cap_record rec;
        struct stat sb;
        int got;
        size_t len = strlen(names[i]);
        assert_true(len > 4 && !strcmp(names[i] + len - 4, ".cap")); /* no .part left */
        snprintf(p, sizeof p, "%s/%s", dir, names[i]);
        assert_int_equal(stat(p, &sb), 0);
        s->bytes += (unsigned long long)sb.st_size;
        if (io_capture_open(&r, p, err, sizeof err) != 0)
            fail_msg("%s", err);
        while ((got = io_capture_next(&r, &rec, err, sizeof err)) == 1) {
            unsigned k;
            assert_int_equal(rec.len, REC_DATA);
            memcpy(&k, rec.data, sizeof k);
            if (s->count && k != s->last + 1)
                fail_msg("record %u follows %u (file %s)", k, s->last, names[i]);
            if (!s->count)
                s->first = k;
            s->last = k;
            s->count++;
        }
        if (got < 0)
            fail_msg("%s", err);
        s->torn += r.torn;
        io_capture_close_reader(&r);
        free(names[i]);
    }
    s->n_files = n;
}

/* 3000 records of 4 kB (12 MB) through a 1 MiB budget, ticking between
 * passes: the segment is 1 MiB (the minimum), so about 11 rotations; after
 * each the old files go, so the directory never holds more than the budget
 * plus the current file */
static void
test_rotation_between_passes(void **state)
{
    scd_config c;
    scd_capture_stats st;
    scan_result s;
    unsigned k;
    (void)state;
    setup_io();
    conf_for(&c, 1);
    assert_int_equal(scd_capture_init(&c, &g_io), 0);
    for (k = 0; k < 3000; k++) {
        write_numbered(k);
        scd_capture_tick(0);
    }
    scd_capture_get_stats(&st);
    scd_capture_fini();
    /* 12.0 MB / 1 MiB segments: 11 full segments + the first file */
    assert_in_range(st.files_made, 11, 13);
    assert_true(st.files_removed >= st.files_made - 3);
    assert_int_equal(st.bytes_lost, 0);
    scan(&s);
    assert_int_equal(s.torn, 0);
    assert_int_equal(s.last, 2999);              /* the newest record is kept */
    assert_true(s.first > 0);                    /* old ones went */
    assert_int_equal(s.count, 3000 - s.first);   /* none missing in between */
    /* budget 1 MiB + the current file (< 1 MiB + one record) */
    assert_true(s.bytes <= 2u * 1048576u + 4096u);
    assert_true(s.n_files >= 1 && s.n_files <= 3);
}

/* inside a pass the file grows to twice the segment before it rotates */
static void
test_no_rotation_in_pass(void **state)
{
    scd_config c;
    scd_capture_stats st;
    unsigned k;
    (void)state;
    setup_io();
    conf_for(&c, 1);
    assert_int_equal(scd_capture_init(&c, &g_io), 0);
    /* 1.5 MiB: above the segment, below twice it */
    for (k = 0; k < 393; k++) {
        write_numbered(k);
        scd_capture_tick(1);
    }
    scd_capture_get_stats(&st);
    assert_int_equal(st.files_made, 1);
    /* the pass ends: the next tick rotates */
    scd_capture_tick(0);
    scd_capture_get_stats(&st);
    assert_int_equal(st.files_made, 2);
    /* a pass beyond twice the segment (2 MiB / 4 kB = 525 records) rotates */
    for (k = 393; k < 393 + 560; k++) {
        write_numbered(k);
        scd_capture_tick(1);
    }
    scd_capture_get_stats(&st);
    scd_capture_fini();
    assert_int_equal(st.files_made, 3);
}

/* a 64 kB file-size limit (EFBIG, as ENOSPC): the file is closed and stays
 * readable, later bytes are counted as lost, the fault is counted */
static void
test_file_size_limit(void **state)
{
    scd_config c;
    scd_capture_stats st;
    scan_result s;
    struct rlimit old, lim;
    unsigned long before = scd_log_count(SCD_F_DISK_FULL);
    unsigned k;
    (void)state;
    setup_io();
    conf_for(&c, 100);
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, SIG_IGN);
    lim = old;
    lim.rlim_cur = 65536;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    assert_int_equal(scd_capture_init(&c, &g_io), 0);
    for (k = 0; k < 40; k++)
        write_numbered(k);
    scd_capture_get_stats(&st);
    scd_capture_fini();
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    assert_false(st.writing);
    assert_true(st.write_faults >= 1);
    assert_int_equal(scd_log_count(SCD_F_DISK_FULL), before + 1);
    scan(&s);
    /* 64 kB holds the header and 15 or 16 records of 4 kB + 24 */
    assert_int_equal(s.first, 0);
    assert_in_range(s.count, 14, 16);
    assert_int_equal(st.bytes_lost, (unsigned long long)(40 - s.count) * REC_DATA);
}
#endif

static int
setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/test_scd_capture.XXXXXX");
    return mkdtemp(g_dir) ? 0 : -1;
}

static int
teardown(void **state)
{
    char cmd[128];
    (void)state;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_prune_rule, setup, teardown),
#ifdef SELFCAL_HAVE_IO
        cmocka_unit_test_setup_teardown(test_rotation_between_passes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_no_rotation_in_pass, setup, teardown),
        cmocka_unit_test_setup_teardown(test_file_size_limit, setup, teardown),
#endif
    };
    scd_log_init(LOG_ERR, 1);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
