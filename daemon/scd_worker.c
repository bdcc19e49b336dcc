/*
 * scd_worker.c - the estimation thread and its bounded queues (scd_worker.h).
 *
 * The estimation is selfcal-replay's: the same library call,
 * sc_pass_solve (selfcal/passsolve.h), with T0 at mid-pass, the instant
 * inertial frame and force model over the pass +- 60 s.  With [pipeline]
 * enable (the default) the preprocessing runs before each solve, in
 * rounds until the biases settle; a long pass (more than [estimator]
 * normal_point_min_obs samples) is solved from its normal points
 * ([estimator] normal_point_s).  The reduced bias information (orbit
 * eliminated) goes to the fusion.
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_worker.h"

#include <dirent.h>
#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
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

#include "jsonw.h"
#include "models.h"
#include "pipeline.h"
#include "report.h"
#include "tdm.h"
#include "scd_log.h"
#include "selfcal/constants.h"
#include "selfcal/estimate.h"
#include "selfcal/npoint.h"
#include "selfcal/selfcal.h"
#include "selfcal/status.h"

static struct {
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int running, stop;
    int depth;
    scd_job *in, *out;        /* rings of depth */
    int *rel, rel_head, rel_n;  /* pass buffers given back (depth + 1) */
    int in_head, in_n, out_head, out_n, active;
    int efd;
    scd_worker_fn fn;
    const sc_leap_table *lt;
} W;

/* everything one solve needs, off the stack (the worker is one thread) */
typedef struct {
    sc_station st;
    sc_iframe fr;
    sc_gravity_field field;
    sc_force_model fm;
    sc_est_config ec;
    sc_pass_config pc;
    sc_pass_result res;
} est_ctx;

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
set_estimator(est_ctx *e, const scd_est_params *p)
{
    sc_est_config *ec = &e->ec;
    sc_est_defaults(ec);
    ec->force = &e->fm;
    ec->prop.method = p->gravity == MODELS_TWO_BODY ? SC_PROP_TWO_BODY : SC_PROP_RKF78;
    ec->prop.gm_m3_s2 = models_gm(p->gravity);
    ec->prop.step_s = 5.0;    /* selfcal-replay's --step default (RKF: the
                                 first step), so that both give one answer */
    ec->obs.light_time = p->light_time;
    ec->sigma_range_m = p->sigma[0];
    ec->sigma_az_rad = p->sigma[1];
    ec->sigma_el_rad = p->sigma[2];
    ec->weights_from_data = p->weights_from_data;
    ec->estimate_dt = p->estimate_dt;
    ec->edit_k = p->edit_k;
    ec->max_iter = p->max_iter;
    /* what the tags refer to: [timetag] tag (default receive), as
     * selfcal-replay takes it from its configuration */
    ec->obs.tag_ref = p->prep.prep.time.tag_ref;
    sc_pass_defaults(&e->pc);
    if (p->prep_enable)
        pipeline_pass_config(&p->prep, &e->pc);
    else
        e->pc.prep_enable = 0;
    e->pc.npoint_bin_s = p->normal_point_s;
    e->pc.npoint_min_obs = p->normal_point_min_obs;
}

/*
 * The campaign's points of the pass: what the last solve saw (the
 * preprocessed pass above the cut-off, refraction removed), as normal
 * points of par.camp_bin_s with sigmas sigma / sqrt(samples) from the
 * configured per-sample sigmas; when the solve already saw normal points
 * of that kind, those.  A solve that failed leaves what the preprocessing
 * gave.  Nothing formed: job->pts NULL (the campaign goes without it).
 */
