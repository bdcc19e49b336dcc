/*
 * jsonw.h - a small streaming JSON writer for the tools' reports.
 * Numbers are written with %.17g (round-trip exact); a non-finite number
 * is written as null, so a report never holds NaN.  Strings are escaped.
 * Keys are given for members of objects and NULL for array elements.
 */
#ifndef SELFCAL_TOOLS_JSONW_H
#define SELFCAL_TOOLS_JSONW_H

#include <stdio.h>

#define JSONW_MAX_DEPTH 16

typedef struct {
    FILE *f;
    int depth;
    int count[JSONW_MAX_DEPTH];   /* members written at each level */
    char close[JSONW_MAX_DEPTH];  /* '}' or ']' of each open level */
    int n_nonfinite;              /* numbers written as null */
} jsonw;

void jsonw_init(jsonw *w, FILE *f);
void jsonw_object(jsonw *w, const char *key);   /* opens { */
void jsonw_array(jsonw *w, const char *key);    /* opens [ */
void jsonw_end(jsonw *w);                       /* closes the innermost */
void jsonw_num(jsonw *w, const char *key, double x);
void jsonw_int(jsonw *w, const char *key, long x);
void jsonw_bool(jsonw *w, const char *key, int x);
void jsonw_str(jsonw *w, const char *key, const char *s);
void jsonw_nums(jsonw *w, const char *key, const double *x, int n);

#endif
