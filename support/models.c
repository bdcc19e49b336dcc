/* models.c - see models.h */
#include "models.h"
#include "selfcal/constants.h"
#include "selfcal/orbit.h"
#include "selfcal/status.h"

const char *const models_gravity_names[MODELS_N_GRAVITY] = {
    "two-body", "j2", "zonal6", "20x20", "40x40"};
const char *const models_tag_names[MODELS_N_TAG] = {"receive", "transmit", "bounce"};
const char *const models_frame_names[MODELS_N_FRAME] = {"iau2006", "seed", "seed-era"};
const sc_iframe_model models_frame_models[MODELS_N_FRAME] = {
    SC_IFRAME_ERFA, SC_IFRAME_SEED_ROTATION, SC_IFRAME_SEED_ERA_RATE};
/* indexed by sc_prop_method */
const char *const models_prop_names[MODELS_N_PROP] = {"two-body", "rk4", "rkf78", "rkf45",
                                                      "abm"};

int
models_force_setup(int gravity, int sun_moon, const sc_iframe *fr,
                   sc_gravity_field *field, sc_force_model *fm,
                   double t_begin_s, double t_end_s)
{
    int st;
    sc_force_defaults(fm);
    fm->frame = fr;
    if (gravity == MODELS_J2 || gravity == MODELS_ZONAL6) {
        fm->kind = SC_GRAV_ZONAL;
        fm->zonal_nmax = gravity == MODELS_J2 ? 2 : 6;
    } else if (gravity == MODELS_FIELD20 || gravity == MODELS_FIELD40) {
        int nmax = gravity == MODELS_FIELD20 ? 20 : 40;
        /* the time-variable terms at the arc's T0 (constant over the arc) */
        if (!fr)
            return SC_EINVAL;
        if ((st = sc_gravity_field_eigen6s_at(field, nmax, fr->t0)) < 0)
            return st;
        fm->kind = SC_GRAV_FIELD;
        fm->field = field;
        fm->field_nmax = fm->field_mmax = nmax;
        fm->gm_m3_s2 = field->gm_m3_s2;
    }
    if (sun_moon)
        fm->third_body = SC_THIRD_SUN | SC_THIRD_MOON;
    return sc_force_init(fm, t_begin_s, t_end_s);
}

double
models_gm(int gravity)
{
    /* the fields carry EIGEN-6S's own GM (force.h); the zonal and point
     * models WGS-84's */
    return gravity >= MODELS_FIELD20 ? 3.986004415e14 : SC_WGS84_GM_M3_S2;
}