static void
campaign_points(scd_job *job, const est_ctx *e)
{
    const sc_pass_result *r = &e->res;
    const double sg[3] = {e->ec.sigma_range_m, e->ec.sigma_az_rad, e->ec.sigma_el_rad};
    const sc_obs *src = r->solved ? r->solved : r->prepped;
    int n = r->solved ? r->n_solved : (int)job->n, i, k, n_out = 0;
    job->pts = NULL;
    job->pts_sigma = NULL;
    job->n_pts = 0;
    if (job->par.camp_bin_s <= 0 || !src || n < 1)
        return;
    if (r->solved && r->n_np > 0) {
        /* normal points already: the solve's weights */
        double f[3] = {r->np_nominal[0], r->np_nominal[1], r->np_nominal[1]};
        if (!(job->pts = malloc((size_t)n * sizeof(*job->pts))) ||
            !(job->pts_sigma = malloc((size_t)n * sizeof(*job->pts_sigma))))
            goto oom;
        memcpy(job->pts, src, (size_t)n * sizeof(*job->pts));
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++)
                job->pts_sigma[i][k] = sg[k] / sqrt(f[k] > 0 ? f[k] : 1.0);
        job->n_pts = n;
        return;
    }
    {
        sc_npoint_config nc;
        sc_npoint_stats ns;
        sc_npoint_info *info = malloc((size_t)n * sizeof(*info));
        sc_npoint_bin *work = malloc((size_t)n * sizeof(*work));
        job->pts = malloc((size_t)n * sizeof(*job->pts));
        job->pts_sigma = malloc((size_t)n * sizeof(*job->pts_sigma));
        if (!info || !work || !job->pts || !job->pts_sigma) {
            free(info), free(work);
            goto oom;
        }
        sc_npoint_defaults(&nc);
        nc.bin_s = job->par.camp_bin_s;
        memcpy(nc.sigma, sg, sizeof(nc.sigma));
        if (sc_npoint_make(&nc, src, n, job->pts, info, work, n, &n_out, &ns) < 0)
            n_out = 0;
        for (i = 0; i < n_out; i++)
            for (k = 0; k < 3; k++)
                /* a channel not formed is flagged; its sigma only has to be
                 * positive */
                job->pts_sigma[i][k] = info[i].sigma[k] > 0 ? info[i].sigma[k] : sg[k];
        free(info), free(work);
        job->n_pts = n_out;
        if (n_out > 0)
            return;
    }
oom:
    free(job->pts), free(job->pts_sigma);
    job->pts = NULL;
    job->pts_sigma = NULL;
    job->n_pts = 0;
}

/*
 * The derivatives of the refraction removed from each campaign point with
 * respect to the apparent elevation (the campaign's refraction coupling,
 * campaign.h), by central differences (h = 2e-4 rad) of the ray-trace
 * table of the pass's atmosphere (whatever model removed it: the
 * coupling is a first-order correction, and the formula model's bending
 * differs from the trace by ~0.1 mrad at 20-45 deg); the apparent
 * elevation is the point's plus its bending.  Points below the table
 * (3 deg) get zero.  Without refraction in the pipeline: none.
 */
static void
campaign_refr_de(scd_job *job, const est_ctx *e)
{
    sc_refr_table *t;
    const double h = 2e-4;
    int i;
    job->pts_refr_de = NULL;
    job->pts_e0 = e->res.prep_el_bias_rad;
    if (!job->pts || job->n_pts < 1 || !job->par.prep_enable || !job->par.prep.prep.refr.enable)
        return;
    if (!(t = malloc(sizeof(*t))) || sc_refr_table_init(&job->par.prep.prep.refr.atmos, t) < 0 ||
        !(job->pts_refr_de = malloc((size_t)job->n_pts * sizeof(*job->pts_refr_de)))) {
        free(t);
        return;
    }
    for (i = 0; i < job->n_pts; i++) {
        const sc_obs *o = &job->pts[i];
        double el = o->el_rad, rg = o->range_m > 2e5 ? o->range_m : 2e5, eg, rgeo, e1, r1, e2, r2;
        job->pts_refr_de[i][0] = job->pts_refr_de[i][1] = 0.0;
        /* the apparent elevation: the point's (refraction removed) plus
         * its bending, one fixed-point step */
        if (sc_refr_correct_ray(t, el, rg, &eg, &rgeo) == SC_OK)
            el += el - eg;
        if (el - h < SC_REFR_MIN_EL_RAD || el + h > 1.5707963267948966 ||
            sc_refr_correct_ray(t, el - h, rg, &e1, &r1) != SC_OK ||
            sc_refr_correct_ray(t, el + h, rg, &e2, &r2) != SC_OK)
            continue;
        /* B = E - e_geo, D = R - r_geo at the same apparent range */
        job->pts_refr_de[i][0] = ((rg - r2) - (rg - r1)) / (2 * h);
        job->pts_refr_de[i][1] = ((el + h - e2) - (el - h - e1)) / (2 * h);
    }
    free(t);
}

