/*
 * gravity_rows.h - private: one row of the gravity table that
 * cmake/EmbedGravity.cmake generates from data/gravity/ (one row per data
 * line of the text, in its order), read by lib/gravity.c.
 */
#ifndef SELFCAL_GRAVITY_ROWS_H
#define SELFCAL_GRAVITY_ROWS_H

/* row keys: the ICGEM keywords ("n m C S" lines are GFC; "dot" is TRND) */
enum { SC_GROW_GFC = 0, SC_GROW_GFCT = 1, SC_GROW_TRND = 2, SC_GROW_ACOS = 3, SC_GROW_ASIN = 4 };

typedef struct {
    unsigned char key, n, m;  /* SC_GROW_*, degree, order */
    int sod;                  /* GFCT: second of the day of t0, TT */
    double arg;               /* GFCT: date of t0 as yyyymmdd; ACOS, ASIN:
                                 period, years; otherwise 0 */
    double c, s;              /* C and S of the line */
} sc_gravity_row;

#endif
