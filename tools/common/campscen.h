/*
 * campscen.h - simulated calibration campaigns for the campaign solve's
 * tests, Monte Carlo and benchmark: one radar (the seed's site, 40 N
 * 116 E 50 m), up to three satellites in different planes and heights,
 * days of passes at a few Hz with every pointing term of the radar, and
 * a truth richer than the estimator (40x40 field, Sun and Moon, drag and
 * solar radiation pressure in the simulator; 20x20, Sun and Moon and an
 * exponential drag with its scale estimated in the estimator).
 *
 * cs_build simulates the noise-free passes once; cs_noise draws the noise
 * (GSL mt19937 seeded), forms the normal points of every pass
 * (npoint.h) and points the campaign passes at them, so a Monte Carlo
 * costs one simulation and one noise draw per run.
 */
#ifndef SELFCAL_TOOLS_CAMPSCEN_H
#define SELFCAL_TOOLS_CAMPSCEN_H

#include "selfcal/selfcal.h"

#define CS_MAX_SATS 3
#define CS_MAX_PASS 200

typedef struct {
    int sat;
    int n_raw, n_np;
    double max_el_rad;
    sc_obs *clean, *raw;          /* noise-free samples; with noise */
    sc_obs *np;                   /* normal points of raw */
    double (*np_sigma)[3];
    sc_npoint_info *np_info;
    sc_npoint_bin *np_work;
} cs_pass;

typedef struct {
    /* inputs (cs_defaults) */
    double days, rate_hz, mask_deg, min_pass_s;
    int n_sats;
    int truth_gravity, est_gravity;   /* MODELS_* */
    int truth_drag;                   /* SC_DRAG_OFF, _EXP or _HP (force.h) */
    int truth_srp;                    /* 1: solar radiation pressure */
    double b_m2_kg[CS_MAX_SATS];      /* true Cd A / m */
    double cr_am_m2_kg[CS_MAX_SATS];  /* true Cr A / m */
    double terms[SC_CT_N];            /* the radar's true terms (campaign.h) */
    double sigma[3];                  /* noise: m, rad, rad */
    double np_bin_s;                  /* normal-point bin, s */
    /* outputs of cs_build */
    sc_station st;
    sc_iframe fr_sim;
    sc_gravity_field field_sim, field_est;
    sc_force_model fm_sim, fm_est;    /* fm_est: the estimator's template */
    int n_pass;
    cs_pass pass[CS_MAX_PASS];
    sc_camp_pass cp[CS_MAX_PASS];     /* ready after cs_noise */
    double sim_seconds;               /* CPU time of the simulation */
} campscen;

/* defaults: 7 days, 5 Hz, 10 deg mask, passes >= 240 s, three satellites
 * (800 km 98 deg, 650 km 53 deg, 1000 km 74 deg, nodes 0, 60, 120 deg
 * apart), truth 40x40 + Sun/Moon + Harris-Priester drag (B 0.02, 0.03,
 * 0.01 m^2/kg) + solar radiation pressure (Cr A/m 0.02); estimator 20x20 + Sun/Moon +
 * exponential drag; terms R0 12 m, IA 0.18, IE -0.12, CA 0.10, NPAE
 * -0.08, TN 0.06, TE -0.05, TF 0.15 mrad, RS 8 ppm; noise 5 m, 0.14 mrad;
 * 1-s normal points (5 samples each; 5-s bins bias the azimuth terms near
 * the zenith: the local degree-6 fit over 65 s cannot follow a high pass) */
void cs_defaults(campscen *cs);

/* simulate (noise-free); returns an sc_status */
int cs_build(campscen *cs);

/* noise (seed), normal points, campaign passes; returns an sc_status
 * (SC_ENODATA when a pass forms no normal point: a bin needs 3 samples) */
int cs_noise(campscen *cs, unsigned long seed);

/* the sc_camp_radar and sc_camp_config for the scenario's estimator */
void cs_camp_setup(const campscen *cs, sc_camp_config *c, sc_camp_radar *r);

void cs_free(campscen *cs);

#endif