static void
fill_record(scd_job *job, const est_ctx *e, int status)
{
    const sc_est_result *r = &e->res.est;
    double lam[SC_NP_MAX][SC_NP_MAX];
    scd_pass_rec *rec = &job->rec;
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

/* what one estimation allocates: sc_pass_solve's workspace */
typedef struct {
    void *buf;
    size_t size;
} est_work;

static void
work_free(est_work *w)
{
    free(w->buf);
    w->buf = NULL;
}

/* a file under dir written whole under a temporary name, then renamed */
static FILE *
open_tmp(const char *dir, const char *name, char *path, size_t np, char *tmp, size_t nt)
{
    FILE *f;
    snprintf(path, np, "%s/%s", dir, name);
    snprintf(tmp, nt, "%s.tmp", path);
    if (!(f = fopen(tmp, "w")))
        scd_log_fault(SCD_F_STATE, "reports: %s: %s", tmp, strerror(errno));
    return f;
}

static void
close_tmp(FILE *f, const char *path, const char *tmp, int ok)
{
    /* a file that could not be written whole (a full disk) never replaces
     * the previous one, and its temporary does not stay behind */
    int bad = ferror(f) || !ok;
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        scd_log_fault(errno == ENOSPC || errno == EDQUOT ? SCD_F_DISK_FULL : SCD_F_STATE,
                     "reports: %s not replaced: %s", path, bad && errno == 0 ? "write failed"
                     : strerror(errno));
        unlink(tmp);
    }
}

/*
 * The pipeline's statistics next to the report: preprocessing.json holds
 * the schema head (docs/report-schema.md) and {"preprocessing": ...} in
 * the form of selfcal-replay --json's member of that name (report_input
 * has no place for them; {"enabled": false} without the pipeline).
 */
static void
write_prep_json(const scd_job *job, const est_ctx *e, const char *dir)
{
    char path[700], tmp[720];
    jsonw jw;
    FILE *f = open_tmp(dir, "preprocessing.json", path, sizeof(path), tmp, sizeof(tmp));
    if (!f)
        return;
    jsonw_init(&jw, f);
    jsonw_object(&jw, NULL);
    report_json_head(&jw, "daemon-preprocessing");
    if (job->par.prep_enable) {
        pipeline_json_result(&jw, "preprocessing", &e->res, &e->pc);
    } else {
        jsonw_object(&jw, "preprocessing");
        jsonw_bool(&jw, "enabled", 0);
        jsonw_end(&jw);
    }
    pipeline_json_npoints(&jw, &e->res, &e->pc, job->n);
    jsonw_end(&jw);
    fputc('\n', f);
    close_tmp(f, path, tmp, 1);
}

/* a name of the archive ("pass-YYYYmmddTHHMMSSZ") */
static int
archive_entry(const struct dirent *d)
{
    return !strncmp(d->d_name, "pass-", 5) && strlen(d->d_name) == 21;
}

