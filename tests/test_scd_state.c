/*
 * test_scd_state - the daemon's state files (daemon/scd_state.c): exact round
 * trip, every single-byte change and every truncation detected, atomic
 * replacement under SIGKILL at random moments (nothing acknowledged is
 * lost, the file always loads), and a full disk (file-size rlimit: EFBIG)
 * that keeps the old file intact and the record in memory until it fits.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "testutil.h"

#include "scd_conf.h"
#include "scd_fuse.h"
#include "scd_log.h"
#include "scd_state.h"

static char dir[64];

static void
make_pass(scd_pass_rec *r, int k)
{
    int i, j;
    memset(r, 0, sizeof(*r));
    r->t_start.s = 830000000 + 6000 * k;
    r->t_start.f = 0.1 + 1e-3 * k;   /* not representable exactly: tests %.17g */
    r->t_end = r->t_start;
    r->t_end.s += 600;
    r->n = 6000 + k;
    r->max_el_rad = 0.7 + 0.01 * k;
    r->np = 3;
    r->agree = -1;
    for (i = 0; i < SC_WB_N; i++) {
        r->b[i] = (i ? 1e-4 : 20.0) / 3.0 * (k + 1);
        r->c[i] = -r->b[i] / 7.0;
        for (j = 0; j < SC_WB_N; j++)
            r->lam[i][j] = (i == j ? 1e8 : 1e6) * (k + 1.0) + 1e-3 * i * j;
        r->eta[i] = 1e-7 * (i - k);
        r->sigma[i] = 1e-4 / (k + 1.0);
    }
    /* passes 2 and up carry the unit's pointing terms (the optional pm key) */
    for (i = 0; k >= 2 && i < SCD_PM_N; i++)
        r->c[SC_WB_N + i] = (i == SCD_PM_RS ? 1e-6 : 1e-5) * (k - 1.5) / (i + 1.0) / 3.0;
    r->sigma0_sq = 1.0 / 3.0;
    r->rms[0] = 3.14159265358979323846;
    r->n_used = 17999;
    /* odd passes carry the optional taint key, even ones the older form */
    r->taint = k & 1 ? SCD_TAINT_CLOCK : 0;
}

static void
make_dir(void)
{
    snprintf(dir, sizeof(dir), "/tmp/test_scd_state_XXXXXX");
    assert_non_null(mkdtemp(dir));
}

