/*
 * scd_conf.h - selfcald's configuration: an INI file (default
 * /etc/selfcal/selfcald.conf; conf/selfcald.conf.example documents every
 * key with its unit and default).
 *
 * Every key is parsed by a typed helper from one table (type, range,
 * unit conversion), each value exactly once; unknown sections and keys,
 * duplicates, bad numbers and out-of-range values are errors naming
 * FILE:LINE.  Cross-key rules are checked after the whole file is read and
 * name the line of the key that breaks them.  The [io] section is handed
 * verbatim to the unit I/O layer (scd_units) which checks it the same way.
 *
 * Reload (SIGHUP): scd_conf_load into a new struct; only when it succeeds
 * does the caller swap it in, so a bad new file keeps the old
 * configuration running.  Keys that cannot change without a restart
 * (paths, socket) are reported by scd_conf_restart_needed.
 *
 * The preprocessing sections ([pipeline] [unwrap] [noise] [outliers]
 * [systematic] [timetag] [refraction] [cutoff]) are those of
 * conf/selfcal.conf.example: every key but [pipeline] enable is handed to
 * prepconf_set (support/prepconf.h), so keys, units, ranges and
 * messages are selfcal-replay's, here with FILE:LINE.  Daemon defaults:
 * the pipeline on, [systematic] off (its terms are site data), the
 * refraction's station height and latitude from [station] (as
 * selfcal-replay's setup_prep does).  All of them reload on SIGHUP.
 *
 * Prefix scd_conf_.
 */
#ifndef SELFCAL_SD_CONF_H
#define SELFCAL_SD_CONF_H

#include <stddef.h>

#include "io_met.h"
#include "prepconf.h"
#include "selfcal/passdet.h"
#include "selfcal/wbpolicy.h"

#define SCD_CONF_PATH_MAX 256

/* the unit's corrections as the daemon keeps them: the zero values
 * (wbpolicy.h: range m, azimuth rad, elevation rad, time s) and then the
 * unit's pointing-model terms, where a Modbus map has registers for them
 * (CA, NPAE, TN, TE, TF rad, RS dimensionless, ACEC, ACES rad: the
 * campaign's SC_CT_CA .. SC_CT_ACES without KR and dT, scd_camp.h); a
 * unit without them holds 0 */
#define SCD_PM_N 8
#define SCD_NC (SC_WB_N + SCD_PM_N)
#define SCD_PM_RS 5                /* the range scale among them */
#define SCD_CONF_SOCK_MAX 108      /* sun_path */
#define SCD_CONF_MSG_MAX 512
#define SCD_CONF_IO_MAX 160        /* [io] keys kept */
/* the install's sysconfdir and datadir (daemon/CMakeLists.txt), else
 * /etc and /usr/share */
#ifndef SCD_CONF_DEFAULT_PATH
#define SCD_CONF_DEFAULT_PATH "/etc/selfcal/selfcald.conf"
#endif
#ifndef SCD_CONF_EXAMPLE_PATH
#define SCD_CONF_EXAMPLE_PATH "/usr/share/selfcal/selfcald.conf.example"
#endif

enum { SCD_CORR_NONE = 0, SCD_CORR_FILE = 1, SCD_CORR_IO = 2 };
/* [met] source and fallback (scd_met.h) */
enum { SCD_MET_SRC_NONE = 0, SCD_MET_SRC_SERIAL, SCD_MET_SRC_MBTCP, SCD_MET_SRC_MBRTU };
enum { SCD_MET_FB_REFUSE = 0, SCD_MET_FB_FIXED, SCD_MET_FB_LAST };
/* [refraction] keys given (scd_config.refr_given) */
#define SCD_REFR_GIVEN_P 1u
#define SCD_REFR_GIVEN_T 2u
#define SCD_REFR_GIVEN_RH 4u
#define SCD_REFR_GIVEN_ALL 7u

typedef struct {
    char key[80];
    char value[256];
    int line;
} scd_conf_io_entry;