/* remove an archived pass's directory and the files in it */
static void
remove_archived(const char *dir)
{
    char path[1100];
    DIR *dp = opendir(dir);
    struct dirent *d;
    if (dp) {
        while ((d = readdir(dp)))
            if (d->d_name[0] != '.' && snprintf(path, sizeof(path), "%s/%s", dir, d->d_name) <
                                           (int)sizeof(path))
                unlink(path);
        closedir(dp);
    }
    if (rmdir(dir) < 0)
        scd_log(LOG_WARNING, "reports: cannot remove %s: %s", dir, strerror(errno));
}

/*
 * The report just written kept: report_dir/archive/pass-<start, UTC>/
 * holds hard links to the files of latest/ (which are replaced by rename,
 * so the links keep this pass's), no copy; the oldest beyond keep are
 * removed (names sort by time).  keep 0: nothing archived.
 */
int
scd_worker_archive_name(sc_epoch t_start, char *buf, size_t n)
{
    sc_civil u;
    if (sc_time_to_utc(NULL, t_start, &u) != SC_OK)
        return -1;
    return snprintf(buf, n, "pass-%04d%02d%02dT%02d%02d%02dZ", u.year % 10000, u.month % 100,
                    u.day % 100, u.hour % 100, u.minute % 100, (int)u.second % 100) < (int)n ? 0 : -1;
}

static void
archive_report(const scd_job *job, const char *latest)
{
    char arch[600], name[32], dir[700], a[1100], b[1100];
    struct dirent **names = NULL, *d;
    DIR *dp;
    int n, i;
    if (job->par.report_keep <= 0 || scd_worker_archive_name(job->info.t_start, name, sizeof(name)) < 0)
        return;
    snprintf(arch, sizeof(arch), "%s/archive", job->par.report_dir);
    snprintf(dir, sizeof(dir), "%s/%s", arch, name);
    if ((mkdir(arch, 0750) < 0 && errno != EEXIST) || (mkdir(dir, 0750) < 0 && errno != EEXIST)) {
        scd_log_fault(SCD_F_STATE, "reports: cannot create %s: %s", dir, strerror(errno));
        return;
    }
    if (!(dp = opendir(latest)))
        return;
    while ((d = readdir(dp))) {
        if (d->d_name[0] == '.' || strstr(d->d_name, ".tmp"))
            continue;
        if (snprintf(a, sizeof(a), "%s/%s", latest, d->d_name) >= (int)sizeof(a) ||
            snprintf(b, sizeof(b), "%s/%s", dir, d->d_name) >= (int)sizeof(b))
            continue;
        unlink(b);
        if (link(a, b) < 0)
            scd_log(LOG_WARNING, "reports: cannot archive %s: %s", a, strerror(errno));
    }
    closedir(dp);
    if ((n = scandir(arch, &names, archive_entry, alphasort)) < 0)
        return;
    for (i = 0; i < n; i++) {
        if (i < n - job->par.report_keep &&
            snprintf(a, sizeof(a), "%s/%s", arch, names[i]->d_name) < (int)sizeof(a))
            remove_archived(a);
        free(names[i]);
    }
    free(names);
}

/*
 * The pass's report (support/report.c: report.json + report.html) of
 * the observations the solve saw (preprocessed when the pipeline is on),
 * the pipeline's statistics, and the raw pass as a CCSDS TDM, in
 * report_dir/latest (each file replaced whole: written under a temporary
 * name and renamed).  Failures are logged and counted, never fatal: the
 * pass record is what matters.
 */
