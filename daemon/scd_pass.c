/*
 * scd_pass.c - pass detection, the bounded pass buffers, and the hand-off
 * to the worker and back (scd_pass.h).
 *
 * Buffers: worker_queue + 1 of max_pass_points observations each, made at
 * start-up.  One is being filled; the others belong to passes queued in
 * the worker.  A pass that finds no free buffer (cannot happen while the
 * worker queue bounds the jobs, but checked) or no room in the queue is
 * recorded as not estimated and counted: it is never silently lost.
 * The buffers are anonymous mappings; a buffer given back has its pages
 * returned to the system (madvise MADV_DONTNEED), so the resident memory
 * is that of the passes in hand, not the largest passes ever seen.
 */
#define _DEFAULT_SOURCE /* MAP_ANONYMOUS, madvise */
#include "scd_pass.h"

#include "scd_camp.h"
#include "scd_eop.h"
#include "scd_met.h"
#include "scd_net.h"
#include "scd_points.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "scd_fuse.h"
#include "scd_log.h"
#include "scd_state.h"
#include "scd_worker.h"
#include "scd_writeback.h"
#include "selfcal/constants.h"
#include "selfcal/passdet.h"
#include "selfcal/status.h"

static struct {
    const scd_config *conf;
    sc_passdet pd;
    int n_buf;
    sc_obs **buf;
    int *buf_busy;
    long *buf_used;             /* samples written into each buffer */
    size_t buf_bytes;
    int cur;                    /* buffer being filled, -1 none */
    long n, cap;
    int overflow;               /* this pass hit the cap */
    int taint;                  /* SCD_TAINT_* of the pass being filled */
    int corr_wait;              /* SCD_WB_C_* at its start */
    int *buf_taint;             /* ... and of the pass in each buffer */
    double step_s;              /* the last host clock step */
    double c[SCD_NC];           /* corrections when the pass began */
    scd_pass_status st;
} P;

int
scd_pass_init(const scd_config *c)
{
    int i;
    memset(&P, 0, sizeof(P));
    P.conf = c;
    P.cur = -1;
    P.cap = c->max_pass_points;
    P.n_buf = c->worker_queue + 1;
    if (sc_passdet_init(&P.pd, &c->pass) < 0)
        return -1;
    P.buf = calloc((size_t)P.n_buf, sizeof(*P.buf));
    P.buf_busy = calloc((size_t)P.n_buf, sizeof(*P.buf_busy));
    P.buf_taint = calloc((size_t)P.n_buf, sizeof(*P.buf_taint));
    P.buf_used = calloc((size_t)P.n_buf, sizeof(*P.buf_used));
    if (!P.buf || !P.buf_busy || !P.buf_taint || !P.buf_used)
        return -1;
    P.buf_bytes = (size_t)P.cap * sizeof(sc_obs);
    for (i = 0; i < P.n_buf; i++) {
        void *m = mmap(NULL, P.buf_bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                       -1, 0);
        if (m == MAP_FAILED)
            return -1;
        P.buf[i] = m;
    }
    return 0;
}

void
scd_pass_fini(void)
{
    int i;
    for (i = 0; P.buf && i < P.n_buf; i++)
        if (P.buf[i])
            munmap(P.buf[i], P.buf_bytes);
    free(P.buf);
    free(P.buf_used);
    free(P.buf_busy);
    free(P.buf_taint);
    memset(&P, 0, sizeof(P));
}

void
scd_pass_conf(const scd_config *c)
{
    P.conf = c;
    /* the detector's limits: applied when no pass is open, so a pass is
     * judged by one set of rules */
    if (!P.pd.active)
        sc_passdet_init(&P.pd, &c->pass);
}

