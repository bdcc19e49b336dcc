/*
 * sd_worker.c - the estimation thread and its bounded queues (sd_worker.h).
 *
 * The estimation follows selfcal-replay (same library calls, same model
 * choices): T0 at mid-pass, instant inertial frame and force model over
 * the pass +- 60 s, sc_estimate from the pass's own initial orbit; the
 * reduced bias information (orbit eliminated) goes to the fusion.
 * The preprocessing pipeline (tools/common/pipeline.h) is not applied yet.
 */
#define _POSIX_C_SOURCE 200809L
#include "sd_worker.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <syslog.h>
#include <time.h>
#include <unistd.h>

#include "models.h"
#include "report.h"
#include "tdm.h"
#include "sd_log.h"
#include "selfcal/constants.h"
#include "selfcal/estimate.h"
#include "selfcal/selfcal.h"
#include "selfcal/status.h"

static struct {
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int running, stop;
    int depth;
    sd_job *in, *out;        /* rings of depth */
    int in_head, in_n, out_head, out_n, active;
    int efd;
    sd_worker_fn fn;
    const sc_leap_table *lt;
} W;

/* everything one solve needs, off the stack (the worker is one thread) */
typedef struct {
    sc_station st;
    sc_iframe fr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_est_config ec;
    sc_est_result res;
} est_ctx;

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
set_estimator(est_ctx *e, const sd_est_params *p)
{
    sc_est_config *ec = &e->ec;
    sc_est_defaults(ec);
    ec->force = &e->fm;
    ec->prop.method = p->gravity == MODELS_TWO_BODY ? SC_PROP_TWO_BODY : SC_PROP_RKF78;
    ec->prop.gm_m3_s2 = models_gm(p->gravity);
    ec->obs.light_time = p->light_time;
    ec->sigma_range_m = p->sigma[0];
    ec->sigma_az_rad = p->sigma[1];
    ec->sigma_el_rad = p->sigma[2];
    ec->weights_from_data = p->weights_from_data;
    ec->estimate_dt = p->estimate_dt;
    ec->edit_k = p->edit_k;
    ec->max_iter = p->max_iter;
}

static void
fill_record(sd_job *job, const est_ctx *e, int status)
{
    const sc_est_result *r = &e->res;
    double lam[SC_NP_MAX][SC_NP_MAX];
    sd_pass_rec *rec = &job->rec;
    int i, j, nb = r->np - 6;
    rec->status = status;
    if (status < 0 || nb < 3)
        return;
    rec->np = nb;
    sc_normal_full(&r->reduced, lam);
    for (i = 0; i < nb; i++) {
        rec->b[i] = r->bias[i];
        rec->sigma[i] = r->sigma[6 + i];
        rec->eta[i] = r->reduced.b[i];
        for (j = 0; j < nb; j++)
            rec->lam[i][j] = lam[i][j];
    }
    rec->sigma0_sq = r->sigma0_sq;
    for (i = 0; i < 3; i++)
        rec->rms[i] = r->rms[i];
    rec->n_used = r->n_used[0] + r->n_used[1] + r->n_used[2];
}

/*
 * The pass's report (tools/common/report.c: report.json + report.html) and
 * its observations as a CCSDS TDM, in report_dir/latest (replaced whole:
 * report_write writes each file under a temporary name and renames it).
 * Failures are logged and counted, never fatal: the pass record is what
 * matters.
 */
static void
write_pass_report(const sd_job *job, const est_ctx *e, int st, const unsigned char *edit,
                  const sc_leap_table *lt)
{
    char dir[600], path[700], tmp[720], msg[512];
    report_input in;
    tdm_write_config wc;
    tdm_error terr;
    FILE *f;
    snprintf(dir, sizeof(dir), "%s/latest", job->par.report_dir);
    if ((mkdir(job->par.report_dir, 0750) < 0 && errno != EEXIST) ||
        (mkdir(dir, 0750) < 0 && errno != EEXIST)) {
        sd_log_fault(SD_F_STATE, "reports: cannot create %s: %s", dir, strerror(errno));
        return;
    }
    memset(&in, 0, sizeof(in));
    in.tool = "selfcald " SELFCAL_VERSION_STRING;
    in.source = "live pass";
    in.lt = lt;
    in.station_llh[0] = job->par.lat_deg;
    in.station_llh[1] = job->par.lon_deg;
    in.station_llh[2] = job->par.h_m;
    in.st = &e->st;
    in.fr = &e->fr;
    in.ec = &e->ec;
    in.obs = job->obs;
    in.n = (int)job->n;
    in.res = &e->res;
    in.status = st;
    in.edit = edit;
    if (report_write(dir, &in, msg, sizeof(msg)) < 0)
        sd_log_fault(SD_F_STATE, "reports: %s", msg);
    snprintf(path, sizeof(path), "%s/pass.tdm", dir);
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    tdm_write_defaults(&wc);
    if (!(f = fopen(tmp, "w"))) {
        sd_log_fault(SD_F_STATE, "reports: %s: %s", tmp, strerror(errno));
        return;
    }
    if (tdm_write(f, path, lt, &wc, NULL, job->obs, (size_t)job->n, &terr) < 0)
        sd_log(LOG_WARNING, "reports: TDM export: %s", terr.msg);
    if (fclose(f) != 0 || rename(tmp, path) != 0)
        sd_log_fault(SD_F_STATE, "reports: %s: %s", path, strerror(errno));
}

