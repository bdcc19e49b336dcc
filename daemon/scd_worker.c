/*
 * scd_worker.c - the estimation thread and its bounded queues (scd_worker.h).
 *
 * The estimation follows selfcal-replay (same library calls, same model
 * choices): T0 at mid-pass, instant inertial frame and force model over
 * the pass +- 60 s, sc_estimate from the pass's own initial orbit; the
 * reduced bias information (orbit eliminated) goes to the fusion.  With
 * [pipeline] enable (the default) the preprocessing pipeline
 * (support/pipeline.h) runs before each solve, [pipeline] iterations
 * rounds, as selfcal-replay's solve() does.  A long pass (more than
 * [estimator] normal_point_min_obs samples) is solved from its normal
 * points (lib/npoint.c, [estimator] normal_point_s), each round's made
 * from that round's preprocessed pass.
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_worker.h"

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
}

static void
fill_record(scd_job *job, const est_ctx *e, int status)
{
    const sc_est_result *r = &e->res;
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

/* what one estimation allocates (freed by work_free) */
typedef struct {
    pipeline pl;              /* raw copy + the pipeline's work space */
    sc_obs *obs;              /* the preprocessed pass (prep_enable) */
    int have15;
    const sc_obs *used;       /* what sc_estimate saw: obs, the raw pass or
                                 the normal points */
    int n_used;
    sc_traj_node *nodes;
    int n_nodes;
    unsigned char *edit;
    /* normal points (normal_point_s > 0 and a long pass) */
    int np_on, np_cap;
    sc_npoint_config npc;
    sc_obs *np;
    sc_npoint_info *npi;
    sc_npoint_bin *npw;
} est_work;

static void
work_free(est_work *w)
{
    pipeline_free(&w->pl);
    free(w->obs);
    free(w->nodes);
    free(w->edit);
    free(w->np);
    free(w->npi);
    free(w->npw);
}

static int
cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int
cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return x < y ? -1 : x > y;
}

/*
 * Normal points: 1 s bins (normal_point_s) starting half a sample
 * interval (the median one) before the first sample, so a regular grid
 * keeps its samples off the edges; a channel formed where a bin holds at
 * least half the nominal count (bin / interval), the fit npoint.h's
 * default (degree 6 over 13 bins).  Returns 0, or SC_EFULL.
 */
static int
setup_npoints(const scd_job *job, est_work *w)
{
    const scd_est_params *p = &job->par;
    long i, n = job->n;
    double *d, step, span;
    int nom;
    w->np_on = p->normal_point_s > 0.0 && n > p->normal_point_min_obs && n >= 3;
    if (!w->np_on)
        return 0;
    if (!(d = malloc((size_t)(n - 1) * sizeof(*d))))
        return SC_EFULL;
    for (i = 1; i < n; i++)
        d[i - 1] = sc_time_diff(job->obs[i].t, job->obs[i - 1].t);
    qsort(d, (size_t)(n - 1), sizeof(*d), cmp_double);
    step = d[(n - 1) / 2];
    free(d);
    sc_npoint_defaults(&w->npc);
    w->npc.bin_s = p->normal_point_s;
    w->npc.phase_s = step > 0.0 && 0.5 * step < p->normal_point_s ? 0.5 * step : 0.0;
    nom = step > 0.0 ? (int)floor(p->normal_point_s / step + 0.5) : 1;
    w->npc.min_points = nom / 2 > 3 ? nom / 2 : 3;
    memcpy(w->npc.sigma, p->sigma, sizeof(w->npc.sigma));
    /* bins k = floor((t - t_first + phase) / bin) hold the samples, so at
     * most floor((span + phase) / bin) + 1 of them exist (one spare) */
    span = sc_time_diff(job->obs[n - 1].t, job->obs[0].t);
    w->np_cap = (int)floor((span + w->npc.phase_s) / w->npc.bin_s) + 2;
    if (w->np_cap > n || w->np_cap < 1)
        w->np_cap = (int)n;
    w->np = malloc((size_t)w->np_cap * sizeof(*w->np));
    w->npi = malloc((size_t)w->np_cap * sizeof(*w->npi));
    w->npw = malloc((size_t)w->np_cap * sizeof(*w->npw));
    return w->np && w->npi && w->npw ? 0 : SC_EFULL;
}