static void
fill_est_params(scd_est_params *p, const scd_config *c)
{
    p->lat_deg = c->lat_deg; p->lon_deg = c->lon_deg; p->h_m = c->h_m;
    p->gravity = c->gravity; p->sun_moon = c->sun_moon; p->light_time = c->light_time;
    p->estimate_dt = c->estimate_dt; p->weights_from_data = c->weights_from_data;
    p->max_iter = c->max_iter;
    memcpy(p->sigma, c->sigma, sizeof(p->sigma));
    p->edit_k = c->edit_k;
    p->normal_point_s = c->normal_point_s;
    p->normal_point_min_obs = c->normal_point_min_obs;
    /* the preprocessing as configured now: a reload changes the next
     * pass, not this one */
    p->prep_enable = c->prep_enable;
    p->prep = c->prep;
    p->camp_bin_s = c->camp_enable ? c->camp_bin_s : 0.0;
    /* the latest pass's report where selfcalctl points to it */
    p->report_keep = c->reports_keep;
    if (snprintf(p->report_dir, sizeof(p->report_dir), "%s/reports", c->state_dir) >=
        (int)sizeof(p->report_dir))
        p->report_dir[0] = '\0';
}

/* the Earth orientation at mid-pass (the record keeps what was used) */
static void
pass_eop(const sc_pass_info *info, scd_pass_rec *r)
{
    scd_eop_used u;
    sc_epoch mid = info->t_start;
    mid.f += 0.5 * sc_time_diff(info->t_end, info->t_start);
    scd_eop_get(mid, &u);
    r->eop[0] = u.dut1_s;
    r->eop[1] = u.xp_rad;
    r->eop[2] = u.yp_rad;
    r->eop_quality = u.quality;
}

/* the satellite of a pass: the configured one, else the units' designation */
static int
pass_target(const sc_pass_info *info)
{
    return P.conf->camp_target >= 0 ? P.conf->camp_target : info->target;
}

/* the meteorology the pass used into its record */
static void
rec_met(scd_pass_rec *r, const scd_met_used *u)
{
    r->met[0] = u->p_hpa;
    r->met[1] = u->t_c;
    r->met[2] = u->rh_percent;
    r->met_source = u->source;
    r->met_age_s = u->age_s;
    r->met_n = u->n;
}

static void
record_unestimated(const sc_pass_info *info, const double c[SCD_NC], const scd_met_used *mu)
{
    scd_pass_rec r;
    memset(&r, 0, sizeof(r));
    r.t_start = info->t_start;
    r.t_end = info->t_end;
    r.n = info->n;
    r.max_el_rad = info->max_el_rad;
    r.quality = info->quality;
    r.end_reason = info->end_reason;
    r.status = SCD_PASS_NOT_ESTIMATED;
    r.agree = -1;
    r.taint = P.taint;
    r.target = pass_target(info);
    pass_eop(info, &r);
    rec_met(&r, mu);
    memcpy(r.c, c, sizeof(r.c));
    scd_state_add_pass(&r);
    P.st.passes_unusable++;
    scd_log(LOG_INFO, "pass %ld: %s (%ld samples, max el %.1f deg, ended by %s): not estimated",
           r.id, sc_pass_quality_text(info->quality), info->n, info->max_el_rad / SC_DEG_RAD,
           sc_pass_end_text(info->end_reason));
}

/* buffer i free again; the pages it used go back to the system (they are
 * zero-filled on the next touch) */
static void
release_buf(int i)
{
    size_t pg = (size_t)sysconf(_SC_PAGESIZE), len;
    if (i < 0 || i >= P.n_buf)
        return;
    len = (size_t)P.buf_used[i] * sizeof(sc_obs);
    len = (len + pg - 1) / pg * pg;
    if (len > P.buf_bytes)
        len = P.buf_bytes;
    if (len > 0 && madvise(P.buf[i], len, MADV_DONTNEED) != 0)
        scd_log(LOG_DEBUG, "pass buffer: madvise: %s", strerror(errno));
    P.buf_used[i] = 0;
    P.buf_busy[i] = 0;
}