static void
write_pass_report(const scd_job *job, const est_ctx *e, int st, const sc_leap_table *lt)
{
    char dir[600], path[700], tmp[720], msg[512];
    report_input in;
    tdm_write_config wc;
    tdm_error terr;
    FILE *f;
    int ok;
    snprintf(dir, sizeof(dir), "%s/latest", job->par.report_dir);
    if ((mkdir(job->par.report_dir, 0750) < 0 && errno != EEXIST) ||
        (mkdir(dir, 0750) < 0 && errno != EEXIST)) {
        scd_log_fault(SCD_F_STATE, "reports: cannot create %s: %s", dir, strerror(errno));
        return;
    }
    memset(&in, 0, sizeof(in));
    in.tool = "selfcald " SELFCAL_VERSION_STRING;
    in.source = job->par.prep_enable ? "live pass, preprocessed" : "live pass";
    in.lt = lt;
    in.station_llh[0] = job->par.lat_deg;
    in.station_llh[1] = job->par.lon_deg;
    in.station_llh[2] = job->par.h_m;
    in.st = &e->st;
    in.fr = &e->fr;
    in.ec = &e->ec;
    in.obs = e->res.solved;
    in.n = e->res.n_solved;
    in.res = &e->res.est;
    in.status = st;
    in.edit = e->res.edit;
    in.history = job->par.history;
    in.n_history = job->par.n_history;
    if (report_write(dir, &in, msg, sizeof(msg)) < 0)
        scd_log_fault(SCD_F_STATE, "reports: %s", msg);
    write_prep_json(job, e, dir);
    if (!job->obs) {
        scd_log(LOG_WARNING, "reports: no memory for the raw pass: no TDM export");
        return;
    }
    tdm_write_defaults(&wc);
    if (!(f = open_tmp(dir, "pass.tdm", path, sizeof(path), tmp, sizeof(tmp))))
        return;
    ok = tdm_write(f, path, lt, &wc, NULL, job->obs, (size_t)job->n, &terr) >= 0;
    if (!ok)
        scd_log(LOG_WARNING, "reports: TDM export: %s", terr.msg);
    close_tmp(f, path, tmp, ok);
    archive_report(job, dir);
}

/* the pipeline's statistics in one log line (pipeline_print_result's items) */
static void
log_prep(const scd_job *job)
{
    const sc_prep_stats *s = &job->prep_st;
    if (job->n_np > 0)
        scd_log(LOG_INFO, "pass: %d normal points of %.3g s from %ld samples (%d / %d per full "
               "bin, range / angles; short bins %d/%d, unfit %d/%d)", job->n_np,
               job->par.normal_point_s, job->n, job->np_nominal[0], job->np_nominal[1],
               job->np_st.n_short[0], job->np_st.n_short[1], job->np_st.n_unfit[0],
               job->np_st.n_unfit[1]);
    if (!job->par.prep_enable)
        return;
    scd_log(LOG_INFO, "pass: preprocessing %d round(s): %d of %d points usable; %d crossings "
           "of north, %d in the keyhole; noise %.3f m %.4f %.4f mrad; outliers replaced "
           "%d/%d/%d cut %d/%d/%d (R/A/E), test sigma the floor in %s%s%s%s; refraction max "
           "%.4f mrad %.3f m; %d below the cut-off", job->prep_rounds, s->n_usable, s->n_in,
           s->unwrap.n_crossings, s->unwrap.n_keyhole, s->noise.sigma_vd[0],
           s->noise.sigma_vd[1] * 1e3, s->noise.sigma_vd[2] * 1e3, s->outlier.n_replaced[0],
           s->outlier.n_replaced[1], s->outlier.n_replaced[2], s->outlier.n_cut[0],
           s->outlier.n_cut[1], s->outlier.n_cut[2],
           s->outlier.floor_active[0] ? "R" : "", s->outlier.floor_active[1] ? "A" : "",
           s->outlier.floor_active[2] ? "E" : "",
           s->outlier.floor_active[0] || s->outlier.floor_active[1]
           || s->outlier.floor_active[2] ? "" : "none",
           s->refr.max_del_rad * 1e3, s->refr.max_drange_m,
           s->cutoff.n_cut + s->cutoff.n_solve_cut);
}

/* the pass through sc_pass_solve in a workspace of its size; what it
 * says goes into the job */
