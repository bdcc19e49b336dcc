/*
 * campaign_out.h - what selfcal-campaign writes: the text summary, the
 * JSON document (kind "campaign", docs/campaign-tool.md), the HTML page
 * and the [systematic] section of the preprocessing configuration that
 * applies the estimated pointing model as known corrections.
 * Tools code: prefix campout_.
 */
#ifndef SELFCAL_TOOLS_CAMPAIGN_OUT_H
#define SELFCAL_TOOLS_CAMPAIGN_OUT_H

#include <stdio.h>

#include "campaign_in.h"
#include "selfcal/campaign.h"

/* everything the outputs need */
typedef struct {
    const campin *in;
    const sc_camp_config *cfg;
    const sc_camp_radar *radars;
    const sc_camp_result *res;
    int status;                   /* what sc_camp_solve returned */
    int exit_code;
    const char *tool;             /* "selfcal-campaign VERSION" */
    const char *model_text;       /* one line on the models */
    double (**resid)[3];          /* campout_residuals: per used pass, per
                                     point, z - model (m, rad, rad; NaN
                                     where a channel is missing), or NULL */
} campout;

/*
 * campout_residuals - every used point's residual at the solution, for
 * the HTML page: each cluster's orbit propagated from its state with the
 * campaign's models (report_residuals), the radar's terms added by
 * sc_camp_partials as the campaign's model adds them (range (1 + RS) R +
 * R0 + KR dR; the tags shifted by DT).  Returns 0, or -1 when they could
 * not be formed (c->resid left NULL; the page then shows the per-pass
 * statistics only).  campout_free_residuals releases them.
 */
int campout_residuals(campout *c, const sc_camp_config *cfg);
void campout_free_residuals(campout *c);

/* the pointing model of radar r to apply as known corrections: the one
 * its preprocessing removed combined with the campaign's estimate
 * (campaign-tool.md, "Writing the model back") */
void campout_systematic(const campout *c, int r, sc_prep_pointing *m);

void campout_summary(FILE *f, const campout *c);
void campout_json(FILE *f, const campout *c);
void campout_html(FILE *f, const campout *c);
/* the [systematic] section of radar r; 0, or -1 on a write error */
int campout_ini(FILE *f, const campout *c, int r);

#endif
