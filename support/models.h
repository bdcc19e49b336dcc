/*
 * models.h - the tools' names for force models, and building an
 * sc_force_model from them (shared by selfcal-sim and selfcal-replay so
 * that "--gravity 20x20" means the same everywhere).
 */
#ifndef SELFCAL_TOOLS_MODELS_H
#define SELFCAL_TOOLS_MODELS_H

#include "selfcal/force.h"

enum { MODELS_TWO_BODY = 0, MODELS_J2, MODELS_ZONAL6, MODELS_FIELD20, MODELS_FIELD40,
       MODELS_N_GRAVITY };
extern const char *const models_gravity_names[MODELS_N_GRAVITY];

enum { MODELS_N_TAG = 3, MODELS_N_FRAME = 3, MODELS_N_PROP = 5 };
extern const char *const models_tag_names[MODELS_N_TAG];     /* receive ... */
extern const char *const models_frame_names[MODELS_N_FRAME]; /* iau2006, seed, seed-era */
extern const sc_iframe_model models_frame_models[MODELS_N_FRAME];
extern const char *const models_prop_names[MODELS_N_PROP];   /* by sc_prop_method */

/*
 * models_force_setup - fill *fm for gravity (MODELS_*) and sun_moon (0/1)
 * with the frame fr, field storage *field, and initialise it over
 * [t_begin_s, t_end_s] from T0.  The fields (20x20, 40x40) are EIGEN-6S
 * with its time-variable terms evaluated at fr->t0.  Returns an sc_status.
 */
int models_force_setup(int gravity, int sun_moon, const sc_iframe *fr,
                       sc_gravity_field *field, sc_force_model *fm,
                       double t_begin_s, double t_end_s);

/* GM the orbit is expressed with for a gravity choice */
double models_gm(int gravity);

#endif