static int
solve_pass(scd_job *job, est_ctx *e, est_work *w)
{
    const sc_pass_result *r = &e->res;
    int st, n = (int)job->n;
    w->size = sc_pass_work_size(&e->pc, &e->ec, job->obs, n);
    if (!w->size || !(w->buf = malloc(w->size)))
        return SC_EFULL;
    st = sc_pass_solve(&e->pc, &e->ec, &e->st, &e->fr, job->obs, n, w->buf, w->size, &e->res);
    job->why = r->why;
    job->prep_st = r->prep;
    job->prep_rounds = r->prep_rounds;
    job->n_np = r->n_np;
    job->np_st = r->np;
    job->np_nominal[0] = r->np_nominal[0];
    job->np_nominal[1] = r->np_nominal[1];
    return st;
}

/* a report still to write after the result has gone back.  The raw pass
 * it exports is the pass buffer itself: the result says the buffer is
 * still held (scd_job.buf_held), and the buffer goes back to scd_pass
 * through scd_worker_released once the report is written */
typedef struct {
    scd_job job;
    est_ctx *e;
    est_work w;
    int st;
} report_job;

static report_job *
keep_for_report(scd_job *job, est_ctx *e, est_work *w, int st)
{
    report_job *r = calloc(1, sizeof(*r));
    if (!r)
        return NULL;
    r->job = *job;
    r->e = e;
    r->w = *w;
    r->st = st;
    job->buf_held = 1;
    return r;
}

static void
report_stage(report_job *r, const sc_leap_table *lt)
{
    write_pass_report(&r->job, r->e, r->st, lt);
    work_free(&r->w);
    free(r->e);
    free(r);
#ifdef __GLIBC__
    malloc_trim(0);  /* what the pass left in the worker's arena goes back */
#endif
}

/* the estimation; what the report needs is returned (NULL: no report, or
 * nothing to report), everything else is freed */
static report_job *
estimate_stage(scd_job *job, const sc_leap_table *lt)
{
    report_job *r = NULL;
    est_ctx *e = calloc(1, sizeof(*e));
    est_work w;
    double half;
    int st;
    sc_epoch t0;
    job->why = "";
    job->buf_held = 0;
    job->prep_rounds = 0;
    job->n_np = 0;
    memset(&job->prep_st, 0, sizeof(job->prep_st));
    memset(&job->np_st, 0, sizeof(job->np_st));
    memset(&w, 0, sizeof(w));
    job->pts = NULL;
    job->pts_sigma = NULL;
    job->pts_refr_de = NULL;
    job->n_pts = 0;
    if (!e || job->n < 2) {
        job->rec.status = e ? SC_ENODATA : SC_EFULL;
        free(e);
        return NULL;
    }
    st = sc_pass_frame_span(job->obs, (int)job->n, &t0, &half);
    if (st >= 0)
        st = sc_station_init(&e->st, job->par.lat_deg * SC_DEG_RAD,
                             job->par.lon_deg * SC_DEG_RAD, job->par.h_m, 0.0, 0.0);
    if (st >= 0)
        st = sc_iframe_init(&e->fr, lt, t0, job->par.eop[0], job->par.eop[1], job->par.eop[2],
                            models_frame_models[0], -half, half);
    if (st >= 0)
        st = models_force_setup(job->par.gravity,
                                job->par.sun_moon && job->par.gravity != MODELS_TWO_BODY,
                                &e->fr, &e->field, &e->fm, -half, half);
    set_estimator(e, &job->par);
    if (job->link_only)
        /* a low pass: no solve cut-off of its own in the first round (the
         * default 15 deg would leave nothing of it) */
        e->pc.first_min_el_rad = 0.0;
    if (st >= 0)
        st = solve_pass(job, e, &w);
    fill_record(job, e, st);
    campaign_points(job, e);
    campaign_refr_de(job, e);
    log_prep(job);
    if (job->par.report_dir[0] && e->res.solved && (r = keep_for_report(job, e, &w, st)))
        return r;
    work_free(&w);
    free(e);
    return NULL;
}

