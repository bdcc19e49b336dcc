/*
 * scd_writeback.c - policy, write, read back, verify, record (scd_writeback.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_writeback.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "scd_camp.h"
#include "scd_fuse.h"
#include "scd_log.h"
#include "scd_pass.h"
#include "scd_state.h"
#include "scd_units.h"

static struct {
    const scd_config *conf;
    scd_wb_status s;
    scd_corr_rec pending;          /* what the queued write will be */
    int waiting_unit;             /* a write held: the unit is not connected */
    double next_try, backoff;     /* reading the corrections while unknown */
    char why[256];                /* an operator action's answer */
    /* the unit's zero values are read and written as steps of a state
     * machine driven by scd_writeback_tick (scd_units_corr_start / _poll):
     * the loop never waits for the unit's answer */
    int op;                       /* OP_* in flight */
    int attempt;                  /* of the write in flight */
    int start_failed;             /* the request itself failed */
    double next_refresh;          /* the idle re-read of the unit's values */
    int was_ready;                /* the unit was connected at the last tick */
    /* the network solver's last zero values (scd_writeback_network) */
    int net_valid;
    sc_wb_input net_in;
    char net_solution[64];
} B;

enum { OP_NONE = 0, OP_READ, OP_WRITE };
#define REFRESH_S 30.0             /* idle: the unit's values re-read this often */

static double
mono_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double
unix_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* a read-back equals what was written (the zero values and the pointing
 * terms, each within its [writeback] verify_tol_*) */
static int
matches(const double a[SCD_NC], const double b[SCD_NC])
{
    int k;
    for (k = 0; k < SCD_NC; k++) {
        double tol = k < SC_WB_N ? B.conf->wb_verify_tol[k]
                     : k == SC_WB_N + SCD_PM_RS ? B.conf->wb_pm_verify_tol_rs
                                                : B.conf->wb_pm_verify_tol_rad;
        if (!(fabs(a[k] - b[k]) <= tol))
            return 0;
    }
    return 1;
}

/* the pointing terms of c, for the log: "" when all 0 */
static const char *
pm_text(const double *c, char *buf, size_t n)
{
    static const char *const name[SCD_PM_N] = {"CA", "NPAE", "TN", "TE", "TF", "RS", "ACEC",
                                               "ACES"};
    size_t at = 0;
    int k, w;
    buf[0] = '\0';
    for (k = 0; k < SCD_PM_N && at < n; k++) {
        if (c[SC_WB_N + k] == 0)
            continue;
        w = snprintf(buf + at, n - at, "%s %s %+.6f %s", at ? "," : "; pointing", name[k],
                     c[SC_WB_N + k] * 1e3 * (k == SCD_PM_RS ? 1e3 : 1.0),
                     k == SCD_PM_RS ? "ppm" : "mrad");
        if (w < 0)
            break;
        at += (size_t)w;
    }
    return buf;
}

/* a PENDING record left by a crash: the unit says whether it happened */
static void
reconcile(void)
{
    int i;
    for (i = 0; i < scd_state_n_corr(); i++) {
        scd_corr_rec r = *scd_state_corr(i);
        if (r.result != SCD_CORR_PENDING)
            continue;
        r.result = matches(r.c_new, B.s.c) ? SCD_CORR_VERIFIED
                                                                  : SCD_CORR_UNKNOWN;
        scd_log(LOG_NOTICE, "write-back: correction %ld left pending by a restart: %s", r.id,
               r.result == SCD_CORR_VERIFIED ? "the unit holds it (verified now)"
                                            : "the unit does not hold it (not applied)");
        scd_state_update_corr(&r);
    }
}

static void start_read(void);

/* the campaign's pointing terms (physical) and sigmas into the record */
static void
pm_estimate(double b[SCD_NC], double sigma[SCD_NC])
{
    const scd_camp_summary *s = scd_camp_latest();
    scd_camp_pm pm[SCD_CAMP_N_PM];
    int k;
    if (!s || s->status < 0)
        return;
    scd_camp_pointing(s, B.conf, pm);
    for (k = 0; k < SCD_PM_N; k++) {
        b[SC_WB_N + k] = pm[k].value;
        sigma[SC_WB_N + k] = pm[k].sigma;
    }
}

