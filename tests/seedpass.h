/*
 * seedpass.h - the seed's scenario for the tests that simulate it
 * (Zhang, Zhao & Cui 2018, Table 1: an 800 km near-polar LEO, the
 * 70-degree pass over 40 N 116 E): the orbit at the frame's epoch and the
 * J2..J6 force model both simulator and estimator use.  Header-only
 * (static inline: each test program takes what it needs); include after
 * testutil.h.
 */
#ifndef SELFCAL_TESTS_SEEDPASS_H
#define SELFCAL_TESTS_SEEDPASS_H

#include "selfcal/constants.h"
#include "selfcal/force.h"
#include "selfcal/frames.h"
#include "selfcal/orbit.h"
#include "selfcal/refraction.h"
#include "selfcal/sim.h"
#include "selfcal/status.h"

/* fm: zonal J2..J6 in frame fr over [t0, t1] s */
static inline void
seed_zonal6(sc_force_model *fm, const sc_iframe *fr, double t0, double t1)
{
    sc_force_defaults(fm);
    fm->frame = fr;
    fm->kind = SC_GRAV_ZONAL;
    fm->zonal_nmax = 6;
    assert_int_equal(sc_force_init(fm, t0, t1), SC_OK);
}

/* x0: the seed's orbit (a 7178137 m, e 0.001, i 98 deg, the node raan_deg
 * - 346.09502 gives the seed's pass - perigee 90 deg, mean anomaly
 * 287.574175 deg) in fr's instant inertial frame at its epoch */
static inline void
seed_state(const sc_iframe *fr, double raan_deg, double x0[6])
{
    sc_kepler_elements el = {7178137.0, 0.001, 98.0 * SC_DEG_RAD, raan_deg * SC_DEG_RAD,
                             90.0 * SC_DEG_RAD, 287.574175 * SC_DEG_RAD};
    double xg[6], c0[3][3];
    int a, k;
    assert_int_equal(sc_kepler_to_state(SC_WGS84_GM_M3_S2, &el, xg), SC_OK);
    sc_iframe_gcrs_matrix(fr, c0);
    for (a = 0; a < 3; a++) {
        x0[a] = x0[3 + a] = 0.0;
        for (k = 0; k < 3; k++) {
            x0[a] += c0[a][k] * xg[k];
            x0[3 + a] += c0[a][k] * xg[3 + k];
        }
    }
}

/* cfg: the seed's pass as the tests simulate it in fr (epoch
 * 2026-03-01T04:00:00Z): the orbit, the biases (R0 m, A0 rad, E0 rad),
 * the noise sigma (m, rad, rad; NULL: none), 10 Hz over 900 s above a
 * 5-degree mask, seed 11, a 2 ms latency, ray-traced refraction through
 * the standard atmosphere at 50 m, 40 N */
static inline void
seed_sim_config(sc_sim_config *cfg, const sc_iframe *fr, const double bias[3],
                const double sigma[3])
{
    sc_sim_defaults(cfg);
    seed_state(fr, 346.09502, cfg->x0);
    cfg->bias_range_m = bias[0];
    cfg->bias_az_rad = bias[1];
    cfg->bias_el_rad = bias[2];
    if (sigma) {
        cfg->sigma_range_m = sigma[0];
        cfg->sigma_az_rad = sigma[1];
        cfg->sigma_el_rad = sigma[2];
    }
    cfg->seed = 11;
    cfg->rate_hz = 10.0;
    cfg->mask_rad = 5.0 * SC_DEG_RAD;
    cfg->span_s = 900.0;
    cfg->latency_s = 2e-3;
    cfg->refraction = 1;
    sc_refr_atmos_standard(&cfg->atmos);
    cfg->atmos.station_h_m = 50.0;
    cfg->atmos.lat_rad = 40.0 * SC_DEG_RAD;
}

/* the index of the highest of p[0..n-1], n >= 1 */
static inline int
seed_highest(const sc_sim_pass *p, int n)
{
    int i, best = 0;
    for (i = 1; i < n; i++)
        if (p[i].max_el_rad > p[best].max_el_rad)
            best = i;
    return best;
}

#endif