void
scd_worker_estimate(scd_job *job, const sc_leap_table *lt)
{
    report_job *r = estimate_stage(job, lt);
    if (r)
        report_stage(r, lt);
    job->buf_held = 0;  /* written already: nothing held */
}

static void *
thread_main(void *arg)
{
    (void)arg;
    pthread_mutex_lock(&W.mu);
    for (;;) {
        scd_job job;
        report_job *rep;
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
        /* the real estimator hands its result back before the report is
         * written (pass end to write-back does not wait for the report);
         * the worker stays busy until the report is done */
        rep = NULL;
        if (W.fn == scd_worker_estimate)
            rep = estimate_stage(&job, W.lt);
        else
            W.fn(&job, W.lt);
        job.run_s = now_s() - t;
        pthread_mutex_lock(&W.mu);
        /* out has room: at most depth jobs exist (queued + running + done) */
        W.out[(W.out_head + W.out_n) % W.depth] = job;
        W.out_n++;
        if (write(W.efd, &one, sizeof(one)) < 0 && errno != EAGAIN)
            scd_log(LOG_ERR, "worker: eventfd: %s", strerror(errno));
        if (rep) {
            int buf = rep->job.buf;
            pthread_mutex_unlock(&W.mu);
            report_stage(rep, W.lt);
            pthread_mutex_lock(&W.mu);
            /* room: at most depth + 1 buffers exist */
            W.rel[(W.rel_head + W.rel_n) % (W.depth + 1)] = buf;
            W.rel_n++;
            if (write(W.efd, &one, sizeof(one)) < 0 && errno != EAGAIN)
                scd_log(LOG_ERR, "worker: eventfd: %s", strerror(errno));
        }
        W.active = 0;
    }
    pthread_mutex_unlock(&W.mu);
    return NULL;
}

int
scd_worker_init(int depth, scd_worker_fn fn, const sc_leap_table *lt)
{
    memset(&W, 0, sizeof(W));
    W.efd = -1;
    W.depth = depth;
    W.fn = fn ? fn : scd_worker_estimate;
    W.lt = lt;
    W.in = calloc((size_t)depth, sizeof(*W.in));
    W.out = calloc((size_t)depth, sizeof(*W.out));
    W.rel = calloc((size_t)depth + 1, sizeof(*W.rel));
    W.efd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (!W.in || !W.out || !W.rel || W.efd < 0) {
        scd_worker_fini();
        return -1;
    }
    pthread_mutex_init(&W.mu, NULL);
    pthread_cond_init(&W.cv, NULL);
    if (pthread_create(&W.th, NULL, thread_main, NULL) != 0) {
        scd_worker_fini();
        return -1;
    }
    W.running = 1;
    return 0;
}

void
scd_worker_fini(void)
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
    free(W.rel);
    memset(&W, 0, sizeof(W));
    W.efd = -1;
}

int
scd_worker_submit(const scd_job *job)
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
scd_worker_result(scd_job *job)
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
scd_worker_released(int *buf)
{
    int got = 0;
    pthread_mutex_lock(&W.mu);
    if (W.rel_n > 0) {
        *buf = W.rel[W.rel_head];
        W.rel_head = (W.rel_head + 1) % (W.depth + 1);
        W.rel_n--;
        got = 1;
    }
    pthread_mutex_unlock(&W.mu);
    return got;
}

int
scd_worker_fd(void)
{
    return W.efd;
}

void
scd_worker_ack(void)
{
    uint64_t v;
    if (W.efd >= 0 && read(W.efd, &v, sizeof(v)) < 0 && errno != EAGAIN)
        scd_log(LOG_ERR, "worker: eventfd read: %s", strerror(errno));
}

int
scd_worker_busy(void)
{
    int n;
    pthread_mutex_lock(&W.mu);
    n = W.in_n + W.active + W.out_n;
    pthread_mutex_unlock(&W.mu);
    return n;
}
