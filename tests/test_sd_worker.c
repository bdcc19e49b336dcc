/*
 * test_sd_worker - the estimation worker's bounded queue
 * (daemon/sd_worker.c) with a fake estimator that blocks until released:
 * exactly `depth` jobs are accepted (queued + running + finished but not
 * taken), the next is refused without blocking; results come back in
 * submission order with the eventfd readable; after taking them the queue
 * accepts again.  And the write-back policy wiring: sd_fuse's input to
 * sc_wb_decide for two agreeing passes (independent answer: the
 * information-weighted mean of the two pass estimates, closed form).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"

#include "sd_fuse.h"
#include "sd_log.h"
#include "sd_worker.h"

static pthread_mutex_t gate_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t gate_cv = PTHREAD_COND_INITIALIZER;
static int gate_open;

static void
fake_estimate(sd_job *job, const sc_leap_table *lt)
{
    (void)lt;
    pthread_mutex_lock(&gate_mu);
    while (!gate_open)
        pthread_cond_wait(&gate_cv, &gate_mu);
    pthread_mutex_unlock(&gate_mu);
    job->rec.status = 0;
    job->rec.n = job->n;
}

static void
open_gate(int v)
{
    pthread_mutex_lock(&gate_mu);
    gate_open = v;
    pthread_cond_broadcast(&gate_cv);
    pthread_mutex_unlock(&gate_mu);
}

static void
test_queue_bounds(void **state)
{
    const int depth = 3;
    sd_job job, got;
    int i;
    struct pollfd p;
    (void)state;
    open_gate(0);
    assert_int_equal(sd_worker_init(depth, fake_estimate, NULL), 0);
    memset(&job, 0, sizeof(job));
    for (i = 0; i < depth; i++) {
        job.n = 100 + i;
        assert_int_equal(sd_worker_submit(&job), 0);
    }
    job.n = 999;
    assert_int_equal(sd_worker_submit(&job), -1);  /* full: refused at once */
    assert_int_equal(sd_worker_busy(), depth);
    open_gate(1);
    for (i = 0; i < depth; i++) {
        p.fd = sd_worker_fd();
        p.events = POLLIN;
        while (!sd_worker_result(&got)) {
            assert_int_equal(poll(&p, 1, 5000), 1); /* woken by the eventfd */
            sd_worker_ack();
        }
        assert_int_equal(got.rec.n, 100 + i);      /* FIFO */
    }
    assert_int_equal(sd_worker_busy(), 0);
    job.n = 7;
    assert_int_equal(sd_worker_submit(&job), 0);
    while (!sd_worker_result(&got)) {
        p.fd = sd_worker_fd();
        p.events = POLLIN;
        poll(&p, 1, 5000);
        sd_worker_ack();
    }
    assert_int_equal(got.rec.n, 7);
    sd_worker_fini();
}

/* two passes with diagonal information L1, L2 and raw estimates u1, u2
 * (b_lin - c, eta = 0): the fused raw bias is (L1 u1 + L2 u2) / (L1 + L2)
 * per component, sigma = 1/sqrt(L1 + L2); the corrections c of the first
 * pass shift what it saw, not the raw bias.  Tolerance 1e-12 relative:
 * a few roundings of a 3x3 solve on a diagonal matrix. */
static void
test_fusion_wiring(void **state)
{
    static sd_config c;
    sd_pass_rec r[2];
    sc_wb_input in;
    double L[2][3] = {{0.25, 4e6, 1e8}, {1.0, 1e7, 4e8}};
    double u[2][3] = {{12.5, 0.4e-3, -0.31e-3}, {11.9, 0.55e-3, -0.299e-3}};
    double cnow[4] = {-10, 0, 0.3e-3, 0};
    int i, k;
    char err[256];
    (void)state;
    assert_int_equal(sd_conf_load_text("[station]\nlat_deg=40\nlon_deg=116\nh_m=50\n", "w",
                                       &c, err, sizeof(err)), 0);
    assert_int_equal(sd_fuse_init(&c), 0);
    for (i = 0; i < 2; i++) {
        memset(&r[i], 0, sizeof(r[i]));
        r[i].id = i + 1;
        r[i].np = 3;
        r[i].t_start.s = 1000 * i;
        r[i].t_end.s = 1000 * i + 600;
        for (k = 0; k < 3; k++) {
            r[i].c[k] = i == 1 ? cnow[k] : 0.0;
            r[i].b[k] = u[i][k] + r[i].c[k];   /* seen = raw + c */
            r[i].lam[k][k] = L[i][k];
        }
        assert_true(sd_fuse_add(&r[i], NULL) >= 0);
        assert_int_equal(r[i].agree, 1);
    }
    assert_int_equal(sd_fuse_input(cnow, &in, NULL, NULL), 0);
    assert_int_equal(in.n_passes, 2);
    assert_int_equal(in.n_recent_agree, 2);
    for (k = 0; k < 3; k++) {
        double want = (L[0][k] * u[0][k] + L[1][k] * u[1][k]) / (L[0][k] + L[1][k]);
        tu_close_rel(in.b[k], want, 1e-12, 0, "fused raw bias");
        tu_close_rel(in.sigma[k], 1 / sqrt(L[0][k] + L[1][k]), 1e-12, 0, "fused sigma");
        TU_CLOSE(in.c[k], cnow[k], 0);
    }
    sd_fuse_fini();
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_queue_bounds),
        cmocka_unit_test(test_fusion_wiring),
    };
    sd_log_init(LOG_CRIT, 1);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
