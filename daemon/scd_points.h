/*
 * scd_points.h - the campaign's data: the normal points of every pass,
 * kept under the state directory (points/pass-NNNNNN.txt, one file per
 * pass, written atomically and fsynced before the pass record that names
 * it) and in memory for the passes inside the campaign's span.
 *
 * A file holds the pass's target id, the corrections in force during it,
 * the E0 its refraction was evaluated at, and its points (the preprocessed
 * pass compressed into normal points: tag, range, azimuth, elevation,
 * flags, each point's sigmas, and the refraction's derivatives with
 * respect to elevation: "rd=dD/dE,dB/dE"; files without e0= and rd= load
 * as before, without the coupling), every
 * number %.17g, ending in "end N CRC32" as the state files do.  A file
 * without a pass record (the daemon was killed between the two writes)
 * is removed at start-up; a record whose file is missing or damaged is
 * counted and logged, and the campaign goes on without that pass.
 *
 * Prefix scd_points_.
 */
#ifndef SELFCAL_SD_POINTS_H
#define SELFCAL_SD_POINTS_H

#include "selfcal/obsmodel.h"
#include "selfcal/time.h"
#include "scd_conf.h"
#include "selfcal/wbpolicy.h"

#define SCD_POINTS_DIR "points"       /* under the state directory */
#define SCD_POINTS_MAX_PASSES 400     /* passes held in memory (span) */

/* one pass's campaign data */
typedef struct {
    long id;                  /* its pass record's id */
    int target;               /* satellite id */
    int link_only;            /* 1: below the single-pass elevation limit,
                                 kept for linking */
    sc_epoch t_start, t_end;
    double max_el_rad;
    double c[SCD_NC];         /* corrections in force during the pass (the
                                 zero values, the pointing terms) */
    int n;
    sc_obs *obs;              /* [n] normal points */
    double (*sigma)[3];       /* [n] their sigmas (m, rad, rad) */
    double (*refr_de)[2];     /* [n] or NULL: dD/dE (m/rad), dB/dE (rad/rad)
                                 of the refraction removed (the campaign's
                                 refraction coupling) */
    double e0_rad;            /* the E0 that refraction was evaluated at (the
                                 pass's frame, corrections in force in it) */
} scd_points_pass;

/* scd_points_init - the directory dir/points (created), then the files of
 * the pass records in scd_state whose end lies within span_s of the last
 * record's end, or of the end of record also_id (> 0: the last pass of the
 * campaign update stored before the stop, which the restart check
 * recomputes).  Orphan files are removed.  0, or -1 with err (the
 * directory cannot be made). */
int scd_points_init(const char *state_dir, double span_s, long also_id, char *err, size_t n);
void scd_points_fini(void);

/* scd_points_store - write pass p's file (p->id set: the id its record
 * will get) and keep a copy in memory (p's arrays are copied).  Return 0;
 * -1 the file could not be written (fault counted; the points are kept in
 * memory for this run, and the record says it has none on disk) */
int scd_points_store(const scd_points_pass *p);

/* scd_points_prune - drop from memory the passes that ended more than
 * span_s before t_now; delete files older than keep_s (0: never) */
void scd_points_prune(sc_epoch t_now, double span_s, double keep_s);

int scd_points_n(void);
const scd_points_pass *scd_points_get(int i);   /* in pass id order */
/* passes whose file was missing or damaged at start-up */
int scd_points_missing(void);

/* serialisation, exposed for tests */
int scd_points_format(const scd_points_pass *p, char **text, size_t *len);
/* parse text into *p (arrays malloc'd; scd_points_free_pass frees them):
 * 0, or -1 with why */
int scd_points_parse(const char *text, scd_points_pass *p, char *why, size_t n);
void scd_points_free_pass(scd_points_pass *p);

#endif
