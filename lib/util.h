/*
 * util.h - small helpers shared by the library sources (private, not installed).
 */
#ifndef SELFCAL_LIB_UTIL_H
#define SELFCAL_LIB_UTIL_H

#include <math.h>

/* 1 if x[0..n-1] are all finite */
static inline int
sc_util_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

#endif
