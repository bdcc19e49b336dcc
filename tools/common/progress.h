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
    int skip;           /* progress_lines: header lines not counted */
    int lines;          /* progress_lines: lines seen */
    FILE *through;      /* progress_lines: where the lines go, or NULL */
} progress;

/* progress_start - p->on when stderr is a terminal and !quiet; what names
 * the unit counted ("run"), total how many there are */
void progress_start(progress *p, const char *what, int total, int quiet);
/* progress_show - done of total finished (at most 4 lines a second, and
 * the last one) */
void progress_show(progress *p, int done);
/* progress_end - end the line (a newline after the last state shown) */
void progress_end(progress *p);

/*
 * progress_lines - a stream to hand a routine that writes one line per
 * unit done (the Monte Carlo drivers' per-run CSV): every line after the
 * first skip is counted as one unit done and passed on to through (NULL:
 * dropped).  NULL when p is off or the stream cannot be made (the caller
 * then passes through itself).  Close it with fclose before through.
 */
FILE *progress_lines(progress *p, FILE *through, int skip);

#endif
