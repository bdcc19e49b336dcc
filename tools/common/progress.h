/*
 * progress.h - a progress line for long runs, "run 37/100, 12 s, ~20 s
 * left", rewritten in place (\r) on stderr, only when stderr is a terminal
 * and the user did not ask for --quiet: captured stderr (a test, a log, a
 * pipe) never sees it.  Tools code.
 */
#ifndef SELFCAL_TOOLS_PROGRESS_H
#define SELFCAL_TOOLS_PROGRESS_H

#include <stdio.h>

typedef struct {
    int on;             /* stderr is a terminal, not quiet */
    int total;
    const char *what;   /* "run", "file" ... */
    double t0, shown;   /* monotonic s: the start, the last line */
    int width;          /* characters of the last line (blanked over) */
} progress;

/* progress_start - p->on when stderr is a terminal and !quiet; what names
 * the unit counted ("run"), total how many there are */
void progress_start(progress *p, const char *what, int total, int quiet);
/* progress_show - done of total finished (at most 4 lines a second, and
 * the last one) */
void progress_show(progress *p, int done);
/* progress_end - end the line (a newline after the last state shown) */
void progress_end(progress *p);

/* the drivers' callback form, void (*)(int done, int total), on one
 * progress line of the program (progress_global): the total may be known
 * only to the driver (passes cut from files), so it is taken from each
 * call */
extern progress progress_global;
void progress_cb(int done, int total);

#endif
