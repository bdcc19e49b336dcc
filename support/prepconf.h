/*
 * prepconf.h - the preprocessing configuration (INI, one section per step
 * of lib/prep.c), read with inih; shared by selfcal-replay and the daemon.
 * Every key, its unit and default: conf/selfcal.conf.example.
 *
 *   [pipeline]   iterations
 *   [unwrap]     enable keyhole_el_deg
 *   [noise]      enable diff_order fit_degree fit_window max_gap_s
 *   [outliers]   enable method k_sigma window degree max_run max_iter max_gap_s
 *                sigma_floor_range_m sigma_floor_az_mrad sigma_floor_el_mrad
 *   [systematic] enable az_zero_mrad el_zero_mrad collimation_mrad
 *                nonorth_mrad droop_mrad tilt_mrad tilt_az_deg
 *                range_scale_ppm range_offset_m max_el_deg
 *   [timetag]    enable latency_s tag
 *   [refraction] enable model pressure_hpa temperature_c rh_percent
 *                scale_height_m earth_radius_m station_h_m iono tec_tecu
 *                freq_ghz shell_km
 *   [cutoff]     enable min_el_deg solve_min_el_deg
 * Errors: "FILE:LINE: [section] key: what is wrong".  Unknown sections or
 * keys are errors (a misspelt key silently ignored would be a wrong
 * calibration).  The file is read by selfcald's rules (support/
 * inipolicy.h): over-long lines, keys or sections given twice and
 * continuation lines are refused at their line.  Tools code: prefix
 * prepconf_.
 */
#ifndef SELFCAL_TOOLS_PREPCONF_H
#define SELFCAL_TOOLS_PREPCONF_H

#include <stddef.h>

#include "selfcal/prep.h"

typedef struct {
    sc_prep_config prep;
    int iterations;           /* at most this many pipeline + solve rounds:
                                 the refraction is re-run with the estimated
                                 E0 and R0 (default 10, 1..20) */
    double first_min_el_rad;  /* the first round's solve cut-off (default
                                 15 deg; [pipeline] first_round_min_el_deg,
                                 0 = the configured cut-off) */
    double round_tol_sigma;   /* the rounds stop once no bias moved by more
                                 than this many formal sigmas (default 0.01,
                                 0..1; 0 = always every round) */
    int have_station_h;       /* [refraction] station_h_m was given (else
                                 the caller puts the station's height) */
    int have_tag;             /* [timetag] tag was given */
    int have_floor[3];        /* [outliers] sigma_floor_* was given (range,
                                 az, el) */
} prepconf;

/* prepconf_defaults - lib defaults (sc_prep_defaults), at most 10 rounds
 * stopping at 0.01 sigma */
void prepconf_defaults(prepconf *pc);

/*
 * prepconf_floor_default - the outlier test's sigma floor from the solve's
 * a-priori sigmas (m, rad, rad): SC_PREP_SIGMA_FLOOR_FRAC (a tenth) of
 * each, for each component whose [outliers] sigma_floor_* was not given.
 * Call after loading, with the sigmas the estimator weights with
 * (selfcald: [estimator] sigma_*).
 */
void prepconf_floor_default(prepconf *pc, const double sigma[3]);

/*
 * prepconf_set - one key: section, key, value text.
 * Returns 0, or -1 with a message in why[n] ("[section] key: ...").
 */
int prepconf_set(prepconf *pc, const char *section, const char *key, const char *value,
                 char *why, size_t n);

/*
 * prepconf_load - read an INI file on top of *pc (defaults first if
 * wanted).  Returns 0, or -1 with "PATH:LINE: message" in err[n]; *pc may
 * then be partly set.
 */
int prepconf_load(const char *path, prepconf *pc, char *err, size_t n);

/* the same from text in memory; name is used in messages */
int prepconf_load_string(const char *text, const char *name, prepconf *pc, char *err,
                         size_t n);

#endif