/* the median samples per formed point of group g (0 range, 1 angles) */
static int
nominal_count(const est_work *w, int n_np, int g)
{
    int *c = malloc((size_t)(n_np > 0 ? n_np : 1) * sizeof(*c)), k = 0, i, med;
    if (!c)
        return 1;
    for (i = 0; i < n_np; i++)
        if (w->npi[i].n[g] > 0)
            c[k++] = w->npi[i].n[g];
    qsort(c, (size_t)k, sizeof(*c), cmp_int);
    med = k > 0 ? c[k / 2] : 1;
    free(c);
    return med;
}

/* the solve's input for this round: src itself, or its normal points with
 * the weights of their nominal counts */
static int
round_input(scd_job *job, est_ctx *e, est_work *w, const sc_obs *src)
{
    int st, nr, na;
    w->used = src;
    w->n_used = (int)job->n;
    if (!w->np_on)
        return 0;
    if ((st = sc_npoint_make(&w->npc, src, (int)job->n, w->np, w->npi, w->npw, w->np_cap,
                             &job->n_np, &job->np_st)) < 0) {
        job->why = "normal points failed";
        return st;
    }
    nr = nominal_count(w, job->n_np, 0);
    na = nominal_count(w, job->n_np, 1);
    job->np_nominal[0] = nr;
    job->np_nominal[1] = na;
    e->ec.sigma_range_m = job->par.sigma[0] / sqrt((double)nr);
    e->ec.sigma_az_rad = job->par.sigma[1] / sqrt((double)na);
    e->ec.sigma_el_rad = job->par.sigma[2] / sqrt((double)na);
    w->used = w->np;
    w->n_used = job->n_np;
    return 0;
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
write_prep_json(const scd_job *job, const est_work *w, const char *dir)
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
        pipeline_json(&jw, "preprocessing", &w->pl, &job->par.prep);
    } else {
        jsonw_object(&jw, "preprocessing");
        jsonw_bool(&jw, "enabled", 0);
        jsonw_end(&jw);
    }
    jsonw_object(&jw, "normal_points");
    jsonw_bool(&jw, "enabled", job->n_np > 0);
    if (job->n_np > 0) {
        jsonw_num(&jw, "bin_s", job->par.normal_point_s);
        jsonw_int(&jw, "samples", job->n);
        jsonw_int(&jw, "points", job->n_np);
        jsonw_int(&jw, "per_bin_range", job->np_nominal[0]);
        jsonw_int(&jw, "per_bin_angles", job->np_nominal[1]);
        jsonw_int(&jw, "short_bins_range", job->np_st.n_short[0]);
        jsonw_int(&jw, "short_bins_angles", job->np_st.n_short[1]);
        jsonw_int(&jw, "unfit_bins_range", job->np_st.n_unfit[0]);
        jsonw_int(&jw, "unfit_bins_angles", job->np_st.n_unfit[1]);
    }
    jsonw_end(&jw);
    jsonw_end(&jw);
    fputc('\n', f);
    close_tmp(f, path, tmp, 1);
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
write_pass_report(const scd_job *job, const est_ctx *e, int st, const est_work *w,
                  const sc_leap_table *lt)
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
    in.obs = w->used;
    in.n = w->n_used;
    in.res = &e->res;
    in.status = st;
    in.edit = w->edit;
    if (report_write(dir, &in, msg, sizeof(msg)) < 0)
        scd_log_fault(SCD_F_STATE, "reports: %s", msg);
    write_prep_json(job, w, dir);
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
}

/* the pipeline's statistics in one log line (pipeline_print's items) */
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

/*
 * One pipeline round: pipeline_run's result (the raw pass preprocessed,
 * refraction and cut-off at the current E0 and R0), but steps 1-5, which
 * do not depend on E0 and R0, run once and are kept; later rounds copy
 * them and redo steps 6 and 7 only.  Bit for bit what pipeline_run gives:
 * sc_prep_run runs the same steps in the same order on the same arrays,
 * and step 6 reads nothing of the work space but the table it rebuilds.
 * The pipeline struct's statistics and round count are kept as
 * pipeline_run keeps them (pipeline_json reads them).
 */