static void
release_cur(void)
{
    if (P.cur >= 0)
        release_buf(P.cur);
    P.cur = -1;
}

static void
pass_ended(const sc_pass_info *info)
{
    scd_job job;
    scd_met_used mu;
    int link_only = info->quality == SC_PASS_TOO_LOW && P.conf->camp_enable &&
                    info->max_el_rad >= P.conf->camp_link_min_el_rad;
    P.st.passes_ended++;
    scd_met_for_pass(&mu);
    if (mu.source == SCD_MET_STALE_REFUSED)
        P.taint |= SCD_TAINT_MET;
    if ((info->quality != SC_PASS_USABLE && !link_only) || P.cur < 0) {
        record_unestimated(info, P.c, &mu);
        release_cur();
        return;
    }
    memset(&job, 0, sizeof(job));
    job.info = *info;
    job.obs = P.buf[P.cur];
    job.n = P.n;
    job.buf = P.cur;
    job.link_only = link_only;
    P.buf_taint[P.cur] = P.taint;
    memcpy(job.c, P.c, sizeof(job.c));
    fill_est_params(&job.par, P.conf);
    job.met = mu;
    scd_met_apply(&mu, &job.par.prep.prep.refr.atmos);
    job.par.n_history = scd_fuse_history(job.par.history, SCD_FUSE_HISTORY);
    {
        scd_pass_rec tmp;
        memset(&tmp, 0, sizeof(tmp));
        pass_eop(info, &tmp);
        memcpy(job.par.eop, tmp.eop, sizeof(job.par.eop));
        job.eop_quality = tmp.eop_quality;
    }
    if (scd_worker_submit(&job) < 0) {
        scd_log_fault(SCD_F_QUEUE_FULL, "pass ended while the estimator queue is full");
        record_unestimated(info, P.c, &mu);
        release_cur();
        return;
    }
    P.cur = -1;  /* the buffer now belongs to the job */
}

static void
pass_started(void)
{
    int i;
    P.n = 0;
    P.overflow = 0;
    P.taint = 0;
    P.cur = -1;
    scd_met_pass_begin();
    for (i = 0; i < P.n_buf; i++)
        if (!P.buf_busy[i]) {
            P.buf_busy[i] = 1;
            P.cur = i;
            break;
        }
    if (P.cur < 0)
        scd_log_fault(SCD_F_QUEUE_FULL, "no free pass buffer: this pass is not kept");
    P.corr_wait = scd_writeback_corrections(P.c);
    if (P.corr_wait != SCD_WB_C_KNOWN)
        P.taint |= SCD_TAINT_CORR;
}

void
scd_pass_corrections_known(const double c[SCD_NC])
{
    if (!P.pd.active || P.corr_wait == SCD_WB_C_KNOWN)
        return;
    memcpy(P.c, c, sizeof(P.c));
    /* never read before: nothing was written since, so these were in
     * force all along; a write in flight: the pass may hold both */
    if (P.corr_wait == SCD_WB_C_UNKNOWN) {
        P.taint &= ~SCD_TAINT_CORR;
        scd_log(LOG_INFO, "pass in progress: the unit's corrections now known, in force since "
               "its start");
    }
    P.corr_wait = SCD_WB_C_KNOWN;
}

static void
keep(const scd_sample *s)
{
    if (P.cur < 0)
        return;
    /* a tag equal to the previous one (a unit that repeats a frame: the
     * detector lets equal tags through) would make the whole pass
     * unusable to the estimator: the repeat is dropped and counted */
    if (P.n > 0 && sc_time_diff(s->obs.t, P.buf[P.cur][P.n - 1].t) <= 0.0) {
        P.st.rejected++;
        return;
    }
    if (P.n >= P.cap) {
        if (!P.overflow)
            scd_log_fault(SCD_F_PASS_OVERFLOW, "pass longer than max_pass_points = %ld: "
                         "the rest is not kept", P.cap);
        P.overflow = 1;
        return;
    }
    P.buf[P.cur][P.n++] = s->obs;
    P.buf_used[P.cur] = P.n;
}

