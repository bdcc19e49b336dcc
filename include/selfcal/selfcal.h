/* selfcal/selfcal.h - umbrella header for libselfcal */
#ifndef SELFCAL_SELFCAL_H
#define SELFCAL_SELFCAL_H
#include "selfcal/status.h"
#include "selfcal/constants.h"
#include "selfcal/time.h"
#include "selfcal/frames.h"
#include "selfcal/force.h"
#include "selfcal/orbit.h"
#include "selfcal/obsmodel.h"
#include "selfcal/sim.h"

#define SELFCAL_VERSION_STRING "0.1.0"
const char *sc_version(void);
#endif