static void
remove_dir(void)
{
    char cmd[128];
    snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* %.17g round-trips every double exactly (C99 7.19.6.1 with DECIMAL_DIG
 * 17 for binary64): the parsed records must be bit-identical */
static void
test_round_trip(void **state)
{
    static scd_pass_rec in[5], out[SCD_STATE_MAX_PASSES];
    char *text, err[256];
    size_t len;
    int i, n = 0;
    (void)state;
    for (i = 0; i < 5; i++) {
        make_pass(&in[i], i);
        in[i].id = i + 1;
    }
    assert_int_equal(scd_state_format_passes(in, 5, &text, &len), 0);
    assert_int_equal(scd_state_parse(text, "p", out, &n, NULL, NULL, err, sizeof(err)), 0);
    assert_int_equal(n, 5);
    for (i = 0; i < 5; i++)
        assert_memory_equal(&in[i], &out[i], sizeof(in[i]));
    free(text);
}

/* CRC-32 detects every error burst of at most 32 bits, so every change
 * of one byte must be refused; so must every truncation (the end line is
 * missing or its count/CRC fails) */
static void
test_damage_detected(void **state)
{
    static scd_pass_rec in[3], out[SCD_STATE_MAX_PASSES];
    char *text, err[256];
    size_t len, i;
    int n, missed = 0;
    (void)state;
    for (i = 0; i < 3; i++) {
        make_pass(&in[i], (int)i);
        in[i].id = (long)i + 1;
    }
    assert_int_equal(scd_state_format_passes(in, 3, &text, &len), 0);
    for (i = 0; i < len; i++) {
        char save = text[i];
        text[i] = (char)(save ^ 0x04);
        if (scd_state_parse(text, "p", out, &n, NULL, NULL, err, sizeof(err)) == 0)
            missed++;
        text[i] = save;
    }
    for (i = 0; i + 1 < len; i++) {
        char save = text[i];
        text[i] = '\0';
        if (scd_state_parse(text, "p", out, &n, NULL, NULL, err, sizeof(err)) == 0)
            missed++;
        text[i] = save;
    }
    if (missed)
        fprintf(stderr, "%d damaged versions accepted\n", missed);
    assert_int_equal(missed, 0);
    free(text);
}

/* text with the record line's field KEY= replaced by VALUE (up to the
 * next space), and a new end line: CRC-valid, so only the record's own
 * checks stand between it and the casts */
static char *
resealed(const char *text, const char *key, const char *value)
{
    char pat[32], *out = malloc(strlen(text) + strlen(value) + 64);
    const char *k, *v, *e;
    size_t n;
    assert_non_null(out);
    snprintf(pat, sizeof(pat), "%s=", key);
    assert_non_null(k = strstr(text, pat));
    v = k + strlen(pat);
    e = v + strcspn(v, " \n");
    n = (size_t)(v - text);
    memcpy(out, text, n);
    n += (size_t)sprintf(out + n, "%s", value);
    assert_non_null(k = strstr(e, "\nend "));
    memcpy(out + n, e, (size_t)(k + 1 - e));
    n += (size_t)(k + 1 - e);
    sprintf(out + n, "end 1 %08lx\n", scd_state_crc32(out, n));
    return out;
}

/*
 * issue 14, defect 11: an integer field is read as a double and cast; a
 * CRC-valid value no integer type holds (info=8.26e89 under UBSan: "is
 * outside the range of representable values of type 'long'") was
 * converted regardless.  Each must be refused before the cast, at its
 * line, naming the field; the ids too (sscanf %ld overflowed).
 */
static void
test_out_of_range_refused(void **state)
{
    static const struct {
        const char *legend, *key, *value, *why;
    } pass_cases[] = {
        {"samples 8.26e89", "info", "8.26e89,0.7,0,0,0", "info[0] = 8.2"},
        {"quality above INT_MAX", "info", "6000,0.7,3e9,0,0", "info[2] = 3000000000"},
        {"status -inf", "info", "6000,0.7,0,0,-inf", "info[4] = -inf"},
        {"status a fraction", "info", "6000,0.7,0,0,0.5", "info[4] = 0.5"},
        {"np NaN", "est", "nan,0.33,17999,-1", "est[0] = nan"},
        {"n_used 1e300", "est", "3,0.33,1e300,-1", "est[2] = 1"},
        {"start seconds -1e30", "t0", "-1e30,0.1", "t0[0] = -1e+30"},
        {"end seconds 2^63", "t1", "9223372036854775808,0.1", "t1[0] = 9.22"},
        {"taint 1e20", "taint", "1e20", "taint[0]"},
        {"id beyond LONG_MAX", "id", "99999999999999999999", "pass id"},
    };
    static const struct {
        const char *legend, *value, *why;
    } corr_cases[] = {
        {"first pass 8.26e89", "1.5e9,0,0,8.26e89,2,1", "info[3]"},
        {"result -3e9", "1.5e9,-3e9,0,1,2,1", "info[1]"},
        {"passes NaN", "1.5e9,0,0,1,2,nan", "info[5]"},
    };
    static scd_pass_rec in, out[SCD_STATE_MAX_PASSES];
    static scd_corr_rec cin, cout[SCD_STATE_MAX_CORR];
    char *text, *bad, err[256];
    size_t len, i;
    int n, failures = 0;
    (void)state;
    make_pass(&in, 1);   /* odd: has the taint key */
    in.id = 1;
    assert_int_equal(scd_state_format_passes(&in, 1, &text, &len), 0);
    assert_int_equal(scd_state_parse(text, "p", out, &n, NULL, NULL, err, sizeof(err)), 0);
    for (i = 0; i < sizeof(pass_cases) / sizeof(pass_cases[0]); i++) {
        bad = resealed(text, pass_cases[i].key, pass_cases[i].value);
        err[0] = '\0';
        if (scd_state_parse(bad, "p", out, &n, NULL, NULL, err, sizeof(err)) != -1 ||
            strncmp(err, "p:2: record refused: ", 21) || !strstr(err, pass_cases[i].why)) {
            fprintf(stderr, "pass case '%s': '%s'; want 'p:2: record refused: ...%s'\n",
                    pass_cases[i].legend, err, pass_cases[i].why);
            failures++;
        }
        free(bad);
    }
    free(text);
    memset(&cin, 0, sizeof(cin));
    cin.id = 1;
    cin.t_unix = 1.5e9;
    cin.pass_first = 1;
    cin.pass_last = 2;
    cin.n_passes = 1;
    assert_int_equal(scd_state_format_corr(&cin, 1, &text, &len), 0);
    assert_int_equal(scd_state_parse(text, "c", NULL, NULL, cout, &n, err, sizeof(err)), 0);
    for (i = 0; i < sizeof(corr_cases) / sizeof(corr_cases[0]); i++) {
        bad = resealed(text, "info", corr_cases[i].value);
        err[0] = '\0';
        if (scd_state_parse(bad, "c", NULL, NULL, cout, &n, err, sizeof(err)) != -1 ||
            strncmp(err, "c:2: record refused: ", 21) || !strstr(err, corr_cases[i].why)) {
            fprintf(stderr, "corr case '%s': '%s'; want 'c:2: record refused: ...%s'\n",
                    corr_cases[i].legend, err, corr_cases[i].why);
            failures++;
        }
        free(bad);
    }
    free(text);
    assert_int_equal(failures, 0);
}

/* a correction record with the unit's pointing terms: bit-identical after
 * the round trip; one of the older form (no pm keys) loads with zeros;
 * a damaged pointing term (CRC-valid) is refused */
static void
test_corr_pointing(void **state)
{
    static scd_corr_rec cin, cout[SCD_STATE_MAX_CORR];
    char *text, *bad, err[256];
    size_t len;
    int n, k;
    (void)state;
    memset(&cin, 0, sizeof(cin));
    cin.id = 1;
    cin.t_unix = 1.5e9;
    cin.result = SCD_CORR_VERIFIED;
    cin.pass_first = 1;
    cin.pass_last = 9;
    cin.n_passes = 9;
    for (k = 0; k < SCD_NC; k++) {
        cin.c_old[k] = k == SC_WB_N ? 0.0 : 1e-4 / (k + 1.0) / 3.0;
        cin.c_new[k] = -2e-4 / (k + 2.0) / 7.0;
        cin.b[k] = 1.1e-4 / (k + 3.0);
        cin.sigma[k] = 1e-6 * (k + 1.0) / 3.0;
    }
    assert_int_equal(scd_state_format_corr(&cin, 1, &text, &len), 0);
    assert_non_null(strstr(text, " pmnew="));
    assert_int_equal(scd_state_parse(text, "c", NULL, NULL, cout, &n, err, sizeof(err)), 0);
    assert_int_equal(n, 1);
    assert_memory_equal(&cin, &cout[0], sizeof(cin));
    bad = resealed(text, "pmnew", "nan,0,0,0,0,0,0,0");
    err[0] = '\0';
    assert_int_equal(scd_state_parse(bad, "c", NULL, NULL, cout, &n, err, sizeof(err)), -1);
    assert_non_null(strstr(err, "pointing terms"));
    free(bad);
    free(text);
    /* no pointing terms: no pm keys written, zeros read back */
    for (k = SC_WB_N; k < SCD_NC; k++)
        cin.c_old[k] = cin.c_new[k] = cin.b[k] = cin.sigma[k] = 0.0;
    assert_int_equal(scd_state_format_corr(&cin, 1, &text, &len), 0);
    assert_null(strstr(text, " pm"));
    memset(cout, 0x55, sizeof(cout[0]));
    assert_int_equal(scd_state_parse(text, "c", NULL, NULL, cout, &n, err, sizeof(err)), 0);
    assert_memory_equal(&cin, &cout[0], sizeof(cin));
    free(text);
}

/* the fusion state loader (scd_fuse_init) replays the stored records: one
 * whose information is not finite (eta=nan, CRC-valid) was skipped in
 * silence; it is counted (and logged), the good ones fused */
static void
test_fuse_loader_counts(void **state)
{
    static scd_config c;
    scd_pass_rec r;
    char err[256];
    int k;
    (void)state;
    make_dir();
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    for (k = 0; k < 3; k++) {
        make_pass(&r, 2 * k);   /* even: no taint */
        if (k == 1)
            r.eta[0] = NAN;
        assert_int_equal(scd_state_add_pass(&r), 0);
    }
    scd_state_fini();
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    assert_int_equal(scd_state_n_passes(), 3);
    assert_true(isnan(scd_state_pass(1)->eta[0]));
    scd_conf_defaults(&c);
    assert_int_equal(scd_fuse_init(&c), 0);
    assert_int_equal(scd_fuse_refused(), 1);
    /* the two good ones reached the fusion (merged, or flagged: their
     * biases differ by design) */
    assert_int_equal(scd_fuse_state()->n_merged + scd_fuse_state()->n_flagged, 2);
    scd_fuse_fini();
    scd_state_fini();
    remove_dir();
}

/* the writer child: adds passes forever, acknowledging each one on the
 * pipe only after scd_state_add_pass returned 0 (durable) */
static void
writer_child(int fd)
{
    char err[256];
    scd_pass_rec r;
    int k;
    if (scd_state_init(dir, err, sizeof(err)) < 0)
        _exit(3);
    k = scd_state_n_passes(); /* pass i always holds make_pass(i) */
    for (;;) {
        make_pass(&r, k++);
        if (scd_state_add_pass(&r) != 0)
            _exit(4);
        if (write(fd, &r.id, sizeof(r.id)) != (ssize_t)sizeof(r.id))
            _exit(5);
    }
}

/* 25 SIGKILLs at seeded random moments: each time the files load, and
 * every acknowledged pass is there with its exact contents */
static void
test_sigkill(void **state)
{
    int round;
    long acked = 0;
    (void)state;
    make_dir();
    srand(12345);
    for (round = 0; round < 25; round++) {
        int p[2], status, i;
        pid_t pid;
        long id;
        char err[256];
        struct timespec ts = {0, 1000000L + (long)(rand() % 20) * 1000000L};
        assert_int_equal(pipe(p), 0);
        pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            close(p[0]);
            writer_child(p[1]);
        }
        close(p[1]);
        /* the writer's first acknowledged pass of this round, then a random
         * 1..20 ms more: the kill lands at a random moment of the writes
         * that follow, and the rounds progress however loaded the machine
         * is (a fixed delay alone made the progress check timing-bound) */
        if (read(p[0], &id, sizeof(id)) == (ssize_t)sizeof(id))
            acked = id;
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        while (read(p[0], &id, sizeof(id)) == (ssize_t)sizeof(id))
            acked = id;
        close(p[0]);
        assert_int_equal(waitpid(pid, &status, 0), pid);
        assert_true(WIFSIGNALED(status));
        i = scd_state_init(dir, err, sizeof(err));
        if (i < 0)
            fprintf(stderr, "round %d: %s\n", round, err);
        assert_int_equal(i, 0);
        assert_true(scd_state_n_passes() >= acked);
        for (i = 0; i < scd_state_n_passes(); i++) {
            scd_pass_rec want;
            const scd_pass_rec *got = scd_state_pass(i);
            assert_int_equal(got->id, i + 1);
            make_pass(&want, i);
            want.id = got->id;
            assert_memory_equal(&want, got, sizeof(want));
        }
        scd_state_fini();
    }
    fprintf(stderr, "after 25 kills: %ld passes acknowledged\n", acked);
    assert_true(acked > 25); /* the writer made progress between kills */
    remove_dir();
}

