/* progress.c - see progress.h */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "progress.h"

static double
mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void
progress_start(progress *p, const char *what, int total, int quiet)
{
    memset(p, 0, sizeof *p);
    p->on = !quiet && isatty(STDERR_FILENO);
    p->what = what;
    p->total = total;
    p->t0 = mono_s();
    p->shown = -1.0;
}

void
progress_show(progress *p, int done)
{
    double now, el;
    char line[96];
    int len;
    if (!p->on)
        return;
    now = mono_s();
    if (done < p->total && p->shown >= 0.0 && now - p->shown < 0.25)
        return;
    p->shown = now;
    el = now - p->t0;
    len = snprintf(line, sizeof line, "%s %d/%d, %.0f s", p->what, done, p->total, el);
    if (done > 0 && done < p->total && len > 0 && (size_t)len < sizeof line)
        len += snprintf(line + len, sizeof line - (size_t)len, ", ~%.0f s left",
                        el / done * (p->total - done));
    if (len < 0)
        return;
    /* blank what is left of a longer previous line */
    fprintf(stderr, "\r%s%*s", line, p->width > len ? p->width - len : 0, "");
    fflush(stderr);
    p->width = len;
}

void
progress_end(progress *p)
{
    if (p->on && p->shown >= 0.0)
        fputc('\n', stderr);
    p->shown = -1.0;
}

progress progress_global;

void
progress_cb(int done, int total)
{
    progress_global.total = total;
    progress_show(&progress_global, done);
}
