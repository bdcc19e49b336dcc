/*
 * selfcal/selfcal.h - umbrella header for libselfcal: every public header.
 * An embedder may include this one or the headers it needs.
 */
#ifndef SELFCAL_SELFCAL_H
#define SELFCAL_SELFCAL_H
#include "selfcal/api.h"
#include "selfcal/status.h"
#include "selfcal/version.h"
#include "selfcal/constants.h"
#include "selfcal/parse.h"
#include "selfcal/time.h"
#include "selfcal/frames.h"
#include "selfcal/force.h"
#include "selfcal/orbit.h"
#include "selfcal/sgp4.h"
#include "selfcal/refraction.h"
#include "selfcal/obsmodel.h"
#include "selfcal/prep.h"
#include "selfcal/passdet.h"
#include "selfcal/npoint.h"
#include "selfcal/normal.h"
#include "selfcal/estimate.h"
#include "selfcal/passsolve.h"
#include "selfcal/campaign.h"
#include "selfcal/multiarc.h"
#include "selfcal/fusion.h"
#include "selfcal/wbpolicy.h"
#include "selfcal/sim.h"
#endif
