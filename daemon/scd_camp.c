/*
 * scd_camp.c - the rolling campaign on its own thread (scd_camp.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_camp.h"

#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/eventfd.h>
#include <time.h>
#include <unistd.h>

#include "models.h"
#include "scd_eop.h"
#include "scd_log.h"
#include "scd_state.h"
#include "scd_units.h"
#include "scd_writeback.h"
#include "selfcal/constants.h"
#include "selfcal/selfcal.h"
#include "selfcal/status.h"

#define CAMP_FILE "campaign.txt"
/* cluster linearisations kept between updates: a 3-day campaign has ~25
 * clusters, the span's limit of passes at most one each (~28 kB each) */
#define CAMP_CACHE 96

/* what one solve needs: the passes copied (c taken off, sigmas weighted),
 * the configuration as it was at the request */
typedef struct {
    int n;
    scd_points_pass p[SCD_POINTS_MAX_PASSES];  /* arrays owned by the job */
    double lat_deg, lon_deg, h_m;
    int gravity, stm_degree, sun_moon, light_time, tag_ref;
    double sigma[3], edit_k, link_window_revs, drag_b;
    unsigned terms;
    eop_table eop;            /* the rows over the passes (n 0: none) */
    unsigned long eop_reloads; /* the EOP table's generation */
    scd_camp_summary out;
} camp_job;

static struct {
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int running, stop, efd;
    camp_job *job;            /* the one in flight (NULL none) */
    int done;                 /* 1: job finished, not yet taken */
    int due;                  /* an update is wanted after the current one */
    const scd_config *conf;
    scd_camp_summary latest;
    int have_latest, have_good;
    double good_b[SC_WB_N], good_sigma[SC_WB_N];
    long good_first, good_last;
    int good_n, good_agree;
    sc_camp_term good_term[SC_CT_N];  /* the good update's terms */
    int good_pm_agree;        /* consecutive updates whose pointing terms
                                 agreed with the one before */
    long seq;
    /* the summary stored before the restart */
    int have_stored;
    scd_camp_summary stored;
    const char *check;
    /* the campaign thread's: the incremental update's cache (NULL: every
     * update a full solve) and the EOP generation it was made with */
    sc_camp_lin *lin;
    sc_camp_cache cache;
    unsigned long cache_eop;
} C;

static const int pm_terms[SCD_CAMP_N_PM] = {SC_CT_CA, SC_CT_NPAE, SC_CT_TN, SC_CT_TE,
                                            SC_CT_TF, SC_CT_RS, SC_CT_ACEC, SC_CT_ACES};

/* the change of range, azimuth, elevation that the unit's pointing terms
 * pm[SCD_PM_N] make at (az, el, range) */
static void
pm_effect(const double *pm, double az, double el, double range, double d[3])
{
    double p[3][SC_CT_N];
    int i, k;
    d[0] = d[1] = d[2] = 0.0;
    for (i = 0; i < SCD_PM_N && pm[i] == 0; i++)
        ;
    if (i == SCD_PM_N)
        return;
    sc_camp_partials(az, el, range, NULL, NULL, p);
    for (k = 0; k < 3; k++)
        for (i = 0; i < SCD_PM_N; i++)
            d[k] += p[k][pm_terms[i]] * pm[i];
}