void
scd_pass_feed(void *ctx, const scd_sample *s)
{
    sc_pass_info ended;
    int r;
    (void)ctx;
    P.st.samples++;
    if (s->resync) {
        /* the units' clock went back (a jump the merge confirmed): the
         * open pass ends before it and the detector starts afresh, as
         * after a host clock step; a pass made of the new times follows */
        if (P.pd.active)
            scd_log(LOG_WARNING, "the units' time tags went back: the pass in progress ends "
                   "here");
        scd_pass_flush();
        sc_passdet_init(&P.pd, &P.conf->pass);
    }
    /* a sample without angles cannot say where the radar points */
    if (s->obs.flags & SC_OBS_NO_ANGLES)
        return;
    r = sc_passdet_feed(&P.pd, s->obs.t, s->obs.el_rad, s->tracking, s->target, &ended);
    if (r < 0) {
        P.st.rejected++;
        scd_log_fault(SCD_F_TIME_ORDER, "sample refused by the pass detector (time going "
                     "backwards or NaN)");
        return;
    }
    if (r & SC_PASSDET_ENDED)
        pass_ended(&ended);
    if (r & SC_PASSDET_STARTED)
        pass_started();
    if (r & SC_PASSDET_IN_PASS)
        keep(s);
}

void
scd_pass_flush(void)
{
    sc_pass_info ended;
    if (sc_passdet_flush(&P.pd, &ended) & SC_PASSDET_ENDED)
        pass_ended(&ended);
}

void
scd_pass_clock_step(double jump_s)
{
    P.step_s = jump_s;
    if (P.pd.active) {
        P.taint |= SCD_TAINT_CLOCK;
        scd_log(LOG_WARNING, "host clock stepped by %+.3f s during a pass: the pass ends "
               "here and will not be fused (no correction from it)", jump_s);
        scd_pass_flush();
    }
    sc_passdet_init(&P.pd, &P.conf->pass);
}

/* the pass's campaign points to disk (before its record: a record never
 * names points that are not there) and to memory; the worker's arrays
 * are freed here */
static void
keep_points(scd_job *job, scd_pass_rec *r)
{
    scd_points_pass pp;
    r->points = 0;
    /* a tainted pass (the host clock stepped during it) stays out of the
     * campaign as it stays out of the fusion */
    if (job->pts && job->n_pts > 0 && P.conf->camp_enable && !r->taint) {
        memset(&pp, 0, sizeof(pp));
        pp.id = r->id;
        pp.target = r->target;
        pp.link_only = r->link_only;
        pp.t_start = r->t_start;
        pp.t_end = r->t_end;
        pp.max_el_rad = r->max_el_rad;
        memcpy(pp.c, r->c, sizeof(pp.c));
        pp.n = job->n_pts;
        pp.obs = job->pts;
        pp.sigma = job->pts_sigma;
        pp.refr_de = job->pts_refr_de;
        pp.e0_rad = job->pts_e0;
        r->points = scd_points_store(&pp) == 0;
        scd_net_pass(&pp, r);
        scd_points_prune(r->t_end, P.conf->camp_span_days * 86400.0,
                         P.conf->camp_keep_days * 86400.0);
    }
    free(job->pts);
    free(job->pts_sigma);
    free(job->pts_refr_de);
    job->pts_refr_de = NULL;
    job->pts = NULL;
    job->pts_sigma = NULL;
}

