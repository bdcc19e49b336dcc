/*
 * scd_camp.h - the rolling campaign: at every pass end (and at start-up)
 * the passes of the last [campaign] span_days are solved together with
 * lib/campaign.c (passes of one satellite linked through the dynamics,
 * the radar's zero values and pointing terms estimated), on a thread of
 * its own so that neither the poll loop nor the single-pass worker waits
 * for it.  Updates coalesce: a pass that ends while a solve runs is taken
 * by the next one.
 *
 * Each pass's points are measured with the corrections c in force during
 * it (measured = true + b + c, wbpolicy.h), so c is taken off every point
 * before the solve: the campaign's R0, IA, IE are the unit's physical
 * biases b, which the write-back policy compares with the corrections
 * now.  Older passes can be down-weighted (forget_days: each pass's
 * sigmas scaled by exp(age / (2 tau)), age from the newest pass's end),
 * for terms that drift.
 *
 * The campaign is a pure function of the stored points and the
 * configuration: at start-up it is recomputed, and compared with the
 * summary stored after the last update (campaign.txt in the state
 * directory) when both cover the same passes.
 *
 * Prefix scd_camp_.
 */
#ifndef SELFCAL_SD_CAMP_H
#define SELFCAL_SD_CAMP_H

#include "scd_conf.h"
#include "scd_points.h"
#include "selfcal/campaign.h"
#include "selfcal/wbpolicy.h"

#define SCD_CAMP_MAX_CL SCD_POINTS_MAX_PASSES

typedef struct {
    int target, n_pass, link, from_split, nx;
    double revs, link_chi2, link_limit;
    long first_id, last_id;
} scd_camp_cl;

typedef struct {
    long id;
    int cluster, n_used;
    double rms[3], chi2, max_el_rad;
    int link_only;
} scd_camp_ps;

/* one campaign update's outcome */
typedef struct {
    long seq;                 /* 1, 2, ... since start-up */
    int status;               /* sc_status of sc_camp_solve; SC_ENODATA:
                                 no passes */
    char why[160];
    double t_unix;            /* host time it finished */
    double run_s;             /* wall time of the solve */
    double cpu_s;             /* the solving thread's CPU time for it (the
                                 wall time less what other processes took
                                 of the cores meanwhile) */
    sc_epoch t_first, t_last; /* its passes' span */
    int n_passes, n_clusters, n_linked, n_split, iterations, converged, gate_rounds;
    int n_reused;             /* clusters unchanged since the last update
                                 (their cached linearisation used) */
    long id_first, id_last;
    unsigned long id_sum;     /* sum of the pass ids (the restart check) */
    double sigma0_sq, chi2;
    sc_camp_term term[SC_CT_N];
    double b[SC_WB_N], sigma[SC_WB_N];  /* R0, IA, IE (dT: 0, 1e30) */
    int n_recent_agree;       /* consecutive updates agreeing with the one
                                 before (within agree_k sigma) */
    int n_cl;
    scd_camp_cl cl[SCD_CAMP_MAX_CL];
    int n_ps;
    scd_camp_ps ps[SCD_POINTS_MAX_PASSES];
} scd_camp_summary;

/*
 * The pointing model's proposal: the campaign's pointing terms (CA, NPAE,
 * TN, TE, TF, RS, ACEC, ACES; R0, IA, IE are the zero values, which the
 * write-back policy decides) each as the write-back policy would judge a
 * zero value: significant when |value| > [writeback] k_sigma sigma,
 * precise enough when sigma < max_sigma_pointing_mrad
 * (max_sigma_range_scale_ppm for RS); the proposed change of the unit's
 * pointing model is -value (measured = true + b: the campaign estimates
 * what the unit's own model leaves).  Pointing terms are reported and
 * proposed, and written by the write-back (scd_camp_pm_decide) only for
 * the terms the unit has registers for (a Modbus map's pm_* fields:
 * scd_units_pm_mapped).  When the unit holds pointing terms c_pm, they
 * are taken off every point as the zero values are (their effect D(A, E)
 * c_pm, sc_camp_partials): the campaign's terms are then the physical
 * ones p, the unit shows p + c_pm, which is what is judged; the target
 * value of the register is -p.
 */
enum { SCD_PM_NOT_ESTIMATED = 0, SCD_PM_PROPOSED, SCD_PM_NOT_SIGNIFICANT, SCD_PM_IMPRECISE };
typedef struct {
    int term;                 /* SC_CT_* */
    int state;                /* SCD_PM_* */
    double value, sigma;      /* internal units (rad, or 1 for RS) */
    double z;                 /* |value| / sigma (0 when not estimated) */
    double held;              /* what the unit holds now (0: no register) */
    double proposed;          /* the change proposed: -(value + held) (0
                                 unless PROPOSED) */
    double target;            /* the value proposed for the unit: -value
                                 (0 unless PROPOSED) */
} scd_camp_pm;
#define SCD_CAMP_N_PM 8
/* the proposal of update s under configuration c: out[SCD_CAMP_N_PM], the
 * terms in SC_CT_* order; returns the number proposed */
int scd_camp_pointing(const scd_camp_summary *s, const scd_config *c,
                      scd_camp_pm out[SCD_CAMP_N_PM]);
const char *scd_camp_pm_state_text(int state);

/*
 * scd_camp_pm_decide - the pointing terms to write, from the latest good
 * update: each term with a register (bit k of mapped) that is PROPOSED,
 * once the campaign has at least [writeback] min_passes passes and its
 * pointing terms agreed with the update before (within agree_k sigma) in
 * min_recent_agree updates in a row; the change clamped to
 * max_step_pointing_mrad (max_step_range_scale_ppm).  held[SCD_NC]: the
 * unit's corrections now.  Sets c_new[SC_WB_N + k] and bit k of *changed
 * for each term to change (the other values of c_new untouched).
 * Returns 1 (terms to write), 0 (none; *why may say why), -1 a term's
 * new value would leave max_abs_*: nothing of it set, *why says so.
 */
int scd_camp_pm_decide(const scd_config *c, const double held[SCD_NC], unsigned mapped,
                       double c_new[SCD_NC], unsigned *changed, const char **why);

/* scd_camp_stored_last - the last pass id of the update stored in
 * state_dir (0 none): scd_points_init keeps its span */
long scd_camp_stored_last(const char *state_dir);
int scd_camp_init(const scd_config *c);
void scd_camp_fini(void);
void scd_camp_conf(const scd_config *c);

/* scd_camp_update - the passes changed: solve now, or after the solve in
 * progress */
void scd_camp_update(void);
/* eventfd readable when a solve finished; scd_camp_results takes it */
int scd_camp_fd(void);
/* scd_camp_results - take a finished solve: store, log, write-back */
void scd_camp_results(void);
/* 1 while a solve runs or one is due */
int scd_camp_busy(void);

/* the latest summary (NULL: none yet) */
const scd_camp_summary *scd_camp_latest(void);
/* the restart check: "none" (nothing stored), "pending", "equal",
 * "different" (logged as an error), "other passes" */
const char *scd_camp_restart_check(void);

/* scd_camp_input - the write-back policy's input from the latest
 * successful update; 0, or -1 (none yet: *why says so) */
int scd_camp_input(const double c[SC_WB_N], sc_wb_input *in, long *pass_first,
                   long *pass_last, const char **why);

/* text of a summary, for campaign.txt and tests; parse back the fields the
 * restart check compares (0, -1) */
int scd_camp_format(const scd_camp_summary *s, char **text, size_t *len);
int scd_camp_parse_head(const char *text, scd_camp_summary *s);

#endif