/* full disk: a file-size limit below the new file's size makes write()
 * fail with EFBIG (SIGXFSZ ignored); the old file must stay valid, the
 * record kept and counted, and written by scd_state_tick once it fits */
static void
test_disk_full(void **state)
{
    struct rlimit old, small;
    char err[256];
    scd_pass_rec r;
    int i, st;
    (void)state;
    make_dir();
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    for (i = 0; i < 3; i++) {
        make_pass(&r, i);
        assert_int_equal(scd_state_add_pass(&r), 0);
    }
    signal(SIGXFSZ, SIG_IGN);
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    small = old;
    small.rlim_cur = 1500; /* 3 records fit (~1.4 kB)... */
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    {
        unsigned long f0 = scd_log_count(SCD_F_DISK_FULL);
        for (i = 3; i < 6; i++) {
            make_pass(&r, i);
            st = scd_state_add_pass(&r); /* ...a 4th does not */
            assert_int_equal(st, 1);
        }
        assert_true(scd_log_count(SCD_F_DISK_FULL) >= f0 + 3);
    }
    assert_int_equal(scd_state_n_passes(), 6);
    assert_true(scd_state_dirty());
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    scd_state_fini();
    /* what is on disk is the old, complete file */
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    assert_int_equal(scd_state_n_passes(), 3);
    scd_state_fini();
    remove_dir();
}