static void
job_done(scd_job *job)
{
    scd_pass_rec *r = &job->rec;
    double chi2 = 0;
    int outcome;
    r->t_start = job->info.t_start;
    r->t_end = job->info.t_end;
    r->n = job->info.n;
    r->max_el_rad = job->info.max_el_rad;
    r->quality = job->info.quality;
    r->end_reason = job->info.end_reason;
    memcpy(r->c, job->c, sizeof(r->c));
    r->taint = P.buf_taint[job->buf];
    r->target = pass_target(&job->info);
    r->link_only = job->link_only;
    memcpy(r->eop, job->par.eop, sizeof(r->eop));
    r->eop_quality = job->eop_quality;
    rec_met(r, &job->met);
    if (!job->buf_held)  /* else given back when the report is written */
        release_buf(job->buf);
    P.st.last_run_s = job->run_s;
    /* the id the record will get, for the fusion's bookkeeping */
    r->id = scd_state_n_passes() ? scd_state_pass(scd_state_n_passes() - 1)->id + 1 : 1;
    if (r->link_only) {
        /* its campaign points are what it is for: a single-pass solve that
         * fails (too low to determine the biases alone) is no fault */
        P.st.passes_estimated++;
        r->agree = -1;
        outcome = -1;
        if (r->status < 0)
            scd_log(LOG_INFO, "pass %ld: too low to be estimated alone: %s", r->id,
                   job->why && job->why[0] ? job->why : sc_strerror(r->status));
    } else if (r->status < 0) {
        scd_log_fault(SCD_F_ESTIMATE, "pass %ld: estimation failed: %s%s%s", r->id,
                     sc_strerror(r->status), job->why && job->why[0] ? ": " : "",
                     job->why ? job->why : "");
        r->agree = -1;
        outcome = -1;
    } else if (r->taint) {
        P.st.passes_estimated++;
        r->agree = -1;
        outcome = -1;
    } else {
        outcome = scd_fuse_add(r, &chi2);
        P.st.passes_estimated++;
        if (outcome == SC_FUSE_FLAGGED)
            scd_log_fault(SCD_F_INCONSISTENT, "pass %ld disagrees with the fused estimate "
                         "(chi2 %.1f): held, not merged", r->id, chi2);
    }
    keep_points(job, r);
    scd_state_add_pass(r);
    if (r->link_only)
        scd_log(LOG_NOTICE, "pass %ld: satellite %d, max el %.1f deg (below min_max_el_deg): "
               "%d campaign points kept for linking, not estimated alone", r->id, r->target,
               r->max_el_rad / SC_DEG_RAD, job->n_pts);
    else if (r->status >= 0)
        scd_log(LOG_NOTICE, "pass %ld: bias range %+.3f m az %+.5f mrad el %+.5f mrad "
               "(+- %.3f, %.5f, %.5f), %.0f ms, fusion: %s", r->id, r->b[0], r->b[1] * 1e3,
               r->b[2] * 1e3, r->sigma[0], r->sigma[1] * 1e3, r->sigma[2] * 1e3,
               job->run_s * 1e3,
               r->taint & SCD_TAINT_MET ? "not fused (stale meteorology, [met] fallback refuse)"
               : r->taint & SCD_TAINT_CORR ? "not fused (the corrections in force were not known)"
               : r->taint ? "not fused (host clock stepped during the pass)"
               : outcome == SC_FUSE_FLAGGED ? "flagged" : "merged");
    if (outcome >= 0 && !P.conf->camp_enable)
        scd_writeback_consider();
    if (r->points)
        scd_camp_update();
}

void
scd_pass_results(void)
{
    scd_job job;
    int b;
    scd_worker_ack();
    while (scd_worker_result(&job))
        job_done(&job);
    while (scd_worker_released(&b))
        release_buf(b);
}

int
scd_pass_busy(void)
{
    return P.pd.active + scd_worker_busy();
}

void
scd_pass_get_status(scd_pass_status *s)
{
    *s = P.st;
    s->active = P.pd.active;
    s->n = P.pd.active ? P.pd.cur.n : 0;
    s->el_max_deg = P.pd.active ? P.pd.cur.max_el_rad / SC_DEG_RAD : 0;
}
