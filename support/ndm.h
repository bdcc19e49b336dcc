/*
 * ndm.h - CCSDS Orbit Data Messages (CCSDS 502.0-B-3, KVN): the orbit an
 * estimate gives, written as an OEM (ephemeris: states over the pass, with
 * the covariance at T0) or an OPM (one state vector with its covariance),
 * in GCRF or ITRF, UTC; and such messages read back (an OEM or OPM of one
 * segment, from this project or another tool).
 *
 * Units in the files are the standard's: km, km/s; covariance km^2,
 * km^2/s, km^2/s^2, lower triangle by rows (X, Y, Z, X_DOT, Y_DOT, Z_DOT);
 * in memory m, m/s and their squares.  Epochs are UTC calendar times
 * "YYYY-MM-DDThh:mm:ss.ffffff" (TIME_SYSTEM = UTC), held as TAI epochs.
 *
 * Prefix ndm_.
 */
#ifndef SELFCAL_SUPPORT_NDM_H
#define SELFCAL_SUPPORT_NDM_H

#include <stddef.h>
#include <stdio.h>

#include "selfcal/time.h"

enum { NDM_OEM = 1, NDM_OPM = 2 };
enum { NDM_GCRF = 0, NDM_ITRF = 1 };

#define NDM_NAME_MAX 80

typedef struct {
    int kind;                     /* NDM_OEM / NDM_OPM (read: what it was) */
    char object_name[NDM_NAME_MAX], object_id[NDM_NAME_MAX];
    char originator[NDM_NAME_MAX];
    int frame;                    /* NDM_GCRF / NDM_ITRF */
    int n;                        /* states (1 for an OPM) */
    sc_epoch *t;                  /* [n] TAI, strictly increasing */
    double (*x)[6];               /* [n] m, m/s */
    int have_cov;
    sc_epoch cov_t;               /* the covariance's epoch */
    double cov[6][6];             /* m^2, m^2/s, m^2/s^2, in frame */
    const char *comment;          /* one COMMENT line in the header (may be NULL) */
} ndm_orbit;

/* ndm_write - o as an OEM (o->kind NDM_OEM, every state, the covariance
 * when have_cov) or an OPM (the first state; the covariance when
 * have_cov and its epoch is the state's).  creation: the CREATION_DATE
 * (TAI).  Returns 0, or -1 with the reason in err. */
int ndm_write(FILE *f, const ndm_orbit *o, const sc_leap_table *lt, sc_epoch creation, char *err,
              size_t n);

/* ndm_parse - an OEM or OPM in KVN (one segment; comments, blank lines,
 * the optional keywords and the Keplerian / spacecraft / maneuver blocks of
 * an OPM are read and skipped); REF_FRAME GCRF, EME2000 (taken as GCRF:
 * 23 mas apart) or ITRF*, TIME_SYSTEM UTC, TAI, GPS or TT, CENTER_NAME
 * EARTH.  Returns 0, or -1 with "NAME:LINE: why" in err (nothing
 * allocated).  Arrays malloc'd: ndm_free. */
int ndm_parse(const char *text, const char *name, const sc_leap_table *lt, ndm_orbit *o,
              char *err, size_t n);
int ndm_load(const char *path, const sc_leap_table *lt, ndm_orbit *o, char *err, size_t n);
void ndm_free(ndm_orbit *o);

#endif
