/*
 * obsinput.h - one observation file of any kind the tools replay: the
 * plain observation CSV (docs/obs-format.md), a CCSDS TDM (KVN, detected
 * by its first keyword CCSDS_TDM_VERS; docs/tdm.md) or a unit capture
 * ("# selfcal-capture 1", decoded by the daemon's own chain, io_capture_to_obs;
 * docs/wire-protocols.md).  Shared by selfcal-replay and selfcal-campaign,
 * so that both read a file the same way and say the same thing about it.
 * Tools code: prefix obsinput_.
 */
#ifndef SELFCAL_TOOLS_OBSINPUT_H
#define SELFCAL_TOOLS_OBSINPUT_H

#include "csvmap.h"
#include "obsfile.h"
#include "tdm.h"

typedef enum { OBSINPUT_CSV = 0, OBSINPUT_TDM = 1, OBSINPUT_CAPTURE = 2 } obsinput_kind;

/* what the file said besides its observations */
typedef struct {
    obsinput_kind kind;
    int have_tag;                 /* TDM: its TIMETAG_REF is in tag_ref */
    int tag_ref;                  /* sc_timetag_ref */
    char station[TDM_NAME_MAX];   /* TDM: the radar participant, else "" */
    char object[TDM_NAME_MAX];    /* TDM: the tracked object, else "" */
} obsinput_info;

/* obsinput_is_tdm / obsinput_is_capture - what the file's first line says
 * (0 for a file that cannot be opened: the CSV reader reports it) */
int obsinput_is_tdm(const char *path);
int obsinput_is_capture(const char *path);

/*
 * obsinput_read - read path into *d (set up by obsfile_data_init).
 * Given: prog (the message prefix), path, lt (NULL: ERFA's table),
 *   tdm_range (tdm_range_conv of a two-way TDM RANGE).
 * Returned: *d; *info (may be NULL).  A capture's station (from its
 *   configuration digest) becomes the '# station:' metadata.
 * Return: 0 ok, -1 error: "PROG: FILE:LINE: what" printed on stderr.
 *   Warnings (ignored TDM records, a torn capture record, stale leap
 *   seconds are the caller's) are printed as selfcal-replay always did.
 */
int obsinput_read(const char *prog, const char *path, const sc_leap_table *lt, int tdm_range,
                  obsfile_data *d, obsinput_info *info);

/* obsinput_set_csvmap - read the files that are neither TDM nor capture
 * as a station's own CSV through this mapping (csvmap.h; NULL: the
 * project's CSV); the mapping must outlive the reads */
void obsinput_set_csvmap(const csvmap *m);

/* obsinput_csvmap_option - the tools' --csv-map MAP|@FILE: the mapping
 * loaded (kept for the run) and set; 0, or -1 after the usage message */
int obsinput_csvmap_option(const char *v);

#endif