void
sd_worker_estimate(sd_job *job, const sc_leap_table *lt)
{
    est_ctx *e = calloc(1, sizeof(*e));
    const sc_obs *ob = job->obs;
    double span, half;
    sc_traj_node *nodes = NULL;
    unsigned char *edit = NULL;
    int n_nodes, st;
    sc_epoch t0;
    job->why = "";
    if (!e || job->n < 2) {
        job->rec.status = e ? SC_ENODATA : SC_EFULL;
        free(e);
        return;
    }
    span = sc_time_diff(ob[job->n - 1].t, ob[0].t);
    half = 0.5 * span + 60.0;
    t0 = sc_time_add(ob[0].t, 0.5 * span);
    st = sc_station_init(&e->st, job->par.lat_deg * SC_DEG_RAD, job->par.lon_deg * SC_DEG_RAD,
                         job->par.h_m, 0.0, 0.0);
    if (st >= 0)
        st = sc_iframe_init(&e->fr, lt, t0, 0.0, 0.0, 0.0, models_frame_models[0], -half, half);
    if (st >= 0)
        st = models_force_setup(job->par.gravity,
                                job->par.sun_moon && job->par.gravity != MODELS_TWO_BODY,
                                &e->fr, &e->field, &e->fm, -half, half);
    set_estimator(e, &job->par);
    n_nodes = (int)(2.0 * half / 5.0) + 64;
    if (st >= 0 && !(nodes = malloc((size_t)n_nodes * sizeof(*nodes))))
        st = SC_EFULL;
    edit = st >= 0 ? calloc((size_t)job->n, 1) : NULL;
    if (st >= 0) {
        st = sc_estimate(&e->ec, &e->st, &e->fr, ob, (int)job->n, NULL, nodes, n_nodes, edit,
                         &e->res);
        job->why = e->res.why ? e->res.why : "";
    }
    fill_record(job, e, st);
    if (job->par.report_dir[0])
        write_pass_report(job, e, st, edit, lt);
    free(edit);
    free(nodes);
    free(e);
}

static void *
thread_main(void *arg)
{
    (void)arg;
    pthread_mutex_lock(&W.mu);
    for (;;) {
        sd_job job;
        uint64_t one = 1;
        double t;
        while (!W.stop && W.in_n == 0)
            pthread_cond_wait(&W.cv, &W.mu);
        if (W.stop)
            break;
        job = W.in[W.in_head];
        W.in_head = (W.in_head + 1) % W.depth;
        W.in_n--;
        W.active = 1;
        pthread_mutex_unlock(&W.mu);
        t = now_s();
        W.fn(&job, W.lt);
        job.run_s = now_s() - t;
        pthread_mutex_lock(&W.mu);
        /* out has room: at most depth jobs exist (queued + running + done) */
        W.out[(W.out_head + W.out_n) % W.depth] = job;
        W.out_n++;
        W.active = 0;
        if (write(W.efd, &one, sizeof(one)) < 0 && errno != EAGAIN)
            sd_log(LOG_ERR, "worker: eventfd: %s", strerror(errno));
    }
    pthread_mutex_unlock(&W.mu);
    return NULL;
}

int
sd_worker_init(int depth, sd_worker_fn fn, const sc_leap_table *lt)
{
    memset(&W, 0, sizeof(W));
    W.efd = -1;
    W.depth = depth;
    W.fn = fn ? fn : sd_worker_estimate;
    W.lt = lt;
    W.in = calloc((size_t)depth, sizeof(*W.in));
    W.out = calloc((size_t)depth, sizeof(*W.out));
    W.efd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (!W.in || !W.out || W.efd < 0) {
        sd_worker_fini();
        return -1;
    }
    pthread_mutex_init(&W.mu, NULL);
    pthread_cond_init(&W.cv, NULL);
    if (pthread_create(&W.th, NULL, thread_main, NULL) != 0) {
        sd_worker_fini();
        return -1;
    }
    W.running = 1;
    return 0;
}

void
sd_worker_fini(void)
{
    if (W.running) {
        pthread_mutex_lock(&W.mu);
        W.stop = 1;
        pthread_cond_signal(&W.cv);
        pthread_mutex_unlock(&W.mu);
        pthread_join(W.th, NULL);
        pthread_mutex_destroy(&W.mu);
        pthread_cond_destroy(&W.cv);
        W.running = 0;
    }
    if (W.efd >= 0)
        close(W.efd);
    free(W.in);
    free(W.out);
    memset(&W, 0, sizeof(W));
    W.efd = -1;
}

int
sd_worker_submit(const sd_job *job)
{
    int st = -1;
    pthread_mutex_lock(&W.mu);
    /* bounded: queued + running + finished-but-not-taken <= depth */
    if (W.in_n + W.active + W.out_n < W.depth) {
        W.in[(W.in_head + W.in_n) % W.depth] = *job;
        W.in_n++;
        pthread_cond_signal(&W.cv);
        st = 0;
    }
    pthread_mutex_unlock(&W.mu);
    return st;
}

int
sd_worker_result(sd_job *job)
{
    int got = 0;
    pthread_mutex_lock(&W.mu);
    if (W.out_n > 0) {
        *job = W.out[W.out_head];
        W.out_head = (W.out_head + 1) % W.depth;
        W.out_n--;
        got = 1;
    }
    pthread_mutex_unlock(&W.mu);
    return got;
}

int
sd_worker_fd(void)
{
    return W.efd;
}

void
sd_worker_ack(void)
{
    uint64_t v;
    if (W.efd >= 0 && read(W.efd, &v, sizeof(v)) < 0 && errno != EAGAIN)
        sd_log(LOG_ERR, "worker: eventfd read: %s", strerror(errno));
}

int
sd_worker_busy(void)
{
    int n;
    pthread_mutex_lock(&W.mu);
    n = W.in_n + W.active + W.out_n;
    pthread_mutex_unlock(&W.mu);
    return n;
}