int
scd_writeback_init(const scd_config *c)
{
    memset(&B, 0, sizeof(B));
    B.conf = c;
    B.s.mode = c->wb.mode;
    B.s.last_why = "no fused estimate yet";
    if (c->corr_backend == SCD_CORR_NONE) {
        B.s.corr_known = 1;
        return 0;
    }
    /* the first read is a step of the state machine too: the loop starts
     * at once (a serial unit's report is taken as it comes) */
    B.backoff = 0.5;
    B.s.corr_tries = 1;
    start_read();
    if (!B.s.corr_known && B.op == OP_NONE)
        scd_log(LOG_WARNING, "write-back: the unit's corrections cannot be read yet (unit not "
               "up?): nothing is decided or written, passes measured meanwhile stay out of "
               "the campaign; retried with backoff");
    return 0;
}

/* a read of the unit's values answered (v) or failed (v NULL) */
static void
read_done(const double *v)
{
    double now = mono_now();
    if (!v) {
        if (B.s.corr_known)
            return;          /* an idle refresh that failed: the last values stay */
        memset(B.s.c, 0, sizeof(B.s.c));
        B.backoff = B.backoff * 2 > 10 ? 10 : B.backoff * 2;
        B.next_try = now + B.backoff;
        if (B.s.corr_tries <= 3 || B.s.corr_tries % 30 == 0)
            scd_log(LOG_WARNING, "write-back: the unit's corrections still cannot be read (%lu "
                   "tries); next in %.0f s", B.s.corr_tries, B.backoff);
        return;
    }
    if (B.s.corr_known && !matches(v, B.s.c))
        scd_log(LOG_WARNING, "write-back: the unit's corrections changed outside selfcald: "
               "range %+.4f m az %+.6f mrad el %+.6f mrad (were %+.4f, %+.6f, %+.6f)", v[0],
               v[1] * 1e3, v[2] * 1e3, B.s.c[0], B.s.c[1] * 1e3, B.s.c[2] * 1e3);
    memcpy(B.s.c, v, sizeof(B.s.c));
    B.next_refresh = now + REFRESH_S;
    if (!B.s.corr_known) {
        B.s.corr_known = 1;
        scd_log(LOG_NOTICE, "write-back: the unit's corrections read after %lu tries: range "
               "%+.4f m az %+.6f mrad el %+.6f mrad", B.s.corr_tries, B.s.c[0], B.s.c[1] * 1e3,
               B.s.c[2] * 1e3);
        reconcile();
    }
}

/* a read started: answered at once, or awaited by the tick */
static void
start_read(void)
{
    double v[SCD_NC];
    int st = scd_units_corr_start(NULL);
    if (st == 0 && scd_units_corr_poll(v) == 0)
        read_done(v);
    else if (st == 1)
        B.op = OP_READ;
    else
        read_done(NULL);
}

/* while the corrections are unknown: one read when due, the wait
 * doubling; once known, a re-read every REFRESH_S between passes (a
 * change made at the unit by hand is then seen before the next pass) */
static void
retry_corr(int pass_active)
{
    double now = mono_now();
    int ready;
    if (B.op != OP_NONE || !B.conf || B.conf->corr_backend == SCD_CORR_NONE)
        return;
    /* unknown: also at once when the unit comes up (a pass may be starting:
     * it is then given the values, scd_pass_corrections_known) */
    ready = scd_units_corr_ready();
    if (!B.s.corr_known && (now >= B.next_try || (ready && !B.was_ready))) {
        B.was_ready = ready;
        B.s.corr_tries++;
        start_read();
        return;
    }
    B.was_ready = ready;
    if (B.s.corr_known && !pass_active && now >= B.next_refresh && ready) {
        B.next_refresh = now + REFRESH_S;
        start_read();
    }
}

void
scd_writeback_fini(void)
{
    memset(&B, 0, sizeof(B));
}

void
scd_writeback_conf(const scd_config *c)
{
    B.conf = c;
    B.s.mode = c->wb.mode;
    if (c->wb.mode != SC_WB_PROPOSE) {
        B.s.have_proposal = 0;
        B.s.proposal_from[0] = '\0';
    }
}

