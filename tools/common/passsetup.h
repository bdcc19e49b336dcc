/*
 * passsetup.h - selfcal-replay's single-pass recipe as both selfcal-replay
 * and selfcal-campaign set it up: the preprocessing options of the command
 * line (--config, --prep, --pipeline, the step switches ...), the
 * preprocessing configuration built from them for one site, and the
 * frame, force model, estimator and sc_pass_solve configuration of one
 * pass.  One copy, so that the campaign's passes are solved exactly as
 * selfcal-replay solves a pass.  Tools code: prefix passsetup_, prepopts_.
 */
#ifndef SELFCAL_TOOLS_PASSSETUP_H
#define SELFCAL_TOOLS_PASSSETUP_H

#include <stddef.h>

#include "prepconf.h"
#include "selfcal/estimate.h"
#include "selfcal/force.h"
#include "selfcal/passsolve.h"

#define PREPOPTS_MAX 64

/* the preprocessing options, in command-line order */
typedef struct {
    int prep;                     /* run the preprocessing pipeline */
    const char *config;           /* --config FILE */
    int n_set;                    /* --prep and the step switches */
    char set[PREPOPTS_MAX][3][128]; /* section, key, value */
} prepopts;

/* queue one setting (applied after --config); 0, or -1 (usage message) */
int prepopts_queue(prepopts *p, const char *opt, const char *sec, const char *key,
                   const char *v);
/* --config, --prep S.K=V, --latency, --cutoff, --outlier-k,
 * --refraction-model, --met: 0 taken, 1 not one of them, -1 usage error */
int prepopts_value(prepopts *p, const char *opt, const char *v);
/* --pipeline and --no-STEP: 0 taken, 1 not one of them, -1 usage error */
int prepopts_flag(prepopts *p, const char *opt);

/*
 * passsetup_prep - the preprocessing configuration of one site: defaults,
 * the file (config, NULL: none), the settings in order, the outlier
 * test's floor a tenth of the a-priori sigmas (m, mrad, mrad), the
 * refraction at the site's height (unless [refraction] station_h_m) and
 * latitude (site lat deg, lon deg, h m).
 * Returns 0; 1 the file failed ("PROG: PATH:LINE: ..." printed); 2 a
 * command-line setting failed ("PROG: command line: ...").
 */
int passsetup_prep(const char *prog, const prepopts *p, const char *config,
                   const double sigma_m_mrad[3], const double site[3], prepconf *pc);

/* the models and the estimator of a single-pass solve (the options) */
typedef struct {
    int gravity;                  /* MODELS_* */
    int sun_moon, light_time, tag, frame_model;
    int method;                   /* sc_prop_method */
    double step_s, pole_arcsec[2], dut1_s;
    double sigma[3];              /* m, mrad, mrad */
    int weights_from_data, estimate_dt, max_iter;
    double edit_k, min_max_el_deg;
    int have_prior;
    double prior[6];              /* R0 m, A0 mrad, E0 mrad, their sigmas */
    double drag_b;                /* > 0: exponential drag of this B, m^2/kg */
    double np_bin_s;              /* normal points: 0 off */
    long np_min_obs;
} passsetup_opts;

/*
 * passsetup_models - T0 at mid-pass (sc_pass_frame_span), the instant
 * inertial frame and the force model over the pass.
 * Returned: *fr, *field (the force model points into it), *fm,
 *   *half_span_s.  Status: an sc_status.
 */
int passsetup_models(const passsetup_opts *o, const sc_leap_table *lt, const sc_obs *obs,
                     int n, sc_iframe *fr, sc_gravity_field *field, sc_force_model *fm,
                     double *half_span_s);

/*
 * passsetup_estimator - the estimator (force model fm) and the recipe:
 * the preprocessing of pc (NULL: off), the normal points.
 */
void passsetup_estimator(const passsetup_opts *o, const sc_force_model *fm, const prepconf *pc,
                         sc_est_config *ec, sc_pass_config *pcfg);

#endif