/* the calling thread's CPU time, s */
static double
thread_cpu_s(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
free_job(camp_job *j)
{
    int i;
    if (!j)
        return;
    for (i = 0; i < j->n; i++)
        scd_points_free_pass(&j->p[i]);
    eop_free(&j->eop);
    free(j);
}

/* ---- the solve (campaign thread) ------------------------------------------ */

static void
summarise(camp_job *j, const sc_camp_result *r, int st)
{
    scd_camp_summary *s = &j->out;
    int i, k;
    s->status = st;
    snprintf(s->why, sizeof(s->why), "%s", st < 0 && r->why ? r->why : "");
    s->n_passes = r->n_passes;
    s->n_clusters = r->n_clusters;
    s->iterations = r->iterations;
    s->converged = r->converged;
    s->gate_rounds = r->gate_rounds;
    s->n_split = r->n_links_split;
    s->sigma0_sq = r->sigma0_sq;
    s->chi2 = r->chi2;
    s->n_reused = C.lin ? C.cache.n_reused : 0;
    memcpy(s->term, r->term[0], sizeof(s->term));
    for (k = 0; k < SC_WB_N; k++) {
        s->b[k] = 0.0;
        s->sigma[k] = 1e30;   /* not estimated: the policy never moves it */
    }
    for (k = 0; k < 3; k++) {
        const sc_camp_term *t = &r->term[0][k == 0 ? SC_CT_R0 : k == 1 ? SC_CT_IA : SC_CT_IE];
        s->b[k] = t->value;
        if (t->status == SC_CAMP_ESTIMATED && t->sigma > 0)
            s->sigma[k] = t->sigma;
    }
    s->n_cl = r->n_clusters < SCD_CAMP_MAX_CL ? r->n_clusters : SCD_CAMP_MAX_CL;
    s->n_linked = 0;
    for (i = 0; i < s->n_cl && r->cluster; i++) {
        const sc_camp_cluster *c = &r->cluster[i];
        scd_camp_cl *d = &s->cl[i];
        d->target = c->target;
        d->n_pass = c->n_pass;
        d->link = c->link;
        d->from_split = c->from_split;
        d->nx = c->nx;
        d->revs = c->revs;
        d->link_chi2 = c->link_chi2;
        d->link_limit = c->link_limit;
        d->first_id = j->p[r->order[c->first]].id;
        d->last_id = j->p[r->order[c->first + c->n_pass - 1]].id;
        if (c->n_pass > 1)
            s->n_linked += c->n_pass;
    }
    s->n_ps = j->n;
    for (i = 0; i < j->n; i++) {
        scd_camp_ps *d = &s->ps[i];
        d->id = j->p[i].id;
        d->link_only = j->p[i].link_only;
        d->max_el_rad = j->p[i].max_el_rad;
        if (r->pass) {
            d->cluster = r->pass[i].cluster;
            d->n_used = r->pass[i].n_used[0] + r->pass[i].n_used[1];
            memcpy(d->rms, r->pass[i].rms, sizeof(d->rms));
            d->chi2 = r->pass[i].chi2;
        }
    }
}

/* the campaign's Earth orientation at a cluster's epoch: the job's rows
 * (zeros without a table, as the passes had) */
static int
camp_eop(void *ctx, sc_epoch t, double *dut1_s, double *xp_rad, double *yp_rad)
{
    const eop_table *e = ctx;
    eop_value v;
    *dut1_s = *xp_rad = *yp_rad = 0.0;
    if (e->n >= 4 && eop_at(e, NULL, t, &v) >= 0) {
        *dut1_s = v.dut1_s;
        *xp_rad = v.xp_rad;
        *yp_rad = v.yp_rad;
    }
    return SC_OK;
}

static void
solve(camp_job *j)
{
    sc_camp_config cc;
    sc_camp_radar rd;
    sc_camp_pass *cp = calloc((size_t)j->n, sizeof(*cp));
    sc_camp_result r;
    sc_station st;
    sc_iframe fr;
    sc_gravity_field *field = malloc(sizeof(*field));
    sc_force_model fm;
    size_t size;
    void *buf = NULL;
    int i, stt;
    memset(&r, 0, sizeof(r));
    if (!cp || !field) {
        summarise(j, &r, SC_EFULL);
        snprintf(j->out.why, sizeof(j->out.why), "out of memory");
        free(cp), free(field);
        return;
    }
    for (i = 0; i < j->n; i++) {
        cp[i].target = j->p[i].target;
        cp[i].radar = 0;
        cp[i].obs = j->p[i].obs;
        cp[i].n = j->p[i].n;
        cp[i].sigma = (const double (*)[3])j->p[i].sigma;
        cp[i].refr_de = (const double (*)[2])j->p[i].refr_de;
        cp[i].e0_prep = j->p[i].e0_rad;
    }
    stt = sc_station_init(&st, j->lat_deg * SC_DEG_RAD, j->lon_deg * SC_DEG_RAD, j->h_m, 0, 0);
    /* the force model's template: its frame and span are set per cluster */
    if (stt >= 0)
        stt = sc_iframe_init(&fr, NULL, j->p[0].t_start, 0, 0, 0, SC_IFRAME_ERFA, -10, 10);
    if (stt >= 0)
        stt = models_force_setup(j->gravity, j->sun_moon && j->gravity != MODELS_TWO_BODY, &fr,
                                 field, &fm, -10, 10);
    /* the STM's gravity gradient to stm_degree: the partials of a 1-2
     * revolution cluster change by ~1e-4 relative, the terms by ~2e-5
     * sigma (bench_campaign rolling); degree 8 costs 0.64 of degree 12 */
    fm.grad_nmax = j->stm_degree;
    if (stt >= 0 && j->drag_b > 0) {
        fm.drag = 1;
        fm.drag_b_m2_kg = j->drag_b;
    }
    sc_camp_defaults(&cc);
    cc.force = &fm;
    cc.eop = camp_eop;
    cc.eop_ctx = &j->eop;
    cc.prop.method = j->gravity == MODELS_TWO_BODY ? SC_PROP_TWO_BODY : SC_PROP_RKF78;
    cc.prop.gm_m3_s2 = models_gm(j->gravity);
    cc.obs.light_time = j->light_time;
    cc.obs.tag_ref = j->tag_ref;
    cc.link_window_revs = j->link_window_revs;
    cc.edit_k = j->edit_k;
    sc_camp_radar_defaults(&rd, &st);
    rd.estimate = j->terms;
    memcpy(rd.sigma, j->sigma, sizeof(rd.sigma));
    if (stt >= 0) {
        size = sc_camp_work_size(&cc, cp, j->n, 1);
        if (C.lin && j->eop_reloads != C.cache_eop) {
            /* another Earth orientation table: every frame differs */
            sc_camp_cache_clear(&C.cache);
            C.cache_eop = j->eop_reloads;
        }
        if (!size || !(buf = malloc(size)))
            stt = SC_EFULL;
        else
            stt = sc_camp_update(&cc, &rd, 1, cp, j->n, buf, size, C.lin ? &C.cache : NULL,
                                 &r);
    }
    summarise(j, &r, stt);
    free(buf);
    free(cp);
    free(field);
#ifdef __GLIBC__
    malloc_trim(0);
#endif
}

static void *
thread_main(void *arg)
{
    (void)arg;
    pthread_mutex_lock(&C.mu);
    for (;;) {
        camp_job *j;
        uint64_t one = 1;
        double t, c0;
        while (!C.stop && (!C.job || C.done))
            pthread_cond_wait(&C.cv, &C.mu);
        if (C.stop)
            break;
        j = C.job;
        pthread_mutex_unlock(&C.mu);
        t = mono_s();
        c0 = thread_cpu_s();
        solve(j);
        j->out.run_s = mono_s() - t;
        j->out.cpu_s = thread_cpu_s() - c0;
        pthread_mutex_lock(&C.mu);
        C.done = 1;
        if (write(C.efd, &one, sizeof(one)) < 0 && errno != EAGAIN)
            scd_log(LOG_ERR, "campaign: eventfd: %s", strerror(errno));
    }
    pthread_mutex_unlock(&C.mu);
    return NULL;
}

/* ---- requests (main thread) ------------------------------------------------ */

/* the passes of the span ending with the last pass of id <= max_id (< 0:
 * every pass), c off, sigmas weighted by age */
static camp_job *
make_job(long max_id)
{
    const scd_config *c = C.conf;
    camp_job *j;
    int i, k, n = scd_points_n(), last = -1;
    sc_epoch t_now;
    double tau = c->camp_forget_days * 86400.0;
    for (i = 0; i < n; i++)
        if (max_id < 0 || scd_points_get(i)->id <= max_id)
            last = i;
    if (last < 0)
        return NULL;
    if (!(j = calloc(1, sizeof(*j))))
        return NULL;
    t_now = scd_points_get(last)->t_end;
    for (i = 0; i <= last; i++) {
        const scd_points_pass *s = scd_points_get(i);
        scd_points_pass *d = &j->p[j->n];
        double age = sc_time_diff(t_now, s->t_end), w;
        long m;
        if (age > c->camp_span_days * 86400.0 || s->n < 1)
            continue;
        w = tau > 0 ? exp(0.5 * age / tau) : 1.0;
        *d = *s;
        d->obs = malloc((size_t)s->n * sizeof(*d->obs));
        d->sigma = malloc((size_t)s->n * sizeof(*d->sigma));
        d->refr_de = s->refr_de && c->camp_refr_coupling ? malloc((size_t)s->n * sizeof(*d->refr_de))
                                                         : NULL;
        if (!d->obs || !d->sigma || (s->refr_de && c->camp_refr_coupling && !d->refr_de)) {
            scd_points_free_pass(d);
            free_job(j);
            return NULL;
        }
        for (m = 0; m < s->n; m++) {
            sc_obs o = s->obs[m];
            double dp[3];
            /* measured = true + b + c: the campaign sees true + b; the
             * unit's pointing terms c_pm add D(A, E) c_pm (sc_camp_partials
             * at the measured angles: the model is linear in them, and
             * the second-order error, ~ c_pm^2 tan E, is below 1e-8 rad
             * for terms under 0.1 mrad at 80 deg) */
            pm_effect(s->c + SC_WB_N, o.az_rad, o.el_rad, o.range_m, dp);
            o.range_m -= s->c[0] + dp[0];
            o.az_rad = sc_wrap_2pi(o.az_rad - s->c[1] - dp[1]);
            o.el_rad -= s->c[2] + dp[2];
            d->obs[m] = o;
            for (k = 0; k < 3; k++)
                d->sigma[m][k] = s->sigma[m][k] * w;
        }
        if (d->refr_de)
            memcpy(d->refr_de, s->refr_de, (size_t)s->n * sizeof(*d->refr_de));
        /* the E0 of its refraction in the campaign's frame (c taken off) */
        d->e0_rad = s->e0_rad - s->c[2];
        j->n++;
    }
    if (j->n == 0) {
        free(j);
        return NULL;
    }
    j->lat_deg = c->lat_deg;
    j->lon_deg = c->lon_deg;
    j->h_m = c->h_m;
    j->gravity = c->camp_gravity;
    j->stm_degree = c->camp_stm_degree;
    j->sun_moon = c->sun_moon;
    j->light_time = c->light_time;
    j->tag_ref = c->prep.prep.time.tag_ref;
    memcpy(j->sigma, c->sigma, sizeof(j->sigma));
    j->edit_k = c->edit_k;
    j->link_window_revs = c->camp_link_window_revs;
    j->drag_b = c->camp_drag_b;
    j->terms = c->camp_terms;
    scd_eop_copy(j->p[0].t_start, j->p[j->n - 1].t_end, &j->eop);
    {
        scd_eop_status es;
        scd_eop_status_get(&es);
        j->eop_reloads = es.reloads;
    }
    return j;
}

static void
submit_upto(long max_id)
{
    camp_job *j;
    if (!C.running || C.job)
        return;
    C.due = 0;
    if (!(j = make_job(max_id)))
        return;
    pthread_mutex_lock(&C.mu);
    C.job = j;
    C.done = 0;
    pthread_cond_signal(&C.cv);
    pthread_mutex_unlock(&C.mu);
}

static void
submit(void)
{
    submit_upto(-1);
}

void
scd_camp_update(void)
{
    if (!C.conf || !C.conf->camp_enable)
        return;
    if (C.job)
        C.due = 1;
    else
        submit();
}

/* ---- the stored summary ---------------------------------------------------- */

static void load_stored(const char *dir);

int
scd_camp_format(const scd_camp_summary *s, char **text, size_t *len)
{
    char *buf = NULL;
    size_t sz = 0;
    FILE *f = open_memstream(&buf, &sz);
    int k;
    if (!f)
        return -1;
    fprintf(f, "# selfcald: the latest campaign update (the restart check compares it)\n");
    fprintf(f, "campaign status=%d passes=%d first=%ld last=%ld idsum=%lu clusters=%d "
            "linked=%d iterations=%d\n", s->status, s->n_passes, s->id_first, s->id_last,
            s->id_sum, s->n_clusters, s->n_linked, s->iterations);
    for (k = 0; k < SC_CT_N; k++)
        fprintf(f, "term %s status=%d value=%.17g sigma=%.17g consider=%.17g\n",
                sc_camp_term_name(k), s->term[k].status, s->term[k].value, s->term[k].sigma,
                s->term[k].sigma_consider);
    if (fclose(f) != 0) {
        free(buf);
        return -1;
    }
    *text = buf;
    *len = sz;
    return 0;
}

int
scd_camp_parse_head(const char *text, scd_camp_summary *s)
{
    const char *p = strstr(text, "\ncampaign ");
    int k;
    memset(s, 0, sizeof(*s));
    if (!p || sscanf(p + 1, "campaign status=%d passes=%d first=%ld last=%ld idsum=%lu "
                     "clusters=%d linked=%d iterations=%d", &s->status, &s->n_passes,
                     &s->id_first, &s->id_last, &s->id_sum, &s->n_clusters, &s->n_linked,
                     &s->iterations) != 8)
        return -1;
    for (k = 0; k < SC_CT_N; k++) {
        char key[64];
        snprintf(key, sizeof(key), "\nterm %s ", sc_camp_term_name(k));
        if (!(p = strstr(text, key)) ||
            sscanf(p + strlen(key), "status=%d value=%lf sigma=%lf consider=%lf",
                   &s->term[k].status, &s->term[k].value, &s->term[k].sigma,
                   &s->term[k].sigma_consider) != 4)
            return -1;
    }
    return 0;
}

long
scd_camp_stored_last(const char *dir)
{
    long id;
    int had;
    const char *check;
    scd_camp_summary *keep = malloc(sizeof(*keep));
    if (!keep)
        return 0;
    /* load_stored fills C.stored; keep what C holds */
    had = C.have_stored;
    check = C.check;
    *keep = C.stored;
    C.have_stored = 0;
    load_stored(dir);
    id = C.have_stored ? C.stored.id_last : 0;
    C.have_stored = had;
    C.check = check;
    C.stored = *keep;
    free(keep);
    return id;
}

static void
load_stored(const char *dir)
{
    char path[400], *text;
    FILE *f;
    long sz;
    snprintf(path, sizeof(path), "%s/%s", dir, CAMP_FILE);
    C.check = "none";
    if (!(f = fopen(path, "r")))
        return;
    if (fseek(f, 0, SEEK_END) == 0 && (sz = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0 &&
        (text = calloc(1, (size_t)sz + 1))) {
        if (fread(text, 1, (size_t)sz, f) == (size_t)sz && scd_camp_parse_head(text, &C.stored) == 0) {
            C.have_stored = 1;
            C.check = "pending";
        } else {
            scd_log(LOG_WARNING, "campaign: %s unreadable: no restart check", path);
        }
        free(text);
    }
    fclose(f);
}

static void
store(const scd_camp_summary *s)
{
    char *text;
    size_t len;
    int st;
    if (scd_camp_format(s, &text, &len) < 0)
        return;
    st = scd_state_write_atomic(C.conf->state_dir, CAMP_FILE, text, len);
    free(text);
    if (st < 0)
        scd_log_fault(st == -ENOSPC || st == -EDQUOT ? SCD_F_DISK_FULL : SCD_F_STATE,
                      "campaign: %s/%s not written: %s", C.conf->state_dir, CAMP_FILE,
                      strerror(-st));
}

/* the first update after start-up against what was stored before */
static void
restart_check(const scd_camp_summary *s)
{
    int k, same = 1;
    if (!C.have_stored)
        return;
    C.have_stored = 0;
    if (s->n_passes != C.stored.n_passes || s->id_first != C.stored.id_first ||
        s->id_last != C.stored.id_last || s->id_sum != C.stored.id_sum) {
        C.check = "other passes";
        scd_log(LOG_INFO, "campaign: the stored update covered other passes (%d, %ld..%ld); "
                "no restart check", C.stored.n_passes, C.stored.id_first, C.stored.id_last);
        return;
    }
    /* the stored update was incremental (clusters kept as their models),
     * this one after the restart a full solve: they agree to ~1e-5 sigma
     * (bench_campaign rolling), "equal" allows 1e-3 */
    for (k = 0; k < SC_CT_N; k++)
        if (s->term[k].status != C.stored.term[k].status ||
            fabs(s->term[k].value - C.stored.term[k].value) >
                1e-9 * (fabs(C.stored.term[k].value) + 1e-12) + 1e-3 * s->term[k].sigma)
            same = 0;
    C.check = same ? "equal" : "different";
    if (same)
        scd_log(LOG_NOTICE, "campaign recomputed at start-up equals the one stored before the "
                "stop (%d passes)", s->n_passes);
    else
        scd_log(LOG_ERR, "campaign recomputed at start-up differs from the one stored before "
                "the stop (same %d passes)", s->n_passes);
}

/* ---- results (main thread) ------------------------------------------------- */

static void
agreement(scd_camp_summary *s)
{
    int k, agree = 1;
    if (!C.have_good) {
        s->n_recent_agree = 1;
        return;
    }
    for (k = 0; k < 3; k++)
        if (s->sigma[k] < 1e29 &&
            fabs(s->b[k] - C.good_b[k]) > C.conf->camp_agree_k * s->sigma[k])
            agree = 0;
    s->n_recent_agree = agree ? C.good_agree + 1 : 1;
}

/* the same for the pointing terms estimated in both */
static int
pm_agreement(const scd_camp_summary *s)
{
    int i, agree = 1;
    if (!C.have_good)
        return 1;
    for (i = 0; i < SCD_CAMP_N_PM; i++) {
        const sc_camp_term *t = &s->term[pm_terms[i]], *g = &C.good_term[pm_terms[i]];
        if (t->status == SC_CAMP_ESTIMATED && g->status == SC_CAMP_ESTIMATED &&
            !(fabs(t->value - g->value) <= C.conf->camp_agree_k * t->sigma))
            agree = 0;
    }
    return agree ? C.good_pm_agree + 1 : 1;
}

static void log_pointing(const scd_camp_summary *s);

void
scd_camp_results(void)
{
    camp_job *j;
    scd_camp_summary *s;
    uint64_t v;
    int i, k;
    if (C.efd >= 0 && read(C.efd, &v, sizeof(v)) < 0 && errno != EAGAIN)
        scd_log(LOG_ERR, "campaign: eventfd read: %s", strerror(errno));
    pthread_mutex_lock(&C.mu);
    if (!C.job || !C.done) {
        pthread_mutex_unlock(&C.mu);
        return;
    }
    j = C.job;
    C.job = NULL;
    C.done = 0;
    pthread_mutex_unlock(&C.mu);
    s = &j->out;
    s->seq = ++C.seq;
    s->t_unix = (double)time(NULL);
    s->t_first = j->p[0].t_start;
    s->t_last = j->p[j->n - 1].t_end;
    s->id_first = j->p[0].id;
    s->id_last = j->p[j->n - 1].id;
    s->id_sum = 0;
    for (i = 0; i < j->n; i++)
        s->id_sum += (unsigned long)j->p[i].id;
    if (s->status >= 0) {
        int pm_agree = pm_agreement(s);
        agreement(s);
        C.good_pm_agree = pm_agree;
        memcpy(C.good_term, s->term, sizeof(C.good_term));
        C.have_good = 1;
        memcpy(C.good_b, s->b, sizeof(C.good_b));
        memcpy(C.good_sigma, s->sigma, sizeof(C.good_sigma));
        C.good_first = s->id_first;
        C.good_last = s->id_last;
        C.good_n = s->n_passes;
        C.good_agree = s->n_recent_agree;
        scd_log(LOG_NOTICE, "campaign %ld: %d passes in %d clusters (%d linked, %d split, %d "
                "unchanged), %d iterations, %.0f ms (%.0f ms CPU): R0 %+.3f m +- %.3f, A0 %+.5f "
                "mrad +- %.5f, E0 %+.5f mrad +- %.5f", s->seq, s->n_passes, s->n_clusters,
                s->n_linked, s->n_split, s->n_reused, s->iterations, s->run_s * 1e3,
                s->cpu_s * 1e3, s->b[0], s->sigma[0],
                s->b[1] * 1e3, s->sigma[1] * 1e3, s->b[2] * 1e3, s->sigma[2] * 1e3);
        for (k = 0; k < SC_CT_N; k++)
            if (s->term[k].status >= SC_CAMP_HELD_SIGMA && s->term[k].status <= SC_CAMP_HELD_NOINFO)
                scd_log(LOG_INFO, "campaign %ld: %s held at its prior: %s", s->seq,
                        sc_camp_term_name(k), sc_camp_status_text(s->term[k].status));
        log_pointing(s);
        store(s);
        restart_check(s);
    } else {
        scd_log_fault(SCD_F_ESTIMATE, "campaign %ld over %d passes failed: %s%s%s", s->seq,
                      j->n, sc_strerror(s->status), s->why[0] ? ": " : "", s->why);
    }
    C.latest = *s;
    C.have_latest = 1;
    free_job(j);
    if (C.latest.status >= 0)
        scd_writeback_consider();
    if (C.due)
        submit();
}

/* ---- the pointing model's proposal ---------------------------------------- */

/* the judgement of terms term[] (an update that failed: none estimated)
 * with the unit holding held[SCD_PM_N] */
static int
judge(const sc_camp_term *term, int ok, const scd_config *c, const double *held,
      scd_camp_pm out[SCD_CAMP_N_PM])
{
    int i, n = 0;
    for (i = 0; i < SCD_CAMP_N_PM; i++) {
        const sc_camp_term *t = &term[pm_terms[i]];
        scd_camp_pm *p = &out[i];
        int rs = i == SCD_PM_RS;
        double lim = rs ? c->wb_pm_max_sigma_rs : c->wb_pm_max_sigma_rad;
        double minc = rs ? c->wb_pm_min_change_rs : c->wb_pm_min_change_rad, r;
        memset(p, 0, sizeof(*p));
        p->term = pm_terms[i];
        p->held = held[i];
        if (!ok || t->status != SC_CAMP_ESTIMATED || !(t->sigma > 0.0) || !isfinite(t->value)) {
            p->state = SCD_PM_NOT_ESTIMATED;
            continue;
        }
        /* measured = true + D (p + held): the campaign estimates p (held
         * taken off every point), the unit shows p + held */
        r = t->value + held[i];
        p->value = t->value;
        p->sigma = t->sigma;
        p->z = fabs(r) / t->sigma;
        if (!(p->z > c->wb.k_sigma) || !(fabs(r) > minc))
            p->state = SCD_PM_NOT_SIGNIFICANT;
        else if (!(t->sigma < lim))
            p->state = SCD_PM_IMPRECISE;
        else {
            p->state = SCD_PM_PROPOSED;
            p->proposed = -r;
            p->target = -t->value;
            n++;
        }
    }
    return n;
}

int
scd_camp_pointing(const scd_camp_summary *s, const scd_config *c, scd_camp_pm out[SCD_CAMP_N_PM])
{
    double held[SCD_NC];
    scd_writeback_corrections(held);
    return judge(s->term, s->status >= 0, c, held + SC_WB_N, out);
}

int
scd_camp_pm_decide(const scd_config *c, const double held[SCD_NC], unsigned mapped,
                   double c_new[SCD_NC], unsigned *changed, const char **why)
{
    scd_camp_pm pm[SCD_CAMP_N_PM];
    int i, refuse = 0;
    *changed = 0;
    *why = NULL;
    if (!mapped || !C.have_good)
        return 0;
    if (C.good_n < c->wb.min_passes || C.good_pm_agree < c->wb.min_recent_agree) {
        *why = "pointing terms: the campaign has not agreed with itself long enough";
        return 0;
    }
    judge(C.good_term, 1, c, held + SC_WB_N, pm);
    for (i = 0; i < SCD_CAMP_N_PM; i++) {
        int rs = i == SCD_PM_RS;
        double step = rs ? c->wb_pm_max_step_rs : c->wb_pm_max_step_rad;
        double lim = rs ? c->wb_pm_max_abs_rs : c->wb_pm_max_abs_rad, d, v;
        if (!(mapped & (1u << i)) || pm[i].state != SCD_PM_PROPOSED)
            continue;
        d = pm[i].proposed;
        if (d > step) d = step;
        if (d < -step) d = -step;
        v = held[SC_WB_N + i] + d;
        if (!isfinite(v) || fabs(v) > lim) {
            refuse = 1;
            continue;
        }
        c_new[SC_WB_N + i] = v;
        *changed |= 1u << i;
    }
    if (refuse) {
        *why = "a pointing term's correction would leave [writeback] max_abs_pointing_mrad "
               "or max_abs_range_scale_ppm";
        return -1;
    }
    if (*changed)
        *why = "pointing terms significant and precise";
    return *changed ? 1 : 0;
}

const char *
scd_camp_pm_state_text(int state)
{
    switch (state) {
    case SCD_PM_PROPOSED: return "proposed";
    case SCD_PM_NOT_SIGNIFICANT: return "not significant";
    case SCD_PM_IMPRECISE: return "not precise enough yet";
    default: return "not estimated";
    }
}

/* one log line per update: what the pointing model should change */
static void
log_pointing(const scd_camp_summary *s)
{
    scd_camp_pm pm[SCD_CAMP_N_PM];
    char line[512];
    size_t at = 0;
    int i;
    if (scd_camp_pointing(s, C.conf, pm) == 0)
        return;
    for (i = 0; i < SCD_CAMP_N_PM && at < sizeof(line); i++) {
        const char *unit;
        double sc = sc_camp_term_unit_scale(pm[i].term, &unit);
        int w;
        if (pm[i].state != SCD_PM_PROPOSED)
            continue;
        w = snprintf(line + at, sizeof(line) - at, "%s%s %+.5f %s (%.0f sigma)", at ? ", " : "",
                     sc_camp_term_name(pm[i].term), pm[i].proposed * sc, unit, pm[i].z);
        if (w < 0)
            return;
        at += (size_t)w;
    }
    scd_log(LOG_NOTICE, "campaign %ld: pointing model changes proposed (%s): %s", s->seq,
            scd_units_pm_mapped() ? "written where the unit has registers, by the write-back "
                                    "policy" : "not written: no registers for pointing terms",
            line);
}

/* ---- the rest -------------------------------------------------------------- */

int
scd_camp_init(const scd_config *c)
{
    memset(&C, 0, sizeof(C));
    C.efd = -1;
    C.conf = c;
    C.check = "none";
    load_stored(c->state_dir);
    if ((C.lin = calloc(CAMP_CACHE, sizeof(*C.lin))) != NULL)
        sc_camp_cache_init(&C.cache, C.lin, CAMP_CACHE);
    else
        scd_log(LOG_WARNING, "campaign: no memory for the update cache: every update is a "
                "full solve");
    C.efd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (C.efd < 0)
        return -1;
    pthread_mutex_init(&C.mu, NULL);
    pthread_cond_init(&C.cv, NULL);
    if (pthread_create(&C.th, NULL, thread_main, NULL) != 0)
        return -1;
    C.running = 1;
    /* the campaign of the stored passes; when passes were recorded after
     * the stored update (stopped before it was redone), first the stored
     * update's own passes, so that the restart check always compares
     * like with like, then all of them */
    if (c->camp_enable && C.have_stored && scd_points_n() > 0 &&
        scd_points_get(scd_points_n() - 1)->id > C.stored.id_last) {
        submit_upto(C.stored.id_last);
        C.due = 1;
    } else {
        scd_camp_update();
    }
    return 0;
}

void
scd_camp_fini(void)
{
    if (C.running) {
        pthread_mutex_lock(&C.mu);
        C.stop = 1;
        pthread_cond_signal(&C.cv);
        pthread_mutex_unlock(&C.mu);
        pthread_join(C.th, NULL);
        pthread_mutex_destroy(&C.mu);
        pthread_cond_destroy(&C.cv);
        C.running = 0;
    }
    free_job(C.job);
    C.job = NULL;
    free(C.lin);
    C.lin = NULL;
    if (C.efd >= 0)
        close(C.efd);
    C.efd = -1;
}

void
scd_camp_conf(const scd_config *c)
{
    C.conf = c;
}

int scd_camp_fd(void) { return C.efd; }
int scd_camp_busy(void) { return C.job != NULL || C.due; }
const scd_camp_summary *scd_camp_latest(void) { return C.have_latest ? &C.latest : NULL; }
const char *scd_camp_restart_check(void) { return C.check ? C.check : "none"; }

int
scd_camp_input(const double c[SC_WB_N], sc_wb_input *in, long *pass_first, long *pass_last,
               const char **why)
{
    int k;
    if (!C.have_good) {
        *why = C.job ? "no campaign solution yet (the first is being computed)"
                     : "no campaign solution yet";
        return -1;
    }
    memset(in, 0, sizeof(*in));
    for (k = 0; k < SC_WB_N; k++) {
        in->b[k] = C.good_b[k];
        in->sigma[k] = C.good_sigma[k];
        in->c[k] = c[k];
    }
    in->n_passes = C.good_n;
    in->n_recent_agree = C.good_agree;
    if (pass_first)
        *pass_first = C.good_first;
    if (pass_last)
        *pass_last = C.good_last;
    return 0;
}