typedef struct {
    char path[SCD_CONF_PATH_MAX];          /* file it was read from */
    /* [daemon] */
    char state_dir[SCD_CONF_PATH_MAX];
    char control_socket[SCD_CONF_SOCK_MAX];
    char control_group[64];               /* "" = the daemon's own group */
    int log_level;                        /* LOG_* */
    int worker_queue;                     /* finished passes waiting */
    long max_pass_points;                 /* observations kept per pass */
    double status_interval_s;             /* STATUS= and state heartbeat */
    int read_batch_ms;                    /* serial units whose samples carry
                                             the unit's own time tags are
                                             read at most every this many ms
                                             (0: at every byte) */
    int capture;                          /* 1: raw captures on */
    int reports_keep;                     /* passes' reports archived */
    double capture_max_mb, capture_max_age_days;
    /* [station] */
    double lat_deg, lon_deg, h_m;
    /* [pass] */
    sc_passdet_config pass;               /* internal units (rad, s) */
    /* [estimator] */
    int gravity;                          /* MODELS_* */
    int sun_moon, light_time, weights_from_data, max_iter;
    int estimate_dt;                      /* always 0: "yes" is refused (one
                                             radar cannot separate dT from
                                             the orbit, scd_conf.c) */
    double sigma[3];                      /* m, rad, rad */
    double edit_k;
    double normal_point_s;                /* normal-point bin, s; 0 = off */
    long normal_point_min_obs;            /* used when a pass has more */
    char leap_seconds[SCD_CONF_PATH_MAX];
    /* [eop] */
    char eop_file[SCD_CONF_PATH_MAX];     /* IERS finals2000A / EOP 20 C04; "" none */
    /* [met] the meteorological sensor (scd_met.h) */
    int met_source;                       /* SCD_MET_SRC_* */
    char met_port[SCD_CONF_PATH_MAX];     /* serial / RTU device, or HOST:PORT */
    int met_baud;
    double met_poll_s;                    /* Modbus poll interval */
    double met_max_age_s;                 /* older: stale */
    int met_fallback;                     /* SCD_MET_FB_* */
    io_met_map met_map;                   /* Modbus registers */
    unsigned refr_given;                  /* SCD_REFR_GIVEN_* bits: the
                                             [refraction] values given; those
                                             not given are the sea-level
                                             standard atmosphere's (as
                                             selfcal-replay's), used with a
                                             warning (scd_met) */
    /* [pipeline] enable and the preprocessing sections */
    int prep_enable;                      /* 1: pipeline before the solve */
    prepconf prep;                        /* lib units (rad, s, m) */
    /* [fusion] */
    double fusion_forget_days;            /* forgetting time tau, days; 0 = off */
    double fusion_gate_chi2;              /* 0: chi2(nb) 99% point */
    int fusion_confirm_n;                 /* restart after this many agreeing
                                             flagged passes, 0 = never */
    /* [campaign] the rolling campaign (scd_camp.h) */
    int camp_enable;                      /* 1: corrections from the campaign;
                                             0: from the fusion of single
                                             passes */
    double camp_span_days;                /* passes of the last span */
    int camp_gravity;                     /* MODELS_* of the campaign's orbits */
    int camp_stm_degree;                  /* the field's gradient in the STM to this
                                             degree (0: the field's own) */
    double camp_link_window_revs;         /* 0: every pass alone */
    double camp_forget_days;              /* tau of the age weighting; 0 off */
    double camp_keep_days;                /* points files kept on disk; 0 ever */
    double camp_bin_s;                    /* its normal-point bin, s */
    double camp_drag_b;                   /* B of the drag model, m^2/kg; 0 off */
    double camp_agree_k;                  /* successive updates agree within
                                             this many sigma */
    double camp_link_min_el_rad;          /* passes between this and [pass]
                                             min_max_el_deg: kept for linking */
    unsigned camp_terms;                  /* SC_CT_BIT set (campaign.h) */
    int camp_refr_coupling;               /* 1: the refraction coupling
                                             (campaign.h) with the points'
                                             derivatives */
    int camp_target;                      /* -1: the units' target id; else
                                             every pass is this satellite */
    /* [writeback] */
    sc_wb_config wb;                      /* internal units (m, rad, s) */
    int wb_retries;
    double wb_readback_s;                 /* serial: the ZERO_REPORT awaited
                                             this long after a ZERO_SET */
    double wb_verify_tol[SC_WB_N];        /* read-back tolerance (m, rad) */
    double wb_pm_max_sigma_rad;           /* a pointing term is proposed when
                                             significant and its sigma below
                                             this (angles, rad) */
    double wb_pm_max_sigma_rs;            /* ... (range scale, 1 = 1e6 ppm) */
    /* the pointing terms' write limits (angles rad; the range scale's
     * in the *_rs fields), as the zero values' in wb */
    double wb_pm_min_change_rad, wb_pm_max_step_rad, wb_pm_max_abs_rad, wb_pm_verify_tol_rad;
    double wb_pm_min_change_rs, wb_pm_max_step_rs, wb_pm_max_abs_rs, wb_pm_verify_tol_rs;
    /* [corrections] where the unit's correction registers are */
    int corr_backend;                     /* SCD_CORR_* */
    char corr_file[SCD_CONF_PATH_MAX];
    /* [net] the network mode (scd_net.h, docs/net-schema.md) */
    int net_enable;                       /* 1: pass records to the broker */
    char net_host[256];
    int net_port;
    char net_radar_id[64];                /* this radar's id (a topic level) */
    char net_client_id[64];               /* "" = selfcald-RADAR_ID */
    char net_prefix[128];                 /* topics PREFIX/RADAR/... */
    char net_password_file[SCD_CONF_PATH_MAX]; /* USER:PASSWORD, "" none */
    char net_cafile[SCD_CONF_PATH_MAX];   /* "" = no TLS */
    char net_certfile[SCD_CONF_PATH_MAX], net_keyfile[SCD_CONF_PATH_MAX];
    char net_queue_dir[SCD_CONF_PATH_MAX];/* "" = STATE_DIR/net */
    double net_resend_s;                  /* a pass record no solution has
                                             listed: sent again after this,
                                             doubling (0: never) */
    double net_resend_max_age_days;       /* ... until it is this old */
    /* [io] the unit I/O layer's keys, verbatim */
    int n_io;
    scd_conf_io_entry io[SCD_CONF_IO_MAX];
} scd_config;

/* scd_conf_defaults - every key at its documented default (no station) */
void scd_conf_defaults(scd_config *c);

/*
 * scd_conf_load - read and check path into *c (defaults first).
 * Return: 0 ok; -1 with "PATH:LINE: what is wrong" in err (the first error;
 * *c is then unspecified and must not be used).
 */
int scd_conf_load(const char *path, scd_config *c, char *err, size_t n);

/* scd_conf_load_text - the same from text in memory, named name */
int scd_conf_load_text(const char *text, const char *name, scd_config *c, char *err, size_t n);

/* scd_conf_restart_needed - 1 (and the key in what) when new differs from
 * old in a key that reload cannot change */
int scd_conf_restart_needed(const scd_config *old, const scd_config *nw, char *what, size_t n);

/* the current configuration (set by scd_conf_init / scd_conf_reload) */
int scd_conf_init(const char *path, char *err, size_t n);
const scd_config *scd_conf_get(void);
/* scd_conf_reload - 0 swapped in; -1 kept the old one (err says why) */
int scd_conf_reload(char *err, size_t n);
void scd_conf_fini(void);

#endif