int
scd_writeback_corrections(double c[SCD_NC])
{
    memcpy(c, B.s.c, sizeof(B.s.c));
    return B.op == OP_WRITE ? SCD_WB_C_WRITING : B.s.corr_known ? SCD_WB_C_KNOWN : SCD_WB_C_UNKNOWN;
}

/* a decision is carried out only if every value is finite and within the
 * absolute limits: the last guard against a bad correction */
static int
sane(const double c[SCD_NC])
{
    int k;
    for (k = 0; k < SCD_NC; k++) {
        double lim = k < SC_WB_N ? B.conf->wb.max_abs[k]
                     : k == SC_WB_N + SCD_PM_RS ? B.conf->wb_pm_max_abs_rs
                                                : B.conf->wb_pm_max_abs_rad;
        if (!isfinite(c[k]) || fabs(c[k]) > lim)
            return 0;
        /* a term without a register is never written */
        if (k >= SC_WB_N && c[k] != B.s.c[k] && !(B.s.pm_mapped & (1u << (k - SC_WB_N))))
            return 0;
    }
    return 1;
}

/* a later decision says no: a proposal not approved, or a write queued by
 * the policy and not yet made, no longer stands (an approved write stands:
 * the operator's decision, re-checked when it was given) */
static void
withdraw(const char *why)
{
    /* the network's proposal stays: its own input decides (scd_writeback_network) */
    if (B.s.have_proposal && !B.s.proposal_from[0]) {
        scd_log(LOG_NOTICE, "write-back: proposal withdrawn: %s", why);
        B.s.have_proposal = 0;
    }
    if (B.s.have_pending && !B.pending.approved) {
        scd_log(LOG_NOTICE, "write-back: queued write withdrawn: %s", why);
        B.s.have_pending = 0;
    }
}

/* the policy on the fused estimate now: 0 and *d, or -1 with *d saying
 * why not (no estimate, invalid thresholds or input) */
static int
decide(sc_wb_input *in, sc_wb_decision *d, double c_new[SCD_NC], long *first, long *last)
{
    unsigned pm_changed = 0;
    const char *pm_why = NULL;
    int pm;
    const char *why = "no fused estimate";
    /* the campaign's zero values when it is on, else the fusion's */
    if (B.conf->camp_enable ? scd_camp_input(B.s.c, in, first, last, &why) < 0
                            : scd_fuse_input(B.s.c, in, first, last) < 0) {
        memset(d, 0, sizeof(*d));
        d->why = why;
        return -1;
    }
    if (sc_wb_decide(&B.conf->wb, in, d) < 0) {
        if (!d->why)
            d->why = "policy refused its input";
        scd_log_fault(SCD_F_WB_ALARM, "write-back: %s", d->why);
        return -1;
    }
    memcpy(c_new, B.s.c, SCD_NC * sizeof(*c_new));
    memcpy(c_new, d->c_new, sizeof(d->c_new));
    if (!B.conf->camp_enable || B.conf->wb.mode == SC_WB_OFF || d->action == SC_WB_REFUSE)
        return 0;
    /* the pointing terms the unit has registers for: the campaign's */
    B.s.pm_mapped = scd_units_pm_mapped();
    pm = scd_camp_pm_decide(B.conf, B.s.c, B.s.pm_mapped, c_new, &pm_changed, &pm_why);
    if (pm < 0) {
        d->action = SC_WB_REFUSE;
        d->why = pm_why;
    } else if (pm > 0 && d->action == SC_WB_NONE) {
        d->action = B.conf->wb.mode == SC_WB_AUTO ? SC_WB_DO_WRITE : SC_WB_DO_PROPOSE;
        d->why = pm_why;
    }
    return 0;
}

