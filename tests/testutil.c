/* testutil.c - see testutil.h */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "testutil.h"

void
tu_close(double got, double want, double tol, const char *what)
{
    double d = fabs(got - want);
    if (!(d <= tol)) {
        print_error("%s: want %.17g got %.17g |diff| %.3e > tol %.3e\n",
                    what, want, got, d, tol);
        fail();
    }
}

void
tu_close_rel(double got, double want, double rel, double floor, const char *what)
{
    double s = fabs(want) > floor ? fabs(want) : floor;
    tu_close(got, want, rel * s, what);
}

char *
tu_read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    if (buf)
        buf[n] = '\0';
    fclose(f);
    return buf;
}