/* the retry after the disk has room again */
static void
test_retry(void **state)
{
    struct rlimit old, small;
    char err[256];
    scd_pass_rec r;
    (void)state;
    make_dir();
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    signal(SIGXFSZ, SIG_IGN);
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    small = old;
    small.rlim_cur = 100;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    make_pass(&r, 0);
    assert_int_equal(scd_state_add_pass(&r), 1);
    assert_int_equal(scd_state_tick(), 1);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    assert_int_equal(scd_state_tick(), 0);
    scd_state_fini();
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    assert_int_equal(scd_state_n_passes(), 1);
    scd_state_fini();
    remove_dir();
}

/* issue 14, defect 5: a second process on the same state directory (a
 * second selfcald on the same configuration) rewrote the same files.  The
 * directory is locked while its state is open: a second init refuses with
 * -2 and the holder's pid; the holder's death (SIGKILL: no clean-up)
 * frees it */
static void
test_lock(void **state)
{
    char err[256], want[64];
    int p[2], status;
    pid_t pid;
    (void)state;
    make_dir();
    assert_int_equal(pipe(p), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        char ok = scd_state_init(dir, err, sizeof(err)) == 0 ? 'y' : 'n';
        close(p[0]);
        if (write(p[1], &ok, 1) != 1)
            _exit(5);
        for (;;)
            pause();
    }
    close(p[1]);
    {
        char ok = 0;
        assert_int_equal(read(p[0], &ok, 1), 1);
        assert_int_equal(ok, 'y');
    }
    close(p[0]);
    err[0] = '\0';
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), -2);
    fprintf(stderr, "second init: %s\n", err);
    snprintf(want, sizeof(want), "in use by another selfcald (pid %ld,", (long)pid);
    assert_non_null(strstr(err, want));
    assert_int_equal(scd_state_n_passes(), 0);
    kill(pid, SIGKILL);
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    /* the same process again: a second init replaces the first */
    assert_int_equal(scd_state_init(dir, err, sizeof(err)), 0);
    scd_state_fini();
    remove_dir();
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip), cmocka_unit_test(test_damage_detected),
        cmocka_unit_test(test_out_of_range_refused), cmocka_unit_test(test_corr_pointing),
        cmocka_unit_test(test_fuse_loader_counts),
        cmocka_unit_test(test_sigkill), cmocka_unit_test(test_disk_full),
        cmocka_unit_test(test_retry), cmocka_unit_test(test_lock),
    };
    scd_log_init(LOG_CRIT, 1);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