void
scd_writeback_consider(void)
{
    sc_wb_input in;
    sc_wb_decision d;
    scd_corr_rec *p = &B.pending;
    double c_new[SCD_NC];
    char pt[320];
    long first, last;
    int k;
    if (B.conf->corr_backend == SCD_CORR_NONE || (B.s.have_pending && p->approved))
        return;
    if (!B.s.corr_known) {
        B.s.last_why = "the unit's corrections are not known yet (unit not up)";
        return;
    }
    if (decide(&in, &d, c_new, &first, &last) < 0) {
        if (d.why && strcmp(d.why, "no fused estimate") && strncmp(d.why, "no campaign", 11))
            B.s.last_why = d.why;
        withdraw(d.why);
        return;
    }
    B.s.last_why = d.why;
    if (d.action == SC_WB_REFUSE) {
        B.s.alarm = 1;
        withdraw(d.why);
        scd_log_fault(SCD_F_WB_ALARM, "write-back ALARM: %s; nothing written", d.why);
        return;
    }
    if (d.action == SC_WB_NONE || !sane(c_new)) {
        withdraw(d.action == SC_WB_NONE ? d.why : "correction outside the absolute limits");
        return;
    }
    p->pass_first = first;
    p->pass_last = last;
    memcpy(p->c_old, B.s.c, sizeof(p->c_old));
    memcpy(p->c_new, c_new, sizeof(p->c_new));
    memset(p->b, 0, sizeof(p->b));
    memset(p->sigma, 0, sizeof(p->sigma));
    for (k = 0; k < SC_WB_N; k++) {
        p->b[k] = in.b[k];
        p->sigma[k] = in.sigma[k];
    }
    if (B.conf->camp_enable)
        pm_estimate(p->b, p->sigma);
    p->n_passes = in.n_passes;
    p->approved = 0;
    if (d.action == SC_WB_DO_PROPOSE) {
        B.s.have_pending = 0;
        B.s.have_proposal = 1;
        B.s.proposal_from[0] = '\0';
        memcpy(B.s.proposal, c_new, sizeof(B.s.proposal));
        scd_log(LOG_NOTICE, "write-back: proposal %+.4f m %+.6f mrad %+.6f mrad%s: %s "
               "(selfcalctl approve)", c_new[0], c_new[1] * 1e3, c_new[2] * 1e3,
               pm_text(c_new, pt, sizeof(pt)), d.why);
    } else {
        B.s.have_proposal = 0;
        B.s.proposal_from[0] = '\0';
        B.s.have_pending = 1;
    }
}

/* the policy on the network solver's zero values: 0 and *d with c_new (the
 * unit's corrections, the zero values as decided), or -1 */
static int
decide_net(sc_wb_input *in, sc_wb_decision *d, double c_new[SCD_NC])
{
    *in = B.net_in;
    memcpy(in->c, B.s.c, sizeof(in->c));
    if (sc_wb_decide(&B.conf->wb, in, d) < 0) {
        if (!d->why)
            d->why = "policy refused its input";
        return -1;
    }
    memcpy(c_new, B.s.c, SCD_NC * sizeof(*c_new));
    memcpy(c_new, d->c_new, sizeof(d->c_new));
    return 0;
}

