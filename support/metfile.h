/*
 * metfile.h - a station's surface meteorology as a CSV series, for the
 * refraction step's per-observation atmosphere (selfcal/prep.h,
 * sc_prep_refr_config.met):
 *
 *   # comment lines start with '#'
 *   utc,pressure_hpa,temperature_c,rh_percent
 *   2026-03-01T04:00:00Z,1013.2,15.1,61
 *
 * The header line names the four columns in this order; times are UTC
 * ISO-8601 (Z optional) strictly increasing; pressure 100..1200 hPa,
 * temperature -90..+65 degC, humidity 0..100 %.  Prefix metfile_.
 */
#ifndef SELFCAL_SUPPORT_METFILE_H
#define SELFCAL_SUPPORT_METFILE_H

#include <stddef.h>

#include "selfcal/prep.h"

typedef struct {
    int n;
    sc_prep_met *rec;             /* [n] (malloc'd; metfile_free) */
} metfile;

/* metfile_parse - the records of a text (named name in messages); 0, or
 * -1 with "NAME:LINE: why" in err (nothing allocated) */
int metfile_parse(const char *text, const char *name, const sc_leap_table *lt, metfile *m,
                  char *err, size_t n);
int metfile_load(const char *path, const sc_leap_table *lt, metfile *m, char *err, size_t n);
void metfile_free(metfile *m);

#endif
