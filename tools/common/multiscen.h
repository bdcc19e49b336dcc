/*
 * multiscen.h - multi-pass, multi-satellite and multi-radar scenarios for
 * the joint estimator's tests, Monte Carlo and benchmarks, built on the
 * seed's scenario (scenario.h: radar at 40 N 116 E 50 m, 800 km
 * near-polar orbit, GCRS elements at 2026-03-01T04:00:00Z).
 *
 * Configurations (MS_*):
 *   single    the seed's 70-degree pass, one radar, one arc
 *   linked    the 70-degree pass and the next pass of the same satellite
 *             (~100 min later, ~13 degrees) in one arc: one state at the
 *             first pass's mid-time, propagated across the gap (mode (a))
 *   indep     the same two passes as two arcs with their own states (b)
 *   sats3     three satellites in planes 0, -8 and +10 degrees of node
 *             apart (passes of ~70, ~60 and ~30 degrees), one arc each
 *   radars2   one pass seen by the seed's radar and by a second radar
 *             500 km north (44.4966 N 116 E 50 m): one arc, two bias blocks
 *   radars2ref  the same with the second radar a fixed reference
 * The simulation is noise-free (biases applied); ms_noise makes the noisy
 * copies the problem points to.  Simulator and estimator use the same
 * force model choice (tighter integration in the simulator, sim.h).
 */
#ifndef SELFCAL_TOOLS_MULTISCEN_H
#define SELFCAL_TOOLS_MULTISCEN_H

#include "selfcal/multiarc.h"
#include "selfcal/selfcal.h"

enum { MS_SINGLE = 0, MS_LINKED, MS_INDEP, MS_SATS3, MS_RADARS2, MS_RADARS2REF,
       MS_N_CONFIG };
extern const char *const ms_config_names[MS_N_CONFIG];

#define MS_MAX_TRACKS 4
#define MS_MAX_ARCS 3
#define MS_MAX_SATS 3
#define MS_MAX_RADARS 2

typedef struct {
    /* inputs (ms_defaults fills them) */
    int config;
    int gravity, sun_moon;         /* MODELS_*; both for simulator and estimator */
    double rate_hz, mask_deg;
    double bias[MS_MAX_RADARS][4]; /* true biases: m, rad, rad, s */
    double sigma[3];               /* noise of ms_noise and the weights */
    int estimate_dt;               /* radar 0's time-tag bias (radar 1, when
                                      there is one, is the time reference) */
    /* outputs of ms_build */
    int n_sats, n_radars, n_tracks, n_arcs;
    sc_station st[MS_MAX_RADARS];
    sc_iframe fr_sim;
    sc_gravity_field field_sim;
    sc_force_model fm_sim;
    double x0_sim[MS_MAX_SATS][6];
    struct {
        int sat, radar, arc, n;
        double max_el_rad;
        sc_obs *clean, *obs;       /* noise-free and working copies (malloc) */
    } track[MS_MAX_TRACKS];
    sc_iframe fr_est[MS_MAX_ARCS];
    sc_gravity_field field_est[MS_MAX_ARCS];
    sc_force_model fm_est[MS_MAX_ARCS];
    double x0_true[MS_MAX_ARCS][6]; /* true state at each arc's T0 */
    sc_ma_problem pb;              /* ready to solve (tracks -> obs) */
} multiscen;

/* defaults: config single, 20x20 field + Sun and Moon, 10 Hz, 5 deg mask,
 * radar 0 biases 210 m, 11 mrad, -21 mrad (Table 1 case 1), radar 1
 * -50 m, -4 mrad, 6 mrad, no time-tag bias, the seed's noise 5 m,
 * 0.14 mrad, 0.14 mrad */
void ms_defaults(multiscen *ms, int config);

/* simulate and set up frames, force models, truth and the problem;
 * returns an sc_status */
int ms_build(multiscen *ms);

/* obs := clean + white Gaussian noise (GSL mt19937 seeded seed; three
 * draws per sample R, A, E, track after track), az kept in [0, 2pi) */
void ms_noise(multiscen *ms, unsigned long seed);

void ms_free(multiscen *ms);

#endif