void
scd_writeback_network(const char *solution, const double b[3], const double sigma[3],
                      int n_passes, int agree)
{
    sc_wb_input in;
    sc_wb_decision d;
    double c_new[SCD_NC];
    int k;
    memset(&B.net_in, 0, sizeof(B.net_in));
    for (k = 0; k < 3; k++) {
        B.net_in.b[k] = b[k];
        B.net_in.sigma[k] = sigma[k];
    }
    B.net_in.sigma[3] = 1.0;   /* the time tag: not in the solution, never enabled */
    B.net_in.n_passes = n_passes;
    B.net_in.n_recent_agree = agree;
    B.net_valid = 1;
    snprintf(B.net_solution, sizeof(B.net_solution), "%s", solution);
    if (B.conf->wb.mode != SC_WB_PROPOSE || B.conf->corr_backend == SCD_CORR_NONE ||
        !B.s.corr_known || (B.s.have_pending && B.pending.approved)) {
        scd_log(LOG_INFO, "write-back: network solution %s not considered: %s", solution,
                B.conf->wb.mode != SC_WB_PROPOSE ? "network corrections are proposals only "
                "([writeback] mode = propose)" : !B.s.corr_known ? "the unit's corrections "
                "are not known yet" : B.s.have_pending ? "an approved write is pending"
                : "no corrections backend");
        return;
    }
    if (decide_net(&in, &d, c_new) < 0 || d.action != SC_WB_DO_PROPOSE || !sane(c_new)) {
        const char *why = d.action == SC_WB_DO_PROPOSE ? "outside the absolute limits" : d.why;
        scd_log(LOG_NOTICE, "write-back: network solution %s: no proposal: %s", solution, why);
        if (B.s.have_proposal && B.s.proposal_from[0]) {
            scd_log(LOG_NOTICE, "write-back: proposal of %s withdrawn", B.s.proposal_from);
            B.s.have_proposal = 0;
            B.s.proposal_from[0] = '\0';
        }
        return;
    }
    B.pending.pass_first = B.pending.pass_last = 0;
    memcpy(B.pending.c_old, B.s.c, sizeof(B.pending.c_old));
    memcpy(B.pending.c_new, c_new, sizeof(B.pending.c_new));
    memset(B.pending.b, 0, sizeof(B.pending.b));
    memset(B.pending.sigma, 0, sizeof(B.pending.sigma));
    for (k = 0; k < SC_WB_N; k++) {
        B.pending.b[k] = in.b[k];
        B.pending.sigma[k] = in.sigma[k];
    }
    B.pending.n_passes = n_passes;
    B.pending.approved = 0;
    B.s.have_pending = 0;
    B.s.have_proposal = 1;
    memcpy(B.s.proposal, c_new, sizeof(B.s.proposal));
    snprintf(B.s.proposal_from, sizeof(B.s.proposal_from), "net %s", solution);
    B.s.last_why = d.why;
    scd_log(LOG_NOTICE, "write-back: proposal %+.4f m %+.6f mrad %+.6f mrad from the network "
            "solution %s: %s (selfcalctl approve)", c_new[0], c_new[1] * 1e3, c_new[2] * 1e3,
            solution, d.why);
}

/* one attempt of the write in flight: sent now, its read-back awaited */
static void
attempt_write(void)
{
    B.op = OP_WRITE;
    B.start_failed = scd_units_corr_start(B.pending.c_new) < 0;
}

/* write, read back, compare; retries; PENDING -> VERIFIED / FAILED.  The
 * record is made before the unit is touched; the steps run from the tick */
static void
do_write(void)
{
    scd_corr_rec *r = &B.pending;
    r->t_unix = unix_now();
    r->result = SCD_CORR_PENDING;
    scd_state_add_corr(r);  /* recorded before the unit is touched */
    B.s.writes++;
    B.attempt = 0;
    attempt_write();
}

static void
write_step(int st, const double back[SCD_NC])
{
    scd_corr_rec *r = &B.pending;
    char pt[320];
    if (st == 0 && matches(back, r->c_new)) {
        B.op = OP_NONE;
        r->result = SCD_CORR_VERIFIED;
        memcpy(B.s.c, back, sizeof(B.s.c));
        B.next_refresh = mono_now() + REFRESH_S;
        B.s.verified++;
        scd_state_update_corr(r);
        scd_pass_corrections_known(B.s.c);
        scd_log(LOG_NOTICE, "write-back %ld verified: range %+.4f m, az %+.6f mrad, el "
               "%+.6f mrad%s (from %d passes)", r->id, r->c_new[0], r->c_new[1] * 1e3,
               r->c_new[2] * 1e3, pm_text(r->c_new, pt, sizeof(pt)), r->n_passes);
        return;
    }
    scd_log_fault(SCD_F_WB_VERIFY, "write-back %ld: attempt %d not verified", r->id,
                 B.attempt + 1);
    if (st == 0)
        memcpy(B.s.c, back, sizeof(B.s.c));   /* what the unit holds now */
    if (++B.attempt <= B.conf->wb_retries) {
        attempt_write();
        return;
    }
    B.op = OP_NONE;
    r->result = SCD_CORR_FAILED;
    B.s.failed++;
    B.s.alarm = 1;
    scd_state_update_corr(r);
    scd_log_fault(SCD_F_WB_ALARM, "write-back ALARM: correction %ld failed verification %d "
                 "times; writing stopped (selfcalctl resume)", r->id, B.conf->wb_retries + 1);
    if (st != 0)
        start_read();     /* what the unit holds, for the passes to come */
    else
        scd_pass_corrections_known(B.s.c);
}

