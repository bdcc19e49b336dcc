/*
 * campaign_in.h - the input side of selfcal-campaign: radars, files,
 * satellites, the passes cut from the files, and each pass through the
 * single-pass recipe (sc_pass_solve: preprocessing, normal points, a
 * single-pass solve) into the campaign's pass data (sc_camp_pass: the
 * preprocessed points, their sigmas and the refraction removed from
 * them).  docs/campaign-tool.md.  Tools code: prefix campin_.
 *
 * Nothing here calls the campaign solve itself, so the input side runs
 * (and is tested) on its own: selfcal-campaign --dry-run.
 */
#ifndef SELFCAL_TOOLS_CAMPAIGN_IN_H
#define SELFCAL_TOOLS_CAMPAIGN_IN_H

#include "obsfile.h"
#include "obsinput.h"
#include "eopopt.h"
#include "passsetup.h"
#include "prepconf.h"
#include "selfcal/campaign.h"
#include "selfcal/passdet.h"
#include "selfcal/passsolve.h"

#define CAMPIN_MAX_FILES 64
#define CAMPIN_MAX_PASSES 256
#define CAMPIN_MAX_TARGETS 64
#define CAMPIN_NAME_MAX 64
#define CAMPIN_WHY_MAX 240

typedef struct {
    char name[CAMPIN_NAME_MAX];
    double geo[3];                /* lat deg, lon deg, h m */
    int ref;                      /* reference radar: every term held */
    char config[1024];            /* its own preprocessing INI, "" = --config */
    sc_station st;
    prepconf pc;                  /* its preprocessing (when prep is on) */
    int n_passes;                 /* passes of it used */
} campin_radar;

typedef struct {
    char path[1024];
    char radar[CAMPIN_NAME_MAX], sat[CAMPIN_NAME_MAX]; /* given, "" = from the file */
    obsfile_data d;
    obsinput_info info;
    int radar_ix, target_ix;
    double arc_gap_s;
    int n_arcs;
    const char *sat_from;         /* where the satellite came from (static) */
} campin_file;

typedef struct {
    int file, arc;                /* arc (0-based) of file */
    sc_arc_span span;
    int used;                     /* in the campaign */
    char why[CAMPIN_WHY_MAX];     /* why left out, "" */
    /* the single-pass recipe's outcome */
    int status, rounds, n_np, n_samples;
    sc_pass_stage stage;
    double bias[3], bias_sigma[3];/* its R0 m, A0, E0 rad */
    double e0_rad, r0_m;          /* the E0, R0 its refraction was taken at */
    /* the campaign's data of this pass (malloc'd) */
    sc_obs *obs;
    int n;
    double (*sigma)[3];
    double (*refr)[2];            /* NULL without the refraction step */
    double (*refr_de)[2];         /* its derivatives with respect to the
                                     elevation (the campaign's refraction
                                     coupling, campaign.h); NULL without */
    int cp;                       /* index into campin.cp, -1 */
} campin_pass;

typedef struct {
    passsetup_opts m;             /* models and the single-pass solve, as
                                     selfcal-replay's options */
    prepopts pp;                  /* the preprocessing options */
    int tag_given;
    double arc_gap_s;             /* 0: sc_arc_gap_default per file */
    int tdm_range;
    const char *leap_path;
    int min_obs;                  /* a pass needs this many usable points */
    double min_arc_s;             /* over this span (sc_camp_config's) */
    int quiet;
    eopopt eop;                   /* --eop (its overrides: --polar-motion,
                                     --dut1); each pass's solve and the
                                     campaign take the values at their
                                     epochs */
} campin_opts;

typedef struct {
    campin_opts o;
    const char *prog;             /* for messages (campin_load's) */
    void (*progress)(int done, int total);  /* NULL, or called as each
                                             pass is solved (campin_load) */
    sc_leap_table lt;
    int use_lt;
    int n_radars, n_files, n_targets, n_passes, n_cp;
    campin_radar radar[SC_CAMP_MAX_RADARS];
    campin_file file[CAMPIN_MAX_FILES];
    char target[CAMPIN_MAX_TARGETS][CAMPIN_NAME_MAX];
    campin_pass pass[CAMPIN_MAX_PASSES];
    sc_camp_pass cp[CAMPIN_MAX_PASSES];   /* the used passes, time order */
    int cp_pass[CAMPIN_MAX_PASSES];       /* cp[k] is pass[cp_pass[k]] */
    int n_failed, n_skipped;              /* pass solve failed; too short */
} campin;

void campin_opts_defaults(campin_opts *o);

/* --radar NAME=LAT,LON,H[,ref][,config=FILE]; 0 or -1 (usage message) */
int campin_add_radar(campin *c, const char *v);
/* FILE[@RADAR[@SAT]]; 0 or -1 */
int campin_add_file(campin *c, const char *v);

/*
 * campin_load - leap seconds, every file read (obsinput), radars and
 * satellites assigned, each file cut into passes (sc_arc_split), each
 * pass through sc_pass_solve; the used ones in c->cp[0 .. n_cp-1].
 * Messages on stderr (PROG: FILE: ...).  Returns an exit code of
 * selfcal-replay's (0; 1 bad data; 2 usage; 5 no pass usable, not said:
 * the caller lists the passes first; 6 internal).
 */
int campin_load(campin *c, const char *prog);

/* campin_print_passes - the pass listing on stderr */
void campin_print_passes(const campin *c, FILE *f);

/* sc_camp_eop_fn for the constant --dut1 / --polar-motion (ctx: campin_opts) */
/* the campaign's Earth orientation callback (sc_camp_config.eop): ctx is
 * the campin; the values of --eop at t, or the fixed ones */
int campin_eop(void *ctx, sc_epoch t, double *dut1_s, double *xp_rad, double *yp_rad);

/*
 * campin_model_config - the campaign's models from the options, as
 * selfcal-campaign and selfcal-netd solve: sc_camp_defaults, the leap table
 * lt (NULL: ERFA's), the Earth orientation callback eop (ctx eop_ctx),
 * the frame model, the force template (o's gravity, Sun and Moon, drag)
 * over +-2 h with its frame at t0 (the campaign re-initialises a copy per
 * cluster), the STM's gradient truncated at stm_degree (< 0: 12, as
 * selfcald's), the propagator, GM, step, light time and edit_k.  tfr,
 * field, fm: the template's storage, living as long as g.  The caller
 * sets the rest (tag reference, link window, gate, radars).  Returns an
 * sc_status (SC_EDOMAIN: no Earth orientation at t0).
 */
int campin_model_config(const campin_opts *o, const sc_leap_table *lt, sc_camp_eop_fn eop,
                        void *eop_ctx, sc_epoch t0, int stm_degree, sc_iframe *tfr,
                        sc_gravity_field *field, sc_force_model *fm, sc_camp_config *g);

/* the pointing model radar r's preprocessing removed (zero when off) */
void campin_known_model(const campin *c, int r, sc_prep_pointing *m);

void campin_free(campin *c);

#endif