static int
prep_round(est_work *w, const prepconf *pc, double e0, double r0, int n)
{
    sc_prep_config c;
    sc_prep_stats *s = &w->pl.st;
    int st, i;
    pipeline_round_config(pc, w->pl.rounds, e0, r0, &c);
    if (!w->have15) {
        sc_prep_config c15 = pc->prep;
        c15.refr.enable = 0;
        c15.cutoff.enable = 0;
        /* in place: from here on pl.raw holds the pass after steps 1-5 (the
         * raw pass is still in the pass buffer, job->obs); one copy of the
         * pass fewer at the daemon's peak memory */
        if ((st = sc_prep_run(&c15, w->pl.raw, n, &w->pl.w, s)) < 0)
            return st;
        w->have15 = 1;
        /* steps 6-7 need only the ray-trace table: the per-sample work
         * arrays go now, before the round's copy is made (peak memory) */
        free(w->pl.w.t);
        free(w->pl.w.fit);
        free(w->pl.w.scratch);
        free(w->pl.w.mark);
        w->pl.w.t = w->pl.w.fit = w->pl.w.scratch = NULL;
        w->pl.w.mark = NULL;
    }
    memcpy(w->obs, w->pl.raw, (size_t)n * sizeof(*w->obs));
    memset(&s->refr, 0, sizeof(s->refr));
    memset(&s->cutoff, 0, sizeof(s->cutoff));
    w->pl.rounds++;
    w->pl.el_bias_rad = e0;
    w->pl.range_bias_m = r0;
    if (c.refr.enable && (st = sc_prep_refraction(&c.refr, w->obs, n, &w->pl.w, &s->refr)) < 0)
        return st;
    if (c.cutoff.enable && (st = sc_prep_cutoff(&c.cutoff, w->obs, n, &s->cutoff)) < 0)
        return st;
    s->n_usable = 0;
    for (i = 0; i < n; i++)
        if ((w->obs[i].flags & (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES)) !=
            (SC_OBS_NO_RANGE | SC_OBS_NO_ANGLES))
            s->n_usable++;
    return SC_OK;
}

/*
 * selfcal-replay's solve(): rounds of pipeline (from the raw pass,
 * refraction and cut-off at the last E0, R0: prep_round) and sc_estimate,
 * each later round from the previous solution, until the biases move by
 * less than [pipeline] round_tol_sigma or [pipeline] iterations rounds
 * (pipeline_round_next); a failed or unconverged solve ends the rounds.
 * Without the pipeline one solve of the raw pass.
 */
static int
solve_rounds(scd_job *job, est_ctx *e, est_work *w)
{
    const scd_est_params *p = &job->par;
    int k, st = SC_OK, n = (int)job->n;
    double e0 = 0.0, r0 = 0.0, x0[6];
    sc_est_result prev;
    if (p->prep_enable && (pipeline_init(&w->pl, job->obs, n) < 0 ||
                           !(w->obs = malloc((size_t)n * sizeof(*w->obs)))))
        return SC_EFULL;
    if ((st = setup_npoints(job, w)) < 0)
        return st;
    for (k = 0;; k++) {
        if (p->prep_enable && (st = prep_round(w, &p->prep, e0, r0, n)) < 0) {
            job->why = "preprocessing failed";
            return st;
        }
        if ((st = round_input(job, e, w, p->prep_enable ? w->obs : job->obs)) < 0)
            return st;
        st = sc_estimate(&e->ec, &e->st, &e->fr, w->used, w->n_used,
                         e->ec.warm_start ? x0 : NULL, w->nodes, w->n_nodes, w->edit, &e->res);
        job->why = e->res.why ? e->res.why : "";
        if (!p->prep_enable || !pipeline_round_next(&p->prep, k + 1, k ? &prev : NULL,
                                                    &e->res, st, &e->ec, x0))
            break;
        prev = e->res;
        e0 = e->res.bias[2];
        r0 = e->res.bias[0];
    }
    if (p->prep_enable) {
        job->prep_st = w->pl.st;
        job->prep_rounds = w->pl.rounds;
    }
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
    write_pass_report(&r->job, r->e, r->st, &r->w, lt);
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
    const sc_obs *ob = job->obs;
    double span, half;
    int st;
    sc_epoch t0;
    job->why = "";
    job->buf_held = 0;
    job->prep_rounds = 0;
    job->n_np = 0;
    memset(&job->prep_st, 0, sizeof(job->prep_st));
    memset(&job->np_st, 0, sizeof(job->np_st));
    memset(&w, 0, sizeof(w));
    if (!e || job->n < 2) {
        job->rec.status = e ? SC_ENODATA : SC_EFULL;
        free(e);
        return NULL;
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
    w.n_nodes = (int)(2.0 * half / 5.0) + 64;
    if (st >= 0 && (!(w.nodes = malloc((size_t)w.n_nodes * sizeof(*w.nodes))) ||
                    !(w.edit = calloc((size_t)job->n, 1))))
        st = SC_EFULL;
    if (st >= 0)
        st = solve_rounds(job, e, &w);
    fill_record(job, e, st);
    log_prep(job);
    if (job->par.report_dir[0] && w.edit && w.used && (r = keep_for_report(job, e, &w, st)))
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