/* the request in flight: its answer, when there is one */
static void
progress(void)
{
    double v[SCD_NC];
    int st;
    if (B.op == OP_NONE)
        return;
    if (B.op == OP_WRITE && B.start_failed) {
        B.start_failed = 0;
        write_step(-1, NULL);
        return;
    }
    if ((st = scd_units_corr_poll(v)) == 1)
        return;
    if (B.op == OP_READ) {
        B.op = OP_NONE;
        read_done(st == 0 ? v : NULL);
        if (st == 0)
            scd_pass_corrections_known(B.s.c);
        return;
    }
    write_step(st, v);
}

void
scd_writeback_tick(int pass_active)
{
    progress();
    retry_corr(pass_active);
    if (B.op != OP_NONE || !B.s.have_pending || pass_active || B.s.paused || B.s.alarm)
        return;
    /* a unit that is not there cannot be written, nor read back: the write
     * waits for it (a link outage is not a verification failure, which
     * would raise the alarm) */
    if (!scd_units_corr_ready()) {
        if (!B.waiting_unit)
            scd_log(LOG_NOTICE, "write-back waits: the unit holding the zero values is not "
                   "connected");
        B.waiting_unit = 1;
        return;
    }
    if (B.waiting_unit)
        scd_log(LOG_NOTICE, "write-back: the unit is back, writing");
    B.waiting_unit = 0;
    B.s.have_pending = 0;
    do_write();
}

/* approval: the proposal must still be what the policy says now (a
 * later pass, a reload or the unit may have changed it since) */
int
scd_writeback_approve(const char **why)
{
    sc_wb_input in;
    sc_wb_decision d;
    double c_new[SCD_NC];
    long first, last;
    *why = B.why;
    memset(&d, 0, sizeof(d));
    d.why = "no network solution";
    if (!B.s.have_proposal) {
        snprintf(B.why, sizeof(B.why), "refused: no proposal to approve%s%s",
                 B.s.last_why ? "; policy: " : "", B.s.last_why ? B.s.last_why : "");
        return -1;
    }
    if (B.s.alarm) {
        snprintf(B.why, sizeof(B.why), "refused: write-back alarm raised: resume first");
        return -1;
    }
    if (B.s.proposal_from[0] ? !B.net_valid || decide_net(&in, &d, c_new) < 0
                             : decide(&in, &d, c_new, &first, &last) < 0) {
        d.action = SC_WB_NONE;
    }
    if (d.action != SC_WB_DO_PROPOSE || !sane(c_new)) {
        if (B.s.proposal_from[0]) {
            B.s.proposal_from[0] = '\0';
            B.s.have_proposal = 0;
        }
        snprintf(B.why, sizeof(B.why), "refused: the policy no longer allows the proposal: "
                 "%s; proposal withdrawn, nothing written",
                 d.action == SC_WB_DO_PROPOSE ? "outside the absolute limits" : d.why);
        withdraw(B.why);
        return -1;
    }
    if (!matches(c_new, B.s.proposal)) {
        if (B.s.proposal_from[0])
            B.s.proposal_from[0] = '\0', B.s.have_proposal = 0;
        scd_writeback_consider(); /* the new proposal */
        snprintf(B.why, sizeof(B.why), "refused: the proposal changed since it was made: "
                 "see selfcalctl status, and approve again");
        return -1;
    }
    if (B.s.proposal_from[0])
        scd_log(LOG_NOTICE, "write-back: the proposal of %s approved", B.s.proposal_from);
    B.s.have_proposal = 0;
    B.s.proposal_from[0] = '\0';
    B.pending.approved = 1;
    B.s.have_pending = 1;
    snprintf(B.why, sizeof(B.why), "approved: written at the end of the current pass");
    return 0;
}

void
scd_writeback_pause(void)
{
    B.s.paused = 1;
    scd_log(LOG_NOTICE, "write-back paused by an operator");
}

void
scd_writeback_resume(void)
{
    B.s.paused = 0;
    if (B.s.alarm)
        scd_log(LOG_NOTICE, "write-back alarm cleared by an operator");
    B.s.alarm = 0;
    scd_log(LOG_NOTICE, "write-back resumed");
}

void
scd_writeback_status(scd_wb_status *s)
{
    *s = B.s;
}
