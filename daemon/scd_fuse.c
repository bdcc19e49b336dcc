/*
 * scd_fuse.c - pass records -> lib/fusion.c -> the policy's input (scd_fuse.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "scd_fuse.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scd_log.h"
#include "selfcal/status.h"
#include "selfcal/time.h"

static struct {
    sc_fusion f;
    int nb;
    int recent_agree;        /* consecutive latest estimated passes agreeing */
    long first, last;        /* pass ids in the fused state */
    int n_refused;           /* stored records the fusion refused at init */
    report_history_entry hist[SCD_FUSE_HISTORY];  /* oldest first */
    int n_hist;
} F;

/* the merged pass and the fused estimate after it, for the history plot */
static void
push_history(const scd_pass_rec *r)
{
    double b[SC_FUSE_NB_MAX], cov[SC_FUSE_NB_MAX][SC_FUSE_NB_MAX];
    report_history_entry *h;
    int k;
    if (sc_fuse_estimate(&F.f, NULL, b, cov, NULL) < 0)
        return;
    if (F.n_hist == SCD_FUSE_HISTORY) {
        memmove(F.hist, F.hist + 1, (SCD_FUSE_HISTORY - 1) * sizeof(F.hist[0]));
        F.n_hist--;
    }
    h = &F.hist[F.n_hist++];
    memset(h, 0, sizeof(*h));
    if (sc_time_to_iso(NULL, r->t_start, 0, h->label, sizeof(h->label)) < 0)
        snprintf(h->label, sizeof(h->label), "pass %ld", r->id);
    h->np = F.nb;
    for (k = 0; k < F.nb && k < 4; k++) {
        h->bias[k] = r->b[k] - r->c[k];
        h->sigma[k] = r->sigma[k];
        h->fused_bias[k] = b[k];
        h->fused_sigma[k] = sqrt(cov[k][k]);
    }
}

int
scd_fuse_history(report_history_entry *out, int max)
{
    int n = F.n_hist < max ? F.n_hist : max;
    memcpy(out, F.hist + (F.n_hist - n), (size_t)n * sizeof(out[0]));
    return n;
}

static void
to_fuse_pass(const scd_pass_rec *r, int nb, sc_fuse_pass *p)
{
    int i, j;
    memset(p, 0, sizeof(*p));
    /* mid-pass: the time the pass's information refers to */
    p->t = sc_time_add(r->t_start, 0.5 * sc_time_diff(r->t_end, r->t_start));
    p->nb = nb;
    for (i = 0; i < nb; i++) {
        p->eta[i] = r->eta[i];
        p->b_lin[i] = r->b[i];
        p->correction[i] = r->c[i];
        for (j = 0; j < nb; j++)
            p->lambda[i][j] = r->lam[i][j];
    }
}

int
scd_fuse_add(scd_pass_rec *rec, double *chi2)
{
    sc_fuse_pass p;
    int outcome, st;
    double x2 = 0;
    rec->agree = -1;
    if (rec->status < 0 || rec->status == SCD_PASS_NOT_ESTIMATED || rec->np != F.nb ||
        rec->taint)
        return SC_EINVAL;
    to_fuse_pass(rec, F.nb, &p);
    if ((st = sc_fuse_add(&F.f, &p, &outcome, &x2)) < 0)
        return st;
    if (chi2)
        *chi2 = x2;
    if (outcome == SC_FUSE_FLAGGED) {
        rec->agree = 0;
        F.recent_agree = 0;
    } else {
        rec->agree = 1;
        if (outcome == SC_FUSE_RESTARTED) {
            F.recent_agree = F.f.confirm_n;  /* the confirming passes agree */
            F.first = rec->id;
        } else {
            F.recent_agree++;
            if (outcome == SC_FUSE_FIRST)
                F.first = rec->id;
        }
        F.last = rec->id;
        push_history(rec);
    }
    return outcome;
}

int
scd_fuse_init(const scd_config *c)
{
    int i;
    memset(&F, 0, sizeof(F));
    F.nb = c->estimate_dt ? 4 : 3;   /* 3: scd_conf refuses estimate_dt = yes */
    if (sc_fuse_init(&F.f, F.nb, c->fusion_forget_days * 86400.0) < 0)
        return -1;
    if (c->fusion_gate_chi2 > 0)
        F.f.gate_chi2 = c->fusion_gate_chi2;
    F.f.confirm_n = c->fusion_confirm_n;
    for (i = 0; i < scd_state_n_passes(); i++) {
        scd_pass_rec r = *scd_state_pass(i);
        /* a usable record the fusion refuses (a non-finite time or
         * information: sc_fuse_add checks each number) is counted and
         * named, not dropped in silence */
        if (r.status >= 0 && r.status != SCD_PASS_NOT_ESTIMATED && r.np == F.nb && !r.taint && !r.link_only &&
            scd_fuse_add(&r, NULL) < 0 && F.n_refused++ < 5)
            scd_log(LOG_WARNING, "fusion: stored pass %ld refused (a non-finite time or "
                    "information): not fused", r.id);
    }
    if (F.n_refused)
        scd_log(LOG_WARNING, "fusion: %d stored pass%s refused at start-up", F.n_refused,
                F.n_refused == 1 ? "" : "es");
    return 0;
}

int
scd_fuse_refused(void)
{
    return F.n_refused;
}

void
scd_fuse_fini(void)
{
    memset(&F, 0, sizeof(F));
}

int
scd_fuse_input(const double c[SC_WB_N], sc_wb_input *in, long *pass_first, long *pass_last)
{
    double b[SC_FUSE_NB_MAX], cov[SC_FUSE_NB_MAX][SC_FUSE_NB_MAX];
    int k, st = sc_fuse_estimate(&F.f, NULL, b, cov, NULL);
    if (st < 0)
        return st;
    memset(in, 0, sizeof(*in));
    for (k = 0; k < SC_WB_N; k++) {
        in->b[k] = k < F.nb ? b[k] : 0.0;
        /* a component not estimated has no information: "infinitely"
         * imprecise, so the policy never changes it */
        in->sigma[k] = k < F.nb ? sqrt(cov[k][k]) : 1e30;
        in->c[k] = c[k];
    }
    in->n_passes = F.f.n_merged;
    in->n_recent_agree = F.recent_agree;
    if (pass_first)
        *pass_first = F.first;
    if (pass_last)
        *pass_last = F.last;
    return 0;
}

const sc_fusion *
scd_fuse_state(void)
{
    return &F.f;
}
